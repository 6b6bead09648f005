"""The studio process killed (SIGKILL) in the middle of a stream of saves loses none that it
acknowledged, and its database stays sound; a normal restart keeps everything too. On SQLite
(the file in the data directory) and on PostgreSQL (a live server the studio talks to)."""

from __future__ import annotations

import http.client
import os
import signal
import sqlite3
import threading
import time
from pathlib import Path

import pytest
import sqlalchemy as sa

from tests.conftest import BACKENDS, make_database_url
from tests.support.studio import StudioProcess

pytestmark = pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="needs SIGKILL")


def _studio(data_dir: Path, database_url: str) -> StudioProcess:
    """The studio on SQL storage in ``data_dir`` (and on ``database_url`` when given)."""
    return StudioProcess(
        startup_s=30, data_dir=str(data_dir), storage="sql", database_url=database_url
    )


def _sound(database_url: str, data_dir: Path) -> None:
    """The database is consistent: SQLite's integrity check; on PostgreSQL every design's
    current revision has its revision row (the two are written in one transaction)."""
    if database_url.startswith("postgresql"):
        engine = sa.create_engine(database_url)
        try:
            with engine.connect() as conn:
                orphans = conn.execute(
                    sa.text(
                        "SELECT count(*) FROM designs d LEFT JOIN design_revisions r "
                        "ON r.design_id = d.id AND r.revision = d.revision "
                        "WHERE r.design_id IS NULL"
                    )
                ).scalar_one()
        finally:
            engine.dispose()
        assert orphans == 0
        return
    with sqlite3.connect(data_dir / "studio.db") as conn:
        assert conn.execute("PRAGMA integrity_check").fetchall() == [("ok",)]


@pytest.mark.parametrize("backend", BACKENDS)
def test_sigkill_mid_stream_loses_no_acknowledged_save(backend, request, tmp_path):
    url = "" if backend == "sqlite" else make_database_url(backend, request, tmp_path)
    studio = _studio(tmp_path, url)
    acked: dict[str, tuple[int, str]] = {}  # id -> (revision, notes) of its last acknowledged save
    lock = threading.Lock()
    stop = threading.Event()
    errors: list[str] = []

    def writer(index: int) -> None:
        design = None
        n = 0
        while not stop.is_set() and n < 2000:
            n += 1
            try:
                if design is None or n % 10 == 0:
                    status, body = studio.request("POST", "/api/designs", {"name": f"w{index}-{n}"})
                    expect = 201
                else:
                    notes = f"w{index} save {n}"
                    status, body = studio.request(
                        "PUT",
                        f"/api/designs/{design['id']}",
                        {"revision": design["revision"], "notes": notes},
                    )
                    expect = 200
            except (OSError, http.client.HTTPException):
                return  # the server is gone: this request was never acknowledged
            if status != expect:
                errors.append(f"{status}: {body}")
                return
            design = body
            with lock:
                acked[body["id"]] = (body["revision"], body["notes"])

    try:
        threads = [threading.Thread(target=writer, args=(i,)) for i in range(3)]
        for t in threads:
            t.start()
        deadline = time.monotonic() + 10
        while len(acked) < 20 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.3)
        os.kill(studio.proc.pid, signal.SIGKILL)  # in the middle of the stream
        studio.proc.wait(10)
        stop.set()
        for t in threads:
            t.join(15)
    finally:
        stop.set()
        studio.stop()
    assert studio.proc.returncode == -signal.SIGKILL
    assert errors == []
    assert len(acked) >= 20

    _sound(url, tmp_path)

    for attempt in range(2):  # after the crash, and after a normal restart
        studio = _studio(tmp_path, url)
        try:
            for design_id, (revision, notes) in acked.items():
                status, stored = studio.request("GET", f"/api/designs/{design_id}")
                assert status == 200, (attempt, design_id)
                assert stored["revision"] >= revision
                status, at = studio.request("GET", f"/api/designs/{design_id}/revisions/{revision}")
                assert status == 200 and at["notes"] == notes
            status, listed = studio.request("GET", "/api/designs?limit=1")
            assert listed["total"] >= len(acked)
        finally:
            studio.stop()
        _sound(url, tmp_path)
