//! Limit cycles continued in a model parameter at a fixed speed, and the fold
//! curve (issue 17, item 3); a model file whose branch is known in closed form.

use std::f64::consts::PI;

use railstab::cycles::collocation::Mesh;
use railstab::cycles::parameter::{self, Origin};
use railstab::cycles::vehicle::Settings;
use railstab::model::{self, file, params};
use railstab::numeric::sweep::Vary;

fn load(name: &str) -> model::Model {
    let path = crate::root().join("tests/models/pass").join(name);
    match file::load(&path, &file::Options::default()) {
        Ok(mut l) => l.models.remove(0),
        Err(d) => panic!("{}", modelgen::diag::render(&d)),
    }
}

/// The exact cycle of m ẍ + c ẋ + k x + F sign(ẋ) = 0 (c < 0): (A, T, ρ²).
fn coulomb_exact(m: f64, k: f64, c: f64, f: f64) -> (f64, f64, f64) {
    let wn = (k / m).sqrt();
    let zeta = c / (2.0 * (k * m).sqrt());
    let wd = wn * (1.0 - zeta * zeta).sqrt();
    let rho = (-PI * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    (f / k * (rho + 1.0) / (rho - 1.0), 2.0 * PI / wd, rho * rho)
}

/// The continuation's settings for the closed-form model: displacements of
/// order 0.1 ft in the arclength norm, a finer mesh than the default (the
/// regularised friction switches in a fraction (δ/R)/2π of the period).
fn coulomb_settings(regularisation: f64, intervals: usize) -> Settings {
    Settings {
        mesh: Mesh {
            intervals,
            degree: 4,
        },
        max_points: 400,
        max_amplitude: 5.0,
        regularisation,
        displacement_scale: 0.05,
        speed_scale: 5.0,
    }
}

/// The branch of `tests/models/pass/coulomb_negative_damping.model` in its
/// damper c, m ẍ + c ẋ + k x + F sign(ẋ) = 0 with c < 0, against its exact
/// cycle, found by matching the linear half-cycles:
///
/// While ẋ > 0 the friction is −F, so the motion is the negative-damped
/// oscillation about x_c = −F/k: from rest at x = −A, with ζ = c/(2√(km)),
/// ω_d = ω_n√(1 − ζ²), x − x_c = −(A − F/k) e^{−ζω_n t}(cos ω_d t +
/// (ζω_n/ω_d) sin ω_d t), and ẋ = (A − F/k)(ω_n²/ω_d) e^{−ζω_n t} sin ω_d t
/// stays positive until t = π/ω_d, where the mass is at rest at x_c + ρ(A −
/// F/k), ρ = exp(−πζ/√(1 − ζ²)) > 1. There the spring force kA exceeds F, so
/// it does not stick, and the next half is the mirror image. The cycle is
/// symmetric when the half-cycle returns A: A = (F/k)(ρ + 1)/(ρ − 1), period
/// T = 2π/ω_d exactly. The half-cycle map A ↦ ρA − (F/k)(ρ + 1) has slope ρ,
/// so the non-trivial Floquet multiplier is ρ² > 1: the cycle is unstable
/// (the boundary of the friction-stuck centre's basin), and A decreases
/// monotonically as c falls, so there is no fold.
///
/// The code integrates the regularised law F tanh(v/δ), δ = ε·2πf·A_e. Its
/// centre is a damper c + F/δ, so the branch starts at the Hopf point c_H =
/// −F/δ, ω = ω_n (exactly). Along the branch the velocity amplitude R = ω_n A
/// grows (R/δ = (4/π)(ζ_H/ζ) at first order), and the regularisation's error
/// falls as (δ/R)²: near each of the two turning points the rate passes zero
/// at the acceleration a ≈ ω_n²A, and tanh withholds the work
/// (F/a)·2∫₀^∞ v(1 − tanh(v/δ)) dv = (π²/12) Fδ²/a of the friction's 4FA, so
/// the energy balance gives A_reg/A − 1 ≈ −(π²/24)(δ/R)² at first order in δ/R
/// (and in ζ). The test asserts that prediction wherever R/δ ≥ 8, to its own
/// error: relative 2(|ζ| + (δ/R)²) of it (the measured departures are 6 % at
/// ζ = −0.07, 19 % at ζ = −0.15, both at R/δ = 8.6), plus 3e-5 for the mesh
/// (80 intervals; the floor the large cycles reach, 2e-5); the period within
/// (2|ζ| + 0.05)(δ/R)² and the multiplier ρ² within (4|ζ| + 0.5)(δ/R)²
/// (bounds of the same order, their coefficients measured: 0.27 and 0.07 for
/// the period at ζ = −0.15 and −0.07), each plus 2e-5; and the convergence as
/// ε halves (the multiplier's mesh floor 5e-5 where R/δ ≤ 100).
/// The mesh's allowance 3e-5 is its floor at ε = 0.1; at ε = 0.05 the
/// switching is twice as sharp and the floor about 3e-5 itself, so 6e-5.
#[test]
fn coulomb_negative_damping_branch_is_the_exact_cycle() {
    let m = load("coulomb_negative_damping.model");
    let v = params::resolve(&m, None, &[]).expect("set");
    let at = |name: &str| v.values[m.parameter_index(name).expect(name)];
    let (mass, k, f) = (at("m"), at("k"), at("f"));
    let wn = (k / mass).sqrt();
    let reference_rate = 2.0 * PI * at("f_e") * at("a_e");
    // The relative amplitude error at c = −1 for each ε.
    let mut at_minus_one = Vec::new();
    for eps in [0.1, 0.05] {
        let delta = eps * reference_rate;
        let c_h = -f / delta;
        let vary = Vary::parse(&format!("c={}..-0.05", 1.2 * c_h)).expect("vary");
        let s = coulomb_settings(eps, 80);
        let d = parameter::parameter_branches(&m, &v, &vary, 100.0, &[], 400, &s).expect("d");
        let h = d.hopf.as_ref().expect("a Hopf point in c");
        assert!(
            (h.parameter - c_h).abs() < 1e-8 * c_h.abs(),
            "{}",
            h.parameter
        );
        assert!((h.omega - wn).abs() < 1e-6 * wn, "{}", h.omega);
        let (origin, b) = &d.branches[0];
        assert_eq!(*origin, Origin::Hopf);
        assert_eq!(b.end, "the branch left the parameter range");
        let mut compared = 0;
        let mut prev: Option<f64> = None;
        for p in &b.points {
            let c = p.orbit.parameter;
            let a = p.orbit.amplitude(0);
            // No fold: A rises monotonically with c, and every cycle is
            // unstable (one multiplier outside the unit circle).
            if let Some(pa) = prev {
                assert!(a > pa, "c {c}: A {a} after {pa}");
            }
            prev = Some(a);
            assert!(!p.fold && !p.stable && p.unstable_multipliers == 1, "c {c}");
            let (ae, te, me) = coulomb_exact(mass, k, c, f);
            let ratio = delta / (wn * ae);
            if ratio > 1.0 / 8.0 {
                continue;
            }
            compared += 1;
            let pred = -PI * PI / 24.0 * ratio * ratio;
            let rel = a / ae - 1.0;
            // The prediction's own error: first order in ζ and in (δ/R)².
            let zeta = c / (2.0 * (k * mass).sqrt());
            assert!(
                (rel - pred).abs() <= 2.0 * (zeta.abs() + ratio * ratio) * pred.abs() + 6e-5,
                "ε {eps} c {c}: A {a} exact {ae}: {rel:e} against {pred:e}"
            );
            let period = p.orbit.period / te - 1.0;
            assert!(
                period.abs() <= (2.0 * zeta.abs() + 0.05) * ratio * ratio + 2e-5,
                "ε {eps} c {c}: T {} exact {te}",
                p.orbit.period
            );
            // The non-trivial multiplier: the one farthest from 1.
            let mu = p
                .multipliers
                .iter()
                .map(|z| z.0.hypot(z.1))
                .max_by(|x, y| (x - 1.0).abs().total_cmp(&(y - 1.0).abs()))
                .expect("multipliers");
            // The multiplier where the mesh resolves the switch (R/δ ≤ 100
            // at 80 intervals; beyond, its error grows as the switch
            // sharpens: 5.4e-5 at R/δ = 450).
            assert!(
                ratio < 0.01
                    || (mu / me - 1.0).abs() <= (4.0 * zeta.abs() + 0.5) * ratio * ratio + 5e-5,
                "ε {eps} c {c}: multiplier {mu} exact {me}"
            );
        }
        assert!(compared > 30, "ε {eps}: {compared} points compared");
        // The orbit at c = −1 (Newton's method at fixed c from the nearest
        // point of the branch).
        let near = b
            .points
            .iter()
            .min_by(|x, y| {
                (x.orbit.parameter + 1.0)
                    .abs()
                    .total_cmp(&(y.orbit.parameter + 1.0).abs())
            })
            .expect("points");
        let field =
            parameter::ParameterField::new(&m, &v.values, &vary, 100.0, eps).expect("field");
        let mut g = near.orbit.clone();
        g.parameter = -1.0;
        let (x, _) =
            railstab::cycles::continuation::orbit_at(&field, &g, 1e-10, 20).expect("orbit");
        at_minus_one.push(x.amplitude(0) / coulomb_exact(mass, k, -1.0, f).0 - 1.0);
    }
    // Halving ε quarters the error (the (δ/R)² law; within 15 %).
    let q = at_minus_one[0] / at_minus_one[1];
    assert!((q - 4.0).abs() < 0.6, "{at_minus_one:?}: ratio {q}");
}

/// The nonlinear wheelset's branch in the conicity at a fixed speed above the
/// fold: from the Hopf point of the centre in λ1 it passes through the cycle
/// the speed branch has at that speed and the set's λ1 (the same cycle, found
/// by two continuations in different parameters: agreement to Newton's
/// tolerance), and the branches seeded from the speed branch's cycles fold
/// where the Hopf-started one does.
#[test]
fn wheelset_conicity_branch_passes_through_the_speed_branch() {
    let m = model::find("wheelset_3dof/nonlinear").expect("model");
    let v = params::resolve(m, None, &[]).expect("set");
    let s = Settings::default();
    let (lo, hi) = (
        railstab::speed::mph_to_fps(250.0),
        railstab::speed::mph_to_fps(330.0),
    );
    let d = railstab::cycles::vehicle::limit_cycles(m, &v, lo, hi, &s).expect("speed branch");
    let speed = railstab::speed::mph_to_fps(310.0);
    let vfield =
        railstab::cycles::vehicle::VehicleField::new(m, &v.values, s.regularisation).expect("f");
    let seeds = parameter::cycles_at_speed(&vfield, &d, speed);
    // Above the fold and the Hopf speed the speed branch has one cycle at
    // 310 mph: the large stable one.
    assert_eq!(seeds.len(), 1);
    let vary = Vary::parse("lambda1*=0.8..1.2").expect("vary");
    let pd = parameter::parameter_branches(m, &v, &vary, speed, &seeds, 100, &s).expect("pd");
    // The linear critical speed falls as λ1 rises: the Hopf point in λ1 at
    // 310 mph lies below the set's value.
    let h = pd.hopf.as_ref().expect("Hopf in λ1");
    assert!(h.parameter < 1.0 && h.parameter > 0.85, "{}", h.parameter);
    let (origin, hb) = &pd.branches[0];
    assert_eq!(*origin, Origin::Hopf);
    // Subcritical in λ1 too: one fold, at the flange.
    let folds: Vec<_> = hb.points.iter().filter(|p| p.fold).collect();
    assert_eq!(folds.len(), 1, "{}", hb.end);
    // Where the Hopf branch crosses λ1/λ10 = 1: Newton's method there gives
    // the speed branch's cycle at 310 mph.
    let i = (1..hb.points.len())
        .find(|&i| {
            (hb.points[i - 1].orbit.parameter - 1.0) * (hb.points[i].orbit.parameter - 1.0) <= 0.0
        })
        .expect("the branch crosses the set's value");
    let field =
        parameter::ParameterField::new(m, &v.values, &vary, speed, s.regularisation).expect("f");
    let mut g = hb.points[i].orbit.clone();
    g.parameter = 1.0;
    let (x, _) = railstab::cycles::continuation::orbit_at(&field, &g, 1e-10, 20).expect("orbit");
    let (y, c) = (&seeds[0], &d.measure.coefficients);
    // The same discrete equations but for the orbit's phase against the
    // uniform mesh, which the phase condition fixes differently in the two
    // continuations: agreement to the mesh's error (measured 9e-7 in the
    // period with 40 intervals).
    assert!(
        (x.period - y.period).abs() < 1e-5 * y.period,
        "T {} against {}",
        x.period,
        y.period
    );
    // The amplitude is sampled (collocation::AMPLITUDE_SAMPLES points an
    // interval), so its peak is found to about 1 − cos(π/(40·S)) against the
    // phase: 1e-4 measured.
    assert!(
        (x.amplitude_along(c) - y.amplitude_along(c)).abs() < 5e-4 * y.amplitude_along(c),
        "A {} against {}",
        x.amplitude_along(c),
        y.amplitude_along(c)
    );
    // The seeded branches: towards smaller λ1 the stable cycle shrinks to
    // the same fold.
    let fold = folds[0].fold_parameter.expect("estimate");
    let seeded: Vec<f64> = pd.branches[1..]
        .iter()
        .flat_map(|(_, b)| b.points.iter())
        .filter(|p| p.fold)
        .filter_map(|p| p.fold_parameter)
        .collect();
    assert_eq!(seeded.len(), 1, "{seeded:?}");
    // The fold is a corner of the branch (the flange closes there), which the
    // parabola through three points locates only to the step: from the two
    // sides 0.9485 and 0.9475.
    assert!((seeded[0] - fold).abs() < 2e-3, "{seeded:?} against {fold}");
}

/// The fold curve of the nonlinear wheelset in μ: at the set's μ it is the
/// speed branch's fold, and it obeys the model's exact scaling. The
/// nonlinear laws are the deadband spring k(|d| − g) and the creep's
/// saturation μN·h(|F|/μN), both homogeneous of degree one in (d, g) and
/// (F, μ) (no profile table in this model, no friction regularisation), and
/// the rest is linear: x(t) a cycle at (V, g, μ) makes s·x(t) one at (V, sg,
/// sμ). So the fold speed at (2g, 2μ) is the fold speed at (g, μ), exactly;
/// with the arclength norm's displacement scale doubled too the continuation
/// takes the same steps, and the two agree to the fold's location error.
#[test]
fn wheelset_fold_curve_is_the_speed_fold_and_scales_with_the_clearance() {
    let m = model::find("wheelset_3dof/nonlinear").expect("model");
    let v = params::resolve(m, None, &[]).expect("set");
    let s = Settings::default();
    let (lo, hi) = (
        railstab::speed::mph_to_fps(250.0),
        railstab::speed::mph_to_fps(330.0),
    );
    let d = railstab::cycles::vehicle::limit_cycles(m, &v, lo, hi, &s).expect("speed branch");
    let mu0 = v.values[m.parameter_index("mu").expect("mu")];
    let g0 = v.values[m.parameter_index("g_fl").expect("g_fl")];
    let vary = Vary::parse("mu=0.1..0.6").expect("vary");
    let at = [0.15, mu0, 0.6];
    let curve = parameter::fold_curve(m, &v, &vary, &at, lo, hi, &s).expect("curve");
    assert_eq!(curve[1].fold_fps, d.fold_speeds());
    assert_eq!(curve[1].nonlinear_critical_fps, d.nonlinear_critical_fps());
    // Twice the clearance, twice μ, twice the norm's displacements.
    let doubled = with(m, &v, &[("g_fl", 2.0 * g0)]);
    let s2 = Settings {
        displacement_scale: 2.0 * s.displacement_scale,
        max_amplitude: 2.0 * s.max_amplitude,
        ..s.clone()
    };
    let twice: Vec<f64> = at.iter().map(|x| 2.0 * x).collect();
    let curve2 = parameter::fold_curve(m, &doubled, &vary, &twice, lo, hi, &s2).expect("curve");
    for (a, b) in curve.iter().zip(&curve2) {
        assert_eq!(a.fold_fps.len(), 1, "μ {}: {:?}", a.parameter, a.fold_fps);
        assert_eq!(b.fold_fps.len(), 1, "μ {}: {:?}", b.parameter, b.fold_fps);
        let (va, vb) = (a.fold_fps[0], b.fold_fps[0]);
        assert!(
            (va - vb).abs() < 1e-6 * va,
            "μ {}: fold {va} ft/s, at (2g, 2μ) {vb} ft/s",
            a.parameter
        );
        let (aa, ab) = (a.fold_amplitudes[0], b.fold_amplitudes[0]);
        // The fold's point (not an estimate): the corrector's tolerance
        // (1e-7) on the nearly singular system there.
        assert!((ab - 2.0 * aa).abs() < 1e-4 * aa, "amplitudes {aa} {ab}");
    }
    // More friction: the creep saturates later, the fold nearer the Hopf
    // speed (the linear critical speed, which μ does not change).
    assert!(
        curve[0].fold_fps[0] < curve[1].fold_fps[0] && curve[1].fold_fps[0] < curve[2].fold_fps[0]
    );
    for c in &curve {
        assert_eq!(c.linear_critical_fps, d.linear_critical_fps);
    }
}

fn with(m: &model::Model, v: &params::Values, set: &[(&str, f64)]) -> params::Values {
    let o: Vec<params::Override> = set
        .iter()
        .map(|(n, x)| params::Override::Set((*n).to_string(), *x))
        .collect();
    railstab::numeric::sweep::with_overrides(m, v, &o).expect("overrides")
}
