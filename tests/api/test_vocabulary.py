"""``GET /api/vocabulary``: the pages' word lists are the ones the API itself accepts (its
request schemas' enums, the presets it creates designs from, the sweep analyses it runs)."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="module")
def vocab(client) -> dict:
    r = client.get("/api/vocabulary")
    assert r.status_code == 200, r.text
    return r.json()


@pytest.fixture(scope="module")
def schemas(client) -> dict:
    return client.get("/openapi.json").json()


def _enum(schemas: dict, model: str, field: str) -> list:
    prop = schemas["components"]["schemas"][model]["properties"][field]
    options = prop.get("anyOf", [prop])
    return next(o["enum"] for o in options if "enum" in o)


def test_the_word_lists_are_the_ones_the_api_accepts(vocab, schemas):
    assert [f["name"] for f in vocab["families"]] == _enum(schemas, "DesignCreate", "family")
    assert [c["name"] for c in vocab["load_cases"]] == _enum(schemas, "DriveSetup", "load_case")
    assert [s["name"] for s in vocab["surfaces"]] == _enum(schemas, "Pipe", "surface")
    assert vocab["orientations"] == _enum(schemas, "Pipe", "orientation")
    assert [s["name"] for s in vocab["samplings"]] == _enum(schemas, "SweepSpec", "sampling")
    joints = schemas["components"]["schemas"]["Joints"]["properties"]
    assert vocab["drives"] == list(joints)
    export = schemas["paths"]["/api/tracked/export/{fmt}"]["post"]["parameters"][0]["schema"]
    assert vocab["export_formats"] == export["enum"]
    assert all(c["description"] for c in vocab["load_cases"] + vocab["surfaces"])


def test_each_family_lists_what_the_api_offers_for_it(client, vocab):
    analyses = client.get("/api/sweeps/analyses").json()["items"]
    for family in vocab["families"]:
        name = family["name"]
        assert family["analyses"] == [a["name"] for a in analyses if name in a["families"]]
        for preset in family["presets"]:
            r = client.post("/api/designs", json={"family": name, "preset": preset["name"]})
            assert r.status_code == 201, r.text
            assert family["robot_field"] in r.json()
        made = client.post("/api/designs", json={"family": name}).json()
        assert family["default_preset"] in [p["name"] for p in family["presets"]]
        if name == "tracked":
            assert made["tracked"]["preset"] == family["default_preset"]
        # the tracked robot alone has positioning drives and robot files
        assert bool(family["drives"]) == bool(family["export_formats"]) == (name == "tracked")
        assert family["title"] and family["scene"]


def test_the_servos_are_the_ones_a_drive_set_up_takes(client, vocab):
    design = client.post("/api/designs", json={"family": "tracked"}).json()
    revision = design["revision"]
    for servo in vocab["servos"]:
        tracked = {
            **design["tracked"],
            "drives": {**design["tracked"]["drives"], "servo": servo["name"]},
        }
        r = client.put(
            f"/api/designs/{design['id']}", json={"revision": revision, "tracked": tracked}
        )
        assert r.status_code == 200, r.text
        revision = r.json()["revision"]
        assert 0 < servo["rated_torque"] < servo["stall_torque"]


def test_the_studio_page_carries_the_family_and_the_vocabulary(client, vocab):
    import html
    import json
    import re

    for family in ("tracked", "sqr"):
        design = client.post("/api/designs", json={"family": family}).json()
        page = client.get(f"/studio/{design['id']}").text
        assert f'data-family="{family}"' in page
        embedded = re.search(
            r'<script type="application/json" id="vocabulary">(.*?)</script>', page
        )
        assert json.loads(html.unescape(embedded.group(1))) == vocab


def test_the_labelled_words_are_the_set_ups_and_each_has_a_label(vocab, schemas):
    components = schemas["components"]["schemas"]
    contacts = components["SimulationSetup"]["properties"]["contacts"]["enum"]
    assert [w["name"] for w in vocab["contact_policies"]] == contacts
    assert [w["name"] for w in vocab["run_kinds"]] == _enum(schemas, "RunSetup", "kind")
    profiles = components["SimulationSetup"]["properties"]["profile"]["anyOf"][0]
    kinds = [components[ref["$ref"].rsplit("/", 1)[1]] for ref in profiles["oneOf"]]
    assert [w["name"] for w in vocab["profile_kinds"]] == [
        k["properties"]["kind"]["const"] for k in kinds
    ]
    words = vocab["contact_policies"] + vocab["run_kinds"] + vocab["profile_kinds"]
    assert all(w["label"] and w["description"] for w in words)
    labels = [w["label"] for w in vocab["contact_policies"]]
    assert len(set(labels)) == len(labels)


def test_a_word_without_a_label_is_an_error():
    from app.core.vocabulary import labelled

    assert [w.label for w in labelled(("a",), {"a": ("A", "an a")})] == ["A"]
    with pytest.raises(KeyError, match="no label for b"):
        labelled(("a", "b"), {"a": ("A", "an a")})


def test_the_controllers_words_are_the_ones_the_api_accepts(client, vocab, schemas):
    components = schemas["components"]["schemas"]
    paths = components["SqrController"]["properties"]["path"]["enum"]
    assert [w["name"] for w in vocab["control_paths"]] == paths
    loops = vocab["control_loops"]
    assert {w["name"] for w in loops} == set(_enum(schemas, "StepResponseRequest", "loop"))
    assert {w["family"] for w in loops} == {"tracked", "sqr"}
    assert all(w["label"] and w["description"] for w in vocab["control_paths"] + loops)
    for w in loops:  # each family's loop is a step the route runs, in the unit it says
        body = {"family": w["family"], "loop": w["name"], "amplitude": 0.001, "t_end": 0.1}
        r = client.post("/api/control/step-response", json=body)
        assert r.status_code == 200, r.text
        assert r.json()["unit"] == w["unit"]
