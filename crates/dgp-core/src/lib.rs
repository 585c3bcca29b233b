//! dgp-core: every equilibrium of an under-constrained cable-driven parallel robot.
//!
//! Built on the generic continuation engine (crate `continuation`: systems, tracker,
//! precision, end points, parameter homotopy, monodromy). Layers, each using only those
//! above it:
//! * `robot`, `error`: the robot as the user gives it, its dimensionless frame, the errors.
//! * `model`: the all-taut polynomial system (equations, Jacobians, the path expansion of
//!   the tracker's inner loop), the engine's `System` on it (`model::system::TautCables`),
//!   and the q ~ -q symmetry of poses (`model::pose`).
//! * `taut`: one group of taut cables solved: stored start systems, parameter homotopy with
//!   re-tracking, the from-scratch solve by monodromy, start systems adapted to a family,
//!   and the groups of special robots solved to the end (`taut::special`).
//! * `equilibria`: every group of taut cables of a robot, classified (admissibility,
//!   tension signs, stability from the reduced Hessian).
//! * `igp`: the inverse problems, their polynomial families as `System`s of the same engine.
//! * `realsearch`: robots with many real equilibria; `sampling`: the robots of design studies.

pub mod equilibria;
pub mod error;
pub mod igp;
pub mod model;
pub mod motion;
pub mod realsearch;
pub mod robot;
pub mod sampling;
pub mod taut;

pub use error::{DgpError, Result};
pub use robot::Robot;
