//! LAMMPS `tangential mindlin` (pair_style granular, 29 Sep 2021; physics.md §5): the
//! spring-dashpot-slider on the tangential displacement ξ with `k = k_t a` (k_t = 8G* for LAMMPS
//! NULL), damping `γ_t = x_γ,t c_n`, cap μ_s F_n,crit, torques with the arms r − δ/2
//! ([`super::super::lammps_tangential`] for the step, the reset rule and the energy booking).
//! Evaluated by the LAMMPS pass first, before rolling and twisting; `twisting marshall` takes its
//! coefficients. SI units.

use super::super::lammps_tangential::vector_spring;
use super::super::spec::{check, non_negative, positive, SpecReader};
use super::super::tangential::{SlotInput, TangentialFamily, TangentialLaw};
use super::SlidingModel;
use crate::contact::{ContactEnergy, ContactForces, ContactKinematics, PairParams};
use crate::material::{Material, PairProperties};
use nalgebra::Vector3;
use serde::Serialize;

/// `[model.sliding]` of `kind = "mindlin"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MindlinSliding {
    /// Tangential stiffness k_t (Pa); `None` = LAMMPS NULL = 8G*.
    pub stiffness: Option<f64>,
    /// x_γ,t: tangential damping as a multiple of the normal damping coefficient.
    pub damping_ratio: f64,
    /// Static friction coefficient μ_s.
    pub friction: f64,
}

impl MindlinSliding {
    /// `(k_t (Pa), γ_t (kg/s), μ_s)` with the normal damping coefficient `c_n` (kg/s).
    #[inline(always)]
    fn coefficients(&self, props: &PairProperties, c_n: f64) -> (f64, f64, f64) {
        (
            self.stiffness
                .unwrap_or(8.0 * props.effective_shear_modulus),
            self.damping_ratio * c_n,
            self.friction,
        )
    }
}

impl TangentialLaw for MindlinSliding {
    const KIND: &'static str = "mindlin";
    const FAMILY: TangentialFamily = TangentialFamily::Lammps;
    const HISTORY: bool = true;
    const NEEDS_PREVIOUS_RADIUS: bool = true;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "stiffness", "damping_ratio", "friction"])?;
        Ok(MindlinSliding {
            stiffness: r.f64_in("stiffness", positive, "> 0 Pa (omit for 8 G*)")?,
            damping_ratio: r
                .f64_in("damping_ratio", non_negative, ">= 0")?
                .unwrap_or(0.0),
            friction: r.f64_req("friction", non_negative, ">= 0 (mu_s)")?,
        })
    }
    fn validate(&self) -> Result<(), String> {
        if let Some(k) = self.stiffness {
            check("stiffness", k, positive, "> 0 Pa")?;
        }
        check("damping_ratio", self.damping_ratio, non_negative, ">= 0")?;
        check("friction", self.friction, non_negative, ">= 0")
    }
    /// Mindlin `k_t a_ref`.
    fn reference_stiffness(&self, shared: &PairParams, a_ref: f64) -> Option<f64> {
        Some(
            self.stiffness
                .unwrap_or(8.0 * shared.props.effective_shear_modulus)
                * a_ref,
        )
    }
    /// `x_γ,t c_n`.
    fn reference_damping(&self, _shared: &PairParams, normal_damping: f64) -> f64 {
        self.damping_ratio * normal_damping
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
        let (k_t, eta_t, mu_s) = self.coefficients(&shared.props, kin.normal_damping_coefficient);
        let n = kin.normal;
        let dt = kin.dt;
        let a = kin.contact_radius;
        let v_rel = kin.rel_velocity;
        let v_n = v_rel.dot(&n);
        let w = kin.radius_i * kin.omega_i + kin.radius_j * kin.omega_j;
        let v_t = v_rel - v_n * n;
        let v_tr = v_t - w.cross(&n);
        let k = k_t * a;
        let xi0 = *xi;
        let k_prev = k_t * input.previous_contact_radius;
        let f_crit = mu_s * input.critical_normal_force;
        let step = vector_spring(xi, &n, &v_tr, dt, k, k_prev, eta_t, f_crit);
        let f = step.force;
        forces.force_i += f;
        // torques with the arm r − δ/2 on both bodies (both get −arm·(n × F))
        let nxf = n.cross(&f);
        let arm_i = kin.radius_i - 0.5 * kin.overlap;
        let arm_j = kin.radius_j - 0.5 * kin.overlap;
        forces.torque_i -= arm_i * nxf;
        forces.torque_j -= arm_j * nxf;
        // velocity at which the applied force and torques do work, vs the one the spring sees
        let w_arm = arm_i * kin.omega_i + arm_j * kin.omega_j;
        let v_applied = v_rel - w_arm.cross(&n);
        // previous applied force ≈ −k₀ξ₀ + current damper part (trapezoid, see
        // `lammps_tangential`)
        let f_prev = -k_prev * xi0 + step.damper;
        let lever = -0.5 * (f + f_prev).dot(&(v_applied - v_tr)) * dt;
        energy.sliding += step.loss + lever;
        energy.stiffness_change += step.stiffness_loss;
        energy.stored += step.stored;
    }
}

impl SlidingModel for MindlinSliding {
    fn twist_coefficients(
        &self,
        shared: &PairParams,
        normal_damping: f64,
    ) -> Option<(f64, f64, f64)> {
        Some(self.coefficients(&shared.props, normal_damping))
    }
}
