//! Thesis reference data (tests/data/thesis-tables.json at the repository root).
#![allow(dead_code)]

use dgp_core::taut::TautSolution;
use dgp_core::Robot;
use serde_json::Value;

pub fn tables() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/thesis-tables.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("reference data")).expect("valid JSON")
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("a 3-vector");
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
}

pub fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The robot of a table; its b_i are relative to G, so G is the platform origin.
pub fn robot(table: &Value) -> Robot {
    Robot {
        a: table["a"].as_array().unwrap().iter().map(vec3).collect(),
        b: table["b"].as_array().unwrap().iter().map(vec3).collect(),
        g: [0.0; 3],
        load: vec3(&table["load"]),
        lengths: floats(&table["rho"]),
    }
}

pub fn rodrigues(s: &TautSolution) -> [f64; 3] {
    let q0 = s.quaternion[0].re;
    [
        s.quaternion[1].re / q0,
        s.quaternion[2].re / q0,
        s.quaternion[3].re / q0,
    ]
}

/// Whether a real solution matches a printed configuration within the printed rounding
/// (4 decimals for poses, 2 for tensions). Orientations are compared as unit quaternions:
/// printed Rodrigues parameters in the thousands (rotations close to pi) carry a relative
/// error of the order of the input data's rounding, while the rotation itself is accurate.
/// `tensions` lists the printed tensions of the solution's own cables.
pub fn matches(s: &TautSolution, listed: &Value, tensions: &[f64]) -> bool {
    let g = vec3(&listed["G"]);
    let e = vec3(&listed["rodrigues"]);
    let close = |x: f64, y: f64, abs: f64| (x - y).abs() <= abs + 1e-4 * y.abs();
    s.is_real
        && (0..3).all(|k| close(s.position[k].re, g[k], 6e-4))
        && quaternion_distance(s, e) < 5e-4
        && s.tensions.iter().zip(tensions).all(|(x, y)| close(x.re, *y, 6e-3))
}

/// Distance between the solution's orientation and the one of printed Rodrigues parameters
/// (e0 = 1), as unit quaternions identified up to sign.
pub fn quaternion_distance(s: &TautSolution, e: [f64; 3]) -> f64 {
    let n = (1.0 + e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let listed = [1.0 / n, e[0] / n, e[1] / n, e[2] / n];
    let (mut plus, mut minus) = (0.0, 0.0);
    for k in 0..4 {
        plus += (s.quaternion[k].re - listed[k]).powi(2);
        minus += (s.quaternion[k].re + listed[k]).powi(2);
    }
    plus.min(minus).sqrt()
}
