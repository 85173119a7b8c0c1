//! Mode tracking: which eigenvalue at one step of a sweep is the same mode as
//! which at the previous step. Modes are matched by eigenvector continuity (the
//! modulus of the normalised, weighted inner product of the mode shapes), not by
//! sorting eigenvalues, so a branch stays with its mode where two eigenvalues
//! pass close to each other. This module knows no model.

/// One eigenvalue of one step, with its mode shape (complex, one entry per coordinate).
#[derive(Clone, Debug)]
pub struct Candidate {
    pub re: f64,
    pub im: f64,
    pub vector: Vec<(f64, f64)>,
}

/// A tracked mode: the step it starts at and, for each following step, the index
/// of its candidate there, until it ends (a mode can appear or vanish where a
/// complex pair splits into real eigenvalues or joins).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Branch {
    pub start: usize,
    pub indices: Vec<usize>,
}

impl Branch {
    /// (step, candidate index) pairs.
    pub fn steps(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.indices
            .iter()
            .enumerate()
            .map(move |(k, &i)| (self.start + k, i))
    }
    pub fn last_step(&self) -> usize {
        self.start + self.indices.len() - 1
    }
}

/// |a^H W b| / sqrt(a^H W a · b^H W b), in [0, 1], with W = diag(weights).
pub fn similarity(a: &[(f64, f64)], b: &[(f64, f64)], weights: &[f64]) -> f64 {
    let (mut re, mut im, mut na, mut nb) = (0.0, 0.0, 0.0, 0.0);
    for ((x, y), w) in a.iter().zip(b).zip(weights) {
        // conj(x) * y
        re += w * (x.0 * y.0 + x.1 * y.1);
        im += w * (x.0 * y.1 - x.1 * y.0);
        na += w * (x.0 * x.0 + x.1 * x.1);
        nb += w * (y.0 * y.0 + y.1 * y.1);
    }
    let d = (na * nb).sqrt();
    if d > 0.0 { re.hypot(im) / d } else { 0.0 }
}

/// Below this similarity a candidate starts a new branch rather than continue one.
pub const MIN_SIMILARITY: f64 = 0.3;

/// Tracks modes over the steps of a sweep. `weights` (one per coordinate, e.g. the
/// diagonal of M) make the inner product independent of the coordinates' units.
/// Assignment is greedy on similarity, best pairs first (ties by index, so the
/// result is deterministic); each branch continues the candidate most like its
/// previous step's shape.
pub fn track(steps: &[Vec<Candidate>], weights: &[f64]) -> Vec<Branch> {
    let mut branches: Vec<Branch> = Vec::new();
    for (k, cands) in steps.iter().enumerate() {
        let active: Vec<usize> = (0..branches.len())
            .filter(|&b| k > 0 && branches[b].last_step() == k - 1)
            .collect();
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        for &b in &active {
            let last = *branches[b].indices.last().expect("non-empty branch");
            let prev = &steps[k - 1][last];
            for (i, c) in cands.iter().enumerate() {
                let s = similarity(&prev.vector, &c.vector, weights);
                if s >= MIN_SIMILARITY {
                    pairs.push((s, b, i));
                }
            }
        }
        pairs.sort_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
        let mut taken_b = vec![false; branches.len()];
        let mut taken_c = vec![false; cands.len()];
        for (_, b, i) in pairs {
            if !taken_b[b] && !taken_c[i] {
                taken_b[b] = true;
                taken_c[i] = true;
                branches[b].indices.push(i);
            }
        }
        for (i, t) in taken_c.iter().enumerate() {
            if !t {
                branches.push(Branch {
                    start: k,
                    indices: vec![i],
                });
            }
        }
    }
    branches
}
