//! Solving a robot's subproblem with a given group of taut cables: parameter homotopy from
//! the stored start system, automatic re-tracking of failed or jumped paths, an optional
//! from-scratch solve when solutions are still missing, refinement and reporting.

pub mod monodromy;
pub mod special;
use special::EndgameReport;
pub mod start_systems;

use crate::error::{DgpError, Result};
use crate::model::pose::{is_real, QuaternionSign};
use crate::model::system::TautCables;
use crate::model::{self, rotation, Params};
use crate::robot::{Robot, Scaling, Units, NEARLY_PARALLEL};
use continuation::certify::{certify_set, Certification, SetCertification};
use continuation::clusters::roots_near;
use continuation::endgame::EndgameOptions;
use continuation::endpoints::SolutionSet;
use continuation::harvest::{harvest_from, Crossings, Effort, Extended, Harvest, HarvestOptions};
use continuation::monodromy::MonodromyOptions;
use continuation::progress::Progress;
use continuation::tracker::{condition_number, TrackerOptions};
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use start_systems::{embedded_data, StartSystem, StartSystemData, EXPECTED_BOUNDARY_SOLUTIONS, EXPECTED_SOLUTIONS};
use std::sync::Arc;

/// DGP-Solver's "Method Type".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// Parameter homotopy from the stored start system (with re-tracking) only.
    Parameter,
    /// Parameter homotopy, completed by a from-scratch solve when solutions are missing.
    ParameterThenGeneral,
    /// From-scratch solve only (monodromy at a random complex point, then parameter
    /// homotopy to the robot), using no stored data.
    General,
}

impl std::str::FromStr for Method {
    type Err = DgpError;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().replace(['-', '_', ' '], "").as_str() {
            "parameter" | "param" | "1" => Ok(Method::Parameter),
            "parameterthengeneral" | "auto" | "default" | "2" => Ok(Method::ParameterThenGeneral),
            "general" | "3" => Ok(Method::General),
            _ => Err(DgpError::InvalidOption(format!(
                "unknown method '{s}' (use parameter, parameter-then-general or general)"
            ))),
        }
    }
}

#[derive(Clone, Debug)]
pub struct SolveOptions {
    pub method: Method,
    /// Start systems adapted to a family of robots (see `family_starts`); groups it does not
    /// hold start from the stored generic point.
    pub starts: Option<Arc<FamilyStarts>>,
    pub tracker: TrackerOptions,
    /// Re-tracking rounds of the parameter homotopy before it gives up on missing solutions.
    pub retries: usize,
    /// Seed of every random choice (gamma, intermediate points, monodromy loops).
    pub seed: u64,
    /// Certify every solution (Krawczyk's test, `continuation::certify`).
    pub certify: bool,
    /// Path counts and cancel flag shared with a watching thread: a cancelled solve returns
    /// what it found, reported cancelled and incomplete.
    pub progress: Option<Arc<Progress>>,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            method: Method::ParameterThenGeneral,
            starts: None,
            tracker: TrackerOptions::default(),
            retries: 3,
            seed: 1,
            certify: true,
            progress: None,
        }
    }
}

/// One solution of an all-taut subproblem, in the user's units.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TautSolution {
    /// Position of G in the fixed frame.
    pub position: [C; 3],
    /// Unit quaternion (q0, q1, q2, q3) of the platform orientation, sign chosen canonically.
    pub quaternion: [C; 4],
    /// Rotation matrix (rows), mapping platform-frame vectors to the fixed frame.
    pub rotation: [[C; 3]; 3],
    /// Cable tensions tau_i of the group's cables, in group order.
    pub tensions: Vec<C>,
    pub is_real: bool,
    /// Largest residual of the unscaled equations, each relative to the size of its terms.
    pub residual: f64,
    /// Infinity-norm condition number of the Jacobian at the solution (dimensionless frame).
    pub condition: f64,
    /// For the isolated zero-tension solutions of m = 2: the position in the group of the
    /// cable whose tension vanishes.
    pub zero_tension_cable: Option<usize>,
    /// Proven: exactly one solution lies in the certified box around the reported point (the
    /// box's centre), and that box is disjoint from the other solutions' (q ~ -q included).
    /// Its half-widths around each coordinate (real and imaginary parts) are
    /// `position_radius`, `orientation_radius` and `tension_radius`.
    #[serde(default)]
    pub certified: bool,
    /// Proven real: the box is centred on the real space (its centre is the point's real
    /// part) and the robot is real.
    #[serde(default)]
    pub real_certified: bool,
    /// The box's largest half-width over the coordinates, in the engine's dimensionless frame.
    #[serde(default)]
    pub box_radius: Option<f64>,
    /// Half-width of the box around each coordinate of the position (the user's length unit).
    #[serde(default)]
    pub position_radius: Option<f64>,
    /// Half-width around each coordinate of the quaternion.
    #[serde(default)]
    pub orientation_radius: Option<f64>,
    /// Half-width around each tension (the user's force unit), the largest over the cables.
    #[serde(default)]
    pub tension_radius: Option<f64>,
    /// Why the solution is not certified.
    #[serde(default)]
    pub not_certified: Option<String>,
    /// Paths of the start system ending at the solution: 1 for a nonsingular solution, its
    /// multiplicity for a singular one (special robots).
    #[serde(default = "one")]
    pub multiplicity: usize,
}

/// serde's default of a multiplicity: one path, a simple solution.
pub(crate) fn one() -> usize {
    1
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TautReport {
    /// 0-based indices of the taut cables.
    pub group: Vec<usize>,
    /// Known generic count of solutions with every tension nonzero, and the count found.
    pub expected: usize,
    pub found: usize,
    /// The same for the isolated zero-tension solutions (m = 2 only).
    pub expected_zero_tension: usize,
    pub found_zero_tension: usize,
    /// Every tension nonzero, real solutions first.
    pub solutions: Vec<TautSolution>,
    pub zero_tension: Vec<TautSolution>,
    pub paths_tracked: usize,
    pub rounds: usize,
    pub used_general: bool,
    /// True when every expected solution was found (never for a cancelled solve).
    pub complete: bool,
    /// The solve was cancelled (`SolveOptions::progress`) before it tracked every path.
    #[serde(default)]
    pub cancelled: bool,
    /// Solutions (zero-tension ones included) certified and pairwise distinct.
    #[serde(default)]
    pub certified: usize,
    /// The certified solutions reach the generic count: no solution is missing (see
    /// `verdict`).
    #[serde(default)]
    pub proven_complete: bool,
    /// "proven complete", "complete, not proven (why)" or "INCOMPLETE (found/expected)".
    #[serde(default)]
    pub verdict: String,
    /// Paths tracked from the start system (one per solution of a generic robot).
    #[serde(default)]
    pub paths: usize,
    /// Isolated finite solutions counted with multiplicity, and distinct.
    #[serde(default)]
    pub finite: usize,
    #[serde(default)]
    pub isolated: usize,
    /// Distinct singular isolated solutions (multiplicity above one).
    #[serde(default)]
    pub singular: usize,
    /// Paths ending at infinity, and those of them whose limit the end game confirmed there
    /// (the others judged by their growth).
    #[serde(default)]
    pub at_infinity: usize,
    #[serde(default)]
    pub at_infinity_confirmed: usize,
    /// Paths that could not be finished (for a generic robot's solve: the solutions short of
    /// the generic count).
    #[serde(default)]
    pub failed: usize,
    /// The group was solved as a special robot: every path tracked to its end by the end
    /// game (`special`), the counts above from its end points.
    #[serde(default)]
    pub special: bool,
    /// Sets of solutions of positive dimension that paths end on.
    #[serde(default)]
    pub positive_dimensional: Vec<special::SolutionContinuum>,
    /// Why two of the group's cables cannot both be taut (`Robot::unreachable_pair`): the
    /// group then has no real configuration and was not solved; empty otherwise.
    #[serde(default)]
    pub unreachable: String,
}

/// Solve the subproblem in which exactly the cables of `group` (0-based) are taut: on the
/// dimensionless robot (`Robot::dimensionless`), the report given back in the user's units.
pub fn solve_group(robot: &Robot, group: &[usize], opts: &SolveOptions) -> Result<TautReport> {
    robot.validate()?;
    validate_group(robot, group)?;
    let (unit, units) = robot.dimensionless();
    let mut report = solve_dimensionless(&unit, group, opts)?;
    report.scale_to_user_units(&units);
    Ok(report)
}

/// `solve_group` of a robot that is already dimensionless, in its units.
pub(crate) fn solve_dimensionless(unit: &Robot, group: &[usize], opts: &SolveOptions) -> Result<TautReport> {
    match group.len() {
        2 => solve_m::<2, 9, 10>(unit, group, opts),
        3 => solve_m::<3, 10, 11>(unit, group, opts),
        4 => solve_m::<4, 11, 12>(unit, group, opts),
        5 => solve_m::<5, 12, 13>(unit, group, opts),
        6 => solve_m::<6, 13, 14>(unit, group, opts),
        k => Err(DgpError::InvalidGroup(format!(
            "{k} taut cable{}: the homotopy engine handles groups of 2 to 6",
            if k == 1 { "" } else { "s" }
        ))),
    }
}

impl TautReport {
    /// A group with two cables that cannot reach (`Robot::unreachable_pair`): no real
    /// configuration has them both taut, so the group has no equilibrium, proven by the
    /// triangle inequality. Its solutions in the complex field are not computed: they are not
    /// configurations, and with cables far shorter than the anchors' distances they are
    /// too ill-conditioned for double precision.
    pub(crate) fn unreachable(group: &[usize], pair: &crate::robot::Unreachable) -> Self {
        let m = group.len();
        let reason = pair.describe();
        TautReport {
            group: group.to_vec(),
            expected: EXPECTED_SOLUTIONS[m],
            found: 0,
            expected_zero_tension: EXPECTED_BOUNDARY_SOLUTIONS[m],
            found_zero_tension: 0,
            solutions: Vec::new(),
            zero_tension: Vec::new(),
            paths_tracked: 0,
            rounds: 0,
            used_general: false,
            complete: true,
            cancelled: false,
            certified: 0,
            proven_complete: true,
            verdict: format!("proven: no real configuration ({reason}); complex solutions not computed"),
            paths: 0,
            finite: 0,
            isolated: 0,
            singular: 0,
            at_infinity: 0,
            at_infinity_confirmed: 0,
            failed: 0,
            special: false,
            positive_dimensional: Vec::new(),
            unreachable: reason,
        }
    }

    /// From a dimensionless robot's units to the user's: every solution, and the points of
    /// the sets of positive dimension.
    pub(crate) fn scale_to_user_units(&mut self, units: &Units) {
        let continua = self.positive_dimensional.iter_mut().flat_map(|c| {
            let real = c.real_point.as_mut();
            std::iter::once(&mut c.point).chain(real)
        });
        for s in self
            .solutions
            .iter_mut()
            .chain(self.zero_tension.iter_mut())
            .chain(continua)
        {
            s.scale_to_user_units(units);
        }
    }
}

impl TautSolution {
    /// Position, tensions and their radii from a dimensionless robot's units to the user's
    /// (the orientation and the relative figures have no unit).
    fn scale_to_user_units(&mut self, units: &Units) {
        units.point_to_user(
            &mut self.position,
            &mut self.tensions,
            &mut self.position_radius,
            &mut self.tension_radius,
        );
    }
}

/// Checks that `group` lists distinct cables of the robot (0-based).
pub fn validate_group(robot: &Robot, group: &[usize]) -> Result<()> {
    let n = robot.cables();
    let mut sorted = group.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    if sorted.len() != group.len() || group.iter().any(|&i| i >= n) {
        let numbers: Vec<usize> = group.iter().map(|i| i + 1).collect();
        return Err(DgpError::InvalidGroup(format!(
            "cables {numbers:?} are not distinct cables among 1..{n}"
        )));
    }
    Ok(())
}

impl SolveOptions {
    /// The options of the engine's solve at a target. Conjugate completion is on: a robot is
    /// real, and at the complex targets of family starts no conjugate passes its checks.
    /// The double-double last resort too, except after a from-scratch solve: its paths end
    /// where the first solve's did, and the last resort costs seconds a path.
    fn harvest(&self, extended: Extended) -> HarvestOptions {
        HarvestOptions {
            tracker: self.tracker,
            retries: self.retries,
            real_target: true,
            progress: self.progress.clone(),
            extended,
            first_rounds_only: false,
            crossings_at: None,
        }
    }
}

/// The options of a recovery harvest: with the double-double last resort or without it,
/// and for a group of nearly parallel cables its suspect paths re-tracked carefully and
/// finished in double-double arithmetic where double precision stops, with no rounds
/// through random points (in double precision they fail on the same last stretch).
fn recovery_harvest(opts: &SolveOptions, slender: bool, last_resort: bool) -> HarvestOptions {
    if slender {
        HarvestOptions {
            retries: opts.retries.min(1),
            ..opts.harvest(Extended::InRetracking)
        }
    } else if last_resort {
        opts.harvest(Extended::LastResort)
    } else {
        opts.harvest(Extended::Never)
    }
}

/// `harvest_from` on the all-taut system of m cables, every solution expected.
#[allow(clippy::too_many_arguments)]
fn harvest_group<const M: usize, const N: usize, const N1: usize>(
    start: &Params<M>,
    starts: &[SVector<C, N>],
    target: &Params<M>,
    expected_total: usize,
    options: &HarvestOptions,
    rng: &mut ChaCha8Rng,
    harvest: &mut Harvest<N, QuaternionSign>,
    effort: &mut Effort,
) {
    harvest_from::<TautCables<M>, N, N1>(
        &TautCables,
        start,
        starts,
        target,
        Some(expected_total),
        options,
        rng,
        harvest,
        effort,
    );
}

/// The start data of a group of m cables: the family's adapted start when `opts.starts`
/// holds one (true), else the stored generic start (false).
fn start_data<'a>(opts: &'a SolveOptions, group: &[usize], m: usize) -> Result<(&'a StartSystemData, bool)> {
    match opts.starts.as_ref().and_then(|f| f.get(group)) {
        Some(adapted) => Ok((adapted, true)),
        None => Ok((embedded_data(m)?, false)),
    }
}

fn solve_m<const M: usize, const N: usize, const N1: usize>(
    robot: &Robot,
    group: &[usize],
    opts: &SolveOptions,
) -> Result<TautReport> {
    if let Some(pair) = robot.unreachable_pair(group) {
        return Ok(TautReport::unreachable(group, &pair));
    }
    let target = robot.scaled_params::<M>(group);
    let expected_total = EXPECTED_SOLUTIONS[M] + EXPECTED_BOUNDARY_SOLUTIONS[M];
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed);
    let mut harvest = Harvest::default();
    let mut effort = Effort::default();

    // Nearly parallel cables make hard paths near the target, not special ends (see
    // `NEARLY_PARALLEL`): no first look for the end game, and a recovery that finishes
    // the paths in double-double arithmetic already in the careful re-tracking of the
    // first round's suspect paths: every such re-tracking in double precision failed on
    // the same last stretch (group 3-123 of a robot hanging 1e4 times its spread below its
    // anchors: the first round reached 64 of the 156 solutions, its paths failing 1e-4 to
    // 1e-3 before the target, the careful re-tracking 8 more, and two rounds through random
    // points, 10 s, 34 of the 84 missing). The end game only if the recovery falls short.
    let slender = robot.slenderness(group) > NEARLY_PARALLEL;
    let mut special_tried = false;
    // the end game's report when its only special ends are limits at infinity judged by growth
    let mut by_growth: Option<TautReport> = None;
    // where the first round's paths crossed the end game's start point
    let mut crossings = None;
    if opts.method != Method::General {
        let (data, adapted) = start_data(opts, group, M)?;
        let start = data.to_system::<M, N>()?;
        if !slender {
            // the first round and the re-tracking of its suspect paths only
            // the paths' crossings of the end game's start point kept, should it come to that
            let first_rounds = HarvestOptions {
                first_rounds_only: true,
                crossings_at: Some(EndgameOptions::default().start_radius),
                ..opts.harvest(Extended::Never)
            };
            harvest_group::<M, N, N1>(
                &start.params,
                &start.solutions,
                &target,
                expected_total,
                &first_rounds,
                &mut rng,
                &mut harvest,
                &mut effort,
            );
            crossings = harvest.crossings.take();
            if harvest.points.len() != expected_total && !effort.cancelled {
                // Short of the generic count, or over it: a special robot (paths to
                // infinity, to singular solutions, onto sets of solutions), or a generic one
                // with hard paths. The end game tells them apart before the recovery's
                // costly rounds.
                special_tried = true;
                if let Some(report) =
                    endgame::<M, N, N1>(robot, group, &target, &start, opts, crossings.as_ref(), &mut by_growth)
                {
                    return Ok(report);
                }
            }
        }
        // The recovery, unless the first round met the count (its end points are distinct
        // solutions: all of them, which the certificates below prove or refute); the
        // double-double last resort only after the generic start's paths, unless the
        // cables are nearly parallel.
        if harvest.points.len() != expected_total {
            let recovery = recovery_harvest(opts, slender, !adapted);
            harvest_group::<M, N, N1>(
                &start.params,
                &start.solutions,
                &target,
                expected_total,
                &recovery,
                &mut rng,
                &mut harvest,
                &mut effort,
            );
        }
        if adapted && harvest.points.len() < expected_total && !effort.cancelled {
            // Paths from starts adapted to a family's centre robot can all stall short of a
            // pair of huge solutions (|G| ~ 1e7 times the robot, condition ~1e22) that the
            // paths from the stored generic start reach: those paths next, before a solve
            // from scratch (groups 3-136 of sample 311, 3-256 and 4-1256 of sample 363, 3-346
            // of sample 1134 of the seed-1 study). With the random choices of a solve from
            // that start alone (a fresh generator of the same seed), it finds at least what
            // that solve finds.
            let generic = embedded_data(M)?.to_system::<M, N>()?;
            let mut generic_rng = ChaCha8Rng::seed_from_u64(opts.seed);
            harvest_group::<M, N, N1>(
                &generic.params,
                &generic.solutions,
                &target,
                expected_total,
                &opts.harvest(Extended::LastResort),
                &mut generic_rng,
                &mut harvest,
                &mut effort,
            );
        }
    }
    let used_general = match opts.method {
        Method::Parameter => false,
        Method::ParameterThenGeneral => harvest.points.len() < expected_total && !effort.cancelled,
        Method::General => true,
    };
    if used_general {
        // From scratch: monodromy at a fresh random point, then the same tracking to the robot.
        // A group still incomplete after that is solved from scratch again, at other random
        // points with other gammas: the paths to a pair of huge solutions near the isotropic
        // directions at infinity (|G| ~ 1e7 to 1e9 times the robot, condition 1e22 to 1e26)
        // stall at the double-double noise floor from most starts, not from all: group
        // 4-1235 of sample 856 of the seed-1 study (condition ~3e26) came out complete from
        // 6 of 9 seeds' first seven solves, and in the study's solve from the thirteenth,
        // about one solve in ten. A group short of more than a pair is rather a degenerate
        // robot's, whose missing solutions no start reaches: it gets fewer of these solves.
        let mono = MonodromyOptions {
            target: Some(expected_total),
            progress: opts.progress.clone(),
            ..Default::default()
        };
        for attempt in 0.. {
            let (base, result) = monodromy::solve_generic::<M, N, N1>(rng.gen(), &mono);
            effort.paths += result.paths_tracked;
            effort.cancelled |= result.cancelled;
            let last_resort = opts.method == Method::General || attempt > 0;
            harvest_group::<M, N, N1>(
                &base,
                &result.solutions,
                &target,
                expected_total,
                &recovery_harvest(opts, slender, last_resort),
                &mut rng,
                &mut harvest,
                &mut effort,
            );
            let missing = expected_total.saturating_sub(harvest.points.len());
            let further = if missing <= 2 {
                PAIR_RECOVERY_SOLVES
            } else {
                RECOVERY_SOLVES
            };
            if missing == 0 || effort.cancelled || attempt >= further {
                break;
            }
        }
    }
    let mut points = harvest.points.into_points();
    let harvested = points.len();
    let mut proofs = None;
    // a cancelled solve claims nothing: its certificates would only delay the return
    if opts.certify && !effort.cancelled {
        let mut proven = certify_splitting_pairs::<M, N, N1>(&mut points, &target);
        if points.len() < expected_total.min(harvested) {
            // the refinement merged end points that were one root: track again, with new
            // gammas, for the root their paths missed
            let mut again = Harvest::default();
            points.iter().for_each(|z| again.add(*z));
            let start = start_data(opts, group, M)?.0.to_system::<M, N>()?;
            harvest_group::<M, N, N1>(
                &start.params,
                &start.solutions,
                &target,
                expected_total,
                &opts.harvest(Extended::LastResort),
                &mut rng,
                &mut again,
                &mut effort,
            );
            points = again.points.into_points();
            proven = certify_splitting_pairs::<M, N, N1>(&mut points, &target);
        }
        proofs = (!effort.cancelled).then_some(proven);
    }
    let (paths, rounds) = (effort.paths, effort.rounds);
    // without certificates, only a count off the generic one sends a group to the end game
    let settled = match &proofs {
        Some(p) => p.distinct_certified() == expected_total && points.len() == expected_total,
        None => points.len() == expected_total,
    };
    if !settled && !special_tried && !effort.cancelled {
        let start = start_data(opts, group, M)?.0.to_system::<M, N>()?;
        if let Some(report) =
            endgame::<M, N, N1>(robot, group, &target, &start, opts, crossings.as_ref(), &mut by_growth)
        {
            return Ok(report);
        }
    }
    let scaling = robot.scaling();
    let mut solutions: Vec<TautSolution> = points
        .iter()
        .enumerate()
        .map(|(i, z)| certified_solution(robot, group, &target, &scaling, z, proofs.as_ref(), i))
        .collect();
    sort_solutions(&mut solutions);
    let (zero_tension, solutions): (Vec<_>, Vec<_>) =
        solutions.into_iter().partition(|s| s.zero_tension_cable.is_some());
    let (expected, expected_zero_tension) = (EXPECTED_SOLUTIONS[M], EXPECTED_BOUNDARY_SOLUTIONS[M]);
    let cancelled = effort.cancelled;
    let complete = solutions.len() == expected && zero_tension.len() == expected_zero_tension && !cancelled;
    let certified = solutions.iter().chain(&zero_tension).filter(|s| s.certified).count();
    let found_total = solutions.len() + zero_tension.len();
    // proven only when the certified, distinct solutions are all the end points: an extra,
    // uncertified end point beside them is no proof of anything
    let proven_complete = certified == expected_total && found_total == expected_total && !cancelled;
    let verdict = if cancelled {
        format!("INCOMPLETE ({found_total}/{expected_total}, cancelled)")
    } else {
        verdict(
            complete,
            opts.certify,
            certified,
            expected_total,
            found_total,
            solutions.iter().chain(&zero_tension),
        )
    };
    if let Some(report) = by_growth.filter(|r| !complete && !cancelled && certified <= r.certified.max(r.isolated)) {
        // every path of the end game finished and the ordinary recovery proved no more
        // solutions (its extra end points, if any, are not certified): the missing paths end
        // at infinity (judged by growth, so "complete, not proven"), not at missing solutions
        return Ok(report);
    }
    let finite = found_total;
    Ok(TautReport {
        group: group.to_vec(),
        expected,
        found: solutions.len(),
        expected_zero_tension,
        found_zero_tension: zero_tension.len(),
        complete,
        solutions,
        zero_tension,
        paths_tracked: paths,
        rounds,
        used_general,
        cancelled,
        certified,
        // a cancelled solve claims nothing, even when its certificates would reach the count
        proven_complete,
        verdict,
        paths: expected_total,
        finite,
        isolated: finite,
        singular: 0,
        at_infinity: 0,
        at_infinity_confirmed: 0,
        failed: expected_total.saturating_sub(finite),
        special: false,
        positive_dimensional: Vec::new(),
        unreachable: String::new(),
    })
}

/// The end game at the target, with its own random choices (the same whichever way a group
/// comes to it): the report of a special robot, which stands as it is, or None, having kept
/// in `by_growth` the report whose only special ends are limits at infinity judged by growth.
fn endgame<const M: usize, const N: usize, const N1: usize>(
    robot: &Robot,
    group: &[usize],
    target: &Params<M>,
    start: &StartSystem<M, N>,
    opts: &SolveOptions,
    crossings: Option<&Crossings<N>>,
    by_growth: &mut Option<TautReport>,
) -> Option<TautReport> {
    let mut special_rng = ChaCha8Rng::seed_from_u64(opts.seed ^ SPECIAL_SEED);
    match special::endgame_report::<M, N, N1>(robot, group, target, start, opts, crossings, &mut special_rng)? {
        EndgameReport::Special(report) => Some(report),
        EndgameReport::ByGrowth(report) => {
            *by_growth = Some(report);
            None
        }
    }
}

/// Certify the end points. Those that fail may be inaccurate, or the end points of two
/// paths that settled between two nearly coincident roots (one root met twice, its
/// neighbour missing): each is replaced by the roots `clusters::roots_near` converges to
/// near it, when there are some, and the set is certified again.
fn certify_splitting_pairs<const M: usize, const N: usize, const N1: usize>(
    points: &mut Vec<SVector<C, N>>,
    target: &Params<M>,
) -> SetCertification<N> {
    let proofs = certify_set::<TautCables<M>, N, N1>(&TautCables, points, target, true);
    let failed: Vec<usize> = (0..points.len())
        .filter(|&i| {
            proofs.certifications[i].certificate().is_none()
                || proofs.overlapping.iter().any(|&(a, b)| a == i || b == i)
        })
        .collect();
    if failed.is_empty() {
        return proofs;
    }
    let mut split = SolutionSet::<N, QuaternionSign>::default();
    (0..points.len()).filter(|i| !failed.contains(i)).for_each(|i| {
        split.insert(points[i]);
    });
    let mut changed = false;
    for &i in &failed {
        let roots = roots_near::<TautCables<M>, N, N1>(&TautCables, &points[i], target);
        if roots.is_empty() {
            split.extend([points[i]]);
        } else {
            changed = true;
            split.extend(roots);
        }
    }
    if !changed {
        return proofs;
    }
    *points = split.into_points();
    certify_set::<TautCables<M>, N, N1>(&TautCables, points, target, true)
}

/// The solution at end point i, with its certificate when `proofs` holds them: a certified
/// point is reported as its box's centre (the box is around it).
fn certified_solution<const M: usize, const N: usize>(
    robot: &Robot,
    group: &[usize],
    target: &Params<M>,
    scaling: &Scaling,
    point: &SVector<C, N>,
    proofs: Option<&SetCertification<N>>,
    i: usize,
) -> TautSolution {
    let centre = proofs
        .and_then(|p| p.certifications[i].certificate())
        .map_or(*point, |c| c.centre);
    let mut s = report_solution(robot, group, target, &centre);
    if let Some(proofs) = proofs {
        record_certificate(&mut s, robot, scaling, group, &target.arm, proofs, i);
    }
    s
}

/// Copy point i's certificate into its solution; a box that overlaps another's is no proof
/// of a distinct solution.
#[allow(clippy::too_many_arguments)]
fn record_certificate<const N: usize>(
    s: &mut TautSolution,
    robot: &Robot,
    scaling: &Scaling,
    group: &[usize],
    arm: &model::Vec3,
    proofs: &SetCertification<N>,
    i: usize,
) {
    let overlap = proofs.overlapping.iter().find(|&&(a, b)| a == i || b == i);
    let record_box = |s: &mut TautSolution, centre: &SVector<C, N>, radii: &SVector<f64, N>| {
        // from the dimensionless frame: positions scale with the length unit, tensions
        // tau_i = lambda_i rho_i with the force per length unit
        let largest = |range: std::ops::Range<usize>, factor: &dyn Fn(usize) -> f64| {
            range.map(|k| radii[k] * factor(k)).fold(0.0, f64::max)
        };
        // G = x + R g: its box adds that of the arm turned by every rotation of the box
        let q = std::array::from_fn(|k| (centre[3 + k], radii[3 + k]));
        let turned = model::geometry::rotated_radius(q, arm);
        s.box_radius = Some(radii.max());
        s.position_radius = Some((0..3).map(|k| (radii[k] + turned) * scaling.length).fold(0.0, f64::max));
        s.orientation_radius = Some(largest(3..7, &|_| 1.0));
        s.tension_radius = Some(largest(7..N, &|k| {
            scaling.force / scaling.length * robot.lengths[group[k - 7]]
        }));
    };
    match (&proofs.certifications[i], overlap) {
        (Certification::Certified(c), None) => {
            s.certified = true;
            s.real_certified = c.real;
            record_box(s, &c.centre, &c.radii);
        }
        (Certification::Certified(c), Some(_)) => {
            // the indices are those of the end points before sorting: not the user's
            record_box(s, &c.centre, &c.radii);
            s.not_certified =
                Some("its box overlaps that of another end point (one solution may be counted twice)".into());
        }
        (Certification::NotCertified(why), _) => s.not_certified = Some(why.clone()),
    }
}

/// The group's verdict. Proven complete: the certified, pairwise disjoint solutions reach
/// the generic count, and a member of the family has no more nonsingular isolated solutions
/// than a generic one (the parameter continuation theorem; see docs/theory/completeness.md).
fn verdict<'a>(
    complete: bool,
    certify: bool,
    certified: usize,
    expected: usize,
    found: usize,
    mut solutions: impl Iterator<Item = &'a TautSolution>,
) -> String {
    // more end points than solutions first: certificates reaching the count beside an
    // extra end point prove nothing
    if found > expected {
        return format!("not proven ({found} end points for {expected} solutions: one is counted twice)");
    }
    if certified == expected {
        return "proven complete".into();
    }
    if !complete {
        return format!("INCOMPLETE ({found}/{expected})");
    }
    if !certify {
        return "complete, not proven (certification off)".into();
    }
    let first = solutions
        .find_map(|s| s.not_certified.as_ref())
        .map_or(String::new(), |r| format!(": {r}"));
    format!(
        "complete, not proven ({} of {expected} not certified{first})",
        expected - certified
    )
}

/// Real solutions first, then by position and orientation (rounded to 9 significant
/// digits, so that rounding noise does not decide), then by imaginary parts: an order that
/// depends neither on the order in which paths finished nor on the seed.
fn sort_solutions(solutions: &mut Vec<TautSolution>) {
    let round = |x: f64| {
        if x == 0.0 {
            0.0
        } else {
            let e = 10f64.powi(8 - x.abs().log10().floor() as i32);
            (x * e).round() / e
        }
    };
    let key = |s: &TautSolution| {
        let values = s.position.iter().chain(s.quaternion.iter());
        let mut k = vec![if s.is_real { 0.0 } else { 1.0 }];
        k.extend(values.clone().map(|c| round(c.re)));
        k.extend(values.map(|c| round(c.im)));
        k
    };
    let order = |ku: &Vec<f64>, kv: &Vec<f64>| {
        ku.iter()
            .zip(kv)
            .map(|(a, b)| a.total_cmp(b))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    };
    // keys computed once, not twice per comparison (their logarithms were 5 % of a solve)
    let mut keyed: Vec<(Vec<f64>, TautSolution)> = solutions.drain(..).map(|s| (key(&s), s)).collect();
    keyed.sort_by(|u, v| order(&u.0, &v.0));
    solutions.extend(keyed.into_iter().map(|(_, s)| s));
}

/// Mixed into the seed for the end game's random choices, which are then the same whichever
/// way a group came to it.
const SPECIAL_SEED: u64 = 0x5EC1_A1E5;

/// Relative tension below which a cable of an m = 2 solution counts as slack.
const ZERO_TENSION: f64 = 1e-8;

/// Further solves from scratch for a group that the first one leaves incomplete.
const RECOVERY_SOLVES: usize = 3;
/// The same for a group short of one pair of solutions (one conjugate pair, or q ~ -q
/// counted once): a pair that about one solve in ten reaches is then still missed with a
/// chance of about 0.9^13 = 25 %, at about 5 s a solve of 4 cables.
const PAIR_RECOVERY_SOLVES: usize = 12;

fn report_solution<const M: usize, const N: usize>(
    robot: &Robot,
    group: &[usize],
    target: &Params<M>,
    z: &SVector<C, N>,
) -> TautSolution {
    let scaling = robot.scaling();
    let u = model::split::<M, N>(z);
    let (_, jac) = model::residual_and_jacobian::<M, N>(z, target);
    let condition = condition_number(&jac);
    let rot = rotation(&u.q);

    // The solution in the user's units, checked against the unscaled equations about the
    // same reference point; the position reported is G's.
    let reference = robot.reference_point(group);
    let load_point = u.x + rot * target.arm;
    let position = scaling.point_to_user([load_point[0], load_point[1], load_point[2]]);
    let lambda: Vec<C> = u.lambda.iter().map(|&l| scaling.lambda_to_user(l)).collect();
    let relative =
        |p: [f64; 3]| -> model::Vec3 { std::array::from_fn::<C, 3, _>(|c| C::from(p[c] - reference[c])).into() };
    let user_params = Params::<M> {
        a: std::array::from_fn(|k| robot.a[group[k]].map(C::from).into()),
        b: std::array::from_fn(|k| relative(robot.b[group[k]])),
        load: robot.load.map(C::from).into(),
        r: std::array::from_fn(|k| C::from(robot.lengths[group[k]].powi(2))),
        arm: relative(robot.g),
    };
    let mut user_z = *z;
    let reference_position = scaling.point_to_user([u.x[0], u.x[1], u.x[2]]);
    for c in 0..3 {
        user_z[c] = reference_position[c];
    }
    for i in 0..M {
        user_z[7 + i] = lambda[i];
    }
    let residual = model::relative_residual::<M, N>(&user_z, &user_params);

    let lambda_size = u.lambda.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let zero_tension_cable = if M == 2 {
        (0..M).find(|&i| u.lambda[i].norm() <= ZERO_TENSION * lambda_size.max(1.0))
    } else {
        None
    };
    TautSolution {
        position,
        quaternion: [u.q[0], u.q[1], u.q[2], u.q[3]],
        rotation: std::array::from_fn(|r| std::array::from_fn(|c| rot[(r, c)])),
        tensions: (0..M).map(|i| lambda[i] * robot.lengths[group[i]]).collect(),
        is_real: is_real(z),
        residual,
        condition,
        zero_tension_cable,
        certified: false,
        real_certified: false,
        box_radius: None,
        position_radius: None,
        orientation_radius: None,
        tension_radius: None,
        not_certified: None,
        multiplicity: 1,
    }
}

/// Start systems adapted to a family of similar robots, such as the samples of a design
/// study: for each group of taut cables, every solution at a complex parameter point close
/// to the family's centre robot.
///
/// A path of the parameter homotopy is long when its end points are far apart in parameter
/// space: from the stored generic point to a section-5.2 robot a path takes 25-55 steps,
/// from a point 3% away from the family's centre 6-20. Computing the starts costs about
/// one solve of the centre robot; every member of the family then solves several times
/// faster. The solutions found are the same: only the paths change.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FamilyStarts {
    pub groups: Vec<FamilyStart>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FamilyStart {
    /// 0-based cables of the group.
    pub group: Vec<usize>,
    pub start: StartSystemData,
}

impl FamilyStarts {
    pub fn get(&self, group: &[usize]) -> Option<&StartSystemData> {
        self.groups.iter().find(|g| g.group == group).map(|g| &g.start)
    }
}

/// Relative size of the complex perturbation that moves a family's start point off its
/// real centre robot: large enough to keep the start solutions well conditioned (a real
/// robot may be close to a singular one), small enough to keep paths short. On section-5.2
/// robots 3% takes a quarter fewer steps per path than 10%, and 1-2% no fewer than 3%.
const FAMILY_PERTURBATION: f64 = 0.03;

/// Attempts, each at a new perturbation, before a group keeps the generic start.
const FAMILY_ATTEMPTS: u64 = 3;

/// Start systems for the groups of `centre`'s family. A group whose adapted solution set is
/// not complete after a few attempts is left out, so that it keeps the generic start: an
/// adapted start is always complete.
pub fn family_starts(centre: &Robot, groups: &[Vec<usize>], opts: &SolveOptions) -> Result<FamilyStarts> {
    centre.validate_distinct_anchors()?;
    let mut out = Vec::new();
    for (index, group) in groups.iter().enumerate() {
        validate_group(centre, group)?;
        let found = match group.len() {
            2 => family_start::<2, 9, 10>(centre, group, index as u64, opts)?,
            3 => family_start::<3, 10, 11>(centre, group, index as u64, opts)?,
            4 => family_start::<4, 11, 12>(centre, group, index as u64, opts)?,
            5 => family_start::<5, 12, 13>(centre, group, index as u64, opts)?,
            6 => family_start::<6, 13, 14>(centre, group, index as u64, opts)?,
            _ => None,
        };
        if let Some(start) = found {
            out.push(FamilyStart {
                group: group.clone(),
                start,
            });
        }
    }
    Ok(FamilyStarts { groups: out })
}

fn family_start<const M: usize, const N: usize, const N1: usize>(
    centre: &Robot,
    group: &[usize],
    index: u64,
    opts: &SolveOptions,
) -> Result<Option<StartSystemData>> {
    let generic = embedded_data(M)?.to_system::<M, N>()?;
    let expected_total = EXPECTED_SOLUTIONS[M] + EXPECTED_BOUNDARY_SOLUTIONS[M];
    let real = centre.scaled_params::<M>(group).to_flat();
    for attempt in 0..FAMILY_ATTEMPTS {
        let seed = opts.seed ^ (index << 8 | attempt).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let moved: Vec<C> = real
            .iter()
            .map(|&v| v + model::random::random_complex(&mut rng, FAMILY_PERTURBATION) * (1.0 + v.norm()))
            .collect();
        let target = Params::<M>::from_flat(&moved);
        // The target is complex, so no conjugate is a solution: the harvest's conjugate
        // completion finds nothing to add and only the tracked end points count.
        let mut harvest = Harvest::default();
        let mut effort = Effort::default();
        harvest_group::<M, N, N1>(
            &generic.params,
            &generic.solutions,
            &target,
            expected_total,
            &opts.harvest(Extended::LastResort),
            &mut rng,
            &mut harvest,
            &mut effort,
        );
        if effort.cancelled {
            break; // left out: the group keeps the generic start
        }
        if harvest.points.len() == expected_total {
            let system = StartSystem {
                params: target,
                solutions: harvest.points.into_points(),
            };
            return Ok(Some(StartSystemData::from_system(seed, 0, effort.paths, &system)));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::pose::{canonical, same_solution};
    use continuation::parameter_homotopy::TRACKED_END_RESIDUAL;

    const M: usize = 3;
    const N: usize = 10;

    /// The complete solution set of a generic real 3-cable robot, by parameter homotopy.
    fn complete_set() -> (Params<M>, Vec<SVector<C, N>>) {
        let robot = Robot {
            a: vec![[10.0, 0.3, 0.0], [-5.2, 8.5, 0.6], [-4.8, -8.9, -0.4]],
            b: vec![[3.4, 0.2, 1.5], [-1.6, 3.1, 1.3], [-1.9, -2.9, 1.7]],
            g: [0.1, -0.2, 0.0],
            load: [0.0, 0.0, 10.0],
            lengths: vec![12.0, 13.1, 11.4],
        };
        let target = robot.scaled_params::<M>(&[0, 1, 2]);
        let start = embedded_data(M).unwrap().to_system::<M, N>().unwrap();
        let total = EXPECTED_SOLUTIONS[M] + EXPECTED_BOUNDARY_SOLUTIONS[M];
        let (mut harvest, mut effort) = (Harvest::default(), Effort::default());
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        harvest_group::<M, N, 11>(
            &start.params,
            &start.solutions,
            &target,
            total,
            &SolveOptions::default().harvest(Extended::LastResort),
            &mut rng,
            &mut harvest,
            &mut effort,
        );
        assert_eq!(
            harvest.points.len(),
            total,
            "the parameter homotopy should find every solution"
        );
        (target, harvest.points.points().to_vec())
    }

    /// One of each conjugate pair (and the real solutions), and the conjugates left out.
    fn halves(all: &[SVector<C, N>]) -> (Vec<SVector<C, N>>, Vec<SVector<C, N>>) {
        let (mut kept, mut dropped) = (Vec::new(), Vec::new());
        for z in all {
            let w = canonical(&z.map(|c| c.conj()));
            if is_real(z) || !dropped.iter().any(|d| same_solution(d, z)) {
                kept.push(*z);
                if !is_real(z) {
                    dropped.push(w);
                }
            }
        }
        (kept, dropped)
    }

    #[test]
    fn certificates_reaching_the_count_beside_an_extra_end_point_prove_nothing() {
        // 156 certified solutions and one more, uncertified end point (a duplicate of one
        // of them that the boxes did not catch): the count is met, the set is not proven
        let (target, all) = complete_set();
        let group = [0, 1, 2];
        let robot = Robot {
            a: vec![[0.0; 3]; 3],
            b: vec![[0.0; 3]; 3],
            g: [0.0; 3],
            load: [0.0, 0.0, 1.0],
            lengths: vec![1.0; 3],
        };
        let mut solutions: Vec<TautSolution> = all
            .iter()
            .map(|z| report_solution(&robot, &group, &target, z))
            .collect();
        solutions.iter_mut().for_each(|s| s.certified = true);
        let mut duplicate = solutions[0].clone();
        duplicate.certified = false;
        solutions.push(duplicate);
        let expected = EXPECTED_SOLUTIONS[M];
        let text = verdict(true, true, expected, expected, solutions.len(), solutions.iter());
        assert!(text.starts_with("not proven"), "{text}");
    }

    #[test]
    fn add_conjugates_restores_the_conjugates_no_path_reached() {
        let (target, all) = complete_set();
        let (kept, dropped) = halves(&all);
        assert!(dropped.len() > 20 && kept.len() + dropped.len() == all.len());
        let mut harvest = Harvest::<N, QuaternionSign>::default();
        kept.iter().for_each(|z| harvest.add(*z));
        harvest.add_conjugates::<TautCables<M>, 11>(&TautCables, &target);
        assert_eq!(
            harvest.points.len(),
            all.len(),
            "real solutions are not doubled, every conjugate is added"
        );
        for w in &dropped {
            let found = harvest.points.find(w).expect("each left-out conjugate is found again");
            let z = harvest.points.points()[found];
            assert!(model::relative_residual::<M, N>(&z, &target) < 1e-10);
        }
    }

    #[test]
    fn a_conjugate_is_refined_not_copied() {
        // A point accepted with a residual above the tracked end points' bound brings its
        // conjugate, which refinement polishes onto the true conjugate solution.
        let (target, all) = complete_set();
        let z = *all.iter().find(|z| !is_real(z)).unwrap();
        let noisy = z.map(|c| c * C::new(1.0 + 1e-7, 3e-8));
        let residual = model::relative_residual::<M, N>(&noisy, &target);
        assert!(
            residual > 10.0 * TRACKED_END_RESIDUAL,
            "the perturbation should exceed the tracked bound"
        );
        let mut harvest = Harvest::<N, QuaternionSign>::default();
        harvest.add(noisy);
        harvest.add_conjugates::<TautCables<M>, 11>(&TautCables, &target);
        assert_eq!(harvest.points.len(), 2);
        let conjugate = harvest.points.points()[1];
        assert!(same_solution(&conjugate, &canonical(&z.map(|c| c.conj()))));
        assert!(model::relative_residual::<M, N>(&conjugate, &target) < 1e-10);
    }
}
