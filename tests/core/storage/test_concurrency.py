"""Many writers at once: threads on one repository and on a second one (its own engine and
connections, as another process would have) on the same database - a SQLite file and a live
PostgreSQL server - and, on PostgreSQL, separate processes racing from one base revision."""

from __future__ import annotations

import json
import multiprocessing
import threading

import sqlalchemy as sa

from app.core.designs import Design, RevisionConflict
from app.core.storage import SqlDesignRepository, make_engine
from app.core.storage.tables import revisions as t_revisions

THREADS = 6
SAVES = 20


def _bump(repo: SqlDesignRepository, design_id: str, conflicts: list[int]) -> None:
    """Add 1 to the design's counter (in ``notes``): read, change, compare-and-set, retry."""
    while True:
        current = repo.get(design_id)
        changed = current.model_copy(update={"notes": str(int(current.notes) + 1)})
        try:
            repo.update(changed, base_revision=current.revision)
            return
        except RevisionConflict:
            conflicts.append(1)


def test_no_lost_update_and_no_corruption(database_url):
    url = database_url
    repo_a = SqlDesignRepository.open(url, max_revisions=10_000)
    repo_b = SqlDesignRepository.open(url, max_revisions=10_000)  # a second "process"
    shared = repo_a.create(Design(name="shared", notes="0"))
    errors: list[BaseException] = []
    conflicts: list[int] = []
    own_ids: list[str] = []
    lock = threading.Lock()
    start = threading.Barrier(THREADS)

    def worker(index: int) -> None:
        repo = repo_a if index % 2 else repo_b
        try:
            start.wait()
            mine = repo.create(Design(name=f"own {index}", notes="0"))
            with lock:
                own_ids.append(mine.id)
            for _ in range(SAVES):
                _bump(repo, shared.id, conflicts)
                _bump(repo, mine.id, conflicts)
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(THREADS)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120)
    assert not any(t.is_alive() for t in threads)
    assert errors == []

    final = repo_b.get(shared.id)
    assert final.notes == str(THREADS * SAVES) and final.revision == THREADS * SAVES + 1
    for design_id in own_ids:
        own = repo_a.get(design_id)
        assert own.notes == str(SAVES) and own.revision == SAVES + 1
    # every save left exactly one revision, each a sound document with its own counter value
    with repo_a.engine.connect() as conn:
        rows = conn.execute(
            sa.select(t_revisions.c.revision, t_revisions.c.document).where(
                t_revisions.c.design_id == shared.id
            )
        ).all()
    assert sorted(r.revision for r in rows) == list(range(1, THREADS * SAVES + 2))
    assert all(json.loads(r.document)["notes"] == str(r.revision - 1) for r in rows)
    assert repo_a.integrity_check() == (["ok"] if url.startswith("sqlite") else [])
    _, total = repo_a.list(limit=1)
    assert total == THREADS + 1
    repo_a.close()
    repo_b.close()


def test_two_writers_from_the_same_base_one_wins(sql_repo):
    d = sql_repo.create(Design(name="race"))
    results: list[str] = []
    barrier = threading.Barrier(8)

    def save(i: int) -> None:
        barrier.wait()
        try:
            sql_repo.update(d.model_copy(update={"notes": str(i)}), base_revision=1)
            results.append("ok")
        except RevisionConflict:
            results.append("conflict")

    threads = [threading.Thread(target=save, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert sorted(results) == ["conflict"] * 7 + ["ok"]
    assert sql_repo.get(d.id).revision == 2


def _save_from_base(args: tuple[str, str, int, multiprocessing.synchronize.Barrier]) -> str:
    """One process: wait for the others, then save ``design_id`` from revision 1."""
    url, design_id, index, barrier = args
    repo = SqlDesignRepository(make_engine(url))
    try:
        current = repo.get(design_id)
        barrier.wait(30)
        try:
            repo.update(current.model_copy(update={"notes": f"p{index}"}), base_revision=1)
            return "ok"
        except RevisionConflict as exc:
            return f"conflict {exc.current}"
    finally:
        repo.close()


def test_processes_racing_from_one_revision_one_wins_on_postgresql(postgres_url):
    """Three processes (own engines, own connections) save one design from revision 1 at the
    same moment, three rounds: each round exactly one wins and the others see its revision."""
    repo = SqlDesignRepository.open(postgres_url)
    ctx = multiprocessing.get_context("spawn")
    processes = 3
    with ctx.Manager() as manager, ctx.Pool(processes) as pool:
        for _ in range(3):
            d = repo.create(Design(name="raced"))
            barrier = manager.Barrier(processes)
            args = [(postgres_url, d.id, i, barrier) for i in range(processes)]
            results = pool.map(_save_from_base, args, chunksize=1)
            assert sorted(results) == ["conflict 2"] * (processes - 1) + ["ok"]
            stored = repo.get(d.id)
            assert stored.revision == 2 and stored.notes in {f"p{i}" for i in range(processes)}
            assert [r.revision for r in repo.revisions(d.id)[0]] == [2, 1]
    repo.close()


CREATES = 24


def test_concurrent_creates_from_one_preset_get_distinct_default_names(database_url):
    """Creates without a name, all at once from threads of two stores on one database (two
    processes' worth of writers): each name is chosen inside its write, so the names are
    the base and "(2)" … "(n)", none twice - also with a name taken beforehand in another
    case and one that merely starts like the base."""
    stores = [SqlDesignRepository.open(database_url) for _ in range(2)]
    base = "SQR default"
    try:
        stores[0].create(Design(name="sqr DEFAULT", family="tracked"))
        stores[0].create(Design(name="SQR defaulted", family="tracked"))
        start = threading.Barrier(CREATES)
        futures = []
        lock = threading.Lock()

        def create(i: int) -> None:
            start.wait(timeout=30)
            future = stores[i % 2].submit_create(Design(family="tracked"), unique_from=base)
            with lock:
                futures.append(future)

        threads = [threading.Thread(target=create, args=(i,)) for i in range(CREATES)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=60)
        names = [f.result(timeout=60).name for f in futures]
        expected = {f"{base} ({n})" for n in range(2, CREATES + 2)}
        assert len(names) == CREATES and set(names) == expected
        stored = [d.name for d in stores[1].list(limit=200)[0]]
        assert sorted(stored) == sorted([*expected, "sqr DEFAULT", "SQR defaulted"])
    finally:
        for store in stores:
            store.close()


def test_a_default_name_is_unique_beyond_the_names_a_listing_returns(sql_repo):
    """The names taken are all read, not the first 200 (a listing's bound)."""
    base = "Tracked paper section 8"
    for _ in range(205):
        sql_repo.create(Design(family="tracked"), unique_from=base)
    names = [d.name for d in sql_repo.list(limit=200)[0]] + [
        d.name for d in sql_repo.list(offset=200, limit=200)[0]
    ]
    assert len(set(names)) == 205 and f"{base} (205)" in names


FORKS = 12


def test_concurrent_forks_without_a_name_get_distinct_names(database_url):
    """Forks of one design at once from two stores: "<name> (fork)", "(2)" … none twice."""
    stores = [SqlDesignRepository.open(database_url) for _ in range(2)]
    try:
        source = stores[0].create(Design(name="Line 4", family="tracked"))
        start = threading.Barrier(FORKS)
        names: list[str] = []
        lock = threading.Lock()

        def fork(i: int) -> None:
            start.wait(timeout=30)
            forked = stores[i % 2].fork(source.id, unique_from="Line 4 (fork)")
            with lock:
                names.append(forked.name)

        threads = [threading.Thread(target=fork, args=(i,)) for i in range(FORKS)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=60)
        expected = {"Line 4 (fork)", *(f"Line 4 (fork) ({n})" for n in range(2, FORKS + 1))}
        assert len(names) == FORKS and set(names) == expected
    finally:
        for store in stores:
            store.close()
