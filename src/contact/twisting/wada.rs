//! Wada twisting (Wada et al. 2007; physics.md §4): `φ = ∫(ω_i − ω_j)·n_c dt`, `U = ½k_t φ²`,
//! `M_i = −k_t φ n_c = −M_j`, φ clamped to ±φ_crit with the excess energy booked as dissipated.
//! `k_t = m_t (16/3) G_t a0³` and `φ_crit = 1/(16π)` are the Wada-family constants of the pair
//! ([`super::super::WadaConstants`], modifier m_t and shear choice applied). SI units.

use super::super::spec::{check, positive, SpecReader};
use super::{TwistFamily, TwistInput, TwistingModel};
use crate::contact::{ContactEnergy, ContactForces, ContactKinematics, ContactModel, PairParams};
use crate::material::{Material, PairProperties};
use serde::Serialize;

/// Which shear modulus enters the Wada twisting stiffness `k_t = m_t (16/3) G_t a0³`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TwistShear {
    /// G* (the original Seizinger code; default).
    Reduced,
    /// G/2.
    Half,
    /// G.
    Full,
}

/// `[model.twisting]` of `kind = "wada"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WadaTwisting {
    /// Stiffness modifier m_t.
    pub modifier: f64,
    /// Shear modulus choice.
    pub shear: TwistShear,
}

impl TwistingModel for WadaTwisting {
    type Pair = ();
    const KIND: &'static str = "wada";
    const FAMILY: TwistFamily = TwistFamily::Wada;
    const LANE_WADA: bool = true;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "modifier", "shear"])?;
        let shear = match r.str_opt("shear")? {
            None | Some("reduced") => TwistShear::Reduced,
            Some("half") => TwistShear::Half,
            Some("full") => TwistShear::Full,
            Some(o) => {
                return Err(r.error(
                    "shear",
                    format!("unknown shear modulus choice `{o}`"),
                    "\"reduced\" (G*), \"half\" (G/2) or \"full\" (G)",
                ))
            }
        };
        Ok(WadaTwisting {
            modifier: r.f64_in("modifier", positive, "> 0")?.unwrap_or(1.0),
            shear,
        })
    }
    fn validate(&self, _model: &ContactModel) -> Result<(), String> {
        check("modifier", self.modifier, positive, "> 0")
    }
    fn pair(&self, _props: &PairProperties, _shared: &PairParams) {}
    fn reference_stiffness(&self, _: &(), shared: &PairParams, _: f64, _: &ContactModel) -> f64 {
        shared.wada.twisting_stiffness
    }
    #[inline(always)]
    fn evaluate(
        &self,
        _pair: &(),
        shared: &PairParams,
        kin: &ContactKinematics,
        _input: &TwistInput,
        phi: &mut f64,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        let c = &shared.wada;
        let n_c = kin.normal;
        let k = c.twisting_stiffness;
        let crit = c.twisting_critical;
        *phi += (kin.omega_i - kin.omega_j).dot(&n_c) * kin.dt;
        if phi.abs() > crit {
            energy.twisting += 0.5 * k * (*phi * *phi - crit * crit);
            *phi = crit.copysign(*phi);
        }
        let m_i = (-k * *phi) * n_c;
        forces.torque_i += m_i;
        forces.torque_j -= m_i;
        energy.stored += 0.5 * k * *phi * *phi;
    }
}
