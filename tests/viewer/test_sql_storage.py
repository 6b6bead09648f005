"""The viewer on the SQL store (what the studio uses): edits autosave, the GUI says so, a
reload - and a restart of the store - restore exactly what was edited."""

from __future__ import annotations

import pytest

from app.core.storage import SqlDesignRepository
from app.viewer.tracked_gui import MODE_FUNCTION
from tests.viewer.fake_browser import wait_for


@pytest.fixture
def repo(tmp_path):  # overrides tests/viewer/conftest.py's in-memory store
    store = SqlDesignRepository.open(f"sqlite:///{tmp_path / 'studio.db'}")
    yield store
    store.close()


def test_edits_autosave_and_a_reload_restores_them(
    viewer, repo, make_design, open_browser, tmp_path
):
    design = make_design("Stored robot")
    browser, session = open_browser(design.id)
    gui = session.view.gui
    assert "Saved · revision 1" in gui.save_state.content

    browser.set_value(gui.params["H"], 137.5)  # mm
    wait_for(lambda: repo.get(design.id).tracked.params.H == pytest.approx(0.1375), what="H saved")
    browser.set_value(gui.mode, MODE_FUNCTION)
    wait_for(lambda: gui.function_folder.visible, what="function inputs")
    browser.set_value(gui.torque_texts[1], "0.25*sin(2*time)")
    wait_for(
        lambda: repo.get(design.id).tracked.simulation.torques[1] == "0.25*sin(2*time)",
        what="torque saved",
    )
    stored = repo.get(design.id)
    wait_for(lambda: f"revision {stored.revision}" in gui.save_state.content, what="saved state")
    assert stored.revision >= 3 and session.design == stored
    assert [r.revision for r in repo.revisions(design.id)[0]][0] == stored.revision

    browser.close()
    _, again = open_browser(design.id)
    g = again.view.gui
    assert again.design == stored
    assert g.params["H"].value == pytest.approx(137.5)
    assert g.mode.value == MODE_FUNCTION
    assert g.torque_texts[1].value == "0.25*sin(2*time)"
    assert f"revision {stored.revision}" in g.save_state.content

    restarted = SqlDesignRepository.open(f"sqlite:///{tmp_path / 'studio.db'}")
    assert restarted.get(design.id) == stored
    restarted.close()


def test_a_failed_save_says_not_saved(viewer, repo, make_design, open_browser):
    design = make_design()
    browser, session = open_browser(design.id)
    gui = session.view.gui
    repo.delete(design.id)
    browser.set_value(gui.params["m"], 1.7)
    wait_for(lambda: "Not saved" in gui.save_state.content, what="not saved")
    assert any("deleted" in e for e in session.errors)
