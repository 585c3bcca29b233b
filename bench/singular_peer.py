"""Independent truth from Singular (Debian package singular, installed by
scripts/install.sh): the number of solutions of a group's all-taut system, with
multiplicity, from an exact Groebner basis over the integers modulo a prime.

The system is written here apart from the engine's model, from the robot's decimal data as
exact rationals: position x of G, unit quaternion q (R(q) homogeneous quadratic), one
multiplier l_i = tau_i / rho_i per taut cable, moments about the origin. Each pose is met
twice (q and -q), so the count of poses is half of Singular's vdim; a set of solutions of
positive dimension gives dim >= 1 (vdim -1), no solution at all dim -1.

Usage: python bench/singular_peer.py CONFIG GROUP (GROUP: 1-based cables, e.g. 123)."""

from __future__ import annotations

import subprocess
import sys
from fractions import Fraction
from typing import Sequence

PRIME = 32003


def _rational(v: float) -> Fraction:
    return Fraction(repr(float(v)))


def _variables(group: Sequence[int]) -> list[str]:
    return ["x", "y", "z", "q0", "q1", "q2", "q3"] + [f"l{k + 1}" for k in range(len(group))]


def _ideal(a: Sequence[Sequence[float]], b: Sequence[Sequence[float]], g: Sequence[float],
           load: Sequence[float], lengths: Sequence[float], group: Sequence[int]) -> str:
    """The ring and the ideal I of the all-taut system of the cables `group` (0-based)."""
    names = _variables(group)
    lam = names[7:]

    def c(v: Fraction) -> str:
        return f"({v.numerator}/{v.denominator})"

    rot = [["q0^2+q1^2-q2^2-q3^2", "2*(q1*q2-q0*q3)", "2*(q1*q3+q0*q2)"],
           ["2*(q1*q2+q0*q3)", "q0^2-q1^2+q2^2-q3^2", "2*(q2*q3-q0*q1)"],
           ["2*(q1*q3-q0*q2)", "2*(q2*q3+q0*q1)", "q0^2-q1^2-q2^2+q3^2"]]
    x = ["x", "y", "z"]
    f = [_rational(v) for v in load]
    force = [c(f[r]) for r in range(3)]
    moment = [f"(y*{c(f[2])}-z*{c(f[1])})", f"(z*{c(f[0])}-x*{c(f[2])})", f"(x*{c(f[1])}-y*{c(f[0])})"]
    equations = ["q0^2+q1^2+q2^2+q3^2-1"]
    for k, i in enumerate(group):
        bi = [_rational(b[i][j]) - _rational(g[j]) for j in range(3)]
        ai = [_rational(a[i][j]) for j in range(3)]
        rb = ["(" + "+".join(f"{c(bi[j])}*({rot[r][j]})" for j in range(3)) + ")" for r in range(3)]
        d = [f"({c(ai[r])}-{x[r]}-{rb[r]})" for r in range(3)]
        equations.append("+".join(f"{d[r]}^2" for r in range(3)) + f"-{c(_rational(lengths[i]) ** 2)}")
        force = [force[r] + f"+{lam[k]}*{d[r]}" for r in range(3)]
        p = [f"({x[r]}+{rb[r]})" for r in range(3)]
        cross = [f"({p[1]}*{c(ai[2])}-{p[2]}*{c(ai[1])})", f"({p[2]}*{c(ai[0])}-{p[0]}*{c(ai[2])})",
                 f"({p[0]}*{c(ai[1])}-{p[1]}*{c(ai[0])})"]
        moment = [moment[r] + f"+{lam[k]}*{cross[r]}" for r in range(3)]
    equations += force + moment
    return f"ring r = {PRIME}, ({','.join(names)}), dp;\nideal I = {','.join(equations)};\n"


def _singular(text: str, timeout: float) -> list[str]:
    """Singular's printed values for the input `text`."""
    return subprocess.run(["Singular", "-q"], input=text, capture_output=True, text=True, timeout=timeout,
                          check=True).stdout.split()


def singular_input(a, b, g, load, lengths, group: Sequence[int]) -> str:
    """Singular's input for the all-taut system of the cables `group` (0-based)."""
    return _ideal(a, b, g, load, lengths, group) + "ideal J = std(I);\nprint(dim(J)); print(vdim(J));\nquit;\n"


def count(a, b, g, load, lengths, group: Sequence[int], timeout: float = 600) -> tuple[int, int]:
    """(dimension, number of poses with multiplicity) of the group's solution set; the
    number is -1 for a set of positive dimension and 0 for none."""
    out = _singular(singular_input(a, b, g, load, lengths, group), timeout)
    dim, vdim = int(out[0]), int(out[1])
    return dim, (vdim // 2 if dim == 0 else (0 if dim < 0 else -1))


def curve_degree(a, b, g, load, lengths, group: Sequence[int], timeout: float = 600) -> int:
    """The degree of the group's set of solutions of dimension 1 in the unknowns (x, q,
    lambda), the sum of its curves' degrees: vdim of the ideal with one generic hyperplane
    added, which misses the isolated solutions and meets each curve in as many points as
    its degree. A line of tensions at a fixed pose has degree 1 and a twin line at -q; a
    full turn of the platform about an axis is one curve through q and -q, of degree 4 (q
    linear in the cosine and sine of the half angle, x quadratic)."""
    names = _variables(group)
    coefficients = [3, -5, 7, 2, 11, -13, 17, 19, -23, 29, 31, -37, 41]
    plane = "+".join(f"({c})*{n}" for c, n in zip(coefficients, names)) + "-43"
    text = (_ideal(a, b, g, load, lengths, group)
            + f"ideal J = std(I + ideal({plane}));\nprint(dim(J)); print(vdim(J));\nquit;\n")
    out = _singular(text, timeout)
    dim, vdim = int(out[0]), int(out[1])
    if dim != 0:
        raise ValueError(f"the solution set has dimension {dim + 1} or more: no curve degree")
    return vdim


def local_multiplicity(a, b, g, load, lengths, group: Sequence[int], point: Sequence[Fraction],
                       timeout: float = 600) -> int:
    """The multiplicity of the exact rational solution `point` (x, q, lambda_i = tau_i /
    rho_i): vdim of the ideal moved to the origin, in a local ordering (ds); 0 when the
    point is no solution."""
    names = _variables(group)

    def c(v: Fraction) -> str:
        return f"({v.numerator}/{v.denominator})"

    shift = ",".join(f"{n}+{c(Fraction(v))}" for n, v in zip(names, point, strict=True))
    text = (_ideal(a, b, g, load, lengths, group) + f"ring s = {PRIME}, ({','.join(names)}), ds;\n"
            f"map phi = r, {shift};\nideal J = std(phi(I));\nprint(vdim(J));\nquit;\n")
    out = _singular(text, timeout)
    return int(out[0])


if __name__ == "__main__":
    sys.path.insert(0, "python")
    from dgpsolver import read_config

    robot = read_config(sys.argv[1]).robot
    cables = [int(ch) - 1 for ch in sys.argv[2]]
    print(count(robot.a, robot.b, robot.g, robot.load, robot.lengths, cables))
