//! `dustmd run`: one scene, an energy time series and a summary.

use crate::contact::Normal;
use crate::error::Result;
use crate::observe::{centre_of_mass, least_squares_slope, EnergyBudget};
use crate::scene::{Scene, Stop};
use crate::simulation::{RunOptions, Simulation};
use nalgebra::Vector3;
use serde::Serialize;
use std::time::Instant;

/// One row of energy.csv (J; time in s).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct EnergyRow {
    pub step: u64,
    pub time: f64,
    pub kinetic_translation: f64,
    pub kinetic_rotation: f64,
    pub stored_normal: f64,
    pub stored_springs: f64,
    pub dissipated_hysteresis: f64,
    pub dissipated_damping: f64,
    pub dissipated_sliding: f64,
    pub dissipated_rolling: f64,
    pub dissipated_twisting: f64,
    pub dissipated_stiffness_change: f64,
    pub dissipated_cap: f64,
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
            dissipated_hysteresis: e.dissipated.hysteresis,
            dissipated_damping: e.dissipated.damping,
            dissipated_sliding: e.dissipated.sliding,
            dissipated_rolling: e.dissipated.rolling,
            dissipated_twisting: e.dissipated.twisting,
            dissipated_stiffness_change: e.dissipated.stiffness_change,
            dissipated_cap: e.dissipated.cap,
            total: e.total(),
            contacts,
        }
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

/// Energy scale of a simulation (J).
pub fn energy_scale(sim: &Simulation) -> f64 {
    match sim.system.model.normal {
        Normal::Jkr { detach } => sim.system.pair_params[0].jkr.break_energy(detach),
        Normal::Hertz | Normal::ThorntonNing { .. } => {
            sim.energy().total().abs().max(f64::MIN_POSITIVE)
        }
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
    pub energy_drift: Option<DriftReport>,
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

/// Run a scene to its stop condition. `progress` prints a line every 10 % to stderr.
pub fn run_scene(scene: &Scene, parallel: bool, progress: bool) -> Result<RunResult> {
    run_scene_with_dump(scene, parallel, progress, None)
}

/// As [`run_scene`], also writing a trajectory (file, every N steps, format and units; atom ids
/// from [`Scene::atom_ids`], type = body + 1).
pub fn run_scene_with_dump(
    scene: &Scene,
    parallel: bool,
    progress: bool,
    dump: Option<&crate::output::dump::DumpTarget>,
) -> Result<RunResult> {
    let start = Instant::now();
    let dt = scene.time_step();
    let mut sim = Simulation::new(
        scene.build_system(),
        RunOptions {
            dt,
            skin: scene.run.skin,
            parallel,
        },
    )?;
    let book = scene.run.energy;
    if !book {
        // the same trajectory without the per-channel energy booking
        sim.kernel = crate::forces::KernelChoice::Unbooked;
    }
    let scale = energy_scale(&sim);
    let every = scene.run.energy_every.max(1);
    let mut rows = vec![];
    if book {
        rows.push(EnergyRow::new(0, 0.0, &sim.energy(), sim.last.active));
    }
    let energy_initial = sim.energy();
    let mut dump = match dump {
        Some(t) if t.every > 0 => {
            let mut d =
                crate::output::dump::Dump::create_with(&t.path, t.options, Some(scene.atom_ids()))?;
            d.frame(&sim.system.particles, 0, 0.0)?;
            Some((d, t.every))
        }
        _ => None,
    };
    let mut max_tension = sim.last.max_tension;
    let mut max_overlap = sim.last.max_overlap;
    let (limit, separated) = match scene.run.stop {
        Stop::Steps(n) => (n, None),
        Stop::Duration(d) => (((d / dt).round() as u64).max(1), None),
        Stop::Separated {
            max_steps,
            hold_steps,
        } => (max_steps, Some(hold_steps)),
    };
    let bodies: Vec<Vec<usize>> = (0..scene.bodies.len())
        .map(|b| {
            (0..sim.system.particles.len())
                .filter(|&k| sim.system.particles.body[k] as usize == b)
                .collect()
        })
        .collect();
    let mut stopped_by = match scene.run.stop {
        Stop::Steps(_) => "steps",
        Stop::Duration(_) => "duration",
        Stop::Separated { .. } => "max_steps",
    };
    let mut apart_for = 0u64;
    let mut next_report = limit / 10;
    while sim.step < limit {
        sim.step()?;
        max_tension = max_tension.max(sim.last.max_tension);
        max_overlap = max_overlap.max(sim.last.max_overlap);
        if let Some((d, n)) = dump.as_mut() {
            if sim.step % *n == 0 {
                d.frame(&sim.system.particles, sim.step, sim.time)?;
            }
        }
        if book && (sim.step % every == 0 || sim.step == limit) {
            rows.push(EnergyRow::new(
                sim.step,
                sim.time,
                &sim.energy(),
                sim.last.active,
            ));
        }
        if progress && sim.step >= next_report && next_report > 0 {
            eprintln!(
                "step {}/{} ({:.0} %), {} contacts, {:.1} s",
                sim.step,
                limit,
                100.0 * sim.step as f64 / limit as f64,
                sim.last.active,
                start.elapsed().as_secs_f64()
            );
            next_report += limit / 10;
        }
        if let Some(hold) = separated {
            if bodies_apart(&sim, &bodies[0], &bodies[1]) {
                apart_for += 1;
                if apart_for >= hold {
                    stopped_by = "separated";
                    if book && rows.last().map(|r| r.step) != Some(sim.step) {
                        rows.push(EnergyRow::new(
                            sim.step,
                            sim.time,
                            &sim.energy(),
                            sim.last.active,
                        ));
                    }
                    break;
                }
            } else {
                apart_for = 0;
            }
        }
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
        scene: scene.source.display().to_string(),
        particles: p.len(),
        dt,
        steps: sim.step,
        time: sim.time,
        stopped_by: stopped_by.to_string(),
        energy_initial: book.then_some(energy_initial),
        energy_final: book.then(|| sim.energy()),
        energy_drift: book.then(|| drift(&rows, scale)),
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
