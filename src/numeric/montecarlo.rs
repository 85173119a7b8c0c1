//! Monte Carlo over uncertain parameters: the spread file (one distribution per
//! parameter), every sample's values from (seed, sample index) alone, the
//! critical speed of each sample in parallel, and the statistics of the
//! distribution (quantiles, histogram, the probability of hunting below a speed
//! with its Wilson interval, first-order variance shares). Knows no particular
//! model and no output.
//!
//! Random numbers: sample `i`'s draws come from its own SplitMix64 stream
//! (Steele, Lea & Flood 2014, the generator of Java's `SplittableRandom`),
//! seeded with `mix(seed ⊕ mix(i + 1))` (`mix` the SplitMix64 finaliser), so a
//! sample's values depend on the seed and its index only: the same for any
//! thread count and any split into shards. Each parameter takes one uniform
//! draw u ∈ (0, 1) (53 bits, never 0 or 1) in the spread file's order, mapped by
//! the inverse distribution function (truncation: u mapped into [F(lo), F(hi)]
//! first), so the statistics can regenerate u from (seed, i) without keeping it.

use std::io::IsTerminal as _;
use std::ops::Range;

use rayon::prelude::*;

use crate::Error;
use crate::model::Model;
use crate::model::params::{Override, Values};
use crate::numeric::analysis::{self, Method};
use crate::numeric::sweep;
use crate::speed::fps_to_mph;

/// A parameter's distribution, in the parameter's unit or as a factor of the
/// set's value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Dist {
    /// Mean and standard deviation.
    Normal { mean: f64, sd: f64 },
    /// Median and geometric standard deviation (> 1): ln X ~ N(ln median, ln gsd).
    Lognormal { median: f64, gsd: f64 },
    /// Low and high.
    Uniform { lo: f64, hi: f64 },
}

impl Dist {
    fn name(&self) -> &'static str {
        match self {
            Dist::Normal { .. } => "normal",
            Dist::Lognormal { .. } => "lognormal",
            Dist::Uniform { .. } => "uniform",
        }
    }

    /// The distribution function.
    pub fn cdf(&self, x: f64) -> f64 {
        match *self {
            Dist::Normal { mean, sd } => normal_cdf((x - mean) / sd),
            Dist::Lognormal { median, gsd } => {
                if x <= 0.0 {
                    0.0
                } else {
                    normal_cdf((x / median).ln() / gsd.ln())
                }
            }
            Dist::Uniform { lo, hi } => ((x - lo) / (hi - lo)).clamp(0.0, 1.0),
        }
    }

    /// The inverse distribution function at u ∈ (0, 1).
    pub fn quantile(&self, u: f64) -> f64 {
        match *self {
            Dist::Normal { mean, sd } => mean + sd * normal_quantile(u),
            Dist::Lognormal { median, gsd } => median * (gsd.ln() * normal_quantile(u)).exp(),
            Dist::Uniform { lo, hi } => lo + u * (hi - lo),
        }
    }
}

/// One line of a spread file: `NAME DIST A B [LO..HI]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Spread {
    /// The parameter's name (without the `*`).
    pub name: String,
    /// `NAME*`: the values are factors of the set's value.
    pub factor: bool,
    pub dist: Dist,
    /// Truncation to [lo, hi] (same unit as the distribution).
    pub truncate: Option<(f64, f64)>,
    /// 1-based line in the file.
    pub line: usize,
}

impl Spread {
    /// The line as it would be written (canonical: for the job description).
    pub fn describe(&self) -> String {
        let (a, b) = match self.dist {
            Dist::Normal { mean, sd } => (mean, sd),
            Dist::Lognormal { median, gsd } => (median, gsd),
            Dist::Uniform { lo, hi } => (lo, hi),
        };
        let mut s = format!(
            "{}{} {} {a:?} {b:?}",
            self.name,
            if self.factor { "*" } else { "" },
            self.dist.name()
        );
        if let Some((lo, hi)) = self.truncate {
            s.push_str(&format!(" {lo:?}..{hi:?}"));
        }
        s
    }

    /// The value (or factor) for the uniform draw u.
    pub fn value(&self, u: f64) -> f64 {
        match self.truncate {
            None => self.dist.quantile(u),
            Some((lo, hi)) => {
                let (a, b) = (self.dist.cdf(lo), self.dist.cdf(hi));
                // The distribution function is good to about 1e-7 in the tails
                // (normal_cdf): the result is clamped into the interval.
                self.dist.quantile(a + u * (b - a)).clamp(lo, hi)
            }
        }
    }
}

/// Reads a spread file: one parameter a line, `NAME DIST A B` (whitespace
/// separated), DIST `normal` (mean, sd), `lognormal` (median, geometric sd) or
/// `uniform` (low, high), optionally a truncation `LO..HI`; `#` starts a comment.
/// Every error names `label:line`.
pub fn parse_spread(text: &str, label: &str) -> Result<Vec<Spread>, Error> {
    let mut out: Vec<Spread> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let at = |msg: String| Error::new(format!("{label}:{line}: {msg}"));
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let f: Vec<&str> = content.split_whitespace().collect();
        if f.len() != 4 && f.len() != 5 {
            return Err(at(format!(
                "expected `NAME DIST A B` (optionally a truncation LO..HI), found `{content}`"
            )));
        }
        let (name, factor) = match f[0].strip_suffix('*') {
            Some(n) => (n, true),
            None => (f[0], false),
        };
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(at(format!("malformed parameter name `{}`", f[0])));
        }
        if let Some(prev) = out.iter().find(|s| s.name == name) {
            return Err(at(format!(
                "parameter `{name}` is given twice (first on line {})",
                prev.line
            )));
        }
        let num = |s: &str, what: &str| -> Result<f64, Error> {
            match s.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(at(format!(
                    "malformed {what} `{s}` for `{}` (expected a finite number)",
                    f[0]
                ))),
            }
        };
        let dist = match f[1] {
            "normal" => {
                let (mean, sd) = (num(f[2], "mean")?, num(f[3], "standard deviation")?);
                if sd <= 0.0 {
                    return Err(at(format!(
                        "standard deviation `{}` of `{}` must be positive",
                        f[3], f[0]
                    )));
                }
                Dist::Normal { mean, sd }
            }
            "lognormal" => {
                let (median, gsd) = (
                    num(f[2], "median")?,
                    num(f[3], "geometric standard deviation")?,
                );
                if median <= 0.0 {
                    return Err(at(format!(
                        "median `{}` of `{}` must be positive",
                        f[2], f[0]
                    )));
                }
                if gsd <= 1.0 {
                    return Err(at(format!(
                        "geometric standard deviation `{}` of `{}` must be greater than 1",
                        f[3], f[0]
                    )));
                }
                Dist::Lognormal { median, gsd }
            }
            "uniform" => {
                let (lo, hi) = (num(f[2], "low")?, num(f[3], "high")?);
                if lo >= hi {
                    return Err(at(format!(
                        "uniform range `{} {}` of `{}` is empty or reversed (expected low < high)",
                        f[2], f[3], f[0]
                    )));
                }
                Dist::Uniform { lo, hi }
            }
            other => {
                return Err(at(format!(
                    "unknown distribution `{other}` for `{}` (expected normal, lognormal or uniform)",
                    f[0]
                )));
            }
        };
        let truncate = match f.get(4) {
            None => None,
            Some(t) => {
                let Some((lo, hi)) = crate::speed::split_range(t) else {
                    return Err(at(format!(
                        "malformed truncation `{t}` for `{}` (expected LO..HI)",
                        f[0]
                    )));
                };
                let (lo, hi) = (num(lo, "truncation bound")?, num(hi, "truncation bound")?);
                if lo >= hi {
                    return Err(at(format!(
                        "truncation `{t}` of `{}` is empty or reversed (expected LO < HI)",
                        f[0]
                    )));
                }
                let mass = dist.cdf(hi) - dist.cdf(lo);
                if mass.is_nan() || mass < 1e-9 {
                    return Err(at(format!(
                        "truncation `{t}` of `{}` holds no probability of its {} distribution",
                        f[0],
                        dist.name()
                    )));
                }
                Some((lo, hi))
            }
        };
        out.push(Spread {
            name: name.to_string(),
            factor,
            dist,
            truncate,
            line,
        });
    }
    if out.is_empty() {
        return Err(Error::new(format!(
            "{label}: no parameter in the spread file (one a line: NAME DIST A B)"
        )));
    }
    Ok(out)
}

/// Checks the spread's parameters against the model: each must be one it uses
/// (`label:line` names the line).
pub fn check_spread(model: &Model, spread: &[Spread], label: &str) -> Result<(), Error> {
    for s in spread {
        if model.used_index(&s.name).is_none() {
            let names: Vec<&str> = model
                .used_parameters()
                .map(|(_, p)| p.name.as_str())
                .collect();
            return Err(Error::new(format!(
                "{label}:{}: unknown parameter `{}` for model {} (parameters: {})",
                s.line,
                s.name,
                model.name,
                names.join(", ")
            )));
        }
    }
    Ok(())
}

/// The SplitMix64 finaliser (a bijection of 64-bit words).
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Sample `index`'s random stream (SplitMix64).
pub struct Stream(u64);

impl Stream {
    pub fn new(seed: u64, index: u64) -> Stream {
        Stream(mix(seed ^ mix(index.wrapping_add(1))))
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        mix(self.0)
    }
    /// Uniform in (0, 1): (k + ½)/2⁵³ for a 53-bit k.
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }
}

/// Sample `index`'s uniform draws, one per spread line.
pub fn draws(seed: u64, index: u64, count: usize) -> Vec<f64> {
    let mut s = Stream::new(seed, index);
    (0..count).map(|_| s.uniform()).collect()
}

/// Sample `index`'s parameter values: the base values with each spread
/// parameter drawn (a factor multiplies the base value).
pub fn sample_values(
    model: &Model,
    base: &Values,
    spread: &[Spread],
    seed: u64,
    index: u64,
) -> Result<Values, Error> {
    let u = draws(seed, index, spread.len());
    let ov: Vec<Override> = spread
        .iter()
        .zip(&u)
        .map(|(s, &u)| {
            let x = s.value(u);
            if s.factor {
                Override::Scale(s.name.clone(), x)
            } else {
                Override::Set(s.name.clone(), x)
            }
        })
        .collect();
    sweep::with_overrides(model, base, &ov)
}

/// One sample's result: the critical speed (mph) and the crossing mode's
/// frequency (Hz); None for a sample stable over the range (the frequency is
/// also None for one unstable at the range's lower end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub speed_mph: Option<f64>,
    pub frequency_hz: Option<f64>,
}

/// What a Monte Carlo run computes: the model with its base values, the spread,
/// the seed, the speed range (ft/s) and the method of each critical speed.
pub struct Job<'a> {
    pub model: &'a Model,
    pub base: &'a Values,
    pub spread: &'a [Spread],
    pub seed: u64,
    pub speeds: (f64, f64),
    pub method: Method,
}

impl Job<'_> {
    /// One sample's critical speed; an error names the sample and its values.
    pub fn outcome(&self, index: u64) -> Result<Outcome, Error> {
        let at = |e: Error, v: Option<&Values>| {
            let vals = v.map_or(String::new(), |v| {
                let d: Vec<String> = self
                    .spread
                    .iter()
                    .map(|s| {
                        let i = self.model.used_index(&s.name).unwrap_or(0);
                        format!("{}={}", s.name, crate::model::params::short(v.values[i]))
                    })
                    .collect();
                format!(" ({})", d.join(", "))
            });
            e.at(format!("sample {index}{vals}"))
        };
        let v = sample_values(self.model, self.base, self.spread, self.seed, index)
            .map_err(|e| at(e, None))?;
        let st =
            analysis::stability_with(self.model, &v, self.speeds.0, self.speeds.1, self.method)
                .map_err(|e| at(e, Some(&v)))?;
        Ok(Outcome {
            speed_mph: st.critical_fps().map(fps_to_mph),
            frequency_hz: st.critical().map(|c| c.frequency_hz),
        })
    }

    /// The outcomes of samples `range`, in parallel on every core, in sample
    /// order; the first error in that order wins. A progress bar shows on
    /// stderr when it is a terminal. Memory: the outcomes (two options a sample)
    /// and, per thread, one analysis.
    pub fn run(&self, range: Range<u64>) -> Result<Vec<Outcome>, Error> {
        let bar = if std::io::stderr().is_terminal() && range.end - range.start > 1 {
            let b = indicatif::ProgressBar::new(range.end - range.start);
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "{msg} [{bar:40}] {pos}/{len} samples, {elapsed} elapsed, ~{eta} left",
            ) {
                b.set_style(style.progress_chars("=> "));
            }
            b.set_message(format!("montecarlo {}", self.model.name));
            b
        } else {
            indicatif::ProgressBar::hidden()
        };
        let out: Vec<Result<Outcome, Error>> = range
            .into_par_iter()
            .map(|i| {
                let r = self.outcome(i);
                bar.inc(1);
                r
            })
            .collect();
        bar.finish_and_clear();
        out.into_iter().collect()
    }
}

/// The distribution function of the standard normal, Φ(z) = ½ erfc(−z/√2)
/// (erfc by the Chebyshev fit of Numerical Recipes, 2nd ed., §6.2: fractional
/// error below 1.2e-7).
pub fn normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let ans = t
        * (-z * z - 1.265_512_23
            + t * (1.000_023_68
                + t * (0.374_091_96
                    + t * (0.096_784_18
                        + t * (-0.186_288_06
                            + t * (0.278_868_07
                                + t * (-1.135_203_98
                                    + t * (1.488_515_87
                                        + t * (-0.822_152_23 + t * 0.170_872_77)))))))))
            .exp();
    if x >= 0.0 { ans } else { 2.0 - ans }
}

/// The standard normal's inverse distribution function at p ∈ (0, 1), by
/// Acklam's rational approximations (relative error below 1.15e-9).
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    const LOW: f64 = 0.024_25;
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < LOW {
        tail((-2.0 * p.ln()).sqrt())
    } else if p <= 1.0 - LOW {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    } else {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    }
}

/// The quantiles `summarize` reports.
pub const QUANTILES: [(f64, &str); 3] = [(0.05, "0.05"), (0.5, "0.5"), (0.95, "0.95")];

/// The Wilson score interval's z (95 %: the normal's 0.975 quantile).
pub const WILSON_Z: f64 = 1.959_963_984_540_054;

/// The probability of hunting below a service speed: k of n samples, with the
/// Wilson score interval (95 %).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Probability {
    pub service_mph: f64,
    pub hunting: usize,
    pub samples: usize,
    pub p: f64,
    pub lo: f64,
    pub hi: f64,
}

/// Wilson's score interval for k successes in n trials at `z`.
pub fn wilson(k: usize, n: usize, z: f64) -> (f64, f64) {
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// A parameter's first-order share of the critical speed's variance.
#[derive(Clone, Debug, PartialEq)]
pub struct FirstOrder {
    pub name: String,
    pub index: f64,
}

/// The statistics of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    pub samples: usize,
    /// Samples with a critical speed in the range.
    pub unstable: usize,
    /// (p, quantile in mph); None when it lies above the range (stable samples).
    pub quantiles: Vec<(f64, Option<f64>)>,
    /// Quantiles of the crossing frequency (Hz), over the samples that have one.
    pub frequency_quantiles: Vec<(f64, Option<f64>)>,
    pub mean_mph: Option<f64>,
    pub sd_mph: Option<f64>,
    /// Histogram of the critical speeds: bin edges (mph) and counts.
    pub edges: Vec<f64>,
    pub counts: Vec<usize>,
    pub below: Option<Probability>,
    /// Bins per parameter of the first-order estimator.
    pub bins: usize,
    pub first_order: Vec<FirstOrder>,
}

/// The p-quantile of sorted values, Hyndman and Fan's type 7 (linear between
/// order statistics: R's and NumPy's default); None when it would use an
/// infinite value (a stable sample, sorted last).
#[doc(hidden)] // public for the unit tests in tests/it
pub fn quantile7(sorted: &[f64], p: f64) -> Option<f64> {
    if sorted.is_empty() {
        return None;
    }
    let h = (sorted.len() - 1) as f64 * p;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    let (a, b) = (sorted[lo], sorted[hi]);
    if !a.is_finite() || !b.is_finite() {
        return None;
    }
    Some(a + (h - lo as f64) * (b - a))
}

/// The statistics of the outcomes (in sample order, samples 0..n) of a run
/// with `spread` and `seed` over speeds up to `hi_mph`. First-order indices by
/// the given-data estimator (the correlation ratio of binned inputs, Pearson's
/// η²; cf. Plischke, Borgonovo & Smith 2013): each parameter's draws u, which
/// the stream regenerates, fall into `bins` equal bins of probability; S_i =
/// Var_b(E[Y | bin])/Var(Y) with the small-sample bias removed as for an
/// adjusted R² (1 − (1 − η²)(n − 1)/(n − bins), at least 0). Y is the critical
/// speed with a stable sample counted at the range's top (`hi_mph`). Memory:
/// the sorted speeds and one sum per bin; nothing else per sample.
pub fn summarize(
    outcomes: &[Outcome],
    spread: &[Spread],
    seed: u64,
    hi_mph: f64,
    service_mph: Option<f64>,
) -> Summary {
    let n = outcomes.len();
    let mut speeds: Vec<f64> = outcomes
        .iter()
        .map(|o| o.speed_mph.unwrap_or(f64::INFINITY))
        .collect();
    speeds.sort_by(f64::total_cmp);
    let finite: Vec<f64> = speeds.iter().copied().filter(|x| x.is_finite()).collect();
    let unstable = finite.len();
    let mut freqs: Vec<f64> = outcomes.iter().filter_map(|o| o.frequency_hz).collect();
    freqs.sort_by(f64::total_cmp);
    let quantiles = QUANTILES
        .iter()
        .map(|&(p, _)| (p, quantile7(&speeds, p)))
        .collect();
    let frequency_quantiles = QUANTILES
        .iter()
        .map(|&(p, _)| (p, quantile7(&freqs, p)))
        .collect();
    let (mean_mph, sd_mph) = if unstable > 0 {
        let m = finite.iter().sum::<f64>() / unstable as f64;
        let v = if unstable > 1 {
            finite.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (unstable - 1) as f64
        } else {
            0.0
        };
        (Some(m), Some(v.sqrt()))
    } else {
        (None, None)
    };
    // Histogram over the unstable samples' range, about √n bins (5 to 50).
    let nbins = ((unstable as f64).sqrt().round() as usize).clamp(5, 50);
    let (edges, counts) = match (finite.first(), finite.last()) {
        (Some(&a), Some(&b)) => {
            let (a, b) = if b > a { (a, b) } else { (a - 0.5, a + 0.5) };
            let w = (b - a) / nbins as f64;
            let edges: Vec<f64> = (0..=nbins)
                .map(|i| if i == nbins { b } else { a + w * i as f64 })
                .collect();
            let mut counts = vec![0; nbins];
            for x in &finite {
                let k = (((x - a) / w).floor() as usize).min(nbins - 1);
                counts[k] += 1;
            }
            (edges, counts)
        }
        _ => (Vec::new(), Vec::new()),
    };
    let below = service_mph.map(|v| {
        let k = finite.iter().filter(|&&x| x < v).count();
        let (lo, hi) = wilson(k, n, WILSON_Z);
        Probability {
            service_mph: v,
            hunting: k,
            samples: n,
            p: k as f64 / n as f64,
            lo,
            hi,
        }
    });
    // First-order indices: one pass in sample order, regenerating the draws.
    let bins = ((n as f64).sqrt() / 2.0).floor().clamp(1.0, 50.0) as usize;
    let y = |o: &Outcome| o.speed_mph.unwrap_or(hi_mph);
    let mean = outcomes.iter().map(y).sum::<f64>() / n.max(1) as f64;
    let total = outcomes.iter().map(|o| (y(o) - mean).powi(2)).sum::<f64>();
    let k = spread.len();
    let mut sums = vec![0.0; k * bins];
    let mut cnt = vec![0usize; k * bins];
    for (i, o) in outcomes.iter().enumerate() {
        let u = draws(seed, i as u64, k);
        for (j, &uj) in u.iter().enumerate() {
            let b = ((uj * bins as f64) as usize).min(bins - 1);
            sums[j * bins + b] += y(o) - mean;
            cnt[j * bins + b] += 1;
        }
    }
    let first_order = spread
        .iter()
        .enumerate()
        .map(|(j, s)| {
            let between: f64 = (0..bins)
                .filter(|&b| cnt[j * bins + b] > 0)
                .map(|b| sums[j * bins + b].powi(2) / cnt[j * bins + b] as f64)
                .sum();
            let index = if total > 0.0 && n > bins {
                let eta2 = between / total;
                (1.0 - (1.0 - eta2) * (n - 1) as f64 / (n - bins) as f64).max(0.0)
            } else {
                0.0
            };
            FirstOrder {
                name: format!("{}{}", s.name, if s.factor { "*" } else { "" }),
                index,
            }
        })
        .collect();
    Summary {
        samples: n,
        unstable,
        quantiles,
        frequency_quantiles,
        mean_mph,
        sd_mph,
        edges,
        counts,
        below,
        bins,
        first_order,
    }
}

/// Shard `k` (1-based) of `n`: its samples, a contiguous run (the first
/// `samples mod n` shards one longer).
pub fn shard_range(samples: u64, k: u64, n: u64) -> Range<u64> {
    let start = |k: u64| (samples / n) * k + (samples % n).min(k);
    start(k - 1)..start(k)
}
