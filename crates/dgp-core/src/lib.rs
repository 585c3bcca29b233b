//! dgp-core: every equilibrium of an under-constrained cable-driven parallel robot.
//!
//! Built on the generic continuation engine (crate `continuation`: systems, tracker,
//! precision, end points, parameter homotopy, monodromy). Layers, each using only those
//! above it:
//! * `robot`, `error`: the robot as the user gives it, its dimensionless frame, the errors.
//! * `model`: the all-taut polynomial system (equations, Jacobians, the path expansion of
//!   the tracker's inner loop), the engine's `System` on it (`model::system::TautCables`),
//!   the q ~ -q symmetry of poses (`model::pose`), and what taut, igp and motion share: the
//!   rotations, quaternions and cross products (`model::geometry`), random robots and seed
//!   pairs (`model::random`), and the entrywise parameter structs (`model::entries`).
//! * `taut`: one group of taut cables solved: stored start systems, parameter homotopy with
//!   re-tracking, the from-scratch solve by monodromy, start systems adapted to a family,
//!   and the groups of special robots solved to the end (`taut::special`).
//! * `equilibria`: every group of taut cables of a robot, classified (admissibility,
//!   tension signs, stability from the reduced Hessian).
//! * `igp`: the inverse problems, their polynomial families as `System`s of the same engine.
//! * `motion`: the equilibrium followed along a trajectory of the cable lengths.
//! * `realsearch`: robots with many real equilibria; `sampling`: the robots of design studies.
//!
//! The top-level modules import each other without a cycle (`tests/python/test_rust_layout.py`).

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
