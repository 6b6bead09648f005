"""The run files the studios' Download buttons send: the API's numbers, units in the header,
named after the design."""

from __future__ import annotations

import csv
import io
import json

import pytest

from app.core.rolling.design import RollingDesign, RunSetup
from app.core.rolling.runs import run_rolling
from app.core.tracked.design import TrackedDesign
from app.core.tracked.simulation_run import run_simulation
from app.viewer.run_download import file_name, rolling_run_files, tracked_run_files


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("Pipe robot 2", "Pipe robot 2 - run.csv"),
        ('a/b\\c: "d"?', "a b c d - run.csv"),  # no path separators, no reserved characters
        ("  ..  ", "design - run.csv"),
    ],
)
def test_file_name(name, expected):
    assert file_name(name, "csv") == expected


def _rows(text: str) -> list[list[str]]:
    return list(csv.reader(io.StringIO(text)))


def test_tracked_run_csv_has_units_and_the_core_numbers():
    run = run_simulation(TrackedDesign().model_copy(), max_samples=2000, timeout_s=30)
    files = tracked_run_files(run)
    header, *rows = _rows(files.content("csv").decode())
    assert header[:3] == ["t [s]", "x_C [m]", "y_C [m]"]
    assert "M_n1 [N·m]" in header and "a_s [m/s²]" in header and "clearance [m]" in header
    columns = run.columns()
    assert len(rows) == len(columns["t"])
    last = dict(zip(header, rows[-1], strict=True))
    # the numbers round-trip exactly (repr), as the API's CSV
    assert float(last["s_C [m]"]) == columns["s_C"][-1]
    assert float(last["beta [rad]"]) == columns["beta"][-1]
    report = json.loads(files.content("json"))
    assert report["units"]["v_s"] == "m/s" and report["s_C"] == columns["s_C"]


def test_rolling_run_csv_names_every_column_with_its_unit():
    traj = run_rolling(RollingDesign(), RunSetup(t_end=1.0), max_samples=2000, timeout_s=30)
    files = rolling_run_files(traj)
    header, *rows = _rows(files.content("csv").decode())
    assert header[:2] == ["t [s]", "x [m]"]
    assert all(h.endswith("]") and " [" in h for h in header)
    assert "motor_torques[0] [N·m]" in header
    last = dict(zip(header, rows[-1], strict=True))
    assert float(last["x [m]"]) == float(traj.x[-1])
    assert json.loads(files.content("json"))["units"]["heading"] == "rad"
