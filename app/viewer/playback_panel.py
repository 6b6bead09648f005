"""The widgets of one playback panel (Play, Pause, the time slider, speed and loop) and of
the results area below a Run button that holds it.

Handles only: the studio wires them to its :class:`~app.viewer.playback.Playback`. The
tracked studio has one panel, the rolling studio one for runs and one for gaits.
"""

from __future__ import annotations

import math

import viser


class PlaybackPanel:
    """The handles of one playback panel (a folder, hidden until there is a result)."""

    def __init__(self, gui: viser.GuiApi, title: str, speeds: tuple[str, ...]) -> None:
        self.folder = gui.add_folder(title, visible=False)
        with self.folder:
            self.play = gui.add_button("Play", icon=viser.Icon.PLAYER_PLAY)
            self.pause = gui.add_button("Pause", icon=viser.Icon.PLAYER_PAUSE)
            self.time = gui.add_slider("Time [s]", min=0.0, max=1.0, step=0.01, initial_value=0.0)
            self.speed = gui.add_dropdown("Speed", speeds, initial_value="1×")
            self.loop = gui.add_checkbox("Loop", False)

    @property
    def speed_factor(self) -> float:
        """The chosen speed as a number ("2×" → 2.0)."""
        return speed_factor(self.speed.value)

    def set_range(self, t_end: float, dt: float) -> None:
        """The slider spans a result of ``t_end`` s sampled every ``dt`` s."""
        # at most 10 000 slider steps: a finer step makes the browser's slider sluggish
        step = max(float(dt), t_end / 10_000) if t_end > 0 else 0.01
        self.time.max = max(float(t_end), step)
        self.time.step = step
        self.time.precision = max(2, min(6, -int(math.floor(math.log10(step))) if step < 1 else 2))

    def show_time(self, t: float) -> None:
        """Move the slider to the playback time (clamped: a frame may land just past the end)."""
        self.time.value = float(min(max(t, self.time.min), self.time.max))


class ResultPanel:
    """What follows a Run button: a message line (hidden while empty), the playback panel and
    the results folder with a summary and (``downloads``) the Download CSV / JSON buttons
    (both hidden until there is a result)."""

    def __init__(
        self,
        gui: viser.GuiApi,
        speeds: tuple[str, ...],
        *,
        playback: str,
        results: str,
        downloads: bool = False,
    ) -> None:
        self.message = gui.add_markdown("", visible=False)
        self.playback = PlaybackPanel(gui, playback, speeds)
        self.folder = gui.add_folder(results, visible=False)
        self.downloads: dict[str, viser.GuiButtonHandle] = {}
        with self.folder:
            self.summary = gui.add_markdown("")
            if downloads:  # the run as files: app.viewer.run_download
                self.downloads = {
                    "csv": gui.add_button(
                        "Download CSV",
                        icon=viser.Icon.DOWNLOAD,
                        hint="One row per sample, SI units in the header (as the API's CSV).",
                    ),
                    "json": gui.add_button(
                        "Download JSON",
                        icon=viser.Icon.DOWNLOAD,
                        hint="The run as the API returns it, with its units.",
                    ),
                }


def speed_factor(label: str) -> float:
    """A speed choice as a number ("0.5×" → 0.5)."""
    return float(label.rstrip("×"))
