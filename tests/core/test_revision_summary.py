"""The one-line summary of what changed between two revisions of a design."""

from __future__ import annotations

import math

from app.core.designs import new_design
from app.core.revision_summary import MAX_NAMED, changes, summaries, summary


def _tracked(**changes_of_tracked):
    d = new_design("tracked", "paper-section-8", name="robot")
    return d, d.model_copy(update={"tracked": d.tracked.model_copy(update=changes_of_tracked)})


def test_a_length_shows_in_mm_and_the_name_by_its_field():
    old, new = _tracked()
    pipe = old.tracked.pipe.model_copy(update={"diameter": 0.3})
    new = new.model_copy(
        update={"name": "robot v2", "tracked": new.tracked.model_copy(update={"pipe": pipe})}
    )
    assert old.tracked.pipe.diameter == 0.25
    assert summary(old, new) == "pipe.diameter 250 → 300 mm; name"


def test_words_angles_and_unitless_numbers():
    old, new = _tracked(variant="printed")
    assert changes(old, new) == ["variant consistent → printed"]
    d = new_design("sqr", name="ball")
    legs = list(d.rolling.legs)
    legs[1] = legs[1].model_copy(update={"hip_angle": math.radians(45)})
    moved = d.model_copy(update={"rolling": d.rolling.model_copy(update={"legs": legs})})
    name = legs[1].name
    assert changes(d, moved) == [f"legs[{name}].hip_angle 30 → 45 °"]


def test_bookkeeping_is_not_a_change_and_first_revisions_are_created():
    d = new_design("cqr", name="c")
    later = d.model_copy(update={"revision": 7, "id": "other"})
    assert summary(d, later) == "no change"
    assert summary(None, d) == "created"
    notes = d.model_copy(update={"notes": "x"})
    assert summary(d, notes) == "notes"


def test_many_changes_are_counted_after_the_first_few():
    d = new_design("tracked", "paper-section-8", name="robot")
    params = d.tracked.params.model_copy(
        update={"r": 0.03, "H": 0.13, "s1": 0.02, "s2": 0.02, "m": 2.0, "m_R": 4.0}
    )
    new = d.model_copy(update={"tracked": d.tracked.model_copy(update={"params": params})})
    text = summary(d, new)
    assert len(changes(d, new)) == 6
    assert text.endswith(f"; and {6 - MAX_NAMED} more")
    assert text.count(" → ") == MAX_NAMED


def test_summaries_against_the_revision_before_each_loaded_once():
    d = new_design("cqr", name="c")
    kept = {1: d, 3: d.model_copy(update={"name": "x"}), 4: d.model_copy(update={"name": "y"})}
    asked: list[int] = []

    def load(n):
        asked.append(n)
        return kept.get(n)

    assert summaries([4, 3, 1], load) == {1: "created", 3: "", 4: "name"}
    assert sorted(asked) == [1, 2, 3, 4]  # 2 was pruned: revision 3's summary is unknown
