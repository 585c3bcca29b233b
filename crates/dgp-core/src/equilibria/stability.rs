//! Stability of an equilibrium: the reduced Hessian of thesis section 5.1.
//!
//! Small displacements of the platform are (u, phi): G moves by u and the platform turns by
//! R -> exp(skew(phi)) R. With d_i = a_i - x - r_i, r_i = R b_i and e_i = a_i - x, the
//! Lagrangian L = -F.x + sum lambda_i/2 (|a_i - B_i|^2 - rho_i^2) is stationary at an
//! equilibrium, and its second variation is the quadratic form
//!   H = sum lambda_i [[ I, -skew(r_i) ], [ skew(r_i), (r_i.e_i) I - (e_i r_i^T + r_i e_i^T)/2 ]]
//! (equation (5.11), derived again here from exp(skew(phi)) r = r + phi x r + phi x (phi x r)/2).
//! The tangent space of the taut-cable constraints is the null space of the rows
//! [d_i^T, (r_i x d_i)^T] (equation (5.13)); the equilibrium is stable when H restricted to it
//! (H_r = N^T H N, equation (5.14)) is positive definite.
//!
//! About a reference point P of the platform other than G (G far away, see
//! `Robot::reference_point`), u moves P, b_i are relative to P, and the load's potential
//! -F.(x + R g) adds its own second variation in phi: (F.r_g) I - (F r_g^T + r_g F^T)/2 with
//! r_g = R g (from the same expansion of exp(skew(phi))). It depends on the orientation
//! alone, which the solution gives to rounding, so it counts in the scale of a neutral
//! eigenvalue by its rounding only: with G 1e8 times the robot away it is 1e8 times the
//! cables' part, and a tolerance relative to all of it would call every equilibrium neutral.
//!
//! The classification (`equilibria::classify_pose`) evaluates all this in the dimensionless
//! frame of the taut cables (lengths over their mean length, forces over |load|; a slack
//! cable's length changes nothing): there u and phi have the same units, so the orthonormal
//! tangent basis, the eigenvalues and the neutral-direction test do not depend on the units
//! of the input.

use crate::model::geometry::skew;
use nalgebra::{DMatrix, Matrix3, Matrix6, SymmetricEigen, Vector3};

/// An equilibrium with the taut cables' data (in the dimensionless frame for the classification).
pub struct TautEquilibrium<'a> {
    /// Position of the reference point (G, unless `arm` is not zero).
    pub x: Vector3<f64>,
    pub rotation: Matrix3<f64>,
    /// Base anchors of the taut cables.
    pub a: &'a [Vector3<f64>],
    /// Platform anchors of the taut cables relative to the reference point, in the platform frame.
    pub b: &'a [Vector3<f64>],
    /// tau_i / rho_i of the taut cables.
    pub lambda: &'a [f64],
    /// G relative to the reference point, in the platform frame (zero: the reference is G).
    pub arm: Vector3<f64>,
    /// The load, in the units of the tensions per length times a length.
    pub load: Vector3<f64>,
}

/// The weight of the load's block in `hessian_size`: its rounding, a few ulps.
const LOAD_BLOCK_ROUNDING: f64 = 1e-7;

impl TautEquilibrium<'_> {
    /// The 6 x 6 second variation H of the Lagrangian in (u, phi).
    pub fn hessian(&self) -> Matrix6<f64> {
        self.cables_hessian() + self.load_hessian()
    }

    /// The load's part of H: zero about G.
    fn load_hessian(&self) -> Matrix6<f64> {
        let mut h = Matrix6::zeros();
        if self.arm != Vector3::zeros() {
            let r = self.rotation * self.arm;
            let f = self.load;
            let block = Matrix3::identity() * f.dot(&r) - (f * r.transpose() + r * f.transpose()) * 0.5;
            h.fixed_view_mut::<3, 3>(3, 3).copy_from(&block);
        }
        h
    }

    /// The cables' part of H.
    fn cables_hessian(&self) -> Matrix6<f64> {
        let mut h = Matrix6::zeros();
        for i in 0..self.a.len() {
            let r = self.rotation * self.b[i];
            let e = self.a[i] - self.x;
            let l = self.lambda[i];
            let rphi = Matrix3::identity() * r.dot(&e) - (e * r.transpose() + r * e.transpose()) * 0.5;
            let mut block = Matrix6::zeros();
            block.fixed_view_mut::<3, 3>(0, 0).copy_from(&Matrix3::identity());
            block.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&r)));
            block.fixed_view_mut::<3, 3>(3, 0).copy_from(&skew(&r));
            block.fixed_view_mut::<3, 3>(3, 3).copy_from(&rphi);
            h += block * l;
        }
        h
    }

    /// Rows of the constraint Jacobian in (u, phi): [d_i^T, (r_i x d_i)^T].
    pub fn constraint_rows(&self) -> DMatrix<f64> {
        let m = self.a.len();
        let mut j = DMatrix::zeros(m, 6);
        for i in 0..m {
            let r = self.rotation * self.b[i];
            let d = self.a[i] - self.x - r;
            let rd = r.cross(&d);
            for k in 0..3 {
                j[(i, k)] = d[k];
                j[(i, 3 + k)] = rd[k];
            }
        }
        j
    }

    /// Orthonormal basis (6 x (6 - m)) of the tangent space of the m constraints: the
    /// eigenvectors of J^T J with the 6 - m smallest eigenvalues.
    pub fn tangent_basis(&self) -> DMatrix<f64> {
        let j = self.constraint_rows();
        let dims = 6usize.saturating_sub(j.nrows());
        let eig = SymmetricEigen::new(j.transpose() * &j);
        let mut order: Vec<usize> = (0..6).collect();
        order.sort_by(|&p, &q| eig.eigenvalues[p].total_cmp(&eig.eigenvalues[q]));
        DMatrix::from_fn(6, dims, |r, c| eig.eigenvectors[(r, order[c])])
    }

    /// The tangent basis N (`tangent_basis`) and the reduced Hessian N^T H N, symmetrised;
    /// None when the constraints leave no free direction.
    pub fn reduced_hessian(&self) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let n = self.tangent_basis();
        if n.ncols() == 0 {
            return None;
        }
        let reduced = n.transpose() * self.hessian() * &n;
        let sym = (&reduced + reduced.transpose()) * 0.5;
        Some((n, sym))
    }

    /// Eigenvalues of the reduced Hessian N^T H N, in increasing order.
    pub fn reduced_hessian_eigenvalues(&self) -> Vec<f64> {
        let Some((_, reduced)) = self.reduced_hessian() else {
            return Vec::new();
        };
        let mut values: Vec<f64> = SymmetricEigen::new(reduced).eigenvalues.iter().copied().collect();
        values.sort_by(f64::total_cmp);
        values
    }

    /// The size of the second variation, |H| (Frobenius norm) of the cables' part and the
    /// rounding of the load's: the scale against which an eigenvalue counts as zero.
    /// Rounding in H and in the pose moves the eigenvalues by amounts proportional to it.
    pub fn hessian_size(&self) -> f64 {
        self.cables_hessian().norm() + LOAD_BLOCK_ROUNDING * self.load_hessian().norm()
    }
}

/// Size, relative to the Hessian's (`TautEquilibrium::hessian_size`), below which a
/// reduced-Hessian eigenvalue counts as zero (a neutral direction).
pub const NEUTRAL: f64 = 1e-9;

/// Positive definite reduced Hessian, each eigenvalue above NEUTRAL * `hessian_size`
/// (vacuously true when the pose is fully constrained). Both sides scale alike with the
/// units, so the verdict does not depend on them.
pub fn is_stable(eigenvalues: &[f64], hessian_size: f64) -> bool {
    eigenvalues.iter().all(|&v| v > NEUTRAL * hessian_size)
}
