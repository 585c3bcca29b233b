//! All-taut solution sets of the thesis' robots: counts (Table 4.4, sections 4.1.4, 4.2) and
//! the configurations printed in Tables 5.2-5.4.

mod common;
use common::{floats, matches, robot, tables};
use dgp_core::taut::{solve_group, SolveOptions, TautReport};
use serde_json::Value;

fn solve_all_taut(table: &Value) -> TautReport {
    let r = robot(table);
    let group: Vec<usize> = (0..r.cables()).collect();
    let report = solve_group(&r, &group, &SolveOptions::default()).expect("valid robot");
    for s in report.solutions.iter().chain(&report.zero_tension) {
        assert!(s.residual < 1e-10, "residual {} of a returned solution", s.residual);
    }
    report
}

/// Every non-real solution of a real robot has its complex conjugate in the set.
fn assert_conjugate_pairs(report: &TautReport) {
    for s in report.solutions.iter().filter(|s| !s.is_real) {
        let has_pair = report.solutions.iter().any(|t| {
            (0..3).all(|k| (t.position[k] - s.position[k].conj()).norm() < 1e-6 * (1.0 + s.position[k].norm()))
                && (0..3).all(|r| (0..3).all(|c| (t.rotation[r][c] - s.rotation[r][c].conj()).norm() < 1e-6))
        });
        assert!(has_pair, "a complex solution without its conjugate");
    }
}

/// The listed configurations whose tensions are all positive on the given cables.
fn listed_with_taut(table: &Value, group: &[usize]) -> Vec<Value> {
    table["solutions"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| {
            let t = floats(&c["tension"]);
            t.iter().enumerate().all(|(i, &v)| group.contains(&i) == (v > 0.0))
        })
        .cloned()
        .collect()
}

#[test]
fn table_4_4_has_156_solutions() {
    let report = solve_all_taut(&tables()["table_4_4"]);
    assert_eq!(report.expected, 156);
    assert_eq!(report.found, 156);
    assert!(report.complete);
    assert_conjugate_pairs(&report);
}

#[test]
fn table_5_2_has_24_solutions_and_the_six_listed_configurations() {
    let table = &tables()["table_5_2"];
    let report = solve_all_taut(table);
    assert_eq!((report.found, report.found_zero_tension), (24, 16));
    assert!(report.complete);
    for s in &report.zero_tension {
        let cable = s
            .zero_tension_cable
            .expect("zero-tension solutions name their slack cable");
        assert!(s.tensions[cable].norm() < 1e-6);
    }
    assert_conjugate_pairs(&report);
    let listed = table["solutions"].as_array().unwrap();
    assert_eq!(listed.len(), 6);
    for conf in listed {
        let tensions = floats(&conf["tension"]);
        let hits = report.solutions.iter().filter(|s| matches(s, conf, &tensions)).count();
        assert_eq!(hits, 1, "conf. {} of Table 5.2 found {hits} times", conf["conf"]);
    }
}

#[test]
fn table_5_3_all_taut_has_216_solutions_and_conf_6() {
    let table = &tables()["table_5_3"];
    let report = solve_all_taut(table);
    assert_eq!((report.expected, report.found), (216, 216));
    assert_conjugate_pairs(&report);
    let listed = listed_with_taut(table, &[0, 1, 2, 3]);
    assert_eq!(
        listed.iter().map(|c| c["conf"].as_i64().unwrap()).collect::<Vec<_>>(),
        vec![6]
    );
    let tensions = floats(&listed[0]["tension"]);
    assert!(report.solutions.iter().any(|s| matches(s, &listed[0], &tensions)));
}

#[test]
fn table_5_4_all_taut_has_140_solutions_and_confs_12_13() {
    let table = &tables()["table_5_4"];
    let report = solve_all_taut(table);
    assert_eq!((report.expected, report.found), (140, 140));
    assert_conjugate_pairs(&report);
    let listed = listed_with_taut(table, &[0, 1, 2, 3, 4]);
    assert_eq!(
        listed.iter().map(|c| c["conf"].as_i64().unwrap()).collect::<Vec<_>>(),
        vec![12, 13]
    );
    for conf in &listed {
        let tensions = floats(&conf["tension"]);
        assert!(
            report.solutions.iter().any(|s| matches(s, conf, &tensions)),
            "conf. {} missing",
            conf["conf"]
        );
    }
}

/// The listed configurations with some slack cables are all-taut solutions of the
/// sub-robot of their taut cables (the slack-cable groups of Tables 5.3 and 5.4).
#[test]
fn slack_configurations_are_solutions_of_their_taut_group() {
    let t = tables();
    for name in ["table_5_3", "table_5_4"] {
        let table = &t[name];
        let r = robot(table);
        for conf in table["solutions"].as_array().unwrap() {
            let tension = floats(&conf["tension"]);
            let group: Vec<usize> = (0..tension.len()).filter(|&i| tension[i] > 0.0).collect();
            if group.len() < 2 {
                continue;
            }
            let report = solve_group(&r, &group, &SolveOptions::default()).unwrap();
            assert!(report.complete, "{name} group {group:?} incomplete");
            let taut: Vec<f64> = group.iter().map(|&i| tension[i]).collect();
            assert!(
                report.solutions.iter().any(|s| matches(s, conf, &taut)),
                "{name} conf. {} not found in group {group:?}",
                conf["conf"]
            );
        }
    }
}

/// Every solution of the thesis robots is certified (a unique solution in a disjoint box),
/// every real one is proven real, and so every all-taut group is proven complete: the count
/// is no longer only met but proven.
#[test]
fn every_thesis_robot_is_proven_complete() {
    for name in ["table_5_2", "table_4_4", "table_5_3", "table_5_4"] {
        let report = solve_all_taut(&common::tables()[name]);
        assert!(report.proven_complete, "{name}: {}", report.verdict);
        assert_eq!(report.verdict, "proven complete");
        assert_eq!(report.certified, report.expected + report.expected_zero_tension);
        for s in report.solutions.iter().chain(&report.zero_tension) {
            assert!(s.certified, "{name}: {:?}", s.not_certified);
            assert_eq!(
                s.real_certified, s.is_real,
                "{name}: realness proven exactly for the real solutions"
            );
            assert!(s.box_radius.unwrap() <= 1e-8);
        }
    }
}

/// Every group of taut cables of the Table 5.4 robot, the slack ones included, is proven
/// complete. Groups 3-134 and 4-1245 hold solutions of condition number 1e8 to 1e17 (a huge
/// pair among them) that double-precision balls cannot certify: the double-double tier of
/// the certificate proves them.
#[test]
fn every_group_of_table_5_4_is_proven_complete() {
    let table = &tables()["table_5_4"];
    let groups = dgp_core::equilibria::solve_equilibria(&robot(table), None, &SolveOptions::default()).unwrap();
    assert_eq!(groups.len(), 31); // every group of the 5 cables
    for g in &groups {
        assert!(
            g.proven_complete(),
            "{}: {}",
            dgp_core::equilibria::group_name(&g.group),
            g.verdict()
        );
    }
}
