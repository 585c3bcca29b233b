"""Command line: `dgpsolver SUBCOMMAND ...`.

Each subcommand registers a parser and a handler returning the exit code; bad input of any
kind ends with one line `dgpsolver: error: <message>` on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any, Callable, Optional, Sequence

import numpy as np

from . import __version__
from .dgp.cli import add_solve_command
from .errors import EXIT_BAD_INPUT, EXIT_INCOMPLETE, EXIT_INTERNAL, EXIT_OK, PROG, UsageError
from .igp import add_igp_command
from .robot import Robot
from .study.cli import add_study
from .taut import METHODS, SolutionSet, TautResult, solve_taut
from .search.cli import add_search_parser


class _Parser(argparse.ArgumentParser):
    # argparse prints the usage and exits; a usage error is bad input like any other.
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(message)


def _parse_group(text: str, cables: int) -> list[int]:
    """'1,2,3' (1-based cable numbers) -> [0, 1, 2]."""
    group: list[int] = []
    for part in text.split(","):
        part = part.strip()
        try:
            number = int(part)
        except ValueError:
            raise UsageError(f"--group: '{part}' is not a cable number (use e.g. --group 1,2,3)") from None
        if not 1 <= number <= cables:
            raise UsageError(f"--group: cable {number} does not exist, the robot has cables 1 to {cables}")
        if number - 1 in group:
            raise UsageError(f"--group: cable {number} is listed twice")
        group.append(number - 1)
    return group


# ---- output ---------------------------------------------------------------------------

def _finite_or_none(x: float) -> Optional[float]:
    # JSON has no inf or nan.
    return float(x) if math.isfinite(x) else None


def _complex_json(values: np.ndarray) -> dict[str, Any]:
    flat = np.asarray(values, dtype=np.complex128)
    return {
        "re": np.vectorize(_finite_or_none, otypes=[object])(flat.real).tolist(),
        "im": np.vectorize(_finite_or_none, otypes=[object])(flat.imag).tolist(),
    }


def _solutions_json(sols: SolutionSet, group: Sequence[int]) -> list[dict[str, Any]]:
    rodrigues = sols.rodrigues
    out = []
    for k in range(len(sols)):
        slack = int(sols.zero_tension_cable[k])
        out.append({
            "conf": k + 1,
            "is_real": bool(sols.is_real[k]),
            "position": _complex_json(sols.position[k]),
            "quaternion": _complex_json(sols.quaternion[k]),
            "rodrigues": _complex_json(rodrigues[k]),
            "rotation": _complex_json(sols.rotation[k]),
            "tensions": _complex_json(sols.tensions[k]),
            "residual": _finite_or_none(sols.residual[k]),
            "condition": _finite_or_none(sols.condition[k]),
            # 1-based cable number, as everywhere in the CLI
            "zero_tension_cable": group[slack] + 1 if slack >= 0 else None,
        })
    return out


def _result_json(result: TautResult) -> dict[str, Any]:
    return {
        "group": [i + 1 for i in result.group],
        "expected": result.expected,
        "found": result.found,
        "expected_zero_tension": result.expected_zero_tension,
        "found_zero_tension": result.found_zero_tension,
        "complete": result.complete,
        "paths_tracked": result.paths_tracked,
        "rounds": result.rounds,
        "used_general": result.used_general,
        "solutions": _solutions_json(result.solutions, result.group),
        "zero_tension": _solutions_json(result.zero_tension, result.group),
    }


def _table(title: str, sols: SolutionSet, group: Sequence[int]) -> list[str]:
    real = sols.real()
    header = ["conf", "x", "y", "z", "e1", "e2", "e3"] + [f"tau{i + 1}" for i in group] + ["residual"]
    rows = []
    for k, e in enumerate(real.rodrigues):
        cells = [str(k + 1)]
        cells += [f"{v:.4f}" for v in real.position[k]]
        cells += [f"{v:.4f}" for v in e]
        cells += [f"{v:.2f}" for v in real.tensions[k]]
        cells.append(f"{real.residual[k]:.1e}")
        rows.append(cells)
    widths = [max([len(h)] + [len(r[c]) for r in rows]) for c, h in enumerate(header)]

    def line(cells: list[str]) -> str:
        return "  ".join(c.rjust(w) for c, w in zip(cells, widths))

    lines = [f"{title}: {len(real)}"]
    if rows:
        lines += [line(header)] + [line(r) for r in rows]
    return lines


# ---- subcommands ----------------------------------------------------------------------

def _add_taut(sub: "argparse._SubParsersAction[_Parser]") -> None:
    p = sub.add_parser("taut", help="equilibria with a given group of taut cables",
                       description="Every equilibrium with exactly the given cables taut.")
    p.add_argument("robot", metavar="ROBOT.json", help="robot file: a, b, g (optional), load, lengths")
    p.add_argument("--group", help="taut cables, 1-based, comma separated (default: all)")
    p.add_argument("--method", default="parameter-then-general", help=f"one of {', '.join(METHODS)}")
    p.add_argument("--threads", type=int, help="number of worker threads (default: all cores)")
    p.add_argument("--seed", type=int, default=1, help="seed of the random choices (default 1)")
    p.add_argument("--json", action="store_true", help="print one JSON document instead of text")
    p.set_defaults(handler=_run_taut)


def _run_taut(args: argparse.Namespace) -> int:
    robot = Robot.from_json(args.robot)
    group = None if args.group is None else _parse_group(args.group, robot.cables)
    result = solve_taut(robot, group=group, method=args.method, threads=args.threads, seed=args.seed)
    if args.json:
        doc = {"robot": args.robot, "groups": [_result_json(result)]}
        print(json.dumps(doc, indent=1, allow_nan=False))
    else:
        lines = [result.summary(), ""]
        lines += _table("real solutions", result.solutions, result.group)
        if result.expected_zero_tension or len(result.zero_tension):
            lines += [""] + _table("real solutions with one zero tension", result.zero_tension, result.group)
        print("\n".join(lines))
    return EXIT_OK if result.complete else EXIT_INCOMPLETE


# Each entry adds one subcommand to the parser.
SUBCOMMANDS: list[Callable[["argparse._SubParsersAction[_Parser]"], None]] = [_add_taut, add_solve_command, add_igp_command, add_study, add_search_parser]


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog=PROG, description="Geometrico-static equilibria of under-constrained cable robots.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for add in SUBCOMMANDS:
        add(sub)
    return parser


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 1 internal error, 2 bad input, 3 incomplete result)."""
    try:
        args = build_parser().parse_args(argv)
        return int(args.handler(args))
    except (UsageError, ValueError) as exc:
        _error_line(f"error: {exc}")
        return EXIT_BAD_INPUT
    except OSError as exc:
        # e.g. an output folder that cannot be written
        _error_line(f"error: {exc.filename or ''}: {exc.strerror or exc}")
        return EXIT_BAD_INPUT
    except RuntimeError as exc:
        _error_line(f"internal error: {exc}")
        return EXIT_INTERNAL


def _error_line(message: str) -> None:
    # One line, whatever the message holds, so scripts can read it.
    print(f"{PROG}: " + " ".join(message.splitlines()), file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
