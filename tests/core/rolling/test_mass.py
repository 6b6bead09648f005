"""Mass properties, eqs 26–32: closed forms checked by sympy integrals and by hand."""

import math

import numpy as np
import pytest
import sympy as sp

from app.core.rolling.design import Leg, LegMass, RollingDesign, Shell, get_preset
from app.core.rolling.mass import (
    hemi_cylinder_mass_centre,
    hemisphere_mass_centre,
    inner_inertia_eq29,
    leg_elements,
    leg_mass_centres,
    mass_centre_eq26,
    mass_properties,
    r_mc_eq27,
    shell_half_mass_centres,
    shell_inertia_cylinder,
    shell_inertia_eq28,
    theta_mc,
    theta_mc_eq31,
    total_inertia_eq32,
)

r, th, ph, z = sp.symbols("r theta phi z", positive=True)
R1s, R2s, L = sp.symbols("R1 R2 L", positive=True)


def _sphere_shell_by_integration():
    """I about z and mass of a shell of unit density, by sympy (spherical coordinates)."""
    dV = r**2 * sp.sin(th)
    mass = sp.integrate(dV, (r, R2s, R1s), (th, 0, sp.pi), (ph, 0, 2 * sp.pi))
    inertia = sp.integrate(
        (r * sp.sin(th)) ** 2 * dV, (r, R2s, R1s), (th, 0, sp.pi), (ph, 0, 2 * sp.pi)
    )
    return sp.lambdify((R1s, R2s), inertia / mass)


@pytest.mark.parametrize(("R1", "R2"), [(0.12, 0.117), (0.1, 0.0), (1.0, 0.5), (0.3, 0.2999)])
def test_eq28_is_the_inertia_of_a_thick_spherical_shell(R1, R2):
    per_mass = _sphere_shell_by_integration()(R1, R2)
    assert shell_inertia_eq28(2.5, R1, R2) == pytest.approx(2.5 * per_mass, rel=1e-9)


def test_eq28_limits_solid_and_thin():
    assert shell_inertia_eq28(1.0, 0.2, 0.0) == pytest.approx(0.4 * 0.04)
    assert shell_inertia_eq28(1.0, 0.2, 0.2 * (1 - 1e-6)) == pytest.approx(2 / 3 * 0.04, rel=1e-5)
    # vectorized
    out = shell_inertia_eq28([1.0, 2.0], 0.2, [0.0, 0.0])
    np.testing.assert_allclose(out, [0.016, 0.032])


def test_cylinder_shell_inertia_by_integration():
    mass = sp.integrate(r, (r, R2s, R1s), (ph, 0, 2 * sp.pi), (z, 0, L))
    inertia = sp.integrate(r**3, (r, R2s, R1s), (ph, 0, 2 * sp.pi), (z, 0, L))
    f = sp.lambdify((R1s, R2s), sp.simplify(inertia / mass))
    assert shell_inertia_cylinder(0.5, 0.12, 0.117) == pytest.approx(
        0.5 * f(0.12, 0.117), rel=1e-12
    )


def test_half_shell_mass_centres_by_integration():
    dV = r**2 * sp.sin(th)
    zc = sp.integrate(r * sp.cos(th) * dV, (r, R2s, R1s), (th, 0, sp.pi / 2), (ph, 0, 2 * sp.pi))
    m = sp.integrate(dV, (r, R2s, R1s), (th, 0, sp.pi / 2), (ph, 0, 2 * sp.pi))
    assert hemisphere_mass_centre(0.12, 0.117) == pytest.approx(
        float((zc / m).subs({R1s: 0.12, R2s: 0.117})), rel=1e-12
    )
    zc = sp.integrate(r * sp.sin(ph) * r, (r, R2s, R1s), (ph, 0, sp.pi))
    m = sp.integrate(r, (r, R2s, R1s), (ph, 0, sp.pi))
    assert hemi_cylinder_mass_centre(0.12, 0.117) == pytest.approx(
        float((zc / m).subs({R1s: 0.12, R2s: 0.117})), rel=1e-12
    )


def test_shell_halves_closed_and_open():
    d = RollingDesign()
    c = shell_half_mass_centres(d)
    assert c[0, 2] == -c[1, 2] and c[0, 0] == c[1, 0] == 0
    o = shell_half_mass_centres(RollingDesign(state="open", shell=Shell(open_angle=math.pi / 2)))
    # lid turned 90° about the rear hinge (−R1, 0): its centre (0, h) → (−R1 − h, R1)
    h = hemisphere_mass_centre(0.12, 0.117)
    np.testing.assert_allclose(o[1], [-0.12 - h, 0.0, 0.12], atol=1e-15)
    np.testing.assert_allclose(o[0], c[0])


def test_leg_mass_centre_by_hand_closed_leg():
    """Folded leg, hip at p, q_h: link 1 centre at l1/2, knee at l1, link 2 centre at
    l1 − l2/2, foot at l1 − l2 along u1."""
    leg = Leg(hip=(0.03, 0.04, -0.02), hip_angle=0.4)
    d = RollingDesign(legs=[leg, Leg(), Leg(), Leg()])
    m, c = leg_mass_centres(d)
    s = (
        leg.m1 * leg.l1 / 2
        + leg.m_knee * leg.l1
        + leg.m2 * (leg.l1 - leg.l2 / 2)
        + leg.m_end * (leg.l1 - leg.l2)
    ) / leg.mass
    u1 = np.array([math.sin(0.4), 0.0, -math.cos(0.4)])
    assert m[0] == pytest.approx(0.15)
    np.testing.assert_allclose(c[0], np.array(leg.hip) + s * u1, atol=1e-15)


def test_eq26_is_the_quarter_sum_for_equal_legs_and_mass_weighted_otherwise():
    pos = np.array(
        [[0.01, 0.02, -0.03], [0.02, -0.02, -0.04], [-0.01, 0.03, -0.05], [0.0, 0.0, 0.0]]
    )
    np.testing.assert_allclose(mass_centre_eq26([0.2] * 4, pos), pos.sum(0) / 4)
    np.testing.assert_allclose(mass_centre_eq26([1, 0, 0, 3], pos), (pos[0] + 3 * pos[3]) / 4)
    # vectorized over leading axes
    assert mass_centre_eq26(np.ones((5, 4)), np.broadcast_to(pos, (5, 4, 3))).shape == (5, 3)


def test_eq27_eq29_eq32_by_hand():
    pos = np.array([[0.03, 0.04, 0.0], [0.0, 0.0, -0.05], [0.0, 0.0, 0.0], [0.0, 0.06, 0.08]])
    assert r_mc_eq27(pos[0]) == pytest.approx(0.05)
    assert inner_inertia_eq29([2, 1, 5, 1], pos) == pytest.approx(2 * 0.0025 + 0.0025 + 0.01)
    assert total_inertia_eq32(1.0, 0.5) == 1.5


def test_theta_mc_mapping_to_eq31():
    # below the centre: eq. 31 with y' = −z equals atan2(x, −z)
    for x, zz in [(0.01, -0.05), (-0.02, -0.03), (0.0, -0.1)]:
        assert theta_mc_eq31(x, -zz) == pytest.approx(theta_mc([x, 0.0, zz]))
        assert theta_mc([x, 0.0, zz]) == pytest.approx(math.atan(x / -zz))
    # level with the centre: ±90°
    assert theta_mc_eq31(0.02, 0.0) == pytest.approx(math.pi / 2)
    assert theta_mc([0.02, 0.0, 0.0]) == pytest.approx(math.pi / 2)
    # above the centre: eq. 31 (tan⁻¹) loses the quadrant
    assert theta_mc([0.02, 0.0, 0.02]) == pytest.approx(3 * math.pi / 4)
    assert theta_mc_eq31(0.02, -0.02) == pytest.approx(-math.pi / 4)


def test_rod_and_point_inertia_about_the_rolling_axis_by_discretisation():
    d = get_preset("sqr-default").opened()
    el = leg_elements(d)
    # discretise every rod into many point masses
    n = 20000
    s = (np.arange(n) + 0.5) / n
    pts, ms = [el.point_pos], [el.point_mass]
    for m, a, b in zip(el.rod_mass, el.rod_a, el.rod_b, strict=True):
        pts.append(a + s[:, None] * (b - a))
        ms.append(np.full(n, m / n))
    P, M = np.concatenate(pts), np.concatenate(ms)
    expected = float(np.sum(M * (P[:, 0] ** 2 + P[:, 2] ** 2)))
    assert el.inertia_about_axis() == pytest.approx(expected, rel=1e-7)
    # about a tilted axis through another point
    u = np.array([1.0, 2.0, 2.0]) / 3
    p0 = np.array([0.01, -0.02, 0.03])
    dd = P - p0
    expected = float(np.sum(M * (np.einsum("ij,ij->i", dd, dd) - (dd @ u) ** 2)))
    assert el.inertia_about_axis(u, p0) == pytest.approx(expected, rel=1e-7)


def test_mass_properties_of_explicit_leg_masses():
    lm = [
        LegMass(mass=0.1, position=(0.02, 0.03, -0.04)),
        LegMass(mass=0.1, position=(0.02, -0.03, -0.04)),
        LegMass(mass=0.2, position=(-0.01, 0.03, -0.06)),
        LegMass(mass=0.2, position=(-0.01, -0.03, -0.06)),
    ]
    d = RollingDesign(leg_masses=lm, shell=Shell(R1=0.1, R2=0.09, M_ball=0.4))
    mp = mass_properties(d)
    assert mp.M_mc == pytest.approx(0.6)
    x = (0.2 * 0.02 - 0.4 * 0.01) / 0.6
    zz = (0.2 * -0.04 + 0.4 * -0.06) / 0.6
    np.testing.assert_allclose(mp.mc, [x, 0.0, zz], atol=1e-15)
    assert mp.r_mc == pytest.approx(math.hypot(x, zz))
    assert mp.r_axis == pytest.approx(math.hypot(x, zz))
    assert mp.theta_mc == pytest.approx(math.atan2(x, -zz))
    I_in = 0.2 * (0.02**2 + 0.03**2 + 0.04**2) + 0.4 * (0.01**2 + 0.03**2 + 0.06**2)
    assert mp.I_in == pytest.approx(I_in)
    assert mp.I_legs_axis == pytest.approx(I_in - 0.6 * 0.03**2)  # no axial part
    I_ball = 0.4 * 0.4 * (0.1**5 - 0.09**5) / (0.1**3 - 0.09**3)
    assert mp.I_ball == pytest.approx(I_ball)
    assert mp.I_eq32 == pytest.approx(I_ball + I_in)


def test_prototype_pendulums_mass_centre_by_hand():
    mp = mass_properties(get_preset("sqr-prototype"))
    # arm 0.01 kg (centre 0.03 m) + end weight 0.08 kg at 0.06 m, four pendulums at 30°
    d = (0.01 * 0.03 + 0.08 * 0.06) / 0.09
    assert mp.M_mc == pytest.approx(0.36)
    assert mp.r_axis == pytest.approx(d)
    assert mp.theta_mc == pytest.approx(math.radians(30))
    # I about the axis: rods m l²/3 + points m l²
    assert mp.I_legs_axis == pytest.approx(4 * (0.01 * 0.06**2 / 3 + 0.08 * 0.06**2))
