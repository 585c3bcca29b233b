"""Command line: `dgpsolver SUBCOMMAND ...`.

Each subcommand registers a parser and a handler returning the exit code; bad input of any
kind ends with one line `dgpsolver: error: <message>` on stderr and exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any, Callable, Optional, Sequence, TextIO

import numpy as np

from . import __version__
from .config import read_config
from .dgp import DgpResult, solve
from .igp import add_igp_command
from .output import check_output_folder, dumps, result_document, write_results
from .robot import Robot
from .study.cli import add_study
from .taut import METHODS, SolutionSet, TautResult, solve_taut
from .search.cli import add_search_parser

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
EXIT_INCOMPLETE = 3

PROG = "dgpsolver"


class UsageError(Exception):
    """Bad input found by the CLI itself (not by the robot file or the engine)."""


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


def _add_solve(sub: "argparse._SubParsersAction[_Parser]") -> None:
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


def _aligned(header: list[str], rows: list[list[str]], left: int = 0) -> list[str]:
    """Columns right-aligned, except the first `left` ones."""
    widths = [max([len(h)] + [len(r[c]) for r in rows]) for c, h in enumerate(header)]

    def line(cells: list[str]) -> str:
        return "  ".join(c.ljust(w) if k < left else c.rjust(w) for k, (c, w) in enumerate(zip(cells, widths)))

    return [line(header)] + [line(r) for r in rows]


def configuration_table(result: DgpResult) -> list[str]:
    """The admissible configurations with nonnegative tensions, as in the thesis' Tables 5.2-5.4."""
    confs = result.configurations(min_flag=0)
    n = result.robot.cables
    header = ["conf", "group", "x", "y", "z", "e0", "e1", "e2", "e3"] + [f"tau{i + 1}" for i in range(n)] + ["Hr"]
    rows = []
    for k, c in enumerate(confs, start=1):
        e = c.rodrigues
        orientation = ["1"] + [f"{v:.4f}" for v in e] if e is not None else ["-"] * 4
        tensions = [f"{t:.2f}" if i in c.group else "0" for i, t in enumerate(c.tensions)]
        rows.append([str(k), c.name] + [f"{v:.4f}" for v in c.position] + orientation + tensions
                    + [">" if c.stable else "<>"])
    title = (f"admissible configurations with nonnegative tensions: {len(confs)}"
             f" ({sum(c.stable for c in confs)} stable, Hr >)")
    return [title] + (_aligned(header, rows, left=2) if rows else [])


def size_table(result: DgpResult) -> list[str]:
    """Counts per number of taut cables, with found versus expected in the complex field."""
    header = ["taut cables", "groups", "real", "admissible", "nonneg.", "feasible", "complex field"]
    rows = []
    for m in sorted({len(g.group) for g in result.groups}):
        gs = [g for g in result.groups if len(g.group) == m]
        counts = [sum(getattr(g, k) for g in gs) for k in ("real", "admissible", "nonnegative", "feasible")]
        if m == 1:
            field = "closed form"
        else:
            found, expected = sum(g.found or 0 for g in gs), sum(g.expected or 0 for g in gs)
            field = f"{found}/{expected}" + ("" if all(g.complete for g in gs) else " INCOMPLETE")
        rows.append([str(m), str(len(gs))] + [str(c) for c in counts] + [field])
    return ["counts per number of taut cables"] + _aligned(header, rows)


# Each entry adds one subcommand to the parser.
SUBCOMMANDS: list[Callable[["argparse._SubParsersAction[_Parser]"], None]] = [_add_taut, _add_solve, add_igp_command, add_study, add_search_parser]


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
