//! The lane kernel (`engine::forces::lanes`, blocks of 4 contacts in AVX2 registers) gives the
//! scalar kernel's bits: positions, velocities, spins, orientations, contact events, every
//! energy channel and the stored energies, on a stirred full-Wada ball with breaks, new
//! contacts and readjustments of every spring; with the force detach rule; without damping;
//! with two pair types; booked, unbooked and with lazy stored energies; serial and on 2 threads;
//! and the same for the LAMMPS-family model (mindlin, sds, marshall: caps in lanes, damped
//! springs). Last, the integrator's part of the LAMMPS-family speed-up: orientations are
//! advanced only for a model that reads them.
//! (The crosscheck and threads suites run with the kernel on, its default, and compare against
//! recordings made by the scalar kernel.)

mod common;

use dustmd::channel::{Channel, Dissipation};
use dustmd::contact::{ContactModel, Damping, Detach, JkrNormal, Normal};
use dustmd::engine::forces::{lanes, KernelChoice};
use dustmd::engine::simulation::{Backend, RunOptions, Simulation};
use dustmd::experiment::bench::effect_configs;

/// The LAMMPS-family model of `dustmd bench --vs-lammps` (JKR, mindlin, sds, marshall).
fn lammps() -> ContactModel {
    dustmd::preset::lammps_silica().model()
}

/// The full Wada/Seizinger model of `dustmd bench` (row 4).
fn wada() -> ContactModel {
    let (name, model) = effect_configs()[4];
    assert!(name.contains("twisting (wada)"), "{name}");
    model
}

struct Setup {
    model: ContactModel,
    kernel: KernelChoice,
    backend: Backend,
    two_types: bool,
    /// Read the energy budget every this many steps (lazy stored energies in between).
    read_every: usize,
}

impl Setup {
    fn new(model: ContactModel) -> Self {
        Setup {
            model,
            kernel: KernelChoice::Specialized,
            backend: Backend::Serial,
            two_types: false,
            read_every: 1,
        }
    }
}

fn run(s: &Setup, lanes_on: bool, steps: usize) -> (Simulation, Vec<u64>) {
    // with two materials: every third monomer of the second, three pair types
    let mut sys = common::ball_of_materials(&s.model, 6e-6, if s.two_types { 3 } else { 0 });
    common::stir(&mut sys, 7);
    let mut sim = Simulation::new(
        sys,
        RunOptions {
            dt: 5e-11,
            skin: Some(2e-9),
            backend: s.backend,
            kernel: s.kernel,
        },
    )
    .unwrap();
    sim.set_lane_kernel(lanes_on);
    let mut budget = Vec::new();
    for step in 0..steps {
        sim.step().unwrap();
        if step % s.read_every == 0 {
            let e = sim.energy();
            for x in [
                e.kinetic_translation,
                e.kinetic_rotation,
                e.stored_normal,
                e.stored_springs,
            ] {
                budget.push(x.to_bits());
            }
            for c in Channel::ALL {
                budget.push(e.dissipated[c].to_bits());
            }
        }
    }
    (sim, budget)
}

fn check(s: &Setup, what: &str) {
    if !lanes::available() {
        eprintln!("SKIPPED {what}: this CPU has no AVX2 (or DUSTMD_LANES=0), the lane kernel does not run");
        return;
    }
    let steps = 400;
    let (a, ea) = run(s, false, steps);
    let (b, eb) = run(s, true, steps);
    assert!(!a.ran_lane_kernel(), "{what}: switched off, yet ran");
    assert!(b.ran_lane_kernel(), "{what}: the lane kernel did not run");
    let d = a.dissipated;
    eprintln!(
        "{what}: {} monomers, made {}, broken {}; sliding {:.3e}, rolling {:.3e}, twisting {:.3e} J; \
         last step: {} of {} live contacts in lanes",
        a.system.particles.len(),
        a.contacts_made,
        a.contacts_broken,
        d[Channel::Sliding],
        d[Channel::Rolling],
        d[Channel::Twisting],
        b.last.lane_contacts,
        b.last.active
    );
    assert_eq!(a.last.lane_contacts, 0, "{what}");
    // the run took the rare paths the lanes hand to the scalar code
    assert!(a.contacts_made > 0 && a.contacts_broken > 0, "{what}");
    if s.kernel != KernelChoice::Unbooked {
        assert!(
            d[Channel::Sliding] != 0.0 && d[Channel::Rolling] != 0.0 && d[Channel::Twisting] != 0.0,
            "{what}: some spring never readjusted"
        );
    }
    common::assert_same_particles(&a, &b, what);
    assert_eq!(
        (a.contacts_made, a.contacts_broken, a.last.active),
        (b.contacts_made, b.contacts_broken, b.last.active),
        "{what}"
    );
    for c in Channel::ALL {
        assert_eq!(
            a.dissipated[c].to_bits(),
            b.dissipated[c].to_bits(),
            "{what}: channel {c:?}"
        );
    }
    assert_eq!(a.last.max_tension.to_bits(), b.last.max_tension.to_bits());
    assert_eq!(a.last.max_overlap.to_bits(), b.last.max_overlap.to_bits());
    assert!(ea == eb, "{what}: energy budgets differ");
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert!(
        bits(
            &a.contacts
                .solver_u
                .iter()
                .flatten()
                .copied()
                .collect::<Vec<_>>()
        ) == bits(
            &b.contacts
                .solver_u
                .iter()
                .flatten()
                .copied()
                .collect::<Vec<_>>()
        ),
        "{what}: solver roots differ"
    );
    assert!(
        bits(&a.contacts.spring_energy) == bits(&b.contacts.spring_energy),
        "{what}: spring energies differ"
    );
    assert!(
        bits(&a.contacts.history.twist) == bits(&b.contacts.history.twist),
        "{what}: twists differ"
    );
    let vbits = |v: &[nalgebra::Vector3<f64>]| common::bits(v);
    assert!(
        vbits(&a.contacts.history.sliding) == vbits(&b.contacts.history.sliding)
            && vbits(&a.contacts.history.rolling) == vbits(&b.contacts.history.rolling),
        "{what}: sliding or rolling displacements differ"
    );
    if s.kernel == KernelChoice::Unbooked {
        assert_eq!(b.dissipated, Dissipation::ZERO, "{what}");
    }
    // most contacts of the stirred ball are quiet (no readjustment, no cap) in a step
    assert!(
        b.last.lane_contacts as f64 > 0.5 * b.last.active as f64,
        "{what}: {} of {} in lanes",
        b.last.lane_contacts,
        b.last.active
    );
}

#[test]
fn lane_kernel_gives_the_scalar_bits_for_the_wada_model() {
    check(&Setup::new(wada()), "wada");
}

#[test]
fn lane_kernel_gives_the_scalar_bits_unbooked_and_lazy() {
    let mut s = Setup::new(wada());
    s.kernel = KernelChoice::Unbooked;
    check(&s, "wada unbooked");
    let mut s = Setup::new(wada());
    s.read_every = 37;
    check(&s, "wada, budget read every 37 steps");
}

#[test]
fn lane_kernel_gives_the_scalar_bits_with_force_detach_and_without_damping() {
    let mut m = wada();
    m.normal = Normal::Jkr(JkrNormal {
        detach: Detach::Force,
    });
    check(&Setup::new(m), "wada, force detach");
    let mut m = wada();
    m.damping = Damping::None;
    check(&Setup::new(m), "wada, no damping");
}

#[test]
fn lane_kernel_gives_the_scalar_bits_with_two_pair_types() {
    let mut s = Setup::new(wada());
    s.two_types = true;
    check(&s, "wada, two materials");
}

#[test]
fn lane_kernel_gives_the_scalar_bits_on_two_threads() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let mut s = Setup::new(wada());
        s.backend = Backend::Team;
        check(&s, "wada, 2 threads");
    });
}

#[test]
fn lane_kernel_gives_the_scalar_bits_for_the_lammps_family() {
    // about 2 in 5 sliding springs of the stirred ball are at their cap in a step (μ_s F_n,crit
    // over k_t a: ~1e-11 m), and the caps run in lanes: a wrong reset changes the bits
    check(&Setup::new(lammps()), "lammps (mindlin, sds, marshall)");
    let mut m = lammps();
    m.damping = Damping::Viscoelastic(dustmd::contact::ViscoelasticDamping { eta: 24.05 });
    if let Some(dustmd::contact::Sliding::Mindlin(ref mut ms)) = m.sliding {
        ms.damping_ratio = 0.5;
    }
    if let Some(dustmd::contact::Rolling::Sds(ref mut r)) = m.rolling {
        r.damping = 1e-8;
    }
    check(&Setup::new(m), "lammps, damped springs and normal");
}

#[test]
fn lane_kernel_gives_the_scalar_bits_for_the_lammps_family_unbooked_two_types_two_threads() {
    let mut s = Setup::new(lammps());
    s.kernel = KernelChoice::Unbooked;
    check(&s, "lammps unbooked");
    let mut s = Setup::new(lammps());
    s.two_types = true;
    s.read_every = 37;
    check(&s, "lammps, two materials, budget read every 37 steps");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        let mut s = Setup::new(lammps());
        s.backend = Backend::Team;
        check(&s, "lammps, 2 threads");
    });
}

#[test]
fn orientations_are_advanced_only_for_a_model_that_reads_them() {
    // the LAMMPS-family laws never read the orientation: it keeps its initial value (the
    // integrator skips the quaternion update); the Wada pointers do: it turns
    for (model, reads) in [(lammps(), false), (wada(), true)] {
        let mut sys = common::ball_of_materials(&model, 3e-6, 0);
        common::stir(&mut sys, 3);
        assert_eq!(sys.reads_orientations(), reads);
        let start = sys.particles.orientation.clone();
        let mut sim = Simulation::new(
            sys,
            RunOptions {
                dt: 5e-11,
                skin: Some(2e-9),
                backend: Backend::Serial,
                kernel: KernelChoice::Specialized,
            },
        )
        .unwrap();
        sim.advance(50).unwrap();
        let turned = sim
            .system
            .particles
            .orientation
            .iter()
            .zip(&start)
            .filter(|(a, b)| a != b)
            .count();
        assert!(
            sim.system.particles.omega.iter().any(|w| w.norm() > 0.0),
            "the stirred ball spins"
        );
        if reads {
            assert!(turned > 0, "wada: no orientation advanced");
        } else {
            assert_eq!(turned, 0, "lammps: orientations advanced");
        }
    }
}
