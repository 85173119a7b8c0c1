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
