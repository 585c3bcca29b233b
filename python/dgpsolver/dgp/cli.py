"""`dgpsolver solve CONFIG`: every equilibrium over all groups of taut cables (DGP-Solver)."""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, TextIO

from ..arguments import add_shared
from ..engine import integer, threads_note
from ..errors import EXIT_INCOMPLETE, EXIT_OK, PROG, UsageError
from ..io.config import read_config
from ..io.output import (
    check_output_folder,
    dumps,
    incomplete_text,
    result_document,
    unsolved_text,
    verdict_text,
    write_results,
)
from ..taut import METHODS
from .result import DgpResult
from .solver import solve
from .tables import configuration_table, size_table, verdict_lines


def add_solve_command(sub: argparse._SubParsersAction[Any]) -> None:
    p = sub.add_parser(
        "solve",
        help="every equilibrium, over all groups of taut cables (DGP-Solver)",
        description="Every equilibrium of the robot over all groups of taut cables (thesis section 5.1):"
        " a table of the admissible configurations with nonnegative tensions, counts per"
        " group size and, with -o, DGP-Solver's output folder.",
    )
    p.add_argument(
        "config",
        metavar="CONFIG",
        help="RobotConfig.txt (DGP-Solver's format), or the same data as .json or .toml;"
        " - reads standard input (any of the three forms)",
    )
    add_shared(
        p, "--output", "write the output folder DIR (must not exist): Summary, result.json, one folder per group"
    )
    p.add_argument(
        "--groups",
        help="sizes of the groups of taut cables, comma separated, e.g. 2,3"
        " (default: the file's Cable Groups, else all)",
    )
    p.add_argument("--method", choices=METHODS, help="default: the file's Method Type, else parameter-then-general")
    add_shared(p, "--threads", "worker threads (default: the file's NCPUs, else all cores; at most the cores)")
    add_shared(p, "--seed", "seed of the random choices (default: the file's RandomSeed, else 1)", default=None)
    add_shared(
        p,
        "--time-limit",
        "stop after SECONDS: the groups not solved by then are reported INCOMPLETE (exit 3)",
        metavar="SECONDS",
    )
    add_shared(p, "--json", "print the result.json document instead of the tables")
    add_shared(p, "--quiet", "no progress bar")
    add_shared(p, "--plot", "draw the configurations with nonnegative tensions as PNG files in DIR/plots (needs -o)")
    p.add_argument(
        "--html",
        action="store_true",
        help="an interactive 3-D view of those configurations, one self-contained file DIR/view.html (needs -o)",
    )
    add_shared(
        p,
        "--require-proof",
        "exit 3 unless every group is proven complete (every solution certified, as many as the"
        " generic count); the groups that are not are named on stderr",
    )
    p.set_defaults(handler=_run_solve)


def _parse_sizes(text: str) -> list[int]:
    sizes = []
    for part in text.split(","):
        try:
            size = integer(part)
        except ValueError:
            size = 0
        if size < 1:
            raise UsageError(f"--groups: '{part.strip()[:40]}' is not a group size (use e.g. --groups 2,3)")
        sizes.append(size)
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

    def __call__(self, done: int, total: int, current: str | None) -> None:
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
    if args.output is not None and not args.output:
        raise UsageError("-o: the output folder's name is empty")
    if args.plot and args.output is None:
        raise UsageError("--plot needs an output folder: add -o DIR")
    if args.html and args.output is None:
        raise UsageError("--html needs an output folder: add -o DIR")
    if args.time_limit is not None and args.time_limit <= 0:
        raise UsageError(f"--time-limit: {args.time_limit:g} seconds, it must be positive")
    cfg = read_config(args.config)
    for warning in cfg.warnings:
        _warn(warning)
    if args.output is not None:
        check_output_folder(args.output)
    sizes = _parse_sizes(args.groups) if args.groups is not None else cfg.sizes
    seed = args.seed if args.seed is not None else (cfg.seed if cfg.seed is not None else 1)
    threads = args.threads if args.threads is not None else cfg.threads
    note = threads_note(threads, "--threads" if args.threads is not None else f"{cfg.source}: NCPUs")
    if note:
        _warn(note)
    try:
        result = solve(
            cfg.robot,
            sizes=sizes,
            method=args.method or cfg.method,
            threads=threads,
            seed=seed,
            progress=None if args.quiet else _ProgressBar(sys.stderr),
            nsolmiss=cfg.nsolmiss,
            tracker=cfg.tracker,
            time_limit=args.time_limit,
        )
    except ValueError as exc:
        raise ValueError(f"{cfg.source}: {exc}") from None
    if args.output is not None:
        write_results(result, args.output, source=cfg.source, plots=args.plot, html=args.html)
    warnings = [incomplete_text(result)] if result.incomplete else []
    if result.unsolved:
        warnings.append(f"{unsolved_text(result)} (--time-limit {args.time_limit:g} s)")
    if args.json:
        print(dumps(result_document(result, cfg.source)))
        for warning in warnings:
            _warn(f"warning: {warning}")
    else:
        lines = configuration_table(result) + [""] + size_table(result) + [""] + verdict_lines(result)
        if args.output is not None:
            lines += ["", f"results written to {args.output}"]
        if warnings:
            lines += [""] + warnings
        print("\n".join(lines))
    if args.require_proof and not result.proven_complete:
        for line in proof_failure(result):
            _warn(line)
        return EXIT_INCOMPLETE
    return EXIT_OK if result.complete else EXIT_INCOMPLETE


def proof_failure(result: DgpResult) -> list[str]:
    """What --require-proof says when some group is not proven complete: a count, then one
    line per group with its verdict."""
    missing = result.not_proven
    lines = [f"--require-proof: {len(missing)} of {len(result.groups)} group(s) not proven complete"]
    return lines + [f"--require-proof: {g.name}: {verdict_text(g)}" for g in missing]
