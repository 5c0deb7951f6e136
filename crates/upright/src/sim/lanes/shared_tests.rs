//! The shared physics on every number type against its branchy original.
//!
//! Both engines call the same generic functions (`sim::real::Real`), so the
//! lane-against-scalar tests (`tests/lanes.rs`) cannot see a wrong rewrite in
//! them: these tests pin the `f64` instance to the functions as they were written
//! with branches before they became generic (a `<` for a `<=` in the trapezoid
//! passed every other test), and every chunk type to the `f64` instance, on
//! special values (±0, ±∞, NaN, subnormals, 1e±300, the polynomials' and the
//! trapezoid's edges) and random bit patterns. A NaN result counts as one NaN:
//! Rust leaves its sign and payload open.

use super::vector::{Chunk, Pair, L};
use crate::model::controller::{clamp, pd_command_nm, torque_acceleration_nmps2};
use crate::model::profile::trapezoid_mps2;
use crate::sim::dynamics::{
    angular_acceleration_radps2, sin_cos_long, sin_cos_short, vertical_force_n, xcom_m, Body,
};
use crate::sim::simulation::flush;

const SPECIAL: [f64; 22] = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    0.25,
    -0.25,
    0.8,
    -0.8,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MIN_POSITIVE,
    -f64::MIN_POSITIVE,
    5e-324,
    -5e-324,
    1e300,
    -1e300,
    0.3,
    2.0,
    3.0,
    0.5,
    f64::from_bits(0xfff8_0000_0000_0001),
];

/// `controller::pd_command_nm` as it was written with branches.
fn original_pd((g, gr, d): (f64, f64, f64), (th, om): (f64, f64), r: f64, k: f64) -> f64 {
    let error = th - r;
    let gain = if gr != 0.0 {
        g * (1.0 + gr * error.abs())
    } else {
        g
    };
    let u = gain * error + d * om;
    if r != 0.0 {
        u - k * r
    } else {
        u
    }
}

/// `controller::clamp` as it was written with branches.
fn original_clamp(mut v: f64, lo: f64, hi: f64) -> f64 {
    if v < lo {
        v = lo;
    }
    if v > hi {
        v = hi;
    }
    v
}

/// `profile::trapezoid_mps2` as it was written with branches.
fn original_trapezoid([t0, t1, t2, t3]: [f64; 4], slope: f64, peak: f64, t: f64) -> f64 {
    if t <= t0 || t >= t3 {
        0.0
    } else if t < t1 {
        slope * (t - t0)
    } else if t <= t2 {
        peak
    } else {
        slope * (t3 - t)
    }
}

/// `simulation::flush` as it was written with a branch.
fn original_flush(v: f64) -> f64 {
    if v.abs() < f64::MIN_POSITIVE {
        0.0
    } else {
        v
    }
}

/// A special value three times in four, else a random bit pattern (xorshift).
struct Draw(u64);

impl Draw {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        let i = (self.0 >> 32) as usize;
        if i.is_multiple_of(4) {
            f64::from_bits(self.0.rotate_left(17))
        } else {
            SPECIAL[i % SPECIAL.len()]
        }
    }
}

/// The bits, any NaN as one.
fn bits(x: f64) -> u64 {
    if x.is_nan() {
        1
    } else {
        x.to_bits()
    }
}

/// Every shared function of the arguments `a`, on any number type.
#[inline(always)]
fn shared<R: crate::sim::real::Real>(a: &[R; 8]) -> [R; 12] {
    let (s, c) = sin_cos_short(a[0]);
    let (sl, cl) = sin_cos_long(a[0]);
    let body = Body {
        mass_kg: a[1],
        com_height_m: a[2],
        inertia_kgm2: a[3],
        mgl_nm: a[4],
        ml_kgm: a[5],
        inv_w0_s: a[6],
    };
    [
        pd_command_nm((a[0], a[1], a[2]), (a[3], a[4]), a[5], a[6]),
        clamp(a[0], a[1], a[2]),
        trapezoid_mps2([a[0], a[1], a[2], a[3]], a[4], a[5], a[6]),
        flush(a[7]),
        s,
        c,
        sl,
        cl,
        torque_acceleration_nmps2((a[0], a[1]), a[2], a[3], a[4]),
        angular_acceleration_radps2(&body, (a[7], a[0]), a[1], a[2]),
        vertical_force_n(&body, (a[7], a[0]), a[1], a[2]),
        xcom_m(&body, (a[7], a[0]), a[1], a[2]),
    ]
}

/// The functions whose branches became selects give their branchy originals'
/// results on one number, whatever the arguments.
#[test]
fn the_shared_functions_equal_their_branchy_originals() {
    let mut r = Draw(0x9e37_79b9_7f4a_7c15);
    for _ in 0..500_000 {
        let a: [f64; 8] = std::array::from_fn(|_| r.next());
        let want = [
            original_pd((a[0], a[1], a[2]), (a[3], a[4]), a[5], a[6]),
            original_clamp(a[0], a[1], a[2]),
            original_trapezoid([a[0], a[1], a[2], a[3]], a[4], a[5], a[6]),
            original_flush(a[7]),
        ];
        let got = shared(&a);
        for k in 0..want.len() {
            assert_eq!(bits(got[k]), bits(want[k]), "function {k}, arguments {a:?}");
        }
    }
}

#[inline(always)]
fn chunks_equal_f64<V: Chunk>(seed: u64, rounds: usize) {
    let mut r = Draw(seed);
    for _ in 0..rounds {
        let args: [[f64; 16]; 8] = std::array::from_fn(|_| std::array::from_fn(|_| r.next()));
        let mut want = [[0u64; 16]; 12];
        for l in 0..16 {
            let a: [f64; 8] = std::array::from_fn(|i| args[i][l]);
            for (k, v) in shared(&a).into_iter().enumerate() {
                want[k][l] = bits(v);
            }
        }
        for c in (0..16).step_by(V::LANES) {
            let a: [V; 8] = std::array::from_fn(|i| V::load(&args[i][c..]));
            for (k, v) in shared(&a).into_iter().enumerate() {
                let mut out = [0.0; 16];
                v.store(&mut out);
                for l in 0..V::LANES {
                    let lane: Vec<f64> = (0..8).map(|i| args[i][c + l]).collect();
                    assert_eq!(
                        bits(out[l]),
                        want[k][c + l],
                        "function {k}, arguments {lane:?}"
                    );
                }
            }
        }
    }
}

/// Every chunk type the engine has gives the `f64` results lane by lane, on
/// every shared function.
#[test]
fn every_chunk_type_equals_f64_on_every_shared_function() {
    chunks_equal_f64::<L<16>>(1, 20_000);
    chunks_equal_f64::<L<4>>(2, 20_000);
    chunks_equal_f64::<Pair<L<4>>>(5, 10_000);
    #[cfg(target_arch = "x86_64")]
    {
        if is_x86_feature_detected!("avx2") {
            // SAFETY: AVX2 was detected.
            unsafe { avx2() };
        }
        if is_x86_feature_detected!("avx512f") {
            // SAFETY: AVX-512F was detected.
            unsafe { avx512() };
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn avx2() {
    chunks_equal_f64::<super::vector::Y4>(3, 40_000);
    chunks_equal_f64::<Pair<super::vector::Y4>>(6, 40_000);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn avx512() {
    chunks_equal_f64::<super::vector::Z8>(4, 40_000);
}
