//! `dustmd run`: one scene, an energy time series and a summary.

pub mod checkpoint;
use crate::channel::{Channel, Dissipation, LEGACY_CAP_COLUMN};
use crate::engine::observe::{centre_of_mass, least_squares_slope, EnergyBudget};
use crate::engine::pipeline::{self, Control, Extremes, Observer, Progress, ProgressSink};
use crate::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
use crate::error::{Error, Result};
use crate::output::dump::Frames;
use crate::scene::{Scene, Stop};
use checkpoint::{Checkpoint, RunProgress, SceneIdentity};
use nalgebra::Vector3;
use serde::Serialize;
use std::borrow::Cow;
use std::path::Path;
use std::time::Instant;

/// One row of energy.csv (J; time in s).
///
/// Columns: step, time, the four energies, `dissipated_<channel>` per [`Channel`], the legacy
/// always-zero `dissipated_cap` ([`crate::channel`]), total, contacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyRow {
    pub step: u64,
    pub time: f64,
    pub kinetic_translation: f64,
    pub kinetic_rotation: f64,
    pub stored_normal: f64,
    pub stored_springs: f64,
    /// Dissipated so far, per channel.
    pub dissipated: Dissipation,
    pub total: f64,
    pub contacts: u32,
}

impl EnergyRow {
    /// Row from a budget.
    pub fn new(step: u64, time: f64, e: &EnergyBudget, contacts: u32) -> Self {
        EnergyRow {
            step,
            time,
            kinetic_translation: e.kinetic_translation,
            kinetic_rotation: e.kinetic_rotation,
            stored_normal: e.stored_normal,
            stored_springs: e.stored_springs,
            dissipated: e.dissipated,
            total: e.total(),
            contacts,
        }
    }
}

impl Serialize for EnergyRow {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("EnergyRow", 10 + Channel::COUNT)?;
        s.serialize_field("step", &self.step)?;
        s.serialize_field("time", &self.time)?;
        s.serialize_field("kinetic_translation", &self.kinetic_translation)?;
        s.serialize_field("kinetic_rotation", &self.kinetic_rotation)?;
        s.serialize_field("stored_normal", &self.stored_normal)?;
        s.serialize_field("stored_springs", &self.stored_springs)?;
        self.dissipated.serialize_columns(&mut s)?;
        s.serialize_field(LEGACY_CAP_COLUMN, &0.0f64)?;
        s.serialize_field("total", &self.total)?;
        s.serialize_field("contacts", &self.contacts)?;
        s.end()
    }
}

/// Drift figures of an energy series.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct DriftReport {
    /// Energy scale (J): E_break of the first pair type for JKR, the initial total otherwise.
    pub energy_scale: f64,
    /// Least-squares slope of K + U + D times the run duration, over the energy scale.
    pub drift: f64,
    /// Peak-to-peak fluctuation of K + U + D over the energy scale.
    pub fluctuation: f64,
}

/// Drift of K + U + D over the rows.
pub fn drift(rows: &[EnergyRow], energy_scale: f64) -> DriftReport {
    let t: Vec<f64> = rows.iter().map(|r| r.time).collect();
    let y: Vec<f64> = rows.iter().map(|r| r.total).collect();
    let span = match (t.first(), t.last()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    };
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    DriftReport {
        energy_scale,
        drift: least_squares_slope(&t, &y) * span / energy_scale,
        fluctuation: if y.is_empty() {
            0.0
        } else {
            (hi - lo) / energy_scale
        },
    }
}

/// Fraction of the energy unit above which the drift of a budget warns (stderr and
/// `energy_drift.exceeded`) and `--strict` refuses the result: 1 % of E_break (one contact's
/// break energy) for JKR, of K0 for aggregate collisions, of |E(0)| otherwise. A converged run
/// stays orders of magnitude below (2e-6 K0 at 100 m/s with dt = 3.6 δ_c/v; 5e-8 E_break for a
/// resolved pair).
pub const DRIFT_THRESHOLD: f64 = 1e-2;

/// Drift of an energy budget K + U + D, in one unit, as every command reports it
/// (`energy_drift` in JSON; flattened to `energy_drift_*` columns in the sweep CSVs).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct EnergyDrift {
    /// max over the samples of |E(t) − E(0)| / unit: catches growth that a fitted slope misses.
    pub max_abs: f64,
    /// (E(end) − E(0)) / unit.
    #[serde(rename = "final")]
    pub final_drift: f64,
    /// Least-squares slope of E(t) times the sampled duration / unit.
    pub slope: f64,
    /// Peak-to-peak E over the samples / unit.
    pub fluctuation: f64,
    /// Name of the unit: "E_break" (JKR break energy of the first pair type), "K0" (initial
    /// kinetic energy) or "E0" (|initial total energy|).
    pub unit: &'static str,
    /// Value of the unit (J).
    pub energy_scale: f64,
    /// [`DRIFT_THRESHOLD`] (in the unit).
    pub threshold: f64,
    /// `max_abs > threshold` (or not finite).
    pub exceeded: bool,
}

impl EnergyDrift {
    /// From the slope/fluctuation figures of [`drift`] and the extreme and final deviations (J).
    pub fn new(report: &DriftReport, max_abs_j: f64, final_j: f64, unit: &'static str) -> Self {
        let scale = report.energy_scale;
        let max_abs = max_abs_j / scale;
        EnergyDrift {
            max_abs,
            final_drift: final_j / scale,
            slope: report.drift,
            fluctuation: report.fluctuation,
            unit,
            energy_scale: scale,
            threshold: DRIFT_THRESHOLD,
            exceeded: max_abs.is_nan() || max_abs > DRIFT_THRESHOLD,
        }
    }

    /// From energy rows (the first is E(0)).
    pub fn of_rows(rows: &[EnergyRow], energy_scale: f64, unit: &'static str) -> Self {
        let e0 = rows.first().map_or(0.0, |r| r.total);
        let max_abs = rows
            .iter()
            .map(|r| (r.total - e0).abs())
            .fold(0.0, |m: f64, d| {
                if m.is_nan() || d.is_nan() {
                    f64::NAN
                } else {
                    m.max(d)
                }
            });
        let final_j = rows.last().map_or(0.0, |r| r.total - e0);
        EnergyDrift::new(&drift(rows, energy_scale), max_abs, final_j, unit)
    }

    /// The warning line for stderr when the threshold is exceeded (`what` names the run).
    pub fn warning(&self, what: &str) -> Option<String> {
        self.exceeded.then(|| {
            format!(
                "warning: energy budget of {what}: max |E(t) - E(0)| = {:.4e} {} exceeds {:e} {} (final {:.4e} {}): the result is not converged; reduce dt (--strict refuses it)",
                self.max_abs, self.unit, self.threshold, self.unit, self.final_drift, self.unit
            )
        })
    }

    /// `Err` when the threshold is exceeded and `strict` is set.
    pub fn check(&self, what: &str, strict: bool) -> Result<()> {
        if strict && self.exceeded {
            return Err(crate::error::Error::EnergyDrift {
                what: what.to_string(),
                max_abs: self.max_abs,
                unit: self.unit.to_string(),
                threshold: self.threshold,
            });
        }
        Ok(())
    }
}

/// Online figures of an energy series for runs that keep no rows (aggregate collisions):
/// E(0), max |E − E(0)|, min/max and the least-squares sums of E(t) − E(0).
#[derive(Debug, Clone, Copy)]
pub struct DriftTracker {
    e0: f64,
    n: f64,
    st: f64,
    sy: f64,
    stt: f64,
    sty: f64,
    lo: f64,
    hi: f64,
    max_abs: f64,
    first_t: f64,
    last: (f64, f64),
}

impl DriftTracker {
    /// Start at time t0 (s) with total energy e0 (J).
    pub fn new(t0: f64, e0: f64) -> Self {
        let mut d = DriftTracker {
            e0,
            n: 0.0,
            st: 0.0,
            sy: 0.0,
            stt: 0.0,
            sty: 0.0,
            lo: 0.0,
            hi: 0.0,
            max_abs: 0.0,
            first_t: t0,
            last: (t0, e0),
        };
        d.push(t0, e0);
        d
    }

    /// Add the total energy e (J) at time t (s).
    pub fn push(&mut self, t: f64, e: f64) {
        let y = e - self.e0;
        let x = t - self.first_t;
        self.n += 1.0;
        self.st += x;
        self.sy += y;
        self.stt += x * x;
        self.sty += x * y;
        self.lo = self.lo.min(y);
        self.hi = self.hi.max(y);
        let a = y.abs();
        // a NaN is kept (it marks the drift exceeded)
        if !self.max_abs.is_nan() && (a.is_nan() || a > self.max_abs) {
            self.max_abs = a;
        }
        self.last = (t, e);
    }

    /// Number of values of [`DriftTracker::to_state`].
    pub const STATE_LEN: usize = 12;

    /// Its state as numbers (for a checkpoint): [`DriftTracker::from_state`] restores it.
    pub fn to_state(&self) -> [f64; Self::STATE_LEN] {
        [
            self.e0,
            self.n,
            self.st,
            self.sy,
            self.stt,
            self.sty,
            self.lo,
            self.hi,
            self.max_abs,
            self.first_t,
            self.last.0,
            self.last.1,
        ]
    }

    /// The tracker whose [`DriftTracker::to_state`] was `s`.
    pub fn from_state(s: [f64; Self::STATE_LEN]) -> Self {
        let [e0, n, st, sy, stt, sty, lo, hi, max_abs, first_t, t, e] = s;
        DriftTracker {
            e0,
            n,
            st,
            sy,
            stt,
            sty,
            lo,
            hi,
            max_abs,
            first_t,
            last: (t, e),
        }
    }

    /// The drift in a unit of `energy_scale` J named `unit`.
    pub fn finish(&self, energy_scale: f64, unit: &'static str) -> EnergyDrift {
        let den = self.n * self.stt - self.st * self.st;
        let slope = if self.n >= 2.0 && den > 0.0 {
            (self.n * self.sty - self.st * self.sy) / den
        } else {
            0.0
        };
        let span = self.last.0 - self.first_t;
        let report = DriftReport {
            energy_scale,
            drift: slope * span / energy_scale,
            fluctuation: (self.hi - self.lo) / energy_scale,
        };
        EnergyDrift::new(&report, self.max_abs, self.last.1 - self.e0, unit)
    }
}

/// Name of the unit of [`energy_scale`]: the normal law's (JKR: "E_break"), else "E0".
pub fn energy_unit(sim: &Simulation) -> &'static str {
    sim.system
        .model
        .energy_unit()
        .map_or("E0", |(name, _)| name)
}

/// Energy scale of a simulation (J).
pub fn energy_scale(sim: &Simulation) -> f64 {
    match sim.system.model.energy_unit() {
        Some((_, scale)) => scale,
        None => sim.energy().total().abs().max(f64::MIN_POSITIVE),
    }
}

/// Per-body result.
#[derive(Debug, Clone, Serialize)]
pub struct BodySummary {
    pub monomers: usize,
    pub mass: f64,
    pub com_position: Vector3<f64>,
    pub com_velocity: Vector3<f64>,
}

/// summary.json of `dustmd run`.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    pub scene: String,
    pub particles: usize,
    pub dt: f64,
    pub steps: u64,
    pub time: f64,
    /// "steps", "duration", "separated" or "max_steps".
    pub stopped_by: String,
    /// Energy budget at the start and the end, and its drift; None (`null`) when the scene
    /// books no energy (`[run] energy = false`).
    pub energy_initial: Option<EnergyBudget>,
    pub energy_final: Option<EnergyBudget>,
    pub energy_drift: Option<EnergyDrift>,
    /// Largest tensile normal force seen on any contact (N).
    pub max_tensile_force: f64,
    /// Largest overlap seen (m).
    pub max_overlap: f64,
    pub contacts_live: u32,
    pub contacts_made: u64,
    pub contacts_broken: u64,
    pub neighbor_builds: u64,
    pub bodies: Vec<BodySummary>,
    pub wall_time_s: f64,
}

/// Result of a run: summary and energy rows (none when the scene books no energy).
pub struct RunResult {
    pub summary: RunSummary,
    pub energy: Vec<EnergyRow>,
    pub simulation: Simulation,
}

/// Run a scene to its stop condition. `progress` receives a line every 10 % (and one on a
/// restart).
pub fn run_scene(
    scene: &Scene,
    parallel: bool,
    progress: Option<ProgressSink<'_>>,
) -> Result<RunResult> {
    run_scene_with_dump(scene, parallel, progress, None)
}

/// As [`run_scene`], also writing a trajectory (file, every N steps, format and units; atom ids
/// from [`Scene::atom_ids`], type = body + 1).
pub fn run_scene_with_dump(
    scene: &Scene,
    parallel: bool,
    progress: Option<ProgressSink<'_>>,
    dump: Option<&crate::output::dump::DumpTarget>,
) -> Result<RunResult> {
    run_scene_with(
        scene,
        parallel,
        progress,
        dump,
        Checkpoints::default(),
        false,
    )
}

/// As [`run_scene_with_dump`]; with `strict`, a run whose energy drift exceeds
/// [`DRIFT_THRESHOLD`] is an [`crate::error::Error::EnergyDrift`] and its dump is not kept.
pub fn run_scene_checked(
    scene: &Scene,
    parallel: bool,
    progress: Option<ProgressSink<'_>>,
    dump: Option<&crate::output::dump::DumpTarget>,
    strict: bool,
) -> Result<RunResult> {
    run_scene_with(
        scene,
        parallel,
        progress,
        dump,
        Checkpoints::default(),
        strict,
    )
}

/// Checkpoints of a run ([`crate::experiment::run::checkpoint`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct Checkpoints<'a> {
    /// Write the full state to this file every this many steps (atomically, overwriting it).
    pub every: Option<(&'a Path, u64)>,
    /// Continue from this checkpoint file (written by `every` for the same scene) instead of
    /// the initial state: the result is bit-identical to the uninterrupted run's.
    pub restart: Option<&'a Path>,
}

/// As [`run_scene_with_dump`], writing checkpoints and/or continuing from one.
pub fn run_scene_checkpointed(
    scene: &Scene,
    parallel: bool,
    progress: Option<ProgressSink<'_>>,
    dump: Option<&crate::output::dump::DumpTarget>,
    checkpoints: Checkpoints<'_>,
) -> Result<RunResult> {
    run_scene_with(scene, parallel, progress, dump, checkpoints, false)
}

/// A scene run with every option: trajectory, checkpoints (writing and/or continuing from one)
/// and `strict` (a drift above [`DRIFT_THRESHOLD`] is an error and the dump is not kept).
pub fn run_scene_with(
    scene: &Scene,
    parallel: bool,
    mut progress: Option<ProgressSink<'_>>,
    dump: Option<&crate::output::dump::DumpTarget>,
    checkpoints: Checkpoints<'_>,
    strict: bool,
) -> Result<RunResult> {
    let start = Instant::now();
    if let Some((_, 0)) = checkpoints.every {
        return Err(Error::param(
            "checkpoint-every",
            "0",
            "an integer >= 1 (steps between checkpoints)",
        ));
    }
    if let (Some(file), Some(t)) = (checkpoints.restart, dump) {
        if t.every > 0 {
            return Err(Error::param(
                "dump-every",
                format!(
                    "a trajectory cannot be continued from the checkpoint {} (the dump of the \
                     interrupted run is only written when a run completes)",
                    file.display()
                ),
                "leave out --dump-every with --restart",
            ));
        }
    }
    let dt = scene.time_step();
    let book = scene.run.energy;
    let mut sim = Simulation::new(
        scene.build_system(),
        RunOptions {
            dt,
            skin: scene.run.skin,
            backend: Backend::from_parallel(parallel),
            // without the energy: the same trajectory without the per-channel booking
            kernel: if book {
                KernelChoice::Specialized
            } else {
                KernelChoice::Unbooked
            },
        },
    )?;
    let scale = energy_scale(&sim);
    let every = scene.run.energy_every.max(1);
    let mut rows = vec![];
    if book {
        rows.push(EnergyRow::new(0, 0.0, &sim.energy(), sim.last.active));
    }
    let energy_initial = sim.energy();
    let identity = (checkpoints.every.is_some() || checkpoints.restart.is_some())
        .then(|| SceneIdentity::new(scene, &sim.system, dt));
    let scene_name = scene.source.display().to_string();
    let mut dump = match dump {
        Some(t) if t.every > 0 => {
            let mut d =
                crate::output::dump::Dump::create_with(&t.path, t.options, Some(scene.atom_ids()))?;
            d.frame(&sim.system.particles, 0, 0.0)?;
            Some((d, t.every))
        }
        _ => None,
    };
    let (stop, separated) = match scene.run.stop {
        Stop::Steps(n) => (pipeline::Stop::Steps(n), None),
        Stop::Duration(d) => (pipeline::Stop::Duration(d), None),
        Stop::Separated {
            max_steps,
            hold_steps,
        } => (
            pipeline::Stop::Observers {
                max_steps,
                at_limit: "max_steps",
            },
            Some(hold_steps),
        ),
    };
    let limit = stop.step_limit(dt);
    let bodies: Vec<Vec<usize>> = (0..scene.bodies.len())
        .map(|b| {
            (0..sim.system.particles.len())
                .filter(|&k| sim.system.particles.body[k] as usize == b)
                .collect()
        })
        .collect();
    let mut recorder = SceneRecorder {
        book,
        every,
        limit,
        rows,
        extremes: Extremes {
            max_tension: sim.last.max_tension,
            max_overlap: sim.last.max_overlap,
        },
        separated: separated.map(|hold| (hold, &bodies[0][..], &bodies[1][..])),
        apart_for: 0,
        checkpoints: match (checkpoints.every, &identity) {
            (Some((file, n)), Some(identity)) => Some((file, n, identity, &scene_name[..])),
            _ => None,
        },
        energy_initial,
    };
    if let (Some(file), Some(identity)) = (checkpoints.restart, &identity) {
        let ck = Checkpoint::read(file)?;
        let restored = ck.restore(&mut sim, &scene_name, identity, &energy_initial)?;
        recorder.rows = restored.rows.into_owned();
        recorder.extremes = Extremes {
            max_tension: restored.max_tension,
            max_overlap: restored.max_overlap,
        };
        recorder.apart_for = restored.apart_for;
        if let Some(sink) = progress.as_mut() {
            sink(&format!(
                "restarted from {} at step {}/{}",
                file.display(),
                sim.step,
                limit
            ));
        }
    }
    let mut frames = dump.as_mut().map(|(d, n)| Frames::new(d, *n));
    let mut lines = progress.map(|sink| Progress::new(sink, limit, sim.step, start));
    let mut observers: Vec<&mut dyn Observer> = vec![];
    if let Some(f) = frames.as_mut() {
        observers.push(f);
    }
    if let Some(l) = lines.as_mut() {
        observers.push(l);
    }
    observers.push(&mut recorder);
    let stopped_by = sim.run_until(stop, &mut observers)?;
    drop(observers);
    let SceneRecorder {
        rows,
        extremes: Extremes {
            max_tension,
            max_overlap,
        },
        ..
    } = recorder;
    let energy_drift = book.then(|| EnergyDrift::of_rows(&rows, scale, energy_unit(&sim)));
    if let Some(d) = &energy_drift {
        // before the dump is renamed into place: a refused run leaves no file
        d.check(&scene.source.display().to_string(), strict)?;
    }
    if let Some((mut d, n)) = dump {
        // the final state is always the last frame (a stop between two frames included)
        if sim.step % n != 0 {
            d.frame(&sim.system.particles, sim.step, sim.time)?;
        }
        d.finish()?;
    }
    let p = &sim.system.particles;
    let body_summaries = bodies
        .iter()
        .map(|m| {
            let (mass, x, v) = centre_of_mass(p, m);
            BodySummary {
                monomers: m.len(),
                mass,
                com_position: x,
                com_velocity: v,
            }
        })
        .collect();
    let summary = RunSummary {
        scene: scene_name,
        particles: p.len(),
        dt,
        steps: sim.step,
        time: sim.time,
        stopped_by: stopped_by.to_string(),
        energy_initial: book.then_some(energy_initial),
        energy_final: book.then(|| sim.energy()),
        energy_drift,
        max_tensile_force: max_tension.max(0.0),
        max_overlap,
        contacts_live: sim.last.active,
        contacts_made: sim.contacts_made,
        contacts_broken: sim.contacts_broken,
        neighbor_builds: sim.neighbors.builds,
        bodies: body_summaries,
        wall_time_s: start.elapsed().as_secs_f64(),
    };
    Ok(RunResult {
        summary,
        energy: rows,
        simulation: sim,
    })
}

/// The observer of a scene run: energy rows every `every` steps (and at the limit and the
/// stop), the extremes, the `separated` stop rule (bodies 0 and 1 apart for `hold` steps) and
/// the checkpoints (which hold its state).
struct SceneRecorder<'a> {
    book: bool,
    every: u64,
    limit: u64,
    rows: Vec<EnergyRow>,
    extremes: Extremes,
    /// (hold steps, body 0, body 1).
    separated: Option<(u64, &'a [usize], &'a [usize])>,
    apart_for: u64,
    /// (file, every n steps, scene identity, scene name).
    checkpoints: Option<(&'a Path, u64, &'a SceneIdentity, &'a str)>,
    energy_initial: EnergyBudget,
}

impl SceneRecorder<'_> {
    fn row(&mut self, sim: &Simulation) {
        self.rows.push(EnergyRow::new(
            sim.step,
            sim.time,
            &sim.energy(),
            sim.last.active,
        ));
    }
}

impl Observer for SceneRecorder<'_> {
    fn on_step(&mut self, sim: &Simulation) -> Result<Control> {
        self.extremes.on_step(sim)?;
        if self.book && (sim.step.is_multiple_of(self.every) || sim.step == self.limit) {
            self.row(sim);
        }
        if let Some((hold, a, b)) = self.separated {
            if bodies_apart(sim, a, b) {
                self.apart_for += 1;
                if self.apart_for >= hold {
                    if self.book && self.rows.last().map(|r| r.step) != Some(sim.step) {
                        self.row(sim);
                    }
                    return Ok(Control::Stop("separated"));
                }
            } else {
                self.apart_for = 0;
            }
        }
        if let Some((file, n, identity, scene_name)) = self.checkpoints {
            if sim.step.is_multiple_of(n) {
                let state = RunProgress {
                    energy_initial: self.energy_initial,
                    rows: Cow::Borrowed(&self.rows),
                    max_tension: self.extremes.max_tension,
                    max_overlap: self.extremes.max_overlap,
                    apart_for: self.apart_for,
                    extension: Cow::Borrowed(&[]),
                };
                checkpoint::write(file, scene_name, identity, sim, &state)?;
            }
        }
        Ok(Control::Continue)
    }
}

/// True when no live contact joins bodies `a` and `b` and their centres of mass move apart.
pub fn bodies_apart(sim: &Simulation, a: &[usize], b: &[usize]) -> bool {
    let p = &sim.system.particles;
    let c = &sim.contacts;
    let ba = p.body[a[0]];
    let bb = p.body[b[0]];
    for k in 0..c.len() {
        if c.active[k] {
            let (x, y) = (p.body[c.i()[k] as usize], p.body[c.j()[k] as usize]);
            if (x == ba && y == bb) || (x == bb && y == ba) {
                return false;
            }
        }
    }
    let (_, xa, va) = centre_of_mass(p, a);
    let (_, xb, vb) = centre_of_mass(p, b);
    (xa - xb).dot(&(va - vb)) > 0.0
}

#[cfg(test)]
mod tests {

    /// Issue 11 item 5: energy.csv keeps the columns of earlier builds (with the always-zero
    /// `dissipated_cap`), its channels from the one channel list (the channel samples:
    /// `aggregate_collision`).
    #[test]
    fn energy_header_is_unchanged() {
        let header = |bytes: Vec<u8>| String::from_utf8(bytes).unwrap();
        let mut e = EnergyBudget::default();
        e.dissipated[Channel::Twisting] = 2.0;
        let mut w = csv::Writer::from_writer(vec![]);
        w.serialize(EnergyRow::new(3, 0.5, &e, 7)).unwrap();
        assert_eq!(
            header(w.into_inner().unwrap()),
            "step,time,kinetic_translation,kinetic_rotation,stored_normal,stored_springs,\
             dissipated_hysteresis,dissipated_damping,dissipated_sliding,dissipated_rolling,\
             dissipated_twisting,dissipated_stiffness_change,dissipated_cap,total,contacts\n\
             3,0.5,0.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0,2.0,0.0,0.0,2.0,7\n"
        );
    }

    use super::*;
    use crate::engine::observe::EnergyBudget;

    fn rows(totals: &[f64]) -> Vec<EnergyRow> {
        totals
            .iter()
            .enumerate()
            .map(|(k, &e)| {
                let b = EnergyBudget {
                    kinetic_translation: e,
                    ..Default::default()
                };
                EnergyRow::new(k as u64, k as f64 * 1e-9, &b, 0)
            })
            .collect()
    }

    /// Issue 13 item 3: an excursion that returns (the fitted slope sees almost nothing) is
    /// caught by max_abs; the online tracker of the aggregate runs agrees with the rows.
    #[test]
    fn max_abs_catches_an_excursion_the_slope_misses() {
        let series = [1.0, 1.0, 5.3, 1.0, 1.0];
        let r = rows(&series);
        let d = EnergyDrift::of_rows(&r, 1.0, "K0");
        assert!(d.slope.abs() < DRIFT_THRESHOLD, "{d:?}");
        assert!((d.max_abs - 4.3).abs() < 1e-12 && d.exceeded, "{d:?}");
        assert_eq!(d.final_drift, 0.0);
        let mut t = DriftTracker::new(0.0, series[0]);
        for (k, &e) in series.iter().enumerate().skip(1) {
            t.push(k as f64 * 1e-9, e);
        }
        let o = t.finish(1.0, "K0");
        assert_eq!(o.max_abs, d.max_abs);
        assert_eq!(o.fluctuation, d.fluctuation);
        assert!((o.slope - d.slope).abs() < 1e-12, "{o:?} {d:?}");
        assert!(d.check("x", false).is_ok() && d.check("x", true).is_err());
        let quiet = EnergyDrift::of_rows(&rows(&[1.0, 1.001, 1.0]), 1.0, "K0");
        assert!(!quiet.exceeded && quiet.warning("x").is_none());
    }
}
