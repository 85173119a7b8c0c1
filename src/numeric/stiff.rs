//! The constrained limit of a very stiff stiffness, and the correction back to
//! its finite value. This module knows no model: only matrices.
//!
//! When a stiffness P is many orders of magnitude above the rest of K, the matrix
//! elements it shares with soft terms lose those terms to rounding (4 k_FLEX + 2 k_ψCP
//! is 4 k_FLEX once k_FLEX/k_ψCP exceeds 1/ε), and no solver working from the
//! assembled K can recover them. The stiff part K_P = P·G (G, the pattern of the
//! stiff elements, from evaluations at P = 0 and 1) is kept apart from the soft
//! K₀ instead. With orthonormal bases T = [N V̄] (N spanning the null space of G, V̄
//! its complement) and L = [W Ū] (the same for Gᵀ),
//!
//! ```text
//! Lᵀ Q(s) T = [ WᵀQ₀N   WᵀQ₀V̄      ]     Q₀(s) = s²M + sC + K₀
//!             [ ŪᵀQ₀N   ŪᵀQ₀V̄ + P Ĝ ]     Ĝ = ŪᵀGV̄ (r × r, nonsingular)
//! ```
//!
//! so det Q(s) = det(ŪᵀQ₀V̄ + PĜ)·det S(s) with the Schur complement
//! S(s) = WᵀQ₀N − WᵀQ₀V̄ (ŪᵀQ₀V̄ + PĜ)⁻¹ ŪᵀQ₀N, exact at any P. Its roots are the
//! 2(n − r) slow eigenvalues; the other 2r are the stiff element's own modes, of
//! modulus about √P. As P → ∞, S(s) → WᵀQ₀N: the quadratic problem restricted to the
//! constraint Gx = 0, the rigid element's limit (the models railstab derives with
//! that element rigid: rigid axles, a rigid car body). Each slow eigenvalue of the
//! limit, corrected by one Newton step on det S (`correction`, of order 1/P), is the
//! finite-P eigenvalue to second order; the step's size is added to its error bound.
//! Every matrix involved is soft, so rounding no longer depends on P.

use faer::linalg::solvers::Solve;
use faer::{Mat, c64};

/// A stiff element stands for its constrained limit (plus the correction) for a
/// mode only while ρ (see [`Constraint::correction`]) is below this.
pub const STIFF_RHO: f64 = 1e-3;

/// Singular values of the stiff pattern below this fraction of the largest are zero:
/// the pattern's entries are the stiff parameter's coefficients (±1, 4, a², …).
pub const RANK_TOL: f64 = 1e-10;

/// The constraint G x = 0 of a set of stiff elements, with the bases of its
/// null spaces and their complements (all n × ·, orthonormal columns).
#[derive(Clone, Debug)]
pub struct Constraint {
    pub n: usize,
    /// Rank of the stiff pattern: the number of constrained directions.
    pub r: usize,
    nb: Mat<f64>,
    vbar: Mat<f64>,
    wb: Mat<f64>,
    ubar: Mat<f64>,
}

impl Constraint {
    /// From the pattern of the stiff elements (n × n, row-major). None if the
    /// pattern is zero or of full rank (nothing would be left to move).
    pub fn new(n: usize, pattern: &[f64]) -> Option<Constraint> {
        let g = Mat::<f64>::from_fn(n, n, |i, j| pattern[i * n + j]);
        let svd = g.svd().ok()?;
        let sv = svd.S();
        let big = (0..n).map(|i| sv[i]).fold(0.0, f64::max);
        let r = (0..n).filter(|&i| sv[i] > RANK_TOL * big).count();
        if big == 0.0 || r == 0 || r >= n {
            return None;
        }
        // Singular values are in decreasing order: the first r columns span the
        // range, the others the null space.
        let (u, v) = (svd.U(), svd.V());
        let cols = |m: faer::MatRef<'_, f64>, from: usize, to: usize| {
            Mat::<f64>::from_fn(n, to - from, |i, j| m[(i, from + j)])
        };
        Some(Constraint {
            n,
            r,
            nb: cols(v, r, n),
            vbar: cols(v, 0, r),
            wb: cols(u, r, n),
            ubar: cols(u, 0, r),
        })
    }

    /// ‖(ŪᵀK_PV̄)⁻¹ ŪᵀK₀V̄‖_F: how soft the constrained directions are beside the
    /// stiff part statically (ρ of [`Constraint::correction`] at s = 0). An
    /// element whose ρ₀ is not below [`STIFF_RHO`] is not stiff.
    pub fn static_softness(&self, k_soft: &[f64], stiff: &[f64]) -> f64 {
        let n = self.n;
        let k0 = Mat::<f64>::from_fn(n, n, |i, j| k_soft[i * n + j]);
        let kp = Mat::<f64>::from_fn(n, n, |i, j| stiff[i * n + j]);
        let gp = self.ubar.transpose() * (&kp * &self.vbar);
        let a22 = self.ubar.transpose() * (&k0 * &self.vbar);
        let rho = gp.partial_piv_lu().solve(&a22).norm_l2();
        if rho.is_finite() { rho } else { f64::INFINITY }
    }

    /// ρ of [`Constraint::correction`] at one s: ‖(ŪᵀK_PV̄)⁻¹ ŪᵀQ₀(s)V̄‖_F.
    pub fn softness(&self, q0: &Mat<c64>, stiff: &[f64]) -> f64 {
        let n = self.n;
        let cx = |m: &Mat<f64>| {
            Mat::<c64>::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0))
        };
        let (vbar, ubar) = (cx(&self.vbar), cx(&self.ubar));
        let kp = Mat::<c64>::from_fn(n, n, |i, j| c64::new(stiff[i * n + j], 0.0));
        let gp = ubar.adjoint() * (&kp * &vbar);
        let a22 = ubar.adjoint() * (q0 * &vbar);
        let rho = gp.partial_piv_lu().solve(&a22).norm_l2();
        if rho.is_finite() { rho } else { f64::INFINITY }
    }

    /// Size of the constrained problem.
    pub fn reduced(&self) -> usize {
        self.n - self.r
    }

    /// Wᵀ X N, row-major (n − r) × (n − r): a matrix of the constrained problem.
    pub fn project(&self, x: &[f64]) -> Vec<f64> {
        let n = self.n;
        let xm = Mat::<f64>::from_fn(n, n, |i, j| x[i * n + j]);
        let p = self.wb.transpose() * &xm * &self.nb;
        let k = self.reduced();
        let mut out = vec![0.0; k * k];
        for i in 0..k {
            for j in 0..k {
                out[i * k + j] = p[(i, j)];
            }
        }
        out
    }

    /// N q: a displacement of the constrained problem in the model's coordinates.
    pub fn expand(&self, q: &[(f64, f64)]) -> Vec<(f64, f64)> {
        expand_with(&self.nb, q)
    }

    /// Nᵀ x: a displacement in the model's coordinates restricted to the
    /// constraint's (exact for x = N q).
    pub fn restrict(&self, x: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let k = self.reduced();
        (0..k)
            .map(|j| {
                x.iter()
                    .enumerate()
                    .fold((0.0, 0.0), |acc, (i, &(re, im))| {
                        (acc.0 + self.nb[(i, j)] * re, acc.1 + self.nb[(i, j)] * im)
                    })
            })
            .collect()
    }

    /// W y: a left vector of the constrained problem in the model's rows.
    pub fn expand_left(&self, y: &[(f64, f64)]) -> Vec<(f64, f64)> {
        expand_with(&self.wb, y)
    }

    /// One Newton step on det S(s) from a slow eigenpair (s, q, p) of the limit
    /// (right q, left p in the constrained coordinates): δ = pᴴ E(s) q / pᴴ Q_N'(s) q
    /// with E(s) = WᵀQ₀V̄ (ŪᵀQ₀V̄ + ŪᵀK_PV̄)⁻¹ ŪᵀQ₀N and Q_N' = Wᵀ(2sM + C)N.
    /// `q0` is Q₀(s) (soft, n × n), `stiff` the stiff part K_P at its value.
    ///
    /// Also returns ρ = ‖(ŪᵀK_PV̄)⁻¹ ŪᵀQ₀(s)V̄‖_F, how soft the stiff directions are
    /// at this s: (ŪᵀQ₀V̄ + ŪᵀK_PV̄)⁻¹ = (ŪᵀK_PV̄)⁻¹(I + O(ρ)), so E is of order ρ
    /// and the step neglects terms of relative order ρ (and δ). The element is
    /// stiff for this mode only if ρ ≪ 1 ([`STIFF_RHO`]).
    pub fn correction(
        &self,
        q0: &Mat<c64>,
        dq0: &Mat<c64>,
        stiff: &[f64],
        q: &[(f64, f64)],
        p: &[(f64, f64)],
    ) -> Option<(c64, f64)> {
        let n = self.n;
        let cx = |m: &Mat<f64>| {
            Mat::<c64>::from_fn(m.nrows(), m.ncols(), |i, j| c64::new(m[(i, j)], 0.0))
        };
        let (nb, vbar, wb, ubar) = (cx(&self.nb), cx(&self.vbar), cx(&self.wb), cx(&self.ubar));
        let kp = Mat::<c64>::from_fn(n, n, |i, j| c64::new(stiff[i * n + j], 0.0));
        let qv = Mat::<c64>::from_fn(q.len(), 1, |i, _| c64::new(q[i].0, q[i].1));
        let pv = Mat::<c64>::from_fn(p.len(), 1, |i, _| c64::new(p[i].0, p[i].1));
        let x = &nb * &qv;
        let a21x = ubar.adjoint() * (q0 * &x);
        let h = ubar.adjoint() * &((q0 + &kp) * &vbar);
        let z = h.partial_piv_lu().solve(&a21x);
        let e = wb.adjoint() * (q0 * (&vbar * &z));
        let num: c64 = (0..pv.nrows()).map(|i| pv[(i, 0)].conj() * e[(i, 0)]).sum();
        let dn = wb.adjoint() * (dq0 * &x);
        let den: c64 = (0..pv.nrows())
            .map(|i| pv[(i, 0)].conj() * dn[(i, 0)])
            .sum();
        let d = num / den;
        let gp = ubar.adjoint() * (&kp * &vbar);
        let a22 = ubar.adjoint() * (q0 * &vbar);
        let rho = gp.partial_piv_lu().solve(&a22).norm_l2();
        (d.re.is_finite() && d.im.is_finite() && rho.is_finite()).then_some((d, rho))
    }
}

fn expand_with(b: &Mat<f64>, q: &[(f64, f64)]) -> Vec<(f64, f64)> {
    (0..b.nrows())
        .map(|i| {
            q.iter()
                .enumerate()
                .fold((0.0, 0.0), |acc, (j, &(re, im))| {
                    (acc.0 + b[(i, j)] * re, acc.1 + b[(i, j)] * im)
                })
        })
        .collect()
}
