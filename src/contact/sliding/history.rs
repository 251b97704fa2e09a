//! LIGGGHTS `tangential history` (3.8.0, `tangential_model_history.h`; docs/liggghts-family/
//! SPEC.md §4): `ξ += v_tr dt`, then `ξ −= (ξ·n)n` (increment first, then project, no
//! rescaling); `F_t = −k_t ξ` with `k_t = 8G* sqrt(Rδ)`; when `k_t|ξ| > μ|F_n|` the force is scaled
//! to `μ|F_n|` and `ξ = −F_t/k_t`. Lever arms `c = r − δ/2`; no tangential damping. Evaluated by
//! the LIGGGHTS pass ([`super::super::liggghts`], which gives k_t, its previous value and
//! `|F_n|`); energy booking in its module doc. SI units.

use super::super::spec::{check, non_negative, SpecReader};
use super::super::tangential::{SlotInput, TangentialFamily, TangentialLaw};
use super::SlidingModel;
use crate::contact::{ContactEnergy, ContactForces, ContactKinematics, PairParams};
use crate::material::Material;
use nalgebra::Vector3;
use serde::Serialize;

/// `[model.sliding]` of `kind = "history"`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HistorySliding {
    /// Friction coefficient μ (`coefficientFriction`).
    pub friction: f64,
}

impl TangentialLaw for HistorySliding {
    const KIND: &'static str = "history";
    const FAMILY: TangentialFamily = TangentialFamily::Liggghts;
    const HISTORY: bool = true;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "friction"])?;
        let valid = ">= 0 (LIGGGHTS coefficientFriction mu)";
        Ok(HistorySliding {
            friction: r.f64_req("friction", non_negative, valid)?,
        })
    }
    fn validate(&self) -> Result<(), String> {
        check("friction", self.friction, non_negative, ">= 0")
    }
    /// LIGGGHTS k_t = 8G* sqrt(Rδ) at the reference radius.
    fn reference_stiffness(&self, shared: &PairParams, a_ref: f64) -> Option<f64> {
        Some(8.0 * shared.props.effective_shear_modulus * a_ref)
    }
    #[inline(always)]
    fn evaluate(
        &self,
        _shared: &PairParams,
        kin: &ContactKinematics,
        input: &SlotInput,
        history: Option<&mut Vector3<f64>>,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    ) {
        let Some(xi) = history else {
            return;
        };
        let mu = self.friction;
        let n = kin.normal;
        let dt = kin.dt;
        let update = dt != 0.0;
        let k_t = input.tangential_stiffness;
        let k_prev = input.previous_tangential_stiffness;
        let f_n = input.critical_normal_force;
        let c_i = kin.radius_i - 0.5 * kin.overlap;
        let c_j = kin.radius_j - 0.5 * kin.overlap;
        let v_rel = kin.rel_velocity;
        let v_t = v_rel - v_rel.dot(&n) * n;
        let v_tr = v_t - (c_i * kin.omega_i + c_j * kin.omega_j).cross(&n);
        let xi0 = *xi;
        let mut s = xi0;
        if update {
            s += v_tr * dt;
            s -= s.dot(&n) * n;
        }
        let shrmag = s.norm();
        let mut f_t = -k_t * s;
        let f_shear = k_t * shrmag;
        let f_fric = mu * f_n;
        if f_shear > f_fric {
            if shrmag != 0.0 {
                f_t *= f_fric / f_shear;
                if update {
                    s = -f_t / k_t;
                }
            } else {
                f_t = Vector3::zeros();
            }
        }
        forces.force_i += f_t;
        let nxf = n.cross(&f_t);
        forces.torque_i -= c_i * nxf;
        forces.torque_j -= c_j * nxf;
        if update {
            *xi = s;
            // trapezoid balance of the spring over the step (module doc of `liggghts`)
            let xi1 = xi0 + v_tr * dt;
            energy.stiffness_change += 0.5 * (k_prev - k_t) * xi0.dot(&xi1);
            energy.sliding += 0.5 * k_t * (xi0 + s).dot(&(xi1 - s));
        }
        energy.stored += 0.5 * k_t * xi.norm_squared();
    }
}

impl SlidingModel for HistorySliding {}
