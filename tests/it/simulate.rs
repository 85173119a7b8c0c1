//! Checks of the simulation itself (issue 16, item 5): a linear model's free
//! decay against its eigenvalue, the energy of a conservative system, the
//! independence from the step tolerance, a nonlinear force law against its
//! closed form, and the command line.

use railstab::matrices::Split;
use railstab::model::{self, Model, params};
use railstab::nonlinear::Forces;
use railstab::numeric::analysis::{self, ModeKind};
use railstab::simulate::{self, History, Initial, Options, Speed, System};
use railstab::speed::mph_to_fps;

use crate::{root, run};

fn options(duration: f64, rtol: f64) -> Options {
    Options {
        duration,
        output_step: Options::OUTPUT_STEP,
        rtol,
        progress: false,
        geometry: None,
        regularisation: railstab::nonlinear::FRICTION_REGULARISATION,
    }
}

/// The eigenvalue s = σ + iω of a sampled history that is one damped mode:
/// every coordinate satisfies q_{k+1} = a q_k + b q_{k−1} with
/// a = 2 e^{σΔ} cos ωΔ and b = −e^{2σΔ} exactly (Prony's method with two
/// terms); a and b by least squares over every sample of every coordinate.
fn prony(h: &History, dt: f64) -> (f64, f64) {
    let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let n = h.q[0].len();
    for i in 0..n {
        for k in 1..h.q.len() - 1 {
            let (x1, x0, y) = (h.q[k][i], h.q[k - 1][i], h.q[k + 1][i]);
            s11 += x1 * x1;
            s12 += x1 * x0;
            s22 += x0 * x0;
            r1 += x1 * y;
            r2 += x0 * y;
        }
    }
    let det = s11 * s22 - s12 * s12;
    let a = (r1 * s22 - r2 * s12) / det;
    let b = (s11 * r2 - s12 * r1) / det;
    // z² − a z − b = 0, z = e^{sΔ} = ρ e^{iθ}: ρ² = −b, 2ρ cos θ = a.
    let rho = (-b).sqrt();
    let theta = (a / (2.0 * rho)).acos();
    (rho.ln() / dt, theta / dt)
}

#[test]
fn free_decay_matches_the_least_damped_eigenvalue() {
    let m = model::find("half_car_11dof").expect("model");
    let v = params::resolve(m, Some("rbt"), &[]).expect("set");
    let speed = mph_to_fps(60.0);
    let modes = analysis::modes(m, &v, speed).expect("modes");
    let mode = &modes[0];
    assert_eq!(
        mode.kind,
        ModeKind::Oscillatory,
        "the least-damped mode oscillates"
    );
    // Started on the mode: q = Re(x), q̇ = Re(s x), scaled to 0.01 at its largest.
    let big = mode
        .vector
        .iter()
        .fold(0.0f64, |a, (r, i)| a.max(r.hypot(*i)));
    let f = 0.01 / big;
    let n = m.n();
    let mut y0 = vec![0.0; 2 * n];
    for (k, (r, i)) in mode.vector.iter().enumerate() {
        y0[k] = f * r;
        y0[n + k] = f * (mode.re * r - mode.im * i);
    }
    let split = m.split(&v.values);
    let forces = railstab::nonlinear::NoForces;
    let system = System::new(&split, forces, Speed::Constant(speed)).expect("system");
    let h = simulate::simulate(&system, &y0, &options(15.0, 1e-9)).expect("run");
    let (sigma, omega) = prony(&h, Options::OUTPUT_STEP);
    let (de, dw) = (
        (sigma - mode.re).abs() / mode.re.abs(),
        (omega - mode.im).abs() / mode.im,
    );
    eprintln!(
        "eigenvalue {:.6} ± {:.6}i, fitted {sigma:.6} ± {omega:.6}i: decay rate off by {de:.2e}, frequency by {dw:.2e} ({} steps, {} rejected)",
        mode.re, mode.im, h.steps.accepted, h.steps.rejected
    );
    assert!(
        de < 1e-3 && dw < 1e-3,
        "decay rate {de:.2e}, frequency {dw:.2e}"
    );
}

#[test]
fn an_undamped_system_keeps_its_energy() {
    let path = root().join("tests/models/runtime/two_masses.model");
    let m: &Model =
        model::file::load_one(&path, None, &Default::default(), &mut |_| {}).expect("model file");
    let v = params::resolve(m, None, &[]).expect("set");
    let mats = m.matrices(&v.values, 1.0);
    let n = m.n();
    let energy = |q: &[f64], qd: &[f64]| {
        let mut e = 0.0;
        for i in 0..n {
            for j in 0..n {
                e += 0.5 * (qd[i] * mats.m[i * n + j] * qd[j] + q[i] * mats.k[i * n + j] * q[j]);
            }
        }
        e
    };
    let initial = [
        Initial::parse("x1=0.1").expect("initial"),
        Initial::parse("x2'=-0.5").expect("initial"),
    ];
    for rtol in [1e-6, 1e-8, 1e-10] {
        let h = simulate::run(
            m,
            &v.values,
            Speed::Constant(10.0),
            &initial,
            &options(20.0, rtol),
        )
        .expect("run");
        let e0 = energy(&h.q[0], &h.qdot[0]);
        let drift =
            h.q.iter()
                .zip(&h.qdot)
                .map(|(q, qd)| (energy(q, qd) - e0).abs() / e0)
                .fold(0.0f64, f64::max);
        eprintln!(
            "rtol {rtol:e}: energy within {drift:.2e} of its start over 20 s ({} steps)",
            h.steps.accepted
        );
        assert!(
            drift < 100.0 * rtol,
            "rtol {rtol:e}: energy drifts by {drift:.2e}"
        );
    }
}

/// The largest |q_i| of each coordinate over the last second, relative to the
/// largest of them.
fn final_amplitudes(h: &History) -> Vec<f64> {
    let from = h
        .time
        .iter()
        .position(|t| *t >= h.time.last().unwrap() - 1.0)
        .unwrap();
    let n = h.q[0].len();
    let amp: Vec<f64> = (0..n)
        .map(|i| h.q[from..].iter().fold(0.0f64, |m, q| m.max(q[i].abs())))
        .collect();
    amp
}

#[test]
fn halving_the_tolerance_changes_amplitudes_by_less_than_0_1_percent() {
    let m = model::find("half_car_11dof").expect("model");
    let v = params::resolve(m, Some("rbt"), &[]).expect("set");
    let initial = [Initial::parse("x_w1=0.01").expect("initial")];
    // Below the critical speed (79.95 mph) and above it.
    for mph in [60.0, 100.0] {
        let at = |rtol| {
            simulate::run(
                m,
                &v.values,
                Speed::Constant(mph_to_fps(mph)),
                &initial,
                &options(10.0, rtol),
            )
            .expect("run")
        };
        let (a, b) = (at(1e-8), at(5e-9));
        let (fa, fb) = (final_amplitudes(&a), final_amplitudes(&b));
        let top = fa.iter().fold(0.0f64, |m, x| m.max(*x));
        let worst = fa
            .iter()
            .zip(&fb)
            .map(|(x, y)| (x - y).abs() / top)
            .fold(0.0f64, f64::max);
        eprintln!(
            "{mph} mph: final amplitudes change by {worst:.2e} of the largest ({:.3e}) with the tolerance halved ({} and {} steps)",
            top, a.steps.accepted, b.steps.accepted
        );
        assert!(worst < 1e-3, "{mph} mph: {worst:.2e}");
    }
}

/// Coulomb friction F sign(ẋ) on coordinate 0, regularised as F tanh(ẋ/ε).
struct Friction {
    force: f64,
    eps: f64,
}

impl Forces for Friction {
    fn add(&self, _speed: f64, _q: &[f64], qdot: &[f64], out: &mut [f64]) {
        out[0] += self.force * (qdot[0] / self.eps).tanh();
    }
    fn is_empty(&self) -> bool {
        false
    }
}

#[test]
fn coulomb_friction_decays_linearly_as_its_closed_form() {
    // m ẍ + k x + F sign(ẋ) = 0 from x0 at rest: each half cycle (π/ω, ω² = k/m)
    // ends at rest 2F/k closer to zero, until |x| < F/k, where it sticks.
    let (m, k, force, x0): (f64, f64, f64, f64) = (2.0, 50.0, 0.4, 0.1);
    let omega = (k / m).sqrt();
    let parts = [(('M', 0), vec![m]), (('K', 0), vec![k])]
        .into_iter()
        .collect();
    let split = Split::from_parts(1, &parts);
    // ε: 10⁻⁴ of the peak rate ω x0.
    let friction = Friction {
        force,
        eps: 1e-4 * omega * x0,
    };
    let system = System::new(&split, &friction, Speed::Constant(1.0)).expect("system");
    let half = std::f64::consts::PI / omega;
    let h = simulate::simulate(&system, &[x0, 0.0], &options(5.0 * half, 1e-8)).expect("run");
    let step = 2.0 * force / k;
    for j in 1..=5 {
        // The extremum of the j-th half cycle, near t = j π/ω.
        let near = |t: f64| (t - j as f64 * half).abs() < 0.25 * half;
        let peak = h
            .time
            .iter()
            .zip(&h.q)
            .filter(|(t, _)| near(**t))
            .map(|(_, q)| q[0].abs())
            .fold(0.0f64, f64::max);
        let expected = x0 - j as f64 * step;
        eprintln!("half cycle {j}: |x| = {peak:.6}, closed form {expected:.6}");
        assert!(
            (peak - expected).abs() < 2e-3 * x0,
            "half cycle {j}: {peak} against {expected}"
        );
    }
    eprintln!(
        "regularised friction: {} steps, {} rejected, {} evaluations",
        h.steps.accepted, h.steps.rejected, h.steps.evaluations
    );
}

#[test]
fn simulate_json_shape_and_errors() {
    let (code, out, err) = run(&[
        "simulate",
        "wheelset_2dof",
        "--speed",
        "100",
        "--initial",
        "x=0.01",
        "--initial",
        "psi'=0.001",
        "--duration",
        "0.1",
        "--output-step",
        "0.01",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).expect("json");
    let t = v["time_s"].as_array().expect("time_s");
    assert_eq!(t.len(), 11);
    assert_eq!(t[10].as_f64(), Some(0.1));
    let c = v["coordinates"].as_object().expect("coordinates");
    assert_eq!(c.keys().collect::<Vec<_>>(), ["psi", "x"]);
    assert_eq!(c["x"][0].as_f64(), Some(0.01));
    assert!(c.values().all(|x| x.as_array().map(Vec::len) == Some(11)));
    // The same bytes again.
    assert_eq!(
        run(&[
            "simulate",
            "wheelset_2dof",
            "--speed",
            "100",
            "--initial",
            "x=0.01",
            "--initial",
            "psi'=0.001",
            "--duration",
            "0.1",
            "--output-step",
            "0.01",
            "--json",
        ])
        .1,
        out
    );
    for (args, says) in [
        (
            vec!["--speed", "100", "--initial", "y=0.01", "--duration", "1"],
            "unknown coordinate `y`",
        ),
        (vec!["--speed", "100", "--duration", "-1"], "`-1`"),
        (vec!["--speed", "100", "--duration", "0"], "`0`"),
        (vec!["--ramp", "120..20mph", "--duration", "1"], "--over"),
        (
            vec!["--ramp", "20..20", "--over", "1", "--duration", "1"],
            "equal ends",
        ),
        (
            vec!["--speed", "100", "--initial", "x", "--duration", "1"],
            "malformed --initial `x`",
        ),
        (
            vec!["--speed", "100", "--initial", "x=1,x=2", "--duration", "1"],
            "twice",
        ),
        (
            vec!["--speed", "100", "--duration", "1", "--plot", "a.txt"],
            "--plot `a.txt`",
        ),
    ] {
        let mut all = vec!["simulate", "wheelset_2dof"];
        all.extend(args);
        let (code, out, err) = run(&all);
        assert_eq!(code, 2, "{all:?}");
        assert!(out.is_empty(), "{all:?}: {out}");
        assert_eq!(err.lines().count(), 1, "{all:?}: {err}");
        assert!(err.contains(says), "{all:?}: {err}");
    }
}

#[test]
fn a_ramp_reports_its_speed_and_files_are_written() {
    let dir = crate::scratch("simulate_ramp");
    let (csv, svg) = (dir.join("run.csv"), dir.join("run.svg"));
    let (code, out, err) = run(&[
        "simulate",
        "half_car_11dof",
        "--params",
        "rbt",
        "--ramp",
        "100..60mph",
        "--over",
        "1s",
        "--initial",
        "x_w1=0.01",
        "--duration",
        "2",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("RADAU5:") && out.contains("x_w1"), "{out}");
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("time_s,speed_mph,x_w1,"));
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(first[0], 0.0);
    assert!((first[1] - 100.0).abs() < 1e-9);
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(last[0], 2.0);
    assert!((last[1] - 60.0).abs() < 1e-9);
    assert!(std::fs::read_to_string(&svg).expect("svg").contains("<svg"));
}

/// A force law that breaks down past |x| = 0.05.
struct Breaks;

impl Forces for Breaks {
    fn add(&self, _speed: f64, q: &[f64], _qdot: &[f64], out: &mut [f64]) {
        if q[0].abs() > 0.05 {
            out[0] = f64::NAN;
        }
    }
    fn is_empty(&self) -> bool {
        false
    }
}

#[test]
fn an_integrator_failure_is_an_error_naming_time_and_speed() {
    let parts = [(('M', 0), vec![2.0]), (('K', 0), vec![50.0])]
        .into_iter()
        .collect();
    let split = Split::from_parts(1, &parts);
    let system = System::new(&split, &Breaks, Speed::Constant(mph_to_fps(30.0))).expect("system");
    let e = simulate::simulate(&system, &[0.1, 0.0], &options(1.0, 1e-8)).unwrap_err();
    eprintln!("{e}");
    assert!(
        e.0.starts_with("the integration failed at t = ") && e.0.contains("(30.00 mph)"),
        "{e}"
    );
}

#[test]
fn a_falling_ramp_through_the_stiff_start_completes() {
    // differential-equations 0.7's RADAU5 kept stale Newton matrices on
    // rejections: this run ended in a step-size underflow at 0.016 s.
    let m = model::find("half_car_11dof").expect("model");
    let v = params::resolve(m, Some("rbt"), &[]).expect("set");
    let ramp = Speed::Ramp {
        from: mph_to_fps(120.0),
        to: mph_to_fps(20.0),
        over: 6.0,
    };
    let initial = [Initial::parse("x_w1=0.01").expect("initial")];
    let h = simulate::run(m, &v.values, ramp, &initial, &options(1.0, 1e-8)).expect("run");
    assert_eq!(h.time.len(), 501);
    assert!((railstab::speed::fps_to_mph(h.speed[500]) - (120.0 - 100.0 / 6.0)).abs() < 1e-9);
}
