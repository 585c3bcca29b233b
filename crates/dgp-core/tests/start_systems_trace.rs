//! The stored start systems proven complete by the trace test (`continuation::trace`), with
//! no root count: each stored set gives a linear trace, and the set without one solution
//! does not.

use continuation::trace::trace_test;
use continuation::tracker::TrackerOptions;
use dgp_core::model::system::TautCables;
use dgp_core::taut::monodromy::MonodromyOptions;
use dgp_core::taut::start_systems::embedded_data;
use std::time::Instant;

fn check<const M: usize, const N: usize, const N1: usize, const N2: usize, const N3: usize>(
    seed: u64,
    also_one_short: bool,
) {
    let start = embedded_data(M).unwrap().to_system::<M, N>().unwrap();
    let opts = MonodromyOptions {
        stall_loops: 2,
        tracker: TrackerOptions::default(),
        ..Default::default()
    };
    let clock = Instant::now();
    let complete =
        trace_test::<TautCables<M>, N, N1, N2, N3>(&TautCables, &start.params, &start.solutions, seed, &opts)
            .expect("no path lost");
    eprintln!(
        "m = {M}: {} solutions, cut of {} points, {} loops, {} paths, trace {:.1e}, {} missing, {:.1} s",
        complete.solutions,
        complete.cut,
        complete.monodromy_loops,
        complete.paths_tracked,
        complete.value,
        complete.missing,
        clock.elapsed().as_secs_f64()
    );
    assert!(complete.complete(), "m = {M}: the stored set: {complete:?}");
    if !also_one_short {
        return;
    }
    let mut part = start.solutions.clone();
    part.remove(part.len() / 2);
    let partial = trace_test::<TautCables<M>, N, N1, N2, N3>(&TautCables, &start.params, &part, seed, &opts)
        .expect("no path lost");
    assert!(
        !partial.complete() && partial.missing == 1,
        "m = {M}: one solution short: {partial:?}"
    );
}

#[test]
fn two_cables() {
    check::<2, 9, 10, 10, 11>(31, true);
}

#[test]
fn three_cables() {
    check::<3, 10, 11, 11, 12>(32, false);
}

#[test]
fn the_cut_written_out_is_its_generic_formula() {
    use continuation::system::{generic_residual_and_jacobian, System};
    use continuation::trace::Cut;
    use nalgebra::SVector;
    use num_complex::Complex64 as C;
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let cut = Cut::<TautCables<3>, 10, 11>::new(&TautCables, &mut rng).unwrap();
    let mut random = || C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0));
    let (w, patch) = (
        SVector::<C, 12>::from_fn(|_, _| random()),
        SVector::<C, 12>::from_fn(|_, _| random()),
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
    let p = System::<11, 12>::random_point(&cut, &mut rng);
    let (f, jac) = System::<11, 12>::homogeneous_residual_and_jacobian(&cut, &w, &p, &patch);
    let (g, reference) = generic_residual_and_jacobian::<_, 11, 12>(&cut, &w, &p, &patch);
    assert!((f - g).norm() < 1e-12 * g.norm(), "residual {f} against {g}");
    assert!(
        (jac - reference).norm() < 1e-12 * reference.norm(),
        "Jacobian differs by {:e}",
        (jac - reference).norm()
    );
}

#[test]
fn four_cables() {
    check::<4, 11, 12, 12, 13>(34, false);
}

#[test]
fn five_cables() {
    check::<5, 12, 13, 13, 14>(35, false);
}

#[test]
fn six_cables() {
    check::<6, 13, 14, 14, 15>(36, false);
}
