"""Sweep jobs on disk: one directory shared by every studio process that mounts it.

Per job ``<id>.json`` (its metadata: spec, status, progress, owner, heartbeat, ...), while it
runs ``<id>.parts/part-<k>.parquet`` (rows completed since the previous part), once it ends
``<id>.parquet`` (all its rows; the parts are then removed). Every file is written to a
temporary name and renamed, so a reader in another process sees a whole file or the previous
one. ``<id>.cancel`` / ``<id>.purge`` are requests from another process to the one running
the job; ``<id>.lock`` is an advisory lock (``flock``) for read-change-write steps that
several processes may take at once (recovering an interrupted job, remembering a point's
design).

Finished results stay on disk only: :meth:`JobStore.table` reads them on demand and keeps
the last one read (one table), so memory does not grow with the number of finished jobs.
"""

from __future__ import annotations

import fcntl
import json
import logging
import re
import shutil
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from app.core.sweeps.results import Table

log = logging.getLogger(__name__)

JOB_ID = re.compile(r"^[A-Za-z0-9_-]{1,100}$")
MARKERS = ("cancel", "purge")


def valid_id(job_id: str) -> bool:
    """Job ids name files: letters, digits, ``_`` and ``-`` only (never a path)."""
    return bool(JOB_ID.match(job_id))


def _version(path: Path) -> tuple[int, int, int]:
    """Changes whenever the file is replaced (a rename gives a new inode) or rewritten."""
    st = path.stat()
    return st.st_ino, st.st_mtime_ns, st.st_size


class _FileLock:
    def __init__(self) -> None:
        self.rlock = threading.RLock()
        self.depth = 0
        self.file: Any = None


class JobStore:
    """The files of the jobs in ``directory`` (made if missing)."""

    def __init__(self, directory: Path | str):
        self.dir = Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)
        self._meta_cache: dict[str, tuple[tuple, dict[str, Any]]] = {}
        self._table_cache: tuple[tuple, Table] | None = None
        self._file_locks: dict[str, _FileLock] = {}
        self._lock = threading.Lock()

    # ------------------------------------------------------------------ paths
    def meta_path(self, job_id: str) -> Path:
        return self.dir / f"{job_id}.json"

    def final_path(self, job_id: str) -> Path:
        return self.dir / f"{job_id}.parquet"

    def parts_dir(self, job_id: str) -> Path:
        return self.dir / f"{job_id}.parts"

    def part_files(self, job_id: str) -> list[Path]:
        d = self.parts_dir(job_id)
        return sorted(d.glob("part-*.parquet")) if d.is_dir() else []

    # ------------------------------------------------------------------ metadata
    def ids(self) -> list[str]:
        return sorted(f.name[: -len(".json")] for f in self.dir.glob("*.json"))

    def read(self, job_id: str) -> dict[str, Any] | None:
        """The job's metadata as last written by any process (None: no such job, or its
        file is damaged - logged, and the job is not listed)."""
        path = self.meta_path(job_id)
        try:
            mtime = _version(path)
        except OSError:
            return None
        with self._lock:
            cached = self._meta_cache.get(job_id)
        if cached is not None and cached[0] == mtime:
            return cached[1]
        try:
            meta = json.loads(path.read_text())
            if not isinstance(meta, dict):
                raise ValueError("not an object")
        except (OSError, ValueError):
            log.warning("skipping unreadable sweep job file %s", path)
            return None
        with self._lock:
            self._meta_cache[job_id] = (mtime, meta)
        return meta

    def write(self, meta: dict[str, Any]) -> None:
        job_id = meta["id"]
        tmp = self.dir / f"{job_id}.json.tmp"
        tmp.write_text(json.dumps(meta))
        tmp.replace(self.meta_path(job_id))

    # ------------------------------------------------------------------ rows
    def write_part(self, job_id: str, k: int, table: Table, rows) -> None:  # type: ignore[no-untyped-def]
        d = self.parts_dir(job_id)
        d.mkdir(exist_ok=True)
        tmp = d / f"part-{k:06d}.parquet.tmp"
        table.to_parquet(tmp, rows=rows)
        tmp.replace(d / f"part-{k:06d}.parquet")

    def write_final(self, job_id: str, table: Table) -> None:
        """All done rows as ``<id>.parquet``; then the parts are removed."""
        tmp = self.dir / f"{job_id}.parquet.tmp"
        table.to_parquet(tmp)
        tmp.replace(self.final_path(job_id))
        shutil.rmtree(self.parts_dir(job_id), ignore_errors=True)

    def table(
        self, job_id: str, parameters: list[str], columns: dict[str, str], total: int
    ) -> Table | None:
        """The job's stored rows (its Parquet file, else the parts written so far; None:
        no rows stored yet). The last table read is kept for the next request."""
        final = self.final_path(job_id)
        source: Path | list[Path] | None = final if final.exists() else None
        if source is None:
            source = self.part_files(job_id) or None
        if source is None:
            return None
        files = [source] if isinstance(source, Path) else source
        try:
            key = (job_id, tuple((f.name, *_version(f)) for f in files))
        except OSError:  # merged or removed meanwhile: read again
            return self.table(job_id, parameters, columns, total) if final.exists() else None
        with self._lock:
            cached = self._table_cache
        if cached is not None and cached[0] == key:
            return cached[1]
        try:
            table = Table.from_parquet(source, parameters, columns, total)
        except FileNotFoundError:  # the parts were merged into the final file meanwhile
            if source is final or not final.exists():
                raise
            return self.table(job_id, parameters, columns, total)
        with self._lock:
            self._table_cache = (key, table)
        return table

    # ------------------------------------------------------------------ requests, locks
    def mark(self, job_id: str, kind: str) -> None:
        assert kind in MARKERS
        (self.dir / f"{job_id}.{kind}").touch()

    def marked(self, job_id: str, kind: str) -> bool:
        return (self.dir / f"{job_id}.{kind}").exists()

    def acquire(self, job_id: str) -> None:
        """Take the job's lock, across threads and processes (``flock`` on ``<id>.lock``);
        re-entrant in the thread that holds it. Release with :meth:`release`."""
        with self._lock:
            entry = self._file_locks.setdefault(job_id, _FileLock())
        entry.rlock.acquire()
        try:
            if entry.depth == 0:
                entry.file = open(self.dir / f"{job_id}.lock", "a")  # noqa: SIM115
                fcntl.flock(entry.file, fcntl.LOCK_EX)
            entry.depth += 1
        except BaseException:
            entry.rlock.release()
            raise

    def release(self, job_id: str) -> None:
        with self._lock:
            entry = self._file_locks[job_id]
        entry.depth -= 1
        if entry.depth == 0 and entry.file is not None:
            fcntl.flock(entry.file, fcntl.LOCK_UN)
            entry.file.close()
            entry.file = None
        entry.rlock.release()

    @contextmanager
    def locked(self, job_id: str) -> Iterator[None]:
        """:meth:`acquire` ... :meth:`release` around a block."""
        self.acquire(job_id)
        try:
            yield
        finally:
            self.release(job_id)

    def delete(self, job_id: str) -> None:
        """Remove every file of the job, its metadata last (so it stays listed until its rows
        are gone)."""
        shutil.rmtree(self.parts_dir(job_id), ignore_errors=True)
        for path in (
            self.final_path(job_id),
            *(self.dir / f"{job_id}.{kind}" for kind in MARKERS),
            self.meta_path(job_id),
            self.dir / f"{job_id}.lock",
        ):
            path.unlink(missing_ok=True)
        with self._lock:
            self._meta_cache.pop(job_id, None)
            if self._table_cache is not None and self._table_cache[0][0] == job_id:
                self._table_cache = None
