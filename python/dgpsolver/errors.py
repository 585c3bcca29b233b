"""The exit codes of the `dgpsolver` command, the errors of a bad command line and of a
signal, and what the program does from its first instant (`at_program_start`).

Every module may import this one: it imports nothing of the package. A feature's cli.py
returns these codes; the top-level cli.py turns exceptions into them.
"""

import os
import signal
import sys

PROG = "dgpsolver"  # the first word of every message line on stderr

EXIT_OK = 0
EXIT_INTERNAL = 1  # an internal error of the engine (RuntimeError)
EXIT_BAD_INPUT = 2  # bad input of any kind: one line `dgpsolver: error: <message>`
EXIT_INCOMPLETE = 3  # a result short of the expected solutions (or a search not confirmed)
EXIT_INTERRUPTED = 130  # Ctrl-C (SIGINT): one line `dgpsolver: interrupted`, nothing half-written
EXIT_BROKEN_PIPE = 141  # the reader of the output went away (`dgpsolver ... | head -1`): quietly
EXIT_TERMINATED = 143  # SIGTERM (`timeout`, batch schedulers): one line `dgpsolver: terminated`


class UsageError(Exception):
    """Bad input found by the CLI itself (not by the robot file or the engine)."""


class Terminated(KeyboardInterrupt):
    """A termination signal (SIGTERM, SIGHUP), raised by the handler that cli.main installs.

    A KeyboardInterrupt, so that whatever cleans up after Ctrl-C (an output folder being
    written, a study flushing its samples) does the same for it; `signum` gives the exit
    code 128 + signum.
    """

    def __init__(self, signum: int, *args: object):
        super().__init__(*args)
        self.signum = signum


# Until cli.main installs its handlers (the imports before it take a second or more on a
# busy machine), a signal ends the program at once: nothing is being written yet.
_START_SIGNALS = {"SIGINT": "interrupted", "SIGTERM": "terminated", "SIGHUP": "terminated"}


def _is_the_program() -> bool:
    """Whether this process is the `dgpsolver` command (its console script, or
    `python -m dgpsolver` while the package is imported), not a program importing the package."""
    argv = sys.argv
    if not argv:
        return False
    if os.path.basename(argv[0]) in (PROG, f"{PROG}.exe"):
        return True
    if argv[0] != "-m":
        return False
    # `python -m NAME` imports NAME's package with argv[0] "-m"; orig_argv (3.10+) says which NAME
    orig: list[str] = list(getattr(sys, "orig_argv", []))
    if len(orig) < len(argv) + 1:
        return True
    module = str(orig[len(orig) - len(argv)])
    return module == PROG or (module.startswith("-") and module.endswith("m" + PROG))


def _end_at_start(signum: int, frame: object) -> None:
    for name in _START_SIGNALS:
        signal.signal(getattr(signal, name), signal.SIG_IGN)  # a second signal does not cut the line short
    word = "interrupted" if signum == signal.SIGINT else "terminated"
    try:
        os.write(2, f"{PROG}: {word}\n".encode())
    except OSError:
        pass
    os._exit(128 + signum)


def at_program_start() -> None:
    """Run first by the package's __init__; does something only in the `dgpsolver` program.
    A signal before cli.main's handlers ends the program with the usual line and exit code
    (Python's default would print a traceback for SIGINT and die silently for SIGTERM), and a
    standard stream the program was started without (`<&-`, `>&-`) gets /dev/null as its
    file descriptor, so that no file the program opens takes its number (whatever then
    writes to fd 1 or 2 would write into that file); sys.stdin, sys.stdout or sys.stderr
    stays None, which cli.main reports."""
    if not _is_the_program():
        return
    for name in _START_SIGNALS:
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), _end_at_start)
    for fd in (0, 1, 2):
        try:
            os.fstat(fd)
        except OSError:
            try:
                os.open(os.devnull, os.O_RDONLY if fd == 0 else os.O_WRONLY)  # the lowest free number: fd
            except OSError:
                pass
