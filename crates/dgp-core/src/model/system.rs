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

/// The factor by which the load's arm may grow along one leg of a parameter homotopy.
const ARM_LEG_GROWTH: f64 = 10.0;
/// Phases of the waypoints: successive multiples of the golden angle never repeat.
const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

/// The system of an m-cable platform with all m cables taut: N = 7 + m unknowns
/// (x, q, lambda), N1 = N + 1 homogeneous coordinates.
#[derive(Clone, Copy, Debug, Default)]
pub struct TautCables<const M: usize>;

impl<const M: usize> FlatParameters for Params<M> {
    fn to_flat(&self) -> Vec<C> {
        Params::to_flat(self)
    }

    fn from_flat(v: &[C]) -> Option<Self> {
        Params::<M>::fits_flat(v.len()).then(|| Params::from_flat(v))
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

    /// q.q - s^2 of degree 2, the cable lengths 4, the force and moment balances 3.
    fn homogeneous_degrees(&self) -> Option<[u32; N]> {
        Some(std::array::from_fn(|k| match k {
            0 => 2,
            k if k <= M => 4,
            _ => 3,
        }))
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

    /// A load's arm that changes by more than `ARM_LEG_GROWTH` (G far from the platform,
    /// while the start systems have it zero) grows through points where only the arm
    /// differs from the far end's parameters, by that factor from one to the next, each
    /// turned by its own complex phase so that no leg runs along real robots.
    fn waypoints(&self, from: &Params<M>, to: &Params<M>) -> Vec<Params<M>> {
        let (near, far, outward) = if from.arm.norm() <= to.arm.norm() {
            (from, to, true)
        } else {
            (to, from, false)
        };
        let (small, big) = (near.arm.norm().max(1.0), far.arm.norm());
        if big <= ARM_LEG_GROWTH * small {
            return Vec::new();
        }
        let legs = (big / small).log(ARM_LEG_GROWTH).ceil() as i32;
        let direction = far.arm / C::from(big);
        let mut points: Vec<Params<M>> = (0..legs)
            .map(|j| {
                let phase = C::from_polar(1.0, 0.7 + GOLDEN_ANGLE * j as f64);
                Params {
                    arm: direction * (phase * small * ARM_LEG_GROWTH.powi(j)),
                    ..far.clone()
                }
            })
            .collect();
        if !outward {
            points.reverse();
        }
        points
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
