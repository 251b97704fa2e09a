//! `run --checkpoint-every N` / `run --restart FILE`: a run continued from a checkpoint ends in
//! the same bits as the uninterrupted run (final state, summary, energy rows), for the Wada and
//! the LAMMPS-family models, a Thornton–Ning scene and the `separated` stop rule, with 1 and 2
//! threads; bad checkpoint files are refused naming the file.

mod common;

use dustmd::experiment::run::checkpoint::Checkpoint;
use dustmd::experiment::run::{run_scene, run_scene_checkpointed, Checkpoints, RunResult};
use dustmd::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::Command;

/// JKR equilibrium overlap of silica monomers of radius 0.6 µm (m).
const D0: f64 = 1.6626501481152636e-10;

/// An hcp ball of silica monomers (radius `rc`) at contact, one body per monomer with a
/// deterministic random velocity (±v_max/2 per component, m/s), so that contacts break and
/// form; a thin skin, so that the neighbour list is rebuilt during the run.
fn stirred_ball_scene(model: &str, rc: f64, v_max: f64, run: &str) -> String {
    let sites = common::hcp_ball(1.2e-6 - D0, rc);
    let mut s: u64 = 2024;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let mut bodies = String::new();
    for x in &sites {
        let v = [v_max * rnd(), v_max * rnd(), v_max * rnd()];
        let w = [1e6 * rnd(), 1e6 * rnd(), 1e6 * rnd()];
        bodies.push_str(&format!(
            "[[bodies]]\nmonomers = [[{:e}, {:e}, {:e}]]\nvelocity = [{:e}, {:e}, {:e}]\n\
             angular_velocity = [{:e}, {:e}, {:e}]\n",
            x[0], x[1], x[2], v[0], v[1], v[2], w[0], w[1], w[2]
        ));
    }
    format!("version = 1\n{model}\n{bodies}[run]\n{run}\n")
}

const SEIZINGER: &str = "preset = \"seizinger_silicate\"";
const LAMMPS: &str = "preset = \"lammps_silica\"";
/// Thornton–Ning (textbook) normal with the LAMMPS-family tangential slots.
const THORNTON_NING: &str = "preset = \"lammps_silica\"\n[model]\n\
    normal = { kind = \"thornton_ning\", yield_ratio = 0.01 }";

fn run_settings(steps: u64) -> String {
    format!("dt = \"auto\"\nsteps = {steps}\nskin = 2e-9\nenergy_every = 7")
}

/// Run `scene` in a pool of `threads` threads (parallel path when threads > 1).
fn run_in_pool(scene: &Scene, threads: usize, ck: Checkpoints<'_>) -> RunResult {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| run_scene_checkpointed(scene, threads > 1, None, None, ck))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// The summary as JSON without the wall time.
fn summary_json(r: &RunResult) -> serde_json::Value {
    let mut v = serde_json::to_value(&r.summary).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

/// energy.csv of a result, as written by `dustmd run`.
fn energy_csv(r: &RunResult, dir: &Path, name: &str) -> Vec<u8> {
    let p = dir.join(name);
    dustmd::output::write_csv(&p, &r.energy).unwrap();
    std::fs::read(p).unwrap()
}

fn assert_same_run(a: &RunResult, b: &RunResult, dir: &Path, what: &str) {
    common::assert_same_particles(&a.simulation, &b.simulation, what);
    let (sa, sb) = (&a.simulation, &b.simulation);
    assert_eq!(sa.dissipated, sb.dissipated, "{what}: dissipated");
    assert_eq!(sa.last, sb.last, "{what}: last evaluation");
    assert_eq!(
        common::bits(&sa.system.particles.force),
        common::bits(&sb.system.particles.force),
        "{what}: forces"
    );
    assert_eq!(summary_json(a), summary_json(b), "{what}: summary");
    assert!(!a.energy.is_empty());
    assert_eq!(
        energy_csv(a, dir, "a.csv"),
        energy_csv(b, dir, "b.csv"),
        "{what}: energy.csv"
    );
}

/// Uninterrupted run to `m` steps against a run that wrote a checkpoint at step `k` and one
/// restarted from it (`threads` for the first two, `restart_threads` for the restart).
/// Returns the checkpoint and the uninterrupted result.
fn check_restart(
    model: &str,
    rc: f64,
    v_max: f64,
    (k, m): (u64, u64),
    threads: usize,
    restart_threads: usize,
) -> (Checkpoint, RunResult) {
    assert!(k < m && 2 * k > m, "exactly one checkpoint, at step k");
    let text = stirred_ball_scene(model, rc, v_max, &run_settings(m));
    let scene = common::scene(&text, "stirred.toml");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("checkpoint.bin");
    let plain = run_in_pool(&scene, threads, Checkpoints::default());
    let writing = run_in_pool(
        &scene,
        threads,
        Checkpoints {
            every: Some((&file, k)),
            restart: None,
        },
    );
    // writing checkpoints does not change the run
    assert_same_run(&plain, &writing, dir.path(), "with and without checkpoints");
    let ck = Checkpoint::read(&file).unwrap();
    assert_eq!(ck.step(), k);
    let restarted = run_in_pool(
        &scene,
        restart_threads,
        Checkpoints {
            every: None,
            restart: Some(&file),
        },
    );
    if restart_threads > 1 {
        // the continued part ran on the parallel force path
        assert_eq!(
            restarted.simulation.force_buffers().owner_ranges(),
            restart_threads
        );
    }
    assert_same_run(
        &plain,
        &restarted,
        dir.path(),
        &format!("uninterrupted ({threads} threads) and restarted at step {k} ({restart_threads} threads)"),
    );
    (ck, plain)
}

/// The part after the checkpoint made and broke contacts and rebuilt the neighbour list.
fn assert_events_after(ck: &Checkpoint, r: &RunResult) {
    let (made, broken, builds) = ck.counters();
    let s = &r.summary;
    eprintln!(
        "{} particles; at step {}: made {made}, broken {broken}, builds {builds}; at step {}: made {}, broken {}, builds {}",
        s.particles,
        ck.step(),
        s.steps,
        s.contacts_made,
        s.contacts_broken,
        s.neighbor_builds
    );
    assert!(
        s.contacts_made > made,
        "no contact made after the checkpoint"
    );
    assert!(
        s.contacts_broken > broken,
        "no contact broken after the checkpoint"
    );
    assert!(
        s.neighbor_builds > builds,
        "no rebuild after the checkpoint"
    );
}

#[test]
fn wada_seizinger_aggregate_continues_bit_for_bit() {
    let (ck, r) = check_restart(SEIZINGER, 3.0e-6, 0.8, (130, 220), 1, 1);
    assert_events_after(&ck, &r);
    let d = r.simulation.dissipated;
    use dustmd::channel::Channel;
    assert!(
        d[Channel::Damping] > 0.0 && d[Channel::Sliding] > 0.0,
        "{d:?}"
    );
}

#[test]
fn a_restarted_run_writes_checkpoints_that_continue_bit_for_bit() {
    // checkpoint at 130; restart from it writing every 70 steps (at 140 and 210); restart
    // from that one to 220
    let text = stirred_ball_scene(SEIZINGER, 3.0e-6, 0.8, &run_settings(220));
    let scene = common::scene(&text, "stirred.toml");
    let dir = tempfile::tempdir().unwrap();
    let (first, second) = (dir.path().join("first.bin"), dir.path().join("second.bin"));
    let plain = run_in_pool(&scene, 1, Checkpoints::default());
    run_in_pool(
        &scene,
        1,
        Checkpoints {
            every: Some((&first, 130)),
            restart: None,
        },
    );
    let middle = run_in_pool(
        &scene,
        1,
        Checkpoints {
            every: Some((&second, 70)),
            restart: Some(&first),
        },
    );
    assert_same_run(&plain, &middle, dir.path(), "restarted at 130");
    assert_eq!(Checkpoint::read(&second).unwrap().step(), 210);
    let last = run_in_pool(
        &scene,
        1,
        Checkpoints {
            every: None,
            restart: Some(&second),
        },
    );
    assert_same_run(&plain, &last, dir.path(), "restarted at 130, then at 210");
}

#[test]
fn lammps_family_aggregate_continues_bit_for_bit() {
    let (ck, r) = check_restart(LAMMPS, 3.0e-6, 0.8, (130, 220), 1, 1);
    assert_events_after(&ck, &r);
    let h = &r.simulation.contacts.history;
    assert!(!h.sliding.is_empty() && !h.rolling.is_empty() && !h.twist.is_empty());
}

#[test]
fn thornton_ning_aggregate_continues_bit_for_bit() {
    let (ck, r) = check_restart(THORNTON_NING, 3.0e-6, 0.8, (130, 220), 1, 1);
    assert_events_after(&ck, &r);
    let h = &r.simulation.contacts.history;
    assert!(h.normal.iter().any(|s| s.yielded()), "no contact yielded");
}

#[test]
fn two_threads_continue_bit_for_bit_and_across_thread_counts() {
    // large enough for the parallel force path (> PARALLEL_MIN_CHUNKS chunks of pairs)
    let rc = 8.5e-6;
    let (ck, r) = check_restart(SEIZINGER, rc, 1.5, (80, 140), 2, 2);
    assert_events_after(&ck, &r);
    let need = dustmd::engine::forces::CHUNK * dustmd::engine::forces::PARALLEL_MIN_CHUNKS;
    assert!(
        r.simulation.contacts.len() >= need,
        "{} pairs: the parallel path must run",
        r.simulation.contacts.len()
    );
    assert_eq!(r.simulation.force_buffers().owner_ranges(), 2);
    // a checkpoint of a serial run, continued on 2 threads (and the reverse)
    check_restart(SEIZINGER, rc, 1.5, (80, 140), 1, 2);
    check_restart(SEIZINGER, rc, 1.5, (80, 140), 2, 1);
}

#[test]
fn the_separated_stop_rule_continues_inside_its_hold_window() {
    // two monomers bounce apart; the last checkpoint (every 37 steps) falls inside the
    // 100-step hold window, so the restart must carry the steps spent apart
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/scenes/headon_force.toml");
    let scene = Scene::from_file(&path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("checkpoint.bin");
    let plain = run_scene(&scene, false, None).unwrap();
    assert_eq!(plain.summary.stopped_by, "separated");
    let writing = run_in_pool(
        &scene,
        1,
        Checkpoints {
            every: Some((&file, 37)),
            restart: None,
        },
    );
    assert_same_run(&plain, &writing, dir.path(), "with and without checkpoints");
    let ck = Checkpoint::read(&file).unwrap();
    assert!(
        ck.apart_for() > 0 && ck.step() < plain.summary.steps,
        "checkpoint at step {} with {} steps apart; run ended at {}",
        ck.step(),
        ck.apart_for(),
        plain.summary.steps
    );
    let restarted = run_in_pool(
        &scene,
        1,
        Checkpoints {
            every: None,
            restart: Some(&file),
        },
    );
    assert_same_run(&plain, &restarted, dir.path(), "separated, restarted");
}

#[test]
fn a_checkpoint_restores_every_state_array_to_the_bit() {
    use dustmd::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
    use dustmd::experiment::run::checkpoint::{self, RunProgress, SceneIdentity};
    for model in [SEIZINGER, LAMMPS, THORNTON_NING] {
        let scene = common::scene(
            &stirred_ball_scene(model, 3.0e-6, 0.8, &run_settings(100)),
            "stirred.toml",
        );
        let fresh = || {
            Simulation::new(
                scene.build_system(),
                RunOptions {
                    dt: scene.time_step(),
                    skin: scene.run.skin,
                    backend: Backend::Serial,
                    kernel: KernelChoice::Specialized,
                },
            )
            .unwrap()
        };
        let mut a = fresh();
        let e0 = a.energy();
        let identity = SceneIdentity::new(&scene, &a.system, a.dt);
        for _ in 0..90 {
            a.step().unwrap();
        }
        let rows = vec![dustmd::experiment::run::EnergyRow::new(
            a.step,
            a.time,
            &a.energy(),
            a.last.active,
        )];
        let progress = RunProgress {
            energy_initial: e0,
            rows: std::borrow::Cow::Borrowed(&rows),
            max_tension: 1.5e-7,
            max_overlap: f64::NEG_INFINITY,
            apart_for: 3,
            extension: std::borrow::Cow::Borrowed(&[1, 2, 3]),
        };
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("checkpoint.bin");
        checkpoint::write(&file, "stirred.toml", &identity, &a, &progress).unwrap();
        let mut b = fresh();
        let back = Checkpoint::read(&file)
            .unwrap()
            .restore(&mut b, "stirred.toml", &identity, &e0)
            .unwrap();
        // every array as printed by Debug (shortest round-trip form: equal text, equal bits)
        let d = |x: &dyn std::fmt::Debug| format!("{x:?}");
        let (pa, pb) = (&a.system.particles, &b.system.particles);
        assert_eq!(d(pa), d(pb), "{model}: particles");
        let (ca, cb) = (&a.contacts, &b.contacts);
        assert!(ca.active.iter().any(|&x| x), "{model}: no live contact");
        assert_eq!(ca.i(), cb.i());
        assert_eq!(ca.j(), cb.j());
        assert_eq!(ca.active, cb.active);
        assert_eq!(d(&ca.spring_energy), d(&cb.spring_energy), "{model}");
        assert_eq!(d(&ca.solver_u), d(&cb.solver_u), "{model}: solver roots");
        assert_eq!(d(&ca.history), d(&cb.history), "{model}: history");
        assert_eq!((&ca.offsets, &ca.adjacency), (&cb.offsets, &cb.adjacency));
        assert_ne!(ca.generation(), cb.generation());
        let (na, nb) = (&a.neighbors, &b.neighbors);
        assert_eq!((&na.i, &na.j, na.builds), (&nb.i, &nb.j, nb.builds));
        assert_eq!(d(&na.reference()), d(&nb.reference()), "{model}: reference");
        assert_eq!(na.skin.to_bits(), nb.skin.to_bits());
        assert_eq!((a.step, a.time.to_bits()), (b.step, b.time.to_bits()));
        assert_eq!(d(&a.dissipated), d(&b.dissipated));
        // (`lane_contacts` says which kernel ran the last step: a diagnostic, not state, and
        // not kept by a checkpoint)
        let state = |t: &dustmd::engine::forces::StepTotals| dustmd::engine::forces::StepTotals {
            lane_contacts: 0,
            ..*t
        };
        assert_eq!(d(&state(&a.last)), d(&state(&b.last)));
        assert_eq!(
            (a.contacts_made, a.contacts_broken),
            (b.contacts_made, b.contacts_broken)
        );
        assert_eq!(d(&back), d(&progress), "{model}: run progress");
    }
}

// ------------------------------------------------------------------------- the CLI

fn dustmd(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dustmd"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(args: &[&str]) {
    let out = dustmd(args);
    assert!(
        out.status.success(),
        "dustmd {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// stderr of a run that must fail with exit code 2 and write nothing to `out`.
fn refused(args: &[&str], out: &Path) -> String {
    let o = dustmd(args);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(2), "dustmd {args:?}: {err}");
    assert!(
        !out.join("summary.json").exists() && !out.join("energy.csv").exists(),
        "dustmd {args:?} wrote results"
    );
    err
}

fn summary_file(dir: &Path) -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

struct CliRuns {
    _dir: tempfile::TempDir,
    scene: PathBuf,
    checkpoint: PathBuf,
    root: PathBuf,
}

/// A scene file, its uninterrupted run (out `a`) and a run writing a checkpoint at step 50
/// (out `b`, 80 steps).
fn cli_runs() -> CliRuns {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().to_path_buf();
    let scene = root.join("ball.toml");
    std::fs::write(
        &scene,
        stirred_ball_scene(SEIZINGER, 2.5e-6, 4.0, &run_settings(80)),
    )
    .unwrap();
    let s = scene.to_str().unwrap();
    let a = root.join("a");
    let b = root.join("b");
    ok(&["run", s, "--out", a.to_str().unwrap(), "--json"]);
    ok(&[
        "run",
        s,
        "--out",
        b.to_str().unwrap(),
        "--checkpoint-every",
        "50",
        "--json",
    ]);
    CliRuns {
        checkpoint: b.join("checkpoint.bin"),
        _dir: dir,
        scene,
        root,
    }
}

#[test]
fn cli_restart_writes_the_uninterrupted_summary_and_energy_csv() {
    let runs = cli_runs();
    let (a, b) = (runs.root.join("a"), runs.root.join("b"));
    assert!(runs.checkpoint.exists());
    for threads in ["1", "2"] {
        let c = runs.root.join(format!("c{threads}"));
        ok(&[
            "run",
            runs.scene.to_str().unwrap(),
            "--out",
            c.to_str().unwrap(),
            "--restart",
            runs.checkpoint.to_str().unwrap(),
            "--threads",
            threads,
            "--json",
        ]);
        for other in [&b, &c] {
            assert_eq!(summary_file(&a), summary_file(other), "{}", other.display());
            assert_eq!(
                std::fs::read(a.join("energy.csv")).unwrap(),
                std::fs::read(other.join("energy.csv")).unwrap(),
                "{}",
                other.display()
            );
        }
    }
    // the checkpoint file is the only extra file, and no temporary file is left
    let mut names: Vec<String> = std::fs::read_dir(&b)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["checkpoint.bin", "energy.csv", "summary.json"]);
}

#[test]
fn cli_refuses_bad_checkpoint_flags_and_files() {
    let runs = cli_runs();
    let scene = runs.scene.to_str().unwrap();
    let out = runs.root.join("refused");
    let out_s = out.to_str().unwrap();
    let good = std::fs::read(&runs.checkpoint).unwrap();

    let e = refused(
        &["run", scene, "--out", out_s, "--checkpoint-every", "0"],
        &out,
    );
    assert!(
        e.contains("--checkpoint-every 0") && e.contains(">= 1"),
        "{e}"
    );

    let check = |name: &str, bytes: &[u8], expect: &[&str]| {
        let f = runs.root.join(name);
        std::fs::write(&f, bytes).unwrap();
        let e = refused(
            &[
                "run",
                scene,
                "--out",
                out_s,
                "--restart",
                f.to_str().unwrap(),
            ],
            &out,
        );
        assert!(
            e.contains(f.to_str().unwrap()),
            "{name}: the file is not named: {e}"
        );
        for x in expect {
            assert!(e.contains(x), "{name}: `{x}` missing: {e}");
        }
    };
    let missing = runs.root.join("missing.bin");
    let e = refused(
        &[
            "run",
            scene,
            "--out",
            out_s,
            "--restart",
            missing.to_str().unwrap(),
        ],
        &out,
    );
    assert!(e.contains(missing.to_str().unwrap()), "{e}");

    check("empty.bin", b"", &["not a dustmd checkpoint"]);
    check("scene.bin", b"version = 1\n", &["not a dustmd checkpoint"]);
    check("truncated.bin", &good[..good.len() / 2], &["truncated"]);
    check("header_only.bin", &good[..16], &["truncated"]);
    let mut corrupt = good.clone();
    let mid = corrupt.len() / 2;
    corrupt[mid] ^= 0x10;
    check("corrupt.bin", &corrupt, &["checksum mismatch", "corrupt"]);
    let mut version = good.clone();
    version[8..12].copy_from_slice(&99u32.to_le_bytes());
    check(
        "version.bin",
        &version,
        &["format version 99", "reads versions 1 to 2"],
    );
    let mut longer = good.clone();
    longer.extend_from_slice(b"more");
    check("longer.bin", &longer, &["extra bytes"]);

    // another scene: other velocities, other run settings
    let text = std::fs::read_to_string(&runs.scene).unwrap();
    let other = runs.root.join("other.toml");
    let restart = runs.checkpoint.to_str().unwrap();
    let try_scene = |text: &str, expect: &str| {
        std::fs::write(&other, text).unwrap();
        let e = refused(
            &[
                "run",
                other.to_str().unwrap(),
                "--out",
                out_s,
                "--restart",
                restart,
            ],
            &out,
        );
        for x in [restart, expect, "ball.toml", "other.toml"] {
            assert!(e.contains(x), "`{x}` missing: {e}");
        }
    };
    let v = text.find("velocity = [").unwrap() + "velocity = [".len();
    let comma = v + text[v..].find(',').unwrap();
    try_scene(
        &format!("{}0.0{}", &text[..v], &text[comma..]),
        "the initial particle state",
    );
    let longer = text.replace("steps = 80", "steps = 81");
    try_scene(&longer, "the [run] settings");
    try_scene(&longer, "Steps(81)");
    try_scene(
        &text.replace(SEIZINGER, LAMMPS),
        "the material or contact model",
    );

    // a trajectory cannot be continued
    let e = refused(
        &[
            "run",
            scene,
            "--out",
            out_s,
            "--restart",
            restart,
            "--dump-every",
            "10",
        ],
        &out,
    );
    assert!(e.contains("--dump-every") && e.contains(restart), "{e}");
}
