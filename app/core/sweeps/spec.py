"""Sweep specification: parameters, sampling, point generation and applying a point to a design.

A parameter path is a dotted field name of the design (``tracked.pipe.diameter``) or, in the
short form, relative to the family's model (``pipe.diameter`` → ``tracked.pipe.diameter`` for
the tracked family, ``shell.R1`` → ``rolling.shell.R1`` for sqr/cqr).  Results name inputs by
the path as given by the user.

Sampling: ``grid`` — Cartesian product of every parameter's ``grid [lo, hi, n]`` (linspace)
or ``values [...]``; ``random`` / ``lhs`` — ``n`` points, each parameter drawn from its
``range [lo, hi]`` (or the ends of its grid) uniformly or by a Latin hypercube
(``scipy.stats.qmc.LatinHypercube``), a ``values`` parameter picks a value by the same draw.
A point is applied through ``Design.model_validate`` so an invalid point becomes a per-row
error, never a crash.
"""

from __future__ import annotations

import copy
import json
import math
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    JsonValue,
    TypeAdapter,
    ValidationError,
    model_validator,
)
from scipy.stats import qmc

from app.core.designs import ROLLING_FAMILIES, Design, Family, new_design
from app.core.errors import FieldError, error_loc, error_message
from app.core.sweeps.registry import SweepSpecError, check_analyses

Sampling = Literal["grid", "random", "lhs"]
MAX_VALUES = 100_000
"""Most values (grid n or list length) one parameter may have."""


class ParameterSpec(BaseModel):
    """Exactly one of ``grid``, ``values`` or ``range``."""

    model_config = ConfigDict(extra="forbid")

    grid: tuple[float, float, int] | None = Field(
        None, description="[lo, hi, n]: n evenly spaced values from lo to hi."
    )
    values: list[JsonValue] | None = Field(None, min_length=1, max_length=MAX_VALUES)
    range: tuple[float, float] | None = Field(None, description="[lo, hi] for random / lhs.")

    @model_validator(mode="after")
    def _one(self) -> ParameterSpec:
        given = [k for k in ("grid", "values", "range") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of grid, values or range")
        if self.grid is not None:
            lo, hi, n = self.grid
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise FieldError(("grid",), "grid: lo and hi must be finite")
            if not 1 <= n <= MAX_VALUES:
                raise FieldError(("grid",), f"grid: n must be within [1, {MAX_VALUES}]")
        if self.values is not None:
            for k, v in enumerate(self.values):
                if isinstance(v, float) and not math.isfinite(v):
                    raise FieldError(("values",), f"values: item {k} is {v}; values must be finite")
        if self.range is not None:
            lo, hi = self.range
            if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
                raise FieldError(("range",), "range: needs finite lo ≤ hi")
        return self

    def count(self) -> int | None:
        if self.grid is not None:
            return int(self.grid[2])
        if self.values is not None:
            return len(self.values)
        return None


class SweepSpec(BaseModel):
    model_config = ConfigDict(extra="forbid")

    family: Family = "tracked"
    design_id: str | None = Field(
        None, max_length=100, description="Start from this stored design."
    )
    parameters: dict[str, ParameterSpec] = Field(min_length=1, max_length=32)
    fixed: dict[str, JsonValue] = Field(default_factory=dict, max_length=256)
    analyses: list[str] = Field(min_length=1, max_length=16)
    sampling: Sampling = "grid"
    n: int | None = Field(None, ge=1, description="Number of points (random, lhs).")
    seed: int | None = Field(None, ge=0, le=2**32 - 1)


# ----------------------------------------------------------------------------- paths
def full_path(family: str, path: str) -> str:
    """``pipe.diameter`` → ``tracked.pipe.diameter`` (or ``rolling....``); full paths unchanged."""
    root = "rolling" if family in ROLLING_FAMILIES else "tracked"
    if path.split(".", 1)[0] in ("tracked", "rolling"):
        return path
    return f"{root}.{path}"


def _walk(doc: dict, parts: list[str]):
    node: Any = doc
    for p in parts[:-1]:
        if not isinstance(node, dict) or p not in node or not isinstance(node[p], dict):
            return None
        node = node[p]
    if not isinstance(node, dict) or parts[-1] not in node:
        return None
    return node


def check_path(doc: dict, family: str, path: str) -> str:
    """The full path of ``path`` if it names a field of the design document, else ValueError."""
    full = full_path(family, path)
    parts = full.split(".")
    if not all(parts) or _walk(doc, parts) is None:
        raise ValueError(
            f"{path!r} is not a field of a {family} design (dotted field names, "
            f"e.g. 'pipe.diameter')"
        )
    return full


def set_path(doc: dict, full: str, value: Any) -> None:
    parts = full.split(".")
    node = _walk(doc, parts)
    if node is None:
        raise ValueError(f"{full}: not a field of the design")
    node[parts[-1]] = value


def get_path(doc: dict, full: str) -> Any:
    parts = full.split(".")
    node = _walk(doc, parts)
    if node is None:
        raise KeyError(full)
    return node[parts[-1]]


def plain(value: Any) -> Any:
    """numpy scalars → Python scalars (for pydantic and JSON)."""
    if isinstance(value, np.generic):
        return value.item()
    return value


def apply_point(base_doc: dict, paths: dict[str, str], point: dict[str, Any]) -> Design:
    """The design ``base_doc`` with ``point`` (user path → value) applied; raises ValueError
    (message "<path>: <why>") for an invalid point."""
    doc = copy.deepcopy(base_doc)
    for user, value in point.items():
        set_path(doc, paths[user], plain(value))
    try:
        return Design.model_validate(doc)
    except ValidationError as exc:
        raise ValueError(error_message(exc)) from None


# ----------------------------------------------------------------------------- plan
class SweepPlan:
    """A validated sweep: the base design document, the full paths and the input columns."""

    def __init__(self, spec: SweepSpec, base: Design, inputs: dict[str, np.ndarray]):
        self.spec = spec
        self.base = base
        self.base_doc = base.model_dump(mode="json")
        self.paths = {p: full_path(spec.family, p) for p in spec.parameters}
        self.inputs = inputs
        self.n_points = len(next(iter(inputs.values()))) if inputs else 0

    def point(self, i: int) -> dict[str, Any]:
        return {k: plain(v[i]) for k, v in self.inputs.items()}

    def design(self, i: int) -> Design:
        return apply_point(self.base_doc, self.paths, self.point(i))


def point_count(spec: SweepSpec) -> int:
    """Points the sweep will have (without generating them)."""
    if spec.sampling == "grid":
        total = 1
        for name, p in spec.parameters.items():
            c = p.count()
            if c is None:
                raise SweepSpecError(
                    ("parameters", name, "range"), "grid sampling needs grid or values, not range"
                )
            total *= c
        return total
    if spec.n is None:
        raise SweepSpecError(("n",), f"{spec.sampling} sampling needs n (the number of points)")
    return spec.n


def _as_column(values: list) -> np.ndarray:
    arr = np.asarray(values)
    if arr.dtype.kind in "fiub":
        return arr
    return np.asarray(values, dtype=object)


def sample_inputs(spec: SweepSpec) -> dict[str, np.ndarray]:
    """The input columns (user path → values of every point); the same again for grid
    sampling and for random / lhs with a seed."""
    names = list(spec.parameters)
    if spec.sampling == "grid":
        axes = []
        for name in names:
            p = spec.parameters[name]
            if p.grid is not None:
                lo, hi, n = p.grid
                axes.append(np.linspace(lo, hi, int(n)))
            else:
                axes.append(_as_column(p.values))
        idx = np.meshgrid(*[np.arange(len(a)) for a in axes], indexing="ij")
        return {n: a[i.ravel()] for n, a, i in zip(names, axes, idx, strict=True)}
    n = int(spec.n)
    d = len(names)
    if spec.sampling == "lhs":
        u = qmc.LatinHypercube(d=d, seed=spec.seed).random(n)
    else:
        u = np.random.default_rng(spec.seed).random((n, d))
    out: dict[str, np.ndarray] = {}
    for k, name in enumerate(names):
        p = spec.parameters[name]
        if p.values is not None:
            vals = _as_column(p.values)
            out[name] = vals[np.minimum((u[:, k] * len(vals)).astype(int), len(vals) - 1)]
        else:
            lo, hi = p.range if p.range is not None else p.grid[:2]
            out[name] = lo + (hi - lo) * u[:, k]
    return out


def base_design(spec: SweepSpec, stored: Design | None = None) -> Design:
    """The design swept: ``stored`` (from ``design_id``) or the family's default, with
    ``fixed`` applied; SweepSpecError naming ``fixed.<path>`` when a fixed value is bad."""
    if stored is not None:
        if stored.family != spec.family:
            raise SweepSpecError(
                ("design_id",), f"the design is a {stored.family} design, not {spec.family}"
            )
        design = stored
    else:
        design = new_design(spec.family)
    doc = design.model_dump(mode="json")
    full: dict[str, str] = {}
    for path, value in spec.fixed.items():
        try:
            full[path] = check_path(doc, spec.family, path)
            set_path(doc, full[path], value)
        except ValueError as exc:
            raise SweepSpecError(("fixed", path), str(exc)) from None
    try:
        return Design.model_validate(doc)
    except ValidationError as exc:
        raise SweepSpecError(_fixed_loc(exc, full), error_message(exc)) from None


def field_type(design: BaseModel, full: str) -> Any:
    """The type and bounds of the design field at the dotted path ``full`` (its annotation
    with its ``Field`` constraints), to check a value before it is applied."""
    *parents, name = full.split(".")
    node: Any = design
    for part in parents:
        node = getattr(node, part)
    info = type(node).model_fields[name]
    return Annotated[info.annotation, info]


def check_parameter(design: BaseModel, full: str, p: ParameterSpec, path: str) -> None:
    """A parameter's ``values`` have the type (strictly: ``true`` or ``"0.3"`` are not numbers)
    and bounds of the field they set; ``grid`` and ``range`` ends lie within its bounds.
    SweepSpecError at the value at fault."""
    kind = field_type(design, full)
    loc = ("parameters", path)
    if p.values is not None:
        try:
            TypeAdapter(list[kind]).validate_json(json.dumps(p.values), strict=True)
        except ValidationError as exc:
            err = exc.errors(include_url=False)[0]
            where = (*loc, "values", *err["loc"])
            raise SweepSpecError(where, f"{path}: {err['msg']}") from None
    ends = p.grid[:2] if p.grid is not None else p.range
    for k, end in enumerate(ends or ()):
        try:
            TypeAdapter(kind).validate_python(float(end))
        except ValidationError as exc:
            which = "grid" if p.grid is not None else "range"
            msg = exc.errors(include_url=False)[0]["msg"]
            raise SweepSpecError((*loc, which, k), f"{path}: {msg}") from None


def _fixed_loc(exc: ValidationError, full: dict[str, str]) -> tuple[str, ...]:
    """``("fixed", <key>)`` for the fixed value the first error lies in: its full path is the
    error's location (with the field a model's own rule names, e.g. a joint limit) or above
    it; else ``("fixed",)`` (e.g. a rule across two fields)."""
    where = error_loc(exc)
    if not where:
        return ("fixed",)
    loc = ".".join(str(p) for p in where)
    for user, path in full.items():
        if loc == path or loc.startswith(path + "."):
            return ("fixed", user)
    return ("fixed",)


def plan(spec: SweepSpec, *, max_points: int, stored: Design | None = None) -> SweepPlan:
    """Validate ``spec`` and generate its points; SweepSpecError naming the field."""
    base = base_design(spec, stored)
    doc = base.model_dump(mode="json")
    for path in spec.parameters:
        try:
            check_path(doc, spec.family, path)
        except ValueError as exc:
            raise SweepSpecError(("parameters", path), str(exc)) from None
        if path in spec.fixed:
            raise SweepSpecError(("fixed", path), "a parameter cannot also be fixed")
        check_parameter(base, full_path(spec.family, path), spec.parameters[path], path)
    check_analyses(spec.family, spec.analyses)
    n = point_count(spec)
    if n > max_points:
        raise SweepSpecError(
            ("parameters",),
            f"the sweep has {n} points, more than the limit of {max_points} "
            "(STUDIO_MAX_SWEEP_POINTS); configure a Dask scheduler (STUDIO_DASK_SCHEDULER) "
            "for larger sweeps, or use fewer points",
        )
    return SweepPlan(spec, base, sample_inputs(spec))
