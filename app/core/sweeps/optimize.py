"""Optimisation over design parameters with scipy.optimize (COBYLA, derivative-free).

The variables are design paths with bounds (optimised in the unit cube), the objective is one
sweep output (``envelope.vertical_range``, ``elbow.min_bend_radius``, ...) to minimise or
maximise, the constraints are outputs with ``>=`` / ``<=`` bounds.  Every evaluation is the
point-by-point analysis (:func:`app.core.sweeps.analyses.evaluate_point`); an invalid point or
a missing output counts as infeasible.  The number of evaluations is bounded
(``max_evaluations``) and so, with ``time_budget_s``, is its wall-clock time: no evaluation
starts after the budget and the best feasible point so far is the answer; the result reports the optimum, each constraint's value, slack and
whether it is active, and every evaluation made.  A caller following the search gets each
evaluation as it is made (``on_evaluation``) and may stop it (``stop``: no evaluation starts
once it answers true; the answer is then the best feasible point so far, as for the budget).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, JsonValue
from scipy.optimize import minimize

from app.core.designs import Design, Family
from app.core.sweeps.analyses import ANALYSES, evaluate_point, output_columns
from app.core.sweeps.spec import SweepSpecError, apply_point, base_design, check_path, full_path

MAX_EVALUATIONS = 500
PENALTY = 1e3


class Variable(BaseModel):
    model_config = ConfigDict(extra="forbid")
    lo: float = Field(allow_inf_nan=False)
    hi: float = Field(allow_inf_nan=False)
    start: float | None = Field(None, allow_inf_nan=False)


class Constraint(BaseModel):
    model_config = ConfigDict(extra="forbid")
    output: str
    op: Literal[">=", "<="] = ">="
    value: float = Field(allow_inf_nan=False)


class OptimizeSpec(BaseModel):
    model_config = ConfigDict(extra="forbid")

    family: Family = "tracked"
    design_id: str | None = Field(None, max_length=100)
    variables: dict[str, Variable] = Field(min_length=1, max_length=8)
    fixed: dict[str, JsonValue] = Field(default_factory=dict, max_length=256)
    objective: str = Field(description="Output to optimise, e.g. 'envelope.vertical_range'.")
    sense: Literal["min", "max"] = Field(
        "min", description="min: the smallest objective is best; max: the largest."
    )
    constraints: list[Constraint] = Field(default_factory=list, max_length=16)
    max_evaluations: int = Field(60, ge=2, le=MAX_EVALUATIONS)


class Evaluation(BaseModel):
    """One evaluation of the search: the point, the objective and constraint values, or why
    it failed."""

    point: dict[str, float] = Field(description="The design parameters evaluated (SI).")
    objective: float | None
    constraints: list[float | None] = Field(description="The constrained outputs' values.")
    error: str | None
    feasible: bool = Field(
        False, description="Objective made, no error, every constraint within 1e-9 of its bound."
    )


def is_feasible(spec: OptimizeSpec, rec: dict[str, Any]) -> bool:
    """An evaluation counts for the optimum: its objective was made, without error, and every
    constraint holds (within 1e-9 of its bound: COBYLA lands on active ones)."""
    if rec["objective"] is None or rec["error"]:
        return False
    for c, v in zip(spec.constraints, rec["constraints"], strict=True):
        if v is None or (v < c.value - 1e-9 if c.op == ">=" else v > c.value + 1e-9):
            return False
    return True


def best_so_far(spec: OptimizeSpec, evaluations: list[dict[str, Any]]) -> list[int | None]:
    """After each evaluation, the index of the best feasible one until then (the first of
    equals; None while there is none): the last is the optimum's."""
    better = (lambda a, b: a > b) if spec.sense == "max" else (lambda a, b: a < b)
    best: int | None = None
    out: list[int | None] = []
    for i, r in enumerate(evaluations):
        if r.get("feasible") and (
            best is None or better(r["objective"], evaluations[best]["objective"])
        ):
            best = i
        out.append(best)
    return out


def best_index(spec: OptimizeSpec, evaluations: list[dict[str, Any]]) -> int | None:
    """The index of the best feasible evaluation (the first of equals), or None."""
    running = best_so_far(spec, evaluations)
    return running[-1] if running else None


class ConstraintActivity(BaseModel):
    """A constraint at the optimum: its value, how far inside its bound, active or not."""

    output: str
    op: Literal[">=", "<="]
    bound: float
    value: float | None
    slack: float = Field(description="How far the optimum is inside the bound (output units).")
    active: bool = Field(description="Within 1 % of the bound.")


class OptimizeSummary(BaseModel):
    """The result without its evaluations (a job's status sends those once, beside it)."""

    success: bool
    message: str
    stopped_by_budget: bool = Field(description="The time budget ended the search.")
    cancelled: bool = Field(False, description="A cancel ended the search.")
    optimum: dict[str, float] | None = Field(description="The best feasible point (SI).")
    objective: float | None
    constraints: list[ConstraintActivity] = Field(description="At the optimum.")
    bounds_active: dict[str, bool] = Field(description="Per variable: at its lo or hi bound.")
    n_evaluations: int


class OptimizeResult(OptimizeSummary):
    """What :func:`optimize` answers (the ``/api/optimize`` response)."""

    evaluations: list[Evaluation]


def _analysis_of(output: str) -> str:
    return output.split(".", 1)[0]


def validate(spec: OptimizeSpec, stored: Design | None = None) -> tuple[Design, list[str]]:
    from app.core.sweeps.spec import SweepSpec

    fake = SweepSpec(
        family=spec.family,
        parameters={"x": {"values": [0]}},
        fixed=spec.fixed,
        analyses=["fit"] if spec.family == "tracked" else [spec.family],
    )
    base = base_design(fake, stored)
    doc = base.model_dump(mode="json")
    for path, v in spec.variables.items():
        try:
            check_path(doc, spec.family, path)
        except ValueError as exc:
            raise SweepSpecError(("variables", path), str(exc)) from None
        if not v.lo < v.hi:
            raise SweepSpecError(("variables", path), "needs lo < hi")
    names: list[str] = []
    outs = [("objective",), *[("constraints", i, "output") for i in range(len(spec.constraints))]]
    for loc, out in zip(outs, [spec.objective, *[c.output for c in spec.constraints]], strict=True):
        a = _analysis_of(out)
        if a not in ANALYSES or spec.family not in ANALYSES[a].families:
            raise SweepSpecError(loc, f"unknown output {out!r} for the {spec.family} family")
        if out not in output_columns([a]):
            raise SweepSpecError(
                loc,
                f"analysis {a!r} has no output {out!r}; it has " + ", ".join(output_columns([a])),
            )
        if a not in names:
            names.append(a)
    return base, names


def optimize(
    spec: OptimizeSpec,
    stored: Design | None = None,
    *,
    time_budget_s: float | None = None,
    on_evaluation: Callable[[dict[str, Any]], None] | None = None,
    stop: Callable[[], bool] | None = None,
) -> OptimizeResult:
    """The search of ``spec`` on ``stored`` (or the family's default design); see the module."""
    base, names = validate(spec, stored)
    deadline = math.inf if time_budget_s is None else time.monotonic() + time_budget_s
    out_of_time = False
    cancelled = False
    doc = base.model_dump(mode="json")
    paths = {p: full_path(spec.family, p) for p in spec.variables}
    lo = np.array([v.lo for v in spec.variables.values()])
    hi = np.array([v.hi for v in spec.variables.values()])
    evaluations: list[dict[str, Any]] = []
    memo: dict[tuple, dict] = {}
    cache: dict = {}

    def evaluate(u: np.ndarray) -> dict:
        x = lo + np.clip(u, 0, 1) * (hi - lo)
        key = tuple(np.round(x, 12))
        if key in memo:
            return memo[key]
        point = dict(zip(spec.variables, (float(v) for v in x), strict=True))
        rec: dict[str, Any] = {"point": point, "objective": None, "constraints": [], "error": None}
        try:
            design = apply_point(doc, paths, point)
            out, err = evaluate_point(design, names, cache)
            rec["error"] = err
        except ValueError as exc:
            out, rec["error"] = {}, str(exc)
        obj = out.get(spec.objective)
        rec["objective"] = obj
        rec["constraints"] = [out.get(c.output) for c in spec.constraints]
        rec["feasible"] = is_feasible(spec, rec)
        evaluations.append(rec)
        memo[key] = rec
        if on_evaluation is not None:
            on_evaluation(rec)
        return rec

    def exhausted(u) -> bool:
        """No evaluation left (count or time) for a point not evaluated yet."""
        nonlocal out_of_time, cancelled
        if tuple(np.round(lo + np.clip(u, 0, 1) * (hi - lo), 12)) in memo:
            return False
        if len(evaluations) >= spec.max_evaluations:
            return True
        if cancelled or (stop is not None and stop()):
            cancelled = True
            return True
        if time.monotonic() >= deadline:
            out_of_time = True
            return True
        return False

    def f(u):
        if exhausted(u):
            return PENALTY
        r = evaluate(u)
        v = r["objective"]
        if v is None or not math.isfinite(v):
            return PENALTY
        return -v if spec.sense == "max" else v

    def g(k):
        c = spec.constraints[k]

        def fun(u):
            if exhausted(u):
                return -1.0
            v = evaluate(u)["constraints"][k]
            if v is None or (isinstance(v, float) and not math.isfinite(v)):
                return -PENALTY
            v = float(v)
            return v - c.value if c.op == ">=" else c.value - v

        return fun

    u0 = np.array(
        [
            ((v.start if v.start is not None else (v.lo + v.hi) / 2) - v.lo) / (v.hi - v.lo)
            for v in spec.variables.values()
        ]
    )
    cons = [{"type": "ineq", "fun": g(k)} for k in range(len(spec.constraints))]
    res = minimize(
        f,
        np.clip(u0, 0, 1),
        method="COBYLA",
        constraints=cons,
        bounds=[(0.0, 1.0)] * len(lo),
        options={"maxiter": spec.max_evaluations, "rhobeg": 0.25, "tol": 1e-4},
    )

    # the best feasible evaluation (COBYLA's last iterate may be slightly infeasible)
    i_best = best_index(spec, evaluations)
    best = evaluations[i_best] if i_best is not None else None
    activity = []
    if best is not None:
        for c, v in zip(spec.constraints, best["constraints"], strict=True):
            slack = float(v) - c.value if c.op == ">=" else c.value - float(v)
            scale = max(abs(c.value), 1e-6)
            activity.append(
                {
                    "output": c.output,
                    "op": c.op,
                    "bound": c.value,
                    "value": v,
                    "slack": slack,
                    "active": bool(slack <= 1e-2 * scale),
                }
            )
        bound_active = {
            p: bool(
                min(
                    best["point"][p] - spec.variables[p].lo, spec.variables[p].hi - best["point"][p]
                )
                <= 1e-3 * (spec.variables[p].hi - spec.variables[p].lo)
            )
            for p in spec.variables
        }
    else:
        bound_active = {}
    return OptimizeResult(
        success=best is not None,
        message=(
            "optimum among the feasible evaluations"
            if best is not None
            else "no feasible point found"
        )
        + (
            f"; stopped by the time budget of {time_budget_s:g} s after "
            f"{len(evaluations)} evaluations"
            if out_of_time
            else ""
        )
        + (f"; cancelled after {len(evaluations)} evaluations" if cancelled else "")
        + f" (scipy: {res.message})",
        stopped_by_budget=out_of_time,
        cancelled=cancelled,
        optimum=best["point"] if best else None,
        objective=best["objective"] if best else None,
        constraints=activity,
        bounds_active=bound_active,
        n_evaluations=len(evaluations),
        evaluations=evaluations,
    )
