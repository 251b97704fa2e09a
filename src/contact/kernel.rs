//! Per-contact kernel pieces shared by the force pass: the history views of a contact and the
//! dispatch to the tangential slots. Branches only on run-constant values. (The normal slot is
//! [`super::normal::NormalModel`], called by the force pass monomorphised per law.)

use super::lammps_tangential::{self, LammpsSlots};
use super::liggghts::{self, LiggghtsSlots};
use super::normal::NormalState;
use super::wada::{self, WadaSlots};
pub use super::NormalResult;
use super::{
    ContactEnergy, ContactForces, ContactKinematics, ContactModel, PairParams, Rolling, Sliding,
    Twisting,
};

/// Per-contact history entries of the enabled slots (None for an empty slot).
pub struct HistoryRefs<'a> {
    pub pointer_i: Option<&'a mut nalgebra::Vector3<f64>>,
    pub pointer_j: Option<&'a mut nalgebra::Vector3<f64>>,
    pub twist: Option<&'a mut f64>,
    pub sliding: Option<&'a mut nalgebra::Vector3<f64>>,
    pub rolling: Option<&'a mut nalgebra::Vector3<f64>>,
    /// Normal-law state ([`NormalState`]).
    pub normal: Option<&'a mut NormalState>,
}

/// The tangential slots of a model, resolved once per force evaluation (run-constant), so that
/// the per-contact path does not re-read the model's enums.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialPlan {
    pub wada: WadaSlots,
    pub lammps: LammpsSlots,
    pub liggghts: LiggghtsSlots,
    /// Some Wada slot is enabled.
    pub any_wada: bool,
    /// Some LAMMPS-family slot is enabled.
    pub any_lammps: bool,
    /// Some LIGGGHTS-family slot is enabled.
    pub any_liggghts: bool,
}

impl TangentialPlan {
    /// Resolve the tangential slots of a model.
    pub fn new(model: &ContactModel) -> Self {
        let wada = WadaSlots {
            sliding: matches!(model.sliding, Some(Sliding::Wada { .. })),
            rolling: matches!(model.rolling, Some(Rolling::Wada { .. })),
            twisting: matches!(model.twisting, Some(Twisting::Wada { .. })),
        };
        let lammps = LammpsSlots::from_model(model);
        let liggghts = LiggghtsSlots::from_model(model);
        TangentialPlan {
            wada,
            lammps,
            liggghts,
            any_wada: wada.sliding || wada.rolling || wada.twisting,
            any_lammps: !lammps.is_empty(),
            any_liggghts: !liggghts.is_empty(),
        }
    }

    /// True when some tangential slot is enabled.
    #[inline]
    pub fn any(&self) -> bool {
        self.any_wada || self.any_lammps || self.any_liggghts
    }
}

/// Tangential slots of one live contact: adds forces/torques, fills `energy`. `pull_off_force`
/// is the normal law's ([`super::NormalModel::pull_off_force`], N), used by the LAMMPS critical
/// friction force.
#[inline]
pub fn tangential(
    model: &ContactModel,
    p: &PairParams,
    pull_off_force: f64,
    kin: &ContactKinematics,
    hist: HistoryRefs<'_>,
    forces: &mut ContactForces,
    energy: &mut ContactEnergy,
) {
    tangential_planned(
        &TangentialPlan::new(model),
        p,
        pull_off_force,
        kin,
        hist,
        forces,
        energy,
    )
}

/// [`tangential`] with the slots resolved beforehand.
#[inline(always)]
pub fn tangential_planned(
    plan: &TangentialPlan,
    p: &PairParams,
    pull_off_force: f64,
    kin: &ContactKinematics,
    hist: HistoryRefs<'_>,
    forces: &mut ContactForces,
    energy: &mut ContactEnergy,
) {
    let slots = plan.wada;
    let HistoryRefs {
        pointer_i,
        pointer_j,
        twist,
        sliding,
        rolling,
        normal: _,
    } = hist;
    let (wada_twist, lammps_twist) = if slots.twisting {
        (twist, None)
    } else {
        (None, twist)
    };
    if plan.any_wada {
        wada::evaluate(
            slots,
            &p.wada,
            p.props.reduced_radius,
            kin,
            pointer_i,
            pointer_j,
            wada_twist,
            forces,
            energy,
        );
    }
    if plan.any_liggghts {
        // the LIGGGHTS family owns the sliding/rolling arrays of its slots (validated: never
        // together with mindlin/sds)
        liggghts::evaluate(
            &plan.liggghts,
            &p.props,
            kin,
            sliding,
            rolling,
            forces,
            energy,
        );
    } else if plan.any_lammps {
        lammps_tangential::evaluate(
            &plan.lammps,
            &p.props,
            pull_off_force,
            kin,
            sliding,
            rolling,
            lammps_twist,
            forces,
            energy,
        );
    }
}
