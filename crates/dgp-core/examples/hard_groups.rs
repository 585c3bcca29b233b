//! Incomplete groups of a study, examined: each group of a JSON list (objects with `sample`,
//! `group` (0-based cables) and `robot`) is solved from the study's start systems adapted
//! to the sampler's centre, then three times by the parameter homotopy from the stored start
//! and three times from scratch (seeds 1-6); the solutions the first solve missed are listed
//! with their size and condition number, and those it found with a condition above 1e12.
//! Run: cargo run --release -p dgp-core --example hard_groups -- groups.json [--family-only]
//! (--family-only: the study's solve alone, for a quick check of an engine change).

use dgp_core::model::pose::same_solution;
use dgp_core::robot::Robot;
use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::{family_starts, solve_group, Method, SolveOptions, TautSolution};
use nalgebra::SVector;
use num_complex::Complex64;
use serde::Deserialize;
use std::sync::Arc;
use std::time::Instant;

#[derive(Deserialize)]
struct Case {
    sample: usize,
    group: Vec<usize>,
    robot: Robot,
}

/// Position and quaternion: what tells two solutions apart.
fn pose(s: &TautSolution) -> SVector<Complex64, 7> {
    SVector::from_iterator(s.position.iter().chain(s.quaternion.iter()).copied())
}

fn same(u: &TautSolution, v: &TautSolution) -> bool {
    same_solution(&pose(u), &pose(v))
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: hard_groups groups.json [--family-only]");
    let seeds = if std::env::args().any(|a| a == "--family-only") {
        0
    } else {
        6
    };
    let cases: Vec<Case> = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let centre = HexagonSampler::default().centre();
    for case in &cases {
        let starts = family_starts(&centre, std::slice::from_ref(&case.group), &SolveOptions::default()).unwrap();
        let family = SolveOptions {
            starts: Some(Arc::new(starts)),
            ..SolveOptions::default()
        };
        let c = Instant::now();
        let base = solve_group(&case.robot, &case.group, &family).unwrap();
        print!(
            "sample {} group {:?}: family {}/{} ({:.2} s, {} paths, {})",
            case.sample,
            case.group,
            base.found,
            base.expected,
            c.elapsed().as_secs_f64(),
            base.paths_tracked,
            base.verdict
        );
        let mut union: Vec<TautSolution> = base.solutions.clone();
        for seed in 1..=seeds {
            let method = if seed > 3 { Method::General } else { Method::Parameter };
            let r = solve_group(
                &case.robot,
                &case.group,
                &SolveOptions {
                    seed,
                    method,
                    ..SolveOptions::default()
                },
            )
            .unwrap();
            print!(" | s{seed}{} {}", if seed > 3 { "g" } else { "p" }, r.found);
            for s in r.solutions {
                if !union.iter().any(|u| same(u, &s)) {
                    union.push(s);
                }
            }
        }
        println!(" | union {}", union.len());
        for s in &union {
            if !base.solutions.iter().any(|u| same(u, s)) {
                let size = s.position.iter().map(|c| c.norm()).fold(0.0, f64::max);
                println!(
                    "   missing: real {} |G| {:.3e} cond {:.2e} res {:.1e} pos {:?}",
                    s.is_real,
                    size,
                    s.condition,
                    s.residual,
                    s.position.map(|c| format!("{:.4e}", c))
                );
            }
        }
        for s in &base.solutions {
            let size = s.position.iter().map(|c| c.norm()).fold(0.0, f64::max);
            if s.condition > 1e12 {
                println!(
                    "   found ill: real {} |G| {:.3e} cond {:.2e}",
                    s.is_real, size, s.condition
                );
            }
        }
    }
}
