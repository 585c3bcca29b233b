//! Solving from scratch by monodromy, and the generation of the stored start systems.
//!
//! A seed pair (parameters, solution; `model::random::seed_pair`) is the base point p0.
//! Loops p0 -> p1 -> p2 -> p0 through random complex parameter points permute the solutions
//! at p0; the end points of the loops fill the solution set.
//! No root count is needed: the search stops when several loops in a row find nothing new.

use crate::model::random::seed_pair;
use crate::model::system::TautCables;
use crate::model::Params;
use continuation::monodromy::monodromy;
pub use continuation::monodromy::{MonodromyOptions, MonodromyResult};
use continuation::parameter_homotopy::track_through;
use continuation::progress::cancelled;
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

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
