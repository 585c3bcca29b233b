//! The parameter structs of the model's systems (`Params`, and the inverse problems'
//! `FreeParams` and `FixedParams`) are fields of complex numbers, 3-vectors and arrays of
//! them. What the engine asks of them (a shift p + s dp, a difference, the coefficients a
//! formula reads) goes entry by entry, so it is written once here: `Entries` pairs two fields
//! entry by entry, and `entrywise_parameters!` lists a struct's fields once to build the
//! struct's `Parameters` and its coefficients from it.

use super::Vec3;
use num_complex::Complex64 as C;

/// A field of complex entries: a number, a 3-vector, or an array of them.
pub trait Entries: Sized {
    /// The same shape with entries of type Q (as a formula reads them: `[Q; 3]` for a vector).
    type As<Q>;
    /// `f(entry of self, entry of other)` for every entry.
    fn entrywise(&self, other: &Self, f: &impl Fn(C, C) -> C) -> Self;
    /// `make(entry of self, entry of other)` for every entry, in the shape `As<Q>`.
    fn entrywise_as<Q>(&self, other: &Self, make: &impl Fn(C, C) -> Q) -> Self::As<Q>;
}

impl Entries for C {
    type As<Q> = Q;
    #[inline(always)]
    fn entrywise(&self, other: &Self, f: &impl Fn(C, C) -> C) -> Self {
        f(*self, *other)
    }
    #[inline(always)]
    fn entrywise_as<Q>(&self, other: &Self, make: &impl Fn(C, C) -> Q) -> Q {
        make(*self, *other)
    }
}

impl Entries for Vec3 {
    type As<Q> = [Q; 3];
    #[inline(always)]
    fn entrywise(&self, other: &Self, f: &impl Fn(C, C) -> C) -> Self {
        Vec3::new(f(self[0], other[0]), f(self[1], other[1]), f(self[2], other[2]))
    }
    #[inline(always)]
    fn entrywise_as<Q>(&self, other: &Self, make: &impl Fn(C, C) -> Q) -> [Q; 3] {
        std::array::from_fn(|r| make(self[r], other[r]))
    }
}

impl<E: Entries, const M: usize> Entries for [E; M] {
    type As<Q> = [E::As<Q>; M];
    #[inline(always)]
    fn entrywise(&self, other: &Self, f: &impl Fn(C, C) -> C) -> Self {
        std::array::from_fn(|i| self[i].entrywise(&other[i], f))
    }
    #[inline(always)]
    fn entrywise_as<Q>(&self, other: &Self, make: &impl Fn(C, C) -> Q) -> Self::As<Q> {
        std::array::from_fn(|i| self[i].entrywise_as(&other[i], make))
    }
}

/// For `$params<M>` whose fields are all `Entries`, and `$coefficients<Q, M>` with the same
/// fields in the shapes `Entries::As<Q>`: the inherent `entrywise` and `coefficients`, and
/// `continuation::system::Parameters` (shift p + s dp, difference to - p) from them.
macro_rules! entrywise_parameters {
    ($params:ident => $coefficients:ident { $($field:ident),+ $(,)? }) => {
        impl<const M: usize> $params<M> {
            /// `f(entry of self, entry of other)` for every entry.
            #[inline(always)]
            pub fn entrywise(
                &self,
                other: &Self,
                f: impl Fn(num_complex::Complex64, num_complex::Complex64) -> num_complex::Complex64,
            ) -> Self {
                use $crate::model::entries::Entries;
                $params { $($field: self.$field.entrywise(&other.$field, &f)),+ }
            }

            /// Each coefficient `make(c, dc)` from the entries c of self and dc of a direction dp.
            #[inline(always)]
            pub fn coefficients<Q>(
                &self,
                dp: &Self,
                make: impl Fn(num_complex::Complex64, num_complex::Complex64) -> Q,
            ) -> $coefficients<Q, M> {
                use $crate::model::entries::Entries;
                $coefficients { $($field: self.$field.entrywise_as(&dp.$field, &make)),+ }
            }
        }

        impl<const M: usize> continuation::system::Parameters for $params<M> {
            fn shifted(&self, dp: &Self, s: num_complex::Complex64) -> Self {
                self.entrywise(dp, |v, dv| v + dv * s)
            }

            fn delta(&self, to: &Self) -> Self {
                self.entrywise(to, |v, t| t - v)
            }
        }
    };
}
pub(crate) use entrywise_parameters;
