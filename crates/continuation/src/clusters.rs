//! Two roots closer than the tracker can tell apart: splitting the end point of a pair.
//!
//! When two solutions lie very close together (a member of the family near a double root),
//! the end games of both paths can settle between them, at a point where the Jacobian is
//! nearly singular: Newton's method from there jumps away, the point cannot be certified,
//! and the two paths look like one solution counted twice while its neighbour is missing.
//! Near such a point c, with J(c) having the small singular value sigma, left and right
//! singular vectors u and v, the two roots are at about c + t v with t a root of the
//! quadratic u* F(c + t v) = u* (F(c) + t J v + t^2 F''(v, v) / 2) = 0 (the Lyapunov-Schmidt
//! reduction to the near-null direction, to second order). Newton's method in double-double
//! arithmetic from each of the two estimates then converges to the two roots; only the
//! certificates afterwards say whether they are solutions and distinct.
//!
//! Two roots can also be neighbours through infinity in the unknowns that the equations
//! hold linearly (`system::LinearUnknowns`): huge multipliers of opposite signs with
//! nearly the same other coordinates (tensions of +1e5 and -1e5 times the load on either
//! side of a configuration where a cable robot's wrenches are dependent). Far apart in
//! affine coordinates (condition ~1e21 there), they are a pair of nearby roots straddling
//! mu = 0 in the chart l = l^ / mu (condition ~1e7 there), where the same search is made.

use crate::linalg::Lu;
use crate::newton::{newton, Measure, Rules};
use crate::numbers::double_double::{solve_dd, ComplexDD, DualDD};
use crate::numbers::series::{Affine, Series};
use crate::numbers::Ring;
use crate::system::{residual_on, LinearUnknowns, System};
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;
use std::ops::Mul;

/// Relative Newton update that counts as converged, and the iterations allowed.
const CONVERGED: f64 = 1e-20;
const ITERATIONS: usize = 12;

/// Coordinates y in C^N1 in which the roots are looked for.
enum Chart<const N: usize, const N1: usize> {
    /// y = (z, s) on s = 1.
    Affine,
    /// y = (z with l replaced by l^ = mu l, mu) on c . l^ = 1, the equations that hold l
    /// multiplied by mu.
    Multipliers {
        linear: LinearUnknowns<N>,
        c: SVector<C, N>,
    },
}

impl<const N: usize, const N1: usize> Chart<N, N1> {
    /// The multipliers' chart in which z has mu = 1 / |l| and l^ = l / |l|, if the system has
    /// linear unknowns and z has some that are not zero.
    fn multipliers(linear: LinearUnknowns<N>, z: &SVector<C, N>) -> Option<Self> {
        let size = linear.unknowns.clone().map(|i| z[i].norm_sqr()).sum::<f64>().sqrt();
        if !(size > 0.0 && size.is_finite()) {
            return None;
        }
        let c = SVector::from_fn(|i, _| {
            if linear.unknowns.contains(&i) {
                z[i].conj() / size
            } else {
                C::new(0.0, 0.0)
            }
        });
        Some(Chart::Multipliers { linear, c })
    }

    fn to_chart(&self, z: &SVector<C, N>) -> SVector<C, N1> {
        match self {
            Chart::Affine => SVector::from_fn(|i, _| if i < N { z[i] } else { C::new(1.0, 0.0) }),
            Chart::Multipliers { linear, .. } => {
                let size = linear.unknowns.clone().map(|i| z[i].norm_sqr()).sum::<f64>().sqrt();
                SVector::from_fn(|i, _| match i {
                    _ if i == N => C::new(1.0 / size, 0.0),
                    _ if linear.unknowns.contains(&i) => z[i] / size,
                    _ => z[i],
                })
            }
        }
    }

    /// z from y, or None where it is (numerically) infinite.
    fn to_affine(&self, y: &SVector<C, N1>) -> Option<SVector<C, N>> {
        let z = match self {
            Chart::Affine => SVector::<C, N>::from_fn(|i, _| y[i] / y[N]),
            Chart::Multipliers { linear, .. } => SVector::from_fn(|i, _| {
                if linear.unknowns.contains(&i) {
                    y[i] / y[N]
                } else {
                    y[i]
                }
            }),
        };
        z.iter().all(|c| c.re.is_finite() && c.im.is_finite()).then_some(z)
    }

    /// The chart's N + 1 equations at y.
    fn equations<S, T, Q>(&self, system: &S, y: &[T; N1], coefficients: &S::Coefficients<Q>) -> [T; N1]
    where
        S: System<N, N1>,
        T: Ring + Mul<Q, Output = T>,
        Q: Copy,
    {
        match self {
            Chart::Affine => {
                let mut patch = SVector::<C, N1>::zeros();
                patch[N] = C::new(1.0, 0.0);
                residual_on(system, y, coefficients, &patch)
            }
            Chart::Multipliers { linear, c } => {
                // equation k holding l: mu F_k(o, l^ / mu) = F_k(o, l^) + (mu - 1) F_k(o, 0)
                let one = T::constant(C::new(1.0, 0.0));
                let at = |keep: bool| -> [T; N1] {
                    let w: [T; N1] = std::array::from_fn(|i| match i {
                        _ if i == N => one,
                        _ if !keep && linear.unknowns.contains(&i) => T::constant(C::new(0.0, 0.0)),
                        _ => y[i],
                    });
                    system.equations(&w, coefficients)
                };
                let (held, free) = (at(true), at(false));
                let mu = y[N];
                let mut f: [T; N1] = std::array::from_fn(|k| {
                    if k < N && linear.in_equation[k] {
                        held[k] + (mu - one) * free[k]
                    } else {
                        held[k]
                    }
                });
                f[N] = linear.unknowns.clone().fold(-one, |sum, i| sum + y[i].scale(c[i]));
                f
            }
        }
    }

    /// The equations and their Jacobian at y in doubles, by series of two terms.
    fn jacobian<S: System<N, N1>>(&self, system: &S, y: &SVector<C, N1>, p: &S::Params) -> SMatrix<C, N1, N1> {
        let coefficients = system.coefficients(p, p, |c, _| c);
        let mut jac = SMatrix::<C, N1, N1>::zeros();
        for k in 0..N1 {
            let seeded: [Series<2>; N1] =
                std::array::from_fn(|i| Series::linear(y[i], C::new(if i == k { 1.0 } else { 0.0 }, 0.0)));
            let column = self.equations(system, &seeded, &coefficients);
            (0..N1).for_each(|r| jac[(r, k)] = column[r].0[1]);
        }
        jac
    }

    /// Newton's method in double-double arithmetic throughout from y: the root it converges
    /// to, rounded to doubles, or None.
    fn newton<S: System<N, N1>>(&self, system: &S, y: &SVector<C, N1>, p: &S::Params) -> Option<SVector<C, N1>> {
        let zero = ComplexDD::new(C::new(0.0, 0.0));
        let coefficients = system.coefficients(p, p, |c0, _| Affine {
            c0,
            c1: C::new(0.0, 0.0),
        });
        let start: [ComplexDD; N1] = std::array::from_fn(|i| ComplexDD::new(y[i]));
        // updates measured against the start's size; one as large as the start diverges
        let rules = Rules {
            max_update: 1.0,
            ..Rules::plain(ITERATIONS, CONVERGED, Measure::Absolute(1.0 + y.norm()))
        };
        let outcome = newton(start, &rules, |c| {
            let mut f = [zero; N1];
            let jac: [[ComplexDD; N1]; N1] = std::array::from_fn(|k| {
                let along: [DualDD; N1] = std::array::from_fn(|i| DualDD {
                    v: c[i],
                    d: if i == k { ComplexDD::new(C::new(1.0, 0.0)) } else { zero },
                });
                let column = self.equations(system, &along, &coefficients);
                if k == 0 {
                    f = column.map(|e| e.v);
                }
                column.map(|e| e.d)
            });
            solve_dd(jac, std::array::from_fn(|i| -f[i]))
        });
        let c = outcome.converged_point()?;
        Some(SVector::from_fn(|i, _| c[i].to_c()))
    }

    /// The two estimates y + t v of a pair of roots near y (see the module comment), or None
    /// when the Jacobian is exactly singular or the model has no quadratic term.
    fn pair_estimates<S: System<N, N1>>(
        &self,
        system: &S,
        y: &SVector<C, N1>,
        p: &S::Params,
    ) -> Option<[SVector<C, N1>; 2]> {
        // the near-null directions by inverse iteration, in coordinates scaled by their sizes
        // so that huge ones (tensions) do not dominate: J^-1 (resp. J^-H) maps any vector
        // mostly onto the right (left) singular vector of the smallest singular value, and a
        // step of (J^H J)^-1 (resp. (J J^H)^-1) sharpens it. (J^-1 again would not: for a
        // matrix that is not normal it maps v onto u^H v times v, and u^H v can vanish.)
        let scale = SVector::<C, N1>::from_fn(|i, _| C::new(1.0 + y[i].norm(), 0.0));
        let jac = self.jacobian(system, y, p);
        let jac = SMatrix::<C, N1, N1>::from_fn(|r, c| jac[(r, c)] * scale[c]);
        let (lu, lu_adjoint) = (Lu::new(jac)?, Lu::new(jac.adjoint())?);
        let start = SVector::<C, N1>::from_fn(|i, _| C::new(1.0 + 0.1 * i as f64, 0.05 * i as f64));
        let (right, left) = (lu.solve(&start).normalize(), lu_adjoint.solve(&start).normalize());
        let v = lu.solve(&lu_adjoint.solve(&right)).normalize().component_mul(&scale);
        let u = lu_adjoint.solve(&lu.solve(&left)).normalize();
        if !v.iter().chain(u.iter()).all(|c| c.re.is_finite() && c.im.is_finite()) {
            return None;
        }
        // the equations at y + t v to second order in t, from the formula on series
        let coefficients = system.coefficients(p, p, |c, _| c);
        let along: [Series<3>; N1] = std::array::from_fn(|i| Series([y[i], v[i], C::new(0.0, 0.0)]));
        let f = self.equations(system, &along, &coefficients);
        let project = |k: usize| (0..N1).fold(C::new(0.0, 0.0), |sum, r| sum + u[r].conj() * f[r].0[k]);
        let (a0, a1, a2) = (project(0), project(1), project(2));
        if a2.norm() == 0.0 || !a2.norm().is_finite() {
            return None;
        }
        let root = (a1 * a1 - a2 * a0 * 4.0).sqrt();
        let estimates = [(-a1 + root) / (a2 * 2.0), (-a1 - root) / (a2 * 2.0)];
        Some(estimates.map(|t| y + v * t))
    }
}

/// Newton's method on the affine equations in double-double arithmetic throughout, from z:
/// the root it converges to (quadratically, after at most a few damped-free steps), rounded
/// to doubles, or None.
pub fn newton_extended<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
) -> Option<SVector<C, N>> {
    let chart = Chart::<N, N1>::Affine;
    chart.to_affine(&chart.newton(system, &chart.to_chart(z), p)?)
}

/// The roots near an end point z that could not be certified: Newton's method in
/// double-double arithmetic from z itself (an end point that is merely inaccurate) and from
/// the two estimates of the second-order model along the near-null direction (an end point
/// between two nearly coincident roots), in affine coordinates and, if the system has
/// linear unknowns, in their projective chart (roots that are neighbours through infinity).
/// Distinct converged points, possibly none.
pub fn roots_near<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
) -> Vec<SVector<C, N>> {
    let mut roots: Vec<SVector<C, N>> = Vec::new();
    let add = |root: Option<SVector<C, N>>, roots: &mut Vec<SVector<C, N>>| {
        if let Some(root) = root {
            if roots.iter().all(|r| (r - root).norm() > 1e-12 * (1.0 + root.norm())) {
                roots.push(root);
            }
        }
    };
    let charts = std::iter::once(Chart::Affine).chain(system.linear_unknowns().and_then(|l| Chart::multipliers(l, z)));
    let mut refined_z = None;
    for chart in charts {
        let y = chart.to_chart(z);
        let refined = chart.newton(system, &y, p);
        // at a root (a0 = 0) the model's second estimate is the neighbour's, sharper than at z
        for centre in refined.iter().chain(std::iter::once(&y)) {
            for start in chart.pair_estimates(system, centre, p).into_iter().flatten() {
                add(
                    chart.newton(system, &start, p).and_then(|r| chart.to_affine(&r)),
                    &mut roots,
                );
            }
        }
        refined_z = refined_z.or_else(|| refined.and_then(|r| chart.to_affine(&r)));
    }
    add(refined_z, &mut roots);
    roots
}
