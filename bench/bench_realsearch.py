"""Long searches for robots with many real equilibria (Dietmaier's algorithm), m = 2..6.

    .venv/bin/python bench/bench_realsearch.py --cables 3 4 5 --starts 2 --workers 2 --time-limit 1200

For each m: `--starts` independent random starts (seeds 1, 2, ...) of `dgpsolver search`,
each stopped after `--budget` iterations or `--time-limit` seconds, checkpointed in
bench/out/realsearch/ck (rerunning the same command resumes them), the outputs of the best
one in bench/out/realsearch/m<m>/ (best_robot.txt, real_solutions.txt, history.png,
summary.json). With --save-examples, a confirmed best robot is copied to
examples/best_<m>_cables.txt with its table of real solutions appended as comments.

    .venv/bin/python bench/bench_realsearch.py --iteration-speed [--cables 3 4 5] [--iterations 100]

prints instead the iterations per second of the search from the record robots
examples/best_<m>_cables.txt, where the solutions are many and crowded: the figure that the
length of the long runs depends on.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "bench", "out", "realsearch")


def main() -> int:
    from dgpsolver.cli import main as cli

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cables", type=int, nargs="+", default=[2, 3, 4, 5, 6])
    ap.add_argument("--starts", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--budget", type=int, default=100000)
    ap.add_argument("--time-limit", type=float, default=600.0)
    ap.add_argument("--save-examples", action="store_true")
    ap.add_argument("--iteration-speed", action="store_true")
    ap.add_argument("--iterations", type=int, default=100)
    args = ap.parse_args()
    if args.iteration_speed:
        for m in args.cables:
            iteration_speed(m, args.iterations)
        return 0

    for m in args.cables:
        out = os.path.join(OUT, f"m{m}")
        began = time.monotonic()
        code = cli(["search", "--cables", str(m), "--starts", str(args.starts), "--seed", str(args.seed),
                    "--workers", str(args.workers), "--budget", str(args.budget),
                    "--time-limit", str(args.time_limit), "--checkpoint", os.path.join(OUT, "ck"), "-o", out])
        with open(os.path.join(out, "summary.json"), encoding="utf-8") as f:
            summary = json.load(f)
        check = summary["confirmation"]
        print(f"m = {m}: {check['real']} real ({'confirmed' if code == 0 else 'NOT confirmed'}),"
              f" {time.monotonic() - began:.0f} s", flush=True)
        if args.save_examples and code == 0:
            save_example(m, out)
    return 0


def iteration_speed(m: int, iterations: int) -> None:
    """Iterations per second of a search from the m-cable record robot (fixed seed)."""
    from dgpsolver import search as rs
    from dgpsolver.io.config import read_config

    p = rs.reduce_robot(read_config(os.path.join(ROOT, "examples", f"best_{m}_cables.txt")).robot)
    run = rs.Search(rs.new_state(m, 9, p), rs.SearchOptions(patience=0))
    began = time.monotonic()
    for _ in range(iterations):
        run.step()
    seconds = time.monotonic() - began
    print(f"m = {m}: {iterations / seconds:.1f} iterations/s from the {run.state.history[0]}-real record robot"
          f" ({iterations} iterations, {run.state.fallbacks} full solves, {run.real} real at the end)", flush=True)


def save_example(m: int, out: str) -> str:
    """Copy a search's best robot to examples/best_<m>_cables.txt, its table of real
    solutions appended as comments (after END, where the reader ignores them)."""
    target = os.path.join(ROOT, "examples", f"best_{m}_cables.txt")
    shutil.copyfile(os.path.join(out, "best_robot.txt"), target)
    with open(os.path.join(out, "real_solutions.txt"), encoding="utf-8") as f:
        table = f.read()
    with open(target, "a", encoding="utf-8") as f:
        f.write("".join(f"# {line}\n" for line in table.splitlines()))
    return target


if __name__ == "__main__":
    sys.exit(main())
