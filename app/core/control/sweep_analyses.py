"""Closed-loop control in the sweeps and the optimisation (registered with
:mod:`app.core.sweeps.registry`).

``control`` runs a tracked design's closed-loop set-up (``simulation.controller``, its
``disturbance``) in its pipe and gives the costs of :func:`.tuning.run_costs` — path error,
energy, peak torque, ... — so a sweep or ``scipy.optimize`` search over the controller's
fields by dotted path (``simulation.controller.heading_bandwidth``, or the gains of a loop
given explicitly, ``simulation.controller.heading_pid.kp``) weighs the cost the user picks.
"""

from __future__ import annotations

import math

from app.core.control.tuning import RunCosts, run_costs
from app.core.designs import Design
from app.core.errors import FieldError
from app.core.sweeps.registry import BOOL, FLOAT, Analysis, register


def _control(d: Design, cache: dict) -> dict:
    from app.core.tracked.simulation_run import run_simulation

    setup = d.tracked.simulation
    if setup.controller is None:
        raise FieldError(
            ("simulation", "controller"),
            "simulation.controller: the set-up has no controller (set e.g. "
            '{"heading_hold": true} in fixed)',
        )
    run = run_simulation(d.tracked).pipe_run  # the server's limits, as for the API's run
    assert run is not None and run.control is not None
    out = run_costs(run.result, run.control).model_dump()
    out["contact"] = bool(run.contacts)
    out["first_contact_time"] = run.contacts[0].time if run.contacts else math.nan
    return out


register(
    Analysis(
        "control",
        ("tracked",),
        {
            **dict.fromkeys(RunCosts.model_fields, FLOAT),
            "contact": BOOL,
            "first_contact_time": FLOAT,
        },
        _control,
        description="The design's closed-loop run in its pipe (simulation.controller and "
        "disturbance): path_error (RMS lateral offset), max_lateral, heading_error, "
        "speed_error, energy the motors deliver, peak_torque, saturated_time; "
        "first_contact_time is NaN without a contact.",
        chunk=8,
    ),
)
