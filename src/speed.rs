//! Speeds as users write them: `100mph`, `146.7fps`, `40m/s`, `160km/h`; a bare
//! number is mph, the report's unit for speed. Internally speeds are ft/s.

use crate::Error;

pub const FPS_PER_MPH: f64 = 5280.0 / 3600.0;
const FPS_PER_MS: f64 = 1.0 / 0.3048;
const FPS_PER_KMH: f64 = 1000.0 / 3600.0 / 0.3048;

/// The speeds a user may ask for, in mph.
pub const MIN_MPH: f64 = 0.01;
pub const MAX_MPH: f64 = 10_000.0;

pub fn mph_to_fps(v: f64) -> f64 {
    v * FPS_PER_MPH
}
pub fn fps_to_mph(v: f64) -> f64 {
    v / FPS_PER_MPH
}

/// Parses one speed to ft/s.
pub fn parse(text: &str) -> Result<f64, Error> {
    let t = text.trim();
    let (num, factor) = [
        ("km/h", FPS_PER_KMH),
        ("m/s", FPS_PER_MS),
        ("mph", FPS_PER_MPH),
        ("fps", 1.0),
    ]
    .iter()
    .find_map(|(suffix, f)| t.strip_suffix(suffix).map(|n| (n.trim(), *f)))
    .unwrap_or((t, FPS_PER_MPH));
    let v: f64 = num.parse().map_err(|_| {
        Error::new(format!("malformed speed `{text}` (expected a number with an optional unit mph, fps, m/s or km/h, e.g. `100mph`)"))
    })?;
    let fps = v * factor;
    if !fps.is_finite() || !(MIN_MPH..=MAX_MPH).contains(&fps_to_mph(fps)) {
        return Err(Error::new(format!(
            "speed `{text}` is out of range (expected {MIN_MPH} to {MAX_MPH} mph: creep forces go as 1/V)"
        )));
    }
    Ok(fps)
}

/// Parses `LO..HI` (a unit after HI applies to both ends, e.g. `1..600mph`) to ft/s.
pub fn parse_range(text: &str) -> Result<(f64, f64), Error> {
    let Some((lo, hi)) = text.split_once("..") else {
        return Err(Error::new(format!(
            "malformed speed range `{text}` (expected LO..HI, e.g. `1..600mph`)"
        )));
    };
    let unit: String = hi
        .trim()
        .trim_start_matches(|c: char| {
            c.is_ascii_digit() || c == '.' || c == 'e' || c == '-' || c == '+'
        })
        .to_string();
    let lo_text = if lo
        .trim()
        .chars()
        .last()
        .is_some_and(|c| c.is_ascii_digit() || c == '.')
    {
        format!("{}{unit}", lo.trim())
    } else {
        lo.trim().to_string()
    };
    let (l, h) = (parse(&lo_text), parse(hi));
    let (l, h) = (
        l.map_err(|e| Error::new(format!("in speed range `{text}`: {e}")))?,
        h.map_err(|e| Error::new(format!("in speed range `{text}`: {e}")))?,
    );
    if l >= h {
        return Err(Error::new(format!(
            "empty or reversed speed range `{text}` (expected LO < HI)"
        )));
    }
    Ok((l, h))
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
    }
}
