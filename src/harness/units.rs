//! The one table of unit and parameter conversions between a dustmd scene and the decks of
//! LAMMPS 29 Sep 2021 (`units si`, `pair_style granular`) and LIGGGHTS-PUBLIC 3.8.0
//! (`units si`, `pair_style gran`). Every deck writer goes through these functions; the tests
//! below pin each row.
//!
//! Both codes run in `units si`, so lengths (m), masses (kg), times (s), forces (N), moduli
//! (Pa) and energies (J) pass unchanged; what changes is the *meaning* of a coefficient.
//!
//! | quantity | dustmd (scene) | deck | rule | source |
//! |---|---|---|---|---|
//! | Young's modulus | `material.youngs_modulus` E (Pa) | `jkr E`, `hertz/material E`; LIGGGHTS `youngsModulus` | E unchanged; the code mixes `E* = 1/((1−ν²)/E + (1−ν²)/E)` itself | pair_granular.cpp `mix_stiffnessE`; global_properties.cpp `createYeff` |
//! | Poisson ratio | `poisson_ratio` ν | `jkr … ν`; `poissonsRatio` | unchanged | same |
//! | surface energy | γ, ONE surface (J/m²) | LAMMPS `jkr … γ` | γ unchanged (`F_c = 3πγR`) | pair_granular.cpp: `F_pulloff = 3π coh R` |
//! | surface energy | γ | LIGGGHTS `surfaceEnergy` | w = 2γ (`F_c = (3/2)π w R`) | normal_model_thornton_ning.h: `fc = gamma_s·reff·π·3/2` |
//! | damping `none` | — | `damping velocity`, coefficient 0 | F_d = 0 | pair_granular.cpp `damp_normal` |
//! | damping `constant` c (kg/s) | F_d = c δ̇ | `damping velocity`, η_n0 = c | F_d = −η_n0 v_n | same (`VELOCITY`: damp_normal = 1) |
//! | damping `viscoelastic` η (kg/(m s)) | F_d = η a δ̇ | `damping viscoelastic`, η_n0 = η/m* (1/(m s)) | F_d = −η_n0 a m* v_n | same (`VISCOELASTIC`: damp_normal = a·meff); physics.md §3 |
//! | mindlin k_t | `stiffness` (Pa) or none | `tangential mindlin k_t|NULL x_γt μ_s` | NULL = 8G*, `G* = 1/(2(2−ν)(1+ν)/E + …)` | pair_granular.cpp `mix_stiffnessG` |
//! | rolling sds | k (N/m), γ (N s/m), μ (1) | `rolling sds k γ μ` | unchanged; from Wada: k = m_r 4F_c/R, μ ≈ 2 m_r ξ_crit/R | physics.md §5 item 4 |
//! | twisting sds | k (N m/rad), γ (N m s/rad), μ (m) | `twisting sds k γ μ` | unchanged | physics.md §5 item 5 |
//! | Thornton–Ning yield | yield ratio (1) | `coefficientYieldRatio` | a_y = ratio·r_i; p_y = 2E*a_y/(πR) − sqrt(2wE*/(πa_y)) | normal_model_thornton_ning.h; physics.md §6 |
//! | time step | `run.dt` (s) | `timestep` | unchanged | — |

use super::error::{HarnessError, Result};
use crate::contact::{ConstantDamping, Damping, ViscoelasticDamping};
use std::f64::consts::PI;

/// The LAMMPS/LIGGGHTS unit style of every deck: SI, so no numeric factor anywhere.
pub const UNIT_STYLE: &str = "si";

/// LAMMPS `pair granular` damping forms (pair_granular.cpp, `damping` keyword).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LammpsDampingForm {
    /// `damping velocity`: F_d = −η_n0 v_n (η_n0 in kg/s).
    Velocity,
    /// `damping viscoelastic`: F_d = −η_n0 a m* v_n (η_n0 in 1/(m s)).
    Viscoelastic,
}

impl LammpsDampingForm {
    /// Keyword after `damping` in `pair_coeff`.
    pub fn keyword(self) -> &'static str {
        match self {
            LammpsDampingForm::Velocity => "velocity",
            LammpsDampingForm::Viscoelastic => "viscoelastic",
        }
    }
}

/// LAMMPS damping form and coefficient η_n0 that reproduce the engine's damping law exactly,
/// for a pair of reduced mass `reduced_mass` (kg). LAMMPS multiplies its coefficient by a
/// per-form prefactor (1, m*, a m* or sqrt(m* k)); the form is chosen so that the engine law is
/// the LAMMPS law with a constant coefficient. `None` for a damping law without a LAMMPS form
/// (the deck writer refuses it, naming `model.damping`).
pub fn lammps_damping(damping: &Damping, reduced_mass: f64) -> Option<(LammpsDampingForm, f64)> {
    match *damping {
        Damping::None => Some((LammpsDampingForm::Velocity, 0.0)),
        Damping::Constant(ConstantDamping { coefficient }) => {
            Some((LammpsDampingForm::Velocity, coefficient))
        }
        Damping::Viscoelastic(ViscoelasticDamping { eta }) => Some((
            LammpsDampingForm::Viscoelastic,
            viscoelastic_eta_n0(eta, reduced_mass),
        )),
        // a registered damping law without a mapping here
        #[allow(unreachable_patterns)]
        _ => None,
    }
}

/// η_n0 = η/m* (1/(m s)) of LAMMPS `damping viscoelastic` from the viscosity η (kg/(m s)).
pub fn viscoelastic_eta_n0(eta: f64, reduced_mass: f64) -> f64 {
    eta / reduced_mass
}

/// η (kg/(m s)) back from the LAMMPS viscoelastic coefficient η_n0 (1/(m s)).
pub fn eta_from_viscoelastic_eta_n0(eta_n0: f64, reduced_mass: f64) -> f64 {
    eta_n0 * reduced_mass
}

/// Effective modulus E* (Pa) as LAMMPS mixes it (`mix_stiffnessE`) and LIGGGHTS (`createYeff`).
pub fn effective_modulus(e_i: f64, nu_i: f64, e_j: f64, nu_j: f64) -> f64 {
    1.0 / ((1.0 - nu_i * nu_i) / e_i + (1.0 - nu_j * nu_j) / e_j)
}

/// Effective shear modulus G* (Pa) as LAMMPS (`mix_stiffnessG`) and LIGGGHTS (`createGeff`)
/// compute it from E and ν: `1/(2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j)`.
pub fn effective_shear_modulus(e_i: f64, nu_i: f64, e_j: f64, nu_j: f64) -> f64 {
    1.0 / (2.0 * (2.0 - nu_i) * (1.0 + nu_i) / e_i + 2.0 * (2.0 - nu_j) * (1.0 + nu_j) / e_j)
}

/// The stiffness (Pa) that `tangential mindlin NULL` stands for: 8G* (pair_granular.cpp).
pub fn mindlin_null_stiffness(youngs_modulus: f64, poisson_ratio: f64) -> f64 {
    8.0 * effective_shear_modulus(youngs_modulus, poisson_ratio, youngs_modulus, poisson_ratio)
}

/// LAMMPS `jkr` cohesion argument from γ (one surface, J/m²): γ itself.
pub fn lammps_jkr_cohesion(gamma: f64) -> f64 {
    gamma
}

/// LIGGGHTS `surfaceEnergy` from γ (one surface): the work of adhesion w = 2γ (J/m²).
pub fn liggghts_surface_energy(gamma: f64) -> f64 {
    2.0 * gamma
}

/// γ (one surface) from LIGGGHTS `surfaceEnergy` w.
pub fn gamma_from_liggghts_surface_energy(w: f64) -> f64 {
    0.5 * w
}

/// `rolling sds` coefficients (k in N/m, μ dimensionless) equivalent near equilibrium to the
/// Wada rolling spring with modifier m_r: `k = m_r·4F_c/R`, `μ ≈ 2·m_r·ξ_crit/R`
/// (physics.md §5 item 4; the limits scale differently away from equilibrium).
pub fn sds_rolling_from_wada(
    modifier: f64,
    pull_off_force: f64,
    reduced_radius: f64,
    critical_rolling: f64,
) -> (f64, f64) {
    (
        modifier * 4.0 * pull_off_force / reduced_radius,
        2.0 * modifier * critical_rolling / reduced_radius,
    )
}

/// Thornton–Ning limiting pressure p_y (Pa) of LIGGGHTS 3.8 from `coefficientYieldRatio`:
/// `a_y = ratio·r_i` (particle radius, not R), `p_y = 2E*a_y/(πR) − sqrt(2wE*/(πa_y))` with
/// w = 2γ (normal_model_thornton_ning.h, `yield_stress`).
pub fn thornton_ning_yield_pressure(
    yield_ratio: f64,
    particle_radius: f64,
    reduced_radius: f64,
    effective_modulus: f64,
    gamma: f64,
) -> f64 {
    let a_y = yield_ratio * particle_radius;
    let w = liggghts_surface_energy(gamma);
    2.0 * effective_modulus * a_y / (PI * reduced_radius)
        - (2.0 * w * effective_modulus / (PI * a_y)).sqrt()
}

/// The `coefficientYieldRatio` giving a limiting pressure p_y (Pa): inverse of
/// [`thornton_ning_yield_pressure`]. With `s = sqrt(a_y)` the relation is the cubic
/// `A s³ − p_y s − B = 0` (A = 2E*/(πR), B = sqrt(2wE*/π)), which has exactly one positive
/// root; LIGGGHTS accepts ratios in [0, 1] only.
pub fn thornton_ning_yield_ratio(
    yield_pressure: f64,
    particle_radius: f64,
    reduced_radius: f64,
    effective_modulus: f64,
    gamma: f64,
) -> Result<f64> {
    if !(yield_pressure.is_finite() && yield_pressure > 0.0) {
        return Err(HarnessError::option(
            "yield_pressure",
            format!("{yield_pressure:e} Pa"),
            "a limiting pressure p_y > 0 Pa",
        ));
    }
    let w = liggghts_surface_energy(gamma);
    let a = 2.0 * effective_modulus / (PI * reduced_radius);
    let b = (2.0 * w * effective_modulus / PI).sqrt();
    // f(s) = A s³ − p s − B is negative at s = 0 and convex for s > 0: Newton from an upper
    // bound of the root decreases monotonically onto it.
    let f = |s: f64| (a * s * s - yield_pressure) * s - b;
    let mut s = (yield_pressure / a).sqrt() + (b / a).cbrt();
    for _ in 0..200 {
        let fs = f(s);
        let step = fs / (3.0 * a * s * s - yield_pressure);
        s -= step;
        if step.abs() <= 1e-16 * s {
            break;
        }
    }
    let ratio = s * s / particle_radius;
    if !(0.0..=1.0).contains(&ratio) {
        return Err(HarnessError::option(
            "yield_pressure",
            format!("{yield_pressure:e} Pa needs coefficientYieldRatio = {ratio:e}"),
            "a p_y whose yield radius a_y = ratio·r_i has 0 <= ratio <= 1 (LIGGGHTS 3.8)",
        ));
    }
    Ok(ratio)
}

/// Textbook Thornton–Ning yield velocity (m/s): `v_y = sqrt(π⁵R³p_y⁵/(30E*⁴m*))`
/// (Thornton & Ning 1998; physics.md §6).
pub fn thornton_ning_yield_velocity(
    yield_pressure: f64,
    reduced_radius: f64,
    effective_modulus: f64,
    reduced_mass: f64,
) -> f64 {
    let r = reduced_radius;
    (PI.powi(5) * r * r * r * yield_pressure.powi(5)
        / (30.0 * effective_modulus.powi(4) * reduced_mass))
        .sqrt()
}

/// LIGGGHTS requires `0 <= coefficientYieldRatio <= 1` (global_properties.cpp
/// `createYieldRatio`; its error message wrongly names the Poisson ratio).
pub fn check_yield_ratio(ratio: f64) -> Result<()> {
    if ratio.is_finite() && (0.0..=1.0).contains(&ratio) {
        Ok(())
    } else {
        Err(HarnessError::option(
            "yield_ratio",
            format!("{ratio:e}"),
            "0 <= coefficientYieldRatio <= 1 (a_y = ratio·r_i)",
        ))
    }
}

/// LIGGGHTS requires `0.05 < coefficientRestitution <= 1` (global_properties.cpp `createCoeffRest`).
pub fn check_restitution(e: f64) -> Result<()> {
    if e.is_finite() && e > 0.05 && e <= 1.0 {
        Ok(())
    } else {
        Err(HarnessError::option(
            "restitution",
            format!("{e:e}"),
            "0.05 < coefficientRestitution <= 1",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Material, PairProperties};

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn viscoelastic_coefficient_of_physics_md() {
        // physics.md §3: eta = 24.05 kg/(m s) -> eta_n0 = 2.006e16 1/(m s) for two silica monomers
        let p = PairProperties::same(&Material::SILICA);
        let (form, c) = lammps_damping(
            &Damping::Viscoelastic(ViscoelasticDamping { eta: 24.05 }),
            p.reduced_mass,
        )
        .unwrap();
        assert_eq!(form, LammpsDampingForm::Viscoelastic);
        assert!((c / 2.006e16 - 1.0).abs() < 5e-4, "eta_n0 = {c:e}");
        let back = eta_from_viscoelastic_eta_n0(c, p.reduced_mass);
        assert!(rel(back, 24.05) < 1e-15);
        // and the damping force is the same law: eta_n0 a m* v = eta a v
        let a = 3e-8;
        let v = 0.1;
        assert!(rel(c * a * p.reduced_mass * v, 24.05 * a * v) < 1e-15);
    }

    #[test]
    fn constant_and_none_use_the_velocity_form() {
        assert_eq!(
            lammps_damping(
                &Damping::Constant(ConstantDamping { coefficient: 3e-9 }),
                1e-15
            ),
            Some((LammpsDampingForm::Velocity, 3e-9))
        );
        assert_eq!(
            lammps_damping(&Damping::None, 1e-15),
            Some((LammpsDampingForm::Velocity, 0.0))
        );
        assert_eq!(LammpsDampingForm::Viscoelastic.keyword(), "viscoelastic");
        assert_eq!(LammpsDampingForm::Velocity.keyword(), "velocity");
    }

    #[test]
    fn surface_energy_maps_to_work_of_adhesion_for_liggghts_only() {
        assert_eq!(liggghts_surface_energy(0.020), 0.040);
        assert_eq!(gamma_from_liggghts_surface_energy(0.040), 0.020);
        assert_eq!(lammps_jkr_cohesion(0.020), 0.020);
        // both codes then give the same pull-off force 3 pi gamma R
        let r = 0.3e-6;
        let lammps_fc = 3.0 * PI * lammps_jkr_cohesion(0.020) * r;
        let liggghts_fc = 0.020 * 2.0 * r * PI * 1.5;
        assert!(rel(lammps_fc, liggghts_fc) < 1e-15);
    }

    #[test]
    fn moduli_mix_like_the_engine() {
        let m = Material::SILICA;
        let p = PairProperties::same(&m);
        let e = effective_modulus(
            m.youngs_modulus,
            m.poisson_ratio,
            m.youngs_modulus,
            m.poisson_ratio,
        );
        assert!(rel(e, p.effective_modulus) < 1e-15);
        let g = effective_shear_modulus(
            m.youngs_modulus,
            m.poisson_ratio,
            m.youngs_modulus,
            m.poisson_ratio,
        );
        assert!(rel(g, p.effective_shear_modulus) < 1e-15);
        // NULL = 8 G* = 8 E / (4 (2 - nu)(1 + nu)) = 5.044e10 Pa for silica
        let k = mindlin_null_stiffness(m.youngs_modulus, m.poisson_ratio);
        assert!(rel(k, 8.0 * p.effective_shear_modulus) < 1e-15);
        assert!(rel(k, 2.0 * 54e9 / (1.83 * 1.17)) < 1e-14, "{k:e}");
    }

    #[test]
    fn sds_rolling_matches_design_md_numbers() {
        // design.md: k = 4F_c/R = 0.754 N/m, mu = 2 xi/R = 5.33e-3 for xi_crit = 0.8 nm, m_r = 1
        let fc = 3.0 * PI * 0.020 * 0.3e-6;
        let (k, mu) = sds_rolling_from_wada(1.0, fc, 0.3e-6, 0.8e-9);
        assert!((k - 0.754).abs() < 1e-3, "{k}");
        assert!((mu - 5.33e-3).abs() < 1e-5, "{mu}");
        let (k8, mu8) = sds_rolling_from_wada(8.0, fc, 0.3e-6, 0.8e-9);
        assert!(rel(k8, 8.0 * k) < 1e-15 && rel(mu8, 8.0 * mu) < 1e-15);
    }

    #[test]
    fn thornton_ning_check_values_of_physics_md() {
        // ratio 0.03, w = 0 -> p_y ~ 1.06 GPa, v_y ~ 0.72 m/s
        let m = Material::SILICA;
        let p = PairProperties::same(&m);
        let py = thornton_ning_yield_pressure(
            0.03,
            m.radius,
            p.reduced_radius,
            p.effective_modulus,
            0.0,
        );
        assert!((py / 1.06e9 - 1.0).abs() < 5e-3, "p_y = {py:e}");
        let vy =
            thornton_ning_yield_velocity(py, p.reduced_radius, p.effective_modulus, p.reduced_mass);
        assert!((vy - 0.72).abs() < 0.01, "v_y = {vy}");
        // adhesion lowers p_y
        let py_w = thornton_ning_yield_pressure(
            0.03,
            m.radius,
            p.reduced_radius,
            p.effective_modulus,
            0.020,
        );
        assert!(py_w < py);
    }

    #[test]
    fn thornton_ning_ratio_inverts_the_pressure() {
        let m = Material::SILICA;
        let p = PairProperties::same(&m);
        for &gamma in &[0.0, 0.020, 0.1] {
            for &ratio in &[0.01, 0.03, 0.05, 0.3, 0.9] {
                let py = thornton_ning_yield_pressure(
                    ratio,
                    m.radius,
                    p.reduced_radius,
                    p.effective_modulus,
                    gamma,
                );
                if py <= 0.0 {
                    continue;
                }
                let back = thornton_ning_yield_ratio(
                    py,
                    m.radius,
                    p.reduced_radius,
                    p.effective_modulus,
                    gamma,
                )
                .unwrap();
                assert!(
                    rel(back, ratio) < 1e-12,
                    "gamma {gamma} ratio {ratio}: {back}"
                );
            }
        }
        assert!(thornton_ning_yield_ratio(-1.0, m.radius, 0.3e-6, 2.7e10, 0.02).is_err());
        // a pressure needing a_y > r_i is refused with the LIGGGHTS range in the message
        let e = thornton_ning_yield_ratio(1e12, m.radius, 0.3e-6, 2.7e10, 0.0).unwrap_err();
        assert!(e.to_string().contains("0 <= ratio <= 1"), "{e}");
    }

    #[test]
    fn liggghts_ranges() {
        assert!(check_yield_ratio(0.0).is_ok() && check_yield_ratio(1.0).is_ok());
        assert!(check_yield_ratio(1.5).is_err() && check_yield_ratio(f64::NAN).is_err());
        assert!(check_restitution(1.0).is_ok() && check_restitution(0.9).is_ok());
        assert!(check_restitution(0.05).is_err() && check_restitution(1.01).is_err());
    }
}
