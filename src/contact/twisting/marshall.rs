//! LAMMPS `twisting marshall` (pair_style granular, 29 Sep 2021; Marshall 2009): the twisting
//! spring-dashpot-slider with its coefficients from the `mindlin` sliding slot,
//! `k_twist = ½(k_t a)a²`, `γ_twist = ½γ_t a²`, `μ_twist = (2/3) a μ_s` ([`lammps_tangential`]
//! for the step, the reset rule and the energy booking). SI units.
//!
//! [`lammps_tangential`]: super::super::lammps_tangential

use super::super::lammps_tangential::{twist_spring, TwistCoefficients};
use super::super::spec::SpecReader;
use super::{TwistFamily, TwistInput, TwistingModel};
use crate::contact::{
    ContactEnergy, ContactForces, ContactKinematics, ContactModel, MindlinSliding, PairParams,
    Sliding,
};
use crate::material::{Material, PairProperties};
use serde::Serialize;

/// `[model.twisting]` of `kind = "marshall"` (no parameters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct MarshallTwisting;

impl TwistingModel for MarshallTwisting {
    type Pair = ();
    const KIND: &'static str = "marshall";
    const FAMILY: TwistFamily = TwistFamily::Lammps;
    const NEEDS_PREVIOUS_RADIUS: bool = true;
    const LANE_MARSHALL: bool = true;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind"])?;
        Ok(MarshallTwisting)
    }
    fn validate(&self, model: &ContactModel) -> Result<(), String> {
        if matches!(model.sliding, Some(Sliding::Mindlin(_))) {
            Ok(())
        } else {
            Err("`marshall` takes its coefficients from the sliding slot and needs sliding = `mindlin`".into())
        }
    }
    fn pair(&self, _props: &PairProperties, _shared: &PairParams) {}
    /// `½ k_s a_ref²` with the mindlin `k_s = k_t a_ref` (k_t = 8G* for LAMMPS NULL).
    fn reference_stiffness(
        &self,
        _: &(),
        shared: &PairParams,
        a_ref: f64,
        model: &ContactModel,
    ) -> f64 {
        let k_s = match model.sliding {
            Some(Sliding::Mindlin(MindlinSliding {
                stiffness: Some(k), ..
            })) => k * a_ref,
            _ => 8.0 * shared.props.effective_shear_modulus * a_ref,
        };
        0.5 * k_s * a_ref * a_ref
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
        // (marshall without a mindlin slot is refused by `validate`; it is skipped here)
        let Some((k_t, eta_t, mu_s)) = input.mindlin else {
            return;
        };
        let a = kin.contact_radius;
        let a_prev = input.previous_contact_radius;
        // k_twist = ½(k_t a)a², γ_twist = ½γ_t a², μ_twist = (2/3) a μ_s
        let k_s = k_t * a;
        let k_s_prev = k_t * a_prev;
        let c = TwistCoefficients {
            stiffness: 0.5 * k_s * a * a,
            previous_stiffness: 0.5 * k_s_prev * a_prev * a_prev,
            damping: 0.5 * eta_t * a * a,
            friction: 2.0 / 3.0 * a * mu_s,
        };
        twist_spring(c, input.critical_normal_force, kin, phi, forces, energy);
    }
}
