//! Critical speeds by the Hopf condition (coarse scan + Newton's method) and by
//! following the least-damped modes (`Method::Follow`) against the reference
//! scan-and-bisect method.

use railstab::model;
use railstab::model::params;
use railstab::numeric::analysis::{self, Method};
use railstab::speed::{fps_to_mph, mph_to_fps};

/// Every built-in model (variants included) with every parameter set: the same
/// crossings, in the same directions, each within 0.01 mph. The reference
/// brackets a crossing to 0.01 mph and reports the bracket's middle, so the two
/// may differ by up to 0.005 mph; Newton's crossing is exact to rounding. Slow
/// (the reference method on some 150 cases): `.ci/run` runs it with the other
/// ignored tests; the test command runs the sample below.
#[test]
#[ignore = "slow: .ci/run runs it (cargo test --release --test it -- --ignored)"]
fn hopf_agrees_with_bisection_on_every_built_in_case() {
    hopf_agrees_with_bisection(1, 100);
}

/// The same on a sample: every model and variant's first set, and every fourth
/// of the others.
#[test]
fn hopf_agrees_with_bisection_on_a_sample() {
    hopf_agrees_with_bisection(4, 40);
}

/// The follow method (`Method::Follow`) against the reference on every built-in
/// model, variant and set: the same crossings as `hopf_agrees_with_bisection`
/// asks of the Hopf method. Slow, as that one (the reference on every case).
#[test]
#[ignore = "slow: .ci/run runs it (cargo test --release --test it -- --ignored)"]
fn follow_agrees_with_bisection_on_every_built_in_case() {
    agrees_with_bisection(Method::Follow, 1, 100);
}

/// The same on the sample of `hopf_agrees_with_bisection_on_a_sample`.
#[test]
fn follow_agrees_with_bisection_on_a_sample() {
    agrees_with_bisection(Method::Follow, 4, 40);
}

/// The follow method against the reference on 1,000 random perturbed parameter
/// sets per model (variants included), `perturbed_sets` below;
/// `RAILSTAB_PERTURBED_SETS=N` runs N per model instead.
#[test]
#[ignore = "slow (36,000 reference searches, hours on 2 cores): .ci/run runs it with the other ignored tests"]
fn follow_agrees_with_bisection_on_1000_perturbed_sets_per_model() {
    let n = std::env::var("RAILSTAB_PERTURBED_SETS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000);
    perturbed_sets(n);
}

/// The same on 3 perturbed sets per model (108 sets; the ignored test above
/// runs 20 per model in `.ci/run`, a superset: the streams are per set index).
#[test]
fn follow_agrees_with_bisection_on_perturbed_sets() {
    perturbed_sets(3);
}

/// Each model's first set with every parameter the model uses scaled by a
/// lognormal factor (geometric standard deviation [`SPREAD`], seeded SplitMix64
/// streams of `montecarlo`: stream `index` of seed [`SEED`] for set `index` of
/// each model), over 1..200 mph: every crossing the reference finds is found,
/// in the same direction, within 0.01 mph. A set for which either method cannot
/// decide a verdict (an error) is counted, must be an error for both, and such
/// sets must be rare (at most 1 %).
fn perturbed_sets(per_model: u64) {
    use railstab::numeric::montecarlo::{Stream, normal_quantile};
    use rayon::prelude::*;
    const SEED: u64 = 20;
    const SPREAD: f64 = 1.25;
    let (lo, hi) = (mph_to_fps(1.0), mph_to_fps(200.0));
    let jobs: Vec<(&model::Model, u64)> = model::models()
        .iter()
        .flat_map(|m| (0..per_model).map(move |i| (m, i)))
        .collect();
    let results: Vec<(String, usize, Result<(), String>, bool)> = jobs
        .par_iter()
        .map(|&(m, index)| {
            let mut v = params::resolve(m, Some(&m.sets[0].name), &[]).expect("set resolves");
            let mut rng = Stream::new(SEED, index);
            for (x, used) in v.values.iter_mut().zip(&m.used) {
                let z = normal_quantile(rng.uniform());
                if *used {
                    *x *= (SPREAD.ln() * z).exp();
                }
            }
            let case = format!("{} set {index}", m.name);
            let plain = analysis::stability_with(m, &v, lo, hi, Method::Bisection);
            let fast = analysis::stability_with(m, &v, lo, hi, Method::Follow);
            match (plain, fast) {
                (Ok(p), Ok(f)) => {
                    let speeds = |s: &analysis::Stability| {
                        s.crossings
                            .iter()
                            .map(|c| (fps_to_mph(c.speed_fps), c.direction))
                            .collect::<Vec<_>>()
                    };
                    let (ps, fs) = (speeds(&p), speeds(&f));
                    // Every reference crossing, in order; what the follow
                    // method finds besides must be windows narrower than the
                    // reference's scan step, confirmed by the reference's
                    // count inside them.
                    let mut extra = Vec::new();
                    let mut k = 0;
                    for y in &fs {
                        if k < ps.len() && ps[k].1 == y.1 && (ps[k].0 - y.0).abs() <= 0.01 {
                            k += 1;
                        } else {
                            extra.push(*y);
                        }
                    }
                    let windows_confirmed = extra.len() % 2 == 0
                        && extra.chunks(2).all(|w| {
                            let mid = mph_to_fps(0.5 * (w[0].0 + w[1].0));
                            w[1].0 - w[0].0 < analysis::SCAN_STEP_MPH
                                && w[0].1 != w[1].1
                                && analysis::stability_with(m, &v, mid, mid + 1e-6, Method::Bisection)
                                    .is_ok_and(|s| {
                                        let before = p
                                            .crossings
                                            .iter()
                                            .filter(|c| fps_to_mph(c.speed_fps) < w[0].0)
                                            .map(|c| match c.direction {
                                                analysis::Direction::Unstable => 2,
                                                analysis::Direction::Stable => -2,
                                            })
                                            .sum::<i64>()
                                            + p.unstable_at_lo as i64;
                                        s.unstable_at_lo as i64 != before
                                    })
                        });
                    if !extra.is_empty() {
                        eprintln!("{case}: found besides the reference's {extra:?} (confirmed: {windows_confirmed})");
                    }
                    let same = p.unstable_at_lo == f.unstable_at_lo && k == ps.len() && windows_confirmed;
                    let r = if same {
                        Ok(())
                    } else {
                        Err(format!("{case}: {ps:?} vs {fs:?}"))
                    };
                    (case, ps.len(), r, false)
                }
                (Err(_), Err(_)) => (case, 0, Ok(()), true),
                (p, f) => (
                    case.clone(),
                    0,
                    Err(format!(
                        "{case}: only one method failed: reference {:?}, follow {:?}",
                        p.err().map(|e| e.to_string()),
                        f.err().map(|e| e.to_string())
                    )),
                    false,
                ),
            }
        })
        .collect();
    let bad: Vec<&String> = results.iter().filter_map(|r| r.2.as_ref().err()).collect();
    let failed = results.iter().filter(|r| r.3).count();
    let crossings: usize = results.iter().map(|r| r.1).sum();
    eprintln!(
        "{} perturbed sets ({per_model} per model), {crossings} crossings compared, {failed} undecidable for both methods, {} disagreements",
        results.len(),
        bad.len()
    );
    assert!(
        bad.is_empty(),
        "{}",
        bad.iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert!(
        failed * 100 <= results.len(),
        "{failed} of {} sets undecidable",
        results.len()
    );
    assert!(crossings > results.len() / 2, "{crossings} crossings");
}

fn hopf_agrees_with_bisection(stride: usize, least: usize) {
    agrees_with_bisection(Method::Hopf, stride, least);
}

fn agrees_with_bisection(method: Method, stride: usize, least: usize) {
    let (lo, hi) = (mph_to_fps(1.0), mph_to_fps(200.0));
    let mut cases = 0;
    let mut crossings = 0;
    let mut bad = Vec::new();
    for m in model::models() {
        for (k, set) in m.sets.iter().enumerate() {
            if k % stride != 0 {
                continue;
            }
            let v = params::resolve(m, Some(&set.name), &[]).expect("set resolves");
            let plain =
                analysis::stability_with(m, &v, lo, hi, Method::Bisection).expect("bisection");
            let fast = analysis::stability_with(m, &v, lo, hi, method)
                .unwrap_or_else(|e| panic!("{}: {e}", method.as_str()));
            let case = format!("{} --params {}", m.name, set.name);
            assert_eq!(plain.unstable_at_lo, fast.unstable_at_lo, "{case}");
            let speeds = |s: &analysis::Stability| {
                s.crossings
                    .iter()
                    .map(|c| (fps_to_mph(c.speed_fps), c.direction))
                    .collect::<Vec<_>>()
            };
            let (p, f) = (speeds(&plain), speeds(&fast));
            if p.len() != f.len()
                || p.iter()
                    .zip(&f)
                    .any(|(x, y)| x.1 != y.1 || (x.0 - y.0).abs() > 0.01)
            {
                bad.push(format!("{case}: {p:?} vs {f:?}"));
            }
            cases += 1;
            crossings += p.len();
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    assert!(
        cases > least && crossings > least,
        "{cases} cases, {crossings} crossings"
    );
}

/// Continuation along a path of parameter values gives, at every point, the
/// critical speed the reference method gives (within 0.01 mph), while solving most
/// points by continuation. Two paths: the 11-DOF truck over primary lateral
/// stiffness (Figure 4.4's axis) and the heavy flat car over car-body torsional
/// stiffness, 1 % to 10× nominal (Figure 5.9), where the critical mode changes.
#[test]
fn continuation_agrees_with_full_solves_along_a_path() {
    use railstab::numeric::continuation;
    let (lo, hi) = (mph_to_fps(1.0), mph_to_fps(200.0));
    // (model, set, parameter, from, to, points, the least share continued, whether the critical mode changes)
    for (model, set, name, from, to, n, share, switch) in [
        (
            "half_car_11dof",
            "mft",
            "k_xp",
            2.0e4_f64,
            2.0e6,
            41,
            0.8,
            false,
        ),
        (
            "vehicle_23dof",
            "flat_loaded_new",
            "k_tor",
            0.01,
            10.0,
            49,
            0.3,
            true,
        ),
    ] {
        let m = model::find(model).expect("model");
        let base = params::resolve(m, Some(set), &[]).expect("set");
        let idx = m.parameter_index(name).expect("parameter");
        let nominal = base.values[idx];
        let points: Vec<params::Values> = (0..n)
            .map(|i| {
                let t = i as f64 / (n - 1) as f64;
                let x = from * (to / from).powf(t);
                let mut v = base.clone();
                // k_tor runs as a ratio to its nominal value, as Figure 5.9 plots it.
                v.values[idx] = if name == "k_tor" { x * nominal } else { x };
                v
            })
            .collect();
        let path = continuation::critical_path(m, &points, lo, hi).expect("path");
        let mut continued = 0;
        for (i, (c, v)) in path.iter().zip(&points).enumerate() {
            let st = analysis::stability_with(m, v, lo, hi, Method::Bisection).expect("full");
            match (c.speed_fps, st.critical_fps()) {
                (Some(a), Some(b)) => assert!(
                    (fps_to_mph(a) - fps_to_mph(b)).abs() <= 0.01,
                    "{model} {name} point {i}: {} vs {} mph",
                    fps_to_mph(a),
                    fps_to_mph(b)
                ),
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "{model} {name} point {i}"),
            }
            continued += usize::from(!c.full);
        }
        assert!(
            continued as f64 >= share * n as f64,
            "{model}: only {continued} of {n} points continued"
        );
        // Where another mode becomes critical, the frequency jumps: continuation
        // must have fallen back on full solves there, and still agree.
        let jump = path
            .windows(2)
            .filter_map(|w| Some((w[0].frequency_hz?, w[1].frequency_hz?)))
            .map(|(a, b)| (b / a - 1.0).abs())
            .fold(0.0, f64::max);
        assert_eq!(
            jump > 0.1,
            switch,
            "{model}: largest frequency jump {jump:.3}"
        );
    }
}

/// Regressions found in review: a 2 mph window of instability of the wheelset
/// between two coarse points, whose mode stays near the axis at both; and a slow
/// unstable car-body mode at a walking pace, beside creep modes whose scale grows
/// as 1/V (it was taken for a neutral mode, giving a false crossing at 0.8 mph).
#[test]
fn narrow_windows_and_slow_modes_are_seen() {
    let m = model::find("wheelset_3dof").expect("model");
    let v = params::resolve(
        m,
        Some("table_3_1"),
        &[params::Override::Scale("k_ax".into(), 0.057849)],
    )
    .expect("set");
    let (lo, hi) = (mph_to_fps(1.0), mph_to_fps(600.0));
    let speeds = |method| {
        analysis::stability_with(m, &v, lo, hi, method)
            .expect("stability")
            .crossings
            .iter()
            .map(|c| fps_to_mph(c.speed_fps))
            .collect::<Vec<_>>()
    };
    let (plain, fast) = (speeds(Method::Bisection), speeds(Method::Hopf));
    assert_eq!(plain.len(), 3, "{plain:?}");
    assert!(plain[2] - plain[1] < 2.5, "a narrow window: {plain:?}");
    assert_eq!(plain.len(), fast.len(), "{plain:?} vs {fast:?}");
    for (a, b) in plain.iter().zip(&fast) {
        assert!((a - b).abs() <= 0.01, "{plain:?} vs {fast:?}");
    }
    let truck = model::find("half_car_11dof").expect("model");
    let rigid = params::resolve(truck, Some("rigid"), &[]).expect("set");
    let st =
        analysis::stability(truck, &rigid, mph_to_fps(0.05), mph_to_fps(10.0)).expect("stability");
    assert!(
        st.unstable_at_lo > 0,
        "{:?}",
        st.crossings
            .iter()
            .map(|c| fps_to_mph(c.speed_fps))
            .collect::<Vec<_>>()
    );
}
