//! Quasi-static motion: the equilibrium a platform follows while winches change the cable
//! lengths along a trajectory t_k, rho(t_k) (piecewise linear between the samples).
//!
//! The platform stays at a stable feasible equilibrium of its current taut set W and
//! follows it by real continuation in t (`system`: the engine's all-taut equations of W in
//! x, q, lambda): Euler predictor along the tangent J dz/dt = -dF/dt, Newton corrector, a
//! step size that halves on failure and doubles on success, and a step never longer than a
//! sample interval (every sample gets its row). After each step the event functions are
//! checked, and a sign change is located in t to ~1e-13 of the trajectory's span (Illinois'
//! regula falsi; bisection for folds, where the branch ends):
//! * `lambda_i` of a taut cable reaches 0: the cable goes slack, W -> W \ {i};
//! * `rho_k - |A_k - B_k|` of a slack cable reaches 0: it becomes taut, W -> W u {k};
//! * the stability margin (smallest reduced-Hessian eigenvalue, dimensionless as in
//!   `equilibria::stability`) reaches 0, or the corrector fails at the smallest step (the
//!   Jacobian of the all-taut system is singular): a fold, the platform jumps (`jump`).
//!
//! One taut cable is in closed form: A, B and G on the load line. The rotation about that
//! line is free (a neutral direction of the energy): the tracker keeps the rotation the
//! platform had when it came to hang from one cable, turned by the least rotation that keeps
//! B and G on the line. Its margin is the smallest reduced-Hessian eigenvalue apart from that
//! neutral one. A fully constrained pose (6 taut cables) has no free direction: margin NaN.
//!
//! Everything is computed in the dimensionless frame of the robot at t0 (`Robot::scaling`)
//! and scaled back; the margin is reported in the frame of a solve at the current lengths
//! (lengths over the mean current length of the taut cables, forces over |load|), so it
//! equals a solve's smallest eigenvalue and no slack cable's length enters it.

pub mod jump;
pub mod system;

use crate::equilibria::stability::{TautEquilibrium, NEUTRAL};
use crate::equilibria::taut_length_unit;
use crate::equilibria::{solve_equilibria, Flag, GroupResult};
use crate::error::{DgpError, Result};
use crate::robot::Robot;
use crate::taut::SolveOptions;
use nalgebra::{DVector, Matrix3, Rotation3, Vector3, Vector4};
use serde::{Deserialize, Serialize};
use system::{evaluate, quaternion, rotation, Frame};

/// Cable lengths at the sample times; piecewise linear in between.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Trajectory {
    pub t: Vec<f64>,
    /// lengths[k][i]: length of cable i at t[k].
    pub lengths: Vec<Vec<f64>>,
}

impl Trajectory {
    pub fn validate(&self, cables: usize) -> Result<()> {
        let bad = |m: String| Err(DgpError::InvalidOption(format!("trajectory: {m}")));
        if self.t.is_empty() {
            return bad("no samples".into());
        }
        if self.lengths.len() != self.t.len() {
            return bad(format!(
                "{} times but {} rows of lengths",
                self.t.len(),
                self.lengths.len()
            ));
        }
        for (k, (&t, row)) in self.t.iter().zip(&self.lengths).enumerate() {
            if !t.is_finite() {
                return bad(format!("sample {}: t is {t}", k + 1));
            }
            if k > 0 && t <= self.t[k - 1] {
                return bad(format!("sample {}: t = {t} does not increase", k + 1));
            }
            if row.len() != cables {
                return bad(format!("sample {}: {} lengths for {cables} cables", k + 1, row.len()));
            }
            if let Some(i) = row.iter().position(|r| !(r.is_finite() && *r > 0.0)) {
                return bad(format!(
                    "sample {}: length of cable {} is {}, it must be positive and finite",
                    k + 1,
                    i + 1,
                    row[i]
                ));
            }
        }
        Ok(())
    }

    /// Lengths and their rates on segment `seg` (samples seg, seg + 1) at time t.
    fn on_segment(&self, seg: usize, t: f64) -> (Vec<f64>, Vec<f64>) {
        if seg + 1 >= self.t.len() {
            return (self.lengths[seg].clone(), vec![0.0; self.lengths[seg].len()]);
        }
        let (t0, t1) = (self.t[seg], self.t[seg + 1]);
        let (r0, r1) = (&self.lengths[seg], &self.lengths[seg + 1]);
        let s = (t - t0) / (t1 - t0);
        let rho = r0.iter().zip(r1).map(|(a, b)| a + (b - a) * s).collect();
        let rate = r0.iter().zip(r1).map(|(a, b)| (b - a) / (t1 - t0)).collect();
        (rho, rate)
    }
}

/// Where the tracking starts.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Start {
    /// The stable feasible equilibrium of lowest potential energy -F.x_G at t0.
    LowestEnergy,
    /// Index into the configurations with nonnegative tensions of the solve at t0 (every
    /// group in order, flag >= 0: the list `dgpsolver solve` prints); it must be feasible.
    Index(usize),
    /// A pose (position of G, unit quaternion) and its taut cables (0-based), corrected to
    /// the nearest equilibrium of that group at t0.
    Pose {
        position: [f64; 3],
        quaternion: [f64; 4],
        taut: Vec<usize>,
    },
}

#[derive(Clone, Debug)]
pub struct TrackOptions {
    pub start: Start,
    /// Count the other stable feasible equilibria every `stride` samples (0: never).
    pub stride: usize,
    /// Options of the full solves (start, jumps, ambiguity counts).
    pub solve: SolveOptions,
    /// Largest predicted change of an unknown in one step (dimensionless).
    pub max_change: f64,
}

impl Default for TrackOptions {
    fn default() -> Self {
        TrackOptions {
            start: Start::LowestEnergy,
            stride: 0,
            solve: SolveOptions {
                certify: false,
                ..SolveOptions::default()
            },
            max_change: 0.02,
        }
    }
}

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

/// A state on the branch, dimensionless.
#[derive(Clone, Debug)]
struct State {
    t: f64,
    taut: Vec<usize>,
    x: Vector3<f64>,
    q: Vector4<f64>,
    /// lambda_i = tau_i / rho_i of the taut cables, in `taut` order.
    lambda: Vec<f64>,
}

impl State {
    fn z(&self) -> DVector<f64> {
        let mut z = DVector::zeros(7 + self.taut.len());
        z.fixed_rows_mut::<3>(0).copy_from(&self.x);
        z.fixed_rows_mut::<4>(3).copy_from(&self.q);
        for (k, l) in self.lambda.iter().enumerate() {
            z[7 + k] = *l;
        }
        z
    }

    fn with_z(&self, t: f64, z: &DVector<f64>) -> State {
        let q = Vector4::new(z[3], z[4], z[5], z[6]);
        State {
            t,
            taut: self.taut.clone(),
            x: Vector3::new(z[0], z[1], z[2]),
            q: q / q.norm(),
            lambda: z.rows(7, self.taut.len()).iter().copied().collect(),
        }
    }

    fn rotation(&self) -> Matrix3<f64> {
        rotation(&self.q)
    }
}

/// Relative size of the located event times, in the trajectory's span.
pub const EVENT_TOLERANCE: f64 = 1e-13;
/// Start of the descent after a fold: this far (dimensionless) along the unstable direction.
pub const JUMP_PERTURBATION: f64 = 1e-3;
/// Events at one time beyond this count stop the tracking (a cable that keeps going slack
/// and taut again at the same instant).
const MAX_EVENTS_AT_ONE_TIME: usize = 20;

/// An event function counts as crossed below -SLACK (dimensionless): a cable that has
/// just gone slack sits at its length up to rounding, and must not count as taut again.
const SLACK: f64 = 1e-13;

/// Which event function.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Which {
    Slack(usize),
    Taut(usize),
    Fold,
}

struct Tracker<'a> {
    robot: &'a Robot,
    frame: Frame,
    traj: &'a Trajectory,
    opts: &'a TrackOptions,
    rows: Vec<Row>,
    events: Vec<Event>,
    tol_t: f64,
}

/// Track the equilibrium of `robot` along `traj` (the robot's own lengths are not used).
pub fn track(robot: &Robot, traj: &Trajectory, opts: &TrackOptions) -> Result<TrackResult> {
    robot.validate()?;
    traj.validate(robot.cables())?;
    let at_start = Robot {
        lengths: traj.lengths[0].clone(),
        ..robot.clone()
    };
    at_start.validate()?;
    let span = traj.t[traj.t.len() - 1] - traj.t[0];
    let mut tracker = Tracker {
        robot: &at_start,
        frame: Frame::new(&at_start),
        traj,
        opts,
        rows: Vec::new(),
        events: Vec::new(),
        tol_t: EVENT_TOLERANCE * span.max(traj.t[0].abs()).max(f64::MIN_POSITIVE),
    };
    let solve = solve_equilibria(&at_start, None, &opts.solve)?;
    let stable: Vec<(usize, usize)> = feasible(&solve);
    let (state, note) = tracker.start(&solve, &stable)?;
    let stable_at_start = stable.len();
    tracker.event(&state, EventKind::Start, None, note, state.taut.clone(), None);
    tracker.sample_row(&state, 0, Some(&solve));
    let complete = tracker.run(state)?;
    Ok(TrackResult {
        rows: tracker.rows,
        events: tracker.events,
        stable_at_start,
        complete,
    })
}

/// (group index, equilibrium index) of every feasible equilibrium of a solve.
fn feasible(solve: &[GroupResult]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for (g, group) in solve.iter().enumerate() {
        for (e, eq) in group.real.iter().enumerate() {
            if eq.flag == Flag::Feasible {
                out.push((g, e));
            }
        }
    }
    out
}

fn taut_text(taut: &[usize]) -> String {
    taut.iter().map(|i| (i + 1).to_string()).collect::<Vec<_>>().join(",")
}

impl Tracker<'_> {
    fn lengths(&self, seg: usize, t: f64) -> (Vec<f64>, Vec<f64>) {
        let (rho, rate) = self.traj.on_segment(seg, t);
        (self.frame.scaled(&rho), self.frame.scaled(&rate))
    }

    /// Segment of time t (the last one whose start is <= t).
    fn segment(&self, t: f64) -> usize {
        let k = self.traj.t.partition_point(|&s| s <= t);
        k.saturating_sub(1).min(self.traj.t.len().saturating_sub(2))
    }

    fn user_robot(&self, t: f64) -> Robot {
        let (rho, _) = self.traj.on_segment(self.segment(t), t);
        Robot {
            lengths: rho,
            ..self.robot.clone()
        }
    }

    /// The state of a solve's equilibrium (user units) with the taut cables of its group.
    fn state_of(
        &self,
        t: f64,
        group: &[usize],
        position: [f64; 3],
        rot: Option<Matrix3<f64>>,
        tensions: &[f64],
        like: Option<&Matrix3<f64>>,
    ) -> State {
        let s = &self.frame.scaling;
        let x = Vector3::from(s.to_internal_point(position));
        let (rho, _) = self.lengths(self.segment(t), t);
        let lambda: Vec<f64> = group.iter().map(|&i| tensions[i] / s.force / rho[i]).collect();
        let rot = match rot {
            Some(r) => r,
            None => self.hang(group[0], like.copied().unwrap_or_else(Matrix3::identity)),
        };
        let mut st = State {
            t,
            taut: group.to_vec(),
            x,
            q: quaternion(&rot),
            lambda,
        };
        if group.len() == 1 {
            st = self.one_cable(&st, t);
        }
        st
    }

    /// The least rotation of `rot` that puts B_h above G on the load line.
    fn hang(&self, h: usize, rot: Matrix3<f64>) -> Matrix3<f64> {
        let arm = rot * self.frame.b[h];
        if arm.norm() == 0.0 {
            return rot;
        }
        let up = -self.frame.load.normalize();
        match Rotation3::rotation_between(&arm, &up) {
            Some(turn) => turn.into_inner() * rot,
            // arm pointing straight down: half a turn about any horizontal axis
            None => {
                Rotation3::from_axis_angle(
                    &nalgebra::Unit::new_normalize(any_perpendicular(&up)),
                    std::f64::consts::PI,
                )
                .into_inner()
                    * rot
            }
        }
    }

    /// One taut cable h at time t, keeping the rotation of `st` (turned onto the line).
    fn one_cable(&self, st: &State, t: f64) -> State {
        let h = st.taut[0];
        let (rho, _) = self.lengths(self.segment(t), t);
        let rot = self.hang(h, st.rotation());
        let down = self.frame.load.normalize();
        let x = self.frame.a[h] + down * rho[h] - rot * self.frame.b[h];
        State {
            t,
            taut: vec![h],
            x,
            q: quaternion(&rot),
            lambda: vec![1.0 / rho[h]],
        }
    }

    /// The start state and a sentence about it.
    fn start(&self, solve: &[GroupResult], stable: &[(usize, usize)]) -> Result<(State, String)> {
        let t0 = self.traj.t[0];
        let load = Vector3::from(self.robot.load);
        let energy = |&(g, e): &(usize, usize)| -load.dot(&Vector3::from(solve[g].real[e].position));
        let pick = |(g, e): (usize, usize), like: Option<&Matrix3<f64>>| {
            let eq = &solve[g].real[e];
            let rot = eq.rotation.map(|r| Matrix3::from_fn(|i, j| r[i][j]));
            self.state_of(t0, &solve[g].group, eq.position, rot, &eq.tensions, like)
        };
        match &self.opts.start {
            Start::LowestEnergy => {
                let best = stable.iter().copied().min_by(|a, b| energy(a).total_cmp(&energy(b)));
                let Some(best) = best else {
                    return Err(DgpError::InvalidOption(
                        "no stable feasible equilibrium at the trajectory's first lengths".into(),
                    ));
                };
                let st = pick(best, None);
                let note = if stable.len() > 1 {
                    format!(
                        "lowest potential energy of {} stable feasible equilibria, taut {}",
                        stable.len(),
                        taut_text(&st.taut)
                    )
                } else {
                    format!("the only stable feasible equilibrium, taut {}", taut_text(&st.taut))
                };
                Ok((st, note))
            }
            Start::Index(i) => {
                let listed: Vec<(usize, usize)> = solve
                    .iter()
                    .enumerate()
                    .flat_map(|(g, gr)| {
                        gr.real
                            .iter()
                            .enumerate()
                            .filter(|(_, e)| e.flag >= Flag::NonnegativeTensions)
                            .map(move |(e, _)| (g, e))
                    })
                    .collect();
                let Some(&(g, e)) = listed.get(*i) else {
                    return Err(DgpError::InvalidOption(format!("start configuration index {i} (conf {} of the solve's table): the solve at t0 has {} configurations with nonnegative tensions", i + 1, listed.len())));
                };
                if solve[g].real[e].flag != Flag::Feasible {
                    return Err(DgpError::InvalidOption(format!(
                        "start configuration index {i} (conf {} of the solve's table) is not stable and feasible",
                        i + 1
                    )));
                }
                let st = pick((g, e), None);
                Ok((
                    st.clone(),
                    format!(
                        "conf {} of the solve's table at t0, taut {}",
                        i + 1,
                        taut_text(&st.taut)
                    ),
                ))
            }
            Start::Pose {
                position,
                quaternion: q,
                taut,
            } => {
                let mut taut = taut.clone();
                taut.sort_unstable();
                taut.dedup();
                if taut.is_empty() || taut.iter().any(|&i| i >= self.robot.cables()) {
                    return Err(DgpError::InvalidOption("start pose: invalid taut cables".into()));
                }
                let qn = Vector4::from(*q);
                if qn.norm().is_nan() || qn.norm() <= 0.0 {
                    return Err(DgpError::InvalidOption("start pose: the quaternion is zero".into()));
                }
                let rot = rotation(&(qn / qn.norm()));
                let s = &self.frame.scaling;
                let x = Vector3::from(s.to_internal_point(*position));
                let guess = State {
                    t: t0,
                    taut: taut.clone(),
                    x,
                    q: quaternion(&rot),
                    lambda: vec![1.0 / taut.len() as f64; taut.len()],
                };
                let st = if taut.len() == 1 {
                    self.one_cable(&guess, t0)
                } else {
                    let guess = self.with_least_squares_tensions(guess);
                    self.newton(&guess, t0, 0, 30).ok_or_else(|| {
                        DgpError::InvalidOption("start pose: no equilibrium of its taut cables near it".into())
                    })?
                };
                if !(self.feasible_state(&st)) {
                    return Err(DgpError::InvalidOption(
                        "start pose: the equilibrium near it is not stable and feasible".into(),
                    ));
                }
                Ok((st.clone(), format!("given pose, taut {}", taut_text(&st.taut))))
            }
        }
    }

    /// Tensions that best balance the load at the pose (least squares), for a Newton start.
    fn with_least_squares_tensions(&self, mut st: State) -> State {
        let rot = st.rotation();
        let m = st.taut.len();
        let mut a = nalgebra::DMatrix::zeros(6, m);
        for (k, &i) in st.taut.iter().enumerate() {
            let bi = self.frame.anchor(i, &st.x, &rot);
            let d = self.frame.a[i] - bi;
            let moment = (bi - st.x).cross(&d);
            for r in 0..3 {
                a[(r, k)] = d[r];
                a[(3 + r, k)] = moment[r];
            }
        }
        let rhs = DVector::from_iterator(6, (-self.frame.load).iter().copied().chain([0.0; 3]));
        if let Ok(sol) = a.clone().svd(true, true).solve(&rhs, 1e-12) {
            st.lambda = sol.iter().copied().collect();
        }
        st
    }

    fn feasible_state(&self, st: &State) -> bool {
        let (v, _) = self.values(st);
        v.iter().all(|(_, value)| *value >= 0.0 || value.is_nan())
    }

    /// Newton's method for the all-taut system of st.taut at time t (on segment seg),
    /// from st itself.
    fn newton(&self, st: &State, t: f64, seg: usize, iterations: usize) -> Option<State> {
        let (rho, rate) = self.lengths(seg, t);
        let mut z = st.z();
        let mut last = f64::INFINITY;
        for it in 0..iterations {
            let (f, jac, _) = evaluate(&self.frame, &st.taut, &z, &rho, &rate);
            let dz = jac.lu().solve(&f)?;
            let size = dz.amax();
            if !size.is_finite() || (it >= 2 && size > 0.5 * last) {
                return None;
            }
            z -= dz;
            if size <= 1e-13 * (1.0 + z.amax()) {
                let (f, _, _) = evaluate(&self.frame, &st.taut, &z, &rho, &rate);
                return (f.amax() <= 1e-11).then(|| st.with_z(t, &z));
            }
            last = size;
        }
        None
    }

    /// dz/dt at st on segment seg.
    fn tangent(&self, st: &State, seg: usize) -> Option<DVector<f64>> {
        let (rho, rate) = self.lengths(seg, st.t);
        let (_, jac, ft) = evaluate(&self.frame, &st.taut, &st.z(), &rho, &rate);
        match jac.clone().lu().solve(&-&ft) {
            Some(dz) if dz.amax() <= 1e6 => Some(dz),
            // a singular point of the branch (a cable becoming taut where a neutral rotation
            // of one cable does not stretch it): the least-norm tangent, which leaves the
            // neutral direction alone
            _ => jac
                .svd(true, true)
                .solve(&-ft, 1e-9)
                .ok()
                .filter(|dz| dz.iter().all(|v| v.is_finite())),
        }
    }

    /// The state of the branch through `from` at time t: predictor and corrector (closed
    /// form for one cable). None when the corrector fails.
    fn advance(&self, from: &State, t: f64, seg: usize) -> Option<State> {
        if from.taut.len() == 1 {
            return Some(self.one_cable(from, t));
        }
        let tangent = self.tangent(from, seg)?;
        let z = from.z() + tangent * (t - from.t);
        let guess = from.with_z(t, &z);
        let out = self.newton(&guess, t, seg, 8)?;
        // a corrector that moves far beyond the predictor has left the branch
        let moved = (out.z() - from.z()).amax();
        (moved <= 4.0 * self.opts.max_change).then_some(out)
    }

    /// Reduced-Hessian eigenvalues of a state (dimensionless, the unit of the frame), with
    /// the tangent basis, so that the eigenvectors can be mapped to (u, phi).
    fn hessian(&self, st: &State) -> (Vec<f64>, nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
        self.hessian_in(st, 1.0)
    }

    /// The same in the frame whose length unit is k times the frame's: lengths divided by k,
    /// tensions per length multiplied by k.
    fn hessian_in(&self, st: &State, k: f64) -> (Vec<f64>, nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
        let a: Vec<Vector3<f64>> = st.taut.iter().map(|&i| self.frame.a[i] / k).collect();
        let b: Vec<Vector3<f64>> = st.taut.iter().map(|&i| self.frame.b[i] / k).collect();
        let lambda: Vec<f64> = st.lambda.iter().map(|l| l * k).collect();
        let eq = TautEquilibrium {
            x: st.x / k,
            rotation: st.rotation(),
            a: &a,
            b: &b,
            lambda: &lambda,
        };
        let basis = eq.tangent_basis();
        if basis.ncols() == 0 {
            return (Vec::new(), basis, nalgebra::DMatrix::zeros(0, 0));
        }
        let h = nalgebra::DMatrix::from_fn(6, 6, |r, c| eq.hessian()[(r, c)]);
        let reduced = basis.transpose() * h * &basis;
        let sym = (&reduced + reduced.transpose()) * 0.5;
        let eig = nalgebra::SymmetricEigen::new(sym);
        (eig.eigenvalues.iter().copied().collect(), basis, eig.eigenvectors)
    }

    /// Smallest reduced-Hessian eigenvalue in the frame's unit, without the neutral
    /// rotation about the cable line of one taut cable; NaN when there is no free direction.
    fn margin(&self, st: &State) -> f64 {
        self.margin_in(st, 1.0)
    }

    /// The margin in the frame whose length unit is k times the frame's (`hessian_in`).
    fn margin_in(&self, st: &State, k: f64) -> f64 {
        let (values, _, _) = self.hessian_in(st, k);
        let size = values.iter().fold(1.0_f64, |a, &b| a.max(b.abs()));
        let free = values
            .iter()
            .copied()
            .filter(|v| st.taut.len() > 1 || v.abs() > NEUTRAL * size);
        free.fold(f64::NAN, f64::min)
    }

    /// The event functions, each positive while nothing happens, and the margin.
    fn values(&self, st: &State) -> (Vec<(Which, f64)>, f64) {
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
    fn value(&self, st: &State, which: Which) -> f64 {
        self.values(st)
            .0
            .iter()
            .find(|(w, _)| *w == which)
            .map_or(f64::NAN, |(_, v)| *v + SLACK)
    }

    /// Follow the branch from `state` to the end of the trajectory; false when it stopped
    /// early (no feasible equilibrium left).
    fn run(&mut self, mut state: State) -> Result<bool> {
        let last = self.traj.t.len() - 1;
        let mut same_time = (state.t, 0usize);
        let mut previous: Option<State> = None;
        for seg in 0..last {
            let t_end = self.traj.t[seg + 1];
            let mut h = t_end - state.t;
            while state.t < t_end {
                let mut t_try = (state.t + h).min(t_end);
                // no step longer than max_change in any unknown
                if state.taut.len() > 1 {
                    if let Some(tangent) = self.tangent(&state, seg) {
                        let speed = tangent.amax();
                        if speed * (t_try - state.t) > self.opts.max_change {
                            t_try = state.t + self.opts.max_change / speed;
                        }
                    }
                }
                let before = self.values(&state).0;
                let next = self.advance(&state, t_try, seg);
                let crossing = next.as_ref().map(|n| {
                    let after = self.values(n).0;
                    before
                        .iter()
                        .filter(|(w, v)| *v >= -SLACK && after.iter().any(|(w2, v2)| w2 == w && *v2 < -SLACK))
                        .map(|(w, _)| *w)
                        .collect::<Vec<_>>()
                });
                match (next, crossing) {
                    (Some(next), Some(crossing)) if crossing.is_empty() => {
                        let step = t_try - state.t;
                        previous = Some(state);
                        state = next;
                        h = (2.0 * step).min(t_end - self.traj.t[seg]);
                    }
                    (Some(_), Some(crossing)) => {
                        // the earliest of the events in this step
                        let mut first: Option<(State, Which)> = None;
                        for which in crossing {
                            let at = self.locate(&state, t_try, seg, which);
                            if first.as_ref().is_none_or(|(s, _)| at.t < s.t) {
                                first = Some((at, which));
                            }
                        }
                        let (at, which) = first.expect("a crossing was found");
                        if (at.t - same_time.0).abs() <= self.tol_t {
                            same_time.1 += 1;
                        } else {
                            same_time = (at.t, 1);
                        }
                        if same_time.1 > MAX_EVENTS_AT_ONE_TIME {
                            self.lost(&at, "the taut set keeps changing at one instant".into());
                            return Ok(false);
                        }
                        let motion = if at.t > state.t {
                            Some(&state)
                        } else {
                            previous.as_ref()
                        };
                        let motion = motion.map(|s| (s.x, s.q));
                        match self.handle(at, which, seg, motion)? {
                            Some(s) => state = s,
                            None => return Ok(false),
                        }
                        h = (t_end - state.t).max(0.0);
                    }
                    _ => {
                        h *= 0.5;
                        if h <= self.tol_t {
                            // the branch ends here: a singular Jacobian, a fold
                            same_time.1 += 1;
                            if same_time.1 > MAX_EVENTS_AT_ONE_TIME {
                                self.lost(&state, "the branch ends again at the landing point".into());
                                return Ok(false);
                            }
                            let motion = previous.as_ref().map(|s| (s.x, s.q));
                            match self.handle(state.clone(), Which::Fold, seg, motion)? {
                                Some(s) => state = s,
                                None => return Ok(false),
                            }
                            h = (t_end - state.t).max(0.0);
                        }
                    }
                }
            }
            let solve = (self.opts.stride > 0 && (seg + 1) % self.opts.stride == 0)
                .then(|| solve_equilibria(&self.user_robot(t_end), None, &self.opts.solve))
                .transpose()?;
            state.t = t_end;
            self.sample_row(&state, seg + 1, solve.as_deref());
        }
        let end = self.rows.len() - 1;
        let note = format!("end of the trajectory, taut {}", taut_text(&state.taut));
        self.event(&state, EventKind::End, None, note, state.taut.clone(), None);
        self.rows[end].event = Some(self.events.len() - 1);
        Ok(true)
    }

    /// The state at the event `which` between `from` (before it) and t_b (after it).
    fn locate(&self, from: &State, t_b: f64, seg: usize, which: Which) -> State {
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
    fn handle(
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
    fn jump(&mut self, at: State, seg: usize, previous: Option<(Vector3<f64>, Vector4<f64>)>) -> Result<Option<State>> {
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
                let q = quaternion(&best.rotation);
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
    fn unstable_direction(&self, st: &State, previous: Option<(Vector3<f64>, Vector4<f64>)>) -> nalgebra::Vector6<f64> {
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
            let turn = Rotation3::from_matrix_unchecked(st.rotation() * rotation(&q_prev).transpose());
            let phi = turn.scaled_axis();
            let motion = nalgebra::Vector6::new(u[0], u[1], u[2], phi[0], phi[1], phi[2]);
            if v.dot(&motion) < 0.0 {
                v = -v;
            }
        }
        v / v.norm()
    }

    fn lost(&mut self, at: &State, why: String) {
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
    fn event(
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

    fn row(&self, st: &State) -> Row {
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

    fn sample_row(&mut self, st: &State, sample: usize, solve: Option<&[GroupResult]>) {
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
const LIMIT_POSE: f64 = 1e-3;

/// Distance (dimensionless) below which two poses are the same equilibrium.
pub const SAME_POSE: f64 = 1e-6;

/// Distance between two poses: of G, and of the platform anchors turned (for one taut
/// cable only G counts, the rotation about the cable being free).
fn pose_distance(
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

fn any_perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let trial = if v[0].abs() < 0.9 * v.norm() {
        Vector3::x()
    } else {
        Vector3::y()
    };
    v.cross(&trial)
}
