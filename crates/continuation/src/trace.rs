//! The trace test: a numerical check, needing no root count, that a solution set at one
//! parameter point is complete (Leykin, Rodriguez and Sottile, "Trace test", 2018, in the
//! form of del Campo and Rodriguez, 2017).
//!
//! Along the line p0 + mu v of parameters (v random) the solutions form a curve C in the
//! space of (z, mu); the given set S is its fibre mu = 0. C is cut by the family of
//! hypersurfaces mu (l.z - 1) + t = 0: at t = 0 the cut is S (mu = 0) together with the
//! points of C on a random hyperplane l.z = 1. The sum of the cut's points, its trace, is
//! an affine-linear function of t for the whole cut and not for a proper part of it.
//! So S is carried to a random t1, the cut there is completed by monodromy (from S alone:
//! every family S meets is explored), and carried to 0 and 2 t1. A linear trace over the
//! three shows that the cut is complete; its points that end at mu = 0 are then every
//! solution of the families S meets, and each must be in S.
//!
//! The curve's equations F(z; p0 + mu v) have degree <= 2 in the parameters (checked), and
//! are homogenised with the coordinate s of the system: s^2 D0 + s mu D1 + mu^2 D2, the D_j
//! from the system's own formula at mu = 0, 1, -1. Under a symmetry (z ~ g(z)) the
//! hyperplane uses only the coordinates g fixes, and the traces are taken over them: the
//! test is then that of the curve's image, on which each class is one point.

use crate::endpoints::{SolutionSet, Symmetry};
use crate::expansion::SeriesExpansion;
use crate::monodromy::{monodromy, MonodromyOptions};
use crate::numbers::series::Affine;
use crate::numbers::Ring;
use crate::parameter_homotopy::track_through;
use crate::progress::track_each;
use crate::system::{Parameters, System};
use nalgebra::{DVector, SMatrix, SVector};
use num_complex::Complex64 as C;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::marker::PhantomData;
use std::ops::Mul;

/// The three values of mu at which the system's formula is evaluated.
const NODES: [f64; 3] = [0.0, 1.0, -1.0];

/// A trace below this (relative to the sum of the sizes of the points) is linear.
pub const TRACE_TOLERANCE: f64 = 1e-9;

/// Parameters of the curve's cut: t, the line p0 + mu v and the hyperplane l.z = 1.
#[derive(Clone, Debug)]
pub struct CutParameters<P, const N: usize> {
    pub t: C,
    pub base: P,
    pub direction: P,
    pub slice: SVector<C, N>,
}

impl<P: Parameters, const N: usize> Parameters for CutParameters<P, N> {
    fn shifted(&self, dp: &Self, s: C) -> Self {
        CutParameters {
            t: self.t + dp.t * s,
            base: self.base.shifted(&dp.base, s),
            direction: self.direction.shifted(&dp.direction, s),
            slice: self.slice + dp.slice * s,
        }
    }

    fn delta(&self, to: &Self) -> Self {
        CutParameters {
            t: to.t - self.t,
            base: self.base.delta(&to.base),
            direction: self.direction.delta(&to.direction),
            slice: to.slice - self.slice,
        }
    }
}

#[derive(Clone)]
pub struct CutCoefficients<Q: Copy, K: Clone, const N: usize> {
    t: Q,
    /// The system's coefficients at p0 + mu v for mu in NODES.
    nodes: [K; 3],
    slice: [Q; N],
}

/// The symmetry of the system on (z, mu), mu fixed.
pub struct CutSymmetry<S, const N: usize>(PhantomData<fn() -> S>);

impl<S: Symmetry<N>, const N: usize, const N2: usize> Symmetry<N2> for CutSymmetry<S, N> {
    fn canonical(z: &SVector<C, N2>) -> SVector<C, N2> {
        let c = S::canonical(&SVector::from_fn(|i, _| z[i]));
        SVector::from_fn(|i, _| if i < N { c[i] } else { z[i] })
    }

    fn image(z: &SVector<C, N2>) -> SVector<C, N2> {
        let c = S::image(&SVector::from_fn(|i, _| z[i]));
        SVector::from_fn(|i, _| if i < N { c[i] } else { z[i] })
    }

    fn fixes(k: usize) -> bool {
        k >= N || S::fixes(k)
    }
}

/// The curve's cut as a system in (z, mu): N2 = N + 1 unknowns, N3 = N + 2 homogeneous
/// coordinates (z s, mu s, s).
pub struct Cut<'a, S, const N: usize, const N1: usize> {
    system: &'a S,
}

impl<'a, S: System<N, N1>, const N: usize, const N1: usize> Cut<'a, S, N, N1> {
    /// The cut of `system`, or why it cannot be formed (parameters of degree above 2).
    pub fn new(system: &'a S, rng: &mut ChaCha8Rng) -> Result<Self, String> {
        let (p, q) = (system.random_point(rng), system.random_point(rng));
        let v = p.delta(&q);
        let w: [C; N1] = std::array::from_fn(|_| C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)));
        let at = |mu: f64| {
            let point = p.shifted(&v, C::from(mu));
            system.equations(&w, &system.coefficients(&point, &point, |c, _| c))
        };
        let (h0, h1, h2, h3) = (at(0.0), at(1.0), at(-1.0), at(2.0));
        for r in 0..N {
            // the quadratic through the nodes has h(2) = 3 h(1) + h(-1) - 3 h(0)
            let predicted = h1[r] * 3.0 + h2[r] - h0[r] * 3.0;
            let size = h0[r].norm() + h1[r].norm() + h2[r].norm() + h3[r].norm();
            if (predicted - h3[r]).norm() > 1e-9 * size.max(1e-300) {
                return Err(format!("equation {r} has degree above 2 in the parameters"));
            }
        }
        Ok(Cut { system })
    }
}

impl<'a, S, const N: usize, const N1: usize, const N2: usize, const N3: usize> System<N2, N3> for Cut<'a, S, N, N1>
where
    S: System<N, N1>,
{
    type Params = CutParameters<S::Params, N>;
    type Coefficients<Q: Copy> = CutCoefficients<Q, S::Coefficients<Q>, N>;
    type Symmetry = CutSymmetry<S::Symmetry, N>;
    type Expansion<'b>
        = SeriesExpansion<'b, Self, N2, N3>
    where
        Self: 'b;

    fn coefficients<Q: Copy>(
        &self,
        p: &Self::Params,
        dp: &Self::Params,
        make: impl Fn(C, C) -> Q,
    ) -> Self::Coefficients<Q> {
        let nodes = NODES.map(|mu| {
            let mu = C::from(mu);
            self.system.coefficients(
                &p.base.shifted(&p.direction, mu),
                &dp.base.shifted(&dp.direction, mu),
                &make,
            )
        });
        CutCoefficients {
            t: make(p.t, dp.t),
            nodes,
            slice: std::array::from_fn(|k| make(p.slice[k], dp.slice[k])),
        }
    }

    fn equations<T: Ring + Mul<Q, Output = T>, Q: Copy>(&self, w: &[T; N3], p: &Self::Coefficients<Q>) -> [T; N3] {
        assert!(N2 == N + 1 && N3 == N + 2, "the cut has the unknowns and mu");
        let (mu, s) = (w[N], w[N + 1]);
        let inner: [T; N1] = std::array::from_fn(|i| if i < N { w[i] } else { s });
        let [h0, h1, h2] = [0, 1, 2].map(|j| self.system.equations(&inner, &p.nodes[j]));
        let (half, ss, smu, mumu) = (C::from(0.5), s * s, s * mu, mu * mu);
        let zero = T::constant(C::from(0.0));
        let mut f = [zero; N3];
        for r in 0..N {
            let d1 = (h1[r] - h2[r]).scale(half);
            let d2 = (h1[r] + h2[r]).scale(half) - h0[r];
            f[r] = ss * h0[r] + smu * d1 + mumu * d2;
        }
        let mut slice = zero - s;
        for k in (0..N).filter(|&k| S::Symmetry::fixes(k)) {
            slice = slice + w[k] * p.slice[k];
        }
        f[N] = mu * slice + ss * p.t;
        f
    }

    fn relative_residual(&self, z: &SVector<C, N2>, p: &Self::Params) -> f64 {
        let (inner, mu) = (SVector::<C, N>::from_fn(|i, _| z[i]), z[N]);
        let on_line = self.system.relative_residual(&inner, &p.base.shifted(&p.direction, mu));
        let terms: Vec<C> = (0..N)
            .filter(|&k| S::Symmetry::fixes(k))
            .map(|k| p.slice[k] * inner[k])
            .collect();
        let value = mu * (terms.iter().sum::<C>() - 1.0) + p.t;
        // mu is of size one along the line (v is a whole random direction): where mu and t
        // vanish (the tested set) the equation is measured against that scale
        let size = mu.norm().max(1.0) * (1.0 + terms.iter().map(|c| c.norm()).sum::<f64>()) + p.t.norm();
        on_line.max(value.norm() / size.max(1e-300))
    }

    /// The loops of the monodromy at t1 move the line, the hyperplane and t.
    fn random_point(&self, rng: &mut ChaCha8Rng) -> Self::Params {
        let base = self.system.random_point(rng);
        let direction = self.system.random_point(rng).delta(&self.system.random_point(rng));
        let slice = SVector::from_fn(|k, _| {
            if S::Symmetry::fixes(k) {
                C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))
            } else {
                C::from(0.0)
            }
        });
        CutParameters {
            t: C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)),
            base,
            direction,
            slice,
        }
    }

    /// From the system's own (fast) residual and Jacobian at the three nodes, by the same
    /// combination as `equations` (which stays the reference: see the tests).
    fn homogeneous_residual_and_jacobian(
        &self,
        w: &SVector<C, N3>,
        p: &Self::Params,
        patch: &SVector<C, N3>,
    ) -> (SVector<C, N3>, SMatrix<C, N3, N3>) {
        assert!(N2 == N + 1 && N3 == N + 2, "the cut has the unknowns and mu");
        let (mu, s) = (w[N], w[N + 1]);
        let inner = SVector::<C, N1>::from_fn(|i, _| if i < N { w[i] } else { s });
        let [(h0, j0), (h1, j1), (h2, j2)] = NODES.map(|node| {
            self.system.homogeneous_residual_and_jacobian(
                &inner,
                &p.base.shifted(&p.direction, C::from(node)),
                &SVector::zeros(),
            )
        });
        let (d1, d2) = ((h1 - h2) * C::from(0.5), (h1 + h2) * C::from(0.5) - h0);
        let (jd1, jd2) = ((j1 - j2) * C::from(0.5), (j1 + j2) * C::from(0.5) - j0);
        let (ss, smu, mumu) = (s * s, s * mu, mu * mu);
        let column = |c: usize| if c < N { c } else { N + 1 }; // of the system's coordinate c in w
        let mut f = SVector::<C, N3>::zeros();
        let mut jac = SMatrix::<C, N3, N3>::zeros();
        for r in 0..N {
            f[r] = ss * h0[r] + smu * d1[r] + mumu * d2[r];
            for c in 0..N1 {
                jac[(r, column(c))] = ss * j0[(r, c)] + smu * jd1[(r, c)] + mumu * jd2[(r, c)];
            }
            jac[(r, N + 1)] += s * h0[r] * 2.0 + mu * d1[r];
            jac[(r, N)] = s * d1[r] + mu * d2[r] * 2.0;
        }
        let mut slice = -s;
        for k in (0..N).filter(|&k| S::Symmetry::fixes(k)) {
            slice += w[k] * p.slice[k];
            jac[(N, k)] = mu * p.slice[k];
        }
        f[N] = mu * slice + ss * p.t;
        jac[(N, N)] = slice;
        jac[(N, N + 1)] = -mu + s * p.t * 2.0;
        f[N + 1] = patch.dot(w) - 1.0;
        for c in 0..N3 {
            jac[(N + 1, c)] = patch[c];
        }
        (f, jac)
    }

    fn expansion<'b>(
        &'b self,
        patch: &SVector<C, N3>,
        moving: Self::Coefficients<Affine>,
    ) -> SeriesExpansion<'b, Self, N2, N3> {
        SeriesExpansion::new(self, patch, moving)
    }
}

/// What the trace test found.
#[derive(Clone, Debug)]
pub struct TraceTest {
    /// Points of the tested set.
    pub solutions: usize,
    /// Points of the cut at t1: the tested set's and the hyperplane's, carried to t1.
    pub cut: usize,
    pub monodromy_loops: usize,
    pub paths_tracked: usize,
    /// Distance of the trace at t1 from the mean of those at 0 and 2 t1, relative to the
    /// sum of the sizes of the points: zero for a complete cut.
    pub value: f64,
    /// Points of the cut that end at mu = 0 outside the tested set: its missing solutions.
    pub missing: usize,
}

impl TraceTest {
    /// The cut is complete (linear trace) and its points at mu = 0 are the tested set.
    pub fn complete(&self) -> bool {
        self.value <= TRACE_TOLERANCE && self.missing == 0
    }
}

/// Each path from `from` to `to`, again with the cautious tracker where it fails.
fn carry<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    points: &[SVector<C, N>],
    from: &S::Params,
    to: &S::Params,
    opts: &MonodromyOptions,
) -> Vec<Option<SVector<C, N>>> {
    let once = |z: &SVector<C, N>| {
        track_through(system, &[from, to], C::from(1.0), *z, &opts.tracker)
            .or_else(|| track_through(system, &[from, to], C::from(1.0), *z, &opts.tracker.cautious()))
    };
    track_each(opts.progress.as_deref(), points, once).0
}

/// The trace test of `solutions`, all the solutions at `params` of the families they belong
/// to (see the module comment): the cut of the curve is carried from t = 0 to a random t1,
/// completed there by monodromy, and carried to 0 and 2 t1. Err when a path of that last
/// step is lost or two of them meet (the test then says nothing).
pub fn trace_test<S, const N: usize, const N1: usize, const N2: usize, const N3: usize>(
    system: &S,
    params: &S::Params,
    solutions: &[SVector<C, N>],
    seed: u64,
    opts: &MonodromyOptions,
) -> Result<TraceTest, String>
where
    S: System<N, N1>,
{
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cut = Cut::new(system, &mut rng)?;
    let mut base = System::<N2, N3>::random_point(&cut, &mut rng);
    base.direction = params.delta(&system.random_point(&mut rng));
    base.base = params.clone();
    let at = |t: C| CutParameters { t, ..base.clone() };
    let t1 = C::from_polar(1.0, rng.gen_range(0.0..std::f64::consts::TAU));
    let lifted: Vec<SVector<C, N2>> = solutions
        .iter()
        .map(|z| SVector::from_fn(|i, _| if i < N { z[i] } else { C::from(0.0) }))
        .collect();

    // The tested set at t1, and the rest of the cut there by monodromy.
    let seeds: Vec<SVector<C, N2>> = carry::<Cut<S, N, N1>, N2, N3>(&cut, &lifted, &at(C::from(0.0)), &at(t1), opts)
        .into_iter()
        .flatten()
        .collect();
    let found = monodromy::<Cut<S, N, N1>, N2, N3>(&cut, &at(t1), seeds, &mut rng, opts);
    if found.cancelled {
        return Err("cancelled".into());
    }
    let mut levels = Vec::new();
    for t in [C::from(0.0), t1 * 2.0] {
        let ends: Vec<SVector<C, N2>> = carry::<Cut<S, N, N1>, N2, N3>(&cut, &found.solutions, &at(t1), &at(t), opts)
            .into_iter()
            .collect::<Option<_>>()
            .ok_or("a path of the trace was lost")?;
        let mut distinct = SolutionSet::<N2, CutSymmetry<S::Symmetry, N>>::default();
        if distinct.extend(ends.iter().copied()) != ends.len() {
            return Err("two paths of the trace met".into());
        }
        levels.push(ends);
    }
    let paths = found.paths_tracked + solutions.len() + 2 * found.solutions.len();

    let fixed: Vec<usize> = (0..N2)
        .filter(|&k| <CutSymmetry<S::Symmetry, N> as Symmetry<N2>>::fixes(k))
        .collect();
    let trace =
        |level: &[SVector<C, N2>]| DVector::from_fn(fixed.len(), |c, _| level.iter().map(|w| w[fixed[c]]).sum::<C>());
    let size = |level: &[SVector<C, N2>]| {
        level
            .iter()
            .map(|w| fixed.iter().map(|&k| w[k].norm()).sum::<f64>())
            .sum::<f64>()
    };
    let scale = size(&levels[0]).max(size(&found.solutions)).max(size(&levels[1]));
    let value =
        (trace(&found.solutions) - (trace(&levels[0]) + trace(&levels[1])) * C::from(0.5)).norm() / scale.max(1e-300);

    // At t = 0 the cut is the hyperplane's points and mu = 0: those must be the tested set.
    let mut tested = SolutionSet::<N, S::Symmetry>::default();
    tested.extend(solutions.iter().copied());
    let missing = levels[0]
        .iter()
        .filter(|w| w[N].norm() <= 1e-8 * (1.0 + w.norm()))
        .filter(|w| tested.find(&SVector::from_fn(|i, _| w[i])).is_none())
        .count();
    Ok(TraceTest {
        solutions: solutions.len(),
        cut: found.solutions.len(),
        monodromy_loops: found.loops,
        paths_tracked: paths,
        value,
        missing,
    })
}
