"""Cost of the certificates: the 57 all-taut groups of a section-5.2 6-cable robot solved
from family starts on one core, with certification on and off, alternating in one process
(`cargo run --example family_speed -- --compare N`), so both see the same machine load.

    .venv/bin/python bench/bench_certify.py [--runs N]

Prints each run's time, the medians and the fastest runs and their ratios (the fastest run
is the one least disturbed by other load), and writes bench/out/bench_certify.json.
The target: certification adds at most 20 % to these solves.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=7, help="runs of each kind (default 7)")
    args = parser.parse_args()
    env = {**os.environ, "RAYON_NUM_THREADS": "1"}
    command = ["cargo", "run", "--release", "-q", "-p", "dgp-core", "--example", "family_speed", "--",
               "--compare", str(args.runs)]
    out = subprocess.run(command, cwd=ROOT, env=env, check=True, capture_output=True, text=True).stdout
    times: dict[str, list[float]] = {"family": [], "family, not certified": []}
    for line in out.splitlines():
        m = re.match(r"(family(?:, not certified)?): total ([0-9.]+) s", line)
        if m:
            times[m.group(1)].append(float(m.group(2)))
    on, off = times["family"], times["family, not certified"]
    if len(on) != args.runs or len(off) != args.runs:
        raise SystemExit(f"bench_certify: unexpected output of family_speed:\n{out}")
    ratio = statistics.median(on) / statistics.median(off)
    print(f"57 groups, one core, {args.runs} runs each, alternating")
    print(f"  certified:     median {statistics.median(on):.3f} s  (runs {', '.join(f'{t:.3f}' for t in on)})")
    print(f"  not certified: median {statistics.median(off):.3f} s  (runs {', '.join(f'{t:.3f}' for t in off)})")
    fastest = min(on) / min(off)
    print(f"  certification adds {100 * (ratio - 1):.1f} % (medians), {100 * (fastest - 1):.1f} % (fastest runs);"
          " target: at most 20 %")
    (ROOT / "bench" / "out").mkdir(parents=True, exist_ok=True)
    (ROOT / "bench" / "out" / "bench_certify.json").write_text(json.dumps(
        {"certified": on, "not_certified": off, "ratio_of_medians": ratio, "ratio_of_fastest": fastest}, indent=1) + "\n")


if __name__ == "__main__":
    main()
