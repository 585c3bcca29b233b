//! Groups of special robots (symmetric frames, equal lengths, aligned anchors): every path
//! of the start system tracked to the end by `continuation::solve`, each end classified,
//! and the group reported by what its end points are rather than against the generic count.

use super::{certified_solution, report_solution, sort_solutions, SolveOptions, TautReport, TautSolution};
use crate::model::pose::{motion_in_words, QuaternionSign};
use crate::model::system::TautCables;
use crate::model::Params;
use crate::robot::Robot;
use crate::taut::start_systems::{StartSystem, EXPECTED_BOUNDARY_SOLUTIONS, EXPECTED_SOLUTIONS};
use continuation::certify::certify_ends;
use continuation::endgame::EndgameOptions;
use continuation::harvest::{Crossings, Extended};
use continuation::solve::{cluster_ends, group_continua, real_point_near, solve_to_the_end, EndCounts, EndKind};
use nalgebra::SVector;
use num_complex::Complex64 as C;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A set of solutions of positive dimension: a continuum of equilibria (a self-motion of the
/// platform with every taut cable at its length and in equilibrium).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SolutionContinuum {
    /// Its dimension: the number of free directions.
    pub dimension: usize,
    /// Paths of the start system that end on it.
    pub paths: usize,
    /// A point of it reached by a path (complex in general).
    pub point: TautSolution,
    /// A real point of it, where one was found.
    pub real_point: Option<TautSolution>,
    /// What moves along it, in words.
    pub moves: String,
}

/// The end game's report of a group.
pub(super) enum EndgameReport {
    /// The end points show a special robot: a path at a confirmed point at infinity, a
    /// singular solution that several paths reach, or a set of solutions of positive
    /// dimension.
    Special(TautReport),
    /// Every path finished, some at infinity judged by their growth alone, the others at
    /// distinct nonsingular solutions: a special robot whose limits at infinity the end game
    /// could not confirm, or a generic robot with a huge solution taken for one at infinity.
    /// The ordinary recovery goes first; the report stands if it finds no more.
    ByGrowth(TautReport),
}

/// The end game's report of a group; None when it shows nothing special and no path at
/// infinity (a generic robot whose hard paths the ordinary recovery is better placed to
/// finish) or when it was cancelled.
pub(super) fn endgame_report<const M: usize, const N: usize, const N1: usize>(
    robot: &Robot,
    group: &[usize],
    target: &Params<M>,
    start: &StartSystem<M, N>,
    opts: &SolveOptions,
    crossings: Option<&Crossings<N>>,
    rng: &mut ChaCha8Rng,
) -> Option<EndgameReport> {
    let harvest = opts.harvest(Extended::Never);
    let solve = solve_to_the_end::<TautCables<M>, N, N1>(
        &TautCables,
        &start.params,
        &start.solutions,
        target,
        &harvest,
        &EndgameOptions::default(),
        crossings,
        rng,
    );
    let clusters = cluster_ends::<TautCables<M>, N, N1>(&TautCables, target, &solve.ends);
    let counts = EndCounts::of(&solve.ends);
    let special = counts.at_infinity_confirmed > 0 || clusters.iter().any(|c| c.kind != EndKind::Nonsingular);
    let by_growth = counts.at_infinity > 0 && counts.failed == 0;
    if !(special || by_growth) || solve.effort.cancelled {
        return None;
    }
    // isolated solutions: the nonsingular ones certified, the singular ones with multiplicity
    let isolated: Vec<_> = clusters
        .iter()
        .filter(|c| !matches!(c.kind, EndKind::PositiveDimensional { .. }))
        .collect();
    let points: Vec<SVector<C, N>> = isolated.iter().map(|c| c.point).collect();
    // a singular solution's region must hold as many solutions, with multiplicity, as
    // paths end there (the parameter homotopy theorem's count)
    let multiplicities: Vec<usize> = isolated.iter().map(|c| c.multiplicity()).collect();
    let proofs = opts
        .certify
        .then(|| certify_ends::<TautCables<M>, N, N1>(&TautCables, &points, &multiplicities, target, true));
    let scaling = robot.scaling();
    let mut solutions: Vec<TautSolution> = isolated
        .iter()
        .enumerate()
        .map(|(i, cluster)| {
            let mut s = certified_solution(robot, group, target, &scaling, &cluster.point, proofs.as_ref(), i);
            if cluster.kind == EndKind::Singular {
                s.multiplicity = cluster.paths;
                if let Some(why) = &s.not_certified {
                    s.not_certified = Some(format!("a singular solution of multiplicity {}: {why}", cluster.paths));
                }
            }
            s
        })
        .collect();
    sort_solutions(&mut solutions);
    let continua = continua::<M, N, N1>(robot, group, target, &clusters);
    let report = special_report(
        group,
        solutions,
        continua,
        counts,
        opts,
        solve.effort.paths,
        solve.effort.rounds,
    );
    Some(if special {
        EndgameReport::Special(report)
    } else {
        EndgameReport::ByGrowth(report)
    })
}

/// The report's counts and verdict from the classified end points.
fn special_report(
    group: &[usize],
    solutions: Vec<TautSolution>,
    continua: Vec<SolutionContinuum>,
    counts: EndCounts,
    opts: &SolveOptions,
    tracked: usize,
    rounds: usize,
) -> TautReport {
    let m = group.len();
    let (zero_tension, solutions): (Vec<_>, Vec<_>) =
        solutions.into_iter().partition(|s| s.zero_tension_cable.is_some());
    let isolated = solutions.iter().chain(&zero_tension);
    let singular = isolated.clone().filter(|s| s.multiplicity > 1).count();
    let finite: usize = isolated.clone().map(|s| s.multiplicity).sum();
    let certified = isolated.clone().filter(|s| s.certified).count();
    let singular_uncertified = isolated.clone().filter(|s| s.multiplicity > 1 && !s.certified).count();
    let distinct = solutions.len() + zero_tension.len();
    let complete = counts.failed == 0;
    let unconfirmed = counts.at_infinity - counts.at_infinity_confirmed;
    let proven = complete && opts.certify && certified == distinct && unconfirmed == 0 && continua.is_empty();
    let verdict = if !complete {
        format!(
            "INCOMPLETE ({} of {} paths failed: {})",
            counts.failed,
            counts.paths,
            counts.first_failure.clone().unwrap_or_default()
        )
    } else if proven {
        "proven complete".to_string()
    } else {
        let mut why = Vec::new();
        if !opts.certify {
            why.push("certification off".to_string());
        } else if certified + singular_uncertified < distinct {
            why.push(format!(
                "{} nonsingular solution(s) not certified",
                distinct - certified - singular_uncertified
            ));
        }
        if opts.certify && singular_uncertified > 0 {
            why.push(format!("{singular_uncertified} singular solution(s) not certified"));
        }
        if unconfirmed > 0 {
            why.push(format!("{unconfirmed} path(s) judged at infinity by their growth"));
        }
        if !continua.is_empty() {
            let paths: usize = continua.iter().map(|c| c.paths).sum();
            why.push(format!(
                "{} set(s) of solutions of positive dimension, {paths} path(s) ending there",
                continua.len()
            ));
        }
        format!("complete, not proven ({})", why.join("; "))
    };
    TautReport {
        group: group.to_vec(),
        expected: EXPECTED_SOLUTIONS[m],
        found: solutions.len(),
        expected_zero_tension: EXPECTED_BOUNDARY_SOLUTIONS[m],
        found_zero_tension: zero_tension.len(),
        solutions,
        zero_tension,
        paths_tracked: tracked,
        rounds,
        used_general: false,
        complete,
        cancelled: false,
        certified,
        proven_complete: proven,
        verdict,
        paths: counts.paths,
        finite,
        isolated: distinct,
        singular,
        at_infinity: counts.at_infinity,
        at_infinity_confirmed: counts.at_infinity_confirmed,
        failed: counts.failed,
        special: true,
        positive_dimensional: continua,
        unreachable: String::new(),
    }
}

/// The sets of positive dimension the end points are on, each with a real point where one
/// is found and what moves along it.
fn continua<const M: usize, const N: usize, const N1: usize>(
    robot: &Robot,
    group: &[usize],
    target: &Params<M>,
    clusters: &[continuation::solve::EndCluster<N>],
) -> Vec<SolutionContinuum> {
    group_continua::<QuaternionSign, N>(clusters)
        .into_iter()
        .map(|s| {
            let real = real_point_near::<TautCables<M>, N, N1>(&TautCables, &s.point, target);
            let tangent = match &real {
                Some(r) => continuation::solve::local_tangent::<TautCables<M>, N, N1>(&TautCables, r, target),
                None => s.tangent.clone(),
            };
            let tangent = if tangent.is_empty() { s.tangent.clone() } else { tangent };
            SolutionContinuum {
                dimension: s.dimension,
                paths: s.paths,
                point: report_solution(robot, group, target, &s.point),
                real_point: real.map(|r| report_solution(robot, group, target, &r)),
                moves: tangent.first().map_or("no free direction found".into(), |t| {
                    motion_in_words(t, real.as_ref().unwrap_or(&s.point), Some(3), 7..N, "the tensions")
                }),
            }
        })
        .collect()
}
