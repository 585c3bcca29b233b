"""Bad input gives a ValueError with a one-line message naming the problem."""

from __future__ import annotations

import math

import numpy as np
import pytest
from conftest import thesis_robot
from dgpsolver import Robot, _core, solve_taut

A = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 12.0, 0.0]]
B = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
LOAD = [0.0, 0.0, 10.0]
LENGTHS = [7.5, 10.0, 9.5]


def robot_kwargs(**changes):
    kw = dict(a=A, b=B, g=[0.0, 0.0, 0.0], load=LOAD, lengths=LENGTHS)
    kw.update(changes)
    return kw


def raises_one_line(match: str):
    class Check:
        def __enter__(self):
            self.ctx = pytest.raises(ValueError, match=match)
            self.info = self.ctx.__enter__()
            return self.info

        def __exit__(self, *exc):
            handled = self.ctx.__exit__(*exc)
            assert "\n" not in str(self.info.value)
            return handled

    return Check()


def star(n: int) -> dict:
    angles = [2 * math.pi * k / n for k in range(n)]
    return dict(
        a=[[10 * math.cos(t), 10 * math.sin(t), 0.0] for t in angles],
        b=[[math.cos(t), math.sin(t), 0.0] for t in angles],
        g=[0.0, 0.0, 0.0],
        load=LOAD,
        lengths=[10.0] * n,
    )


@pytest.mark.parametrize("n", [0, 7])
def test_cable_count(n):
    kw = star(n) if n else robot_kwargs(a=[], b=[], lengths=[])
    with raises_one_line(f"{n} cables given, between 1 and 6"):
        Robot(**kw)
    # the engine says the same when handed the arrays directly
    if n == 0:
        kw = robot_kwargs(a=np.zeros((0, 3)), b=np.zeros((0, 3)), lengths=[])
    with raises_one_line(f"invalid robot: {n} cables given, between 1 and 6"):
        _core.solve_taut(kw)


def test_one_to_six_cables_accepted():
    for n in range(1, 7):
        assert Robot(**star(n)).cables == n


@pytest.mark.parametrize(
    "field,value,message",
    [
        ("load", [0, 0, 0], "the load is zero"),
        ("lengths", [7.5, -1.0, 9.5], "length of cable 2 is -1, it must be positive"),
        ("lengths", [7.5, 10.0, 0.0], "length of cable 3 is 0, it must be positive"),
        ("lengths", [float("nan"), 10.0, 9.5], "length of cable 1 is NaN, it must be positive and finite"),
        ("a", [[0, 0, float("inf")], [10, 0, 0], [0, 12, 0]], "coordinate of A1 is not finite"),
        ("g", [0, float("nan"), 0], "coordinate of G is not finite"),
    ],
)
def test_invalid_robot(field, value, message):
    with raises_one_line(f"invalid robot: {message}"):
        Robot(**robot_kwargs(**{field: value}))
    with raises_one_line(f"invalid robot: {message}"):
        _core.solve_taut(robot_kwargs(**{field: value}))


def test_one_cable_given_twice_is_refused_and_a_shared_anchor_is_not():
    a, b = [[0, 0, 0], [0, 0, 0], [0, 12, 0]], [[1, 0, 0], [1, 0, 0], [0, 0, 1]]
    message = r"invalid robot: cables 1 and 2 are one cable \(A1 = A2 and B1 = B2\): give it once"
    with raises_one_line(message):
        Robot(**robot_kwargs(a=a, b=b))
    with raises_one_line(message):
        _core.solve_taut(robot_kwargs(a=a, b=b))
    # two cables from one winch, or to one platform point: robots people build
    assert Robot(**robot_kwargs(a=a)).cables == Robot(**robot_kwargs(b=b)).cables == 3
    # the inverse problem needs distinct anchors
    with raises_one_line("invalid robot: base anchors A1 and A2 coincide"):
        _core.validate_robot(robot_kwargs(a=a), distinct_anchors=True)
    with raises_one_line("invalid robot: platform anchors B1 and B2 coincide"):
        _core.validate_robot(robot_kwargs(b=b), distinct_anchors=True)


@pytest.mark.parametrize(
    "field,value,message",
    [
        ("a", [[0, 0], [10, 0], [0, 12]], r"a must have shape \(n, 3\), got shape \(3, 2\)"),
        ("a", [0, 0, 0], r"a must have shape \(n, 3\), got shape \(3,\)"),
        ("b", B[:2], r"b must have shape \(3, 3\) like a, got shape \(2, 3\)"),
        ("lengths", LENGTHS[:2], r"lengths must have shape \(3,\), one per cable, got shape \(2,\)"),
        ("lengths", 7.5, r"lengths must have shape \(3,\), one per cable, got shape \(\)"),
        ("g", [0, 0], r"g must have shape \(3,\), got shape \(2,\)"),
        ("load", [[0], [0], [10]], r"load must have shape \(3,\), got shape \(3, 1\)"),
        ("a", [[0, 0, 0], [10, 0], [0, 12, 0]], "a: not a regular array of numbers"),
        ("lengths", [7.5, "x", 9.5], r"lengths\[1\] is 'x', not a number"),
        ("load", [0, None, 10], r"load\[1\] is None, not a number"),
        ("b", [[1, 0, 0], [0, True, 0], [0, 0, 1]], r"b\[1\]\[1\] is True, not a number"),
    ],
)
def test_wrong_shapes_and_types(field, value, message):
    with raises_one_line(message):
        Robot(**robot_kwargs(**{field: value}))


@pytest.mark.parametrize(
    "field,value,message",
    [
        ("a", [[0, 0], [10, 0], [0, 12]], r"a must have shape \(n, 3\), got shape \(3, 2\)"),
        ("g", [0, 0], r"g must have shape \(3,\), got shape \(2,\)"),
        ("load", np.zeros((3, 1)), r"load must have shape \(3,\), got shape \(3, 1\)"),
        ("lengths", np.zeros((3, 1)), r"lengths must have shape \(n,\), got shape \(3, 1\)"),
        ("b", B[:2], "invalid robot: 3 base anchors A but 2 platform anchors B"),
        ("lengths", LENGTHS[:2], "invalid robot: 3 cables but 2 cable lengths"),
        ("lengths", ["x", 1, 2], "lengths: could not convert"),
    ],
)
def test_core_wrong_shapes(field, value, message):
    with raises_one_line(message):
        _core.solve_taut(robot_kwargs(**{field: value}))


def test_a_missing_field_is_named_with_the_fields_of_what_is_read():
    robot = robot_kwargs()
    del robot["lengths"]
    with raises_one_line("robot: expected a, b, g, load and lengths, got no lengths"):
        _core.solve_taut(robot)
    geometry = robot_kwargs()
    del geometry["load"], geometry["lengths"]
    with raises_one_line("geometry: expected a, b, g and load, got no load"):
        _core.solve_igp(geometry, {})


@pytest.mark.parametrize(
    "group,message",
    [
        ([0, 3], "invalid cable group"),
        ([0, 0], "invalid cable group"),
        ([-1, 0], "invalid cable group: cable index -1 is negative"),
        ([0], "invalid cable group: 1 taut cable:"),
        ([], "invalid cable group: 0 taut cables:"),
        (["0", "1"], "group must hold integer cable indices"),
        ([0.0, 1.0], "group must hold integer cable indices"),
    ],
)
def test_invalid_group(group, message):
    robot = Robot(**robot_kwargs())
    with raises_one_line(message):
        solve_taut(robot, group=group)


@pytest.mark.parametrize("group", [[0, 3], [-1, 0], "01", [0.5, 1]])
def test_core_invalid_group(group):
    with raises_one_line("group|cable"):
        _core.solve_taut(robot_kwargs(), group=group)


def test_invalid_options(thesis):
    robot = thesis_robot(thesis["table_5_2"])
    with raises_one_line("invalid option: unknown method 'newton'"):
        solve_taut(robot, method="newton")
    with raises_one_line("threads is 0, it must be at least 1"):
        solve_taut(robot, threads=0)
    with raises_one_line("seed must be an integer between 0 and 2\\*\\*64 - 1, got -1"):
        solve_taut(robot, seed=-1)


def test_single_cable_robot_has_no_taut_solver():
    robot = Robot(**star(1))
    with raises_one_line("invalid cable group: 1 taut cable: the homotopy engine handles groups of 2 to 6"):
        solve_taut(robot)


def test_wrong_robot_type():
    with pytest.raises(TypeError):
        solve_taut({"a": A})
