"""The validation report's typed rows: one quantity of a paper beside the studio and an
independent check, with the relative difference and a verdict.

A row compares three things.  ``paper``: the paper's stated figure, or its printed
equation evaluated for the case.  ``studio``: the studio's value(s) -- the first one is the
studio's model (compared with the check); a value with ``role="print"`` is the studio's
implementation of the printed form (compared with ``paper``).  ``check``: an independent
engine (MuJoCo on the studio's export or model, a closed form, a sympy derivation).

Verdicts (:func:`judge`):

* ``agrees`` -- the studio's model matches the check, and the paper (where it gives a
  number) matches too;
* ``differs`` -- the studio matches the check but the paper does not; ``reason`` says why
  and ``doc`` links the section of ``docs/derivations.md`` / ``docs/mechanism.md``;
* ``fails`` -- the studio disagrees with its independent check (or with the print it claims
  to reproduce): a defect, never expected in a committed report;
* ``not run`` -- the check's engine is not installed (the row says which).
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import BaseModel, Field, model_validator

Verdict = Literal["agrees", "differs", "fails", "not run"]
Family = Literal["tracked", "rolling"]
VERDICTS: tuple[Verdict, ...] = ("agrees", "differs", "fails", "not run")

Subset = Literal["fast", "full"]
"""Which validation cases run: the fast checks, or all of them."""


class Value(BaseModel):
    """One number (or a statement where the source gives none) with what it is."""

    label: str = Field(description="Where the value comes from, e.g. 'consistent variant'.")
    value: float | None = Field(None, description="The number, in the row's unit.")
    text: str = Field("", description="A statement where there is no single number.")
    role: Literal["model", "print", "other"] = Field(
        "model",
        description="model: compared with the check; print: the studio's implementation of "
        "the printed form, compared with the paper; other: shown only.",
    )


MAX_CURVE_POINTS = 400
"""A plot's curve keeps at most this many points (evenly strided, the last one kept) at 6
significant digits: enough for the eye, small enough for a committed report."""


def _sig(v: float) -> float:
    return float(f"{v:.6g}") if math.isfinite(v) else v


class Curve(BaseModel):
    label: str
    x: list[float]
    y: list[float]
    style: Literal["solid", "dashed", "dots"] = "solid"

    @model_validator(mode="after")
    def _thin(self) -> Curve:
        if len(self.x) != len(self.y):
            raise ValueError("x and y must have the same length")
        n = len(self.x)
        if n > MAX_CURVE_POINTS:
            step = math.ceil(n / MAX_CURVE_POINTS)
            keep = list(range(0, n, step))
            if keep[-1] != n - 1:
                keep.append(n - 1)
            self.x = [self.x[i] for i in keep]
            self.y = [self.y[i] for i in keep]
        self.x = [_sig(v) for v in self.x]
        self.y = [_sig(v) for v in self.y]
        return self


class Plot(BaseModel):
    title: str
    x_label: str
    y_label: str
    curves: list[Curve]


class Row(BaseModel):
    """One validated quantity."""

    id: str = Field(description="Stable identifier, e.g. 'tracked/eq4.20/turn-inertia'.")
    family: Family
    source: str = Field(description="Equation / figure / section of the paper, e.g. 'eq. 4.20'.")
    quantity: str
    unit: str = ""
    paper: Value
    studio: list[Value]
    check: Value
    check_method: str = Field(description="The independent engine and how it was used.")
    rel_diff: float | None = Field(
        None, description="(studio model − check) / |check|; None when not comparable."
    )
    paper_rel_diff: float | None = Field(
        None, description="(paper − check) / |check|; None when the paper gives no number."
    )
    tolerance: float = Field(description="Relative tolerance of studio vs check.")
    verdict: Verdict
    reason: str = ""
    doc: str = Field("", description="Derivation section, e.g. 'docs/derivations.md#d2'.")
    plot: Plot | None = None
    slow: bool = Field(False, description="Part of the slow subset (make validate only).")
    seconds: float = Field(0.0, description="Wall-clock time of the case that made the row.")


class Engine(BaseModel):
    name: str
    version: str | None = Field(None, description="None: not installed.")


class Report(BaseModel):
    """The whole report: provenance, the rows and how long the parts took."""

    title: str = "Locomotion Studio validation report"
    studio_version: str
    created: str = Field(description="UTC date and time, ISO 8601.")
    engines: list[Engine]
    subset: Subset
    seconds: dict[str, float] = Field(description="Wall-clock time per subset run.")
    rows: list[Row]

    def counts(self) -> dict[str, int]:
        out = dict.fromkeys(VERDICTS, 0)
        for row in self.rows:
            out[row.verdict] += 1
        return out


def rel(a: float | None, b: float | None, atol: float = 0.0) -> float | None:
    """(a − b)/|b|; 0 where both are within ``atol`` of each other and of 0 (a relative
    difference to zero means nothing); None if either is missing or b is 0."""
    if a is None or b is None or not (math.isfinite(a) and math.isfinite(b)):
        return None
    if abs(a - b) <= atol and abs(b) <= atol:
        return 0.0
    return (a - b) / abs(b) if b != 0 else None


def close(a: float, b: float, tol: float, atol: float) -> bool:
    """|a − b| ≤ tol·|b| + atol (any a, b for an infinite tol: a bound, not a value)."""
    return math.isinf(tol) or abs(a - b) <= tol * abs(b) + atol


def judge(
    studio: list[Value],
    check: Value,
    paper: Value,
    *,
    tol: float,
    paper_tol: float | None = None,
    atol: float = 1e-12,
    differs_because: str = "",
    missing: str = "",
) -> tuple[Verdict, str, float | None, float | None]:
    """The verdict, its reason and the two relative differences of a row (module doc).
    ``atol``: values this close count as equal (row unit; a relative difference to 0 means
    nothing).  ``missing``: the engine that is not installed (verdict ``not run``)."""
    paper_tol = tol if paper_tol is None else paper_tol
    model = next((v for v in studio if v.role == "model"), None)
    m = model.value if model is not None else None
    d_model = rel(m, check.value, atol)
    d_paper = rel(paper.value, check.value, atol)
    for v in studio:
        if v.role == "print" and paper.value is not None:
            if v.value is None or not close(v.value, paper.value, 1e-6, atol):
                return (
                    "fails",
                    f"the studio's {v.label} does not reproduce the print",
                    d_model,
                    d_paper,
                )
    if missing:
        return "not run", f"{missing} is not installed", None, rel(paper.value, m, atol)
    if m is None or check.value is None:
        return "fails", "no comparable check value", d_model, d_paper
    if not close(m, check.value, tol, atol):
        shown = f"{d_model:+.2e}" if d_model is not None else f"{m - check.value:+.2e} (absolute)"
        return "fails", f"studio and check differ by {shown} (tolerance {tol:g})", d_model, d_paper
    if paper.value is not None and not close(paper.value, check.value, paper_tol, atol):
        return "differs", differs_because or "the paper's value differs", d_model, d_paper
    if paper.value is None and differs_because:
        return "differs", differs_because, d_model, d_paper
    return "agrees", "", d_model, d_paper


def make_row(
    *,
    id: str,
    family: Family,
    source: str,
    quantity: str,
    unit: str,
    paper: Value,
    studio: list[Value],
    check: Value,
    check_method: str,
    tol: float,
    paper_tol: float | None = None,
    atol: float = 1e-12,
    differs_because: str = "",
    note: str = "",
    doc: str = "",
    plot: Plot | None = None,
    missing: str = "",
) -> Row:
    """A row with its verdict (:func:`judge`); ``note`` is the reason shown when it agrees
    (e.g. why a value within the paper's bound is what it is)."""
    verdict, reason, d_model, d_paper = judge(
        studio,
        check,
        paper,
        tol=tol,
        paper_tol=paper_tol,
        atol=atol,
        differs_because=differs_because,
        missing=missing,
    )
    return Row(
        id=id,
        family=family,
        source=source,
        quantity=quantity,
        unit=unit,
        paper=paper,
        studio=studio,
        check=check,
        check_method=check_method,
        rel_diff=d_model,
        paper_rel_diff=d_paper,
        tolerance=tol,
        verdict=verdict,
        reason=note if verdict == "agrees" and note else reason,
        doc=doc,
        plot=plot,
    )
