"""The registry of validation cases: a case is a function returning rows.

``@case("name", "tracked", slow=False)`` registers it; :func:`selected` gives the fast
subset (point checks, closed forms, short MuJoCo runs) or all of them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from .rows import Family, Row


@dataclass(frozen=True)
class Case:
    name: str
    family: Family
    slow: bool
    run: Callable[[], list[Row]]


CASES: dict[str, Case] = {}


def case(name: str, family: Family, *, slow: bool = False):
    def register(fn: Callable[[], list[Row]]) -> Callable[[], list[Row]]:
        if name in CASES:
            raise RuntimeError(f"validation case {name!r} registered twice")
        CASES[name] = Case(name, family, slow, fn)
        return fn

    return register


FAMILY_ORDER: tuple[Family, ...] = ("tracked", "rolling")


def selected(subset: str) -> list[Case]:
    """``fast``: the cases without ``slow``; ``full``: all, fast ones first; each part by
    paper (tracked robot, then rolling quadrupeds) in registration order."""
    if subset not in ("fast", "full"):
        raise ValueError(f"subset: {subset!r} is not 'fast' or 'full'")
    ordered = sorted(CASES.values(), key=lambda c: FAMILY_ORDER.index(c.family))
    fast = [c for c in ordered if not c.slow]
    return fast if subset == "fast" else fast + [c for c in ordered if c.slow]
