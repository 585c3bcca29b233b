//! Coefficient-parameter homotopy F(z; p(t)) = 0 between two parameter points.
//!
//! p(t) = p0 + s(t) (p1 - p0) with the gamma-trick reparameterisation of the thesis
//! (section 4.2.2.2): s(t) = gamma t / (1 + (gamma - 1) t). For a complex gamma the path
//! leaves the real segment, so it avoids the (real codimension-2) discriminant locus with
//! probability one; gamma = 1 gives the straight segment, which is already generic when
//! one end point is a random complex parameter.

use crate::endpoints::canonical;
use crate::model::{self, Params, RingParams};
use crate::expansion::ResidualExpansion;
use crate::extended::{ComplexDD, DualDD};
use crate::extended_newton::{polish_extended, ExtendedSystem};
use crate::linalg::{Layout, Lu};
use crate::series::Affine;
use crate::tracker::{refine, refine_extended, track_pade, Homotopy, PathStatus, TaylorHomotopy, TrackerOptions};
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;

pub struct ParameterHomotopy<const M: usize> {
    start: Params<M>,
    direction: Params<M>,
    gamma: C,
}

impl<const M: usize> ParameterHomotopy<M> {
    pub fn new(start: &Params<M>, target: &Params<M>, gamma: C) -> Self {
        ParameterHomotopy { start: start.clone(), direction: start.delta(target), gamma }
    }

    fn s(&self, t: f64) -> C {
        self.gamma * t / (C::from(1.0) + (self.gamma - 1.0) * t)
    }

    fn ds_dt(&self, t: f64) -> C {
        let den = C::from(1.0) + (self.gamma - 1.0) * t;
        self.gamma / (den * den)
    }

    /// Parameters at path time t.
    pub fn params_at(&self, t: f64) -> Params<M> {
        let s = self.s(t);
        Params {
            a: std::array::from_fn(|i| self.start.a[i] + self.direction.a[i] * s),
            b: std::array::from_fn(|i| self.start.b[i] + self.direction.b[i] * s),
            load: self.start.load + self.direction.load * s,
            r: std::array::from_fn(|i| self.start.r[i] + self.direction.r[i] * s),
        }
    }
}

impl<const M: usize, const N: usize> Homotopy<N> for ParameterHomotopy<M> {
    fn residual_and_jacobian(&self, z: &SVector<C, N>, t: f64) -> (SVector<C, N>, SMatrix<C, N, N>) {
        model::residual_and_jacobian::<M, N>(z, &self.params_at(t))
    }

    fn t_derivative(&self, z: &SVector<C, N>, t: f64) -> SVector<C, N> {
        model::parameter_derivative::<M, N>(z, &self.params_at(t), &self.direction) * self.ds_dt(t)
    }
}

/// The same homotopy on the homogenised system (see `model::homogeneous_residual_and_jacobian`),
/// on the fixed affine patch through the start point.
pub struct ProjectiveParameterHomotopy<const M: usize, const N1: usize> {
    affine: ParameterHomotopy<M>,
    patch: SVector<C, N1>,
}

impl<const M: usize, const N1: usize> ProjectiveParameterHomotopy<M, N1> {
    /// The homotopy from `from` to `to` on the patch through the affine start point z0,
    /// with z0's homogeneous coordinates.
    pub fn through<const N: usize>(from: &Params<M>, to: &Params<M>, gamma: C, z0: &SVector<C, N>) -> (Self, SVector<C, N1>) {
        debug_assert_eq!(N1, N + 1);
        let w0 = SVector::<C, N1>::from_fn(|i, _| if i < N { z0[i] } else { C::from(1.0) });
        let patch = w0.map(|c| c.conj()) * C::from(1.0 / w0.norm_squared());
        (ProjectiveParameterHomotopy { affine: ParameterHomotopy::new(from, to, gamma), patch }, w0)
    }

    /// The parameters at t, moving with s: p(t) + (s - s(t)) dp.
    fn moving_params(&self, t: f64) -> RingParams<Affine, M> {
        RingParams::from_params(&self.affine.params_at(t), &self.affine.direction, |c0, c1| Affine { c0, c1 })
    }
}

impl<const M: usize, const N1: usize> Homotopy<N1> for ProjectiveParameterHomotopy<M, N1> {
    fn residual_and_jacobian(&self, w: &SVector<C, N1>, t: f64) -> (SVector<C, N1>, SMatrix<C, N1, N1>) {
        model::homogeneous_residual_and_jacobian::<M, N1>(w, &self.affine.params_at(t), &self.patch)
    }

    fn residual_and_jacobian_into(&self, w: &SVector<C, N1>, t: f64, f: &mut SVector<C, N1>, jac: &mut SMatrix<C, N1, N1>) {
        model::homogeneous_residual_and_jacobian_into::<M, N1, true>(w, &self.affine.params_at(t), &self.patch, f, jac)
    }

    fn jacobian_layout(&self) -> Layout<N1> {
        model::solver_layout::<M, N1>()
    }

    fn factorise_jacobian(&self, lu: &mut Lu<N1>) -> bool {
        lu.factorise_sparse_in_place::<M, { model::TENSION_ROWS }>()
    }

    fn t_derivative(&self, w: &SVector<C, N1>, t: f64) -> SVector<C, N1> {
        model::homogeneous_parameter_derivative::<M, N1>(w, &self.affine.params_at(t), &self.affine.direction)
            * self.affine.ds_dt(t)
    }

    /// The same formula on double-double numbers (the parameters at t stay doubles).
    fn extended_residual(&self, w: &SVector<C, N1>, t: f64) -> Option<SVector<C, N1>> {
        let p = self.affine.params_at(t);
        let ring = RingParams::from_params(&p, &p, |c, _| c);
        let wide: [ComplexDD; N1] = std::array::from_fn(|i| ComplexDD::new(w[i]));
        let f = model::homogeneous_residual_on::<ComplexDD, C, M, N1>(&wide, &ring, &self.patch);
        Some(SVector::from_fn(|i, _| f[i].to_c()))
    }
}

/// The system in double-double arithmetic throughout, by dual numbers on the same formula.
impl<const M: usize, const N1: usize> ExtendedSystem<N1> for ProjectiveParameterHomotopy<M, N1> {
    fn extended_system(&self, w: &[ComplexDD; N1], t: f64) -> ([ComplexDD; N1], [[ComplexDD; N1]; N1]) {
        let p = self.affine.params_at(t);
        let zero = ComplexDD::new(C::new(0.0, 0.0));
        let fixed = RingParams::from_params(&p, &p, |c0, _| Affine { c0, c1: C::new(0.0, 0.0) });
        let mut f = [zero; N1];
        let jac = std::array::from_fn(|k| {
            let along: [DualDD; N1] = std::array::from_fn(|i| DualDD { v: w[i], d: if i == k { ComplexDD::new(C::new(1.0, 0.0)) } else { zero } });
            let column = model::homogeneous_residual_on::<DualDD, Affine, M, N1>(&along, &fixed, &self.patch);
            if k == 0 {
                f = column.map(|c| c.v);
            }
            column.map(|c| c.d)
        });
        (f, jac)
    }
}

/// Paths are expanded in s, in which the parameters move linearly.
impl<const M: usize, const N1: usize> TaylorHomotopy<N1> for ProjectiveParameterHomotopy<M, N1> {
    type Expansion = ResidualExpansion<M, N1>;

    fn new_expansion(&self) -> ResidualExpansion<M, N1> {
        ResidualExpansion::new(&self.patch, self.moving_params(0.0))
    }

    fn expand_at(&self, expansion: &mut ResidualExpansion<M, N1>, w: &SVector<C, N1>, t: f64) {
        expansion.restart(w, self.moving_params(t));
    }

    fn local_step(&self, t: f64, dt: f64) -> C {
        self.affine.s(t + dt) - self.affine.s(t)
    }
}

/// Below this |s| / |w| an end point is at infinity.
const AT_INFINITY: f64 = 1e-10;
/// Below this |s| / |w| (|G| over a thousand times the robot's size) a finite end point is
/// polished in double-double arithmetic.
const NEAR_INFINITY: f64 = 1e-3;

/// A path that fails this close to its end may be finished by Newton's method at t = 1:
/// near an ill-conditioned end point the corrector cannot meet the tracking tolerance, but
/// the end point itself is still a regular solution.
const FINISH_BY_NEWTON_AFTER: f64 = 0.9;

/// Largest relative residual accepted for an end point that Newton's method finished after
/// the tracker stalled.
const END_RESIDUAL: f64 = 1e-9;
/// The same for an end point the tracker reached: that path cannot have left its solution,
/// so only rounding limits the residual, which is ~1e-9 at the huge, ill-conditioned
/// solutions (|G| ~ 1e4 times the robot's size) of some robots.
pub const TRACKED_END_RESIDUAL: f64 = 1e-8;
/// Relative residual that Newton's method in double precision reaches at a well-conditioned
/// solution (the residuals seen there are 1e-16 to 1e-15).
const ROUNDING_RESIDUAL: f64 = 1e-13;

/// How one leg of a path ended.
#[derive(Clone, Debug)]
pub enum LegEnd<const N: usize> {
    /// A finite end point, Newton-refined in affine coordinates.
    Finite(SVector<C, N>),
    /// The path reached (or stalled next to) the hyperplane at infinity: |s| / |w| at its end.
    AtInfinity(f64),
    /// The tracker stopped at time t, or the end point failed the residual test; with |s| / |w|
    /// where it stopped.
    Failed { t: f64, status: PathStatus, residual: f64, at_infinity: f64 },
}

/// Track z0 from `from` to `to` in projective coordinates on the patch through z0.
pub fn track_leg<const M: usize, const N: usize, const N1: usize>(
    from: &Params<M>,
    to: &Params<M>,
    gamma: C,
    z0: &SVector<C, N>,
    opts: &TrackerOptions,
) -> LegEnd<N> {
    let (h, w0) = ProjectiveParameterHomotopy::<M, N1>::through(from, to, gamma, z0);
    let res = track_pade(&h, w0, opts);
    let finished = res.status == PathStatus::Success || res.t >= FINISH_BY_NEWTON_AFTER;
    let at_infinity = res.z[N].norm() / res.z.norm();
    if !finished {
        return LegEnd::Failed { t: res.t, status: res.status, residual: f64::NAN, at_infinity };
    }
    if at_infinity < AT_INFINITY {
        return LegEnd::AtInfinity(at_infinity);
    }
    let affine = |w: &SVector<C, N1>| SVector::<C, N>::from_fn(|i, _| w[i] / w[N]);
    // Near infinity the Jacobian may be too ill-conditioned for double precision (see
    // `extended_newton`): the end point is polished with double-double Newton steps and kept
    // as it is, since affine Newton steps in double precision would move it by rounding; its
    // double-precision residual is only rounding-limited.
    let near_infinity = res.extended || at_infinity < NEAR_INFINITY;
    let polished = if near_infinity { polish_extended(&h, &res.z, 1.0) } else { None };
    let (mut refined, bound) = match polished {
        Some(w) => (affine(&w), TRACKED_END_RESIDUAL),
        // Double precision ran out on the way: extended residuals at least.
        None if res.extended => (affine(&refine_extended(&h, res.z, 1.0, 30).0), TRACKED_END_RESIDUAL),
        None => {
            // A path that stalled is finished by Newton's method at t = 1, first on the
            // projective system (well conditioned near infinity, where such paths end), then
            // on the affine one.
            let tracked = res.status == PathStatus::Success;
            let w = if tracked { res.z } else { refine(&h, res.z, 1.0, 30).0 };
            let iterations = if tracked { 4 } else { 30 };
            (refine(&h.affine, affine(&w), 1.0, iterations).0, if tracked { TRACKED_END_RESIDUAL } else { END_RESIDUAL })
        }
    };
    let mut residual = model::relative_residual::<M, N>(&refined, to);
    if residual > ROUNDING_RESIDUAL && polished.is_none() {
        // A finite end point that Newton's method in double precision could not bring to
        // rounding level is ill-conditioned (condition numbers of 1e15 at solutions with
        // tensions ~1e4 times the load, next to a robot whose cables can all be parallel):
        // its double-precision steps are noise, which left a real solution with an imaginary
        // part of 1e-9, taken for complex, or two end points of one solution too far apart
        // to be merged. Double-double Newton steps polish it where they converge, as near
        // infinity; elsewhere the point is kept as it was (rejecting it lost that real
        // solution of some solves, when every path to it stopped outside the region where
        // the double-double steps contract).
        let w = SVector::<C, N1>::from_fn(|i, _| if i < N { refined[i] } else { C::from(1.0) });
        let on_patch = w / h.patch.dot(&w);    // on the patch: patch . w = 1
        if let Some(w) = polish_extended(&h, &on_patch, 1.0) {
            refined = affine(&w);
            residual = model::relative_residual::<M, N>(&refined, to);
        }
    }
    if residual > bound {
        return LegEnd::Failed { t: res.t, status: res.status, residual, at_infinity };
    }
    LegEnd::Finite(refined)
}

/// Track a solution z0 at `chain[0]` through the chain of parameter points, in projective
/// coordinates, and return the end point at the last one, Newton-refined in affine
/// coordinates with q of canonical sign. None when a leg fails or ends at infinity.
pub fn track_through<const M: usize, const N: usize, const N1: usize>(
    chain: &[&Params<M>],
    gamma: C,
    z0: SVector<C, N>,
    opts: &TrackerOptions,
) -> Option<SVector<C, N>> {
    let mut z = z0;
    for leg in chain.windows(2) {
        match track_leg::<M, N, N1>(leg[0], leg[1], gamma, &z, opts) {
            LegEnd::Finite(end) => z = end,
            _ => return None,
        }
    }
    Some(canonical(&z))
}
