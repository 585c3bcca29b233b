"""A five-cable robot with an exact double root, in integers (examples/special/double_root.txt).

The platform hangs at the identity rotation with its anchors at P_i and its cables along
integer vectors d_i of integer length (Pythagorean quadruples), so that the pose solves the
all-taut equations exactly for positive multipliers lambda_i chosen with exact rationals.
Moving G along the load's line keeps that pose an equilibrium (the load's moment about any
point of that line is the same), and the Jacobian's determinant at the pose, a polynomial
in G's height s, vanishes at a rational s*: another branch of solutions crosses the pose
there, which makes it a double root. Everything is then scaled to integers, which doubles
hold exactly, so the robot as the engine reads it has the double root, not a neighbour.

Usage: python bench/double_root_robot.py [OUTPUT]   (prints the robot and what it checked)"""

from __future__ import annotations

import sys
from fractions import Fraction as Q
from math import lcm

# platform anchors (world frame at the identity rotation) and the cables' vectors to the base
P = [(1, 1, 1), (3, 1, 1), (2, 2, 1), (3, 2, 1), (-2, -3, 1)]
D = [(6, 2, -9), (-2, 6, -9), (-6, -2, -9), (2, -6, -9), (4, 4, -7)]  # lengths 11, 11, 11, 11, 9
LOAD = (0, 0, 10)


def cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def nullspace(rows):
    """Rational basis of the null space of a list of rows (Gauss-Jordan)."""
    rows = [[Q(x) for x in r] for r in rows]
    n = len(rows[0])
    pivots, r = [], 0
    for c in range(n):
        p = next((i for i in range(r, len(rows)) if rows[i][c] != 0), None)
        if p is None:
            continue
        rows[r], rows[p] = rows[p], rows[r]
        rows[r] = [x / rows[r][c] for x in rows[r]]
        for i in range(len(rows)):
            if i != r and rows[i][c] != 0:
                rows[i] = [a - rows[i][c] * b for a, b in zip(rows[i], rows[r])]
        pivots.append(c)
        r += 1
    free = [c for c in range(n) if c not in pivots]
    basis = []
    for f in free:
        v = [Q(0)] * n
        v[f] = Q(1)
        for i, c in enumerate(pivots):
            v[c] = -rows[i][f]
        basis.append(v)
    return basis


def det(m):
    m = [list(r) for r in m]
    n, d = len(m), Q(1)
    for c in range(n):
        p = next((i for i in range(c, n) if m[i][c] != 0), None)
        if p is None:
            return Q(0)
        if p != c:
            m[c], m[p], d = m[p], m[c], -d
        d *= m[c][c]
        for i in range(c + 1, n):
            f = m[i][c] / m[c][c]
            m[i] = [a - f * b for a, b in zip(m[i], m[c])]
    return d


class Dual:
    """a + b eps, eps^2 = 0, over the rationals: exact first derivatives."""

    def __init__(self, a, b=0):
        self.a, self.b = Q(a), Q(b)

    def __add__(self, o):
        o = o if isinstance(o, Dual) else Dual(o)
        return Dual(self.a + o.a, self.b + o.b)

    __radd__ = __add__

    def __sub__(self, o):
        o = o if isinstance(o, Dual) else Dual(o)
        return Dual(self.a - o.a, self.b - o.b)

    def __rsub__(self, o):
        return Dual(o) - self

    def __mul__(self, o):
        o = o if isinstance(o, Dual) else Dual(o)
        return Dual(self.a * o.a, self.a * o.b + self.b * o.a)

    __rmul__ = __mul__


def equations(u, a, b, r, load):
    """The all-taut equations (bench/singular_peer.py's form): x, q, lambda."""
    x, q, lam = u[0:3], u[3:7], u[7:]
    q0, q1, q2, q3 = q
    rot = [[q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3, 2 * (q1 * q2 - q0 * q3), 2 * (q1 * q3 + q0 * q2)],
           [2 * (q1 * q2 + q0 * q3), q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3, 2 * (q2 * q3 - q0 * q1)],
           [2 * (q1 * q3 - q0 * q2), 2 * (q2 * q3 + q0 * q1), q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3]]
    eqs = [q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3 - 1]
    force = [Dual(f) for f in load]
    moment = [x[1] * load[2] - x[2] * load[1], x[2] * load[0] - x[0] * load[2], x[0] * load[1] - x[1] * load[0]]
    for i in range(len(a)):
        rb = [sum((rot[k][j] * b[i][j] for j in range(3)), Dual(0)) for k in range(3)]
        d = [a[i][k] - x[k] - rb[k] for k in range(3)]
        eqs.append(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - r[i])
        p = [x[k] + rb[k] for k in range(3)]
        c = cross(p, a[i])
        force = [force[k] + lam[i] * d[k] for k in range(3)]
        moment = [moment[k] + lam[i] * c[k] for k in range(3)]
    return eqs + force + moment


def jacobian(u, a, b, r, load):
    n = len(u)
    cols = []
    for j in range(n):
        du = [Dual(u[k], 1 if k == j else 0) for k in range(n)]
        cols.append([e.b for e in equations(du, a, b, r, load)])
    return [[cols[j][i] for j in range(n)] for i in range(n)]


def robot_at(s, lam, g_xy):
    """Base anchors, platform anchors relative to G, G, squared lengths, with G at height s."""
    g = (g_xy[0], g_xy[1], s)
    a = [tuple(Q(p[k] + d[k]) for k in range(3)) for p, d in zip(P, D)]
    b = [tuple(Q(p[k]) - g[k] for k in range(3)) for p in P]
    r = [Q(sum(x * x for x in d)) for d in D]
    u = [g[0], g[1], g[2], Q(1), Q(0), Q(0), Q(0)] + list(lam)
    return a, b, r, u, g


def main(out: str | None) -> None:
    # lambda: horizontal force and vertical moment (about O) zero; positive
    m = [cross(p, d) for p, d in zip(P, D)]
    rows = [[d[0] for d in D], [d[1] for d in D], [c[2] for c in m]]
    basis = nullspace(rows)
    combinations = ([c1 * x + c2 * y for x, y in zip(*basis)] for c1 in range(-10, 11) for c2 in range(-10, 11))
    lam = next(v for v in combinations if all(x > 0 for x in v))
    scale = Q(LOAD[2]) / -sum(l * d[2] for l, d in zip(lam, D))
    lam = [l * scale for l in lam]  # sum lambda_i d_i + F = 0
    moment = [sum(l * c[k] for l, c in zip(lam, m)) for k in range(3)]
    # G x F = -M: G_y W = -M_x, -G_x W = -M_y
    g_xy = (moment[1] / LOAD[2], -moment[0] / LOAD[2])
    # det J(s): a polynomial of degree <= 12 in s; interpolate it exactly
    nodes = [Q(k) for k in range(13)]
    values = []
    for s in nodes:
        a, b, r, u, _ = robot_at(s, lam, g_xy)
        assert all(e.a == 0 for e in equations([Dual(x) for x in u], a, b, r, LOAD)), "not a solution"
        values.append(det(jacobian(u, a, b, r, LOAD)))
    coeffs = newton_coefficients(nodes, values)
    # with five cables the pose's tangent space is a line, the reduced Hessian a number,
    # and the load's part of it is linear in G's height: det J(s) is affine in s
    if any(c != 0 for c in coeffs[2:]) or coeffs[1] == 0:
        sys.exit("det J(s) is not affine in s")
    s = -coeffs[0] / coeffs[1]
    a, b, r, u, g = robot_at(s, lam, g_xy)
    assert det(jacobian(u, a, b, r, LOAD)) == 0
    # scale to integers: the pose's equations are homogeneous in the lengths' unit
    k = lcm(*(v.denominator for v in list(g)))
    a = [[x * k for x in p] for p in a]
    bw = [[(x + gk) * k for x, gk in zip(p, g)] for p in b]  # platform anchors, world frame
    g = [x * k for x in g]
    lengths = [sum(x * x for x in d) ** 0.5 * k for d in D]
    assert all(float(v).is_integer() for v in [*sum(a, []), *sum(bw, []), *g]) and all(float(L).is_integer() for L in lengths)
    text = (
        "Coordinates Points A: " + "; ".join(", ".join(str(int(x)) for x in p) for p in a) + "\n"
        "Coordinates Points B: " + "; ".join(", ".join(str(int(x)) for x in p) for p in bw) + "\n"
        f"Coordinates Point G: {', '.join(str(int(x)) for x in g)}\n"
        f"Load: {', '.join(str(x) for x in LOAD)}\n"
        f"Cable Lengths: {', '.join(str(int(L)) for L in lengths)}\n"
        "CONFIG\nRandomSeed: 1\nEND\n"
    )
    print(f"lambda = {[str(l) for l in lam]}, G height s* = {s} scale {k}")
    print(text, end="")
    if out:
        with open(out, "w") as f:
            f.write(text)


def newton_coefficients(nodes, values):
    c = list(values)
    for j in range(1, len(nodes)):
        for i in range(len(nodes) - 1, j - 1, -1):
            c[i] = (c[i] - c[i - 1]) / (nodes[i] - nodes[i - j])
    return c


def evaluate(nodes, coeffs, s):
    v = coeffs[-1]
    for i in range(len(coeffs) - 2, -1, -1):
        v = v * (s - nodes[i]) + coeffs[i]
    return v


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
