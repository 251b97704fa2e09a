//! Live cross-checks: the harness writes a deck, the Debian `lmp`/`liggghts` runs it, the
//! parser reads it back, and the engine runs the same scene at the same dt.
//!
//! Tolerance (design.md, "Cross-code validation"): two-body cases at the same dt agree to
//! ≤ 1e-6 relative on v_out and the maximum tension. Both codes integrate with the same
//! velocity-Verlet order (`nve/sphere`), the same break rule and the same force law, so the
//! remaining difference is rounding (different JKR contact-radius solvers, COM sums).
//!
//! Without the codes these tests print "skipped: lmp not found" and pass, except in CI (env
//! `CI` set), where a missing code is a failure. Numbers: `cargo test --release --test
//! harness_live -- --nocapture`. `dustmd refs update` (every case, run from the crate root)
//! re-records the parser fixtures in tests/fixtures/harness/ with the live codes; the reference
//! cases themselves are in tests/crosscheck.rs.

mod common;

use common::have;
use dustmd::engine::observe::centre_of_mass;
use dustmd::engine::simulation::{Backend, RunOptions as SimOptions, Simulation};
use dustmd::experiment::collide::{collide, MonomerCollision};
use dustmd::experiment::run::run_scene;
use dustmd::harness::lammps::{write_lammps_deck, LammpsDeckOptions};
use dustmd::harness::liggghts::{write_liggghts_deck, LiggghtsDeckOptions, ThorntonNingDeckParams};
use dustmd::harness::parse::Observables;
use dustmd::harness::run::{Code, CodeRun, RunOptions};
use dustmd::harness::units;
use dustmd::scene::Scene;
use std::path::PathBuf;

/// Design tolerance of two-body cases at equal dt.
const TWO_BODY_TOL: f64 = 1e-6;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

fn report_version(run: &CodeRun) {
    println!("{}: {}", run.code.name(), run.version.note);
    assert!(
        !run.version.banner.is_empty(),
        "no version banner in the {} output",
        run.code.name()
    );
}

/// Engine COM velocity of body 0 at every step listed, by stepping the scene's system.
fn engine_body0_vx_at(scene: &Scene, steps: &[u64]) -> Vec<f64> {
    let mut sim = Simulation::new(
        scene.build_system(),
        SimOptions {
            skin: scene.run.skin,
            ..SimOptions::new(scene.time_step(), Backend::Serial)
        },
    )
    .unwrap();
    let members: Vec<usize> = (0..sim.system.particles.len())
        .filter(|&k| sim.system.particles.body[k] == 0)
        .collect();
    let mut out = vec![];
    for &s in steps {
        while sim.step < s {
            sim.step().unwrap();
        }
        out.push(centre_of_mass(&sim.system.particles, &members).2.x);
    }
    out
}

#[test]
fn jkr_headon_matches_lammps_at_the_same_dt() {
    if !have(Code::Lammps) {
        return;
    }
    let path = root().join("reference_inputs/scenes/headon_force.toml");
    let scene = Scene::from_file(&path).unwrap();
    let deck = write_lammps_deck(&scene, &LammpsDeckOptions::named("headon_force")).unwrap();
    let (run, out) = deck.run(&RunOptions::default()).unwrap();
    report_version(&run);
    let lmp: Observables = out.observables().unwrap();

    let eng = run_scene(&scene, false, None).unwrap().summary;
    let dv = eng.bodies[0].com_velocity - eng.bodies[1].com_velocity;
    let eng_vout = dv.norm();
    let eng_tension = eng.max_tensile_force;
    let v_in = (scene.bodies[0].velocity - scene.bodies[1].velocity).norm();

    let lmp_vout = lmp.v_out.unwrap();
    let lmp_tension = lmp.max_tensile_force.unwrap();
    println!(
        "two silica monomers, JKR detach = force, no damping, v = {v_in} m/s, dt = {:e} s",
        deck.dt
    );
    println!(
        "  v_out        engine {eng_vout:.17e}  lmp {lmp_vout:.17e}  rel {:.2e}",
        rel(eng_vout, lmp_vout)
    );
    println!(
        "  max tension  engine {eng_tension:.17e}  lmp {lmp_tension:.17e}  rel {:.2e}",
        rel(eng_tension, lmp_tension)
    );
    println!(
        "  max overlap  engine {:.17e}  lmp {:.17e}  rel {:.2e}",
        eng.max_overlap,
        lmp.max_overlap.unwrap(),
        rel(eng.max_overlap, lmp.max_overlap.unwrap())
    );
    assert!(
        lmp.rebound_velocity.unwrap() > 0.0,
        "the pair must bounce at 0.1 m/s > v_stick"
    );
    assert!(rel(eng_vout, lmp_vout) <= TWO_BODY_TOL);
    assert!(rel(eng_tension, lmp_tension) <= TWO_BODY_TOL);
    assert!(lmp.maxima_every_step);

    // COM velocity of body 0 over time, at every printed row
    let steps: Vec<u64> = out
        .column("step")
        .unwrap()
        .iter()
        .map(|&s| s as u64)
        .collect();
    let eng_vx = engine_body0_vx_at(&scene, &steps);
    let lmp_vx = out.column("b1_vx").unwrap();
    let worst = eng_vx
        .iter()
        .zip(&lmp_vx)
        .map(|(a, b)| (a - b).abs() / (0.5 * v_in))
        .fold(0.0, f64::max);
    println!(
        "  body 0 COM vx over {} rows: worst |engine - lmp| / (v/2) = {worst:.2e}",
        steps.len()
    );
    assert!(worst <= TWO_BODY_TOL);

    // dustmd collide at the same dt and gap (its own placement of the pair)
    let mut c = MonomerCollision::new(scene.model, v_in);
    c.dt = Some(deck.dt);
    c.gap = 2e-10;
    let col = collide(&c).unwrap();
    println!(
        "  collide      v_out {:.17e} (rel {:.2e}), max tension {:.17e} (rel {:.2e})",
        col.v_out,
        rel(col.v_out, lmp_vout),
        col.max_tensile_force,
        rel(col.max_tensile_force, lmp_tension)
    );
    assert!(rel(col.v_out, lmp_vout) <= TWO_BODY_TOL);
    assert!(rel(col.max_tensile_force, lmp_tension) <= TWO_BODY_TOL);
}

#[test]
fn hertz_headon_matches_liggghts_at_the_same_dt() {
    if !have(Code::Liggghts) {
        return;
    }
    let scene =
        Scene::from_file(&root().join("tests/fixtures/decks/scenes/liggghts_headon.toml")).unwrap();
    let deck = write_liggghts_deck(&scene, &LiggghtsDeckOptions::named("hertz_headon")).unwrap();
    let (run, out) = deck.run(&RunOptions::default()).unwrap();
    report_version(&run);
    let lig = out.observables().unwrap();
    let eng = run_scene(&scene, false, None).unwrap().summary;
    let eng_vout = (eng.bodies[0].com_velocity - eng.bodies[1].com_velocity).norm();
    let (v, o) = (lig.v_out.unwrap(), lig.max_overlap.unwrap());
    println!(
        "two silica monomers, Hertz, no damping, v = 1 m/s, dt = {:e} s",
        deck.dt
    );
    println!(
        "  v_out        engine {eng_vout:.17e}  liggghts {v:.17e}  rel {:.2e}",
        rel(eng_vout, v)
    );
    println!(
        "  max overlap  engine {:.17e}  liggghts {o:.17e}  rel {:.2e}",
        eng.max_overlap,
        rel(eng.max_overlap, o)
    );
    assert!(
        lig.maxima_every_step,
        "default print interval is every step for 3000 steps"
    );
    assert!(rel(eng_vout, v) <= TWO_BODY_TOL);
    assert!(rel(eng.max_overlap, o) <= TWO_BODY_TOL);
}

fn tn_scene(v: f64) -> Scene {
    let text = common::two_monomer_scene(
        "normal = { kind = \"hertz\" }",
        v,
        2e-10,
        "dt = 2e-12\nsteps = 4000",
    );
    common::scene(&text, "tn_headon.toml")
}

#[test]
fn thornton_ning_deck_runs_and_dissipates_above_the_yield_velocity() {
    if !have(Code::Liggghts) {
        return;
    }
    // ratio 0.03 and no adhesion: p_y = 1.06 GPa, v_y = 0.72 m/s (physics.md §6); hit at 2 m/s
    let mut o = LiggghtsDeckOptions::named("tn");
    o.print_every = Some(1);
    o.thornton_ning = Some(ThorntonNingDeckParams {
        yield_ratio: 0.03,
        surface_energy_gamma: 0.0,
        restitution_dummy: 0.9,
        friction_dummy: 0.0,
    });
    let v = 2.0;
    let deck = write_liggghts_deck(&tn_scene(v), &o).unwrap();
    let (run, out) = deck.run(&RunOptions::default()).unwrap();
    report_version(&run);
    let obs = out.observables().unwrap();
    let e = obs.rebound_velocity.unwrap() / v;
    // textbook closed form (physics.md §6) at q = v_y/v, p_y from the LIGGGHTS yield rule
    let m = dustmd::material::Material::SILICA;
    let pp = dustmd::material::PairProperties::same(&m);
    let py = units::thornton_ning_yield_pressure(
        0.03,
        m.radius,
        pp.reduced_radius,
        pp.effective_modulus,
        0.0,
    );
    let v_y = units::thornton_ning_yield_velocity(
        py,
        pp.reduced_radius,
        pp.effective_modulus,
        pp.reduced_mass,
    );
    let q: f64 = v_y / v;
    let e_tn = ((6.0 * 3f64.sqrt() / 5.0) * (1.0 - q * q / 6.0)).sqrt()
        * (q / (q + 2.0 * (6.0 / 5.0 - q * q / 5.0).sqrt())).powf(0.25);
    println!(
        "LIGGGHTS thornton_ning, ratio 0.03, w = 0 (p_y = {py:.4e} Pa, v_y = {v_y:.4} m/s), v = {v} m/s: e = {e:.6}, textbook {e_tn:.6}, ratio {:.4}",
        e / e_tn
    );
    assert!(
        e > 0.0 && e < 1.0,
        "plastic impact must rebound with 0 < e < 1, got {e}"
    );
}

#[test]
fn snapshot_decks_run_in_their_codes() {
    let fixtures = root().join("tests/fixtures/decks");
    for (dir, code, input) in [
        ("lammps/lammps_family", Code::Lammps, "in.lammps_family"),
        ("lammps/hertz_sds", Code::Lammps, "in.hertz_sds"),
        ("liggghts/tn_headon", Code::Liggghts, "in.tn_headon"),
    ] {
        if !have(code) {
            continue;
        }
        let d = fixtures.join(dir);
        let files: Vec<(String, String)> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().path())
            .map(|p| {
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read_to_string(&p).unwrap(),
                )
            })
            .collect();
        let name = input.trim_start_matches("in.");
        let out_file = format!("{name}.out");
        let run = dustmd::harness::run::run_code(
            code,
            &files,
            input,
            &[&out_file],
            &RunOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{dir}: {e}"));
        let out = dustmd::harness::parse::DeckOutput::read(&run.dir.join(&out_file)).unwrap();
        let obs = out.observables().unwrap();
        println!(
            "{dir}: {} steps in {:.2} s, {} bodies",
            obs.steps,
            run.wall_time.as_secs_f64(),
            obs.bodies.len()
        );
        assert!(obs.steps > 0);
    }
}

/// `dustmd bench --vs-lammps` end to end on a few steps: both codes run the scene from the one
/// data file and every rate is a positive finite number (the timings themselves are the
/// benchmark's business, not a test's).
#[test]
fn bench_vs_lammps_runs_both_codes_from_one_data_file() {
    if !have(Code::Lammps) {
        return;
    }
    let r = dustmd::harness::bench::vs_lammps(20, 1, &mut |_| {}).unwrap();
    assert!(r.monomers > 2000 && r.contacts > 8000, "{r:?}");
    for x in [
        r.dustmd_1_thread,
        r.lammps_serial,
        r.dustmd_1_thread_unbooked,
        r.dustmd_2_threads,
        r.ceiling_two_runs,
    ] {
        assert!(x.is_finite() && x > 0.0, "{r:?}");
    }
    assert!(r.lammps_version.contains("LAMMPS"), "{r:?}");
}
