"""Optimisations as background jobs: start, progress (the evaluations so far), cancel, result.

An optimisation (:func:`app.core.sweeps.optimize.optimize`) may take its whole time budget,
longer than a page should wait on one request.  As a job it runs in a worker process that
the caller gives (``run``: the API's heavy pool, which also kills it past its hard budget),
and the page follows it:

* the worker appends each evaluation to the job's progress file (one JSON line each), which
  the status reads (:meth:`OptimizeJob.evaluations`);
* a cancel creates the job's cancel file; the worker starts no evaluation once it exists, and
  the answer is the best feasible point so far (``cancelled`` in the result), as when the
  time budget runs out; a job still waiting for a worker is dropped;
* each status read touches the job's poll file; the worker stops as for a cancel once it is
  older than ``idle_s`` (nobody follows the job: its page was closed);
* at most ``max_active`` jobs wait or run at once (:class:`OptimizationsFull` beyond); the
  last ``keep`` finished ones are kept, in the memory of the process that started them (their
  files are removed when they finish; what a killed server left is removed when the jobs
  are made: files older than ``stale_s``, the longest a job lives, so that the files of
  another process's running jobs in a shared directory stay).
"""

from __future__ import annotations

import json
import math
import os
import threading
import time
import uuid
from collections.abc import Callable
from concurrent.futures import CancelledError, Future
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from app.core.designs import Design
from app.core.sweeps.optimize import OptimizeResult, OptimizeSpec, optimize, validate
from app.core.sweeps.spec import apply_point, full_path

Run = Callable[..., Future]
"""``run(fn, *args)``: a future of ``fn(*args)`` computed in a worker process."""


class OptimizationNotFound(KeyError):
    pass


class OptimizationsFull(Exception):
    """As many optimisations as this process takes already wait or run."""

    def __init__(self, active: int) -> None:
        super().__init__(
            f"too many optimisations: {active} are running or waiting, the most this server "
            "takes; retry when one has finished, or cancel one"
        )
        self.retry_after_s = 10


def _finite(value: Any) -> Any:
    return value if not isinstance(value, float) or math.isfinite(value) else None


def _plain(record: dict[str, Any]) -> dict[str, Any]:
    """An evaluation as JSON allows it (a non-finite value is null)."""
    return {
        "point": record["point"],
        "objective": _finite(record["objective"]),
        "constraints": [_finite(v) for v in record["constraints"]],
        "error": record["error"],
        "feasible": bool(record.get("feasible", False)),
    }


def run_job(
    spec: OptimizeSpec,
    stored: Design | None,
    budget_s: float,
    progress: str,
    cancel: str,
    polled: str,
    idle_s: float,
) -> OptimizeResult:
    """In the worker: the optimisation, each evaluation appended to ``progress`` as it is
    made, stopped once the file ``cancel`` exists or ``polled`` is older than ``idle_s``."""
    cancel_path, polled_path = Path(cancel), Path(polled)

    def stop() -> bool:
        if cancel_path.exists():
            return True
        try:
            return time.time() - polled_path.stat().st_mtime > idle_s
        except FileNotFoundError:
            return True  # the job was finished or forgotten by the server

    with open(progress, "a", encoding="utf-8") as out:

        def record(rec: dict[str, Any]) -> None:
            out.write(json.dumps(_plain(rec)) + "\n")
            out.flush()

        return optimize(spec, stored, time_budget_s=budget_s, on_evaluation=record, stop=stop)


class OptimizeJob:
    """One optimisation: its spec, design, status, evaluations so far and result."""

    def __init__(
        self, spec: OptimizeSpec, design: Design | None, budget_s: float, directory: Path
    ) -> None:
        self.id = uuid.uuid4().hex
        self.spec = spec
        self.design = design
        self.optimum_design_id: str | None = None  # the design made of the optimum, once
        self.design_id = design.id if design is not None else None
        self.design_name = design.name if design is not None else None
        self.budget_s = budget_s
        self.status = "running"
        self.created = datetime.now(UTC).isoformat()
        self.error: str | None = None
        self.result: OptimizeResult | None = None
        self.progress_path = directory / f"{self.id}.evaluations.jsonl"
        self.cancel_path = directory / f"{self.id}.cancel"
        self.polled_path = directory / f"{self.id}.polled"
        self.polled_path.touch()
        self.design_lock = threading.Lock()  # the optimum stored as a design once
        self._started = time.monotonic()
        self._elapsed: float | None = None
        self._evaluations: list[dict[str, Any]] = []
        self._read = 0  # bytes of the progress file read so far
        self._lock = threading.Lock()
        self.future: Future | None = None

    @property
    def active(self) -> bool:
        return self.status == "running"

    def elapsed_s(self) -> float:
        return self._elapsed if self._elapsed is not None else time.monotonic() - self._started

    def polled(self) -> None:
        """Someone follows the job (a status read): it is not idle."""
        with self._lock:
            if self.active:
                try:
                    os.utime(self.polled_path)
                except FileNotFoundError:
                    pass

    def cancel(self) -> None:
        """Ask a running job to stop (see :meth:`OptimizeJobs.cancel`); under the lock that
        :meth:`finish` removes the files under, so no cancel file outlives the job."""
        with self._lock:
            if not self.active:
                return
            self.cancel_path.touch()
        if self.future is not None:
            self.future.cancel()  # only while it waits; its done callback then says so

    def evaluations(self) -> list[dict[str, Any]]:
        """The evaluations made so far (all of them once the job has finished)."""
        with self._lock:
            if self.result is not None:
                return [_plain(e.model_dump()) for e in self.result.evaluations]
            try:
                with open(self.progress_path, "rb") as f:
                    f.seek(self._read)
                    chunk = f.read()
            except FileNotFoundError:
                return list(self._evaluations)
            complete = chunk[: chunk.rfind(b"\n") + 1]  # a line being written waits
            self._read += len(complete)
            self._evaluations += [json.loads(line) for line in complete.splitlines() if line]
            return list(self._evaluations)

    def progress(self, n: int) -> dict[str, Any]:
        """Evaluations done (``n``) of the most allowed, the time used of the budget, and the
        larger of the two fractions (the search ends at either bound, or earlier when it
        converges)."""
        elapsed = self.elapsed_s()
        cap = self.spec.max_evaluations
        fraction = 1.0 if not self.active else min(1.0, max(n / cap, elapsed / self.budget_s))
        return {
            "evaluations": n,
            "max_evaluations": cap,
            "elapsed_s": elapsed,
            "budget_s": self.budget_s,
            "fraction": fraction,
        }

    def finish(self, future: Future) -> None:
        """The worker's answer (the future's done callback): the status, result or error."""
        try:
            result = future.result()
        except CancelledError:
            status, result, error = "cancelled", None, "cancelled before it started"
        except Exception as exc:  # noqa: BLE001 - the job reports it
            status, result, error = "failed", None, str(exc) or type(exc).__name__
        else:
            status, error = ("cancelled" if result.cancelled else "done"), None
        with self._lock:
            self.result, self.error, self._elapsed = result, error, self.elapsed_s()
            self.status = status
            for path in (self.progress_path, self.cancel_path, self.polled_path):
                path.unlink(missing_ok=True)


def optimum_design(job: OptimizeJob) -> Design:
    """The design at the job's optimum (not stored: it still has the base design's id): the
    design optimised (or the family's default) with the fixed values and the optimum's.
    ValueError when the job has no optimum."""
    if job.result is None or job.result.optimum is None:
        raise ValueError("the optimisation has no optimum (yet)")
    base, _ = validate(job.spec, job.design)
    paths = {p: full_path(job.spec.family, p) for p in job.result.optimum}
    return apply_point(base.model_dump(mode="json"), paths, job.result.optimum)


class OptimizeJobs:
    """The optimisations of this process (see the module)."""

    def __init__(
        self,
        directory: Path,
        *,
        max_active: int = 4,
        keep: int = 32,
        idle_s: float = 60.0,
        stale_s: float = 3600.0,
    ) -> None:
        self.directory = directory
        self.max_active = max_active
        self.keep = keep
        self.idle_s = idle_s
        self._remove_stale(stale_s)
        self._jobs: dict[str, OptimizeJob] = {}
        self._lock = threading.Lock()

    def submit(
        self, spec: OptimizeSpec, design: Design | None, *, budget_s: float, run: Run
    ) -> OptimizeJob:
        """Start ``spec`` (validated by the caller) on ``design`` (None: the family's
        default) in ``run``'s worker, within ``budget_s``."""
        self.directory.mkdir(parents=True, exist_ok=True)
        with self._lock:
            active = sum(1 for j in self._jobs.values() if j.active)
            if active >= self.max_active:
                raise OptimizationsFull(active)
            job = OptimizeJob(spec, design, budget_s, self.directory)
            self._jobs[job.id] = job
            self._forget_old()
        files = (job.progress_path, job.cancel_path, job.polled_path)
        args = (spec, design, budget_s, *map(str, files), self.idle_s)
        try:
            job.future = run(run_job, *args)
        except BaseException:
            with self._lock:
                self._jobs.pop(job.id, None)
            job.polled_path.unlink(missing_ok=True)
            raise
        job.future.add_done_callback(job.finish)
        return job

    def _remove_stale(self, stale_s: float) -> None:
        """The files no running job can own (untouched for longer than a job lives)."""
        oldest = time.time() - stale_s
        for path in self.directory.glob("*") if self.directory.is_dir() else ():
            try:
                if path.is_file() and path.stat().st_mtime < oldest:
                    path.unlink()
            except FileNotFoundError:
                pass

    def _forget_old(self) -> None:
        finished = [j for j in self._jobs.values() if not j.active]
        for j in finished[: max(0, len(finished) - self.keep)]:
            del self._jobs[j.id]

    def get(self, job_id: str) -> OptimizeJob:
        with self._lock:
            job = self._jobs.get(job_id)
        if job is None:
            raise OptimizationNotFound(job_id)
        return job

    def cancel(self, job_id: str) -> OptimizeJob:
        """Ask the job to stop (it ends at its next evaluation, with the best point so far);
        a job still waiting for a worker is dropped."""
        job = self.get(job_id)
        job.cancel()
        return job
