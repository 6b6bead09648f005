"""The view state record (what a reload brings back): validation, bounds, size, and stored
state that cannot be trusted ignored; the keeper's restore order and its writes, on stand-ins
for the session, the browser and the studio (the real ones: tests/browser/test_reload_state.py).
"""

from __future__ import annotations

import dataclasses
import json
import threading
import time
from contextlib import nullcontext
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from app.core.rolling.design import GaitSetup, RollingDesign
from app.core.tracked.design import TrackedDesign
from app.viewer import rolling_run as rr
from app.viewer import view_state as vs
from app.viewer import view_state_families as families
from app.viewer import view_state_keeper as keeper_module
from app.viewer.tracked_fit_gui import COLOUR_MODES
from app.viewer.tracked_run import run_design
from app.viewer.view_state_families import RollingViewState, TrackedViewState
from app.viewer.view_state_keeper import ViewStateKeeper, forget
from app.viewer.view_state_results import ResultCache, nbytes, result_key

NOW = 1_800_000_000.0
CAMERA = {"position": [0.4, -0.4, 0.3], "look_at": [0.0, 0.04, -0.02], "up": [0.0, 0.0, 1.0]}


def _record(**changes: Any) -> dict:
    record = {
        "version": 1,
        "family": "tracked",
        "saved": NOW - 10,
        "camera": CAMERA,
        "colour_mode": "part colours",
        "result": {"kind": "run", "time": 2.5, "request": None},
    }
    record.update(changes)
    return record


def _decode(record: Any, family: str = "tracked") -> vs.ViewState | None:
    text = record if isinstance(record, str) else json.dumps(record)
    return vs.decode(text, family=family, now=NOW)


def test_a_record_round_trips():
    state = _decode(_record())
    assert state is not None
    assert state.camera.position == (0.4, -0.4, 0.3) and state.result.time == 2.5
    assert _decode(vs.encode(state)) == state
    assert vs.key_of("abc") == "studio-view/abc"


@pytest.mark.parametrize(
    "text",
    [None, "", "not json", "[1, 2]", "null", '"text"', "{" * 50, "x" * (vs.MAX_CHARS + 1)],
)
def test_corrupt_text_is_ignored(text):
    assert vs.decode(text, family="tracked", now=NOW) is None


@pytest.mark.parametrize(
    "changes",
    [
        {"version": 2},  # another version of the record
        {"version": None},
        {"family": "sqr"},  # another family's record (the design id was reused?)
        {"saved": NOW - vs.MAX_AGE_S - 1},  # too old
        {"saved": NOW + 3600},  # from the future (a clock jump): not trusted
        {"camera": {**CAMERA, "position": [1e5, 0, 0]}},  # out of bounds
        {"camera": {**CAMERA, "position": [0, 0]}},
        {"camera": {**CAMERA, "look_at": CAMERA["position"]}},  # looks at itself
        {"camera": {**CAMERA, "up": [0, 0, 0]}},
        {"colour_mode": "x" * 41},
        {"result": {"kind": "gait", "time": 1.0}},
        {"result": {"kind": "run", "time": -1.0}},
        {"result": {"kind": "run", "time": vs.MAX_TIME_S + 1}},
        {"extra": 1},
    ],
)
def test_a_record_out_of_bounds_is_ignored(changes):
    assert _decode(_record(**changes)) is None


def test_non_finite_numbers_are_ignored():
    text = json.dumps(_record()).replace("2.5", "NaN")
    assert _decode(text) is None
    text = json.dumps(_record()).replace("0.4,", "Infinity,", 1)
    assert _decode(text) is None


def test_a_record_too_long_drops_the_result_not_the_rest():
    long_request = {"functions": ["1.0 + 0 * time" * 500] * 4}
    state = vs.ViewState(
        family="sqr",
        saved=NOW,
        result=vs.ResultView(kind="run", time=1.0, request=long_request),
    )
    text = vs.encode(state)
    assert len(text) <= vs.MAX_CHARS
    assert vs.decode(text, family="sqr", now=NOW).result is None  # the rest is kept
    assert len(state.model_dump_json()) > vs.MAX_CHARS


def test_camera_view_reads_the_browser_camera():
    camera = SimpleNamespace(
        position=np.array([1.0, 2.0, 3.0]),
        look_at=np.zeros(3),
        up_direction=np.array([0.0, 0.0, 1.0]),
    )
    view = vs.camera_view(camera)
    assert view == vs.CameraView(position=(1, 2, 3), look_at=(0, 0, 0), up=(0, 0, 1))
    # before the browser reported its camera, viser's up is zero: no view to keep
    assert (
        vs.camera_view(SimpleNamespace(**{**camera.__dict__, "up_direction": np.zeros(3)})) is None
    )

    class Unreported:
        @property
        def position(self):
            raise AssertionError("no camera message yet")

    assert vs.camera_view(Unreported()) is None


# -- the families' parts ----------------------------------------------------------------------


class _Submitted:
    def __init__(self) -> None:
        self.jobs: list[tuple[str, Any]] = []

    def submit(self, kind: str, request: Any = None) -> bool:
        self.jobs.append((kind, request))
        return True


def _rolling_studio() -> Any:
    messages: list[str] = []
    shown: list[tuple[str, Any]] = []
    runs = SimpleNamespace(worker=_Submitted(), loaded=None, requests={}, run_result=None)
    runs.walk_result = None
    runs.show_result = lambda r, design: shown.append(("run", r))
    runs.show_walk_result = lambda w, design: shown.append(("walk", w))
    return SimpleNamespace(
        runs=runs,
        rolling=RollingDesign(),
        gui=SimpleNamespace(set_run_message=messages.append, set_walk_message=messages.append),
        playback=SimpleNamespace(trajectory=None, time=0.0),
        messages=messages,
        shown=shown,
    )


@pytest.fixture
def results(monkeypatch) -> ResultCache:
    cache = ResultCache(max_results=4, max_bytes=10_000)
    monkeypatch.setattr(families, "RESULTS", cache)
    monkeypatch.setattr(keeper_module, "RESULTS", cache)
    return cache


def test_rolling_rerun_validates_the_stored_request_with_the_core(results):
    studio, part = _rolling_studio(), RollingViewState()
    request = rr.RunRequest(kind="constant", omega=3.0, t_end=4.0)
    stored = vs.ResultView(kind="run", request=request.model_dump(mode="json"))
    assert part.rerun(studio, stored, "d1") == families.ASKED
    assert studio.runs.worker.jobs == [("run", request)]
    # a request the core refuses (over its 600 s bound, a field it does not know) is ignored
    for bad in ({"t_end": 1e9}, {"kind": "teleport"}, {"unknown": 1}):
        assert part.rerun(studio, vs.ResultView(kind="run", request=bad), "d1") is None
    walk = rr.WalkRequest(cycles=3)
    stored = vs.ResultView(kind="walk", request=walk.model_dump(mode="json"))
    assert part.rerun(studio, stored, "d1") == families.ASKED
    assert studio.runs.worker.jobs[-1] == ("walk", walk)
    assert len(studio.runs.worker.jobs) == 2 and studio.shown == []


def test_rolling_result_is_the_loaded_one_with_its_request(results):
    studio, part = _rolling_studio(), RollingViewState()
    assert part.result(studio) is None
    request = rr.RunRequest(kind="circle")
    studio.runs.loaded = "run"
    studio.runs.requests["run"] = request
    assert part.result(studio) is None  # nothing in the playback yet
    studio.playback = SimpleNamespace(trajectory=object(), time=7.25)
    result = part.result(studio)
    assert result.kind == "run" and result.time == 7.25
    assert rr.RunRequest.model_validate(result.request) == request
    studio.runs.requests.clear()  # e.g. the Control tab's closed loop: not re-runnable here
    assert part.result(studio) is None


@dataclasses.dataclass
class _Result:
    t: np.ndarray
    polygons: list


def test_a_kept_rolling_result_is_shown_again_without_a_run(results):
    studio, part = _rolling_studio(), RollingViewState()
    request = rr.RunRequest(kind="square")
    studio.runs.loaded, studio.runs.requests["run"] = "run", request
    studio.runs.run_result = shown = _Result(np.zeros(10), [])
    part.remember(studio, "d1")
    part.remember(studio, "d1")  # the same result: kept once
    assert len(results) == 1
    stored = vs.ResultView(kind="run", time=3.0, request=request.model_dump(mode="json"))

    again = _rolling_studio()  # the reloaded session's studio
    assert RollingViewState().rerun(again, stored, "d1") == families.SHOWN
    assert again.shown == [("run", shown)] and again.runs.worker.jobs == []
    assert again.runs.requests["run"] == request
    # another robot (a hip moved) or another design: run again
    moved = _rolling_studio()
    moved.rolling = moved.rolling.model_copy(update={"state": "open"})
    assert not moved.rolling.same_robot(again.rolling)
    assert RollingViewState().rerun(moved, stored, "d1") == families.ASKED
    assert RollingViewState().rerun(_rolling_studio(), stored, "d2") == families.ASKED


def test_the_result_cache_is_bounded_and_drops_a_deleted_design():
    cache = ResultCache(max_results=3, max_bytes=1000)
    small = _Result(np.zeros(10), [np.zeros(5)])  # 120 bytes
    assert nbytes(small) == 120
    for i in range(4):
        cache.put(f"d{i % 2}", f"k{i}", small)
    assert len(cache) == 3 and cache.get("k0") is None  # the least recently used went
    cache.get("k1")
    cache.put("d0", "k4", small)
    assert cache.get("k1") is small and cache.get("k2") is None
    cache.put("d9", "big", _Result(np.zeros(200), []))  # alone over the byte bound: not kept
    assert cache.get("big") is None and cache.bytes == 360
    # 800 bytes more: the least recently used (k3, then k4; k1 was read last) make room
    cache.put("d1", "k5", _Result(np.zeros(100), []))
    assert cache.bytes == 920 and cache.get("k4") is None and cache.get("k1") is small
    cache.put("d0", "k6", small)
    cache.drop("d1")  # the design deleted: its results go, the others stay
    assert len(cache) == 1 and cache.get("k6") is small and cache.bytes == 120


def test_result_key_is_the_robot_and_the_request_not_the_set_up():
    robot = RollingDesign()
    key = result_key("d1", "run", {"kind": "constant"}, robot)
    set_up = robot.model_copy(
        update={"setup": robot.setup.model_copy(update={"gait": GaitSetup(cycles=5)})}
    )
    assert result_key("d1", "run", {"kind": "constant"}, set_up) == key
    assert result_key("d1", "run", {"kind": "square"}, robot) != key
    assert result_key("d1", "walk", {"kind": "constant"}, robot) != key
    assert result_key("d2", "run", {"kind": "constant"}, robot) != key
    assert result_key("d1", "run", {"kind": "constant"}, robot.opened()) != key


def test_the_runs_a_reload_repeats_are_deterministic():
    """What makes running the request again a faithful restore: the same samples."""
    first = run_design(TrackedDesign(), max_samples=100_000, timeout_s=60)
    second = run_design(TrackedDesign(), max_samples=100_000, timeout_s=60)
    for name in ("t", "x_C", "y_C", "z_C", "beta"):
        assert np.array_equal(getattr(first.result, name), getattr(second.result, name))
    request = rr.RunRequest(kind="functions", t_end=2.0)
    a = rr.run(RollingDesign(), request, timeout_s=60, max_samples=100_000)
    b = rr.run(RollingDesign(), request, timeout_s=60, max_samples=100_000)
    for name in ("t", "x", "y", "shell_wxyz", "com"):
        assert np.array_equal(getattr(a, name), getattr(b, name))


def test_tracked_colour_mode_only_takes_the_fit_tabs_modes():
    shown: list[str] = []
    recoloured: list[bool] = []
    gui = SimpleNamespace(
        colour_by=SimpleNamespace(value=COLOUR_MODES[0]), show_legend=shown.append
    )
    gui.colour_mode = lambda: gui.colour_by.value
    studio = SimpleNamespace(
        fitting=SimpleNamespace(gui=gui, recolour=lambda: recoloured.append(True))
    )
    part = TrackedViewState()
    part.set_colour_mode(studio, "rainbow")
    part.set_colour_mode(studio, None)
    part.set_colour_mode(studio, COLOUR_MODES[0])  # already shown
    assert (gui.colour_by.value, shown, recoloured) == (COLOUR_MODES[0], [], [])
    part.set_colour_mode(studio, COLOUR_MODES[2])
    assert (gui.colour_by.value, shown, recoloured) == (COLOUR_MODES[2], [COLOUR_MODES[2]], [True])


# -- the keeper -------------------------------------------------------------------------------


class _Storage:
    """The browser's localStorage as viser's handle shows it."""

    def __init__(self, items: dict[str, str] | None = None) -> None:
        self.items = dict(items or {})
        self.sets = 0

    def get_item(self, key: str, timeout: float | None = None) -> str | None:
        return self.items.get(key)

    def set_item(self, key: str, value: str) -> None:
        self.items[key] = value
        self.sets += 1

    def remove_item(self, key: str) -> None:
        self.items.pop(key, None)


class _Camera:
    def __init__(self) -> None:
        self.position = np.array([1.0, 1.0, 1.0])
        self.look_at = np.zeros(3)
        self.up_direction = np.array([0.0, 0.0, 1.0])


class _Worker:
    def __init__(self) -> None:
        self.done = threading.Condition()
        self.completed = 0


def _keeper(stored: str | None) -> tuple[ViewStateKeeper, Any, list[str]]:
    """A keeper over a tracked studio stand-in; ``log`` lists what the restore did, in order."""
    log: list[str] = []
    client = SimpleNamespace(
        client_id=7, local_storage=_Storage({} if stored is None else {vs.key_of("d1"): stored})
    )
    client.camera = _Camera()
    client.atomic = nullcontext
    session = SimpleNamespace(
        client=client,
        client_id=7,
        design_id="d1",
        design=SimpleNamespace(family="tracked"),
        closed=threading.Event(),
        lock=threading.RLock(),
    )
    session.call = lambda fn, *args: fn(*args)
    gui = SimpleNamespace(colour_by=SimpleNamespace(value=COLOUR_MODES[0]))
    gui.colour_mode = lambda: gui.colour_by.value
    gui.show_legend = lambda mode: log.append(f"colour {mode}")

    def placed(robot, position, look_at) -> None:
        log.append("camera")
        client.camera.position, client.camera.look_at = np.array(position), np.array(look_at)

    def seek(t: float) -> None:
        log.append(f"seek {t:g}")
        studio.playback.time = t

    def finish_run() -> None:  # the worker's run, done at once
        log.append("run")
        studio.trajectory = object()
        studio.playback.trajectory = SimpleNamespace(t_end=4.0)
        with studio.worker.done:
            studio.worker.completed += 1
            studio.worker.done.notify_all()

    studio = SimpleNamespace(
        scene=SimpleNamespace(robot_position=lambda: np.zeros(3)),
        gui=gui,
        camera=SimpleNamespace(place=placed),
        fitting=SimpleNamespace(gui=gui, recolour=lambda: None),
        trajectory=None,
        playback=SimpleNamespace(trajectory=None, time=0.0, seek=seek),
        request_run=finish_run,
    )
    studio.worker = _Worker()
    return ViewStateKeeper(session, studio), client, log


def test_keeper_restores_colour_then_run_and_time_then_camera():
    record = _record(saved=time.time(), result={"kind": "run", "time": 9.0})
    keeper, client, log = _keeper(json.dumps(record))
    state = keeper._read()
    assert state is not None
    keeper._restore(state)
    # the time is clamped to the re-run's end; the camera comes last (it wins over framing)
    assert log == ["colour part colours", "run", "seek 4", "camera"]
    assert list(client.camera.position) == CAMERA["position"]


@pytest.mark.parametrize("stored", [None, "{corrupt", json.dumps(_record(version=9))])
def test_keeper_ignores_what_it_cannot_trust_and_then_records(stored):
    keeper, client, log = _keeper(stored)
    assert keeper._read() is None and log == []
    keeper._record()
    written = vs.decode(client.local_storage.items[vs.key_of("d1")], family="tracked")
    assert written is not None and written.result is None
    assert written.camera.position == (1.0, 1.0, 1.0)
    assert written.colour_mode == COLOUR_MODES[0]


def test_keeper_writes_only_what_changed():
    keeper, client, _log = _keeper(None)
    keeper._record()
    keeper._record()
    assert client.local_storage.sets == 1  # the same view: no write
    client.camera.position = np.array([2.0, 0.0, 1.0])
    keeper._record()
    assert client.local_storage.sets == 2
    record = json.loads(client.local_storage.items[vs.key_of("d1")])
    assert record["camera"]["position"] == [2.0, 0.0, 1.0]
    keeper.session.closed.set()
    client.camera.position = np.array([3.0, 0.0, 1.0])
    keeper._record()  # a closed session writes nothing
    assert client.local_storage.sets == 2


def test_forget_removes_the_designs_record(results):
    results.put("gone", "k", _Result(np.zeros(3), []))
    storage = _Storage({vs.key_of("gone"): "{}", vs.key_of("kept"): "{}"})
    forget(SimpleNamespace(local_storage=storage), "gone")
    assert list(storage.items) == [vs.key_of("kept")] and results.get("k") is None
    forget(SimpleNamespace(), "gone")  # a client without storage: nothing to do, no error
