"""Speed of design studies: 6-cable robots per second (all 63 groups, every derived robot of
2..6 cables), on one core and on all cores, and optionally the wall time of a whole study.

Studies start their solves from start systems adapted to the sampler's centre robot (the
default); the same samples are also timed from the generic stored start (--generic-starts),
side by side, with the cost of adapting the starts, which a study pays once.

    .venv/bin/python bench/bench_study.py [--samples-one 3] [--samples-all 6] [--study 500]
    .venv/bin/python bench/bench_study.py --from-log bench/out/study_500   # a study already run
    .venv/bin/python bench/bench_study.py --certify 20   # the certificates' cost to a study

Each measurement runs `run_study` in a fresh folder, so nothing is reused; the samples are
those of seed 1 (the ones `dgpsolver study` draws by default). Results are printed and
written to bench/out/bench_study.json. A busy machine gives lower figures: the load
average is recorded beside them.

--certify N times what a study's worker does for each sample (`solve_sample`: every group,
every derived robot's rows) on samples 0..N-1, with certification on and off, alternating
sample by sample on one core from the same family starts, so both see the same load.
The target: the samples per second fall by at most 25 %.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import dgpsolver
from dgpsolver.study import DEFAULT_SIZES, RobotSource, load_study, run_study, solve_sample
from dgpsolver.study.sampling import HexagonSampler

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "bench" / "out" / "bench_study.json"


def rate(samples: int, workers: int, family: bool = True) -> dict:
    # The one-off adaptation of the starts is timed apart: a long study pays it once.
    starts = family_starts(workers) if family else False
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = run_study(os.path.join(tmp, "study"), samples=samples, seed=1, workers=workers, family_starts=starts)
        seconds = time.perf_counter() - start
    return {"workers": workers, "samples": samples, "starts": "family" if family else "generic",
            "seconds": round(seconds, 2),
            "robots_per_second": round(samples / seconds, 4), "incomplete_rows": result.incomplete,
            "load_average": os.getloadavg()}


_SETUP: dict[int, tuple[float, dgpsolver.FamilyStarts]] = {}


def family_starts(workers: int) -> dgpsolver.FamilyStarts:
    """The start systems a study adapts to the sampler's centre robot, made on `workers` cores."""
    if workers not in _SETUP:
        start = time.perf_counter()
        starts = dgpsolver.family_starts(HexagonSampler().centre(), sizes=range(2, 7), seed=1, threads=workers)
        _SETUP[workers] = (time.perf_counter() - start, starts)
    return _SETUP[workers][1]


def setup_seconds(workers: int) -> float:
    family_starts(workers)
    return _SETUP[workers][0]


def certify_cost(samples: int) -> dict:
    """Samples per second of a study's per-sample work, certification on and off."""
    source, starts = RobotSource(seed=1), family_starts(1)
    seconds = {True: [], False: []}
    for i in range(samples):
        robot = source.robot(i)
        for certify in (True, False) if i % 2 == 0 else (False, True):
            start = time.perf_counter()
            solve_sample(robot, i, DEFAULT_SIZES, seed=1, threads=1, starts=starts, certify=certify)
            seconds[certify].append(time.perf_counter() - start)
    on, off = sum(seconds[True]), sum(seconds[False])
    return {"samples": samples, "certified_seconds": round(on, 2), "not_certified_seconds": round(off, 2),
            "certified_samples_per_second": round(samples / on, 3),
            "not_certified_samples_per_second": round(samples / off, 3),
            "rate_falls_by_percent": round(100 * (1 - off / on), 1), "load_average": os.getloadavg()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples-one", type=int, default=3, help="samples timed on one core (default 3)")
    parser.add_argument("--samples-all", type=int, default=6, help="samples timed on all cores (default 6)")
    parser.add_argument("--study", type=int, help="also time a whole study of this many samples")
    parser.add_argument("--certify", type=int, metavar="N",
                        help="instead, time N samples' work with certification on and off, side by side")
    parser.add_argument("--from-log", metavar="DIR",
                        help="instead, report a study folder already run: its size and the span between"
                             " study.json and results.parquet")
    args = parser.parse_args()
    report: dict = {"cores": os.cpu_count()}
    if args.certify:
        report["certify"] = cost = certify_cost(args.certify)
        print(f"{cost['samples']} samples, one core: certified {cost['certified_samples_per_second']} samples/s,"
              f" not certified {cost['not_certified_samples_per_second']} samples/s; the rate falls by"
              f" {cost['rate_falls_by_percent']} % (target: at most 25 %)", file=sys.stderr)
    elif args.from_log:
        folder = Path(args.from_log)
        result = load_study(str(folder))
        span = (folder / "results.parquet").stat().st_mtime - (folder / "study.json").stat().st_mtime
        report["study"] = {"folder": str(folder), "samples": result.samples, "wall_seconds": round(span, 1)}
    else:
        cores = os.cpu_count() or 1
        for key, samples, workers in [("one_core", args.samples_one, 1), ("all_cores", args.samples_all, cores)]:
            if samples:
                family, generic = rate(samples, workers, True), rate(samples, workers, False)
                report[key] = {"family": family, "generic": generic, "setup_seconds": round(setup_seconds(workers), 2),
                               "speedup": round(family["robots_per_second"] / generic["robots_per_second"], 2)}
                print(f"{key}: {report[key]}", file=sys.stderr)
        if args.study:
            report["study"] = rate(args.study, os.cpu_count() or 1)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    previous = json.loads(OUT.read_text()) if OUT.exists() else {}
    previous.update(report)
    OUT.write_text(json.dumps(previous, indent=1) + "\n")
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
