"""The one way a core model declares a field's unit: SI number fields and word fields.

Every design, set-up and run model states beside each field what it means (``description``)
and its SI unit (``json_schema_extra["unit"]``, with the paper's ``symbol`` where it has one).
The API's schema, the viewer's number boxes, the CLI's flags and the revision summaries all
read the unit from there, so it is declared here once rather than by a helper in each module.
A number field is finite (``allow_inf_nan=False``): an infinite or NaN input is a 422 naming
the field, not a solver's failure. A word field (a choice, a name) has the unit ``""``, so
the tables that list every field's unit still find one.
"""

from __future__ import annotations

from typing import Any

from pydantic import Field

__all__ = ["si_field", "word_field"]


def si_field(
    default: Any, description: str, unit: str, *, symbol: str | None = None, **constraints: Any
) -> Any:
    """A finite number field in ``unit`` (an SI unit, e.g. ``"m"``, ``"rad/s"``), with the
    paper's ``symbol`` if given and pydantic's ``constraints`` (``ge``, ``le``, ``gt``, ...)."""
    extra = {"unit": unit} if symbol is None else {"symbol": symbol, "unit": unit}
    return Field(
        default=default,
        description=description,
        allow_inf_nan=False,
        json_schema_extra=extra,
        **constraints,
    )


def word_field(default: Any, description: str) -> Any:
    """A field that is not a number (one of a set of words, a name): its unit is ``""``."""
    return Field(default=default, description=description, json_schema_extra={"unit": ""})
