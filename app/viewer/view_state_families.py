"""What each family's studio puts in its view state and how it takes it back.

The keeper (:mod:`app.viewer.view_state_keeper`) does the storing, the timing and the camera;
these two classes know the studios: :class:`TrackedViewState` (the Fit tab's colour mode, the
run in the pipe and its playback time) and :class:`RollingViewState` (the run or the gait
the playback plays, with the request that made it, and the result itself kept in this
process: :mod:`app.viewer.view_state_results`). Called on the session lock.

``rerun`` answers :data:`SHOWN` (the result is shown again now), :data:`ASKED` (a run was
asked for: wait for the studio's worker) or ``None`` (nothing to restore).
"""

from __future__ import annotations

from typing import Any

from pydantic import ValidationError

from app.viewer import rolling_run as rr
from app.viewer.tracked_fit_gui import COLOUR_MODES
from app.viewer.view_state import ResultView
from app.viewer.view_state_results import RESULTS, result_key

SHOWN = "shown"
ASKED = "asked"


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

    def rerun(self, studio: Any, result: ResultView, design_id: str) -> str | None:
        """Ask for the run again (the stored design's simulation set-up: tens of ms)."""
        if result.kind != "run":
            return None
        studio.request_run()
        return ASKED

    def remember(self, studio: Any, design_id: str) -> None:
        return None

    def shows(self, studio: Any, result: ResultView) -> bool:
        return studio.trajectory is not None and studio.playback.trajectory is not None


class RollingViewState:
    """The rolling studio's part: the run or gait loaded in the playback, and its request
    (the set-up may have been edited since: a set-up edit leaves the results alone)."""

    REQUESTS = {"run": rr.RunRequest, "walk": rr.WalkRequest}

    def __init__(self) -> None:
        self._remembered: Any = None  # the result handed to RESULTS last

    @staticmethod
    def _shown(studio: Any) -> tuple[str | None, Any, Any]:
        """(kind, request, result) of what the playback plays."""
        runs = studio.runs
        kind = runs.loaded
        shown = runs.run_result if kind == "run" else runs.walk_result if kind == "walk" else None
        return kind, getattr(runs, "requests", {}).get(kind), shown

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

    def remember(self, studio: Any, design_id: str) -> None:
        """Hand the shown result to :data:`RESULTS` (once per result)."""
        kind, request, shown = self._shown(studio)
        if kind is None or request is None or shown is None or shown is self._remembered:
            return
        self._remembered = shown
        key = result_key(design_id, kind, request.model_dump(mode="json"), studio.rolling)
        RESULTS.put(design_id, key, shown)

    def rerun(self, studio: Any, result: ResultView, design_id: str) -> str | None:
        """Show the stored run or gait again: kept in this process if it still is, else
        asked for again (the request validated by the core's model first)."""
        try:
            request = self.REQUESTS[result.kind].model_validate(result.request or {})
        except ValidationError:
            return None
        runs = studio.runs
        key = result_key(design_id, result.kind, request.model_dump(mode="json"), studio.rolling)
        kept = RESULTS.get(key)
        if kept is not None:
            if result.kind == "run":
                runs.show_result(kept, studio.rolling)
            else:
                runs.show_walk_result(kept, studio.rolling)
            runs.requests[result.kind] = request
            self._remembered = kept
            return SHOWN
        runs.worker.submit(result.kind, request)
        if result.kind == "run":
            studio.gui.set_run_message("Running…")
        else:
            studio.gui.set_walk_message("Planning the gait…")
        return ASKED

    def shows(self, studio: Any, result: ResultView) -> bool:
        return studio.runs.loaded == result.kind and studio.playback.trajectory is not None


def family_view_state(family: str) -> TrackedViewState | RollingViewState:
    return TrackedViewState() if family == "tracked" else RollingViewState()
