//! Results are bit-identical for any thread count and for the serial path: the same simulation
//! (full Wada model with damping, a few thousand monomers, large enough for every parallel loop
//! to split) stepped on the parallel backends (`Backend::Team`, `Backend::Rayon`) in 1-, 2-,
//! 3- and 4-thread rayon pools and on `Backend::Serial`.

mod common;

use common::elastic_ball;
use dustmd::channel::Channel;
use dustmd::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
use dustmd::experiment::bench::effect_configs;

fn setup(backend: Backend) -> Simulation {
    let (name, model) = effect_configs()[4];
    assert!(name.contains("twisting (wada)"));
    let mut sys = elastic_ball(&model, 1.1e-5);
    // stir the ball hard enough for readjustment events, breaks and new contacts
    common::stir(&mut sys, 99);
    Simulation::new(
        sys,
        RunOptions {
            dt: 5e-11,
            // a thin skin, so that the run rebuilds its neighbour list several times
            skin: Some(2e-9),
            backend,
            kernel: KernelChoice::Specialized,
        },
    )
    .unwrap()
}

fn run(threads: usize, steps: usize) -> Simulation {
    run_with(threads, steps, Backend::Team)
}

fn run_with(threads: usize, steps: usize, backend: Backend) -> Simulation {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut sim = setup(backend);
    pool.install(|| {
        for _ in 0..steps {
            sim.step().unwrap();
        }
    });
    sim
}

#[test]
fn one_and_two_threads_give_the_same_bits() {
    let steps = 300;
    let a = run(1, steps);
    let b = run(2, steps);
    let n = a.system.particles.len();
    assert!(n > 4096, "{n} monomers: every parallel loop must split");
    let d = a.dissipated;
    eprintln!(
        "{n} monomers, {} contacts, {} rebuilds, made {}, broken {}; dissipated: hysteresis {:.3e}, damping {:.3e}, sliding {:.3e}, rolling {:.3e}, twisting {:.3e} J",
        a.last.active,
        a.neighbors.builds,
        a.contacts_made,
        a.contacts_broken,
        d[Channel::Hysteresis],
        d[Channel::Damping],
        d[Channel::Sliding],
        d[Channel::Rolling],
        d[Channel::Twisting]
    );
    // the run exercised what it should: the parallel force path (its per-pair outputs exist),
    // rebuilds, breaks, new contacts and every dissipation channel
    assert!(
        b.force_buffer_bytes()
            >= dustmd::engine::forces::CHUNK * dustmd::engine::forces::PARALLEL_MIN_CHUNKS * 72
    );
    assert!(a.neighbors.builds > 2);
    assert!(a.contacts_made > 0 && a.contacts_broken > 0);
    assert!(
        d[Channel::Sliding] > 0.0
            && d[Channel::Rolling] > 0.0
            && d[Channel::Twisting] > 0.0
            && d[Channel::Damping] > 0.0
    );
    // the owner-range partition has split particles (gathered from per-pair records)
    let split = b.force_buffers().split_particles().len();
    assert_eq!(b.force_buffers().owner_ranges(), 2);
    assert!(split > 0, "no split particles");
    eprintln!("2 threads: {split} split particles of {n}");
    assert_same(&a, &b, "1 and 2 threads");
    // the serial backend gives the same bits
    let serial = run_with(2, steps, Backend::Serial);
    assert_eq!(serial.force_buffers().owner_ranges(), 0);
    assert_same(&serial, &b, "serial and 2 threads");
}

#[test]
fn three_and_four_threads_give_the_serial_bits() {
    let steps = 150;
    let serial = run_with(1, steps, Backend::Serial);
    for threads in [3, 4] {
        let b = run(threads, steps);
        assert_eq!(b.force_buffers().owner_ranges(), threads);
        assert!(!b.force_buffers().split_particles().is_empty());
        assert_same(&serial, &b, &format!("serial and {threads} threads"));
    }
}

/// Issue 11 item 3: the backend is chosen once, at construction, and no environment variable
/// changes it: the rayon backend runs the parallel path without spawning the spinning team, the
/// team backend spawns it; both give the serial bits.
#[test]
fn the_backend_chosen_at_construction_runs_and_gives_the_serial_bits() {
    let steps = 60;
    let serial = run_with(1, steps, Backend::Serial);
    assert_eq!(serial.backend(), Backend::Serial);
    assert!(!serial.force_buffers().has_team());
    for backend in [Backend::Rayon, Backend::Team] {
        let b = run_with(2, steps, backend);
        assert_eq!(b.backend(), backend);
        assert_eq!(b.force_buffers().owner_ranges(), 2, "{backend:?}");
        assert_eq!(
            b.force_buffers().has_team(),
            backend == Backend::Team,
            "{backend:?}"
        );
        assert_same(&serial, &b, &format!("serial and {backend:?}"));
    }
}

fn assert_same(a: &Simulation, b: &Simulation, what: &str) {
    common::assert_same_particles(a, b, what);
    assert_eq!(a.dissipated, b.dissipated, "{what}");
    assert_eq!(a.last, b.last, "{what}");
    assert_eq!(
        (a.contacts_made, a.contacts_broken),
        (b.contacts_made, b.contacts_broken),
        "{what}"
    );
}
