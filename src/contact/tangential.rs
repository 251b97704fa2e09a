//! What the sliding and rolling slots share: the trait of one law ([`TangentialLaw`], with the
//! slot traits [`super::SlidingModel`] and [`super::RollingModel`] on top), the tangential
//! family whose pass evaluates it ([`TangentialFamily`]), what that pass computes once per
//! contact and hands the law ([`SlotInput`]), the pointer spring of a Wada-family law
//! ([`PointerSpring`]) and the registration macro that the two slot lists use. SI units.
//!
//! The laws of a family are coupled, so a law does not run on its own: its family's pass calls it
//! at a fixed place, in the family's order, which is part of the recorded bits:
//! - Wada ([`super::wada`]): one pair of contact pointers for both slots; the pass readjusts the
//!   rolling spring, then the sliding one (each move leaks into the other spring). A Wada-family
//!   law is a pointer spring: it gives its stiffness and critical displacement
//!   ([`TangentialLaw::pointer_spring`], kept in [`super::WadaConstants`]); it has no
//!   `evaluate` of its own.
//! - LAMMPS ([`super::lammps_tangential`]): sliding, then rolling, then the twisting law, all
//!   with the critical normal force F_n,crit and, for the laws whose stiffness follows the contact
//!   radius ([`TangentialLaw::NEEDS_PREVIOUS_RADIUS`]), the previous contact radius.
//! - LIGGGHTS ([`super::liggghts`]): sliding, then rolling, with `|sidata.Fn|` and the current
//!   and previous LIGGGHTS tangential stiffness `k_t = 8G* sqrt(Rδ)`.
//!
//! The family passes are compiled once per slot group (`engine/forces.rs`); inside them the law
//! is a `match` on the run-constant slot enum ([`super::Sliding`], [`super::Rolling`]), as before
//! the traits: registering a law compiles no new kernel. See `docs/adding-a-contact-model.md`.

use super::spec::SpecReader;
use super::{ContactEnergy, ContactForces, ContactKinematics, ContactModel, Jkr, PairParams};
use crate::material::{Material, PairProperties};
use nalgebra::Vector3;
use std::fmt::Debug;

/// The tangential family whose pass evaluates a sliding or rolling law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TangentialFamily {
    /// Wada contact pointers ([`super::wada`]).
    Wada,
    /// LAMMPS `pair_style granular` ([`super::lammps_tangential`]).
    Lammps,
    /// LIGGGHTS `pair_style gran` ([`super::liggghts`]).
    Liggghts,
}

impl TangentialFamily {
    /// Index of the family (the const parameter of the generated family dispatch).
    pub const fn id(self) -> u8 {
        self as u8
    }
}

/// Const parameters of [`TangentialFamily`] for the generated `evaluate_in::<F>` dispatch.
pub const WADA: u8 = TangentialFamily::Wada.id();
pub const LAMMPS: u8 = TangentialFamily::Lammps.id();
pub const LIGGGHTS: u8 = TangentialFamily::Liggghts.id();

/// What the family's pass hands a sliding or rolling law for one live contact (SI units).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SlotInput {
    /// The normal force of the law's cap (N): F_n,crit of the LAMMPS family (`|F_ne + 2F_c|` or
    /// `|F_ne + F_d|`), `|sidata.Fn|` of the LIGGGHTS family.
    pub critical_normal_force: f64,
    /// LAMMPS family: the contact radius of the previous step (m) when some law of the contact
    /// [`TangentialLaw::NEEDS_PREVIOUS_RADIUS`] and has a non-zero history, else the current one.
    pub previous_contact_radius: f64,
    /// LIGGGHTS family: `k_t = 8G* sqrt(Rδ)` (N/m) at the current overlap.
    pub tangential_stiffness: f64,
    /// LIGGGHTS family: `k_t` of the previous step (N/m; the current one while both histories are
    /// zero).
    pub previous_tangential_stiffness: f64,
}

/// The spring of a Wada-family law on the contact pointers: stiffness and critical displacement
/// (sliding: k_s (N/m), ζ_crit (m); rolling: k_r (N/m), ξ_crit (m)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointerSpring {
    pub stiffness: f64,
    pub critical: f64,
}

/// One sliding or rolling law (the items both slots share). Implemented by the law's spec type
/// (the parameters of its `[model.sliding]` or `[model.rolling]` table, run-constant), together
/// with the slot's trait ([`super::SlidingModel`] or [`super::RollingModel`]); see
/// `docs/adding-a-contact-model.md`.
///
/// [`TangentialLaw::evaluate`] is called by the family's pass once per live contact and step:
/// keep it `#[inline(always)]` and allocation free.
pub trait TangentialLaw: Copy + Debug + PartialEq + Send + Sync + 'static {
    /// The `kind` of the law in scene files.
    const KIND: &'static str;
    /// The family whose pass evaluates the law.
    const FAMILY: TangentialFamily;
    /// The law keeps one `Vector3` (m or N m) of history per contact, in the slot's array of the
    /// contact list (`sliding` or `rolling`). A Wada-family law keeps the pointer pair instead
    /// (`false`).
    const HISTORY: bool;
    /// The stiffness follows the contact radius: the LAMMPS stiffness-change booking needs the
    /// previous contact radius while the history is non-zero ([`SlotInput`]).
    const NEEDS_PREVIOUS_RADIUS: bool = false;

    /// Read the spec from its table (`kind` already matched); errors name the key path.
    fn parse<R: SpecReader>(r: &R, material: &Material) -> Result<Self, R::Error>;
    /// Check the parameters of a spec built in code (the message of the slot); use
    /// [`super::spec::check`].
    fn validate(&self) -> Result<(), String> {
        Ok(())
    }
    /// Check the law with the other slots (the message of the law's slot), before the family
    /// rules (the LIGGGHTS laws run only with each other, without twisting, not on JKR).
    fn validate_with(&self, _model: &ContactModel) -> Result<(), String> {
        Ok(())
    }
    /// Wada family: the pointer spring of the law for a pair (`props`, its JKR constants `jkr`,
    /// `poisson_mean` the mean Poisson ratio of the pair). `None` for the other families.
    fn pointer_spring(
        &self,
        _props: &PairProperties,
        _jkr: &Jkr,
        _poisson_mean: f64,
    ) -> Option<PointerSpring> {
        None
    }
    /// The stiffness (N/m) of the mode that limits the time step at the normal law's reference
    /// contact radius `a_ref` (m): sliding `2π sqrt(m/(7k))`, rolling `2π sqrt(I/(2kR²))`.
    /// `None`: the law has no spring (LIGGGHTS `cdt`).
    fn reference_stiffness(&self, shared: &PairParams, a_ref: f64) -> Option<f64>;
    /// The damping of that mode: sliding c (kg/s, of the damping ratio `c/(2(m/7)ω)`), rolling γ
    /// (N s/m, of `γR²/(Iω)`); `normal_damping` (kg/s) is the normal law's coefficient at the
    /// damping reference radius. Default 0 (undamped).
    fn reference_damping(&self, _shared: &PairParams, _normal_damping: f64) -> f64 {
        0.0
    }
    /// One step of a live contact (LAMMPS and LIGGGHTS families; the Wada pass evaluates the
    /// pointer springs itself): advance `history` (`Some` exactly when [`TangentialLaw::HISTORY`];
    /// `kin.dt == 0` is the set-up evaluation, which increments nothing), add the forces and
    /// torques, add the stored energy and this step's losses to `energy`.
    #[inline(always)]
    fn evaluate(
        &self,
        _shared: &PairParams,
        _kin: &ContactKinematics,
        _input: &SlotInput,
        _history: Option<&mut Vector3<f64>>,
        _forces: &mut ContactForces,
        _energy: &mut ContactEnergy,
    ) {
    }
}

/// Generates, from the list of registered laws of a slot, its spec enum (serialised with a
/// `kind` tag; the empty slot is `None` of the model's `Option`) and the one `match` per
/// operation that dispatches to the law; `$visitor` is the slot's visitor trait (its laws with
/// the slot trait `$model`), for the operations of one slot only.
macro_rules! tangential_laws {
    (
        $(#[$enum_doc:meta])* $name:ident, $model:ident, $visitor:ident;
        $($(#[$doc:meta])* $variant:ident($ty:ty)),+ $(,)?
    ) => {
        $(#[$enum_doc])*
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
        #[serde(tag = "kind", rename_all = "snake_case")]
        pub enum $name {
            $($(#[$doc])* $variant($ty),)+
        }

        /// Something run with the law of the slot (the one generic dispatch on it).
        pub trait $visitor {
            /// What the visit returns.
            type Output;
            /// Run with law `law`.
            fn visit<L: $model>(self, law: &L) -> Self::Output;
        }

        impl $name {
            /// The `kind` names of the slot: `none`, then the registered laws in order.
            pub const KINDS: &'static [&'static str] =
                &["none", $(<$ty as TangentialLaw>::KIND),+];

            /// The registered laws' kinds with their families, in order.
            pub const FAMILIES: &'static [(&'static str, TangentialFamily)] =
                &[$((<$ty as TangentialLaw>::KIND, <$ty as TangentialLaw>::FAMILY)),+];

            /// Parse the slot of kind `kind` from its table (`Ok(None)`: the empty slot);
            /// `None` for an unknown kind.
            pub fn parse<R: SpecReader>(
                kind: &str,
                r: &R,
                material: &Material,
            ) -> Option<Result<Option<$name>, R::Error>> {
                if kind == "none" {
                    return Some(r.known(&["kind"]).map(|_| None));
                }
                $(if kind == <$ty as TangentialLaw>::KIND {
                    return Some(
                        <$ty as TangentialLaw>::parse(r, material).map(|m| Some($name::$variant(m))),
                    );
                })+
                None
            }

            /// Run `v` with the law (the dispatch, once per call).
            #[inline(always)]
            pub fn visit<V: $visitor>(&self, v: V) -> V::Output {
                match self {
                    $($name::$variant(m) => v.visit(m),)+
                }
            }

            /// The law's `kind` in scene files.
            pub fn kind(&self) -> &'static str {
                match self {
                    $($name::$variant(_) => <$ty as TangentialLaw>::KIND,)+
                }
            }

            /// The family whose pass evaluates the law.
            #[inline(always)]
            pub fn family(&self) -> TangentialFamily {
                match self {
                    $($name::$variant(_) => <$ty as TangentialLaw>::FAMILY,)+
                }
            }

            /// See [`TangentialLaw::HISTORY`].
            pub fn has_history(&self) -> bool {
                match self {
                    $($name::$variant(_) => <$ty as TangentialLaw>::HISTORY,)+
                }
            }

            /// See [`TangentialLaw::NEEDS_PREVIOUS_RADIUS`].
            #[inline(always)]
            pub fn needs_previous_radius(&self) -> bool {
                match self {
                    $($name::$variant(_) => <$ty as TangentialLaw>::NEEDS_PREVIOUS_RADIUS,)+
                }
            }

            /// See [`TangentialLaw::validate`].
            pub fn validate(&self) -> Result<(), String> {
                match self {
                    $($name::$variant(m) => m.validate(),)+
                }
            }

            /// See [`TangentialLaw::validate_with`].
            pub fn validate_with(&self, model: &ContactModel) -> Result<(), String> {
                match self {
                    $($name::$variant(m) => m.validate_with(model),)+
                }
            }

            /// See [`TangentialLaw::pointer_spring`].
            pub fn pointer_spring(
                &self,
                props: &PairProperties,
                jkr: &Jkr,
                poisson_mean: f64,
            ) -> Option<PointerSpring> {
                match self {
                    $($name::$variant(m) => m.pointer_spring(props, jkr, poisson_mean),)+
                }
            }

            /// See [`TangentialLaw::reference_stiffness`].
            pub fn reference_stiffness(&self, shared: &PairParams, a_ref: f64) -> Option<f64> {
                match self {
                    $($name::$variant(m) => m.reference_stiffness(shared, a_ref),)+
                }
            }

            /// See [`TangentialLaw::reference_damping`].
            pub fn reference_damping(&self, shared: &PairParams, normal_damping: f64) -> f64 {
                match self {
                    $($name::$variant(m) => m.reference_damping(shared, normal_damping),)+
                }
            }

            /// One step of the law in the pass of family `F` ([`TangentialFamily::id`]): the laws
            /// of the other families are not compiled into that pass (constant branches).
            #[inline(always)]
            #[allow(clippy::too_many_arguments)]
            pub fn evaluate_in<const F: u8>(
                &self,
                shared: &PairParams,
                kin: &ContactKinematics,
                input: &SlotInput,
                history: Option<&mut Vector3<f64>>,
                forces: &mut ContactForces,
                energy: &mut ContactEnergy,
            ) {
                match self {
                    $($name::$variant(m) => {
                        if <$ty as TangentialLaw>::FAMILY.id() == F {
                            m.evaluate(shared, kin, input, history, forces, energy)
                        }
                    })+
                }
            }

            /// The kinds of family `family`, as "`a`, `b` or none" (messages of the family rules).
            pub fn kinds_of(family: TangentialFamily) -> String {
                let k: Vec<String> = Self::FAMILIES
                    .iter()
                    .filter(|(_, f)| *f == family)
                    .map(|(k, _)| format!("`{k}`"))
                    .collect();
                format!("{} or none", k.join(", "))
            }
        }
    };
}

pub(crate) use tangential_laws;
