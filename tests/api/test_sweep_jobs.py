"""Sweep jobs over HTTP: a full server answers 429 with Retry-After, ``DELETE ...?purge=true``
removes a sweep and its files, finished sweeps expire after the configured age."""

from __future__ import annotations

import json
import threading
from concurrent.futures import Future
from datetime import UTC, datetime, timedelta

import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.sweeps import JobManager
from tests.api.conftest import wait_for_sweep

SPEC = {
    "family": "sqr",
    "parameters": {"shell.R1": {"grid": [0.12, 0.16, 4]}},
    "analyses": ["sqr"],
}


class _Held:
    """An executor whose chunks finish only when released (a long sweep, without the CPU)."""

    kind = "local"
    workers = 1

    def __init__(self) -> None:
        self.gate = threading.Event()

    def submit(self, fn, *args, key=None):
        f: Future = Future()

        def run() -> None:
            self.gate.wait(60)
            if not f.cancelled():
                f.set_result(fn(*args))

        threading.Thread(target=run, daemon=True).start()
        return f


@pytest.fixture
def held(monkeypatch):
    executor = _Held()
    monkeypatch.setattr(JobManager, "_executor", lambda self: executor)
    yield executor
    executor.gate.set()


def _client(tmp_path, **settings) -> TestClient:
    return TestClient(create_app(Settings(viewer_enabled=False, data_dir=tmp_path, **settings)))


def test_a_full_server_answers_429_with_retry_after(tmp_path, held):
    with _client(tmp_path, max_running_sweeps=1, max_queued_sweeps=1) as c:
        first = c.post("/api/sweeps", json=SPEC)
        second = c.post("/api/sweeps", json=SPEC)
        assert first.status_code == second.status_code == 202
        third = c.post("/api/sweeps", json=SPEC)
        assert third.status_code == 429, third.text
        assert int(third.headers["retry-after"]) > 0
        err = third.json()["detail"][0]
        assert err["type"] == "too_many_sweeps" and "1 running and 1 queued" in err["msg"]
        assert c.get("/api/health").status_code == 200  # the rest of the API is unaffected
        c.delete(f"/api/sweeps/{first.json()['id']}")
        assert c.post("/api/sweeps", json=SPEC).status_code == 202  # room again
        held.gate.set()
        assert wait_for_sweep(c, second.json()["id"])["status"] == "done"


def test_purge_removes_the_sweep_and_its_files(tmp_path, held):
    held.gate.set()
    with _client(tmp_path) as c:
        sid = c.post("/api/sweeps", json=SPEC).json()["id"]
        assert wait_for_sweep(c, sid)["status"] == "done"
        assert c.get(f"/api/sweeps/{sid}/result.csv").status_code == 200
        point = c.post(f"/api/sweeps/{sid}/points/1/design")
        assert point.status_code == 201
        files = sorted(p.name for p in (tmp_path / "sweeps").iterdir())
        assert f"{sid}.json" in files and f"{sid}.parquet" in files

        r = c.delete(f"/api/sweeps/{sid}", params={"purge": True})
        assert r.status_code == 204 and r.content == b""
        assert [p.name for p in (tmp_path / "sweeps").iterdir() if sid in p.name] == []
        assert c.get(f"/api/sweeps/{sid}").status_code == 404
        assert c.get(f"/api/sweeps/{sid}/result.csv").status_code == 404
        assert sid not in [j["id"] for j in c.get("/api/sweeps").json()["items"]]
        assert c.delete(f"/api/sweeps/{sid}", params={"purge": True}).status_code == 404
        # the design made from one of its points is the user's: it stays
        assert c.get(f"/api/designs/{point.json()['id']}").status_code == 200


def test_purge_of_a_running_sweep_cancels_it(tmp_path, held):
    with _client(tmp_path) as c:
        sid = c.post("/api/sweeps", json=SPEC).json()["id"]
        assert c.delete(f"/api/sweeps/{sid}", params={"purge": "true"}).status_code == 204
        assert c.get(f"/api/sweeps/{sid}").status_code == 404
        assert [p.name for p in (tmp_path / "sweeps").iterdir() if sid in p.name] == []


def test_finished_sweeps_expire_after_the_configured_age(tmp_path, held):
    held.gate.set()
    with _client(tmp_path) as c:
        old = c.post("/api/sweeps", json=SPEC).json()["id"]
        new = c.post("/api/sweeps", json=SPEC).json()["id"]
        for sid in (old, new):
            assert wait_for_sweep(c, sid)["status"] == "done"
    meta_file = tmp_path / "sweeps" / f"{old}.json"
    meta = json.loads(meta_file.read_text())
    meta["finished"] = (datetime.now(UTC) - timedelta(days=3)).isoformat()
    meta_file.write_text(json.dumps(meta))
    with _client(tmp_path, sweep_max_age_days=2) as c:  # a restart with a 2-day limit
        listed = [j["id"] for j in c.get("/api/sweeps").json()["items"]]
        assert listed == [new]
        assert c.get(f"/api/sweeps/{old}").status_code == 404
    assert not (tmp_path / "sweeps" / f"{old}.parquet").exists()
    assert (tmp_path / "sweeps" / f"{new}.parquet").exists()


def test_the_sweep_settings_are_bounded():
    with pytest.raises(ValueError, match="max_running_sweeps"):
        Settings(max_running_sweeps=0)
    with pytest.raises(ValueError, match="sweep_max_age_days"):
        Settings(sweep_max_age_days=-1)
