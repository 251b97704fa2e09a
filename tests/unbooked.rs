//! The kernel without energy booking (`KernelChoice::Unbooked`) moves the particles exactly as
//! the booking kernel: the same bits for positions, velocities, spins, orientations and contact
//! events, for the full Wada and the full LAMMPS-family models on a stirred ball with
//! readjustments, caps, breaks and new contacts; and it books nothing.

mod common;

use common::elastic_ball;
use dustmd::channel::Channel;
use dustmd::engine::forces::KernelChoice;
use dustmd::engine::simulation::{Backend, RunOptions, Simulation};
use dustmd::experiment::bench::effect_configs;

fn run(config: usize, kernel: KernelChoice, steps: usize) -> Simulation {
    let (_, model) = effect_configs()[config];
    let mut sys = elastic_ball(&model, 6e-6);
    common::stir(&mut sys, 7);
    let mut sim = Simulation::new(
        sys,
        RunOptions {
            dt: 5e-11,
            skin: Some(2e-9),
            backend: Backend::Serial,
            kernel,
        },
    )
    .unwrap();
    for _ in 0..steps {
        sim.step().unwrap();
    }
    sim
}

fn check(config: usize) {
    let name = effect_configs()[config].0;
    let a = run(config, KernelChoice::Specialized, 400);
    let b = run(config, KernelChoice::Unbooked, 400);
    let d = a.dissipated;
    eprintln!(
        "{name}: {} monomers, made {}, broken {}; booked: sliding {:.3e}, rolling {:.3e}, twisting {:.3e} J",
        a.system.particles.len(),
        a.contacts_made,
        a.contacts_broken,
        d[Channel::Sliding],
        d[Channel::Rolling],
        d[Channel::Twisting]
    );
    // the run exercised the dissipative paths of every slot
    assert!(a.contacts_made > 0 && a.contacts_broken > 0, "{name}");
    assert!(
        d[Channel::Sliding] != 0.0 && d[Channel::Rolling] != 0.0 && d[Channel::Twisting] != 0.0,
        "{name}"
    );
    common::assert_same_particles(&a, &b, name);
    assert_eq!(
        (a.contacts_made, a.contacts_broken, a.last.active),
        (b.contacts_made, b.contacts_broken, b.last.active),
        "{name}"
    );
    assert_eq!(a.last.max_tension.to_bits(), b.last.max_tension.to_bits());
    // nothing is booked without booking
    let e = b.dissipated;
    assert_eq!(e, dustmd::channel::Dissipation::ZERO, "{name}");
    assert_eq!(b.last.stored_normal + b.last.stored_springs, 0.0, "{name}");
}

#[test]
fn unbooked_wada_kernel_moves_the_same_bits() {
    assert!(effect_configs()[4].0.contains("twisting (wada)"));
    check(4);
}

#[test]
fn unbooked_lammps_kernel_moves_the_same_bits() {
    assert!(effect_configs()[9].0.contains("twisting (marshall)"));
    check(9);
}
