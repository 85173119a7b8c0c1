//! A model as a vector field for the cycles: y = (q, q̇), p = V (ft/s),
//!
//! ```text
//! q̇' = −M⁻¹ (C(V) q̇ + K(V) q + f(V, q, q̇))
//! ```
//!
//! with M, C, K the linearised matrices ([`Model::split`]: the linear elements
//! and each nonlinear element's linear stand-in) and f the nonlinear
//! elements' forces ([`Model::nonlinear_elements`]), which are each law's
//! force less its stand-in's ([`Elements::forces`]): together, the linear
//! elements and the laws. The field is the simulation's first-order system
//! (`crate::simulate::System`), so one place forms it: M factored once where
//! it does not depend on V.
//!
//! The branch starts where the field's own linearisation at the centre has
//! its Hopf point. That is the linear critical speed (of [`Model::split`])
//! when every element's linear stand-in is its tangent at the centre
//! (clearance springs, saturating creep); a friction element's stand-in is its
//! equivalent viscous damping at a stated amplitude, whereas at the centre the
//! (regularised) Coulomb law is stuck: a very stiff damper. Both speeds are
//! reported.

use faer::Mat;
use faer::linalg::solvers::Solve;

use super::VectorField;
use crate::Error;
use crate::model::Model;
use crate::model::lateral::Lateral;
use crate::simulate::System;

/// A model at one parameter set as a vector field in the speed: the
/// simulation's first-order system ([`System::field`]), evaluated at the
/// speed the continuation asks for.
pub struct VehicleField {
    system: System<'static>,
}

impl VehicleField {
    /// The field of `model` at `values`, with the friction laws'
    /// regularisation `regularisation` (see
    /// [`crate::nonlinear::FRICTION_REGULARISATION`]).
    pub fn new(model: &Model, values: &[f64], regularisation: f64) -> Result<VehicleField, Error> {
        let mut elements = model.nonlinear_elements(values)?;
        elements.regularisation = regularisation;
        let system = System::field(&model.split(values), elements)
            .map_err(|e| e.at(format!("model {}", model.name)))?;
        Ok(VehicleField { system })
    }
}

impl VectorField for VehicleField {
    fn dim(&self) -> usize {
        2 * self.system.n()
    }

    fn eval(&self, v: f64, y: &[f64], out: &mut [f64]) {
        self.system.derivative_at(v, y, out)
    }
}

/// The measure whose half peak-to-peak is a cycle's amplitude: the leading
/// wheelset's lateral displacement relative to the rails
/// ([`Model::leading_lateral`]); for a model without a wheel-rail contact
/// (a test oscillator, say), its first coordinate, so named.
pub fn amplitude_measure(model: &Model, values: &[f64]) -> Result<Lateral, Error> {
    if let Some(l) = model.leading_lateral(values)? {
        return Ok(l);
    }
    let first = model.coordinates.first().ok_or_else(|| {
        Error::new(format!(
            "model {} has no coordinate whose motion could measure a cycle",
            model.name
        ))
    })?;
    let mut coefficients = vec![0.0; model.n()];
    coefficients[0] = 1.0;
    Ok(Lateral {
        name: format!(
            "{} (the first coordinate: the model has no wheel-rail contact)",
            first.name
        ),
        coefficients,
        unit: first.unit.clone(),
    })
}

/// What `limit-cycles` computes for a model.
#[derive(Clone, Debug)]
pub struct Diagram {
    /// The linear analysis' critical speed (ft/s) and frequency (Hz): the
    /// linearised model ([`Model::split`]) over the range.
    pub linear_critical_fps: Option<f64>,
    pub linear_frequency_hz: Option<f64>,
    /// The Hopf point of the nonlinear field's linearisation at the centre,
    /// where the branch starts (speed in ft/s).
    pub hopf: Option<super::continuation::Start>,
    pub branch: super::continuation::Branch,
    /// The describing-function estimate, by amplitude.
    pub describing: Vec<DfPoint>,
    /// The measure whose half peak-to-peak is the amplitude
    /// ([`amplitude_measure`]).
    pub measure: Lateral,
}

/// How `limit_cycles` works: the continuation's options but the range and
/// weights, which follow from the model.
#[derive(Clone, Debug)]
pub struct Settings {
    pub mesh: super::collocation::Mesh,
    pub max_points: usize,
    /// The amplitude (ft) at which the branch stops.
    pub max_amplitude: f64,
    /// The friction laws' regularisation.
    pub regularisation: f64,
    /// The scale of displacements in the arclength norm (ft, rad).
    pub displacement_scale: f64,
    /// The scale of the speed in the arclength norm (ft/s).
    pub speed_scale: f64,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            mesh: super::collocation::Mesh {
                intervals: 40,
                degree: 4,
            },
            max_points: 300,
            max_amplitude: 0.2,
            regularisation: crate::nonlinear::FRICTION_REGULARISATION,
            displacement_scale: 1e-3,
            speed_scale: 5.0,
        }
    }
}

impl Diagram {
    /// The lowest speed (ft/s) on the branch with a stable cycle: the lowest
    /// stable point's, or a fold's next to a stable point (its estimate
    /// between the points, [`super::continuation::Point::fold_parameter`]).
    pub fn nonlinear_critical_fps(&self) -> Option<f64> {
        let pts = &self.branch.points;
        let stable = pts.iter().filter(|p| p.stable).map(|p| p.orbit.parameter);
        let folds = (0..pts.len())
            .filter(|&i| pts[i].fold && (pts[i].stable || (i > 0 && pts[i - 1].stable)))
            .filter_map(|i| pts[i].fold_parameter);
        stable.chain(folds).min_by(f64::total_cmp)
    }
    /// The speed (ft/s) of each fold: its estimate, else the point's.
    pub fn fold_speeds(&self) -> Vec<f64> {
        self.folds()
            .into_iter()
            .map(|i| {
                let p = &self.branch.points[i];
                p.fold_parameter.unwrap_or(p.orbit.parameter)
            })
            .collect()
    }
    /// The points where the branch turns (folds), by index.
    pub fn folds(&self) -> Vec<usize> {
        (0..self.branch.points.len())
            .filter(|&i| self.branch.points[i].fold)
            .collect()
    }
    /// Each point's amplitude (ft): half the peak-to-peak of the measure.
    pub fn amplitude(&self, i: usize) -> f64 {
        self.branch.points[i]
            .orbit
            .amplitude_along(&self.measure.coefficients)
    }
}

/// The bifurcation diagram of `model` at `values` over speeds [lo, hi] (ft/s).
pub fn limit_cycles(
    model: &Model,
    values: &crate::model::params::Values,
    lo: f64,
    hi: f64,
    s: &Settings,
) -> Result<Diagram, Error> {
    let st = crate::numeric::analysis::stability(model, values, lo, hi)?;
    let field = VehicleField::new(model, &values.values, s.regularisation)?;
    let steps = ((hi - lo) / 1.0).ceil().clamp(10.0, 2000.0) as usize;
    let hopf = super::continuation::hopf_point(&field, lo, hi, steps);
    let measure = amplitude_measure(model, &values.values)?;
    let n = model.n();
    let branch = match &hopf {
        None => super::continuation::Branch {
            points: Vec::new(),
            end: "no Hopf point of the nonlinear vehicle's centre in the range".into(),
        },
        Some(h) => {
            let sd = s.displacement_scale;
            let sv = sd * h.omega;
            let mut weights = vec![1.0 / (sd * sd); n];
            weights.extend(vec![1.0 / (sv * sv); n]);
            // The state norm sums n components: per component, as one.
            for w in &mut weights {
                *w /= n as f64;
            }
            let t0 = 2.0 * std::f64::consts::PI / h.omega;
            let o = super::continuation::Options {
                mesh: s.mesh,
                step: 0.05,
                min_step: 1e-5,
                max_step: 0.5,
                max_points: s.max_points,
                parameter_range: (lo, hi),
                state_weights: weights,
                period_weight: 1.0 / (0.1 * t0).powi(2),
                parameter_weight: 1.0 / (s.speed_scale * s.speed_scale),
                tol: 1e-7,
                max_newton: 15,
                multiplier_tol: 1e-6,
            };
            let (max, c) = (s.max_amplitude, &measure.coefficients);
            super::continuation::from_hopf(&field, h, &o, &|x| x.amplitude_along(c) > max)
        }
    };
    let describing = match st.critical() {
        Some(c) => {
            let k = 100;
            let amps: Vec<f64> = (1..=k)
                .map(|i| s.max_amplitude * (i as f64 / k as f64).powi(2))
                .collect();
            describing_function(
                model,
                &values.values,
                s.regularisation,
                (
                    c.speed_fps,
                    2.0 * std::f64::consts::PI * c.frequency_hz,
                    &c.mode.vector,
                ),
                &amps,
                lo,
                hi,
            )?
        }
        None => Vec::new(),
    };
    Ok(Diagram {
        describing,
        linear_critical_fps: st.critical_fps(),
        linear_frequency_hz: st.critical().map(|c| c.frequency_hz),
        hopf,
        branch,
        measure,
    })
}

/// One point of the describing-function estimate: at amplitude `amplitude`
/// of the measure ([`amplitude_measure`]), the speed (ft/s) and frequency (rad/s) at which the
/// quasi-linear vehicle is neutrally stable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DfPoint {
    pub amplitude: f64,
    pub speed: f64,
    pub omega: f64,
}

/// The quadrature points of a describing function over one cycle.
pub const DF_POINTS: usize = 512;

/// The describing-function estimate (Cooperrider [28]: quasi-linear
/// equivalent elements per amplitude, the linear Hopf condition solved at
/// each): at each amplitude A of `amplitudes`, the speed V and frequency ω
/// with
///
/// ```text
/// (K(V) − ω²M + iωC(V)) x + N(x, ω, V) = 0,   c·x = A
/// ```
///
/// c the amplitude measure ([`amplitude_measure`]: the leading wheelset's
/// lateral relative to the rails), N the first harmonic of the laws' forces
/// over the cycle q = Re(x e^{iωt})
/// ([`Elements::first_harmonic`]: every element's describing function on its
/// channel's motion, the channels' amplitudes from the mode x itself), by
/// Newton's method (forward differences) from the previous amplitude's
/// solution, the first from `start` (speed ft/s, ω, the displacements of the
/// linear crossing mode). Amplitudes where it does not converge, or whose
/// speed leaves [lo, hi], are left out.
#[allow(clippy::too_many_arguments)]
pub fn describing_function(
    model: &Model,
    values: &[f64],
    regularisation: f64,
    start: (f64, f64, &[(f64, f64)]),
    amplitudes: &[f64],
    lo: f64,
    hi: f64,
) -> Result<Vec<DfPoint>, Error> {
    let n = model.n();
    let coef = amplitude_measure(model, values)?.coefficients;
    let split = model.split(values);
    let mut el = model.nonlinear_elements(values)?;
    el.regularisation = regularisation;
    let (v0, w0, x0) = start;
    // c·x, complex.
    let measure = |x: &[(f64, f64)]| {
        coef.iter()
            .zip(x)
            .fold((0.0, 0.0), |(re, im), (c, x)| (re + c * x.0, im + c * x.1))
    };
    let (lr, li) = measure(x0);
    let d2 = (lr * lr + li * li).max(f64::MIN_POSITIVE);
    // x / (c·x): the shape whose measure is 1.
    let shape: Vec<(f64, f64)> = x0
        .iter()
        .map(|&(a, b)| ((a * lr + b * li) / d2, (b * lr - a * li) / d2))
        .collect();
    // The unknowns: Re x, Im x, ω, V; the equations: the dynamic ones' real
    // and imaginary parts, and c·x = A (real).
    let dim = 2 * n + 2;
    let residual = |u: &[f64], amp: f64| -> Vec<f64> {
        let x: Vec<(f64, f64)> = (0..n).map(|j| (u[j], u[n + j])).collect();
        let (w, v) = (u[dim - 2], u[dim - 1]);
        let mats = split.at(v);
        let nl = el.first_harmonic(v, &x, w, DF_POINTS);
        let mut r = vec![0.0; dim];
        for i in 0..n {
            let (mut re, mut im) = nl[i];
            for (j, xj) in x.iter().enumerate() {
                let a = mats.k[i * n + j] - w * w * mats.m[i * n + j];
                let b = w * mats.c[i * n + j];
                re += a * xj.0 - b * xj.1;
                im += b * xj.0 + a * xj.1;
            }
            r[i] = re;
            r[n + i] = im;
        }
        let (mr, mi) = measure(&x);
        r[2 * n] = mr - amp;
        r[2 * n + 1] = mi;
        r
    };
    let mut out = Vec::new();
    let mut u: Option<Vec<f64>> = None;
    let mut prev_amp = 1.0;
    // At each amplitude, the chord method: the Jacobian (in x, the laws'
    // Jacobians' first harmonic; in ω and V, forward differences) kept
    // while the steps shrink at least by half, and formed again where they
    // do not; it converges to the same roots as Newton's method (the test is
    // on the step), and at some amplitudes where Newton's full steps
    // diverged.
    for &amp in amplitudes {
        let mut x: Vec<f64> = match &u {
            None => {
                let mut x: Vec<f64> = shape.iter().map(|s| s.0 * amp).collect();
                x.extend(shape.iter().map(|s| s.1 * amp));
                x.extend([w0, v0]);
                x
            }
            Some(p) => {
                // The previous solution, the shape scaled to the new amplitude.
                let mut x: Vec<f64> = p[..dim - 2].iter().map(|v| v * amp / prev_amp).collect();
                x.extend([p[dim - 2], p[dim - 1]]);
                x
            }
        };
        let mut converged = false;
        let mut last = f64::INFINITY;
        let mut lu: Option<faer::linalg::solvers::PartialPivLu<f64>> = None;
        for _ in 0..30 {
            let r = residual(&x, amp);
            let factor = match lu.take() {
                Some(f) => f,
                None => {
                    let mut jac = Mat::<f64>::zeros(dim, dim);
                    // ω and V: forward differences of the residual.
                    for c in dim - 2..dim {
                        let h = 1e-7 * (x[c].abs() + 1.0);
                        let mut y = x.clone();
                        y[c] += h;
                        let ry = residual(&y, amp);
                        for i in 0..dim {
                            jac[(i, c)] = (ry[i] - r[i]) / h;
                        }
                    }
                    // Re x, Im x: the linear part exactly and the laws'
                    // first harmonic by the quadrature of their Jacobians.
                    let xc: Vec<(f64, f64)> = (0..n).map(|j| (x[j], x[n + j])).collect();
                    let (w, v) = (x[dim - 2], x[dim - 1]);
                    let mats = split.at(v);
                    let (by_re, by_im) = el.first_harmonic_jacobian(
                        v,
                        &xc,
                        w,
                        DF_POINTS,
                        (super::FD_STEP, super::FD_FLOOR),
                    );
                    for i in 0..n {
                        for j in 0..n {
                            let a = mats.k[i * n + j] - w * w * mats.m[i * n + j];
                            let b = w * mats.c[i * n + j];
                            let (dr, di) = (by_re[i * n + j], by_im[i * n + j]);
                            jac[(i, j)] = dr.0 + a;
                            jac[(n + i, j)] = dr.1 + b;
                            jac[(i, n + j)] = di.0 - b;
                            jac[(n + i, n + j)] = di.1 + a;
                        }
                    }
                    for j in 0..n {
                        jac[(2 * n, j)] = coef[j];
                        jac[(2 * n + 1, n + j)] = coef[j];
                    }
                    jac.partial_piv_lu()
                }
            };
            let rhs = Mat::<f64>::from_fn(dim, 1, |i, _| -r[i]);
            let dx = factor.solve(&rhs);
            let mut big: f64 = 0.0;
            for c in 0..dim {
                let d = dx[(c, 0)];
                // Damped: at most a fifth of the speed or frequency per step.
                let lim = if c >= dim - 2 {
                    0.2 * x[c].abs()
                } else {
                    f64::INFINITY
                };
                let d = d.clamp(-lim, lim);
                x[c] += d;
                let scale = if c < dim - 2 { amp } else { x[c].abs() };
                big = big.max(d.abs() / scale);
            }
            if !x.iter().all(|v| v.is_finite()) || x[dim - 2] <= 0.0 || x[dim - 1] <= 0.0 {
                break;
            }
            if big < 1e-9 {
                converged = true;
                break;
            }
            // Keep the factors while the steps contract by half or more.
            if big < 0.5 * last {
                lu = Some(factor);
            }
            last = big;
        }
        if converged && x[dim - 1] >= lo && x[dim - 1] <= hi {
            out.push(DfPoint {
                amplitude: amp,
                speed: x[dim - 1],
                omega: x[dim - 2],
            });
            u = Some(x);
            prev_amp = amp;
        }
    }
    Ok(out)
}

/// The lowest speed (ft/s) of the describing-function estimate with a stable
/// cycle: where V rises with the amplitude (a cycle whose growth rate falls
/// as it grows), the lowest such speed.
pub fn describing_critical_fps(df: &[DfPoint]) -> Option<f64> {
    df.windows(2)
        .filter(|w| w[1].speed > w[0].speed)
        .map(|w| w[0].speed)
        .min_by(f64::total_cmp)
}
