"""The tracked robot's sweep analyses: fit, auto-fit, envelope, elbow, simulation, drive
torques and traction (registered with :mod:`app.core.sweeps.registry`).

``fit`` and ``drives`` are vectorized: points are grouped by their non-joint inputs (same
mechanism, pipe, drive set-up, ...) and each group's joint rows go through one batched call
(``check_fit_batch``, ``holding_torques``). Categorical results are numeric codes:
``drives.limiting_drive_index`` (:data:`~app.core.tracked.mechanism.JOINT_NAMES` order) and
``traction.limited_by_code`` (:data:`LIMITED_BY_CODES`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable

import numpy as np

from app.core.designs import Design
from app.core.errors import FieldError
from app.core.sweeps.registry import (
    ANALYSES,
    BOOL,
    FLOAT,
    Analysis,
    _cached,
    _key,
    register,
    row_error,
)
from app.core.sweeps.spec import SweepPlan, plain
from app.core.tracked.mechanism import JOINT_NAMES


def _fit(d: Design, cache: dict) -> dict:
    from app.core.tracked.pipe_checks import fit_of

    r = fit_of(d.tracked)
    return {"fits": r.fits, "min_clearance": r.min_clearance, "stable": r.stable}


def _autofit(d: Design, cache: dict) -> dict:
    from app.core.tracked.pipe_checks import autofit_of

    t = d.tracked
    r = _cached(cache, "autofit" + _key(t.mechanism, t.pipe), lambda: autofit_of(t))
    return {
        "fits": bool(r.joints is not None and r.fit is not None and r.fit.fits),
        "slack": r.slack,
        "stance": r.stance,
    }


def _envelope(d: Design, cache: dict) -> dict:
    from app.core.tracked.pipe_checks import envelope_of

    t = d.tracked
    e = _cached(cache, "envelope" + _key(t.mechanism), lambda: envelope_of(t))
    vr = e.vertical_diameter_range
    return {
        "round_min_diameter": e.round_min_diameter,
        "duct_min_width": e.duct_min_width,
        "vertical_min_diameter": vr[0] if vr else None,
        "vertical_max_diameter": vr[1] if vr else None,
        "vertical_range": (vr[1] - vr[0]) if vr else 0.0,
    }


def _elbow(d: Design, cache: dict) -> dict:
    from app.core.tracked.pipe_checks import elbow_of

    t = d.tracked
    r = _cached(cache, "elbow" + _key(t.mechanism, t.pipe, t.elbow), lambda: elbow_of(t, t.elbow))
    wc = r.worst_clearance
    return {
        "passes": r.passes,
        "worst_clearance": wc if math.isfinite(wc) else None,
        "min_bend_radius": r.min_bend_radius,
    }


def _simulate(d: Design, cache: dict) -> dict:
    from app.core.tracked.simulation_run import run_simulation

    run = run_simulation(d.tracked).pipe_run  # the server's limits, as for the API's run
    r = run.result
    first = run.contacts[0].time if run.contacts else math.nan
    return {
        "x_C_end": float(r.x_C[-1]),
        "y_C_end": float(r.y_C[-1]),
        "beta_end": float(r.beta[-1]),
        "V_C_end": float(r.V_C[-1]),
        "V_C_max": float(np.max(np.abs(r.V_C))),
        "s_C_end": float(r.s_C[-1]),
        "v_s_end": float(r.v_s[-1]),
        "gamma": float(run.gamma),
        "contact": bool(run.contacts),
        "first_contact_time": float(first),
        "slides": run.traction.motion == "slides",
    }


# ----------------------------------------------------------------------------- drives, traction
LIMITING_TIE = 1e-12
"""Margins within this of the smallest count as tied: the first of them (JOINT_NAMES order)
is the limiting drive, so the index does not hang on rounding between the two sides."""


def _drive_columns(peak: np.ndarray, rated: np.ndarray) -> dict[str, np.ndarray]:
    """``drives`` outputs of peak torques ``peak`` (k, 6) rated at ``rated`` (6,)."""
    margin = 1.0 - peak / rated
    least = margin.min(axis=1)
    out: dict[str, np.ndarray] = {}
    for j, name in enumerate(JOINT_NAMES):
        out[f"{name}_torque"] = peak[:, j]
        out[f"{name}_margin"] = margin[:, j]
    out["min_margin"] = least
    out["ok"] = np.all(peak <= rated, axis=1)
    out["limiting_drive_index"] = np.argmax(
        margin <= (least + LIMITING_TIE)[:, None], axis=1
    ).astype(float)
    out["rated_torque"] = np.full(len(peak), float(rated.max()))
    return out


def _drives(d: Design, cache: dict) -> dict:
    from app.core.tracked.design import design_drive_torques

    r = design_drive_torques(d.tracked)
    cols = _drive_columns(
        np.array([[x.peak for x in r.ratings]]), np.array([x.rated_torque for x in r.ratings])
    )
    return {k: (bool(v[0]) if k == "ok" else float(v[0])) for k, v in cols.items()}


def _drives_batch(d: Design, q: np.ndarray) -> dict[str, np.ndarray]:
    """``drives`` for the joint rows ``q`` (k, 6) of the design ``d`` (its mechanism and drive
    set-up): the holding torques of all rows in one ``holding_torques`` call, rated as
    ``design_drive_torques`` → ``drive_torques`` → ``servos.rate_drives`` rate them."""
    from app.core.tracked.drives import holding_torques, load_case
    from app.core.tracked.servos import rate_drives

    t = d.tracked
    s = t.drives
    loads = load_case(s.load_case, t.mechanism, s.case_payload)
    if s.placement == "centre":
        peak = np.abs(holding_torques(t.mechanism, q, loads))
    else:  # the points of application depend on each row's pose (edges): one row at a time
        from app.core.tracked.load_placement import place_loads
        from app.core.tracked.mechanism import Joints

        peak = np.array(
            [
                np.abs(
                    holding_torques(
                        t.mechanism,
                        row,
                        place_loads(loads, t.mechanism, Joints.from_array(row), s.placement),
                    )
                )
                for row in np.atleast_2d(q)
            ]
        )
    rated = np.array(
        [r.rated_torque for r in rate_drives(np.zeros(6), s.servo, None, s.rated_fraction)]
    )
    return _drive_columns(peak, rated)


LIMITED_BY_CODES: dict[str | None, int] = {
    None: 0,
    "fit": 1,
    "friction": 2,
    "servo": 3,
    "track_motor": 4,
}
"""``traction.limited_by_code`` / ``hold_limited_by_code``: 0 nothing (it can climb / hold),
1 fit (not both tracks on the wall), 2 friction, 3 servo (positioning drives over their rating
at the press force needed), 4 track_motor (sprocket torque over the limit); -1 another reason."""


def _traction(d: Design, cache: dict) -> dict:
    from app.core.tracked.traction import traction

    t = d.tracked
    s = t.drives
    key = (
        "traction"
        + _key(t.mechanism, t.pipe, t.joints, t.params)
        + json.dumps([s.safety_factor, s.servo, s.rated_fraction])
    )
    r = _cached(
        cache,
        key,
        lambda: traction(
            t.mechanism,
            t.pipe,
            joints=t.joints,
            safety_factor=s.safety_factor,
            servo=s.servo,
            rated_fraction=s.rated_fraction,
            params=t.params,
        ),
    )
    return {
        "can_hold": bool(r.can_hold),
        "can_climb": bool(r.can_climb),
        "required_press_force": r.required_press_force,
        "required_drive_torque": r.required_drive_torque,
        "sprocket_torque": r.sprocket_torque,
        "max_press_force": r.max_press_force,
        "mu": r.mu,
        "limited_by_code": float(LIMITED_BY_CODES.get(r.limited_by, -1)),
        "hold_limited_by_code": float(LIMITED_BY_CODES.get(r.hold_limited_by, -1)),
    }


def _codes(col: np.ndarray) -> np.ndarray:
    if col.dtype == object:
        _, inv = np.unique(
            np.array([json.dumps(plain(v), sort_keys=True) for v in col]), return_inverse=True
        )
    else:
        _, inv = np.unique(col, return_inverse=True)
    return inv.ravel()


def _vectorized(
    plan: SweepPlan,
    rows: np.ndarray,
    name: str,
    compute: Callable[[Design, np.ndarray], dict[str, np.ndarray]],
) -> tuple[dict[str, np.ndarray], list]:
    """Analysis ``name`` over the points ``rows`` (indices) of a tracked sweep: points with
    the same non-joint inputs form a group, validated once (mechanism, pipe, the design with
    the group's first joint row within limits), and ``compute(design, q)`` gets the group's
    joint rows within limits ``q`` (k, 6) at once.  Returns the outputs aligned with ``rows``
    (``"<name>.<output>"``; booleans False and floats NaN where ``_ok`` is False) and a list of
    ``(position in rows, error)``."""
    from app.core.tracked.mechanism import Mechanism, joints_within_limits
    from app.core.tracked.pipes import Pipe

    kinds = ANALYSES[name].outputs
    n = len(rows)
    values = {
        k: (np.zeros(n, dtype=bool) if kind == BOOL else np.full(n, np.nan))
        for k, kind in kinds.items()
    }
    ok_mask = np.zeros(n, dtype=bool)
    errors: list[tuple[int, str]] = []
    joint_cols = {}
    struct = []
    for user, full in plan.paths.items():
        parts = full.split(".")
        if parts[:2] == ["tracked", "joints"] and len(parts) == 3 and parts[2] in JOINT_NAMES:
            joint_cols[JOINT_NAMES.index(parts[2])] = user
        else:
            struct.append(user)
    if struct:
        codes = np.stack([_codes(plan.inputs[u][rows]) for u in struct], axis=1)
        _, group = np.unique(codes, axis=0, return_inverse=True)
        group = group.ravel()
    else:
        group = np.zeros(n, dtype=int)
    order = np.argsort(group, kind="stable")
    bounds = np.flatnonzero(np.diff(group[order])) + 1
    base_q = np.array([plan.base_doc["tracked"]["joints"][j] for j in JOINT_NAMES], dtype=float)
    for members in np.split(order, bounds):
        if len(members) == 0:
            continue
        first = int(rows[members[0]])
        point = {u: plan.inputs[u][first] for u in struct}
        q = np.tile(base_q, (len(members), 1))
        try:
            for j, u in joint_cols.items():
                q[:, j] = np.asarray(plan.inputs[u][rows[members]], dtype=float)
        except (TypeError, ValueError):
            errors.extend((int(m), "joints must be numbers") for m in members)
            continue
        try:
            doc = _doc_with(plan, point)
            mech = Mechanism.model_validate(doc["tracked"]["mechanism"])
            Pipe.model_validate(doc["tracked"]["pipe"])
            valid = joints_within_limits(mech, q) & np.all(np.abs(q) <= 10, axis=1)
            if not valid.any():
                raise FieldError(("joints",), "joints: outside their limits")
            k0 = int(np.flatnonzero(valid)[0])
            for j, jn in enumerate(JOINT_NAMES):
                doc["tracked"]["joints"][jn] = float(q[k0, j])
            res = compute(Design.model_validate(doc), q[valid])
        except Exception as exc:  # noqa: BLE001 - a failing group is row errors, as per point
            errors.extend((int(m), row_error(exc)) for m in members)
            continue
        good = members[valid]
        for k in kinds:
            values[k][good] = res[k]
        ok_mask[good] = True
        errors.extend((int(m), "joints: outside their limits") for m in members[~valid])
    out = {f"{name}.{k}": v for k, v in values.items()}
    out["_ok"] = ok_mask
    return out, errors


def _fit_batch(d: Design, q: np.ndarray) -> dict[str, np.ndarray]:
    from app.core.tracked.fit import check_fit_batch

    t = d.tracked
    return check_fit_batch(t.mechanism, q, t.pipe)


def fit_vectorized(plan: SweepPlan, rows: np.ndarray) -> tuple[dict[str, np.ndarray], list]:
    """``fit`` over the points ``rows`` (indices): outputs aligned with ``rows`` and a list of
    ``(position in rows, error)``."""
    return _vectorized(plan, rows, "fit", _fit_batch)


def drives_vectorized(plan: SweepPlan, rows: np.ndarray) -> tuple[dict[str, np.ndarray], list]:
    """``drives`` over the points ``rows`` (indices), as :func:`fit_vectorized`."""
    return _vectorized(plan, rows, "drives", _drives_batch)


def _doc_with(plan: SweepPlan, point: dict) -> dict:
    import copy

    from app.core.sweeps.spec import set_path

    doc = copy.deepcopy(plan.base_doc)
    for u, v in point.items():
        set_path(doc, plan.paths[u], plain(v))
    return doc


def _outputs(names: str) -> dict[str, str]:
    """Output kinds in order from ``"fits? min_clearance stable?"`` (``?``: a boolean)."""
    return {n.rstrip("?"): BOOL if n.endswith("?") else FLOAT for n in names.split()}


_DRIVE_OUTPUTS = " ".join(f"{n}_{k}" for n in JOINT_NAMES for k in ("torque", "margin"))

register(
    Analysis(
        "fit",
        ("tracked",),
        _outputs("fits? min_clearance stable?"),
        _fit,
        batch=fit_vectorized,
        description="Fit check of the design's joints in its pipe.",
    ),
    Analysis(
        "autofit",
        ("tracked",),
        _outputs("fits? slack stance"),
        _autofit,
        description="Widest resting stance / pressing pose in the pipe.",
        chunk=32,
    ),
    Analysis(
        "envelope",
        ("tracked",),
        _outputs(
            "round_min_diameter duct_min_width vertical_min_diameter vertical_max_diameter "
            "vertical_range"
        ),
        _envelope,
        description="Smallest round pipe and duct, vertical-pipe range.",
        chunk=8,
    ),
    Analysis(
        "elbow",
        ("tracked",),
        _outputs("passes? worst_clearance min_bend_radius"),
        _elbow,
        description="Passage of the design's elbow (auto-fit along the way).",
        chunk=8,
    ),
    Analysis(
        "simulate",
        ("tracked",),
        _outputs(
            "x_C_end y_C_end beta_end V_C_end V_C_max s_C_end v_s_end gamma contact? "
            "first_contact_time slides?"
        ),
        _simulate,
        description="The design's simulation set-up (torques, profile or hold) in its "
        "pipe: γ from the pipe, the wall check and its contact policy, the traction "
        "verdict; first_contact_time is NaN without a contact.",
        chunk=16,
    ),
    Analysis(
        "drives",
        ("tracked",),
        _outputs(_DRIVE_OUTPUTS + " min_margin ok? limiting_drive_index rated_torque"),
        _drives,
        batch=drives_vectorized,
        description="Positioning-drive holding torques (N·m, peak |τ|) of the design's "
        "joints under its drive set-up (drives.load_case, payload, servo, rated_fraction), "
        "margins 1 − peak/rated, ok (all within rated), min_margin, limiting_drive_index "
        "(0-5: " + ", ".join(JOINT_NAMES) + ").",
    ),
    Analysis(
        "traction",
        ("tracked",),
        _outputs(
            "can_hold? can_climb? required_press_force required_drive_torque sprocket_torque "
            "max_press_force mu limited_by_code hold_limited_by_code"
        ),
        _traction,
        description="Hold / climb in the design's pipe at its joints (μ of pipe.surface, "
        "drives.safety_factor, servo, rated_fraction; params): press force (N), drive and "
        "sprocket torques (N·m); limited_by_code 0 nothing, 1 fit, 2 friction, 3 servo, "
        "4 track_motor.",
        chunk=32,
    ),
)
