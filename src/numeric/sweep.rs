//! Sweeps: many analyses over a grid of speeds or parameter values, evaluated in
//! parallel (rayon) with a progress bar on a terminal (none when stderr is not
//! one), and the axes users write for them: `--vary NAME=LO..HI[:log]`,
//! `--family NAME=v1,v2,…` (`NAME*=` for ratios to the set's value, as the report
//! plots stiffnesses). This module knows no particular model: it runs
//! `analysis` over points and tracks modes with `track`.

use std::collections::BTreeMap;
use std::io::IsTerminal as _;
use std::sync::Mutex;

use rayon::prelude::*;

use crate::Error;
use crate::model::Model;
use crate::model::params::{Override, Values};
use crate::numeric::analysis::{self, Mode, ModeKind, Stability};
use crate::numeric::track::{self, Branch, Candidate};

/// How a sharded study (`--shard K/N`, `merge`) runs its points: every point
/// of every [`par_map`] of the process is numbered in call order (a study's
/// sweeps run one after another, so the numbering is the same in every shard
/// and in the merge).
#[derive(Debug)]
pub enum ShardMode {
    /// Compute only the points numbered k − 1 modulo n (round robin, so the
    /// shards take even shares of every sweep) and record their results; the
    /// others get a placeholder (`Default`), and what the study makes of them
    /// is thrown away.
    Compute { k: usize, n: usize },
    /// Every point's result from the recorded ones (the merge).
    Replay(BTreeMap<usize, serde_json::Value>),
}

struct ShardState {
    mode: ShardMode,
    next: usize,
    recorded: Vec<(usize, serde_json::Value)>,
}

static SHARD: Mutex<Option<ShardState>> = Mutex::new(None);

/// Starts running the process's sweeps sharded (or replayed).
pub fn shard_begin(mode: ShardMode) {
    *SHARD.lock().unwrap_or_else(|e| e.into_inner()) = Some(ShardState {
        mode,
        next: 0,
        recorded: Vec::new(),
    });
}

/// Ends it: the results recorded (point number, result) in point order, and
/// how many points the sweeps had.
pub fn shard_end() -> (Vec<(usize, serde_json::Value)>, usize) {
    match SHARD.lock().unwrap_or_else(|e| e.into_inner()).take() {
        Some(mut s) => {
            s.recorded.sort_by_key(|r| r.0);
            (s.recorded, s.next)
        }
        None => (Vec::new(), 0),
    }
}

/// Evaluates `f` on every item in parallel, results in the items' order; the first
/// error in that order wins (so errors are deterministic too). A progress bar
/// labelled `what` shows on stderr when it is a terminal. Sharded
/// ([`shard_begin`]), it computes its shard's items only, or replays them.
pub fn par_map<T, R, F>(items: &[T], what: &str, f: F) -> Result<Vec<R>, Error>
where
    T: Sync,
    R: Send + Default + serde::Serialize + serde::de::DeserializeOwned,
    F: Fn(&T) -> Result<R, Error> + Sync + Send,
{
    let plan = {
        let mut g = SHARD.lock().unwrap_or_else(|e| e.into_inner());
        match g.as_mut() {
            None => None,
            Some(s) => {
                let first = s.next;
                s.next += items.len();
                match &s.mode {
                    ShardMode::Compute { k, n } => Some((first, Some((*k, *n)))),
                    ShardMode::Replay(results) => {
                        let out = (first..first + items.len())
                            .map(|i| {
                                let v = results.get(&i).ok_or_else(|| {
                                    Error::new(format!("the partial results hold no point {i}"))
                                })?;
                                serde_json::from_value(v.clone()).map_err(|e| {
                                    Error::new(format!("malformed result of point {i}: {e}"))
                                })
                            })
                            .collect();
                        return out;
                    }
                }
            }
        }
    };
    let mine = |i: usize| match plan {
        Some((first, Some((k, n)))) => (first + i) % n == k - 1,
        _ => true,
    };
    let todo = (0..items.len()).filter(|&i| mine(i)).count();
    let bar = if std::io::stderr().is_terminal() && todo > 1 {
        let b = indicatif::ProgressBar::new(todo as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} points, {elapsed} elapsed, ~{eta} left",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        b.set_message(what.to_string());
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let out: Vec<Result<R, Error>> = items
        .par_iter()
        .enumerate()
        .map(|(i, t)| {
            if !mine(i) {
                return Ok(R::default());
            }
            let r = f(t);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let out: Vec<R> = out.into_iter().collect::<Result<_, _>>()?;
    if let Some((first, Some(_))) = plan {
        let rec: Vec<(usize, serde_json::Value)> = out
            .iter()
            .enumerate()
            .filter(|(i, _)| mine(*i))
            .map(|(i, r)| {
                serde_json::to_value(r)
                    .map(|v| (first + i, v))
                    .map_err(|e| Error::new(format!("cannot record point {}: {e}", first + i)))
            })
            .collect::<Result<_, _>>()?;
        if let Some(s) = SHARD.lock().unwrap_or_else(|e| e.into_inner()).as_mut() {
            s.recorded.extend(rec);
        }
    }
    Ok(out)
}

fn split_name(text: &str, flag: &str, example: &str) -> Result<(String, bool, String), Error> {
    let Some((name, rest)) = text.split_once('=') else {
        return Err(Error::new(format!(
            "malformed {flag} `{text}` (expected {example})"
        )));
    };
    let name = name.trim();
    let (name, ratio) = match name.strip_suffix('*') {
        Some(n) => (n.trim(), true),
        None => (name, false),
    };
    // Several parameters varied together: `k_flex+k_tor*=0.01..10:log`.
    let simple =
        |n: &str| !n.is_empty() && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !name.split('+').all(simple) {
        return Err(Error::new(format!(
            "malformed parameter name `{name}` in {flag} `{text}` (expected {example}; several parameters as NAME+NAME)"
        )));
    }
    let names: Vec<&str> = name.split('+').collect();
    if let Some((_, dup)) = names
        .iter()
        .enumerate()
        .find(|(i, n)| names[..*i].contains(n))
    {
        return Err(Error::new(format!(
            "parameter `{dup}` named twice in {flag} `{text}`"
        )));
    }
    Ok((name.to_string(), ratio, rest.trim().to_string()))
}

fn number(s: &str, flag: &str, text: &str) -> Result<f64, Error> {
    let v: f64 = s.trim().parse().map_err(|_| {
        Error::new(format!(
            "malformed value `{s}` in {flag} `{text}` (expected a number)"
        ))
    })?;
    if !v.is_finite() {
        return Err(Error::new(format!(
            "value `{s}` in {flag} `{text}` is not finite"
        )));
    }
    Ok(v)
}

/// A parameter varied over a range: `k_psi=1e5..1e7:log` in the parameter's unit, or
/// `k_ax*=0.001..10:log` as a ratio to the set's value.
#[derive(Clone, Debug, PartialEq)]
pub struct Vary {
    pub name: String,
    pub ratio: bool,
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

const VARY_EXAMPLE: &str = "NAME=LO..HI[:log], or NAME*=LO..HI[:log] for a ratio to the set's value, e.g. k_ax*=0.001..10:log";

impl Vary {
    pub fn parse(text: &str) -> Result<Vary, Error> {
        let flag = "--vary";
        let (name, ratio, rest) = split_name(text, flag, VARY_EXAMPLE)?;
        let (range, log) = match rest.rsplit_once(':') {
            Some((r, "log")) => (r, true),
            Some((r, "lin")) => (r, false),
            Some((_, opt)) => {
                return Err(Error::new(format!(
                    "unknown scale `{opt}` in {flag} `{text}` (expected `log` or `lin`)"
                )));
            }
            None => (rest.as_str(), false),
        };
        let Some((lo, hi)) = crate::speed::split_range(range) else {
            return Err(Error::new(format!(
                "malformed range `{range}` in {flag} `{text}` (expected LO..HI with two dots: {VARY_EXAMPLE})"
            )));
        };
        let (lo, hi) = (number(lo, flag, text)?, number(hi, flag, text)?);
        if lo >= hi {
            return Err(Error::new(format!(
                "empty or reversed range `{range}` in {flag} `{text}` (expected LO < HI)"
            )));
        }
        if log && lo <= 0.0 {
            return Err(Error::new(format!(
                "logarithmic range `{range}` in {flag} `{text}` must be positive"
            )));
        }
        Ok(Vary {
            name,
            ratio,
            lo,
            hi,
            log,
        })
    }

    /// `n` points from LO to HI inclusive, evenly spaced (in log when `:log`).
    pub fn points(&self, n: usize) -> Vec<f64> {
        let n = n.max(2);
        (0..n)
            .map(|i| {
                let t = i as f64 / (n - 1) as f64;
                if i == n - 1 {
                    self.hi
                } else if self.log {
                    // In powers of ten, so decades fall on round values (1, 10, 0.01).
                    10f64.powf(self.lo.log10() + t * (self.hi.log10() - self.lo.log10()))
                } else {
                    self.lo + t * (self.hi - self.lo)
                }
            })
            .collect()
    }

    pub fn overrides_at(&self, x: f64) -> Vec<Override> {
        axis_overrides(&self.name, self.ratio, x)
    }

    /// The first parameter of the axis (the one whose unit labels it).
    pub fn first(&self) -> &str {
        first_name(&self.name)
    }

    /// `k_ax/k_ax0` for ratios, else the name.
    pub fn label(&self) -> String {
        axis_label(&self.name, self.ratio)
    }
}

/// One override per parameter of the axis (`k_flex+k_tor` gives two).
fn axis_overrides(name: &str, ratio: bool, x: f64) -> Vec<Override> {
    name.split('+')
        .map(|n| {
            if ratio {
                Override::Scale(n.to_string(), x)
            } else {
                Override::Set(n.to_string(), x)
            }
        })
        .collect()
}

fn first_name(name: &str) -> &str {
    name.split('+').next().unwrap_or(name)
}

/// `k_ax/k_ax0` for a ratio, `(k_flex+k_tor)/nominal` for several (no comma: it heads
/// a CSV column); else the name(s).
fn axis_label(name: &str, ratio: bool) -> String {
    let several = name.contains('+');
    match (ratio, several) {
        (true, false) => format!("{name}/{name}0"),
        (true, true) => format!("({name})/nominal"),
        (false, _) => name.replace('+', " = "),
    }
}

/// An error when a family's parameters overlap the varied ones (the two would
/// compound on one parameter).
pub fn check_disjoint(vary: &Vary, family: Option<&Family>) -> Result<(), Error> {
    let Some(f) = family else { return Ok(()) };
    match vary
        .name
        .split('+')
        .find(|n| f.name.split('+').any(|m| m == *n))
    {
        Some(n) => Err(Error::new(format!(
            "parameter `{n}` is in both --vary `{}` and --family `{}`",
            vary.name, f.name
        ))),
        None => Ok(()),
    }
}

/// Several curves, one per value: `lambda1=0,0.033,0.05,0.1`, or `k_ax*=0.07,1` as ratios.
#[derive(Clone, Debug, PartialEq)]
pub struct Family {
    pub name: String,
    pub ratio: bool,
    pub values: Vec<f64>,
}

const FAMILY_EXAMPLE: &str =
    "NAME=V1,V2,…, or NAME*=R1,R2,… for ratios to the set's value, e.g. lambda1=0,0.033,0.05,0.1";

impl Family {
    pub fn parse(text: &str) -> Result<Family, Error> {
        let flag = "--family";
        let (name, ratio, rest) = split_name(text, flag, FAMILY_EXAMPLE)?;
        let values = rest
            .split(',')
            .map(|v| number(v, flag, text))
            .collect::<Result<Vec<f64>, Error>>()?;
        if let Some(v) = values
            .iter()
            .enumerate()
            .find_map(|(i, v)| values[..i].contains(v).then_some(v))
        {
            return Err(Error::new(format!(
                "value {v} given twice in {flag} `{text}`"
            )));
        }
        Ok(Family {
            name,
            ratio,
            values,
        })
    }
    pub fn overrides_at(&self, x: f64) -> Vec<Override> {
        axis_overrides(&self.name, self.ratio, x)
    }
    pub fn label(&self) -> String {
        axis_label(&self.name, self.ratio)
    }
    /// `k_ax/k_ax0 = 0.07`.
    pub fn describe(&self, x: f64) -> String {
        format!("{} = {x}", self.label())
    }
}

/// `values` with extra overrides applied after the user's (so a ratio is to the
/// set's value as the user left it); the result's override list says so.
pub fn with_overrides(model: &Model, base: &Values, extra: &[Override]) -> Result<Values, Error> {
    let mut v = base.clone();
    crate::model::params::apply(model, &mut v.values, extra)?;
    v.overrides.extend(extra.iter().cloned());
    Ok(v)
}

/// Speeds (ft/s) from `lo` to `hi` inclusive, `n` of them.
pub fn speed_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    Vary {
        name: String::new(),
        ratio: false,
        lo,
        hi,
        log: false,
    }
    .points(n)
}

/// The eigenvalues along a sweep, tracked into branches.
#[derive(Clone, Debug)]
pub struct Locus {
    /// The swept value at each step (speed in ft/s, or the parameter as the user gave it).
    pub steps: Vec<f64>,
    /// The modes at each step (zero eigenvalues left out).
    pub modes: Vec<Vec<Mode>>,
    pub branches: Vec<Branch>,
}

/// Tracks the modes of a sweep by eigenvector continuity, weighted by diag(M) at
/// the first step (kinetic-energy metric, independent of the coordinates' units),
/// on the eigenvectors as solved (the similarity does not depend on their scale).
pub fn track_modes(weights: &[f64], modes: &[Vec<Mode>]) -> Vec<Branch> {
    let cands: Vec<Vec<Candidate>> = modes
        .iter()
        .map(|ms| {
            ms.iter()
                .map(|m| Candidate {
                    re: m.re,
                    im: m.im,
                    vector: m.vector.clone(),
                })
                .collect()
        })
        .collect();
    track::track(&cands, weights)
}

fn mass_weights(model: &Model, values: &Values, speed_fps: f64) -> Vec<f64> {
    let mx = analysis::matrices(model, values, speed_fps);
    (0..mx.n)
        .map(|i| {
            let w = mx.m[i * mx.n + i].abs();
            if w > 0.0 && w.is_finite() { w } else { 1.0 }
        })
        .collect()
}

fn nonzero(ms: Vec<Mode>) -> Vec<Mode> {
    ms.into_iter()
        .filter(|m| m.kind != ModeKind::Zero)
        .collect()
}

/// Root locus against speed.
pub fn locus_speed(
    model: &Model,
    values: &Values,
    speeds_fps: &[f64],
    what: &str,
) -> Result<Locus, Error> {
    let modes = par_map(speeds_fps, what, |&v| {
        analysis::modes(model, values, v).map(nonzero)
    })?;
    let w = mass_weights(model, values, speeds_fps[0]);
    Ok(Locus {
        steps: speeds_fps.to_vec(),
        branches: track_modes(&w, &modes),
        modes,
    })
}

/// Root locus against a parameter at one speed.
pub fn locus_param(
    model: &Model,
    values: &Values,
    vary: &Vary,
    xs: &[f64],
    speed_fps: f64,
    what: &str,
) -> Result<Locus, Error> {
    let modes = par_map(xs, what, |&x| {
        let at = || format!("at {} = {x}", vary.label());
        let v = with_overrides(model, values, &vary.overrides_at(x)).map_err(|e| e.at(at()))?;
        analysis::modes(model, &v, speed_fps)
            .map(nonzero)
            .map_err(|e| e.at(at()))
    })?;
    let v0 = with_overrides(model, values, &vary.overrides_at(xs[0]))?;
    let w = mass_weights(model, &v0, speed_fps);
    Ok(Locus {
        steps: xs.to_vec(),
        branches: track_modes(&w, &modes),
        modes,
    })
}

/// The stability over a speed range at each parameter value, for each family value.
#[derive(Clone, Debug)]
pub struct BoundaryCurve {
    pub family_value: Option<f64>,
    /// (value as given, the parameter's value in its unit, the stability there).
    pub points: Vec<(f64, f64, Stability)>,
}

pub fn boundary(
    model: &Model,
    values: &Values,
    vary: &Vary,
    xs: &[f64],
    family: Option<&Family>,
    (lo_fps, hi_fps): (f64, f64),
    what: &str,
) -> Result<Vec<BoundaryCurve>, Error> {
    let fam: Vec<Option<f64>> = match family {
        Some(f) => f.values.iter().map(|v| Some(*v)).collect(),
        None => vec![None],
    };
    let index = model.parameter_index(vary.first());
    let jobs: Vec<(Option<f64>, f64)> = fam
        .iter()
        .flat_map(|fv| xs.iter().map(move |x| (*fv, *x)))
        .collect();
    let res = par_map(&jobs, what, |&(fv, x)| {
        let mut extra = Vec::new();
        let mut at = format!("at {} = {x}", vary.label());
        if let (Some(f), Some(fv)) = (family, fv) {
            extra.extend(f.overrides_at(fv));
            at = format!("{at}, {}", f.describe(fv));
        }
        extra.extend(vary.overrides_at(x));
        let v = with_overrides(model, values, &extra).map_err(|e| e.at(&at))?;
        let abs = index.map(|i| v.values[i]).unwrap_or(f64::NAN);
        let st = analysis::stability(model, &v, lo_fps, hi_fps).map_err(|e| e.at(&at))?;
        Ok((x, abs, st))
    })?;
    let mut it = res.into_iter();
    Ok(fam
        .into_iter()
        .map(|fv| BoundaryCurve {
            family_value: fv,
            points: it.by_ref().take(xs.len()).collect(),
        })
        .collect())
}

/// The least-damped oscillatory mode at each speed: the one that decays slowest
/// (largest real part, `eig`'s first oscillatory mode), the one that becomes
/// unstable at the critical speed; None where no mode oscillates. (By smallest
/// damping ratio a lightly damped stiff mode, e.g. axle torsion at hundreds of Hz,
/// would win at every speed.)
pub fn least_damped(
    model: &Model,
    sets: &[Values],
    speeds_fps: &[f64],
    what: &str,
) -> Result<Vec<Vec<Option<Mode>>>, Error> {
    let jobs: Vec<(usize, f64)> = (0..sets.len())
        .flat_map(|s| speeds_fps.iter().map(move |v| (s, *v)))
        .collect();
    let res = par_map(&jobs, what, |&(s, v)| {
        let ms = analysis::modes(model, &sets[s], v)?;
        Ok(ms
            .into_iter()
            .filter(|m| m.kind == ModeKind::Oscillatory)
            .max_by(|a, b| a.re.total_cmp(&b.re).then(b.im.total_cmp(&a.im))))
    })?;
    let mut it = res.into_iter();
    Ok(sets
        .iter()
        .map(|_| it.by_ref().take(speeds_fps.len()).collect())
        .collect())
}
