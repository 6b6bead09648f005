"""A JSON body that passes the strict check is validated once: a route whose body is one
model receives the instance the strict check made (FastAPI takes an instance as it is: its
fields and parts are not validated again); a body that fails still gets the usual 422s,
strict or lax."""

from __future__ import annotations

from fastapi import APIRouter, FastAPI
from fastapi.testclient import TestClient
from pydantic import BaseModel, model_validator

from app.api.errors import install_error_handlers
from app.api.requests import StudioRoute

validations: list[int] = []


class Part(BaseModel):
    n: int = 1

    @model_validator(mode="after")
    def _counted(self) -> Part:
        validations.append(1)
        return self


class Body(BaseModel):
    x: float
    part: Part = Part()


def _client() -> TestClient:
    router = APIRouter(route_class=StudioRoute)

    @router.post("/one")
    def one(body: Body) -> dict:
        return {"x": body.x, "n": body.part.n}

    app = FastAPI()
    install_error_handlers(app)
    app.include_router(router)
    return TestClient(app)


def test_a_valid_body_is_validated_once():
    client = _client()
    validations.clear()
    r = client.post("/one", json={"x": 1.5, "part": {"n": 3}})
    assert r.status_code == 200 and r.json() == {"x": 1.5, "n": 3}
    assert len(validations) == 1  # its parts validated by the strict check only


def test_bodies_that_fail_are_refused_as_before():
    client = _client()
    r = client.post("/one", json={"x": True})  # a boolean is no number (strict)
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "x"]
    r = client.post("/one", json={"x": "abc"})  # wrong either way (lax)
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["body", "x"]
    r = client.post("/one", json={"part": {"n": 2}})
    assert r.status_code == 422 and r.json()["detail"][0]["type"] == "missing"
