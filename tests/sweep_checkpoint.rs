//! A sweep run interrupted in flight continues from its checkpoint with the bits of the
//! uninterrupted run (`dustmd sweep --checkpoint-every S --resume`): the long runs of the
//! full-size study take longer than a session.

use dustmd::experiment::aggregate_collision::{
    self, AggregateCollisionResult, CheckpointEvery, CollisionCheckpoint, Progress,
};
use dustmd::experiment::sweep::{self, RunKey, SweepOptions, SweepSpec};
use std::path::{Path, PathBuf};

/// 150 + 150 lattice monomers at 0.02 m/s (they stick: several thousand steps, the settle
/// rule included), channels recorded.
const SPEC: &str = r#"version = 1
preset = "seizinger_silicate"
[aggregate]
generator = "lattice"
monomers = 150
filling = 0.55
samples = 1
seed = 3
[collision]
velocities = [0.02, 0.3]
orientations = 1
dt = 2e-10
gap = 1e-8
time_cap = 4e-6
settle_time = 1e-6
hold_steps = 500
record_every = 250
[fit]
windows = [[0.05, 0.5]]
"#;

fn spec() -> SweepSpec {
    SweepSpec::from_str(SPEC, Path::new("checkpointed.toml")).unwrap()
}

/// Everything a run reports but its wall time, as JSON text (shortest round-trip f64s: equal
/// text, equal bits).
fn bits(r: &AggregateCollisionResult) -> String {
    let mut v = serde_json::to_value(r).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v.to_string()
}

/// Step at whose progress report the checkpoint is copied (in the contact phase of KEY).
const COPY_AT: u64 = 3000;

const KEY: RunKey = RunKey {
    sample: 0,
    orientation: 0,
    velocity: 0,
};

/// Run KEY writing a checkpoint every 500 steps; the checkpoint as it was at `copy_at` steps
/// is copied to `copy` (the state a run killed there leaves behind).
fn run_copying(dir: &Path, copy_at: u64, copy: &Path) -> AggregateCollisionResult {
    let c = spec().collision(&KEY, false).unwrap();
    let ck = CollisionCheckpoint {
        path: dir.join("live.bin"),
        every: CheckpointEvery::Steps(500),
    };
    let mut progress = |p: &Progress| {
        if p.step == copy_at {
            std::fs::copy(&ck.path, copy).unwrap();
        }
    };
    aggregate_collision::run_resumable(&c, None, false, &mut progress, Some(&ck)).unwrap()
}

#[test]
fn a_collision_continued_from_its_checkpoint_has_the_uninterrupted_bits() {
    let c = spec().collision(&KEY, false).unwrap();
    let plain = aggregate_collision::run_checked(&c, None, false).unwrap();
    assert!(plain.inter_body_made > 0, "the bodies never touched");
    assert!(plain.steps > COPY_AT + 500, "{} steps", plain.steps);
    let dir = tempfile::tempdir().unwrap();
    // the checkpoint of COPY_AT - 500 (written before the progress call of COPY_AT): the
    // bodies are in contact then
    let mid = dir.path().join("mid.bin");
    let writing = run_copying(dir.path(), COPY_AT, &mid);
    assert_eq!(
        bits(&writing),
        bits(&plain),
        "writing checkpoints changed the run"
    );
    let ck = dustmd::experiment::run::checkpoint::Checkpoint::read(&mid).unwrap();
    assert_eq!(ck.step(), COPY_AT - 500);
    // continue from it: the run starts there, not at 0, and ends with the same bits
    let mut first = None;
    let mut progress = |p: &Progress| {
        first.get_or_insert(p.step);
    };
    let target = CollisionCheckpoint {
        path: mid.clone(),
        every: CheckpointEvery::Steps(500),
    };
    let resumed =
        aggregate_collision::run_resumable(&c, None, false, &mut progress, Some(&target)).unwrap();
    assert_eq!(
        first,
        Some(COPY_AT),
        "the run did not continue from its checkpoint"
    );
    assert_eq!(bits(&resumed), bits(&plain), "the continued run differs");
    assert!(resumed.channels.len() == plain.channels.len() && !plain.channels.is_empty());
}

#[test]
fn a_checkpoint_of_another_collision_is_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let mid = dir.path().join("mid.bin");
    run_copying(dir.path(), COPY_AT, &mid);
    // the same bodies at the other speed of the spec
    let other = spec()
        .collision(&RunKey { velocity: 1, ..KEY }, false)
        .unwrap();
    let target = CollisionCheckpoint {
        path: mid.clone(),
        every: CheckpointEvery::Steps(500),
    };
    let e = aggregate_collision::run_resumable(&other, None, false, &mut |_| {}, Some(&target))
        .unwrap_err()
        .to_string();
    assert!(e.contains("mid.bin"), "{e}");
    assert!(e.contains("initial particle state"), "{e}");
}

fn opts(resume: bool, every: Option<f64>) -> SweepOptions {
    SweepOptions {
        shard: None,
        resume,
        jobs: 1,
        strict: false,
        only: None,
        checkpoint_every_s: every,
    }
}

fn read(p: PathBuf) -> String {
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A sweep resumed with a run's checkpoint in `checkpoints/` continues that run (the
/// checkpoint written by the run itself, as a killed sweep leaves it) and logs the rows of the
/// uninterrupted sweep; the file is gone once the run is logged. Without --resume the
/// checkpoint is refused.
#[test]
fn a_resumed_sweep_continues_the_run_in_flight() {
    let spec = spec();
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    sweep::run(&spec, &full, &opts(false, None), &|_| {}).unwrap();
    let part = dir.path().join("part");
    std::fs::create_dir_all(part.join(sweep::CHECKPOINTS)).unwrap();
    let in_flight = part.join(sweep::CHECKPOINTS).join("s0-o0-v0.bin");
    run_copying(dir.path(), COPY_AT, &in_flight);
    let e = sweep::run(&spec, &part, &opts(false, Some(1e9)), &|_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("s0-o0-v0") && e.contains("--resume"), "{e}");
    sweep::run(&spec, &part, &opts(true, Some(1e9)), &|_| {}).unwrap();
    assert!(
        !in_flight.exists(),
        "the checkpoint of a logged run is kept"
    );
    assert_eq!(read(part.join("runs.csv")), read(full.join("runs.csv")));
    for key in ["s0-o0-v0", "s0-o0-v1"] {
        let f = format!("channels/{key}.csv");
        assert_eq!(read(part.join(&f)), read(full.join(&f)), "{f}");
    }
    assert!(sweep::in_flight_checkpoints(&part).unwrap().is_empty());
}
