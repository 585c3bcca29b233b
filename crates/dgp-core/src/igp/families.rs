//! The two polynomial families of the spatial inverse problems (dimensionless units), as
//! systems of the continuation engine: each writes its homogeneous equations once, on any
//! ring, and gets its Jacobians, path series and double-double evaluations from them.
//!
//! Both keep the equilibrium (3.9) in the unknowns lambda_i = tau_i / rho_i, like the DGP
//! model; the cable lengths (3.8) are outputs, rho_i = |a_i - B_i|. The assigned pose
//! variables enter as constraints "platform point P on a plane": n . P - d = 0.
//!
//! * `FreeOrientation`: unknowns (x, q, lambda), N = 7 + m. Equations: q.q - 1, force and
//!   moment balance about O, and m constraints n_k . (x + R(q) p_k) - d_k (p_k = 0 puts G
//!   itself on the plane). Position of G assigned = three planes through G. Homogenised
//!   (w = (x s, q s, lambda s, s)): q.q - s^2, s^3 F + sum lambda_i (s^2 a_i - s x - R b_i),
//!   s^2 x x F + sum lambda_i (s x + R b_i) x a_i, n_k . (s x + R p_k) - s^2 d_k.
//! * `FixedOrientation`: the rotation is given, so only the arms r_i = R b_i enter; unknowns
//!   (x, lambda), N = 3 + m, with m - 3 planes for G. Homogenised:
//!   s^2 F + sum lambda_i (s a_i - x - s r_i), s x x F + sum lambda_i (x + s r_i) x a_i,
//!   n_k . x - s d_k. Here the trivial configurations B_i = A_i (lambda_i free) form
//!   positive-dimensional components, which the homotopy, tracking isolated solutions only,
//!   never reaches.

use crate::model::entries::entrywise_parameters;
use crate::model::geometry::{cross_with, dot_with, rotate_with, rotation, rotation_derivatives, rotation_on, skew};
use crate::model::pose::QuaternionSign;
use crate::model::random::{balance_moment, random_complex, random_vec3, seed_pair};
use crate::model::Vec3;
use continuation::endpoints::NoSymmetry;
use continuation::expansion::SeriesExpansion;
use continuation::numbers::series::Affine;
use continuation::numbers::Ring;
use continuation::system::{affine_residual, homogenised, System};
use nalgebra::{Matrix3, SMatrix, SVector, Vector4};
use num_complex::Complex64 as C;
use rand_chacha::ChaCha8Rng;
use std::ops::Mul;

fn zero3() -> Vec3 {
    Vec3::zeros()
}

/// d(R(q) v)/dq as a 3 x 4 matrix.
fn rotated_jacobian(q: &Vector4<C>, v: &Vec3) -> SMatrix<C, 3, 4> {
    let dr = rotation_derivatives(q);
    SMatrix::<C, 3, 4>::from_fn(|r, k| dr[k][r][0] * v[0] + dr[k][r][1] * v[1] + dr[k][r][2] * v[2])
}

/// Adds a cable's terms to the homogenised force and moment balance about O: lambda
/// (a_weight a - lever) to the force and lambda (lever x a) to the moment, where the lever
/// runs from O to the platform anchor and a_weight is the power of s that a carries.
#[inline(always)]
fn add_cable<T: Ring + Mul<Q, Output = T>, Q: Copy>(
    force: &mut [T; 3],
    moment: &mut [T; 3],
    lever: &[T; 3],
    a: &[Q; 3],
    a_weight: T,
    lambda: T,
) {
    let torque = cross_with(lever, a);
    for r in 0..3 {
        force[r] = force[r] + (a_weight * a[r] - lever[r]) * lambda;
        moment[r] = moment[r] + torque[r] * lambda;
    }
}

/// The larger of two relative residuals, NaN winning: `f64::max` drops a NaN, and a point
/// where the equations are not finite would then pass for exact.
fn worse(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// `worst` and the residuals of the force and moment balance (f[first..first + 3] and
/// f[first + 3..first + 6]), each relative to the size of its terms, whichever is largest:
/// G at distance `xn` from O, and each cable given by |lambda|, |a| and |arm| (the arm R b
/// from G to the platform anchor).
fn balance_residual<const N: usize>(
    mut worst: f64,
    f: &SVector<C, N>,
    first: usize,
    load: f64,
    xn: f64,
    cables: impl Iterator<Item = (f64, f64, f64)>,
) -> f64 {
    let (mut force, mut moment) = (load, xn * load);
    for (lambda, a, arm) in cables {
        force += lambda * (a + xn + arm);
        moment += lambda * (xn + arm) * a;
    }
    for r in 0..3 {
        worst = worse(
            worse(worst, f[first + r].norm() / force),
            f[first + 3 + r].norm() / moment.max(f64::MIN_POSITIVE),
        );
    }
    worst
}

/// The methods of `System` that both families write alike: the parameters' coefficients
/// entry by entry, path series from the formula, and the hand-written affine equations
/// (`affine_residual_and_jacobian`, of degrees `degrees`) homogenised.
macro_rules! affine_family_methods {
    ($params:ident, $coefficients:ident) => {
        fn coefficients<Q: Copy>(
            &self,
            p: &$params<M>,
            dp: &$params<M>,
            make: impl Fn(C, C) -> Q,
        ) -> $coefficients<Q, M> {
            p.coefficients(dp, make)
        }

        fn expansion<'a>(
            &'a self,
            patch: &SVector<C, N1>,
            moving: $coefficients<Affine, M>,
        ) -> SeriesExpansion<'a, Self, N, N1> {
            SeriesExpansion::new(self, patch, moving)
        }

        fn homogeneous_residual_and_jacobian(
            &self,
            w: &SVector<C, N1>,
            p: &$params<M>,
            patch: &SVector<C, N1>,
        ) -> (SVector<C, N1>, SMatrix<C, N1, N1>) {
            homogenised(
                |z| Self::affine_residual_and_jacobian::<N>(z, p),
                &Self::degrees::<N>(),
                w,
                patch,
            )
        }

        fn residual_and_jacobian(&self, z: &SVector<C, N>, p: &$params<M>) -> (SVector<C, N>, SMatrix<C, N, N>) {
            Self::affine_residual_and_jacobian::<N>(z, p)
        }
    };
}

#[derive(Clone, Debug)]
pub struct FreeParams<const M: usize> {
    pub a: [Vec3; M],
    /// Platform anchors relative to G, in the platform frame.
    pub b: [Vec3; M],
    pub load: Vec3,
    /// Constraint k: n[k] . (x + R p[k]) = d[k].
    pub n: [Vec3; M],
    pub p: [Vec3; M],
    pub d: [C; M],
}

/// Unknowns (x, q, lambda) with m platform points on planes.
pub struct FreeOrientation<const M: usize> {
    /// Constraints whose point is G itself (p = 0 whatever the parameters).
    pub at_g: [bool; M],
}

impl<const M: usize> FreeOrientation<M> {
    /// Degrees of q.q - 1, force and moment, and the constraints.
    fn degrees<const N: usize>() -> [i32; N] {
        std::array::from_fn(|k| match k {
            0 => 2,
            1..=6 => 3,
            _ => 2,
        })
    }

    /// The affine equations and their hand-written Jacobian (the generic formula's are the
    /// reference, see the tests).
    fn affine_residual_and_jacobian<const N: usize>(
        z: &SVector<C, N>,
        p: &FreeParams<M>,
    ) -> (SVector<C, N>, SMatrix<C, N, N>) {
        debug_assert_eq!(N, M + 7);
        let (x, q, lambda) = Self::parts(z);
        let rot = rotation(&q);
        let mut f = SVector::<C, N>::zeros();
        let mut j = SMatrix::<C, N, N>::zeros();
        f[0] = q.dot(&q) - 1.0;
        for k in 0..4 {
            j[(0, 3 + k)] = q[k] * 2.0;
        }
        let mut force = p.load;
        let mut moment = x.cross(&p.load);
        let mut force_x = Matrix3::<C>::zeros();
        let mut moment_x = -skew(&p.load);
        let mut force_q = SMatrix::<C, 3, 4>::zeros();
        let mut moment_q = SMatrix::<C, 3, 4>::zeros();
        for i in 0..M {
            let arm = rot * p.b[i];
            let d = p.a[i] - x - arm;
            let lever = x + arm;
            let darm = rotated_jacobian(&q, &p.b[i]);
            force += d * lambda[i];
            moment += lever.cross(&p.a[i]) * lambda[i];
            force_x -= Matrix3::identity() * lambda[i];
            moment_x -= skew(&p.a[i]) * lambda[i];
            force_q -= darm * lambda[i];
            moment_q -= skew(&p.a[i]) * darm * lambda[i];
            let dm = lever.cross(&p.a[i]);
            for r in 0..3 {
                j[(1 + r, 7 + i)] = d[r];
                j[(4 + r, 7 + i)] = dm[r];
            }
        }
        for r in 0..3 {
            f[1 + r] = force[r];
            f[4 + r] = moment[r];
            for c in 0..3 {
                j[(1 + r, c)] = force_x[(r, c)];
                j[(4 + r, c)] = moment_x[(r, c)];
            }
            for c in 0..4 {
                j[(1 + r, 3 + c)] = force_q[(r, c)];
                j[(4 + r, 3 + c)] = moment_q[(r, c)];
            }
        }
        for k in 0..M {
            let point = x + rot * p.p[k];
            f[7 + k] = p.n[k].dot(&point) - p.d[k];
            let dq = p.n[k].transpose() * rotated_jacobian(&q, &p.p[k]);
            for c in 0..3 {
                j[(7 + k, c)] = p.n[k][c];
            }
            for c in 0..4 {
                j[(7 + k, 3 + c)] = dq[c];
            }
        }
        (f, j)
    }

    fn parts<const N: usize>(z: &SVector<C, N>) -> (Vec3, Vector4<C>, [C; M]) {
        (
            Vec3::new(z[0], z[1], z[2]),
            Vector4::new(z[3], z[4], z[5], z[6]),
            std::array::from_fn(|i| z[7 + i]),
        )
    }
}

/// The parameters of `FreeOrientation` as coefficients of the formula.
#[derive(Clone)]
pub struct FreeCoefficients<Q, const M: usize> {
    a: [[Q; 3]; M],
    b: [[Q; 3]; M],
    load: [Q; 3],
    n: [[Q; 3]; M],
    p: [[Q; 3]; M],
    d: [Q; M],
}

entrywise_parameters!(FreeParams => FreeCoefficients { a, b, load, n, p, d });

impl<const M: usize, const N: usize, const N1: usize> System<N, N1> for FreeOrientation<M> {
    type Params = FreeParams<M>;
    type Coefficients<Q: Copy> = FreeCoefficients<Q, M>;
    type Symmetry = QuaternionSign;
    type Expansion<'a> = SeriesExpansion<'a, Self, N, N1>;

    affine_family_methods!(FreeParams, FreeCoefficients);

    fn equations<T: Ring + Mul<Q, Output = T>, Q: Copy>(&self, w: &[T; N1], p: &FreeCoefficients<Q, M>) -> [T; N1] {
        debug_assert_eq!(N, M + 7);
        let x = [w[0], w[1], w[2]];
        let s = w[7 + M];
        let s2 = s * s;
        let (rot, qq) = rotation_on([w[3], w[4], w[5], w[6]]);
        let xs: [T; 3] = std::array::from_fn(|r| x[r] * s);
        let mut f = [T::constant(C::new(0.0, 0.0)); N1];
        f[0] = qq - s2;
        let x_cross_load = cross_with(&x, &p.load);
        let mut force: [T; 3] = std::array::from_fn(|r| s2 * s * p.load[r]);
        let mut moment: [T; 3] = std::array::from_fn(|r| x_cross_load[r] * s2);
        for i in 0..M {
            let lambda = w[7 + i];
            let rb = rotate_with(&rot, &p.b[i]);
            let arm: [T; 3] = std::array::from_fn(|r| xs[r] + rb[r]);
            add_cable(&mut force, &mut moment, &arm, &p.a[i], s2, lambda);
        }
        f[1..4].copy_from_slice(&force);
        f[4..7].copy_from_slice(&moment);
        for k in 0..M {
            let rp = rotate_with(&rot, &p.p[k]);
            let point: [T; 3] = std::array::from_fn(|r| xs[r] + rp[r]);
            f[7 + k] = dot_with(&point, &p.n[k]) - s2 * p.d[k];
        }
        f
    }

    fn relative_residual(&self, z: &SVector<C, N>, p: &FreeParams<M>) -> f64 {
        let f = affine_residual::<Self, N, N1>(self, z, p);
        let (x, q, lambda) = Self::parts(z);
        let rot = rotation(&q);
        let xn = x.norm();
        let cables = (0..M).map(|i| (lambda[i].norm(), p.a[i].norm(), (rot * p.b[i]).norm()));
        let unit = f[0].norm() / q.norm_squared().max(1.0);
        let mut worst = balance_residual(unit, &f, 1, p.load.norm(), xn, cables);
        for k in 0..M {
            let scale = p.n[k].norm() * (xn + (rot * p.p[k]).norm()) + p.d[k].norm();
            worst = worse(worst, f[7 + k].norm() / scale.max(f64::MIN_POSITIVE));
        }
        worst
    }

    fn random_point(&self, rng: &mut ChaCha8Rng) -> FreeParams<M> {
        FreeParams {
            a: std::array::from_fn(|_| random_vec3(rng, 0.8)),
            b: std::array::from_fn(|_| random_vec3(rng, 0.3)),
            load: random_vec3(rng, 1.0),
            n: std::array::from_fn(|_| random_vec3(rng, 1.0)),
            p: std::array::from_fn(|k| if self.at_g[k] { zero3() } else { random_vec3(rng, 0.3) }),
            d: std::array::from_fn(|_| random_complex(rng, 0.5)),
        }
    }
}

/// A family whose monodromy starts from a random parameter point with one known solution.
pub trait Seeded<const N: usize, const N1: usize>: System<N, N1> {
    fn seed(&self, rng: &mut ChaCha8Rng) -> (Self::Params, SVector<C, N>);
    /// Where the unit quaternion starts among the unknowns (after x), when it is one.
    fn quaternion_at(&self) -> Option<usize>;
    /// The unknowns that are the lambdas (tension over length) of the cables.
    fn tensions_at(&self) -> std::ops::Range<usize>;
}

impl<const M: usize, const N: usize, const N1: usize> Seeded<N, N1> for FreeOrientation<M> {
    fn quaternion_at(&self) -> Option<usize> {
        Some(3)
    }
    fn tensions_at(&self) -> std::ops::Range<usize> {
        7..7 + M
    }
    fn seed(&self, rng: &mut ChaCha8Rng) -> (FreeParams<M>, SVector<C, N>) {
        // A random equilibrium (as for the DGP), then planes through its points.
        let (dgp, z) = seed_pair::<M, N>(rng, None);
        let (x, q, _) = Self::parts(&z);
        let rot = rotation(&q);
        let n: [Vec3; M] = std::array::from_fn(|_| random_vec3(rng, 1.0));
        let p: [Vec3; M] = std::array::from_fn(|k| if self.at_g[k] { zero3() } else { random_vec3(rng, 0.3) });
        let d = std::array::from_fn(|k| n[k].dot(&(x + rot * p[k])));
        (
            FreeParams {
                a: dgp.a,
                b: dgp.b,
                load: dgp.load,
                n,
                p,
                d,
            },
            z,
        )
    }
}

#[derive(Clone, Debug)]
pub struct FixedParams<const M: usize> {
    pub a: [Vec3; M],
    /// Arms R b_i of the given rotation.
    pub arm: [Vec3; M],
    pub load: Vec3,
    /// The first m - 3 entries: planes n . x = d for G.
    pub n: [Vec3; M],
    pub d: [C; M],
}

/// Unknowns (x, lambda) for a given rotation, with m - 3 planes for G.
pub struct FixedOrientation<const M: usize>;

impl<const M: usize> FixedOrientation<M> {
    pub const PLANES: usize = M - 3;

    /// Degrees of force and moment, and the planes.
    fn degrees<const N: usize>() -> [i32; N] {
        std::array::from_fn(|k| if k < 6 { 2 } else { 1 })
    }

    /// The affine equations and their hand-written Jacobian (the generic formula's are the
    /// reference, see the tests).
    fn affine_residual_and_jacobian<const N: usize>(
        z: &SVector<C, N>,
        p: &FixedParams<M>,
    ) -> (SVector<C, N>, SMatrix<C, N, N>) {
        debug_assert_eq!(N, M + 3);
        let x = Vec3::new(z[0], z[1], z[2]);
        let mut f = SVector::<C, N>::zeros();
        let mut j = SMatrix::<C, N, N>::zeros();
        let mut force = p.load;
        let mut moment = x.cross(&p.load);
        let mut moment_x = -skew(&p.load);
        let mut lambda_sum = C::from(0.0);
        for i in 0..M {
            let lambda = z[3 + i];
            let d = p.a[i] - x - p.arm[i];
            let dm = (x + p.arm[i]).cross(&p.a[i]);
            force += d * lambda;
            moment += dm * lambda;
            moment_x -= skew(&p.a[i]) * lambda;
            lambda_sum += lambda;
            for r in 0..3 {
                j[(r, 3 + i)] = d[r];
                j[(3 + r, 3 + i)] = dm[r];
            }
        }
        for r in 0..3 {
            f[r] = force[r];
            f[3 + r] = moment[r];
            j[(r, r)] = -lambda_sum;
            for c in 0..3 {
                j[(3 + r, c)] = moment_x[(r, c)];
            }
        }
        for k in 0..Self::PLANES {
            f[6 + k] = p.n[k].dot(&x) - p.d[k];
            for c in 0..3 {
                j[(6 + k, c)] = p.n[k][c];
            }
        }
        (f, j)
    }
}

/// The parameters of `FixedOrientation` as coefficients of the formula.
#[derive(Clone)]
pub struct FixedCoefficients<Q, const M: usize> {
    a: [[Q; 3]; M],
    arm: [[Q; 3]; M],
    load: [Q; 3],
    n: [[Q; 3]; M],
    d: [Q; M],
}

entrywise_parameters!(FixedParams => FixedCoefficients { a, arm, load, n, d });

impl<const M: usize, const N: usize, const N1: usize> System<N, N1> for FixedOrientation<M> {
    type Params = FixedParams<M>;
    type Coefficients<Q: Copy> = FixedCoefficients<Q, M>;
    type Symmetry = NoSymmetry;
    type Expansion<'a> = SeriesExpansion<'a, Self, N, N1>;

    affine_family_methods!(FixedParams, FixedCoefficients);

    fn equations<T: Ring + Mul<Q, Output = T>, Q: Copy>(&self, w: &[T; N1], p: &FixedCoefficients<Q, M>) -> [T; N1] {
        debug_assert_eq!(N, M + 3);
        let x = [w[0], w[1], w[2]];
        let s = w[3 + M];
        let mut f = [T::constant(C::new(0.0, 0.0)); N1];
        let x_cross_load = cross_with(&x, &p.load);
        let mut force: [T; 3] = std::array::from_fn(|r| s * s * p.load[r]);
        let mut moment: [T; 3] = std::array::from_fn(|r| x_cross_load[r] * s);
        for i in 0..M {
            let lambda = w[3 + i];
            let lever: [T; 3] = std::array::from_fn(|r| x[r] + s * p.arm[i][r]);
            add_cable(&mut force, &mut moment, &lever, &p.a[i], s, lambda);
        }
        f[..3].copy_from_slice(&force);
        f[3..6].copy_from_slice(&moment);
        for k in 0..Self::PLANES {
            f[6 + k] = dot_with(&x, &p.n[k]) - s * p.d[k];
        }
        f
    }

    fn relative_residual(&self, z: &SVector<C, N>, p: &FixedParams<M>) -> f64 {
        let f = affine_residual::<Self, N, N1>(self, z, p);
        let x = Vec3::new(z[0], z[1], z[2]);
        let xn = x.norm();
        let cables = (0..M).map(|i| (z[3 + i].norm(), p.a[i].norm(), p.arm[i].norm()));
        let mut worst = balance_residual(0.0, &f, 0, p.load.norm(), xn, cables);
        for k in 0..Self::PLANES {
            let scale = p.n[k].norm() * xn + p.d[k].norm();
            worst = worse(worst, f[6 + k].norm() / scale.max(f64::MIN_POSITIVE));
        }
        worst
    }

    fn random_point(&self, rng: &mut ChaCha8Rng) -> FixedParams<M> {
        FixedParams {
            a: std::array::from_fn(|_| random_vec3(rng, 0.8)),
            arm: std::array::from_fn(|_| random_vec3(rng, 0.3)),
            load: random_vec3(rng, 1.0),
            n: std::array::from_fn(|k| {
                if k < Self::PLANES {
                    random_vec3(rng, 1.0)
                } else {
                    zero3()
                }
            }),
            d: std::array::from_fn(|k| {
                if k < Self::PLANES {
                    random_complex(rng, 0.5)
                } else {
                    C::from(0.0)
                }
            }),
        }
    }
}

impl<const M: usize, const N: usize, const N1: usize> Seeded<N, N1> for FixedOrientation<M> {
    fn quaternion_at(&self) -> Option<usize> {
        None
    }
    fn tensions_at(&self) -> std::ops::Range<usize> {
        3..3 + M
    }
    fn seed(&self, rng: &mut ChaCha8Rng) -> (FixedParams<M>, SVector<C, N>) {
        let x = random_vec3(rng, 0.5);
        let lambda: [C; M] = std::array::from_fn(|_| C::from(1.0) + random_complex(rng, 0.5));
        let arm: [Vec3; M] = std::array::from_fn(|_| random_vec3(rng, 0.3));
        let mut a: [Vec3; M] = std::array::from_fn(|_| random_vec3(rng, 0.8));
        let all: Vec<usize> = (0..M).collect();
        balance_moment(&x, &arm, &lambda, &mut a, &all);
        let load = -(0..M).map(|i| (a[i] - x - arm[i]) * lambda[i]).sum::<Vec3>();
        let n: [Vec3; M] = std::array::from_fn(|k| {
            if k < Self::PLANES {
                random_vec3(rng, 1.0)
            } else {
                zero3()
            }
        });
        let d = std::array::from_fn(|k| n[k].dot(&x));
        let z = SVector::<C, N>::from_fn(|k, _| if k < 3 { x[k] } else { lambda[k - 3] });
        (FixedParams { a, arm, load, n, d }, z)
    }
}
