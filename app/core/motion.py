"""The motion-function language: MSC-Adams style functions of ``time``.

Both source papers drive their motors with functions of time written the way MSC Adams prints
them, e.g. the rolling-robot paper's square path::

    IF( time-19 : 1 , 5 , IF( time-38 : -1 , 5 , 0 ) )

This module parses such text with a hand-written tokenizer and recursive-descent parser into an
immutable tree and evaluates the tree vectorized with numpy.  Nothing here calls ``eval``,
``exec`` or ``compile`` and no Python name is ever looked up: the only names are the variable
``time``, the constants in :data:`CONSTANTS` and the functions in :data:`FUNCTIONS` (an explicit
whitelist mapping a name to its arity and numpy implementation).

Grammar (EBNF; ``{ }`` repeats, ``[ ]`` is optional)::

    expression := sum
    sum        := product { ("+" | "-") product }          (* left-associative *)
    product    := unary { ("*" | "/") unary }              (* left-associative *)
    unary      := ("-" | "+") unary | power
    power      := primary [ "**" unary ]                   (* right-associative; -2**2 = -4 *)
    primary    := number | "time" | constant | call | if | "(" expression ")"
    call       := function "(" expression { "," expression } ")"
    if         := "IF" "(" expression ":" expression "," expression "," expression ")"
    number     := digits [ "." [ digits ] ] [ exponent ] | "." digits [ exponent ]
    exponent   := ("e" | "E") [ "+" | "-" ] digits

Names are case-insensitive, as in Adams (``IF``/``if``, ``TIME``/``time``, ``SIN``/``sin``).
Only ASCII digits and letters are accepted; any whitespace separates tokens.

Adams semantics (implemented as in the MSC Adams / SOLIDWORKS Motion function reference):

* ``IF(x: a, b, c)`` is ``a`` where ``x < 0``, ``b`` where ``x == 0``, ``c`` where ``x > 0``.
* ``STEP(x, x0, h0, x1, h1)`` is ``h0`` for ``x <= x0``, ``h1`` for ``x >= x1`` and the cubic
  ``h0 + (h1-h0)·Δ²·(3-2Δ)``, ``Δ = (x-x0)/(x1-x0)``, in between; it needs ``x1 > x0``.
* ``SIGN(a, b)`` (two arguments) is ``|a|`` where ``b >= 0`` and ``-|a|`` where ``b < 0``;
  ``sign(x)`` with one argument is numpy's sign (-1, 0 or 1).
* ``atan2(y, x)`` is the angle of the point (x, y); ``log`` is the natural logarithm.

Extra trailing ``)`` (as printed in the paper) are ignored with a warning unless ``strict``;
every other syntax problem raises :class:`MotionSyntaxError` with a 1-based ``column``.  A
domain error (log of a negative number, division by zero, ...) in a value that is actually
selected raises :class:`MotionEvaluationError` naming the function and the first time at which it
happened; branches of ``IF`` that are not selected may be undefined.  The reference, with the
decisions taken, is ``docs/motion-language.md``.
"""

from __future__ import annotations

import difflib
import math
import operator
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache, reduce
from types import MappingProxyType
from typing import Any

import numpy as np

__all__ = [
    "CONSTANTS",
    "DISCONTINUITY_SAMPLES",
    "FUNCTIONS",
    "MAX_DEPTH",
    "MAX_EXPRESSION_LENGTH",
    "MAX_TOKENS",
    "MAX_WARNINGS",
    "MotionEvaluationError",
    "MotionFunction",
    "MotionSyntaxError",
    "compile_expression",
    "evaluate",
]

MAX_EXPRESSION_LENGTH = 4000
"""Longest accepted expression, in characters."""
MAX_TOKENS = 1000
"""Most tokens (numbers, names, operators, parentheses) in one expression."""
MAX_DEPTH = 64
"""Deepest nesting: each parenthesis, call, ``IF``, unary sign and ``**`` level counts one."""
MAX_WARNINGS = 10
"""``evaluate`` returns at most this many warnings (the last one then says how many were cut)."""
DISCONTINUITY_SAMPLES = 20001
"""Uniform samples used by :meth:`MotionFunction.discontinuities` before refining by bisection."""

_SWITCHES_SHOWN_PER_IF = 3
_BISECTION_ITERATIONS = 200
_ZERO_WIDTH = 1e-9  # a zero set of an IF condition narrower than this (relative) is a point


# --------------------------------------------------------------------------------------- errors


class MotionSyntaxError(ValueError):
    """The text is not a valid motion function; ``column`` is 1-based, ``message`` has no prefix."""

    def __init__(self, column: int, message: str) -> None:
        self.column = column
        self.message = message
        super().__init__(f"column {column}: {message}")

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), (self.column, self.message))


class MotionEvaluationError(ValueError):
    """A selected value is undefined (domain error, overflow) or the times given are invalid.

    ``column``/``function`` locate the operation (``None`` for invalid times), ``time`` is the
    first (smallest) time at which it happened, ``message`` is the text without location.
    """

    def __init__(
        self,
        message: str,
        *,
        column: int | None = None,
        function: str | None = None,
        time: float | None = None,
        text: str | None = None,
    ) -> None:
        self.message = message
        self.column = column
        self.function = function
        self.time = time
        super().__init__(text if text is not None else message)

    def __reduce__(self) -> tuple[Any, ...]:
        return (
            _rebuild_evaluation_error,
            (self.message, self.column, self.function, self.time, str(self)),
        )


def _rebuild_evaluation_error(message, column, function, time, text) -> MotionEvaluationError:
    return MotionEvaluationError(message, column=column, function=function, time=time, text=text)


# ---------------------------------------------------------------------------------- the whitelist


def _step(x, x0, h0, x1, h1):
    """MSC Adams STEP: cubic blend from h0 (x <= x0) to h1 (x >= x1); NaN where x1 <= x0."""
    width = x1 - x0
    valid = width > 0
    delta = np.clip((x - x0) / np.where(valid, width, 1.0), 0.0, 1.0)
    out = h0 + (h1 - h0) * delta * delta * (3.0 - 2.0 * delta)
    out = np.where(x >= x1, h1, out)
    out = np.where(x <= x0, h0, out)
    return np.where(valid, out, np.nan)


def _sign(a, b=None):
    """sign(x): numpy sign.  SIGN(a, b): MSC Adams, |a| where b >= 0 and -|a| where b < 0."""
    if b is None:
        return np.sign(a)
    magnitude = np.abs(a)
    return np.where(b >= 0, magnitude, -magnitude)


def _dom_log(x):
    return [(x < 0, "log of a negative number"), (x == 0, "log of zero")]


def _dom_sqrt(x):
    return [(x < 0, "sqrt of a negative number")]


def _dom_unit(name):
    def domain(x):
        return [(np.abs(x) > 1, f"{name} of a number outside [-1, 1]")]

    return domain


def _dom_step(x, x0, h0, x1, h1):
    return [(x1 <= x0, "STEP needs x1 > x0")]


def _dom_divide(a, b):
    return [(b == 0, "division by zero")]


def _dom_power(a, b):
    return [
        ((a == 0) & (b < 0), "zero raised to a negative power"),
        ((a < 0) & (b != np.floor(b)), "negative number raised to a non-integer power"),
    ]


class _Undefined(ArithmeticError):
    """A compiled closure met a value it does not decide (non-finite, out of a domain): the
    interpreter evaluates that time again and says what happened."""


def _finite(x: float) -> float:
    if x - x != 0.0:  # inf - inf and nan - nan are nan
        raise _Undefined
    return x


def _min2(a: float, b: float) -> float:
    return a if a < b else b  # numpy's minimum: the second value on a tie (signed zeros)


def _max2(a: float, b: float) -> float:
    return a if a > b else b


def _step_scalar(x, x0, h0, x1, h1):
    """:func:`_step` for one float, the same operations in the same order."""
    width = x1 - x0
    if not width > 0:
        raise _Undefined
    if x <= x0:
        return h0
    if x >= x1:
        return h1
    delta = (x - x0) / width
    delta = 0.0 if delta < 0.0 else delta  # np.clip: the value itself on a tie
    delta = 1.0 if delta > 1.0 else delta
    return h0 + (h1 - h0) * delta * delta * (3.0 - 2.0 * delta)


def _sign_scalar(a, b=None):
    if b is None:
        return 1.0 if a > 0 else (-1.0 if a < 0 else 0.0)
    return abs(a) if b >= 0 else -abs(a)


@dataclass(frozen=True, slots=True)
class _Function:
    """One whitelisted function: arity range, numpy implementation, the same for one float
    (``scalar``: the compiled closures' hot path), domain-error classifier."""

    name: str
    min_args: int
    max_args: int | None  # None: no upper bound
    impl: Callable[..., Any]
    scalar: Callable[..., float]
    usage: str
    domain: Callable[..., list] | None = None


def _fold(ufunc):
    return lambda *args: reduce(ufunc, args)


_FUNCTION_LIST = (
    _Function("sin", 1, 1, np.sin, math.sin, "sin(x)"),
    _Function("cos", 1, 1, np.cos, math.cos, "cos(x)"),
    _Function("tan", 1, 1, np.tan, math.tan, "tan(x)"),
    _Function("asin", 1, 1, np.arcsin, math.asin, "asin(x)", _dom_unit("asin")),
    _Function("acos", 1, 1, np.arccos, math.acos, "acos(x)", _dom_unit("acos")),
    _Function("atan", 1, 1, np.arctan, math.atan, "atan(x)"),
    _Function("atan2", 2, 2, np.arctan2, math.atan2, "atan2(y, x)"),
    _Function("exp", 1, 1, np.exp, math.exp, "exp(x)"),
    _Function("log", 1, 1, np.log, math.log, "log(x)", _dom_log),
    _Function("sqrt", 1, 1, np.sqrt, math.sqrt, "sqrt(x)", _dom_sqrt),
    _Function("abs", 1, 1, np.abs, abs, "abs(x)"),
    _Function("sign", 1, 2, _sign, _sign_scalar, "sign(x) or SIGN(a, b)"),
    _Function("min", 2, None, _fold(np.minimum), _fold(_min2), "min(a, b, ...)"),
    _Function("max", 2, None, _fold(np.maximum), _fold(_max2), "max(a, b, ...)"),
    _Function("STEP", 5, 5, _step, _step_scalar, "STEP(x, x0, h0, x1, h1)", _dom_step),
)

FUNCTIONS = MappingProxyType({f.name.lower(): f for f in _FUNCTION_LIST})
"""The whitelist: lower-case name → arity, numpy implementation, usage (``IF`` is syntax)."""

CONSTANTS = MappingProxyType(
    {
        "pi": math.pi,
        "dtorad": math.pi / 180.0,  # degrees → radians (MSC Adams' name)
        "dtor": math.pi / 180.0,  # Adams' own spelling of the same constant
        "rtod": 180.0 / math.pi,  # radians → degrees (Adams)
    }
)
"""Named constants (lower-case keys; names are case-insensitive)."""

_DISPLAY = {
    "time": "time",
    "if": "IF",
    "step": "STEP",
    "pi": "PI",
    "dtorad": "DTORAD",
    "dtor": "DTOR",
    "rtod": "RTOD",
}


def _display(key: str) -> str:
    return _DISPLAY.get(key, key)


# -------------------------------------------------------------------------------------- the tree


@dataclass(frozen=True, slots=True)
class Num:
    value: float
    col: int


@dataclass(frozen=True, slots=True)
class Time:
    col: int


@dataclass(frozen=True, slots=True)
class Neg:
    operand: Node
    col: int


@dataclass(frozen=True, slots=True)
class Chain:
    """``first op1 x1 op2 x2 ...`` for a run of ``+ -`` or of ``* /`` (kept flat, left to right)."""

    first: Node
    rest: tuple[tuple[str, Node, int], ...]  # (operator, operand, column of the operator)
    col: int


@dataclass(frozen=True, slots=True)
class Pow:
    base: Node
    exponent: Node
    col: int  # column of '**'


@dataclass(frozen=True, slots=True)
class Call:
    name: str  # key into FUNCTIONS
    args: tuple[Node, ...]
    col: int


@dataclass(frozen=True, slots=True)
class If:
    cond: Node
    neg: Node
    zero: Node
    pos: Node
    col: int


Node = Num | Time | Neg | Chain | Pow | Call | If


def _children(node: Node) -> tuple[Node, ...]:
    if isinstance(node, Neg):
        return (node.operand,)
    if isinstance(node, Chain):
        return (node.first, *(item[1] for item in node.rest))
    if isinstance(node, Pow):
        return (node.base, node.exponent)
    if isinstance(node, Call):
        return node.args
    if isinstance(node, If):
        return (node.cond, node.neg, node.zero, node.pos)
    return ()


def _walk(node: Node):
    """All nodes, parents before children, in source order (iterative: no recursion limit)."""
    stack = [node]
    while stack:
        current = stack.pop()
        yield current
        stack.extend(reversed(_children(current)))


def _uses_time(node: Node) -> bool:
    return any(isinstance(n, Time) for n in _walk(node))


# ---------------------------------------------------------------------------------- tokenizer


@dataclass(frozen=True, slots=True)
class _Token:
    kind: str  # "num", "name", "op", "end", "error" (text = the message)
    text: str
    col: int
    value: float = 0.0

    def describe(self) -> str:
        if self.kind == "end":
            return "end of input"
        if self.kind == "num":
            return f"number '{self.text}'"
        if self.kind == "name":
            return f"name '{self.text}'"
        return f"'{self.text}'"


_NUMBER = re.compile(r"(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NUMBER_TAIL = re.compile(r"[A-Za-z0-9_.]*")
_SINGLE_OPS = frozenset("+-*/(),:")
_HINTS = {
    "^": "use '**' for powers",
    "=": "comparisons are not supported; use IF(x: a, b, c)",
    "<": "comparisons are not supported; use IF(x: a, b, c)",
    ">": "comparisons are not supported; use IF(x: a, b, c)",
    "!": "comparisons are not supported; use IF(x: a, b, c)",
    "'": "strings are not supported",
    '"': "strings are not supported",
    "\u2212": "use the ASCII minus '-'",
    "\u2013": "use the ASCII minus '-'",
    "\u2014": "use the ASCII minus '-'",
    "\u00d7": "use '*' for multiplication",
    "\u00b7": "use '*' for multiplication",
}


def _tokenize(text: str) -> list[_Token]:
    """All tokens, ending with an ``end`` token, or with an ``error`` token at the first
    lexical problem (the parser raises it when it gets there, so errors come left to right)."""
    tokens: list[_Token] = []
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        col = i + 1
        if ch.isspace():
            i += 1
            continue
        if len(tokens) >= MAX_TOKENS:
            return [*tokens, _Token("error", f"too many tokens (limit {MAX_TOKENS})", col)]
        problem = None
        m = _NUMBER.match(text, i) if ch in "0123456789." else None
        if m is not None:
            end = m.end()
            value = float(m.group())
            if end < n and (text[end].isalnum() or text[end] in "_."):
                problem = f"bad number '{text[i : _NUMBER_TAIL.match(text, end).end()]}'"
            elif not math.isfinite(value):
                problem = f"bad number '{m.group()}' (too large)"
            else:
                tokens.append(_Token("num", m.group(), col, value))
                i = end
                continue
        elif ch.isascii() and (ch.isalpha() or ch == "_"):
            m = _NAME.match(text, i)
            assert m is not None
            tokens.append(_Token("name", m.group(), col))
            i = m.end()
            continue
        elif text.startswith("**", i):
            tokens.append(_Token("op", "**", col))
            i += 2
            continue
        elif ch in _SINGLE_OPS:
            tokens.append(_Token("op", ch, col))
            i += 1
            continue
        elif ch == ".":
            if text[i + 1 :].strip() == "":
                hint = "a trailing '.' is sentence punctuation: remove it"
            else:
                hint = "attribute access and other Python syntax are not supported"
            problem = f"unexpected '.' ({hint})"
        else:
            shown = repr(ch) if ch.isprintable() else f"U+{ord(ch):04X}"
            hint = _HINTS.get(ch)
            problem = f"unexpected character {shown}" + (f" ({hint})" if hint else "")
        return [*tokens, _Token("error", problem, col)]
    tokens.append(_Token("end", "", n + 1))
    return tokens


# ------------------------------------------------------------------------------------- parser

_EXPECTED_OPERAND = "expected a number, 'time', a constant, a function or '('"


class _Parser:
    def __init__(self, tokens: list[_Token], strict: bool) -> None:
        self.tokens = tokens
        self.pos = 0
        self.depth = 0
        self.strict = strict
        self.warnings: list[str] = []
        self.first_if_col: int | None = None

    # -- helpers
    def peek(self) -> _Token:
        tok = self.tokens[self.pos]
        if tok.kind == "error":
            raise MotionSyntaxError(tok.col, tok.text)
        return tok

    def advance(self) -> _Token:
        tok = self.peek()
        if tok.kind != "end":
            self.pos += 1
        return tok

    def at(self, op: str) -> bool:
        tok = self.peek()
        return tok.kind == "op" and tok.text == op

    @staticmethod
    def fail(col: int, message: str):
        raise MotionSyntaxError(col, message)

    # -- grammar
    def parse(self) -> Node:
        if self.peek().kind == "end":
            self.fail(1, "empty expression")
        node = self.sum()
        tok = self.peek()
        if tok.kind == "end":
            return node
        if self.at(")"):
            j = self.pos
            while self.tokens[j].kind == "op" and self.tokens[j].text == ")":
                j += 1
            if self.tokens[j].kind == "error":
                self.pos = j
                self.peek()  # raises the lexical error
            count = j - self.pos
            if self.tokens[j].kind == "end" and not self.strict:
                self.warnings.append(f"column {tok.col}: ignored {count} unbalanced trailing ')'")
                return node
            suffix = (
                " (strict: trailing ')' are not ignored)" if self.tokens[j].kind == "end" else ""
            )
            self.fail(tok.col, "unbalanced ')' (no matching '(')" + suffix)
        if tok.kind in ("num", "name") or self.at("("):
            self.fail(
                tok.col,
                f"unexpected {tok.describe()} after a complete expression (missing operator?)",
            )
        if self.at(":"):
            self.fail(tok.col, "unexpected ':' (':' only follows the condition of IF(...))")
        if self.at(","):
            self.fail(tok.col, "unexpected ',' outside a function's argument list")
        self.fail(tok.col, f"unexpected {tok.describe()}")  # pragma: no cover (all ops covered)
        raise AssertionError  # pragma: no cover

    def sum(self) -> Node:
        first = self.product()
        rest = []
        while self.at("+") or self.at("-"):
            op = self.advance()
            rest.append((op.text, self.product(), op.col))
        return Chain(first, tuple(rest), _col(first)) if rest else first

    def product(self) -> Node:
        first = self.unary()
        rest = []
        while self.at("*") or self.at("/"):
            op = self.advance()
            rest.append((op.text, self.unary(), op.col))
        return Chain(first, tuple(rest), _col(first)) if rest else first

    def unary(self) -> Node:
        self.depth += 1
        try:
            if self.depth > MAX_DEPTH:
                self.fail(
                    self.peek().col,
                    f"expression is nested too deeply (limit {MAX_DEPTH} "
                    "levels of parentheses, calls, signs and '**')",
                )
            if self.at("-"):
                op = self.advance()
                return Neg(self.unary(), op.col)
            if self.at("+"):
                self.advance()
                return self.unary()
            return self.power()
        finally:
            self.depth -= 1

    def power(self) -> Node:
        base = self.primary()
        if self.at("**"):
            op = self.advance()
            return Pow(base, self.unary(), op.col)
        return base

    def primary(self) -> Node:
        tok = self.peek()
        if tok.kind == "num":
            self.advance()
            return Num(tok.value, tok.col)
        if tok.kind == "name":
            return self.name()
        if self.at("("):
            self.advance()
            inner = self.sum()
            self.close(tok, "'('")
            return inner
        if tok.kind == "end":
            self.fail(tok.col, f"unexpected end of input ({_EXPECTED_OPERAND})")
        if self.at(")"):
            self.fail(tok.col, f"unexpected ')' ({_EXPECTED_OPERAND})")
        self.fail(tok.col, f"unexpected {tok.describe()} ({_EXPECTED_OPERAND})")
        raise AssertionError  # pragma: no cover

    def close(self, opener: _Token, what: str) -> None:
        """Consume the ')' matching ``opener`` or fail with a helpful message."""
        tok = self.peek()
        if self.at(")"):
            self.advance()
            return
        if tok.kind == "end":
            self.fail(
                tok.col,
                f"unexpected end of input: missing ')' to close {what} at column {opener.col}",
            )
        self.fail(
            tok.col, f"expected ')' to close {what} at column {opener.col}, found {tok.describe()}"
        )

    def name(self) -> Node:
        tok = self.advance()
        key = tok.text.lower()
        call = self.at("(")
        if key == "time" or key in CONSTANTS:
            if call:
                self.fail(
                    self.peek().col,
                    f"'{tok.text}' is not a function (implicit "
                    "multiplication is not supported; use '*')",
                )
            if key == "time":
                return Time(tok.col)
            return Num(CONSTANTS[key], tok.col)
        if key == "if" or key in FUNCTIONS:
            if not call:
                self.fail(self.peek().col, f"expected '(' after {tok.text}")
            return self.if_(tok) if key == "if" else self.call(tok, key)
        self.fail(tok.col, _unknown_name(tok.text, call))
        raise AssertionError  # pragma: no cover

    def arguments(self, name_tok: _Token, first: Node | None = None) -> list[Node]:
        """Comma-separated expressions up to and including the closing ')'."""
        args = [first if first is not None else self.sum()]
        while True:
            tok = self.peek()
            if self.at(","):
                self.advance()
                args.append(self.sum())
                continue
            if self.at(")"):
                self.advance()
                return args
            if tok.kind == "end":
                self.fail(
                    tok.col,
                    f"unexpected end of input: missing ')' to close "
                    f"{name_tok.text}( at column {name_tok.col}",
                )
            if self.at(":"):
                self.fail(
                    tok.col,
                    f"unexpected ':' in the arguments of {name_tok.text} "
                    "(':' only follows the condition of IF(...))",
                )
            self.fail(
                tok.col,
                f"expected ',' or ')' after argument {len(args)} of "
                f"{name_tok.text}, found {tok.describe()}",
            )

    def call(self, name_tok: _Token, key: str) -> Node:
        self.advance()  # '('
        spec = FUNCTIONS[key]
        if self.at(")"):
            args: list[Node] = []
            self.advance()
        else:
            args = self.arguments(name_tok)
        k = len(args)
        if k < spec.min_args or (spec.max_args is not None and k > spec.max_args):
            if spec.max_args == spec.min_args:
                want = f"{spec.min_args} argument{'s' if spec.min_args != 1 else ''}"
            elif spec.max_args is None:
                want = f"at least {spec.min_args} arguments"
            else:
                want = f"{spec.min_args} or {spec.max_args} arguments"
            self.fail(name_tok.col, f"{name_tok.text} expects {want} (got {k}): {spec.usage}")
        node = Call(key, tuple(args), name_tok.col)
        if key == "step":
            _check_constant_step(node, name_tok.text)
        return node

    def if_(self, name_tok: _Token) -> Node:
        self.advance()  # '('
        if self.first_if_col is None:
            self.first_if_col = name_tok.col
        usage = "IF(condition: value_if_negative, value_if_zero, value_if_positive)"
        if self.at(")"):
            self.fail(self.peek().col, f"IF needs a condition: {usage}")
        cond = self.sum()
        tok = self.peek()
        if not self.at(":"):
            if tok.kind == "end":
                self.fail(tok.col, "unexpected end of input: expected ':' after the IF condition")
            self.fail(
                tok.col, f"expected ':' after the IF condition, found {tok.describe()} ({usage})"
            )
        self.advance()
        if self.at(")"):
            values: list[Node] = []
            self.advance()
        else:
            values = self.arguments(name_tok)
        if len(values) != 3:
            self.fail(name_tok.col, f"IF expects 3 values after ':' (got {len(values)}): {usage}")
        return If(cond, values[0], values[1], values[2], name_tok.col)


def _col(node: Node) -> int:
    return node.col if not isinstance(node, Chain) else _col(node.first)


def _unknown_name(text: str, call: bool) -> str:
    functions = [*FUNCTIONS, "if"]
    values = ["time", *CONSTANTS]
    pool = functions if call else values
    match = difflib.get_close_matches(text.lower(), pool, n=1, cutoff=0.6)
    if not match:
        match = difflib.get_close_matches(text.lower(), functions + values, n=1, cutoff=0.6)
    kind = "function" if call else "name"
    hint = f" (did you mean '{_display(match[0])}'?)" if match else ""
    return f"unknown {kind} '{text}'{hint}"


def _check_constant_step(node: Call, shown: str) -> None:
    """STEP with time-independent x0, x1: x1 > x0 is checked now, otherwise when evaluated."""
    x0, x1 = node.args[1], node.args[3]
    if _uses_time(x0) or _uses_time(x1):
        return
    v0, v1 = _raw(x0, np.zeros(1))[0], _raw(x1, np.zeros(1))[0]
    if math.isfinite(v0) and math.isfinite(v1) and not v1 > v0:
        raise MotionSyntaxError(
            node.col, f"{shown} needs x1 > x0 (got x0 = {_fmt(v0)}, x1 = {_fmt(v1)})"
        )


# ---------------------------------------------------------------------------------- evaluator


def _merge(first, second):
    """Error codes: ``first`` wins where both have one (-1 = no error)."""
    if first is None:
        return second
    if second is None:
        return first
    return np.where(first >= 0, first, second)


class _Evaluator:
    """Evaluates a tree on a 1-D array of times.

    Every node returns ``(values, codes)``: values broadcastable to ``t`` and ``codes`` either
    ``None`` or an int array (-1 = fine, otherwise an index into ``messages``).  Invariant: a
    non-finite value always carries a code, so an undefined value cannot leak out unreported.
    With ``track`` the evaluator also records, for every IF and sign node, where the node is
    selected (``active``) and the values of its switching argument.
    """

    __slots__ = ("t", "messages", "record")

    def __init__(self, t: np.ndarray, track: bool = False) -> None:
        self.t = t
        self.messages: list[tuple[int, str, str]] = []  # (column, function, message)
        self.record: dict[int, tuple[Any, Any]] | None = {} if track else None

    def code_for(self, col: int, function: str, message: str) -> int:
        key = (col, function, message)
        if key in self.messages:
            return self.messages.index(key)
        self.messages.append(key)
        return len(self.messages) - 1

    def checked(self, out, codes, col: int, function: str, domain, args):
        """Give a code to every new non-finite value (inputs fine, output not)."""
        finite = np.isfinite(out)
        if finite.all():
            return codes
        bad = ~finite
        if codes is not None:
            bad = bad & (codes < 0)
        if not bad.any():
            return codes
        shape = np.broadcast_shapes(np.shape(out), np.shape(codes) if codes is not None else ())
        new = (
            np.full(shape, -1, dtype=np.int32)
            if codes is None
            else np.array(np.broadcast_to(codes, shape), dtype=np.int32)
        )
        remaining = np.array(np.broadcast_to(bad, shape))
        for mask, message in domain(*args) if domain is not None else ():
            hit = remaining & np.broadcast_to(mask, shape)
            if hit.any():
                new[hit] = self.code_for(col, function, message)
                remaining &= ~hit
        if remaining.any():
            shown = function if function[0].isalpha() else f"'{function}'"
            new[remaining] = self.code_for(
                col, function, f"overflow in {shown} (result is not finite)"
            )
        return new

    def run(self, node: Node, active: Any = True):
        kind = type(node)
        if kind is Num:
            return np.float64(node.value), None
        if kind is Time:
            return self.t, None
        if kind is Neg:
            value, codes = self.run(node.operand, active)
            return -value, codes
        if kind is Chain:
            acc, codes = self.run(node.first, active)
            for op, operand, col in node.rest:
                value, more = self.run(operand, active)
                codes = _merge(codes, more)
                if op == "+":
                    out, domain = acc + value, None
                elif op == "-":
                    out, domain = acc - value, None
                elif op == "*":
                    out, domain = acc * value, None
                else:
                    out, domain = acc / value, _dom_divide
                codes = self.checked(out, codes, col, op, domain, (acc, value))
                acc = out
            return acc, codes
        if kind is Pow:
            base, codes = self.run(node.base, active)
            exponent, more = self.run(node.exponent, active)
            codes = _merge(codes, more)
            out = np.power(base, exponent)
            return out, self.checked(out, codes, node.col, "**", _dom_power, (base, exponent))
        if kind is Call:
            spec = FUNCTIONS[node.name]
            values = []
            codes = None
            for arg in node.args:
                value, more = self.run(arg, active)
                values.append(value)
                codes = _merge(codes, more)
            if self.record is not None and node.name == "sign":
                self.record[id(node)] = (active, values[-1])
            out = spec.impl(*values)
            return out, self.checked(out, codes, node.col, spec.name, spec.domain, values)
        if kind is If:
            cond, codes = self.run(node.cond, active)
            neg = cond < 0
            zero = cond == 0
            if self.record is not None:
                self.record[id(node)] = (active, cond)
                a, ca = self.run(node.neg, active & neg)
                b, cb = self.run(node.zero, active & zero)
                c, cc = self.run(node.pos, active & ~(neg | zero))
            else:
                a, ca = self.run(node.neg)
                b, cb = self.run(node.zero)
                c, cc = self.run(node.pos)
            out = np.where(neg, a, np.where(zero, b, c))
            if ca is not None or cb is not None or cc is not None:
                chosen = np.where(
                    neg,
                    -1 if ca is None else ca,
                    np.where(zero, -1 if cb is None else cb, -1 if cc is None else cc),
                )
                codes = _merge(codes, chosen)
            return out, codes
        raise TypeError(f"not a motion-function node: {node!r}")  # pragma: no cover


def _raw(node: Node, t: np.ndarray) -> np.ndarray:
    """Values of ``node`` at ``t`` with undefined values left as NaN/inf (never raises)."""
    with np.errstate(all="ignore"):
        value, _ = _Evaluator(t).run(node)
    return np.array(np.broadcast_to(value, t.shape), dtype=np.float64)


def _as_times(t: Any) -> np.ndarray:
    try:
        arr = np.asarray(t)
    except (TypeError, ValueError) as exc:
        raise MotionEvaluationError(
            f"time must be a number or an array of numbers ({exc})"
        ) from None
    if arr.dtype.kind not in "biuf":
        raise MotionEvaluationError(f"time must be real numbers, not {arr.dtype}")
    arr = arr.astype(np.float64, copy=False)
    finite = np.isfinite(arr)
    if not finite.all():
        index = int(np.flatnonzero(~finite.reshape(-1))[0])
        raise MotionEvaluationError(
            f"time values must be finite (got {arr.reshape(-1)[index]} at index {index})"
        )
    return arr


def _fmt(x: float) -> str:
    x = float(x)
    if x == 0:
        return "0"
    return f"{x:.6g}"


def _close(x: float, y: float) -> bool:
    if not (math.isfinite(x) and math.isfinite(y)):
        return x == y
    return abs(x - y) <= 1e-9 * max(1.0, abs(x), abs(y))


# ---------------------------------------------------------------------------- compiled closures
#
# A parsed tree is turned once into two closures (no eval/exec/compile: each node becomes a
# Python function over the closures of its children, built by the code below only).  They
# compute the values alone, with no error codes and no tree walk; wherever they meet a value
# that is not finite (numpy's floating-point flags, raised as errors here, or a finiteness
# test on a float) they give up, and the interpreter (:class:`_Evaluator`) evaluates those
# times again: it returns the same values or raises the located error, so the semantics are
# the interpreter's by construction.  The vector closure applies the interpreter's numpy
# operations in the same order (identical values); the scalar one the same operations on one
# float with :mod:`math` (the ODE's hot path) and evaluates only the selected branch of IF.

_ARITHMETIC = {"+": operator.add, "-": operator.sub, "*": operator.mul, "/": operator.truediv}


def _vector_closure(node: Node) -> Callable[[np.ndarray], Any]:
    kind = type(node)
    if kind is Num:
        value = np.float64(node.value)
        return lambda t: value
    if kind is Time:
        return lambda t: t
    if kind is Neg:
        operand = _vector_closure(node.operand)
        return lambda t: -operand(t)
    if kind is Chain:
        first = _vector_closure(node.first)
        rest = tuple((_ARITHMETIC[op], _vector_closure(x)) for op, x, _ in node.rest)

        def chain(t):
            acc = first(t)
            for op, f in rest:
                acc = op(acc, f(t))
            return acc

        return chain
    if kind is Pow:
        base, exponent = _vector_closure(node.base), _vector_closure(node.exponent)
        return lambda t: np.power(base(t), exponent(t))
    if kind is Call:
        spec = FUNCTIONS[node.name]
        impl, args = spec.impl, tuple(_vector_closure(a) for a in node.args)
        if spec.domain is None:
            return lambda t: impl(*[f(t) for f in args])

        def checked(t):  # STEP marks its own domain errors with NaN, raising no flag
            out = impl(*[f(t) for f in args])
            if not np.isfinite(out).all():
                raise _Undefined
            return out

        return checked
    if kind is If:
        cond, neg, zero, pos = (
            _vector_closure(x) for x in (node.cond, node.neg, node.zero, node.pos)
        )

        def branch(t):
            c = cond(t)
            return np.where(c < 0, neg(t), np.where(c == 0, zero(t), pos(t)))

        return branch
    raise TypeError(f"not a motion-function node: {node!r}")  # pragma: no cover


def _scalar_closure(node: Node) -> Callable[[float], float]:
    kind = type(node)
    if kind is Num:
        value = float(node.value)
        return lambda t: value
    if kind is Time:
        return lambda t: t
    if kind is Neg:
        operand = _scalar_closure(node.operand)
        return lambda t: -operand(t)
    if kind is Chain:
        return _scalar_chain(node)
    if kind is Pow:
        base, exponent = _scalar_closure(node.base), _scalar_closure(node.exponent)
        return lambda t: _finite(math.pow(base(t), exponent(t)))
    if kind is Call:
        impl = FUNCTIONS[node.name].scalar
        args = tuple(_scalar_closure(a) for a in node.args)
        if len(args) == 1:
            (arg,) = args
            return lambda t: _finite(impl(arg(t)))
        return lambda t: _finite(impl(*[f(t) for f in args]))
    if kind is If:
        cond, neg, zero, pos = (
            _scalar_closure(x) for x in (node.cond, node.neg, node.zero, node.pos)
        )

        def branch(t):
            c = cond(t)
            return neg(t) if c < 0 else (zero(t) if c == 0 else pos(t))

        return branch
    raise TypeError(f"not a motion-function node: {node!r}")  # pragma: no cover


def _scalar_chain(node: Chain) -> Callable[[float], float]:
    """A ``+ -`` or ``* /`` run on one float.  A head of numbers is folded once, by the same
    operations in the same order (a step that is not finite is left to run time), and the
    finiteness test is inline: the hot path of ``c0 + c1 * f(time)``."""
    rest = list(node.rest)
    head: float | None = float(node.first.value) if type(node.first) is Num else None
    while head is not None and rest and type(rest[0][1]) is Num:
        try:
            head = _finite(_ARITHMETIC[rest[0][0]](head, float(rest[0][1].value)))
        except _GIVE_UP:
            break
        rest.pop(0)
    if head is not None and not rest:
        value = head
        return lambda t: value
    first = _scalar_closure(node.first) if head is None else None
    ops = tuple((_ARITHMETIC[op], _scalar_closure(x)) for op, x, _ in rest)
    if head is not None and len(ops) == 1:
        c, ((op, f),) = head, ops

        def pair(t):
            acc = op(c, f(t))
            if acc - acc != 0.0:  # inf - inf and nan - nan are nan
                raise _Undefined
            return acc

        return pair

    def chain(t):
        acc = head if first is None else first(t)
        for op, f in ops:
            acc = op(acc, f(t))
            if acc - acc != 0.0:
                raise _Undefined
        return acc

    return chain


_GIVE_UP = (ArithmeticError, ValueError)  # _Undefined, numpy's FloatingPointError, math's own


# --------------------------------------------------------------------------- switch detection


@dataclass(frozen=True, slots=True)
class _Event:
    """A change of the side (-1, 0, +1) of an IF condition or sign argument.

    ``time`` is where the new side starts (the zero itself for a point zero), ``t_left`` and
    ``t_right`` are adjacent times on the old and on the new side.
    """

    time: float
    left: int
    right: int
    t_left: float
    t_right: float
    zero_point: bool
    active: bool


def _side(values: np.ndarray) -> np.ndarray:
    """-1, 0, 1 by sign; 2 for NaN (undefined, never a switch)."""
    return np.where(np.isnan(values), 2, np.sign(values)).astype(np.int8)


def _bisect(node: Node, lo: np.ndarray, hi: np.ndarray, target: np.ndarray):
    """Vectorized bisection to adjacent floats: side(lo) == target, side(hi) != target."""
    lo = lo.astype(np.float64, copy=True)
    hi = hi.astype(np.float64, copy=True)
    for _ in range(_BISECTION_ITERATIONS):
        mid = lo + (hi - lo) * 0.5
        live = (mid > lo) & (mid < hi) & (hi - lo > 1e-30)
        if not live.any():
            break
        same = _side(_raw(node, mid)) == target
        lo = np.where(live & same, mid, lo)
        hi = np.where(live & ~same, mid, hi)
    return lo, hi


def _find_events(node: Node, values: Any, active: Any, grid: np.ndarray) -> list[_Event]:
    """Side changes of ``node`` (values on ``grid``), refined to adjacent floats."""
    if np.ndim(values) == 0 or grid.size < 2:
        return []
    s = _side(np.broadcast_to(values, grid.shape))
    act = np.broadcast_to(np.asarray(active, dtype=bool), grid.shape)
    change = np.flatnonzero((s[:-1] != s[1:]) & (s[:-1] != 2) & (s[1:] != 2))
    if change.size == 0:
        return []
    before, after = s[change], s[change + 1]
    lo, hi = _bisect(node, grid[change], grid[change + 1], before)
    # A crossing (-1 → 1 on the grid) may hit an exact zero at ``hi``: find where it ends.
    hit_zero = (before != 0) & (after != 0) & (_side(_raw(node, hi)) == 0)
    hz = np.flatnonzero(hit_zero)
    lo2, hi2 = _bisect(node, hi[hz], grid[change[hz] + 1], np.zeros(hz.size, dtype=np.int8))
    second = dict(zip(hz.tolist(), range(hz.size), strict=True))

    # Primitive boundaries in time order: (kind, z, from, to, t_left, t_right, active).
    prims: list[tuple[str, float, int, int, float, float, bool]] = []
    for k in range(change.size):
        i = int(change[k])
        a, b = int(before[k]), int(after[k])
        is_active = bool(act[i] or act[i + 1])
        if a != 0 and b != 0:
            j = second.get(k)
            if j is None:
                prims.append(("cross", hi[k], a, b, lo[k], hi[k], is_active))
            else:
                prims.append(("enter", hi[k], a, 0, lo[k], hi[k], is_active))
                prims.append(("leave", lo2[j], 0, b, lo2[j], hi2[j], is_active))
        elif b == 0:
            prims.append(("enter", hi[k], a, 0, lo[k], hi[k], is_active))
        else:
            prims.append(("leave", lo[k], 0, b, lo[k], hi[k], is_active))

    events: list[_Event] = []
    t_first, t_last = float(grid[0]), float(grid[-1])
    k = 0
    while k < len(prims):
        kind, z, a, b, t_left, t_right, is_active = prims[k]
        z = float(z)
        width = _ZERO_WIDTH * max(1.0, abs(z))
        if (
            kind == "enter"
            and k + 1 < len(prims)
            and prims[k + 1][0] == "leave"
            and float(prims[k + 1][1]) - z <= width
        ):
            nxt = prims[k + 1]
            events.append(
                _Event(z, a, nxt[3], float(t_left), float(nxt[5]), True, is_active or nxt[6])
            )
            k += 2
            continue
        k += 1
        if kind == "leave" and k == 1 and s[0] == 0 and z - t_first <= width:
            continue  # the grid starts on a point zero: nothing switches inside the grid
        if kind == "enter" and k == len(prims) and s[-1] == 0 and t_last - z <= width:
            continue  # the grid ends on a point zero
        events.append(_Event(z, a, b, float(t_left), float(t_right), False, is_active))
    return events


def _event_nodes(root: Node) -> list[tuple[Node, Node]]:
    """(node, switching argument) for every IF and every sign call, in source order."""
    found = []
    for node in _walk(root):
        if isinstance(node, If):
            found.append((node, node.cond))
        elif isinstance(node, Call) and node.name == "sign":
            found.append((node, node.args[-1]))
    return found


def _switch_warnings(node: If, events: list[_Event]) -> list[str]:
    if not events:
        return []
    shown = events[:_SWITCHES_SHOWN_PER_IF]
    left = _raw(node, np.array([e.t_left for e in shown]))
    right = _raw(node, np.array([e.t_right for e in shown]))
    at = _raw(node, np.array([e.time for e in shown]))
    out = []
    for e, v_left, v_right, v_at in zip(shown, left, right, at, strict=True):
        when = _fmt(e.time)
        point = ""
        if e.zero_point and not _close(v_at, v_left) and not _close(v_at, v_right):
            point = f"; exactly at time = {when} s the '= 0' branch gives {_fmt(v_at)}"
        if e.left == e.right:
            if point:
                out.append(
                    f"column {node.col}: IF condition touches 0 at time ≈ {when} s "
                    f"(value {_fmt(v_left)} on both sides{point})"
                )
            continue
        if _close(v_left, v_right):
            out.append(
                f"column {node.col}: IF switches branch at time ≈ {when} s without a jump "
                f"(value {_fmt(v_left)}{point})"
            )
        else:
            out.append(
                f"column {node.col}: IF switches value at time ≈ {when} s (jump from "
                f"{_fmt(v_left)} to {_fmt(v_right)}{point})"
            )
    if len(events) > len(shown):
        out.append(
            f"column {node.col}: IF switches {len(events) - len(shown)} more times on "
            f"this grid (last at time ≈ {_fmt(events[-1].time)} s)"
        )
    return out


def _cap(warnings: list[str]) -> list[str]:
    unique = list(dict.fromkeys(warnings))
    if len(unique) <= MAX_WARNINGS:
        return unique
    kept = unique[: MAX_WARNINGS - 1]
    kept.append(f"... {len(unique) - len(kept)} more warnings not shown")
    return kept


# ------------------------------------------------------------------------------------ the API


@dataclass(frozen=True)
class MotionFunction:
    """A parsed motion function of ``time``; build it with :func:`compile_expression`.

    Calling it returns float64 values of the same shape as ``t``: a Python/numpy scalar gives a
    0-d array (``float(f(2.0))`` works), a list or array of shape S gives shape S.
    """

    source: str
    warnings: tuple[str, ...] = ()
    _root: Node | None = field(default=None, repr=False, compare=False)
    _vector: Callable[[np.ndarray], Any] = field(init=False, repr=False, compare=False)
    _scalar: Callable[[float], float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self._root is None:  # built directly from source text: parse it (non-strict)
            compiled = compile_expression(self.source)
            object.__setattr__(self, "_root", compiled._root)
            if not self.warnings:
                object.__setattr__(self, "warnings", compiled.warnings)
        object.__setattr__(self, "_vector", _vector_closure(self._root))
        object.__setattr__(self, "_scalar", _scalar_closure(self._root))

    def __reduce__(self) -> tuple[Any, ...]:  # the closures are rebuilt, not pickled
        return (type(self), (self.source, self.warnings, self._root))

    def at(self, t: float) -> float:
        """The value at one time ``t`` (a float), by the compiled scalar closure: the hot path
        of an ODE right-hand side.  Same value and errors as ``float(self(t))``."""
        try:
            if t - t == 0.0:  # finite
                return self._scalar(t)
        except _GIVE_UP:
            pass
        return float(self.interpret(np.array([t], dtype=np.float64))[0])

    def __call__(self, t: Any) -> np.ndarray:
        times = _as_times(t)
        try:
            with np.errstate(over="raise", invalid="raise", divide="raise", under="ignore"):
                value = self._vector(times.reshape(-1))
            out = np.array(np.broadcast_to(value, times.size), dtype=np.float64)
            if np.isfinite(out).all():
                return out.reshape(times.shape)
        except _GIVE_UP:
            pass
        return self.interpret(times)

    def interpret(self, t: Any) -> np.ndarray:
        """``self(t)`` by walking the tree (the reference the compiled closures follow: it
        locates every undefined value and raises :class:`MotionEvaluationError`)."""
        times = _as_times(t)
        flat = times.reshape(-1)
        with np.errstate(all="ignore"):
            evaluator = _Evaluator(flat)
            value, codes = evaluator.run(self._root)
        if codes is not None:
            codes = np.broadcast_to(codes, flat.shape)
            bad = codes >= 0
            if bad.any():
                raise self._domain_error(evaluator, flat, codes, bad)
        out = np.array(np.broadcast_to(value, flat.shape), dtype=np.float64)
        if not np.isfinite(out).all():  # pragma: no cover (the evaluator's invariant)
            index = int(np.flatnonzero(~np.isfinite(out))[0])
            raise MotionEvaluationError(
                "value is not finite",
                time=float(flat[index]),
                text=f"value is not finite at time = {flat[index]:.10g} s",
            )
        return out.reshape(times.shape)

    @staticmethod
    def _domain_error(evaluator: _Evaluator, flat, codes, bad) -> MotionEvaluationError:
        where = np.flatnonzero(bad)
        first = int(where[np.argmin(flat[where])])
        col, function, message = evaluator.messages[int(codes[first])]
        when = float(flat[first])
        text = f"column {col}: {message} at time = {when:.10g} s"
        if flat.size > 1:
            text += f" ({where.size} of {flat.size} samples affected)"
        return MotionEvaluationError(message, column=col, function=function, time=when, text=text)

    def evaluate(self, t: Any) -> tuple[np.ndarray, list[str]]:
        """Values at ``t`` and the warnings: the parse-time ones, then each IF switch found
        between the smallest and largest time of ``t`` (refined to the exact time), capped at
        :data:`MAX_WARNINGS` and de-duplicated."""
        values = self(t)
        warnings = list(self.warnings)
        if not any(isinstance(node, If) for node, _ in _event_nodes(self._root)):
            return values, _cap(warnings)  # no IF: no switch to report
        grid = np.unique(_as_times(t))
        if grid.size >= 2 and not self.is_constant():
            with np.errstate(all="ignore"):
                evaluator = _Evaluator(grid, track=True)
                evaluator.run(self._root)
            for node, argument in _event_nodes(self._root):
                if not isinstance(node, If):
                    continue
                active, cond = evaluator.record[id(node)]
                events = [
                    e
                    for e in _find_events(argument, cond, active, grid)
                    if e.active and (e.left != e.right or e.zero_point)
                ]
                warnings.extend(_switch_warnings(node, events))
        return values, _cap(warnings)

    def is_constant(self) -> bool:
        """True when the expression does not mention ``time`` (structural test)."""
        return not _uses_time(self._root)

    def discontinuities(self, t_lo: float, t_hi: float) -> list[float]:
        """Sorted times strictly inside (t_lo, t_hi) where an IF that is in effect changes
        branch or a ``sign`` argument changes sign — where an integrator should split.

        The switching arguments are sampled at :data:`DISCONTINUITY_SAMPLES` uniform times and
        each sign change is refined by bisection down to adjacent floating-point numbers, so
        ``time-19`` gives exactly 19.0.  Switches closer together than the sampling step, or a
        condition that only touches 0, can be missed; see ``docs/motion-language.md``.
        """
        lo, hi = float(t_lo), float(t_hi)
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError("t_lo and t_hi must be finite")
        if hi < lo:
            raise ValueError(f"t_lo must not exceed t_hi (got {lo} > {hi})")
        nodes = _event_nodes(self._root)
        if hi == lo or not nodes or self.is_constant():
            return []
        grid = np.linspace(lo, hi, DISCONTINUITY_SAMPLES)
        with np.errstate(all="ignore"):
            evaluator = _Evaluator(grid, track=True)
            evaluator.run(self._root)
        times = []
        for node, argument in nodes:
            active, values = evaluator.record[id(node)]
            for e in _find_events(argument, values, active, grid):
                if e.active and e.left != e.right and lo < e.time < hi:
                    times.append(e.time)
        merged: list[float] = []
        for when in sorted(times):
            if not merged or when - merged[-1] > _ZERO_WIDTH * max(1.0, abs(when)):
                merged.append(when)
        return merged


def compile_expression(text: str, *, strict: bool = False) -> MotionFunction:
    """Parse ``text`` into a :class:`MotionFunction` (raises :class:`MotionSyntaxError`).

    ``strict=True`` makes extra trailing ``)`` an error instead of a warning.
    """
    if not isinstance(text, str):
        raise TypeError(f"a motion function is text, not {type(text).__name__}")
    return _compile(text, bool(strict))


@lru_cache(maxsize=256)
def _compile(text: str, strict: bool) -> MotionFunction:
    if len(text) > MAX_EXPRESSION_LENGTH:
        raise MotionSyntaxError(
            MAX_EXPRESSION_LENGTH + 1,
            f"expression is too long ({len(text)} characters; limit {MAX_EXPRESSION_LENGTH})",
        )
    parser = _Parser(_tokenize(text), strict)
    root = parser.parse()
    warnings = []
    if parser.first_if_col is not None:
        warnings.append(
            f"column {parser.first_if_col}: IF-defined motion has discontinuous "
            "derivatives; MSC Adams recommends STEP for smooth motion"
        )
    warnings.extend(parser.warnings)
    return MotionFunction(text, tuple(warnings), root)


def evaluate(text: str, t: Any) -> tuple[np.ndarray, list[str]]:
    """Convenience: ``compile_expression(text).evaluate(t)``."""
    return compile_expression(text).evaluate(t)
