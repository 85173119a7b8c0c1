//! Unit tests of src/numeric/track.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::numeric::track::*;

fn c(re: f64, im: f64, v: &[(f64, f64)]) -> Candidate {
    Candidate {
        re,
        im,
        vector: v.to_vec(),
    }
}

#[test]
fn similarity_is_phase_and_scale_free() {
    let a = [(1.0, 0.0), (0.0, 1.0)];
    let b = [(0.0, 2.0), (-2.0, 0.0)]; // 2i · a
    assert!((similarity(&a, &b, &[1.0, 1.0]) - 1.0).abs() < 1e-12);
    let o = [(0.0, 1.0), (1.0, 0.0)];
    assert!(similarity(&a, &o, &[1.0, 1.0]) < 1e-12);
}

#[test]
fn new_and_ending_branches() {
    let steps = vec![
        vec![c(-1.0, 1.0, &[(1.0, 0.0), (0.0, 0.0)])],
        vec![
            c(-1.0, 1.1, &[(1.0, 0.0), (0.1, 0.0)]),
            c(-2.0, 0.0, &[(0.0, 0.0), (1.0, 0.0)]),
        ],
        vec![c(-2.1, 0.0, &[(0.0, 0.0), (1.0, 0.0)])],
    ];
    let b = track(&steps, &[1.0, 1.0]);
    assert_eq!(
        b,
        vec![
            Branch {
                start: 0,
                indices: vec![0, 0]
            },
            Branch {
                start: 1,
                indices: vec![1, 0]
            },
        ]
    );
}
