//! Numbers in CSV and text: the shortest text that reads back to the same bits,
//! in exponent form for very small or large magnitudes. Rust's `{}` is shortest
//! round-trip too, but writes 1e-320 as 320 digits and 1e300 as 301; a
//! trajectory whose state decays to subnormals ballooned to 2.1 GB that way.

/// The shortest round-trip text of `x`: plain for 10⁻⁴ ≤ |x| < 10⁹ and 0, `{:e}`
/// form otherwise (`3.7e-320`, `1e300`), so no field is longer than 24 characters
/// (`-0.0000011166646929140871` would be 25); empty for NaN and ±∞ (an empty cell).
pub fn num(x: f64) -> String {
    let mut s = String::new();
    write_num(&mut s, x).expect("writing to a String cannot fail");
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
    if !x.is_finite() {
        Ok(())
    } else if x != 0.0 && !(1e-4..1e9).contains(&x.abs()) {
        write!(w, "{x:e}")
    } else {
        write!(w, "{x}")
    }
}

#[cfg(test)]
mod tests {
    use super::num;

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
    }
}
