//! Collision of two aggregates (physics.md §9): placement in the centre-of-mass frame, run
//! until separated or stuck, outcome, restitution with rotation, dissipation per channel.

use crate::contact::ContactModel;
use crate::error::{Error, Result};
use crate::fragments::{self, Classification, OutcomeThresholds};
use crate::material::Material;
use crate::observe::Dissipation;
use crate::simulation::{RunOptions, Simulation};
use crate::system::{ParticleSpec, ParticleType, System};
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use std::time::Instant;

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
}

/// One sample of the dissipation channels over time.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ChannelSample {
    pub time: f64,
    pub contacts: u32,
    pub hysteresis: f64,
    pub damping: f64,
    pub sliding: f64,
    pub rolling: f64,
    pub twisting: f64,
    pub stiffness_change: f64,
    pub kinetic: f64,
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
    pub dissipated: Dissipation,
    pub initial_kinetic_energy: f64,
    pub energy_drift_fraction: f64,
    pub channels: Vec<ChannelSample>,
    pub wall_time_s: f64,
    /// Largest tensile normal force on any contact during the run (N).
    pub max_tensile_force: f64,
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
    let r = c.material.radius;
    let a = centred(&c.projectile, &c.orientation_projectile);
    let b = centred(&c.target, &c.orientation_target);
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

/// Run one collision (default neighbour skin).
pub fn run(c: &AggregateCollision) -> Result<AggregateCollisionResult> {
    run_with_skin(c, None)
}

/// Run one collision with a Verlet skin (m; `None` = the default of [`RunOptions`]).
pub fn run_with_skin(
    c: &AggregateCollision,
    skin: Option<f64>,
) -> Result<AggregateCollisionResult> {
    let start = Instant::now();
    let sys = build(c)?;
    let mut sim = Simulation::new(
        sys,
        RunOptions {
            dt: c.dt,
            skin,
            parallel: c.parallel,
        },
    )?;
    let mut max_tension = sim.last.max_tension;
    let n = sim.system.particles.len();
    let n_a = c.projectile.len();
    let m_total: f64 = sim.system.particles.mass.iter().sum();
    let m_a: f64 = sim.system.particles.mass[..n_a].iter().sum();
    let mu = m_a * (m_total - m_a) / m_total;
    let mut dump = match &c.dump {
        Some(t) if t.every > 0 => {
            let mut d = crate::output::dump::Dump::create_with(&t.path, t.options, None)?;
            d.frame(&sim.system.particles, 0, 0.0)?;
            Some((d, t.every))
        }
        _ => None,
    };
    let e0 = sim.energy();
    let k0 = e0.kinetic_translation + e0.kinetic_rotation;
    let total0 = e0.total();
    let t_rot_before = 0.0; // bodies start without spin
    let approach = (2.0 * c.gap / c.velocity / c.dt).ceil() as u64 + 1000;
    let cap_steps = approach + (c.time_cap / c.dt).ceil() as u64;
    let settle_steps = (c.settle_time / c.dt).ceil() as u64;
    let check = 10u64;
    let mut apart_for = 0u64;
    let mut last_change = 0u64;
    let mut touched = false;
    let mut stopped_by = "time_cap";
    let mut channels = vec![];
    let record = |sim: &Simulation, channels: &mut Vec<ChannelSample>| {
        let e = sim.energy();
        let d = e.dissipated;
        channels.push(ChannelSample {
            time: sim.time,
            contacts: sim.last.active,
            hysteresis: d.hysteresis,
            damping: d.damping,
            sliding: d.sliding,
            rolling: d.rolling,
            twisting: d.twisting,
            stiffness_change: d.stiffness_change,
            kinetic: e.kinetic_translation + e.kinetic_rotation,
        });
    };
    while sim.step < cap_steps {
        sim.step()?;
        max_tension = max_tension.max(sim.last.max_tension);
        if sim.last.made > 0 || sim.last.broken > 0 {
            last_change = sim.step;
            if sim.last.made > 0 && !touched {
                // any contact between the bodies?
                touched = true;
            }
        }
        if c.record_every > 0 && sim.step % c.record_every == 0 {
            record(&sim, &mut channels);
        }
        if let Some((d, every)) = dump.as_mut() {
            if sim.step % *every == 0 {
                d.frame(&sim.system.particles, sim.step, sim.time)?;
            }
        }
        if !touched || sim.step % check != 0 {
            continue;
        }
        let lab = labels(&sim);
        let n_frag = lab.iter().cloned().max().unwrap_or(0) + 1;
        if n_frag >= 2 {
            let f0: Vec<usize> = (0..n).filter(|&k| lab[k] == 0).collect();
            let f1: Vec<usize> = (0..n).filter(|&k| lab[k] == 1).collect();
            let a = fragments::fragment(&sim.system.particles, &f0);
            let b = fragments::fragment(&sim.system.particles, &f1);
            let receding = (a.com - b.com).dot(&(a.velocity - b.velocity)) > 0.0;
            // no neighbour-list pair between them ⇒ surface gap > 0 and outside contact range
            let mut near = false;
            for k in 0..sim.contacts.len() {
                let (i, j) = (sim.contacts.i()[k] as usize, sim.contacts.j()[k] as usize);
                let (li, lj) = (lab[i], lab[j]);
                if (li == 0 && lj == 1) || (li == 1 && lj == 0) {
                    near = true;
                    break;
                }
            }
            if receding && !near {
                apart_for += check;
                if apart_for >= c.hold_steps {
                    stopped_by = "separated";
                    break;
                }
            } else {
                apart_for = 0;
            }
        } else {
            apart_for = 0;
            if sim.step - last_change >= settle_steps {
                stopped_by = "settled";
                break;
            }
        }
    }
    if c.record_every > 0 {
        record(&sim, &mut channels);
    }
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
    let (mut e_v, mut e, mut v_eff) = (f64::NAN, f64::NAN, f64::NAN);
    if outcome == fragments::Outcome::Bounce {
        let f0: Vec<usize> = (0..n).filter(|&k| lab[k] == 0).collect();
        let f1: Vec<usize> = (0..n).filter(|&k| lab[k] == 1).collect();
        let a = fragments::fragment(&sim.system.particles, &f0);
        let b = fragments::fragment(&sim.system.particles, &f1);
        let r = fragments::restitution(&a, &b, c.velocity, t_rot_before, mu);
        (e_v, e, v_eff) = (r.e_v, r.e, r.v_eff);
    }
    let total = sim.energy().total();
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
        dissipated: sim.dissipated,
        initial_kinetic_energy: k0,
        energy_drift_fraction: (total - total0) / k0,
        channels,
        wall_time_s: start.elapsed().as_secs_f64(),
        max_tensile_force: max_tension.max(0.0),
        skin: sim.neighbors.skin,
        neighbor_builds: sim.neighbors.builds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The grid search gives exactly the all-pairs minimum, near (grid path) and far (fallback).
    #[test]
    fn min_gap_equals_the_all_pairs_minimum() {
        let mut rnd = crate::experiment::bench::centred_uniform(3);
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
