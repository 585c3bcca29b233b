//! The power series of a system along a path, from its generic formula on truncated series:
//! the Pade predictor's expansion for any `System`.
//!
//! The coefficient of u^k of H(x_0 + .. + x_{k-1} u^{k-1}) is the formula evaluated on
//! series of k + 1 terms, the parameters moving as p + u dp. Each order recomputes the lower
//! coefficients of every intermediate quantity; a system whose paths are tracked often may
//! keep them instead (an expansion of its own that the generic one is the reference for).

use crate::numbers::series::{Affine, Series};
use crate::system::{residual_on, PathExpansion, System, SystemExpansion};
use nalgebra::SVector;
use num_complex::Complex64 as C;

/// Coefficients kept: x_0..x_4, for the Pade approximant of type (3, 1).
pub const ORDERS: usize = 5;

pub struct SeriesExpansion<'a, S: System<N, N1> + ?Sized, const N: usize, const N1: usize> {
    system: &'a S,
    patch: SVector<C, N1>,
    moving: S::Coefficients<Affine>,
    x: [SVector<C, N1>; ORDERS],
    known: usize,
}

impl<'a, S: System<N, N1> + ?Sized, const N: usize, const N1: usize> SeriesExpansion<'a, S, N, N1> {
    pub fn new(system: &'a S, patch: &SVector<C, N1>, moving: S::Coefficients<Affine>) -> Self {
        SeriesExpansion {
            system,
            patch: *patch,
            moving,
            x: [SVector::zeros(); ORDERS],
            known: 0,
        }
    }

    /// Coefficient K - 1 of the residual on series of K terms, with the known coefficients.
    fn top_coefficient<const K: usize>(&self) -> SVector<C, N1> {
        let w: [Series<K>; N1] = std::array::from_fn(|i| {
            Series(std::array::from_fn(|k| {
                if k < self.known {
                    self.x[k][i]
                } else {
                    C::new(0.0, 0.0)
                }
            }))
        });
        let f = residual_on(self.system, &w, &self.moving, &self.patch);
        SVector::from_fn(|r, _| f[r].0[K - 1])
    }
}

impl<'a, S: System<N, N1> + ?Sized, const N: usize, const N1: usize> PathExpansion<N1>
    for SeriesExpansion<'a, S, N, N1>
{
    fn next_residual(&mut self) -> SVector<C, N1> {
        match self.known {
            1 => self.top_coefficient::<2>(),
            2 => self.top_coefficient::<3>(),
            3 => self.top_coefficient::<4>(),
            4 => self.top_coefficient::<5>(),
            k => panic!("expansion to order {k}: at most {} coefficients are kept", ORDERS),
        }
    }

    fn push(&mut self, x: &SVector<C, N1>) {
        self.x[self.known] = *x;
        self.known += 1;
    }
}

impl<'a, S: System<N, N1> + ?Sized, const N: usize, const N1: usize> SystemExpansion<N1, S::Coefficients<Affine>>
    for SeriesExpansion<'a, S, N, N1>
{
    fn restart(&mut self, w: &SVector<C, N1>, moving: S::Coefficients<Affine>) {
        self.x[0] = *w;
        self.known = 1;
        self.moving = moving;
    }
}
