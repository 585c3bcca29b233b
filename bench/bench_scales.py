"""Robots of very different scales, each solved on one core in a process of its own with a
time limit: the time and the verdicts of its groups, beside the same robot at ordinary
scales. The target: every robot within 60 s on one core, with a verdict that says what
is degenerate.

    .venv/bin/python bench/bench_scales.py [--limit SECONDS] [CASE ...]

Cases: g (Table 5.3's robot with G at 1e3 to 1e12 platform sizes), long (cables 1e3 and
1e4 times the anchors' spread), short (cables 1e-8 times the anchors' distances),
collinear (base anchors on one horizontal line).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "python"))

from dgpsolver import Robot, read_config  # noqa: E402

SOLVE = """
import json, sys
from dgpsolver import Robot, solve
d = json.loads(sys.argv[1])
r = solve(Robot(d["a"], d["b"], d["g"], d["load"], d["lengths"]), sizes=d["sizes"], threads=1)
groups = [g for g in r.groups if len(g.group) > 1]
print(json.dumps({"proven": sum(g.proven_complete for g in groups),
                  "complete": sum(g.complete and not g.proven_complete for g in groups),
                  "incomplete": [g.name for g in groups if not g.complete], "groups": len(groups)}))
"""


def robots() -> dict[str, list[tuple[str, Robot, list[int]]]]:
    t53 = read_config(ROOT / "examples" / "table_5_3.txt").robot
    rng = np.random.default_rng(5)
    a = rng.uniform(-1, 1, (4, 3))
    a[:, 2] = 0
    b = rng.uniform(-0.3, 0.3, (4, 3))

    def hanging(depth: float) -> Robot:
        pose = np.array([0.1, -0.2, depth])
        return Robot(a, b, np.zeros(3), np.array([0, 0, 1.0]), np.linalg.norm(a - pose - b, axis=1))

    line = np.array([[0, 0, 0], [1, 0, 0], [2.5, 0, 0], [4, 0, 0.0]])
    return {
        "g": [
            (f"Table 5.3, G at {z:.0e}", Robot(t53.a, t53.b, [0.01, -0.02, z], t53.load, t53.lengths), [2, 3, 4])
            for z in (0.0, 1e3, 1e5, 1e8, 1e12)
        ],
        "long": [(f"cables {d:.0e} x the spread", hanging(d), [2, 3, 4]) for d in (3.0, 1e3, 1e4)],
        "short": [
            (
                "cables 1e-8 x the distances",
                Robot(a, b, np.zeros(3), [0, 0, 1.0], 1e-8 * (1 + rng.uniform(size=4))),
                [2],
            )
        ],
        "collinear": [
            ("base on one horizontal line", Robot(line, b, np.zeros(3), [0, 0, 1.0], [3, 3.2, 3.4, 3.1]), [2, 3, 4])
        ],
    }


def run(robot: Robot, sizes: list[int], limit: float) -> tuple[float, str]:
    doc = {k: np.asarray(getattr(robot, k)).tolist() for k in ("a", "b", "g", "load", "lengths")}
    doc["sizes"] = sizes
    clock = time.perf_counter()
    try:
        proc = subprocess.run(
            [sys.executable, "-c", SOLVE, json.dumps(doc)], capture_output=True, text=True, timeout=limit, cwd=ROOT
        )
    except subprocess.TimeoutExpired:
        return limit, f"over {limit:.0f} s, stopped"
    seconds = time.perf_counter() - clock
    if proc.returncode != 0:
        return seconds, "error: " + proc.stderr.strip().splitlines()[-1]
    r = json.loads(proc.stdout)
    words = f"{r['proven']} of {r['groups']} groups proven, {r['complete']} complete not proven"
    if r["incomplete"]:
        words += f", INCOMPLETE: {' '.join(r['incomplete'][:4])}"
    return seconds, words


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="*", default=["g", "long", "short", "collinear"])
    parser.add_argument("--limit", type=float, default=120.0, help="seconds a robot (default 120)")
    args = parser.parse_args()
    print(f"{'robot':<34}{'seconds':>9}  verdicts (groups of 2 or more cables)")
    for case in args.cases:
        for label, robot, sizes in robots()[case]:
            seconds, words = run(robot, sizes, args.limit)
            print(f"{label:<34}{seconds:>9.1f}  {words}", flush=True)


if __name__ == "__main__":
    main()
