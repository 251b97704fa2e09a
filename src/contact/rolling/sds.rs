//! LAMMPS `rolling sds` (pair_style granular, 29 Sep 2021; physics.md §5): the
//! spring-dashpot-slider on the rolling displacement with `v_roll = R(Ω_i − Ω_j) × n`, constant
//! k_roll and γ_roll, cap μ_roll F_n,crit, torque `R n × F` on i (−on j)
//! ([`super::super::lammps_tangential`] for the step, the reset rule and the energy booking).
//! Evaluated by the LAMMPS pass after sliding, before twisting. SI units.

use super::super::lammps_tangential::vector_spring;
use super::super::spec::{non_negative, positive, SpecReader};
use super::super::tangential::{SlotInput, TangentialFamily, TangentialLaw};
use super::RollingModel;
use crate::contact::{ContactEnergy, ContactForces, ContactKinematics, PairParams};
use crate::material::Material;
use nalgebra::Vector3;
use serde::Serialize;

/// `[model.rolling]` of `kind = "sds"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SdsRolling {
    /// k_roll (N/m).
    pub stiffness: f64,
    /// γ_roll (N s/m).
    pub damping: f64,
    /// μ_roll (dimensionless).
    pub friction: f64,
}

impl TangentialLaw for SdsRolling {
    const KIND: &'static str = "sds";
    const FAMILY: TangentialFamily = TangentialFamily::Lammps;
    const HISTORY: bool = true;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "stiffness", "damping", "friction"])?;
        Ok(SdsRolling {
            stiffness: r.f64_req("stiffness", positive, "> 0 N/m")?,
            damping: r
                .f64_in("damping", non_negative, ">= 0 N s/m")?
                .unwrap_or(0.0),
            friction: r.f64_req("friction", non_negative, ">= 0")?,
        })
    }
    fn validate(&self) -> Result<(), String> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if pos(self.stiffness) && nonneg(self.damping) && nonneg(self.friction) {
            Ok(())
        } else {
            Err("stiffness must be > 0 N/m, damping >= 0 N s/m, friction >= 0".into())
        }
    }
    fn reference_stiffness(&self, _shared: &PairParams, _a_ref: f64) -> Option<f64> {
        Some(self.stiffness)
    }
    fn reference_damping(&self, _shared: &PairParams, _normal_damping: f64) -> f64 {
        self.damping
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
        let Some(xi) = history else {
            return;
        };
        let n = kin.normal;
        let omega_rel = kin.omega_i - kin.omega_j;
        let r = shared.props.reduced_radius;
        let v_roll = r * omega_rel.cross(&n);
        let step = vector_spring(
            xi,
            &n,
            &v_roll,
            kin.dt,
            self.stiffness,
            self.stiffness,
            self.damping,
            self.friction * input.critical_normal_force,
        );
        let torque = r * n.cross(&step.force);
        forces.torque_i += torque;
        forces.torque_j -= torque;
        energy.rolling += step.loss;
        energy.stiffness_change += step.stiffness_loss;
        energy.stored += step.stored;
    }
}

impl RollingModel for SdsRolling {}
