//! Comparing and classifying solution vectors of the quaternion model.
//!
//! q and -q are the same pose, so a solution is brought to a canonical sign before it is
//! compared, stored or reported: the symmetry `QuaternionSign` of the continuation engine,
//! for every system whose unknowns 3..7 are a quaternion (the DGP and the spatial IGPs).

use continuation::endpoints::{self, SolutionSet, Symmetry};
use nalgebra::SVector;
use num_complex::Complex64 as C;

pub use continuation::endpoints::{REAL_TOLERANCE, SAME_SOLUTION_TOLERANCE};

/// Fixed generic weights: the sign of q is chosen so that Re(w . q) >= 0.
const SIGN_WEIGHTS: [f64; 4] = [0.817, 0.433, 0.291, 0.237];

/// z ~ z with q negated (unknowns 3..7).
pub struct QuaternionSign;

impl<const N: usize> Symmetry<N> for QuaternionSign {
    fn canonical(z: &SVector<C, N>) -> SVector<C, N> {
        let s: f64 = (0..4).map(|k| SIGN_WEIGHTS[k] * z[3 + k].re).sum();
        if s < 0.0 {
            flip_quaternion(z)
        } else {
            *z
        }
    }

    fn image(z: &SVector<C, N>) -> SVector<C, N> {
        flip_quaternion(z)
    }

    fn fixes(k: usize) -> bool {
        !(3..7).contains(&k)
    }
}

/// Distinct poses, found by a window of sort keys.
pub type PoseSet<const N: usize> = SolutionSet<N, QuaternionSign>;

pub fn flip_quaternion<const N: usize>(z: &SVector<C, N>) -> SVector<C, N> {
    let mut w = *z;
    for k in 3..7 {
        w[k] = -w[k];
    }
    w
}

pub fn canonical<const N: usize>(z: &SVector<C, N>) -> SVector<C, N> {
    <QuaternionSign as Symmetry<N>>::canonical(z)
}

/// Distance between two solutions as poses (q ~ -q), relative to their size.
pub fn pose_distance<const N: usize>(u: &SVector<C, N>, v: &SVector<C, N>) -> f64 {
    endpoints::distance::<QuaternionSign, N>(u, v)
}

pub fn same_solution<const N: usize>(u: &SVector<C, N>, v: &SVector<C, N>) -> bool {
    endpoints::same_solution::<QuaternionSign, N>(u, v)
}

pub fn is_real<const N: usize>(z: &SVector<C, N>) -> bool {
    endpoints::is_real::<QuaternionSign, N>(z)
}

/// Index of the first earlier point equal to each point (itself when it is new).
pub fn first_occurrence<const N: usize>(points: &[SVector<C, N>]) -> Vec<usize> {
    endpoints::first_occurrence::<QuaternionSign, N>(points)
}

/// The motion along a tangent `t` of a set of solutions at its point `z`, in words: the axis
/// the platform turns about (the angular velocity 2 dq q* of the unit quaternion in unknowns
/// `quaternion..quaternion + 4`, when the orientation is unknown), how G (unknowns 0..3)
/// moves, and whether the tensions (unknowns `tensions`, called `tension_words`) change:
/// a relative change below 1e-3 is within the accuracy of a tangent from secants.
pub fn motion_in_words<const N: usize>(
    t: &SVector<C, N>,
    z: &SVector<C, N>,
    quaternion: Option<usize>,
    tensions: std::ops::Range<usize>,
    tension_words: &str,
) -> String {
    // a phase that makes the largest entry real: a real set has real tangents at real points
    let k = (0..N).max_by(|&a, &b| t[a].norm().total_cmp(&t[b].norm())).unwrap_or(0);
    let t = t * (t[k].conj() / t[k].norm());
    let size = |v: &[C]| v.iter().map(|c| c.norm_sqr()).sum::<f64>().sqrt();
    let unit = |v: &[C]| {
        let n = size(v);
        v.iter()
            .map(|c| format!("{:.3}", c.re / n))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let omega = quaternion.map_or([C::from(0.0); 3], |j| {
        let (q, dq) = (&z.as_slice()[j..j + 4], &t.as_slice()[j..j + 4]);
        // vector part of 2 dq (q0, -q_v)
        [
            (dq[1] * q[0] - dq[0] * q[1] - (dq[2] * q[3] - dq[3] * q[2])) * 2.0,
            (dq[2] * q[0] - dq[0] * q[2] - (dq[3] * q[1] - dq[1] * q[3])) * 2.0,
            (dq[3] * q[0] - dq[0] * q[3] - (dq[1] * q[2] - dq[2] * q[1])) * 2.0,
        ]
    });
    let dx = &t.as_slice()[0..3];
    let (turn, shift, dl) = (size(&omega), size(dx), size(&t.as_slice()[tensions]));
    let mut words = Vec::new();
    // the tangent's rounding near a soft direction is 1e-9 to 1e-6 (`CONSTANT_ALONG_SET`)
    let moves = continuation::solve::CONSTANT_ALONG_SET;
    if turn > moves {
        words.push(format!("the platform turns about the axis ({})", unit(&omega)));
    }
    if shift > moves {
        words.push(format!("G moves along ({})", unit(dx)));
    } else {
        words.push("G stays in place".into());
    }
    words.push(if dl > 1e-3 * (turn + shift) {
        format!("{tension_words} change")
    } else {
        format!("{tension_words} stay the same")
    });
    words.join(", ")
}
