"""The studios' result plots (uPlot): fewer samples than the result, one style for all.

A plot gets at most :data:`MAX_PLOT_POINTS` samples: uPlot's data travels over the
websocket, and a long run has far more samples than a plot has pixels.

What a plot shows is set here once for every studio:

* the plots of one result share a *sync key*: hovering one shows the cursor on all, and a
  drag on one zooms the time axis of all (a double click zooms all back out);
* the time axis has a fixed range (the result's), so new data (the moving "now" mark of
  :class:`PlotCursor`) keeps a zoom the user made;
* the y values are read as an engineer reads them (:mod:`app.viewer.plot_scales`): no
  rounding noise, a fixed y range from the whole signal (a flat one: a small axis around its
  value), ticks whose labels differ;
* an empty axis on top gives the highest tick label room (it was cut in half).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import viser
import viser.uplot as vu

from app.viewer.callbacks import named
from app.viewer.plot_scales import (
    fine_ticks,
    flat_range,
    nice_range,
    plot_noise_free,
    signal_extent,
)

MAX_PLOT_POINTS = 1000  # samples a plot gets (~3 per pixel of a panel plot); the result: all

#: One series of plots: key → (title, (t, y1, y2, ...), labels of y1..., colours of y1...).
PlotSeries = dict[str, tuple[str, tuple, Sequence[str], Sequence[str]]]
Y_AXIS_PX = 64.0  # width of a plot's y values (CSS px): "-0.0025" fits
TOP_AXIS_PX = 12.0  # the empty axis on top: room for the upper half of the top tick label
NOW = "now"
NOW_COLOUR = "#000000"


def decimate(n: int, limit: int = MAX_PLOT_POINTS) -> slice | np.ndarray:
    """Indices of at most ``limit`` evenly spread samples, first and last included."""
    if n <= limit:
        return slice(None)
    return np.unique(np.linspace(0, n - 1, limit).round().astype(int))


MARKER_LABELS = ("wall contact", NOW)
"""Series that mark instants: 1 at the marked samples, 0 elsewhere, on their own fixed
scale, so each mark is a spike from the bottom to the top of the plot (uPlot draws no
plot at all when a series holds NaN, so a mark cannot be a lone point among gaps). The
scale's range starts a little above 0: the marks' zero line lies just below the plot's
area (uPlot clips there), so it does not look like a signal at 0."""
MARKER_SCALE = "mark"
MARKER_RANGE = (0.05, 1.0)


def _series(label: str, colour: str) -> vu.Series:
    if label in MARKER_LABELS:
        return vu.Series(label=label, stroke=colour, width=2, scale=MARKER_SCALE)
    return vu.Series(label=label, stroke=colour, width=2)


def marks(n: int, at) -> np.ndarray:
    """A marker series of ``n`` samples: 1 at the indices ``at``, 0 elsewhere."""
    out = np.zeros(n)
    out[np.asarray(at, dtype=int)] = 1.0
    return out


def _signals(data: tuple, labels: Sequence[str]) -> list[int]:
    """Indices (in ``data``) of the series that are signals, not marks."""
    return [i + 1 for i, lab in enumerate(labels[: len(data) - 1]) if lab not in MARKER_LABELS]


def clean_data(data: tuple, labels: Sequence[str]) -> tuple:
    """``data`` with the signals' rounding noise set to 0 (the marks as they are)."""
    idx = _signals(data, labels)
    cleaned = dict(zip(idx, plot_noise_free(data[i] for i in idx), strict=True))
    return tuple(cleaned.get(i, a) for i, a in enumerate(data))


def y_layout(data: tuple, labels: Sequence[str]) -> tuple[vu.Scale | None, vu.Axis]:
    """The y scale (fixed: :func:`~app.viewer.plot_scales.nice_range` of the signals, a flat
    signal's small range; ``None``: no finite value, uPlot's auto range) and the y axis (fixed
    ticks where uPlot's labels would all read the same) of a plot of ``data``."""
    axis = vu.Axis(size=Y_AXIS_PX)
    extent = signal_extent(data[i] for i in _signals(data, labels))
    if extent is None:
        return None, axis
    fine = fine_ticks(*extent) if flat_range(*extent) is None else None
    if fine is None:
        lo, hi = nice_range(*extent)
        return vu.Scale(auto=False, min=lo, max=hi), axis
    (lo, hi), splits, values = fine
    return vu.Scale(auto=False, min=lo, max=hi), vu.Axis(
        size=Y_AXIS_PX, splits=splits, values=values
    )


def plot_layout(data: tuple, labels: Sequence[str], sync: str | None) -> dict[str, Any]:
    """The uPlot options of a plot of ``data`` (scales, axes, cursor) besides its series."""
    t = np.asarray(data[0], dtype=float)
    x_lo, x_hi = (float(t[0]), float(t[-1])) if t.size else (0.0, 1.0)
    if x_hi <= x_lo:
        x_hi = x_lo + 1.0
    scales: dict[str, vu.Scale] = {
        "x": vu.Scale(time=False, auto=False, min=x_lo, max=x_hi),
        MARKER_SCALE: vu.Scale(auto=False, range=MARKER_RANGE),
    }
    y_scale, y_axis = y_layout(data, labels)
    if y_scale is not None:
        scales["y"] = y_scale
    top = vu.Axis(
        scale="x",
        side=0,
        size=TOP_AXIS_PX,
        splits=(),
        grid=vu.Axis_Grid(show=False),
        ticks=vu.Axis_Ticks(show=False),
    )
    cursor = vu.Cursor(drag=vu.Cursor_Drag(x=True, y=False, setScale=True))
    if sync is not None:
        cursor["sync"] = vu.Cursor_Sync(key=sync, scales=("x", None))
    return {"scales": scales, "axes": (vu.Axis(), y_axis, top), "cursor": cursor}


def add_plot(
    gui: viser.GuiApi,
    title: str,
    data: tuple,
    labels: Sequence[str],
    colors: Sequence[str],
    x: str = "t [s]",
    *,
    sync: str | None = None,
) -> viser.GuiUplotHandle:
    """A line plot of ``data = (x, y1, y2, ...)`` with a legend; ``x`` the x axis' label;
    plots of one ``sync`` key share cursor and zoom."""
    data = clean_data(data, labels)
    return gui.add_uplot(
        data=data,
        series=(
            vu.Series(label=x),
            *(_series(lab, c) for lab, c in zip(labels, colors, strict=False)),
        ),
        title=title,
        **plot_layout(data, labels, sync),
        legend=vu.Legend(show=True),
        aspect=1.6,
    )


def _same_chart(handle: viser.GuiUplotHandle, title: str, data: tuple, labels, colors) -> bool:
    """Whether ``handle`` already has the options a plot of ``data`` gets (only its data
    would change)."""
    if len(data) != len(handle.series):
        return False
    sync = (handle.cursor or {}).get("sync", {}).get("key")
    series = (handle.series[0], *(_series(lab, c) for lab, c in zip(labels, colors, strict=False)))
    options = {"title": title, "series": series, **plot_layout(data, labels, sync)}
    return all(getattr(handle, name) == value for name, value in options.items())


def fill_plots(
    gui: viser.GuiApi,
    plots: dict[str, Any],
    folder: Any,
    series: PlotSeries,
    *,
    sync: str | None = None,
) -> None:
    """Show ``series`` in the plots ``plots`` (key → handle), in ``folder``. A plot whose
    options stay (title, series, ranges) gets the new data; any other is made anew (in the
    browser, new options and new data for one chart at once left it without series and
    time axis); a plot no longer in ``series`` goes."""
    for key in [k for k in plots if k not in series]:
        plots.pop(key).remove()
    renewed = False
    for key, (title, data, labels, colors) in series.items():
        handle = plots.get(key)
        if not renewed and handle is not None:
            cleaned = clean_data(data, labels)
            if _same_chart(handle, title, cleaned, labels, colors):
                handle.data = cleaned
                continue
        renewed = True  # from here on made anew, so that the plots keep their order
        for k in list(plots)[list(plots).index(key) :] if key in plots else []:
            plots.pop(k).remove()
        with folder:
            plots[key] = add_plot(gui, title, data, labels, colors, sync=sync)


CURSOR_HZ = 5.0  # moves of the "now" mark per second at most, while playback runs
CREATE_GRACE_S = 0.5  # no new data for plots this young (the browser is mounting them)


def later_on(session: Any) -> Callable[[float, Callable[[], None]], None]:
    """``schedule(delay_s, fn)``: run ``fn`` after ``delay_s`` on ``session``'s lock."""

    def schedule(delay_s: float, fn: Callable[[], None]) -> None:
        timer = threading.Timer(delay_s, session.call, (named("moving the plots' now mark", fn),))
        timer.daemon = True
        timer.name = f"studio-plot-cursor-{getattr(session, 'client_id', '')}"
        timer.start()

    return schedule


class PlotCursor:
    """The "now" mark of a group of plots (their last series), moved with playback (its cost:
    ``bench/bench_plot_cursor.py``).

    Moving it re-sends each plot's data (uPlot's data are one message), so it moves at most
    ``rate_hz`` times a second while playback runs, and only when the mark lands on another
    sample; a move skipped in that window is made when the window ends (``schedule(delay,
    fn)`` runs ``fn`` later on the session's lock), so the mark ends where playback stopped.
    New plots get no data for ``CREATE_GRACE_S``: data reaching a chart the browser is still
    mounting broke it (no series, no time axis).
    """

    def __init__(
        self,
        schedule: Callable[[float, Callable[[], None]], None],
        rate_hz: float = CURSOR_HZ,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self._schedule = schedule
        self._period = 1.0 / rate_hz
        self._clock = clock
        self._plots: list[tuple[viser.GuiUplotHandle, np.ndarray]] = []
        self._shown: int | None = None  # sample index the mark is at
        self._next_at = -float("inf")  # no move before this (clock time)
        self._pending: float | None = None
        self.moves = 0  # data messages sent for the mark (tests and benches read it)

    def attach(
        self, plots: Sequence[viser.GuiUplotHandle], grace_s: float = CREATE_GRACE_S
    ) -> None:
        """The plots whose last series is the "now" mark (all at the same sample); moves
        wait ``grace_s`` (plots just made)."""
        self._plots = [(h, np.asarray(h.data[0], dtype=float)) for h in plots]
        self._shown = int(np.argmax(self._plots[0][0].data[-1])) if self._plots else None
        self._pending = None
        self._next_at = self._clock() + grace_s

    def detach(self) -> None:
        self._plots = []
        self._shown = None
        self._pending = None

    def index(self, t: float) -> int | None:
        """The plotted sample nearest to ``t``."""
        if not self._plots:
            return None
        ts = self._plots[0][1]
        i = int(np.clip(np.searchsorted(ts, t), 0, len(ts) - 1))
        if i > 0 and abs(ts[i - 1] - t) <= abs(ts[i] - t):
            i -= 1
        return i

    def show(self, t: float, *, at_once: bool = False) -> None:
        """Move the mark to the sample nearest ``t`` (now, or when the window ends;
        ``at_once``: now, e.g. where a paused playback was put)."""
        k = self.index(t)
        if k is None or (k == self._shown and self._pending is None):
            return
        if at_once:
            self._pending = None
            if k != self._shown:
                self._move(k)
            return
        wait = self._next_at - self._clock()
        if wait > 0:
            if self._pending is None:
                self._schedule(wait, self._flush)
            self._pending = t
            return
        self._move(k)

    def _flush(self) -> None:
        t, self._pending = self._pending, None
        if t is None:
            return
        wait = self._next_at - self._clock()
        if wait > 1e-3:  # a timer that fired early: wait for the rest
            self._pending = t
            self._schedule(wait, self._flush)
            return
        k = self.index(t)
        if k is not None and k != self._shown:
            self._move(k)

    def _move(self, k: int) -> None:
        for handle, ts in self._plots:
            handle.data = (*handle.data[:-1], marks(len(ts), [k]))
        self._shown = k
        self._next_at = self._clock() + self._period
        self.moves += 1
