//! The two polynomial families of the spatial inverse problems (dimensionless units).
//!
//! Both keep the equilibrium (3.9) in the unknowns lambda_i = tau_i / rho_i, like the DGP
//! model; the cable lengths (3.8) are outputs, rho_i = |a_i - B_i|. The assigned pose
//! variables enter as constraints "platform point P on a plane": n . P - d = 0.
//!
//! * `FreeOrientation`: unknowns (x, q, lambda), N = 7 + m. Equations: q.q - 1, force and
//!   moment balance about O, and m constraints n_k . (x + R(q) p_k) - d_k (p_k = 0 puts G
//!   itself on the plane). Position of G assigned = three planes through G.
//! * `FixedOrientation`: the rotation is given, so only the arms r_i = R b_i enter; unknowns
//!   (x, lambda), N = 3 + m, with m - 3 planes for G. Here the trivial configurations
//!   B_i = A_i (lambda_i free) form positive-dimensional components, which the homotopy,
//!   tracking isolated solutions only, never reaches.

use crate::endpoints::canonical;
use crate::family::Family;
use crate::model::{rotation, rotation_derivatives, skew, Vec3};
use crate::monodromy::{balance_moment, random_complex, random_vec3, seed_pair};
use nalgebra::{Matrix3, SMatrix, SVector, Vector4};
use num_complex::Complex64 as C;
use rand_chacha::ChaCha8Rng;

fn zero3() -> Vec3 {
    Vec3::zeros()
}

/// d(R(q) v)/dq as a 3 x 4 matrix.
fn rotated_jacobian(q: &Vector4<C>, v: &Vec3) -> SMatrix<C, 3, 4> {
    let dr = rotation_derivatives(q);
    SMatrix::<C, 3, 4>::from_fn(|r, k| dr[k][r][0] * v[0] + dr[k][r][1] * v[1] + dr[k][r][2] * v[2])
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
    fn parts<const N: usize>(z: &SVector<C, N>) -> (Vec3, Vector4<C>, [C; M]) {
        (Vec3::new(z[0], z[1], z[2]), Vector4::new(z[3], z[4], z[5], z[6]), std::array::from_fn(|i| z[7 + i]))
    }
}

impl<const M: usize, const N: usize> Family<N> for FreeOrientation<M> {
    type P = FreeParams<M>;

    fn degrees(&self) -> [i32; N] {
        std::array::from_fn(|k| match k {
            0 => 2,
            1..=6 => 3,
            _ => 2,
        })
    }

    fn residual_and_jacobian(&self, z: &SVector<C, N>, p: &FreeParams<M>) -> (SVector<C, N>, SMatrix<C, N, N>) {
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

    fn parameter_derivative(&self, z: &SVector<C, N>, p: &FreeParams<M>, dp: &FreeParams<M>) -> SVector<C, N> {
        let (x, q, lambda) = Self::parts(z);
        let rot = rotation(&q);
        let mut g = SVector::<C, N>::zeros();
        let mut force = dp.load;
        let mut moment = x.cross(&dp.load);
        for i in 0..M {
            force += (dp.a[i] - rot * dp.b[i]) * lambda[i];
            moment += ((rot * dp.b[i]).cross(&p.a[i]) + (x + rot * p.b[i]).cross(&dp.a[i])) * lambda[i];
        }
        for r in 0..3 {
            g[1 + r] = force[r];
            g[4 + r] = moment[r];
        }
        for k in 0..M {
            g[7 + k] = dp.n[k].dot(&(x + rot * p.p[k])) + p.n[k].dot(&(rot * dp.p[k])) - dp.d[k];
        }
        g
    }

    fn shifted(&self, p: &FreeParams<M>, dp: &FreeParams<M>, s: C) -> FreeParams<M> {
        FreeParams {
            a: std::array::from_fn(|i| p.a[i] + dp.a[i] * s),
            b: std::array::from_fn(|i| p.b[i] + dp.b[i] * s),
            load: p.load + dp.load * s,
            n: std::array::from_fn(|i| p.n[i] + dp.n[i] * s),
            p: std::array::from_fn(|i| p.p[i] + dp.p[i] * s),
            d: std::array::from_fn(|i| p.d[i] + dp.d[i] * s),
        }
    }

    fn relative_residual(&self, z: &SVector<C, N>, p: &FreeParams<M>) -> f64 {
        let (f, _) = self.residual_and_jacobian(z, p);
        let (x, q, lambda) = Self::parts(z);
        let rot = rotation(&q);
        let xn = x.norm();
        let (mut force, mut moment) = (p.load.norm(), xn * p.load.norm());
        for i in 0..M {
            let arm = (rot * p.b[i]).norm();
            force += lambda[i].norm() * (p.a[i].norm() + xn + arm);
            moment += lambda[i].norm() * (xn + arm) * p.a[i].norm();
        }
        let mut worst = f[0].norm() / q.norm_squared().max(1.0);
        for r in 0..3 {
            worst = worst.max(f[1 + r].norm() / force).max(f[4 + r].norm() / moment.max(f64::MIN_POSITIVE));
        }
        for k in 0..M {
            let scale = p.n[k].norm() * (xn + (rot * p.p[k]).norm()) + p.d[k].norm();
            worst = worst.max(f[7 + k].norm() / scale.max(f64::MIN_POSITIVE));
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

    fn seed(&self, rng: &mut ChaCha8Rng) -> (FreeParams<M>, SVector<C, N>) {
        // A random equilibrium (as for the DGP), then planes through its points.
        let (dgp, z) = seed_pair::<M, N>(rng, None);
        let (x, q, _) = Self::parts(&z);
        let rot = rotation(&q);
        let n: [Vec3; M] = std::array::from_fn(|_| random_vec3(rng, 1.0));
        let p: [Vec3; M] = std::array::from_fn(|k| if self.at_g[k] { zero3() } else { random_vec3(rng, 0.3) });
        let d = std::array::from_fn(|k| n[k].dot(&(x + rot * p[k])));
        (FreeParams { a: dgp.a, b: dgp.b, load: dgp.load, n, p, d }, z)
    }

    fn canonical(&self, z: &SVector<C, N>) -> SVector<C, N> {
        canonical(z)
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
}

impl<const M: usize, const N: usize> Family<N> for FixedOrientation<M> {
    type P = FixedParams<M>;

    fn degrees(&self) -> [i32; N] {
        std::array::from_fn(|k| if k < 6 { 2 } else { 1 })
    }

    fn residual_and_jacobian(&self, z: &SVector<C, N>, p: &FixedParams<M>) -> (SVector<C, N>, SMatrix<C, N, N>) {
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

    fn parameter_derivative(&self, z: &SVector<C, N>, p: &FixedParams<M>, dp: &FixedParams<M>) -> SVector<C, N> {
        let x = Vec3::new(z[0], z[1], z[2]);
        let mut g = SVector::<C, N>::zeros();
        let mut force = dp.load;
        let mut moment = x.cross(&dp.load);
        for i in 0..M {
            let lambda = z[3 + i];
            force += (dp.a[i] - dp.arm[i]) * lambda;
            moment += (dp.arm[i].cross(&p.a[i]) + (x + p.arm[i]).cross(&dp.a[i])) * lambda;
        }
        for r in 0..3 {
            g[r] = force[r];
            g[3 + r] = moment[r];
        }
        for k in 0..Self::PLANES {
            g[6 + k] = dp.n[k].dot(&x) - dp.d[k];
        }
        g
    }

    fn shifted(&self, p: &FixedParams<M>, dp: &FixedParams<M>, s: C) -> FixedParams<M> {
        FixedParams {
            a: std::array::from_fn(|i| p.a[i] + dp.a[i] * s),
            arm: std::array::from_fn(|i| p.arm[i] + dp.arm[i] * s),
            load: p.load + dp.load * s,
            n: std::array::from_fn(|i| p.n[i] + dp.n[i] * s),
            d: std::array::from_fn(|i| p.d[i] + dp.d[i] * s),
        }
    }

    fn relative_residual(&self, z: &SVector<C, N>, p: &FixedParams<M>) -> f64 {
        let (f, _) = self.residual_and_jacobian(z, p);
        let x = Vec3::new(z[0], z[1], z[2]);
        let xn = x.norm();
        let (mut force, mut moment) = (p.load.norm(), xn * p.load.norm());
        for i in 0..M {
            let lambda = z[3 + i].norm();
            force += lambda * (p.a[i].norm() + xn + p.arm[i].norm());
            moment += lambda * (xn + p.arm[i].norm()) * p.a[i].norm();
        }
        let mut worst: f64 = 0.0;
        for r in 0..3 {
            worst = worst.max(f[r].norm() / force).max(f[3 + r].norm() / moment.max(f64::MIN_POSITIVE));
        }
        for k in 0..Self::PLANES {
            let scale = p.n[k].norm() * xn + p.d[k].norm();
            worst = worst.max(f[6 + k].norm() / scale.max(f64::MIN_POSITIVE));
        }
        worst
    }

    fn random_point(&self, rng: &mut ChaCha8Rng) -> FixedParams<M> {
        FixedParams {
            a: std::array::from_fn(|_| random_vec3(rng, 0.8)),
            arm: std::array::from_fn(|_| random_vec3(rng, 0.3)),
            load: random_vec3(rng, 1.0),
            n: std::array::from_fn(|k| if k < Self::PLANES { random_vec3(rng, 1.0) } else { zero3() }),
            d: std::array::from_fn(|k| if k < Self::PLANES { random_complex(rng, 0.5) } else { C::from(0.0) }),
        }
    }

    fn seed(&self, rng: &mut ChaCha8Rng) -> (FixedParams<M>, SVector<C, N>) {
        let x = random_vec3(rng, 0.5);
        let lambda: [C; M] = std::array::from_fn(|_| C::from(1.0) + random_complex(rng, 0.5));
        let arm: [Vec3; M] = std::array::from_fn(|_| random_vec3(rng, 0.3));
        let mut a: [Vec3; M] = std::array::from_fn(|_| random_vec3(rng, 0.8));
        let all: Vec<usize> = (0..M).collect();
        balance_moment(&x, &arm, &lambda, &mut a, &all);
        let load = -(0..M).map(|i| (a[i] - x - arm[i]) * lambda[i]).sum::<Vec3>();
        let n: [Vec3; M] = std::array::from_fn(|k| if k < Self::PLANES { random_vec3(rng, 1.0) } else { zero3() });
        let d = std::array::from_fn(|k| n[k].dot(&x));
        let z = SVector::<C, N>::from_fn(|k, _| if k < 3 { x[k] } else { lambda[k - 3] });
        (FixedParams { a, arm, load, n, d }, z)
    }
}
