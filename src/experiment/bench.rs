//! Benchmarks on fixed scenes: per-effect cost of the contact kernel (ns per contact-step),
//! including what an empty slot would cost if it were not compiled out.
//!
//! Timings on shared machines are noisy: each configuration is measured in interleaved rounds
//! and the fastest round is kept; only ratios measured in one run are meaningful.

use crate::aggregate;
use crate::contact::{
    ContactModel, Damping, Detach, Rolling, Sliding, TwistShear, Twisting, ViscoelasticDamping,
    WadaRolling, WadaSliding, WadaTwisting,
};
use crate::engine::forces::KernelChoice;
use crate::engine::pipeline::{EachStep, Stop};
use crate::engine::simulation::{Backend, RunOptions, Simulation};
use crate::engine::system::{ParticleSpec, ParticleType, System};
use crate::error::Result;
use crate::material::{Material, PairProperties};
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use std::time::Instant;

/// Seed of the benchmark ball (its lattice draws and its velocities).
const BALL_SEED: u64 = 12345;

/// A compact silica ball for the benchmarks: the full hcp lattice of the library's generator
/// ([`aggregate::generate`], spacing 2r − δ0, so every contact starts at the JKR equilibrium),
/// every monomer whose centre lies within `ball_radius` (m) of the central site, centred on its
/// centre of mass, with small seeded velocities (±1e-3 m/s and ±10 rad/s per component) so that
/// contacts stay elastic during a benchmark.
pub fn elastic_ball(model: &ContactModel, ball_radius: f64) -> Result<System> {
    let m = Material::SILICA;
    let ball = aggregate::generate(&aggregate::Spec {
        kind: aggregate::Kind::Lattice {
            packing: aggregate::Packing::Hcp,
            filling: None,
        },
        // the generator keeps the centres within D/2 − r
        size: aggregate::Size::Diameter(2.0 * (ball_radius + m.radius)),
        seed: BALL_SEED,
        geometry: aggregate::Geometry::equilibrium(&m),
    })?;
    let mut rng = aggregate::SeededRng::new(BALL_SEED);
    let mut rnd = || rng.uniform() - 0.5;
    let specs: Vec<ParticleSpec> = ball
        .positions
        .iter()
        .map(|x| ParticleSpec {
            position: *x,
            velocity: Vector3::new(rnd(), rnd(), rnd()) * 2e-3,
            omega: Vector3::new(rnd(), rnd(), rnd()) * 20.0,
            orientation: UnitQuaternion::identity(),
            kind: 0,
            body: 0,
            prescribed: false,
        })
        .collect();
    Ok(System::new(
        vec![m],
        vec![ParticleType {
            radius: m.radius,
            material: 0,
        }],
        *model,
        &specs,
    ))
}

/// One row of the per-effect cost table.
#[derive(Debug, Clone, Serialize)]
pub struct EffectCost {
    /// Configuration name ("normal", "+damping", …).
    pub config: String,
    /// ns per contact-step with the specialised kernel (production path).
    pub ns_per_contact_step: f64,
    /// ns per contact-step with every slot group compiled in (empty slots branch at run time).
    pub ns_per_contact_step_generic: f64,
    /// generic / specialised − 1: what the empty slots of this configuration would cost.
    pub empty_slot_overhead: f64,
    /// Monomer-steps per second (specialised).
    pub monomer_steps_per_s: f64,
    pub monomers: usize,
    pub contacts: u32,
}

/// The cumulative model configurations of the per-effect table (Wada family).
pub fn effect_configs() -> Vec<(&'static str, ContactModel)> {
    let p = PairProperties::same(&Material::SILICA);
    let eta = Damping::eta_from_t_vis(
        1.25e-11,
        p.effective_modulus,
        Material::SILICA.poisson_ratio,
    );
    let mut m = ContactModel::jkr(Detach::Displacement);
    let mut out = vec![("normal (jkr)", m)];
    m.damping = Damping::Viscoelastic(ViscoelasticDamping { eta });
    out.push(("+ damping", m));
    m.sliding = Some(Sliding::Wada(WadaSliding { modifier: 2.5 }));
    out.push(("+ sliding (wada)", m));
    m.rolling = Some(Rolling::Wada(WadaRolling { modifier: 8.0 }));
    out.push(("+ rolling (wada)", m));
    m.twisting = Some(Twisting::Wada(WadaTwisting {
        modifier: 1.0,
        shear: TwistShear::Reduced,
    }));
    out.push(("+ twisting (wada)", m));
    let lm = crate::preset::lammps_silica().model();
    let mut m = ContactModel::jkr(Detach::Force);
    out.push(("normal (jkr, force)", m));
    m.damping = Damping::Viscoelastic(ViscoelasticDamping { eta });
    out.push(("+ damping", m));
    m.sliding = lm.sliding;
    out.push(("+ sliding (mindlin)", m));
    m.rolling = lm.rolling;
    out.push(("+ rolling (sds)", m));
    m.twisting = lm.twisting;
    out.push(("+ twisting (marshall)", m));
    out
}

fn time_steps(sim: &mut Simulation, steps: u64) -> Result<f64> {
    let t0 = Instant::now();
    sim.advance(steps)?;
    Ok(t0.elapsed().as_secs_f64())
}

/// Measure the per-effect table on a ball of radius `ball_radius` (m), `steps` per round,
/// `rounds` interleaved rounds (fastest kept).
pub fn effect_costs(
    ball_radius: f64,
    steps: u64,
    rounds: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<EffectCost>> {
    let configs = effect_configs();
    let mut sims = vec![];
    for (_, model) in &configs {
        for kernel in [KernelChoice::Specialized, KernelChoice::Generic] {
            let mut sim = Simulation::new(
                elastic_ball(model, ball_radius)?,
                RunOptions {
                    dt: 5e-11,
                    skin: None,
                    backend: Backend::Serial,
                    kernel,
                },
            )?;
            time_steps(&mut sim, steps / 10 + 1)?; // warm up caches and the solver
            sims.push(sim);
        }
    }
    let mut best = vec![f64::INFINITY; sims.len()];
    for round in 0..rounds {
        progress(&format!(
            "effects: round {}/{rounds}, {} configurations of {steps} steps",
            round + 1,
            sims.len()
        ));
        for (k, sim) in sims.iter_mut().enumerate() {
            best[k] = best[k].min(time_steps(sim, steps)?);
        }
    }
    let mut out = vec![];
    for (c, (name, _)) in configs.iter().enumerate() {
        let spec = &sims[2 * c];
        let contacts = spec.last.active.max(1);
        let ns = |t: f64| t * 1e9 / (steps as f64 * contacts as f64);
        let (ts, tg) = (best[2 * c], best[2 * c + 1]);
        out.push(EffectCost {
            config: name.to_string(),
            ns_per_contact_step: ns(ts),
            ns_per_contact_step_generic: ns(tg),
            empty_slot_overhead: tg / ts - 1.0,
            monomer_steps_per_s: spec.system.particles.len() as f64 * steps as f64 / ts,
            monomers: spec.system.particles.len(),
            contacts,
        });
    }
    Ok(out)
}

/// Text table of the per-effect costs.
pub fn effect_table(rows: &[EffectCost]) -> String {
    let mut s = format!(
        "{:<20} {:>10} {:>14} {:>12} {:>16}\n",
        "configuration", "ns/contact", "ns (all slots)", "empty slots", "monomer-steps/s"
    );
    for r in rows {
        s.push_str(&format!(
            "{:<20} {:>10.2} {:>14.2} {:>+11.1}% {:>16.3e}\n",
            r.config,
            r.ns_per_contact_step,
            r.ns_per_contact_step_generic,
            100.0 * r.empty_slot_overhead,
            r.monomer_steps_per_s
        ));
    }
    if let Some(r) = rows.first() {
        s.push_str(&format!(
            "({} monomers, {} contacts; empty slots = cost of the run-time-branching kernel with this configuration's empty slots)\n",
            r.monomers, r.contacts
        ));
    }
    s
}

/// Heap memory of a simulation, from the capacities of its arrays (bytes).
#[derive(Debug, Clone, Serialize)]
pub struct MemoryReport {
    pub monomers: usize,
    /// Candidate pairs of the neighbour list (each has a contact-list entry).
    pub pairs: usize,
    /// Live contacts.
    pub contacts: usize,
    /// Particle state ([`crate::engine::system::Particles`]).
    pub particles: usize,
    /// Contact list per-pair arrays (indices, state, adjacency).
    pub contact_pairs: usize,
    /// Slot histories.
    pub history: usize,
    /// Contact list per-particle arrays (CSR offsets).
    pub contact_particles: usize,
    /// The contact list's recycled copy of the previous build.
    pub contact_recycled: usize,
    /// Neighbour list pair arrays.
    pub neighbor_pairs: usize,
    /// Force pass per-pair buffers (outputs of the parallel path, chunk totals).
    pub force_buffers: usize,
    /// Force pass per-particle buffers (rotation matrices of the Wada pointers).
    pub force_buffers_particles: usize,
    /// Neighbour list per-particle arrays (reference positions, cell buffers).
    pub neighbor_particles: usize,
    /// Everything above.
    pub total: usize,
    /// Per-particle arrays / monomers.
    pub bytes_per_monomer: f64,
    /// Per-pair arrays (including history and the recycled copy) / live contacts.
    pub bytes_per_contact: f64,
    /// Total / monomers.
    pub total_per_monomer: f64,
}

/// Memory report of a simulation (capacities of the Vecs of Particles, ContactList, History,
/// NeighborList).
pub fn memory_report(sim: &Simulation) -> MemoryReport {
    let particles = sim.system.particles.heap_bytes();
    let c = sim.contacts.heap_bytes();
    let (neighbor_pairs, neighbor_particles) = sim.neighbors.heap_bytes();
    let monomers = sim.system.particles.len();
    let contacts = sim.contacts.active_count();
    let per_particle =
        particles + c.particles + neighbor_particles + sim.force_buffer_bytes_split().1;
    let (force_buffers, force_buffers_particles) = sim.force_buffer_bytes_split();
    let per_pair = c.pairs + c.history + c.recycled + neighbor_pairs + force_buffers;
    let total = per_particle + per_pair;
    MemoryReport {
        monomers,
        pairs: sim.contacts.len(),
        contacts,
        particles,
        contact_pairs: c.pairs,
        history: c.history,
        contact_particles: c.particles,
        contact_recycled: c.recycled,
        neighbor_pairs,
        force_buffers,
        force_buffers_particles,
        neighbor_particles,
        total,
        bytes_per_monomer: per_particle as f64 / monomers.max(1) as f64,
        bytes_per_contact: per_pair as f64 / contacts.max(1) as f64,
        total_per_monomer: total as f64 / monomers.max(1) as f64,
    }
}

/// Text of memory reports (one line each, with a label).
pub fn memory_table(rows: &[(String, MemoryReport)]) -> String {
    let mut s = format!(
        "{:<22} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>10} {:>10}\n",
        "memory (bytes)",
        "monomers",
        "contacts",
        "particles",
        "pairs",
        "history",
        "outputs",
        "recycled",
        "neighbor",
        "B/monomer",
        "B/contact",
        "total/mon."
    );
    for (name, m) in rows {
        s.push_str(&format!(
            "{:<22} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10.1} {:>10.1} {:>10.1}\n",
            name,
            m.monomers,
            m.contacts,
            m.particles,
            m.contact_pairs,
            m.history,
            m.force_buffers,
            m.contact_recycled,
            m.neighbor_pairs + m.neighbor_particles,
            m.bytes_per_monomer,
            m.bytes_per_contact,
            m.total_per_monomer
        ));
    }
    s.push_str(
        "(B/monomer: per-particle arrays (state, CSR offsets, neighbour build buffers, Wada rotation matrices) / \
         monomers; B/contact: per-pair arrays incl. history, the parallel path's outputs, the recycled copy and the \
         neighbour pairs / live contacts)\n",
    );
    s
}

/// Memory reports of the full Wada and full LAMMPS-family rows on the benchmark ball.
pub fn memory_reports(ball_radius: f64) -> Result<Vec<(String, MemoryReport)>> {
    let configs = effect_configs();
    let mut out = vec![];
    for &row in &[4usize, 9] {
        let model = configs[row].1;
        let mut sim = Simulation::new(
            elastic_ball(&model, ball_radius)?,
            RunOptions::new(5e-11, Backend::Serial),
        )?;
        sim.step()?;
        let label = if row == 4 {
            "wada (all slots)"
        } else {
            "lammps (all slots)"
        };
        out.push((label.to_string(), memory_report(&sim)));
    }
    Ok(out)
}

/// One row of the scaling table.
#[derive(Debug, Clone, Serialize)]
pub struct ScalingRow {
    pub monomers: usize,
    pub contacts: u32,
    pub steps: u64,
    /// Monomer-steps per second on 1 thread (rayon off).
    pub monomer_steps_per_s_1: f64,
    /// Monomer-steps per second with `parallel = true` in a 2-thread rayon pool.
    pub monomer_steps_per_s_2: f64,
    /// ns per contact-step on 1 thread.
    pub ns_per_contact_step_1: f64,
    /// ns per contact-step on 1 thread with the monomers renumbered along a Morton curve
    /// (`System::reorder_morton`), interleaved with the others.
    pub ns_per_contact_step_morton: f64,
    /// 2-thread speed-up (rate_2 / rate_1, interleaved in one run).
    pub speedup_2: f64,
    /// Process CPU time of the 2-thread run over that of the 1-thread run, same steps (all
    /// threads; Linux only, else NaN): the extra work of the parallel path. On a machine with
    /// two free cores the speed-up is about 2 / this.
    pub cpu_ratio_2: f64,
    pub memory: MemoryReport,
}

/// CPU time (user + system) of this process, all threads (s), from /proc/self/stat (Linux;
/// 10 ms resolution); `None` elsewhere.
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // fields after the command name (which is in parentheses and may contain spaces)
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, i.e. 11 and 12 after the name
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ is 100 on Linux
}

/// Ball radius (m) of the hcp benchmark ball with about `n` monomers.
pub fn ball_radius_for(n: usize) -> f64 {
    // 425 monomers at 5 µm (hcp at the equilibrium spacing); N ∝ r³
    5e-6 * (n as f64 / 425.0).cbrt()
}

/// Monomer-steps/s of the full Wada model (with damping) on hcp balls of about `sizes`
/// monomers, 1 thread and 2 threads, `rounds` interleaved rounds (fastest kept); each size runs
/// about `work` monomer-steps per round.
pub fn scaling(
    sizes: &[usize],
    work: f64,
    rounds: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<ScalingRow>> {
    let model = effect_configs()[4].1;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .map_err(|e| {
            crate::error::Error::param("threads", e.to_string(), "a rayon pool of 2 threads")
        })?;
    let mut out = vec![];
    for &n in sizes {
        let mut sims = vec![];
        // 1 thread, 2 threads, 1 thread in Morton order
        for (parallel, morton) in [(false, false), (true, false), (false, true)] {
            let mut ball = elastic_ball(&model, ball_radius_for(n))?;
            if morton {
                ball.reorder_morton();
            }
            sims.push(Simulation::new(
                ball,
                RunOptions {
                    dt: 5e-11,
                    skin: None,
                    backend: Backend::from_parallel(parallel),
                    kernel: KernelChoice::Specialized,
                },
            )?);
        }
        let monomers = sims[0].system.particles.len();
        let steps = ((work / monomers as f64).round() as u64).max(5);
        let mut best = [f64::INFINITY; 3];
        let mut cpu = [0.0; 3];
        for round in 0..=rounds {
            progress(&format!(
                "scaling: N = {monomers}, round {}/{} ({steps} steps on 1 and 2 threads, 1 in Morton order)",
                round + 1,
                rounds + 1
            ));
            for (k, sim) in sims.iter_mut().enumerate() {
                let c0 = process_cpu_seconds();
                let t = if k == 1 {
                    pool.install(|| time_steps(sim, steps))?
                } else {
                    time_steps(sim, steps)?
                };
                if round > 0 {
                    best[k] = best[k].min(t); // round 0 warms up
                    cpu[k] += match (c0, process_cpu_seconds()) {
                        (Some(a), Some(b)) => b - a,
                        _ => f64::NAN,
                    };
                }
            }
        }
        let contacts = sims[0].last.active;
        let rate = |t: f64| monomers as f64 * steps as f64 / t;
        out.push(ScalingRow {
            monomers,
            contacts,
            steps,
            monomer_steps_per_s_1: rate(best[0]),
            monomer_steps_per_s_2: rate(best[1]),
            ns_per_contact_step_1: best[0] * 1e9 / (steps as f64 * contacts.max(1) as f64),
            ns_per_contact_step_morton: best[2] * 1e9
                / (steps as f64 * sims[2].last.active.max(1) as f64),
            speedup_2: best[0] / best[1],
            cpu_ratio_2: cpu[1] / cpu[0],
            memory: memory_report(&sims[0]),
        });
    }
    Ok(out)
}

/// Text table of the scaling rows.
pub fn scaling_table(rows: &[ScalingRow]) -> String {
    let mut s = format!(
        "{:>8} {:>9} {:>6} {:>12} {:>12} {:>16} {:>16} {:>9} {:>10} {:>10}\n",
        "monomers",
        "contacts",
        "steps",
        "ns/contact",
        "(Morton)",
        "mon-steps/s (1)",
        "mon-steps/s (2)",
        "speed-up",
        "CPU (2/1)",
        "B/monomer"
    );
    for r in rows {
        s.push_str(&format!(
            "{:>8} {:>9} {:>6} {:>12.2} {:>12.2} {:>16.3e} {:>16.3e} {:>9.2} {:>10.2} {:>10.1}\n",
            r.monomers,
            r.contacts,
            r.steps,
            r.ns_per_contact_step_1,
            r.ns_per_contact_step_morton,
            r.monomer_steps_per_s_1,
            r.monomer_steps_per_s_2,
            r.speedup_2,
            r.cpu_ratio_2,
            r.memory.total_per_monomer
        ));
    }
    s.push_str("(full Wada model with damping, elastic hcp ball, lane kernels on where the CPU has AVX2; (Morton) = 1 thread with the \
                monomers renumbered along a Morton curve; (2) = parallel in a 2-thread pool, interleaved with (1); \
                CPU (2/1) = process CPU time of (2) over (1) for the same steps: the parallel path's extra work, so that \
                on two free cores the speed-up is about 2 / CPU (2/1); B/monomer = all heap bytes / monomers)\n");
    s
}

/// Two aggregates of one generator kind (seeds 1 and 2, `monomers_each` silica monomers each),
/// preset `seizinger_silicate`, head-on at `velocity` (m/s) from a 1e-10 m gap (the closest
/// monomers touch within a few steps), no stop rule: the benchmark collisions.
fn head_on_pair(
    kind: aggregate::Kind,
    monomers_each: usize,
    dt: f64,
    velocity: f64,
) -> Result<crate::experiment::aggregate_collision::AggregateCollision> {
    use crate::aggregate::{Geometry, Size, Spec};
    let preset = crate::preset::seizinger_silicate();
    let material = preset.material;
    let gen = |seed: u64| -> Result<Vec<Vector3<f64>>> {
        Ok(aggregate::generate(&Spec {
            kind,
            size: Size::Monomers(monomers_each),
            seed,
            geometry: Geometry::equilibrium(&material),
        })?
        .positions)
    };
    Ok(crate::experiment::aggregate_collision::AggregateCollision {
        material,
        model: preset.model(),
        projectile: gen(1)?,
        target: gen(2)?,
        orientation_projectile: UnitQuaternion::identity(),
        orientation_target: UnitQuaternion::identity(),
        velocity,
        impact_parameter: 0.0,
        dt,
        gap: 1e-10,
        time_cap: 0.0,
        hold_steps: 0,
        settle_time: 0.0,
        thresholds: Default::default(),
        record_every: 0,
        parallel: false,
        dump: None,
        order: crate::engine::system::ParticleOrder::Input,
    })
}

/// Result of the BAM2 collision benchmark (issue 6's Wada/Seizinger target scene).
#[derive(Debug, Clone, Serialize)]
pub struct Bam2Bench {
    /// Monomers in the two aggregates together.
    pub monomers: usize,
    /// Steps per round.
    pub steps: u64,
    /// Time step (s).
    pub dt: f64,
    /// Relative impact speed (m/s).
    pub velocity: f64,
    /// Live contacts at the start and at the end of a round.
    pub contacts_start: u32,
    pub contacts_end: u32,
    /// Fastest and median round, 1 thread (monomer-steps/s).
    pub monomer_steps_per_s: f64,
    pub monomer_steps_per_s_median: f64,
    /// The same without the energy booking (`KernelChoice::Unbooked`, same trajectory).
    pub monomer_steps_per_s_unbooked: f64,
    pub monomer_steps_per_s_unbooked_median: f64,
    /// Fastest round per contact-step, with the mean live contact count (ns).
    pub ns_per_contact_step: f64,
    /// Wall time of every round (s).
    pub round_seconds: Vec<f64>,
    /// Neighbour-list builds per round.
    pub neighbor_builds: u64,
}

/// Two BAM2 aggregates of `monomers_each` silica monomers (seeds 1 and 2) meeting head-on at
/// 1 m/s with the `seizinger_silicate` preset (Wada sliding/rolling/twisting, viscoelastic
/// damping), dt = 3e-10 s, 1 thread: `rounds` fresh runs of `steps` steps from first touch (the
/// fastest and the median are reported). 2000 steps cover 0.6 µm of approach, the early
/// compression of the contact zone.
pub fn bam2_collision(
    monomers_each: usize,
    steps: u64,
    rounds: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<Bam2Bench> {
    use crate::aggregate::Kind;
    use crate::experiment::aggregate_collision;
    if steps == 0 {
        return Err(crate::error::Error::param(
            "steps",
            "0",
            ">= 1 steps per round",
        ));
    }
    let (dt, velocity) = (3e-10, 1.0);
    // the closest monomers touch within the first step
    let collision = head_on_pair(Kind::Bam2, monomers_each, dt, velocity)?;
    let mut round_seconds = vec![];
    let mut unbooked_seconds = vec![];
    let (mut contacts_start, mut contacts_end, mut monomers, mut builds) = (0, 0, 0, 0);
    let mut contact_steps = 0.0;
    // rounds alternate the booking and the unbooked kernel
    for round in 0..2 * rounds.max(1) {
        progress(&format!(
            "bam2: round {}/{} ({})",
            round + 1,
            2 * rounds.max(1),
            if round % 2 == 0 { "booked" } else { "unbooked" }
        ));
        let unbooked = round % 2 == 1;
        let mut sim = Simulation::new(
            aggregate_collision::build(&collision)?,
            RunOptions {
                dt,
                skin: None,
                backend: Backend::Serial,
                kernel: if unbooked {
                    KernelChoice::Unbooked
                } else {
                    KernelChoice::Specialized
                },
            },
        )?;
        monomers = sim.system.particles.len();
        contacts_start = sim.last.active;
        let builds0 = sim.neighbors.builds;
        let mut live = 0u64;
        let t0 = Instant::now();
        let to = sim.step + steps;
        sim.run_until(
            Stop::Steps(to),
            &mut [&mut EachStep(|sim: &Simulation| {
                live += sim.last.active as u64
            })],
        )?;
        let t = t0.elapsed().as_secs_f64();
        if unbooked {
            unbooked_seconds.push(t);
            continue;
        }
        round_seconds.push(t);
        contacts_end = sim.last.active;
        builds = sim.neighbors.builds - builds0;
        contact_steps = live as f64;
    }
    let mut sorted = round_seconds.clone();
    sorted.sort_by(f64::total_cmp);
    let mut unbooked = unbooked_seconds;
    unbooked.sort_by(f64::total_cmp);
    let rate = |t: f64| monomers as f64 * steps as f64 / t;
    Ok(Bam2Bench {
        monomers,
        steps,
        dt,
        velocity,
        contacts_start,
        contacts_end,
        monomer_steps_per_s: rate(sorted[0]),
        monomer_steps_per_s_median: rate(sorted[sorted.len() / 2]),
        monomer_steps_per_s_unbooked: rate(unbooked[0]),
        monomer_steps_per_s_unbooked_median: rate(unbooked[unbooked.len() / 2]),
        ns_per_contact_step: sorted[0] * 1e9 / contact_steps.max(1.0),
        round_seconds,
        neighbor_builds: builds,
    })
}

/// One configuration of [`study_collision`]: threads, booking, and the rate of its fastest round.
#[derive(Debug, Clone, Serialize)]
pub struct StudyRow {
    /// Worker threads (1: serial backend; 2: the team backend in a 2-thread pool).
    pub threads: usize,
    /// Energy booking on (the production kernel) or off.
    pub booked: bool,
    /// Monomers renumbered along a Morton curve before the run ([`System::reorder_morton`]).
    pub morton: bool,
    /// The lane kernel on (`engine::forces::lanes`; the same bits as off).
    pub lanes: bool,
    /// Share of the live contacts that the lane kernel evaluated in the last step of the
    /// fastest round (0 with the kernel off).
    pub lane_share: f64,
    /// Monomer-steps per second of wall time, fastest round.
    pub monomer_steps_per_s: f64,
    /// Wall time of every round (s).
    pub round_seconds: Vec<f64>,
}

/// Result of `dustmd bench --study` (issue 10 item 5).
#[derive(Debug, Clone, Serialize)]
pub struct StudyBench {
    /// Monomers in the scene (both bodies).
    pub monomers: usize,
    /// Live contacts at the start of a round.
    pub contacts: u32,
    pub steps: u64,
    /// Time step (s) and impact speed (m/s).
    pub dt: f64,
    pub velocity: f64,
    pub rows: Vec<StudyRow>,
    /// Two independent 1-thread runs (booked, lanes on) at the same time, their rates summed,
    /// fastest round: the machine's ceiling for 2 threads (monomer-steps/s).
    pub ceiling_two_runs: f64,
}

/// The study scene of issue 14 in one collision: two hcp lattice aggregates of
/// `monomers_each` silica monomers, filling 0.55, preset `seizinger_silicate`, dt 2e-10 s,
/// head-on at 0.03 m/s from a 1e-10 m gap. Each configuration (1 thread booked and unbooked,
/// 2 threads booked, each with the lane kernel off and on, and 1 thread booked with the
/// monomers in Morton order and lanes on) runs `steps` steps from the same initial state,
/// `rounds` times, interleaved; the fastest round counts.
pub fn study_collision(
    monomers_each: usize,
    steps: u64,
    rounds: usize,
    progress: &mut dyn FnMut(&str),
) -> Result<StudyBench> {
    use crate::aggregate::{Kind, Packing};
    use crate::experiment::aggregate_collision;
    if steps == 0 || monomers_each == 0 {
        return Err(crate::error::Error::param(
            "steps, monomers",
            format!("{steps} steps, {monomers_each} monomers"),
            ">= 1 of each",
        ));
    }
    let (dt, velocity) = (2e-10, 0.03);
    let lattice = Kind::Lattice {
        packing: Packing::Hcp,
        filling: Some(0.55),
    };
    let collision = head_on_pair(lattice, monomers_each, dt, velocity)?;
    let initial = aggregate_collision::build(&collision)?;
    let mut initial_morton = initial.clone();
    initial_morton.reorder_morton();
    // (threads, booked, Morton order, lane kernel)
    let configs = [
        (1, true, false, false),
        (1, true, false, true),
        (1, false, false, false),
        (1, false, false, true),
        (2, true, false, false),
        (2, true, false, true),
        (1, true, true, true),
    ];
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .map_err(|e| crate::error::Error::param("threads", e.to_string(), "a 2-thread pool"))?;
    let mut rows: Vec<StudyRow> = configs
        .iter()
        .map(|&(threads, booked, morton, lanes)| StudyRow {
            threads,
            booked,
            morton,
            lanes,
            lane_share: 0.0,
            monomer_steps_per_s: 0.0,
            round_seconds: vec![],
        })
        .collect();
    let (mut monomers, mut contacts) = (0, 0);
    let mut ceiling_two_runs: f64 = 0.0;
    let one_run = || -> Result<f64> {
        let mut sim = Simulation::new(initial.clone(), RunOptions::new(dt, Backend::Serial))?;
        let t0 = Instant::now();
        sim.advance(steps)?;
        Ok(sim.system.particles.len() as f64 * steps as f64 / t0.elapsed().as_secs_f64())
    };
    for round in 0..rounds.max(1) {
        progress(&format!(
            "study: round {}/{}, two 1-thread runs at once (the ceiling)",
            round + 1,
            rounds.max(1)
        ));
        let (r1, r2) = std::thread::scope(|s| {
            let h1 = s.spawn(one_run);
            let h2 = s.spawn(one_run);
            (h1.join(), h2.join())
        });
        let panicked = || crate::error::Error::param("bench", "a ceiling run panicked", "");
        ceiling_two_runs =
            ceiling_two_runs.max(r1.map_err(|_| panicked())?? + r2.map_err(|_| panicked())??);
        for row in rows.iter_mut() {
            progress(&format!(
                "study: round {}/{}, {} thread(s), {}, lanes {}",
                round + 1,
                rounds.max(1),
                row.threads,
                if row.booked { "booked" } else { "unbooked" },
                if row.lanes { "on" } else { "off" }
            ));
            let opts = RunOptions {
                kernel: if row.booked {
                    KernelChoice::Specialized
                } else {
                    KernelChoice::Unbooked
                },
                ..RunOptions::new(
                    dt,
                    if row.threads > 1 {
                        Backend::Team
                    } else {
                        Backend::Serial
                    },
                )
            };
            let (t, share) = pool.install(|| -> Result<(f64, f64)> {
                let system = if row.morton {
                    &initial_morton
                } else {
                    &initial
                };
                let mut sim = Simulation::new(system.clone(), opts)?;
                sim.set_lane_kernel(row.lanes);
                monomers = sim.system.particles.len();
                contacts = sim.last.active;
                let t0 = Instant::now();
                sim.advance(steps)?;
                let t = t0.elapsed().as_secs_f64();
                Ok((
                    t,
                    sim.last.lane_contacts as f64 / sim.last.active.max(1) as f64,
                ))
            })?;
            if row.round_seconds.iter().all(|&r| t < r) {
                row.lane_share = share;
            }
            row.round_seconds.push(t);
        }
    }
    for row in rows.iter_mut() {
        let fastest = row
            .round_seconds
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        row.monomer_steps_per_s = monomers as f64 * steps as f64 / fastest;
    }
    Ok(StudyBench {
        monomers,
        contacts,
        steps,
        dt,
        velocity,
        rows,
        ceiling_two_runs,
    })
}

/// Text report of [`study_collision`].
pub fn study_table(r: &StudyBench) -> String {
    use std::fmt::Write;
    let mut s = format!(
        "scene: two hcp lattice aggregates (filling 0.55), {} monomers, {} contacts, head-on at {} m/s, seizinger_silicate (Wada), dt {:.0e} s, {} steps per round, fastest of {} interleaved rounds\n",
        r.monomers,
        r.contacts,
        r.velocity,
        r.dt,
        r.steps,
        r.rows.first().map_or(0, |row| row.round_seconds.len())
    );
    for row in &r.rows {
        let _ = writeln!(
            s,
            "{:<48} {:>14.4e} monomer-steps/s{}",
            format!(
                "dustmd, {} thread{}, {}, lanes {}{}",
                row.threads,
                if row.threads > 1 { "s" } else { "" },
                if row.booked {
                    "booked"
                } else {
                    "no energy booking"
                },
                if row.lanes { "on" } else { "off" },
                if row.morton { ", Morton order" } else { "" }
            ),
            row.monomer_steps_per_s,
            if row.lanes {
                format!(
                    " ({:.1} % of the contacts in lanes)",
                    100.0 * row.lane_share
                )
            } else {
                String::new()
            }
        );
    }
    let find = |threads: usize, booked: bool, lanes: bool| {
        r.rows
            .iter()
            .find(|x| x.threads == threads && x.booked == booked && x.lanes == lanes && !x.morton)
            .map(|x| x.monomer_steps_per_s)
    };
    for (what, threads, booked) in [
        ("lanes on / off, 1 thread, booked", 1, true),
        ("lanes on / off, 1 thread, no booking", 1, false),
        ("lanes on / off, 2 threads, booked", 2, true),
    ] {
        if let (Some(on), Some(off)) = (find(threads, booked, true), find(threads, booked, false)) {
            let _ = writeln!(s, "{what:<48} {:>14.2}", on / off);
        }
    }
    for lanes in [false, true] {
        if let (Some(one), Some(two)) = (find(1, true, lanes), find(2, true, lanes)) {
            let _ = writeln!(
                s,
                "{:<48} {:>14.2}",
                format!(
                    "2 threads / 1 thread (booked, lanes {})",
                    if lanes { "on" } else { "off" }
                ),
                two / one
            );
        }
    }
    let _ = writeln!(
        s,
        "{:<48} {:>14.4e} monomer-steps/s",
        "ceiling: two 1-thread runs at once (lanes on)", r.ceiling_two_runs
    );
    if let Some(two) = find(2, true, true) {
        let _ = writeln!(
            s,
            "{:<48} {:>14.2}",
            "2 threads / ceiling (booked, lanes on)",
            two / r.ceiling_two_runs
        );
    }
    if !crate::engine::forces::lanes::available() {
        s.push_str(
            "(this CPU has no AVX2, or DUSTMD_LANES=0: the lanes-on rows ran the scalar kernel)\n",
        );
    }
    s
}

/// Text report of the BAM2 benchmark.
pub fn bam2_table(r: &Bam2Bench) -> String {
    format!(
        "scene: two BAM2 aggregates, {} monomers, head-on at {} m/s, seizinger_silicate (Wada), dt {:.0e} s, {} steps per round, 1 thread\n\
         {:<34} {:>8} -> {}\n{:<34} {:>14.4e} monomer-steps/s (median {:.4e}, {} rounds)\n\
         {:<34} {:>14.4e} monomer-steps/s (median {:.4e})\n\
         {:<34} {:>14.2}\n{:<34} {:>14}\n",
        r.monomers, r.velocity, r.dt, r.steps,
        "live contacts (start -> end)", r.contacts_start, r.contacts_end,
        "dustmd, 1 thread (fastest round)", r.monomer_steps_per_s, r.monomer_steps_per_s_median,
        r.round_seconds.len(),
        "  without energy booking", r.monomer_steps_per_s_unbooked,
        r.monomer_steps_per_s_unbooked_median,
        "ns per contact-step", r.ns_per_contact_step,
        "neighbour builds per round", r.neighbor_builds,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn study_bench_runs_every_configuration_on_the_same_scene() {
        let r = study_collision(60, 5, 1, &mut |_| {}).unwrap();
        assert!(r.monomers >= 100, "{}", r.monomers);
        assert_eq!(r.rows.len(), 7);
        assert_eq!(r.rows.iter().filter(|x| x.morton).count(), 1);
        assert_eq!(r.rows.iter().filter(|x| x.lanes).count(), 4);
        assert!(r.ceiling_two_runs.is_finite() && r.ceiling_two_runs > 0.0);
        assert!(r.rows.iter().all(|x| x.round_seconds.len() == 1
            && x.monomer_steps_per_s.is_finite()
            && x.monomer_steps_per_s > 0.0));
        let t = study_table(&r);
        assert!(
            t.contains("2 threads / 1 thread")
                && t.contains("no energy booking")
                && t.contains("Morton order")
                && t.contains("lanes on / off")
                && t.contains("2 threads / ceiling"),
            "{t}"
        );
        assert!(study_collision(60, 0, 1, &mut |_| {}).is_err());
    }

    /// The benchmark ball is the library generator's full hcp lattice (no site left out, so no
    /// draw of the generator matters), centred, every lattice contact at the JKR equilibrium.
    #[test]
    fn benchmark_ball_is_the_full_lattice_of_the_generator() {
        let m = Material::SILICA;
        let (radius, model) = (3e-6, effect_configs()[0].1);
        let ball = elastic_ball(&model, radius).unwrap();
        let g = aggregate::Geometry::equilibrium(&m);
        let other_seed = aggregate::generate(&aggregate::Spec {
            kind: aggregate::Kind::Lattice {
                packing: aggregate::Packing::Hcp,
                filling: None,
            },
            size: aggregate::Size::Diameter(2.0 * (radius + m.radius)),
            seed: BALL_SEED + 1,
            geometry: g,
        })
        .unwrap();
        assert_eq!(ball.particles.position, other_seed.positions);
        let n = ball.particles.len();
        let com = ball.particles.position.iter().sum::<Vector3<f64>>() / n as f64;
        assert!(com.norm() < 1e-12 * radius, "centre of mass at {com}");
        // no pair closer than d = 2r − δ0, and the lattice neighbours exactly at d: every
        // contact starts at δ0, and a connected ball of n monomers has at least n − 1
        let d = g.contact_distance;
        let p = &ball.particles.position;
        let mut at_equilibrium = 0;
        for i in 0..n {
            for j in i + 1..n {
                let s = (p[i] - p[j]).norm();
                assert!(
                    s > d * (1.0 - 1e-12),
                    "pair {i}, {j} closer than d: {s:e} m"
                );
                if s < d * (1.0 + 1e-12) {
                    at_equilibrium += 1;
                }
            }
        }
        assert!(
            at_equilibrium >= n - 1,
            "{at_equilibrium} contacts for {n} monomers"
        );
    }
}
