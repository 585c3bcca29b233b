"""Any units: the same robot in units scaled by 1e-150 ... 1e150 gives the same poses scaled,
the same tensions scaled and the same classification; magnitudes whose results cannot be
represented are refused with one line naming the file and the field."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import EXAMPLES, solve_once
from dgpsolver import Robot, igp_problem, read_config, read_igp, solve, solve_igp, solve_taut
from dgpsolver.cli import main
from dgpsolver.robot import MAX_MAGNITUDE, norm

SCALES = [1e-150, 1e-75, 1e-20, 1e20, 1e75, 1e150]


def scaled(robot: Robot, length: float = 1.0, force: float = 1.0) -> Robot:
    return Robot(
        a=robot.a * length,
        b=robot.b * length,
        g=robot.g * length,
        load=robot.load * force,
        lengths=robot.lengths * length,
    )


def assert_same_result(reference, result, length: float, force: float) -> None:
    size = float(np.max(reference.robot.lengths))
    load = norm(reference.robot.load)
    assert [g.name for g in result.groups] == [g.name for g in reference.groups]
    for ref, got in zip(reference.groups, result.groups):
        assert (got.found, got.complete, got.real) == (ref.found, ref.complete, ref.real), ref.name
        assert [c.flag for c in got.configurations] == [c.flag for c in ref.configurations], ref.name
        assert [c.stable for c in got.configurations] == [c.stable for c in ref.configurations], ref.name
        for c, d in zip(ref.configurations, got.configurations):
            assert np.all(np.isfinite(d.position)) and np.all(np.isfinite(d.tensions))
            np.testing.assert_allclose(d.position / length, c.position, rtol=0, atol=1e-9 * size)
            np.testing.assert_allclose(
                d.tensions / force, c.tensions, rtol=0, atol=1e-9 * load * (1 + np.abs(c.tensions).max() / load)
            )
            if c.rotation is not None:
                np.testing.assert_allclose(d.rotation, c.rotation, rtol=0, atol=1e-9)
                np.testing.assert_allclose(d.hessian_eigenvalues, c.hessian_eigenvalues, rtol=1e-6, atol=1e-9)


@pytest.fixture(scope="module")
def table_5_3():
    robot = read_config(EXAMPLES / "table_5_3.txt").robot
    return robot, solve_once(robot)


@pytest.mark.parametrize("length", SCALES)
def test_lengths_in_any_unit_give_the_same_equilibria_scaled(table_5_3, length):
    robot, reference = table_5_3
    assert_same_result(reference, solve(scaled(robot, length=length)), length, 1.0)


@pytest.mark.parametrize("force", SCALES)
def test_loads_in_any_unit_give_the_same_equilibria_scaled(table_5_3, force):
    robot, reference = table_5_3
    assert_same_result(reference, solve(scaled(robot, force=force)), 1.0, force)


def test_both_units_at_once_and_the_thesis_classification(table_5_3):
    robot, reference = table_5_3
    result = solve(scaled(robot, length=1e160, force=1e-200))
    assert_same_result(reference, result, 1e160, 1e-200)
    confs = result.configurations(min_flag=0)
    assert len(confs) == 6 and sum(c.stable for c in confs) == 2  # Table 5.3: six, two of them stable


def test_table_5_4_with_a_huge_load_is_refused_in_one_line(tmp_path, capsys):
    text = (EXAMPLES / "table_5_4.txt").read_text().replace("Load: 0, 0, 10", "Load: 0, 0, 1.7e308")
    path = tmp_path / "huge_load.txt"
    path.write_text(text)
    assert main(["solve", str(path), "--quiet", "-o", str(tmp_path / "out")]) == 2
    out, err = capsys.readouterr()
    line = next(i for i, t in enumerate(text.splitlines(), 1) if t.startswith("Load:"))
    assert out == "" and err.count("\n") == 1
    assert err.startswith(f"dgpsolver: error: {path}:{line}: load: ") and "larger than 1e+300" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["huge_load.txt"]


def test_table_5_4_with_a_load_near_the_limit_keeps_its_thirteen_configurations(tmp_path, capsys):
    text = (EXAMPLES / "table_5_4.txt").read_text().replace("Load: 0, 0, 10", "Load: 0, 0, 1e299")
    path = tmp_path / "large_load.txt"
    path.write_text(text)
    assert main(["solve", str(path), "--quiet", "-o", str(tmp_path / "out")]) == 0
    assert main(["solve", str(EXAMPLES / "table_5_4.txt"), "--quiet", "-o", str(tmp_path / "reference")]) == 0
    capsys.readouterr()
    for group in solve_once(read_config(EXAMPLES / "table_5_4.txt").robot).groups:
        rows = (tmp_path / "out" / group.name / "RealSols").read_text().split()
        assert not {"inf", "-inf", "nan"} & {v.lower() for v in rows}, group.name
    totals = [(tmp_path / d / "Summary").read_text().splitlines()[-1] for d in ("out", "reference")]
    assert totals[0] == totals[1] and totals[0].split()[3:5] == ["13", "4"]


def test_table_5_2_with_a_tiny_load_has_finite_one_cable_files(tmp_path, capsys):
    text = (EXAMPLES / "table_5_2.txt").read_text().replace("Load: 0, 0, 10", "Load: 0, 0, 1e-200")
    path = tmp_path / "tiny_load.txt"
    path.write_text(text)
    assert main(["solve", str(path), "--quiet", "-o", str(tmp_path / "out")]) == 0
    capsys.readouterr()
    reference = solve_once(read_config(EXAMPLES / "table_5_2.txt").robot)
    for name in ("1-1", "1-2"):
        fields = (tmp_path / "out" / name / "RealSols").read_text().split()
        assert fields and all(math.isfinite(float(v)) for v in fields)
        expected = reference.group(name).configurations[0]
        assert int(fields[0]) == expected.flag
        np.testing.assert_allclose([float(v) for v in fields[1:4]], expected.position, rtol=1e-10)


@pytest.mark.parametrize(
    "field,value,message",
    [
        ("a", [[0, 0, 0], [10, 0, 0], [0, 1e301, 0]], "a: a coordinate of A3 is 1e+301, larger than 1e+300"),
        ("lengths", [5e300, 1e305, 5e300], "lengths: the length of cable 2 is 1e+305"),
        ("load", [0, 0, 2e300], "load: a component of the load is 2e+300"),
        ("load", [0, 0, 1e-305], "load: |load| is 1e-305, smaller than 1e-300"),
        ("lengths", [1e-305, 2e-305, 1e-305], "lengths: the mean cable length is 1.33e-305"),
        ("b", [[1, 0, 0], [0, 1, 0], [0, 0, 1e160]], "b: B3 is 1.11e+159 mean cable lengths from the origin"),
    ],
)
def test_magnitudes_that_cannot_be_represented_are_refused(field, value, message):
    kw = dict(
        a=[[0, 0, 0], [10, 0, 0], [0, 12, 0]],
        b=[[1, 0, 0], [0, 1, 0], [0, 0, 1]],
        g=[0, 0, 0],
        load=[0, 0, 10],
        lengths=[7.5, 10.0, 9.5],
    )
    kw[field] = value
    if field == "lengths" and value[1] > 1:
        kw["a"] = [[0, 0, 0], [1e300, 0, 0], [0, 1e300, 0]]
    with pytest.raises(ValueError, match=message.replace("|", r"\|").replace("+", r"\+")) as info:
        Robot(**kw)
    assert "\n" not in str(info.value)


def test_the_limits_themselves_are_accepted():
    robot = read_config(EXAMPLES / "table_5_2.txt").robot
    Robot(a=robot.a, b=robot.b, g=robot.g, load=[0, 0, MAX_MAGNITUDE], lengths=robot.lengths)
    assert norm([0, 0, 1e-200]) == 1e-200 and norm([3e200, 4e200, 0]) == pytest.approx(5e200)


def test_taut_solutions_scale_with_the_units():
    robot = read_config(EXAMPLES / "table_5_2.txt").robot
    reference = solve_taut(robot).solutions
    for length, force in ((1e-150, 1e150), (1e150, 1e-150)):
        got = solve_taut(scaled(robot, length, force)).solutions
        assert len(got) == len(reference) and np.array_equal(got.is_real, reference.is_real)
        np.testing.assert_allclose(got.position / length, reference.position, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(got.tensions / force, reference.tensions, rtol=1e-9, atol=1e-9)


def test_inverse_problem_solutions_scale_with_the_units():
    problem = read_igp(EXAMPLES / "igp_3_cables_position.toml")
    reference = solve_igp(problem)
    for length, force in ((1e-120, 1e100), (1e120, 1e-100)):
        assign = {"position": (np.array([3.0, 4.0, 7.0]) * length).tolist()}
        big = igp_problem(problem.a * length, problem.b * length, problem.load * force, assign, problem.g * length)
        got = solve_igp(big)
        assert (got.found, len(got.real)) == (reference.found, len(reference.real))
        for s, t in zip(reference.real, got.real):
            assert (t.flag, t.stable) == (s.flag, s.stable)
            np.testing.assert_allclose(t.position.real / length, s.position.real, rtol=1e-9)
            np.testing.assert_allclose(t.lengths.real / length, s.lengths.real, rtol=1e-9)
            np.testing.assert_allclose(t.tensions.real / force, s.tensions.real, rtol=1e-8, atol=1e-9)
