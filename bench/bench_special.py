"""Special robots against generic ones of the same size, side by side in one run on one
core: each group of `examples/special/` solved (every path to its end by the end game)
next to the same group of a generic robot (random anchors near the special one's, the
same lengths), alternating, and the time of each with their ratio. Singular's exact count
of each special group is printed beside the engine's, when Singular is installed.

    .venv/bin/python bench/bench_special.py [--runs N]

The targets: a special group at most 3 times the time of the generic one of its size, and
no special robot over 60 s on one core.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "bench"))

from dgpsolver import Robot, read_config, solve  # noqa: E402

CASES = [("square_frame.txt", "3-123"), ("square_frame.txt", "4-1234"), ("square_equal_lengths.txt", "3-123"),
         ("square_equal_lengths.txt", "4-1234"), ("mirror_triangle.txt", "3-123"),
         ("collinear_two_cables.txt", "2-12"), ("similar_hexagons.txt", "6-123456"), ("double_root.txt", "5-12345")]


def generic_neighbour(robot: Robot, seed: int = 1) -> Robot:
    """The robot with its anchors moved at random by a tenth of its size: no symmetry left."""
    rng = np.random.default_rng(seed)
    size = float(np.max(np.abs(robot.a))) or 1.0
    return Robot(robot.a + 0.1 * size * rng.uniform(-1, 1, robot.a.shape),
                 robot.b + 0.02 * size * rng.uniform(-1, 1, robot.b.shape), robot.g, robot.load, robot.lengths)


def timed(robot: Robot, name: str):
    m = int(name.split("-")[0])
    clock = time.perf_counter()
    result = solve(robot, sizes=[m], threads=1)
    seconds = time.perf_counter() - clock
    return seconds / sum(1 for g in result.groups if len(g.group) == m), next(g for g in result.groups if g.name == name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="alternating runs of each (default 3)")
    args = parser.parse_args()
    singular = shutil.which("Singular") is not None
    print(f"{'robot':<28}{'group':<10}{'special s':>10}{'generic s':>10}{'ratio':>7}  ends of the special group")
    for example, name in CASES:
        robot = read_config(ROOT / "examples" / "special" / example).robot
        neighbour = generic_neighbour(robot)
        special, generic = [], []
        for _ in range(args.runs):
            t, g = timed(robot, name)
            special.append(t)
            generic.append(timed(neighbour, name)[0])
        s, n = statistics.median(special), statistics.median(generic)
        truth = ""
        if singular:
            import singular_peer
            cables = [int(c) - 1 for c in name.split("-")[1]]
            dim, poses = singular_peer.count(robot.a, robot.b, robot.g, robot.load, robot.lengths, cables)
            truth = f"; Singular: {'dimension %d' % dim if dim != 0 else '%d solutions' % poses}"
        ends = (f"{g.finite} finite ({g.singular} singular), {g.at_infinity} at infinity, "
                f"{len(g.positive_dimensional)} set(s) of positive dimension, {g.failed} failed; {g.verdict}")
        print(f"{example[:-4]:<28}{name:<10}{s:>10.3f}{n:>10.3f}{s / n:>7.2f}  {ends}{truth}")


if __name__ == "__main__":
    main()
