"""The design stores' behaviour (SQL and in-memory alike): the DesignRepository protocol."""

from __future__ import annotations

import pytest

from app.core.designs import (
    Design,
    DesignNotFound,
    RevisionConflict,
    RevisionNotFound,
    StoreFull,
)
from app.core.storage import SqlDesignRepository
from app.core.tracked.design import SimulationSetup, TrackedDesign
from app.core.tracked.params import PRESETS


def _design(name: str = "d", **params: float) -> Design:
    base = PRESETS["paper-section-8"]
    return Design(name=name, tracked=TrackedDesign(params=base.model_copy(update=params)))


def test_create_get_update_delete(any_repo):
    d = any_repo.create(_design("a"))
    assert d.revision == 1 and len(d.id) == 32
    assert any_repo.get(d.id) == d
    d2 = any_repo.update(d.model_copy(update={"name": "b"}), base_revision=1)
    assert d2.revision == 2 and d2.created == d.created and d2.updated >= d.updated
    assert any_repo.get(d.id) == d2
    with pytest.raises(RevisionConflict) as conflict:
        any_repo.update(d.model_copy(update={"name": "c"}), base_revision=1)
    assert conflict.value.current == 2 and conflict.value.given == 1
    assert any_repo.get(d.id).name == "b"
    any_repo.delete(d.id)
    with pytest.raises(DesignNotFound):
        any_repo.get(d.id)
    with pytest.raises(DesignNotFound):
        any_repo.delete(d.id)
    with pytest.raises(DesignNotFound):
        any_repo.update(d2, base_revision=2)
    with pytest.raises(DesignNotFound):
        any_repo.revisions(d.id)


def test_values_come_back_exactly(any_repo):
    awkward = _design("exact ✓ ' \" %", H=0.1 + 0.2, m=1 / 3, gamma=-1e-300)
    awkward = awkward.model_copy(
        update={
            "notes": "line 1\nline 2 \u00e9\u4e2d",
            "tracked": awkward.tracked.model_copy(
                update={
                    "simulation": SimulationSetup(
                        torques=("0.2*sin(time)", 1e-17), t_end=0.3, dt=1e-3
                    )
                }
            ),
        }
    )
    d = any_repo.create(awkward)
    got = any_repo.get(d.id)
    assert got == d
    assert got.tracked.params.H == 0.1 + 0.2 and got.tracked.params.m == 1 / 3
    assert got.tracked.simulation.torques == ("0.2*sin(time)", 1e-17)


def test_search_paging_and_family(any_repo):
    for name in ("Sewer 300", "Duct 230", "sewer 210", "100%_pipe", "Rohr STRASSE Ø"):
        any_repo.create(_design(name))
    items, total = any_repo.list(query="SEWER")
    assert total == 2 and {i.name for i in items} == {"Sewer 300", "sewer 210"}
    assert any_repo.list(query="%_")[1] == 1
    assert any_repo.list(query="0%")[1] == 1 and any_repo.list(query="_")[1] == 1
    assert any_repo.list(query="x%")[1] == 0
    assert any_repo.list(query="straße ø")[1] == 1  # Unicode case-insensitive
    items, total = any_repo.list(offset=1, limit=2)
    assert total == 5 and len(items) == 2
    assert any_repo.list(family="tracked")[1] == 5
    assert any_repo.list(family="sqr")[1] == 0
    # newest save first
    d = any_repo.list(query="duct")[0][0]
    any_repo.update(d.model_copy(update={"notes": "touched"}), base_revision=d.revision)
    assert any_repo.list(limit=1)[0][0].id == d.id


def test_revisions_restore_and_pruning(any_repo):
    # any_repo keeps 5 revisions per design
    d = any_repo.create(_design("r1"))
    for i in range(2, 8):
        d = any_repo.update(d.model_copy(update={"name": f"r{i}"}), base_revision=d.revision)
    assert d.revision == 7
    items, total = any_repo.revisions(d.id)
    assert total == 5 and [i.revision for i in items] == [7, 6, 5, 4, 3]
    assert [i.name for i in items] == ["r7", "r6", "r5", "r4", "r3"]
    page, _ = any_repo.revisions(d.id, offset=3, limit=5)
    assert [i.revision for i in page] == [4, 3]
    assert any_repo.get_revision(d.id, 4).name == "r4"
    assert any_repo.get_revision(d.id, 4).revision == 4
    with pytest.raises(RevisionNotFound):
        any_repo.get_revision(d.id, 1)  # pruned
    with pytest.raises(DesignNotFound):
        any_repo.get_revision("missing", 1)

    restored = any_repo.restore(d.id, 4)
    assert restored.revision == 8 and restored.name == "r4"
    assert restored.created == d.created
    assert any_repo.get(d.id) == restored
    assert any_repo.get_revision(d.id, 7).name == "r7"  # the replaced one is kept
    with pytest.raises(RevisionNotFound):
        any_repo.restore(d.id, 2)


def test_fork(any_repo):
    d = any_repo.create(_design("base", H=0.1))
    d2 = any_repo.update(d.model_copy(update={"tracked": _design(H=0.2).tracked}), base_revision=1)
    fork = any_repo.fork(d.id)
    assert fork.id != d.id and fork.revision == 1 and fork.forked_from == d.id
    assert fork.name == "base (fork)" and fork.tracked == d2.tracked
    assert any_repo.get(fork.id) == fork
    assert [i.revision for i in any_repo.revisions(fork.id)[0]] == [1]
    old = any_repo.fork(d.id, revision=1, name="old")
    assert old.tracked.params.H == 0.1 and old.name == "old"
    long = any_repo.create(_design("n" * 200))
    assert len(any_repo.fork(long.id).name) == 200
    with pytest.raises(DesignNotFound):
        any_repo.fork("missing")
    with pytest.raises(RevisionNotFound):
        any_repo.fork(d.id, revision=99)
    any_repo.delete(d.id)  # the fork stays
    assert any_repo.get(fork.id).forked_from == d.id


def test_capacity_is_bounded(database_url):
    repo = SqlDesignRepository.open(database_url, max_designs=2)
    a = repo.create(_design())
    repo.create(_design())
    with pytest.raises(StoreFull):
        repo.create(_design())
    with pytest.raises(StoreFull):
        repo.fork(a.id)
    repo.delete(a.id)
    repo.create(_design())
    repo.close()


def test_delete_removes_the_history(sql_repo):
    d = sql_repo.create(_design())
    sql_repo.update(d, base_revision=1)
    sql_repo.delete(d.id)
    with sql_repo.engine.connect() as conn:
        left = conn.exec_driver_sql("SELECT count(*) FROM design_revisions").scalar_one()
    assert left == 0


def test_update_with_changes_the_design_as_stored(any_repo):
    d = any_repo.create(_design("a"))
    seen: list[Design] = []

    def rename(current: Design) -> Design:
        seen.append(current)
        return current.model_copy(update={"name": current.name + "+b"})

    d2 = any_repo.update_with(d.id, rename, base_revision=1)
    assert seen == [d] and d2.name == "a+b" and d2.revision == 2
    assert any_repo.get(d.id) == d2
    with pytest.raises(RevisionConflict) as conflict:
        any_repo.update_with(d.id, rename, base_revision=1)
    assert conflict.value.current == 2
    with pytest.raises(DesignNotFound):
        any_repo.update_with("nope", rename, base_revision=1)

    class Refused(Exception):
        pass

    def refuse(current: Design) -> Design:
        raise Refused

    with pytest.raises(Refused):
        any_repo.update_with(d.id, refuse, base_revision=2)
    assert any_repo.get(d.id) == d2  # nothing written
    with pytest.raises(ValueError, match="gave design"):  # a change cannot retarget the save
        any_repo.update_with(d.id, lambda c: c.model_copy(update={"id": "x"}), base_revision=2)
    assert any_repo.revisions(d.id)[1] == 2


def test_submitted_writes_resolve_as_the_calls_would(any_repo):
    d = any_repo.submit_create(_design("a")).result(timeout=30)
    assert any_repo.get(d.id) == d and d.revision == 1
    change = lambda c: c.model_copy(update={"notes": "n"})  # noqa: E731
    d2 = any_repo.submit_update(d.id, change, base_revision=1).result(timeout=30)
    assert d2.revision == 2 and any_repo.get(d.id).notes == "n"
    stale = any_repo.submit_update(d.id, change, base_revision=1)
    with pytest.raises(RevisionConflict):
        stale.result(timeout=30)


def test_submitted_writes_without_a_writer_thread(tmp_path):
    """Where writes do not go through the writer thread (PostgreSQL), ``submit_*`` run them
    on the store's own threads: the caller still does not wait."""
    from tests.core.storage.conftest import sqlite_url

    repo = SqlDesignRepository.open(sqlite_url(tmp_path))
    direct = SqlDesignRepository(repo.engine, group_commit=False)
    try:
        d = direct.submit_create(_design("a")).result(timeout=30)
        change = lambda c: c.model_copy(update={"name": "b"})  # noqa: E731
        assert direct.submit_update(d.id, change, base_revision=1).result(timeout=30).revision == 2
        assert repo.get(d.id).name == "b"
    finally:
        direct.close()
        repo.close()
