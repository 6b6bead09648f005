"""The plots' numbers: noise shown as 0, flat signals on a small axis, ticks that differ, and
the "now" mark's throttle. Expected values derived by hand in the comments."""

from __future__ import annotations

import numpy as np
import pytest

from app.viewer import plot_scales as ps
from app.viewer.plots import MARKER_RANGE, NOW, PlotCursor, clean_data, marks, y_layout


def test_noise_free_zeroes_what_is_below_a_billionth_of_the_scale():
    # scale 1: tolerance 1e-9; -2e-10 and 1e-16 are noise, 2e-9 is not
    out = ps.noise_free([1e-16, 0.5, -2e-10, 2e-9], scale=1.0)
    assert out.tolist() == [0.0, 0.5, 0.0, 2e-9]


@pytest.mark.parametrize(
    ("value", "scale", "text"),
    [
        (8.97e-16, 9.81 / 0.1, "0"),  # φ̈ noise against g/R of a 10 cm shell
        (-0.025, 1.0, "-0.025"),
        (1234.5678, 1e3, "1235"),  # four significant digits
        (2.5e-10, 1.0, "0"),  # below 1e-9 · 1
        (2.5e-9, 1.0, "2.5e-09"),  # just above it: a value
        (-3.0e-15, 360.0, "0"),  # a heading's noise in degrees against a turn
    ],
)
def test_meaningful(value, scale, text):
    assert ps.meaningful(value, scale) == text


def test_plot_noise_free_measures_each_plot_against_its_largest_signal_and_a_floor():
    s_C = np.array([0.0, 2.0, 4.0])
    x_C = np.array([0.0, 1e-12, -3e-9])  # 1e-12 ≤ 1e-9·4; 3e-9 ≤ 4e-9: noise too
    a, b = ps.plot_noise_free([s_C, x_C])
    assert a.tolist() == [0.0, 2.0, 4.0] and b.tolist() == [0.0, 0.0, 0.0]
    kept = ps.plot_noise_free([s_C, np.array([0.0, 1e-8, 0.0])])[1]
    assert kept.tolist() == [0.0, 1e-8, 0.0]  # 1e-8 > 4e-9: a value
    # a heading of nothing but rounding noise has no scale of its own: NOISE_ABS = 1e-12
    (heading,) = ps.plot_noise_free([np.array([1e-16, -3e-16, 0.0])])
    assert heading.tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("lo", "hi", "expected"),
    [
        (0.0, 0.0, (-1.0, 1.0)),  # a flat 0: ± 1 (uPlot made it 0 … 100)
        (0.2, 0.2, (0.18, 0.22)),  # ± 10 % of the value
        (-3.0, -3.0, (-3.3, -2.7)),
        (0.2, 0.2 + 1e-8, (0.180000004500, 0.220000005500)),  # span 1e-8 ≤ 1e-6 · 0.2
        (0.0, 1e-3, None),  # a signal
        (0.2, 0.2001, None),  # span 1e-4 > 2e-7
    ],
)
def test_flat_range(lo, hi, expected):
    got = ps.flat_range(lo, hi)
    if expected is None:
        assert got is None
    else:
        assert got == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_nice_step():
    assert ps.nice_step(1.0) == 0.5  # 1/4 = 0.25 → the next of 0.1, 0.2, 0.5
    assert ps.nice_step(0.0004) == pytest.approx(1e-4)  # 1e-4 exactly
    assert ps.nice_step(8.0) == 2.0


def test_fine_ticks_where_uplot_labels_would_all_read_the_same():
    # 0 … 0.0004: step 1e-4 has 4 decimals, uPlot keeps 3 ("0", "0", "0", …)
    (lo, hi), values, labels = ps.fine_ticks(0.0, 0.0004)
    assert (lo, hi) == pytest.approx((0.0, 0.0004))
    assert values == pytest.approx((0.0, 1e-4, 2e-4, 3e-4, 4e-4))
    assert labels == ("0", "0.0001", "0.0002", "0.0003", "0.0004")
    # ± 0.00025: step 2e-4 (1.25e-4 rounded up), ticks from -2 to +2 steps, the minus kept
    (lo, hi), values, labels = ps.fine_ticks(-0.00025, 0.00025)
    assert (lo, hi) == pytest.approx((-0.0004, 0.0004))
    assert labels == ("-0.0004", "-0.0002", "0", "0.0002", "0.0004")
    # 0 … 3e-7: step 1e-7 (7 decimals) is labelled in exponent form
    _, values, labels = ps.fine_ticks(0.0, 3e-7)
    assert labels == ("0", "1e-07", "2e-07", "3e-07")
    assert ps.fine_ticks(0.0, 1.0) is None  # step 0.5: uPlot's labels are right
    assert ps.fine_ticks(0.2, 0.2) is None  # flat: flat_range's business


def test_y_layout_of_a_flat_heading_ignores_the_marks():
    t = np.linspace(0.0, 1.0, 5)
    data = (t, np.zeros(5), marks(5, [2]), marks(5, [0]))
    scale, axis = y_layout(data, ("β", "wall contact", NOW))
    assert (scale["min"], scale["max"]) == (-1.0, 1.0) and scale["auto"] is False
    assert "splits" not in axis
    cleaned = clean_data((t, np.full(5, 1e-16), marks(5, [2])), ("β", "wall contact"))
    assert cleaned[1].tolist() == [0.0] * 5 and cleaned[2].tolist() == [0, 0, 1, 0, 0]
    assert MARKER_RANGE[0] > 0  # the marks' zero line lies below the plot's area


class _Plot:
    def __init__(self, n: int) -> None:
        self.data = (np.linspace(0.0, 1.0, n), np.zeros(n), marks(n, [0]))


def test_plot_cursor_moves_at_a_bounded_rate_and_ends_where_playback_stopped():
    now = [100.0]
    later: list[tuple[float, object]] = []
    cursor = PlotCursor(lambda d, fn: later.append((d, fn)), rate_hz=10.0, clock=lambda: now[0])
    plots = [_Plot(11), _Plot(11)]  # samples every 0.1 s
    cursor.attach(plots, grace_s=0.0)
    cursor.show(0.5)  # sample 5: sent at once
    assert cursor.moves == 1 and all(p.data[-1].tolist().index(1.0) == 5 for p in plots)
    now[0] += 0.03
    cursor.show(0.52)  # still sample 5: nothing to send
    assert cursor.moves == 1 and later == []
    cursor.show(0.61)  # sample 6 within the 0.1 s window: later, 0.07 s from now
    cursor.show(0.74)  # sample 7: the same pending move, not a second timer
    assert cursor.moves == 1 and len(later) == 1 and later[0][0] == pytest.approx(0.07)
    now[0] += 0.07
    later[0][1]()  # the window ends: the mark goes to the latest time asked
    assert cursor.moves == 2 and all(p.data[-1].tolist().index(1.0) == 7 for p in plots)
    assert [p.data[-1].sum() for p in plots] == [1.0, 1.0]  # one mark per plot
    now[0] += 0.2
    cursor.show(1.0)  # after the window: at once
    assert cursor.moves == 3 and plots[0].data[-1][-1] == 1.0
    cursor.show(0.2, at_once=True)  # inside the window, but asked for at once (paused)
    assert cursor.moves == 4 and plots[0].data[-1][2] == 1.0 and len(later) == 1
    cursor.detach()
    cursor.show(0.0)
    assert cursor.moves == 4


def test_results_text_shows_noise_as_zero():
    from dataclasses import fields

    from app.core.tracked.simulate import SimulationResult
    from app.viewer.run_text import analysis_without_noise, end_state

    n = 3
    arrays = {f.name: np.zeros(n) for f in fields(SimulationResult) if f.name != "warnings"}
    arrays.update(
        t=np.array([0.0, 1.0, 2.0]),
        s_C=np.array([0.0, 0.5, 1.0]),
        x_C=np.array([0.0, 1e-17, 1.2e-17]),  # 1.2e-17 ≤ 1e-9 · 1 m: noise
        beta=np.array([0.0, 0.0, 5e-17]),  # 2.9e-15° ≤ 1e-9 · 360°: noise
        v_s=np.array([0.5, 0.5, -0.025]),
    )
    text = end_state(SimulationResult(**arrays), H=0.1)
    assert text == "s_C = 1 m along the axis, x_C = 0 m, β = 0°, v_s = -0.025 m/s."
    # φ̈ of a balanced robot against g / R1 = 9.81 / 0.1 = 98.1 rad/s²: noise below 9.8e-8
    # θ_mc 5.3e-17 rad against a turn (2π: noise below 6.3e-9 rad); r_mc against R1 = 0.1 m
    figures = {"phi_ddot": 8.97e-16, "theta_mc": 5.3e-17, "r_mc": 2e-18, "max_slope": 0.2}
    assert analysis_without_noise(figures, 0.1) == {
        "phi_ddot": 0.0,
        "theta_mc": 0.0,
        "r_mc": 0.0,
        "max_slope": 0.2,
    }
    assert analysis_without_noise({"phi_ddot": -0.5}, 0.1) == {"phi_ddot": -0.5}


@pytest.mark.parametrize(
    ("lo", "hi", "expected"),
    [
        (-29.39, 0.0, (-30.0, 0.0)),  # span/5 = 5.88 → step 10; floor(-2.94) = -3
        (0.0, 4.12, (0.0, 5.0)),  # 0.824 → step 1; ceil(4.12) = 5
        (0.013, 0.0174, (0.013, 0.018)),  # 0.00088 → step 0.001
        (0.2, 0.2, (0.18, 0.22)),  # flat: ± 10 %
    ],
)
def test_nice_range(lo, hi, expected):
    assert ps.nice_range(lo, hi) == pytest.approx(expected, abs=1e-12)


def test_plot_cursor_leaves_new_plots_alone_for_a_grace_period():
    now = [10.0]
    later: list[tuple[float, object]] = []
    cursor = PlotCursor(lambda d, fn: later.append((d, fn)), rate_hz=10.0, clock=lambda: now[0])
    plots = [_Plot(11)]
    cursor.attach(plots, grace_s=0.5)
    cursor.show(0.3)  # 0.5 s to wait
    assert cursor.moves == 0 and later[0][0] == pytest.approx(0.5)
    cursor.show(0.0)  # back at the mark's sample before the window ends: still pending
    now[0] += 0.2
    later[0][1]()  # a timer that fired early waits for the rest
    assert cursor.moves == 0 and later[1][0] == pytest.approx(0.3)
    now[0] += 0.3
    later[1][1]()
    assert cursor.moves == 0 and plots[0].data[-1][0] == 1.0  # it ended where it started
    cursor.show(0.3)
    assert cursor.moves == 1 and plots[0].data[-1][3] == 1.0
