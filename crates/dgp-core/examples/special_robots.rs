//! Special robots through the end-game solve: each group's path ends, counted.
//! Run: cargo run --release -p dgp-core --example special_robots -- robots.json
//! (a JSON list of objects with `name`, `group` (0-based cables) and `robot`).

use continuation::endgame::EndgameOptions;
use continuation::harvest::HarvestOptions;
use continuation::solve::{cluster_ends, solve_to_the_end, EndKind, PathEnd};
use dgp_core::model::system::TautCables;
use dgp_core::robot::Robot;
use dgp_core::taut::start_systems::embedded_data;
use dgp_core::taut::SolveOptions;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use std::time::Instant;

#[derive(Deserialize)]
struct Case { name: String, group: Vec<usize>, robot: Robot }

fn run<const M: usize, const N: usize, const N1: usize>(case: &Case) {
    let start = embedded_data(M).unwrap().to_system::<M, N>().unwrap();
    let target = case.robot.scaled_params::<M>(&case.group);
    let tracker = SolveOptions::default().tracker;
    let harvest = HarvestOptions { tracker, retries: 3, real_target: false, progress: None, extended_last_resort: false };
    let clock = Instant::now();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let solve = solve_to_the_end::<TautCables<M>, N, N1>(&TautCables, &start.params, &start.solutions, &target, &harvest, &EndgameOptions::default(), &mut rng);
    let clusters = cluster_ends::<TautCables<M>, N, N1>(&TautCables, &target, &solve.ends);
    let infinity = solve.ends.iter().filter(|e| matches!(e, PathEnd::AtInfinity { .. })).count(); let confirmed = solve.ends.iter().filter(|e| matches!(e, PathEnd::AtInfinity { confirmed: true, .. })).count(); print!("[{confirmed} confirmed] ");
    let failed: Vec<&String> = solve.ends.iter().filter_map(|e| if let PathEnd::Failed(w) = e { Some(w) } else { None }).collect();
    let (mut regular, mut singular, mut multiplicity, mut posdim, mut posdim_paths) = (0, 0, 0, 0, 0);
    for c in &clusters {
        match &c.kind {
            EndKind::Nonsingular => regular += 1,
            EndKind::Singular => { singular += 1; multiplicity += c.paths; }
            EndKind::PositiveDimensional { .. } => { posdim += 1; posdim_paths += c.paths; }
        }
    }
    println!("{} {:?}: {:.2} s, {} paths: {} regular, {} singular (mult {}), finite w/ mult {}, {} at infinity, {} pos-dim points ({} paths), {} failed {:?}",
        case.name, case.group, clock.elapsed().as_secs_f64(), solve.ends.len(), regular, singular, multiplicity, regular + multiplicity, infinity, posdim, posdim_paths, failed.len(), failed.first());
    for c in &clusters {
        if c.kind != EndKind::Nonsingular { println!("   paths {} winding {} kind {:?}", c.paths, c.winding, match &c.kind { EndKind::PositiveDimensional { dimension, .. } => format!("dim {dimension}"), k => format!("{k:?}") }); }
    }
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: special_robots robots.json");
    let cases: Vec<Case> = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    for case in &cases {
        match case.group.len() {
            2 => run::<2, 9, 10>(case),
            3 => run::<3, 10, 11>(case),
            4 => run::<4, 11, 12>(case),
            5 => run::<5, 12, 13>(case),
            6 => run::<6, 13, 14>(case),
            _ => unreachable!(),
        }
    }
}
