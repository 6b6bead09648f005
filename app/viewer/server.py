"""``StudioViewer``: the viser server inside the studio process and its sessions.

Lifecycle (driven by FastAPI's lifespan): ``start()`` binds viser to 127.0.0.1 on
``settings.viser_port`` (0 = any free port; browsers reach it only through the relay in
``app.api.routes.viewer``), ``port`` is the port actually bound, ``stop()`` closes every
session and the server. The port refuses any connection without this viewer's secret
(:mod:`app.viewer.internal_port`); ``upstream_headers()`` carry it, for the relay.

Each connected browser gets a :class:`~app.viewer.session.StudioSession` built from the
design named by its websocket path (see ``app.viewer.routing``). Connect and disconnect
callbacks are ``async`` so that viser runs them in order on its event loop: a disconnect
can never overtake the connect of the same client. They only register/close the session;
building it (which reads the repository and sends the scene) runs on a worker thread.
"""

from __future__ import annotations

import logging
import threading

import viser

from app.core.config import Settings
from app.core.designs import DesignRepository
from app.viewer.client_rendering import configure_client_rendering
from app.viewer.internal_port import InternalPort
from app.viewer.routing import design_id_from_path, request_path_of, software_webgl_from_path
from app.viewer.session import StudioSession

log = logging.getLogger(__name__)


class StudioViewer:
    def __init__(self, *, settings: Settings, designs: DesignRepository) -> None:
        self.settings = settings
        self.designs = designs
        self._server: viser.ViserServer | None = None
        self._sessions: dict[int, StudioSession] = {}
        self._lock = threading.Lock()
        self._internal_port = InternalPort()

    # -- lifecycle -----------------------------------------------------------------------

    def start(self) -> None:
        if self._server is not None:
            return
        server = self._internal_port.start_viser(
            port=self.settings.viser_port,
            label="Locomotion Studio",
            verbose=False,
        )
        # Shared defaults only; everything design-specific is per client.
        server.scene.set_up_direction("+z")
        server.scene.world_axes.visible = False
        server.initial_camera.position = (0.55, -0.75, 0.55)
        server.initial_camera.look_at = (0.0, 0.05, 0.05)
        server.on_client_connect(self._on_connect)
        server.on_client_disconnect(self._on_disconnect)
        self._server = server

    def stop(self) -> None:
        server, self._server = self._server, None
        with self._lock:
            sessions = list(self._sessions.values())
            self._sessions.clear()
        for session in sessions:
            session.close()
        if server is not None:
            server.stop()

    @property
    def port(self) -> int:
        if self._server is None:
            raise RuntimeError("the viewer is not running")
        return self._server.get_port()

    def upstream_headers(self) -> dict[str, str]:
        """The headers a connection to ``port`` needs (the relay's, and the tests')."""
        return self._internal_port.headers()

    @property
    def server(self) -> viser.ViserServer:
        if self._server is None:
            raise RuntimeError("the viewer is not running")
        return self._server

    @property
    def running(self) -> bool:
        return self._server is not None

    # -- sessions ------------------------------------------------------------------------

    def sessions(self) -> dict[int, StudioSession]:
        with self._lock:
            return dict(self._sessions)

    def session(self, client_id: int) -> StudioSession | None:
        with self._lock:
            return self._sessions.get(client_id)

    async def _on_connect(self, client: viser.ClientHandle) -> None:
        server = self._server
        if server is None:
            return
        path = request_path_of(server, client.client_id)
        # before the session's scene: the browser's first frames are drawn as they stay
        configure_client_rendering(client, software_webgl=software_webgl_from_path(path))
        session = StudioSession(
            client,
            designs=self.designs,
            settings=self.settings,
            design_id=design_id_from_path(path),
        )
        with self._lock:
            self._sessions[client.client_id] = session
        threading.Thread(
            target=session.build, name=f"studio-build-{client.client_id}", daemon=True
        ).start()

    async def _on_disconnect(self, client: viser.ClientHandle) -> None:
        with self._lock:
            session = self._sessions.pop(client.client_id, None)
        if session is not None:
            session.close()
