"""Target paths of the SQR's path follower and the measures of how well a run follows them.

A path is a reference point moving in the plane: for ``schedule`` its velocity is
``R1·rate(t)·(cos h(t), sin h(t))`` with the heading ``h`` and the rolling rate given as motion
functions of time (the paper's square: four 19 s sides, :data:`~.sqr_setup.SQUARE_HEADING`),
integrated by the midpoint rule on a fine grid (a switch on a grid point is then exact); for
``circle`` it is the closed form ``R (sin(v t/R), 1 − cos(v t/R))``, ``v = R1·rate``.

Measures (``docs/control_sqr.md``): the distance of the robot's centre from the target path
(its maximum and RMS: the *path error*), the largest distance in the window after each corner
(the *corner overshoot*), and the *time to complete*: a schedule is complete when the robot
reaches the path's end point within ``tol`` (1 % of the longest side) and stays there; a
circle when the robot has gone once round the circle's centre (None: not within the run,
or the schedule goes on past its end).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from app.core.errors import FieldError
from app.core.motion import MotionEvaluationError, MotionFunction, compile_expression

from .sqr_setup import SqrController

__all__ = ["PathMetrics", "Reference", "path_metrics", "reference"]

#: Step of the grid on which a schedule is integrated (s); a finer one for short periods.
REFERENCE_STEP = 1e-3
#: Longest window after a corner in which the corner overshoot is measured (s).
CORNER_WINDOW = 10.0
#: Completion tolerance as a fraction of the path's longest side.
COMPLETE_FRACTION = 0.01


@dataclass(frozen=True)
class Reference:
    """The reference point on a fine grid ``t`` (s): position ``x, y`` (m), heading (rad) and
    speed (m/s) of the interval that starts at each grid point; ``corners`` the times at
    which heading or rate jump; ``end`` the time after which the point stays (None: it
    moves to the end of the run); ``side`` the longest distance travelled between corners."""

    kind: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    speed: np.ndarray
    corners: tuple[float, ...]
    end: float | None
    side: float
    radius: float | None = None
    centre: tuple[float, float] | None = None
    warnings: list[str] = field(default_factory=list)

    def at(self, t: Any) -> tuple[np.ndarray, np.ndarray]:
        """Position at times ``t`` (linear between grid points: exact for straight runs)."""
        return np.interp(t, self.t, self.x), np.interp(t, self.t, self.y)

    def distance(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Distance of points from the target path (the whole path, not the moving point)."""
        x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
        if self.kind == "circle":
            return np.abs(np.hypot(x - self.centre[0], y - self.centre[1]) - self.radius)
        px, py = _polyline(self)
        out = np.full(x.shape, np.inf)
        for lo in range(0, px.size - 1, 256):  # chunks of segments bound the memory
            ax, ay = px[lo : lo + 256][:, None], py[lo : lo + 256][:, None]
            bx, by = px[lo + 1 : lo + 257][:, None], py[lo + 1 : lo + 257][:, None]
            n = min(ax.shape[0], bx.shape[0])
            ax, ay, bx, by = ax[:n], ay[:n], bx[:n], by[:n]
            dx, dy = bx - ax, by - ay
            ll = dx * dx + dy * dy
            s = np.clip(((x - ax) * dx + (y - ay) * dy) / np.where(ll > 0, ll, 1.0), 0.0, 1.0)
            d = np.hypot(x - ax - s * dx, y - ay - s * dy)
            out = np.minimum(out, d.min(axis=0))
        return out


def _polyline(ref: Reference, most: int = 4000) -> tuple[np.ndarray, np.ndarray]:
    """The path as a polyline: the corners of a piecewise-straight path, else resampled."""
    dx, dy = np.diff(ref.x), np.diff(ref.y)
    moving = np.hypot(dx, dy) > 0
    if not moving.any():
        return ref.x[:1].copy(), ref.y[:1].copy()
    h = np.arctan2(dy[moving], dx[moving])
    idx = np.flatnonzero(moving)
    turn = np.abs(np.angle(np.exp(1j * np.diff(h)))) > 1e-9
    keep = np.concatenate([[idx[0]], idx[1:][turn], [idx[-1] + 1]])
    if keep.size > most:
        keep = np.unique(np.linspace(idx[0], idx[-1] + 1, most).astype(int))
    return ref.x[keep], ref.y[keep]


def _values(f: MotionFunction, t: np.ndarray, name: str) -> np.ndarray:
    try:
        v = np.asarray(f(t), dtype=float)
    except MotionEvaluationError as exc:
        raise FieldError(("controller", name), f"{name}: {exc}", "motion_domain") from None
    v = np.broadcast_to(v, t.shape)
    if not np.isfinite(v).all():
        raise FieldError(("controller", name), f"{name}: value is not finite", "motion_domain")
    return v


def reference(ctrl: SqrController, R1: float, t_end: float) -> Reference:
    """The target path of ``ctrl`` for a shell of radius ``R1`` over ``[0, t_end]``."""
    step = min(REFERENCE_STEP, ctrl.period / 4)
    n = max(int(math.ceil(t_end / step)), 1)
    t = np.linspace(0.0, t_end, n + 1)
    if ctrl.path == "circle":
        R, v = ctrl.radius, R1 * ctrl.circle_rate
        a = v * t / R
        return Reference(
            kind="circle",
            t=t,
            x=R * np.sin(a),
            y=R * (1.0 - np.cos(a)),
            heading=a,
            speed=np.full(t.shape, v),
            corners=(),
            end=None,
            side=2 * math.pi * R,
            radius=R,
            centre=(0.0, R),
        )
    fh, fr = compile_expression(ctrl.heading), compile_expression(ctrl.rate)
    mid = 0.5 * (t[1:] + t[:-1])
    h = _values(fh, mid, "heading")
    speed = R1 * _values(fr, mid, "rate")
    d = t[1:] - t[:-1]
    x = np.concatenate([[0.0], np.cumsum(speed * np.cos(h) * d)])
    y = np.concatenate([[0.0], np.cumsum(speed * np.sin(h) * d)])
    corners = _corners(fh, fr, t_end)
    moving = np.flatnonzero(speed != 0)
    end = None if moving.size == 0 or moving[-1] == mid.size - 1 else float(t[moving[-1] + 1])
    if moving.size == 0:
        end = 0.0
    marks = [0.0, *corners, t_end]
    s = np.concatenate([[0.0], np.cumsum(np.abs(speed) * d)])
    at = np.interp(marks, t, s)
    side = float(np.max(np.diff(at)))
    return Reference(
        kind="schedule",
        t=t,
        x=x,
        y=y,
        heading=np.concatenate([h, h[-1:]]),
        speed=np.concatenate([speed, speed[-1:]]),
        corners=tuple(corners),
        end=end,
        side=side,
        warnings=[f"heading: {w}" for w in fh.warnings] + [f"rate: {w}" for w in fr.warnings],
    )


def _corners(fh: MotionFunction, fr: MotionFunction, t_end: float) -> list[float]:
    """Times in (0, t_end) at which the heading or the rate jumps."""
    eps = 1e-7
    out: set[float] = set()
    for f in (fh, fr):
        for c in f.discontinuities(0.0, t_end):
            c = float(c)
            if not eps < c < t_end - eps:
                continue
            for g in (fh, fr):
                lo, hi = np.asarray(g(np.array([c - eps, c + eps])), dtype=float).ravel()
                if abs(hi - lo) > 1e-9:
                    out.add(round(c, 9))
    return sorted(out)


@dataclass(frozen=True)
class PathMetrics:
    """How a run follows its path (m, s): ``path_error_max``/``path_error_rms`` distance
    from the target path, ``corner_errors`` the largest distance after each corner and
    ``corner_overshoot`` their maximum, ``time_to_complete`` (None: not completed within the
    run), ``tol`` the completion tolerance, ``end_error`` the final distance from the
    path's end point (schedule) or from the moving reference point (circle), and
    ``peak_torque`` the largest motor torque the run needed (N·m; None: not given)."""

    path_error_max: float
    path_error_rms: float
    corner_errors: tuple[float, ...]
    corner_overshoot: float
    time_to_complete: float | None
    tol: float
    end_error: float
    peak_torque: float | None = None

    def as_dict(self) -> dict[str, Any]:
        return {
            "path_error_max": self.path_error_max,
            "path_error_rms": self.path_error_rms,
            "corner_errors": list(self.corner_errors),
            "corner_overshoot": self.corner_overshoot,
            "time_to_complete": self.time_to_complete,
            "tol": self.tol,
            "end_error": self.end_error,
            "peak_torque": self.peak_torque,
        }


def path_metrics(
    ref: Reference,
    t: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    torques: np.ndarray | None = None,
) -> PathMetrics:
    """The measures of the module docstring for a run sampled at ``t`` (``torques``: the
    motors' torques over the run, for ``peak_torque``)."""
    t, x, y = (np.asarray(a, dtype=float) for a in (t, x, y))
    dist = ref.distance(x, y)
    corners = list(ref.corners)
    errs = []
    for i, c in enumerate(corners):
        nxt = corners[i + 1] if i + 1 < len(corners) else math.inf
        w = min(CORNER_WINDOW, 0.5 * (nxt - c)) if math.isfinite(nxt) else CORNER_WINDOW
        sel = (t >= c) & (t <= c + w)
        if sel.any():
            errs.append(float(dist[sel].max()))
    tol = COMPLETE_FRACTION * ref.side
    if ref.kind == "circle":
        cx, cy = ref.centre
        turned = np.unwrap(np.arctan2(y - cy, x - cx)) - math.atan2(y[0] - cy, x[0] - cx)
        done = np.flatnonzero(turned >= 2 * math.pi)
        complete = float(t[done[0]]) if done.size else None
        rx, ry = ref.at(t[-1])
        end_error = float(math.hypot(x[-1] - rx, y[-1] - ry))
    else:
        ex, ey = ref.at(ref.end if ref.end is not None else t[-1])
        far = np.hypot(x - ex, y - ey) > tol
        if ref.end is None or far[-1]:  # the path goes on past the run, or not reached
            complete = None
        else:
            last_far = np.flatnonzero(far)
            complete = float(t[last_far[-1] + 1]) if last_far.size else float(t[0])
        end_error = float(math.hypot(x[-1] - ex, y[-1] - ey))
    return PathMetrics(
        path_error_max=float(dist.max()),
        path_error_rms=float(np.sqrt(np.mean(dist**2))),
        corner_errors=tuple(errs),
        corner_overshoot=max(errs) if errs else 0.0,
        time_to_complete=complete,
        tol=tol,
        end_error=end_error,
        peak_torque=None if torques is None else float(np.max(np.abs(torques))),
    )
