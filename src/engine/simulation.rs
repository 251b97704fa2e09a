//! The run driver: particles + neighbour list + contact list + integrator + energy budget.

pub use crate::engine::backend::Backend;
use crate::engine::contact_list::ContactList;
pub use crate::engine::forces::KernelChoice;
use crate::engine::forces::{self, ForceBuffers, StepTotals};
use crate::engine::integrate;
use crate::engine::neighbor::NeighborList;
use crate::engine::observe::{kinetic_energy, Dissipation, EnergyBudget};
use crate::engine::system::System;
use crate::error::{Error, Result};

/// Options of a simulation that are not part of the physics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Time step (s).
    pub dt: f64,
    /// Verlet skin (m); `None`: 0.1 × smallest radius, at least 4 × the largest break distance.
    pub skin: Option<f64>,
    /// How the force pass and the integrator run (results are identical on every backend).
    pub backend: Backend,
    /// Which compiled contact kernel runs the steps (the t = 0 set-up evaluation always books,
    /// so that E(0) is known whichever kernel runs).
    pub kernel: KernelChoice,
}

impl RunOptions {
    /// Options with time step `dt` (s), the default skin, `backend` and the production kernel.
    pub fn new(dt: f64, backend: Backend) -> Self {
        RunOptions {
            dt,
            skin: None,
            backend,
            kernel: KernelChoice::Specialized,
        }
    }
}

/// A running simulation.
#[derive(Debug, Clone)]
pub struct Simulation {
    pub system: System,
    pub neighbors: NeighborList,
    pub contacts: ContactList,
    /// Time step (s).
    pub dt: f64,
    /// Steps done.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Dissipated so far, per channel (J).
    pub dissipated: Dissipation,
    /// Totals of the last force evaluation. Its stored normal and spring energies are summed
    /// only on steps that follow a read of the budget (and at t = 0); read them through
    /// [`Simulation::energy`], which sums them from the state otherwise (the same bits).
    pub last: StepTotals,
    /// Step at which `last` got its stored energies (None: not since the state was set).
    stored_at: Option<u64>,
    /// The budget was read since the last step ([`Simulation::energy`]): the next step sums
    /// the stored energies in its force pass (cheaper than a second pass when a caller reads
    /// every step; either way the same bits).
    budget_read: ReadFlag,
    /// How the steps execute (chosen at construction).
    backend: Backend,
    /// Which compiled contact kernel runs the steps (chosen at construction).
    kernel: KernelChoice,
    /// Contacts created / broken so far (not counting those present at t = 0).
    pub contacts_made: u64,
    pub contacts_broken: u64,
    buffers: ForceBuffers,
}

/// A flag set through `&self` (thread-safe, cloned by value).
#[derive(Debug, Default)]
struct ReadFlag(std::sync::atomic::AtomicBool);

impl Clone for ReadFlag {
    fn clone(&self) -> Self {
        ReadFlag(std::sync::atomic::AtomicBool::new(self.get()))
    }
}

impl ReadFlag {
    fn get(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::Relaxed)
    }
    fn set(&self, v: bool) {
        self.0.store(v, std::sync::atomic::Ordering::Relaxed)
    }
}

/// Worker threads accepted per available core ([`check_threads`]).
pub const MAX_THREADS_PER_CORE: usize = 4;

/// Check a worker-thread count: 1 ..= [`MAX_THREADS_PER_CORE`] × the cores of
/// `std::thread::available_parallelism` (more threads than that only add contention; 100000
/// would exhaust the process's memory in stacks). `name` is the flag in the message.
pub fn check_threads(name: &str, threads: usize) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let max = MAX_THREADS_PER_CORE * cores;
    if (1..=max).contains(&threads) {
        Ok(())
    } else {
        Err(Error::param(
            name,
            format!("{threads} threads"),
            format!("1 <= threads <= {max} ({MAX_THREADS_PER_CORE} x the {cores} available cores)"),
        ))
    }
}

impl Simulation {
    /// Validate the initial state and time step, build neighbours, evaluate the t = 0 forces.
    pub fn new(system: System, opts: RunOptions) -> Result<Self> {
        let n = system.particles.len();
        if let Err((slot, msg)) = system.model.spec.validate() {
            return Err(Error::param(
                slot,
                msg,
                "see the scene format in the README",
            ));
        }
        system
            .model
            .check_pairs()
            .map_err(|m| Error::param("model.normal", m, "see physics.md §6"))?;
        if !(opts.dt.is_finite() && opts.dt > 0.0) {
            return Err(Error::param(
                "dt",
                format!("{}", opts.dt),
                "a finite time step > 0 s",
            ));
        }
        let limit = system.model.step_limit();
        if opts.dt > limit.dt {
            return Err(Error::TimeStepTooLarge {
                dt: opts.dt,
                limit: limit.dt,
                reason: limit.reason,
            });
        }
        for k in 0..n {
            let p = &system.particles;
            let finite = |v: &nalgebra::Vector3<f64>| v.iter().all(|c| c.is_finite());
            if !(finite(&p.position[k]) && finite(&p.velocity[k]) && finite(&p.omega[k])) {
                return Err(Error::InitialState(format!(
                    "particle {k} has a non-finite position, velocity or angular velocity"
                )));
            }
        }
        let brk = system.model.max_break_distance();
        let skin = system.model.skin(opts.skin);
        if !(skin.is_finite() && skin > brk) {
            return Err(Error::param(
                "skin",
                format!("{skin:.4e} m is not larger than the break distance {brk:.4e} m"),
                format!("skin > {brk:.4e} m (contacts must stay in the neighbour list)"),
            ));
        }
        let mut sim = Simulation {
            contacts: ContactList::new(system.model.history_layout()),
            neighbors: NeighborList::new(skin),
            system,
            dt: opts.dt,
            step: 0,
            time: 0.0,
            dissipated: Dissipation::default(),
            last: StepTotals::default(),
            stored_at: None,
            budget_read: ReadFlag::default(),
            backend: opts.backend,
            kernel: opts.kernel,
            contacts_made: 0,
            contacts_broken: 0,
            buffers: ForceBuffers::default(),
        };
        sim.rebuild();
        sim.check_initial_overlaps()?;
        // the set-up evaluation books whatever kernel runs the steps (the same forces): E(0)
        let (last, stored) = forces::evaluate(
            &mut sim.system,
            &mut sim.contacts,
            sim.dt,
            false,
            true,
            sim.backend,
            KernelChoice::Specialized,
            &mut sim.buffers,
        );
        sim.last = last;
        sim.stored_at = stored.then_some(0);
        sim.check_finite()?;
        Ok(sim)
    }

    fn rebuild(&mut self) {
        let p = &self.system.particles;
        self.neighbors.build(&p.position, &p.radius);
        let lost = self.contacts.adopt(&self.neighbors, p.len());
        debug_assert_eq!(lost, 0, "contacts lost at a neighbour rebuild");
    }

    fn check_initial_overlaps(&self) -> Result<()> {
        let p = &self.system.particles;
        for k in 0..self.contacts.len() {
            let a = self.contacts.i()[k] as usize;
            let b = self.contacts.j()[k] as usize;
            let d = (p.position[a] - p.position[b]).norm();
            let rsum = p.radius[a] + p.radius[b];
            if d <= 1e-6 * rsum {
                return Err(Error::InitialState(format!(
                    "particles {a} and {b} are at the same position (distance {d:.3e} m)"
                )));
            }
            let deep = 0.05 * p.radius[a].min(p.radius[b]);
            if rsum - d > deep {
                return Err(Error::InitialState(format!(
                    "particles {a} and {b} overlap by {:.4e} m, more than 5% of the smaller radius ({deep:.4e} m); \
                     separate them (contacts start at most at equilibrium overlap)",
                    rsum - d
                )));
            }
        }
        Ok(())
    }

    fn check_finite(&self) -> Result<()> {
        let p = &self.system.particles;
        let bad = |v: &nalgebra::Vector3<f64>| !v.iter().all(|c| c.is_finite());
        // the state first (it is where a non-finite number originates), then the forces
        let checks: [(&'static str, &[nalgebra::Vector3<f64>]); 5] = [
            ("position", &p.position),
            ("velocity", &p.velocity),
            ("angular velocity", &p.omega),
            ("force", &p.force),
            ("torque", &p.torque),
        ];
        for (quantity, values) in checks {
            if let Some(k) = values.iter().position(bad) {
                return Err(Error::NonFinite {
                    step: self.step,
                    particle: k,
                    quantity,
                });
            }
        }
        Ok(())
    }

    /// Advance one time step.
    pub fn step(&mut self) -> Result<()> {
        let dt = self.dt;
        let n = self.system.particles.len();
        let reference = self.neighbors.reference();
        let built = reference.len() == n;
        // the integrator shares the force pass's thread team when there is one (same bits)
        let orientations = self.system.reads_orientations();
        // (the integrator's lanes follow the lane kernel's switch)
        let lanes = self.buffers.lanes_on();
        let team = self.buffers.team(self.backend);
        let drift = match team {
            Some(team) => integrate::first_half_checked_team(
                &mut self.system.particles,
                dt,
                Some(reference),
                orientations,
                lanes,
                team,
            ),
            None => integrate::first_half_checked(
                &mut self.system.particles,
                dt,
                self.backend.is_parallel(),
                Some(reference),
                orientations,
                lanes,
            ),
        };
        self.step += 1;
        self.time = self.step as f64 * dt;
        // rebuild when some particle moved more than skin/2 since the last build (as
        // `NeighborList::needs_rebuild`, from the displacements of the drift pass)
        if !built || drift.max_displacement2 > self.neighbors.rebuild_limit2() {
            self.rebuild();
        }
        // a caller that read the budget after the last step will likely read it after this one
        let store = self.budget_read.get();
        self.budget_read.set(false);
        let (t, stored) = forces::evaluate(
            &mut self.system,
            &mut self.contacts,
            dt,
            true,
            store,
            self.backend,
            self.kernel,
            &mut self.buffers,
        );
        self.stored_at = stored.then_some(self.step);
        let team = self.buffers.team(self.backend);
        let kick_finite = match team {
            Some(team) => integrate::second_half_team(&mut self.system.particles, dt, team),
            None => {
                integrate::second_half(&mut self.system.particles, dt, self.backend.is_parallel())
            }
        };
        self.dissipated.add(&t.dissipated);
        self.contacts_made += t.made as u64;
        self.contacts_broken += t.broken as u64;
        self.last = t;
        // the passes above tested every position, velocity, ω, force and torque; only a
        // failure needs the scan that names the first offender
        if drift.finite && kick_finite {
            Ok(())
        } else {
            self.check_finite()
        }
    }

    /// The energy budget now (J). The stored energies come from the last force pass when it
    /// summed them, else from [`forces::stored_energies`] over the current state (the same
    /// bits: the positions and contact states are those the pass left).
    pub fn energy(&self) -> EnergyBudget {
        self.budget_read.set(true);
        let (kt, kr) = kinetic_energy(&self.system.particles);
        let (stored_normal, stored_springs) = match self.stored_at {
            Some(s) if s == self.step => (self.last.stored_normal, self.last.stored_springs),
            // (a law without a state-function potential always sums them in the pass)
            _ => forces::stored_energies(&self.system, &self.contacts)
                .unwrap_or((self.last.stored_normal, self.last.stored_springs)),
        };
        EnergyBudget {
            kinetic_translation: kt,
            kinetic_rotation: kr,
            stored_normal,
            stored_springs,
            dissipated: self.dissipated,
        }
    }

    /// The state was replaced (a restart): [`Simulation::energy`] sums the stored energies from
    /// it rather than taking those of the last force pass.
    pub(crate) fn forget_stored_energies(&mut self) {
        self.stored_at = None;
    }

    /// Heap bytes of the force pass buffers (per-chunk totals, the parallel path's per-pair
    /// outputs).
    pub fn force_buffer_bytes(&self) -> usize {
        self.buffers.heap_bytes()
    }

    /// [`Simulation::force_buffer_bytes`] split into per-pair buffers (outputs, chunk totals)
    /// and per-particle ones (the rotation matrices of the Wada pointers).
    pub fn force_buffer_bytes_split(&self) -> (usize, usize) {
        self.buffers.heap_bytes_split()
    }

    /// The force pass buffers (tests inspect the parallel path's pair partition).
    #[doc(hidden)]
    pub fn force_buffers(&self) -> &ForceBuffers {
        &self.buffers
    }

    /// The execution backend chosen at construction.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The contact kernel chosen at construction.
    pub fn kernel(&self) -> KernelChoice {
        self.kernel
    }

    /// Switch the lane kernel (`engine::forces::lanes`: blocks of 4 contacts in AVX2 registers,
    /// the same bits as the scalar kernel) on or off for the following steps. On by default;
    /// it runs only where the CPU has AVX2 and the model has a lane form (a JKR normal law with
    /// the full Wada slot set, or with LAMMPS mindlin + sds + marshall), and `DUSTMD_LANES=0`
    /// switches it off for the whole process.
    pub fn set_lane_kernel(&mut self, on: bool) {
        self.buffers.lanes_off = !on;
    }

    /// True when the last force pass ran the lane kernel.
    pub fn ran_lane_kernel(&self) -> bool {
        self.buffers.ran_lanes
    }

    /// Pull-off force of the first pair type (N), for reporting.
    pub fn reference_pull_off_force(&self) -> f64 {
        self.system.model.pull_off_force(0)
    }
}
