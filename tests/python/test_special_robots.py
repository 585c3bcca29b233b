"""Special robots (symmetric frames, equal lengths, aligned anchors, similar hexagons)
against independent truth: Singular's exact count of the group's solutions with
multiplicity modulo a prime (bench/singular_peer.py, the system written apart from the
engine's model), and the equations checked here at the points reported on a set of
solutions of positive dimension. The generic counts are only upper bounds there: the
engine tracks every path to its end and says what the ends are."""

from __future__ import annotations

import re
import shutil
import sys
from fractions import Fraction

import numpy as np
import pytest
from conftest import EXAMPLES, ROOT
from dgpsolver import Robot, read_config, solve, solve_taut, track

sys.path.insert(0, str(ROOT / "bench"))
import singular_peer

SPECIAL = EXAMPLES / "special"

needs_singular = pytest.mark.skipif(
    shutil.which("Singular") is None, reason="Singular (scripts/install.sh installs it)"
)


def group_of(result, name):
    return next(g for g in result.groups if g.name == name)


def full_turns_degree(sets) -> int:
    """The degree in (x, q, lambda) of the curves reported as full turns of the platform
    about a vertical line: each is one curve through q and -q, a conic in q (linear in the
    cosine and sine of the half angle), of degree 4 when G moves on a circle (x quadratic in
    them) and 2 when G stays on the axis."""
    assert all("turns about" in c["moves"] for c in sets)
    return sum(2 if "G stays in place" in c["moves"] else 4 for c in sets)


def rotation(q: np.ndarray) -> np.ndarray:
    q0, q1, q2, q3 = q / np.linalg.norm(q)
    return np.array(
        [
            [q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
            [2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1)],
            [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3],
        ]
    )


@needs_singular
@pytest.mark.parametrize(
    "example, name, proven",
    [
        ("square_frame.txt", "3-123", True),
        ("square_frame.txt", "4-1234", True),
        ("square_equal_lengths.txt", "3-123", True),
        ("mirror_triangle.txt", "3-123", True),
    ],
)
def test_isolated_solutions_with_multiplicity_are_singulars_count(example, name, proven):
    robot = read_config(SPECIAL / example).robot
    cables = [int(c) - 1 for c in name.split("-")[1]]
    dim, poses = singular_peer.count(robot.a, robot.b, robot.g, robot.load, robot.lengths, cables)
    assert dim == 0 and poses < {3: 156, 4: 216}[len(cables)], "a special robot: fewer solutions than a generic one"
    g = group_of(solve(robot, sizes=[len(cables)]), name)
    assert g.special and g.paths == {3: 156, 4: 216}[len(cables)] and g.complete and g.failed == 0
    assert g.finite == poses, f"{g.finite} isolated solutions with multiplicity, Singular counts {poses}"
    assert g.finite + g.at_infinity + g.failed + sum(c["paths"] for c in g.positive_dimensional) == g.paths
    # never "N of M" against the generic count: the verdict says what the ends are
    assert not re.search(r"\(\d+/\d+\)", g.verdict) and "end points for" not in g.verdict, g.verdict
    assert g.proven_complete == proven, g.verdict
    if proven:
        assert g.verdict == "proven complete" and g.at_infinity == g.at_infinity_confirmed and g.failed == 0


@needs_singular
@needs_singular
def test_the_mirror_triangle_moved_at_the_rounding_level_is_still_complete():
    """The base anchors moved by 1e-15 relative, as rounding moves them: the paths to
    infinity (s ~ rho^(1/3), winding number 3) still end there, none failed, and the
    isolated solutions are Singular's count for the exact robot."""
    robot = read_config(SPECIAL / "mirror_triangle.txt").robot
    _, poses = singular_peer.count(robot.a, robot.b, robot.g, robot.load, robot.lengths, [0, 1, 2])
    rng = np.random.default_rng(1)
    for _ in range(4):
        a = robot.a * (1 + 1e-15 * rng.uniform(-1, 1, robot.a.shape))
        g = group_of(solve(Robot(a, robot.b, robot.g, robot.load, robot.lengths), sizes=[3]), "3-123")
        assert g.failed == 0 and g.complete and g.finite == poses == g.paths - g.at_infinity


def test_anchors_on_one_vertical_line_give_a_curve_of_equilibria_turning_about_it():
    robot = read_config(SPECIAL / "collinear_two_cables.txt").robot
    dim, _ = singular_peer.count(robot.a, robot.b, robot.g, robot.load, robot.lengths, [0, 1])
    assert dim == 1
    g = group_of(solve(robot, sizes=[2]), "2-12")
    assert g.isolated == 0 and g.failed == 0 and g.positive_dimensional
    # one set per curve: their degrees add up to Singular's
    degree = singular_peer.curve_degree(robot.a, robot.b, robot.g, robot.load, robot.lengths, [0, 1])
    assert full_turns_degree(g.positive_dimensional) == degree, (len(g.positive_dimensional), degree)
    assert g.complete and not g.proven_complete and "positive dimension" in g.verdict
    for c in g.positive_dimensional:
        assert c["dimension"] == 1
        axis = re.search(r"turns about the axis \(([^)]*)\)", c["moves"])
        assert axis, c["moves"]
        assert abs(abs(float(axis.group(1).split(",")[2])) - 1.0) < 1e-3, "the free rotation is about the vertical line"
        assert "tensions stay the same" in c["moves"]
        point = c["real_point"]
        assert point is not None
        x, r = np.array(point["position"]), rotation(np.array(point["quaternion"]))
        for i in range(2):
            d = robot.a[i] - x - r @ (robot.b[i] - robot.g)
            assert abs(np.linalg.norm(d) - robot.lengths[i]) < 1e-9 * robot.lengths[i]


@needs_singular
def test_equal_lengths_give_lines_of_tensions_at_fixed_poses_one_set_each():
    """The square robot with equal lengths, group 4-1234: at some poses the four cables'
    wrenches are dependent and the tensions are free along the dependence, a line of
    equilibria at a fixed pose. Each line is one set, whatever the end game's points on it:
    their number is Singular's degree of the solution set's 1-dimensional part (lines have
    degree 1, and a twin at -q), and at the real ones the wrench matrix, computed here from the pose alone, has
    rank 3 with the load in its range."""
    robot = read_config(SPECIAL / "square_equal_lengths.txt").robot
    # each line at q has its twin at -q: one set of poses
    lines = singular_peer.curve_degree(robot.a, robot.b, robot.g, robot.load, robot.lengths, [0, 1, 2, 3]) // 2
    g = group_of(solve(robot, sizes=[4]), "4-1234")
    assert g.complete and g.failed == 0 and not g.proven_complete
    assert len(g.positive_dimensional) == lines, (len(g.positive_dimensional), lines)
    assert g.finite + g.at_infinity + sum(c["paths"] for c in g.positive_dimensional) == g.paths
    real = [c["real_point"] for c in g.positive_dimensional if c["real_point"] is not None]
    assert real, "some of the square robot's lines of tensions lie at real poses"
    for c in g.positive_dimensional:
        assert c["dimension"] == 1 and c["moves"] == "G stays in place, the tensions change", c["moves"]
    for point in real:
        x, r = np.array(point["position"]), rotation(np.array(point["quaternion"]))
        columns = []
        for i in range(4):
            arm = r @ (robot.b[i] - robot.g)
            d = robot.a[i] - x - arm
            assert abs(np.linalg.norm(d) - robot.lengths[i]) < 1e-9 * robot.lengths[i]
            columns.append(np.concatenate([d, np.cross(x + arm, robot.a[i])]))
        wrenches = np.array(columns).T
        sigma = np.linalg.svd(wrenches, compute_uv=False)
        assert sigma[3] < 1e-9 * sigma[0] < sigma[2], sigma
        load = np.concatenate([robot.load, np.cross(x, robot.load)])
        multipliers = np.linalg.lstsq(wrenches, -load, rcond=None)[0]
        assert np.linalg.norm(wrenches @ multipliers + load) < 1e-9 * np.linalg.norm(load)


@needs_singular
def test_similar_hexagons_have_no_equilibrium_with_six_taut_cables():
    robot = read_config(SPECIAL / "similar_hexagons.txt").robot
    dim, poses = singular_peer.count(robot.a, robot.b, robot.g, robot.load, robot.lengths, list(range(6)))
    assert dim == -1 and poses == 0
    g = group_of(solve(robot, sizes=[6]), "6-123456")
    assert g.special and g.isolated == 0 and not g.positive_dimensional
    assert g.at_infinity == g.paths == 40 and g.failed == 0 and g.complete
    # every path's limit at infinity confirmed by the end game's estimates (winding number
    # 2: |s| down to the rounding of the data's square root), none judged by growth alone
    assert g.at_infinity_confirmed == 40 and g.proven_complete and g.verdict == "proven complete", g.verdict


@needs_singular
@pytest.mark.parametrize("seed", [1, 5, 6])
def test_limits_at_infinity_near_a_singular_point_are_confirmed_whatever_the_seed(seed):
    # a point of a map over the square frame: the 4 paths of group 3-124 that go to infinity
    # reach a singular point there, where double precision follows the end game's loops
    # down to one radius only; that loop's estimate and the growth exponent it explains
    # (s ~ rho^(m/c)) confirm each limit, whatever the seed: proven complete with
    # Singular's count of isolated solutions, never "152 of 156" or extra end points
    robot = read_config(SPECIAL / "square_frame.txt").robot
    lengths = [7.347368421052631, 7.3315789473684205, 7.9, 7.4]
    cables = [0, 1, 3]
    dim, poses = singular_peer.count(robot.a, robot.b, robot.g, robot.load, lengths, cables)
    assert (dim, poses) == (0, 152)
    robot = Robot(robot.a, robot.b, robot.g, robot.load, lengths)
    g = group_of(solve(robot, sizes=[3], seed=seed), "3-124")
    assert g.complete and g.special and g.failed == 0 and g.finite == poses, g.verdict
    assert g.at_infinity == g.at_infinity_confirmed == 156 - poses, g.verdict
    assert g.proven_complete and g.verdict == "proven complete", g.verdict


def test_track_follows_the_square_frames_stable_equilibrium_to_one_the_full_solve_finds():
    # a special robot along a trajectory: the motion ends at a stable feasible equilibrium
    # that the full solve at the final lengths (every group, through the end game) also finds
    robot = read_config(SPECIAL / "square_frame.txt").robot
    start, end = np.array(robot.lengths), np.array([7.0, 7.9, 7.5, 7.6])
    t = np.linspace(0.0, 1.0, 41)
    motion = track(robot, (t, start + np.outer(t, end - start)))
    assert motion.complete and [e.kind for e in motion.events] == ["start", "end"]
    final = Robot(robot.a, robot.b, robot.g, robot.load, end)
    stable = solve(final).configurations(min_flag=1)
    distances = [np.linalg.norm(c.position - motion.positions[-1]) for c in stable]
    nearest = stable[int(np.argmin(distances))]
    assert min(distances) < 1e-8 * np.mean(end)
    q = motion.quaternions[-1] * np.sign(motion.quaternions[-1] @ nearest.quaternion)
    assert np.allclose(q, nearest.quaternion, atol=1e-8)
    assert tuple(np.flatnonzero(motion.taut[-1])) == tuple(nearest.group)


@needs_singular
def test_the_taut_api_of_a_special_group_says_what_its_paths_ended_at_not_a_shortfall():
    # the square frame's cables 1-3: 152 isolated solutions (Singular), 4 paths at infinity;
    # the summary must not call the 4 missing from the generic 156 "INCOMPLETE"
    robot = read_config(SPECIAL / "square_frame.txt").robot
    _, poses = singular_peer.count(robot.a, robot.b, robot.g, robot.load, robot.lengths, [0, 1, 2])
    r = solve_taut(robot, [0, 1, 2])
    assert r.special and r.complete and r.found == poses == 152
    text = r.summary()
    assert "INCOMPLETE" not in text and "152 found" in text and text.endswith(f"verdict: {r.verdict}"), text


@needs_singular
@pytest.mark.parametrize(
    "shared,b,size",
    [
        # a bar platform with two cables at each end (B1 = B4, B2 = B3)
        ("platform", [[1, 0, 0], [-1, 0, 0], [-1, 0, 0], [1, 0, 0]], 2),
        # two cables from one winch point (A1 = A2)
        ("base", [[1, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0]], 3),
    ],
)
def test_anchors_shared_by_two_cables_give_singulars_counts_or_name_the_curves(shared, b, size):
    a = [[5, 5, 0], [-5, 5, 0], [-5, -5, 0], [5, -5, 0]]
    if shared == "base":
        a[1] = a[0]
    robot = Robot(a, b, [0, 0, -0.5], [0, 0, 10], [7.2, 7.6, 7.9, 7.4])
    result = solve(robot, sizes=[size])
    dimensions = []
    # from one winch: the groups with both its cables (the others are generic, and dense
    # for Singular: 5 s each)
    groups = [g for g in result.groups if shared == "platform" or {0, 1} <= set(g.group)]
    assert len(groups) == (6 if shared == "platform" else 2)
    for g in groups:
        dim, poses = singular_peer.count(robot.a, robot.b, robot.g, robot.load, robot.lengths, list(g.group))
        dimensions.append(dim)
        assert g.complete and g.failed == 0, (g.name, g.verdict)
        if dim == 0:
            assert g.finite == poses and g.proven_complete and not g.positive_dimensional, (g.name, g.verdict)
        else:
            # a pair of cables to one platform point, or from one winch: the platform turns
            # about the vertical line through that point, a curve of equilibria
            assert dim == 1 and g.positive_dimensional and not g.proven_complete, (g.name, g.verdict)
            assert all(c["dimension"] == 1 and "turns about" in c["moves"] for c in g.positive_dimensional)
            # one set per curve: their degrees add up to Singular's
            degree = singular_peer.curve_degree(robot.a, robot.b, robot.g, robot.load, robot.lengths, list(g.group))
            assert full_turns_degree(g.positive_dimensional) == degree, (g.name, g.positive_dimensional, degree)
    assert 0 in dimensions and (shared == "base" or 1 in dimensions)


def exact_multipliers(robot: Robot, cables: list[int]) -> list[Fraction]:
    """lambda_i = tau_i / rho_i of the pose at the identity rotation with G where the file puts
    it, from the force and moment balance in exact rationals (6 equations, solved by
    elimination on the normal equations and checked exactly)."""
    a = [[Fraction(float(v)) for v in robot.a[i]] for i in cables]
    b = [[Fraction(float(v)) for v in robot.b[i]] for i in cables]
    f = [Fraction(float(v)) for v in robot.load]
    g = [Fraction(float(v)) for v in robot.g]

    def cross(u, v):
        return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]

    # at R = I, x = G: d_i = A_i - B_i; sum lambda_i d_i = -F, sum lambda_i B_i x A_i = -G x F
    columns = [[a[k][r] - b[k][r] for r in range(3)] + cross(b[k], a[k]) for k in range(len(cables))]
    rhs = [-v for v in f] + [-v for v in cross(g, f)]
    n = len(cables)
    normal = [
        [sum(columns[i][r] * columns[j][r] for r in range(6)) for j in range(n)]
        + [sum(columns[i][r] * rhs[r] for r in range(6))]
        for i in range(n)
    ]
    for c in range(n):
        p = next(i for i in range(c, n) if normal[i][c] != 0)
        normal[c], normal[p] = normal[p], normal[c]
        for i in range(n):
            if i != c:
                factor = normal[i][c] / normal[c][c]
                normal[i] = [x - factor * y for x, y in zip(normal[i], normal[c])]
    lam = [normal[i][n] / normal[i][i] for i in range(n)]
    assert all(sum(lam[k] * columns[k][r] for k in range(n)) == rhs[r] for r in range(6)), "no equilibrium"
    return lam


@needs_singular
def test_a_constructed_double_root_is_listed_once_with_multiplicity_two_and_proven():
    """examples/special/double_root.txt (bench/double_root_robot.py): five cables in integer
    data whose equilibrium at the identity rotation, with G at the height where the Jacobian's
    determinant vanishes, is a double root. Singular gives the group's count and the local
    multiplicity at that pose (in a local ordering); the engine must list the pose once,
    with multiplicity 2 and a region proven to hold two solutions, and the group proven
    complete. G one unit lower keeps the pose an equilibrium, a simple one there."""
    robot = read_config(SPECIAL / "double_root.txt").robot
    cables = [0, 1, 2, 3, 4]
    lam = exact_multipliers(robot, cables)
    pose = [Fraction(float(v)) for v in robot.g] + [Fraction(1), Fraction(0), Fraction(0), Fraction(0)]
    args = (robot.a, robot.b, robot.g, robot.load, robot.lengths, cables)
    assert singular_peer.local_multiplicity(*args, pose + lam) == 2
    lower = np.array(robot.g) + [0, 0, 1]
    assert (
        singular_peer.local_multiplicity(
            robot.a,
            robot.b,
            lower,
            robot.load,
            robot.lengths,
            cables,
            [Fraction(float(v)) for v in lower] + pose[3:] + lam,
        )
        == 1
    )
    dim, poses = singular_peer.count(*args)
    assert dim == 0

    r = solve_taut(robot, cables)
    sols = r.solutions
    double = np.flatnonzero(sols.multiplicity > 1)
    assert len(double) == 1, sols.multiplicity
    k = double[0]
    assert sols.multiplicity[k] == 2 and sols.certified[k], sols.not_certified[k]
    # the listed point is the pose, within the region's radii
    assert np.all(np.abs(sols.position[k] - robot.g) <= sols.position_radius[k])
    assert np.allclose(sols.tensions[k], [float(v) * L for v, L in zip(lam, robot.lengths)], rtol=1e-6)
    assert sols.position_radius[k] < 1e-3 * np.mean(robot.lengths)
    assert int(np.sum(sols.multiplicity)) + len(r.zero_tension) == poses
    assert r.special and r.proven_complete and r.verdict == "proven complete", r.verdict
    assert "1 singular" in r.summary()

    g = group_of(solve(robot, sizes=[5]), "5-12345")
    assert (g.finite, g.isolated, g.singular, g.failed) == (poses, poses - 1, 1, 0)
    assert g.proven_complete and g.verdict == "proven complete"
    double = [c for c in g.configurations if c.multiplicity > 1]
    assert len(double) == 1 and double[0].certified and double[0].multiplicity == 2
