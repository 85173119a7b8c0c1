//! Figures: `reproduce --figures`, `locus`, `boundary`, `speed-sweep`, `mode-shape`.
//! The data beside Figure 3.6 is what `analysis::stability` and `critical` give;
//! mode tracking follows eigenvectors; output is byte-identical run to run and
//! written atomically; bad sweep arguments give one line naming the value.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use railstab::command::{self, Command};
use railstab::model;
use railstab::model::params::{self, Override};
use railstab::numeric::analysis;
use railstab::numeric::track::{self, Candidate};
use railstab::output::files;
use railstab::report::decl;
use railstab::speed::{fps_to_mph, mph_to_fps};

use crate::run;

/// The wheelset and set of Chapter 3's figures, for the command-line tests.
const WHEELSET: &str = "wheelset_3dof";
const WHEELSET_SET: &str = "table_3_1";

/// A declared figure's command, parsed as `reproduce --figures` parses it.
fn figure_command(id: &str) -> Command {
    let f = decl::decls().figure(id).expect("declared figure");
    let words: Vec<&str> = f.command.iter().map(String::as_str).collect();
    command::parse(&words).expect("command").command
}

/// Equal but for the last bit: serde_json's default float parser may read a
/// printed f64 one ulp off (the CSV side is read exactly by Rust's parser).
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs())
}

fn write_figures(name: &str) -> PathBuf {
    let dir = crate::scratch(name);
    let out = dir.join("out");
    let (code, stdout, err) = run(&["reproduce", "--figures", out.to_str().expect("utf-8")]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("index.html"), "{stdout}");
    out
}

/// The figure set, written once for the tests that read it.
fn figures() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| write_figures("figures-a"))
}

fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .expect("read dir")
        .map(|e| {
            let p = e.expect("entry").path();
            (
                p.file_name().expect("name").to_string_lossy().into_owned(),
                std::fs::read(&p).expect("read"),
            )
        })
        .collect()
}

/// One CSV record's fields: commas inside double quotes belong to the field, and
/// `""` inside quotes is one quote (how the figure writers quote a curve's name).
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out
}

fn csv(text: &str) -> Vec<BTreeMap<String, String>> {
    let mut lines = text.lines();
    let head = fields(lines.next().expect("header"));
    lines
        .map(|l| {
            let f = fields(l);
            assert_eq!(f.len(), head.len(), "a record of {} fields: {l}", f.len());
            head.iter().cloned().zip(f).collect()
        })
        .collect()
}

#[test]
fn reproduce_figures_writes_the_set_and_an_index() {
    let dir = figures();
    let fs = files(dir);
    for stem in [
        "fig_3_3",
        "fig_3_4",
        "fig_3_5",
        "fig_3_6",
        "fig_3_7",
        "fig_3_8",
        "fig_4_4",
        "fig_4_5",
        "fig_4_7",
        "fig_4_8",
        "fig_4_9",
        "fig_4_10",
        "fig_4_13",
        "fig_5_4",
        "fig_5_7",
        "fig_5_9",
        "fig_5_10",
        "ch3_hunting_mode",
        "ch3_spin_mode_0_088",
        "table_4_2_rbt",
        "table_4_2_pbt",
        "table_4_2_pt",
        "table_4_2_mft",
        "fig_4_14",
        "fig_5_5_vehicle_23dof_hopper_loaded_new",
        "fig_5_6_vehicle_9dof_hopper_empty_new",
        "fig_5_8_vehicle_9dof_hopper_loaded_heumann",
        "limit_cycles_wheelset",
        "limit_cycles_half_car",
        "limit_cycles_half_car_rbt",
        "limit_cycles_hopper",
    ] {
        for ext in ["svg", "png", "csv"] {
            let f = format!("{stem}.{ext}");
            assert!(fs.contains_key(&f), "{f} missing");
        }
        assert!(
            fs[&format!("{stem}.svg")].starts_with(b"<svg"),
            "{stem}.svg"
        );
        assert_eq!(&fs[&format!("{stem}.png")][1..4], b"PNG", "{stem}.png");
    }
    let index = String::from_utf8(fs["index.html"].clone()).expect("utf-8");
    assert!(index.starts_with("<!DOCTYPE html>") && index.trim_end().ends_with("</html>"));
    for f in fs.keys().filter(|f| f.ends_with(".svg")) {
        assert!(
            index.contains(&format!("<img src=\"{f}\"")),
            "{f} not shown"
        );
    }
    // The report's numbers beside the figures: Table 4.2's RBT and Figure 3.6's bound.
    assert!(index.contains("83.2 mph, 1.67 Hz"), "Table 4.2 numbers");
    assert!(index.contains("less than 1 % above"), "Figure 3.6 numbers");
    // No temporary file left, no absolute path in any output.
    for (name, bytes) in &fs {
        assert!(!name.starts_with('.'), "{name} left behind");
        let text = String::from_utf8_lossy(bytes);
        assert!(
            !text.contains(crate::root().to_str().expect("utf-8")),
            "{name} holds an absolute path"
        );
    }
}

#[test]
#[ignore = "slow (a second figure set): .ci/run runs it (cargo test --release --test it -- --ignored)"]
fn reproduce_figures_is_byte_identical_run_to_run() {
    let a = files(figures());
    let b = files(&write_figures("figures-b"));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, bytes) in &a {
        assert!(*bytes == b[name], "{name} differs between runs");
    }
}

/// A declared `limit-cycles` figure is the bifurcation diagram the command's
/// `--out` draws, byte for byte (one code path), and every built-in
/// nonlinear variant has one.
#[test]
fn the_set_draws_the_limit_cycles_as_their_command_does() {
    let f = decl::decls()
        .figure("limit_cycles_wheelset")
        .expect("declared");
    let dir = crate::scratch("figures-limit-cycles");
    let out = dir.join("w.svg");
    let mut words: Vec<&str> = f.command.iter().map(String::as_str).collect();
    words.extend(["--out", out.to_str().expect("utf-8")]);
    let (code, _, err) = run(&words);
    assert_eq!(code, 0, "{err}");
    let set = figures();
    for (mine, theirs) in [
        ("w.svg", "limit_cycles_wheelset.svg"),
        ("w.csv", "limit_cycles_wheelset.csv"),
    ] {
        assert!(
            std::fs::read(dir.join(mine)).expect("written")
                == std::fs::read(set.join(theirs)).expect("in the set"),
            "{theirs} differs from `limit-cycles --out`"
        );
    }
    // Every built-in nonlinear variant has its diagram in the set.
    let nonlinear: Vec<&str> = railstab::model::models()
        .iter()
        .map(|m| m.name.as_str())
        .filter(|n| n.ends_with("/nonlinear"))
        .collect();
    assert_eq!(nonlinear.len(), 3, "{nonlinear:?}");
    for name in nonlinear {
        assert!(
            decl::decls()
                .figures
                .iter()
                .any(|f| f.command[0] == "limit-cycles" && f.command[1] == name),
            "no diagram of {name} in the set"
        );
    }
    // A declared --vary or --fold-curve run is refused, not drawn as the speed branch.
    let words = [
        "limit-cycles",
        "wheelset_3dof/nonlinear",
        "--speeds",
        "250..330",
        "--fold-curve",
        "mu=0.1..0.6",
    ];
    let err = command::parse(&words)
        .expect("parses")
        .command
        .response_figure()
        .expect_err("refused");
    assert!(err.to_string().contains("--fold-curve"), "{err}");
}

#[test]
fn figure_3_6_csv_holds_the_crossing_speeds_of_stability_and_critical() {
    let text = std::fs::read_to_string(figures().join("fig_3_6.csv")).expect("csv");
    let rows = csv(&text);
    let Command::Boundary {
        m: args, speeds, ..
    } = figure_command("fig_3_6")
    else {
        panic!("Figure 3.6 is a boundary");
    };
    let (m, _) = args.resolve().expect("model");
    let set = args.set.clone().expect("a set");
    let (lo, hi) = (fps_to_mph(speeds.lo), fps_to_mph(speeds.hi));
    let mut by_ratio: BTreeMap<String, Vec<&BTreeMap<String, String>>> = BTreeMap::new();
    for r in &rows {
        by_ratio.entry(r["k_ax/k_ax0"].clone()).or_default().push(r);
    }
    assert!(by_ratio.len() >= 50, "{} points", by_ratio.len());
    let mut crossings = 0;
    for (ratio, rs) in &by_ratio {
        let x: f64 = ratio.parse().expect("ratio");
        let v =
            params::resolve(m, Some(&set), &[Override::Scale("k_ax".into(), x)]).expect("values");
        let st = analysis::stability(m, &v, speeds.lo, speeds.hi).expect("stability");
        let ours: Vec<f64> = rs
            .iter()
            .filter(|r| !r["speed_mph"].is_empty())
            .map(|r| r["speed_mph"].parse().expect("speed"))
            .collect();
        let theirs: Vec<f64> = st
            .crossings
            .iter()
            .map(|c| railstab::speed::fps_to_mph(c.speed_fps))
            .collect();
        assert_eq!(ours, theirs, "k_ax/k_ax0 = {ratio}");
        let dirs: Vec<&str> = rs
            .iter()
            .filter(|r| !r["direction"].is_empty())
            .map(|r| r["direction"].as_str())
            .collect();
        let want: Vec<&str> = st.crossings.iter().map(|c| c.direction.as_str()).collect();
        assert_eq!(dirs, want, "k_ax/k_ax0 = {ratio}");
        crossings += ours.len();
    }
    assert!(crossings >= 50, "{crossings} crossings");
    // And `critical` on the command line reports the same speeds (the nominal point
    // and the stiffest).
    for ratio in ["1", "10"] {
        let (code, out, err) = run(&[
            "critical",
            WHEELSET,
            "--params",
            WHEELSET_SET,
            "--scale",
            &format!("k_ax={ratio}"),
            "--speeds",
            &format!("{lo:.0}..{hi:.0}mph"),
            "--json",
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).expect("json");
        let cli: Vec<f64> = v["crossings"]
            .as_array()
            .expect("crossings")
            .iter()
            .map(|c| c["speed_mph"].as_f64().expect("mph"))
            .collect();
        let csv_speeds: Vec<f64> = by_ratio[ratio]
            .iter()
            .filter(|r| !r["speed_mph"].is_empty())
            .map(|r| r["speed_mph"].parse().expect("speed"))
            .collect();
        assert!(!cli.is_empty());
        assert_eq!(cli.len(), csv_speeds.len(), "k_ax/k_ax0 = {ratio}");
        for (a, b) in cli.iter().zip(&csv_speeds) {
            assert!(same(*a, *b), "k_ax/k_ax0 = {ratio}: {a} against {b}");
        }
    }
}

#[test]
fn tracking_follows_the_eigenvector_where_eigenvalues_pass_close() {
    // Two modes whose eigenvalues pass within 0.01 of each other between steps 1 and
    // 2: sorted by frequency (or matched to the nearest eigenvalue) the branches
    // would swap modes; by eigenvector each stays with its own shape.
    let a = [(1.0, 0.0), (0.1, 0.05), (0.0, 0.0)];
    let b = [(0.05, 0.0), (0.0, 0.1), (1.0, 0.2)];
    let step = |fa: f64, fb: f64, swap: bool| {
        let ca = Candidate {
            re: -1.0,
            im: fa,
            vector: a.iter().map(|z| (z.0 * 2.0, z.1 * 2.0)).collect(),
        };
        let cb = Candidate {
            re: -1.0,
            im: fb,
            vector: b.iter().map(|z| (-z.1, z.0)).collect(), // i · b: phase-free
        };
        if swap { vec![cb, ca] } else { vec![ca, cb] }
    };
    let steps = vec![
        step(10.0, 12.0, false),
        step(10.995, 11.005, false),
        step(11.005, 10.995, true),
        step(12.0, 10.0, true),
    ];
    let branches = track::track(&steps, &[1.0, 1.0, 1.0]);
    assert_eq!(branches.len(), 2, "{branches:?}");
    for br in &branches {
        assert_eq!(br.start, 0);
        let shapes: Vec<&Vec<(f64, f64)>> = br.steps().map(|(k, i)| &steps[k][i].vector).collect();
        for w in shapes.windows(2) {
            assert!(track::similarity(w[0], w[1], &[1.0, 1.0, 1.0]) > 0.999);
        }
    }
    // The branch that starts with the lower eigenvalue (mode a) ends with the higher.
    let first = branches.iter().find(|b| b.indices[0] == 0).expect("mode a");
    let (k, i) = first.steps().last().expect("last");
    assert_eq!(steps[k][i].im, 12.0);
}

#[test]
fn locus_tracks_every_step_of_the_wheelset() {
    // Figure 3.5's nominal wheelset: its two oscillatory modes are tracked over the
    // whole speed range, each a single branch with continuous shapes.
    let (code, out, err) = run(&[
        "locus",
        WHEELSET,
        "--params",
        WHEELSET_SET,
        "--speeds",
        "25..300mph",
        "--points",
        "56",
    ]);
    assert_eq!(code, 0, "{err}");
    let rows = csv(&out);
    let mut per_branch: BTreeMap<String, usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| r["kind"] == "oscillatory") {
        *per_branch.entry(r["branch"].clone()).or_default() += 1;
    }
    let full = per_branch.values().filter(|n| **n == 56).count();
    assert!(full >= 2, "{per_branch:?}");
}

#[test]
fn boundary_family_and_speed_sweep_and_mode_shape_write_their_files() {
    let dir = crate::scratch("figures-cli");
    let p = |f: &str| dir.join(f).to_str().expect("utf-8").to_string();
    let (code, out, err) = run(&[
        "boundary",
        "wheelset_2dof",
        "--params",
        WHEELSET_SET,
        "--vary",
        "k_psi=0..2e6",
        "--family",
        "lambda1=0.033,0.05,0.1",
        "--speeds",
        "1..400mph",
        "--points",
        "5",
        "--out",
        &p("b.svg"),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("wrote "), "{out}");
    let rows = csv(&std::fs::read_to_string(dir.join("b.csv")).expect("csv"));
    let curves: std::collections::BTreeSet<&str> =
        rows.iter().map(|r| r["curve"].as_str()).collect();
    assert_eq!(curves.len(), 3, "{curves:?}");
    assert!(
        std::fs::read(dir.join("b.svg"))
            .expect("svg")
            .starts_with(b"<svg")
    );

    let (code, _, err) = run(&[
        "speed-sweep",
        "half_car_11dof",
        "--params",
        "rbt,pbt",
        "--speeds",
        "10..100",
        "--points",
        "10",
        "--out",
        &p("s.png"),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("s.json")).expect("json"))
            .expect("json");
    assert_eq!(v["rows"].as_array().expect("rows").len(), 20);
    assert_eq!(
        &std::fs::read(dir.join("s.png")).expect("png")[1..4],
        b"PNG"
    );

    let (code, _, err) = run(&[
        "mode-shape",
        "half_car_11dof",
        "--params",
        "rbt",
        "--speed",
        "80",
        "--out",
        &p("m.svg"),
    ]);
    assert_eq!(code, 0, "{err}");
    let rows = csv(&std::fs::read_to_string(dir.join("m.csv")).expect("csv"));
    assert_eq!(rows.len(), 11);
    // At the critical speed: the crossing mode `critical` reports.
    let (code, out, err) = run(&[
        "mode-shape",
        "half_car_11dof",
        "--params",
        "rbt",
        "--critical",
        "1..150",
    ]);
    assert_eq!(code, 0, "{err}");
    let (_, crit, _) = run(&[
        "critical",
        "half_car_11dof",
        "--params",
        "rbt",
        "--speeds",
        "1..150",
        "--json",
    ]);
    let crit: serde_json::Value = serde_json::from_str(&crit).expect("json");
    let x_t = csv(&out)
        .into_iter()
        .find(|r| r["coordinate"] == "x_t")
        .expect("x_t");
    let want = crit["crossings"][0]["mode"]["mode"]
        .as_array()
        .expect("shape")
        .iter()
        .find(|e| e["coordinate"] == "x_t")
        .expect("x_t")["amplitude"]
        .as_f64()
        .expect("amplitude");
    assert!(same(x_t["amplitude"].parse::<f64>().expect("number"), want));
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("e").file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn bad_sweep_arguments_are_one_line_naming_the_value() {
    let cases: &[(&[&str], &str)] = &[
        (&["boundary", WHEELSET, "--vary", "k_ax*=10..1"], "10..1"),
        (&["boundary", WHEELSET, "--vary", "k_ax*=0..1:log"], "0..1"),
        (&["boundary", WHEELSET, "--vary", "k_ax*=1..x"], "x"),
        (&["boundary", WHEELSET, "--vary", "k_ax"], "k_ax"),
        (
            &["boundary", WHEELSET, "--vary", "k_ax=1..2:cubic"],
            "cubic",
        ),
        (&["boundary", WHEELSET, "--vary", "nope*=1..2"], "nope"),
        (
            &["boundary", WHEELSET, "--vary", "k_ax+k_ax*=0.5..1"],
            "named twice",
        ),
        (
            &[
                "boundary",
                WHEELSET,
                "--vary",
                "k_ax*=0.5..1",
                "--family",
                "k_ax*=2",
            ],
            "in both --vary",
        ),
        (
            &[
                "boundary",
                WHEELSET,
                "--vary",
                "k_ax*=1..2",
                "--family",
                "lambda1=0.1,,2",
            ],
            "lambda1=0.1,,2",
        ),
        (
            &[
                "boundary",
                WHEELSET,
                "--vary",
                "k_ax*=1..2",
                "--family",
                "zeta9=1",
            ],
            "zeta9",
        ),
        (
            &[
                "boundary",
                WHEELSET,
                "--vary",
                "k_ax*=1..2",
                "--speeds",
                "300..20mph",
            ],
            "300..20mph",
        ),
        (&["locus", WHEELSET, "--speeds", "fast..300"], "fast"),
        (&["locus", WHEELSET, "--points", "1"], "1"),
        (&["locus", WHEELSET, "--vary", "k_ax*=0.1..1"], "--speed"),
        (&["locus", WHEELSET, "--out", "x.pdf"], "x.pdf"),
        (
            &["speed-sweep", "half_car_11dof", "--params", "rbt,nope"],
            "nope",
        ),
        (
            &["mode-shape", WHEELSET, "--speed", "100", "--mode", "9"],
            "9",
        ),
        (&["mode-shape", WHEELSET], "--critical"),
        (
            &["mode-shape", WHEELSET, "--critical", "1..2mph"],
            "1..2mph",
        ),
    ];
    for (args, needle) in cases {
        let (code, out, err) = run(args);
        assert_eq!(code, 2, "{args:?} succeeded: {out}");
        assert!(out.is_empty(), "{args:?} printed {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: `{needle}` not in {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn files_are_written_atomically() {
    let dir = crate::scratch("figures-atomic");
    let f = dir.join("a.csv");
    std::fs::write(&f, "old").expect("write");
    files::write_atomic(&f, b"new content").expect("atomic");
    assert_eq!(std::fs::read_to_string(&f).expect("read"), "new content");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("e").file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["a.csv"]);
    // Into a missing directory: an error naming the path, nothing written.
    let bad = dir.join("missing").join("b.csv");
    let e = files::write_atomic(&bad, b"x").expect_err("no such dir");
    assert!(e.0.contains("b.csv"), "{e}");
    assert!(!dir.join("missing").exists());
    // A figure whose data cannot be written leaves the old picture untouched.
    let (code, _, err) = run(&[
        "locus",
        WHEELSET,
        "--points",
        "3",
        "--out",
        dir.join("missing").join("l.svg").to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("l.svg"), "{err}");
}

#[test]
fn a_figure_and_its_data_are_written_together_or_not_at_all() {
    let dir = crate::scratch("figures-pair");
    // The data file's name is taken by a directory: neither file is written.
    std::fs::create_dir_all(dir.join("e.csv")).expect("mkdir");
    let (code, _, err) = run(&[
        "speed-sweep",
        WHEELSET,
        "--points",
        "3",
        "--out",
        dir.join("e.svg").to_str().expect("utf-8"),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("e.csv") && err.contains("directory"), "{err}");
    assert!(!dir.join("e.svg").exists());
    // The same at the level of files::write_files_atomic: a directory in the way is
    // refused before anything is written ...
    let (a, b) = (dir.join("a.txt"), dir.join("e.csv"));
    let e = files::write_files_atomic(&[(&a, b"a"), (&b, b"b")]).expect_err("a directory");
    assert!(e.0.contains("e.csv"), "{e}");
    // ... and a second file that cannot be created, after the first is staged,
    // leaves neither file nor any temporary one.
    let c = dir.join("missing").join("c.csv");
    let e = files::write_files_atomic(&[(&a, b"a"), (&c, b"c")]).expect_err("no such dir");
    assert!(e.0.contains("c.csv"), "{e}");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("e").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["e.csv"], "no picture, no temporary file");
}

#[test]
fn a_directory_is_filled_in_one_step() {
    let root = crate::scratch("figures-dir");
    let dir = root.join("set");
    std::fs::create_dir_all(&dir).expect("mkdir");
    std::fs::write(dir.join("mine.txt"), "keep").expect("write");
    std::fs::write(dir.join("a.csv"), "old").expect("write");
    let listing = |d: &Path| {
        let mut v: Vec<String> = std::fs::read_dir(d)
            .expect("dir")
            .map(|e| e.expect("e").file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    // A failure midway: nothing of the new set lands, the old files stay, the
    // staging directory is gone, and the error names the user's directory.
    let e = files::write_dir_atomic(&dir, |d| {
        files::write_atomic(&d.join("a.csv"), b"new")?;
        files::write_atomic(&d.join("missing").join("b.csv"), b"x")
    })
    .expect_err("midway");
    let expected = format!("{}", dir.join("missing").join("b.csv").display());
    assert!(e.0.contains(&expected), "{e}");
    assert_eq!(
        std::fs::read_to_string(dir.join("a.csv")).expect("read"),
        "old"
    );
    assert_eq!(listing(&dir), ["a.csv", "mine.txt"]);
    // Success: the new files replace the old, others stay.
    files::write_dir_atomic(&dir, |d| files::write_atomic(&d.join("a.csv"), b"new")).expect("ok");
    assert_eq!(
        std::fs::read_to_string(dir.join("a.csv")).expect("read"),
        "new"
    );
    assert_eq!(listing(&dir), ["a.csv", "mine.txt"]);
    // A directory that does not exist yet is made, and removed again on a failure.
    let fresh = root.join("fresh");
    let e = files::write_dir_atomic(&fresh, |_| -> Result<(), railstab::Error> {
        Err(railstab::Error::new("no"))
    });
    assert!(e.is_err() && !fresh.exists());
    files::write_dir_atomic(&fresh, |d| files::write_atomic(&d.join("x.csv"), b"x")).expect("ok");
    assert_eq!(listing(&fresh), ["x.csv"]);
    // A path with a trailing slash, and one with no file name (`set/..`, as `.`
    // is); onto a file, refused.
    let slash = PathBuf::from(format!("{}/", fresh.display()));
    files::write_dir_atomic(&slash, |d| files::write_atomic(&d.join("y.csv"), b"y")).expect("ok");
    assert_eq!(listing(&fresh), ["x.csv", "y.csv"]);
    files::write_dir_atomic(&dir.join(".."), |d| {
        files::write_atomic(&d.join("z.csv"), b"z")
    })
    .expect("ok");
    assert_eq!(listing(&root), ["fresh", "set", "z.csv"]);
    let e = files::write_dir_atomic(&dir.join("mine.txt"), |_| Ok(())).expect_err("a file");
    assert!(e.0.contains("not a directory"), "{e}");
}

/// Whether `stability` finds the model unstable at 1 mph, and every crossing speed
/// (mph) it finds from there to `hi_mph`.
fn crossing_speeds(m: &model::Model, v: &params::Values, hi_mph: f64) -> (bool, Vec<f64>) {
    let st = analysis::stability(m, v, mph_to_fps(1.0), mph_to_fps(hi_mph)).expect("stability");
    let speeds = st
        .crossings
        .iter()
        .map(|c| railstab::speed::fps_to_mph(c.speed_fps))
        .collect();
    (st.unstable_at_lo > 0, speeds)
}

/// Each parameter study's CSV (Figures 4.4-4.9, 4.13, 5.4, 5.7, 5.9) holds, at both
/// ends of its axis, the crossings `stability` gives for each set (and family
/// value) with the figure's changes; Figure 5.4 varies bending and torsion together
/// (`k_flex+k_tor*=`), so its lower end is the `reproduce` case's 1 % car body.
#[test]
fn study_figures_hold_the_crossings_of_stability() {
    use railstab::report::figures::study_curve_name;
    let studies: Vec<&decl::Figure> = decl::decls()
        .figures
        .iter()
        .filter(|f| f.study.is_some())
        .collect();
    assert_eq!(studies.len(), 9, "Figures 4.4-4.9, 4.13, 5.4, 5.7, 5.9");
    for f in studies {
        let Command::Boundary {
            m: args,
            vary,
            family,
            speeds,
            ..
        } = figure_command(&f.id)
        else {
            panic!("{}: a parameter study is a boundary", f.id);
        };
        let file = format!("{}.csv", f.id);
        let rows = csv(&std::fs::read_to_string(figures().join(&file)).expect("csv"));
        let column = vary.label();
        let m = args.model().expect("model");
        let members: Vec<Option<(&str, f64)>> = match &family {
            None => vec![None],
            Some(fam) => fam
                .values
                .iter()
                .map(|v| Some((fam.name.as_str(), *v)))
                .collect(),
        };
        for (set, label) in &f.sets {
            for fam in &members {
                let curve = study_curve_name(label, set, *fam);
                for target in [vary.lo, vary.hi] {
                    let at: Vec<&BTreeMap<String, String>> = rows
                        .iter()
                        .filter(|r| r["curve"] == curve)
                        .filter(|r| {
                            let x: f64 = r[&column].parse().expect("axis value");
                            (x / target - 1.0).abs() < 1e-9
                        })
                        .collect();
                    assert!(!at.is_empty(), "{file}: no point of {curve} at {target}");
                    let x: f64 = at[0][&column].parse().expect("axis value");
                    let ours: Vec<f64> = at
                        .iter()
                        .filter(|r| !r["speed_mph"].is_empty())
                        .map(|r| r["speed_mph"].parse().expect("speed"))
                        .collect();
                    // The command's changes, then the family's, then the axis's.
                    let mut ov = args.overrides(m).expect("overrides");
                    if let (Some(fam), Some((_, v))) = (&family, fam) {
                        ov.extend(fam.overrides_at(*v));
                    }
                    ov.extend(vary.overrides_at(x));
                    let v = params::resolve(m, Some(set), &ov).expect("values");
                    let (unstable_at_lo, theirs) =
                        crossing_speeds(m, &v, fps_to_mph(speeds.hi).round());
                    assert_eq!(ours, theirs, "{file} {curve} at {x}");
                    // A point unstable from the lowest speed has no crossing: the
                    // CSV must say so rather than pass with nothing to compare.
                    let flagged = at.iter().all(|r| r["unstable_at_lower_end"] == "true");
                    assert_eq!(flagged, unstable_at_lo, "{file} {curve} at {x}");
                    assert!(
                        unstable_at_lo || !theirs.is_empty(),
                        "{file} {curve} at {x}: nothing to compare"
                    );
                }
            }
        }
    }
}

/// Figure 5.10's CSV holds, for each printed roll inertia at a height on its axis,
/// the crossings `stability` gives for that loading moved to that height.
#[test]
fn figure_5_10_holds_the_crossings_of_each_loading() {
    let f = decl::decls().figure("fig_5_10").expect("Figure 5.10");
    let Command::Boundary {
        m: args, speeds, ..
    } = figure_command("fig_5_10")
    else {
        panic!("Figure 5.10 is a boundary");
    };
    let rows = csv(&std::fs::read_to_string(figures().join("fig_5_10.csv")).expect("csv"));
    let m = args.model().expect("model");
    assert_eq!(f.sets.len(), 4, "the four loadings");
    for (set, label) in &f.sets {
        for h in ["3", "6.5"] {
            let ours: Vec<f64> = rows
                .iter()
                .filter(|r| r["curve"].contains(label.as_str()) && r["h_cg"] == h)
                .filter(|r| !r["speed_mph"].is_empty())
                .map(|r| r["speed_mph"].parse().expect("speed"))
                .collect();
            let v = params::resolve(
                m,
                Some(set),
                &[Override::Set("h_cg".into(), h.parse().expect("height"))],
            )
            .expect("values");
            let (_, theirs) = crossing_speeds(m, &v, fps_to_mph(speeds.hi).round());
            assert!(!theirs.is_empty(), "{set} at {h} ft");
            assert_eq!(ours, theirs, "{set} at {h} ft");
        }
    }
}
