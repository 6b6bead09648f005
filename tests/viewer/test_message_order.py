"""What reaches the browser in which batch: viser's client applies a batch of GUI messages
only at once, but a batch that touches the scene at its next 3D frame (a costly one without
a GPU), so a run's plots must not share a batch with its path."""

from __future__ import annotations

from itertools import groupby

from app.core.designs import Design
from app.core.tracked.design import TrackedDesign
from app.viewer import tracked_fit_scene as fs
from app.viewer.routing import upstream_path
from tests.support.headless import open_session, wait_for

SCENE_MESSAGES = {
    "LineSegmentsMessage",
    "MeshMessage",
    "SetPositionMessage",
    "SetOrientationMessage",
    "SetSceneNodeVisibilityMessage",
    "SceneNodeUpdateMessage",
    "SetCameraPositionMessage",
    "SetCameraLookAtMessage",
}


def test_a_runs_plots_come_in_a_gui_only_batch_before_its_path(viewer, repo):
    design = repo.create(Design(name="Batches", tracked=TrackedDesign()))
    client, session = open_session(viewer, upstream_path(design.id), record=True, timeout=30)
    with client:
        studio = session.view
        start = len(client.events)
        client.click(studio.gui.run)
        wait_for(lambda: studio.runs >= 1, timeout=60, what="a run")
        wait_for(
            lambda: any(k == "LineSegmentsMessage" for _, k, _ in client.events[start:]),
            what="the path in the browser",
        )
        # one window per arrival (a window's messages are recorded with its arrival time)
        windows = [
            [kind for _, kind, _ in group]
            for _, group in groupby(client.events[start:], key=lambda e: e[0])
        ]
        plots = next(i for i, w in enumerate(windows) if "GuiUplotMessage" in w)
        path = next(i for i, w in enumerate(windows) if "LineSegmentsMessage" in w)
        assert plots < path, windows
        assert not SCENE_MESSAGES & set(windows[plots]), windows[plots]
        assert windows[plots].count("GuiUplotMessage") >= 5  # every plot in that one batch
        assert session.errors == []


def test_on_open_the_robot_and_its_pipe_come_before_the_panel(viewer, repo):
    design = repo.create(Design(name="Robot first", tracked=TrackedDesign()))
    client, session = open_session(viewer, upstream_path(design.id), record=True, timeout=30)
    with client:
        studio = session.view
        body = studio.scene.fit.node_of("body")
        wait_for(lambda: any(n == body for _, _, n in client.events), what="the robot's body mesh")
        events = list(client.events)
        robot_at = next(t for t, kind, n in events if kind == "MeshMessage" and n == body)
        pipe_at = next(t for t, kind, n in events if kind == "MeshMessage" and n == fs.NODE_PIPE)
        widgets_at = min(t for t, kind, _ in events if kind.startswith("Gui") and "Slider" in kind)
        assert robot_at < widgets_at and pipe_at < widgets_at
        # and drawn as checked: the panel's check sends no mesh again
        assert studio.scene.fit.mesh_builds == len(studio.scene.fit.parts)
        assert session.errors == []
