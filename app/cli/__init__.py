"""``python -m app COMMAND``: the studio's analyses without the browser.

``app.__main__`` builds the parser: ``serve`` (the default) and every command registered in
:mod:`app.cli.commands` with :func:`app.cli.registry.command`. Adding a command is one
function there. Each reads a design (file, ``-``, or preset name) and writes JSON or CSV to
a file or stdout (:mod:`app.cli.files`); long runs show progress on stderr
(:mod:`app.cli.progress`); errors are one line on stderr and exit code 1, usage errors 2.
"""

from __future__ import annotations

import argparse
import sys

from app.cli import commands as _commands  # noqa: F401 - registers the commands
from app.cli import fit_commands as _fit_commands  # noqa: F401
from app.cli import rolling_commands as _rolling_commands  # noqa: F401
from app.cli import validation_commands as _validation_commands  # noqa: F401
from app.cli.registry import COMMANDS, CliError, Command, arg, command


def add_commands(sub: argparse._SubParsersAction) -> None:
    for cmd in COMMANDS.values():
        parser = sub.add_parser(cmd.name, help=cmd.help, description=cmd.description or cmd.help)
        for a in cmd.args:
            a.add_to(parser)
        parser.set_defaults(run=cmd.run)


def run(args: argparse.Namespace) -> int:
    """Run the parsed command; its errors become one line on stderr and exit code 1."""
    try:
        return args.run(args) or 0
    except CliError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `python -m app simulate x | head`
        return 1
    except Exception as exc:  # noqa: BLE001 - one line, not a traceback
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1


__all__ = ["COMMANDS", "CliError", "Command", "add_commands", "arg", "command", "run"]
