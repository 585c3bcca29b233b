//! A cable robot as the user describes it, its validation, and the change to the internal
//! dimensionless frame in which every robot, whatever its size or load, is tracked alike.

use crate::error::{DgpError, Result};
use crate::model::{Params, Vec3};
use num_complex::Complex64 as C;
use serde::{Deserialize, Serialize};

pub const MAX_CABLES: usize = 6;

/// How far from the platform G may lie, in platform sizes, before the model takes its
/// moments about a point of the platform instead (`Robot::reference_point`): beyond it
/// the cable vectors a_i - x - R b_i would lose more than three digits to terms of G's size.
pub const FAR_LOAD_POINT: f64 = 1e3;

/// Cables this many times longer than the spread of their anchors are nearly parallel
/// (`Robot::slenderness`): the split of the tensions and the platform's turn about the
/// cables are fixed by terms of the spread's size, and the Jacobian's condition at every
/// solution grows with the square of the ratio (1e6 at 1,000). Such a group is a generic
/// one with hard paths, not a special one: the end game's tests of singular and
/// positive-dimensional ends, made for well-scaled robots, would mistake its
/// ill-conditioned roots for them.
pub const NEARLY_PARALLEL: f64 = 100.0;

/// A side of the quadrilateral A_i, B_i, B_j, A_j of two taut cables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// |A_i A_j|
    Base,
    /// |B_i B_j|
    Platform,
    /// The length of this cable (0-based).
    Cable(usize),
}

/// Two cables that cannot both be taut (`Robot::unreachable_pair`), 0-based: `side` is
/// `factor` times as long as the other three sides together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unreachable {
    pub i: usize,
    pub j: usize,
    pub side: Side,
    pub factor: f64,
}

impl Unreachable {
    /// "cables 1 and 3 cannot reach: |A1A3| is 1.9200 times rho1 + rho3 + |B1B3|".
    pub fn describe(&self) -> String {
        let (i, j) = (self.i + 1, self.j + 1);
        let base = format!("|A{i}A{j}|");
        let platform = format!("|B{i}B{j}|");
        let (rho_i, rho_j) = (format!("rho{i}"), format!("rho{j}"));
        let (longest, others) = match self.side {
            Side::Base => (base, [rho_i, rho_j, platform]),
            Side::Platform => (platform, [rho_i, rho_j, base]),
            Side::Cable(k) if k == self.i => (rho_i, [rho_j, base, platform]),
            Side::Cable(_) => (rho_j, [rho_i, base, platform]),
        };
        let factor = if self.factor < 1e4 {
            format!("{:.4}", self.factor)
        } else {
            format!("{:.3e}", self.factor)
        };
        format!(
            "cables {i} and {j} cannot reach: {longest} is {factor} times {}",
            others.join(" + ")
        )
    }
}

/// The relative margin of the reach test (`Robot::unreachable_pair`): far above the
/// rounding of its norms (a few ulps), so that a pair it rejects cannot reach.
pub const REACH_MARGIN: f64 = 1e-9;

/// An n-cable robot (n <= 6) in the user's units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Robot {
    /// Base anchors A_i in the fixed frame.
    pub a: Vec<[f64; 3]>,
    /// Platform anchors B_i in the platform frame.
    pub b: Vec<[f64; 3]>,
    /// Load application point G in the platform frame.
    pub g: [f64; 3],
    /// Load vector in the fixed frame (e.g. [0, 0, Q] with z along the load).
    pub load: [f64; 3],
    /// Cable lengths rho_i.
    pub lengths: Vec<f64>,
}

/// Euclidean norm without underflow or overflow of the squares (a load of 1e-300 N is not zero).
fn norm(v: [f64; 3]) -> f64 {
    v[0].hypot(v[1]).hypot(v[2])
}

fn sub(u: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    [u[0] - v[0], u[1] - v[1], u[2] - v[2]]
}

/// Pairs of cables (i, j), i < j, with anchors at one point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CoincidentAnchors {
    pub base: Vec<(usize, usize)>,
    pub platform: Vec<(usize, usize)>,
}

impl Robot {
    pub fn cables(&self) -> usize {
        self.a.len()
    }

    /// Checks the robot; the error names the first problem found.
    pub fn validate(&self) -> Result<()> {
        let bad = |msg: String| Err(DgpError::InvalidRobot(msg));
        let n = self.a.len();
        if n == 0 || n > MAX_CABLES {
            return bad(format!("{n} cables given, between 1 and {MAX_CABLES} are supported"));
        }
        if self.b.len() != n {
            return bad(format!("{n} base anchors A but {} platform anchors B", self.b.len()));
        }
        if self.lengths.len() != n {
            return bad(format!("{n} cables but {} cable lengths", self.lengths.len()));
        }
        let finite = |v: &[f64; 3]| v.iter().all(|c| c.is_finite());
        for (i, p) in self.a.iter().enumerate() {
            if !finite(p) {
                return bad(format!("coordinate of A{} is not finite", i + 1));
            }
        }
        for (i, p) in self.b.iter().enumerate() {
            if !finite(p) {
                return bad(format!("coordinate of B{} is not finite", i + 1));
            }
        }
        if !finite(&self.g) {
            return bad("coordinate of G is not finite".into());
        }
        if !finite(&self.load) {
            return bad("load component is not finite".into());
        }
        for (i, &rho) in self.lengths.iter().enumerate() {
            if !rho.is_finite() || rho <= 0.0 {
                return bad(format!(
                    "length of cable {} is {rho}, it must be positive and finite",
                    i + 1
                ));
            }
        }
        if norm(self.load) == 0.0 {
            return bad("the load is zero: the platform position would be undetermined".into());
        }
        // anchors may coincide (two cables from one winch, or to one platform point: the
        // groups with both taut are special robots, solved to the end), but not both pairs:
        // two cables with the same ends are one cable, whose tension split is free
        let same = self.coincident_pairs();
        if let Some(&(i, j)) = same.base.iter().find(|pair| same.platform.contains(pair)) {
            let (i, j) = (i + 1, j + 1);
            return bad(format!(
                "cables {i} and {j} are one cable (A{i} = A{j} and B{i} = B{j}): give it once"
            ));
        }
        Ok(())
    }

    /// `validate`, and no two base anchors nor two platform anchors at one point: the
    /// inverse problem, the family starts' centres and the search for geometries need
    /// distinct anchors.
    pub fn validate_distinct_anchors(&self) -> Result<()> {
        self.validate()?;
        let same = self.coincident_pairs();
        let bad = |msg: String| Err(DgpError::InvalidRobot(msg));
        if let Some(&(i, j)) = same.base.first() {
            return bad(format!("base anchors A{} and A{} coincide", i + 1, j + 1));
        }
        if let Some(&(i, j)) = same.platform.first() {
            return bad(format!("platform anchors B{} and B{} coincide", i + 1, j + 1));
        }
        Ok(())
    }

    /// The pairs of cables (i < j) whose base anchors, or platform anchors, lie at one point
    /// (within 1e-9 of the mean cable length).
    pub fn coincident_pairs(&self) -> CoincidentAnchors {
        let tol = 1e-9 * self.length_scale();
        let n = self.a.len().min(self.b.len());
        let pairs = |points: &[[f64; 3]]| -> Vec<(usize, usize)> {
            (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .filter(|&(i, j)| norm(sub(points[i], points[j])) <= tol)
                .collect()
        };
        CoincidentAnchors {
            base: pairs(&self.a),
            platform: pairs(&self.b),
        }
    }

    /// Characteristic length: the mean cable length.
    pub fn length_scale(&self) -> f64 {
        self.lengths.iter().sum::<f64>() / self.lengths.len().max(1) as f64
    }

    pub fn scaling(&self) -> Scaling {
        let n = self.a.len() as f64;
        let mut origin = [0.0; 3];
        for p in &self.a {
            for k in 0..3 {
                origin[k] += p[k] / n;
            }
        }
        Scaling {
            origin,
            length: self.length_scale(),
            force: norm(self.load),
        }
    }

    /// The robot the engine solves, and the units that bring its results back: every length
    /// divided by the mean cable length, the load by its magnitude (both computed without
    /// overflow or underflow). In the user's units the squares of lengths or of the load can
    /// leave the floating-point range (lengths of 1e160, loads of 1e-200), and residuals,
    /// tensions and stability with them; on this robot they cannot. Positions scale back by
    /// `Units::length`, tensions by `Units::force`; rotations, flags and stability are the same.
    pub fn dimensionless(&self) -> (Robot, Units) {
        let units = Units {
            length: safe_mean(&self.lengths),
            force: safe_norm(&self.load),
        };
        let scaled = |p: [f64; 3]| p.map(|c| c / units.length);
        let robot = Robot {
            a: self.a.iter().map(|&p| scaled(p)).collect(),
            b: self.b.iter().map(|&p| scaled(p)).collect(),
            g: scaled(self.g),
            load: self.load.map(|c| c / units.force),
            lengths: self.lengths.iter().map(|l| l / units.length).collect(),
        };
        (robot, units)
    }

    /// The point of the platform (platform frame) whose position the model of `group`
    /// solves for, and about which the moments are taken: G, as in the thesis, unless G lies
    /// more than `FAR_LOAD_POINT` platform sizes from the centroid of the group's platform
    /// anchors; then that centroid, and the load's moment about it enters the equations.
    pub fn reference_point(&self, group: &[usize]) -> [f64; 3] {
        let centroid = |cables: &mut dyn Iterator<Item = usize>| {
            let (mut c, mut n) = ([0.0; 3], 0.0);
            for i in cables {
                (0..3).for_each(|k| c[k] += self.b[i][k]);
                n += 1.0;
            }
            c.map(|v| v / n)
        };
        let whole = centroid(&mut (0..self.cables()));
        let spread = self.b.iter().map(|&p| norm(sub(p, whole))).fold(0.0, f64::max);
        let size = if spread > 0.0 { spread } else { self.length_scale() };
        let centre = centroid(&mut group.iter().copied());
        if norm(sub(self.g, centre)) > FAR_LOAD_POINT * size {
            centre
        } else {
            self.g
        }
    }

    /// The mean length of the cables of `group` over the spread of their anchors (the
    /// larger of the base's and the platform's largest distance between two anchors): how
    /// nearly parallel the cables are (`NEARLY_PARALLEL`); infinite for anchors all shared.
    pub fn slenderness(&self, group: &[usize]) -> f64 {
        let spread = |points: &[[f64; 3]]| {
            let mut largest: f64 = 0.0;
            for (k, &i) in group.iter().enumerate() {
                for &j in &group[k + 1..] {
                    largest = largest.max(norm(sub(points[i], points[j])));
                }
            }
            largest
        };
        let length = group.iter().map(|&i| self.lengths[i]).sum::<f64>() / group.len().max(1) as f64;
        length / spread(&self.a).max(spread(&self.b))
    }

    /// Two cables of `group` that cannot both be taut in any real pose. In a real pose A_i,
    /// B_i, B_j, A_j close a quadrilateral with sides rho_i, |B_i B_j|, rho_j, |A_i A_j|, so
    /// no side is longer than the other three together. The pair whose longest side exceeds
    /// that sum by the largest factor, when the factor is above 1 + `REACH_MARGIN`, with
    /// the side and the factor; None when every pair can reach.
    pub fn unreachable_pair(&self, group: &[usize]) -> Option<Unreachable> {
        let mut worst: Option<Unreachable> = None;
        for (k, &i) in group.iter().enumerate() {
            for &j in &group[k + 1..] {
                let sides = [
                    (Side::Base, norm(sub(self.a[i], self.a[j]))),
                    (Side::Platform, norm(sub(self.b[i], self.b[j]))),
                    (Side::Cable(i), self.lengths[i]),
                    (Side::Cable(j), self.lengths[j]),
                ];
                let perimeter: f64 = sides.iter().map(|(_, l)| l).sum();
                let (side, longest) = sides
                    .into_iter()
                    .max_by(|p, q| p.1.total_cmp(&q.1))
                    .expect("four sides");
                let factor = longest / (perimeter - longest);
                if factor > 1.0 + REACH_MARGIN && worst.as_ref().is_none_or(|w| factor > w.factor) {
                    worst = Some(Unreachable { i, j, side, factor });
                }
            }
        }
        worst
    }

    /// Dimensionless parameters of the subproblem in which exactly the cables of `group`
    /// (0-based indices) are taut, about the group's `reference_point`. M must equal the
    /// group's size.
    pub fn scaled_params<const M: usize>(&self, group: &[usize]) -> Params<M> {
        assert_eq!(group.len(), M);
        let s = self.scaling();
        let v = |p: [f64; 3]| Vec3::new(C::from(p[0]), C::from(p[1]), C::from(p[2]));
        let reference = self.reference_point(group);
        Params {
            a: std::array::from_fn(|k| v(s.to_internal_point(self.a[group[k]]))),
            b: std::array::from_fn(|k| v(s.to_internal_vector(sub(self.b[group[k]], reference)))),
            load: v(self.load.map(|c| c / s.force)),
            r: std::array::from_fn(|k| C::from((self.lengths[group[k]] / s.length).powi(2))),
            arm: v(s.to_internal_vector(sub(self.g, reference))),
        }
    }
}

/// The units of a dimensionless robot (`Robot::dimensionless`): its results times these are
/// the user's. They are the mean cable length and |load| computed without overflow or
/// underflow (`safe_mean`, `safe_norm`), because a user's robot may have lengths of 1e300 or
/// a load of 1e-300, and with the formulas of Python's `Robot.length_unit` and `force_unit`,
/// so that the study's dimensionless columns and the engine's units agree bit for bit.
/// `length_scale` and `norm` serve the internal frame (`scaling`) of a robot that is already
/// dimensionless, where no overflow can occur; changing them would move every internal
/// parameter at the rounding level, and some special groups are sensitive to that.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Units {
    pub length: f64,
    pub force: f64,
}

impl Units {
    /// A point's position, tensions and their radii from these units to the user's (an
    /// orientation and the relative figures have no unit): the one rule for the solutions
    /// of `taut` and the equilibria of `equilibria`, real or complex.
    pub fn point_to_user<T: std::ops::MulAssign<f64>>(
        &self,
        position: &mut [T; 3],
        tensions: &mut [T],
        position_radius: &mut Option<f64>,
        tension_radius: &mut Option<f64>,
    ) {
        position.iter_mut().for_each(|c| *c *= self.length);
        tensions.iter_mut().for_each(|t| *t *= self.force);
        *position_radius = position_radius.map(|r| r * self.length);
        *tension_radius = tension_radius.map(|r| r * self.force);
    }
}

/// The mean of positive numbers, without overflow (the mean of 1.5e308 and 1.7e308).
fn safe_mean(values: &[f64]) -> f64 {
    let big = values.iter().copied().fold(0.0, f64::max);
    if big == 0.0 {
        return 0.0;
    }
    big * (values.iter().map(|v| v / big).sum::<f64>() / values.len() as f64)
}

/// The Euclidean norm without overflow or underflow of the squares (1e200 or 1e-200).
fn safe_norm(v: &[f64; 3]) -> f64 {
    let big = v.iter().fold(0.0, |m: f64, c| m.max(c.abs()));
    if big == 0.0 || !big.is_finite() {
        return big;
    }
    big * v.iter().map(|c| (c / big) * (c / big)).sum::<f64>().sqrt()
}

/// Internal frame: origin at the centroid of the base anchors, lengths divided by the mean
/// cable length, forces by the magnitude of the load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scaling {
    pub origin: [f64; 3],
    pub length: f64,
    pub force: f64,
}

impl Scaling {
    pub fn to_internal_point(&self, p: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|k| (p[k] - self.origin[k]) / self.length)
    }
    pub fn to_internal_vector(&self, v: [f64; 3]) -> [f64; 3] {
        v.map(|c| c / self.length)
    }
    pub fn point_to_user(&self, p: [C; 3]) -> [C; 3] {
        std::array::from_fn(|k| p[k] * self.length + self.origin[k])
    }
    /// lambda = tau / rho has units of force per length.
    pub fn lambda_to_user(&self, lambda: C) -> C {
        lambda * (self.force / self.length)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slenderness_is_the_mean_length_over_the_larger_spread_of_the_anchors() {
        let robot = Robot {
            a: vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
            b: vec![[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
            g: [0.0; 3],
            load: [0.0, 0.0, 1.0],
            lengths: vec![300.0, 500.0, 700.0],
        };
        assert_eq!(robot.slenderness(&[0, 1]), 200.0);
        assert!(robot.slenderness(&[0, 1]) > NEARLY_PARALLEL);
        assert_eq!(robot.slenderness(&[0, 2]), 500.0);
        assert_eq!(robot.slenderness(&[0, 1, 2]), 250.0);
        // two cables from one winch to one platform point: no spread at all
        let shared = Robot {
            b: vec![[0.0; 3]; 3],
            ..robot
        };
        assert!(shared.slenderness(&[0, 2]).is_infinite());
    }
}
