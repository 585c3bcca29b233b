"""The generic numbers of solutions Python holds (dgpsolver.counts) are the engine's: each
of its solves reports them for its group."""

from __future__ import annotations

from conftest import EXAMPLES
from dgpsolver import read_config, solve_taut
from dgpsolver.counts import GENERIC_COUNTS, NONZERO_TENSION_COUNTS
from dgpsolver.dgp.result import unsolved_group
from dgpsolver.search import EXPECTED


def test_the_generic_counts_are_the_engines(dgp_solved):
    reported = {
        len(g.group): (g.expected, g.expected_zero_tension) for g in dgp_solved("table_5_4").groups if len(g.group) > 1
    }
    six = solve_taut(read_config(EXAMPLES / "best_6_cables.txt").robot)  # 40 paths
    reported[6] = (six.expected, six.expected_zero_tension)
    assert reported == GENERIC_COUNTS


def test_every_use_reads_the_same_counts():
    assert EXPECTED == NONZERO_TENSION_COUNTS == {m: c[0] for m, c in GENERIC_COUNTS.items()}
    for m, (expected, zero_tension) in GENERIC_COUNTS.items():
        group = unsolved_group(range(m))
        assert (group.expected, group.expected_zero_tension) == (expected, zero_tension)
