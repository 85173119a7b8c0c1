//! Unit tests of src/numeric/stiff.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use faer::{Mat, c64};

use railstab::numeric::stiff::*;

#[test]
fn a_stiff_spring_between_two_masses_is_their_rigid_link() {
    // x1 and x2 tied by P (x1 − x2)²/2; soft springs to ground k1, k2.
    let n = 2;
    let g = [1.0, -1.0, -1.0, 1.0];
    let c = Constraint::new(n, &g).expect("rank 1");
    assert_eq!((c.r, c.reduced()), (1, 1));
    // Restricted stiffness and mass: (k1 + k2), (m1 + m2) up to the basis' scale.
    let (m1, m2, k1, k2) = (2.0, 3.0, 5.0, 7.0);
    let km = c.project(&[k1, 0.0, 0.0, k2]);
    let mm = c.project(&[m1, 0.0, 0.0, m2]);
    assert!((km[0] / mm[0] - (k1 + k2) / (m1 + m2)).abs() < 1e-12);
    // The correction at P = 1e6 moves ω² = 12/5 by O(1/P).
    let p = 1e6;
    let w2 = (k1 + k2) / (m1 + m2);
    let s = c64::new(0.0, w2.sqrt());
    let q0 = Mat::<c64>::from_fn(2, 2, |i, j| {
        if i == j {
            s * s * [m1, m2][i] + c64::new([k1, k2][i], 0.0)
        } else {
            c64::new(0.0, 0.0)
        }
    });
    let dq0 = Mat::<c64>::from_fn(2, 2, |i, j| {
        if i == j {
            2.0 * s * [m1, m2][i]
        } else {
            c64::new(0.0, 0.0)
        }
    });
    let stiff: Vec<f64> = g.iter().map(|v| v * p).collect();
    let d = c
        .correction(&q0, &dq0, &stiff, &[(1.0, 0.0)], &[(1.0, 0.0)])
        .expect("correction")
        .0;
    // Exact: det [[k1 + P − m1ω², −P], [−P, k2 + P − m2ω²]] = 0.
    // (k1 + P)(k2 + P) − P² = k1 k2 + P (k1 + k2); the smaller root without
    // cancellation.
    let (a, b, cc) = (
        m1 * m2,
        -(m1 * (k2 + p) + m2 * (k1 + p)),
        k1 * k2 + p * (k1 + k2),
    );
    let w2_exact = 2.0 * cc / (-b + (b * b - 4.0 * a * cc).sqrt());
    let exact = w2_exact.sqrt();
    let corrected = s + d;
    assert!(d.norm() > 0.0 && d.norm() < 1e-4, "{d:?}");
    assert!(
        (corrected.im - exact).abs() < 1e-3 * d.norm(),
        "{corrected:?} vs {exact}"
    );
}
