//! Every equilibrium of an n-cable robot (thesis section 5.1): for each group W of taut
//! cables, the all-taut solutions of W, classified by the flag S of section 5.1.1.2:
//!   -3 complex, -2 real but some slack cable k has |A_k - B_k| > rho_k, -1 admissible,
//!    0 admissible with every tension of W nonnegative, 1 feasible (also stable).
//! One taut cable is solved in closed form: A, B and G aligned with the load; the rotation
//! about that line is free, so only G is determined.

pub mod stability;

use crate::equilibria::stability::{is_stable, TautEquilibrium};
use crate::error::{DgpError, Result};
use crate::model::geometry::any_perpendicular;
use crate::robot::{Robot, Units};
use crate::taut::{solve_dimensionless, validate_group, SolveOptions, TautReport, TautSolution};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Relative tolerance of the admissibility and tension-sign tests: lengths against the mean
/// cable length, tensions against |load|, so that no test depends on the units.
pub const CLASSIFY_TOLERANCE: f64 = 1e-9;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Flag {
    Complex = -3,
    NotAdmissible = -2,
    Admissible = -1,
    NonnegativeTensions = 0,
    Feasible = 1,
}

/// One equilibrium, in the user's units.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Equilibrium {
    pub flag: Flag,
    /// Position of G (real parts for complex solutions).
    pub position: [f64; 3],
    /// Rotation matrix and unit quaternion; None for one taut cable (free rotation).
    pub rotation: Option<[[f64; 3]; 3]>,
    pub quaternion: Option<[f64; 4]>,
    /// Tensions of all n cables (0 for the slack ones).
    pub tensions: Vec<f64>,
    /// Reduced-Hessian eigenvalues in the dimensionless frame (lengths over the mean cable
    /// length, forces over |load|), for real solutions: the same in any units.
    pub hessian_eigenvalues: Vec<f64>,
    pub stable: bool,
    pub residual: f64,
    /// For one taut cable: fraction of the free rotation in which every slack cable is slack.
    pub admissible_fraction: Option<f64>,
    /// Paths ending at the solution (`TautSolution::multiplicity`): above one for a singular
    /// solution of a special robot, whose certificate is a region holding that many
    /// solutions counted with multiplicity.
    #[serde(default = "crate::taut::one")]
    pub multiplicity: usize,
    /// The engine's certificate (`TautSolution::certified`, `real_certified`); one taut
    /// cable is solved in closed form and counts as certified.
    #[serde(default)]
    pub certified: bool,
    #[serde(default)]
    pub real_certified: bool,
    /// Radii of the certified box (`TautSolution::box_radius`, `position_radius`,
    /// `orientation_radius`, `tension_radius`).
    #[serde(default)]
    pub box_radius: Option<f64>,
    #[serde(default)]
    pub position_radius: Option<f64>,
    #[serde(default)]
    pub orientation_radius: Option<f64>,
    #[serde(default)]
    pub tension_radius: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GroupResult {
    /// 0-based indices of the taut cables.
    pub group: Vec<usize>,
    /// The engine's report (None for one taut cable).
    pub taut: Option<TautReport>,
    /// Real solutions with every tension of the group nonzero, classified.
    pub real: Vec<Equilibrium>,
    pub complex: usize,
}

impl GroupResult {
    pub fn count(&self, at_least: Flag) -> usize {
        self.real.iter().filter(|e| e.flag >= at_least).count()
    }

    pub fn complete(&self) -> bool {
        self.taut.as_ref().is_none_or(|t| t.complete)
    }

    /// No solution of the group is missing, by certificates (one taut cable: closed form).
    pub fn proven_complete(&self) -> bool {
        self.taut.as_ref().is_none_or(|t| t.proven_complete)
    }

    /// The taut report's verdict ("proven complete" in closed form for one taut cable).
    pub fn verdict(&self) -> String {
        self.taut
            .as_ref()
            .map_or_else(|| "proven complete (closed form)".into(), |t| t.verdict.clone())
    }
}

/// Thesis naming of a group: size and 1-based cables, e.g. "3-245".
pub fn group_name(group: &[usize]) -> String {
    let cables: String = group.iter().map(|i| (i + 1).to_string()).collect();
    format!("{}-{}", group.len(), cables)
}

/// All groups of taut cables of an n-cable robot with the given sizes (all sizes when None),
/// by size then lexicographically.
pub fn groups(n: usize, sizes: Option<&[usize]>) -> Result<Vec<Vec<usize>>> {
    if let Some(sizes) = sizes {
        if let Some(&bad) = sizes.iter().find(|&&k| k == 0 || k > n) {
            return Err(DgpError::InvalidGroup(format!(
                "cable group size {bad}: the robot has {n} cables"
            )));
        }
    }
    let mut out = Vec::new();
    for size in 1..=n {
        if sizes.is_some_and(|s| !s.contains(&size)) {
            continue;
        }
        let mut all: Vec<Vec<usize>> = (0u32..1 << n)
            .filter(|mask| mask.count_ones() as usize == size)
            .map(|mask| (0..n).filter(|i| mask >> i & 1 == 1).collect())
            .collect();
        all.sort();
        out.extend(all);
    }
    Ok(out)
}

/// Solve every requested group of taut cables and classify the solutions.
pub fn solve_equilibria(robot: &Robot, sizes: Option<&[usize]>, opts: &SolveOptions) -> Result<Vec<GroupResult>> {
    robot.validate()?;
    let groups = groups(robot.cables(), sizes)?;
    groups.par_iter().map(|g| solve_one_group(robot, g, opts)).collect()
}

/// Every equilibrium of one group, solved and classified on the dimensionless robot
/// (`Robot::dimensionless`) and given back in the user's units.
pub fn solve_one_group(robot: &Robot, group: &[usize], opts: &SolveOptions) -> Result<GroupResult> {
    robot.validate()?;
    validate_group(robot, group)?;
    let (unit, units) = robot.dimensionless();
    let mut result = if group.len() == 1 {
        one_cable(&unit, group[0])
    } else {
        let report = solve_dimensionless(&unit, group, opts)?;
        let real: Vec<Equilibrium> = report
            .solutions
            .iter()
            .filter(|s| s.is_real)
            .map(|s| classify(&unit, group, s))
            .collect();
        let complex = report.solutions.len() - real.len();
        GroupResult {
            group: group.to_vec(),
            taut: Some(report),
            real,
            complex,
        }
    };
    result.scale_to_user_units(&units);
    Ok(result)
}

impl GroupResult {
    /// From a dimensionless robot's units to the user's.
    fn scale_to_user_units(&mut self, units: &Units) {
        if let Some(report) = &mut self.taut {
            report.scale_to_user_units(units);
        }
        for e in &mut self.real {
            units.point_to_user(
                &mut e.position,
                &mut e.tensions,
                &mut e.position_radius,
                &mut e.tension_radius,
            );
        }
    }
}

fn v3(p: [f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

fn length_tolerance(robot: &Robot) -> f64 {
    CLASSIFY_TOLERANCE * robot.length_scale()
}

/// Whether every cable outside the group is no longer than its length at this pose.
fn slack_cables_fit(robot: &Robot, group: &[usize], x: &Vector3<f64>, rot: &Matrix3<f64>) -> bool {
    let g = v3(robot.g);
    (0..robot.cables()).filter(|k| !group.contains(k)).all(|k| {
        let b = x + rot * (v3(robot.b[k]) - g);
        (v3(robot.a[k]) - b).norm() <= robot.lengths[k] + length_tolerance(robot)
    })
}

fn classify(robot: &Robot, group: &[usize], s: &TautSolution) -> Equilibrium {
    let x = Vector3::new(s.position[0].re, s.position[1].re, s.position[2].re);
    let rot = Matrix3::from_fn(|r, c| s.rotation[r][c].re);
    let taut_tensions: Vec<f64> = s.tensions.iter().map(|t| t.re).collect();
    let mut e = classify_pose(
        robot,
        group,
        &x,
        &rot,
        s.quaternion.map(|c| c.re),
        &taut_tensions,
        s.residual,
    );
    (e.certified, e.real_certified, e.box_radius) = (s.certified, s.real_certified, s.box_radius);
    e.multiplicity = s.multiplicity;
    (e.position_radius, e.orientation_radius, e.tension_radius) =
        (s.position_radius, s.orientation_radius, s.tension_radius);
    e
}

/// The length unit of the stability frame: the mean length of the taut cables.
pub fn taut_length_unit(lengths: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = lengths.len().max(1) as f64;
    lengths.sum::<f64>() / n
}

/// Flag, stability and tensions of a real pose with the cables of `group` taut (tensions in
/// group order). Stability is decided in the dimensionless frame of the taut cables (see
/// `stability`), every tolerance is relative: the same robot in other units gets the same
/// verdicts.
pub fn classify_pose(
    robot: &Robot,
    group: &[usize],
    x: &Vector3<f64>,
    rot: &Matrix3<f64>,
    quaternion: [f64; 4],
    taut_tensions: &[f64],
    residual: f64,
) -> Equilibrium {
    let load = v3(robot.load).norm();
    // the dimensionless frame of the taut cables: lengths over their mean length, forces
    // over |load| (the slack cables' lengths change neither the pose nor its eigenvalues),
    // about the point the group's model takes its moments about
    let length = taut_length_unit(group.iter().map(|&i| robot.lengths[i]));
    let reference = v3(robot.reference_point(group));
    let arm = v3(robot.g) - reference;
    let a: Vec<Vector3<f64>> = group.iter().map(|&i| v3(robot.a[i]) / length).collect();
    let b: Vec<Vector3<f64>> = group.iter().map(|&i| (v3(robot.b[i]) - reference) / length).collect();
    let lambda: Vec<f64> = group
        .iter()
        .zip(taut_tensions)
        .map(|(&i, t)| (t / load) / (robot.lengths[i] / length))
        .collect();
    let eq = TautEquilibrium {
        x: (x - rot * arm) / length,
        rotation: *rot,
        a: &a,
        b: &b,
        lambda: &lambda,
        arm: arm / length,
        load: v3(robot.load) / load,
    };
    let eigenvalues = eq.reduced_hessian_eigenvalues();
    let stable = is_stable(&eigenvalues, eq.hessian_size());
    let admissible = slack_cables_fit(robot, group, x, rot);
    let nonnegative = taut_tensions.iter().all(|&t| t >= -CLASSIFY_TOLERANCE * load);
    let flag = match (admissible, nonnegative, stable) {
        (false, _, _) => Flag::NotAdmissible,
        (true, false, _) => Flag::Admissible,
        (true, true, false) => Flag::NonnegativeTensions,
        (true, true, true) => Flag::Feasible,
    };
    let mut tensions = vec![0.0; robot.cables()];
    for (&i, t) in group.iter().zip(taut_tensions) {
        tensions[i] = *t;
    }
    Equilibrium {
        flag,
        position: [x[0], x[1], x[2]],
        rotation: Some(std::array::from_fn(|r| std::array::from_fn(|c| rot[(r, c)]))),
        quaternion: Some(quaternion),
        tensions,
        hessian_eigenvalues: eigenvalues,
        stable,
        residual,
        admissible_fraction: None,
        multiplicity: 1,
        certified: false,
        real_certified: false,
        box_radius: None,
        position_radius: None,
        orientation_radius: None,
        tension_radius: None,
    }
}

/// One taut cable h: the cable hangs along the load, B_h = A_h + rho_h F/|F|, and G lies on
/// that line at |b_h - g| from B_h, below it (stable, the pendulum at rest) or above it
/// (unstable). The configuration is admissible when, for some rotation about the line,
/// every other cable is slack.
fn one_cable(robot: &Robot, h: usize) -> GroupResult {
    let load = v3(robot.load);
    let down = load.normalize();
    let anchor = v3(robot.a[h]) + down * robot.lengths[h];
    let arm = v3(robot.b[h]) - v3(robot.g); // B_h - G in the platform frame
    let reach = arm.norm();
    let mut real = Vec::new();
    for below in [true, false] {
        let x = if below {
            anchor + down * reach
        } else {
            anchor - down * reach
        };
        // A rotation that maps the platform arm G -> B_h onto the fixed direction G -> B_h;
        // every equilibrium is this one turned about the cable line.
        let target = anchor - x;
        let base = if reach == 0.0 {
            Matrix3::identity()
        } else {
            Rotation3::rotation_between(&arm, &target)
                .unwrap_or_else(|| {
                    Rotation3::from_axis_angle(&Unit::new_normalize(any_perpendicular(&arm)), std::f64::consts::PI)
                })
                .into_inner()
        };
        let fraction = admissible_fraction(robot, h, &x, &base, &down);
        let flag = match (fraction > 0.0, below || reach == 0.0) {
            (false, _) => Flag::NotAdmissible,
            (true, true) => Flag::Feasible,
            (true, false) => Flag::NonnegativeTensions,
        };
        let mut tensions = vec![0.0; robot.cables()];
        tensions[h] = load.norm();
        real.push(Equilibrium {
            flag,
            position: [x[0], x[1], x[2]],
            rotation: None,
            quaternion: None,
            tensions,
            hessian_eigenvalues: Vec::new(),
            stable: below || reach == 0.0,
            residual: 0.0,
            admissible_fraction: Some(fraction),
            multiplicity: 1,
            certified: true,
            real_certified: true,
            box_radius: None,
            position_radius: None,
            orientation_radius: None,
            tension_radius: None,
        });
        if reach == 0.0 {
            break; // G on the cable: the two cases coincide
        }
    }
    GroupResult {
        group: vec![h],
        taut: None,
        real,
        complex: 0,
    }
}

/// The fraction of the free rotation about the cable line `down` (through x) of a one-cable
/// equilibrium, with orientation `spin(theta) * base`, in which every other cable is no
/// longer than its length. Turning by theta moves B_k on a circle about the line, so
/// |A_k - B_k|^2 = c - 2 (u cos theta + v sin theta): each cable allows one arc, found in
/// closed form, and the fraction is the measure of the arcs' intersection (exact, where
/// sampling the rotation would cost thousands of poses and miss arcs narrower than a step).
fn admissible_fraction(robot: &Robot, h: usize, x: &Vector3<f64>, base: &Matrix3<f64>, down: &Vector3<f64>) -> f64 {
    use std::f64::consts::TAU;
    let g = v3(robot.g);
    // each binding cable's allowed arc, as (centre, half-width)
    let mut arcs = Vec::new();
    for k in (0..robot.cables()).filter(|&k| k != h) {
        let p = base * (v3(robot.b[k]) - g);
        let along = down * p.dot(down);
        let radial = p - along;
        let e = v3(robot.a[k]) - x - along;
        let (u, v) = (e.dot(&radial), e.dot(&down.cross(&radial)));
        let limit = robot.lengths[k] + length_tolerance(robot);
        // |A_k - B_k|^2 <= limit^2  <=>  u cos theta + v sin theta >= bound
        let bound = (e.norm_squared() + radial.norm_squared() - limit * limit) / 2.0;
        let amplitude = u.hypot(v);
        if bound <= -amplitude {
            continue; // slack at every angle
        }
        if bound > amplitude {
            return 0.0;
        }
        arcs.push((v.atan2(u), (bound / amplitude).clamp(-1.0, 1.0).acos()));
    }
    if arcs.is_empty() {
        return 1.0;
    }
    let inside = |theta: f64, &(centre, half): &(f64, f64)| {
        let offset = (theta - centre).rem_euclid(TAU);
        offset <= half || TAU - offset <= half
    };
    // the arcs' end points cut the circle into pieces, each inside every arc or not
    let mut cuts: Vec<f64> = arcs
        .iter()
        .flat_map(|&(c, w)| [(c - w).rem_euclid(TAU), (c + w).rem_euclid(TAU)])
        .collect();
    cuts.sort_by(f64::total_cmp);
    let pieces = (0..cuts.len()).map(|i| {
        let to = if i + 1 < cuts.len() { cuts[i + 1] } else { cuts[0] + TAU };
        (cuts[i], to - cuts[i])
    });
    let total: f64 = pieces
        .filter(|&(from, length)| arcs.iter().all(|a| inside(from + length / 2.0, a)))
        .map(|(_, length)| length)
        .sum();
    (total / TAU).min(1.0)
}
