"""PHCpack peer for the direct geometrico-static problem (DGP) benchmarks.

Builds the DGP polynomial system of an m-cable robot (m = 2..6) in PHCpack's
input format, solves it with the blackbox solver ``phc -b`` and parses the
result, so that its root counts and timings can be compared with dgpsolver.

Unknowns (N = 7 + m): platform position x1 x2 x3, unit quaternion q0..q3 and
cable force-to-length ratios l1..lm.  Equations (N): unit quaternion, m cable
lengths, 3 force and 3 moment balances (moments about the origin).

Requires the ``phc`` binary (Debian package ``phcpack``).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import time
from fractions import Fraction
from pathlib import Path

import numpy as np


# ---------------------------------------------------------------------------
# Minimal sparse polynomial arithmetic.  Coefficients are Fractions so that the
# expansion is exact: each float coefficient is rounded once, when printed.
# ---------------------------------------------------------------------------

class Poly:
    """Sparse polynomial: {exponent tuple: Fraction}, all over nvars variables."""

    __slots__ = ("nvars", "terms")

    def __init__(self, nvars: int, terms: dict | None = None):
        self.nvars = nvars
        self.terms = {} if terms is None else {k: v for k, v in terms.items() if v != 0}

    @classmethod
    def const(cls, nvars: int, c) -> "Poly":
        return cls(nvars, {(0,) * nvars: Fraction(c)})

    @classmethod
    def var(cls, nvars: int, j: int) -> "Poly":
        e = [0] * nvars
        e[j] = 1
        return cls(nvars, {tuple(e): Fraction(1)})

    def _lift(self, other) -> "Poly":
        return other if isinstance(other, Poly) else Poly.const(self.nvars, other)

    def __add__(self, other):
        other = self._lift(other)
        t = dict(self.terms)
        for k, v in other.terms.items():
            t[k] = t.get(k, Fraction(0)) + v
        return Poly(self.nvars, t)

    __radd__ = __add__

    def __neg__(self):
        return Poly(self.nvars, {k: -v for k, v in self.terms.items()})

    def __sub__(self, other):
        return self + (-self._lift(other))

    def __rsub__(self, other):
        return self._lift(other) - self

    def __mul__(self, other):
        other = self._lift(other)
        t: dict = {}
        for k1, v1 in self.terms.items():
            for k2, v2 in other.terms.items():
                k = tuple(a + b for a, b in zip(k1, k2))
                t[k] = t.get(k, Fraction(0)) + v1 * v2
        return Poly(self.nvars, t)

    __rmul__ = __mul__

    def degree(self) -> int:
        return max((sum(k) for k in self.terms), default=0)

    def to_phc(self, names: list[str]) -> str:
        """PHCpack text of the polynomial (without the terminating ';')."""
        if not self.terms:
            return "0"
        # Graded order (highest degree first) keeps the files readable.
        keys = sorted(self.terms, key=lambda k: (-sum(k), [-e for e in k]))
        out = []
        for k in keys:
            c = float(self.terms[k])
            sign = "-" if c < 0 else "+"
            mono = "*".join(
                names[j] if e == 1 else f"{names[j]}^{e}"
                for j, e in enumerate(k) if e
            )
            # 17 significant digits round-trip a double exactly.
            coef = f"{abs(c):.16E}"
            out.append(f"{sign} {coef}*{mono}" if mono else f"{sign} {coef}")
        return " ".join(out)


def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def _cross(u, v):
    return [u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0]]


def variable_names(m: int) -> list[str]:
    """Unknowns in the order used for every solution vector returned here."""
    return ["x1", "x2", "x3", "q0", "q1", "q2", "q3"] + [f"l{i + 1}" for i in range(m)]


def dgp_polynomials(a, b, load, rho) -> tuple[list[Poly], list[str]]:
    """The N = 7 + m DGP polynomials and the variable names."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    load = np.asarray(load, dtype=float).reshape(3)
    rho = np.asarray(rho, dtype=float).reshape(-1)
    m = a.shape[0]
    if not (2 <= m <= 6) or a.shape != (m, 3) or b.shape != (m, 3) or rho.shape != (m,):
        raise ValueError("expected a, b of shape (m, 3), rho of shape (m,), 2 <= m <= 6")

    names = variable_names(m)
    n = len(names)
    v = [Poly.var(n, j) for j in range(n)]
    x = v[0:3]
    q0, q1, q2, q3 = v[3:7]
    lam = v[7:]

    # Homogeneous quadratic rotation: no division by |q|^2, the norm
    # equation below pins |q| = 1 instead.
    R = [[q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
         [2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1)],
         [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3]]

    eqs = [q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3 - 1]
    force = [Poly.const(n, float(load[k])) for k in range(3)]
    moment = _cross(x, [float(c) for c in load])
    for i in range(m):
        ai = [float(c) for c in a[i]]
        bi = [float(c) for c in b[i]]
        p = [R[r][0] * bi[0] + R[r][1] * bi[1] + R[r][2] * bi[2] for r in range(3)]
        d = [ai[k] - x[k] - p[k] for k in range(3)]
        eqs.append(_dot(d, d) - float(rho[i]) ** 2)
        force = [force[k] + lam[i] * d[k] for k in range(3)]
        # (x + p_i) x (l_i d_i) reduces to l_i (x + p_i) x a_i.
        arm = _cross([x[k] + p[k] for k in range(3)], ai)
        moment = [moment[k] + lam[i] * arm[k] for k in range(3)]
    eqs += force + moment
    return eqs, names


def phc_system_text(a, b, load, rho) -> str:
    """The DGP system in PHCpack input format ("N N" header, one ';' per polynomial)."""
    eqs, names = dgp_polynomials(a, b, load, rho)
    lines = [f"{len(eqs)} {len(names)}"]
    lines += [f" {e.to_phc(names)};" for e in eqs]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------
# Running phc and reading its output file.
# ---------------------------------------------------------------------------

_FLOAT = r"[-+]?\d*\.?\d+(?:[Ee][-+]?\d+)?"
_COORD_RE = re.compile(rf"^\s*(\w+)\s*:\s*({_FLOAT})\s+({_FLOAT})\s*$")
_DIAG_RE = re.compile(r"^==\s*err\s*:.*=\s*res\s*:\s*\S+\s*(?:=\s*(.*?)\s*)?==\s*$")
_PATHS_RE = re.compile(r"#regu\s*:\s*(\d+)\s*=\s*#sing\s*:\s*(\d+)\s*=\s*#clus\s*:\s*(\d+)"
                       r"\s*=\s*#infi\s*:\s*(\d+)\s*=\s*#fail\s*:\s*(\d+)")


def phc_binary() -> str:
    exe = shutil.which("phc")
    if exe is None:
        raise FileNotFoundError("phc not found on PATH (Debian package: phcpack)")
    return exe


def phc_command(input_file, output_file, threads: int = 1) -> list[str]:
    """Command line of the blackbox solver; -tN spreads path tracking over N tasks. -0 fixes
    the seed of phc's random numbers: with a seed from the clock its mixed volume of the
    two-cable system came out 0 in about one run of many, and phc fell back on a
    linear-product start system of 4968 paths (45 minutes instead of one)."""
    cmd = [phc_binary(), "-0", "-b"]
    if threads > 1:
        cmd.append(f"-t{int(threads)}")
    return cmd + [str(input_file), str(output_file)]


def _parse_solution_list(lines: list[str]):
    """Solutions of one 'THE SOLUTIONS' list: [(dict name -> complex, kind)]."""
    sols = []
    cur: dict = {}
    in_vec = False
    for line in lines:
        s = line.strip()
        if s.startswith("the solution for t"):
            cur, in_vec = {}, True
            continue
        if in_vec:
            mt = _COORD_RE.match(line)
            if mt:
                cur[mt.group(1)] = complex(float(mt.group(2)), float(mt.group(3)))
                continue
            md = _DIAG_RE.match(s)
            if md:
                sols.append((cur, (md.group(1) or "").strip()))
            in_vec = False
    return sols


def _list_count(lines: list[str], i: int) -> int | None:
    """Count from the "<count> <dimension>" header following line i."""
    for l in lines[i + 1:i + 4]:
        head = l.split()
        if len(head) == 2 and head[0].isdigit() and head[1].isdigit():
            return int(head[0])
    return None


def parse_phc_output(text: str, names: list[str] | None = None) -> dict:
    """Counts and solutions from a ``phc -b`` output file.

    The last 'THE SOLUTIONS' list is the post-processed one; its per-solution
    verdict ('real regular', 'complex singular', ...) decides what is kept.
    """
    lines = text.splitlines()
    starts = [i for i, l in enumerate(lines) if l.strip().startswith("THE SOLUTIONS")]
    block = lines[starts[-1]:] if starts else []
    parsed = _parse_solution_list(block)

    summary = [l.strip() for l in lines
               if _PATHS_RE.search(l)
               or l.strip().startswith(("Number of ", "A list of ", "total degree",
                                        "mixed volume", "stable mixed volume",
                                        "The total elapsed wall clock time"))]

    # One path per start solution.  The final list holds every path only
    # without multitasking (phc -t keeps just the regular ones), so count the
    # start solutions; the '#regu ... #fail' tallies are the fallback.
    paths = None
    for i, l in enumerate(lines):
        if l.strip().startswith("START SOLUTIONS"):
            paths = _list_count(lines, i)
            break
    if paths is None:
        for l in lines:
            mp = _PATHS_RE.search(l)
            if mp:
                paths = sum(int(g) for g in mp.groups())

    order = names
    if order is None:
        order = list(parsed[0][0]) if parsed else []
        # phc prints variables in its own symbol order; restore ours when it is a DGP system.
        if len(order) >= 9 and sorted(order) == sorted(variable_names(len(order) - 7)):
            order = variable_names(len(order) - 7)
    kinds, sols = [], []
    for vals, kind in parsed:
        kinds.append(kind)
        if "regular" in kind and "infinity" not in kind:
            sols.append(np.array([vals.get(nm, np.nan) for nm in order], dtype=complex))
    return {"paths": paths, "finite": len(sols), "solutions": sols,
            "kinds": kinds, "summary": summary, "variables": order}


def run_phc_blackbox(system_text: str, workdir, threads: int = 1, timeout=None) -> dict:
    """Solve ``system_text`` with ``phc -b`` in ``workdir``.

    Returns seconds (wall time of the phc process), paths (paths tracked),
    finite (number of finite regular solutions), solutions (complex arrays in
    the input variable order), kinds, summary (phc's count lines), command.
    """
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    inp, out = workdir / "system.phc", workdir / "system.out"
    inp.write_text(system_text)  # phc appends its solutions here: rewrite each run
    if out.exists():
        out.unlink()  # phc would otherwise ask on stdin whether to overwrite
    cmd = phc_command(inp.name, out.name, threads)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=workdir, stdin=subprocess.DEVNULL,
                          capture_output=True, text=True, timeout=timeout)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0 or not out.exists():
        raise RuntimeError(f"phc failed ({proc.returncode}): {proc.stderr or proc.stdout}")
    res = parse_phc_output(out.read_text())
    res.update(seconds=seconds, command=cmd, threads=threads)
    return res


def distinct_poses(solutions, tol: float = 1e-6, huge: float = 1e6, slack_tol: float | None = None) -> int:
    """Distinct physical poses: (x, q, l) and (x, -q, l) are one pose.

    Solutions with norm above ``huge`` are dropped.  With ``slack_tol``, so are
    those with some |l_i| <= slack_tol: for m = 2 the system also admits poses
    hanging from one cable while the other is exactly at length with no tension.
    """
    reps: list[np.ndarray] = []
    for s in solutions:
        s = np.asarray(s, dtype=complex)
        if not np.all(np.isfinite(s)) or np.linalg.norm(s) > huge:
            continue
        if slack_tol is not None and np.min(np.abs(s[7:])) <= slack_tol:
            continue
        s = s.copy()
        # Canonical sign of q: its largest-modulus component has positive real part.
        q = s[3:7]
        j = int(np.argmax(np.abs(q)))
        if q[j].real < 0 or (q[j].real == 0 and q[j].imag < 0):
            s[3:7] = -q
        scale = max(1.0, float(np.linalg.norm(s)))
        if not any(np.linalg.norm(s - r) <= tol * scale for r in reps):
            reps.append(s)
    return len(reps)


def residuals(solution, a, b, load, rho) -> np.ndarray:
    """Residuals of the DGP equations at a (complex) solution, for sanity checks."""
    s = np.asarray(solution, dtype=complex)
    x, (q0, q1, q2, q3), lam = s[0:3], s[3:7], s[7:]
    R = np.array([[q0*q0 + q1*q1 - q2*q2 - q3*q3, 2*(q1*q2 - q0*q3), 2*(q1*q3 + q0*q2)],
                  [2*(q1*q2 + q0*q3), q0*q0 - q1*q1 + q2*q2 - q3*q3, 2*(q2*q3 - q0*q1)],
                  [2*(q1*q3 - q0*q2), 2*(q2*q3 + q0*q1), q0*q0 - q1*q1 - q2*q2 + q3*q3]])
    a, b = np.asarray(a, float), np.asarray(b, float)
    load, rho = np.asarray(load, float), np.asarray(rho, float)
    p = b @ R.T
    d = a - x - p
    r = [q0*q0 + q1*q1 + q2*q2 + q3*q3 - 1]
    r += list(np.sum(d * d, axis=1) - rho**2)
    r += list(lam @ d + load)
    r += list(lam @ np.cross(x + p, a) + np.cross(x, load))
    return np.array(r)


def normalise(a, b, load, rho):
    """Centre the anchors, scale lengths by mean(rho) and the load to unit norm."""
    a = np.asarray(a, float)
    a = a - a.mean(axis=0)
    s = float(np.mean(rho))
    load = np.asarray(load, float)
    return a / s, np.asarray(b, float) / s, load / np.linalg.norm(load), np.asarray(rho, float) / s


def _report(tag, robot, workdir, threads):
    text = phc_system_text(*robot)
    res = run_phc_blackbox(text, workdir, threads=threads)
    poses = distinct_poses(res["solutions"])
    taut = distinct_poses(res["solutions"], slack_tol=1e-8)
    worst = max((float(np.max(np.abs(residuals(s, *robot)))) for s in res["solutions"]), default=0.0)
    print(f"{tag}: threads={threads} wall={res['seconds']:.2f}s paths={res['paths']} "
          f"finite={res['finite']} distinct_poses={poses} (all cables taut: {taut}) "
          f"max_residual={worst:.1e}")
    for line in res["summary"]:
        print("    " + line)
    return res


if __name__ == "__main__":
    import argparse
    import tempfile

    ap = argparse.ArgumentParser(description="Solve reference DGP systems with phc -b.")
    ap.add_argument("--threads", type=int, default=1, help="phc tasks (phc -b -tN)")
    ap.add_argument("--skip-m2", action="store_true", help="only the 3-cable robot")
    args = ap.parse_args()
    threads = args.threads
    root = Path(tempfile.mkdtemp(prefix="phc_peer_"))

    if not args.skip_m2:
        # Random 2-cable robot first: a few times cheaper than m = 3, gives the time scale.
        # Expect 40 poses: the 24 of the 2-cable DGP plus 16 hanging from one cable.
        rng = np.random.default_rng(1)
        a2, b2 = rng.normal(size=(2, 3)) * 5, rng.normal(size=(2, 3))
        rho2 = np.linalg.norm(a2 - b2, axis=1) * rng.uniform(0.8, 1.2, size=2)
        _report("2-cable random", normalise(a2, b2, [0, 0, 1], rho2), root / "m2", threads)

    # Reference 3-cable robot: 156 distinct poses (312 solutions with q ~ -q).
    a3 = [[0, 0, 0], [10, 0, 0], [0, 12, 0]]
    b3 = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
    _report("3-cable reference", normalise(a3, b3, [0, 0, 10], [7.5, 10, 9.5]), root / "m3", threads)
    print(f"phc files kept in {root}")
