"""The OpenAPI document describes what every JSON endpoint returns.

Walks ``/openapi.json``: each 2xx JSON response has a schema that names a component with
properties (or a list / union of such), and nothing inside it is a bare object (no properties
and no typed values: a ``dict[str, Any]`` the client learns nothing from). Schema names are
readable (no module paths).
"""

from __future__ import annotations

from typing import Any

import pytest


@pytest.fixture(scope="module")
def spec(client) -> dict[str, Any]:
    return client.get("/openapi.json").json()


def _bare(schema: dict, components: dict, path: str, seen: set[str]) -> list[str]:
    """Paths (within ``schema``) of bare objects."""
    if "$ref" in schema:
        name = schema["$ref"].rsplit("/", 1)[-1]
        if name in seen:
            return []
        return _bare(components[name], components, f"{path}/{name}", seen | {name})
    out: list[str] = []
    for key in ("anyOf", "oneOf", "allOf", "prefixItems"):
        for sub in schema.get(key, []):
            out += _bare(sub, components, path, seen)
    if isinstance(schema.get("items"), dict):
        out += _bare(schema["items"], components, f"{path}[]", seen)
    if schema.get("type") == "object":
        props = schema.get("properties") or {}
        values = schema.get("additionalProperties")
        if not props and values in (None, True):
            out.append(path)
        for name, sub in props.items():
            out += _bare(sub, components, f"{path}.{name}", seen)
        if isinstance(values, dict):
            out += _bare(values, components, f"{path}{{}}", seen)
    return out


def _is_typed(schema: dict, components: dict) -> bool:
    if "$ref" in schema:
        target = components[schema["$ref"].rsplit("/", 1)[-1]]
        return bool(target.get("properties")) or _is_typed(target, components)
    if "items" in schema:
        return _is_typed(schema["items"], components)
    alternatives = schema.get("anyOf") or schema.get("oneOf")
    if alternatives:
        return all(_is_typed(s, components) or s.get("type") == "null" for s in alternatives)
    return bool(schema.get("properties"))


def _json_responses(spec: dict):
    for path, operations in spec["paths"].items():
        for method, op in operations.items():
            for status, response in op.get("responses", {}).items():
                content = response.get("content", {})
                if status.startswith("2") and "application/json" in content:
                    yield f"{method.upper()} {path} {status}", content["application/json"]


def test_every_json_endpoint_has_a_typed_response(spec):
    components = spec["components"]["schemas"]
    untyped, bare = [], []
    responses = list(_json_responses(spec))
    assert len(responses) > 30
    for where, media in responses:
        schema = media.get("schema") or {}
        if not _is_typed(schema, components):
            untyped.append(where)
        bare += _bare(schema, components, where, set())
    assert not untyped, untyped
    assert not bare, bare


def test_schema_names_are_readable(spec):
    names = list(spec["components"]["schemas"])
    assert not [n for n in names if "__" in n], names


def test_fit_results_document_their_units(spec):
    components = spec["components"]["schemas"]
    fit = components["FitReport"]["properties"]
    assert "(m)" in fit["min_clearance"]["description"]
    assert "(m)" in components["ElbowReport"]["properties"]["min_bend_radius"]["description"]
    assert "(m)" in components["EnvelopeFigures"]["properties"]["round_min_diameter"]["description"]


def _codes(spec: dict, method: str, path: str) -> set[str]:
    return set(spec["paths"][path][method]["responses"])


def test_error_codes_are_documented_where_routes_answer_them(spec):
    assert {"404", "409", "413", "422"} <= _codes(spec, "put", "/api/designs/{design_id}")
    assert {"413", "422", "507"} <= _codes(spec, "post", "/api/designs/import")
    assert {"404", "409", "507"} <= _codes(
        spec, "post", "/api/designs/{design_id}/revisions/{revision}/restore"
    )
    assert {"413", "422", "503"} <= _codes(spec, "post", "/api/tracked/autofit")
    assert "404" in _codes(spec, "get", "/api/sweeps/{sweep_id}")
    assert "507" in _codes(spec, "post", "/api/sweeps/{sweep_id}/points/{index}/design")
    error = spec["paths"]["/api/designs/{design_id}"]["put"]["responses"]["409"]
    assert error["content"]["application/json"]["schema"]["$ref"].endswith("/ErrorBody")


def test_options_lists_every_method_of_the_path(client):
    created = client.post("/api/designs", json={"family": "tracked"}).json()
    r = client.options(f"/api/designs/{created['id']}")
    assert set(r.headers["allow"].replace(" ", "").split(",")) >= {"GET", "PUT", "DELETE"}
    r = client.patch(f"/api/designs/{created['id']}", json={})
    assert r.status_code == 405
    assert {"GET", "PUT", "DELETE"} <= set(r.headers["allow"].replace(" ", "").split(","))
