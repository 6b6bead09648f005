"""The pages keep no copy of the server's word lists: no word of ``GET /api/vocabulary``'s
lists appears as a string literal (or as an ``<option>``) in ``static/``; the pages read the
lists from the vocabulary. The few literals that name one word on purpose are listed with
the reason."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from app.core.vocabulary import vocabulary

STATIC = Path(__file__).resolve().parents[2] / "static"
ALLOWED = {
    # the trajectory preset that swings a track up sets the load case it is meant for
    ("js/drives.js", "lift_track"),
    # the one orientation whose inclination input is enabled
    ("js/drives.js", "inclined"),
    # how each verdict looks: the style sheet's class of each (the keys of a style map)
    ("js/validation.js", "not run"),
}


def _words() -> dict[str, str]:
    v = vocabulary()
    lists = {
        "load case": [t.name for t in v.load_cases],
        "surface": [t.name for t in v.surfaces],
        "orientation": v.orientations,
        "export format": v.export_formats,
        "drive": v.drives,
        "servo": [t.name for t in v.servos],
        "analysis": [t.name for t in v.analyses],
        "sampling": [t.name for t in v.samplings],
        "contact policy": [w.name for w in v.contact_policies]
        + [w.label for w in v.contact_policies],
        "run kind": [w.label for w in v.run_kinds],
        "verdict": [t.name for t in v.verdicts],
        "paper": [w.label for w in v.papers] + [w.description for w in v.papers],
        "family title": [f.title for f in v.families],
        "preset": [p.name for f in v.families for p in f.presets],
    }
    return {word: kind for kind, words in lists.items() for word in words}


def _literals(text: str) -> set[str]:
    quoted = re.findall(r"\"([^\"\n]*)\"|'([^'\n]*)'|`([^`\n]*)`", text)
    options = re.findall(r"<option[^>]*>([^<]*)</option>", text)
    values = re.findall(r"value=\"([^\"]*)\"", text)
    return {s for group in quoted for s in group if s} | set(options) | set(values)


def test_no_page_declares_a_word_list_of_the_vocabulary():
    words = _words()
    assert len(words) > 40
    found = []
    for path in sorted(STATIC.rglob("*")):
        if path.suffix not in (".js", ".html"):
            continue
        rel = path.relative_to(STATIC).as_posix()
        for literal in _literals(path.read_text(encoding="utf-8")):
            if literal in words and (rel, literal) not in ALLOWED:
                found.append(f"{rel}: {words[literal]} {literal!r}")
    assert found == [], "word lists re-declared in the pages:\n" + "\n".join(found)


def test_the_check_finds_a_re_declared_word():
    page = "const CASES = ['lift_track', \"vertical_press\"];\n<option>agrees</option>"
    literals = _literals(page)
    assert {"lift_track", "vertical_press", "agrees"} <= literals


def test_no_page_declares_a_number_bound():
    """Number inputs take min/max from the vocabulary's ``fields`` (the core's bounds)."""
    found = []
    for path in sorted(STATIC.rglob("*")):
        if path.suffix in (".js", ".html"):
            text = path.read_text(encoding="utf-8")
            for m in re.finditer(r"<input[^>]*\b(min|max)=\"|\b(min|max): \"[-\d]", text):
                found.append(f"{path.relative_to(STATIC).as_posix()}: {m.group(0)}")
    assert found == []


def test_the_pages_fields_are_the_cores_bounds():
    from app.core.sweeps.spec import SweepSpec
    from app.core.tracked.design import DriveSetup
    from app.core.tracked.servos import MIN_RATED_FRACTION
    from app.core.tracked.traction import MIN_MU

    fields = vocabulary().fields
    assert (fields["drives.rated_fraction"].minimum, fields["drives.rated_fraction"].maximum) == (
        MIN_RATED_FRACTION,
        1.0,
    )
    assert fields["drives.rated_fraction"].default == DriveSetup().rated_fraction
    assert fields["traction.mu"].minimum == MIN_MU
    assert fields["pipe.inclination"].maximum == pytest.approx(math.pi / 2)
    assert fields["pipe.inclination"].unit == "rad"
    assert fields["trajectory.t_end"].exclusive_minimum and fields["trajectory.t_end"].minimum == 0
    assert (
        fields["sweep.n"].minimum
        == SweepSpec.model_json_schema()["properties"]["n"]["anyOf"][0]["minimum"]
    )
