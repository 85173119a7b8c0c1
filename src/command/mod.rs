//! What a `railstab` command line says: the commands and their arguments, typed
//! by clap ([`args`]: the model and parameters in one struct,
//! [`args::ModelArgs`]), and for the figure commands the [`crate::study::Study`]
//! they describe ([`studies`]). Below the report: the report's figure set is
//! declared as command lines (src/report/cases.txt) that `reproduce --figures`
//! reads with this same parser ([`parse`]) into the same studies; running a
//! command is [`crate::cli`]'s.

pub mod args;
pub mod studies;

use std::path::PathBuf;

use clap::{CommandFactory, Parser, Subcommand};

use crate::Error;
use crate::numeric::sweep::{Family, Vary};
use crate::speed;
use args::{MethodArg, ModelArgs, OutArgs, Shard};

#[derive(Parser, Debug)]
#[command(
    name = "railstab",
    version,
    about = "Lateral stability of railway vehicles (after FRA/ORD-77/36)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// The built-in models, their coordinates and parameter sets.
    Models {
        #[arg(long)]
        json: bool,
    },
    /// A model's parameters: name, value, unit, description and provenance.
    Params {
        #[command(flatten)]
        m: ModelArgs,
        #[arg(long)]
        json: bool,
    },
    /// The symbolic listing of a model, or with --speed its numeric M, C, K.
    Matrices {
        #[command(flatten)]
        m: ModelArgs,
        /// Speed (mph by default; fps, m/s, km/h suffixes accepted).
        #[arg(long, allow_hyphen_values = true, value_parser = speed::parse)]
        speed: Option<f64>,
        /// With --params: the matrices split by powers of the speed V (M = Σ V^p M_p), for
        /// evaluating any speed outside railstab.
        #[arg(long)]
        split: bool,
        #[arg(long)]
        json: bool,
    },
    /// Eigenvalues, frequencies, damping ratios and mode shapes at one speed.
    Eig {
        #[command(flatten)]
        m: ModelArgs,
        /// Speed (mph by default; fps, m/s, km/h suffixes accepted).
        #[arg(long, allow_hyphen_values = true, value_parser = speed::parse)]
        speed: f64,
        #[arg(long)]
        json: bool,
    },
    /// Every crossing of the imaginary axis over a speed range, and the critical speed.
    Critical {
        #[command(flatten)]
        m: ModelArgs,
        /// Speed range LO..HI (mph by default), e.g. 1..600mph.
        #[arg(long, default_value = "1..600mph", allow_hyphen_values = true)]
        speeds: speed::Range,
        /// hopf: coarse scan, then Newton's method on the crossing itself;
        /// bisection: a 0.5 mph scan and bisection (the reference).
        #[arg(long, value_enum, default_value_t = MethodArg::Hopf)]
        method: MethodArg,
        #[arg(long)]
        json: bool,
    },
    /// The derived matrices against the report's Tables A.1, B.1 and C.1, element by
    /// element: conventions found, counts, and (for one model) every non-match and why.
    Audit {
        /// A model with a transcribed table (default: all of them).
        model: Option<String>,
        #[arg(long)]
        json: bool,
    },
    /// The report's cases: the report's figure, ours, the difference, the verdict.
    Reproduce {
        #[arg(long, conflicts_with = "figures")]
        json: bool,
        /// Write the report's figure set (SVG, PNG, CSV) and an index.html into DIR instead.
        #[arg(long, value_name = "DIR")]
        figures: Option<PathBuf>,
    },
    /// Root locus: the eigenvalues in the complex plane as the speed, or a parameter
    /// (--vary at one --speed), changes; modes tracked by eigenvector continuity.
    Locus {
        #[command(flatten)]
        m: ModelArgs,
        /// Speed range LO..HI (mph by default) of a locus against speed.
        #[arg(
            long,
            default_value = "25..300mph",
            allow_hyphen_values = true,
            conflicts_with = "vary"
        )]
        speeds: speed::Range,
        /// Vary a parameter instead: NAME=LO..HI[:log] in its unit, NAME*=LO..HI[:log] as a
        /// ratio to the set's value (needs --speed).
        #[arg(long, value_name = "NAME=LO..HI[:log]", allow_hyphen_values = true, value_parser = Vary::parse)]
        vary: Option<Vary>,
        /// The speed of a locus against a parameter.
        #[arg(long, allow_hyphen_values = true, value_parser = speed::parse)]
        speed: Option<f64>,
        /// One locus per value: NAME=V1,V2,… (NAME*= for ratios).
        #[arg(long, value_name = "NAME=V1,V2,…", allow_hyphen_values = true, value_parser = Family::parse)]
        family: Option<Family>,
        /// Points along the sweep.
        #[arg(long, default_value = "100", allow_hyphen_values = true, value_parser = args::points)]
        points: usize,
        /// Leave out of the picture branches above this frequency (Hz).
        #[arg(long, value_name = "HZ", allow_hyphen_values = true, value_parser = args::frequency)]
        max_freq: Option<f64>,
        /// Compute only the K-th of N parts of the sweep's points and print the
        /// partial result (JSON) for `railstab merge`.
        #[arg(long, value_name = "K/N", value_parser = Shard::parse, conflicts_with = "out")]
        shard: Option<Shard>,
        #[command(flatten)]
        o: OutArgs,
    },
    /// Stability boundary: every crossing speed against a parameter, unstable regions shaded.
    Boundary {
        #[command(flatten)]
        m: ModelArgs,
        /// The parameter: NAME=LO..HI[:log] in its unit, NAME*=LO..HI[:log] as a ratio to the set's value.
        #[arg(long, value_name = "NAME=LO..HI[:log]", allow_hyphen_values = true, value_parser = Vary::parse)]
        vary: Vary,
        /// One curve per value: NAME=V1,V2,… (NAME*= for ratios).
        #[arg(long, value_name = "NAME=V1,V2,…", allow_hyphen_values = true, value_parser = Family::parse)]
        family: Option<Family>,
        /// Speed range LO..HI searched at each point (mph by default).
        #[arg(long, default_value = "1..600mph", allow_hyphen_values = true)]
        speeds: speed::Range,
        /// Points along the parameter.
        #[arg(long, default_value = "40", allow_hyphen_values = true, value_parser = args::points)]
        points: usize,
        /// Compute only the K-th of N parts of the sweep's points and print the
        /// partial result (JSON) for `railstab merge`.
        #[arg(long, value_name = "K/N", value_parser = Shard::parse, conflicts_with = "out")]
        shard: Option<Shard>,
        #[command(flatten)]
        o: OutArgs,
    },
    /// Frequency and damping ratio of the least-damped mode against speed, one curve per
    /// parameter set (--params SET[,SET…]).
    SpeedSweep {
        #[command(flatten)]
        m: ModelArgs,
        #[arg(long, default_value = "1..100mph", allow_hyphen_values = true)]
        speeds: speed::Range,
        #[arg(long, default_value = "100", allow_hyphen_values = true, value_parser = args::points)]
        points: usize,
        /// Compute only the K-th of N parts of the sweep's points and print the
        /// partial result (JSON) for `railstab merge`.
        #[arg(long, value_name = "K/N", value_parser = Shard::parse, conflicts_with = "out")]
        shard: Option<Shard>,
        #[command(flatten)]
        o: OutArgs,
    },
    /// Pictures of one mode: phasors, plan and rear views at quarter-cycle steps.
    ModeShape {
        #[command(flatten)]
        m: ModelArgs,
        /// The speed of the mode (or --critical).
        #[arg(long, allow_hyphen_values = true, conflicts_with = "critical", value_parser = speed::parse)]
        speed: Option<f64>,
        /// Instead of --speed: the crossing mode at the critical speed in LO..HI.
        #[arg(long, value_name = "LO..HI", allow_hyphen_values = true)]
        critical: Option<speed::Range>,
        /// Which mode, in `eig`'s order (1 = least stable).
        #[arg(long, default_value = "1", allow_hyphen_values = true, value_parser = args::mode_index)]
        mode: usize,
        /// Instead of --mode: the oscillatory mode with the largest share of its kinetic
        /// energy in this coordinate (with --speed), e.g. beta for the wheelset's spin mode.
        #[arg(long, value_name = "COORDINATE", conflicts_with_all = ["critical", "mode"])]
        energy_in: Option<String>,
        #[command(flatten)]
        o: OutArgs,
    },
    /// Derivatives of the critical speed and hunting frequency with respect to every
    /// parameter (implicit-function theorem on the Hopf system, exact matrix
    /// derivatives), ranked by elasticity; with --speed, every eigenvalue's derivatives.
    Sensitivity {
        #[command(flatten)]
        m: ModelArgs,
        /// Speed range LO..HI (mph by default) searched for the critical speed.
        #[arg(long, default_value = "1..600mph", allow_hyphen_values = true)]
        speeds: speed::Range,
        /// Instead: the eigenvalues' derivatives at this speed (left and right eigenvectors).
        #[arg(long, allow_hyphen_values = true, value_parser = speed::parse)]
        speed: Option<f64>,
        /// Parameters moved together in proportion, NAME+NAME (repeatable): the
        /// group's elasticity, the sum of its members'.
        #[arg(long, value_name = "NAME+NAME")]
        group: Vec<String>,
        #[command(flatten)]
        o: OutArgs,
    },
    /// Maximise the critical speed over parameters within bounds (projected BFGS
    /// with exact sensitivities), with constraints and a robust mode.
    Optimize {
        #[command(flatten)]
        m: ModelArgs,
        /// The parameters and their bounds: NAME=LO..HI (its unit) or NAME*=LO..HI (ratio
        /// to the set's), comma-separated or repeated; positive ranges move in log space.
        #[arg(
            long,
            value_name = "NAME=LO..HI,…",
            allow_hyphen_values = true,
            required = true
        )]
        vary: Vec<String>,
        /// What to maximise.
        #[arg(long, value_enum, default_value_t = Objective::CriticalSpeed)]
        maximize: Objective,
        /// A constraint (repeatable): frequency<=HZ, frequency>=HZ, or
        /// critical(NAME=VALUE,…)>=SPEED (another critical speed, e.g. with worn wheels).
        #[arg(
            long = "subject-to",
            value_name = "CONSTRAINT",
            allow_hyphen_values = true
        )]
        subject_to: Vec<String>,
        /// Maximise the lowest critical speed over NAME=LO..HI (e.g. lambda1=0.05..0.4).
        #[arg(long, value_name = "NAME=LO..HI")]
        robust: Option<String>,
        /// Points of the robust range (evenly spaced, ends included).
        #[arg(long, default_value = "5", value_parser = args::points)]
        robust_points: usize,
        /// Speed range LO..HI (mph by default) searched for each critical speed.
        #[arg(long, default_value = "1..600mph", allow_hyphen_values = true)]
        speeds: speed::Range,
        #[arg(long)]
        json: bool,
    },
    /// Wheel/rail contact from profiles: the report's λ1, δ0, Δ1, a1 and, with --load,
    /// the Hertz ellipse and Kalker's f11, f12, f22, f33; jumps and flange contact.
    Contact(crate::contact::cli::ContactArgs),
    /// Equivalent conicity against amplitude (EN 15302), from profiles or a Δr table.
    Conicity(crate::contact::cli::ConicityArgs),
    /// Frequency response of the model's outputs to the track's irregularities
    /// (alignment, cross-level or gauge; every wheelset seeing the track its
    /// distance behind the foremost over V later): magnitude and phase against
    /// frequency or wavelength.
    Frf {
        #[command(flatten)]
        m: ModelArgs,
        /// Speed (mph by default); repeat for one curve per speed.
        #[arg(long, required = true, allow_hyphen_values = true, value_parser = speed::parse)]
        speed: Vec<f64>,
        /// The track quantity that drives the model.
        #[arg(long, value_enum, default_value_t = args::InputArg::Alignment)]
        input: args::InputArg,
        /// The outputs (the model's `output` names; default all), repeatable or comma separated.
        #[arg(long = "output", value_name = "NAME", value_delimiter = ',')]
        outputs: Vec<String>,
        /// Frequency range LO..HI in Hz (log-spaced points).
        #[arg(long, default_value = "0.1..20", allow_hyphen_values = true, value_parser = args::hz_range)]
        frequencies: (f64, f64),
        #[arg(long, default_value = "400", allow_hyphen_values = true, value_parser = args::points)]
        points: usize,
        /// Plot against the track's wavelength (ft) instead of frequency.
        #[arg(long)]
        wavelength: bool,
        #[command(flatten)]
        o: OutArgs,
    },
    /// Random response to a track spectrum: each output's RMS (and ISO 2631 Wd-weighted
    /// RMS of lateral accelerations) against speed.
    Response {
        #[command(flatten)]
        m: ModelArgs,
        /// Speed range LO..HI (mph by default).
        #[arg(long, default_value = "10..80mph", allow_hyphen_values = true)]
        speeds: speed::Range,
        /// Speeds in the range, evenly spaced.
        #[arg(long, default_value = "15", allow_hyphen_values = true, value_parser = args::points)]
        points: usize,
        /// The track: fra1 … fra6 (FRA track classes), ore-low, ore-high (ORE B176),
        /// or a file: a PSD table (`wavenumber [1/m], alignment [m^2/(1/m)]` …) or
        /// measured geometry (`distance [m], alignment [mm], cross_level [mm]` …).
        #[arg(long, value_parser = crate::response::spectrum::Track::parse)]
        track: crate::response::spectrum::Track,
        /// The wavelengths integrated over, LO..HI with a unit (m or ft), e.g. 1..300m.
        #[arg(long, default_value = "1..300m", allow_hyphen_values = true, value_parser = args::wavelengths)]
        wavelengths: crate::response::Band,
        /// The outputs (default all), repeatable or comma separated.
        #[arg(long = "output", value_name = "NAME", value_delimiter = ',')]
        outputs: Vec<String>,
        #[command(flatten)]
        o: OutArgs,
    },
    /// The distribution of the critical speed over uncertain parameters (a
    /// spread file: one `NAME DIST A B [LO..HI]` a line), in parallel; with
    /// --shard K/N one part of it, for `railstab merge`.
    Montecarlo {
        #[command(flatten)]
        m: ModelArgs,
        /// The spread file: `NAME DIST A B` a line (normal MEAN SD, lognormal
        /// MEDIAN GSD, uniform LO HI; `NAME*` for factors of the set's value;
        /// an optional truncation LO..HI; `#` comments).
        #[arg(long, value_name = "FILE")]
        spread: PathBuf,
        /// Number of samples.
        #[arg(long, value_parser = args::samples)]
        samples: u64,
        /// The seed of every sample's random stream.
        #[arg(long)]
        seed: u64,
        /// Speed range LO..HI searched for each sample's critical speed (mph by default).
        #[arg(long, default_value = "1..200mph", allow_hyphen_values = true)]
        speeds: speed::Range,
        /// The probability of hunting below this speed, with its 95 % Wilson interval.
        #[arg(long, allow_hyphen_values = true, value_parser = speed::parse)]
        service_speed: Option<f64>,
        #[arg(long, value_enum, default_value_t = MethodArg::Hopf)]
        method: MethodArg,
        /// Leave out the per-sample lists (critical_speeds_mph, frequencies_hz).
        #[arg(long)]
        summary_only: bool,
        /// Compute only the K-th of N parts of the samples and print the partial
        /// result (JSON) for `railstab merge`.
        #[arg(long, value_name = "K/N", value_parser = Shard::parse, conflicts_with = "out")]
        shard: Option<Shard>,
        #[command(flatten)]
        o: OutArgs,
    },
    /// Merge the partial results of a sharded run (`--shard K/N` of montecarlo,
    /// locus, boundary, speed-sweep) into exactly what the unsharded run gives.
    Merge {
        /// The partial results, every shard once, in any order.
        #[arg(required = true, value_name = "PART")]
        parts: Vec<PathBuf>,
        /// Write the result here: a figure (.svg, .png, its data beside) or the
        /// output the unsharded run prints; without it, stdout.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
    /// Time-domain simulation from an initial disturbance, at a constant speed
    /// or along a speed ramp: M q̈ + C q̇ + K q + f(q, q̇) = 0 from the generated
    /// matrices and the model's nonlinear elements (RADAU5 with error control).
    Simulate {
        #[command(flatten)]
        m: ModelArgs,
        /// Speed (mph by default; fps, m/s, km/h suffixes accepted).
        #[arg(long, allow_hyphen_values = true, value_parser = speed::parse, required_unless_present = "ramp", conflicts_with = "ramp")]
        speed: Option<f64>,
        /// Instead of --speed: a ramp FROM..TO (e.g. 120..20mph), linear in time over --over.
        #[arg(
            long,
            value_name = "FROM..TO",
            allow_hyphen_values = true,
            requires = "over"
        )]
        ramp: Option<speed::Ramp>,
        /// The ramp's length, seconds (e.g. 60s); the speed stays at TO after it.
        #[arg(long, value_name = "SECONDS", allow_hyphen_values = true, value_parser = args::seconds, requires = "ramp")]
        over: Option<f64>,
        /// The initial disturbance: COORD=VALUE (a displacement, ft or rad) or
        /// COORD'=VALUE (a rate, per second); repeatable or comma separated.
        #[arg(long, value_name = "COORD=VALUE", allow_hyphen_values = true, value_delimiter = ',', value_parser = crate::simulate::Initial::parse)]
        initial: Vec<crate::simulate::Initial>,
        /// Seconds simulated.
        #[arg(long, value_name = "SECONDS", allow_hyphen_values = true, value_parser = args::seconds)]
        duration: f64,
        /// Seconds between output samples (2 ms: ten a cycle at 50 Hz).
        #[arg(long, value_name = "SECONDS", default_value = "0.002", allow_hyphen_values = true, value_parser = args::seconds)]
        output_step: f64,
        /// The integrator's relative tolerance.
        #[arg(long, value_name = "RTOL", default_value = "1e-8", allow_hyphen_values = true, value_parser = args::tolerance)]
        tolerance: f64,
        /// Print the history as JSON: {"time_s": [...], "coordinates": {"NAME": [...]}, ...}.
        #[arg(long)]
        json: bool,
        /// Write the history as CSV to FILE.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Draw the history to FILE (.svg or .png).
        #[arg(long, value_name = "FILE")]
        plot: Option<PathBuf>,
        /// The saturating contacts' geometry from wheel and rail profiles (as
        /// `railstab contact` takes them, on its default track) instead of the
        /// set's λ1 and Δ1: e.g. `--profiles s1002 60e1` (a `nonlinear` variant).
        #[arg(long, num_args = 2, value_names = ["WHEEL", "RAIL"])]
        profiles: Vec<String>,
        /// The friction laws' regularisation (tanh over this fraction of the
        /// stated velocity amplitude), as `limit-cycles` takes it.
        #[arg(long, default_value = "0.001", value_parser = args::positive)]
        regularisation: f64,
    },
    /// Limit cycles of a nonlinear vehicle against speed: periodic orbits by
    /// orthogonal collocation, continued by pseudo-arclength from the Hopf point
    /// through folds; the nonlinear critical speed (the lowest speed with a
    /// stable cycle) beside the linear one; with --out the bifurcation diagram.
    LimitCycles {
        #[command(flatten)]
        m: ModelArgs,
        /// Speed range LO..HI (mph by default) of the Hopf search and the branch.
        #[arg(long, default_value = "1..200mph", allow_hyphen_values = true)]
        speeds: speed::Range,
        /// Mesh intervals over one period (Gauss-Legendre collocation of degree 4).
        #[arg(long, default_value = "40", value_parser = args::points)]
        intervals: usize,
        /// The most points along the branch.
        #[arg(long = "max-points", default_value = "300", value_parser = args::points)]
        max_points: usize,
        /// Stop the branch at this amplitude of the leading wheelset (ft).
        #[arg(long = "max-amplitude", default_value = "0.2", value_parser = args::positive)]
        max_amplitude: f64,
        /// The friction laws' regularisation (tanh over this fraction of the
        /// stated velocity amplitude).
        #[arg(long, default_value = "0.001", value_parser = args::positive)]
        regularisation: f64,
        /// Continue in a parameter at --speed instead: NAME=LO..HI in its
        /// unit, NAME*=LO..HI as a ratio to the set's value; the branch from
        /// the Hopf point in the parameter and from each cycle the speed
        /// branch (over --speeds) has at --speed.
        #[arg(long, value_name = "NAME=LO..HI", allow_hyphen_values = true, value_parser = Vary::parse, requires = "speed", conflicts_with = "fold_curve")]
        vary: Option<Vary>,
        /// The fixed speed of a parameter branch (mph by default).
        #[arg(long, allow_hyphen_values = true, value_parser = speed::parse)]
        speed: Option<f64>,
        /// The fold curve: the speed branch's folds and nonlinear critical
        /// speed at --points values of NAME=LO..HI[:log] (NAME*= for ratios).
        #[arg(long = "fold-curve", value_name = "NAME=LO..HI[:log]", allow_hyphen_values = true, value_parser = Vary::parse)]
        fold_curve: Option<Vary>,
        /// Points along the fold curve.
        #[arg(long, default_value = "8", value_parser = args::points)]
        points: usize,
        /// The scale of displacements in the arclength norm (ft, rad).
        #[arg(long = "displacement-scale", default_value = "0.001", value_parser = args::positive)]
        displacement_scale: f64,
        #[command(flatten)]
        o: OutArgs,
    },
    /// Check a model file: every error and warning as file:line:column, or (when
    /// it derives) its models and the Appendix-style listing.
    Check {
        /// The model file.
        file: PathBuf,
        /// Let the model file include files outside its own folder.
        #[arg(long = "allow-any-include")]
        allow_any_include: bool,
        /// Print only the problems and a one-line summary, not the listing.
        #[arg(long)]
        quiet: bool,
    },
}

/// What `optimize` maximises.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Objective {
    /// The critical speed (the lowest over --robust's range).
    CriticalSpeed,
}

impl Command {
    /// The study of a figure command (`locus`, `boundary`, `speed-sweep`,
    /// `mode-shape`), with its default title and note; None for the others.
    pub fn study(&self) -> Result<Option<studies::Built>, Error> {
        Ok(Some(match self {
            Command::Locus {
                m,
                speeds,
                vary,
                speed,
                family,
                points,
                max_freq,
                ..
            } => studies::locus(&studies::LocusArgs {
                m,
                speeds,
                vary: vary.as_ref(),
                speed: *speed,
                family: family.as_ref(),
                points: *points,
                max_freq: *max_freq,
            })?,
            Command::Boundary {
                m,
                vary,
                family,
                speeds,
                points,
                ..
            } => studies::boundary(&studies::BoundaryArgs {
                m,
                vary,
                family: family.as_ref(),
                speeds,
                points: *points,
            })?,
            Command::SpeedSweep {
                m, speeds, points, ..
            } => studies::speed_sweep(m, speeds, *points)?,
            Command::ModeShape {
                m,
                speed,
                critical,
                mode,
                energy_in,
                ..
            } => {
                studies::mode_shape(&studies::ModeArgs {
                    m,
                    speed: *speed,
                    critical: critical.as_ref(),
                    mode: *mode,
                    energy_in: energy_in.as_deref(),
                })?
                .0
            }
            _ => return Ok(None),
        }))
    }
}

impl Command {
    /// The figure and data of a command that draws its own figure (`frf`,
    /// `response`, `limit-cycles`: what its `--out` writes), None for the others.
    pub fn response_figure(
        &self,
    ) -> Result<Option<(crate::output::chart::Figure, crate::output::table::Table)>, Error> {
        use crate::response::view;
        Ok(Some(match self {
            Command::Frf {
                m,
                speed,
                input,
                outputs,
                frequencies,
                points,
                wavelength,
                ..
            } => {
                let (model, values) = m.resolve()?;
                view::frf(&view::FrfArgs {
                    model,
                    values: &values.values,
                    set: args::describe_values(&values),
                    speeds: speed,
                    kind: (*input).into(),
                    outputs,
                    freqs: *frequencies,
                    points: *points,
                    wavelength: *wavelength,
                })?
            }
            Command::Response {
                m,
                speeds,
                points,
                track,
                wavelengths,
                outputs,
                ..
            } => {
                let (model, values) = m.resolve()?;
                let grid = args::linear_speeds(speeds, *points);
                let sw = view::sweep(model, &values.values, &grid, track, *wavelengths, outputs)?;
                (
                    sw.figure(&model.name, &args::describe_values(&values)),
                    sw.table(),
                )
            }
            Command::LimitCycles {
                vary, fold_curve, ..
            } if vary.is_some() || fold_curve.is_some() => {
                return Err(Error::new(
                    "limit-cycles: only the speed branch's diagram is drawn as a declared figure, not --vary or --fold-curve",
                ));
            }
            Command::LimitCycles { m, speeds, .. } => {
                use crate::cycles::{vehicle, view};
                let settings = self.limit_cycles_settings().expect("limit-cycles");
                let (model, values) = m.resolve()?;
                let d = vehicle::limit_cycles(model, &values, speeds.lo, speeds.hi, &settings)?;
                let pts = view::points(&d);
                let set = args::describe_values(&values);
                view::drawn(model, &set, &d, &pts, speeds, &settings)
            }
            _ => return Ok(None),
        }))
    }
}

impl Command {
    /// How a `limit-cycles` command line continues its branch, None for the
    /// other commands.
    pub fn limit_cycles_settings(&self) -> Option<crate::cycles::vehicle::Settings> {
        let Command::LimitCycles {
            intervals,
            max_points,
            max_amplitude,
            regularisation,
            displacement_scale,
            ..
        } = self
        else {
            return None;
        };
        Some(crate::cycles::vehicle::Settings {
            mesh: crate::cycles::collocation::Mesh {
                intervals: *intervals,
                degree: 4,
            },
            max_points: *max_points,
            max_amplitude: *max_amplitude,
            regularisation: *regularisation,
            displacement_scale: *displacement_scale,
            ..Default::default()
        })
    }
}

/// One line naming the offending argument: a value our parsers refuse is their
/// message (prefixed with the argument's name when it does not say it); else
/// clap's first line, with the missing arguments or possible values it lists on
/// the next ones, and a pointer to `--help`.
pub fn clap_error_line(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    if e.kind() == ErrorKind::ValueValidation
        && let Some(source) = std::error::Error::source(e)
    {
        let msg = source.to_string();
        let flag = match e.get(ContextKind::InvalidArg) {
            Some(ContextValue::String(a)) => a.split(' ').next().unwrap_or("").to_string(),
            _ => String::new(),
        };
        return if flag.is_empty() || msg.contains(&flag) {
            msg
        } else {
            format!("{flag}: {msg}")
        };
    }
    let text = e.render().to_string();
    let mut lines = text.lines().map(str::trim).filter(|l| !l.is_empty());
    let first = lines
        .next()
        .unwrap_or("invalid arguments")
        .trim_start_matches("error: ");
    let line = match e.kind() {
        ErrorKind::MissingRequiredArgument => {
            let missing: Vec<&str> = lines.take_while(|l| !l.starts_with("Usage")).collect();
            format!("{first} {}", missing.join(", "))
        }
        ErrorKind::InvalidValue => match lines.find(|l| l.starts_with("[possible values")) {
            Some(p) => format!("{first} ({})", p.trim_matches(['[', ']'])),
            None => first.to_string(),
        },
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand | ErrorKind::MissingSubcommand => {
            let names: Vec<String> = Cli::command()
                .get_subcommands()
                .map(|c| c.get_name().to_string())
                .collect();
            format!("a command is required ({})", names.join(", "))
        }
        _ => first.to_string(),
    };
    format!("{line} (see `railstab --help`)")
}

/// Parses a command line as the binary would (`words` without `railstab`), for
/// commands declared in data (the report's figure set).
pub fn parse(words: &[&str]) -> Result<Cli, Error> {
    Cli::try_parse_from(std::iter::once("railstab").chain(words.iter().copied()))
        .map_err(|e| Error::new(clap_error_line(&e)))
}
