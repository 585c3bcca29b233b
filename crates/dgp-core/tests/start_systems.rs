//! The stored start systems: the known counts, exact solutions, and completeness shown by an
//! independent from-scratch solve at another random parameter point.

use continuation::parameter_homotopy::track_through;
use continuation::tracker::TrackerOptions;
use dgp_core::model::pose::same_solution;
use dgp_core::model::random::random_params;
use dgp_core::model::system::TautCables;
use dgp_core::model::{residual, Params};
use dgp_core::taut::monodromy::{solve_generic, MonodromyOptions};
use dgp_core::taut::start_systems::{embedded_data, EXPECTED_BOUNDARY_SOLUTIONS, EXPECTED_SOLUTIONS};
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

fn check<const M: usize, const N: usize, const N1: usize>(independent_seed: u64) {
    let start = embedded_data(M).unwrap().to_system::<M, N>().unwrap();
    let expected = EXPECTED_SOLUTIONS[M] + EXPECTED_BOUNDARY_SOLUTIONS[M];
    assert_eq!(start.solutions.len(), expected, "m = {M}: stored count");
    for (i, z) in start.solutions.iter().enumerate() {
        let f = residual::<M, N>(z, &start.params);
        assert!(
            f.norm() < 1e-10 * (1.0 + z.norm()),
            "m = {M}: stored solution {i} has residual {}",
            f.norm()
        );
        for w in &start.solutions[..i] {
            assert!(!same_solution(z, w), "m = {M}: stored solution {i} is repeated");
        }
    }
    // An independent solve: monodromy from another random point, stopped by the stall rule
    // (no root count given). Its count must be the stored one, and the stored solutions,
    // tracked to that point, must land exactly on its solutions.
    let opts = MonodromyOptions {
        stall_loops: 6,
        ..Default::default()
    };
    let (other, fresh) = solve_generic::<M, N, N1>(independent_seed, &opts);
    assert_eq!(fresh.solutions.len(), expected, "m = {M}: independent monodromy count");
    // A path can fail (about 0.5% do); then every stored solution is tracked again along
    // another route (new gamma, through a random complex point): the union of the end
    // points must be exactly the independent solution set.
    let tracker = TrackerOptions::default().cautious();
    let mut rng = ChaCha8Rng::seed_from_u64(independent_seed);
    let mut hit = vec![false; expected];
    for route in 0..3 {
        let via = random_params::<M>(&mut rng);
        let chain: Vec<&Params<M>> = if route == 0 {
            vec![&start.params, &other]
        } else {
            vec![&start.params, &via, &other]
        };
        let gamma = C::from_polar(1.0, 1.1 + route as f64);
        let ends: Vec<_> = start
            .solutions
            .par_iter()
            .map(|z| track_through::<TautCables<M>, N, N1>(&TautCables, &chain, gamma, *z, &tracker))
            .collect();
        for end in ends.into_iter().flatten() {
            let j = fresh.solutions.iter().position(|w| same_solution(w, &end));
            hit[j.unwrap_or_else(|| panic!("m = {M}: a stored solution lands outside the independent set"))] = true;
        }
        if hit.iter().all(|&h| h) {
            return;
        }
    }
    panic!(
        "m = {M}: {} independent solutions not reached from the stored ones",
        hit.iter().filter(|h| !**h).count()
    );
}

#[test]
fn two_cables() {
    check::<2, 9, 10>(901);
}

#[test]
fn three_cables() {
    check::<3, 10, 11>(902);
}

#[test]
fn four_cables() {
    check::<4, 11, 12>(903);
}

#[test]
fn five_cables() {
    check::<5, 12, 13>(904);
}

#[test]
fn six_cables() {
    check::<6, 13, 14>(905);
}
