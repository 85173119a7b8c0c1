//! Following the least-damped modes from speed to speed without full
//! eigenvalue solves, between anchors whose diagonalisation says how far no
//! other mode comes near the imaginary axis. This module knows no model: only
//! matrices.
//!
//! # The criterion: perturbation of the diagonalised state matrix
//!
//! At an *anchor* speed V₀ the state matrix A(V₀) = [[0, I], [−M⁻¹K, −M⁻¹C]] is
//! diagonalised once (QR, all eigenvalues and right eigenvectors: A X̂ ≈ X̂ Λ, the
//! columns of X̂ of unit norm). With the matrices split by powers of V (M constant,
//! C(V) = Σ V^p C_p, K(V) = Σ V^p K_p), the state matrix at any speed is exactly
//!
//! ```text
//! A(V) = A(V₀) + Σ_p (V^p − V₀^p) E_p,    E_p = [[0, 0], [−M⁻¹K_p, −M⁻¹C_p]],
//! X̂⁻¹ A(V) X̂ = Λ + G + F(V),   G = X̂⁻¹(A X̂ − X̂ Λ),   F(V) = Σ_p (V^p − V₀^p) X̂⁻¹ E_p X̂.
//! ```
//!
//! (the rows of X̂⁻¹ are the left eigenvectors, so Fᵢᵢ is the first-order change
//! yᵢᴴ ΔA xᵢ / yᵢᴴ xᵢ of λᵢ, exact in how the parts depend on V). An eigenvalue λᵢ
//! that is not tracked is taken to stay left of the axis on [V₀, V₁]
//! (`Anchor::stays_left`) when
//!
//! ```text
//! Re(λᵢ + Gᵢᵢ) + Σ_{j≠i}|Gᵢⱼ| + β‖X̂⁻¹ row i‖₁ Σⱼ‖X̂ col j‖₁      (where it is at V₀)
//!   + Σ_p max(0, (V₁^p − V₀^p) Re F_p,ᵢᵢ)                         (first order)
//!   + SAFETY · Σ_{j≠i} F̄ᵢⱼ F̄ⱼᵢ / |λᵢ − λⱼ|                        (second order)   < 0,
//! ```
//!
//! with F̄ᵢⱼ = Σ_p |V₁^p − V₀^p| |F_p,ᵢⱼ| and β = ε(2n + n cond M)‖A‖_F, the
//! rounding of assembling A that `eigen::eigenvalues_bounded` allows; where λⱼ is
//! near-repeated ([`NEAR_REPEATED`]) or the coupling is not small beside the gap
//! ([`GAP_FRACTION`]), the j-term is F̄ᵢⱼ, Gershgorin's first-order row term.
//!
//! **What is proved and what is not.** At V₀ itself the first line is Gershgorin's
//! disc of the computed decomposition (exact up to the rounding of forming G): an
//! untracked eigenvalue that passes is stable there, which is how an anchor's
//! unstable count is made without a second solve with verdicts. Away from V₀ the
//! criterion is the perturbation series to second order with the second-order
//! term counted [`SAFETY`] times: a heuristic (the remainder is not bounded).
//! Gershgorin's discs over the whole stretch would prove it, and were tried first:
//! on the 23-DOF car their radii (the full row sums of |F|, the coupling to the
//! stiff creep modes) reach the axis within 1 to 5 mph, no better than the Hopf
//! method's 5 mph scan. The unstable count followed to each anchor must equal the
//! anchor's own (another diagonalisation) and the count at the range's end a full
//! solve's; any disagreement sends the whole range to the Hopf method.
//!
//! The tracked eigenvalues are followed on the quadratic problem
//! (s²M + sC(V) + K(V))x = 0 by inverse iteration and a Newton step
//! (`verdict::refine`: an LU of the n × n complex Q(s) instead of a 2n × 2n QR),
//! each with its componentwise error bound behind its verdict; no two followed
//! values may meet (within their bounds), a real one may not turn complex nor a
//! pair real. Between two points followed, a tracked eigenvalue could cross the
//! axis and come back: the step is limited so that its first-order change
//! (ds/dV from the left and right vectors) moves Re s by at most
//! [`STEP_FRACTION`] of its distance from the axis, but not below the reference
//! method's scan step, so near the axis the tracked modes are sampled at least
//! as finely as the reference samples every mode (a heuristic, as the
//! reference's own scan is).

use faer::linalg::solvers::Solve;
use faer::{Mat, c64};

use crate::matrices::Split;
use crate::numeric::eigen;
use crate::numeric::verdict::{self, Quadratic, Verdict};

/// The most tracked groups (a complex pair or a real eigenvalue) tried by
/// [`Anchor::plan`].
pub const MAX_TRACKED: usize = 8;

/// A followed step may move a tracked eigenvalue's real part by this fraction
/// of its distance from the axis, to first order.
pub const STEP_FRACTION: f64 = 0.25;

/// … and the eigenvalue itself by this fraction of its modulus (so the
/// prediction stays in its basin).
pub const MOVE_FRACTION: f64 = 0.2;

/// A speed-dependent quadratic problem prepared for anchors: the split matrices
/// and the state matrix's lower block rows by powers of V.
pub struct Problem {
    n: usize,
    split: Split,
    /// (p, [−M⁻¹K_p, −M⁻¹C_p]) as n × 2n.
    lower: Vec<(i32, Mat<f64>)>,
    cond_m: f64,
}

impl Problem {
    /// None when M depends on the speed (the state matrix is then not linear in
    /// the parts) or cannot be factored.
    pub fn new(split: &Split) -> Option<Problem> {
        let n = split.n();
        let parts = split.parts();
        if parts.keys().any(|&(m, p)| m == 'M' && p != 0) {
            return None;
        }
        let zero = vec![0.0; n * n];
        let m = parts.get(&('M', 0))?;
        let mut powers: Vec<i32> = parts
            .keys()
            .filter(|(m, _)| *m != 'M')
            .map(|&(_, p)| p)
            .collect();
        powers.sort_unstable();
        powers.dedup();
        let mut lower = Vec::new();
        let mut cond_m: f64 = 1.0;
        for p in powers {
            let c = parts.get(&('C', p)).unwrap_or(&zero);
            let k = parts.get(&('K', p)).unwrap_or(&zero);
            let (a, cond) = eigen::state_with_condition(n, m, c, k).ok()?;
            cond_m = cond_m.max(cond);
            lower.push((p, Mat::from_fn(n, 2 * n, |i, j| a[(n + i, j)])));
        }
        Some(Problem {
            n,
            split: split.clone(),
            lower,
            cond_m,
        })
    }

    /// The state matrix at speed `v`.
    fn state(&self, v: f64) -> Mat<f64> {
        let n = self.n;
        let mut a = Mat::<f64>::zeros(2 * n, 2 * n);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
        }
        for (p, l) in &self.lower {
            let f = v.powi(*p);
            for j in 0..2 * n {
                for i in 0..n {
                    a[(n + i, j)] += f * l[(i, j)];
                }
            }
        }
        a
    }

    /// A tracked eigenpair refined at speed `v` from (s0, x0), within `radius`
    /// of s0 (see `verdict::refine`), with ds/dV = −yᴴ(s²M' + sC' + K')x / yᴴ(2sM + C)x.
    fn refine(&self, v: f64, s0: c64, x0: &[(f64, f64)], radius: f64) -> Option<Tracked> {
        let n = self.n;
        let mx = self.split.at(v);
        let q = Quadratic {
            n,
            m: &mx.m,
            c: &mx.c,
            k: &mx.k,
            rigid: None,
        };
        let f = verdict::refine(&q, s0, x0, radius)?;
        let (cd, kd) = (self.split.eval('C', v, 1), self.split.eval('K', v, 1));
        let s = f.s;
        let (mut num, mut den) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
        for i in 0..n {
            let (mut a, mut b) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
            for j in 0..n {
                let ij = i * n + j;
                a += (s * cd[ij] + c64::new(kd[ij], 0.0)) * f.x[j];
                b += (2.0 * s * mx.m[ij] + c64::new(mx.c[ij], 0.0)) * f.x[j];
            }
            num += f.y[i].conj() * a;
            den += f.y[i].conj() * b;
        }
        let ds = -num / den;
        if !(ds.re.is_finite() && ds.im.is_finite()) {
            return None;
        }
        Some(Tracked {
            s,
            bound: f.bound,
            x: f.x.iter().map(|z| (z.re, z.im)).collect(),
            ds,
        })
    }
}

/// A tracked eigenvalue at one speed: the value, its error bound, the
/// eigenvector (displacements) and ds/dV.
#[derive(Clone, Debug)]
struct Tracked {
    s: c64,
    bound: f64,
    x: Vec<(f64, f64)>,
    ds: c64,
}

/// The diagonalised state matrix at an anchor speed and the perturbation data
/// of the module docs.
pub struct Anchor {
    pub v: f64,
    /// λᵢ, in faer's order (a complex pair adjacent).
    values: Vec<c64>,
    /// Index of each eigenvalue's conjugate (itself for a real one).
    conj: Vec<usize>,
    /// λᵢ + Gᵢᵢ.
    center: Vec<c64>,
    /// Σ_{j≠i}|Gᵢⱼ| and the assembly's rounding β‖row i of X̂⁻¹‖₁ Σⱼ‖column j of X̂‖₁.
    r0: Vec<f64>,
    /// (p, Re of the diagonal of F_p, |F_p| row-major 2n × 2n).
    f: Vec<(i32, Vec<f64>, Vec<f64>)>,
    /// |λᵢ − λⱼ| (row-major).
    gaps: Vec<f64>,
    /// The displacement part of each eigenvector.
    vectors: Vec<Vec<(f64, f64)>>,
}

/// What to follow from an anchor, and how far the criterion lets it go.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The criterion holds for every untracked eigenvalue on [anchor, end].
    pub end: f64,
    /// Which eigenvalues are tracked (closed under conjugation).
    pub tracked: Vec<bool>,
}

impl Anchor {
    /// None if the state matrix cannot be diagonalised (QR fails, or X̂ is
    /// singular to working precision).
    pub fn new(problem: &Problem, v: f64) -> Option<Anchor> {
        let n = problem.n;
        let dim = 2 * n;
        let a = problem.state(v);
        let (values, x) = eigen::diagonalise(&a).ok()?;
        let xinv = x
            .partial_piv_lu()
            .solve(Mat::<c64>::identity(dim, dim).as_ref());
        let finite = |z: c64| z.re.is_finite() && z.im.is_finite();
        if !(0..dim).all(|j| (0..dim).all(|i| finite(xinv[(i, j)]))) {
            return None;
        }
        let ac = Mat::<c64>::from_fn(dim, dim, |i, j| c64::new(a[(i, j)], 0.0));
        let mut res = &ac * &x;
        for j in 0..dim {
            for i in 0..dim {
                res[(i, j)] -= x[(i, j)] * values[j];
            }
        }
        let g = &xinv * &res;
        let a_norm = (0..dim)
            .flat_map(|j| (0..dim).map(move |i| (i, j)))
            .map(|(i, j)| a[(i, j)] * a[(i, j)])
            .sum::<f64>()
            .sqrt();
        let backward = f64::EPSILON * (dim as f64 + n as f64 * problem.cond_m) * a_norm;
        let x_sum: f64 = (0..dim)
            .flat_map(|j| (0..dim).map(move |i| (i, j)))
            .map(|(i, j)| modulus(x[(i, j)]))
            .sum();
        let row_abs = |m: &Mat<c64>, i: usize, skip: Option<usize>| {
            (0..m.ncols())
                .filter(|j| Some(*j) != skip)
                .map(|j| modulus(m[(i, j)]))
                .sum::<f64>()
        };
        let center: Vec<c64> = (0..dim).map(|i| values[i] + g[(i, i)]).collect();
        let r0: Vec<f64> = (0..dim)
            .map(|i| row_abs(&g, i, Some(i)) + backward * row_abs(&xinv, i, None) * x_sum)
            .collect();
        let xinv_low = Mat::<c64>::from_fn(dim, n, |i, j| xinv[(i, n + j)]);
        let f = problem
            .lower
            .iter()
            .filter(|(p, _)| *p != 0)
            .map(|(p, l)| {
                let lc = Mat::<c64>::from_fn(n, dim, |i, j| c64::new(l[(i, j)], 0.0));
                let fp = &xinv_low * &(&lc * &x);
                (
                    *p,
                    (0..dim).map(|i| fp[(i, i)].re).collect::<Vec<f64>>(),
                    (0..dim)
                        .flat_map(|i| (0..dim).map(move |j| (i, j)))
                        .map(|(i, j)| modulus(fp[(i, j)]))
                        .collect::<Vec<f64>>(),
                )
            })
            .collect::<Vec<_>>();
        let gaps = (0..dim)
            .flat_map(|i| (0..dim).map(move |j| (i, j)))
            .map(|(i, j)| modulus(values[i] - values[j]))
            .collect();
        let mut conj: Vec<usize> = (0..dim).collect();
        let mut j = 0;
        while j < dim {
            if values[j].im != 0.0 && j + 1 < dim {
                conj[j] = j + 1;
                conj[j + 1] = j;
                j += 2;
            } else {
                j += 1;
            }
        }
        let vectors = (0..dim)
            .map(|j| (0..n).map(|i| (x[(i, j)].re, x[(i, j)].im)).collect())
            .collect();
        let ok = r0.iter().all(|r| r.is_finite())
            && f.iter()
                .all(|(_, d, m)| d.iter().chain(m).all(|z| z.is_finite()));
        ok.then_some(Anchor {
            v,
            values,
            conj,
            center,
            r0,
            f,
            gaps,
            vectors,
        })
    }

    /// Whether untracked eigenvalue `i` stays left of the axis on [anchor, vb]
    /// by the criterion of the module docs.
    fn stays_left(&self, i: usize, vb: f64) -> bool {
        let dim = self.values.len();
        let c: Vec<f64> = self
            .f
            .iter()
            .map(|(p, _, _)| vb.powi(*p) - self.v.powi(*p))
            .collect();
        // First order: the most the real part can rise on the way (each
        // |V^p − V₀^p| grows monotonically from 0 to its value at vb).
        let first: f64 = self
            .f
            .iter()
            .zip(&c)
            .map(|((_, d, _), c)| (c * d[i]).max(0.0))
            .sum();
        let fbar = |a: usize, b: usize| -> f64 {
            self.f
                .iter()
                .zip(&c)
                .map(|((_, _, f), c)| c.abs() * f[a * dim + b])
                .sum()
        };
        let near = NEAR_REPEATED * self.values[i].norm();
        let mut second = 0.0;
        for j in (0..dim).filter(|&j| j != i) {
            let gap = self.gaps[i * dim + j];
            let (fij, fji) = (fbar(i, j), fbar(j, i));
            if gap <= near || fij.max(fji) > GAP_FRACTION * gap {
                // Near-repeated (identical trucks, wheelsets), or coupled beyond
                // what the series resolves: the coupling moves the eigenvalue
                // at first order (Gershgorin's row term).
                second += fij;
            } else {
                second += fij * fji / gap;
            }
        }
        self.center[i].re + self.r0[i] + first + SAFETY * second < 0.0
    }

    /// The largest vb in [anchor, hi] where `ok` holds (it holds on an initial
    /// interval, failing once it fails), to 10⁻⁴ of the range.
    fn reach(&self, hi: f64, ok: impl Fn(f64) -> bool) -> f64 {
        if !ok(self.v) {
            return self.v;
        }
        if ok(hi) {
            return hi;
        }
        let (mut a, mut b) = (self.v, hi);
        while b - a > 1e-4 * (hi - self.v) {
            let mid = 0.5 * (a + b);
            if ok(mid) {
                a = mid;
            } else {
                b = mid;
            }
        }
        a
    }

    /// The eigenvalues to track (those whose criterion fails first, in
    /// conjugate groups, up to [`MAX_TRACKED`] groups, or until the stretch
    /// reaches `hi`), and how far the others stay left.
    pub fn plan(&self, hi: f64) -> Plan {
        let dim = self.values.len();
        // A near-repeated eigenvalue is not followed alone (its refinement
        // cannot tell it from its twin): it ends the stretch where its
        // criterion fails.
        let repeated = |i: usize| {
            (0..dim).any(|j| {
                j != i
                    && j != self.conj[i]
                    && self.gaps[i * dim + j] <= NEAR_REPEATED * self.values[i].norm()
            })
        };
        let mut own: Vec<(f64, usize)> = (0..dim)
            .filter(|&i| self.values[i].im >= 0.0)
            .map(|i| (self.reach(hi, |vb| self.stays_left(i, vb)), i))
            .collect();
        own.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let limit = own
            .iter()
            .filter(|o| repeated(o.1))
            .map(|o| o.0)
            .fold(hi, f64::min);
        own.retain(|o| !repeated(o.1));
        let mut tracked = vec![false; dim];
        let mut end = own.first().map_or(hi, |o| o.0).min(limit);
        for (k, &(_, i)) in own.iter().enumerate().take(MAX_TRACKED) {
            if end >= limit {
                break;
            }
            tracked[i] = true;
            tracked[self.conj[i]] = true;
            end = own.get(k + 1).map_or(hi, |o| o.0).min(limit);
            if end >= hi {
                break;
            }
        }
        Plan { end, tracked }
    }
}

/// |z| without `hypot`'s care for overflow (the values here are far from it).
fn modulus(z: c64) -> f64 {
    (z.re * z.re + z.im * z.im).sqrt()
}

/// Eigenvalues closer than this (relative to their modulus) are near-repeated.
pub const NEAR_REPEATED: f64 = 1e-3;

/// The perturbation series is trusted only while each coupling is below this
/// fraction of the gap between the two eigenvalues.
pub const GAP_FRACTION: f64 = 0.25;

/// The second-order term counts this many times (the terms beyond it are
/// assumed smaller than it).
pub const SAFETY: f64 = 2.0;

/// What following the tracked modes over a certified stretch found.
#[derive(Clone, Debug)]
pub struct Stretch {
    /// Unstable eigenvalues (a pair counted twice) at the anchor and at the end.
    pub unstable_at_start: usize,
    pub unstable_at_end: usize,
    /// Crossings: (speed, whether an eigenvalue becomes unstable with rising
    /// speed), in order of speed; each placed within `tol` of the sign change.
    pub crossings: Vec<(f64, bool)>,
    /// Refinements on the quadratic problem made.
    pub refinements: usize,
}

/// Follows the tracked eigenvalues of `plan` from the anchor to `plan.end`
/// (module docs): steps of at most what [`STEP_FRACTION`] and [`MOVE_FRACTION`]
/// allow but not below `min_step` (nor beyond the end), each sign change bisected
/// to `tol`. None where the argument breaks down (a refinement fails, a value
/// leaves the tracked discs, two values meet, a real one turns complex or a pair
/// real, or a verdict is undecided): the caller solves that stretch otherwise.
pub fn follow(
    problem: &Problem,
    anchor: &Anchor,
    plan: &Plan,
    min_step: f64,
    tol: f64,
) -> Option<Stretch> {
    let dim = anchor.values.len();
    // Followed: the tracked eigenvalues in the upper half-plane and the real ones.
    let ids: Vec<usize> = (0..dim)
        .filter(|&i| plan.tracked[i] && anchor.values[i].im >= 0.0)
        .collect();
    let real: Vec<bool> = ids.iter().map(|&i| anchor.values[i].im == 0.0).collect();
    let mut refinements = 0;
    let mut at = |v: f64, k: usize, s0: c64, x0: &[(f64, f64)], radius: f64| {
        refinements += 1;
        let mut t = problem.refine(v, s0, x0, radius)?;
        if real[k] {
            if t.s.im.abs() > t.bound {
                return None;
            }
            t.s.im = 0.0;
            t.ds.im = 0.0;
        } else if t.s.im <= t.bound {
            return None;
        }
        Some(t)
    };
    let verdict_of = |t: &Tracked| match verdict::sign(t.s.re, t.bound) {
        Verdict::Undecided => None,
        v => Some(v),
    };
    // Distinct eigenvalues: no two within their bounds.
    let valid = |ts: &[Tracked]| {
        (0..ts.len()).all(|a| {
            (a + 1..ts.len()).all(|b| (ts[a].s - ts[b].s).norm() > ts[a].bound + ts[b].bound)
        })
    };
    let weight = |k: usize| if real[k] { 1 } else { 2 };
    let count = |ts: &[Tracked], vs: &[Verdict]| -> usize {
        (0..ts.len())
            .filter(|&k| vs[k] == Verdict::Unstable)
            .map(weight)
            .sum()
    };
    let v0 = anchor.v;
    let mut cur: Vec<Tracked> = Vec::with_capacity(ids.len());
    for (k, &i) in ids.iter().enumerate() {
        let s0 = anchor.values[i];
        cur.push(at(v0, k, s0, &anchor.vectors[i], 1e-6 * s0.norm() + 1e-12)?);
    }
    if !valid(&cur) {
        return None;
    }
    let mut verdicts: Vec<Verdict> = cur.iter().map(verdict_of).collect::<Option<_>>()?;
    let unstable_at_start = count(&cur, &verdicts);
    let mut crossings = Vec::new();
    let mut v = v0;
    while v < plan.end {
        let mut h = plan.end - v;
        for t in &cur {
            let d = t.ds.norm();
            if d > 0.0 {
                h = h.min((MOVE_FRACTION * t.s.norm() / d).max(min_step));
            }
            if t.ds.re != 0.0 {
                h = h.min((STEP_FRACTION * t.s.re.abs() / t.ds.re.abs()).max(min_step));
            }
        }
        let w = if plan.end - (v + h) <= 1e-9 * plan.end {
            plan.end
        } else {
            v + h
        };
        let mut next = Vec::with_capacity(cur.len());
        for (k, t) in cur.iter().enumerate() {
            let pred = t.s + t.ds * (w - v);
            let radius = t.ds.norm() * (w - v) + 0.05 * t.s.norm();
            next.push(at(w, k, pred, &t.x, radius)?);
        }
        if !valid(&next) {
            return None;
        }
        let nv: Vec<Verdict> = next.iter().map(verdict_of).collect::<Option<_>>()?;
        for k in 0..cur.len() {
            if nv[k] == verdicts[k] {
                continue;
            }
            // Bisect the sign change on this eigenvalue alone.
            let (mut a, mut b) = (v, w);
            let mut ta = cur[k].clone();
            while b - a > tol {
                let mid = 0.5 * (a + b);
                let pred = ta.s + ta.ds * (mid - a);
                let radius = ta.ds.norm() * (mid - a) + 0.05 * ta.s.norm();
                let tm = at(mid, k, pred, &ta.x, radius)?;
                match verdict_of(&tm) {
                    Some(x) if x == verdicts[k] => {
                        a = mid;
                        ta = tm;
                    }
                    Some(_) => b = mid,
                    // On the axis within rounding: the crossing itself.
                    None => {
                        a = mid;
                        b = mid;
                    }
                }
            }
            crossings.push((0.5 * (a + b), nv[k] == Verdict::Unstable));
        }
        crossings.sort_by(|x, y| x.0.total_cmp(&y.0));
        cur = next;
        verdicts = nv;
        v = w;
    }
    Some(Stretch {
        unstable_at_start,
        unstable_at_end: count(&cur, &verdicts),
        crossings,
        refinements,
    })
}
