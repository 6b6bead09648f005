"""New designs from presets: each one the preset's design as validated from scratch, with its
own id, times and fields, and no part shared with another design or with the preset."""

from __future__ import annotations

from datetime import UTC, datetime

import numpy as np
import pytest
from pydantic import BaseModel, PrivateAttr, ValidationError

from app.core.designs import FAMILIES, Design, UnknownPreset, new_design, presets_of
from app.core.model_copies import copier
from app.core.rolling.design import get_preset
from app.core.tracked import params as tracked_params
from app.core.tracked.design import TrackedDesign

CASES = [(family, preset) for family in FAMILIES for preset in sorted(presets_of(family))]
STAMPS = {"id", "created", "updated"}


def _validated(family: str, preset: str) -> Design:
    """The preset's design built and validated as a new one, with no cache in between."""
    if family == "tracked":
        robot = {"tracked": TrackedDesign(preset=preset, params=tracked_params.PRESETS[preset])}
    else:
        robot = {"rolling": get_preset(preset)}
    return Design(family=family, **robot)


def _mutable_parts(value, found: list) -> list:
    """Every model, list and dict in ``value``, depth first."""
    if isinstance(value, BaseModel):
        found.append(value)
        for v in value.__dict__.values():
            _mutable_parts(v, found)
    elif isinstance(value, list | dict):
        found.append(value)
        for v in value.values() if isinstance(value, dict) else value:
            _mutable_parts(v, found)
    elif isinstance(value, tuple):
        for v in value:
            _mutable_parts(v, found)
    return found


@pytest.mark.parametrize(("family", "preset"), CASES)
def test_a_new_design_is_the_preset_validated_with_its_own_id_and_times(family, preset):
    before = datetime.now(UTC)
    a, b = new_design(family, preset), new_design(family, preset)
    expected = _validated(family, preset).model_dump(exclude=STAMPS)
    assert a.model_dump(exclude=STAMPS) == expected == b.model_dump(exclude=STAMPS)
    assert type(a) is type(_validated(family, preset))
    assert a.id != b.id and len(a.id) == 32
    assert before <= a.created == a.updated <= datetime.now(UTC)
    assert a.model_fields_set == _validated(family, preset).model_fields_set


@pytest.mark.parametrize(("family", "preset"), CASES)
def test_changing_a_new_design_anywhere_changes_no_other(family, preset):
    """Every number of every part of one new design changed in place (validation bypassed,
    as the worst caller would), its lists grown: the next design from the preset is still
    the preset's, and no model, list or dict is shared between two new designs."""
    a = new_design(family, preset)
    parts = _mutable_parts(a, [])
    for part in parts:
        if isinstance(part, BaseModel):
            for name, value in part.__dict__.items():
                if isinstance(value, float) and not isinstance(value, bool):
                    part.__dict__[name] = value + 12.5
        elif isinstance(part, list):
            part.append("changed")
    b = new_design(family, preset)
    assert b.model_dump(exclude=STAMPS) == _validated(family, preset).model_dump(exclude=STAMPS)
    shared = {id(p) for p in parts} & {id(p) for p in _mutable_parts(b, [])}
    assert not shared


def test_the_fields_given_are_validated():
    d = new_design("sqr", notes="a note", name="Mine")
    assert (d.notes, d.name) == ("a note", "Mine")
    with pytest.raises(ValidationError, match="notes"):
        new_design("tracked", notes="x" * 20_001)
    with pytest.raises(ValidationError, match="name"):
        new_design("cqr", name="")
    assert new_design("cqr").name == "Untitled design"  # the failed ones changed nothing


def test_an_unknown_preset_is_refused_every_time():
    for _ in range(2):
        with pytest.raises(UnknownPreset, match="paper-section-8"):
            new_design("tracked", "nope")
        with pytest.raises(UnknownPreset, match="sqr-default"):
            new_design("sqr", "cqr-default")  # another family's preset


class _Leaf(BaseModel):
    x: float = 1.0
    tags: list[str] = []


class _Tree(BaseModel):
    leaf: _Leaf = _Leaf()
    leaves: list[_Leaf] = []
    named: dict[str, _Leaf] = {}
    pair: tuple[_Leaf, float] = (_Leaf(), 2.0)
    numbers: tuple[float, ...] = (1.0, 2.0)
    array: object = None
    _note: str = PrivateAttr("kept")


def test_a_copier_copies_every_mutable_part_and_shares_the_immutable_ones():
    tree = _Tree(
        leaves=[_Leaf(x=2.0, tags=["a"])],
        named={"k": _Leaf(x=3.0)},
        array=np.arange(3.0),
    )
    copied = copier(tree)(tree)
    assert copied is not tree and copied.model_dump(exclude={"array"}) == tree.model_dump(
        exclude={"array"}
    )
    assert copied.array is not tree.array and np.array_equal(copied.array, tree.array)
    assert copied.leaf is not tree.leaf and copied.leaves[0] is not tree.leaves[0]
    assert copied.leaves[0].tags is not tree.leaves[0].tags
    assert copied.named["k"] is not tree.named["k"] and copied.pair[0] is not tree.pair[0]
    assert copied.numbers is tree.numbers  # immutable: shared
    assert copied._note == "kept" and copied.model_fields_set == tree.model_fields_set
    copied.array[0] = 9.0
    copied.leaves[0].tags.append("b")
    copied.named["k"].x = 4.0
    assert tree.array[0] == 0.0 and tree.leaves[0].tags == ["a"] and tree.named["k"].x == 3.0
