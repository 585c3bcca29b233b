//! Completeness over random robots drawn as in thesis section 5.2 (cable subsets of random
//! 6-cable robots), on the default setting. A short result must always say so.
//!
//! Measured on these seeds: 200 of 200 complete and proven complete (every solution
//! certified) for every m (1000 of 1000); 99.5% of each is asserted here. The hardest
//! robots have pairs of huge solutions (|G| ~ 1e3-1e4 times the robot's size), which need
//! the corrector's extended-precision residuals (tests/extended_precision.rs). Residuals are held to 1e-10 wherever the solution is not
//! ill-conditioned (condition number below 1e10 in the dimensionless frame).

use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::{solve_group, SolveOptions};
use rand::{seq::index::sample, SeedableRng};
use rand_chacha::ChaCha8Rng;

const ROBOTS_PER_M: usize = 200;
const MIN_COMPLETE_FRACTION: f64 = 0.995;
/// Condition number (dimensionless frame) above which a solution counts as near-singular.
const ILL_CONDITIONED: f64 = 1e10;

fn run(m: usize) {
    let sampler = HexagonSampler::default();
    let opts = SolveOptions::default();
    let mut rng = ChaCha8Rng::seed_from_u64(5200 + m as u64);
    let (mut complete, mut proven) = (0, 0);
    for _ in 0..ROBOTS_PER_M {
        let robot = sampler.sample(&mut rng);
        let mut group = sample(&mut rng, 6, m).into_vec();
        group.sort_unstable();
        let report = solve_group(&robot, &group, &opts).expect("sampled robots are valid");
        assert!(report.found <= report.expected && report.found_zero_tension <= report.expected_zero_tension);
        assert_eq!(
            report.complete,
            report.found == report.expected && report.found_zero_tension == report.expected_zero_tension
        );
        for s in report.solutions.iter().chain(&report.zero_tension) {
            let bound = if s.condition < ILL_CONDITIONED { 1e-10 } else { 1e-8 };
            assert!(
                s.residual < bound,
                "m = {m}: residual {} at condition {:.1e}",
                s.residual,
                s.condition
            );
        }
        assert!(
            !report.proven_complete || report.complete,
            "m = {m}: proven but not complete"
        );
        complete += report.complete as usize;
        proven += report.proven_complete as usize;
    }
    println!("m = {m}: {complete} of {ROBOTS_PER_M} random robots complete, {proven} proven complete");
    assert!(
        complete as f64 >= MIN_COMPLETE_FRACTION * ROBOTS_PER_M as f64,
        "m = {m}: only {complete} of {ROBOTS_PER_M} complete"
    );
    assert!(
        proven as f64 >= MIN_COMPLETE_FRACTION * ROBOTS_PER_M as f64,
        "m = {m}: only {proven} of {ROBOTS_PER_M} proven complete"
    );
}

#[test]
fn two_cables() {
    run(2);
}

#[test]
fn three_cables() {
    run(3);
}

#[test]
fn four_cables() {
    run(4);
}

#[test]
fn five_cables() {
    run(5);
}

#[test]
fn six_cables() {
    run(6);
}
