//! The twisting slot: one trait, [`TwistingModel`], implemented once per twisting law, and the
//! one registration list ([`twisting_models!`] below) that makes a law known to the scene
//! parser, the resolved model ([`super::ResolvedModel`]: the twisting period and damping ratio
//! of the time-step limit) and the force kernel. SI units.
//!
//! A twisting law acts on the twist angle φ (rad) about n_c, one `f64` of history per contact
//! (the contact list's `twist` array), and adds the torques ∓M n_c to the pair. It belongs to a
//! tangential family ([`TwistFamily`]): the family's pass evaluates it after its own sliding and
//! rolling springs and hands it what it needs of them ([`TwistInput`]: the LAMMPS critical normal
//! force, the previous contact radius, the Mindlin coefficients). The force kernel is generic
//! over `Tw: TwistingModel` and monomorphised once per registered law (the dispatch happens once
//! per force evaluation, never per contact). See `docs/adding-a-contact-model.md`.

use super::spec::SpecReader;
use super::{ContactEnergy, ContactForces, ContactKinematics, ContactModel, PairParams};
use crate::material::{Material, PairProperties};
use std::fmt::Debug;

/// The tangential family whose pass evaluates a twisting law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TwistFamily {
    /// The Wada contact-pointer family ([`super::wada`]): after the pointer springs.
    Wada,
    /// The LAMMPS `pair granular` family ([`super::lammps_tangential`]): after `mindlin` and
    /// `rolling sds`, with their critical normal force and previous contact radius.
    Lammps,
}

/// What the family's pass hands a twisting law for one live contact (SI units).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TwistInput {
    /// Critical normal force F_n,crit (N) of the LAMMPS family (0 in the Wada family).
    pub critical_normal_force: f64,
    /// Contact radius of the previous step (m) when [`TwistingModel::NEEDS_PREVIOUS_RADIUS`]
    /// and the twist is non-zero, else the current one (LAMMPS family; 0 in the Wada family).
    pub previous_contact_radius: f64,
    /// `(k_t (Pa), γ_t (kg/s), μ_s)` of the model's Mindlin sliding slot (LAMMPS family).
    pub mindlin: Option<(f64, f64, f64)>,
}

/// One twisting law. Implemented by a law's spec type (the parameters of its
/// `[model.twisting]` table, run-constant); see `docs/adding-a-contact-model.md`.
///
/// [`TwistingModel::evaluate`] is called from the force kernel monomorphised for the law, once per
/// live contact and step: keep it `#[inline(always)]` and allocation free.
pub trait TwistingModel: Copy + Debug + PartialEq + Send + Sync + 'static {
    /// Run-constant constants of one pair type (SI units); `()` when the law has none.
    type Pair: Copy + Debug + PartialEq + Send + Sync;
    /// The `kind` of the law in scene files.
    const KIND: &'static str;
    /// The family whose pass evaluates the law.
    const FAMILY: TwistFamily;
    /// The law is evaluated by the Wada family (derived from [`TwistingModel::FAMILY`]; a plain
    /// `bool` so that the force pass compiles only that family's kernels for the law).
    const WADA_FAMILY: bool = matches!(Self::FAMILY, TwistFamily::Wada);
    /// The slot is not empty (false only for [`NoTwisting`]).
    const ACTIVE: bool = true;
    /// The stiffness follows the contact radius: the LAMMPS stiffness-change booking needs the
    /// previous contact radius while the twist is non-zero ([`TwistInput`]).
    const NEEDS_PREVIOUS_RADIUS: bool = false;
    /// The law is the Wada twisting spring with the pair's `WadaConstants`, which the lane
    /// kernel (`engine::forces::lanes`) evaluates with the scalar code's bits.
    const LANE_WADA: bool = false;
    /// The law is LAMMPS `twisting marshall` (coefficients from the mindlin slot), which the
    /// lane kernel evaluates with the scalar code's bits.
    const LANE_MARSHALL: bool = false;

    /// Read the spec from its `[model.twisting]` table (`kind` already matched).
    fn parse<R: SpecReader>(r: &R, material: &Material) -> Result<Self, R::Error>;
    /// Check the spec, alone and with the other slots (the message of the `twisting` slot).
    fn validate(&self, _model: &ContactModel) -> Result<(), String> {
        Ok(())
    }
    /// Constants of one pair type from its reduced properties and the shared constants.
    fn pair(&self, props: &PairProperties, shared: &PairParams) -> Self::Pair;
    /// Twisting stiffness k (N m/rad) of the period `2π sqrt(I/(2k))` that limits the time step,
    /// at the normal law's reference contact radius `a_ref` (m).
    fn reference_stiffness(
        &self,
        pair: &Self::Pair,
        shared: &PairParams,
        a_ref: f64,
        model: &ContactModel,
    ) -> f64;
    /// Twisting damping γ (N m s/rad) of the damping ratio `γ/(I ω)` of that mode (0: undamped).
    fn reference_damping(&self, _pair: &Self::Pair) -> f64 {
        0.0
    }
    /// One step of a live contact: advance the twist `phi` (rad; `kin.dt == 0` is the set-up
    /// evaluation, which increments no history), add the torques to `forces`, add the stored
    /// spring energy and this step's losses (`twisting`, `stiffness_change`) to `energy`.
    #[allow(clippy::too_many_arguments)]
    fn evaluate(
        &self,
        pair: &Self::Pair,
        shared: &PairParams,
        kin: &ContactKinematics,
        input: &TwistInput,
        phi: &mut f64,
        forces: &mut ContactForces,
        energy: &mut ContactEnergy,
    );
}

/// The empty twisting slot: compiled out of the force kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoTwisting;

impl TwistingModel for NoTwisting {
    type Pair = ();
    const KIND: &'static str = "none";
    const FAMILY: TwistFamily = TwistFamily::Wada;
    const ACTIVE: bool = false;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind"])?;
        Ok(NoTwisting)
    }
    fn pair(&self, _props: &PairProperties, _shared: &PairParams) {}
    fn reference_stiffness(&self, _: &(), _: &PairParams, _: f64, _: &ContactModel) -> f64 {
        f64::INFINITY
    }
    #[inline(always)]
    fn evaluate(
        &self,
        _: &(),
        _: &PairParams,
        _: &ContactKinematics,
        _: &TwistInput,
        _: &mut f64,
        _: &mut ContactForces,
        _: &mut ContactEnergy,
    ) {
    }
}

/// Something run with the twisting law of a resolved model and its per-pair constants
/// (pair-type table, `pairs[ti * n_types + tj]`): the one place the law is chosen.
pub trait TwistingVisitor {
    /// What the visit returns.
    type Output;
    /// Run with law `model` ([`NoTwisting`] for the empty slot).
    fn visit<Tw: TwistingModel>(self, model: &Tw, pairs: &[Tw::Pair]) -> Self::Output;
}

/// Generates, from the list of registered laws, the spec enum [`Twisting`] (serialised with a
/// `kind` tag; the empty slot is `None` of `ContactModel::twisting`), the resolved table
/// [`TwistingPairs`] and the one `match` per operation that dispatches to the law.
macro_rules! twisting_models {
    ($($(#[$doc:meta])* $variant:ident($ty:ty)),+ $(,)?) => {
        /// Twisting slot of a contact model (run-constant).
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
        #[serde(tag = "kind", rename_all = "snake_case")]
        pub enum Twisting {
            $($(#[$doc])* $variant($ty),)+
        }

        /// The twisting law of a resolved model with its pair-type table.
        #[derive(Debug, Clone, PartialEq)]
        pub enum TwistingPairs {
            /// The empty slot (one `()` per pair type).
            None(Vec<()>),
            $($variant($ty, Vec<<$ty as TwistingModel>::Pair>),)+
        }

        impl Twisting {
            /// The `kind` names of the slot: `none`, then the registered laws in order.
            pub const KINDS: &'static [&'static str] =
                &[NoTwisting::KIND, $(<$ty as TwistingModel>::KIND),+];

            /// Parse the slot of kind `kind` from its table (`Ok(None)`: the empty slot);
            /// `None` for an unknown kind.
            pub fn parse<R: SpecReader>(
                kind: &str,
                r: &R,
                material: &Material,
            ) -> Option<Result<Option<Twisting>, R::Error>> {
                if kind == NoTwisting::KIND {
                    return Some(NoTwisting::parse(r, material).map(|_| None));
                }
                $(if kind == <$ty as TwistingModel>::KIND {
                    return Some(
                        <$ty as TwistingModel>::parse(r, material).map(|m| Some(Twisting::$variant(m))),
                    );
                })+
                None
            }

            /// Resolve the per-pair constants of a slot over a pair-type table.
            pub fn resolve(slot: Option<Twisting>, shared: &[PairParams]) -> TwistingPairs {
                match slot {
                    None => TwistingPairs::None(vec![(); shared.len()]),
                    $(Some(Twisting::$variant(m)) => TwistingPairs::$variant(
                        m,
                        shared.iter().map(|p| m.pair(&p.props, p)).collect(),
                    ),)+
                }
            }

            /// See [`TwistingModel::validate`].
            pub fn validate(&self, model: &ContactModel) -> Result<(), String> {
                match self {
                    $(Twisting::$variant(m) => m.validate(model),)+
                }
            }

            /// The law's `kind` in scene files.
            pub fn kind(&self) -> &'static str {
                match self {
                    $(Twisting::$variant(_) => <$ty as TwistingModel>::KIND,)+
                }
            }

            /// The family whose pass evaluates the law.
            pub fn family(&self) -> TwistFamily {
                match self {
                    $(Twisting::$variant(_) => <$ty as TwistingModel>::FAMILY,)+
                }
            }
        }

        impl TwistingPairs {
            /// Run `v` with the law and its table (the dispatch, once per call).
            #[inline]
            pub fn visit<V: TwistingVisitor>(&self, v: V) -> V::Output {
                match self {
                    TwistingPairs::None(p) => v.visit(&NoTwisting, p),
                    $(TwistingPairs::$variant(m, p) => v.visit(m, p),)+
                }
            }
        }
    };
}

// Laws whose module lives in `contact/twisting/` (a new law goes here).
pub mod marshall;
pub mod sds;
pub mod wada;

pub use marshall::MarshallTwisting;
pub use sds::SdsTwisting;
pub use wada::{TwistShear, WadaTwisting};

// The registration list: one line per twisting law (`Variant(module::SpecType)`).
twisting_models! {
    /// Wada twisting, `k_t = m_t (16/3) G_t a0³`, `φ_crit = 1/(16π)`.
    Wada(wada::WadaTwisting),
    /// LAMMPS `twisting marshall` (coefficients from the mindlin slot).
    Marshall(marshall::MarshallTwisting),
    /// LAMMPS `twisting sds`.
    Sds(sds::SdsTwisting),
}

/// The twisting stiffness and damping (N m/rad, N m s/rad) of pair type `k` at reference radius
/// `a_ref` (m), for the time-step limit.
struct Reference<'a> {
    k: usize,
    shared: &'a PairParams,
    a_ref: f64,
    model: &'a ContactModel,
}

impl TwistingVisitor for Reference<'_> {
    type Output = Option<(f64, f64)>;
    fn visit<Tw: TwistingModel>(self, model: &Tw, pairs: &[Tw::Pair]) -> Self::Output {
        if !Tw::ACTIVE {
            return None;
        }
        let p = &pairs[self.k];
        Some((
            model.reference_stiffness(p, self.shared, self.a_ref, self.model),
            model.reference_damping(p),
        ))
    }
}

impl TwistingPairs {
    /// Stiffness k (N m/rad) and damping γ (N m s/rad) of the twisting mode of pair type `k`
    /// at the reference contact radius `a_ref` (m); `None` for the empty slot.
    pub fn reference(
        &self,
        k: usize,
        shared: &PairParams,
        a_ref: f64,
        model: &ContactModel,
    ) -> Option<(f64, f64)> {
        self.visit(Reference {
            k,
            shared,
            a_ref,
            model,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spec enum serialises as the struct variants it replaced (JSON outputs unchanged).
    #[test]
    fn json_of_the_twisting_spec_is_unchanged() {
        let json = |t: Twisting| serde_json::to_string(&t).unwrap();
        assert_eq!(
            json(Twisting::Wada(WadaTwisting {
                modifier: 1.0,
                shear: TwistShear::Half
            })),
            r#"{"kind":"wada","modifier":1.0,"shear":"half"}"#
        );
        assert_eq!(
            json(Twisting::Marshall(MarshallTwisting)),
            r#"{"kind":"marshall"}"#
        );
        assert_eq!(
            json(Twisting::Sds(SdsTwisting {
                stiffness: 1e-15,
                damping: 0.0,
                friction: 0.5
            })),
            r#"{"kind":"sds","stiffness":1e-15,"damping":0.0,"friction":0.5}"#
        );
    }

    /// Every registered law is reachable by its kind, kinds are unique and `none` comes first
    /// (the order of the "one of" message).
    #[test]
    fn kinds_are_unique() {
        let mut k = Twisting::KINDS.to_vec();
        k.sort_unstable();
        k.dedup();
        assert_eq!(k.len(), Twisting::KINDS.len());
        assert_eq!(Twisting::KINDS, ["none", "wada", "marshall", "sds"]);
        assert_eq!(
            Twisting::Marshall(MarshallTwisting).family(),
            TwistFamily::Lammps
        );
        const { assert!(WadaTwisting::WADA_FAMILY && !SdsTwisting::WADA_FAMILY) };
    }
}
