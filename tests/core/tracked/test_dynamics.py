"""Tests of the numpy dynamics (eqs 4.16-4.20) against the sympy derivation and closed forms."""

import math

import numpy as np
import pytest

from app.core.tracked import derivation as D
from app.core.tracked.dynamics import InverseDynamics, TrackedModel
from app.core.tracked.kinematics import body_velocities
from app.core.tracked.params import TrackedParams

P8 = TrackedParams()
RK = 0.02794 * 0.989  # r (1 - s) = 0.02763266 m, by hand
COMBOS = [(v, f) for v in ("consistent", "published") for f in ("printed", "corrected")]
# all forces active, unequal slips, a slope: every term of the equations is exercised
PFULL = TrackedParams(s1=0.02, s2=0.07, F_D=2.0, W_t1=1.3, W_t2=0.7, M_p=0.05, gamma=0.3)


def _states(n, seed):
    rng = np.random.default_rng(seed)
    ad = rng.normal(size=(n, 2)) * 5
    return ad, rng.uniform(-3.2, 3.2, n), rng.uniform(-1.5, 1.5, n), rng.normal(size=(n, 2))


def _close(a, b):
    a, b = np.asarray(a, float), np.broadcast_to(np.asarray(b, float), np.shape(a))
    scale = max(np.abs(b).max(), 1e-300)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * scale)


@pytest.mark.parametrize(("variant", "slope_form"), COMBOS)
def test_matches_lambdified_sympy_derivation(variant, slope_form):
    rng = np.random.default_rng(7)
    L = D.lambdified(variant, slope_form)
    for params in (PFULL, P8, TrackedParams(s1=0.3, s2=0.0, m=2.0, H=0.3, M_p=1.0, W_t2=3.0)):
        pv = [getattr(params, n) for n in D.PARAM_NAMES]
        model = TrackedModel(params, variant, slope_form)
        ad, beta, gamma, Mn = _states(60, int(rng.integers(1 << 30)))
        M = model.mass_matrix(beta, gamma)
        M_ref = np.moveaxis(np.array(L.M(beta, gamma, *pv), dtype=float), (0, 1), (-2, -1))
        _close(M, M_ref)
        c_ref = np.stack(np.broadcast_arrays(*L.c(ad[:, 0], ad[:, 1], beta, gamma, *pv)), -1)
        _close(model.velocity_terms(ad, beta, gamma), c_ref)
        # frozen signs: sgn V, sgn alpha_dot_i, sgn beta_dot (computed independently)
        k1, k2 = 1 - params.s1, 1 - params.s2
        V = params.r * (k1 * ad[:, 0] + k2 * ad[:, 1]) / 2
        bd = params.r * (k2 * ad[:, 1] - k1 * ad[:, 0]) / params.H
        sig = (np.sign(V), np.sign(ad[:, 0]), np.sign(ad[:, 1]), np.sign(bd))
        th_ref = L.theta(ad[:, 0], ad[:, 1], beta, gamma, Mn[:, 0], Mn[:, 1], *sig, *pv)
        th_ref = np.stack(np.broadcast_arrays(*th_ref), -1)
        _close(model.generalized_forces(ad, beta, gamma, Mn), th_ref)
        _close(model.kinetic_energy(ad, beta, gamma), L.E(ad[:, 0], ad[:, 1], beta, gamma, *pv))


@pytest.mark.parametrize("variant", ["consistent", "published"])
def test_mass_matrix_symmetric_positive_definite(variant):
    _, beta, gamma, _ = _states(200, 3)
    for slope_form in ("printed", "corrected"):
        M = TrackedModel(PFULL, variant, slope_form).mass_matrix(beta, gamma)
        np.testing.assert_array_equal(M, np.swapaxes(M, -1, -2))
        assert np.linalg.eigvalsh(M).min() > 0


def test_turning_inertia():
    p = P8
    assert TrackedModel(p).turning_inertia == pytest.approx(
        0.0194 + 2 * 0.000651 + 1.1 * 0.0144 / 2
    )
    assert TrackedModel(p, "published").turning_inertia == pytest.approx(
        0.0194 + 2 * 0.000651 + 2 * 1.1 * 0.0144
    )
    assert TrackedModel(p).turning_inertia == pytest.approx(0.028622, rel=1e-12)
    assert TrackedModel(p, "published").turning_inertia == pytest.approx(0.052382, rel=1e-12)


def test_straight_constant_speed_level_ground_section_8():
    w = np.array([4.0, 4.0])
    for variant in ("consistent", "published"):
        res = TrackedModel(P8, variant).inverse_dynamics(w, np.zeros(2), 0.0)
        # 1/2 * 10 N * 0.02794 m * 0.989 = 0.1381633 N m per sprocket (F_D = W_t = 0)
        np.testing.assert_allclose(res.M_n, [0.1381633, 0.1381633], rtol=1e-12)


def test_straight_constant_speed_with_resistances():
    p = TrackedParams(F_D=2.0, W_t1=0.4, W_t2=0.6)
    w = np.array([4.0, 4.0])
    # consistent: M_n_i = 1/2 (P_u + F_D) r(1-s) + W_ti r(1-s)  (W_t acts at track i)
    cons = TrackedModel(p).inverse_dynamics(w, np.zeros(2), 0.0).M_n
    np.testing.assert_allclose(cons, [(6 + 0.4) * RK, (6 + 0.6) * RK], rtol=1e-12)
    np.testing.assert_allclose(cons, [0.176849024, 0.182375556], rtol=1e-9)
    # published (eq. 4.19 as printed): 1/2 (P_u + F_D + W_ti) r(1-s)
    pub = TrackedModel(p, "published").inverse_dynamics(w, np.zeros(2), 0.0).M_n
    np.testing.assert_allclose(pub, [(6 + 0.2) * RK, (6 + 0.3) * RK], rtol=1e-12)
    # reversing: the dissipative resistances change sign, the pull P_u does not
    back = TrackedModel(p).inverse_dynamics(-w, np.zeros(2), 0.0).M_n
    np.testing.assert_allclose(back, [(5 - 1 - 0.4) * RK, (5 - 1 - 0.6) * RK], rtol=1e-12)


def test_constant_acceleration_straight():
    acc = 3.0
    # effective inertia per sprocket: (m_R + 2m) r^2 (1-s)^2 / 2 + I_X
    i_eff = (3.04 + 2 * 1.1) * RK**2 / 2 + 0.000059
    assert i_eff == pytest.approx(0.00205954, rel=1e-5)
    for variant in ("consistent", "published"):
        for beta in (0.0, 1.1):
            res = TrackedModel(P8, variant).inverse_dynamics([2.0, 2.0], [acc, acc], beta)
            np.testing.assert_allclose(res.M_n, 5 * RK + i_eff * acc, rtol=1e-12)


def test_turn_in_place_closed_form():
    w, acc = 5.0, 2.0
    k_h = RK / 0.12  # r(1-s)/H
    for variant, J in (("consistent", 0.028622), ("published", 0.052382)):
        res = TrackedModel(P8, variant).inverse_dynamics([-w, w], [-acc, acc], 0.4)
        i_turn = 2 * J * k_h**2 + 0.000059
        np.testing.assert_allclose(res.velocity_terms, 0.0, atol=1e-18)
        np.testing.assert_allclose(
            res.M_n, [-acc * i_turn + 5 * RK, acc * i_turn + 5 * RK], rtol=1e-12
        )
    assert 2 * 0.028622 * k_h**2 + 0.000059 == pytest.approx(0.00309438, rel=1e-5)
    # consistent with resistances: F_D does not act (V = 0), W_t opposes each track,
    # M_p opposes beta_dot > 0
    p = TrackedParams(F_D=3.0, W_t1=0.5, W_t2=0.5, M_p=0.2)
    res = TrackedModel(p).inverse_dynamics([-w, w], [0.0, 0.0], 0.0)
    np.testing.assert_allclose(
        res.M_n,
        [5 * RK - 0.5 * RK - 0.2 * k_h, 5 * RK + 0.5 * RK + 0.2 * k_h],
        rtol=1e-12,
    )
    # published: constant signed terms as printed in 4.19
    res = TrackedModel(p, "published").inverse_dynamics([-w, w], [0.0, 0.0], 0.0)
    np.testing.assert_allclose(
        res.M_n,
        [(5 + 1.5 + 0.25) * RK - 0.2 * k_h, (5 + 1.5 + 0.25) * RK + 0.2 * k_h],
        rtol=1e-12,
    )


def test_transverse_moment_zero_without_turning():
    p = TrackedParams(M_p=0.7)
    res = TrackedModel(p).inverse_dynamics([3.0, 3.0], [0.0, 0.0], 0.2)
    np.testing.assert_allclose(res.M_n, 5 * RK, rtol=1e-12)
    # smooth forward dynamics: tanh(0) = 0 too
    acc = TrackedModel(p).accelerations([3.0, 3.0], 0.2, [5 * RK, 5 * RK])
    np.testing.assert_allclose(acc, 0.0, atol=1e-12)


@pytest.mark.parametrize("slope_form", ["printed", "corrected"])
def test_slope_gravity_term(slope_form):
    gamma = 0.2
    p = TrackedParams(gamma=gamma, W_t1=0.3, W_t2=0.3)
    model = TrackedModel(p, slope_form=slope_form)
    along = 10 + (51.404 - 18.639) * math.sin(gamma)
    res = model.inverse_dynamics([3.0, 3.0], [0.0, 0.0], 0.0)
    np.testing.assert_allclose(res.M_n, (along / 2 + 0.3) * RK, rtol=1e-12)
    # heading across the slope: printed keeps G sin(g), corrected gives G sin(g) cos(b)
    beta = 0.9
    res = model.inverse_dynamics([3.0, 3.0], [0.0, 0.0], beta)
    cosb = 1.0 if slope_form == "printed" else math.cos(beta)
    along = 10 + (51.404 - 18.639) * math.sin(gamma) * cosb
    np.testing.assert_allclose(res.M_n, (along / 2 + 0.3) * RK, rtol=1e-12)
    # gamma argument overrides params.gamma
    res0 = model.inverse_dynamics([3.0, 3.0], [0.0, 0.0], beta, gamma=0.0)
    np.testing.assert_allclose(res0.M_n, 5.3 * RK, rtol=1e-12)


def test_velocity_terms_closed_form():
    ad, beta, gamma, _ = _states(50, 11)
    p = PFULL
    k1, k2 = 1 - p.s1, 1 - p.s2
    V = p.r * (k1 * ad[:, 0] + k2 * ad[:, 1]) / 2
    bd = p.r * (k2 * ad[:, 1] - k1 * ad[:, 0]) / p.H
    f = (p.m_R + 2 * p.m) * V * bd * np.sin(beta) * np.cos(beta) * np.sin(gamma) ** 2
    expected = np.stack([f * p.r * k1 / 2, f * p.r * k2 / 2], -1)
    for variant in ("consistent", "published"):
        c = TrackedModel(p, variant).velocity_terms(ad, beta, gamma)
        _close(c, expected)
        assert np.all(TrackedModel(p, variant).velocity_terms(ad, 0.0, gamma) == 0)
        assert np.all(TrackedModel(p, variant).velocity_terms(ad, beta, 0.0) == 0)
        cc = TrackedModel(p, variant, "corrected").velocity_terms(ad, beta, gamma)
        np.testing.assert_allclose(cc, 0.0, atol=1e-18)


def test_printed_slope_form_mass_matrix_overestimate():
    # beta = 90 deg, gamma = 30 deg: |v_C|^2 = 1.25 V^2 in the printed form
    a = RK / 2
    for form, factor in (("printed", 1.25), ("corrected", 1.0)):
        m = TrackedModel(P8, slope_form=form)
        M = m.mass_matrix(math.pi / 2, math.pi / 6)
        M0 = m.mass_matrix(math.pi / 2, 0.0)
        assert M[0, 0] - M0[0, 0] == pytest.approx((factor - 1) * 5.24 * a * a, abs=1e-15)


def test_kinetic_energy_is_half_e_M_e():
    ad, beta, gamma, _ = _states(50, 5)
    for variant, form in COMBOS:
        m = TrackedModel(PFULL, variant, form)
        M = m.mass_matrix(beta, gamma)
        _close(m.kinetic_energy(ad, beta, gamma), 0.5 * np.einsum("ni,nij,nj->n", ad, M, ad))


@pytest.mark.parametrize(("variant", "slope_form"), COMBOS)
def test_inverse_then_forward_round_trip(variant, slope_form):
    ad, beta, gamma, add = _states(80, 21)
    # no dissipative resistances: exact for any state
    m = TrackedModel(P8, variant, slope_form)
    res = m.inverse_dynamics(ad, add, beta, gamma)
    _close(m.accelerations(ad, beta, res.M_n, gamma), add)
    # all resistances with the exact sign (smooth_eps = 0)
    m = TrackedModel(PFULL, variant, slope_form, smooth_eps=0.0)
    res = m.inverse_dynamics(ad, add, beta, gamma)
    _close(m.accelerations(ad, beta, res.M_n, gamma), add)
    # default regularisation: exact where all rates >> eps (tanh(u/eps) == 1 to 1e-16)
    m = TrackedModel(PFULL, variant, slope_form)
    ad = np.sign(ad) * (np.abs(ad) + 2.0)
    ad[:, 1] = np.where(np.abs(ad @ m._b) < 0.5, ad[:, 1] + 30.0, ad[:, 1])
    ok = (np.abs(ad @ m._a) / PFULL.r > 0.5) & (np.abs(ad @ m._b) > 0.5)
    assert ok.sum() > 40
    ad, beta, gamma, add = ad[ok], beta[ok], gamma[ok], add[ok]
    res = m.inverse_dynamics(ad, add, beta, gamma)
    _close(m.accelerations(ad, beta, res.M_n, gamma), add)


def test_vectorized_equals_loop_over_states():
    ad, beta, gamma, add = _states(25, 9)
    m = TrackedModel(PFULL)
    res = m.inverse_dynamics(ad, add, beta, gamma)
    assert isinstance(res, InverseDynamics)
    assert res.M_n.shape == (25, 2) and res.mass_matrix.shape == (25, 2, 2)
    assert res.velocity_terms.shape == (25, 2) and res.generalized_forces.shape == (25, 2)
    acc = m.accelerations(ad, beta, res.M_n, gamma)
    E = m.kinetic_energy(ad, beta, gamma)
    for n in range(25):
        single = m.inverse_dynamics(tuple(ad[n]), list(add[n]), float(beta[n]), float(gamma[n]))
        assert single.M_n.shape == (2,)
        np.testing.assert_allclose(single.M_n, res.M_n[n], rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(single.mass_matrix, res.mass_matrix[n], rtol=1e-14)
        np.testing.assert_allclose(
            m.accelerations(ad[n], beta[n], res.M_n[n], gamma[n]), acc[n], rtol=1e-12
        )
        assert m.kinetic_energy(ad[n], beta[n], gamma[n]) == pytest.approx(E[n], rel=1e-14)


def test_broadcasting_over_leading_dimensions():
    m = TrackedModel(PFULL)
    ad = np.ones((4, 1, 2)) * np.array([2.0, 3.0])
    beta = np.linspace(0, 1, 3)
    assert m.mass_matrix(beta).shape == (3, 2, 2)
    assert m.velocity_terms(ad, beta, 0.2).shape == (4, 3, 2)
    assert m.generalized_forces(ad, beta).shape == (4, 3, 2)
    res = m.inverse_dynamics(ad, np.zeros(2), beta)
    assert res.M_n.shape == (4, 3, 2) and res.mass_matrix.shape == (4, 3, 2, 2)
    assert m.accelerations(ad, beta, res.M_n).shape == (4, 3, 2)
    assert m.kinetic_energy(ad, beta).shape == (4, 3)
    assert m.constraint_matrix(beta).shape == (3, 6, 2)


def test_constraint_matrix_reproduces_kinematics():
    ad, beta, gamma, _ = _states(30, 4)
    for form in ("printed", "corrected"):
        C = TrackedModel(PFULL, slope_form=form).constraint_matrix(beta, gamma)
        qd = np.einsum("nij,nj->ni", C, ad)
        bv = body_velocities(PFULL, ad[:, 0], ad[:, 1], beta, gamma, slope_form=form)
        _close(qd[:, 0], bv.x_dot)
        _close(qd[:, 2], bv.z_dot)
        _close(qd[:, 3], bv.beta_dot)
        _close(qd[:, 4:], ad)


def test_invalid_arguments():
    with pytest.raises(ValueError):
        TrackedModel(P8, variant="paper")
    with pytest.raises(ValueError):
        TrackedModel(P8, slope_form="flat")
    with pytest.raises(ValueError):
        TrackedModel(P8, smooth_eps=-1.0)
    with pytest.raises(ValueError):
        TrackedModel(P8).velocity_terms(np.zeros(3), 0.0)
    with pytest.raises(ValueError):
        TrackedModel(P8).generalized_forces([1.0, 1.0], 0.0, M_n=np.zeros(3))


# ---------------------------------------------------------------- energy balance
def _path(t, p, beta0=0.3):
    """Analytic state path: alpha_dot(t), alpha_ddot(t), beta(t) = beta0 + int beta_dot."""
    k1, k2 = 1 - p.s1, 1 - p.s2
    ad = np.stack([3 + np.sin(2 * t), 2 + 0.5 * np.cos(3 * t)], -1)
    add = np.stack([2 * np.cos(2 * t), -1.5 * np.sin(3 * t)], -1)
    int1 = 3 * t - np.cos(2 * t) / 2  # int alpha_dot_1
    int2 = 2 * t + 0.5 * np.sin(3 * t) / 3  # int alpha_dot_2
    beta = beta0 + p.r * (k2 * int2 - k1 * int1) / p.H
    return ad, add, beta


def _power_of_forces(p, variant, form, ad, beta):
    """Power of P_u, F_D, G, F_w, W_t, M_p from the body velocities (not from theta)."""
    bv = body_velocities(p, ad[..., 0], ad[..., 1], beta, slope_form=form)
    k1, k2 = 1 - p.s1, 1 - p.s2
    v1, v2 = p.r * k1 * ad[..., 0], p.r * k2 * ad[..., 1]
    V = (v1 + v2) / 2
    P = -p.P_u * V - (p.G - p.F_w) * bv.z_dot
    if variant == "published":
        return P - p.F_D * V - 0.5 * (p.W_t1 * v1 + p.W_t2 * v2) - p.M_p * bv.beta_dot
    return (
        P
        - p.F_D * np.abs(V)
        - p.W_t1 * np.abs(v1)
        - p.W_t2 * np.abs(v2)
        - p.M_p * np.abs(bv.beta_dot)
    )


@pytest.mark.parametrize(("variant", "slope_form"), COMBOS)
def test_energy_balance_along_path(variant, slope_form):
    p = TrackedParams(s1=0.02, s2=0.06, F_D=2.0, W_t1=1.3, W_t2=0.7, M_p=0.05, gamma=0.35, H=0.05)
    m = TrackedModel(p, variant, slope_form)
    t = np.linspace(0.0, 6.0, 41)
    h = 1e-4
    ad, add, beta = _path(t, p)
    # sanity: the path's beta really follows eq. 3.2
    bdot = (_path(t + h, p)[2] - _path(t - h, p)[2]) / (2 * h)
    np.testing.assert_allclose(bdot, ad @ m._b, rtol=0, atol=1e-7)
    assert np.ptp(beta) > 1.0  # the path turns through a large angle
    E_plus = m.kinetic_energy(*_path(t + h, p)[::2])
    E_minus = m.kinetic_energy(*_path(t - h, p)[::2])
    dEdt = (E_plus - E_minus) / (2 * h)
    M_n = m.inverse_dynamics(ad, add, beta).M_n
    power = np.sum(M_n * ad, -1) + _power_of_forces(p, variant, slope_form, ad, beta)
    scale = np.abs(np.sum(M_n * ad, -1)).max()
    np.testing.assert_allclose(dEdt, power, rtol=0, atol=1e-7 * scale)
