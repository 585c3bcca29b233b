"""Inverse problems from Python and the CLI: thesis Table 4.1, independent checks of the
returned equilibria (lengths and force/moment balance recomputed with numpy), file errors."""

import json
import math

import numpy as np
import pytest
from conftest import EXAMPLES, THESIS_TABLES
from dgpsolver import igp_problem, read_igp, solve_igp
from dgpsolver.cli import main
from dgpsolver.igp import rotation_from_quaternion, rotation_from_rodrigues

TABLES = json.loads(THESIS_TABLES.read_text())


def check_equilibrium(problem, s):
    """Recompute lengths and balance of a real solution from the pose alone."""
    x, rot = s.position.real, s.rotation.real
    assert np.allclose(rot.T @ rot, np.eye(3), atol=1e-10)
    arms = (rot @ (problem.b - problem.g).T).T
    cables = problem.a - (x + arms)
    lengths = np.linalg.norm(cables, axis=1)
    assert np.allclose(lengths, s.lengths.real, rtol=1e-9)
    forces = s.tensions.real[:, None] * cables / lengths[:, None]
    scale = np.abs(s.tensions.real).sum() + np.linalg.norm(problem.load)
    assert np.linalg.norm(forces.sum(axis=0) + problem.load) < 1e-9 * scale
    moment = np.cross(arms, forces).sum(axis=0)
    assert np.linalg.norm(moment) < 1e-9 * scale * (1 + np.abs(arms).max())


def test_table_4_1_has_five_real_solutions_on_the_plane():
    problem = read_igp(EXAMPLES / "igp_table_4_1.toml")
    result = solve_igp(problem)
    assert result.complete and result.expected == 5 and result.found == 5
    assert result.proven_complete and result.certified == 5
    assert len(result.real) == TABLES["table_4_1"]["real_potential_solutions"]
    n = np.array(TABLES["table_4_1"]["n_times_sqrt6"]) / math.sqrt(6)
    for s in result.real:
        assert abs(n @ s.position.real - 3 / math.sqrt(6)) < 1e-9
        assert np.allclose(s.rotation.real, np.eye(3))
        assert s.residual < 1e-10
        check_equilibrium(problem, s)
        assert s.flag in (-1, 0, 1) and (s.flag == -1) == bool((s.tensions.real < 0).any())


def test_three_cables_with_position_assigned():
    problem = read_igp(EXAMPLES / "igp_3_cables_position.toml")
    result = solve_igp(problem)
    assert (result.expected, result.found) == (24, 24)
    for s in result.real:
        assert np.allclose(s.position.real, [3.0, 4.0, 7.0])
        check_equilibrium(problem, s)


def test_two_cable_cases_are_equilibria():
    t = TABLES["table_5_2"]
    for assign, count in [
        ({"theta_deg": 5, "mode": "I", "z": 9.0}, 2),
        ({"theta_deg": -3, "mode": "II", "x": 2.0}, 1),
        ({"plane_position": [5.0, 9.0]}, 8),
    ]:
        problem = igp_problem(t["a"], t["b"], t["load"], assign)
        result = solve_igp(problem)
        assert result.found == count, assign
        for s in result.real:
            check_equilibrium(problem, s)


def test_nearest_equilibrium_is_the_closest_stationary_point():
    t = TABLES["table_5_2"]
    result = solve_igp(igp_problem(t["a"], t["b"], t["load"], {"theta_deg": 5, "mode": "I", "nearest": [2.0, 9.0]}))
    distances = [s.distance for s in result.solutions if s.is_real]
    assert distances == sorted(distances)
    # Brute force along the equilibrium curve: points of it for x on a grid (theta and x)
    # and for z on a grid (theta and z), since the curve has branches steep in either.
    grid = []
    for v in np.linspace(-10, 20, 121):
        for key in ("x", "z"):
            r = solve_igp(igp_problem(t["a"], t["b"], t["load"], {"theta_deg": 5, "mode": "I", key: float(v)}))
            grid += r.real
    a1 = np.array(t["a"][0], dtype=float)
    frame_x = np.array(t["a"][1], dtype=float) - a1
    frame_x[2] = 0
    frame_x /= np.linalg.norm(frame_x)
    wanted = a1 + 2.0 * frame_x + 9.0 * np.array([0, 0, 1.0])
    brute = min(np.linalg.norm(s.position.real - wanted) for s in grid)
    assert distances[0] <= brute + 1e-9
    assert brute - distances[0] < 0.1


def test_rodrigues_and_quaternion_give_the_same_rotation():
    e = np.array([0.3, -0.2, 0.5])
    r = rotation_from_rodrigues(e)
    assert np.allclose(r.T @ r, np.eye(3)) and np.isclose(np.linalg.det(r), 1.0)
    assert np.allclose(r @ e, e)  # e is the axis
    angle = 2 * math.atan(np.linalg.norm(e))
    assert np.isclose(np.trace(r), 1 + 2 * math.cos(angle))
    assert np.allclose(rotation_from_quaternion(np.r_[1.0, e]), r)


def test_cli_json_and_check(tmp_path, capsys):
    t = TABLES["table_4_4"]
    path = tmp_path / "p.json"
    path.write_text(
        json.dumps({"a": t["a"], "b": t["b"], "load": t["load"], "assign": {"rodrigues": [0.05, -0.1, 0.02]}})
    )
    assert main(["igp", str(path), "--json", "--check"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["found"] == 1 and doc["expected"] == 1
    check = doc["solutions"][0]["check"]
    assert check["assigned_found"] is True and check["complete"] is True


@pytest.mark.parametrize(
    "assign, message",
    [
        ({"rotation": [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]}, "not a rotation matrix"),
        ({"rodrigues": [0, 0, 0], "planes": [{"normal": [0, 0, 0], "offset": 1}]}, "normal has zero length"),
        ({"rodrigues": [0, 0, 0], "planes": [{"normal": [0, 0, 1]}]}, "missing 'offset'"),
        ({"rodrigues": [0, 0, "x"]}, "not a number"),
        (
            {"position": [1, 2, 3], "line": {"point": [0, 0, 0], "direction": [0, 0, 1]}},
            "needs 3 assigned pose variables",
        ),
        ({"theta": 0.1, "mode": "III", "x": 1}, "mode must be"),
        ({"orientation": 1}, "unknown key 'orientation'"),
    ],
)
def test_bad_input_names_file_and_problem(tmp_path, capsys, assign, message):
    t = TABLES["table_4_4"]
    path = tmp_path / "bad.json"
    path.write_text(json.dumps({"a": t["a"], "b": t["b"], "load": t["load"], "assign": assign}))
    assert main(["igp", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and str(path) in err, err
    assert message in err, err


def test_missing_section_and_bad_toml(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text("a = [[0, 0, 0]]\nb = [[0, 0, 1]]\nload = [0, 0, 1]\n")
    assert main(["igp", str(path)]) == 2
    assert "missing 'assign'" in capsys.readouterr().err
    path.write_text("a = [[0, 0, 0]]\nb = = 1\n")
    assert main(["igp", str(path)]) == 2
    err = capsys.readouterr().err
    assert "not valid TOML" in err and "bad.toml:2:" in err


def special_problem(tmp_path, assign):
    """Table 4.4's robot with an assignment that makes the target special."""
    path = tmp_path / "special.toml"
    path.write_text(
        "a = [[0, 0, 0], [10, 0, 0], [0, 12, 0]]\nb = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n"
        f"load = [0, 0, 10]\n\n[assign]\n{assign}\n"
    )
    return path


def test_g_on_a_base_anchor_is_two_circles_of_poses_not_missing_solutions(tmp_path, capsys):
    # cable 1 then passes through G and carries the load alone (R b1 vertical, tension
    # +-10, cables 2 and 3 at zero tension), for every rotation about the vertical: two
    # circles, on which all 24 paths of the generic set end (the derivation is in
    # crates/dgp-core/tests/igp_special.rs)
    path = special_problem(tmp_path, "position = [0.0, 0.0, 0.0]")
    problem = read_igp(path)
    result = solve_igp(problem)
    assert result.complete and result.found == 0 and result.ends is not None
    assert not result.proven_complete, "sets of positive dimension: no proof"
    ends = result.ends
    assert (ends.paths, ends.isolated, ends.failed) == (24, 0, 0)
    assert [c.dimension for c in ends.positive_dimensional] == [1, 1]
    assert sum(c.paths for c in ends.positive_dimensional) == 24
    tensions = sorted(c.real_point.tensions.real[0] for c in ends.positive_dimensional)
    assert np.allclose(tensions, [-10.0, 10.0], atol=1e-9)
    for c in ends.positive_dimensional:
        check_equilibrium(problem, c.real_point)
        assert abs(abs(c.real_point.rotation.real[2, 0]) - 1) < 1e-12  # R b1 vertical
    assert main(["igp", str(path)]) == 0
    out = capsys.readouterr().out
    assert "of 24" not in out and "INCOMPLETE" not in out
    assert "a special target" in out and "2 set(s) of positive dimension (24 paths)" in out
    assert out.count("set of dimension 1") == 2 and "turns about the axis" in out
    assert main(["igp", str(path), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["ends"]["paths"] == 24 and len(doc["ends"]["positive_dimensional"]) == 2
    assert doc["proven_complete"] is False


def test_the_established_count_met_by_certified_distinct_solutions_is_proven(capsys):
    problem = read_igp(EXAMPLES / "igp_3_cables_position.toml")
    result = solve_igp(problem)
    assert result.expected == 24 and result.proven_complete
    assert result.certified == result.found == 24 and all(s.certified for s in result.solutions)
    assert "proven complete" in result.summary()
    # independent of the certificates: 24 pairwise distinct points, each of them a solution
    # (G where assigned; the real ones balanced, recomputed from the pose alone)
    poses = np.array([np.concatenate([s.position, s.rotation.ravel(), s.tensions]) for s in result.solutions])
    gaps = np.linalg.norm(poses[:, None, :] - poses[None, :, :], axis=2) + np.eye(24)
    assert gaps.min() > 1e-6
    for s in result.solutions:
        assert np.allclose(s.position, [3.0, 4.0, 7.0]) and s.residual < 1e-9
    for s in result.real:
        check_equilibrium(problem, s)
    assert main(["igp", str(EXAMPLES / "igp_3_cables_position.toml"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["proven_complete"] is True and doc["certified"] == 24
    assert all(s["certified"] for s in doc["solutions"])


def test_solutions_without_certificates_prove_nothing():
    # the planar cases' closed forms are not certified: complete by the polynomial's
    # degree, but not proven
    t = TABLES["table_5_2"]
    problem = igp_problem(t["a"], t["b"], t["load"], {"plane_position": [5.0, 9.0]})
    result = solve_igp(problem)
    assert result.complete and result.found == 8
    assert result.certified == 0 and not result.proven_complete
    assert "complete, not proven (0 of 8 certified)" in result.summary()


def test_the_identity_rotation_is_a_vertical_line_of_positions(tmp_path, capsys):
    # R = I: G under A3 with cable 3 vertical carries the load at any height
    path = special_problem(tmp_path, "rodrigues = [0.0, 0.0, 0.0]")
    result = solve_igp(read_igp(path))
    assert result.complete and result.found == 0 and not result.proven_complete
    [c] = result.ends.positive_dimensional
    assert c.dimension == 1 and "G moves along (0.000, 0.000" in c.moves
    assert np.allclose(c.real_point.position.real[:2], [0.0, 12.0], atol=1e-9)
    check_equilibrium(read_igp(path), c.real_point)
