//! continuation: numerical continuation for parametrised square polynomial systems.
//!
//! Layers, each using only those above it:
//! * `numbers`: the rings one formula is evaluated on (complex doubles, truncated power
//!   series, double-double numbers and their duals); `linalg`: small LU factorisations;
//!   `newton`: Newton's method and its stopping rules, for any of these arithmetics.
//! * `system`: the `System` trait, a parametrised system in projective form written once
//!   over any ring, from which residuals, Jacobians, parameter derivatives, path series and
//!   double-double evaluations follow; `expansion`: its generic path series.
//! * `tracker`: predictor-corrector path tracking (Pade or Runge-Kutta predictor, step
//!   control, double-double residuals where double precision runs out); `precision`:
//!   Newton's method in double-double arithmetic throughout.
//! * `endpoints`: symmetries, distances, realness and sets of distinct solutions.
//! * `parameter_homotopy`: the homotopy between two parameter points in projective
//!   coordinates and the end game of a path; `harvest`: solving at a target from a complete
//!   start set, with re-tracking rounds and conjugate completion; `monodromy`: complete
//!   solution sets from a few solutions; `start_data`: their stored form; `progress`: the
//!   cancel flag and path counts that another thread sees and sets during a solve.
//! * `endgame`: the Cauchy end game of a path at a special target; `solve`: every path of a
//!   complete start set tracked to its end at such a target and its end classified (finite
//!   with multiplicity, at infinity, on a set of positive dimension, failed).

pub mod certify;
pub mod clusters;
pub mod endgame;
pub mod endpoints;
pub mod expansion;
pub mod harvest;
pub mod linalg;
pub mod monodromy;
pub mod multiplicity;
pub mod newton;
pub mod numbers;
pub mod parameter_homotopy;
pub mod precision;
pub mod progress;
pub mod solve;
pub mod start_data;
pub mod system;
pub mod trace;
pub mod tracker;
