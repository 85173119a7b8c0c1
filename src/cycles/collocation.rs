//! Orthogonal collocation of periodic orbits (de Boor and Swartz; the
//! discretisation of AUTO, Doedel et al.). Time is scaled by the unknown
//! period T, τ = t/T ∈ [0, 1]; the mesh has N equal intervals, on each the
//! orbit is the polynomial of degree m through m + 1 equally spaced nodes
//! (adjacent intervals share their end node: P = N m + 1 nodes in all), and
//! the equations are
//!
//! ```text
//! u'(z) − T F(u(z); p) = 0   at the m Gauss–Legendre points z of each interval
//! u(1) − u(0) = 0            periodicity
//! ∫₀¹ ⟨u, u_ref'⟩ dτ = 0      phase (u_ref: a reference orbit)
//! one more scalar condition  (p fixed, or pseudo-arclength)
//! ```
//!
//! Newton's method solves them. The linear system has the block structure of
//! a boundary value problem: the m interior-and-end nodes of an interval are
//! condensed onto the interval's first node (an m d × m d solve per interval),
//! so that every node's correction is an affine function of the first node's,
//! δT and δp; what remains is a (d + 2)-square system. The product of the
//! intervals' transfer matrices is the collocation's monodromy matrix, whose
//! eigenvalues are the Floquet multipliers (one of them 1: the shift along
//! the orbit). The condensation is sequential (as in multiple shooting), so a
//! strongly unstable orbit (a multiplier of 1e12, say) loses accuracy; the
//! vehicles' orbits have fast decaying modes (small multipliers) and few
//! unstable ones.
//!
//! The Jacobian of F is the field's ([`VectorField::jacobian`]: forward
//! differences unless the field gives it exactly).

use faer::Mat;
use faer::linalg::solvers::Solve;

use super::VectorField;

/// The mesh: N intervals, polynomials of degree m (m Gauss points each).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mesh {
    pub intervals: usize,
    pub degree: usize,
}

impl Mesh {
    /// The number of nodes, N m + 1.
    pub fn nodes(&self) -> usize {
        self.intervals * self.degree + 1
    }
}

/// A periodic orbit on a mesh: the node values (P × d, row-major), the period
/// and the parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Orbit {
    pub mesh: Mesh,
    pub dim: usize,
    pub nodes: Vec<f64>,
    pub period: f64,
    pub parameter: f64,
}

impl Orbit {
    /// Node `k`'s state.
    pub fn node(&self, k: usize) -> &[f64] {
        &self.nodes[k * self.dim..(k + 1) * self.dim]
    }
    /// Half the peak-to-peak excursion of component `i`: the collocation
    /// polynomials sampled at [`AMPLITUDE_SAMPLES`] points per interval.
    pub fn amplitude(&self, i: usize) -> f64 {
        let mut c = vec![0.0; i + 1];
        c[i] = 1.0;
        self.amplitude_along(&c)
    }
    /// Half the peak-to-peak excursion of the linear measure Σ_i c_i u_i (c
    /// over the first `c.len()` components), sampled as [`Orbit::amplitude`].
    pub fn amplitude_along(&self, c: &[f64]) -> f64 {
        let m = self.mesh.degree;
        let at: Vec<f64> = self
            .nodes
            .chunks_exact(self.dim)
            .map(|u| c.iter().zip(u).map(|(a, b)| a * b).sum())
            .collect();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for s in 0..AMPLITUDE_SAMPLES {
            let (l, _) = lagrange(m, s as f64 / AMPLITUDE_SAMPLES as f64);
            for j in 0..self.mesh.intervals {
                let x: f64 = (0..=m).map(|k| l[k] * at[j * m + k]).sum();
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        0.5 * (hi - lo)
    }
    /// The node times τ_k = k/(N m).
    pub fn tau(&self, k: usize) -> f64 {
        k as f64 / (self.mesh.nodes() - 1) as f64
    }
    /// The derivative du/dτ at every node (periodic central differences over
    /// the nodes; for the phase condition, where any transversal reference
    /// serves).
    pub fn derivative(&self) -> Vec<f64> {
        let (d, p) = (self.dim, self.mesh.nodes());
        let h = 1.0 / (p - 1) as f64;
        let mut out = vec![0.0; p * d];
        for k in 0..p {
            // Node P − 1 is node 0 again.
            let prev = if k == 0 { p - 2 } else { k - 1 };
            let next = if k == p - 1 { 1 } else { k + 1 };
            for i in 0..d {
                out[k * d + i] = (self.nodes[next * d + i] - self.nodes[prev * d + i]) / (2.0 * h);
            }
        }
        out
    }
    /// The trapezoidal weights of the nodes over [0, 1].
    pub fn weights(&self) -> Vec<f64> {
        let p = self.mesh.nodes();
        let h = 1.0 / (p - 1) as f64;
        (0..p)
            .map(|k| if k == 0 || k == p - 1 { 0.5 * h } else { h })
            .collect()
    }
}

/// The points per mesh interval at which [`Orbit::amplitude`] samples the orbit.
pub const AMPLITUDE_SAMPLES: usize = 16;

/// The m Gauss–Legendre points on (0, 1), by Newton's method on P_m.
pub fn gauss_points(m: usize) -> Vec<f64> {
    (0..m)
        .map(|i| {
            // Chebyshev-like first guess of the i-th root on (−1, 1).
            let mut x = -(std::f64::consts::PI * (i as f64 + 0.75) / (m as f64 + 0.5)).cos();
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=m {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let (pm, pm1) = if m == 1 { (x, 1.0) } else { (p1, p0) };
                let dp = m as f64 * (x * pm - pm1) / (x * x - 1.0);
                let dx = pm / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            0.5 * (x + 1.0)
        })
        .collect()
}

/// The Lagrange basis through s_i = i/m (i = 0..m) and its derivative, at `s`.
fn lagrange(m: usize, s: f64) -> (Vec<f64>, Vec<f64>) {
    let nodes: Vec<f64> = (0..=m).map(|i| i as f64 / m as f64).collect();
    let mut l = vec![0.0; m + 1];
    let mut dl = vec![0.0; m + 1];
    for i in 0..=m {
        let mut prod = 1.0;
        for j in 0..=m {
            if j != i {
                prod *= (s - nodes[j]) / (nodes[i] - nodes[j]);
            }
        }
        l[i] = prod;
        let mut sum = 0.0;
        for k in 0..=m {
            if k == i {
                continue;
            }
            let mut prod = 1.0 / (nodes[i] - nodes[k]);
            for j in 0..=m {
                if j != i && j != k {
                    prod *= (s - nodes[j]) / (nodes[i] - nodes[j]);
                }
            }
            sum += prod;
        }
        dl[i] = sum;
    }
    (l, dl)
}

/// A linear condition on a correction: Σ_k ⟨c_k, δu_k⟩ + c_T δT + c_p δp = rhs.
#[derive(Clone, Debug)]
pub struct Condition {
    /// P × d, row-major.
    pub nodes: Vec<f64>,
    pub period: f64,
    pub parameter: f64,
    pub rhs: f64,
}

/// The linearisation of the collocation equations at an orbit, condensed:
/// each node's correction as an affine map of (δu_0, δT, δp) (d × (d + 3)
/// each, the last column the constant part), and the residual's size.
pub struct Linear {
    dim: usize,
    /// P blocks of d × (d + 3), row-major.
    g: Vec<f64>,
    /// The largest collocation residual (per unit of τ).
    pub residual: f64,
}

impl Linear {
    fn block(&self, k: usize) -> &[f64] {
        let w = self.dim * (self.dim + 3);
        &self.g[k * w..(k + 1) * w]
    }

    /// The monodromy matrix (d × d, row-major): δu(1) in terms of δu(0), at
    /// fixed period and parameter.
    pub fn monodromy(&self, nodes: usize) -> Vec<f64> {
        let d = self.dim;
        let b = self.block(nodes - 1);
        let mut out = vec![0.0; d * d];
        for i in 0..d {
            for j in 0..d {
                out[i * d + j] = b[i * (d + 3) + j];
            }
        }
        out
    }

    /// The correction of every node, δT and δp from the periodicity, the phase
    /// condition and `extra`, with the residuals' constant parts scaled by
    /// `constant` (1 for a Newton step, 0 for a tangent).
    pub fn solve(
        &self,
        orbit: &Orbit,
        phase: &Condition,
        extra: &Condition,
        constant: f64,
    ) -> Option<(Vec<f64>, f64, f64)> {
        let d = self.dim;
        let p = orbit.mesh.nodes();
        let w = d + 3;
        let dim = d + 2;
        let mut a = Mat::<f64>::zeros(dim, dim);
        let mut r = Mat::<f64>::zeros(dim, 1);
        let last = self.block(p - 1);
        for i in 0..d {
            for j in 0..d + 2 {
                a[(i, j)] = last[i * w + j];
            }
            a[(i, i)] -= 1.0;
            r[(i, 0)] =
                -constant * (orbit.nodes[(p - 1) * d + i] - orbit.nodes[i] + last[i * w + d + 2]);
        }
        for (row, c) in [(d, phase), (d + 1, extra)] {
            let mut konst = 0.0;
            for k in 0..p {
                let b = self.block(k);
                for i in 0..d {
                    let ck = c.nodes[k * d + i];
                    if ck == 0.0 {
                        continue;
                    }
                    for j in 0..d + 2 {
                        a[(row, j)] += ck * b[i * w + j];
                    }
                    konst += ck * b[i * w + d + 2];
                }
            }
            a[(row, d)] += c.period;
            a[(row, d + 1)] += c.parameter;
            r[(row, 0)] = c.rhs - constant * konst;
        }
        let x = a.partial_piv_lu().solve(&r);
        if !(0..dim).all(|i| x[(i, 0)].is_finite()) {
            return None;
        }
        let xi: Vec<f64> = (0..dim).map(|i| x[(i, 0)]).collect();
        let mut du = vec![0.0; p * d];
        for k in 0..p {
            let b = self.block(k);
            for i in 0..d {
                let mut s = constant * b[i * w + d + 2];
                for j in 0..dim {
                    s += b[i * w + j] * xi[j];
                }
                du[k * d + i] = s;
            }
        }
        Some((du, xi[d], xi[d + 1]))
    }
}

/// The collocation equations' coefficients for a mesh.
pub struct Collocation {
    pub mesh: Mesh,
    /// a[l][i] = N L_i'(z_l), b[l][i] = L_i(z_l).
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
}

impl Collocation {
    pub fn new(mesh: Mesh) -> Collocation {
        let n = mesh.intervals as f64;
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for z in gauss_points(mesh.degree) {
            let (l, dl) = lagrange(mesh.degree, z);
            a.push(dl.iter().map(|x| x * n).collect());
            b.push(l);
        }
        Collocation { mesh, a, b }
    }

    /// The linearised, condensed equations at `orbit`.
    pub fn linearise(&self, field: &dyn VectorField, orbit: &Orbit) -> Option<Linear> {
        let d = orbit.dim;
        let m = self.mesh.degree;
        let w = d + 3;
        let p = self.mesh.nodes();
        let big_t = orbit.period;
        let mut g = vec![0.0; p * d * w];
        for i in 0..d {
            g[i * w + i] = 1.0;
        }
        let mut residual: f64 = 0.0;
        let (mut y, mut f) = (vec![0.0; d], vec![0.0; d]);
        let (mut jy, mut jp) = (vec![0.0; d * d], vec![0.0; d]);
        for j in 0..self.mesh.intervals {
            let first = j * m;
            // Local unknowns: nodes first+1 ..= first+m; rows: m Gauss points.
            let md = m * d;
            let mut a = Mat::<f64>::zeros(md, md);
            let mut rhs = Mat::<f64>::zeros(md, w);
            for l in 0..m {
                y.iter_mut().for_each(|x| *x = 0.0);
                for i in 0..=m {
                    let u = orbit.node(first + i);
                    for c in 0..d {
                        y[c] += self.b[l][i] * u[c];
                    }
                }
                field.eval(orbit.parameter, &y, &mut f);
                field.jacobian(orbit.parameter, &y, &f, &mut jy, &mut jp);
                for c in 0..d {
                    // R = Σ a_i u_i − T F
                    let mut res = -big_t * f[c];
                    for i in 0..=m {
                        res += self.a[l][i] * orbit.nodes[(first + i) * d + c];
                    }
                    residual = residual.max(res.abs());
                    let row = l * d + c;
                    // ∂R/∂u_i = a_i I − T b_i J
                    for i in 0..=m {
                        for cc in 0..d {
                            let mut v = -big_t * self.b[l][i] * jy[c * d + cc];
                            if cc == c {
                                v += self.a[l][i];
                            }
                            if i == 0 {
                                rhs[(row, cc)] = -v;
                            } else {
                                a[(row, (i - 1) * d + cc)] = v;
                            }
                        }
                    }
                    rhs[(row, d)] = f[c];
                    rhs[(row, d + 1)] = big_t * jp[c];
                    rhs[(row, d + 2)] = -res;
                }
            }
            let x = a.partial_piv_lu().solve(&rhs);
            // G_i = X_i G_0 + E_i.
            let g0: Vec<f64> = g[first * d * w..(first + 1) * d * w].to_vec();
            for i in 1..=m {
                let node = first + i;
                for r in 0..d {
                    let xr = (i - 1) * d + r;
                    for col in 0..w {
                        let mut s = 0.0;
                        for c in 0..d {
                            s += x[(xr, c)] * g0[c * w + col];
                        }
                        if col >= d {
                            s += x[(xr, col)];
                        }
                        g[node * d * w + r * w + col] = s;
                    }
                }
            }
        }
        if !g.iter().all(|x| x.is_finite()) {
            return None;
        }
        Some(Linear {
            dim: d,
            g,
            residual,
        })
    }
}

/// The orbit's Floquet multipliers (re, im), from the monodromy matrix,
/// largest modulus first.
pub fn multipliers(monodromy: &[f64], d: usize) -> Vec<(f64, f64)> {
    let mat = nalgebra::DMatrix::from_row_slice(d, d, monodromy);
    let mut out: Vec<(f64, f64)> = mat
        .complex_eigenvalues()
        .iter()
        .map(|z| (z.re, z.im))
        .collect();
    out.sort_by(|a, b| b.0.hypot(b.1).total_cmp(&a.0.hypot(a.1)));
    out
}

/// The index of the trivial multiplier (the one nearest 1: the orbit's own
/// direction, exactly 1 for an exact cycle).
pub fn trivial(mult: &[(f64, f64)]) -> Option<usize> {
    mult.iter()
        .enumerate()
        .min_by(|a, b| ((a.1.0 - 1.0).hypot(a.1.1)).total_cmp(&(b.1.0 - 1.0).hypot(b.1.1)))
        .map(|x| x.0)
}

/// The non-trivial multipliers, in the order given (largest modulus first
/// from [`multipliers`]).
pub fn nontrivial(mult: &[(f64, f64)]) -> impl Iterator<Item = (f64, f64)> + '_ {
    let t = trivial(mult);
    mult.iter()
        .enumerate()
        .filter(move |(i, _)| Some(*i) != t)
        .map(|(_, z)| *z)
}

/// Whether an orbit with these multipliers is stable: every multiplier but
/// the one nearest 1 (the trivial one) on or inside the unit circle (within
/// `tol`); also the count of those outside.
pub fn stability(mult: &[(f64, f64)], tol: f64) -> (bool, usize) {
    let outside = nontrivial(mult)
        .filter(|z| z.0.hypot(z.1) > 1.0 + tol)
        .count();
    (outside == 0, outside)
}

/// Where a multiplier crosses the unit circle, which decides the
/// bifurcation of cycles there (Kuznetsov, *Elements of Applied Bifurcation
/// Theory*, 3rd ed., §7.3: the three codimension-one cases of a fixed point
/// of the Poincaré map).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Crossing {
    /// A real multiplier through +1: a fold of cycles where the branch
    /// turns; where it does not, a branch point (a pitchfork: in a
    /// laterally symmetric vehicle, a symmetric cycle giving way to a pair
    /// of asymmetric ones; or a transcritical crossing of branches).
    Plus,
    /// A real multiplier through −1: a period doubling (flip).
    Minus,
    /// A complex pair e^{±iθ}: a torus (Neimark–Sacker) bifurcation, a
    /// second frequency θ/(2π) per period.
    Pair,
}

/// The crossing a multiplier z near the unit circle would make, by its
/// argument: within 1e-3 rad of 0, +1; of π, −1; else a complex pair.
/// (The eigenvalues of a real matrix come out exactly real or in exact
/// conjugate pairs; the margin takes a near-double real pair, split into a
/// complex pair by rounding, as real.)
pub fn crossing(z: (f64, f64)) -> Crossing {
    let arg = z.1.atan2(z.0).abs();
    if arg < 1e-3 {
        Crossing::Plus
    } else if std::f64::consts::PI - arg < 1e-3 {
        Crossing::Minus
    } else {
        Crossing::Pair
    }
}
