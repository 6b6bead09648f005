"""What a rolling studio panel may use of its studio (design, set-up and runs panels).

Panels are typed against this protocol, not against ``RollingStudio``: the studio builds its
panels, a panel knows only these members, and the modules import one way.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol

from app.core.rolling.design import RollingDesign
from app.viewer.camera import CameraFollower
from app.viewer.playback import Playback


class RollingHost(Protocol):
    session: Any
    client: Any
    gui: Any
    scene: Any
    playback: Playback
    camera: CameraFollower
    shell_flag: Any  # rolling_shell_flag.ShellFlag: legs through a half-shell
    analysis: Any  # rolling_run.Analysis of the design shown (both models)

    @property
    def rolling(self) -> RollingDesign:
        """The design shown (the stored one plus any edit not saved yet)."""
        ...

    def edit(self, what: str, change: Callable[[dict], dict], revert: Callable[[], None]) -> bool:
        """Validate a change of the robot with the core, show it, save it soon."""
        ...

    def edit_setup(
        self, part: str, what: str, updates: dict[str, Any], revert: Callable[[], None]
    ) -> bool:
        """Validate a change of the set-up's ``part`` with the core, keep it, save it soon."""
        ...

    def refresh(self) -> None: ...

    def reset_camera(self) -> None: ...

    def follow_camera(self) -> None: ...
