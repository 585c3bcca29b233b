//! Criterion benchmarks of the tracker's kernels: the homogenised residual and Jacobian,
//! the LU solve, the Taylor coefficients of a step, and one whole path of the parameter
//! homotopy (m = 3 and m = 6).
//! Run: cargo bench -p dgp-core --bench kernels

use continuation::linalg::Lu;
use continuation::parameter_homotopy::{track_through, ParameterHomotopy};
use continuation::tracker::{taylor_coefficients, Homotopy, TaylorHomotopy, TrackerOptions};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use dgp_core::model::homogeneous_residual_and_jacobian;
use dgp_core::model::system::TautCables;
use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::start_systems::embedded_data;
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn kernels<const M: usize, const N: usize, const N1: usize>(c: &mut Criterion) {
    let start = embedded_data(M).unwrap().to_system::<M, N>().unwrap();
    let robot = HexagonSampler::default().sample(&mut ChaCha8Rng::seed_from_u64(1));
    let group: Vec<usize> = (0..M).collect();
    let target = robot.scaled_params::<M>(&group);
    let z = start.solutions[0];
    let w = SVector::<C, N1>::from_fn(|i, _| if i < N { z[i] } else { C::from(1.0) });
    let patch = w.map(|v| v.conj()) * C::from(1.0 / w.norm_squared());

    c.bench_function(&format!("m={M} homogeneous residual+jacobian"), |b| {
        b.iter(|| homogeneous_residual_and_jacobian::<M, N1>(black_box(&w), &start.params, &patch))
    });
    let (f, jac) = homogeneous_residual_and_jacobian::<M, N1>(&w, &start.params, &patch);
    c.bench_function(&format!("m={M} LU factor+solve (N={N1})"), |b| {
        b.iter(|| Lu::new(black_box(jac)).map(|lu| lu.solve(&f)))
    });
    let (h, w0) =
        ParameterHomotopy::<TautCables<M>, N, N1>::through(&TautCables, &start.params, &target, C::from(1.0), &z);
    let lu = Lu::new(h.residual_and_jacobian(&w0, 0.3).1).unwrap();
    let mut expansion = h.new_expansion();
    c.bench_function(&format!("m={M} Taylor coefficients of a step"), |b| {
        b.iter(|| taylor_coefficients(&h, &mut expansion, black_box(&w0), 0.3, &lu))
    });
    let opts = TrackerOptions::default();
    c.bench_function(&format!("m={M} one path to a random robot"), |b| {
        b.iter(|| {
            track_through::<TautCables<M>, N, N1>(
                &TautCables,
                &[&start.params, &target],
                C::from_polar(1.0, 0.7),
                black_box(z),
                &opts,
            )
        })
    });
}

fn all(c: &mut Criterion) {
    kernels::<3, 10, 11>(c);
    kernels::<6, 13, 14>(c);
}

criterion_group!(benches, all);
criterion_main!(benches);
