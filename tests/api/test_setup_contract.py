"""A set-up field has one set of bounds, one word list and one default wherever it is
accepted: the API's request schemas (/openapi.json), the design model, the CLI's flag and a
sweep that sets it by its dotted path.

The bounds and words of every layer are read from what that layer enforces (the published
schema, argparse's type and choices, the sweep planner's check), not from the core model, so
a bound re-declared anywhere and changed there fails here.
"""

from __future__ import annotations

import argparse
import math
from typing import NamedTuple

import pytest

from app.__main__ import build_parser as cli_parser
from app.core.designs import new_design
from app.core.sweeps.spec import ParameterSpec, SweepSpecError, check_parameter, full_path

BOUND_KEYS = ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum")


class Accepted(NamedTuple):
    """Where a set-up field is accepted.  ``requests``: request schemas taking it (by the
    same name); ``cli``: (command, flag dest) or None; ``design_default``: the requests' and
    the flag's default may be null, meaning "the stored design's value" (a request with a
    ``design_id``, a flag over the design's set-up)."""

    setup: str
    name: str
    requests: tuple[str, ...]
    cli: tuple[str, str] | None
    family: str
    path: str
    design_default: bool = False


FIELDS = [
    *(
        Accepted("AnalysisSetup", n, ("AnalyzeRequest",), ("sqr", n), "sqr", f"setup.analysis.{n}")
        for n in ("gamma", "T_c", "gamma_v", "omega")
    ),
    *(
        Accepted("GaitSetup", n, ("GaitRequest",), None, "sqr", f"setup.gait.{n}")
        for n in ("state", "stride", "step_height", "t_shift", "t_swing", "cycles")
    ),
    Accepted(
        "ElbowSetup",
        "bend_radius",
        ("ElbowRequest",),
        ("elbow", "bend_radius"),
        "tracked",
        "elbow.bend_radius",
    ),
    Accepted(
        "ElbowSetup", "plane", ("ElbowRequest",), ("elbow", "plane"), "tracked", "elbow.plane"
    ),
    *(
        Accepted(
            "SimulationSetup",
            n,
            ("TrackedSimulateRequest",),
            ("simulate", n),
            "tracked",
            f"simulation.{n}",
        )
        for n in ("mode", "t_end", "dt", "gamma", "contacts")
    ),
    *(
        Accepted("RunSetup", n, ("RollingSimulateRequest",), ("sqr", dest), "sqr", f"setup.run.{n}")
        for n, dest in (
            ("omega", "speed"),
            ("lam", "lam"),
            ("drive", "drive"),
            ("t_end", "t_end"),
            ("dt", "dt"),
        )
    ),
    *(
        Accepted("RunSetup", n, ("RollingSimulateRequest",), None, "sqr", f"setup.run.{n}")
        for n in ("kind", "T_c", "gamma_v")
    ),
    Accepted(
        "DriveSetup", "load_case", (), ("drive-torques", "load_case"), "tracked", "drives.load_case"
    ),
    Accepted(
        "DriveSetup",
        "placement",
        ("DriveTorquesRequest",),
        ("drive-torques", "placement"),
        "tracked",
        "drives.placement",
    ),
    Accepted(
        "DriveSetup",
        "payload",
        ("DriveTorquesRequest",),
        ("drive-torques", "payload"),
        "tracked",
        "drives.payload",
    ),
    Accepted(
        "DriveSetup",
        "rated_fraction",
        ("DriveTorquesRequest", "TractionRequest"),
        ("drive-torques", "rated_fraction"),
        "tracked",
        "drives.rated_fraction",
        True,
    ),
    Accepted(
        "DriveSetup",
        "safety_factor",
        ("TractionRequest",),
        ("traction", "safety_factor"),
        "tracked",
        "drives.safety_factor",
    ),
]


@pytest.fixture(scope="module")
def components(client) -> dict:
    return client.get("/openapi.json").json()["components"]["schemas"]


def _variants(prop: dict) -> list[dict]:
    """The non-null alternatives of a property (an optional field is an anyOf with null)."""
    return [p for p in prop.get("anyOf", [prop]) if p.get("type") != "null"]


def _limits(prop: dict) -> dict:
    out: dict = {}
    for p in _variants(prop):
        out.update({k: p[k] for k in BOUND_KEYS if k in p})
    return out


def _words(prop: dict) -> list | None:
    for p in _variants(prop):
        if "enum" in p:
            return list(p["enum"])
    return None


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


def _sweep_takes(family: str, path: str, value) -> bool:
    try:
        check_parameter(
            new_design(family), full_path(family, path), ParameterSpec(values=[value]), path
        )
    except SweepSpecError:
        return False
    return True


@pytest.mark.parametrize("field", FIELDS, ids=lambda f: f"{f.setup}.{f.name}")
def test_a_setup_field_is_the_same_everywhere(components, field: Accepted):
    design_prop = components[field.setup]["properties"][field.name]
    limits, words = _limits(design_prop), _words(design_prop)
    assert limits or words, f"{field.setup}.{field.name} has neither bounds nor words"
    default = design_prop.get("default")

    for schema in field.requests:
        request_prop = components[schema]["properties"][field.name]
        assert _limits(request_prop) == limits, schema
        assert _words(request_prop) == words, schema
        got = request_prop.get("default")
        assert got == default or (field.design_default and got is None), schema

    integer = design_prop.get("type") == "integer"
    for value, taken in _edges(limits):
        if integer and int(value) != value:
            continue
        v = int(value) if integer else value
        assert _sweep_takes(field.family, field.path, v) is taken, (field.path, v)
    for word in words or ():
        assert _sweep_takes(field.family, field.path, word), (field.path, word)
    if words:
        assert not _sweep_takes(field.family, field.path, "no-such-word")

    if field.cli is None:
        return
    action = _cli_action(*field.cli)
    assert action.default is None or action.default == default  # None: the design's own value
    if words:
        assert list(action.choices) == words
    for value, taken in _edges(limits):
        if taken:
            assert math.isclose(float(action.type(repr(value))), value)
        else:
            with pytest.raises(argparse.ArgumentTypeError):
                action.type(repr(value))


def test_the_older_rolling_shapes_are_read_as_the_setup():
    """The request's input aliases (older clients' ``motors`` and ``trajectory``) become the
    run set-up's own fields, so their bounds are the set-up's."""
    from app.api.schemas.rolling import RollingSimulateRequest
    from app.core.rolling.design import RUN_DEFAULTS

    req = RollingSimulateRequest.model_validate({"trajectory": {"kind": "circle", "omega": 1.5}})
    assert (req.kind, req.drive, req.t_end) == ("circle", 1.5, RUN_DEFAULTS["circle"].t_end)
    with pytest.raises(ValueError, match="drive"):
        RollingSimulateRequest.model_validate({"trajectory": {"kind": "circle", "omega": 1e4}})
    req = RollingSimulateRequest.model_validate({"motors": [1, "2", 3, 4]})
    assert req.kind == "functions" and req.functions == ("1", "2", "3", "4")


@pytest.mark.parametrize(
    ("request_schema", "setup"),
    [
        ("TrackedSimulateRequest", "SimulationSetup"),
        ("RollingSimulateRequest", "RunSetup"),
        ("GaitRequest", "GaitSetup"),
        ("AnalyzeRequest", "AnalysisSetup"),
        ("ElbowRequest", "ElbowSetup"),
    ],
)
def test_a_request_takes_every_field_of_its_setup_as_the_setup_declares_it(
    components, request_schema, setup
):
    """The request is the set-up (each of its fields, with the same schema: type, bounds,
    words, default, description), plus what only a request sets."""
    theirs = components[setup]["properties"]
    ours = components[request_schema]["properties"]
    assert set(theirs) <= set(ours)
    for name, prop in theirs.items():
        assert ours[name] == prop, f"{request_schema}.{name}"
