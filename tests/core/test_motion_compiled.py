"""Compiled motion functions against the interpreter, over seeded random expressions.

The vector closure (``f(t)``) and the scalar one (``f.at(t)``) must give exactly the
interpreter's values (``f.interpret(t)``) and, where a selected value is undefined, the very
same located error.  Values are compared exactly: the closures apply the interpreter's
operations in its order, and numpy's float64 functions are the C library's here, as are
:mod:`math`'s.
"""

from __future__ import annotations

import math
import pickle
import random

import numpy as np
import pytest

from app.core.motion import (
    FUNCTIONS,
    MotionEvaluationError,
    MotionFunction,
    MotionSyntaxError,
    compile_expression,
)

TIMES = np.array([-2.0, -1.0, -0.5, 0.0, 0.25, 0.5, 1.0, 2.0, 3.7, 10.0, 19.0, 1e-9])
NUMBERS = ["0", "1", "2", "0.5", "3", "1e-3", "19", "1e200", "PI", "DTOR"]


def _expr(rng: random.Random, depth: int) -> str:
    if depth <= 0 or rng.random() < 0.2:
        return rng.choice(["time", "time", *NUMBERS])
    kind = rng.random()
    sub = lambda: _expr(rng, depth - 1)  # noqa: E731
    if kind < 0.3:
        return f"({sub()} {rng.choice(['+', '-', '*', '/', '**'])} {sub()})"
    if kind < 0.38:
        return f"-{sub()}"
    if kind < 0.5:
        return f"IF({sub()}: {sub()}, {sub()}, {sub()})"
    name = rng.choice(sorted(FUNCTIONS))
    spec = FUNCTIONS[name]
    n = spec.min_args if spec.max_args == spec.min_args else rng.choice([spec.min_args, 3])
    if name == "sign":
        n = rng.choice([1, 2])
    return f"{spec.name}({', '.join(sub() for _ in range(n))})"


def _outcome(fn):
    try:
        return "value", fn()
    except MotionEvaluationError as exc:
        return "error", (str(exc), exc.column, exc.function, exc.time)


def _expressions(n: int, seed: int):
    rng = random.Random(seed)
    out = []
    while len(out) < n:
        text = _expr(rng, rng.randint(1, 5))
        try:
            out.append(compile_expression(text))
        except MotionSyntaxError:  # e.g. STEP with constant x1 <= x0
            continue
    return out


@pytest.mark.parametrize("seed", range(4))
def test_vector_closure_is_the_interpreter(seed):
    errors = 0
    for f in _expressions(150, seed):
        kind, got = _outcome(lambda f=f: f(TIMES))
        ref_kind, ref = _outcome(lambda f=f: f.interpret(TIMES))
        assert kind == ref_kind, f.source
        if kind == "value":
            np.testing.assert_array_equal(got, ref, err_msg=f.source)
        else:
            assert got == ref, f.source
            errors += 1
    assert 0 < errors < 150  # both outcomes are exercised


@pytest.mark.parametrize("seed", range(4))
def test_scalar_closure_is_the_interpreter(seed):
    for f in _expressions(150, seed + 100):
        for t in TIMES:
            kind, got = _outcome(lambda f=f, t=t: f.at(float(t)))
            ref_kind, ref = _outcome(lambda f=f, t=t: float(f.interpret(np.array([t]))[0]))
            assert kind == ref_kind, (f.source, t)
            if kind == "value":
                assert got == ref or (math.isnan(got) and math.isnan(ref)), (f.source, t)
            else:
                assert got == ref, (f.source, t)


@pytest.mark.parametrize(
    "text, t, message",
    [
        ("log(time - 1)", 0.5, "column 1: log of a negative number at time = 0.5 s"),
        ("1 / (time - 2)", 2.0, "column 3: division by zero at time = 2 s"),
        ("atan(1e200 * 1e200 * time)", 1.0, "overflow in '*'"),
        ("STEP(time, time, 0, time - 1, 1)", 1.0, "STEP needs x1 > x0"),
        ("sqrt(time) ** -1", 0.0, "zero raised to a negative power"),
    ],
)
def test_errors_are_located_as_by_the_interpreter(text, t, message):
    """Undefined selected values, including an overflow hidden by a finite function of it."""
    f = compile_expression(text)
    for call in (lambda: f.at(t), lambda: f(np.array([t, 3.0]))):
        with pytest.raises(MotionEvaluationError) as exc:
            call()
        assert message in str(exc.value)


def test_unselected_branches_may_be_undefined():
    f = compile_expression("IF(time - 1: 0, 0, log(time - 1))")
    assert f.at(0.5) == 0.0 and f.at(2.0) == math.log(1.0)
    np.testing.assert_array_equal(f(np.array([0.5, 2.0])), [0.0, 0.0])


def test_ordinary_expressions_never_walk_the_tree(monkeypatch):
    """The compiled paths decide ordinary values alone: the interpreter is not called."""

    def fail(self, t):
        raise AssertionError("the interpreter was called")

    monkeypatch.setattr(MotionFunction, "interpret", fail)
    for text in (
        "0.15 + 0.01*sin(2*pi*time)",
        "IF(time-5: 0.14, 0.14, 0.16)",
        "STEP(time, 1, 0, 2, 0.3) + max(0, min(time, 1), 0.5) * SIGN(2, time - 3)",
    ):
        f = compile_expression(text)
        values = f(np.linspace(0, 10, 101))
        assert [f.at(float(t)) for t in np.linspace(0, 10, 101)] == values.tolist()


def test_pickled_function_is_compiled_again():
    f = compile_expression("IF(time-19: 1, 5, 0) + STEP(time, 0, 0, 1, 2)")
    g = pickle.loads(pickle.dumps(f))
    assert g.source == f.source and g.warnings == f.warnings
    np.testing.assert_array_equal(g(TIMES), f(TIMES))
    assert g.at(0.5) == f.at(0.5)


@pytest.mark.parametrize(
    "text",
    [
        "atan2(min(0, -0), -1)",
        "atan2(min(-0, 0), -1)",
        "atan2(max(0, -0), -1)",
        "atan2(max(-0, 0), -1)",
        "atan2(sign(-0), -1)",
        "atan2(SIGN(-0, -1), -1)",
    ],
)
def test_signed_zeros_are_numpys(text):
    """Ties of min/max keep numpy's choice of zero (atan2 tells -0 from 0: ±π)."""
    f = compile_expression(text)
    ref = float(f.interpret(np.array([1.0]))[0])
    assert f.at(1.0) == ref and float(f(1.0)) == ref
