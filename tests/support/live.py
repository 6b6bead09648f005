"""The studio running in this process, for the relay and browser tests and the benchmarks.

:func:`serve_app` runs the real app (uvicorn + FastAPI + the viewer, as ``make run`` does) on
a free local port in a thread; :func:`sqlite_viewer` runs the viewer alone (viser on port 0)
with its designs in a temporary SQLite store, as in production. Both remove the temporary
data they made when they end.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import socket
import tempfile
import threading
import time
import urllib.error
import urllib.request
from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from app.core.config import Settings

if TYPE_CHECKING:
    from fastapi import FastAPI

    from app.core.storage import SqlDesignRepository
    from app.viewer.server import StudioViewer


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class LiveApp:
    app: FastAPI
    base_url: str
    port: int

    @property
    def viewer(self) -> Any:
        return self.app.state.viewer

    def request(self, method: str, path: str, body: Any = None) -> tuple[int, Any]:
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(
            self.base_url + path,
            data=data,
            method=method,
            headers={"Content-Type": "application/json"},
        )
        try:
            with urllib.request.urlopen(req, timeout=10) as r:
                raw = r.read()
                status = r.status
                ctype = r.headers.get("Content-Type", "")
        except urllib.error.HTTPError as e:
            raw, status, ctype = e.read(), e.code, e.headers.get("Content-Type", "")
        return status, (json.loads(raw) if "json" in ctype else raw.decode())

    def create_design(self, name: str = "Test design", preset: str = "paper-section-8") -> dict:
        status, body = self.request(
            "POST", "/api/designs", {"name": name, "family": "tracked", "preset": preset}
        )
        assert status == 201, body
        return body


@contextlib.contextmanager
def serve_app(settings: Settings | None = None, timeout: float = 60.0) -> Iterator[LiveApp]:
    """The studio app on ``127.0.0.1`` (its own database in a temporary directory unless
    ``settings`` say otherwise) until the ``with`` block ends."""
    import uvicorn

    from app.api.limits import server_limits
    from app.api.main import create_app  # the app imports the viewer: not at module level

    port = free_port()
    data_dir = None
    if settings is None:  # a database of its own, removed afterwards
        data_dir = tempfile.mkdtemp(prefix="studio-live-")
        settings = Settings(port=port, viewer_enabled=True, data_dir=data_dir)
    app = create_app(settings)
    config = uvicorn.Config(
        app,
        host="127.0.0.1",
        port=port,
        log_level="warning",
        **server_limits(settings),
        lifespan="on",
    )
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, name="studio-uvicorn", daemon=True)
    thread.start()
    try:
        deadline = time.monotonic() + timeout
        while not server.started:
            if not thread.is_alive() or time.monotonic() > deadline:
                raise RuntimeError("the studio app did not start")
            time.sleep(0.02)
        yield LiveApp(app=app, base_url=f"http://127.0.0.1:{port}", port=port)
    finally:
        server.should_exit = True
        thread.join(15)
        if thread.is_alive():
            server.force_exit = True
            thread.join(5)
        if data_dir is not None:
            shutil.rmtree(data_dir, ignore_errors=True)


@contextlib.contextmanager
def sqlite_viewer(
    prefix: str = "studio-viewer-",
) -> Iterator[tuple[StudioViewer, SqlDesignRepository]]:
    """A started :class:`~app.viewer.server.StudioViewer` (viser on a free port) and its
    design store, SQLite in a temporary directory; both closed and removed afterwards."""
    from app.core.storage import SqlDesignRepository
    from app.viewer.server import StudioViewer

    data = tempfile.mkdtemp(prefix=prefix)
    repo = SqlDesignRepository.open(f"sqlite:///{data}/designs.sqlite")
    try:
        viewer = StudioViewer(settings=Settings(viser_port=0), designs=repo)
        viewer.start()
        try:
            yield viewer, repo
        finally:
            viewer.stop()
    finally:
        close = getattr(repo, "close", None)
        if close is not None:
            close()
        shutil.rmtree(data, ignore_errors=True)
