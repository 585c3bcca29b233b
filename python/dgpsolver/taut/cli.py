"""`dgpsolver taut ROBOT`: the equilibria with one group of taut cables."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..arguments import add_shared
from ..engine import PathsProgress, integer, threads_note
from ..errors import EXIT_INCOMPLETE, EXIT_OK, PROG, UsageError
from ..io.config import read_config
from .report import result_json, table
from .solver import METHODS, solve_taut


def _parse_group(text: str, cables: int) -> list[int]:
    """'1,2,3' (1-based cable numbers) -> [0, 1, 2]."""
    group: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            number = integer(part)
        except ValueError:
            raise UsageError(f"--group: '{part}' is not a cable number (use e.g. --group 1,2,3)") from None
        if not 1 <= number <= cables:
            raise UsageError(f"--group: cable {number} does not exist, the robot has cables 1 to {cables}")
        if number - 1 in group:
            raise UsageError(f"--group: cable {number} is listed twice")
        group.append(number - 1)
    return group


def add_taut_command(sub: argparse._SubParsersAction[Any]) -> None:
    p = sub.add_parser(
        "taut",
        help="equilibria with a given group of taut cables",
        description="Every equilibrium with exactly the given cables taut.",
    )
    p.add_argument(
        "robot",
        metavar="ROBOT",
        help="robot file: JSON (a, b, g (optional), load, lengths), or any input file of"
        " `dgpsolver solve` (RobotConfig.txt, .toml; its solver options are not used); - reads"
        " standard input",
    )
    p.add_argument("--group", help="taut cables, 1-based, comma separated (default: all)")
    p.add_argument("--method", default="parameter-then-general", help=f"one of {', '.join(METHODS)}")
    add_shared(p, "--threads", "number of worker threads (default: all cores; at most the cores)")
    add_shared(p, "--seed", "seed of the random choices (default 1)")
    add_shared(p, "--json", "print one JSON document instead of text")
    add_shared(p, "--quiet", "no progress line")
    add_shared(
        p,
        "--require-proof",
        "exit 3 unless the group is proven complete (every solution certified, as many as the generic count)",
    )
    p.set_defaults(handler=_run_taut)


def _run_taut(args: argparse.Namespace) -> int:
    cfg = read_config(args.robot)
    robot = cfg.robot
    group = None if args.group is None else _parse_group(args.group, robot.cables)
    note = threads_note(args.threads, "--threads")
    if note:
        print(f"{PROG}: {note}", file=sys.stderr)
    cables = ",".join(str(i + 1) for i in (group if group is not None else range(robot.cables)))
    paths = None if args.quiet else PathsProgress(sys.stderr, f"group {cables}")
    try:
        result = solve_taut(
            robot, group=group, method=args.method, threads=args.threads, seed=args.seed, progress=paths
        )
    except ValueError as exc:
        raise ValueError(f"{cfg.source}: {exc}") from None
    finally:
        if paths is not None:
            paths.close()
    if args.json:
        doc = {"robot": cfg.source, "groups": [result_json(result)]}
        print(json.dumps(doc, indent=1, allow_nan=False))
    else:
        lines = [result.summary(), ""]
        units = (robot.length_unit, robot.force_unit)
        lines += table("real solutions", result.solutions, result.group, *units)
        if result.expected_zero_tension or len(result.zero_tension):
            lines += [""] + table("real solutions with one zero tension", result.zero_tension, result.group, *units)
        print("\n".join(lines))
    if args.require_proof and not result.proven_complete:
        cables = ",".join(str(i + 1) for i in result.group)
        print(f"{PROG}: --require-proof: group {cables} is not proven complete: {result.verdict}", file=sys.stderr)
        return EXIT_INCOMPLETE
    return EXIT_OK if result.complete else EXIT_INCOMPLETE
