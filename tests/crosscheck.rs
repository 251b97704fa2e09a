//! The cross-code validation cases of reference_inputs/cases/ (issue 4, phase 2).
//!
//! - `recorded_*`: the engine against the outputs recorded from the Debian `lmp`/`liggghts`
//!   and against the closed forms, every check within the tolerance its case.toml states (no
//!   external code needed; a few seconds per case in release);
//! - `decks_*`: the deck writers regenerate every committed deck (and the aggregate data file)
//!   byte for byte;
//! - `live_*`: the codes, re-run on the committed decks, reproduce their recordings; they print
//!   "skipped: lmp not found" without the code, and fail when `CI` is set.
//!
//! Tables: `cargo test --release --test crosscheck -- --nocapture`. Re-record with
//! `dustmd refs update [--case NAME]`.

mod common;

use common::have;
use dustmd::harness::cases::{self, check_case, check_decks, Case, CheckOptions};
use dustmd::harness::compare;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const CASES: &[&str] = &[
    "agg_lammps",
    "agg_lammps_damped",
    "agg_liggghts",
    "agg_liggghts_tn",
    "jkr_headon_damped",
    "jkr_headon_undamped",
    "jkr_pulloff",
    "lammps_springs",
    "lig_pair",
    "lig_pulloff",
    "lig_pulloff_tn",
    "tn_headon",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn cases_dir() -> PathBuf {
    root().join(cases::CASES_DIR)
}

fn load(name: &str) -> Case {
    Case::load(&cases_dir().join(name)).unwrap_or_else(|e| panic!("{e}"))
}

fn assert_all_pass(name: &str, checks: &[compare::Check], what: &str, seconds: f64) {
    println!("{}", compare::table(checks));
    println!("{name}: {what}, {} checks in {seconds:.2} s", checks.len());
    assert!(!checks.is_empty(), "{name}: no checks");
    let failed: Vec<String> = checks
        .iter()
        .filter(|c| !c.pass)
        .map(|c| {
            format!(
                "{}: {:?} vs {:?} ({}), rel {:.3e} > {:.1e}",
                c.quantity, c.engine, c.reference, c.reference_code, c.rel_diff, c.tolerance
            )
        })
        .collect();
    assert!(failed.is_empty(), "{name}: failed:\n{}", failed.join("\n"));
}

fn recorded(name: &str) {
    let case = load(name);
    let t0 = Instant::now();
    let checks = check_case(&case, CheckOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert_all_pass(
        name,
        &checks,
        "engine vs recorded",
        t0.elapsed().as_secs_f64(),
    );
}

#[test]
fn recorded_agg_lammps() {
    recorded("agg_lammps");
}

#[test]
fn recorded_agg_lammps_damped() {
    recorded("agg_lammps_damped");
}

#[test]
fn recorded_agg_liggghts() {
    recorded("agg_liggghts");
}

#[test]
fn recorded_agg_liggghts_tn() {
    recorded("agg_liggghts_tn");
}

#[test]
fn recorded_jkr_headon_damped() {
    recorded("jkr_headon_damped");
}

#[test]
fn recorded_jkr_headon_undamped() {
    recorded("jkr_headon_undamped");
}

#[test]
fn recorded_jkr_pulloff() {
    recorded("jkr_pulloff");
}

#[test]
fn recorded_lammps_springs() {
    recorded("lammps_springs");
}

#[test]
fn recorded_lig_pair() {
    recorded("lig_pair");
}

#[test]
fn recorded_lig_pulloff() {
    recorded("lig_pulloff");
}

#[test]
fn recorded_lig_pulloff_tn() {
    recorded("lig_pulloff_tn");
}

#[test]
fn recorded_tn_headon() {
    recorded("tn_headon");
}

#[test]
fn every_case_has_its_tests() {
    let found: Vec<String> = cases::discover(&cases_dir())
        .unwrap()
        .into_iter()
        .map(|c| c.name)
        .collect();
    assert_eq!(found, CASES, "add recorded_/live_ tests for new cases");
}

#[test]
fn decks_regenerate_byte_for_byte() {
    for name in CASES {
        let case = load(name);
        let bad = check_decks(&case).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(
            bad.is_empty(),
            "{name}: re-record with `dustmd refs update --case {name}` after a deliberate change:\n{}",
            bad.join("\n")
        );
        let decks = std::fs::read_dir(case.dir.join("decks")).unwrap().count();
        println!("{name}: {decks} deck directories reproduced");
    }
}

fn live(name: &str) {
    let case = load(name);
    if !have(case.code()) {
        return;
    }
    let t0 = Instant::now();
    let checks = check_case(
        &case,
        CheckOptions {
            engine: false,
            live: true,
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_all_pass(
        name,
        &checks,
        "live code vs recorded",
        t0.elapsed().as_secs_f64(),
    );
}

#[test]
fn live_agg_lammps() {
    live("agg_lammps");
}

#[test]
fn live_agg_lammps_damped() {
    live("agg_lammps_damped");
}

#[test]
fn live_agg_liggghts() {
    live("agg_liggghts");
}

#[test]
fn live_agg_liggghts_tn() {
    live("agg_liggghts_tn");
}

#[test]
fn live_jkr_headon_damped() {
    live("jkr_headon_damped");
}

#[test]
fn live_jkr_headon_undamped() {
    live("jkr_headon_undamped");
}

#[test]
fn live_jkr_pulloff() {
    live("jkr_pulloff");
}

#[test]
fn live_lammps_springs() {
    live("lammps_springs");
}

#[test]
fn live_lig_pair() {
    live("lig_pair");
}

#[test]
fn live_lig_pulloff() {
    live("lig_pulloff");
}

#[test]
fn live_lig_pulloff_tn() {
    live("lig_pulloff_tn");
}

#[test]
fn live_tn_headon() {
    live("tn_headon");
}

fn dustmd(args: &[&str], path_env: Option<&str>) -> std::process::Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_dustmd"));
    c.args(args).current_dir(root());
    if let Some(p) = path_env {
        c.env("PATH", p);
    }
    c.output().unwrap()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &dest);
        } else {
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}

#[test]
fn crosscheck_cli_table_json_and_exit_codes() {
    let tmp = tempfile::tempdir().unwrap();
    let json = tmp.path().join("checks.json");
    let out = dustmd(
        &[
            "crosscheck",
            "--recorded",
            "--case",
            "jkr_pulloff",
            "--json",
            json.to_str().unwrap(),
        ],
        None,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for col in [
        "case",
        "quantity",
        "engine",
        "reference",
        "rel. diff",
        "tolerance",
        "pass",
    ] {
        assert!(stdout.contains(col), "{col}: {stdout}");
    }
    assert!(stdout.contains("worst vs code") && stdout.contains("0 failed (recorded)"));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(v["schema_version"], 1);
    assert_eq!(v["source"], "recorded");
    let checks = v["checks"].as_array().unwrap();
    assert!(!checks.is_empty());
    for c in checks {
        for k in [
            "case",
            "quantity",
            "engine",
            "reference",
            "reference_code",
            "rel_diff",
            "tolerance",
            "pass",
        ] {
            assert!(c.get(k).is_some(), "{k} missing in {c}");
        }
    }

    // a failing check exits 1: tn_headon with a zero tolerance on e (the codes differ by ~1e-15)
    let cases = tmp.path().join("cases");
    copy_dir(&cases_dir().join("tn_headon"), &cases.join("tn_headon"));
    let toml = cases.join("tn_headon/case.toml");
    let text = std::fs::read_to_string(&toml).unwrap();
    let text = text.replacen("[tolerance.e]\nrel = 1e-10", "[tolerance.e]\nrel = 0.0", 1);
    assert!(text.contains("rel = 0.0"));
    std::fs::write(&toml, text).unwrap();
    let out = dustmd(
        &[
            "crosscheck",
            "--recorded",
            "--cases-dir",
            cases.to_str().unwrap(),
        ],
        None,
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains(" NO"), "{stdout}");

    // a missing recording is an error naming the file and the command that records it
    std::fs::remove_file(cases.join("tn_headon/recorded/v1.out")).unwrap();
    let out = dustmd(
        &[
            "crosscheck",
            "--recorded",
            "--cases-dir",
            cases.to_str().unwrap(),
        ],
        None,
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("recorded/v1.out")
            && stderr.contains("dustmd refs update --case tn_headon"),
        "{stderr}"
    );
}

/// Progress lines of the library driver, collected by [`collect`].
static PROGRESS: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

fn collect(line: &str) {
    PROGRESS.lock().unwrap().push(line.to_string());
}

/// The library driver of `dustmd crosscheck` prints nothing itself: progress lines go to the
/// sink it is given, the table comes back as text (what the CLI prints).
#[test]
fn crosscheck_driver_returns_the_table_and_sends_progress_to_the_sink() {
    use dustmd::harness::cases::command::{crosscheck, Source};
    let r = crosscheck(
        &cases_dir(),
        Some("jkr_pulloff"),
        Some(Source::Recorded),
        None,
        Some(collect),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(r.passed());
    let text = r.text();
    let last = format!("{} checks, 0 failed (recorded)\n", r.checks.len());
    assert!(
        text.contains("worst vs code") && text.contains("rel. diff") && text.ends_with(&last),
        "{text}"
    );
    let lines = PROGRESS.lock().unwrap().clone();
    assert_eq!(
        lines.first().map(String::as_str),
        Some("crosscheck: jkr_pulloff (engine vs recorded)"),
        "{lines:?}"
    );
    assert!(
        lines[1..]
            .iter()
            .any(|l| l.starts_with("jkr_pulloff: engine ")),
        "{lines:?}"
    );
}

#[test]
fn refs_update_without_the_code_names_it_and_the_apt_get_line() {
    let tmp = tempfile::tempdir().unwrap();
    for (case, program, package) in [
        ("jkr_pulloff", "lmp", "lammps"),
        ("tn_headon", "liggghts", "liggghts"),
    ] {
        let out = dustmd(
            &["refs", "update", "--case", case],
            Some(tmp.path().to_str().unwrap()),
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains(&format!("`{program}` not found"))
                && stderr.contains(&format!("apt-get install {package}")),
            "{stderr}"
        );
        // --live likewise; the default falls back to the recordings and says so
        let out = dustmd(
            &["crosscheck", "--live", "--case", case],
            Some(tmp.path().to_str().unwrap()),
        );
        assert_eq!(out.status.code(), Some(2));
        let out = dustmd(
            &["crosscheck", "--case", case],
            Some(tmp.path().to_str().unwrap()),
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{stderr}");
        assert!(stderr.contains("recorded outputs only"), "{stderr}");
    }
}

fn first_reason_emptied(text: &str) -> String {
    let mut done = false;
    let lines: Vec<String> = text
        .lines()
        .map(|l| {
            if !done && l.starts_with("reason = ") {
                done = true;
                "reason = \"  \"".to_string()
            } else {
                l.to_string()
            }
        })
        .collect();
    lines.join("\n")
}

#[test]
fn bad_case_files_name_file_and_field() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("jkr_pulloff");
    copy_dir(&cases_dir().join("jkr_pulloff"), &dir);
    let toml = dir.join("case.toml");
    let good = std::fs::read_to_string(&toml).unwrap();
    let cases = [
        (
            good.replacen("[tolerance.closed_form]", "[tolerance.closed_formx]", 1),
            "tolerance.closed_form",
        ),
        (
            good.replacen("print_every = 100", "print_every = 0", 1),
            "pulloff.print_every",
        ),
        (
            good.replacen("kind = \"pulloff\"", "kind = \"headon\"", 1),
            "headon",
        ),
        (
            good.replacen("rel = 1e-12", "rel = -1.0", 1),
            "tolerance.reproduce",
        ),
        (
            good.replacen("[pulloff]", "[pulloff]\ncolour = 1", 1),
            "unknown field `colour`",
        ),
        (first_reason_emptied(&good), "empty reason"),
    ];
    for (text, what) in cases {
        assert_ne!(text, good, "{what}: the edit did not apply");
        std::fs::write(&toml, &text).unwrap();
        let e = Case::load(&dir).unwrap_err().to_string();
        assert!(e.contains("case.toml") && e.contains(what), "{what}: {e}");
    }
}

#[test]
fn a_recording_made_from_another_deck_fails_and_names_the_fix() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("jkr_pulloff");
    copy_dir(&cases_dir().join("jkr_pulloff"), &dir);
    let hash_check = |dir: &Path| {
        let checks = check_case(&Case::load(dir).unwrap(), CheckOptions::default()).unwrap();
        checks
            .into_iter()
            .find(|c| c.quantity.starts_with("decks of the recordings"))
            .expect("no deck-hash check")
    };
    let ok = hash_check(&dir);
    assert!(ok.pass, "{ok:?}");
    // the committed hashes are those of the committed deck files (sha256sum -c would agree)
    let recorded = std::fs::read_to_string(dir.join("recorded/pulloff.sha256")).unwrap();
    let deck_files: Vec<(String, String)> = ["in.pulloff", "pulloff.data"]
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(dir.join("decks/pulloff").join(f)).unwrap();
            (f.to_string(), text)
        })
        .collect();
    assert_eq!(recorded, cases::deck_hashes(&deck_files));
    // a recording whose deck differs (here: its hash file says so) fails, naming the command
    let stale = recorded.replacen('5', "6", 1);
    std::fs::write(dir.join("recorded/pulloff.sha256"), stale).unwrap();
    let bad = hash_check(&dir);
    assert!(!bad.pass);
    let text = format!("{:?}", bad.engine);
    assert!(
        text.contains("deck changed since the recording")
            && text.contains("dustmd refs update --case jkr_pulloff"),
        "{text}"
    );
    std::fs::remove_file(dir.join("recorded/pulloff.sha256")).unwrap();
    let missing = hash_check(&dir);
    assert!(!missing.pass && format!("{:?}", missing.engine).contains("missing"));
}
