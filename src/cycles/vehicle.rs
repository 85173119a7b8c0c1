//! A model as a vector field for the cycles: y = (q, q̇), p = V (ft/s),
//!
//! ```text
//! q̇' = −M⁻¹ (C(V) q̇ + K(V) q + f(V, q, q̇))
//! ```
//!
//! with M, C, K the generated matrices (the linear elements only:
//! [`Model::generated_split`]) and f the nonlinear elements' forces
//! ([`Model::nonlinear_elements`]). M does not depend on V in the built-in
//! models; it is then factored once, M⁻¹C_p and M⁻¹K_p formed per power of V,
//! and a field evaluation is a few matrix-vector products; a model whose M
//! does depend on V is factored at each evaluation.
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
use crate::nonlinear::{Elements, Forces};

/// A model at one parameter set as a vector field in the speed.
pub struct VehicleField {
    n: usize,
    /// M⁻¹ when M does not depend on V.
    minv: Option<Vec<f64>>,
    /// (power of V, M⁻¹C_p or C_p, M⁻¹K_p or K_p).
    parts: Vec<(i32, Vec<f64>, Vec<f64>)>,
    m_parts: Vec<(i32, Vec<f64>)>,
    elements: Elements,
}

impl VehicleField {
    /// The field of `model` at `values`, with the friction laws'
    /// regularisation `regularisation` (see
    /// [`crate::nonlinear::FRICTION_REGULARISATION`]).
    pub fn new(model: &Model, values: &[f64], regularisation: f64) -> Result<VehicleField, Error> {
        let n = model.n();
        let split = model.generated_split(values);
        let mut elements = model.nonlinear_elements(values)?;
        elements.regularisation = regularisation;
        let parts = split.parts();
        let m_parts: Vec<(i32, Vec<f64>)> = parts
            .iter()
            .filter(|((c, _), _)| *c == 'M')
            .map(|((_, p), x)| (*p, x.clone()))
            .collect();
        let constant_m = m_parts.iter().all(|(p, _)| *p == 0);
        let minv = if constant_m {
            let m = Mat::<f64>::from_fn(n, n, |i, j| {
                m_parts.iter().map(|(_, x)| x[i * n + j]).sum::<f64>()
            });
            let inv = m.partial_piv_lu().solve(Mat::<f64>::identity(n, n));
            let v: Vec<f64> = (0..n * n).map(|k| inv[(k / n, k % n)]).collect();
            if !v.iter().all(|x| x.is_finite()) {
                return Err(Error::new(format!(
                    "model {}: the mass matrix is singular",
                    model.name
                )));
            }
            Some(v)
        } else {
            None
        };
        let mut powers: Vec<i32> = parts
            .keys()
            .filter(|(c, _)| *c != 'M')
            .map(|(_, p)| *p)
            .collect();
        powers.sort();
        powers.dedup();
        let zero = vec![0.0; n * n];
        let premultiply = |x: &[f64]| -> Vec<f64> {
            match &minv {
                None => x.to_vec(),
                Some(mi) => {
                    let mut out = vec![0.0; n * n];
                    for i in 0..n {
                        for k in 0..n {
                            let a = mi[i * n + k];
                            if a != 0.0 {
                                for j in 0..n {
                                    out[i * n + j] += a * x[k * n + j];
                                }
                            }
                        }
                    }
                    out
                }
            }
        };
        let parts = powers
            .into_iter()
            .map(|p| {
                let c = parts.get(&('C', p)).unwrap_or(&zero);
                let k = parts.get(&('K', p)).unwrap_or(&zero);
                (p, premultiply(c), premultiply(k))
            })
            .collect();
        Ok(VehicleField {
            n,
            minv,
            parts,
            m_parts,
            elements,
        })
    }

    pub fn elements(&self) -> &Elements {
        &self.elements
    }
}

impl VectorField for VehicleField {
    fn dim(&self) -> usize {
        2 * self.n
    }

    fn eval(&self, v: f64, y: &[f64], out: &mut [f64]) {
        let n = self.n;
        let (q, qd) = y.split_at(n);
        out[..n].copy_from_slice(qd);
        // f: the nonlinear forces, M⁻¹f if M is constant.
        let mut fnl = vec![0.0; n];
        self.elements.add(v, q, qd, &mut fnl);
        let mut rhs = match &self.minv {
            Some(mi) => (0..n)
                .map(|i| (0..n).map(|k| mi[i * n + k] * fnl[k]).sum::<f64>())
                .collect(),
            None => fnl,
        };
        for (p, c, k) in &self.parts {
            let s = v.powi(*p);
            for i in 0..n {
                let mut acc = 0.0;
                for j in 0..n {
                    acc += c[i * n + j] * qd[j] + k[i * n + j] * q[j];
                }
                rhs[i] += s * acc;
            }
        }
        match &self.minv {
            Some(_) => {
                for i in 0..n {
                    out[n + i] = -rhs[i];
                }
            }
            None => {
                let m = Mat::<f64>::from_fn(n, n, |i, j| {
                    self.m_parts
                        .iter()
                        .map(|(p, x)| v.powi(*p) * x[i * n + j])
                        .sum::<f64>()
                });
                let b = Mat::<f64>::from_fn(n, 1, |i, _| rhs[i]);
                let x = m.partial_piv_lu().solve(&b);
                for i in 0..n {
                    out[n + i] = -x[(i, 0)];
                }
            }
        }
    }
}

/// The coordinate whose amplitude measures a cycle: the first named `x_w1`,
/// else `x`, else the first coordinate.
pub fn amplitude_coordinate(model: &Model) -> usize {
    let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
    names
        .iter()
        .position(|c| *c == "x_w1")
        .or_else(|| names.iter().position(|c| *c == "x"))
        .unwrap_or(0)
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
    /// The coordinate whose half peak-to-peak is the amplitude.
    pub amplitude_index: usize,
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
            displacement_scale: 0.01,
            speed_scale: 5.0,
        }
    }
}

impl Diagram {
    /// The lowest speed (ft/s) on the branch with a stable cycle.
    pub fn nonlinear_critical_fps(&self) -> Option<f64> {
        self.branch
            .points
            .iter()
            .filter(|p| p.stable)
            .map(|p| p.orbit.parameter)
            .min_by(f64::total_cmp)
    }
    /// The points where the branch turns (folds), by index.
    pub fn folds(&self) -> Vec<usize> {
        (0..self.branch.points.len())
            .filter(|&i| self.branch.points[i].fold)
            .collect()
    }
    /// Each point's amplitude (ft or the coordinate's unit).
    pub fn amplitude(&self, i: usize) -> f64 {
        self.branch.points[i].orbit.amplitude(self.amplitude_index)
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
    let amplitude_index = amplitude_coordinate(model);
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
                tol: 1e-8,
                max_newton: 10,
                multiplier_tol: 1e-6,
            };
            let max = s.max_amplitude;
            super::continuation::from_hopf(&field, h, &o, &|x| x.amplitude(amplitude_index) > max)
        }
    };
    Ok(Diagram {
        linear_critical_fps: st.critical_fps(),
        linear_frequency_hz: st.critical().map(|c| c.frequency_hz),
        hopf,
        branch,
        amplitude_index,
    })
}
