"""dgpsolver: every geometrico-static equilibrium of an under-constrained cable-driven parallel robot.

    >>> from dgpsolver import Robot, solve_taut
    >>> result = solve_taut(Robot.from_json("examples/table_5_2.json"))
    >>> print(result.summary())

    >>> from dgpsolver import read_config, solve
    >>> cfg = read_config("examples/table_5_3.txt")
    >>> result = solve(cfg.robot)             # every group of taut cables
    >>> result.configurations(min_flag=0)     # admissible, nonnegative tensions

Design studies (thesis section 5.2): `dgpsolver.study.run_study`.
Robots with the most real equilibria (thesis section 4.3): `dgpsolver.search.search`.
Where a robot is ambiguous, over a grid of two cable lengths: `dgpsolver.map_robot`.

The layers, each importing only from those above it (tests/python/test_layout.py checks it):

    base      robot (Robot and its file), _core (the compiled engine, Rust dgp-core),
              errors (exit codes), protocols (what the writers read of a result),
              counts (the generic numbers of solutions), pools (where a study's or a map's
              solves run), arguments (the options several subcommands share)
    plotting  pictures: matplotlib drawings of configurations and tracks, interactive HTML views
    io        io.config (input files of `solve`), io.output (its output folder, result.json)
    features  taut, dgp (`dgpsolver solve`: every group; named after the problem because
              `dgpsolver.solve` is the function), igp, search, study, map, motion (`dgpsolver track`;
              named apart from the function `dgpsolver.track`), examples (the bundled examples)
    cli       cli (the `dgpsolver` command), built from each feature's own cli.py

`dgpsolver.realsearch` is the former name of `dgpsolver.search`.
"""

# First, before the imports below (a second or more): the `dgpsolver` program's signal
# handlers and standard streams (errors.at_program_start).
from .errors import at_program_start

at_program_start()

from . import realsearch, search, study  # noqa: F401  (dgpsolver.search and the former name, once imported)
from ._core import __version__
from .dgp import Configuration, DgpResult, FamilyStarts, GroupResult, cable_groups, family_starts, group_name, solve
from .igp import IgpProblem, IgpResult, igp_problem, read_igp, solve_igp
from .io.config import RunConfig, read_config
from .map import MapResult, map_robot
from .motion import TrackResult, track
from .robot import Robot
from .taut import METHODS, SolutionSet, TautResult, solve_taut

__all__ = [
    "METHODS",
    "Configuration",
    "DgpResult",
    "FamilyStarts",
    "GroupResult",
    "IgpProblem",
    "IgpResult",
    "MapResult",
    "Robot",
    "RunConfig",
    "SolutionSet",
    "TautResult",
    "TrackResult",
    "__version__",
    "cable_groups",
    "family_starts",
    "group_name",
    "igp_problem",
    "map_robot",
    "read_config",
    "read_igp",
    "solve",
    "solve_igp",
    "solve_taut",
    "study",
    "track",
]
