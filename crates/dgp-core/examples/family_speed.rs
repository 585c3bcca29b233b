//! Time of all 57 groups of a section-5.2 robot from the generic stored start and from start
//! systems adapted to the sampler's centre robot (`taut::family_starts`).
//! Run: RAYON_NUM_THREADS=1 cargo run --release -p dgp-core --example family_speed
//! Family solves alternate with and without certification (`SolveOptions::certify`).
//! With `-- --family N` only the family solve runs, N times (for profiling), with
//! `-- --uncertified N` only the uncertified one; with `-- --compare N` certified and
//! uncertified family solves alternate N times each (`bench/bench_certify.py`).

use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::{family_starts, solve_group, SolveOptions};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;
use std::time::Instant;

fn main() {
    let sampler = HexagonSampler::default();
    let groups: Vec<Vec<usize>> = (2..=6)
        .flat_map(|m| {
            (0u32..64)
                .filter(move |g| g.count_ones() as usize == m)
                .map(|g| (0..6).filter(|i| g >> i & 1 == 1).collect())
        })
        .collect();
    let opts = SolveOptions::default();
    let clock = Instant::now();
    let starts = family_starts(&sampler.centre(), &groups, &opts).unwrap();
    println!(
        "family starts: {:.2} s, {} groups",
        clock.elapsed().as_secs_f64(),
        starts.groups.len()
    );
    let family = SolveOptions {
        starts: Some(Arc::new(starts)),
        ..SolveOptions::default()
    };
    let uncertified = SolveOptions {
        certify: false,
        ..family.clone()
    };
    let robot = sampler.sample(&mut ChaCha8Rng::seed_from_u64(1));
    let args: Vec<String> = std::env::args().collect();
    let repeat = |flag: &str| {
        args.iter().position(|a| a == flag).map(|i| {
            args.get(i + 1)
                .and_then(|n| n.parse::<usize>().ok())
                .expect("a number of runs")
        })
    };
    let runs: Vec<(&str, &SolveOptions)> = match (repeat("--family"), repeat("--uncertified"), repeat("--compare")) {
        (Some(n), _, _) => vec![("family", &family); n],
        (_, Some(n), _) => vec![("family, not certified", &uncertified); n],
        (_, _, Some(n)) => [("family", &family), ("family, not certified", &uncertified)].repeat(n),
        _ => vec![
            ("generic", &opts),
            ("family", &family),
            ("family, not certified", &uncertified),
            ("family", &family),
            ("family, not certified", &uncertified),
        ],
    };
    for (name, o) in runs {
        let mut per_m = [0.0f64; 7];
        let mut paths = [0usize; 7];
        let mut rounds = [0usize; 7];
        for g in &groups {
            let c = Instant::now();
            let r = solve_group(&robot, g, o).unwrap();
            per_m[g.len()] += c.elapsed().as_secs_f64();
            paths[g.len()] += r.paths_tracked;
            rounds[g.len()] += r.rounds;
            assert!(r.complete);
        }
        println!(
            "{name}: total {:.2} s; by m {:?}; paths {:?}; rounds {:?}",
            per_m.iter().sum::<f64>(),
            per_m.map(|x| (x * 100.0).round() / 100.0),
            paths,
            rounds
        );
    }
}
