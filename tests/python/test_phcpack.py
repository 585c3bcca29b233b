"""Independent truth from PHCpack: its blackbox solver (`phc -0 -b`, Debian package phcpack,
installed by scripts/install.sh) solves the DGP polynomial system written apart from the
engine's model (bench/phc_peer.py: position, unit quaternion and one multiplier per cable,
moments about the origin, total-degree and polyhedral homotopies of its own). The real
solutions it finds are the ones the engine proves real, pose by pose.

Two cables of the Table 5.3 robot: 24 solutions with both cables taut and 16 hanging from
one cable with the other exactly at its length (zero tension), which PHCpack finds as
solutions with a zero multiplier. phc -b takes 50-90 s here on a 2-core machine."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from conftest import EXAMPLES, ROOT
from dgpsolver import read_config, solve_taut

sys.path.insert(0, str(ROOT / "bench"))
import phc_peer

GROUP = [0, 1]
REAL = 1e-8  # |imaginary part| (relative) below which a PHCpack solution is real
COMPLEX = 1e-4  # and above which it is not: nothing may fall between
SAME = 1e-7  # relative distance between the same pose found by both


def canonical(x: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Position and quaternion of a pose, with q's sign fixed (q and -q are one pose)."""
    j = int(np.argmax(np.abs(q)))
    return np.concatenate([x, q if q[j].real >= 0 else -q])


@pytest.fixture(scope="module")
def phc_poses(tmp_path_factory):
    robot = read_config(EXAMPLES / "table_5_3.txt").robot
    a, b, lengths = robot.a[GROUP], robot.b[GROUP], robot.lengths[GROUP]
    system = phc_peer.phc_system_text(*phc_peer.normalise(a, b, robot.load, lengths))
    found = phc_peer.run_phc_blackbox(system, tmp_path_factory.mktemp("phc"))
    # back from phc_peer's frame: anchors centred, lengths in units of their mean
    shift, scale = a.mean(axis=0), float(np.mean(lengths))
    poses = []
    for s in found["solutions"]:
        s = np.asarray(s, dtype=complex)
        size = max(1.0, float(np.max(np.abs(s))))
        imaginary = float(np.max(np.abs(s.imag))) / size
        assert imaginary < REAL or imaginary > COMPLEX, f"PHCpack cannot tell whether {s} is real"
        pose = canonical(s[:3] * scale + shift, s[3:7])
        if not any(np.linalg.norm(pose - p) <= SAME * max(1.0, np.linalg.norm(p)) for p, _, _ in poses):
            poses.append((pose, imaginary < REAL, bool(np.min(np.abs(s[7:])) < 1e-8)))
    return robot, poses


def test_phcpack_finds_the_generic_counts(phc_poses):
    _, poses = phc_poses
    assert sum(not zero for _, _, zero in poses) == 24
    assert sum(zero for _, _, zero in poses) == 16


def test_the_real_certified_solutions_are_the_real_solutions_of_phcpack(phc_poses):
    robot, poses = phc_poses
    result = solve_taut(robot, group=GROUP)
    assert result.proven_complete
    ours = []
    for sols, zero in ((result.solutions, False), (result.zero_tension, True)):
        for i in np.flatnonzero(sols.real_certified):
            ours.append((canonical(sols.position[i], sols.quaternion[i]), zero))
    real = [(p, zero) for p, is_real, zero in poses if is_real]
    assert (len(ours), sum(z for _, z in ours)) == (len(real), sum(z for _, z in real)) == (10, 2)
    for pose, zero in real:
        near = [z for p, z in ours if np.linalg.norm(p - pose) <= SAME * max(1.0, np.linalg.norm(pose))]
        assert near == [zero], f"PHCpack's real pose {pose.real} is not one of the engine's real-certified ones"
