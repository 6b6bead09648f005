"""Sweep analyses: registry name → outputs (dotted names ``<analysis>.<output>``).

Two kinds:

* **vectorized** (``fit``): computed in-process over all points at once — points are grouped
  by their non-joint inputs (same mechanism and pipe) and each group's joint rows go through
  ``check_fit_batch`` in one call;
* **per point** (``autofit``, ``envelope``, ``elbow``, ``simulate``, ``sqr``, ``cqr``): run in
  chunks on an executor (:mod:`app.core.sweeps.executor`) by :func:`run_chunk`, which applies
  each point to the design (invalid points become row errors) and caches results that depend
  only on the mechanism / pipe within a chunk.

:func:`evaluate_point` is the point-by-point reference: the single calls of the studio.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from app.core.designs import Design
from app.core.sweeps.spec import SweepPlan, SweepSpecError, apply_point, plain

BOOL, FLOAT = "b", "f"


@dataclass(frozen=True)
class Analysis:
    name: str
    families: tuple[str, ...]
    outputs: dict[str, str]  # output name (without prefix) → kind (BOOL | FLOAT)
    point: Callable[[Design, dict], dict[str, Any]]
    vectorized: bool = False
    description: str = ""
    chunk: int = 64
    """Most points of one executor task (small for slow analyses: quick cancel, even load)."""

    def columns(self) -> dict[str, str]:
        return {f"{self.name}.{k}": v for k, v in self.outputs.items()}


def _key(*models) -> str:
    return json.dumps([m.model_dump(mode="json") for m in models], sort_keys=True)


def _cached(cache: dict, key: str, fn):
    if key not in cache:
        try:
            cache[key] = ("ok", fn())
        except (ValueError, ArithmeticError, RuntimeError) as exc:
            cache[key] = ("err", exc)
    kind, value = cache[key]
    if kind == "err":
        raise value
    return value


# ----------------------------------------------------------------------------- tracked
def _fit(d: Design, cache: dict) -> dict:
    from app.core.tracked.fit import check_fit

    t = d.tracked
    r = check_fit(t.mechanism, t.joints, t.pipe)
    return {"fits": r.fits, "min_clearance": r.min_clearance, "stable": r.stable}


def _autofit(d: Design, cache: dict) -> dict:
    from app.core.tracked.autofit import autofit

    t = d.tracked
    r = _cached(cache, "autofit" + _key(t.mechanism, t.pipe), lambda: autofit(t.mechanism, t.pipe))
    return {
        "fits": bool(r.joints is not None and r.fit is not None and r.fit.fits),
        "slack": r.slack,
        "stance": r.stance,
    }


def _envelope(d: Design, cache: dict) -> dict:
    from app.core.tracked.envelope import envelope

    mech = d.tracked.mechanism
    e = _cached(cache, "envelope" + _key(mech), lambda: envelope(mech))
    vr = e.vertical_diameter_range
    return {
        "round_min_diameter": e.round_min_diameter,
        "duct_min_width": e.duct_min_width,
        "vertical_min_diameter": vr[0] if vr else None,
        "vertical_max_diameter": vr[1] if vr else None,
        "vertical_range": (vr[1] - vr[0]) if vr else 0.0,
    }


def _elbow(d: Design, cache: dict) -> dict:
    from app.core.tracked.elbow import elbow_passage

    t = d.tracked
    r = _cached(
        cache,
        "elbow" + _key(t.mechanism, t.pipe, t.elbow),
        lambda: elbow_passage(t.mechanism, None, t.pipe, t.elbow.bend_radius, t.elbow.plane),
    )
    wc = r.worst_clearance
    return {
        "passes": r.passes,
        "worst_clearance": wc if math.isfinite(wc) else None,
        "min_bend_radius": r.min_bend_radius,
    }


SIMULATION_TIMEOUT_S = 60.0


def _simulate(d: Design, cache: dict) -> dict:
    from app.core.tracked.dynamics import TrackedModel
    from app.core.tracked.simulate import simulate

    t = d.tracked
    s = t.simulation
    model = TrackedModel(t.params, variant=t.variant, slope_form=t.slope_form)
    if s.mode == "profile":
        r = simulate(model, profile=s.profile, dt=s.dt, timeout_s=SIMULATION_TIMEOUT_S)
    else:
        r = simulate(
            model, torques=s.torques, t_end=s.t_end, dt=s.dt, timeout_s=SIMULATION_TIMEOUT_S
        )
    return {
        "x_C_end": float(r.x_C[-1]),
        "y_C_end": float(r.y_C[-1]),
        "beta_end": float(r.beta[-1]),
        "V_C_end": float(r.V_C[-1]),
        "V_C_max": float(np.max(np.abs(r.V_C))),
    }


# ----------------------------------------------------------------------------- rolling
def _rolling(d: Design, cache: dict) -> dict:
    from app.core.rolling import analyze

    return dict(analyze(d.rolling))


_ROLLING_OUT = {
    k: FLOAT for k in ("I_ball", "I_legs", "I", "M_mc", "r_mc", "theta_mc", "phi_ddot", "max_slope")
}

ANALYSES: dict[str, Analysis] = {
    a.name: a
    for a in (
        Analysis(
            "fit",
            ("tracked",),
            {"fits": BOOL, "min_clearance": FLOAT, "stable": BOOL},
            _fit,
            vectorized=True,
            description="Fit check of the design's joints in its pipe.",
        ),
        Analysis(
            "autofit",
            ("tracked",),
            {"fits": BOOL, "slack": FLOAT, "stance": FLOAT},
            _autofit,
            description="Widest resting stance / pressing pose in the pipe.",
            chunk=32,
        ),
        Analysis(
            "envelope",
            ("tracked",),
            {
                "round_min_diameter": FLOAT,
                "duct_min_width": FLOAT,
                "vertical_min_diameter": FLOAT,
                "vertical_max_diameter": FLOAT,
                "vertical_range": FLOAT,
            },
            _envelope,
            description="Smallest round pipe and duct, vertical-pipe range.",
            chunk=8,
        ),
        Analysis(
            "elbow",
            ("tracked",),
            {"passes": BOOL, "worst_clearance": FLOAT, "min_bend_radius": FLOAT},
            _elbow,
            description="Passage of the design's elbow (auto-fit along the way).",
            chunk=8,
        ),
        Analysis(
            "simulate",
            ("tracked",),
            {
                "x_C_end": FLOAT,
                "y_C_end": FLOAT,
                "beta_end": FLOAT,
                "V_C_end": FLOAT,
                "V_C_max": FLOAT,
            },
            _simulate,
            description="The design's simulation set-up (torques or profile).",
            chunk=16,
        ),
        Analysis(
            "sqr",
            ("sqr",),
            _ROLLING_OUT,
            _rolling,
            description="SQR analyze (rigorous).",
            chunk=256,
        ),
        Analysis(
            "cqr",
            ("cqr",),
            _ROLLING_OUT,
            _rolling,
            description="CQR analyze (rigorous).",
            chunk=256,
        ),
    )
}


def check_analyses(family: str, names: list[str]) -> None:
    seen = set()
    for i, name in enumerate(names):
        a = ANALYSES.get(name)
        if a is None:
            raise SweepSpecError(
                ("analyses", i),
                f"unknown analysis {name!r}; known: "
                + ", ".join(k for k, v in ANALYSES.items() if family in v.families),
            )
        if family not in a.families:
            raise SweepSpecError(
                ("analyses", i), f"analysis {name!r} is not available for the {family} family"
            )
        if name in seen:
            raise SweepSpecError(("analyses", i), f"analysis {name!r} given twice")
        seen.add(name)


def output_columns(names: list[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for n in names:
        out.update(ANALYSES[n].columns())
    return out


def _err(exc: BaseException) -> str:
    from app.core.errors import error_message

    return error_message(exc) if isinstance(exc, ValueError) else f"{type(exc).__name__}: {exc}"


def evaluate_point(
    design: Design, names: list[str], cache: dict | None = None
) -> tuple[dict, str | None]:
    """Outputs of the analyses ``names`` for one design (single calls) and the errors."""
    cache = {} if cache is None else cache
    out: dict[str, Any] = {}
    errors = []
    for n in names:
        a = ANALYSES[n]
        try:
            for k, v in a.point(design, cache).items():
                out[f"{n}.{k}"] = v
        except Exception as exc:  # noqa: BLE001 - a failing point is a row error
            errors.append(f"{n}: {_err(exc)}")
    return out, ("; ".join(errors) or None)


def run_chunk(
    base_doc: dict, paths: dict, names: list[str], indices: list[int], points: dict[str, list]
) -> list[tuple[int, dict, str | None]]:
    """Executor task: the per-point analyses ``names`` of the points ``indices``
    (``points``: user path → values, aligned with ``indices``)."""
    cache: dict = {}
    rows = []
    for k, i in enumerate(indices):
        point = {p: v[k] for p, v in points.items()}
        try:
            design = apply_point(base_doc, paths, point)
        except ValueError as exc:
            rows.append((int(i), {}, str(exc)))
            continue
        out, err = evaluate_point(design, names, cache)
        rows.append((int(i), out, err))
    return rows


# ----------------------------------------------------------------------------- vectorized fit
def _codes(col: np.ndarray) -> np.ndarray:
    if col.dtype == object:
        _, inv = np.unique(
            np.array([json.dumps(plain(v), sort_keys=True) for v in col]), return_inverse=True
        )
    else:
        _, inv = np.unique(col, return_inverse=True)
    return inv.ravel()


def fit_vectorized(plan: SweepPlan, rows: np.ndarray) -> tuple[dict[str, np.ndarray], list]:
    """``fit`` over the points ``rows`` (indices): outputs aligned with ``rows`` and a list of
    ``(position in rows, error)``."""
    from pydantic import ValidationError

    from app.core.errors import error_message
    from app.core.tracked.fit import check_fit_batch
    from app.core.tracked.mechanism import JOINT_NAMES, Mechanism, joints_within_limits
    from app.core.tracked.pipes import Pipe

    n = len(rows)
    fits = np.zeros(n, dtype=bool)
    stable = np.zeros(n, dtype=bool)
    clear = np.full(n, np.nan)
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
            for m in members:
                errors.append((int(m), "fit: joints must be numbers"))
            continue
        try:
            doc = _doc_with(plan, point)
            mech = Mechanism.model_validate(doc["tracked"]["mechanism"])
            Pipe.model_validate(doc["tracked"]["pipe"])
            valid = joints_within_limits(mech, q) & np.all(np.abs(q) <= 10, axis=1)
            if not valid.any():
                raise ValueError("joints: outside their limits")
            k0 = int(np.flatnonzero(valid)[0])
            for j, name in enumerate(JOINT_NAMES):
                doc["tracked"]["joints"][name] = float(q[k0, j])
            d = Design.model_validate(doc)
            t = d.tracked
            res = check_fit_batch(t.mechanism, q[valid], t.pipe)
        except (ValueError, ValidationError) as exc:
            msg = error_message(exc)
            errors.extend((int(m), msg) for m in members)
            continue
        good = members[valid]
        fits[good] = res["fits"]
        stable[good] = res["stable"]
        clear[good] = res["min_clearance"]
        ok_mask[good] = True
        errors.extend((int(m), "joints: outside their limits") for m in members[~valid])
    return {
        "fit.fits": fits,
        "fit.min_clearance": clear,
        "fit.stable": stable,
        "_ok": ok_mask,
    }, errors


def _doc_with(plan: SweepPlan, point: dict) -> dict:
    import copy

    from app.core.sweeps.spec import set_path

    doc = copy.deepcopy(plan.base_doc)
    for u, v in point.items():
        set_path(doc, plan.paths[u], plain(v))
    return doc
