import threading

import pytest

from app.core.designs import (
    Design,
    DesignNotFound,
    InMemoryDesignRepository,
    RevisionConflict,
    StoreFull,
)


def test_create_get_update_delete():
    repo = InMemoryDesignRepository()
    d = repo.create(Design(name="a"))
    assert repo.get(d.id) == d
    d2 = repo.update(d.model_copy(update={"name": "b"}), base_revision=1)
    assert d2.revision == 2 and d2.created == d.created and d2.updated >= d.updated
    with pytest.raises(RevisionConflict):
        repo.update(d.model_copy(update={"name": "c"}), base_revision=1)
    assert repo.get(d.id).name == "b"
    repo.delete(d.id)
    with pytest.raises(DesignNotFound):
        repo.get(d.id)


def test_copies_are_isolated():
    repo = InMemoryDesignRepository()
    d = repo.create(Design())
    got = repo.get(d.id)
    got.name = "mutated outside"
    assert repo.get(d.id).name == "Untitled design"


def test_ids_are_unguessable_and_unique():
    repo = InMemoryDesignRepository()
    ids = {repo.create(Design()).id for _ in range(200)}
    assert len(ids) == 200 and all(len(i) == 32 for i in ids)


def test_capacity_is_bounded():
    repo = InMemoryDesignRepository(max_designs=2)
    repo.create(Design())
    repo.create(Design())
    with pytest.raises(StoreFull):
        repo.create(Design())


def test_concurrent_updates_lose_nothing():
    # Each thread retries on conflict; every increment must land exactly once.
    repo = InMemoryDesignRepository()
    d = repo.create(Design(notes="0"))

    def bump(n: int) -> None:
        for _ in range(n):
            while True:
                cur = repo.get(d.id)
                try:
                    repo.update(
                        cur.model_copy(update={"notes": str(int(cur.notes) + 1)}),
                        base_revision=cur.revision,
                    )
                    break
                except RevisionConflict:
                    continue

    threads = [threading.Thread(target=bump, args=(50,)) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    final = repo.get(d.id)
    assert final.notes == "200" and final.revision == 201


def test_search_and_paging():
    repo = InMemoryDesignRepository()
    for name in ("Sewer 300", "Duct 230", "sewer 210"):
        repo.create(Design(name=name))
    items, total = repo.list(query="SEWER")
    assert total == 2 and {i.name for i in items} == {"Sewer 300", "sewer 210"}
    items, total = repo.list(offset=1, limit=1)
    assert total == 3 and len(items) == 1
