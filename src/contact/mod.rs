//! Contact model: one slot per effect (normal, damping, sliding, rolling, twisting).
//!
//! A slot left empty is not computed and holds no history. The spec ([`ContactModel`]) is
//! resolved once per run over the particle types ([`ResolvedModel`]) and validated. Every slot
//! is one trait ([`NormalModel`], [`DampingModel`], [`SlidingModel`], [`RollingModel`],
//! [`TwistingModel`]): one module per law, registered in [`normal`], [`damping`], [`sliding`],
//! [`rolling`] and [`twisting`]. The force kernel is monomorphised per normal, damping and
//! twisting law; the sliding and rolling laws are evaluated by their families' passes ([`wada`],
//! [`lammps_tangential`], [`liggghts`]; [`tangential`]), compiled per slot group. There is no
//! dynamic dispatch per contact. This module imports nothing from the engine.

pub mod damping;
pub mod history;
pub mod jkr;
pub mod kernel;
pub mod lammps_tangential;
pub mod liggghts;
pub mod normal;
pub mod resolved;
pub mod rolling;
pub mod sliding;
pub mod spec;
pub mod tangential;
pub mod thornton_ning;
pub mod twisting;
pub mod wada;

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

pub use damping::{
    ConstantDamping, Damping, DampingModel, DampingPairs, NoDamping, ViscoelasticDamping,
};
pub use history::{History, HistoryLayout};
pub use jkr::{Detach, Jkr, JkrNormal};
pub use normal::hertz::{self, Hertz, HertzNormal};
pub use normal::{Normal, NormalModel, NormalPairs, NormalResult, NormalState};
pub use resolved::{ParticleType, ResolvedModel};
pub use rolling::{CdtRolling, Epsd2Rolling, Rolling, RollingModel, SdsRolling, WadaRolling};
pub use sliding::{HistorySliding, MindlinSliding, Sliding, SlidingModel, WadaSliding};
pub use tangential::{PointerSpring, SlotInput, TangentialFamily, TangentialLaw};
pub use thornton_ning::{ThorntonNing, TnNormal, TnState, TnVariant, YieldLimit};
pub use twisting::{
    MarshallTwisting, NoTwisting, SdsTwisting, TwistShear, Twisting, TwistingModel, TwistingPairs,
    WadaTwisting,
};

use crate::material::{Material, PairProperties};

/// The contact model of a run: one slot per effect.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactModel {
    pub normal: Normal,
    pub damping: Damping,
    pub sliding: Option<Sliding>,
    pub rolling: Option<Rolling>,
    pub twisting: Option<Twisting>,
}

impl ContactModel {
    /// JKR normal force only.
    pub fn jkr(detach: Detach) -> Self {
        ContactModel {
            normal: Normal::Jkr(JkrNormal { detach }),
            damping: Damping::None,
            sliding: None,
            rolling: None,
            twisting: None,
        }
    }

    /// Which per-contact history arrays this model needs.
    pub fn history_layout(&self) -> HistoryLayout {
        let wada = |f: TangentialFamily| f == TangentialFamily::Wada;
        HistoryLayout {
            pointers: self.sliding.is_some_and(|s| wada(s.family()))
                || self.rolling.is_some_and(|r| wada(r.family())),
            twist: self.twisting.is_some(),
            sliding: self.sliding.is_some_and(|s| s.has_history()),
            rolling: self.rolling.is_some_and(|r| r.has_history()),
            normal: self.normal.has_state(),
        }
    }

    /// Check that a material suits the model's normal law; `Err((field, message, valid))`.
    pub fn check_material(&self, material: &Material) -> Result<(), normal::MaterialProblem> {
        self.normal.check_material(material)
    }

    /// Check slot combinations; returns (slot, message) of the first problem.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        if let Some(t) = self.twisting {
            t.validate(self).map_err(|m| ("twisting", m))?;
        }
        self.normal.validate(self)?;
        if let Some(s) = self.sliding {
            s.validate_with(self).map_err(|m| ("sliding", m))?;
        }
        if let Some(r) = self.rolling {
            r.validate_with(self).map_err(|m| ("rolling", m))?;
        }
        self.validate_liggghts_family()?;
        self.damping.validate().map_err(|m| ("damping", m))?;
        if let Some(s) = self.sliding {
            s.validate().map_err(|m| ("sliding", m))?;
        }
        if let Some(r) = self.rolling {
            r.validate().map_err(|m| ("rolling", m))?;
        }
        Ok(())
    }
}

impl ContactModel {
    /// The LIGGGHTS-family slots (`history`, `epsd2`) run on their own: not with the other
    /// families' sliding/rolling slots nor a twisting slot, and on the normal laws whose
    /// `sidata.Fn` they were specified with (hertz, thornton_ning).
    fn validate_liggghts_family(&self) -> Result<(), (&'static str, String)> {
        let lig = TangentialFamily::Liggghts;
        let lig_s = self.sliding.filter(|s| s.family() == lig);
        let lig_r = self.rolling.filter(|r| r.family() == lig);
        let (slot, name) = match (lig_s, lig_r) {
            (None, None) => return Ok(()),
            (Some(s), _) => ("sliding", format!("sliding `{}`", s.kind())),
            (None, Some(r)) => ("rolling", format!("rolling `{}`", r.kind())),
        };
        if matches!(self.normal, Normal::Jkr(_)) {
            return Err((
                slot,
                format!("{name} (LIGGGHTS family) needs normal = `hertz` or `thornton_ning` (its cap uses their force)"),
            ));
        }
        if self.sliding.is_some() && lig_s.is_none() {
            return Err((
                "sliding",
                format!(
                    "{name} (LIGGGHTS family) combines only with sliding {}",
                    Sliding::kinds_of(lig)
                ),
            ));
        }
        if self.rolling.is_some() && lig_r.is_none() {
            return Err((
                "rolling",
                format!(
                    "{name} (LIGGGHTS family) combines only with rolling {}",
                    Rolling::kinds_of(lig)
                ),
            ));
        }
        if self.twisting.is_some() {
            return Err((
                "twisting",
                format!("{name} (LIGGGHTS family) has no twisting slot: use none"),
            ));
        }
        Ok(())
    }
}

/// Run-constant parameters of one pair type (a pair of particle types), SI units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairParams {
    /// Reduced quantities.
    pub props: PairProperties,
    /// JKR constants (filled for every normal law: the Wada slots and `theory` use them).
    pub jkr: Jkr,
    /// Wada-family constants (filled whether or not the slots are used).
    pub wada: WadaConstants,
    /// Thornton–Ning constants: of the model's normal slot, or (for other normal models, so
    /// that `theory` can report them) of the textbook variant at yield ratio 0.03.
    pub thornton_ning: ThorntonNing,
}

/// Spring constants and critical displacements of the Wada family (physics.md §4), modifiers applied.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WadaConstants {
    /// Rolling stiffness k_r = m_r 4F_c/R (N/m); torque is k_r R² per radian-like unit.
    pub rolling_stiffness: f64,
    /// Sliding stiffness k_s = m_s 8G* a0 (N/m).
    pub sliding_stiffness: f64,
    /// Twisting stiffness k_t = m_t (16/3) G_t a0³ (N m).
    pub twisting_stiffness: f64,
    /// ξ_crit (m).
    pub rolling_critical: f64,
    /// ζ_crit = (2−ν)a0/(16π) (m); ν of the mixed pair taken as the mean.
    pub sliding_critical: f64,
    /// φ_crit = 1/(16π) (rad).
    pub twisting_critical: f64,
}

impl PairParams {
    /// Build the constants of a pair type for a model.
    pub fn new(props: PairProperties, poisson_mean: f64, model: &ContactModel) -> Self {
        let jkr = Jkr::new(
            props.surface_energy,
            props.reduced_radius,
            props.effective_modulus,
        );
        let a0 = jkr.equilibrium_radius;
        // the pointer springs of the model's Wada-family laws, else of the Wada laws with
        // modifier 1 (reported by `theory`)
        let rolling = model
            .rolling
            .and_then(|r| r.pointer_spring(&props, &jkr, poisson_mean))
            .unwrap_or_else(|| WadaRolling { modifier: 1.0 }.spring(&props, &jkr));
        let sliding = model
            .sliding
            .and_then(|s| s.pointer_spring(&props, &jkr, poisson_mean))
            .unwrap_or_else(|| WadaSliding { modifier: 1.0 }.spring(&props, &jkr, poisson_mean));
        let (m_t, shear) = match model.twisting {
            Some(Twisting::Wada(WadaTwisting { modifier, shear })) => (modifier, shear),
            _ => (1.0, TwistShear::Reduced),
        };
        let g_t = match shear {
            TwistShear::Reduced => props.effective_shear_modulus,
            TwistShear::Half => 0.5 * props.shear_modulus_mean,
            TwistShear::Full => props.shear_modulus_mean,
        };
        let pi = std::f64::consts::PI;
        let wada = WadaConstants {
            rolling_stiffness: rolling.stiffness,
            sliding_stiffness: sliding.stiffness,
            twisting_stiffness: m_t * 16.0 / 3.0 * g_t * a0 * a0 * a0,
            rolling_critical: rolling.critical,
            sliding_critical: sliding.critical,
            twisting_critical: 1.0 / (16.0 * pi),
        };
        let thornton_ning = match model.normal {
            Normal::ThorntonNing(t) => ThorntonNing::new(t.variant, t.yield_limit, &props),
            _ => ThorntonNing::new(TnVariant::Textbook, YieldLimit::Ratio(0.03), &props),
        };
        PairParams {
            props,
            jkr,
            wada,
            thornton_ning,
        }
    }
}

/// Geometry and kinematics of one live contact, at x(t+dt) with the half-step velocities
/// (the order of LAMMPS `nve/sphere`). SI units.
#[derive(Debug, Clone, Copy)]
pub struct ContactKinematics {
    /// Unit normal n_c = (x_i − x_j)/d, from j to i.
    pub normal: Vector3<f64>,
    /// Centre distance d (m).
    pub distance: f64,
    /// Overlap δ = r_i + r_j − d (m).
    pub overlap: f64,
    /// Relative velocity v_i − v_j (m/s).
    pub rel_velocity: Vector3<f64>,
    /// Angular velocities (rad/s).
    pub omega_i: Vector3<f64>,
    pub omega_j: Vector3<f64>,
    /// Radii (m).
    pub radius_i: f64,
    pub radius_j: f64,
    /// Body orientations as rotation matrices (body → world), from the particles' unit
    /// quaternions (computed once per particle and step by the force pass).
    pub rotation_i: Matrix3<f64>,
    pub rotation_j: Matrix3<f64>,
    /// Contact radius a (m) from the normal model.
    pub contact_radius: f64,
    /// Contact radius of the previous evaluation of this contact (m), when the caller has it
    /// (the engine does for JKR: its solver keeps u = sqrt(a/a0)); `None`: reconstructed from the
    /// drift where needed (LAMMPS-family stiffness-change booking).
    pub previous_contact_radius: Option<f64>,
    /// Elastic normal force F_ne (N, repulsive positive), without damping.
    pub normal_elastic_force: f64,
    /// Normal damping coefficient F_d/δ̇ (kg/s) (LAMMPS: damp_normal_prefactor).
    pub normal_damping_coefficient: f64,
    /// Normal force the LIGGGHTS-family caps use (N; LIGGGHTS `sidata.Fn`): the law's
    /// [`NormalModel::cap_force`] plus the normal damping force.
    pub cap_normal_force: f64,
    /// Time step (s).
    pub dt: f64,
}

/// Force and torques of one contact (accumulated into by each effect).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactForces {
    /// Force on i (N); the force on j is its negative.
    pub force_i: Vector3<f64>,
    /// Torque on i (N m).
    pub torque_i: Vector3<f64>,
    /// Torque on j (N m).
    pub torque_j: Vector3<f64>,
}

/// Energies of one contact over one step (J).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactEnergy {
    /// Elastic energy stored in the tangential springs after this step.
    pub stored: f64,
    /// Dissipated this step, per channel.
    pub sliding: f64,
    pub rolling: f64,
    pub twisting: f64,
    /// LAMMPS family: ½ξ²Δk from the change of stiffness at fixed history.
    pub stiffness_change: f64,
}
