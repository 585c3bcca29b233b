//! The polynomial system of an m-cable platform with all m cables taut.
//!
//! Unknowns (N = 7 + m), in this order:
//!   x = (x, y, z)          position of the platform's reference point P in the fixed frame
//!                          (G itself unless G lies far from the platform, `Robot::reference_point`),
//!   q = (q0, q1, q2, q3)   unit quaternion of the platform orientation (R = R(q)),
//!   lambda_i = tau_i / rho_i   tension per unit length of cable i.
//!
//! Equations (N):
//!   q.q - 1 = 0                                         (unit quaternion)
//!   d_i.d_i - r_i = 0,   d_i = a_i - x - R b_i          (cable lengths, r_i = rho_i^2)
//!   sum lambda_i d_i + F = 0                            (force balance)
//!   sum lambda_i (x + R b_i) x a_i + (x + R g) x F = 0  (moment balance about O)
//! with b_i and g, the load's arm, relative to P. With P = G (g = 0) these are the thesis'
//! equations; a reference point on the platform keeps every unknown of the platform's size
//! when G lies far from it (G at 1e8 times the robot: the terms of G's size would cancel
//! in the cable vectors and take every digit).
//!
//! The geometric constraints (3.8) with the equilibrium (3.9) of the thesis, not the
//! eliminated minors: every equation has degree <= 4 and few terms. The unit quaternion
//! keeps the system small (N = 7 + m instead of 9 + m for Dietmaier's e1, e2 and 12 + m with
//! an explicit e3): q and -q give the same pose, so each physical solution is met twice
//! and the homotopy tracks one representative of each pair.
//!
//! Parameters (a_i, b_i, F, r_i) are complex so that the same code evaluates the generic
//! complex start system and the real target robot.

pub mod entries;
pub mod expansion;
pub mod geometry;
pub mod pose;
pub mod random;
pub mod system;

// The rotation and the skew matrix keep their paths in the model, where the formulas use them.
use geometry::{cross_with, dot_with, rotate_with, rotation_derivatives, rotation_derivatives_on, rotation_on};
pub use geometry::{rotation, skew};

use continuation::linalg::Layout;
use continuation::numbers::Ring;
use continuation::system::patch_equation;
use nalgebra::{SMatrix, SVector, Vector3, Vector4};
use num_complex::Complex64 as C;
use std::ops::Mul;

pub type Vec3 = Vector3<C>;

/// Robot parameters of an m-cable subproblem (in internal, scaled units).
#[derive(Clone, Debug, PartialEq)]
pub struct Params<const M: usize> {
    pub a: [Vec3; M],
    /// Platform anchors relative to the reference point, in the platform frame.
    pub b: [Vec3; M],
    pub load: Vec3,
    /// Squared cable lengths.
    pub r: [C; M],
    /// The load's point of application G relative to the reference point, in the platform
    /// frame: zero when the reference point is G.
    pub arm: Vec3,
}

impl<const M: usize> Params<M> {
    pub const LEN: usize = 7 * M + 6;
    /// The length of the flat vectors stored before the load's arm: the start systems,
    /// whose reference point is G.
    pub const LEN_WITHOUT_ARM: usize = 7 * M + 3;

    /// Flat parameter vector: a_1..a_m, b_1..b_m, F, r_1..r_m, g.
    pub fn to_flat(&self) -> Vec<C> {
        let mut v = Vec::with_capacity(Self::LEN);
        self.a.iter().for_each(|a| v.extend(a.iter()));
        self.b.iter().for_each(|b| v.extend(b.iter()));
        v.extend(self.load.iter());
        v.extend(self.r.iter());
        v.extend(self.arm.iter());
        v
    }

    /// Whether a flat vector of `len` entries holds parameters: `LEN`, or `LEN_WITHOUT_ARM`.
    pub fn fits_flat(len: usize) -> bool {
        len == Self::LEN || len == Self::LEN_WITHOUT_ARM
    }

    /// From a flat vector of `LEN` entries, or of `LEN_WITHOUT_ARM` (the arm is then zero).
    pub fn from_flat(v: &[C]) -> Self {
        assert!(Self::fits_flat(v.len()), "parameter vector of wrong length");
        let vec3 = |k: usize| Vec3::new(v[k], v[k + 1], v[k + 2]);
        Params {
            a: std::array::from_fn(|i| vec3(3 * i)),
            b: std::array::from_fn(|i| vec3(3 * M + 3 * i)),
            load: vec3(6 * M),
            r: std::array::from_fn(|i| v[6 * M + 3 + i]),
            arm: if v.len() == Self::LEN {
                vec3(7 * M + 3)
            } else {
                Vec3::zeros()
            },
        }
    }

    /// Whether the moment of the load about the reference point is identically zero
    /// (P = G): the formulas then skip its term.
    #[inline(always)]
    pub fn load_at_reference(&self) -> bool {
        self.arm == Vec3::zeros()
    }

    /// `self + s * (other - self)`.
    pub fn lerp(&self, other: &Self, s: C) -> Self {
        self.entrywise(other, |v, o| v + (o - v) * s)
    }
}

entries::entrywise_parameters!(Params => RingParams { a, b, load, r, arm });

/// The unknown vector split into its parts.
pub struct Unknowns<const M: usize> {
    pub x: Vec3,
    pub q: Vector4<C>,
    pub lambda: [C; M],
}

pub fn split<const M: usize, const N: usize>(z: &SVector<C, N>) -> Unknowns<M> {
    debug_assert_eq!(N, M + 7);
    Unknowns {
        x: Vec3::new(z[0], z[1], z[2]),
        q: Vector4::new(z[3], z[4], z[5], z[6]),
        lambda: std::array::from_fn(|i| z[7 + i]),
    }
}

#[inline(always)]
fn mat_vec(m: &[[C; 3]; 3], v: &Vec3) -> [C; 3] {
    std::array::from_fn(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2])
}

/// Residual of the system at (z, p).
pub fn residual<const M: usize, const N: usize>(z: &SVector<C, N>, p: &Params<M>) -> SVector<C, N> {
    let u = split::<M, N>(z);
    let rot = rotation(&u.q);
    let mut f = SVector::<C, N>::zeros();
    f[0] = u.q.dot(&u.q) - C::new(1.0, 0.0);
    let mut force = p.load;
    let mut moment = (u.x + rot * p.arm).cross(&p.load);
    for i in 0..M {
        let pi = rot * p.b[i];
        let d = p.a[i] - u.x - pi;
        f[1 + i] = d.dot(&d) - p.r[i];
        force += d * u.lambda[i];
        moment += (u.x + pi).cross(&p.a[i]) * u.lambda[i];
    }
    f.fixed_rows_mut::<3>(1 + M).copy_from(&force);
    f.fixed_rows_mut::<3>(4 + M).copy_from(&moment);
    f
}

/// Residual and Jacobian with respect to the unknowns at (z, p): the homogenised system
/// at s = 1 (its equations equal the affine ones identically there).
pub fn residual_and_jacobian<const M: usize, const N: usize>(
    z: &SVector<C, N>,
    p: &Params<M>,
) -> (SVector<C, N>, SMatrix<C, N, N>) {
    debug_assert_eq!(N, M + 7);
    match N {
        9 => affine_block::<M, N, 10>(z, p),
        10 => affine_block::<M, N, 11>(z, p),
        11 => affine_block::<M, N, 12>(z, p),
        12 => affine_block::<M, N, 13>(z, p),
        13 => affine_block::<M, N, 14>(z, p),
        _ => unreachable!("2 to 6 cables"),
    }
}

fn affine_block<const M: usize, const N: usize, const N1: usize>(
    z: &SVector<C, N>,
    p: &Params<M>,
) -> (SVector<C, N>, SMatrix<C, N, N>) {
    let w = SVector::<C, N1>::from_fn(|i, _| if i < N { z[i] } else { C::from(1.0) });
    let mut patch = SVector::<C, N1>::zeros();
    patch[N] = C::from(1.0);
    let (f, jac) = homogeneous_residual_and_jacobian::<M, N1>(&w, p, &patch);
    (
        f.fixed_rows::<N>(0).into_owned(),
        jac.fixed_view::<N, N>(0, 0).into_owned(),
    )
}

/// Entry (r, c) of skew(u).
#[inline(always)]
fn skew_entry(u: &[C; 3], r: usize, c: usize) -> C {
    match (r, c) {
        (0, 1) => -u[2],
        (0, 2) => u[1],
        (1, 0) => u[2],
        (1, 2) => -u[0],
        (2, 0) => -u[1],
        (2, 1) => u[0],
        _ => C::new(0.0, 0.0),
    }
}

/// Derivative of the residual with respect to the parameters along the direction `dp`.
pub fn parameter_derivative<const M: usize, const N: usize>(
    z: &SVector<C, N>,
    p: &Params<M>,
    dp: &Params<M>,
) -> SVector<C, N> {
    let u = split::<M, N>(z);
    let rot = rotation(&u.q);
    let mut g = SVector::<C, N>::zeros();
    let mut force = dp.load;
    let mut moment = (u.x + rot * p.arm).cross(&dp.load) + (rot * dp.arm).cross(&p.load);
    for i in 0..M {
        let d = p.a[i] - u.x - rot * p.b[i];
        let dd = dp.a[i] - rot * dp.b[i];
        g[1 + i] = d.dot(&dd) * 2.0 - dp.r[i];
        force += dd * u.lambda[i];
        moment += ((rot * dp.b[i]).cross(&p.a[i]) + (u.x + rot * p.b[i]).cross(&dp.a[i])) * u.lambda[i];
    }
    g.fixed_rows_mut::<3>(1 + M).copy_from(&force);
    g.fixed_rows_mut::<3>(4 + M).copy_from(&moment);
    g
}

/// Full Jacobian with respect to the flat parameter vector (N x (7m + 3)).
pub fn parameter_jacobian<const M: usize, const N: usize>(z: &SVector<C, N>, p: &Params<M>) -> nalgebra::DMatrix<C> {
    let len = Params::<M>::LEN;
    let mut jac = nalgebra::DMatrix::<C>::zeros(N, len);
    let mut unit = vec![C::new(0.0, 0.0); len];
    for k in 0..len {
        unit[k] = C::new(1.0, 0.0);
        let col = parameter_derivative(z, p, &Params::<M>::from_flat(&unit));
        jac.column_mut(k).copy_from(&col);
        unit[k] = C::new(0.0, 0.0);
    }
    jac
}

/// Largest residual of the equations at (z, p), each relative to the size of its terms.
pub fn relative_residual<const M: usize, const N: usize>(z: &SVector<C, N>, p: &Params<M>) -> f64 {
    let f = residual::<M, N>(z, p);
    let scales = equation_scales::<M, N>(z, p);
    (0..N).map(|k| f[k].norm() / scales[k]).fold(0.0, f64::max)
}

/// Scale of each equation's terms at (z, p), for relative residuals: a residual divided by
/// this is independent of the units and of the size of the robot.
pub fn equation_scales<const M: usize, const N: usize>(z: &SVector<C, N>, p: &Params<M>) -> SVector<f64, N> {
    let u = split::<M, N>(z);
    let rot = rotation(&u.q);
    let mut s = SVector::<f64, N>::zeros();
    s[0] = 1.0;
    let xn = u.x.norm();
    let mut force = p.load.norm();
    let mut moment = (xn + (rot * p.arm).norm()) * p.load.norm();
    for i in 0..M {
        let pi = rot * p.b[i];
        let d = p.a[i] - u.x - pi;
        s[1 + i] = d.norm_squared().max(p.r[i].norm());
        force += u.lambda[i].norm() * (p.a[i].norm() + xn + pi.norm());
        moment += u.lambda[i].norm() * (xn + pi.norm()) * p.a[i].norm();
    }
    for k in 0..3 {
        s[1 + M + k] = force;
        s[4 + M + k] = moment;
    }
    s
}

/// The system homogenised with one extra unknown s (appended after lambda), plus the affine
/// patch `patch . w = 1` as last equation: w = (x, q, lambda, s), N1 = N + 1 = m + 8.
///
/// Some paths of a parameter homotopy pass close to solutions at infinity (|x| ~ |q|^2
/// growing without bound along complex parameter values); in these coordinates they stay
/// bounded and well conditioned. Setting s = 1 gives back the affine equations:
///   q.q - s^2,  d_h.d_h - s^4 r_i with d_h = s^2 a_i - s x - R b_i,
///   sum lambda_i d_h + s^3 F,  sum lambda_i (s x + R b_i) x a_i + s (s x + R g) x F.
pub fn homogeneous_residual_and_jacobian<const M: usize, const N1: usize>(
    w: &SVector<C, N1>,
    p: &Params<M>,
    patch: &SVector<C, N1>,
) -> (SVector<C, N1>, SMatrix<C, N1, N1>) {
    let mut f = SVector::<C, N1>::zeros();
    let mut jac = SMatrix::<C, N1, N1>::zeros();
    homogeneous_residual_and_jacobian_into::<M, N1, false>(w, p, patch, &mut f, &mut jac);
    (f, jac)
}

/// The order in which the tracker stores the homogenised Jacobian for its LU (see
/// `linalg::Layout`): the m tension columns first, and first the 7 rows with entries in
/// them (force, moment, patch); the geometric rows (q.q, the cable lengths) do not contain
/// the tensions. The factorisation then eliminates the tensions within 7 rows: 40% fewer
/// operations for m = 4, 55% for m = 6.
pub fn solver_layout<const M: usize, const N1: usize>() -> Layout<N1> {
    debug_assert_eq!(N1, M + 8);
    Layout {
        row: std::array::from_fn(solver_row::<M>),
        col: std::array::from_fn(solver_col::<M>),
    }
}

/// The equations that contain the tensions: force, moment and the patch. Stored first, so
/// the first m stored columns (the tensions) have entries only in these rows.
pub const TENSION_ROWS: usize = 7;

#[inline(always)]
const fn solver_row<const M: usize>(r: usize) -> usize {
    if r > M {
        r - (M + 1)
    } else {
        r + TENSION_ROWS
    }
}

#[inline(always)]
const fn solver_col<const M: usize>(c: usize) -> usize {
    // x and q (7 unknowns) after the m tensions; s stays last
    if c < 7 {
        c + M
    } else if c < 7 + M {
        c - 7
    } else {
        c
    }
}

/// Where the Jacobian entry (r, c) is stored.
#[inline(always)]
fn at<const M: usize, const SOLVER_ORDER: bool>(r: usize, c: usize) -> (usize, usize) {
    if SOLVER_ORDER {
        (solver_row::<M>(r), solver_col::<M>(c))
    } else {
        (r, c)
    }
}

/// `homogeneous_residual_and_jacobian` written into `f` and `jac`, the Jacobian in the
/// order of its equations and unknowns, or with `SOLVER_ORDER` in that of `solver_layout`.
pub fn homogeneous_residual_and_jacobian_into<const M: usize, const N1: usize, const SOLVER_ORDER: bool>(
    w: &SVector<C, N1>,
    p: &Params<M>,
    patch: &SVector<C, N1>,
    f: &mut SVector<C, N1>,
    jac: &mut SMatrix<C, N1, N1>,
) {
    debug_assert_eq!(N1, M + 8);
    let x = [w[0], w[1], w[2]];
    let q = Vector4::new(w[3], w[4], w[5], w[6]);
    let sc = M + 7; // column (and unknown index) of s
    let s = w[sc];
    let (s2, s3) = (s * s, s * s * s);
    let dr = rotation_derivatives(&q);
    jac.fill(C::new(0.0, 0.0));
    let (fr, mr, pr) = (1 + M, 4 + M, 7 + M); // first rows of force, moment, and the patch row

    f[0] = q.dot(&q) - s2;
    for k in 0..4 {
        jac[at::<M, SOLVER_ORDER>(0, 3 + k)] = q[k] * 2.0;
    }
    jac[at::<M, SOLVER_ORDER>(0, sc)] = s * -2.0;

    let load = [p.load[0], p.load[1], p.load[2]];
    let x_cross_load = cross_with(&x, &load);
    let mut force: [C; 3] = std::array::from_fn(|r| load[r] * s3);
    let mut force_ds: [C; 3] = std::array::from_fn(|r| load[r] * s2 * 3.0);
    let mut moment: [C; 3] = std::array::from_fn(|r| x_cross_load[r] * s2);
    let mut moment_ds: [C; 3] = std::array::from_fn(|r| x_cross_load[r] * s * 2.0);
    let mut lambda_sum = C::new(0.0, 0.0);
    let mut moment_dx = [[C::new(0.0, 0.0); 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            moment_dx[r][c] = -skew_entry(&load, r, c) * s2;
        }
    }
    let mut force_dq = [[C::new(0.0, 0.0); 4]; 3];
    let mut moment_dq = [[C::new(0.0, 0.0); 4]; 3];
    for i in 0..M {
        let li = w[7 + i];
        let a = [p.a[i][0], p.a[i][1], p.a[i][2]];
        let cols: [[C; 3]; 4] = std::array::from_fn(|k| mat_vec(&dr[k], &p.b[i]));
        let pi: [C; 3] = std::array::from_fn(|r| {
            (cols[0][r] * q[0] + cols[1][r] * q[1] + cols[2][r] * q[2] + cols[3][r] * q[3]) * 0.5
        });
        let d: [C; 3] = std::array::from_fn(|r| a[r] * s2 - x[r] * s - pi[r]);
        let d_ds: [C; 3] = std::array::from_fn(|r| a[r] * s * 2.0 - x[r]);
        let arm: [C; 3] = std::array::from_fn(|r| x[r] * s + pi[r]);

        f[1 + i] = dot_with(&d, &d) - p.r[i] * s2 * s2;
        for r in 0..3 {
            jac[at::<M, SOLVER_ORDER>(1 + i, r)] = d[r] * s * -2.0;
        }
        for k in 0..4 {
            jac[at::<M, SOLVER_ORDER>(1 + i, 3 + k)] = dot_with(&d, &cols[k]) * -2.0;
        }
        jac[at::<M, SOLVER_ORDER>(1 + i, sc)] = dot_with(&d, &d_ds) * 2.0 - p.r[i] * s3 * 4.0;

        lambda_sum += li;
        let torque = cross_with(&arm, &a);
        let x_cross_a = cross_with(&x, &a);
        for r in 0..3 {
            force[r] += d[r] * li;
            force_ds[r] += d_ds[r] * li;
            moment[r] += torque[r] * li;
            moment_ds[r] += x_cross_a[r] * li;
            jac[at::<M, SOLVER_ORDER>(fr + r, 7 + i)] = d[r];
            jac[at::<M, SOLVER_ORDER>(mr + r, 7 + i)] = torque[r];
            for c in 0..3 {
                moment_dx[r][c] -= skew_entry(&a, r, c) * li * s;
            }
        }
        for k in 0..4 {
            let ac = cross_with(&a, &cols[k]);
            for r in 0..3 {
                force_dq[r][k] -= cols[k][r] * li;
                moment_dq[r][k] -= ac[r] * li;
            }
        }
    }
    if !p.load_at_reference() {
        // s (R g) x F: the load's moment about the reference point
        let cols: [[C; 3]; 4] = std::array::from_fn(|k| mat_vec(&dr[k], &p.arm));
        let rg: [C; 3] = std::array::from_fn(|r| {
            (cols[0][r] * q[0] + cols[1][r] * q[1] + cols[2][r] * q[2] + cols[3][r] * q[3]) * 0.5
        });
        let turn = cross_with(&rg, &load);
        for r in 0..3 {
            moment[r] += turn[r] * s;
            moment_ds[r] += turn[r];
        }
        for k in 0..4 {
            let ck = cross_with(&cols[k], &load);
            for r in 0..3 {
                moment_dq[r][k] += ck[r] * s;
            }
        }
    }
    for r in 0..3 {
        f[fr + r] = force[r];
        f[mr + r] = moment[r];
        jac[at::<M, SOLVER_ORDER>(fr + r, r)] = -lambda_sum * s;
        jac[at::<M, SOLVER_ORDER>(fr + r, sc)] = force_ds[r];
        jac[at::<M, SOLVER_ORDER>(mr + r, sc)] = moment_ds[r];
        for c in 0..3 {
            jac[at::<M, SOLVER_ORDER>(mr + r, c)] = moment_dx[r][c];
        }
        for k in 0..4 {
            jac[at::<M, SOLVER_ORDER>(fr + r, 3 + k)] = force_dq[r][k];
            jac[at::<M, SOLVER_ORDER>(mr + r, 3 + k)] = moment_dq[r][k];
        }
    }
    f[pr] = patch.dot(w) - 1.0;
    for c in 0..N1 {
        jac[at::<M, SOLVER_ORDER>(pr, c)] = patch[c];
    }
}

/// Derivative of the homogenised residual along the parameter direction `dp`.
pub fn homogeneous_parameter_derivative<const M: usize, const N1: usize>(
    w: &SVector<C, N1>,
    p: &Params<M>,
    dp: &Params<M>,
) -> SVector<C, N1> {
    let x = Vec3::new(w[0], w[1], w[2]);
    let rot = rotation(&Vector4::new(w[3], w[4], w[5], w[6]));
    let s = w[M + 7];
    let s2 = s * s;
    let mut g = SVector::<C, N1>::zeros();
    let mut force = dp.load * (s2 * s);
    let mut moment = x.cross(&dp.load) * s2 + ((rot * p.arm).cross(&dp.load) + (rot * dp.arm).cross(&p.load)) * s;
    for i in 0..M {
        let pi = rot * p.b[i];
        let d = p.a[i] * s2 - x * s - pi;
        let dd = dp.a[i] * s2 - rot * dp.b[i];
        g[1 + i] = d.dot(&dd) * 2.0 - dp.r[i] * s2 * s2;
        force += dd * w[7 + i];
        moment += ((rot * dp.b[i]).cross(&p.a[i]) + (x * s + pi).cross(&dp.a[i])) * w[7 + i];
    }
    g.fixed_rows_mut::<3>(1 + M).copy_from(&force);
    g.fixed_rows_mut::<3>(4 + M).copy_from(&moment);
    g
}

/// Robot parameters on a ring (numbers, or parameters moving along a homotopy).
#[derive(Clone)]
pub struct RingParams<P, const M: usize> {
    pub a: [[P; 3]; M],
    pub b: [[P; 3]; M],
    pub load: [P; 3],
    pub r: [P; M],
    pub arm: [P; 3],
}

impl<P, const M: usize> RingParams<P, M> {
    /// Each entry `make(p, dp)` from the entries of p and of a direction dp.
    pub fn from_params(p: &Params<M>, dp: &Params<M>, make: impl Fn(C, C) -> P) -> Self {
        p.coefficients(dp, make)
    }
}

/// The homogenised residual of `homogeneous_residual_and_jacobian` (patch row included),
/// with the unknowns on a ring T and the parameters on a ring P that multiplies it. On
/// power series it gives the Taylor coefficients of the residual along a path: the reference
/// for `expansion::ResidualExpansion`, which computes them order by order for the tracker.
pub fn homogeneous_residual_on<T: Ring + Mul<P, Output = T>, P: Copy, const M: usize, const N1: usize>(
    w: &[T; N1],
    p: &RingParams<P, M>,
    patch: &SVector<C, N1>,
) -> [T; N1] {
    let mut f = homogeneous_equations_on::<T, P, M, N1>(w, p);
    f[7 + M] = patch_equation(w, patch);
    f
}

/// The m + 7 homogeneous equations of the model on a ring (the last entry, the patch row,
/// left zero): the formula `TautCables` gives the continuation engine.
pub fn homogeneous_equations_on<T: Ring + Mul<P, Output = T>, P: Copy, const M: usize, const N1: usize>(
    w: &[T; N1],
    p: &RingParams<P, M>,
) -> [T; N1] {
    debug_assert_eq!(N1, M + 8);
    let x = [w[0], w[1], w[2]];
    let s = w[M + 7];
    let s2 = s * s;
    let (s3, s4) = (s2 * s, s2 * s2);
    let (rot, qq) = rotation_on([w[3], w[4], w[5], w[6]]);
    let zero = T::constant(C::new(0.0, 0.0));
    let mut f = [zero; N1];
    f[0] = qq - s2;
    let xs: [T; 3] = std::array::from_fn(|r| x[r] * s);
    let x_cross_load = cross_with(&x, &p.load);
    let load_turn = cross_with(&rotate_with(&rot, &p.arm), &p.load);
    let mut force: [T; 3] = std::array::from_fn(|r| s3 * p.load[r]);
    let mut moment: [T; 3] = std::array::from_fn(|r| x_cross_load[r] * s2 + load_turn[r] * s);
    for i in 0..M {
        let li = w[7 + i];
        let (a, b) = (&p.a[i], &p.b[i]);
        let arm: [T; 3] = std::array::from_fn(|r| xs[r] + rot[r][0] * b[0] + rot[r][1] * b[1] + rot[r][2] * b[2]);
        let d: [T; 3] = std::array::from_fn(|r| s2 * a[r] - arm[r]);
        f[1 + i] = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - s4 * p.r[i];
        let torque = cross_with(&arm, a);
        for r in 0..3 {
            force[r] = force[r] + d[r] * li;
            moment[r] = moment[r] + torque[r] * li;
        }
    }
    for r in 0..3 {
        f[1 + M + r] = force[r];
        f[4 + M + r] = moment[r];
    }
    f
}

/// The affine Jacobian (s = 1) of `homogeneous_equations_on` on a ring, its derivatives
/// written out, column by column: jac[k][row] = dF_row / dz_k. The certificates evaluate it
/// on balls over a box, where jets would carry every derivative through every operation
/// (several times the products, and large values to move).
///   q.q - 1:                       2 q
///   d_i.d_i - r_i:                 -2 d_i in x, -2 d_i . (dR/dq_k b_i) in q_k
///   sum lambda_i d_i + F:          -sum lambda_i in x (diagonal), -sum lambda_i dR/dq_k b_i
///                                  in q_k, d_i in lambda_i
///   sum lambda_i (x + R b_i) x a_i + (x + R g) x F:
///                                  -skew(F + sum lambda_i a_i) in x,
///                                  sum lambda_i (dR/dq_k b_i) x a_i + (dR/dq_k g) x F in q_k,
///                                  (x + R b_i) x a_i in lambda_i
pub fn affine_jacobian_on<T: Ring + Mul<C, Output = T>, const M: usize, const N: usize>(
    z: &[T; N],
    p: &RingParams<C, M>,
) -> [[T; N]; N] {
    debug_assert_eq!(N, M + 7);
    let zero = T::constant(C::new(0.0, 0.0));
    let mut jac = [[zero; N]; N];
    let x = [z[0], z[1], z[2]];
    let q = [z[3], z[4], z[5], z[6]];
    let two = C::new(2.0, 0.0);
    let dr = rotation_derivatives_on(q);
    let (rot, _) = rotation_on(q);
    let (fr, mr) = (1 + M, 4 + M); // first rows of force and moment
    for k in 0..4 {
        jac[3 + k][0] = q[k] * two;
    }
    let mut lambda_sum = zero;
    // the moment's x x (F + sum lambda_i a_i): its derivative in x is -skew of that sum
    let mut crossed_with_x: [T; 3] = std::array::from_fn(|r| T::constant(p.load[r]));
    for i in 0..M {
        let li = z[7 + i];
        let (ai, bi) = (&p.a[i], &p.b[i]);
        let mat_vec = |m: &[[T; 3]; 3]| -> [T; 3] {
            std::array::from_fn(|r| m[r][0] * bi[0] + m[r][1] * bi[1] + m[r][2] * bi[2])
        };
        let cols: [[T; 3]; 4] = std::array::from_fn(|k| mat_vec(&dr[k]));
        let arm: [T; 3] = {
            let rb = mat_vec(&rot);
            std::array::from_fn(|r| x[r] + rb[r])
        };
        let di: [T; 3] = std::array::from_fn(|r| T::constant(ai[r]) - arm[r]);
        for r in 0..3 {
            jac[r][1 + i] = di[r] * -two;
        }
        for k in 0..4 {
            jac[3 + k][1 + i] = (di[0] * cols[k][0] + di[1] * cols[k][1] + di[2] * cols[k][2]) * -two;
        }
        let torque = cross_with(&arm, ai);
        for r in 0..3 {
            jac[7 + i][fr + r] = di[r];
            jac[7 + i][mr + r] = torque[r];
            crossed_with_x[r] = crossed_with_x[r] + li * ai[r];
        }
        for k in 0..4 {
            let turn = cross_with(&cols[k], ai);
            for r in 0..3 {
                jac[3 + k][fr + r] = jac[3 + k][fr + r] - cols[k][r] * li;
                jac[3 + k][mr + r] = jac[3 + k][mr + r] + turn[r] * li;
            }
        }
        lambda_sum = lambda_sum + li;
    }
    for k in 0..4 {
        let turn = cross_with(&rotate_with(&dr[k], &p.arm), &p.load);
        for r in 0..3 {
            jac[3 + k][mr + r] = jac[3 + k][mr + r] + turn[r];
        }
    }
    let v = crossed_with_x;
    let skew = [[zero, -v[2], v[1]], [v[2], zero, -v[0]], [-v[1], v[0], zero]];
    for r in 0..3 {
        jac[r][fr + r] = -lambda_sum;
        for c in 0..3 {
            jac[c][mr + r] = -skew[r][c];
        }
    }
    jac
}
