//! Unit tests of src/numeric/eigen.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use std::cmp::Ordering;

use railstab::numeric::eigen::*;

/// Deterministic pseudo-random numbers in [-1, 1) (64-bit LCG).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(f64::MIN_POSITIVE)
}

fn fro(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// ‖(s²M + sC + K)x‖₂ for complex s and x.
fn qep_residual(n: usize, m: &[f64], c: &[f64], k: &[f64], e: &Eigen) -> f64 {
    let (sr, si) = (e.re, e.im);
    let (s2r, s2i) = (sr * sr - si * si, 2.0 * sr * si);
    let mut r2 = 0.0;
    for i in 0..n {
        let (mut rr, mut ri) = (0.0, 0.0);
        for j in 0..n {
            let (xr, xi) = e.vector[j];
            let ar = s2r * m[i * n + j] + sr * c[i * n + j] + k[i * n + j];
            let ai = s2i * m[i * n + j] + si * c[i * n + j];
            rr += ar * xr - ai * xi;
            ri += ar * xi + ai * xr;
        }
        r2 += rr * rr + ri * ri;
    }
    r2.sqrt()
}

fn assert_sorted(v: &[(f64, f64)]) {
    for w in v.windows(2) {
        assert_ne!(cmp_value(w[0], w[1]), Ordering::Greater, "{w:?}");
    }
}

#[test]
fn one_dof_oscillator_matches_analytic_roots() {
    let (m, c, k): (f64, f64, f64) = (2.0, 0.4, 50.0);
    let disc = c * c - 4.0 * m * k;
    assert!(disc < 0.0);
    let re = -c / (2.0 * m);
    let im = (-disc).sqrt() / (2.0 * m);
    let expected = [(re, -im), (re, im)];

    let vals = eigenvalues(1, &[m], &[c], &[k]).unwrap();
    assert_eq!(vals.len(), 2);
    for (got, want) in vals.iter().zip(expected) {
        assert!(rel_close(got.0, want.0, 1e-10), "{got:?} vs {want:?}");
        assert!(rel_close(got.1, want.1, 1e-10), "{got:?} vs {want:?}");
    }

    let full = eigen(1, &[m], &[c], &[k]).unwrap();
    assert_eq!(full.len(), 2);
    for (e, want) in full.iter().zip(expected) {
        assert!(rel_close(e.re, want.0, 1e-10));
        assert!(rel_close(e.im, want.1, 1e-10));
        assert_eq!(e.vector.len(), 1);
        let (xr, xi) = e.vector[0];
        assert!(xr.hypot(xi) > 0.0);
    }
}

#[test]
fn one_dof_overdamped_real_roots() {
    let (m, c, k) = (1.0, 5.0, 4.0);
    let vals = eigenvalues(1, &[m], &[c], &[k]).unwrap();
    // roots -4 and -1
    assert!(rel_close(vals[0].0, -4.0, 1e-12) && vals[0].1 == 0.0);
    assert!(rel_close(vals[1].0, -1.0, 1e-12) && vals[1].1 == 0.0);
}

#[test]
fn undamped_two_dof_chain_frequencies() {
    // ground -k- m1 -k- m2, unit masses: ω² = k(3 ∓ √5)/2
    let kk = 7.0;
    let m = [1.0, 0.0, 0.0, 1.0];
    let c = [0.0; 4];
    let k = [2.0 * kk, -kk, -kk, kk];
    let w1 = (kk * (3.0 - 5f64.sqrt()) / 2.0).sqrt();
    let w2 = (kk * (3.0 + 5f64.sqrt()) / 2.0).sqrt();

    let vals = eigenvalues(2, &m, &c, &k).unwrap();
    assert_eq!(vals.len(), 4);
    assert_sorted(&vals);
    let mut ims: Vec<f64> = vals.iter().map(|v| v.1).collect();
    ims.sort_by(f64::total_cmp);
    for (got, want) in ims.iter().zip([-w2, -w1, w1, w2]) {
        assert!(rel_close(*got, want, 1e-10), "{got} vs {want}");
    }
    for v in &vals {
        assert!(v.0.abs() <= 1e-10 * w2, "{v:?}");
    }

    let full = eigen(2, &m, &c, &k).unwrap();
    for e in &full {
        let r = qep_residual(2, &m, &c, &k, e);
        let xn = e
            .vector
            .iter()
            .map(|&(a, b)| a * a + b * b)
            .sum::<f64>()
            .sqrt();
        assert!(r <= 1e-10 * xn * (e.re.hypot(e.im).powi(2) + fro(&k)));
    }
}

fn random_system(n: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = Lcg(seed);
    let mut m = vec![0.0; n * n];
    let mut c = vec![0.0; n * n];
    let mut k = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            m[i * n + j] = 0.2 * rng.next() + if i == j { 3.0 + rng.next() } else { 0.0 };
            c[i * n + j] = 2.0 * rng.next();
            k[i * n + j] = 20.0 * rng.next() + if i == j { 40.0 } else { 0.0 };
        }
    }
    (m, c, k)
}

#[test]
fn random_six_dof_residuals() {
    let n = 6;
    let (m, c, k) = random_system(n, 0x5eed_1234);
    let (nm, nc, nk) = (fro(&m), fro(&c), fro(&k));
    let full = eigen(n, &m, &c, &k).unwrap();
    assert_eq!(full.len(), 2 * n);
    for e in &full {
        assert_eq!(e.vector.len(), n);
        let xn = e
            .vector
            .iter()
            .map(|&(a, b)| a * a + b * b)
            .sum::<f64>()
            .sqrt();
        assert!(xn > 0.0);
        let s = e.re.hypot(e.im);
        let r = qep_residual(n, &m, &c, &k, e);
        let bound = 1e-9 * xn * (s * s * nm + s * nc + nk);
        assert!(
            r <= bound,
            "s = ({}, {}), residual {r} > {bound}",
            e.re,
            e.im
        );
    }

    // Sorted, conjugate-closed, and consistent with the values-only path.
    let from_full: Vec<(f64, f64)> = full.iter().map(|e| (e.re, e.im)).collect();
    assert_sorted(&from_full);
    let vals = eigenvalues(n, &m, &c, &k).unwrap();
    assert_eq!(vals.len(), 2 * n);
    assert_sorted(&vals);
    let scale = vals.iter().map(|v| v.0.hypot(v.1)).fold(0.0, f64::max);
    for (a, b) in vals.iter().zip(&from_full) {
        assert!(
            (a.0 - b.0).hypot(a.1 - b.1) <= 1e-10 * scale,
            "{a:?} vs {b:?}"
        );
    }
    for v in &vals {
        assert!(
            vals.iter().any(|w| w.0 == v.0 && w.1 == -v.1),
            "no conjugate for {v:?}"
        );
    }

    // Deterministic across calls.
    let again = eigenvalues(n, &m, &c, &k).unwrap();
    assert_eq!(
        vals.iter()
            .map(|v| (v.0.to_bits(), v.1.to_bits()))
            .collect::<Vec<_>>(),
        again
            .iter()
            .map(|v| (v.0.to_bits(), v.1.to_bits()))
            .collect::<Vec<_>>()
    );
}

#[test]
fn critically_damped_defective_root() {
    // m=1, c=2, k=1: double (defective) root s = -1.
    let vals = eigenvalues(1, &[1.0], &[2.0], &[1.0]).unwrap();
    for v in &vals {
        assert!((v.0 + 1.0).hypot(v.1) <= 1e-7, "{v:?}");
    }
    let full = eigen(1, &[1.0], &[2.0], &[1.0]).unwrap();
    assert_eq!(full.len(), 2);
    for e in &full {
        assert!((e.re + 1.0).hypot(e.im) <= 1e-7);
    }
    // Repeated undamped modes (two identical decoupled oscillators).
    let m = [1.0, 0.0, 0.0, 1.0];
    let k = [4.0, 0.0, 0.0, 4.0];
    let full = eigen(2, &m, &[0.0; 4], &k).unwrap();
    for e in &full {
        assert!(e.re.abs() <= 1e-12 && (e.im.abs() - 2.0).abs() <= 1e-12);
        assert!(qep_residual(2, &m, &[0.0; 4], &k, e) <= 1e-12);
    }
}

#[test]
fn larger_random_system_residuals() {
    for (n, seed) in [(30, 7u64), (45, 99)] {
        let (m, c, k) = random_system(n, seed);
        let (nm, nc, nk) = (fro(&m), fro(&c), fro(&k));
        let full = eigen(n, &m, &c, &k).unwrap();
        assert_eq!(full.len(), 2 * n);
        assert!(full.iter().any(|e| e.im != 0.0));
        for e in &full {
            let xn = e
                .vector
                .iter()
                .map(|&(a, b)| a * a + b * b)
                .sum::<f64>()
                .sqrt();
            let s = e.re.hypot(e.im);
            let r = qep_residual(n, &m, &c, &k, e);
            assert!(r <= 1e-9 * xn * (s * s * nm + s * nc + nk));
        }
        assert_eq!(eigenvalues(n, &m, &c, &k).unwrap().len(), 2 * n);
    }
}

#[test]
fn state_matrix_layout() {
    let m = [2.0, 0.0, 0.0, 4.0];
    let c = [2.0, 4.0, 8.0, 12.0];
    let k = [6.0, -2.0, -4.0, 20.0];
    let a = state_matrix(2, &m, &c, &k).unwrap();
    #[rustfmt::skip]
    let want = [
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 0.0, 1.0,
        -3.0, 1.0, -1.0, -2.0,
        1.0, -5.0, -2.0, -3.0,
    ];
    assert_eq!(a.len(), 16);
    for (g, w) in a.iter().zip(want) {
        assert!((g - w).abs() <= 1e-14, "{a:?}");
    }
}

#[test]
fn singular_mass_is_rejected() {
    let c = [0.0; 4];
    let k = [1.0, 0.0, 0.0, 1.0];
    for m in [
        [1.0, 2.0, 2.0, 4.0],
        [1.0, 0.0, 0.0, 0.0],
        [0.0; 4],
        [1.0, 0.0, 0.0, 1e-20],
    ] {
        assert_eq!(eigenvalues(2, &m, &c, &k), Err(EigenError::SingularMass));
        assert!(matches!(
            eigen(2, &m, &c, &k),
            Err(EigenError::SingularMass)
        ));
        assert_eq!(state_matrix(2, &m, &c, &k), Err(EigenError::SingularMass));
    }
}

#[test]
fn non_finite_input_is_rejected() {
    let m = [1.0, 0.0, 0.0, 1.0];
    let ok = [0.0; 4];
    let bad = [0.0, f64::NAN, 0.0, 0.0];
    let inf = [0.0, 0.0, f64::INFINITY, 0.0];
    assert_eq!(eigenvalues(2, &bad, &ok, &ok), Err(EigenError::NonFinite));
    assert_eq!(eigenvalues(2, &m, &bad, &ok), Err(EigenError::NonFinite));
    assert_eq!(eigenvalues(2, &m, &ok, &inf), Err(EigenError::NonFinite));
    assert!(matches!(
        eigen(2, &m, &ok, &bad),
        Err(EigenError::NonFinite)
    ));
}

#[test]
fn wrong_length_is_rejected() {
    let m = [1.0, 0.0, 0.0, 1.0];
    assert_eq!(
        eigenvalues(2, &m, &[0.0; 3], &m),
        Err(EigenError::Dimension {
            expected: 4,
            found: 3
        })
    );
    assert!(matches!(
        eigen(3, &m, &m, &m),
        Err(EigenError::Dimension {
            expected: 9,
            found: 4
        })
    ));
    assert!(matches!(
        state_matrix(2, &m, &m, &[0.0; 5]),
        Err(EigenError::Dimension { .. })
    ));
}

#[test]
fn empty_system() {
    assert_eq!(eigenvalues(0, &[], &[], &[]), Ok(Vec::new()));
    assert!(eigen(0, &[], &[], &[]).unwrap().is_empty());
    assert!(state_matrix(0, &[], &[], &[]).unwrap().is_empty());
}

#[test]
fn error_display() {
    let e = EigenError::Dimension {
        expected: 4,
        found: 3,
    };
    assert!(e.to_string().contains('4'));
    let _: &dyn std::error::Error = &EigenError::NoConvergence;
}
