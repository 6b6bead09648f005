"""What the fit checker tests is what is drawn and exported: over random configurations the
fit kernel's cross-section outlines (circles about the body axis, rectangles for the arms
and the tracks) are the projections onto the cross-section of the ``robot_parts`` meshes
(``part_mesh``: the viewer's parts, the STL/GLB exports), placed by ``link_transforms``."""

from __future__ import annotations

import numpy as np
import pytest

from app.core.tracked.fit_kernel import _Outlines
from app.core.tracked.geometry import part_mesh
from app.core.tracked.mechanism import Mechanism, robot_parts

M = Mechanism()
ARMS = ("left_front_arm", "left_rear_arm", "right_front_arm", "right_rear_arm")


def _random_joints(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rows = []
    while len(rows) < n:
        f = rng.uniform(M.ring_min, M.ring_max, 2)
        r = f - rng.uniform(M.spread_min, M.spread_max, 2)
        a = rng.uniform(M.arm_min, M.arm_max, 2)
        if np.all(r >= M.ring_min):
            rows.append([f[0], r[0], a[0], f[1], r[1], a[1]])
    return np.array(rows)


def _section(part) -> np.ndarray:
    """The drawn mesh's vertices in the body frame, projected onto the cross-section (y, z)."""
    return np.asarray(part_mesh(part, sections=64).vertices)[:, 1:]


def _in_rect(points: np.ndarray, rects, k: int, row: int):
    """Coordinates of points along the rectangle's unit axes, from its centre."""
    c = np.array([rects.cy[k, row], rects.cz[k, row]])
    u = np.array([rects.uy[k, row], rects.uz[k, row]])
    v = np.array([rects.vy[k, row], rects.vz[k, row]])
    d = points - c
    return d @ u, d @ v


def _half(x, k: int, row: int) -> float:
    return float(np.asarray(x)[k, row]) if np.ndim(x) else float(x)


@pytest.mark.parametrize("seed", range(3))
def test_outlines_are_the_projected_parts(seed):
    q = _random_joints(20, seed)
    out = _Outlines(M, np.ascontiguousarray(q.T))
    for row, joints in enumerate(q):
        parts = {p.name: p for p in robot_parts(M, joints)}
        # body and rings: circles about the body axis
        for name, radius in [("body", M.body_radius)] + [
            (f"{s}_{e}_ring", M.ring_radius) for s in ("left", "right") for e in ("front", "rear")
        ]:
            r = np.hypot(*_section(parts[name]).T)
            assert r.max() == pytest.approx(radius, abs=1e-12), name
        # arms and tracks: the drawn parts fill exactly the checker's rectangles
        drawn = [(out.arms, k, [name]) for k, name in enumerate(ARMS)] + [
            (out.track, k, [f"{s}_track", f"{s}_track_front_roller", f"{s}_track_rear_roller"])
            for k, s in enumerate(("left", "right"))
        ]
        for rects, k, names in drawn:
            pts = np.concatenate([_section(parts[n]) for n in names])
            pu, pv = _in_rect(pts, rects, k, row)
            a, b = _half(rects.a, k, row), _half(rects.b, k, row)
            assert np.abs(pu).max() == pytest.approx(a, abs=1e-12), names[0]
            assert np.abs(pv).max() == pytest.approx(b, abs=1e-12), names[0]
            # every corner of the rectangle is a drawn vertex (no part smaller than checked)
            for su in (-1, 1):
                for sv in (-1, 1):
                    corner = np.hypot(pu - su * a, pv - sv * b).min()
                    assert corner == pytest.approx(0.0, abs=1e-12), (names[0], su, sv)
        # the running surface the contact is checked on is the drawn track's outer face
        for k, s in enumerate(("left", "right")):
            pts = _section(parts[f"{s}_track"])
            n = np.array([out.ny[k, row], out.nz[k, row]])
            m = np.array([out.mid_y[k, row], out.mid_z[k, row]])
            assert (pts @ n).max() == pytest.approx(m @ n, abs=1e-12)
        # centre of mass: the parts' masses at their centres
        mass = sum(p.mass for p in parts.values())
        com = sum(p.mass * p.transform[1:3, 3] for p in parts.values()) / mass
        assert mass == pytest.approx(M.total_mass, rel=1e-12)
        np.testing.assert_allclose(com, [out.com_y[row], out.com_z[row]], atol=1e-12)
