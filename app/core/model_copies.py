"""Copies of one validated model, made many times: every mutable part copied, nothing validated.

A new design starts as a copy of its preset's design. Validating the preset again for each
new design cost 150 µs (tracked) to 850 µs (SQR, whose validators check the legs in the shell);
``model_copy(deep=True)`` (``copy.deepcopy`` of every field) 230-280 µs. :func:`copier` walks
the model once and keeps where its mutable parts are (models, lists, dicts); the copier it
returns copies those parts only and shares the immutable values (numbers, strings, tuples of
them), so that a change to the copy, however deep, never reaches the original or another copy.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from datetime import date, datetime, time, timedelta
from enum import Enum
from typing import Any, TypeVar

from pydantic import BaseModel

M = TypeVar("M", bound=BaseModel)
Copy = Callable[[Any], Any]

_IMMUTABLE = (
    str,
    bytes,
    int,
    float,
    complex,
    bool,
    type(None),
    date,
    datetime,
    time,
    timedelta,
    Enum,
)


def copier(model: M) -> Callable[[M], M]:
    """A function that copies ``model`` (or a model of the same shape: the same parts in the
    same places) with each model, list and dict in it copied too."""
    plan = _plan(model)
    assert plan is not None  # a model is always copied
    return plan


def _plan(value: Any) -> Copy | None:
    """How to copy ``value``; None when it is immutable and can be shared."""
    if isinstance(value, BaseModel):
        return _model_plan(value)
    if isinstance(value, list):
        items = [_plan(v) for v in value]
        return lambda seq: [x if p is None else p(x) for p, x in zip(items, seq, strict=True)]
    if isinstance(value, dict):
        entries = {k: _plan(v) for k, v in value.items()}
        return lambda d: {k: v if entries[k] is None else entries[k](v) for k, v in d.items()}
    if isinstance(value, tuple | frozenset):
        items = [_plan(v) for v in value]
        if all(p is None for p in items):
            return None
        kind = type(value)
        return lambda seq: kind(x if p is None else p(x) for p, x in zip(items, seq, strict=True))
    if isinstance(value, _IMMUTABLE):
        return None
    return copy.deepcopy  # anything else (an array): copied whole


def _model_plan(model: BaseModel) -> Copy:
    parts = [(name, plan) for name, v in model.__dict__.items() if (plan := _plan(v)) is not None]
    cls = type(model)
    make = cls.__new__
    set_slot = object.__setattr__

    def copy_model(original: BaseModel) -> BaseModel:
        fields = original.__dict__.copy()
        for name, plan in parts:
            fields[name] = plan(fields[name])
        if original.__pydantic_extra__ is not None or original.__pydantic_private__ is not None:
            copied = original.__copy__()  # pydantic's own shallow copy knows what to keep
            set_slot(copied, "__dict__", fields)
            return copied
        # pydantic's __copy__ without its generic copies (a third of a new design's time)
        copied = make(cls)
        set_slot(copied, "__dict__", fields)
        set_slot(copied, "__pydantic_extra__", None)
        set_slot(copied, "__pydantic_fields_set__", set(original.__pydantic_fields_set__))
        set_slot(copied, "__pydantic_private__", None)
        return copied

    return copy_model
