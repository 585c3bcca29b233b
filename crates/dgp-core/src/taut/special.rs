//! Groups of special robots (symmetric frames, equal lengths, aligned anchors): every path
//! of the start system tracked to the end by `continuation::solve`, each end classified,
//! and the group reported by what its end points are rather than against the generic count.

use super::{record_certificate, report_solution, sort_solutions, SolveOptions, TautReport, TautSolution};
use crate::model::pose::QuaternionSign;
use crate::model::system::TautCables;
use crate::model::{Params, Unknowns};
use crate::robot::Robot;
use crate::taut::start_systems::{StartSystem, EXPECTED_BOUNDARY_SOLUTIONS, EXPECTED_SOLUTIONS};
use continuation::certify::certify_set;
use continuation::endgame::EndgameOptions;
use continuation::endpoints::Symmetry;
use continuation::solve::{cluster_ends, real_point_near, solve_to_the_end, EndKind, PathEnd};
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

/// How the paths of a special group ended.
#[derive(Clone, Debug, Default)]
pub(super) struct PathCounts {
    pub paths: usize,
    pub at_infinity: usize,
    pub at_infinity_confirmed: usize,
    pub failed: usize,
    pub first_failure: Option<String>,
}

/// The end game's report of a group, when the end points show a special robot: a path at a
/// confirmed point at infinity, a singular solution that several paths reach, or a set of
/// solutions of positive dimension. None when they do not (a generic robot whose hard paths
/// the ordinary recovery is better placed to finish).
pub(super) fn endgame_report<const M: usize, const N: usize, const N1: usize>(
    robot: &Robot,
    group: &[usize],
    target: &Params<M>,
    start: &StartSystem<M, N>,
    opts: &SolveOptions,
    rng: &mut ChaCha8Rng,
) -> Option<TautReport> {
    let harvest = opts.harvest(false);
    let solve = solve_to_the_end::<TautCables<M>, N, N1>(
        &TautCables,
        &start.params,
        &start.solutions,
        target,
        &harvest,
        &EndgameOptions::default(),
        rng,
    );
    let clusters = cluster_ends::<TautCables<M>, N, N1>(&TautCables, target, &solve.ends);
    let mut counts = PathCounts {
        paths: solve.ends.len(),
        ..PathCounts::default()
    };
    for end in &solve.ends {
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
    let special = counts.at_infinity_confirmed > 0 || clusters.iter().any(|c| c.kind != EndKind::Nonsingular);
    if !special || solve.effort.cancelled {
        return None;
    }
    // isolated solutions: the nonsingular ones certified, the singular ones with multiplicity
    let isolated: Vec<_> = clusters
        .iter()
        .filter(|c| !matches!(c.kind, EndKind::PositiveDimensional { .. }))
        .collect();
    let points: Vec<SVector<C, N>> = isolated.iter().map(|c| c.point).collect();
    let proofs = opts
        .certify
        .then(|| certify_set::<TautCables<M>, N, N1>(&TautCables, &points, target, true));
    let mut solutions: Vec<TautSolution> = isolated
        .iter()
        .enumerate()
        .map(|(i, cluster)| {
            // a certified point is reported as its box's centre: the box is around it
            let certificate = proofs
                .as_ref()
                .filter(|_| cluster.kind != EndKind::Singular)
                .and_then(|p| p.certifications[i].certificate());
            let mut s = report_solution(robot, group, target, &certificate.map_or(cluster.point, |c| c.centre));
            if cluster.kind == EndKind::Singular {
                s.multiplicity = cluster.paths;
                s.not_certified = Some(format!(
                    "a singular solution of multiplicity {} (Krawczyk's test proves nonsingular ones only)",
                    cluster.paths
                ));
            } else if let Some(proofs) = &proofs {
                record_certificate(&mut s, robot, group, proofs, i);
            }
            s
        })
        .collect();
    sort_solutions(&mut solutions);
    let continua = continua::<M, N, N1>(robot, group, target, &clusters);
    Some(special_report(
        group,
        solutions,
        continua,
        counts,
        opts,
        solve.effort.paths,
        solve.effort.rounds,
    ))
}

/// The report's counts and verdict from the classified end points.
fn special_report(
    group: &[usize],
    solutions: Vec<TautSolution>,
    continua: Vec<SolutionContinuum>,
    counts: PathCounts,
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
        } else if certified + singular < distinct {
            why.push(format!(
                "{} nonsingular solution(s) not certified",
                distinct - certified - singular
            ));
        }
        if singular > 0 {
            why.push(format!("{singular} singular solution(s) not certified"));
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
    }
}

/// The end points on sets of positive dimension, grouped into sets: two end points are on
/// one set when they have its dimension and the same values in the coordinates that are
/// constant along it (those its tangent leaves unchanged).
fn continua<const M: usize, const N: usize, const N1: usize>(
    robot: &Robot,
    group: &[usize],
    target: &Params<M>,
    clusters: &[continuation::solve::EndCluster<N>],
) -> Vec<SolutionContinuum> {
    struct Set<const N: usize> {
        dimension: usize,
        fixed: Vec<(usize, C)>,
        paths: usize,
        point: SVector<C, N>,
        tangent: Vec<SVector<C, N>>,
    }
    let mut sets: Vec<Set<N>> = Vec::new();
    for cluster in clusters {
        let EndKind::PositiveDimensional { dimension, tangent } = &cluster.kind else {
            continue;
        };
        let point = QuaternionSign::canonical(&cluster.point);
        let scale = 1.0 + point.norm();
        let fixed: Vec<(usize, C)> = (0..N)
            .filter(|&k| tangent.iter().all(|t| t[k].norm() < 1e-6))
            .map(|k| (k, point[k]))
            .collect();
        let same = |s: &Set<N>| {
            s.dimension == *dimension
                && s.fixed.len() == fixed.len()
                && s.fixed
                    .iter()
                    .zip(&fixed)
                    .all(|((i, a), (j, b))| i == j && (a - b).norm() <= 1e-6 * scale)
        };
        match sets.iter_mut().find(|s| same(s)) {
            Some(s) => s.paths += cluster.paths,
            None => sets.push(Set {
                dimension: *dimension,
                fixed,
                paths: cluster.paths,
                point,
                tangent: tangent.clone(),
            }),
        }
    }
    sets.into_iter()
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
                moves: what_moves::<M, N>(&tangent, real.as_ref().unwrap_or(&s.point)),
            }
        })
        .collect()
}

/// The motion along a tangent direction, in words: the axis the platform turns about (the
/// angular velocity 2 dq q* of the unit quaternion), how G moves, whether tensions change.
fn what_moves<const M: usize, const N: usize>(tangent: &[SVector<C, N>], z: &SVector<C, N>) -> String {
    let Some(t) = tangent.first() else {
        return "no free direction found".into();
    };
    // a phase that makes the largest entry real: a real set has real tangents at real points
    let k = (0..N).max_by(|&a, &b| t[a].norm().total_cmp(&t[b].norm())).unwrap_or(0);
    let t = t * (t[k].conj() / t[k].norm());
    let u = Unknowns::<M> {
        x: z.fixed_rows::<3>(0).into_owned(),
        q: z.fixed_rows::<4>(3).into_owned(),
        lambda: std::array::from_fn(|i| z[7 + i]),
    };
    let (dx, dq) = (t.fixed_rows::<3>(0).into_owned(), t.fixed_rows::<4>(3).into_owned());
    let q = u.q;
    // vector part of 2 dq (q0, -q_v)
    let omega = [
        (dq[1] * q[0] - dq[0] * q[1] - (dq[2] * q[3] - dq[3] * q[2])) * 2.0,
        (dq[2] * q[0] - dq[0] * q[2] - (dq[3] * q[1] - dq[1] * q[3])) * 2.0,
        (dq[3] * q[0] - dq[0] * q[3] - (dq[1] * q[2] - dq[2] * q[1])) * 2.0,
    ];
    let size = |v: &[C]| v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    let unit = |v: &[C]| {
        let n = size(v);
        v.iter()
            .map(|c| format!("{:.3}", c.re / n))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (turn, shift) = (size(&omega), size(dx.as_slice()));
    let dl = size(&t.as_slice()[7..]);
    let mut words = Vec::new();
    if turn > 1e-6 {
        words.push(format!("the platform turns about the axis ({})", unit(&omega)));
    }
    if shift > 1e-6 {
        words.push(format!("G moves along ({})", unit(dx.as_slice())));
    } else {
        words.push("G stays in place".into());
    }
    words.push(if dl > 1e-6 * (turn + shift) {
        "the tensions change".into()
    } else {
        "the tensions stay the same".into()
    });
    words.join(", ")
}
