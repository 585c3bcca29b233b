"""Command line: `dgpsolver SUBCOMMAND ...`.

Each feature's cli.py registers its subcommand's parser and a handler returning the exit code
(dgpsolver.errors); bad input of any kind ends with one line `dgpsolver: error: <message>` on
stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any, Callable, Optional, Sequence

from ._core import __version__
from .dgp.cli import add_solve_command
from .errors import EXIT_BAD_INPUT, EXIT_INCOMPLETE, EXIT_INTERNAL, EXIT_OK, PROG, UsageError  # noqa: F401
from .igp.cli import add_igp_command
from .search.cli import add_search_parser
from .study.cli import add_study
from .taut.cli import add_taut_command


class _Parser(argparse.ArgumentParser):
    # argparse prints the usage and exits; a usage error is bad input like any other.
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(message)


# Each entry adds one subcommand to the parser.
SUBCOMMANDS: list[Callable[["argparse._SubParsersAction[Any]"], None]] = [
    add_taut_command, add_solve_command, add_igp_command, add_study, add_search_parser]


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="Geometrico-static equilibria of under-constrained cable robots.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 1 internal error, 2 bad input, 3 incomplete result)."""
    try:
        args = build_parser().parse_args(argv)
        return int(args.handler(args))
    except (UsageError, ValueError) as exc:
        _error_line(f"error: {exc}")
        return EXIT_BAD_INPUT
    except OSError as exc:
        # e.g. an output folder that cannot be written
        _error_line(f"error: {exc.filename or ''}: {exc.strerror or exc}")
        return EXIT_BAD_INPUT
    except RuntimeError as exc:
        _error_line(f"internal error: {exc}")
        return EXIT_INTERNAL


def _error_line(message: str) -> None:
    # One line, whatever the message holds, so scripts can read it.
    print(f"{PROG}: " + " ".join(message.splitlines()), file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
