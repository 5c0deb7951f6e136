//! Numbers in CSV and text: the shortest text that reads back to the same bits,
//! in exponent form for very small or large magnitudes. Rust's `{}` is shortest
//! round-trip too, but writes 1e-320 as 320 digits and 1e300 as 301; a
//! trajectory whose state decays to subnormals ballooned to 2.1 GB that way.
//!
//! The digits come from `zmij` (Schubfach: the shortest digits that read back to
//! the same bits, the closest to the exact value among them, the same digits as
//! Rust's own Grisu/Dragon `Display`), laid out here exactly as Rust's `{}` and
//! `{:e}` lay them out, so the text is the standard library's to the byte at a
//! fraction of its cost (tests compare the two on millions of values).

/// The shortest round-trip text of `x`: plain for 10⁻⁴ ≤ |x| < 10⁹ and 0, `{:e}`
/// form otherwise (`3.7e-320`, `1e300`), so no field is longer than 24 characters
/// (`-0.0000011166646929140871` would be 25); empty for NaN and ±∞ (an empty cell).
pub fn num(x: f64) -> String {
    let mut s = String::new();
    push_num(&mut s, x);
    s
}

/// [`num`] for messages: NaN and ±∞ spelled out instead of an empty cell.
pub fn shown(x: f64) -> String {
    if x.is_finite() {
        num(x)
    } else {
        x.to_string()
    }
}

/// [`num`] into a writer, without an allocation per number.
pub fn write_num(w: &mut impl std::fmt::Write, x: f64) -> std::fmt::Result {
    with_num(x, |s| w.write_str(s))
}

/// [`num`] appended to `buf`, without an allocation (once `buf` has room).
pub fn push_num(buf: &mut String, x: f64) {
    with_num(x, |s| buf.push_str(s));
}

/// Hands [`num`]'s text of `x` to `f`, from a buffer on the stack.
#[inline]
fn with_num<R>(x: f64, f: impl FnOnce(&str) -> R) -> R {
    let a = x.abs();
    if a == 0.0 {
        // (A quarter of a population row's numbers: the peaks on the side the
        // passenger did not lean to.)
        f(if x.is_sign_negative() { "-0" } else { "0" })
    } else if (1e-4..1e9).contains(&a) && !may_be_a_tie(x) {
        // Here `zmij` writes the plain form too, with `.0` after a whole number
        // (`123.0`), which `{}` leaves out.
        let mut b = zmij::Buffer::new();
        let s = b.format_finite(x);
        f(s.strip_suffix(".0").unwrap_or(s))
    } else {
        let mut text = Text::default();
        f(text.of(x))
    }
}

/// The shortest round-trip text of `x` as Rust's `{}` writes it (`0.0001`, `-0`,
/// `123456789`, `1e-7` as `0.0000001`; NaN and ±∞ as `{}` does).
#[cfg(test)]
pub fn display(x: f64) -> String {
    let mut s = String::new();
    push_display(&mut s, x);
    s
}

/// `{}` of `x` appended to `buf` (the same text, to the byte).
pub fn push_display(buf: &mut String, x: f64) {
    let mut text = Text::default();
    buf.push_str(text.display(x));
}

/// The same as Rust's `{:e}` (`1e-7`, `1.5e300`, `-0e0`; NaN and ±∞ as `{:e}` does).
#[cfg(test)]
pub fn lower_exp(x: f64) -> String {
    let mut text = Text::default();
    text.lower_exp(x).to_string()
}

/// Room for the longest text [`num`] writes (24 characters) and for the longest
/// the tests ask of [`Text::display`] (a subnormal in plain form: 327 + sign).
const TEXT_BYTES: usize = 352;

/// A stack buffer the text of one number is laid out in.
struct Text {
    bytes: [u8; TEXT_BYTES],
    len: usize,
}

impl Default for Text {
    fn default() -> Self {
        Text {
            bytes: [0; TEXT_BYTES],
            len: 0,
        }
    }
}

/// The shortest decimal digits of a finite `x` ≠ 0: `x` = ±0.d₁d₂…dₙ × 10^k.
struct Digits {
    negative: bool,
    digits: [u8; 17],
    n: usize,
    k: i32,
}

impl Digits {
    /// From `zmij`'s text (`-1.25e-9`, `1e+16`, `0.00001`, `123.0`): its digits
    /// without leading and trailing zeros, and where the point falls.
    fn of(x: f64) -> Digits {
        let mut buffer = zmij::Buffer::new();
        let mut fallback = Fallback::default();
        let s = if may_be_a_tie(x) {
            use std::fmt::Write;
            write!(fallback, "{x:e}").expect("room for any f64");
            &fallback.bytes[..fallback.len]
        } else {
            buffer.format_finite(x).as_bytes()
        };
        let mut d = Digits {
            negative: s.first() == Some(&b'-'),
            digits: [0; 17],
            n: 0,
            k: 0,
        };
        let mut i = usize::from(d.negative);
        // Digits before the point (leading zeros included), and whether a
        // significant digit was seen yet.
        let mut before_point = 0i32;
        let mut point = false;
        let mut leading_zeros = 0i32;
        while i < s.len() {
            match s[i] {
                b'.' => point = true,
                c @ b'0'..=b'9' => {
                    if !point {
                        before_point += 1;
                    }
                    if d.n == 0 && c == b'0' {
                        leading_zeros += 1;
                    } else {
                        d.digits[d.n] = c - b'0';
                        d.n += 1;
                    }
                }
                _ => break,
            }
            i += 1;
        }
        let mut exp = 0i32;
        if i < s.len() {
            // `e`, an optional sign, the exponent.
            i += 1;
            let minus = s.get(i) == Some(&b'-');
            if matches!(s.get(i), Some(b'-' | b'+')) {
                i += 1;
            }
            for &c in &s[i..] {
                exp = 10 * exp + i32::from(c - b'0');
            }
            if minus {
                exp = -exp;
            }
        }
        while d.n > 0 && d.digits[d.n - 1] == 0 {
            d.n -= 1;
        }
        d.k = before_point - leading_zeros + exp;
        d
    }
}

/// Whether a finite `x` ≠ 0 lies exactly halfway between two shortest candidates
/// of as many digits (or might: the test is exact for "no"). There Rust's `{}`
/// and `zmij` break the tie differently (2⁻²⁵ = 2.98023223876953125e-8: `…313`
/// and `…312`), so such a value takes the standard library's digits. A tie is
/// x = S·10^q with S = 10·D + 5 of at most 18 digits (the candidates have at most
/// 17). With `x` = M·2^E, M odd: for E < 0, S = M·5^(−E), so M·5^(−E) < 10¹⁸;
/// for E ≥ 0, `x` is a whole number, its ulp divides it and so is at most 2^q,
/// less than the 10^(q+1) between the two candidates, which then cannot both read
/// back to `x`: no tie (E = 0 with M a multiple of 5 is sent to the standard
/// library all the same). A value with a full 53-bit significand, as a
/// simulation writes them, qualifies only above 5·10¹⁴ (E ≥ −3).
fn may_be_a_tie(x: f64) -> bool {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1u64 << 52) - 1);
    let (mut m, mut e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | (1u64 << 52), biased - 1075)
    };
    if m == 0 {
        return false;
    }
    let tz = m.trailing_zeros();
    m >>= tz;
    e += tz as i32;
    match e {
        0 => m % 5 == 0,
        1.. => false,
        -25..=-1 => u128::from(m) * 5u128.pow(e.unsigned_abs()) < 1_000_000_000_000_000_000,
        _ => false,
    }
}

/// A stack buffer for the standard library's `{:e}` of one number.
#[derive(Default)]
struct Fallback {
    bytes: [u8; 32],
    len: usize,
}

impl std::fmt::Write for Fallback {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(std::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

impl Text {
    fn push(&mut self, b: u8) {
        self.bytes[self.len] = b;
        self.len += 1;
    }

    fn push_zeros(&mut self, count: usize) {
        self.bytes[self.len..self.len + count].fill(b'0');
        self.len += count;
    }

    fn push_digits(&mut self, digits: &[u8]) {
        for &d in digits {
            self.push(b'0' + d);
        }
    }

    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).expect("ASCII")
    }

    /// [`num`]'s text.
    fn of(&mut self, x: f64) -> &str {
        if !x.is_finite() {
            ""
        } else if x != 0.0 && !(1e-4..1e9).contains(&x.abs()) {
            self.exp_form(x)
        } else {
            self.plain(x)
        }
    }

    fn display(&mut self, x: f64) -> &str {
        if x.is_nan() {
            "NaN"
        } else if x.is_infinite() {
            if x > 0.0 {
                "inf"
            } else {
                "-inf"
            }
        } else {
            self.plain(x)
        }
    }

    #[cfg(test)]
    fn lower_exp(&mut self, x: f64) -> &str {
        if x.is_finite() {
            self.exp_form(x)
        } else {
            let s = format!("{x:e}");
            self.bytes[..s.len()].copy_from_slice(s.as_bytes());
            self.len = s.len();
            self.as_str()
        }
    }

    /// A finite `x` as `{}` writes it.
    fn plain(&mut self, x: f64) -> &str {
        self.len = 0;
        if x == 0.0 {
            if x.is_sign_negative() {
                self.push(b'-');
            }
            self.push(b'0');
            return self.as_str();
        }
        let d = Digits::of(x);
        if d.negative {
            self.push(b'-');
        }
        let digits = &d.digits[..d.n];
        if d.k <= 0 {
            self.push(b'0');
            self.push(b'.');
            self.push_zeros(d.k.unsigned_abs() as usize);
            self.push_digits(digits);
        } else if (d.k as usize) < d.n {
            let k = d.k as usize;
            self.push_digits(&digits[..k]);
            self.push(b'.');
            self.push_digits(&digits[k..]);
        } else {
            self.push_digits(digits);
            self.push_zeros(d.k as usize - d.n);
        }
        self.as_str()
    }

    /// A finite `x` as `{:e}` writes it.
    fn exp_form(&mut self, x: f64) -> &str {
        self.len = 0;
        if x == 0.0 {
            if x.is_sign_negative() {
                self.push(b'-');
            }
            self.bytes[self.len..self.len + 3].copy_from_slice(b"0e0");
            self.len += 3;
            return self.as_str();
        }
        let d = Digits::of(x);
        if d.negative {
            self.push(b'-');
        }
        self.push(b'0' + d.digits[0]);
        if d.n > 1 {
            self.push(b'.');
            self.push_digits(&d.digits[1..d.n]);
        }
        self.push(b'e');
        let e = d.k - 1;
        if e < 0 {
            self.push(b'-');
        }
        let mut e = e.unsigned_abs();
        let mut rev = [0u8; 4];
        let mut m = 0;
        loop {
            rev[m] = (e % 10) as u8;
            m += 1;
            e /= 10;
            if e == 0 {
                break;
            }
        }
        for j in (0..m).rev() {
            self.push(b'0' + rev[j]);
        }
        self.as_str()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rust's own text for [`num`]'s rule, the reference the fast path must equal.
    fn std_num(x: f64) -> String {
        if !x.is_finite() {
            String::new()
        } else if x != 0.0 && !(1e-4..1e9).contains(&x.abs()) {
            format!("{x:e}")
        } else {
            format!("{x}")
        }
    }

    #[test]
    fn extremes_are_short_and_round_trip() {
        for x in [
            3.7e-320,
            f64::MIN_POSITIVE,
            -1e-300,
            1e300,
            f64::MAX,
            5e-7,
            -1.1166646929140871e-6,
            -1.2345678901234567e-4,
            0.1,
            -2.5,
            123456789.0,
            1e9,
            0.0,
            -0.0,
        ] {
            let s = num(x);
            assert!(s.len() <= 24, "{x}: {s}");
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
        }
        assert_eq!(num(3.7e-320), "3.7e-320");
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(f64::NAN), "");
        assert_eq!(num(-0.0), "-0");
        assert_eq!(num(1e9), "1e9");
        assert_eq!(num(1e-5), "1e-5");
        assert_eq!(num(100.0), "100");
    }

    /// A small xorshift, so the test needs no RNG crate.
    fn next(state: &mut u64) -> u64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        *state
    }

    fn check(x: f64) {
        assert_eq!(display(x), format!("{x}"), "{{}} of {:#x}", x.to_bits());
        assert_eq!(
            lower_exp(x),
            format!("{x:e}"),
            "{{:e}} of {:#x}",
            x.to_bits()
        );
        assert_eq!(num(x), std_num(x), "num of {:#x}", x.to_bits());
    }

    /// The text is the standard library's to the byte: on edge values, on every
    /// power of ten and two and their neighbours, on random bit patterns (every
    /// exponent, subnormals, NaNs) and on random values of the sizes a row holds.
    #[test]
    fn the_text_is_the_standard_librarys() {
        let mut edges = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            f64::from_bits(1),
            f64::from_bits(0x000f_ffff_ffff_ffff),
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1e-4,
            1e9,
            0.3,
            2.0 / 3.0,
            1e23,
            f64::from_bits(1e23f64.to_bits() - 1),
        ];
        for e in -325..=308 {
            let p: f64 = format!("1e{e}").parse().unwrap();
            edges.extend([
                p,
                -p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits().wrapping_sub(1)),
            ]);
        }
        for e in -1074..=1023 {
            let p = 2f64.powi(e);
            edges.extend([
                p,
                f64::from_bits(p.to_bits() + 1),
                f64::from_bits(p.to_bits() - 1),
            ]);
        }
        for x in edges {
            check(x);
        }
        // UPRIGHT_NUMBERS_CHECK=N for a longer check (N rounds of the four kinds).
        let rounds = std::env::var("UPRIGHT_NUMBERS_CHECK")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(200_000u64);
        let mut state = 0x9e37_79b9_7f4a_7c15;
        for _ in 0..rounds {
            check(f64::from_bits(next(&mut state)));
            let u = (next(&mut state) >> 11) as f64 / (1u64 << 53) as f64;
            let scale = [1e-6, 1e-3, 0.1, 1.0, 10.0, 300.0, 1e5][(next(&mut state) % 7) as usize];
            check((u - 0.5) * scale);
            // Short significands (where ties are), at every exponent.
            let m = next(&mut state) >> (11 + next(&mut state) % 53);
            let e = (next(&mut state) % 2098) as i32 - 1100;
            check(m as f64 * 2f64.powi(e));
            // Decimal values with few digits, as inputs are written.
            let d = (next(&mut state) % 100_000) as f64;
            let p = 10f64.powi((next(&mut state) % 20) as i32 - 10);
            check(d * p);
        }
    }
}
