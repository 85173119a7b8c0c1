//! Issue 19: exact sensitivities against finite differences, the homogeneous
//! scaling identity, and the optimiser against first-order conditions, a grid
//! search and Figure 4.8's curve.

use railstab::model::params::{self, Values};
use railstab::model::{self, Model};
use railstab::numeric::design::{self, CriticalRates};
use railstab::numeric::hopf;
use railstab::numeric::optimize::{self, Problem, Var};
use railstab::speed::mph_to_fps;

/// The generated terms (`<model>.partials.txt`, what the derivatives are taken
/// of) are the polynomials the compiled kernels evaluate: the same values, to
/// rounding, for every built-in model, variant and set.
#[test]
fn partials_are_the_kernels_polynomials() {
    for m in model::models() {
        let p = m.partials().expect("partials");
        for set in &m.sets {
            let v = params::resolve(m, Some(&set.name), &[]).expect("set");
            let a = p.values(&v.values);
            let b = m.generated_split(&v.values).values;
            for (x, y) in a.iter().zip(&b) {
                assert!(
                    (x - y).abs() <= 1e-13 * x.abs().max(y.abs()),
                    "{} {}: {x} vs {y}",
                    m.name,
                    set.name
                );
            }
        }
    }
}

/// A seeded linear congruential generator in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The crossing speed and ω at `values` by Newton from the critical crossing of `r`.
fn newton_at(m: &Model, values: &[f64], r: &CriticalRates) -> (f64, f64) {
    let c = r.critical();
    let split = m.split(values);
    let p = hopf::newton(&split, r.speed_fps, r.omega, &c.mode.vector).expect("Newton converges");
    (p.speed, p.omega)
}

/// Fourth-order central differences with step h = 1e-5·|p| (for p = 0, the step that moves V_c by
/// 1e-7 of itself by the exact derivative): relative 1e-6 of the derivative, or 1e-8 in
/// elasticity units (p/V_c · dV_c/dp) for parameters whose influence is below that.
fn check_fd(m: &Model, v: &Values, what: &str) -> usize {
    let r = match design::critical_rates(m, v, mph_to_fps(1.0), mph_to_fps(600.0)) {
        Ok(r) => r,
        Err(_) => return 0,
    };
    if r.omega == 0.0 {
        return 0;
    }
    let mut checked = 0;
    for x in &r.rates {
        let Some(rate) = x.rate else { continue };
        let p = x.value;
        let h = if p != 0.0 {
            1e-5 * p.abs()
        } else if rate.speed != 0.0 {
            1e-7 * r.speed_fps / rate.speed.abs()
        } else {
            continue;
        };
        let at = |k: f64| {
            let mut w = v.values.clone();
            w[x.index] = p + k * h;
            newton_at(m, &w, &r)
        };
        let (a2, a1, b1, b2) = (at(-2.0), at(-1.0), at(1.0), at(2.0));
        // The fourth-order central difference (−f(2h) + 8f(h) − 8f(−h) + f(−2h))/12h.
        let fd = (-b2.0 + 8.0 * b1.0 - 8.0 * a1.0 + a2.0) / (12.0 * h);
        let fdw = (-b2.1 + 8.0 * b1.1 - 8.0 * a1.1 + a2.1) / (12.0 * h);
        let scale = if p != 0.0 {
            p.abs() / r.speed_fps
        } else {
            h / r.speed_fps * 1e7
        };
        let err = (fd - rate.speed).abs();
        assert!(
            err <= 1e-6 * rate.speed.abs() || err * scale <= 1e-8,
            "{what}: {} dV/dp {} vs central difference {fd} (h = {h:e})",
            x.name,
            rate.speed
        );
        let errw = (fdw - rate.omega).abs();
        assert!(
            errw <= 1e-6 * rate.omega.abs() || errw * scale * r.speed_fps / r.omega <= 1e-8,
            "{what}: {} dω/dp {} vs central difference {fdw}",
            x.name,
            rate.omega
        );
        checked += 1;
    }
    checked
}

#[test]
fn critical_speed_sensitivities_equal_central_differences() {
    let mut models = 0;
    let mut params = 0;
    for m in model::models().iter().filter(|m| m.variant.is_none()) {
        let nominal = params::resolve(m, None, &[]).expect("first set");
        let n = check_fd(m, &nominal, &format!("{} nominal", m.name));
        if n > 0 {
            models += 1;
        }
        params += n;
        let mut rng = Lcg(19 + m.name.len() as u64);
        for k in 0..2 {
            let mut v = nominal.clone();
            for (i, _) in m.used_parameters() {
                v.values[i] *= 0.9 + 0.2 * rng.next();
            }
            params += check_fd(m, &v, &format!("{} perturbation {k}", m.name));
        }
    }
    assert!(
        models >= 10,
        "only {models} models had a Hopf crossing to check"
    );
    assert!(params > 500, "only {params} derivatives checked");
}

#[test]
fn eigenvalue_sensitivities_equal_central_differences() {
    use railstab::numeric::analysis;
    for (name, set, mph) in [
        ("wheelset_3dof", "table_3_1", 300.0),
        ("half_car_11dof", "rbt", 60.0),
    ] {
        let m = model::find(name).expect("model");
        let v = params::resolve(m, Some(set), &[]).expect("set");
        let fps = mph_to_fps(mph);
        let rates = design::eigenvalue_rates(m, &v, fps).expect("rates");
        let used: Vec<usize> = m.used_parameters().map(|(i, _)| i).collect();
        for mr in rates.iter().take(4) {
            let Some((ds, _)) = &mr.rates else { continue };
            let s = (mr.mode.re, mr.mode.im);
            for (q, &i) in used.iter().enumerate() {
                let p = v.values[i];
                if p == 0.0 {
                    continue;
                }
                let h = 1e-4 * p.abs();
                let at = |x: f64| {
                    let mut w = v.clone();
                    w.values[i] = x;
                    let ms = analysis::modes(m, &w, fps).expect("modes");
                    ms.iter()
                        .map(|md| (md.re, md.im))
                        .min_by(|a, b| {
                            let d = |z: &(f64, f64)| (z.0 - s.0).hypot(z.1 - s.1);
                            d(a).total_cmp(&d(b))
                        })
                        .expect("a mode")
                };
                let (u, d) = (at(p + h), at(p - h));
                let fd = ((u.0 - d.0) / (2.0 * h), (u.1 - d.1) / (2.0 * h));
                let err = (fd.0 - ds[q].re).hypot(fd.1 - ds[q].im);
                let size = ds[q].norm();
                // Relative 1e-6, or 1e-9 of |s| in p·ds/dp for a parameter that barely moves it.
                assert!(
                    err <= 1e-6 * size || err * p.abs() <= 1e-9 * s.0.hypot(s.1).max(1.0) * 10.0,
                    "{name} s = {s:?}: d s/d {} = {} vs central difference {fd:?}",
                    m.parameters[i].name,
                    ds[q]
                );
            }
        }
    }
}

/// Scaling every parameter whose unit holds one power of the force (masses, inertias,
/// stiffnesses, dampings, creep coefficients, loads) by α scales M, C and K by α: the
/// eigenvalues at every speed, so V_c, do not change. Euler's theorem on
/// V_c(α p_F) = V_c(p) at α = 1 gives Σ_F p ∂V_c/∂p = 0: their elasticities sum to zero.
#[test]
fn homogeneous_scaling_identity() {
    for (name, set) in [
        ("half_car_11dof", "rbt"),
        ("vehicle_23dof", "hopper_empty_new"),
    ] {
        let m = model::find(name).expect("model");
        let v = params::resolve(m, Some(set), &[]).expect("set");
        let (lo, hi) = (mph_to_fps(1.0), mph_to_fps(600.0));
        let r = design::critical_rates(m, &v, lo, hi).expect("rates");
        let force: Vec<&design::Rate> = r
            .rates
            .iter()
            .filter(|x| m.parameters[x.index].dim[0] == 1)
            .collect();
        assert!(force.len() > 10);
        let sum: f64 = force
            .iter()
            .map(|x| x.elasticity(r.speed_fps).expect("a derivative"))
            .sum();
        let largest = force
            .iter()
            .map(|x| x.elasticity(r.speed_fps).expect("e").abs())
            .fold(0.0, f64::max);
        assert!(
            sum.abs() <= 1e-9 * largest.max(1.0),
            "{name}: Σ elasticities = {sum:e}"
        );
        let mut scaled = v.clone();
        for x in &force {
            scaled.values[x.index] *= 3.0;
        }
        let r3 = design::critical_rates(m, &scaled, lo, hi).expect("scaled");
        assert!((r3.speed_fps - r.speed_fps).abs() <= 1e-9 * r.speed_fps);
    }
}

fn ratio_var(m: &Model, v: &Values, name: &str, lo: f64, hi: f64) -> Var {
    let i = m.used_index(name).expect("parameter");
    Var {
        index: i,
        name: name.into(),
        lo: lo * v.values[i],
        hi: hi * v.values[i],
        log: true,
    }
}

/// The optimiser on two parameters: the projected gradient below `optimize::PG_TOL`
/// (in elasticity units), and no point of an 11 × 11 log grid over the box higher.
#[test]
fn optimizer_first_order_conditions_and_grid() {
    let m = model::find("half_car_11dof").expect("model");
    let v = params::resolve(m, Some("mft"), &[]).expect("set");
    let vars = vec![
        ratio_var(m, &v, "k_xp", 0.1, 10.0),
        ratio_var(m, &v, "k_theta_w", 0.1, 10.0),
    ];
    let p = Problem {
        model: m,
        values: v.clone(),
        vars: vars.clone(),
        lo_fps: mph_to_fps(1.0),
        hi_fps: mph_to_fps(300.0),
        constraints: Vec::new(),
        robust: None,
    };
    let o = optimize::maximize(&p).expect("optimum");
    assert!(o.converged, "{}", o.stop);
    assert!(o.projected_gradient < optimize::PG_TOL);
    let mut best = 0.0f64;
    for a in 0..11 {
        for b in 0..11 {
            let x: Vec<f64> = [a, b]
                .iter()
                .zip(&vars)
                .map(|(&k, var)| var.lo * (var.hi / var.lo).powf(k as f64 / 10.0))
                .collect();
            if let Ok(e) = p.eval(&x) {
                best = best.max(e.speed_fps);
            }
        }
    }
    assert!(
        o.eval.speed_fps >= best * (1.0 - 1e-9),
        "optimum {} below the grid's best {best}",
        o.eval.speed_fps
    );
}

/// Figure 4.8 (the MFT with k_ZP 100 × nominal, critical speed against k_XP/k_XP0 over
/// 1e-4..100 at 49 points, 8 a decade): the optimum over k_XP is at least the curve's
/// highest point and lies within one grid step (a factor 10^(1/8)) of it.
#[test]
fn figure_4_8_peak_is_the_optimum() {
    let m = model::find("half_car_11dof").expect("model");
    let ov = [params::Override::parse("k_zp=100", true).expect("override")];
    let v = params::resolve(m, Some("mft"), &ov).expect("set");
    let (lo, hi) = (mph_to_fps(1.0), mph_to_fps(200.0));
    let i = m.used_index("k_xp").expect("k_xp");
    let k0 = v.values[i];
    let mut curve = Vec::new();
    for k in 0..49 {
        let r = 10f64.powf(-4.0 + k as f64 / 8.0);
        let mut w = v.clone();
        w.values[i] = r * k0;
        let st = railstab::numeric::analysis::stability(m, &w, lo, hi).expect("stability");
        curve.push((r, st.critical_fps().unwrap_or(hi)));
    }
    let (peak_at, peak) = curve
        .iter()
        .copied()
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let p = Problem {
        model: m,
        values: v.clone(),
        vars: vec![ratio_var(m, &v, "k_xp", 1e-4, 100.0)],
        lo_fps: lo,
        hi_fps: hi,
        constraints: Vec::new(),
        robust: None,
    };
    let o = optimize::maximize(&p).expect("optimum");
    assert!(o.converged, "{}", o.stop);
    let at = o.values[0] / k0;
    assert!(
        o.eval.speed_fps >= peak * (1.0 - 1e-9),
        "{} < {peak}",
        o.eval.speed_fps
    );
    let step = 10f64.powf(1.0 / 8.0);
    assert!(
        at / peak_at < step && peak_at / at < step,
        "optimum at {at}, curve's peak at {peak_at}"
    );
    // The curve's resolution: the optimum exceeds the peak point by less than 1 %.
    assert!(o.eval.speed_fps < peak * 1.01);
}
