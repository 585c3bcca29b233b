"""Solving an inverse problem: every solution, real ones first (IgpResult), and the DGP at a
real solution's lengths (IgpResult.check: would the robot settle there?).

Any units: the engine solves the problem in its own dimensionless frame and gives positions,
lengths, tensions and distances back in the problem's units (`raw` holds the engine's
document, as --json prints it).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .. import _core
from ..engine import call, paths_heartbeat, seed_option, threads_option
from ..robot import finite_results
from .problem import IgpProblem

# Relative pose distance below which a DGP solution is the assigned pose (dgp-core igp::SAME_POSE).
SAME_POSE = 1e-6

FLAG_NAMES = {-2: "not admissible", -1: "negative tension", 0: "nonnegative tensions", 1: "feasible"}


def _complex(values: Any) -> np.ndarray:
    """The engine's [re, im] pairs (nested) as a complex array."""
    array = np.asarray(values, dtype=float)
    return np.asarray(array[..., 0] + 1j * array[..., 1])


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
    condition: float | None
    mode: str | None
    theta: complex | None
    distance: float | None
    flag: int | None
    stable: bool | None
    hessian_eigenvalues: np.ndarray | None
    raw: dict[str, Any] = field(repr=False)
    multiplicity: int = 1  # paths ending here at a special target (> 1: a singular solution)
    # proven: a box around it holds exactly one solution (Krawczyk's test; for a singular
    # one, `multiplicity` counted with multiplicity) and overlaps no other solution's box
    certified: bool = False

    @classmethod
    def from_engine(cls, d: dict[str, Any]) -> IgpSolution:
        """From the engine's document of one solution (in the problem's units)."""
        _check_finite(d)
        eq = d.get("equilibrium")
        flags = {"NotAdmissible": -2, "Admissible": -1, "NonnegativeTensions": 0, "Feasible": 1}
        theta = d.get("theta")
        return cls(
            position=_complex(d["position"]),
            rotation=_complex(d["rotation"]),
            quaternion=_complex(d["quaternion"]),
            lengths=_complex(d["lengths"]),
            tensions=_complex(d["tensions"]),
            is_real=bool(d["is_real"]),
            residual=float(d["residual"]),
            condition=d.get("condition"),
            mode=d.get("mode"),
            theta=None if theta is None else complex(theta[0], theta[1]),
            distance=d.get("distance"),
            flag=None if eq is None else flags[eq["flag"]],
            stable=None if eq is None else bool(eq["stable"]),
            hessian_eigenvalues=None if eq is None else np.asarray(eq["hessian_eigenvalues"]),
            raw=d,
            multiplicity=int(d.get("multiplicity", 1)),
            certified=bool(d.get("certified", False)),
        )


@dataclass
class IgpContinuum:
    """A set of solutions of positive dimension: a continuum of poses that all meet the
    assignment (`moves` says what moves along it), with a point reached by a path and a
    real point where one was found (None where some cable has zero length)."""

    dimension: int
    paths: int
    moves: str
    point: IgpSolution | None
    real_point: IgpSolution | None


@dataclass
class IgpEnds:
    """How every path of the generic set ended at a special target, where the generic count
    is only an upper bound: isolated solutions (`finite` with multiplicity, `isolated`
    distinct, `singular` of them singular), paths at infinity (`at_infinity_confirmed` by
    the end game's estimates), failed paths, and the sets of positive dimension."""

    paths: int
    finite: int
    isolated: int
    singular: int
    at_infinity: int
    at_infinity_confirmed: int
    failed: int
    first_failure: str | None
    positive_dimensional: list[IgpContinuum]

    @classmethod
    def from_engine(cls, d: dict[str, Any]) -> IgpEnds:
        def solution(s: dict[str, Any] | None) -> IgpSolution | None:
            return None if s is None else IgpSolution.from_engine(s)

        return cls(
            paths=int(d["paths"]),
            finite=int(d["finite"]),
            isolated=int(d["isolated"]),
            singular=int(d["singular"]),
            at_infinity=int(d["at_infinity"]),
            at_infinity_confirmed=int(d["at_infinity_confirmed"]),
            failed=int(d["failed"]),
            first_failure=d.get("first_failure"),
            positive_dimensional=[
                IgpContinuum(
                    dimension=int(c["dimension"]),
                    paths=int(c["paths"]),
                    moves=str(c["moves"]),
                    point=solution(c.get("point")),
                    real_point=solution(c.get("real_point")),
                )
                for c in d["positive_dimensional"]
            ],
        )

    def summary(self) -> str:
        """The ends in words, one line."""
        text = (
            f"a special target, every path of the generic set tracked to the end: {self.paths} paths, "
            f"{self.isolated} isolated solution(s) ({self.finite} with multiplicity, {self.singular} singular), "
            f"{self.at_infinity} at infinity ({self.at_infinity_confirmed} confirmed by the end game)"
        )
        if self.positive_dimensional:
            paths = sum(c.paths for c in self.positive_dimensional)
            text += f", {len(self.positive_dimensional)} set(s) of positive dimension ({paths} paths)"
        if self.failed:
            text += f", {self.failed} failed ({self.first_failure})"
        return text

    def continua_lines(self) -> list[str]:
        """One line per set of positive dimension: its dimension, paths, what moves, a real point."""
        lines = []
        for c in self.positive_dimensional:
            line = f"  set of dimension {c.dimension} ({c.paths} path(s)): {c.moves}"
            if c.real_point is not None:
                p = c.real_point
                position = ", ".join(f"{x.real:.6g}" for x in p.position)
                tensions = ", ".join(f"{t.real:.6g}" for t in p.tensions)
                line += f"; real point G = ({position}), tensions ({tensions})"
            lines.append(line)
        return lines


def _check_finite(d: dict[str, Any]) -> None:
    """A ValueError where an engine solution document's lengths or forces left the
    floating-point range."""
    for key, what in (("position", "position"), ("lengths", "cable length"), ("tensions", "tension")):
        finite_results(np.asarray(d[key], dtype=float), what)
    if d.get("distance") is not None:
        finite_results(float(d["distance"]), "distance")
    eq = d.get("equilibrium")
    if eq is not None:
        finite_results(np.asarray(eq["position"], dtype=float), "position")
        finite_results(np.asarray(eq["tensions"], dtype=float), "tension")


@dataclass
class IgpCheck:
    """The DGP at one solution's lengths (section 3.1: the robot may settle elsewhere).

    feasible: (group, position of G, rotation) of every feasible equilibrium there;
    assigned_found: the assigned pose is an equilibrium found by the DGP (feasible or not);
    assigned_feasible: it is one of the feasible equilibria; unique: it is the only one;
    complete: every group of the DGP was solved completely.
    """

    feasible: list[tuple[tuple[int, ...], np.ndarray, np.ndarray | None]]
    assigned_found: bool
    unique: bool
    complete: bool
    assigned_feasible: bool = False

    @property
    def verdict(self) -> str:
        """What the check says of the assigned pose, in words."""
        if self.unique:
            return "the only feasible equilibrium"
        if self.assigned_feasible:
            return "feasible, with other feasible equilibria"
        if self.assigned_found:
            return "an equilibrium found by the DGP, but not a feasible one"
        return "not found by the DGP"


@dataclass
class IgpResult:
    problem: IgpProblem
    case: str
    expected: int | None
    generic: int | None
    solutions: list[IgpSolution]
    trivial: int
    paths_tracked: int
    complete: bool
    seed: int = 1
    ends: IgpEnds | None = None  # at a special target: what every path's end is
    # proven that none is missing: an established count met by certified, distinct solutions
    # (or, at a special target, every path finished and every finite end certified)
    proven_complete: bool = False

    @property
    def certified(self) -> int:
        """Solutions proven (`IgpSolution.certified`)."""
        return sum(s.certified for s in self.solutions)

    @property
    def found(self) -> int:
        return len(self.solutions)

    @property
    def real(self) -> list[IgpSolution]:
        return [s for s in self.solutions if s.is_real]

    def summary(self) -> str:
        expected = "?" if self.expected is None else str(self.expected)
        text = f"{self.case}: {self.found} of {expected} solutions in the complex field, {len(self.real)} real" + (
            f", {self.trivial} trivial (B_i = A_i) discarded" if self.trivial else ""
        )
        if self.ends is not None:
            # the generic count is an upper bound here: say what the ends are, not "N of M"
            text = f"{self.case}: {self.found} solution(s) in the complex field, {len(self.real)} real" + (
                f", {self.trivial} trivial (B_i = A_i) discarded" if self.trivial else ""
            )
            text += f"; {self.ends.summary()}"
            if not self.complete:
                text += f"; INCOMPLETE: {self.ends.failed} path(s) not finished"
            return text + self._proof()
        if self.expected is None and self.generic is not None:
            text += f" (no established count; {self.generic} at a random complex point of this family)"
        if not self.complete:
            text += "; INCOMPLETE: solutions are missing"
        return text + self._proof()

    def _proof(self) -> str:
        """What the certificates prove, in words."""
        if self.proven_complete:
            return "; proven complete (every solution certified)"
        if self.found and self.complete:
            return f"; complete, not proven ({self.certified} of {self.found} certified)"
        return ""

    def check(
        self, index: int, threads: int | None = None, progress: Callable[[int, int], None] | None = None
    ) -> IgpCheck:
        """Solve the DGP at the lengths of real solution `index` (of `solutions`): every
        feasible equilibrium there, whether the assigned pose is among them and unique.
        progress: as for solve_igp."""
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(self.solutions):
            raise ValueError(f"invalid option: solution index {index!r}, there are {len(self.solutions)} solutions")
        s = self.solutions[index]
        if not s.is_real:
            raise ValueError(f"solution {index + 1} is complex: only real solutions can be checked")
        p = self.problem
        handle = _core.Progress()
        doc = call(
            _core.check_igp,
            p,
            s.raw,
            seed=self.seed,
            threads=threads_option(threads),
            handle=handle,
            heartbeat=paths_heartbeat(progress, handle),
        )
        feasible = [
            (
                tuple(group),
                finite_results(np.asarray(e["position"]), "position"),
                None if e["rotation"] is None else np.asarray(e["rotation"]),
            )
            for group, e in doc["feasible"]
        ]
        return IgpCheck(
            feasible=feasible,
            assigned_found=doc["assigned_found"],
            unique=doc["unique"],
            complete=doc["complete"],
            assigned_feasible=_assigned_feasible(s.raw, doc, p.cables),
        )


def _assigned_feasible(solution: dict[str, Any], check: dict[str, Any], cables: int) -> bool:
    """Whether a feasible equilibrium of the check's full group is the assigned pose (the
    engine's test: pose distance below SAME_POSE, lengths relative to the mean cable length)."""
    x0 = np.array([c[0] for c in solution["position"]])
    r0 = np.array([[c[0] for c in row] for row in solution["rotation"]])
    scale = float(np.mean([c[0] for c in solution["lengths"]]))
    for group, e in check["feasible"]:
        if len(group) != cables or e["rotation"] is None:
            continue
        dx = float(np.linalg.norm(np.asarray(e["position"]) - x0)) / scale
        dr = float(np.linalg.norm(np.asarray(e["rotation"]) - r0))
        if dx < SAME_POSE and dr < SAME_POSE:
            return True
    return False


def solve_igp(
    problem: IgpProblem,
    seed: int = 1,
    threads: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> IgpResult:
    """Every solution of the inverse problem, real ones first. threads: as for
    dgpsolver.solve (counts above the cores are cut to them); progress(done, total): called
    every second or so while the engine runs, with the paths tracked and planned so far. A
    signal (Ctrl-C) cancels the engine's solve, which returns within about one path's time.
    Raises ValueError for an invalid problem or option."""
    seed = seed_option(seed)
    handle = _core.Progress()
    doc = call(
        _core.solve_igp,
        problem,
        problem.assignment,
        seed=seed,
        threads=threads_option(threads),
        handle=handle,
        heartbeat=paths_heartbeat(progress, handle),
    )
    return IgpResult(
        problem=problem,
        case=doc["case"],
        expected=doc["expected"],
        generic=doc["generic"],
        solutions=[IgpSolution.from_engine(s) for s in doc["solutions"]],
        trivial=doc["trivial"],
        paths_tracked=doc["paths_tracked"],
        complete=doc["complete"],
        seed=seed,
        ends=None if doc.get("ends") is None else IgpEnds.from_engine(doc["ends"]),
        proven_complete=bool(doc.get("proven_complete", False)),
    )
