//! The analytic Jacobians of the model against central finite differences, and the seed
//! construction against the residual.

use dgp_core::model::random::{random_params_with_arm, seed_pair};
use dgp_core::model::{parameter_derivative, parameter_jacobian, residual, residual_and_jacobian, Params};
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn check<const M: usize, const N: usize>(seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let p = random_params_with_arm::<M>(&mut rng);
    let z = SVector::<C, N>::from_fn(|i, _| C::new(0.3 + 0.1 * i as f64, -0.2 + 0.05 * i as f64));
    let (f, jac) = residual_and_jacobian::<M, N>(&z, &p);
    assert!((f - residual::<M, N>(&z, &p)).norm() < 1e-14);
    let h = 1e-6;
    for k in 0..N {
        let mut e = SVector::<C, N>::zeros();
        e[k] = C::from(h);
        let fd = (residual::<M, N>(&(z + e), &p) - residual::<M, N>(&(z - e), &p)) / C::from(2.0 * h);
        let err = (fd - jac.column(k)).norm() / (1.0 + fd.norm());
        assert!(err < 1e-8, "m = {M}: d/dz_{k} differs by {err}");
    }
    let flat = p.to_flat();
    let pjac = parameter_jacobian::<M, N>(&z, &p);
    for k in 0..flat.len() {
        let (mut up, mut down) = (flat.clone(), flat.clone());
        up[k] += h;
        down[k] -= h;
        let fd = (residual::<M, N>(&z, &Params::from_flat(&up)) - residual::<M, N>(&z, &Params::from_flat(&down)))
            / C::from(2.0 * h);
        let err = (fd - pjac.column(k)).norm() / (1.0 + fd.norm());
        assert!(err < 1e-8, "m = {M}: d/dp_{k} differs by {err}");
    }
    // The directional derivative is the parameter Jacobian applied to the direction.
    let dir = random_params_with_arm::<M>(&mut rng);
    let directional = parameter_derivative::<M, N>(&z, &p, &dir);
    let via_matrix = &pjac * nalgebra::DVector::from_vec(dir.to_flat());
    assert!((directional - via_matrix.fixed_rows::<N>(0)).norm() < 1e-12);
}

#[test]
fn jacobians_match_finite_differences() {
    check::<2, 9>(1);
    check::<3, 10>(2);
    check::<4, 11>(3);
    check::<5, 12>(4);
    check::<6, 13>(5);
}

fn seeded<const M: usize, const N: usize>(slack: Option<usize>) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (p, z) = seed_pair::<M, N>(&mut rng, slack);
    let f = residual::<M, N>(&z, &p);
    assert!(f.norm() < 1e-12, "m = {M}: seed residual {}", f.norm());
    if let Some(k) = slack {
        assert_eq!(z[7 + k], C::from(0.0));
    }
}

#[test]
fn seed_pairs_solve_the_system() {
    seeded::<2, 9>(None);
    seeded::<2, 9>(Some(1));
    seeded::<3, 10>(None);
    seeded::<6, 13>(None);
}

fn check_homogeneous<const M: usize, const N: usize, const N1: usize>(seed: u64) {
    use dgp_core::model::{homogeneous_parameter_derivative, homogeneous_residual_and_jacobian};
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let p = random_params_with_arm::<M>(&mut rng);
    let w = SVector::<C, N1>::from_fn(|i, _| C::new(0.3 + 0.1 * i as f64, -0.2 + 0.05 * i as f64));
    let patch = SVector::<C, N1>::from_fn(|i, _| C::new(0.2 - 0.03 * i as f64, 0.1 * (i % 3) as f64));
    let eval = |w: &SVector<C, N1>, p: &Params<M>| homogeneous_residual_and_jacobian::<M, N1>(w, p, &patch);
    let (f, jac) = eval(&w, &p);
    let h = 1e-6;
    for k in 0..N1 {
        let mut e = SVector::<C, N1>::zeros();
        e[k] = C::from(h);
        let fd = (eval(&(w + e), &p).0 - eval(&(w - e), &p).0) / C::from(2.0 * h);
        let err = (fd - jac.column(k)).norm() / (1.0 + fd.norm());
        assert!(err < 1e-8, "m = {M}: homogeneous d/dw_{k} differs by {err}");
    }
    let dir = random_params_with_arm::<M>(&mut rng);
    let flat = p.to_flat();
    let step: Vec<C> = dir.to_flat().iter().map(|d| d * h).collect();
    let up: Vec<C> = flat.iter().zip(&step).map(|(a, b)| a + b).collect();
    let down: Vec<C> = flat.iter().zip(&step).map(|(a, b)| a - b).collect();
    let fd = (eval(&w, &Params::from_flat(&up)).0 - eval(&w, &Params::from_flat(&down)).0) / C::from(2.0 * h);
    let an = homogeneous_parameter_derivative::<M, N1>(&w, &p, &dir);
    assert!(
        (fd - an).norm() / (1.0 + fd.norm()) < 1e-8,
        "m = {M}: homogeneous parameter derivative"
    );
    // At s = 1 the homogenised equations are the affine ones.
    let mut w1 = w;
    w1[N] = C::from(1.0);
    let z = SVector::<C, N>::from_fn(|i, _| w1[i]);
    let affine = residual::<M, N>(&z, &p);
    let (fh, _) = eval(&w1, &p);
    assert!((affine - fh.fixed_rows::<N>(0)).norm() < 1e-12);
    check_solver_layout::<M, N1>(&w, &p, &patch, &f, &jac);
}

/// The Jacobian as the tracker stores it (`solver_layout`): the same entries, the block that
/// its LU skips exactly zero, and that LU solving the system as a dense one does.
fn check_solver_layout<const M: usize, const N1: usize>(
    w: &SVector<C, N1>,
    p: &Params<M>,
    patch: &SVector<C, N1>,
    f: &SVector<C, N1>,
    jac: &SMatrix<C, N1, N1>,
) {
    use continuation::linalg::Lu;
    use dgp_core::model::{homogeneous_residual_and_jacobian_into, solver_layout, TENSION_ROWS};
    let layout = solver_layout::<M, N1>();
    let mut lu = Lu::workspace(layout);
    let mut f_stored = SVector::<C, N1>::zeros();
    homogeneous_residual_and_jacobian_into::<M, N1, true>(w, p, patch, &mut f_stored, lu.matrix_mut());
    assert_eq!(&f_stored, f, "m = {M}: the residual keeps the order of the equations");
    for r in 0..N1 {
        for c in 0..N1 {
            assert_eq!(
                layout.entry(lu.matrix_mut(), r, c),
                jac[(r, c)],
                "m = {M}: entry ({r}, {c})"
            );
        }
    }
    let stored = *lu.matrix_mut();
    for c in 0..M {
        for r in TENSION_ROWS..N1 {
            assert_eq!(
                stored[(r, c)],
                C::new(0.0, 0.0),
                "m = {M}: stored ({r}, {c}) is in the skipped block"
            );
        }
    }
    assert!(lu.factorise_sparse_in_place::<M, TENSION_ROWS>());
    let x = lu.solve(f);
    let dense = Lu::new(*jac).unwrap().solve(f);
    assert!(
        (jac * x - f).norm() < 1e-12 * (1.0 + jac.norm() * x.norm()),
        "m = {M}: J x = f"
    );
    assert!(
        (x - dense).norm() < 1e-10 * (1.0 + dense.norm()),
        "m = {M}: as the dense solve"
    );
}

#[test]
fn homogeneous_jacobians_match_finite_differences() {
    check_homogeneous::<2, 9, 10>(11);
    check_homogeneous::<3, 10, 11>(12);
    check_homogeneous::<4, 11, 12>(14);
    check_homogeneous::<5, 12, 13>(15);
    check_homogeneous::<6, 13, 14>(13);
}
