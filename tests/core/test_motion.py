"""Tests of the motion-function language (app/core/motion.py).

Expected values come from hand calculation, closed forms or numpy directly — never from the
module under test.
"""

from __future__ import annotations

import ast
import dataclasses
import math
import pickle
from pathlib import Path

import numpy as np
import pytest

from app.core import motion
from app.core.motion import (
    MAX_DEPTH,
    MAX_EXPRESSION_LENGTH,
    MAX_TOKENS,
    MAX_WARNINGS,
    MotionEvaluationError,
    MotionFunction,
    MotionSyntaxError,
    compile_expression,
    evaluate,
)

# Section 3 of rolling-quadrupeds-sqr-cqr.md, square path, copied as printed (each has one
# closing parenthesis too many; the sentence's final '.' is not part of the function).
MOTOR_1 = "IF( time-19 : 1 , 5 , IF( time-38 : -1 , 5 , IF( time-57 : -1 , 5 , IF( time-76 : 1 , 5 , 0 ) ) ) ) )"
MOTOR_2 = "IF( time-19 : 1 , 5 , IF( time-38 : 1 , 5 , IF( time-57 : -1 , 5 , IF( time-76 : -1 , 5 , 0 ) ) ) ) )"
MOTOR_3 = "IF( time-19 : -1 , 5 , IF( time-38 : 1 , 5 , IF( time-57 : 1 , 5 , IF( time-76 : -1 , 5 , 0 ) ) ) ) )"
MOTOR_4 = "IF( time-19 : -1 , 5 , IF( time-38 : -1 , 5 , IF( time-57 : 1 , 5 , IF( time-76 : 1 , 5 , 0 ) ) ) ) )"

# Read by hand from the nesting: values on (0,19), (19,38), (38,57), (57,76), (76,inf); the
# '= 0' branch (5) applies exactly at 19, 38, 57 and 76.
PAPER_TABLE = {
    MOTOR_1: (1, -1, -1, 1, 0),
    MOTOR_2: (1, 1, -1, -1, 0),
    MOTOR_3: (-1, 1, 1, -1, 0),
    MOTOR_4: (-1, -1, 1, 1, 0),
}


def value(text: str, t: float) -> float:
    return float(compile_expression(text)(t))


# ------------------------------------------------------------------------------ arithmetic


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("2+3*4", 14.0),
        ("(2+3)*4", 20.0),
        ("-2**2", -4.0),
        ("(-2)**2", 4.0),
        ("2**3**2", 512.0),
        ("2**-1", 0.5),
        ("-2**-2", -0.25),
        ("10-4-3", 3.0),
        ("24/4/2", 3.0),
        ("2*3/4*5", 7.5),
        ("+-+3", -3.0),
        ("--3", 3.0),
        ("1e-3", 0.001),
        ("1E3", 1000.0),
        (".5", 0.5),
        ("5.", 5.0),
        ("1.5e+2", 150.0),
        ("2.5e-1*4", 1.0),
        ("7", 7.0),
    ],
)
def test_precedence_and_literals(text, expected):
    assert value(text, 0.0) == expected


def test_constants_and_case_insensitive_names():
    assert value("PI", 0) == math.pi
    assert value("pi", 0) == math.pi
    assert value("DTORAD", 0) == math.pi / 180
    assert value("dtor", 0) == math.pi / 180
    assert value("RTOD", 0) == 180 / math.pi
    assert value("30*DTORAD", 0) == pytest.approx(math.pi / 6, rel=1e-15)
    assert value("TIME*2", 1.5) == 3.0
    assert value("if(Time-1: SIN(pi/2), 0, Cos(0))", 0.0) == 1.0
    assert value("2*sin(PI/2*time) + 30*DTORAD", 1.0) == pytest.approx(2 + math.pi / 6, rel=1e-12)


_T = np.linspace(-0.9, 0.9, 37)


@pytest.mark.parametrize(
    ("text", "reference"),
    [
        ("sin(time)", np.sin(_T)),
        ("cos(time)", np.cos(_T)),
        ("tan(time)", np.tan(_T)),
        ("asin(time)", np.arcsin(_T)),
        ("acos(time)", np.arccos(_T)),
        ("atan(time)", np.arctan(_T)),
        ("atan2(time, 0.5)", np.arctan2(_T, 0.5)),
        ("atan2(-1, time)", np.arctan2(-1.0, _T)),
        ("exp(time)", np.exp(_T)),
        ("log(time+1)", np.log(_T + 1)),
        ("sqrt(time+1)", np.sqrt(_T + 1)),
        ("abs(time)", np.abs(_T)),
        ("sign(time)", np.sign(_T)),
        ("min(time, 0.2)", np.minimum(_T, 0.2)),
        ("max(time, 0.2)", np.maximum(_T, 0.2)),
        ("min(time, 0.5, -time)", np.minimum(np.minimum(_T, 0.5), -_T)),
        ("max(time, 0.5, -time, 0.7)", np.maximum(np.maximum(np.abs(_T), 0.5), 0.7)),
        ("time**3 - 2*time", _T**3 - 2 * _T),
    ],
)
def test_functions_match_numpy(text, reference):
    np.testing.assert_allclose(compile_expression(text)(_T), reference, rtol=1e-14, atol=1e-15)


def test_two_argument_sign_is_adams():
    # Adams: SIGN(a1, a2) = |a1| if a2 >= 0, -|a1| if a2 < 0.
    f = compile_expression("SIGN(-3, time)")
    assert f([-2.0, 0.0, 2.0]).tolist() == [-3.0, 3.0, 3.0]
    assert compile_expression("sign(time)")([-2.0, 0.0, 2.0]).tolist() == [-1.0, 0.0, 1.0]


# ------------------------------------------------------------------------------------ IF


def test_if_semantics_negative_zero_positive():
    f = compile_expression("IF(time-2: 10, 20, 30)")
    assert f([1.0, 2.0, 3.0]).tolist() == [10.0, 20.0, 30.0]
    assert f([1.999999, 2.000001]).tolist() == [10.0, 30.0]


def test_if_condition_and_branches_are_expressions():
    f = compile_expression("IF(sin(time): -time, 0, time**2)")
    assert f(1.0) == 1.0  # sin(1) > 0
    assert f(4.0) == -4.0  # sin(4) < 0
    assert f(0.0) == 0.0


@pytest.mark.parametrize("text", list(PAPER_TABLE))
def test_paper_square_path_motor_functions(text):
    inside = [
        (0.0, 10.0, 18.999),
        (19.001, 30.0, 37.5),
        (38.5, 45.0, 56.9),
        (57.1, 60.0, 75.99),
        (76.01, 90.0, 500.0),
    ]
    f = compile_expression(text)
    for expected, times in zip(PAPER_TABLE[text], inside, strict=True):
        assert f(np.array(times)).tolist() == [expected] * 3, (text, times)
    assert f([19.0, 38.0, 57.0, 76.0]).tolist() == [5.0] * 4


def test_paper_functions_are_a_square_path():
    # Wheel pairs (1, 2) and (3, 4) turn in opposite senses on one leg, same sense on the next.
    t = np.array([10.0, 30.0, 45.0, 65.0, 80.0])
    m = [compile_expression(text)(t) for text in PAPER_TABLE]
    assert np.all(np.abs(m[0] * m[2]) == np.where(t < 76, 1, 0))


# ---------------------------------------------------------------------------------- STEP


def test_step_values_and_smoothness():
    f = compile_expression("STEP(time, 1, 2, 3, 6)")
    assert f([-5.0, 0.0, 1.0]).tolist() == [2.0, 2.0, 2.0]  # h0 up to x0
    assert f([3.0, 4.0, 100.0]).tolist() == [6.0, 6.0, 6.0]  # h1 from x1
    assert float(f(2.0)) == 4.0  # midpoint = (h0 + h1) / 2
    # Δ = 0.25: 2 + 4 * 0.25² * (3 - 0.5) = 2.625
    assert float(f(1.5)) == pytest.approx(2.625, abs=1e-14)
    h = 1e-6
    for x in (1.0, 3.0):  # zero slope at both ends
        slope = (float(f(x + h)) - float(f(x - h))) / (2 * h)
        assert abs(slope) < 1e-5
    # Largest slope at the midpoint: 1.5 * (h1 - h0) / (x1 - x0) = 3
    slope = (float(f(2 + h)) - float(f(2 - h))) / (2 * h)
    assert slope == pytest.approx(3.0, rel=1e-6)


def test_step_with_expression_arguments():
    f = compile_expression("STEP(time*2, 0, -1, 4, 1)")
    assert float(f(1.0)) == 0.0  # x = 2 is the midpoint of [0, 4]


def test_step_needs_increasing_interval():
    with pytest.raises(MotionSyntaxError) as err:
        compile_expression("1 + STEP(time, 2, 0, 1, 1)")
    assert err.value.column == 5
    assert "x1 > x0" in err.value.message
    with pytest.raises(MotionSyntaxError):
        compile_expression("STEP(time, 1, 0, 1, 1)")
    # Not constant: checked where evaluated (x0 = time reaches x1 = 1 at time 1).
    f = compile_expression("STEP(time, time, 0, 1, 1)")
    assert float(f(0.5)) == 0.0  # x = x0 = 0.5 < x1: h0
    with pytest.raises(MotionEvaluationError) as ev:
        f([0.0, 0.5, 1.0, 2.0])
    assert ev.value.function == "STEP"
    assert ev.value.time == 1.0


# ------------------------------------------------------------------------ trailing parens


def test_trailing_parenthesis_from_the_paper_is_ignored_with_a_warning():
    f = compile_expression(MOTOR_1)
    column = len(MOTOR_1)  # the last character is the extra ')'
    assert f"column {column}: ignored 1 unbalanced trailing ')'" in f.warnings
    assert f(20.0) == -1.0


def test_several_trailing_parentheses_are_counted():
    f = compile_expression("sin(time)) )")
    assert f.warnings == ("column 10: ignored 2 unbalanced trailing ')'",)


def test_strict_mode_rejects_trailing_parentheses():
    with pytest.raises(MotionSyntaxError) as err:
        compile_expression(MOTOR_1, strict=True)
    assert err.value.column == len(MOTOR_1)
    balanced = compile_expression(MOTOR_1[:-1], strict=True)
    assert balanced.warnings == compile_expression(MOTOR_1).warnings[:1]


def test_stray_parenthesis_elsewhere_is_an_error():
    with pytest.raises(MotionSyntaxError) as err:
        compile_expression("time) + 1")
    assert err.value.column == 5
    assert "unbalanced ')'" in str(err.value)


# -------------------------------------------------------------------------------- errors


@pytest.mark.parametrize(
    ("text", "column", "fragment"),
    [
        ("IF(time-19, 1, 5, 0)", 11, "expected ':' after the IF condition"),
        ("IF( time-19 , 1, 5, 0)", 13, "expected ':' after the IF condition"),
        ("IF(time-19: 1, 5)", 1, "IF expects 3 values after ':'"),
        ("2 + IF(time: 1, 2, 3, 4)", 5, "IF expects 3 values after ':'"),
        ("sin(tim)", 5, "unknown name 'tim' (did you mean 'time'?)"),
        ("1 + sine(time)", 5, "did you mean 'sin'?"),
        ("sin(1, 2)", 1, "sin expects 1 argument"),
        ("atan2(time)", 1, "atan2 expects 2 arguments"),
        ("STEP(time, 0, 1)", 1, "STEP expects 5 arguments"),
        ("min(time)", 1, "at least 2 arguments"),
        ("sign(1, 2, 3)", 1, "1 or 2 arguments"),
        ("1 +", 4, "unexpected end of input"),
        ("IF(time", 8, "unexpected end of input"),
        ("(1 + 2", 7, "missing ')'"),
        ("sin(time", 9, "missing ')'"),
        ("((time)", 8, "missing ')'"),
        ("1 + * 2", 5, "unexpected '*'"),
        ("1 2", 3, "unexpected number '2'"),
        ("time time", 6, "unexpected name 'time'"),
        ("", 1, "empty expression"),
        ("   ", 1, "empty expression"),
        ("()", 2, "unexpected ')'"),
        ("1e", 1, "bad number '1e'"),
        ("2 * 1.2.3", 5, "bad number '1.2.3'"),
        ("3time", 1, "bad number '3time'"),
        ("1e999", 1, "bad number"),
        ("2^3", 2, "'**'"),
        ("time = 1", 6, "comparisons are not supported"),
        ("sin(1 : 2)", 7, "unexpected ':'"),
        ("1 : 2", 3, "unexpected ':'"),
        ("sin", 4, "expected '('"),
        ("time(2)", 5, "not a function"),
        ("sin(1 2)", 7, "expected ',' or ')'"),
        ("IF(time: 1, 2, 3).", 18, "sentence punctuation"),
        ("time \u2212 1", 6, "ASCII minus"),
    ],
)
def test_syntax_error_columns(text, column, fragment):
    with pytest.raises(MotionSyntaxError) as err:
        compile_expression(text)
    assert err.value.column == column, str(err.value)
    assert fragment in err.value.message
    assert str(err.value) == f"column {column}: {err.value.message}"
    assert isinstance(err.value, ValueError)


def test_exact_messages():
    with pytest.raises(MotionSyntaxError) as err:
        compile_expression("2 * tim")
    assert str(err.value) == "column 5: unknown name 'tim' (did you mean 'time'?)"
    with pytest.raises(MotionSyntaxError) as err:
        compile_expression("IF(time-19, 1, 5, 0)")
    assert str(err.value).startswith("column 11: expected ':' after the IF condition")


@pytest.mark.parametrize(
    "text",
    [
        "__import__('os')",
        "__import__",
        "os",
        "os.system",
        "time.__class__",
        "sin.__call__",
        "().__class__",
        "[].__class__",
        "(1).real",
        "ev" + "al('1')",  # spelt in two so that no source line reads as a call
        "exec",
        "open('x')",
        "globals()",
        "__builtins__",
        "lambda: 1",
        "1 if 1 else 2",
        "import os",
        "np.sin(time)",
        "math.pi",
        "sin[0]",
        "time; 1",
        "f'{1}'",
    ],
)
def test_no_python_names_are_reachable(text):
    with pytest.raises(MotionSyntaxError):
        compile_expression(text)


def test_module_never_calls_eval_exec_compile():
    tree = ast.parse(Path(motion.__file__).read_text())
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    attrs = {n.attr for n in ast.walk(tree) if isinstance(n, ast.Attribute)}
    forbidden = {"eval", "exec", "compile", "getattr", "__import__", "globals", "locals", "vars"}
    assert not names & forbidden
    assert not attrs & (forbidden - {"compile"})
    compiles = [n for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr == "compile"]
    assert all(isinstance(n.value, ast.Name) and n.value.id == "re" for n in compiles)


def test_length_token_and_depth_limits():
    with pytest.raises(MotionSyntaxError) as err:
        compile_expression("1" * (MAX_EXPRESSION_LENGTH + 1))
    assert "too long" in err.value.message
    compile_expression("1+" * ((MAX_TOKENS - 1) // 2) + "1")
    with pytest.raises(MotionSyntaxError) as err:
        compile_expression("1+" * MAX_TOKENS + "1")
    assert "too many tokens" in err.value.message

    ok = MAX_DEPTH - 1  # the outermost expression is one level
    assert float(compile_expression("(" * ok + "time" + ")" * ok)(2.0)) == 2.0
    deep = [
        "(" * MAX_DEPTH + "time" + ")" * MAX_DEPTH,
        "(" * 500 + "time" + ")" * 500,
        "sin(" * 300 + "time" + ")" * 300,
        "-" * 1000 + "1",
        "2**" * 500 + "2",
        "IF(time: " * 100 + "1" + ", 2, 3)" * 100,
    ]
    for text in deep:
        with pytest.raises(MotionSyntaxError) as err:
            compile_expression(text)
        assert "nested too deeply" in err.value.message


def test_long_flat_sums_do_not_recurse():
    text = "+".join(["time"] * 499)
    assert float(compile_expression(text)(2.0)) == 998.0


# --------------------------------------------------------------------------- domain errors


@pytest.mark.parametrize(
    ("text", "times", "function", "first_time"),
    [
        ("log(time - 1)", [3.0, 0.5, 2.0, 0.0], "log", 0.0),
        ("log(time - 1)", [3.0, 1.0, 2.0], "log", 1.0),
        ("2 * sqrt(time - 2)", [3.0, 1.5, 2.5, 1.0], "sqrt", 1.0),
        ("1 / (time - 4)", [0.0, 4.0, 5.0], "/", 4.0),
        ("acos(time)", [0.0, 1.5, 0.5], "acos", 1.5),
        ("exp(1000 * time)", [0.0, 1.0, 2.0], "exp", 1.0),
        ("(time - 3) ** 0.5", [5.0, 2.0], "**", 2.0),
    ],
)
def test_domain_errors_name_function_and_first_time(text, times, function, first_time):
    f = compile_expression(text)
    with pytest.raises(MotionEvaluationError) as err:
        f(np.array(times))
    assert err.value.function == function
    assert err.value.time == first_time
    assert f"time = {first_time:g} s" in str(err.value)
    assert str(err.value).startswith(f"column {err.value.column}:")


def test_unselected_branches_may_be_undefined():
    f = compile_expression("IF(time - 1: 0, 0, log(time - 1))")
    t = np.array([0.0, 1.0, 2.0])
    np.testing.assert_array_equal(f(t), [0.0, 0.0, math.log(1.0)])
    g = compile_expression("IF(time - 4: 1/(time - 4), 7, 1/(time - 4))")
    np.testing.assert_array_equal(g(np.array([3.0, 4.0, 6.0])), [-1.0, 7.0, 0.5])
    with pytest.raises(MotionEvaluationError) as err:  # selected at time 0
        compile_expression("IF(time - 1: log(time - 1), 0, 0)")(t)
    assert err.value.function == "log" and err.value.time == 0.0


def test_invalid_times_are_rejected():
    f = compile_expression("time")
    for bad in (np.nan, [0.0, np.inf], "abc", [1j]):
        with pytest.raises(MotionEvaluationError):
            f(bad)


def test_errors_pickle():
    err = MotionSyntaxError(3, "boom")
    back = pickle.loads(pickle.dumps(err))
    assert (back.column, back.message, str(back)) == (3, "boom", "column 3: boom")
    with pytest.raises(MotionEvaluationError) as ev:
        compile_expression("log(time)")(-1.0)
    back = pickle.loads(pickle.dumps(ev.value))
    assert (back.function, back.time, str(back)) == ("log", -1.0, str(ev.value))


# ---------------------------------------------------------------------- shapes and speed


def test_shapes():
    f = compile_expression("2*time + 1")
    assert f(1.0).shape == () and float(f(1.0)) == 3.0
    assert f([1.0]).shape == (1,)
    assert f(np.array([[0.0, 1.0], [2.0, 3.0]])).tolist() == [[1.0, 3.0], [5.0, 7.0]]
    assert f(np.array([])).shape == (0,)
    c = compile_expression("3")
    assert c(np.zeros(4)).tolist() == [3.0] * 4 and c(0).shape == ()
    assert f(np.arange(3)).dtype == np.float64
    t = np.array([1.0, 2.0])
    out = compile_expression("time")(t)
    out[0] = 99.0
    assert t[0] == 1.0  # never a view of the input


@pytest.mark.parametrize(
    "text",
    [
        MOTOR_3,
        "STEP(time, 1, -2, 4, 3) + sin(3*time)**2",
        "IF(sin(time): SIGN(time, cos(time)), 1, max(time, 2, -time)) / (1 + time**2)",
        "atan2(time - 2, 1 + abs(time)) * RTOD - exp(-time) * sqrt(1 + time**2)",
    ],
)
def test_vectorized_equals_scalar_loop(text):
    rng = np.random.default_rng(7)
    t = np.concatenate([rng.uniform(-10, 100, 300), [0.0, 19.0, 38.0, 57.0, 76.0]])
    f = compile_expression(text)
    looped = np.array([float(f(float(ti))) for ti in t])
    np.testing.assert_allclose(f(t), looped, rtol=1e-13, atol=1e-15)


def test_is_constant():
    assert compile_expression("2*PI + sin(1)").is_constant()
    assert not compile_expression("0*time").is_constant()  # structural
    assert not compile_expression(MOTOR_1).is_constant()


def test_motion_function_is_immutable_and_hashable():
    f = compile_expression("sin(time)")
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.source = "cos(time)"  # type: ignore[misc]
    assert f == compile_expression("sin(time)") and hash(f) == hash(compile_expression("sin(time)"))
    g = MotionFunction("IF(time: 1, 2, 3))")  # built directly: parsed on construction
    assert float(g(1.0)) == 3.0 and len(g.warnings) == 2


# --------------------------------------------------------------- warnings, discontinuities


def test_static_if_warning_once():
    f = compile_expression("IF(time: 1, 2, IF(time-1: 3, 4, 5))")
    assert f.warnings == (
        "column 1: IF-defined motion has discontinuous derivatives; MSC Adams "
        "recommends STEP for smooth motion",
    )
    assert compile_expression("STEP(time, 0, 0, 1, 1)").warnings == ()


def test_evaluate_reports_switch_times_and_jumps():
    values, warnings = evaluate("IF(time-19: 1, 5, IF(time-38: -1, 5, 0))", [0, 19, 20, 38, 40])
    assert values.tolist() == [1, 5, -1, 5, 0]
    switches = [w for w in warnings if "switches" in w]
    assert len(switches) == 2
    assert switches[0].startswith("column 1: IF switches value at time ≈ 19 s (jump from 1 to -1")
    assert "'= 0' branch gives 5" in switches[0]
    assert switches[1].startswith("column 19: IF switches value at time ≈ 38 s (jump from -1 to 0")


def test_evaluate_without_a_grid_reports_only_parse_warnings():
    f = compile_expression(MOTOR_1)
    values, warnings = f.evaluate(20.0)
    assert values.shape == () and float(values) == -1.0
    assert warnings == list(f.warnings)


def test_warnings_are_capped():
    text = " + ".join(f"IF(time-{k}: 0, 0, 1)" for k in range(1, 16))
    values, warnings = evaluate(text, np.linspace(0, 20, 201))
    assert values[-1] == 15.0
    assert len(warnings) == MAX_WARNINGS
    assert "more warnings not shown" in warnings[-1]
    assert len(set(warnings)) == len(warnings)


def test_discontinuities_of_the_paper_functions():
    for text in PAPER_TABLE:
        found = compile_expression(text).discontinuities(0.0, 100.0)
        np.testing.assert_allclose(found, [19.0, 38.0, 57.0, 76.0], rtol=0, atol=1e-6)
    # Endpoints are excluded; a switch exactly at t_lo is not inside the interval.
    assert compile_expression(MOTOR_1).discontinuities(19.0, 38.0) == []
    assert compile_expression(MOTOR_1).discontinuities(10.0, 40.0) == pytest.approx([19, 38])


def test_discontinuities_refine_to_non_grid_times():
    f = compile_expression("IF(sin(time): -1, 0, 1)")
    found = f.discontinuities(0.5, 10.0)
    np.testing.assert_allclose(found, [math.pi, 2 * math.pi, 3 * math.pi], rtol=0, atol=1e-9)
    g = compile_expression("IF(time - 1/3: 0, 0, 1)")
    assert g.discontinuities(0, 1) == pytest.approx([1 / 3], abs=1e-12)


def test_discontinuities_ignore_ifs_that_are_not_in_effect():
    # The inner IF would switch at 20, but the outer one selects 0 until 50.
    f = compile_expression("IF(time - 50: 0, 0, IF(time - 20: 1, 2, 3))")
    assert f.discontinuities(0, 100) == pytest.approx([50.0])


def test_discontinuities_of_sign_and_of_zero_regions():
    f = compile_expression("sign(time - 3.5) + SIGN(2, time - 7.25)")
    assert f.discontinuities(0, 10) == pytest.approx([3.5, 7.25], abs=1e-9)
    # Condition 0 on [0, 10] and [20, inf), negative in between.
    g = compile_expression("IF(max(time - 10, 0) * min(time - 20, 0): 1, 2, 3)")
    assert g.discontinuities(0, 30) == pytest.approx([10.0, 20.0], abs=1e-9)
    assert g([5.0, 15.0, 25.0]).tolist() == [2.0, 1.0, 2.0]


def test_continuous_functions_have_no_discontinuities():
    assert compile_expression("STEP(time, 1, 0, 2, 1) + sin(time)").discontinuities(0, 5) == []
    assert compile_expression("3").discontinuities(0, 5) == []
    assert compile_expression(MOTOR_1).discontinuities(5.0, 5.0) == []
    with pytest.raises(ValueError):
        compile_expression(MOTOR_1).discontinuities(5.0, 1.0)
