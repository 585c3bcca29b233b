//! Degenerate or invalid robots give a one-line error, never a panic or a hang.

use dgp_core::taut::{solve_group, SolveOptions};
use dgp_core::{DgpError, Robot};

fn robot(n: usize) -> Robot {
    Robot {
        a: (0..n)
            .map(|i| [10.0 * (i as f64).cos(), 10.0 * (i as f64).sin(), 0.0])
            .collect(),
        b: (0..n)
            .map(|i| [3.0 * (i as f64).cos(), 3.0 * (i as f64).sin(), 1.5])
            .collect(),
        g: [0.0; 3],
        load: [0.0, 0.0, 10.0],
        lengths: vec![12.0; n],
    }
}

fn error_of(r: &Robot) -> String {
    let group: Vec<usize> = (0..r.cables().clamp(2, 6)).collect();
    let err = solve_group(r, &group, &SolveOptions::default()).expect_err("must be rejected");
    assert!(matches!(err, DgpError::InvalidRobot(_)));
    let msg = err.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    msg
}

#[test]
fn cable_counts_out_of_range() {
    assert!(error_of(&robot(0)).contains("0 cables"));
    assert!(error_of(&robot(7)).contains("7 cables"));
}

#[test]
fn unequal_counts() {
    let mut r = robot(3);
    r.b.pop();
    assert!(error_of(&r).contains("platform anchors"));
    let mut r = robot(3);
    r.lengths.push(1.0);
    assert!(error_of(&r).contains("cable lengths"));
}

/// The error of a robot that `validate` accepts and `validate_distinct_anchors` refuses.
fn distinct_anchors_error(r: &Robot) -> String {
    assert!(r.validate().is_ok());
    r.validate_distinct_anchors().unwrap_err().to_string()
}

#[test]
fn coincident_anchors() {
    // one anchor shared by two cables is a robot people build; both shared is one cable
    let mut r = robot(3);
    r.a[2] = r.a[0];
    assert!(distinct_anchors_error(&r).contains("A1 and A3 coincide"));
    r.b[2] = r.b[0];
    assert!(error_of(&r).contains("cables 1 and 3 are one cable (A1 = A3 and B1 = B3)"));
    let mut r = robot(3);
    r.b[1] = r.b[0];
    assert!(distinct_anchors_error(&r).contains("B1 and B2 coincide"));
}

#[test]
fn zero_load() {
    let mut r = robot(3);
    r.load = [0.0; 3];
    assert!(error_of(&r).contains("load is zero"));
}

#[test]
fn non_positive_or_non_finite_values() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut r = robot(3);
        r.lengths[1] = bad;
        assert!(error_of(&r).contains("length of cable 2"));
    }
    let mut r = robot(3);
    r.a[1][2] = f64::NAN;
    assert!(error_of(&r).contains("A2"));
    let mut r = robot(3);
    r.b[0][0] = f64::INFINITY;
    assert!(error_of(&r).contains("B1"));
    let mut r = robot(3);
    r.g[0] = f64::NAN;
    assert!(error_of(&r).contains("G"));
    let mut r = robot(3);
    r.load[2] = f64::NEG_INFINITY;
    assert!(error_of(&r).contains("load"));
}

#[test]
fn invalid_groups() {
    let r = robot(4);
    for group in [vec![0, 0, 1], vec![0, 4], vec![0]] {
        let err = solve_group(&r, &group, &SolveOptions::default()).expect_err("invalid group");
        assert!(matches!(err, DgpError::InvalidGroup(_)), "{err}");
    }
}

#[test]
fn unknown_method_name() {
    let err = "bertini".parse::<dgp_core::taut::Method>().expect_err("unknown");
    assert!(err.to_string().contains("unknown method 'bertini'"));
}

#[test]
fn invalid_one_cable_group() {
    let r = robot(3);
    let err = dgp_core::equilibria::solve_one_group(&r, &[3], &SolveOptions::default()).expect_err("no cable 4");
    assert!(
        err.to_string()
            .contains("cables [4] are not distinct cables among 1..3"),
        "{err}"
    );
    let mut bad = robot(3);
    bad.load = [0.0; 3];
    let err = dgp_core::equilibria::solve_one_group(&bad, &[0], &SolveOptions::default()).expect_err("zero load");
    assert!(matches!(err, DgpError::InvalidRobot(_)));
}

/// Units are the user's: a tiny or huge load is a load, and the solutions scale with it.
#[test]
fn tiny_and_huge_loads_are_loads() {
    let r = robot(2);
    let reference = solve_group(&r, &[0, 1], &SolveOptions::default()).unwrap();
    for scale in [1e-300, 1e300] {
        let mut scaled = r.clone();
        scaled.load = r.load.map(|c| c * scale);
        let report = solve_group(&scaled, &[0, 1], &SolveOptions::default()).expect("a valid load");
        assert_eq!(report.found, reference.found);
        let (t, t0) = (
            report.solutions[0].tensions[0].re,
            reference.solutions[0].tensions[0].re,
        );
        assert!(
            (t / scale - t0).abs() < 1e-8 * t0.abs().max(1.0),
            "tension {t} at load scale {scale}"
        );
    }
}
