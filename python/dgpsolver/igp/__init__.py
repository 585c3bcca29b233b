"""`dgpsolver igp`: inverse geometrico-static problems (thesis sections 3.1, 4.1).

problem  the input file (format in its docstring) and IgpProblem
solver   solve_igp, IgpResult with its solutions and check (IgpEnds at a special target)
cli      the command line (not imported here)
"""

from .problem import IgpProblem, igp_problem, read_igp, rotation_from_quaternion, rotation_from_rodrigues
from .solver import FLAG_NAMES, IgpCheck, IgpContinuum, IgpEnds, IgpResult, IgpSolution, solve_igp

__all__ = [
    "FLAG_NAMES",
    "IgpCheck",
    "IgpContinuum",
    "IgpEnds",
    "IgpProblem",
    "IgpResult",
    "IgpSolution",
    "igp_problem",
    "read_igp",
    "rotation_from_quaternion",
    "rotation_from_rodrigues",
    "solve_igp",
]
