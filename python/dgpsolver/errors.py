"""The exit codes of the `dgpsolver` command, and the errors of a bad command line and of a
signal.

Every module may import this one: it imports nothing. A feature's cli.py returns these
codes; the top-level cli.py turns exceptions into them.
"""

PROG = "dgpsolver"          # the first word of every message line on stderr

EXIT_OK = 0
EXIT_INTERNAL = 1           # an internal error of the engine (RuntimeError)
EXIT_BAD_INPUT = 2          # bad input of any kind: one line `dgpsolver: error: <message>`
EXIT_INCOMPLETE = 3         # a result short of the expected solutions (or a search not confirmed)
EXIT_INTERRUPTED = 130      # Ctrl-C (SIGINT): one line `dgpsolver: interrupted`, nothing half-written
EXIT_BROKEN_PIPE = 141      # the reader of the output went away (`dgpsolver ... | head -1`): quietly
EXIT_TERMINATED = 143       # SIGTERM (`timeout`, batch schedulers): one line `dgpsolver: terminated`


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
