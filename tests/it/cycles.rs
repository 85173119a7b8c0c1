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

/// A supercritical Hopf normal form ṙ = r(μ − r²), θ̇ = ω, with a
/// transverse plane w = (u, v) that grows at μ − 1 and turns at Ω:
/// ẇ = (μ − 1)w + Ω(−v, u). Its cycles r = √μ, T = 2π/ω, with the
/// non-trivial multipliers e^{−2μT} (radial) and the plane's pair
/// e^{(μ−1)T} e^{±iΩT}: at μ = 1 the pair leaves the unit circle at the
/// angle ΩT, through +1 for Ω = 0 (the branch does not turn: a branch
/// point), through −1 for Ω = ω/2 (a period doubling), elsewhere as a
/// complex pair (a torus).
struct Transverse {
    omega: f64,
    turn: f64,
}

impl VectorField for Transverse {
    fn dim(&self) -> usize {
        4
    }
    fn eval(&self, mu: f64, y: &[f64], out: &mut [f64]) {
        let g = mu - (y[0] * y[0] + y[1] * y[1]);
        out[0] = g * y[0] - self.omega * y[1];
        out[1] = g * y[1] + self.omega * y[0];
        out[2] = (mu - 1.0) * y[2] - self.turn * y[3];
        out[3] = (mu - 1.0) * y[3] + self.turn * y[2];
    }
}

/// The kind of each change of stability is the multiplier's crossing:
/// +1 without a turn (branch point), −1 (period doubling), a complex pair
/// (torus), each at μ = 1 (ln|μ| is linear in μ here, so the interpolation
/// between the two points is exact to the multipliers' accuracy: asserted
/// within 1e-8, measured 3e-15); and the
/// normal form's fold is a crossing through +1 where the branch turns.
#[test]
fn stability_changes_are_classified_by_where_the_multiplier_crosses() {
    use railstab::cycles::collocation::Crossing;
    let omega = 2.0;
    for (turn, want) in [
        (0.0, Crossing::Plus),
        (0.5 * omega, Crossing::Minus),
        (0.3 * omega, Crossing::Pair),
    ] {
        let f = Transverse { omega, turn };
        let start = continuation::hopf_point(&f, -0.5, 0.5, 7).expect("a Hopf point");
        let o = Options {
            parameter_range: (-1.0, 2.0),
            state_weights: vec![1.0; 4],
            ..options()
        };
        let stop = |x: &railstab::cycles::collocation::Orbit| x.amplitude(0) > 1.5;
        let b = continuation::from_hopf(&f, &start, &o, &stop);
        let ch = b.stability_changes();
        eprintln!(
            "Ω {turn}: {} points to μ {:.3}; {ch:?}",
            b.points.len(),
            b.points.last().expect("points").orbit.parameter
        );
        assert_eq!(ch.len(), 1, "{ch:?}");
        assert_eq!(ch[0].crossing, want);
        assert!(!ch[0].fold && !ch[0].gains);
        assert!((ch[0].parameter - 1.0).abs() < 1e-8, "{}", ch[0].parameter);
        let (i, j) = ch[0].between;
        assert!(b.points[i].orbit.parameter < 1.0 && b.points[j].orbit.parameter > 1.0);
    }
    // The subcritical normal form's fold at μ = −¼: the unstable small
    // cycles gain stability where the branch turns.
    let f = NormalForm {
        omega: 2.0,
        lambda: 0.5,
    };
    let start = continuation::hopf_point(&f, -0.5, 0.5, 7).expect("a Hopf point");
    let stop = |x: &railstab::cycles::collocation::Orbit| x.amplitude(0) > 1.2;
    let ch = continuation::from_hopf(&f, &start, &options(), &stop).stability_changes();
    assert_eq!(ch.len(), 1, "{ch:?}");
    assert_eq!(ch[0].crossing, Crossing::Plus);
    assert!(ch[0].fold && ch[0].gains);
    assert!((ch[0].parameter + 0.25).abs() < 2e-3, "{}", ch[0].parameter);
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
/// The nonlinear half car (rbt) and hopper car (hopper_empty_new) with
/// their laws (regularisation 0.05), and a displacement per coordinate past
/// the flangeway clearance: 0.04 ft, or 4e-4 rad.
fn nonlinear_cars() -> Vec<(
    &'static str,
    &'static Model,
    railstab::nonlinear::Elements,
    Vec<f64>,
)> {
    [
        ("half_car_11dof/nonlinear", "rbt"),
        ("vehicle_23dof/nonlinear", "hopper_empty_new"),
    ]
    .into_iter()
    .map(|(model, set)| {
        let m = railstab::model::find(model).expect("variant");
        let v = railstab::model::params::resolve(m, Some(set), &[]).expect("set");
        let mut el = m.nonlinear_elements(&v.values).expect("elements");
        el.regularisation = 0.05;
        let scale = m
            .coordinates
            .iter()
            .map(|c| if c.unit == "ft" { 0.04 } else { 4e-4 })
            .collect();
        (model, m, el, scale)
    })
    .collect()
}

/// The describing function's derivatives in the motion's amplitudes
/// ([`Elements::first_harmonic_jacobian`], the quadrature of the laws'
/// Jacobians, which the describing-function estimate's Newton steps use) are
/// the derivatives of [`Elements::first_harmonic`] itself: against central
/// differences of it in every Re x_j and Im x_j, on the RBT half car (wedges,
/// flanges, saturating creep; regularisation 0.05) and the hopper car, in a
/// motion of every coordinate past the flangeway clearance at 2 Hz, 100 mph.
/// Measured: within 1.0e-8 (half car) and 6.8e-10 (hopper) of the largest
/// entry (asserted 1e-5: the laws' forward differences inside, and the
/// central differences' own error).
#[test]
fn describing_function_jacobian_is_the_derivative_of_the_first_harmonic() {
    for (model, m, el, scale) in nonlinear_cars() {
        let n = m.n();
        // The displacements with scattered phases.
        let x: Vec<(f64, f64)> = (0..n)
            .map(|j| {
                let ph = 0.7 * j as f64;
                (scale[j] * ph.cos(), scale[j] * ph.sin())
            })
            .collect();
        let (speed, omega, points) = (mph_to_fps(100.0), 2.0 * PI * 2.0, 512);
        let (by_re, by_im) = el.first_harmonic_jacobian(
            speed,
            &x,
            omega,
            points,
            (railstab::cycles::FD_STEP, railstab::cycles::FD_FLOOR),
        );
        let scale = by_re
            .iter()
            .chain(&by_im)
            .fold(0.0f64, |m, z| m.max(z.0.abs()).max(z.1.abs()));
        let mut worst = 0.0f64;
        for j in 0..n {
            for (part, analytic) in [(0, &by_re), (1, &by_im)] {
                let h = 1e-6 * (x[j].0.abs() + x[j].1.abs());
                let at = |d: f64| {
                    let mut y = x.clone();
                    if part == 0 {
                        y[j].0 += d
                    } else {
                        y[j].1 += d
                    }
                    el.first_harmonic(speed, &y, omega, points)
                };
                let (p, q) = (at(h), at(-h));
                for i in 0..n {
                    let fd = ((p[i].0 - q[i].0) / (2.0 * h), (p[i].1 - q[i].1) / (2.0 * h));
                    let z = analytic[i * n + j];
                    worst = worst.max((fd.0 - z.0).abs()).max((fd.1 - z.1).abs());
                }
            }
        }
        eprintln!(
            "{model}: largest entry {scale:.3e}, worst difference {:.2e} of it",
            worst / scale
        );
        assert!(worst < 1e-5 * scale, "{model}: {worst} against {scale}");
    }
}

/// A model's laws with only `add`: the trait's own Jacobian, forward
/// differences in each coordinate and rate.
struct Plain<'a>(&'a railstab::nonlinear::Elements);

impl railstab::nonlinear::Forces for Plain<'_> {
    fn add(&self, speed: f64, q: &[f64], qdot: &[f64], out: &mut [f64]) {
        self.0.add(speed, q, qdot, out)
    }
    fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// The laws' Jacobian by the chain through their channels equals forward
/// differences of the generalised force in each coordinate and rate (the
/// trait's default), on the RBT half car and the hopper car at a state past
/// the flangeway clearance with every wedge slipping. Measured: within
/// 1.5e-7 (half car) and 3.5e-8 (hopper) of the largest entry (asserted
/// 1e-6: two forward differences of steps √ε, in different variables).
#[test]
fn laws_jacobian_by_channels_is_the_forward_difference_in_the_coordinates() {
    use railstab::nonlinear::Forces;
    for (model, m, el, scale) in nonlinear_cars() {
        let n = m.n();
        let q: Vec<f64> = (0..n).map(|j| scale[j] * (0.7 * j as f64).cos()).collect();
        let qd: Vec<f64> = q
            .iter()
            .enumerate()
            .map(|(j, x)| 3.0 * x * (0.3 * j as f64).sin())
            .collect();
        let step = (railstab::cycles::FD_STEP, railstab::cycles::FD_FLOOR);
        let speed = mph_to_fps(100.0);
        let mut a = (vec![0.0; n * n], vec![0.0; n * n]);
        let mut b = (vec![0.0; n * n], vec![0.0; n * n]);
        el.add_jacobian(speed, (&q, &qd), step, (&mut a.0, &mut a.1));
        Plain(&el).add_jacobian(speed, (&q, &qd), step, (&mut b.0, &mut b.1));
        let all = |x: &(Vec<f64>, Vec<f64>)| x.0.iter().chain(&x.1).copied().collect::<Vec<f64>>();
        let (a, b) = (all(&a), all(&b));
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let worst = a
            .iter()
            .zip(&b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        eprintln!(
            "{model}: largest entry {scale:.3e}, worst difference {:.2e} of it",
            worst / scale
        );
        assert!(
            scale > 0.0 && worst < 1e-6 * scale,
            "{model}: {worst} against {scale}"
        );
    }
}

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

// Issue 17's cross-checks: the continuation's cycles against long simulations
// by the time integrator (RADAU5, `railstab::simulate`), on the nonlinear
// wheelset (table_3_1: Hopf point 303.46 mph, fold at flange contact
// 300.34 mph, stable cycles at the flanges beyond it; no friction, so the
// regularisation does not enter, and both sides use the same, the default).
// The simulations integrate `simulate::System`, the same first-order system
// the continuation's field evaluates; the collocation solves for the orbit,
// the integrator steps it in time: two different discretisations.

use railstab::cycles::collocation::{Collocation, Orbit};
use railstab::cycles::vehicle::{self, Diagram, Settings, VehicleField};
use railstab::model::Model;
use railstab::model::lateral::Lateral;
use railstab::model::params::Values;
use railstab::simulate::{self, Speed, System};
use railstab::speed::{fps_to_mph, mph_to_fps};

/// A nonlinear model at a parameter set, its diagram over a speed range with
/// the friction laws' regularisation `reg`, which its simulations use too.
struct Case {
    m: &'static Model,
    v: Values,
    d: Diagram,
    reg: f64,
}

impl Case {
    fn new(model: &str, set: &str, mph: (f64, f64), reg: f64) -> Case {
        let m = railstab::model::find(model).expect("model");
        let v = railstab::model::params::resolve(m, Some(set), &[]).expect("set");
        let s = Settings {
            regularisation: reg,
            ..Settings::default()
        };
        let d = vehicle::limit_cycles(m, &v, mph_to_fps(mph.0), mph_to_fps(mph.1), &s)
            .expect("diagram");
        Case { m, v, d, reg }
    }
}

/// The nonlinear wheelset's diagram over 250..360 mph, computed once.
fn wheelset() -> &'static Case {
    static W: std::sync::OnceLock<Case> = std::sync::OnceLock::new();
    W.get_or_init(|| {
        Case::new(
            "wheelset_3dof/nonlinear",
            "table_3_1",
            (250.0, 360.0),
            railstab::nonlinear::FRICTION_REGULARISATION,
        )
    })
}

impl Case {
    fn field(&self) -> VehicleField {
        VehicleField::new(self.m, &self.v.values, self.reg).expect("field")
    }
    fn lateral(&self) -> &Lateral {
        &self.d.measure
    }
    /// The cycle at `mph` on the stable or the unstable part of the branch:
    /// Newton's method at that speed from the branch's nearest point of that
    /// stability; the orbit and its multipliers.
    fn cycle_at(&self, mph: f64, stable: bool) -> (Orbit, Vec<(f64, f64)>) {
        let v = mph_to_fps(mph);
        let pts = &self.d.branch.points;
        let i = (0..pts.len())
            .filter(|&i| pts[i].stable == stable)
            .min_by(|&a, &b| {
                let da = (pts[a].orbit.parameter - v).abs();
                da.total_cmp(&(pts[b].orbit.parameter - v).abs())
            })
            .expect("a point of that stability");
        let mut guess = pts[i].orbit.clone();
        guess.parameter = v;
        let (o, mult) = railstab::cycles::continuation::orbit_at(&self.field(), &guess, 1e-10, 20)
            .expect("the cycle at that speed");
        let (is_stable, _) = railstab::cycles::collocation::stability(&mult, 1e-6);
        assert_eq!(is_stable, stable, "{mph} mph: {mult:?}");
        (o, mult)
    }
    /// A run of the model from `y0` (q, q̇) at `speed`, sampled every
    /// `step` s; the history and the measure at each sample.
    fn run(&self, speed: Speed, y0: &[f64], duration: f64, step: f64) -> (Vec<f64>, Vec<f64>) {
        let forces = simulate::forces_of(self.m, &self.v.values, None, self.reg).expect("forces");
        let split = self.m.split(&self.v.values);
        let sys = System::new(&split, forces.as_ref(), speed).expect("system");
        let o = simulate::Options {
            duration,
            output_step: step,
            rtol: 1e-9,
            progress: false,
            geometry: None,
            regularisation: self.reg,
        };
        let h = simulate::simulate(&sys, y0, &o).expect("run");
        let y = h.q.iter().map(|q| self.lateral().at(q)).collect();
        (h.time, y)
    }
}

impl Case {
    /// A run at `speed` (ft/s) from the first coordinate displaced `x0`
    /// (ft), `duration` s sampled every `step` s, settles on the cycle of
    /// amplitude `a` (ft) and period `period` (s): over `from` s to the end,
    /// amplitude and period within 0.5 %.
    #[allow(clippy::too_many_arguments)]
    fn settles_on(
        &self,
        label: &str,
        speed: f64,
        a: f64,
        period: f64,
        x0: f64,
        duration: f64,
        step: f64,
        from: f64,
    ) {
        let mut y0 = vec![0.0; 2 * self.m.n()];
        y0[0] = x0;
        let (t, y) = self.run(Speed::Constant(speed), &y0, duration, step);
        let (sa, sp) = settled(&t, &y, from);
        eprintln!(
            "{label}: continuation A {a:.6} ft T {period:.6} s; simulation A {sa:.6} ({:+.1e}) T {sp:.6} ({:+.1e})",
            sa / a - 1.0,
            sp / period - 1.0
        );
        assert!((sa / a - 1.0).abs() < 5e-3, "{label}: A {sa} against {a}");
        assert!(
            (sp / period - 1.0).abs() < 5e-3,
            "{label}: T {sp} against {period}"
        );
    }
}

/// The motion of `y` (sampled at `t`) from `from` on: its amplitude (half
/// the peak-to-peak) and its period (the mean spacing of the upward zero
/// crossings, each interpolated linearly between samples).
fn settled(t: &[f64], y: &[f64], from: f64) -> (f64, f64) {
    let k0 = t
        .iter()
        .position(|x| *x >= from)
        .expect("from within the run");
    let ups: Vec<f64> = (k0..y.len() - 1)
        .filter(|&k| y[k] < 0.0 && y[k + 1] >= 0.0)
        .map(|k| t[k] + (t[k + 1] - t[k]) * (-y[k]) / (y[k + 1] - y[k]))
        .collect();
    assert!(ups.len() >= 3, "{} crossings after {from} s", ups.len());
    let period = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
    let (lo, hi) = y[k0..]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    (0.5 * (hi - lo), period)
}

/// Stable cycles of the continuation are the cycles long simulations settle
/// into: at 305, 320 and 340 mph, from the leading wheelset displaced
/// 0.04 ft (outside the cycle, which is in flange contact), 10 s at
/// rtol 1e-9 sampled every 0.5 ms, measured over the last 5 s (the
/// transients' largest non-trivial multiplier is 0.07 per period of 0.11 s).
/// Amplitude (half the peak-to-peak of the leading wheelset's lateral
/// relative to the rails) and period agree within 0.5 % (measured:
/// amplitude 0.030917 ft at 305 mph within 5e-7, 0.032959 at 320 within
/// 8.4e-5, 0.035340 at 340 within 1.2e-4; period 0.11633 s within 6.4e-6,
/// 0.11023 within 2.1e-5, 0.10348 within 1.9e-5).
#[test]
fn stable_cycles_are_where_long_simulations_settle() {
    let w = wheelset();
    for mph in [305.0, 320.0, 340.0] {
        let (o, _) = w.cycle_at(mph, true);
        let a = o.amplitude_along(&w.lateral().coefficients);
        let label = format!("{mph} mph");
        w.settles_on(&label, mph_to_fps(mph), a, o.period, 0.04, 10.0, 5e-4, 5.0);
    }
}

/// The unstable Floquet direction of a cycle: the eigenvector of its
/// monodromy matrix (at τ = 0) for the real multiplier outside the unit
/// circle, scaled so that its largest displacement is 1 (ft or rad).
fn unstable_direction(field: &VehicleField, o: &Orbit, n: usize) -> (f64, Vec<f64>) {
    let d = o.dim;
    let lin = Collocation::new(o.mesh)
        .linearise(field, o)
        .expect("linearisation");
    let mono = nalgebra::DMatrix::from_row_slice(d, d, &lin.monodromy(o.mesh.nodes()));
    let lambda = mono
        .complex_eigenvalues()
        .iter()
        .filter(|z| z.im.abs() < 1e-9 && z.re > 1.0 + 1e-3)
        .map(|z| z.re)
        .fold(f64::NAN, f64::max);
    assert!(lambda.is_finite(), "no real multiplier outside the circle");
    let svd = (&mono - nalgebra::DMatrix::identity(d, d) * lambda).svd(false, true);
    let vt = svd.v_t.expect("V^T");
    let k = svd.singular_values.imin();
    let mut v: Vec<f64> = vt.row(k).iter().copied().collect();
    let s = v[..n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    v.iter_mut().for_each(|x| *x /= s);
    (lambda, v)
}

/// The unstable cycle at 301 mph (between the fold, 300.34 mph, and the Hopf
/// point, 303.46 mph: amplitude 0.02446 ft, multiplier 1.0252 per period of
/// 0.1180 s, a growth of 0.21 s⁻¹) separates the decay to the centre from the
/// hunting at the flanges: started on it, displaced ±1e-3 (ft, rad; the
/// rates alike) along its unstable Floquet direction, one run decays to the
/// equilibrium (whose least-damped mode decays at 0.164 s⁻¹ at 301 mph) and
/// the other grows to the stable cycle at the same speed (0.030123 ft,
/// period 0.118164 s, from the continuation). Measured: the decaying side's
/// envelope is 6.6e-5 ft over 55..60 s (0.27 % of the unstable cycle's
/// amplitude; asserted below 5 %) and shrinks at 0.1624 s⁻¹ over 40..60 s,
/// the centre's 0.1640 within 1 % (asserted within 5 %), at the mode's
/// period (0.11745 s); the growing side's amplitude and period over 45..60 s
/// equal the stable cycle's within 1e-5 (asserted within 0.5 %).
#[test]
fn unstable_cycle_separates_decay_from_hunting() {
    let w = wheelset();
    let n = w.m.n();
    let mph = 301.0;
    let (unstable, _) = w.cycle_at(mph, false);
    let (stable, _) = w.cycle_at(mph, true);
    let (au, a_s) = (
        unstable.amplitude_along(&w.lateral().coefficients),
        stable.amplitude_along(&w.lateral().coefficients),
    );
    let (lambda, dir) = unstable_direction(&w.field(), &unstable, n);
    eprintln!(
        "{mph} mph: unstable cycle A {au:.6} ft T {:.6} s multiplier {lambda:.6}; stable cycle A {a_s:.6} ft T {:.6} s",
        unstable.period, stable.period
    );
    // The centre's least-damped mode at this speed.
    let sigma = railstab::numeric::analysis::modes(w.m, &w.v, mph_to_fps(mph))
        .expect("modes")
        .iter()
        .filter(|m| m.im > 0.0)
        .map(|m| m.re)
        .fold(f64::NEG_INFINITY, f64::max);
    let peak = |t: &[f64], y: &[f64], a: f64, b: f64| {
        t.iter()
            .zip(y)
            .filter(|(t, _)| **t >= a && **t <= b)
            .fold(0.0f64, |m, (_, y)| m.max(y.abs()))
    };
    let mut outcomes = Vec::new();
    for sign in [1.0, -1.0] {
        let y0: Vec<f64> = unstable
            .node(0)
            .iter()
            .zip(&dir)
            .map(|(u, v)| u + sign * 1e-3 * v)
            .collect();
        let (t, y) = w.run(Speed::Constant(mph_to_fps(mph)), &y0, 60.0, 5e-4);
        let end = peak(&t, &y, 55.0, 60.0);
        // The envelope's rate of change over the last 15 s.
        let rate = (end / peak(&t, &y, 40.0, 45.0)).ln() / 15.0;
        let (a, p) = settled(&t, &y, 45.0);
        eprintln!(
            "  displaced {sign:+}: over 45..60 s amplitude {a:.4e} ft, period {p:.6} s; envelope {end:.3e} ft at 55..60 s, changing at {rate:.4} s⁻¹ (centre's σ {sigma:.4} s⁻¹)"
        );
        outcomes.push((a, p, rate, end));
    }
    // One side decays, the other hunts on the stable cycle.
    let (decay, grow) = if outcomes[0].0 < outcomes[1].0 {
        (outcomes[0], outcomes[1])
    } else {
        (outcomes[1], outcomes[0])
    };
    // The decaying side: far inside the unstable cycle and shrinking at the
    // rate of the centre's least-damped mode, the linear decay to the
    // equilibrium.
    assert!(decay.3 < 0.05 * au, "decaying side {decay:?}");
    assert!(
        (decay.2 / sigma - 1.0).abs() < 0.05,
        "decaying side {decay:?}, σ {sigma}"
    );
    assert!(
        (grow.0 / a_s - 1.0).abs() < 5e-3,
        "growing side {grow:?} against A {a_s}"
    );
    assert!(
        (grow.1 / stable.period - 1.0).abs() < 5e-3,
        "growing side {grow:?} against T {}",
        stable.period
    );
}

/// The branch's initial direction against simulations on either side of
/// the Hopf point, which know nothing of the continuation: 2 mph below it a
/// small disturbance (the leading wheelset displaced 0.002 ft, a fifteenth
/// of the flangeway clearance) decays at the rate of the centre's
/// least-damped mode, and 2 mph above it the same disturbance grows, not to
/// a small cycle (a supercritical Hopf point's, of amplitude O(√ΔV)) but all
/// the way to the stable cycle at the flanges that the continuation has at
/// that speed: the Hopf point is subcritical, and the continuation's branch
/// accordingly leaves it towards lower speeds with unstable cycles. 50 s at
/// rtol 1e-9, sampled every 0.5 ms. Measured (Hopf at 303.46 mph): below,
/// the envelope shrinks at −0.1334 s⁻¹ against the centre's −0.1335 s⁻¹
/// (asserted within 5 %), to 5.0e-6 ft at 45..50 s; above, the motion
/// reaches the clearance after 14.2 s and settles on 0.030992 ft, period
/// 0.116123 s, against the continuation's 0.030988 ft (+1.3e-4) and
/// 0.116123 s (asserted within 0.5 %).
#[test]
fn hopf_direction_is_that_of_simulations_on_either_side() {
    let w = wheelset();
    let n = w.m.n();
    let hopf = fps_to_mph(w.d.hopf.as_ref().expect("Hopf").parameter);
    // The continuation: the first two cycles lie below the Hopf speed, the
    // second further, and are unstable.
    let pts = &w.d.branch.points;
    assert!(fps_to_mph(pts[0].orbit.parameter) < hopf && !pts[0].stable);
    assert!(pts[1].orbit.parameter < pts[0].orbit.parameter && !pts[1].stable);
    let gap = w.v.values[w.m.parameter_index("g_fl").expect("g_fl")];
    let peak = |t: &[f64], y: &[f64], a: f64, b: f64| {
        t.iter()
            .zip(y)
            .filter(|(t, _)| **t >= a && **t <= b)
            .fold(0.0f64, |m, (_, y)| m.max(y.abs()))
    };
    let sigma = |mph: f64| {
        railstab::numeric::analysis::modes(w.m, &w.v, mph_to_fps(mph))
            .expect("modes")
            .iter()
            .filter(|m| m.im > 0.0)
            .map(|m| m.re)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let mut y0 = vec![0.0; 2 * n];
    y0[0] = 0.002;
    // Below: the decay to the equilibrium.
    let below = hopf - 2.0;
    let (t, y) = w.run(Speed::Constant(mph_to_fps(below)), &y0, 50.0, 5e-4);
    let rate = (peak(&t, &y, 45.0, 50.0) / peak(&t, &y, 25.0, 30.0)).ln() / 20.0;
    eprintln!(
        "{below:.2} mph: envelope {:.3e} ft at 45..50 s, changing at {rate:.4} s⁻¹ (centre's σ {:.4} s⁻¹)",
        peak(&t, &y, 45.0, 50.0),
        sigma(below)
    );
    assert!(peak(&t, &y, 45.0, 50.0) < 0.1 * y0[0]);
    assert!((rate / sigma(below) - 1.0).abs() < 0.05, "{rate}");
    // Above: the growth to the flanges.
    let above = hopf + 2.0;
    let (t, y) = w.run(Speed::Constant(mph_to_fps(above)), &y0, 50.0, 5e-4);
    let reach = t
        .iter()
        .zip(&y)
        .find(|(_, y)| y.abs() >= gap)
        .map(|(t, _)| *t)
        .expect("the motion reaches the flangeway clearance");
    let (a, p) = settled(&t, &y, 40.0);
    let (o, _) = w.cycle_at(above, true);
    let ac = o.amplitude_along(&w.lateral().coefficients);
    eprintln!(
        "{above:.2} mph: clearance reached at {reach:.1} s; settles on A {a:.6} ft T {p:.6} s; continuation A {ac:.6} ft T {:.6} s",
        o.period
    );
    assert!(a > gap, "{a} ft");
    assert!((a / ac - 1.0).abs() < 5e-3, "A {a} against {ac}");
    assert!(
        (p / o.period - 1.0).abs() < 5e-3,
        "T {p} against {}",
        o.period
    );
}

/// A speed ramp down through the fold: started on the stable cycle at
/// 310 mph, the speed falling at r mph/s to 290 mph; the cycle dies where
/// the envelope (the largest |y| over the last period) falls below half the
/// amplitude at the fold point (0.0303 ft). It survives to the fold
/// (300.34 mph: above it the cycle exists and attracts) and dies within a
/// margin r·τ below it, τ = √(2 ln 2/(k r)) the time for the amplitude to
/// halve if its decay rate grew from zero at the fold (where the stable and
/// unstable cycles meet, multiplier 1) as fast as the equilibrium's does
/// along the ramp: k r, k = −dσ/dV = 0.066 s⁻¹ per mph the slope of the
/// least-damped eigenvalue's real part at the fold (σ = −0.208 s⁻¹ there).
/// That is, a margin of √(2 r ln 2/k): 3.24 mph at 0.5 mph/s, 6.48 at 2.
/// Measured: the cycle dies at 297.82 mph (2.53 mph below the fold) at
/// 0.5 mph/s, at 294.69 (5.65 below) at 2 mph/s; decaying at the
/// equilibrium's rate at the fold from the moment the fold is passed
/// would give r ln 2/|σ| = 1.67 and 6.67 mph, so the lag grows more slowly
/// than the ramp rate (about as r^0.6, as in a slow passage through a fold;
/// the ignored test below at 0.1 mph/s).
fn ramp_through_the_fold(r: f64) {
    let w = wheelset();
    let fold = fps_to_mph(w.d.fold_speeds()[0]);
    let a_fold = w.d.amplitude(w.d.folds()[0]);
    let (o, _) = w.cycle_at(310.0, true);
    // The least-damped mode of the centre about the fold: its decay rate σ
    // and slope k.
    let sigma = |mph: f64| {
        railstab::numeric::analysis::modes(w.m, &w.v, mph_to_fps(mph))
            .expect("modes")
            .iter()
            .filter(|m| m.im > 0.0)
            .map(|m| m.re)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let k = (sigma(fold + 0.5) - sigma(fold - 0.5)) / 1.0;
    let margin = (2.0 * r * std::f64::consts::LN_2 / k).sqrt();
    let over = 20.0 / r;
    let speed = Speed::Ramp {
        from: mph_to_fps(310.0),
        to: mph_to_fps(290.0),
        over,
    };
    let step = 1e-3;
    let (t, y) = w.run(speed, o.node(0), over, step);
    let win = (o.period / step).ceil() as usize;
    let death = (win..y.len())
        .find(|&k| y[k - win..k].iter().all(|x| x.abs() < 0.5 * a_fold))
        .map(|k| fps_to_mph(speed.at(t[k])))
        .expect("the cycle dies on the ramp");
    eprintln!(
        "ramp {r} mph/s: fold {fold:.3} mph (A {a_fold:.5} ft), σ {:.4} s⁻¹ and k {k:.4} s⁻¹/mph there; dies at {death:.3} mph, {:.3} below the fold; margin {margin:.3} mph (r ln2/|σ| {:.3})",
        sigma(fold),
        fold - death,
        r * std::f64::consts::LN_2 / sigma(fold).abs()
    );
    assert!(death < fold, "died at {death} mph, above the fold {fold}");
    assert!(
        death > fold - margin,
        "died at {death} mph, more than {margin} below the fold {fold}"
    );
}

#[test]
fn speed_ramp_loses_the_cycle_just_below_the_fold() {
    ramp_through_the_fold(0.5);
    ramp_through_the_fold(2.0);
}

/// The slow ramp (200 s simulated, 7 s here): 0.1 mph/s, margin 1.45 mph;
/// measured: dies at 299.45 mph, 0.90 mph below the fold (r ln2/|σ| 0.33).
#[test]
#[ignore]
fn slow_speed_ramp_loses_the_cycle_just_below_the_fold() {
    ramp_through_the_fold(0.1);
}

/// The half car (mft, regularisation 0.05 in both, as README's diagram): its
/// stable branch at 120 mph (hunting at the flanges, amplitude 0.0357 ft,
/// 2.33 Hz) against a 30 s simulation from the leading wheelset displaced
/// 0.02 ft relative to its truck, sampled every 1 ms, measured over
/// 20..30 s; within 0.5 %. Ignored: the branch from the Hopf point (77 mph)
/// to 125 mph and the run take 25 s here. Measured: amplitude 0.035676 ft
/// (continuation) against 0.035679 (+9.9e-5), period 0.429906 s against
/// 0.429877 (−6.7e-5).
#[test]
#[ignore]
fn half_car_stable_cycle_is_where_a_long_simulation_settles() {
    let c = Case::new("half_car_11dof/nonlinear", "mft", (60.0, 125.0), 0.05);
    let mph = 120.0;
    let (o, _) = c.cycle_at(mph, true);
    let a = o.amplitude_along(&c.lateral().coefficients);
    let label = format!("half car {mph} mph");
    c.settles_on(&label, mph_to_fps(mph), a, o.period, 0.02, 30.0, 1e-3, 20.0);
}

/// The hopper car (hopper_empty_new, regularisation 0.05 in both, as
/// README's table): the stable branch at the flanges, at the branch's point
/// nearest 60 mph (compared there, at the point's own speed, so that no
/// further Newton solve, whose multipliers on this mesh are not always
/// right, enters), against a 40 s simulation from the leading wheelset
/// displaced 0.02 ft relative to its truck, sampled every 1 ms, measured
/// over 30..40 s; within 0.5 %. Ignored: the branch from the Hopf point
/// (41.09 mph) through the fold (39.26 mph) to 62 mph and the run take
/// 120 s here. Measured: at 60.038 mph, amplitude 0.032018 ft
/// (continuation) against 0.032028 (+2.9e-4), period 0.775587 s against
/// 0.775822 (+3.0e-4; the run's period is still settling, 0.7814 s over
/// 10..20 s at 60 mph).
#[test]
#[ignore]
fn hopper_stable_cycle_is_where_a_long_simulation_settles() {
    let c = Case::new(
        "vehicle_23dof/nonlinear",
        "hopper_empty_new",
        (20.0, 62.0),
        0.05,
    );
    let pts = &c.d.branch.points;
    let i = (0..pts.len())
        .filter(|&i| pts[i].stable)
        .min_by(|&a, &b| {
            let d = |k: usize| (fps_to_mph(pts[k].orbit.parameter) - 60.0).abs();
            d(a).total_cmp(&d(b))
        })
        .expect("a stable point");
    let o = &pts[i].orbit;
    let mph = fps_to_mph(o.parameter);
    assert!((mph - 60.0).abs() < 1.5, "{mph} mph");
    let a = c.d.amplitude(i);
    let label = format!("hopper {mph:.3} mph");
    c.settles_on(&label, o.parameter, a, o.period, 0.02, 40.0, 1e-3, 30.0);
}
