"""``python -m app sqr DESIGN --closed-loop``: the SQR's path follower from the command line."""

from __future__ import annotations

import json
import math

import pytest

from app.__main__ import main
from app.core.control.sqr import run_controlled
from app.core.control.sqr_setup import SqrController
from app.core.rolling.design import get_preset


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_closed_loop_circle_prints_the_control_record(capsys):
    code, out, _ = _run(
        capsys, "sqr", "sqr-default", "--path", "circle", "--radius", "0.5", "--t-end", "6"
    )
    assert code == 0
    data = json.loads(out)
    assert data["kind"] == "controlled"
    c = data["control"]
    assert len(c["series"]["t"]) == round(6 / 0.02)
    core = run_controlled(
        get_preset("sqr-default"),
        SqrController(path="circle", radius=0.5),
        t_end=6.0,
        dt=0.05,
    )
    assert c["metrics"]["path_error_max"] == pytest.approx(core.metrics.path_error_max)
    # the set-point runs round the circle of 0.5 m about (0, 0.5)
    r = [
        math.hypot(x, y - 0.5)
        for x, y in zip(c["series"]["x_set"], c["series"]["y_set"], strict=True)
    ]
    assert max(abs(v - 0.5) for v in r) < 1e-9


def test_closed_loop_flag_runs_the_papers_square_by_default(capsys):
    code, out, _ = _run(capsys, "sqr", "sqr-default", "--closed-loop", "--t-end", "3")
    assert code == 0
    data = json.loads(out)
    assert data["control"]["gains"]["derived"]
    assert data["control"]["series"]["heading_set"][0] == 0.0


def test_bad_controller_flag_is_refused_by_the_field(capsys):
    with pytest.raises(SystemExit):
        main(["sqr", "sqr-default", "--period", "0"])
    assert "period" in capsys.readouterr().err
