"""Which design a browser session shows: the design id travels in the websocket's path.

The browser never talks to viser's port. The studio page ``/studio/{id}`` embeds
``/viewer/{id}/`` (viser's bundled client, served by FastAPI), and viser's client derives its
websocket URL from the page URL without query string or trailing slash, so it connects to
``ws://HOST:PORT/viewer/{id}`` - a FastAPI route that relays the connection to viser. The
relay opens the upstream connection at ``ws://127.0.0.1:VISER_PORT/design/{id}``: viser
accepts websocket upgrades on any path, and the path of the request that opened a
connection stays readable on viser's side for the life of that connection. When viser
announces the client (``on_client_connect``), the studio reads that path back
(:func:`request_path_of`) and builds the client's scene from the stored design.

Why this and not the alternatives:

* The mapping travels with the connection itself, so there is no shared table keyed by
  something else (ports, timestamps) that two tabs opening at once could mix up.
* ``localStorage`` (``client.local_storage``) is shared by all tabs of the origin: two tabs
  opening different designs at the same moment can read each other's key.
* A reload is a new websocket, hence a new client with the same path: the session is rebuilt
  from the repository, where every edit was saved.

The studio page also says, in the websocket's query string (``?webgl=software``), when the
browser has no GPU (software WebGL): the relay passes it on to the upstream connection and the
viewer draws that client's scene more cheaply (:mod:`app.viewer.client_rendering`).

The one cost: viser keeps the request of a live connection in a private attribute
(``WebsockServer._live_connections[client_id].request``). viser is pinned (1.1.1) and
``tests/viewer`` checks this path end to end, so an upgrade that moves it fails loudly.
"""

from __future__ import annotations

import re
from urllib.parse import parse_qs, quote, unquote, urlsplit

import viser

#: Browser-facing prefix: ``/viewer/{design_id}/`` serves the client, ``/viewer/{design_id}``
#: is its websocket.
VIEWER_PREFIX = "/viewer"
#: Path prefix of the relay's upstream connection to viser.
UPSTREAM_PREFIX = "/design/"
#: Query parameter and value saying the browser renders with software WebGL (no GPU).
WEBGL_PARAM = "webgl"
SOFTWARE_WEBGL = "software"

# Design ids are UUID4 hex strings; accept a little more (any id made of URL-safe
# characters) so that a repository with other ids keeps working, but nothing that could
# change the meaning of a URL path.
_DESIGN_ID = re.compile(r"^[A-Za-z0-9_-]{1,100}$")


def is_valid_design_id(design_id: str) -> bool:
    return bool(_DESIGN_ID.match(design_id))


def viewer_page_path(design_id: str) -> str:
    """The viewer client page for a design (what the studio page's iframe loads)."""
    return f"{VIEWER_PREFIX}/{quote(design_id, safe='')}/"


def upstream_path(design_id: str, *, software_webgl: bool = False) -> str:
    """The path the relay uses for its connection to viser (with the browser's software
    WebGL flag, if set)."""
    if not is_valid_design_id(design_id):
        raise ValueError(f"not a valid design id: {design_id!r}")
    query = f"?{WEBGL_PARAM}={SOFTWARE_WEBGL}" if software_webgl else ""
    return UPSTREAM_PREFIX + design_id + query


def software_webgl_from_path(path: str | None) -> bool:
    """Whether the connection's path says the browser renders with software WebGL."""
    if not path:
        return False
    return parse_qs(urlsplit(path).query).get(WEBGL_PARAM) == [SOFTWARE_WEBGL]


def design_id_from_path(path: str | None) -> str | None:
    """Inverse of :func:`upstream_path`; ``None`` for any other path (e.g. a direct visit)."""
    if not path:
        return None
    path = unquote(urlsplit(path).path)
    if not path.startswith(UPSTREAM_PREFIX):
        return None
    design_id = path[len(UPSTREAM_PREFIX) :].rstrip("/")
    return design_id if is_valid_design_id(design_id) else None


def request_path_of(server: viser.ViserServer, client_id: int) -> str | None:
    """Path of the websocket request that opened ``client_id``'s connection, if still open."""
    websock = server._websock_server  # viser 1.1.1 internals, see the module docstring
    connection = websock._live_connections.get(client_id)
    if connection is None:
        return None
    request = getattr(connection, "request", None)
    return getattr(request, "path", None)
