"""Analysis results as tables: the CSV of every analysis, for the CLI and the REST API alike.

One function per result shape, and one per analysis that picks the shape (and its texts):

* sampled series → one row per sample (:func:`series_table`; a sample's vector entries get a
  column each, ``name[i]``, ``name[i][j]``);
* scalar results → ``quantity,value`` rows (:func:`scalar_table`; nested entries as dotted
  names, ``paper.round_min_diameter``, list entries with their index, ``M_n[0]``);
* per-part / per-drive / per-evaluation lists → one row per item (:func:`item_table`, the
  items' entries flattened the same way, columns in order of first appearance).

Cells: numbers with Python's shortest round-trip ``repr`` (``float(cell) == value`` exactly),
integers as integers, booleans ``True``/``False``, ``None`` an empty cell, text as it is.
The non-numeric texts of a result that belong to no row (warnings, notes, reasons, messages)
are :attr:`Table.texts`; the API sends them in the ``X-Studio-Warnings`` header (the CLI
writes a run's warnings on stderr).  An analysis with several tables takes the table's name
(``FIT_TABLES``, ``DRIVE_TABLES``, ``GAIT_TABLES``, ``OPTIMIZE_TABLES``; the first is the
default, but for drive torques, see :func:`drive_series_table`).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from app.core.results import numeric_columns


@dataclass(frozen=True)
class Table:
    columns: list[str]
    rows: list[list[Any]]
    texts: list[str] = field(default_factory=list)

    def csv(self) -> str:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(self.columns)
        writer.writerows([cell(v) for v in row] for row in self.rows)
        return buffer.getvalue()


def cell(value: Any) -> str:
    """The CSV text of one value (see the module docstring)."""
    if type(value) is float:  # the common case first: series of thousands of samples
        return "nan" if value != value else repr(value)
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    if isinstance(value, bool | np.bool_):
        return str(bool(value))
    if isinstance(value, int):
        return str(value)
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    if math.isnan(number):
        return "nan"
    return repr(number)


def _is_list(value: Any) -> bool:
    return isinstance(value, list | tuple)


def flatten(
    value: Any, prefix: str = "", *, skip: Iterable[str] = (), out: dict | None = None
) -> dict[str, Any]:
    """Leaves of nested dicts and lists by name: ``a.b``, ``a[0]``, ``a[0][1]``, ``a[0].b``.
    ``skip`` names top-level entries to leave out."""
    out = {} if out is None else out
    skipped = set(skip)
    if isinstance(value, Mapping):
        for key, v in value.items():
            if prefix == "" and key in skipped:
                continue
            flatten(v, f"{prefix}.{key}" if prefix else str(key), out=out)
    elif _is_list(value):
        for i, v in enumerate(value):
            flatten(v, f"{prefix}[{i}]", out=out)
    else:
        out[prefix] = value
    return out


def scalar_table(result: Mapping[str, Any], *, skip: Iterable[str] = (), texts=()) -> Table:
    """``quantity,value`` rows of every leaf of ``result`` (but the ``skip`` entries)."""
    flat = flatten(result, skip=skip)
    return Table(["quantity", "value"], [[k, v] for k, v in flat.items()], list(texts))


def item_table(
    items: Sequence[Mapping[str, Any]], *, empty: Sequence[str] = ("name",), texts=()
) -> Table:
    """One row per item; columns: the items' flattened entries (``empty``: with no items)."""
    flats = [flatten(item) for item in items]
    columns: dict[str, None] = {}
    for f in flats:
        columns.update(dict.fromkeys(f))
    names = list(columns) or list(empty)
    return Table(names, [[f.get(n) for n in names] for f in flats], list(texts))


def _series_columns(name: str, series: Sequence[Any]) -> dict[str, Sequence[Any]]:
    """The columns of one series: itself when its samples are scalars, else one column per
    component (names as :func:`flatten` gives them for the first sample)."""
    if not _is_list(series[0]):
        return {name: series}
    names = list(flatten(series[0], name))
    leaves = np.asarray(series, dtype=object)  # rectangular nesting: (n, ...) of the leaves
    if leaves.ndim > 1 and leaves[0].size == len(names) and not isinstance(leaves.flat[0], dict):
        return dict(zip(names, leaves.reshape(len(series), -1).T.tolist(), strict=True))
    flats = [list(flatten(sample, name).values()) for sample in series]  # ragged or dicts
    return dict(zip(names, zip(*flats, strict=False), strict=False))


def series_table(columns: Mapping[str, Sequence[Any]], *, texts=()) -> Table:
    """One row per sample of equally long series (``ValueError`` if their lengths differ);
    a sample that is a vector (or a list of vectors) gets a column per component."""
    lengths = {len(v) for v in columns.values()}
    if len(lengths) > 1:
        raise ValueError(f"columns of different lengths: {sorted(lengths)}")
    if not lengths or lengths == {0}:
        return Table(list(columns), [], list(texts))
    flat: dict[str, Sequence[Any]] = {}
    for name, series in columns.items():
        flat.update(_series_columns(name, series))
    return Table(list(flat), [list(row) for row in zip(*flat.values(), strict=True)], list(texts))


# --------------------------------------------------------------------------- per analysis
# Tracked robot.


def kinematics_table(result: Mapping[str, Any]) -> Table:
    """Velocities of C, F, G: ``quantity,value``."""
    return scalar_table(result)


def torques_table(result: Mapping[str, Any]) -> Table:
    """Inverse dynamics: ``quantity,value`` (``M_n[0]``, ``mass_matrix[0][1]``, ...)."""
    return scalar_table(result)


#: The tables of a fit check / auto-fit result (the first is the default).
FIT_TABLES = ("parts", "tracks", "self_clearance", "summary")
#: Entries of a fit result that are no scalars: its tables, the contact points, the 4×4 body
#: transform (JSON only) and the reasons (texts).
_FIT_NON_SCALARS = (
    "parts",
    "tracks",
    "self_clearance",
    "contact_points",
    "body_transform",
    "reasons",
)
_FIT_EMPTY = {"parts": ("name",), "tracks": ("side",), "self_clearance": ("name",)}


def fit_table(result: Mapping[str, Any], table: str = "parts") -> Table:
    """Fit check / auto-fit: ``parts`` one row per part (``name,clearance``, m; negative =
    interference), ``tracks`` one row per track (gap, angle error, wall, in contact),
    ``self_clearance`` one row per pair of parts, ``summary`` the scalar entries as
    ``quantity,value`` (fits, min_clearance, stable, mode, centre_of_mass[i]; auto-fit's
    joints, stance, slack, message).  The reasons of a misfit (and auto-fit's message) are
    the texts."""
    if table not in FIT_TABLES:
        raise ValueError(f"table: one of {', '.join(FIT_TABLES)}, not {table!r}")
    texts = list(result.get("reasons") or [])
    if result.get("message"):
        texts.append(result["message"])
    if table == "summary":
        return scalar_table(result, skip=_FIT_NON_SCALARS, texts=texts)
    return item_table(result.get(table) or [], empty=_FIT_EMPTY[table], texts=texts)


def envelope_table(result: Mapping[str, Any]) -> Table:
    """The envelope beside the paper's figures: ``quantity,value``."""
    return scalar_table(result)


#: Elbow entries that are no results of the passage (the worst pose's 4×4 transform).
ELBOW_SKIP = ("worst_transform",)


def elbow_table(result: Mapping[str, Any]) -> Table:
    """Elbow passage: ``quantity,value`` (where the worst clearance is, in words too)."""
    return scalar_table(result, skip=ELBOW_SKIP)


DRIVE_TABLES = ("drives", "time_series")


def drives_table(result: Mapping[str, Any]) -> Table:
    """Drive torques: one row per drive (torque, peak, rated, stall, margin, ok, servo)."""
    return item_table(result["drives"], texts=_series_warnings(result))


def drive_series_table(result: Mapping[str, Any]) -> Table:
    """Drive torques over time: ``t`` and the six torques (N·m), one row per sample; without a
    trajectory one row at t = 0 with the holding torques.  Needs ``to_dict(series=True)``."""
    series = result.get("time_series")
    if series is not None:
        cols = {"t": series["t"], **series["torques"]}
    else:
        cols = {"t": [0.0], **{d["name"]: [d["torque"]] for d in result["drives"]}}
    return series_table(cols, texts=_series_warnings(result))


def drive_torques_table(result: Mapping[str, Any], table: str | None = None) -> Table:
    """``drives`` (:func:`drives_table`) or ``time_series`` (:func:`drive_series_table`);
    without a choice the torques over time when the result has a trajectory, else the drives."""
    if table is None:
        table = "time_series" if result.get("time_series") is not None else "drives"
    if table not in DRIVE_TABLES:
        raise ValueError(f"table: one of {', '.join(DRIVE_TABLES)}, not {table!r}")
    return drives_table(result) if table == "drives" else drive_series_table(result)


def _series_warnings(result: Mapping[str, Any]) -> list[str]:
    series = result.get("time_series")
    return list(series.get("warnings") or []) if series is not None else []


def traction_table(result: Mapping[str, Any]) -> Table:
    """Hold / climb: ``quantity,value``; the notes as texts."""
    notes = result.get("notes") or []
    return scalar_table(result, skip=("notes",), texts=notes)


# Rolling quadrupeds.


def sqr_analysis_table(result: Mapping[str, Any]) -> Table:
    """Mass properties, φ̈, slope limit: ``quantity,value``."""
    return scalar_table(result)


SQR_MOTOR_SERIES = ("motor_speeds", "motor_angles", "motor_torques")


def sqr_run_table(result: Mapping[str, Any]) -> Table:
    """A rolling run: one row per sample, the per-sample scalar series (t, x, y, heading,
    speed, omega_shell) and the motors' series (``motor_speeds[k]``, ...); the 3-vectors
    (omega, quat, com), the kind and the summary stay in the JSON; warnings as texts."""
    n = len(result["t"])
    cols = {
        k: v
        for k, v in numeric_columns(result).items()
        if len(v) == n and not _is_list(v[0]) and not isinstance(v[0], str)
    }
    for name in SQR_MOTOR_SERIES:
        for k, series in enumerate(result.get(name) or []):
            if len(series) == n:
                cols[f"{name}[{k}]"] = series
    return series_table(cols, texts=result.get("warnings", []))


def leg_torque_table(result: Mapping[str, Any]) -> Table:
    """CQR leg torque, the equations side by side and their parameters: ``quantity,value``."""
    return scalar_table(result)


#: The per-sample entries of a gait, in their order.
GAIT_SERIES = ("t", "body", "hips", "knees", "feet", "joint_angles", "stance", "cm", "margin")


GAIT_TABLES = ("samples", "steps")


def gait_table(result: Mapping[str, Any], table: str = "samples") -> Table:
    """Crawl gait: ``samples`` one row per sample, ``t``, the body and mass-centre positions,
    each leg's hip, knee, foot (``feet[leg][axis]``, legs in ``leg_names`` order), joint angles,
    stance and the stability margin; ``steps`` one row per step (kind, t0, t1, leg, x0, x1).
    Parameters, mass and the minimum margin stay in the JSON."""
    if table not in GAIT_TABLES:
        raise ValueError(f"table: one of {', '.join(GAIT_TABLES)}, not {table!r}")
    if table == "steps":
        return item_table(result["steps"], empty=("kind", "t0", "t1", "leg", "x0", "x1"))
    return series_table({k: result[k] for k in GAIT_SERIES})


# Optimisation.

OPTIMIZE_TABLES = ("evaluations", "summary")


def optimize_table(result: Mapping[str, Any], table: str = "evaluations") -> Table:
    """``evaluations`` one row per evaluation: the point (``point.<field>``), the objective,
    the constraint outputs (``constraints[k]``) and the error; ``summary`` the rest as
    ``quantity,value`` (success, message, optimum.<field>, objective, constraints[k].<entry>,
    bounds_active.<field>, n_evaluations).  The message is a text when not a success."""
    if table not in OPTIMIZE_TABLES:
        raise ValueError(f"table: one of {', '.join(OPTIMIZE_TABLES)}, not {table!r}")
    texts = [] if result.get("success") else [str(result.get("message", ""))]
    if table == "summary":
        return scalar_table(result, skip=("evaluations",), texts=texts)
    return item_table(result.get("evaluations") or [], empty=("objective",), texts=texts)
