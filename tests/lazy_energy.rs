//! Stored energies summed only when the budget is read (issue 10 item 4): a run that reads
//! the energy budget every 37 steps gets, at those steps, the bits of the run that reads it
//! every step (whose force passes sum the stored energies), and the same trajectory; its
//! force passes in between leave the sums out. Stirred ball: breaks, creations, readjustments.

mod common;

use common::elastic_ball;
use dustmd::engine::forces::KernelChoice;
use dustmd::engine::observe::EnergyBudget;
use dustmd::engine::simulation::{Backend, RunOptions, Simulation};
use dustmd::experiment::bench::effect_configs;

fn sim(config: usize) -> Simulation {
    let (_, model) = effect_configs()[config];
    let mut sys = elastic_ball(&model, 6e-6);
    common::stir(&mut sys, 7);
    Simulation::new(
        sys,
        RunOptions {
            dt: 5e-11,
            skin: Some(2e-9),
            backend: Backend::Serial,
            kernel: KernelChoice::Specialized,
        },
    )
    .unwrap()
}

fn bits(e: &EnergyBudget) -> Vec<u64> {
    let mut v = vec![
        e.kinetic_translation.to_bits(),
        e.kinetic_rotation.to_bits(),
        e.stored_normal.to_bits(),
        e.stored_springs.to_bits(),
    ];
    v.extend(e.dissipated.iter().map(|(_, d)| d.to_bits()));
    v
}

fn check(config: usize, springs: bool) {
    let name = effect_configs()[config].0;
    let (mut every, mut sparse) = (sim(config), sim(config));
    assert_eq!(
        bits(&every.energy()),
        bits(&sparse.energy()),
        "{name}: t = 0"
    );
    let mut lazy_steps = 0;
    for step in 1..=400u64 {
        every.step().unwrap();
        sparse.step().unwrap();
        let e = every.energy();
        // the every-step reader sums the stored energies in its force passes
        if step > 1 {
            assert_ne!(every.last.stored_normal, 0.0, "{name}: step {step}");
        }
        if step % 37 == 0 {
            assert_eq!(bits(&e), bits(&sparse.energy()), "{name}: step {step}");
            if springs {
                assert_ne!(e.stored_springs, 0.0, "{name}");
            }
        } else if (step - 1) % 37 != 0 {
            // not read after the step before: the pass left the sums out
            assert_eq!(sparse.last.stored_normal, 0.0, "{name}: step {step}");
            assert_eq!(sparse.last.stored_springs, 0.0, "{name}: step {step}");
            lazy_steps += 1;
        }
    }
    assert!(lazy_steps > 300);
    assert!(
        every.contacts_made > 0 && every.contacts_broken > 0,
        "{name}"
    );
    common::assert_same_particles(&every, &sparse, name);
    assert_eq!(
        (
            every.contacts_made,
            every.contacts_broken,
            every.last.active
        ),
        (
            sparse.contacts_made,
            sparse.contacts_broken,
            sparse.last.active
        ),
        "{name}"
    );
    assert_eq!(every.dissipated, sparse.dissipated, "{name}");
}

#[test]
fn lazy_stored_energies_of_the_normal_law_keep_their_bits() {
    assert!(effect_configs()[0].0.contains("normal"));
    check(0, false);
}

#[test]
fn lazy_stored_energies_of_the_wada_model_keep_their_bits() {
    assert!(effect_configs()[4].0.contains("twisting (wada)"));
    check(4, true);
}

#[test]
fn lazy_stored_energies_of_the_lammps_family_keep_their_bits() {
    assert!(effect_configs()[9].0.contains("twisting (marshall)"));
    check(9, true);
}

/// The LIGGGHTS-family springs (hertz + sjkr + history + epsd2, oblique spinning pair of the
/// `lig_pair` case, sliding and rolling at their caps): the sparse reader gets the every-step
/// reader's bits at its reads.
#[test]
fn liggghts_family_springs_are_summed_lazily_with_the_same_bits() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("reference_inputs/cases/lig_pair/oblique_sjkr.toml");
    let scene = dustmd::scene::Scene::from_file(&path).unwrap();
    let make = || {
        Simulation::new(
            scene.build_system(),
            RunOptions {
                dt: scene.time_step(),
                skin: Some(scene.skin()),
                backend: Backend::Serial,
                kernel: KernelChoice::Specialized,
            },
        )
        .unwrap()
    };
    let (mut every, mut sparse) = (make(), make());
    let mut springs_seen = false;
    for step in 1..=6000u64 {
        every.step().unwrap();
        sparse.step().unwrap();
        let e = every.energy();
        if step % 37 == 0 {
            assert_eq!(bits(&e), bits(&sparse.energy()), "step {step}");
            springs_seen |= e.stored_springs != 0.0;
        }
    }
    assert!(springs_seen, "the case must load its springs");
    common::assert_same_particles(&every, &sparse, "lig_pair oblique_sjkr");
}
