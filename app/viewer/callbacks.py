"""Small helpers for GUI callbacks shared by the studios."""

from __future__ import annotations

import math
from typing import Any


def named(label: str, fn: Any) -> Any:
    """Give a callback the name its error messages use ("<label> failed")."""

    def wrapper(*args: Any) -> Any:
        return fn(*args)

    wrapper.__name__ = label
    return wrapper


def same_value(a: float, b: float) -> bool:
    """A widget echo or a slider moved back: equal within float noise (no re-check, no save)."""
    return math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-15)
