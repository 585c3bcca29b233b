//! Special robots through the engine's solve: each group's verdict and end points.
//! Run: cargo run --release -p dgp-core --example special_robots -- robots.json
//! (a JSON list of objects with `name`, `group` (0-based cables) and `robot`).

use dgp_core::robot::Robot;
use dgp_core::taut::{solve_group, SolveOptions};
use serde::Deserialize;
use std::time::Instant;

#[derive(Deserialize)]
struct Case {
    name: String,
    group: Vec<usize>,
    robot: Robot,
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: special_robots robots.json");
    let cases: Vec<Case> = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for case in &cases {
        let clock = Instant::now();
        let r = solve_group(&case.robot, &case.group, &SolveOptions::default()).unwrap();
        println!(
            "{} {:?}: {:.2} s, {} tracked in {} rounds{}, {} paths: finite {} (isolated {}, singular {}), zero-tension {}, at infinity {} ({} confirmed), failed {}, {} set(s) of positive dimension; {}",
            case.name, case.group, clock.elapsed().as_secs_f64(), r.paths_tracked, r.rounds, if r.used_general { " (with solves from scratch)" } else { "" }, r.paths, r.finite, r.isolated, r.singular, r.found_zero_tension, r.at_infinity, r.at_infinity_confirmed, r.failed, r.positive_dimensional.len(), r.verdict
        );
        for set in &r.positive_dimensional {
            println!(
                "   dimension {}, {} paths, real point: {:?}; point residual {:.1e}; {}",
                set.dimension,
                set.paths,
                set.real_point.as_ref().map(|r| (r.residual, r.position.map(|c| c.re))),
                set.point.residual,
                set.moves
            );
        }
    }
}
