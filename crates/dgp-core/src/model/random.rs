//! Random complex robots and equilibria: the base points of monodromy loops, the random
//! parameter points of the engine's systems and the seed pairs (parameters, solution) that
//! the DGP and the inverse problems start from.
//!
//! A seed pair is built by picking the solution first and then parameters that fit it
//! (equations (3.8)-(3.9) are linear in the base anchors, the load and the squared lengths).

use super::geometry::{rotation, skew};
use super::{Params, Vec3};
use nalgebra::{Matrix3, SVector, Vector4};
use num_complex::Complex64 as C;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

pub fn random_complex(rng: &mut ChaCha8Rng, scale: f64) -> C {
    C::new(rng.gen_range(-1.0..1.0) * scale, rng.gen_range(-1.0..1.0) * scale)
}

pub fn random_vec3(rng: &mut ChaCha8Rng, scale: f64) -> Vec3 {
    Vec3::new(
        random_complex(rng, scale),
        random_complex(rng, scale),
        random_complex(rng, scale),
    )
}

/// Random complex parameters of the size of a dimensionless robot.
pub fn random_params<const M: usize>(rng: &mut ChaCha8Rng) -> Params<M> {
    Params {
        a: std::array::from_fn(|_| random_vec3(rng, 0.8)),
        b: std::array::from_fn(|_| random_vec3(rng, 0.3)),
        load: random_vec3(rng, 1.0),
        r: std::array::from_fn(|_| C::from(1.0) + random_complex(rng, 0.5)),
        arm: Vec3::zeros(),
    }
}

/// Random complex parameters with the load applied away from the reference point (a
/// random arm g), for the tests of the formulas' load-moment term.
pub fn random_params_with_arm<const M: usize>(rng: &mut ChaCha8Rng) -> Params<M> {
    let p = random_params::<M>(rng);
    Params {
        arm: random_vec3(rng, 0.5),
        ..p
    }
}

/// A random solution and parameters that fit it. The cables in `slack` get lambda = 0:
/// with m = 2 this seeds the zero-tension (one-cable) solutions.
pub fn seed_pair<const M: usize, const N: usize>(
    rng: &mut ChaCha8Rng,
    slack: Option<usize>,
) -> (Params<M>, SVector<C, N>) {
    assert_eq!(N, M + 7);
    let x = random_vec3(rng, 0.5);
    let q = Vector4::new(
        random_complex(rng, 1.0),
        random_complex(rng, 1.0),
        random_complex(rng, 1.0),
        random_complex(rng, 1.0),
    );
    let q = q / q.dot(&q).sqrt();
    let lambda: [C; M] = std::array::from_fn(|i| {
        if Some(i) == slack {
            C::from(0.0)
        } else {
            C::from(1.0) + random_complex(rng, 0.5)
        }
    });
    let b: [Vec3; M] = std::array::from_fn(|_| random_vec3(rng, 0.3));
    let mut a: [Vec3; M] = std::array::from_fn(|_| random_vec3(rng, 0.8));
    let rot = rotation(&q);
    let arm: [Vec3; M] = std::array::from_fn(|i| rot * b[i]);

    let taut: Vec<usize> = (0..M).filter(|&i| Some(i) != slack).collect();
    if taut.len() == 1 {
        let j = taut[0];
        a[j] = x + arm[j] * (C::from(2.5) + random_complex(rng, 0.5));
    } else {
        balance_moment(&x, &arm, &lambda, &mut a, &taut);
    }
    let d: [Vec3; M] = std::array::from_fn(|i| a[i] - x - arm[i]);
    let load = -(0..M).map(|i| d[i] * lambda[i]).sum::<Vec3>();
    let r = std::array::from_fn(|i| d[i].dot(&d[i]));
    let mut z = SVector::<C, N>::zeros();
    z.fixed_rows_mut::<3>(0).copy_from(&x);
    z.fixed_rows_mut::<4>(3).copy_from(&q);
    for i in 0..M {
        z[7 + i] = lambda[i];
    }
    (
        Params {
            a,
            b,
            load,
            r,
            arm: Vec3::zeros(),
        },
        z,
    )
}

/// Move the base anchors `a_i` (i in `taut`) by the smallest amount that balances the
/// moment about G, sum lambda_i p_i x (a_i - x) = 0 with p_i = R b_i (linear in the a_i):
/// delta = -A^H (A A^H)^-1 moment, A = [lambda_i skew(p_i)].
pub fn balance_moment(x: &Vec3, arm: &[Vec3], lambda: &[C], a: &mut [Vec3], taut: &[usize]) {
    let moment: Vec3 = taut.iter().map(|&i| arm[i].cross(&(a[i] - x)) * lambda[i]).sum();
    let blocks: Vec<Matrix3<C>> = taut.iter().map(|&i| skew(&arm[i]) * lambda[i]).collect();
    let gram: Matrix3<C> = blocks.iter().map(|blk| blk * blk.adjoint()).sum();
    let y = continuation::linalg::solve(gram, &moment).expect("generic seed has an invertible Gram matrix");
    for (blk, &i) in blocks.iter().zip(taut) {
        a[i] -= blk.adjoint() * y;
    }
}
