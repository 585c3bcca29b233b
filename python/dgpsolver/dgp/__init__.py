"""`dgpsolver solve`: the whole direct geometrico-static problem (DGP, thesis section 5.1),
every group of taut cables.

    >>> from dgpsolver import Robot, solve
    >>> result = solve(Robot.from_json("examples/table_5_3.json"))
    >>> for conf in result.configurations(min_flag=0): ...

    solver   solve, cable_groups, family_starts
    result   Configuration, GroupResult, DgpResult (result.json and the output folder)
    tables   the command's text tables
    cli      the command line (not imported here)

The package is named after the problem, not the command: `dgpsolver.solve` is the function,
and a package cannot hold both a function and a submodule under one name.
"""

from .result import FLAG_NAMES, Configuration, DgpResult, GroupResult, group_name, result_from_document
from .solver import FamilyStarts, Progress, cable_groups, family_starts, solve

__all__ = [
    "FLAG_NAMES",
    "Configuration",
    "DgpResult",
    "FamilyStarts",
    "GroupResult",
    "Progress",
    "cable_groups",
    "family_starts",
    "group_name",
    "result_from_document",
    "solve",
]
