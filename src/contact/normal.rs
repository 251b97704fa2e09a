//! The normal slot: one trait, [`NormalModel`], implemented once per normal force law, and
//! the one registration list ([`normal_models!`] below) that makes a law known to the scene
//! parser, the resolved model ([`super::ResolvedModel`]), the force kernel and the theory.
//!
//! A law's module (for example [`super::hertz`]) holds its spec type (the fields of its
//! `[model.normal]` table) and implements the trait on it: parsing, validation, per-pair
//! constants, break rule, time-step stiffness and the per-contact evaluation. Nothing outside
//! this file names the list of laws; the force kernel is generic over `N: NormalModel` and is
//! monomorphised once per registered law (the dispatch happens once per force evaluation, never
//! per contact). See `docs/adding-a-contact-model.md`.

use super::thornton_ning::TnState;
use super::PairParams;
use crate::material::{Material, PairProperties};
use std::fmt::Debug;

/// Normal history of one contact, for laws with [`NormalModel::STATE`] (the Thornton–Ning
/// state: largest overlap and force, flags, previous step). Stored in the contact list's
/// `normal` history array, allocated only when the law asks for it.
pub type NormalState = TnState;

/// Normal-slot values of one live contact.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NormalResult {
    /// Contact radius a (m).
    pub contact_radius: f64,
    /// Elastic normal force F_ne (N, repulsive positive).
    pub elastic_force: f64,
    /// Stored normal energy U (J).
    pub potential: f64,
    /// Energy dissipated by the normal law in this evaluation (J), booked in the hysteresis
    /// channel; only read when [`NormalModel::DISSIPATES`].
    pub dissipated: f64,
}

pub use super::spec::{MaterialProblem, SpecReader};

/// One normal force law. Implemented by a law's spec type (the parameters of its
/// `[model.normal]` table, run-constant); see `docs/adding-a-contact-model.md`.
///
/// The per-contact methods ([`NormalModel::evaluate`], [`NormalModel::breaks`], ...) are called
/// from the force kernel monomorphised for the law: keep them `#[inline]` and allocation free.
pub trait NormalModel: Copy + Debug + PartialEq + Send + Sync + 'static {
    /// Run-constant constants of one pair type (SI units).
    type Pair: Copy + Debug + PartialEq + Send + Sync;
    /// The `kind` of the law in scene files.
    const KIND: &'static str;
    /// The law keeps a [`NormalState`] per contact (history array allocated).
    const STATE: bool = false;
    /// The law dissipates energy while a contact lives ([`NormalResult::dissipated`] is read).
    const DISSIPATES: bool = false;
    /// The stored potential of a live contact is a function of its overlap and of the solver
    /// value the last [`NormalModel::evaluate`] left (no path-dependent state):
    /// [`NormalModel::stored_potential`] returns it, and the force pass may leave it out on
    /// steps whose energy budget is not read.
    const POTENTIAL_OF_STATE: bool = false;

    /// Read the spec from its `[model.normal]` table (`kind` already matched). `material` is the
    /// scene's, for checks that need it.
    fn parse<R: SpecReader>(r: &R, material: &Material) -> Result<Self, R::Error>;
    /// Check the spec alone; `Err((slot, message))`, the slot `normal` or `damping`.
    fn validate(&self, _model: &super::ContactModel) -> Result<(), (&'static str, String)> {
        Ok(())
    }
    /// Check that a material suits the law.
    fn check_material(&self, _material: &Material) -> Result<(), MaterialProblem> {
        Ok(())
    }
    /// Human-readable name (reports).
    fn label(&self) -> String;

    /// Constants of one pair type from its reduced properties and the shared constants of the
    /// pair (`shared.jkr` is always filled: the Wada slots use it).
    fn pair(&self, props: &PairProperties, shared: &PairParams) -> Self::Pair;
    /// Check the constants of one pair type (a message saying why they are unusable).
    fn check_pair(&self, _pair: &Self::Pair) -> Result<(), String> {
        Ok(())
    }

    /// Evaluate a live contact at overlap δ (m). `solver_u` is the warm start of an iterative
    /// law (0 = none) and receives its new value; `state` is the contact's [`NormalState`] when
    /// [`NormalModel::STATE`] (advanced by this call).
    fn evaluate(
        &self,
        pair: &Self::Pair,
        overlap: f64,
        solver_u: &mut f64,
        state: Option<&mut NormalState>,
    ) -> NormalResult;
    /// True when a live contact at overlap δ (m) must be destroyed (before its force is
    /// evaluated). Default: when the spheres no longer overlap.
    #[inline(always)]
    fn breaks(&self, _pair: &Self::Pair, overlap: f64) -> bool {
        overlap <= 0.0
    }
    /// Distance beyond touching at which a contact breaks (m, ≥ 0): the neighbour skin must
    /// exceed it.
    fn break_distance(&self, _pair: &Self::Pair) -> f64 {
        0.0
    }
    /// Normal energy booked as dissipated when a live contact breaks at overlap δ (J).
    #[inline(always)]
    fn energy_at_break(
        &self,
        _pair: &Self::Pair,
        _overlap: f64,
        _state: Option<&NormalState>,
    ) -> f64 {
        0.0
    }
    /// When [`NormalModel::POTENTIAL_OF_STATE`]: the potential (J) that [`NormalModel::evaluate`]
    /// returned for a live contact at overlap δ (m) that left the solver value `solver_u`, to the
    /// bit (the same operations on the same values); `None` otherwise.
    #[inline(always)]
    fn stored_potential(&self, _pair: &Self::Pair, _overlap: f64, _solver_u: f64) -> Option<f64> {
        None
    }
    /// Pull-off force entering the LAMMPS critical friction force |F_ne + 2F_c| (N).
    #[inline(always)]
    fn pull_off_force(&self, _pair: &Self::Pair) -> f64 {
        0.0
    }
    /// Normal force (N, repulsive positive) that the LIGGGHTS-family friction and rolling caps
    /// use (LIGGGHTS `sidata.Fn` without the damping part, which the force pass adds), for a
    /// live contact at overlap δ (m) evaluated as `nr`. Default: the elastic force.
    #[inline(always)]
    fn cap_force(&self, _pair: &Self::Pair, _overlap: f64, nr: &NormalResult) -> f64 {
        nr.elastic_force
    }
    /// Contact radius of the previous evaluation (m) from the previous solver value, when the
    /// law knows it exactly; `None`: reconstructed by the tangential slots where needed.
    #[inline(always)]
    fn previous_contact_radius(&self, _pair: &Self::Pair, _u_prev: f64) -> Option<f64> {
        None
    }
    /// The constants with which the lane kernel (`engine::forces::lanes`) evaluates the law in
    /// blocks of contacts, giving [`NormalModel::evaluate`]'s bits; `None` (the default): the
    /// law runs on the scalar kernel only.
    #[inline(always)]
    fn lane_jkr(&self, _pair: &Self::Pair) -> Option<super::jkr::JkrLaneConstants> {
        None
    }

    /// Normal stiffness (N/m) of the oscillation period that limits the time step.
    fn reference_stiffness(&self, pair: &Self::Pair, props: &PairProperties) -> f64;
    /// Contact radius (m) at which the stiffness of [`NormalModel::reference_stiffness`] is
    /// taken (damping and tangential stiffness of the time-step limit).
    fn reference_radius(&self, pair: &Self::Pair, props: &PairProperties) -> f64;
    /// Overlap scale (m) a collision step should resolve (default dt of collisions), and its
    /// symbol for reports. Default: the JKR critical overlap δ_c of the pair.
    fn overlap_scale(&self, _pair: &Self::Pair, shared: &PairParams) -> (f64, &'static str) {
        (shared.jkr.critical_overlap, "δ_c")
    }
    /// Energy unit of run reports: `(name, J)`; `None`: the initial total energy `E0`.
    fn energy_unit(&self, _pair: &Self::Pair) -> Option<(&'static str, f64)> {
        None
    }
    /// Overlap δ_eq > 0 (m) at which a resting contact carries no force, if the law has one
    /// (adhesive laws): where aggregate generators place their contacts. `None`: no force-free
    /// contact (Hertz without cohesion), or one that depends on the loading path (Thornton–Ning).
    fn equilibrium_overlap(&self, _pair: &Self::Pair) -> Option<f64> {
        None
    }
}

/// Something run with the law of a resolved model and its per-pair constants (pair-type table,
/// `pairs[ti * n_types + tj]`): the one place the law is chosen.
pub trait NormalVisitor {
    /// What the visit returns.
    type Output;
    /// Run with law `model`.
    fn visit<N: NormalModel>(self, model: &N, pairs: &[N::Pair]) -> Self::Output;
}

/// Generates, from the list of registered laws, the spec enum [`Normal`] (serialised with a
/// `kind` tag), the resolved table [`NormalPairs`] and the one `match` per operation that
/// dispatches to the law.
macro_rules! normal_models {
    ($($(#[$doc:meta])* $variant:ident($ty:ty)),+ $(,)?) => {
        /// Normal force law of a contact model (always present: a contact needs one).
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
        #[serde(tag = "kind", rename_all = "snake_case")]
        pub enum Normal {
            $($(#[$doc])* $variant($ty),)+
        }

        /// The law of a resolved model with its pair-type table.
        #[derive(Debug, Clone, PartialEq)]
        pub enum NormalPairs {
            $($variant($ty, Vec<<$ty as NormalModel>::Pair>),)+
        }

        impl Normal {
            /// The `kind` names of the registered laws, in registration order.
            pub const KINDS: &'static [&'static str] = &[$(<$ty as NormalModel>::KIND),+];

            /// Parse the law `kind` from its table; `None` for an unknown kind.
            pub fn parse<R: SpecReader>(
                kind: &str,
                r: &R,
                material: &Material,
            ) -> Option<Result<Normal, R::Error>> {
                $(if kind == <$ty as NormalModel>::KIND {
                    return Some(<$ty as NormalModel>::parse(r, material).map(Normal::$variant));
                })+
                None
            }

            /// Resolve the per-pair constants over a pair-type table.
            pub fn resolve(&self, shared: &[PairParams]) -> NormalPairs {
                match *self {
                    $(Normal::$variant(m) => NormalPairs::$variant(
                        m,
                        shared.iter().map(|p| m.pair(&p.props, p)).collect(),
                    ),)+
                }
            }

            /// See [`NormalModel::validate`].
            pub fn validate(&self, model: &super::ContactModel) -> Result<(), (&'static str, String)> {
                match self {
                    $(Normal::$variant(m) => m.validate(model),)+
                }
            }

            /// See [`NormalModel::check_material`].
            pub fn check_material(&self, material: &Material) -> Result<(), MaterialProblem> {
                match self {
                    $(Normal::$variant(m) => m.check_material(material),)+
                }
            }

            /// The law's `kind` in scene files.
            pub fn kind(&self) -> &'static str {
                match self {
                    $(Normal::$variant(_) => <$ty as NormalModel>::KIND,)+
                }
            }

            /// See [`NormalModel::label`].
            pub fn label(&self) -> String {
                match self {
                    $(Normal::$variant(m) => m.label(),)+
                }
            }

            /// The law keeps a per-contact [`NormalState`].
            pub fn has_state(&self) -> bool {
                match self {
                    $(Normal::$variant(_) => <$ty as NormalModel>::STATE,)+
                }
            }
        }

        impl NormalPairs {
            /// Run `v` with the law and its table (the dispatch, once per call).
            #[inline]
            pub fn visit<V: NormalVisitor>(&self, v: V) -> V::Output {
                match self {
                    $(NormalPairs::$variant(m, p) => v.visit(m, p),)+
                }
            }
        }
    };
}

// Laws whose module lives in `contact/normal/` (a new law goes here).
pub mod hertz;

// The registration list: one line per normal law (`Variant(module::SpecType)`).
normal_models! {
    /// JKR with hysteresis; contact forms at touch and breaks by the `detach` rule.
    Jkr(super::jkr::JkrNormal),
    /// Hertz, no adhesion; contact lives while δ > 0.
    Hertz(hertz::HertzNormal),
    /// Thornton–Ning elastic–perfectly-plastic (physics.md §6); contact lives while δ > 0.
    ThorntonNing(super::thornton_ning::TnNormal),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{Detach, HertzNormal, JkrNormal, TnNormal, TnVariant, YieldLimit};

    /// The spec enum serialises as the struct variants it replaced (JSON outputs unchanged).
    #[test]
    fn json_of_the_normal_spec_is_unchanged() {
        let json = |n: Normal| serde_json::to_string(&n).unwrap();
        assert_eq!(
            json(Normal::Jkr(JkrNormal {
                detach: Detach::Force
            })),
            r#"{"kind":"jkr","detach":"force"}"#
        );
        assert_eq!(
            json(Normal::Hertz(HertzNormal::default())),
            r#"{"kind":"hertz"}"#
        );
        assert_eq!(
            json(Normal::ThorntonNing(TnNormal {
                variant: TnVariant::Liggghts,
                yield_limit: YieldLimit::Ratio(0.03),
            })),
            r#"{"kind":"thornton_ning","variant":"liggghts","yield_limit":{"ratio":0.03}}"#
        );
    }

    /// Every registered law is reachable by its kind, and kinds are unique.
    #[test]
    fn kinds_are_unique() {
        let mut k = Normal::KINDS.to_vec();
        k.sort_unstable();
        k.dedup();
        assert_eq!(k.len(), Normal::KINDS.len());
        assert_eq!(Normal::KINDS, ["jkr", "hertz", "thornton_ning"]);
    }
}
