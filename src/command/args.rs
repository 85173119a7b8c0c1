//! The arguments commands share, typed by clap: the model and its parameters
//! ([`ModelArgs`], one struct for every command that takes a model), where a
//! figure goes ([`OutArgs`]), and the value parsers of numbers with limits. A
//! value that does not parse is refused by clap with one line naming it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use clap::{Args, ValueEnum};

use crate::Error;
use crate::contact::params::ParamsFile;
use crate::model::params::{self, Override, Values};
use crate::model::{self, Model, file};
use crate::numeric::analysis::Method;
use crate::output::{chart, files, table::Table};

/// The model and its parameter values: every command that analyses a model
/// takes these.
#[derive(Args, Clone, Debug)]
pub struct ModelArgs {
    /// The model (`railstab models` lists them), e.g. half_car_11dof or
    /// wheelset_3dof/consistent; with --model-file, the model or one of the
    /// variants of that file (default: its model).
    #[arg(required_unless_present = "model_file")]
    pub model: Option<String>,
    /// A model file of your own, derived at run time (no rebuild; `railstab
    /// check FILE` lists its problems).
    #[arg(long = "model-file", value_name = "FILE")]
    pub model_file: Option<PathBuf>,
    /// Let the model file include files outside its own folder.
    #[arg(long = "allow-any-include", requires = "model_file")]
    pub allow_any_include: bool,
    /// Parameter set (default: the model's first set).
    #[arg(long = "params", value_name = "SET")]
    pub set: Option<String>,
    /// Parameters computed from profiles (`railstab contact … --json` output),
    /// applied before --set and --scale.
    #[arg(long = "params-from", value_name = "FILE")]
    pub params_from: Option<PathBuf>,
    /// Override a parameter in its unit: NAME=VALUE (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE", value_parser = set_override)]
    pub sets: Vec<Override>,
    /// Scale a parameter: NAME=FACTOR (repeatable).
    #[arg(long = "scale", value_name = "NAME=FACTOR", value_parser = scale_override)]
    pub scales: Vec<Override>,
}

fn set_override(text: &str) -> Result<Override, Error> {
    Override::parse(text, false)
}

fn scale_override(text: &str) -> Result<Override, Error> {
    Override::parse(text, true)
}

/// A model file is derived once per process, however often a command asks.
type FileKey = (PathBuf, Option<String>, bool);
static LOADED: Mutex<BTreeMap<FileKey, &'static Model>> = Mutex::new(BTreeMap::new());

impl ModelArgs {
    /// The built-in model, or the model file's model or variant (its warnings
    /// on stderr, once).
    pub fn model(&self) -> Result<&'static Model, Error> {
        let Some(path) = &self.model_file else {
            return model::find(self.model.as_deref().unwrap_or_default());
        };
        let key = (path.clone(), self.model.clone(), self.allow_any_include);
        let mut loaded = LOADED.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(m) = loaded.get(&key) {
            return Ok(m);
        }
        let options = file::Options {
            allow_any_include: self.allow_any_include,
        };
        let m = file::load_one(path, self.model.as_deref(), &options, &mut |w| {
            eprintln!("{w}")
        })?;
        loaded.insert(key, m);
        Ok(m)
    }

    /// Whether any parameter argument was given.
    pub fn has_params(&self) -> bool {
        self.set.is_some()
            || self.params_from.is_some()
            || !self.sets.is_empty()
            || !self.scales.is_empty()
    }

    /// The parameters read from --params-from, if given.
    pub fn params_file(&self) -> Result<Option<ParamsFile>, Error> {
        self.params_from
            .as_deref()
            .map(ParamsFile::load)
            .transpose()
    }

    /// The overrides in the order they apply: the --params-from file's, then
    /// the command line's. clap does not keep the order of `--set` and `--scale`
    /// between them, so a parameter may be named once only on the command line
    /// (where it replaces the file's value).
    pub fn overrides(&self, m: &Model) -> Result<Vec<Override>, Error> {
        let mut ov = match self.params_file()? {
            Some(f) => f.overrides(m)?,
            None => Vec::new(),
        };
        let from_file = ov.len();
        for o in self.command_line() {
            if let Some(first) = ov[from_file..].iter().find(|x| x.name() == o.name()) {
                return Err(Error::new(format!(
                    "parameter `{}` is given twice ({} and {}): give it once",
                    o.name(),
                    first.as_argument(),
                    o.as_argument()
                )));
            }
            ov.push(o.clone());
        }
        Ok(ov)
    }

    /// The overrides given by --set and --scale.
    pub fn command_line(&self) -> impl Iterator<Item = &Override> {
        self.sets.iter().chain(&self.scales)
    }

    /// The model with the set and the overrides.
    pub fn resolve(&self) -> Result<(&'static Model, Values), Error> {
        let m = self.model()?;
        let v = self.values(m, self.set.as_deref())?;
        Ok((m, v))
    }

    /// The values of `set` (the model's first when None) with the overrides.
    pub fn values(&self, m: &Model, set: Option<&str>) -> Result<Values, Error> {
        params::resolve(m, set, &self.overrides(m)?)
    }
}

/// `hopf`, `bisection` or `follow`, the ways a crossing speed is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// A coarse scan, then Newton's method on the crossing itself.
    Hopf,
    /// A 0.5 mph scan and bisection (the reference).
    #[value(alias = "bisect")]
    Bisection,
    /// Full solves only where a certificate needs them; the least-damped modes
    /// followed in between on the quadratic problem.
    Follow,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Hopf => Method::Hopf,
            MethodArg::Bisection => Method::Bisection,
            MethodArg::Follow => Method::Follow,
        }
    }
}

/// `--points N`: from 2 to 10000.
pub fn points(text: &str) -> Result<usize, Error> {
    match text.trim().parse::<usize>() {
        Ok(n) if (2..=10_000).contains(&n) => Ok(n),
        _ => Err(Error::new(format!(
            "malformed --points `{text}` (expected a whole number from 2 to 10000)"
        ))),
    }
}

/// A positive, finite frequency in Hz.
pub fn frequency(text: &str) -> Result<f64, Error> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|f| f.is_finite() && *f > 0.0)
        .ok_or_else(|| {
            Error::new(format!(
                "malformed --max-freq `{text}` (expected a positive frequency in Hz)"
            ))
        })
}

/// A positive, finite number of seconds, with or without `s` (`60s`, `0.002`).
pub fn seconds(text: &str) -> Result<f64, Error> {
    let t = text.trim();
    let t = t.strip_suffix('s').unwrap_or(t).trim();
    t.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite() && *x > 0.0)
        .ok_or_else(|| {
            Error::new(format!(
                "malformed seconds `{text}` (expected a positive number of seconds, e.g. 60s)"
            ))
        })
}

/// A relative tolerance in (0, 0.01].
pub fn tolerance(text: &str) -> Result<f64, Error> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| *x > 0.0 && *x <= 1e-2)
        .ok_or_else(|| {
            Error::new(format!(
                "malformed tolerance `{text}` (expected a relative tolerance above 0 and at most 0.01, e.g. 1e-8)"
            ))
        })
}

/// A positive finite number.
pub fn positive(text: &str) -> Result<f64, Error> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|f| f.is_finite() && *f > 0.0)
        .ok_or_else(|| Error::new(format!("malformed `{text}` (expected a positive number)")))
}

/// A mode's place in `eig`'s order: 1 or more.
pub fn mode_index(text: &str) -> Result<usize, Error> {
    match text.trim().parse::<usize>() {
        Ok(k) if k >= 1 => Ok(k),
        _ => Err(Error::new(format!(
            "malformed --mode `{text}` (expected 1 or more, in `eig`'s order)"
        ))),
    }
}

/// `--input`: the track quantity that drives the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum InputArg {
    /// The track's lateral alignment.
    Alignment,
    /// The track's cross-level (the rails' roll).
    #[value(alias = "cross_level")]
    CrossLevel,
    /// The track's gauge (felt by one wheel's outputs only in these symmetric models).
    #[value(alias = "gage")]
    Gauge,
}

impl From<InputArg> for crate::response::Kind {
    fn from(a: InputArg) -> crate::response::Kind {
        match a {
            InputArg::Alignment => crate::response::Kind::Alignment,
            InputArg::CrossLevel => crate::response::Kind::CrossLevel,
            InputArg::Gauge => crate::response::Kind::Gauge,
        }
    }
}

/// `--frequencies LO..HI` in Hz: 0 < LO < HI, finite.
pub fn hz_range(text: &str) -> Result<(f64, f64), Error> {
    let bad = || {
        Error::new(format!(
            "malformed --frequencies `{text}` (expected LO..HI in Hz with 0 < LO < HI, e.g. 0.1..20)"
        ))
    };
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let p = |x: &str| {
        x.trim()
            .trim_end_matches("Hz")
            .trim_end_matches("hz")
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v > 0.0)
    };
    match (p(a), p(b)) {
        (Some(lo), Some(hi)) if lo < hi => Ok((lo, hi)),
        _ => Err(bad()),
    }
}

/// `--wavelengths LO..HI` with a unit (m or ft) after HI: the band of wavenumbers
/// 2π/HI..2π/LO in rad/ft.
pub fn wavelengths(text: &str) -> Result<crate::response::Band, Error> {
    let bad = || {
        Error::new(format!(
            "malformed --wavelengths `{text}` (expected LO..HI with 0 < LO < HI and a unit m or ft, e.g. 1..300m)"
        ))
    };
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    let b = b.trim();
    let (num, factor) = if let Some(x) = b.strip_suffix("ft") {
        (x, 1.0)
    } else if let Some(x) = b.strip_suffix('m') {
        (x, 1.0 / crate::speed::fps_to_si(1.0))
    } else {
        return Err(bad());
    };
    let p = |x: &str| {
        x.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v > 0.0)
    };
    match (p(a), p(num)) {
        (Some(lo), Some(hi)) if lo < hi => Ok(crate::response::Band {
            lo: 2.0 * std::f64::consts::PI / (hi * factor),
            hi: 2.0 * std::f64::consts::PI / (lo * factor),
        }),
        _ => Err(bad()),
    }
}

/// `points` speeds evenly spaced over `r` (ft/s).
pub fn linear_speeds(r: &crate::speed::Range, points: usize) -> Vec<f64> {
    (0..points)
        .map(|i| r.lo + (r.hi - r.lo) * i as f64 / (points - 1) as f64)
        .collect()
}

/// `--shard K/N`: the K-th of N parts of a study (1 ≤ K ≤ N ≤ 100000).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub k: u64,
    pub n: u64,
}

impl Shard {
    pub fn parse(text: &str) -> Result<Shard, Error> {
        let bad = || {
            Error::new(format!(
                "malformed --shard `{text}` (expected K/N with 1 <= K <= N <= 100000, e.g. 3/8)"
            ))
        };
        let (k, n) = text.trim().split_once('/').ok_or_else(bad)?;
        let (k, n): (u64, u64) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if k == 0 || k > n || n > 100_000 {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// The shards of one run as a merge meets them: their count (the first part's),
/// which part holds each, and the errors for a part of another count, a shard
/// given twice, or one missing.
pub struct Shards {
    n: u64,
    first: String,
    seen: Vec<Option<String>>,
}

impl Shards {
    /// The ledger of the run whose first part is `first`, of shard `shard`.
    pub fn new(first: &str, shard: &str) -> Result<Shards, Error> {
        let n = Shard::parse(shard).map_err(|e| e.at(first))?.n;
        Ok(Shards {
            n,
            first: first.to_string(),
            seen: vec![None; n as usize],
        })
    }

    pub fn n(&self) -> u64 {
        self.n
    }

    /// Part `name`'s shard, which must be one of this run's count.
    pub fn parse(&self, name: &str, shard: &str) -> Result<Shard, Error> {
        let s = Shard::parse(shard).map_err(|e| e.at(name))?;
        if s.n != self.n {
            return Err(Error::new(format!(
                "`{name}` is shard {shard} but `{}` is of {} shards",
                self.first, self.n
            )));
        }
        Ok(s)
    }

    /// Records that part `name` holds shard `s`, given once only.
    pub fn claim(&mut self, name: &str, s: Shard) -> Result<(), Error> {
        let slot = &mut self.seen[(s.k - 1) as usize];
        if let Some(other) = slot {
            return Err(Error::new(format!(
                "shard {s} is given twice (`{other}` and `{name}`)"
            )));
        }
        *slot = Some(name.to_string());
        Ok(())
    }

    /// Every shard given.
    pub fn complete(&self) -> Result<(), Error> {
        let missing: Vec<String> = self
            .seen
            .iter()
            .enumerate()
            .filter(|(_, s)| s.is_none())
            .map(|(k, _)| format!("{}/{}", k + 1, self.n))
            .collect();
        if missing.is_empty() {
            Ok(())
        } else {
            Err(Error::new(format!(
                "missing shard(s) {} of the run in `{}`",
                missing.join(", "),
                self.first
            )))
        }
    }
}

/// `--samples N`: from 1 to 10^9.
pub fn samples(text: &str) -> Result<u64, Error> {
    match text.trim().parse::<u64>() {
        Ok(n) if (1..=1_000_000_000).contains(&n) => Ok(n),
        _ => Err(Error::new(format!(
            "malformed --samples `{text}` (expected a whole number from 1 to 1000000000)"
        ))),
    }
}

/// Where a figure and its data go.
#[derive(Args, Clone, Debug, Default)]
pub struct OutArgs {
    /// Write the figure to FILE (.svg or .png) and its data beside it (.csv, or .json
    /// with --json); without it the data goes to stdout.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// The data as JSON instead of CSV.
    #[arg(long)]
    pub json: bool,
}

impl OutArgs {
    /// The data file beside the figure: `.csv`, or `.json` with --json.
    fn data_path(&self, figure: &Path) -> PathBuf {
        figure.with_extension(if self.json { "json" } else { "csv" })
    }

    /// Checks --out before any computation: a name ending in .svg or .png, in a
    /// directory that exists, where neither the figure nor its data file is a directory.
    pub fn check(&self) -> Result<(), Error> {
        let Some(p) = &self.out else { return Ok(()) };
        let stem_ok = p
            .file_stem()
            .and_then(|s| s.to_str())
            .is_some_and(|s| !s.is_empty() && s != "." && s != "..");
        if !stem_ok || !matches!(p.extension().and_then(|e| e.to_str()), Some("svg" | "png")) {
            return Err(Error::new(format!(
                "output file `{}` must be a file name ending in .svg or .png",
                p.display()
            )));
        }
        files::check_writable(p)?;
        files::check_writable(&self.data_path(p))
    }

    /// The data (CSV or JSON) for stdout, or the figure and its data written
    /// together (and what was written, for stdout).
    pub fn emit(&self, fig: &chart::Figure, data: &Table) -> Result<String, Error> {
        let text = if self.json {
            format!(
                "{}\n",
                serde_json::to_string_pretty(&data.json()).expect("json")
            )
        } else {
            data.csv()
        };
        let Some(path) = &self.out else {
            return Ok(text);
        };
        let pic = if path.extension().and_then(|e| e.to_str()) == Some("png") {
            chart::png(fig)?
        } else {
            chart::svg(fig)?.into_bytes()
        };
        let data_path = self.data_path(path);
        files::write_files_atomic(&[(path, &pic), (&data_path, text.as_bytes())])?;
        Ok(format!(
            "wrote {} and {}\n",
            path.display(),
            data_path.display()
        ))
    }
}

/// A set and its overrides as a title says them: `rbt (k_ax*=1000)`.
pub fn describe_values(v: &Values) -> String {
    if v.overrides.is_empty() {
        v.set.to_string()
    } else {
        format!(
            "{} ({})",
            v.set,
            v.overrides
                .iter()
                .map(|o| o.describe())
                .collect::<Vec<_>>()
                .join(", ")
        )
    }
}
