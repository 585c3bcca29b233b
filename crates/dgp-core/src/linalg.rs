//! Dense LU with partial pivoting for the small fixed-size systems of the tracker.
//!
//! nalgebra's own LU needs `DimMin` bounds that a function generic over `const N` cannot
//! state without spreading typenum bounds through every caller; this factorisation works on
//! nalgebra's stack matrices for any N and lets one factorisation serve several right-hand
//! sides (tangent and Newton update at the same point).

use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;

pub struct Lu<const N: usize> {
    lu: SMatrix<C, N, N>,
    perm: [usize; N],
}

impl<const N: usize> Lu<N> {
    /// Factorise; None when a pivot is exactly zero or not finite.
    pub fn new(a: SMatrix<C, N, N>) -> Option<Self> {
        let mut lu = Lu { lu: a, perm: [0; N] };
        lu.factorise_in_place().then_some(lu)
    }

    /// Storage for `matrix_mut` and `factorise_in_place`: the tracker writes each Jacobian
    /// straight into it, which spares copying the matrix in and the factorisation out.
    pub fn workspace() -> Self {
        Lu { lu: SMatrix::zeros(), perm: [0; N] }
    }

    /// The matrix to factorise next.
    pub fn matrix_mut(&mut self) -> &mut SMatrix<C, N, N> {
        &mut self.lu
    }

    /// Factorise the matrix held; false when a pivot is exactly zero or not finite (the
    /// content is then unusable until a new matrix is written).
    pub fn factorise_in_place(&mut self) -> bool {
        let perm = &mut self.perm;
        let data = self.lu.as_mut_slice(); // column-major: entry (i, j) at j * N + i
        for k in 0..N {
            let col_k = &data[k * N..(k + 1) * N];
            let (mut p, mut best) = (k, col_k[k].norm_sqr());
            for (i, v) in col_k.iter().enumerate().skip(k + 1) {
                let m = v.norm_sqr();
                if m > best {
                    best = m;
                    p = i;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            perm[k] = p;
            if p != k {
                for j in 0..N {
                    data.swap(j * N + k, j * N + p);
                }
            }
            let (head, tail) = data.split_at_mut((k + 1) * N);
            let col_k = &mut head[k * N..];
            let inv = C::new(1.0, 0.0) / col_k[k];
            for v in &mut col_k[k + 1..] {
                *v *= inv;
            }
            let multipliers = &col_k[k + 1..];
            for col_j in tail.chunks_exact_mut(N) {
                let akj = col_j[k];
                for (v, l) in col_j[k + 1..].iter_mut().zip(multipliers) {
                    *v -= l * akj;
                }
            }
        }
        true
    }

    pub fn solve(&self, b: &SVector<C, N>) -> SVector<C, N> {
        let mut x = *b;
        for k in 0..N {
            x.swap_rows(k, self.perm[k]);
        }
        let lu = self.lu.as_slice();
        let xs = x.as_mut_slice();
        for j in 0..N {
            let xj = xs[j];
            for (v, l) in xs[j + 1..].iter_mut().zip(&lu[j * N + j + 1..(j + 1) * N]) {
                *v -= l * xj;
            }
        }
        for j in (0..N).rev() {
            xs[j] /= lu[j * N + j];
            let xj = xs[j];
            for (v, u) in xs[..j].iter_mut().zip(&lu[j * N..j * N + j]) {
                *v -= u * xj;
            }
        }
        x
    }

    pub fn inverse(&self) -> SMatrix<C, N, N> {
        let mut inv = SMatrix::<C, N, N>::zeros();
        for j in 0..N {
            let mut e = SVector::<C, N>::zeros();
            e[j] = C::from(1.0);
            inv.set_column(j, &self.solve(&e));
        }
        inv
    }
}

/// Solve A x = b; None when A is singular.
pub fn solve<const N: usize>(a: SMatrix<C, N, N>, b: &SVector<C, N>) -> Option<SVector<C, N>> {
    Lu::new(a).map(|lu| lu.solve(b))
}
