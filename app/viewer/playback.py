"""Playback of a computed trajectory: a clock and a 20 Hz thread per session.

The clock knows nothing about robots: it owns a :class:`Trajectory` (samples the core
computed), a playback time, and calls ``on_frame(time)`` whenever the time changes (play,
pause at the end, seek). The session turns that into handle updates (pose of the robot,
position of the time slider).

Threading: the owner may pass its own lock (the session's ``RLock``). The thread then takes
it around every tick (advance the time and deliver the frame), so a tick can never interleave
with the owner's ``pause``/``seek`` made under that lock: after ``pause()`` returns, no frame
computed before it arrives late. ``on_frame`` is never called while the clock's own inner
lock is held; lock order is always owner's lock, then the clock's.

Clocks that move the same robot (the studio's run playback, the Fit tab's positioning
trajectory) share a :class:`ClockGroup`: the clock that takes the stage — plays, seeks or
loads a trajectory — pauses the one that moved the robot last and tells its owner
(``on_yield``), so two clocks never move one robot.
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

log = logging.getLogger(__name__)

RATE_HZ = 20.0


@dataclass(frozen=True)
class Pose:
    x: float
    y: float
    z: float
    beta: float


@dataclass(frozen=True)
class Trajectory:
    """Samples of C's position and heading, as computed by the core (SI units)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    beta: np.ndarray

    def __post_init__(self) -> None:
        n = len(self.t)
        if n == 0 or any(len(a) != n for a in (self.x, self.y, self.z, self.beta)):
            raise ValueError("a trajectory needs equally long, non-empty sample arrays")

    @property
    def t_end(self) -> float:
        return float(self.t[-1])

    def pose_at(self, t: float) -> Pose:
        """Pose at time ``t``, read off the samples (linear between them, clamped at the ends)."""
        if len(self.t) == 1:
            return Pose(float(self.x[0]), float(self.y[0]), float(self.z[0]), float(self.beta[0]))
        return Pose(
            float(np.interp(t, self.t, self.x)),
            float(np.interp(t, self.t, self.y)),
            float(np.interp(t, self.t, self.z)),
            float(np.interp(t, self.t, self.beta)),
        )


class ClockGroup:
    """Clocks that move one robot; the last to take the stage holds it (module docstring)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._holder: Playback | None = None

    @property
    def holder(self) -> Playback | None:
        return self._holder

    def take(self, clock: Playback) -> None:
        """``clock`` moves the robot from now on: the previous holder pauses and yields."""
        with self._lock:
            previous, self._holder = self._holder, clock
        if previous is not None and previous is not clock:
            previous.yield_stage()


class Playback:
    """Play / pause / seek over a trajectory; the thread is started on the first ``play``."""

    def __init__(
        self,
        on_frame: Callable[[float], None],
        *,
        on_stopped: Callable[[], None] | None = None,
        name: str = "playback",
        rate_hz: float = RATE_HZ,
        lock: Any = None,
        group: ClockGroup | None = None,
        on_yield: Callable[[], None] | None = None,
    ) -> None:
        self._on_frame = on_frame
        self._group = group
        self._on_yield = on_yield
        self._owner_lock = lock
        self._on_stopped = on_stopped
        self._name = name
        self._period = 1.0 / rate_hz
        self._lock = threading.Lock()
        self._trajectory: Trajectory | None = None
        self._time = 0.0
        self._playing = False
        self._speed = 1.0
        self._loop = False
        self._closed = threading.Event()
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None

    # -- state -------------------------------------------------------------------------

    @property
    def trajectory(self) -> Trajectory | None:
        return self._trajectory

    @property
    def time(self) -> float:
        return self._time

    @property
    def playing(self) -> bool:
        return self._playing

    @property
    def thread(self) -> threading.Thread | None:
        return self._thread

    def set_speed(self, speed: float) -> None:
        if not (np.isfinite(speed) and speed > 0):
            raise ValueError(f"playback speed must be > 0, got {speed}")
        self._speed = float(speed)

    def set_loop(self, loop: bool) -> None:
        self._loop = bool(loop)

    # -- commands ------------------------------------------------------------------------

    def load(self, trajectory: Trajectory | None) -> None:
        """Show a new trajectory from its start (paused)."""
        if trajectory is not None:
            self._take_stage()
        with self._lock:
            self._trajectory = trajectory
            self._time = 0.0
            self._playing = False
        if trajectory is not None:
            self._on_frame(0.0)

    def play(self) -> None:
        if self._closed.is_set() or self._trajectory is None:
            return
        self._take_stage()
        with self._lock:
            if self._closed.is_set() or self._trajectory is None:
                return
            if self._time >= self._trajectory.t_end:
                self._time = 0.0
            self._playing = True
            if self._thread is None:
                self._thread = threading.Thread(target=self._run, name=self._name, daemon=True)
                self._thread.start()
        self._wake.set()

    def pause(self) -> None:
        with self._lock:
            self._playing = False

    def seek(self, t: float) -> None:
        if self._trajectory is None:
            return
        self._take_stage()
        with self._lock:
            if self._trajectory is None:
                return
            self._time = float(np.clip(t, 0.0, self._trajectory.t_end))
            t = self._time
        self._on_frame(t)

    def yield_stage(self) -> None:
        """Another clock of the group moves the robot now: pause, and tell the owner."""
        self.pause()
        if self._on_yield is not None:
            self._on_yield()

    def _take_stage(self) -> None:
        if self._group is not None:
            self._group.take(self)

    def close(self, join_timeout: float | None = None) -> None:
        """Stop the thread (it exits within one period); optionally wait for it."""
        self._closed.set()
        self._wake.set()
        with self._lock:
            self._playing = False
            thread = self._thread
        if (
            join_timeout is not None
            and thread is not None
            and thread is not threading.current_thread()
        ):
            thread.join(join_timeout)

    # -- thread --------------------------------------------------------------------------

    def _run(self) -> None:
        last = time.monotonic()
        while not self._closed.is_set():
            if not self._playing:
                self._wake.wait(timeout=1.0)
                self._wake.clear()
                last = time.monotonic()
                continue
            self._closed.wait(self._period)
            with self._owner_lock if self._owner_lock is not None else contextlib.nullcontext():
                now = time.monotonic()
                with self._lock:
                    trajectory = self._trajectory
                    if not self._playing or trajectory is None or self._closed.is_set():
                        continue
                    t = self._time + (now - last) * self._speed
                    ended = False
                    if t >= trajectory.t_end:
                        if self._loop and trajectory.t_end > 0:
                            t = t % trajectory.t_end
                        else:
                            t = trajectory.t_end
                            self._playing = False
                            ended = True
                    self._time = t
                last = now
                try:
                    self._on_frame(t)
                    if ended and self._on_stopped is not None:
                        self._on_stopped()
                except Exception:
                    # The session's on_frame guards itself; this is the last line of defence
                    # so that a bug never kills the thread silently.
                    log.exception("playback frame failed")
                    with self._lock:
                        self._playing = False
