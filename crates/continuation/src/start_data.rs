//! The stored form of a complete solution set at one parameter point (a start system):
//! parameters and solutions as [re, im] pairs, with how they were found.

use nalgebra::SVector;
use num_complex::Complex64 as C;
use serde::{Deserialize, Serialize};

/// Parameters that have a flat vector form, for storage.
pub trait FlatParameters: Sized {
    fn to_flat(&self) -> Vec<C>;
    /// None when `v` has the wrong length.
    fn from_flat(v: &[C]) -> Option<Self>;
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StartData {
    /// Seed of the random generator that drew the parameter point and the loops.
    pub seed: u64,
    pub monodromy_loops: usize,
    pub paths_tracked: usize,
    /// Flat parameter vector as [re, im] pairs.
    pub params: Vec<[f64; 2]>,
    /// Solutions as [re, im] pairs, unknowns in the system's order, canonical.
    pub solutions: Vec<Vec<[f64; 2]>>,
}

/// A solution set at a parameter point.
#[derive(Clone, Debug)]
pub struct StartSystem<P, const N: usize> {
    pub params: P,
    pub solutions: Vec<SVector<C, N>>,
}

fn pairs(v: &[[f64; 2]]) -> Vec<C> {
    v.iter().map(|p| C::new(p[0], p[1])).collect()
}

fn pack(v: &[C]) -> Vec<[f64; 2]> {
    v.iter().map(|c| [c.re, c.im]).collect()
}

impl StartData {
    pub fn from_system<P: FlatParameters, const N: usize>(
        seed: u64,
        loops: usize,
        paths: usize,
        system: &StartSystem<P, N>,
    ) -> Self {
        StartData {
            seed,
            monodromy_loops: loops,
            paths_tracked: paths,
            params: pack(&system.params.to_flat()),
            solutions: system.solutions.iter().map(|z| pack(z.as_slice())).collect(),
        }
    }

    /// The solution set, or a message saying what does not fit.
    pub fn to_system<P: FlatParameters, const N: usize>(&self) -> Result<StartSystem<P, N>, String> {
        let params = P::from_flat(&pairs(&self.params))
            .ok_or_else(|| format!("{} parameters do not fit the system", self.params.len()))?;
        let mut solutions = Vec::with_capacity(self.solutions.len());
        for s in &self.solutions {
            if s.len() != N {
                return Err(format!("a solution has {} unknowns, {N} expected", s.len()));
            }
            solutions.push(SVector::<C, N>::from_vec(pairs(s)));
        }
        Ok(StartSystem { params, solutions })
    }
}
