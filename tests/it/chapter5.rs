//! The complete vehicle (Chapter 5) and the reduced models the report names:
//! the 23 DOF vehicle converges to each as the corresponding stiffnesses grow
//! (Chapter 6, p. 146; Chapter 5, p. 119).

use railstab::analysis;
use railstab::model;
use railstab::params::{self, Override};
use railstab::speed::mph_to_fps;

fn critical(name: &str, set: &str, ov: &[Override]) -> f64 {
    let m = model::find(name).expect("model");
    let v = params::resolve(m, Some(set), ov).expect("set");
    let st = analysis::stability(m, &v, mph_to_fps(1.0), mph_to_fps(200.0)).expect("stability");
    assert_eq!(st.unstable_at_lo, 0, "{name}/{set} unstable at 1 mph");
    st.critical_fps().expect("critical speed")
}

fn scale(pairs: &[(&str, f64)]) -> Vec<Override> {
    pairs
        .iter()
        .map(|(n, f)| Override::Scale(n.to_string(), *f))
        .collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Stiff axles: the 23 DOF vehicle tends to the 19 DOF one (rigid axles by construction).
#[test]
fn stiff_axles_converge_to_19dof() {
    for set in ["hopper_empty_new", "hopper_loaded_new"] {
        let target = critical("vehicle_19dof", set, &[]);
        let soft = rel(critical("vehicle_23dof", set, &[]), target);
        let stiff = rel(
            critical("vehicle_23dof", set, &scale(&[("k_ax", 1e4)])),
            target,
        );
        assert!(stiff < soft && stiff < 2e-4, "{set}: {soft} then {stiff}");
    }
}

/// Stiff axles and car body: the 23 DOF vehicle tends to the 17 DOF one.
#[test]
fn stiff_axles_and_car_body_converge_to_17dof() {
    let set = "hopper_empty_new";
    let target = critical("vehicle_17dof", set, &[]);
    let mut prev = f64::INFINITY;
    for f in [1.0, 100.0, 1e4] {
        let d = rel(
            critical(
                "vehicle_23dof",
                set,
                &scale(&[("k_ax", 1e4), ("k_flex", f), ("k_tor", f)]),
            ),
            target,
        );
        assert!(d <= prev, "no convergence at {f}×: {d}");
        prev = d;
    }
    assert!(prev < 1e-3, "{prev}");
}

/// Stiff axles, primary suspension and car body: the 23 DOF vehicle tends to the
/// 9 DOF ball-joint car (p. 119: "the complete vehicle model converges to the 9 DOF model").
#[test]
fn stiff_everything_converges_to_9dof() {
    let set = "hopper_empty_new";
    let target = critical("vehicle_9dof", set, &[]);
    let loose = rel(critical("vehicle_23dof", set, &[]), target);
    let stiff = rel(
        critical(
            "vehicle_23dof",
            set,
            &scale(&[
                ("k_ax", 1e4),
                ("k_flex", 1e3),
                ("k_tor", 1e3),
                ("k_xp", 100.0),
                ("k_zp", 100.0),
            ]),
        ),
        target,
    );
    assert!(stiff < loose && stiff < 2e-3, "{loose} then {stiff}");
}

/// Every Table 5.1 set carries an axle load consistent with its masses.
#[test]
fn table_5_1_axle_loads() {
    let m = model::find("vehicle_23dof").expect("model");
    for set in m.sets {
        let v = params::resolve(m, Some(set.name), &[]).expect("set");
        assert!(
            params::check(m, &v).is_empty(),
            "{}: {:?}",
            set.name,
            params::check(m, &v)
                .iter()
                .map(|w| w.message())
                .collect::<Vec<_>>()
        );
    }
}
