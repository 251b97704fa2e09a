//! Head-on or off-axis collision of two monomers (`dustmd collide`).

use crate::contact::{
    ContactModel, Damping, Detach, HertzNormal, JkrNormal, Normal, PairParams, ResolvedModel,
    TnNormal, TnVariant, ViscoelasticDamping, YieldLimit,
};
use crate::engine::observe::{Dissipation, EnergyBudget};
use crate::engine::pipeline::{Control, Observer, Stop};
use crate::engine::simulation::{Backend, RunOptions, Simulation};
use crate::engine::system::{ParticleSpec, ParticleType, System};
use crate::error::{Error, Result};
use crate::experiment::run::{drift, energy_scale, energy_unit, EnergyDrift, EnergyRow};
use crate::material::{Material, PairProperties};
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
    let mut sim = Simulation::new(sys, RunOptions::new(dt, Backend::Serial))?;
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
    let e0 = e_before.total();
    let mut tracker = PairTracker {
        rows: vec![],
        every: ((approach_steps + cap_steps) / 20_000).max(1),
        approach_steps,
        cap_steps,
        e0,
        max_dev: 0.0,
        max_tension: 0.0,
        max_overlap: f64::NEG_INFINITY,
        first_contact: None,
        broken_at: None,
    };
    // no step limit: the pair sticks (the cap), bounces or never touches (an error)
    let outcome = sim.run_until(
        Stop::Observers {
            max_steps: u64::MAX,
            at_limit: "stick",
        },
        &mut [&mut tracker],
    )?;
    let PairTracker {
        mut rows,
        max_dev,
        max_tension,
        max_overlap,
        first_contact,
        broken_at,
        ..
    } = tracker;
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

/// The observer of a two-monomer collision: energy rows from the first contact on, the energy
/// deviation, the extremes while in contact, and the outcome: "bounce" 10 steps after the
/// contact broke, "stick" when it lived `cap_steps` steps.
struct PairTracker {
    rows: Vec<EnergyRow>,
    every: u64,
    approach_steps: u64,
    cap_steps: u64,
    e0: f64,
    max_dev: f64,
    max_tension: f64,
    max_overlap: f64,
    first_contact: Option<u64>,
    broken_at: Option<u64>,
}

impl Observer for PairTracker {
    fn on_step(&mut self, sim: &Simulation) -> Result<Control> {
        let dev = (sim.energy().total() - self.e0).abs();
        if !self.max_dev.is_nan() && (dev.is_nan() || dev > self.max_dev) {
            self.max_dev = dev;
        }
        let live = sim.last.active > 0;
        if live {
            self.max_tension = self.max_tension.max(sim.last.max_tension);
            self.max_overlap = self.max_overlap.max(sim.last.max_overlap);
        }
        if self.first_contact.is_some() && sim.step.is_multiple_of(self.every) {
            self.rows.push(EnergyRow::new(
                sim.step,
                sim.time,
                &sim.energy(),
                sim.last.active,
            ));
        }
        match (self.first_contact, live) {
            (None, true) => {
                self.first_contact = Some(sim.step);
                self.rows
                    .push(EnergyRow::new(sim.step, sim.time, &sim.energy(), 1));
            }
            (None, false) if sim.step > self.approach_steps * 4 + 1000 => {
                return Err(Error::InitialState("the monomers never touched".into()));
            }
            (Some(_), false) => {
                let b = *self.broken_at.get_or_insert(sim.step);
                if sim.step >= b + 10 {
                    return Ok(Control::Stop("bounce"));
                }
            }
            (Some(t0), true) => {
                self.broken_at = None;
                if sim.step - t0 > self.cap_steps {
                    return Ok(Control::Stop("stick"));
                }
            }
            _ => {}
        }
        Ok(Control::Continue)
    }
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

/// Contact model family of a monomer collision (`dustmd collide --model`), before the choices
/// of a [`ModelChoice`] replace its slots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Family {
    /// JKR normal force only, break rule displacement.
    Jkr,
    /// Preset `seizinger_silicate` (Wada sliding/rolling/twisting, viscoelastic damping).
    Wada,
    /// Preset `lammps_silica` (what `pair_style granular` runs).
    Lammps,
}

/// Normal force law that replaces the family's normal slot (`dustmd collide --normal`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalLaw {
    /// JKR adhesion with the chosen (or the family's) break rule.
    Jkr,
    /// Hertz, no adhesion.
    Hertz,
    /// Thornton–Ning elastic–perfectly-plastic; needs exactly one yield limit.
    ThorntonNing,
}

/// Invalid choices of a monomer collision's model. The messages name the `dustmd collide`
/// flags the choices come from and what is valid.
#[derive(Debug, thiserror::Error)]
pub enum ModelChoiceError {
    #[error(
        "--detach applies to the JKR normal slot only (Hertz has no adhesion and no break rule)"
    )]
    DetachWithoutJkr,
    #[error("--surface-energy {value}: out of range (valid: {valid})")]
    SurfaceEnergy { value: f64, valid: &'static str },
    #[error("--tn-variant, --yield-ratio and --yield-stress belong to --normal thornton-ning")]
    YieldWithoutThorntonNing,
    #[error(
        "--normal thornton-ning needs exactly one of --yield-ratio (a_y/r, 0 < ratio <= 1) and --yield-stress (p_y in Pa, textbook only)"
    )]
    YieldLimit,
    #[error("--surface-energy {message} (valid: {valid})")]
    MaterialForModel {
        message: String,
        valid: &'static str,
    },
    #[error("--damping {spec}: T_vis `{value}` is not a number (seconds)")]
    DampingNumber {
        spec: String,
        value: String,
        #[source]
        source: std::num::ParseFloatError,
    },
    #[error("--damping {spec}: T_vis must be >= 0 s")]
    DampingRange { spec: String },
    #[error(
        "--damping `{spec}`: valid values are `none` or `viscoelastic:<T_vis in s>` (e.g. viscoelastic:1.25e-11)"
    )]
    DampingSyntax { spec: String },
}

/// The model of a monomer collision as `dustmd collide` is given it: a family and the slots and
/// material values that replace the family's. [`ModelChoice::resolve`] makes the material and
/// the contact model. The material is silica (physics.md §1) with `surface_energy` replaced.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelChoice {
    pub family: Family,
    /// Normal law; `None`: JKR.
    pub normal: Option<NormalLaw>,
    /// JKR break rule; `None`: the family's (force for `Lammps`, else displacement).
    pub detach: Option<Detach>,
    /// Thornton–Ning variant; `None`: textbook.
    pub tn_variant: Option<TnVariant>,
    /// Thornton–Ning yield radius over the monomer radius, a_y = ratio·r.
    pub yield_ratio: Option<f64>,
    /// Thornton–Ning limiting contact pressure p_y (Pa), textbook only.
    pub yield_stress: Option<f64>,
    /// Surface energy of one surface γ (J/m²); `None`: silica's.
    pub surface_energy: Option<f64>,
    /// Normal damping, `none` or `viscoelastic:<T_vis in s>` (η = 2 T_vis E*/ν²); `None`: the
    /// family's.
    pub damping: Option<String>,
}

impl ModelChoice {
    /// The family's model with nothing replaced.
    pub fn family(family: Family) -> Self {
        ModelChoice {
            family,
            normal: None,
            detach: None,
            tn_variant: None,
            yield_ratio: None,
            yield_stress: None,
            surface_energy: None,
            damping: None,
        }
    }

    /// Material and contact model of these choices, checked in the order the flags are
    /// reported: break rule, surface energy, normal slot, material for the model, damping.
    pub fn resolve(&self) -> std::result::Result<(Material, ContactModel), ModelChoiceError> {
        if self.normal == Some(NormalLaw::Hertz) && self.detach.is_some() {
            return Err(ModelChoiceError::DetachWithoutJkr);
        }
        let mut material = Material::SILICA;
        if let Some(g) = self.surface_energy {
            if let Err(valid) = Material::check_field("surface_energy", g) {
                return Err(ModelChoiceError::SurfaceEnergy { value: g, valid });
            }
            material.surface_energy = g;
        }
        let mut model = match self.family {
            Family::Jkr => ContactModel::jkr(Detach::Displacement),
            Family::Wada => crate::preset::seizinger_silicate().model_for(&material),
            Family::Lammps => crate::preset::lammps_silica().model_for(&material),
        };
        let family_detach = match model.normal {
            Normal::Jkr(JkrNormal { detach }) => detach,
            _ => Detach::Displacement,
        };
        model.normal = self.normal_slot(self.detach.unwrap_or(family_detach))?;
        if let Err((_, message, valid)) = model.check_material(&material) {
            return Err(ModelChoiceError::MaterialForModel { message, valid });
        }
        if let Some(d) = &self.damping {
            model.damping = parse_damping(d, &material)?;
        }
        Ok((material, model))
    }

    fn normal_slot(&self, detach: Detach) -> std::result::Result<Normal, ModelChoiceError> {
        let normal = self.normal.unwrap_or(NormalLaw::Jkr);
        if normal != NormalLaw::ThorntonNing {
            if self.tn_variant.is_some()
                || self.yield_ratio.is_some()
                || self.yield_stress.is_some()
            {
                return Err(ModelChoiceError::YieldWithoutThorntonNing);
            }
            return Ok(match normal {
                NormalLaw::Hertz => Normal::Hertz(HertzNormal::default()),
                _ => Normal::Jkr(JkrNormal { detach }),
            });
        }
        let yield_limit = match (self.yield_ratio, self.yield_stress) {
            (Some(q), None) => YieldLimit::Ratio(q),
            (None, Some(p)) => YieldLimit::Stress(p),
            _ => return Err(ModelChoiceError::YieldLimit),
        };
        Ok(Normal::ThorntonNing(TnNormal {
            variant: self.tn_variant.unwrap_or(TnVariant::Textbook),
            yield_limit,
        }))
    }
}

/// Normal damping from `none` or `viscoelastic:<T_vis in s>` for a pair of `material`
/// monomers: η = 2 T_vis E*/ν² ([`Damping::eta_from_t_vis`]).
pub fn parse_damping(
    spec: &str,
    material: &Material,
) -> std::result::Result<Damping, ModelChoiceError> {
    if spec == "none" {
        return Ok(Damping::None);
    }
    let Some(t) = spec.strip_prefix("viscoelastic:") else {
        return Err(ModelChoiceError::DampingSyntax { spec: spec.into() });
    };
    let t_vis: f64 = t
        .parse()
        .map_err(|source| ModelChoiceError::DampingNumber {
            spec: spec.into(),
            value: t.into(),
            source,
        })?;
    if !(t_vis.is_finite() && t_vis >= 0.0) {
        return Err(ModelChoiceError::DampingRange { spec: spec.into() });
    }
    let p = PairProperties::same(material);
    Ok(Damping::Viscoelastic(ViscoelasticDamping {
        eta: Damping::eta_from_t_vis(t_vis, p.effective_modulus, material.poisson_ratio),
    }))
}

/// Closed-form reference of a monomer collision, printed next to its result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ClosedForm {
    /// Thornton–Ning yield parameters of the pair; `restitution` = (v_y in m/s, e(v)) of the
    /// textbook law (Thornton & Ning 1998; physics.md §6), for an undamped head-on collision.
    ThorntonNing {
        variant: TnVariant,
        /// Limiting contact pressure p_y (Pa).
        yield_stress: f64,
        /// Yield contact radius a_y (m).
        yield_radius: f64,
        /// Work of adhesion w (J/m²).
        work_of_adhesion: f64,
        restitution: Option<(f64, f64)>,
    },
    /// Undamped head-on JKR pair (physics.md §2): sticks below v_stick (m/s), above it
    /// `e = sqrt(1 − (v_stick/v)²)`.
    JkrSticking {
        detach: Detach,
        v_stick: f64,
        e: f64,
    },
}

/// The closed form that applies to collision `c` of model family `family`, if any: the
/// Thornton–Ning parameters for a Thornton–Ning normal slot, the JKR sticking law for an
/// undamped head-on collision of the bare JKR family.
pub fn closed_form(c: &MonomerCollision, family: Family) -> Option<ClosedForm> {
    let (material, model) = (&c.material, &c.model);
    let head_on_undamped = model.damping.is_none() && c.impact_parameter == 0.0;
    match model.normal {
        Normal::ThorntonNing(TnNormal { variant, .. }) => {
            let props = PairProperties::same(material);
            let tn = PairParams::new(props, material.poisson_ratio, model).thornton_ning;
            let restitution = (variant == TnVariant::Textbook && head_on_undamped).then(|| {
                let vy = tn.yield_velocity(props.reduced_mass);
                (vy, theory::tn_restitution(c.velocity, vy))
            });
            Some(ClosedForm::ThorntonNing {
                variant,
                yield_stress: tn.yield_stress,
                yield_radius: tn.yield_radius,
                work_of_adhesion: tn.work_of_adhesion,
                restitution,
            })
        }
        Normal::Jkr(JkrNormal { detach }) if head_on_undamped && family == Family::Jkr => {
            let th = theory::report(material);
            let v_stick = match detach {
                Detach::Displacement => th.displacement.v_stick,
                Detach::Force => th.force.v_stick,
            };
            let e = if c.velocity > v_stick {
                (1.0 - (v_stick / c.velocity).powi(2)).sqrt()
            } else {
                0.0
            };
            Some(ClosedForm::JkrSticking { detach, v_stick, e })
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::ConstantDamping;

    fn choice(f: impl FnOnce(&mut ModelChoice)) -> ModelChoice {
        let mut c = ModelChoice::family(Family::Jkr);
        f(&mut c);
        c
    }

    #[test]
    fn families_resolve_to_their_presets_with_their_break_rules() {
        let (m, jkr) = ModelChoice::family(Family::Jkr).resolve().unwrap();
        assert_eq!(m, Material::SILICA);
        assert_eq!(jkr, ContactModel::jkr(Detach::Displacement));
        let (_, wada) = ModelChoice::family(Family::Wada).resolve().unwrap();
        assert_eq!(
            wada,
            crate::preset::seizinger_silicate().model_for(&Material::SILICA)
        );
        let (_, lammps) = ModelChoice::family(Family::Lammps).resolve().unwrap();
        assert_eq!(
            lammps,
            crate::preset::lammps_silica().model_for(&Material::SILICA)
        );
        assert_eq!(
            lammps.normal,
            Normal::Jkr(JkrNormal {
                detach: Detach::Force
            })
        );
        // --detach replaces the family's rule, other slots stay
        let mut c = ModelChoice::family(Family::Lammps);
        c.detach = Some(Detach::Displacement);
        let (_, m) = c.resolve().unwrap();
        assert_eq!(
            m.normal,
            Normal::Jkr(JkrNormal {
                detach: Detach::Displacement
            })
        );
        assert_eq!(m.sliding, lammps.sliding);
    }

    #[test]
    fn normal_slot_and_its_flag_conflicts() {
        let (_, m) = choice(|c| c.normal = Some(NormalLaw::Hertz))
            .resolve()
            .unwrap();
        assert_eq!(m.normal, Normal::Hertz(HertzNormal::default()));
        let e = choice(|c| {
            c.normal = Some(NormalLaw::Hertz);
            c.detach = Some(Detach::Force);
        })
        .resolve()
        .unwrap_err();
        assert!(matches!(e, ModelChoiceError::DetachWithoutJkr), "{e}");
        let e = choice(|c| c.yield_ratio = Some(0.03))
            .resolve()
            .unwrap_err();
        assert!(
            matches!(e, ModelChoiceError::YieldWithoutThorntonNing),
            "{e}"
        );
        let tn = |ratio, stress| {
            choice(|c| {
                c.normal = Some(NormalLaw::ThorntonNing);
                c.yield_ratio = ratio;
                c.yield_stress = stress;
            })
            .resolve()
        };
        for e in [tn(None, None), tn(Some(0.03), Some(1e9))] {
            let e = e.unwrap_err();
            assert!(matches!(e, ModelChoiceError::YieldLimit), "{e}");
            assert!(e.to_string().contains("--yield-ratio"), "{e}");
        }
        let (_, m) = tn(Some(0.03), None).unwrap();
        assert_eq!(
            m.normal,
            Normal::ThorntonNing(TnNormal {
                variant: TnVariant::Textbook,
                yield_limit: YieldLimit::Ratio(0.03)
            })
        );
    }

    #[test]
    fn surface_energy_is_checked_for_range_and_for_the_model() {
        let e = choice(|c| c.surface_energy = Some(20.0))
            .resolve()
            .unwrap_err();
        assert!(matches!(e, ModelChoiceError::SurfaceEnergy { .. }), "{e}");
        assert!(
            e.to_string()
                .starts_with("--surface-energy 20: out of range (valid: "),
            "{e}"
        );
        // JKR needs adhesion, Hertz does not
        let e = choice(|c| c.surface_energy = Some(0.0))
            .resolve()
            .unwrap_err();
        assert!(
            matches!(e, ModelChoiceError::MaterialForModel { .. }),
            "{e}"
        );
        let (m, _) = choice(|c| {
            c.surface_energy = Some(0.0);
            c.normal = Some(NormalLaw::Hertz);
        })
        .resolve()
        .unwrap();
        assert_eq!(m.surface_energy, 0.0);
    }

    #[test]
    fn damping_spec_parses_to_the_viscosity_of_the_pair() {
        let m = Material::SILICA;
        assert_eq!(parse_damping("none", &m).unwrap(), Damping::None);
        let p = PairProperties::same(&m);
        assert_eq!(
            parse_damping("viscoelastic:1.25e-11", &m).unwrap(),
            Damping::Viscoelastic(ViscoelasticDamping {
                eta: Damping::eta_from_t_vis(1.25e-11, p.effective_modulus, m.poisson_ratio)
            })
        );
        let e = parse_damping("viscoelastic:abc", &m).unwrap_err();
        assert!(matches!(e, ModelChoiceError::DampingNumber { .. }), "{e}");
        assert!(std::error::Error::source(&e).is_some());
        for bad in ["viscoelastic:-1", "viscoelastic:inf"] {
            let e = parse_damping(bad, &m).unwrap_err();
            assert!(
                matches!(e, ModelChoiceError::DampingRange { .. }),
                "{bad}: {e}"
            );
        }
        let e = parse_damping("sticky", &m).unwrap_err();
        assert!(matches!(e, ModelChoiceError::DampingSyntax { .. }), "{e}");
        // the damping replaces the family's
        let (_, w) = ModelChoice {
            damping: Some("none".into()),
            ..ModelChoice::family(Family::Wada)
        }
        .resolve()
        .unwrap();
        assert!(w.damping.is_none());
    }

    #[test]
    fn jkr_closed_form_is_the_sticking_law_of_the_bare_family_only() {
        let (material, model) = ModelChoice::family(Family::Jkr).resolve().unwrap();
        let v_stick = theory::report(&material).displacement.v_stick;
        let mut c = MonomerCollision::new(model, 2.0 * v_stick);
        c.material = material;
        let Some(ClosedForm::JkrSticking { detach, e, .. }) = closed_form(&c, Family::Jkr) else {
            panic!("no JKR closed form");
        };
        assert_eq!(detach, Detach::Displacement);
        // e = sqrt(1 - 1/4) at v = 2 v_stick
        assert!((e - 0.75f64.sqrt()).abs() < 1e-15, "{e}");
        c.velocity = 0.5 * v_stick;
        assert!(matches!(
            closed_form(&c, Family::Jkr),
            Some(ClosedForm::JkrSticking { e: 0.0, .. })
        ));
        // off-axis, damped or with tangential slots: no closed form
        let mut off = c;
        off.impact_parameter = 1e-7;
        assert_eq!(closed_form(&off, Family::Jkr), None);
        let (_, wada) = ModelChoice {
            damping: Some("none".into()),
            ..ModelChoice::family(Family::Wada)
        }
        .resolve()
        .unwrap();
        assert_eq!(
            closed_form(&MonomerCollision::new(wada, 1.0), Family::Wada),
            None
        );
        let mut damped = c;
        damped.model.damping = parse_damping("viscoelastic:1e-12", &material).unwrap();
        assert_eq!(closed_form(&damped, Family::Jkr), None);
    }

    #[test]
    fn thornton_ning_closed_form_only_for_the_undamped_head_on_textbook_law() {
        let tn = |variant| {
            let (material, model) = ModelChoice {
                normal: Some(NormalLaw::ThorntonNing),
                tn_variant: Some(variant),
                yield_ratio: Some(0.03),
                ..ModelChoice::family(Family::Jkr)
            }
            .resolve()
            .unwrap();
            let mut c = MonomerCollision::new(model, 0.5);
            c.material = material;
            c
        };
        let c = tn(TnVariant::Textbook);
        let Some(ClosedForm::ThorntonNing {
            variant,
            yield_radius,
            restitution: Some((vy, e)),
            ..
        }) = closed_form(&c, Family::Jkr)
        else {
            panic!("no Thornton-Ning closed form");
        };
        assert_eq!(variant, TnVariant::Textbook);
        // a_y = ratio * r
        assert!(
            (yield_radius - 0.03 * c.material.radius).abs() < 1e-20,
            "{yield_radius}"
        );
        assert_eq!(e, theory::tn_restitution(0.5, vy));
        // elastic below the yield velocity
        assert!(0.5 < vy && e == 1.0, "v_y = {vy}, e = {e}");
        let Some(ClosedForm::ThorntonNing { restitution, .. }) =
            closed_form(&tn(TnVariant::Liggghts), Family::Jkr)
        else {
            panic!("no Thornton-Ning parameters");
        };
        assert_eq!(restitution, None);
    }

    /// Collide's default dt sits below the (damped) limit of the resolved model (moved here
    /// from `theory`, which no longer imports the experiments).
    #[test]
    fn default_dt_is_below_the_damped_limit() {
        use crate::material::PairProperties;
        let m = Material::SILICA;
        let eta = Damping::eta_from_t_vis(1e-7, PairProperties::same(&m).effective_modulus, 0.17);
        for damping in [
            Damping::None,
            Damping::Constant(ConstantDamping { coefficient: 1.0 }),
            Damping::Viscoelastic(ViscoelasticDamping { eta }),
        ] {
            let mut model = ContactModel::jkr(Detach::Displacement);
            model.damping = damping;
            let limit = ResolvedModel::single(m, model).dt_limit();
            assert!(default_dt(&m, &model, 0.1) < limit, "{damping:?}");
        }
    }
}
