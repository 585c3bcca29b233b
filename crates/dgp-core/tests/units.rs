//! Classification in any units, through the engine directly (the Python layer hands it the
//! dimensionless robot; the engine must not need that): the same robot with lengths scaled
//! by 1e-150 ... 1e150 and the load by 1e-100 ... 1e100 gets the same flags, the same
//! stability verdicts and the same reduced-Hessian eigenvalues (relative 1e-9), in the DGP
//! and in the inverse problem. In units of 1e-20 and below the reduced Hessian of the user's
//! units has eigenvalues far below 1: a neutral-direction floor at 1.0 there called every
//! stable configuration neutral.

mod common;

use dgp_core::equilibria::{solve_equilibria, Equilibrium, Flag, GroupResult};
use dgp_core::igp::{solve_igp, Assignment, Geometry, IgpReport, PointOnPlane};
use dgp_core::taut::SolveOptions;
use dgp_core::Robot;

/// (length scale, force scale) pairs: each alone at both extremes, then both at once.
const SCALES: [(f64, f64); 6] = [
    (1e-150, 1.0),
    (1e-20, 1.0),
    (1e150, 1.0),
    (1.0, 1e-100),
    (1.0, 1e100),
    (1e150, 1e-100),
];

fn scaled_robot(robot: &Robot, length: f64, force: f64) -> Robot {
    let p = |v: &[f64; 3]| v.map(|c| c * length);
    Robot {
        a: robot.a.iter().map(p).collect(),
        b: robot.b.iter().map(p).collect(),
        g: p(&robot.g),
        load: robot.load.map(|c| c * force),
        lengths: robot.lengths.iter().map(|l| l * length).collect(),
    }
}

fn assert_same_equilibrium(reference: &Equilibrium, got: &Equilibrium, what: &str) {
    assert_eq!((got.flag, got.stable), (reference.flag, reference.stable), "{what}");
    assert_eq!(
        got.hessian_eigenvalues.len(),
        reference.hessian_eigenvalues.len(),
        "{what}"
    );
    let size = reference.hessian_eigenvalues.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (u, v) in reference.hessian_eigenvalues.iter().zip(&got.hessian_eigenvalues) {
        assert!(
            (u - v).abs() <= 1e-9 * size.max(f64::MIN_POSITIVE),
            "{what}: eigenvalue {v:e} for {u:e}"
        );
    }
}

fn assert_same_groups(reference: &[GroupResult], got: &[GroupResult], what: &str) {
    assert_eq!(reference.len(), got.len());
    for (r, g) in reference.iter().zip(got) {
        assert_eq!(r.group, g.group);
        assert_eq!(
            (g.complete(), g.real.len(), g.complex),
            (r.complete(), r.real.len(), r.complex),
            "{what} group {:?}",
            r.group
        );
        for (k, (u, v)) in r.real.iter().zip(&g.real).enumerate() {
            assert_same_equilibrium(u, v, &format!("{what} group {:?} equilibrium {k}", r.group));
        }
    }
}

fn feasible(results: &[GroupResult]) -> Vec<&Equilibrium> {
    results
        .iter()
        .filter(|g| g.group.len() > 1)
        .flat_map(|g| g.real.iter().filter(|e| e.flag >= Flag::NonnegativeTensions))
        .collect()
}

#[test]
fn table_5_3_in_any_units_has_the_same_classification() {
    let robot = common::robot(&common::tables()["table_5_3"]);
    let opts = SolveOptions {
        certify: false,
        ..SolveOptions::default()
    };
    let reference = solve_equilibria(&robot, Some(&[2, 3, 4]), &opts).unwrap();
    // the thesis' Table 5.3: six configurations with nonnegative tensions, 4 and 6 stable
    let confs = feasible(&reference);
    assert_eq!((confs.len(), confs.iter().filter(|e| e.stable).count()), (6, 2));
    for (length, force) in SCALES {
        let got = solve_equilibria(&scaled_robot(&robot, length, force), Some(&[2, 3, 4]), &opts).unwrap();
        assert_same_groups(&reference, &got, &format!("lengths x {length:e}, load x {force:e}"));
    }
}

/// Table 4.1's inverse problem (orientation and G on a plane, 5 real solutions), with the
/// platform anchors shrunk by `platform` about G.
fn table_4_1(platform: f64, length: f64, force: f64) -> IgpReport {
    let t = &common::tables()["table_4_1"];
    let v = |p: &serde_json::Value| -> [f64; 3] { std::array::from_fn(|k| p[k].as_f64().unwrap()) };
    let s6 = 6f64.sqrt();
    let n = v(&t["n_times_sqrt6"]).map(|c| c / s6);
    let points = |key: &str, s: f64| {
        t[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| v(p).map(|c| c * s * length))
            .collect()
    };
    let geometry = Geometry {
        a: points("a", 1.0),
        b: points("b_minus_G_fixed", platform),
        g: [0.0; 3],
        load: [0.0, 0.0, 10.0 * force],
    };
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let plane = PointOnPlane {
        point: [0.0; 3],
        normal: n,
        offset: 3.0 / s6 * length,
    };
    solve_igp(
        &geometry,
        &Assignment::Spatial {
            rotation: Some(identity),
            planes: vec![plane],
        },
        &SolveOptions::default(),
    )
    .unwrap()
}

fn assert_same_igp(reference: &IgpReport, got: &IgpReport, what: &str) {
    assert_eq!(
        (got.found, got.complete),
        (reference.found, reference.complete),
        "{what}"
    );
    for (k, (r, g)) in reference.solutions.iter().zip(&got.solutions).enumerate() {
        assert_eq!(r.is_real, g.is_real, "{what} solution {k}");
        match (&r.equilibrium, &g.equilibrium) {
            (Some(u), Some(v)) => assert_same_equilibrium(u, v, &format!("{what} solution {k}")),
            (None, None) => {}
            _ => panic!("{what} solution {k}: classified in one unit only"),
        }
    }
}

#[test]
fn the_inverse_problem_in_any_units_has_the_same_classification() {
    let reference = table_4_1(1.0, 1.0, 1.0);
    let classified = reference
        .solutions
        .iter()
        .filter_map(|s| s.equilibrium.as_ref())
        .count();
    assert!(
        reference.complete && classified == 5,
        "Table 4.1: five real solutions, each classified"
    );
    for (length, force) in SCALES {
        assert_same_igp(
            &reference,
            &table_4_1(1.0, length, force),
            &format!("lengths x {length:e}, load x {force:e}"),
        );
    }
}

#[test]
fn small_eigenvalues_keep_their_verdict_in_any_units() {
    // a platform 1e-4 times as large: the rotations about G are nearly free, the reduced
    // Hessian's eigenvalues are small compared to 1 in the dimensionless frame
    let reference = table_4_1(1e-4, 1.0, 1.0);
    let eigenvalues: Vec<f64> = reference
        .solutions
        .iter()
        .filter_map(|s| s.equilibrium.as_ref())
        .flat_map(|e| e.hessian_eigenvalues.clone())
        .collect();
    assert!(
        !eigenvalues.is_empty() && eigenvalues.iter().any(|v| v.abs() < 1e-2),
        "{eigenvalues:?}"
    );
    for (length, force) in SCALES {
        assert_same_igp(
            &reference,
            &table_4_1(1e-4, length, force),
            &format!("lengths x {length:e}, load x {force:e}"),
        );
    }
}
