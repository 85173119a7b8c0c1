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

fn value(set: &str, name: &str) -> f64 {
    let m = model::find("vehicle_23dof").expect("model");
    let v = params::resolve(m, Some(set), &[]).expect("set");
    v.values[m.parameter_index(name).expect("parameter")]
}

/// The empty car plus a box load of mass `m_l`, centroid height `y`, height `depth`
/// and width `w`: the combined centroid height and roll inertia about it.
fn with_load((m_e, h_e, i_e): (f64, f64, f64), m_l: f64, y: f64, depth: f64, w: f64) -> (f64, f64) {
    let h = (m_e * h_e + m_l * y) / (m_e + m_l);
    let i =
        i_e + m_e * (h_e - h).powi(2) + m_l * ((depth * depth + w * w) / 12.0 + (y - h).powi(2));
    (h, i)
}

/// The uniformly loaded COFC car's centroid height (not legible in this copy) is
/// reconstructed in blocks/table_5_1.inc from the text's loadings (p. 140: the same
/// load throughout, twice the density in the half-loaded cases): the empty flat
/// car plus a box load. This solves the COFC car's three printed numbers again for
/// the box (base, depth, width) and checks the set's 4.28 ft to its two decimals;
/// the box's width must be about the deck's (a 10.5 ft deck, 8-12 ft), and the
/// same model fitted to the TOFC car predicts its top-loaded roll inertia within
/// 5 % of the printed 3.68e5 (it gives −3.5 %: the model is not the report's
/// exactly, hence the set's provenance gives the reconstruction ±0.2 ft).
#[test]
fn cofc_uniform_centroid_follows_from_the_printed_loadings() {
    let empty = (
        value("flat_empty_new", "m_c"),
        value("flat_empty_new", "h_cg"),
        value("flat_empty_new", "i_c3"),
    );
    let (m_e, h_e, _) = empty;
    let m = value("flat_loaded_new", "m_c");
    let m_l = m - m_e;
    let mu = m_l / m;
    // COFC: bottom-loaded (h_b, I_b) fills the lower half of the box (centroid at
    // base + depth/4, depth/2 deep); uniform (I_u) the whole box. With q = depth/4
    // the uniform centroid is h_b + mu q, and I_u - I_b is a quadratic in q.
    let (h_b, i_b) = (
        value("cofc_bottom_loaded", "h_cg"),
        value("cofc_bottom_loaded", "i_c3"),
    );
    let i_u = value("cofc_uniform", "i_c3");
    let y_b = (m * h_b - m_e * h_e) / m_l;
    let s_b = y_b - h_b;
    let qa = m_e * mu * mu + m_l * (1.0 + (1.0 - mu).powi(2));
    let qb = 2.0 * m_e * mu * (h_b - h_e) + 2.0 * m_l * s_b * (1.0 - mu);
    let q = (-qb + (qb * qb + 4.0 * qa * (i_u - i_b)).sqrt()) / (2.0 * qa);
    let depth = 4.0 * q;
    let w2 = 12.0 * ((i_b - empty.2 - m_e * (h_e - h_b).powi(2)) / m_l - s_b * s_b) - q * q * 4.0;
    let w = w2.sqrt();
    let h_u = h_b + mu * q;
    // The fit reproduces its inputs.
    let base = y_b - q;
    let (hb2, ib2) = with_load(empty, m_l, base + q, 2.0 * q, w);
    let (hu2, iu2) = with_load(empty, m_l, base + 2.0 * q, depth, w);
    assert!((hb2 - h_b).abs() < 1e-9 && rel(ib2, i_b) < 1e-9 && rel(iu2, i_u) < 1e-9);
    assert!((hu2 - h_u).abs() < 1e-9);
    assert!((8.0..12.0).contains(&w), "load width {w} ft");
    assert!(
        (h_u - value("cofc_uniform", "h_cg")).abs() < 0.005,
        "reconstructed {h_u:.3} ft against the set's {}",
        value("cofc_uniform", "h_cg")
    );
    // TOFC: uniform (h_u, I_u) and top-loaded (h_t) fix depth and width; the
    // top-loaded inertia is then predicted.
    let (h_tu, i_tu) = (value("tofc_uniform", "h_cg"), value("tofc_uniform", "i_c3"));
    let (h_tt, i_tt) = (
        value("tofc_top_loaded", "h_cg"),
        value("tofc_top_loaded", "i_c3"),
    );
    let depth_t = 4.0 * (h_tt - h_tu) / mu;
    let y_tu = (m * h_tu - m_e * h_e) / m_l;
    let w_t2 = 12.0 * ((i_tu - empty.2 - m_e * (h_e - h_tu).powi(2)) / m_l - (y_tu - h_tu).powi(2))
        - depth_t * depth_t;
    let (h_top, i_top) = with_load(empty, m_l, y_tu + depth_t / 4.0, depth_t / 2.0, w_t2.sqrt());
    assert!((h_top - h_tt).abs() < 1e-9);
    assert!(
        rel(i_top, i_tt) < 0.05,
        "predicted top-loaded I {i_top:.4e} against {i_tt:.4e}"
    );
    assert!(
        (7.0..10.0).contains(&w_t2.sqrt()),
        "trailer width {} ft",
        w_t2.sqrt()
    );
}
