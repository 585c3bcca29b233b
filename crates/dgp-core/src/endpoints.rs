//! Comparing and classifying solution vectors of the quaternion model.
//!
//! q and -q are the same pose, so a solution is brought to a canonical sign before it is
//! compared, stored or reported.

use nalgebra::SVector;
use num_complex::Complex64 as C;

/// Fixed generic weights: the sign of q is chosen so that Re(w . q) >= 0.
const SIGN_WEIGHTS: [f64; 4] = [0.817, 0.433, 0.291, 0.237];

/// Relative distance below which two end points are the same solution.
pub const SAME_SOLUTION_TOLERANCE: f64 = 1e-6;

/// Imaginary parts below this (relative to the size of the solution, in the dimensionless
/// frame) make a solution real.
pub const REAL_TOLERANCE: f64 = 1e-8;

pub fn flip_quaternion<const N: usize>(z: &SVector<C, N>) -> SVector<C, N> {
    let mut w = *z;
    for k in 3..7 {
        w[k] = -w[k];
    }
    w
}

pub fn canonical<const N: usize>(z: &SVector<C, N>) -> SVector<C, N> {
    let s: f64 = (0..4).map(|k| SIGN_WEIGHTS[k] * z[3 + k].re).sum();
    if s < 0.0 {
        flip_quaternion(z)
    } else {
        *z
    }
}

/// Distance between two solutions as poses (q ~ -q), relative to their size.
pub fn pose_distance<const N: usize>(u: &SVector<C, N>, v: &SVector<C, N>) -> f64 {
    let d = (u - v).norm().min((u - flip_quaternion(v)).norm());
    d / (1.0 + u.norm().max(v.norm()))
}

pub fn same_solution<const N: usize>(u: &SVector<C, N>, v: &SVector<C, N>) -> bool {
    pose_distance(u, v) < SAME_SOLUTION_TOLERANCE
}

pub fn is_real<const N: usize>(z: &SVector<C, N>) -> bool {
    let z = canonical(z);
    let size = 1.0 + z.iter().map(|c| c.norm_sqr().sqrt()).fold(0.0, f64::max);
    z.iter().all(|c| c.im.abs() <= REAL_TOLERANCE * size)
}

/// Generic weights of the sort key of `SolutionSet`, cycled over the coordinates other than q.
const KEY_WEIGHTS: [f64; 4] = [0.571, -0.383, 0.467, 0.293];

/// Solutions kept in the order of a key that q -> -q leaves unchanged (a fixed combination of
/// the real parts of x and lambda), so that the stored solutions within
/// SAME_SOLUTION_TOLERANCE of a point are found by a binary search over a window of keys
/// instead of a scan of all of them: with a few hundred end points per group, the scans had
/// cost a fifth of a family solve.
pub struct SolutionSet<const N: usize> {
    points: Vec<SVector<C, N>>,
    /// (key, index into points), sorted by key then index.
    by_key: Vec<(f64, usize)>,
}

impl<const N: usize> Default for SolutionSet<N> {
    fn default() -> Self {
        SolutionSet { points: Vec::new(), by_key: Vec::new() }
    }
}

impl<const N: usize> SolutionSet<N> {
    fn weight(k: usize) -> f64 {
        if (3..7).contains(&k) { 0.0 } else { KEY_WEIGHTS[k % KEY_WEIGHTS.len()] }
    }

    fn key(z: &SVector<C, N>) -> f64 {
        (0..N).map(|k| Self::weight(k) * z[k].re).sum()
    }

    /// Half-width of the key window that holds every solution within the tolerance of z:
    /// |key(u) - key(v)| <= |weights| |u - v| for both signs of q, and
    /// pose_distance(u, v) < tol bounds max(|u|, |v|) by (|u| + tol) / (1 - tol).
    fn window(z: &SVector<C, N>) -> f64 {
        let weights = (0..N).map(|k| Self::weight(k).powi(2)).sum::<f64>().sqrt();
        let tol = SAME_SOLUTION_TOLERANCE;
        weights * tol * (1.0 + (z.norm() + tol) / (1.0 - tol)) * (1.0 + 1e-12)
    }

    /// Index (in insertion order) of the earliest stored solution equal to z.
    pub fn find(&self, z: &SVector<C, N>) -> Option<usize> {
        let (key, window) = (Self::key(z), Self::window(z));
        let first = self.by_key.partition_point(|&(k, _)| k < key - window);
        self.by_key[first..]
            .iter()
            .take_while(|&&(k, _)| k <= key + window)
            .filter(|&&(_, i)| same_solution(&self.points[i], z))
            .map(|&(_, i)| i)
            .min()
    }

    /// Store z unless an equal solution is stored: None when it was new, else the index of
    /// the earliest equal one.
    pub fn insert(&mut self, z: SVector<C, N>) -> Option<usize> {
        if let Some(existing) = self.find(&z) {
            return Some(existing);
        }
        let entry = (Self::key(&z), self.points.len());
        let at = self.by_key.partition_point(|&e| e.0 < entry.0 || (e.0 == entry.0 && e.1 < entry.1));
        self.by_key.insert(at, entry);
        self.points.push(z);
        None
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The stored solutions, in insertion order.
    pub fn points(&self) -> &[SVector<C, N>] {
        &self.points
    }

    pub fn into_points(self) -> Vec<SVector<C, N>> {
        self.points
    }
}

/// Index of the first earlier point equal to each point (itself when it is new).
pub fn first_occurrence<const N: usize>(points: &[SVector<C, N>]) -> Vec<usize> {
    let mut distinct = SolutionSet::default();
    let mut ids = Vec::new(); // index in `points` of each distinct solution
    points
        .iter()
        .enumerate()
        .map(|(i, p)| match distinct.insert(*p) {
            Some(d) => ids[d],
            None => {
                ids.push(i);
                i
            }
        })
        .collect()
}
