//! Limit cycles (issue 17): the collocation and continuation on a vector
//! field whose bifurcation diagram is known in closed form, and the built-in
//! nonlinear wheelset's branch from its Hopf point through the fold at flange
//! contact.

use std::f64::consts::PI;

use railstab::cycles::VectorField;
use railstab::cycles::collocation::{Mesh, stability};
use railstab::cycles::continuation::{self, Options};

/// The subcritical Hopf normal form with a quintic saturation,
/// ṙ = r(μ + r² − r⁴), θ̇ = ω, in Cartesian coordinates, and a decoupled
/// decaying direction ż = −λz. Its cycles: μ = r⁴ − r² (r > 0), a fold at
/// r² = ½, μ = −¼; unstable for r² < ½, stable beyond; the non-trivial
/// multipliers exp(2πr²(2 − 4r²)/ω) and exp(−2πλ/ω).
struct NormalForm {
    omega: f64,
    lambda: f64,
}

impl VectorField for NormalForm {
    fn dim(&self) -> usize {
        3
    }
    fn eval(&self, mu: f64, y: &[f64], out: &mut [f64]) {
        let r2 = y[0] * y[0] + y[1] * y[1];
        let g = mu + r2 - r2 * r2;
        out[0] = g * y[0] - self.omega * y[1];
        out[1] = g * y[1] + self.omega * y[0];
        out[2] = -self.lambda * y[2];
    }
}

fn options() -> Options {
    Options {
        mesh: Mesh {
            intervals: 20,
            degree: 4,
        },
        step: 0.02,
        min_step: 1e-6,
        max_step: 0.05,
        max_points: 400,
        parameter_range: (-1.0, 0.5),
        state_weights: vec![1.0; 3],
        period_weight: 1.0,
        parameter_weight: 1.0,
        tol: 1e-10,
        max_newton: 10,
        multiplier_tol: 1e-6,
    }
}

#[test]
fn normal_form_branch_fold_and_multipliers_are_the_closed_form() {
    let f = NormalForm {
        omega: 2.0,
        lambda: 0.5,
    };
    let start = continuation::hopf_point(&f, -0.5, 0.5, 7).expect("a Hopf point");
    // The Hopf point: μ = 0, ω = 2.
    assert!(start.parameter.abs() < 1e-8, "{}", start.parameter);
    assert!((start.omega - 2.0).abs() < 1e-8, "{}", start.omega);
    let stop = |x: &railstab::cycles::collocation::Orbit| x.amplitude(0) > 1.2;
    let b = continuation::from_hopf(&f, &start, &options(), &stop);
    assert!(b.points.len() > 10, "{}: {}", b.points.len(), b.end);
    // The first Lyapunov coefficient of the normal form is +1 (the r³ term):
    // subcritical, the branch leaves the Hopf point towards μ < 0.
    assert!(b.points[0].orbit.parameter < 0.0);
    let t = 2.0 * PI / f.omega;
    let mut folds = Vec::new();
    for p in &b.points {
        // The cycles are circles: the radius at every node is r, and the
        // polynomials between the nodes keep to it (interpolation error).
        let mu = p.orbit.parameter;
        let r = p.orbit.node(0)[0].hypot(p.orbit.node(0)[1]);
        for k in 0..p.orbit.mesh.nodes() {
            let u = p.orbit.node(k);
            assert!((u[0].hypot(u[1]) - r).abs() < 1e-8 * r, "r {r}");
        }
        assert!((p.orbit.amplitude(0) - r).abs() < 1e-4 * r, "r {r}");
        let r2 = r * r;
        // On the closed-form branch, at the closed-form period.
        assert!((mu - (r2 * r2 - r2)).abs() < 1e-6, "μ {mu} r {r}");
        assert!(
            (p.orbit.period - t).abs() < 1e-6 * t,
            "T {}",
            p.orbit.period
        );
        // Its multipliers (largest first: e^{T g'} where it exceeds 1, or the
        // trivial one).
        let growth = (t * 2.0 * r2 * (1.0 - 2.0 * r2)).exp();
        let decay = (-f.lambda * t).exp();
        let mut mods: Vec<f64> = p.multipliers.iter().map(|z| z.0.hypot(z.1)).collect();
        mods.sort_by(f64::total_cmp);
        let mut want = vec![growth, decay, 1.0];
        want.sort_by(f64::total_cmp);
        for (a, b) in mods.iter().zip(&want) {
            assert!(
                (a - b).abs() < 1e-5 * b.max(1.0),
                "{mods:?} against {want:?} at r {r}"
            );
        }
        if (r2 - 0.5).abs() > 1e-3 {
            assert_eq!(p.stable, r2 > 0.5, "r {r}");
        }
        if p.fold {
            folds.push((p.fold_parameter.expect("a fold's estimate"), r));
        }
    }
    // One fold, at μ = −¼, r = 1/√2 (within a step of the branch).
    assert_eq!(folds.len(), 1, "{folds:?}");
    assert!((folds[0].0 + 0.25).abs() < 2e-3, "{folds:?}");
    assert!((folds[0].1 - 0.5f64.sqrt()).abs() < 0.15, "{folds:?}");
    // The stable cycles' lowest parameter is the fold.
    let lowest = b
        .points
        .iter()
        .filter(|p| p.stable)
        .map(|p| p.orbit.parameter)
        .fold(f64::INFINITY, f64::min)
        .min(folds[0].0);
    assert!((lowest + 0.25).abs() < 2e-3, "{lowest}");
    // The small cycles: one multiplier outside the unit circle.
    let (_, outside) = stability(&b.points[0].multipliers, 1e-6);
    assert_eq!(outside, 1);
}

#[test]
fn wheelset_branch_starts_at_the_linear_critical_speed_and_folds_at_flange_contact() {
    let m = railstab::model::find("wheelset_3dof/nonlinear").expect("model");
    let v = railstab::model::params::resolve(m, None, &[]).expect("set");
    let (lo, hi) = (
        railstab::speed::mph_to_fps(250.0),
        railstab::speed::mph_to_fps(330.0),
    );
    let s = railstab::cycles::vehicle::Settings::default();
    let d = railstab::cycles::vehicle::limit_cycles(m, &v, lo, hi, &s).expect("diagram");
    let h = d.hopf.as_ref().expect("Hopf");
    let lin = d.linear_critical_fps.expect("linear critical");
    // The deadband's and the saturation's tangents at the centre are the
    // linear model's: the branch starts at the linear critical speed and
    // frequency.
    assert!(
        (h.parameter - lin).abs() < 1e-6 * lin,
        "{} {lin}",
        h.parameter
    );
    let f = h.omega / (2.0 * PI);
    assert!(
        (f - d.linear_frequency_hz.expect("f")).abs() < 1e-5 * f,
        "{f}"
    );
    let p0 = &d.branch.points[0];
    assert!((p0.orbit.parameter - lin).abs() < 0.01 * lin);
    assert!((1.0 / p0.orbit.period - f).abs() < 0.01 * f);
    // Subcritical: the small cycles lie below the Hopf speed, unstable; the
    // branch folds where the amplitude reaches the flangeway clearance, and the
    // cycles beyond the fold are stable.
    assert!(p0.orbit.parameter < lin && !p0.stable);
    let folds = d.folds();
    assert_eq!(folds.len(), 1, "{folds:?}");
    let gap = v.values[m.parameter_index("g_fl").expect("g_fl")];
    let a = d.amplitude(folds[0]);
    assert!(
        (a - gap).abs() < 0.02 * gap,
        "fold amplitude {a}, clearance {gap}"
    );
    let nl = d.nonlinear_critical_fps().expect("a stable cycle");
    assert!(nl < lin && nl > 0.98 * lin, "{nl} {lin}");
    assert!(d.branch.points.last().expect("points").stable);
}

/// The laws' describing functions ([`Elements::first_harmonic`], the
/// quadrature of the law over a cycle) are the closed forms: the flange's
/// deadband spring on the wheelset's lateral motion, with the creep far from
/// saturation (μ large).
#[test]
fn describing_function_of_the_flange_is_the_deadband_closed_form() {
    use railstab::nonlinear::clearance_gain;
    let nl = railstab::model::find("wheelset_3dof/nonlinear").expect("variant");
    let v = railstab::model::params::resolve(nl, Some("table_3_1"), &[]).expect("set");
    let at = |name: &str| v.values[nl.parameter_index(name).expect("parameter")];
    let (k, gap) = (at("k_fl"), at("g_fl"));
    let mut values = v.values.clone();
    values[nl.parameter_index("mu").expect("mu")] = 1e9;
    let el = nl.nonlinear_elements(&values).expect("elements");
    let n = nl.n();
    for a in [0.5 * gap, 1.01 * gap, 1.5 * gap, 3.0 * gap] {
        let mut x = vec![(0.0, 0.0); n];
        x[0] = (a, 0.0);
        let h = el.first_harmonic(100.0, &x, 50.0, 1 << 14);
        let want = clearance_gain(k, gap, a);
        assert!(
            (h[0].0 / a - want).abs() < 1e-6 * k,
            "A {a}: {} against {want}",
            h[0].0 / a
        );
        assert!(h[0].1.abs() < 1e-6 * k * a, "A {a}: quadrature {}", h[0].1);
    }
}

/// The amplitude measure is the leading wheelset's lateral relative to the
/// rails, derived from the model: in the nonlinear variants the first
/// contact's lateral channel y, in the linear models the kinematics of the
/// first contact's body; the two derivations agree (rigid rails), and in the
/// half car it is the wheelset's lateral relative to its truck plus the
/// truck's lateral and ℓ times its yaw, not `x_w1` alone.
#[test]
fn amplitude_measure_is_the_leading_wheelset_relative_to_the_rails() {
    for (name, set) in [
        ("wheelset_3dof", "table_3_1"),
        ("half_car_11dof", "mft"),
        ("vehicle_23dof", "hopper_empty_new"),
    ] {
        let lin = railstab::model::find(name).expect("model");
        let nl = railstab::model::find(&format!("{name}/nonlinear")).expect("variant");
        let v = railstab::model::params::resolve(nl, Some(set), &[]).expect("set");
        let a = nl
            .leading_lateral(&v.values)
            .expect("measure")
            .expect("a contact");
        assert!(
            a.name.starts_with("y of ") && a.name.contains(".contact"),
            "{}",
            a.name
        );
        let vl = railstab::model::params::resolve(lin, Some(set), &[]).expect("set");
        let b = lin
            .leading_lateral(&vl.values)
            .expect("measure")
            .expect("a contact");
        assert!(b.name.contains("relative to the track"), "{}", b.name);
        for (x, y) in a.coefficients.iter().zip(&b.coefficients) {
            assert!((x - y).abs() < 1e-12, "{name}: {a:?} against {b:?}");
        }
    }
    let m = railstab::model::find("half_car_11dof/nonlinear").expect("model");
    let v = railstab::model::params::resolve(m, Some("mft"), &[]).expect("set");
    let c = m
        .leading_lateral(&v.values)
        .expect("measure")
        .expect("a contact")
        .coefficients;
    let at = |q: &str| c[m.coordinates.iter().position(|x| x.name == q).expect("q")];
    let l = v.values[m.parameter_index("l").expect("ℓ")];
    assert_eq!((at("x_w1"), at("x_t")), (1.0, 1.0));
    assert!((at("psi_t") - l).abs() < 1e-12 * l, "{c:?}");
    assert_eq!(c.iter().filter(|x| **x != 0.0).count(), 3, "{c:?}");
}
