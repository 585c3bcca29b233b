//! Time of the spatial inverse problems: the generic solution set of each family (monodromy,
//! once per process) and the solve of random robots from it (parameter homotopy).
//! Each robot is solved certified and without certificates, alternating, with the ratio.
//! Run: RAYON_NUM_THREADS=1 cargo run --release -p dgp-core --example igp_speed [-- ROBOTS]

use dgp_core::igp::{solve_igp, Assignment, Geometry, PointOnPlane};
use dgp_core::taut::SolveOptions;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

fn point(rng: &mut ChaCha8Rng, scale: f64) -> [f64; 3] {
    std::array::from_fn(|_| rng.gen_range(-1.0..1.0) * scale)
}

fn plane(rng: &mut ChaCha8Rng, at: [f64; 3], on: [f64; 3]) -> PointOnPlane {
    let normal = point(rng, 1.0);
    PointOnPlane {
        point: on,
        normal,
        offset: normal.iter().zip(at).map(|(n, p)| n * p).sum(),
    }
}

/// A robot of m cables hanging below its base anchors, and the assignment of a case.
fn case(name: &str, rng: &mut ChaCha8Rng) -> (Geometry, Assignment) {
    let m = match name {
        "3 cables, G" => 3,
        "4 cables, orientation and G on a plane" | "4 cables, G and a point on a plane" => 4,
        _ => 5,
    };
    let a = (0..m)
        .map(|i| {
            let angle = i as f64 * std::f64::consts::TAU / m as f64 + rng.gen_range(-0.3..0.3);
            [10.0 * angle.cos(), 10.0 * angle.sin(), rng.gen_range(-1.0..1.0)]
        })
        .collect();
    let b = (0..m).map(|_| point(rng, 2.0)).collect();
    let geometry = Geometry {
        a,
        b,
        g: [0.0; 3],
        load: [0.0, 0.0, -10.0],
    };
    let g = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0), -8.0];
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let through_g = |axis: usize| {
        let mut normal = [0.0; 3];
        normal[axis] = 1.0;
        PointOnPlane {
            point: [0.0; 3],
            normal,
            offset: g[axis],
        }
    };
    let assignment = match name {
        "3 cables, G" => Assignment::Spatial {
            rotation: None,
            planes: (0..3).map(through_g).collect(),
        },
        "4 cables, orientation and G on a plane" => Assignment::Spatial {
            rotation: Some(identity),
            planes: vec![plane(rng, g, [0.0; 3])],
        },
        "4 cables, G and a point on a plane" => {
            let mut planes: Vec<PointOnPlane> = (0..3).map(through_g).collect();
            let p = point(rng, 1.0);
            planes.push(plane(rng, [g[0] + p[0], g[1] + p[1], g[2] + p[2]], p));
            Assignment::Spatial { rotation: None, planes }
        }
        // a line in a generic direction (along the load, the count drops)
        _ => Assignment::Spatial {
            rotation: Some(identity),
            planes: vec![plane(rng, g, [0.0; 3]), plane(rng, g, [0.0; 3])],
        },
    };
    (geometry, assignment)
}

fn main() {
    let robots: usize = std::env::args().nth(1).and_then(|n| n.parse().ok()).unwrap_or(20);
    let opts = SolveOptions::default();
    let uncertified = SolveOptions {
        certify: false,
        ..SolveOptions::default()
    };
    let cases = [
        "3 cables, G",
        "4 cables, orientation and G on a plane",
        "4 cables, G and a point on a plane",
        "5 cables, orientation and G on a line",
    ];
    let (mut total_first, mut total_rest, mut total_plain) = (0.0, 0.0, 0.0);
    for name in cases {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (mut first, mut rest, mut plain, mut complete, mut proven, mut paths) = (0.0, 0.0, 0.0, 0, 0, 0);
        for k in 0..=robots {
            let (geometry, assignment) = case(name, &mut rng);
            let clock = Instant::now();
            let report = solve_igp(&geometry, &assignment, &opts).expect("a valid problem");
            let seconds = clock.elapsed().as_secs_f64();
            if k == 0 {
                first = seconds
            } else {
                rest += seconds;
                paths += report.paths_tracked;
                // the same robot without certificates, alternating with the certified solve
                let clock = Instant::now();
                solve_igp(&geometry, &assignment, &uncertified).expect("a valid problem");
                plain += clock.elapsed().as_secs_f64();
            }
            complete += report.complete as usize;
            proven += report.proven_complete as usize;
        }
        println!(
            "{name}: generic set and first robot {first:.3} s; {robots} more robots {rest:.3} s certified, \
             {plain:.3} s without certificates (ratio {:.2}; {paths} paths); complete {complete}/{}, proven {proven}",
            rest / plain,
            robots + 1
        );
        total_first += first;
        total_rest += rest;
        total_plain += plain;
    }
    println!(
        "total: first robots {total_first:.3} s, others {total_rest:.3} s certified, {total_plain:.3} s without (ratio {:.2})",
        total_rest / total_plain
    );
}
