"""The Python layer: Robot round trips, result types and conveniences."""

from __future__ import annotations

import json

import dgpsolver
import numpy as np
import pytest
from conftest import EXAMPLES, thesis_robot
from dgpsolver import Robot, SolutionSet, TautResult, _core, solve_taut


def test_version():
    assert isinstance(dgpsolver.__version__, str) and dgpsolver.__version__
    assert dgpsolver.__version__ == _core.__version__


@pytest.mark.parametrize("name", ["table_5_2", "table_4_4", "table_5_3", "table_5_4"])
def test_examples_are_the_thesis_robots(thesis, name):
    assert Robot.from_json(EXAMPLES / f"{name}.json") == thesis_robot(thesis[name])


def test_robot_arrays_and_round_trip(tmp_path, thesis):
    robot = thesis_robot(thesis["table_5_3"])
    assert robot.cables == 4
    assert robot.a.dtype == np.float64 and robot.a.shape == (4, 3)
    assert robot.lengths.shape == (4,)
    with pytest.raises(ValueError):
        robot.a[0, 0] = 1.0  # arrays are read-only, as the dataclass is frozen
    assert Robot.from_dict(robot.to_dict()) == robot
    json.dumps(robot.to_dict())
    path = tmp_path / "robot.json"
    robot.to_json(path)
    assert Robot.from_json(path) == robot


def test_g_defaults_to_origin(thesis):
    t = thesis["table_5_2"]
    robot = Robot.from_dict({"a": t["a"], "b": t["b"], "load": t["load"], "lengths": t["rho"]})
    assert np.array_equal(robot.g, np.zeros(3))


def test_robot_copies_its_input():
    a = np.array([[0.0, 0, 0], [1, 0, 0]])
    robot = Robot(a=a, b=[[0, 0, 0], [0.1, 0, 0]], g=[0, 0, 0], load=[0, 0, 1], lengths=[1, 1])
    a[0, 0] = 5.0
    assert robot.a[0, 0] == 0.0


def test_result_types(solved):
    r = solved("table_5_2")
    assert isinstance(r, TautResult)
    assert isinstance(r.solutions, SolutionSet)
    s = r.solutions
    k = len(s)
    assert s.position.shape == (k, 3) and s.position.dtype == np.complex128
    assert s.quaternion.shape == (k, 4) and s.quaternion.dtype == np.complex128
    assert s.rotation.shape == (k, 3, 3) and s.rotation.dtype == np.complex128
    assert s.tensions.shape == (k, 2) and s.tensions.dtype == np.complex128
    assert s.is_real.dtype == np.bool_ and s.residual.dtype == np.float64
    assert s.condition.dtype == np.float64 and s.zero_tension_cable.dtype == np.int64
    # real solutions come first
    assert not np.any(np.diff(s.is_real.astype(int)) > 0)


def test_real_subset(solved):
    s = solved("table_5_2").solutions
    real = s.real()
    assert len(real) == int(s.is_real.sum())
    assert real.position.dtype == np.float64 and real.tensions.dtype == np.float64
    assert np.all(real.is_real)
    assert np.allclose(real.position, s.position[s.is_real].real)


def test_rodrigues(solved):
    s = solved("table_5_3").solutions
    e = s.rodrigues
    assert e.shape == (len(s), 3)
    assert np.allclose(e * s.quaternion[:, :1], s.quaternion[:, 1:])
    one = {name: value[:1] for name, value in s.__dict__.items()}
    half_turn = SolutionSet(**{**one, "quaternion": np.array([[0, 1, 0, 0]], dtype=complex)})
    assert np.all(np.isinf(half_turn.rodrigues))


def test_summary(solved):
    text = solved("table_5_2").summary()
    assert "24 found, 24 expected" in text
    assert "16 found, 16 expected" in text
    assert "INCOMPLETE" not in text


def test_summary_warns_when_incomplete(solved):
    r = solved("table_4_4")
    short = TautResult(**{**r.__dict__, "found": 150, "complete": False})
    assert "INCOMPLETE: found 150 of 156 solutions" in short.summary().splitlines()


def test_group_subset(thesis):
    robot = thesis_robot(thesis["table_5_3"])
    r = solve_taut(robot, group=[2, 0])
    assert r.group == (2, 0)
    assert r.found == r.expected == 24
    assert r.solutions.tensions.shape == (24, 2)
    # Table 5.3 conf 1: cables 1 and 3 taut, the others slack
    conf = thesis["table_5_3"]["solutions"][0]
    real = r.solutions.real()
    k = np.argmin(np.abs(real.position - conf["G"]).max(axis=1))
    assert np.abs(real.position[k] - conf["G"]).max() < 5e-4
    assert np.abs(real.tensions[k] - [conf["tension"][2], conf["tension"][0]]).max() < 5e-3


def test_methods_agree(thesis):
    robot = thesis_robot(thesis["table_5_2"])
    for method in dgpsolver.METHODS:
        r = solve_taut(robot, method=method)
        assert r.found == 24 and r.found_zero_tension == 16, method
        assert r.used_general == (method == "general")


def test_core_accepts_lists_arrays_and_robots(thesis):
    t = thesis["table_5_2"]
    lists = dict(a=t["a"], b=t["b"], g=[0, 0, 0], load=t["load"], lengths=t["rho"])
    as_lists = _core.solve_taut(lists)
    as_arrays = _core.solve_taut({k: np.array(v) for k, v in lists.items()}, group=np.array([0, 1]))
    as_robot = _core.solve_taut(Robot(**lists))
    assert as_lists["found"] == as_arrays["found"] == as_robot["found"] == 24
    assert np.array_equal(as_lists["solutions"]["position"], as_arrays["solutions"]["position"])
    assert np.array_equal(as_lists["solutions"]["position"], as_robot["solutions"]["position"])
    assert set(as_lists) >= {
        "expected",
        "found",
        "expected_zero_tension",
        "found_zero_tension",
        "paths_tracked",
        "rounds",
        "used_general",
        "complete",
        "group",
        "solutions",
        "zero_tension",
    }
