//! railstab beside the NumPy peer (benches/peer.py), in one run, and the issue's
//! other targets: derivation time, 23-DOF assembly, the 100 × 100 map of the
//! 11-DOF model on one thread and on two. Prints Markdown tables for README.
//! `cargo bench --bench side_by_side` (the peer needs python3 with numpy; without
//! it the peer's column says so and the rest still runs).

use std::hint::black_box;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use railstab::model;
use railstab::model::params;
use railstab::numeric::analysis::{self, Method};
use railstab::speed::{fps_to_mph, mph_to_fps};

#[path = "stages.rs"]
#[allow(dead_code)]
mod stages;

/// The median of `f`'s wall time over at least `runs` runs and `min` in all.
fn median(runs: usize, min: Duration, mut f: impl FnMut()) -> f64 {
    let mut t = Vec::new();
    let start = Instant::now();
    while t.len() < runs || start.elapsed() < min {
        let t0 = Instant::now();
        f();
        t.push(t0.elapsed().as_secs_f64());
        if t.len() >= 1000 {
            break;
        }
    }
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores")
}

struct PeerResult {
    critical_mph: Option<f64>,
    seconds: f64,
}

fn peer(cases: &[(&str, &str)], lo: f64, hi: f64, strong: bool) -> Result<Vec<PeerResult>, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let args: Vec<String> = cases
        .iter()
        .map(|(m, s)| format!("{m}:{s}:{lo}:{hi}"))
        .collect();
    let out = Command::new("python3")
        .arg(root.join("benches/peer.py"))
        .args([
            "--railstab",
            env!("CARGO_BIN_EXE_railstab"),
            "--json",
            "--min-time",
            "2",
        ])
        .args(strong.then_some("--strong"))
        .args(&args)
        .output()
        .map_err(|e| format!("python3 not run: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(err.lines().last().unwrap_or("failed").to_string());
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("peer output: {e}"))?;
    Ok(v.as_array()
        .ok_or("peer output is not an array")?
        .iter()
        .map(|c| PeerResult {
            critical_mph: c["critical_mph"].as_f64(),
            seconds: c["seconds"].as_f64().unwrap_or(f64::NAN),
        })
        .collect())
}

fn main() {
    println!("railstab side by side: {}\n", machine());
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));

    // Derivation, as build.rs does it.
    let derive = median(5, Duration::from_secs(2), || {
        black_box(
            modelgen::generate_with(&root.join("models"), Some(&root.join("appendix")))
                .expect("models"),
        );
    });
    // 23-DOF assembly, averaged over a batch (one call is below the clock's grain).
    let m23 = model::find("vehicle_23dof").expect("model");
    let v23 = params::resolve(m23, Some("hopper_loaded_new"), &[]).expect("set");
    let n = m23.n();
    let (mut mm, mut c, mut k) = (vec![0.0; n * n], vec![0.0; n * n], vec![0.0; n * n]);
    let batch = 100_000;
    let assemble = median(5, Duration::from_secs(1), || {
        for _ in 0..batch {
            m23.assemble(
                black_box(&v23.values),
                black_box(95.0),
                &mut mm,
                &mut c,
                &mut k,
            );
            black_box(&mm);
        }
    }) / batch as f64;
    println!("| target | measured |\n|---|---|");
    println!(
        "| all built-in models derived (build.rs's work) | {:.0} ms |",
        derive * 1e3
    );
    println!(
        "| 23-DOF numeric assembly of M, C, K | {:.0} ns |",
        assemble * 1e9
    );

    // The 100 × 100 map on one thread and on two.
    let mut map_times = Vec::new();
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let t0 = Instant::now();
        let map = pool.install(|| stages::map_11dof(100));
        map_times.push(t0.elapsed().as_secs_f64());
        let full: usize = map.iter().flatten().filter(|c| c.full).count();
        if threads == 1 {
            println!(
                "| 100 × 100 map of the 11-DOF model, 1 thread | {:.2} s ({full} of 10000 points solved in full, the rest by continuation) |",
                map_times[0]
            );
        }
    }
    println!(
        "| the same map, 2 threads | {:.2} s (speed-up {:.2}×) |",
        map_times[1],
        map_times[0] / map_times[1]
    );

    // Critical speeds beside the peer.
    let (lo, hi) = (1.0, 200.0);
    let cases = [
        ("wheelset_3dof", "table_3_1"),
        ("half_car_11dof", "mft"),
        ("vehicle_23dof", "hopper_empty_new"),
        ("vehicle_23dof", "hopper_loaded_new"),
    ];
    let peer_plain = peer(&cases, lo, hi, false);
    let strong = peer(&cases, lo, hi, true);
    println!(
        "\nOne critical speed over {lo}..{hi} mph (median wall time; the peer's excludes exporting the matrices):\n"
    );
    println!(
        "| case | critical speed (railstab follow / hopf / peer / strong peer) | railstab follow | railstab hopf | railstab bisection | NumPy peer | strong peer (5 mph + brentq) | peer ÷ follow | strong peer ÷ follow | peer ÷ hopf | strong peer ÷ hopf |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for (i, (model, set)) in cases.iter().enumerate() {
        let m = model::find(model).expect("model");
        let v = params::resolve(m, Some(set), &[]).expect("set");
        let run = |method| {
            analysis::stability_with(m, &v, mph_to_fps(lo), mph_to_fps(hi), method)
                .expect("stability")
                .critical_fps()
                .map(fps_to_mph)
        };
        let crit = run(Method::Hopf);
        let crit_follow = run(Method::Follow);
        let hopf = median(5, Duration::from_secs(2), || {
            black_box(run(Method::Hopf));
        });
        let follow = median(5, Duration::from_secs(2), || {
            black_box(run(Method::Follow));
        });
        let bisect = median(3, Duration::from_secs(2), || {
            black_box(run(Method::Bisection));
        });
        let fmt = |x: Option<f64>| x.map_or("stable".to_string(), |x| format!("{x:.2}"));
        let ratio = |p: &Result<Vec<PeerResult>, String>, t: f64| match p {
            Ok(p) => format!("{:.1}×", p[i].seconds / t),
            Err(_) => "–".into(),
        };
        let about = |p: &Result<Vec<PeerResult>, String>| match p {
            Ok(p) => (
                fmt(p[i].critical_mph),
                format!("{:.1} ms", p[i].seconds * 1e3),
            ),
            Err(e) => (format!("({e})"), "–".into()),
        };
        let ((peer_crit, peer_t), (strong_crit, strong_t)) = (about(&peer_plain), about(&strong));
        println!(
            "| {model} {set} | {} / {} / {peer_crit} / {strong_crit} mph | {:.2} ms | {:.2} ms | {:.1} ms | {peer_t} | {strong_t} | {} | {} | {} | {} |",
            fmt(crit_follow),
            fmt(crit),
            follow * 1e3,
            hopf * 1e3,
            bisect * 1e3,
            ratio(&peer_plain, follow),
            ratio(&strong, follow),
            ratio(&peer_plain, hopf),
            ratio(&strong, hopf),
        );
    }
}
