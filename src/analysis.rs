//! Stability analysis of the generated models: numeric matrices at a speed,
//! eigenvalues and mode shapes, and every crossing of the imaginary axis over a
//! speed range.

use crate::Error;
use crate::eigen;
use crate::model::Model;
use crate::params::Values;
use crate::speed::{fps_to_mph, mph_to_fps};

/// Numeric M, C, K (row-major n × n) in the report's units.
#[derive(Clone, Debug)]
pub struct Matrices {
    pub n: usize,
    pub m: Vec<f64>,
    pub c: Vec<f64>,
    pub k: Vec<f64>,
}

/// Evaluates the generated matrices at `speed_fps`.
pub fn matrices(model: &Model, values: &Values, speed_fps: f64) -> Matrices {
    let n = model.n();
    let mut out = Matrices {
        n,
        m: vec![0.0; n * n],
        c: vec![0.0; n * n],
        k: vec![0.0; n * n],
    };
    (model.assemble)(
        &values.values,
        speed_fps,
        &mut out.m,
        &mut out.c,
        &mut out.k,
    );
    out
}

/// The matrices split by powers of the speed: (matrix, power) → dense n × n part,
/// so that M(V) = Σ_p V^p M_p (likewise C and K). Parameters are evaluated once;
/// any speed then costs a few multiply-adds per element.
pub fn split_matrices(
    model: &Model,
    values: &Values,
) -> std::collections::BTreeMap<(char, i32), Vec<f64>> {
    let n = model.n();
    let mut parts: std::collections::BTreeMap<(char, i32), Vec<f64>> =
        std::collections::BTreeMap::new();
    (model.assemble_split)(&values.values, &mut |m, p, i, v| {
        parts.entry((m, p)).or_insert_with(|| vec![0.0; n * n])[i] += v;
    });
    parts
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModeKind {
    /// A complex pair; reported once, with positive imaginary part.
    Oscillatory,
    /// A real eigenvalue: a subsidence (negative) or a divergence (positive).
    Real,
    /// A zero eigenvalue: a neutral mode (e.g. cylindrical wheels, no axle torsion stiffness).
    Zero,
}

/// One coordinate's part of a mode shape.
#[derive(Clone, Debug)]
pub struct ShapeEntry {
    pub coordinate: &'static str,
    /// Modulus relative to the largest displacement of the mode (coordinates in their own units).
    pub amplitude: f64,
    /// Phase relative to that largest displacement, degrees in (-180, 180].
    pub phase_deg: f64,
}

#[derive(Clone, Debug)]
pub struct Mode {
    pub re: f64,
    pub im: f64,
    pub kind: ModeKind,
    pub frequency_hz: Option<f64>,
    pub damping_ratio: Option<f64>,
    /// The coordinate the shape is normalised to.
    pub reference: &'static str,
    pub shape: Vec<ShapeEntry>,
}

fn eigen_error(model: &Model, v: f64, e: eigen::EigenError) -> Error {
    Error::new(format!(
        "eigen solution failed for {} at {:.3} mph: {e}",
        model.name,
        fps_to_mph(v)
    ))
}

fn check_finite(model: &Model, values: &Values) -> Result<(), Error> {
    for (p, v) in model.parameters.iter().zip(&values.values) {
        if !v.is_finite() {
            return Err(Error::new(format!(
                "parameter `{}` = {v} is not finite",
                p.name
            )));
        }
    }
    Ok(())
}

/// The modes at one speed: complex pairs once (positive frequency), real and zero
/// eigenvalues as such; least stable first.
pub fn modes(model: &Model, values: &Values, speed_fps: f64) -> Result<Vec<Mode>, Error> {
    check_finite(model, values)?;
    let mx = matrices(model, values, speed_fps);
    let sols =
        eigen::eigen(mx.n, &mx.m, &mx.c, &mx.k).map_err(|e| eigen_error(model, speed_fps, e))?;
    let scale = sols
        .iter()
        .map(|s| s.re.hypot(s.im))
        .fold(0.0, f64::max)
        .max(1.0);
    let mut out = Vec::new();
    for s in &sols {
        if s.im < 0.0 {
            continue;
        }
        let modulus = s.re.hypot(s.im);
        let kind = if modulus <= 1e-10 * scale {
            ModeKind::Zero
        } else if s.im <= 1e-12 * scale {
            ModeKind::Real
        } else {
            ModeKind::Oscillatory
        };
        let (frequency_hz, damping_ratio) = match kind {
            ModeKind::Oscillatory => (
                Some(s.im / (2.0 * std::f64::consts::PI)),
                Some(-s.re / modulus),
            ),
            _ => (None, None),
        };
        let (ri, (rr, rim)) = s
            .vector
            .iter()
            .copied()
            .enumerate()
            .max_by(|a, b| a.1.0.hypot(a.1.1).total_cmp(&b.1.0.hypot(b.1.1)))
            .unwrap_or((0, (1.0, 0.0)));
        let rmod = rr.hypot(rim).max(f64::MIN_POSITIVE);
        let rarg = rim.atan2(rr);
        let shape = s
            .vector
            .iter()
            .zip(model.coordinates)
            .map(|(&(xr, xi), c)| {
                let amp = xr.hypot(xi) / rmod;
                let mut ph = (xi.atan2(xr) - rarg).to_degrees();
                while ph <= -180.0 {
                    ph += 360.0;
                }
                while ph > 180.0 {
                    ph -= 360.0;
                }
                if amp < 1e-12 {
                    ph = 0.0;
                }
                ShapeEntry {
                    coordinate: c.name,
                    amplitude: amp,
                    phase_deg: ph,
                }
            })
            .collect();
        out.push(Mode {
            re: s.re,
            im: s.im,
            kind,
            frequency_hz,
            damping_ratio,
            reference: model.coordinates[ri].name,
            shape,
        });
    }
    out.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    Ok(out)
}

/// Each coordinate's share of the mode's kinetic energy, ½ M_ii |x_i|² over the
/// sum (diagonal of M; a dimensionless way to say which coordinate a mode is "in").
pub fn energy_shares(
    model: &Model,
    values: &Values,
    speed_fps: f64,
    mode: &Mode,
) -> Vec<(&'static str, f64)> {
    let mx = matrices(model, values, speed_fps);
    let e: Vec<f64> = mode
        .shape
        .iter()
        .enumerate()
        .map(|(i, s)| mx.m[i * mx.n + i].abs() * s.amplitude * s.amplitude)
        .collect();
    let total: f64 = e.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    mode.shape
        .iter()
        .zip(e)
        .map(|(s, x)| (s.coordinate, x / total))
        .collect()
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// An eigenvalue's real part goes from negative to positive with rising speed.
    Unstable,
    /// … from positive to negative.
    Stable,
}

impl Direction {
    pub fn as_str(self) -> &'static str {
        match self {
            Direction::Unstable => "unstable",
            Direction::Stable => "stable",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Crossing {
    pub speed_fps: f64,
    pub direction: Direction,
    /// Frequency of the crossing mode (0 for a real eigenvalue).
    pub frequency_hz: f64,
    /// The crossing mode at the crossing speed.
    pub mode: Mode,
}

#[derive(Clone, Debug)]
pub struct Stability {
    pub lo_fps: f64,
    pub hi_fps: f64,
    /// Unstable eigenvalues at the lowest speed of the range.
    pub unstable_at_lo: usize,
    pub crossings: Vec<Crossing>,
}

impl Stability {
    /// The lowest speed at which the vehicle becomes unstable: the range's lower end
    /// when it is unstable there, else the first `Unstable` crossing.
    pub fn critical_fps(&self) -> Option<f64> {
        if self.unstable_at_lo > 0 {
            return Some(self.lo_fps);
        }
        self.crossings
            .iter()
            .find(|c| c.direction == Direction::Unstable)
            .map(|c| c.speed_fps)
    }
    /// The crossing that gives the critical speed, if it is a crossing.
    pub fn critical(&self) -> Option<&Crossing> {
        if self.unstable_at_lo > 0 {
            return None;
        }
        self.crossings
            .iter()
            .find(|c| c.direction == Direction::Unstable)
    }
}

/// Resolution of a crossing speed.
pub const CROSSING_TOL_MPH: f64 = 0.01;
/// Spacing of the first scan; crossings are then refined by bisection.
pub const SCAN_STEP_MPH: f64 = 0.5;
/// The most scan steps one search may take (a 5000 mph wide range).
pub const MAX_SCAN_STEPS: usize = 10_000;

/// The eigenvalues with positive real part (each of a pair counted), beyond a
/// rounding tolerance relative to the spectrum.
fn unstable_eigenvalues(model: &Model, values: &Values, v: f64) -> Result<Vec<(f64, f64)>, Error> {
    let mx = matrices(model, values, v);
    let ev = eigen::eigenvalues(mx.n, &mx.m, &mx.c, &mx.k).map_err(|e| eigen_error(model, v, e))?;
    let scale = ev
        .iter()
        .map(|s| s.0.hypot(s.1))
        .fold(0.0, f64::max)
        .max(1.0);
    Ok(ev.into_iter().filter(|s| s.0 > 1e-9 * scale).collect())
}

fn unstable_count(model: &Model, values: &Values, v: f64) -> Result<usize, Error> {
    Ok(unstable_eigenvalues(model, values, v)?.len())
}

fn refine(
    model: &Model,
    values: &Values,
    a: (f64, usize),
    b: (f64, usize),
    out: &mut Vec<(f64, f64, Direction)>,
) -> Result<(), Error> {
    if a.1 == b.1 {
        return Ok(());
    }
    if b.0 - a.0 <= mph_to_fps(CROSSING_TOL_MPH) / 2.0 {
        let dir = if b.1 > a.1 {
            Direction::Unstable
        } else {
            Direction::Stable
        };
        // A count change of 2 is one complex pair; more means coincident crossings.
        let steps = (b.1 as i64 - a.1 as i64).unsigned_abs().div_ceil(2).max(1);
        for _ in 0..steps {
            out.push((a.0, b.0, dir));
        }
        return Ok(());
    }
    let mid = 0.5 * (a.0 + b.0);
    let cm = (mid, unstable_count(model, values, mid)?);
    refine(model, values, a, cm, out)?;
    refine(model, values, cm, b, out)
}

/// Every speed in [lo, hi] at which an eigenvalue's real part changes sign,
/// refined to [`CROSSING_TOL_MPH`]; crossings closer together than the scan step
/// that cancel in count can be missed.
pub fn stability(
    model: &Model,
    values: &Values,
    lo_fps: f64,
    hi_fps: f64,
) -> Result<Stability, Error> {
    check_finite(model, values)?;
    let steps = (fps_to_mph(hi_fps - lo_fps) / SCAN_STEP_MPH)
        .ceil()
        .max(1.0);
    if steps > MAX_SCAN_STEPS as f64 {
        return Err(Error::new(format!(
            "speed range {:.2}..{:.2} mph is too wide ({steps:.0} scan steps of {SCAN_STEP_MPH} mph; at most {MAX_SCAN_STEPS})",
            fps_to_mph(lo_fps),
            fps_to_mph(hi_fps)
        )));
    }
    let steps = steps as usize;
    let mut prev = (lo_fps, unstable_count(model, values, lo_fps)?);
    let unstable_at_lo = prev.1;
    let mut found = Vec::new();
    for i in 1..=steps {
        let v = lo_fps + (hi_fps - lo_fps) * i as f64 / steps as f64;
        let cur = (v, unstable_count(model, values, v)?);
        refine(model, values, prev, cur, &mut found)?;
        prev = cur;
    }
    let mut crossings = Vec::new();
    for (a, b, direction) in found {
        // The crossing eigenvalue: on the unstable side of the bracket, the unstable
        // one nearest the axis; at the crossing, the mode nearest to it.
        let side = if direction == Direction::Unstable {
            b
        } else {
            a
        };
        let target = unstable_eigenvalues(model, values, side)?
            .into_iter()
            .filter(|s| s.1 >= 0.0)
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .unwrap_or((0.0, 0.0));
        let v = 0.5 * (a + b);
        let ms = modes(model, values, v)?;
        let mode = ms
            .iter()
            .min_by(|x, y| {
                (x.re - target.0)
                    .hypot(x.im - target.1)
                    .total_cmp(&(y.re - target.0).hypot(y.im - target.1))
            })
            .cloned()
            .ok_or_else(|| {
                Error::new(format!(
                    "no modes for {} at {:.3} mph",
                    model.name,
                    fps_to_mph(v)
                ))
            })?;
        crossings.push(Crossing {
            speed_fps: v,
            direction,
            frequency_hz: mode.frequency_hz.unwrap_or(0.0),
            mode,
        });
    }
    Ok(Stability {
        lo_fps,
        hi_fps,
        unstable_at_lo,
        crossings,
    })
}
