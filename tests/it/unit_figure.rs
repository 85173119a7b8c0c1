//! Unit tests of src/output/figure.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::output::chart::Label;
use railstab::output::figure::*;

#[test]
fn close_labels_move_apart() {
    let l = |x: f64, y: f64| Label {
        at: (x, y),
        text: String::new(),
        color: 0,
    };
    let mut ls = vec![l(0.5, 0.5), l(0.55, 0.52), l(0.52, 0.49), l(-0.5, 0.5)];
    separate_labels(&mut ls, 0.09, 0.6);
    for i in 0..3 {
        for j in 0..i {
            assert!((ls[i].at.1 - ls[j].at.1).abs() >= 0.09 - 1e-12, "{i} {j}");
        }
    }
    assert_eq!(ls[3].at, (-0.5, 0.5), "far enough to the side: stays");
}
