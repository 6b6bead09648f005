"""Sweeps as background jobs: status, progress, partial rows, cancel, persistence.

Persistence (chosen over a table: the result tables are columnar and can be large): one
directory ``<data_dir>/sweeps/``, per job ``<id>.json`` (spec, status, progress, design id,
the base design document swept and its revision, the designs made for its points,
timestamps; rewritten at most once a second while running), while it runs
``<id>.parts/part-<k>.parquet`` (the rows completed since the previous part, written at most
every ``FLUSH_S`` seconds, each file written to a temporary name and renamed, so a stop leaves
only whole parts) and, once the job ends (done, failed or cancelled), ``<id>.parquet`` with
all the rows computed (the parts are then removed).  A manager started later (page reload,
server restart) loads them; a job still ``queued``/``running`` in its JSON was cut by a stop
of the server and is reported ``failed`` ("interrupted"), with the rows of its parts (merged
into ``<id>.parquet``).

A job runs in a thread: the vectorized analyses (``Analysis.batch``: fit, drives) in-process
in blocks, then the per-point analyses in chunks on the executor
(``app.core.sweeps.executor``; the chunks of a broken local pool run again on a fresh one).
Cancel sets an event the thread checks at least every 50 ms; pending chunks are cancelled and
the rows done so far are kept.
"""

from __future__ import annotations

import json
import logging
import math
import shutil
import threading
import time
import uuid
from collections import deque
from concurrent.futures.process import BrokenProcessPool
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from app.core.sweeps.analyses import ANALYSES, output_columns, run_chunk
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


class JobNotFound(KeyError):
    pass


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
        }


class JobManager:
    """Jobs of one data directory (``<data_dir>/sweeps``)."""

    def __init__(self, data_dir: Path | str, *, dask_scheduler: str | None = None):
        self.dir = Path(data_dir) / "sweeps"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.dask_scheduler = dask_scheduler
        self._jobs: dict[str, SweepJob] = {}
        self._lock = threading.Lock()
        self._save_lock = threading.RLock()  # the run thread and a request may both save
        self._load()

    # ------------------------------------------------------------------ persistence
    def _load(self) -> None:
        for f in sorted(self.dir.glob("*.json")):
            try:
                m = json.loads(f.read_text())
                job = SweepJob(
                    m["id"],
                    SweepSpec.model_validate(m["spec"]),
                    int(m["total"]),
                    design_id=m.get("design_id"),
                    base_doc=m.get("base_doc") if isinstance(m.get("base_doc"), dict) else None,
                    design_revision=_int_or_none(m.get("design_revision")),
                )
                points = m.get("point_designs") or {}
                if isinstance(points, dict):
                    job.point_designs = {int(k): v for k, v in points.items() if isinstance(v, str)}
            except Exception:  # noqa: BLE001 - a damaged file is skipped, not fatal
                log.warning("skipping unreadable sweep job file %s", f)
                continue
            job.status, job.error = m.get("status", "failed"), m.get("error")
            job.created, job.finished = m.get("created", job.created), m.get("finished")
            job.elapsed_s = float(m.get("elapsed_s") or 0.0)
            job.executor_kind = m.get("executor")
            if isinstance(m.get("done"), int):
                job._done_stored = m["done"]
            if job.status in ("queued", "running"):
                self._recover(job)
            self._jobs[job.id] = job

    def _parts_dir(self, job: SweepJob) -> Path:
        return self.dir / f"{job.id}.parts"

    def _part_files(self, job: SweepJob) -> list[Path]:
        d = self._parts_dir(job)
        return sorted(d.glob("part-*.parquet")) if d.is_dir() else []

    def _recover(self, job: SweepJob) -> None:
        """A job cut by a stop of the server: ``failed``, with the rows of its parts."""
        job.status = "failed"
        job._done_stored = None
        table = None
        try:
            table = self.table(job)
        except Exception:  # noqa: BLE001 - the job is still listed, without rows
            log.exception("could not read the stored rows of sweep %s", job.id)
        kept = table.n_done if table is not None else 0
        job.error = (
            "interrupted: the server stopped while the sweep ran "
            f"({kept} of {job.total} points kept)"
        )
        if table is not None and self._part_files(job):
            try:
                self._write_final(job)
            except Exception:  # noqa: BLE001 - the parts stay and are read instead
                log.exception("could not merge the parts of sweep %s", job.id)
        self._save(job)

    def _write_final(self, job: SweepJob) -> None:
        """All done rows as ``<id>.parquet``; then the parts are removed."""
        tmp = self.dir / f"{job.id}.parquet.tmp"
        job.table.to_parquet(tmp)
        tmp.replace(self.dir / f"{job.id}.parquet")
        shutil.rmtree(self._parts_dir(job), ignore_errors=True)

    def _flush(self, job: SweepJob, *, force: bool = False) -> None:
        """Append the rows completed since the last part as a new part file."""
        if not job._unflushed or (not force and time.monotonic() - job._flushed < FLUSH_S):
            return
        rows = np.concatenate(job._unflushed)
        d = self._parts_dir(job)
        d.mkdir(exist_ok=True)
        tmp = d / f"part-{job._parts:06d}.parquet.tmp"
        job.table.to_parquet(tmp, rows=rows)
        tmp.replace(d / f"part-{job._parts:06d}.parquet")
        job._parts += 1
        job._unflushed = []
        job._flushed = time.monotonic()

    def _save(self, job: SweepJob) -> None:
        with self._save_lock:
            tmp = self.dir / f"{job.id}.json.tmp"
            tmp.write_text(json.dumps(job.meta()))
            tmp.replace(self.dir / f"{job.id}.json")
            job._saved = time.monotonic()

    def remember_point(self, job: SweepJob, index: int, design_id: str) -> None:
        """Record (and persist) that point ``index`` of ``job`` opened as ``design_id``."""
        with self._save_lock:
            job.point_designs[int(index)] = design_id
            self._save(job)

    def table(self, job: SweepJob) -> Table | None:
        """The job's rows (loaded after a restart from its Parquet file, or from the parts
        written so far when the job was interrupted)."""
        if job.table is None:
            path = self.dir / f"{job.id}.parquet"
            source: Path | list[Path] | None = path if path.exists() else None
            if source is None:
                source = self._part_files(job) or None
            if source is not None:
                cols = output_columns(job.spec.analyses)
                job.table = Table.from_parquet(source, list(job.spec.parameters), cols, job.total)
        return job.table

    # ------------------------------------------------------------------ API
    def submit(self, plan: SweepPlan, *, design_id: str | None = None) -> SweepJob:
        job = SweepJob(
            uuid.uuid4().hex,
            plan.spec,
            plan.n_points,
            design_id=design_id,
            base_doc=plan.base_doc,
            design_revision=plan.base.revision if design_id is not None else None,
        )
        job.table = Table(plan.inputs, output_columns(plan.spec.analyses), plan.n_points)
        with self._lock:
            self._jobs[job.id] = job
        self._save(job)
        job.thread = threading.Thread(
            target=self._run, args=(job, plan), daemon=True, name=f"sweep-{job.id[:8]}"
        )
        job.thread.start()
        return job

    def get(self, job_id: str) -> SweepJob:
        with self._lock:
            job = self._jobs.get(job_id)
        if job is None:
            raise JobNotFound(job_id)
        return job

    def list(self, design_id: str | None = None) -> list[SweepJob]:
        with self._lock:
            jobs = list(self._jobs.values())
        return [j for j in jobs if design_id is None or j.design_id == design_id]

    def cancel(self, job_id: str) -> SweepJob:
        job = self.get(job_id)
        if job.status in ("queued", "running"):
            job.cancel_event.set()
            if job.thread is not None:
                job.thread.join(timeout=1.0)
        return job

    def wait(self, job_id: str, timeout: float | None = None) -> SweepJob:
        job = self.get(job_id)
        if job.thread is not None:
            job.thread.join(timeout)
        return job

    def close(self) -> None:
        for job in self.list():
            if job.status in ("queued", "running"):
                job.cancel_event.set()
        for job in self.list():
            if job.thread is not None:
                job.thread.join(timeout=2.0)

    # ------------------------------------------------------------------ running
    def _run(self, job: SweepJob, plan: SweepPlan) -> None:
        job.status = "running"
        job.started = time.monotonic()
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
            self._write_final(job)
        except Exception:  # noqa: BLE001
            log.exception("could not store the rows of sweep %s", job.id)
            try:
                self._flush(job, force=True)  # the parts then hold them all
            except Exception:  # noqa: BLE001
                log.exception("could not store the last rows of sweep %s", job.id)
        self._save(job)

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
        if time.monotonic() - job._saved > 1.0:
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
