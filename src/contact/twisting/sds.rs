//! LAMMPS `twisting sds` (pair_style granular, 29 Sep 2021): a spring-dashpot-slider on the
//! twist angle with constant coefficients, capped at μ_twist F_n,crit ([`lammps_tangential`]
//! for the step, the reset rule and the energy booking). SI units.
//!
//! [`lammps_tangential`]: super::super::lammps_tangential

use super::super::lammps_tangential::{twist_spring, TwistCoefficients};
use super::super::spec::{non_negative, positive, SpecReader};
use super::{TwistFamily, TwistInput, TwistingModel};
use crate::contact::{ContactEnergy, ContactForces, ContactKinematics, ContactModel, PairParams};
use crate::material::{Material, PairProperties};
use serde::Serialize;

/// `[model.twisting]` of `kind = "sds"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SdsTwisting {
    /// k_twist (N m/rad).
    pub stiffness: f64,
    /// γ_twist (N m s/rad).
    pub damping: f64,
    /// μ_twist (m).
    pub friction: f64,
}

impl TwistingModel for SdsTwisting {
    type Pair = ();
    const KIND: &'static str = "sds";
    const FAMILY: TwistFamily = TwistFamily::Lammps;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "stiffness", "damping", "friction"])?;
        Ok(SdsTwisting {
            stiffness: r.f64_req("stiffness", positive, "> 0 N m/rad")?,
            damping: r
                .f64_in("damping", non_negative, ">= 0 N m s/rad")?
                .unwrap_or(0.0),
            friction: r.f64_req("friction", non_negative, ">= 0 m")?,
        })
    }
    fn validate(&self, _model: &ContactModel) -> Result<(), String> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if pos(self.stiffness) && nonneg(self.damping) && nonneg(self.friction) {
            Ok(())
        } else {
            Err("stiffness must be > 0 N m/rad, damping >= 0 N m s/rad, friction >= 0 m".into())
        }
    }
    fn pair(&self, _props: &PairProperties, _shared: &PairParams) {}
    fn reference_stiffness(&self, _: &(), _: &PairParams, _: f64, _: &ContactModel) -> f64 {
        self.stiffness
    }
    fn reference_damping(&self, _pair: &()) -> f64 {
        self.damping
    }
    #[inline(always)]
    fn evaluate(
        &self,
        _pair: &(),
        _shared: &PairParams,
        kin: &ContactKinematics,
        input: &TwistInput,
        phi: &mut f64,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        let c = TwistCoefficients {
            stiffness: self.stiffness,
            previous_stiffness: self.stiffness,
            damping: self.damping,
            friction: self.friction,
        };
        twist_spring(c, input.critical_normal_force, kin, phi, forces, energy);
    }
}
