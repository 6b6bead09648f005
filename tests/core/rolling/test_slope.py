"""Slope limits: eqs 38/39 by hand, the rigorous limit against sympy and Newton–Euler."""

import math

import numpy as np
import pytest
import sympy as sp

from app.core.rolling import analyze
from app.core.rolling import derivation as D
from app.core.rolling.design import get_preset
from app.core.rolling.dynamics import PlanarParams, phi_ddot, phi_ddot_rigorous
from app.core.rolling.slope import slope_eq38, slope_eq39, slope_limits, slope_rigorous
from tests.core.rolling.test_dynamics import newton_euler

P = PlanarParams.from_design(get_preset("sqr-default"))
G = 9.81


def test_eq38_and_eq39_by_hand():
    assert slope_eq38(0.05, 0.1, math.radians(30)) == pytest.approx(math.asin(0.25))
    assert slope_eq39(0.05, 0.1) == pytest.approx(math.asin(0.5))
    assert slope_eq39(0.05, 0.1) == pytest.approx(slope_eq38(0.05, 0.1, math.pi / 2))
    assert slope_eq38(0.2, 0.1, math.pi / 2) == pytest.approx(math.pi / 2)  # clipped
    np.testing.assert_allclose(slope_eq38(0.05, 0.1, [0.0, math.pi / 6]), [0.0, math.asin(0.25)])


def test_rigorous_limit_by_hand_and_with_sympy():
    M, Ms, r, R1 = 0.6, 0.6, 0.05, 0.12
    sin_g = M * r / ((M + Ms) * R1)
    assert slope_rigorous(M, Ms, r, R1) == pytest.approx(math.asin(sin_g))
    s = D.sqr_slope_limit()
    e = s.eq
    vals = {e.M: M, e.M_s: Ms, e.r: r, e.R1: R1, e.g: G, e.T_f: 0.01, e.theta: 0.7}
    assert float(s.sin_gamma.subs(vals)) == pytest.approx(
        math.sin(slope_rigorous(M, Ms, r, R1, 0.7, 0.01))
    )
    assert sp.simplify(s.sin_gamma_max - s.sin_gamma.subs(e.theta, sp.pi / 2)) == 0


def test_rigorous_limit_is_where_the_held_robot_stops_accelerating():
    lim = slope_limits(P)
    g_max = lim["rigorous_max"]
    assert float(phi_ddot_rigorous(P, math.pi / 2, g_max)) == pytest.approx(0.0, abs=1e-12)
    assert float(phi_ddot_rigorous(P, math.pi / 2, g_max * 0.99)) > 0
    assert float(phi_ddot_rigorous(P, math.pi / 2, g_max * 1.01)) < 0
    # independent: Newton–Euler of the two bodies at that slope
    assert newton_euler(P, math.pi / 2, 0.0, g_max, 0.0, thetadd=0.0)[0] == pytest.approx(
        0.0, abs=1e-10
    )
    # eq. 38/39 ignore the shell's weight: on the slope they allow the robot rolls back
    assert lim["eq39"] > 1.9 * g_max
    assert float(phi_ddot_rigorous(P, math.pi / 2, lim["eq39"])) < 0


def test_slope_limits_dict():
    lim = slope_limits(P, theta=math.radians(40), T_c=0.01, gamma_v=0.02, omega=-1.0)
    T_f = 0.01 + 0.02
    assert lim["eq38"] == pytest.approx(math.asin(P.r_paper / P.R1 * math.sin(math.radians(40))))
    assert lim["eq39"] == pytest.approx(math.asin(P.r_paper / P.R1))
    den = (P.M + P.M_s) * G * P.R1
    assert lim["rigorous"] == pytest.approx(
        math.asin((P.M * G * P.r * math.sin(math.radians(40)) - T_f) / den)
    )
    assert lim["rigorous_max"] == pytest.approx(math.asin((P.M * G * P.r - T_f) / den))
    assert lim["mu_min"] == pytest.approx(math.tan(lim["rigorous_max"]))


def test_analyze_max_slope_matches_the_slope_module():
    d = get_preset("sqr-default")
    assert analyze(d)["max_slope"] == pytest.approx(slope_limits(d)["rigorous_max"])
    assert analyze(d, model="paper")["max_slope"] == pytest.approx(slope_limits(d)["eq39"])
    a = analyze(d, T_c=0.01, gamma_v=0.01, omega=2.0)
    assert a["max_slope"] == pytest.approx(
        slope_limits(d, T_c=0.01, gamma_v=0.01, omega=2.0)["rigorous_max"]
    )
    # at the design tilt the robot just holds on the rigorous eq.-38 counterpart
    g = slope_limits(d)["rigorous"]
    assert float(phi_ddot(d, gamma=g)) == pytest.approx(0.0, abs=1e-12)
