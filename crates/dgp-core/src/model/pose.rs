//! Comparing and classifying solution vectors of the quaternion model.
//!
//! q and -q are the same pose, so a solution is brought to a canonical sign before it is
//! compared, stored or reported: the symmetry `QuaternionSign` of the continuation engine,
//! for every system whose unknowns 3..7 are a quaternion (the DGP and the spatial IGPs).

use continuation::endpoints::{self, SolutionSet, Symmetry};
use nalgebra::SVector;
use num_complex::Complex64 as C;

pub use continuation::endpoints::{REAL_TOLERANCE, SAME_SOLUTION_TOLERANCE};

/// Fixed generic weights: the sign of q is chosen so that Re(w . q) >= 0.
const SIGN_WEIGHTS: [f64; 4] = [0.817, 0.433, 0.291, 0.237];

/// z ~ z with q negated (unknowns 3..7).
pub struct QuaternionSign;

impl<const N: usize> Symmetry<N> for QuaternionSign {
    fn canonical(z: &SVector<C, N>) -> SVector<C, N> {
        let s: f64 = (0..4).map(|k| SIGN_WEIGHTS[k] * z[3 + k].re).sum();
        if s < 0.0 {
            flip_quaternion(z)
        } else {
            *z
        }
    }

    fn image(z: &SVector<C, N>) -> SVector<C, N> {
        flip_quaternion(z)
    }

    fn fixes(k: usize) -> bool {
        !(3..7).contains(&k)
    }
}

/// Distinct poses, found by a window of sort keys.
pub type PoseSet<const N: usize> = SolutionSet<N, QuaternionSign>;

pub fn flip_quaternion<const N: usize>(z: &SVector<C, N>) -> SVector<C, N> {
    let mut w = *z;
    for k in 3..7 {
        w[k] = -w[k];
    }
    w
}

pub fn canonical<const N: usize>(z: &SVector<C, N>) -> SVector<C, N> {
    <QuaternionSign as Symmetry<N>>::canonical(z)
}

/// Distance between two solutions as poses (q ~ -q), relative to their size.
pub fn pose_distance<const N: usize>(u: &SVector<C, N>, v: &SVector<C, N>) -> f64 {
    endpoints::distance::<QuaternionSign, N>(u, v)
}

pub fn same_solution<const N: usize>(u: &SVector<C, N>, v: &SVector<C, N>) -> bool {
    endpoints::same_solution::<QuaternionSign, N>(u, v)
}

pub fn is_real<const N: usize>(z: &SVector<C, N>) -> bool {
    endpoints::is_real::<QuaternionSign, N>(z)
}

/// Index of the first earlier point equal to each point (itself when it is new).
pub fn first_occurrence<const N: usize>(points: &[SVector<C, N>]) -> Vec<usize> {
    endpoints::first_occurrence::<QuaternionSign, N>(points)
}
