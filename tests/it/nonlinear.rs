//! The nonlinear elements (issue 16): the nonlinear vehicles linearise to the
//! report's, and each law does what its closed form says.

use railstab::model::{self, params};
use railstab::nonlinear::{Forces, shen_hedrick_elkins};

/// The built-in models that have a `nonlinear` variant.
const NONLINEAR: [&str; 3] = ["wheelset_3dof", "half_car_11dof", "vehicle_23dof"];

/// Item 2 of issue 16: every nonlinear element linearised about the centred
/// position (friction replaced by its equivalent viscous damping at the
/// stated amplitude and frequency, a clearance spring by no force, saturating
/// creep by Kalker's slope) gives back the generated linear matrices: for
/// every set of every model with a nonlinear variant, M, C and K of
/// `MODEL/nonlinear` equal those of `MODEL` element by element at three
/// speeds, relative 1e-12 of the element (the friction force (π/4)ωA·D and its
/// equivalent 4F/(πωA) round-trip D to a few ulps; sums of several elements'
/// terms round in a different order).
#[test]
fn nonlinear_variants_linearise_to_the_linear_models() {
    for name in NONLINEAR {
        let linear = model::find(name).expect("model");
        let nl = model::find(&format!("{name}/nonlinear")).expect("variant");
        assert!(
            !nl.nonlinear.is_empty(),
            "{name}/nonlinear has no nonlinear elements"
        );
        assert!(linear.nonlinear.is_empty(), "{name} has nonlinear elements");
        for set in &linear.sets {
            let v = params::resolve(linear, Some(&set.name), &[]).expect("set");
            let w = params::resolve(nl, Some(&set.name), &[]).expect("set");
            for speed in [10.0, 100.0, 300.0] {
                let a = linear.matrices(&v.values, speed);
                let b = nl.matrices(&w.values, speed);
                for (what, x, y) in [("M", &a.m, &b.m), ("C", &a.c, &b.c), ("K", &a.k, &b.k)] {
                    for (i, (p, q)) in x.iter().zip(y).enumerate() {
                        let tol = 1e-12 * p.abs().max(q.abs());
                        assert!(
                            (p - q).abs() <= tol,
                            "{name} set {} at {speed} ft/s: {what}[{}, {}] linear {p:e}, nonlinear variant {q:e}",
                            set.name,
                            i / a.n,
                            i % a.n
                        );
                    }
                }
            }
        }
    }
}

/// The nonlinear variant's generated matrices lack exactly the friction
/// elements' dampers (which the runtime adds as their equivalents): a
/// simulation integrates those beside the laws. At rest the forces vanish,
/// and small motions inside the clearances at low creepage give forces close
/// to the linear elements' (the laws' slopes at zero), except friction.
#[test]
fn the_laws_vanish_at_rest_and_contact_saturates_by_shen_hedrick_elkins() {
    let nl = model::find("wheelset_3dof/nonlinear").expect("variant");
    let v = params::resolve(nl, Some("table_3_1"), &[]).expect("set");
    let el = nl.nonlinear_elements(&v.values).expect("elements");
    let n = nl.n();
    let mut f = vec![0.0; n];
    el.add(100.0, &vec![0.0; n], &vec![0.0; n], &mut f);
    assert!(f.iter().all(|x| *x == 0.0), "forces at rest: {f:?}");
    // A small lateral displacement: within the clearance, creep far from
    // saturation: the corrections are second order in it.
    let mut q = vec![0.0; n];
    q[0] = 1e-4;
    el.add(100.0, &q, &vec![0.0; n], &mut f);
    let small = f.iter().map(|x| x.abs()).fold(0.0, f64::max);
    q[0] = 2e-4;
    let mut f2 = vec![0.0; n];
    el.add(100.0, &q, &vec![0.0; n], &mut f2);
    let twice = f2.iter().map(|x| x.abs()).fold(0.0, f64::max);
    assert!(
        small > 0.0 && (twice / small - 4.0).abs() < 0.05,
        "saturation correction not quadratic: {small:e} then {twice:e}"
    );
    // Shen-Hedrick-Elkins: the resultant μN(β − β²/3 + β³/27) up to β = 3, μN beyond.
    for (beta, expect) in [
        (0.5, 0.5 - 0.25 / 3.0 + 0.125 / 27.0),
        (3.0, 1.0),
        (6.0, 1.0),
    ] {
        let got = beta * shen_hedrick_elkins(beta, 1.0);
        assert!(
            (got - expect).abs() < 1e-15,
            "β {beta}: {got} against {expect}"
        );
    }
}

/// A wheelset pushed past its flangeway clearance meets the rail's stiffness:
/// the flange force is k_FL (|y| − g_FL) against the motion, zero inside.
#[test]
fn flange_deadband() {
    let nl = model::find("wheelset_3dof/nonlinear").expect("variant");
    let v = params::resolve(nl, Some("table_3_1"), &[]).expect("set");
    let at = |name: &str| {
        let i = nl.parameter_index(name).expect("parameter");
        v.values[i]
    };
    let (k, gap) = (at("k_fl"), at("g_fl"));
    // Creep far from saturation (μ large): only the flange is nonlinear.
    let mut values = v.values.clone();
    values[nl.parameter_index("mu").expect("mu")] = 1e9;
    let el = nl.nonlinear_elements(&values).expect("elements");
    let n = nl.n();
    let lateral_force = |y: f64| {
        let mut q = vec![0.0; n];
        q[0] = y;
        let mut f = vec![0.0; n];
        el.add(100.0, &q, &vec![0.0; n], &mut f);
        f[0]
    };
    let inside = lateral_force(0.5 * gap);
    let outside = lateral_force(gap + 0.01);
    assert!(
        inside.abs() < 1e-6 * k * gap,
        "force inside the clearance: {inside}"
    );
    let expect = k * 0.01;
    assert!(
        (outside - expect).abs() < 1e-3 * expect,
        "flange force {outside} against k_FL (y − g_FL) = {expect}"
    );
}

/// Profile contact: a table of a cone's geometry (r_σ − r0 = σ λ1 y,
/// δ_σ − δ0 = σ Δ1 y/a, the linear model's) changes no force; the table of
/// S1002 wheels on 60E1 rails (src/contact, EN 13715 and EN 13674-1; gauge
/// 1437 mm, where the contact point does not jump at the centre), with the
/// set's λ1, Δ1 replaced by the same profiles' derivatives at the centre,
/// changes the forces by second order in y near the centre, and at 6 mm,
/// where the pair's rolling radius is more than 10 % from λ1 y, by more than
/// ten times what it does at 0.5 mm (the creep forces saturate in both).
#[test]
fn profile_tables_reduce_to_the_linear_geometry() {
    use railstab::contact::{self, geometry, profile};
    use railstab::nonlinear::ContactTable;
    let nl = model::find("wheelset_3dof/nonlinear").expect("variant");
    let v = params::resolve(nl, Some("table_3_1"), &[]).expect("set");
    let at = |values: &[f64], name: &str| values[nl.parameter_index(name).expect("parameter")];
    let (lambda1, delta1, a) = (
        at(&v.values, "lambda1"),
        at(&v.values, "delta1"),
        at(&v.values, "a"),
    );
    let ys: Vec<f64> = (-100..=100).map(|k| k as f64 * 1e-4).collect();
    let cone = ContactTable {
        radius: [
            ys.iter().map(|y| lambda1 * y).collect(),
            ys.iter().map(|y| -lambda1 * y).collect(),
        ],
        angle: [
            ys.iter().map(|y| delta1 * y / a).collect(),
            ys.iter().map(|y| -delta1 * y / a).collect(),
        ],
        y: ys,
        source: "a cone".into(),
    };
    let n = nl.n();
    let forces = |el: &railstab::nonlinear::Elements, y: f64| {
        let mut q = vec![0.0; n];
        q[0] = y;
        q[1] = 2e-4;
        let qd = vec![0.01; n];
        let mut f = vec![0.0; n];
        el.add(100.0, &q, &qd, &mut f);
        f
    };
    let plain = nl.nonlinear_elements(&v.values).expect("elements");
    let mut coned = plain.clone();
    coned.geometry = Some(cone);
    for y in [1e-3, -4e-3] {
        let (p, c) = (forces(&plain, y), forces(&coned, y));
        for (x, z) in p.iter().zip(&c) {
            assert!(
                (x - z).abs() <= 1e-9 * x.abs().max(1.0),
                "cone at y = {y}: {p:?} against {c:?}"
            );
        }
    }
    let setup = geometry::Setup {
        wheel: profile::load("s1002", profile::Body::Wheel).expect("S1002"),
        rail: profile::load("60e1", profile::Body::Rail).expect("60E1"),
        gauge_mm: 1437.0,
        cant: geometry::DEFAULT_CANT,
        back_to_back_mm: geometry::DEFAULT_BACK_TO_BACK_MM,
        r0_mm: geometry::DEFAULT_R0_MM,
    };
    let g = geometry::Geometry::new(setup).expect("geometry");
    let lin = contact::linear(&g).expect("linear");
    let mut values = v.values.clone();
    values[nl.parameter_index("lambda1").expect("λ1")] = lin.lambda1;
    values[nl.parameter_index("delta1").expect("Δ1")] = lin.delta1;
    values[nl.parameter_index("a").expect("a")] = lin.a_mm / 304.8;
    let linear = nl.nonlinear_elements(&values).expect("elements");
    let mut profiled = linear.clone();
    profiled.geometry = Some(contact::table(&g, 12.0, 0.05, "S1002/60E1".into()).expect("table"));
    let diff = |y: f64| {
        let (p, c) = (forces(&linear, y), forces(&profiled, y));
        p.iter()
            .zip(&c)
            .map(|(x, z)| (x - z).abs())
            .fold(0.0, f64::max)
    };
    let (d1, d2, far) = (diff(0.5 / 304.8), diff(1.0 / 304.8), diff(6.0 / 304.8));
    assert!(
        d2 > 2.5 * d1 && d2 < 6.0 * d1,
        "not second order near the centre: {d1:e}, {d2:e}"
    );
    let table = profiled.geometry.as_ref().expect("table");
    let (dr, _) = table.at(0, 6.0 / 304.8);
    let linear_dr = lin.lambda1 * 6.0 / 304.8;
    assert!(
        (dr - linear_dr).abs() > 0.1 * linear_dr.abs(),
        "S1002/60E1 at 6 mm: r_L − r0 = {dr:e} ft, λ1 y = {linear_dr:e} ft"
    );
    assert!(
        far > 10.0 * d1,
        "S1002/60E1 at 6 mm: {far:e} against {d1:e} at 0.5 mm"
    );
}

/// The RBT half car with friction wedges, flange contact and saturating creep
/// (`half_car_11dof/nonlinear`, set rbt; its linear critical speed 79.95 mph):
/// from the front wheelset displaced by 0.02 ft, the motion dies out at
/// 60 mph and settles into a limit cycle at 100 mph, the truck hunting with
/// its wheelsets against the flanges (lateral amplitude above the flangeway
/// clearance g_FL = 9.1 mm). Halving the friction's regularisation moves the
/// cycle's amplitude by less than 1 % (measured: see README).
#[test]
fn rbt_half_car_dies_out_below_and_hunts_above_its_critical_speed() {
    use railstab::simulate::{self, Initial, Options, Speed};
    let nl = model::find("half_car_11dof/nonlinear").expect("variant");
    let v = params::resolve(nl, Some("rbt"), &[]).expect("set");
    let gap = v.values[nl.parameter_index("g_fl").expect("g_fl")];
    let x_t = nl
        .coordinates
        .iter()
        .position(|c| c.name == "x_t")
        .expect("x_t");
    let amplitude = |mph: f64, regularisation: f64| {
        let options = Options {
            duration: 12.0,
            output_step: Options::OUTPUT_STEP,
            rtol: Options::RTOL,
            progress: false,
            geometry: None,
            regularisation,
        };
        let initial = [Initial::parse("x_w1=0.02").expect("initial")];
        let h = simulate::run(
            nl,
            &v.values,
            Speed::Constant(railstab::speed::mph_to_fps(mph)),
            &initial,
            &options,
        )
        .expect("run");
        // The largest |x_t| over the last 2 s.
        let from = h.q.len() - 1000;
        h.q[from..].iter().map(|q| q[x_t].abs()).fold(0.0, f64::max)
    };
    let eps = railstab::nonlinear::FRICTION_REGULARISATION;
    let below = amplitude(60.0, eps);
    let above = amplitude(100.0, eps);
    assert!(below < 0.5 * gap, "60 mph: |x_t| {below} ft at the end");
    assert!(above > gap, "100 mph: |x_t| {above} ft, clearance {gap} ft");
    let halved = amplitude(100.0, eps / 2.0);
    assert!(
        (halved - above).abs() < 0.01 * above,
        "regularisation halved: {halved} against {above}"
    );
}

/// Below its linear critical speed the RBT half car's wedges stick and the
/// truck and car body oscillate together at about 0.7 Hz (the rigid
/// vehicle's kinematic frequency): at 30 mph a cycle of 0.0031 ft that the
/// friction's regularisation, halved, moves by less than 2 %, so it is the
/// stick-slip of the Coulomb law, not the regularisation's viscous core.
#[test]
#[ignore = "slow (two 30 s runs): .ci/run runs it"]
fn rbt_half_car_stick_slip_cycle_below_the_critical_speed() {
    use railstab::simulate::{self, Initial, Options, Speed};
    let nl = model::find("half_car_11dof/nonlinear").expect("variant");
    let v = params::resolve(nl, Some("rbt"), &[]).expect("set");
    let x_t = nl
        .coordinates
        .iter()
        .position(|c| c.name == "x_t")
        .expect("x_t");
    let amplitude = |regularisation: f64| {
        let options = Options {
            duration: 30.0,
            output_step: Options::OUTPUT_STEP,
            rtol: Options::RTOL,
            progress: false,
            geometry: None,
            regularisation,
        };
        let initial = [Initial::parse("x_w1=0.02").expect("initial")];
        let h = simulate::run(
            nl,
            &v.values,
            Speed::Constant(railstab::speed::mph_to_fps(30.0)),
            &initial,
            &options,
        )
        .expect("run");
        let from = h.q.len() - 1500;
        h.q[from..].iter().map(|q| q[x_t].abs()).fold(0.0, f64::max)
    };
    let eps = railstab::nonlinear::FRICTION_REGULARISATION;
    let (a, b) = (amplitude(eps), amplitude(eps / 2.0));
    eprintln!("30 mph: |x_t| {a:e} ft at ε, {b:e} ft at ε/2");
    assert!(a > 0.002 && a < 0.005, "30 mph cycle {a} ft");
    assert!(
        (a - b).abs() < 0.02 * a,
        "regularisation halved: {b} against {a}"
    );
}

/// Every built-in nonlinear variant simulates, at 0.8 and 1.2 times its
/// linear critical speed (of its first set), for 2 s from its leading
/// wheelset displaced 0.01 ft, with every sample finite and the motion
/// bounded by ten times the disturbance (the flanges stop it).
#[test]
fn every_nonlinear_variant_simulates_below_and_above_its_critical_speed() {
    use railstab::numeric::analysis;
    use railstab::simulate::{self, Initial, Options, Speed};
    for name in NONLINEAR {
        let nl = model::find(&format!("{name}/nonlinear")).expect("variant");
        let v = params::resolve(nl, None, &[]).expect("set");
        let vc = analysis::stability(nl, &v, 1.0, 900.0)
            .expect("stability")
            .critical()
            .expect("a critical speed")
            .speed_fps;
        for factor in [0.8, 1.2] {
            let options = Options {
                duration: 2.0,
                output_step: Options::OUTPUT_STEP,
                rtol: Options::RTOL,
                progress: false,
                geometry: None,
                regularisation: railstab::nonlinear::FRICTION_REGULARISATION,
            };
            let first = &nl.coordinates[0].name;
            let initial = [Initial::parse(&format!("{first}=0.01")).expect("initial")];
            let h = simulate::run(
                nl,
                &v.values,
                Speed::Constant(factor * vc),
                &initial,
                &options,
            )
            .unwrap_or_else(|e| panic!("{name}/nonlinear at {factor} V_c: {e}"));
            let largest =
                h.q.iter()
                    .flat_map(|q| q.iter())
                    .map(|x| x.abs())
                    .fold(0.0, f64::max);
            assert!(
                largest.is_finite() && largest < 0.1,
                "{name}/nonlinear at {factor} V_c: largest |q| {largest}"
            );
        }
    }
}
