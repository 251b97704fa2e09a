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
    // the merged sweep keeps every shard's timing line (header once), and `sweep status` reads
    // a merged sweep (no log) from its runs.csv
    let timing = read(&merged.join("timing.csv"));
    assert_eq!(timing.lines().count(), 13, "{timing}");
    assert_eq!(timing.matches("key,wall_s").count(), 1);
    let o = dustmd(&["sweep", "status", merged.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).starts_with("runs 12 of 12 finished"));
    // e_v is the primary observable: first restitution column, fitted, plotted first
    let runs = read(&full.join("runs.csv"));
    let head: Vec<&str> = runs.lines().next().unwrap().split(',').collect();
    let at = |c: &str| {
        head.iter()
            .position(|h| *h == c)
            .unwrap_or_else(|| panic!("{c}"))
    };
    assert!(at("e_v") < at("e"));
    for c in [
        "inter_body_made",
        "inter_body_broken",
        "inter_body_peak",
        "contact_duration",
    ] {
        at(c);
    }
    let summary = read(&full.join("summary.csv"));
    let head = summary.lines().next().unwrap();
    assert!(
        head.contains("misses") && head.find("e_v_mean") < head.find("e_mean"),
        "{head}"
    );
    let fits: serde_json::Value = serde_json::from_str(&read(&full.join("fits.json"))).unwrap();
    assert_eq!(fits["observable"], "e_v");
    assert_eq!(fits["schema_version"], 1);
    assert!(read(&full.join("e_v.svg")).contains("e_v (translational)"));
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

/// One sample, one orientation, three speeds of 12-monomer aggregates: a few tenths of a second.
const TINY: &str = r#"version = 1
preset = "seizinger_silicate"
[aggregate]
generator = "lattice"
monomers = 12
filling = 0.55
samples = 1
seed = 5
[collision]
velocities = [0.05, 0.2, 0.5]
orientations = 1
dt = 2e-10
time_cap = 3e-6
settle_time = 1e-6
record_every = 100
"#;

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Every file under `dir` (relative path → contents), to show that a failed command left it as
/// it was.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                ));
            }
        }
    }
    out.sort();
    out
}

/// The tiny spec written to `d/tiny.toml` and its full sweep in `d/full` (one job: canonical
/// log order).
fn tiny_full(d: &Path) -> (String, PathBuf) {
    let spec = d.join("tiny.toml");
    std::fs::write(&spec, TINY).unwrap();
    let full = d.join("full");
    let o = dustmd(&[
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        full.to_str().unwrap(),
        "--jobs",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    (spec.to_str().unwrap().to_string(), full)
}

#[test]
fn resume_recovers_an_empty_a_header_cut_and_a_row_cut_log() {
    let d = tempfile::tempdir().unwrap();
    let (spec, full) = tiny_full(d.path());
    let log = read(&full.join("runs.log.csv"));
    assert_eq!(log.lines().count(), 4);
    let cases = [
        ("empty", String::new()),
        ("header cut", log[..15].to_string()),
        ("last row cut", log[..log.len() - 20].to_string()),
        // what earlier builds left after resuming an empty log: rows without a header
        (
            "rows without header",
            log.split_once('\n').unwrap().1.to_string(),
        ),
    ];
    for (k, (what, text)) in cases.iter().enumerate() {
        let part = d.path().join(format!("part{k}"));
        std::fs::create_dir(&part).unwrap();
        std::fs::write(part.join("spec.toml"), TINY).unwrap();
        std::fs::write(part.join("runs.log.csv"), text).unwrap();
        let args = [
            "sweep",
            &spec,
            "--out",
            part.to_str().unwrap(),
            "--jobs",
            "1",
        ];
        let mut resume = args.to_vec();
        resume.push("--resume");
        let o = dustmd(&resume);
        assert!(o.status.success(), "{what}: {}", stderr(&o));
        // header, each run once, nothing invented: the log of the uninterrupted sweep
        assert_eq!(read(&part.join("runs.log.csv")), log, "{what}: log");
        assert_eq!(
            read(&part.join("runs.csv")),
            read(&full.join("runs.csv")),
            "{what}: runs.csv"
        );
        // and the recovered directory resumes again (no "missing field `key`")
        let o = dustmd(&resume);
        assert!(o.status.success(), "{what}, second resume: {}", stderr(&o));
        assert_eq!(
            read(&part.join("runs.log.csv")),
            log,
            "{what}: log after 2nd"
        );
    }
}

#[test]
fn resume_without_the_spec_copy_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let (_, full) = tiny_full(d.path());
    std::fs::remove_file(full.join("spec.toml")).unwrap();
    let before = snapshot(&full);
    let other = d.path().join("other.toml");
    std::fs::write(&other, TINY.replace("0.2, 0.5]", "0.3, 0.7]")).unwrap();
    let o = dustmd(&[
        "sweep",
        other.to_str().unwrap(),
        "--out",
        full.to_str().unwrap(),
        "--resume",
    ]);
    assert!(!o.status.success(), "a different spec was accepted");
    let e = stderr(&o);
    assert!(
        e.contains("spec.toml does not") && e.contains("copy the spec file"),
        "{e}"
    );
    assert_eq!(snapshot(&full), before, "the refused resume wrote to --out");
}

#[test]
fn resume_refuses_logged_runs_outside_the_spec_or_shard() {
    let d = tempfile::tempdir().unwrap();
    let (spec, full) = tiny_full(d.path());
    let log = read(&full.join("runs.log.csv"));
    let row = log.lines().nth(1).unwrap();
    let foreign = row.replacen("s0-o0-v0,0", "s5-o0-v0,5", 1);
    for (what, extra, needle) in [
        (
            "foreign key",
            foreign.as_str(),
            "line 5: run `s5-o0-v0` is not in the spec",
        ),
        ("duplicate", row, "line 5: run `s0-o0-v0` is logged twice"),
    ] {
        let part = d.path().join(what.replace(' ', "_"));
        std::fs::create_dir(&part).unwrap();
        std::fs::write(part.join("spec.toml"), TINY).unwrap();
        std::fs::write(part.join("runs.log.csv"), format!("{log}{extra}\n")).unwrap();
        let before = snapshot(&part);
        let o = dustmd(&["sweep", &spec, "--out", part.to_str().unwrap(), "--resume"]);
        assert!(!o.status.success(), "{what} accepted");
        assert!(stderr(&o).contains(needle), "{what}: {}", stderr(&o));
        assert_eq!(snapshot(&part), before, "{what}: --out changed");
    }
    // a shard's log resumed as another shard
    let sh = d.path().join("shard");
    let o = dustmd(&[
        "sweep",
        &spec,
        "--out",
        sh.to_str().unwrap(),
        "--shard",
        "0/2",
        "--jobs",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = dustmd(&[
        "sweep",
        &spec,
        "--out",
        sh.to_str().unwrap(),
        "--shard",
        "1/2",
        "--resume",
    ]);
    assert!(!o.status.success(), "shard 0/2 resumed as 1/2");
    assert!(
        stderr(&o).contains("line 2: run `s0-o0-v0` belongs to shard 0/2"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn merge_checks_the_keys_and_leaves_nothing_when_it_fails() {
    let d = tempfile::tempdir().unwrap();
    let (spec, full) = tiny_full(d.path());
    let shard = |i: usize| {
        let sh = d.path().join(format!("shard{i}"));
        let o = dustmd(&[
            "sweep",
            &spec,
            "--out",
            sh.to_str().unwrap(),
            "--shard",
            &format!("{i}/2"),
            "--jobs",
            "1",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        sh.to_str().unwrap().to_string()
    };
    let (s0, s1) = (shard(0), shard(1));
    // shard 1 (run s0-o0-v1) with its row renamed to a run the spec does not have: the count of
    // keys is still 3
    let s1x = d.path().join("shard1x");
    std::fs::create_dir(&s1x).unwrap();
    std::fs::write(s1x.join("spec.toml"), TINY).unwrap();
    let log1 = read(&Path::new(&s1).join("runs.log.csv"));
    std::fs::write(
        s1x.join("runs.log.csv"),
        log1.replacen("s0-o0-v1,0,0,1", "s0-o0-v7,0,0,7", 1),
    )
    .unwrap();
    let s1x = s1x.to_str().unwrap().to_string();
    let kept = d.path().join("kept");
    std::fs::create_dir(&kept).unwrap();
    std::fs::write(kept.join("notes.txt"), "mine").unwrap();
    let cases: [(&str, Vec<&str>, &str); 3] = [
        (
            "duplicate",
            vec![&s0, &s0, &s1],
            "line 2: run `s0-o0-v0` is also logged on line 2 of",
        ),
        (
            "incomplete",
            vec![&s0],
            "the shards hold 2 of the 3 runs; missing: s0-o0-v1",
        ),
        (
            "foreign key",
            vec![&s0, &s1x],
            "line 2: run `s0-o0-v7` is not in the spec",
        ),
    ];
    for (what, dirs, needle) in &cases {
        for out in [d.path().join("merged"), kept.clone()] {
            let before = out.exists().then(|| snapshot(&out));
            let mut args = vec!["sweep", "merge"];
            args.extend(dirs.iter().copied());
            args.extend(["--out", out.to_str().unwrap()]);
            let o = dustmd(&args);
            assert!(!o.status.success(), "{what} merged");
            assert!(stderr(&o).contains(needle), "{what}: {}", stderr(&o));
            match before {
                None => assert!(!out.exists(), "{what}: {} created", out.display()),
                Some(b) => assert_eq!(snapshot(&out), b, "{what}: {} changed", out.display()),
            }
        }
    }
    let merged = d.path().join("merged");
    let o = dustmd(&[
        "sweep",
        "merge",
        &s0,
        &s1,
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(&merged.join("runs.csv")), read(&full.join("runs.csv")));
}

#[test]
fn a_bad_spec_or_jobs_0_is_refused_before_out_is_created() {
    let d = tempfile::tempdir().unwrap();
    let bad = d.path().join("bad.toml");
    // parses, but no run can start: dt far above the stability limit
    std::fs::write(&bad, TINY.replace("dt = 2e-10", "dt = 1e-6")).unwrap();
    let out = d.path().join("fresh");
    let o = dustmd(&[
        "sweep",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success(), "an unstable dt was accepted");
    let e = stderr(&o);
    assert!(e.contains("bad.toml") && e.contains("choose dt <="), "{e}");
    assert!(!out.exists(), "a refused spec created --out");
    let good = d.path().join("tiny.toml");
    std::fs::write(&good, TINY).unwrap();
    let o = dustmd(&[
        "sweep",
        good.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        "0",
    ]);
    assert!(!o.status.success(), "--jobs 0 was accepted");
    assert!(
        stderr(&o).contains("`--jobs`") && stderr(&o).contains(">= 1"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists(), "--jobs 0 created --out");
}

#[test]
fn estimate_prints_the_cost_and_writes_nothing() {
    let (d, spec) = setup();
    let out = d.path().join("never");
    let o = dustmd(&[
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--estimate",
        "--probe-steps",
        "50",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.exists(), "--estimate wrote {}", out.display());
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["runs"], 12);
    assert_eq!(v["monomers"], 80);
    let (lo, hi) = (
        v["monomer_steps_min"].as_f64().unwrap(),
        v["monomer_steps_max"].as_f64().unwrap(),
    );
    assert!(lo > 0.0 && hi > lo, "{lo} {hi}");
    assert!(v["monomer_steps_per_s"].as_f64().unwrap() > 0.0);
    let o = dustmd(&[
        "sweep",
        spec.to_str().unwrap(),
        "--estimate",
        "--probe-steps",
        "0",
    ]);
    assert_eq!(o.status.code(), Some(2));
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

#[test]
fn compare_reads_finished_sweeps_and_reports_e_v_per_speed() {
    let d = tempfile::tempdir().unwrap();
    let (_, full) = tiny_full(d.path());
    let out = d.path().join("cmp");
    let f = full.to_str().unwrap();
    let o = dustmd(&["sweep", "compare", f, f, "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = read(&out.join("compare.csv"));
    let summary = read(&full.join("summary.csv"));
    let head: Vec<&str> = summary.lines().next().unwrap().split(',').collect();
    let col = |name: &str| head.iter().position(|h| *h == name).unwrap();
    let mut rd = csv::Reader::from_reader(csv.as_bytes());
    let h = rd.headers().unwrap().clone();
    let at = |name: &str| h.iter().position(|x| x == name).unwrap();
    let rows: Vec<csv::StringRecord> = rd.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len(), 6, "two sweeps x three speeds");
    for (k, line) in summary.lines().skip(1).enumerate() {
        let s: Vec<&str> = line.split(',').collect();
        // the first sweep's e_v is its summary's; the second, the same sweep, differs by 0
        assert_eq!(rows[k][at("e_v")], *s[col("e_v_mean")], "speed {k}");
        assert_eq!(rows[k][at("monomers")].parse::<f64>().unwrap(), 12.0);
        let d2: f64 = rows[k + 3][at("delta_e_v")].parse().unwrap();
        assert!(d2 == 0.0 || d2.is_nan(), "{d2}");
        // paired with itself: every bounce is its own twin, no outcome changes, Δ exactly 0
        let bounces = &rows[k + 3][at("bounces")];
        assert_eq!(&rows[k + 3][at("paired_runs")], bounces, "speed {k}");
        assert_eq!(&rows[k + 3][at("outcome_changed")], "0");
        if bounces != "0" {
            assert_eq!(
                rows[k + 3][at("paired_delta_e_v")].parse::<f64>().unwrap(),
                0.0
            );
        }
        // one share column per channel
        assert!(at("share_stiffness_change") > at("share_twisting"));
    }
    assert!(read(&out.join("e_v_vs_size.svg")).contains("monomers per body"));
    let o = dustmd(&[
        "sweep",
        "compare",
        d.path().join("nothing").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nothing"), "{}", stderr(&o));
}

#[test]
fn every_shipped_sweep_spec_parses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_inputs");
    let mut stack = vec![root.join("sweeps"), root.join("regression")];
    let mut n = 0;
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                dustmd::experiment::sweep::SweepSpec::from_file(&p)
                    .unwrap_or_else(|e| panic!("{}: {e}", p.display()));
                n += 1;
            }
        }
    }
    assert!(n >= 15, "{n} specs");
}

#[test]
fn status_reads_a_sweep_so_far_and_a_resume_completes_it() {
    let d = tempfile::tempdir().unwrap();
    let (spec, full) = tiny_full(d.path());
    // every finished run has a timing line: key, wall time, steps, monomers
    let timing = read(&full.join("timing.csv"));
    let lines: Vec<&str> = timing.lines().collect();
    assert_eq!(lines[0], "key,wall_s,steps,monomers");
    assert_eq!(lines.len(), 4, "{timing}");
    // an interrupted copy: the header and the first finished run only
    let part = d.path().join("part");
    std::fs::create_dir(&part).unwrap();
    std::fs::copy(full.join("spec.toml"), part.join("spec.toml")).unwrap();
    let log = read(&full.join("runs.log.csv"));
    let first: Vec<&str> = log.lines().take(2).collect();
    std::fs::write(part.join("runs.log.csv"), first.join("\n") + "\n").unwrap();
    std::fs::write(part.join("timing.csv"), lines[..2].join("\n") + "\n").unwrap();
    let p = part.to_str().unwrap();
    let o = dustmd(&["sweep", "status", p]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.starts_with("runs 1 of 3 finished"), "{text}");
    assert!(text.contains("throughput: "), "{text}");
    assert!(text.contains("1 timed runs"), "{text}");
    assert_eq!(read(&part.join("runs.csv")).lines().count(), 2);
    assert!(part.join("e_v.svg").exists() && part.join("fits.json").exists());
    // the status files do not disturb a resume, which completes the same sweep
    let o = dustmd(&["sweep", &spec, "--out", p, "--jobs", "1", "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(read(&part.join("runs.csv")), read(&full.join("runs.csv")));
    let o = dustmd(&["sweep", "status", p, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (v["done"].as_u64(), v["total"].as_u64()),
        (Some(3), Some(3))
    );
    assert_eq!(v["throughput"]["runs"].as_u64(), Some(3));
    // a sweep whose first run is still in flight: nothing finished, nothing written
    let fresh = d.path().join("fresh");
    std::fs::create_dir(&fresh).unwrap();
    std::fs::copy(full.join("spec.toml"), fresh.join("spec.toml")).unwrap();
    let o = dustmd(&["sweep", "status", fresh.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.starts_with("runs 0 of 3 finished"), "{text}");
    assert!(text.contains("nothing written"), "{text}");
    assert!(!fresh.join("runs.csv").exists());
    // a directory without a sweep is refused with its name
    let o = dustmd(&["sweep", "status", d.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("spec.toml"), "{}", stderr(&o));
}

#[test]
fn only_runs_a_subset_first_and_a_resume_completes_the_same_sweep() {
    let d = tempfile::tempdir().unwrap();
    let (spec, full) = tiny_full(d.path());
    let sub = d.path().join("sub");
    let s = sub.to_str().unwrap();
    let o = dustmd(&[
        "sweep",
        &spec,
        "--out",
        s,
        "--jobs",
        "1",
        "--only",
        "s0-o0-v2,s0-o0-v0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("2 of 3 runs logged"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let log = read(&sub.join("runs.log.csv"));
    let keys: Vec<&str> = log
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(keys.len(), 2);
    assert!(
        keys.contains(&"s0-o0-v0") && keys.contains(&"s0-o0-v2"),
        "{keys:?}"
    );
    // a key outside the spec is refused with the valid form, before anything runs
    let o = dustmd(&["sweep", &spec, "--out", s, "--resume", "--only", "s0-o1-v0"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("--only") && e.contains("s0-o1-v0") && e.contains("orientation < 1"),
        "{e}"
    );
    assert_eq!(read(&sub.join("runs.log.csv")), log);
    // the rest, by resuming without --only: the same outputs as the sweep made in one go
    let o = dustmd(&["sweep", &spec, "--out", s, "--jobs", "1", "--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["runs.csv", "summary.csv", "fits.json"] {
        assert_eq!(read(&sub.join(f)), read(&full.join(f)), "{f}");
    }
}
