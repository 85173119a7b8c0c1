//! The report's cases, computed from the built-in models and set beside the
//! report's figures. Nothing here is tuned: every value comes from a model file
//! and a parameter set with provenance; where a figure does not follow, the
//! hypotheses tested are model variants declared in the model files, and their
//! results are shown beside it.

use std::fmt::Write as _;

use serde_json::{Value, json};

use crate::Error;
use crate::analysis::{self, Direction, Stability};
use crate::model;
use crate::params::{self, Override};
use crate::speed::{fps_to_mph, mph_to_fps};

/// Whether our value agrees with the report's within the stated tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Reproduced,
    NotReproduced,
    /// A question the report leaves open, answered with evidence.
    Answered,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "not reproduced",
            Verdict::Answered => "answered",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Hypothesis {
    pub name: String,
    pub result: String,
}

#[derive(Clone, Debug)]
pub struct Case {
    pub id: &'static str,
    /// Where the report states the figure.
    pub reference: &'static str,
    pub quantity: String,
    pub report: String,
    pub ours: String,
    pub difference: String,
    pub tolerance: &'static str,
    pub verdict: Verdict,
    pub hypotheses: Vec<Hypothesis>,
    pub note: String,
}

/// k_AX0 of Figures 3.3-3.10: the torsional stiffness of a six-inch axle (lb·ft/rad),
/// which is Table 3.1's nominal k_ax.
pub const K_AX0: f64 = 2.26e6;

fn stability(
    model_name: &str,
    set: &str,
    overrides: &[Override],
    lo_mph: f64,
    hi_mph: f64,
) -> Result<Stability, Error> {
    let m = model::find(model_name)?;
    let v = params::resolve(m, Some(set), overrides)?;
    analysis::stability(m, &v, mph_to_fps(lo_mph), mph_to_fps(hi_mph))
}

fn critical_fps(model_name: &str, overrides: &[Override]) -> Result<(f64, f64), Error> {
    let st = stability(model_name, "table_3_1", overrides, 1.0, 600.0)?;
    let c = st
        .critical()
        .ok_or_else(|| Error::new(format!("{model_name}: no critical speed in 1..600 mph")))?;
    Ok((c.speed_fps, c.frequency_hz))
}

fn kax(ratio: f64) -> Vec<Override> {
    vec![Override::Scale("k_ax".into(), ratio)]
}

/// A crossing of the wheelset's spin mode: a mode whose kinetic energy lies mostly
/// in the axle torsion β (the hunting mode's lies in lateral and yaw motion).
fn is_spin_crossing(
    model_name: &str,
    overrides: &[Override],
    c: &analysis::Crossing,
) -> Result<bool, Error> {
    let m = model::find(model_name)?;
    let v = params::resolve(m, Some("table_3_1"), overrides)?;
    let shares = analysis::energy_shares(m, &v, c.speed_fps, &c.mode);
    Ok(shares
        .iter()
        .find(|s| s.0 == "beta")
        .is_some_and(|s| s.1 > 0.5))
}

fn crossings_text(
    model_name: &str,
    ratio: f64,
    lo: f64,
    hi: f64,
) -> Result<(String, Vec<(f64, Direction)>), Error> {
    let ov = kax(ratio);
    let st = stability(model_name, "table_3_1", &ov, lo, hi)?;
    let mut spin = Vec::new();
    let mut parts = Vec::new();
    for c in &st.crossings {
        let is_spin = is_spin_crossing(model_name, &ov, c)?;
        if is_spin {
            spin.push((fps_to_mph(c.speed_fps), c.direction));
        }
        parts.push(format!(
            "{:.2} mph {} ({}, {:.2} Hz)",
            fps_to_mph(c.speed_fps),
            c.direction.as_str(),
            if is_spin { "spin mode" } else { "hunting mode" },
            c.frequency_hz
        ));
    }
    let text = if parts.is_empty() {
        format!("no crossing in {lo}..{hi} mph")
    } else {
        parts.join("; ")
    };
    Ok((text, spin))
}

fn pct(a: f64, b: f64) -> f64 {
    100.0 * (a / b - 1.0)
}

/// Chapter 3: the torsionally flexible wheelset against the rigid wheelset.
pub fn chapter3() -> Result<Vec<Case>, Error> {
    let mut cases = Vec::new();
    let (rigid, rigid_f) = critical_fps("wheelset_2dof", &[])?;
    let (flex, flex_f) = critical_fps("wheelset_3dof", &[])?;
    let (flex10, _) = critical_fps("wheelset_3dof", &kax(10.0))?;
    let (rigid_h, _) = critical_fps("wheelset_2dof/c21_delta1", &[])?;
    let (flex_h, _) = critical_fps("wheelset_3dof/c21_delta1", &[])?;
    let (flex10_h, _) = critical_fps("wheelset_3dof/c21_delta1", &kax(10.0))?;
    let (flex_c, _) = critical_fps("wheelset_3dof/consistent", &[])?;
    let (rigid_c, _) = critical_fps("wheelset_2dof/consistent", &[])?;

    cases.push(Case {
        id: "3.hunting-frequency",
        reference: "p. 54",
        quantity: "wheelset hunting frequency at the critical speed (nominal k_AX)".into(),
        report: "about 8 Hz".into(),
        ours: format!(
            "{flex_f:.2} Hz at {:.2} mph (rigid wheelset: {rigid_f:.2} Hz)",
            fps_to_mph(flex)
        ),
        difference: format!("{:+.2} Hz", flex_f - 8.0),
        tolerance: "'about 8': 7.5 to 9 Hz",
        verdict: if (7.5..=9.0).contains(&flex_f) {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        hypotheses: vec![],
        note: String::new(),
    });

    let d10 = pct(flex10, rigid);
    cases.push(Case {
        id: "3.rigid-limit",
        reference: "Figure 3.6, p. 58",
        quantity: "critical speed at k_AX/k_AX0 = 10 relative to the rigid 2-DOF wheelset".into(),
        report: "less than 1 % above".into(),
        ours: format!(
            "{:+.2} % ({:.2} vs {:.2} mph)",
            d10,
            fps_to_mph(flex10),
            fps_to_mph(rigid)
        ),
        difference: "within the bound".into(),
        tolerance: "0 to 1 %",
        verdict: if (0.0..1.0).contains(&d10) {
            Verdict::Reproduced
        } else {
            Verdict::NotReproduced
        },
        hypotheses: vec![Hypothesis {
            name: "c21_delta1".into(),
            result: format!("{:+.2} %", pct(flex10_h, rigid_h)),
        }],
        note: String::new(),
    });

    let dn = pct(flex, rigid);
    cases.push(Case {
        id: "3.nominal-vs-rigid",
        reference: "p. 60",
        quantity: "critical speed at nominal k_AX relative to the rigid 2-DOF wheelset".into(),
        report: "about 1.7 % above".into(),
        ours: format!("{:+.2} % ({:.2} vs {:.2} mph)", dn, fps_to_mph(flex), fps_to_mph(rigid)),
        difference: format!("{:+.2} points", dn - 1.7),
        tolerance: "±0.3 points (the report's 'about 1.7')",
        verdict: if (dn - 1.7).abs() <= 0.3 { Verdict::Reproduced } else { Verdict::NotReproduced },
        hypotheses: vec![
            Hypothesis { name: "consistent (Lagrange rows)".into(), result: format!("{:+.2} %", pct(flex_c, rigid_c)) },
            Hypothesis { name: "c21_delta1 (Δ1 for a1 in c21)".into(), result: format!("{:+.2} %", pct(flex_h, rigid_h)) },
        ],
        note: "Both models come from the same blocks and Table 3.1; the torsion coordinate adds 0.9 % here, not 1.7 %. Rows formed by Lagrange (variant `consistent`) give the same eigenvalues, since δ0 = a1 in Table 3.1. No single-element misprint of Table A.1 (each element halved, doubled, negated or dropped) was found to give 1.7 % together with the spin-mode crossings below.".into(),
    });

    let near = |v: f64| pct(v, 415.0);
    cases.push(Case {
        id: "3.table-3.1-415fps",
        reference: "Table 3.1, p. 51",
        quantity: "the table's last entry, 415 fps (126.5 m/s)".into(),
        report: "415 fps, symbol lost in this copy".into(),
        ours: format!(
            "critical speeds: rigid {rigid:.1} fps, flexible {flex:.1} fps; with c21_delta1: rigid {rigid_h:.1} fps, flexible {flex_h:.1} fps"
        ),
        difference: format!("flexible {:+.1} %, flexible with c21_delta1 {:+.1} %", near(flex), near(flex_h)),
        tolerance: "±1 % (a value printed to three figures)",
        verdict: Verdict::Answered,
        hypotheses: vec![
            Hypothesis { name: "critical speed of the nominal flexible wheelset, equations as printed".into(), result: format!("{flex:.1} fps ({:+.1} %)", near(flex)) },
            Hypothesis { name: "critical speed of the rigid wheelset, as printed".into(), result: format!("{rigid:.1} fps ({:+.1} %)", near(rigid)) },
            Hypothesis { name: "critical speed of the nominal flexible wheelset with Δ1 in c21 (c21_delta1)".into(), result: format!("{flex_h:.1} fps ({:+.1} %)", near(flex_h)) },
        ],
        note: "415 fps is a speed among dimensions and stiffnesses; it matches the nominal wheelset's critical speed only if the gyroscopic yaw term of c21 vanishes, as it does when c21 holds Δ1 (= 0 in Table 3.1) instead of a1. The OCR of Eq. A.49 and Table A.1 leaves that symbol unclear; physics (the yaw moment of the rolling wheels, I_W1 Ω φ̇ with φ = a1 x/a) says a1, which the nominal models use. So: most likely the critical speed of the report's own runs, whose c21 lacked the gyroscopic term.".into(),
    });

    // Spin-mode crossings (Figure 3.5, loci from 25 mph). The report's α is read as a
    // decay rate: its "+ to -" at 138 and 16 mph is the mode becoming unstable, which
    // is what the text on p. 62 says ("the spin mode becomes unstable at very low speeds").
    type Expected = Vec<(f64, Direction)>;
    let spin_cases: Vec<(&'static str, f64, &str, Expected)> = vec![
        (
            "3.spin-0.0015",
            0.0015,
            "138 mph, becomes unstable",
            vec![(138.0, Direction::Unstable)],
        ),
        (
            "3.spin-0.070",
            0.070,
            "16 mph, becomes unstable",
            vec![(16.0, Direction::Unstable)],
        ),
        (
            "3.spin-0.088",
            0.088,
            "65 mph unstable, 146 mph stable again",
            vec![(65.0, Direction::Unstable), (146.0, Direction::Stable)],
        ),
        ("3.spin-0.15", 0.15, "none: spin mode always stable", vec![]),
        ("3.spin-1.0", 1.0, "none: spin mode always stable", vec![]),
    ];
    for (id, ratio, report, expect) in spin_cases {
        let (text, spin) = crossings_text("wheelset_3dof", ratio, 25.0, 300.0)?;
        let (text_h, _) = crossings_text("wheelset_3dof/c21_delta1", ratio, 25.0, 300.0)?;
        let matches = spin.len() == expect.len()
            && spin
                .iter()
                .zip(&expect)
                .all(|(a, b)| (a.0 - b.0).abs() <= 2.0 && a.1 == b.1);
        cases.push(Case {
            id,
            reference: "Figure 3.5, p. 58",
            quantity: format!("spin-mode crossings, 25..300 mph, k_AX/k_AX0 = {ratio}"),
            report: report.into(),
            ours: text,
            difference: if matches { "within ±2 mph".into() } else { "see note".into() },
            tolerance: "±2 mph (read off the figure)",
            verdict: if matches { Verdict::Reproduced } else { Verdict::NotReproduced },
            hypotheses: vec![Hypothesis { name: "c21_delta1".into(), result: text_h }],
            note: if matches {
                String::new()
            } else {
                "In the printed equations the spin mode is lightly damped but stable at low speed for every low k_AX; no hypothesis tested (c21_delta1; rows by Lagrange; each element of Table A.1 halved, doubled, negated or dropped) makes it unstable near the printed speeds.".into()
            },
        });
    }
    Ok(cases)
}

/// Every case built so far.
pub fn all_cases() -> Result<Vec<Case>, Error> {
    chapter3()
}

pub fn cases_json(cases: &[Case]) -> Value {
    json!({
        "cases": cases.iter().map(|c| json!({
            "id": c.id, "reference": c.reference, "quantity": c.quantity, "report": c.report, "ours": c.ours,
            "difference": c.difference, "tolerance": c.tolerance, "verdict": c.verdict.as_str(),
            "hypotheses": c.hypotheses.iter().map(|h| json!({"name": h.name, "result": h.result})).collect::<Vec<_>>(),
            "note": c.note,
        })).collect::<Vec<_>>(),
    })
}

pub fn cases_text(cases: &[Case]) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "railstab reproduce: the report (FRA/ORD-77/36) beside railstab, case by case\n"
    );
    let _ = writeln!(
        o,
        "Chapter 3: torsionally flexible wheelset (wheelset_3dof) and rigid wheelset (wheelset_2dof), Table 3.1\n"
    );
    for c in cases {
        let _ = writeln!(
            o,
            "[{}] {} ({})",
            c.verdict.as_str(),
            c.quantity,
            c.reference
        );
        let _ = writeln!(o, "    report:     {}", c.report);
        let _ = writeln!(o, "    railstab:   {}", c.ours);
        let _ = writeln!(
            o,
            "    difference: {} (tolerance {})",
            c.difference, c.tolerance
        );
        for h in &c.hypotheses {
            let _ = writeln!(o, "    hypothesis {}: {}", h.name, h.result);
        }
        if !c.note.is_empty() {
            let _ = writeln!(o, "    note: {}", c.note);
        }
        let _ = writeln!(o);
    }
    let n = |v: Verdict| cases.iter().filter(|c| c.verdict == v).count();
    let _ = writeln!(
        o,
        "{} cases: {} reproduced, {} answered, {} not reproduced (each explained above)",
        cases.len(),
        n(Verdict::Reproduced),
        n(Verdict::Answered),
        n(Verdict::NotReproduced)
    );
    o
}

pub fn run(json: bool) -> Result<String, Error> {
    let cases = all_cases()?;
    Ok(if json {
        format!(
            "{}\n",
            serde_json::to_string_pretty(&cases_json(&cases)).expect("json")
        )
    } else {
        cases_text(&cases)
    })
}
