//! Chapter 3 against the report, each with its stated tolerance.

use railstab::model;
use railstab::model::params::{self, Override};
use railstab::numeric::analysis;
use railstab::report::reproduce::{self, Verdict};
use railstab::speed::{fps_to_mph, mph_to_fps};

fn critical(name: &str, ov: &[Override]) -> analysis::Crossing {
    let m = model::find(name).expect("model");
    let v = params::resolve(m, Some("table_3_1"), ov).expect("set");
    analysis::stability(m, &v, mph_to_fps(1.0), mph_to_fps(600.0))
        .expect("stability")
        .critical()
        .expect("critical")
        .clone()
}

/// Figure 3.6, p. 58: at k_AX/k_AX0 = 10 the critical speed is less than 1 % above
/// the rigid wheelset's (tolerance: the report's own bound, 0 to 1 %).
#[test]
fn stiff_axle_within_one_percent_of_rigid() {
    let rigid = critical("wheelset_2dof", &[]).speed_fps;
    let flex = critical("wheelset_3dof", &[Override::Scale("k_ax".into(), 10.0)]).speed_fps;
    let d = flex / rigid - 1.0;
    assert!((0.0..0.01).contains(&d), "{d}");
}

/// p. 54: the wheelset hunting mode is "about 8 Hz at the high critical speeds"
/// (tolerance 7.5 to 9 Hz for "about 8"); the crossing mode is the hunting mode,
/// lateral and yaw with yaw leading lateral by about 90° (p. 55).
#[test]
fn hunting_mode_at_the_critical_speed() {
    let c = critical("wheelset_3dof", &[]);
    assert!((7.5..=9.0).contains(&c.frequency_hz), "{}", c.frequency_hz);
    assert_eq!(c.mode.reference(), "x");
    let psi = c.mode.phase_deg("psi").expect("psi");
    assert!((psi - 90.0).abs() < 20.0, "yaw leads lateral by {psi}°");
}

/// At the crossing speed the crossing eigenvalue's real part is zero to the
/// resolution of the search (0.01 mph).
#[test]
fn crossings_are_refined_to_the_axis() {
    let m = model::find("wheelset_3dof").expect("model");
    let v = params::resolve(
        m,
        Some("table_3_1"),
        &[Override::Scale("k_ax".into(), 0.07)],
    )
    .expect("set");
    let st = analysis::stability(m, &v, mph_to_fps(1.0), mph_to_fps(600.0)).expect("stability");
    assert!(
        st.crossings.len() >= 3,
        "{:?}",
        st.crossings
            .iter()
            .map(|c| fps_to_mph(c.speed_fps))
            .collect::<Vec<_>>()
    );
    for c in &st.crossings {
        for dv in [-0.02, 0.02] {
            let below = analysis::modes(m, &v, c.speed_fps + mph_to_fps(dv)).expect("modes");
            let near = below
                .iter()
                .map(|md| md.re.abs())
                .fold(f64::INFINITY, f64::min);
            assert!(
                near < 0.05,
                "no eigenvalue near the axis 0.02 mph from {}",
                fps_to_mph(c.speed_fps)
            );
        }
    }
    // Directions alternate for one mode: the spin mode at 11 Hz goes unstable and back.
    let spin: Vec<_> = st
        .crossings
        .iter()
        .filter(|c| c.frequency_hz > 10.0)
        .collect();
    assert_eq!(spin.len(), 2);
    assert_eq!(spin[0].direction, analysis::Direction::Unstable);
    assert_eq!(spin[1].direction, analysis::Direction::Stable);
}

/// The whole comparison, pinned: a change in any figure shows in review.
#[test]
fn reproduce_snapshot() {
    let cases = crate::cases();
    for c in cases {
        if c.verdict == Verdict::NotReproduced {
            assert!(
                !c.note.is_empty() && !c.hypotheses.is_empty(),
                "{}: a difference needs its hypotheses and a note",
                c.id
            );
        }
    }
    let ids: Vec<&str> = cases
        .iter()
        .filter(|c| c.verdict == Verdict::Reproduced)
        .map(|c| c.id.as_str())
        .collect();
    assert_eq!(
        ids,
        [
            "3.hunting-frequency",
            "3.rigid-limit",
            "3.spin-0.15",
            "3.spin-1.0",
            "4.rbt-mode-shape",
            "4.rigid-truck",
            "4.rigid-truck-centre-plate",
            "4.figure-4.4-tenth",
            "4.pbt-reasonable-damping",
            "4.figure-4.8-lateral-primary",
            "4.figure-4.9-stiff-zero",
            "4.interconnected-no-bending",
            "4.interconnected-no-bending-shear",
            "4.figure-4.14-mode-shape",
            "4.figure-4.11-axle",
            "5.figure-5.4-light",
            "5.figure-5.9-light-flat",
            "6.wheelset-axle",
            "6.truck-axle",
            "6.primary-added",
            "6.frame-stiffened",
            "6.interconnection-shear",
            "6.car-body-flexibility",
        ]
    );
    let explained: Vec<&str> = cases
        .iter()
        .filter(|c| c.verdict == Verdict::Explained)
        .map(|c| c.id.as_str())
        .collect();
    assert_eq!(
        explained,
        [
            "4.table-4.2-rbt",
            "4.table-4.2-pt",
            "4.table-4.1-vc",
            "4.figure-4.4-ball-joint",
            "4.figure-4.4-nominal",
            "4.figure-4.9-pt-nominal",
            "4.pt-half-primary",
            "5.figure-5.4-heavy",
            "5.figure-5.7-flexible-light",
            "5.figure-5.7-flexible-heavy",
            "5.figure-5.7-rigid-heavy",
            "6.flat-centroid-height",
        ]
    );
    insta::assert_snapshot!(reproduce::cases_text(cases));
}

/// Wickens' flexible track (the report's reference [5], Chapter 2, p. 10): the
/// wheelset on rails that move laterally and roll on springs becomes the
/// wheelset on rigid track as the track stiffens (both stiffnesses × 10, × 100,
/// × 1000 of blocks/rail_parameters.inc's typical track: the critical speed
/// approaches wheelset_3dof's, within 0.01 % at × 1000), and at the typical
/// track the effect is small and destabilizing, as Wickens found ("increasing
/// track flexibility is destabilizing", "a small effect"): 1 to 5 % lower.
#[test]
fn flexible_track_is_a_small_destabilizing_effect() {
    let rigid = fps_to_mph(critical("wheelset_3dof", &[]).speed_fps);
    let on_track = |factor: f64| {
        let m = model::find("wheelset_5dof_track").expect("model");
        let ov = [
            Override::Scale("k_ry".into(), factor),
            Override::Scale("k_rr".into(), factor),
        ];
        let v = params::resolve(m, Some("table_3_1"), &ov).expect("set");
        let st = analysis::stability(m, &v, mph_to_fps(1.0), mph_to_fps(600.0)).expect("stability");
        fps_to_mph(st.critical_fps().expect("critical speed"))
    };
    let gaps: Vec<f64> = [10.0, 100.0, 1000.0]
        .iter()
        .map(|f| (on_track(*f) / rigid - 1.0).abs())
        .collect();
    assert!(
        gaps[1] < gaps[0] && gaps[2] < gaps[1] && gaps[2] < 1e-4,
        "{gaps:?}"
    );
    let typical = on_track(1.0) / rigid - 1.0;
    assert!((-0.05..-0.01).contains(&typical), "{typical}");
}
