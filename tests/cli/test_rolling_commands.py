"""``python -m app sqr``: the rolling analysis and runs, checked against hand closed forms."""

from __future__ import annotations

import csv
import io
import json
import math

import pytest

from app.__main__ import main


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_analyze_shell_inertia_eq_28(capsys):
    code, out, _ = _run(capsys, "sqr", "sqr-default", "--model", "paper")
    assert code == 0
    result = json.loads(out)
    # Eq 28 for the sqr-default shell: R1 = 0.12 m, R2 = 0.117 m, M_ball = 0.6 kg.
    r1, r2, m = 0.12, 0.117, 0.6
    assert result["I_ball"] == pytest.approx(0.4 * m * (r1**5 - r2**5) / (r1**3 - r2**3), rel=1e-12)


def test_constant_run_rolls_at_omega_r1(capsys):
    code, out, _ = _run(
        capsys,
        "sqr",
        "sqr-default",
        "--run",
        "constant",
        "--speed",
        "2",
        "--t-end",
        "30",
        "--format",
        "csv",
    )
    assert code == 0
    rows = list(csv.DictReader(io.StringIO(out)))
    # Steady rolling: v = ω_rel·R1 = 2·0.12 m/s once the motors are at speed.
    assert float(rows[-1]["speed"]) == pytest.approx(2 * 0.12, rel=0.02)


def test_tracked_design_is_refused_in_one_line(capsys):
    code, out, err = _run(capsys, "sqr", "paper-section-8")
    assert code == 1 and out == "" and err.count("\n") == 1 and "not a rolling" in err


def test_paper_slope_limit_eq_39_is_r_mc_over_r1(capsys):
    _, out, _ = _run(capsys, "sqr", "sqr-default", "--model", "paper")
    result = json.loads(out)
    assert result["max_slope"] == pytest.approx(math.asin(result["r_mc"] / 0.12), rel=1e-9)


def test_analyze_csv_is_the_json(capsys):
    _, out, _ = _run(capsys, "sqr", "sqr-default", "--gamma", "0.1")
    result = json.loads(out)
    code, out, err = _run(capsys, "sqr", "sqr-default", "--gamma", "0.1", "--format", "csv")
    assert code == 0, err
    rows = {r["quantity"]: float(r["value"]) for r in csv.DictReader(io.StringIO(out))}
    assert rows == result  # every entry, exactly (shortest round-trip repr)


@pytest.mark.parametrize(
    ("design", "runs"), [("sqr-default", "constant|square|circle"), ("cqr-default", "constant")]
)
def test_simulate_of_a_rolling_design_points_at_the_sqr_command(capsys, design, runs):
    code, out, err = _run(capsys, "simulate", design)
    assert code == 1 and out == "" and err.count("\n") == 1
    assert err == (
        f"error: simulate: the {design[:3]} family runs with `sqr {design} --run {runs}` "
        "(simulate runs the tracked robot)\n"
    )
    # The command it names works: its first run kind on the same design.
    hint = err.split("`")[1].split()
    argv = [*hint[:-1], runs.split("|")[0], "--t-end", "0.1"]
    code, out, err = _run(capsys, *argv)
    assert code == 0, err
    assert json.loads(out)["t"][0] == 0


def test_a_run_is_the_designs_run_setup_with_the_flags_over_it(capsys):
    """``--run KIND`` runs the design's run set-up: the kind's own duration and step
    (RUN_DEFAULTS) unless given, a flag outside its field's bounds refused by argparse."""
    from app.core.rolling.design import RUN_DEFAULTS

    code, out, _ = _run(capsys, "sqr", "sqr-default", "--run", "circle", "--t-end", "2")
    assert code == 0
    got = json.loads(out)
    assert got["kind"] == "circle" and got["t"][-1] == pytest.approx(2.0)
    assert got["t"][1] == pytest.approx(RUN_DEFAULTS["circle"].dt)
    assert got["summary"]["omega"] == pytest.approx(2.0)  # the set-up's drive
    with pytest.raises(SystemExit):
        _run(capsys, "sqr", "sqr-default", "--run", "circle", "--lam", "2.0")
    code, out, _ = _run(
        capsys,
        "sqr",
        "sqr-default",
        "--run",
        "functions",
        "--t-end",
        "1",
        "--functions",
        "1",
        "1",
        "1",
        "1",
    )
    assert code == 0 and json.loads(out)["kind"] == "functions"
