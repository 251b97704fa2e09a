//! Deck snapshots: the committed decks under tests/fixtures/decks/ are reproduced byte for
//! byte by the writers (regenerate with `DUSTMD_UPDATE_SNAPSHOTS=1 cargo test --release --test
//! harness_decks` after a deliberate change, and review the diff). Plus the refusals: a scene
//! the code cannot express is an error naming the slot.

use dustmd::harness::lammps::{write_lammps_deck, LammpsDeckOptions};
use dustmd::harness::liggghts::{write_liggghts_deck, LiggghtsDeckOptions, ThorntonNingDeckParams};
use dustmd::scene::Scene;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The snapshot cases: (directory under tests/fixtures/decks, scene, code, TN params).
pub fn cases() -> Vec<(
    &'static str,
    PathBuf,
    &'static str,
    Option<ThorntonNingDeckParams>,
)> {
    let s = root().join("tests/fixtures/decks/scenes");
    vec![
        (
            "lammps/headon_force",
            root().join("reference_inputs/scenes/headon_force.toml"),
            "lammps",
            None,
        ),
        (
            "lammps/lammps_family",
            s.join("lammps_family.toml"),
            "lammps",
            None,
        ),
        ("lammps/hertz_sds", s.join("hertz_sds.toml"), "lammps", None),
        (
            "liggghts/hertz_headon",
            s.join("liggghts_headon.toml"),
            "liggghts",
            None,
        ),
        (
            "liggghts/tn_headon",
            s.join("liggghts_headon.toml"),
            "liggghts",
            Some(ThorntonNingDeckParams {
                yield_ratio: 0.05,
                surface_energy_gamma: 0.020,
                restitution_dummy: 0.9,
                friction_dummy: 0.0,
            }),
        ),
    ]
}

fn files(
    scene: &Path,
    code: &str,
    name: &str,
    tn: Option<ThorntonNingDeckParams>,
) -> Vec<(String, String)> {
    let sc = Scene::from_file(scene).unwrap_or_else(|e| panic!("{e}"));
    match code {
        "lammps" => write_lammps_deck(&sc, &LammpsDeckOptions::named(name))
            .unwrap()
            .files(),
        _ => {
            let mut o = LiggghtsDeckOptions::named(name);
            o.thornton_ning = tn;
            write_liggghts_deck(&sc, &o).unwrap().files()
        }
    }
}

#[test]
fn writers_reproduce_the_committed_decks_byte_for_byte() {
    let update = std::env::var_os("DUSTMD_UPDATE_SNAPSHOTS").is_some();
    for (dir, scene, code, tn) in cases() {
        let name = Path::new(dir).file_name().unwrap().to_str().unwrap();
        let out = root().join("tests/fixtures/decks").join(dir);
        for (file, text) in files(&scene, code, name, tn) {
            let path = out.join(&file);
            if update {
                std::fs::create_dir_all(&out).unwrap();
                std::fs::write(&path, &text).unwrap();
                continue;
            }
            let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| {
                panic!(
                    "{}: {e} (DUSTMD_UPDATE_SNAPSHOTS=1 writes it)",
                    path.display()
                )
            });
            if committed != text {
                let line = committed
                    .lines()
                    .zip(text.lines())
                    .position(|(a, b)| a != b)
                    .map(|k| k + 1)
                    .unwrap_or(committed.lines().count().min(text.lines().count()) + 1);
                panic!(
                    "{} differs from the writer's output from line {line}:\n  committed: {:?}\n  written:   {:?}",
                    path.display(),
                    committed.lines().nth(line - 1),
                    text.lines().nth(line - 1)
                );
            }
        }
    }
}

#[test]
fn the_committed_decks_carry_the_workarounds() {
    let d = root().join("tests/fixtures/decks");
    let read = |p: &str| std::fs::read_to_string(d.join(p)).unwrap();
    let headon = read("lammps/headon_force/in.headon_force");
    for needle in [
        "units           si",
        "atom_modify     map array sort 0 0.0",
        "newton          off",
        "comm_modify     vel yes",
        "neigh_modify    delay 0 every 1 check yes",
        "timestep        2e-12",
        "run             200000",
        "tangential linear_history 0.0 0.0 0.0",
        "pair_coeff      1 2 jkr",
        "fx[1]",
    ] {
        assert!(headon.contains(needle), "in.headon_force lacks `{needle}`");
    }
    assert!(!headon.contains("linear_nohistory jkr") && !headon.contains("pair/local"));
    assert!(
        !headon.contains("rolling") && !headon.contains("twisting"),
        "effects the scene does not enable"
    );
    let fam = read("lammps/lammps_family/in.lammps_family");
    for needle in [
        "damping viscoelastic tangential mindlin NULL 0.5 0.5 rolling sds 0.754 0 0.00533 twisting marshall",
        "pair_coeff      2 3 ",
        "fix             move_b3 b3 move linear 0 -0.1 0 units box",
        "group           integrated type 1 2",
    ] {
        assert!(fam.contains(needle), "in.lammps_family lacks `{needle}`");
    }
    let tn = read("liggghts/tn_headon/in.tn_headon");
    for needle in [
        "hard_particles  yes",
        "communicate     single vel yes",
        "surfaceEnergy peratomtypepair 2 0.04 0.04 0.04 0.04",
        "coefficientYieldRatio peratomtype 0.05 0.05",
        "coefficientRestitution peratomtypepair 2 0.9",
        "coefficientFriction peratomtypepair 2 0 0 0 0",
        "model thornton_ning",
    ] {
        assert!(tn.contains(needle), "in.tn_headon lacks `{needle}`");
    }
}

fn scene_text(model: &str, extra_body: &str) -> String {
    format!(
        "version = 1\n[model]\n{model}\n[[bodies]]\nmonomers = [[-0.6001e-6, 0, 0]]\nvelocity = [0.05, 0, 0]\n{extra_body}\
         [[bodies]]\nmonomers = [[0.6001e-6, 0, 0]]\n[run]\ndt = 2e-12\nsteps = 10\n"
    )
}

fn lammps_err(text: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, text).unwrap();
    let sc = Scene::from_file(&p).unwrap();
    write_lammps_deck(&sc, &LammpsDeckOptions::named("x"))
        .unwrap_err()
        .to_string()
}

fn liggghts_err(text: &str, tn: Option<ThorntonNingDeckParams>) -> String {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, text).unwrap();
    let sc = Scene::from_file(&p).unwrap();
    let mut o = LiggghtsDeckOptions::named("x");
    o.thornton_ning = tn;
    write_liggghts_deck(&sc, &o).unwrap_err().to_string()
}

#[test]
fn lammps_refuses_what_it_cannot_express_naming_the_slot() {
    let jkr = "normal = { kind = \"jkr\", detach = \"force\" }";
    let cases = [
        (
            "normal = { kind = \"jkr\", detach = \"displacement\" }".to_string(),
            "`model.normal.detach`",
        ),
        (
            format!("{jkr}\nsliding = {{ kind = \"wada\" }}"),
            "`model.sliding`",
        ),
        (
            format!("{jkr}\nrolling = {{ kind = \"wada\", modifier = 8.0 }}"),
            "`model.rolling`",
        ),
        (
            format!("{jkr}\ntwisting = {{ kind = \"wada\" }}"),
            "`model.twisting`",
        ),
    ];
    for (model, slot) in cases {
        let e = lammps_err(&scene_text(&model, ""));
        assert!(
            e.contains(slot) && e.contains("bad.toml") && e.contains("LAMMPS"),
            "{e}"
        );
    }
    let e = lammps_err(&scene_text(jkr, "").replace(
        "steps = 10",
        "steps = 10
skin = 1e-10",
    ));
    assert!(e.contains("`run.skin`") && e.contains("pull-off"), "{e}");
}

#[test]
fn liggghts_refuses_what_it_cannot_express_naming_the_slot() {
    let tn = ThorntonNingDeckParams {
        yield_ratio: 0.05,
        surface_energy_gamma: 0.02,
        restitution_dummy: 0.9,
        friction_dummy: 0.0,
    };
    let hertz = "normal = { kind = \"hertz\" }";
    let cases = [
        (
            scene_text("normal = { kind = \"jkr\", detach = \"force\" }", ""),
            None,
            "`model.normal`",
        ),
        (
            scene_text(
                &format!("{hertz}\ndamping = {{ kind = \"constant\", coefficient = 1e-6 }}"),
                "",
            ),
            None,
            "`model.damping`",
        ),
        (
            scene_text(
                &format!("{hertz}\nsliding = {{ kind = \"mindlin\", friction = 0.5 }}"),
                "",
            ),
            Some(tn),
            "`model.sliding`",
        ),
        (
            scene_text(&format!("{hertz}\nrolling = {{ kind = \"wada\" }}"), ""),
            None,
            "`model.rolling`",
        ),
        (
            // 0.9 nm overlap (touching exactly, or below 6e-12 m, is a contact just made)
            scene_text(hertz, "").replace("0.6001e-6, 0, 0]]\n[run]", "0.599e-6, 0, 0]]\n[run]"),
            Some(tn),
            "start in contact",
        ),
        (
            scene_text(hertz, ""),
            Some(ThorntonNingDeckParams {
                yield_ratio: 1.5,
                ..tn
            }),
            "0 <= coefficientYieldRatio <= 1",
        ),
        (
            scene_text(hertz, ""),
            Some(ThorntonNingDeckParams {
                restitution_dummy: 0.0,
                ..tn
            }),
            "0.05 < coefficientRestitution",
        ),
        (
            scene_text(hertz, ""),
            Some(ThorntonNingDeckParams {
                friction_dummy: 0.5,
                ..tn
            }),
            "friction_dummy",
        ),
        (
            scene_text(hertz, ""),
            Some(ThorntonNingDeckParams {
                yield_ratio: 1e-4,
                ..tn
            }),
            "non-positive yield stress",
        ),
    ];
    for (text, tn, what) in cases {
        let e = liggghts_err(&text, tn);
        assert!(e.contains(what), "{what}: {e}");
    }
}

#[test]
fn decks_cli_writes_both_files_and_teaches_in_help() {
    let dir = tempfile::tempdir().unwrap();
    let bin = env!("CARGO_BIN_EXE_dustmd");
    let out = std::process::Command::new(bin)
        .args([
            "decks",
            "reference_inputs/scenes/headon_force.toml",
            "--code",
            "lammps",
            "--out",
        ])
        .arg(dir.path())
        .current_dir(root())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let input = std::fs::read_to_string(dir.path().join("in.headon_force")).unwrap();
    let committed = std::fs::read_to_string(
        root().join("tests/fixtures/decks/lammps/headon_force/in.headon_force"),
    )
    .unwrap();
    assert_eq!(input, committed);
    assert!(dir.path().join("headon_force.data").is_file());
    let help = std::process::Command::new(bin)
        .args(["decks", "--help"])
        .output()
        .unwrap();
    let h = String::from_utf8_lossy(&help.stdout);
    for needle in [
        "--code",
        "lammps",
        "liggghts",
        "--out",
        "in.NAME",
        "NAME.data",
        "--tn-yield-ratio",
        "refused",
    ] {
        assert!(h.contains(needle), "decks --help lacks `{needle}`:\n{h}");
    }
    // a refusal exits 2 and names the slot
    let bad = std::process::Command::new(bin)
        .args([
            "decks",
            "reference_inputs/scenes/headon_force.toml",
            "--code",
            "liggghts",
            "--out",
        ])
        .arg(dir.path())
        .current_dir(root())
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("`model.normal`"));
}

/// Issue 12: the LIGGGHTS-only slots are refused by the LAMMPS writer, and the LIGGGHTS writer
/// refuses what LIGGGHTS 3.8 cannot express (naming the slot), and maps the family's slots.
#[test]
fn liggghts_family_slots_are_mapped_or_refused_naming_the_slot() {
    let sjkr =
        "normal = { kind = \"hertz\", cohesion = \"sjkr\", cohesion_energy_density = 2.864e8 }";
    let hertz = "normal = { kind = \"hertz\" }";
    for (model, slot) in [
        (sjkr.to_string(), "`model.normal.cohesion`"),
        (
            format!("{hertz}\nsliding = {{ kind = \"history\", friction = 0.5 }}"),
            "`model.sliding`",
        ),
        (
            format!("{hertz}\nrolling = {{ kind = \"epsd2\", friction = 0.1 }}"),
            "`model.rolling`",
        ),
    ] {
        let e = lammps_err(&scene_text(&model, ""));
        assert!(e.contains(slot) && e.contains("LIGGGHTS deck"), "{e}");
    }
    let tn = ThorntonNingDeckParams {
        yield_ratio: 0.05,
        surface_energy_gamma: 0.02,
        restitution_dummy: 0.9,
        friction_dummy: 0.0,
    };
    for (model, tn, what) in [
        (
            format!("{hertz}\nrolling = {{ kind = \"sds\", stiffness = 1.0, friction = 0.1 }}"),
            None,
            "`model.rolling`",
        ),
        (
            format!("{hertz}\nrolling = {{ kind = \"wada\" }}"),
            None,
            "`model.rolling`",
        ),
        (
            format!("{hertz}\nsliding = {{ kind = \"mindlin\", friction = 0.5 }}"),
            None,
            "no `tangential mindlin`",
        ),
        (sjkr.to_string(), Some(tn), "counts the adhesion twice"),
    ] {
        let e = liggghts_err(&scene_text(&model, ""), tn);
        assert!(e.contains(what), "{what}: {e}");
    }
    // the mapping: keyword order model, tangential, cohesion, rolling_friction; cdf 1.01
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ok.toml");
    let model = format!(
        "{sjkr}\nsliding = {{ kind = \"history\", friction = 0.5 }}\nrolling = {{ kind = \"epsd2\", friction = 0.1 }}"
    );
    std::fs::write(&p, scene_text(&model, "")).unwrap();
    let sc = Scene::from_file(&p).unwrap();
    let d = write_liggghts_deck(&sc, &LiggghtsDeckOptions::named("x")).unwrap();
    for line in [
        "pair_style      gran model hertz tangential history cohesion sjkr rolling_friction epsd2",
        "coefficientFriction peratomtypepair 2 0.5 0.5 0.5 0.5",
        "cohesionEnergyDensity peratomtypepair 2 2.864e8 2.864e8 2.864e8 2.864e8",
        "coefficientRollingFriction peratomtypepair 2 0.1 0.1 0.1 0.1",
        "coefficientRestitution peratomtypepair 2 1 1 1 1",
        "neigh_modify    delay 0 contact_distance_factor 1.01",
    ] {
        assert!(d.input.contains(line), "missing `{line}` in:\n{}", d.input);
    }
}

/// hertz (+ sjkr) depends on the overlap alone, so a LIGGGHTS deck may start in contact (the
/// aggregates of `agg_liggghts` do); `final_dump` writes the final state in the LAMMPS deck's
/// columns with one whole-line C format (this build has no `format float`).
#[test]
fn liggghts_hertz_deck_may_start_in_contact_and_dumps_the_final_state() {
    let hertz =
        "normal = { kind = \"hertz\", cohesion = \"sjkr\", cohesion_energy_density = 2.86e8 }";
    let text =
        scene_text(hertz, "").replace("0.6001e-6, 0, 0]]\n[run]", "0.5999e-6, 0, 0]]\n[run]");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("touching.toml");
    std::fs::write(&p, text).unwrap();
    let sc = Scene::from_file(&p).unwrap();
    let mut o = LiggghtsDeckOptions::named("x");
    o.final_dump = true;
    let d = write_liggghts_deck(&sc, &o).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(d.dump_file.as_deref(), Some("x.dump"));
    let line = d
        .input
        .lines()
        .find(|l| l.starts_with("write_dump"))
        .expect("a write_dump line");
    assert!(
        line.contains(dustmd::harness::lammps::FINAL_DUMP_COLUMNS)
            && line.contains(&format!("\"%d %d{}\"", " %.17g".repeat(9))),
        "{line}"
    );
}

/// A load–unload cycle: `reverse_motion_at = n` runs n steps, redefines each prescribed body's
/// `fix move` with the opposite velocity, and runs the rest (both writers).
#[test]
fn decks_reverse_the_prescribed_motion_after_n_steps() {
    let text = "version = 1\n[model]\nnormal = { kind = \"thornton_ning\", variant = \"liggghts\", yield_ratio = 0.03 }\n\
         [[bodies]]\nmonomers = [[0, 0, 0]]\nmotion = { velocity = [0, 0, 0] }\n\
         [[bodies]]\nmonomers = [[1.2002e-6, 0, 0]]\nmotion = { velocity = [-0.01, 0, 0] }\n[run]\ndt = 1e-10\nsteps = 700\n";
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cycle.toml");
    std::fs::write(&p, text).unwrap();
    let sc = Scene::from_file(&p).unwrap();
    let mut lig = LiggghtsDeckOptions::named("x");
    lig.reverse_motion_at = Some(300);
    let mut sc_lmp = sc.clone();
    sc_lmp.model.normal = dustmd::contact::Normal::Jkr(dustmd::contact::JkrNormal {
        detach: dustmd::contact::Detach::Force,
    });
    let mut lmp = LammpsDeckOptions::named("x");
    lmp.reverse_motion_at = Some(300);
    for input in [
        write_liggghts_deck(&sc, &lig).unwrap().input,
        write_lammps_deck(&sc_lmp, &lmp).unwrap().input,
    ] {
        let runs: Vec<&str> = input.lines().filter(|l| l.starts_with("run ")).collect();
        assert_eq!(runs.len(), 2, "{input}");
        assert!(
            runs[0].ends_with(" 300") && runs[1].ends_with(" 400"),
            "{runs:?}"
        );
        let i = input
            .find("unfix           move_b2")
            .expect("unfix of the moving body");
        assert!(
            input[i..].contains("fix             move_b2 b2 move linear 0.01 0 0 units box"),
            "{input}"
        );
        assert!(
            input.contains("fix             move_b1 b1 move linear 0 0 0 units box   # reversed"),
            "a body at rest stays at rest, written without -0: {input}"
        );
    }
}

/// A thornton_ning pair may start with a contact just made (overlap below
/// `TN_TOUCH_OVERLAP` r, as the lattice contacts of `agg_liggghts_tn`), not deeper in contact.
#[test]
fn thornton_ning_may_start_with_a_contact_just_made() {
    let tn = ThorntonNingDeckParams {
        yield_ratio: 0.05,
        surface_energy_gamma: 0.02,
        restitution_dummy: 0.9,
        friction_dummy: 0.0,
    };
    let hertz = "normal = { kind = \"hertz\" }";
    // silica, r = 0.6 µm: the limit is 6e-12 m
    let limit = dustmd::harness::liggghts::TN_TOUCH_OVERLAP * 0.6e-6;
    assert!((limit - 6e-12).abs() < 1e-20, "{limit}");
    let at = |overlap: f64| {
        scene_text(hertz, "")
            .replace("[[-0.6001e-6, 0, 0]]", "[[0, 0, 0]]")
            .replace(
                "[[0.6001e-6, 0, 0]]",
                &format!("[[{:e}, 0, 0]]", 1.2e-6 - overlap),
            )
    };
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("touch.toml");
    std::fs::write(&p, at(1e-12)).unwrap();
    let sc = Scene::from_file(&p).unwrap();
    let mut o = LiggghtsDeckOptions::named("x");
    o.thornton_ning = Some(tn);
    write_liggghts_deck(&sc, &o).unwrap();
    let e = liggghts_err(&at(2e-11), Some(tn));
    assert!(
        e.contains("start in contact") && e.contains("6e-12 m"),
        "{e}"
    );
}
