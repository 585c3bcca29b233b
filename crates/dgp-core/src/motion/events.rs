//! The event functions (a taut cable's lambda, a slack cable's length to spare, the stability
//! margin), the location of their sign changes in t, the jump at a fold, and the timeline's
//! events and rows.

use super::jump;
use super::system::Frame;
use super::tracker::{feasible, taut_text, State, Tracker};
use crate::equilibria::stability::NEUTRAL;
use crate::equilibria::taut_length_unit;
use crate::equilibria::{solve_equilibria, GroupResult};
use crate::error::Result;
use crate::model::geometry::{real_quaternion, real_rotation};
use nalgebra::{Matrix3, Rotation3, Vector3, Vector4};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EventKind {
    Start,
    Slack,
    Taut,
    Jump,
    End,
    Lost,
}

/// A fold and where the platform lands (user units).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Fold {
    /// The pose at the fold.
    pub position: [f64; 3],
    pub quaternion: [f64; 4],
    /// Unit direction of the descent's start, (u, phi): G moves along u, the platform turns
    /// by exp(skew(phi)) (dimensionless; the descent starts at `JUMP_PERTURBATION` along it).
    pub direction: [f64; 6],
    /// Where the descent of the potential energy ended.
    pub descent_position: [f64; 3],
    pub descent_quaternion: [f64; 4],
    /// Distance (dimensionless) from the descent's end to the landing equilibrium.
    pub landing_distance: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Event {
    pub t: f64,
    pub kind: EventKind,
    /// The cable (0-based) that went slack or taut.
    pub cable: Option<usize>,
    pub description: String,
    pub taut_before: Vec<usize>,
    pub taut_after: Vec<usize>,
    pub fold: Option<Fold>,
}

/// One row of the timeline: a sample, or an event at its located time.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    pub t: f64,
    pub position: [f64; 3],
    pub quaternion: [f64; 4],
    /// Tensions of all n cables (0 for the slack ones).
    pub tensions: Vec<f64>,
    /// Taut cables, 0-based, increasing.
    pub taut: Vec<usize>,
    /// Smallest reduced-Hessian eigenvalue (NaN for a fully constrained pose).
    pub margin: f64,
    /// Index into `TrackResult::events` of the event of this row.
    pub event: Option<usize>,
    /// Sample index of a sample row (None for an event row between samples).
    pub sample: Option<usize>,
    /// Other stable feasible equilibria at these lengths (computed every `stride` samples).
    pub other_stable: Option<usize>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TrackResult {
    pub rows: Vec<Row>,
    pub events: Vec<Event>,
    /// Stable feasible equilibria at t0.
    pub stable_at_start: usize,
    /// False when the tracking stopped early (a `Lost` event).
    pub complete: bool,
}

/// Relative size of the located event times, in the trajectory's span.
pub const EVENT_TOLERANCE: f64 = 1e-13;
/// Start of the descent after a fold: this far (dimensionless) along the unstable direction.
pub const JUMP_PERTURBATION: f64 = 1e-3;
/// Events at one time beyond this count stop the tracking (a cable that keeps going slack
/// and taut again at the same instant).
pub(super) const MAX_EVENTS_AT_ONE_TIME: usize = 20;

/// An event function counts as crossed below -SLACK (dimensionless): a cable that has
/// just gone slack sits at its length up to rounding, and must not count as taut again.
pub(super) const SLACK: f64 = 1e-13;

/// Which event function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Which {
    Slack(usize),
    Taut(usize),
    Fold,
}

impl Tracker<'_> {
    /// The event functions, each positive while nothing happens, and the margin.
    pub(super) fn values(&self, st: &State) -> (Vec<(Which, f64)>, f64) {
        let mut out = Vec::new();
        for (k, &i) in st.taut.iter().enumerate() {
            if st.taut.len() > 1 {
                out.push((Which::Slack(i), st.lambda[k]));
            }
        }
        let (rho, _) = self.lengths(self.segment(st.t), st.t);
        let rot = st.rotation();
        for k in (0..self.frame.cables()).filter(|k| !st.taut.contains(k)) {
            let distance = (self.frame.a[k] - self.frame.anchor(k, &st.x, &rot)).norm();
            out.push((Which::Taut(k), rho[k] - distance));
        }
        let margin = self.margin(st);
        if !margin.is_nan() {
            out.push((Which::Fold, margin));
        }
        (out, margin)
    }

    /// An event function shifted by SLACK: nonnegative before the event.
    pub(super) fn value(&self, st: &State, which: Which) -> f64 {
        self.values(st)
            .0
            .iter()
            .find(|(w, _)| *w == which)
            .map_or(f64::NAN, |(_, v)| *v + SLACK)
    }

    /// The state at the event `which` between `from` (before it) and t_b (after it).
    pub(super) fn locate(&self, from: &State, t_b: f64, seg: usize, which: Which) -> State {
        let mut lo = from.clone();
        let mut f_lo = self.value(&lo, which);
        let (mut t_hi, mut f_hi) = (
            t_b,
            self.advance(from, t_b, seg).map_or(f64::NAN, |s| self.value(&s, which)),
        );
        let mut side = 0i32;
        for _ in 0..200 {
            if t_hi - lo.t <= self.tol_t || f_lo == 0.0 {
                break;
            }
            // Illinois' regula falsi where both ends are known; bisection for folds, whose
            // margin falls like a square root, and where the corrector failed
            let t = if which != Which::Fold && f_hi.is_finite() && f_lo.is_finite() && f_lo != f_hi {
                let s = lo.t + (t_hi - lo.t) * f_lo / (f_lo - f_hi);
                s.clamp(lo.t + 1e-3 * (t_hi - lo.t), t_hi - 1e-3 * (t_hi - lo.t))
            } else {
                0.5 * (lo.t + t_hi)
            };
            let value = self.advance(&lo, t, seg).map(|s| {
                let v = self.value(&s, which);
                (s, v)
            });
            match value {
                Some((s, v)) if v >= 0.0 => {
                    lo = s;
                    f_lo = v;
                    if side == 1 {
                        f_hi *= 0.5;
                    }
                    side = 1;
                }
                Some((_, v)) => {
                    t_hi = t;
                    f_hi = v;
                    if side == -1 {
                        f_lo *= 0.5;
                    }
                    side = -1;
                }
                None => {
                    t_hi = t;
                    f_hi = f64::NAN;
                    side = 0;
                }
            }
        }
        if which == Which::Fold {
            return lo;
        }
        // the root itself, from the state before it
        let t_root = if f_hi.is_finite() && f_lo.is_finite() && f_lo != f_hi {
            lo.t + (t_hi - lo.t) * f_lo / (f_lo - f_hi)
        } else {
            lo.t
        };
        self.advance(&lo, t_root, seg).unwrap_or(lo)
    }

    /// Apply an event at state `at`; the state to go on from, or None after a `Lost` event.
    pub(super) fn handle(
        &mut self,
        at: State,
        which: Which,
        seg: usize,
        motion: Option<(Vector3<f64>, Vector4<f64>)>,
    ) -> Result<Option<State>> {
        let before = at.taut.clone();
        match which {
            Which::Slack(i) => {
                let k = at.taut.iter().position(|&c| c == i).expect("a taut cable");
                let mut next = at.clone();
                next.taut.remove(k);
                next.lambda.remove(k);
                if next.taut.is_empty() {
                    self.lost(&at, "every cable is slack".into());
                    return Ok(None);
                }
                // one cable left: stable only with B above G on the load line (else the
                // platform falls over: a jump from this pose)
                let inverted =
                    next.taut.len() == 1 && (next.rotation() * self.frame.b[next.taut[0]]).dot(&self.frame.load) > 0.0;
                if next.taut.len() == 1 && !inverted {
                    next = self.one_cable(&next, at.t);
                }
                let note = format!("cable {} goes slack, taut {}", i + 1, taut_text(&next.taut));
                self.event(&next, EventKind::Slack, Some(i), note, before, None);
                if inverted || self.margin(&next) < 0.0 {
                    return self.jump(next, seg, None);
                }
                Ok(Some(next))
            }
            Which::Taut(k) => {
                let mut next = at.clone();
                let pos = next.taut.partition_point(|&c| c < k);
                next.taut.insert(pos, k);
                next.lambda.insert(pos, 0.0);
                let note = format!("cable {} becomes taut, taut {}", k + 1, taut_text(&next.taut));
                self.event(&next, EventKind::Taut, Some(k), note, before, None);
                Ok(Some(next))
            }
            Which::Fold => self.jump(at, seg, motion),
        }
    }

    /// The platform leaves the end of its branch at `at`: descent of the potential energy
    /// from it, perturbed along the unstable direction (the way it was moving, from
    /// `previous`, else the lower side), then the nearest stable feasible equilibrium of a
    /// full solve at these lengths.
    pub(super) fn jump(
        &mut self,
        at: State,
        seg: usize,
        previous: Option<(Vector3<f64>, Vector4<f64>)>,
    ) -> Result<Option<State>> {
        let (rho, _) = self.lengths(seg, at.t);
        let direction = self.unstable_direction(&at, previous);
        let rot = at.rotation();
        let mut tries: Vec<(jump::Descent, nalgebra::Vector6<f64>)> = Vec::new();
        for sign in if previous.is_some() { vec![1.0] } else { vec![1.0, -1.0] } {
            let d = direction * sign;
            let u = Vector3::new(d[0], d[1], d[2]) * JUMP_PERTURBATION;
            let phi = Vector3::new(d[3], d[4], d[5]) * JUMP_PERTURBATION;
            let x0 = at.x + u;
            let r0 = Rotation3::new(phi).into_inner() * rot;
            tries.push((jump::descend(&self.frame, &rho, x0, r0), d));
        }
        let energy = |d: &jump::Descent| -self.frame.load.dot(&d.x);
        let (best, best_dir) = tries
            .into_iter()
            .min_by(|a, b| energy(&a.0).total_cmp(&energy(&b.0)))
            .expect("one descent");
        let robot = self.user_robot(at.t);
        let solve = solve_equilibria(&robot, None, &self.opts.solve)?;
        let candidates = feasible(&solve);
        let s = self.frame.scaling;
        let mut nearest: Option<(f64, State)> = None;
        for (g, e) in candidates {
            let eq = &solve[g].real[e];
            let rot_e = eq.rotation.map(|r| Matrix3::from_fn(|i, j| r[i][j]));
            let st = self.state_of(
                at.t,
                &solve[g].group,
                eq.position,
                rot_e,
                &eq.tensions,
                Some(&best.rotation),
            );
            let distance = pose_distance(&st.x, &st.rotation(), &best.x, &best.rotation, &self.frame, &st.taut);
            if nearest.as_ref().is_none_or(|(d, _)| distance < *d) {
                nearest = Some((distance, st));
            }
        }
        let fold_pose = (
            s.point_to_user(at.x.map(num_complex::Complex64::from).into())
                .map(|c| c.re),
            at.q,
        );
        let user = |x: &Vector3<f64>| {
            let p = s.point_to_user([x[0].into(), x[1].into(), x[2].into()]);
            [p[0].re, p[1].re, p[2].re]
        };
        let Some((distance, landing)) = nearest else {
            self.lost(&at, "no stable feasible equilibrium to land on at these lengths".into());
            return Ok(None);
        };
        // landing where the branch ended: the lengths are at the limit of what the taut
        // cables can span, and beyond it no configuration is reachable
        if landing.taut == at.taut
            && pose_distance(
                &landing.x,
                &landing.rotation(),
                &at.x,
                &at.rotation(),
                &self.frame,
                &at.taut,
            ) < LIMIT_POSE
        {
            self.lost(&at, format!("the branch of taut {} ends and the platform cannot move away from its end (lengths at the limit of what it can reach)", taut_text(&at.taut)));
            return Ok(None);
        }
        let fold = Fold {
            position: fold_pose.0,
            quaternion: [fold_pose.1[0], fold_pose.1[1], fold_pose.1[2], fold_pose.1[3]],
            direction: [
                best_dir[0],
                best_dir[1],
                best_dir[2],
                best_dir[3],
                best_dir[4],
                best_dir[5],
            ],
            descent_position: user(&best.x),
            descent_quaternion: {
                let q = real_quaternion(&best.rotation);
                [q[0], q[1], q[2], q[3]]
            },
            landing_distance: distance,
        };
        let note = format!(
            "fold with taut {}: jumps to taut {} ({:.1e} from the end of the descent)",
            taut_text(&at.taut),
            taut_text(&landing.taut),
            distance
        );
        self.event(&landing, EventKind::Jump, None, note, at.taut.clone(), Some(fold));
        Ok(Some(landing))
    }

    /// Unit (u, phi) eigenvector of the smallest reduced-Hessian eigenvalue (for a fully
    /// constrained pose: the smallest singular direction of the constraint rows), signed
    /// along the motion from `previous` when given.
    pub(super) fn unstable_direction(
        &self,
        st: &State,
        previous: Option<(Vector3<f64>, Vector4<f64>)>,
    ) -> nalgebra::Vector6<f64> {
        let (values, basis, vectors) = self.hessian(st);
        let mut v = nalgebra::Vector6::zeros();
        if values.is_empty() {
            v[0] = self.frame.load.normalize()[0];
            v[1] = self.frame.load.normalize()[1];
            v[2] = self.frame.load.normalize()[2];
        } else {
            let size = values.iter().fold(1.0_f64, |a, &b| a.max(b.abs()));
            let mut order: Vec<usize> = (0..values.len())
                .filter(|&k| st.taut.len() > 1 || values[k].abs() > NEUTRAL * size)
                .collect();
            order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
            let k = order.first().copied().unwrap_or(0);
            let w = &basis * vectors.column(k);
            for r in 0..6 {
                v[r] = w[r];
            }
        }
        if let Some((x_prev, q_prev)) = previous {
            let u = st.x - x_prev;
            let turn = Rotation3::from_matrix_unchecked(st.rotation() * real_rotation(&q_prev).transpose());
            let phi = turn.scaled_axis();
            let motion = nalgebra::Vector6::new(u[0], u[1], u[2], phi[0], phi[1], phi[2]);
            if v.dot(&motion) < 0.0 {
                v = -v;
            }
        }
        v / v.norm()
    }

    pub(super) fn lost(&mut self, at: &State, why: String) {
        let taut = at.taut.clone();
        self.event(
            at,
            EventKind::Lost,
            None,
            format!("no feasible equilibrium to follow: {why}"),
            taut,
            None,
        );
    }

    /// Record an event and its row (start: the first sample's row, added by the caller).
    pub(super) fn event(
        &mut self,
        st: &State,
        kind: EventKind,
        cable: Option<usize>,
        description: String,
        taut_before: Vec<usize>,
        fold: Option<Fold>,
    ) {
        self.events.push(Event {
            t: st.t,
            kind,
            cable,
            description,
            taut_before,
            taut_after: st.taut.clone(),
            fold,
        });
        if !matches!(kind, EventKind::Start | EventKind::End) {
            let mut row = self.row(st);
            row.event = Some(self.events.len() - 1);
            self.rows.push(row);
        }
    }

    pub(super) fn row(&self, st: &State) -> Row {
        let s = &self.frame.scaling;
        let p = s.point_to_user([st.x[0].into(), st.x[1].into(), st.x[2].into()]);
        let (rho, _) = self.lengths(self.segment(st.t), st.t);
        let mut tensions = vec![0.0; self.frame.cables()];
        for (k, &i) in st.taut.iter().enumerate() {
            tensions[i] = st.lambda[k] * rho[i] * s.force;
        }
        let q = if st.q[0] < 0.0 { -st.q } else { st.q };
        // reported in the frame of the taut cables at their current lengths (rho is in the
        // frame's unit), as a solve at these lengths classifies the pose: no slack cable's
        // length enters it
        let taut_unit = taut_length_unit(st.taut.iter().map(|&i| rho[i]));
        Row {
            t: st.t,
            position: [p[0].re, p[1].re, p[2].re],
            quaternion: [q[0], q[1], q[2], q[3]],
            tensions,
            taut: st.taut.clone(),
            margin: self.margin_in(st, taut_unit),
            event: None,
            sample: None,
            other_stable: None,
        }
    }

    pub(super) fn sample_row(&mut self, st: &State, sample: usize, solve: Option<&[GroupResult]>) {
        let mut row = self.row(st);
        row.sample = Some(sample);
        if sample == 0 {
            row.event = Some(0);
        }
        if let Some(solve) = solve {
            let mut others = 0;
            for (g, e) in feasible(solve) {
                let eq = &solve[g].real[e];
                let rot = eq.rotation.map(|r| Matrix3::from_fn(|i, j| r[i][j]));
                let other = self.state_of(
                    st.t,
                    &solve[g].group,
                    eq.position,
                    rot,
                    &eq.tensions,
                    Some(&st.rotation()),
                );
                if pose_distance(
                    &other.x,
                    &other.rotation(),
                    &st.x,
                    &st.rotation(),
                    &self.frame,
                    &other.taut,
                ) > SAME_POSE
                {
                    others += 1;
                }
            }
            row.other_stable = Some(others);
        }
        self.rows.push(row);
    }
}

/// A landing this close (dimensionless) to the end of its branch is no jump.
pub(super) const LIMIT_POSE: f64 = 1e-3;

/// Distance (dimensionless) below which two poses are the same equilibrium.
pub const SAME_POSE: f64 = 1e-6;

/// Distance between two poses: of G, and of the platform anchors turned (for one taut
/// cable only G counts, the rotation about the cable being free).
pub(super) fn pose_distance(
    x1: &Vector3<f64>,
    r1: &Matrix3<f64>,
    x2: &Vector3<f64>,
    r2: &Matrix3<f64>,
    frame: &Frame,
    taut: &[usize],
) -> f64 {
    let mut d = (x1 - x2).norm();
    if taut.len() > 1 {
        for b in &frame.b {
            d = d.max(((r1 - r2) * b).norm());
        }
    }
    d
}
