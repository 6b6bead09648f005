"""What every command reads and writes: a design (file, ``-`` for stdin, or a preset name)
and a result (JSON or CSV, to a file or stdout)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from app.cli.registry import CliError, arg

if TYPE_CHECKING:
    from app.core.tables import Table

MAX_DESIGN_BYTES = 16 * 1024 * 1024

DESIGN = arg(
    "design",
    metavar="DESIGN",
    help="a design file (from export, or a design's JSON from the API), '-' for stdin, "
    "or a preset name (see `python -m app presets`)",
)
OUTPUT = arg("-o", "--output", metavar="FILE", help="write here instead of stdout")
FORMAT = arg(
    "--format",
    choices=("json", "csv"),
    default=None,
    help="output format (default: from the output file's suffix, else json)",
)
PROGRESS = arg(
    "--progress",
    action=argparse.BooleanOptionalAction,
    default=None,
    help="show a progress bar on stderr (default: when stderr is a terminal)",
)


def validation_message(exc: ValidationError) -> str:
    parts = []
    for err in exc.errors()[:3]:
        where = ".".join(str(p) for p in err.get("loc", ())) or "design"
        parts.append(f"{where}: {str(err.get('msg', 'invalid')).removeprefix('Value error, ')}")
    more = len(exc.errors()) - 3
    return "; ".join(parts) + (f" (and {more} more)" if more > 0 else "")


def read_design(source: str):  # -> Design (imported lazily: keeps `--help` fast)
    from app.core.designs import FAMILIES, new_design, presets_of
    from app.core.documents import DocumentError, parse_json, read_design_file

    families = {name: fam for fam in FAMILIES for name in presets_of(fam)}

    if source == "-":
        raw = sys.stdin.buffer.read(MAX_DESIGN_BYTES + 1)
        label = "stdin"
    else:
        path = Path(source)
        if not path.exists():
            if source in families:
                return new_design(families[source], source, name=source)
            raise CliError(
                f"{source}: no such file, nor a preset (presets: {', '.join(sorted(families))})"
            )
        if path.is_dir():
            raise CliError(f"{source}: is a directory, not a design file")
        try:
            with path.open("rb") as f:
                raw = f.read(MAX_DESIGN_BYTES + 1)
        except OSError as exc:
            raise CliError(f"{source}: {exc.strerror or exc}") from None
        label = source
    try:
        return read_design_file(parse_json(raw, max_bytes=MAX_DESIGN_BYTES), bare_ok=True)
    except DocumentError as exc:
        where = ".".join(str(p) for p in exc.loc)
        raise CliError(f"{label}: {where + ': ' if where else ''}{exc.msg}") from None
    except ValidationError as exc:
        raise CliError(f"{label}: invalid design: {validation_message(exc)}") from None


def tracked_of(design, command: str, what: str):
    """The design's tracked part; a ``CliError`` when the design is of a rolling family."""
    if design.family != "tracked":
        raise CliError(f"{command}: the {design.family} family has no {what}")
    return design.tracked


def output_format(args: argparse.Namespace) -> str:
    if getattr(args, "format", None):
        return args.format
    output = getattr(args, "output", None)
    return "csv" if output and output.lower().endswith(".csv") else "json"


def dump_json(value: Any, *, indent: int | None = None) -> str:
    return json.dumps(value, indent=indent, ensure_ascii=False, allow_nan=False) + "\n"


def write_result(
    result: Mapping[str, Any],
    args: argparse.Namespace,
    table: Callable[[Mapping[str, Any]], Table],
) -> None:
    """``result`` as JSON, or with ``--format csv`` (or a ``.csv`` output) its ``table`` (one of
    ``app.core.tables``, the CSV of ``?format=csv``), to ``--output`` or stdout."""
    text = table(result).csv() if output_format(args) == "csv" else dump_json(result)
    write_text(text, args.output)


def write_text(text: str, output: str | None) -> None:
    """To stdout, or to ``output`` atomically (a failed run leaves no half-written file)."""
    write_bytes(text.encode("utf-8"), output)


def write_bytes(data: bytes, output: str | None) -> None:
    """To stdout, or to ``output`` atomically: written to a temporary file beside it, then
    renamed, so a failed run leaves the previous file (or none), never half of one."""
    if not output or output == "-":
        sys.stdout.flush()
        sys.stdout.buffer.write(data)
        sys.stdout.buffer.flush()
        return
    path = Path(output)
    if path.is_dir():
        raise CliError(f"{output}: is a directory")
    try:
        fd, tmp = tempfile.mkstemp(
            dir=path.parent if str(path.parent) else ".", prefix=f".{path.name}."
        )
    except OSError as exc:
        raise CliError(f"{output}: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise CliError(f"{output}: {exc.strerror or exc}") from None


def warn(message: str) -> None:
    print(f"warning: {message}", file=sys.stderr)
