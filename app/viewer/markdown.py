"""The studios' GUI text: escaping for viser's Markdown, messages that show only when set."""

from __future__ import annotations

from typing import Any


def md_escape(text: str) -> str:
    """``text`` shown literally in a Markdown widget (no tags, no emphasis, no tables)."""
    out = text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    for ch in "\\`*_[]#|":
        out = out.replace(ch, "\\" + ch)
    return out


def set_message(handle: Any, text: str) -> None:
    """Show ``text`` in a message widget; an empty text hides it (no blank gap in the panel)."""
    handle.content = text
    handle.visible = bool(text)


def expression_message(text: str, column: int | None, message: str) -> str:
    """Inline parse error: the message and a caret under the column (1-based)."""
    if column is None:
        return f"⚠ {md_escape(message)}"
    line = text.replace("\n", " ")
    caret = " " * max(column - 1, 0) + "^"
    return f"⚠ column {column}: {md_escape(message)}\n\n```\n{line}\n{caret}\n```"
