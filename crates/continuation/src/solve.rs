//! Solving at a special target: every path of a complete start set tracked to the end, and
//! each end classified (as HomotopyContinuation.jl's `solve` returns one result a path).
//!
//! The start set is first carried to a generic point P(rho0) of a parameter line through the
//! target (`endgame::ApproachLine`), at a small complex distance rho0: there, as at any
//! generic point, it is a complete set of distinct nonsingular solutions. Each path then
//! goes on to the target: tracked straight there when it arrives at a well-conditioned
//! point that no other path reaches, else by the Cauchy end game. By the parameter
//! continuation theorem (Morgan and Sommese 1989; Sommese and Wampler 2005, theorem 7.1.6)
//! the finite limits of these paths contain every isolated solution of the target, each as
//! often as its multiplicity; the other paths end at infinity or on positive-dimensional
//! sets of solutions. The finite limits are clustered, and a local dimension test at each
//! singular one tells an isolated root from a point of a set of solutions.

use crate::endgame::{ApproachLine, EndgameOptions, Limit};
use crate::endpoints::{same_solution, shared_points, SolutionSet, Symmetry};
use crate::harvest::{harvest_from, Crossings, Effort, Extended, Harvest, HarvestOptions};
use crate::parameter_homotopy::{track_leg, AtParameters, Crossing, LegEnd, ParameterHomotopy};
use crate::progress::track_each;
use crate::system::{Parameters, System};
use crate::tracker::{condition_number, refine};
use nalgebra::{DMatrix, DVector, SVector};
use num_complex::Complex64 as C;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Above this condition number a path's end point is finished by the end game: it may be
/// a singular solution that the tracker approached without resolving it.
const WELL_CONDITIONED: f64 = 1e8;
/// Largest relative residual of an end game's finite limit: a singular root's estimate is
/// accurate to about the end game's tolerance (1e-7), its residual smaller still.
const LIMIT_RESIDUAL: f64 = 1e-7;
/// The same, absolute, for limits where every term of the equations vanishes.
const LIMIT_ABSOLUTE_RESIDUAL: f64 = 1e-10;
/// Relative residual of an end point tracked straight to the target.
const DIRECT_RESIDUAL: f64 = 1e-10;

/// How one path of the start set ended.
#[derive(Clone, Debug)]
pub enum PathEnd<const N: usize> {
    /// A finite limit (canonical representative), with the path's winding number: 1 for a
    /// path tracked straight to a well-conditioned end point.
    Finite { z: SVector<C, N>, winding: usize },
    /// A limit at infinity, `confirmed` by converged Cauchy estimates or judged by the
    /// path's growth (see `endgame::Limit`).
    AtInfinity { winding: usize, confirmed: bool },
    /// Why the path could not be finished.
    Failed(String),
}

/// How many paths of a solve ended at infinity and how many failed.
#[derive(Clone, Debug, Default)]
pub struct EndCounts {
    pub paths: usize,
    pub at_infinity: usize,
    /// Limits at infinity confirmed by converged Cauchy estimates (the others judged by growth).
    pub at_infinity_confirmed: usize,
    pub failed: usize,
    /// Why the first failed path failed.
    pub first_failure: Option<String>,
}

impl EndCounts {
    pub fn of<const N: usize>(ends: &[PathEnd<N>]) -> Self {
        let mut counts = EndCounts {
            paths: ends.len(),
            ..EndCounts::default()
        };
        for end in ends {
            match end {
                PathEnd::AtInfinity { confirmed, .. } => {
                    counts.at_infinity += 1;
                    counts.at_infinity_confirmed += *confirmed as usize;
                }
                PathEnd::Failed(why) => {
                    counts.failed += 1;
                    counts.first_failure.get_or_insert_with(|| why.clone());
                }
                PathEnd::Finite { .. } => {}
            }
        }
        counts
    }
}

/// The ends of every path of a start set at a target.
#[derive(Clone, Debug)]
pub struct EndSolve<const N: usize> {
    pub ends: Vec<PathEnd<N>>,
    pub effort: Effort,
}

/// Track every solution of `starts` (complete at `start`) to `target` and return each
/// path's end (see the module comment). Paths the harvest could not carry to the end
/// game's start point are reported failed.
///
/// A path can fail where its ray to the target passes next to another point of the
/// discriminant near the target: the whole solve is then run again along another ray (every
/// path along the same one, so that the limits stay a bijection's), up to `RAYS` rays, and
/// the run with the fewest failed paths is kept.
#[allow(clippy::too_many_arguments)]
pub fn solve_to_the_end<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    start: &S::Params,
    starts: &[SVector<C, N>],
    target: &S::Params,
    harvest_options: &HarvestOptions,
    endgame: &EndgameOptions,
    crossings: Option<&Crossings<N>>,
    rng: &mut ChaCha8Rng,
) -> EndSolve<N> {
    // P(rho0) is complex and generic: no conjugates, and every start solution has a
    // distinct nonsingular partner there; a path that fails twice on the way is finished in
    // double-double arithmetic before any round through a random point
    let options = HarvestOptions {
        real_target: false,
        extended: Extended::InRetracking,
        first_rounds_only: false,
        crossings_at: None,
        ..harvest_options.clone()
    };
    let line = ApproachLine::new(system, target, start, harvest_options.tracker);
    // one ray: the start set carried near the target (from the first round's crossings, or
    // at a random angle), every path finished
    let along_a_ray = |rng: &mut ChaCha8Rng, crossings: Option<&Crossings<N>>| -> EndSolve<N> {
        let mut effort = Effort::default();
        let carried = crossings.and_then(|crossings| {
            let points = carry_crossings(
                system,
                start,
                starts,
                target,
                &line,
                crossings,
                &options,
                rng,
                &mut effort,
            );
            points.map(|points| (crossings.rho0, points))
        });
        let (rho0, points) = carried.unwrap_or_else(|| {
            let rho0 = C::from_polar(endgame.start_radius, rng.gen_range(0.0..std::f64::consts::TAU));
            let mut harvest = Harvest::default();
            let near = line.at(rho0);
            harvest_from(
                system,
                start,
                starts,
                &near,
                Some(starts.len()),
                &options,
                rng,
                &mut harvest,
                &mut effort,
            );
            let points = harvest.points.into_points().into_iter();
            (rho0, points.map(|z| (z, Beyond::Unknown)).collect())
        });
        let progress = harvest_options.progress.as_deref();
        let finish = |z: &SVector<C, N>, endgame_only: bool| finish_path(&line, rho0, z, endgame, endgame_only);
        // a first round's path that went on from P(rho0) to a well-conditioned end point
        // is that path's end (if no other path reaches it, checked below), as when tracked
        // straight there from P(rho0); one that failed goes to the Cauchy end game
        let (mut ends, skipped) = track_each(progress, &points, |(z, beyond)| {
            Some(match beyond {
                Beyond::Unknown => finish(z, false),
                Beyond::Reached(end) => match well_conditioned_end(system, target, end) {
                    Some(z) => PathEnd::Finite { z, winding: 1 },
                    None => finish(z, true),
                },
                Beyond::Failed => finish(z, true),
            })
        });
        // paths tracked on from P(rho0): all but those whose first-round end stands
        let reused = points
            .iter()
            .zip(&ends)
            .filter(|((_, beyond), end)| {
                matches!(beyond, Beyond::Reached(_)) && matches!(end, Some(PathEnd::Finite { .. }))
            })
            .count();
        let points: Vec<SVector<C, N>> = points.into_iter().map(|(z, _)| z).collect();
        effort.paths += points.len() - skipped - reused;
        effort.cancelled |= skipped > 0;
        // Two paths tracked straight to one point: a singular solution met by paths of winding
        // number one each (or a path that jumped): both go through the end game.
        let suspects: Vec<usize> = (0..ends.len())
            .filter(|&i| {
                let Some(PathEnd::Finite { z, winding: 1 }) = &ends[i] else {
                    return false;
                };
                ends.iter().enumerate().any(|(j, e)| {
                    j != i && matches!(e, Some(PathEnd::Finite { z: y, .. }) if same_solution::<S::Symmetry, N>(z, y))
                })
            })
            .collect();
        let (again, _) = track_each(progress, &suspects, |&i| Some(finish(&points[i], true)));
        for (&i, end) in suspects.iter().zip(again) {
            if end.is_some() {
                ends[i] = end;
            }
        }
        let mut ends: Vec<PathEnd<N>> = ends
            .into_iter()
            .map(|e| e.unwrap_or_else(|| PathEnd::Failed("cancelled".into())))
            .collect();
        // Limits that fewer paths reach than their winding number, or that solve nothing: the
        // loops enclosed other points of the discriminant close to the target, all of them, so
        // that the estimates agreed without being a limit. Those paths again, and the paths that
        // failed, with loops from smaller radii.
        for retry in 1..=INCONSISTENT_RETRIES {
            let mut inconsistent = inconsistent_windings::<S::Symmetry, N>(&ends);
            inconsistent.extend((0..ends.len()).filter(|&i| matches!(ends[i], PathEnd::Failed(_))));
            inconsistent.sort_unstable();
            if inconsistent.is_empty() {
                break;
            }
            let smaller = EndgameOptions {
                first_loop: endgame.first_loop + 4 * retry,
                max_radii: endgame.max_radii + 4 * retry,
                ..*endgame
            };
            let (again, _) = track_each(progress, &inconsistent, |&i| {
                Some(finish_path(&line, rho0, &points[i], &smaller, true))
            });
            for (&i, end) in inconsistent.iter().zip(again) {
                ends[i] = end.unwrap_or_else(|| PathEnd::Failed("cancelled".into()));
            }
        }
        for i in inconsistent_windings::<S::Symmetry, N>(&ends) {
            let PathEnd::Finite { winding, .. } = ends[i] else {
                continue;
            };
            ends[i] = PathEnd::Failed(format!("winding number {winding} at a limit that fewer paths reach"));
        }
        let unreached = starts.len().saturating_sub(points.len());
        ends.extend((0..unreached).map(|_| PathEnd::Failed("not carried to the end game's start point".into())));
        EndSolve { ends, effort }
    };
    let failures = |solve: &EndSolve<N>| solve.ends.iter().filter(|e| matches!(e, PathEnd::Failed(_))).count();
    let mut best = along_a_ray(rng, crossings);
    let mut effort = best.effort;
    for _ in 1..RAYS {
        if failures(&best) == 0 || effort.cancelled {
            break;
        }
        let again = along_a_ray(rng, None);
        (effort.paths, effort.rounds, effort.cancelled) = (
            effort.paths + again.effort.paths,
            effort.rounds + again.effort.rounds,
            effort.cancelled | again.effort.cancelled,
        );
        if failures(&again) < failures(&best) {
            best = again;
        }
    }
    best.effort = effort;
    best
}

/// The start set at the end game's start point P(rho0) from a first round's crossings of
/// it: a short leg from each crossing, and the paths without one, or whose legs met, tracked
/// there from the start. None when they make no complete set of distinct points.
#[allow(clippy::too_many_arguments)]
fn carry_crossings<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    start: &S::Params,
    starts: &[SVector<C, N>],
    target: &S::Params,
    line: &ApproachLine<S, N, N1>,
    crossings: &Crossings<N>,
    options: &HarvestOptions,
    rng: &mut ChaCha8Rng,
    effort: &mut Effort,
) -> Option<Vec<(SVector<C, N>, Beyond<N>)>> {
    if crossings.points.len() != starts.len() || crossings.ends.len() != starts.len() {
        return None;
    }
    let near = line.at(crossings.rho0);
    let direction = start.delta(target);
    let progress = options.progress.as_deref();
    let (legs, skipped) = track_each(progress, &crossings.points, |crossing| {
        let Some(Crossing { s, z }) = crossing else {
            return Some(None);
        };
        let from = start.shifted(&direction, *s);
        match track_leg(system, &from, &near, C::from(1.0), z, &options.tracker) {
            LegEnd::Finite(end) => Some(Some(S::Symmetry::canonical(&end))),
            _ => Some(None),
        }
    });
    effort.paths += crossings.points.iter().flatten().count();
    effort.rounds += 1;
    if skipped > 0 {
        effort.cancelled = true;
        return None;
    }
    let reached: Vec<(usize, SVector<C, N>)> = legs
        .iter()
        .enumerate()
        .filter_map(|(i, end)| end.flatten().map(|z| (i, z)))
        .collect();
    let shared = shared_points::<S::Symmetry, N>(&reached.iter().map(|(_, z)| *z).collect::<Vec<_>>());
    let mut set = SolutionSet::<N, S::Symmetry>::default();
    let mut points = Vec::new();
    let mut missing: Vec<usize> = (0..starts.len()).filter(|&i| legs[i].flatten().is_none()).collect();
    for (k, &(i, z)) in reached.iter().enumerate() {
        if shared[k] {
            missing.push(i);
        } else {
            set.insert(z);
            points.push((z, crossings.ends[i].map_or(Beyond::Failed, Beyond::Reached)));
        }
    }
    if !missing.is_empty() {
        missing.sort_unstable();
        let subset: Vec<SVector<C, N>> = missing.iter().map(|&i| starts[i]).collect();
        let mut harvest = Harvest::default();
        harvest_from(
            system,
            start,
            &subset,
            &near,
            Some(subset.len()),
            options,
            rng,
            &mut harvest,
            effort,
        );
        for z in harvest.points.into_points() {
            if set.insert(z).is_none() {
                points.push((z, Beyond::Unknown));
            }
        }
    }
    (set.len() == starts.len()).then_some(points)
}

/// Rays to the target tried at most (see `solve_to_the_end`).
const RAYS: usize = 3;

/// Further end games, from ever smaller radii, for paths whose limit is inconsistent.
const INCONSISTENT_RETRIES: usize = 2;

/// A winding number c says that c paths cycle into one limit: the paths at a finite limit
/// that fewer paths reach than its largest winding number.
fn inconsistent_windings<Sym: Symmetry<N>, const N: usize>(ends: &[PathEnd<N>]) -> Vec<usize> {
    let finite: Vec<(usize, SVector<C, N>, usize)> = ends
        .iter()
        .enumerate()
        .filter_map(|(i, e)| {
            if let PathEnd::Finite { z, winding } = e {
                Some((i, *z, *winding))
            } else {
                None
            }
        })
        .collect();
    finite
        .iter()
        .filter(|(_, z, _)| {
            let at: Vec<_> = finite
                .iter()
                .filter(|(_, y, _)| same_solution::<Sym, N>(z, y))
                .collect();
            at.len() < at.iter().map(|(_, _, c)| *c).max().unwrap_or(1)
        })
        .map(|(i, _, _)| *i)
        .collect()
}

/// The end of the path through z at P(rho0): straight to the target when it arrives at a
/// well-conditioned point (unless `endgame_only`), else the Cauchy end game.
fn finish_path<S: System<N, N1>, const N: usize, const N1: usize>(
    line: &ApproachLine<S, N, N1>,
    rho0: C,
    z: &SVector<C, N>,
    endgame: &EndgameOptions,
    endgame_only: bool,
) -> PathEnd<N> {
    let system = line.system;
    let (target, near) = (line.at(C::from(0.0)), line.at(rho0));
    let (homotopy, w0) = ParameterHomotopy::through(system, &near, &target, C::from(1.0), z);
    let patch = homotopy.patch;
    let affine = |w: &SVector<C, N1>| SVector::<C, N>::from_fn(|i, _| w[i] / w[N]);
    if !endgame_only {
        if let Some(z) = line
            .plain_leg(rho0, C::from(0.0), &w0, &patch)
            .and_then(|w| well_conditioned_end(system, &target, &affine(&w)))
        {
            return PathEnd::Finite { z, winding: 1 };
        }
    }
    match line.limit(rho0, &w0, &patch, endgame) {
        Limit::Finite { w, winding } => {
            // the estimates agreed: their limit must also solve the equations (to the
            // accuracy of a singular root's estimate), or the loops deceived them
            let z = affine(&w);
            let residual = system.relative_residual(&z, &target);
            // relative to terms that all vanish (a root at the origin with zero
            // coefficients) the residual is no test: then the absolute one
            let absolute = system.residual_and_jacobian(&z, &target).0.norm();
            if !(residual <= LIMIT_RESIDUAL || absolute <= LIMIT_ABSOLUTE_RESIDUAL) {
                return PathEnd::Failed(format!(
                    "the end game's limit is no solution (relative residual {residual:.1e})"
                ));
            }
            PathEnd::Finite {
                z: S::Symmetry::canonical(&z),
                winding,
            }
        }
        Limit::AtInfinity { winding, confirmed, .. } => PathEnd::AtInfinity { winding, confirmed },
        Limit::Failed(why) => PathEnd::Failed(why),
    }
}

/// A path's end point at the target tracked straight there, refined: the canonical point
/// when it is well-conditioned (not a singular solution approached), else None.
fn well_conditioned_end<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    target: &S::Params,
    z: &SVector<C, N>,
) -> Option<SVector<C, N>> {
    // |s| / |w| > 1e-6 on the patch
    if z.norm() >= 1e6 || z.norm().is_nan() {
        return None;
    }
    let at_target = AtParameters { system, params: target };
    let (z, _) = refine(&at_target, *z, 1.0, 4);
    let (_, jacobian) = system.residual_and_jacobian(&z, target);
    (system.relative_residual(&z, target) <= DIRECT_RESIDUAL && condition_number(&jacobian) <= WELL_CONDITIONED)
        .then(|| S::Symmetry::canonical(&z))
}

/// What is known of a path beyond the end game's start point P(rho0) from a first round
/// that passed there (`harvest::Crossings`).
#[derive(Clone, Copy, Debug)]
enum Beyond<const N: usize> {
    /// Nothing: the path was tracked to P(rho0) from the start.
    Unknown,
    /// The first round's path went on to this end point at the target.
    Reached(SVector<C, N>),
    /// It failed, or ended at infinity.
    Failed,
}

/// What a cluster of finite end points is.
#[derive(Clone, Debug, PartialEq)]
pub enum EndKind<const N: usize> {
    /// An isolated solution reached by one path: nonsingular (to be certified).
    Nonsingular,
    /// An isolated singular solution: its multiplicity is the number of paths ending there.
    Singular,
    /// A point of a set of solutions of this dimension; `tangent` spans its tangent space
    /// there (approximately: secants over a short distance).
    PositiveDimensional {
        dimension: usize,
        tangent: Vec<SVector<C, N>>,
    },
}

/// Finite end points that are one point, and what that point is.
#[derive(Clone, Debug)]
pub struct EndCluster<const N: usize> {
    pub point: SVector<C, N>,
    /// Paths ending there.
    pub paths: usize,
    /// Largest winding number among them.
    pub winding: usize,
    pub kind: EndKind<N>,
}

impl<const N: usize> EndCluster<N> {
    /// Solutions there counted with multiplicity, as the parameter homotopy theorem counts
    /// them: the paths ending at a singular solution, one at a nonsingular one.
    pub fn multiplicity(&self) -> usize {
        if self.kind == EndKind::Singular {
            self.paths
        } else {
            1
        }
    }
}

/// The finite ends clustered (modulo the symmetry) and classified.
pub fn cluster_ends<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    target: &S::Params,
    ends: &[PathEnd<N>],
) -> Vec<EndCluster<N>> {
    let mut set = SolutionSet::<N, S::Symmetry>::default();
    let mut clusters: Vec<EndCluster<N>> = Vec::new();
    for end in ends {
        let PathEnd::Finite { z, winding } = end else { continue };
        match set.insert(*z) {
            Some(i) => {
                clusters[i].paths += 1;
                clusters[i].winding = clusters[i].winding.max(*winding);
            }
            None => clusters.push(EndCluster {
                point: *z,
                paths: 1,
                winding: *winding,
                kind: EndKind::Nonsingular,
            }),
        }
    }
    for cluster in &mut clusters {
        let (_, jacobian) = system.residual_and_jacobian(&cluster.point, target);
        let singular = cluster.paths > 1 || cluster.winding > 1 || condition_number(&jacobian) > WELL_CONDITIONED;
        if singular {
            let tangent = local_tangent(system, &cluster.point, target);
            cluster.kind = if !tangent.is_empty() {
                EndKind::PositiveDimensional {
                    dimension: tangent.len(),
                    tangent,
                }
            } else if cluster.paths > 1 || cluster.winding > 1 {
                EndKind::Singular
            } else {
                EndKind::Nonsingular // one path, winding one: an ill-conditioned simple root
            };
        }
    }
    clusters
}

/// Right singular vectors of the Jacobian at z, smallest singular value first, and the
/// numerical corank: how many singular values are below `NULL_SINGULAR_VALUE` times the
/// largest (end points from the end game are accurate to about 1e-7).
fn null_directions<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
) -> (Vec<SVector<C, N>>, usize) {
    let (_, jacobian) = system.residual_and_jacobian(z, p);
    let svd = DMatrix::from_fn(N, N, |r, c| jacobian[(r, c)]).svd(false, true);
    let vt = svd.v_t.expect("requested");
    let mut order: Vec<usize> = (0..N).collect();
    order.sort_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]));
    let largest = svd.singular_values.max();
    let corank = order
        .iter()
        .filter(|&&k| svd.singular_values[k] <= NULL_SINGULAR_VALUE * largest)
        .count();
    let directions = order
        .into_iter()
        .map(|k| SVector::from_fn(|i, _| vt[(k, i)].conj()))
        .collect();
    (directions, corank)
}

/// Relative singular value below which a direction counts as in the Jacobian's null space.
const NULL_SINGULAR_VALUE: f64 = 1e-5;

/// d slice directions in the span of the `corank` most singular ones (orthonormal, with
/// fixed generic coefficients so that the test is reproducible). Where the null space is
/// larger than the set's tangent space (a point where a set of solutions meets another, or
/// a singular point of it), its most singular direction need not be along the set, but a
/// generic direction of the null space has a component along it.
fn slice_directions<const N: usize>(directions: &[SVector<C, N>], corank: usize, d: usize) -> Vec<SVector<C, N>> {
    if corank <= d {
        return directions[..d].to_vec();
    }
    let mut slice: Vec<SVector<C, N>> = Vec::new();
    for j in 0..d {
        let mut v = SVector::<C, N>::zeros();
        for (k, direction) in directions[..corank].iter().enumerate() {
            v += direction
                * C::from_polar(
                    1.0 + 0.37 * ((j * corank + k) % 5) as f64,
                    0.9 + 2.1 * (j + 3 * k) as f64,
                );
        }
        for earlier in &slice {
            v -= earlier * earlier.dotc(&v);
        }
        slice.push(v / C::from(v.norm()));
    }
    slice
}

/// Gauss-Newton on F(y) = 0 together with v_k^H (y - z) = offsets_k: a solution when the
/// residual vanishes (the slice meets a set of solutions through z), None when it levels
/// off above rounding (an isolated root: the slice misses it).
fn on_slice<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
    directions: &[SVector<C, N>],
    offsets: &[C],
) -> Option<SVector<C, N>> {
    let d = directions.len();
    let mut y = *z;
    for (v, &o) in directions.iter().zip(offsets) {
        y += v * o;
    }
    let scale = 1.0 + z.norm();
    let (mut best, mut stalled) = (f64::INFINITY, 0);
    for _ in 0..40 {
        let (f, jacobian) = system.residual_and_jacobian(&y, p);
        let residual = DVector::from_fn(N + d, |r, _| {
            if r < N {
                f[r]
            } else {
                directions[r - N].dotc(&(y - z)) - offsets[r - N]
            }
        });
        let size = residual.norm();
        if size <= 1e-11 * scale && system.relative_residual(&y, p) <= 1e-11 {
            return Some(y);
        }
        // Gauss-Newton contracts fast onto a set the slice meets; a residual that has not
        // halved in SLICE_STALL iterations levels off at the slice's distance from the root
        if size < 0.5 * best {
            (best, stalled) = (size, 0);
        } else {
            stalled += 1;
            if stalled >= SLICE_STALL {
                return None;
            }
        }
        let augmented = DMatrix::from_fn(N + d, N, |r, c| {
            if r < N {
                jacobian[(r, c)]
            } else {
                directions[r - N][c].conj()
            }
        });
        let step = augmented.svd(true, true).solve(&(-residual), 1e-14).ok()?;
        if !step.iter().all(|c| c.re.is_finite() && c.im.is_finite()) {
            return None;
        }
        y += SVector::<C, N>::from_fn(|i, _| step[i]);
    }
    None
}

/// Gauss-Newton iterations on a slice without the residual halving after which the slice
/// misses the solutions (where sets of solutions meet, up to 4 such iterations came before
/// convergence: G on a base anchor in the inverse problem).
const SLICE_STALL: usize = 8;

/// Offsets of the slices, relative to the point's size: two of them, so that a root that
/// happens to lie on one slice does not pass for a set of solutions.
const SLICE_OFFSETS: [f64; 2] = [1e-4, 3e-4];

/// A set of solutions of positive dimension met by end points: its dimension, the paths
/// ending on it, one of its points (canonical representative) and its tangent directions
/// there.
#[derive(Clone, Debug)]
pub struct EndContinuum<const N: usize> {
    pub dimension: usize,
    pub paths: usize,
    pub point: SVector<C, N>,
    pub tangent: Vec<SVector<C, N>>,
}

/// A coordinate is constant along a set when no unit tangent of it moves the coordinate by
/// more than this. The tangents come from secants of slices 1e-4 of the point's size apart;
/// where the set has a soft direction (next to a half-turn pose of a symmetric robot: its
/// singular value 1e-5 of the largest), their coordinates that do not move still come out
/// at 1e-9 to 1e-6, while those that move are of order 1.
pub const CONSTANT_ALONG_SET: f64 = 1e-4;

/// The end points on sets of positive dimension grouped into sets: two end points are on
/// one set when they have its dimension and the same values in the coordinates that are
/// constant along it (those its tangent leaves unchanged).
pub fn group_continua<Sym: Symmetry<N>, const N: usize>(clusters: &[EndCluster<N>]) -> Vec<EndContinuum<N>> {
    let mut sets: Vec<(Vec<(usize, C)>, EndContinuum<N>)> = Vec::new();
    for cluster in clusters {
        let EndKind::PositiveDimensional { dimension, tangent } = &cluster.kind else {
            continue;
        };
        let point = Sym::canonical(&cluster.point);
        let scale = 1.0 + point.norm();
        let constant: Vec<usize> = (0..N)
            .filter(|&k| tangent.iter().all(|t| t[k].norm() < CONSTANT_ALONG_SET))
            .collect();
        let values = |z: &SVector<C, N>| constant.iter().map(|&k| (k, z[k])).collect::<Vec<_>>();
        // the canonical representative may be either member of the point's class along the
        // set (a sign chosen from coordinates that move): the set's constant values are
        // compared with both
        let (fixed, image) = (values(&point), values(&Sym::image(&point)));
        let agree = |f: &[(usize, C)], g: &[(usize, C)]| {
            f.len() == g.len()
                && f.iter()
                    .zip(g)
                    .all(|((i, a), (j, b))| i == j && (a - b).norm() <= 1e-6 * scale)
        };
        let same = |(f, set): &(Vec<(usize, C)>, EndContinuum<N>)| {
            set.dimension == *dimension && (agree(f, &fixed) || agree(f, &image))
        };
        match sets.iter_mut().find(|s| same(s)) {
            Some((_, set)) => set.paths += cluster.paths,
            None => sets.push((
                fixed,
                EndContinuum {
                    dimension: *dimension,
                    paths: cluster.paths,
                    point,
                    tangent: tangent.clone(),
                },
            )),
        }
    }
    sets.into_iter().map(|(_, set)| set).collect()
}

/// The local dimension test: the tangent directions of the set of solutions through z
/// (empty for an isolated root). Dimension d when slices along the d most singular
/// directions at two distances meet solutions, as they do at a point of a d-dimensional
/// set and do not at an isolated root.
pub fn local_tangent<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
) -> Vec<SVector<C, N>> {
    let (directions, corank) = null_directions(system, z, p);
    let scale = 1.0 + z.norm();
    let mut tangent = Vec::new();
    for d in 1..N {
        let slice = &slice_directions(&directions, corank, d)[..];
        // generic complex coefficients, fixed so that the test is reproducible
        let coefficients: Vec<C> = (0..d).map(|k| C::from_polar(1.0, 0.7 + 1.3 * k as f64)).collect();
        // the secants are taken from the set's point on the slice through z, not from z: an
        // end point off the set by 1e-10 (a Cauchy estimate) tilts a secant of length 1e-4
        // by 1e-6, and the coordinates that are constant along the set seem to move
        let centre = on_slice(system, z, p, slice, &vec![C::from(0.0); d]).unwrap_or(*z);
        let mut found = Vec::new();
        for offset in SLICE_OFFSETS {
            let offsets: Vec<C> = coefficients.iter().map(|c| c * offset * scale).collect();
            match on_slice(system, z, p, slice, &offsets) {
                Some(y) => found.push(y),
                None => break,
            }
        }
        if found.len() < SLICE_OFFSETS.len() {
            break;
        }
        // the secants at offsets h and 3h are h a + h^2 b and 3h a + 9h^2 b: 9 s(h) - s(3h)
        // is along the tangent a to second order
        let secant = (found[0] - centre) * C::from(9.0) - (found[1] - centre);
        let mut t = secant / C::from(secant.norm());
        for earlier in &tangent {
            let e: &SVector<C, N> = earlier;
            t -= e * e.dotc(&t);
        }
        if t.norm() > 1e-3 {
            tangent.push(t / C::from(t.norm()));
        } else {
            tangent.push(directions[d - 1]);
        }
    }
    tangent
}

/// A real point of the set of solutions through z, for real parameters: Gauss-Newton from
/// the real part of z with minimum-norm steps (the Jacobian is rank-deficient along the set).
pub fn real_point_near<S: System<N, N1>, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
) -> Option<SVector<C, N>> {
    let mut y = z.map(|c| C::from(c.re));
    for _ in 0..60 {
        let (f, jacobian) = system.residual_and_jacobian(&y, p);
        if system.relative_residual(&y, p) <= 1e-13 {
            return Some(S::Symmetry::canonical(&y));
        }
        let (fr, jr) = (
            DVector::from_fn(N, |r, _| f[r].re),
            DMatrix::from_fn(N, N, |r, c| jacobian[(r, c)].re),
        );
        let step = jr.svd(true, true).solve(&(-fr), 1e-9 * jacobian.norm()).ok()?;
        if !step.iter().all(|c| c.is_finite()) {
            return None;
        }
        y += SVector::<C, N>::from_fn(|i, _| C::from(step[i]));
    }
    None
}
