"""Names of designs and of the files made from them: a new design's default name, kept
unique among the stored ones ("SQR default (2)"), and a safe file name from a design's name
(exports are named after the design)."""

from __future__ import annotations

import re

from app.core.designs import NAME_MAX, Family, unique_name

__all__ = ["default_name", "file_name", "result_file_name", "result_stem", "unique_name"]

FILE_STEM_MAX = 80


def default_name(family: Family, preset: str) -> str:
    """A new design's name from its preset: ``"SQR default"`` for ``sqr-default``,
    ``"Tracked paper section 8"`` for the tracked ``paper-section-8``."""
    words = preset.split("-")
    if words[0].casefold() == family.casefold():
        words[0] = words[0].upper() if len(words[0]) <= 3 else words[0].capitalize()
    else:
        words.insert(0, family.capitalize())
    return " ".join(w for w in words if w)[:NAME_MAX]


def file_name(name: str, suffix: str, fallback: str = "design") -> str:
    """A file name safe in any file system and header from a design's name: runs of other
    characters than ASCII letters, digits, ``.``, ``_`` and ``-`` become ``-`` (and runs of
    ``-`` one, so ``"Line 4 - fit"`` is ``"Line-4-fit"``); at most
    ``FILE_STEM_MAX`` characters before ``suffix``; ``fallback`` when nothing is left."""
    stem = re.sub(r"(?:[^A-Za-z0-9._]|-)+", "-", name).strip("-.")[:FILE_STEM_MAX].strip("-.")
    return f"{stem or fallback}{suffix}"


def result_stem(design_name: str | None, analysis: str) -> str:
    """The name of an analysis' result file made from a design, before its suffix:
    ``"<design name> - <analysis>"``; ``analysis`` alone when no design (or a blank name)
    is known."""
    name = (design_name or "").strip()
    if not name:
        return analysis
    keep = max(1, FILE_STEM_MAX - len(analysis) - 3)  # a long name keeps the analysis' word
    return f"{name[:keep].rstrip()} - {analysis}"


def result_file_name(design_name: str | None, analysis: str, suffix: str) -> str:
    """A safe file name for an analysis' result (``"Line-4-simulate.csv"`` for the design
    "Line 4"; ``"simulate.csv"`` without a design): :func:`file_name` of :func:`result_stem`."""
    return file_name(result_stem(design_name, analysis), suffix, analysis)
