"""What a long trajectory costs `dgpsolver track`: N samples of the 4-cable robot of Table 5.3
(examples/table_5_3.txt) along a straight path in a CSV file, tracked by the command with
-o DIR (timeline.csv, events.csv, track.json), for a few N. For each N it prints the file's
size, the command's wall time and peak memory (its own process, from wait4), and where the
time goes, measured in another process through the library: reading the file, the engine
call (the Rust tracker, the arrays it reads and the columns it returns), building the
result from the engine's columns, writing the three files.

    .venv/bin/python bench/bench_track_rows.py [--samples 1000,10000,100000] [--threads 1]

Writes the figures to bench/out/bench_track_rows.json. A million samples take minutes and
about a gigabyte (--samples 1000000).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import dgpsolver

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / "examples" / "table_5_3.txt"
OUT = ROOT / "bench" / "out" / "bench_track_rows.json"
TO = [9.89, 15.76, 8.98, 15.26]

# The phases, timed in a child process of their own (its peak memory is its own).
PHASES = """
import dataclasses, json, os, resource, sys, time
import dgpsolver
from dgpsolver import _core
from dgpsolver.motion import read_trajectory
from dgpsolver.motion.result import TrackResult

path, folder, threads = sys.argv[1], sys.argv[2], int(sys.argv[3])
robot = dgpsolver.read_config(%r).robot
times = {}
start = time.perf_counter()
traj = read_trajectory(path, robot.cables)
times["read"] = time.perf_counter() - start
start = time.perf_counter()
columns = _core.track(dataclasses.replace(robot, lengths=traj.lengths[0]), traj.t, traj.lengths, threads=threads)
times["engine"] = time.perf_counter() - start
start = time.perf_counter()
result = TrackResult._from_core(columns, robot)
del columns
times["result"] = time.perf_counter() - start
start = time.perf_counter()
result.write(folder)
times["write"] = time.perf_counter() - start
print(json.dumps(times))
""" % str(CONFIG)


def write_trajectory(path: Path, samples: int) -> None:
    robot_lengths = dgpsolver.read_config(CONFIG).robot.lengths
    s = np.linspace(0.0, 1.0, samples)
    lengths = robot_lengths[None, :] + (np.array(TO) - robot_lengths)[None, :] * s[:, None]
    with open(path, "w", encoding="utf-8") as f:
        f.write("t," + ",".join(f"rho_{i + 1}" for i in range(len(TO))) + "\n")
        for k in range(0, samples, 10_000):
            block = np.column_stack([s[k:k + 10_000], lengths[k:k + 10_000]])
            f.write("".join(",".join(f"{v:.12g}" for v in row) + "\n" for row in block.tolist()))


def run(command: list[str], env: dict[str, str]) -> tuple[float, float, str]:
    """(wall seconds, peak resident MB, stdout) of one child process, its own peak (wait4)."""
    with tempfile.TemporaryFile(mode="w+") as out, tempfile.TemporaryFile(mode="w+") as err:
        start = time.perf_counter()
        proc = subprocess.Popen(command, stdout=out, stderr=err, text=True, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        seconds = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if proc.returncode not in (0, 3):
            raise SystemExit(f"bench_track_rows: {' '.join(command)} failed ({proc.returncode}):\n{err.read()}")
        return seconds, usage.ru_maxrss / 1024, out.read()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", default="1000,10000,100000", help="values of N, comma separated")
    parser.add_argument("--threads", type=int, default=1, help="engine threads (default 1)")
    args = parser.parse_args()
    env = {**os.environ, "PYTHONPATH": str(ROOT / "python")}
    figures = []
    print(f"{'samples':>9} {'file MB':>8} {'wall s':>8} {'peak MB':>8}   {'read':>6} {'engine':>7} {'result':>7}"
          f" {'write':>6}   (seconds, library in another process)")
    with tempfile.TemporaryDirectory() as folder:
        for samples in [int(v) for v in args.samples.split(",")]:
            path = Path(folder) / f"traj_{samples}.csv"
            write_trajectory(path, samples)
            seconds, peak, _ = run([sys.executable, "-m", "dgpsolver", "track", str(CONFIG), str(path), "-o",
                                    str(Path(folder) / f"out_{samples}"), "--quiet", "--threads", str(args.threads)],
                                   env)
            _, phase_peak, out = run([sys.executable, "-c", PHASES, str(path), str(Path(folder) / f"lib_{samples}"),
                                      str(args.threads)], env)
            phases = json.loads(out)
            size = path.stat().st_size / 1e6
            print(f"{samples:>9} {size:>8.1f} {seconds:>8.2f} {peak:>8.0f}   {phases['read']:>6.2f}"
                  f" {phases['engine']:>7.2f} {phases['result']:>7.2f} {phases['write']:>6.2f}")
            figures.append({"samples": samples, "file_mb": size, "wall_seconds": seconds, "peak_mb": peak,
                            "phases_seconds": phases, "phases_peak_mb": phase_peak})
            path.unlink()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps({"threads": args.threads, "load_average": os.getloadavg()[0], "runs": figures},
                              indent=1) + "\n")


if __name__ == "__main__":
    main()
