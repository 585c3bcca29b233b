//! The homogenised residual expanded along a path, one order at a time, for the tracker's
//! Pade predictor.
//!
//! The path's Taylor coefficients follow order by order from H(x(u), u) = 0: with
//! x_0..x_{k-1} known, the coefficient of u^k of H(x_0 + .. + x_{k-1} u^{k-1}) equals
//! -H_x x_k. Evaluating the whole formula on truncated power series
//! (`model::homogeneous_residual_on` on `Series<k + 1>`) recomputes every lower coefficient
//! of every intermediate quantity at each order. Here the intermediates keep their
//! coefficients, and raising the order computes one new coefficient of each: a product
//! costs k + 1 multiplications at order k (once with x_k = 0 for the residual, once more
//! when x_k is appended) instead of (k + 1)(k + 2) / 2. The four coefficients of a step,
//! with their solves, take 4.3 instead of 5.7 microseconds for m = 3. The formula is the
//! one of `model::homogeneous_residual_on`, which the tests hold it to.

use crate::model::RingParams;
use continuation::numbers::series::Affine;
use continuation::system::{PathExpansion, SystemExpansion};
use nalgebra::SVector;
use num_complex::Complex64 as C;

/// Coefficients kept: x_0..x_4, for the Pade approximant of type (3, 1).
pub const ORDERS: usize = 5;

type Coefficients = [C; ORDERS];

const ZERO: C = C::new(0.0, 0.0);

/// Coefficient K of the product a b. The order is a constant so that the loops unroll.
#[inline(always)]
fn product<const K: usize>(a: &Coefficients, b: &Coefficients) -> C {
    (0..=K).fold(ZERO, |sum, j| sum + a[j] * b[K - j])
}

/// Coefficient K of a (c0 + c1 u), a parameter moving linearly along the path.
#[inline(always)]
fn times<const K: usize>(a: &Coefficients, p: &Affine) -> C {
    if K == 0 {
        a[0] * p.c0
    } else {
        a[K] * p.c0 + a[K - 1] * p.c1
    }
}

/// Coefficient K of u x p (u on the path, p a parameter vector).
#[inline(always)]
fn cross_times<const K: usize>(u: &[Coefficients; 3], p: &[Affine; 3]) -> [C; 3] {
    std::array::from_fn(|r| {
        let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
        times::<K>(&u[r1], &p[r2]) - times::<K>(&u[r2], &p[r1])
    })
}

/// The quaternion products q_a q_b, in the order of `QUATERNION_PAIRS`.
const QUATERNION_PAIRS: [(usize, usize); 10] = [
    (0, 0),
    (1, 1),
    (2, 2),
    (3, 3),
    (0, 1),
    (0, 2),
    (0, 3),
    (1, 2),
    (1, 3),
    (2, 3),
];

/// The homogenised residual of an m-cable robot along a path w(u) = w_0 + w_1 u + ...,
/// whose parameters move as p + u dp, with the coefficients of its intermediate quantities.
pub struct ResidualExpansion<const M: usize, const N1: usize> {
    params: RingParams<Affine, M>,
    patch: SVector<C, N1>,
    /// Coefficients of the unknowns w = (x, q, lambda, s); the first `known` are set.
    w: [Coefficients; N1],
    known: usize,
    s2: Coefficients,
    s3: Coefficients,
    s4: Coefficients,
    qq: [Coefficients; 10],
    rot: [[Coefficients; 3]; 3],
    xs: [Coefficients; 3],
    x_cross_load: [Coefficients; 3],
    /// R g and (R g) x F, the load's moment about the reference point; unused while g is zero.
    load_arm: [Coefficients; 3],
    load_turn: [Coefficients; 3],
    load_at_reference: bool,
    arm: [[Coefficients; 3]; M],
    d: [[Coefficients; 3]; M],
    torque: [[Coefficients; 3]; M],
}

impl<const M: usize, const N1: usize> ResidualExpansion<M, N1> {
    /// An expansion for the homotopy of the affine patch `patch`, to be started with `restart`.
    pub fn new(patch: &SVector<C, N1>, params: RingParams<Affine, M>) -> Self {
        debug_assert_eq!(N1, M + 8);
        let z3 = [[ZERO; ORDERS]; 3];
        ResidualExpansion {
            params,
            patch: *patch,
            w: [[ZERO; ORDERS]; N1],
            known: 0,
            s2: [ZERO; ORDERS],
            s3: [ZERO; ORDERS],
            s4: [ZERO; ORDERS],
            qq: [[ZERO; ORDERS]; 10],
            rot: [z3; 3],
            xs: z3,
            x_cross_load: z3,
            load_arm: z3,
            load_turn: z3,
            load_at_reference: true,
            arm: [z3; M],
            d: [z3; M],
            torque: [z3; M],
        }
    }

    /// Start again on the path through w_0, with the parameters (values and directions)
    /// there. One expansion serves every step of a path, which spares building it anew.
    pub fn restart(&mut self, w0: &SVector<C, N1>, params: RingParams<Affine, M>) {
        let zero = |p: &Affine| p.c0 == ZERO && p.c1 == ZERO;
        self.load_at_reference = params.arm.iter().all(zero);
        self.params = params;
        for (w, v) in self.w.iter_mut().zip(w0.iter()) {
            *w = [ZERO; ORDERS];
            w[0] = *v;
        }
        self.known = 1;
        self.update::<0>();
    }

    fn update_and_residual<const K: usize>(&mut self) -> SVector<C, N1> {
        self.update::<K>();
        self.residual::<K>()
    }

    /// Coefficient K of every intermediate quantity, from the coefficients 0..K of the
    /// unknowns and 0..K-1 of the intermediates.
    fn update<const K: usize>(&mut self) {
        let s = self.w[M + 7];
        self.s2[K] = product::<K>(&s, &s);
        self.s3[K] = product::<K>(&self.s2, &s);
        self.s4[K] = product::<K>(&self.s2, &self.s2);
        for (j, &(a, b)) in QUATERNION_PAIRS.iter().enumerate() {
            self.qq[j][K] = product::<K>(&self.w[3 + a], &self.w[3 + b]);
        }
        let q: [C; 10] = std::array::from_fn(|j| self.qq[j][K]);
        let [q00, q11, q22, q33, q01, q02, q03, q12, q13, q23] = q;
        let rot = [
            [q00 + q11 - q22 - q33, (q12 - q03) * 2.0, (q13 + q02) * 2.0],
            [(q12 + q03) * 2.0, q00 - q11 + q22 - q33, (q23 - q01) * 2.0],
            [(q13 - q02) * 2.0, (q23 + q01) * 2.0, q00 - q11 - q22 + q33],
        ];
        for r in 0..3 {
            for c in 0..3 {
                self.rot[r][c][K] = rot[r][c];
            }
            self.xs[r][K] = product::<K>(&self.w[r], &s);
        }
        let x = [self.w[0], self.w[1], self.w[2]];
        let xl = cross_times::<K>(&x, &self.params.load);
        for r in 0..3 {
            self.x_cross_load[r][K] = xl[r];
        }
        if !self.load_at_reference {
            let g = &self.params.arm;
            for r in 0..3 {
                self.load_arm[r][K] = (0..3).fold(ZERO, |sum, c| sum + times::<K>(&self.rot[r][c], &g[c]));
            }
            let turn = cross_times::<K>(&self.load_arm, &self.params.load);
            for r in 0..3 {
                self.load_turn[r][K] = turn[r];
            }
        }
        for i in 0..M {
            let (a, b) = (&self.params.a[i], &self.params.b[i]);
            for r in 0..3 {
                let rb = (0..3).fold(ZERO, |sum, c| sum + times::<K>(&self.rot[r][c], &b[c]));
                self.arm[i][r][K] = self.xs[r][K] + rb;
                self.d[i][r][K] = times::<K>(&self.s2, &a[r]) - self.arm[i][r][K];
            }
            let torque = cross_times::<K>(&self.arm[i], a);
            for r in 0..3 {
                self.torque[i][r][K] = torque[r];
            }
        }
    }

    /// Coefficient K of the residual, from the intermediates' coefficients 0..K.
    fn residual<const K: usize>(&self) -> SVector<C, N1> {
        let mut f = SVector::<C, N1>::zeros();
        f[0] = self.qq[0][K] + self.qq[1][K] + self.qq[2][K] + self.qq[3][K] - self.s2[K];
        let load = &self.params.load;
        let mut force: [C; 3] = std::array::from_fn(|r| times::<K>(&self.s3, &load[r]));
        let mut moment: [C; 3] = std::array::from_fn(|r| product::<K>(&self.x_cross_load[r], &self.s2));
        if !self.load_at_reference {
            let s = &self.w[M + 7];
            for (r, m) in moment.iter_mut().enumerate() {
                *m += product::<K>(&self.load_turn[r], s);
            }
        }
        for i in 0..M {
            let lambda = &self.w[7 + i];
            let d = &self.d[i];
            f[1 + i] =
                (0..3).fold(ZERO, |sum, r| sum + product::<K>(&d[r], &d[r])) - times::<K>(&self.s4, &self.params.r[i]);
            for r in 0..3 {
                force[r] += product::<K>(&d[r], lambda);
                moment[r] += product::<K>(&self.torque[i][r], lambda);
            }
        }
        for r in 0..3 {
            f[1 + M + r] = force[r];
            f[4 + M + r] = moment[r];
        }
        let constraint = (0..N1).fold(ZERO, |sum, c| sum + self.patch[c] * self.w[c][K]);
        f[7 + M] = if K == 0 { constraint - 1.0 } else { constraint };
        f
    }
}

impl<const M: usize, const N1: usize> PathExpansion<N1> for ResidualExpansion<M, N1> {
    /// The coefficient of u^k of the residual, k the number of known path coefficients, with
    /// the path's coefficient k taken as zero: -H_x x_k, which gives x_k.
    fn next_residual(&mut self) -> SVector<C, N1> {
        match self.known {
            1 => self.update_and_residual::<1>(),
            2 => self.update_and_residual::<2>(),
            3 => self.update_and_residual::<3>(),
            4 => self.update_and_residual::<4>(),
            _ => panic!("the expansion keeps {ORDERS} coefficients"),
        }
    }

    fn push(&mut self, x: &SVector<C, N1>) {
        let k = self.known;
        assert!(k < ORDERS, "the expansion keeps {ORDERS} coefficients");
        for (w, v) in self.w.iter_mut().zip(x.iter()) {
            w[k] = *v;
        }
        self.known += 1;
        match k {
            1 => self.update::<1>(),
            2 => self.update::<2>(),
            3 => self.update::<3>(),
            _ => self.update::<4>(),
        }
    }
}

impl<const M: usize, const N1: usize> SystemExpansion<N1, RingParams<Affine, M>> for ResidualExpansion<M, N1> {
    fn restart(&mut self, w: &SVector<C, N1>, moving: RingParams<Affine, M>) {
        ResidualExpansion::restart(self, w, moving);
    }
}
