from __future__ import annotations

import numpy as np
from fastapi import APIRouter

from app.api.deps import SettingsDep
from app.api.errors import FieldError
from app.api.requests import StudioRoute
from app.api.schemas.motion import MotionEvaluateRequest, MotionEvaluateResponse
from app.core.motion import MotionEvaluationError, MotionSyntaxError, compile_expression

router = APIRouter(prefix="/motion", tags=["motion"], route_class=StudioRoute)


@router.post("/evaluate", response_model=MotionEvaluateResponse)
def evaluate(req: MotionEvaluateRequest, settings: SettingsDep) -> MotionEvaluateResponse:
    """Parse a motion function once and evaluate it at every time in ``t``."""
    if len(req.t) > settings.max_samples:
        raise FieldError(("body", "t"), f"at most {settings.max_samples} times per request")
    try:
        fn = compile_expression(req.expr)
        values, warnings = fn.evaluate(np.asarray(req.t, dtype=float))
    except MotionSyntaxError as exc:
        raise FieldError(("body", "expr"), str(exc), "motion_syntax") from None
    except MotionEvaluationError as exc:
        raise FieldError(("body", "expr"), str(exc), "motion_domain") from None
    return MotionEvaluateResponse(
        values=np.asarray(values, dtype=float).tolist(), warnings=list(warnings)
    )
