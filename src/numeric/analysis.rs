//! Stability analysis of the generated models: numeric matrices at a speed,
//! eigenvalues and mode shapes, and every crossing of the imaginary axis over a
//! speed range.

use crate::Error;
use crate::model::Model;
use crate::model::params::Values;
use crate::numeric::eigen;
use crate::numeric::follow;
use crate::numeric::hopf;
use crate::numeric::spectrum::Context;
use crate::numeric::verdict::Root;
pub use crate::numeric::verdict::{Neutral, Verdict};
use crate::speed::{fps_to_mph, mph_to_fps};

pub use crate::matrices::{Matrices, Split};

use crate::numeric::spectrum::eigen_error;
/// Evaluates the model's matrices at `speed_fps`.
pub use crate::numeric::spectrum::first_non_finite;

pub fn matrices(model: &Model, values: &Values, speed_fps: f64) -> Matrices {
    model.matrices(&values.values, speed_fps)
}

/// The matrices split by powers of the speed (see [`Split`]): parameters are
/// evaluated once; any speed then costs a few multiply-adds per element.
pub fn split_matrices(model: &Model, values: &Values) -> Split {
    model.split(&values.values)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ModeKind {
    /// A complex pair; reported once, with positive imaginary part.
    Oscillatory,
    /// A real eigenvalue: a subsidence (negative) or a divergence (positive); also
    /// a pair whose imaginary part is within its error bound of zero.
    Real,
    /// A zero eigenvalue by the model's structure: coordinates with no stiffness to
    /// ground at any speed (e.g. no axle torsion stiffness: the wheels turn freely).
    Zero,
}

/// One coordinate's part of a mode shape in polar form: a view of
/// [`Mode::vector`] for display ([`Mode::shape`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeEntry<'a> {
    pub coordinate: &'a str,
    /// Modulus relative to the largest displacement of the mode (coordinates in their own units).
    pub amplitude: f64,
    /// Phase relative to that largest displacement, degrees in (-180, 180].
    pub phase_deg: f64,
}

/// One eigenvalue of the quadratic problem with its eigenvector, kept as the
/// solver gives it (complex, one entry per coordinate); the polar form that
/// people read is a view ([`Mode::shape`]), and what computes with the shape
/// (mode tracking, Newton's method, the pictures' body motion) takes the
/// complex vector itself ([`Mode::vector`], [`Mode::relative`]).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Mode {
    pub re: f64,
    pub im: f64,
    pub kind: ModeKind,
    pub frequency_hz: Option<f64>,
    pub damping_ratio: Option<f64>,
    /// The coordinates' names, in the model's order.
    pub coordinates: Vec<String>,
    /// The eigenvector's displacements (re, im), one per coordinate.
    pub vector: Vec<(f64, f64)>,
    /// The coordinate the polar view is relative to: the largest displacement.
    pub reference_index: usize,
    /// Stable, unstable, neutral, or undecided at double precision (`verdict`).
    pub verdict: Verdict,
    /// The bound on the eigenvalue's error behind the verdict (s⁻¹).
    pub error_bound: f64,
}

impl Mode {
    /// The name of the coordinate the polar view is relative to.
    pub fn reference(&self) -> &str {
        &self.coordinates[self.reference_index]
    }

    /// The shape relative to the reference coordinate, complex: x_i / x_ref.
    pub fn relative(&self) -> Vec<(f64, f64)> {
        let (rr, ri) = self.vector[self.reference_index];
        let d = (rr * rr + ri * ri).max(f64::MIN_POSITIVE);
        self.vector
            .iter()
            .map(|&(xr, xi)| ((xr * rr + xi * ri) / d, (xi * rr - xr * ri) / d))
            .collect()
    }

    /// The shape in polar form: each coordinate's amplitude and phase (degrees)
    /// relative to the reference coordinate.
    pub fn shape(&self) -> Vec<ShapeEntry<'_>> {
        (0..self.vector.len()).map(|i| self.polar(i)).collect()
    }

    /// Coordinate `i` in polar form, relative to the reference coordinate.
    pub fn polar(&self, i: usize) -> ShapeEntry<'_> {
        let (rr, rim) = self.vector[self.reference_index];
        let rmod = rr.hypot(rim).max(f64::MIN_POSITIVE);
        let rarg = rim.atan2(rr);
        let (xr, xi) = self.vector[i];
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
            coordinate: &self.coordinates[i],
            amplitude: amp,
            phase_deg: ph,
        }
    }

    /// The phase (degrees, relative to the reference coordinate) of the named
    /// coordinate; None if the mode has no such coordinate.
    pub fn phase_deg(&self, coordinate: &str) -> Option<f64> {
        let i = self.coordinates.iter().position(|c| c == coordinate)?;
        Some(self.polar(i).phase_deg)
    }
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
/// eigenvalues as such; least stable first. Each carries its verdict; one that
/// cannot be made at double precision is `Verdict::Undecided` (see
/// [`modes_noted`] for why).
pub fn modes(model: &Model, values: &Values, speed_fps: f64) -> Result<Vec<Mode>, Error> {
    Ok(modes_noted(model, values, speed_fps)?.0)
}

/// [`modes`], with notes on how the verdicts were made: the constrained limit of
/// a stiff element where one was used, and why an undecided verdict could not be
/// made (the parameter responsible).
pub fn modes_noted(
    model: &Model,
    values: &Values,
    speed_fps: f64,
) -> Result<(Vec<Mode>, Vec<String>), Error> {
    check_finite(model, values)?;
    let ctx = Context::new(model, values);
    let (modes, roots) = modes_in(&ctx, speed_fps)?;
    let mut notes = Vec::new();
    let limits = ctx.limits();
    if !limits.is_empty() {
        notes.push(format!(
            "computed in the constrained limit of {} (too stiff beside the other stiffnesses for the matrices at double precision), corrected to its value",
            limits.join(", ")
        ));
    }
    if roots.iter().any(|r| r.verdict == Verdict::Undecided) {
        notes.push(ctx.cannot_decide(speed_fps, &roots).0);
    }
    Ok((modes, notes))
}

/// The modes at one speed within an analysis, and the roots they come from.
pub(crate) fn modes_in(ctx: &Context, speed_fps: f64) -> Result<(Vec<Mode>, Vec<Root>), Error> {
    let model = ctx.model;
    let roots = ctx.roots(speed_fps, true)?;
    let mut out = Vec::new();
    for s in &roots {
        if s.im < 0.0 {
            continue;
        }
        let modulus = s.re.hypot(s.im);
        let kind = if s.verdict == Verdict::Neutral(Neutral::RigidBody) {
            ModeKind::Zero
        } else if s.im == 0.0 || s.im <= s.bound {
            ModeKind::Real
        } else {
            ModeKind::Oscillatory
        };
        let (frequency_hz, damping_ratio) = match kind {
            ModeKind::Oscillatory => (
                Some(s.im / (2.0 * std::f64::consts::PI)),
                // A neutral mode's Re s is exactly 0: ζ = 0, not −0.
                Some(if s.re == 0.0 { 0.0 } else { -s.re / modulus }),
            ),
            _ => (None, None),
        };
        let ri = s
            .vector
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.0.hypot(a.1.1).total_cmp(&b.1.0.hypot(b.1.1)))
            .map_or(0, |(i, _)| i);
        out.push(Mode {
            re: s.re,
            im: s.im,
            kind,
            frequency_hz,
            damping_ratio,
            coordinates: model.coordinates.iter().map(|c| c.name.clone()).collect(),
            vector: s.vector.clone(),
            reference_index: ri,
            verdict: s.verdict,
            error_bound: s.bound,
        });
    }
    out.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    Ok((out, roots))
}

/// Each coordinate's share of the mode's kinetic energy, ½ M_ii |x_i|² over the
/// sum (diagonal of M; a dimensionless way to say which coordinate a mode is "in").
pub fn energy_shares<'a>(
    model: &Model,
    values: &Values,
    speed_fps: f64,
    mode: &'a Mode,
) -> Vec<(&'a str, f64)> {
    let mx = matrices(model, values, speed_fps);
    let shape = mode.shape();
    let e: Vec<f64> = shape
        .iter()
        .enumerate()
        .map(|(i, s)| mx.m[i * mx.n + i].abs() * s.amplitude * s.amplitude)
        .collect();
    let total: f64 = e.iter().sum::<f64>().max(f64::MIN_POSITIVE);
    mode.coordinates
        .iter()
        .zip(e)
        .map(|(c, x)| (c.as_str(), x / total))
        .collect()
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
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

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Crossing {
    pub speed_fps: f64,
    pub direction: Direction,
    /// Frequency of the crossing mode (0 for a real eigenvalue).
    pub frequency_hz: f64,
    /// The crossing mode at the crossing speed.
    pub mode: Mode,
}

#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Stability {
    pub lo_fps: f64,
    pub hi_fps: f64,
    /// Unstable eigenvalues at the lowest speed of the range.
    pub unstable_at_lo: usize,
    pub crossings: Vec<Crossing>,
    /// Eigenvalues that are neutral by the model's structure (on the imaginary
    /// axis: rigid-body zeros, or a conservative system's), where they are most
    /// numerous over the range; None if there are none.
    pub neutral: Option<NeutralModes>,
    /// Parameters whose constrained limit the verdicts were computed in (too stiff
    /// beside the others for the assembled matrices at double precision), if any.
    pub limits: Vec<String>,
}

/// The neutral modes of a range: at the speed where there are most of them.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct NeutralModes {
    pub speed_fps: f64,
    /// Neutral eigenvalues there (each of a pair counted).
    pub count: usize,
    /// The neutral modes there (pairs once).
    pub modes: Vec<Mode>,
}

/// What a range's analysis says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overall {
    /// Some mode grows somewhere in the range (a critical speed).
    Unstable,
    /// No mode grows, and some neither grow nor decay (neutral modes).
    Neutral,
    /// Every mode decays at every speed of the range.
    Stable,
}

impl Overall {
    pub fn as_str(self) -> &'static str {
        match self {
            Overall::Unstable => "unstable",
            Overall::Neutral => "neutral",
            Overall::Stable => "stable",
        }
    }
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
    /// Unstable somewhere, else neutral if any mode is neutral, else stable.
    pub fn overall(&self) -> Overall {
        if self.critical_fps().is_some() {
            Overall::Unstable
        } else if self.neutral.is_some() {
            Overall::Neutral
        } else {
            Overall::Stable
        }
    }
}

/// How crossing speeds are found.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// A coarse eigenvalue scan ([`HOPF_SCAN_STEP_MPH`]) brackets each crossing;
    /// bisection narrows the bracket to [`HOPF_BRACKET_MPH`] and Newton's method on
    /// the Hopf condition (`hopf::newton`) finds the crossing itself, accepted when
    /// the unstable count changes across it (±½ [`CROSSING_TOL_MPH`]) as across the
    /// bracket. Where a complex pair could have crossed and come back between two
    /// coarse points (`may_cross_between`: it comes near the axis, or approaches it
    /// fast), that stretch is halved, down to [`SCAN_STEP_MPH`], the plain method's
    /// scan step.
    #[default]
    Hopf,
    /// A scan every [`SCAN_STEP_MPH`] and bisection to [`CROSSING_TOL_MPH`]
    /// (full eigenvalue solves only): the reference method.
    Bisection,
    /// One diagonalisation at each anchor speed, as far apart as the
    /// perturbation criterion of `follow` allows (first- and second-order
    /// perturbation of the diagonalised state matrix: no eigenvalue but the
    /// tracked ones comes to the axis before the next anchor; a heuristic beyond
    /// the anchor itself, stated there); the tracked (least-damped) eigenvalues
    /// are followed in between on the quadratic problem, each sign change
    /// bisected to [`FOLLOW_TOL_MPH`]. The counts must agree from anchor to
    /// anchor and with a full solve at the range's end, else the whole range is
    /// solved by [`Method::Hopf`]; where the criterion does not reach
    /// [`HOPF_SCAN_STEP_MPH`], following breaks down, or the problem has neutral
    /// modes or a stiff element's constrained limit, that stretch is solved as by
    /// [`Method::Hopf`].
    Follow,
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Hopf => "hopf",
            Method::Bisection => "bisection",
            Method::Follow => "follow",
        }
    }

    pub fn parse(text: &str) -> Result<Method, Error> {
        match text {
            "hopf" => Ok(Method::Hopf),
            "bisection" | "bisect" => Ok(Method::Bisection),
            "follow" => Ok(Method::Follow),
            _ => Err(Error::new(format!(
                "unknown method `{text}` (expected hopf, bisection or follow)"
            ))),
        }
    }
}

/// Spacing of the coarse scan of [`Method::Hopf`].
pub const HOPF_SCAN_STEP_MPH: f64 = 5.0;
/// Bracket width at which [`Method::Hopf`] hands over to Newton's method.
pub const HOPF_BRACKET_MPH: f64 = 1.0;

pub use crate::numeric::spectrum::CROSSING_TOL_MPH;
/// How closely [`Method::Follow`] places a sign change of a followed eigenvalue
/// (it reports the bracket's middle).
pub const FOLLOW_TOL_MPH: f64 = 1e-4;
/// Spacing of the first scan; crossings are then refined by bisection.
pub const SCAN_STEP_MPH: f64 = 0.5;
/// The most scan steps one search may take (a 5000 mph wide range).
pub const MAX_SCAN_STEPS: usize = 10_000;

/// The unstable count and the neutral count at one speed, every verdict made
/// (`verdict` for the criterion; a speed exactly at a crossing is nudged off it;
/// a verdict beyond double precision is an error naming the parameter responsible).
#[derive(Clone, Copy, Debug)]
struct Count {
    unstable: usize,
    neutral: usize,
}

fn count(ctx: &Context, v: f64) -> Result<Count, Error> {
    let roots = ctx.decided(v)?;
    Ok(Count {
        unstable: roots
            .iter()
            .filter(|r| r.verdict == Verdict::Unstable)
            .count(),
        neutral: roots
            .iter()
            .filter(|r| matches!(r.verdict, Verdict::Neutral(_)))
            .count(),
    })
}

/// The unstable eigenvalues (each of a pair counted).
fn unstable_eigenvalues(ctx: &Context, v: f64) -> Result<Vec<(f64, f64)>, Error> {
    Ok(ctx
        .decided(v)?
        .into_iter()
        .filter(|r| r.verdict == Verdict::Unstable)
        .map(|r| (r.re, r.im))
        .collect())
}

/// The number of unstable eigenvalues at each speed, every verdict made.
pub(crate) fn unstable_counts(
    model: &Model,
    values: &Values,
    speeds: &[f64],
) -> Result<Vec<usize>, Error> {
    check_finite(model, values)?;
    let ctx = Context::new(model, values);
    speeds
        .iter()
        .map(|&v| Ok(count(&ctx, v)?.unstable))
        .collect()
}

/// One point of a scan: the speed, the number of unstable and of neutral
/// eigenvalues, and the eigenvalues that are not neutral (upper half-plane).
#[derive(Clone, Debug)]
struct Sample {
    v: f64,
    unstable: usize,
    neutral: usize,
    ev: Vec<(f64, f64)>,
}

fn sample(ctx: &Context, v: f64) -> Result<Sample, Error> {
    let roots = ctx.decided(v)?;
    // In a stiff element's constrained limit its own modes (of modulus about √P)
    // are left out of `may_cross_between`: their real part is the damping across
    // the element, and their damping ratio, about 1/√P, would call every stretch
    // near the axis. Their verdicts still count.
    let fast = ctx
        .stiff()
        .map(|s| stiff_min_fast(&roots, &s))
        .unwrap_or(f64::INFINITY);
    let unstable = roots
        .iter()
        .filter(|r| r.verdict == Verdict::Unstable)
        .count();
    let neutral = roots
        .iter()
        .filter(|r| matches!(r.verdict, Verdict::Neutral(_)))
        .count();
    let ev = roots
        .into_iter()
        .filter(|r| r.im >= 0.0 && !matches!(r.verdict, Verdict::Neutral(_)) && r.modulus() < fast)
        .map(|r| (r.re, r.im))
        .collect();
    Ok(Sample {
        v,
        unstable,
        neutral,
        ev,
    })
}

/// A pair whose damping ratio is within this of zero at either end of a stretch
/// is near enough the axis to cross it and come back within the stretch.
pub const NEAR_AXIS_ZETA: f64 = 0.002;

/// Whether an eigenvalue could have crossed the axis and come back between two
/// scan points with the same unstable count: some eigenvalue at one end and its
/// nearest at the other (a complex pair) lie on opposite sides of the axis, or
/// the nearer of them is closer to it than half the change of real part over
/// the step (min |Re s| < ½ |Re s(b) − Re s(a)|), or either is within
/// [`NEAR_AXIS_ZETA`] of zero damping, so that curvature within the step could
/// take it across and back. A heuristic: a mode that leaves the axis further at
/// both ends and still crosses in between is missed (`Method::Bisection` is the
/// reference).
fn may_cross_between(a: &Sample, b: &Sample) -> bool {
    let near = |x: &Sample, y: &Sample| {
        x.ev.iter().any(|s| {
            let nearest =
                y.ev.iter()
                    .map(|t| (*t, (s.0 - t.0).hypot(s.1 - t.1)))
                    .min_by(|p, q| p.1.total_cmp(&q.1));
            match nearest {
                // Real eigenvalues are left out: the creep modes of low speeds
                // move by orders of magnitude between points. (A real eigenvalue
                // that crosses zero and returns between two points is missed.)
                Some((t, _)) if s.1 == 0.0 && t.1 == 0.0 => false,
                Some((t, _)) => {
                    s.0.signum() != t.0.signum()
                        || s.0.abs().min(t.0.abs()) < 0.5 * (s.0 - t.0).abs()
                        || s.0.abs() < NEAR_AXIS_ZETA * s.0.hypot(s.1)
                        || t.0.abs() < NEAR_AXIS_ZETA * t.0.hypot(t.1)
                }
                None => false,
            }
        })
    };
    near(a, b) || near(b, a)
}

/// Every speed in [lo, hi] at which an eigenvalue's real part changes sign,
/// by the default [`Method`].
pub fn stability(
    model: &Model,
    values: &Values,
    lo_fps: f64,
    hi_fps: f64,
) -> Result<Stability, Error> {
    stability_with(model, values, lo_fps, hi_fps, Method::default())
}

fn scan_steps(step_mph: f64, lo_fps: f64, hi_fps: f64) -> Result<usize, Error> {
    let steps = (fps_to_mph(hi_fps - lo_fps) / step_mph).ceil().max(1.0);
    if steps > MAX_SCAN_STEPS as f64 {
        return Err(Error::new(format!(
            "speed range {:.2}..{:.2} mph is too wide ({steps:.0} scan steps of {step_mph} mph; at most {MAX_SCAN_STEPS})",
            fps_to_mph(lo_fps),
            fps_to_mph(hi_fps)
        )));
    }
    Ok(steps as usize)
}

/// The most neutral eigenvalues seen at one speed, and where.
#[derive(Default)]
struct NeutralSeen {
    most: usize,
    at: f64,
}

impl NeutralSeen {
    fn see(&mut self, v: f64, neutral: usize) {
        if neutral > self.most {
            self.most = neutral;
            self.at = v;
        }
    }
}

fn refine(
    ctx: &Context,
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
    let cm = (mid, count(ctx, mid)?.unstable);
    refine(ctx, a, cm, out)?;
    refine(ctx, cm, b, out)
}

/// A plain scan of [a, b] at [`SCAN_STEP_MPH`] with bisection of each change.
fn scan_and_bisect(
    ctx: &Context,
    a: (f64, usize),
    b: (f64, usize),
    found: &mut Vec<(f64, f64, Direction)>,
    seen: &mut NeutralSeen,
) -> Result<(), Error> {
    let steps = scan_steps(SCAN_STEP_MPH, a.0, b.0)?;
    let mut prev = a;
    for i in 1..=steps {
        let cur = if i == steps {
            b
        } else {
            let v = a.0 + (b.0 - a.0) * i as f64 / steps as f64;
            let c = count(ctx, v)?;
            seen.see(v, c.neutral);
            (v, c.unstable)
        };
        refine(ctx, prev, cur, found)?;
        prev = cur;
    }
    Ok(())
}

/// The split matrices Newton's method works on, and how its vectors map to and
/// from the model's coordinates: the assembled problem, or a stiff element's
/// constrained limit.
struct NewtonProblem {
    split: hopf::Split,
    /// Nᵀ for the constrained limit (maps a vector into its coordinates).
    into: Option<std::rc::Rc<crate::numeric::spectrum::Stiff>>,
}

/// Bisects a bracket with a change of the unstable count down to
/// [`HOPF_BRACKET_MPH`]; each narrow bracket where one complex pair crosses is
/// solved by Newton's method on the Hopf condition, any other (a real
/// eigenvalue, coincident crossings, Newton not converging, leaving the bracket or
/// not changing the count across its crossing) by bisection to [`CROSSING_TOL_MPH`].
fn refine_hopf(
    ctx: &Context,
    newton: &NewtonProblem,
    a: (f64, usize),
    b: (f64, usize),
    out: &mut Vec<(f64, f64, Direction, Option<f64>)>,
) -> Result<(), Error> {
    if a.1 == b.1 {
        return Ok(());
    }
    if b.0 - a.0 > mph_to_fps(HOPF_BRACKET_MPH) {
        let mid = 0.5 * (a.0 + b.0);
        let cm = (mid, count(ctx, mid)?.unstable);
        refine_hopf(ctx, newton, a, cm, out)?;
        return refine_hopf(ctx, newton, cm, b, out);
    }
    let dir = if b.1 > a.1 {
        Direction::Unstable
    } else {
        Direction::Stable
    };
    if a.1.abs_diff(b.1) == 2 {
        // The crossing pair on the unstable side: the unstable eigenvalue nearest
        // the axis (Im > 0) and its eigenvector start Newton's method.
        let side = if dir == Direction::Unstable { b.0 } else { a.0 };
        let start = newton_start(ctx, newton, side)?;
        if let Some((omega, x)) = start {
            let slack = mph_to_fps(CROSSING_TOL_MPH);
            let h = mph_to_fps(CROSSING_TOL_MPH) / 2.0;
            if let Some(p) = hopf::newton(&newton.split, side, omega, &x)
                && p.speed >= a.0 - slack
                && p.speed <= b.0 + slack
                && count(ctx, p.speed - h)?.unstable == a.1
                && count(ctx, p.speed + h)?.unstable == b.1
            {
                out.push((a.0, b.0, dir, Some(p.speed)));
                return Ok(());
            }
        }
    }
    let mut found = Vec::new();
    refine(ctx, a, b, &mut found)?;
    out.extend(found.into_iter().map(|(x, y, d)| (x, y, d, None)));
    Ok(())
}

/// A frequency (rad/s) and an eigenvector to start Newton's method from.
type NewtonStart = (f64, Vec<(f64, f64)>);

/// Newton's starting point at speed `side`: the unstable eigenvalue nearest the
/// axis (Im > 0), its frequency and eigenvector (in the coordinates of the problem
/// Newton works on).
fn newton_start(
    ctx: &Context,
    newton: &NewtonProblem,
    side: f64,
) -> Result<Option<NewtonStart>, Error> {
    let model = ctx.model;
    match &newton.into {
        None => {
            // The assembled problem: the eigenvectors of `eigen::eigen`, refined
            // to rounding, and the verdicts of the analysis.
            let mx = matrices(model, ctx.values, side);
            let ev = eigen::eigen(mx.n, &mx.m, &mx.c, &mx.k)
                .map_err(|e| eigen_error(model, ctx.values, side, e))?;
            let roots = ctx.roots(side, false)?;
            let unstable = |e: &eigen::Eigen| {
                roots
                    .iter()
                    .min_by(|p, q| {
                        (p.re - e.re)
                            .hypot(p.im - e.im)
                            .total_cmp(&(q.re - e.re).hypot(q.im - e.im))
                    })
                    .is_some_and(|r| r.verdict == Verdict::Unstable)
            };
            Ok(ev
                .iter()
                .filter(|e| e.im > 0.0 && unstable(e))
                .min_by(|x, y| x.re.total_cmp(&y.re))
                .map(|e| (e.im, e.vector.clone())))
        }
        Some(stiff) => {
            // The constrained limit: its roots, mapped back into its coordinates.
            let roots = ctx.roots(side, true)?;
            Ok(roots
                .iter()
                .filter(|r| r.im > 0.0 && r.verdict == Verdict::Unstable)
                .filter(|r| r.modulus() < stiff_min_fast(&roots, stiff))
                .min_by(|x, y| x.re.total_cmp(&y.re))
                .map(|r| (r.im, stiff.constraint.restrict(&r.vector))))
        }
    }
}

/// The smallest modulus among the stiff elements' own (fast) eigenvalues.
fn stiff_min_fast(roots: &[Root], stiff: &crate::numeric::spectrum::Stiff) -> f64 {
    let mut m: Vec<f64> = roots.iter().map(Root::modulus).collect();
    m.sort_by(|a, b| b.total_cmp(a));
    m.get(2 * stiff.constraint.r - 1)
        .copied()
        .unwrap_or(f64::INFINITY)
}

/// One stretch of the coarse scan: a change of the unstable count is refined
/// (`refine_hopf`); where an eigenvalue may have gone to the axis and back
/// (`may_cross_between`), the stretch is halved until it may not, or until it is
/// as short as the plain method's scan step.
fn examine(
    ctx: &Context,
    newton: &NewtonProblem,
    p: &Sample,
    q: &Sample,
    found: &mut Vec<(f64, f64, Direction, Option<f64>)>,
    seen: &mut NeutralSeen,
) -> Result<(), Error> {
    if p.unstable != q.unstable {
        return refine_hopf(ctx, newton, (p.v, p.unstable), (q.v, q.unstable), found);
    }
    if q.v - p.v <= mph_to_fps(SCAN_STEP_MPH) * (1.0 + 1e-9) || !may_cross_between(p, q) {
        return Ok(());
    }
    let mid = sample(ctx, 0.5 * (p.v + q.v))?;
    seen.see(mid.v, mid.neutral);
    examine(ctx, newton, p, &mid, found, seen)?;
    examine(ctx, newton, &mid, q, found, seen)
}

/// [`Method::Hopf`] from sample `p` to `hi`: a coarse scan every
/// [`HOPF_SCAN_STEP_MPH`] (or less, to end at `hi`), each stretch examined;
/// returns the last sample (at `hi` to rounding).
fn hopf_stretch(
    ctx: &Context,
    p: Sample,
    hi: f64,
    found: &mut Vec<(f64, f64, Direction, Option<f64>)>,
    seen: &mut NeutralSeen,
) -> Result<Sample, Error> {
    let steps = scan_steps(HOPF_SCAN_STEP_MPH, p.v, hi)?;
    let mut pts = Vec::with_capacity(steps + 1);
    let lo = p.v;
    pts.push(p);
    for i in 1..=steps {
        let v = lo + (hi - lo) * i as f64 / steps as f64;
        let s = sample(ctx, v)?;
        seen.see(v, s.neutral);
        pts.push(s);
    }
    // Newton works on the problem the verdicts came from: the assembled
    // matrices, or the constrained limit of a stiff element.
    let stiff = ctx.stiff();
    let newton = NewtonProblem {
        split: match &stiff {
            None => hopf::Split::from_parts(ctx.model.n(), &ctx.parts),
            Some(s) => hopf::Split::from_parts(s.constraint.reduced(), &s.reduced),
        },
        into: stiff.clone(),
    };
    for w in pts.windows(2) {
        examine(ctx, &newton, &w[0], &w[1], found, seen)?;
    }
    Ok(pts.pop().expect("at least two points"))
}

/// [`Method::Follow`] from sample `first` to `hi` (see there and `follow`).
/// Between anchors no full solve with verdicts is made: an anchor's unstable
/// count is the followed eigenvalues' (the others are stable by the
/// criterion at the anchor itself), and it must equal the count followed to it
/// from the previous anchor, computed from another diagonalisation; the count at
/// `hi` must equal a full solve's. Where a stretch cannot be followed it is
/// solved as by [`Method::Hopf`] from a full solve at its start. If any count
/// disagrees, the whole range is solved as by [`Method::Hopf`] (`Ok(false)`,
/// nothing added to `found`).
fn follow_range(
    ctx: &Context,
    first: Sample,
    hi: f64,
    found: &mut Vec<(f64, f64, Direction, Option<f64>)>,
    seen: &mut NeutralSeen,
) -> Result<bool, Error> {
    let split = ctx.model.split(&ctx.values.values);
    let problem = follow::Problem::new(&split);
    let step = mph_to_fps(HOPF_SCAN_STEP_MPH);
    let mut mine = Vec::new();
    let mut at = first.v;
    let mut count_at = first.unstable;
    // The full solve at `at`, where one was made.
    let mut full = Some(first);
    while hi - at > 1e-9 * hi {
        let followed = match &problem {
            Some(problem)
                if ctx.stiff().is_none() && full.as_ref().is_none_or(|p| p.neutral == 0) =>
            {
                follow::Anchor::new(problem, at).and_then(|anchor| {
                    let plan = anchor.plan(hi);
                    if plan.end - at < step.min(hi - at) {
                        return None;
                    }
                    follow::follow(
                        problem,
                        &anchor,
                        &plan,
                        mph_to_fps(SCAN_STEP_MPH),
                        mph_to_fps(FOLLOW_TOL_MPH),
                    )
                    .map(|s| (plan.end, s))
                })
            }
            _ => None,
        };
        match followed {
            Some((end, stretch)) => {
                if stretch.unstable_at_start != count_at {
                    return Ok(false);
                }
                let h = mph_to_fps(FOLLOW_TOL_MPH) / 2.0;
                mine.extend(stretch.crossings.iter().map(|&(v, rising)| {
                    let dir = if rising {
                        Direction::Unstable
                    } else {
                        Direction::Stable
                    };
                    (v - h, v + h, dir, Some(v))
                }));
                at = end;
                count_at = stretch.unstable_at_end;
                full = None;
            }
            None => {
                let p = match full.take() {
                    Some(p) => p,
                    None => {
                        let p = sample(ctx, at)?;
                        seen.see(p.v, p.neutral);
                        if p.unstable != count_at {
                            return Ok(false);
                        }
                        p
                    }
                };
                let end = (at + step).min(hi);
                let q = hopf_stretch(ctx, p, end, &mut mine, seen)?;
                at = q.v;
                count_at = q.unstable;
                full = Some(q);
            }
        }
    }
    if full.is_none() {
        let q = sample(ctx, at)?;
        seen.see(q.v, q.neutral);
        if q.unstable != count_at {
            return Ok(false);
        }
    }
    found.extend(mine);
    Ok(true)
}

/// Every speed in [lo, hi] at which an eigenvalue's real part changes sign,
/// refined to [`CROSSING_TOL_MPH`] or better; crossings closer together than the
/// scan step that cancel in count can be missed. Every count behind it is made
/// of verdicts (`verdict`); one that cannot be made at double precision is an
/// error that names the parameter responsible.
pub fn stability_with(
    model: &Model,
    values: &Values,
    lo_fps: f64,
    hi_fps: f64,
    method: Method,
) -> Result<Stability, Error> {
    check_finite(model, values)?;
    let ctx = Context::new(model, values);
    // (bracket low, bracket high, direction, crossing speed if solved exactly)
    let mut found: Vec<(f64, f64, Direction, Option<f64>)> = Vec::new();
    let mut seen = NeutralSeen::default();
    let unstable_at_lo;
    match method {
        Method::Bisection => {
            let c_lo = count(&ctx, lo_fps)?;
            seen.see(lo_fps, c_lo.neutral);
            let a = (lo_fps, c_lo.unstable);
            unstable_at_lo = a.1;
            let c_hi = count(&ctx, hi_fps)?;
            seen.see(hi_fps, c_hi.neutral);
            let b = (hi_fps, c_hi.unstable);
            let mut plain = Vec::new();
            scan_and_bisect(&ctx, a, b, &mut plain, &mut seen)?;
            found.extend(plain.into_iter().map(|(x, y, d)| (x, y, d, None)));
        }
        Method::Hopf => {
            // The same range limit as the plain method, whose step a halved
            // stretch may reach.
            scan_steps(SCAN_STEP_MPH, lo_fps, hi_fps)?;
            let first = sample(&ctx, lo_fps)?;
            seen.see(lo_fps, first.neutral);
            unstable_at_lo = first.unstable;
            hopf_stretch(&ctx, first, hi_fps, &mut found, &mut seen)?;
        }
        Method::Follow => {
            scan_steps(SCAN_STEP_MPH, lo_fps, hi_fps)?;
            let first = sample(&ctx, lo_fps)?;
            seen.see(lo_fps, first.neutral);
            unstable_at_lo = first.unstable;
            if !follow_range(&ctx, first.clone(), hi_fps, &mut found, &mut seen)? {
                hopf_stretch(&ctx, first, hi_fps, &mut found, &mut seen)?;
            }
        }
    }
    let mut crossings = Vec::new();
    for (a, b, direction, exact) in found {
        // The crossing eigenvalue: on the unstable side of the bracket, the unstable
        // one nearest the axis; at the crossing, the mode nearest to it.
        let side = if direction == Direction::Unstable {
            b
        } else {
            a
        };
        let target = unstable_eigenvalues(&ctx, side)?
            .into_iter()
            .filter(|s| s.1 >= 0.0)
            .min_by(|x, y| x.0.total_cmp(&y.0))
            .unwrap_or((0.0, 0.0));
        let v = exact.unwrap_or(0.5 * (a + b));
        let (ms, _) = modes_in(&ctx, v)?;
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
    let neutral = if seen.most > 0 {
        let (ms, _) = modes_in(&ctx, seen.at)?;
        Some(NeutralModes {
            speed_fps: seen.at,
            count: seen.most,
            modes: ms
                .into_iter()
                .filter(|m| matches!(m.verdict, Verdict::Neutral(_)))
                .collect(),
        })
    } else {
        None
    };
    Ok(Stability {
        lo_fps,
        hi_fps,
        unstable_at_lo,
        crossings,
        neutral,
        limits: ctx.limits(),
    })
}
