//! Steps per path of the parameter homotopy from the stored start systems to random
//! section-5.2 robots: the figure that the tracker's speed depends on.
//! Run: cargo run --release -p dgp-core --example path_statistics [robots]
//! With FAMILY set, the paths start from the start system adapted to the sampler's centre
//! robot (`taut::family_starts`) instead of the stored generic one; TARGET, MAXERR, MAXSTEP
//! and INITIAL override the tracker's options, and RK4 selects the Runge-Kutta predictor;
//! LONG=n lists the paths of more than n steps.

use continuation::parameter_homotopy::ParameterHomotopy;
use continuation::tracker::{track, track_pade, PathStatus, TrackerOptions};
use dgp_core::model::system::TautCables;
use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::start_systems::embedded_data;
use dgp_core::taut::{family_starts, SolveOptions};
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

fn statistics<const M: usize, const N: usize, const N1: usize>(robots: u64) {
    let group: Vec<usize> = (0..M).collect();
    let data = if std::env::var("FAMILY").is_ok() {
        let centre = HexagonSampler::default().centre();
        let starts = family_starts(&centre, std::slice::from_ref(&group), &SolveOptions::default()).unwrap();
        starts.groups[0].start.clone()
    } else {
        embedded_data(M).unwrap().clone()
    };
    let start = data.to_system::<M, N>().unwrap();
    let env = |name: &str, default: f64| std::env::var(name).map_or(default, |v| v.parse().unwrap());
    let defaults = TrackerOptions::default();
    let opts = TrackerOptions {
        target_predictor_error: env("TARGET", defaults.target_predictor_error),
        max_predictor_error: env("MAXERR", defaults.max_predictor_error),
        max_step: env("MAXSTEP", defaults.max_step),
        initial_step: env("INITIAL", defaults.initial_step),
        ..defaults
    };
    let (mut paths, mut accepted, mut rejected, mut failed) = (0usize, 0usize, 0usize, 0usize);
    let mut most = 0usize;
    let long = env("LONG", f64::INFINITY) as usize;
    let clock = Instant::now();
    for seed in 0..robots {
        let robot = HexagonSampler::default().sample(&mut ChaCha8Rng::seed_from_u64(seed));
        let target = robot.scaled_params::<M>(&group);
        for (i, z0) in start.solutions.iter().enumerate() {
            let (h, w0) = ParameterHomotopy::<TautCables<M>, N, N1>::through(
                &TautCables,
                &start.params,
                &target,
                C::from_polar(1.0, 0.7),
                z0,
            );
            let res = if std::env::var("RK4").is_ok() {
                track(&h, w0, &opts)
            } else {
                track_pade(&h, w0, &opts)
            };
            paths += 1;
            accepted += res.accepted_steps;
            rejected += res.rejected_steps;
            most = most.max(res.accepted_steps + res.rejected_steps);
            if res.accepted_steps + res.rejected_steps > long {
                let at_infinity = res.z[N].norm() / res.z.norm();
                println!("  m={M} robot {seed} path {i}: {} accepted + {} rejected, {:?}, extended {}, |s|/|w| {at_infinity:.1e}", res.accepted_steps, res.rejected_steps, res.status, res.extended);
            }
            failed += usize::from(res.status != PathStatus::Success);
        }
    }
    let seconds = clock.elapsed().as_secs_f64();
    println!(
        "m={M}: {paths} paths, {:.1} accepted + {:.1} rejected steps per path (most {most}), {failed} failed, {:.0} us per path",
        accepted as f64 / paths as f64,
        rejected as f64 / paths as f64,
        1e6 * seconds / paths as f64
    );
}

fn main() {
    let robots = std::env::args()
        .nth(1)
        .map_or(3, |s| s.parse().expect("number of robots"));
    statistics::<2, 9, 10>(robots);
    statistics::<3, 10, 11>(robots);
    statistics::<4, 11, 12>(robots);
    statistics::<5, 12, 13>(robots);
    statistics::<6, 13, 14>(robots);
}
