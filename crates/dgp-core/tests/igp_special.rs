//! Inverse problems at special targets, where the generic count is only an upper bound: every
//! path of the generic set is tracked to the end and the report says what the ends are.

use dgp_core::igp::{solve_igp, Assignment, Geometry, IgpReport, IgpSolution, PointOnPlane};
use dgp_core::taut::SolveOptions;

/// The 3-cable robot of the thesis' Table 4.4.
fn table_4_4() -> Geometry {
    Geometry {
        a: vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 12.0, 0.0]],
        b: vec![[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        g: [0.0; 3],
        load: [0.0, 0.0, 10.0],
    }
}

/// G at `position`: three planes through G, one per axis.
fn position(p: [f64; 3]) -> Assignment {
    Assignment::Spatial {
        rotation: None,
        planes: (0..3)
            .map(|k| {
                let mut normal = [0.0; 3];
                normal[k] = 1.0;
                PointOnPlane {
                    point: [0.0; 3],
                    normal,
                    offset: p[k],
                }
            })
            .collect(),
    }
}

/// The real point of each set of positive dimension, with its tensions.
fn real_points(r: &IgpReport) -> Vec<&IgpSolution> {
    let ends = r.ends.as_ref().expect("a special target reports its ends");
    ends.positive_dimensional
        .iter()
        .map(|c| c.real_point.as_ref().expect("a real point"))
        .collect()
}

#[test]
fn g_on_a_base_anchor_gives_two_circles_of_poses_and_no_isolated_solution() {
    // G at A1 = 0: cable 1 passes through G, so the moment balance reads
    // lambda2 (R b2 x A2) + lambda3 (R b3 x A3) = 0. Those two vectors are perpendicular to
    // A2 and A3, so parallel only along z, which needs R b2 and R b3 horizontal and R b1
    // vertical; there the remaining balance is three homogeneous equations in lambda2 and
    // lambda3. So lambda2 = lambda3 = 0 everywhere, and the force balance leaves
    // lambda1 R b1 = F: R b1 = +-z with tension +-10, each a circle of rotations about the
    // vertical. The generic count, 24, is only an upper bound: every path ends on a circle.
    let r = solve_igp(&table_4_4(), &position([0.0, 0.0, 0.0]), &SolveOptions::default()).unwrap();
    let ends = r.ends.as_ref().expect("a special target reports its ends");
    assert_eq!(
        (ends.paths, ends.failed, ends.isolated, ends.finite),
        (24, 0, 0, 0),
        "{ends:?}"
    );
    assert!(r.complete && r.found == 0 && r.solutions.is_empty());
    assert_eq!(ends.positive_dimensional.len(), 2);
    assert_eq!(ends.positive_dimensional.iter().map(|c| c.paths).sum::<usize>(), 24);
    let mut tensions: Vec<f64> = Vec::new();
    for (c, s) in ends.positive_dimensional.iter().zip(real_points(&r)) {
        assert_eq!(c.dimension, 1);
        // the vertical axis, up to the signs of its zero components
        let axis = c.moves.replace("-0.000", "0.000");
        assert!(
            axis.starts_with("the platform turns about the axis (0.000, 0.000, 1.000)")
                || axis.starts_with("the platform turns about the axis (0.000, 0.000, -1.000)"),
            "{}",
            c.moves
        );
        assert!(
            c.moves.contains("G stays in place") && c.moves.contains("stay the same"),
            "{}",
            c.moves
        );
        assert!(
            s.residual < 1e-10 && s.position.iter().all(|x| x.norm() < 1e-12),
            "{} {:?}",
            s.residual,
            s.position
        );
        // R b1 = R e1, the first column of R, is vertical, and carries the load alone
        assert!(s.rotation[2][0].re.abs() > 1.0 - 1e-12, "{:?}", s.rotation);
        assert!(s.tensions[1].norm() < 1e-10 && s.tensions[2].norm() < 1e-10);
        tensions.push(s.tensions[0].re);
    }
    tensions.sort_by(f64::total_cmp);
    assert!(
        (tensions[0] + 10.0).abs() < 1e-9 && (tensions[1] - 10.0).abs() < 1e-9,
        "{tensions:?}"
    );
}

#[test]
fn the_identity_rotation_with_g_free_gives_a_vertical_line_of_positions() {
    // With R = I, B3 - G = z: G on the vertical through A3 = (0, 12, 0) with cable 3
    // vertical carries the load alone, for every height (lambda1 = lambda2 = 0, the moment
    // of cable 3 about G is zero). The generic count 1 is an upper bound: its one path ends
    // on that line.
    let identity = Assignment::Spatial {
        rotation: Some([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        planes: vec![],
    };
    let r = solve_igp(&table_4_4(), &identity, &SolveOptions::default()).unwrap();
    let ends = r.ends.as_ref().expect("a special target reports its ends");
    assert_eq!((ends.paths, ends.failed, ends.isolated), (1, 0, 0), "{ends:?}");
    assert!(r.complete && r.found == 0);
    let [c] = &ends.positive_dimensional[..] else {
        panic!("{ends:?}")
    };
    assert_eq!(c.dimension, 1);
    assert!(
        c.moves.contains("G moves along (0.000, 0.000, -1.000)")
            || c.moves.contains("G moves along (0.000, 0.000, 1.000)"),
        "{}",
        c.moves
    );
    let s = c.real_point.as_ref().expect("a real point");
    assert!(s.residual < 1e-10);
    assert!(s.position[0].norm() < 1e-10 && (s.position[1].re - 12.0).abs() < 1e-10);
    assert!(s.tensions[0].norm() < 1e-10 && s.tensions[1].norm() < 1e-10 && (s.tensions[2].norm() - 10.0).abs() < 1e-9);
}

#[test]
fn a_generic_target_is_not_special() {
    // Table 4.4's position (3, 4, 7): 24 distinct solutions, no end game
    let r = solve_igp(&table_4_4(), &position([3.0, 4.0, 7.0]), &SolveOptions::default()).unwrap();
    assert!(r.complete && r.found == 24 && r.ends.is_none());
    assert!(r.solutions.iter().all(|s| s.multiplicity == 1));
}
