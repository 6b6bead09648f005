"""Two studio processes (``python -m app`` on two ports) on one live PostgreSQL and one shared
sweeps directory, as a team runs them behind a proxy: designs saved through one are read
through the other, saves racing from one revision through both have exactly one winner, the
landing page's list (``GET /api/designs``) shows the designs of both, and a sweep started on
one is reported, read, cancelled and purged through the other."""

from __future__ import annotations

import threading
import time

import pytest

from tests.support.studio import StudioProcess

pytestmark = pytest.mark.cluster

SWEEP = {
    "family": "sqr",
    "parameters": {"shell.R1": {"grid": [0.12, 0.16, 6]}},
    "analyses": ["sqr"],
}
LONG_SWEEP = {
    "parameters": {"elbow.bend_radius": {"grid": [0.2, 0.6, 4000]}},
    "analyses": ["elbow"],
}


@pytest.fixture
def team(tmp_path, postgres_url):
    """Studios ``a`` and ``b``: own data directories, one database, one sweeps directory."""
    shared = {"database_url": postgres_url, "sweeps_dir": str(tmp_path / "shared-sweeps")}
    a = StudioProcess(data_dir=str(tmp_path / "a"), **shared)
    try:
        b = StudioProcess(data_dir=str(tmp_path / "b"), **shared)
    except BaseException:
        a.stop()
        raise
    yield a, b
    a.stop()
    b.stop()


def _race(a: StudioProcess, b: StudioProcess, design: dict, rounds: int) -> list[list[int]]:
    """Each round both studios save ``design`` from its current revision at the same moment."""
    outcomes = []
    revision = design["revision"]
    for k in range(rounds):
        barrier = threading.Barrier(2)
        results: dict[str, tuple[int, dict]] = {}

        def save(name, studio, rev=revision, k=k, barrier=barrier, results=results) -> None:
            barrier.wait(30)
            body = {"revision": rev, "notes": f"{name} {k}"}
            results[name] = studio.request("PUT", f"/api/designs/{design['id']}", body)

        threads = [threading.Thread(target=save, args=(n, s)) for n, s in (("a", a), ("b", b))]
        for t in threads:
            t.start()
        for t in threads:
            t.join(60)
        codes = sorted(status for status, _ in results.values())
        outcomes.append(codes)
        assert codes == [200, 409], results
        (winner,) = [body for status, body in results.values() if status == 200]
        (loser,) = [body for status, body in results.values() if status == 409]
        assert winner["revision"] == revision + 1
        assert loser["detail"][0]["ctx"]["current_revision"] == revision + 1
        revision += 1
        for studio in (a, b):  # both read the winner's save
            status, now = studio.request("GET", f"/api/designs/{design['id']}")
            assert status == 200 and now["notes"] == winner["notes"]
    return outcomes


def test_two_studios_share_designs_with_one_winner_per_revision(team):
    a, b = team
    status, made = a.request("POST", "/api/designs", {"name": "made on a"})
    assert status == 201
    status, seen = b.request("GET", f"/api/designs/{made['id']}")
    assert status == 200 and seen == made
    status, other = b.request("POST", "/api/designs", {"name": "made on b", "family": "sqr"})
    assert status == 201

    outcomes = _race(a, b, made, rounds=6)
    assert outcomes == [[200, 409]] * 6
    status, history = b.request("GET", f"/api/designs/{made['id']}/revisions?limit=50")
    assert history["total"] == 7  # one revision per winning save, none lost, none doubled

    for studio in (a, b):  # the landing page's list, through either
        status, listed = studio.request("GET", "/api/designs?limit=50")
        assert status == 200
        assert {d["id"] for d in listed["items"]} == {made["id"], other["id"]}
        assert listed["total"] == 2


def _wait(studio: StudioProcess, sid: str, until, timeout: float = 120) -> dict:
    deadline = time.monotonic() + timeout
    while True:
        status, body = studio.request("GET", f"/api/sweeps/{sid}")
        assert status == 200, body
        if until(body) or time.monotonic() > deadline:
            return body
        time.sleep(0.2)


def test_a_sweep_on_one_studio_is_reported_through_the_other(team):
    a, b = team
    status, created = a.request("POST", "/api/sweeps", SWEEP)
    assert status == 202
    sid = created["id"]
    done = _wait(b, sid, lambda s: s["status"] not in ("queued", "running"))
    assert done["status"] == "done" and done["rows_total"] == 6
    status, on_a = a.request("GET", f"/api/sweeps/{sid}")
    assert on_a["rows"] == done["rows"]
    status, csv = b.request("GET", f"/api/sweeps/{sid}/result.csv")
    assert status == 200 and len(csv.strip().splitlines()) == 7
    assert sid in [j["id"] for j in b.request("GET", "/api/sweeps")[1]["items"]]

    # a long sweep of a, cancelled through b: a stops it and both report it cancelled
    status, created = a.request("POST", "/api/sweeps", LONG_SWEEP)
    assert status == 202
    long_id = created["id"]
    _wait(b, long_id, lambda s: s["status"] == "running")
    status, cancelled = b.request("DELETE", f"/api/sweeps/{long_id}")
    assert status == 200 and cancelled["status"] == "cancelled"
    after = _wait(a, long_id, lambda s: s["status"] != "running", timeout=10)
    assert after["status"] == "cancelled" and after["progress"]["done"] < 4000

    # purged through b: gone for a too
    status, _ = b.request("DELETE", f"/api/sweeps/{sid}?purge=true")
    assert status == 204
    assert a.request("GET", f"/api/sweeps/{sid}")[0] == 404
    assert a.request("GET", f"/api/sweeps/{sid}/result.parquet")[0] == 404
