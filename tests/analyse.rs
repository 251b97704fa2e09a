//! `dustmd analyse` (issue 13 item 9): outcome, fragments, e and e_v from a LAMMPS text dump
//! equal what `collide` measured for the same run, and what the harness measured from the dumps
//! real `lmp` wrote for the agg_lammps case; bad dumps and flags are refused clearly.

mod common;

use std::path::Path;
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
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn refused(args: &[&str]) -> String {
    let out = dustmd(args);
    assert_eq!(out.status.code(), Some(2), "{args:?} must be refused");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn num(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Two 60-monomer lattice aggregates at 0.5 m/s with the LAMMPS family: a bounce that
/// separates in ~2e4 steps (a few seconds).
fn collide(dir: &Path, dump: &str, unit: &str) -> serde_json::Value {
    for (name, seed) in [("a.agg", "1"), ("b.agg", "2")] {
        let f = dir.join(name);
        if !f.exists() {
            let f = f.to_str().unwrap();
            let a = [
                "generate",
                "lattice",
                "--monomers",
                "60",
                "--filling",
                "0.55",
            ];
            json(&[&a[..], &["--seed", seed, "--out", f, "--json"]].concat());
        }
    }
    let (a, b) = (dir.join("a.agg"), dir.join("b.agg"));
    let d = dir.join(dump);
    json(&[
        "collide",
        "--projectile",
        a.to_str().unwrap(),
        "--target",
        b.to_str().unwrap(),
        "--model",
        "lammps",
        "--velocity",
        "0.5",
        "--orientation-seed",
        "3",
        "--dump",
        d.to_str().unwrap(),
        "--dump-format",
        "lammps-dump",
        "--dump-every",
        "2000",
        "--length-unit",
        unit,
        "--json",
    ])
}

#[test]
fn analyse_of_a_collide_dump_gives_collides_outcome_e_and_e_v() {
    let d = tempfile::tempdir().unwrap();
    let c = collide(d.path(), "c.lammpstrj", "m");
    assert_eq!(c["outcome"], "bounce", "the run is meant to bounce: {c}");
    let dump = d.path().join("c.lammpstrj");
    let a = json(&["analyse", dump.to_str().unwrap(), "--json"]);
    assert_eq!(a["outcome"], c["outcome"]);
    assert_eq!(a["fragment_sizes"], c["fragment_sizes"]);
    assert_eq!(
        a["timestep"], c["steps"],
        "the last frame is the final state"
    );
    assert_eq!(a["v_in_source"], "first frame");
    // The dump is lossless ({:e}: shortest round trip), so the final state is the engine's to
    // the bit. What differs is v_in: collide uses its --velocity v, analyse |V_a - V_b| of the
    // first frame, each V a mass-weighted sum over n monomers: relative rounding <= (n + 4) eps
    // (n additions, the divisions and the difference), and e, e_v are proportional to 1/v_in.
    let n = (num(&c, "n_projectile") + num(&c, "n_target")) as usize;
    let tol = (n + 4) as f64 * f64::EPSILON;
    assert!(rel(num(&a, "v_in"), 0.5) <= tol, "v_in {}", a["v_in"]);
    for k in ["e", "e_v"] {
        assert!(
            rel(num(&a, k), num(&c, k)) <= tol,
            "{k}: analyse {} collide {} (tolerance {tol:.1e})",
            a[k],
            c[k]
        );
    }
    // with collide's v_in the numbers are the same bits
    let a = json(&[
        "analyse",
        dump.to_str().unwrap(),
        "--velocity",
        "0.5",
        "--json",
    ]);
    for k in ["e", "e_v"] {
        assert_eq!(num(&a, k).to_bits(), num(&c, k).to_bits(), "{k}");
    }
    assert_eq!(a["separating"], true);
    // an earlier frame: the bodies still approaching (1e-8 m gap at 0.5 m/s: 2e-8 s)
    let a = json(&["analyse", dump.to_str().unwrap(), "--frame", "0", "--json"]);
    assert_eq!(
        (a["frame"].as_u64(), a["timestep"].as_u64()),
        (Some(0), Some(0))
    );
    assert_eq!(a["separating"], false);

    // the same run written in micrometres, read with --length-unit um
    let c_um = collide(d.path(), "u.lammpstrj", "um");
    assert_eq!(c_um["e"], c["e"], "the dump's unit does not change the run");
    let u = d.path().join("u.lammpstrj");
    let u = u.to_str().unwrap();
    let a = json(&[
        "analyse",
        u,
        "--length-unit",
        "um",
        "--velocity",
        "0.5",
        "--json",
    ]);
    assert_eq!(a["outcome"], c["outcome"]);
    assert_eq!(a["fragment_sizes"], c["fragment_sizes"]);
    // lengths went through x 1e6 and x 1e-6 (<= 1 ulp each); they enter e only through the
    // fragments' spins, a fraction of e^2 below 1: the same (n + 4) eps bound holds
    for k in ["e", "e_v"] {
        assert!(
            rel(num(&a, k), num(&c, k)) <= tol,
            "{k} (um): {} vs {}",
            a[k],
            c[k]
        );
    }
    // read as metres, the micrometre radius is refused
    let e = refused(&["analyse", u]);
    assert!(
        e.contains("radius 6e-1 m") && e.contains("--length-unit um"),
        "{e}"
    );
}

#[test]
fn analyse_of_the_dumps_real_lmp_wrote_matches_the_harness_measurement() {
    // reference_inputs/cases/agg_lammps/recorded: final states written by lmp (write_dump
    // custom id type x y z vx vy vz omegax omegay omegaz, no radius column: silica r), and the
    // harness' own measurement of them (recorded/ulp_spread.toml, `reference`, unperturbed).
    let case = Path::new("reference_inputs/cases/agg_lammps/recorded");
    let rec: toml::Table =
        toml::from_str(&std::fs::read_to_string(case.join("ulp_spread.toml")).unwrap()).unwrap();
    let speeds = rec["speeds"].as_array().unwrap();
    assert_eq!(speeds.len(), 3);
    for s in speeds {
        let v = s["velocity"].as_float().unwrap();
        let want = &s["reference"].as_array().unwrap()[0];
        let dump = case.join(format!("v{v}.dump"));
        let a = json(&[
            "analyse",
            dump.to_str().unwrap(),
            "--velocity",
            &v.to_string(),
            "--json",
        ]);
        assert_eq!(a["outcome"].as_str(), want["outcome"].as_str(), "v = {v}");
        let sizes: Vec<i64> = want["fragments"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_integer().unwrap())
            .collect();
        let got: Vec<i64> = a["fragment_sizes"]
            .as_array()
            .unwrap()
            .iter()
            .take(5)
            .map(|x| x.as_i64().unwrap())
            .collect();
        assert_eq!(got, sizes, "v = {v}");
        assert_eq!(a["radius_source"], "material");
        // the harness takes mu = m_0 m_1/(m_0 + m_1), collide (and analyse) m_a (M - m_a)/M:
        // equal up to the rounding of the n-term mass sums, (n + 4) eps relative
        let tol = (400 + 4) as f64 * f64::EPSILON;
        for k in ["e", "e_v"] {
            let w = want[k].as_float().unwrap();
            assert!(rel(num(&a, k), w) <= tol, "v = {v} {k}: {} vs {w}", a[k]);
        }
    }
    // one frame: the impact speed must be given
    let e = refused(&["analyse", case.join("v0.1.dump").to_str().unwrap()]);
    assert!(e.contains("--velocity") && e.contains("one frame"), "{e}");
}

#[test]
fn bad_dumps_and_flags_are_refused_with_file_line_and_range() {
    let d = tempfile::tempdir().unwrap();
    let head = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n-1e-5 1e-5\n-1e-5 1e-5\n-1e-5 1e-5\n";
    let cols = "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz\n";
    let write = |name: &str, text: String| {
        let p = d.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let three = write(
        "three.dump",
        format!("{head}{cols}1 1 0 0 0 1 0 0 0 0 0\n2 3 2e-6 0 0 0 0 0 0 0 0\n"),
    );
    let e = refused(&["analyse", &three, "--velocity", "1"]);
    assert!(
        e.contains("three.dump") && e.contains("atom 2 has type 3"),
        "{e}"
    );
    let one = write(
        "one.dump",
        format!("{head}{cols}1 1 0 0 0 1 0 0 0 0 0\n2 1 2e-6 0 0 0 0 0 0 0 0\n"),
    );
    let e = refused(&["analyse", &one, "--velocity", "1"]);
    assert!(e.contains("2 atoms of type 1 and 0 of type 2"), "{e}");
    let cut = write("cut.dump", format!("{head}{cols}1 1 0 0 0 1 0 0 0 0 0\n"));
    let e = refused(&["analyse", &cut, "--velocity", "1"]);
    assert!(e.contains("cut.dump:11") && e.contains("truncated"), "{e}");
    let noomega = write(
        "noomega.dump",
        format!("{head}ITEM: ATOMS id type x y z vx vy vz\n1 1 0 0 0 1 0 0\n2 2 2e-6 0 0 0 0 0\n"),
    );
    let e = refused(&["analyse", &noomega, "--velocity", "1"]);
    assert!(
        e.contains("noomega.dump:9") && e.contains("no column `omegax`"),
        "{e}"
    );
    let ok = write(
        "ok.dump",
        format!("{head}{cols}1 1 0 0 0 1 0 0 0 0 0\n2 2 2e-6 0 0 0 0 0 0 0 0\n"),
    );
    let e = refused(&["analyse", &ok, "--velocity=-1"]);
    assert!(e.contains("--velocity") && e.contains("> 0 m/s"), "{e}");
    let e = refused(&["analyse", &ok, "--frame", "3"]);
    assert!(e.contains("--frame") && e.contains("1 frames"), "{e}");
    let e = refused(&["analyse", &ok, "--velocity", "1", "--surface-energy", "0"]);
    assert!(e.contains("--surface-energy"), "{e}");
    let e = refused(&["analyse", &ok, "--velocity", "1", "--density=-1"]);
    assert!(e.contains("--density") && e.contains("kg/m^3"), "{e}");
    let e = refused(&["analyse", &ok, "--material", "basalt"]);
    assert!(e.contains("valid presets: silica"), "{e}");
    let e = refused(&["analyse", &d.path().join("missing.dump").to_string_lossy()]);
    assert!(e.contains("missing.dump"), "{e}");
    // the flags that only apply to a dump are refused without one
    let e = refused(&["run", "x.toml", "--length-unit", "um"]);
    assert!(e.contains("--dump-every"), "{e}");
}

#[test]
fn analyse_of_a_live_lmp_trajectory_from_a_dustmd_deck() {
    // `decks --dump-every`: the agg_lammps case at 0.1 m/s run in lmp with a trajectory; its
    // last frame (step 3000) is the state the recorded write_dump holds, its first frame the
    // initial state, so analyse finds the harness' measurement without --velocity.
    use dustmd::harness::{cases::Case, lammps, run::Code};
    if !common::have(Code::Lammps) {
        return;
    }
    let case = Case::load(Path::new("reference_inputs/cases/agg_lammps")).unwrap();
    let run = case
        .runs()
        .unwrap()
        .into_iter()
        .find(|r| r.name == "v0.1")
        .unwrap();
    let mut o = lammps::LammpsDeckOptions::named("v0.1");
    o.trajectory_every = Some(1000);
    let deck = lammps::write_lammps_deck(&run.scene, &o).unwrap();
    assert!(deck.input.contains("dump            traj all custom 1000 v0.1.lammpstrj id type x y z radius vx vy vz omegax omegay omegaz"));
    let d = tempfile::tempdir().unwrap();
    for (f, text) in deck.files() {
        std::fs::write(d.path().join(f), text).unwrap();
    }
    let out = Command::new("lmp")
        .args(["-in", "in.v0.1", "-log", "none", "-screen", "none"])
        .current_dir(d.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "lmp: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let traj = d.path().join("v0.1.lammpstrj");
    let a = json(&["analyse", traj.to_str().unwrap(), "--json"]);
    assert_eq!(a["units"], "si", "ITEM: UNITS si (dump_modify units yes)");
    assert_eq!(
        (a["frames_read"].as_u64(), a["timestep"].as_u64()),
        (Some(4), Some(3000))
    );
    assert!(
        (a["time"].as_f64().unwrap() - 6e-7).abs() < 1e-20,
        "ITEM: TIME in s"
    );
    let rec: toml::Table = toml::from_str(
        &std::fs::read_to_string("reference_inputs/cases/agg_lammps/recorded/ulp_spread.toml")
            .unwrap(),
    )
    .unwrap();
    let s = &rec["speeds"].as_array().unwrap()[0];
    assert_eq!(s["velocity"].as_float(), Some(0.1));
    let want = &s["reference"].as_array().unwrap()[0];
    assert_eq!(a["outcome"].as_str(), want["outcome"].as_str());
    // v_in from the first frame and the other mu formula: (n + 4) eps; lmp on another machine
    // may differ from its recording by the case's reproduce tolerance, 2 x the measured spread
    for (k, spread) in [("e", "spread_e"), ("e_v", "spread_e_v")] {
        let tol = ((400 + 4) as f64 * f64::EPSILON).max(2.0 * s[spread].as_float().unwrap());
        let w = want[k].as_float().unwrap();
        assert!(
            rel(num(&a, k), w) <= tol,
            "{k}: {} vs {w} (tolerance {tol:.1e})",
            a[k]
        );
    }
}

#[test]
fn run_writes_the_final_state_as_the_last_frame_and_analyse_reads_micrometres() {
    // headon_force: two monomers at 0.1 m/s, stopped by "separated" between two frames
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("r");
    let s = json(&[
        "run",
        "reference_inputs/scenes/headon_force.toml",
        "--out",
        out.to_str().unwrap(),
        "--dump-every",
        "1000",
        "--dump-format",
        "lammps-dump",
        "--length-unit",
        "um",
        "--json",
    ]);
    assert_eq!(s["stopped_by"], "separated");
    let steps = s["steps"].as_u64().unwrap();
    assert_ne!(steps % 1000, 0, "the stop falls between two frames");
    let dump = out.join("dump.lammpstrj");
    let a = json(&[
        "analyse",
        dump.to_str().unwrap(),
        "--length-unit",
        "um",
        "--json",
    ]);
    assert_eq!(
        a["timestep"].as_u64(),
        Some(steps),
        "the final state is the last frame"
    );
    assert_eq!(
        (a["outcome"].as_str(), a["separating"].as_bool()),
        (Some("bounce"), Some(true))
    );
    assert_eq!(a["units"], "um");
    // e_v = |V_1 - V_0| / v_in from the run's own centre-of-mass velocities; one monomer per
    // body: m v / m and the difference, (n + 4) eps with n = 2
    let v = |b: usize| s["bodies"][b]["com_velocity"][0].as_f64().unwrap();
    let want = (v(1) - v(0)).abs() / num(&a, "v_in");
    assert!(
        rel(num(&a, "e_v"), want) <= 6.0 * f64::EPSILON,
        "{} vs {want}",
        a["e_v"]
    );
    assert!(rel(num(&a, "v_in"), 0.1) <= 6.0 * f64::EPSILON);
}
