//! Continuation of limit cycles in a model parameter at a fixed speed
//! (issue 17, item 3), and the fold curve: the nonlinear critical speed
//! against a parameter.
//!
//! The field is the simulation's first-order system, as for the speed
//! ([`super::vehicle::VehicleField`]), but built at the parameter value the
//! continuation asks for: the parameter set with `NAME=x` (or `NAME*=x`, a
//! ratio to the set's value) applied, the matrices split and M factored
//! again. The last few systems are kept, since the collocation evaluates the
//! field at one parameter (and at one difference step beside it) many times
//! over.
//!
//! A parameter branch starts at the Hopf point of the centre in the
//! parameter (as a speed branch does in the speed), or at a cycle of a speed
//! branch at the fixed speed: a cycle at (V, p0) is a point of both.

use std::sync::{Arc, Mutex};

use super::VectorField;
use super::collocation::Orbit;
use super::continuation::{self, Branch, Options, Start};
use super::vehicle::{self, Diagram, Settings, VehicleField};
use crate::Error;
use crate::model::Model;
use crate::model::params::{self, Values};
use crate::numeric::sweep::{self, Vary};
use crate::simulate::System;

/// How many systems (parameter values) a [`ParameterField`] keeps.
const CACHED: usize = 4;

/// A model at one speed as a vector field in one parameter (`vary`'s, in
/// its unit or as a ratio to the set's value).
pub struct ParameterField<'m> {
    model: &'m Model,
    base: Vec<f64>,
    vary: Vary,
    speed: f64,
    regularisation: f64,
    n: usize,
    cache: Mutex<Vec<(u64, Arc<System<'static>>)>>,
}

impl<'m> ParameterField<'m> {
    /// The field of `model` at speed `speed` (ft/s), the parameter `vary`
    /// applied to `values`; an error when the parameter is unknown or the
    /// system cannot be formed at the set's value.
    pub fn new(
        model: &'m Model,
        values: &[f64],
        vary: &Vary,
        speed: f64,
        regularisation: f64,
    ) -> Result<ParameterField<'m>, Error> {
        let f = ParameterField {
            model,
            base: values.to_vec(),
            vary: vary.clone(),
            speed,
            regularisation,
            n: model.n(),
            cache: Mutex::new(Vec::new()),
        };
        let p0 = current(model, values, vary)?;
        f.build(p0)?;
        Ok(f)
    }

    /// The parameter values at `p`.
    pub fn values_at(&self, p: f64) -> Result<Vec<f64>, Error> {
        let mut v = self.base.clone();
        params::apply(self.model, &mut v, &self.vary.overrides_at(p))?;
        Ok(v)
    }

    fn build(&self, p: f64) -> Result<Arc<System<'static>>, Error> {
        let v = self.values_at(p)?;
        let mut elements = self.model.nonlinear_elements(&v)?;
        elements.regularisation = self.regularisation;
        let system = System::field(&self.model.split(&v), elements)
            .map_err(|e| e.at(format!("model {}", self.model.name)))?;
        Ok(Arc::new(system))
    }

    fn system(&self, p: f64) -> Option<Arc<System<'static>>> {
        let key = p.to_bits();
        {
            let cache = self.cache.lock().ok()?;
            if let Some((_, s)) = cache.iter().find(|(k, _)| *k == key) {
                return Some(s.clone());
            }
        }
        let s = self.build(p).ok()?;
        let mut cache = self.cache.lock().ok()?;
        if cache.len() >= CACHED {
            cache.remove(0);
        }
        cache.push((key, s.clone()));
        Some(s)
    }
}

impl VectorField for ParameterField<'_> {
    fn dim(&self) -> usize {
        2 * self.n
    }

    /// NaN where the system cannot be formed (Newton fails there and the
    /// continuation halves its step).
    fn eval(&self, p: f64, y: &[f64], out: &mut [f64]) {
        match self.system(p) {
            Some(s) => s.derivative_at(self.speed, y, out),
            None => out.fill(f64::NAN),
        }
    }
}

/// The varied parameter's value at `values`: 1 for a ratio, else the first
/// named parameter's value (in its unit).
pub fn current(model: &Model, values: &[f64], vary: &Vary) -> Result<f64, Error> {
    if vary.ratio {
        return Ok(1.0);
    }
    let i = model.used_index(vary.first()).ok_or_else(|| {
        Error::new(format!(
            "unknown parameter `{}` for model {}",
            vary.first(),
            model.name
        ))
    })?;
    Ok(values[i])
}

/// The continuation's options for a model's branch: the settings' mesh and
/// the arclength norm's scales (displacements `displacement_scale`, rates
/// that times ω, the period a tenth of 2π/ω, the parameter
/// `parameter_scale`), as [`vehicle::limit_cycles`] sets them for the speed.
pub fn options(
    n: usize,
    omega: f64,
    range: (f64, f64),
    parameter_scale: f64,
    s: &Settings,
) -> Options {
    let sd = s.displacement_scale;
    let sv = sd * omega;
    let mut weights = vec![1.0 / (sd * sd); n];
    weights.extend(vec![1.0 / (sv * sv); n]);
    for w in &mut weights {
        *w /= n as f64;
    }
    let t0 = 2.0 * std::f64::consts::PI / omega;
    Options {
        mesh: s.mesh,
        step: 0.05,
        min_step: 1e-5,
        max_step: 0.5,
        max_points: s.max_points,
        parameter_range: range,
        state_weights: weights,
        period_weight: 1.0 / (0.1 * t0).powi(2),
        parameter_weight: 1.0 / (parameter_scale * parameter_scale),
        tol: 1e-7,
        max_newton: 15,
        multiplier_tol: 1e-6,
    }
}

/// Where a parameter branch started.
#[derive(Clone, Debug, PartialEq)]
pub enum Origin {
    /// The Hopf point of the centre in the parameter.
    Hopf,
    /// A cycle of the speed branch at the fixed speed and the set's value,
    /// followed towards increasing (+1) or decreasing (−1) parameter.
    SpeedBranch { direction: f64 },
}

/// The cycles of a model at one speed against a parameter.
#[derive(Clone, Debug)]
pub struct ParameterDiagram {
    pub vary: Vary,
    /// The fixed speed (ft/s).
    pub speed: f64,
    /// The parameter's value in the set (1 for a ratio).
    pub set_value: f64,
    /// The Hopf point of the centre in the parameter range.
    pub hopf: Option<Start>,
    pub branches: Vec<(Origin, Branch)>,
    /// The amplitude's measure ([`vehicle::amplitude_measure`] at the set's
    /// values).
    pub measure: crate::model::lateral::Lateral,
}

impl ParameterDiagram {
    /// Each fold's parameter (its estimate, else the point's), every branch.
    pub fn folds(&self) -> Vec<f64> {
        self.branches
            .iter()
            .flat_map(|(_, b)| b.points.iter())
            .filter(|p| p.fold)
            .map(|p| p.fold_parameter.unwrap_or(p.orbit.parameter))
            .collect()
    }
}

/// The cycles of a speed branch at speed `v` (ft/s): wherever the branch
/// passes `v` between two points, the nearer point corrected by Newton's
/// method at `v` (period and orbit unknown).
pub fn cycles_at_speed(field: &VehicleField, d: &Diagram, v: f64) -> Vec<Orbit> {
    let pts = &d.branch.points;
    let mut out = Vec::new();
    for i in 1..pts.len() {
        let (a, b) = (pts[i - 1].orbit.parameter, pts[i].orbit.parameter);
        if (a - v) * (b - v) > 0.0 || a == b {
            continue;
        }
        let near = if (a - v).abs() <= (b - v).abs() {
            i - 1
        } else {
            i
        };
        let mut g = pts[near].orbit.clone();
        g.parameter = v;
        if let Some((x, _)) = continuation::orbit_at(field, &g, 1e-9, 20) {
            // The same cycle met again (a point exactly at v is in two pairs).
            let dup = out.iter().any(|o: &Orbit| {
                (o.period - x.period).abs() < 1e-6 * x.period
                    && (o.amplitude(0) - x.amplitude(0)).abs() < 1e-6 * x.amplitude(0).abs()
            });
            if !dup {
                out.push(x);
            }
        }
    }
    out
}

/// The cycles of `model` at `values` and speed `speed` (ft/s) against
/// `vary` over its range: the branch from the Hopf point of the centre in
/// the parameter (if there is one in the range, by a scan of `scan` points),
/// and from each of `seeds` (cycles at `speed` and the set's value, e.g.
/// [`cycles_at_speed`]) both ways. The parameter's scale in the arclength
/// norm is a fortieth of the range.
pub fn parameter_branches(
    model: &Model,
    values: &Values,
    vary: &Vary,
    speed: f64,
    seeds: &[Orbit],
    scan: usize,
    s: &Settings,
) -> Result<ParameterDiagram, Error> {
    let field = ParameterField::new(model, &values.values, vary, speed, s.regularisation)?;
    let set_value = current(model, &values.values, vary)?;
    let measure = vehicle::amplitude_measure(model, &values.values)?;
    let n = model.n();
    let range = (vary.lo, vary.hi);
    let scale = (vary.hi - vary.lo) / 40.0;
    let max = s.max_amplitude;
    let stop = |x: &Orbit| x.amplitude_along(&measure.coefficients) > max;
    let hopf = continuation::hopf_point(&field, vary.lo, vary.hi, scan);
    let mut branches = Vec::new();
    if let Some(h) = &hopf {
        let o = options(n, h.omega, range, scale, s);
        branches.push((Origin::Hopf, continuation::from_hopf(&field, h, &o, &stop)));
    }
    // A seeded branch that shrinks to the Hopf point would pass through it
    // (the same cycles, half a period on) and retrace itself: it stops at a
    // fifth of the norm's displacement scale.
    let min = 0.2 * s.displacement_scale;
    let seeded_stop = |x: &Orbit| {
        let a = x.amplitude_along(&measure.coefficients);
        a > max || a < min
    };
    for seed in seeds {
        let omega = 2.0 * std::f64::consts::PI / seed.period;
        let o = options(n, omega, range, scale, s);
        let mut g = seed.clone();
        g.parameter = set_value;
        for direction in [1.0, -1.0] {
            if let Some(b) = continuation::from_orbit(&field, &g, direction, &o, &seeded_stop) {
                branches.push((Origin::SpeedBranch { direction }, b));
            }
        }
    }
    Ok(ParameterDiagram {
        vary: vary.clone(),
        speed,
        set_value,
        hopf,
        branches,
        measure,
    })
}

/// One point of a fold curve: the speed branch at one value of the
/// parameter.
#[derive(Clone, Debug)]
pub struct FoldPoint {
    pub parameter: f64,
    pub linear_critical_fps: Option<f64>,
    pub hopf_fps: Option<f64>,
    pub fold_fps: Vec<f64>,
    pub nonlinear_critical_fps: Option<f64>,
    /// The amplitude at each fold's point.
    pub fold_amplitudes: Vec<f64>,
    pub points: usize,
    pub end: String,
}

/// The fold curve: the speed branch over [lo, hi] (ft/s) of `model` at
/// `values` with `vary` at each of `at`, its folds and nonlinear critical
/// speed ([`vehicle::limit_cycles`] at each value: the branch starts anew
/// from each value's Hopf point, so no value's answer depends on the one
/// before).
pub fn fold_curve(
    model: &Model,
    values: &Values,
    vary: &Vary,
    at: &[f64],
    lo: f64,
    hi: f64,
    s: &Settings,
) -> Result<Vec<FoldPoint>, Error> {
    at.iter()
        .map(|&p| {
            let v = sweep::with_overrides(model, values, &vary.overrides_at(p))?;
            let d = vehicle::limit_cycles(model, &v, lo, hi, s)?;
            Ok(FoldPoint {
                parameter: p,
                linear_critical_fps: d.linear_critical_fps,
                hopf_fps: d.hopf.as_ref().map(|h| h.parameter),
                fold_fps: d.fold_speeds(),
                nonlinear_critical_fps: d.nonlinear_critical_fps(),
                fold_amplitudes: d.folds().into_iter().map(|i| d.amplitude(i)).collect(),
                points: d.branch.points.len(),
                end: d.branch.end.clone(),
            })
        })
        .collect()
}
