//! Sweeps: resume after a killed run and shard + merge give exactly the uninterrupted result.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

const SPEC: &str = r#"version = 1
preset = "seizinger_silicate"
[aggregate]
generator = "lattice"
monomers = 40
filling = 0.55
samples = 2
seed = 5
[collision]
velocities = [0.05, 0.2, 0.5]
orientations = 2
dt = 2e-10
time_cap = 3e-6
settle_time = 1e-6
record_every = 100
[fit]
windows = [[0.05, 0.5]]
"#;

fn dustmd(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dustmd"))
        .args(args)
        .output()
        .unwrap()
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn setup() -> (tempfile::TempDir, PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let spec = d.path().join("spec.toml");
    std::fs::write(&spec, SPEC).unwrap();
    (d, spec)
}

#[test]
fn shard_and_merge_equal_the_single_run() {
    let (d, spec) = setup();
    let s = spec.to_str().unwrap();
    let full = d.path().join("full");
    let o = dustmd(&["sweep", s, "--out", full.to_str().unwrap(), "--jobs", "2"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut shards = vec![];
    for i in 0..3 {
        let sh = d.path().join(format!("shard{i}"));
        let o = dustmd(&[
            "sweep",
            s,
            "--out",
            sh.to_str().unwrap(),
            "--shard",
            &format!("{i}/3"),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        shards.push(sh.to_str().unwrap().to_string());
    }
    let merged = d.path().join("merged");
    let mut args = vec!["sweep", "merge"];
    args.extend(shards.iter().map(|s| s.as_str()));
    args.extend(["--out", merged.to_str().unwrap()]);
    // merging an incomplete set is refused
    let o = dustmd(&[
        "sweep",
        "merge",
        &shards[0],
        "--out",
        d.path().join("bad").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("of the 12 runs"));
    let o = dustmd(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "runs.csv",
        "summary.csv",
        "fits.json",
        "e_v.svg",
        "outcomes.svg",
    ] {
        assert_eq!(read(&full.join(f)), read(&merged.join(f)), "{f} differs");
    }
    assert_eq!(read(&full.join("runs.csv")).lines().count(), 13);
}

#[test]
fn resume_after_a_killed_sweep_gives_the_same_csv() {
    let (d, spec) = setup();
    let s = spec.to_str().unwrap();
    let full = d.path().join("full");
    assert!(dustmd(&["sweep", s, "--out", full.to_str().unwrap()])
        .status
        .success());
    // start, kill after some rows are logged, tear the last line, resume
    let part = d.path().join("part");
    let mut child = Command::new(env!("CARGO_BIN_EXE_dustmd"))
        .args(["sweep", s, "--out", part.to_str().unwrap()])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let log = part.join("runs.log.csv");
    let t0 = Instant::now();
    loop {
        let rows = std::fs::read_to_string(&log)
            .map(|t| t.lines().count())
            .unwrap_or(0);
        if rows >= 4 || t0.elapsed() > Duration::from_secs(120) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let logged = read(&log).lines().count() - 1;
    assert!((3..12).contains(&logged), "killed after {logged} rows");
    // a torn row, as left by a kill in mid-write
    let mut t = read(&log);
    t.push_str("s9-o9-v9,9,9,9,0.1,bou");
    std::fs::write(&log, t).unwrap();
    // without --resume the directory is protected
    let o = dustmd(&["sweep", s, "--out", part.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let o = dustmd(&["sweep", s, "--out", part.to_str().unwrap(), "--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read(&full.join("runs.csv")), read(&part.join("runs.csv")));
    assert_eq!(
        read(&full.join("summary.csv")),
        read(&part.join("summary.csv"))
    );
    // nothing duplicated in the log either
    assert_eq!(read(&log).lines().count(), 13);
}

/// Issue 13 item 3: a sweep run whose energy budget drifts warns (stderr, energy_drift_*
/// columns) and `--strict` stops the sweep without logging it. Two 40-monomer lattice bodies at
/// 10 m/s with dt 2e-10 s (29 δ_c per step) drift by more than 1e-2 K0.
#[test]
fn sweep_rows_carry_the_energy_drift_and_strict_refuses_a_drifting_run() {
    let d = tempfile::tempdir().unwrap();
    let spec = d.path().join("spec.toml");
    std::fs::write(
        &spec,
        SPEC.replace("velocities = [0.05, 0.2, 0.5]", "velocities = [10.0]")
            .replace("samples = 2", "samples = 1")
            .replace("orientations = 2", "orientations = 1")
            .replace("windows = [[0.05, 0.5]]", "windows = [[5.0, 20.0]]"),
    )
    .unwrap();
    let s = spec.to_str().unwrap();
    let lax = d.path().join("lax");
    let o = dustmd(&["sweep", s, "--out", lax.to_str().unwrap(), "--jobs", "1"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("warning: energy budget of sweep run s0-o0-v0"),
        "{err}"
    );
    let csv = read(&lax.join("runs.csv"));
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let col = |k: &str| {
        row[header
            .iter()
            .position(|h| *h == k)
            .unwrap_or_else(|| panic!("{k}"))]
    };
    assert_eq!(col("energy_drift_unit"), "K0");
    assert_eq!(col("energy_drift_exceeded"), "true");
    assert!(col("energy_drift_max_abs").parse::<f64>().unwrap() > 1e-2);
    assert_eq!(col("energy_drift_threshold").parse::<f64>().unwrap(), 1e-2);
    let strict = d.path().join("strict");
    let o = dustmd(&["sweep", s, "--out", strict.to_str().unwrap(), "--strict"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("sweep run s0-o0-v0") && err.contains("--strict"),
        "{err}"
    );
    assert!(!strict.join("runs.csv").exists());
    assert!(
        !strict.join("runs.log.csv").exists(),
        "the refused run is not logged"
    );
}
