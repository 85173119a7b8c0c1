//! Benchmarks of every stage (`cargo bench --bench stages`): derivation of the
//! built-in models (what build.rs does), numeric assembly, eigenvalues, one
//! critical speed per model by both methods, a 100 × 100 stability map of the
//! 11-DOF model, the 23-DOF model over 10,000 random parameter sets, and
//! simulated seconds per wall second of `railstab simulate` (23 and 11 DOF),
//! and one full branch of `railstab limit-cycles` (11 and 23 DOF nonlinear).
//! Ratios against the NumPy peer and thread scaling: `benches/side_by_side.rs`.

use std::hint::black_box;
use std::path::Path;

use railstab::model::params::{self, Values};
use railstab::model::{self, Model};
use railstab::numeric::analysis::{self, Method};
use railstab::numeric::eigen;
use railstab::speed::mph_to_fps;

fn main() {
    divan::main();
}

fn case(model: &str, set: &str) -> (&'static Model, Values) {
    let m = model::find(model).expect("built-in model");
    let v = params::resolve(m, Some(set), &[]).expect("built-in set");
    (m, v)
}

/// The first set of every base model (variants share their base's sets).
const MODELS: &[(&str, &str)] = &[
    ("wheelset_3dof", "table_3_1"),
    ("wheelset_2dof", "table_3_1"),
    ("ball_joint_5dof", "mft"),
    ("half_car_11dof", "mft"),
    ("two_axle_wagon", "wagon_example"),
    ("vehicle_9dof", "hopper_loaded_new"),
    ("vehicle_17dof", "hopper_loaded_new"),
    ("vehicle_19dof", "hopper_loaded_new"),
    ("vehicle_23dof", "hopper_loaded_new"),
];

/// Everything build.rs does: parse, resolve, derive and emit every model and
/// variant, and compare the three transcriptions.
#[divan::bench(sample_count = 10)]
fn derive_every_model() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let files = modelgen::generate_with(&root.join("models"), Some(&root.join("appendix")))
        .expect("models");
    black_box(files);
}

#[divan::bench]
fn assemble_23dof(bencher: divan::Bencher) {
    let (m, v) = case("vehicle_23dof", "hopper_loaded_new");
    let n = m.n();
    let (mut mm, mut c, mut k) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
    bencher.bench_local(|| {
        m.assemble(
            black_box(&v.values),
            black_box(95.0),
            &mut mm,
            &mut c,
            &mut k,
        );
        black_box((&mm, &c, &k));
    });
}

/// The 23-DOF model's matrices split by powers of V (what every speed is
/// assembled from): generated code against the interpreter of a model file
/// given at run time (issue 14: within 3×).
#[divan::bench(args = ["generated", "interpreted"])]
fn split_23dof(bencher: divan::Bencher, kernel: &str) {
    let (built, v) = case("vehicle_23dof", "hopper_loaded_new");
    let m: &Model = if kernel == "generated" {
        built
    } else {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/vehicle_23dof.model");
        model::file::load_one(&path, None, &model::file::Options::default(), &mut |_| {})
            .expect("loads")
    };
    bencher.bench_local(|| black_box(m.split(black_box(&v.values))));
}

/// A new vehicle tried from its file: read, resolve and derive
/// `vehicle_23dof.model` at run time, then its first critical speed over
/// 1..200 mph (issue 14: under 1 s).
#[divan::bench(sample_count = 10)]
fn model_file_to_critical_speed_23dof() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("models/vehicle_23dof.model");
    let m = model::file::load(&path, &model::file::Options::default()).expect("loads");
    let m = &m.models[0];
    let v = params::resolve(m, Some("hopper_loaded_new"), &[]).expect("set");
    let st = analysis::stability(m, &v, mph_to_fps(1.0), mph_to_fps(200.0)).expect("stability");
    black_box(st);
}

const EIGEN_MODELS: &[&str] = &["wheelset_3dof", "half_car_11dof", "vehicle_23dof"];

fn matrices_of(model: &str) -> analysis::Matrices {
    let set = MODELS.iter().find(|c| c.0 == model).expect("case").1;
    let (m, v) = case(model, set);
    analysis::matrices(m, &v, mph_to_fps(60.0))
}

#[divan::bench(args = EIGEN_MODELS)]
fn eigenvalues_only(bencher: divan::Bencher, model: &str) {
    let x = matrices_of(model);
    bencher
        .bench_local(|| black_box(eigen::eigenvalues(x.n, &x.m, &x.c, &x.k).expect("eigenvalues")));
}

#[divan::bench(args = EIGEN_MODELS)]
fn eigenvalues_and_vectors(bencher: divan::Bencher, model: &str) {
    let x = matrices_of(model);
    bencher.bench_local(|| black_box(eigen::eigen(x.n, &x.m, &x.c, &x.k).expect("eigen")));
}

/// Eigenvalues with their first-order error bounds (left and right eigenvectors):
/// what every scan point of a critical-speed search computes.
#[divan::bench(args = EIGEN_MODELS)]
fn eigenvalues_with_bounds(bencher: divan::Bencher, model: &str) {
    let x = matrices_of(model);
    bencher.bench_local(|| {
        black_box(eigen::eigenvalues_bounded(x.n, &x.m, &x.c, &x.k).expect("eigenvalues"))
    });
}

fn critical(model: &str, method: Method) -> Option<f64> {
    let set = MODELS.iter().find(|c| c.0 == model).expect("case").1;
    let (m, v) = case(model, set);
    analysis::stability_with(m, &v, mph_to_fps(1.0), mph_to_fps(200.0), method)
        .expect("stability")
        .critical_fps()
}

fn model_names() -> impl Iterator<Item = &'static str> {
    MODELS.iter().map(|c| c.0)
}

/// One critical speed over 1..200 mph, Hopf method (the default).
#[divan::bench(args = model_names(), sample_count = 20)]
fn critical_hopf(model: &str) -> Option<f64> {
    critical(model, Method::Hopf)
}

/// One critical speed over 1..200 mph, scan and bisection (the reference).
#[divan::bench(args = model_names(), sample_count = 10)]
fn critical_bisection(model: &str) -> Option<f64> {
    critical(model, Method::Bisection)
}

/// The 11-DOF model's critical speed over 100 × 100 values of the primary
/// lateral and longitudinal stiffnesses (Figure 4.4's axes), 1..200 mph, on
/// every core (rayon); each row a continuation path.
#[divan::bench(sample_count = 1, sample_size = 1)]
fn map_11dof_100x100() {
    black_box(map_11dof(100));
}

/// The map's grid: k_XP and k_ZP each over 2e4..2e7 lb/ft, log spaced.
pub fn map_11dof(n: usize) -> Vec<Vec<railstab::numeric::continuation::Critical>> {
    let (m, v) = case("half_car_11dof", "mft");
    let axis: Vec<f64> = (0..n)
        .map(|i| 2e4 * 1000f64.powf(i as f64 / (n - 1) as f64))
        .collect();
    let kx = m.parameter_index("k_xp").expect("k_xp");
    let kz = m.parameter_index("k_zp").expect("k_zp");
    railstab::numeric::continuation::critical_map(
        m,
        &v,
        (kx, &axis),
        (kz, &axis),
        mph_to_fps(1.0),
        mph_to_fps(200.0),
    )
    .expect("map")
}

/// The 23-DOF model over 10,000 random parameter sets (every parameter of the
/// loaded hopper scaled by a factor in 0.8..1.2): assemble the matrices and
/// solve for the eigenvalues at 60 mph, the kernel of a Monte Carlo study.
#[divan::bench(sample_count = 1, sample_size = 1)]
fn random_sets_23dof_10000() {
    let (m, v) = case("vehicle_23dof", "hopper_loaded_new");
    let n = m.n();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        // xorshift64*: a fixed, dependency-free sequence.
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut mm, mut c, mut k) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
    let mut values = v.values.clone();
    let mut least_damped = f64::NEG_INFINITY;
    for _ in 0..10_000 {
        for (x, x0) in values.iter_mut().zip(&v.values) {
            *x = x0 * (0.8 + 0.4 * uniform());
        }
        m.assemble(&values, mph_to_fps(60.0), &mut mm, &mut c, &mut k);
        let ev = eigen::eigenvalues(n, &mm, &c, &k).expect("eigenvalues");
        least_damped = least_damped.max(ev.iter().map(|s| s.0).fold(f64::NEG_INFINITY, f64::max));
    }
    black_box(least_damped);
}

/// The 23-DOF car (hopper_loaded_new): one critical speed over 1..200 mph, and the
/// same with the derivatives of the critical speed and frequency with respect to
/// every parameter (issue 19: target under 5 × the first).
#[divan::bench(args = ["critical", "sensitivities"], sample_count = 20)]
fn sensitivities_23dof(what: &str) -> f64 {
    let (m, v) = case("vehicle_23dof", "hopper_loaded_new");
    let (lo, hi) = (mph_to_fps(1.0), mph_to_fps(200.0));
    if what == "critical" {
        analysis::stability(m, &v, lo, hi)
            .expect("stability")
            .critical_fps()
            .expect("a critical speed")
    } else {
        let r = railstab::numeric::design::critical_rates(m, &v, lo, hi).expect("rates");
        r.rates.iter().filter_map(|x| x.rate).map(|x| x.speed).sum()
    }
}

/// Simulated seconds per wall second (`railstab simulate`): 10 s of free
/// motion from the leading wheelset displaced 0.01 ft, at the default output
/// step and tolerance, below each model's critical speed (23-DOF loaded
/// hopper 65.1 mph: at 50 mph; 11-DOF RBT 80.0 mph: at 60 mph). One
/// iteration is 10 simulated seconds.
/// The nonlinear variants (friction wedges, flange contact, saturating creep)
/// the same way, the half car also at 100 mph, where it hunts in a limit cycle.
#[divan::bench(
    args = [
        "vehicle_23dof",
        "half_car_11dof",
        "vehicle_23dof/nonlinear",
        "half_car_11dof/nonlinear",
        "half_car_11dof/nonlinear@100",
    ],
    sample_count = 3,
    sample_size = 1
)]
fn simulate_10s(model: &str) -> usize {
    let (model, at) = model.split_once('@').unwrap_or((model, ""));
    let (set, mut mph) = match model {
        "vehicle_23dof" | "vehicle_23dof/nonlinear" => ("hopper_loaded_new", 50.0),
        _ => ("rbt", 60.0),
    };
    if let Ok(v) = at.parse::<f64>() {
        mph = v;
    }
    let (m, v) = case(model, set);
    let initial = [
        railstab::simulate::Initial::parse(&format!("{}=0.01", m.coordinates[0].name))
            .expect("initial"),
    ];
    let options = railstab::simulate::Options {
        duration: 10.0,
        output_step: railstab::simulate::Options::OUTPUT_STEP,
        rtol: railstab::simulate::Options::RTOL,
        progress: false,
        geometry: None,
        regularisation: railstab::nonlinear::FRICTION_REGULARISATION,
    };
    let h = railstab::simulate::run(
        m,
        &v.values,
        railstab::simulate::Speed::Constant(mph_to_fps(mph)),
        &initial,
        &options,
    )
    .expect("simulates");
    black_box(h.steps.accepted)
}

/// One `railstab limit-cycles` run, the bifurcation diagram as README's "Limit
/// cycles" table computes it: the linear critical speed, the Hopf point of the
/// centre, the full branch of cycles by collocation (40 intervals of degree 4)
/// and pseudo-arclength with every point's Floquet multipliers, and the
/// describing-function estimate. The 11-DOF half car (mft, 20..200 mph, at
/// most 300 points) and the 23-DOF hopper car (hopper_empty_new, 20..200 mph,
/// at most 120 points), both with the wedges' regularisation 0.05; all of it
/// on one thread (nothing in it is parallel). One run each.
#[divan::bench(
    args = ["half_car_11dof/nonlinear", "vehicle_23dof/nonlinear"],
    sample_count = 1,
    sample_size = 1
)]
fn limit_cycles_branch(model: &str) -> usize {
    let (set, max_points) = match model {
        "vehicle_23dof/nonlinear" => ("hopper_empty_new", 120),
        _ => ("mft", 300),
    };
    let (m, v) = case(model, set);
    let settings = railstab::cycles::vehicle::Settings {
        max_points,
        regularisation: 0.05,
        ..Default::default()
    };
    let d = railstab::cycles::vehicle::limit_cycles(
        m,
        &v,
        mph_to_fps(20.0),
        mph_to_fps(200.0),
        &settings,
    )
    .expect("a branch");
    black_box(d.branch.points.len())
}
