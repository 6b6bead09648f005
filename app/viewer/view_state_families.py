"""What each family's studio puts in its view state and how it takes it back.

The keeper (:mod:`app.viewer.view_state_keeper`) does the storing, the timing and the camera;
these two classes know the studios: :class:`TrackedViewState` (the Fit tab's colour mode, the
run in the pipe and its playback time) and :class:`RollingViewState` (the run or the gait
the playback plays, with the request that made it). Called on the session lock.
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from app.viewer import rolling_run as rr
from app.viewer.tracked_fit_gui import COLOUR_MODES
from app.viewer.view_state import ResultView


class TrackedViewState:
    """The tracked studio's part: colour mode and the run (the design's own set-up)."""

    def colour_mode(self, studio: Any) -> str | None:
        return studio.fitting.gui.colour_mode()

    def set_colour_mode(self, studio: Any, mode: str | None) -> None:
        """Show ``mode`` (one of the Fit tab's) as if the user had picked it."""
        g = studio.fitting.gui
        if mode not in COLOUR_MODES or mode == g.colour_mode():
            return
        g.colour_by.value = mode  # a value set from Python fires no guarded callback
        g.show_legend(mode)
        studio.fitting.recolour()

    def result(self, studio: Any) -> ResultView | None:
        if studio.trajectory is None or studio.playback.trajectory is None:
            return None
        return ResultView(kind="run", time=min(float(studio.playback.time), 3600.0))

    def rerun(self, studio: Any, result: ResultView) -> bool:
        """Ask for the run again (the stored design's simulation set-up): whether asked."""
        if result.kind != "run":
            return False
        studio.request_run()
        return True

    def shows(self, studio: Any, result: ResultView) -> bool:
        return studio.trajectory is not None and studio.playback.trajectory is not None


class RollingViewState:
    """The rolling studio's part: the run or gait loaded in the playback, and its request
    (the set-up may have been edited since: a set-up edit leaves the results alone)."""

    REQUESTS = {"run": rr.RunRequest, "walk": rr.WalkRequest}

    def colour_mode(self, studio: Any) -> str | None:
        return None

    def set_colour_mode(self, studio: Any, mode: str | None) -> None:
        return None

    def result(self, studio: Any) -> ResultView | None:
        kind = studio.runs.loaded
        request = getattr(studio.runs, "requests", {}).get(kind)
        if kind not in self.REQUESTS or request is None or studio.playback.trajectory is None:
            return None
        return ResultView(
            kind=kind,
            time=min(float(studio.playback.time), 3600.0),
            request=request.model_dump(mode="json"),
        )

    def rerun(self, studio: Any, result: ResultView) -> bool:
        """Ask for the stored run or gait again (validated by the core's request model):
        whether asked."""
        try:
            request = self.REQUESTS[result.kind].model_validate(result.request or {})
        except ValidationError:
            return False
        studio.runs.worker.submit(result.kind, request)
        if result.kind == "run":
            studio.gui.set_run_message("Running…")
        else:
            studio.gui.set_walk_message("Planning the gait…")
        return True

    def shows(self, studio: Any, result: ResultView) -> bool:
        return studio.runs.loaded == result.kind and studio.playback.trajectory is not None


def family_view_state(family: str) -> TrackedViewState | RollingViewState:
    return TrackedViewState() if family == "tracked" else RollingViewState()
