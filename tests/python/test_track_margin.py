"""The stability margin of a tracked pose is a property of the taut cables: a slack cable's
length leaves it unchanged, and it is the smallest reduced-Hessian eigenvalue that a full
solve at the same lengths gives the same pose."""

from __future__ import annotations

import dgpsolver
import numpy as np
from conftest import EXAMPLES
from dgpsolver import Robot
from dgpsolver.motion import straight


def three_taut(slack_length: float) -> tuple[Robot, object]:
    """Table 5.3's robot with cable 4 long enough to stay slack while cables 1-3 move."""
    base = dgpsolver.read_config(EXAMPLES / "table_5_3.txt").robot
    lengths = np.array([14.900603, 15.459668, 11.310118, slack_length])
    robot = Robot(a=base.a, b=base.b, g=base.g, load=base.load, lengths=lengths)
    to = lengths.copy()
    to[:3] = [15.2, 15.0, 11.6]
    return robot, straight(lengths, to, 4)


def test_a_slack_cable_length_leaves_the_margin_unchanged():
    margins = []
    for slack in (20.0, 200.0, 1e3):
        robot, path = three_taut(slack)
        result = dgpsolver.track(robot, path, stride=4)
        assert result.complete and np.all(result.taut[:, :3]) and not np.any(result.taut[:, 3])
        margins.append(result.margin[result.samples])
    for other in margins[1:]:
        np.testing.assert_allclose(other, margins[0], rtol=1e-9)


def test_the_margin_is_the_smallest_eigenvalue_of_a_full_solve():
    robot, path = three_taut(20.0)
    result = dgpsolver.track(robot, path, stride=4)
    for k in (0, 4):
        row = int(result.samples[k])
        at = Robot(a=robot.a, b=robot.b, g=robot.g, load=robot.load, lengths=path.lengths[k])
        same = [
            c
            for c in dgpsolver.solve(at).configurations(min_flag=1)
            if c.group == (0, 1, 2) and np.max(np.abs(c.position - result.positions[row])) < 1e-8 * 15
        ]
        assert len(same) == 1
        assert abs(min(same[0].hessian_eigenvalues) - result.margin[row]) <= 1e-7 * abs(result.margin[row])


def test_the_start_event_names_the_configuration_as_the_table_numbers_it():
    # --start I is conf I of the solve's table (1-based); the start event said I - 1
    robot = dgpsolver.read_config(EXAMPLES / "table_5_3.txt").robot
    confs = dgpsolver.solve(robot).configurations()
    i = next(i for i, c in enumerate(confs) if c.flag == 1 and i > 0)
    result = dgpsolver.track(robot, straight(robot.lengths, robot.lengths * 1.001, 1), start=i)
    start = next(e for e in result.events if e.kind == "start")
    assert f"conf {i + 1} of the solve's table" in start.description, start.description
