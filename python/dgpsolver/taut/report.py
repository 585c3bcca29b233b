"""What `dgpsolver taut` prints: the text table of the real solutions, or one JSON document
(1-based cable numbers, complex values as {"re": [...], "im": [...]}, null for inf and nan).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..robot import column_format
from .solver import SolutionSet, TautResult


def _finite_or_none(x: float) -> float | None:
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
        out.append(
            {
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
                "multiplicity": int(sols.multiplicity[k]),
                "certified": bool(sols.certified[k]),
                "real_certified": bool(sols.real_certified[k]),
                "box_radius": _finite_or_none(sols.box_radius[k]),
                "position_radius": _finite_or_none(sols.position_radius[k]),
                "orientation_radius": _finite_or_none(sols.orientation_radius[k]),
                "tension_radius": _finite_or_none(sols.tension_radius[k]),
                "not_certified": sols.not_certified[k],
            }
        )
    return out


def result_json(result: TautResult) -> dict[str, Any]:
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
        "certified": result.certified,
        "proven_complete": result.proven_complete,
        "verdict": result.verdict,
        "solutions": _solutions_json(result.solutions, result.group),
        "zero_tension": _solutions_json(result.zero_tension, result.group),
    }


def certificate(certified: bool, real_certified: bool, multiplicity: int = 1) -> str:
    """The certificate column: "real" (proven to be a real solution), "box" (a unique
    solution proven in a small box, realness not proven), "2-fold" (a region proven to hold
    two solutions counted with multiplicity: a singular solution), "none"."""
    if certified and multiplicity > 1:
        return f"{multiplicity}-fold"
    return "real" if real_certified else "box" if certified else "none"


def table(
    title: str, sols: SolutionSet, group: Sequence[int], length_unit: float = 1.0, force_unit: float = 1.0
) -> list[str]:
    real = sols.real()
    length, force = column_format(length_unit, 4), column_format(force_unit, 2)
    header = ["conf", "x", "y", "z", "e1", "e2", "e3"] + [f"tau{i + 1}" for i in group] + ["residual", "certificate"]
    rows = []
    for k, e in enumerate(real.rodrigues):
        cells = [str(k + 1)]
        cells += [length(v) for v in real.position[k]]
        cells += [f"{v:.4f}" for v in e]
        cells += [force(v) for v in real.tensions[k]]
        cells.append(f"{real.residual[k]:.1e}")
        cells.append(certificate(bool(real.certified[k]), bool(real.real_certified[k]), int(real.multiplicity[k])))
        rows.append(cells)
    widths = [max([len(h)] + [len(r[c]) for r in rows]) for c, h in enumerate(header)]

    def line(cells: list[str]) -> str:
        return "  ".join(c.rjust(w) for c, w in zip(cells, widths))

    lines = [f"{title}: {len(real)}"]
    if rows:
        lines += [line(header)] + [line(r) for r in rows]
    return lines
