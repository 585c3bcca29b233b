"""`dgpsolver search`: run the search from the command line and write its outputs."""

from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import asdict
from typing import Any

from ..arguments import add_shared
from ..engine import available_cores, integer, number, threads_note
from ..errors import EXIT_INCOMPLETE, EXIT_OK, PROG
from ..io.output import check_output_folder, staged_folder
from .confirmation import confirm
from .reduced import reduce_robot
from .report import config_text, plot_history, real_table
from .run import _print_progress, search, search_chain, search_many
from .solutions import EXPECTED
from .starts import PARALLEL_HEIGHT
from .state import SearchOptions


def add_search_parser(sub: Any) -> None:
    p = sub.add_parser(
        "search",
        help="robots with many real equilibria (Dietmaier's algorithm)",
        description="Move a robot's parameters so that its all-taut DGP has as many real solutions as"
        " possible (thesis sections 2.3 and 4.3); the best robot is confirmed by two"
        " independent full solves.",
    )
    p.add_argument("--cables", type=integer, required=True, help="number of taut cables m, 2 to 6")
    p.add_argument("--budget", type=integer, default=200, help="iterations per start (default 200)")
    p.add_argument("--starts", type=integer, default=1, help="independent random starts (default 1)")
    add_shared(p, "--seed", "seed of the first start; start i uses seed + i")
    p.add_argument("--start", metavar="CONFIG", help="start from this robot (all its cables taut) instead")
    add_shared(p, "--workers", "starts run in parallel on this many processes", default=1)
    add_shared(p, "--time-limit", "seconds per start (stops earlier than the budget)")
    p.add_argument("--checkpoint", metavar="DIR", help="checkpoint folder: a stopped run resumes from it")
    add_shared(
        p,
        "--output",
        "write best_robot.txt, real_solutions.txt, history.png and summary.json to DIR"
        " (must not exist; written whole or not at all)",
    )
    p.add_argument(
        "--patience",
        type=integer,
        default=SearchOptions.patience,
        help="a start stops when its best count has not grown for this many iterations"
        f" (default {SearchOptions.patience}; 0: never)",
    )
    p.add_argument(
        "--pair-pool",
        type=integer,
        default=SearchOptions.pair_pool,
        metavar="K",
        help="draw each new complex pair among the K of shortest imaginary distance (default 1:"
        " always the shortest, the thesis' rule); with K > 1 the seeds of a chain explore",
    )
    p.add_argument(
        "--sacrifices",
        type=integer,
        default=SearchOptions.sacrifices,
        metavar="N",
        help="when every complex pair has been given up, merge the closest real pair and go on,"
        " at most N times per start (default 0: stop there, as the thesis' algorithm)",
    )
    p.add_argument(
        "--plateau",
        type=integer,
        default=SearchOptions.plateau,
        metavar="N",
        help="with --sacrifices: a sacrifice also starts when the real count has not changed for N"
        f" iterations (default {SearchOptions.plateau}; the records of m = 5 came with 1000)",
    )
    p.add_argument(
        "--near-parallel",
        type=integer,
        default=SearchOptions.parallel_samples,
        metavar="N",
        help="a random start is the best of N robots near the degenerate parallel-cable robot"
        " (base anchors = platform anchors, equal lengths) instead of a robot of section 5.2"
        " (default 0); about 0.1 s per robot",
    )
    p.add_argument(
        "--parallel-height",
        type=number,
        nargs="+",
        default=list(PARALLEL_HEIGHT),
        metavar="H",
        help="with --near-parallel: the spread of the platform anchors out of their plane, one value"
        f" or a range LOW HIGH drawn log-uniformly per robot (default {PARALLEL_HEIGHT[0]})",
    )
    p.add_argument(
        "--chain",
        action="store_true",
        help="run the starts one after another, each from the best robot of the ones before"
        " (the first from --start or its random robot)",
    )
    add_shared(p, "--quiet", "no progress lines")
    p.set_defaults(handler=run_search_cli)


def run_search_cli(args: argparse.Namespace) -> int:
    m = args.cables
    if m not in EXPECTED:
        raise ValueError(f"--cables: {m} cables, the search handles 2 to 6")
    if (
        min(args.budget, args.patience, args.sacrifices, args.near_parallel) < 0
        or min(args.starts, args.workers, args.pair_pool, args.plateau) < 1
    ):
        raise ValueError(
            "--budget, --patience, --sacrifices and --near-parallel must be nonnegative, --starts,"
            " --workers, --pair-pool and --plateau at least 1"
        )
    height = args.parallel_height * 2 if len(args.parallel_height) == 1 else args.parallel_height
    if len(height) != 2 or not 0.0 < height[0] <= height[1]:
        raise ValueError("--parallel-height takes one positive value or a range LOW HIGH with 0 < LOW <= HIGH")
    options = SearchOptions(
        patience=args.patience,
        pair_pool=args.pair_pool,
        sacrifices=args.sacrifices,
        plateau=args.plateau,
        parallel_samples=args.near_parallel,
        parallel_height=(height[0], height[1]),
    )
    if not 0 <= args.seed < 2**63 - args.starts:
        raise ValueError(
            f"--seed: {args.seed if abs(args.seed) < 10**30 else 'a huge number'}, seeds must be"
            " nonnegative and below 2**63 (start i uses seed + i)"
        )
    if args.time_limit is not None and args.time_limit <= 0:
        raise ValueError(f"--time-limit: {args.time_limit:g} seconds, it must be positive")
    if args.output is not None:
        check_output_folder(args.output)
    report = None if args.quiet else _print_progress
    if args.chain and args.workers > 1:
        raise ValueError("--chain runs its starts one after another: --workers must be 1")
    note = threads_note(args.workers, "--workers")
    if note:
        print(f"{PROG}: {note}", file=sys.stderr)
    workers = min(args.workers, available_cores())
    start = None
    if args.start:
        from ..io.config import read_config

        robot = read_config(args.start).robot
        if robot.cables != m:
            raise ValueError(f"{args.start}: the robot has {robot.cables} cables, --cables is {m}")
        start = reduce_robot(robot)
    seeds = [args.seed + i for i in range(args.starts)]
    if args.chain:
        runs = search_chain(
            m,
            args.budget,
            seeds,
            start=start,
            checkpoint_dir=args.checkpoint,
            options=options,
            time_limit=args.time_limit,
            verbose=report is not None,
        )
    elif start is not None:
        ck = os.path.join(args.checkpoint, f"m{m}_start.json") if args.checkpoint else None
        if args.checkpoint:
            os.makedirs(args.checkpoint, exist_ok=True)
        runs = [
            search(
                m,
                args.budget,
                seed=args.seed,
                start=start,
                checkpoint=ck,
                options=options,
                progress=report,
                time_limit=args.time_limit,
            )
        ]
    else:
        runs = search_many(
            m,
            args.budget,
            seeds,
            workers=workers,
            checkpoint_dir=args.checkpoint,
            options=options,
            time_limit=args.time_limit,
            verbose=report is not None,
        )
    # in a chain a later run that ties holds the same robot with its pairs pushed apart again
    best = max(reversed(runs) if args.chain else runs, key=lambda r: r.best_real)
    check = confirm(m, best.best_p)
    status = "confirmed" if check.confirmed else "NOT confirmed"
    lines = [
        f"{r.m} cables, seed {r.seed}: best {r.best_real} real of {EXPECTED[m]} after {r.iterations}"
        f" iterations ({r.fallbacks} full solves){', ' + r.note if r.note else ''}"
        for r in runs
    ]
    lines.append(
        f"best robot (seed {best.seed}): {check.real} real solutions, {status} by independent"
        f" solves (parameter homotopy {check.real_parameter}, general {check.real_general})"
    )
    if args.output is not None:
        comment = (
            f"{m} cables: {check.real} real solutions of {EXPECTED[m]} ({status}: parameter homotopy"
            f" {check.real_parameter}, general solve {check.real_general}); found by dgpsolver search,"
            f" seed {best.seed}, {best.iterations} iterations"
        )
        with staged_folder(args.output) as out:
            with open(os.path.join(out, "best_robot.txt"), "w", encoding="utf-8") as f:
                f.write(config_text(m, best.best_p, comment))
            with open(os.path.join(out, "real_solutions.txt"), "w", encoding="utf-8") as f:
                f.write(real_table(m, best.best_p))
            with open(os.path.join(out, "summary.json"), "w", encoding="utf-8") as f:
                json.dump(
                    {"m": m, "runs": [asdict(r) for r in runs], "best_seed": best.seed, "confirmation": asdict(check)},
                    f,
                    indent=1,
                )
            plot_history(runs, os.path.join(out, "history.png"))
        lines.append(f"results written to {args.output}")
    print("\n".join(lines))
    return EXIT_OK if check.confirmed else EXIT_INCOMPLETE
