"""Without MuJoCo (a test extra) the report still runs: the rows that need it say the engine
is not installed, keep the paper's and the studio's values, and the report lists MuJoCo
without a version."""

from __future__ import annotations

import sys

import pytest

from app.core.validation.cases import CASES
from app.core.validation.engines import MUJOCO_MISSING, versions


@pytest.fixture
def no_mujoco(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco → ImportError


@pytest.mark.parametrize("name", ["tracked-eom", "tracked-drives", "rolling-eq38-39-slope"])
def test_mujoco_rows_are_not_run(no_mujoco, name):
    rows = CASES[name].run()
    assert rows
    for row in rows:
        assert row.verdict == "not run", row.id
        assert row.reason == f"{MUJOCO_MISSING} is not installed"
        assert row.check.value is None and row.check.text == "not installed"
        assert row.studio[0].value is not None  # the studio's value is still shown
        assert row.rel_diff is None


def test_cases_without_mujoco_keep_their_verdicts(no_mujoco):
    rows = CASES["tracked-kinematics"].run() + CASES["rolling-mass"].run()
    assert {r.verdict for r in rows} <= {"agrees", "differs"}


def test_versions_name_the_missing_engine(no_mujoco):
    engines = {e.name: e.version for e in versions()}
    assert engines["MuJoCo"] is None
    assert engines["NumPy"] and engines["Python"]
