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
//!
//! `trajectory`: the lengths along time, the start and the options; `tracker`: the branch
//! followed step by step; `events`: the event functions, their location in t, the folds and
//! the timeline's rows.

mod events;
pub mod jump;
pub mod system;
mod tracker;
mod trajectory;

pub use events::{Event, EventKind, Fold, Row, TrackResult, EVENT_TOLERANCE, JUMP_PERTURBATION, SAME_POSE};
pub use tracker::track;
pub use trajectory::{Start, TrackOptions, Trajectory};
