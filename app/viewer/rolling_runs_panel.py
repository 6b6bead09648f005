"""The rolling studio's runs and gaits for one session: request, compute, show, play back.

Runs and gaits happen on the session's own worker thread
(:class:`~app.viewer.run_worker.RunWorker`), outside the session lock, so editing and
scrubbing stay responsive; requests that arrive during a job are coalesced into one more job
with the latest inputs. The studio's :class:`~app.viewer.playback.Playback` plays whichever
result was loaded last (a run or a gait). A design edit leaves the result (it belongs to the
old design): :meth:`RunsPanel.leave_results`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from app.core.rolling.design import RollingDesign
from app.viewer import rolling_run as rr
from app.viewer.callbacks import named
from app.viewer.markdown import md_escape
from app.viewer.playback import Trajectory
from app.viewer.plots import PlotCursor, later_on
from app.viewer.rolling_gui import RUN_KINDS, tilt_degrees
from app.viewer.rolling_host import RollingHost
from app.viewer.rolling_setup_panel import SetupPanel
from app.viewer.run_download import RunDownloads, rolling_run_files
from app.viewer.run_worker import RunWorker

_ROUTINE_NOTES = ("STEP for smooth", "IF switches", "unbalanced trailing")


def _condensed(warnings: tuple[str, ...]) -> str:
    """The core's run warnings without the routine per-switch notes (counted instead)."""
    routine = [w for w in warnings if any(k in w for k in _ROUTINE_NOTES)]
    rest = list(dict.fromkeys(w for w in warnings if w not in routine))
    text = "; ".join(rest)
    if routine:
        text += (
            f" ({len(routine)} notes on the IF switches and parentheses of the motor functions.)"
        )
    return text


def _nlerp(q0: np.ndarray, q1: np.ndarray, s: float) -> np.ndarray:
    if float(np.dot(q0, q1)) < 0:
        q1 = -q1
    q = (1 - s) * q0 + s * q1
    return q / np.linalg.norm(q)


def _bracket(ts: np.ndarray, t: float) -> tuple[int, int, float]:
    """The samples around ``t`` and the fraction between them."""
    n = len(ts)
    if n == 1 or t <= ts[0]:
        return 0, 0, 0.0
    if t >= ts[-1]:
        return n - 1, n - 1, 0.0
    j = int(np.searchsorted(ts, t))
    i = j - 1
    s = float((t - ts[i]) / (ts[j] - ts[i])) if ts[j] > ts[i] else 0.0
    return i, j, s


class RunsPanel:
    """The *Runs* and *Walk* tabs' results: worker, messages, plots, playback frames."""

    def __init__(self, host: RollingHost, setup: SetupPanel, camera_offset: np.ndarray) -> None:
        self.host = host
        self.setup = setup
        self.camera_offset = camera_offset
        self.run_result: rr.RunResult | None = None
        self.walk_result: rr.WalkResult | None = None
        self.loaded: str | None = None  # "run" | "walk": what the playback plays
        # kind → the request of the result of that kind (what a reload runs again)
        self.requests: dict[str, Any] = {}
        session = host.session
        self.cursor = PlotCursor(later_on(session))  # the loaded result's plots' "now" mark
        self.downloads = RunDownloads(session, lambda: session.design.name)  # last run's files
        self.worker = RunWorker(
            session,
            name=f"studio-rolling-{session.client_id}",
            kinds=("run", "walk"),
            read=lambda _kind, request: (request, host.rolling.model_copy(deep=True)),
            work=self._do_job,
            on_busy=self._set_busy,
        )

    def wire(self, guard: Callable[[Any], Any]) -> None:
        g = self.host.gui
        g.run.on_click(guard(named("starting a run", lambda _e: self.request_run())))
        g.walk.on_click(guard(named("starting a gait", lambda _e: self.request_walk())))
        g.show_path.on_update(guard(named("showing the path", self._on_show_path)))
        self.downloads.wire(g.run_downloads)

    # -- requests ------------------------------------------------------------------------

    def _run_request(self) -> rr.RunRequest | None:
        g = self.host.gui
        kind = RUN_KINDS[g.run_kind.value]
        if kind == rr.KIND_FUNCTIONS:
            bad = [i for i in range(4) if not self.setup.check_function(i)]
            if bad:
                g.set_run_message(
                    "⚠ fix motor " + ", ".join(str(i + 1) for i in bad) + " first (see above)."
                )
                return None
        # the widgets (what the user sees; a refused value was put back to the stored one)
        return rr.RunRequest(
            kind=kind,
            t_end=float(g.t_end.value),
            dt=float(g.dt.value),
            omega=float(g.motor_speed.value),
            lam=math.radians(tilt_degrees(g.tilt.value)),
            drive=float(g.drive.value),
            functions=tuple(self.setup.texts),
            T_c=float(g.run_T_c.value),
            gamma_v=float(g.run_gamma_v.value),
        )

    def request_run(self) -> None:
        req = self._run_request()
        if req is not None:
            self.worker.submit("run", req)
            self.host.gui.set_run_message("Running…")

    def request_walk(self) -> None:
        g = self.host.gui
        req = rr.WalkRequest(
            state=g.walk_state.value,
            stride=float(g.stride.value) / 1e3,
            step_height=float(g.step_height.value) / 1e3,
            t_shift=float(g.t_shift.value),
            t_swing=float(g.t_swing.value),
            cycles=int(g.cycles.value),
        )
        self.worker.submit("walk", req)
        g.set_walk_message("Planning the gait…")

    # -- jobs (on the worker) ------------------------------------------------------------

    def _do_job(self, kind: str, job: tuple[Any, RollingDesign]) -> None:
        """On the worker, outside the session lock: the run or the gait, then show it."""
        session = self.host.session
        settings = session.settings
        req, design = job
        try:
            if kind == "run":
                out = rr.run(
                    design,
                    req,
                    timeout_s=settings.simulation_timeout_s,
                    max_samples=settings.max_samples,
                )
                self.requests["run"] = req
                session.call(self._show_run, out, design)
            else:
                out = rr.walk(design, req, max_samples=settings.max_samples)
                self.requests["walk"] = req
                session.call(self._show_walk, out, design)
        except rr.RunError as exc:
            session.call(self._show_job_error, kind, str(exc))
        except Exception as exc:
            session.report_error(f"the {kind} failed", exc)
            session.call(self._show_job_error, kind, f"the {kind} failed: {exc}")

    def _set_busy(self, busy: bool) -> None:
        self.host.gui.run.disabled = busy
        self.host.gui.walk.disabled = busy

    def _show_job_error(self, kind: str, message: str) -> None:
        text = "⚠ " + md_escape(message)
        if kind == "run":
            self.host.gui.set_run_message(text)
        else:
            self.host.gui.set_walk_message(text)

    def _stale(self, design: RollingDesign) -> bool:
        """The robot changed since the job started (a set-up edit does not count)."""
        return not design.same_robot(self.host.rolling)

    # -- results -------------------------------------------------------------------------

    def _show_run(self, r: rr.RunResult, design: RollingDesign) -> None:
        g = self.host.gui
        if self._stale(design):
            g.set_run_message("The design changed during the run: run again.")
            return
        self.run_result = r
        level = ""
        if self.host.rolling.setup.analysis.gamma != 0:  # the core's runs have no incline
            level = "Runs are on level ground (the incline is the Rolling tab's analysis). "
        g.set_run_message(
            f"<small>{len(r.t)} samples in {r.elapsed_s * 1e3:.0f} ms. {level}"
            + md_escape(_condensed(r.warnings))
            + "</small>"
        )
        g.show_run(r)
        traj = r.trajectory
        self.downloads.offer(None if traj is None else lambda: rolling_run_files(traj))
        dt = float(r.t[1] - r.t[0]) if len(r.t) > 1 else 0.01
        g.run_playback.set_range(r.t_end, dt)
        if r.t_end >= 40:  # long runs: start faster
            g.run_playback.speed.value = "8×"
        self.load("run")
        self.host.reset_camera()  # the robot at its start, framed; the camera follows it

    def show_result(self, r: rr.RunResult, design: RollingDesign) -> None:
        """Show and load a run computed elsewhere (the Control tab's closed loop)."""
        self.requests.pop("run", None)  # not the Runs tab's request
        self._show_run(r, design)

    def show_walk_result(self, w: rr.WalkResult, design: RollingDesign) -> None:
        """Show and load a gait computed before (a reload's, kept by the view state)."""
        self._show_walk(w, design)

    def _show_walk(self, w: rr.WalkResult, design: RollingDesign) -> None:
        g = self.host.gui
        if self._stale(design):
            g.set_walk_message("The design changed while planning: walk again.")
            return
        self.walk_result = w
        g.set_walk_message(f"<small>Planned in {w.elapsed_s * 1e3:.0f} ms.</small>")
        g.show_walk(w)
        dt = float(w.t[1] - w.t[0]) if len(w.t) > 1 else 0.01
        g.walk_playback.set_range(w.t_end, dt)
        self.load("walk")
        self.host.reset_camera()

    def load(self, kind: str) -> None:
        """Make the playback play the run or the gait (paused at its start)."""
        result = self.run_result if kind == "run" else self.walk_result
        if result is None:
            return
        host = self.host
        self.loaded = kind
        host.scene.clear_path()
        if kind == "run":
            host.shell_flag.clear(host.scene)  # closed: every link inside the shell
            host.scene.enter_run(result.joints)
            host.scene.set_walk_visible(False)
            host.scene.show_run_path(result.x, result.y)
            host.scene.set_path_visible(host.gui.show_path.value)
            traj = Trajectory(
                t=result.t, x=result.x, y=result.y, z=0 * result.t, beta=result.heading
            )
            controls = host.gui.run_playback
        else:
            b = result.body
            traj = Trajectory(t=result.t, x=b[:, 0], y=b[:, 1], z=b[:, 2], beta=0 * result.t)
            controls = host.gui.walk_playback
        plots = host.gui.run_plots if kind == "run" else host.gui.walk_plots
        self.cursor.attach(list(plots.values()))
        host.playback.set_speed(controls.speed_factor)
        host.playback.set_loop(controls.loop.value)
        host.playback.load(traj)

    def leave_results(self) -> None:
        """A design change: the results belong to the old design."""
        host = self.host
        host.playback.pause()
        host.playback.load(None)
        self.loaded = None
        self.cursor.detach()
        self.downloads.offer(None)
        g = host.gui
        had = self.run_result is not None or self.walk_result is not None
        self.forget()
        g.run_playback.folder.visible = False
        g.walk_playback.folder.visible = False
        if had:
            g.set_run_message("The design changed: run again to see it move.")
            g.set_walk_message("The design changed: walk again.")
            g.run_results.visible = False
            g.walk_results.visible = False
        if host.scene is not None:
            host.scene.clear_path()
            host.scene.set_walk_visible(False)
            host.scene.mode = "design"

    def forget(self) -> None:
        self.run_result = None
        self.walk_result = None

    # -- playback frames -----------------------------------------------------------------

    def show_time(self, t: float) -> None:
        host = self.host
        if host.scene is None:
            return
        if self.loaded == "run" and self.run_result is not None:
            self._show_run_frame(self.run_result, t)
            controls = host.gui.run_playback
        elif self.loaded == "walk" and self.walk_result is not None:
            self._show_walk_frame(self.walk_result, t)
            controls = host.gui.walk_playback
        else:
            return
        host.follow_camera()
        controls.show_time(t)
        self.cursor.show(t)

    def _show_run_frame(self, r: rr.RunResult, t: float) -> None:
        i, j, s = _bracket(r.t, t)

        def lerp(a: np.ndarray) -> np.ndarray:
            return (1 - s) * a[i] + s * a[j]

        scene = self.host.scene
        scene.set_run_pose(
            float(lerp(r.x)),
            float(lerp(r.y)),
            _nlerp(r.shell_wxyz[i], r.shell_wxyz[j], s),
            np.stack([_nlerp(a, b, s) for a, b in zip(r.leg_wxyz[i], r.leg_wxyz[j], strict=True)]),
            lerp(r.com),
            None if r.arms is None else lerp(r.arms),
        )
        if self.host.gui.show_path.value:
            scene.set_trace(j)

    def _show_walk_frame(self, w: rr.WalkResult, t: float) -> None:
        i, j, s = _bracket(w.t, t)

        def lerp(a: np.ndarray) -> np.ndarray:
            return (1 - s) * a[i] + s * a[j]

        k = i if s < 0.5 else j
        scene = self.host.scene
        body, hips, knees, feet = lerp(w.body), lerp(w.hips), lerp(w.knees), lerp(w.feet)
        scene.set_walk_pose(body, hips, knees, feet, lerp(w.cm), w.polygons[k], w.open_angle)
        joints = np.stack([hips - body, knees - body, feet - body], axis=1)
        self.host.shell_flag.show_gait_frame(self.host.rolling, scene, joints, w.open_angle, t)
        scene.cm_label.text = f"CM (whole robot) · margin {w.margin[k] * 1e3:.1f} mm"
        self.host.gui.walk_margin_now.content = (
            f"At t = {t:.2f} s: margin **{w.margin[k] * 1e3:.1f} mm**, "
            f"{int(np.sum(w.stance[k]))} feet down."
        )

    # -- view ----------------------------------------------------------------------------

    def _on_show_path(self, event: Any) -> None:
        self.host.scene.set_path_visible(bool(event.target.value))
