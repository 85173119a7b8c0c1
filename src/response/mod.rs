//! The response to the track's irregularities: the linear system
//! (s²M + sC + K) x = (s²B2 + sB1 + B0) u with outputs y = (Y0 + sY1 + s²Y2)(x; u),
//! every matrix from the generator (`modelgen::inputs`, `modelgen::outputs`):
//! frequency responses, output spectra and RMS values for track spectra
//! ([`spectrum`]), ride indices ([`ride`]), and the time-domain cross-check
//! ([`time`]).
//!
//! The track passes under the foremost contact first and under contact k a time
//! τ_k = (position_max − position_k)/V later: in the frequency domain its inputs
//! are the irregularity times e^(−iωτ_k), exactly. One track quantity (`Kind`:
//! alignment, cross-level or gauge) drives the inputs of that kind at every
//! contact; different quantities are taken as uncorrelated, so their output
//! spectra add.
//!
//! Spectra are one-sided, in the spatial wavenumber Ω (rad/ft here): the
//! irregularity's variance is ∫₀^∞ S(Ω) dΩ; at speed V the time frequency is
//! ω = VΩ and an output's variance is ∫ |H(VΩ)|² S(Ω) dΩ over the band.

#![allow(non_snake_case)]

pub mod ride;
pub mod spectrum;
pub mod time;
pub mod view;

use faer::Mat;
use faer::c64;
use faer::linalg::solvers::Solve;

use crate::Error;
use crate::model::Model;

/// A track quantity, each an input of every contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    Alignment,
    CrossLevel,
    Gauge,
}

impl Kind {
    pub const ALL: [Kind; 3] = [Kind::Alignment, Kind::CrossLevel, Kind::Gauge];
    /// The input kind's name in the model's inputs (`modelgen::inputs::KINDS`).
    pub fn name(self) -> &'static str {
        match self {
            Kind::Alignment => "alignment",
            Kind::CrossLevel => "cross_level",
            Kind::Gauge => "gauge",
        }
    }
    /// As the command line writes it.
    pub fn arg(self) -> &'static str {
        match self {
            Kind::Alignment => "alignment",
            Kind::CrossLevel => "cross-level",
            Kind::Gauge => "gauge",
        }
    }
    /// The input's unit in the model (report units).
    pub fn unit(self) -> &'static str {
        match self {
            Kind::CrossLevel => "rad",
            _ => "ft",
        }
    }
}

/// The numeric system of one model, parameter values and speed (report units).
#[derive(Clone, Debug)]
pub struct System {
    pub n: usize,
    /// Inputs: 3 per contact (alignment, cross-level, gauge).
    pub m: usize,
    /// Outputs.
    pub o: usize,
    /// ft/s.
    pub speed: f64,
    /// Row-major n × n.
    pub M: Vec<f64>,
    pub C: Vec<f64>,
    pub K: Vec<f64>,
    /// B0, B1, B2: row-major n × m.
    pub B: [Vec<f64>; 3],
    /// Y0, Y1, Y2: row-major o × (n + m).
    pub Y: [Vec<f64>; 3],
    /// Each input's kind (column order).
    pub kinds: Vec<Kind>,
    /// Each input's delay τ (s): the contact's distance behind the foremost over V.
    pub delays: Vec<f64>,
    /// Output names and units.
    pub outputs: Vec<(String, String)>,
}

impl System {
    /// The system of `model` at `values` and `speed` (ft/s, positive).
    pub fn new(model: &Model, values: &[f64], speed: f64) -> Result<System, Error> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(Error::new(format!(
                "the response needs a positive speed, found {speed} ft/s"
            )));
        }
        let info = &model.response;
        let n = model.n();
        let m = info.inputs.len();
        let o = info.outputs.len();
        if m == 0 {
            return Err(Error::new(format!(
                "model `{}` has no wheel/rail contact, so the track drives nothing (no inputs)",
                model.name
            )));
        }
        let mats = model.matrices(values, speed);
        let (layout, x) = model.response_values(values);
        let mut B = [vec![0.0; n * m], vec![0.0; n * m], vec![0.0; n * m]];
        let mut Y = [
            vec![0.0; o * (n + m)],
            vec![0.0; o * (n + m)],
            vec![0.0; o * (n + m)],
        ];
        let contacts = m / 3;
        let mut positions = vec![0.0; contacts];
        for (letter, p, idx, val) in layout.entries(&x) {
            let val = val * crate::speed::power(speed, p);
            match letter {
                'F' => B[0][idx] += val,
                'G' => B[1][idx] += val,
                'H' => B[2][idx] += val,
                'P' => Y[0][idx] += val,
                'Q' => Y[1][idx] += val,
                'R' => Y[2][idx] += val,
                'L' => positions[idx] += val,
                // The nonlinear elements' maps (`crate::nonlinear`).
                'S' | 'U' | 'T' | 'W' => {}
                other => {
                    return Err(Error::new(format!(
                        "model `{}`: unknown response part `{other}`",
                        model.name
                    )));
                }
            }
        }
        let front = positions.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let mut kinds = Vec::with_capacity(m);
        let mut delays = Vec::with_capacity(m);
        for (name, kind, _, c) in &info.inputs {
            let kd = Kind::ALL
                .into_iter()
                .find(|k| k.name() == kind)
                .ok_or_else(|| Error::new(format!("input `{name}` of unknown kind `{kind}`")))?;
            kinds.push(kd);
            delays.push((front - positions[*c]) / speed);
        }
        Ok(System {
            n,
            m,
            o,
            speed,
            M: mats.m,
            C: mats.c,
            K: mats.k,
            B,
            Y,
            kinds,
            delays,
            outputs: info
                .outputs
                .iter()
                .map(|x| (x.name.clone(), x.unit.clone()))
                .collect(),
        })
    }

    /// The index of output `name`, or an error listing the outputs.
    pub fn output_index(&self, name: &str) -> Result<usize, Error> {
        self.outputs
            .iter()
            .position(|(n, _)| n == name)
            .ok_or_else(|| {
                let names: Vec<&str> = self.outputs.iter().map(|(n, _)| n.as_str()).collect();
                Error::new(format!(
                    "unknown output `{name}` (the model's outputs: {})",
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                ))
            })
    }

    /// The input vector of a unit irregularity of `kind` at circular frequency
    /// `w` (rad/s): e^(−iωτ_k) in that kind's inputs, 0 elsewhere.
    pub fn input(&self, kind: Kind, w: f64) -> Vec<c64> {
        (0..self.m)
            .map(|j| {
                if self.kinds[j] == kind {
                    let ph = -w * self.delays[j];
                    c64::new(ph.cos(), ph.sin())
                } else {
                    c64::new(0.0, 0.0)
                }
            })
            .collect()
    }

    /// Every output's complex response at `w` (rad/s) to the inputs `u`:
    /// x = (s²M + sC + K)⁻¹ (s²B2 + sB1 + B0) u, y = Σ s^p Y_p (x; u).
    pub fn respond(&self, w: f64, u: &[c64]) -> Vec<c64> {
        let x = self.state(w, u);
        self.outputs_of(w, &x, u)
    }

    /// The coordinates' complex response x at `w` (rad/s) to the inputs `u`.
    pub fn state(&self, w: f64, u: &[c64]) -> Vec<c64> {
        let (n, m) = (self.n, self.m);
        let s = c64::new(0.0, w);
        let s2 = s * s;
        let a = Mat::<c64>::from_fn(n, n, |i, j| {
            let e = i * n + j;
            s2 * self.M[e] + s * self.C[e] + c64::new(self.K[e], 0.0)
        });
        let mut rhs = Mat::<c64>::zeros(n, 1);
        for i in 0..n {
            let mut acc = c64::new(0.0, 0.0);
            for (j, uj) in u.iter().enumerate() {
                let e = i * m + j;
                let b = s2 * self.B[2][e] + s * self.B[1][e] + c64::new(self.B[0][e], 0.0);
                acc += b * *uj;
            }
            rhs[(i, 0)] = acc;
        }
        let x = a.partial_piv_lu().solve(&rhs);
        (0..n).map(|i| x[(i, 0)]).collect()
    }

    /// The outputs Σ s^p Y_p (x; u) at `w` (rad/s).
    pub fn outputs_of(&self, w: f64, x: &[c64], u: &[c64]) -> Vec<c64> {
        let (n, m) = (self.n, self.m);
        let s = c64::new(0.0, w);
        let pw = [c64::new(1.0, 0.0), s, s * s];
        (0..self.o)
            .map(|r| {
                let mut y = c64::new(0.0, 0.0);
                for (p, f) in pw.iter().enumerate() {
                    let row = &self.Y[p][r * (n + m)..(r + 1) * (n + m)];
                    let mut acc = c64::new(0.0, 0.0);
                    for j in 0..n {
                        if row[j] != 0.0 {
                            acc += x[j] * row[j];
                        }
                    }
                    for j in 0..m {
                        if row[n + j] != 0.0 {
                            acc += u[j] * row[n + j];
                        }
                    }
                    y += *f * acc;
                }
                y
            })
            .collect()
    }

    /// Every output's frequency response to a unit irregularity of `kind` at `w` (rad/s).
    pub fn frf(&self, kind: Kind, w: f64) -> Vec<c64> {
        self.respond(w, &self.input(kind, w))
    }

    /// Whether any input of `kind` reaches anything: its columns of B and Y not all zero.
    pub fn feels(&self, kind: Kind) -> bool {
        let (n, m) = (self.n, self.m);
        (0..m).filter(|&j| self.kinds[j] == kind).any(|j| {
            self.B.iter().any(|b| (0..n).any(|i| b[i * m + j] != 0.0))
                || self
                    .Y
                    .iter()
                    .any(|y| (0..self.o).any(|r| y[r * (n + m) + n + j] != 0.0))
        })
    }
}

/// One output's RMS value and its spectrum.
#[derive(Clone, Debug, PartialEq)]
pub struct Rms {
    pub name: String,
    pub unit: String,
    pub rms: f64,
    /// ISO 2631-1 Wd-weighted RMS (m/s²) of a lateral acceleration output.
    pub weighted: Option<f64>,
}

/// The integration band of a spectrum, in wavenumber (rad/ft): lo ≥ 0, hi ≤ ∞.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    pub lo: f64,
    pub hi: f64,
}

/// ∫_lo^hi f(Ω) dΩ by adaptive Gauss–Legendre quadrature (7-point rule on a
/// panel against the sum over its halves, each component to a relative
/// tolerance of 1e-11 of its whole), in θ with Ω = scale·tan θ so that infinite
/// bands and peaks of any sharpness are handled alike. `f` gives every
/// component at once (the outputs share one solve per frequency).
pub fn integrate(f: &dyn Fn(f64) -> Vec<f64>, band: Band, scale: f64) -> Vec<f64> {
    let t0 = (band.lo / scale).atan();
    let t1 = if band.hi.is_infinite() {
        std::f64::consts::FRAC_PI_2
    } else {
        (band.hi / scale).atan()
    };
    let g = |t: f64| {
        let c = t.cos();
        let om = scale * t.tan();
        let mut y = f(if om.is_finite() { om } else { f64::MAX });
        let j = scale / (c * c);
        for v in &mut y {
            *v = if j.is_finite() && v.is_finite() {
                *v * j
            } else {
                0.0
            };
        }
        y
    };
    let panels = 64;
    let h = (t1 - t0) / panels as f64;
    let parts: Vec<Vec<f64>> = (0..panels)
        .map(|i| gauss7(&g, t0 + i as f64 * h, t0 + (i + 1) as f64 * h))
        .collect();
    let dim = parts[0].len();
    let tol: Vec<f64> = (0..dim)
        .map(|c| {
            1e-11
                * parts
                    .iter()
                    .map(|p| p[c].abs())
                    .sum::<f64>()
                    .max(f64::MIN_POSITIVE)
                / panels as f64
        })
        .collect();
    let mut out = vec![0.0; dim];
    for (i, whole) in parts.into_iter().enumerate() {
        let (a, b) = (t0 + i as f64 * h, t0 + (i + 1) as f64 * h);
        for (o, v) in out.iter_mut().zip(adapt(&g, a, b, whole, &tol, 30)) {
            *o += v;
        }
    }
    out
}

type VecFn<'a> = dyn Fn(f64) -> Vec<f64> + 'a;

fn adapt(g: &VecFn, a: f64, b: f64, whole: Vec<f64>, tol: &[f64], depth: u32) -> Vec<f64> {
    let m = 0.5 * (a + b);
    let (l, r) = (gauss7(g, a, m), gauss7(g, m, b));
    let done = depth == 0
        || l.iter()
            .zip(&r)
            .zip(&whole)
            .zip(tol)
            .all(|(((l, r), w), t)| ((l + r) - w).abs() <= t.max(1e-14 * (l.abs() + r.abs())));
    if done {
        return l.iter().zip(&r).map(|(a, b)| a + b).collect();
    }
    // Halve the tolerance only down to the rounding floor of the halves.
    let half: Vec<f64> = tol
        .iter()
        .zip(l.iter().zip(&r))
        .map(|(t, (a, b))| (t / 2.0).max(1e-14 * (a.abs() + b.abs())))
        .collect();
    let (x, y) = (
        adapt(g, a, m, l, &half, depth - 1),
        adapt(g, m, b, r, &half, depth - 1),
    );
    x.iter().zip(&y).map(|(a, b)| a + b).collect()
}

fn gauss7(g: &VecFn, a: f64, b: f64) -> Vec<f64> {
    // Gauss–Legendre nodes and weights, 7 points.
    const X: [f64; 4] = [
        0.0,
        0.405_845_151_377_397_2,
        0.741_531_185_599_394_4,
        0.949_107_912_342_758_5,
    ];
    const W: [f64; 4] = [
        0.417_959_183_673_469_4,
        0.381_830_050_505_118_9,
        0.279_705_391_489_276_7,
        0.129_484_966_168_869_7,
    ];
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut s: Vec<f64> = g(c).into_iter().map(|v| v * W[0]).collect();
    for i in 1..4 {
        for (k, (p, q)) in g(c - h * X[i]).into_iter().zip(g(c + h * X[i])).enumerate() {
            s[k] += W[i] * (p + q);
        }
    }
    s.iter().map(|v| v * h).collect()
}

/// The RMS of every output of `sys` driven by `track` over `band`
/// (wavenumbers in rad/ft), each track quantity uncorrelated with the others;
/// `weighted` adds the ISO 2631 Wd-weighted RMS of lateral accelerations
/// (outputs in ft/s²).
pub fn rms(sys: &System, track: &spectrum::Track, band: Band) -> Vec<Rms> {
    let v = sys.speed;
    let kinds: Vec<Kind> = Kind::ALL.into_iter().filter(|k| track.has(*k)).collect();
    let weighted: Vec<bool> = sys.outputs.iter().map(|(_, u)| u == "ft/s^2").collect();
    let o = sys.o;
    // Components: each output's power, then its Wd-weighted power.
    let f = |om: f64| {
        let w = v * om;
        let mut p = vec![0.0; 2 * o];
        for k in &kinds {
            let s = track.psd(*k, om);
            if s == 0.0 {
                continue;
            }
            let h = sys.frf(*k, w);
            for r in 0..o {
                p[r] += h[r].norm_sqr() * s;
            }
        }
        let wd = ride::wd_squared(w / (2.0 * std::f64::consts::PI));
        for r in 0..o {
            p[o + r] = if weighted[r] { p[r] * wd } else { 0.0 };
        }
        p
    };
    let p = integrate(&f, band, band_scale(band));
    let ft = crate::speed::fps_to_si(1.0);
    (0..o)
        .map(|r| Rms {
            name: sys.outputs[r].0.clone(),
            unit: sys.outputs[r].1.clone(),
            rms: p[r].sqrt(),
            weighted: weighted[r].then(|| p[o + r].sqrt() * ft),
        })
        .collect()
}

/// A wavenumber in the band's middle (geometric), for the quadrature's mapping.
fn band_scale(band: Band) -> f64 {
    match (band.lo > 0.0, band.hi.is_finite()) {
        (true, true) => (band.lo * band.hi).sqrt(),
        (true, false) => band.lo * 10.0,
        (false, true) => band.hi / 10.0,
        (false, false) => 0.1,
    }
}
