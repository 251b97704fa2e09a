//! Wada sliding (Wada et al. 2007; physics.md §4): the contact-pointer spring
//! `ζ = P(r_i n_i − r_j n_j)`, `k_s = m_s 8G* a0`, `ζ_crit = (2−ν)a0/(16π)` (ν of the pair taken as
//! the mean), with the stiffness modifier m_s of Seizinger et al. (2012). Evaluated by the Wada
//! pass ([`super::super::wada`]) with the rolling spring on the same pointers. SI units.

use super::super::spec::{check, positive, SpecReader};
use super::super::tangential::{PointerSpring, TangentialFamily, TangentialLaw};
use super::SlidingModel;
use crate::contact::{Jkr, PairParams};
use crate::material::{Material, PairProperties};
use serde::Serialize;

/// `[model.sliding]` of `kind = "wada"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WadaSliding {
    /// Stiffness modifier m_s (Seizinger et al. 2012).
    pub modifier: f64,
}

impl WadaSliding {
    /// The pointer spring `k_s = m_s 8G* a0`, `ζ_crit = (2−ν)a0/(16π)` for pair `props` with
    /// JKR constants `jkr` and mean Poisson ratio `poisson_mean`.
    pub fn spring(&self, props: &PairProperties, jkr: &Jkr, poisson_mean: f64) -> PointerSpring {
        let a0 = jkr.equilibrium_radius;
        PointerSpring {
            stiffness: self.modifier * 8.0 * props.effective_shear_modulus * a0,
            critical: (2.0 - poisson_mean) * a0 / (16.0 * std::f64::consts::PI),
        }
    }
}

impl TangentialLaw for WadaSliding {
    const KIND: &'static str = "wada";
    const FAMILY: TangentialFamily = TangentialFamily::Wada;
    const HISTORY: bool = false;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "modifier"])?;
        Ok(WadaSliding {
            modifier: r.f64_in("modifier", positive, "> 0")?.unwrap_or(1.0),
        })
    }
    fn validate(&self) -> Result<(), String> {
        check("modifier", self.modifier, positive, "> 0")
    }
    fn pointer_spring(
        &self,
        props: &PairProperties,
        jkr: &Jkr,
        poisson_mean: f64,
    ) -> Option<PointerSpring> {
        Some(self.spring(props, jkr, poisson_mean))
    }
    fn reference_stiffness(&self, shared: &PairParams, _a_ref: f64) -> Option<f64> {
        Some(shared.wada.sliding_stiffness)
    }
}

impl SlidingModel for WadaSliding {}
