//! Dense LU with partial pivoting for the small fixed-size systems of the tracker.
//!
//! nalgebra's own LU needs `DimMin` bounds that a function generic over `const N` cannot
//! state without spreading typenum bounds through every caller; this factorisation works on
//! nalgebra's stack matrices for any N and lets one factorisation serve several right-hand
//! sides (tangent and Newton update at the same point).
//!
//! A `Layout` stores a system permuted, so that `factorise_sparse_in_place` can skip a
//! block of structural zeros, such as unknowns that enter only a few of the equations (a
//! system states it through `System::jacobian_layout`).

use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;

/// Where the entries of an N x N system sit in the factorised matrix: equation r is stored
/// in row `row[r]`, unknown c in column `col[c]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout<const N: usize> {
    pub row: [usize; N],
    pub col: [usize; N],
}

impl<const N: usize> Layout<N> {
    /// The matrix as it is, every entry possibly nonzero.
    pub fn dense() -> Self {
        Layout {
            row: std::array::from_fn(|i| i),
            col: std::array::from_fn(|i| i),
        }
    }

    /// The entry (r, c) of the system stored as the matrix `stored` of this layout.
    pub fn entry(&self, stored: &SMatrix<C, N, N>, r: usize, c: usize) -> C {
        stored[(self.row[r], self.col[c])]
    }
}

pub struct Lu<const N: usize> {
    lu: SMatrix<C, N, N>,
    /// The row exchanged with row k at step k.
    perm: [usize; N],
    /// The reciprocals of the pivots, which the solves multiply by.
    inverse_pivots: [C; N],
    /// The equation whose right-hand side ends in row i once the rows are stored and
    /// exchanged: one gather per solve.
    source: [usize; N],
    layout: Layout<N>,
}

impl<const N: usize> Lu<N> {
    /// Factorise; None when a pivot is exactly zero or not finite.
    pub fn new(a: SMatrix<C, N, N>) -> Option<Self> {
        let mut lu = Lu {
            lu: a,
            ..Lu::workspace(Layout::dense())
        };
        lu.factorise_in_place().then_some(lu)
    }

    /// Storage for `matrix_mut` and `factorise_in_place`: the tracker writes each Jacobian
    /// straight into it, which spares copying the matrix in and the factorisation out.
    pub fn workspace(layout: Layout<N>) -> Self {
        Lu {
            lu: SMatrix::zeros(),
            perm: [0; N],
            inverse_pivots: [C::new(0.0, 0.0); N],
            source: [0; N],
            layout,
        }
    }

    /// The matrix to factorise next, stored as the layout says.
    pub fn matrix_mut(&mut self) -> &mut SMatrix<C, N, N> {
        &mut self.lu
    }

    /// Factorise the matrix held; false when a pivot is exactly zero or not finite (the
    /// content is then unusable until a new matrix is written).
    pub fn factorise_in_place(&mut self) -> bool {
        self.factorise_sparse_in_place::<0, N>()
    }

    /// `factorise_in_place` for a stored matrix whose first `SPARSE_COLUMNS` columns have
    /// entries only in the first `SPARSE_ROWS` rows: those columns are eliminated first,
    /// within those rows. The rows below never take part (their multipliers are exactly
    /// zero), so this is partial pivoting on the stored matrix with fewer operations. The
    /// block is a constant so that the compiler unrolls the loops; with runtime bounds it
    /// did not, and the saving was lost.
    pub fn factorise_sparse_in_place<const SPARSE_COLUMNS: usize, const SPARSE_ROWS: usize>(&mut self) -> bool {
        debug_assert!(SPARSE_COLUMNS <= SPARSE_ROWS && SPARSE_ROWS <= N);
        let data = self.lu.as_mut_slice(); // column-major: entry (i, j) at j * N + i
        for k in 0..SPARSE_COLUMNS {
            if !eliminate::<N>(data, &mut self.perm, &mut self.inverse_pivots, k, SPARSE_ROWS) {
                return false;
            }
        }
        for k in SPARSE_COLUMNS..N {
            if !eliminate::<N>(data, &mut self.perm, &mut self.inverse_pivots, k, N) {
                return false;
            }
        }
        self.set_source();
        true
    }

    fn set_source(&mut self) {
        for (r, &stored) in self.layout.row.iter().enumerate() {
            self.source[stored] = r;
        }
        for k in 0..N {
            self.source.swap(k, self.perm[k]);
        }
    }

    /// The solution of the system (in the order of its equations and unknowns, whatever the
    /// layout) for the right-hand side b.
    pub fn solve(&self, b: &SVector<C, N>) -> SVector<C, N> {
        let mut x = SVector::<C, N>::from_fn(|i, _| b[self.source[i]]);
        let lu = self.lu.as_slice();
        let xs = x.as_mut_slice();
        // (the structural zeros do not carry over to L: the later pivots' row exchanges
        // move the multipliers of the first columns into any row)
        for j in 0..N {
            let xj = xs[j];
            for (v, l) in xs[j + 1..].iter_mut().zip(&lu[j * N + j + 1..(j + 1) * N]) {
                *v -= l * xj;
            }
        }
        for j in (0..N).rev() {
            xs[j] *= self.inverse_pivots[j];
            let xj = xs[j];
            for (v, u) in xs[..j].iter_mut().zip(&lu[j * N..j * N + j]) {
                *v -= u * xj;
            }
        }
        SVector::from_fn(|c, _| xs[self.layout.col[c]])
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

/// Step k of the factorisation: the pivot among rows k..end of column k, its row exchange,
/// and the elimination of column k from rows k+1..end (rows past `end` are zero in column
/// k). False when the pivot is zero or not finite.
#[inline(always)]
fn eliminate<const N: usize>(
    data: &mut [C],
    perm: &mut [usize; N],
    inverse_pivots: &mut [C; N],
    k: usize,
    end: usize,
) -> bool {
    let col_k = &data[k * N..k * N + end];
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
    let col_k = &mut head[k * N..k * N + end];
    let inv = C::new(1.0, 0.0) / col_k[k];
    inverse_pivots[k] = inv;
    for v in &mut col_k[k + 1..] {
        *v *= inv;
    }
    let multipliers = &col_k[k + 1..end];
    for col_j in tail.chunks_exact_mut(N) {
        let akj = col_j[k];
        let rows = &mut col_j[k + 1..end];
        for i in 0..multipliers.len() {
            rows[i] -= multipliers[i] * akj;
        }
    }
    true
}

/// Solve A x = b; None when A is singular.
pub fn solve<const N: usize>(a: SMatrix<C, N, N>, b: &SVector<C, N>) -> Option<SVector<C, N>> {
    Lu::new(a).map(|lu| lu.solve(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 5 x 5 system with unknowns 3 and 4 only in equations 0 and 2, stored with those
    /// columns first and those rows first: the sparse factorisation solves it, and a zero
    /// left in the sparse block's rows is found singular.
    #[test]
    fn a_stored_layout_with_a_sparse_block_solves_the_system() {
        let a = SMatrix::<C, 5, 5>::from_fn(|r, c| {
            if c >= 3 && r != 0 && r != 2 {
                C::new(0.0, 0.0)
            } else {
                C::new(1.0 + ((r * 7 + c * 3) % 5) as f64, (r as f64 - c as f64) * 0.3)
            }
        });
        let b = SVector::<C, 5>::from_fn(|i, _| C::new(i as f64 - 1.5, 0.5));
        let layout = Layout {
            row: [0, 2, 1, 3, 4],
            col: [2, 3, 4, 0, 1],
        };
        let mut lu = Lu::workspace(layout);
        for r in 0..5 {
            for c in 0..5 {
                lu.matrix_mut()[(layout.row[r], layout.col[c])] = a[(r, c)];
            }
        }
        let stored = *lu.matrix_mut();
        assert!(lu.factorise_sparse_in_place::<2, 2>());
        let x = lu.solve(&b);
        assert!((a * x - b).norm() < 1e-12 * x.norm());
        let dense = Lu::new(a).unwrap().solve(&b);
        assert!((x - dense).norm() < 1e-12 * dense.norm());
        let mut singular = Lu::workspace(layout);
        *singular.matrix_mut() = stored;
        singular.matrix_mut()[(0, 0)] = C::new(0.0, 0.0);
        singular.matrix_mut()[(1, 0)] = C::new(0.0, 0.0);
        assert!(!singular.factorise_sparse_in_place::<2, 2>());
    }
}
