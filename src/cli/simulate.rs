//! `simulate`: a time-domain run ([`crate::simulate`]) as a text summary or
//! the JSON scripts rely on, with the history as CSV and a figure beside it
//! when asked (written together, atomically).

use std::path::{Path, PathBuf};

use crate::Error;
use crate::command::Command;
use crate::command::args::describe_values;
use crate::output::{chart, files};
use crate::simulate::{self, Initial, Options, Speed, view};
use crate::speed::fps_to_mph;

/// `railstab simulate …`.
pub fn run(command: &Command) -> Result<String, Error> {
    let Command::Simulate {
        m,
        speed,
        ramp,
        over,
        initial,
        duration,
        output_step,
        tolerance,
        json,
        csv,
        plot,
        profiles,
        regularisation,
    } = command
    else {
        unreachable!("called for `simulate`")
    };
    check_outputs(csv.as_deref(), plot.as_deref())?;
    let (model, values) = m.resolve()?;
    let speed = match (speed, ramp, over) {
        (Some(v), _, _) => Speed::Constant(*v),
        (None, Some(r), Some(t)) => Speed::Ramp {
            from: r.from,
            to: r.to,
            over: *t,
        },
        _ => {
            return Err(Error::new(
                "give --speed, or --ramp FROM..TO with --over SECONDS",
            ));
        }
    };
    let options = Options {
        duration: *duration,
        output_step: *output_step,
        rtol: *tolerance,
        progress: true,
        geometry: match profiles.as_slice() {
            [] => None,
            [wheel, rail] => Some(railstab_contact_table(wheel, rail)?),
            _ => unreachable!("clap takes two"),
        },
        regularisation: *regularisation,
    };
    let h = simulate::run(model, &values.values, speed, initial, &options)?;
    let lateral = model.leading_lateral(&values.values)?;
    let set = describe_values(&values);
    let what = describe_run(&speed, ramp.as_ref().map(|r| r.text.as_str()), initial);
    let mut files: Vec<(PathBuf, Vec<u8>)> = Vec::new();
    if let Some(p) = csv {
        files.push((p.clone(), view::table(model, &h).csv().into_bytes()));
    }
    if let Some(p) = plot {
        let fig = view::figure(model, &h, &format!("{} ({set}) {what}", model.name));
        let bytes = if p.extension().and_then(|e| e.to_str()) == Some("png") {
            chart::png(&fig)?
        } else {
            chart::svg(&fig)?.into_bytes()
        };
        files.push((p.clone(), bytes));
    }
    let refs: Vec<(&Path, &[u8])> = files
        .iter()
        .map(|(p, b)| (p.as_path(), b.as_slice()))
        .collect();
    files::write_files_atomic(&refs)?;
    if *json {
        return Ok(format!(
            "{}\n",
            serde_json::to_string(&view::json(model, &h, lateral.as_ref())).expect("json")
        ));
    }
    let mut out = view::summary(model, &set, &h, &what, lateral.as_ref());
    for (p, _) in &files {
        out.push_str(&format!("wrote {}\n", p.display()));
    }
    Ok(out)
}

/// `at 60.00 mph from x_w1=0.01`, `on the ramp 120..20mph over 60 s from …`.
fn describe_run(speed: &Speed, ramp: Option<&str>, initial: &[Initial]) -> String {
    let at = match (speed, ramp) {
        (Speed::Constant(v), _) => format!("at {:.2} mph", fps_to_mph(*v)),
        (Speed::Ramp { over, .. }, Some(text)) => format!("on the ramp {text} over {over} s"),
        (Speed::Ramp { from, to, over }, None) => format!(
            "on the ramp {:.2}..{:.2} mph over {over} s",
            fps_to_mph(*from),
            fps_to_mph(*to)
        ),
    };
    if initial.is_empty() {
        format!("{at} from rest")
    } else {
        let from: Vec<String> = initial.iter().map(Initial::as_argument).collect();
        format!("{at} from {}", from.join(", "))
    }
}

/// Checks --csv and --plot before any computation: writable, a plot ending in
/// .svg or .png, and two different files.
fn check_outputs(csv: Option<&Path>, plot: Option<&Path>) -> Result<(), Error> {
    if let Some(p) = plot {
        if !matches!(p.extension().and_then(|e| e.to_str()), Some("svg" | "png")) {
            return Err(Error::new(format!(
                "--plot `{}` must be a file name ending in .svg or .png",
                p.display()
            )));
        }
        files::check_writable(p)?;
    }
    if let Some(p) = csv {
        files::check_writable(p)?;
        if plot == Some(p) {
            return Err(Error::new(format!(
                "--csv and --plot name the same file `{}`",
                p.display()
            )));
        }
    }
    Ok(())
}

/// The contact geometry table of a wheel and rail profile pair
/// (`railstab contact`'s profiles, its default track: gauge, cant,
/// back-to-back, r0), over ±15 mm every 0.05 mm.
fn railstab_contact_table(
    wheel: &str,
    rail: &str,
) -> Result<crate::nonlinear::ContactTable, Error> {
    use crate::contact::{geometry, profile};
    let setup = geometry::Setup {
        wheel: profile::load(wheel, profile::Body::Wheel)?,
        rail: profile::load(rail, profile::Body::Rail)?,
        gauge_mm: geometry::DEFAULT_GAUGE_MM,
        cant: geometry::DEFAULT_CANT,
        back_to_back_mm: geometry::DEFAULT_BACK_TO_BACK_MM,
        r0_mm: geometry::DEFAULT_R0_MM,
    };
    let g = geometry::Geometry::new(setup)?;
    crate::contact::table(&g, 15.0, 0.05, format!("{wheel} wheels on {rail} rails"))
        .map_err(|e| e.at(format!("--profiles {wheel} {rail}")))
}
