"""Numbers as an engineer reads them: numerical noise shown as 0, a few significant digits,
a flat signal on a small axis around its value, y ticks that differ from one another.

* :func:`noise_free` / :func:`meaningful`: a value below ``NOISE_REL`` times the scale of its
  signal is the integrator's or the trigonometry's rounding (``8.97e-16 rad/s²`` for a
  balanced robot), not a result: it is shown as 0.
* :func:`flat_range`: uPlot ranges a constant 0 as 0–100 and a constant 0.2 with five ticks
  all labelled "0.2"; a flat signal gets a small symmetric range around its value instead.
* :func:`nice_range`: every plot's y range is fixed from its whole signal (a zoom of the
  time axis keeps it; uPlot's own auto range made a flat stretch 0–100 and, for new data
  reaching a chart before the browser sized it, lost the range altogether);
* :func:`fine_ticks`: uPlot's tick labels keep at most three decimals, so a signal spanning
  less than a few thousandths would show the same label on every tick: such a plot gets its
  ticks and labels from here (fixed y range), with as many decimals as its step needs.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

NOISE_REL = 1e-9  # below this fraction of its signal's scale a value is rounding noise
NOISE_ABS = 1e-12  # and below this in a plot's unit (m, mm, °, N·m, m/s ...) in any case
FLAT_REL = 1e-6  # a span below this fraction of the signal's size is a flat signal
FLAT_HALF_REL = 0.1  # a flat signal's axis: its value ± 10 % of it ...
FLAT_HALF_ZERO = 1.0  # ... or ± 1 (in the plot's unit) around a flat 0
UPLOT_DECIMALS = 3  # uPlot's own tick labels (Intl.NumberFormat) keep 3 decimals
MAX_DECIMALS = 6  # finer ticks are labelled 1.2e-07
TICKS = 5  # about this many ticks on a fine axis


def noise_free(values, scale: float, rel: float = NOISE_REL) -> np.ndarray:
    """``values`` with every entry of magnitude ≤ ``rel·scale`` set to 0 (``scale``: the size
    of the signal, e.g. its largest magnitude or a physical size it is measured against)."""
    out = np.array(values, dtype=float)
    out[np.abs(out) <= rel * abs(float(scale))] = 0.0
    return out


def plot_noise_free(series: Iterable) -> list[np.ndarray]:
    """The series of one plot without their noise: the scale is the largest magnitude over
    all of them, and a value ≤ ``NOISE_ABS`` (a picometre, a picodegree) is noise whatever
    the scale (a heading that is nothing but rounding noise has no scale of its own)."""
    arrays = [np.asarray(s, dtype=float) for s in series]
    extent = signal_extent(arrays)
    size = 0.0 if extent is None else max(abs(extent[0]), abs(extent[1]))
    scale = max(size, NOISE_ABS / NOISE_REL)
    return [noise_free(a, scale) for a in arrays]


def meaningful(value: float, scale: float, digits: int = 4, rel: float = NOISE_REL) -> str:
    """``value`` with ``digits`` significant digits, and "0" when it is noise against
    ``scale`` (see :func:`noise_free`)."""
    v = float(value)
    if not math.isfinite(v):
        return str(v)
    if abs(v) <= rel * abs(float(scale)):
        return "0"
    return f"{v:.{digits}g}"


def signal_extent(series: Iterable) -> tuple[float, float] | None:
    """Smallest and largest finite value over ``series`` (``None``: no finite value)."""
    finite = [a[np.isfinite(a)] for a in (np.asarray(s, dtype=float) for s in series)]
    finite = [a for a in finite if a.size]
    if not finite:
        return None
    return float(min(a.min() for a in finite)), float(max(a.max() for a in finite))


def flat_range(lo: float, hi: float, rel: float = FLAT_REL) -> tuple[float, float] | None:
    """The y range of a flat signal spanning ``lo``..``hi`` (its value ± 10 % of it, ± 1
    around 0); ``None`` when the signal is not flat (its span exceeds ``rel`` times its
    size) and uPlot's own range is right."""
    size = max(abs(lo), abs(hi))
    if hi - lo > rel * size:
        return None
    v = 0.5 * (lo + hi)
    half = FLAT_HALF_REL * abs(v) if v != 0 else FLAT_HALF_ZERO
    return v - half, v + half


def nice_step(span: float, ticks: int = TICKS) -> float:
    """A 1, 2 or 5 × 10ⁿ step that cuts ``span`` into about ``ticks`` intervals."""
    raw = span / max(ticks - 1, 1)
    base = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if raw <= m * base * (1 + 1e-9):
            return m * base
    return 10.0 * base  # pragma: no cover - the loop ends at 10


def nice_range(lo: float, hi: float, ticks: int = TICKS + 1) -> tuple[float, float]:
    """``lo``..``hi`` widened to whole :func:`nice_step` steps of about a fifth of the span
    (a flat signal: :func:`flat_range`)."""
    flat = flat_range(lo, hi)
    if flat is not None:
        return flat
    step = nice_step(hi - lo, ticks)
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    return (
        round(math.floor(lo / step + 1e-9) * step, decimals),
        round(math.ceil(hi / step - 1e-9) * step, decimals),
    )


def fine_ticks(
    lo: float, hi: float, ticks: int = TICKS
) -> tuple[tuple[float, float], tuple[float, ...], tuple[str, ...]] | None:
    """The y range, tick values and labels of a signal spanning ``lo``..``hi`` whose ticks
    need more decimals than uPlot's labels keep; ``None`` when uPlot's own ticks are right
    (or for a flat signal: :func:`flat_range`)."""
    span = hi - lo
    if not (math.isfinite(span) and span > 0):
        return None
    step = nice_step(span, ticks)
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    if decimals <= UPLOT_DECIMALS:
        return None
    first = math.floor(lo / step + 1e-9)
    last = math.ceil(hi / step - 1e-9)
    values = tuple(round(k * step, decimals) for k in range(first, last + 1))
    fmt = f".{decimals}f" if decimals <= MAX_DECIMALS else ".3g"
    labels = tuple(format(v, fmt) if v != 0 else "0" for v in values)
    return (values[0], values[-1]), values, labels
