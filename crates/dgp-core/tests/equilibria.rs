//! Every equilibrium over all groups of taut cables, classified (thesis section 5.1), against
//! Tables 5.2-5.4; and the reduced-Hessian stability test against finite differences of the
//! potential energy on the constraint manifold.

mod common;
use common::{floats, robot, tables};
use dgp_core::equilibria::stability::TautEquilibrium;
use dgp_core::equilibria::{group_name, groups, solve_equilibria, Equilibrium, Flag};
use dgp_core::taut::SolveOptions;
use dgp_core::Robot;
use nalgebra::{DVector, Matrix3, Rotation3, Vector3};
use serde_json::Value;

fn listed_matches(e: &Equilibrium, conf: &Value) -> bool {
    let g = floats(&conf["G"]);
    let rod = floats(&conf["rodrigues"]);
    let tension = floats(&conf["tension"]);
    let close = |x: f64, y: f64, abs: f64| (x - y).abs() <= abs + 1e-4 * y.abs();
    let Some(q) = e.quaternion else { return false };
    let n = (1.0 + rod.iter().map(|v| v * v).sum::<f64>()).sqrt();
    let listed = [1.0 / n, rod[0] / n, rod[1] / n, rod[2] / n];
    let dq = |sign: f64| (0..4).map(|k| (q[k] - sign * listed[k]).powi(2)).sum::<f64>().sqrt();
    (0..3).all(|k| close(e.position[k], g[k], 6e-4))
        && dq(1.0).min(dq(-1.0)) < 5e-4
        && e.tensions.iter().zip(&tension).all(|(x, y)| close(*x, *y, 6e-3))
}

/// The admissible, nonnegative-tension configurations over all groups must be exactly the
/// listed ones, and the stable ones exactly `stable`. Every group must be complete except
/// those in `known_short` (which must then say so).
fn check_table(name: &str, stable: &[i64], known_short: &[&str]) {
    let t = tables();
    let table = &t[name];
    let r = robot(table);
    let results = solve_equilibria(&r, None, &SolveOptions::default()).unwrap();
    assert_eq!(results.len(), (1 << r.cables()) - 1);
    let found: Vec<(&Equilibrium, String)> = results
        .iter()
        .flat_map(|g| {
            g.real
                .iter()
                .filter(|e| e.flag >= Flag::NonnegativeTensions)
                .map(move |e| (e, group_name(&g.group)))
        })
        .collect();
    let incomplete: Vec<String> = results
        .iter()
        .filter(|g| !g.complete())
        .map(|g| {
            format!(
                "{} ({} of {})",
                group_name(&g.group),
                g.taut.as_ref().unwrap().found,
                g.taut.as_ref().unwrap().expected
            )
        })
        .collect();
    for g in &incomplete {
        println!("{name}: incomplete group {g}");
    }
    assert!(
        incomplete
            .iter()
            .all(|g| known_short.iter().any(|k| g.starts_with(&format!("{k} ")))),
        "{name}: incomplete groups {incomplete:?}"
    );
    let listed = table["solutions"].as_array().unwrap();
    for conf in listed {
        let hits: Vec<_> = found.iter().filter(|(e, _)| listed_matches(e, conf)).collect();
        assert_eq!(
            hits.len(),
            1,
            "{name} conf. {}: matched {} times",
            conf["conf"],
            hits.len()
        );
        let is_stable = hits[0].0.flag == Flag::Feasible;
        assert_eq!(
            is_stable,
            stable.contains(&conf["conf"].as_i64().unwrap()),
            "{name} conf. {} stability",
            conf["conf"]
        );
    }
    let extra: Vec<_> = found
        .iter()
        .filter(|(e, _)| !listed.iter().any(|c| listed_matches(e, c)))
        .collect();
    for (e, g) in &extra {
        println!("{name}: unlisted admissible nonnegative-tension configuration in group {g}: G = {:?}, tensions {:?}, residual {:.1e}", e.position, e.tensions, e.residual);
        assert!(e.residual < 1e-10);
    }
    assert!(
        extra.is_empty(),
        "{name}: {} configurations not in the table",
        extra.len()
    );
}

#[test]
fn table_5_2_six_configurations_only_the_first_stable() {
    check_table("table_5_2", &[1], &[]);
}

#[test]
fn table_5_3_six_configurations_4_and_6_stable() {
    check_table("table_5_3", &[4, 6], &[]);
}

/// Every group complete, 3-134 included: its pair of huge complex solutions (|G| ~ 1e4 times
/// the robot's size) needs the corrector's extended-precision residuals.
#[test]
fn table_5_4_thirteen_configurations_7_10_12_13_stable() {
    check_table("table_5_4", &[7, 10, 12, 13], &[]);
}

#[test]
fn groups_follow_the_thesis_counts() {
    for (n, count) in [(1, 1), (2, 3), (3, 7), (4, 15), (5, 31), (6, 63)] {
        assert_eq!(groups(n, None).unwrap().len(), count);
    }
    assert_eq!(groups(5, Some(&[2, 3])).unwrap().len(), 20);
    assert!(groups(4, Some(&[5])).is_err());
    assert_eq!(group_name(&[1, 3, 4]), "3-245");
}

/// Potential energy -F.x along curves on the manifold of the taut-cable constraints.
struct Manifold<'a> {
    robot: &'a Robot,
    group: Vec<usize>,
}

impl Manifold<'_> {
    fn constraints(&self, x: &Vector3<f64>, rot: &Matrix3<f64>) -> DVector<f64> {
        let g = Vector3::from(self.robot.g);
        DVector::from_iterator(
            self.group.len(),
            self.group.iter().map(|&i| {
                let b = x + rot * (Vector3::from(self.robot.b[i]) - g);
                (Vector3::from(self.robot.a[i]) - b).norm_squared() - self.robot.lengths[i].powi(2)
            }),
        )
    }

    /// Move by (u, phi) then return to the manifold by minimal-norm Gauss-Newton steps;
    /// the potential energy there.
    fn energy_after(&self, x: Vector3<f64>, rot: Matrix3<f64>, step: &[f64; 6]) -> f64 {
        let mut x = x + Vector3::new(step[0], step[1], step[2]);
        let mut rot = Rotation3::new(Vector3::new(step[3], step[4], step[5])).into_inner() * rot;
        for _ in 0..20 {
            let c = self.constraints(&x, &rot);
            if c.norm() < 1e-15 {
                break;
            }
            // Jacobian of the constraints in (u, phi): -2 [d^T, (r x d)^T].
            let g = Vector3::from(self.robot.g);
            let mut j = nalgebra::DMatrix::zeros(self.group.len(), 6);
            for (row, &i) in self.group.iter().enumerate() {
                let r = rot * (Vector3::from(self.robot.b[i]) - g);
                let d = Vector3::from(self.robot.a[i]) - x - r;
                let rd = r.cross(&d);
                for k in 0..3 {
                    j[(row, k)] = -2.0 * d[k];
                    j[(row, 3 + k)] = -2.0 * rd[k];
                }
            }
            let jjt = &j * j.transpose();
            let y = jjt.lu().solve(&c).unwrap();
            let dv = -(j.transpose() * y);
            x += Vector3::new(dv[0], dv[1], dv[2]);
            rot = Rotation3::new(Vector3::new(dv[3], dv[4], dv[5])).into_inner() * rot;
        }
        -Vector3::from(self.robot.load).dot(&x)
    }
}

#[test]
fn reduced_hessian_matches_finite_differences_of_the_energy() {
    let t = tables();
    let mut checked = 0;
    for name in ["table_5_2", "table_5_3", "table_5_4"] {
        let r = robot(&t[name]);
        for result in solve_equilibria(&r, None, &SolveOptions::default()).unwrap() {
            if result.group.len() < 2 || result.group.len() > 5 {
                continue;
            }
            for e in result.real.iter().filter(|e| e.flag >= Flag::NonnegativeTensions) {
                let x = Vector3::from(e.position);
                let rot = Matrix3::from_fn(|i, j| e.rotation.unwrap()[i][j]);
                let g = Vector3::from(r.g);
                let a: Vec<_> = result.group.iter().map(|&i| Vector3::from(r.a[i])).collect();
                let b: Vec<_> = result.group.iter().map(|&i| Vector3::from(r.b[i]) - g).collect();
                let lambda: Vec<_> = result.group.iter().map(|&i| e.tensions[i] / r.lengths[i]).collect();
                let eq = TautEquilibrium {
                    x,
                    rotation: rot,
                    a: &a,
                    b: &b,
                    lambda: &lambda,
                    arm: Vector3::zeros(),
                    load: Vector3::zeros(),
                };
                let n = eq.tangent_basis();
                let h = eq.hessian();
                let manifold = Manifold {
                    robot: &r,
                    group: result.group.clone(),
                };
                let e0 = manifold.energy_after(x, rot, &[0.0; 6]);
                let eps = 1e-4;
                for k in 0..n.ncols() {
                    let dir: Vec<f64> = (0..6).map(|i| n[(i, k)]).collect();
                    let at = |s: f64| {
                        let step: [f64; 6] = std::array::from_fn(|i| s * dir[i]);
                        manifold.energy_after(x, rot, &step)
                    };
                    let fd = (at(eps) + at(-eps) - 2.0 * e0) / (eps * eps);
                    let v = nalgebra::Vector6::from_column_slice(&dir);
                    let analytic = (v.transpose() * h * v)[0];
                    let scale = h.norm();
                    assert!(
                        (fd - analytic).abs() < 1e-4 * scale,
                        "{name} group {:?}: FD {fd} vs reduced Hessian {analytic}",
                        result.group
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 20);
}

/// About a reference point P other than G the second variation gains the load's block, and
/// must be the one about G in the coordinates (u_P, phi): u_G = u_P + phi x R g, so
/// H_P = T^T H_G T with T = [[I, -skew(R g)], [0, I]] (the second-order part of the change
/// of coordinates multiplies the force balance, zero at an equilibrium).
#[test]
fn the_second_variation_about_a_platform_point_is_the_one_about_g_in_its_coordinates() {
    let t = tables();
    let mut checked = 0;
    for name in ["table_5_3", "table_5_4"] {
        let r = robot(&t[name]);
        for result in solve_equilibria(&r, Some(&[2, 3, 4]), &SolveOptions::default()).unwrap() {
            for e in result.real.iter().filter(|e| e.flag >= Flag::NotAdmissible) {
                let x = Vector3::from(e.position);
                let rot = Matrix3::from_fn(|i, j| e.rotation.unwrap()[i][j]);
                let g = Vector3::from(r.g);
                let centre = result
                    .group
                    .iter()
                    .map(|&i| Vector3::from(r.b[i]))
                    .sum::<Vector3<f64>>()
                    / result.group.len() as f64;
                let arm = g - centre;
                let a: Vec<_> = result.group.iter().map(|&i| Vector3::from(r.a[i])).collect();
                let lambda: Vec<_> = result.group.iter().map(|&i| e.tensions[i] / r.lengths[i]).collect();
                let about = |reference: Vector3<f64>| -> Vec<Vector3<f64>> {
                    result
                        .group
                        .iter()
                        .map(|&i| Vector3::from(r.b[i]) - reference)
                        .collect()
                };
                let (b_g, b_p) = (about(g), about(centre));
                let at_g = TautEquilibrium {
                    x,
                    rotation: rot,
                    a: &a,
                    b: &b_g,
                    lambda: &lambda,
                    arm: Vector3::zeros(),
                    load: Vector3::zeros(),
                };
                let at_p = TautEquilibrium {
                    x: x - rot * arm,
                    rotation: rot,
                    a: &a,
                    b: &b_p,
                    lambda: &lambda,
                    arm,
                    load: Vector3::from(r.load),
                };
                let mut change = nalgebra::Matrix6::<f64>::identity();
                change
                    .fixed_view_mut::<3, 3>(0, 3)
                    .copy_from(&(-dgp_core::model::skew(&(rot * arm))));
                let expected = change.transpose() * at_g.hessian() * change;
                let error = (at_p.hessian() - expected).norm() / expected.norm();
                assert!(error < 1e-9, "{name} {:?}: relative difference {error:e}", result.group);
                checked += 1;
            }
        }
    }
    assert!(checked > 20, "{checked}");
}

/// The share of the free rotation of a one-cable equilibrium in which every other cable is
/// slack, computed by arcs in closed form, against a dense sampling of the rotation built
/// independently (a quaternion turning the platform arm G -> B onto the cable line). The
/// other cables' lengths are set within the range their distance sweeps over the turn, so
/// that each binds for part of it.
#[test]
fn one_cable_admissible_fraction_matches_dense_sampling() {
    use dgp_core::equilibria::solve_one_group;
    use dgp_core::sampling::HexagonSampler;
    use nalgebra::{Unit, UnitQuaternion};
    use rand::{Rng, SeedableRng};
    let samples = 20_000;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let (mut partial, mut checked) = (0, 0);
    for seed in 0..4 {
        let robot = HexagonSampler::default().sample(&mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
        let down = Unit::new_normalize(Vector3::from(robot.load));
        let g = Vector3::from(robot.g);
        for h in 0..robot.cables() {
            let arm = Vector3::from(robot.b[h]) - g;
            let b_h = Vector3::from(robot.a[h]) + down.into_inner() * robot.lengths[h];
            for x in [
                b_h + down.into_inner() * arm.norm(),
                b_h - down.into_inner() * arm.norm(),
            ] {
                let base = UnitQuaternion::rotation_between(&arm, &(b_h - x)).unwrap();
                let turns: Vec<UnitQuaternion<f64>> = (0..samples)
                    .map(|i| {
                        UnitQuaternion::from_axis_angle(
                            &down,
                            std::f64::consts::TAU * (i as f64 + 0.5) / samples as f64,
                        ) * base
                    })
                    .collect();
                let distance = |r: &Robot, k: usize, turn: &UnitQuaternion<f64>| {
                    (Vector3::from(r.a[k]) - x - turn * (Vector3::from(r.b[k]) - g)).norm()
                };
                let mut r = robot.clone();
                for k in (0..r.cables()).filter(|&k| k != h) {
                    let (low, high) = turns
                        .iter()
                        .map(|t| distance(&robot, k, t))
                        .fold((f64::INFINITY, 0.0f64), |(l, u), d| (l.min(d), u.max(d)));
                    r.lengths[k] = low + (high - low) * rng.gen_range(0.7..1.05);
                }
                let fitting = turns
                    .iter()
                    .filter(|t| {
                        (0..r.cables())
                            .filter(|&k| k != h)
                            .all(|k| distance(&r, k, t) <= r.lengths[k])
                    })
                    .count();
                let sampled = fitting as f64 / samples as f64;
                let result = solve_one_group(&r, &[h], &SolveOptions::default()).unwrap();
                let e = result
                    .real
                    .iter()
                    .find(|e| (Vector3::from(e.position) - x).norm() < 1e-9 * x.norm())
                    .expect("the equilibrium at x");
                let exact = e.admissible_fraction.unwrap();
                assert!(
                    (exact - sampled).abs() < 5.0 / samples as f64,
                    "seed {seed} cable {h}: {exact} against {sampled}"
                );
                assert_eq!(e.flag != Flag::NotAdmissible, exact > 0.0);
                checked += 1;
                partial += usize::from(exact > 0.01 && exact < 0.99);
            }
        }
    }
    assert!(
        checked == 48 && partial >= 10,
        "{partial} of {checked} equilibria with a partly admissible turn"
    );
}
