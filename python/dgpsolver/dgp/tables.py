"""The tables `dgpsolver solve` prints: the admissible configurations with nonnegative
tensions, the counts per number of taut cables, and the groups' verdicts."""

from __future__ import annotations

from ..io.output import ends_lines, verdict_text
from ..robot import column_format
from .result import DgpResult, GroupResult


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
    length, force = column_format(result.robot.length_unit, 4), column_format(result.robot.force_unit, 2)
    for k, c in enumerate(confs, start=1):
        e = c.rodrigues
        orientation = ["1"] + [f"{v:.4f}" for v in e] if e is not None else ["-"] * 4
        tensions = [force(t) if i in c.group else "0" for i, t in enumerate(c.tensions)]
        rows.append(
            [str(k), c.name] + [length(v) for v in c.position] + orientation + tensions + [">" if c.stable else "<>"]
        )
    title = (
        f"admissible configurations with nonnegative tensions: {len(confs)}"
        f" ({sum(c.stable for c in confs)} stable, Hr >)"
    )
    return [title] + (_aligned(header, rows, left=2) if rows else [])


def size_table(result: DgpResult) -> list[str]:
    """Counts per number of taut cables, with found versus expected in the complex field."""
    header = ["taut cables", "groups", "real", "admissible", "nonneg.", "feasible", "complex field", "proven complete"]
    rows = []
    for m in sorted({len(g.group) for g in result.groups}):
        gs = [g for g in result.groups if len(g.group) == m]
        counts = [sum(getattr(g, k) for g in gs) for k in ("real", "admissible", "nonnegative", "feasible")]
        field = "closed form" if m == 1 else _complex_field_cell(gs)
        proven = f"{sum(g.proven_complete for g in gs)}/{len(gs)}"
        rows.append([str(m), str(len(gs))] + [str(c) for c in counts] + [field, proven])
    return ["counts per number of taut cables"] + _aligned(header, rows)


def _complex_field_cell(groups: list[GroupResult]) -> str:
    """Found / expected over the solved groups, then what is special about the others (groups
    whose cables cannot reach are not solved in the complex field)."""
    solved = [g for g in groups if not g.unreachable]
    parts = []
    if solved:
        found, expected = sum(g.found or 0 for g in solved), sum(g.expected or 0 for g in solved)
        parts.append(f"{found}/{expected}" + ("" if all(g.complete for g in solved) else " INCOMPLETE"))
    special = [g for g in groups if g.special]
    if special:
        notes = []
        if any((g.finite or 0) < (g.expected or 0) for g in special):
            notes.append("fewer isolated solutions")
        singular = sum(g.singular or 0 for g in special)
        if singular:
            notes.append(f"{singular} singular, counted once")
        parts.append(f"(special: {', '.join(notes) or 'see below'})")
    if len(solved) < len(groups):
        unreachable = f"{len(groups) - len(solved)} unreachable"
        parts.append(f"({unreachable})" if solved else unreachable)
    return " ".join(parts)


def verdict_lines(result: DgpResult) -> list[str]:
    """One line when every group is proven complete, else one line per group that is not."""
    groups = result.groups
    missing = result.not_proven
    proven = len(groups) - len(missing)
    special = [f"  {g.name}: {line}" for g in groups for line in ends_lines(g)]
    if special:
        special = ["special robot: the paths' ends and the sets of solutions of positive dimension"] + special + [""]
    if not missing:
        return special + [
            f"verdict: every group proven complete ({proven} of {len(groups)}): no equilibrium is missing"
        ]
    width = max(len(g.name) for g in missing)
    return (
        special
        + [f"verdict: {proven} of {len(groups)} groups proven complete; not proven:"]
        + [f"  {g.name:<{width}}  {verdict_text(g)}" for g in missing]
    )
