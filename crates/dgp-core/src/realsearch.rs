//! Moving a robot's parameters so that its DGP has more real solutions (Dietmaier's algorithm,
//! thesis sections 2.3 and 4.3): the reduced parameterisation of section 4.3.1, the
//! sensitivities dz/dP of every solution, and Newton re-solves at updated parameters.
//!
//! Reduced frame (section 4.3.1): A_1 at the origin, A_2 in the xz-plane, the load
//! (0, 0, 1) along z; the platform frame at B_1 with B_2 on its x-axis and B_3 in its
//! xy-plane; lengths scaled so that rho_1 = 1. The parameter vector (4.54) is
//!   P = (rho_2..rho_m, a_21, a_23, a_3, .., a_m, b_21, b_31, b_32, b_4, .., b_m, g),
//! 7m - 8 numbers for m >= 3 (7 for m = 2). The unknowns z = (x, q, lambda) are those of
//! `model`, in this frame (x is the position of G); the pose part is (x, q).

use crate::error::{DgpError, Result};
use crate::model::pose::{canonical, is_real, pose_distance};
use crate::model::{self, Params, Vec3};
use crate::robot::Robot;
use continuation::linalg;
use continuation::newton::{self as iteration, Code, Measure, Rules};
use continuation::tracker::ROUNDING_UPDATE;
use nalgebra::{DMatrix, SVector};
use num_complex::Complex64 as C;
use rayon::prelude::*;

/// Number of pose coordinates (x, q) at the front of a solution vector.
pub const POSE_LEN: usize = 7;

/// What one reduced parameter is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    /// rho_i (i >= 1, 0-based).
    Length(usize),
    /// Coordinate c of A_i.
    Base(usize, usize),
    /// Coordinate c of B_i in the platform frame.
    Platform(usize, usize),
    /// Coordinate c of G in the platform frame.
    LoadPoint(usize),
}

fn slots(m: usize) -> Vec<Slot> {
    let mut s: Vec<Slot> = (1..m).map(Slot::Length).collect();
    s.push(Slot::Base(1, 0));
    s.push(Slot::Base(1, 2));
    for i in 2..m {
        s.extend((0..3).map(|c| Slot::Base(i, c)));
    }
    s.push(Slot::Platform(1, 0));
    if m >= 3 {
        s.push(Slot::Platform(2, 0));
        s.push(Slot::Platform(2, 1));
    }
    for i in 3..m {
        s.extend((0..3).map(|c| Slot::Platform(i, c)));
    }
    s.extend((0..3).map(Slot::LoadPoint));
    s
}

/// Length of the reduced parameter vector of an m-cable robot (2 <= m <= 6).
pub fn parameter_count(m: usize) -> usize {
    slots(m).len()
}

fn check(m: usize, p: &[f64]) -> Result<()> {
    if !(2..=6).contains(&m) {
        return Err(DgpError::InvalidGroup(format!("{m} cables: the search handles 2 to 6")));
    }
    let n = parameter_count(m);
    if p.len() != n {
        return Err(DgpError::InvalidRobot(format!(
            "{} reduced parameters given, {m} cables need {n}",
            p.len()
        )));
    }
    if p.iter().any(|v| !v.is_finite()) {
        return Err(DgpError::InvalidRobot("a reduced parameter is not finite".into()));
    }
    Ok(())
}

/// The robot of reduced parameters `p`, in the reduced frame (lengths in units of rho_1,
/// unit load along z). `solve_group` on it reports solutions in the same frame as the search.
pub fn robot(m: usize, p: &[f64]) -> Result<Robot> {
    check(m, p)?;
    let mut r = Robot {
        a: vec![[0.0; 3]; m],
        b: vec![[0.0; 3]; m],
        g: [0.0; 3],
        load: [0.0, 0.0, 1.0],
        lengths: vec![1.0; m],
    };
    for (slot, &v) in slots(m).iter().zip(p) {
        match *slot {
            Slot::Length(i) => r.lengths[i] = v,
            Slot::Base(i, c) => r.a[i][c] = v,
            Slot::Platform(i, c) => r.b[i][c] = v,
            Slot::LoadPoint(c) => r.g[c] = v,
        }
    }
    r.validate_distinct_anchors()?;
    Ok(r)
}

/// The model's parameters (no further scaling) of the robot of `p`.
fn params<const M: usize>(p: &[f64]) -> Result<Params<M>> {
    let r = robot(M, p)?;
    let v = |u: [f64; 3]| Vec3::new(C::from(u[0]), C::from(u[1]), C::from(u[2]));
    Ok(Params {
        a: std::array::from_fn(|i| v(r.a[i])),
        b: std::array::from_fn(|i| v(std::array::from_fn(|c| r.b[i][c] - r.g[c]))),
        load: v(r.load),
        r: std::array::from_fn(|i| C::from(r.lengths[i] * r.lengths[i])),
        arm: Vec3::zeros(),
    })
}

/// d(model parameters)/dP_k for every search parameter P_k, as model parameter directions.
fn slot_directions<const M: usize>(p: &[f64]) -> Vec<Params<M>> {
    slots(M)
        .iter()
        .enumerate()
        .map(|(k, slot)| {
            let mut d = vec![C::new(0.0, 0.0); Params::<M>::LEN];
            match *slot {
                Slot::Length(i) => d[6 * M + 3 + i] = C::from(2.0 * p[k]),
                Slot::Base(i, c) => d[3 * i + c] = C::from(1.0),
                Slot::Platform(i, c) => d[3 * M + 3 * i + c] = C::from(1.0),
                // b enters the model as B_i - G
                Slot::LoadPoint(c) => (0..M).for_each(|i| d[3 * M + 3 * i + c] = C::from(-1.0)),
            }
            Params::from_flat(&d)
        })
        .collect()
}

fn to_vector<const N: usize>(z: &[C]) -> Result<SVector<C, N>> {
    if z.len() != N {
        return Err(DgpError::InvalidRobot(format!(
            "a solution vector has {} entries, {N} expected",
            z.len()
        )));
    }
    Ok(SVector::<C, N>::from_column_slice(z))
}

macro_rules! dispatch {
    ($m:expr, $f:ident ( $($arg:expr),* )) => {
        match $m {
            2 => $f::<2, 9>($($arg),*),
            3 => $f::<3, 10>($($arg),*),
            4 => $f::<4, 11>($($arg),*),
            5 => $f::<5, 12>($($arg),*),
            6 => $f::<6, 13>($($arg),*),
            m => Err(DgpError::InvalidGroup(format!("{m} cables: the search handles 2 to 6"))),
        }
    };
}

/// dz/dP = -F_z^{-1} F_P at every solution of `zs` (each N = 7 + m long): N x len(P) each.
/// Errors when a solution's Jacobian is singular (a double root).
pub fn sensitivities(m: usize, p: &[f64], zs: &[Vec<C>]) -> Result<Vec<DMatrix<C>>> {
    check(m, p)?;
    dispatch!(m, sensitivities_m(p, zs))
}

fn sensitivities_m<const M: usize, const N: usize>(p: &[f64], zs: &[Vec<C>]) -> Result<Vec<DMatrix<C>>> {
    let params = params::<M>(p)?;
    // one model derivative along each search parameter's direction
    let directions = slot_directions::<M>(p);
    zs.par_iter()
        .enumerate()
        .map(|(h, z)| {
            let z = to_vector::<N>(z)?;
            let (_, fz) = model::residual_and_jacobian::<M, N>(&z, &params);
            let lu = linalg::Lu::new(fz)
                .ok_or_else(|| DgpError::InvalidRobot(format!("solution {h}: singular Jacobian")))?;
            let mut dz = DMatrix::<C>::zeros(N, directions.len());
            for (k, d) in directions.iter().enumerate() {
                dz.set_column(k, &lu.solve(&-model::parameter_derivative::<M, N>(&z, &params, d)));
            }
            Ok(dz)
        })
        .collect()
}

/// Outcome of Newton's method at one point.
#[derive(Clone, Debug)]
pub struct NewtonPoint {
    /// The last iterate, q of canonical sign.
    pub z: Vec<C>,
    /// Relative residual (`model::relative_residual`) below 1e-8 and last update below 1e-8.
    pub converged: bool,
    pub is_real: bool,
    pub residual: f64,
    /// Relative size of the last Newton update.
    pub update: f64,
}

/// Newton's method from every start point at the parameters `p`.
pub fn newton(m: usize, p: &[f64], starts: &[Vec<C>]) -> Result<Vec<NewtonPoint>> {
    check(m, p)?;
    dispatch!(m, newton_m(p, starts))
}

const NEWTON_ITERATIONS: usize = 30;
// Huge solutions (|z| ~ 1e4, near infinity) reach only ~1e-9 in double precision.
const CONVERGED_RESIDUAL: f64 = 1e-8;
/// A converged point is also a fixed point of Newton's method: its last update is below
/// this (relative). Near a complex pair that has almost merged the residual is flat, and
/// real points a few 1e-6 from the pair have residuals below 1e-10 while Newton's updates
/// there stay at ~5e-6; the search had counted such points as two real solutions. Genuine
/// solutions end with updates of 1e-10 or less.
const CONVERGED_UPDATE: f64 = 1e-8;

fn converged(residual: f64, update: f64) -> bool {
    residual <= CONVERGED_RESIDUAL && update <= CONVERGED_UPDATE
}

/// Newton's method from z: the last iterate, its relative residual and the relative size of
/// the last update (infinite when the Jacobian was singular or the update not finite).
fn newton_one<const M: usize, const N: usize>(params: &Params<M>, z: SVector<C, N>) -> (SVector<C, N>, f64, f64) {
    // updates that stop contracting at rounding end it too
    let rules = Rules {
        noise_floor: ROUNDING_UPDATE,
        ..Rules::plain(NEWTON_ITERATIONS, 1e-15, Measure::Mixed)
    };
    let outcome = iteration::newton(z, &rules, |z| {
        let (f, jac) = model::residual_and_jacobian::<M, N>(z, params);
        linalg::solve(jac, &(-f))
    });
    let update = match outcome.code {
        Code::Singular | Code::NotFinite => f64::INFINITY,
        _ => outcome.last_update,
    };
    let z = outcome.point;
    let residual = model::relative_residual::<M, N>(&z, params);
    (z, if residual.is_finite() { residual } else { f64::INFINITY }, update)
}

/// Below this magnitude a real or imaginary part is set to zero. Newton's method at a real
/// robot squares the imaginary parts of a real solution at every iteration, and the search
/// applies it to the same solutions at every step: within a few dozen steps they were
/// subnormal numbers (below 1e-308), on which every arithmetic operation is many times slower
/// (the sensitivities took 26 ms instead of 3 ms for m = 4).
const NEGLIGIBLE: f64 = 1e-150;

fn flush_negligible(c: C) -> C {
    let flush = |v: f64| if v.abs() < NEGLIGIBLE { 0.0 } else { v };
    C::new(flush(c.re), flush(c.im))
}

fn newton_m<const M: usize, const N: usize>(p: &[f64], starts: &[Vec<C>]) -> Result<Vec<NewtonPoint>> {
    let params = params::<M>(p)?;
    starts
        .par_iter()
        .map(|s| {
            let (z, residual, update) = newton_one::<M, N>(&params, to_vector::<N>(s)?);
            let z = canonical(&z.map(flush_negligible));
            Ok(NewtonPoint {
                z: z.iter().copied().collect(),
                converged: converged(residual, update),
                is_real: is_real(&z),
                residual,
                update,
            })
        })
        .collect()
}

/// Two distinct real solutions near a pair of complex-conjugate solutions that have (almost)
/// merged: Newton's method in real arithmetic from Re(z) +- t v, v the direction of Im(z)
/// (the null direction of the Jacobian at the double root), for growing t. Fewer than two
/// when the pair is still complex at `p`.
pub fn split_pair(m: usize, p: &[f64], z: &[C]) -> Result<Vec<Vec<C>>> {
    check(m, p)?;
    dispatch!(m, split_m(p, z))
}

fn split_m<const M: usize, const N: usize>(p: &[f64], z: &[C]) -> Result<Vec<Vec<C>>> {
    let params = params::<M>(p)?;
    let z = to_vector::<N>(z)?;
    let centre = z.map(|c| C::from(c.re));
    let im = z.map(|c| C::from(c.im));
    let size = im.norm();
    let direction = if size > 0.0 { im / C::from(size) } else { im };
    let scale = 1.0 + centre.norm();
    let mut found: Vec<SVector<C, N>> = Vec::new();
    for t in [1.0, 2.0, 4.0, 0.5, 8.0, 16.0, 0.25].map(|f| f * size.max(1e-8 * scale)) {
        for sign in [1.0, -1.0] {
            let (w, residual, update) = newton_one::<M, N>(&params, centre + direction * C::from(sign * t));
            let w = canonical(&w);
            // Near the centre only: a far real solution is another solution of the set.
            let near = pose_distance(&w, &canonical(&centre)) < 10.0 * t / scale + 1e-6;
            if converged(residual, update) && is_real(&w) && near && !found.iter().any(|u| pose_distance(u, &w) < 1e-9)
            {
                found.push(w);
            }
        }
        if found.len() >= 2 {
            break;
        }
    }
    Ok(found
        .into_iter()
        .take(2)
        .map(|w| w.iter().map(|c| C::from(c.re)).collect())
        .collect())
}
