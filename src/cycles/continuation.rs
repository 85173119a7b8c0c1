//! Pseudo-arclength continuation of periodic orbits in the parameter (Keller;
//! as AUTO): the unknowns X = (orbit, T, p), a predictor along the unit
//! tangent t, X_pred = X + Δs t, and a corrector that solves the collocation
//! equations with ⟨X − X_pred, t⟩ = 0 added, so the branch is followed through
//! folds, where p turns back. The direction after the first step is the
//! secant through the last two points (robust where the branch has a corner,
//! as where a clearance closes; it keeps the orientation). The inner
//! product weighs each state component (`Options::state_weights`, RMS over the
//! orbit), the period and the parameter, so that a step means about the same
//! in each.
//!
//! The branch starts at a Hopf point: the orbit u ≡ 0 at the Hopf parameter
//! and period 2π/ω, with the tangent along the eigen-orbit Re(φ e^{2πiτ}); the
//! first corrector, orthogonal to it, finds a small cycle of the bifurcating
//! family, on whichever side of the Hopf parameter it lies.

use super::VectorField;
use super::collocation::{self, Collocation, Condition, Mesh, Orbit};

/// How the branch is followed.
#[derive(Clone, Debug)]
pub struct Options {
    pub mesh: Mesh,
    /// First, smallest and largest step Δs (in the weighted norm).
    pub step: f64,
    pub min_step: f64,
    pub max_step: f64,
    pub max_points: usize,
    /// The branch stops when p leaves this range.
    pub parameter_range: (f64, f64),
    /// 1/scale² of each state component, of the period and of the parameter.
    pub state_weights: Vec<f64>,
    pub period_weight: f64,
    pub parameter_weight: f64,
    /// Newton's convergence: the corrections relative to the unknowns.
    pub tol: f64,
    pub max_newton: usize,
    /// A multiplier counts as outside the unit circle beyond 1 + this.
    pub multiplier_tol: f64,
}

/// Where a branch starts: a Hopf point (p, ω) with its complex eigenvector
/// φ of the field's Jacobian (J φ = iω φ).
#[derive(Clone, Debug)]
pub struct Start {
    pub parameter: f64,
    pub omega: f64,
    pub vector: Vec<(f64, f64)>,
}

/// One point of a branch.
#[derive(Clone, Debug)]
pub struct Point {
    pub orbit: Orbit,
    /// Floquet multipliers, largest modulus first.
    pub multipliers: Vec<(f64, f64)>,
    pub stable: bool,
    /// Multipliers outside the unit circle (the trivial one not counted).
    pub unstable_multipliers: usize,
    pub newton_iterations: usize,
    /// The parameter's direction along the branch turned between the
    /// previous point and this one (a fold of cycles).
    pub fold: bool,
    /// At a fold: the parameter's extremum on the parabola through this point
    /// and the two before it (against arclength), the fold's estimate.
    pub fold_parameter: Option<f64>,
    /// The collocation residual at the point (per unit of τ).
    pub residual: f64,
}

/// A followed branch and why it ended.
#[derive(Clone, Debug)]
pub struct Branch {
    pub points: Vec<Point>,
    pub end: String,
}

/// A change of a branch's stability between two consecutive points: a
/// Floquet multiplier crossing the unit circle ([`Branch::stability_changes`]).
#[derive(Clone, Debug)]
pub struct Change {
    /// The points on either side, by index (the second the later along the
    /// branch).
    pub between: (usize, usize),
    /// Where the crossing multiplier's modulus is 1: its logarithm
    /// interpolated linearly in the parameter between the two points (exact
    /// where ln|μ| is linear in it; otherwise good to the step).
    pub parameter: f64,
    pub crossing: collocation::Crossing,
    /// The branch turns at one of the two points or the next (a fold flag):
    /// a crossing through +1 there is the fold's.
    pub fold: bool,
    /// Stability (fewer multipliers outside) gained along the branch.
    pub gains: bool,
}

impl Branch {
    /// Every change in the number of multipliers outside the unit circle
    /// between consecutive points, with the crossing multiplier's kind: on
    /// the side with more outside, the one nearest the circle of those
    /// counted (the points' `unstable_multipliers`), matched on the other
    /// side to the non-trivial multiplier nearest it.
    pub fn stability_changes(&self) -> Vec<Change> {
        let pts = &self.points;
        let mut out = Vec::new();
        for i in 1..pts.len() {
            let (a, b) = (&pts[i - 1], &pts[i]);
            if a.unstable_multipliers == b.unstable_multipliers {
                continue;
            }
            let gains = b.unstable_multipliers < a.unstable_multipliers;
            let (more, less) = if gains { (a, b) } else { (b, a) };
            let mut outside: Vec<(f64, f64)> = collocation::nontrivial(&more.multipliers)
                .filter(|z| z.0.hypot(z.1) > 1.0)
                .collect();
            outside.sort_by(|x, y| y.0.hypot(y.1).total_cmp(&x.0.hypot(x.1)));
            let Some(&z) = outside.get(more.unstable_multipliers.saturating_sub(1)) else {
                continue;
            };
            let w = collocation::nontrivial(&less.multipliers)
                .min_by(|x, y| {
                    (x.0 - z.0)
                        .hypot(x.1 - z.1)
                        .total_cmp(&(y.0 - z.0).hypot(y.1 - z.1))
                })
                .unwrap_or(z);
            let (lz, lw) = (z.0.hypot(z.1).ln(), w.0.hypot(w.1).ln());
            let (pz, pw) = (more.orbit.parameter, less.orbit.parameter);
            let parameter = if lz > lw {
                (pz + (pw - pz) * lz / (lz - lw)).clamp(pz.min(pw), pz.max(pw))
            } else {
                0.5 * (pz + pw)
            };
            let fold = (i - 1..=(i + 1).min(pts.len() - 1)).any(|k| pts[k].fold);
            out.push(Change {
                between: (i - 1, i),
                parameter,
                crossing: collocation::crossing(z),
                fold,
                gains,
            });
        }
        out
    }
}

struct Tangent {
    u: Vec<f64>,
    t: f64,
    p: f64,
}

fn dot(o: &Options, w: &[f64], a: (&[f64], f64, f64), b: (&[f64], f64, f64)) -> f64 {
    let d = o.state_weights.len();
    let mut s = 0.0;
    for (k, wk) in w.iter().enumerate() {
        for i in 0..d {
            s += wk * o.state_weights[i] * a.0[k * d + i] * b.0[k * d + i];
        }
    }
    s + o.period_weight * a.1 * b.1 + o.parameter_weight * a.2 * b.2
}

fn phase_condition(orbit: &Orbit, reference_derivative: &[f64], w: &[f64]) -> Condition {
    let d = orbit.dim;
    let mut nodes = vec![0.0; orbit.nodes.len()];
    let mut rhs = 0.0;
    for (k, wk) in w.iter().enumerate() {
        for i in 0..d {
            let c = wk * reference_derivative[k * d + i];
            nodes[k * d + i] = c;
            rhs -= c * orbit.nodes[k * d + i];
        }
    }
    Condition {
        nodes,
        period: 0.0,
        parameter: 0.0,
        rhs,
    }
}

fn along(o: &Options, w: &[f64], t: &Tangent, rhs: f64) -> Condition {
    let d = o.state_weights.len();
    let mut nodes = vec![0.0; t.u.len()];
    for (k, wk) in w.iter().enumerate() {
        for i in 0..d {
            nodes[k * d + i] = wk * o.state_weights[i] * t.u[k * d + i];
        }
    }
    Condition {
        nodes,
        period: o.period_weight * t.t,
        parameter: o.parameter_weight * t.p,
        rhs,
    }
}

/// Newton's method from `pred` with the arclength condition along `t`
/// through `pred`; the converged orbit, its linearisation and the iterations.
fn correct(
    coll: &Collocation,
    field: &dyn VectorField,
    o: &Options,
    pred: &Orbit,
    t: &Tangent,
    reference_derivative: &[f64],
) -> Option<(Orbit, collocation::Linear, usize)> {
    let w = pred.weights();
    let mut x = pred.clone();
    for it in 1..=o.max_newton {
        let lin = coll.linearise(field, &x)?;
        let phase = phase_condition(&x, reference_derivative, &w);
        let off: Vec<f64> = x
            .nodes
            .iter()
            .zip(&pred.nodes)
            .map(|(a, b)| a - b)
            .collect();
        let g = dot(
            o,
            &w,
            (&off, x.period - pred.period, x.parameter - pred.parameter),
            (&t.u, t.t, t.p),
        );
        let extra = along(o, &w, t, -g);
        let (du, dt, dp) = lin.solve(&x, &phase, &extra, 1.0)?;
        let scale = x.nodes.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let step = du.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for (a, b) in x.nodes.iter_mut().zip(&du) {
            *a += b;
        }
        x.period += dt;
        x.parameter += dp;
        if !(x.period > 0.0 && x.period.is_finite() && x.parameter.is_finite()) {
            return None;
        }
        if step <= o.tol * (scale + 1e-12)
            && dt.abs() <= o.tol * x.period
            && dp.abs() <= o.tol * (1.0 + x.parameter.abs())
        {
            let lin = coll.linearise(field, &x)?;
            return Some((x, lin, it));
        }
    }
    None
}

/// Follows the branch of cycles born at `start` until it leaves the
/// parameter range, `stop` says so, the step falls below the smallest, or
/// `max_points` points.
pub fn from_hopf(
    field: &dyn VectorField,
    start: &Start,
    o: &Options,
    stop: &dyn Fn(&Orbit) -> bool,
) -> Branch {
    let d = field.dim();
    let mesh = o.mesh;
    let p_nodes = mesh.nodes();
    let x = Orbit {
        mesh,
        dim: d,
        nodes: vec![0.0; p_nodes * d],
        period: 2.0 * std::f64::consts::PI / start.omega,
        parameter: start.parameter,
    };
    let mut eigen = x.clone();
    for k in 0..p_nodes {
        let th = 2.0 * std::f64::consts::PI * x.tau(k);
        let (c, s) = (th.cos(), th.sin());
        for i in 0..d {
            let (re, im) = start.vector[i];
            eigen.nodes[k * d + i] = re * c - im * s;
        }
    }
    let w = x.weights();
    let norm = dot(o, &w, (&eigen.nodes, 0.0, 0.0), (&eigen.nodes, 0.0, 0.0)).sqrt();
    let t = Tangent {
        u: eigen.nodes.iter().map(|v| v / norm).collect(),
        t: 0.0,
        p: 0.0,
    };
    let reference = eigen.derivative();
    let track = vec![(0.0, start.parameter)];
    follow(field, o, stop, x, t, reference, Vec::new(), track, o.step)
}

/// Follows the branch through `guess` (an orbit near one at its parameter)
/// towards increasing parameter (`direction` > 0) or decreasing: the orbit
/// at the guess's parameter by Newton's method ([`orbit_at`]), a second
/// one a step of the parameter on (the step `Options::step` of the weighted
/// norm, all in the parameter), and from the secant through the two the
/// pseudo-arclength continuation of [`from_hopf`]. None when the first orbit
/// does not converge; the branch starts with the two orbits.
pub fn from_orbit(
    field: &dyn VectorField,
    guess: &Orbit,
    direction: f64,
    o: &Options,
    stop: &dyn Fn(&Orbit) -> bool,
) -> Option<Branch> {
    let coll = Collocation::new(guess.mesh);
    let point = |x: Orbit| -> Option<Point> {
        let lin = coll.linearise(field, &x)?;
        let mult = collocation::multipliers(&lin.monodromy(x.mesh.nodes()), x.dim);
        let (stable, outside) = collocation::stability(&mult, o.multiplier_tol);
        Some(Point {
            orbit: x,
            multipliers: mult,
            stable,
            unstable_multipliers: outside,
            newton_iterations: 0,
            fold: false,
            fold_parameter: None,
            residual: lin.residual,
        })
    };
    let (x0, _) = orbit_at(field, guess, o.tol, o.max_newton)?;
    let mut dp = direction.signum() * o.step / o.parameter_weight.sqrt();
    let mut second = None;
    for _ in 0..8 {
        let mut g = x0.clone();
        g.parameter += dp;
        if let Some((x1, _)) = orbit_at(field, &g, o.tol, o.max_newton) {
            second = Some(x1);
            break;
        }
        dp *= 0.5;
    }
    let first = point(x0.clone())?;
    let Some(x1) = second else {
        return Some(Branch {
            points: vec![first],
            end: "no orbit a step of the parameter on".into(),
        });
    };
    let w = x1.weights();
    let off: Vec<f64> = x1.nodes.iter().zip(&x0.nodes).map(|(a, b)| a - b).collect();
    let (dt, dpp) = (x1.period - x0.period, x1.parameter - x0.parameter);
    let len = dot(o, &w, (&off, dt, dpp), (&off, dt, dpp)).sqrt();
    let t = Tangent {
        u: off.iter().map(|v| v / len).collect(),
        t: dt / len,
        p: dpp / len,
    };
    let track = vec![(0.0, x0.parameter), (len, x1.parameter)];
    let reference = x1.derivative();
    let second = point(x1.clone())?;
    Some(follow(
        field,
        o,
        stop,
        x1,
        t,
        reference,
        vec![first, second],
        track,
        o.step,
    ))
}

/// The continuation from the last orbit `x` along `t`, appending to
/// `points`; `track` holds the (arclength, parameter) of the last points.
#[allow(clippy::too_many_arguments)]
fn follow(
    field: &dyn VectorField,
    o: &Options,
    stop: &dyn Fn(&Orbit) -> bool,
    mut x: Orbit,
    mut t: Tangent,
    mut reference: Vec<f64>,
    mut points: Vec<Point>,
    mut track: Vec<(f64, f64)>,
    mut step: f64,
) -> Branch {
    let d = field.dim();
    let mesh = x.mesh;
    let p_nodes = mesh.nodes();
    let coll = Collocation::new(mesh);
    let w = x.weights();
    let mut arclength = track.last().map_or(0.0, |t| t.0);
    let end;
    loop {
        if points.len() >= o.max_points {
            end = format!("{} points, the most asked for", o.max_points);
            break;
        }
        let mut pred = x.clone();
        for (a, b) in pred.nodes.iter_mut().zip(&t.u) {
            *a += step * b;
        }
        pred.period += step * t.t;
        pred.parameter += step * t.p;
        let Some((y, lin, iterations)) = correct(&coll, field, o, &pred, &t, &reference) else {
            step *= 0.5;
            if step < o.min_step {
                end = "the corrector did not converge at the smallest step".into();
                break;
            }
            continue;
        };
        // The secant from the last point: a kink of the branch (a clearance
        // closing) turns it without a tangent at the kink to solve for.
        let off: Vec<f64> = y.nodes.iter().zip(&x.nodes).map(|(a, b)| a - b).collect();
        let (dt, dp) = (y.period - x.period, y.parameter - x.parameter);
        let len = dot(o, &w, (&off, dt, dp), (&off, dt, dp)).sqrt();
        if !(len > 0.0 && len.is_finite()) {
            end = "the corrector returned to the last point".into();
            break;
        }
        let t_new = Tangent {
            u: off.iter().map(|v| v / len).collect(),
            t: dt / len,
            p: dp / len,
        };
        let mult = collocation::multipliers(&lin.monodromy(p_nodes), d);
        let (stable, outside) = collocation::stability(&mult, o.multiplier_tol);
        let fold = !points.is_empty() && t_new.p * t.p < 0.0;
        arclength += len;
        track.push((arclength, y.parameter));
        if track.len() > 3 {
            track.remove(0);
        }
        let fold_parameter = if fold && track.len() == 3 {
            parabola_extremum(&track)
        } else {
            None
        };
        let (lo, hi) = o.parameter_range;
        let outside_range = y.parameter < lo || y.parameter > hi;
        let stopped = stop(&y);
        points.push(Point {
            orbit: y.clone(),
            multipliers: mult,
            stable,
            unstable_multipliers: outside,
            newton_iterations: iterations,
            fold,
            fold_parameter,
            residual: lin.residual,
        });
        if outside_range {
            end = "the branch left the parameter range".into();
            break;
        }
        if stopped {
            end = "the amplitude limit was reached".into();
            break;
        }
        reference = y.derivative();
        x = y;
        t = t_new;
        if iterations <= 3 {
            step = (step * 1.5).min(o.max_step);
        } else if iterations >= 6 {
            step = (step * 0.6).max(o.min_step);
        }
    }
    Branch { points, end }
}

/// The extremum of the parabola through three (s, p) points, if it has one
/// between the first and the last.
fn parabola_extremum(pts: &[(f64, f64)]) -> Option<f64> {
    let [(s0, p0), (s1, p1), (s2, p2)] = [pts[0], pts[1], pts[2]];
    let d01 = (p1 - p0) / (s1 - s0);
    let d12 = (p2 - p1) / (s2 - s1);
    let a = (d12 - d01) / (s2 - s0);
    if a == 0.0 || !a.is_finite() {
        return None;
    }
    // p(s) = p1 + b (s − s1) + a (s − s1)², b the slope at s1.
    let b = d01 + a * (s1 - s0);
    let s_star = s1 - b / (2.0 * a);
    (s_star >= s0 && s_star <= s2).then(|| p1 + b * (s_star - s1) + a * (s_star - s1).powi(2))
}

/// Newton's method on one orbit at a fixed parameter (period and orbit
/// unknown), from `guess`, with the phase condition against the guess; the
/// converged orbit and its multipliers.
pub fn orbit_at(
    field: &dyn VectorField,
    guess: &Orbit,
    tol: f64,
    max_newton: usize,
) -> Option<(Orbit, Vec<(f64, f64)>)> {
    let coll = Collocation::new(guess.mesh);
    let w = guess.weights();
    let reference = guess.derivative();
    let mut x = guess.clone();
    for _ in 0..max_newton {
        let lin = coll.linearise(field, &x)?;
        let phase = phase_condition(&x, &reference, &w);
        let fixed = Condition {
            nodes: vec![0.0; x.nodes.len()],
            period: 0.0,
            parameter: 1.0,
            rhs: 0.0,
        };
        let (du, dt, _) = lin.solve(&x, &phase, &fixed, 1.0)?;
        let scale = x.nodes.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let step = du.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        for (a, b) in x.nodes.iter_mut().zip(&du) {
            *a += b;
        }
        x.period += dt;
        if step <= tol * (scale + 1e-12) && dt.abs() <= tol * x.period {
            let lin = coll.linearise(field, &x)?;
            let m = collocation::multipliers(&lin.monodromy(x.mesh.nodes()), x.dim);
            return Some((x, m));
        }
    }
    None
}

/// The first Hopf point of the equilibrium y = 0 in [lo, hi]: where the
/// rightmost complex pair of the Jacobian ∂F/∂y(0; p) crosses the imaginary
/// axis (into the right half-plane as p rises, or out of it), by a
/// scan of `steps` points and bisection (its eigenvalues by nalgebra), the
/// eigenvector by inverse iteration at iω. None if the rightmost pair does
/// not cross in the range.
pub fn hopf_point(field: &dyn VectorField, lo: f64, hi: f64, steps: usize) -> Option<Start> {
    let d = field.dim();
    let zero = vec![0.0; d];
    let jac = |p: f64| {
        let mut f = vec![0.0; d];
        field.eval(p, &zero, &mut f);
        let (mut jy, mut jp) = (vec![0.0; d * d], vec![0.0; d]);
        field.jacobian(p, &zero, &f, &mut jy, &mut jp);
        jy
    };
    // The rightmost complex eigenvalue (re, im > 0).
    let rightmost = |p: f64| -> Option<(f64, f64)> {
        let j = jac(p);
        nalgebra::DMatrix::from_row_slice(d, d, &j)
            .complex_eigenvalues()
            .iter()
            .filter(|z| z.im > 1e-9 * z.norm())
            .map(|z| (z.re, z.im))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    };
    let mut prev: Option<(f64, (f64, f64))> = None;
    let mut found = None;
    for i in 0..=steps {
        let p = lo + (hi - lo) * i as f64 / steps as f64;
        let Some(s) = rightmost(p) else { continue };
        if let Some((pp, ps)) = prev
            && (ps.0 < 0.0) != (s.0 < 0.0)
        {
            found = Some((pp, p, ps.0 < 0.0));
            break;
        }
        prev = Some((p, s));
    }
    // `stable_first`: the centre is stable at a (the crossing is into the
    // right half-plane as p rises), else unstable at a.
    let (mut a, mut b, stable_first) = found?;
    for _ in 0..60 {
        let mid = 0.5 * (a + b);
        match rightmost(mid) {
            Some(s) if (s.0 < 0.0) == stable_first => a = mid,
            _ => b = mid,
        }
        if b - a <= 1e-10 * b.abs().max(1.0) {
            break;
        }
    }
    let p = 0.5 * (a + b);
    let (_, omega) = rightmost(p)?;
    // Inverse iteration: (J − iωI) x = x_prev, in real form
    // [[J, ωI], [−ωI, J]] (xr, xi).
    let j = jac(p);
    let mut a2 = faer::Mat::<f64>::zeros(2 * d, 2 * d);
    for r in 0..d {
        for c in 0..d {
            a2[(r, c)] = j[r * d + c];
            a2[(d + r, d + c)] = j[r * d + c];
        }
        a2[(r, d + r)] = omega;
        a2[(d + r, r)] = -omega;
    }
    let lu = a2.partial_piv_lu();
    let mut x = faer::Mat::<f64>::from_fn(2 * d, 1, |r, _| 1.0 / (1.0 + r as f64));
    for _ in 0..4 {
        use faer::linalg::solvers::Solve;
        x = lu.solve(&x);
        let n = (0..2 * d)
            .map(|r| x[(r, 0)] * x[(r, 0)])
            .sum::<f64>()
            .sqrt();
        if !(n > 0.0 && n.is_finite()) {
            return None;
        }
        for r in 0..2 * d {
            x[(r, 0)] /= n;
        }
    }
    Some(Start {
        parameter: p,
        omega,
        vector: (0..d).map(|r| (x[(r, 0)], x[(d + r, 0)])).collect(),
    })
}
