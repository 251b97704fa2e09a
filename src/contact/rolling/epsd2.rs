//! LIGGGHTS `rolling_friction epsd2` (3.8.0, `rolling_model_epsd2.h`; docs/liggghts-family/
//! SPEC.md §5.1): `ω_rel = ω_i − ω_j` without its normal part, torque spring `k_r = k_t R²`
//! (`k_t = 8G* sqrt(Rδ)`), `M = M_old + k_r dt ω_rel,t`, scaled to `μ_r|F_n|R` when longer; torque
//! `−M` on i, `+M` on j; M is a space-fixed vector (never projected nor rotated: the source's
//! behaviour). Evaluated by the LIGGGHTS pass ([`super::super::liggghts`], which gives k_t, its
//! previous value and `|F_n|`) after sliding; energy booking in its module doc. SI units.

use super::super::spec::{check, non_negative, SpecReader};
use super::super::tangential::{SlotInput, TangentialFamily, TangentialLaw};
use super::RollingModel;
use crate::contact::{ContactEnergy, ContactForces, ContactKinematics, PairParams};
use crate::material::Material;
use nalgebra::Vector3;
use serde::Serialize;

/// `[model.rolling]` of `kind = "epsd2"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Epsd2Rolling {
    /// Rolling friction coefficient μ_r (`coefficientRollingFriction`, dimensionless).
    pub friction: f64,
}

impl TangentialLaw for Epsd2Rolling {
    const KIND: &'static str = "epsd2";
    const FAMILY: TangentialFamily = TangentialFamily::Liggghts;
    const HISTORY: bool = true;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "friction"])?;
        let valid = ">= 0 (LIGGGHTS coefficientRollingFriction mu_r, dimensionless)";
        Ok(Epsd2Rolling {
            friction: r.f64_req("friction", non_negative, valid)?,
        })
    }
    fn validate(&self) -> Result<(), String> {
        check("friction", self.friction, non_negative, ">= 0")
    }
    /// Torque stiffness k_t R², i.e. k_t = 8G* a_ref in the k_r R² form of the period.
    fn reference_stiffness(&self, shared: &PairParams, a_ref: f64) -> Option<f64> {
        Some(8.0 * shared.props.effective_shear_modulus * a_ref)
    }
    #[inline(always)]
    fn evaluate(
        &self,
        shared: &PairParams,
        kin: &ContactKinematics,
        input: &SlotInput,
        history: Option<&mut Vector3<f64>>,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        let Some(m) = history else {
            return;
        };
        let mu_r = self.friction;
        let n = kin.normal;
        let dt = kin.dt;
        let update = dt != 0.0;
        let k_t = input.tangential_stiffness;
        let k_prev = input.previous_tangential_stiffness;
        let f_n = input.critical_normal_force;
        let r = shared.props.reduced_radius;
        let w = kin.omega_i - kin.omega_j;
        let w_t = w - w.dot(&n) * n;
        let k_r = k_t * r * r;
        let m0 = *m;
        let mut torque = m0 + w_t * (dt * k_r);
        let mag = torque.norm();
        let m_trial = torque;
        let m_max = f_n * r * mu_r;
        if mag > m_max {
            torque *= m_max / mag;
        }
        forces.torque_i -= torque;
        forces.torque_j += torque;
        if update {
            *m = torque;
            // trapezoid balance: the couple's work ½(M₀ + M)·ω_rel dt (full ω_rel: the twist
            // part, which the spring never sees, is a loss) minus the change of |M|²/(2k_r)
            let sum = m0 + torque;
            energy.rolling +=
                sum.dot(&(m_trial - torque)) / (2.0 * k_r) + 0.5 * sum.dot(&n) * w.dot(&n) * dt;
            if m0 != Vector3::zeros() {
                let k_r_prev = k_prev * r * r;
                energy.stiffness_change += 0.5 * m0.norm_squared() * (1.0 / k_r_prev - 1.0 / k_r);
            }
        }
        energy.stored += if k_r > 0.0 {
            m.norm_squared() / (2.0 * k_r)
        } else {
            0.0
        };
    }
}

impl RollingModel for Epsd2Rolling {}
