//! Solving from scratch by monodromy, and the generation of the stored start systems.
//!
//! A seed pair (parameters, solution) is built by picking the solution first and then
//! parameters that fit it (equations (3.8)-(3.9) are linear in the base anchors, the load
//! and the squared lengths). Loops p0 -> p1 -> p2 -> p0 through random complex parameter
//! points permute the solutions at p0; the end points of the loops fill the solution set.
//! No root count is needed: the search stops when several loops in a row find nothing new.

use crate::model::system::TautCables;
use crate::model::{rotation, skew, Params, Vec3};
use continuation::monodromy::monodromy;
pub use continuation::monodromy::{MonodromyOptions, MonodromyResult};
use continuation::parameter_homotopy::track_through;
use continuation::progress::cancelled;
use nalgebra::{Matrix3, SVector, Vector4};
use num_complex::Complex64 as C;
use rand::{Rng, SeedableRng};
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
    (Params { a, b, load, r }, z)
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

/// Seed every solution component at a fresh random base point and fill it by monodromy.
/// For m = 2 the one-cable components (one lambda = 0) are isolated too and seeded apart.
pub fn solve_generic<const M: usize, const N: usize, const N1: usize>(
    seed: u64,
    opts: &MonodromyOptions,
) -> (Params<M>, MonodromyResult<N>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (base, z0) = seed_pair::<M, N>(&mut rng, None);
    let mut seeds = vec![z0];
    if M == 2 {
        for k in 0..M {
            let (pk, zk) = seed_pair::<M, N>(&mut rng, Some(k));
            if cancelled(opts.progress.as_deref()) {
                break; // the monodromy below reports the cancel
            }
            if let Some(z) =
                track_through::<TautCables<M>, N, N1>(&TautCables, &[&pk, &base], C::from(1.0), zk, &opts.tracker)
            {
                seeds.push(z);
            }
        }
    }
    let result = monodromy::<TautCables<M>, N, N1>(&TautCables, &base, seeds, &mut rng, opts);
    (base, result)
}
