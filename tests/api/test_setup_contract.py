"""A set-up field has one set of bounds and one default wherever it is accepted: the API's
request schema (/openapi.json), the design model, the CLI's flag and a sweep that sets it."""

from __future__ import annotations

import argparse
import math

import pytest

from app.__main__ import build_parser as cli_parser
from app.core.designs import new_design
from app.core.sweeps.spec import ParameterSpec, SweepSpecError, check_parameter, full_path

BOUND_KEYS = ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")

# (set-up model, request schema, field, CLI command or None, family, sweep path)
FIELDS = [
    *(
        ("AnalysisSetup", "AnalyzeRequest", name, "sqr", "sqr", f"setup.analysis.{name}")
        for name in ("gamma", "T_c", "gamma_v", "omega")
    ),
    *(
        ("GaitSetup", "GaitRequest", name, None, "sqr", f"setup.gait.{name}")
        for name in ("stride", "step_height", "t_shift", "t_swing", "cycles")
    ),
    ("ElbowSetup", "ElbowRequest", "bend_radius", "elbow", "tracked", "elbow.bend_radius"),
]


@pytest.fixture(scope="module")
def components(client) -> dict:
    return client.get("/openapi.json").json()["components"]["schemas"]


def _limits(prop: dict) -> dict:
    return {k: prop[k] for k in BOUND_KEYS if k in prop}


def _cli_action(command: str, dest: str) -> argparse.Action:
    parser = cli_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return next(a for a in sub.choices[command]._actions if a.dest == dest)


def _edges(limits: dict) -> list[tuple[float, bool]]:
    """Values at and just beyond each bound, and whether the field takes them."""
    out = []
    for key, value in limits.items():
        step = max(abs(value), 1.0) * 1e-6
        outward = -step if "inimum" in key else step
        out.append((value, not key.startswith("exclusive")))
        out.append((value + outward, False))
    return out


@pytest.mark.parametrize(("setup", "request_schema", "name", "command", "family", "path"), FIELDS)
def test_a_setup_field_is_the_same_everywhere(
    components, setup, request_schema, name, command, family, path
):
    design_prop = components[setup]["properties"][name]
    request_prop = components[request_schema]["properties"][name]
    limits = _limits(design_prop)
    assert limits, f"{setup}.{name} has no bounds"
    assert _limits(request_prop) == limits
    assert request_prop.get("default") == design_prop.get("default")

    design = new_design(family)
    full = full_path(family, path)
    for value, taken in _edges(limits):
        v = int(value) if design_prop.get("type") == "integer" else value
        if isinstance(v, int) and v != value:
            continue
        spec = ParameterSpec(values=[v])
        if taken:
            check_parameter(design, full, spec, path)
        else:
            with pytest.raises(SweepSpecError):
                check_parameter(design, full, spec, path)

    if command is None:
        return
    action = _cli_action(command, name)
    if action.default is not None:  # None: the design's own value
        assert action.default == design_prop.get("default")
    for value, taken in _edges(limits):
        if taken:
            assert math.isclose(float(action.type(repr(value))), value)
        else:
            with pytest.raises(argparse.ArgumentTypeError):
                action.type(repr(value))
