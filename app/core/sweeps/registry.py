"""The sweep analyses' registry: name → :class:`Analysis` (outputs ``<analysis>.<output>``).

Each robot family declares its own analyses in a ``sweep_analyses`` module of its package
(``app.core.tracked.sweep_analyses``, ``app.core.rolling.sweep_analyses``) and registers them
with :func:`register`; the registry finds those modules itself on first use, so nothing here
imports a family and a new family needs no edit here.

Outputs are booleans or floats only (the result table and its CSV / Parquet files have no
string columns): a categorical result is a numeric code.
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import pkgutil
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from app.core.errors import FieldError, error_message

if TYPE_CHECKING:
    from app.core.designs import Design

BOOL, FLOAT = "b", "f"


class SweepSpecError(FieldError):
    """A bad sweep specification at ``loc`` (e.g. ``("parameters", "x", "grid")``)."""


@dataclass(frozen=True)
class Analysis:
    name: str
    families: tuple[str, ...]
    outputs: dict[str, str]  # output name (without prefix) → kind (BOOL | FLOAT)
    point: Callable[[Design, dict], dict[str, Any]]
    """The single-point reference (:func:`evaluate_point`, optimisation)."""
    batch: Callable[[Any, np.ndarray], tuple[dict[str, np.ndarray], list]] | None = None
    """Vectorized form over a sweep plan's point indices (jobs use it instead of ``point`` when given):
    ``(outputs "<name>.<out>" aligned with the indices + "_ok", [(position, error)])``."""
    description: str = ""
    chunk: int = 64
    """Most points of one executor task (small for slow analyses: quick cancel, even load)."""

    @property
    def vectorized(self) -> bool:
        return self.batch is not None

    def columns(self) -> dict[str, str]:
        return {f"{self.name}.{k}": v for k, v in self.outputs.items()}


class _Registry(Mapping[str, Analysis]):
    """The registered analyses; the families' ``sweep_analyses`` modules are imported (and so
    register theirs) the first time the registry is read."""

    def __init__(self) -> None:
        self._items: dict[str, Analysis] = {}
        self._loaded = False

    def _all(self) -> dict[str, Analysis]:
        if not self._loaded:
            self._loaded = True
            _discover()
        return self._items

    def __getitem__(self, name: str) -> Analysis:
        return self._all()[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._all())

    def __len__(self) -> int:
        return len(self._all())


ANALYSES = _Registry()


def register(*analyses: Analysis) -> None:
    """Add a family's analyses (each name once)."""
    for a in analyses:
        if a.name in ANALYSES._items:
            raise RuntimeError(f"sweep analysis {a.name!r} registered twice")
        ANALYSES._items[a.name] = a


def _discover() -> None:
    import app.core as core

    for info in pkgutil.iter_modules(core.__path__):
        name = f"app.core.{info.name}.sweep_analyses"
        if info.ispkg and importlib.util.find_spec(name) is not None:
            importlib.import_module(name)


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


def row_error(exc: BaseException) -> str:
    """A failed point's error as its row says it."""
    return error_message(exc) if isinstance(exc, ValueError) else f"{type(exc).__name__}: {exc}"
