//! The generator pipeline end to end: freshness of generated/, determinism, and
//! editing a model file changes the matrices with no Rust edit.

use std::collections::BTreeMap;
use std::path::Path;

use modelgen::expr::Expr;

fn read_dir(dir: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if let Ok(text) = std::fs::read_to_string(e.path()) {
                out.insert(name, text);
            }
        }
    }
    out
}

/// generated/ is a byte-identical mirror of what build.rs wrote to OUT_DIR (what
/// was compiled). Outside CI a stale mirror is rewritten and the test fails so
/// the change is reviewed and committed; on CI it fails naming the command.
#[test]
fn generated_mirror_is_fresh() {
    let compiled = read_dir(&Path::new(env!("OUT_DIR")).join("modelgen"));
    assert!(
        compiled.contains_key("mod.rs"),
        "build.rs wrote no modelgen output"
    );
    let mirror_dir = crate::root().join("generated");
    let mirror = read_dir(&mirror_dir);
    if compiled == mirror {
        return;
    }
    let stale: Vec<String> = compiled
        .keys()
        .chain(mirror.keys())
        .filter(|k| compiled.get(*k) != mirror.get(*k))
        .cloned()
        .collect();
    if std::env::var_os("CI").is_some() {
        panic!(
            "generated/ is stale ({stale:?}): run `cargo test` outside CI (it rewrites generated/), review and commit"
        );
    }
    let files: Vec<(String, String)> = compiled.into_iter().collect();
    modelgen::write_dir(&mirror_dir, &files).expect("rewrite generated/");
    panic!(
        "generated/ was stale ({stale:?}) and has been rewritten: review the diff and commit it"
    );
}

/// The same inputs give the same bytes: a copy of models/ written in another
/// order, from another path, derived here gives exactly what build.rs derived
/// (another process, with its own hash seeds, at the build scripts' opt-level)
/// and compiled; no absolute path and no CR in any file. (One derivation: the
/// build script's is the other.)
#[test]
fn generation_is_deterministic() {
    let app = crate::root().join("appendix");
    let compiled = read_dir(&Path::new(env!("OUT_DIR")).join("modelgen"));
    let d = crate::scratch("determinism");
    crate::copy_models(&d);
    let c = modelgen::generate_with(&d, Some(&app)).expect("copied models generate");
    let derived: BTreeMap<String, String> = c.iter().cloned().collect();
    assert_eq!(derived.len(), c.len(), "a file name generated twice");
    assert!(
        derived == compiled,
        "a derivation differs from build.rs's: {:?}",
        derived
            .keys()
            .chain(compiled.keys())
            .filter(|k| derived.get(*k) != compiled.get(*k))
            .collect::<Vec<_>>()
    );
    for (name, text) in &c {
        assert!(
            !text.contains(d.to_string_lossy().as_ref())
                && !text.contains(crate::root().to_string_lossy().as_ref()),
            "{name} holds an absolute path"
        );
        assert!(!text.contains('\r'), "{name} has CR line endings");
    }
}

fn derive(dir: &Path, file: &str) -> modelgen::Derived {
    let (_, mut d) = modelgen::derive_file(dir, file)
        .unwrap_or_else(|e| panic!("{}", modelgen::diag::render(&e)));
    d.remove(0)
}

fn text(e: Option<&Expr>) -> String {
    e.map(|e| e.to_string()).unwrap_or_else(|| "0".into())
}

fn sym(n: &str) -> Expr {
    Expr::symbol(n)
}

fn get(m: &modelgen::assembly::Sparse, i: usize, j: usize) -> Expr {
    m.get(&(i, j)).cloned().unwrap_or_default()
}

/// Adding a damper and moving an attachment point are edits of data: the
/// matrices change accordingly, with no Rust changed.
#[test]
fn editing_the_model_file_changes_the_matrices() {
    let base = derive(&crate::root().join("models"), "wheelset_3dof.model");
    let d = crate::scratch("edit");
    crate::copy_models(&d);

    // 1. A lateral damper D_XP between wheelset and track at the centre.
    let path = d.join("wheelset_3dof.model");
    let mut src = std::fs::read_to_string(&path).expect("read model");
    src.push_str("\nelement added_damper {\n  direction lateral\n  between wheelset and track\n  damper d_xp\n}\n");
    std::fs::write(&path, &src).expect("write model");
    let damped = derive(&d, "wheelset_3dof.model");
    assert_eq!(get(&damped.c, 0, 0), get(&base.c, 0, 0).add(&sym("d_xp")));
    assert_eq!(text(damped.c.get(&(0, 0))), "2 f11/V + 3 d_xp");
    assert_eq!(damped.k, base.k);
    assert_eq!(damped.m, base.m);

    // 2. The lateral suspension moved r0 ahead of the axle: its springs now resist yaw.
    let block = d.join("blocks/track_suspension.inc");
    let b = std::fs::read_to_string(&block).expect("read block");
    // The block declares the parameters it uses: r0 joins them.
    let moved = b
        .replacen(
            "    between wheelset and track\n    spring k_xp",
            "    between wheelset at (0, 0, r0) and track at (0, 0, r0)\n    spring k_xp",
            1,
        )
        .replacen(
            "parameters k_xp, d_xp, k_psi, d_psi",
            "parameters k_xp, d_xp, k_psi, d_psi, r0",
            1,
        );
    assert_ne!(
        moved, b,
        "the block's lateral suspension statement was found"
    );
    std::fs::write(&block, moved).expect("write block");
    let shifted = derive(&d, "wheelset_3dof.model");
    let two_k_r0 = Expr::int(2).mul(&sym("k_xp")).mul(&sym("r0"));
    assert_eq!(get(&shifted.k, 0, 1), get(&base.k, 0, 1).add(&two_k_r0));
    assert_eq!(get(&shifted.k, 1, 0), get(&base.k, 1, 0).add(&two_k_r0));
    assert_eq!(
        get(&shifted.k, 1, 1),
        get(&base.k, 1, 1).add(&two_k_r0.mul(&sym("r0")))
    );
    assert_eq!(get(&shifted.k, 0, 0), get(&base.k, 0, 0));
}

/// The descriptions the build writes as JSON read back as what was written,
/// floats included (shortest round-trip representation, read exactly).
#[test]
fn descriptions_read_back_exactly() {
    let dir = crate::root().join("models");
    let mut set_files = Vec::new();
    for f in modelgen::model_files(&dir).expect("models") {
        let (model, derived) = modelgen::derive_file(&dir, &f)
            .unwrap_or_else(|e| panic!("{}", modelgen::diag::render(&e)));
        let desc = modelgen::catalog::describe(&model, &derived);
        let back: modelgen::catalog::ModelFile =
            serde_json::from_str(&modelgen::catalog::to_json(&desc)).expect("reads back");
        assert_eq!(back, desc, "{f}");
        set_files.push((f, modelgen::catalog::set_files(&model)));
    }
    let sets = modelgen::catalog::merge_set_files(&set_files).expect("sets agree");
    let back: Vec<modelgen::catalog::SetFile> =
        serde_json::from_str(&modelgen::catalog::to_json(&sets)).expect("reads back");
    assert_eq!(back, sets);
}

/// The typed per-model API (named parameters, statically sized matrices) gives
/// exactly the matrices of the dynamic one, for every variant of a model file.
#[test]
fn typed_api_gives_the_dynamic_matrices() {
    use railstab::model::builtin::generated::half_car_11dof as hc;
    let speed = 117.26;
    for (name, typed) in [
        ("half_car_11dof", hc::assemble as fn(&hc::Params, f64) -> _),
        ("half_car_11dof/consistent", hc::consistent::assemble),
    ] {
        let m = railstab::model::find(name).expect("model");
        let v = railstab::model::params::resolve(m, Some("rbt"), &[]).expect("set");
        let p = hc::Params::from_slice(&v.values);
        assert_eq!(
            p.k_psi_cp,
            v.values[m.parameter_index("k_psi_cp").expect("k_psi_cp")]
        );
        let t = typed(&p, speed);
        let d = m.matrices(&v.values, speed);
        let n = hc::N;
        for (tm, dm) in [(&t.m, &d.m), (&t.c, &d.c), (&t.k, &d.k)] {
            for i in 0..n {
                for j in 0..n {
                    assert_eq!(tm[(i, j)], dm[i * n + j], "{name} ({i}, {j})");
                }
            }
        }
        assert!(t.k.iter().any(|x| *x != 0.0));
    }
}

/// The built-in models are clean: no warning (an unused input, an element that
/// adds nothing, a body that does nothing) in any of them.
#[test]
fn built_in_models_have_no_warnings() {
    let dir = crate::root().join("models");
    for f in modelgen::model_files(&dir).expect("models") {
        let (model, derived) = modelgen::derive_file(&dir, &f)
            .unwrap_or_else(|e| panic!("{}", modelgen::diag::render(&e)));
        let w = modelgen::warnings(&model, &derived);
        assert!(w.is_empty(), "{f}:\n{}", modelgen::diag::render(&w));
    }
}

/// The gravitational stiffness of a weight on a chain of bodies that each turn
/// about their own origin (a car body rocking on its bolster) against the
/// closed form: a body A rolling by φ1 about its origin, a body B on A at height
/// L rolling by φ2 relative to A about its own origin, and a weight W at height c
/// above B's origin. The point's height is L cos φ1 + c cos(φ1 + φ2), so
/// U = W y = const − ½ W (L + c) φ1² − ½ W c φ2² − W c φ1 φ2: K11 = −W (L + c),
/// K22 = −W c, K12 = K21 = −W c (exactly, in the symbols).
#[test]
fn gravity_on_a_chain_of_rotations_is_the_closed_form() {
    let d = crate::scratch("gravity-chain");
    std::fs::write(
        d.join("chain.model"),
        r#"model chain "two bodies rolling on each other under a weight"
parameter m "m" slug "mass"
parameter i "I" slug*ft^2 "roll inertia"
parameter w "W" lb "weight"
parameter l "L" ft "height of B's origin above A's"
parameter c "c" ft "height of the weight above B's origin"
coordinate phi1 rad "A's roll"
coordinate phi2 rad "B's roll relative to A"
body a {
  inertia roll i
  motion roll = phi1
}
body b on a at (0, l, 0) {
  inertia roll i
  motion roll = phi2
}
body top on b at (0, c, 0) {
  mass m
  weight w
}
"#,
    )
    .expect("write");
    let (_, derived) = modelgen::derive_file(&d, "chain.model")
        .unwrap_or_else(|e| panic!("{}", modelgen::diag::render(&e)));
    let k = &derived[0].k;
    let (w, l, c) = (sym("w"), sym("l"), sym("c"));
    assert_eq!(get(k, 0, 0), w.mul(&l.add(&c)).neg());
    assert_eq!(get(k, 1, 1), w.mul(&c).neg());
    assert_eq!(get(k, 0, 1), w.mul(&c).neg());
    assert_eq!(get(k, 1, 0), w.mul(&c).neg());
}
