"""What a tracked studio panel may use of its studio (the Fit tab, the Environment folder).

Panels are typed against this protocol, not against ``TrackedStudio``: the studio builds its
panels, a panel knows only these few members, and the modules import one way.
"""

from __future__ import annotations

from typing import Any, Protocol

from app.core.tracked.design import TrackedDesign
from app.viewer.playback import Playback


class TrackedHost(Protocol):
    session: Any
    client: Any
    gui: Any
    scene: Any
    playback: Playback

    @property
    def tracked(self) -> TrackedDesign: ...

    def save_tracked(self, **changes: Any) -> bool:
        """Validate ``changes`` to the tracked design and save; False if rejected/conflicted."""
        ...

    def show_save_state(self, state: str, detail: str = "") -> None: ...

    def show_track_spacing(self) -> None: ...

    def params_changed(self) -> None: ...

    def pipe_changed(self) -> None: ...

    def reset_camera(self) -> None: ...

    def frame_if_lost(self) -> None: ...
