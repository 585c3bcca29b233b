"""The best robots of the real-solution search (examples/best_*_cables.txt): each file's
claimed count of real solutions is confirmed by a full solve, by parameter homotopy and by
the general (from scratch) solve."""

import re

import numpy as np
import pytest
from conftest import EXAMPLES
from dgpsolver import read_config, solve_taut

SINGULAR = 1e14  # condition number (dimensionless frame) beyond which realness is undecidable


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


def test_the_5_cable_record_has_both_roots_of_its_pair_through_infinity():
    # Two real roots of tensions ~1.4e5 times the load and opposite signs, 5.5e-5 apart in
    # position: affine condition ~1e21, their paths both ended on A. Found and proven by an
    # independent 150-digit Newton's method with a Kantorovich test (the figures below);
    # the engine finds B in the chart where the tensions are projective.
    result = solve_taut(read_config(EXAMPLES / "best_5_cables.txt").robot)
    assert result.proven_complete, result.verdict
    real = result.solutions.real()
    assert len(real) == 82 and bool(np.all(real.real_certified))
    a = {"x": [0.78016, 1.07747, -0.25781], "tau1": -144644}
    b = {"x": [0.780216, 1.077449, -0.257800], "tau": [144743, 105145, -110693, -61474, -78491]}
    near_a = np.flatnonzero(np.all(np.abs(real.position.real - a["x"]) < 1e-5, axis=1))
    near_b = np.flatnonzero(np.all(np.abs(real.position.real - b["x"]) < 2e-6, axis=1))
    assert len(near_a) == len(near_b) == 1 and near_a[0] != near_b[0]
    # the tensions are as sensitive as the condition says: 1e-4 relative to the data's rounding
    assert abs(real.tensions[near_a[0], 0].real / a["tau1"] - 1) < 1e-4
    assert np.allclose(real.tensions[near_b[0]].real, b["tau"], rtol=1e-4)


def test_the_listing_of_the_5_cable_record_tells_its_pair_apart():
    rows = [
        line.split()
        for line in (EXAMPLES / "best_5_cables.txt").read_text().splitlines()
        if re.match(r"#\s+\d+\s+-?\d+\.\d+\s", line)
    ]
    assert len(rows) == 82 and len({tuple(r[2:]) for r in rows}) == 82
    tau1 = sorted(float(r[8]) for r in rows if abs(float(r[8])) > 1e5)
    assert len(tau1) == 2 and tau1[0] < 0 < tau1[1]
