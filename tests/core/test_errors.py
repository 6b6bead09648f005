"""The core's FieldError: its location survives pydantic, pickling and the API's 422."""

from __future__ import annotations

import pickle

import pytest
from fastapi import FastAPI
from fastapi.testclient import TestClient
from pydantic import BaseModel, ValidationError, model_validator

from app.api.errors import core_field_error, install_error_handlers
from app.core.errors import FieldError, error_loc
from app.core.tracked.mechanism import Joints, Mechanism, check_joints
from app.core.tracked.pipes import Pipe


class Span(BaseModel):
    lo: float
    hi: float

    @model_validator(mode="after")
    def _ordered(self) -> Span:
        if self.lo > self.hi:
            # The message does not start with the field: only loc says where.
            raise FieldError(("hi",), "the upper end lies below the lower one")
        return self


class Body(BaseModel):
    span: Span


def test_a_validator_error_keeps_its_location():
    with pytest.raises(ValidationError) as info:
        Body.model_validate({"span": {"lo": 2, "hi": 1}})
    assert error_loc(info.value) == ("span", "hi")


def test_pickled_error_keeps_loc_and_type():
    err = pickle.loads(pickle.dumps(FieldError(("legs", 2), "legs[2]: out", "outside")))
    assert (type(err), err.loc, err.msg, err.type) == (
        FieldError,
        ("legs", 2),
        "legs[2]: out",
        "outside",
    )


def test_core_calls_name_their_inputs():
    mech = Mechanism()
    with pytest.raises(FieldError) as info:
        check_joints(mech, Joints(left_arm=3.0))
    assert info.value.loc == ("joints", "left_arm")
    with pytest.raises(ValidationError) as bad_pipe:
        Pipe(shape="circular", diameter=0.01, orientation="horizontal")
    assert error_loc(bad_pipe.value) == ("diameter",)
    assert core_field_error(info.value).loc == ("body", "joints", "left_arm")


def test_api_answers_422_at_the_location_without_reading_the_message():
    app = FastAPI()
    install_error_handlers(app)

    @app.post("/model")
    def model(body: Body) -> dict:
        return {}

    @app.post("/call")
    def call() -> dict:
        raise FieldError(("pipe", "width"), "too narrow")

    client = TestClient(app)
    r = client.post("/model", json={"span": {"lo": 2, "hi": 1}})
    assert r.status_code == 422
    assert r.json()["detail"][0]["loc"] == ["body", "span", "hi"]
    r = client.post("/call")
    assert r.status_code == 422
    assert r.json()["detail"] == [
        {"loc": ["body", "pipe", "width"], "msg": "too narrow", "type": "value_error"}
    ]
