"""The whole DGP over every group of taut cables: the thesis' Tables 5.2-5.4 and the flags."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import thesis_robot
from dgpsolver import Configuration, cable_groups, group_name, solve, solve_taut

POSITION_TOL = 6e-4  # G printed with 4 decimals
QUATERNION_TOL = 5e-4  # from Rodrigues parameters printed with 4 decimals
TENSION_TOL = 6e-3  # tensions printed with 2 decimals


def unit_quaternion(rodrigues) -> np.ndarray:
    q = np.concatenate([[1.0], rodrigues])
    return q / np.linalg.norm(q)


def matches(conf: Configuration, ref: dict) -> bool:
    if conf.quaternion is None:
        return False
    q_ref = unit_quaternion(ref["rodrigues"])
    q_error = min(np.abs(conf.quaternion - q_ref).max(), np.abs(conf.quaternion + q_ref).max())
    return (
        np.abs(conf.position - ref["G"]).max() <= POSITION_TOL
        and q_error <= QUATERNION_TOL
        and np.abs(conf.tensions - ref["tension"]).max() <= TENSION_TOL
    )


def pair_up(confs: list[Configuration], table: dict) -> dict[int, Configuration]:
    """Thesis conf number -> the one configuration matching it; every configuration used once."""
    refs = table["solutions"]
    assert len(confs) == len(refs), [(c.name, c.position.round(4).tolist()) for c in confs]
    pairs = {}
    for ref in refs:
        hits = [c for c in confs if matches(c, ref)]
        assert len(hits) == 1, f"conf {ref['conf']}: {len(hits)} matching configurations"
        pairs[ref["conf"]] = hits[0]
    assert len({id(c) for c in pairs.values()}) == len(pairs)
    return pairs


def check_table(result, table: dict, stable: set[int]) -> None:
    pairs = pair_up(result.configurations(min_flag=0), table)
    assert {k for k, c in pairs.items() if c.stable} == stable
    for k, conf in pairs.items():
        ref = next(r for r in table["solutions"] if r["conf"] == k)
        # the taut cables are those with a tension in the thesis' table
        assert conf.group == tuple(i for i, t in enumerate(ref["tension"]) if t != 0)
        assert conf.flag == (1 if conf.stable else 0)


def test_table_5_2(thesis, dgp_solved):
    result = dgp_solved("table_5_2")
    assert result.complete
    assert [g.name for g in result.groups] == ["1-1", "1-2", "2-12"]
    both = result.group("2-12")
    assert both.nonnegative == 6 and both.feasible == 1
    check_table(result, thesis["table_5_2"], stable={1})


def test_table_5_3(thesis, dgp_solved):
    result = dgp_solved("table_5_3")
    assert result.complete and len(result.groups) == 15
    check_table(result, thesis["table_5_3"], stable={4, 6})


def test_table_5_4(thesis, dgp_solved):
    result = dgp_solved("table_5_4")
    check_table(result, thesis["table_5_4"], stable={7, 10, 12, 13})


def test_table_5_4_every_group_is_complete(thesis, dgp_solved):
    # Group 3-134 has a pair of huge complex solutions (|G| > 1e4), which need the
    # corrector's extended-precision residuals: the parameter homotopy alone finds them.
    result = dgp_solved("table_5_4")
    assert len(result.groups) == 31 and result.complete and not result.incomplete
    assert (result.group("3-134").found, result.group("3-134").expected) == (156, 156)
    taut = solve_taut(thesis_robot(thesis["table_5_4"]), group=[0, 2, 3], method="parameter", threads=2)
    assert taut.complete and np.abs(taut.solutions.position).max() > 1e4


@pytest.mark.parametrize("name", ["table_5_2", "table_5_3", "table_5_4"])
def test_counts_and_flags_agree(dgp_solved, name):
    result = dgp_solved(name)
    for g in result.groups:
        assert g.real >= g.admissible >= g.nonnegative >= g.feasible
        flags = [c.flag for c in g.configurations]
        assert set(flags) <= {-2, -1, 0, 1}
        assert all(c.stable for c in g.configurations if c.flag == 1)
        assert not any(c.stable for c in g.configurations if c.flag == 0)
        for c in g.configurations:
            assert c.group == g.group and c.tensions.shape == (result.robot.cables,)
            assert all(c.tensions[i] == 0 for i in range(result.robot.cables) if i not in g.group)
        if len(g.group) == 1:
            assert g.expected is None and g.real == 2 and g.complex == 0
            assert all(c.rotation is None and c.quaternion is None and c.rodrigues is None for c in g.configurations)
        else:
            # every solution with all tensions nonzero is either real (and classified) or complex
            assert g.real + g.complex == g.found
            assert all(c.residual < 1e-9 for c in g.configurations)
            assert all(abs(np.linalg.norm(c.quaternion) - 1) < 1e-12 for c in g.configurations)


def test_one_cable_hangs_along_the_load(dgp_solved, thesis):
    robot = thesis_robot(thesis["table_5_3"])
    result = dgp_solved("table_5_3")
    for h in range(robot.cables):
        below, above = sorted(result.group(group_name([h])).configurations, key=lambda c: -c.position[2])
        reach = np.linalg.norm(robot.b[h] - robot.g)
        expected_b = robot.a[h] + [0, 0, robot.lengths[h]]
        np.testing.assert_allclose(below.position, expected_b + [0, 0, reach], atol=1e-12)
        np.testing.assert_allclose(above.position, expected_b - [0, 0, reach], atol=1e-12)
        assert below.stable and not above.stable


def test_cable_groups():
    groups = cable_groups(4)
    assert len(groups) == 15
    assert groups[:5] == [[0], [1], [2], [3], [0, 1]]
    assert groups[-1] == [0, 1, 2, 3]
    assert cable_groups(5, [2, 3]) == [g for g in cable_groups(5) if len(g) in (2, 3)]
    assert [group_name(g) for g in cable_groups(3, [2])] == ["2-12", "2-13", "2-23"]
    with pytest.raises(ValueError, match="cable group size 7: the robot has 5 cables"):
        cable_groups(5, [7])


def test_sizes_and_progress(thesis):
    calls = []
    result = solve(
        thesis_robot(thesis["table_5_3"]),
        sizes=[2],
        threads=1,
        progress=lambda done, total, current: calls.append((done, total, current)),
    )
    names = [g.name for g in result.groups]
    assert names == ["2-12", "2-13", "2-14", "2-23", "2-24", "2-34"]
    assert calls == [(k, 6, name) for k, name in enumerate(names)] + [(6, 6, None)]
    assert len(result.configurations(min_flag=0)) == 2  # confs 1 and 2 of Table 5.3


def test_same_result_for_other_thread_counts(thesis, dgp_solved):
    one = solve(thesis_robot(thesis["table_5_3"]), threads=1)
    reference = dgp_solved("table_5_3")
    for a, b in zip(one.groups, reference.groups):
        assert a.name == b.name and len(a.configurations) == len(b.configurations)
        for ca, cb in zip(a.configurations, b.configurations):
            assert ca.flag == cb.flag
            np.testing.assert_array_equal(ca.position, cb.position)
            np.testing.assert_array_equal(ca.tensions, cb.tensions)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"method": "newton"}, "unknown method 'newton'"),
        ({"seed": -1}, "seed must be an integer"),
        ({"nsolmiss": 0}, "nsolmiss must be a positive integer"),
        ({"threads": 0}, "threads is 0"),
        ({"sizes": [3]}, "cable group size 3: the robot has 2 cables"),
        ({"tracker": {"max_steps": 0}}, "tracker setting max_steps must be a positive number"),
        ({"tracker": {"steps": 10}}, "unknown tracker setting steps"),
    ],
)
def test_bad_options(thesis, kwargs, message):
    with pytest.raises(ValueError, match=message) as info:
        solve(thesis_robot(thesis["table_5_2"]), **kwargs)
    assert "\n" not in str(info.value)


def test_tracker_settings_reach_the_engine(thesis):
    # Paths cannot be tracked in 3 steps: the solve must come back short, and say so.
    result = solve(
        thesis_robot(thesis["table_5_2"]), sizes=[2], method="parameter", threads=1, tracker={"max_steps": 3}
    )
    assert not result.complete and result.groups[0].found < 24


def test_nsolmiss_waits_for_enough_missing_solutions(thesis):
    # With 3 steps per path the parameter homotopy finds none of the 40 solutions of the 5.2
    # robot's 2-cable group: the general solve runs with NSolMiss 40 but not with NSolMiss 41.
    robot, short = thesis_robot(thesis["table_5_2"]), {"max_steps": 3}
    eager = solve(robot, sizes=[2], nsolmiss=40, threads=1, tracker=short).groups[0]
    patient = solve(robot, sizes=[2], nsolmiss=41, threads=1, tracker=short).groups[0]
    assert eager.used_general and not patient.used_general
    assert not patient.complete and patient.found + patient.found_zero_tension == 0


@pytest.mark.parametrize(
    "group,message",
    [
        ([5], r"cables \[6\] are not distinct cables among 1..2"),
        ([0, 0], r"cables \[1, 1\] are not distinct cables among 1..2"),
        ([], "0 taut cables"),
        ([-1], "cable index -1 is negative"),
    ],
)
def test_bad_group_in_the_binding(thesis, group, message):
    from dgpsolver import _core

    t = thesis["table_5_2"]
    with pytest.raises(ValueError, match=message):
        _core.solve_group_equilibria(dict(a=t["a"], b=t["b"], g=[0, 0, 0], load=t["load"], lengths=t["rho"]), group)
