//! Viscoelastic normal damping `F_d = η a δ̇` (physics.md §3): the Krijt et al. (2013) form used
//! by the Seizinger code, `η = 2 T_vis E*/ν²`; LAMMPS `damping viscoelastic` writes the same law
//! as `η_n0 a m*` with `η_n0 = η/m*`. SI units.

use super::super::spec::{check, non_negative, SpecReader};
use super::DampingModel;
use crate::material::{Material, PairProperties};
use serde::Serialize;

/// Viscosity from the viscoelastic time T_vis (s): `η = 2 T_vis E*/ν²` (Krijt et al. 2013 form).
pub fn eta_from_t_vis(t_vis: f64, effective_modulus: f64, poisson_ratio: f64) -> f64 {
    2.0 * t_vis * effective_modulus / (poisson_ratio * poisson_ratio)
}

/// `[model.damping]` of `kind = "viscoelastic"`: `F_d = η a δ̇`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ViscoelasticDamping {
    /// Viscosity η (kg m⁻¹ s⁻¹).
    pub eta: f64,
}

impl DampingModel for ViscoelasticDamping {
    type Pair = ();
    const KIND: &'static str = "viscoelastic";

    /// `eta` (kg/(m s)) or `t_vis` (s, with the material's E* and ν), exactly one.
    fn parse<R: SpecReader>(r: &R, material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "eta", "t_vis"])?;
        let eta = r.f64_in("eta", non_negative, ">= 0 kg/(m s)")?;
        let t_vis = r.f64_in("t_vis", non_negative, ">= 0 s")?;
        let eta = match (eta, t_vis) {
            (Some(e), None) => e,
            (None, Some(tv)) => {
                let e_star = PairProperties::same(material).effective_modulus;
                eta_from_t_vis(tv, e_star, material.poisson_ratio)
            }
            _ => {
                return Err(r.error(
                    "",
                    "give exactly one of `eta` and `t_vis`".into(),
                    "eta (kg/(m s)) or t_vis (s; eta = 2 t_vis E*/nu^2)",
                ))
            }
        };
        Ok(ViscoelasticDamping { eta })
    }
    fn validate(&self) -> Result<(), String> {
        check("eta", self.eta, non_negative, ">= 0 kg/(m s)")
    }
    fn pair(&self, _props: &PairProperties) {}
    #[inline(always)]
    fn coefficient(&self, _pair: &(), contact_radius: f64) -> f64 {
        self.eta * contact_radius
    }
    /// η·a + 0 = η·a (a ≥ 0).
    #[inline(always)]
    fn lane_coefficient(&self, _pair: &()) -> Option<(f64, f64)> {
        Some((self.eta, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seizinger_t_vis_gives_physics_md_eta() {
        let e_star = 54e9 / (2.0 * (1.0 - 0.17f64 * 0.17));
        let eta = eta_from_t_vis(1.25e-11, e_star, 0.17);
        assert!((eta - 24.05).abs() < 0.01, "eta = {eta}");
    }

    #[test]
    fn negative_or_infinite_eta_is_refused() {
        assert!(ViscoelasticDamping { eta: 24.0 }.validate().is_ok());
        for eta in [-1.0, f64::INFINITY, f64::NAN] {
            let e = ViscoelasticDamping { eta }.validate().unwrap_err();
            assert!(e.contains(">= 0 kg/(m s)"), "{e}");
        }
    }
}
