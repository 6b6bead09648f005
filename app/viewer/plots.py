"""The studios' result plots (uPlot): fewer samples than the result, one style for all.

A plot gets at most :data:`MAX_PLOT_POINTS` samples: uPlot's data travels over the
websocket, and a long run has far more samples than a plot has pixels.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import viser
import viser.uplot as vu

MAX_PLOT_POINTS = 2000  # samples sent to a plot; the result itself keeps all of them

#: One series of plots: key → (title, (t, y1, y2, ...), labels of y1..., colours of y1...).
PlotSeries = dict[str, tuple[str, tuple, Sequence[str], Sequence[str]]]
Y_AXIS_PX = 64.0  # width of a plot's y values (CSS px)


def decimate(n: int, limit: int = MAX_PLOT_POINTS) -> slice | np.ndarray:
    """Indices of at most ``limit`` evenly spread samples, first and last included."""
    if n <= limit:
        return slice(None)
    return np.unique(np.linspace(0, n - 1, limit).round().astype(int))


MARKER_LABELS = ("wall contact", "now")
"""Series that mark instants: 1 at the marked samples, 0 elsewhere, on their own fixed
scale [0, 1], so each mark is a spike from the bottom to the top of the plot (uPlot draws no
plot at all when a series holds NaN, so a mark cannot be a lone point among gaps)."""
MARKER_SCALE = "mark"


def _series(label: str, colour: str) -> vu.Series:
    if label in MARKER_LABELS:
        return vu.Series(label=label, stroke=colour, width=2, scale=MARKER_SCALE)
    return vu.Series(label=label, stroke=colour, width=2)


def marks(n: int, at) -> np.ndarray:
    """A marker series of ``n`` samples: 1 at the indices ``at``, 0 elsewhere."""
    out = np.zeros(n)
    out[np.asarray(at, dtype=int)] = 1.0
    return out


def add_plot(
    gui: viser.GuiApi,
    title: str,
    data: tuple,
    labels: Sequence[str],
    colors: Sequence[str],
    x: str = "t [s]",
) -> viser.GuiUplotHandle:
    """A line plot of ``data = (x, y1, y2, ...)`` with a legend; ``x`` the x axis' label."""
    return gui.add_uplot(
        data=data,
        series=(
            vu.Series(label=x),
            *(_series(lab, c) for lab, c in zip(labels, colors, strict=False)),
        ),
        title=title,
        scales={
            "x": vu.Scale(time=False, auto=True),
            MARKER_SCALE: vu.Scale(auto=False, range=(0.0, 1.0)),
        },
        # the y values' column fits "-0.0025" (the default 50 px cut the minus sign off)
        axes=(vu.Axis(), vu.Axis(size=Y_AXIS_PX)),
        legend=vu.Legend(show=True),
        aspect=1.6,
    )


def fill_plots(gui: viser.GuiApi, plots: dict[str, Any], folder: Any, series: PlotSeries) -> None:
    """Show ``series`` in the plots ``plots`` (key → handle): new data for a plot of the same
    series, else (first time, another number of series) the plot made anew in ``folder``."""
    for key, (title, data, labels, colors) in series.items():
        handle = plots.get(key)
        if handle is not None and len(data) == len(handle.series):
            handle.data = data
            continue
        if handle is not None:
            handle.remove()
        with folder:
            plots[key] = add_plot(gui, title, data, labels, colors)
