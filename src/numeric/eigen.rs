//! Quadratic eigenvalue problem of a linear mechanical system.
//!
//! Solves `(s²M + sC + K)x = 0` for dense real `n×n` matrices by
//! linearising to the first-order state matrix
//! `A = [[0, I], [-M⁻¹K, -M⁻¹C]]` and running faer's dense nonsymmetric
//! eigensolver on it. All faer calls are made with `Par::Seq`, so results
//! are deterministic for a given input on a given platform.

use std::cmp::Ordering;
use std::fmt;

use faer::diag::Diag;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::linalg::lu::partial_pivoting::{factor as lu_factor, solve as lu_solve};
use faer::linalg::solvers::Solve as _;
use faer::{Mat, Par, c64};

/// One eigen-solution of (s²M + sC + K)x = 0.
#[derive(Clone, Debug)]
pub struct Eigen {
    /// Real part of the eigenvalue `s`.
    pub re: f64,
    /// Imaginary part of the eigenvalue `s`.
    pub im: f64,
    /// displacement part of the eigenvector, length n, as (re, im) pairs
    pub vector: Vec<(f64, f64)>,
}

/// Failure modes of the eigen-solver.
#[derive(Debug, Clone, PartialEq)]
pub enum EigenError {
    /// An input slice does not have length `n*n`.
    Dimension {
        /// The required length (`n*n`).
        expected: usize,
        /// The length that was passed.
        found: usize,
    },
    /// The mass matrix is singular or too ill-conditioned to invert.
    SingularMass,
    /// An input contains NaN or ±∞ (or `M⁻¹K`/`M⁻¹C` overflowed).
    NonFinite,
    /// The eigen-solver failed to converge or produced unusable output.
    NoConvergence,
}

impl fmt::Display for EigenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EigenError::Dimension { expected, found } => write!(
                f,
                "matrix dimension mismatch: expected {expected} entries, found {found}"
            ),
            EigenError::SingularMass => {
                write!(f, "mass matrix is singular or ill-conditioned")
            }
            EigenError::NonFinite => write!(f, "matrix contains non-finite values"),
            EigenError::NoConvergence => write!(f, "eigenvalue solver did not converge"),
        }
    }
}

impl std::error::Error for EigenError {}

/// Eigenvalues only (2n of them, complex conjugate pairs both present),
/// sorted deterministically by (re, im) ascending (`f64::total_cmp`).
pub fn eigenvalues(
    n: usize,
    m: &[f64],
    c: &[f64],
    k: &[f64],
) -> Result<Vec<(f64, f64)>, EigenError> {
    let mut a = build_state(n, m, c, k)?;
    let dim = a.nrows();
    if dim == 0 {
        return Ok(Vec::new());
    }
    balance(&mut a);
    let EvdOutput { s_re, s_im, .. } = run_evd(&a, false)?;
    let values = pair_values(&s_re, &s_im)?;

    // faer's EVD discards the QR iteration's convergence flag, so sanity-check
    // the spectrum against the trace (invariant under similarity).
    let trace: f64 = (0..dim).map(|i| a[(i, i)]).sum();
    let sum_re: f64 = values.iter().map(|v| v.0).sum();
    let sum_im: f64 = values.iter().map(|v| v.1).sum();
    let tol = residual_tolerance(dim) * dim as f64 * frobenius(&a).max(f64::MIN_POSITIVE);
    if !((sum_re - trace).abs() <= tol && sum_im.abs() <= tol) {
        return Err(EigenError::NoConvergence);
    }

    let mut values = values;
    values.sort_by(|a, b| cmp_value(*a, *b));
    Ok(values)
}

/// Eigenvalues and eigenvectors (2n), same order as `eigenvalues`.
pub fn eigen(n: usize, m: &[f64], c: &[f64], k: &[f64]) -> Result<Vec<Eigen>, EigenError> {
    let mut a = build_state(n, m, c, k)?;
    let dim = a.nrows();
    if dim == 0 {
        return Ok(Vec::new());
    }
    let d = balance(&mut a);
    let EvdOutput { s_re, s_im, u, .. } = run_evd(&a, true)?;
    let u = u.ok_or(EigenError::NoConvergence)?;
    let values = pair_values(&s_re, &s_im)?;

    let a_norm = frobenius(&a);
    // Eigenvectors of nearly coincident eigenvalues (the stiff axles' torsion
    // modes, both wheelsets alike) are ill-conditioned: their residual can exceed
    // rounding level by orders of magnitude while the eigenvalues are accurate.
    // The check is there to catch a QR iteration that did not converge.
    let tol = VECTOR_RESIDUAL_TOL;
    // Residuals are checked on the balanced matrix; vectors are then scaled back.
    let balanced_u = u;
    let mut out = Vec::with_capacity(dim);
    let mut j = 0;
    while j < dim {
        let (re, im) = values[j];
        // faer's real eigenvector matrix: a real eigenvalue's vector in column j; a
        // complex pair's vector (for s_re[j] + i·s_im[j]) as columns j and j+1.
        let complex = s_im[j] != 0.0;
        let mut zb: Vec<(f64, f64)> = (0..dim)
            .map(|i| {
                (
                    balanced_u[(i, j)],
                    if complex { balanced_u[(i, j + 1)] } else { 0.0 },
                )
            })
            .collect();
        if check_pair(&a, a_norm, REFINE_TOL, (re, im), &zb).is_err() {
            zb = inverse_iteration(&a, a_norm, (re, im), &zb);
            check_pair(&a, a_norm, tol, (re, im), &zb)?;
        }
        let z: Vec<(f64, f64)> = zb
            .iter()
            .zip(&d)
            .map(|(&(x, y), &di)| (x * di, y * di))
            .collect();
        out.push(make_eigen(n, re, im, &z));
        if complex {
            let (re2, im2) = values[j + 1];
            let zc: Vec<(f64, f64)> = z.iter().map(|&(x, y)| (x, -y)).collect();
            out.push(make_eigen(n, re2, im2, &zc));
            j += 2;
        } else {
            j += 1;
        }
    }

    out.sort_by(|a, b| cmp_value((a.re, a.im), (b.re, b.im)));
    Ok(out)
}

/// An eigenvalue of the state matrix with a first-order bound on its error.
#[derive(Clone, Debug)]
pub struct Bounded {
    /// Real part of the eigenvalue `s`.
    pub re: f64,
    /// Imaginary part of the eigenvalue `s`.
    pub im: f64,
    /// Its condition number κ(s) = ‖w‖‖z‖/|wᴴz| on the balanced state matrix
    /// (w, z its left and right eigenvectors): how much a perturbation of the
    /// matrix can move it.
    pub condition: f64,
    /// A first-order bound on |s − s_exact| from the rounding of the computation:
    /// κ(s) · ε (2n + n·cond(M)) ‖Â‖_F, see [`eigenvalues_bounded`].
    pub bound: f64,
    /// Displacement part of the right eigenvector (length n), scaled back from the
    /// balancing; a starting point for refining the eigenpair on the quadratic problem.
    pub vector: Vec<(f64, f64)>,
    /// The verdict on the cluster this eigenvalue belongs to, where its own disc
    /// meets the axis but its cluster's may not ([`Group`]).
    pub group: Option<Group>,
}

/// A cluster of eigenvalues whose discs overlap, decided as a whole: near-repeated
/// eigenvalues (identical wheelsets, identical trucks) are each ill-conditioned,
/// while their invariant subspace is not.
///
/// With orthonormal bases Q_R, Q_L of the cluster's right and left invariant
/// subspaces (from its eigenvectors), T = Q_Rᴴ Â Q_R carries the cluster's
/// eigenvalues, and under Â + E they become those of T + Δ with
/// ‖Δ‖ ≤ ‖P‖(‖E‖ + ‖R‖) to first order: P the spectral projector,
/// ‖P‖ = 1/σ_min(Q_Lᴴ Q_R), R = ÂQ_R − Q_R T the residual of the subspace. No
/// eigenvalue of T + Δ reaches the imaginary axis if σ_min(T − iωI) > ‖Δ‖ for every
/// real ω, which a grid in ω proves (σ_min is 1-Lipschitz in ω, and exceeds ‖Δ‖ far
/// from the cluster).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Group {
    /// All of the cluster's eigenvalues are unstable (else all stable).
    pub unstable: bool,
    /// ‖Δ‖: the perturbation of the cluster's block the verdict withstands.
    pub bound: f64,
    /// Eigenvalues in the cluster.
    pub size: usize,
}

/// Eigenvalues this close (relative to their modulus) are near-repeated.
const NEAR_REPEATED: f64 = 1e-3;
/// Clusters larger than this are not decided as a whole.
const MAX_GROUP: usize = 12;
/// The most grid points of the distance-to-the-axis test of one cluster.
const MAX_GRID: usize = 20_000;

/// Eigenvalues (2n, sorted as [`eigenvalues`]) with a first-order bound on each
/// one's error.
///
/// The QR algorithm is backward stable: the computed eigenvalues are exact for
/// Â + E with ‖E‖_F ≲ p(N) ε ‖Â‖_F (Â the balanced state matrix, N = 2n; p(N) = N
/// is the usual allowance), and forming A = [[0, I], [−M⁻¹K, −M⁻¹C]] by a
/// solve with M adds relative errors of about n ε cond(M) (Skeel's condition
/// number ‖ |M⁻¹||M| ‖∞, 1 for a diagonal M). A simple eigenvalue moves under a
/// perturbation E by at most κ(s)‖E‖ to first order (Wilkinson), so
/// `bound = κ(s) ε (2n + n cond(M)) ‖Â‖_F`. The bound is normwise: it is sharp
/// for a matrix whose entries are of one scale, and pessimistic for the slow modes
/// of a graded one (a very stiff element), which `verdict` then refines on the
/// quadratic problem itself.
pub fn eigenvalues_bounded(
    n: usize,
    m: &[f64],
    c: &[f64],
    k: &[f64],
) -> Result<Vec<Bounded>, EigenError> {
    bounded(n, m, c, k, false)
}

/// [`eigenvalues_bounded`] with eigenvectors as accurate as [`eigen`]'s: a vector
/// whose residual is far above rounding (near-repeated eigenvalues) is refined by
/// inverse iteration, and rejected if it stays inaccurate.
pub fn eigen_bounded(
    n: usize,
    m: &[f64],
    c: &[f64],
    k: &[f64],
) -> Result<Vec<Bounded>, EigenError> {
    bounded(n, m, c, k, true)
}

fn bounded(
    n: usize,
    m: &[f64],
    c: &[f64],
    k: &[f64],
    accurate_vectors: bool,
) -> Result<Vec<Bounded>, EigenError> {
    let (mut a, cond_m) = build_state_cond(n, m, c, k)?;
    let dim = a.nrows();
    if dim == 0 {
        return Ok(Vec::new());
    }
    let d = balance(&mut a);
    let EvdOutput {
        s_re,
        s_im,
        u,
        left,
        ..
    } = run_evd_both(&a)?;
    let (u, left) = match (u, left) {
        (Some(u), Some(l)) => (u, l),
        _ => return Err(EigenError::NoConvergence),
    };
    let values = pair_values(&s_re, &s_im)?;
    let trace: f64 = (0..dim).map(|i| a[(i, i)]).sum();
    let sum_re: f64 = values.iter().map(|v| v.0).sum();
    let sum_im: f64 = values.iter().map(|v| v.1).sum();
    let a_norm = frobenius(&a);
    let tol = residual_tolerance(dim) * dim as f64 * a_norm.max(f64::MIN_POSITIVE);
    if !((sum_re - trace).abs() <= tol && sum_im.abs() <= tol) {
        return Err(EigenError::NoConvergence);
    }
    let backward = f64::EPSILON * (dim as f64 + n as f64 * cond_m) * a_norm;
    let mut out = Vec::with_capacity(dim);
    let mut j = 0;
    while j < dim {
        let (re, im) = values[j];
        let complex = s_im[j] != 0.0;
        let col =
            |mat: &Mat<f64>, i: usize| (mat[(i, j)], if complex { mat[(i, j + 1)] } else { 0.0 });
        // The eigenvectors on the balanced matrix; one that faer returns as zero
        // (it happens, for a real eigenvalue in a deflated block) is recomputed
        // by inverse iteration.
        let fix = |v: Vec<c64>, left_side: bool| {
            let norm = v.iter().map(|z| z.norm_sqr()).sum::<f64>();
            if norm > 0.0 && norm.is_finite() {
                v
            } else {
                fresh_vector(&a, a_norm, (re, im), left_side)
            }
        };
        let z = fix(
            (0..dim)
                .map(|i| col(&u, i))
                .map(|(x, y)| c64::new(x, y))
                .collect(),
            false,
        );
        let w = fix(
            (0..dim)
                .map(|i| col(&left, i))
                .map(|(x, y)| c64::new(x, y))
                .collect(),
            true,
        );
        let wz: c64 = w.iter().zip(&z).map(|(w, z)| w.conj() * z).sum();
        let nw: f64 = w.iter().map(|x| x.norm_sqr()).sum();
        let nz: f64 = z.iter().map(|x| x.norm_sqr()).sum();
        let condition = (nw * nz).sqrt() / wz.norm();
        let condition = if condition.is_finite() {
            condition
        } else {
            f64::INFINITY
        };
        let mut zb: Vec<(f64, f64)> = z.iter().map(|z| (z.re, z.im)).collect();
        if accurate_vectors && check_pair(&a, a_norm, REFINE_TOL, (re, im), &zb).is_err() {
            zb = inverse_iteration(&a, a_norm, (re, im), &zb);
            check_pair(&a, a_norm, VECTOR_RESIDUAL_TOL, (re, im), &zb)?;
        }
        let vector: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let (x, y) = zb[i];
                (x * d[i], y * d[i])
            })
            .collect();
        let bound = condition * backward;
        out.push(Bounded {
            re,
            im,
            condition,
            bound,
            vector: vector.clone(),
            group: None,
        });
        if complex {
            let (re2, im2) = values[j + 1];
            out.push(Bounded {
                re: re2,
                im: im2,
                condition,
                bound,
                vector: vector.iter().map(|&(x, y)| (x, -y)).collect(),
                group: None,
            });
            j += 2;
        } else {
            j += 1;
        }
    }
    if out.iter().any(|b| b.re.abs() <= b.bound) {
        // The eigenvectors (balanced) of every eigenvalue, in `out`'s order, for
        // the clusters' subspaces.
        let mut vecs: Vec<(Vec<c64>, Vec<c64>)> = Vec::with_capacity(dim);
        let mut j = 0;
        while j < dim {
            let complex = s_im[j] != 0.0;
            let get = |mat: &Mat<f64>, i: usize, conj: bool| {
                let im = if complex { mat[(i, j + 1)] } else { 0.0 };
                c64::new(mat[(i, j)], if conj { -im } else { im })
            };
            for conj in [false, true].into_iter().take(if complex { 2 } else { 1 }) {
                vecs.push((
                    (0..dim).map(|i| get(&u, i, conj)).collect(),
                    (0..dim).map(|i| get(&left, i, conj)).collect(),
                ));
            }
            j += if complex { 2 } else { 1 };
        }
        decide_groups(&a, backward, &mut out, &vecs);
    }
    out.sort_by(|a, b| cmp_value((a.re, a.im), (b.re, b.im)));
    Ok(out)
}

/// Decides, as a whole, each cluster of overlapping discs that holds an
/// eigenvalue its own disc cannot decide ([`Group`]).
fn decide_groups(a: &Mat<f64>, backward: f64, out: &mut [Bounded], vecs: &[(Vec<c64>, Vec<c64>)]) {
    let k = out.len();
    let undecided = |b: &Bounded| b.re.abs() <= b.bound;
    if !out.iter().any(undecided) {
        return;
    }
    // Connected components of a relation (union-find): overlapping discs; where
    // that makes a component too large (discs of ill-conditioned eigenvalues can
    // cover much of the spectrum), near-repeated eigenvalues only (within
    // NEAR_REPEATED of their modulus).
    let components = |linked: &dyn Fn(usize, usize) -> bool, within: &[usize]| {
        let mut parent: Vec<usize> = (0..k).collect();
        fn find(p: &mut [usize], i: usize) -> usize {
            let mut r = i;
            while p[r] != r {
                r = p[r];
            }
            let mut i = i;
            while p[i] != r {
                let next = p[i];
                p[i] = r;
                i = next;
            }
            r
        }
        for (a, &i) in within.iter().enumerate() {
            for &j in &within[a + 1..] {
                if linked(i, j) {
                    let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                    parent[ri] = rj;
                }
            }
        }
        let mut groups: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
        for &i in within {
            let r = find(&mut parent, i);
            groups.entry(r).or_default().push(i);
        }
        groups.into_values().collect::<Vec<_>>()
    };
    let dist = |i: usize, j: usize| (out[i].re - out[j].re).hypot(out[i].im - out[j].im);
    let overlap = |i: usize, j: usize| dist(i, j) <= out[i].bound + out[j].bound;
    let near = |i: usize, j: usize| {
        let scale = out[i].re.hypot(out[i].im).max(out[j].re.hypot(out[j].im));
        dist(i, j) <= NEAR_REPEATED * scale
    };
    let all: Vec<usize> = (0..k).collect();
    let mut groups = Vec::new();
    for c in components(&overlap, &all) {
        if c.len() > MAX_GROUP {
            groups.extend(components(&near, &c));
        } else {
            groups.push(c);
        }
    }
    for members in &groups {
        if members.len() < 2
            || members.len() > MAX_GROUP
            || !members.iter().any(|&i| undecided(&out[i]))
        {
            continue;
        }
        if let Some(g) = group_verdict(a, backward, members, out, vecs) {
            for &i in members {
                out[i].group = Some(g);
            }
        }
    }
}

/// An eigenvector of `a` for eigenvalue `s` (left, wᴴa = s wᴴ, if `left_side`) by
/// three steps of inverse iteration from a fixed pseudo-random vector, with the
/// shift nudged off s so that the factorisation stays regular.
fn fresh_vector(a: &Mat<f64>, a_norm: f64, s: (f64, f64), left_side: bool) -> Vec<c64> {
    use faer::linalg::solvers::Solve;
    let dim = a.nrows();
    let nudge = 1e-9 * (a_norm + s.0.hypot(s.1));
    let shift = c64::new(s.0 + nudge, s.1 + nudge);
    let m = Mat::<c64>::from_fn(dim, dim, |i, j| {
        let x = if left_side { a[(j, i)] } else { a[(i, j)] };
        c64::new(x, 0.0) - if i == j { shift } else { c64::new(0.0, 0.0) }
    });
    let lu = m.partial_piv_lu();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut x = Mat::<c64>::from_fn(dim, 1, |_, _| {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let u = (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        c64::new(u - 0.5, 0.5 - u * u)
    });
    for _ in 0..3 {
        x = lu.solve(&x);
        let norm = (0..dim).map(|i| x[(i, 0)].norm()).fold(0.0, f64::max);
        if !(norm.is_finite() && norm > 0.0) {
            break;
        }
        for i in 0..dim {
            x[(i, 0)] /= norm;
        }
    }
    // For the left side the solve was with Âᵀ − s̄ … conjugation aside: wᴴÂ = s wᴴ
    // is Âᵀ w̄ = s w̄, so the vector found is w̄.
    (0..dim)
        .map(|i| {
            if left_side {
                x[(i, 0)].conj()
            } else {
                x[(i, 0)]
            }
        })
        .collect()
}

/// Orthonormal basis of the span of `v` (modified Gram–Schmidt, twice); None if
/// the vectors are numerically dependent.
fn orthonormal(v: &[&Vec<c64>]) -> Option<Mat<c64>> {
    let dim = v[0].len();
    let k = v.len();
    let mut q = Mat::<c64>::from_fn(dim, k, |i, j| v[j][i]);
    for j in 0..k {
        let norm0 = (0..dim).map(|i| q[(i, j)].norm_sqr()).sum::<f64>().sqrt();
        for _ in 0..2 {
            for l in 0..j {
                let d: c64 = (0..dim).map(|i| q[(i, l)].conj() * q[(i, j)]).sum();
                for i in 0..dim {
                    let ql = q[(i, l)];
                    q[(i, j)] -= d * ql;
                }
            }
        }
        let norm = (0..dim).map(|i| q[(i, j)].norm_sqr()).sum::<f64>().sqrt();
        if !(norm > 1e-8 * norm0 && norm.is_finite()) {
            return None;
        }
        for i in 0..dim {
            q[(i, j)] /= norm;
        }
    }
    Some(q)
}

fn group_verdict(
    a: &Mat<f64>,
    backward: f64,
    members: &[usize],
    out: &[Bounded],
    vecs: &[(Vec<c64>, Vec<c64>)],
) -> Option<Group> {
    let k = members.len();
    let dim = a.nrows();
    let all_left = members.iter().all(|&i| out[i].re < 0.0);
    let all_right = members.iter().all(|&i| out[i].re > 0.0);
    if !(all_left || all_right) {
        return None;
    }
    // The cluster's invariant subspaces by subspace iteration with (Â − μI)⁻¹
    // (μ its centre): the eigenvectors of near-repeated eigenvalues are nearly
    // parallel, their span is not.
    let mu = members
        .iter()
        .map(|&i| c64::new(out[i].re, out[i].im))
        .sum::<c64>()
        / k as f64;
    let radius = members
        .iter()
        .map(|&i| (c64::new(out[i].re, out[i].im) - mu).norm())
        .fold(0.0, f64::max);
    let a_norm = frobenius(a);
    let nudge = 1e-8 * (a_norm + mu.norm()) + radius * 1e-3;
    let shift = mu + c64::new(nudge, nudge);
    let ac = Mat::<c64>::from_fn(dim, dim, |i, j| c64::new(a[(i, j)], 0.0));
    let shifted = Mat::<c64>::from_fn(dim, dim, |i, j| {
        ac[(i, j)] - if i == j { shift } else { c64::new(0.0, 0.0) }
    });
    let lu = shifted.partial_piv_lu();
    let mut rng = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((rng >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut start = |right: bool| {
        Mat::<c64>::from_fn(dim, k, |i, j| {
            let (z, w) = &vecs[members[j]];
            (if right { z } else { w })[i] + c64::new(0.1 * next(), 0.1 * next())
        })
    };
    let iterate = |mut x: Mat<c64>, adjoint: bool| -> Option<Mat<c64>> {
        for _ in 0..3 {
            x = if adjoint {
                lu.solve_transpose(&x.conjugate().to_owned())
                    .conjugate()
                    .to_owned()
            } else {
                lu.solve(&x)
            };
            let cols: Vec<Vec<c64>> = (0..k)
                .map(|j| (0..dim).map(|i| x[(i, j)]).collect())
                .collect();
            x = orthonormal(&cols.iter().collect::<Vec<_>>())?;
        }
        Some(x)
    };
    let (x0, y0) = (start(true), start(false));
    let qr = iterate(x0, false);
    let ql = iterate(y0, true);
    let (qr, ql) = (qr?, ql?);
    let aq = &ac * &qr;
    let t = qr.adjoint() * &aq;
    let r = &aq - &qr * &t;
    let r_norm = r.norm_l2();
    let cos = (ql.adjoint() * &qr).singular_values().ok()?;
    let smin = cos.iter().copied().fold(f64::INFINITY, f64::min);
    if smin.is_nan() || smin <= 0.0 {
        return None;
    }
    let delta = (backward + r_norm) / smin;
    // σ_min(T − iωI) > δ for all ω: shift to the cluster's mean frequency; beyond
    // ρ = ‖T'‖ + δ it holds, within it on a grid of spacing h with margin h/2.
    let c = members.iter().map(|&i| out[i].im).sum::<f64>() / k as f64;
    let tp = Mat::<c64>::from_fn(k, k, |i, j| {
        t[(i, j)]
            - if i == j {
                c64::new(0.0, c)
            } else {
                c64::new(0.0, 0.0)
            }
    });
    let rho = tp.norm_l2() + delta;
    let min_re = members
        .iter()
        .map(|&i| out[i].re.abs())
        .fold(f64::INFINITY, f64::min);
    if delta.is_nan() || delta >= min_re {
        return None;
    }
    let f = |w: f64| -> Option<f64> {
        let m = Mat::<c64>::from_fn(k, k, |i, j| {
            tp[(i, j)]
                - if i == j {
                    c64::new(0.0, w)
                } else {
                    c64::new(0.0, 0.0)
                }
        });
        let sv = m.singular_values().ok()?;
        Some(sv.iter().copied().fold(f64::INFINITY, f64::min))
    };
    // Intervals [lo, hi] still to prove: f(mid) − (hi − lo)/2 > δ proves one;
    // otherwise it is halved, down to a width of δ·10⁻³.
    let mut todo = vec![(-rho, rho)];
    let mut evaluations = 0;
    while let Some((lo, hi)) = todo.pop() {
        evaluations += 1;
        if evaluations > MAX_GRID {
            return None;
        }
        let mid = 0.5 * (lo + hi);
        let v = f(mid)?;
        if v - 0.5 * (hi - lo) > delta {
            continue;
        }
        if v <= delta || hi - lo < 1e-3 * delta.max(f64::MIN_POSITIVE) {
            return None;
        }
        todo.push((lo, mid));
        todo.push((mid, hi));
    }
    Some(Group {
        unstable: all_right,
        bound: delta,
        size: k,
    })
}

/// The first-order state matrix A = [[0, I], [-M⁻¹K, -M⁻¹C]] (2n×2n
/// row-major), exposed for tests/benchmarks.
pub fn state_matrix(n: usize, m: &[f64], c: &[f64], k: &[f64]) -> Result<Vec<f64>, EigenError> {
    let a = build_state(n, m, c, k)?;
    let dim = a.nrows();
    let mut out = Vec::with_capacity(dim * dim);
    for i in 0..dim {
        for j in 0..dim {
            out.push(a[(i, j)]);
        }
    }
    Ok(out)
}

/// The state matrix A = [[0, I], [−M⁻¹K, −M⁻¹C]] (faer, column-major) and
/// Skeel's condition number of M (see [`eigenvalues_bounded`]).
pub fn state_with_condition(
    n: usize,
    m: &[f64],
    c: &[f64],
    k: &[f64],
) -> Result<(Mat<f64>, f64), EigenError> {
    build_state_cond(n, m, c, k)
}

/// Every eigenvalue of the real matrix `a` and its right eigenvector, each of
/// unit 2-norm: columns of X with A X ≈ X Λ, in faer's order (a complex pair
/// as two adjacent columns, the second the conjugate of the first). The QR
/// iteration runs on the balanced matrix; the vectors are scaled back to `a`.
pub fn diagonalise(a: &Mat<f64>) -> Result<(Vec<c64>, Mat<c64>), EigenError> {
    let dim = a.nrows();
    let mut b = a.clone();
    let d = balance(&mut b);
    let out = evd_with(&b, false, true)?;
    let u = out.u.ok_or(EigenError::NoConvergence)?;
    let values = pair_values(&out.s_re, &out.s_im)?;
    let mut x = Mat::<c64>::zeros(dim, dim);
    let mut j = 0;
    while j < dim {
        let complex = out.s_im[j] != 0.0;
        for i in 0..dim {
            let im = if complex { u[(i, j + 1)] } else { 0.0 };
            x[(i, j)] = c64::new(u[(i, j)] * d[i], im * d[i]);
            if complex {
                x[(i, j + 1)] = x[(i, j)].conj();
            }
        }
        j += if complex { 2 } else { 1 };
    }
    for j in 0..dim {
        let norm = (0..dim).map(|i| x[(i, j)].norm_sqr()).sum::<f64>().sqrt();
        if !(norm > 0.0 && norm.is_finite()) {
            return Err(EigenError::NoConvergence);
        }
        for i in 0..dim {
            x[(i, j)] /= norm;
        }
    }
    Ok((values.iter().map(|&(re, im)| c64::new(re, im)).collect(), x))
}

/// Total, deterministic order on eigenvalues: `re` then `im`, both by
/// `f64::total_cmp`.
#[doc(hidden)] // public for the unit tests in tests/it
pub fn cmp_value(a: (f64, f64), b: (f64, f64)) -> Ordering {
    a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1))
}

/// Maps `-0.0` to `+0.0` so that `total_cmp` does not split equal values.
fn canon(x: f64) -> f64 {
    if x == 0.0 { 0.0 } else { x }
}

/// Loose backward-error tolerance used only to detect silent
/// non-convergence of the QR iteration (never to reject accurate results).
/// Balances `a` in place by a diagonal similarity D⁻¹AD with powers of two
/// (Parlett and Reinsch; LAPACK's gebal without permutation), so rows and
/// columns of very different scale (stiff axles, stiff interconnections) do not
/// spoil the QR iteration; returns D, with which eigenvectors scale back (z = D z').
fn balance(a: &mut Mat<f64>) -> Vec<f64> {
    let dim = a.nrows();
    let mut d = vec![1.0; dim];
    for _sweep in 0..100 {
        let mut converged = true;
        for i in 0..dim {
            let (mut c, mut r) = (0.0f64, 0.0f64);
            for j in 0..dim {
                if j != i {
                    c += a[(j, i)].abs();
                    r += a[(i, j)].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0f64;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc >= rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * s {
                converged = false;
                d[i] *= f;
                for j in 0..dim {
                    a[(i, j)] /= f;
                    a[(j, i)] *= f;
                }
            }
        }
        if converged {
            break;
        }
    }
    d
}

/// Relative residual ‖Az − sz‖ / ((‖A‖ + |s|)‖z‖) above which an eigenpair is
/// rejected, after refinement. Near-repeated eigenvalues (two identical trucks,
/// four identical wheelsets) can leave faer's eigenvectors with residuals of
/// 1e-7 to 1e-2 while the eigenvalues pass the trace check to rounding; such
/// vectors are refined by inverse iteration first.
const VECTOR_RESIDUAL_TOL: f64 = 1e-8;
/// Residual above which a vector is refined by inverse iteration.
const REFINE_TOL: f64 = 1e-11;

/// Two steps of inverse iteration on (A − sI), with s nudged off the eigenvalue
/// so the factorisation stays regular: refines an eigenvector faer returned
/// inaccurately for a near-repeated eigenvalue.
fn inverse_iteration(
    a: &Mat<f64>,
    a_norm: f64,
    s: (f64, f64),
    z: &[(f64, f64)],
) -> Vec<(f64, f64)> {
    use faer::c64;
    use faer::linalg::solvers::Solve;
    let dim = a.nrows();
    let nudge = 1e-9 * (a_norm + s.0.hypot(s.1));
    let shift = c64::new(s.0 + nudge, s.1 + nudge);
    let m = Mat::<c64>::from_fn(dim, dim, |i, j| {
        c64::new(a[(i, j)], 0.0) - if i == j { shift } else { c64::new(0.0, 0.0) }
    });
    let lu = m.partial_piv_lu();
    let mut x = Mat::<c64>::from_fn(dim, 1, |i, _| c64::new(z[i].0, z[i].1));
    for _ in 0..2 {
        x = lu.solve(&x);
        let norm = (0..dim).map(|i| x[(i, 0)].norm()).fold(0.0, f64::max);
        if !(norm.is_finite() && norm > 0.0) {
            return z.to_vec();
        }
        for i in 0..dim {
            x[(i, 0)] /= norm;
        }
    }
    (0..dim).map(|i| (x[(i, 0)].re, x[(i, 0)].im)).collect()
}

fn residual_tolerance(dim: usize) -> f64 {
    1e3 * f64::EPSILON * (dim as f64).max(1.0)
}

fn frobenius(a: &Mat<f64>) -> f64 {
    let mut s = 0.0;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            s += a[(i, j)] * a[(i, j)];
        }
    }
    s.sqrt()
}

fn make_eigen(n: usize, re: f64, im: f64, z: &[(f64, f64)]) -> Eigen {
    Eigen {
        re,
        im,
        vector: z[..n].to_vec(),
    }
}

/// Rejects an eigenpair `(s, z)` of the state matrix whose residual
/// `‖Az − sz‖` is far beyond rounding level (sign of an unconverged QR).
fn check_pair(
    a: &Mat<f64>,
    a_norm: f64,
    tol: f64,
    s: (f64, f64),
    z: &[(f64, f64)],
) -> Result<(), EigenError> {
    let dim = a.nrows();
    let z_norm = z.iter().map(|&(x, y)| x * x + y * y).sum::<f64>().sqrt();
    if !(z_norm > 0.0 && z_norm.is_finite()) {
        return Err(EigenError::NoConvergence);
    }
    let mut r2 = 0.0;
    for i in 0..dim {
        let (mut rr, mut ri) = (0.0, 0.0);
        for (jj, &(x, y)) in z.iter().enumerate() {
            let aij = a[(i, jj)];
            rr += aij * x;
            ri += aij * y;
        }
        let (x, y) = z[i];
        rr -= s.0 * x - s.1 * y;
        ri -= s.0 * y + s.1 * x;
        r2 += rr * rr + ri * ri;
    }
    let scale = (a_norm + s.0.hypot(s.1)) * z_norm;
    if r2.sqrt() <= tol * scale {
        Ok(())
    } else {
        Err(EigenError::NoConvergence)
    }
}

/// Turns faer's (re, im) diagonals into a list of eigenvalues in faer's
/// order, making the two members of every complex pair exact conjugates.
fn pair_values(s_re: &Diag<f64>, s_im: &Diag<f64>) -> Result<Vec<(f64, f64)>, EigenError> {
    let dim = s_re.dim();
    let mut values = Vec::with_capacity(dim);
    let mut j = 0;
    while j < dim {
        let (re, im) = (s_re[j], s_im[j]);
        if !(re.is_finite() && im.is_finite()) {
            return Err(EigenError::NoConvergence);
        }
        if im == 0.0 {
            values.push((canon(re), 0.0));
            j += 1;
        } else {
            if j + 1 >= dim {
                return Err(EigenError::NoConvergence);
            }
            values.push((canon(re), im));
            values.push((canon(re), -im));
            j += 2;
        }
    }
    Ok(values)
}

/// Raw output of faer's real EVD: eigenvalue parts and, optionally, the real
/// eigenvector matrix (complex pairs packed as adjacent re/im columns).
struct EvdOutput {
    s_re: Diag<f64>,
    s_im: Diag<f64>,
    u: Option<Mat<f64>>,
    /// Left eigenvectors (wᴴA = s wᴴ), packed as `u`; only from [`run_evd_both`].
    left: Option<Mat<f64>>,
}

/// Runs faer's real nonsymmetric EVD (`Par::Seq`, default parameters).
fn run_evd(a: &Mat<f64>, vectors: bool) -> Result<EvdOutput, EigenError> {
    evd_with(a, false, vectors)
}

/// The EVD with left and right eigenvectors (faer's: each from its own
/// back-substitution on the Schur form, so a pair of nearly parallel right
/// vectors of a near-repeated eigenvalue does not spoil the left ones).
fn run_evd_both(a: &Mat<f64>) -> Result<EvdOutput, EigenError> {
    evd_with(a, true, true)
}

fn evd_with(a: &Mat<f64>, left: bool, right: bool) -> Result<EvdOutput, EigenError> {
    let dim = a.nrows();
    let mut s_re = Diag::<f64>::zeros(dim);
    let mut s_im = Diag::<f64>::zeros(dim);
    let new = |on: bool| on.then(|| Mat::<f64>::zeros(dim, dim));
    let (mut ul, mut u) = (new(left), new(right));
    let want = |on: bool| {
        if on {
            ComputeEigenvectors::Yes
        } else {
            ComputeEigenvectors::No
        }
    };
    let mut buf = MemBuffer::new(evd::evd_scratch::<f64>(
        dim,
        want(left),
        want(right),
        Par::Seq,
        Default::default(),
    ));
    evd::evd_real(
        a.as_ref(),
        s_re.as_mut(),
        s_im.as_mut(),
        ul.as_mut().map(|u| u.as_mut()),
        u.as_mut().map(|u| u.as_mut()),
        Par::Seq,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|_| EigenError::NoConvergence)?;
    Ok(EvdOutput {
        s_re,
        s_im,
        u,
        left: ul,
    })
}

fn check_dims(n: usize, m: &[f64], c: &[f64], k: &[f64]) -> Result<(), EigenError> {
    let expected = n.checked_mul(n).ok_or(EigenError::Dimension {
        expected: usize::MAX,
        found: m.len(),
    })?;
    // The 2n×2n state matrix must also be addressable.
    if n.checked_mul(2).and_then(|d| d.checked_mul(d)).is_none() {
        return Err(EigenError::Dimension {
            expected,
            found: m.len(),
        });
    }
    for s in [m, c, k] {
        if s.len() != expected {
            return Err(EigenError::Dimension {
                expected,
                found: s.len(),
            });
        }
    }
    Ok(())
}

/// Validates the inputs and builds `A = [[0, I], [-M⁻¹K, -M⁻¹C]]`.
fn build_state(n: usize, m: &[f64], c: &[f64], k: &[f64]) -> Result<Mat<f64>, EigenError> {
    build_state_cond(n, m, c, k).map(|(a, _)| a)
}

/// [`build_state`], with Skeel's condition number of M, ‖ |M⁻¹| |M| ‖∞: the
/// factor by which solving with M can amplify relative errors (1 for a diagonal M,
/// whatever the spread of its masses; row scaling does not change it).
fn build_state_cond(
    n: usize,
    m: &[f64],
    c: &[f64],
    k: &[f64],
) -> Result<(Mat<f64>, f64), EigenError> {
    check_dims(n, m, c, k)?;
    if !m.iter().chain(c).chain(k).all(|x| x.is_finite()) {
        return Err(EigenError::NonFinite);
    }
    if n == 0 {
        return Ok((Mat::zeros(0, 0), 1.0));
    }

    // LU with partial pivoting of M (faer is column-major; inputs row-major).
    let mut lu = Mat::from_fn(n, n, |i, j| m[i * n + j]);
    let m_norm1 = (0..n)
        .map(|j| (0..n).map(|i| lu[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    if m_norm1 == 0.0 {
        return Err(EigenError::SingularMass);
    }
    let mut perm_fwd = vec![0usize; n];
    let mut perm_bwd = vec![0usize; n];
    let mut lu_buf = MemBuffer::new(lu_factor::lu_in_place_scratch::<usize, f64>(
        n,
        n,
        Par::Seq,
        Default::default(),
    ));
    let (_, perm) = lu_factor::lu_in_place(
        lu.as_mut(),
        &mut perm_fwd,
        &mut perm_bwd,
        Par::Seq,
        MemStack::new(&mut lu_buf),
        Default::default(),
    );
    if (0..n).any(|i| {
        let p = lu[(i, i)];
        p == 0.0 || !p.is_finite()
    }) {
        return Err(EigenError::SingularMass);
    }

    // Solve M [X | Y | Z] = [K | C | I] in one pass; Z = M⁻¹ gives the exact
    // 1-norm condition number, used to reject ill-conditioned mass matrices.
    let mut rhs = Mat::from_fn(n, 3 * n, |i, j| {
        if j < n {
            k[i * n + j]
        } else if j < 2 * n {
            c[i * n + (j - n)]
        } else if j - 2 * n == i {
            1.0
        } else {
            0.0
        }
    });
    let mut solve_buf = MemBuffer::new(lu_solve::solve_in_place_scratch::<usize, f64>(
        n,
        3 * n,
        Par::Seq,
    ));
    // The packed LU is passed for both factors: the unit-lower solve reads
    // only the strict lower triangle and the upper solve only the upper one.
    lu_solve::solve_in_place(
        lu.as_ref(),
        lu.as_ref(),
        perm,
        rhs.as_mut(),
        Par::Seq,
        MemStack::new(&mut solve_buf),
    );
    let inv_norm1 = (2 * n..3 * n)
        .map(|j| (0..n).map(|i| rhs[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let rcond = 1.0 / (m_norm1 * inv_norm1);
    if rcond.is_nan() || rcond < f64::EPSILON {
        return Err(EigenError::SingularMass);
    }
    for j in 0..2 * n {
        for i in 0..n {
            if !rhs[(i, j)].is_finite() {
                return Err(EigenError::NonFinite);
            }
        }
    }

    let skeel = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    rhs[(i, 2 * n + j)].abs() * (0..n).map(|l| m[j * n + l].abs()).sum::<f64>()
                })
                .sum::<f64>()
        })
        .fold(0.0, f64::max);
    let dim = 2 * n;
    let mut a = Mat::<f64>::zeros(dim, dim);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
        for j in 0..n {
            a[(n + i, j)] = -rhs[(i, j)];
            a[(n + i, n + j)] = -rhs[(i, n + j)];
        }
    }
    Ok((a, skeel.max(1.0)))
}
