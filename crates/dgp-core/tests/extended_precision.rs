//! Groups whose solution sets include a pair of huge solutions (|G| over 1e4, a thousand
//! times the robot's size): near them the residual evaluated in double precision is mostly rounding, Newton's
//! updates stagnate at ~1e-6 and the paths used to stall at t ~ 0.99. Drawn by the
//! 10,000-sample study (thesis section 5.2 sampler, seed 1), where every one of them was
//! incomplete (154 or 155 of 156, 214 of 216) before the corrector switched to
//! double-double residuals; the counts are the known generic ones.

use continuation::numbers::double_double::ComplexDD;
use continuation::parameter_homotopy::ParameterHomotopy;
use continuation::precision::ExtendedSystem;
use continuation::tracker::Homotopy;
use dgp_core::model::system::TautCables;
use dgp_core::robot::Robot;
use dgp_core::sampling::HexagonSampler;
use dgp_core::taut::start_systems::{embedded_data, EXPECTED_SOLUTIONS};
use dgp_core::taut::{family_starts, solve_group, Method, SolveOptions, TautReport, TautSolution};
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Deserialize;
use std::sync::Arc;

#[derive(Deserialize)]
struct Case {
    robot: Robot,
    group: Vec<usize>,
}

#[test]
fn groups_with_huge_solutions_are_complete() {
    let cases: Vec<Case> = serde_json::from_str(include_str!("data/near_infinity_groups.json")).unwrap();
    let reports: Vec<_> = cases
        .par_iter()
        .map(|c| solve_group(&c.robot, &c.group, &SolveOptions::default()).unwrap())
        .collect();
    for (c, r) in cases.iter().zip(&reports) {
        assert_eq!(r.expected, EXPECTED_SOLUTIONS[c.group.len()]);
        assert!(r.complete, "group {:?}: {} of {}", c.group, r.found, r.expected);
        let largest = r
            .solutions
            .iter()
            .map(|s| s.position.iter().map(|x| x.norm()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        assert!(
            largest > 1e4,
            "group {:?}: the largest solution has |G| {largest:.1e}",
            c.group
        );
        for s in &r.solutions {
            // in doubles the moment equations round terms of size |G|^2 that cancel, so the
            // residual of a huge solution is about u |G| relative to the equation's scale
            let size = s.position.iter().map(|x| x.norm()).fold(0.0, f64::max);
            let bound = if s.condition < 1e10 {
                1e-10
            } else {
                1e-8f64.max(1e-13 * size)
            };
            assert!(
                s.residual < bound,
                "residual {:.1e} at |G| {size:.1e}, condition {:.1e}",
                s.residual,
                s.condition
            );
        }
    }
}

#[test]
fn extended_residual_agrees_with_the_double_one_to_rounding() {
    let robot = HexagonSampler::default().sample(&mut ChaCha8Rng::seed_from_u64(3));
    let target = robot.scaled_params::<4>(&[0, 1, 2, 3]);
    let start = embedded_data(4).unwrap().to_system::<4, 11>().unwrap();
    for z0 in start.solutions.iter().take(20) {
        let (h, w) = ParameterHomotopy::<TautCables<4>, 11, 12>::through(
            &TautCables,
            &start.params,
            &target,
            C::from_polar(1.0, 0.4),
            z0,
        );
        for t in [0.0, 0.3, 0.8] {
            let (f, _) = h.residual_and_jacobian(&w, t);
            let g = h.extended_residual(&w, t).unwrap();
            // the double-double Jacobian (by dual numbers) is the analytic one, to rounding
            let wide: [ComplexDD; 12] = std::array::from_fn(|i| ComplexDD::new(w[i]));
            let (g_wide, jac_wide) = h.extended_system(&wide, t);
            let (_, jac) = h.residual_and_jacobian(&w, t);
            for k in 0..12 {
                assert!((g_wide[k].to_c() - g[k]).norm() <= 1e-15 * (1.0 + g[k].norm()));
                for i in 0..12 {
                    assert!(
                        (jac_wide[k][i].to_c() - jac[(i, k)]).norm() < 1e-13 * (1.0 + jac.norm()),
                        "t = {t}: entry ({i}, {k})"
                    );
                }
            }
            // w solves H(., 0): at t = 0 both residuals are rounding-sized
            let scale = 1.0 + w.norm().powi(4) * (1.0 + target.a.iter().map(|a| a.norm()).fold(0.0, f64::max)).powi(4);
            assert!((f - g).norm() < 1e-12 * scale, "t = {t}: {:.1e}", (f - g).norm());
            if t == 0.0 {
                assert!(g.norm() < 1e-10 * scale);
            }
        }
    }
    let one = ComplexDD::new(C::new(1.0, 0.0));
    let tiny = ComplexDD::new(C::new(1e-20, 0.0));
    assert_eq!(((one + tiny) - one).to_c(), C::new(1e-20, 0.0));
}

#[derive(Deserialize)]
struct StudyCase {
    sample: usize,
    robot: Robot,
    group: Vec<usize>,
}

/// The parameter homotopy of each case from the study's start systems, adapted to the
/// sampler's centre robot.
fn solve_as_the_study_did(cases: &[StudyCase]) -> Vec<TautReport> {
    let groups: Vec<Vec<usize>> = cases.iter().map(|c| c.group.clone()).collect();
    let starts = family_starts(&HexagonSampler::default().centre(), &groups, &SolveOptions::default()).unwrap();
    let opts = SolveOptions {
        method: Method::Parameter,
        starts: Some(Arc::new(starts)),
        ..SolveOptions::default()
    };
    cases
        .par_iter()
        .map(|c| solve_group(&c.robot, &c.group, &opts).unwrap())
        .collect()
}

/// Groups in which two paths end at one huge solution (condition number ~1e16 and more):
/// with double-precision polishing their end points stayed farther apart than the
/// deduplication's tolerance and the solve reported 217 of 216 (or 218). Drawn by the
/// 10,000-sample study (seed 1) with its start systems adapted to the sampler's centre.
#[test]
fn end_points_of_one_huge_solution_are_merged() {
    let cases: Vec<StudyCase> = serde_json::from_str(include_str!("data/duplicate_groups.json")).unwrap();
    for (c, r) in cases.iter().zip(&solve_as_the_study_did(&cases)) {
        assert_eq!(r.found, r.expected, "sample {} group {:?}", c.sample, c.group);
        let largest = r.solutions.iter().map(|s| s.condition).fold(0.0, f64::max);
        assert!(
            largest > 1e14,
            "sample {} group {:?}: largest condition number {largest:.1e}",
            c.sample,
            c.group
        );
    }
}

/// Groups with a conjugate pair of huge solutions (|G| ~ 1e6, condition number ~1e18) whose
/// double-precision residuals (3e-9 to 1e-8) are rounding-limited: both must be found. When
/// one path reaches such a solution and its partner stalls, the conjugate completion
/// accepts the conjugate by the bound the solution met (with a bound of 1e-9, sample 465
/// gave 155 of 156 with the engine before the structured LU; sample 168's first round now
/// needs that bound, a later round also reaches the partner). Drawn by a 500-sample study
/// (seed 1). The group of sample 274 that this test held before now loses both paths of its
/// pair (|G| 2.4e6, condition 1.7e20) and is among the study's incomplete rows.
#[test]
fn the_conjugate_of_a_huge_solution_is_accepted_like_the_solution() {
    let cases: Vec<StudyCase> = serde_json::from_str(include_str!("data/conjugate_groups.json")).unwrap();
    for (c, r) in cases.iter().zip(&solve_as_the_study_did(&cases)) {
        assert_eq!(r.found, r.expected, "sample {} group {:?}", c.sample, c.group);
        // the case still exercises the bound: a conjugate pair of huge solutions (whose end
        // points' residuals exceed 1e-9; the certified centres reported are refined)
        let huge: Vec<_> = r.solutions.iter().filter(|s| s.position[0].norm() > 1e5).collect();
        let pair = huge.iter().any(|u| {
            huge.iter()
                .any(|v| (0..3).all(|k| (u.position[k] - v.position[k].conj()).norm() < 1e-6 * u.position[k].norm()))
        });
        assert!(
            pair,
            "sample {} group {:?}: no conjugate pair of huge solutions",
            c.sample, c.group
        );
    }
}

/// Solve each case as a study does (family starts, the default method), check that it is
/// complete with exactly two distinct solutions of |G| > 1e6, and return that pair.
fn complete_with_a_huge_pair(cases_json: &str) -> Vec<(Vec<usize>, [TautSolution; 2])> {
    let cases: Vec<Case> = serde_json::from_str(cases_json).unwrap();
    let centre = HexagonSampler::default().centre();
    let groups: Vec<Vec<usize>> = cases.iter().map(|c| c.group.clone()).collect();
    let starts = family_starts(&centre, &groups, &SolveOptions::default()).unwrap();
    let family = SolveOptions {
        starts: Some(Arc::new(starts)),
        ..SolveOptions::default()
    };
    let reports: Vec<TautReport> = cases
        .par_iter()
        .map(|c| solve_group(&c.robot, &c.group, &family).unwrap())
        .collect();
    let size = |s: &TautSolution| s.position.iter().map(|x| x.norm()).fold(0.0, f64::max);
    cases
        .iter()
        .zip(reports)
        .map(|(c, r)| {
            assert!(r.complete, "group {:?}: {} of {}", c.group, r.found, r.expected);
            let huge: Vec<TautSolution> = r.solutions.into_iter().filter(|s| size(s) > 1e6).collect();
            let sizes: Vec<f64> = huge.iter().map(size).collect();
            let pair: [TautSolution; 2] = huge
                .try_into()
                .unwrap_or_else(|_| panic!("group {:?}: sizes {sizes:?}", c.group));
            let gap = (0..3)
                .map(|k| (pair[0].position[k] - pair[1].position[k]).norm())
                .fold(0.0, f64::max);
            assert!(
                gap > 1e-6 * size(&pair[0]),
                "group {:?}: the pair is one point",
                c.group
            );
            (c.group.clone(), pair)
        })
        .collect()
}

/// Groups of the seed-1 study (samples 213, 247 and 307 of the section-5.2 sampler) with a
/// pair of still larger solutions (|G| ~ 1e6 to 1e7, condition numbers ~1e20) on whose
/// paths the double-precision corrector cannot converge before t = 1: every solve, from any
/// start and seed, stopped at 154 of 156 until the paths that failed twice were finished in
/// double-double arithmetic (`precision::track_extended`).
#[test]
fn stalled_huge_pairs_are_finished_in_double_double_arithmetic() {
    for (group, pair) in complete_with_a_huge_pair(include_str!("data/stalled_pair_groups.json")) {
        // each satisfies the equations to the rounding of terms of size |G|^2 evaluated in
        // doubles (about u |G| relative)
        for s in &pair {
            let size = s.position.iter().map(|x| x.norm()).fold(0.0, f64::max);
            assert!(
                s.residual < 1e-13 * size,
                "group {group:?}: residual {:.1e} at |G| {size:.1e}",
                s.residual
            );
        }
    }
}

/// Groups of the seed-1 study (3-136 of sample 311, 3-256 and 4-1256 of sample 363, 3-346
/// of sample 1134) where every path from the start systems adapted to the sampler's centre
/// stalls short of a pair of huge solutions (|G| ~ 7e6 to 4e7, condition ~1e20 to 1e24), in
/// double and in double-double arithmetic alike, and a solve from scratch stopped at 154 of
/// 156 (214 of 216) too: the paths from the stored generic start, tracked next, reach the
/// pair. In sample 1134 they do with the random choices of a solve from that start alone
/// (the generator of the seed afresh), not with the family solve's generator as it stood.
#[test]
fn pairs_that_the_family_paths_miss_are_reached_from_the_generic_start() {
    complete_with_a_huge_pair(include_str!("data/family_stalled_groups.json"));
}

/// Groups of the seed-1 study (3-146 of sample 3363, 3-245 of 3665, 3-356 of 4307, 3-245 of
/// 5026, 3-156 of 5425, 3-125 of 8695, 3-456 of 9901) with a pair at |G| ~ 2.5e7 to 3e9,
/// condition 2e22 to 2e25, that every solve, from any start and seed, left at 154 of 156:
/// the double-double continuation of its paths, with a Runge-Kutta predictor, took steps of
/// 1e-8 near t = 1 (its stages evaluate the tangent field off the path, which turns within a
/// far smaller distance there than the path itself) and ran out of steps; with the Hermite
/// predictor on the path's own points it finishes them in a tenth of a second.
#[test]
fn pairs_whose_paths_stalled_in_double_double_arithmetic_are_finished() {
    complete_with_a_huge_pair(include_str!("data/late_stalled_groups.json"));
}

/// A group of the seed-1 study (4-1235 of sample 856) with a pair at |G| ~ 2.5e8, condition
/// ~3e26, where the double-double continuation meets its noise floor before t = 1 from most
/// starts: the solves from scratch at other random points with other gammas reach it, from
/// the sixth on (with seed 1).
#[test]
fn pairs_that_the_first_solves_from_scratch_miss_are_reached_by_the_next_ones() {
    complete_with_a_huge_pair(include_str!("data/recovery_groups.json"));
}
