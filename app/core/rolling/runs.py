"""Run a rolling design's run and gait set-ups: the one call behind the API's
``/sqr/simulate`` and ``/gait``, the rolling studio's Run and Walk buttons and the CLI.

:class:`RollingRun` is the design's :class:`~.design.RunSetup` (kind, ω, λ, drive, the four
motor functions, t_end, dt, T_c, γ_v) with what only a run sets (the constant run's motor
acceleration, the circle's tilt ramp); an omitted ``t_end`` / ``dt`` is the kind's
(``RUN_DEFAULTS``).  :func:`run_rolling` dispatches once on the kind; its errors are
:class:`~app.core.errors.FieldError` at the set-up's field (``functions.<i>``, ``drive``,
``t_end`` for a run over its budget, ``functions``/``kind`` for one that failed), its limits
default to the server's settings.  :class:`GaitRun` and :func:`run_gait` do the same for the
crawl gait's :class:`~.design.GaitSetup`.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field, ValidationError, model_validator

from app.core.config import get_settings, run_limits
from app.core.control.sqr import controlled_trajectory
from app.core.errors import FieldError
from app.core.fields import si_field

from . import leg_poses, spatial, trajectories, walking
from .design import RUN_DEFAULTS, GaitSetup, RollingDesign, RunSetup

__all__ = ["GaitRun", "RollingRun", "kind_defaults", "run_gait", "run_rolling"]


class RollingRun(RunSetup):
    """A run of the design's set-up, and what only a run sets.  ``t_end`` and ``dt`` left
    out are the kind's (``RUN_DEFAULTS``: constant 20 s, square 80 s, circle 30 s,
    functions 20 s)."""

    motor_accel: float | None = si_field(
        trajectories.DEFAULT_MOTOR_ACCEL,
        "Constant-speed run: the motors' acceleration limit (rad/s²); null or 0: a step.",
        "rad/s²",
        ge=0,
        le=1e6,
    )
    t_ramp: float | None = si_field(
        None,
        "Circular path: time to reach the tilt λ (s); empty: min(1 s, t_end / 4).",
        "s",
        ge=0,
        le=trajectories.MAX_T_END,
    )

    @model_validator(mode="before")
    @classmethod
    def _kind_defaults(cls, data: Any) -> Any:
        return kind_defaults(data)


def kind_defaults(data: Any) -> Any:
    """``data`` with the duration and step of its run kind where it gives none."""
    if not isinstance(data, dict):
        return data
    # a controlled run follows the controller's path: the square's duration unless given
    kind = data.get("kind", "square" if data.get("controller") is not None else "constant")
    defaults = RUN_DEFAULTS.get(kind) if isinstance(kind, str) else None
    if defaults is None:
        return data  # an unknown kind: the field says so
    return {"t_end": defaults.t_end, "dt": defaults.dt, **data}


def _closed(design: RollingDesign) -> RollingDesign:
    """The design closed (only a closed robot rolls); a FieldError if it cannot close."""
    if design.state == "closed":
        return design
    try:
        return design.closed()
    except ValueError as exc:
        raise FieldError(
            ("design", "state"), f"state: the robot rolls only closed, and it cannot close: {exc}"
        ) from None


#: Where a run function's argument is in the set-up, per kind (``omega`` of a circle is
#: its ``drive``; ``motors`` are the ``functions``).
_SETUP_NAMES = {"circle": {"omega": "drive"}, "functions": {"motors": "functions"}}


def run_rolling(
    design: RollingDesign,
    run: RunSetup,
    *,
    max_samples: int | None = None,
    timeout_s: float | None = None,
) -> trajectories.Trajectory:
    """Run ``run`` for the design (closed first if it is open): the module docstring."""
    rolling = _closed(design)
    extra = run if isinstance(run, RollingRun) else RollingRun.model_validate(run.model_dump())
    samples, budget = run_limits(max_samples, timeout_s)
    common = dict(t_end=run.t_end, dt=run.dt, T_c=run.T_c, gamma_v=run.gamma_v)
    common.update(max_samples=samples, timeout_s=budget)
    drive = ("functions",) if run.kind in ("square", "functions") else ("kind",)
    if run.controller is not None:  # the controller sets the motors (closed loop)
        drive = ("controller",)
    try:
        if run.controller is not None:
            traj = controlled_trajectory(rolling, run, max_samples=samples, timeout_s=budget)
        elif run.kind == "constant":
            traj = trajectories.constant_speed(
                rolling, run.omega, motor_accel=extra.motor_accel, **common
            )
        elif run.kind == "square":
            traj = trajectories.square_path(rolling, **common)
        elif run.kind == "functions":
            traj = trajectories.motor_run(rolling, list(run.functions), kind="functions", **common)
        else:
            ramp = min(1.0, run.t_end / 4) if extra.t_ramp is None else extra.t_ramp
            traj = trajectories.circle_path(
                rolling, run.lam, omega=run.drive, t_ramp=ramp, **common
            )
    except trajectories.InputError as exc:
        names = _SETUP_NAMES.get(run.kind, {})
        loc = (names.get(exc.loc[0], exc.loc[0]), *exc.loc[1:]) if exc.loc else exc.loc
        raise FieldError(loc, exc.msg, exc.kind) from None
    except spatial.SimulationTimeout as exc:
        raise FieldError(("t_end",), f"simulation took too long: {exc}", "timeout") from None
    except spatial.SimulationFailed as exc:  # what drives the run made it fail
        raise FieldError(drive, f"simulation failed: {exc}", "diverged") from None
    except (FieldError, ValidationError):
        raise
    except ValueError as exc:
        raise FieldError(drive, str(exc)) from None
    if not traj.is_finite():
        raise FieldError(drive, "simulation diverged (non-finite state)", "diverged")
    traj.leg_quat = leg_poses.leg_rotations(rolling, traj)
    return traj


class GaitRun(GaitSetup):
    """The design's gait set-up, and what only a gait run sets."""

    body_height: float | None = si_field(
        None, "Shell-centre height (m); empty: R1 + clearance.", "m", gt=0, le=10
    )
    clearance: float = si_field(
        0.01, "Default height of the shell above the ground (m).", "m", ge=0, le=10
    )
    dt: float = si_field(0.02, "Output step (s).", "s", ge=1e-4, le=10)
    body_shift: Literal["optimal", "uniform"] = Field(
        "optimal", description="How the body shifts between swings: `optimal` or `uniform`."
    )


#: A gait sample carries ~56 values (four legs' hips, knees, feet, joints, stance), four times
#: a simulation sample: a gait gets a quarter of the run's sample bound, so that its response
#: stays within the size (~40 MB) and time of the other runs' (200 000 samples were 140 MB,
#: over 20 s).
GAIT_SAMPLE_SHARE = 4


def run_gait(
    design: RollingDesign, gait: GaitSetup, *, max_samples: int | None = None
) -> walking.Gait:
    """The crawl gait of ``gait`` for the design (``walking.crawl_gait``); ``ValueError``
    naming the field (the gait set-up's names).  ``max_samples``: the run's sample bound (by
    default the settings'), of which a gait takes ``1 / GAIT_SAMPLE_SHARE``."""
    run = gait if isinstance(gait, GaitRun) else GaitRun.model_validate(gait.model_dump())
    bound = get_settings().max_samples if max_samples is None else max_samples
    samples = max(1, bound // GAIT_SAMPLE_SHARE)
    fields = run.model_dump(include=set(GaitRun.model_fields))
    return walking.crawl_gait(design, **fields, max_samples=samples)
