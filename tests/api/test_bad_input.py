"""Bad input, systematically: every POST/PUT/PATCH route gets a battery of malformed bodies
derived from its OpenAPI request schema, every route with path or query parameters gets weird
values for them.

The product rule under test: bad input gets a clear 422 naming the field, never a 500, a hang
or a crash; every request is bounded.  So for each request:

* the status is never 5xx;
* a 422 has a ``detail`` list whose first entry's ``loc`` names a field (more than just
  ``["body"]``) when a field is at fault, and for a wrong *type* some entry names that field;
* the request returns within ``WATCHDOG_S`` (a hang guard, not a performance assertion).

The battery per field: numbers as a string, ``"NaN"``, ``"Infinity"``, ``±1e308``, negative,
0, the smallest float 5e-324 and the literals ``NaN`` and ``1e999``; integers also as 1.5 and
10³⁰; strings as 100 kB and as a lone UTF-16 surrogate; arrays as 10⁶ elements (or far beyond
their ``maxItems``) and as a scalar; objects as a list, a string and with an unknown field;
each required field missing.  Whole bodies: not JSON, invalid UTF-8, nested 10⁵ deep, a list /
string / null / number instead of an object.  Routes with many fields get a deterministic
sample of their field cases (``CASES_PER_ROUTE``); set ``STUDIO_BAD_INPUT_ALL=1`` to send
every case.
"""

from __future__ import annotations

import copy
import json
import os
import random
import threading
import time
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import quote

import pytest
from fastapi.testclient import TestClient

from app.api.main import create_app
from app.core.config import Settings
from app.core.designs import new_design

WATCHDOG_S = 20.0
CASES_PER_ROUTE = 0 if os.environ.get("STUDIO_BAD_INPUT_ALL") else 70
BIG_STRING = "x" * 100_000
HUGE_ARRAY_LEN = 1_000_000
MUTATING = ("post", "put", "patch")

PIPE = {"shape": "circular", "diameter": 0.25, "orientation": "horizontal"}
DESIGN_ID = "{design_id}"  # replaced by the fixture's design

# A small valid body per route: the battery changes one thing at a time, so that the request
# gets as far as the field under test (and valid variants stay cheap to compute).
BASES: dict[tuple[str, str], Any] = {
    ("post", "/api/motion/evaluate"): {"expr": "IF(time-1: 1, 5, 0)", "t": [0.0, 1.0]},
    ("post", "/api/tracked/kinematics"): {"alpha_dot": [1.0, 1.2], "beta": 0.1, "gamma": 0.0},
    ("post", "/api/tracked/torques"): {
        "alpha_dot": [1.0, 1.2],
        "alpha_ddot": [0.0, 0.1],
        "environment": {"fluid": "water", "rolling_coefficient": 0.05},
    },
    ("post", "/api/tracked/environment"): {
        "environment": {
            "fluid": "water",
            "drag_coefficient": 1.0,
            "frontal_area": 0.02,
            "speed": 0.2,
            "rolling_coefficient": 0.05,
            "transverse_coefficient": 0.5,
            "contact_length": 0.2,
        }
    },
    ("post", "/api/tracked/simulate"): {
        "torques": [0.1, "0.1*SIN(time)"],
        "t_end": 0.2,
        "dt": 0.05,
        "initial": {"alpha_dot1": 0.0},
    },
    ("post", "/api/tracked/fit"): {"pipe": PIPE, "joints": {"left_arm": 0.6723}},
    ("post", "/api/tracked/autofit"): {"pipe": PIPE},
    ("post", "/api/tracked/envelope"): {"mechanism": {"arm_length": 0.053}},
    ("post", "/api/tracked/elbow"): {
        "pipe": PIPE,
        "bend_radius": 0.5,
        "joints": {"left_arm": 0.6723},
    },
    ("post", "/api/tracked/drive-torques"): {
        "load_case": "custom",
        "loads": {
            "gravity": [0.0, 0.0, -9.81],
            "track_forces": [{"side": "left", "force": [0, 0, 1]}],
        },
        "trajectory": {"t_end": 0.1, "dt": 0.05, "drives": {"left_arm": {"expression": "0.6723"}}},
        "servos": {"left_arm": "hitec_hs7950th"},
    },
    ("post", "/api/tracked/traction"): {"pipe": {**PIPE, "orientation": "vertical"}, "mu": 0.5},
    ("post", "/api/tracked/export/pipe"): {"pipe": PIPE, "format": "stl", "length": 0.2},
    ("post", "/api/tracked/export/{fmt}"): {"joints": {"left_arm": 0.6723}},
    ("post", "/api/rolling/sqr/analyze"): {"preset": "sqr-default", "gamma": 0.1},
    ("post", "/api/control/step-response"): {
        "design": new_design("sqr").model_dump(mode="json"),
        "loop": "position_13",
        "amplitude": 0.005,
        "t_end": 0.2,
    },
    ("post", "/api/rolling/sqr/simulate"): {
        "trajectory": {"kind": "constant", "omega": 1.0},
        "t_end": 0.2,
        "dt": 0.05,
    },
    ("post", "/api/rolling/cqr/leg-torque"): {"leg": 1, "phi_roll": 0.2},
    ("post", "/api/rolling/gait"): {"cycles": 1, "dt": 0.1},
    ("post", "/api/designs"): {"name": "bad-input", "family": "tracked"},
    ("post", "/api/designs/import"): None,  # the fixture's design file
    ("put", "/api/designs/{design_id}"): {"revision": 1, "name": "renamed"},
    ("post", "/api/designs/{design_id}/fork"): {"name": "fork"},
    ("post", "/api/designs/{design_id}/undelete"): None,
    ("post", "/api/designs/{design_id}/revisions/{revision}/restore"): None,
    ("post", "/api/sweeps"): {
        "family": "tracked",
        "parameters": {"pipe.diameter": {"grid": [0.2, 0.3, 2]}},
        "analyses": ["fit"],
    },
    ("post", "/api/sweeps/{sweep_id}/points/{index}/design"): {"name": "point"},
    ("post", "/api/optimize"): {
        "variables": {"mechanism.arm_length": {"lo": 0.05, "hi": 0.06}},
        "objective": "envelope.round_min_diameter",
        "max_evaluations": 2,
    },
    ("post", "/api/optimize/jobs"): {
        "variables": {"mechanism.arm_length": {"lo": 0.05, "hi": 0.06}},
        "objective": "envelope.round_min_diameter",
        "max_evaluations": 2,
    },
    ("post", "/api/optimize/jobs/{job_id}/design"): None,
}

WEIRD_PATH_VALUES = [
    "a" * 5000,
    "ünïcødé-🚀",
    "..",
    "../../etc/passwd",
    "%00",
    " ",
    "-1",
    "0",
    "1e308",
    "NaN",
    "99999999999999999999999999",
    "'; DROP TABLE designs; --",
]
WEIRD_QUERY_VALUES = [
    "abc",
    "-1",
    "1e308",
    "NaN",
    "99999999999999999999999999",
    "",
    "ünï🚀",
    "%_\\'\"",  # LIKE wildcards, escape, quotes
    "y" * 20_000,  # the test client refuses a query of 64 kB
]


# ------------------------------------------------------------------------------ the app
@pytest.fixture(scope="module")
def client(tmp_path_factory) -> TestClient:
    settings = Settings(
        viewer_enabled=False,
        data_dir=tmp_path_factory.mktemp("bad-input-data"),
        max_sweep_points=10,
        simulation_timeout_s=10.0,
    )
    with TestClient(create_app(settings), raise_server_exceptions=False) as c:
        yield c


@pytest.fixture(scope="module")
def design(client) -> dict:
    r = client.post("/api/designs", json={"name": "target", "family": "tracked"})
    assert r.status_code == 201, r.text
    return r.json()


@pytest.fixture(scope="module")
def sweep(client) -> dict:
    """A finished sweep (the routes of its points need one)."""
    r = client.post("/api/sweeps", json=BASES[("post", "/api/sweeps")])
    assert r.status_code == 202, r.text
    deadline = time.monotonic() + 60
    while (body := client.get(f"/api/sweeps/{r.json()['id']}").json())["status"] in (
        "queued",
        "running",
    ) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert body["status"] == "done", body
    return body


@pytest.fixture(scope="module")
def openapi(client) -> dict:
    return client.app.openapi()


def _operations() -> list[tuple[str, str, dict]]:
    app = create_app(Settings(viewer_enabled=False, storage="memory"))
    spec = app.openapi()
    return [(m, p, op) for p, ops in spec["paths"].items() for m, op in ops.items()]


OPERATIONS = _operations()
BODY_ROUTES = [(m, p) for m, p, _ in OPERATIONS if m in MUTATING]
PARAM_ROUTES = [(m, p) for m, p, op in OPERATIONS if op.get("parameters")]


def test_every_mutating_route_has_a_base_body():
    assert sorted(BODY_ROUTES) == sorted(BASES), "add the new route to BASES"


# ------------------------------------------------------------------------------ schema walk
class _Schemas:
    def __init__(self, spec: dict):
        self.components = spec.get("components", {}).get("schemas", {})

    def deref(self, s: dict) -> dict:
        while "$ref" in s:
            s = self.components[s["$ref"].rsplit("/", 1)[-1]]
        return s


def _json_type(value: Any) -> str | None:
    if value is None:
        return None
    if isinstance(value, bool):
        return "boolean"
    if isinstance(value, int):
        return "integer"
    if isinstance(value, float):
        return "number"
    if isinstance(value, str):
        return "string"
    if isinstance(value, list):
        return "array"
    return "object"


def _option_matches(s: dict, value: Any) -> bool:
    t = _json_type(value)
    st = s.get("type")
    if t is None:
        return False
    if st == t or (st == "number" and t == "integer"):
        if t == "object" and isinstance(value, dict):
            for name, prop in s.get("properties", {}).items():
                const = prop.get(
                    "const",
                    (prop.get("enum") or [None])[0] if len(prop.get("enum") or []) == 1 else None,
                )
                if const is not None and name in value and value[name] != const:
                    return False
        return True
    return False


def _pick(schemas: _Schemas, options: list[dict], value: Any) -> dict | None:
    options = [schemas.deref(o) for o in options]
    options = [o for o in options if o.get("type") != "null"]
    for o in options:
        if _option_matches(o, value):
            return o
    for o in options:  # absent value: prefer an object, then a number, then anything
        if o.get("type") == "object" or "properties" in o:
            return o
    for o in options:
        if o.get("type") in ("number", "integer"):
            return o
    return options[0] if options else None


@dataclass
class Leaf:
    path: tuple
    kind: str  # number, integer, string, boolean, array, object, map, enum
    schema: dict
    required: list[str] = field(default_factory=list)
    types: frozenset = frozenset()  # the JSON types a union there also takes


def _walk(
    schemas: _Schemas,
    s: dict | None,
    value: Any,
    path: tuple,
    out: list[Leaf],
    fresh: dict[tuple, Any],
    depth: int = 0,
    types: frozenset = frozenset(),
):
    """Leaves of the schema ``s`` (and of the value ``value`` there) into ``out``; ``fresh``
    gets what a container missing from the base body starts as when a leaf in it is set
    (a tuple's length of zeros, a tagged union's tag)."""
    if depth > 8:
        return
    if s is None:  # no schema (the import route): walk the value itself
        kind = _json_type(value)
        if kind == "object":
            out.append(Leaf(path, "object", {}))
            for k, v in value.items():
                _walk(schemas, None, v, (*path, k), out, fresh, depth + 1)
        elif kind == "array":
            out.append(Leaf(path, "array", {}))
            if value:
                _walk(schemas, None, value[0], (*path, 0), out, fresh, depth + 1)
        elif kind is not None:
            out.append(Leaf(path, kind, {}))
        return
    s = schemas.deref(s)
    for key in ("anyOf", "oneOf"):
        if key in s:
            chosen = _pick(schemas, s[key], value)
            if chosen is not None:
                tag = (s.get("discriminator") or {}).get("propertyName")
                if tag and value is None:
                    const = schemas.deref(chosen.get("properties", {}).get(tag, {})).get("const")
                    if const is not None:
                        fresh[path] = {tag: const}
                options = [schemas.deref(o) for o in s[key]]
                union = frozenset(o.get("type", "object") for o in options)
                _walk(schemas, chosen, value, path, out, fresh, depth + 1, types | union)
            return
    if "allOf" in s and len(s["allOf"]) == 1:
        _walk(schemas, s["allOf"][0], value, path, out, fresh, depth + 1, types)
        return
    t = s.get("type")
    if "enum" in s or "const" in s:
        out.append(Leaf(path, "enum", s, types=types))
    elif t == "object" or "properties" in s:
        props = s.get("properties", {})
        addl = s.get("additionalProperties")
        kind = "map" if isinstance(addl, dict) and not props else "object"
        out.append(Leaf(path, kind, s, list(s.get("required", [])), types))
        here = value if isinstance(value, dict) else {}
        for name, sub in props.items():
            _walk(schemas, sub, here.get(name), (*path, name), out, fresh, depth + 1)
        if isinstance(addl, dict):
            for k, v in here.items():
                if k not in props:
                    _walk(schemas, addl, v, (*path, k), out, fresh, depth + 1)
    elif t == "array":
        out.append(Leaf(path, "array", s, types=types))
        here = value if isinstance(value, list) else None
        if "prefixItems" in s:
            if here is None:
                fresh[path] = [0] * len(s["prefixItems"])
            for i, sub in enumerate(s["prefixItems"]):
                item = here[i] if here and i < len(here) else None
                _walk(schemas, sub, item, (*path, i), out, fresh, depth + 1)
        elif here and "items" in s:
            _walk(schemas, s["items"], here[0], (*path, 0), out, fresh, depth + 1)
    elif t in ("number", "integer", "string", "boolean"):
        out.append(Leaf(path, t, s, types=types))


def _set(body: Any, path: tuple, value: Any, fresh: dict[tuple, Any] | None = None) -> Any:
    """``body`` (a copy) with ``value`` at ``path``; missing parents are made (as ``fresh``
    says, else empty)."""
    if not path:
        return value
    fresh = fresh or {}
    root = copy.deepcopy(body) if body is not None else {}
    node = root
    for i, key in enumerate(path[:-1]):
        nxt, here = path[i + 1], path[: i + 1]
        new = copy.deepcopy(fresh.get(here, [0] * (nxt + 1) if isinstance(nxt, int) else {}))
        if isinstance(node, dict):
            if not isinstance(node.get(key), dict | list):
                node[key] = new
            node = node[key]
        else:
            while len(node) <= key:
                node.append(0)
            if not isinstance(node[key], dict | list):
                node[key] = new
            node = node[key]
    last = path[-1]
    if isinstance(node, dict):
        node[last] = value
    else:
        while len(node) <= last:
            node.append(0)
        node[last] = value
    return root


def _delete(body: Any, path: tuple) -> Any:
    root = copy.deepcopy(body)
    node = root
    for key in path[:-1]:
        node = node[key]
    del node[path[-1]]
    return root


def _get(body: Any, path: tuple) -> Any:
    node = body
    for key in path:
        if isinstance(node, dict) and key in node:
            node = node[key]
        elif isinstance(node, list) and isinstance(key, int) and key < len(node):
            node = node[key]
        else:
            return None
    return node


# ------------------------------------------------------------------------------ cases
@dataclass
class Case:
    label: str
    content: bytes
    at: tuple | None = None  # the body field at fault (None: the whole body)
    strict: bool = False  # a wrong type: some error must name `at` itself
    content_type: str = "application/json"


def _dump(value: Any) -> bytes:
    return json.dumps(value, allow_nan=True, ensure_ascii=False).encode("utf-8", "surrogatepass")


def _huge_array_bytes() -> bytes:
    return b"[" + b",".join([b"0"] * HUGE_ARRAY_LEN) + b"]"


_HUGE = _huge_array_bytes()
_MARK = "\u0000HUGE\u0000"


def _with_raw(body: Any, path: tuple, raw: bytes, fresh: dict[tuple, Any]) -> bytes:
    """The body with the JSON text ``raw`` at ``path``."""
    text = _dump(_set(body, path, _MARK, fresh))
    return text.replace(json.dumps(_MARK).encode(), raw, 1)


def _leaf_cases(body: Any, leaf: Leaf, fresh: dict[tuple, Any]) -> list[Case]:
    p, name = leaf.path, ".".join(map(str, leaf.path))
    cases: list[Case] = []

    def add(label: str, value: Any, strict: bool = False) -> None:
        t = _json_type(value)
        if t in leaf.types or (t == "integer" and "number" in leaf.types):
            strict = False  # a type the union there takes (a torque: a number or a function)
        cases.append(Case(f"{name} = {label}", _dump(_set(body, p, value, fresh)), p, strict))

    def add_raw(label: str, raw: bytes) -> None:
        cases.append(Case(f"{name} = {label}", _with_raw(body, p, raw, fresh), p))

    if leaf.kind in ("number", "integer"):
        add("'abc'", "abc", strict=True)
        add("'NaN'", "NaN")
        add("'Infinity'", "Infinity")
        add("'-Infinity'", "-Infinity")
        add("1e308", 1e308)
        add("-1e308", -1e308)
        add("-1", -1)
        add("0", 0)
        add("5e-324", 5e-324)
        add_raw("1e999 (overflows)", b"1e999")
        add_raw("NaN literal", b"NaN")
        add("{}", {}, strict=True)
        if leaf.kind == "integer":
            add("1.5", 1.5, strict=True)
            add("10**30", 10**30)
    elif leaf.kind == "string":
        add("100 kB", BIG_STRING)
        add("lone surrogate", "\ud800")
        add("123", 123, strict=True)
        add("[]", [], strict=True)
    elif leaf.kind == "enum":
        add("'bogus'", "bogus-value")
        add("100 kB", BIG_STRING)
        add("[]", [], strict=True)
    elif leaf.kind == "boolean":
        add("'maybe'", "maybe", strict=True)
        add("[]", [], strict=True)
    elif leaf.kind == "array":
        add_raw("10**6 zeros", _HUGE)
        max_items = leaf.schema.get("maxItems")
        if max_items is not None and max_items < 1000:
            add(f"{max_items * 100 + 1} items", [0] * (max_items * 100 + 1))
        add("'str'", "not a list", strict=True)
        add("[[[[]]]]", [[[[]]]])
    elif leaf.kind in ("object", "map"):
        add("[]", [], strict=bool(p))
        add("'str'", "not an object", strict=bool(p))
        add("7", 7, strict=bool(p))
        here = _get(body, p)
        if leaf.kind == "object" and (leaf.schema.get("additionalProperties") is False):
            start = here if isinstance(here, dict) else fresh.get(p, {})
            add("+unknown field", {**start, "__bogus__": 1})
        if leaf.kind == "map":
            add("10**4 keys", {f"k{i}": 0 for i in range(10_000)})
        if isinstance(here, dict):
            for req in leaf.required:
                if req in here:
                    gone = _dump(_delete(body, (*p, req)))
                    cases.append(Case(f"{name}.{req} missing", gone, (*p, req)))
    return [c for c in cases if len(c.content) < 8 * 1024 * 1024]


def _whole_body_cases(body: Any) -> list[Case]:
    cases = [
        Case("not JSON", b"this is not json"),
        Case("truncated JSON", b'{"a": '),
        Case("empty body", b""),
        Case("invalid UTF-8", b'{"a": "\xff\xfe"}'),
        Case("nested 10**5 deep", b"[" * 100_000 + b"]" * 100_000),
        Case("NaN literal", b'{"a": NaN}'),
        Case("a list", b"[]"),
        Case("a string", b'"body"'),
        Case("null", b"null"),
        Case("a number", b"1e308"),
        Case("text/plain", _dump(body) if body is not None else b"{}", content_type="text/plain"),
    ]
    if isinstance(body, dict):
        cases.append(
            Case("+unknown top-level field", _dump({**body, "__bogus__": 1}), ("__bogus__",))
        )
        for k in body:
            deep = _dump(_set(body, (k,), "@@DEEP@@")).replace(
                b'"@@DEEP@@"', b"[" * 10_000 + b"]" * 10_000
            )
            cases.append(Case(f"{k} nested 10**4 deep", deep, (k,)))
            break
    return cases


def _body_cases(spec: dict, op: dict, body: Any, key: str) -> list[Case]:
    schemas = _Schemas(spec)
    content = op.get("requestBody", {}).get("content", {}).get("application/json", {})
    schema = content.get("schema")
    leaves: list[Leaf] = []
    fresh: dict[tuple, Any] = {}
    if schema is not None and (schemas.deref(schema).get("properties") or "anyOf" in schema):
        _walk(schemas, schema, body, (), leaves, fresh)
    else:  # an untyped body (the import): derive the battery from the base body itself
        _walk(schemas, None, body, (), leaves, fresh)
    field_cases = [c for leaf in leaves if leaf.path for c in _leaf_cases(body, leaf, fresh)]
    if CASES_PER_ROUTE and len(field_cases) > CASES_PER_ROUTE:
        rng = random.Random(key)
        field_cases = rng.sample(field_cases, CASES_PER_ROUTE)
    return _whole_body_cases(body) + field_cases


# ------------------------------------------------------------------------------ sending
@dataclass
class Outcome:
    status: int | None
    body: Any
    seconds: float
    error: str | None = None


def _send(client: TestClient, method: str, url: str, **kw) -> Outcome:
    box: dict[str, Any] = {}

    def run() -> None:
        try:
            box["r"] = client.request(method, url, **kw)
        except BaseException as exc:  # noqa: BLE001 - reported as a failure below
            box["e"] = exc

    t0 = time.monotonic()
    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(WATCHDOG_S)
    dt = time.monotonic() - t0
    if worker.is_alive():
        return Outcome(None, None, dt, f"no response within {WATCHDOG_S:g} s (hang)")
    if "e" in box:
        return Outcome(None, None, dt, f"client raised {box['e']!r}")
    r = box["r"]
    try:
        payload = r.json()
    except ValueError:
        payload = r.content[:200]
    return Outcome(r.status_code, payload, dt)


def _problems(case_at: tuple | None, strict: bool, where: str, out: Outcome) -> list[str]:
    if out.error:
        return [out.error]
    if out.status >= 500:
        return [f"status {out.status}: {str(out.body)[:300]}"]
    if out.status == 400:
        return [f"status 400 (bad input must be a 422): {str(out.body)[:300]}"]
    if out.status != 422:
        return []
    detail = out.body.get("detail") if isinstance(out.body, dict) else None
    if not isinstance(detail, list) or not detail or not isinstance(detail[0], dict):
        return [f"422 without a detail list: {str(out.body)[:300]}"]
    locs = [list(d.get("loc", [])) for d in detail if isinstance(d, dict)]
    first = locs[0]
    if not first or first[0] not in ("body", "query", "path"):
        return [f"422 loc {first} does not start with body/query/path"]
    if case_at is None or detail[0].get("type") in TEXT_ERRORS:
        return []  # the JSON text as a whole is at fault (not JSON, too deep, too large)
    if len(first) < 2:
        return [f"422 loc {first} names no field (want {where}…): {detail[0].get('msg')}"]
    if strict:
        want = [where, *case_at]
        if not any(
            _names(loc, d.get("type", ""), want) for loc, d in zip(locs, detail, strict=False)
        ):
            return [f"422 names {locs[:3]}, not {want}"]
    return []


# Errors of the request text, not of a field: ``["body"]`` (or a character offset) is right.
TEXT_ERRORS = {"json_invalid", "too_deep", "too_large"}


def _names(loc: list, type_: str, want: list) -> bool:
    """Does ``loc`` name the field ``want``?  Union members and tags may sit in between
    (``["body", "trajectory", "constant", "omega", "constrained-float"]`` names
    ``trajectory.omega``); a missing or bad tag is named at its union."""
    it = iter(loc)
    if all(any(part == x for x in it) for part in want):
        return True
    return type_.startswith("union_tag") and len(loc) >= 2 and want[: len(loc)] == loc


def _resolve(path: str, design: dict) -> str:
    return path.replace("{design_id}", design["id"]).replace("{revision}", "1")


def _base(method: str, path: str, client: TestClient, design: dict) -> Any:
    body = copy.deepcopy(BASES[(method, path)])
    if (method, path) == ("post", "/api/designs/import"):
        r = client.get(f"/api/designs/{design['id']}/export")
        assert r.status_code == 200, r.text
        body = r.json()
    if (method, path) == ("put", "/api/designs/{design_id}"):
        body["revision"] = client.get(f"/api/designs/{design['id']}").json()["revision"]
    return body


def _report(route: str, failures: list[str]) -> str:
    head = f"{len(failures)} bad responses from {route}:\n  "
    return head + "\n  ".join(failures[:40])


# ------------------------------------------------------------------------------ the tests
@pytest.mark.parametrize(
    ("method", "path"), BODY_ROUTES, ids=[f"{m.upper()} {p}" for m, p in BODY_ROUTES]
)
def test_bad_bodies(client, design, sweep, openapi, method, path):
    op = openapi["paths"][path][method]
    base = _base(method, path, client, design)
    url = _resolve(path, design).replace("{fmt}", "urdf")
    url = url.replace("{sweep_id}", sweep["id"]).replace("{index}", "0")
    if "requestBody" not in op:  # no body (restore): junk bodies must be ignored or refused
        cases = _whole_body_cases(base)
    else:
        if base is not None:
            ok = _send(client, method, url, json=base)
            assert ok.status is not None and ok.status < 300, (ok.status, ok.body, ok.error)
        cases = _body_cases(openapi, op, base, f"{method} {path}")
    failures: list[str] = []
    for case in cases:
        out = _send(
            client, method, url, content=case.content, headers={"content-type": case.content_type}
        )
        for problem in _problems(case.at, case.strict, "body", out):
            failures.append(f"[{case.label}] {problem}")
    # What the battery saved (a design accepted with odd values) must not break later reads.
    listing = _send(client, "get", "/api/designs", params={"limit": 200})
    if listing.status is None or listing.status != 200:
        failures.append(f"GET /api/designs afterwards: {listing.status} {listing.error or ''}")
    assert not failures, _report(f"{method.upper()} {path}", failures)


def _param_cases(op: dict) -> list[tuple[str, str, str]]:
    """(kind, name, value) for every path and query parameter and weird value."""
    cases = []
    for p in op.get("parameters", []):
        values = WEIRD_PATH_VALUES if p["in"] == "path" else WEIRD_QUERY_VALUES
        cases += [(p["in"], p["name"], v) for v in values]
    return cases


@pytest.mark.parametrize(
    ("method", "path"), PARAM_ROUTES, ids=[f"{m.upper()} {p}" for m, p in PARAM_ROUTES]
)
def test_bad_parameters(client, design, openapi, method, path):
    op = openapi["paths"][path][method]
    body = _base(method, path, client, design) if method in MUTATING else None
    failures: list[str] = []
    for kind, name, value in _param_cases(op):
        url = _resolve(path, design).replace("{fmt}", "urdf").replace("{sweep_id}", "0" * 32)
        params = None
        if kind == "path":
            url = _resolve(path.replace("{" + name + "}", quote(value, safe="")), design)
            url = url.replace("{fmt}", "urdf").replace("{sweep_id}", "0" * 32)
        else:
            params = {name: value}
        url = url.replace("{index}", "0")
        kw: dict[str, Any] = {"params": params}
        if body is not None:
            kw["json"] = body
        out = _send(client, method, url, **kw)
        for problem in _problems((name,), False, kind, out):
            failures.append(f"[{kind} {name} = {value[:40]!r}] {problem}")
    assert not failures, _report(f"{method.upper()} {path}", failures)


# ------------------------------------------------------------------------------ regressions
# Each of these was a 500, a hang, a bare 400, a 422 that named no (or the wrong) field, or (a
# track shorter than its rounded ends) silently wrong: a part of negative mass.
_DEEP = b"[" * 100_000 + b"]" * 100_000
REGRESSIONS = [
    # (method, url, body (JSON value) or raw bytes, status, loc prefix)
    ("post", "/api/motion/evaluate", b'{"expr": "\\ud800", "t": [1]}', 422, ["body"]),
    ("post", "/api/motion/evaluate", _DEEP, 422, ["body"]),
    ("post", "/api/motion/evaluate", b'{"expr": "\xff", "t": [1]}', 422, ["body"]),
    ("post", "/api/motion/evaluate", b'{"expr": "time", "t": [NaN]}', 422, ["body", "t", 0]),
    (
        "post",
        "/api/tracked/torques",
        {"alpha_dot": [1, 1], "alpha_ddot": [0, 0], "params": {"H": 1e308}},
        422,
        ["body", "params", "H"],
    ),
    # A computed force beyond the parameters' bound (1e8 N) names the force.
    (
        "post",
        "/api/tracked/environment",
        {"environment": {"density": 25000, "g": 100, "displaced_volume": 100}},
        422,
        ["body", "environment", "F_w"],
    ),
    (
        "post",
        "/api/tracked/simulate",
        {
            "torques": [0, 0],
            "t_end": 0.1,
            "environment": {
                "density": 25000,
                "drag_coefficient": 100,
                "frontal_area": 100,
                "speed": 100,
            },
        },
        422,
        ["body", "environment", "F_D"],
    ),
    (
        "post",
        "/api/tracked/traction",
        {"pipe": {**PIPE, "orientation": "vertical"}, "params": {"G": 1e308}},
        422,
        ["body", "params", "G"],
    ),
    (
        "post",
        "/api/tracked/drive-torques",
        b'{"load_case": "custom", "loads": {"track_forces": ' + _HUGE + b"}}",
        422,
        ["body", "loads", "track_forces"],
    ),
    ("post", "/api/designs/{design_id}/fork", {"revision": 10**30}, 422, ["body", "revision"]),
    (
        "get",
        "/api/designs/{design_id}/revisions/99999999999999999999",
        None,
        422,
        ["path", "revision"],
    ),
    (
        "post",
        "/api/designs/{design_id}/revisions/99999999999999999999/restore",
        None,
        422,
        ["path", "revision"],
    ),
    (
        "post",
        "/api/tracked/simulate",
        {"torques": [0, 0], "t_end": 1, "dt": 5e-324},
        422,
        ["body", "dt"],
    ),
    (
        "post",
        "/api/rolling/sqr/simulate",
        {"trajectory": {"kind": "square"}, "dt": 5e-324},
        422,
        ["body", "dt"],
    ),
    ("post", "/api/rolling/gait", {"dt": 5e-324}, 422, ["body", "dt"]),
    (
        "post",
        "/api/tracked/drive-torques",
        {"trajectory": {"t_end": 1, "dt": 5e-324, "drives": {"left_arm": {"expression": "0.6"}}}},
        422,
        ["body", "trajectory", "dt"],
    ),
    (
        "post",
        "/api/tracked/export/urdf",
        {"mechanism": {"track_width": 5e-324}},
        422,
        ["body", "mechanism", "track_width"],
    ),
    (
        "post",
        "/api/tracked/envelope",
        {"mechanism": {"track_length": 0.01}},
        422,
        ["body", "mechanism", "track_length"],
    ),
    (
        "post",
        "/api/tracked/simulate",
        {"torques": [1e308, 0], "t_end": 1},
        422,
        ["body", "torques"],
    ),
    (
        "post",
        "/api/rolling/sqr/simulate",
        {"motors": ["IF(time: 1e308, -1e308, 1e308)", 0, 0, 0], "t_end": 0.2},
        422,
        ["body", "functions"],  # the older `motors` are the run set-up's `functions`
    ),
    (
        "put",
        "/api/designs/{design_id}",
        {"tracked": {"joints": {"left_front_ring": 0}}},
        422,
        ["body", "tracked", "joints", "left_front_ring"],
    ),
    ("get", "/api/sweeps?design_id=" + "x" * 200, None, 422, ["query", "design_id"]),
    # 96 001 samples of four legs (twice the gait share of max_samples): refused, not 70 MB
    (
        "post",
        "/api/rolling/gait",
        {"cycles": 50, "t_shift": 60, "t_swing": 60, "dt": 0.25},
        422,
        ["body", "dt"],
    ),
]


@pytest.mark.parametrize(("method", "url", "body", "status", "loc"), REGRESSIONS)
def test_regressions(client, design, method, url, body, status, loc):
    url = url.replace("{design_id}", design["id"])
    kw: dict[str, Any] = {}
    if isinstance(body, bytes):
        kw = {"content": body, "headers": {"content-type": "application/json"}}
    elif body is not None:
        if method == "put":
            body = {**body, "revision": client.get(url).json()["revision"]}
        kw = {"json": body}
    out = _send(client, method, url, **kw)
    assert out.status == status, (out.status, out.body, out.error)
    assert out.body["detail"][0]["loc"][: len(loc)] == loc, out.body


def test_import_refuses_a_lone_surrogate(client, design):
    # Stored, it broke every later read of the design (a 500 encoding the name).
    file = client.get(f"/api/designs/{design['id']}/export").json()
    file["design"]["name"] = "@@"
    raw = json.dumps(file).replace('"@@"', '"\\ud800"').encode()
    r = client.post(
        "/api/designs/import", content=raw, headers={"content-type": "application/json"}
    )
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"][0] == "body"


@pytest.mark.parametrize("literal", [b"NaN", b"1e999"])
def test_a_design_keeps_no_non_finite_torque(client, design, literal):
    # A constant torque of NaN/inf was stored; every later read of the design was a 500.
    url = f"/api/designs/{design['id']}"
    body = {"revision": client.get(url).json()["revision"], "tracked": {"simulation": {}}}
    raw = _dump(body).replace(
        b'"simulation": {}', b'"simulation": {"torques": [' + literal + b", 0.2]}"
    )
    r = client.put(url, content=raw, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["loc"] == ["body", "tracked", "simulation", "torques", 0]

    file = client.get(f"{url}/export").json()
    file["design"]["tracked"]["simulation"]["torques"] = "@@"
    raw = json.dumps(file).replace('"@@"', "[" + literal.decode() + ", 0.2]").encode()
    r = client.post(
        "/api/designs/import", content=raw, headers={"content-type": "application/json"}
    )
    assert r.status_code == 422, r.text
    loc = r.json()["detail"][0]["loc"]
    assert loc == ["body", "design", "tracked", "simulation", "torques", 0]
    assert client.get("/api/designs").status_code == 200


def test_a_422_lists_a_bounded_number_of_errors(client):
    body = {"alpha_dot": [1, 1], "alpha_ddot": [0, 0], **{f"x{i}": 1 for i in range(500)}}
    r = client.post("/api/tracked/torques", json=body)
    assert r.status_code == 422
    assert 1 <= len(r.json()["detail"]) <= 50


def test_a_422_echoes_a_bounded_input(client):
    # A 10⁶-item array was echoed whole: megabytes, and seconds to encode it.
    raw = b'{"torques": ' + _HUGE + b', "t_end": 0.2, "dt": 0.05}'
    r = client.post(
        "/api/tracked/simulate", content=raw, headers={"content-type": "application/json"}
    )
    assert r.status_code == 422
    assert len(r.content) < 2_000
    first = r.json()["detail"][0]
    assert first["loc"] == ["body", "torques"]
    assert first["input"][:20] == [0] * 20 and first["input"][20] == "… 999980 more items"
    r = client.post("/api/motion/evaluate", json={"expr": 7 * [BIG_STRING], "t": [0]})
    assert r.status_code == 422 and len(r.content) < 2_000
