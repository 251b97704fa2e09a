//! Per-contact kernel pieces shared by the force pass: the history views of a contact and the
//! dispatch to the tangential slots. Branches only on run-constant values. (The normal, damping
//! and twisting slots are traits, called by the force pass monomorphised per law; the sliding
//! and rolling laws are called by their families' passes, `match`ed on the run-constant slot.)

use super::lammps_tangential::{self, LammpsSlots};
use super::liggghts::{self, LiggghtsSlots};
use super::normal::NormalState;
use super::twisting::{TwistFamily, TwistInput, TwistingModel};
use super::wada::{self, WadaSlots};
pub use super::NormalResult;
use super::{
    ContactEnergy, ContactForces, ContactKinematics, ContactModel, PairParams, TangentialFamily,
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
            sliding: model
                .sliding
                .is_some_and(|s| s.family() == TangentialFamily::Wada),
            rolling: model
                .rolling
                .is_some_and(|r| r.family() == TangentialFamily::Wada),
            twisting: model
                .twisting
                .is_some_and(|t| t.family() == TwistFamily::Wada),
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

/// The tangential slots of one live contact, read from the plan (run-constant branches), with
/// the twisting law `Tw` static (its pair constants `twisting_pair`; [`super::NoTwisting`] for
/// none): adds forces/torques, fills `energy`. `pull_off_force` is the normal law's
/// ([`super::NormalModel::pull_off_force`], N), used by the LAMMPS critical friction force. The
/// order is the families': Wada springs, Wada twisting, then the LIGGGHTS or LAMMPS slots (the
/// LAMMPS pass evaluates a LAMMPS-family twisting law last).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn tangential_planned<Tw: TwistingModel>(
    plan: &TangentialPlan,
    p: &PairParams,
    twisting: &Tw,
    twisting_pair: &Tw::Pair,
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
    let (wada_twist, lammps_twist) = if Tw::WADA_FAMILY {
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
            forces,
            energy,
        );
    }
    if Tw::ACTIVE && Tw::WADA_FAMILY {
        if let Some(phi) = wada_twist {
            let input = TwistInput::default();
            twisting.evaluate(twisting_pair, p, kin, &input, phi, forces, energy);
        }
    }
    if plan.any_liggghts {
        // the LIGGGHTS family owns the sliding/rolling arrays of its slots (validated: never
        // together with mindlin/sds, nor with a twisting slot)
        liggghts::evaluate(&plan.liggghts, p, kin, sliding, rolling, forces, energy);
    } else if plan.any_lammps {
        lammps_tangential::evaluate(
            &plan.lammps,
            p,
            pull_off_force,
            kin,
            sliding,
            rolling,
            twisting,
            twisting_pair,
            lammps_twist,
            forces,
            energy,
        );
    }
}
