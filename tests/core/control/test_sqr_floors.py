"""The SQR controller's physical floors: a radius or a motor limit too small to mean anything
is refused at its field (a subnormal one overflowed the LQR's weights to a server error)."""

from __future__ import annotations

import pytest
from pydantic import ValidationError

from app.core.control.sqr_setup import MIN_MOTOR_LIMIT, MIN_RADIUS, SqrController


@pytest.mark.parametrize("field", ["radius", "motor_limit"])
@pytest.mark.parametrize("value", [5e-324, 1e-300, 0.0])
def test_below_the_floor_is_refused_at_the_field(field, value):
    with pytest.raises(ValidationError) as err:
        SqrController(**{field: value})
    assert err.value.errors()[0]["loc"] == (field,)


def test_the_floors_themselves_are_accepted():
    c = SqrController(radius=MIN_RADIUS, motor_limit=MIN_MOTOR_LIMIT)
    assert (c.radius, c.motor_limit) == (0.01, 0.01)
