"""Sweeps as background jobs: status, progress, partial rows, cancel, limits, purge, expiry.

Jobs live in a directory (``Settings.sweeps_dir``, default ``<data_dir>/sweeps``; the files
are described in :mod:`app.core.sweeps.job_store`) that several studio processes may share:
each job runs in the process that accepted it, and any process reports it, its progress and
its rows from the files (the JSON is rewritten at most once a second while it runs, the rows
appended as Parquet parts at most every ``FLUSH_S`` seconds). A cancel or purge of a job that
another process runs is left as a request file that the running process acts on within a
tick. A job still ``queued``/``running`` on disk whose process is gone (same host: the
process no longer exists; elsewhere: no heartbeat for ``STALE_S``) was cut by a stop of its
server and is reported ``failed`` ("interrupted"), with the rows of its parts.

Limits: a process runs at most ``max_running`` jobs at once; up to ``max_queued`` more wait
(``queued``) for a free slot; beyond that :meth:`JobManager.submit` raises :class:`JobsFull`.
Finished jobs are not kept in memory: their rows are read from disk on demand. Jobs that
finished longer than ``max_age_s`` ago are deleted with their files.

A job runs in a thread: the vectorized analyses (``Analysis.batch``: fit, drives) in-process
in blocks, then the per-point analyses in chunks on the executor
(``app.core.sweeps.executor``; the chunks of a broken local pool run again on a fresh one).
Cancel sets an event the thread checks at least every 50 ms; pending chunks are cancelled and
the rows done so far are kept.
"""

from __future__ import annotations

import logging
import math
import os
import socket
import threading
import time
import uuid
import weakref
from collections import deque
from concurrent.futures.process import BrokenProcessPool
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from app.core.sweeps.analyses import ANALYSES, output_columns, run_chunk
from app.core.sweeps.job_store import JobStore, valid_id
from app.core.sweeps.results import Table
from app.core.sweeps.spec import SweepPlan, SweepSpec, plain

log = logging.getLogger(__name__)

STATUSES = ("queued", "running", "done", "failed", "cancelled")
VECTOR_BLOCK = 20_000
POLL_S = 0.05
FLUSH_S = 1.0
"""Completed rows are appended to the job's parts at most this often (seconds)."""
POOL_RESTARTS = 2
"""Times a job starts a fresh local process pool after a worker process died."""
CANCEL_WAIT_S = 5.0
"""A cancel waits this long at most for the job to stop (it checks every ``POLL_S``, but
starting a process pool, for one, cannot be interrupted)."""
HEARTBEAT_S = 1.0
"""A queued or running job's JSON is rewritten at least this often (its heartbeat)."""
STALE_S = 30.0
"""A job of another host whose heartbeat is older than this was cut by a stop."""
EXPIRE_EVERY_S = 600.0
"""How often (at most) finished jobs are checked against their maximum age."""
HOST = socket.gethostname()
_LIVE: weakref.WeakValueDictionary[str, JobManager] = weakref.WeakValueDictionary()


class JobNotFound(KeyError):
    pass


class JobsFull(Exception):
    """The process already runs and queues as many sweeps as it may."""

    def __init__(self, running: int, queued: int, retry_after_s: int):
        super().__init__(
            f"too many sweeps: {running} running and {queued} queued, the most this server "
            "takes; retry when one has finished, or cancel one"
        )
        self.retry_after_s = retry_after_s


def _stored_points(meta: dict[str, Any] | None) -> dict[int, str]:
    points = (meta or {}).get("point_designs") or {}
    if not isinstance(points, dict):
        return {}
    return {int(k): v for k, v in points.items() if isinstance(v, str) and str(k).isdigit()}


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _now() -> str:
    return datetime.now(UTC).isoformat()


def _int_or_none(value: Any) -> int | None:
    return value if isinstance(value, int) and not isinstance(value, bool) else None


class SweepJob:
    """One sweep.  ``base_doc`` is the design document swept (``SweepPlan.base_doc``: the
    stored design or the family's default, with ``fixed`` applied) and ``design_revision``
    the revision of the stored design it was (None without ``design_id``); both None for a
    job stored before they were kept.  ``point_designs``: point index → id of the design
    made for that point (``app.core.sweeps.points``)."""

    def __init__(
        self,
        job_id: str,
        spec: SweepSpec,
        n_points: int,
        *,
        design_id: str | None,
        base_doc: dict[str, Any] | None = None,
        design_revision: int | None = None,
    ):
        self.id = job_id
        self.spec = spec
        self.design_id = design_id
        self.base_doc = base_doc
        self.design_revision = design_revision
        self.point_designs: dict[int, str] = {}
        self.points_lock = threading.Lock()  # one design per point, also for racing requests
        self.status = "queued"
        self.error: str | None = None
        self.total = n_points
        self.created = _now()
        self.started: float | None = None
        self.finished: str | None = None
        self.elapsed_s = 0.0
        self.executor_kind: str | None = None
        self.pool_restarts = 0  # fresh local pools started after a worker died
        self.table: Table | None = None
        self.cancel_event = threading.Event()
        self.thread: threading.Thread | None = None
        self._saved = 0.0
        self._done_stored: int | None = None  # "done" of the JSON, until the rows are loaded
        self._unflushed: list[np.ndarray] = []  # indices completed since the last part
        self._flushed = 0.0
        self._parts = 0
        self.owner: dict[str, Any] | None = None  # host, pid, manager of the running process
        self.heartbeat: float | None = None  # wall-clock time of the last save while active

    @classmethod
    def from_meta(cls, m: dict[str, Any]) -> SweepJob:
        """The job as stored (raises on a damaged file)."""
        job = cls(
            m["id"],
            SweepSpec.model_validate(m["spec"]),
            int(m["total"]),
            design_id=m.get("design_id"),
            base_doc=m.get("base_doc") if isinstance(m.get("base_doc"), dict) else None,
            design_revision=_int_or_none(m.get("design_revision")),
        )
        job.point_designs = _stored_points(m)
        job.status, job.error = m.get("status", "failed"), m.get("error")
        job.created, job.finished = m.get("created", job.created), m.get("finished")
        job.elapsed_s = float(m.get("elapsed_s") or 0.0)
        job.executor_kind = m.get("executor")
        if isinstance(m.get("done"), int):
            job._done_stored = m["done"]
        job.owner = m.get("owner") if isinstance(m.get("owner"), dict) else None
        job.heartbeat = m.get("heartbeat") if isinstance(m.get("heartbeat"), float) else None
        return job

    @property
    def done_points(self) -> int:
        if self.table is not None:
            return self.table.n_done
        if self._done_stored is not None:
            return self._done_stored
        return self.total if self.status == "done" else 0

    def progress(self) -> dict[str, Any]:
        done = self.done_points
        elapsed = (
            (time.monotonic() - self.started)
            if (self.started and self.status == "running")
            else self.elapsed_s
        )
        eta = None
        if self.status == "running" and done > 0:
            eta = elapsed / done * (self.total - done)
        return {
            "done": done,
            "total": self.total,
            "fraction": done / self.total if self.total else 1.0,
            "elapsed_s": elapsed,
            "eta_s": eta,
        }

    def meta(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "status": self.status,
            "error": self.error,
            "design_id": self.design_id,
            "design_revision": self.design_revision,
            "base_doc": self.base_doc,
            "point_designs": {str(k): v for k, v in sorted(self.point_designs.items())},
            "spec": self.spec.model_dump(mode="json"),
            "total": self.total,
            "done": self.done_points,
            "created": self.created,
            "finished": self.finished,
            "elapsed_s": self.progress()["elapsed_s"],
            "executor": self.executor_kind,
            "owner": self.owner,
            "heartbeat": self.heartbeat,
        }


class JobManager:
    """The jobs of one directory (``sweeps_dir``, default ``<data_dir>/sweeps``); the ones
    this process runs are in memory, every other one is read from the directory."""

    def __init__(
        self,
        data_dir: Path | str,
        *,
        dask_scheduler: str | None = None,
        sweeps_dir: Path | str | None = None,
        max_running: int = 2,
        max_queued: int = 8,
        max_age_s: float | None = None,
    ):
        self.store = JobStore(sweeps_dir if sweeps_dir is not None else Path(data_dir) / "sweeps")
        self.dir = self.store.dir
        self.dask_scheduler = dask_scheduler
        self.max_running = max_running
        self.max_queued = max_queued
        self.max_age_s = max_age_s
        self.instance = uuid.uuid4().hex
        self._active: dict[str, SweepJob] = {}  # queued or running here
        self._slots = threading.Semaphore(max_running)
        self._lock = threading.Lock()
        self._save_lock = threading.RLock()  # the run thread and a request may both save
        self._expired_at = 0.0
        _LIVE[self.instance] = self
        self.expire()
        for job_id in self.store.ids():  # report jobs cut by a stop as such at once
            self._stored(job_id)

    # ------------------------------------------------------------------ persistence
    def _interrupted(self, job: SweepJob) -> bool:
        """A job stored as queued/running whose process is gone."""
        if job.status not in ("queued", "running"):
            return False
        owner = job.owner or {}
        if owner.get("host") == HOST and owner.get("pid") == os.getpid():
            manager = _LIVE.get(str(owner.get("manager")))
            return manager is None or job.id not in manager._active
        if owner.get("host") == HOST and isinstance(owner.get("pid"), int):
            if not _pid_alive(owner["pid"]):
                return True
        return job.heartbeat is None or time.time() - job.heartbeat > STALE_S

    def _stored(self, job_id: str) -> SweepJob | None:
        """The job as stored on disk (recovered first when it was cut by a stop)."""
        meta = self.store.read(job_id)
        if meta is None:
            return None
        try:
            job = SweepJob.from_meta(meta)
        except Exception:  # noqa: BLE001 - a damaged file is skipped, not fatal
            log.warning("skipping unreadable sweep job file of %s", job_id)
            return None
        if self._interrupted(job):
            with self.store.locked(job_id):  # one process recovers it, the others re-read
                fresh = self.store.read(job_id)
                if fresh is None:
                    return None
                job = SweepJob.from_meta(fresh)
                if self._interrupted(job):
                    self._recover(job)
        return job

    def _recover(self, job: SweepJob) -> None:
        """A job cut by a stop of the server: ``failed``, with the rows of its parts."""
        job.status = "failed"
        job._done_stored = None
        table = None
        try:
            table = job.table = self.table(job)
        except Exception:  # noqa: BLE001 - the job is still listed, without rows
            log.exception("could not read the stored rows of sweep %s", job.id)
        kept = table.n_done if table is not None else 0
        job.error = (
            "interrupted: the server stopped while the sweep ran "
            f"({kept} of {job.total} points kept)"
        )
        if table is not None and self.store.part_files(job.id):
            try:
                self.store.write_final(job.id, table)
            except Exception:  # noqa: BLE001 - the parts stay and are read instead
                log.exception("could not merge the parts of sweep %s", job.id)
        job.finished = job.finished or _now()
        self._save(job)
        job.table = None

    def _flush(self, job: SweepJob, *, force: bool = False) -> None:
        """Append the rows completed since the last part as a new part file."""
        if not job._unflushed or (not force and time.monotonic() - job._flushed < FLUSH_S):
            return
        rows = np.concatenate(job._unflushed)
        self.store.write_part(job.id, job._parts, job.table, rows)
        job._parts += 1
        job._unflushed = []
        job._flushed = time.monotonic()

    def _save(self, job: SweepJob, point: tuple[int, str] | None = None) -> None:
        """Write the job's JSON. The point designs on disk are the newest (every process
        writes one there as soon as it makes it): they are kept, with ``point`` over them."""
        with self.store.locked(job.id), self._save_lock:  # this order everywhere
            job.point_designs.update(_stored_points(self.store.read(job.id)))
            if point is not None:
                job.point_designs[point[0]] = point[1]
            if job.status in ("queued", "running"):
                job.heartbeat = time.time()
            self.store.write(job.meta())
            job._saved = time.monotonic()

    def points_lock(self, job: SweepJob):  # type: ignore[no-untyped-def]
        return _PointsLock(self, job)

    def remember_point(self, job: SweepJob, index: int, design_id: str) -> None:
        """Record (and persist) that point ``index`` of ``job`` opened as ``design_id``."""
        self._save(job, point=(int(index), design_id))

    def table(self, job: SweepJob) -> Table | None:
        """The job's rows: in memory while this process runs it, else read from disk (the
        Parquet file, or the parts written so far while another process runs it or when it
        was interrupted)."""
        if job.table is not None:
            return job.table
        cols = output_columns(job.spec.analyses)
        return self.store.table(job.id, list(job.spec.parameters), cols, job.total)

    # ------------------------------------------------------------------ API
    def submit(self, plan: SweepPlan, *, design_id: str | None = None) -> SweepJob:
        """Start (or queue) a sweep; :class:`JobsFull` when this process takes no more."""
        job = SweepJob(
            uuid.uuid4().hex,
            plan.spec,
            plan.n_points,
            design_id=design_id,
            base_doc=plan.base_doc,
            design_revision=plan.base.revision if design_id is not None else None,
        )
        job.owner = {"host": HOST, "pid": os.getpid(), "manager": self.instance}
        with self._lock:
            running = sum(1 for j in self._active.values() if j.status == "running")
            queued = len(self._active) - running
            if len(self._active) >= self.max_running + self.max_queued:
                raise JobsFull(running, queued, retry_after_s=30)
            self._active[job.id] = job
        try:
            job.table = Table(plan.inputs, output_columns(plan.spec.analyses), plan.n_points)
            self._attach(job)
            self._save(job)
        except BaseException:
            with self._lock:  # a job that could not be stored holds no slot
                self._active.pop(job.id, None)
            raise
        job.thread = threading.Thread(
            target=self._run, args=(job, plan), daemon=True, name=f"sweep-{job.id[:8]}"
        )
        job.thread.start()
        self.expire()
        return job

    def _attach(self, job: SweepJob) -> None:
        job.points_lock = self.points_lock(job)  # type: ignore[assignment]

    def get(self, job_id: str) -> SweepJob:
        with self._lock:
            job = self._active.get(job_id)
        if job is None and valid_id(job_id):
            job = self._stored(job_id)
            if job is not None:
                self._attach(job)
        if job is None:
            raise JobNotFound(job_id)
        return job

    def list(self, design_id: str | None = None) -> list[SweepJob]:
        self.expire()
        jobs = []
        for job_id in self.store.ids():
            try:
                job = self.get(job_id)
            except JobNotFound:
                continue  # removed meanwhile
            if design_id is None or job.design_id == design_id:
                jobs.append(job)
        return jobs

    def cancel(self, job_id: str) -> SweepJob:
        job = self.get(job_id)
        if job.status in ("queued", "running"):
            if job.thread is not None:
                job.cancel_event.set()
                job.thread.join(timeout=CANCEL_WAIT_S)
            else:  # another process runs it: it sees the request within a tick
                self.store.mark(job_id, "cancel")
                job = self._await_other(job_id)
        return job

    def _await_other(self, job_id: str, timeout: float = 3.0) -> SweepJob:
        deadline = time.monotonic() + timeout
        while True:
            job = self._stored(job_id)
            if job is None:
                raise JobNotFound(job_id)
            if job.status not in ("queued", "running") or time.monotonic() > deadline:
                self._attach(job)
                return job
            time.sleep(POLL_S)

    def purge(self, job_id: str) -> None:
        """Remove the job and its files (cancelled first if it still runs)."""
        job = self.get(job_id)
        if job.thread is not None:
            self.store.mark(job_id, "purge")  # should it outlast the wait, it removes itself
            job.cancel_event.set()
            job.thread.join(timeout=10.0)
        elif job.status in ("queued", "running"):  # another process runs it
            self.store.mark(job_id, "purge")
            self.store.mark(job_id, "cancel")
            try:
                self._await_other(job_id, timeout=10.0)
            except JobNotFound:
                return  # the process running it has removed it already
        with self._lock:
            self._active.pop(job_id, None)
        with self.store.locked(job_id):
            self.store.delete(job_id)

    def expire(self, *, now: float | None = None) -> list[str]:
        """Delete the jobs that finished more than ``max_age_s`` ago (checked at most every
        ``EXPIRE_EVERY_S`` unless ``now`` is given); the ids removed."""
        if not self.max_age_s:
            return []
        if now is None:
            if time.monotonic() - self._expired_at < EXPIRE_EVERY_S and self._expired_at:
                return []
            self._expired_at = time.monotonic()
            now = time.time()
        removed = []
        for job_id in self.store.ids():
            with self._lock:
                if job_id in self._active:
                    continue
            meta = self.store.read(job_id)
            if meta is None or meta.get("status") in ("queued", "running"):
                continue
            when = meta.get("finished") or meta.get("created")
            try:
                age = now - datetime.fromisoformat(when).timestamp()
            except (TypeError, ValueError):
                continue
            if age > self.max_age_s:
                with self.store.locked(job_id):
                    self.store.delete(job_id)
                removed.append(job_id)
        if removed:
            log.info("expired %d sweeps older than %.0f s", len(removed), self.max_age_s)
        return removed

    def wait(self, job_id: str, timeout: float | None = None) -> SweepJob:
        job = self.get(job_id)
        if job.thread is not None:
            job.thread.join(timeout)
        return job

    def close(self) -> None:
        with self._lock:
            active = list(self._active.values())
        for job in active:
            job.cancel_event.set()
        for job in active:
            if job.thread is not None:
                job.thread.join(timeout=2.0)
        _LIVE.pop(self.instance, None)

    # ------------------------------------------------------------------ running
    def _run(self, job: SweepJob, plan: SweepPlan) -> None:
        try:
            if self._await_slot(job):
                try:
                    self._execute(job, plan)
                finally:
                    self._slots.release()
            else:
                job.status = "cancelled"
                job.finished = _now()
            if self.store.marked(job.id, "purge"):
                self.store.delete(job.id)  # another process asked: no result to keep
            else:
                self._save(job)
        finally:
            with self._lock:
                self._active.pop(job.id, None)  # finished: read from disk from now on

    def _await_slot(self, job: SweepJob) -> bool:
        """Wait (``queued``, heartbeat kept) for one of the ``max_running`` slots; False
        when the job was cancelled while it waited."""
        while not self._slots.acquire(timeout=POLL_S):
            self._check_requests(job)
            if job.cancel_event.is_set():
                return False
            if time.monotonic() - job._saved > HEARTBEAT_S:
                self._save(job)
        return True

    def _execute(self, job: SweepJob, plan: SweepPlan) -> None:
        job.status = "running"
        job.started = time.monotonic()
        self._save(job)  # other processes see it running at once
        try:
            self._compute(job, plan)
            job.status = "cancelled" if job.cancel_event.is_set() else "done"
        except Exception as exc:  # noqa: BLE001 - reported as the job's error
            log.exception("sweep %s failed", job.id)
            job.status = "failed"
            job.error = f"{type(exc).__name__}: {exc}"
        job.elapsed_s = time.monotonic() - job.started
        job.finished = _now()
        try:
            self.store.write_final(job.id, job.table)
        except Exception:  # noqa: BLE001
            log.exception("could not store the rows of sweep %s", job.id)
            try:
                self._flush(job, force=True)  # the parts then hold them all
            except Exception:  # noqa: BLE001
                log.exception("could not store the last rows of sweep %s", job.id)

    def _check_requests(self, job: SweepJob) -> None:
        """A cancel or purge asked by another process (request files) cancels the job."""
        if self.store.marked(job.id, "cancel") or self.store.marked(job.id, "purge"):
            job.cancel_event.set()

    def _completed(self, job: SweepJob, rows) -> None:
        """Rows just computed (``table.done`` set): stored with the next part."""
        rows = np.asarray(rows, dtype=np.int64)
        if rows.size:
            job._unflushed.append(rows)

    def _tick(self, job: SweepJob) -> None:
        try:
            self._flush(job)
        except Exception:  # noqa: BLE001 - the rows stay in memory and in the final file
            log.exception("could not append rows of sweep %s", job.id)
        if time.monotonic() - job._saved > HEARTBEAT_S:
            self._check_requests(job)
            self._save(job)

    def _compute(self, job: SweepJob, plan: SweepPlan) -> None:
        table = job.table
        names = plan.spec.analyses
        vector = [n for n in names if ANALYSES[n].vectorized]
        per_point = [n for n in names if not ANALYSES[n].vectorized]
        n = plan.n_points
        for start in range(0, n, VECTOR_BLOCK):
            if job.cancel_event.is_set():
                return
            rows = np.arange(start, min(n, start + VECTOR_BLOCK))
            for name in vector:
                out, errors = ANALYSES[name].batch(plan, rows)
                ok = out.pop("_ok")
                for k, v in out.items():
                    col = table.outputs[k]
                    if table.kinds[k] == "b":
                        col[rows[ok]] = v[ok].astype(np.int8)
                    else:
                        col[rows] = v
                for pos, msg in errors:
                    table.add_error(int(rows[pos]), f"{name}: {msg}")
            if not per_point:
                table.done[rows] = True
                self._completed(job, rows)
            self._tick(job)
        if not per_point:
            return
        self._run_chunks(job, plan, per_point)

    def _run_chunks(self, job: SweepJob, plan: SweepPlan, per_point: list[str]) -> None:
        """The per-point analyses in chunks on the executor, at most ``workers * 4`` in flight.

        A local pool whose worker process dies (killed, out of memory) is broken: all its
        futures fail with ``BrokenProcessPool``.  The chunks not finished then are submitted
        again on a fresh pool, at most ``POOL_RESTARTS`` times, then the job fails naming the
        cause.  Rows are keyed by point index and a done row is never written again, so a
        chunk run twice neither loses nor duplicates rows.  (Dask retries a lost worker's
        tasks itself.)"""
        table = job.table
        n = plan.n_points
        executor = self._executor()
        job.executor_kind = executor.kind
        cap = min(ANALYSES[a].chunk for a in per_point)
        size = max(1, min(cap, math.ceil(n / (executor.workers * 8))))
        pending: dict[Any, list[int]] = {}
        chunks = iter(range(0, n, size))
        again: deque[list[int]] = deque()  # chunks of a broken pool, to run on the next one
        max_inflight = executor.workers * 4
        exhausted = False
        restarts = 0

        def store(result) -> None:
            new = []
            for i, out, err in result:
                if table.done[i]:
                    continue  # never twice
                for k, v in out.items():
                    table.set_value(i, k, v)
                table.add_error(i, err)
                table.done[i] = True
                new.append(i)
            self._completed(job, new)

        def next_chunk() -> list[int] | None:
            nonlocal exhausted
            if again:
                return again.popleft()
            s = next(chunks, None)
            if s is None:
                exhausted = True
                return None
            return list(range(s, min(n, s + size)))

        while True:
            if job.cancel_event.is_set():
                for f in pending:
                    f.cancel()
                return
            broken: BaseException | None = None
            while broken is None and (again or not exhausted) and len(pending) < max_inflight:
                idx = next_chunk()
                if idx is None:
                    break
                s, e = idx[0], idx[-1] + 1
                pts = {u: [plain(x) for x in plan.inputs[u][s:e]] for u in plan.inputs}
                try:
                    f = executor.submit(
                        run_chunk,
                        plan.base_doc,
                        plan.paths,
                        per_point,
                        idx,
                        pts,
                        key=f"sweep-{job.id}-{s}-{restarts}",
                    )
                except BrokenProcessPool as exc:  # broke since the last poll
                    again.appendleft(idx)
                    broken = exc
                    break
                pending[f] = idx
            if not pending and broken is None:
                return
            finished = [f for f in pending if f.done()]
            if not finished and broken is None:
                time.sleep(POLL_S)
                self._tick(job)  # heartbeat and requests while chunks run
                continue
            for f in finished:
                idx = pending.pop(f)
                try:
                    result = f.result()  # errors other than a lost worker fail the job
                except BrokenProcessPool as exc:
                    again.append(idx)
                    broken = exc
                    continue
                store(result)
            if broken is not None:
                # every future of a broken pool fails: its unfinished chunks run again
                again.extend(pending.values())
                pending.clear()
                restarts += 1
                if restarts > POOL_RESTARTS:
                    raise RuntimeError(
                        f"the local process pool broke {restarts} times, more than the "
                        f"{POOL_RESTARTS} restarts allowed (a worker process died: {broken}); "
                        f"{table.n_done} of {n} points done"
                    ) from broken
                log.warning(
                    "sweep %s: a worker process died (%s); running %d chunks again on a "
                    "fresh pool (restart %d of %d)",
                    job.id,
                    broken,
                    len(again),
                    restarts,
                    POOL_RESTARTS,
                )
                job.pool_restarts = restarts
                executor = self._executor()
            self._tick(job)

    def _executor(self):
        from app.core.sweeps.executor import get_executor

        return get_executor(self.dask_scheduler)


class _PointsLock:
    """One design per point, for racing requests in this process and in others: holds the
    job's lock (``JobStore.acquire``) and reads, on entry, the point designs stored since."""

    def __init__(self, manager: JobManager, job: SweepJob):
        self.store = manager.store
        self.job = job

    def __enter__(self) -> None:
        self.store.acquire(self.job.id)
        try:
            self.job.point_designs.update(_stored_points(self.store.read(self.job.id)))
        except BaseException:
            self.store.release(self.job.id)
            raise

    def __exit__(self, *exc: object) -> None:
        self.store.release(self.job.id)
