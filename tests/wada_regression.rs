//! Self-regression gate of the Wada/Seizinger model (issue 12 item 4b): dustmd's own collisions
//! of two 2000-monomer lattice bodies with damping at 0.01, 0.03, 0.1 and 0.3 m/s
//! (`reference_inputs/regression/wada2000/`; sliding takes 22–40 % of the impact energy at the
//! two higher speeds) must reproduce their recorded outcome, e_v, e and dissipation channels
//! within twice the spread measured under one-ulp perturbations of the initial state. An engine
//! change that moves them more fails here and must be re-recorded on purpose with
//! `dustmd refs update --regression`, which prints the diff.

use dustmd::experiment::regression::{self, Recording};
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(regression::DIR)
}

fn recording() -> Recording {
    regression::read(&dir()).unwrap_or_else(|e| panic!("{e}"))
}

fn check(v: usize) {
    let rec = recording();
    let spec = regression::spec(&dir()).unwrap();
    let pinned = &rec.runs[v];
    assert_eq!(pinned.velocity, spec.velocities[v]);
    let now = regression::run(&spec, v, None).unwrap();
    let bad = regression::violations(pinned, &now);
    assert!(
        bad.is_empty(),
        "v = {} m/s moved beyond the recorded spread (re-record on purpose with `dustmd refs \
         update --regression`):\n  {}",
        pinned.velocity,
        bad.join("\n  ")
    );
    // the gate can fail: a 10 % change of e_v (or a bounce turned stick) is caught
    let mut moved = pinned.clone();
    moved.value.e_v *= 1.1;
    if moved.value.e_v.is_finite() {
        assert!(!regression::violations(&moved, &now).is_empty());
    }
    moved.outcome = "fragmentation_both".into();
    assert!(!regression::violations(&moved, &now).is_empty());
}

#[test]
fn wada_collision_at_0_01_m_s_is_as_recorded() {
    check(0);
}

#[test]
fn wada_collision_at_0_03_m_s_is_as_recorded() {
    check(1);
}

#[test]
fn wada_collision_at_0_1_m_s_is_as_recorded() {
    check(2);
}

#[test]
fn wada_collision_at_0_3_m_s_is_as_recorded() {
    check(3);
}
