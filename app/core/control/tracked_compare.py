"""A design's closed-loop run and its open-loop comparison, as the design's run reports them.

:func:`app.core.tracked.simulation_run.run_simulation` calls these when the set-up has a
``controller`` or a ``disturbance``: the run itself goes through
:func:`.tracked_run.simulate_controlled` (in the pipe via
:func:`app.core.tracked.pipe_run.run_in_pipe`), and with ``compare_open_loop`` the same
command is played back without feedback on the same plant, its wall contact and verdict
beside the closed loop's.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from app.core.control.tracked_run import ControlledRun, simulate_controlled
from app.core.control.tracked_trace import ControlReport, OpenLoopRun, control_report
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.pipe_run import PipeRun
from app.core.tracked.simulate import SimulationResult

__all__ = ["applied", "closed_loop_of", "compared", "pipe_control_report", "plane_controlled"]


def closed_loop_of(setup) -> dict[str, Any]:
    """The set-up's ``controller`` and ``disturbance`` as keyword arguments of
    :func:`~app.core.tracked.pipe_run.run_in_pipe`; empty for an open-loop set-up."""
    if setup.controller is None and setup.disturbance is None:
        return {}
    return {"controller": setup.controller, "disturbance": setup.disturbance}


def compared(setup) -> bool:
    """Whether the set-up asks for the open loop beside the closed one."""
    return setup.controller is not None and setup.controller.compare_open_loop


def applied(result: SimulationResult) -> np.ndarray:
    """The held torques (n, 2) of a run."""
    return np.stack([result.M_n1, result.M_n2], axis=-1)


def _open_loop(result: SimulationResult, first_contact=None, verdict=None) -> OpenLoopRun:
    return OpenLoopRun(
        x_C=result.x_C.tolist(),
        beta=result.beta.tolist(),
        V_C=result.V_C.tolist(),
        M_n1=result.M_n1.tolist(),
        M_n2=result.M_n2.tolist(),
        max_lateral=float(np.max(np.abs(result.x_C))),
        first_contact=first_contact,
        verdict=verdict,
    )


def pipe_control_report(run: PipeRun, opened: PipeRun | None) -> ControlReport:
    """The controller's report of a run in the pipe, the open loop's run beside it."""
    other = None
    if opened is not None:
        hit = opened.contacts[0].time if opened.contacts else None
        other = _open_loop(opened.result, hit, opened.verdict)
    assert run.control is not None
    return control_report(run.control, applied(run.result), open_loop=other)


def plane_controlled(
    model: TrackedModel, drive: dict, loop: dict, compare: bool, limits: dict
) -> tuple[ControlledRun, OpenLoopRun | None]:
    """The closed-loop run on the plane (no pipe, no wall) and, if ``compare``, its open
    loop."""
    from app.core.control.tracked import TrackedController

    ctl = loop["controller"] or TrackedController()
    kw = dict(
        torques=drive["torques"],
        t_end=drive["t_end"],
        disturbance=loop["disturbance"],
        **limits,
    )
    run = simulate_controlled(model, ctl, **kw)
    other = None
    if compare:
        other = _open_loop(simulate_controlled(model, ctl, feedback=False, **kw).result)
    return run, other
