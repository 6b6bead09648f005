"""Design documents on disk and in the database: schema upgrades and the design file format.

A stored design is the JSON of :class:`~app.core.designs.Design` (``model_dump(mode="json")``)
and carries ``schema_version``. Reading an older document runs the upgrade steps registered
here one version at a time (``UPGRADES[n]`` turns a version-``n`` document into version
``n + 1``) until it is at :data:`~app.core.designs.SCHEMA_VERSION`; a document newer than
this code knows is refused rather than guessed at.

Versions:

* **0**: an unversioned document (no ``schema_version``), e.g. written by hand: the tracked
  design's fields (``preset``, ``params``, ``variant``, ``slope_form``, ``simulation``) may
  stand at the top level instead of under ``tracked``.
* **1**: the first versioned document.
* **2**: adds ``forked_from`` (the design a fork was made from, or ``null``).
* **3**: the design holds its own family's model only: a tracked design has no ``rolling``,
  an SQR/CQR design no ``tracked`` (documents of version 2 and before gave every design a
  default tracked robot, never shown on a rolling design; the upgrade drops the other
  family's section). A document without ``family`` is a tracked design.

A *design file* (what ``GET /api/designs/{id}/export`` and ``python -m app export`` write, and
``POST /api/designs/import`` reads) wraps one document::

    {"format": "locomotion-studio/design", "format_version": 1, "schema_version": 3,
     "exported": "2026-01-01T00:00:00Z", "design": {...}}

Adding a schema version: bump ``SCHEMA_VERSION`` in ``app.core.designs``, change the model,
and register the step from the previous version here with ``@upgrade_step(previous)``.
"""

from __future__ import annotations

import copy
from collections.abc import Callable
from datetime import UTC, datetime
from typing import Any

from pydantic import ValidationError

from app import __version__
from app.core import jsontext
from app.core.designs import ROLLING_FAMILIES, SCHEMA_VERSION, Design

FILE_FORMAT = "locomotion-studio/design"
FILE_FORMAT_VERSION = 1
MAX_DEPTH = 32  # nesting of a design document is < 10; deeper input is refused

Document = dict[str, Any]
UPGRADES: dict[int, Callable[[Document], Document]] = {}

_TRACKED_KEYS = ("preset", "params", "variant", "slope_form", "simulation")


class DocumentError(ValueError):
    """A document or design file that cannot be read; ``loc`` names the offending part."""

    def __init__(self, msg: str, loc: tuple[str | int, ...] = (), type_: str = "value_error"):
        super().__init__(msg)
        self.msg = msg
        self.loc = loc
        self.type = type_


def upgrade_step(
    from_version: int,
) -> Callable[[Callable[[Document], Document]], Callable[[Document], Document]]:
    """Register the step that turns a ``from_version`` document into ``from_version + 1``."""

    def register(fn: Callable[[Document], Document]) -> Callable[[Document], Document]:
        if from_version in UPGRADES:
            raise RuntimeError(f"two upgrade steps from schema version {from_version}")
        UPGRADES[from_version] = fn
        return fn

    return register


@upgrade_step(0)
def _v0_to_v1(doc: Document) -> Document:
    tracked = doc.get("tracked")
    if tracked is None:
        moved = {k: doc.pop(k) for k in _TRACKED_KEYS if k in doc}
        if moved:
            doc["tracked"] = moved
    doc["schema_version"] = 1
    return doc


@upgrade_step(1)
def _v1_to_v2(doc: Document) -> Document:
    doc.setdefault("forked_from", None)
    doc["schema_version"] = 2
    return doc


@upgrade_step(2)
def _v2_to_v3(doc: Document) -> Document:
    family = doc.setdefault("family", "tracked")
    if family in ROLLING_FAMILIES:
        doc.pop("tracked", None)
    elif family == "tracked":
        doc.pop("rolling", None)
    doc["schema_version"] = 3
    return doc


def schema_version_of(document: Document) -> int:
    version = document.get("schema_version", 0)
    if isinstance(version, bool) or not isinstance(version, int) or version < 0:
        raise DocumentError(
            f"schema_version must be a whole number >= 0, got {version!r}",
            ("schema_version",),
            "schema_version",
        )
    return version


def upgrade(document: Document) -> Document:
    """The document brought to ``SCHEMA_VERSION`` (a new dict; the argument is not changed)."""
    if not isinstance(document, dict):
        raise DocumentError("a design document must be a JSON object", (), "type_error")
    version = schema_version_of(document)
    if version > SCHEMA_VERSION:
        raise DocumentError(
            f"the design has schema version {version}, newer than this studio's "
            f"{SCHEMA_VERSION}: update the studio to read it",
            ("schema_version",),
            "schema_version",
        )
    doc = copy.deepcopy(document)
    while version < SCHEMA_VERSION:
        doc = UPGRADES[version](doc)
        version = schema_version_of(doc)
    return doc


def load_design(document: Document) -> Design:
    """A :class:`Design` from a document of any known schema version (``ValidationError``
    if the content is invalid). A current document is validated as it is: validation does
    not change its input, and the copy ``upgrade`` makes cost more than the validation."""
    if isinstance(document, dict) and document.get("schema_version") == SCHEMA_VERSION:
        return Design.model_validate(document)
    return Design.model_validate(upgrade(document))


def dump_design(design: Design) -> str:
    """The stored form: compact JSON; floats keep their exact value (shortest repr)."""
    return design.model_dump_json()


# -- design files --------------------------------------------------------------------------


def export_file(design: Design, *, exported: datetime | None = None) -> Document:
    return {
        "format": FILE_FORMAT,
        "format_version": FILE_FORMAT_VERSION,
        "schema_version": design.schema_version,
        "app_version": __version__,
        "exported": (exported or datetime.now(UTC)).isoformat().replace("+00:00", "Z"),
        "design": design.model_dump(mode="json"),
    }


def _depth(value: Any, limit: int) -> int:
    stack = [(value, 1)]
    deepest = 0
    while stack:
        item, depth = stack.pop()
        deepest = max(deepest, depth)
        if deepest > limit:
            return deepest
        if isinstance(item, dict):
            stack.extend((v, depth + 1) for v in item.values())
        elif isinstance(item, list):
            stack.extend((v, depth + 1) for v in item)
    return deepest


def parse_json(raw: bytes | str, *, max_bytes: int) -> Any:
    """JSON text → value, bounded in size and nesting; ``DocumentError`` says what is wrong."""
    size = len(raw.encode() if isinstance(raw, str) else raw)
    if size > max_bytes:
        raise DocumentError(
            f"the design file is {size} bytes; at most {max_bytes} are accepted", (), "too_large"
        )
    if size == 0:
        raise DocumentError("the design file is empty", (), "json_invalid")
    # Editors on Windows save UTF-8 with a byte-order mark; a file the user saved must load.
    if isinstance(raw, str):
        raw = raw.removeprefix("\ufeff")
    else:
        raw = bytes(raw).removeprefix(b"\xef\xbb\xbf")
    try:
        # Strict: no lone surrogates (a name that cannot be stored or sent back), no bytes
        # that are not UTF-8, no nesting past its limit (NaN: refused by the models' fields).
        value = jsontext.loads(raw)
    except jsontext.JSONTextError as exc:
        if exc.kind == "too_deep":
            raise DocumentError("the JSON is nested too deeply", (), "too_deep") from None
        if exc.msg == "not UTF-8 text":
            raise DocumentError("the design file is not UTF-8 text", (), "json_invalid") from None
        raise DocumentError(
            f"not valid JSON: {exc.msg} (line {exc.line}, column {exc.column})", (), "json_invalid"
        ) from None
    if _depth(value, MAX_DEPTH) > MAX_DEPTH:
        raise DocumentError(f"the JSON is nested deeper than {MAX_DEPTH} levels", (), "too_deep")
    return value


def read_design_file(value: Any, *, bare_ok: bool = False) -> Design:
    """The design in a design file (parsed JSON), upgraded and validated.

    ``bare_ok``: also accept a bare design document (what ``GET /api/designs/{id}`` returns);
    the command line does, the import endpoint wants the file with its format marker.
    Raises :class:`DocumentError`, or ``pydantic.ValidationError`` for invalid content (its
    locations are relative to the document; the file's ``design`` key is not included).
    """
    if not isinstance(value, dict):
        raise DocumentError("a design file must be a JSON object", (), "type_error")
    if "format" not in value:
        if bare_ok and "format_version" not in value and "design" not in value:
            return load_design(value)
        raise DocumentError(
            f"not a design file: 'format' must be {FILE_FORMAT!r}", ("format",), "format"
        )
    if value["format"] != FILE_FORMAT:
        raise DocumentError(
            f"not a design file: format is {value['format']!r}, expected {FILE_FORMAT!r}",
            ("format",),
            "format",
        )
    version = value.get("format_version")
    if isinstance(version, bool) or not isinstance(version, int) or version < 1:
        raise DocumentError(
            "format_version must be a whole number >= 1", ("format_version",), "format"
        )
    if version > FILE_FORMAT_VERSION:
        raise DocumentError(
            f"design file format version {version} is newer than this studio's "
            f"{FILE_FORMAT_VERSION}: update the studio to read it",
            ("format_version",),
            "format",
        )
    document = value.get("design")
    if not isinstance(document, dict):
        raise DocumentError("the design file has no 'design' object", ("design",), "missing")
    if "schema_version" in value and "schema_version" not in document:
        document = {**document, "schema_version": value["schema_version"]}
    try:
        return load_design(document)
    except DocumentError as exc:
        raise DocumentError(exc.msg, ("design", *exc.loc), exc.type) from None


__all__ = [
    "FILE_FORMAT",
    "FILE_FORMAT_VERSION",
    "UPGRADES",
    "DocumentError",
    "ValidationError",
    "dump_design",
    "export_file",
    "load_design",
    "parse_json",
    "read_design_file",
    "upgrade",
    "upgrade_step",
]
