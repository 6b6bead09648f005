"""Downloads named after the design: the ``Content-Disposition`` of a file made from a design
(its name made safe by the core's ``file_name``, and the name itself as ``filename*``), and
the ``name`` query parameter of the routes that make files from a request body; an
analysis' result file is ``"<design name> - <analysis>.csv"`` (:func:`result_attachment`)."""

from __future__ import annotations

from typing import Annotated
from urllib.parse import quote

from fastapi import Query

from app.core.design_names import FILE_STEM_MAX, file_name, result_stem

DownloadName = Annotated[
    str,
    Query(
        max_length=200,
        description="Name the file after this (the design's name, made safe for a file name).",
    ),
]


def attachment(name: str, suffix: str, fallback: str = "design") -> str:
    """``attachment; filename="<safe name><suffix>"`` and, for a non-empty ``name``, the
    name as typed (UTF-8) in ``filename*``."""
    plain = f'attachment; filename="{file_name(name, suffix, fallback)}"'
    if not name.strip():
        return plain
    return f"{plain}; filename*=UTF-8''{quote(f'{name[:FILE_STEM_MAX]}{suffix}', safe='')}"


def result_attachment(design_name: str | None, analysis: str, suffix: str) -> str:
    """The ``Content-Disposition`` of an analysis' result file: named after the design
    (``"<design name> - <analysis><suffix>"``, made safe) when one is known, else
    ``"<analysis><suffix>"`` as before."""
    if not (design_name or "").strip():
        return f'attachment; filename="{file_name(analysis, suffix, analysis)}"'
    return attachment(result_stem(design_name, analysis), suffix, analysis)
