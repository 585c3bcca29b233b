//! The Pade predictor's power series against independent evaluations: the series residual
//! against the numeric residual and the analytic parameter derivative, the order-by-order
//! expansion against the series residual, and the expansion of a path against points of the
//! path found by Newton's method.

use continuation::linalg::Lu;
use continuation::numbers::series::{Affine, Series};
use continuation::parameter_homotopy::ParameterHomotopy;
use continuation::tracker::{pade_prediction, refine, taylor_coefficients, Homotopy, PathExpansion, TaylorHomotopy};
use dgp_core::model::expansion::ResidualExpansion;
use dgp_core::model::random::random_params_with_arm;
use dgp_core::model::system::TautCables;
use dgp_core::model::{
    homogeneous_parameter_derivative, homogeneous_residual_and_jacobian, homogeneous_residual_on, RingParams,
};
use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::start_systems::embedded_data;
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn series_residual<const M: usize, const N1: usize>() {
    let mut rng = ChaCha8Rng::seed_from_u64(M as u64);
    let (p, dp) = (
        random_params_with_arm::<M>(&mut rng),
        random_params_with_arm::<M>(&mut rng),
    );
    let w = SVector::<C, N1>::from_fn(|i, _| C::new(0.4 - 0.07 * i as f64, 0.1 + 0.03 * i as f64));
    let patch = SVector::<C, N1>::from_fn(|i, _| C::new(0.1 * i as f64, -0.2));
    let (f, jac) = homogeneous_residual_and_jacobian::<M, N1>(&w, &p, &patch);
    let numbers =
        homogeneous_residual_on::<C, C, M, N1>(&w.into(), &RingParams::from_params(&p, &dp, |c0, _| c0), &patch);
    assert!((SVector::from(numbers) - f).norm() < 1e-13 * (1.0 + f.norm()));

    // On the series w + v u with the parameters p + dp u, the coefficient of u is
    // H_w v + H_p dp.
    let v = SVector::<C, N1>::from_fn(|i, _| C::new(0.05 * i as f64, 0.3));
    let series: [Series<2>; N1] = std::array::from_fn(|i| Series([w[i], v[i]]));
    let out = homogeneous_residual_on::<Series<2>, Affine, M, N1>(
        &series,
        &RingParams::from_params(&p, &dp, |c0, c1| Affine { c0, c1 }),
        &patch,
    );
    let mut expected = jac * v + homogeneous_parameter_derivative::<M, N1>(&w, &p, &dp);
    expected[M + 7] = patch.dot(&v); // the patch row does not depend on the parameters
    for i in 0..N1 {
        assert!((out[i].0[0] - f[i]).norm() < 1e-13 * (1.0 + f.norm()));
        assert!(
            (out[i].0[1] - expected[i]).norm() < 1e-12 * (1.0 + expected.norm()),
            "m = {M}, row {i}"
        );
    }
}

/// The order-by-order expansion against the whole formula evaluated on power series: with
/// x_1..x_{k-1} pushed, its next residual is the coefficient of u^k of the series residual
/// at x_0 + .. + x_{k-1} u^{k-1}.
fn expansion_matches_series<const M: usize, const N1: usize>() {
    let mut rng = ChaCha8Rng::seed_from_u64(10 + M as u64);
    let (p, dp) = (
        random_params_with_arm::<M>(&mut rng),
        random_params_with_arm::<M>(&mut rng),
    );
    let x: [SVector<C, N1>; 5] = std::array::from_fn(|k| {
        SVector::from_fn(|i, _| {
            C::new(0.4 - 0.07 * i as f64 + 0.1 * k as f64, 0.1 + 0.03 * (i * k) as f64) / (1.0 + k as f64)
        })
    });
    let patch = SVector::<C, N1>::from_fn(|i, _| C::new(0.1 * i as f64, -0.2));
    let affine = RingParams::from_params(&p, &dp, |c0, c1| Affine { c0, c1 });
    let mut expansion = ResidualExpansion::<M, N1>::new(&patch, affine.clone());
    for round in 0..2 {
        // A second round checks that a restarted expansion forgets the first path.
        let shift = C::new(0.01 * round as f64, 0.0);
        expansion.restart(&x[0].add_scalar(shift), affine.clone());
        let series: [Series<5>; N1] =
            std::array::from_fn(|i| Series(std::array::from_fn(|k| if k == 0 { x[0][i] + shift } else { x[k][i] })));
        for k in 1..5 {
            let truncated: [Series<5>; N1] = std::array::from_fn(|i| {
                Series(std::array::from_fn(
                    |j| if j < k { series[i].0[j] } else { C::from(0.0) },
                ))
            });
            let reference = homogeneous_residual_on::<Series<5>, Affine, M, N1>(&truncated, &affine, &patch);
            let next = expansion.next_residual();
            for i in 0..N1 {
                let expected = reference[i].0[k];
                assert!(
                    (next[i] - expected).norm() < 1e-12 * (1.0 + expected.norm()),
                    "m = {M}, order {k}, row {i}"
                );
            }
            if k < 4 {
                expansion.push(&x[k]);
            }
        }
    }
}

#[test]
fn order_by_order_expansion_matches_the_series_residual() {
    expansion_matches_series::<2, 10>();
    expansion_matches_series::<4, 12>();
    expansion_matches_series::<6, 14>();
}

#[test]
fn series_residual_matches_the_numeric_residual_and_its_derivatives() {
    series_residual::<2, 10>();
    series_residual::<3, 11>();
    series_residual::<6, 14>();
}

/// Distance from the path point at t0 + dt (Newton from the prediction) to the Taylor
/// polynomial of degree 4 and to the Pade approximant.
fn errors<H: TaylorHomotopy<N1>, const N1: usize>(h: &H, x: &[SVector<C, N1>; 5], t0: f64, dt: f64) -> (f64, f64) {
    let u = h.local_step(t0, dt);
    let taylor = x.iter().rev().fold(SVector::<C, N1>::zeros(), |acc, xk| acc * u + xk);
    let pade = pade_prediction(x, u);
    let (exact, residual) = refine(h, pade, t0 + dt, 20);
    // converged: the residual is rounding, of the size of the largest terms (|w|^4)
    assert!(
        residual < 1e-15 * (1.0 + exact.norm()).powi(4),
        "Newton did not converge on the path: residual {residual:.2e}, |w| {:.2e}",
        exact.norm()
    );
    ((exact - taylor).norm(), (exact - pade).norm())
}

fn expansion<const M: usize, const N: usize, const N1: usize>() {
    let start = embedded_data(M).unwrap().to_system::<M, N>().unwrap();
    let robot = HexagonSampler::default().sample(&mut ChaCha8Rng::seed_from_u64(3));
    let group: Vec<usize> = (0..M).collect();
    let target = robot.scaled_params::<M>(&group);
    let (h, w0) = ParameterHomotopy::<TautCables<M>, N, N1>::through(
        &TautCables,
        &start.params,
        &target,
        C::from_polar(1.0, 0.9),
        &start.solutions[5],
    );
    let lu = Lu::new(h.residual_and_jacobian(&w0, 0.0).1).unwrap();
    let x = taylor_coefficients(&h, &mut h.new_expansion(), &w0, 0.0, &lu);
    // Both approximations match the path to order 4: halving the step divides the error by
    // about 2^5 = 32.
    let dt = 2e-2;
    let (taylor_big, pade_big) = errors(&h, &x, 0.0, dt);
    let (taylor_small, pade_small) = errors(&h, &x, 0.0, dt / 2.0);
    for (name, big, small) in [("Taylor", taylor_big, taylor_small), ("Pade", pade_big, pade_small)] {
        let ratio = big / small;
        assert!(
            (22.0..46.0).contains(&ratio),
            "m = {M}: {name} error ratio {ratio} ({big:.1e} / {small:.1e})"
        );
    }
}

#[test]
fn path_expansion_has_order_four() {
    expansion::<3, 10, 11>();
    expansion::<6, 13, 14>();
}
