"""The viewer's calls into the tracked robot's core: check inputs, run a simulation.

No physics here: the model, the integration and the profiles are ``app.core.tracked``'s.
This module only turns a stored :class:`TrackedDesign` into a core call and the core's
errors into messages a user can act on (:class:`RunError`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from app.core.motion import MotionEvaluationError, MotionSyntaxError, compile_expression
from app.core.tracked.design import TrackedDesign
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.profiles import profile_duration
from app.core.tracked.simulate import (
    SimulationDiverged,
    SimulationResult,
    SimulationTimeout,
    simulate,
)


class RunError(Exception):
    """A run the user can fix (bad input, diverged, too long); the message says how."""


@dataclass(frozen=True)
class RunOutcome:
    result: SimulationResult
    elapsed_s: float
    mode: str


@dataclass(frozen=True)
class ExpressionCheck:
    ok: bool
    message: str = ""
    column: int | None = None
    warnings: tuple[str, ...] = ()


def check_expression(text: str) -> ExpressionCheck:
    """Parse a motion function of ``time``; on a syntax error say where."""
    if not text.strip():
        return ExpressionCheck(False, "enter a motion function of time, e.g. 0.2*sin(time)")
    try:
        fn = compile_expression(text)
    except MotionSyntaxError as exc:
        return ExpressionCheck(False, exc.message, exc.column)
    return ExpressionCheck(True, warnings=tuple(fn.warnings))


def duration_of(design: TrackedDesign) -> float | None:
    """The profile's own duration (s) in profile mode, else ``None``."""
    setup = design.simulation
    if setup.mode == "profile" and setup.profile is not None:
        return profile_duration(setup.profile)
    return None


def run_design(design: TrackedDesign, *, max_samples: int, timeout_s: float | None) -> RunOutcome:
    """Simulate the design's simulation set-up; raise :class:`RunError` for user errors.

    Torque mode runs ``t_end`` seconds; profile mode runs for the profile's own duration.
    """
    setup = design.simulation
    model = TrackedModel(design.params, variant=design.variant, slope_form=design.slope_form)
    started = time.perf_counter()
    try:
        if setup.mode == "profile":
            if setup.profile is None:
                raise RunError("choose a motion profile")
            result = simulate(
                model,
                profile=setup.profile,
                dt=setup.dt,
                max_samples=max_samples,
                timeout_s=timeout_s,
            )
        else:
            for i, value in enumerate(setup.torques, start=1):
                if isinstance(value, str):
                    check = check_expression(value)
                    if not check.ok:
                        raise RunError(f"M_n{i}: column {check.column}: {check.message}")
            result = simulate(
                model,
                torques=tuple(setup.torques),
                t_end=setup.t_end,
                dt=setup.dt,
                max_samples=max_samples,
                timeout_s=timeout_s,
            )
    except RunError:
        raise
    except MotionSyntaxError as exc:
        raise RunError(f"motion function: {exc}") from None
    except MotionEvaluationError as exc:
        raise RunError(f"motion function: {exc}") from None
    except SimulationDiverged as exc:
        raise RunError(f"the simulation diverged: {exc}") from None
    except SimulationTimeout as exc:
        raise RunError(f"the simulation took too long: {exc}") from None
    except ValueError as exc:
        raise RunError(str(exc)) from None
    return RunOutcome(result=result, elapsed_s=time.perf_counter() - started, mode=setup.mode)
