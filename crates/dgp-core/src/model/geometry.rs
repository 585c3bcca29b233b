//! Rotations, quaternions and cross products: the geometry every part of the model shares
//! (the all-taut system, the inverse problems, the motion tracker, the random seeds).
//!
//! Quaternions are (q0, q1, q2, q3) with q0 the scalar part. The complex rotation is the
//! homogeneous quadratic R(q) of the model (it equals the rotation when q.q = 1); the real
//! one is that same formula on real entries, so both give the same numbers. Likewise the
//! quaternion of a rotation matrix (Shepperd's method), complex and real.

use continuation::numbers::Ring;
use nalgebra::{ComplexField, Matrix3, Vector3, Vector4};
use num_complex::Complex64 as C;
use std::ops::Mul;

/// Rotation matrix of a quaternion, homogeneous quadratic (equals the rotation when q.q = 1).
pub fn rotation(q: &Vector4<C>) -> Matrix3<C> {
    let (q0, q1, q2, q3) = (q[0], q[1], q[2], q[3]);
    let two = C::new(2.0, 0.0);
    Matrix3::new(
        q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3,
        two * (q1 * q2 - q0 * q3),
        two * (q1 * q3 + q0 * q2),
        two * (q1 * q2 + q0 * q3),
        q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3,
        two * (q2 * q3 - q0 * q1),
        two * (q1 * q3 - q0 * q2),
        two * (q2 * q3 + q0 * q1),
        q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3,
    )
}

/// Rotation matrix of a real unit quaternion (the complex formula on real entries).
pub fn real_rotation(q: &Vector4<f64>) -> Matrix3<f64> {
    rotation(&q.map(C::from)).map(|c| c.re)
}

/// The unit quaternion of a (possibly complex) rotation matrix, up to sign: Shepperd's
/// method, the branch (the largest of q0^2, ..., q3^2, from the trace and the diagonal)
/// chosen on the real parts and continued analytically. Exact at half-turns (trace -1) and
/// at the identity.
pub fn quaternion(r: &Matrix3<C>) -> Vector4<C> {
    let re = r.map(|c| c.re);
    let t = re.trace();
    if t > re[(0, 0)].max(re[(1, 1)]).max(re[(2, 2)]) {
        let s = (C::from(1.0) + r.trace()).sqrt() * 2.0;
        Vector4::new(
            s / 4.0,
            (r[(2, 1)] - r[(1, 2)]) / s,
            (r[(0, 2)] - r[(2, 0)]) / s,
            (r[(1, 0)] - r[(0, 1)]) / s,
        )
    } else if re[(0, 0)] >= re[(1, 1)] && re[(0, 0)] >= re[(2, 2)] {
        let s = (C::from(1.0) + r[(0, 0)] - r[(1, 1)] - r[(2, 2)]).sqrt() * 2.0;
        Vector4::new(
            (r[(2, 1)] - r[(1, 2)]) / s,
            s / 4.0,
            (r[(0, 1)] + r[(1, 0)]) / s,
            (r[(0, 2)] + r[(2, 0)]) / s,
        )
    } else if re[(1, 1)] >= re[(2, 2)] {
        let s = (C::from(1.0) + r[(1, 1)] - r[(0, 0)] - r[(2, 2)]).sqrt() * 2.0;
        Vector4::new(
            (r[(0, 2)] - r[(2, 0)]) / s,
            (r[(0, 1)] + r[(1, 0)]) / s,
            s / 4.0,
            (r[(1, 2)] + r[(2, 1)]) / s,
        )
    } else {
        let s = (C::from(1.0) + r[(2, 2)] - r[(0, 0)] - r[(1, 1)]).sqrt() * 2.0;
        Vector4::new(
            (r[(1, 0)] - r[(0, 1)]) / s,
            (r[(0, 2)] + r[(2, 0)]) / s,
            (r[(1, 2)] + r[(2, 1)]) / s,
            s / 4.0,
        )
    }
}

/// Unit quaternion of a real rotation matrix (`quaternion` on real entries), sign chosen
/// with q0 >= 0.
pub fn real_quaternion(rot: &Matrix3<f64>) -> Vector4<f64> {
    let q = quaternion(&rot.map(C::from)).map(|c| c.re);
    if q[0] < 0.0 {
        -q
    } else {
        q
    }
}

/// Skew matrix of the cross product: `skew(u) * v = u x v` (real or complex).
pub fn skew<T: ComplexField + Copy>(u: &Vector3<T>) -> Matrix3<T> {
    let z = T::zero();
    Matrix3::new(z, -u[2], u[1], u[2], z, -u[0], -u[1], u[0], z)
}

/// A vector perpendicular to `v` (not normalised), from the coordinate axis least aligned with it.
pub fn any_perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let trial = if v[0].abs() < 0.9 * v.norm() {
        Vector3::x()
    } else {
        Vector3::y()
    };
    v.cross(&trial)
}

/// The four matrices dR/dq_k (R is homogeneous quadratic, so R(q) = sum_k q_k dR/dq_k / 2).
#[inline(always)]
pub(crate) fn rotation_derivatives(q: &Vector4<C>) -> [[[C; 3]; 3]; 4] {
    rotation_derivatives_on([q[0], q[1], q[2], q[3]])
}

/// `rotation_derivatives` on a ring.
#[inline(always)]
pub(crate) fn rotation_derivatives_on<T: Ring>(q: [T; 4]) -> [[[T; 3]; 3]; 4] {
    let two = C::new(2.0, 0.0);
    let (a, b, c, d) = (q[0].scale(two), q[1].scale(two), q[2].scale(two), q[3].scale(two));
    [
        [[a, -d, c], [d, a, -b], [-c, b, a]],
        [[b, c, d], [c, -b, -a], [d, a, -b]],
        [[-c, b, a], [b, c, d], [-a, d, -c]],
        [[-d, -a, b], [a, -d, c], [b, c, d]],
    ]
}

/// The homogeneous quadratic rotation matrix of q (as `rotation`) and q.q, on a ring.
#[inline(always)]
pub(crate) fn rotation_on<T: Ring>(q: [T; 4]) -> ([[T; 3]; 3], T) {
    let (q0, q1, q2, q3) = (q[0], q[1], q[2], q[3]);
    let two = C::new(2.0, 0.0);
    let (q00, q11, q22, q33) = (q0 * q0, q1 * q1, q2 * q2, q3 * q3);
    let (q01, q02, q03, q12, q13, q23) = (q0 * q1, q0 * q2, q0 * q3, q1 * q2, q1 * q3, q2 * q3);
    let rot = [
        [q00 + q11 - q22 - q33, (q12 - q03).scale(two), (q13 + q02).scale(two)],
        [(q12 + q03).scale(two), q00 - q11 + q22 - q33, (q23 - q01).scale(two)],
        [(q13 - q02).scale(two), (q23 + q01).scale(two), q00 - q11 - q22 + q33],
    ];
    (rot, q00 + q11 + q22 + q33)
}

/// u x v for u on the ring of the unknowns and v on that of the parameters.
#[inline(always)]
pub(crate) fn cross_with<T: Ring + Mul<P, Output = T>, P: Copy>(u: &[T; 3], v: &[P; 3]) -> [T; 3] {
    [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ]
}

/// u . v for u on the ring of the unknowns and v on that of the parameters.
#[inline(always)]
pub(crate) fn dot_with<T: Ring + Mul<P, Output = T>, P: Copy>(u: &[T; 3], v: &[P; 3]) -> T {
    u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
}

/// R v for the rotation on the unknowns' ring and v on that of the parameters.
#[inline(always)]
pub(crate) fn rotate_with<T: Ring + Mul<P, Output = T>, P: Copy>(rot: &[[T; 3]; 3], v: &[P; 3]) -> [T; 3] {
    std::array::from_fn(|r| rot[r][0] * v[0] + rot[r][1] * v[1] + rot[r][2] * v[2])
}

/// A radius about R(q) v of R(q') v for every q' with |q'_k - q_k| <= r_k (q given as
/// (q_k, r_k)), in ball arithmetic: zero when v is.
pub fn rotated_radius(q: [(C, f64); 4], v: &super::Vec3) -> f64 {
    use continuation::numbers::ball::Ball;
    if *v == super::Vec3::zeros() {
        return 0.0;
    }
    let (rot, _) = rotation_on(q.map(|(c, r)| Ball::new(c, r)));
    let point = rotation(&Vector4::new(q[0].0, q[1].0, q[2].0, q[3].0)) * v;
    let turned = rotate_with(&rot, &[v[0], v[1], v[2]]);
    // the point's own rounding: a few ulps of |v| |q|^2
    let size = v.iter().map(|c| c.norm()).sum::<f64>() * q.iter().map(|(c, r)| (c.norm() + r).powi(2)).sum::<f64>();
    (0..3)
        .map(|k| turned[k].rad + (turned[k].mid - point[k]).norm() + 16.0 * f64::EPSILON * size)
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    #[test]
    fn the_rotated_radius_holds_every_rotation_of_the_box() {
        let q = [
            (C::new(0.6, 0.1), 1e-3),
            (C::new(-0.5, 0.0), 2e-3),
            (C::new(0.4, -0.2), 1e-3),
            (C::new(0.3, 0.05), 5e-4),
        ];
        let v = super::super::Vec3::new(C::new(1e8, 0.0), C::new(-2.0, 0.5), C::new(3e7, 0.0));
        let radius = rotated_radius(q, &v);
        let centre = rotation(&Vector4::new(q[0].0, q[1].0, q[2].0, q[3].0)) * v;
        let mut widest: f64 = 0.0;
        for k in 0..256 {
            // corners and points on the boundary of the box, each coordinate at its radius
            let turn = |j: usize| C::from_polar(q[j].1, 0.37 * (k * (j + 1)) as f64);
            let moved = Vector4::new(q[0].0 + turn(0), q[1].0 + turn(1), q[2].0 + turn(2), q[3].0 + turn(3));
            let off = rotation(&moved) * v - centre;
            widest = widest.max(off.iter().map(|c| c.norm()).fold(0.0, f64::max));
        }
        assert!(widest <= radius && radius < 10.0 * widest, "{widest:e} {radius:e}");
        assert_eq!(rotated_radius(q, &super::super::Vec3::zeros()), 0.0);
    }

    #[test]
    fn the_quaternion_of_a_rotation_gives_it_back_at_half_turns_and_near_the_identity() {
        let axes = [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            Vector3::new(1.0, 1.0, 0.0),
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::new(-0.3, 0.9, -0.2),
        ];
        let pi = std::f64::consts::PI;
        let mut rotations: Vec<Matrix3<f64>> = Vec::new();
        for axis in &axes {
            let n = axis.normalize();
            // the exact half-turn 2 n n^T - I (trace -1), e.g. diag(-1, 1, -1) about y
            rotations.push(n * n.transpose() * 2.0 - Matrix3::identity());
            for angle in [0.0, 1e-12, 1e-8, 0.5, 2.0, pi - 1e-8, pi] {
                rotations.push(Rotation3::from_axis_angle(&Unit::new_normalize(*axis), angle).into_inner());
            }
        }
        for rot in &rotations {
            let q = real_quaternion(rot);
            assert!(q[0] >= 0.0 && (q.norm() - 1.0).abs() < 1e-14, "{q:?}");
            assert!((real_rotation(&q) - rot).norm() < 1e-14, "{rot:?} -> {q:?}");
        }
    }
}
