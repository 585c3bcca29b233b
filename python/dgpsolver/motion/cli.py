"""`dgpsolver track CONFIG TRAJECTORY` (or `--to L1,L2,... --steps N`): the quasi-static
motion along a cable-length trajectory. Exit codes: 0 the whole trajectory followed, 3 it
stopped early (a "lost" event: no feasible equilibrium to follow; what was computed is
printed and written), 2 bad input."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ..arguments import add_shared
from ..engine import integer, threads_note
from ..errors import EXIT_INCOMPLETE, EXIT_OK, PROG, UsageError
from ..io.config import read_config
from ..io.output import check_output_folder
from .solver import track
from .trajectory import read_trajectory, straight


def add_track_command(sub: Any) -> None:
    p = sub.add_parser(
        "track",
        help="follow the equilibrium along a cable-length trajectory",
        description="Quasi-static motion: the platform follows a stable feasible equilibrium while"
        " the cable lengths change, with the events where a cable goes slack or taut and"
        " where the platform jumps (a fold).",
    )
    p.add_argument(
        "config", metavar="CONFIG", help="the robot, as for `dgpsolver solve` (RobotConfig.txt, .json, .toml)"
    )
    p.add_argument(
        "trajectory",
        metavar="TRAJECTORY",
        nargs="?",
        help="CSV file with header t,rho_1,...,rho_n (# comments allowed)",
    )
    p.add_argument("--to", metavar="L1,L2,...", help="instead of TRAJECTORY: from CONFIG's lengths to these")
    p.add_argument("--steps", type=integer, help="with --to: the number of steps (default 100)")
    add_shared(p, "--output", "write timeline.csv, events.csv and track.json into DIR")
    p.add_argument(
        "--stride",
        type=integer,
        default=0,
        help="every K samples, count the other stable feasible equilibria by a full solve (default: never)",
    )
    p.add_argument(
        "--start",
        type=integer,
        metavar="I",
        help="start from conf I of the table `dgpsolver solve` prints at the first lengths (it must be"
        " stable; default: the stable feasible configuration of lowest potential energy)",
    )
    add_shared(p, "--threads", "worker threads of the full solves (default: all cores)")
    add_shared(p, "--seed", "seed of the full solves (default: the file's RandomSeed, else 1)", default=None)
    add_shared(p, "--json", "print track.json instead of the table")
    add_shared(p, "--quiet", "print only the summary line")
    add_shared(
        p, "--plot", "draw DIR/timeline.png, the animation DIR/track.gif and the 3-D view DIR/track.html (needs -o)"
    )
    p.set_defaults(handler=_run_track)


def _lengths(text: str) -> list[float]:
    values = []
    for part in text.split(","):
        try:
            values.append(float(part))
        except ValueError:
            raise UsageError(f"--to: '{part.strip()[:40]}' is not a length (use e.g. --to 10.5,11)") from None
    return values


def _run_track(args: argparse.Namespace) -> int:
    if args.output is not None and not args.output:
        raise UsageError("-o: the output folder's name is empty")
    if (args.trajectory is None) == (args.to is None):
        raise UsageError("give either TRAJECTORY or --to L1,L2,...")
    if args.plot and args.output is None:
        raise UsageError("--plot needs an output folder: add -o DIR")
    if args.steps is not None and args.to is None:
        raise UsageError("--steps goes with --to")
    if args.start is not None and args.start < 1:
        raise UsageError(f"--start: {args.start}, the confs of `dgpsolver solve` are numbered from 1")
    if args.stride < 0:
        raise UsageError(f"--stride: {args.stride}, it must be at least 0")
    cfg = read_config(args.config)
    robot = cfg.robot
    if args.to is not None:
        path = straight(robot.lengths, _lengths(args.to), args.steps if args.steps is not None else 100)
    else:
        path = read_trajectory(args.trajectory, robot.cables)
    if args.output is not None:
        check_output_folder(args.output)
    threads = args.threads if args.threads is not None else cfg.threads
    note = threads_note(threads, "--threads")
    if note:
        print(f"{PROG}: {note}", file=sys.stderr)
    seed = args.seed if args.seed is not None else (cfg.seed if cfg.seed is not None else 1)
    try:
        result = track(
            robot,
            path,
            start=None if args.start is None else args.start - 1,
            stride=args.stride,
            seed=seed,
            threads=threads,
            source=cfg.source,
        )
    except ValueError as exc:
        raise ValueError(f"{cfg.source}: {exc}") from None
    if args.output is not None:
        result.write(args.output, plots=args.plot)
    if args.json:
        result.write_json(sys.stdout)
        print()
    else:
        lines = [] if args.quiet else result.event_table() + [""]
        if result.stable_at_start > 1 and not args.quiet:
            lines.append(f"{result.stable_at_start} stable feasible equilibria at t0 (--start chooses another)")
        lines.append(result.summary())
        if args.output is not None:
            lines.append(f"results written to {args.output}")
        print("\n".join(lines))
    return EXIT_OK if result.complete else EXIT_INCOMPLETE
