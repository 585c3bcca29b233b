"""Solving an inverse problem: every solution, real ones first (IgpResult), and the DGP at a
real solution's lengths (IgpResult.check: would the robot settle there?).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Optional

import numpy as np

from .. import _core
from .problem import IgpProblem

FLAG_NAMES = {-2: "not admissible", -1: "negative tension", 0: "nonnegative tensions", 1: "feasible"}


def _complex(values: Any) -> np.ndarray:
    """The engine's [re, im] pairs (nested) as a complex array."""
    array = np.asarray(values, dtype=float)
    return array[..., 0] + 1j * array[..., 1]


@dataclass
class IgpSolution:
    """One potential configuration (complex in general; check `is_real`)."""

    position: np.ndarray
    rotation: np.ndarray
    quaternion: np.ndarray
    lengths: np.ndarray
    tensions: np.ndarray
    is_real: bool
    residual: float
    condition: Optional[float]
    mode: Optional[str]
    theta: Optional[complex]
    distance: Optional[float]
    flag: Optional[int]
    stable: Optional[bool]
    hessian_eigenvalues: Optional[np.ndarray]
    raw: dict = field(repr=False)

    @classmethod
    def from_engine(cls, d: dict) -> "IgpSolution":
        eq = d.get("equilibrium")
        flags = {"NotAdmissible": -2, "Admissible": -1, "NonnegativeTensions": 0, "Feasible": 1}
        theta = d.get("theta")
        return cls(
            position=_complex(d["position"]), rotation=_complex(d["rotation"]), quaternion=_complex(d["quaternion"]),
            lengths=_complex(d["lengths"]), tensions=_complex(d["tensions"]), is_real=bool(d["is_real"]),
            residual=float(d["residual"]), condition=d.get("condition"), mode=d.get("mode"),
            theta=None if theta is None else complex(theta[0], theta[1]), distance=d.get("distance"),
            flag=None if eq is None else flags[eq["flag"]], stable=None if eq is None else bool(eq["stable"]),
            hessian_eigenvalues=None if eq is None else np.asarray(eq["hessian_eigenvalues"]), raw=d,
        )


@dataclass
class IgpCheck:
    """The DGP at one solution's lengths (section 3.1: the robot may settle elsewhere)."""

    feasible: list[tuple[tuple[int, ...], np.ndarray, Optional[np.ndarray]]]
    assigned_found: bool
    unique: bool
    complete: bool


@dataclass
class IgpResult:
    problem: IgpProblem
    case: str
    expected: Optional[int]
    generic: Optional[int]
    solutions: list[IgpSolution]
    trivial: int
    paths_tracked: int
    complete: bool
    seed: int = 1

    @property
    def found(self) -> int:
        return len(self.solutions)

    @property
    def real(self) -> list[IgpSolution]:
        return [s for s in self.solutions if s.is_real]

    def summary(self) -> str:
        expected = "?" if self.expected is None else str(self.expected)
        text = (f"{self.case}: {self.found} of {expected} solutions in the complex field, {len(self.real)} real"
                + (f", {self.trivial} trivial (B_i = A_i) discarded" if self.trivial else ""))
        if self.expected is None and self.generic is not None:
            text += f" (no established count; {self.generic} at a random complex point of this family)"
        if not self.complete:
            text += "; INCOMPLETE: solutions are missing"
        return text

    def check(self, index: int, threads: Optional[int] = None) -> IgpCheck:
        """Solve the DGP at the lengths of real solution `index` (of `solutions`): every
        feasible equilibrium there, whether the assigned pose is among them and unique."""
        s = self.solutions[index]
        if not s.is_real:
            raise ValueError(f"solution {index + 1} is complex: only real solutions can be checked")
        p = self.problem
        doc = json.loads(_core.check_igp_json(p.a, p.b, p.g, p.load, json.dumps(s.raw), seed=self.seed, threads=threads))
        feasible = [(tuple(group), np.asarray(e["position"]), None if e["rotation"] is None else np.asarray(e["rotation"]))
                    for group, e in doc["feasible"]]
        return IgpCheck(feasible=feasible, assigned_found=doc["assigned_found"], unique=doc["unique"], complete=doc["complete"])


def solve_igp(problem: IgpProblem, seed: int = 1, threads: Optional[int] = None) -> IgpResult:
    """Every solution of the inverse problem, real ones first."""
    doc = json.loads(_core.solve_igp_json(problem.a, problem.b, problem.g, problem.load,
                                          json.dumps(problem.assignment), seed=seed, threads=threads))
    return IgpResult(
        problem=problem, case=doc["case"], expected=doc["expected"], generic=doc["generic"],
        solutions=[IgpSolution.from_engine(s) for s in doc["solutions"]], trivial=doc["trivial"],
        paths_tracked=doc["paths_tracked"], complete=doc["complete"], seed=seed,
    )
