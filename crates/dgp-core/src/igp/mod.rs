//! Inverse geometrico-static problems (thesis sections 3.1, 4.1.1-4.1.3): n pose variables of
//! an n-cable robot are assigned; find every equilibrium compatible with them, with its cable
//! lengths (3.8) and tensions.
//!
//! Assignments:
//! * spatial (3 to 6 cables, and 2 cables with G assigned as a check of the planar case): an
//!   optional rotation (3 variables) plus platform points constrained to planes, as many as
//!   the cables left: position of G = three planes through G; a fourth platform point on a
//!   plane; G on a line = two planes. Solved by monodromy at a random point of the same
//!   family, then parameter homotopy to the user's data (see `families`).
//! * planar (2 cables, section 4.1.1): theta and x, theta and z, theta and a wanted G
//!   (nearest equilibrium), or G (see `planar`).
//!
//! Generic counts of non-trivial complex solutions (trivial ones, B_i = A_i, are discarded):
//!
//! | cables | assigned                          | solutions | established by |
//! |--------|-----------------------------------|-----------|----------------|
//! | 2      | theta, x / theta, z / G           | 1 / 2 / 8 | thesis 4.1.1   |
//! | 3      | orientation / G                   | 1 / 24    | thesis 4.1.2   |
//! | 4      | orientation, G on a plane         | 5 (4 for a plane parallel to the load) | thesis 4.1.3.1 |
//! | 4      | G, a fifth point on a plane       | 32        | thesis 4.1.3.2 |
//! | 5      | orientation, G on a line          | 3         | monodromy here, and the degree of det M(t) (tests) |
//! | 6      | the whole pose                    | 1         | a linear system in the tensions |

pub mod families;
pub mod planar;

use crate::equilibria::{classify_pose, solve_equilibria, Equilibrium, Flag};
use crate::error::{DgpError, Result};
use crate::model::geometry::quaternion;
use crate::model::pose::motion_in_words;
use crate::model::{rotation, Vec3};
use crate::robot::Robot;
use crate::taut::SolveOptions;
use continuation::certify::certify_ends;
use continuation::endgame::EndgameOptions;
use continuation::harvest::{harvest_from, Effort, Extended, Harvest, HarvestOptions};
use continuation::monodromy::{monodromy, MonodromyOptions};
use continuation::solve::{
    cluster_ends, group_continua, local_tangent, real_point_near, solve_to_the_end, EndCounts, EndKind,
};
use continuation::tracker::condition_number;
use families::{FixedOrientation, FixedParams, FreeOrientation, FreeParams, Seeded};
use nalgebra::{Matrix3, SVector, Vector3, Vector4};
use num_complex::Complex64 as C;
use planar::{Mode, PlanarRobot, PlanarSolution};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// A robot without cable lengths: those are outputs of the inverse problem.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Geometry {
    pub a: Vec<[f64; 3]>,
    /// Platform anchors in the platform frame.
    pub b: Vec<[f64; 3]>,
    /// The load point G in the platform frame.
    pub g: [f64; 3],
    pub load: [f64; 3],
}

/// A platform point (platform frame, like b) constrained to the plane normal . P = offset
/// (fixed frame).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct PointOnPlane {
    pub point: [f64; 3],
    pub normal: [f64; 3],
    pub offset: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Assignment {
    /// An optional rotation matrix (rows; maps platform vectors to the fixed frame) and
    /// points on planes: 3 for the rotation plus one per plane must equal the cables.
    Spatial {
        rotation: Option<[[f64; 3]; 3]>,
        planes: Vec<PointOnPlane>,
    },
    /// Two cables: theta (radians) in operation mode I or II, and x or z of G in the plane frame.
    AngleAndX {
        theta: f64,
        mode: Mode,
        x: f64,
    },
    AngleAndZ {
        theta: f64,
        mode: Mode,
        z: f64,
    },
    /// Two cables: theta and a wanted (x, z) of G; the stationary points of the distance.
    AngleAndNearest {
        theta: f64,
        mode: Mode,
        x: f64,
        z: f64,
    },
    /// Two cables: (x, z) of G in the plane frame; both modes.
    PlanarPosition {
        x: f64,
        z: f64,
    },
}

/// One potential configuration, in the user's units.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct IgpSolution {
    pub position: [C; 3],
    pub quaternion: [C; 4],
    pub rotation: [[C; 3]; 3],
    pub lengths: Vec<C>,
    pub tensions: Vec<C>,
    pub is_real: bool,
    /// Largest relative residual of the unscaled equilibrium and constraint equations.
    pub residual: f64,
    /// Condition number of the Jacobian (dimensionless frame); spatial cases only.
    pub condition: Option<f64>,
    /// Two cables: the operation mode and theta.
    pub mode: Option<Mode>,
    pub theta: Option<C>,
    /// Nearest-equilibrium case: distance of G to the wanted position.
    pub distance: Option<f64>,
    /// For real solutions with positive lengths: flag (-1 negative tension, 0 nonnegative,
    /// 1 also stable), reduced-Hessian eigenvalues and stability.
    pub equilibrium: Option<Equilibrium>,
    /// Paths of the generic set that end here at a special target: more than one for a
    /// singular solution.
    #[serde(default = "crate::taut::one")]
    pub multiplicity: usize,
    /// Proven: a box around the solution (in the dimensionless frame) holds exactly one
    /// solution (Krawczyk's test), or `multiplicity` counted with multiplicity for a
    /// singular one, and it overlaps no other solution's box.
    #[serde(default)]
    pub certified: bool,
}

/// How the paths of the generic set ended at a special target (a position on a base
/// anchor, the identity rotation, aligned anchors...): there some paths end at infinity,
/// several at one singular solution, or on a set of solutions of positive dimension, and
/// the generic count is only an upper bound. Every path is then tracked to the end
/// (`continuation::solve`) and the report says what its ends are.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct IgpEnds {
    /// Paths tracked from the generic set.
    pub paths: usize,
    /// Isolated finite solutions counted with multiplicity (trivial ones included).
    pub finite: usize,
    /// Distinct isolated solutions (trivial ones included).
    pub isolated: usize,
    /// Distinct singular isolated solutions.
    pub singular: usize,
    pub at_infinity: usize,
    /// Paths at infinity confirmed by the end game's estimates (the rest judged by growth).
    pub at_infinity_confirmed: usize,
    pub failed: usize,
    /// Why the first failed path failed.
    pub first_failure: Option<String>,
    pub positive_dimensional: Vec<IgpContinuum>,
}

/// A set of solutions of positive dimension of an IGP: a continuum of poses that all meet
/// the assignment.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct IgpContinuum {
    pub dimension: usize,
    /// Paths of the generic set that end on it.
    pub paths: usize,
    /// A point of it reached by a path (None when some cable has zero length there).
    pub point: Option<IgpSolution>,
    /// A real point of it, where one was found.
    pub real_point: Option<IgpSolution>,
    /// What moves along it, in words.
    pub moves: String,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct IgpReport {
    pub case: String,
    /// Known generic count for this assignment (None when not established).
    pub expected: Option<usize>,
    /// Count at a random complex point of the same family (monodromy), spatial cases only.
    pub generic: Option<usize>,
    pub found: usize,
    /// Real solutions first.
    pub solutions: Vec<IgpSolution>,
    /// End points discarded because some B_i = A_i (zero cable length).
    pub trivial: usize,
    pub paths_tracked: usize,
    /// Every solution was found (never for a cancelled solve).
    pub complete: bool,
    /// Proven that no solution is missing: the count is established for the assignment and
    /// met by the generic set, every end point is certified and distinct, and their count
    /// with multiplicity is the generic one (an upper bound of the isolated solutions at
    /// any data), or at a special target every path was finished, at finite points all
    /// certified or at confirmed limits at infinity, with no set of positive dimension
    /// (the parameter homotopy theorem, as for a special group of the DGP).
    #[serde(default)]
    pub proven_complete: bool,
    /// The solve was cancelled (`SolveOptions::progress`) before it tracked every path.
    #[serde(default)]
    pub cancelled: bool,
    /// At a special target: how every path of the generic set ended (see `IgpEnds`).
    #[serde(default)]
    pub ends: Option<IgpEnds>,
}

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}
fn c3(p: Vector3<f64>) -> Vec3 {
    p.map(C::from)
}
fn finite(values: &[f64], what: &str) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(DgpError::InvalidOption(format!("{what} has a non-finite value")))
    }
}

impl Geometry {
    pub fn cables(&self) -> usize {
        self.a.len()
    }

    pub fn validate(&self) -> Result<()> {
        // A robot with placeholder lengths of the base's size checks everything but the
        // lengths, with tolerances relative to that size whatever the units.
        let (_, spread, _) = self.scaling();
        let size = if spread.is_finite() && spread > 0.0 {
            spread
        } else {
            1.0
        };
        Robot {
            a: self.a.clone(),
            b: self.b.clone(),
            g: self.g,
            load: self.load,
            lengths: vec![size; self.a.len()],
        }
        .validate_distinct_anchors()?;
        if self.a.len() < 2 {
            return Err(DgpError::InvalidRobot("the inverse problem needs 2 to 6 cables".into()));
        }
        Ok(())
    }

    /// Internal frame: origin at the centroid of the base anchors, lengths divided by the
    /// RMS distance of the anchors to it, forces by |F|.
    fn scaling(&self) -> (Vector3<f64>, f64, f64) {
        let n = self.a.len() as f64;
        let centre = self.a.iter().map(|&p| v3(p)).sum::<Vector3<f64>>() / n;
        let spread = (self.a.iter().map(|&p| (v3(p) - centre).norm_squared()).sum::<f64>() / n).sqrt();
        (centre, spread, v3(self.load).norm())
    }
}

fn check_rotation(r: &[[f64; 3]; 3]) -> Result<Matrix3<f64>> {
    finite(&r.concat(), "the rotation")?;
    let m = Matrix3::from_fn(|i, j| r[i][j]);
    let error = (m.transpose() * m - Matrix3::identity()).abs().max();
    if error > 1e-6 || m.determinant() < 0.0 {
        return Err(DgpError::InvalidOption(format!(
            "the orientation is not a rotation matrix (|R^T R - I| = {error:.1e}, det R = {:.6})",
            m.determinant()
        )));
    }
    // Re-orthonormalise the rounding away (polar factor).
    let svd = m.svd(true, true);
    Ok(svd.u.unwrap() * svd.v_t.unwrap())
}

fn check_plane(k: usize, plane: &PointOnPlane) -> Result<Vector3<f64>> {
    finite(
        &[plane.point.as_slice(), plane.normal.as_slice(), &[plane.offset]].concat(),
        &format!("plane {}", k + 1),
    )?;
    let n = v3(plane.normal);
    if n.norm() == 0.0 {
        return Err(DgpError::InvalidOption(format!(
            "plane {}: the normal has zero length",
            k + 1
        )));
    }
    Ok(n)
}

/// Solve the inverse problem.
pub fn solve_igp(geometry: &Geometry, assignment: &Assignment, opts: &SolveOptions) -> Result<IgpReport> {
    geometry.validate()?;
    let m = geometry.cables();
    match assignment {
        Assignment::Spatial { rotation, planes } => {
            let rotation = rotation.as_ref().map(check_rotation).transpose()?;
            let normals = planes
                .iter()
                .enumerate()
                .map(|(k, p)| check_plane(k, p))
                .collect::<Result<Vec<_>>>()?;
            let assigned = 3 * rotation.is_some() as usize + planes.len();
            if assigned != m {
                return Err(DgpError::InvalidOption(format!(
                    "a {m}-cable robot needs {m} assigned pose variables, got {assigned} ({}{} plane constraint{})",
                    if rotation.is_some() {
                        "3 for the rotation and "
                    } else {
                        ""
                    },
                    planes.len(),
                    if planes.len() == 1 { "" } else { "s" }
                )));
            }
            if rotation.is_some() && m < 3 {
                return Err(DgpError::InvalidOption(
                    "with 2 cables give the in-plane angle theta, not a rotation matrix".into(),
                ));
            }
            spatial(geometry, rotation, planes, &normals, opts)
        }
        _ => {
            if m != 2 {
                return Err(DgpError::InvalidOption(format!(
                    "the planar assignments are for 2 cables, the robot has {m}"
                )));
            }
            planar_case(geometry, assignment)
        }
    }
}

/// The known count of an assignment (see the table in the module documentation).
fn expected_count(geometry: &Geometry, rotation: bool, planes: &[PointOnPlane]) -> Option<usize> {
    let m = geometry.cables();
    let at_g = |p: &PointOnPlane| p.point == geometry.g;
    match (m, rotation) {
        (3, true) | (6, true) => Some(1),
        (4, true) => {
            let n = v3(planes[0].normal).normalize();
            let vertical = n.dot(&v3(geometry.load).normalize()).abs() < 1e-9;
            Some(if vertical { 4 } else { 5 })
        }
        (5, true) => Some(3),
        (3, false) if planes.iter().all(at_g) && independent_normals(planes) => Some(24),
        (4, false) if independent_normals(&planes.iter().filter(|p| at_g(p)).copied().collect::<Vec<_>>()) => Some(32),
        _ => None,
    }
}

/// Three planes whose unit normals span space (normals of any length: the test is on the
/// unit ones, so it does not depend on how the planes were written).
fn independent_normals(planes: &[PointOnPlane]) -> bool {
    let unit = |p: &PointOnPlane| v3(p.normal).normalize();
    planes.len() == 3
        && Matrix3::from_columns(&[unit(&planes[0]), unit(&planes[1]), unit(&planes[2])])
            .determinant()
            .abs()
            > 1e-9
}

/// Generic solution sets, computed once per family structure and reused.
type Cached = Arc<dyn std::any::Any + Send + Sync>;
fn generic_cache() -> &'static Mutex<HashMap<String, Cached>> {
    static CACHE: OnceLock<Mutex<HashMap<String, Cached>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// Monodromy loops in a row that find nothing new before the generic set is complete.
const STALL_LOOPS: usize = 10;

/// A family's generic parameters with all their solutions.
type GenericSet<P, const N: usize> = Arc<(P, Vec<SVector<C, N>>)>;

/// The family's generic solution set, and whether a cancel cut its monodromy short (such a
/// set is not cached).
fn generic_set<F, const N: usize, const N1: usize>(
    family: &F,
    key: String,
    opts: &SolveOptions,
) -> (GenericSet<F::Params, N>, bool)
where
    F: Seeded<N, N1>,
    F::Params: 'static,
{
    let key = format!("{key}/{}", opts.seed);
    if let Some(hit) = generic_cache().lock().unwrap().get(&key) {
        if let Ok(set) = hit.clone().downcast::<(F::Params, Vec<SVector<C, N>>)>() {
            return (set, false);
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0x1f9_2014);
    let (base, z0) = family.seed(&mut rng);
    let loops = MonodromyOptions {
        stall_loops: STALL_LOOPS,
        max_loops: 400,
        target: None,
        tracker: opts.tracker.cautious(),
        progress: opts.progress.clone(),
    };
    let found = monodromy::<F, N, N1>(family, &base, vec![z0], &mut rng, &loops);
    let set = Arc::new((base, found.solutions));
    if !found.cancelled {
        generic_cache().lock().unwrap().insert(key, set.clone());
    }
    (set, found.cancelled)
}

/// Relative length below which a cable counts as zero (a trivial solution B_i = A_i).
const TRIVIAL_LENGTH: f64 = 1e-7;

fn spatial(
    geometry: &Geometry,
    rotation_given: Option<Matrix3<f64>>,
    planes: &[PointOnPlane],
    normals: &[Vector3<f64>],
    opts: &SolveOptions,
) -> Result<IgpReport> {
    let m = geometry.cables();
    let (centre, length, force) = geometry.scaling();
    let g = v3(geometry.g);
    let scaled_a: Vec<Vec3> = geometry.a.iter().map(|&p| c3((v3(p) - centre) / length)).collect();
    let scaled_b: Vec<Vec3> = geometry.b.iter().map(|&p| c3((v3(p) - g) / length)).collect();
    let load = c3(v3(geometry.load) / force);
    // Plane k in internal units: n.(x + R p) = d with |n| = 1.
    let scaled_planes: Vec<(Vec3, Vec3, C)> = planes
        .iter()
        .zip(normals)
        .map(|(p, n)| {
            let unit = n / n.norm();
            (
                c3(unit),
                c3((v3(p.point) - g) / length),
                C::from((p.offset / n.norm() - unit.dot(&centre)) / length),
            )
        })
        .collect();
    let expected = expected_count(geometry, rotation_given.is_some(), planes);
    let case = match rotation_given {
        Some(_) => format!("{m} cables, orientation and {} plane constraint(s) on G", planes.len()),
        None => format!("{m} cables, {} platform point(s) on planes", planes.len()),
    };
    let ends = match (rotation_given, m) {
        (Some(r), 3) => fixed::<3, 6, 7>(&scaled_a, &scaled_b, load, &r, &scaled_planes, opts),
        (Some(r), 4) => fixed::<4, 7, 8>(&scaled_a, &scaled_b, load, &r, &scaled_planes, opts),
        (Some(r), 5) => fixed::<5, 8, 9>(&scaled_a, &scaled_b, load, &r, &scaled_planes, opts),
        (Some(r), 6) => fixed::<6, 9, 10>(&scaled_a, &scaled_b, load, &r, &scaled_planes, opts),
        (None, 2) => free::<2, 9, 10>(&scaled_a, &scaled_b, load, &scaled_planes, opts),
        (None, 3) => free::<3, 10, 11>(&scaled_a, &scaled_b, load, &scaled_planes, opts),
        (None, 4) => free::<4, 11, 12>(&scaled_a, &scaled_b, load, &scaled_planes, opts),
        (None, 5) => free::<5, 12, 13>(&scaled_a, &scaled_b, load, &scaled_planes, opts),
        (None, 6) => free::<6, 13, 14>(&scaled_a, &scaled_b, load, &scaled_planes, opts),
        _ => unreachable!("checked by the caller"),
    };
    let to_user = |end: &EndPoint| {
        let x = end.x * C::from(length) + c3(centre);
        let lambda: Vec<C> = end.lambda.iter().map(|&l| l * (force / length)).collect();
        user_solution(geometry, x, end.q, &lambda, Some(end.condition), planes).map(|mut s| {
            s.multiplicity = end.multiplicity;
            s.certified = end.certified;
            s
        })
    };
    let mut trivial = 0;
    let mut solutions = Vec::new();
    for end in &ends.points {
        match to_user(end) {
            Some(s) => solutions.push(s),
            None => trivial += 1,
        }
    }
    sort_solutions(&mut solutions, length);
    let found = solutions.len();
    let special = ends.special.map(|special| IgpEnds {
        positive_dimensional: special
            .continua
            .iter()
            .map(|c| IgpContinuum {
                dimension: c.dimension,
                paths: c.paths,
                point: to_user(&c.point),
                real_point: c.real_point.as_ref().and_then(to_user),
                moves: c.moves.clone(),
            })
            .collect(),
        ..special.counts
    });
    // at a special target every path was finished, or the report says how many failed
    let complete = match &special {
        Some(ends) => ends.failed == 0,
        None => expected.map_or(found == ends.generic, |e| found == e),
    };
    let all_certified = ends.points.iter().all(|p| p.certified);
    let with_multiplicity: usize = ends.points.iter().map(|p| p.multiplicity).sum();
    let proven_complete = !ends.cancelled
        && all_certified
        && expected == Some(ends.generic)
        && match &special {
            None => with_multiplicity == ends.generic,
            Some(e) => e.failed == 0 && e.positive_dimensional.is_empty() && e.at_infinity == e.at_infinity_confirmed,
        };
    Ok(IgpReport {
        case,
        expected,
        generic: Some(ends.generic),
        found,
        solutions,
        trivial,
        paths_tracked: ends.paths,
        complete: complete && !ends.cancelled,
        proven_complete,
        cancelled: ends.cancelled,
        ends: special,
    })
}

/// End points of a spatial solve in internal units.
struct Ends {
    points: Vec<EndPoint>,
    generic: usize,
    paths: usize,
    cancelled: bool,
    /// Where the target is special: what every path's end is.
    special: Option<SpecialEnds>,
}

struct EndPoint {
    x: Vec3,
    q: Vector4<C>,
    lambda: Vec<C>,
    condition: f64,
    multiplicity: usize,
    /// Proven a distinct solution (`IgpSolution::certified`).
    certified: bool,
}

struct SpecialEnds {
    /// The counts (the sets of positive dimension apart, in `continua`).
    counts: IgpEnds,
    continua: Vec<ContinuumEnds>,
}

struct ContinuumEnds {
    dimension: usize,
    paths: usize,
    point: EndPoint,
    real_point: Option<EndPoint>,
    moves: String,
}

fn fixed<const M: usize, const N: usize, const N1: usize>(
    a: &[Vec3],
    b: &[Vec3],
    load: Vec3,
    r: &Matrix3<f64>,
    planes: &[(Vec3, Vec3, C)],
    opts: &SolveOptions,
) -> Ends {
    let rot = r.map(C::from);
    let q = quaternion_of(&rot);
    let target = FixedParams::<M> {
        a: std::array::from_fn(|i| a[i]),
        arm: std::array::from_fn(|i| rot * b[i]),
        load,
        n: std::array::from_fn(|k| planes.get(k).map_or(Vec3::zeros(), |p| p.0)),
        // With the rotation known, a point P on a plane puts G on the shifted plane.
        d: std::array::from_fn(|k| planes.get(k).map_or(C::from(0.0), |p| p.2 - p.0.dot(&(rot * p.1)))),
    };
    solve_in_family::<_, N, N1>(&FixedOrientation::<M>, format!("fixed{M}"), &target, opts, |z| {
        (Vec3::new(z[0], z[1], z[2]), q, (0..M).map(|i| z[3 + i]).collect())
    })
}

/// Track the family's generic solution set (monodromy, cached) to the target, and read the
/// pose and lambdas off each end point with `split`.
fn solve_in_family<F, const N: usize, const N1: usize>(
    family: &F,
    key: String,
    target: &F::Params,
    opts: &SolveOptions,
    split: impl Fn(&SVector<C, N>) -> (Vec3, Vector4<C>, Vec<C>),
) -> Ends
where
    F: Seeded<N, N1>,
    F::Params: 'static,
{
    let (generic, cancelled) = generic_set::<F, N, N1>(family, key, opts);
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let expected = Some(generic.1.len());
    let (mut harvest, mut effort) = (
        Harvest::default(),
        Effort {
            cancelled,
            ..Effort::default()
        },
    );
    let harvest_opts = HarvestOptions {
        tracker: opts.tracker,
        retries: opts.retries,
        real_target: true,
        progress: opts.progress.clone(),
        extended: Extended::Never,
        first_rounds_only: false,
        crossings_at: None,
    };
    harvest_from::<F, N, N1>(
        family,
        &generic.0,
        &generic.1,
        target,
        expected,
        &harvest_opts,
        &mut rng,
        &mut harvest,
        &mut effort,
    );
    let end_point = |z: &SVector<C, N>, multiplicity: usize, certified: bool| {
        let (x, q, lambda) = split(z);
        EndPoint {
            x,
            q,
            lambda,
            condition: condition_number(&family.residual_and_jacobian(z, target).1),
            multiplicity,
            certified,
        }
    };
    // which end points are proven distinct solutions (none when certificates are off)
    let proven = |points: &[SVector<C, N>], multiplicities: &[usize]| -> Vec<bool> {
        if !opts.certify || points.is_empty() {
            return vec![false; points.len()];
        }
        let proofs = certify_ends::<F, N, N1>(family, points, multiplicities, target, true);
        (0..points.len()).map(|i| proofs.is_distinct(i)).collect()
    };
    if harvest.points.points().len() != generic.1.len() && !effort.cancelled {
        // a special target: the generic count is an upper bound, so say what the ends are
        let solve = solve_to_the_end::<F, N, N1>(
            family,
            &generic.0,
            &generic.1,
            target,
            &harvest_opts,
            &EndgameOptions::default(),
            // the ray at a random angle: from the first round's crossings, the paths onto
            // the circles of poses with G on a base anchor ended at q = (1, 1, -1, 1) / 2,
            // where the set's tangent picked up the tensions (0.3 %), instead of at
            // generic points of the circles
            None,
            &mut rng,
        );
        if !solve.effort.cancelled {
            let clusters = cluster_ends::<F, N, N1>(family, target, &solve.ends);
            let isolated: Vec<_> = clusters
                .iter()
                .filter(|c| !matches!(c.kind, EndKind::PositiveDimensional { .. }))
                .collect();
            let ends = EndCounts::of(&solve.ends);
            let counts = IgpEnds {
                paths: ends.paths,
                finite: isolated.iter().map(|c| c.paths).sum(),
                isolated: isolated.len(),
                singular: isolated.iter().filter(|c| c.kind == EndKind::Singular).count(),
                at_infinity: ends.at_infinity,
                at_infinity_confirmed: ends.at_infinity_confirmed,
                failed: ends.failed,
                first_failure: ends.first_failure,
                positive_dimensional: Vec::new(),
            };
            let continua = group_continua::<F::Symmetry, N>(&clusters)
                .into_iter()
                .map(|set| {
                    let real = real_point_near::<F, N, N1>(family, &set.point, target);
                    let tangent = real
                        .as_ref()
                        .map(|r| local_tangent::<F, N, N1>(family, r, target))
                        .filter(|t| !t.is_empty())
                        .unwrap_or(set.tangent);
                    let at = real.as_ref().unwrap_or(&set.point);
                    ContinuumEnds {
                        dimension: set.dimension,
                        paths: set.paths,
                        point: end_point(&set.point, 1, false),
                        real_point: real.as_ref().map(|r| end_point(r, 1, false)),
                        moves: tangent.first().map_or("no free direction found".into(), |t| {
                            motion_in_words(
                                t,
                                at,
                                family.quaternion_at(),
                                family.tensions_at(),
                                "the tensions per unit length",
                            )
                        }),
                    }
                })
                .collect();
            let points: Vec<SVector<C, N>> = isolated.iter().map(|c| c.point).collect();
            let multiplicities: Vec<usize> = isolated.iter().map(|c| c.multiplicity()).collect();
            let certified = proven(&points, &multiplicities);
            return Ends {
                points: (0..points.len())
                    .map(|i| end_point(&points[i], multiplicities[i], certified[i]))
                    .collect(),
                generic: generic.1.len(),
                paths: effort.paths + solve.effort.paths,
                cancelled: false,
                special: Some(SpecialEnds { counts, continua }),
            };
        }
        effort.cancelled = true;
    }
    let points = harvest.points.points();
    let certified = if effort.cancelled {
        vec![false; points.len()]
    } else {
        proven(points, &vec![1; points.len()])
    };
    Ends {
        points: points
            .iter()
            .zip(certified)
            .map(|(z, certified)| end_point(z, 1, certified))
            .collect(),
        generic: generic.1.len(),
        paths: effort.paths,
        cancelled: effort.cancelled,
        special: None,
    }
}

fn free<const M: usize, const N: usize, const N1: usize>(
    a: &[Vec3],
    b: &[Vec3],
    load: Vec3,
    planes: &[(Vec3, Vec3, C)],
    opts: &SolveOptions,
) -> Ends {
    let at_g: [bool; M] = std::array::from_fn(|k| planes[k].1.norm() == 0.0);
    let target = FreeParams::<M> {
        a: std::array::from_fn(|i| a[i]),
        b: std::array::from_fn(|i| b[i]),
        load,
        n: std::array::from_fn(|k| planes[k].0),
        p: std::array::from_fn(|k| planes[k].1),
        d: std::array::from_fn(|k| planes[k].2),
    };
    let family = FreeOrientation::<M> { at_g };
    let key = format!(
        "free{M}:{}",
        at_g.iter().map(|&g| if g { 'g' } else { 'p' }).collect::<String>()
    );
    solve_in_family::<_, N, N1>(&family, key, &target, opts, |z| {
        (
            Vec3::new(z[0], z[1], z[2]),
            Vector4::new(z[3], z[4], z[5], z[6]),
            (0..M).map(|i| z[7 + i]).collect(),
        )
    })
}

/// A solution in the user's units with lengths, tensions, residual and classification; None
/// for a trivial one (some cable of zero length).
fn user_solution(
    geometry: &Geometry,
    x: Vec3,
    q: Vector4<C>,
    lambda: &[C],
    condition: Option<f64>,
    planes: &[PointOnPlane],
) -> Option<IgpSolution> {
    let (_, scale, force) = geometry.scaling();
    let rot = rotation(&q);
    let g = c3(v3(geometry.g));
    let mut lengths = Vec::new();
    for (i, &a) in geometry.a.iter().enumerate() {
        let d = c3(v3(a)) - x - rot * (c3(v3(geometry.b[i])) - g);
        let length = d.dot(&d).sqrt();
        if length.norm() < TRIVIAL_LENGTH * scale {
            return None;
        }
        lengths.push(if length.re < 0.0 { -length } else { length });
    }
    let tensions: Vec<C> = lambda.iter().zip(&lengths).map(|(l, r)| l * r).collect();
    let size = 1.0 + x.norm() / scale + lambda.iter().map(|l| l.norm() * scale / force).fold(0.0, f64::max);
    let imaginary = x
        .iter()
        .map(|c| c.im.abs() / scale)
        .chain(q.iter().map(|c| c.im.abs()))
        .chain(lambda.iter().map(|l| l.im.abs() * scale / force));
    let is_real = imaginary.fold(0.0, f64::max) <= crate::model::pose::REAL_TOLERANCE * size;
    let residual = user_residual(geometry, &x, &rot, lambda, planes);
    let quaternion = [q[0], q[1], q[2], q[3]];
    let equilibrium = is_real.then(|| {
        let robot = Robot {
            a: geometry.a.clone(),
            b: geometry.b.clone(),
            g: geometry.g,
            load: geometry.load,
            lengths: lengths.iter().map(|l| l.re).collect(),
        };
        let group: Vec<usize> = (0..geometry.cables()).collect();
        let real_rot = rot.map(|c| c.re);
        let taut: Vec<f64> = tensions.iter().map(|t| t.re).collect();
        classify_pose(
            &robot,
            &group,
            &x.map(|c| c.re),
            &real_rot,
            quaternion.map(|c| c.re),
            &taut,
            residual,
        )
    });
    Some(IgpSolution {
        position: [x[0], x[1], x[2]],
        quaternion,
        rotation: std::array::from_fn(|r| std::array::from_fn(|c| rot[(r, c)])),
        lengths,
        tensions,
        is_real,
        residual,
        condition,
        mode: None,
        theta: None,
        distance: None,
        equilibrium,
        multiplicity: 1,
        certified: false,
    })
}

/// Largest relative residual of force and moment balance and of the plane constraints, in
/// the user's units.
fn user_residual(geometry: &Geometry, x: &Vec3, rot: &Matrix3<C>, lambda: &[C], planes: &[PointOnPlane]) -> f64 {
    let g = c3(v3(geometry.g));
    let load = c3(v3(geometry.load));
    let (mut force, mut moment) = (load, x.cross(&load));
    let (mut force_scale, mut moment_scale) = (load.norm(), x.norm() * load.norm());
    for (i, &a) in geometry.a.iter().enumerate() {
        let a = c3(v3(a));
        let arm = rot * (c3(v3(geometry.b[i])) - g);
        force += (a - x - arm) * lambda[i];
        moment += (x + arm).cross(&a) * lambda[i];
        force_scale += lambda[i].norm() * (a.norm() + x.norm() + arm.norm());
        moment_scale += lambda[i].norm() * (x.norm() + arm.norm()) * a.norm();
    }
    // a moment is measured against force times the robot's size too: with G on a base
    // anchor and only that cable loaded, every moment term vanishes
    let (_, length, _) = geometry.scaling();
    let mut worst = (force.norm() / force_scale).max(moment.norm() / (moment_scale + force_scale * length));
    for p in planes {
        let n = c3(v3(p.normal));
        let point = x + rot * (c3(v3(p.point)) - g);
        let value = n.dot(&point) - p.offset;
        let scale = n.norm() * (point.norm() + length) + p.offset.abs();
        worst = worst.max(value.norm() / scale.max(f64::MIN_POSITIVE));
    }
    worst
}

/// Real solutions first, then by position (in units of `length`, so that the order is the
/// same in any units) and orientation: an order that does not depend on the order in which
/// paths finished.
fn sort_solutions(solutions: &mut [IgpSolution], length: f64) {
    let key = |s: &IgpSolution| {
        let mut k = vec![if s.is_real { 0.0 } else { 1.0 }];
        let position = s.position.map(|c| c / length);
        let values = position.iter().chain(s.quaternion.iter());
        k.extend(values.clone().map(|c| (c.re * 1e8).round()));
        k.extend(values.map(|c| (c.im * 1e8).round()));
        k
    };
    solutions.sort_by(|u, v| {
        let (ku, kv) = (key(u), key(v));
        ku.iter()
            .zip(&kv)
            .map(|(a, b)| a.total_cmp(b))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
}

/// The plane frame of a 2-cable robot (columns x, y, z in fixed coordinates; origin A_1) and
/// the platform's (columns x', y', z' in platform coordinates; origin G).
pub struct PlanarFrames {
    pub plane: Matrix3<f64>,
    pub platform: Matrix3<f64>,
}

pub fn planar_frames(geometry: &Geometry) -> Result<PlanarFrames> {
    let down = v3(geometry.load).normalize();
    let span = v3(geometry.a[1]) - v3(geometry.a[0]);
    let horizontal = span - down * span.dot(&down);
    if horizontal.norm() <= 1e-9 * span.norm() {
        return Err(DgpError::InvalidRobot(
            "A_1 A_2 is parallel to the load: the plane of the cables is undetermined".into(),
        ));
    }
    let ex = horizontal.normalize();
    let plane = Matrix3::from_columns(&[ex, down.cross(&ex), down]);
    let g = v3(geometry.g);
    let (b1, b2) = (v3(geometry.b[0]) - g, v3(geometry.b[1]) - g);
    let normal = b1.cross(&b2);
    if normal.norm() <= 1e-9 * b1.norm().max(b2.norm()).max(f64::MIN_POSITIVE).powi(2) {
        return Err(DgpError::InvalidRobot(
            "G, B_1 and B_2 are collinear: the platform plane is undetermined".into(),
        ));
    }
    let ey = normal.normalize();
    let ex = (b2 - b1).normalize();
    let platform = Matrix3::from_columns(&[ex, ey, ex.cross(&ey)]);
    Ok(PlanarFrames { plane, platform })
}

fn planar_case(geometry: &Geometry, assignment: &Assignment) -> Result<IgpReport> {
    let frames = planar_frames(geometry)?;
    let (_, length, _) = geometry.scaling();
    let a1 = v3(geometry.a[0]);
    let g = v3(geometry.g);
    let in_plane = |v: Vector3<f64>| {
        [
            v.dot(&frames.plane.column(0)) / length,
            v.dot(&frames.plane.column(2)) / length,
        ]
    };
    let on_platform = |v: Vector3<f64>| {
        [
            v.dot(&frames.platform.column(0)) / length,
            v.dot(&frames.platform.column(2)) / length,
        ]
    };
    let robot = PlanarRobot {
        a2: in_plane(v3(geometry.a[1]) - a1),
        b: [on_platform(v3(geometry.b[0]) - g), on_platform(v3(geometry.b[1]) - g)],
    };
    let check = |v: f64, what: &str| finite(&[v], what);
    let (case, expected, found): (&str, usize, Vec<(PlanarSolution, Option<f64>)>) = match *assignment {
        Assignment::AngleAndX { theta, mode, x } => {
            check(theta, "theta")?;
            check(x, "x")?;
            (
                "2 cables, theta and x of G",
                1,
                planar::angle_and_x(&robot, mode, theta, x / length)?
                    .into_iter()
                    .map(|s| (s, None))
                    .collect(),
            )
        }
        Assignment::AngleAndZ { theta, mode, z } => {
            check(theta, "theta")?;
            check(z, "z")?;
            (
                "2 cables, theta and z of G",
                2,
                planar::angle_and_z(&robot, mode, theta, z / length)?
                    .into_iter()
                    .map(|s| (s, None))
                    .collect(),
            )
        }
        Assignment::AngleAndNearest { theta, mode, x, z } => {
            check(theta, "theta")?;
            check(x, "x")?;
            check(z, "z")?;
            let out = planar::angle_and_nearest(&robot, mode, theta, x / length, z / length)?;
            (
                "2 cables, theta and the equilibrium nearest to a wanted G",
                4,
                out.into_iter().map(|(s, d)| (s, Some(d * length))).collect(),
            )
        }
        Assignment::PlanarPosition { x, z } => {
            check(x, "x")?;
            check(z, "z")?;
            (
                "2 cables, position of G",
                8,
                planar::position(&robot, x / length, z / length)?
                    .into_iter()
                    .map(|s| (s, None))
                    .collect(),
            )
        }
        Assignment::Spatial { .. } => unreachable!("handled by the caller"),
    };
    let mut solutions = Vec::new();
    let mut trivial = 0;
    for (s, distance) in &found {
        let plane = frames.plane.map(C::from);
        let x = c3(a1) + plane * Vec3::new(s.x * length, C::from(0.0), s.z * length);
        let local = match s.mode {
            Mode::I => Matrix3::new(
                s.cos,
                C::from(0.0),
                s.sin,
                C::from(0.0),
                C::from(1.0),
                C::from(0.0),
                -s.sin,
                C::from(0.0),
                s.cos,
            ),
            Mode::II => Matrix3::new(
                s.cos,
                C::from(0.0),
                s.sin,
                C::from(0.0),
                C::from(-1.0),
                C::from(0.0),
                s.sin,
                C::from(0.0),
                -s.cos,
            ),
        };
        let rot = plane * local * frames.platform.map(C::from).transpose();
        let q = quaternion_of(&rot);
        let lambda: Vec<C> = s
            .lambda
            .iter()
            .map(|&l| l * (v3(geometry.load).norm() / length))
            .collect();
        match user_solution(geometry, x, q, &lambda, None, &[]) {
            Some(mut sol) => {
                sol.mode = Some(s.mode);
                sol.theta = Some(atan2(s.sin, s.cos));
                sol.distance = *distance;
                solutions.push(sol);
            }
            None => trivial += 1,
        }
    }
    if !matches!(assignment, Assignment::AngleAndNearest { .. }) {
        sort_solutions(&mut solutions, length);
    }
    let found = solutions.len();
    Ok(IgpReport {
        case: case.into(),
        expected: Some(expected),
        generic: None,
        found,
        solutions,
        trivial,
        paths_tracked: 0,
        complete: found == expected,
        // the planar cases' roots of one polynomial are not certified
        proven_complete: false,
        cancelled: false,
        ends: None,
    })
}

/// Complex angle from (cos, sin): -i log(cos + i sin).
fn atan2(s: C, c: C) -> C {
    -C::i() * (c + C::i() * s).ln()
}

/// The unit quaternion of a (possibly complex) rotation matrix (`geometry::quaternion`,
/// Shepperd's method), of canonical sign.
pub fn quaternion_of(r: &Matrix3<C>) -> Vector4<C> {
    let q = quaternion(r);
    let zv = SVector::<C, 7>::from_fn(|k, _| if k >= 3 { q[k - 3] } else { C::from(0.0) });
    let zv = crate::model::pose::canonical(&zv);
    Vector4::new(zv[3], zv[4], zv[5], zv[6])
}

/// The DGP at an IGP solution's lengths: every feasible equilibrium there, whether the
/// assigned pose is among them, and whether it is the only one (section 3.1: fed these
/// lengths, the robot may settle elsewhere).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FeasibilityCheck {
    /// (group, equilibrium) of every feasible configuration at these lengths.
    pub feasible: Vec<(Vec<usize>, Equilibrium)>,
    /// The assigned pose is an equilibrium of the full group found by the DGP.
    pub assigned_found: bool,
    /// The assigned pose is feasible and no other feasible configuration exists.
    pub unique: bool,
    /// Every group of the DGP was solved completely.
    pub complete: bool,
}

/// Relative pose distance below which a DGP solution is the assigned pose.
const SAME_POSE: f64 = 1e-6;

pub fn check_feasibility(geometry: &Geometry, solution: &IgpSolution, opts: &SolveOptions) -> Result<FeasibilityCheck> {
    if !solution.is_real {
        return Err(DgpError::InvalidOption(
            "only a real solution can be checked by the DGP".into(),
        ));
    }
    let robot = Robot {
        a: geometry.a.clone(),
        b: geometry.b.clone(),
        g: geometry.g,
        load: geometry.load,
        lengths: solution.lengths.iter().map(|l| l.re).collect(),
    };
    let results = solve_equilibria(&robot, None, opts)?;
    let scale = robot.length_scale();
    let x0 = solution.position.map(|c| c.re);
    let r0 = solution.rotation.map(|row| row.map(|c| c.re));
    let is_assigned = |e: &Equilibrium| {
        let dx = (0..3).map(|k| (e.position[k] - x0[k]).powi(2)).sum::<f64>().sqrt() / scale;
        let dr = e.rotation.map_or(f64::INFINITY, |r| {
            (0..9)
                .map(|k| (r[k / 3][k % 3] - r0[k / 3][k % 3]).powi(2))
                .sum::<f64>()
                .sqrt()
        });
        dx < SAME_POSE && dr < SAME_POSE
    };
    let full = robot.cables();
    let assigned_found = results
        .iter()
        .filter(|g| g.group.len() == full)
        .flat_map(|g| g.real.iter())
        .any(is_assigned);
    let feasible: Vec<(Vec<usize>, Equilibrium)> = results
        .iter()
        .flat_map(|g| {
            g.real
                .iter()
                .filter(|e| e.flag == Flag::Feasible)
                .map(move |e| (g.group.clone(), e.clone()))
        })
        .collect();
    let unique = feasible.len() == 1 && feasible[0].0.len() == full && is_assigned(&feasible[0].1);
    Ok(FeasibilityCheck {
        feasible,
        assigned_found,
        unique,
        complete: results.iter().all(|g| g.complete()),
    })
}
