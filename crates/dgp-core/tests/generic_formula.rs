//! The hand-written evaluations of the systems (the tracker's inner loop) against what the
//! continuation engine derives from their generic formulas: the all-taut model's Jacobians
//! and parameter derivative, and the homogenised Jacobians of the inverse problems'
//! families. Both sides are independent code; the formulas are themselves checked against
//! finite differences (`model_derivatives.rs`, and continuation's own tests). The Jacobian
//! the certificates take over a box is held to the affine one and to enclosing it.

use continuation::numbers::ball::Ball;
use continuation::numbers::double_double::ComplexDD;
use continuation::system::{
    dual_extended_residual_and_jacobian, extended_residual_and_jacobian, generic_parameter_derivative,
    generic_residual_and_jacobian, jet_affine_jacobian, Parameters, System,
};
use dgp_core::igp::families::{FixedOrientation, FreeOrientation, Seeded};
use dgp_core::model::random::{random_params, random_params_with_arm};
use dgp_core::model::system::TautCables;
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn random_w<const N1: usize>(rng: &mut ChaCha8Rng) -> SVector<C, N1> {
    SVector::from_fn(|_, _| C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
}

fn close<const R: usize, const K: usize>(a: &SMatrix<C, R, K>, b: &SMatrix<C, R, K>) -> f64 {
    (a - b).norm() / (1.0 + b.norm())
}

/// The system's own residual, Jacobian and parameter derivative against the generic ones.
fn compare<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    p: &S::Params,
    dp: &S::Params,
    rng: &mut ChaCha8Rng,
    what: &str,
) {
    let w = random_w::<N1>(rng);
    let patch = random_w::<N1>(rng);
    let (f, jac) = system.homogeneous_residual_and_jacobian(&w, p, &patch);
    let (g, reference) = generic_residual_and_jacobian(system, &w, p, &patch);
    assert!(
        close(&f, &g) < 1e-13,
        "{what}: residual differs by {:.1e}",
        close(&f, &g)
    );
    assert!(
        close(&jac, &reference) < 1e-13,
        "{what}: Jacobian differs by {:.1e}",
        close(&jac, &reference)
    );
    let derivative = system.homogeneous_parameter_derivative(&w, p, dp);
    let generic = generic_parameter_derivative(system, &w, p, dp);
    assert!(
        close(&derivative, &generic) < 1e-13,
        "{what}: parameter derivative differs by {:.1e}",
        close(&derivative, &generic)
    );
    // the affine Jacobian: the homogeneous one at s = 1
    let z = SVector::<C, N>::from_fn(|i, _| w[i] / w[N]);
    let (fa, ja) = system.residual_and_jacobian(&z, p);
    let at_one = SVector::<C, N1>::from_fn(|i, _| if i < N { z[i] } else { C::from(1.0) });
    let (g1, j1) = generic_residual_and_jacobian(system, &at_one, p, &patch);
    assert!(
        close(&fa, &g1.fixed_rows::<N>(0).into_owned()) < 1e-13,
        "{what}: affine residual"
    );
    assert!(
        close(&ja, &j1.fixed_view::<N, N>(0, 0).into_owned()) < 1e-13,
        "{what}: affine Jacobian"
    );
    jacobian_on_rings(system, &z, p, rng, what);
    for s in [C::from(1.0), w[N], C::new(3e-7, -4e-7)] {
        let at = SVector::<C, N1>::from_fn(|i, _| if i < N { w[i] } else { s });
        extended_against_duals(system, &at, p, &patch, what);
    }
}

/// The double-double Jacobian (from the affine one, for a system that states its degrees)
/// against dual numbers on the formula, one pass per unknown, to double-double accuracy:
/// at s = 1, at a random s and next to infinity.
fn extended_against_duals<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    w: &SVector<C, N1>,
    p: &S::Params,
    patch: &SVector<C, N1>,
    what: &str,
) {
    // a point with digits beyond double precision
    let wide: [ComplexDD; N1] =
        std::array::from_fn(|i| ComplexDD::new(w[i]) + ComplexDD::new(w[i] * 1e-20 * (i as f64 + 0.5)));
    let (f, jac) = extended_residual_and_jacobian(system, &wide, p, patch);
    let (g, reference) = dual_extended_residual_and_jacobian(system, &wide, p, patch);
    let distance = |a: &[ComplexDD], b: &[ComplexDD]| {
        let (mut diff, mut size) = (0.0f64, 0.0f64);
        for (x, y) in a.iter().zip(b) {
            let d = *x - *y;
            diff = diff.max(d.to_c().norm() + (d - ComplexDD::new(d.to_c())).to_c().norm());
            size = size.max(y.to_c().norm());
        }
        diff / size.max(1e-300)
    };
    assert!(
        distance(&f, &g) < 1e-28,
        "{what}: double-double residual differs by {:.1e}",
        distance(&f, &g)
    );
    for c in 0..N1 {
        let d = distance(&jac[c], &reference[c]);
        assert!(
            d < 1e-26,
            "{what}: double-double Jacobian column {c} differs by {d:.1e} at s = {:.1e}",
            w[N]
        );
    }
}

/// The Jacobian on rings that the certificates evaluate over boxes: on numbers, the affine
/// Jacobian and that of the formula on jets; on balls, an enclosure of the Jacobian at
/// every point of the box (checked at random points of it, on both sides).
fn jacobian_on_rings<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
    rng: &mut ChaCha8Rng,
    what: &str,
) {
    let coefficients = system.coefficients(p, p, |c, _| c);
    let centre: [C; N] = std::array::from_fn(|i| z[i]);
    let as_matrix = |jac: [[C; N]; N]| SMatrix::<C, N, N>::from_fn(|row, k| jac[k][row]);
    let own = as_matrix(system.affine_jacobian_on(&centre, &coefficients));
    let jets = as_matrix(jet_affine_jacobian(system, &centre, &coefficients));
    let (_, affine) = system.residual_and_jacobian(z, p);
    assert!(
        close(&own, &affine) < 1e-13,
        "{what}: Jacobian on numbers differs from the affine one by {:.1e}",
        close(&own, &affine)
    );
    assert!(
        close(&jets, &affine) < 1e-13,
        "{what}: Jacobian on jets differs from the affine one by {:.1e}",
        close(&jets, &affine)
    );
    for radius in [1e-9, 1e-3, 0.1] {
        let balls: [Ball; N] = std::array::from_fn(|i| Ball::new(z[i], radius));
        let enclosure = system.affine_jacobian_on(&balls, &coefficients);
        for _ in 0..20 {
            let y = SVector::<C, N>::from_fn(|i, _| {
                z[i] + C::from_polar(radius * rng.gen_range(0.0..1.0), rng.gen_range(0.0..6.3))
            });
            let (_, at_y) = system.residual_and_jacobian(&y, p);
            for (k, column) in enclosure.iter().enumerate() {
                for (row, entry) in column.iter().enumerate() {
                    // the double-precision Jacobian at y is itself rounded: a relative 1e-14
                    let slack = 1e-14 * (1.0 + at_y[(row, k)].norm());
                    assert!(
                        (at_y[(row, k)] - entry.mid).norm() <= entry.rad + slack,
                        "{what}: entry ({row}, {k}) at a point of the box of radius {radius:.0e} lies outside its ball"
                    );
                }
            }
        }
    }
}

fn taut<const M: usize, const N: usize, const N1: usize>(rng: &mut ChaCha8Rng) {
    let (p, dp) = (random_params::<M>(rng), random_params::<M>(rng));
    compare::<TautCables<M>, N, N1>(&TautCables, &p, &dp, rng, &format!("{M} taut cables"));
    // moments about a reference point other than G: the load's arm moves along the path too
    let (p, dp) = (random_params_with_arm::<M>(rng), random_params_with_arm::<M>(rng));
    compare::<TautCables<M>, N, N1>(&TautCables, &p, &dp, rng, &format!("{M} taut cables, load's arm"));
}

fn families<const M: usize, const N: usize, const N1: usize, const NF: usize, const NF1: usize>(rng: &mut ChaCha8Rng) {
    let free = FreeOrientation::<M> {
        at_g: std::array::from_fn(|k| k % 2 == 0),
    };
    let (p, _) = Seeded::<N, N1>::seed(&free, rng);
    let (q, _) = Seeded::<N, N1>::seed(&free, rng);
    compare::<_, N, N1>(&free, &p, &p.delta(&q), rng, &format!("{M} cables, free orientation"));
    if M >= 3 {
        let (p, _) = Seeded::<NF, NF1>::seed(&FixedOrientation::<M>, rng);
        let (q, _) = Seeded::<NF, NF1>::seed(&FixedOrientation::<M>, rng);
        compare::<_, NF, NF1>(
            &FixedOrientation::<M>,
            &p,
            &p.delta(&q),
            rng,
            &format!("{M} cables, fixed orientation"),
        );
    }
}

#[test]
fn hand_written_evaluations_equal_the_generic_formula() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..3 {
        taut::<2, 9, 10>(&mut rng);
        taut::<3, 10, 11>(&mut rng);
        taut::<4, 11, 12>(&mut rng);
        taut::<5, 12, 13>(&mut rng);
        taut::<6, 13, 14>(&mut rng);
        families::<3, 10, 11, 6, 7>(&mut rng);
        families::<4, 11, 12, 7, 8>(&mut rng);
        families::<5, 12, 13, 8, 9>(&mut rng);
        families::<6, 13, 14, 9, 10>(&mut rng);
    }
}

/// A point where the equations are not finite must not pass for a solution: the residual of
/// the inverse problem's families is NaN there (a maximum over f64::max would drop the NaN).
#[test]
fn a_residual_that_is_not_finite_is_not_small() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (p, z) = Seeded::<6, 7>::seed(&FixedOrientation::<3>, &mut rng);
    assert!(
        <FixedOrientation<3> as System<6, 7>>::relative_residual(&FixedOrientation, &z, &p) < 1e-10,
        "the seed solves its system"
    );
    let mut bad = z;
    bad[3] = C::new(f64::NAN, 0.0);
    assert!(<FixedOrientation<3> as System<6, 7>>::relative_residual(&FixedOrientation, &bad, &p).is_nan());
    let free = FreeOrientation::<3> {
        at_g: [true, false, false],
    };
    let (p, z) = Seeded::<10, 11>::seed(&free, &mut rng);
    assert!(
        System::<10, 11>::relative_residual(&free, &z, &p) < 1e-10,
        "the seed solves its system"
    );
    let mut bad = z;
    bad[8] = C::new(f64::NAN, 0.0);
    assert!(System::<10, 11>::relative_residual(&free, &bad, &p).is_nan());
}
