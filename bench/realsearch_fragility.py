"""How many real solutions the record robots keep when built to a tolerance.

    .venv/bin/python bench/realsearch_fragility.py [--cables 3 4 5 6] [--samples 100] [--seed 1]

For each examples/best_<m>_cables.txt and each tolerance (units of rho_1, on every
coordinate and length of the reduced parameter vector (4.54)), `--samples` perturbed robots
are solved in full; printed: the fraction that keep the record count, and the mean, least
and largest real count. Writes bench/out/realsearch_fragility.json.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from dgpsolver import read_config
from dgpsolver import search as rs

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TOLERANCES = (1e-6, 1e-5, 1e-4, 1e-3, 1e-2)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cables", type=int, nargs="+", default=[3, 4, 5, 6])
    ap.add_argument("--samples", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rows = []
    print(f"{'m':>2} {'record':>6} {'tolerance':>9} {'kept':>6} {'mean':>6} {'least':>5} {'most':>5} {'short':>5} {'s':>6}")
    for m in args.cables:
        p = rs.reduce_robot(read_config(os.path.join(ROOT, "examples", f"best_{m}_cables.txt")).robot)
        for tol in TOLERANCES:
            began = time.monotonic()
            f = rs.fragility(m, p, tol, samples=args.samples, seed=args.seed)
            c = np.array(f.counts)
            rows.append({"m": m, "record": f.real, "tolerance": tol, "kept": f.kept, "counts": f.counts,
                         "incomplete": f.incomplete, "seconds": time.monotonic() - began})
            print(f"{m:>2} {f.real:>6} {tol:>9.0e} {f.kept:>6.2f} {c.mean():>6.1f} {c.min():>5} {c.max():>5} "
                  f"{f.incomplete:>5} {rows[-1]['seconds']:>6.1f}", flush=True)
    out = os.path.join(ROOT, "bench", "out", "realsearch_fragility.json")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w", encoding="utf-8") as fh:
        json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
