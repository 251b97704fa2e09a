//! Analytic numbers of a material and model: JKR landmarks, sticking velocities, time scales
//! (physics.md §2, §4, §7). SI units.

use crate::contact::{ContactModel, Detach, Jkr, PairParams};
use crate::material::{Material, PairProperties};
use serde::Serialize;
use std::f64::consts::PI;

pub use crate::contact::thornton_ning::{
    restitution as tn_restitution, restitution_asymptote as tn_restitution_asymptote,
    yield_velocity as tn_yield_velocity,
};

pub use crate::contact::resolved::{
    damped_step_factor, DampingRatios, Periods, StepLimit, DAMPING_RADIUS_FACTOR, DT_LIMIT_FRACTION,
};

/// Default fraction of the fastest period used for `dt = "auto"`.
pub const DT_AUTO_FRACTION: f64 = 0.005;

/// Undamped head-on sticking velocity of two monomers, `sqrt(2W/m*)`, W the make/break loss.
pub fn sticking_velocity(jkr: &Jkr, reduced_mass: f64, detach: Detach) -> f64 {
    (2.0 * jkr.cycle_loss(detach) / reduced_mass).sqrt()
}

/// Numbers printed by `dustmd theory` for one detach rule.
#[derive(Debug, Clone, Serialize)]
pub struct DetachNumbers {
    /// Overlap at break (m, negative).
    pub break_overlap: f64,
    /// U at touch (J).
    pub potential_at_touch: f64,
    /// U at break (J).
    pub potential_at_break: f64,
    /// Energy of one make/break cycle W = U(break) − U(touch) (J).
    pub cycle_loss: f64,
    /// Energy to break an equilibrium contact (J).
    pub break_energy: f64,
    /// Undamped head-on sticking velocity (m/s).
    pub v_stick: f64,
}

/// Everything `dustmd theory` reports (SI units, snake_case keys).
#[derive(Debug, Clone, Serialize)]
pub struct TheoryReport {
    pub material: Material,
    pub reduced_radius: f64,
    pub effective_modulus: f64,
    pub effective_shear_modulus: f64,
    pub reduced_mass: f64,
    pub monomer_mass: f64,
    /// F_c = 3πγR (N).
    pub pull_off_force: f64,
    /// a0 (m).
    pub equilibrium_radius: f64,
    /// δ0 (m).
    pub equilibrium_overlap: f64,
    /// δ_c (m).
    pub critical_overlap: f64,
    /// δ_po (m).
    pub pull_off_distance: f64,
    /// a_c = 6^(-2/3) a0 (m).
    pub break_radius: f64,
    /// F_c δ_c (J), the energy unit.
    pub energy_unit: f64,
    /// E_break = (4/45 + (4/5)6^(1/3)) F_c δ_c (J).
    pub e_break: f64,
    pub displacement: DetachNumbers,
    pub force: DetachNumbers,
    /// k_n = (6/5)E* a0 (N/m).
    pub normal_stiffness: f64,
    /// t_c = sqrt(m δ_c/F_c) (s).
    pub t_c: f64,
    /// Normal period 2π sqrt(m*/k_n) (s).
    pub normal_period: f64,
    /// Sliding period 2π sqrt(m/(7 k_s)), k_s = 8G*a0 (s).
    pub sliding_period: f64,
    /// Wada spring constants with unit modifiers.
    pub rolling_stiffness: f64,
    pub sliding_stiffness: f64,
    pub twisting_stiffness: f64,
    pub sliding_critical: f64,
    pub twisting_critical: f64,
    /// E_roll = 6π²γRξ_crit (J), rolling a monomer by πR/2 (m_r = 1).
    pub e_roll: f64,
    /// Largest accepted dt for the JKR normal model alone (s).
    pub dt_limit_normal_only: f64,
    /// Thornton–Ning numbers at the physics.md §6 check value (yield ratio 0.03).
    pub thornton_ning: TnNumbers,
}

/// Thornton–Ning numbers of a material at one yield ratio a_y/r (physics.md §6), SI units.
#[derive(Debug, Clone, Serialize)]
pub struct TnNumbers {
    /// a_y/r.
    pub yield_ratio: f64,
    /// Textbook (w = 0): p_y = 2E*a_y/(πR) (Pa).
    pub yield_stress: f64,
    /// a_y (m).
    pub yield_radius: f64,
    /// δ_y = a_y²/R (m).
    pub yield_overlap: f64,
    /// F_y = (4/3)E*a_y³/R (N).
    pub yield_force: f64,
    /// v_y = sqrt(π⁵R³p_y⁵/(30E*⁴m*)) (m/s).
    pub yield_velocity: f64,
    /// LIGGGHTS variant with w = 2γ: p_y = 2E*a_y/(πR) − sqrt(2wE*/(πa_y)) (Pa).
    pub liggghts_yield_stress: f64,
    /// Prefactor C of e ≈ C (v/v_y)^(−1/4) (≈ 1.185).
    pub asymptote_prefactor: f64,
    /// Closed-form e at v/v_y = 1.5, 2, 5, 10, 30, 100: pairs [v/v_y, e].
    pub restitution: Vec<[f64; 2]>,
}

/// Thornton–Ning numbers for two identical monomers of a material at yield ratio a_y/r.
pub fn tn_numbers(material: &Material, yield_ratio: f64) -> TnNumbers {
    use crate::contact::{ThorntonNing, TnVariant, YieldLimit};
    let props = PairProperties::same(material);
    let t = ThorntonNing::new(TnVariant::Textbook, YieldLimit::Ratio(yield_ratio), &props);
    let l = ThorntonNing::new(TnVariant::Liggghts, YieldLimit::Ratio(yield_ratio), &props);
    let vy = t.yield_velocity(props.reduced_mass);
    TnNumbers {
        yield_ratio,
        yield_stress: t.yield_stress,
        yield_radius: t.yield_radius,
        yield_overlap: t.yield_overlap,
        yield_force: t.yield_force,
        yield_velocity: vy,
        liggghts_yield_stress: l.yield_stress,
        asymptote_prefactor: crate::contact::thornton_ning::restitution_asymptote_prefactor(),
        restitution: [1.5, 2.0, 5.0, 10.0, 30.0, 100.0]
            .iter()
            .map(|&s| [s, tn_restitution(s * vy, vy)])
            .collect(),
    }
}

/// Build the report for two identical monomers of a material.
pub fn report(material: &Material) -> TheoryReport {
    let props = PairProperties::same(material);
    let model = ContactModel::jkr(Detach::Displacement);
    let p = PairParams::new(props, material.poisson_ratio, &model);
    let j = p.jkr;
    let m = material.mass_of(material.radius);
    let per = |d: Detach| DetachNumbers {
        break_overlap: j.break_overlap(d),
        potential_at_touch: j.potential_at_touch(),
        potential_at_break: j.potential_at_break(d),
        cycle_loss: j.cycle_loss(d),
        break_energy: j.break_energy(d),
        v_stick: sticking_velocity(&j, props.reduced_mass, d),
    };
    let k_n = j.equilibrium_stiffness();
    let k_s = 8.0 * props.effective_shear_modulus * j.equilibrium_radius;
    let normal_period = 2.0 * PI * (props.reduced_mass / k_n).sqrt();
    TheoryReport {
        material: *material,
        reduced_radius: props.reduced_radius,
        effective_modulus: props.effective_modulus,
        effective_shear_modulus: props.effective_shear_modulus,
        reduced_mass: props.reduced_mass,
        monomer_mass: m,
        pull_off_force: j.pull_off_force,
        equilibrium_radius: j.equilibrium_radius,
        equilibrium_overlap: j.equilibrium_overlap,
        critical_overlap: j.critical_overlap,
        pull_off_distance: j.pull_off_distance,
        break_radius: crate::contact::jkr::U_BREAK.powi(2) * j.equilibrium_radius,
        energy_unit: j.pull_off_force * j.critical_overlap,
        e_break: j.break_energy(Detach::Displacement),
        displacement: per(Detach::Displacement),
        force: per(Detach::Force),
        normal_stiffness: k_n,
        t_c: (m * j.critical_overlap / j.pull_off_force).sqrt(),
        normal_period,
        sliding_period: 2.0 * PI * (m / (7.0 * k_s)).sqrt(),
        rolling_stiffness: p.wada.rolling_stiffness,
        sliding_stiffness: p.wada.sliding_stiffness,
        twisting_stiffness: p.wada.twisting_stiffness,
        sliding_critical: p.wada.sliding_critical,
        twisting_critical: p.wada.twisting_critical,
        e_roll: 6.0
            * PI
            * PI
            * props.surface_energy
            * props.reduced_radius
            * props.critical_rolling,
        dt_limit_normal_only: DT_LIMIT_FRACTION * normal_period,
        thornton_ning: tn_numbers(material, 0.03),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn silica_sticking_velocities_of_physics_md() {
        let r = report(&Material::SILICA);
        assert!(
            (r.displacement.v_stick - 0.11006).abs() < 5e-5,
            "{}",
            r.displacement.v_stick
        );
        assert!(
            (r.force.v_stick - 0.077344).abs() < 5e-6,
            "{}",
            r.force.v_stick
        );
        assert!((r.critical_overlap - 1.37e-10).abs() < 0.01e-10);
    }

    /// Issue 13 item 1: the damped limit is the undamped one for ζ = 0 (same bits) and below
    /// the relaxation time 2m*/c of every damping kind. (Collide's default dt below it:
    /// `experiment::collide` tests.)
    #[test]
    fn damping_shortens_the_stable_step() {
        use crate::contact::{ConstantDamping, Damping, ResolvedModel, ViscoelasticDamping};
        assert_eq!(damped_step_factor(0.0), 1.0);
        assert!((damped_step_factor(1e6) * 2e6 - 1.0).abs() < 1e-9);
        let m = Material::SILICA;
        let limit = |model: ContactModel| ResolvedModel::single(m, model).dt_limit();
        let bare = ContactModel::jkr(Detach::Displacement);
        let undamped = limit(bare);
        assert_eq!(
            undamped.to_bits(),
            (DT_LIMIT_FRACTION * report(&m).normal_period).to_bits()
        );
        let m_red = PairProperties::same(&m).reduced_mass;
        let eta = Damping::eta_from_t_vis(1e-7, PairProperties::same(&m).effective_modulus, 0.17);
        for damping in [
            Damping::Constant(ConstantDamping { coefficient: 1.0 }),
            Damping::Viscoelastic(ViscoelasticDamping { eta }),
        ] {
            let mut model = bare;
            model.damping = damping;
            let c = ResolvedModel::single(m, model)
                .damping
                .coefficient(0, report(&m).equilibrium_radius);
            let l = limit(model);
            assert!(l < 2.0 * m_red / c && l < undamped, "{damping:?}: {l:e}");
        }
    }

    #[test]
    fn twisting_stiffness_options() {
        let props = PairProperties::same(&Material::SILICA);
        for (shear, want) in [
            (crate::contact::TwistShear::Reduced, 6.2e-14),
            (crate::contact::TwistShear::Half, 1.13e-13),
            (crate::contact::TwistShear::Full, 2.25e-13),
        ] {
            let mut model = ContactModel::jkr(Detach::Displacement);
            model.twisting = Some(crate::contact::Twisting::Wada(
                crate::contact::WadaTwisting {
                    modifier: 1.0,
                    shear,
                },
            ));
            let p = PairParams::new(props, 0.17, &model);
            let k = p.wada.twisting_stiffness;
            assert!((k / want - 1.0).abs() < 0.01, "{shear:?}: {k}");
        }
    }
}
