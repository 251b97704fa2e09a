//! Fixed short run of one benchmark configuration, for deterministic instruction counts:
//!
//! `valgrind --tool=callgrind --toggle-collect='*measured_steps*' \
//!     target/release/examples/profile CONFIG [STEPS] [BALL_RADIUS]`
//!
//! CONFIG is the row index of `dustmd bench` (0 = normal jkr … 4 = full Wada, 9 = full LAMMPS
//! family). Set-up and warm-up are outside `measured_steps`, so the collected instructions are
//! those of STEPS time steps; divide by STEPS × contacts (printed) for instructions per
//! contact-step. A fourth argument names a file to write the final state to (positions,
//! velocities, angular velocities, orientations, energy channels; shortest round-trip decimal),
//! for `benches/compare_state.py` (max deviation of two runs, to check that a change is round-off).
//! With `DUSTMD_STIR` set the ball is stirred (shear, noise, spins) and the skin thin: contacts
//! break and form, pointers readjust, the neighbour list is rebuilt often.
//! With `DUSTMD_PARALLEL` set the run uses the parallel path (rayon's global pool; set
//! `RAYON_NUM_THREADS`). With `DUSTMD_UNBOOKED` set the kernel books no energy
//! (`KernelChoice::Unbooked`). With `DUSTMD_PERTURB` set, one coordinate of the initial state is moved by one ulp: the spread
//! of such a run is what round-off alone does to this (chaotic) many-body system.

use dustmd::channel::Channel;
use dustmd::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
use dustmd::experiment::bench::{effect_configs, elastic_ball};

/// CPU time of this thread (s): less disturbed than wall-clock time by other processes on a
/// busy machine (time spent descheduled is not counted; cache and memory contention still is).
fn thread_cpu_seconds() -> f64 {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3; // Linux
    let mut ts = Timespec { sec: 0, nsec: 0 };
    // SAFETY: a valid pointer to a timespec-layout struct
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.sec as f64 + 1e-9 * ts.nsec as f64
}

/// Stir a system hard: a shear flow v_x = 2e4 s⁻¹ · y plus uniform noise of ±0.25 m/s per
/// component and random spins of ±1e7 rad/s per component (seeded stream): contacts break and
/// form, Wada pointers readjust, LAMMPS springs reach their caps.
fn stir_ball(sys: &mut dustmd::engine::system::System, seed: u64) {
    use nalgebra::Vector3;
    let mut rng = dustmd::aggregate::SeededRng::new(seed);
    let mut rnd = || rng.uniform() - 0.5;
    let p = &mut sys.particles;
    for k in 0..p.len() {
        let x = p.position[k];
        p.velocity[k] = Vector3::new(2e4 * x.y, 0.0, 0.0) + Vector3::new(rnd(), rnd(), rnd()) * 0.5;
        p.omega[k] = Vector3::new(rnd(), rnd(), rnd()) * 2e7;
    }
}

#[inline(never)]
fn measured_steps(sim: &mut Simulation, steps: u64) {
    for _ in 0..steps {
        sim.step().expect("step");
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let config: usize = args.get(1).map_or(4, |s| s.parse().expect("config index"));
    let steps: u64 = args.get(2).map_or(200, |s| s.parse().expect("steps"));
    let radius: f64 = args
        .get(3)
        .map_or(5e-6, |s| s.parse().expect("ball radius"));
    let configs = effect_configs();
    let (name, model) = configs[config];
    let mut sys = elastic_ball(&model, radius).expect("benchmark ball");
    if std::env::var_os("DUSTMD_PERTURB").is_some() {
        // one ulp on one coordinate: the scale of round-off, to compare a change against
        let p = &mut sys.particles.position;
        let k = (0..p.len())
            .max_by(|&a, &b| p[a].x.abs().total_cmp(&p[b].x.abs()))
            .unwrap();
        p[k].x = f64::from_bits(p[k].x.to_bits() + 1);
    }
    let stir = std::env::var_os("DUSTMD_STIR").is_some();
    if stir {
        // a shear flow plus noise and random spins (breaks, new contacts, readjustments), and a
        // thin skin below (many neighbour rebuilds)
        stir_ball(&mut sys, 99);
    }
    let mut sim = Simulation::new(
        sys,
        RunOptions {
            dt: 5e-11,
            skin: if stir { Some(2e-9) } else { None },
            backend: if std::env::var_os("DUSTMD_PARALLEL").is_some() {
                Backend::Team
            } else {
                Backend::Serial
            },
            kernel: if std::env::var_os("DUSTMD_UNBOOKED").is_some() {
                KernelChoice::Unbooked
            } else {
                KernelChoice::Specialized
            },
        },
    )
    .expect("scene");
    for _ in 0..20 {
        sim.step().expect("warm-up step");
    }
    let builds = sim.neighbors.builds;
    let t0 = std::time::Instant::now();
    let c0 = thread_cpu_seconds();
    measured_steps(&mut sim, steps);
    let cpu = thread_cpu_seconds() - c0;
    let seconds = t0.elapsed().as_secs_f64();
    if let Some(path) = args.get(4) {
        use std::fmt::Write;
        let p = &sim.system.particles;
        let mut out = String::new();
        for k in 0..p.len() {
            let q = p.orientation[k].coords;
            for v in [p.position[k], p.velocity[k], p.omega[k]] {
                write!(out, "{:e} {:e} {:e} ", v.x, v.y, v.z).unwrap();
            }
            writeln!(out, "{:e} {:e} {:e} {:e}", q.x, q.y, q.z, q.w).unwrap();
        }
        let e = sim.energy();
        let d = e.dissipated;
        writeln!(
            out,
            "energy {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e}",
            e.kinetic_translation,
            e.kinetic_rotation,
            e.stored_normal,
            e.stored_springs,
            d[Channel::Hysteresis],
            d[Channel::Damping],
            d[Channel::Sliding],
            d[Channel::Rolling],
            d[Channel::Twisting],
            d[Channel::StiffnessChange],
            0.0, // the legacy always-zero `cap` channel (dustmd::channel)
            sim.last.max_overlap
        )
        .unwrap();
        std::fs::write(path, out).expect("write state");
    }
    println!(
        "config {config} ({name}): {} monomers, {} pairs, {} contacts ({} in lanes), {steps} steps, rebuilds during run {}, time {seconds:.6} s, cpu {cpu:.6} s",
        sim.system.particles.len(),
        sim.contacts.len(),
        sim.last.active,
        sim.last.lane_contacts,
        sim.neighbors.builds - builds
    );
}
