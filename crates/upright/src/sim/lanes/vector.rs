//! Chunks of lanes the kernel computes on: [`Real`] numbers that are a vector
//! register of lanes (`Z8`: eight in an AVX-512 register, `Y4`: four in an AVX2
//! one), an array of lanes in plain Rust (`L`, the portable path), or two chunks
//! of a kind side by side (`Pair`). Every operation is the `f64` one lane by
//! lane (no fused multiply-add, the `f64` operators' comparisons), so the shared
//! physics gives the scalar engine's bits on every chunk (a NaN counting as one
//! NaN: Rust leaves the sign and payload of a NaN result open, and every output
//! prints it as `NaN`). The kernel keeps its lanes' quantities in arrays and
//! computes a step chunk by chunk ([`Chunk::load`], [`Chunk::store`]): within a
//! chunk every value stays in a register, where arrays of 16 lanes spilled to the
//! stack between the model's evaluations.
//!
//! `Z8` and `Y4` are made only inside the lane engine's `#[target_feature]`
//! functions for their instruction set, which run only where it was detected
//! (`super::Lanes::resolve`): their methods use its instructions.

use crate::sim::real::{Real, Sealed};
use std::ops::{Neg, Not};

/// A chunk of lanes; see the module's documentation.
pub trait Chunk: Real {
    /// Lanes in a chunk.
    const LANES: usize;
    /// The chunk from `a[..LANES]`.
    fn load(a: &[f64]) -> Self;
    /// The chunk into `a[..LANES]`.
    fn store(self, a: &mut [f64]);
    /// The mask of the mask words (all ones or zero, `super::mask::mask`)
    /// `w[..LANES]`.
    fn mask(w: &[u64]) -> Self::Mask;
    /// `m` as mask words into `w[..LANES]`.
    fn store_mask(m: Self::Mask, w: &mut [u64]);
    /// `m` as bits, lane `l` in bit `l`.
    fn bits(m: Self::Mask) -> u64;
    /// Whether any lane of `m` is set.
    #[inline(always)]
    fn any(m: Self::Mask) -> bool {
        Self::bits(m) != 0
    }
}

/// N numbers in plain Rust, one per lane (the portable path's chunk, the whole
/// set of lanes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct L<const N: usize>(pub [f64; N]);

/// N truth values, one per lane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct M<const N: usize>([bool; N]);

#[allow(clippy::assign_op_pattern)] // (one macro for every operator)
mod lane_ops {
    use super::{L, M};
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Sub};

    macro_rules! lane_op {
        ($t:ident, $tr:ident, $f:ident, $op:tt) => {
            impl<const N: usize> $tr for $t<N> {
                type Output = $t<N>;
                #[inline(always)]
                fn $f(self, o: $t<N>) -> $t<N> {
                    let mut r = self.0;
                    for (r, o) in r.iter_mut().zip(o.0) {
                        *r = *r $op o;
                    }
                    $t(r)
                }
            }
        };
    }
    lane_op!(L, Add, add, +);
    lane_op!(L, Sub, sub, -);
    lane_op!(L, Mul, mul, *);
    lane_op!(L, Div, div, /);
    lane_op!(M, BitAnd, bitand, &);
    lane_op!(M, BitOr, bitor, |);
}

impl<const N: usize> Neg for L<N> {
    type Output = L<N>;
    #[inline(always)]
    fn neg(self) -> L<N> {
        let mut r = self.0;
        for v in &mut r {
            *v = -*v;
        }
        L(r)
    }
}

impl<const N: usize> Not for M<N> {
    type Output = M<N>;
    #[inline(always)]
    fn not(self) -> M<N> {
        let mut r = self.0;
        for v in &mut r {
            *v = !*v;
        }
        M(r)
    }
}

/// `f(a[l], b[l])` for every lane.
#[inline(always)]
fn lanewise<const N: usize>(a: L<N>, b: L<N>, f: impl Fn(f64, f64) -> bool) -> M<N> {
    let mut m = [false; N];
    for ((m, a), b) in m.iter_mut().zip(a.0).zip(b.0) {
        *m = f(a, b);
    }
    M(m)
}

impl<const N: usize> Sealed for L<N> {}

impl<const N: usize> Real for L<N> {
    type Mask = M<N>;
    #[inline(always)]
    fn splat(v: f64) -> L<N> {
        L([v; N])
    }
    #[inline(always)]
    fn abs(self) -> L<N> {
        let mut r = self.0;
        for v in &mut r {
            *v = v.abs();
        }
        L(r)
    }
    #[inline(always)]
    fn less(self, o: L<N>) -> M<N> {
        lanewise(self, o, |a, b| a < b)
    }
    #[inline(always)]
    fn greater(self, o: L<N>) -> M<N> {
        lanewise(self, o, |a, b| a > b)
    }
    #[inline(always)]
    fn at_most(self, o: L<N>) -> M<N> {
        lanewise(self, o, |a, b| a <= b)
    }
    #[inline(always)]
    fn at_least(self, o: L<N>) -> M<N> {
        lanewise(self, o, |a, b| a >= b)
    }
    #[inline(always)]
    fn equal(self, o: L<N>) -> M<N> {
        lanewise(self, o, |a, b| a == b)
    }
    #[inline(always)]
    fn differs(self, o: L<N>) -> M<N> {
        lanewise(self, o, |a, b| a != b)
    }
    #[inline(always)]
    fn select(m: M<N>, a: L<N>, b: L<N>) -> L<N> {
        let mut r = b.0;
        for ((r, a), m) in r.iter_mut().zip(a.0).zip(m.0) {
            if m {
                *r = a;
            }
        }
        L(r)
    }
}

impl<const N: usize> Chunk for L<N> {
    const LANES: usize = N;
    #[inline(always)]
    fn load(a: &[f64]) -> L<N> {
        let mut r = [0.0; N];
        r.copy_from_slice(&a[..N]);
        L(r)
    }
    #[inline(always)]
    fn store(self, a: &mut [f64]) {
        a[..N].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn mask(w: &[u64]) -> M<N> {
        let mut r = [false; N];
        for (r, &w) in r.iter_mut().zip(&w[..N]) {
            *r = w != 0;
        }
        M(r)
    }
    #[inline(always)]
    fn store_mask(m: M<N>, w: &mut [u64]) {
        for (w, &b) in w[..N].iter_mut().zip(&m.0) {
            *w = u64::from(b).wrapping_neg();
        }
    }
    #[inline(always)]
    fn bits(m: M<N>) -> u64 {
        let mut bits = 0;
        for (l, &b) in m.0.iter().enumerate() {
            bits |= u64::from(b) << l;
        }
        bits
    }
}

/// Two chunks side by side (the first's lanes, then the second's), every
/// operation done on both, in the same order on each half, so each lane gets the
/// same bits as in a single chunk. The halves' dependency chains (RK4's stages,
/// the polynomials' Horner steps, θ̈'s division) are independent, and their
/// instructions come interleaved; on AVX2 that ran the lane engine faster than
/// one chunk at a time, on AVX-512 not (docs/performance.md, "Session 12").
#[derive(Clone, Copy)]
pub struct Pair<V>(V, V);

/// [`Pair`]'s truth values: each half's.
#[derive(Clone, Copy)]
pub struct PairMask<M>(M, M);

mod pair_ops {
    use super::{Pair, PairMask};
    use crate::sim::real::Real;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    macro_rules! pair_op {
        ($tr:ident, $f:ident) => {
            impl<V: Real> $tr for Pair<V> {
                type Output = Pair<V>;
                #[inline(always)]
                fn $f(self, o: Pair<V>) -> Pair<V> {
                    Pair(self.0.$f(o.0), self.1.$f(o.1))
                }
            }
        };
    }
    pair_op!(Add, add);
    pair_op!(Sub, sub);
    pair_op!(Mul, mul);
    pair_op!(Div, div);

    macro_rules! mask_op {
        ($tr:ident, $f:ident) => {
            impl<M: $tr<Output = M>> $tr for PairMask<M> {
                type Output = PairMask<M>;
                #[inline(always)]
                fn $f(self, o: PairMask<M>) -> PairMask<M> {
                    PairMask(self.0.$f(o.0), self.1.$f(o.1))
                }
            }
        };
    }
    mask_op!(BitAnd, bitand);
    mask_op!(BitOr, bitor);

    impl<V: Real> Neg for Pair<V> {
        type Output = Pair<V>;
        #[inline(always)]
        fn neg(self) -> Pair<V> {
            Pair(-self.0, -self.1)
        }
    }

    impl<M: Not<Output = M>> Not for PairMask<M> {
        type Output = PairMask<M>;
        #[inline(always)]
        fn not(self) -> PairMask<M> {
            PairMask(!self.0, !self.1)
        }
    }
}

impl<V: Chunk> Sealed for Pair<V> {}

/// [`Real`]'s comparisons on a [`Pair`]: each half's.
macro_rules! pair_comparisons {
    ($($f:ident),*) => {
        $(
            #[inline(always)]
            fn $f(self, o: Pair<V>) -> Self::Mask {
                PairMask(self.0.$f(o.0), self.1.$f(o.1))
            }
        )*
    };
}

impl<V: Chunk> Real for Pair<V> {
    type Mask = PairMask<V::Mask>;
    #[inline(always)]
    fn splat(v: f64) -> Pair<V> {
        Pair(V::splat(v), V::splat(v))
    }
    #[inline(always)]
    fn abs(self) -> Pair<V> {
        Pair(self.0.abs(), self.1.abs())
    }
    pair_comparisons!(less, greater, at_most, at_least, equal, differs);
    #[inline(always)]
    fn select(m: Self::Mask, a: Pair<V>, b: Pair<V>) -> Pair<V> {
        Pair(V::select(m.0, a.0, b.0), V::select(m.1, a.1, b.1))
    }
}

impl<V: Chunk> Chunk for Pair<V> {
    const LANES: usize = 2 * V::LANES;
    #[inline(always)]
    fn load(a: &[f64]) -> Pair<V> {
        Pair(V::load(a), V::load(&a[V::LANES..]))
    }
    #[inline(always)]
    fn store(self, a: &mut [f64]) {
        let (lo, hi) = a.split_at_mut(V::LANES);
        self.0.store(lo);
        self.1.store(hi);
    }
    #[inline(always)]
    fn mask(w: &[u64]) -> Self::Mask {
        PairMask(V::mask(w), V::mask(&w[V::LANES..]))
    }
    #[inline(always)]
    fn store_mask(m: Self::Mask, w: &mut [u64]) {
        let (lo, hi) = w.split_at_mut(V::LANES);
        V::store_mask(m.0, lo);
        V::store_mask(m.1, hi);
    }
    #[inline(always)]
    fn bits(m: Self::Mask) -> u64 {
        V::bits(m.0) | (V::bits(m.1) << V::LANES)
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{Y4, Z8};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Chunk;
    use crate::sim::real::{Real, Sealed};
    use std::arch::x86_64::*;
    use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

    // SAFETY (every `unsafe` block below): `Z8` is made only in functions compiled
    // for AVX-512F and `Y4` only in functions compiled for AVX2 or AVX-512F
    // (which implies AVX2; `Lanes::supported` checks both), which run only where
    // the instruction set was detected (the module's documentation); the loads
    // and stores are within the slices, whose lengths are checked first.

    /// Eight lanes in an AVX-512 register.
    #[derive(Clone, Copy)]
    pub struct Z8(__m512d);

    /// Four lanes in an AVX2 register.
    #[derive(Clone, Copy)]
    pub struct Y4(__m256d);

    /// Four lanes' truth values, all ones or zero per lane.
    #[derive(Clone, Copy)]
    pub struct Y4Mask(__m256d);

    macro_rules! vector_op {
        ($t:ident, $tr:ident, $f:ident, $intrinsic:ident) => {
            impl $tr for $t {
                type Output = $t;
                #[inline(always)]
                fn $f(self, o: $t) -> $t {
                    unsafe { $t($intrinsic(self.0, o.0)) }
                }
            }
        };
    }
    vector_op!(Z8, Add, add, _mm512_add_pd);
    vector_op!(Z8, Sub, sub, _mm512_sub_pd);
    vector_op!(Z8, Mul, mul, _mm512_mul_pd);
    vector_op!(Z8, Div, div, _mm512_div_pd);
    vector_op!(Y4, Add, add, _mm256_add_pd);
    vector_op!(Y4, Sub, sub, _mm256_sub_pd);
    vector_op!(Y4, Mul, mul, _mm256_mul_pd);
    vector_op!(Y4, Div, div, _mm256_div_pd);
    vector_op!(Y4Mask, BitAnd, bitand, _mm256_and_pd);
    vector_op!(Y4Mask, BitOr, bitor, _mm256_or_pd);

    impl Neg for Z8 {
        type Output = Z8;
        /// The sign bit flipped, as `f64`'s `-` (AVX-512F has no `xor_pd`).
        #[inline(always)]
        fn neg(self) -> Z8 {
            unsafe {
                let sign = _mm512_set1_epi64(i64::MIN);
                Z8(_mm512_castsi512_pd(_mm512_xor_si512(
                    _mm512_castpd_si512(self.0),
                    sign,
                )))
            }
        }
    }

    impl Neg for Y4 {
        type Output = Y4;
        /// The sign bit flipped, as `f64`'s `-`.
        #[inline(always)]
        fn neg(self) -> Y4 {
            unsafe { Y4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
        }
    }

    impl Not for Y4Mask {
        type Output = Y4Mask;
        #[inline(always)]
        fn not(self) -> Y4Mask {
            unsafe {
                let ones = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
                Y4Mask(_mm256_xor_pd(self.0, ones))
            }
        }
    }

    impl Sealed for Z8 {}
    impl Sealed for Y4 {}

    impl Real for Z8 {
        /// One bit per lane (an AVX-512 mask register).
        type Mask = u8;
        #[inline(always)]
        fn splat(v: f64) -> Z8 {
            unsafe { Z8(_mm512_set1_pd(v)) }
        }
        #[inline(always)]
        fn abs(self) -> Z8 {
            unsafe { Z8(_mm512_abs_pd(self.0)) }
        }
        #[inline(always)]
        fn less(self, o: Z8) -> u8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn greater(self, o: Z8) -> u8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn at_most(self, o: Z8) -> u8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn at_least(self, o: Z8) -> u8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_GE_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn equal(self, o: Z8) -> u8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_EQ_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn differs(self, o: Z8) -> u8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_NEQ_UQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn select(m: u8, a: Z8, b: Z8) -> Z8 {
            // (The blend takes its second operand where the mask is set.)
            unsafe { Z8(_mm512_mask_blend_pd(m, b.0, a.0)) }
        }
    }

    impl Chunk for Z8 {
        const LANES: usize = 8;
        #[inline(always)]
        fn load(a: &[f64]) -> Z8 {
            let a = &a[..8];
            unsafe { Z8(_mm512_loadu_pd(a.as_ptr())) }
        }
        #[inline(always)]
        fn store(self, a: &mut [f64]) {
            let a = &mut a[..8];
            unsafe { _mm512_storeu_pd(a.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn mask(w: &[u64]) -> u8 {
            let w = &w[..8];
            unsafe {
                let v = _mm512_loadu_si512(w.as_ptr().cast());
                _mm512_test_epi64_mask(v, v)
            }
        }
        #[inline(always)]
        fn store_mask(m: u8, w: &mut [u64]) {
            let w = &mut w[..8];
            unsafe {
                let words = _mm512_maskz_mov_epi64(m, _mm512_set1_epi64(-1));
                _mm512_storeu_si512(w.as_mut_ptr().cast(), words);
            }
        }
        #[inline(always)]
        fn bits(m: u8) -> u64 {
            u64::from(m)
        }
    }

    impl Real for Y4 {
        type Mask = Y4Mask;
        #[inline(always)]
        fn splat(v: f64) -> Y4 {
            unsafe { Y4(_mm256_set1_pd(v)) }
        }
        #[inline(always)]
        fn abs(self) -> Y4 {
            unsafe { Y4(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)) }
        }
        #[inline(always)]
        fn less(self, o: Y4) -> Y4Mask {
            unsafe { Y4Mask(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn greater(self, o: Y4) -> Y4Mask {
            unsafe { Y4Mask(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn at_most(self, o: Y4) -> Y4Mask {
            unsafe { Y4Mask(_mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn at_least(self, o: Y4) -> Y4Mask {
            unsafe { Y4Mask(_mm256_cmp_pd::<_CMP_GE_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn equal(self, o: Y4) -> Y4Mask {
            unsafe { Y4Mask(_mm256_cmp_pd::<_CMP_EQ_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn differs(self, o: Y4) -> Y4Mask {
            unsafe { Y4Mask(_mm256_cmp_pd::<_CMP_NEQ_UQ>(self.0, o.0)) }
        }
        #[inline(always)]
        fn select(m: Y4Mask, a: Y4, b: Y4) -> Y4 {
            // (The blend takes its second operand where the mask's sign bit is set.)
            unsafe { Y4(_mm256_blendv_pd(b.0, a.0, m.0)) }
        }
    }

    impl Chunk for Y4 {
        const LANES: usize = 4;
        #[inline(always)]
        fn load(a: &[f64]) -> Y4 {
            let a = &a[..4];
            unsafe { Y4(_mm256_loadu_pd(a.as_ptr())) }
        }
        #[inline(always)]
        fn store(self, a: &mut [f64]) {
            let a = &mut a[..4];
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn mask(w: &[u64]) -> Y4Mask {
            // (A mask word is all ones or zero: its sign bit is the blend's.)
            let w = &w[..4];
            unsafe { Y4Mask(_mm256_loadu_pd(w.as_ptr().cast())) }
        }
        #[inline(always)]
        fn store_mask(m: Y4Mask, w: &mut [u64]) {
            let w = &mut w[..4];
            unsafe { _mm256_storeu_pd(w.as_mut_ptr().cast(), m.0) }
        }
        #[inline(always)]
        fn bits(m: Y4Mask) -> u64 {
            unsafe { _mm256_movemask_pd(m.0) as u64 }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every chunk type this machine runs gives the `f64` operations' bits, lane
    /// by lane, on values that tell the NaN, signed-zero and infinity rules apart.
    #[test]
    fn chunks_compute_as_f64_lane_by_lane() {
        let a = [1.5, -0.0, f64::NAN, f64::INFINITY, -2.25, 0.0, 3e-310, -7.0];
        let b = [1.5, 0.0, 1.0, f64::INFINITY, 4.0, f64::NAN, -1e300, 2.0];
        check::<L<8>>(&a, &b);
        check::<Pair<L<4>>>(&a, &b);
        #[cfg(target_arch = "x86_64")]
        {
            if is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 was detected.
                unsafe { check_avx2(&a, &b) };
            }
            if is_x86_feature_detected!("avx512f") {
                // SAFETY: AVX-512F was detected.
                unsafe { check_avx512(&a, &b) };
            }
        }
    }

    /// Protects the soundness of the chunks' raw loads and stores: a slice too
    /// short for a chunk panics before any pointer is used.
    #[test]
    fn a_slice_too_short_for_a_chunk_panics() {
        fn panics(f: impl FnOnce()) -> bool {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).is_err()
        }
        #[inline(always)]
        fn short_slices_panic<V: Chunk>() -> bool {
            let (a, w) = ([1.0; 16], [0u64; 16]);
            let n = V::LANES - 1;
            panics(|| {
                let _ = V::load(&a[..n]);
            }) && panics(|| V::splat(1.0).store(&mut [0.0; 16][..n]))
                && panics(|| {
                    let _ = V::bits(V::mask(&w[..n]));
                })
                && panics(|| V::store_mask(V::mask(&w), &mut [0; 16][..n]))
        }
        assert!(short_slices_panic::<L<4>>());
        assert!(short_slices_panic::<Pair<L<4>>>());
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2")]
            unsafe fn avx2() -> bool {
                short_slices_panic::<Y4>() && short_slices_panic::<Pair<Y4>>()
            }
            #[target_feature(enable = "avx512f")]
            unsafe fn avx512() -> bool {
                short_slices_panic::<Z8>()
            }
            if is_x86_feature_detected!("avx2") {
                // SAFETY: AVX2 was detected.
                assert!(unsafe { avx2() });
            }
            if is_x86_feature_detected!("avx512f") {
                // SAFETY: AVX-512F was detected.
                assert!(unsafe { avx512() });
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn check_avx2(a: &[f64; 8], b: &[f64; 8]) {
        check::<Y4>(a, b);
        check::<Pair<Y4>>(a, b);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn check_avx512(a: &[f64; 8], b: &[f64; 8]) {
        check::<Z8>(a, b);
    }

    /// The lanes a mask picks: the two halves of the eight differ, and so do the
    /// two halves of each four, so a chunk (or a `Pair`'s half) that read the
    /// wrong part of the mask fails.
    const PICK: [bool; 8] = [true, false, false, true, false, true, true, false];

    #[inline(always)]
    fn check<V: Chunk>(a: &[f64; 8], b: &[f64; 8]) {
        for c in (0..8).step_by(V::LANES) {
            let (x, y) = (V::load(&a[c..]), V::load(&b[c..]));
            let m = x.less(y) | !x.differs(y);
            let got = [
                x + y,
                x - y,
                x * y,
                x / y,
                -x,
                x.abs(),
                V::select(x.greater(y), x, y),
                V::select(m, x, y),
                V::select(V::mask(&PICK.map(crate::sim::lanes::mask::mask)[c..]), x, y),
            ];
            for (k, g) in got.into_iter().enumerate() {
                let mut out = [0.0; 8];
                g.store(&mut out[..V::LANES]);
                for l in 0..V::LANES {
                    let (p, q) = (a[c + l], b[c + l]);
                    let want = [
                        p + q,
                        p - q,
                        p * q,
                        p / q,
                        -p,
                        p.abs(),
                        if p > q { p } else { q },
                        if p <= q { p } else { q },
                        if PICK[c + l] { p } else { q },
                    ][k];
                    assert_eq!(out[l].to_bits(), want.to_bits(), "op {k}, lane {}", c + l);
                }
            }
            assert!(V::any(x.differs(y)) && !V::any(x.less(x)));
            let m = x.at_most(y);
            let (mut words, mut want_bits) = ([7u64; 8], 0);
            V::store_mask(m, &mut words[..V::LANES]);
            for l in 0..V::LANES {
                let (p, q) = (a[c + l], b[c + l]);
                assert_eq!(words[l], if p <= q { !0 } else { 0 }, "lane {}", c + l);
                want_bits |= u64::from(p <= q) << l;
                assert_eq!(V::bits(x.at_least(y)) >> l & 1, u64::from(p >= q));
                assert_eq!(V::bits(x.equal(y)) >> l & 1, u64::from(p == q));
            }
            assert_eq!(V::bits(m), want_bits);
            assert_eq!(V::bits(V::mask(&words[..V::LANES])), want_bits);
        }
    }
}
