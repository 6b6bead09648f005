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

from pydantic import ValidationError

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
from .pipe_run import PipeRun, holding_torques, run_in_pipe
from .simulate import InitialState, SimulationDiverged, SimulationResult, SimulationTimeout
from .simulate import simulate as simulate_model

__all__ = ["DesignRun", "run_simulation", "setup_drive"]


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

    def as_dict(self) -> dict[str, Any]:
        """The run as JSON values: the per-sample columns, ``warnings``, ``gamma``,
        ``gamma_source`` and, in a pipe, ``pipe``, ``clearance``, ``contacts``,
        ``stopped_at``, ``verdict`` and ``traction`` (the fields of the API's response)."""
        data: dict[str, Any] = self.result.as_dict()
        data["warnings"] = list(self.warnings)
        data["gamma"] = float(self.gamma)
        data["gamma_source"] = self.gamma_source
        run = self.pipe_run
        if run is not None:
            data.update(
                pipe=run.pipe.model_dump(mode="json"),
                clearance=run.clearance.tolist(),
                contacts=[c.model_dump(mode="json") for c in run.contacts],
                stopped_at=run.stopped_at,
                verdict=run.verdict,
                traction=run.traction.model_dump(mode="json"),
            )
        if self.control is not None:
            data["control"] = self.control.model_dump(mode="json")
        return data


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
