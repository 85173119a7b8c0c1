//! Verdicts on eigenvalues: stable, unstable, neutral, or undecidable at double
//! precision. This module knows no model: only matrices.
//!
//! # The criterion
//!
//! An eigenvalue `s` is **stable** (**unstable**) when its real part is negative
//! (positive) by more than a bound on its error, so that the exact eigenvalue of the
//! exact matrices has the same sign. The bound comes in two stages:
//!
//! 1. The QR algorithm's own: `eigen::eigenvalues_bounded` gives κ(s)·ε·p(N)·‖Â‖
//!    (condition number from the left and right eigenvectors of the balanced state
//!    matrix Â, backward error of QR and of forming M⁻¹K, C), or, for a cluster of
//!    near-repeated eigenvalues (identical trucks and wheelsets), the cluster's
//!    (`eigen::Group`). Every eigenvalue of the built-in models at their sets is
//!    decided here, with |Re s| at least 10 times its bound and typically 10⁴ times
//!    (`tests/it/verdicts.rs`, `built_in_sets_are_decided_with_room_to_spare`):
//!    nothing more is computed for them.
//! 2. Where that bound is not small enough (a very stiff element or a tiny mass makes
//!    Â graded over many orders of magnitude, and a normwise bound on a graded matrix
//!    is pessimistic for its slow modes), the eigenpair is refined on the quadratic
//!    problem (s²M + sC + K)x = 0 itself, in the unscaled coordinates: two-sided
//!    inverse iteration and a Newton step on s (`refine`). With x, y the right and
//!    left eigenvectors, Q' = 2sM + C, |Q̄(s)| = |s|²|M| + |s||C| + |K| and the
//!    residual r = Q(s)x, the error is bounded by
//!    (Σᵢ|yᵢ||rᵢ| + (n ε + [`ELEMENT_ROUNDING`]) |y|ᵀ|Q̄(s)||x|) / |yᴴQ'(s)x|:
//!    the pair is exact for Q − r xᴴ/xᴴx, which moves s by |yᴴr|/|yᴴQ'x| to first
//!    order; the given matrices are within the rounding of their elements'
//!    evaluation of the exact ones, element by element, which moves it by at most
//!    that rounding times the componentwise condition number |y|ᵀ|Q̄||x| / |yᴴQ'x|
//!    (Higham and Tisseur's for polynomial eigenproblems, with componentwise
//!    weights; the residual's own rounding is in the n ε). The bound is invariant under any
//!    scaling of the coordinates and the equations, so a stiffness of 10³⁰ on one
//!    coordinate costs nothing to a mode that does not move it; it is large exactly
//!    when the mode depends on matrix elements whose soft parts rounding has swallowed.
//!    A refined eigenvalue that leaves its stage-1 disc, or meets another eigenvalue's
//!    disc (two starting points that converged to one eigenvalue), is not trusted.
//!
//! An eigenvalue whose disc still contains points on both sides of the axis is
//! **neutral** when the model's structure puts it on the axis:
//!
//! - *rigid-body*: its disc contains 0 and its eigenvector x satisfies K_p x = 0 for
//!   every power p of the speed in K(V) = Σ V^p K_p, to the rounding of the products
//!   (componentwise): a combination of coordinates with no stiffness to ground at any
//!   speed, so s = 0 is an exact eigenvalue at every speed (a free lateral drift, a
//!   free wheel spin);
//! - *conservative*: there is a nonsingular symmetric S with S·M⁻¹K symmetric and
//!   S·M⁻¹C skew-symmetric (no damping, no creep: springs and gyroscopic terms only,
//!   whatever rows the model's equations are written in). Then
//!   det(s²I + sM⁻¹C + M⁻¹K) = det(s²I − sM⁻¹C + M⁻¹K), so the spectrum is symmetric
//!   about the imaginary axis; an eigenvalue whose disc meets its mirror image but no
//!   other eigenvalue's disc (nor does the mirror image) must be its own mirror: Re s = 0.
//!
//! Anything else is **undecided**: the sign of its real part is beyond double
//! precision with these matrices, and the caller says so (naming the parameter
//! responsible) or computes in another form (`stiff`).

use faer::linalg::solvers::Solve;
use faer::{Mat, c64};

use crate::numeric::eigen::{self, EigenError};

/// Relative rounding error allowed for each matrix element as the generated code
/// evaluates it from the parameters (a sum of a few products: well under 32
/// operations, each rounding by at most ε/2, without cancellation between terms).
pub const ELEMENT_ROUNDING: f64 = 32.0 * f64::EPSILON;

/// Why an eigenvalue is neutral.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Neutral {
    /// s = 0 at every speed: coordinates with no stiffness to ground.
    RigidBody,
    /// Re s = 0 by the conservative (undamped, gyroscopic) structure.
    Conservative,
}

/// The verdict on one eigenvalue.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Verdict {
    Stable,
    Unstable,
    Neutral(Neutral),
    /// The sign of Re s is not determined at double precision.
    Undecided,
}

/// Where a root's bound comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The QR algorithm's normwise bound (stage 1).
    Qr,
    /// The componentwise bound of the refined pair (stage 2).
    Refined,
    /// Refined onto another eigenvalue's disc (or its own conjugate's): the QR
    /// value was too far off to say which eigenvalue it stands for; stage 1's bound.
    Collided,
    /// Decided with its cluster of near-repeated eigenvalues (`eigen::Group`); the
    /// bound is the cluster's.
    Cluster,
}

/// One eigenvalue with its verdict.
#[derive(Clone, Debug)]
pub struct Root {
    pub re: f64,
    pub im: f64,
    /// Bound on |s − s_exact| behind the verdict (s⁻¹).
    pub bound: f64,
    pub verdict: Verdict,
    pub stage: Stage,
    /// Whether the eigenpair was refined on the quadratic problem.
    pub refined: bool,
    /// Right eigenvector (displacements).
    pub vector: Vec<(f64, f64)>,
    /// Left eigenvector of the quadratic problem, when refined.
    pub left: Option<Vec<(f64, f64)>>,
}

impl Root {
    pub fn modulus(&self) -> f64 {
        self.re.hypot(self.im)
    }
    /// Poorly resolved: the bound is not small beside the eigenvalue itself, so
    /// its undecided sign is a matter of precision, not of being at a crossing.
    pub fn poorly_resolved(&self) -> bool {
        self.bound > POOR * self.modulus().max(f64::MIN_POSITIVE)
    }
}

/// An undecided eigenvalue whose bound exceeds this fraction of its modulus is
/// poorly resolved (an eigenvalue at a crossing is undecided only within a
/// bound of about 10⁻¹⁰ of its modulus, and only within a tiny speed window).
pub const POOR: f64 = 1e-6;

/// The quadratic problem at one speed, with the null space its stiffness has at
/// every speed ([`Rigid`]) for the rigid-body test.
pub struct Quadratic<'a> {
    pub n: usize,
    pub m: &'a [f64],
    pub c: &'a [f64],
    pub k: &'a [f64],
    pub rigid: Option<&'a Rigid>,
}

/// Rank decision for [`Rigid`]: singular values of the equilibrated stacked K
/// parts below this fraction of the largest are zero (rounding of entries of
/// order one, times the dimension, with room to spare).
pub const RIGID_TOL: f64 = 1e3 * f64::EPSILON;

/// A rigid-body root's bound must be this far below every nonzero eigenvalue
/// (the zero is resolved, not merely lost in a wide spectrum).
pub const RIGID_RESOLUTION: f64 = 1e-6;

/// A root's eigenvector lies in the rigid null space when its component outside
/// it is below this fraction (in the equilibrated coordinates).
pub const RIGID_ANGLE: f64 = 1e-6;

/// The common null space of the parts of K(V) = Σ V^p K_p: coordinate
/// combinations with no stiffness to ground at any speed. Computed from the
/// stacked parts with rows and columns equilibrated by powers of two (LAPACK's
/// geequ), so that no element's scale hides another's, by an SVD with rank
/// tolerance [`RIGID_TOL`].
#[derive(Clone, Debug)]
pub struct Rigid {
    /// Column scaling: x = D x̂.
    scale: Vec<f64>,
    /// Orthonormal basis of the null space in the equilibrated coordinates (n × d).
    basis: Mat<f64>,
}

impl Rigid {
    pub fn new(n: usize, parts: &[&[f64]]) -> Rigid {
        let rows = parts.len() * n;
        let get = |r: usize, j: usize| parts[r / n][(r % n) * n + j];
        let pow2 = |x: f64| 2f64.powi(-(x.log2().round() as i32));
        let rs: Vec<f64> = (0..rows)
            .map(|r| {
                let mx = (0..n).map(|j| get(r, j).abs()).fold(0.0, f64::max);
                if mx > 0.0 && mx.is_finite() {
                    pow2(mx)
                } else {
                    0.0
                }
            })
            .collect();
        let cs: Vec<f64> = (0..n)
            .map(|j| {
                let mx = (0..rows)
                    .map(|r| rs[r] * get(r, j).abs())
                    .fold(0.0, f64::max);
                if mx > 0.0 && mx.is_finite() {
                    pow2(mx)
                } else {
                    1.0
                }
            })
            .collect();
        let a = Mat::<f64>::from_fn(rows.max(n), n, |r, j| {
            if r < rows {
                rs[r] * get(r, j) * cs[j]
            } else {
                0.0
            }
        });
        let empty = Rigid {
            scale: cs.clone(),
            basis: Mat::zeros(n, 0),
        };
        let Ok(svd) = a.svd() else {
            return empty;
        };
        let sv = svd.S();
        let big = (0..n).map(|i| sv[i]).fold(0.0, f64::max);
        let null: Vec<usize> = (0..n)
            .filter(|&i| big == 0.0 || sv[i] <= RIGID_TOL * big)
            .collect();
        let v = svd.V();
        Rigid {
            scale: cs,
            basis: Mat::from_fn(n, null.len(), |i, j| v[(i, null[j])]),
        }
    }

    /// The dimension of the null space.
    pub fn dim(&self) -> usize {
        self.basis.ncols()
    }

    /// The projection of x onto the null space if x lies in it (within
    /// [`RIGID_ANGLE`]), in the model's coordinates.
    pub fn project(&self, x: &[(f64, f64)]) -> Option<Vec<(f64, f64)>> {
        let (n, d) = (x.len(), self.dim());
        if d == 0 {
            return None;
        }
        let xh: Vec<c64> = x
            .iter()
            .zip(&self.scale)
            .map(|(&(a, b), s)| c64::new(a / s, b / s))
            .collect();
        let coef: Vec<c64> = (0..d)
            .map(|j| (0..n).map(|i| self.basis[(i, j)] * xh[i]).sum())
            .collect();
        let proj: Vec<c64> = (0..n)
            .map(|i| (0..d).map(|j| coef[j] * self.basis[(i, j)]).sum())
            .collect();
        let norm = xh.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
        let off = xh
            .iter()
            .zip(&proj)
            .map(|(a, b)| (a - b).norm_sqr())
            .sum::<f64>()
            .sqrt();
        (norm > 0.0 && off <= RIGID_ANGLE * norm).then(|| {
            proj.iter()
                .zip(&self.scale)
                .map(|(z, s)| (z.re * s, z.im * s))
                .collect()
        })
    }
}

/// A symmetrizer found at one speed, tried first at the next (it depends on the
/// model's rows, not on the speed, for a conservative model).
#[derive(Default)]
pub struct Cache {
    symmetrizer: Option<Vec<f64>>,
}

/// Eigenvalues with verdicts, sorted by (re, im) as `eigen::eigenvalues`.
pub fn classify(q: &Quadratic, cache: &mut Cache) -> Result<Vec<Root>, EigenError> {
    let mut roots = stage_one(q, false)?;
    resolve(q, &mut roots, cache, |_| true);
    Ok(roots)
}

/// [`classify`] with eigenvectors refined to rounding (for mode shapes).
pub fn classify_accurate(q: &Quadratic, cache: &mut Cache) -> Result<Vec<Root>, EigenError> {
    let mut roots = stage_one(q, true)?;
    resolve(q, &mut roots, cache, |_| true);
    Ok(roots)
}

/// Stage 1: the QR algorithm's eigenvalues and their normwise bounds.
pub fn stage_one(q: &Quadratic, accurate_vectors: bool) -> Result<Vec<Root>, EigenError> {
    let bounded = if accurate_vectors {
        eigen::eigen_bounded(q.n, q.m, q.c, q.k)?
    } else {
        eigen::eigenvalues_bounded(q.n, q.m, q.c, q.k)?
    };
    Ok(bounded
        .into_iter()
        .map(|b| {
            let own = sign(b.re, b.bound);
            let (verdict, bound, stage) = match (own, b.group) {
                (Verdict::Undecided, Some(g)) => (
                    if g.unstable {
                        Verdict::Unstable
                    } else {
                        Verdict::Stable
                    },
                    g.bound,
                    Stage::Cluster,
                ),
                _ => (own, b.bound, Stage::Qr),
            };
            Root {
                re: b.re,
                im: b.im,
                bound,
                verdict,
                stage,
                refined: false,
                vector: b.vector,
                left: None,
            }
        })
        .collect())
}

/// Stage 2 and structure, for the undecided roots that `select` picks.
pub fn resolve(
    q: &Quadratic,
    roots: &mut [Root],
    cache: &mut Cache,
    select: impl Fn(&Root) -> bool,
) {
    if roots
        .iter()
        .all(|r| r.verdict != Verdict::Undecided || !select(r))
    {
        return;
    }
    // Stage 2: refine the undecided ones (upper half-plane; conjugates follow).
    let stage1: Vec<(f64, f64, f64)> = roots.iter().map(|r| (r.re, r.im, r.bound)).collect();
    let picked: Vec<bool> = roots
        .iter()
        .map(|r| r.verdict == Verdict::Undecided && select(r))
        .collect();
    for i in 0..roots.len() {
        if !picked[i] || roots[i].im < 0.0 {
            continue;
        }
        let r = &roots[i];
        let s0 = c64::new(r.re, r.im);
        if let Some(f) = refine(q, s0, &r.vector, r.bound)
            && f.bound < r.bound
        {
            let real = r.im == 0.0 && f.s.im.abs() <= f.bound;
            let im = if real { 0.0 } else { f.s.im };
            let root = &mut roots[i];
            root.re = f.s.re;
            root.im = im;
            root.bound = f.bound;
            root.verdict = sign(f.s.re, f.bound);
            root.stage = Stage::Refined;
            root.refined = true;
            root.vector = f.x.iter().map(|z| (z.re, z.im)).collect();
            root.left = Some(f.y.iter().map(|z| (z.re, z.im)).collect());
            if im != 0.0 {
                mirror_conjugate(roots, i, &stage1);
            }
        }
    }
    // A refined eigenvalue that meets another's disc (its own conjugate's
    // included: a complex pair refined onto the real axis) may have converged to it.
    let snapshot: Vec<(f64, f64, f64)> = roots.iter().map(|r| (r.re, r.im, r.bound)).collect();
    for (i, r) in roots.iter_mut().enumerate() {
        if !(r.refined && picked[i]) {
            continue;
        }
        let collides = snapshot
            .iter()
            .enumerate()
            .any(|(j, &(re, im, b))| j != i && (re - r.re).hypot(im - r.im) <= b + r.bound);
        if collides {
            r.verdict = Verdict::Undecided;
            r.stage = Stage::Collided;
            r.bound = r.bound.max(stage1[i].2);
        }
    }
    // Structure: rigid-body zeros (at most two per null vector: a Jordan pair
    // where the combination has no damping either), resolved far below every
    // nonzero eigenvalue; then conservative symmetry.
    let limit = 2 * q.rigid.map_or(0, Rigid::dim);
    let mut order: Vec<usize> = (0..roots.len()).collect();
    order.sort_by(|&a, &b| roots[a].modulus().total_cmp(&roots[b].modulus()));
    let mut zeros = 0;
    for &i in &order {
        if zeros >= limit {
            break;
        }
        let r = &roots[i];
        if !(picked[i] && r.verdict == Verdict::Undecided && r.modulus() <= r.bound) {
            continue;
        }
        let smallest_other = roots
            .iter()
            .map(Root::modulus)
            .filter(|&m| m > r.bound)
            .fold(f64::INFINITY, f64::min);
        if r.bound > RIGID_RESOLUTION * smallest_other {
            continue;
        }
        if let Some(x) = rigid_body(q, r) {
            let r = &mut roots[i];
            r.re = 0.0;
            r.im = 0.0;
            r.vector = x;
            r.verdict = Verdict::Neutral(Neutral::RigidBody);
            zeros += 1;
        }
    }
    if roots
        .iter()
        .zip(&picked)
        .any(|(r, p)| *p && r.verdict == Verdict::Undecided)
        && conservative(q, cache)
    {
        let snapshot: Vec<(f64, f64, f64)> = roots.iter().map(|r| (r.re, r.im, r.bound)).collect();
        for (i, r) in roots.iter_mut().enumerate() {
            if !picked[i] || r.verdict != Verdict::Undecided {
                continue;
            }
            // The mirror image −s̄ of the disc meets no other eigenvalue's disc.
            let isolated = snapshot
                .iter()
                .enumerate()
                .all(|(j, &(re, im, b))| j == i || (re + r.re).hypot(im - r.im) > b + r.bound);
            if isolated {
                r.re = 0.0;
                r.verdict = Verdict::Neutral(Neutral::Conservative);
            }
        }
    }
}

/// Whether the problem is conservative (see the module docs).
pub fn is_conservative(q: &Quadratic, cache: &mut Cache) -> bool {
    conservative(q, cache)
}

/// Stable or unstable when `re` is farther than `bound` from zero, else undecided.
pub(crate) fn sign(re: f64, bound: f64) -> Verdict {
    if re.abs() > bound {
        if re > 0.0 {
            Verdict::Unstable
        } else {
            Verdict::Stable
        }
    } else {
        Verdict::Undecided
    }
}

/// Gives the conjugate of refined root `i` the mirrored values.
fn mirror_conjugate(roots: &mut [Root], i: usize, stage1: &[(f64, f64, f64)]) {
    let (re0, im0, _) = stage1[i];
    if let Some(j) = stage1
        .iter()
        .position(|&(re, im, _)| re == re0 && im == -im0)
    {
        let src = roots[i].clone();
        let dst = &mut roots[j];
        dst.re = src.re;
        dst.im = -src.im;
        dst.bound = src.bound;
        dst.verdict = src.verdict;
        dst.stage = src.stage;
        dst.refined = true;
        dst.vector = src.vector.iter().map(|&(a, b)| (a, -b)).collect();
        dst.left = src
            .left
            .as_ref()
            .map(|l| l.iter().map(|&(a, b)| (a, -b)).collect());
    }
}

/// A refined eigenpair of the quadratic problem and its componentwise bound.
#[derive(Clone, Debug)]
pub struct Refined {
    pub s: c64,
    pub x: Vec<c64>,
    pub y: Vec<c64>,
    pub bound: f64,
    /// Componentwise backward error η = maxᵢ |rᵢ| / (|Q̄(s)||x|)ᵢ.
    pub backward: f64,
    /// Componentwise condition number κ_c (s⁻¹ per unit relative perturbation).
    pub condition: f64,
}

/// Q(s) = s²M + sC + K as a complex matrix.
fn q_at(q: &Quadratic, s: c64) -> Mat<c64> {
    let n = q.n;
    let s2 = s * s;
    Mat::from_fn(n, n, |i, j| {
        let ij = i * n + j;
        s2 * q.m[ij] + s * q.c[ij] + c64::new(q.k[ij], 0.0)
    })
}

fn dq_at(q: &Quadratic, s: c64) -> Mat<c64> {
    let n = q.n;
    Mat::from_fn(n, n, |i, j| {
        let ij = i * n + j;
        2.0 * s * q.m[ij] + c64::new(q.c[ij], 0.0)
    })
}

fn normalise(v: &mut Mat<c64>) -> bool {
    let mx = (0..v.nrows()).map(|i| v[(i, 0)].norm()).fold(0.0, f64::max);
    if !(mx.is_finite() && mx > 0.0) {
        return false;
    }
    for i in 0..v.nrows() {
        v[(i, 0)] /= mx;
    }
    true
}

fn dot(y: &Mat<c64>, x: &Mat<c64>) -> c64 {
    (0..x.nrows()).map(|i| y[(i, 0)].conj() * x[(i, 0)]).sum()
}

/// Refines (s0, x0) on the quadratic problem: two rounds of two-sided inverse
/// iteration at s (nudged off it, so the factorisation stays regular) and a Newton
/// step s ← s − yᴴQ(s)x / yᴴQ'(s)x; then the bound (Σ|yᵢ||rᵢ| + (nε +
/// [`ELEMENT_ROUNDING`]) |y|ᵀ|Q̄(s)||x|) / |yᴴQ'(s)x|, the componentwise form of the
/// module docs with each row's backward error weighted by its share of the
/// eigenvalue (a row the mode does not move, as a decoupled coordinate, costs
/// nothing). None if the iteration breaks down or leaves the disc of radius
/// `radius` around s0.
pub fn refine(q: &Quadratic, s0: c64, x0: &[(f64, f64)], radius: f64) -> Option<Refined> {
    let n = q.n;
    if n == 0 {
        return None;
    }
    let mut x = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(x0[i].0, x0[i].1));
    let mut y = x.clone();
    if !normalise(&mut x) || !normalise(&mut y) {
        return None;
    }
    let mut s = s0;
    for round in 0..2 {
        let scale = s.norm().max(radius).max(f64::MIN_POSITIVE);
        let shift = s + c64::new(1e-10 * scale, 1e-10 * scale);
        let qs = q_at(q, shift);
        let lu = qs.partial_piv_lu();
        for _ in 0..(2 - round) {
            x = lu.solve(&x);
            let yc = y.conjugate().to_owned();
            y = lu.solve_transpose(&yc).conjugate().to_owned();
            if !normalise(&mut x) || !normalise(&mut y) {
                return None;
            }
        }
        let num = dot(&y, &(&qs * &x));
        let den = dot(&y, &(&dq_at(q, shift) * &x));
        let step = num / den;
        if !(step.re.is_finite() && step.im.is_finite()) {
            return None;
        }
        s = shift - step;
    }
    // The bound: the residual r = Q(s)x moves s by |yᴴr| / |yᴴQ'(s)x| to first
    // order (the pair is exact for Q − r xᴴ/xᴴx), bounded by Σ|yᵢ||rᵢ|; the
    // elements' rounding and the residual's own by (nε + ELEMENT_ROUNDING) per
    // unit of |Q̄(s)||x|, weighted by |y| (the componentwise condition number).
    let qs = q_at(q, s);
    let r = &qs * &x;
    let sa = s.norm();
    let (mut eta, mut num, mut res) = (0.0f64, 0.0, 0.0);
    for i in 0..n {
        let mut d = 0.0;
        for j in 0..n {
            let ij = i * n + j;
            d += (sa * sa * q.m[ij].abs() + sa * q.c[ij].abs() + q.k[ij].abs()) * x[(j, 0)].norm();
        }
        let ri = r[(i, 0)].norm();
        if d > 0.0 {
            eta = eta.max(ri / d);
        } else if ri > 0.0 {
            return None;
        }
        num += y[(i, 0)].norm() * d;
        res += y[(i, 0)].norm() * ri;
    }
    let den = dot(&y, &(&dq_at(q, s) * &x)).norm();
    let condition = num / den;
    let bound = res / den + (n as f64 * f64::EPSILON + ELEMENT_ROUNDING) * condition;
    if !(bound.is_finite() && s.re.is_finite() && s.im.is_finite()) {
        return None;
    }
    if (s - s0).norm() > radius + bound {
        return None;
    }
    Some(Refined {
        s,
        x: (0..n).map(|i| x[(i, 0)]).collect(),
        y: (0..n).map(|i| y[(i, 0)]).collect(),
        bound,
        backward: eta,
        condition,
    })
}

/// The root's eigenvector projected onto the rigid null space, if it lies in it:
/// s = 0 at every speed by the model's structure.
fn rigid_body(q: &Quadratic, r: &Root) -> Option<Vec<(f64, f64)>> {
    let rigid = q.rigid?;
    if rigid.dim() == 0 {
        return None;
    }
    let x: Vec<(f64, f64)> = if r.refined {
        r.vector.clone()
    } else {
        let f = refine(q, c64::new(0.0, 0.0), &r.vector, r.bound.max(r.modulus()))?;
        f.x.iter().map(|z| (z.re, z.im)).collect()
    };
    rigid.project(&x)
}

/// Relative residual below which S·M⁻¹K is taken as symmetric and S·M⁻¹C as skew.
const STRUCTURE_TOL: f64 = 1e3 * f64::EPSILON;

/// Whether the problem is conservative (see the module docs), reusing the cached
/// symmetrizer when it still fits.
fn conservative(q: &Quadratic, cache: &mut Cache) -> bool {
    let n = q.n;
    let Some((x, y)) = reduced_matrices(q) else {
        return false;
    };
    // Necessary: the eigenvalues' real parts, symmetric about zero, sum to
    // −tr(M⁻¹C) = 0. Damped systems fail here, before any null space is sought.
    let trace: f64 = (0..n).map(|i| y[i * n + i]).sum();
    let scale: f64 = (0..n).map(|i| y[i * n + i].abs()).sum();
    if trace.abs() > STRUCTURE_TOL * scale * n as f64 {
        return false;
    }
    if let Some(s) = &cache.symmetrizer
        && fits(n, s, &x, &y)
    {
        return true;
    }
    match symmetrizer(n, &x, &y) {
        Some(s) if fits(n, &s, &x, &y) => {
            cache.symmetrizer = Some(s);
            true
        }
        _ => false,
    }
}

/// X = M⁻¹K and Y = M⁻¹C (row-major).
fn reduced_matrices(q: &Quadratic) -> Option<(Vec<f64>, Vec<f64>)> {
    let n = q.n;
    let m = Mat::<f64>::from_fn(n, n, |i, j| q.m[i * n + j]);
    let rhs = Mat::<f64>::from_fn(n, 2 * n, |i, j| {
        if j < n {
            q.k[i * n + j]
        } else {
            q.c[i * n + j - n]
        }
    });
    let sol = m.partial_piv_lu().solve(&rhs);
    let mut x = vec![0.0; n * n];
    let mut y = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            x[i * n + j] = sol[(i, j)];
            y[i * n + j] = sol[(i, n + j)];
        }
    }
    (x.iter().chain(&y).all(|v| v.is_finite())).then_some((x, y))
}

/// Whether S (symmetric, row-major) makes S·X symmetric and S·Y skew, to
/// [`STRUCTURE_TOL`] of the products' magnitudes, and is well conditioned.
fn fits(n: usize, s: &[f64], x: &[f64], y: &[f64]) -> bool {
    let prod = |a: &[f64]| {
        let mut p = vec![0.0; n * n];
        let mut ab = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                for l in 0..n {
                    p[i * n + j] += s[i * n + l] * a[l * n + j];
                    ab[i * n + j] += (s[i * n + l] * a[l * n + j]).abs();
                }
            }
        }
        (p, ab)
    };
    let (sx, sxa) = prod(x);
    let (sy, sya) = prod(y);
    // S comes from a null space computed to rounding: its entries carry noise of
    // about STRUCTURE_TOL · max|S|, which the products may show.
    let smax = s.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let col = |a: &[f64], j: usize| (0..n).map(|l| a[l * n + j].abs()).sum::<f64>();
    for i in 0..n {
        for j in 0..n {
            let (ij, ji) = (i * n + j, j * n + i);
            let noise = |a: &[f64]| smax * (col(a, i) + col(a, j));
            if (sx[ij] - sx[ji]).abs() > STRUCTURE_TOL * (sxa[ij] + sxa[ji] + noise(x)) {
                return false;
            }
            if (sy[ij] + sy[ji]).abs() > STRUCTURE_TOL * (sya[ij] + sya[ji] + noise(y)) {
                return false;
            }
        }
    }
    // Nonsingular: the smallest |eigenvalue| of S well above rounding.
    let sm = Mat::<f64>::from_fn(n, n, |i, j| s[i * n + j]);
    match sm.self_adjoint_eigenvalues(faer::Side::Lower) {
        Ok(ev) => {
            let big = ev.iter().map(|v| v.abs()).fold(0.0, f64::max);
            let small = ev.iter().map(|v| v.abs()).fold(f64::INFINITY, f64::min);
            big > 0.0 && small > 1e-8 * big
        }
        Err(_) => false,
    }
}

/// A symmetric S with S·X symmetric and S·Y skew, from the null space of the linear
/// conditions on S's n(n+1)/2 entries (each condition scaled to unit norm), if the
/// smallest singular value is at rounding level.
fn symmetrizer(n: usize, x: &[f64], y: &[f64]) -> Option<Vec<f64>> {
    let idx = |i: usize, j: usize| {
        let (a, b) = if i <= j { (i, j) } else { (j, i) };
        a * n - a * (a + 1) / 2 + b
    };
    let unknowns = n * (n + 1) / 2;
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in i..n {
            // (S X)_ij − (S X)_ji = Σ_l S_il X_lj − S_jl X_li  (i < j)
            // (S Y)_ij + (S Y)_ji = Σ_l S_il Y_lj + S_jl Y_li  (i ≤ j)
            for (a, sgn, diag) in [(x, -1.0, false), (y, 1.0, true)] {
                if i == j && !diag {
                    continue;
                }
                let mut row = vec![0.0; unknowns];
                for l in 0..n {
                    row[idx(i, l)] += a[l * n + j];
                    row[idx(j, l)] += sgn * a[l * n + i];
                }
                let norm = row.iter().map(|v| v * v).sum::<f64>().sqrt();
                if norm > 0.0 {
                    row.iter_mut().for_each(|v| *v /= norm);
                    rows.push(row);
                }
            }
        }
    }
    let s_vec: Vec<f64> = if rows.is_empty() {
        vec![0.0; unknowns]
    } else {
        let l = Mat::<f64>::from_fn(rows.len().max(unknowns), unknowns, |r, u| {
            rows.get(r).map_or(0.0, |row| row[u])
        });
        let svd = l.svd().ok()?;
        let sv = svd.S();
        let v = svd.V();
        let k = sv.dim();
        let big = (0..k).map(|i| sv[i].abs()).fold(0.0, f64::max);
        let tol = STRUCTURE_TOL * big.max(1.0) * (unknowns as f64).sqrt();
        // Combine the null vectors with unequal weights, so that a singular
        // member of a larger null space does not hide a nonsingular one.
        let null: Vec<usize> = (0..k).filter(|&i| sv[i].abs() <= tol).collect();
        if null.is_empty() {
            return None;
        }
        let mut out = vec![0.0; unknowns];
        let mut w = 1.0;
        for &c in &null {
            for (u, o) in out.iter_mut().enumerate() {
                *o += w * v[(u, c)];
            }
            w *= 0.7;
        }
        out
    };
    if rows.is_empty() {
        // No conditions at all: the identity.
        let mut s = vec![0.0; n * n];
        (0..n).for_each(|i| s[i * n + i] = 1.0);
        return Some(s);
    }
    let mut s = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            s[i * n + j] = s_vec[idx(i, j)];
        }
    }
    Some(s)
}
