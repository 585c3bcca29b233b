"""Robots of very different scales: the load's point of application G far from the platform,
cables far longer than the spread of their anchors.

The model takes its moments about a point of the platform when G lies more than
FAR_LOAD_POINT (1e3) platform sizes away, so that no unknown is of G's size. The counts are
the generic ones (the robot is generic apart from where G is), and every real solution is
checked in 50-digit arithmetic against the thesis' equations about G itself, which the
engine no longer solves for such a robot."""

from __future__ import annotations

import itertools

import mpmath as mp
import numpy as np
import pytest
from conftest import EXAMPLES, exact_rotation
from dgpsolver import Robot, read_config, solve, solve_taut
from dgpsolver.dgp.tables import size_table

# the generic counts: solutions with every cable taut, and zero-tension ones of two cables
GENERIC = {2: (24, 16), 3: (156, 0), 4: (216, 0)}
FAR_LOAD_POINT = 1e3


def with_load_point(robot: Robot, g) -> Robot:
    return Robot(a=robot.a, b=robot.b, g=np.asarray(g, dtype=float), load=robot.load, lengths=robot.lengths)


def relative_errors(robot: Robot, group, position, quaternion, tensions):
    """Cable lengths, force and moment balance about G in the user's frame, each relative
    to the size of its terms, at 50 digits from the reported (double) values."""
    with mp.workdps(50):
        q = [mp.mpf(float(c.real)) for c in quaternion]
        norm = mp.sqrt(sum(c * c for c in q))
        rot = exact_rotation([c / norm for c in q])
        x = [mp.mpf(float(c.real)) for c in position]
        g = [mp.mpf(c) for c in robot.g]
        force = [mp.mpf(c) for c in robot.load]
        moment = [mp.mpf(0)] * 3
        lengths, force_size, moment_size = [], sum(abs(c) for c in force), mp.mpf(0)
        for k, i in enumerate(group):
            arm = [sum(rot[r, c] * (mp.mpf(robot.b[i][c]) - g[c]) for c in range(3)) for r in range(3)]
            d = [mp.mpf(robot.a[i][r]) - x[r] - arm[r] for r in range(3)]
            length = mp.sqrt(sum(c * c for c in d))
            lengths.append(abs(length - robot.lengths[i]) / robot.lengths[i])
            tau = mp.mpf(float(tensions[k].real))
            pull = [tau * c / length for c in d]
            force = [force[r] + pull[r] for r in range(3)]
            moment = [
                moment[r] + arm[(r + 1) % 3] * pull[(r + 2) % 3] - arm[(r + 2) % 3] * pull[(r + 1) % 3]
                for r in range(3)
            ]
            force_size += abs(tau)
            moment_size += abs(tau) * mp.sqrt(sum(c * c for c in arm))
        return (
            float(max(lengths)),
            float(mp.sqrt(sum(c * c for c in force)) / force_size),
            float(mp.sqrt(sum(c * c for c in moment)) / moment_size),
        )


def assert_real_solutions_solve_the_equations(robot: Robot, group, s) -> None:
    """At least one real solution, and each within 1e-7 of solving the thesis' equations
    (relative to their terms) in 50-digit arithmetic."""
    real = np.flatnonzero(s.is_real)
    assert len(real) > 0
    for k in real:
        worst = relative_errors(robot, group, s.position[k], s.quaternion[k], s.tensions[k])
        assert max(worst) < 1e-7, (group, k, worst)


@pytest.mark.parametrize("m", [2, 3, 4])
def test_a_load_point_1e8_from_the_platform_gets_every_solution_proven(m):
    robot = with_load_point(read_config(EXAMPLES / "table_5_3.txt").robot, [0.01, -0.02, 1e8])
    for group in itertools.combinations(range(4), m):
        report = solve_taut(robot, list(group))
        assert report.proven_complete, (group, report.verdict)
        assert (report.found, report.found_zero_tension) == GENERIC[m]
        assert_real_solutions_solve_the_equations(robot, group, report.solutions)


def test_the_two_formulations_agree_where_the_model_changes_its_reference_point():
    """G just inside and just outside FAR_LOAD_POINT platform sizes: one robot solved about
    G, the other about the platform's centroid; their equilibria differ by what the move of
    G by 2e-6 of its distance makes them differ, not by the change of formulation."""
    base = read_config(EXAMPLES / "table_5_2.txt").robot
    centre = np.mean(base.b, axis=0)
    size = max(np.linalg.norm(p - centre) for p in base.b)
    direction = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
    reports = [
        solve_taut(with_load_point(base, centre + (1 + side * 1e-6) * FAR_LOAD_POINT * size * direction), [0, 1])
        for side in (-1, 1)
    ]
    assert all(r.proven_complete and (r.found, r.found_zero_tension) == GENERIC[2] for r in reports)
    real = [r.solutions.position[r.solutions.is_real].real for r in reports]
    tensions = [r.solutions.tensions[r.solutions.is_real].real for r in reports]
    assert len(real[0]) == len(real[1]) > 0
    scale = float(np.mean(base.lengths)) + FAR_LOAD_POINT * size
    for p, t in zip(real[0], tensions[0]):
        k = int(np.argmin(np.linalg.norm(real[1] - p, axis=1)))
        assert np.linalg.norm(real[1][k] - p) < 1e-4 * scale
        assert np.allclose(tensions[1][k], t, rtol=1e-3, atol=1e-6 * np.abs(t).max())


def test_a_load_point_1e8_below_the_platform_hangs_stable():
    """The potential -F.G reaches its least value over the admissible poses (a compact set):
    there the platform hangs in a stable equilibrium, so one must be found and classified
    stable, as with G near the platform; its G lies below every base anchor along the load."""
    base = read_config(EXAMPLES / "table_5_3.txt").robot
    result = solve(with_load_point(base, [0.01, -0.02, 1e8]), sizes=[2, 3, 4])
    assert result.proven_complete
    stable = [c for c in result.configurations(1) if c.stable]
    assert stable, "no stable equilibrium"
    lowest = max(stable, key=lambda c: c.position[2])
    assert lowest.position[2] > 0.99e8 and np.all(lowest.tensions >= 0)
    assert np.all(np.asarray(lowest.hessian_eigenvalues) > 0)


def hanging(depth: float) -> Robot:
    """A 4-cable robot (anchors +-1 in the plane z = 0, platform +-0.3) with the lengths of
    a pose `depth` below its anchors: for depths of 1e3 and more the cables are nearly
    parallel, and the Jacobian's condition at every solution is about depth squared."""
    rng = np.random.default_rng(5)
    a = rng.uniform(-1, 1, (4, 3))
    a[:, 2] = 0
    b = rng.uniform(-0.3, 0.3, (4, 3))
    pose = np.array([0.1, -0.2, depth])
    return Robot(a, b, np.zeros(3), [0, 0, 1.0], np.linalg.norm(a - pose - b, axis=1))


@pytest.mark.parametrize(
    "depth, groups",
    [(1e3, [(1, 2)]), (1e4, list(itertools.combinations(range(4), 2)))],
    ids=["1e3, group 2-23", "1e4, every pair"],
)
def test_nearly_parallel_cables_are_a_generic_robot_with_every_solution_proven(depth, groups):
    # a generic robot whose paths are hard near the target, not a special one: the generic
    # counts, certified (the end game's tests of singular ends once took its ill-conditioned
    # roots for sets of solutions, and left these groups INCOMPLETE), and every real
    # solution a solution of the thesis' equations in 50-digit arithmetic
    robot = hanging(depth)
    for group in groups:
        report = solve_taut(robot, list(group))
        assert report.proven_complete and not report.special, (group, report.verdict)
        assert (report.found, report.found_zero_tension) == GENERIC[2]
        assert_real_solutions_solve_the_equations(robot, group, report.solutions)


def short_cable_robot(factor: float) -> Robot:
    """A 4-cable robot (anchors +-1, platform +-0.3) with cables `factor` times as long as
    its anchors' distances: they cannot reach each other's anchors."""
    rng = np.random.default_rng(5)
    a = rng.uniform(-1, 1, (4, 3))
    a[:, 2] = 0
    b = rng.uniform(-0.3, 0.3, (4, 3))
    return Robot(a, b, np.zeros(3), [0, 0, 1.0], factor * (1 + rng.uniform(size=4)))


def unreachable(robot: Robot, i: int, j: int) -> bool:
    """In a real pose A_i, B_i, B_j, A_j close a quadrilateral: no side is longer than the
    other three together. The pair cannot reach when one is."""
    sides = [
        np.linalg.norm(robot.a[i] - robot.a[j]),
        np.linalg.norm(robot.b[i] - robot.b[j]),
        robot.lengths[i],
        robot.lengths[j],
    ]
    return 2 * max(sides) > sum(sides)


def one_cable_far_longer() -> Robot:
    """Cable 2 1e3 times longer than where every pair reaches: it cannot be taut together
    with any other."""
    robot = short_cable_robot(0.5)
    lengths = np.array(robot.lengths)
    lengths[1] *= 1e3
    return Robot(robot.a, robot.b, robot.g, robot.load, lengths)


@pytest.mark.parametrize(
    "robot, solvable",
    [
        (short_cable_robot(1e-8), []),
        # at 0.2 the pairs 1-4 and 2-3 reach, the other four do not
        (short_cable_robot(0.2), ["2-14", "2-23"]),
        (one_cable_far_longer(), ["2-13", "2-14", "2-34", "3-134"]),
    ],
    ids=["cables 1e-8", "cables 0.2", "one cable 1e3 times longer"],
)
def test_cables_that_cannot_reach_give_no_real_configuration_proven_by_the_triangle_inequality(robot, solvable):
    # a group with a pair of cables that cannot reach has no equilibrium, whatever its
    # complex solutions: proven at once; the others are solved as ever
    result = solve(robot, sizes=[1, 2, 3, 4])
    assert result.complete and result.proven_complete
    solved = []
    for g in result.groups:
        if len(g.group) == 1:
            assert g.verdict == "proven complete (closed form)" and g.configurations
            continue
        if not any(unreachable(robot, i, j) for i, j in itertools.combinations(g.group, 2)):
            solved.append(g.name)
            assert not g.unreachable and g.finite == sum(GENERIC[len(g.group)]) and g.proven_complete, g.verdict
            continue
        i, j = (int(c) - 1 for c in g.unreachable.split(" cannot reach")[0].split()[1::2])
        assert {i, j} <= set(g.group) and unreachable(robot, i, j), g.unreachable
        assert g.proven_complete and not g.configurations and g.paths == 0
        assert g.verdict.startswith("proven: no real configuration (cables "), g.verdict
    assert solved == solvable
    # the size table counts the unreachable groups apart from the solved ones
    rows = {int(row.split()[0]): row for row in size_table(result)[2:]}
    for m in (2, 3, 4):
        skipped = sum(len(g.group) == m and g.name not in solved for g in result.groups)
        assert (f"{skipped} unreachable" in rows[m]) == (skipped > 0), rows[m]
        count = sum(len(g.group) == m and g.name in solved for g in result.groups) * GENERIC[m][0]
        assert (f" {count}/{count}" in rows[m]) == (count > 0), rows[m]


def test_cables_that_can_reach_are_solved_in_the_complex_field():
    # the same anchors with cables that every pair can reach: nothing is skipped
    robot = short_cable_robot(0.5)
    assert not any(unreachable(robot, i, j) for i, j in itertools.combinations(range(4), 2))
    for g in solve(robot, sizes=[2]).groups:
        assert not g.unreachable and g.proven_complete and g.finite == sum(GENERIC[2]), g.verdict
