"""The exit codes of the `dgpsolver` command, and the error of a bad command line.

Every module may import this one: it imports nothing. A feature's cli.py returns these
codes; the top-level cli.py turns exceptions into them.
"""

PROG = "dgpsolver"          # the first word of every message line on stderr

EXIT_OK = 0
EXIT_INTERNAL = 1           # an internal error of the engine (RuntimeError)
EXIT_BAD_INPUT = 2          # bad input of any kind: one line `dgpsolver: error: <message>`
EXIT_INCOMPLETE = 3         # a result short of the expected solutions (or a search not confirmed)
EXIT_INTERRUPTED = 130      # a study stopped by Ctrl-C; its completed samples are kept


class UsageError(Exception):
    """Bad input found by the CLI itself (not by the robot file or the engine)."""
