//! Head-on or off-axis collision of two monomers (`dustmd collide`).

use crate::contact::{ContactModel, Normal, ResolvedModel};
use crate::engine::observe::{Dissipation, EnergyBudget};
use crate::engine::simulation::{RunOptions, Simulation};
use crate::engine::system::{ParticleSpec, ParticleType, System};
use crate::error::{Error, Result};
use crate::experiment::run::{drift, energy_scale, energy_unit, EnergyDrift, EnergyRow};
use crate::material::Material;
use crate::theory;
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;

/// Default time step rule: `min(0.005 × fastest period, 0.005 × δ_c / v)`: a step resolves the
/// fastest oscillation by 200 steps and moves the pair by at most 0.5 % of δ_c (of the yield
/// overlap δ_y = a_y²/R for Thornton–Ning).
pub const DT_PER_CRITICAL_OVERLAP: f64 = 0.005;

/// Longest accepted monomer collision (steps): approach over the gap plus the stick cap.
/// About 3e6 steps/s for a pair, so 1e9 steps is ~5 minutes; a run estimated longer (e.g.
/// `--velocity 1e-12`, which needs 4e11 steps to close a 2e-11 m gap) is refused with the
/// slowest speed that fits, instead of hanging.
pub const MAX_COLLISION_STEPS: f64 = 1e9;

/// Parameters of a two-monomer collision (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonomerCollision {
    pub material: Material,
    pub model: ContactModel,
    /// Relative speed (m/s).
    pub velocity: f64,
    /// Impact parameter (m), offset of the centres perpendicular to the velocity.
    pub impact_parameter: f64,
    /// Time step (s); `None` = [`default_dt`].
    pub dt: Option<f64>,
    /// Initial surface gap along the velocity (m).
    pub gap: f64,
    /// A contact alive this many normal periods after it formed counts as stuck.
    pub stick_periods: f64,
}

impl MonomerCollision {
    /// Head-on collision of two silica monomers with a model at speed v.
    pub fn new(model: ContactModel, velocity: f64) -> Self {
        MonomerCollision {
            material: Material::SILICA,
            model,
            velocity,
            impact_parameter: 0.0,
            dt: None,
            gap: 2e-11,
            stick_periods: 20.0,
        }
    }
}

/// Result of a two-monomer collision (SI). Printed by `dustmd collide --json`.
#[derive(Debug, Clone, Serialize)]
pub struct CollisionResult {
    /// "stick" or "bounce".
    pub outcome: String,
    /// Relative speed before (m/s).
    pub v_in: f64,
    /// Relative speed after separation (m/s); 0 for a stuck pair.
    pub v_out: f64,
    /// Coefficient of restitution including rotation (Schräpler et al. 2012, Eq. 1).
    pub e: f64,
    /// Translational coefficient of restitution |ΔV|_after / v.
    pub e_v: f64,
    /// Largest tensile normal force (elastic + damping) during the contact (N).
    pub max_tensile_force: f64,
    /// Overlap at the closest approach, i.e. the largest overlap (m).
    pub max_overlap: f64,
    /// Time in contact (s).
    pub contact_time: f64,
    pub steps: u64,
    pub dt: f64,
    /// Simulated-time cap for sticking (s after first contact).
    pub time_cap: f64,
    pub impact_parameter: f64,
    /// Drift of the energy budget K + U + D, in E_break for JKR (|E(0)| otherwise), every
    /// step from the start; `exceeded` above [`crate::experiment::run::DRIFT_THRESHOLD`].
    pub energy_drift: EnergyDrift,
    /// Dissipated energy per channel at the end (J).
    pub dissipated: Dissipation,
    pub energy_final: EnergyBudget,
}

/// Default dt (s) for a collision at relative speed v.
pub fn default_dt(material: &Material, model: &ContactModel, velocity: f64) -> f64 {
    let resolved = ResolvedModel::single(*material, *model);
    let fastest = resolved.fastest_period();
    let (dc, _) = resolved.overlap_scale(0);
    let by_period = theory::DT_AUTO_FRACTION * fastest;
    if velocity > 0.0 && dc > 0.0 {
        by_period.min(DT_PER_CRITICAL_OVERLAP * dc / velocity)
    } else {
        by_period
    }
}

fn two_monomers(m: &Material, model: &ContactModel, v: f64, b: f64, gap: f64) -> System {
    let r = m.radius;
    let types = vec![ParticleType {
        radius: r,
        material: 0,
    }];
    let cos = (1.0 - (b / (2.0 * r)).powi(2)).max(0.0).sqrt();
    // place the centres so that the surface gap along x at b is `gap`
    let dx = 2.0 * r * cos + gap;
    let spec = |sign: f64, body: u32| ParticleSpec {
        position: Vector3::new(-sign * 0.5 * dx, -sign * 0.5 * b, 0.0),
        velocity: Vector3::new(sign * 0.5 * v, 0.0, 0.0),
        omega: Vector3::zeros(),
        orientation: UnitQuaternion::identity(),
        kind: 0,
        body,
        prescribed: false,
    };
    System::new(vec![*m], types, *model, &[spec(1.0, 0), spec(-1.0, 1)])
}

/// Run one collision.
pub fn collide(c: &MonomerCollision) -> Result<CollisionResult> {
    if !(c.velocity.is_finite() && c.velocity > 0.0) {
        return Err(Error::param(
            "velocity",
            format!("{}", c.velocity),
            "a relative speed > 0 m/s",
        ));
    }
    c.material
        .check_speed(c.velocity)
        .map_err(|valid| Error::param("velocity", format!("{:e} m/s", c.velocity), valid))?;
    let r = c.material.radius;
    if !(c.impact_parameter.is_finite()
        && c.impact_parameter >= 0.0
        && c.impact_parameter < 2.0 * r)
    {
        return Err(Error::param(
            "impact-parameter",
            format!("{} m", c.impact_parameter),
            format!("0 <= b < 2r = {:.4e} m (larger b misses)", 2.0 * r),
        ));
    }
    if !(c.gap.is_finite() && c.gap > 0.0) {
        return Err(Error::param(
            "gap",
            format!("{} m", c.gap),
            "an initial surface gap > 0 m",
        ));
    }
    let dt =
        c.dt.unwrap_or_else(|| default_dt(&c.material, &c.model, c.velocity));
    let sys = two_monomers(&c.material, &c.model, c.velocity, c.impact_parameter, c.gap);
    let mut sim = Simulation::new(
        sys,
        RunOptions {
            dt,
            skin: None,
            parallel: false,
        },
    )?;
    let scale = energy_scale(&sim);
    let period = sim
        .system
        .model
        .periods_with(0, c.material.mass_of(r), c.material.inertia_of(r))
        .normal;
    let time_cap = c.stick_periods * period;
    let (cap_f, approach_f) = (
        (time_cap / dt).ceil(),
        (c.gap / c.velocity / dt).ceil() + 10.0,
    );
    if (cap_f + approach_f).is_nan() || cap_f + approach_f > MAX_COLLISION_STEPS {
        let v_min = c.gap / ((MAX_COLLISION_STEPS - cap_f).max(1.0) * dt);
        return Err(Error::param(
            "velocity",
            format!(
                "{:e} m/s with gap {:e} m, dt {dt:.4e} s and a stick cap of {time_cap:.4e} s needs {:.4e} steps",
                c.velocity,
                c.gap,
                cap_f + approach_f
            ),
            format!(
                "a run of at most {MAX_COLLISION_STEPS:.0e} steps: v >= {v_min:.4e} m/s at this gap and dt, a smaller --gap, or fewer --stick-periods"
            ),
        ));
    }
    let cap_steps = cap_f as u64;
    let approach_steps = approach_f as u64;
    let e_before = sim.energy();
    let t_rot_before = e_before.kinetic_rotation;
    let mut rows = vec![];
    let every = ((approach_steps + cap_steps) / 20_000).max(1);
    let mut max_tension: f64 = 0.0;
    let mut max_overlap = f64::NEG_INFINITY;
    let mut first_contact: Option<u64> = None;
    let mut broken_at: Option<u64> = None;
    let mut outcome = "stick";
    let e0 = e_before.total();
    let mut max_dev: f64 = 0.0;
    loop {
        sim.step()?;
        let dev = (sim.energy().total() - e0).abs();
        if !max_dev.is_nan() && (dev.is_nan() || dev > max_dev) {
            max_dev = dev;
        }
        let live = sim.last.active > 0;
        if live {
            max_tension = max_tension.max(sim.last.max_tension);
            max_overlap = max_overlap.max(sim.last.max_overlap);
        }
        if first_contact.is_some() && sim.step % every == 0 {
            rows.push(EnergyRow::new(
                sim.step,
                sim.time,
                &sim.energy(),
                sim.last.active,
            ));
        }
        match (first_contact, live) {
            (None, true) => {
                first_contact = Some(sim.step);
                rows.push(EnergyRow::new(sim.step, sim.time, &sim.energy(), 1));
            }
            (None, false) if sim.step > approach_steps * 4 + 1000 => {
                return Err(Error::InitialState("the monomers never touched".into()));
            }
            (Some(_), false) => {
                let b = *broken_at.get_or_insert(sim.step);
                if sim.step >= b + 10 {
                    outcome = "bounce";
                    break;
                }
            }
            (Some(t0), true) => {
                broken_at = None;
                if sim.step - t0 > cap_steps {
                    break;
                }
            }
            _ => {}
        }
    }
    let contact_end = broken_at.unwrap_or(sim.step);
    let p = &sim.system.particles;
    let dv = p.velocity[0] - p.velocity[1];
    let mu = 0.5 * p.mass[0];
    let (e_v, e, v_out) = if outcome == "bounce" {
        let t_rot: f64 = (0..2)
            .map(|k| 0.5 * p.inertia[k] * p.omega[k].norm_squared())
            .sum();
        let num = 0.5 * mu * dv.norm_squared() + t_rot;
        let den = 0.5 * mu * c.velocity * c.velocity + t_rot_before;
        (dv.norm() / c.velocity, (num / den).sqrt(), dv.norm())
    } else {
        (0.0, 0.0, 0.0)
    };
    rows.push(EnergyRow::new(
        sim.step,
        sim.time,
        &sim.energy(),
        sim.last.active,
    ));
    let dr = EnergyDrift::new(
        &drift(&rows, scale),
        max_dev,
        sim.energy().total() - e0,
        energy_unit(&sim),
    );
    Ok(CollisionResult {
        outcome: outcome.to_string(),
        v_in: c.velocity,
        v_out,
        e,
        e_v,
        max_tensile_force: max_tension,
        max_overlap,
        contact_time: (contact_end - first_contact.unwrap_or(contact_end)) as f64 * dt,
        steps: sim.step,
        dt,
        time_cap,
        impact_parameter: c.impact_parameter,
        energy_drift: dr,
        dissipated: sim.dissipated,
        energy_final: sim.energy(),
    })
}

/// Sticking threshold by bisection between `lo` (must stick) and `hi` (must bounce), to a
/// relative resolution `rel_tol`. Returns (threshold, number of collisions run).
pub fn sticking_threshold(
    base: &MonomerCollision,
    lo: f64,
    hi: f64,
    rel_tol: f64,
) -> Result<(f64, usize)> {
    let run = |v: f64| -> Result<bool> {
        let mut c = *base;
        c.velocity = v;
        Ok(collide(&c)?.outcome == "stick")
    };
    let (mut lo, mut hi) = (lo, hi);
    let mut n = 2;
    if !run(lo)? {
        return Err(Error::param(
            "lo",
            format!("{lo} m/s bounces"),
            "a speed that sticks",
        ));
    }
    if run(hi)? {
        return Err(Error::param(
            "hi",
            format!("{hi} m/s sticks"),
            "a speed that bounces",
        ));
    }
    while (hi - lo) > rel_tol * lo {
        let mid = 0.5 * (lo + hi);
        n += 1;
        if run(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((0.5 * (lo + hi), n))
}

/// True for a model whose normal slot is JKR.
pub fn is_adhesive(model: &ContactModel) -> bool {
    matches!(model.normal, Normal::Jkr { .. })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Damping, Detach};
    use crate::material::PairProperties;

    /// Collide's default dt sits below the (damped) limit of the resolved model (moved here
    /// from `theory`, which no longer imports the experiments).
    #[test]
    fn default_dt_is_below_the_damped_limit() {
        let m = Material::SILICA;
        let eta = Damping::eta_from_t_vis(1e-7, PairProperties::same(&m).effective_modulus, 0.17);
        for damping in [
            Damping::None,
            Damping::Constant { coefficient: 1.0 },
            Damping::Viscoelastic { eta },
        ] {
            let mut model = ContactModel::jkr(Detach::Displacement);
            model.damping = damping;
            let limit = ResolvedModel::single(m, model).dt_limit();
            assert!(default_dt(&m, &model, 0.1) < limit, "{damping:?}");
        }
    }
}
