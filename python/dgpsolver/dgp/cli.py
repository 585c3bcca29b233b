"""`dgpsolver solve CONFIG`: every equilibrium over all groups of taut cables (DGP-Solver)."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, Optional, TextIO

from ..errors import EXIT_INCOMPLETE, EXIT_OK, PROG, UsageError
from ..io.config import read_config
from ..io.output import check_output_folder, dumps, result_document, write_results
from ..taut import METHODS
from .solver import solve
from .tables import configuration_table, size_table


def add_solve_command(sub: "argparse._SubParsersAction[Any]") -> None:
    p = sub.add_parser(
        "solve", help="every equilibrium, over all groups of taut cables (DGP-Solver)",
        description="Every equilibrium of the robot over all groups of taut cables (thesis section 5.1):"
                    " a table of the admissible configurations with nonnegative tensions, counts per"
                    " group size and, with -o, DGP-Solver's output folder.")
    p.add_argument("config", metavar="CONFIG",
                   help="RobotConfig.txt (DGP-Solver's format), or the same data as .json or .toml")
    p.add_argument("-o", "--output", metavar="DIR",
                   help="write the output folder DIR (must not exist): Summary, result.json, one folder per group")
    p.add_argument("--groups", help="sizes of the groups of taut cables, comma separated, e.g. 2,3"
                                    " (default: the file's Cable Groups, else all)")
    p.add_argument("--method", choices=METHODS, help="default: the file's Method Type, else parameter-then-general")
    p.add_argument("--threads", type=int, help="worker threads (default: the file's NCPUs, else all cores)")
    p.add_argument("--seed", type=int, help="seed of the random choices (default: the file's RandomSeed, else 1)")
    p.add_argument("--json", action="store_true", help="print the result.json document instead of the tables")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--plot", action="store_true",
                   help="draw the configurations with nonnegative tensions as PNG files in DIR/plots (needs -o)")
    p.set_defaults(handler=_run_solve)


def _parse_sizes(text: str) -> list[int]:
    sizes = []
    for part in text.split(","):
        try:
            sizes.append(int(part.strip()))
        except ValueError:
            raise UsageError(f"--groups: '{part.strip()}' is not a group size (use e.g. --groups 2,3)") from None
    return sizes


class _ProgressBar:
    """Progress over the groups on stderr: a bar redrawn in place on a terminal, otherwise a
    line now and then once the run has lasted a while (so logs of short runs stay clean)."""

    WIDTH = 30
    QUIET_SECONDS = 10.0

    def __init__(self, stream: TextIO):
        self.stream = stream
        self.tty = stream.isatty()
        self.start = time.monotonic()
        self.last_line = 0.0
        self.shown = False

    def __call__(self, done: int, total: int, current: Optional[str]) -> None:
        elapsed = time.monotonic() - self.start
        if self.tty:
            filled = self.WIDTH * done // max(total, 1)
            bar = "#" * filled + "." * (self.WIDTH - filled)
            doing = f" {current}" if current else ""
            self.stream.write(f"\r[{bar}] {done}/{total} groups{doing} {elapsed:.0f} s\033[K")
            if current is None:
                self.stream.write("\r\033[K")
            self.stream.flush()
        elif elapsed >= self.QUIET_SECONDS and (current is None or elapsed - self.last_line >= self.QUIET_SECONDS):
            doing = f", solving {current}" if current else ""
            print(f"{PROG}: {done}/{total} groups done{doing}, {elapsed:.0f} s", file=self.stream, flush=True)
            self.last_line = elapsed


def _warn(message: str) -> None:
    print(f"{PROG}: " + " ".join(message.splitlines()), file=sys.stderr)


def _run_solve(args: argparse.Namespace) -> int:
    cfg = read_config(args.config)
    for warning in cfg.warnings:
        _warn(warning)
    if args.plot and not args.output:
        raise UsageError("--plot needs an output folder: add -o DIR")
    if args.output:
        check_output_folder(args.output)
    sizes = _parse_sizes(args.groups) if args.groups is not None else cfg.sizes
    seed = args.seed if args.seed is not None else (cfg.seed if cfg.seed is not None else 1)
    result = solve(
        cfg.robot, sizes=sizes, method=args.method or cfg.method,
        threads=args.threads if args.threads is not None else cfg.threads, seed=seed,
        progress=None if args.quiet else _ProgressBar(sys.stderr), nsolmiss=cfg.nsolmiss, tracker=cfg.tracker,
    )
    if args.output:
        write_results(result, args.output, source=args.config, plots=args.plot)
    short = [f"{g.name} ({g.found} of {g.expected})" for g in result.incomplete]
    warning = f"INCOMPLETE: {len(short)} group(s) short of the expected solutions: {', '.join(short)}" if short else ""
    if args.json:
        print(dumps(result_document(result, args.config)))
        if warning:
            _warn(f"warning: {warning}")
    else:
        lines = configuration_table(result) + [""] + size_table(result)
        if args.output:
            lines += ["", f"results written to {args.output}"]
        if warning:
            lines += ["", warning]
        print("\n".join(lines))
    return EXIT_OK if result.complete else EXIT_INCOMPLETE
