//! The first-order system the integrator steps: y = (q, q̇),
//!
//! ```text
//! ẏ = (q̇, −M(V)⁻¹ (C(V) q̇ + K(V) q + f(V, q, q̇))),   V = V(t)
//! ```
//!
//! from the model's matrices split by powers of V ([`Split`]). When M does
//! not depend on V (every built-in model) it is factored once, and
//! −M⁻¹[K_p | C_p] is kept for each power p of V, so that one evaluation is
//! Σ_p V^p (−M⁻¹[K_p | C_p]) y: at a constant speed the powers are summed
//! once and an evaluation is one n × 2n product. When M depends on V, M(V),
//! C(V), K(V) are assembled and M(V) factored at every evaluation.
//!
//! The same system as a function of the speed ([`System::field`],
//! [`System::derivative_at`]) is the vector field the limit cycles continue
//! in V (`crate::cycles::vehicle`).

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};

use crate::Error;
use crate::matrices::Split;
use crate::nonlinear::Forces;

use super::Speed;

/// The right-hand side ẏ = g(t, y).
pub struct System<'a> {
    n: usize,
    speed: Speed,
    forces: Box<dyn Forces + 'a>,
    kind: Kind,
}

enum Kind {
    /// M constant: (power of V, −M⁻¹[K_p | C_p] row-major n × 2n), and M⁻¹
    /// (row-major n × n) for the nonlinear forces.
    Constant {
        parts: Vec<(i32, Vec<f64>)>,
        m_inv: Vec<f64>,
    },
    /// M depends on V: everything at every evaluation.
    Varying(Split),
}

/// `a` (n × n, row-major) as a matrix.
fn dense(n: usize, a: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(n, n, a)
}

impl<'a> System<'a> {
    /// The system of `split`'s matrices and `forces`, driven at `speed`.
    /// M must be invertible (at every speed of the run when it depends on V).
    pub fn new(split: &Split, forces: impl Forces + 'a, speed: Speed) -> Result<System<'a>, Error> {
        Self::build(split, Box::new(forces), speed, true)
    }

    /// The system at any speed, evaluated by [`System::derivative_at`]: the
    /// powers of V kept apart (its [`System::speed`] is a placeholder).
    pub fn field(split: &Split, forces: impl Forces + 'a) -> Result<System<'a>, Error> {
        Self::build(split, Box::new(forces), Speed::Constant(1.0), false)
    }

    fn build(
        split: &Split,
        forces: Box<dyn Forces + 'a>,
        speed: Speed,
        sum_constant_speed: bool,
    ) -> Result<System<'a>, Error> {
        let n = split.n();
        let parts = split.parts();
        let m_powers: Vec<i32> = parts
            .keys()
            .filter(|(m, _)| *m == 'M')
            .map(|&(_, p)| p)
            .collect();
        if m_powers.iter().any(|&p| p != 0) {
            // Checked at both ends of the run: a singular M there is an error now.
            for v in speed.ends() {
                let m = dense(n, &split.eval('M', v, 0));
                if m.lu().try_inverse().is_none() {
                    return Err(singular_mass(v));
                }
            }
            return Ok(System {
                n,
                speed,
                forces,
                kind: Kind::Varying(split.clone()),
            });
        }
        let zero = vec![0.0; n * n];
        let m = parts.get(&('M', 0)).unwrap_or(&zero);
        let lu = dense(n, m).lu();
        let m_inv = lu
            .try_inverse()
            .ok_or_else(|| singular_mass(speed.at(0.0)))?;
        // [K_p | C_p] for every power p of V, as n × 2n.
        let mut kc: BTreeMap<i32, DMatrix<f64>> = BTreeMap::new();
        for (&(name, p), x) in &parts {
            let col = match name {
                'K' => 0,
                'C' => n,
                _ => continue,
            };
            let block = kc.entry(p).or_insert_with(|| DMatrix::zeros(n, 2 * n));
            block.view_mut((0, col), (n, n)).copy_from(&dense(n, x));
        }
        let mut parts: Vec<(i32, Vec<f64>)> = kc
            .into_iter()
            .map(|(p, b)| (p, row_major(&(-(&m_inv * b)))))
            .collect();
        if let (Speed::Constant(v), true) = (speed, sum_constant_speed) {
            // One product per evaluation: the powers summed at this speed.
            let mut sum = vec![0.0; 2 * n * n];
            for (p, x) in &parts {
                let f = crate::speed::power(v, *p);
                sum.iter_mut().zip(x).for_each(|(s, x)| *s += f * x);
            }
            parts = vec![(0, sum)];
        }
        Ok(System {
            n,
            speed,
            forces,
            kind: Kind::Constant {
                parts,
                m_inv: row_major(&m_inv),
            },
        })
    }

    /// The speed during the run.
    pub fn speed(&self) -> Speed {
        self.speed
    }

    /// Whether f is identically zero (no nonlinear element).
    pub fn is_linear(&self) -> bool {
        self.forces.is_empty()
    }

    /// The Jacobian of the linear part, ∂ẏ/∂y = [[0, I], −M⁻¹[K | C]] at time
    /// `t`, into `j` (2n × 2n, row-major).
    pub fn linear_jacobian(&self, t: f64, j: &mut [f64]) {
        let n = self.n;
        let n2 = 2 * n;
        j.fill(0.0);
        for i in 0..n {
            j[i * n2 + n + i] = 1.0;
        }
        let v = self.speed.at(t);
        match &self.kind {
            Kind::Constant { parts, .. } => {
                for (p, a) in parts {
                    let f = crate::speed::power(v, *p);
                    for (r, row) in a.chunks_exact(n2).enumerate() {
                        let out = &mut j[(n + r) * n2..(n + r + 1) * n2];
                        out.iter_mut().zip(row).for_each(|(o, x)| *o += f * x);
                    }
                }
            }
            Kind::Varying(split) => {
                let mats = split.at(v);
                let m = dense(n, &mats.m).lu();
                let mut kc = DMatrix::zeros(n, n2);
                kc.view_mut((0, 0), (n, n)).copy_from(&dense(n, &mats.k));
                kc.view_mut((0, n), (n, n)).copy_from(&dense(n, &mats.c));
                let x = m
                    .solve(&kc)
                    .unwrap_or_else(|| DMatrix::from_element(n, n2, f64::NAN));
                for r in 0..n {
                    for c in 0..n2 {
                        j[(n + r) * n2 + c] = -x[(r, c)];
                    }
                }
            }
        }
    }

    /// The number of coordinates (the state has 2n entries).
    pub fn n(&self) -> usize {
        self.n
    }

    /// ẏ at time `t` for state `y` (2n entries), into `dy`.
    pub fn derivative(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        self.derivative_at(self.speed.at(t), y, dy)
    }

    /// ẏ at speed `v` (ft/s) for state `y`, into `dy`: for a system built by
    /// [`System::new`] at a constant speed, only that speed.
    pub fn derivative_at(&self, v: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let (q, qdot) = y.split_at(n);
        dy[..n].copy_from_slice(qdot);
        let acc = &mut dy[n..];
        acc.fill(0.0);
        match &self.kind {
            Kind::Constant { parts, m_inv } => {
                for (p, a) in parts {
                    let f = crate::speed::power(v, *p);
                    for (i, row) in a.chunks_exact(2 * n).enumerate() {
                        acc[i] += f * dot(row, y);
                    }
                }
                if !self.forces.is_empty() {
                    let mut force = vec![0.0; n];
                    self.forces.add(v, q, qdot, &mut force);
                    for (i, row) in m_inv.chunks_exact(n).enumerate() {
                        acc[i] -= dot(row, &force);
                    }
                }
            }
            Kind::Varying(split) => {
                let mats = split.at(v);
                let mut rhs = vec![0.0; n];
                self.forces.add(v, q, qdot, &mut rhs);
                for (i, r) in rhs.iter_mut().enumerate() {
                    *r += dot(&mats.k[i * n..(i + 1) * n], q)
                        + dot(&mats.c[i * n..(i + 1) * n], qdot);
                }
                // Checked invertible at the ends of the run; a singular M between them
                // gives non-finite accelerations, which the step control refuses.
                let x = dense(n, &mats.m)
                    .lu()
                    .solve(&DVector::from_vec(rhs))
                    .unwrap_or_else(|| DVector::from_element(n, f64::NAN));
                for (a, x) in acc.iter_mut().zip(x.iter()) {
                    *a = -x;
                }
            }
        }
    }
}

fn singular_mass(v: f64) -> Error {
    Error::new(format!(
        "the mass matrix is singular at {:.2} mph: every coordinate needs inertia to be simulated",
        crate::speed::fps_to_mph(v)
    ))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn row_major(a: &DMatrix<f64>) -> Vec<f64> {
    a.transpose().as_slice().to_vec()
}
