//! Speeds as users write them: `100mph`, `146.7fps`, `40m/s`, `160km/h`; a bare
//! number is mph, the report's unit for speed. Internally speeds are ft/s. The
//! units and their factors are modelgen's (`modelgen::units::SPEED_UNITS`).

use crate::Error;

pub use modelgen::units::FPS_PER_MPH;
use modelgen::units::{M_PER_FT, SPEED_UNITS as UNITS};

/// The speeds a user may ask for, in mph.
pub const MIN_MPH: f64 = 0.01;
pub const MAX_MPH: f64 = 10_000.0;

pub fn mph_to_fps(v: f64) -> f64 {
    v * FPS_PER_MPH
}
pub fn fps_to_mph(v: f64) -> f64 {
    v / FPS_PER_MPH
}
/// ft/s to m/s.
pub fn fps_to_si(v: f64) -> f64 {
    v * M_PER_FT
}

/// The number and the unit of a speed as written (`100mph` → `100`, `mph`).
fn split_unit(t: &str) -> (&str, Option<(&'static str, f64)>) {
    let t = t.trim();
    UNITS
        .iter()
        .find_map(|&(u, f)| t.strip_suffix(u).map(|n| (n.trim(), Some((u, f)))))
        .unwrap_or((t, None))
}

/// Parses one speed to ft/s.
pub fn parse(text: &str) -> Result<f64, Error> {
    let (num, unit) = split_unit(text);
    let factor = unit.map_or(FPS_PER_MPH, |(_, f)| f);
    let v: f64 = num.parse().map_err(|_| {
        Error::new(format!("malformed speed `{text}` (expected a number with an optional unit mph, fps (ft/s), m/s or km/h, e.g. `100mph`)"))
    })?;
    let fps = v * factor;
    // The limits are in mph; a speed given in another unit may land a rounding off them.
    let mph = fps_to_mph(fps);
    let within = |x: f64, limit: f64| (x - limit).abs() <= 1e-12 * limit;
    if !fps.is_finite()
        || !((MIN_MPH..=MAX_MPH).contains(&mph) || within(mph, MIN_MPH) || within(mph, MAX_MPH))
    {
        return Err(Error::new(format!(
            "speed `{text}` is out of range (expected {MIN_MPH} to {MAX_MPH} mph: creep forces go as 1/V)"
        )));
    }
    Ok(fps)
}

/// Splits `LO..HI` at its two dots: None when there are none, or three (`1...600`
/// would otherwise read as 1 to .600). Speed ranges and `--vary` ranges use it.
pub fn split_range(text: &str) -> Option<(&str, &str)> {
    let (lo, hi) = text.split_once("..")?;
    (!hi.trim_start().starts_with('.')).then_some((lo, hi))
}

/// Parses `LO..HI` (a unit after HI applies to both ends, e.g. `1..600mph`) to ft/s.
pub fn parse_range(text: &str) -> Result<(f64, f64), Error> {
    let (l, h) = parse_ends(text, "LO..HI", "1..600mph")?;
    if l >= h {
        return Err(Error::new(format!(
            "empty or reversed speed range `{text}` (expected LO < HI)"
        )));
    }
    Ok((l, h))
}

/// The two ends of `A..B` in ft/s, in the order written (a unit after B applies
/// to both); `form` and `example` say what was expected when it is malformed.
fn parse_ends(text: &str, form: &str, example: &str) -> Result<(f64, f64), Error> {
    let Some((lo, hi)) = split_range(text) else {
        return Err(Error::new(format!(
            "malformed speed range `{text}` (expected {form} with two dots, e.g. `{example}`)"
        )));
    };
    // HI first: a bad unit is the user's text there, while LO may carry HI's unit.
    let h = parse(hi).map_err(|e| Error::new(format!("in speed range `{text}`: {e}")))?;
    let (lo, unit) = (lo.trim(), split_unit(hi).1.map_or("", |(u, _)| u));
    let lo_text = match split_unit(lo).1 {
        Some(_) => lo.to_string(),
        None => format!("{lo}{unit}"),
    };
    let l = parse(&lo_text).map_err(|e| {
        let with = if unit.is_empty() || lo_text == lo {
            String::new()
        } else {
            format!(" (`{lo}` with HI's unit `{unit}`)")
        };
        Error::new(format!("in speed range `{text}`: {e}{with}"))
    })?;
    Ok((l, h))
}

/// A speed range as the user wrote it (`1..600mph`), with its ends in ft/s.
#[derive(Clone, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
    pub text: String,
}

impl std::str::FromStr for Range {
    type Err = Error;
    fn from_str(text: &str) -> Result<Range, Error> {
        let (lo, hi) = parse_range(text)?;
        Ok(Range {
            lo,
            hi,
            text: text.to_string(),
        })
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

/// A speed ramp FROM..TO as the user wrote it (`120..20mph`: either way, the
/// ends different), its ends in ft/s.
#[derive(Clone, Debug, PartialEq)]
pub struct Ramp {
    pub from: f64,
    pub to: f64,
    pub text: String,
}

impl std::str::FromStr for Ramp {
    type Err = Error;
    fn from_str(text: &str) -> Result<Ramp, Error> {
        let (from, to) = parse_ends(text, "FROM..TO", "120..20mph")?;
        if from == to {
            return Err(Error::new(format!(
                "speed ramp `{text}` has equal ends (expected FROM..TO with FROM != TO)"
            )));
        }
        Ok(Ramp {
            from,
            to,
            text: text.to_string(),
        })
    }
}

impl std::fmt::Display for Ramp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert!(
            (r.from - mph_to_fps(120.0)).abs() < 1e-9 && (r.to - mph_to_fps(20.0)).abs() < 1e-9
        );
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
}
