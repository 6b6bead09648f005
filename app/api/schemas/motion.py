from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from app.api.schemas.common import Finite
from app.core.motion import MAX_EXPRESSION_LENGTH

# The sample bound is also the configured max_samples; the schema's is a hard ceiling.
MAX_TIMES = 200_000


class MotionEvaluateRequest(BaseModel):
    model_config = ConfigDict(extra="forbid")

    expr: Annotated[str, Field(min_length=1, max_length=MAX_EXPRESSION_LENGTH)] = Field(
        description="Motion function of `time`, MSC-Adams style, e.g. "
        "`IF(time-19: 1, 5, IF(time-38: -1, 5, 0))`."
    )
    t: list[Finite] = Field(max_length=MAX_TIMES, description="Times (s) to evaluate at.")


class MotionEvaluateResponse(BaseModel):
    values: list[float]
    warnings: list[str]
