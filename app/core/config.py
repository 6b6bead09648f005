"""Studio settings, read from ``STUDIO_*`` environment variables (pydantic-settings).

Only plain values live here so that both the API and the viewer (and the core's bounded
algorithms) can read the same limits; nothing here imports FastAPI or viser.
"""

from __future__ import annotations

import os
from functools import lru_cache
from pathlib import Path
from typing import Literal

from pydantic import AliasChoices, Field, SecretStr
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="STUDIO_", extra="ignore")

    host: str = Field("127.0.0.1", description="Interface the HTTP server binds to.")
    port: int = Field(8000, ge=0, le=65535, description="HTTP port for the API, pages and viewer.")
    viser_port: int = Field(
        0,
        ge=0,
        le=65535,
        description="Internal port of the viser server (0 = any free port). Browsers reach the "
        "viewer through the HTTP port; this one is bound to 127.0.0.1 only.",
    )
    data_dir: Path = Field(Path("data"), description="Directory for the studio's stored data.")
    max_samples: int = Field(
        200_000,
        ge=1,
        le=2_000_000,
        description="Largest number of samples one request may ask for.",
    )
    max_request_bytes: int = Field(
        8 * 1024 * 1024, ge=1024, description="Largest request body accepted (bytes)."
    )
    max_designs: int = Field(10_000, ge=1, description="Most designs the store keeps.")
    storage: Literal["sql", "memory"] = Field(
        "sql",
        description="Where designs live: `sql` (the database at `database_url`, default) or "
        "`memory` (gone when the process ends; for tests and demos).",
    )
    database_url: str | None = Field(
        None,
        description="SQLAlchemy URL of the design database (e.g. postgresql+psycopg://...); "
        "default: the SQLite file `studio.db` in `data_dir`.",
    )
    max_revisions: int = Field(
        1000, ge=1, le=1_000_000, description="Revisions kept per design (older ones are pruned)."
    )
    max_import_bytes: int = Field(
        1024 * 1024, ge=1024, description="Largest design file accepted by an import (bytes)."
    )
    simulation_timeout_s: float = Field(
        30.0, gt=0, le=3600, description="Wall-clock budget of one simulation request (s)."
    )
    heavy_workers: int = Field(
        default_factory=lambda: max(1, min(8, (os.cpu_count() or 2) - 1)),
        ge=1,
        le=64,
        description="Worker processes for the heavy analyses (simulations, auto-fit, envelope, "
        "elbow, gait, exports, optimisation); default: one core fewer than the machine has, so "
        "that the server itself keeps one.",
    )
    heavy_queue: int = Field(
        64,
        ge=0,
        le=10_000,
        description="Heavy requests that may wait for a worker; one more gets 503 with "
        "Retry-After.",
    )
    heavy_timeout_s: float = Field(
        45.0,
        gt=0,
        le=3600,
        description="Hard wall-clock budget of one heavy request once a worker runs it, and "
        "the longest it may wait for one (s); a run past it is stopped (422 `timeout`). Above "
        "`simulation_timeout_s`, so that a simulation's own budget answers first.",
    )
    optimize_budget_s: float = Field(
        120.0,
        gt=0,
        le=24 * 3600,
        description="Total wall-clock budget of one optimisation (s): no evaluation starts "
        "after it and the best point so far is the answer; the request is stopped outright "
        "`heavy_timeout_s` later.",
    )
    optimize_jobs: int | None = Field(
        None,
        ge=1,
        le=64,
        description="Optimisation jobs (`POST /api/optimize/jobs`) waiting or running at once; "
        "one more gets 429 with Retry-After. Default: `heavy_workers` - 1 when there are 2 or "
        "more heavy workers, so that a job (it may hold its worker for the whole "
        "`optimize_budget_s`) never takes the last one the other heavy routes need; 1 with a "
        "single heavy worker, and that job then runs in its own process at a lower priority "
        "than the heavy routes' worker (sharing the cores rather than holding the only worker "
        "for minutes).",
    )
    optimize_idle_s: float = Field(
        60.0,
        gt=0,
        le=24 * 3600,
        description="An optimisation job whose status nobody has asked for this long (s) is "
        "cancelled (its page was closed); the best point so far is its result.",
    )
    shutdown_timeout_s: float = Field(
        5.0,
        ge=0,
        le=600,
        description="On SIGTERM, how long requests in flight may still finish before they are "
        "cancelled and the workers stopped (s).",
    )
    viewer_enabled: bool = Field(True, description="Start the 3D viewer with the API.")
    max_sweep_points: int = Field(
        1_000_000,
        ge=1,
        description="Most points of one sweep when no Dask scheduler is configured.",
    )
    fit_kernel: Literal["auto", "numpy"] = Field(
        "auto",
        description="Kernel of the batched fit checks: `auto` - the compiled one (numba) once "
        "it has compiled in the background, the numpy one until then and where numba is "
        "missing; `numpy` - the numpy one always (the same numbers, slower).",
    )
    dask_scheduler: str | None = Field(
        None,
        validation_alias=AliasChoices("STUDIO_DASK_SCHEDULER", "DASK_SCHEDULER", "dask_scheduler"),
        description="Address of a Dask distributed scheduler (e.g. tcp://host:8786) that runs "
        "the expensive parts of sweeps; default: a local process pool.",
    )

    sweeps_dir: Path | None = Field(
        None,
        description="Directory of the sweep jobs and their results; default `sweeps` in "
        "`data_dir`. Studio processes sharing a database should share it too (a shared volume) "
        "so that any of them reports any sweep.",
    )
    max_running_sweeps: int = Field(
        2, ge=1, le=64, description="Sweeps one studio process runs at once; more wait queued."
    )
    max_queued_sweeps: int = Field(
        8,
        ge=0,
        le=1000,
        description="Sweeps waiting in one studio process for a free slot; a sweep beyond "
        "them is refused (429 with Retry-After).",
    )
    sweep_max_age_days: float = Field(
        30.0,
        ge=0,
        le=36500,
        description="Finished sweeps older than this many days are deleted with their results "
        "(0: kept until deleted).",
    )

    # The edge: who may talk to the server, and how much one client may hold.
    trusted_hosts: list[str] = Field(
        ["localhost", "127.0.0.1", "::1"],
        description="Host names the server answers to (the Host header, without port; `*` = "
        "any). Keeps a web page whose own name resolves to this machine (DNS rebinding) out. "
        "JSON list in the environment: STUDIO_TRUSTED_HOSTS='[\"studio.lan\"]'.",
    )
    allowed_origins: list[str] = Field(
        [],
        description="Origins besides the server's own (e.g. `http://localhost:3000`) whose "
        "pages may send state-changing requests and open the viewer.",
    )
    token: SecretStr | None = Field(
        None,
        description="Access token (STUDIO_TOKEN): when set, every request but the health "
        "check needs `Authorization: Bearer <token>` or the cookie set by the login link "
        "`/login?token=<token>` that the server prints. Required when `host` is not a "
        "loopback address.",
    )
    access_log: bool = Field(
        False,
        description="Log every request (uvicorn's access log); off by default: one log line "
        "a request costs more than the cheap routes themselves.",
    )
    max_connections: int = Field(
        512, ge=1, description="Most open HTTP and websocket connections (503 beyond)."
    )
    max_viewer_connections: int = Field(
        64, ge=1, description="Most open viewer websockets (closed with 1013 beyond)."
    )
    large_body_bytes: int = Field(
        256 * 1024,
        ge=1024,
        description="A request body above this size is 'large': only `max_large_bodies` are "
        "read and handled at once, so concurrent big uploads cannot drive the memory up.",
    )
    max_large_bodies: int = Field(
        2, ge=1, description="Large request bodies handled at once (503 + Retry-After beyond)."
    )

    def resolved_sweeps_dir(self) -> Path:
        """``sweeps_dir``, or ``<data_dir>/sweeps``."""
        return Path(self.sweeps_dir) if self.sweeps_dir else Path(self.data_dir) / "sweeps"

    def resolved_optimize_jobs(self) -> int:
        """``optimize_jobs``, or its default (see the field)."""
        if self.optimize_jobs is not None:
            return self.optimize_jobs
        return max(1, self.heavy_workers - 1)

    def resolved_database_url(self) -> str:
        """``database_url``, or the SQLite file ``<data_dir>/studio.db``."""
        if self.database_url:
            return self.database_url
        return f"sqlite:///{(Path(self.data_dir) / 'studio.db').resolve().as_posix()}"


@lru_cache
def get_settings() -> Settings:
    return Settings()


def run_limits(max_samples: int | None, timeout_s: float | None) -> tuple[int, float | None]:
    """The sample bound and wall-clock budget of one run (a simulation, a rolling run): the
    given ones, else the settings' ``max_samples`` and ``simulation_timeout_s``; a budget of
    0 is none.  The one default of every caller (API, viewer, CLI, sweeps)."""
    settings = None if max_samples is not None and timeout_s is not None else get_settings()
    samples = settings.max_samples if max_samples is None else int(max_samples)
    budget = settings.simulation_timeout_s if timeout_s is None else float(timeout_s)
    return samples, (budget or None)
