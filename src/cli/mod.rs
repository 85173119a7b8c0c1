//! Running a `railstab` command line ([`crate::command`] says what it is): each
//! command builds its whole output and returns it, so an error leaves no partial
//! output, except `reproduce`, which streams its cases as they are computed. The
//! commands live in the library, not the binary, because the report's figure set
//! is declared as command lines that `reproduce --figures` builds the same way
//! (and tests can run them in process); the binary only calls [`main`].

pub mod cycles;
pub mod design;
pub mod info;
pub mod merge;
pub mod montecarlo;
pub mod response;
pub mod simulate;
pub mod stability;

use std::io::Write;
use std::process::ExitCode;

use clap::Parser;

use crate::Error;
use crate::command::{Cli, Command, clap_error_line, studies};
use crate::output::files::write_stdout;
use crate::report::{figures, reproduce};

/// Runs a command, writing its output to `out`.
pub fn run(cli: Cli, out: &mut dyn Write) -> Result<(), Error> {
    let text = match &cli.command {
        Command::Models { json } => info::models(*json),
        Command::Params { m, json } => info::params(m, *json)?,
        Command::Matrices {
            m,
            speed,
            split,
            json,
        } => {
            if *split {
                info::split(m, *speed, *json)?
            } else {
                info::matrices(m, *speed, *json)?
            }
        }
        Command::Eig { m, speed, json } => stability::eig(m, *speed, *json)?,
        Command::Critical {
            m,
            speeds,
            method,
            json,
        } => stability::critical(m, speeds, (*method).into(), *json)?,
        Command::Audit { model, json } => info::audit(model.as_deref(), *json)?,
        Command::Reproduce { json, figures } => match figures {
            Some(dir) => figures::write_all(dir)?,
            None => return reproduce::stream(*json, out),
        },
        Command::Locus { shard: Some(s), .. }
        | Command::Boundary { shard: Some(s), .. }
        | Command::SpeedSweep { shard: Some(s), .. } => merge::shard_study(&cli.command, *s)?,
        Command::Locus { o, .. } | Command::Boundary { o, .. } | Command::SpeedSweep { o, .. } => {
            o.check()?;
            let what = match &cli.command {
                Command::Locus { .. } => "locus",
                Command::Boundary { .. } => "boundary",
                _ => "speed-sweep",
            };
            let built = cli.command.study()?.expect("a figure command");
            studies::run(built, o, what)?
        }
        Command::ModeShape {
            m,
            speed,
            critical,
            mode,
            energy_in,
            o,
        } => {
            o.check()?;
            let a = studies::ModeArgs {
                m,
                speed: *speed,
                critical: critical.as_ref(),
                mode: *mode,
                energy_in: energy_in.as_deref(),
            };
            let (built, none) = studies::mode_shape(&a)?;
            studies::run_mode(built, none, &a, o)?
        }
        Command::Frf { o, .. } => response::frf(&cli.command, o)?,
        Command::Response { o, .. } => response::response(&cli.command, o)?,
        Command::Sensitivity {
            m,
            speeds,
            speed,
            group,
            o,
        } => design::sensitivity(m, speeds, *speed, group, o.json, o)?,
        Command::Optimize {
            m,
            vary,
            maximize: _,
            subject_to,
            robust,
            robust_points,
            speeds,
            json,
        } => design::optimize(
            m,
            speeds,
            vary,
            subject_to,
            robust.as_deref(),
            *robust_points,
            *json,
        )?,
        Command::Montecarlo {
            m,
            spread,
            samples,
            seed,
            speeds,
            service_speed,
            method,
            summary_only,
            shard,
            o,
        } => montecarlo::run(&montecarlo::Args {
            m,
            spread,
            samples: *samples,
            seed: *seed,
            speeds,
            service_speed: *service_speed,
            method: *method,
            summary_only: *summary_only,
            shard: *shard,
            o,
        })?,
        Command::Simulate { .. } => simulate::run(&cli.command)?,
        Command::LimitCycles {
            m,
            speeds,
            vary,
            speed,
            fold_curve,
            points,
            o,
            ..
        } => {
            let settings = cli
                .command
                .limit_cycles_settings()
                .expect("a limit-cycles command");
            match (vary, fold_curve) {
                (Some(vary), _) => cycles::parameter_cycles(
                    m,
                    speeds,
                    speed.expect("clap requires --speed"),
                    vary,
                    &settings,
                    o,
                )?,
                (None, Some(f)) => cycles::fold_curve(m, speeds, f, *points, &settings, o)?,
                (None, None) => cycles::limit_cycles(m, speeds, &settings, o)?,
            }
        }
        Command::Merge { parts, out } => merge::merge(parts, out.as_deref())?,
        Command::Contact(a) => crate::contact::cli::contact(a)?,
        Command::Conicity(a) => crate::contact::cli::conicity(a)?,
        Command::Check {
            file,
            allow_any_include,
            quiet,
        } => info::check(file, *allow_any_include, *quiet)?,
    };
    write_stdout(out, text.as_bytes())
}

/// The `railstab` binary: parse, run, print; errors are one line on stderr and
/// exit status 2.
pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("error: {}", clap_error_line(&e));
            return ExitCode::from(2);
        }
    };
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    match run(cli, &mut out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // A model file's diagnostics say `file:line:column: error: …` themselves.
            let text = e.to_string();
            if text
                .lines()
                .next()
                .is_some_and(|l| l.contains(": error: ") || l.contains(": warning: "))
            {
                eprintln!("{text}");
            } else {
                eprintln!("error: {text}");
            }
            ExitCode::from(2)
        }
    }
}
