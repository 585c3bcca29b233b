//! The all-taut model as a `continuation::System`: the generic formula of
//! `homogeneous_residual_on`, with the hand-written Jacobian, parameter derivative, block
//! layout of the LU and order-by-order path expansion of the tracker's inner loop.

use super::expansion::ResidualExpansion;
use super::pose::QuaternionSign;
use super::{Params, RingParams};
use crate::model;
use continuation::linalg::{Layout, Lu};
use continuation::numbers::series::Affine;
use continuation::numbers::Ring;
use continuation::start_data::FlatParameters;
use continuation::system::{LinearUnknowns, System};
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;
use rand_chacha::ChaCha8Rng;
use std::ops::Mul;

/// The system of an m-cable platform with all m cables taut: N = 7 + m unknowns
/// (x, q, lambda), N1 = N + 1 homogeneous coordinates.
#[derive(Clone, Copy, Debug, Default)]
pub struct TautCables<const M: usize>;

impl<const M: usize> FlatParameters for Params<M> {
    fn to_flat(&self) -> Vec<C> {
        Params::to_flat(self)
    }

    fn from_flat(v: &[C]) -> Option<Self> {
        (v.len() == Params::<M>::LEN).then(|| Params::from_flat(v))
    }
}

impl<const M: usize, const N: usize, const N1: usize> System<N, N1> for TautCables<M> {
    type Params = Params<M>;
    type Coefficients<Q: Copy> = RingParams<Q, M>;
    type Symmetry = QuaternionSign;
    type Expansion<'a> = ResidualExpansion<M, N1>;

    fn coefficients<Q: Copy>(&self, p: &Params<M>, dp: &Params<M>, make: impl Fn(C, C) -> Q) -> RingParams<Q, M> {
        p.coefficients(dp, make)
    }

    fn equations<T: Ring + Mul<Q, Output = T>, Q: Copy>(&self, w: &[T; N1], p: &RingParams<Q, M>) -> [T; N1] {
        model::homogeneous_equations_on::<T, Q, M, N1>(w, p)
    }

    fn affine_jacobian_on<T: Ring + Mul<C, Output = T>>(&self, z: &[T; N], p: &RingParams<C, M>) -> [[T; N]; N] {
        model::affine_jacobian_on::<T, M, N>(z, p)
    }

    fn relative_residual(&self, z: &SVector<C, N>, p: &Params<M>) -> f64 {
        model::relative_residual::<M, N>(z, p)
    }

    /// The force-to-length ratios: the force and moment balances are linear in them, the
    /// unit quaternion and the cable lengths free of them.
    fn linear_unknowns(&self) -> Option<LinearUnknowns<N>> {
        Some(LinearUnknowns {
            unknowns: 7..7 + M,
            in_equation: std::array::from_fn(|k| k > M),
        })
    }

    fn random_point(&self, rng: &mut ChaCha8Rng) -> Params<M> {
        super::random::random_params::<M>(rng)
    }

    fn expansion(&self, patch: &SVector<C, N1>, moving: RingParams<Affine, M>) -> ResidualExpansion<M, N1> {
        ResidualExpansion::new(patch, moving)
    }

    fn homogeneous_residual_and_jacobian(
        &self,
        w: &SVector<C, N1>,
        p: &Params<M>,
        patch: &SVector<C, N1>,
    ) -> (SVector<C, N1>, SMatrix<C, N1, N1>) {
        model::homogeneous_residual_and_jacobian::<M, N1>(w, p, patch)
    }

    fn homogeneous_residual_and_jacobian_into(
        &self,
        w: &SVector<C, N1>,
        p: &Params<M>,
        patch: &SVector<C, N1>,
        f: &mut SVector<C, N1>,
        jac: &mut SMatrix<C, N1, N1>,
    ) {
        model::homogeneous_residual_and_jacobian_into::<M, N1, true>(w, p, patch, f, jac)
    }

    fn jacobian_layout(&self) -> Layout<N1> {
        model::solver_layout::<M, N1>()
    }

    fn factorise_jacobian(&self, lu: &mut Lu<N1>) -> bool {
        lu.factorise_sparse_in_place::<M, { model::TENSION_ROWS }>()
    }

    fn homogeneous_parameter_derivative(&self, w: &SVector<C, N1>, p: &Params<M>, dp: &Params<M>) -> SVector<C, N1> {
        model::homogeneous_parameter_derivative::<M, N1>(w, p, dp)
    }

    fn residual_and_jacobian(&self, z: &SVector<C, N>, p: &Params<M>) -> (SVector<C, N>, SMatrix<C, N, N>) {
        model::residual_and_jacobian::<M, N>(z, p)
    }
}
