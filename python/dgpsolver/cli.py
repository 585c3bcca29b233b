"""Command line: `dgpsolver SUBCOMMAND ...`.

Each feature's cli.py registers its subcommand's parser and a handler returning the exit code
(dgpsolver.errors); bad input of any kind ends with one line `dgpsolver: error: <message>` on
stderr and exit code 2. Ctrl-C ends with `dgpsolver: interrupted` and exit code 130, SIGTERM
with `dgpsolver: terminated` and 143 (SIGHUP: 129), after whatever was being written is
removed; a closed output pipe (`dgpsolver solve X | head -1`) ends quietly with 141. A
program started with standard output closed (`>&-`) runs to the end, writes its files and
then says in one line that it could not print its results, exit code 2, as when standard
output cannot be written (`> /dev/full`); with standard error closed, the error lines go to
standard output.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import signal
import sys
import threading
import warnings
from collections.abc import Iterator, Sequence
from types import FrameType
from typing import Any, Callable, TextIO, cast

import numpy as np

from ._core import __version__
from .dgp.cli import add_solve_command
from .engine import abandoned, raise_unless_held
from .errors import (
    EXIT_BAD_INPUT,
    EXIT_BROKEN_PIPE,
    EXIT_INCOMPLETE,
    EXIT_INTERNAL,
    EXIT_OK,
    PROG,
    Terminated,
    UsageError,
)
from .examples.cli import add_examples_command
from .igp.cli import add_igp_command
from .map.cli import add_map_command
from .motion.cli import add_track_command
from .search.cli import add_search_parser
from .study.cli import add_study
from .taut.cli import add_taut_command


class _Parser(argparse.ArgumentParser):
    # argparse prints the usage and exits; a usage error is bad input like any other.
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(message)


# Each entry adds one subcommand to the parser.
SUBCOMMANDS: list[Callable[[argparse._SubParsersAction[Any]], None]] = [
    add_taut_command,
    add_solve_command,
    add_igp_command,
    add_study,
    add_search_parser,
    add_map_command,
    add_track_command,
    add_examples_command,
]

# The signals that end a run cleanly; SIGINT is Ctrl-C (KeyboardInterrupt), the others Terminated.
_SIGNALS = [s for s in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, s)]


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="Geometrico-static equilibria of under-constrained cable robots.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 1 internal error, 2 bad input, 3 incomplete
    result, 130 / 143 interrupted / terminated, 141 output pipe closed). As the program
    (argv None), it ends the process itself when an abandoned engine call still runs."""
    out, err = _Stream(sys.stdout, "standard output"), _Stream(sys.stderr, "standard error")
    saved = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = cast(TextIO, out), cast(TextIO, err)
    try:
        try:
            code = _main(argv)
        except SystemExit as exc:  # argparse's --help and --version
            if out.lost and exc.code in (0, None):
                raise SystemExit(_output_lost()) from None
            raise
        if out.lost and code in (EXIT_OK, EXIT_INCOMPLETE):
            code = _output_lost()
    finally:
        sys.stdout, sys.stderr = saved
    if out.failed:
        _silence_stdout()
    if argv is None:
        # The work is done and written: a signal from now on ends nothing half-done, and
        # Python's finalisation would give it back its default action (the process killed
        # by it, with no line and exit code -2 or -15), so it is ignored.
        for name in ("SIGINT", "SIGTERM"):
            if hasattr(signal, name):
                signal.signal(getattr(signal, name), signal.SIG_IGN)
    if argv is None and abandoned():
        for stream in (sys.stdout, sys.stderr):
            try:
                if stream is not None:
                    stream.flush()
            except (OSError, ValueError):
                pass
        os._exit(code)
    return code


def _output_lost() -> int:
    _error_line(
        "error: standard output is closed: the results could not be printed (the files the command writes are written)"
    )
    return EXIT_BAD_INPUT


class _Stream:
    """sys.stdout or sys.stderr while main runs. A stream the program was started without
    (None: `>&-`) takes the writes and drops them, noting that output was lost; a write error
    other than a closed pipe (a full disk, `> /dev/full`) is an OSError naming the stream."""

    def __init__(self, stream: TextIO | None, name: str):
        self.stream = stream
        self.name = name
        self.lost = False  # text was written while the stream is closed
        self.failed = False  # a write or flush raised

    @property
    def closed_at_start(self) -> bool:
        return self.stream is None

    def write(self, text: str) -> int:
        if self.stream is None:
            self.lost = self.lost or bool(text)
            return len(text)
        return int(self._call(self.stream.write, text))

    def flush(self) -> None:
        if self.stream is not None:
            self._call(self.stream.flush)

    def isatty(self) -> bool:
        return self.stream is not None and self.stream.isatty()

    def fileno(self) -> int:
        if self.stream is None:
            raise io.UnsupportedOperation(f"{self.name} is closed")
        return self.stream.fileno()

    def _call(self, method: Callable[..., Any], *args: Any) -> Any:
        try:
            return method(*args)
        except BrokenPipeError:  # the reader went away: cli reports it as such
            self.failed = True
            raise
        except OSError as exc:
            self.failed = True
            raise OSError(exc.errno, f"cannot write: {exc.strerror or exc}", self.name) from None

    def __getattr__(self, name: str) -> Any:  # encoding, buffer, ... of the stream itself
        if self.stream is None:
            raise AttributeError(f"{self.name} is closed")
        return getattr(self.stream, name)


def _main(argv: Sequence[str] | None) -> int:
    # Numerical warnings are no message for the user: what matters is reported by the
    # results (INCOMPLETE) or as an error line.
    with _signals_handled(), warnings.catch_warnings(), np.errstate(all="ignore"):
        warnings.simplefilter("ignore", RuntimeWarning)
        try:
            args = build_parser().parse_args(argv)
            code = int(args.handler(args))
            sys.stdout.flush()  # a closed pipe shows here, not at exit
            return code
        except KeyboardInterrupt as exc:
            signum = exc.signum if isinstance(exc, Terminated) else signal.SIGINT
            word = "interrupted" if signum == signal.SIGINT else "terminated"
            note = f": {exc.args[0]}" if exc.args else ""
            _error_line(f"{word}{note}")
            return 128 + int(signum)
        except BrokenPipeError:
            _silence_stdout()
            return EXIT_BROKEN_PIPE
        except (UsageError, ValueError) as exc:
            _error_line(f"error: {exc}")
            return EXIT_BAD_INPUT
        except OSError as exc:
            # e.g. an output folder that cannot be written
            where = f"{exc.filename}: " if exc.filename else ""
            _error_line(f"error: {where}{exc.strerror or exc}")
            return EXIT_BAD_INPUT
        except RecursionError:
            _error_line("error: the input is nested too deeply")
            return EXIT_BAD_INPUT
        except RuntimeError as exc:
            _error_line(f"internal error: {exc}")
            return EXIT_INTERNAL
        except Exception as exc:  # still one line, never a traceback
            if os.environ.get("DGPSOLVER_TRACEBACK"):
                raise
            _error_line(f"internal error: {type(exc).__name__}: {exc}")
            return EXIT_INTERNAL


@contextlib.contextmanager
def _signals_handled() -> Iterator[None]:
    """SIGINT raises KeyboardInterrupt, SIGTERM and SIGHUP Terminated, while main runs (the
    previous handlers are restored after). Once one has arrived the others are ignored, so
    that the clean-up it starts is not cut short."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    numbers = [getattr(signal, name) for name in _SIGNALS]
    previous = {s: signal.getsignal(s) for s in numbers}

    def handler(signum: int, frame: FrameType | None) -> None:
        for s in numbers:
            signal.signal(s, signal.SIG_IGN)
        raise_unless_held(KeyboardInterrupt() if signum == signal.SIGINT else Terminated(signum))

    for s in numbers:
        signal.signal(s, handler)
    try:
        yield
    finally:
        for s, h in previous.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)


def _silence_stdout() -> None:
    # Whatever is still buffered for the closed pipe goes nowhere, so that the interpreter's
    # final flush does not complain.
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):
        pass


def _error_line(message: str) -> None:
    # One line, whatever the message holds, so scripts can read it.
    line = " ".join(message.splitlines())
    if len(line) > 2000:  # whatever a message quotes, the line stays readable
        line = line[:1000] + " ... " + line[-500:]
    # with standard error closed, on standard output
    stream = sys.stdout if sys.stderr is None or getattr(sys.stderr, "closed_at_start", False) else sys.stderr
    try:
        print(f"{PROG}: {line}", file=stream, flush=True)
    except (OSError, ValueError):
        pass


if __name__ == "__main__":
    sys.exit(main())
