//! Comparing end points: a symmetry of the solution set, distances modulo it, realness, and
//! a set of distinct solutions with fast lookup.
//!
//! Many systems have a symmetry that maps solutions to solutions representing the same
//! object (a quaternion and its negative are one rotation). End points are brought to a
//! canonical representative before they are stored, and compared modulo the symmetry.

use nalgebra::SVector;
use num_complex::Complex64 as C;
use std::marker::PhantomData;

/// An involution g of the unknowns under which solutions are identified, z ~ g(z).
pub trait Symmetry<const N: usize>: Send + Sync {
    /// The representative stored and reported.
    fn canonical(z: &SVector<C, N>) -> SVector<C, N>;
    /// g(z): the other member of z's class (z itself when there is no symmetry).
    fn image(z: &SVector<C, N>) -> SVector<C, N>;
    /// Whether g leaves coordinate k unchanged (the sort key of `SolutionSet` uses only these).
    fn fixes(k: usize) -> bool;
}

/// Solutions compared as they are.
pub struct NoSymmetry;

impl<const N: usize> Symmetry<N> for NoSymmetry {
    fn canonical(z: &SVector<C, N>) -> SVector<C, N> {
        *z
    }
    fn image(z: &SVector<C, N>) -> SVector<C, N> {
        *z
    }
    fn fixes(_k: usize) -> bool {
        true
    }
}

/// Relative distance below which two end points are the same solution.
pub const SAME_SOLUTION_TOLERANCE: f64 = 1e-6;

/// Imaginary parts below this (relative to the size of the solution) make a solution real.
pub const REAL_TOLERANCE: f64 = 1e-8;

/// Distance between two solutions modulo the symmetry, relative to their size.
pub fn distance<S: Symmetry<N>, const N: usize>(u: &SVector<C, N>, v: &SVector<C, N>) -> f64 {
    let d = (u - v).norm().min((u - S::image(v)).norm());
    d / (1.0 + u.norm().max(v.norm()))
}

pub fn same_solution<S: Symmetry<N>, const N: usize>(u: &SVector<C, N>, v: &SVector<C, N>) -> bool {
    distance::<S, N>(u, v) < SAME_SOLUTION_TOLERANCE
}

/// Whether the canonical representative of z has negligible imaginary parts.
pub fn is_real<S: Symmetry<N>, const N: usize>(z: &SVector<C, N>) -> bool {
    let z = S::canonical(z);
    let size = 1.0 + z.iter().map(|c| c.norm_sqr().sqrt()).fold(0.0, f64::max);
    z.iter().all(|c| c.im.abs() <= REAL_TOLERANCE * size)
}

/// Generic weights of the sort key of `SolutionSet`, cycled over the coordinates.
const KEY_WEIGHTS: [f64; 4] = [0.571, -0.383, 0.467, 0.293];

/// Solutions kept in the order of a key that the symmetry leaves unchanged (a fixed
/// combination of the real parts of the coordinates it fixes), so that the stored solutions
/// within SAME_SOLUTION_TOLERANCE of a point are found by a binary search over a window of
/// keys instead of a scan of all of them: with a few hundred end points per solve, the scans
/// had cost a fifth of the solve.
pub struct SolutionSet<const N: usize, S: Symmetry<N>> {
    points: Vec<SVector<C, N>>,
    /// (key, index into points), sorted by key then index.
    by_key: Vec<(f64, usize)>,
    symmetry: PhantomData<S>,
}

impl<const N: usize, S: Symmetry<N>> Default for SolutionSet<N, S> {
    fn default() -> Self {
        SolutionSet {
            points: Vec::new(),
            by_key: Vec::new(),
            symmetry: PhantomData,
        }
    }
}

impl<const N: usize, S: Symmetry<N>> SolutionSet<N, S> {
    fn weight(k: usize) -> f64 {
        if S::fixes(k) {
            KEY_WEIGHTS[k % KEY_WEIGHTS.len()]
        } else {
            0.0
        }
    }

    fn key(z: &SVector<C, N>) -> f64 {
        (0..N).map(|k| Self::weight(k) * z[k].re).sum()
    }

    /// Half-width of the key window that holds every solution within the tolerance of z:
    /// |key(u) - key(v)| <= |weights| |u - v| for both members of a class, and
    /// distance(u, v) < tol bounds max(|u|, |v|) by (|u| + tol) / (1 - tol).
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
            .filter(|&&(_, i)| same_solution::<S, N>(&self.points[i], z))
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
        let at = self
            .by_key
            .partition_point(|&e| e.0 < entry.0 || (e.0 == entry.0 && e.1 < entry.1));
        self.by_key.insert(at, entry);
        self.points.push(z);
        None
    }

    /// Insert each candidate; the number that were new.
    pub fn extend(&mut self, candidates: impl IntoIterator<Item = SVector<C, N>>) -> usize {
        candidates.into_iter().filter(|z| self.insert(*z).is_none()).count()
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

/// Whether each point equals another point of the list (modulo the symmetry): end points
/// that two paths share, one of which may have jumped.
pub fn shared_points<S: Symmetry<N>, const N: usize>(points: &[SVector<C, N>]) -> Vec<bool> {
    let owner = first_occurrence::<S, N>(points);
    let mut count = vec![0usize; points.len()];
    owner.iter().for_each(|&o| count[o] += 1);
    owner.iter().map(|&o| count[o] > 1).collect()
}

/// Index of the first earlier point equal to each point (itself when it is new).
pub fn first_occurrence<S: Symmetry<N>, const N: usize>(points: &[SVector<C, N>]) -> Vec<usize> {
    let mut distinct = SolutionSet::<N, S>::default();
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
