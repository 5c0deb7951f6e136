//! Arbitrary bytes as an acceleration CSV: parsing must return `Ok` with finite,
//! strictly increasing samples, or a `CsvError`, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let parsed = upright::files::parse_csv_profile(bytes, "fuzz.csv");
    if let Err(e) = &parsed {
        let _ = e.to_string();
    }
    if let Ok(p) = parsed {
        let s = &p.samples;
        assert_eq!(s.time_s.len(), s.accel_mps2.len());
        assert!(s.time_s.len() >= 2);
        assert!(s.time_s.iter().chain(&s.accel_mps2).all(|v| v.is_finite()));
        assert!(s.time_s.windows(2).all(|w| w[0] < w[1]));
    }
});
