//! Where a platform falls after a fold: a local minimum of the potential energy
//! U = -F.x_G under the unilateral cable constraints g_i = |A_i - B_i|^2 - rho_i^2 <= 0, by
//! the augmented Lagrangian method (multipliers nu_i >= 0, penalty mu):
//!   L(y) = U + sum_i (max(0, nu_i + mu g_i)^2 - nu_i^2) / (2 mu),
//! each inner minimisation by Newton's method with Levenberg-Marquardt damping on the exact
//! Hessian of L, in the displacement y = (u, phi) of stability.rs (G moves by u, the platform
//! turns by exp(skew(phi))), re-centred at every iterate. At a solution the multipliers are
//! nu_i = lambda_i / 2 (the force balance -F + sum nu_i grad g_i = 0 with grad g_i = -2 d_i).
//! All in the dimensionless frame (unit load, lengths of order 1).

use super::system::Frame;
use crate::model::geometry::skew;
use nalgebra::{Matrix3, Matrix6, Rotation3, SymmetricEigen, Vector3, Vector6};

/// The end of a descent.
#[derive(Clone, Debug)]
pub struct Descent {
    pub x: Vector3<f64>,
    pub rotation: Matrix3<f64>,
    /// Multipliers nu_i of all n cables (lambda_i = 2 nu_i).
    pub multipliers: Vec<f64>,
    /// Largest constraint violation max(g_i, 0) at the end.
    pub violation: f64,
    /// Norm of the gradient of the Lagrangian at the end.
    pub stationarity: f64,
}

struct Terms {
    value: f64,
    gradient: Vector6<f64>,
    hessian: Matrix6<f64>,
}

/// L, its gradient and Hessian at (x, R) in the chart y = 0.
fn terms(frame: &Frame, rho: &[f64], x: &Vector3<f64>, rot: &Matrix3<f64>, nu: &[f64], mu: f64) -> Terms {
    let load = frame.load;
    let mut value = -load.dot(x);
    let mut gradient = Vector6::zeros();
    gradient.fixed_rows_mut::<3>(0).copy_from(&(-load));
    let mut hessian = Matrix6::zeros();
    for i in 0..frame.cables() {
        let r = rot * frame.b[i];
        let e = frame.a[i] - x;
        let d = e - r;
        let g = d.norm_squared() - rho[i] * rho[i];
        let w = (nu[i] + mu * g).max(0.0);
        value += (w * w - nu[i] * nu[i]) / (2.0 * mu);
        if w == 0.0 {
            continue;
        }
        let rd = r.cross(&d);
        let grad = Vector6::new(
            -2.0 * d[0],
            -2.0 * d[1],
            -2.0 * d[2],
            -2.0 * rd[0],
            -2.0 * rd[1],
            -2.0 * rd[2],
        );
        gradient += grad * w;
        // second variation of g (twice the block of stability.rs), plus the penalty's
        // Gauss-Newton term mu grad grad^T
        let mut block = Matrix6::zeros();
        block.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
        block.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&r)));
        block.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&r));
        let rr = Matrix3::identity() * r.dot(&e) - (e * r.transpose() + r * e.transpose()) * 0.5;
        block.fixed_view_mut::<3, 3>(3, 3).copy_from(&rr);
        hessian += block * (2.0 * w) + grad * grad.transpose() * mu;
    }
    Terms {
        value,
        gradient,
        hessian,
    }
}

fn moved(x: &Vector3<f64>, rot: &Matrix3<f64>, y: &Vector6<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    let phi = Vector3::new(y[3], y[4], y[5]);
    (
        x + Vector3::new(y[0], y[1], y[2]),
        Rotation3::new(phi).into_inner() * rot,
    )
}

/// Minimise L for fixed multipliers, from (x, R): Newton steps damped until the Hessian is
/// positive definite, and steps along a direction of negative curvature where it is not,
/// so that the descent does not stop at a saddle (a fold's neighbourhood is nearly one).
fn inner(
    frame: &Frame,
    rho: &[f64],
    mut x: Vector3<f64>,
    mut rot: Matrix3<f64>,
    nu: &[f64],
    mu: f64,
) -> (Vector3<f64>, Matrix3<f64>) {
    let mut damping = 1e-6;
    for _ in 0..2000 {
        let t = terms(frame, rho, &x, &rot, nu, mu);
        let scale = t.hessian.diagonal().amax().max(1.0);
        let eig = SymmetricEigen::new(t.hessian);
        let (k, lowest) = eig
            .eigenvalues
            .iter()
            .copied()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("6 eigenvalues");
        let curved = lowest < -1e-10 * scale;
        if t.gradient.norm() <= GRADIENT_TOLERANCE && !curved {
            break;
        }
        let mut candidates: Vec<Vector6<f64>> = Vec::new();
        if curved {
            let v: Vector6<f64> = eig.eigenvectors.column(k).into_owned();
            candidates.push(if v.dot(&t.gradient) > 0.0 {
                -v * MAX_STEP
            } else {
                v * MAX_STEP
            });
        }
        let mut best: Option<(f64, Vector3<f64>, Matrix3<f64>)> = None;
        for _ in 0..60 {
            let system = t.hessian + Matrix6::identity() * (damping * scale);
            if let Some(c) = system.cholesky() {
                let step = c.solve(&(-t.gradient));
                candidates.push(if step.norm() > MAX_STEP {
                    step * (MAX_STEP / step.norm())
                } else {
                    step
                });
                break;
            }
            damping *= 10.0;
        }
        // each candidate shortened until L decreases; the lowest value wins
        for step in candidates {
            let mut step = step;
            for _ in 0..50 {
                let (x1, r1) = moved(&x, &rot, &step);
                let value = terms(frame, rho, &x1, &r1, nu, mu).value;
                if value < t.value {
                    if best.as_ref().is_none_or(|b| value < b.0) {
                        best = Some((value, x1, r1));
                    }
                    break;
                }
                step *= 0.5;
            }
        }
        match best {
            Some((_, x1, r1)) => {
                x = x1;
                rot = r1;
                damping = (damping * 0.3).max(1e-12);
            }
            None if damping < 1e12 => damping *= 100.0,
            None => break,
        }
    }
    (x, rot)
}

/// Inner minimisations end at this gradient norm (dimensionless forces).
const GRADIENT_TOLERANCE: f64 = 1e-10;
/// Longest step of the descent (a fiftieth of a cable length, about a degree): short steps
/// follow the path of steepest descent, so that the descent stays in the basin it falls into.
const MAX_STEP: f64 = 0.02;
/// Largest penalty: beyond it the penalty's rounding would hide the gradient.
const MAX_PENALTY: f64 = 1e6;

/// The descent from (x0, R0) with the dimensionless lengths rho.
pub fn descend(frame: &Frame, rho: &[f64], x0: Vector3<f64>, r0: Matrix3<f64>) -> Descent {
    let n = frame.cables();
    let (mut x, mut rot) = (x0, r0);
    let mut nu = vec![0.0; n];
    let mut mu = 10.0;
    let mut last_violation = f64::INFINITY;
    let constraint = |x: &Vector3<f64>, rot: &Matrix3<f64>, i: usize| {
        (frame.a[i] - x - rot * frame.b[i]).norm_squared() - rho[i] * rho[i]
    };
    for _ in 0..60 {
        (x, rot) = inner(frame, rho, x, rot, &nu, mu);
        let violation = (0..n).map(|i| constraint(&x, &rot, i).max(0.0)).fold(0.0, f64::max);
        for i in 0..n {
            nu[i] = (nu[i] + mu * constraint(&x, &rot, i)).max(0.0);
        }
        let stationarity = terms(frame, rho, &x, &rot, &nu, mu).gradient.norm();
        if violation <= 1e-13 && stationarity <= 10.0 * GRADIENT_TOLERANCE {
            break;
        }
        if violation > 0.25 * last_violation {
            mu = (mu * 10.0).min(MAX_PENALTY);
        }
        last_violation = violation;
    }
    let violation = (0..n).map(|i| constraint(&x, &rot, i).max(0.0)).fold(0.0, f64::max);
    // the Lagrangian's gradient with the final multipliers on the active cables
    let mut gradient = Vector6::zeros();
    gradient.fixed_rows_mut::<3>(0).copy_from(&(-frame.load));
    for i in 0..n {
        let r = rot * frame.b[i];
        let d = frame.a[i] - x - r;
        let rd = r.cross(&d);
        gradient += Vector6::new(
            -2.0 * d[0],
            -2.0 * d[1],
            -2.0 * d[2],
            -2.0 * rd[0],
            -2.0 * rd[1],
            -2.0 * rd[2],
        ) * nu[i];
    }
    Descent {
        x,
        rotation: rot,
        multipliers: nu,
        violation,
        stationarity: gradient.norm(),
    }
}
