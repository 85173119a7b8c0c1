//! Critical speeds by the Hopf condition (coarse scan + Newton's method) against
//! the reference scan-and-bisect method.

use railstab::analysis::{self, Method};
use railstab::model;
use railstab::params;
use railstab::speed::{fps_to_mph, mph_to_fps};

/// Every built-in model (variants included) with every parameter set: the same
/// crossings, in the same directions, each within 0.01 mph. The reference
/// brackets a crossing to 0.01 mph and reports the bracket's middle, so the two
/// may differ by up to 0.005 mph; Newton's crossing is exact to rounding.
#[test]
fn hopf_agrees_with_bisection_on_every_built_in_case() {
    let (lo, hi) = (mph_to_fps(1.0), mph_to_fps(200.0));
    let mut cases = 0;
    let mut crossings = 0;
    let mut bad = Vec::new();
    for m in model::models() {
        for set in m.sets {
            let v = params::resolve(m, Some(set.name), &[]).expect("set resolves");
            let plain =
                analysis::stability_with(m, &v, lo, hi, Method::Bisection).expect("bisection");
            let fast = analysis::stability_with(m, &v, lo, hi, Method::Hopf).expect("hopf");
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
        cases > 100 && crossings > 100,
        "{cases} cases, {crossings} crossings"
    );
}
