//! The nonlinear elements of a model (friction, clearance, profile contact)
//! at run time: the force laws, evaluated on the channels (deflections, rates,
//! creepages) the generator derived, and applied through the elements' test
//! maps. No equation of motion is written here: the maps come from the
//! generator; this module knows only the laws.
//!
//! The equations a simulation integrates are
//!
//! ```text
//! M(V) q̈ + C(V) q̇ + K(V) q + f(V, q, q̇) = 0
//! ```
//!
//! with M, C, K the model's linear matrices as every analysis sees them
//! (`Model::split`: the generated matrices of the linear elements plus each
//! nonlinear law's linear stand-in) and f the generalised force
//! [`Forces::add`] adds: each law's force less its stand-in's, so that the sum
//! is the generated matrices' forces plus the laws'.

/// The generalised forces of a model's nonlinear elements at one instant.
pub trait Forces: Send + Sync {
    /// Adds the nonlinear elements' generalised force f(V, q, q̇) (one entry per
    /// coordinate, in the rows of M, C and K; report units) to `out`, at speed
    /// `speed` (ft/s).
    fn add(&self, speed: f64, q: &[f64], qdot: &[f64], out: &mut [f64]);

    /// True when the model has no nonlinear element (f is identically zero).
    fn is_empty(&self) -> bool;

    /// Adds ∂f/∂q and ∂f/∂q̇ (each n × n, row-major: row the force's
    /// coordinate, column the coordinate or rate varied) at `speed` to
    /// `out`, by forward differences with steps `step.0`·(|x| + `step.1`).
    /// By default of [`Forces::add`] in each coordinate and rate (2n
    /// evaluations); a model's laws ([`Elements`]) by the chain through their
    /// channels.
    fn add_jacobian(
        &self,
        speed: f64,
        y: (&[f64], &[f64]),
        step: (f64, f64),
        out: (&mut [f64], &mut [f64]),
    ) {
        let (q, qdot) = y;
        let n = q.len();
        let mut f0 = vec![0.0; n];
        self.add(speed, q, qdot, &mut f0);
        let (mut x, mut f) = ([q.to_vec(), qdot.to_vec()], vec![0.0; n]);
        for (which, d) in [out.0, out.1].into_iter().enumerate() {
            for j in 0..n {
                let x0 = x[which][j];
                let h = step.0 * (x0.abs() + step.1);
                x[which][j] = x0 + h;
                f.fill(0.0);
                self.add(speed, &x[0], &x[1], &mut f);
                x[which][j] = x0;
                for i in 0..n {
                    d[i * n + j] += (f[i] - f0[i]) / h;
                }
            }
        }
    }
}

/// A reference to forces is forces (a simulation may borrow them).
impl<T: Forces + ?Sized> Forces for &T {
    fn add(&self, speed: f64, q: &[f64], qdot: &[f64], out: &mut [f64]) {
        (**self).add(speed, q, qdot, out)
    }
    fn is_empty(&self) -> bool {
        (**self).is_empty()
    }
    fn add_jacobian(
        &self,
        speed: f64,
        y: (&[f64], &[f64]),
        step: (f64, f64),
        out: (&mut [f64], &mut [f64]),
    ) {
        (**self).add_jacobian(speed, y, step, out)
    }
}

/// The forces of a model with no nonlinear element.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoForces;

impl Forces for NoForces {
    fn add(&self, _speed: f64, _q: &[f64], _qdot: &[f64], _out: &mut [f64]) {}
    fn add_jacobian(
        &self,
        _: f64,
        _: (&[f64], &[f64]),
        _: (f64, f64),
        _: (&mut [f64], &mut [f64]),
    ) {
    }
    fn is_empty(&self) -> bool {
        true
    }
}

use std::collections::BTreeMap;
use std::f64::consts::PI;

use modelgen::catalog::NonlinearInfo;
use modelgen::nonlinear::Law;

use crate::Error;

/// The friction laws' regularisation: within |v| < ε·ωA of zero rate the
/// Coulomb force F·sign(v) is replaced by F·tanh(v/(ε·ωA)), ωA the velocity
/// amplitude of the motion the equivalent damping was stated for. The default;
/// the effect of halving it on a limit cycle is measured by a test
/// (tests/it/nonlinear.rs) and stated in README.
pub const FRICTION_REGULARISATION: f64 = 1e-3;

/// One entry of a channel or force map: (row, column, power of V, value).
type Entry = (usize, usize, i32, f64);

/// A model's nonlinear elements at one parameter set: the channel maps G0, G1,
/// the force maps T and the laws' values, evaluated from the generator's
/// kernel (`modelgen::nonlinear`).
#[derive(Clone, Debug)]
pub struct Elements {
    n: usize,
    info: NonlinearInfo,
    g: [Vec<Entry>; 2],
    t: Vec<Entry>,
    values: Vec<f64>,
    /// See [`FRICTION_REGULARISATION`].
    pub regularisation: f64,
    /// The contact geometry of the wheel and rail profiles, for every
    /// saturating contact (none: the linear geometry of λ1, Δ1).
    pub geometry: Option<ContactTable>,
}

/// The contact geometry as functions of the wheelset's lateral displacement y
/// relative to the rails (ft, positive to the left): each wheel's rolling
/// radius and contact angle less their centred values, interpolated linearly
/// between the rows (outside the table: an error the caller sees as the
/// table's range, since the flange contact stiffness should stop the wheelset
/// first).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactTable {
    /// y (ft), increasing.
    pub y: Vec<f64>,
    /// r_L(y) − r_L(0), r_R(y) − r_R(0) (ft).
    pub radius: [Vec<f64>; 2],
    /// δ_L(y) − δ_L(0), δ_R(y) − δ_R(0) (rad), each wheel's angle positive where
    /// its radius grows towards its flange.
    pub angle: [Vec<f64>; 2],
    /// Where the table came from (profiles and setup, or a file).
    pub source: String,
}

impl ContactTable {
    /// (radius change, angle change) of wheel `side` (0 left, 1 right) at y,
    /// held at the last row beyond the table.
    pub fn at(&self, side: usize, y: f64) -> (f64, f64) {
        let n = self.y.len();
        let k = match self.y.partition_point(|v| *v <= y) {
            0 => 0,
            k if k >= n => n - 2,
            k => k - 1,
        };
        let t = ((y - self.y[k]) / (self.y[k + 1] - self.y[k])).clamp(0.0, 1.0);
        let lerp = |v: &[f64]| v[k] + t * (v[k + 1] - v[k]);
        (lerp(&self.radius[side]), lerp(&self.angle[side]))
    }
}

impl Elements {
    /// The elements `info` describes, from the response kernel's entries
    /// (letter, power of V, index, value: `modelgen::inputs::Layout`'s), for a
    /// model of `n` coordinates and `m` inputs.
    /// An element whose law cannot act (a friction's amplitude or frequency
    /// zero, a negative gap) is an error naming it.
    pub fn new(
        info: &NonlinearInfo,
        n: usize,
        m: usize,
        entries: impl Iterator<Item = (char, i32, usize, f64)>,
    ) -> Result<Elements, Error> {
        let mut out = Elements {
            n,
            info: info.clone(),
            g: [Vec::new(), Vec::new()],
            t: Vec::new(),
            values: vec![0.0; info.values],
            regularisation: FRICTION_REGULARISATION,
            geometry: None,
        };
        for (letter, p, idx, val) in entries {
            match letter {
                'S' | 'U' => {
                    let (c, j) = (idx / (n + m), idx % (n + m));
                    // The track's inputs are not simulated: u = 0.
                    if j < n {
                        out.g[usize::from(letter == 'U')].push((c, j, p, val));
                    }
                }
                'T' => {
                    let f = info.forces.max(1);
                    out.t.push((idx / f, idx % f, p, val));
                }
                'W' if p == 0 => out.values[idx] += val,
                'W' => {
                    return Err(Error::new(format!(
                        "a nonlinear element's law value {idx} depends on the speed (V^{p}), which the laws do not take"
                    )));
                }
                _ => {}
            }
        }
        for e in &info.elements {
            let v = &out.values[e.value..];
            match e.law {
                Law::Clearance if v[1].is_nan() || v[1] < 0.0 => {
                    return Err(Error::new(format!(
                        "nonlinear element `{}`: clearance {} {}, expected ≥ 0",
                        e.name, v[1], e.unit
                    )));
                }
                Law::Friction { .. } if !(v[1] > 0.0 && v[2] > 0.0) => {
                    return Err(Error::new(format!(
                        "nonlinear element `{}`: friction equivalent at amplitude {} {} and frequency {} Hz, expected both positive",
                        e.name, v[1], e.unit, v[2]
                    )));
                }
                Law::Contact if !(v[4] > 0.0 && v[5] > 0.0 && v[9] != 0.0 && v[10] != 0.0) => {
                    return Err(Error::new(format!(
                        "nonlinear element `{}`: saturation at μ = {} under a load of {} lb, expected both positive",
                        e.name, v[4], v[5]
                    )));
                }
                _ => {}
            }
        }
        Ok(out)
    }

    pub fn info(&self) -> &NonlinearInfo {
        &self.info
    }

    /// The lateral channel y of the first saturating contact (in the
    /// elements' order: the model's first wheel), the wheelset centre's
    /// lateral displacement relative to the rails that its flange and contact
    /// geometry see, as coefficients over the coordinates: (the element's
    /// name, the coefficients). None when there is no saturating contact, or
    /// when the channel has a rate or speed term (a displacement has none).
    pub fn contact_lateral(&self) -> Option<(String, Vec<f64>)> {
        let e = self
            .info
            .elements
            .iter()
            .find(|e| matches!(e.law, Law::Contact))?;
        let c = e.channel + 3;
        if self.g[1].iter().any(|x| x.0 == c) {
            return None;
        }
        let mut out = vec![0.0; self.n];
        for &(ci, j, p, val) in &self.g[0] {
            if ci == c {
                if p != 0 {
                    return None;
                }
                out[j] += val;
            }
        }
        Some((e.name.clone(), out))
    }

    /// The channels at speed `v` (ft/s) for coordinates `q` and rates `qdot`.
    pub fn channels(&self, v: f64, q: &[f64], qdot: &[f64]) -> Vec<f64> {
        let mut c = vec![0.0; self.info.channels];
        for (g, x) in self.g.iter().zip([q, qdot]) {
            for &(ci, j, p, val) in g {
                c[ci] += val * crate::speed::power(v, p) * x[j];
            }
        }
        c
    }

    /// The friction force level at the centred position and its equivalent
    /// viscous damping 4F/(πωA) (Den Hartog [27]), of element `e`.
    fn friction_level(e: &modelgen::nonlinear::ElementInfo, v: &[f64]) -> (f64, f64) {
        let Law::Friction { damping, normal } = e.law else {
            return (0.0, 0.0);
        };
        let omega_a = 2.0 * PI * v[2] * v[1];
        let f0 = if damping {
            PI / 4.0 * omega_a * v[0]
        } else if normal {
            v[0] * v[3].abs()
        } else {
            v[0]
        };
        (f0, 4.0 * f0 / (PI * omega_a))
    }

    /// Each element's linear stand-in, the parts (matrix, power of V) to add
    /// to the generated M, C, K (dense row-major n × n): a clearance spring with
    /// no gap its spring, a friction element its equivalent viscous damping;
    /// nothing else (a gap's linearisation about the centre is no force; a
    /// saturating contact's linear part is in the matrices already).
    pub fn linear_equivalents(&self) -> BTreeMap<(char, i32), Vec<f64>> {
        let n = self.n;
        let mut out: BTreeMap<(char, i32), Vec<f64>> = BTreeMap::new();
        for e in &self.info.elements {
            let v = &self.values[e.value..];
            let (matrix, scale, g) = match e.law {
                Law::Clearance if v[1] == 0.0 => ('K', v[0], &self.g[0]),
                Law::Friction { .. } => ('C', Self::friction_level(e, v).1, &self.g[1]),
                _ => continue,
            };
            for &(i, f, pt, tv) in self.t.iter().filter(|x| x.1 == e.force) {
                let _ = f;
                for &(_, j, pg, gv) in g.iter().filter(|x| x.0 == e.channel) {
                    out.entry((matrix, pt + pg))
                        .or_insert_with(|| vec![0.0; n * n])[i * n + j] += scale * tv * gv;
                }
            }
        }
        out
    }

    /// Each force (in force order) at speed `v`: the law's force less its
    /// linear stand-in's (which M, C, K carry).
    pub fn forces(&self, v: f64, q: &[f64], qdot: &[f64]) -> Vec<f64> {
        let c = self.channels(v, q, qdot);
        let mut f = vec![0.0; self.info.forces];
        for e in &self.info.elements {
            self.element_force(e, &c, &mut f);
        }
        f
    }

    /// Element `e`'s forces (its `widths(e).1` entries from `e.force`) from
    /// the channels `c`, written into `f`.
    fn element_force(&self, e: &modelgen::nonlinear::ElementInfo, c: &[f64], f: &mut [f64]) {
        let p = &self.values[e.value..];
        let ch = &c[e.channel..];
        match e.law {
            Law::Clearance => {
                let (k, gap, d) = (p[0], p[1], ch[0]);
                f[e.force] = if gap == 0.0 {
                    0.0
                } else if d > gap {
                    k * (d - gap)
                } else if d < -gap {
                    k * (d + gap)
                } else {
                    0.0
                };
            }
            Law::Friction { normal, .. } => {
                let (f0, c_eq) = Self::friction_level(e, p);
                let level = if normal {
                    p[0] * (p[3] + p[4] * ch[1]).abs()
                } else {
                    f0
                };
                let omega_a = 2.0 * PI * p[2] * p[1];
                let rate = ch[0];
                f[e.force] = level * (rate / (self.regularisation * omega_a)).tanh() - c_eq * rate;
            }
            Law::Contact => {
                let [f11, f12, f22, f33, mu, load] = [p[0], p[1], p[2], p[3], p[4], p[5]];
                let (sigma, lambda1, delta1, a, r0) = (p[6], p[7], p[8], p[9], p[10]);
                let kalker = |lat: f64, long: f64, spin: f64| {
                    [-f11 * lat - f12 * spin, -f33 * long, f12 * lat - f22 * spin]
                };
                // The linear creepages' forces, which M, C, K carry.
                let linear = kalker(ch[0], ch[1], ch[2]);
                // The profiles' geometry in place of the linear λ1, Δ1:
                // ξ_long's −σ Δr_σ(y)/r0 for −λ1 y/r0, ξ_spin's
                // −σ Δδ_σ(y)/r0 for −Δ1 y/(a r0), and the normal load's
                // lateral component −(W/2) σ Δδ_σ(y) for −(W/2) Δ1 y/a
                // (the report's small-angle form, A.51-A.58, with the
                // tables' angle).
                let (mut long, mut spin, mut gravity) = (ch[1], ch[2], 0.0);
                if let Some(t) = &self.geometry {
                    let y = ch[3];
                    let side = usize::from(sigma < 0.0);
                    let (dr, dd) = t.at(side, y);
                    long += (lambda1 * y - sigma * dr) / r0;
                    spin += (delta1 * y / a - sigma * dd) / r0;
                    gravity = -load * (sigma * dd - delta1 * y / a);
                }
                let [f_lat, f_long, m_spin] = kalker(ch[0], long, spin);
                let eps = shen_hedrick_elkins(f_lat.hypot(f_long), mu * load);
                for (k, (nl, lin)) in [f_lat, f_long, m_spin].into_iter().zip(linear).enumerate() {
                    f[e.force + k] = eps * nl - lin;
                }
                f[e.force] += gravity;
            }
        }
    }

    /// How many channels and forces element `e` has (the layouts of
    /// `modelgen::nonlinear`: a clearance one and one, a friction element one
    /// or, with a normal element, two and one, a contact four and three).
    fn widths(e: &modelgen::nonlinear::ElementInfo) -> (usize, usize) {
        match e.law {
            Law::Clearance => (1, 1),
            Law::Friction { normal, .. } => (1 + usize::from(normal), 1),
            Law::Contact => (4, 3),
        }
    }

    /// [`Forces::add_jacobian`] by the chain T(V) (∂F/∂c) G(V): the maps
    /// exact, each law's ∂F/∂c by forward differences in its own channels
    /// (step `rel`·(|c| + `floor`)), so a law is evaluated once per channel
    /// it has rather than the whole field once per coordinate.
    fn chain_jacobian(
        &self,
        v: f64,
        y: (&[f64], &[f64]),
        step: (f64, f64),
        out: (&mut [f64], &mut [f64]),
    ) {
        let (q, qdot) = y;
        let (dq, dqd) = out;
        let (rel, floor) = step;
        let (n, nc) = (self.n, self.info.channels);
        let c0 = self.channels(v, q, qdot);
        let mut f0 = vec![0.0; self.info.forces];
        for e in &self.info.elements {
            self.element_force(e, &c0, &mut f0);
        }
        // ∂F/∂c by force: (channel, value).
        let mut d: Vec<Vec<(usize, f64)>> = vec![Vec::new(); self.info.forces];
        let (mut c, mut f) = (c0.clone(), f0.clone());
        for e in &self.info.elements {
            let (wc, wf) = Self::widths(e);
            for k in e.channel..e.channel + wc {
                let h = rel * (c0[k].abs() + floor);
                c[k] = c0[k] + h;
                self.element_force(e, &c, &mut f);
                c[k] = c0[k];
                for r in e.force..e.force + wf {
                    let x = (f[r] - f0[r]) / h;
                    if x != 0.0 {
                        d[r].push((k, x));
                    }
                }
            }
            f[e.force..e.force + wf].copy_from_slice(&f0[e.force..e.force + wf]);
        }
        // T ∂F/∂c: n × channels.
        let mut td = vec![0.0; n * nc];
        for &(i, r, p, val) in &self.t {
            let s = val * crate::speed::power(v, p);
            for &(k, x) in &d[r] {
                td[i * nc + k] += s * x;
            }
        }
        for (g, out) in self.g.iter().zip([dq, dqd]) {
            for &(ci, j, p, val) in g {
                let s = val * crate::speed::power(v, p);
                for i in 0..n {
                    out[i * n + j] += td[i * nc + ci] * s;
                }
            }
        }
    }
}

impl Elements {
    /// The first harmonic of the generalised force [`Forces::add`] adds over
    /// one cycle of the motion q(θ) = Re(x e^{iθ}), q̇(θ) = Re(iωx e^{iθ}) at
    /// speed `speed`: (1/π) ∫₀^{2π} f(θ) e^{−iθ} dθ by the trapezoidal rule on
    /// `points` points (spectrally accurate for smooth laws, and of the
    /// regularised ones' accuracy for the rest), so that a linear force
    /// f = K q + C q̇ gives (K + iωC) x. This is the describing function of
    /// every law at once, on the channels' actual motions (Gelb and Vander
    /// Velde, "Multiple-input describing functions and nonlinear system
    /// design", 1968; the quasi-linear method of Cooperrider [28]): for one
    /// channel moving sinusoidally it is the closed form ([`clearance_gain`],
    /// [`friction_gain`]) less the element's linear stand-in, and for the
    /// saturating creep it is the quadrature of Shen–Hedrick–Elkins' ratio
    /// over the cycle of the resultant creep force.
    pub fn first_harmonic(
        &self,
        speed: f64,
        x: &[(f64, f64)],
        omega: f64,
        points: usize,
    ) -> Vec<(f64, f64)> {
        let n = self.n;
        let mut out = vec![(0.0, 0.0); n];
        let (mut q, mut qd, mut f) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in 0..points {
            let th = 2.0 * PI * k as f64 / points as f64;
            let (c, s) = (th.cos(), th.sin());
            for j in 0..n {
                let (re, im) = x[j];
                q[j] = re * c - im * s;
                qd[j] = -omega * (re * s + im * c);
            }
            f.iter_mut().for_each(|v| *v = 0.0);
            self.add(speed, &q, &qd, &mut f);
            for j in 0..n {
                out[j].0 += f[j] * c;
                out[j].1 -= f[j] * s;
            }
        }
        let w = 2.0 / points as f64;
        out.iter().map(|&(a, b)| (a * w, b * w)).collect()
    }
}

impl Elements {
    /// The derivatives of [`Elements::first_harmonic`] N(x) in the real and
    /// imaginary parts of the motion's amplitudes x (each n × n row-major,
    /// complex as (re, im) pairs: ∂N/∂Re x_j and ∂N/∂Im x_j in column j), by
    /// the same quadrature of the laws' Jacobians ([`Forces::add_jacobian`]
    /// with steps `step`) along the cycle: with q = Re x cos θ − Im x sin θ
    /// and q̇ = −ω(Re x sin θ + Im x cos θ),
    /// ∂N/∂Re x = (1/π)∫(J_q cos θ − ω J_q̇ sin θ) e^{−iθ} dθ and
    /// ∂N/∂Im x = (1/π)∫(−J_q sin θ − ω J_q̇ cos θ) e^{−iθ} dθ.
    #[allow(clippy::type_complexity)]
    pub fn first_harmonic_jacobian(
        &self,
        speed: f64,
        x: &[(f64, f64)],
        omega: f64,
        points: usize,
        step: (f64, f64),
    ) -> (Vec<(f64, f64)>, Vec<(f64, f64)>) {
        let n = self.n;
        let nn = n * n;
        let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
        let (mut jq, mut jqd) = (vec![0.0; nn], vec![0.0; nn]);
        // Σ J_q c², J_q c s, J_q s², and the same of J_q̇.
        let mut acc = vec![[0.0; 6]; nn];
        for k in 0..points {
            let th = 2.0 * PI * k as f64 / points as f64;
            let (c, s) = (th.cos(), th.sin());
            for j in 0..n {
                let (re, im) = x[j];
                q[j] = re * c - im * s;
                qd[j] = -omega * (re * s + im * c);
            }
            jq.fill(0.0);
            jqd.fill(0.0);
            self.add_jacobian(speed, (&q, &qd), step, (&mut jq, &mut jqd));
            let (cc, cs, ss) = (c * c, c * s, s * s);
            for (a, (p, d)) in acc.iter_mut().zip(jq.iter().zip(&jqd)) {
                a[0] += p * cc;
                a[1] += p * cs;
                a[2] += p * ss;
                a[3] += d * cc;
                a[4] += d * cs;
                a[5] += d * ss;
            }
        }
        let w = 2.0 / points as f64;
        let by_re = acc
            .iter()
            .map(|a| (w * (a[0] - omega * a[4]), -w * (a[1] - omega * a[5])))
            .collect();
        let by_im = acc
            .iter()
            .map(|a| (w * (-a[1] - omega * a[3]), w * (a[2] + omega * a[4])))
            .collect();
        (by_re, by_im)
    }
}

/// The describing function of a clearance (deadband) spring of stiffness `k`
/// and gap `gap` for a sinusoidal deflection of amplitude `a`:
/// k (1 − (2/π)(asin(g/a) + (g/a)√(1 − (g/a)²))) beyond the gap, 0 within.
pub fn clearance_gain(k: f64, gap: f64, a: f64) -> f64 {
    if a <= gap {
        return 0.0;
    }
    let r = gap / a;
    k * (1.0 - 2.0 / PI * (r.asin() + r * (1.0 - r * r).sqrt()))
}

/// The describing function of Coulomb friction of force `force` for a
/// sinusoidal rate of amplitude `rate`: the equivalent viscous damping
/// 4F/(π R) (Den Hartog [27]).
pub fn friction_gain(force: f64, rate: f64) -> f64 {
    4.0 * force / (PI * rate)
}

/// The ratio of the saturated to the linear creep force, by Shen, Hedrick and
/// Elkins' modification of Vermeulen and Johnson's law (Z. Y. Shen, J. K.
/// Hedrick, J. A. Elkins, "A comparison of alternative creep force models for
/// rail vehicle dynamic analysis", Proc. 8th IAVSD Symposium, Cambridge MA,
/// 1983, pp. 591-605): with β = |F_linear|/(μN), the resultant is
/// μN (β − β²/3 + β³/27) for β ≤ 3 and μN beyond; each creep force (and the
/// spin moment, by the same ratio) is scaled alike. 1 at β → 0, so the law's
/// slope at zero creepage is Kalker's.
pub fn shen_hedrick_elkins(linear: f64, limit: f64) -> f64 {
    let beta = linear / limit;
    if beta <= 1e-12 {
        1.0
    } else if beta <= 3.0 {
        1.0 - beta / 3.0 + beta * beta / 27.0
    } else {
        1.0 / beta
    }
}

impl Forces for Elements {
    fn add(&self, speed: f64, q: &[f64], qdot: &[f64], out: &mut [f64]) {
        let f = self.forces(speed, q, qdot);
        for &(i, k, p, val) in &self.t {
            out[i] += val * crate::speed::power(speed, p) * f[k];
        }
    }
    fn is_empty(&self) -> bool {
        self.info.elements.is_empty()
    }
    fn add_jacobian(
        &self,
        speed: f64,
        y: (&[f64], &[f64]),
        step: (f64, f64),
        out: (&mut [f64], &mut [f64]),
    ) {
        self.chain_jacobian(speed, y, step, out)
    }
}
