//! Start systems adapted to a family of robots: complete, exact, and giving the same
//! solutions as the generic start on members of the family.

use dgp_core::model::{relative_residual, Params};
use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::start_systems::{EXPECTED_BOUNDARY_SOLUTIONS, EXPECTED_SOLUTIONS};
use dgp_core::taut::{family_starts, solve_group, SolveOptions, TautReport};
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

fn groups() -> Vec<Vec<usize>> {
    vec![
        vec![0, 3],
        vec![0, 2, 4],
        vec![1, 2, 3, 5],
        vec![0, 1, 2, 3, 4],
        vec![0, 1, 2, 3, 4, 5],
    ]
}

fn check_start<const M: usize, const N: usize>(data: &dgp_core::taut::start_systems::StartSystemData) {
    let system = data.to_system::<M, N>().unwrap();
    assert_eq!(
        system.solutions.len(),
        EXPECTED_SOLUTIONS[M] + EXPECTED_BOUNDARY_SOLUTIONS[M]
    );
    let max_im = system.params.to_flat().iter().map(|c| c.im.abs()).fold(0.0, f64::max);
    assert!(max_im > 1e-3, "the start point must be complex");
    for (i, z) in system.solutions.iter().enumerate() {
        let r = relative_residual::<M, N>(z, &system.params);
        assert!(r < 1e-9, "m = {M}: start solution {i} has residual {r:.1e}"); // the end-point acceptance of the tracker
        for w in &system.solutions[..i] {
            assert!((z - w).norm() > 1e-6 * (1.0 + z.norm()), "two start solutions coincide");
        }
    }
    let _: &Params<M> = &system.params;
}

/// Every solution of `a` matches one of `b` (position and rotation, relative 1e-7).
fn same_sets(a: &TautReport, b: &TautReport) -> bool {
    let close = |u: &[C], v: &[C]| u.iter().zip(v).all(|(x, y)| (x - y).norm() <= 1e-7 * (1.0 + x.norm()));
    let key = |s: &dgp_core::taut::TautSolution| {
        let mut k: Vec<C> = s.position.to_vec();
        k.extend(s.rotation.iter().flatten());
        k
    };
    let all = |r: &TautReport| r.solutions.iter().chain(&r.zero_tension).map(key).collect::<Vec<_>>();
    let (ka, kb) = (all(a), all(b));
    ka.len() == kb.len() && ka.iter().all(|u| kb.iter().any(|v| close(u, v)))
}

#[test]
fn family_starts_are_complete_and_give_the_same_solutions() {
    let sampler = HexagonSampler::default();
    let opts = SolveOptions::default();
    let starts = family_starts(&sampler.centre(), &groups(), &opts).unwrap();
    assert_eq!(
        starts.groups.len(),
        groups().len(),
        "every group gets a complete adapted start"
    );
    for g in &starts.groups {
        match g.group.len() {
            2 => check_start::<2, 9>(&g.start),
            3 => check_start::<3, 10>(&g.start),
            4 => check_start::<4, 11>(&g.start),
            5 => check_start::<5, 12>(&g.start),
            _ => check_start::<6, 13>(&g.start),
        }
    }
    let adapted = SolveOptions {
        starts: Some(Arc::new(starts)),
        ..SolveOptions::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..2 {
        let robot = sampler.sample(&mut rng);
        for group in groups() {
            let generic = solve_group(&robot, &group, &opts).unwrap();
            let family = solve_group(&robot, &group, &adapted).unwrap();
            assert!(generic.complete && family.complete, "group {group:?}");
            assert!(
                same_sets(&generic, &family),
                "group {group:?}: the two starts give different solutions"
            );
        }
    }
}
