//! Lane masks: a lane's `bool` as an all-ones or zero word, and the bitwise select
//! on it. The compiler keeps these in vector registers; with `bool`s and `if`s it
//! made a branch per lane and quantity.

/// A lane mask word: all ones for `true`, zero for `false`.
#[inline(always)]
pub fn mask(b: bool) -> u64 {
    u64::from(b).wrapping_neg()
}

/// `a` where the mask `m` is all ones, `b` where it is zero, bit for bit.
#[inline(always)]
pub fn select(m: u64, a: f64, b: f64) -> f64 {
    f64::from_bits((a.to_bits() & m) | (b.to_bits() & !m))
}
