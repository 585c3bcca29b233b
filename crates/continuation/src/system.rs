//! A square polynomial system with parameters, F(z; p) = 0, in projective form.
//!
//! N affine unknowns z are homogenised with one more coordinate s, w = (z s, s), N1 = N + 1:
//! equation k becomes s^d_k F_k(w / s), and the engine adds an affine patch `patch . w = 1`
//! as equation N. A system writes its N homogeneous equations once, over any `Ring` of
//! numbers, with its parameters as coefficients of a type Q that multiplies that ring:
//! complex numbers (fixed parameters) or `Affine` (parameters moving linearly along a path).
//! From that one formula the engine derives, by evaluating it on other numbers:
//! * residuals and Jacobians (`Series<2>`, one unknown seeded per column),
//! * derivatives along a parameter direction (`Series<2>` with moving parameters),
//! * the power series of a path for the Pade predictor (`expansion::SeriesExpansion`),
//! * residuals and Jacobians in double-double arithmetic (`ComplexDD`, `DualDD`).
//!
//! A system may replace the double-precision ones by faster hand-written versions (the
//! methods with default bodies below), and keep the generic ones as the reference its tests
//! hold them to.

use crate::endpoints::Symmetry;
use crate::linalg::{Layout, Lu};
use crate::numbers::ball::Jet;
use crate::numbers::double_double::{ComplexDD, DualDD};
use crate::numbers::series::{Affine, Series};
use crate::numbers::Ring;
use nalgebra::{SMatrix, SVector};
use num_complex::Complex64 as C;
use rand_chacha::ChaCha8Rng;
use std::ops::Mul;

/// A point of a parameter space in which the homotopies move linearly.
pub trait Parameters: Clone + Send + Sync {
    /// `self + s dp`.
    fn shifted(&self, dp: &Self, s: C) -> Self;
    /// `to - self`, as a direction.
    fn delta(&self, to: &Self) -> Self;
}

/// H along a path x(u) = x_0 + x_1 u + ..., built one coefficient at a time.
pub trait PathExpansion<const N: usize> {
    /// The coefficient of u^k of H(x_0 + .. + x_{k-1} u^{k-1}), k the number of coefficients
    /// pushed so far (x_0 included).
    fn next_residual(&mut self) -> SVector<C, N>;
    /// Append x_k.
    fn push(&mut self, x: &SVector<C, N>);
}

/// The path expansion of a system, started again at each accepted point of a path.
pub trait SystemExpansion<const N1: usize, Moving>: PathExpansion<N1> {
    /// Start on the path through w (x_0 = w) whose parameters move as `moving`.
    fn restart(&mut self, w: &SVector<C, N1>, moving: Moving);
}

/// A parametrised square polynomial system in projective form (see the module comment).
pub trait System<const N: usize, const N1: usize>: Sync {
    type Params: Parameters;
    /// The parameters as the formula sees them, each coefficient of type Q.
    type Coefficients<Q: Copy>: Clone;
    /// The equivalence under which end points are compared (e.g. a sign symmetry).
    type Symmetry: Symmetry<N>;
    /// The path expansion of the Pade predictor: `expansion::SeriesExpansion` on the generic
    /// formula, or a faster one of the system's own.
    type Expansion<'a>: SystemExpansion<N1, Self::Coefficients<Affine>>
    where
        Self: 'a;

    /// Each coefficient `make(c, dc)` from the entries c of p and dc of a direction dp.
    fn coefficients<Q: Copy>(
        &self,
        p: &Self::Params,
        dp: &Self::Params,
        make: impl Fn(C, C) -> Q,
    ) -> Self::Coefficients<Q>;

    /// The N homogeneous equations at w in entries 0..N; entry N, the patch, is the engine's
    /// (leave it zero).
    fn equations<T: Ring + Mul<Q, Output = T>, Q: Copy>(&self, w: &[T; N1], p: &Self::Coefficients<Q>) -> [T; N1];

    /// Largest residual of the affine equations at z, each relative to the size of its
    /// terms: the acceptance test of end points.
    fn relative_residual(&self, z: &SVector<C, N>, p: &Self::Params) -> f64;

    /// A random complex parameter point (monodromy loops, detours of re-tracking rounds).
    fn random_point(&self, rng: &mut ChaCha8Rng) -> Self::Params;

    /// Parameter points that a segment from `from` to `to` passes through, in order; none by
    /// default. A path moves at a speed proportional to the change of the parameters relative
    /// to their size, so a parameter that grows from 0 to 1e8 along one segment asks for
    /// steps below `min_step` at its start. A system whose parameters can change by orders
    /// of magnitude splits such a segment into legs that each change them by a bounded
    /// factor (`parameter_homotopy::track_through` follows them).
    fn waypoints(&self, _from: &Self::Params, _to: &Self::Params) -> Vec<Self::Params> {
        Vec::new()
    }

    /// An expansion for paths on the patch, parameters moving as `moving`.
    fn expansion<'a>(&'a self, patch: &SVector<C, N1>, moving: Self::Coefficients<Affine>) -> Self::Expansion<'a>;

    /// The homogeneous residual (patch included) and its Jacobian, in the order of the
    /// equations and unknowns.
    fn homogeneous_residual_and_jacobian(
        &self,
        w: &SVector<C, N1>,
        p: &Self::Params,
        patch: &SVector<C, N1>,
    ) -> (SVector<C, N1>, SMatrix<C, N1, N1>) {
        generic_residual_and_jacobian(self, w, p, patch)
    }

    /// The same written into `f` and `jac`, the Jacobian stored as `jacobian_layout` says:
    /// the tracker's inner loop.
    fn homogeneous_residual_and_jacobian_into(
        &self,
        w: &SVector<C, N1>,
        p: &Self::Params,
        patch: &SVector<C, N1>,
        f: &mut SVector<C, N1>,
        jac: &mut SMatrix<C, N1, N1>,
    ) {
        (*f, *jac) = self.homogeneous_residual_and_jacobian(w, p, patch);
    }

    /// The degrees d_k of the N homogeneous equations, if the system states them. The
    /// double-double Jacobian is then its affine one (`affine_jacobian_on`) scaled by
    /// s^(d_k - 1), with one dual pass for the column of s, instead of a dual pass of the
    /// formula per unknown.
    fn homogeneous_degrees(&self) -> Option<[u32; N]> {
        None
    }

    /// Unknowns that each equation holds with degree at most one (the multipliers of a
    /// balance), if the system has some (see `LinearUnknowns`).
    fn linear_unknowns(&self) -> Option<LinearUnknowns<N>> {
        None
    }

    /// Where `homogeneous_residual_and_jacobian_into` stores the Jacobian's entries.
    fn jacobian_layout(&self) -> Layout<N1> {
        Layout::dense()
    }

    /// Factorise a Jacobian written by `homogeneous_residual_and_jacobian_into`.
    fn factorise_jacobian(&self, lu: &mut Lu<N1>) -> bool {
        lu.factorise_in_place()
    }

    /// The derivative of the homogeneous equations along the parameter direction dp (zero
    /// in the patch row).
    fn homogeneous_parameter_derivative(
        &self,
        w: &SVector<C, N1>,
        p: &Self::Params,
        dp: &Self::Params,
    ) -> SVector<C, N1> {
        generic_parameter_derivative(self, w, p, dp)
    }

    /// The affine Jacobian F'(z) (s = 1) on a ring, column by column: jac[k][row] is
    /// dF_row / dz_k. The certificates evaluate it on balls over a box. By default the
    /// formula on jets (value and gradient through every operation); a system that writes its
    /// derivatives out spares those passes, and its tests hold it to this default.
    fn affine_jacobian_on<T: Ring + Mul<C, Output = T>>(&self, z: &[T; N], p: &Self::Coefficients<C>) -> [[T; N]; N] {
        jet_affine_jacobian(self, z, p)
    }

    /// The affine equations F(z; p) and their Jacobian (the homogeneous ones at s = 1).
    fn residual_and_jacobian(&self, z: &SVector<C, N>, p: &Self::Params) -> (SVector<C, N>, SMatrix<C, N, N>) {
        let w = SVector::<C, N1>::from_fn(|i, _| if i < N { z[i] } else { C::new(1.0, 0.0) });
        let (f, jac) = generic_residual_and_jacobian(self, &w, p, &SVector::zeros());
        (
            f.fixed_rows::<N>(0).into_owned(),
            jac.fixed_view::<N, N>(0, 0).into_owned(),
        )
    }
}

/// Unknowns l (entries `unknowns` of z) that each affine equation holds with degree at most
/// one, and the equations that hold them. Where they are huge, two roots can be neighbours
/// through infinity in l alone (the tensions of a cable robot on either side of a
/// configuration where its cables' wrenches are dependent), and close in the chart where l
/// is projective: l = l^ / mu, each equation k that holds l multiplied by mu.
#[derive(Clone, Debug)]
pub struct LinearUnknowns<const N: usize> {
    pub unknowns: std::ops::Range<usize>,
    pub in_equation: [bool; N],
}

/// The affine Jacobian on a ring from the generic formula evaluated on jets: the default
/// of `System::affine_jacobian_on`, and the reference for hand-written ones.
pub fn jet_affine_jacobian<S, T, const N: usize, const N1: usize>(
    system: &S,
    z: &[T; N],
    p: &S::Coefficients<C>,
) -> [[T; N]; N]
where
    S: System<N, N1> + ?Sized,
    T: Ring + Mul<C, Output = T>,
{
    let w: [Jet<T, N>; N1] = std::array::from_fn(|i| {
        if i < N {
            Jet::variable(z[i], i)
        } else {
            Jet::constant(C::new(1.0, 0.0))
        }
    });
    let f = system.equations(&w, p);
    std::array::from_fn(|k| std::array::from_fn(|row| f[row].d[k]))
}

/// The patch equation `patch . w - 1` on a ring.
#[inline(always)]
pub fn patch_equation<T: Ring, const N1: usize>(w: &[T; N1], patch: &SVector<C, N1>) -> T {
    let mut constraint = T::constant(C::new(-1.0, 0.0));
    for c in 0..N1 {
        constraint = constraint + w[c].scale(patch[c]);
    }
    constraint
}

/// The homogeneous residual (patch included) on a ring.
pub fn residual_on<S, T, Q, const N: usize, const N1: usize>(
    system: &S,
    w: &[T; N1],
    p: &S::Coefficients<Q>,
    patch: &SVector<C, N1>,
) -> [T; N1]
where
    S: System<N, N1> + ?Sized,
    T: Ring + Mul<Q, Output = T>,
    Q: Copy,
{
    let mut f = system.equations(w, p);
    f[N] = patch_equation(w, patch);
    f
}

/// Residual and Jacobian from the generic formula on series of two terms, one column each.
pub fn generic_residual_and_jacobian<S, const N: usize, const N1: usize>(
    system: &S,
    w: &SVector<C, N1>,
    p: &S::Params,
    patch: &SVector<C, N1>,
) -> (SVector<C, N1>, SMatrix<C, N1, N1>)
where
    S: System<N, N1> + ?Sized,
{
    let fixed = system.coefficients(p, p, |c, _| c);
    let mut f = SVector::<C, N1>::zeros();
    let mut jac = SMatrix::<C, N1, N1>::zeros();
    for k in 0..N1 {
        let seeded: [Series<2>; N1] =
            std::array::from_fn(|i| Series::linear(w[i], C::new(if i == k { 1.0 } else { 0.0 }, 0.0)));
        let column = residual_on(system, &seeded, &fixed, patch);
        for r in 0..N1 {
            if k == 0 {
                f[r] = column[r].0[0];
            }
            jac[(r, k)] = column[r].0[1];
        }
    }
    (f, jac)
}

/// The derivative along dp from the generic formula, the parameters moving as p + u dp.
pub fn generic_parameter_derivative<S, const N: usize, const N1: usize>(
    system: &S,
    w: &SVector<C, N1>,
    p: &S::Params,
    dp: &S::Params,
) -> SVector<C, N1>
where
    S: System<N, N1> + ?Sized,
{
    let moving = system.coefficients(p, dp, |c0, c1| Affine { c0, c1 });
    let constant: [Series<2>; N1] = std::array::from_fn(|i| Series::linear(w[i], C::new(0.0, 0.0)));
    let f = system.equations(&constant, &moving);
    SVector::from_fn(|r, _| if r < N { f[r].0[1] } else { C::new(0.0, 0.0) })
}

/// The homogeneous residual evaluated in double-double arithmetic, rounded to doubles.
pub fn extended_residual<S, const N: usize, const N1: usize>(
    system: &S,
    w: &SVector<C, N1>,
    p: &S::Params,
    patch: &SVector<C, N1>,
) -> SVector<C, N1>
where
    S: System<N, N1> + ?Sized,
{
    let fixed = system.coefficients(p, p, |c, _| c);
    let wide: [ComplexDD; N1] = std::array::from_fn(|i| ComplexDD::new(w[i]));
    let f = residual_on(system, &wide, &fixed, patch);
    SVector::from_fn(|i, _| f[i].to_c())
}

/// Below this |s| / |w| the affine point w / s of `extended_residual_and_jacobian` is left
/// alone (it is near overflow at s = 0): the Jacobian is taken by dual numbers throughout.
const AFFINE_JACOBIAN_DOWN_TO: f64 = 1e-12;

/// The homogeneous residual and its Jacobian (column-major) in double-double arithmetic:
/// for a system that states its degrees, the residual and the column of s from one dual
/// pass and the other columns from its affine Jacobian at z = w / s, since
/// dH_k/dw_c = s^(d_k - 1) dF_k/dz_c; else `dual_extended_residual_and_jacobian`.
pub fn extended_residual_and_jacobian<S, const N: usize, const N1: usize>(
    system: &S,
    w: &[ComplexDD; N1],
    p: &S::Params,
    patch: &SVector<C, N1>,
) -> ([ComplexDD; N1], [[ComplexDD; N1]; N1])
where
    S: System<N, N1> + ?Sized,
{
    let Some(degrees) = system.homogeneous_degrees() else {
        return dual_extended_residual_and_jacobian(system, w, p, patch);
    };
    let size = w.iter().map(|c| c.to_c().norm_sqr()).sum::<f64>().sqrt();
    let s = w[N];
    if s.to_c().norm() <= AFFINE_JACOBIAN_DOWN_TO * size {
        return dual_extended_residual_and_jacobian(system, w, p, patch);
    }
    let zero = ComplexDD::new(C::new(0.0, 0.0));
    let one = ComplexDD::new(C::new(1.0, 0.0));
    let fixed = system.coefficients(p, p, |c0, _| Affine {
        c0,
        c1: C::new(0.0, 0.0),
    });
    let along_s: [DualDD; N1] = std::array::from_fn(|i| DualDD {
        v: w[i],
        d: if i == N { one } else { zero },
    });
    let column_s = residual_on(system, &along_s, &fixed, patch);
    let inverse = s.inv();
    let z: [ComplexDD; N] = std::array::from_fn(|i| w[i] * inverse);
    let affine = system.affine_jacobian_on(&z, &system.coefficients(p, p, |c, _| c));
    // s^(d_k - 1), row by row
    let scales: [ComplexDD; N] = std::array::from_fn(|row| (1..degrees[row]).fold(one, |power, _| power * s));
    let jac = std::array::from_fn(|c| {
        if c == N {
            return column_s.map(|e| e.d);
        }
        std::array::from_fn(|row| {
            if row == N {
                ComplexDD::new(patch[c])
            } else {
                affine[c][row] * scales[row]
            }
        })
    });
    (column_s.map(|e| e.v), jac)
}

/// The homogeneous residual and its Jacobian (column-major) in double-double arithmetic,
/// by dual numbers on the generic formula, one pass per unknown: the reference.
pub fn dual_extended_residual_and_jacobian<S, const N: usize, const N1: usize>(
    system: &S,
    w: &[ComplexDD; N1],
    p: &S::Params,
    patch: &SVector<C, N1>,
) -> ([ComplexDD; N1], [[ComplexDD; N1]; N1])
where
    S: System<N, N1> + ?Sized,
{
    let zero = ComplexDD::new(C::new(0.0, 0.0));
    let fixed = system.coefficients(p, p, |c0, _| Affine {
        c0,
        c1: C::new(0.0, 0.0),
    });
    let mut f = [zero; N1];
    let jac = std::array::from_fn(|k| {
        let along: [DualDD; N1] = std::array::from_fn(|i| DualDD {
            v: w[i],
            d: if i == k { ComplexDD::new(C::new(1.0, 0.0)) } else { zero },
        });
        let column = residual_on(system, &along, &fixed, patch);
        if k == 0 {
            f = column.map(|c| c.v);
        }
        column.map(|c| c.d)
    });
    (f, jac)
}

/// The derivative of the homogeneous equations along dp in double-double arithmetic, by
/// dual numbers in the parameters (entry N, the patch's, is zero).
pub fn extended_parameter_derivative<S, const N: usize, const N1: usize>(
    system: &S,
    w: &[ComplexDD; N1],
    p: &S::Params,
    dp: &S::Params,
) -> [ComplexDD; N1]
where
    S: System<N, N1> + ?Sized,
{
    let zero = ComplexDD::new(C::new(0.0, 0.0));
    let moving = system.coefficients(p, dp, |c0, c1| Affine { c0, c1 });
    let constant: [DualDD; N1] = std::array::from_fn(|i| DualDD { v: w[i], d: zero });
    let f = system.equations(&constant, &moving);
    std::array::from_fn(|r| if r < N { f[r].d } else { zero })
}

/// The affine equations F(z; p) from the generic formula (the homogeneous ones at s = 1).
pub fn affine_residual<S, const N: usize, const N1: usize>(
    system: &S,
    z: &SVector<C, N>,
    p: &S::Params,
) -> SVector<C, N>
where
    S: System<N, N1> + ?Sized,
{
    let fixed = system.coefficients(p, p, |c, _| c);
    let w: [C; N1] = std::array::from_fn(|i| if i < N { z[i] } else { C::new(1.0, 0.0) });
    let f = system.equations(&w, &fixed);
    SVector::from_fn(|r, _| f[r])
}

/// The homogeneous residual and Jacobian (patch included) from the affine ones at z = w / s,
/// by Euler's formula: for a system with a hand-written affine Jacobian. Equation k of degree
/// d_k is s^d_k F_k(w / s), so dH_k/dw_c = s^(d_k - 1) dF_k/dz_c and
/// dH_k/ds = s^(d_k - 1) (d_k F_k - sum_c dF_k/dz_c z_c).
pub fn homogenised<const N: usize, const N1: usize>(
    affine: impl FnOnce(&SVector<C, N>) -> (SVector<C, N>, SMatrix<C, N, N>),
    degrees: &[i32; N],
    w: &SVector<C, N1>,
    patch: &SVector<C, N1>,
) -> (SVector<C, N1>, SMatrix<C, N1, N1>) {
    let s = w[N];
    let z = SVector::<C, N>::from_fn(|i, _| w[i] / s);
    let (f, j) = affine(&z);
    let mut h = SVector::<C, N1>::zeros();
    let mut jac = SMatrix::<C, N1, N1>::zeros();
    for k in 0..N {
        let d = degrees[k];
        let scale = s.powi(d - 1);
        h[k] = f[k] * scale * s;
        let mut euler = f[k] * d as f64;
        for c in 0..N {
            jac[(k, c)] = j[(k, c)] * scale;
            euler -= j[(k, c)] * z[c];
        }
        jac[(k, N)] = euler * scale;
    }
    h[N] = patch.dot(w) - 1.0;
    for c in 0..N1 {
        jac[(N, c)] = patch[c];
    }
    (h, jac)
}

/// The affine coordinates (z, s = 1) in homogeneous form, for the generic formula on any
/// numbers (balls in `certify` and `multiplicity`).
pub fn homogeneous_box<T: Copy, const N: usize, const N1: usize>(z: [T; N], one: T) -> [T; N1] {
    std::array::from_fn(|i| if i < N { z[i] } else { one })
}
