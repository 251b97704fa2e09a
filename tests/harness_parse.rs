//! The parser on outputs recorded with the Debian binaries (tests/fixtures/harness/, re-recorded
//! by `dustmd refs update` run from the crate root; the truncated copies are hand-made): the recorded
//! LAMMPS run agrees with the engine, and a truncated or garbage file is a clear error.

use dustmd::experiment::run::run_scene;
use dustmd::harness::parse::{banner, parse_thermo, DeckOutput};
use dustmd::harness::run::{Code, VersionCheck};
use dustmd::scene::Scene;
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/harness")
        .join(name)
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn recorded_lammps_headon_agrees_with_the_engine() {
    let out = DeckOutput::read(&fixture("headon_force.lammps.out")).unwrap();
    assert_eq!(out.code, "lammps");
    let o = out.observables().unwrap();
    let scene = Scene::from_file(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("reference_inputs/scenes/headon_force.toml"),
    )
    .unwrap();
    let eng = run_scene(&scene, false, None).unwrap().summary;
    let v_out = (eng.bodies[0].com_velocity - eng.bodies[1].com_velocity).norm();
    // same dt, same model: 1e-6 relative (design.md); the recording agrees to ~1e-14
    assert!(
        rel(o.v_out.unwrap(), v_out) <= 1e-6,
        "{:?} vs {v_out}",
        o.v_out
    );
    assert!(rel(o.max_tensile_force.unwrap(), eng.max_tensile_force) <= 1e-6);
    assert!(
        o.maxima_every_step,
        "LAMMPS maxima come from fix vector, every step"
    );
    assert!(
        o.steps >= eng.steps,
        "the deck runs max_steps, the engine stops at separation"
    );
    assert_eq!(o.com_velocity_series.len(), out.rows.len());
    // log: pinned banner, one thermo block ending at the last step, final KE as the engine's
    let log = std::fs::read_to_string(fixture("headon_force.log.lammps")).unwrap();
    let b = banner(&log).unwrap();
    assert!(
        VersionCheck::new(Code::Lammps, b, None).banner_matches,
        "{b}"
    );
    let blocks = parse_thermo(&log, &fixture("headon_force.log.lammps")).unwrap();
    let last = blocks.last().unwrap().rows.last().unwrap();
    assert_eq!(last[0] as u64, o.steps);
    let ke = eng.energy_final.unwrap().kinetic_translation;
    assert!(
        rel(last[2], ke) <= 1e-7,
        "thermo ke {} vs engine {ke}",
        last[2]
    ); // %.8g in the log
}

#[test]
fn recorded_liggghts_thornton_ning_parses() {
    let out = DeckOutput::read(&fixture("tn_headon.liggghts.out")).unwrap();
    assert_eq!(out.code, "liggghts");
    let o = out.observables().unwrap();
    let e = o.rebound_velocity.unwrap() / 2.0;
    assert!(e > 0.0 && e < 1.0, "e = {e}");
    assert!(
        !o.maxima_every_step,
        "rows every 100 steps: maxima are from the printed rows only"
    );
    assert!(o.max_overlap.unwrap() > 0.0);
    let log = std::fs::read_to_string(fixture("tn_headon.log.liggghts")).unwrap();
    assert!(VersionCheck::new(Code::Liggghts, banner(&log).unwrap(), None).banner_matches);
    assert_eq!(
        parse_thermo(&log, &fixture("tn_headon.log.liggghts"))
            .unwrap()
            .len(),
        1
    );
}

#[test]
fn truncated_and_garbage_files_are_clear_errors() {
    let e = DeckOutput::read(&fixture("headon_force.truncated.lammps.out"))
        .unwrap_err()
        .to_string();
    println!("{e}");
    assert!(
        e.contains("headon_force.truncated.lammps.out: line") && e.contains("truncated"),
        "{e}"
    );
    let p = fixture("headon_force.truncated.log.lammps");
    let e = parse_thermo(&std::fs::read_to_string(&p).unwrap(), &p)
        .unwrap_err()
        .to_string();
    println!("{e}");
    assert!(e.contains("truncated") && e.contains("line 27"), "{e}");
    let g = fixture("garbage.log");
    let e = DeckOutput::read(&g).unwrap_err().to_string();
    println!("{e}");
    assert!(
        e.contains("garbage.log: line 1") && e.contains("expected `# dustmd v1"),
        "{e}"
    );
    let text = String::from_utf8_lossy(&std::fs::read(&g).unwrap()).into_owned();
    let e = parse_thermo(&text, &g).unwrap_err().to_string();
    println!("{e}");
    assert!(e.contains("garbage.log"), "{e}");
}
