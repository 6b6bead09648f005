"""Run a tracked design's simulation set-up: the one call behind the API's ``/simulate``, the
viewer's Run button, the CLI's ``simulate`` and the sweeps' ``simulate`` analysis.

:func:`run_simulation` takes a :class:`~.design.TrackedDesign` (its params, variant, slope
form, pipe, mechanism, joints, drive set-up and :class:`~.design.SimulationSetup`) and
dispatches once on the set-up's mode (torques, profile, hold), in its pipe
(:func:`.pipe_run.run_in_pipe`: γ from the axis, the wall check, the traction verdict) or on
the plane of ``params.gamma``.  Its errors are :class:`~app.core.errors.FieldError` at the
set-up field at fault (``torques.<i>`` a motion function that does not parse, ``t_end`` a run
over its wall-clock budget, ``torques``/``profile`` a run that diverged), so every caller
translates them the same way.  Its limits default to the server's :class:`Settings`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydantic import BaseModel, Field, ValidationError

from app.core.config import run_limits
from app.core.control.tracked_compare import (
    applied,
    closed_loop_of,
    compared,
    pipe_control_report,
    plane_controlled,
)
from app.core.control.tracked_trace import ControlReport, control_report
from app.core.errors import FieldError
from app.core.motion import MotionEvaluationError, MotionSyntaxError, compile_expression

from .design import SimulationSetup, TrackedDesign
from .dynamics import TrackedModel
from .environment import EnvironmentUsed
from .pipe_run import PipeRun, TractionVerdict, holding_torques, run_in_pipe
from .pipes import Pipe
from .simulate import InitialState, SimulationDiverged, SimulationResult, SimulationTimeout
from .simulate import simulate as simulate_model
from .wall_contacts import WallContact

__all__ = ["DesignRun", "SimulationReport", "run_simulation", "setup_drive"]


class SimulationReport(BaseModel):
    """A tracked run as JSON (the API's ``/simulate`` response, the CLI's ``simulate``): the
    per-sample columns (SI), the slope used and, in a pipe, the wall check and verdicts."""

    t: list[float]
    x_C: list[float]
    y_C: list[float]
    z_C: list[float]
    beta: list[float]
    alpha1: list[float]
    alpha2: list[float]
    alpha_dot1: list[float]
    alpha_dot2: list[float]
    V_C: list[float]
    M_n1: list[float]
    M_n2: list[float]
    s_C: list[float] = Field(
        description="C's displacement along the pipe axis (m, signed): the in-plane "
        "coordinate of the plane of motion at β = 0 (x_C is the lateral one)."
    )
    v_s: list[float] = Field(description="C's velocity along the pipe axis, V cos β (m/s, signed).")
    a_s: list[float] = Field(description="C's acceleration along the pipe axis (m/s²).")
    warnings: list[str]
    environment: EnvironmentUsed | None = Field(
        None, description="With a request's `environment`: the forces used and how."
    )
    gamma: float = Field(description="Slope γ the dynamics used (rad).")
    gamma_source: str = Field(
        description="Where γ came from: `pipe` (its axis), `override` (the request's or the "
        "design's `gamma`) or `params` (no pipe)."
    )
    pipe: Pipe | None = Field(None, description="The pipe as run (tilted to γ if overridden).")
    clearance: list[float] | None = Field(
        None, description="Smallest clearance of any part to the wall per sample (m)."
    )
    contacts: list[WallContact] | None = Field(
        None, description="Wall contacts: time, part, clearance (m), wall and words."
    )
    stopped_at: float | None = Field(
        None, description="Time the run stopped at its first contact (policy `stop`)."
    )
    verdict: str | None = Field(None, description="What happened in the pipe, in words.")
    traction: TractionVerdict | None = Field(
        None,
        description="Whether the wall friction carries the run: climbs, holds, rolls_back, slides.",
    )
    control: ControlReport | None = Field(
        None,
        description="With a `controller` or a `disturbance`: set-point vs measured per loop, "
        "the torques asked for against the motor limit, saturation events and, with "
        "`compare_open_loop`, the open loop on the same disturbance.",
    )


@dataclass(frozen=True)
class DesignRun:
    """A design's run: the samples, the slope used and where it came from (``pipe``,
    ``override``, ``params``), and in a pipe the wall check and the verdicts."""

    result: SimulationResult
    gamma: float
    gamma_source: str
    pipe_run: PipeRun | None
    warnings: tuple[str, ...]
    control: ControlReport | None = None  # with a controller or a disturbance

    def columns(self) -> dict[str, list[float]]:
        """The per-sample columns of a CSV: the result's, and in a pipe ``clearance``."""
        data: dict[str, Any] = self.result.as_dict()
        data.pop("warnings", None)
        if self.pipe_run is not None:
            data["clearance"] = self.pipe_run.clearance.tolist()
        return data

    def report(self, environment: EnvironmentUsed | None = None) -> SimulationReport:
        """The run as its typed report (``environment``: the forces an environment set)."""
        run = self.pipe_run
        in_pipe = {}
        if run is not None:
            in_pipe = dict(
                pipe=run.pipe,
                clearance=run.clearance.tolist(),
                contacts=run.contacts,
                stopped_at=run.stopped_at,
                verdict=run.verdict,
                traction=run.traction,
            )
        columns = {k: v for k, v in self.result.as_dict().items() if k != "warnings"}
        return SimulationReport(
            **columns,
            warnings=list(self.warnings),
            environment=environment,
            gamma=float(self.gamma),
            gamma_source=self.gamma_source,
            control=self.control,
            **in_pipe,
        )


def setup_drive(setup: SimulationSetup) -> dict[str, Any]:
    """What drives a run of ``setup``: ``torques`` and ``t_end``, the ``profile`` (its own
    duration) or ``hold`` and ``t_end`` (keyword arguments of :func:`.pipe_run.run_in_pipe`)."""
    if setup.mode == "profile":
        if setup.profile is None:
            raise FieldError(("profile",), "profile: mode 'profile' needs a profile")
        return {"profile": setup.profile}
    if setup.mode == "hold":
        return {"hold": True, "t_end": setup.t_end}
    return {"torques": tuple(setup.torques), "t_end": setup.t_end}


def _check_functions(setup: SimulationSetup) -> None:
    if setup.mode != "torques":
        return
    for i, value in enumerate(setup.torques):
        if isinstance(value, str):
            try:
                compile_expression(value)
            except MotionSyntaxError as exc:
                raise FieldError(("torques", i), str(exc), "motion_syntax") from None


def run_simulation(
    design: TrackedDesign,
    *,
    in_pipe: bool = True,
    initial: InitialState | None = None,
    press_force: float | None = None,
    sprocket_torque_limit: float | None = None,
    max_samples: int | None = None,
    timeout_s: float | None = None,
) -> DesignRun:
    """Run ``design.simulation`` (module docstring).  ``in_pipe=False``: on the plane of
    ``params.gamma`` (the set-up's ``gamma`` overrides it), no wall check.  ``press_force``
    (N per track) defaults to the drive set-up's payload; ``max_samples`` and ``timeout_s``
    to the settings (:func:`app.core.config.run_limits`)."""
    setup = design.simulation
    _check_functions(setup)
    drive = setup_drive(setup)
    at = ("profile",) if setup.mode == "profile" else ("torques",)
    samples, budget = run_limits(max_samples, timeout_s)
    limits = {"max_samples": samples, "timeout_s": budget, "initial": initial, "dt": setup.dt}
    control = closed_loop_of(setup)
    if control and setup.mode == "profile":
        raise FieldError(
            ("controller",),
            "controller: a profile run follows its motion by inverse dynamics; control and "
            "disturbances act on a torque or hold run",
        )
    try:
        if in_pipe:

            def pipe_run(**loop) -> PipeRun:
                return run_in_pipe(
                    design.params,
                    design.pipe,
                    design.mechanism,
                    design.joints,
                    variant=design.variant,
                    slope_form=design.slope_form,
                    gamma=setup.gamma,
                    press_force=design.drives.payload if press_force is None else press_force,
                    sprocket_torque_limit=sprocket_torque_limit,
                    **{"contact_policy": setup.contacts, **loop},
                    **drive,
                    **limits,
                )

            run = pipe_run(**control)
            report = None
            if control:
                # the whole open-loop path, its first contact reported (not cut there)
                opened = (
                    pipe_run(**control, feedback=False, contact_policy="continue")
                    if compared(setup)
                    else None
                )
                report = pipe_control_report(run, opened)
            return DesignRun(run.result, run.gamma, run.gamma_source, run, run.warnings, report)
        params = design.params
        if setup.gamma is not None:
            params = params.model_copy(update={"gamma": setup.gamma})
        model = TrackedModel(params, variant=design.variant, slope_form=design.slope_form)
        if drive.pop("hold", False):
            drive["torques"] = holding_torques(model, 0.0 if initial is None else initial.beta)
        source = "override" if setup.gamma is not None else "params"
        if control:
            run, opened = plane_controlled(model, drive, control, compared(setup), limits)
            report = control_report(run.trace, applied(run.result), open_loop=opened)
            result = run.result
            return DesignRun(result, params.gamma, source, None, tuple(result.warnings), report)
        result = simulate_model(model, **drive, **limits)
        return DesignRun(result, params.gamma, source, None, tuple(result.warnings))
    except MotionEvaluationError as exc:
        raise FieldError(("torques",), str(exc), "motion_domain") from None
    except SimulationTimeout as exc:
        raise FieldError(("t_end",), f"simulation took too long: {exc}", "timeout") from None
    except SimulationDiverged as exc:  # what drives the run made it diverge
        raise FieldError(at, f"simulation diverged: {exc}", "diverged") from None
    except (FieldError, ValidationError):  # they name their own field
        raise
    except ValueError as exc:
        raise FieldError(at, str(exc)) from None
