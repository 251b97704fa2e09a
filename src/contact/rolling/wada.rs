//! Wada rolling (Wada et al. 2007; physics.md §4): the contact-pointer spring `ξ = R(n_i + n_j)`,
//! `k_r = m_r 4F_c/R`, ξ_crit from the material, with the stiffness modifier m_r of Seizinger et
//! al. (2012). Evaluated by the Wada pass ([`super::super::wada`]) with the sliding spring on the
//! same pointers (rolling readjusted first). SI units.

use super::super::spec::{check, positive, SpecReader};
use super::super::tangential::{PointerSpring, TangentialFamily, TangentialLaw};
use super::RollingModel;
use crate::contact::{Jkr, PairParams};
use crate::material::{Material, PairProperties};
use serde::Serialize;

/// `[model.rolling]` of `kind = "wada"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WadaRolling {
    /// Stiffness modifier m_r.
    pub modifier: f64,
}

impl WadaRolling {
    /// The pointer spring `k_r = m_r 4F_c/R`, ξ_crit of the material, for pair `props` with
    /// JKR constants `jkr`.
    pub fn spring(&self, props: &PairProperties, jkr: &Jkr) -> PointerSpring {
        PointerSpring {
            stiffness: self.modifier * 4.0 * jkr.pull_off_force / props.reduced_radius,
            critical: props.critical_rolling,
        }
    }
}

impl TangentialLaw for WadaRolling {
    const KIND: &'static str = "wada";
    const FAMILY: TangentialFamily = TangentialFamily::Wada;
    const HISTORY: bool = false;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "modifier"])?;
        Ok(WadaRolling {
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
        _poisson_mean: f64,
    ) -> Option<PointerSpring> {
        Some(self.spring(props, jkr))
    }
    fn reference_stiffness(&self, shared: &PairParams, _a_ref: f64) -> Option<f64> {
        Some(shared.wada.rolling_stiffness)
    }
}

impl RollingModel for WadaRolling {}
