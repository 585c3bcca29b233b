//! Regenerates the stored start systems by monodromy from random complex parameter points.
//!
//! usage: generate-start-systems [OUT_DIR] [SEED]
//! Writes start_m2.json .. start_m6.json and prints the solution counts it reached; the
//! counts come from the stall rule alone (no known root count is used).

use dgp_core::taut::monodromy::{solve_generic, MonodromyOptions};
use dgp_core::taut::start_systems::{StartSystem, StartSystemData, EXPECTED_BOUNDARY_SOLUTIONS, EXPECTED_SOLUTIONS};
use std::time::Instant;

fn generate<const M: usize, const N: usize, const N1: usize>(dir: &std::path::Path, seed: u64) -> std::io::Result<()> {
    let started = Instant::now();
    let opts = MonodromyOptions {
        stall_loops: 12,
        ..Default::default()
    };
    let (params, result) = solve_generic::<M, N, N1>(seed, &opts);
    let sys = StartSystem::<M, N> {
        params,
        solutions: result.solutions,
    };
    let data = StartSystemData::from_system(seed, result.loops, result.paths_tracked, &sys);
    let path = dir.join(format!("start_m{M}.json"));
    std::fs::write(&path, serde_json::to_string(&data).expect("serialisable"))?;
    println!(
        "m = {M}: {} solutions (known generic count {} + {}), {} loops, {} paths, {:.1} s -> {}",
        sys.solutions.len(),
        EXPECTED_SOLUTIONS[M],
        EXPECTED_BOUNDARY_SOLUTIONS[M],
        result.loops,
        result.paths_tracked,
        started.elapsed().as_secs_f64(),
        path.display()
    );
    Ok(())
}

fn main() -> std::io::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "crates/dgp-core/data".into()));
    let seed: u64 = args
        .next()
        .map(|s| s.parse().expect("SEED must be an integer"))
        .unwrap_or(20141);
    std::fs::create_dir_all(&dir)?;
    generate::<2, 9, 10>(&dir, seed)?;
    generate::<3, 10, 11>(&dir, seed)?;
    generate::<4, 11, 12>(&dir, seed)?;
    generate::<5, 12, 13>(&dir, seed)?;
    generate::<6, 13, 14>(&dir, seed)?;
    Ok(())
}
