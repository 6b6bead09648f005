"""CQR leg torque: eqs 15 and 18 as printed, and the complete torque (sympy and
d'Alembert by finite differences)."""

import math

import numpy as np
import pytest
import sympy as sp

from app.core.rolling import derivation as D
from app.core.rolling.cqr import (
    leg_parameters,
    leg_torques,
    torque_complete,
    torque_eq15,
    torque_eq15_corrected,
    torque_eq18,
)
from app.core.rolling.derivation import C
from app.core.rolling.design import get_preset
from app.core.rolling.dynamics import G_STD

G = 9.81
ARGS = dict(
    m=0.15,
    l=0.04,
    R=0.05,
    R1=0.12,
    phi=0.7,
    theta1=0.4,
    alpha_s=2.0,
    alpha_1=-3.0,
    omega_s=1.5,
    omega_1=2.5,
)
ORDER = ("m", "l", "R", "R1", "phi", "theta1", "alpha_s", "alpha_1", "omega_s", "omega_1")
SYMS = (C.m, C.l, C.R, C.R1, C.phi, C.theta, C.alpha_s, C.alpha_1, C.omega_s, C.omega_1)


def _num(expr, beta=0.0, J=0.0, g=G):
    f = sp.lambdify((*SYMS, C.beta, C.g, C.J), expr, "math")
    return f(*(ARGS[k] for k in ORDER), beta, g, J)


def test_numpy_transcriptions_equal_the_sympy_transcriptions():
    for beta in (0.0, 0.3):
        assert torque_eq15(**ARGS, beta=beta) == pytest.approx(_num(D.cqr_eq15(), beta))
        assert torque_eq15_corrected(**ARGS, beta=beta) == pytest.approx(
            _num(D.cqr_eq15_corrected(), beta)
        )
    assert torque_eq18(**ARGS) == pytest.approx(_num(D.cqr_eq18()))


def test_eq15_does_not_reduce_to_eq18_at_beta_zero():
    """Its last ω_sω_1 term −R Cβ² Sφ Cϑ survives β = 0."""
    diff = torque_eq15(**ARGS, beta=0.0) - torque_eq18(**ARGS)
    a = ARGS
    by_hand = (
        a["m"]
        * a["l"]
        * a["R"]
        * a["omega_s"]
        * a["omega_1"]
        * math.sin(a["phi"])
        * math.cos(a["theta1"] + a["phi"])
    )
    assert diff == pytest.approx(by_hand, rel=1e-12)
    assert abs(diff) > 1e-4
    # symbolically
    e = sp.simplify(D.cqr_eq15().subs(C.beta, 0) - D.cqr_eq18())
    expected = C.m * C.l * C.R * C.omega_s * C.omega_1 * sp.sin(C.phi) * sp.cos(C.theta + C.phi)
    assert sp.simplify(e - expected) == 0


def test_eq15_depends_on_the_heading_but_the_corrected_form_does_not():
    betas = np.linspace(-1.0, 1.0, 7)
    t15 = torque_eq15(**ARGS, beta=betas, g=0.0)  # the dynamic part only
    assert np.ptp(t15) > 0.2 * np.abs(t15).max()
    np.testing.assert_allclose(torque_eq15_corrected(**ARGS, beta=betas), torque_eq18(**ARGS))
    assert sp.simplify(sp.expand_trig(D.cqr_eq15_corrected() - D.cqr_eq18())) == 0


def _position(b, R1, R, ell, phi, theta):
    eh = np.array([math.cos(b), 0.0, math.sin(b)])
    ey = np.array([0.0, 1.0, 0.0])
    psi = theta + phi
    return (
        R1 * phi * eh
        + R * (math.cos(phi) * eh - math.sin(phi) * ey)
        + ell * (math.cos(psi) * eh - math.sin(psi) * ey)
    )


@pytest.mark.parametrize("beta", [0.0, 0.8])
def test_complete_torque_by_dalembert(beta):
    """T_1 = m (a + g Ŷ)·∂r/∂θ_1 + J ψ̈, accelerations and ∂r/∂θ by finite differences."""
    a, J = ARGS, 2e-4
    m, ell, R, R1 = a["m"], a["l"], a["R"], a["R1"]

    def phi(t):
        return a["phi"] + a["omega_s"] * t + 0.5 * a["alpha_s"] * t**2

    def th(t):
        return a["theta1"] + a["omega_1"] * t + 0.5 * a["alpha_1"] * t**2

    h = 1e-4
    pos = [_position(beta, R1, R, ell, phi(t), th(t)) for t in (-h, 0.0, h)]
    acc = (pos[0] - 2 * pos[1] + pos[2]) / h**2
    dr = (
        _position(beta, R1, R, ell, a["phi"], a["theta1"] + 1e-6)
        - _position(beta, R1, R, ell, a["phi"], a["theta1"] - 1e-6)
    ) / 2e-6
    T = m * (acc + np.array([0.0, G, 0.0])) @ dr + J * (a["alpha_1"] + a["alpha_s"])
    assert torque_complete(**ARGS, J=J) == pytest.approx(T, rel=1e-6)
    assert _num(D.cqr_leg_torque(True), beta, J) == pytest.approx(T, rel=1e-6)


def test_complete_torque_closed_form_is_the_sympy_result():
    expected = C.m * C.l * (
        C.l * (C.alpha_1 + C.alpha_s)
        - C.R1 * C.alpha_s * sp.sin(C.theta + C.phi)
        + C.R * C.alpha_s * sp.cos(C.theta)
        + C.R * C.omega_s**2 * sp.sin(C.theta)
        - C.g * sp.cos(C.theta + C.phi)
    ) + C.J * (C.alpha_1 + C.alpha_s)
    assert sp.simplify(D.cqr_leg_torque(True) - expected) == 0
    assert C.beta not in D.cqr_leg_torque(True).free_symbols
    assert C.omega_1 not in D.cqr_leg_torque(True).free_symbols


def test_eq18_differs_from_the_complete_torque_and_from_eq10():
    # statics (all rates zero): the complete torque is −m g l cos ϑ, eq. 18 gives +m g l cos ϑ
    s = dict(ARGS, alpha_s=0.0, alpha_1=0.0, omega_s=0.0, omega_1=0.0)
    vt = s["theta1"] + s["phi"]
    assert torque_complete(**s) == pytest.approx(-s["m"] * G * s["l"] * math.cos(vt))
    assert torque_eq18(**s) == pytest.approx(+s["m"] * G * s["l"] * math.cos(vt))
    # dynamic part (g = 0): eq. 18, the torque from the printed energy eq. 10 and the
    # complete torque are three different things
    t18 = torque_eq18(**ARGS, g=0.0)
    t10 = _num(D.cqr_eq10_leg_torque(), g=0.0)
    tc = torque_complete(**ARGS, g=0.0)
    scale = max(abs(t18), abs(t10), abs(tc))
    assert min(abs(t10 - t18), abs(t10 - tc), abs(t18 - tc)) > 0.2 * scale


def test_leg_parameters_of_the_default_cqr():
    d = get_preset("cqr-default")
    lp = leg_parameters(d, 0)
    hip = d.legs[0].hip
    assert lp["R"] == pytest.approx(math.hypot(hip[0], hip[2]))
    assert lp["phi"] == pytest.approx(math.atan2(-hip[2], hip[0]))
    # folded default leg: mass centre 0.03467 m from the hip along link 1 (q_h = 30°),
    # i.e. ψ = 90° − 30° below the forward horizontal
    s = (0.04 * 0.035 + 0.03 * 0.07 + 0.03 * 0.04 + 0.05 * 0.01) / 0.15
    assert lp["l"] == pytest.approx(s)
    assert lp["theta1"] + lp["phi"] == pytest.approx(math.radians(60))
    assert lp["m"] == pytest.approx(0.15) and lp["J"] > 0


def test_leg_torques_side_by_side_keep_the_documented_relations():
    # Closed forms of the module's findings: eq. 15 with Sβ² (corrected) is eq. 18 for any
    # constant heading; the complete torque's inertia term is J (α_1 + α_s); eq. 18 is
    # the printed expression evaluated by hand here.
    p = {k: ARGS[k] for k in ("m", "l", "R", "R1", "phi", "theta1")} | {"J": 2e-4}
    st = {k: ARGS[k] for k in ("alpha_s", "alpha_1", "omega_s", "omega_1")}
    out = leg_torques(p, **st, beta=0.9)
    assert out["eq15_corrected"] == pytest.approx(out["eq18"], rel=1e-12)
    assert out["complete"] - out["complete_point_mass"] == pytest.approx(
        2e-4 * (ARGS["alpha_1"] + ARGS["alpha_s"]), rel=1e-9
    )
    assert out["complete_point_mass"] == pytest.approx(_num(D.cqr_leg_torque(), g=G_STD), rel=1e-12)
