"""Robots with many real equilibria: Dietmaier's algorithm (thesis sections 2.3 and 4.3).

The parameters of an all-taut m-cable robot, in the reduced frame of thesis section 4.3.1
(see `dgp_core::realsearch`), are moved step by step so that a pair of complex-conjugate
DGP solutions comes together, merges into a double real root and splits into two real
solutions, while the real solutions already found are kept apart. Each step solves the
linear programme (2.38) (or (2.39), to push a new real pair apart) with HiGHS, updates the
parameters and re-solves every solution by Newton's method from the predicted points; when
Newton fails it falls back to a full parameter-homotopy solve.

    >>> from dgpsolver.search import search, confirm
    >>> run = search(3, budget=200, seed=1)
    >>> run.best_real, confirm(3, run.best_p).real

Distances (2.25)/(2.26) use the pose part (x, q) of the solutions: the position of G and
the unit quaternion, both dimensionless in the reduced frame (rho_1 = 1).

The modules, each importing only those above it:

    reduced       the reduced parameter vector p (4.54) and its robot
    solutions     full solves at p; real, distinct and conjugate solutions
    distances     S_h (2.25), D_rs (2.26) and their gradients; the real pairs
    sensitivity   dz/dP, Newton's method and the split of a merged pair (the engine's)
    lp            the linear programmes of a step (HiGHS)
    starts        random and near-parallel start robots
    state         SearchOptions, SearchState and the checkpoint file
    step          Search: one iteration of the algorithm
    run           search, search_many, search_chain
    confirmation  confirm and fragility
    report        the files of `dgpsolver search -o DIR`
    cli           `dgpsolver search` (not imported here)
"""

from .confirmation import Confirmation, Fragility, confirm, fragility
from .distances import (
    distance_gradient,
    imaginary_distance,
    imaginary_gradient,
    real_distance,
    real_pairs,
    real_separation,
    smooth_distance,
)
from .lp import COORDINATE_BOUND, LENGTH_BOUNDS, lp_step, parameter_bounds
from .reduced import parameter_count, reduce_robot, reduced_robot, thesis_frame
from .report import config_text, plot_history, real_table
from .run import SearchRun, search, search_chain, search_many
from .sensitivity import newton, sensitivities, split_pair
from .solutions import (
    EXPECTED,
    POSE,
    SAME,
    all_distinct,
    complete_solution_set,
    conjugate_pairs,
    pose_distance,
    pose_distance_matrix,
    real_mask,
    solution_vectors,
)
from .starts import PARALLEL_HEIGHT, PARALLEL_PERTURBATION, near_parallel_robot, near_parallel_start, random_start
from .state import SearchOptions, SearchState, load_state, new_state, save_state
from .step import Search

__all__ = [
    "COORDINATE_BOUND",
    "EXPECTED",
    "LENGTH_BOUNDS",
    "PARALLEL_HEIGHT",
    "PARALLEL_PERTURBATION",
    "POSE",
    "SAME",
    "Confirmation",
    "Fragility",
    "Search",
    "SearchOptions",
    "SearchRun",
    "SearchState",
    "all_distinct",
    "complete_solution_set",
    "config_text",
    "confirm",
    "conjugate_pairs",
    "distance_gradient",
    "fragility",
    "imaginary_distance",
    "imaginary_gradient",
    "load_state",
    "lp_step",
    "near_parallel_robot",
    "near_parallel_start",
    "new_state",
    "newton",
    "parameter_bounds",
    "parameter_count",
    "plot_history",
    "pose_distance",
    "pose_distance_matrix",
    "random_start",
    "real_distance",
    "real_mask",
    "real_pairs",
    "real_separation",
    "real_table",
    "reduce_robot",
    "reduced_robot",
    "save_state",
    "search",
    "search_chain",
    "search_many",
    "sensitivities",
    "smooth_distance",
    "solution_vectors",
    "split_pair",
    "thesis_frame",
]
