"""What a reload of the studio brings back: the view state of one design in one browser.

The view state is how the user was *looking* at a design, not the design: the camera, the
Fit tab's colour mode, which result was shown (the tracked run, the rolling run or gait) and
the playback time in it. It is not a design revision (a camera move or a tab click never
bumps the design's revision, nor loads the design store) and it belongs to the browser the
user looks with, so it lives in that browser's ``localStorage``: the session writes it
there through viser (:class:`~app.viewer.view_state_keeper.ViewStateKeeper`), the viewer
page being same-origin with the studio page. The active tab is the browser's own (viser's
tab group tells Python nothing about it): ``static/js/view_state.js`` keeps it beside.

This module holds the record itself: :class:`ViewState` (bounded fields, validated by
pydantic), :func:`encode` (bounded size) and :func:`decode`, which returns ``None`` for
anything it cannot trust (no record, corrupt JSON, another version, another family, out of
bounds, too old): bad stored state is ignored, never an error.

Results are not in the record (a rolling run's arrays are hundreds of kB): the record holds
the request that made them (the tracked design's own simulation set-up, the rolling studio's
last run or gait request). A reload shows the rolling result kept in this server process
(:mod:`app.viewer.view_state_results`) or runs the request again (the runs are
deterministic: the tracked run takes tens of milliseconds, a rolling one up to about a
second on a loaded machine), then seeks to the stored time.
"""

from __future__ import annotations

import json
import math
import time
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

VERSION = 1
KEY_PREFIX = "studio-view/"  # + design id: the localStorage key (viser adds its own prefix)
MAX_CHARS = 24_000  # an encoded record (a rolling run's four motor functions fit)
MAX_AGE_S = 180 * 24 * 3600.0  # an older record is ignored
MAX_COORD = 1e4  # m: a camera further out than this is no view of a robot
MAX_TIME_S = 3600.0  # s: playback time (runs are at most 600 s)

Coord = Annotated[float, Field(ge=-MAX_COORD, le=MAX_COORD, allow_inf_nan=False)]
Vec3 = tuple[Coord, Coord, Coord]


def key_of(design_id: str) -> str:
    """The design's localStorage key."""
    return KEY_PREFIX + design_id


class CameraView(BaseModel):
    """The browser's camera (world frame, m)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    position: Vec3
    look_at: Vec3
    up: Vec3 = (0.0, 0.0, 1.0)

    @model_validator(mode="after")
    def _a_view(self) -> CameraView:
        if math.dist(self.position, self.look_at) < 1e-6:
            raise ValueError("the camera looks at its own position")
        if math.hypot(*self.up) < 1e-6:
            raise ValueError("the camera has no up direction")
        return self


class ResultView(BaseModel):
    """The result shown and where its playback was. ``request``: the rolling studio's run
    or gait request (the core's ``RollingRun`` / ``GaitRun``, validated by the studio on
    restore); the tracked run needs none (it is the design's own simulation set-up)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    kind: Literal["run", "walk"]
    time: float = Field(0.0, ge=0.0, le=MAX_TIME_S, allow_inf_nan=False)
    request: dict[str, Any] | None = None


class ViewState(BaseModel):
    """One design's view state in one browser (see the module docstring)."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    version: Literal[1] = VERSION
    family: str = Field(max_length=32)
    saved: float = Field(0.0, ge=0.0, allow_inf_nan=False)  # unix time of the write
    camera: CameraView | None = None
    colour_mode: str | None = Field(None, max_length=40)
    result: ResultView | None = None

    def content(self) -> dict[str, Any]:
        """What the user sees (everything but the time of the write): what a new write is
        compared with."""
        return self.model_dump(exclude={"saved"})


def encode(state: ViewState) -> str:
    """The record as JSON, at most :data:`MAX_CHARS` long: a result whose request does not
    fit is left out (the camera and the rest are kept)."""
    text = state.model_dump_json()
    if len(text) <= MAX_CHARS:
        return text
    if state.result is not None and state.result.request is not None:
        return encode(state.model_copy(update={"result": None}))
    raise ValueError(f"a view state of {len(text)} characters (at most {MAX_CHARS})")


def decode(text: str | None, *, family: str, now: float | None = None) -> ViewState | None:
    """The stored record of a ``family`` design, or ``None`` when there is none or it cannot
    be trusted (corrupt, oversized, another version or family, too old, from the future)."""
    if not text or len(text) > MAX_CHARS:
        return None
    try:
        data = json.loads(text)
    except ValueError:
        return None
    if not isinstance(data, dict) or data.get("version") != VERSION:
        return None
    try:
        state = ViewState.model_validate(data)
    except ValidationError:
        return None
    now = time.time() if now is None else now
    if state.family != family or not (now - MAX_AGE_S <= state.saved <= now + 60.0):
        return None
    return state


def camera_view(camera: Any) -> CameraView | None:
    """The browser's camera as a record; ``None`` before it reported one (or an odd one)."""
    try:
        return CameraView(
            position=tuple(float(v) for v in camera.position),
            look_at=tuple(float(v) for v in camera.look_at),
            up=tuple(float(v) for v in camera.up_direction),
        )
    except (AssertionError, AttributeError, TypeError, ValueError):
        return None
