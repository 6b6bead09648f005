"""Wall contacts along a run: where every part of the robot is at each output sample.

The plane of the equations (sections 3–4) is the pipe's plane of motion: it contains the pipe
axis (the up-slope direction y at β = 0) and the line between the two tracks; x_C is C's
lateral displacement in it (towards track 1, the right track) and β the heading from the
axis, positive towards x (docs/derivations.md, "The plane of the equations in the pipe").
The robot starts in the fit check's pose (:func:`.fit.check_fit_batch`, the vectorized
kernel: the placement of the body in the cross-section and the verdict of the joints) and
moves rigidly in that plane: at a sample the body is turned by β about the plane's normal
(the pipe frame's z) through C and shifted by x_C across the axis.

Parts: the boxes and cylinders of :func:`.mechanism.robot_parts` (the geometry the viewer
draws and the exports write): a box by its 8 corners (the wall distance is convex, so a
corner is the farthest point), a cylinder by its two rims sampled at ``RIM_POINTS`` (the
inscribed polygon is at most ``ρ (1 − cos(π/n))``, 5 µm for a ring at n = 256, inside the
rim; samples are checked with n = 32 first and again with 256 where the least clearance is
between −EPS and that polygon's error, the only band where the coarse verdict can be wrong;
a sample clearly in contact keeps its coarse figure, at most 0.35 mm off; the rollers'
running half always at ROLLER_RIM_POINTS = 128, since the seat below depends on it).  A
track's outer half (running belt and the rollers below the track's centre) is its running
surface: it may be ``tol`` beyond the wall (the treads' compliance, as in the fit check);
every other point none.

Seating: a ``resting`` robot settles on its tracks at every sample — it is lifted along the
cross-section's up by the least amount that puts no running point below the wall (closed
form per point, the largest of them; for a round pipe ``−√(R² − Y²) − Z``).  A ``pressing``
robot is not moved: its tracks stay pressed on the walls, so a heading change pushes a track
end into the wall.  Clearance per fit part (:data:`.fit.PART_NAMES`, the rollers counted with
their track): the least over its points; a part touches the wall where it is below −EPS.

Cost: the points are placed once; per sample only the pose changes, and
:func:`.wall_sweep.sweep` evaluates at each sample only the points a bound keeps (those that
can be the seat's or their part's worst there) — the same values as evaluating them all; a
compiled loop (numba) when installed, else numpy.  A pose equal to the one before (a straight
run, a hold) is evaluated once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from pydantic import BaseModel, Field

from .fit import EPS, GAP_TOL, PART_NAMES, check_fit, check_fit_batch, resolve_mode, wall_code
from .mechanism import SIDES, Joints, Mechanism, link_transforms, robot_parts
from .pipes import WALLS, Pipe, point_clearance
from .wall_sweep import MovingPoints, point_yz, sweep, worst_points

__all__ = [
    "RIM_POINTS",
    "WallCheck",
    "WallContact",
    "part_points",
    "wall_check",
]

RIM_POINTS = 256
COARSE_RIM_POINTS = 32
ROLLER_RIM_POINTS = 128  # the rollers' running half: within 9 µm of a 30 mm roller
_CHUNK = 1024  # samples evaluated at once (memory ≈ chunk × points × 8 bytes × a few)


class WallContact(BaseModel):
    """A part starting to touch the wall (or to go beyond it) at an output sample."""

    time: float = Field(description="Time of the first sample of the contact (s).")
    index: int = Field(description="Index of that sample.")
    part: str = Field(description="Part name (fit check's names, e.g. `right_track`).")
    clearance: float = Field(description="Clearance of the part at that sample (m, < 0).")
    wall: str = Field(
        description="Wall it touches: lower, upper, left or right (empty: a self-collision)."
    )
    text: str = Field(description="What happened, in words.")


@dataclass(frozen=True)
class PartPoints:
    """Sample points of the parts in the body frame."""

    points: np.ndarray  # (P, 3)
    part: np.ndarray  # (P,) index into PART_NAMES
    running: np.ndarray  # (P,) bool: a track's outer half


def _fit_part(name: str) -> str:
    for side in SIDES:
        if name.startswith(f"{side}_track"):
            return f"{side}_track"
    return name


def part_points(mech: Mechanism, joints: Joints, rim_points: int = RIM_POINTS) -> PartPoints:
    """Corners of the boxes, rim samples of the cylinders (body frame, grouped by fit part
    in the order of ``PART_NAMES``), see the module docstring."""
    poses = link_transforms(mech, joints)
    phi = np.linspace(0.0, 2 * math.pi, rim_points, endpoint=False)
    step = max(1, ROLLER_RIM_POINTS // rim_points)
    fine_phi = np.linspace(0.0, 2 * math.pi, rim_points * step, endpoint=False)
    pts, owner, running = [], [], []
    for part in robot_parts(mech, joints):
        if part.shape == "box":
            half = np.asarray(part.size) / 2
            local = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)]) * half
        else:
            rad, height = part.size
            ring = np.stack([rad * np.cos(phi), rad * np.sin(phi)], -1)
            local = np.concatenate(
                [np.column_stack([ring, np.full(rim_points, z)]) for z in (-height / 2, height / 2)]
            )
        fit_name = _fit_part(part.name)
        is_track = fit_name.endswith("_track")
        if is_track and part.shape == "cylinder":  # a roller: the seat needs its belt exactly
            rad, height = part.size
            ring = np.stack([rad * np.cos(fine_phi), rad * np.sin(fine_phi)], -1)
            local = np.concatenate(
                [
                    np.column_stack([ring, np.full(len(fine_phi), z)])
                    for z in (-height / 2, height / 2)
                ]
            )
        body = local @ part.transform[:3, :3].T + part.transform[:3, 3]
        if is_track:
            T = poses[fit_name]
            in_track = (body - T[:3, 3]) @ T[:3, :3]
            centre = mech.track_height / 2 - mech.pivot_height  # track centre, outward −z
            outer = in_track[:, 2] <= centre + 1e-12
            if part.shape == "cylinder":  # the inner half as coarse as the other rims
                coarse = np.tile(np.arange(len(fine_phi)) % step == 0, 2)
                body, outer = body[outer | coarse], outer[outer | coarse]
            running.append(outer)
        else:
            running.append(np.zeros(len(body), dtype=bool))
        pts.append(body)
        owner.append(np.full(len(body), PART_NAMES.index(fit_name)))
    owner_a = np.concatenate(owner)
    order = np.argsort(owner_a, kind="stable")
    return PartPoints(np.concatenate(pts)[order], owner_a[order], np.concatenate(running)[order])


@dataclass(frozen=True)
class WallCheck:
    """Per-sample clearances of the run in the pipe (SI units)."""

    t: np.ndarray  # (n,)
    clearance: np.ndarray  # (n, len(PART_NAMES)) per fit part
    lift: np.ndarray  # (n,) seating lift along the section's up (0 when pressing)
    contacts: list[WallContact]
    mode: str
    fit_reasons: list[str]

    @property
    def min_clearance(self) -> np.ndarray:
        return self.clearance.min(axis=1)

    @property
    def first(self) -> WallContact | None:
        return self.contacts[0] if self.contacts else None


def _place(res: dict) -> tuple[np.ndarray, np.ndarray]:
    """Rotation (3×3) and translation of the body in the pipe frame (fit kernel's pose)."""
    y, z, roll = (float(v) for v in res["body_pose"][0])
    c, s = math.cos(roll), math.sin(roll)
    R = np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    return R, np.array([0.0, y, z])


def _walls(pipe: Pipe, Y: np.ndarray, Z: np.ndarray) -> np.ndarray:
    yz = np.stack([Y, Z], -1)
    if pipe.shape == "rectangular":
        yz = yz / np.array(pipe.half_extents)
    return wall_code(pipe, yz)


class _Placed:
    """The part points placed in the pipe at β = 0, x_C = 0, and their clearances when the
    robot is turned and shifted in its plane of motion (module docstring; evaluated by
    :func:`.wall_sweep.sweep`)."""

    def __init__(self, pp: PartPoints, R, C, pipe: Pipe, mode: str, tol: float) -> None:
        order = np.lexsort((pp.running, pp.part))  # by part, then allowance
        P = pp.points[order] @ R.T + C  # pipe frame
        d = P - C
        self.pipe, self.resting = pipe, mode == "resting"
        self.mp = MovingPoints(
            c_y=float(C[1]),
            dx=d[:, 0].copy(),
            dy=d[:, 1].copy(),
            z=P[:, 2].copy(),
            part=pp.part[order],
            allowance=np.where(pp.running[order], tol, 0.0),
            running=pp.running[order],
        )

    @staticmethod
    def sagitta(mech: Mechanism) -> float:
        """How far inside its rim the coarse polygon of the largest cylinder can lie."""
        rad = max(mech.ring_radius, mech.body_radius, mech.roller_radius)
        return rad * (1 - math.cos(math.pi / COARSE_RIM_POINTS))

    def clearances(self, lateral: np.ndarray, beta: np.ndarray):
        """Per-sample clearance of every fit part ``(n, parts)`` and the seating lift."""
        return sweep(self.mp, self.pipe, self.resting, lateral, beta)

    def walls_of(self, parts, lateral, beta, lift) -> list[str]:
        """Wall nearest to each part's worst point at its sample (one entry per sample;
        ``lift``: the seating lift there)."""
        mp, pipe = self.mp, self.pipe
        k = worst_points(mp, pipe, lateral, beta, lift, parts)
        if k is not None:
            Y, Z = point_yz(mp, k, lateral, beta, lift)
            return [WALLS[int(c)] for c in _walls(pipe, Y, Z)]
        walls = np.zeros(len(parts), dtype=np.intp)
        for j in np.unique(parts):
            rows, cols = np.flatnonzero(parts == j), np.flatnonzero(mp.part == j)
            Y, Z = point_yz(mp, cols, lateral[rows, None], beta[rows, None], lift[rows, None])
            cl = point_clearance(pipe, np.stack([Y, Z], -1)) + mp.allowance[cols]
            k = np.argmin(cl, axis=1)
            walls[rows] = _walls(pipe, Y[np.arange(len(rows)), k], Z[np.arange(len(rows)), k])
        return [WALLS[int(c)] for c in walls]


_FIRST_CHUNK = 256  # poses checked first when the run stops at its first contact


class _Fine:
    """The fine rims' points, placed when first needed."""

    def __init__(self, mech, joints, R, C, pipe, mode, tol) -> None:
        self._args = (mech, joints, R, C, pipe, mode, tol)
        self._placed: _Placed | None = None

    @property
    def placed(self) -> _Placed:
        if self._placed is None:
            mech, joints, R, C, pipe, mode, tol = self._args
            self._placed = _Placed(part_points(mech, joints, RIM_POINTS), R, C, pipe, mode, tol)
        return self._placed


@lru_cache(maxsize=16)
def _placed(mech: Mechanism, joints: Joints, pipe: Pipe, mode: str, tol: float):
    """The fit kernel's verdict of the joints and the coarse and fine points placed in the
    pipe (the same for every run of one configuration: kept for the next)."""
    res = check_fit_batch(mech, joints.as_array()[None], pipe, tol=tol, mode=mode)
    R, C = _place(res)
    coarse = _Placed(part_points(mech, joints, COARSE_RIM_POINTS), R, C, pipe, mode, tol)
    return res, coarse, _Fine(mech, joints, R, C, pipe, mode, tol)


def _pose_clearances(coarse: _Placed, fine: _Fine, mech: Mechanism, lateral, beta):
    """Clearances and lifts at the poses: the coarse rims first; where their verdict can be
    wrong, the fine ones.  The coarse rims lie up to ρ (1 − cos(π/n)) inside the true ones:
    a coarse clearance beyond that is clear, one below −EPS a contact for sure (its points
    are on the rims); the poses in between are checked again with the fine rims."""
    clearance, lift = coarse.clearances(lateral, beta)
    low = clearance.min(axis=1, initial=np.inf)
    near = np.flatnonzero((low < coarse.sagitta(mech) + EPS) & (low >= -EPS))
    if near.size:
        clearance[near], lift[near] = fine.placed.clearances(lateral[near], beta[near])
    return clearance, lift


def wall_check(
    mech: Mechanism,
    joints: Joints,
    pipe: Pipe,
    t,
    lateral,
    beta,
    *,
    mode: str | None = None,
    tol: float = GAP_TOL,
    until_first: bool = False,
) -> WallCheck:
    """Clearances of every part at every sample of a run (module docstring).

    ``lateral`` = x_C (m, towards the right track), ``beta`` = β (rad, 0 along the axis) per
    sample.  ``until_first``: the run stops at its first contact, so the samples are checked
    in growing chunks up to the first chunk with one (the arrays end there).  The joints' own
    verdict (self-collision, interference at β = 0) comes from the fit kernel: if they do not fit,
    the contact is at t = 0 with the fit check's reason."""
    m = resolve_mode(pipe, mode)
    t = np.asarray(t, dtype=float)
    lateral = np.asarray(lateral, dtype=float)
    beta = np.asarray(beta, dtype=float)
    res, coarse, fine = _placed(mech, joints, pipe, m, tol)
    # a pose equal to the one before (a straight run: all of them) is checked once
    new = np.r_[True, (lateral[1:] != lateral[:-1]) | (beta[1:] != beta[:-1])][: len(beta)]
    inverse = np.cumsum(new) - 1
    lat_u, beta_u = lateral[new], beta[new]
    if until_first:  # in growing chunks, up to the first with a contact
        parts, done, size = [], 0, _FIRST_CHUNK
        while done < len(beta_u):
            sl = slice(done, done + size)
            parts.append(_pose_clearances(coarse, fine, mech, lat_u[sl], beta_u[sl]))
            done, size = done + len(beta_u[sl]), 2 * size
            if parts[-1][0].min(initial=np.inf) < -EPS:
                break
        clearance = np.concatenate([c for c, _ in parts] or [np.zeros((0, len(PART_NAMES)))])
        lift = np.concatenate([li for _, li in parts] or [np.zeros(0)])
        keep = int(np.searchsorted(inverse, done))  # the samples of the poses checked
        t, lateral, beta, inverse = t[:keep], lateral[:keep], beta[:keep], inverse[:keep]
    else:
        clearance, lift = _pose_clearances(coarse, fine, mech, lat_u, beta_u)
    clearance, lift = clearance[inverse], lift[inverse]
    fit_reasons: list[str] = []
    self_cl = res["self_clearance"][0]
    if bool(res["interference"][0]) or float(self_cl.min()) < -EPS:
        fit_reasons = check_fit(mech, joints, pipe, tol=tol, mode=m).reasons
    contacts = _events(t, clearance, lift, lateral, beta, fit_reasons, fine)
    if fit_reasons and not (contacts and contacts[0].index == 0):
        pair = str(res["self_names"][int(np.argmin(self_cl))])
        contacts.insert(
            0,
            WallContact(
                time=float(t[0]),
                index=0,
                part=pair.split("/")[0],
                clearance=float(min(self_cl.min(), clearance[0].min())),
                wall="",
                text="at t = 0 s the configuration does not fit: " + "; ".join(fit_reasons),
            ),
        )
    return WallCheck(t, clearance, lift, contacts, m, fit_reasons)


def _label(name: str) -> str:
    return name.replace("_", " ")


def _drift_words(x: float, beta: float) -> str:
    words = [f"the heading has drifted {math.degrees(beta):.1f}°"]
    if abs(x) >= 5e-5:
        words.append(
            f"C is {abs(x) * 1e3:.1f} mm to the {'right' if x > 0 else 'left'} of the axis"
        )
    return " and ".join(words)


def _events(t, clearance, lift, lateral, beta, fit_reasons, fine: _Fine) -> list[WallContact]:
    touching = clearance < -EPS
    onset = touching & ~np.vstack([np.zeros((1, touching.shape[1]), bool), touching[:-1]])
    rows, cols = np.nonzero(onset)
    walls = fine.placed.walls_of(cols, lateral[rows], beta[rows], lift[rows]) if rows.size else []
    out = []
    for i, j, wall in zip(rows, cols, walls, strict=True):
        part, c = PART_NAMES[j], float(clearance[i, j])
        if i == 0 and fit_reasons:
            text = "at t = 0 s the configuration does not fit: " + "; ".join(fit_reasons)
        else:
            depth = f" ({-c * 1e3:.1f} mm beyond it)" if -c >= 5e-5 else ""
            text = (
                f"at t = {t[i]:.3g} s the {_label(part)} touches the {wall} wall{depth}: "
                + _drift_words(float(lateral[i]), float(beta[i]))
            )
        out.append(
            WallContact(
                time=float(t[i]), index=int(i), part=part, clearance=c, wall=wall, text=text
            )
        )
    out.sort(key=lambda e: (e.index, e.clearance))
    return out
