//! LIGGGHTS `rolling_friction cdt` (3.8.0, `rolling_model_cdt.h:135-166`; docs/liggghts-family/
//! SPEC.md §5.2): the constant directional torque `M = μ_r k_n δ R ω_rel/|ω_rel|` without its
//! normal part, k_n δ the Hertz elastic force `(4/3)E* sqrt(Rδ) δ`; no history, all of its work
//! dissipated (`rolling` += `M·ω_rel dt`). Hertz normal only. Evaluated by the LIGGGHTS pass
//! ([`super::super::liggghts`]) after sliding. SI units.

use super::super::spec::{check, non_negative, SpecReader};
use super::super::tangential::{SlotInput, TangentialFamily, TangentialLaw};
use super::RollingModel;
use crate::contact::{
    ContactEnergy, ContactForces, ContactKinematics, ContactModel, Normal, PairParams,
};
use crate::material::Material;
use nalgebra::Vector3;
use serde::Serialize;

/// `[model.rolling]` of `kind = "cdt"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CdtRolling {
    /// Rolling friction coefficient μ_r (`coefficientRollingFriction`, dimensionless).
    pub friction: f64,
}

impl TangentialLaw for CdtRolling {
    const KIND: &'static str = "cdt";
    const FAMILY: TangentialFamily = TangentialFamily::Liggghts;
    const HISTORY: bool = false;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "friction"])?;
        let valid = ">= 0 (LIGGGHTS coefficientRollingFriction mu_r, dimensionless)";
        Ok(CdtRolling {
            friction: r.f64_req("friction", non_negative, valid)?,
        })
    }
    fn validate(&self) -> Result<(), String> {
        check("friction", self.friction, non_negative, ">= 0")
    }
    fn validate_with(&self, model: &ContactModel) -> Result<(), String> {
        if matches!(model.normal, Normal::Hertz(_)) {
            Ok(())
        } else {
            Err("rolling `cdt` needs normal = `hertz`: its torque is mu_r k_n delta R with Hertz's k_n (LIGGGHTS' thornton_ning sets no k_n: zero torque)".into())
        }
    }
    /// No spring: no rolling period.
    fn reference_stiffness(&self, _shared: &PairParams, _a_ref: f64) -> Option<f64> {
        None
    }
    #[inline(always)]
    fn evaluate(
        &self,
        shared: &PairParams,
        kin: &ContactKinematics,
        _input: &SlotInput,
        _history: Option<&mut Vector3<f64>>,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        let mu_r = self.friction;
        let props = &shared.props;
        let n = kin.normal;
        // M = μ_r k_n δ R ω_rel/|ω_rel|, normal part removed afterwards; zero for ω_rel = 0
        let w = kin.omega_i - kin.omega_j;
        let wmag = w.norm();
        if wmag > 0.0 {
            let r = props.reduced_radius;
            let k_n = 4.0 / 3.0 * props.effective_modulus * (r * kin.overlap).sqrt();
            let mut torque = w * (mu_r * k_n * kin.overlap * r / wmag);
            torque -= torque.dot(&n) * n;
            forces.torque_i -= torque;
            forces.torque_j += torque;
            // all dissipated: the couple's power −M·ω_rel
            energy.rolling += torque.dot(&w) * kin.dt;
        }
    }
}

impl RollingModel for CdtRolling {}
