"""A throwaway PostgreSQL cluster for the tests: ``initdb`` + ``pg_ctl`` in a temporary
directory, listening on a free loopback port only (no Unix socket outside that directory).

PostgreSQL refuses to run as root; as root the cluster runs as the ``postgres`` system user
(made by Debian's package) or else ``nobody``. ``scripts/ensure-postgres.sh`` (``make test``)
installs Debian's ``postgresql`` when its binaries are missing.

The cluster trades durability against a crash of the *machine* for speed (``fsync=off``):
the tests kill studio processes, never the database server, and every test gets a fresh
database (``new_database``), so nothing outlives the session.
"""

from __future__ import annotations

import glob
import os
import pwd
import shutil
import socket
import subprocess
import tempfile
import uuid
from pathlib import Path

import sqlalchemy as sa

USER = "studio"  # the cluster's superuser (trust authentication on loopback)


def server_bin() -> Path | None:
    """Directory of Debian's ``initdb``/``pg_ctl`` (newest version), or None."""
    found = sorted(
        glob.glob("/usr/lib/postgresql/*/bin/initdb"),
        key=lambda p: int(Path(p).parts[-3]) if Path(p).parts[-3].isdigit() else 0,
    )
    if found:
        return Path(found[-1]).parent
    initdb = shutil.which("initdb")
    return Path(initdb).parent if initdb else None


def driver_missing() -> str | None:
    """Why the PostgreSQL driver cannot be used (None when it can)."""
    try:
        import psycopg  # noqa: F401
    except ImportError as exc:
        return f"the psycopg driver is not installed ({exc})"
    return None


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _run_as() -> pwd.struct_passwd | None:
    """The unprivileged user to run the server as when we are root (else None: ourselves)."""
    if os.geteuid() != 0:
        return None
    for name in ("postgres", "nobody"):
        try:
            return pwd.getpwnam(name)
        except KeyError:
            continue
    raise RuntimeError("running as root and there is neither a 'postgres' nor a 'nobody' user")


class PostgresCluster:
    """``start()`` → a server on ``127.0.0.1:port``; ``new_database()`` → a SQLAlchemy URL of
    a database made for one test; ``stop()`` stops it and removes its directory."""

    def __init__(self) -> None:
        bindir = server_bin()
        if bindir is None:
            raise RuntimeError("PostgreSQL's initdb/pg_ctl are not installed")
        self.bindir = bindir
        self.root = Path(tempfile.mkdtemp(prefix="studio-pg-"))
        self.data = self.root / "data"
        self.log = self.root / "server.log"
        self.port = 0
        self._user = _run_as()

    def _cmd(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        kwargs = {}
        if self._user is not None:
            kwargs = {"user": self._user.pw_uid, "group": self._user.pw_gid, "extra_groups": []}
        env = {"PATH": os.environ.get("PATH", ""), "LC_ALL": "C", "HOME": str(self.root)}
        return subprocess.run(
            args, cwd=self.root, env=env, capture_output=True, text=True, check=check,
            timeout=120, **kwargs,
        )  # fmt: skip

    def start(self) -> PostgresCluster:
        if self._user is not None:
            os.chown(self.root, self._user.pw_uid, self._user.pw_gid)
        init = self._cmd(
            str(self.bindir / "initdb"), "-D", str(self.data), "-U", USER,
            "--auth=trust", "-E", "UTF8", "--locale=C", check=False,
        )  # fmt: skip
        if init.returncode != 0:
            raise RuntimeError(f"initdb failed: {init.stderr.strip() or init.stdout.strip()}")
        for _attempt in range(3):  # the free port may be taken between the probe and the bind
            self.port = _free_port()
            options = (
                f"-c listen_addresses=127.0.0.1 -c port={self.port} "
                f"-c unix_socket_directories={self.root} -c fsync=off "
                "-c full_page_writes=off -c max_connections=200 -c shared_buffers=32MB"
            )
            started = self._cmd(
                str(self.bindir / "pg_ctl"), "-D", str(self.data), "-l", str(self.log),
                "-o", options, "-w", "-t", "60", "start", check=False,
            )  # fmt: skip
            if started.returncode == 0:
                return self
        tail = self.log.read_text(errors="replace")[-2000:] if self.log.exists() else ""
        raise RuntimeError(f"pg_ctl start failed: {started.stderr.strip()}\n{tail}")

    def url(self, database: str = "postgres") -> str:
        return f"postgresql+psycopg://{USER}@127.0.0.1:{self.port}/{database}"

    def new_database(self) -> str:
        """A fresh, empty database; its URL."""
        name = f"t_{uuid.uuid4().hex[:16]}"
        engine = sa.create_engine(self.url(), isolation_level="AUTOCOMMIT")
        try:
            with engine.connect() as conn:
                conn.exec_driver_sql(f'CREATE DATABASE "{name}" TEMPLATE template0')
        finally:
            engine.dispose()
        return self.url(name)

    def drop_database(self, url: str) -> None:
        """Remove a database made by :meth:`new_database` (its connections are ended)."""
        name = sa.make_url(url).database
        engine = sa.create_engine(self.url(), isolation_level="AUTOCOMMIT")
        try:
            with engine.connect() as conn:
                conn.exec_driver_sql(f'DROP DATABASE IF EXISTS "{name}" WITH (FORCE)')
        finally:
            engine.dispose()

    def stop(self) -> None:
        if self.data.exists():
            self._cmd(
                str(self.bindir / "pg_ctl"), "-D", str(self.data), "-m", "immediate", "-w",
                "stop", check=False,
            )  # fmt: skip
        shutil.rmtree(self.root, ignore_errors=True)
