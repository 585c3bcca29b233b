//! Generic tools for a parametrised square polynomial system F(z; p) = 0: projective
//! parameter homotopy, monodromy from a seed pair, and the solve at a target parameter point
//! with re-tracking. The inverse problems (`igp`) are built on them; each family supplies
//! its equations, their degrees, and how to draw random parameters and seed pairs.

use crate::tracker::{refine, track, Homotopy, PathStatus, TrackerOptions};
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// A family of square systems in N unknowns over a parameter space `P`.
pub trait Family<const N: usize>: Sync {
    type P: Clone + Send + Sync;

    /// Total degree of each equation in the unknowns (used to homogenise).
    fn degrees(&self) -> [i32; N];
    fn residual_and_jacobian(&self, z: &SVector<C, N>, p: &Self::P) -> (SVector<C, N>, SMatrix<C, N, N>);
    /// Derivative of the residual along the parameter direction `dp`.
    fn parameter_derivative(&self, z: &SVector<C, N>, p: &Self::P, dp: &Self::P) -> SVector<C, N>;
    /// `p + s dp`.
    fn shifted(&self, p: &Self::P, dp: &Self::P, s: C) -> Self::P;
    /// `p1 - p0`, as `p1 + (-1) p0` (exact: the product by -1 only flips signs).
    fn delta(&self, p0: &Self::P, p1: &Self::P) -> Self::P {
        self.shifted(p1, p0, C::from(-1.0))
    }
    /// Largest residual, each equation relative to the size of its terms.
    fn relative_residual(&self, z: &SVector<C, N>, p: &Self::P) -> f64;
    /// A random complex parameter point (for monodromy loops and detours).
    fn random_point(&self, rng: &mut ChaCha8Rng) -> Self::P;
    /// A random parameter point together with one solution of it.
    fn seed(&self, rng: &mut ChaCha8Rng) -> (Self::P, SVector<C, N>);
    /// Representative of a solution's class (e.g. the sign of a quaternion).
    fn canonical(&self, z: &SVector<C, N>) -> SVector<C, N> {
        *z
    }
}

/// Relative distance below which two end points are the same solution.
pub const SAME_SOLUTION: f64 = 1e-6;

fn same<const N: usize>(u: &SVector<C, N>, v: &SVector<C, N>) -> bool {
    (u - v).norm() < SAME_SOLUTION * (1.0 + u.norm().max(v.norm()))
}

/// p(t) = p0 + s(t) (p1 - p0) with the gamma trick s(t) = gamma t / (1 + (gamma - 1) t), in
/// projective coordinates w = (z s, s) on the fixed patch `patch . w = 1`: equation k is
/// s^d_k F_k(w / s), so paths that run off to infinity stay bounded.
struct Projective<'a, F: Family<N>, const N: usize, const N1: usize> {
    family: &'a F,
    start: F::P,
    direction: F::P,
    gamma: C,
    patch: SVector<C, N1>,
}

impl<'a, F: Family<N>, const N: usize, const N1: usize> Projective<'a, F, N, N1> {
    fn s(&self, t: f64) -> C {
        self.gamma * t / (C::from(1.0) + (self.gamma - 1.0) * t)
    }
    fn ds_dt(&self, t: f64) -> C {
        let den = C::from(1.0) + (self.gamma - 1.0) * t;
        self.gamma / (den * den)
    }
    fn params_at(&self, t: f64) -> F::P {
        self.family.shifted(&self.start, &self.direction, self.s(t))
    }
    fn affine(w: &SVector<C, N1>) -> SVector<C, N> {
        SVector::<C, N>::from_fn(|i, _| w[i] / w[N])
    }
}

impl<'a, F: Family<N>, const N: usize, const N1: usize> Homotopy<N1> for Projective<'a, F, N, N1> {
    fn residual_and_jacobian(&self, w: &SVector<C, N1>, t: f64) -> (SVector<C, N1>, SMatrix<C, N1, N1>) {
        let s = w[N];
        let z = Self::affine(w);
        let (f, j) = self.family.residual_and_jacobian(&z, &self.params_at(t));
        let degrees = self.family.degrees();
        let mut h = SVector::<C, N1>::zeros();
        let mut jac = SMatrix::<C, N1, N1>::zeros();
        for k in 0..N {
            let d = degrees[k];
            let scale = s.powi(d - 1);
            h[k] = f[k] * scale * s;
            let mut euler = f[k] * d as f64;
            for c in 0..N {
                jac[(k, c)] = j[(k, c)] * scale;
                euler -= j[(k, c)] * z[c];
            }
            jac[(k, N)] = euler * scale;
        }
        h[N] = self.patch.dot(w) - 1.0;
        for c in 0..N1 {
            jac[(N, c)] = self.patch[c];
        }
        (h, jac)
    }

    fn t_derivative(&self, w: &SVector<C, N1>, t: f64) -> SVector<C, N1> {
        let s = w[N];
        let z = Self::affine(w);
        let g = self.family.parameter_derivative(&z, &self.params_at(t), &self.direction);
        let degrees = self.family.degrees();
        let ds = self.ds_dt(t);
        SVector::<C, N1>::from_fn(|k, _| if k < N { g[k] * s.powi(degrees[k]) * ds } else { C::from(0.0) })
    }
}

/// The family at one parameter point, for Newton refinement.
struct Fixed<'a, F: Family<N>, const N: usize> {
    family: &'a F,
    p: &'a F::P,
}

impl<'a, F: Family<N>, const N: usize> Homotopy<N> for Fixed<'a, F, N> {
    fn residual_and_jacobian(&self, z: &SVector<C, N>, _t: f64) -> (SVector<C, N>, SMatrix<C, N, N>) {
        self.family.residual_and_jacobian(z, self.p)
    }
    fn t_derivative(&self, _z: &SVector<C, N>, _t: f64) -> SVector<C, N> {
        SVector::zeros()
    }
}

/// Below this |s| / |w| an end point is at infinity.
const AT_INFINITY: f64 = 1e-10;
/// A path that stalls this close to its end is finished by Newton's method at the target.
const FINISH_BY_NEWTON_AFTER: f64 = 0.9;
/// Largest relative residual accepted for an end point.
pub const END_RESIDUAL: f64 = 1e-9;

/// Newton-refine z at p; None unless the residual meets `END_RESIDUAL`.
pub fn refine_at<F: Family<N>, const N: usize>(family: &F, p: &F::P, z: SVector<C, N>, iterations: usize) -> Option<SVector<C, N>> {
    let (refined, _) = refine(&Fixed { family, p }, z, 1.0, iterations);
    (family.relative_residual(&refined, p) <= END_RESIDUAL).then(|| family.canonical(&refined))
}

/// Track z0 from `chain[0]` through the chain of parameter points; the refined canonical
/// end point at the last one, or None when a leg fails or ends at infinity.
pub fn track_through<F: Family<N>, const N: usize, const N1: usize>(
    family: &F,
    chain: &[&F::P],
    gamma: C,
    z0: SVector<C, N>,
    opts: &TrackerOptions,
) -> Option<SVector<C, N>> {
    assert_eq!(N1, N + 1);
    let mut z = z0;
    for leg in chain.windows(2) {
        let w0 = SVector::<C, N1>::from_fn(|i, _| if i < N { z[i] } else { C::from(1.0) });
        let patch = w0.map(|c| c.conj()) * C::from(1.0 / w0.norm_squared());
        let h = Projective::<F, N, N1> { family, start: leg[0].clone(), direction: family.delta(leg[0], leg[1]), gamma, patch };
        let res = track(&h, w0, opts);
        let finished = res.status == PathStatus::Success || res.t >= FINISH_BY_NEWTON_AFTER;
        if !finished || res.z[N].norm() < AT_INFINITY * res.z.norm() {
            return None;
        }
        let iterations = if res.status == PathStatus::Success { 4 } else { 30 };
        z = refine_at(family, leg[1], Projective::<F, N, N1>::affine(&res.z), iterations)?;
    }
    Some(z)
}

fn insert_new<F: Family<N>, const N: usize>(known: &mut Vec<SVector<C, N>>, candidates: impl IntoIterator<Item = SVector<C, N>>) -> usize {
    let before = known.len();
    for z in candidates {
        if !known.iter().any(|k| same(k, &z)) {
            known.push(z);
        }
    }
    known.len() - before
}

/// Every solution at a random base point of the family, by monodromy loops from one seed,
/// stopping after `stall_loops` loops in a row that find nothing new.
pub fn monodromy<F: Family<N>, const N: usize, const N1: usize>(
    family: &F,
    rng: &mut ChaCha8Rng,
    stall_loops: usize,
    max_loops: usize,
    opts: &TrackerOptions,
) -> (F::P, Vec<SVector<C, N>>) {
    let (base, z0) = family.seed(rng);
    let mut known = vec![family.canonical(&z0)];
    let (mut loops, mut stall) = (0, 0);
    while loops < max_loops && stall < stall_loops {
        let p1 = family.random_point(rng);
        let p2 = family.random_point(rng);
        let chain = [&base, &p1, &p2, &base];
        let ends: Vec<Option<SVector<C, N>>> =
            known.par_iter().map(|z| track_through::<F, N, N1>(family, &chain, C::from(1.0), *z, opts)).collect();
        loops += 1;
        let added = insert_new::<F, N>(&mut known, ends.into_iter().flatten());
        stall = if added == 0 { stall + 1 } else { 0 };
    }
    (base, known)
}

fn random_gamma(rng: &mut ChaCha8Rng) -> C {
    C::from_polar(1.0, rng.gen_range(0.0..std::f64::consts::TAU))
}

/// The outcome of tracking a solution set to a target.
pub struct Harvest<const N: usize> {
    pub solutions: Vec<SVector<C, N>>,
    pub paths_tracked: usize,
    pub rounds: usize,
}

/// Track the complete solution set `starts` at `start` to `target`. Round 1 tracks every
/// path; round 2 re-tracks with careful steps the paths that failed or share an end point;
/// further rounds (up to `retries`) go through a random complex point with a new gamma,
/// while fewer than `expected` solutions are known. For a real target the conjugates of the
/// solutions found are solutions too, and are added (after refinement).
#[allow(clippy::too_many_arguments)]
pub fn solve_target<F: Family<N>, const N: usize, const N1: usize>(
    family: &F,
    start: &F::P,
    starts: &[SVector<C, N>],
    target: &F::P,
    target_is_real: bool,
    expected: Option<usize>,
    retries: usize,
    rng: &mut ChaCha8Rng,
    opts: &TrackerOptions,
) -> Harvest<N> {
    let mut out = Harvest { solutions: Vec::new(), paths_tracked: 0, rounds: 0 };
    let enough = |found: usize| expected.map_or(false, |e| found >= e);
    let add_conjugates = |known: &mut Vec<SVector<C, N>>| {
        if target_is_real {
            let conj: Vec<SVector<C, N>> =
                known.iter().filter_map(|z| refine_at(family, target, z.map(|c| c.conj()), 8)).collect();
            insert_new::<F, N>(known, conj);
        }
    };
    let track_set = |chain: &[&F::P], gamma: C, indices: &[usize], opts: &TrackerOptions| -> Vec<Option<SVector<C, N>>> {
        indices.par_iter().map(|&i| track_through::<F, N, N1>(family, chain, gamma, starts[i], opts)).collect()
    };

    let all: Vec<usize> = (0..starts.len()).collect();
    let gamma = random_gamma(rng);
    let ends = track_set(&[start, target], gamma, &all, opts);
    out.paths_tracked += all.len();
    out.rounds += 1;
    // Paths that failed or landed on a point another path reached are re-tracked.
    let suspects: Vec<usize> = (0..ends.len())
        .filter(|&i| match &ends[i] {
            None => true,
            Some(z) => ends.iter().enumerate().any(|(j, e)| j != i && e.as_ref().map_or(false, |w| same(z, w))),
        })
        .collect();
    insert_new::<F, N>(&mut out.solutions, ends.into_iter().flatten());
    add_conjugates(&mut out.solutions);
    if !enough(out.solutions.len()) && !suspects.is_empty() && retries > 0 {
        let again = track_set(&[start, target], gamma, &suspects, &opts.cautious());
        out.paths_tracked += suspects.len();
        out.rounds += 1;
        insert_new::<F, N>(&mut out.solutions, again.into_iter().flatten());
        add_conjugates(&mut out.solutions);
    }
    while !enough(out.solutions.len()) && expected.is_some() && out.rounds <= retries {
        let via = family.random_point(rng);
        let ends = track_set(&[start, &via, target], random_gamma(rng), &all, &opts.cautious());
        out.paths_tracked += all.len();
        out.rounds += 1;
        insert_new::<F, N>(&mut out.solutions, ends.into_iter().flatten());
        add_conjugates(&mut out.solutions);
    }
    out
}
