//! Bad scene files: one fixture per error class, each message names file, key and valid range.

use dustmd::scene::Scene;
use std::path::PathBuf;

fn err(name: &str) -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bad_scenes")
        .join(name);
    match Scene::from_file(&p) {
        Ok(_) => panic!("{name} was accepted"),
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains(name), "message does not name the file: {m}");
            m
        }
    }
}

fn has(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "`{p}` missing from: {msg}");
    }
}

#[test]
fn every_error_class_has_a_clear_message() {
    let cases: &[(&str, &[&str])] = &[
        ("not_toml.toml", &["not valid TOML"]),
        (
            "missing_version.toml",
            &["`version`", "missing", "version = 1"],
        ),
        (
            "wrong_version.toml",
            &["`version`", "unsupported version 2", "version = 1"],
        ),
        (
            "unknown_top_key.toml",
            &["`colour`", "unknown key", "material, model, bodies, run"],
        ),
        (
            "unknown_slot_key.toml",
            &["`model.normal.stickiness`", "unknown key", "kind, detach"],
        ),
        (
            "unknown_kind.toml",
            &["`model.normal.kind`", "unknown kind `dmt`", "jkr, hertz"],
        ),
        (
            "bad_detach.toml",
            &[
                "`model.normal.detach`",
                "sometimes",
                "\"displacement\"",
                "\"force\"",
            ],
        ),
        (
            "negative_dt.toml",
            &["`run.dt`", "-1e-11 is out of range", "> 0 s"],
        ),
        (
            "wrong_type.toml",
            &["`material.radius`", "expected a number, found string"],
        ),
        (
            "out_of_range_material.toml",
            &["`material.poisson_ratio`", "7e-1", "-1 < nu < 0.5"],
        ),
        (
            "unknown_preset.toml",
            &["`material`", "unknown preset `cheese`", "silica"],
        ),
        (
            "missing_bodies.toml",
            &["`bodies`", "missing", "[[bodies]]"],
        ),
        (
            "missing_stop.toml",
            &["`run`", "no stop condition", "steps, duration"],
        ),
        ("two_stops.toml", &["`run`", "more than one stop condition"]),
        (
            "bad_vector.toml",
            &[
                "`bodies[0].monomers[0]`",
                "expected [x, y, z]",
                "3 finite numbers",
            ],
        ),
        (
            "eta_and_t_vis.toml",
            &["`model.damping`", "exactly one of `eta` and `t_vis`"],
        ),
        // issue 11: the damping slot is parsed by its registered laws (`Damping::KINDS`)
        (
            "unknown_damping_kind.toml",
            &[
                "`model.damping.kind`",
                "unknown kind `tsuji`",
                "none, viscoelastic, constant",
            ],
        ),
        (
            "damping_without_coefficient.toml",
            &["`model.damping.coefficient`", "missing", ">= 0 kg/s"],
        ),
        // issue 11: the twisting slot is parsed by its registered laws (`Twisting::KINDS`)
        (
            "unknown_twisting_kind.toml",
            &[
                "`model.twisting.kind`",
                "unknown kind `spiral`",
                "none, wada, marshall, sds",
            ],
        ),
        (
            "marshall_without_mindlin.toml",
            &["`model.twisting`", "mindlin"],
        ),
        (
            "motion_and_velocity.toml",
            &["`bodies[0].motion`", "cannot also have an initial velocity"],
        ),
        (
            "zero_steps.toml",
            &["`run.steps`", "not a positive integer", ">= 1"],
        ),
        (
            "separated_without_cap.toml",
            &["`run.max_steps`", "step cap"],
        ),
        // issue 13 item 4: absurd values are refused with their physical range
        (
            "jkr_without_adhesion.toml",
            &["`material.surface_energy`", "JKR", "gamma > 0 J/m^2"],
        ),
        (
            "tiny_radius.toml",
            &["`material.radius`", "1e-300", "1e-9 m <= r <= 1e-2 m"],
        ),
        (
            "tiny_youngs_modulus.toml",
            &[
                "`material.youngs_modulus`",
                "1e-300",
                "1e3 Pa <= E <= 1e13 Pa",
            ],
        ),
        (
            "light_speed.toml",
            &[
                "`bodies[0].velocity`",
                "3.0000e8 m/s",
                "|v| <= 4.5141e2 m/s",
                "sound speed",
            ],
        ),
        (
            "speed_1e300.toml",
            &[
                "`bodies[0].velocity`",
                "1.0000e300 m/s",
                "|v| <= 4.5141e2 m/s",
            ],
        ),
        (
            "endless_duration.toml",
            &["`run.duration`", "1e300 s", "at most 1e12 steps"],
        ),
        // LIGGGHTS family (issue 12)
        (
            "sjkr_without_energy_density.toml",
            &[
                "`model.normal.cohesion_energy_density`",
                "missing",
                "> 0 Pa",
            ],
        ),
        (
            "sjkr_zero_energy_density.toml",
            &[
                "`model.normal.cohesion_energy_density`",
                "> 0 Pa",
                "not the surface energy",
            ],
        ),
        (
            "unknown_cohesion.toml",
            &[
                "`model.normal.cohesion`",
                "unknown cohesion `jkr`",
                "\"sjkr\" or \"sjkr2\"",
            ],
        ),
        (
            "history_without_friction.toml",
            &["`model.sliding.friction`", "missing", ">= 0"],
        ),
        (
            "epsd2_with_jkr.toml",
            &["`model.rolling`", "epsd2", "`hertz` or `thornton_ning`"],
        ),
        (
            "cdt_with_thornton_ning.toml",
            &[
                "`model.rolling`",
                "`cdt` needs normal = `hertz`",
                "zero torque",
            ],
        ),
        (
            "history_with_sds.toml",
            &[
                "`model.rolling`",
                "history",
                "rolling `epsd2`, `cdt` or none",
            ],
        ),
        // issue 11: the sliding and rolling slots are parsed by their registered laws
        // (`Sliding::KINDS`, `Rolling::KINDS`), each law reading its own table
        (
            "unknown_sliding_kind.toml",
            &[
                "`model.sliding.kind`",
                "unknown kind `coulomb`",
                "none, wada, mindlin, history",
            ],
        ),
        (
            "unknown_rolling_kind.toml",
            &[
                "`model.rolling.kind`",
                "unknown kind `viscous`",
                "none, wada, sds, epsd2, cdt",
            ],
        ),
        (
            "mindlin_negative_stiffness.toml",
            &[
                "`model.sliding.stiffness`",
                "out of range",
                "> 0 Pa (omit for 8 G*)",
            ],
        ),
        (
            "sds_without_stiffness.toml",
            &["`model.rolling.stiffness`", "missing", "> 0 N/m"],
        ),
    ];
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/bad_scenes");
    let fixtures = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(
        fixtures,
        cases.len() + REFUSED_AT_RUN.len(),
        "every fixture has a case"
    );
    for (name, parts) in cases {
        let m = err(name);
        has(&m, parts);
    }
}

#[test]
fn missing_file_names_the_path() {
    let e = Scene::from_file(std::path::Path::new("/nonexistent/scene.toml")).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/scene.toml"));
}

/// Fixtures that parse but that the engine refuses before the first step.
const REFUSED_AT_RUN: &[&str] = &["constant_damping_large_dt.toml"];

/// Issue 13 item 1: constant damping c = 1 kg/s on silica monomers relaxes in 2m*/c = 2.4e-15 s;
/// dt = 1e-10 s used to pass the (undamped) period check and send the bodies from 0.05 to
/// 4170 m/s. The refusal names the damped limit.
#[test]
fn constant_damping_with_a_large_dt_is_refused_with_the_damped_limit() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/bad_scenes")
        .join(REFUSED_AT_RUN[0]);
    let scene = Scene::from_file(&p).expect("the scene itself is valid");
    let e = dustmd::experiment::run::run_scene(&scene, false, None)
        .err()
        .expect("dt 1e-10 s must be refused");
    let m = e.to_string();
    assert!(
        matches!(e, dustmd::error::Error::TimeStepTooLarge { limit, .. } if limit < 2.4e-15),
        "{m}"
    );
    has(
        &m,
        &["exceeds the stable limit 9.4156e-16 s", "damping ratio"],
    );
}

#[test]
fn value_errors_point_at_the_line_and_column_of_the_key() {
    // the key of a table entry, an element of an array, an inline-table field
    assert!(err("bad_vector.toml").contains("bad_vector.toml:3:13: key `bodies[0].monomers[0]`"));
    assert!(err("bad_detach.toml").contains("bad_detach.toml:3:26: key `model.normal.detach`"));
    assert!(err("endless_duration.toml").contains("endless_duration.toml:11:1: key `run.duration`"));
    // sweep and accuracy specs share the input layer
    let sweep = "version = 1\npreset = \"seizinger_silicate\"\n[aggregate]\ngenerator = \"lattice\"\nmonomers = 200\nfilling = 0.55\n[collision]\norientations = 1\nvelocities = [0.1, -2.0]\n";
    let e = dustmd::experiment::sweep::SweepSpec::from_str(sweep, std::path::Path::new("s.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("s.toml:9:20: key `collision.velocities[1]`"),
        "{e}"
    );
    // locate: the deepest existing part of a path; None for an absent first key
    let text = "a = 1\n[run]\n  dt = 2e-12\n[[bodies]]\nv = [1, 2]\n[[bodies]]\nv = [3, 4]\n";
    assert_eq!(dustmd::scene::locate(text, "run.dt"), Some((3, 3)));
    assert_eq!(dustmd::scene::locate(text, "run.missing"), Some((2, 2)));
    assert_eq!(dustmd::scene::locate(text, "bodies[1].v[1]"), Some((7, 9)));
    assert_eq!(dustmd::scene::locate(text, "nothing"), None);
}
