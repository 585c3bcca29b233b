//! Watching and stopping a solve from another thread (`SolveOptions::progress`): a handle
//! changes no result, counts every path, and a cancel makes a long group return within about
//! one path's time, reported cancelled and incomplete.

mod common;

use continuation::progress::Progress;
use continuation::tracker::TrackerOptions;
use dgp_core::igp::{solve_igp, Assignment, Geometry, PointOnPlane};
use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::{solve_group, Method, SolveOptions, TautReport};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn fingerprint(r: &TautReport) -> Vec<u64> {
    r.solutions
        .iter()
        .chain(&r.zero_tension)
        .flat_map(|s| {
            s.position
                .iter()
                .chain(&s.quaternion)
                .chain(&s.tensions)
                .flat_map(|c| [c.re.to_bits(), c.im.to_bits()])
        })
        .collect()
}

fn with_handle(progress: &Arc<Progress>) -> SolveOptions {
    SolveOptions {
        progress: Some(progress.clone()),
        ..SolveOptions::default()
    }
}

#[test]
fn a_handle_changes_nothing_and_counts_every_path() {
    let robot = HexagonSampler::default().sample(&mut ChaCha8Rng::seed_from_u64(3));
    for group in [vec![0, 2], vec![1, 3, 5]] {
        let plain = solve_group(&robot, &group, &SolveOptions::default()).unwrap();
        let progress = Arc::new(Progress::new());
        let watched = solve_group(&robot, &group, &with_handle(&progress)).unwrap();
        assert!(plain.complete && watched.complete && !watched.cancelled);
        assert_eq!(fingerprint(&plain), fingerprint(&watched), "group {group:?}");
        assert_eq!(
            (watched.paths_tracked, watched.rounds),
            (plain.paths_tracked, plain.rounds)
        );
        // every path the parameter homotopy tracked, planned and done
        assert_eq!(
            (progress.done(), progress.total()),
            (plain.paths_tracked, plain.paths_tracked)
        );
    }
}

#[test]
fn a_solve_cancelled_before_it_starts_tracks_nothing_and_claims_nothing() {
    let robot = HexagonSampler::default().sample(&mut ChaCha8Rng::seed_from_u64(3));
    for method in [Method::ParameterThenGeneral, Method::General] {
        let progress = Arc::new(Progress::new());
        progress.cancel();
        let started = Instant::now();
        let r = solve_group(
            &robot,
            &[0, 1, 2],
            &SolveOptions {
                method,
                ..with_handle(&progress)
            },
        )
        .unwrap();
        assert!(
            started.elapsed() < Duration::from_secs(2),
            "{method:?}: {:?}",
            started.elapsed()
        );
        assert!(r.cancelled && !r.complete && !r.proven_complete, "{method:?}");
        assert_eq!(r.found + r.found_zero_tension, 0);
        assert_eq!(r.verdict, "INCOMPLETE (0/156, cancelled)");
    }
}

/// Options whose paths are long: steps of at most 1e-5 make each path 100,000 steps,
/// about a second of work, whatever the robot.
fn with_long_paths(progress: &Arc<Progress>) -> SolveOptions {
    let options = with_handle(progress);
    SolveOptions {
        tracker: TrackerOptions {
            max_step: 1e-5,
            initial_step: 1e-6,
            max_steps: 10_000_000,
            ..options.tracker
        },
        ..options
    }
}

#[test]
fn a_cancel_stops_a_long_group_within_a_path() {
    let robot = common::robot(&common::tables()["table_5_2"]);
    let progress = Arc::new(Progress::new());
    let watcher = {
        let progress = progress.clone();
        std::thread::spawn(move || {
            // wait until the solve is under way, then cancel it
            let started = Instant::now();
            while progress.done() < 2 && started.elapsed() < Duration::from_secs(60) {
                std::thread::sleep(Duration::from_millis(20));
            }
            progress.cancel();
            Instant::now()
        })
    };
    let r = solve_group(&robot, &[0, 1], &with_long_paths(&progress)).unwrap();
    let returned = Instant::now();
    let cancelled_at = watcher.join().unwrap();
    let late = returned.saturating_duration_since(cancelled_at);
    assert!(late < Duration::from_secs(5), "returned {late:?} after the cancel");
    assert!(
        r.cancelled && !r.complete && !r.proven_complete && r.verdict.contains("cancelled"),
        "{}",
        r.verdict
    );
    assert!(progress.done() >= 2 && progress.done() <= progress.total());
    assert!(r.found + r.found_zero_tension < 24);
}

#[test]
fn a_cancelled_inverse_problem_is_incomplete_and_leaves_no_partial_generic_set() {
    let t = common::tables();
    let robot = common::robot(&t["table_5_3"]);
    let geometry = Geometry {
        a: robot.a[..3].to_vec(),
        b: robot.b[..3].to_vec(),
        g: robot.g,
        load: robot.load,
    };
    let planes: Vec<PointOnPlane> = (0..3)
        .map(|k| {
            let mut normal = [0.0; 3];
            normal[k] = 1.0;
            PointOnPlane {
                point: [0.0; 3],
                normal,
                offset: [0.5, -0.3, -6.0][k],
            }
        })
        .collect();
    let assignment = Assignment::Spatial { rotation: None, planes };
    // a seed of its own: the generic set is not in the process's cache yet
    let progress = Arc::new(Progress::new());
    progress.cancel();
    let opts = SolveOptions {
        seed: 4242,
        ..with_handle(&progress)
    };
    let cancelled = solve_igp(&geometry, &assignment, &opts).unwrap();
    assert!(
        cancelled.cancelled && !cancelled.complete && cancelled.found < 24,
        "{cancelled:?}"
    );
    let full = solve_igp(
        &geometry,
        &assignment,
        &SolveOptions {
            seed: 4242,
            ..SolveOptions::default()
        },
    )
    .unwrap();
    assert!(
        !full.cancelled && full.complete && full.found == 24 && full.generic == Some(24),
        "{full:?}"
    );
}
