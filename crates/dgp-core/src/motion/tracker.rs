//! The branch followed step by step: the start, Euler predictor and Newton corrector in t
//! with step-size control, one taut cable in closed form, and the stability margin.

use super::events::{Event, EventKind, Row, TrackResult, Which, EVENT_TOLERANCE, MAX_EVENTS_AT_ONE_TIME, SLACK};
use super::system::{evaluate, Frame};
use super::trajectory::{Start, TrackOptions, Trajectory};
use crate::equilibria::stability::{TautEquilibrium, NEUTRAL};
use crate::equilibria::{solve_equilibria, Flag, GroupResult};
use crate::error::{DgpError, Result};
use crate::model::geometry::{any_perpendicular, real_quaternion, real_rotation};
use crate::robot::Robot;
use continuation::newton::{newton, Measure, Rules};
use nalgebra::{DVector, Matrix3, Rotation3, Vector3, Vector4};

/// A state on the branch, dimensionless.
#[derive(Clone, Debug)]
pub(super) struct State {
    pub(super) t: f64,
    pub(super) taut: Vec<usize>,
    pub(super) x: Vector3<f64>,
    pub(super) q: Vector4<f64>,
    /// lambda_i = tau_i / rho_i of the taut cables, in `taut` order.
    pub(super) lambda: Vec<f64>,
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

    pub(super) fn rotation(&self) -> Matrix3<f64> {
        real_rotation(&self.q)
    }
}

pub(super) struct Tracker<'a> {
    pub(super) robot: &'a Robot,
    pub(super) frame: Frame,
    pub(super) traj: &'a Trajectory,
    pub(super) opts: &'a TrackOptions,
    pub(super) rows: Vec<Row>,
    pub(super) events: Vec<Event>,
    pub(super) tol_t: f64,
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
pub(super) fn feasible(solve: &[GroupResult]) -> Vec<(usize, usize)> {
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

pub(super) fn taut_text(taut: &[usize]) -> String {
    taut.iter().map(|i| (i + 1).to_string()).collect::<Vec<_>>().join(",")
}

impl Tracker<'_> {
    pub(super) fn lengths(&self, seg: usize, t: f64) -> (Vec<f64>, Vec<f64>) {
        let (rho, rate) = self.traj.on_segment(seg, t);
        (self.frame.scaled(&rho), self.frame.scaled(&rate))
    }

    /// Segment of time t (the last one whose start is <= t).
    pub(super) fn segment(&self, t: f64) -> usize {
        let k = self.traj.t.partition_point(|&s| s <= t);
        k.saturating_sub(1).min(self.traj.t.len().saturating_sub(2))
    }

    pub(super) fn user_robot(&self, t: f64) -> Robot {
        let (rho, _) = self.traj.on_segment(self.segment(t), t);
        Robot {
            lengths: rho,
            ..self.robot.clone()
        }
    }

    /// The state of a solve's equilibrium (user units) with the taut cables of its group.
    pub(super) fn state_of(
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
            q: real_quaternion(&rot),
            lambda,
        };
        if group.len() == 1 {
            st = self.one_cable(&st, t);
        }
        st
    }

    /// The least rotation of `rot` that puts B_h above G on the load line.
    pub(super) fn hang(&self, h: usize, rot: Matrix3<f64>) -> Matrix3<f64> {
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
    pub(super) fn one_cable(&self, st: &State, t: f64) -> State {
        let h = st.taut[0];
        let (rho, _) = self.lengths(self.segment(t), t);
        let rot = self.hang(h, st.rotation());
        let down = self.frame.load.normalize();
        let x = self.frame.a[h] + down * rho[h] - rot * self.frame.b[h];
        State {
            t,
            taut: vec![h],
            x,
            q: real_quaternion(&rot),
            lambda: vec![1.0 / rho[h]],
        }
    }

    /// The start state and a sentence about it.
    pub(super) fn start(&self, solve: &[GroupResult], stable: &[(usize, usize)]) -> Result<(State, String)> {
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
                let rot = real_rotation(&(qn / qn.norm()));
                let s = &self.frame.scaling;
                let x = Vector3::from(s.to_internal_point(*position));
                let guess = State {
                    t: t0,
                    taut: taut.clone(),
                    x,
                    q: real_quaternion(&rot),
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
    pub(super) fn with_least_squares_tensions(&self, mut st: State) -> State {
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

    pub(super) fn feasible_state(&self, st: &State) -> bool {
        let (v, _) = self.values(st);
        v.iter().all(|(_, value)| *value >= 0.0 || value.is_nan())
    }

    /// Newton's method for the all-taut system of st.taut at time t (on segment seg),
    /// from st itself.
    pub(super) fn newton(&self, st: &State, t: f64, seg: usize, iterations: usize) -> Option<State> {
        let (rho, rate) = self.lengths(seg, t);
        // from the third update on each must halve at least
        let rules = Rules {
            contraction: Some(0.5),
            contraction_from: 3,
            ..Rules::plain(iterations, 1e-13, Measure::Mixed)
        };
        let z = newton(st.z(), &rules, |z| {
            let (f, jac, _) = evaluate(&self.frame, &st.taut, z, &rho, &rate);
            jac.lu().solve(&f).map(|dz| -dz)
        })
        .converged_point()?;
        let (f, _, _) = evaluate(&self.frame, &st.taut, &z, &rho, &rate);
        (f.amax() <= 1e-11).then(|| st.with_z(t, &z))
    }

    /// dz/dt at st on segment seg.
    pub(super) fn tangent(&self, st: &State, seg: usize) -> Option<DVector<f64>> {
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
    pub(super) fn advance(&self, from: &State, t: f64, seg: usize) -> Option<State> {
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
    pub(super) fn hessian(&self, st: &State) -> (Vec<f64>, nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
        self.hessian_in(st, 1.0)
    }

    /// The same in the frame whose length unit is k times the frame's: lengths divided by k,
    /// tensions per length multiplied by k.
    pub(super) fn hessian_in(&self, st: &State, k: f64) -> (Vec<f64>, nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
        let a: Vec<Vector3<f64>> = st.taut.iter().map(|&i| self.frame.a[i] / k).collect();
        let b: Vec<Vector3<f64>> = st.taut.iter().map(|&i| self.frame.b[i] / k).collect();
        let lambda: Vec<f64> = st.lambda.iter().map(|l| l * k).collect();
        let eq = TautEquilibrium {
            x: st.x / k,
            rotation: st.rotation(),
            a: &a,
            b: &b,
            lambda: &lambda,
            arm: Vector3::zeros(),
            load: Vector3::zeros(),
        };
        let Some((basis, reduced)) = eq.reduced_hessian() else {
            return (
                Vec::new(),
                nalgebra::DMatrix::zeros(6, 0),
                nalgebra::DMatrix::zeros(0, 0),
            );
        };
        let eig = nalgebra::SymmetricEigen::new(reduced);
        (eig.eigenvalues.iter().copied().collect(), basis, eig.eigenvectors)
    }

    /// Smallest reduced-Hessian eigenvalue in the frame's unit, without the neutral
    /// rotation about the cable line of one taut cable; NaN when there is no free direction.
    pub(super) fn margin(&self, st: &State) -> f64 {
        self.margin_in(st, 1.0)
    }

    /// The margin in the frame whose length unit is k times the frame's (`hessian_in`).
    pub(super) fn margin_in(&self, st: &State, k: f64) -> f64 {
        let (values, _, _) = self.hessian_in(st, k);
        let size = values.iter().fold(1.0_f64, |a, &b| a.max(b.abs()));
        let free = values
            .iter()
            .copied()
            .filter(|v| st.taut.len() > 1 || v.abs() > NEUTRAL * size);
        free.fold(f64::NAN, f64::min)
    }

    /// Follow the branch from `state` to the end of the trajectory; false when it stopped
    /// early (no feasible equilibrium left).
    pub(super) fn run(&mut self, mut state: State) -> Result<bool> {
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
}
