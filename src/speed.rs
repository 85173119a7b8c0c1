//! Speeds as users write them: `100mph`, `146.7fps`, `40m/s`, `160km/h`; a bare
//! number is mph, the report's unit for speed. Internally speeds are ft/s. The
//! units and their factors are modelgen's (`modelgen::units::SPEED_UNITS`).

use crate::Error;

pub use modelgen::units::FPS_PER_MPH;
use modelgen::units::{M_PER_FT, SPEED_UNITS as UNITS};

/// The speeds a user may ask for, in mph.
pub const MIN_MPH: f64 = 0.01;
pub const MAX_MPH: f64 = 10_000.0;

/// V^p for the matrices' and laws' powers of the speed: bit for bit
/// `v.powi(p)` (the same products in the same order as compiler-rt's
/// `__powidf2`, which `powi` with a run-time exponent calls), without the
/// call for the powers the models have (−3..=3), which dominated the limit
/// cycles' field evaluations.
#[inline]
pub fn power(v: f64, p: i32) -> f64 {
    match p {
        0 => 1.0,
        1 => v,
        -1 => 1.0 / v,
        2 => v * v,
        -2 => 1.0 / (v * v),
        3 => v * (v * v),
        -3 => 1.0 / (v * (v * v)),
        _ => v.powi(p),
    }
}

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
