"""Where each of the four legs is during a run: one rotation per leg and sample.

A run's models move the legs in different ways (see ``docs/derivations.md``, "Trajectories,
3-D model and walking"); this module says, for every kind, how each design leg is placed,
so that every layer draws the same legs:

* ``constant`` (planar, :mod:`.dynamics`): the legs' assembly turns about the rolling axis;
  leg k's own motor angle α_k (relative to the shell) and the rolling angle φ give its
  tilt θ_k = α_k − φ, and the leg is the design pose turned about +y by ``θ_mc − θ_k``;
* ``circle`` (pendulum rig): the assembly is one rigid pendulum, so every leg has the rig's
  rotation ``R_s R_y(−α) R_x(λ) R_y(θ_mc)``;
* the cross rig (``square``, ``functions``, ``motors``, ``controlled``): leg k is turned by
  the motor on its side (:data:`CROSS_MOTOR_OF_LEG`): the design pose hung below the centre
  (``R_y(θ_mc)``), then turned about that motor's axis a_m by its angle θ_m towards
  ``e_m = a_m × ẑ`` (``R_{a_m}(−θ_m)``), which puts the rig's mass of motor m where the
  leg's share of the assembly's mass centre goes.

The rotations act on the design pose's joint positions relative to the shell centre
(shell frame, world axes); quaternions are (w, x, y, z).
"""

from __future__ import annotations

import numpy as np

from .design import LEG_NAMES, RollingDesign
from .mass import mass_properties
from .spatial import CROSS_AZIMUTHS, _quat_mats

__all__ = ["CROSS_MOTOR_OF_LEG", "axis_angle_quat", "leg_rotations", "quat_multiply", "rotate"]


def _motor_of(name: str) -> int:
    """The cross-rig motor on a leg's side: its axis points into the leg's quadrant."""
    sx = 1.0 if name.startswith("front") else -1.0
    sy = 1.0 if name.endswith("left") else -1.0
    for k, az in enumerate(CROSS_AZIMUTHS):
        if np.cos(az) * sx > 0 and np.sin(az) * sy > 0:
            return k
    raise ValueError(f"no cross-rig motor on the side of {name}")


#: For each design leg (``LEG_NAMES`` order: front-left, front-right, rear-left,
#: rear-right), the index of the cross-rig motor that turns it (motor 1 at 45°, front-left;
#: 2 at 135°, rear-left; 3 at 225°, rear-right; 4 at 315°, front-right).
CROSS_MOTOR_OF_LEG: tuple[int, ...] = tuple(_motor_of(name) for name in LEG_NAMES)


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a ⊗ b`` of quaternions (…, 4) (w, x, y, z), broadcast."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, float), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, float), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        -1,
    )


def axis_angle_quat(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Quaternions (…, 4) of right-handed turns by ``angle`` (…) about the unit ``axis`` (3,)."""
    half = 0.5 * np.asarray(angle, float)
    axis = np.asarray(axis, float)
    return np.concatenate([np.cos(half)[..., None], np.sin(half)[..., None] * axis], -1)


_Y = np.array([0.0, 1.0, 0.0])
_X = np.array([1.0, 0.0, 0.0])


def _rolling_angle(quat: np.ndarray) -> np.ndarray:
    """φ of a shell orientation that is a turn about +y (the planar runs)."""
    q = np.asarray(quat, float)
    return 2.0 * np.arctan2(q[:, 2], q[:, 0])


def leg_rotations(design: RollingDesign, traj) -> np.ndarray:
    """(n, 4, 4): per sample of the run ``traj`` (a :class:`.trajectories.Trajectory` of the
    closed ``design``) and per leg, the rotation (w, x, y, z) of that leg's design pose about
    the shell centre (the module docstring)."""
    theta_mc = mass_properties(design).theta_mc
    pose = axis_angle_quat(_Y, theta_mc)  # the design pose hung below the centre
    angles = np.atleast_2d(np.asarray(traj.motor_angles, float))
    n = len(traj.t)
    if traj.kind == "constant":
        tilt = angles - _rolling_angle(traj.quat)[None, :]  # (4, n): θ_k = α_k − φ
        per_leg = axis_angle_quat(_Y, theta_mc - tilt)  # (4, n, 4)
        return np.ascontiguousarray(np.swapaxes(per_leg, 0, 1))
    if traj.kind == "circle":
        alpha, lam = angles[0], angles[1]
        q = quat_multiply(np.asarray(traj.quat, float), axis_angle_quat(_Y, -alpha))
        q = quat_multiply(quat_multiply(q, axis_angle_quat(_X, lam)), pose)
        return np.repeat(q[:, None, :], 4, axis=1)
    out = np.empty((n, 4, 4))
    for leg, motor in enumerate(CROSS_MOTOR_OF_LEG):
        az = CROSS_AZIMUTHS[motor]
        axis = np.array([np.cos(az), np.sin(az), 0.0])
        out[:, leg] = quat_multiply(axis_angle_quat(axis, -angles[motor]), pose)
    return out


def rotate(quats: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (…, 3) turned by quaternions (…, 4) (broadcast)."""
    return np.einsum("...ij,...j->...i", _quat_mats(np.asarray(quats, float)), points)
