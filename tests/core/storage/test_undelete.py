"""A deleted design can be brought back as it was, with its revisions (both stores); the
deleted designs kept are bounded; names by prefix for unique default names."""

from __future__ import annotations

import pytest

from app.core.designs import Design, DesignNotFound, InMemoryDesignRepository, StoreFull
from app.core.storage import SqlDesignRepository
from app.core.tracked.design import TrackedDesign
from app.core.tracked.params import PRESETS


def _design(name: str = "d") -> Design:
    return Design(name=name, tracked=TrackedDesign(params=PRESETS["paper-section-8"]))


def test_undelete_brings_the_design_and_its_revisions_back(any_repo):
    d = any_repo.create(_design("first"))
    d2 = any_repo.update(d.model_copy(update={"name": "second"}), base_revision=1)
    any_repo.delete(d.id)
    with pytest.raises(DesignNotFound):
        any_repo.get(d.id)
    assert any_repo.list()[1] == 0

    back = any_repo.undelete(d.id)
    assert back == d2
    assert any_repo.get(d.id) == d2
    items, total = any_repo.revisions(d.id)
    assert total == 2 and [r.name for r in items] == ["second", "first"]
    assert any_repo.get_revision(d.id, 1).name == "first"
    assert [x.id for x in any_repo.list()[0]] == [d.id]
    # it is a design as any other again: saved, deleted, brought back once only
    any_repo.update(back.model_copy(update={"name": "third"}), base_revision=2)
    with pytest.raises(DesignNotFound):
        any_repo.undelete(d.id)  # not deleted
    any_repo.delete(d.id)
    assert any_repo.undelete(d.id).name == "third"
    with pytest.raises(DesignNotFound):
        any_repo.undelete("no-such-design")


def _stores(tmp_path, max_designs):
    sql = SqlDesignRepository.open(f"sqlite:///{tmp_path / 'db.sqlite'}", max_designs=max_designs)
    return [InMemoryDesignRepository(max_designs=max_designs), sql]


def test_deleted_designs_kept_are_bounded_oldest_forgotten_first(tmp_path):
    for repo in _stores(tmp_path, max_designs=2):
        made = [repo.create(_design(f"d{i}")) for i in range(2)]
        for d in made:
            repo.delete(d.id)
        made.append(repo.create(_design("d2")))
        repo.delete(made[2].id)  # three deleted, two kept: d0 is forgotten
        with pytest.raises(DesignNotFound):
            repo.undelete(made[0].id)
        assert repo.undelete(made[2].id).name == "d2"
        assert repo.undelete(made[1].id).name == "d1"
        if isinstance(repo, SqlDesignRepository):
            with repo.engine.connect() as conn:
                for table in ("deleted_designs", "deleted_design_revisions"):
                    assert conn.exec_driver_sql(f"SELECT count(*) FROM {table}").scalar_one() == 0
            repo.close()


def test_undelete_into_a_full_store_is_refused_and_the_design_kept(tmp_path):
    for repo in _stores(tmp_path, max_designs=2):
        d = repo.create(_design("a"))
        repo.delete(d.id)
        other = repo.create(_design("b"))
        repo.create(_design("c"))
        with pytest.raises(StoreFull):
            repo.undelete(d.id)
        repo.delete(other.id)
        assert repo.undelete(d.id).name == "a"
        if isinstance(repo, SqlDesignRepository):
            repo.close()


def test_names_starting(any_repo):
    for name in ["SQR default", "sqr default (2)", "SQR defaulted", "CQR default", "SQR"]:
        any_repo.create(_design(name))
    got = any_repo.names_starting("SQR Default")
    assert sorted(got) == ["SQR default", "SQR defaulted", "sqr default (2)"]
    assert any_repo.names_starting("nothing") == []
    assert len(any_repo.names_starting("SQR", limit=2)) == 2


def test_deleted_lists_newest_first(any_repo):
    a, b = any_repo.create(_design("a")), any_repo.create(_design("b"))
    any_repo.delete(a.id)
    any_repo.delete(b.id)
    items, total = any_repo.deleted()
    assert total == 2 and [(i.id, i.name) for i in items] == [(b.id, "b"), (a.id, "a")]
    assert items[0].deleted >= items[1].deleted
    any_repo.undelete(b.id)
    assert [i.id for i in any_repo.deleted()[0]] == [a.id]
    assert any_repo.deleted(offset=1)[0] == []
