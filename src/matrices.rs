//! Numeric M, C, K: the matrices split by powers of the speed as the kernels
//! fill them, the dense row-major matrices at one speed that the analysis
//! works on, and the statically sized matrices of the typed per-model API.
//! Knows no model and no physics.

use std::collections::BTreeMap;
use std::sync::Arc;

use nalgebra::SMatrix;

/// Where a kernel's values go: the parts of M, C and K by powers of V, each
/// part a run of row-major element indices, in kernel order.
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// n × n matrices.
    pub n: usize,
    /// (matrix `M`/`C`/`K`, power of V, number of values) of each part.
    pub parts: Vec<(char, i32, usize)>,
    /// The row-major index of each value, part after part.
    pub index: Vec<u32>,
}

impl Layout {
    pub fn len(&self) -> usize {
        self.index.len()
    }
    pub fn is_empty(&self) -> bool {
        self.index.is_empty()
    }
    /// Each value's (matrix, power, row-major index), in order.
    pub fn slots(&self) -> impl Iterator<Item = (char, i32, usize)> + '_ {
        self.parts
            .iter()
            .flat_map(|&(m, p, count)| std::iter::repeat_n((m, p), count))
            .zip(&self.index)
            .map(|((m, p), &i)| (m, p, i as usize))
    }
}

/// M, C and K split by powers of the speed V: M(V) = Σ_p V^p M_p, and likewise
/// C and K, as the non-zero values of each part (`layout` says where they
/// stand). Parameters are evaluated once; any speed then costs a multiply-add
/// per value, and the V-derivatives are exact.
#[derive(Clone, Debug, PartialEq)]
pub struct Split {
    pub layout: Arc<Layout>,
    pub values: Vec<f64>,
}

impl Split {
    pub fn n(&self) -> usize {
        self.layout.n
    }

    fn add_to(&self, out: &mut [f64], name: char, v: f64, d: i32) {
        let mut k = 0;
        for &(m, p, count) in &self.layout.parts {
            if m == name {
                let f = if d == 0 {
                    crate::speed::power(v, p)
                } else {
                    p as f64 * crate::speed::power(v, p - 1)
                };
                if f != 0.0 {
                    for (i, x) in self.layout.index[k..k + count]
                        .iter()
                        .zip(&self.values[k..k + count])
                    {
                        out[*i as usize] += f * x;
                    }
                }
            }
            k += count;
        }
    }

    /// Matrix `name` at speed `v` (`d` = 0), or its derivative d/dV (`d` = 1),
    /// dense row-major.
    pub fn eval(&self, name: char, v: f64, d: i32) -> Vec<f64> {
        let n = self.n();
        let mut out = vec![0.0; n * n];
        self.add_to(&mut out, name, v, d);
        out
    }

    /// M, C and K at speed `v`.
    pub fn at(&self, v: f64) -> Matrices {
        Matrices {
            n: self.n(),
            m: self.eval('M', v, 0),
            c: self.eval('C', v, 0),
            k: self.eval('K', v, 0),
        }
    }

    /// M, C and K at speed `v`, written into `m`, `c`, `k` (row-major n × n).
    pub fn write_at(&self, v: f64, m: &mut [f64], c: &mut [f64], k: &mut [f64]) {
        for (name, out) in [('M', m), ('C', c), ('K', k)] {
            out.fill(0.0);
            self.add_to(out, name, v, 0);
        }
    }

    /// The split of dense parts, (matrix, power) → row-major n × n values (a
    /// reduced problem's, which no kernel fills): every non-zero value kept.
    pub fn from_parts(n: usize, parts: &BTreeMap<(char, i32), Vec<f64>>) -> Split {
        let (mut layout, mut values) = (
            Layout {
                n,
                parts: Vec::new(),
                index: Vec::new(),
            },
            Vec::new(),
        );
        for (&(m, p), x) in parts {
            let before = values.len();
            for (i, &v) in x.iter().enumerate().filter(|(_, v)| **v != 0.0) {
                layout.index.push(i as u32);
                values.push(v);
            }
            layout.parts.push((m, p, values.len() - before));
        }
        Split {
            layout: Arc::new(layout),
            values,
        }
    }

    /// Each part as a dense row-major matrix: (matrix, power) → values.
    pub fn parts(&self) -> BTreeMap<(char, i32), Vec<f64>> {
        let n = self.n();
        let mut out: BTreeMap<(char, i32), Vec<f64>> = BTreeMap::new();
        for ((m, p, i), x) in self.layout.slots().zip(&self.values) {
            out.entry((m, p)).or_insert_with(|| vec![0.0; n * n])[i] += x;
        }
        out
    }
}

/// Numeric M, C, K (row-major n × n) in the report's units.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrices {
    pub n: usize,
    pub m: Vec<f64>,
    pub c: Vec<f64>,
    pub k: Vec<f64>,
}

/// M, C and K of a model of N coordinates as statically sized matrices: what
/// the typed per-model API (`railstab::model::builtin::generated::half_car_11dof::assemble`)
/// returns.
#[derive(Clone, Debug, PartialEq)]
pub struct Mck<const N: usize> {
    pub m: SMatrix<f64, N, N>,
    pub c: SMatrix<f64, N, N>,
    pub k: SMatrix<f64, N, N>,
}

impl<const N: usize> Mck<N> {
    /// The matrices at speed `v` (ft/s) from a kernel's values laid out by
    /// `parts` (matrix, power, count) and `index` (row-major).
    pub fn at(parts: &[(char, i32, usize)], index: &[u32], values: &[f64], v: f64) -> Mck<N> {
        let mut out = Mck {
            m: SMatrix::zeros(),
            c: SMatrix::zeros(),
            k: SMatrix::zeros(),
        };
        let mut k = 0;
        for &(mat, p, count) in parts {
            let f = crate::speed::power(v, p);
            let target = match mat {
                'M' => &mut out.m,
                'C' => &mut out.c,
                _ => &mut out.k,
            };
            for (i, x) in index[k..k + count].iter().zip(&values[k..k + count]) {
                let i = *i as usize;
                target[(i / N, i % N)] += f * x;
            }
            k += count;
        }
        out
    }
}
