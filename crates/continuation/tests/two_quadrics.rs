//! The engine on a system it knows nothing else about: x^2 + y^2 = a, x y = b, whose four
//! solutions have a closed form ((x + y)^2 = a + 2b, (x - y)^2 = a - 2b). The formula is
//! written once; Jacobians, parameter derivatives and path series come from it and are
//! checked against finite differences and the closed form.

use continuation::endpoints::{NoSymmetry, SolutionSet};
use continuation::expansion::SeriesExpansion;
use continuation::harvest::{harvest_from, Effort, Extended, Harvest, HarvestOptions};
use continuation::linalg::{Layout, Lu};
use continuation::monodromy::{monodromy, MonodromyOptions};
use continuation::numbers::series::Affine;
use continuation::numbers::Ring;
use continuation::parameter_homotopy::ParameterHomotopy;
use continuation::system::{Parameters, System, SystemExpansion};
use continuation::tracker::{taylor_coefficients, Homotopy, PathExpansion, TaylorHomotopy, TrackerOptions};
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::ops::Mul;

#[derive(Clone, Debug, PartialEq)]
struct AB([C; 2]);

impl Parameters for AB {
    fn shifted(&self, dp: &Self, s: C) -> Self {
        AB([self.0[0] + dp.0[0] * s, self.0[1] + dp.0[1] * s])
    }
    fn delta(&self, to: &Self) -> Self {
        AB([to.0[0] - self.0[0], to.0[1] - self.0[1]])
    }
}

struct TwoQuadrics;

fn random_c(rng: &mut ChaCha8Rng) -> C {
    C::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))
}

impl System<2, 3> for TwoQuadrics {
    type Params = AB;
    type Coefficients<Q: Copy> = [Q; 2];
    type Symmetry = NoSymmetry;
    type Expansion<'a> = SeriesExpansion<'a, Self, 2, 3>;

    fn coefficients<Q: Copy>(&self, p: &AB, dp: &AB, make: impl Fn(C, C) -> Q) -> [Q; 2] {
        [make(p.0[0], dp.0[0]), make(p.0[1], dp.0[1])]
    }

    fn equations<T: Ring + Mul<Q, Output = T>, Q: Copy>(&self, w: &[T; 3], p: &[Q; 2]) -> [T; 3] {
        let (x, y, s) = (w[0], w[1], w[2]);
        let s2 = s * s;
        [
            x * x + y * y - s2 * p[0],
            x * y - s2 * p[1],
            T::constant(C::new(0.0, 0.0)),
        ]
    }

    fn relative_residual(&self, z: &SVector<C, 2>, p: &AB) -> f64 {
        let (x, y) = (z[0], z[1]);
        let first = (x * x + y * y - p.0[0]).norm() / (x.norm_sqr() + y.norm_sqr() + p.0[0].norm()).max(1e-300);
        let second = (x * y - p.0[1]).norm() / (x.norm() * y.norm() + p.0[1].norm()).max(1e-300);
        first.max(second)
    }

    fn random_point(&self, rng: &mut ChaCha8Rng) -> AB {
        AB([random_c(rng), random_c(rng)])
    }

    fn expansion<'a>(&'a self, patch: &SVector<C, 3>, moving: [Affine; 2]) -> SeriesExpansion<'a, Self, 2, 3> {
        SeriesExpansion::new(self, patch, moving)
    }
}

/// The four solutions from the closed form.
fn closed_form(p: &AB) -> Vec<SVector<C, 2>> {
    let (sum, difference) = ((p.0[0] + p.0[1] * 2.0).sqrt(), (p.0[0] - p.0[1] * 2.0).sqrt());
    let mut out = Vec::new();
    for u in [sum, -sum] {
        for v in [difference, -difference] {
            out.push(SVector::from([(u + v) * 0.5, (u - v) * 0.5]));
        }
    }
    out
}

fn point() -> (AB, SVector<C, 3>, SVector<C, 3>) {
    let p = AB([C::new(0.7, -0.2), C::new(0.3, 0.4)]);
    let w = SVector::from([C::new(0.4, 0.1), C::new(-0.3, 0.5), C::new(0.9, -0.2)]);
    let patch = SVector::from([C::new(0.2, 0.1), C::new(-0.4, 0.3), C::new(0.5, 0.0)]);
    (p, w, patch)
}

#[test]
fn the_jacobian_from_the_formula_matches_finite_differences() {
    let (p, w, patch) = point();
    let (f, jac) = TwoQuadrics.homogeneous_residual_and_jacobian(&w, &p, &patch);
    let h = 1e-7;
    for c in 0..3 {
        let mut shifted = w;
        shifted[c] += h;
        let (g, _) = TwoQuadrics.homogeneous_residual_and_jacobian(&shifted, &p, &patch);
        for r in 0..3 {
            let fd = (g[r] - f[r]) / h;
            assert!(
                (fd - jac[(r, c)]).norm() < 1e-6,
                "entry ({r}, {c}): {} against {}",
                jac[(r, c)],
                fd
            );
        }
    }
    // the patch row is the engine's: patch . w - 1
    assert!((f[2] - (patch.dot(&w) - 1.0)).norm() < 1e-15);
}

#[test]
fn the_parameter_derivative_from_the_formula_matches_finite_differences() {
    let (p, w, patch) = point();
    let dp = AB([C::new(-0.3, 0.8), C::new(0.5, 0.1)]);
    let derivative = TwoQuadrics.homogeneous_parameter_derivative(&w, &p, &dp);
    let h = 1e-7;
    let (f0, _) = TwoQuadrics.homogeneous_residual_and_jacobian(&w, &p, &patch);
    let (f1, _) = TwoQuadrics.homogeneous_residual_and_jacobian(&w, &p.shifted(&dp, C::from(h)), &patch);
    for r in 0..3 {
        assert!(((f1[r] - f0[r]) / h - derivative[r]).norm() < 1e-6);
    }
}

#[test]
fn the_path_series_predicts_the_path() {
    // Taylor coefficients from the series expansion: the predicted point after a small step
    // is within O(u^5) of the corrected one.
    let start = AB([C::new(0.9, 0.3), C::new(0.2, -0.4)]);
    let target = AB([C::new(-0.5, 0.6), C::new(0.7, 0.2)]);
    let z0 = closed_form(&start)[0];
    let (h, w0) = ParameterHomotopy::<TwoQuadrics, 2, 3>::through(&TwoQuadrics, &start, &target, C::from(1.0), &z0);
    let mut lu = Lu::workspace(Layout::dense());
    h.residual_and_jacobian_into(&w0, 0.0, &mut SVector::zeros(), lu.matrix_mut());
    assert!(lu.factorise_in_place());
    let mut expansion = h.new_expansion();
    let x = taylor_coefficients(&h, &mut expansion, &w0, 0.0, &lu);
    for dt in [1e-2, 5e-3] {
        let u = h.local_step(0.0, dt);
        let taylor = x[0] + (x[1] + (x[2] + (x[3] + x[4] * u) * u) * u) * u;
        // the exact point at t = dt, in affine coordinates, is the closed-form root nearest to z0
        let p = h.params_at(dt);
        let exact = closed_form(&p)
            .into_iter()
            .min_by(|a, b| (a - z0).norm().total_cmp(&(b - z0).norm()))
            .unwrap();
        let affine = SVector::<C, 2>::from([taylor[0] / taylor[2], taylor[1] / taylor[2]]);
        assert!(
            (affine - exact).norm() < 50.0 * dt.powi(5),
            "step {dt}: error {:.1e}",
            (affine - exact).norm()
        );
    }
    // the expansion restarts cleanly at another point
    expansion.restart(
        &w0,
        [Affine {
            c0: C::from(1.0),
            c1: C::from(0.0),
        }; 2],
    );
    let _ = expansion.next_residual();
}

#[test]
fn monodromy_and_parameter_homotopy_find_the_four_solutions() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let base = TwoQuadrics.random_point(&mut rng);
    let seed = closed_form(&base)[0];
    let opts = MonodromyOptions::default();
    let found = monodromy::<TwoQuadrics, 2, 3>(&TwoQuadrics, &base, vec![seed], &mut rng, &opts);
    assert_eq!(found.solutions.len(), 4, "monodromy from one solution");

    // a real target: a + 2b > 0 > a - 2b, two conjugate pairs
    let target = AB([C::from(1.0), C::from(0.8)]);
    let mut effort = Effort::default();
    let harvest_opts = harvest_options();
    let harvest = harvest_four(&base, &found.solutions, &target, &harvest_opts, &mut rng, &mut effort);
    assert_eq!(harvest.points.len(), 4);
    let mut truth = SolutionSet::<2, NoSymmetry>::default();
    truth.extend(closed_form(&target));
    for z in harvest.points.points() {
        assert!(truth.find(z).is_some(), "{z:?} is not a root");
        assert!(TwoQuadrics.relative_residual(z, &target) < 1e-14);
    }
    assert_eq!(
        real_roots(&harvest),
        0,
        "a - 2b < 0: x - y is imaginary, no root is real"
    );

    // and one whose four solutions are real: a > 2|b|
    let target = AB([C::from(1.0), C::from(0.3)]);
    let harvest = harvest_four(&base, &found.solutions, &target, &harvest_opts, &mut rng, &mut effort);
    assert_eq!(real_roots(&harvest), 4);
}

/// Three retries, toward a real target (conjugates added), the default tracker.
fn harvest_options() -> HarvestOptions {
    HarvestOptions {
        tracker: TrackerOptions::default(),
        retries: 3,
        real_target: true,
        progress: None,
        extended: Extended::Never,
        first_rounds_only: false,
        crossings_at: None,
    }
}

/// The roots at `target` continued from `starts`, roots at `base`, in a new harvest that
/// stops once it holds four.
fn harvest_four(
    base: &AB,
    starts: &[SVector<C, 2>],
    target: &AB,
    opts: &HarvestOptions,
    rng: &mut ChaCha8Rng,
    effort: &mut Effort,
) -> Harvest<2, NoSymmetry> {
    let mut harvest = Harvest::default();
    harvest_from::<TwoQuadrics, 2, 3>(
        &TwoQuadrics,
        base,
        starts,
        target,
        Some(4),
        opts,
        rng,
        &mut harvest,
        effort,
    );
    harvest
}

fn real_roots(harvest: &Harvest<2, NoSymmetry>) -> usize {
    let real = |z: &&SVector<C, 2>| continuation::endpoints::is_real::<NoSymmetry, 2>(z);
    harvest.points.points().iter().filter(real).count()
}

#[test]
fn an_affine_jacobian_is_the_homogeneous_one_at_s_equal_one() {
    let (p, _, _) = point();
    let z = SVector::from([C::new(0.4, 0.1), C::new(-0.3, 0.5)]);
    let (f, jac) = TwoQuadrics.residual_and_jacobian(&z, &p);
    let expected: SMatrix<C, 2, 2> = SMatrix::from([[z[0] * 2.0, z[1]], [z[1] * 2.0, z[0]]]);
    assert!((jac - expected).norm() < 1e-15);
    assert!((f[0] - (z[0] * z[0] + z[1] * z[1] - p.0[0])).norm() < 1e-15);
}

mod certification {
    use super::*;
    use continuation::certify::{certify, certify_set, Certification};

    #[test]
    fn every_root_is_certified_and_the_real_ones_as_real() {
        let target = AB([C::from(1.0), C::from(0.3)]);
        let roots = closed_form(&target);
        let set = certify_set::<TwoQuadrics, 2, 3>(&TwoQuadrics, &roots, &target, true);
        assert_eq!(set.distinct_certified(), 4);
        assert_eq!(set.real_certified(), 4);
        // complex parameters: certified, realness not claimed
        let complex = AB([C::new(1.0, 0.2), C::new(0.3, -0.1)]);
        let set = certify_set::<TwoQuadrics, 2, 3>(&TwoQuadrics, &closed_form(&complex), &complex, false);
        assert_eq!((set.distinct_certified(), set.real_certified()), (4, 0));
        // real parameters with two conjugate pairs: none is real
        let pairs = AB([C::from(1.0), C::from(0.8)]);
        let set = certify_set::<TwoQuadrics, 2, 3>(&TwoQuadrics, &closed_form(&pairs), &pairs, true);
        assert_eq!((set.distinct_certified(), set.real_certified()), (4, 0));
    }

    #[test]
    fn a_point_moved_by_1e_6_is_not_certified() {
        let target = AB([C::from(1.0), C::from(0.3)]);
        let root = closed_form(&target)[0];
        let moved = root + SVector::from([C::new(1e-6, 0.0), C::new(0.0, 0.0)]);
        assert!(matches!(
            certify::<TwoQuadrics, 2, 3>(&TwoQuadrics, &moved, &target, true),
            Certification::NotCertified(_)
        ));
        // 1e-12 away it is the same root, certified within a box that holds it
        let close = root + SVector::from([C::new(1e-12, 0.0), C::new(0.0, 0.0)]);
        let Certification::Certified(c) = certify::<TwoQuadrics, 2, 3>(&TwoQuadrics, &close, &target, true) else {
            panic!("not certified")
        };
        assert!(c.real && c.contains(&root));
    }

    #[test]
    fn two_end_points_of_one_root_are_not_two_solutions() {
        let target = AB([C::from(1.0), C::from(0.3)]);
        let roots = closed_form(&target);
        let twice = vec![
            roots[0],
            roots[1],
            roots[0] + SVector::from([C::new(3e-15, 0.0), C::new(0.0, 0.0)]),
            roots[2],
        ];
        let set = certify_set::<TwoQuadrics, 2, 3>(&TwoQuadrics, &twice, &target, true);
        assert_eq!(set.overlapping, vec![(0, 2)]);
        assert_eq!(set.distinct_certified(), 2);
    }

    /// a - 2b = 2^-52: the roots come in pairs 2^-25 apart (x - y = +-2^-26), the Jacobian's
    /// determinant 2 (x + y)(x - y) is 1e-8 and the residual's rounding in doubles moves a
    /// Newton step by more than a box of that size absorbs. The double-double tier (centre
    /// refined, residual and Jacobian in double-double balls) certifies all four, as distinct
    /// real roots, in boxes far below the double rounding of the point.
    #[test]
    fn nearly_double_roots_are_certified_in_double_double_balls() {
        let target = AB([C::from(1.0 + f64::EPSILON), C::from(0.5)]);
        let roots = closed_form(&target);
        let set = certify_set::<TwoQuadrics, 2, 3>(&TwoQuadrics, &roots, &target, true);
        assert_eq!(
            (set.distinct_certified(), set.real_certified()),
            (4, 4),
            "{:?}",
            set.certifications
        );
        for (root, c) in roots.iter().zip(&set.certifications) {
            let Certification::Certified(c) = c else { unreachable!() };
            assert!(c.radius() < 1e-15, "box radius {:e}", c.radius());
            // the exact root (u +- v)/2 with v = 2^-26 lies in the box
            let v = 2f64.powi(-26);
            let u = (2.0 + f64::EPSILON).sqrt();
            assert!(
                [(u + v) / 2.0, (u - v) / 2.0, -(u + v) / 2.0, -(u - v) / 2.0]
                    .iter()
                    .any(|x| (c.centre[0].re - x).abs() <= c.radii[0] + 1e-16),
                "{root:?}"
            );
        }
        // the same tier refuses a point 1e-6 away, and two end points of one root overlap
        let moved = roots[0] + SVector::from([C::new(1e-6, 0.0), C::new(0.0, 0.0)]);
        assert!(matches!(
            certify::<TwoQuadrics, 2, 3>(&TwoQuadrics, &moved, &target, true),
            Certification::NotCertified(_)
        ));
        let twice = vec![
            roots[0],
            roots[0] + SVector::from([C::new(1e-12, 0.0), C::new(0.0, 0.0)]),
        ];
        assert_eq!(
            certify_set::<TwoQuadrics, 2, 3>(&TwoQuadrics, &twice, &target, true).overlapping,
            vec![(0, 1)]
        );
    }

    #[test]
    fn singular_and_non_finite_points_are_reported() {
        // at a = b = 0 the origin is a root of multiplicity 4
        let degenerate = AB([C::from(0.0), C::from(0.0)]);
        let origin = SVector::from([C::new(0.0, 0.0), C::new(0.0, 0.0)]);
        assert!(matches!(
            certify::<TwoQuadrics, 2, 3>(&TwoQuadrics, &origin, &degenerate, true),
            Certification::NotCertified(_)
        ));
        let nan = SVector::from([C::new(f64::NAN, 0.0), C::new(1.0, 0.0)]);
        assert!(matches!(
            certify::<TwoQuadrics, 2, 3>(&TwoQuadrics, &nan, &degenerate, true),
            Certification::NotCertified(_)
        ));
        let huge = SVector::from([C::new(1e300, 0.0), C::new(1e300, 0.0)]);
        assert!(matches!(
            certify::<TwoQuadrics, 2, 3>(&TwoQuadrics, &huge, &AB([C::from(1.0), C::from(0.3)]), true),
            Certification::NotCertified(_)
        ));
    }
}

/// The end game at special targets: a = 2b makes x = y, two double roots (x = y = +-sqrt(b)),
/// each the limit of two paths; a = b = 0 leaves one root of multiplicity 4 at the origin.
#[test]
fn singular_roots_are_found_once_each_with_their_multiplicity() {
    use continuation::endgame::EndgameOptions;
    use continuation::solve::{cluster_ends, solve_to_the_end, EndKind, PathEnd};
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let start = TwoQuadrics.random_point(&mut rng);
    let starts = closed_form(&start);
    let options = harvest_options();
    for (target, roots, multiplicity) in [
        (AB([C::from(2.0), C::from(1.0)]), vec![(1.0, 1.0), (-1.0, -1.0)], 2),
        (AB([C::from(0.0), C::from(0.0)]), vec![(0.0, 0.0)], 4),
    ] {
        let solve = solve_to_the_end::<TwoQuadrics, 2, 3>(
            &TwoQuadrics,
            &start,
            &starts,
            &target,
            &options,
            &EndgameOptions::default(),
            None,
            &mut rng,
        );
        assert_eq!(solve.ends.len(), 4);
        assert!(
            solve.ends.iter().all(|e| matches!(e, PathEnd::Finite { .. })),
            "every path ends at a finite point: {:?}",
            solve.ends
        );
        let clusters = cluster_ends::<TwoQuadrics, 2, 3>(&TwoQuadrics, &target, &solve.ends);
        assert_eq!(clusters.len(), roots.len(), "each singular root once: {clusters:?}");
        for (x, y) in roots {
            let root = SVector::from([C::from(x), C::from(y)]);
            let cluster = clusters
                .iter()
                .find(|c| (c.point - root).norm() < 1e-6)
                .expect("the root is among the limits");
            assert_eq!(cluster.paths, multiplicity);
            assert_eq!(
                cluster.kind,
                EndKind::Singular,
                "an isolated root, not a set of solutions"
            );
        }
    }
}

#[test]
fn the_trace_test_accepts_the_four_solutions_and_finds_the_one_left_out() {
    use continuation::trace::trace_test;
    let base = AB([C::new(0.7, -0.2), C::new(0.3, 0.4)]);
    let all = closed_form(&base);
    let opts = MonodromyOptions::default();
    let complete = trace_test::<TwoQuadrics, 2, 3, 3, 4>(&TwoQuadrics, &base, &all, 5, &opts).expect("no path lost");
    assert!(
        complete.complete(),
        "the complete set: trace {:e}, {} missing",
        complete.value,
        complete.missing
    );
    assert!(complete.cut > 4);
    for left_out in 0..4 {
        let part: Vec<_> = all
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != left_out)
            .map(|(_, z)| *z)
            .collect();
        let partial =
            trace_test::<TwoQuadrics, 2, 3, 3, 4>(&TwoQuadrics, &base, &part, 5, &opts).expect("no path lost");
        assert!(
            !partial.complete() && partial.missing == 1,
            "without solution {left_out}: {partial:?}"
        );
    }
}

/// Multiplicity certificates against the closed form: at a = 2b the roots x = y = +-sqrt(b)
/// are double (corank one), a region around each holds exactly two solutions and no other
/// count is accepted; a pair of simple roots 1e-5 apart passes as a region of two, a simple
/// root as a region of one; at a = b = 0 the Jacobian vanishes (corank two) and nothing is
/// claimed.
#[test]
fn a_region_around_a_double_root_is_proven_to_hold_two_solutions() {
    use continuation::multiplicity::certify_multiplicity;
    let double = AB([C::from(2.0), C::from(1.0)]);
    for root in [[1.0, 1.0], [-1.0, -1.0]] {
        // an end game's estimate: off the root by 1e-9
        let z = SVector::from([C::new(root[0] + 1e-9, 2e-10), C::new(root[1] - 3e-10, 0.0)]);
        let proof = certify_multiplicity::<TwoQuadrics, 2, 3>(&TwoQuadrics, &z, &double, 2).expect("double root");
        assert_eq!(proof.multiplicity, 2);
        // the region is small and holds the root
        assert!((0..2).all(|i| (proof.centre[i] - C::from(root[i])).norm() < proof.radii[i] && proof.radii[i] < 1e-2));
        // and it is disjoint from the other double root's
        for claim in [1, 3, 4] {
            let wrong = certify_multiplicity::<TwoQuadrics, 2, 3>(&TwoQuadrics, &z, &double, claim);
            assert!(wrong.is_err(), "a double root is not {claim}-fold: {wrong:?}");
        }
    }
    // a - 2b = 1e-10: (x - y)^2 = 1e-10, two simple roots 1e-5 apart near (1, 1)
    let split = AB([C::from(2.0 + 1e-10), C::from(1.0)]);
    let near = SVector::from([C::from(1.0), C::from(1.0)]);
    let pair = certify_multiplicity::<TwoQuadrics, 2, 3>(&TwoQuadrics, &near, &split, 2).expect("a close pair");
    let roots = closed_form(&split);
    assert_eq!(
        roots
            .iter()
            .filter(|r| (0..2).all(|i| (r[i] - pair.centre[i]).norm() < pair.radii[i]))
            .count(),
        2,
        "both roots of the pair in the region"
    );
    // a simple root: a region of one
    let generic = AB([C::new(0.7, -0.2), C::new(0.3, 0.4)]);
    let simple = closed_form(&generic)[0];
    assert!(certify_multiplicity::<TwoQuadrics, 2, 3>(&TwoQuadrics, &simple, &generic, 1).is_ok());
    // corank two at the origin of a = b = 0 (multiplicity 4): not certified
    let zero = AB([C::from(0.0), C::from(0.0)]);
    let origin = SVector::from([C::new(1e-9, 0.0), C::new(0.0, -1e-9)]);
    let why = certify_multiplicity::<TwoQuadrics, 2, 3>(&TwoQuadrics, &origin, &zero, 4).unwrap_err();
    assert!(why.contains("corank 2"), "{why}");
}
