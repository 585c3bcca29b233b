//! dgp-core: every equilibrium of an under-constrained cable-driven parallel robot.
//!
//! Layout: `model` (the polynomial system and its Jacobians), `expansion` (its power series
//! along a path), `tracker` (predictor-corrector path tracking, with `extended` double-double
//! residuals where double precision runs out), `homotopy` (parameter homotopy), `monodromy` (solving from scratch and the
//! start systems), `solve` (a robot's all-taut subproblems, with retries and reporting),
//! `equilibria` and `stability` (every group of taut cables, classified), `family` and `igp`
//! (generic homotopy tools and the inverse problems on them).

pub mod endpoints;
pub mod equilibria;
pub mod error;
pub mod expansion;
pub mod extended;
pub mod extended_newton;
pub mod family;
pub mod homotopy;
pub mod igp;
pub mod linalg;
pub mod model;
pub mod monodromy;
pub mod realsearch;
pub mod robot;
pub mod sampling;
pub mod series;
pub mod solve;
pub mod stability;
pub mod start_systems;
pub mod tracker;

pub use error::{DgpError, Result};
pub use robot::Robot;
