//! Unit tests of src/numeric/verdict.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::numeric::verdict::*;

fn classify_simple(n: usize, m: &[f64], c: &[f64], k: &[f64]) -> Vec<Root> {
    let rigid = Rigid::new(n, &[k]);
    let q = Quadratic {
        n,
        m,
        c,
        k,
        rigid: Some(&rigid),
    };
    classify(&q, &mut Cache::default()).expect("classify")
}

#[test]
fn damped_oscillator_is_stable() {
    let r = classify_simple(1, &[2.0], &[0.4], &[50.0]);
    assert!(r.iter().all(|r| r.verdict == Verdict::Stable), "{r:?}");
}

#[test]
fn negatively_damped_oscillator_is_unstable() {
    let r = classify_simple(1, &[2.0], &[-1e-6], &[50.0]);
    assert!(r.iter().all(|r| r.verdict == Verdict::Unstable), "{r:?}");
}

#[test]
fn undamped_gyroscopic_system_is_neutral() {
    // Rows scaled differently (row 2 × 7): the symmetrizer is not the identity.
    let m = [1.0, 0.0, 0.0, 7.0 * 2.0];
    let g = 3.0;
    let c = [0.0, g, -7.0 * g, 0.0];
    let k = [5.0, 1.0, 7.0, 7.0 * 9.0];
    let r = classify_simple(2, &m, &c, &k);
    assert_eq!(r.len(), 4);
    assert!(
        r.iter()
            .all(|r| r.verdict == Verdict::Neutral(Neutral::Conservative) && r.re == 0.0),
        "{r:?}"
    );
    // A little damping: stable, not neutral.
    let c = [1e-3, g, -7.0 * g, 0.0];
    let r = classify_simple(2, &m, &c, &k);
    assert!(r.iter().all(|r| r.verdict == Verdict::Stable), "{r:?}");
}

#[test]
fn free_coordinate_is_a_rigid_body_zero() {
    // Two masses on a spring between them, damped to ground: the common
    // motion has no stiffness, a zero eigenvalue at every speed.
    let m = [1.0, 0.0, 0.0, 3.0];
    let c = [0.5, 0.0, 0.0, 0.2];
    let k = [4.0, -4.0, -4.0, 4.0];
    let r = classify_simple(2, &m, &c, &k);
    let zeros: Vec<_> = r
        .iter()
        .filter(|r| r.verdict == Verdict::Neutral(Neutral::RigidBody))
        .collect();
    assert_eq!(zeros.len(), 1, "{r:?}");
    assert!(zeros[0].re == 0.0 && zeros[0].im == 0.0);
    assert_eq!(
        r.iter().filter(|r| r.verdict == Verdict::Stable).count(),
        3,
        "{r:?}"
    );
}

#[test]
fn stiff_graded_problem_is_decided_by_refinement() {
    // A slow, slightly unstable mode beside a coordinate held by a 1e30 spring.
    let m = [1.0, 0.0, 0.0, 1.0];
    let c = [-0.02, 0.0, 0.0, 1.0];
    let k = [4.0, 1.0, 1.0, 1e30];
    let r = classify_simple(2, &m, &c, &k);
    let slow: Vec<_> = r.iter().filter(|r| r.modulus() < 10.0).collect();
    assert_eq!(slow.len(), 2, "{r:?}");
    for s in slow {
        assert_eq!(s.verdict, Verdict::Unstable, "{s:?}");
        assert!((s.re - 0.01).abs() < 1e-9, "{s:?}");
    }
}
