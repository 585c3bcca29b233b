//! The all-taut system of one taut set W along a trajectory, in real numbers and in the
//! dimensionless frame: unknowns z = (x, q, lambda) (N = 7 + m), the engine's model
//! equations and Jacobian (`model::residual_and_jacobian`), and their derivative with
//! respect to the time of the trajectory (only the squared lengths r_i move:
//! dr_i/dt = 2 rho_i drho_i/dt).

use crate::model::{self, Params, Vec3};
use crate::robot::{Robot, Scaling};
use nalgebra::{DMatrix, DVector, SVector, Vector3};
use num_complex::Complex64 as C;

/// The robot's fixed data in the dimensionless frame of the start (the frame does not move
/// with the lengths, so that poses compare along the whole trajectory).
#[derive(Clone, Debug)]
pub struct Frame {
    pub scaling: Scaling,
    /// Base anchors A_i.
    pub a: Vec<Vector3<f64>>,
    /// Platform anchors relative to G, B_i - G, in the platform frame.
    pub b: Vec<Vector3<f64>>,
    /// Unit load vector.
    pub load: Vector3<f64>,
}

impl Frame {
    pub fn new(robot: &Robot) -> Frame {
        let scaling = robot.scaling();
        let v = |p: [f64; 3]| Vector3::new(p[0], p[1], p[2]);
        Frame {
            scaling,
            a: robot.a.iter().map(|&p| v(scaling.to_internal_point(p))).collect(),
            b: robot
                .b
                .iter()
                .map(|&p| v(scaling.to_internal_vector([p[0] - robot.g[0], p[1] - robot.g[1], p[2] - robot.g[2]])))
                .collect(),
            load: v(robot.load) / scaling.force,
        }
    }

    pub fn cables(&self) -> usize {
        self.a.len()
    }

    /// Lengths in the frame's unit.
    pub fn scaled(&self, rho: &[f64]) -> Vec<f64> {
        rho.iter().map(|r| r / self.scaling.length).collect()
    }

    /// B_k at the pose (x, R).
    pub fn anchor(&self, k: usize, x: &Vector3<f64>, rot: &nalgebra::Matrix3<f64>) -> Vector3<f64> {
        x + rot * self.b[k]
    }
}

fn complex3(v: &Vector3<f64>) -> Vec3 {
    Vec3::new(C::from(v[0]), C::from(v[1]), C::from(v[2]))
}

/// Residual F, Jacobian dF/dz and dF/dt of the all-taut system of `taut` at z, with the
/// (dimensionless) lengths `rho` and their rates `rate`.
pub fn evaluate(
    frame: &Frame,
    taut: &[usize],
    z: &DVector<f64>,
    rho: &[f64],
    rate: &[f64],
) -> (DVector<f64>, DMatrix<f64>, DVector<f64>) {
    match taut.len() {
        2 => evaluate_m::<2, 9>(frame, taut, z, rho, rate),
        3 => evaluate_m::<3, 10>(frame, taut, z, rho, rate),
        4 => evaluate_m::<4, 11>(frame, taut, z, rho, rate),
        5 => evaluate_m::<5, 12>(frame, taut, z, rho, rate),
        6 => evaluate_m::<6, 13>(frame, taut, z, rho, rate),
        m => unreachable!("the all-taut system has 2 to 6 cables, not {m}"),
    }
}

fn evaluate_m<const M: usize, const N: usize>(
    frame: &Frame,
    taut: &[usize],
    z: &DVector<f64>,
    rho: &[f64],
    rate: &[f64],
) -> (DVector<f64>, DMatrix<f64>, DVector<f64>) {
    let zero = Vec3::zeros();
    let p = Params::<M> {
        a: std::array::from_fn(|k| complex3(&frame.a[taut[k]])),
        b: std::array::from_fn(|k| complex3(&frame.b[taut[k]])),
        load: complex3(&frame.load),
        r: std::array::from_fn(|k| C::from(rho[taut[k]] * rho[taut[k]])),
        arm: zero,
    };
    let dp = Params::<M> {
        a: [zero; M],
        b: [zero; M],
        load: zero,
        r: std::array::from_fn(|k| C::from(2.0 * rho[taut[k]] * rate[taut[k]])),
        arm: zero,
    };
    let zc = SVector::<C, N>::from_fn(|i, _| C::from(z[i]));
    let (f, jac) = model::residual_and_jacobian::<M, N>(&zc, &p);
    let ft = model::parameter_derivative::<M, N>(&zc, &p, &dp);
    (
        DVector::from_fn(N, |i, _| f[i].re),
        DMatrix::from_fn(N, N, |r, c| jac[(r, c)].re),
        DVector::from_fn(N, |i, _| ft[i].re),
    )
}
