"""The best robots of the real-solution search (examples/best_*_cables.txt): each file's
claimed count of real solutions is confirmed by a full solve, by parameter homotopy and by
the general (from scratch) solve."""

import re
from pathlib import Path

import numpy as np
import pytest

from dgpsolver import read_config, solve_taut

SINGULAR = 1e14  # condition number (dimensionless frame) beyond which realness is undecidable
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("best_*_cables.txt")), ids=lambda p: p.stem)
@pytest.mark.parametrize("method", ["parameter", "general"])
def test_claimed_real_count(path, method):
    claimed = int(re.search(r"(\d+) real solutions of", path.read_text()).group(1))
    # the seeds of the claims in the files (their confirmations all include 7 and 8)
    result = solve_taut(read_config(path).robot, method=method, seed=7 if method == "parameter" else 8)
    assert result.complete
    real = len(result.solutions.real())
    # A search that merges pairs ends close to a singular robot: a double root (condition
    # number ~1e17) is real to within double precision only, and its computed copy may keep
    # imaginary parts above the realness threshold. Such numerically singular solutions are
    # the only ones allowed to be undecided.
    sols = result.solutions
    undecided = int(np.sum(~sols.is_real & (sols.condition > SINGULAR)))
    assert real <= claimed <= real + undecided, f"{real} real, {undecided} numerically singular, {claimed} claimed"



def test_the_ill_conditioned_real_solutions_of_the_6_cable_record_are_all_real():
    # Its confirmation with seed 11 counted 39 real solutions of 40: the parameter homotopy
    # left one of the solutions of condition ~1e17 with an imaginary part, until end points
    # that double-precision Newton cannot bring to rounding level were polished in
    # double-double arithmetic.
    from dgpsolver import search as rs

    p = rs.reduce_robot(read_config(EXAMPLES / "best_6_cables.txt").robot)
    check = rs.confirm(6, p, seed=11)
    assert check.confirmed and check.real_parameter == check.real_general == 40
