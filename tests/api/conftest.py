from __future__ import annotations

import time

import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings


@pytest.fixture(autouse=True)
def _own_data_dir(tmp_path, monkeypatch):
    # Apps a test makes itself (Settings() read from the environment) get their own database.
    monkeypatch.setenv("STUDIO_DATA_DIR", str(tmp_path / "data"))


@pytest.fixture(scope="module")
def client(tmp_path_factory) -> TestClient:
    # The viewer is exercised by tests/viewer and tests/browser; API tests need no viser server.
    settings = Settings(
        viewer_enabled=False,
        max_request_bytes=256 * 1024,
        data_dir=tmp_path_factory.mktemp("api-data"),
    )
    with TestClient(create_app(settings)) as c:
        yield c


@pytest.fixture(scope="module")
def db_client(module_database_url, tmp_path_factory) -> TestClient:
    """``client`` on each database back-end (SQLite, PostgreSQL): the design-store tests
    override ``client`` with this one."""
    settings = Settings(
        viewer_enabled=False,
        max_request_bytes=256 * 1024,
        data_dir=tmp_path_factory.mktemp("api-data"),
        database_url=module_database_url,
    )
    with TestClient(create_app(settings)) as c:
        yield c


def field_of(response) -> list:
    """The `loc` of the first validation error, for asserting which field a 422 names."""
    return response.json()["detail"][0]["loc"]


def wait_for_sweep(client, sweep_id: str, timeout: float = 60) -> dict:
    """The sweep's status body once it is no longer queued or running (or at ``timeout``)."""
    deadline = time.monotonic() + timeout
    while True:
        body = client.get(f"/api/sweeps/{sweep_id}").json()
        if body["status"] not in ("queued", "running") or time.monotonic() > deadline:
            return body
        time.sleep(0.05)
