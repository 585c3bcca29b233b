"""`dgpsolver map CONFIG --vary rho1=START:STOP:N --vary rho3=... -o DIR`."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

from ..arguments import add_shared
from ..engine import number
from ..errors import EXIT_INCOMPLETE, EXIT_OK, UsageError
from ..io.config import read_config
from ..io.output import check_output_folder
from ..taut import METHODS
from .grid import Axis, check_axes, parse_vary


def add_map_command(sub: argparse._SubParsersAction[Any]) -> None:
    p = sub.add_parser(
        "map",
        help="where the robot is ambiguous: stable equilibria over a grid of two cable lengths",
        description="Solve the robot at every point of a grid of two cable lengths (the others as in CONFIG) and"
        " map the number of stable feasible equilibria, the taut cables of the lowest-potential one"
        " and its tension margin: heat maps, a Parquet table and a summary line in DIR. For a 3-cable"
        " robot the grid may be over the position of G instead (--vary x=... --vary y=... --at z=...):"
        " the inverse problem gives the lengths that hold G there, the map what the robot does at them.",
    )
    p.add_argument("config", metavar="CONFIG", help="the robot: RobotConfig.txt, .json or .toml, as for solve")
    p.add_argument(
        "--vary",
        action="append",
        default=[],
        metavar="rhoK=START:STOP:N",
        required=True,
        help="a varied cable length (rhoK: cable K) or coordinate of G (x, y, z), N evenly spaced values"
        " from START to STOP; give two, e.g. --vary rho1=9.5:10.5:100 --vary rho3=11:12:100",
    )
    p.add_argument(
        "--at",
        metavar="z=VALUE",
        help="over the position of G (--vary x=... --vary y=..., a 3-cable robot): the third coordinate",
    )
    add_shared(p, "--output", "the output folder (must not exist)", required=True)
    add_shared(p, "--threads", "local worker threads, one grid point each (default: all cores)")
    add_shared(p, "--scheduler", "run on a dask.distributed cluster, e.g. tcp://host:8786")
    add_shared(p, "--seed", "seed of the engine's random choices (default 1)")
    p.add_argument("--method", choices=METHODS, default="parameter-then-general", help="how each group is solved")
    add_shared(
        p,
        "--generic-starts",
        "start every solve from the stored generic point, not from start systems adapted to the"
        " grid's centre robot (slower, same solutions)",
    )
    add_shared(p, "--quiet", "no progress")
    p.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    from .run import ProgressLine, map_robot  # pyarrow and the pools only when a map runs

    if args.threads is not None and args.threads < 1:
        raise UsageError(f"--threads {args.threads}: it must be at least 1")
    cfg = read_config(args.config)
    axes = check_axes([parse_vary(text, cfg.robot.cables) for text in args.vary], cfg.robot)
    at = _at(args.at, axes) if args.at is not None else None
    check_output_folder(args.output)
    try:
        result = map_robot(
            cfg.robot,
            axes,
            seed=args.seed,
            method=args.method,
            workers=args.threads,
            scheduler=args.scheduler,
            family_starts=not args.generic_starts,
            progress=None if args.quiet else ProgressLine(sys.stderr),
            at=at,
        )
    except ValueError as exc:
        raise ValueError(f"{cfg.source}: {exc}") from None
    files = result.write(args.output)
    print(result.summary())
    print(f"written to {args.output}: {', '.join(files)}")
    if not result.complete:
        bad = [f"{r['i']},{r['j']} ({r['incomplete_groups']})" for r in result.rows if r["incomplete"]]
        print(
            f"dgpsolver: INCOMPLETE at {len(bad)} point(s) (i,j): {'; '.join(bad[:10])}"
            + (" ..." if len(bad) > 10 else ""),
            file=sys.stderr,
        )
        return EXIT_INCOMPLETE
    return EXIT_OK


def _at(text: str, axes: Sequence[Axis]) -> float:
    """The fixed coordinate of a map over the position of G, from `z=VALUE`."""
    if axes[0].is_length:
        raise UsageError("--at: only a map over the position of G (--vary x=... --vary y=...) has a fixed coordinate")
    third = ({"x", "y", "z"} - {axis.name for axis in axes}).pop()
    name, _, value = text.partition("=")
    if name.strip() != third:
        raise UsageError(f"--at {text[:40]!r}: the grid varies {axes[0].name} and {axes[1].name}, give {third}=VALUE")
    try:
        return number(value)
    except ValueError:
        raise UsageError(f"--at {text[:40]!r}: {value.strip()[:20]!r} is not a number") from None
