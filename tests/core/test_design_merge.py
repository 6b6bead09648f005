"""Re-applying one window's change to a design another window saved meanwhile."""

from __future__ import annotations

import pytest

from app.core.design_merge import reapply
from app.core.designs import new_design


def _with_params(design, **params):
    t = design.tracked
    return design.model_copy(
        update={"tracked": t.model_copy(update={"params": t.params.model_copy(update=params)})}
    )


def test_my_change_lands_on_theirs_and_theirs_stays():
    base = new_design("tracked", "paper-section-8", name="robot")
    theirs = _with_params(base, m=1.5).model_copy(update={"revision": 2, "name": "theirs"})
    mine = _with_params(base, m_R=4.0)
    merged = reapply(base, mine, theirs)
    assert merged.tracked.params.m == pytest.approx(1.5)
    assert merged.tracked.params.m_R == pytest.approx(4.0)
    assert merged.name == "theirs" and merged.revision == 2 and merged.id == theirs.id


def test_a_field_both_changed_takes_mine():
    base = new_design("sqr", name="ball")
    theirs = base.model_copy(update={"name": "theirs", "revision": 5})
    mine = base.model_copy(update={"name": "mine"})
    assert reapply(base, mine, theirs).name == "mine"
    assert reapply(base, base, theirs) == theirs  # no change of mine: theirs as stored


def test_a_merge_that_breaks_a_rule_is_refused():
    base = new_design("tracked", "paper-section-8", name="robot")
    mine = _with_params(base, m=-1.0)  # not validated when built by model_copy
    with pytest.raises(ValueError):
        reapply(base, mine, base)
