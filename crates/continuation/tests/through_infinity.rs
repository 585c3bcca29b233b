//! Two roots that are neighbours through infinity: l x = 1, x^2 = d, whose roots
//! (x, l) = (+-sqrt(d), +-1 / sqrt(d)) are 2 / sqrt(d) apart in affine coordinates but
//! straddle mu = 0 at distance ~2 sqrt(d) in the chart l = l^ / mu of the unknown l, which
//! both equations hold with degree at most one. `clusters::roots_near` finds the second from
//! the first there, and only there (the same system without its linear unknowns does not).

use continuation::clusters::roots_near;
use continuation::endpoints::NoSymmetry;
use continuation::expansion::SeriesExpansion;
use continuation::numbers::series::Affine;
use continuation::numbers::Ring;
use continuation::system::{LinearUnknowns, Parameters, System};
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::ops::Mul;

#[derive(Clone, Debug)]
struct D(C);

impl Parameters for D {
    fn shifted(&self, dp: &Self, s: C) -> Self {
        D(self.0 + dp.0 * s)
    }
    fn delta(&self, to: &Self) -> Self {
        D(to.0 - self.0)
    }
}

/// The system; `declared`: whether it declares l as a linear unknown.
struct Reciprocal {
    declared: bool,
}

impl System<2, 3> for Reciprocal {
    type Params = D;
    type Coefficients<Q: Copy> = Q;
    type Symmetry = NoSymmetry;
    type Expansion<'a> = SeriesExpansion<'a, Self, 2, 3>;

    fn coefficients<Q: Copy>(&self, p: &D, dp: &D, make: impl Fn(C, C) -> Q) -> Q {
        make(p.0, dp.0)
    }

    fn equations<T: Ring + Mul<Q, Output = T>, Q: Copy>(&self, w: &[T; 3], d: &Q) -> [T; 3] {
        let (x, l, s) = (w[0], w[1], w[2]);
        [l * x - s * s, x * x - s * s * *d, T::constant(C::new(0.0, 0.0))]
    }

    fn relative_residual(&self, z: &SVector<C, 2>, p: &D) -> f64 {
        let (x, l) = (z[0], z[1]);
        ((l * x - 1.0).norm() / (l.norm() * x.norm() + 1.0))
            .max((x * x - p.0).norm() / (x.norm_sqr() + p.0.norm()).max(1e-300))
    }

    fn random_point(&self, rng: &mut ChaCha8Rng) -> D {
        D(C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)))
    }

    fn linear_unknowns(&self) -> Option<LinearUnknowns<2>> {
        self.declared.then_some(LinearUnknowns {
            unknowns: 1..2,
            in_equation: [true, false],
        })
    }

    fn expansion<'a>(&'a self, patch: &SVector<C, 3>, moving: Affine) -> SeriesExpansion<'a, Self, 2, 3> {
        SeriesExpansion::new(self, patch, moving)
    }
}

#[test]
fn the_neighbour_through_infinity_is_found_in_the_chart_of_the_linear_unknowns() {
    for root in [1e-4, 1e-6, 1e-8] {
        let d = D(C::new(root * root, 0.0));
        let a = SVector::from([C::new(root, 0.0), C::new(1.0 / root, 0.0)]);
        let b = -a;
        let near =
            |roots: &[SVector<C, 2>], z: &SVector<C, 2>| roots.iter().any(|r| (r - z).norm() <= 1e-12 * z.norm());
        let found = roots_near(&Reciprocal { declared: true }, &a, &d);
        assert!(near(&found, &a) && near(&found, &b), "root {root:e}: {found:?}");
        let affine_only = roots_near(&Reciprocal { declared: false }, &a, &d);
        assert!(
            near(&affine_only, &a) && !near(&affine_only, &b),
            "root {root:e}: {affine_only:?}"
        );
    }
}
