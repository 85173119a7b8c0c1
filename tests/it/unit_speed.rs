//! Unit tests of src/speed.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::speed::*;

#[test]
fn units() {
    assert!((parse("100mph").unwrap() - 146.666_666_666_666_66).abs() < 1e-9);
    assert!((parse("100").unwrap() - 146.666_666_666_666_66).abs() < 1e-9);
    assert_eq!(parse("415fps").unwrap(), 415.0);
    assert!((parse("126.5m/s").unwrap() - 415.026).abs() < 1e-3);
    assert!((parse("100km/h").unwrap() - 91.134).abs() < 1e-3);
    assert!(parse("fast").is_err());
    assert!(parse("-3mph").is_err());
    assert!(parse("1e-300").is_err() && parse("1e9").is_err() && parse("0.01").is_ok());
}

#[test]
fn ranges() {
    let (l, h) = parse_range("1..600mph").unwrap();
    assert!((l - mph_to_fps(1.0)).abs() < 1e-12 && (h - mph_to_fps(600.0)).abs() < 1e-9);
    let (l, h) = parse_range("10fps..100mph").unwrap();
    assert_eq!(l, 10.0);
    assert!((h - mph_to_fps(100.0)).abs() < 1e-9);
    assert!(parse_range("600..1mph").unwrap_err().0.contains("reversed"));
    assert!(parse_range("5..5").is_err());
    assert!(parse_range("5").is_err());
    // Three dots are not 0.1 to .600.
    assert!(parse_range("0.1...600").unwrap_err().0.contains("two dots"));
    // HI's unit is checked in HI's own words.
    assert!(parse_range("1..100kph").unwrap_err().0.contains("`100kph`"));
    assert!(
        parse_range("1..inf")
            .unwrap_err()
            .0
            .contains("out of range")
    );
    assert_eq!(parse("415ft/s").unwrap(), 415.0);
    // 10 000 mph given in km/h is not out of range by a rounding.
    assert!(parse("16093.44km/h").is_ok());
    // An exponent, either case, is not a unit.
    let (l, h) = parse_range("1..5E2").unwrap();
    assert!((l - mph_to_fps(1.0)).abs() < 1e-12 && (h - mph_to_fps(500.0)).abs() < 1e-9);
    assert!(parse_range("1e-2..1E2mph").is_ok() && parse_range(".5..10").is_ok());
}

#[test]
fn ramps() {
    let r: Ramp = "120..20mph".parse().unwrap();
    assert!((r.from - mph_to_fps(120.0)).abs() < 1e-9 && (r.to - mph_to_fps(20.0)).abs() < 1e-9);
    let r: Ramp = "10..30m/s".parse().unwrap();
    assert!(r.from < r.to);
    assert!(
        "20..20"
            .parse::<Ramp>()
            .unwrap_err()
            .0
            .contains("equal ends")
    );
    assert!("120".parse::<Ramp>().unwrap_err().0.contains("FROM..TO"));
    assert!(
        "120..0mph"
            .parse::<Ramp>()
            .unwrap_err()
            .0
            .contains("out of range")
    );
}
