"""Checking a motion function of ``time`` as it is typed: the core's parser, then the message.

Both studios take motion functions (the tracked robot's sprocket torques, the rolling
quadrupeds' motor functions); each passes the example its empty-input message suggests.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from app.core.motion import MotionSyntaxError, compile_expression
from app.viewer.markdown import expression_message, md_escape


@dataclass(frozen=True)
class ExpressionCheck:
    ok: bool
    message: str = ""
    column: int | None = None
    warnings: tuple[str, ...] = ()


def check_expression(text: str, example: str) -> ExpressionCheck:
    """Parse a motion function of ``time``; on a syntax error say where (1-based column)."""
    if not text.strip():
        return ExpressionCheck(False, f"enter a motion function of time, e.g. {example}")
    try:
        fn = compile_expression(text)
    except MotionSyntaxError as exc:
        return ExpressionCheck(False, exc.message, exc.column)
    return ExpressionCheck(True, warnings=tuple(fn.warnings))


def check_feedback(text: str, check: ExpressionCheck, skip: Iterable[str] = ()) -> str:
    """What the message under the input says: the error with a caret, or the parser's notes
    (less those containing a ``skip`` phrase); "" when there is nothing to say."""
    if not check.ok:
        return expression_message(text, check.column, check.message)
    skip = tuple(skip)
    notes = [w for w in check.warnings if not any(phrase in w for phrase in skip)]
    return f"<small>ℹ {md_escape('; '.join(notes))}</small>" if notes else ""
