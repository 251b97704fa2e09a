//! Issue 11 item 1: the resolved contact model answers what probe systems used to, and the
//! physics layer sits below the engine.

use dustmd::engine::simulation::{Backend, RunOptions, Simulation};
use dustmd::scene::Scene;
use dustmd::Error;
use std::path::Path;

const SCENES: &[&str] = &[
    "tests/fixtures/decks/scenes/liggghts_headon.toml",
    "tests/fixtures/decks/scenes/hertz_sds.toml",
];

/// The skin and the dt limit the scene's resolved model reports are the ones the engine uses
/// (deck writers and `dt = "auto"` agree with `Simulation::new`).
#[test]
fn scene_queries_match_the_engine() {
    for s in SCENES {
        let scene = Scene::from_file(Path::new(s)).unwrap();
        let model = scene.resolve_model();
        let sim = Simulation::new(
            scene.build_system(),
            RunOptions {
                skin: scene.run.skin,
                ..RunOptions::new(scene.time_step(), Backend::Serial)
            },
        )
        .unwrap();
        assert_eq!(sim.neighbors.skin.to_bits(), scene.skin().to_bits(), "{s}");
        assert_eq!(sim.system.model, model, "{s}");
        // just above the limit is refused with exactly that limit
        let limit = model.dt_limit();
        let err = Simulation::new(
            scene.build_system(),
            RunOptions::new(1.0001 * limit, Backend::Serial),
        )
        .unwrap_err();
        match err {
            Error::TimeStepTooLarge { limit: l, .. } => assert_eq!(l.to_bits(), limit.to_bits()),
            other => panic!("{s}: {other}"),
        }
    }
}

/// `contact/` imports nothing from the engine or the experiments, `material` nothing from
/// `contact`, `theory` nothing from the engine or the experiments.
#[test]
fn physics_sits_below_the_engine() {
    let check = |dir: &Path, forbidden: &[&str]| {
        let files: Vec<_> = if dir.is_dir() {
            let mut v = vec![];
            let mut stack = vec![dir.to_path_buf()];
            while let Some(d) = stack.pop() {
                for e in std::fs::read_dir(&d).unwrap() {
                    let p = e.unwrap().path();
                    if p.is_dir() {
                        stack.push(p);
                    } else if p.extension().is_some_and(|x| x == "rs") {
                        v.push(p);
                    }
                }
            }
            v
        } else {
            vec![dir.to_path_buf()]
        };
        assert!(!files.is_empty(), "{}", dir.display());
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            for line in text.lines().filter(|l| !l.trim_start().starts_with("//")) {
                for bad in forbidden {
                    assert!(!line.contains(bad), "{} names {bad}: {line}", f.display());
                }
            }
        }
    };
    let engine = [
        "crate::engine",
        "crate::experiment",
        "crate::scene",
        "crate::harness",
    ];
    check(Path::new("src/contact"), &engine);
    check(Path::new("src/theory.rs"), &engine);
    check(Path::new("src/material.rs"), &["crate::contact"]);
}
