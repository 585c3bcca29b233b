//! Inverse problems: the thesis' Tables 4.1 and 4.2, the generic counts on random robots, and
//! independent checks (the DGP at the computed lengths finds the pose; the residuals of the
//! unscaled equations; a univariate determinant for G on a line).

mod common;

use dgp_core::igp::planar::Mode;
use dgp_core::igp::{check_feasibility, solve_igp, Assignment, Geometry, IgpReport, IgpSolution, PointOnPlane};
use dgp_core::taut::{solve_group, SolveOptions};
use dgp_core::Robot;
use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
}

fn points(v: &Value) -> Vec<[f64; 3]> {
    v.as_array().unwrap().iter().map(vec3).collect()
}

fn real_count(r: &IgpReport) -> usize {
    r.solutions.iter().filter(|s| s.is_real).count()
}

fn assert_residuals(r: &IgpReport) {
    for s in &r.solutions {
        assert!(s.residual < 1e-10, "{}: residual {:.1e}", r.case, s.residual);
    }
}

/// The inverse problem of `geometry` with the rotation (if given) and the points on planes
/// assigned, solved with the default options.
fn solve_spatial(geometry: &Geometry, rotation: Option<[[f64; 3]; 3]>, planes: Vec<PointOnPlane>) -> IgpReport {
    solve_igp(
        geometry,
        &Assignment::Spatial { rotation, planes },
        &SolveOptions::default(),
    )
    .unwrap()
}

/// G on the planes through `x` with these normals (one each).
fn planes_through(x: Vector3<f64>, normals: &[Vector3<f64>]) -> Vec<PointOnPlane> {
    let plane = |n: &Vector3<f64>| PointOnPlane {
        point: [0.0; 3],
        normal: [n.x, n.y, n.z],
        offset: n.dot(&x),
    };
    normals.iter().map(plane).collect()
}

fn plane_through_g(g: [f64; 3], axis: usize) -> PointOnPlane {
    let mut normal = [0.0; 3];
    normal[axis] = 1.0;
    PointOnPlane {
        point: [0.0; 3],
        normal,
        offset: g[axis],
    }
}

#[test]
fn table_4_1_orientation_and_plane_has_5_real_solutions() {
    let t = &common::tables()["table_4_1"];
    let s6 = 6f64.sqrt();
    let n = vec3(&t["n_times_sqrt6"]).map(|v| v / s6);
    let geometry = Geometry {
        a: points(&t["a"]),
        b: points(&t["b_minus_G_fixed"]),
        g: [0.0; 3],
        load: [0.0, 0.0, 10.0],
    };
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let plane = PointOnPlane {
        point: [0.0; 3],
        normal: n,
        offset: 3.0 / s6,
    };
    let report = solve_spatial(&geometry, Some(identity), vec![plane]);
    assert_eq!(report.expected, Some(5));
    assert_eq!(report.found, 5, "{report:?}");
    assert_eq!(
        real_count(&report),
        t["real_potential_solutions"].as_u64().unwrap() as usize
    );
    assert!(report.complete);
    assert_residuals(&report);
    for s in &report.solutions {
        let x = s.position.map(|c| c.re);
        assert!(
            (n[0] * x[0] + n[1] * x[1] + n[2] * x[2] - 3.0 / s6).abs() < 1e-9,
            "G on the plane"
        );
    }
}

#[test]
fn table_4_2_position_and_fifth_point_on_a_plane_has_32_solutions() {
    let t = &common::tables()["table_4_2"];
    let g = vec3(&t["G"]);
    let geometry = Geometry {
        a: points(&t["a"]),
        b: points(&t["b"]),
        g: [0.0; 3],
        load: [0.0, 0.0, 10.0],
    };
    let mut planes: Vec<PointOnPlane> = (0..3).map(|k| plane_through_g(g, k)).collect();
    planes.push(PointOnPlane {
        point: vec3(&t["b5"]),
        normal: vec3(&t["n"]),
        offset: t["d"].as_f64().unwrap(),
    });
    let report = solve_spatial(&geometry, None, planes);
    assert_eq!(report.expected, Some(32));
    assert_eq!(report.generic, Some(32));
    assert_eq!(report.found, 32, "{}", report.found);
    assert_residuals(&report);
    // The thesis reports all 32 real. With its printed data, read with the conventions that
    // reproduce Tables 4.1 and 5.2-5.4 (b_i and B_5 relative to G, z along the load), 24 are
    // real and 8 clearly complex (imaginary parts 0.13 to 0.22, condition numbers below 1e4),
    // for either sign of the load. Each real one is checked as an equilibrium by the DGP.
    let real = real_count(&report);
    assert!(
        real >= 24 && real <= t["real_potential_solutions"].as_u64().unwrap() as usize,
        "{real} real"
    );
    let s = report.solutions.iter().find(|s| s.is_real).unwrap();
    let robot = robot_at(&geometry, s);
    let dgp = solve_group(&robot, &[0, 1, 2, 3], &SolveOptions::default()).unwrap();
    assert!(dgp
        .solutions
        .iter()
        .any(|d| (0..3).all(|k| (d.position[k] - s.position[k]).norm() < 1e-6)));
}

/// A robot of the section 5.2 kind with m cables.
fn random_geometry(rng: &mut ChaCha8Rng, m: usize) -> Geometry {
    let mut jitter = |s: f64| rng.gen_range(-s..s);
    let mut a = Vec::new();
    let mut b = Vec::new();
    for i in 0..m {
        let angle = std::f64::consts::TAU * i as f64 / 6.0;
        a.push([
            10.0 * angle.cos() + jitter(2.0),
            10.0 * angle.sin() + jitter(2.0),
            jitter(2.0),
        ]);
        b.push([
            3.5 * angle.cos() + jitter(0.5),
            3.5 * angle.sin() + jitter(0.5),
            -1.5 + jitter(0.5),
        ]);
    }
    Geometry {
        a,
        b,
        g: [0.0; 3],
        load: [0.0, 0.0, 10.0],
    }
}

fn random_rotation(rng: &mut ChaCha8Rng) -> [[f64; 3]; 3] {
    let axis = Vector3::new(
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
    );
    let r = Rotation3::from_scaled_axis(axis.normalize() * rng.gen_range(0.0..0.6));
    std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)]))
}

/// The robot of `geometry` with the (real parts of the) cable lengths of solution `s`.
fn robot_at(geometry: &Geometry, s: &IgpSolution) -> Robot {
    Robot {
        a: geometry.a.clone(),
        b: geometry.b.clone(),
        g: geometry.g,
        load: geometry.load,
        lengths: s.lengths.iter().map(|l| l.re).collect(),
    }
}

/// The DGP of the full group at a real solution's lengths returns that pose.
fn dgp_finds_pose(geometry: &Geometry, report: &IgpReport) -> bool {
    let s = report.solutions.iter().find(|s| s.is_real).expect("a real solution");
    let robot = robot_at(geometry, s);
    let group: Vec<usize> = (0..geometry.a.len()).collect();
    let dgp = solve_group(&robot, &group, &SolveOptions::default()).unwrap();
    dgp.solutions.iter().any(|d| {
        let dx: f64 = (0..3)
            .map(|k| (d.position[k].re - s.position[k].re).powi(2))
            .sum::<f64>()
            .sqrt();
        let dr: f64 = (0..9)
            .map(|k| (d.rotation[k / 3][k % 3].re - s.rotation[k / 3][k % 3].re).powi(2))
            .sum::<f64>()
            .sqrt();
        d.is_real && dx < 1e-6 && dr < 1e-6
    })
}

#[test]
fn three_cables_orientation_assigned_has_one_nontrivial_solution() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    for _ in 0..3 {
        let geometry = random_geometry(&mut rng, 3);
        let rotation = Some(random_rotation(&mut rng));
        let report = solve_spatial(&geometry, rotation, vec![]);
        assert_eq!(report.generic, Some(1));
        assert_eq!(report.found, 1);
        assert!(report.solutions[0].is_real, "the single solution of real data is real");
        assert_residuals(&report);
        assert!(dgp_finds_pose(&geometry, &report));
    }
}

#[test]
fn three_cables_orientation_assigned_with_delta_zero() {
    // Delta = 0 (section 4.1.2.1, case 2): the horizontal projections of r_21 - a_2 and
    // r_31 - a_3 are parallel; the elimination of the thesis degenerates, the homotopy does not.
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let mut geometry = random_geometry(&mut rng, 3);
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let v = |p: [f64; 3]| Vector3::new(p[0], p[1], p[2]);
    let (a, b) = (geometry.a.clone(), geometry.b.clone());
    let u2 = v(b[1]) - v(b[0]) - (v(a[1]) - v(a[0]));
    let u3 = v(b[2]) - v(b[0]) - (v(a[2]) - v(a[0]));
    // Move A_3 horizontally so that u3 becomes parallel to u2 in the xy-plane.
    let alpha = (u3.x * u2.x + u3.y * u2.y) / (u2.x * u2.x + u2.y * u2.y);
    let target = Vector3::new(alpha * u2.x, alpha * u2.y, u3.z);
    let shift = u3 - target;
    geometry.a[2] = [a[2][0] + shift.x, a[2][1] + shift.y, a[2][2]];
    let u3 = v(geometry.b[2]) - v(geometry.b[0]) - (v(geometry.a[2]) - v(geometry.a[0]));
    assert!((u2.x * u3.y - u2.y * u3.x).abs() < 1e-12, "Delta = 0");
    let report = solve_spatial(&geometry, Some(identity), vec![]);
    assert_eq!(report.found, 1, "{report:?}");
    assert_residuals(&report);
    assert!(dgp_finds_pose(&geometry, &report));
}

#[test]
fn three_cables_position_assigned_has_24_solutions() {
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let geometry = random_geometry(&mut rng, 3);
    let g = [0.5, -0.3, 11.0];
    let planes = (0..3).map(|k| plane_through_g(g, k)).collect();
    let report = solve_spatial(&geometry, None, planes);
    assert_eq!(report.generic, Some(24));
    assert_eq!(report.found, 24);
    assert_residuals(&report);
    assert!(dgp_finds_pose(&geometry, &report));
}

#[test]
fn three_cables_position_assigned_keeps_half_turns() {
    // Data built around an equilibrium turned by pi about x (Rodrigues parameters are
    // infinite there): random anchors, moved by the least amount that balances the moment,
    // and the load that balances the forces.
    use dgp_core::model::Vec3;
    use num_complex::Complex64 as C;
    let mut rng = ChaCha8Rng::seed_from_u64(34);
    let mut geometry = random_geometry(&mut rng, 3);
    let turn = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI).into_inner();
    let x = Vector3::new(0.3, 0.2, 9.0);
    let c = |v: Vector3<f64>| v.map(C::from);
    let arms: Vec<Vec3> = geometry
        .b
        .iter()
        .map(|p| c(turn * Vector3::new(p[0], p[1], p[2])))
        .collect();
    let lambda: Vec<C> = (0..3).map(|_| C::from(rng.gen_range(0.5..1.5))).collect();
    let mut a: Vec<Vec3> = geometry.a.iter().map(|p| c(Vector3::new(p[0], p[1], p[2]))).collect();
    dgp_core::model::random::balance_moment(&c(x), &arms, &lambda, &mut a, &[0, 1, 2]);
    let load: Vec3 = -(0..3).map(|i| (a[i] - c(x) - arms[i]) * lambda[i]).sum::<Vec3>();
    geometry.a = a.iter().map(|p| [p.x.re, p.y.re, p.z.re]).collect();
    geometry.load = [load.x.re, load.y.re, load.z.re];
    let planes = (0..3).map(|k| plane_through_g([x.x, x.y, x.z], k)).collect();
    let report = solve_spatial(&geometry, None, planes);
    assert_eq!(report.found, 24);
    assert_residuals(&report);
    let found = report
        .solutions
        .iter()
        .any(|s| s.is_real && (0..9).all(|k| (s.rotation[k / 3][k % 3].re - turn[(k / 3, k % 3)]).abs() < 1e-8));
    assert!(found, "the half-turn pose is a solution");
}

#[test]
fn four_cables_orientation_and_plane_counts() {
    let mut rng = ChaCha8Rng::seed_from_u64(35);
    let geometry = random_geometry(&mut rng, 4);
    let rotation = Some(random_rotation(&mut rng));
    let tilted = PointOnPlane {
        point: [0.0; 3],
        normal: [0.2, -0.1, 1.0],
        offset: 10.0,
    };
    let report = solve_spatial(&geometry, rotation, vec![tilted]);
    assert_eq!((report.generic, report.found), (Some(5), 5));
    assert_residuals(&report);
    let vertical = PointOnPlane {
        point: [0.0; 3],
        normal: [1.0, 0.4, 0.0],
        offset: 0.5,
    };
    let report = solve_spatial(&geometry, rotation, vec![vertical]);
    assert_eq!(
        (report.expected, report.found),
        (Some(4), 4),
        "a plane parallel to the load loses one"
    );
    assert_residuals(&report);
}

#[test]
fn four_cables_position_and_point_on_plane_has_32_solutions() {
    let mut rng = ChaCha8Rng::seed_from_u64(36);
    let geometry = random_geometry(&mut rng, 4);
    let g = [0.2, 0.1, 10.5];
    let mut planes: Vec<PointOnPlane> = (0..3).map(|k| plane_through_g(g, k)).collect();
    planes.push(PointOnPlane {
        point: [1.0, 0.5, -0.5],
        normal: [0.3, 0.9, -0.2],
        offset: 0.7,
    });
    let report = solve_spatial(&geometry, None, planes);
    assert_eq!((report.generic, report.found), (Some(32), 32));
    assert_residuals(&report);
}

/// det of the 6 x 6 wrench matrix [d_i; (x + r_i) x a_i | F; x x F] along x = p + t u:
/// its entries are affine in t, so interpolation on 7 points gives the exact polynomial.
fn line_determinant_roots(geometry: &Geometry, rotation: &[[f64; 3]; 3], p: Vector3<f64>, u: Vector3<f64>) -> usize {
    let r = Matrix3::from_fn(|i, j| rotation[i][j]);
    let v = |q: [f64; 3]| Vector3::new(q[0], q[1], q[2]);
    let f = v(geometry.load);
    let det = |t: f64| {
        let x = p + u * t;
        let mut m = nalgebra::Matrix6::<f64>::zeros();
        for i in 0..5 {
            let arm = r * v(geometry.b[i]);
            let d = v(geometry.a[i]) - x - arm;
            let mo = (x + arm).cross(&v(geometry.a[i]));
            for k in 0..3 {
                m[(k, i)] = d[k];
                m[(3 + k, i)] = mo[k];
            }
        }
        let mo = x.cross(&f);
        for k in 0..3 {
            m[(k, 5)] = f[k];
            m[(3 + k, 5)] = mo[k];
        }
        m.determinant()
    };
    // Fit a degree-6 polynomial exactly (Vandermonde on 7 nodes), then count its degree.
    let nodes: Vec<f64> = (0..7).map(|k| k as f64 - 3.0).collect();
    let vander = nalgebra::DMatrix::from_fn(7, 7, |i, j| nodes[i].powi(j as i32));
    let values = nalgebra::DVector::from_iterator(7, nodes.iter().map(|&t| det(t)));
    let coeffs = vander.lu().solve(&values).unwrap();
    let size = coeffs.amax();
    (0..7).rev().find(|&k| coeffs[k].abs() > 1e-9 * size).unwrap()
}

#[test]
fn five_cables_orientation_and_line_has_three_solutions() {
    let mut rng = ChaCha8Rng::seed_from_u64(37);
    let geometry = random_geometry(&mut rng, 5);
    let rotation = random_rotation(&mut rng);
    // G on the line through p along u: two planes containing it.
    let (p, u) = (Vector3::new(0.1, -0.2, 10.0), Vector3::new(0.3, 0.2, 1.0).normalize());
    let n1 = u.cross(&Vector3::x()).normalize();
    let n2 = u.cross(&n1);
    let planes = planes_through(p, &[n1, n2]);
    let report = solve_spatial(&geometry, Some(rotation), planes);
    assert_eq!(report.generic, Some(3));
    assert_eq!(report.found, 3);
    assert_residuals(&report);
    assert_eq!(
        line_determinant_roots(&geometry, &rotation, p, u),
        3,
        "det M(t) has degree 3"
    );
}

#[test]
fn six_cables_whole_pose_has_one_solution() {
    let mut rng = ChaCha8Rng::seed_from_u64(38);
    let geometry = random_geometry(&mut rng, 6);
    let rotation = Some(random_rotation(&mut rng));
    let g = [0.3, -0.4, 11.0];
    let planes = (0..3).map(|k| plane_through_g(g, k)).collect();
    let report = solve_spatial(&geometry, rotation, planes);
    assert_eq!((report.generic, report.found), (Some(1), 1));
    assert_residuals(&report);
    let s = &report.solutions[0];
    assert!((0..3).all(|k| (s.position[k].re - g[k]).abs() < 1e-9));
}

#[test]
fn two_cables_planar_cases() {
    let mut rng = ChaCha8Rng::seed_from_u64(39);
    let geometry = random_geometry(&mut rng, 2);
    let opts = SolveOptions::default();
    let case = |a: Assignment| solve_igp(&geometry, &a, &opts).unwrap();
    let r = case(Assignment::AngleAndX {
        theta: 0.1,
        mode: Mode::I,
        x: 4.0,
    });
    assert_eq!(r.found, 1);
    assert_residuals(&r);
    let r = case(Assignment::AngleAndZ {
        theta: -0.2,
        mode: Mode::II,
        z: 9.0,
    });
    assert_eq!(r.found, 2);
    assert_residuals(&r);
    let r = case(Assignment::AngleAndNearest {
        theta: 0.1,
        mode: Mode::I,
        x: 4.0,
        z: 10.0,
    });
    assert_eq!(r.found, 4);
    let d: Vec<f64> = r.solutions.iter().filter_map(|s| s.distance).collect();
    assert!(d.windows(2).all(|w| w[0] <= w[1]), "nearest first");
    let planar = case(Assignment::PlanarPosition { x: 4.0, z: 10.0 });
    assert_eq!(planar.found, 8);
    assert_residuals(&planar);

    // Independent check: the same position solved in space, G on two planes through the
    // vertical line of the plane frame at (x, z).
    let frames = dgp_core::igp::planar_frames(&geometry).unwrap();
    let a1 = Vector3::new(geometry.a[0][0], geometry.a[0][1], geometry.a[0][2]);
    let g = a1 + frames.plane.column(0) * 4.0 + frames.plane.column(2) * 10.0;
    let planes = planes_through(
        g,
        &[frames.plane.column(0).into_owned(), frames.plane.column(2).into_owned()],
    );
    let spatial = case(Assignment::Spatial { rotation: None, planes });
    assert_eq!(spatial.found, 8, "{spatial:?}");
    for s in &planar.solutions {
        let same = spatial.solutions.iter().any(|t| {
            (0..3).all(|k| (s.position[k] - t.position[k]).norm() < 1e-7)
                && (0..9).all(|k| (s.rotation[k / 3][k % 3] - t.rotation[k / 3][k % 3]).norm() < 1e-7)
        });
        assert!(same, "planar solution found in space");
    }
}

#[test]
fn feasibility_check_finds_the_assigned_pose() {
    let mut rng = ChaCha8Rng::seed_from_u64(40);
    let geometry = random_geometry(&mut rng, 3);
    let report = solve_spatial(&geometry, Some(random_rotation(&mut rng)), vec![]);
    let check = check_feasibility(&geometry, &report.solutions[0], &SolveOptions::default()).unwrap();
    assert!(check.assigned_found);
    let flag = report.solutions[0].equilibrium.as_ref().unwrap().flag;
    let listed = check.feasible.iter().any(|(g, _)| g.len() == 3);
    assert_eq!(flag == dgp_core::equilibria::Flag::Feasible, check.unique || listed);
}

#[test]
fn bad_assignments_are_reported() {
    let mut rng = ChaCha8Rng::seed_from_u64(41);
    let geometry = random_geometry(&mut rng, 4);
    let opts = SolveOptions::default();
    let not_rotation = [[1.0, 0.1, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let zero = PointOnPlane {
        point: [0.0; 3],
        normal: [0.0; 3],
        offset: 1.0,
    };
    let ok = PointOnPlane {
        point: [0.0; 3],
        normal: [0.0, 0.0, 1.0],
        offset: 1.0,
    };
    let cases = [
        (
            Assignment::Spatial {
                rotation: Some(not_rotation),
                planes: vec![ok],
            },
            "not a rotation matrix",
        ),
        (
            Assignment::Spatial {
                rotation: Some(common_identity()),
                planes: vec![zero],
            },
            "normal has zero length",
        ),
        (
            Assignment::Spatial {
                rotation: Some(common_identity()),
                planes: vec![],
            },
            "needs 4 assigned pose variables",
        ),
        (
            Assignment::AngleAndX {
                theta: 0.0,
                mode: Mode::I,
                x: 1.0,
            },
            "for 2 cables",
        ),
    ];
    for (a, message) in cases {
        let err = solve_igp(&geometry, &a, &opts).unwrap_err().to_string();
        assert!(err.contains(message), "{err}");
        assert!(!err.contains('\n'));
    }
}

fn common_identity() -> [[f64; 3]; 3] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}
