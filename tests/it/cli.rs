//! The command line as a user runs it: JSON shapes, and bad input that exits
//! non-zero with one line naming the offending value and no other output.

use crate::run;

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).expect("one JSON document")
}

#[test]
fn critical_json_lists_every_crossing() {
    let v = json(&[
        "critical",
        "wheelset_3dof",
        "--params",
        "table_3_1",
        "--scale",
        "k_ax=0.088",
        "--speeds",
        "1..600mph",
        "--json",
    ]);
    assert_eq!(v["model"], "wheelset_3dof");
    assert_eq!(v["params"], "table_3_1");
    let cr = v["crossings"].as_array().expect("crossings");
    assert!(!cr.is_empty());
    for c in cr {
        let mph = c["speed_mph"].as_f64().expect("mph");
        let fps = c["speed_fps"].as_f64().expect("fps");
        assert!((mph * 5280.0 / 3600.0 - fps).abs() < 1e-9);
        assert!(c["direction"] == "unstable" || c["direction"] == "stable");
        assert!(c["frequency_hz"].as_f64().is_some());
    }
    assert_eq!(v["critical_speed_mph"], cr[0]["speed_mph"]);
}

#[test]
fn critical_reports_stable_up_to_v_max() {
    let v = json(&["critical", "wheelset_2dof", "--speeds", "10..100", "--json"]);
    assert!(
        v["critical_speed_mph"].is_null() && v["crossings"].as_array().expect("array").is_empty()
    );
    let (code, out, _) = run(&["critical", "wheelset_2dof", "--speeds", "10..100"]);
    assert_eq!(code, 0);
    assert!(out.contains("stable up to 100.00 mph"), "{out}");
}

#[test]
fn params_json_shape_and_overrides() {
    let v = json(&[
        "params",
        "wheelset_3dof",
        "--params",
        "table_3_1",
        "--set",
        "k_ax=1.5e5",
        "--json",
    ]);
    let ps = v["parameters"].as_array().expect("parameters");
    let k = ps.iter().find(|p| p["name"] == "k_ax").expect("k_ax");
    assert_eq!(k["value"], 1.5e5);
    assert_eq!(k["unit"], "lb*ft/rad");
    assert_eq!(k["source"], "command line");
    let f = ps.iter().find(|p| p["name"] == "f11").expect("f11");
    assert_eq!(f["source"], "Table 3.1, p. 51");
    for p in ps {
        for key in ["name", "value", "unit", "description", "source"] {
            assert!(!p[key].is_null(), "{key} in {p}");
        }
    }
}

#[test]
fn eig_and_matrices_json_shapes() {
    let v = json(&[
        "eig",
        "wheelset_3dof",
        "--params",
        "table_3_1",
        "--speed",
        "100mph",
        "--json",
    ]);
    assert!((v["speed_fps"].as_f64().expect("fps") - 146.666_666).abs() < 1e-3);
    let ev = v["eigenvalues"].as_array().expect("eigenvalues");
    assert!(
        ev.iter().any(|e| e["frequency_hz"].as_f64().is_some()
            && e["mode"].as_array().expect("mode").len() == 3)
    );
    let m = json(&[
        "matrices",
        "wheelset_3dof",
        "--params",
        "table_3_1",
        "--speed",
        "415fps",
        "--json",
    ]);
    assert_eq!(m["coordinates"], serde_json::json!(["x", "psi", "beta"]));
    assert_eq!(m["M"][2][2], 50.0, "m33 = I_W1/2 = 50 slug·ft²");
    assert_eq!(m["K"][2][2], 4.52e6, "k33 = 2 k_AX");
    let listing = run(&["matrices", "wheelset_3dof"]).1;
    assert!(
        listing.contains("c12 = 2 f12/V - V δ0 I_W1/(a r0)"),
        "{listing}"
    );
}

#[test]
fn bad_input_is_one_line_and_no_output() {
    let cases: &[(&[&str], &str)] = &[
        (&["critical", "no_such_model"], "no_such_model"),
        (
            &["critical", "wheelset_3dof", "--params", "table_9"],
            "table_9",
        ),
        (&["critical", "wheelset_3dof", "--set", "k_zz=3"], "k_zz"),
        (&["critical", "wheelset_3dof", "--set", "k_ax=abc"], "abc"),
        (&["critical", "wheelset_3dof", "--scale", "k_ax"], "k_ax"),
        (
            &["critical", "wheelset_3dof", "--speeds", "600..1mph"],
            "600..1mph",
        ),
        (&["critical", "wheelset_3dof", "--speeds", "5..5"], "5..5"),
        (
            &["critical", "wheelset_3dof", "--speeds", "1..600furlongs"],
            "furlongs",
        ),
        (&["eig", "wheelset_3dof", "--speed", "-3"], "-3"),
        (&["eig", "wheelset_3dof", "--speed", "0mph"], "0mph"),
        (
            &["matrices", "wheelset_3dof", "--params", "table_3_1"],
            "--speed",
        ),
        (&["critical", "wheelset_3dof", "--set", "k_ax=inf"], "inf"),
        (&["critical", "wheelset_3dof", "--speeds", "1..1e9"], "1e9"),
        (&["eig", "wheelset_3dof", "--speed", "1e-300"], "1e-300"),
        (&["eig"], "--speed"),
        (&["audit", "vehicle_19dof"], "vehicle_19dof"),
        (
            &["critical", "wheelset_3dof", "--method", "newton"],
            "newton",
        ),
        (&[], "a command is required"),
        // Three dots are not a range from 0.1 to .600.
        (
            &["critical", "wheelset_2dof", "--speeds", "0.1...600"],
            "0.1...600",
        ),
        (
            &["boundary", "wheelset_2dof", "--vary", "k_psi*=0.01...10"],
            "0.01...10",
        ),
        // HI's unit is named as the user wrote it.
        (
            &["critical", "wheelset_2dof", "--speeds", "1..100kph"],
            "`100kph`",
        ),
        // A value that overflows, a negative mass, a division by zero, a singular
        // mass matrix: each names the parameter.
        (
            &["params", "wheelset_2dof", "--scale", "m_w=1e307"],
            "`m_w` = inf",
        ),
        (
            &[
                "eig",
                "wheelset_2dof",
                "--speed",
                "100",
                "--scale",
                "m_w=-1",
            ],
            "`m_w` = -62.5 slug",
        ),
        (
            &["matrices", "wheelset_2dof", "--split", "--set", "r0=0"],
            "C[x, psi] (c1,2) = -inf = 2 f12/V - V δ0 I_W1/(a r0), with r0 = 0",
        ),
        (
            &["eig", "wheelset_2dof", "--speed", "100", "--set", "a=0"],
            "a = 0",
        ),
        (
            &["eig", "wheelset_2dof", "--speed", "100", "--scale", "m_w=0"],
            "m_w*=0 makes the mass of body `wheelset`, m_W, 0.0 slug",
        ),
        // A sweep says at which point it failed.
        (
            &[
                "boundary",
                "wheelset_2dof",
                "--vary",
                "m_w*=0..1",
                "--points",
                "3",
            ],
            "at m_w/m_w0 = 0",
        ),
        (
            &["locus", "wheelset_2dof", "--family", "m_w*=0,1"],
            "m_w/m_w0 = 0",
        ),
        (&["locus", "wheelset_2dof", "--family", "m_w*=1,1"], "twice"),
        // clap cannot keep --set and --scale in the order given.
        (
            &[
                "params",
                "wheelset_2dof",
                "--scale",
                "m_w=2",
                "--set",
                "m_w=10",
            ],
            "--set m_w=10 and --scale m_w=2",
        ),
        // Options that would be ignored are refused.
        (
            &[
                "locus",
                "wheelset_2dof",
                "--vary",
                "k_psi*=0.5..2",
                "--speed",
                "100",
                "--speeds",
                "x",
            ],
            "--speeds",
        ),
        (&["reproduce", "--json", "--figures", "x"], "--json"),
        (
            &[
                "mode-shape",
                "wheelset_2dof",
                "--speed",
                "100",
                "--critical",
                "1..600",
            ],
            "cannot be used with",
        ),
        // --out is checked before anything is computed.
        (
            &["speed-sweep", "wheelset_2dof", "--out", "no/such/dir/x.svg"],
            "does not exist",
        ),
        (&["speed-sweep", "wheelset_2dof", "--out", "..svg"], "..svg"),
    ];
    for (args, needle) in cases {
        let (code, out, err) = run(args);
        assert_ne!(code, 0, "{args:?} succeeded");
        assert!(out.is_empty(), "{args:?} printed {out}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.contains(needle),
            "{args:?}: {err} does not name {needle}"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn models_lists_every_model() {
    let v = json(&["models", "--json"]);
    let names: Vec<&str> = v["models"]
        .as_array()
        .expect("models")
        .iter()
        .map(|m| m["name"].as_str().expect("name"))
        .collect();
    for n in [
        "wheelset_2dof",
        "wheelset_3dof",
        "wheelset_3dof/consistent",
        "wheelset_3dof/c21_delta1",
        "half_car_11dof",
        "ball_joint_5dof",
        "vehicle_23dof",
        "vehicle_19dof",
        "vehicle_17dof",
        "vehicle_9dof",
        "two_axle_wagon",
    ] {
        assert!(names.contains(&n), "{n} in {names:?}");
    }
}

/// Every built-in model and parameter set runs `critical` (issue: each named model
/// and set runs from a clean clone), the new topology included.
#[test]
fn every_model_and_set_runs_critical() {
    let v = json(&["models", "--json"]);
    for m in v["models"].as_array().expect("models") {
        if m["variant"].is_object() {
            continue;
        }
        let name = m["name"].as_str().expect("name");
        for s in m["sets"].as_array().expect("sets") {
            let set = s["name"].as_str().expect("set");
            let c = json(&[
                "critical",
                name,
                "--params",
                set,
                "--speeds",
                "1..250mph",
                "--json",
            ]);
            assert_eq!(c["model"], name);
            assert!(c["crossings"].is_array());
        }
    }
}

#[test]
fn matrices_split_json() {
    let v = json(&[
        "matrices",
        "wheelset_3dof",
        "--params",
        "table_3_1",
        "--split",
        "--json",
    ]);
    assert_eq!(v["speed_unit"], "ft/s");
    // C = C₋₁/V + C₀ + C₁ V for the wheelset: creep terms over V, the gyroscopic ones times V.
    let c = v["C"].as_object().expect("C");
    assert_eq!(c.keys().cloned().collect::<Vec<_>>(), ["-1", "0", "1"]);
    assert_eq!(v["C"]["-1"][0][0], 2.0 * 2.49e6, "2 f11");
    assert_eq!(v["M"]["0"][2][2], 50.0);
    let (code, _, err) = run(&["matrices", "wheelset_3dof", "--split", "--speed", "10"]);
    assert_ne!(code, 0);
    assert!(err.contains("--split"));
}

#[test]
fn audit_json_shape() {
    let v = json(&["audit", "--json"]);
    let models = v["models"].as_array().expect("models");
    assert_eq!(models.len(), 3);
    for m in models {
        for key in [
            "model",
            "table",
            "row_scale",
            "coordinate_sign",
            "counts",
            "elements",
        ] {
            assert!(!m[key].is_null(), "{key} missing");
        }
        let elements = m["elements"].as_array().expect("elements");
        let counted: u64 = [
            "match",
            "mismatch",
            "derived_only",
            "appendix_only",
            "missing_in_source",
        ]
        .iter()
        .map(|k| m["counts"][k].as_u64().expect("count"))
        .sum();
        assert_eq!(counted as usize, elements.len());
        for e in elements {
            for key in ["matrix", "i", "j", "status", "derived", "note"] {
                assert!(!e[key].is_null(), "{key} missing in {e}");
            }
            if e["status"] != "match" {
                assert!(e["justification"].is_string(), "{e}");
            }
        }
    }
    assert_eq!(models[0]["counts"]["match"], 16);
    // One model in text: its non-matching elements, each with why.
    let (code, out, _) = run(&["audit", "half_car_11dof"]);
    assert_eq!(code, 0);
    assert!(
        out.contains("c22 [mismatch]")
            && out.contains("why: the report's truck has no interconnection bending damper")
    );
}

/// `check` on a clean file: exit 0, what it defines, the listing; on a file
/// with errors: every one of them as `file:line:column: error: …` on stderr, a
/// summary, a non-zero exit and nothing on stdout.
#[test]
fn check_reports_every_problem_with_its_place() {
    let ok = "tests/models/runtime/three_axle_truck.model";
    let (code, out, err) = run(&["check", ok]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.starts_with(&format!(
            "{ok}: ok, 0 warnings: model three_axle_truck (14 coordinates"
        )),
        "{out}"
    );
    assert!(
        out.contains("MATRIX ELEMENTS FOR three_axle_truck (14 DOF)"),
        "the listing follows: {out}"
    );
    assert!(
        !out.contains("@generated"),
        "a run-time listing is not a generated file"
    );

    let bad = "tests/models/fail/bad_names.model";
    let (code, out, err) = run(&["check", bad]);
    assert_ne!(code, 0);
    assert!(out.is_empty(), "{out}");
    let lines: Vec<&str> = err.lines().collect();
    let errors: Vec<&&str> = lines
        .iter()
        .filter(|l| l.starts_with(&format!("{bad}:")) && l.contains(": error: "))
        .collect();
    assert!(errors.len() >= 2, "every error, not just the first: {err}");
    for e in &errors {
        let place: Vec<&str> = e.splitn(4, ':').collect();
        assert!(
            place[1].parse::<u32>().is_ok() && place[2].parse::<u32>().is_ok(),
            "file:line:column: {e}"
        );
    }
    assert_eq!(
        lines.last().copied(),
        Some(format!("{bad}: {} errors, 0 warnings", errors.len()).as_str())
    );

    let warn = "tests/models/warn/warnings.model";
    let (code, out, _) = run(&["check", warn, "--quiet"]);
    assert_eq!(code, 0, "warnings alone do not fail");
    assert!(
        out.contains(": warning: ") && out.contains("ok, 4 warnings"),
        "{out}"
    );
}

/// A built-in model's file given with --model-file is derived at run time and
/// gives the generated model's critical speed to the last digit printed; a
/// variant is chosen by its name, short or full.
#[test]
fn model_file_gives_the_built_in_result() {
    let speed = |args: &[&str]| {
        json(args)["critical_speed_mph"]
            .as_f64()
            .expect("a crossing")
    };
    let built_in = speed(&["critical", "wheelset_3dof", "--json"]);
    let file = speed(&[
        "critical",
        "--model-file",
        "models/wheelset_3dof.model",
        "--json",
    ]);
    assert!(
        (built_in - file).abs() < 1e-9 * built_in,
        "{built_in} {file}"
    );
    let v = speed(&["critical", "wheelset_3dof/consistent", "--json"]);
    for name in ["consistent", "wheelset_3dof/consistent"] {
        let f = speed(&[
            "critical",
            "--model-file",
            "models/wheelset_3dof.model",
            name,
            "--json",
        ]);
        assert!((v - f).abs() < 1e-9 * v, "{name}: {v} {f}");
    }
    let (code, _, err) = run(&[
        "critical",
        "--model-file",
        "models/wheelset_3dof.model",
        "nope",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("no variant `nope` (variants: consistent, c21_delta1, nonlinear)"),
        "{err}"
    );
    let (code, _, err) = run(&[
        "eig",
        "--model-file",
        "tests/models/fail/bad_names.model",
        "--speed",
        "50",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.starts_with("tests/models/fail/bad_names.model:2:7: error: "),
        "{err}"
    );
}

/// Contact parameters computed from profiles feed an analysis: `--params-from`
/// applies the file's values, `params` says where each came from, and a value
/// on the command line wins over the file's.
#[test]
fn params_from_a_contact_file() {
    let dir = crate::scratch("params_from");
    let file = dir.join("s1002_60e1.json");
    let (code, out, err) = run(&[
        "contact",
        "s1002",
        "60e1",
        "--load",
        "32000",
        "--amplitude",
        "3",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(&file, &out).expect("write");
    let contact: serde_json::Value = serde_json::from_str(&out).expect("json");
    let f = file.to_str().expect("utf-8");
    let p = json(&[
        "params",
        "wheelset_3dof",
        "--params-from",
        f,
        "--set",
        "f11=1e6",
        "--json",
    ]);
    let row = |name: &str| {
        p["parameters"]
            .as_array()
            .expect("parameters")
            .iter()
            .find(|r| r["name"] == name)
            .cloned()
            .expect(name)
    };
    assert_eq!(row("f11")["value"], 1e6);
    assert_eq!(row("f11")["source"], "command line");
    assert_eq!(row("lambda1")["value"], contact["lambda1"]);
    let src = row("lambda1")["source"]
        .as_str()
        .expect("source")
        .to_string();
    assert!(src.contains("s1002") && src.contains(f), "{src}");
    let c = json(&["critical", "wheelset_3dof", "--params-from", f, "--json"]);
    assert!(c["critical_speed_mph"].as_f64().is_some());
}
