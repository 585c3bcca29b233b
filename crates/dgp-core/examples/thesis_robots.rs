//! Solves the thesis' example robots with all cables taut and prints the counts.
use dgp_core::taut::{solve_group, SolveOptions};
use dgp_core::Robot;
use std::time::Instant;

fn robot(v: &serde_json::Value) -> Robot {
    let pts = |k: &str| {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|p| {
                let p = p.as_array().unwrap();
                [p[0].as_f64().unwrap(), p[1].as_f64().unwrap(), p[2].as_f64().unwrap()]
            })
            .collect::<Vec<_>>()
    };
    let load = v["load"].as_array().unwrap();
    Robot {
        a: pts("a"),
        b: pts("b"),
        g: [0.0; 3],
        load: [
            load[0].as_f64().unwrap(),
            load[1].as_f64().unwrap(),
            load[2].as_f64().unwrap(),
        ],
        lengths: v["rho"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect(),
    }
}

fn main() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/thesis-tables.json"
    ))
    .unwrap();
    let tables: serde_json::Value = serde_json::from_str(&text).unwrap();
    for name in ["table_5_2", "table_4_4", "table_5_3", "table_5_4"] {
        let r = robot(&tables[name]);
        let group: Vec<usize> = (0..r.cables()).collect();
        let t = Instant::now();
        let rep = solve_group(&r, &group, &SolveOptions::default()).unwrap();
        let real = rep.solutions.iter().filter(|s| s.is_real).count();
        let worst = rep
            .solutions
            .iter()
            .chain(&rep.zero_tension)
            .map(|s| s.residual)
            .fold(0.0, f64::max);
        let real_certified = rep.solutions.iter().filter(|s| s.real_certified).count();
        println!(
            "{name}: m = {}, found {}/{} (+{}/{} zero-tension), real {real} ({real_certified} proven), rounds {}, paths {}, general {}, worst residual {worst:.1e}, {:.1} ms; {}",
            group.len(), rep.found, rep.expected, rep.found_zero_tension, rep.expected_zero_tension, rep.rounds, rep.paths_tracked, rep.used_general,
            t.elapsed().as_secs_f64() * 1e3, rep.verdict
        );
        for s in rep.solutions.iter().chain(&rep.zero_tension).filter(|s| !s.certified) {
            println!("  not certified: {}", s.not_certified.as_deref().unwrap_or("?"));
        }
    }
}
