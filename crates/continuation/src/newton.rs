//! Newton's method, written once: the iteration and its stopping rules, for any arithmetic
//! (complex doubles, double-double, real vectors) and any evaluation (affine, projective,
//! a chart, a homotopy at fixed t). The caller gives the update x -> dx (the solve of
//! J dx = -F, None when J is singular) and the rules; the result says how the iteration
//! ended, with the sizes of its updates (the accuracy reached and the contraction).

use crate::numbers::double_double::ComplexDD;
use nalgebra::{DVector, SVector};
use num_complex::Complex64 as C;

/// A point Newton's method moves: an update is added to it, and both have a size (a norm).
pub trait Iterate: Clone {
    fn plus(&self, update: &Self) -> Self;
    fn size(&self) -> f64;
}

impl<const N: usize> Iterate for SVector<C, N> {
    fn plus(&self, update: &Self) -> Self {
        self + update
    }
    fn size(&self) -> f64 {
        self.norm()
    }
}

impl<const N: usize> Iterate for [ComplexDD; N] {
    fn plus(&self, update: &Self) -> Self {
        std::array::from_fn(|i| self[i] + update[i])
    }
    fn size(&self) -> f64 {
        self.iter().map(|c| c.to_c().norm_sqr()).sum::<f64>().sqrt()
    }
}

/// Real vectors, with the largest entry's magnitude as their size (the max norm).
impl Iterate for DVector<f64> {
    fn plus(&self, update: &Self) -> Self {
        self + update
    }
    fn size(&self) -> f64 {
        self.amax()
    }
}

/// What an update's size is measured against.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measure {
    /// |dx| / |x|.
    Relative,
    /// |dx| / (1 + |x|): relative for large points, absolute near zero.
    Mixed,
    /// |dx| / scale, a fixed scale (the start's size).
    Absolute(f64),
}

/// When an iteration stops, and how.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rules {
    pub max_iterations: usize,
    /// An update (measured) below this: converged.
    pub tolerance: f64,
    pub measure: Measure,
    /// Also converged when quadratic convergence puts the next update (size^3 / previous^2)
    /// below this: it would move the point by rounding only.
    pub quadratic_stop: Option<f64>,
    /// A first update above this: the start is too far from a root.
    pub max_first_update: f64,
    /// Any update above this: diverging.
    pub max_update: f64,
    /// From update `contraction_from` on (the second, usually), each must be at most this
    /// fraction of the one before (None: a slower update is only a stall, and the iteration
    /// goes on).
    pub contraction: Option<f64>,
    pub contraction_from: usize,
    /// An update from `contraction_from` on that stops contracting (more than a quarter of
    /// the one before, or the `contraction` fraction) where it or the one before is below
    /// this is the evaluation's rounding noise: converged as far as the arithmetic allows.
    pub noise_floor: f64,
}

impl Rules {
    /// `max_iterations` to reach `tolerance` in the given measure, and nothing else asked.
    pub const fn plain(max_iterations: usize, tolerance: f64, measure: Measure) -> Self {
        Rules {
            max_iterations,
            tolerance,
            measure,
            quadratic_stop: None,
            max_first_update: f64::INFINITY,
            max_update: f64::INFINITY,
            contraction: None,
            contraction_from: 2,
            noise_floor: 0.0,
        }
    }
}

/// How the iteration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Code {
    /// An update below the tolerance (or predicted below it).
    Converged,
    /// Updates stopped contracting at the evaluation's noise.
    AtNoise,
    /// The Jacobian was singular.
    Singular,
    /// An update was not finite.
    NotFinite,
    /// The first update was too large.
    TooFar,
    /// An update exceeded `max_update`.
    Diverged,
    /// An update did not contract as `contraction` asks.
    NotContracting,
    /// The iterations ran out first.
    MaxIterations,
}

/// The end of an iteration: the last point, how it ended, and the (measured) sizes of the
/// first and last updates and the last ratio of two updates.
#[derive(Clone, Debug)]
pub struct Outcome<V> {
    pub point: V,
    pub code: Code,
    pub iterations: usize,
    pub first_update: f64,
    pub last_update: f64,
    pub contraction: f64,
}

impl<V> Outcome<V> {
    /// Converged to a tolerance or to the noise floor.
    pub fn converged(&self) -> bool {
        matches!(self.code, Code::Converged | Code::AtNoise)
    }

    /// The point, when converged.
    pub fn converged_point(self) -> Option<V> {
        self.converged().then_some(self.point)
    }
}

/// Newton's method from x0 with the updates `update(x)` (None: singular Jacobian).
pub fn newton<V: Iterate>(x0: V, rules: &Rules, mut update: impl FnMut(&V) -> Option<V>) -> Outcome<V> {
    let mut outcome = Outcome {
        point: x0,
        code: Code::MaxIterations,
        iterations: 0,
        first_update: f64::NAN,
        last_update: f64::INFINITY,
        contraction: f64::NAN,
    };
    let mut previous = f64::INFINITY;
    for k in 1..=rules.max_iterations {
        outcome.iterations = k;
        let Some(dx) = update(&outcome.point) else {
            outcome.code = Code::Singular;
            return outcome;
        };
        let step = dx.size();
        if !step.is_finite() {
            // the point stays the last finite iterate
            outcome.code = Code::NotFinite;
            return outcome;
        }
        outcome.point = outcome.point.plus(&dx);
        let size = match rules.measure {
            Measure::Relative => step / outcome.point.size(),
            Measure::Mixed => step / (1.0 + outcome.point.size()),
            Measure::Absolute(scale) => step / scale,
        };
        outcome.last_update = size;
        if k == 1 {
            outcome.first_update = size;
        } else {
            outcome.contraction = size / previous;
        }
        let stalled = k > 1 && size > rules.contraction.unwrap_or(0.25) * previous;
        let checked = k >= rules.contraction_from;
        let code = if !size.is_finite() {
            Some(Code::NotFinite)
        } else if k == 1 && size > rules.max_first_update {
            Some(Code::TooFar)
        } else if size > rules.max_update {
            Some(Code::Diverged)
        } else if stalled && checked && size.min(previous) <= rules.noise_floor {
            Some(Code::AtNoise)
        } else if stalled && checked && rules.contraction.is_some() {
            Some(Code::NotContracting)
        } else if size < rules.tolerance
            || rules
                .quadratic_stop
                .is_some_and(|tolerance| k > 1 && size * size * size < tolerance * previous * previous)
        {
            Some(Code::Converged)
        } else {
            None
        };
        if let Some(code) = code {
            outcome.code = code;
            return outcome;
        }
        previous = size;
    }
    outcome
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Newton on x^2 = 2 (one unknown, complex): quadratic convergence to sqrt 2.
    fn square_root_update(x: &SVector<C, 1>) -> Option<SVector<C, 1>> {
        (x[0].norm() > 0.0).then(|| SVector::from([-(x[0] * x[0] - 2.0) / (x[0] * 2.0)]))
    }

    #[test]
    fn converges_quadratically_to_the_root() {
        let rules = Rules {
            quadratic_stop: Some(1e-15),
            ..Rules::plain(20, 1e-15, Measure::Relative)
        };
        let out = newton(SVector::from([C::new(1.0, 0.0)]), &rules, square_root_update);
        assert_eq!(out.code, Code::Converged);
        assert!((out.point[0].re - 2f64.sqrt()).abs() < 1e-15);
        assert!(out.iterations <= 6, "{} iterations", out.iterations);
        assert!((out.first_update - 0.5 / 1.5).abs() < 1e-15);
    }

    #[test]
    fn a_singular_start_a_far_start_and_no_contraction_are_told_apart() {
        let rules = Rules::plain(20, 1e-15, Measure::Relative);
        let zero = newton(SVector::from([C::new(0.0, 0.0)]), &rules, square_root_update);
        assert_eq!(zero.code, Code::Singular);
        let far = Rules {
            max_first_update: 1e-3,
            ..rules
        };
        assert_eq!(
            newton(SVector::from([C::new(1.0, 0.0)]), &far, square_root_update).code,
            Code::TooFar
        );
        // x^2 = -1 from a real start: the real iterates never converge (chaotic), so
        // an update soon fails to contract
        let strict = Rules {
            contraction: Some(0.5),
            ..rules
        };
        let out = newton(SVector::from([C::new(0.3, 0.0)]), &strict, |x| {
            Some(SVector::from([-(x[0] * x[0] + 1.0) / (x[0] * 2.0)]))
        });
        assert_eq!(out.code, Code::NotContracting);
        assert!(out.contraction > 0.5);
    }

    /// Updates of the given sizes, one per iteration, from a point of size 1.
    fn updates_of(sizes: &[f64]) -> impl FnMut(&SVector<C, 1>) -> Option<SVector<C, 1>> + '_ {
        let mut k = 0;
        move |_| {
            k += 1;
            Some(SVector::from([C::new(sizes[(k - 1).min(sizes.len() - 1)], 0.0)]))
        }
    }

    #[test]
    fn a_second_update_that_overshoots_is_judged_from_contraction_from_on() {
        // at an ill-conditioned point: the second update as large as the first, then
        // quadratic convergence
        let sizes = [2e-8, 2.1e-8, 4.7e-15, 2.8e-21, 1e-30];
        let rules = Rules {
            quadratic_stop: Some(1e-18),
            contraction: Some(0.25),
            noise_floor: 1e-7,
            ..Rules::plain(5, 1e-18, Measure::Absolute(1.0))
        };
        // judged on the second update: taken as noise, unconverged after two iterations
        let early = newton(SVector::from([C::new(1.0, 0.0)]), &rules, updates_of(&sizes));
        assert_eq!((early.code, early.iterations), (Code::AtNoise, 2));
        let late = Rules {
            contraction_from: 3,
            ..rules
        };
        let out = newton(SVector::from([C::new(1.0, 0.0)]), &late, updates_of(&sizes));
        assert_eq!((out.code, out.iterations), (Code::Converged, 3));
        // above the noise floor the early rule rejects it
        let big = [2e-6, 2.1e-6, 4.7e-11, 2.8e-21, 1e-30];
        let early = newton(SVector::from([C::new(1.0, 0.0)]), &rules, updates_of(&big));
        assert_eq!(early.code, Code::NotContracting);
        let out = newton(SVector::from([C::new(1.0, 0.0)]), &late, updates_of(&big));
        assert_eq!(out.code, Code::Converged);
    }

    #[test]
    fn updates_that_stall_at_the_noise_floor_count_as_converged() {
        // an update that halves until 1e-12, then stays there: noise
        let rules = Rules {
            noise_floor: 1e-10,
            ..Rules::plain(60, 1e-20, Measure::Absolute(1.0))
        };
        let mut size: f64 = 1e-3;
        let out = newton(SVector::from([C::new(0.0, 0.0)]), &rules, |_| {
            size = (size * 0.1).max(1e-12);
            Some(SVector::from([C::new(size, 0.0)]))
        });
        assert_eq!(out.code, Code::AtNoise);
        assert!(out.converged() && out.last_update == 1e-12);
        // the same stall above the floor, with contraction asked: a failure
        let strict = Rules {
            noise_floor: 1e-14,
            contraction: Some(0.25),
            ..rules
        };
        let mut size: f64 = 1e-3;
        let out = newton(SVector::from([C::new(0.0, 0.0)]), &strict, |_| {
            size = (size * 0.1).max(1e-12);
            Some(SVector::from([C::new(size, 0.0)]))
        });
        assert_eq!(out.code, Code::NotContracting);
        assert!(out.converged_point().is_none());
    }
}
