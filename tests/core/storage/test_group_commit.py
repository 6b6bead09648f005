"""Group commit: the writes waiting for the writer thread share one transaction (one commit),
each in its own savepoint, so one write's failure leaves the others committed; a caller
returns only after the commit holding its write."""

from __future__ import annotations

import threading

import pytest
import sqlalchemy as sa

from app.core.designs import Design, RevisionConflict, StoreFull
from app.core.storage import SqlDesignRepository, make_engine
from app.core.storage.group_commit import GroupCommitWriter, StoreClosed
from tests.core.storage.conftest import sqlite_url

N = 12


@pytest.fixture
def engine(tmp_path):
    e = make_engine(sqlite_url(tmp_path))
    with e.begin() as conn:
        conn.exec_driver_sql("CREATE TABLE t (k INTEGER PRIMARY KEY, v TEXT)")
    yield e
    e.dispose()


def _commits(engine) -> list[int]:
    seen: list[int] = []
    sa.event.listen(engine, "commit", lambda conn: seen.append(1))
    return seen


def _insert(k: int, v: str = "x"):
    return lambda conn: conn.exec_driver_sql("INSERT INTO t VALUES (?, ?)", (k, v)).rowcount


def _rows(engine) -> dict[int, str]:
    with engine.connect() as conn:
        return dict(conn.exec_driver_sql("SELECT k, v FROM t").all())


def _queue_behind_a_blocked_writer(writer, ops):
    """Run ``ops`` from threads while the writer is held in a first write; release it."""
    entered, release = threading.Event(), threading.Event()

    def hold(conn):
        entered.set()
        release.wait(30)
        return "held"

    results: dict[int, object] = {}

    def call(i, op):
        try:
            results[i] = writer.run(op)
        except Exception as exc:  # noqa: BLE001 - checked by the test
            results[i] = exc

    first = threading.Thread(target=call, args=(-1, hold))
    first.start()
    assert entered.wait(30)
    threads = [threading.Thread(target=call, args=(i, op)) for i, op in enumerate(ops)]
    for t in threads:
        t.start()
    while writer._queue.qsize() < len(ops):  # all of them queued behind the held write
        threading.Event().wait(0.01)
    release.set()
    for t in [first, *threads]:
        t.join(30)
    return results


def test_waiting_writes_share_one_commit(engine):
    writer = GroupCommitWriter(engine)
    commits = _commits(engine)
    try:
        results = _queue_behind_a_blocked_writer(writer, [_insert(k) for k in range(N)])
    finally:
        writer.close()
    assert results == {-1: "held", **dict.fromkeys(range(N), 1)}
    assert len(commits) == 2  # the held write's transaction, then all N together
    assert sorted(_rows(engine)) == list(range(N))


def test_one_failing_write_leaves_the_others_of_its_batch_committed(engine):
    writer = GroupCommitWriter(engine)
    ops = [_insert(0, "a"), _insert(0, "duplicate"), _insert(1, "b")]
    try:
        results = _queue_behind_a_blocked_writer(writer, ops)
    finally:
        writer.close()
    assert results[0] == 1 and results[2] == 1
    assert isinstance(results[1], sa.exc.IntegrityError)
    assert _rows(engine) == {0: "a", 1: "b"}


def test_close_writes_what_is_queued_then_refuses(engine):
    writer = GroupCommitWriter(engine)
    assert writer.run(_insert(7)) == 1
    writer.close()
    with pytest.raises(StoreClosed):
        writer.run(_insert(8))
    assert _rows(engine) == {7: "x"}


def test_concurrent_saves_of_one_design_keep_compare_and_set(tmp_path):
    """Saves from the same base revision queued together: exactly one wins, in one commit."""
    repo = SqlDesignRepository.open(sqlite_url(tmp_path))
    try:
        d = repo.create(Design(name="shared", notes="0"))

        def save(notes: str):
            return lambda conn: repo._save(conn, d.model_copy(update={"notes": notes}), 1)

        ops = [save(str(i)) for i in range(N)]
        results = _queue_behind_a_blocked_writer(repo._writer, ops)
        wins = [r for i, r in results.items() if i >= 0 and isinstance(r, Design)]
        assert len(wins) == 1 and wins[0].revision == 2
        assert sum(isinstance(r, RevisionConflict) for r in results.values()) == N - 1
        assert repo.get(d.id).notes == wins[0].notes
        _, total = repo.revisions(d.id)
        assert total == 2
    finally:
        repo.close()


def _statements(engine) -> list[str]:
    seen: list[str] = []
    sa.event.listen(engine, "before_cursor_execute", lambda c, cur, stmt, *a: seen.append(stmt))
    return seen


def test_a_batch_whose_writes_succeed_takes_no_savepoints(engine):
    writer = GroupCommitWriter(engine)
    statements = _statements(engine)
    try:
        results = _queue_behind_a_blocked_writer(writer, [_insert(k) for k in range(N)])
    finally:
        writer.close()
    assert results == {-1: "held", **dict.fromkeys(range(N), 1)}
    assert not [s for s in statements if "SAVEPOINT" in s.upper()]
    assert sorted(_rows(engine)) == list(range(N))


def test_a_failing_write_runs_its_batch_again_each_write_in_its_savepoint(engine):
    writer = GroupCommitWriter(engine)
    runs: list[int] = []

    def counted(k: int, v: str):
        insert = _insert(k, v)

        def op(conn):
            runs.append(k)
            return insert(conn)

        return op

    ops = [counted(0, "a"), counted(0, "duplicate"), counted(1, "b")]
    statements = _statements(engine)
    try:
        results = _queue_behind_a_blocked_writer(writer, ops)
    finally:
        writer.close()
    assert runs == [0, 0, 0, 0, 1]  # up to the failure, then all three in savepoints
    assert sum(s.upper().startswith("SAVEPOINT") for s in statements) == 3
    assert results[0] == 1 and results[2] == 1 and isinstance(results[1], sa.exc.IntegrityError)
    assert _rows(engine) == {0: "a", 1: "b"}


def test_a_lone_failing_write_is_not_run_again(engine):
    writer = GroupCommitWriter(engine)
    runs: list[int] = []

    def failing(conn):
        runs.append(1)
        conn.exec_driver_sql("INSERT INTO t VALUES (5, 'x')")
        raise RuntimeError("refused after writing")

    try:
        with pytest.raises(RuntimeError):
            writer.run(failing)
        assert writer.run(_insert(6)) == 1
    finally:
        writer.close()
    assert runs == [1] and _rows(engine) == {6: "x"}  # its own row rolled back with it


def test_the_store_bound_holds_within_one_batch(tmp_path):
    """The design count is read once per batch and kept by its creates and deletes."""
    repo = SqlDesignRepository.open(sqlite_url(tmp_path), max_designs=5)
    try:
        first, gone = repo.create(Design(name="first")), repo.create(Design(name="gone"))

        ops = [
            repo._creating(Design(name="a")),
            repo._creating(Design(name="b")),
            repo._creating(Design(name="c")),  # the store is full (5) after this one
            repo._creating(Design(name="d")),
        ]
        results = _queue_behind_a_blocked_writer(repo._writer, ops)
        made = [r for i, r in results.items() if i >= 0 and isinstance(r, Design)]
        full = [i for i, r in results.items() if isinstance(r, StoreFull)]
        assert len(made) == 3 and len(full) == 1  # whichever was queued last
        assert repo.list(limit=50)[1] == 5
        repo.delete(gone.id)
        ops = [repo._creating(Design(name="e")), repo._creating(Design(name="f"))]
        results = _queue_behind_a_blocked_writer(repo._writer, ops)
        assert sorted(type(r).__name__ for i, r in results.items() if i >= 0) == [
            "StoreFull",
            "TrackedStudioDesign",
        ]
        assert repo.get(first.id).name == "first" and repo.list(limit=50)[1] == 5
    finally:
        repo.close()
