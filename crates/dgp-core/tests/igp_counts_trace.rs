//! The established counts of the inverse problem's families (`igp` module table) checked by
//! the trace test (`continuation::trace`), which needs no root count: the generic set that
//! monodromy finds gives a linear trace, so it is every solution of its families, and its
//! size is the count that `IgpReport::proven_complete` relies on.

use continuation::monodromy::{monodromy, MonodromyOptions};
use continuation::trace::{trace_test, TraceTest};
use continuation::tracker::TrackerOptions;
use dgp_core::igp::families::{FixedOrientation, FreeOrientation, Seeded};
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The family's generic set by monodromy at a random point, as `igp` computes it.
fn generic_set<F, const N: usize, const N1: usize>(family: &F, seed: u64) -> (F::Params, Vec<SVector<C, N>>)
where
    F: Seeded<N, N1>,
{
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (base, z0) = family.seed(&mut rng);
    let opts = MonodromyOptions {
        stall_loops: 10,
        max_loops: 400,
        target: None,
        tracker: TrackerOptions::default().cautious(),
        progress: None,
    };
    let found = monodromy::<F, N, N1>(family, &base, vec![z0], &mut rng, &opts);
    (base, found.solutions)
}

fn trace<F, const N: usize, const N1: usize, const N2: usize, const N3: usize>(
    family: &F,
    base: &F::Params,
    solutions: &[SVector<C, N>],
    seed: u64,
) -> TraceTest
where
    F: Seeded<N, N1>,
{
    let opts = MonodromyOptions {
        stall_loops: 2,
        tracker: TrackerOptions::default(),
        ..Default::default()
    };
    trace_test::<F, N, N1, N2, N3>(family, base, solutions, seed, &opts).expect("no path lost")
}

/// The size of the generic set, proven complete by the trace test.
fn traced_count<F, const N: usize, const N1: usize, const N2: usize, const N3: usize>(family: &F, seed: u64) -> usize
where
    F: Seeded<N, N1>,
{
    let (base, solutions) = generic_set::<F, N, N1>(family, seed);
    let test = trace::<F, N, N1, N2, N3>(family, &base, &solutions, seed);
    assert!(
        test.complete(),
        "the generic set of {} is not complete: {test:?}",
        solutions.len()
    );
    solutions.len()
}

#[test]
fn three_cables_with_g_assigned_have_24_solutions() {
    let family = FreeOrientation::<3> { at_g: [true; 3] };
    assert_eq!(traced_count::<_, 10, 11, 11, 12>(&family, 41), 24);
    // and the test sees a set one short
    let (base, mut solutions) = generic_set::<_, 10, 11>(&family, 41);
    solutions.remove(solutions.len() / 2);
    let short = trace::<_, 10, 11, 11, 12>(&family, &base, &solutions, 41);
    assert!(!short.complete() && short.missing == 1, "one solution short: {short:?}");
}

#[test]
fn four_cables_with_g_and_a_fifth_point_on_a_plane_have_32_solutions() {
    let family = FreeOrientation::<4> {
        at_g: [true, true, true, false],
    };
    assert_eq!(traced_count::<_, 11, 12, 12, 13>(&family, 42), 32);
}

#[test]
fn five_cables_with_the_orientation_and_g_on_a_line_have_3_solutions() {
    assert_eq!(traced_count::<_, 8, 9, 9, 10>(&FixedOrientation::<5>, 43), 3);
}

#[test]
fn four_cables_with_the_orientation_and_g_on_a_plane_have_5_solutions() {
    assert_eq!(traced_count::<_, 7, 8, 8, 9>(&FixedOrientation::<4>, 44), 5);
}
