"""The rolling quadrupeds' sweep analyses: ``sqr`` and ``cqr`` (rigorous analyze), registered
with :mod:`app.core.sweeps.registry`."""

from __future__ import annotations

from app.core.designs import Design
from app.core.sweeps.registry import FLOAT, Analysis, register


def _rolling(d: Design, cache: dict) -> dict:
    from app.core.rolling import analyze

    return dict(analyze(d.rolling))


_ROLLING_OUT = {
    k: FLOAT for k in ("I_ball", "I_legs", "I", "M_mc", "r_mc", "theta_mc", "phi_ddot", "max_slope")
}


register(
    Analysis(
        "sqr",
        ("sqr",),
        _ROLLING_OUT,
        _rolling,
        description="SQR analyze (rigorous).",
        chunk=256,
    ),
    Analysis(
        "cqr",
        ("cqr",),
        _ROLLING_OUT,
        _rolling,
        description="CQR analyze (rigorous).",
        chunk=256,
    ),
)
