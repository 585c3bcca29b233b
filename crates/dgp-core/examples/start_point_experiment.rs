use dgp_core::homotopy::{track_through, ProjectiveParameterHomotopy};
use dgp_core::endpoints::same_solution;
use dgp_core::model::Params;
use dgp_core::monodromy::random_complex;
use dgp_core::sampling::HexagonSampler;
use dgp_core::start_systems::embedded_data;
use dgp_core::tracker::{track_pade, PathStatus, TrackerOptions};
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

fn experiment<const M: usize, const N: usize, const N1: usize>(eps: f64) {
    let start = embedded_data(M).unwrap().to_system::<M, N>().unwrap();
    let group: Vec<usize> = (0..M).collect();
    let centre = HexagonSampler { base_cube: 0.0, platform_cube: 0.0, min_length: 13.0, max_length: 13.0 + 1e-12, ..Default::default() };
    let groups: Vec<Vec<usize>> = (0u32..64).filter(|g| g.count_ones() as usize == M).map(|g| (0..6).filter(|i| g >> i & 1 == 1).collect()).collect();
    let (mut paths, mut steps, mut failed, mut found) = (0, 0, 0, 0);
    let opts = TrackerOptions::default();
    let careful = TrackerOptions::default().cautious();
    for (k, g) in groups.iter().enumerate() {
    let typical = centre.sample(&mut ChaCha8Rng::seed_from_u64(999)).scaled_params::<M>(g);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let flat: Vec<C> = typical.to_flat().iter().map(|v| v + random_complex(&mut rng, eps) * (1.0 + v.norm())).collect();
    let star = Params::<M>::from_flat(&flat);
    let moved: Vec<_> = start.solutions.par_iter().filter_map(|z| track_through::<M, N, N1>(&[&start.params, &star], C::from_polar(1.0, 0.3), *z, &careful)).collect();
    let mut distinct: Vec<nalgebra::SVector<C, N>> = Vec::new();
    for z in moved { if !distinct.iter().any(|p| same_solution(p, &z)) { distinct.push(z); } }
    found += distinct.len();
    for r in 0..2u64 {
        let target = HexagonSampler::default().sample(&mut ChaCha8Rng::seed_from_u64(r * 100 + k as u64)).scaled_params::<M>(g);
        for z0 in &distinct {
            let (h, w0) = ProjectiveParameterHomotopy::<M, N1>::through(&star, &target, C::from_polar(1.0, 0.7), z0);
            let res = track_pade(&h, w0, &opts);
            paths += 1; steps += res.accepted_steps + res.rejected_steps; failed += usize::from(res.status != PathStatus::Success);
        }
    }
    }
    println!("m={M} eps={eps}: {found} start solutions at the new points; {:.1} steps per path, {failed} failed", steps as f64 / paths as f64);
}

fn main() {
    for eps in [0.1, 0.25] {
        experiment::<2, 9, 10>(eps);
        experiment::<3, 10, 11>(eps);
        experiment::<4, 11, 12>(eps);
        experiment::<5, 12, 13>(eps);
        experiment::<6, 13, 14>(eps);
    }
}
