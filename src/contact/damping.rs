//! The damping slot (physics.md §3): one trait, [`DampingModel`], implemented once per normal
//! damping law, and the one registration list ([`damping_models!`] below) that makes a law
//! known to the scene parser, the resolved model ([`super::ResolvedModel`]: the damping ratio of
//! the time-step limit) and the force kernel. SI units.
//!
//! With the compression rate `δ̇ = −(v_i − v_j)·n_c` (positive while approaching) the damping
//! force `F_d = c δ̇` adds to the repulsive-positive normal force and opposes the motion; a law
//! gives the coefficient `c = F_d/δ̇` (kg/s) of a live contact from its contact radius and its
//! per-pair constants. It acts on every live contact, tensile part included. The empty slot
//! (`kind = "none"`, [`Damping::None`]) is compiled out of the force kernel ([`NoDamping`]).
//!
//! A law's module (for example [`viscoelastic`]) holds its spec type (the fields of its
//! `[model.damping]` table) and implements the trait on it. The force kernel is generic over
//! `D: DampingModel` and monomorphised once per registered law (the dispatch happens once per
//! force evaluation, never per contact). See `docs/adding-a-contact-model.md`.

use super::spec::SpecReader;
use super::PairParams;
use crate::material::{Material, PairProperties};
use std::fmt::Debug;

/// One normal damping law. Implemented by a law's spec type (the parameters of its
/// `[model.damping]` table, run-constant); see `docs/adding-a-contact-model.md`.
///
/// [`DampingModel::coefficient`] is called from the force kernel monomorphised for the law, once
/// per live contact and step: keep it `#[inline(always)]` and allocation free.
pub trait DampingModel: Copy + Debug + PartialEq + Send + Sync + 'static {
    /// Run-constant constants of one pair type (SI units); `()` when the law has none.
    type Pair: Copy + Debug + PartialEq + Send + Sync;
    /// The `kind` of the law in scene files.
    const KIND: &'static str;
    /// The law damps (false only for the empty slot, [`NoDamping`]: the force kernel then
    /// leaves the damping force, its booking and its coefficient out).
    const ACTIVE: bool = true;

    /// Read the spec from its `[model.damping]` table (`kind` already matched). `material` is
    /// the scene's (for parameters given in material units, such as `t_vis`).
    fn parse<R: SpecReader>(r: &R, material: &Material) -> Result<Self, R::Error>;
    /// Check the spec alone (a spec built in code: the parser already checked its ranges); the
    /// message of the `damping` slot.
    fn validate(&self) -> Result<(), String> {
        Ok(())
    }
    /// Constants of one pair type from its reduced properties.
    fn pair(&self, props: &PairProperties) -> Self::Pair;
    /// Damping coefficient `c = F_d/δ̇` (kg/s) of a live contact of contact radius a (m). The
    /// force kernel applies `F_d = c δ̇`; the time-step limit takes c at
    /// [`super::resolved::DAMPING_RADIUS_FACTOR`] × the normal law's reference radius for the
    /// damping ratio of the normal mode.
    fn coefficient(&self, pair: &Self::Pair, contact_radius: f64) -> f64;
    /// `(c_a, c_0)` with `coefficient(pair, a)` = `c_a·a + c_0` to the bit (one of the two
    /// zero), for the lane kernel (`engine::forces::lanes`); `None` (the default): the law runs
    /// on the scalar kernel only.
    #[inline(always)]
    fn lane_coefficient(&self, _pair: &Self::Pair) -> Option<(f64, f64)> {
        None
    }
}

/// The empty damping slot: no damping force, compiled out of the force kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoDamping;

impl DampingModel for NoDamping {
    type Pair = ();
    const KIND: &'static str = "none";
    const ACTIVE: bool = false;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind"])?;
        Ok(NoDamping)
    }
    fn pair(&self, _props: &PairProperties) {}
    #[inline(always)]
    fn coefficient(&self, _pair: &(), _contact_radius: f64) -> f64 {
        0.0
    }
}

/// Something run with the damping law of a resolved model and its per-pair constants
/// (pair-type table, `pairs[ti * n_types + tj]`): the one place the law is chosen.
pub trait DampingVisitor {
    /// What the visit returns.
    type Output;
    /// Run with law `model`.
    fn visit<D: DampingModel>(self, model: &D, pairs: &[D::Pair]) -> Self::Output;
}

/// Generates, from the list of registered laws, the spec enum [`Damping`] (serialised with a
/// `kind` tag; `None` is the empty slot), the resolved table [`DampingPairs`] and the one `match`
/// per operation that dispatches to the law.
macro_rules! damping_models {
    ($($(#[$doc:meta])* $variant:ident($ty:ty)),+ $(,)?) => {
        /// Normal damping law of a contact model (run-constant).
        #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
        #[serde(tag = "kind", rename_all = "snake_case")]
        pub enum Damping {
            /// No damping: the slot is empty.
            None,
            $($(#[$doc])* $variant($ty),)+
        }

        /// The damping law of a resolved model with its pair-type table.
        #[derive(Debug, Clone, PartialEq)]
        pub enum DampingPairs {
            /// The empty slot (one `()` per pair type).
            None(Vec<()>),
            $($variant($ty, Vec<<$ty as DampingModel>::Pair>),)+
        }

        impl Damping {
            /// The `kind` names (`none`, then the registered laws in registration order).
            pub const KINDS: &'static [&'static str] =
                &[NoDamping::KIND, $(<$ty as DampingModel>::KIND),+];

            /// Parse the law `kind` from its table; `None` for an unknown kind.
            pub fn parse<R: SpecReader>(
                kind: &str,
                r: &R,
                material: &Material,
            ) -> Option<Result<Damping, R::Error>> {
                if kind == NoDamping::KIND {
                    return Some(NoDamping::parse(r, material).map(|_| Damping::None));
                }
                $(if kind == <$ty as DampingModel>::KIND {
                    return Some(<$ty as DampingModel>::parse(r, material).map(Damping::$variant));
                })+
                None
            }

            /// Resolve the per-pair constants over a pair-type table.
            pub fn resolve(&self, shared: &[PairParams]) -> DampingPairs {
                match *self {
                    Damping::None => DampingPairs::None(vec![(); shared.len()]),
                    $(Damping::$variant(m) => DampingPairs::$variant(
                        m,
                        shared.iter().map(|p| m.pair(&p.props)).collect(),
                    ),)+
                }
            }

            /// See [`DampingModel::validate`].
            pub fn validate(&self) -> Result<(), String> {
                match self {
                    Damping::None => Ok(()),
                    $(Damping::$variant(m) => m.validate(),)+
                }
            }

            /// The law's `kind` in scene files.
            pub fn kind(&self) -> &'static str {
                match self {
                    Damping::None => NoDamping::KIND,
                    $(Damping::$variant(_) => <$ty as DampingModel>::KIND,)+
                }
            }
        }

        impl DampingPairs {
            /// Run `v` with the law and its table (the dispatch, once per call).
            #[inline]
            pub fn visit<V: DampingVisitor>(&self, v: V) -> V::Output {
                match self {
                    DampingPairs::None(p) => v.visit(&NoDamping, p),
                    $(DampingPairs::$variant(m, p) => v.visit(m, p),)+
                }
            }
        }
    };
}

// Laws whose module lives in `contact/damping/` (a new law goes here).
pub mod constant;
pub mod viscoelastic;

pub use constant::ConstantDamping;
pub use viscoelastic::ViscoelasticDamping;

// The registration list: one line per damping law (`Variant(module::SpecType)`).
damping_models! {
    /// `F_d = η a δ̇`, η in kg/(m·s) (Krijt et al. 2013 form).
    Viscoelastic(viscoelastic::ViscoelasticDamping),
    /// `F_d = c δ̇`, c in kg/s.
    Constant(constant::ConstantDamping),
}

impl Damping {
    /// Viscosity from the viscoelastic time T_vis (s): `η = 2 T_vis E*/ν²` (Krijt et al. 2013 form).
    pub fn eta_from_t_vis(t_vis: f64, effective_modulus: f64, poisson_ratio: f64) -> f64 {
        viscoelastic::eta_from_t_vis(t_vis, effective_modulus, poisson_ratio)
    }

    /// True when the slot is empty.
    pub fn is_none(&self) -> bool {
        matches!(self, Damping::None)
    }
}

/// The coefficient of pair type `k` at one contact radius.
struct CoefficientAt {
    k: usize,
    contact_radius: f64,
}

impl DampingVisitor for CoefficientAt {
    type Output = f64;
    fn visit<D: DampingModel>(self, model: &D, pairs: &[D::Pair]) -> f64 {
        model.coefficient(&pairs[self.k], self.contact_radius)
    }
}

impl DampingPairs {
    /// Damping coefficient `F_d/δ̇` (kg/s) of pair type `k` at contact radius a (m); 0 for the
    /// empty slot.
    pub fn coefficient(&self, k: usize, contact_radius: f64) -> f64 {
        self.visit(CoefficientAt { k, contact_radius })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spec enum serialises as the struct variants it replaced (JSON outputs unchanged).
    #[test]
    fn json_of_the_damping_spec_is_unchanged() {
        let json = |d: Damping| serde_json::to_string(&d).unwrap();
        assert_eq!(json(Damping::None), r#"{"kind":"none"}"#);
        assert_eq!(
            json(Damping::Viscoelastic(ViscoelasticDamping { eta: 24.5 })),
            r#"{"kind":"viscoelastic","eta":24.5}"#
        );
        assert_eq!(
            json(Damping::Constant(ConstantDamping { coefficient: 0.5 })),
            r#"{"kind":"constant","coefficient":0.5}"#
        );
    }

    /// Every registered law is reachable by its kind, kinds are unique and `none` comes first
    /// (the order of the "one of" message).
    #[test]
    fn kinds_are_unique() {
        let mut k = Damping::KINDS.to_vec();
        k.sort_unstable();
        k.dedup();
        assert_eq!(k.len(), Damping::KINDS.len());
        assert_eq!(Damping::KINDS, ["none", "viscoelastic", "constant"]);
        for d in [
            Damping::None,
            Damping::Viscoelastic(ViscoelasticDamping { eta: 1.0 }),
            Damping::Constant(ConstantDamping { coefficient: 1.0 }),
        ] {
            assert!(Damping::KINDS.contains(&d.kind()));
        }
    }

    #[test]
    fn damping_opposes_motion() {
        let props = PairProperties::same(&Material::SILICA);
        let d = ViscoelasticDamping { eta: 24.0 };
        let c = d.coefficient(&d.pair(&props), 1e-8);
        assert!(c * 0.1 > 0.0); // approaching: pushes apart
        assert!(c * -0.1 < 0.0); // separating: pulls together
        assert_eq!(NoDamping.coefficient(&(), 1e-8), 0.0);
    }
}
