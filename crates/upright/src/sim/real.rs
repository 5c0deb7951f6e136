//! The numbers the shared physics is written over: one `f64` (the scalar engine),
//! or a chunk of lanes of them (the lane engine's vector registers,
//! `crate::sim::lanes::vector`), where every operation is the `f64` one lane by
//! lane. One source for both engines, so they do the same operations in the same
//! order and give the same bits (a NaN counting as one NaN: Rust leaves the sign
//! and payload of a NaN result open): no fused multiply-add, comparisons with the
//! `f64` operators' NaN rules, and a branch written as a [`Real::select`] or
//! [`Real::pick`] of both sides (which, on one number, is the branch). The trait
//! is sealed: the lane engine's chunk types and `f64` are its only numbers.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

mod sealed {
    /// Implemented by [`super::Real`]'s numbers only (public, unnameable outside
    /// the crate: the sealed-trait pattern).
    #[allow(unnameable_types)]
    pub trait Sealed {}
    impl Sealed for f64 {}
}
pub(crate) use sealed::Sealed;

/// One number, or lanes of numbers; see the module's documentation.
pub trait Real:
    Sealed
    + Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// A comparison's truth, lane by lane (`bool` on one number).
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// The constant `v` (in every lane).
    fn splat(v: f64) -> Self;
    /// |x| (the sign bit cleared, as `f64::abs`).
    fn abs(self) -> Self;
    /// `self < o` (false where either is NaN).
    fn less(self, o: Self) -> Self::Mask;
    /// `self > o` (false where either is NaN).
    fn greater(self, o: Self) -> Self::Mask;
    /// `self <= o` (false where either is NaN).
    fn at_most(self, o: Self) -> Self::Mask;
    /// `self >= o` (false where either is NaN).
    fn at_least(self, o: Self) -> Self::Mask;
    /// `self == o` (false where either is NaN).
    fn equal(self, o: Self) -> Self::Mask;
    /// `self != o` (true where either is NaN).
    fn differs(self, o: Self) -> Self::Mask;
    /// `a` where `m`, `b` elsewhere, bit for bit.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// [`Real::select`] of `a()` and `b()`: on one number the branch, which
    /// evaluates only its side (the scalar engine's code as it was); on lanes both.
    #[inline(always)]
    fn pick(m: Self::Mask, a: impl FnOnce() -> Self, b: impl FnOnce() -> Self) -> Self {
        Self::select(m, a(), b())
    }
}

impl Real for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn less(self, o: f64) -> bool {
        self < o
    }
    #[inline(always)]
    fn greater(self, o: f64) -> bool {
        self > o
    }
    #[inline(always)]
    fn at_most(self, o: f64) -> bool {
        self <= o
    }
    #[inline(always)]
    fn at_least(self, o: f64) -> bool {
        self >= o
    }
    #[inline(always)]
    fn equal(self, o: f64) -> bool {
        self == o
    }
    #[inline(always)]
    fn differs(self, o: f64) -> bool {
        self != o
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn pick(m: bool, a: impl FnOnce() -> f64, b: impl FnOnce() -> f64) -> f64 {
        if m {
            a()
        } else {
            b()
        }
    }
}
