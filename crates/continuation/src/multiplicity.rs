//! Certified multiplicity of a singular isolated solution: a region around a point where the
//! Jacobian has corank one is proven to hold exactly k solutions counted with multiplicity,
//! none of them on a set of positive dimension.
//!
//! Krawczyk's test (`certify`) needs a nonsingular Jacobian. At a singular point with a
//! one-dimensional null space the equations split (Lyapunov-Schmidt): with the singular
//! value decomposition J = U S V^H at the point c, v and u the right and left singular
//! vectors of the smallest singular value and W, U' the others, write x = c + v z + W w and
//! G(z, w) = U'^H F(x), g(z, w) = u^H F(x). Then:
//!
//! 1. Krawczyk's operator for w -> G(z, w), with the preconditioner S'^-1 and the
//!    dependence on z bounded by the mean-value form G(z, 0) in G(0, 0) + G_z(X) z, maps a
//!    box B of w into its interior for every z of a disc D (|z| <= r'): for each such z,
//!    G(z, .) has exactly one zero w(z) in B, and w is analytic in z (its Jacobian is
//!    invertible on B). The zeros of F in the cylinder C = c + v D + W B are the points
//!    x(z) = c + v z + W w(z) with h(z) = g(z, w(z)) = 0, and the multiplicity of such a
//!    zero of F is the order of the zero of h (the block of G in w is invertible: the local
//!    rings of F at x(z*) and of h at z* agree).
//! 2. On the circle |z| = r, split into arcs, each arc is held in a disc Z; w(Z) is
//!    enclosed by Krawczyk's operator around the arc's own zero, and h(Z) by the mean-value
//!    form u^H F(x_m) + u^H J(X) (x(Z) - x_m). When every arc's enclosure is a disc that
//!    excludes 0 with room to spare (radius at most half the distance of its centre from 0),
//!    the argument of h changes along each arc by less than pi, and the winding number of h
//!    along the circle, the sum of the jumps of the principal argument between consecutive
//!    enclosures, is exact. By the argument principle it is the number of zeros of h in
//!    |z| < r counted with multiplicity.
//!
//! A set of solutions of positive dimension through the region would give h infinitely
//! many zeros in the disc (a compact analytic set in the open cylinder is finite, so the
//! set would reach the cylinder's side, where h has none); h has finitely many, so every
//! solution in the region is isolated. The region is reported by a box around c that
//! holds the cylinder, so that it can be told apart from other certified boxes. Ball
//! arithmetic (`numbers::ball`) bounds every rounding error; the matrices U, V need not be
//! exactly unitary, only invertible, which is checked with Gershgorin's discs.
//!
//! Two close simple roots (a member of the family next to a double root) pass as a region
//! of multiplicity two as well: the claim is the number of solutions in the region, which
//! is what the paths ending there must match. A Jacobian of corank two or more is left
//! uncertified.

use crate::numbers::ball::Ball;
use crate::system::{homogeneous_box, System};
use nalgebra::{DMatrix, SVector};
use num_complex::Complex64 as C;
use std::f64::consts::PI;

/// A region proven to hold exactly `multiplicity` solutions, counted with multiplicity, all
/// isolated.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiplicityCertificate<const N: usize> {
    /// The point the region is built around (the cluster's end point).
    pub centre: SVector<C, N>,
    /// Radii of a box around the centre that holds the whole region, per coordinate.
    pub radii: SVector<f64, N>,
    pub multiplicity: usize,
}

/// Radii of the disc along the null direction tried, relative to 1 + |c|: the smallest
/// that gives the expected count is kept (a larger disc may take in another solution, a
/// smaller one may miss a near one of a close pair or fall under rounding).
const DISC_RADII: [f64; 5] = [1e-7, 1e-6, 1e-5, 1e-4, 1e-3];
/// Largest half-width of the box of w, relative to 1 + |c|: beyond it the reduction is no
/// longer local.
const LARGEST_BOX: f64 = 1e-4;
/// Arcs of the circle at first, and at most after splitting those whose enclosure is too wide.
const FIRST_ARCS: usize = 32;
const MOST_ARCS: usize = 256;
/// A second singular value below this fraction of the largest: corank two or more.
const SECOND_NULL: f64 = 1e-6;

/// The reduction at c: x = c + v z + W w, G = U'^H F, g = u^H F, and the preconditioner.
struct Reduction<const N: usize> {
    c: [C; N],
    v: [C; N],
    /// Columns of W.
    w: Vec<[C; N]>,
    /// u conjugated, and the rows of U'^H: the projections are plain dot products.
    u_row: [C; N],
    rows: Vec<[C; N]>,
    /// 1 / s_j, j < n: the inverse of U'^H J W = S' at c.
    y: Vec<f64>,
}

impl<const N: usize> Reduction<N> {
    /// v z + W w on balls.
    fn direction(&self, z: Ball, w: &[Ball]) -> [Ball; N] {
        std::array::from_fn(|i| {
            let mut x = z * self.v[i];
            for (wj, column) in w.iter().zip(&self.w) {
                x = x + *wj * column[i];
            }
            x
        })
    }

    /// c + v z + W w on balls.
    fn point(&self, z: Ball, w: &[Ball]) -> [Ball; N] {
        let d = self.direction(z, w);
        std::array::from_fn(|i| Ball::point(self.c[i]) + d[i])
    }

    fn dot(row: &[C; N], f: &[Ball; N]) -> Ball {
        (0..N).fold(Ball::point(C::new(0.0, 0.0)), |sum, i| sum + f[i] * row[i])
    }

    /// (U'^H f, u^H f).
    fn project(&self, f: &[Ball; N]) -> (Vec<Ball>, Ball) {
        (
            self.rows.iter().map(|r| Self::dot(r, f)).collect(),
            Self::dot(&self.u_row, f),
        )
    }
}

/// J d on balls, with jac[k][row] the column k.
fn times<const N: usize>(jac: &[[Ball; N]; N], d: &[Ball; N]) -> [Ball; N] {
    std::array::from_fn(|row| (0..N).fold(Ball::point(C::new(0.0, 0.0)), |sum, k| sum + jac[k][row] * d[k]))
}

fn zero() -> Ball {
    Ball::point(C::new(0.0, 0.0))
}

/// Whether vectors are close enough to orthonormal that their Gram matrix Q^H Q is proven
/// invertible (every Gershgorin disc of it, enclosed in balls, excludes 0): then Q is.
fn gram_invertible<const N: usize>(vectors: &[[C; N]]) -> bool {
    let n = vectors.len();
    (0..n).all(|i| {
        let entry = |j: usize| {
            (0..N).fold(zero(), |sum, k| {
                sum + Ball::point(vectors[i][k].conj()) * Ball::point(vectors[j][k])
            })
        };
        let diagonal = entry(i);
        let off: f64 = (0..n).filter(|&j| j != i).map(|j| entry(j).mag()).sum();
        // |d - 1| + sum |off| < 1 with room for the sums' rounding
        (diagonal - Ball::point(C::new(1.0, 0.0))).mag() + off * (1.0 + 1e-12) < 0.5
    })
}

/// The reduction at c, or why there is none (corank two or more, a matrix not invertible).
fn reduction<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    c: &SVector<C, N>,
    p: &S::Params,
) -> Result<Reduction<N>, String> {
    let (_, jac) = system.residual_and_jacobian(c, p);
    let svd = DMatrix::from_fn(N, N, |r, k| jac[(r, k)]).svd(true, true);
    let (u, vt) = (svd.u.expect("requested"), svd.v_t.expect("requested"));
    let mut order: Vec<usize> = (0..N).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let s = |k: usize| svd.singular_values[order[k]];
    if !(s(0) > 0.0 && s(0).is_finite()) {
        return Err("the Jacobian is zero or not finite at the point".into());
    }
    // relative to the largest singular value, or to 1 where the whole Jacobian is small
    // (every singular value of a vanishing Jacobian is small against the equations' scale)
    let null = SECOND_NULL * s(0).max(1.0);
    if N >= 2 && s(N - 2) < null {
        let corank = (0..N).filter(|&k| s(k) < null).count();
        return Err(format!(
            "the Jacobian has corank {corank} at the point (the reduction to one equation needs corank one)"
        ));
    }
    let right = |k: usize| -> [C; N] { std::array::from_fn(|i| vt[(order[k], i)].conj()) };
    let left = |k: usize| -> [C; N] { std::array::from_fn(|i| u[(i, order[k])]) };
    let reduction = Reduction {
        c: std::array::from_fn(|i| c[i]),
        v: right(N - 1),
        w: (0..N - 1).map(right).collect(),
        u_row: left(N - 1).map(|x| x.conj()),
        rows: (0..N - 1).map(|k| left(k).map(|x| x.conj())).collect(),
        y: (0..N - 1).map(|k| 1.0 / s(k)).collect(),
    };
    let columns: Vec<[C; N]> = reduction.w.iter().copied().chain([reduction.v]).collect();
    let lefts: Vec<[C; N]> = (0..N).map(left).collect();
    if !gram_invertible(&columns) || !gram_invertible(&lefts) {
        return Err("the singular vectors are not numerically orthonormal".into());
    }
    Ok(reduction)
}

/// The equations of the system at its target's coefficients, reduced at c.
struct Reduced<'a, S: System<N, N1>, const N: usize, const N1: usize> {
    system: &'a S,
    coefficients: S::Coefficients<C>,
    red: Reduction<N>,
}

/// The box `b0` that holds w(z) for every z of the disc D' the arcs lie in, and G_w over
/// D' and b0 (one enclosure serves every arc).
struct Cylinder<'a> {
    b0: &'a [Ball],
    gw: Vec<Vec<Ball>>,
}

impl<S: System<N, N1>, const N: usize, const N1: usize> Reduced<'_, S, N, N1> {
    /// (G, g) at the point x of balls: one evaluation of F.
    fn project_at(&self, x: [Ball; N]) -> (Vec<Ball>, Ball) {
        let one = Ball::point(C::new(1.0, 0.0));
        let f = self
            .system
            .equations(&homogeneous_box::<Ball, N, N1>(x, one), &self.coefficients);
        self.red.project(&std::array::from_fn(|i| f[i]))
    }

    /// G_w = U'^H J(X) W over the disc `disc` of z and the box b of w (gw[l][j]: column l).
    fn block_w(&self, disc: Ball, b: &[Ball]) -> Vec<Vec<Ball>> {
        let jw = self
            .system
            .affine_jacobian_on(&self.red.point(disc, b), &self.coefficients);
        self.red
            .w
            .iter()
            .map(|column| self.red.project(&times(&jw, &column.map(Ball::point))).0)
            .collect()
    }

    /// Krawczyk's operator of w -> G(z, w) for z in the disc Z = (zm, eps), around wm over
    /// the box b, with gw enclosing G_w over Z and b (or a larger set): it holds every zero
    /// of G(z, .) in b for every z in Z. Also h at (zm, wm), from the same evaluation of F.
    fn krawczyk(&self, zm: C, eps: f64, wm: &[C], b: &[Ball], gw: &[Vec<Ball>]) -> (Vec<Ball>, Ball) {
        let red = &self.red;
        let one = Ball::point(C::new(1.0, 0.0));
        let centre: Vec<Ball> = wm.iter().map(|&x| Ball::point(x)).collect();
        let (g, h) = self.project_at(red.point(Ball::point(zm), &centre));
        // G_z over the disc at w = wm: U'^H J(X) v
        let jz = self
            .system
            .affine_jacobian_on(&red.point(Ball::new(zm, eps), &centre), &self.coefficients);
        let (gz, _) = red.project(&times(&jz, &red.v.map(Ball::point)));
        let spread = Ball::new(C::new(0.0, 0.0), eps);
        let k = (0..wm.len())
            .map(|j| {
                let y = C::new(red.y[j], 0.0);
                let mut k = centre[j] - (g[j] + gz[j] * spread) * y;
                for l in 0..wm.len() {
                    let delta = if l == j { one } else { zero() };
                    k = k + (delta - gw[l][j] * y) * (b[l] - centre[l]);
                }
                k
            })
            .collect();
        (k, h)
    }

    /// A box of w proven to hold exactly one zero of G(z, .) for every z with |z| <= radius.
    fn existence_box(&self, radius: f64, scale: f64) -> Option<Vec<Ball>> {
        let n = N - 1;
        let centre = vec![C::new(0.0, 0.0); n];
        let mut rho = vec![radius * radius + 1e-15 * scale; n];
        for _ in 0..6 {
            let b: Vec<Ball> = rho.iter().map(|&r| Ball::new(C::new(0.0, 0.0), r)).collect();
            let gw = self.block_w(Ball::new(C::new(0.0, 0.0), radius), &b);
            let (k, _) = self.krawczyk(C::new(0.0, 0.0), radius, &centre, &b, &gw);
            if k.iter()
                .zip(&rho)
                .all(|(kj, &r)| kj.strictly_inside(C::new(0.0, 0.0), r))
            {
                return Some(b);
            }
            rho = k
                .iter()
                .zip(&rho)
                .map(|(kj, &r)| (2.0 * kj.mag()).max(2.0 * r))
                .collect();
            if rho.iter().any(|r| !r.is_finite() || *r > LARGEST_BOX * scale) {
                return None;
            }
        }
        None
    }

    /// An enclosure of h over the arc of the circle |z| = r between the angles a < b.
    fn arc_enclosure(&self, r: f64, (a, b): (f64, f64), cylinder: &Cylinder) -> Ball {
        let red = &self.red;
        let zm = C::from_polar(r, 0.5 * (a + b));
        // every point of the arc is within 2 r sin((b - a) / 4) of its middle; the slack
        // covers the rounding of zm
        let eps = 2.0 * r * (0.25 * (b - a)).sin() * (1.0 + 1e-12) + 4.0 * f64::EPSILON * r;
        // w at the arc's middle by simplified Newton (the preconditioner is S'^-1)
        let mut wm = vec![C::new(0.0, 0.0); N - 1];
        for _ in 0..4 {
            let w: Vec<Ball> = wm.iter().map(|&x| Ball::point(x)).collect();
            let (g, _) = self.project_at(red.point(Ball::point(zm), &w));
            for j in 0..N - 1 {
                wm[j] -= g[j].mid * red.y[j];
            }
        }
        // the operator's slopes run from wm to the zero: wm must lie in b0, where G_w is
        // enclosed
        if !wm
            .iter()
            .zip(cylinder.b0)
            .all(|(&m, b)| Ball::point(m).strictly_inside(b.mid, b.rad))
        {
            return Ball::new(C::new(0.0, 0.0), f64::INFINITY);
        }
        // w over the arc's disc: Krawczyk's operator around wm over b0 (its part from the
        // box, |I - Y G_w| |b0|, is of order r^3: no second pass needed); h at x_m with it
        let (box_w, h) = self.krawczyk(zm, eps, &wm, cylinder.b0, &cylinder.gw);
        let xm = red.point(Ball::point(zm), &wm.iter().map(|&x| Ball::point(x)).collect::<Vec<_>>());
        // x(Z) - x_m, held in a disc around 0 per coordinate (so that the segment to x_m
        // lies in it)
        let shift: Vec<Ball> = box_w.iter().zip(&wm).map(|(k, &m)| *k - Ball::point(m)).collect();
        let dx = red.direction(Ball::new(C::new(0.0, 0.0), eps), &shift);
        let dx: [Ball; N] = std::array::from_fn(|i| Ball::new(C::new(0.0, 0.0), dx[i].mag()));
        let hull: [Ball; N] = std::array::from_fn(|i| xm[i] + dx[i]);
        // u^H J(X) first, where the midpoints cancel to about the smallest singular value,
        // then times dx (J dx first would take |J| |dx| into every row)
        let jac = self.system.affine_jacobian_on(&hull, &self.coefficients);
        let dh = (0..N).fold(zero(), |sum, k| {
            let row: [Ball; N] = std::array::from_fn(|i| jac[k][i]);
            sum + Reduction::<N>::dot(&red.u_row, &row) * dx[k]
        });
        h + dh
    }

    /// The number of zeros of h in |z| < r counted with multiplicity, or None when an arc's
    /// enclosure could not be kept away from 0 within `MOST_ARCS` arcs.
    fn winding(&self, r: f64, cylinder: &Cylinder) -> Option<i64> {
        let step = 2.0 * PI / FIRST_ARCS as f64;
        let end = |k: usize| if k == FIRST_ARCS { 2.0 * PI } else { k as f64 * step };
        let mut pending: Vec<(f64, f64)> = (0..FIRST_ARCS).rev().map(|k| (end(k), end(k + 1))).collect();
        let mut arguments = Vec::new(); // principal arguments of the enclosures' centres, in order
        let mut arcs = FIRST_ARCS;
        while let Some((a, b)) = pending.pop() {
            let h = self.arc_enclosure(r, (a, b), cylinder);
            if h.is_finite() && h.mag() > 0.0 && h.rad <= 0.5 * h.mid.norm() * (1.0 - 1e-9) {
                arguments.push(h.mid.arg());
                continue;
            }
            arcs += 1;
            if arcs > MOST_ARCS {
                return None;
            }
            let middle = 0.5 * (a + b);
            pending.push((middle, b));
            pending.push((a, middle));
        }
        // each enclosure's argument lies within pi/6 of its centre's: the jump between two
        // consecutive ones is the nearest multiple of 2 pi to the centres' difference
        let turns: i64 = (0..arguments.len())
            .map(|k| {
                let next = arguments[(k + 1) % arguments.len()];
                ((arguments[k] - next) / (2.0 * PI)).round() as i64
            })
            .sum();
        Some(turns)
    }
}

/// Prove that a region around `point` (a singular end point, with a Jacobian of corank one)
/// holds exactly `expected` solutions counted with multiplicity, all isolated; or say why not.
pub fn certify_multiplicity<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    point: &SVector<C, N>,
    p: &S::Params,
    expected: usize,
) -> Result<MultiplicityCertificate<N>, String> {
    if !point.iter().all(|c| c.re.is_finite() && c.im.is_finite()) {
        return Err("the point is not finite".into());
    }
    let reduced = Reduced {
        system,
        coefficients: system.coefficients(p, p, |c, _| c),
        red: reduction(system, point, p)?,
    };
    let red = &reduced.red;
    let scale = 1.0 + point.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let mut counts = Vec::new();
    for relative in DISC_RADII {
        let r = relative * scale;
        // the arcs' discs reach out to r + 2 r sin(pi / (2 FIRST_ARCS))
        let outer = r * (1.0 + 2.0 * (PI / (2.0 * FIRST_ARCS as f64)).sin() * (1.0 + 1e-9));
        let Some(b0) = reduced.existence_box(outer, scale) else {
            continue;
        };
        let cylinder = Cylinder {
            b0: &b0,
            gw: reduced.block_w(Ball::new(C::new(0.0, 0.0), outer), &b0),
        };
        let Some(count) = reduced.winding(r, &cylinder) else {
            continue;
        };
        if count == expected as i64 {
            // a box holding the cylinder c + v D' + W B
            let radii = SVector::from_fn(|i, _| {
                let reach = red.v[i].norm() * outer
                    + red
                        .w
                        .iter()
                        .zip(&b0)
                        .map(|(column, b)| column[i].norm() * b.mag())
                        .sum::<f64>();
                reach * (1.0 + 1e-12) + f64::MIN_POSITIVE
            });
            return Ok(MultiplicityCertificate {
                centre: *point,
                radii,
                multiplicity: expected,
            });
        }
        counts.push(format!("{count} within {relative:.0e}"));
    }
    Err(if counts.is_empty() {
        "the reduction to one equation could not be enclosed".into()
    } else {
        format!(
            "{} solution(s) with multiplicity end there, the regions around it hold {}",
            expected,
            counts.join(", ")
        )
    })
}
