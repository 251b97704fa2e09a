//! The binary's contract: JSON keys of `collide` and `theory`, files of `run`, exit codes.

use std::path::PathBuf;
use std::process::Command;

fn dustmd(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dustmd"))
        .args(args)
        .output()
        .unwrap()
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = dustmd(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn collide_json_has_the_documented_keys() {
    let v = json(&[
        "collide",
        "--velocity",
        "0.1",
        "--detach",
        "force",
        "--dt",
        "2e-12",
        "--json",
    ]);
    for k in [
        "outcome",
        "v_in",
        "v_out",
        "e",
        "max_tensile_force",
        "max_overlap",
        "steps",
        "dt",
        "energy_drift",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["outcome"], "bounce");
    assert_eq!(v["dt"].as_f64().unwrap(), 2e-12);
    let e = v["e"].as_f64().unwrap();
    // e = sqrt(1 - (0.077344/0.1)^2) = 0.6339 up to the O(dt) break error
    assert!((e - 0.6339).abs() < 3e-3, "e = {e}");
    let f = v["max_tensile_force"].as_f64().unwrap();
    assert!((f / 5.6548668e-8 - 1.0).abs() < 1e-3);
    let v = json(&["collide", "--velocity", "0.05", "--json"]);
    assert_eq!(v["outcome"], "stick");
}

#[test]
fn collide_rejects_bad_flags_clearly() {
    let out = dustmd(&["collide", "--damping", "sticky"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("viscoelastic:<T_vis"), "{err}");
    let out = dustmd(&["collide", "--dt", "1e-8"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("stable limit"));
    let out = dustmd(&["collide", "--impact-parameter", "2e-6"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("b < 2r"));
}

#[test]
fn theory_json_has_the_documented_keys() {
    let v = json(&["theory", "--json"]);
    for k in [
        "pull_off_force",
        "equilibrium_radius",
        "equilibrium_overlap",
        "critical_overlap",
        "pull_off_distance",
        "e_break",
        "normal_stiffness",
        "t_c",
        "normal_period",
        "sliding_period",
    ] {
        assert!(v[k].as_f64().unwrap() > 0.0, "missing {k}");
    }
    for d in ["displacement", "force"] {
        assert!(v[d]["v_stick"].as_f64().unwrap() > 0.0);
    }
    assert!((v["force"]["v_stick"].as_f64().unwrap() - 0.077344).abs() < 1e-5);
    assert!((v["displacement"]["v_stick"].as_f64().unwrap() - 0.11006).abs() < 1e-4);
}

#[test]
fn run_writes_summary_and_energy_atomically() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let scene =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/scenes/headon_force.toml");
    let v = json(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["stopped_by"], "separated");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s, v);
    let csv = std::fs::read_to_string(out.join("energy.csv")).unwrap();
    assert!(csv.starts_with("step,time,kinetic_translation,kinetic_rotation,stored_normal,stored_springs,dissipated_hysteresis"));
    assert!(csv.lines().count() > 10);
    // only the two files, no temporaries
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 2);
    // a bad scene fails with exit code 2 and writes nothing
    let bad = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bad_scenes/negative_dt.toml");
    let out2 = dir.path().join("bad");
    let o = dustmd(&[
        "run",
        bad.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("run.dt"));
    assert!(!out2.exists());
}

#[test]
fn run_is_bit_identical_for_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let scene =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/scenes/headon_force.toml");
    let mut outs = vec![];
    for t in ["1", "2"] {
        let o = dir.path().join(t);
        dustmd(&[
            "run",
            scene.to_str().unwrap(),
            "--out",
            o.to_str().unwrap(),
            "--threads",
            t,
        ]);
        outs.push(std::fs::read_to_string(o.join("energy.csv")).unwrap());
    }
    assert_eq!(outs[0], outs[1]);
}

#[test]
fn run_without_energy_budget_moves_the_same_bits_and_writes_no_energy_csv() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/scenes/headon_force.toml"),
    )
    .unwrap();
    let mut summaries = vec![];
    for (name, extra) in [("booked", ""), ("unbooked", "energy = false\n")] {
        let scene = dir.path().join(format!("{name}.toml"));
        std::fs::write(&scene, format!("{text}{extra}")).unwrap();
        let out = dir.path().join(name);
        // a stale energy.csv of an earlier run must not survive a run without a budget
        std::fs::create_dir_all(&out).unwrap();
        std::fs::write(out.join("energy.csv"), "stale").unwrap();
        let v = json(&[
            "run",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--json",
        ]);
        assert_eq!(out.join("energy.csv").exists(), extra.is_empty(), "{name}");
        summaries.push(v);
    }
    let (a, b) = (&summaries[0], &summaries[1]);
    assert!(a["energy_final"].is_object() && a["energy_drift"].is_object());
    assert!(
        b["energy_initial"].is_null() && b["energy_final"].is_null() && b["energy_drift"].is_null()
    );
    // the same trajectory: steps, stop, extremes and the bodies' final state agree exactly
    for k in [
        "steps",
        "stopped_by",
        "max_tensile_force",
        "max_overlap",
        "contacts_made",
        "bodies",
    ] {
        assert_eq!(a[k], b[k], "{k}");
    }
    // a non-boolean value is refused with the field and the valid values
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, format!("{text}energy = 1\n")).unwrap();
    let o = dustmd(&[
        "run",
        bad.to_str().unwrap(),
        "--out",
        dir.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("run.energy") && err.contains("true"), "{err}");
}

fn refused(args: &[&str], needles: &[&str]) {
    let out = dustmd(args);
    assert_eq!(out.status.code(), Some(2), "{args:?} was not refused");
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` missing from: {err}");
    }
}

/// Issue 13 item 1: viscoelastic T_vis = 1e-7 s (c = η a0 = 2.4e-3 kg/s) relaxes in
/// 2m*/c = 1.0e-12 s. An explicit dt above the damped limit is refused with it, and the default
/// dt is derived from it: the pair sticks instead of "bouncing" at 88.6 m/s.
#[test]
fn collide_damping_enters_the_stability_limit() {
    refused(
        &[
            "collide",
            "--velocity",
            "0.1",
            "--damping",
            "viscoelastic:1e-7",
            "--dt",
            "1e-12",
        ],
        &["exceeds the stable limit 1.3334e-13 s", "damping ratio"],
    );
    // a short stick cap (0.05 normal periods) keeps the run at ~1e5 steps
    let v = json(&[
        "collide",
        "--velocity",
        "0.1",
        "--damping",
        "viscoelastic:1e-7",
        "--stick-periods",
        "0.05",
        "--json",
    ]);
    assert_eq!(v["outcome"], "stick", "{v}");
    assert!(v["dt"].as_f64().unwrap() < 1.3334e-13);
    // the Seizinger preset (T_vis = 1.25e-11 s) keeps the dt of the sweeps, 2e-10 s
    let v = json(&["collide", "--model", "wada", "--dt", "2e-10", "--json"]);
    assert_eq!(v["outcome"], "stick");
}

/// Issue 13 item 4: absurd flags are refused with the valid range instead of hanging or
/// running a meaningless collision.
#[test]
fn absurd_speeds_and_thread_counts_are_refused_with_the_range() {
    refused(
        &["collide", "--velocity", "1e-12"],
        &[
            "`velocity`",
            "3.7145e11 steps",
            "at most 1e9 steps",
            "v >= ",
        ],
    );
    for v in ["3e8", "1e300"] {
        refused(
            &["collide", "--velocity", v],
            &["`velocity`", "|v| <= 4.5141e2 m/s", "sound speed"],
        );
    }
    let scene =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/scenes/headon_force.toml");
    let out = tempfile::tempdir().unwrap();
    for t in ["0", "100000"] {
        refused(
            &[
                "run",
                scene.to_str().unwrap(),
                "--out",
                out.path().to_str().unwrap(),
                "--threads",
                t,
            ],
            &["`--threads`", "1 <= threads <= "],
        );
    }
    assert_eq!(
        std::fs::read_dir(out.path()).unwrap().count(),
        0,
        "nothing written"
    );
    refused(
        &["collide", "--surface-energy", "0"],
        &["--surface-energy", "JKR", "gamma > 0 J/m^2"],
    );
}

fn drift_keys(v: &serde_json::Value) -> Vec<String> {
    let mut k: Vec<String> = v["energy_drift"]
        .as_object()
        .unwrap_or_else(|| panic!("no energy_drift object in {v}"))
        .keys()
        .cloned()
        .collect();
    k.sort();
    k
}

/// Issue 13 item 3: a stuck pair at dt = 1.3e-9 s (just under the stable limit) whose budget
/// swings by 8e-2 E_break had a fitted-slope drift of 1.4e-3 and passed silently; max |E(t) −
/// E(0)| catches it: a warning on stderr, `exceeded` in the JSON, a refusal with --strict.
#[test]
fn collide_energy_drift_catches_growth_and_strict_refuses() {
    let args = ["collide", "--dt", "1.3e-9", "--velocity", "0.01", "--json"];
    let out = dustmd(&args);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let d = &v["energy_drift"];
    assert_eq!(v["outcome"], "stick");
    assert_eq!(d["unit"], "E_break");
    assert!(d["slope"].as_f64().unwrap().abs() < 1e-2, "{d}");
    assert!(d["max_abs"].as_f64().unwrap() > 5e-2, "{d}");
    assert_eq!(d["exceeded"], true);
    assert_eq!(d["threshold"].as_f64(), Some(1e-2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning: energy budget of the monomer collision"),
        "{err}"
    );
    let mut strict = args.to_vec();
    strict.push("--strict");
    let out = dustmd(&strict);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty(), "nothing printed");
    assert!(String::from_utf8_lossy(&out.stderr).contains("refused by --strict"));
    // a resolved collision stays quiet
    let out = dustmd(&["collide", "--json"]);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["energy_drift"]["exceeded"], false);
}

/// Issue 13 item 3: the aggregate default dt bounds the motion per step at the impact speed
/// (0.5 δ_c/v): at 10 m/s two 30-monomer BPCA bodies drifted by 2.9e-2 K0 with the old
/// period-only default (5.384e-10 s); the new default keeps 3e-5 K0. The explicit old dt warns,
/// and with --strict is refused without writing the channels or the dump. Every command reports
/// the same `energy_drift` object.
#[test]
fn aggregate_collide_default_dt_scales_with_speed_and_strict_refuses_drift() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    for (f, seed) in [("p.agg", "1"), ("t.agg", "2")] {
        let o = dustmd(&[
            "generate",
            "bpca",
            "--monomers",
            "30",
            "--seed",
            seed,
            "--out",
            &p(f),
        ]);
        assert!(o.status.success());
    }
    let base = [
        "collide",
        "--projectile",
        &p("p.agg"),
        "--target",
        &p("t.agg"),
        "--velocity",
        "10",
    ];
    let mut a = base.to_vec();
    a.push("--json");
    let out = dustmd(&a);
    assert!(out.status.success());
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"));
    let agg: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // 0.5 δ_c / v, δ_c = 1.372487e-10 m
    assert!((agg["dt"].as_f64().unwrap() / (0.5 * 1.372487e-10 / 10.0) - 1.0).abs() < 1e-6);
    assert_eq!(agg["energy_drift"]["unit"], "K0");
    assert_eq!(agg["energy_drift"]["exceeded"], false);
    assert!(agg["energy_drift"]["max_abs"].as_f64().unwrap() < 1e-3);
    let mut old = base.to_vec();
    old.extend(["--dt", "5.384e-10", "--json"]);
    let out = dustmd(&old);
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("warning: energy budget of the aggregate collision"));
    let mut strict = old.clone();
    let (ch, dump) = (p("channels.csv"), p("dump.xyz"));
    strict.extend(["--strict", "--channels", &ch, "--dump", &dump]);
    let out = dustmd(&strict);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let left: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left.len(), 2, "only the two aggregates remain: {left:?}");
    // the same object in monomer collide and run
    let mono = json(&["collide", "--json"]);
    assert_eq!(drift_keys(&mono), drift_keys(&agg));
    let scene =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/scenes/headon_force.toml");
    let run_out = d.path().join("run");
    let run = json(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        run_out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(drift_keys(&run), drift_keys(&agg));
    assert_eq!(
        drift_keys(&run),
        [
            "energy_scale",
            "exceeded",
            "final",
            "fluctuation",
            "max_abs",
            "slope",
            "threshold",
            "unit"
        ]
    );
}

/// Issue 13 item 3: `run` warns on a drifting budget and `--strict` refuses it with no file
/// written (not even the dump). The head-on pair of headon_force.toml at 0.01 m/s with
/// dt = 1.2e-9 s sticks with a budget swing of 0.1 E_break.
#[test]
fn run_warns_on_energy_drift_and_strict_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let scene = d.path().join("coarse.toml");
    let text = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/scenes/headon_force.toml"),
    )
    .unwrap()
    .replace("dt = 2e-12", "dt = 1.2e-9")
    .replace("0.05, 0.0, 0.0", "0.005, 0.0, 0.0");
    std::fs::write(&scene, text).unwrap();
    let (s, lax, strict) = (
        scene.to_str().unwrap(),
        d.path().join("lax"),
        d.path().join("strict"),
    );
    let out = dustmd(&["run", s, "--out", lax.to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("warning: energy budget of"));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["energy_drift"]["exceeded"], true, "{v}");
    let out = dustmd(&[
        "run",
        s,
        "--out",
        strict.to_str().unwrap(),
        "--json",
        "--strict",
        "--dump-every",
        "100",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("refused by --strict"));
    let left = std::fs::read_dir(&strict).map_or(0, |r| r.count());
    assert_eq!(left, 0, "files left in {}", strict.display());
}

#[test]
fn bench_study_reports_every_configuration_with_lanes_off_and_on() {
    let out = dustmd(&[
        "bench",
        "--study",
        "--study-monomers",
        "150",
        "--study-steps",
        "3",
        "--rounds",
        "1",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for row in [
        "1 thread, booked, lanes off",
        "1 thread, booked, lanes on",
        "1 thread, no energy booking, lanes on",
        "2 threads, booked, lanes on",
        "lanes on, Morton order",
        "lanes on / off, 1 thread, booked",
        "ceiling: two 1-thread runs at once",
        "2 threads / ceiling",
    ] {
        assert!(text.contains(row), "no `{row}` row in:\n{text}");
    }
    if dustmd::engine::forces::lanes::available() {
        // the lattice bodies are at rest inside: nearly every contact is quiet
        for line in text
            .lines()
            .filter(|l| l.contains("lanes on") && l.contains("monomer-steps/s ("))
        {
            let share: f64 = line
                .split('(')
                .nth(1)
                .and_then(|x| x.split_whitespace().next())
                .and_then(|x| x.parse().ok())
                .unwrap_or_else(|| panic!("no lane share in `{line}`"));
            assert!(share > 90.0, "{line}");
        }
    }
}
