"""Field types shared by request schemas: finite numbers, bounded arrays."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field

Finite = Annotated[float, Field(allow_inf_nan=False)]

# Physical bounds on request states: far beyond any real track drive (sprocket speeds of
# 10⁴ rad/s ≈ 280 m/s track speed), but small enough that squares stay finite.
MAX_SPROCKET_SPEED = 1e4  # rad/s
MAX_SPROCKET_ACCEL = 1e6  # rad/s²
MAX_ANGLE = 1e6  # rad (headings may wind up over long runs)

SpeedPair = Annotated[
    list[
        Annotated[float, Field(allow_inf_nan=False, ge=-MAX_SPROCKET_SPEED, le=MAX_SPROCKET_SPEED)]
    ],
    Field(min_length=2, max_length=2),
]
AccelPair = Annotated[
    list[
        Annotated[float, Field(allow_inf_nan=False, ge=-MAX_SPROCKET_ACCEL, le=MAX_SPROCKET_ACCEL)]
    ],
    Field(min_length=2, max_length=2),
]
Angle = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_ANGLE, le=MAX_ANGLE)]
