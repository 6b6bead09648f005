"""The command registry: a command is one function with its arguments in a decorator.

::

    @command("envelope", "the design's reachable pipe diameters", DESIGN, OUTPUT, FORMAT,
             arg("--steps", type=int, default=50, help="..."))
    def envelope(args: argparse.Namespace) -> None:
        design = read_design(args.design)
        ...
        write_result(result_dict, args, tables.envelope_table)  # JSON or --format csv

Raise :class:`CliError` for anything the user can fix: ``python -m app`` prints it as one
line on stderr and exits with 1 (usage errors: argparse, exit 2).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any


class CliError(Exception):
    """A failure the user can act on; its message is printed as one line."""


@dataclass(frozen=True)
class Arg:
    flags: tuple[str, ...]
    options: dict[str, Any] = field(default_factory=dict)

    def add_to(self, parser: argparse.ArgumentParser) -> None:
        parser.add_argument(*self.flags, **self.options)


def arg(*flags: str, **options: Any) -> Arg:
    return Arg(flags, options)


Run = Callable[[argparse.Namespace], int | None]


@dataclass(frozen=True)
class Command:
    name: str
    help: str
    run: Run
    args: tuple[Arg, ...]
    description: str = ""


COMMANDS: dict[str, Command] = {}


def command(name: str, help: str, *args: Arg) -> Callable[[Run], Run]:
    """Register ``fn`` as ``python -m app NAME``; its docstring is the command's description."""

    def register(fn: Run) -> Run:
        if name in COMMANDS or name == "serve":
            raise RuntimeError(f"command {name!r} registered twice")
        COMMANDS[name] = Command(name, help, fn, args, (fn.__doc__ or "").strip())
        return fn

    return register
