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
        "min_separation_overlap",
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
