//! Unit tests of src/numeric/montecarlo.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::numeric::montecarlo::*;

#[test]
fn normal_functions_agree() {
    for p in [
        1e-10,
        1e-4,
        0.01,
        0.0243,
        0.1,
        0.5,
        0.8,
        0.976,
        0.999,
        1.0 - 1e-9,
    ] {
        let z = normal_quantile(p);
        let back = normal_cdf(z);
        assert!(
            (back - p).abs() < 2e-7 * p.min(1.0 - p).max(1e-3),
            "{p} {z} {back}"
        );
    }
    assert!(normal_quantile(0.5).abs() < 1e-12);
    assert!((normal_quantile(0.975) - WILSON_Z).abs() < 1e-8);
}

#[test]
fn streams_are_per_sample() {
    assert_eq!(draws(7, 3, 4), draws(7, 3, 4));
    assert_ne!(draws(7, 3, 4), draws(7, 4, 4));
    assert_ne!(draws(7, 3, 4), draws(8, 3, 4));
    let u = draws(1, 0, 100_000);
    let mean = u.iter().sum::<f64>() / u.len() as f64;
    assert!((mean - 0.5).abs() < 0.005 && u.iter().all(|&x| x > 0.0 && x < 1.0));
}

#[test]
fn shards_cover_the_samples_once() {
    for (s, n) in [(10, 3), (3, 4), (1000, 7), (0, 2)] {
        let mut next = 0;
        for k in 1..=n {
            let r = shard_range(s, k, n);
            assert_eq!(r.start, next);
            next = r.end;
        }
        assert_eq!(next, s);
    }
}

#[test]
fn wilson_interval() {
    // Wilson (1927) for 0 of 10: [0, 0.2775].
    let (lo, hi) = wilson(0, 10, WILSON_Z);
    assert!(lo == 0.0 && (hi - 0.2775).abs() < 1e-4);
    let (lo, hi) = wilson(50, 100, WILSON_Z);
    assert!((lo - 0.4038).abs() < 1e-4 && (hi - 0.5962).abs() < 1e-4);
}

#[test]
fn truncation_stays_inside() {
    let s = parse_spread("d_x* normal 1 0.5 0.8..1.1\n", "f").unwrap();
    for u in [1e-9, 0.3, 0.9999999] {
        let x = s[0].value(u);
        assert!((0.8..=1.1).contains(&x), "{x}");
    }
}

#[test]
fn spread_errors_name_the_line() {
    let cases = [
        ("k normal 1\n", "f:1: expected `NAME DIST A B`"),
        ("# c\nk gauss 1 2\n", "f:2: unknown distribution `gauss`"),
        ("k normal 1 -2\n", "f:1: standard deviation `-2`"),
        (
            "k lognormal 1 0.5\n",
            "f:1: geometric standard deviation `0.5`",
        ),
        ("k uniform 2 1\n", "f:1: uniform range `2 1`"),
        ("k uniform 1 x\n", "f:1: malformed high `x`"),
        (
            "k uniform 1 2\nk normal 1 1\n",
            "f:2: parameter `k` is given twice",
        ),
        ("k normal 0 1 5..6e9x\n", "f:1: malformed truncation bound"),
        (
            "k normal 0 1 50..60\n",
            "f:1: truncation `50..60` of `k` holds no probability",
        ),
        ("", "f: no parameter"),
    ];
    for (text, want) in cases {
        let e = parse_spread(text, "f").unwrap_err().0;
        assert!(e.starts_with(want), "{text:?}: {e}");
    }
}

#[test]
fn quantiles_type7() {
    let v = [1.0, 2.0, 3.0, 4.0, f64::INFINITY];
    assert_eq!(quantile7(&v, 0.5), Some(3.0));
    assert_eq!(quantile7(&v, 0.25), Some(2.0));
    assert_eq!(quantile7(&v, 0.95), None);
}
