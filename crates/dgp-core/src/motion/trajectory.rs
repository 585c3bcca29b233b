//! The cable lengths along time (piecewise linear between samples), where the tracking
//! starts, and the options of the tracking.

use crate::error::{DgpError, Result};
use crate::taut::SolveOptions;
use serde::{Deserialize, Serialize};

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
    pub(super) fn on_segment(&self, seg: usize, t: f64) -> (Vec<f64>, Vec<f64>) {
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
