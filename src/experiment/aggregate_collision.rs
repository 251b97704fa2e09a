//! Collision of two aggregates (physics.md §9): placement in the centre-of-mass frame, run
//! until separated or stuck, outcome, restitution with rotation, dissipation per channel.

use crate::contact::ContactModel;
use crate::engine::observe::{Channel, Dissipation};
use crate::engine::pipeline::{ContactEvent, Control, Extremes, Observer, Stop};
use crate::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
use crate::engine::system::{ParticleOrder, ParticleSpec, ParticleType, System};
use crate::error::{Error, Result};
use crate::experiment::run::{DriftTracker, EnergyDrift};
use crate::fragments::{self, Classification, OutcomeThresholds};
use crate::material::Material;
use crate::output::dump::Frames;
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use std::time::Instant;

pub mod checkpoint;
pub use checkpoint::{CheckpointEvery, CollisionCheckpoint};

/// Motion per step at the impact speed allowed by the default dt of an aggregate collision, in
/// units of δ_c (δ_y for Thornton–Ning): `dt <= 0.5 δ_c / v`. The monomer rule
/// ([`crate::experiment::collide::DT_PER_CRITICAL_OVERLAP`], 0.005) is set for the break error
/// of e; for aggregates the budget is what degrades first. Measured on two 100-monomer BPCA
/// aggregates (JKR, final drift in K0): 10 m/s: 5.4e-10 s (the old period-only default,
/// 39 δ_c per step) −6.1e-2, 1.4e-10 s −8.9e-4, 6.9e-12 s (0.5 δ_c/v) 2.4e-5; 1 m/s: 1.4e-10 s
/// 4.4e-3, 6.9e-11 s (0.5 δ_c/v) 1.9e-3; 100 m/s: 5.4e-10 s −1.8e-1, 5e-12 s 2.1e-6.
pub const DT_PER_CRITICAL_OVERLAP: f64 = 0.5;

/// Fraction of the fastest oscillation period that `collide --projectile/--target` uses as its
/// default time step.
pub const AGGREGATE_DT_PERIOD_FRACTION: f64 = 0.05;

/// Default dt (s) of `collide --projectile/--target` by the period rule:
/// [`AGGREGATE_DT_PERIOD_FRACTION`] × the fastest (damped) oscillation period.
pub fn aggregate_default_dt(material: &Material, model: &ContactModel) -> f64 {
    AGGREGATE_DT_PERIOD_FRACTION
        * crate::contact::ResolvedModel::single(*material, *model).fastest_period()
}

/// Default time step (s) of an aggregate collision at relative speed v (m/s):
/// `min(AGGREGATE_DT_PERIOD_FRACTION × fastest period, DT_PER_CRITICAL_OVERLAP × δ_c / v)`
/// (the period part is [`aggregate_default_dt`]).
pub fn default_dt(material: &Material, model: &ContactModel, velocity: f64) -> f64 {
    let by_period = aggregate_default_dt(material, model);
    let (dc, _) = crate::contact::ResolvedModel::single(*material, *model).overlap_scale(0);
    if velocity > 0.0 && dc > 0.0 {
        by_period.min(DT_PER_CRITICAL_OVERLAP * dc / velocity)
    } else {
        by_period
    }
}

/// Parameters of one aggregate collision (SI).
#[derive(Debug, Clone)]
pub struct AggregateCollision {
    pub material: Material,
    pub model: ContactModel,
    /// Monomer centres of the projectile (body 0) and target (body 1), any frame (m).
    pub projectile: Vec<Vector3<f64>>,
    pub target: Vec<Vector3<f64>>,
    /// Orientations applied about each body's centre of mass.
    pub orientation_projectile: UnitQuaternion<f64>,
    pub orientation_target: UnitQuaternion<f64>,
    /// Relative speed along x (m/s).
    pub velocity: f64,
    /// Impact parameter along y (m).
    pub impact_parameter: f64,
    /// Time step (s).
    pub dt: f64,
    /// Initial surface gap between the closest monomers (m).
    pub gap: f64,
    /// Simulated time after first contact after which the pair counts as stuck (s).
    pub time_cap: f64,
    /// Separated: apart and receding for this many steps.
    pub hold_steps: u64,
    /// Stuck: one component, no contact change for this long (s).
    pub settle_time: f64,
    pub thresholds: OutcomeThresholds,
    /// Record the dissipation channels every this many steps (0 = never).
    pub record_every: u64,
    pub parallel: bool,
    /// Trajectory (file, every N steps, format and units), readable by OVITO/ASE/ParaView;
    /// atom ids 1..N (projectile file order, then target), type 1 = projectile, 2 = target.
    pub dump: Option<crate::output::dump::DumpTarget>,
    /// How the run numbers the monomers ([`ParticleOrder::Morton`]: faster at large N, other
    /// round-off); outputs keep the input's atom ids either way.
    pub order: ParticleOrder,
}

/// One sample of the dissipation channels over time.
///
/// Columns: time, contacts, one per [`crate::channel::Channel`] (its name), kinetic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelSample {
    pub time: f64,
    pub contacts: u32,
    /// Dissipated so far, per channel (J).
    pub dissipated: Dissipation,
    pub kinetic: f64,
}

impl serde::Serialize for ChannelSample {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("ChannelSample", 3 + Channel::COUNT)?;
        s.serialize_field("time", &self.time)?;
        s.serialize_field("contacts", &self.contacts)?;
        for (c, x) in self.dissipated.iter() {
            s.serialize_field(c.name(), &x)?;
        }
        s.serialize_field("kinetic", &self.kinetic)?;
        s.end()
    }
}

/// Result of an aggregate collision.
#[derive(Debug, Clone, Serialize)]
pub struct AggregateCollisionResult {
    pub outcome: String,
    pub fragment_sizes: Vec<usize>,
    pub largest_below_half_projectile: bool,
    pub v_in: f64,
    pub impact_parameter: f64,
    /// Translational and rotation-including coefficients of restitution (bounces only; NaN otherwise).
    pub e_v: f64,
    pub e: f64,
    pub v_eff: f64,
    pub n_projectile: usize,
    pub n_target: usize,
    pub steps: u64,
    pub dt: f64,
    pub time: f64,
    /// "separated", "settled" (stuck, no contact change for settle_time) or "time_cap".
    pub stopped_by: String,
    pub time_cap: f64,
    /// Settle time used (s).
    pub settle_time: f64,
    pub dissipated: Dissipation,
    pub initial_kinetic_energy: f64,
    /// Drift of the energy budget K + U + D in units of K0 (sampled every step).
    pub energy_drift: EnergyDrift,
    pub channels: Vec<ChannelSample>,
    pub wall_time_s: f64,
    /// Largest tensile normal force on any contact during the run (N).
    pub max_tensile_force: f64,
    /// Deepest overlap of any contact during the run (m).
    pub max_overlap: f64,
    /// Contacts between the two bodies made and broken during the run, the most alive at once,
    /// and the time from the first made to the last broken (or to the end while any is alive,
    /// s).
    pub inter_body_made: u64,
    pub inter_body_broken: u64,
    pub inter_body_peak: usize,
    pub contact_duration: f64,
    /// Verlet skin of the neighbour list (m) and how often the list was built.
    pub skin: f64,
    pub neighbor_builds: u64,
}

fn centred(xs: &[Vector3<f64>], q: &UnitQuaternion<f64>) -> Vec<Vector3<f64>> {
    let c = xs.iter().fold(Vector3::zeros(), |a, x| a + x) / xs.len() as f64;
    xs.iter().map(|x| q.transform_vector(&(x - c))).collect()
}

/// Smallest surface gap between the monomers of `a` and those of `b` shifted by `offset` (m).
/// Exact: pairs closer than a cell edge of 4r are found through a cell grid of the shifted `b`
/// (O(N)); only when no pair is that close are all pairs compared (O(N²), the same minimum).
fn min_gap(a: &[Vector3<f64>], b: &[Vector3<f64>], offset: &Vector3<f64>, r: f64) -> f64 {
    let h = 4.0 * r;
    let shifted: Vec<Vector3<f64>> = b.iter().map(|y| y + offset).collect();
    let grid = crate::aggregate::grid::Grid::from_points(h, &shifted);
    let mut best = f64::INFINITY;
    for x in a {
        grid.for_each_near(&grid.cell_of(x), 1, |k| {
            best = best.min((shifted[k as usize] - x).norm_squared());
        });
    }
    if best >= h * h {
        for x in a {
            for y in &shifted {
                best = best.min((y - x).norm_squared());
            }
        }
    }
    best.sqrt() - 2.0 * r
}

/// Surface gap the two largest fragments must exceed, with no contact between them and
/// receding, to count as separated (m): 10 nm ≈ 70 δ_c of silica, the gap the DustSimulation
/// protocol uses (shared/reference-data/dustsimulation/README.md).
pub const SEPARATION_GAP: f64 = 1e-8;

/// Slowest rebound the derived time cap waits for, as a fraction of the impact speed.
pub const SLOWEST_REBOUND: f64 = 0.05;
/// Time cap after first contact in body crossing times ([`StopTimes::crossing`]).
pub const CAP_CROSSINGS: f64 = 60.0;
/// Settle time in body crossing times.
pub const SETTLE_CROSSINGS: f64 = 6.0;
/// Floors of the derived times (s): the fixed defaults used before, checked on the
/// 2000-monomer study; small bodies of soft models (the LAMMPS family's rolling springs are
/// ~20x slower than the normal one) need them, the crossing time alone is too short there.
pub const TIME_CAP_FLOOR: f64 = 2e-5;
pub const SETTLE_TIME_FLOOR: f64 = 2e-6;
/// A joined pair has settled only when the kinetic energy about its centre of mass that is not
/// rigid rotation of the whole (vibration, relative sliding/rolling/spin of the bodies) is at
/// most this fraction of the impact energy.
pub const SETTLE_ENERGY_FRACTION: f64 = 0.05;

/// Stop times of a collision derived from the bodies' size and the impact speed (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StopTimes {
    /// Body crossing time (s): one normal oscillation period T_n of a contact per monomer
    /// diameter along the two bodies' outer diameters, (2R_a + 2R_b)/(2r) · T_n: the time an
    /// elastic signal needs to cross both bodies contact by contact.
    pub crossing: f64,
    /// Time to open [`SEPARATION_GAP`] at [`SLOWEST_REBOUND`] × v (s).
    pub clearing: f64,
    /// Time after first contact after which a pair still together counts as stuck:
    /// [`CAP_CROSSINGS`] crossings + clearing, at least [`TIME_CAP_FLOOR`] (s).
    pub time_cap: f64,
    /// A joined pair with no contact change for this long (and little non-rigid motion,
    /// [`SETTLE_ENERGY_FRACTION`]) has settled: [`SETTLE_CROSSINGS`] crossings, at least
    /// [`SETTLE_TIME_FLOOR`] (s).
    pub settle_time: f64,
}

/// Derive the stop times of a collision of `projectile` and `target` (monomer centres, any
/// frame) at relative speed `velocity` (m/s) with `material` and `model`.
pub fn stop_times(
    material: &Material,
    model: &ContactModel,
    projectile: &[Vector3<f64>],
    target: &[Vector3<f64>],
    velocity: f64,
) -> StopTimes {
    let r = material.radius;
    let t_n = crate::contact::ResolvedModel::single(*material, *model)
        .periods(0, 0)
        .normal;
    let q = UnitQuaternion::identity();
    let reach = outer_radius(&centred(projectile, &q), r) + outer_radius(&centred(target, &q), r);
    let crossing = 2.0 * reach / (2.0 * r) * t_n;
    let clearing = SEPARATION_GAP / (SLOWEST_REBOUND * velocity);
    StopTimes {
        crossing,
        clearing,
        time_cap: (CAP_CROSSINGS * crossing + clearing).max(TIME_CAP_FLOOR),
        settle_time: (SETTLE_CROSSINGS * crossing).max(SETTLE_TIME_FLOOR),
    }
}

/// Outer radius of a centred body: largest centre distance plus the monomer radius (m).
fn outer_radius(xs: &[Vector3<f64>], r: f64) -> f64 {
    xs.iter().map(|x| x.norm()).fold(0.0, f64::max) + r
}

/// Whether any monomer of `a` passes within touching distance 2r of a monomer of `b` shifted
/// laterally by (`b_y`, 0) when `b` moves along −x: the bodies fly on straight lines without
/// spin until their first contact, and contacts form only at touch, so without such a pair
/// the collision is a miss. O(N) through a grid of `b` in the (y, z) plane.
pub fn paths_cross(a: &[Vector3<f64>], b: &[Vector3<f64>], b_y: f64, r: f64) -> bool {
    let touch = 2.0 * r;
    let flat: Vec<Vector3<f64>> = b
        .iter()
        .map(|y| Vector3::new(0.0, y.y + b_y, y.z))
        .collect();
    let grid = crate::aggregate::grid::Grid::from_points(touch, &flat);
    a.iter().any(|x| {
        let p = Vector3::new(0.0, x.y, x.z);
        let mut hit = false;
        grid.for_each_near(&grid.cell_of(&p), 1, |k| {
            hit |= (flat[k as usize] - p).norm_squared() < touch * touch;
        });
        hit
    })
}

/// Build the two-body system (projectile body 0 at the origin moving +x).
pub fn build(c: &AggregateCollision) -> Result<System> {
    if c.projectile.is_empty() || c.target.is_empty() {
        return Err(Error::param(
            "aggregates",
            "empty aggregate",
            "at least one monomer each",
        ));
    }
    if !(c.velocity.is_finite() && c.velocity > 0.0) {
        return Err(Error::param(
            "velocity",
            format!("{}", c.velocity),
            "> 0 m/s",
        ));
    }
    c.material
        .check_speed(c.velocity)
        .map_err(|valid| Error::param("velocity", format!("{:e} m/s", c.velocity), valid))?;
    let r = c.material.radius;
    let a = centred(&c.projectile, &c.orientation_projectile);
    let b = centred(&c.target, &c.orientation_target);
    let reach = outer_radius(&a, r) + outer_radius(&b, r);
    if !(c.impact_parameter.is_finite() && c.impact_parameter >= 0.0 && c.impact_parameter < reach)
    {
        return Err(Error::param(
            "impact_parameter",
            format!(
                "{} m is beyond the bodies' extent (sum of the outer radii {reach:.4e} m): \
                 the bodies cannot touch",
                c.impact_parameter
            ),
            format!("0 <= b < {reach:.4e} m"),
        ));
    }
    let ax = a.iter().map(|x| x.x).fold(f64::NEG_INFINITY, f64::max);
    let bx = b.iter().map(|x| x.x).fold(f64::INFINITY, f64::min);
    let mut offset = Vector3::new(ax - bx + 2.0 * r + c.gap, c.impact_parameter, 0.0);
    for _ in 0..30 {
        let g = min_gap(&a, &b, &offset, r);
        if !g.is_finite() || g <= 1.01 * c.gap {
            break;
        }
        offset.x -= g - c.gap;
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let va = Vector3::new(c.velocity * nb / (na + nb), 0.0, 0.0);
    let vb = Vector3::new(-c.velocity * na / (na + nb), 0.0, 0.0);
    let spec = |x: Vector3<f64>, v: Vector3<f64>, body: u32| ParticleSpec {
        position: x,
        velocity: v,
        omega: Vector3::zeros(),
        orientation: UnitQuaternion::identity(),
        kind: 0,
        body,
        prescribed: false,
    };
    let mut specs: Vec<ParticleSpec> = a.iter().map(|x| spec(*x, va, 0)).collect();
    specs.extend(b.iter().map(|x| spec(x + offset, vb, 1)));
    Ok(System::new(
        vec![c.material],
        vec![ParticleType {
            radius: r,
            material: 0,
        }],
        c.model,
        &specs,
    ))
}

/// Fragment labels from the live contacts.
pub fn labels(sim: &Simulation) -> Vec<usize> {
    let c = &sim.contacts;
    fragments::components(
        sim.system.particles.len(),
        (0..c.len())
            .filter(|&k| c.active[k])
            .map(|k| (c.i()[k] as usize, c.j()[k] as usize)),
    )
}

/// Contacts between the two bodies (a monomer of the projectile with one of the target) over
/// a run: made, broken, the peak number alive at once, and when the first was made and the
/// last broken. The candidate pairs are the neighbour-list pairs across the bodies, found again
/// when the list is rebuilt; the live ones are compared only at steps where a contact changed.
#[derive(Debug, Clone, Default)]
pub struct Interface {
    generation: Option<u64>,
    candidates: Vec<u32>,
    /// Live inter-body pairs (i, j), sorted; `scratch` is the next step's (capacity reused).
    live: Vec<(u32, u32)>,
    scratch: Vec<(u32, u32)>,
    /// Inter-body contacts made / broken so far.
    pub made: u64,
    pub broken: u64,
    /// Most inter-body contacts alive at once.
    pub peak: usize,
    /// Time of the first inter-body contact and of the last break (s).
    pub first_made: Option<f64>,
    pub last_broken: Option<f64>,
}

impl Interface {
    /// Bring up to date after a step of `sim` (cheap unless a contact changed or the list was
    /// rebuilt).
    pub fn observe(&mut self, sim: &Simulation) {
        let c = &sim.contacts;
        let rebuilt = self.generation != Some(c.generation());
        if !rebuilt && sim.last.made == 0 && sim.last.broken == 0 {
            return;
        }
        let body = &sim.system.particles.body;
        if rebuilt {
            self.generation = Some(c.generation());
            self.candidates.clear();
            self.candidates.extend(
                (0..c.len() as u32).filter(|&k| {
                    body[c.i()[k as usize] as usize] != body[c.j()[k as usize] as usize]
                }),
            );
        }
        self.scratch.clear();
        for &k in &self.candidates {
            if c.active[k as usize] {
                self.scratch.push((c.i()[k as usize], c.j()[k as usize]));
            }
        }
        self.scratch.sort_unstable();
        let (made, broken) = sorted_differences(&self.scratch, &self.live);
        if made > 0 && self.first_made.is_none() {
            self.first_made = Some(sim.time);
        }
        if broken > 0 {
            self.last_broken = Some(sim.time);
        }
        self.made += made;
        self.broken += broken;
        std::mem::swap(&mut self.live, &mut self.scratch);
        self.peak = self.peak.max(self.live.len());
    }

    /// Whether the bodies have touched.
    pub fn touched(&self) -> bool {
        self.first_made.is_some()
    }

    /// Inter-body contacts alive now.
    pub fn alive(&self) -> usize {
        self.live.len()
    }

    /// Time from the first inter-body contact to the last break, or to `end` while some are
    /// still alive (s); 0 if they never touched.
    pub fn duration(&self, end: f64) -> f64 {
        match (self.first_made, self.live.is_empty(), self.last_broken) {
            (None, _, _) => 0.0,
            (Some(t0), false, _) => end - t0,
            (Some(t0), true, Some(t1)) => t1 - t0,
            (Some(_), true, None) => 0.0,
        }
    }
}

/// Elements of `new` not in `old`, and of `old` not in `new` (both sorted, no repeats).
fn sorted_differences(new: &[(u32, u32)], old: &[(u32, u32)]) -> (u64, u64) {
    let (mut a, mut b, mut only_new, mut only_old) = (0, 0, 0, 0);
    while a < new.len() && b < old.len() {
        match new[a].cmp(&old[b]) {
            std::cmp::Ordering::Less => {
                only_new += 1;
                a += 1;
            }
            std::cmp::Ordering::Greater => {
                only_old += 1;
                b += 1;
            }
            std::cmp::Ordering::Equal => {
                a += 1;
                b += 1;
            }
        }
    }
    (
        only_new + (new.len() - a) as u64,
        only_old + (old.len() - b) as u64,
    )
}

/// Whether the centres of mass of the projectile (body 0) and the target (body 1) move apart.
fn bodies_receding(sim: &Simulation) -> bool {
    let p = &sim.system.particles;
    let mut com = [Vector3::zeros(); 2];
    let mut vel = [Vector3::zeros(); 2];
    let mut mass = [0.0; 2];
    for k in 0..p.len() {
        let s = usize::from(p.body[k] != 0);
        mass[s] += p.mass[k];
        com[s] += p.mass[k] * p.position[k];
        vel[s] += p.mass[k] * p.velocity[k];
    }
    (com[1] / mass[1] - com[0] / mass[0]).dot(&(vel[1] / mass[1] - vel[0] / mass[0])) > 0.0
}

/// Steps of a collision: the free approach (twice the gap at v, plus 1000 steps) and the most
/// a run takes (approach + the time cap).
pub fn step_bounds(c: &AggregateCollision) -> (u64, u64) {
    let approach = (2.0 * c.gap / c.velocity / c.dt).ceil() as u64 + 1000;
    (approach, approach + (c.time_cap / c.dt).ceil() as u64)
}

/// Run one collision (default neighbour skin).
pub fn run(c: &AggregateCollision) -> Result<AggregateCollisionResult> {
    run_with_skin(c, None)
}

/// Whether the largest fragment, `largest` of `n` monomers, holds the pair together: more
/// than the "stick" threshold of the outcome classification. A joined pair can end its run only
/// by settling or at the time cap, never by "separated": a monomer or a small chip knocked off
/// and flying away is debris, not a rebound, and the collision of the two bodies is still going
/// on (they may yet split and bounce).
pub fn joined(largest: usize, n: usize, thresholds: &OutcomeThresholds) -> bool {
    largest as f64 > thresholds.stick_largest * n as f64
}

/// Steps between two checks of the stop rules of an aggregate collision.
const CHECK_EVERY: u64 = 10;

/// The observer of an aggregate collision: the energy drift, extremes, contact changes, the
/// inter-body interface, progress, channel samples, trajectory frames, and the stop rules
/// (checked every [`CHECK_EVERY`] steps): "miss" (receding bodies that never touched),
/// "separated" (the two largest fragments receding, nothing near, for `hold_steps`, when the
/// largest alone does not hold the pair: see [`joined`]), "settled" (the pair joined, no
/// contact change for the settle time, non-rigid energy of the joined body below
/// [`SETTLE_ENERGY_FRACTION`] K0).
struct CollisionObserver<'a> {
    c: &'a AggregateCollision,
    n: usize,
    k0: f64,
    cap_steps: u64,
    settle_steps: u64,
    drift: DriftTracker,
    extremes: Extremes,
    last_change: u64,
    interface: Interface,
    channels: Vec<ChannelSample>,
    apart_for: u64,
    dump: Option<Frames<'a>>,
    progress: &'a mut dyn FnMut(&Progress),
    checkpoint: Option<Checkpointing<'a>>,
}

/// A collision observer's checkpoint writing.
struct Checkpointing<'a> {
    target: &'a CollisionCheckpoint,
    identity: crate::experiment::run::checkpoint::SceneIdentity,
    energy_initial: crate::engine::observe::EnergyBudget,
    /// Start of this invocation, and wall time of the run before it (s).
    start: Instant,
    wall_before: f64,
    last_write: Instant,
}

impl CollisionObserver<'_> {
    /// Write the checkpoint if one is due (at a stop-rule check, every [`CHECK_EVERY`] steps).
    fn checkpoint(&mut self, sim: &Simulation) -> Result<()> {
        let Some(ck) = self.checkpoint.as_mut() else {
            return Ok(());
        };
        let due = match ck.target.every {
            CheckpointEvery::Steps(n) => sim.step.is_multiple_of(n),
            CheckpointEvery::Seconds(s) => ck.last_write.elapsed().as_secs_f64() >= s,
        };
        if !due {
            return Ok(());
        }
        let state = checkpoint::ObserverState {
            drift: self.drift,
            last_change: self.last_change,
            interface: self.interface.clone(),
            channels: self.channels.clone(),
            wall_s: ck.wall_before + ck.start.elapsed().as_secs_f64(),
        };
        let progress = crate::experiment::run::checkpoint::RunProgress {
            energy_initial: ck.energy_initial,
            rows: std::borrow::Cow::Borrowed(&[]),
            max_tension: self.extremes.max_tension,
            max_overlap: self.extremes.max_overlap,
            apart_for: self.apart_for,
            extension: std::borrow::Cow::Owned(state.encode()),
        };
        crate::experiment::run::checkpoint::write(
            &ck.target.path,
            "aggregate collision",
            &ck.identity,
            sim,
            &progress,
        )?;
        ck.last_write = Instant::now();
        Ok(())
    }

    fn record(&mut self, sim: &Simulation) {
        let e = sim.energy();
        self.channels.push(ChannelSample {
            time: sim.time,
            contacts: sim.last.active,
            dissipated: e.dissipated,
            kinetic: e.kinetic_translation + e.kinetic_rotation,
        });
    }

    /// The stop rules, every [`CHECK_EVERY`] steps.
    fn check(&mut self, sim: &Simulation, touched: bool) -> Control {
        let (n, c) = (self.n, self.c);
        if !touched {
            // a grazing pass can step over the touching window: receding bodies that never
            // touched have missed each other
            return if bodies_receding(sim) {
                Control::Stop("miss")
            } else {
                Control::Continue
            };
        }
        let lab = labels(sim);
        let f0: Vec<usize> = (0..n).filter(|&k| lab[k] == 0).collect();
        if !joined(f0.len(), n, &c.thresholds) {
            let f1: Vec<usize> = (0..n).filter(|&k| lab[k] == 1).collect();
            let a = fragments::fragment(&sim.system.particles, &f0);
            let b = fragments::fragment(&sim.system.particles, &f1);
            let receding = (a.com - b.com).dot(&(a.velocity - b.velocity)) > 0.0;
            // no contact and no surface gap below SEPARATION_GAP between them (the neighbour
            // list holds every pair within the skin, which is larger)
            let p = &sim.system.particles;
            let mut near = false;
            for k in 0..sim.contacts.len() {
                let (i, j) = (sim.contacts.i()[k] as usize, sim.contacts.j()[k] as usize);
                let (li, lj) = (lab[i], lab[j]);
                if ((li == 0 && lj == 1) || (li == 1 && lj == 0))
                    && (sim.contacts.active[k]
                        || (p.position[i] - p.position[j]).norm() - p.radius[i] - p.radius[j]
                            < SEPARATION_GAP)
                {
                    near = true;
                    break;
                }
            }
            if receding && !near {
                self.apart_for += CHECK_EVERY;
                if self.apart_for >= c.hold_steps {
                    return Control::Stop("separated");
                }
            } else {
                self.apart_for = 0;
            }
        } else {
            self.apart_for = 0;
            if sim.step - self.last_change >= self.settle_steps {
                // the joined body alone: debris flying off carry kinetic energy that never
                // settles and is not motion of the pair
                let whole = fragments::fragment(&sim.system.particles, &f0);
                let non_rigid = whole.internal_kinetic_energy - whole.rotational_energy;
                if non_rigid <= SETTLE_ENERGY_FRACTION * self.k0 {
                    return Control::Stop("settled");
                }
            }
        }
        Control::Continue
    }
}

impl Observer for CollisionObserver<'_> {
    fn on_event(&mut self, sim: &Simulation, _event: ContactEvent) -> Result<()> {
        self.last_change = sim.step;
        Ok(())
    }

    fn on_step(&mut self, sim: &Simulation) -> Result<Control> {
        self.drift.push(sim.time, sim.energy().total());
        self.extremes.on_step(sim)?;
        self.interface.observe(sim);
        let touched = self.interface.touched();
        if sim.step.is_multiple_of(PROGRESS_EVERY) {
            (self.progress)(&Progress {
                step: sim.step,
                time: sim.time,
                cap_step: self.cap_steps,
                contacts: sim.last.active,
                touched,
            });
        }
        if self.c.record_every > 0 && sim.step.is_multiple_of(self.c.record_every) {
            self.record(sim);
        }
        if let Some(frames) = self.dump.as_mut() {
            frames.on_step(sim)?;
        }
        if !sim.step.is_multiple_of(CHECK_EVERY) {
            return Ok(Control::Continue);
        }
        let control = self.check(sim, touched);
        if control == Control::Continue {
            self.checkpoint(sim)?;
        }
        Ok(control)
    }
}

/// Where a running collision is, passed to a progress observer every [`PROGRESS_EVERY`] steps.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Step at which the time cap stops the run.
    pub cap_step: u64,
    /// Live contacts.
    pub contacts: u32,
    /// Whether the bodies have touched.
    pub touched: bool,
}

/// Steps between two calls of the progress observer.
pub const PROGRESS_EVERY: u64 = 1000;

/// Run one collision with a Verlet skin (m; `None` = the default of [`RunOptions`]).
pub fn run_with_skin(
    c: &AggregateCollision,
    skin: Option<f64>,
) -> Result<AggregateCollisionResult> {
    run_observed(c, skin, false, &mut |_| {})
}

/// As [`run_with_skin`]; with `strict`, a drift above
/// [`crate::experiment::run::DRIFT_THRESHOLD`] K0 is an [`Error::EnergyDrift`] and the dump is
/// not kept.
pub fn run_checked(
    c: &AggregateCollision,
    skin: Option<f64>,
    strict: bool,
) -> Result<AggregateCollisionResult> {
    run_observed(c, skin, strict, &mut |_| {})
}

/// [`run_checked`] that reports its [`Progress`] to `progress` every [`PROGRESS_EVERY`] steps.
pub fn run_observed(
    c: &AggregateCollision,
    skin: Option<f64>,
    strict: bool,
    progress: &mut dyn FnMut(&Progress),
) -> Result<AggregateCollisionResult> {
    run_resumable(c, skin, strict, progress, None)
}

/// [`run_observed`] that writes checkpoints to `checkpoint.path` (atomically) and, when that
/// file exists, continues the run from it instead of starting it: the result has the bits of
/// the uninterrupted run, its wall time includes the time spent before the checkpoint. The
/// file is left in place (the caller removes it once the result is kept). A checkpoint of
/// another collision, dustmd version or format is refused, naming the file.
pub fn run_resumable(
    c: &AggregateCollision,
    skin: Option<f64>,
    strict: bool,
    progress: &mut dyn FnMut(&Progress),
    checkpoint: Option<&CollisionCheckpoint>,
) -> Result<AggregateCollisionResult> {
    let start = Instant::now();
    if let (Some(ck), Some(t)) = (checkpoint, &c.dump) {
        if t.every > 0 {
            return Err(Error::param(
                "dump",
                format!(
                    "a trajectory cannot be continued from the checkpoint {}",
                    ck.path.display()
                ),
                "no trajectory dump in a checkpointed collision",
            ));
        }
    }
    if let Some(CollisionCheckpoint {
        every: CheckpointEvery::Steps(0),
        ..
    }) = checkpoint
    {
        return Err(Error::param(
            "checkpoint every",
            "0 steps",
            "an integer >= 1 (steps between checkpoints)",
        ));
    }
    let mut sys = build(c)?;
    // the input's atom ids of the particles in run order (None: the same order)
    let input_ids = match c.order {
        ParticleOrder::Input => None,
        ParticleOrder::Morton => Some(
            sys.reorder_morton()
                .iter()
                .map(|&k| u64::from(k) + 1)
                .collect::<Vec<u64>>(),
        ),
    };
    let miss = !paths_cross(
        &centred(&c.projectile, &c.orientation_projectile),
        &centred(&c.target, &c.orientation_target),
        c.impact_parameter,
        c.material.radius,
    );
    let mut sim = Simulation::new(
        sys,
        RunOptions {
            dt: c.dt,
            skin,
            backend: Backend::from_parallel(c.parallel),
            kernel: KernelChoice::Specialized,
        },
    )?;
    let n = sim.system.particles.len();
    let n_a = c.projectile.len();
    let m_total: f64 = sim.system.particles.mass.iter().sum();
    let p = &sim.system.particles;
    let m_a: f64 = (0..n).filter(|&k| p.body[k] == 0).map(|k| p.mass[k]).sum();
    let mu = m_a * (m_total - m_a) / m_total;
    let mut dump = match &c.dump {
        Some(t) if t.every > 0 => {
            let mut d = crate::output::dump::Dump::create_with(&t.path, t.options, input_ids)?;
            d.frame(&sim.system.particles, 0, 0.0)?;
            Some((d, t.every))
        }
        _ => None,
    };
    let e0 = sim.energy();
    let k0 = e0.kinetic_translation + e0.kinetic_rotation;
    let total0 = e0.total();
    let t_rot_before = 0.0; // bodies start without spin
    let approach_f = (2.0 * c.gap / c.velocity / c.dt).ceil() + 1000.0;
    let cap_f = approach_f + (c.time_cap / c.dt).ceil();
    let max_steps = crate::experiment::collide::MAX_COLLISION_STEPS;
    if cap_f.is_nan() || cap_f > max_steps {
        return Err(Error::param(
            "velocity",
            format!(
                "{:e} m/s with gap {:e} m, dt {:.4e} s and time cap {:e} s allows {cap_f:.4e} steps",
                c.velocity, c.gap, c.dt, c.time_cap
            ),
            format!(
                "a run of at most {max_steps:.0e} steps (a larger speed or dt, or a smaller time cap)"
            ),
        ));
    }
    let cap_steps = cap_f as u64;
    let mut obs = CollisionObserver {
        c,
        n,
        k0,
        cap_steps,
        settle_steps: (c.settle_time / c.dt).ceil() as u64,
        drift: DriftTracker::new(sim.time, total0),
        extremes: Extremes {
            max_tension: sim.last.max_tension,
            max_overlap: sim.last.max_overlap,
        },
        last_change: 0,
        interface: Interface::default(),
        channels: vec![],
        apart_for: 0,
        dump: dump.as_mut().map(|(d, every)| Frames::new(d, *every)),
        progress,
        checkpoint: None,
    };
    if let Some(target) = checkpoint {
        let identity = checkpoint::identity(c, &sim.system);
        let mut wall_before = 0.0;
        if target.path.exists() {
            let ck = crate::experiment::run::checkpoint::Checkpoint::read(&target.path)?;
            let restored = ck.restore(&mut sim, "aggregate collision", &identity, &e0)?;
            let state = checkpoint::ObserverState::decode(&restored.extension).map_err(|m| {
                crate::error::CheckpointError::Invalid {
                    path: target.path.clone(),
                    message: format!("the collision state: {m}"),
                }
            })?;
            obs.extremes = Extremes {
                max_tension: restored.max_tension,
                max_overlap: restored.max_overlap,
            };
            obs.apart_for = restored.apart_for;
            obs.drift = state.drift;
            obs.last_change = state.last_change;
            obs.interface = state.interface;
            obs.channels = state.channels;
            wall_before = state.wall_s;
        }
        obs.checkpoint = Some(Checkpointing {
            target,
            identity,
            energy_initial: e0,
            start,
            wall_before,
            last_write: Instant::now(),
        });
    }
    let stopped_by = if miss {
        "miss"
    } else {
        sim.run_until(
            Stop::Observers {
                max_steps: cap_steps,
                at_limit: "time_cap",
            },
            &mut [&mut obs],
        )?
    };
    if c.record_every > 0 {
        obs.record(&sim);
    }
    let wall_before = obs.checkpoint.as_ref().map_or(0.0, |ck| ck.wall_before);
    let CollisionObserver {
        drift: tracker,
        extremes: Extremes {
            max_tension,
            max_overlap,
        },
        interface,
        channels,
        ..
    } = obs;
    let energy_drift = tracker.finish(k0, "K0");
    energy_drift.check(
        &format!("the aggregate collision at {:e} m/s", c.velocity),
        strict,
    )?;
    if let Some((mut d, _)) = dump {
        d.frame(&sim.system.particles, sim.step, sim.time)?;
        d.finish()?;
    }
    let lab = labels(&sim);
    let body: Vec<u32> = sim.system.particles.body.clone();
    let Classification {
        outcome,
        sizes,
        largest_below_half_projectile,
    } = fragments::classify(&lab, &body, &c.thresholds);
    let outcome = if stopped_by == "miss" {
        fragments::Outcome::Miss
    } else {
        outcome
    };
    let (mut e_v, mut e, mut v_eff) = (f64::NAN, f64::NAN, f64::NAN);
    if outcome == fragments::Outcome::Bounce {
        let f0: Vec<usize> = (0..n).filter(|&k| lab[k] == 0).collect();
        let f1: Vec<usize> = (0..n).filter(|&k| lab[k] == 1).collect();
        let a = fragments::fragment(&sim.system.particles, &f0);
        let b = fragments::fragment(&sim.system.particles, &f1);
        let r = fragments::restitution(&a, &b, c.velocity, t_rot_before, mu);
        (e_v, e, v_eff) = (r.e_v, r.e, r.v_eff);
    }
    Ok(AggregateCollisionResult {
        outcome: outcome.name().to_string(),
        fragment_sizes: sizes,
        largest_below_half_projectile,
        v_in: c.velocity,
        impact_parameter: c.impact_parameter,
        e_v,
        e,
        v_eff,
        n_projectile: n_a,
        n_target: n - n_a,
        steps: sim.step,
        dt: c.dt,
        time: sim.time,
        stopped_by: stopped_by.to_string(),
        time_cap: c.time_cap,
        settle_time: c.settle_time,
        dissipated: sim.dissipated,
        initial_kinetic_energy: k0,
        energy_drift,
        channels,
        wall_time_s: wall_before + start.elapsed().as_secs_f64(),
        max_tensile_force: max_tension.max(0.0),
        max_overlap: max_overlap.max(0.0),
        inter_body_made: interface.made,
        inter_body_broken: interface.broken,
        inter_body_peak: interface.peak,
        contact_duration: interface.duration(sim.time),
        skin: sim.neighbors.skin,
        neighbor_builds: sim.neighbors.builds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 11 item 5: the channel samples keep the columns of earlier builds (no `cap`
    /// column), their channels from the one channel list.
    #[test]
    fn channel_sample_header_is_unchanged() {
        let mut dissipated = Dissipation::default();
        dissipated[Channel::Twisting] = 2.0;
        let mut w = csv::Writer::from_writer(vec![]);
        w.serialize(ChannelSample {
            time: 1.0,
            contacts: 2,
            dissipated,
            kinetic: 3.0,
        })
        .unwrap();
        assert_eq!(
            String::from_utf8(w.into_inner().unwrap()).unwrap(),
            "time,contacts,hysteresis,damping,sliding,rolling,twisting,stiffness_change,kinetic\n\
             1.0,2,0.0,0.0,0.0,0.0,2.0,0.0,3.0\n"
        );
    }

    /// The grid search gives exactly the all-pairs minimum, near (grid path) and far (fallback).
    #[test]
    fn min_gap_equals_the_all_pairs_minimum() {
        let mut rng = crate::aggregate::SeededRng::new(3);
        let mut rnd = move || rng.uniform() - 0.5;
        let r = 6e-7;
        let cloud = |rnd: &mut dyn FnMut() -> f64| -> Vec<Vector3<f64>> {
            (0..300)
                .map(|_| Vector3::new(rnd(), rnd(), rnd()) * 2e-5)
                .collect()
        };
        let (a, b) = (cloud(&mut rnd), cloud(&mut rnd));
        for dx in [0.0, 1.5e-5, 2.05e-5, 2.3e-5, 6e-5] {
            let offset = Vector3::new(dx, 1e-7, 0.0);
            let mut brute = f64::INFINITY;
            for x in &a {
                for y in &b {
                    brute = brute.min((y + offset - x).norm_squared());
                }
            }
            let brute = brute.sqrt() - 2.0 * r;
            assert_eq!(
                min_gap(&a, &b, &offset, r).to_bits(),
                brute.to_bits(),
                "dx {dx}"
            );
        }
    }
}
