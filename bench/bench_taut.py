"""Benchmark of the all-taut subproblem (dgpsolver.solve_taut) against PHCpack.

1. Cables {0..m-1} of seeded random 6-cable robots (thesis section 5.2), m = 2..6:
   the default method and the from-scratch "general" one, on 1 thread and on all cores.
2. Every group of 2..6 taut cables of one 6-cable robot (57 groups).
3. The same subproblem solved by ``phc -b`` (bench/phc_peer.py) and by dgpsolver.

Prints a table and writes the figures to bench/out/bench_taut.json.

    .venv/bin/python bench/bench_taut.py [--robots 20] [--general-robots 3]
                                         [--phc-m 2,3] [--phc-threads N] [--no-phc]
"""

from __future__ import annotations

import argparse
import datetime
import itertools
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

import dgpsolver
from dgpsolver.study.sampling import HexagonSampler

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import phc_peer  # noqa: E402

DEFAULT = "parameter-then-general"
CORES = os.cpu_count() or 1
SEED = 1       # robot sampler
SOLVER_SEED = 1  # engine's random choices: same result whatever the thread count
# Build time of the loaded engine, read at import: a rebuild during the run would not be measured.
BUILT = datetime.datetime.fromtimestamp(Path(dgpsolver._core.__file__).stat().st_mtime).astimezone().isoformat(
    timespec="seconds")


def sample_robot(rng: np.random.Generator) -> dgpsolver.Robot:
    """A 6-cable robot as in thesis section 5.2 (mirrors dgp-core's HexagonSampler)."""
    def vertex(radius, i, z):
        t = i * np.pi / 3
        return np.array([radius * np.cos(t), radius * np.sin(t), z])

    a = np.array([vertex(10.0, i, 0.0) + rng.uniform(-2.0, 2.0, 3) for i in range(6)])
    b = np.array([vertex(3.5, i, 1.5) + rng.uniform(-0.5, 0.5, 3) for i in range(6)])
    lengths = rng.uniform(10.0, 16.0, 6)
    return dgpsolver.Robot(a=a, b=b, g=np.zeros(3), load=[0.0, 0.0, 10.0], lengths=lengths)


def sub_robot(robot: dgpsolver.Robot, group) -> dgpsolver.Robot:
    g = list(group)
    return dgpsolver.Robot(a=robot.a[g], b=robot.b[g], g=robot.g, load=robot.load, lengths=robot.lengths[g])


def timed_solve(robot, group=None, method=DEFAULT, threads=1, starts=None):
    t0 = time.perf_counter()
    res = dgpsolver.solve_taut(robot, group=group, method=method, threads=threads, seed=SOLVER_SEED, starts=starts)
    return time.perf_counter() - t0, res


def record(seconds, res, **tags) -> dict:
    return dict(tags, seconds=seconds, found=res.found, expected=res.expected,
                found_zero_tension=res.found_zero_tension, expected_zero_tension=res.expected_zero_tension,
                complete=res.complete, paths=res.paths_tracked, rounds=res.rounds, used_general=res.used_general)


def stats(recs: list[dict]) -> dict:
    secs = sum(r["seconds"] for r in recs)
    return {"solves": len(recs), "mean_ms": 1e3 * secs / len(recs),
            "paths_per_s": sum(r["paths"] for r in recs) / secs,
            "complete": sum(r["complete"] for r in recs) / len(recs)}


def incomplete_lines(recs: list[dict]) -> list[str]:
    out = []
    for r in recs:
        if not r["complete"]:
            zt = (f", zero-tension {r['found_zero_tension']}/{r['expected_zero_tension']}"
                  if r["expected_zero_tension"] else "")
            where = f"robot {r['robot']}" if "robot" in r else f"group {r['group']}"
            out.append(f"  INCOMPLETE {r['method']} m={r['m']} {where} threads={r['threads']}: "
                       f"found {r['found']}/{r['expected']}{zt}, {r['paths']} paths, {r['rounds']} rounds")
    return out


def bench_subproblems(robots, n_general, thread_counts):
    recs, rows = [], []
    for m in range(2, 7):
        group = list(range(m))
        dgpsolver.solve_taut(robots[0], group=group, threads=1)  # warm-up: parses the start data of m
        for method, n in ((DEFAULT, len(robots)), ("general", n_general)):
            if n == 0:
                continue
            row = {"method": method, "m": m, "robots": n}
            for threads in thread_counts:
                rs = [record(*timed_solve(robots[k], group, method, threads),
                             method=method, m=m, robot=k, threads=threads) for k in range(n)]
                recs += rs
                row[threads] = stats(rs)
            rows.append(row)
            print(f"  done: {method} m={m}", file=sys.stderr, flush=True)
    return recs, rows


def bench_all_groups(robot, thread_counts, starts=None):
    """Every group of robot 0 from the generic start, and from `starts` (family starts) when given."""
    groups = [g for m in range(2, 7) for g in itertools.combinations(range(6), m)]
    recs, totals = [], {}
    for label, start in [("generic", None)] + ([("family", starts)] if starts is not None else []):
        for threads in thread_counts:
            rs = [record(*timed_solve(robot, list(g), DEFAULT, threads, start),
                         method=DEFAULT, m=len(g), group=list(g), threads=threads, starts=label) for g in groups]
            recs += rs
            totals[f"{label} {threads}"] = {"starts": label, "threads": threads, "groups": len(rs),
                                            "seconds": sum(r["seconds"] for r in rs),
                                            "paths": sum(r["paths"] for r in rs),
                                            "complete": sum(r["complete"] for r in rs)}
    return recs, totals


def bench_phc(robots, ms, phc_threads):
    out = []
    for m in ms:
        sub = sub_robot(robots[0], range(m))
        # phc_peer's own scaling (centred anchors, unit mean length and load): better conditioned for phc.
        system = phc_peer.phc_system_text(*phc_peer.normalise(sub.a, sub.b, sub.load, sub.lengths))
        for threads in sorted({1, *phc_threads}):
            # Ours at the same thread count, timed next to phc.
            d = record(*timed_solve(sub, None, DEFAULT, threads), method=DEFAULT, threads=threads)
            g = record(*timed_solve(sub, None, "general", threads), method="general", threads=threads)
            print(f"  phc -b m={m} threads={threads} ...", file=sys.stderr, flush=True)
            res = phc_peer.run_phc_blackbox(system, HERE / "out" / "phc" / f"m{m}_t{threads}", threads=threads)
            poses = phc_peer.distinct_poses(res["solutions"])
            # slack_tol drops the m = 2 poses hanging from one cable (one multiplier ~ 0).
            taut = phc_peer.distinct_poses(res["solutions"], slack_tol=1e-8)
            out.append({"m": m, "threads": threads, "ours_default": d, "ours_general": g,
                        "phc": {"seconds": res["seconds"], "paths": res["paths"], "finite": res["finite"],
                                "taut_poses": taut, "zero_tension_poses": poses - taut},
                        "ratio_default": res["seconds"] / d["seconds"],
                        "ratio_general": res["seconds"] / g["seconds"]})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=20, help="random robots per m, default method")
    ap.add_argument("--general-robots", type=int, default=3, help="random robots per m, general method")
    ap.add_argument("--phc-m", default="2,3", help="comma-separated m solved by phc -b")
    ap.add_argument("--phc-threads", type=int, default=None, help="also run phc -b -tN")
    ap.add_argument("--no-phc", action="store_true", help="skip PHCpack")
    args = ap.parse_args()
    if args.robots < 1 or not 0 <= args.general_robots <= args.robots:
        ap.error("need --robots >= 1 and 0 <= --general-robots <= --robots")

    rng = np.random.default_rng(SEED)
    robots = [sample_robot(rng) for _ in range(args.robots)]
    thread_counts = sorted({1, CORES})
    date = datetime.datetime.now().astimezone().isoformat(timespec="seconds")
    load0 = os.getloadavg()

    sub_recs, rows = bench_subproblems(robots, args.general_robots, thread_counts)
    # Start systems adapted to the sampler's centre robot, as a design study makes them once.
    t0 = time.perf_counter()
    starts = dgpsolver.family_starts(HexagonSampler().centre(), sizes=range(2, 7), seed=SOLVER_SEED)
    setup = time.perf_counter() - t0
    grp_recs, totals = bench_all_groups(robots[0], thread_counts, starts)
    phc = [] if args.no_phc else bench_phc(
        robots, [int(s) for s in args.phc_m.split(",") if s],
        [args.phc_threads] if args.phc_threads else [])
    load1 = os.getloadavg()

    p = print
    p(f"dgpsolver {dgpsolver.__version__} all-taut benchmark, {date}")
    p(f"machine: {platform.machine()}, {CORES} cores, {platform.python_implementation()} {platform.python_version()}; "
      f"load average {load0[0]:.2f} at start, {load1[0]:.2f} at end")
    p(f"engine: {Path(dgpsolver._core.__file__).name} built {BUILT}")
    p(f"robots: thesis 5.2 sampler, numpy seed {SEED}; engine seed {SOLVER_SEED}; "
      f"timing: perf_counter per solve, after one warm-up solve per m")
    p()
    p("1. Cables {1..m} of random 6-cable robots: mean wall time per subproblem, paths/s, fraction complete")
    head = "".join(f" | {'threads=' + str(t):^29}" for t in thread_counts)
    p(f"{'method':<22} {'m':>2} {'robots':>6}{head}")
    sub = "".join(f" | {'ms':>9} {'paths/s':>9} {'complete':>8}" for _ in thread_counts)
    p(f"{'':<22} {'':>2} {'':>6}{sub}")
    for row in rows:
        cells = "".join(f" | {row[t]['mean_ms']:9.1f} {row[t]['paths_per_s']:9.0f} {row[t]['complete']:8.2f}"
                        for t in thread_counts)
        p(f"{row['method']:<22} {row['m']:>2} {row['robots']:>6}{cells}")
    for line in incomplete_lines(sub_recs):
        p(line)
    p()
    p(f"2. Robot 0, all {totals['generic 1']['groups']} groups of 2..6 taut cables ({DEFAULT}),"
      " from the generic stored start and from family starts")
    p(f"   (family starts: adapted once to the sampler's centre robot, {setup:.1f} s on all cores, as a study does)")
    p(f"{'starts':>8} {'threads':>7} {'total s':>9} {'paths':>7} {'complete':>9}")
    for tot in totals.values():
        p(f"{tot['starts']:>8} {tot['threads']:>7} {tot['seconds']:9.2f} {tot['paths']:>7}"
          f" {tot['complete']:>5}/{tot['groups']}")
    p(f"  family / generic, one thread: {totals['generic 1']['seconds'] / totals['family 1']['seconds']:.2f}x faster")
    for line in incomplete_lines(grp_recs):
        p(line)
    if phc:
        p()
        p("3. PHCpack (phc -b) and ours on cables {1..m} of robot 0, same thread count")
        p(f"{'m':>2} {'threads':>7} {'phc s':>8} {'phc paths':>9} {'phc taut':>8} {'phc zt':>6} "
          f"{'ours found':>10} {'ours zt':>7} {'default ms':>10} {'general ms':>10} "
          f"{'phc/default':>11} {'phc/general':>11}")
        for e in phc:
            d, g, r = e["ours_default"], e["ours_general"], e["phc"]
            p(f"{e['m']:>2} {e['threads']:>7} {r['seconds']:8.1f} {r['paths']:>9} {r['taut_poses']:>8} "
              f"{r['zero_tension_poses']:>6} {str(d['found']) + '/' + str(d['expected']):>10} "
              f"{str(d['found_zero_tension']) + '/' + str(d['expected_zero_tension']):>7} "
              f"{1e3 * d['seconds']:10.1f} {1e3 * g['seconds']:10.1f} "
              f"{e['ratio_default']:11.0f} {e['ratio_general']:11.0f}")
            if not g["complete"]:
                p(f"  note: ours general m={e['m']} threads={e['threads']} found {g['found']}/{g['expected']}"
                  f", zero-tension {g['found_zero_tension']}/{g['expected_zero_tension']} (incomplete)")
        p("  phc taut: distinct poses (q ~ -q) with every |l_i| > 1e-8; phc zt: the others (one cable slack);")
        p("  ours found / zt: all-taut and zero-tension solutions found/expected (default method)")

    out = HERE / "out" / "bench_taut.json"
    out.parent.mkdir(exist_ok=True)
    summary = [{"method": r["method"], "m": r["m"], "robots": r["robots"],
                "by_threads": {str(t): r[t] for t in thread_counts}} for r in rows]
    data = {"date": date, "cores": CORES, "dgpsolver_version": dgpsolver.__version__, "engine_built": BUILT,
            "load_average": [load0[0], load1[0]], "seed": SEED, "solver_seed": SOLVER_SEED,
            "args": vars(args), "robots": [r.to_dict() for r in robots],
            "subproblems": {"summary": summary, "solves": sub_recs},
            "six_cable_total": {"robot": 0, "family_setup_seconds": setup, "runs": list(totals.values()),
                                "solves": grp_recs},
            "phc": phc}
    out.write_text(json.dumps(data, indent=1) + "\n")
    p(f"\nfigures written to {out.relative_to(HERE.parent)}")


if __name__ == "__main__":
    main()
