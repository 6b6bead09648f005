"""``python -m app [--host HOST] [--port PORT]``: the studio in one process.

uvicorn serves FastAPI; FastAPI's lifespan starts the viser viewer on an internal port and
relays it under ``/viewer`` so that browsers need only the one port.

``python -m app COMMAND ...`` runs a command of :mod:`app.cli` instead (``simulate``,
``export``, ``presets``; ``python -m app COMMAND --help``).
"""

from __future__ import annotations

import argparse
import ipaddress
import os
import sys

from app import __version__


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m app", description="Locomotion Studio")
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command")
    serve = sub.add_parser("serve", help="start the studio (default)")
    for p in (parser, serve):
        p.add_argument("--host", default=None, help="interface to bind (default 127.0.0.1)")
        p.add_argument("--port", type=int, default=None, help="HTTP port (default 8000)")
    from app.cli import add_commands

    add_commands(sub)
    return parser


def serve(host: str | None, port: int | None) -> int:
    # Settings are read from the environment by everything else: route CLI flags through it.
    if host is not None:
        os.environ["STUDIO_HOST"] = host
    if port is not None:
        os.environ["STUDIO_PORT"] = str(port)

    from app.api.security import BlankToken, check_token, configured_token, login_url
    from app.core.config import get_settings

    get_settings.cache_clear()
    settings = get_settings()
    try:
        check_token(settings)
    except BlankToken as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if configured_token(settings) is None and not is_loopback(settings.host):
        print(
            f"error: binding {settings.host} (not a loopback address) needs STUDIO_TOKEN: "
            "set it to a long random string, e.g. STUDIO_TOKEN=$(openssl rand -hex 24)",
            file=sys.stderr,
        )
        return 2
    if settings.dask_scheduler:
        from app.core.sweeps.cluster import SchedulerUnreachable, check_scheduler

        try:
            check_scheduler(settings.dask_scheduler)
        except SchedulerUnreachable as exc:
            print(f"error: {exc}", file=sys.stderr, flush=True)
            return 2
    shown = "127.0.0.1" if settings.host in ("0.0.0.0", "::") else settings.host
    base = f"http://{shown}:{settings.port}/"
    print(f"Locomotion Studio {__version__}: {base}", flush=True)
    login = login_url(base, settings)
    if login is not None:
        print(f"Log a browser in with: {login}", flush=True)
    from app.api.serve import serve as serve_app

    serve_app(settings)
    return 0


def is_loopback(host: str) -> bool:
    """Whether ``host`` (a bind address) is reachable from this machine only."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command in (None, "serve"):
        if args.port is not None and not 0 < args.port < 65536:
            print("error: --port must be between 1 and 65535", file=sys.stderr)
            return 2
        return serve(args.host, args.port)
    from app.cli import run

    return run(args)


if __name__ == "__main__":
    sys.exit(main())
