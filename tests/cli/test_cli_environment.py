"""``python -m app simulate`` with the environment options: the forces by hand, the run as the
core's with those forces in the params, a design's own environment underneath the options."""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import pytest

from app.__main__ import main
from app.core.designs import Design
from app.core.tracked.design import TrackedDesign
from app.core.tracked.dynamics import TrackedModel
from app.core.tracked.environment import Environment, apply_environment
from app.core.tracked.params import PRESETS
from app.core.tracked.simulate import simulate

G = 51.404
F_W = 998.2 * 9.81 * 0.0019
F_D = 0.5 * 998.2 * 1.0 * 0.02 * 0.2**2
N = (G - F_W) / 2
W_T = 0.05 * N
M_P = 0.5 * 2 * N * 0.2 / 4
OPTIONS = (
    "--fluid",
    "water",
    "--volume",
    "0.0019",
    "--drag-coefficient",
    "1.0",
    "--frontal-area",
    "0.02",
    "--speed",
    "0.2",
    "--rolling-coefficient",
    "0.05",
    "--transverse-coefficient",
    "0.5",
    "--contact-length",
    "0.2",
)
# a turning run: without the environment it touches the Ø250 pipe's wall at 0.25 s; go on
RUN = ("--torques", "0.3", "0.25", "--t-end", "0.5", "--dt", "0.05", "--contacts", "continue")


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


#: What the run in the pipe adds to the JSON beside the run's columns.
IN_PIPE = ("gamma", "gamma_source", "pipe", "clearance", "contacts", "stopped_at", "verdict")
IN_PIPE += ("traction",)


def _core(params, **overrides) -> dict:
    p = params.model_copy(update=overrides)
    result = simulate(TrackedModel(p), torques=(0.3, 0.25), t_end=0.5, dt=0.05)
    return json.loads(json.dumps(result.as_dict()))


def _columns(out: str) -> dict:
    """The run's columns of the CLI's JSON (without what the run in the pipe adds)."""
    got = json.loads(out)
    for key in IN_PIPE:
        got.pop(key)
    return got


def test_simulate_with_environment_options(capsys):
    code, out, err = _run(capsys, "simulate", "paper-section-8", *RUN, *OPTIONS)
    assert code == 0 and err == ""
    got = json.loads(out)
    used = got.pop("environment")
    in_pipe = {k: got.pop(k) for k in IN_PIPE}
    assert in_pipe["gamma"] == 0.0  # the design's horizontal pipe
    expected = {"F_w": F_W, "F_D": F_D, "W_t1": W_T, "W_t2": W_T, "M_p": M_P}
    assert used["forces"] == pytest.approx(expected, rel=1e-12)
    assert used["how"]["F_w"] == "ρ g V = 998.2·9.81·0.0019 (ρ from fluid 'water')"
    assert used["how"]["F_D"] == "½ ρ C_d A v² = 0.5·998.2·1·0.02·0.2² (ρ from fluid 'water')"
    assert used["how"]["W_t1"].startswith("f N = 0.05·16.3993, N = (G − F_w) cos γ / 2")
    assert got == _core(PRESETS["paper-section-8"], **used["forces"])
    # without the options: the params' own forces, no environment entry
    code, out, _ = _run(capsys, "simulate", "paper-section-8", *RUN)
    assert "environment" not in json.loads(out)
    assert json.loads(out) != got


def test_an_explicit_force_wins(capsys):
    argv = ("simulate", "paper-section-8", *RUN, *OPTIONS, "--force", "F_w", "5", "--force")
    code, out, _ = _run(capsys, *argv, "M_p", "0.25")
    assert code == 0
    used = json.loads(out)["environment"]
    assert used["forces"]["F_w"] == 5.0 and used["how"]["F_w"] == "given"
    assert used["forces"]["M_p"] == 0.25 and used["how"]["M_p"] == "given"
    assert used["forces"]["W_t1"] == pytest.approx(0.05 * (G - 5.0) / 2, rel=1e-12)


def test_csv_output_puts_the_provenance_on_stderr(tmp_path, capsys):
    target = tmp_path / "run.csv"
    code, out, err = _run(capsys, "simulate", "paper-section-8", *RUN, *OPTIONS, "-o", str(target))
    assert code == 0 and out == ""
    header, *rows = list(csv.reader(io.StringIO(target.read_text())))
    assert header[:2] == ["t", "x_C"] and "environment" not in header
    lines = err.splitlines()
    assert lines[0] == (
        f"environment: F_w = {F_W:.6g}: ρ g V = 998.2·9.81·0.0019 (ρ from fluid 'water')"
    )
    assert [line.split(" = ")[0] for line in lines] == [
        f"environment: {k}" for k in ("F_w", "F_D", "W_t1", "W_t2", "M_p")
    ]
    expected = _core(PRESETS["paper-section-8"], F_w=F_W, F_D=F_D, W_t1=W_T, W_t2=W_T, M_p=M_P)
    assert header[-1] == "clearance"  # the wall check's column
    for j, name in enumerate(header[:-1]):
        assert [float(r[j]) for r in rows] == pytest.approx(expected[name], rel=1e-12)


def _design_with_environment(tmp_path: Path) -> tuple[Path, TrackedDesign]:
    env = Environment(
        fluid="water", drag_coefficient=1.0, frontal_area=0.02, speed=0.2, rolling_coefficient=0.05
    )
    params, _ = apply_environment(PRESETS["paper-section-8"], env)
    tracked = TrackedDesign(params=params, environment=env)
    path = tmp_path / "wet.json"
    path.write_text(Design(name="wet", tracked=tracked).model_dump_json())
    return path, tracked


def test_a_designs_environment_is_in_its_params_and_the_options_apply_on_top(tmp_path, capsys):
    path, tracked = _design_with_environment(tmp_path)
    # no option: the params as they are (they already hold the environment's forces)
    code, out, _ = _run(capsys, "simulate", str(path), *RUN)
    assert code == 0
    plain = _columns(out)
    assert "environment" not in plain and plain == _core(tracked.params)
    # --speed 0.4: the drag anew in the design's water, C_d and A; the rest as before
    code, out, _ = _run(capsys, "simulate", str(path), *RUN, "--speed", "0.4")
    got = _columns(out)
    used = got.pop("environment")
    assert used["forces"]["F_D"] == pytest.approx(0.5 * 998.2 * 0.02 * 0.4**2, rel=1e-12)
    assert used["forces"]["F_w"] == pytest.approx(F_W, rel=1e-12)
    assert used["forces"]["W_t1"] == pytest.approx(W_T, rel=1e-12)
    assert used["how"]["F_D"].endswith("·0.4² (ρ from fluid 'water')")
    assert got == _core(tracked.params, F_D=used["forces"]["F_D"])
    # --volume changes the buoyancy and so the net normal load of the rolling resistance
    code, out, _ = _run(capsys, "simulate", str(path), *RUN, "--volume", "0.003")
    used = json.loads(out)["environment"]
    f_w = 998.2 * 9.81 * 0.003
    assert used["forces"]["F_w"] == pytest.approx(f_w, rel=1e-12)
    assert used["forces"]["W_t2"] == pytest.approx(0.05 * (G - f_w) * math.cos(0) / 2, rel=1e-12)


def test_fluid_option_replaces_a_designs_density(tmp_path, capsys):
    env = Environment(density=1000.0)
    params, _ = apply_environment(PRESETS["paper-section-8"], env)
    path = tmp_path / "dense.json"
    tracked = TrackedDesign(params=params, environment=env)
    path.write_text(Design(name="dense", tracked=tracked).model_dump_json())
    code, out, _ = _run(capsys, "simulate", str(path), *RUN, "--fluid", "oil")
    used = json.loads(out)["environment"]
    assert used["forces"]["F_w"] == pytest.approx(850.0 * 9.81 * 0.0019, rel=1e-12)
    assert "fluid 'oil'" in used["how"]["F_w"]


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--density", "-1"], "invalid environment: --density: Input should be greater than 0"),
        (["--speed", "nan"], "invalid environment: --speed:"),
        (["--force", "X", "1"], "--force: unknown force 'X'"),
        (["--force", "F_D", "lots"], "--force F_D: not a number"),
        (["--force", "F_D", "-1"], "invalid environment: --force F_D:"),
        (
            ["--density", "25000", "--gravity", "100", "--volume", "100"],
            "invalid environment: F_w: Input should be less than or equal to 100000000",
        ),
    ],
)
def test_bad_environment_options(capsys, argv, message):
    code, out, err = _run(capsys, "simulate", "paper-section-8", *RUN, *argv)
    assert code == 1 and out == ""
    assert err.startswith("error: " + message), err
    assert len(err.strip().splitlines()) == 1


def test_bad_choice_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", "paper-section-8", "--fluid", "mud"])
    assert exc.value.code == 2
    capsys.readouterr()


def test_help_lists_the_environment_options(capsys):
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    out = capsys.readouterr().out
    for flag in ("--fluid", "--volume", "--drag-coefficient", "--rolling-coefficient", "--force"):
        assert flag in out
