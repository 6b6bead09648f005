"""Tests of the sympy derivation (Maggi, eq. 4.16) and of the printed-equation comparison."""

import re
from pathlib import Path

import pytest
import sympy as sp

from app.core.tracked import derivation as D
from app.core.tracked.derivation import S, canonical

DOC = Path(__file__).resolve().parents[3] / "docs" / "derivations.md"
COMBOS = [(v, f) for v in ("consistent", "published") for f in ("printed", "corrected")]
QSYM = (S.x, S.y, S.z, S.beta, S.a1, S.a2)


def same(a, b) -> bool:
    return canonical(sp.sympify(a) - sp.sympify(b)) == 0


def _closed_forms(variant, slope_form):
    """M, c by hand: M_ij = (m_R+2m)(d.d) a_i a_j + J b_i b_j + I_X delta_ij."""
    b_, g_ = S.beta, S.gamma
    sb, cb, sg, cg = sp.sin(b_), sp.cos(b_), sp.sin(g_), sp.cos(g_)
    if slope_form == "printed":
        dd, ddb = sb**2 + cb**2 * cg**2 + sg**2, sb * cb * sg**2
    else:
        dd, ddb = sp.Integer(1), sp.Integer(0)
    k = (1 - S.s1, 1 - S.s2)
    a = [S.r * ki / 2 for ki in k]
    b = [-S.r * k[0] / S.H, S.r * k[1] / S.H]
    J = S.I_R + 2 * S.I_Z + (S.m * S.H**2 / 2 if variant == "consistent" else 2 * S.m * S.H**2)
    mt = S.m_R + 2 * S.m
    M = sp.Matrix(
        2, 2, lambda i, j: mt * dd * a[i] * a[j] + J * b[i] * b[j] + (S.I_X if i == j else 0)
    )
    V = a[0] * S.ad1 + a[1] * S.ad2
    bd = b[0] * S.ad1 + b[1] * S.ad2
    c = sp.Matrix([mt * a[i] * ddb * V * bd for i in range(2)])
    return M, c


@pytest.mark.parametrize(("variant", "slope_form"), COMBOS)
def test_mass_matrix_and_velocity_terms_closed_form(variant, slope_form):
    d = D.derive(variant, slope_form)
    M, c = _closed_forms(variant, slope_form)
    for i in range(2):
        assert same(d.c[i], c[i])
        for j in range(2):
            assert same(d.M[i, j], M[i, j])
    assert same(d.M[0, 1], d.M[1, 0])
    # E(q, e_dot) = 1/2 e_dot^T M e_dot
    ed = sp.Matrix([S.ad1, S.ad2])
    assert same(d.E_e, (ed.T * d.M * ed)[0] / 2)


def test_velocity_terms_vanish_unless_beta_and_gamma_nonzero():
    c = D.derive("consistent", "printed").c
    for i in range(2):
        assert canonical(c[i].subs(S.beta, 0)) == 0
        assert canonical(c[i].subs(S.gamma, 0)) == 0
        assert canonical(c[i]) != 0
    for variant in ("consistent", "published"):
        assert all(canonical(x) == 0 for x in D.derive(variant, "corrected").c)


def test_turning_inertia_coefficient():
    # coefficient of 1/2 beta_dot^2 in E(q, q_dot): I_R + 2 I_Z + m H^2/2 vs + 2 m H^2
    for variant, J in (
        ("consistent", S.I_R + 2 * S.I_Z + S.m * S.H**2 / 2),
        ("published", S.I_R + 2 * S.I_Z + 2 * S.m * S.H**2),
    ):
        E = D.kinetic_energy_q(variant, "printed")
        assert same(sp.diff(E, S.bd, 2), J)
    diff = D.kinetic_energy_q("published") - D.kinetic_energy_q("consistent")
    assert same(diff, sp.Rational(3, 4) * S.m * S.H**2 * S.bd**2)


@pytest.mark.parametrize(("variant", "slope_form"), COMBOS)
def test_track_offset_cross_terms_cancel_only_for_equal_masses(variant, slope_form):
    E = D.kinetic_energy_q(variant, slope_form)
    for q in QSYM:
        assert canonical(sp.diff(E, q)) == 0  # E(q, q_dot) independent of q
    mF, mG = sp.symbols("m_F m_G", positive=True)
    E2 = D.kinetic_energy_q(variant, slope_form, m_F=mF, m_G=mG)
    assert canonical(sp.diff(E2, S.beta)) != 0
    assert canonical(sp.diff(E2, S.beta).subs(mG, mF)) == 0
    # cross term (m_G - m_F) kH beta_dot (v_C . o), o = direction of the offset velocity
    kH = S.H if variant == "published" else S.H / 2
    sb, cb = sp.sin(S.beta), sp.cos(S.beta)
    if variant == "consistent" and slope_form == "corrected":
        o = (sb, cb * sp.cos(S.gamma), cb * sp.sin(S.gamma))
    else:
        o = (sb, cb, 0)
    cross = (mG - mF) * kH * S.bd * (S.xd * o[0] + S.yd * o[1] + S.zd * o[2])
    rest = E2.subs({mF: 0, mG: 0}) + (mF + mG) / 2 * (S.xd**2 + S.yd**2 + S.zd**2)
    rest += (mF + mG) / 2 * kH**2 * S.bd**2
    assert same(E2, rest + cross)


def test_printed_slope_form_speed():
    C = D.constraint_matrix("printed")
    vC2 = sum(C[k, 0] ** 2 for k in range(3)) / (S.r * (1 - S.s1) / 2) ** 2
    assert same(vC2, sp.sin(S.beta) ** 2 + sp.cos(S.beta) ** 2 * sp.cos(S.gamma) ** 2
                + sp.sin(S.gamma) ** 2)  # fmt: skip
    assert vC2.subs({S.beta: sp.pi / 2, S.gamma: sp.pi / 6}) == sp.Rational(5, 4)
    Cc = D.constraint_matrix("corrected")
    assert same(sum(Cc[k, 0] ** 2 for k in range(3)), (S.r * (1 - S.s1) / 2) ** 2)


def test_published_forces_are_eq_4_19_as_printed():
    theta = D.derive("published", "printed").theta
    printed = D.printed_eq_4_19()
    for i in range(2):
        assert same(theta[i], printed[i])


def test_consistent_forces_from_virtual_power():
    theta = D.derive("consistent", "printed").theta
    k1, k2 = 1 - S.s1, 1 - S.s2
    half, sg = sp.Rational(1, 2), sp.sin(S.gamma)
    exp1 = (
        S.M_n1
        - half * (S.P_u + S.sig_V * S.F_D + (S.G - S.F_w) * sg) * S.r * k1
        - S.sig_1 * S.W_t1 * S.r * k1
        + S.sig_b * S.M_p * S.r * k1 / S.H
    )
    exp2 = (
        S.M_n2
        - half * (S.P_u + S.sig_V * S.F_D + (S.G - S.F_w) * sg) * S.r * k2
        - S.sig_2 * S.W_t2 * S.r * k2
        - S.sig_b * S.M_p * S.r * k2 / S.H
    )
    assert same(theta[0], exp1) and same(theta[1], exp2)
    # corrected slope form: gravity and buoyancy through z_dot = V cos(b) sin(g)
    tc = D.derive("consistent", "corrected").theta
    cb = sp.cos(S.beta)
    assert same(tc[0], exp1.subs(sg, sg * cb))


def test_printed_eq_4_20_row_1_matches_published_derivation():
    d = D.derive("published", "printed")
    row1 = D.printed_eq_4_20()[0]
    for name, term in row1.lhs.items():
        assert same(term, d.lhs_terms[0][name]), name
    assert same(row1.rhs, d.theta[0])


def test_published_row_2_sign_misprints():
    d = D.derive("published", "printed")
    row2 = D.printed_eq_4_20()[1]
    # rotational term: printed "-", derived "+" (C_42 = + r (1 - s2) / H)
    assert same(row2.lhs["beta"], -d.lhs_terms[1]["beta"])
    assert not same(row2.lhs["beta"], d.lhs_terms[1]["beta"])
    assert same(D.constraint_matrix()[3, 1], S.r * (1 - S.s2) / S.H)
    # M_p on the right-hand side: printed "+" in 4.20, "-" in 4.19 (= derivation)
    mp_420 = sp.diff(row2.rhs, S.M_p)
    assert same(mp_420, S.r * (1 - S.s2) / S.H)
    assert same(sp.diff(D.printed_eq_4_19()[1], S.M_p), -mp_420)
    assert same(sp.diff(d.theta[1], S.M_p), -mp_420)
    ids = [x.id for x in D.compare_with_printed("published", "printed")]
    assert ids == ["4.20/eq2/lhs/beta", "4.20/eq2/rhs/M_p"]


# ---------------------------------------------------------------- doc <-> code sync
def _doc_block(tag: str) -> dict[str, bool]:
    text = DOC.read_text(encoding="utf-8")
    m = re.search(rf"<!-- discrepancies:{tag} -->(.*?)<!-- /discrepancies -->", text, re.S)
    assert m, f"marker block {tag!r} missing in {DOC}"
    rows = re.findall(
        r"^\|\s*`(4\.(?:19|20)/eq[12]/[\w/]+)`\s*\|\s*(yes|no)\s*\|", m.group(1), re.M
    )
    assert rows, tag
    ids = [r[0] for r in rows]
    assert len(ids) == len(set(ids)), f"duplicate ids in {tag}"
    return {i: s == "yes" for i, s in rows}


def test_doc_has_title_and_section():
    text = DOC.read_text(encoding="utf-8")
    assert text.startswith("# Derivations and discrepancies")
    assert "## Tracked in-pipe robot (paper sections 3–4)" in text


@pytest.mark.parametrize("variant", ["published", "consistent"])
def test_documented_discrepancies_match_comparison(variant):
    documented = _doc_block(f"{variant}-printed")
    found = {x.id: x.sign_only for x in D.compare_with_printed(variant, "printed")}
    assert found == documented


@pytest.mark.parametrize("variant", ["published", "consistent"])
def test_documented_corrected_slope_extras(variant):
    extra = _doc_block("corrected-extra")
    base = {x.id: x.sign_only for x in D.compare_with_printed(variant, "printed")}
    found = {x.id: x.sign_only for x in D.compare_with_printed(variant, "corrected")}
    assert found == base | extra


def test_caching():
    assert D.derive("consistent", "printed") is D.derive("consistent", "printed")
    assert D.lambdified("published", "printed") is D.lambdified("published", "printed")
    with pytest.raises(ValueError):
        D.derive("other", "printed")
