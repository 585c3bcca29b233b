//! The motion tracker against closed forms and independent solves.

use dgp_core::equilibria::{solve_equilibria, Flag};
use dgp_core::motion::{track, EventKind, TrackOptions, Trajectory};
use dgp_core::taut::SolveOptions;
use dgp_core::Robot;

/// A bar hanging from two cables in the vertical plane y = 0 (z along the load), its load
/// point G below the anchors' line; cable 1 lengthens, cable 2 keeps its length.
fn bar(b: f64, c: f64, rho2: f64) -> Robot {
    Robot {
        a: vec![[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]],
        b: vec![[-b, 0.0, -c], [b, 0.0, -c]],
        g: [0.0; 3],
        load: [0.0, 0.0, 10.0],
        lengths: vec![rho2, rho2],
    }
}

fn linear(k: usize, from: &[f64], to: &[f64]) -> Trajectory {
    let t: Vec<f64> = (0..k).map(|i| i as f64 / (k - 1) as f64).collect();
    let lengths = t
        .iter()
        .map(|&s| from.iter().zip(to).map(|(a, b)| a + (b - a) * s).collect())
        .collect();
    Trajectory { t, lengths }
}

/// Cable 1 goes slack when the bar hangs from cable 2 alone: B2 = A2 + rho2 e_z, G below it
/// on the vertical, B1 = B2 + R (b1 - b2) with R the turn in the plane that brings b2 onto
/// -e_z. Then rho1 = |A1 - B1|, and with rho1 linear in t the time is closed form.
#[test]
fn slack_time_matches_the_closed_form() {
    let (b, c, rho2) = (0.2, 0.3, 1.2);
    let (from, to) = (1.2, 3.0);
    let robot = bar(b, c, rho2);
    let traj = linear(11, &[from, rho2], &[to, rho2]);
    let out = track(&robot, &traj, &TrackOptions::default()).unwrap();
    // closed form, in the (x, z) plane
    let l2 = (b * b + c * c).sqrt();
    let (ux, uz) = (b / l2, -c / l2); // b2 / |b2|
    let (wx, wz) = (-2.0 * b, 0.0); // b1 - b2
                                    // R w = (u.w) (0, -1) + (u_perp.w) (1, 0), u_perp = (-uz, ux)
    let (rx, rz) = (-uz * wx + ux * wz, -(ux * wx + uz * wz));
    let b1 = (1.0 + rx, rho2 + rz);
    let rho1 = ((b1.0 + 1.0).powi(2) + b1.1.powi(2)).sqrt();
    let expected = (rho1 - from) / (to - from);
    let slack: Vec<_> = out.events.iter().filter(|e| e.kind == EventKind::Slack).collect();
    assert_eq!(slack.len(), 1, "{:?}", out.events);
    assert_eq!(slack[0].cable, Some(0));
    assert!(
        (slack[0].t - expected).abs() < 1e-10,
        "slack at {} instead of {expected}",
        slack[0].t
    );
    // after it, G hangs on the vertical of A2, |b2| below B2
    let last = out.rows.last().unwrap();
    assert!(
        (last.position[0] - 1.0).abs() < 1e-10 && (last.position[2] - (rho2 + l2)).abs() < 1e-10,
        "{:?}",
        last.position
    );
    assert_eq!(last.taut, vec![1]);
    assert!((last.tensions[1] - 10.0).abs() < 1e-9);
    // every sample and the event have a row, in time order
    assert_eq!(out.rows.iter().filter(|r| r.sample.is_some()).count(), 11);
    assert!(out.rows.windows(2).all(|w| w[0].t <= w[1].t));
}

/// Shortening cable 1 again from the one-cable pose: it becomes taut at the same length.
#[test]
fn taut_time_matches_the_closed_form() {
    let (b, c, rho2) = (0.2, 0.3, 1.2);
    let robot = bar(b, c, rho2);
    let forward = track(&robot, &linear(5, &[1.2, rho2], &[3.0, rho2]), &TrackOptions::default()).unwrap();
    let t_slack = forward.events.iter().find(|e| e.kind == EventKind::Slack).unwrap().t;
    let rho1 = 1.2 + 1.8 * t_slack;
    let back = track(&robot, &linear(7, &[3.0, rho2], &[1.2, rho2]), &TrackOptions::default()).unwrap();
    let taut: Vec<_> = back.events.iter().filter(|e| e.kind == EventKind::Taut).collect();
    assert_eq!(taut.len(), 1, "{:?}", back.events);
    let expected = (3.0 - rho1) / 1.8;
    assert!(
        (taut[0].t - expected).abs() < 1e-10,
        "taut at {} instead of {expected}",
        taut[0].t
    );
    // and the path comes back to the symmetric start
    let last = back.rows.last().unwrap();
    assert!(last.position[0].abs() < 1e-10, "{:?}", last.position);
}

/// At sampled lengths the tracked pose is a feasible equilibrium of a full solve.
#[test]
fn tracked_poses_are_feasible_equilibria_of_full_solves() {
    let robot = Robot {
        a: vec![
            [10.830397, -0.462135, -0.418191],
            [3.074004, 10.213429, 1.739355],
            [-8.791518, -1.292838, 0.296207],
            [4.717787, -7.11354, -0.448884],
        ],
        b: vec![
            [3.760649, 0.23291, 1.99382],
            [1.637005, 2.64474, 1.452987],
            [-3.496261, -0.119685, 1.373177],
            [1.313785, -3.240876, 1.114063],
        ],
        g: [0.0; 3],
        load: [0.0, 0.0, 10.0],
        lengths: vec![14.900603, 15.459668, 11.310118, 13.058653],
    };
    let to = [16.0, 14.5, 12.0, 13.5];
    let traj = linear(9, &robot.lengths, &to);
    let out = track(&robot, &traj, &TrackOptions::default()).unwrap();
    assert!(out.complete);
    for row in out.rows.iter().filter(|r| r.sample.is_some_and(|s| s % 4 == 0)) {
        let k = row.sample.unwrap();
        let at = Robot {
            lengths: traj.lengths[k].clone(),
            ..robot.clone()
        };
        let solve = solve_equilibria(&at, None, &SolveOptions::default()).unwrap();
        let best = solve
            .iter()
            .filter(|g| g.group == row.taut)
            .flat_map(|g| g.real.iter().filter(|e| e.flag == Flag::Feasible))
            .map(|e| {
                (0..3)
                    .map(|i| (e.position[i] - row.position[i]).abs())
                    .fold(0.0, f64::max)
            })
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-8 * 15.0,
            "sample {k}: nearest feasible equilibrium of group {:?} at {best}",
            row.taut
        );
    }
}

/// Same output with one thread and with two.
#[test]
fn deterministic_whatever_the_threads() {
    let robot = bar(0.2, 0.3, 1.2);
    let traj = linear(6, &[1.2, 1.2], &[3.0, 1.1]);
    let opts = TrackOptions {
        stride: 2,
        ..TrackOptions::default()
    };
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        serde_json::to_string(&pool.install(|| track(&robot, &traj, &opts)).unwrap()).unwrap()
    };
    assert_eq!(run(1), run(2));
}
