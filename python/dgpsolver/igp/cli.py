"""`dgpsolver igp PROBLEM`: the inverse problem from a file, with --check the DGP at each real
solution's lengths."""

from __future__ import annotations

import json
import math
import sys
from typing import Any

from ..arguments import add_shared
from ..engine import PathsProgress, threads_note
from ..errors import EXIT_INCOMPLETE, EXIT_OK, PROG
from ..robot import column_format
from .problem import read_igp
from .solver import IgpResult, solve_igp


def solution_table(result: IgpResult) -> list[str]:
    """The real solutions: pose, lengths, tensions, flag and stability."""
    n = result.problem.cables
    header = (
        ["sol", "x", "y", "z", "q0", "q1", "q2", "q3"]
        + [f"rho{i + 1}" for i in range(n)]
        + [f"tau{i + 1}" for i in range(n)]
        + ["flag", "Hr"]
    )
    if any(s.mode for s in result.solutions):
        header += ["mode", "theta_deg"]
    if any(s.distance is not None for s in result.solutions):
        header += ["distance"]
    rows = []
    length = column_format(result.problem.length_unit, 4)
    force = column_format(result.problem.force_unit, 2)
    for k, s in enumerate(result.real, start=1):
        row = (
            [str(k)]
            + [length(v.real) for v in s.position]
            + [f"{v.real:.4f}" for v in s.quaternion]
            + [length(v.real) for v in s.lengths]
            + [force(v.real) for v in s.tensions]
            + [str(s.flag), ">" if s.stable else "<>"]
        )
        if "mode" in header:
            row += [s.mode or "-", f"{math.degrees(s.theta.real):.3f}" if s.theta is not None else "-"]
        if "distance" in header:
            row += [length(s.distance) if s.distance is not None else "-"]
        rows.append(row)
    widths = [max([len(h)] + [len(r[c]) for r in rows]) for c, h in enumerate(header)]

    def line(cells: list[str]) -> str:
        return "  ".join(c.rjust(w) for c, w in zip(cells, widths))

    title = f"real solutions: {len(rows)} (flag 1 feasible = nonnegative tensions and stable, Hr >)"
    return [title] + ([line(header)] + [line(r) for r in rows] if rows else [])


def add_igp_command(sub: Any) -> None:
    p = sub.add_parser(
        "igp",
        help="inverse problem: equilibria for assigned pose variables",
        description="Every equilibrium compatible with n assigned pose variables of an n-cable"
        " robot (thesis sections 3.1 and 4.1), with cable lengths, tensions,"
        " flag and stability. File format: python/dgpsolver/igp/problem.py or docs/igp.md.",
    )
    p.add_argument("problem", metavar="PROBLEM", help="IGP file (.toml or .json), see examples/igp_*.toml")
    p.add_argument(
        "--check",
        action="store_true",
        help="solve the DGP at each real solution's lengths: is the assigned pose the only feasible one?",
    )
    add_shared(p, "--threads", "worker threads (default: all cores; at most the cores)")
    add_shared(p, "--seed", "seed of the random choices (default 1)")
    add_shared(p, "--json", "print one JSON document instead of the table")
    add_shared(p, "--quiet", "no progress line")
    p.set_defaults(handler=_run_igp)


def _run_igp(args: Any) -> int:
    problem = read_igp(args.problem)
    note = threads_note(args.threads, "--threads")
    if note:
        print(f"{PROG}: {note}", file=sys.stderr)
    checks = {}
    paths = None if args.quiet else PathsProgress(sys.stderr, "inverse problem")
    try:
        result = solve_igp(problem, seed=args.seed, threads=args.threads, progress=paths)
        if args.check:
            for k, s in enumerate(result.solutions):
                if s.is_real:
                    if paths is not None:
                        paths.what = f"DGP at the lengths of solution {k + 1}"
                    checks[k] = result.check(k, threads=args.threads, progress=paths)
    except ValueError as exc:
        raise ValueError(f"{problem.source}: {exc}") from None
    finally:
        if paths is not None:
            paths.close()
    if args.json:
        doc = {
            "problem": args.problem,
            "case": result.case,
            "expected": result.expected,
            "found": result.found,
            "generic": result.generic,
            "complete": result.complete,
            "proven_complete": result.proven_complete,
            "certified": result.certified,
            "trivial": result.trivial,
            "ends": None
            if result.ends is None
            else {
                "paths": result.ends.paths,
                "finite": result.ends.finite,
                "isolated": result.ends.isolated,
                "singular": result.ends.singular,
                "at_infinity": result.ends.at_infinity,
                "at_infinity_confirmed": result.ends.at_infinity_confirmed,
                "failed": result.ends.failed,
                "positive_dimensional": [
                    {
                        "dimension": c.dimension,
                        "paths": c.paths,
                        "moves": c.moves,
                        "real_point": None if c.real_point is None else c.real_point.raw,
                    }
                    for c in result.ends.positive_dimensional
                ],
            },
            "solutions": [
                dict(
                    s.raw,
                    check=None
                    if k not in checks
                    else {
                        "assigned_found": checks[k].assigned_found,
                        "assigned_feasible": checks[k].assigned_feasible,
                        "unique": checks[k].unique,
                        "feasible": len(checks[k].feasible),
                        "complete": checks[k].complete,
                    },
                )
                for k, s in enumerate(result.solutions)
            ],
        }
        print(json.dumps(doc, indent=1, allow_nan=False))
    else:
        lines = [result.summary()]
        if result.ends is not None and result.ends.positive_dimensional:
            lines += ["", "sets of solutions of positive dimension (listed apart from the isolated solutions):"]
            lines += result.ends.continua_lines()
        lines += [""] + solution_table(result)
        if checks:
            lines += ["", "DGP at each real solution's lengths:"]
            for rank, c in enumerate(checks.values(), start=1):
                lines.append(
                    f"  sol {rank}: {len(c.feasible)} feasible configuration(s); assigned pose {c.verdict}"
                    + ("" if c.complete else " (DGP INCOMPLETE)")
                )
        print("\n".join(lines))
    return EXIT_OK if result.complete else EXIT_INCOMPLETE
