"""Mass properties of the rolling quadrupeds (paper section 2.2, eqs 20–32).

Shell frame: x forward, y rolling axis, z up (see :mod:`.design`).  The paper's Fig. 8
axes map as ``x' = x``, ``y' = −z`` (vertical, read as pointing down), ``z' = y``.

Paper quantities (the ``paper`` model):

* eq. 21 ``M_mc = Σ m_n`` (= 4 m_l for equal legs, eq. 20),
* eq. 26 leg mass centre (the printed ``¼ Σ`` is the mass-weighted mean for equal legs;
  the studio uses the mass-weighted mean, identical for equal masses),
* eq. 27 ``r_mc = √(x'² + y'² + z'²)`` — the 3-D distance from the centre,
* eq. 28 ``I_ball = 2/5 M_ball (R1⁵ − R2⁵)/(R1³ − R2³)`` (thick spherical shell),
* eq. 29/30 ``I_in = Σ m_n r_n²`` with the 3-D distances of the legs' mass centres,
* eq. 31 ``θ_mc = tan⁻¹(x'/y')``,
* eq. 32 ``I = I_ball + I_in``.

Studio quantities (the ``rigorous`` model): the distance of the mass centre from the
rolling axis ``r_axis = √(x² + z²)``, the tilt ``θ_mc = atan2(x, −z)`` (all quadrants) and
the legs' moment of inertia about the rolling axis through the centre,
``I_legs = Σ m (x² + z²) + Σ m_rod l²/12 (1 − u_y²)`` (point masses and slender rods).
For the CQR the shell is a thick hollow cylinder, ``I = ½ M (R1² + R2²)`` (no end caps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .design import RollingDesign

__all__ = [
    "LegElements",
    "MassProperties",
    "hemi_cylinder_mass_centre",
    "hemisphere_mass_centre",
    "hinge_transform",
    "inner_inertia_eq29",
    "leg_elements",
    "leg_mass_centres",
    "lid_opening",
    "mass_centre_eq26",
    "mass_properties",
    "r_mc_eq27",
    "shell_half_mass_centres",
    "shell_inertia",
    "shell_inertia_cylinder",
    "shell_inertia_eq28",
    "theta_mc",
    "theta_mc_eq31",
    "total_inertia_eq32",
]


# ------------------------------------------------------------------ shell
def shell_inertia_eq28(M_ball, R1, R2):
    """Moment of inertia of a thick spherical shell about a diameter, eq. 28.

    ``I_ball = 2/5 M_ball (R1⁵ − R2⁵)/(R1³ − R2³)`` (vectorized; ``R2 < R1``).
    """
    M_ball, R1, R2 = (np.asarray(a, dtype=float) for a in (M_ball, R1, R2))
    return 0.4 * M_ball * (R1**5 - R2**5) / (R1**3 - R2**3)


def shell_inertia_cylinder(M_ball, R1, R2):
    """Thick hollow cylinder about its axis: ``½ M (R1² + R2²)`` (the CQR's J_s, eq. 11)."""
    M_ball, R1, R2 = (np.asarray(a, dtype=float) for a in (M_ball, R1, R2))
    return 0.5 * M_ball * (R1**2 + R2**2)


def shell_inertia(design: RollingDesign) -> float:
    """Shell inertia about the rolling axis: eq. 28 (SQR) or the hollow cylinder (CQR)."""
    s = design.shell
    f = shell_inertia_eq28 if design.family == "sqr" else shell_inertia_cylinder
    return float(f(s.M_ball, s.R1, s.R2))


def hemisphere_mass_centre(R1, R2):
    """Distance of a thick hemispherical shell's mass centre from the flat face:
    ``3/8 (R1⁴ − R2⁴)/(R1³ − R2³)``."""
    R1, R2 = np.asarray(R1, dtype=float), np.asarray(R2, dtype=float)
    return 0.375 * (R1**4 - R2**4) / (R1**3 - R2**3)


def hemi_cylinder_mass_centre(R1, R2):
    """Distance of a thick hemi-cylindrical shell's mass centre from the flat face:
    ``4/(3π) (R1³ − R2³)/(R1² − R2²)``."""
    R1, R2 = np.asarray(R1, dtype=float), np.asarray(R2, dtype=float)
    return 4.0 / (3.0 * np.pi) * (R1**3 - R2**3) / (R1**2 - R2**2)


def lid_opening(design: RollingDesign) -> float:
    """The lid's opening δ_open: ``shell.open_angle`` in the open state, 0 closed."""
    return float(design.shell.open_angle) if design.state == "open" else 0.0


def hinge_transform(R1: float, angle: float) -> np.ndarray:
    """4×4 turn of the lid about the rear hinge line ``(−R1, ·, 0)`` by ``angle`` (front
    edge up): ``p ↦ h + R_y(−angle)(p − h)``, ``h = (−R1, 0, 0)``."""
    c, s = math.cos(angle), math.sin(angle)
    rot = np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
    h = np.array([-R1, 0.0, 0.0])
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = h - rot @ h
    return out


def shell_half_mass_centres(design: RollingDesign) -> np.ndarray:
    """(2, 3) mass centres of the lower half (frame) and the upper half (lid).

    The lid turns about the rear hinge line ``(−R1, ·, 0)`` by ``shell.open_angle`` in the
    open state (front edge up, :func:`hinge_transform`); closed, the two centres are
    symmetric about the centre.
    """
    s = design.shell
    f = hemisphere_mass_centre if design.family == "sqr" else hemi_cylinder_mass_centre
    d = float(f(s.R1, s.R2))
    turn = hinge_transform(s.R1, lid_opening(design))
    upper = turn[:3, :3] @ np.array([0.0, 0.0, d]) + turn[:3, 3]
    return np.stack([np.array([0.0, 0.0, -d]), upper])


# ------------------------------------------------------------------- legs
@dataclass(frozen=True)
class LegElements:
    """The mass elements of the legs: point masses and uniform rods (shell frame).

    ``point_mass (n,)``, ``point_pos (n, 3)``, ``point_leg (n,)`` leg index;
    ``rod_mass (k,)``, ``rod_a (k, 3)``, ``rod_b (k, 3)`` end points, ``rod_leg (k,)``.
    """

    point_mass: np.ndarray
    point_pos: np.ndarray
    point_leg: np.ndarray
    rod_mass: np.ndarray
    rod_a: np.ndarray
    rod_b: np.ndarray
    rod_leg: np.ndarray

    def mass_centres(self, n_legs: int = 4) -> tuple[np.ndarray, np.ndarray]:
        """Per-leg mass (n_legs,) and mass centre (n_legs, 3)."""
        m = np.zeros(n_legs)
        s = np.zeros((n_legs, 3))
        np.add.at(m, self.point_leg, self.point_mass)
        np.add.at(s, self.point_leg, self.point_mass[:, None] * self.point_pos)
        np.add.at(m, self.rod_leg, self.rod_mass)
        mid = 0.5 * (self.rod_a + self.rod_b)
        np.add.at(s, self.rod_leg, self.rod_mass[:, None] * mid)
        with np.errstate(invalid="ignore", divide="ignore"):
            c = np.where(m[:, None] > 0, s / np.where(m > 0, m, 1.0)[:, None], 0.0)
        return m, c

    def of_leg(self, leg: int) -> LegElements:
        """The point masses and rods of leg ``leg`` alone."""
        sel_p, sel_r = self.point_leg == leg, self.rod_leg == leg
        return LegElements(
            self.point_mass[sel_p],
            self.point_pos[sel_p],
            self.point_leg[sel_p],
            self.rod_mass[sel_r],
            self.rod_a[sel_r],
            self.rod_b[sel_r],
            self.rod_leg[sel_r],
        )

    def inertia_about_axis(self, axis=(0.0, 1.0, 0.0), point=(0.0, 0.0, 0.0)) -> float:
        """Moment of inertia about the line through *point* along *axis* (unit vector)."""
        u = np.asarray(axis, dtype=float)
        u = u / np.linalg.norm(u)
        p0 = np.asarray(point, dtype=float)

        def perp2(x):
            d = x - p0
            return np.einsum("...i,...i", d, d) - np.einsum("...i,i", d, u) ** 2

        total = float(np.sum(self.point_mass * perp2(self.point_pos)))
        if self.rod_mass.size:
            e = self.rod_b - self.rod_a
            length2 = np.einsum("ij,ij->i", e, e)
            along2 = np.einsum("ij,j->i", e, u) ** 2
            mid = 0.5 * (self.rod_a + self.rod_b)
            total += float(np.sum(self.rod_mass * (perp2(mid) + (length2 - along2) / 12.0)))
        return total


def leg_elements(design: RollingDesign) -> LegElements:
    """Mass elements of the legs in the design's state (rods for links, points otherwise).

    Joint-angle legs: link 1 (rod hip→knee, ``m1``), knee motor (point, ``m_knee``), link 2
    (rod knee→foot, ``m2``), end weight (point at the foot, ``m_end``).  Explicit
    ``leg_masses``: one point mass per leg.
    """
    if design.legs is None:
        pm = np.array([lm.mass for lm in design.leg_masses])
        pp = np.array([lm.position for lm in design.leg_masses], dtype=float)
        idx = np.arange(len(pm))
        empty = np.zeros((0, 3))
        return LegElements(pm, pp, idx, np.zeros(0), empty, empty, np.zeros(0, dtype=int))
    j = design.joint_positions()  # (4, 3, 3): hip, knee, foot
    legs = design.legs
    idx = np.arange(len(legs))
    point_mass = np.concatenate([[leg.m_knee for leg in legs], [leg.m_end for leg in legs]])
    point_pos = np.concatenate([j[:, 1], j[:, 2]])
    rod_mass = np.concatenate([[leg.m1 for leg in legs], [leg.m2 for leg in legs]])
    rod_a = np.concatenate([j[:, 0], j[:, 1]])
    rod_b = np.concatenate([j[:, 1], j[:, 2]])
    return LegElements(
        point_mass,
        point_pos,
        np.concatenate([idx, idx]),
        rod_mass,
        rod_a,
        rod_b,
        np.concatenate([idx, idx]),
    )


def leg_mass_centres(design: RollingDesign) -> tuple[np.ndarray, np.ndarray]:
    """Per-leg mass (4,) and mass centre (4, 3) — the paper's (x'_n, y'_n, z'_n), eq. 26."""
    return leg_elements(design).mass_centres(4)


# --------------------------------------------------------------- formulas
def mass_centre_eq26(masses, positions):
    """Mass centre of the legs, eq. 26 (vectorized over leading axes of *positions*).

    The paper prints ``x'_mc = ¼ Σ x'_n`` for four equal legs (eq. 20); for unequal masses
    the mass-weighted mean ``Σ m_n p_n / Σ m_n`` is used (identical for equal masses).
    ``positions (…, n, 3)``, ``masses (…, n)``.
    """
    m = np.asarray(masses, dtype=float)
    p = np.asarray(positions, dtype=float)
    return np.einsum("...n,...ni->...i", m, p) / np.sum(m, axis=-1)[..., None]


def r_mc_eq27(mc):
    """Distance of the mass centre from the geometric centre, eq. 27 (3-D norm)."""
    return np.linalg.norm(np.asarray(mc, dtype=float), axis=-1)


def theta_mc_eq31(x_p, y_p):
    """Tilt of the mass centre as printed, eq. 31: ``θ_mc = tan⁻¹(x'/y')``.

    Paper axes (Fig. 8): ``x'`` forward, ``y'`` vertical — read as pointing down, so in the
    shell frame ``y' = −z``.  ``tan⁻¹`` has range (−90°, 90°): for a mass centre above the
    centre (``y' < 0``) the printed formula returns the wrong quadrant; for ``y' = 0`` the
    limit ``±90°`` is returned.
    """
    x_p, y_p = np.asarray(x_p, dtype=float), np.asarray(y_p, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.arctan(x_p / y_p)
    return np.where(y_p == 0, np.sign(x_p) * np.pi / 2, out)


def theta_mc(mc):
    """Tilt of the mass centre from the downward vertical towards +x (all quadrants):
    ``atan2(x, −z)`` — equal to eq. 31 (with ``y' = −z``) when the mass centre is below
    the centre."""
    mc = np.asarray(mc, dtype=float)
    return np.arctan2(mc[..., 0], -mc[..., 2])


def inner_inertia_eq29(masses, positions):
    """Equivalent inertia of the legs, eqs 29–30: ``I_in = Σ m_n r_n²``, r_n the 3-D
    distance of leg n's mass centre from the centre (the paper writes ``m_1 Σ r_n²`` for
    equal legs)."""
    m = np.asarray(masses, dtype=float)
    p = np.asarray(positions, dtype=float)
    return np.einsum("...n,...n", m, np.einsum("...i,...i", p, p))


def total_inertia_eq32(I_ball, I_in):
    """Total inertia of the robot, eq. 32: ``I = I_ball + I_in``."""
    return np.asarray(I_ball, dtype=float) + np.asarray(I_in, dtype=float)


# ------------------------------------------------------------- summary
@dataclass(frozen=True)
class MassProperties:
    """Mass properties of a design (SI).

    Paper: ``I_ball`` (eq. 28 / cylinder), ``M_mc`` (eq. 21), ``mc`` (eq. 26), ``r_mc``
    (eq. 27, 3-D), ``theta_mc_eq31`` (eq. 31 as printed), ``I_in`` (eq. 29),
    ``I_eq32`` (eq. 32).  Studio: ``r_axis`` (distance from the rolling axis),
    ``theta_mc`` (atan2, from the downward vertical towards +x), ``I_legs_axis`` (legs'
    inertia about the rolling axis through the centre, rods and points).
    """

    family: str
    R1: float
    R2: float
    M_ball: float
    I_ball: float
    leg_mass: np.ndarray
    leg_positions: np.ndarray
    M_mc: float
    mc: np.ndarray
    r_mc: float
    r_axis: float
    theta_mc: float
    theta_mc_eq31: float
    I_in: float
    I_eq32: float
    I_legs_axis: float


def mass_properties(design: RollingDesign) -> MassProperties:
    """All mass properties of *design* in its state (eqs 21, 26–32 and the studio's)."""
    el = leg_elements(design)
    m, c = el.mass_centres(4)
    M_mc = float(m.sum())
    mc = mass_centre_eq26(m, c)
    I_ball = shell_inertia(design)
    I_in = float(inner_inertia_eq29(m, c))
    return MassProperties(
        family=design.family,
        R1=design.shell.R1,
        R2=design.shell.R2,
        M_ball=design.shell.M_ball,
        I_ball=I_ball,
        leg_mass=m,
        leg_positions=c,
        M_mc=M_mc,
        mc=mc,
        r_mc=float(r_mc_eq27(mc)),
        r_axis=float(np.hypot(mc[0], mc[2])),
        theta_mc=float(theta_mc(mc)),
        theta_mc_eq31=float(theta_mc_eq31(mc[0], -mc[2])),
        I_in=I_in,
        I_eq32=float(total_inertia_eq32(I_ball, I_in)),
        I_legs_axis=el.inertia_about_axis(),
    )
