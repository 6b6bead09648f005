import math

from tests.api.conftest import field_of


def test_evaluate_adams_if(client):
    # IF(x: a, b, c) = a if x<0, b if x=0, c if x>0 (MSC Adams).
    r = client.post(
        "/api/motion/evaluate",
        json={"expr": "IF(time-19: 1, 5, IF(time-38: -1, 5, 0))", "t": [0, 19, 20, 38, 40]},
    )
    assert r.status_code == 200, r.text
    assert r.json()["values"] == [1, 5, -1, 5, 0]
    assert r.json()["warnings"], "IF switches are reported as warnings"


def test_evaluate_math(client):
    r = client.post(
        "/api/motion/evaluate", json={"expr": "2*sin(PI/2*time) + 30*DTORAD", "t": [1.0]}
    )
    assert r.status_code == 200
    assert math.isclose(r.json()["values"][0], 2 + math.pi / 6, rel_tol=1e-12)


def test_syntax_error_names_position(client):
    r = client.post("/api/motion/evaluate", json={"expr": "IF(time-19, 1, 5, 0)", "t": [0]})
    assert r.status_code == 422
    assert field_of(r) == ["body", "expr"]
    assert "column" in r.json()["detail"][0]["msg"]


def test_no_python_reachable(client):
    for expr in ("__import__('os')", "time.__class__", "open('x')"):
        r = client.post("/api/motion/evaluate", json={"expr": expr, "t": [0]})
        assert r.status_code == 422, expr


def test_times_must_be_finite(client):
    r = client.post(
        "/api/motion/evaluate",
        content='{"expr": "time", "t": [0, NaN]}',
        headers={"content-type": "application/json"},
    )
    assert r.status_code == 422
    assert field_of(r)[:2] == ["body", "t"]
