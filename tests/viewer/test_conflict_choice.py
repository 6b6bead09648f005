"""Two windows on one design: the second one's save meets a newer revision and the window
asks what to do (re-apply the change to the stored design, keep its own, keep theirs)
instead of dropping the change."""

from __future__ import annotations

import pytest

from app.viewer.conflict_choice import KEEP_MINE, KEEP_THEIRS, RE_APPLY
from tests.viewer.fake_browser import wait_for


def _conflict(repo, make_design, open_browser):
    """A saves m = 1.5; B, still on revision 1, changes m_R to 4: a conflict."""
    design = make_design()
    browser_a, a = open_browser(design.id)
    browser_b, b = open_browser(design.id)
    browser_a.set_value(a.view.gui.params["m"], 1.5)
    wait_for(lambda: repo.get(design.id).tracked.params.m == pytest.approx(1.5), what="A saved")
    browser_b.set_value(b.view.gui.params["m_R"], 4.0)
    wait_for(lambda: b.conflict_choice.buttons, what="B's choice offered")
    assert b.view.gui.params["m"].value == pytest.approx(1.5)  # B shows the stored design
    assert repo.get(design.id).revision == 2
    return design, browser_b, b


def test_re_apply_saves_my_change_on_top_of_theirs(viewer, repo, make_design, open_browser):
    design, browser_b, b = _conflict(repo, make_design, open_browser)
    browser_b.click(b.conflict_choice.buttons[RE_APPLY])
    wait_for(lambda: repo.get(design.id).revision == 3, what="B's change saved")
    stored = repo.get(design.id).tracked.params
    assert stored.m == pytest.approx(1.5) and stored.m_R == pytest.approx(4.0)  # both kept
    assert b.view.gui.params["m_R"].value == pytest.approx(4.0)
    assert b.conflict_choice.modal is None and b.errors == []


def test_keep_mine_saves_this_windows_design_over(viewer, repo, make_design, open_browser):
    design, browser_b, b = _conflict(repo, make_design, open_browser)
    browser_b.click(b.conflict_choice.buttons[KEEP_MINE])
    wait_for(lambda: repo.get(design.id).revision == 3, what="B's design saved")
    stored = repo.get(design.id).tracked.params
    assert stored.m == pytest.approx(1.1) and stored.m_R == pytest.approx(4.0)  # B's, whole
    assert b.view.gui.params["m"].value == pytest.approx(1.1)
    assert repo.get_revision(design.id, 2).tracked.params.m == pytest.approx(1.5)  # A's kept


def test_keep_theirs_saves_nothing(viewer, repo, make_design, open_browser):
    design, browser_b, b = _conflict(repo, make_design, open_browser)
    browser_b.click(b.conflict_choice.buttons[KEEP_THEIRS])
    wait_for(lambda: b.conflict_choice.modal is None, what="the dialog closed")
    assert repo.get(design.id).revision == 2
    assert b.view.gui.params["m_R"].value == pytest.approx(3.04)
