"""Work that can take long stays off the event loop, so that cheap routes answer meanwhile: a
large body's strict parsing and checking, a design file's import, and the store reads of
async routes (the viewer relay's design lookup, the optimiser's design). Shown by ordering
and by thread, not by timing: a large body's check is held until /api/health has answered,
and each of these runs where no event loop is running."""

from __future__ import annotations

import asyncio
import json
import threading

import pytest
from starlette.websockets import WebSocketDisconnect

import app.api.requests as strict_requests
from app.api.routes import designs as design_routes
from app.api.routes import optimize as optimize_routes

WAIT_S = 30  # how long a held check waits for /api/health before the test fails (a bound)


def _on_a_loop() -> bool:
    try:
        asyncio.get_running_loop()
    except RuntimeError:
        return False
    return True


def _recording(monkeypatch, module, name: str, calls: list[bool], hold=None):
    original = getattr(module, name)

    def wrapper(*args, **kwargs):
        calls.append(_on_a_loop())
        if hold is not None:
            hold()
        return original(*args, **kwargs)

    monkeypatch.setattr(module, name, wrapper)


def test_a_large_body_does_not_hold_up_health(client, monkeypatch):
    started, health_answered = threading.Event(), threading.Event()
    waited: list[bool] = []

    def hold() -> None:
        started.set()
        waited.append(health_answered.wait(WAIT_S))

    on_loop: list[bool] = []
    _recording(monkeypatch, strict_requests, "_strict_errors", on_loop, hold)
    notes = "x" * (strict_requests.OFF_LOOP_BYTES + 1)  # JSON to check; too long a note (422)
    answers: list[int] = []
    big = threading.Thread(
        target=lambda: answers.append(
            client.post("/api/designs", json={"name": "big", "notes": notes}).status_code
        )
    )
    big.start()
    try:
        assert started.wait(WAIT_S), "the large body's check did not start"
        assert client.get("/api/health").status_code == 200  # answered while the check waits
        health_answered.set()
    finally:
        health_answered.set()
        big.join(WAIT_S * 3)
    assert waited == [True] and on_loop == [False]
    assert answers == [422]  # and the body is still judged as before


def test_a_small_body_is_checked_in_place(client, monkeypatch):
    on_loop: list[bool] = []
    _recording(monkeypatch, strict_requests, "_strict_errors", on_loop)
    r = client.post("/api/designs", json={"name": "small", "notes": "n"})
    assert r.status_code == 201 and on_loop == [True]  # a hop would cost more than the check


def test_strict_types_still_apply_to_a_large_body(client):
    body = {"name": "big", "notes": "x" * strict_requests.OFF_LOOP_BYTES, "family": True}
    r = client.post(
        "/api/designs", content=json.dumps(body), headers={"content-type": "application/json"}
    )
    assert r.status_code == 422


def test_an_import_is_read_off_the_loop(client, monkeypatch):
    on_loop: list[bool] = []
    _recording(monkeypatch, design_routes, "_read_file", on_loop)
    design = client.post("/api/designs", json={"name": "exported"}).json()
    exported = client.get(f"/api/designs/{design['id']}/export").json()
    r = client.post("/api/designs/import", json=exported)
    assert r.status_code == 201 and r.json()["name"] == "exported" and on_loop == [False]


def test_the_optimiser_reads_its_design_off_the_loop(client, monkeypatch):
    on_loop: list[bool] = []
    _recording(monkeypatch, optimize_routes, "_stored", on_loop)
    body = {
        "design_id": "none-such",
        "variables": {"mechanism.arm_length": {"lo": 0.05, "hi": 0.1}},
        "objective": "envelope.round_min_diameter",
        "max_evaluations": 2,
    }
    r = client.post("/api/optimize", json=body)
    assert r.status_code == 404 and on_loop == [False]


def test_the_relay_looks_its_design_up_off_the_loop(client, monkeypatch):
    from app.api.routes import viewer as viewer_routes

    on_loop: list[bool] = []
    _recording(monkeypatch, viewer_routes, "_design_name", on_loop)
    with pytest.raises(WebSocketDisconnect) as closed:  # no such design: refused
        with client.websocket_connect("/viewer/0123456789abcdef") as ws:
            ws.receive()
    assert closed.value.code == 4404 and on_loop == [False]
