//! The sliding slot: one trait, [`SlidingModel`] (on top of the items every sliding and rolling
//! law has, [`TangentialLaw`]), implemented once per sliding law, and the one registration list
//! ([`tangential_laws!`] below) that makes a law known to the scene parser, the model's
//! validation and history layout, the resolved model ([`super::ResolvedModel`]: the sliding
//! period and damping ratio of the time-step limit) and its family's pass. SI units.
//!
//! A sliding law belongs to a tangential family ([`super::TangentialFamily`]): the family's pass
//! evaluates it at its fixed place (Wada: the pointer springs, rolling readjusted first; LAMMPS:
//! before rolling and twisting; LIGGGHTS: before rolling). See `docs/adding-a-contact-model.md`.

use super::spec::SpecReader;
use super::tangential::{
    tangential_laws, PointerSpring, SlotInput, TangentialFamily, TangentialLaw,
};
use super::{ContactEnergy, ContactForces, ContactKinematics, ContactModel, Jkr, PairParams};
use crate::material::{Material, PairProperties};
use nalgebra::Vector3;

/// One sliding law: the items of [`TangentialLaw`] and what only the sliding slot has.
pub trait SlidingModel: TangentialLaw {
    /// LAMMPS family: the coefficients `(k_t (Pa), γ_t (kg/s), μ_s)` the law hands a twisting law
    /// that takes its coefficients from the sliding slot (`twisting marshall`);
    /// `normal_damping` (kg/s) is the contact's normal damping coefficient. Default `None`.
    fn twist_coefficients(
        &self,
        _shared: &PairParams,
        _normal_damping: f64,
    ) -> Option<(f64, f64, f64)> {
        None
    }
}

// Laws whose module lives in `contact/sliding/` (a new law goes here).
pub mod history;
pub mod mindlin;
pub mod wada;

pub use history::HistorySliding;
pub use mindlin::MindlinSliding;
pub use wada::WadaSliding;

// The registration list: one line per sliding law (`Variant(module::SpecType)`).
tangential_laws! {
    /// Sliding slot of a contact model (run-constant).
    Sliding, SlidingModel, SlidingVisitor;
    /// Wada et al. (2007) contact pointers, `k_s = m_s 8 G* a0`, `ζ_crit = (2−ν)a0/(16π)`.
    Wada(wada::WadaSliding),
    /// LAMMPS `tangential mindlin` (29 Sep 2021).
    Mindlin(mindlin::MindlinSliding),
    /// LIGGGHTS `tangential history` (3.8.0).
    History(history::HistorySliding),
}

/// The twist coefficients of [`SlidingModel::twist_coefficients`].
struct TwistCoefficientsOf<'a> {
    shared: &'a PairParams,
    normal_damping: f64,
}

impl SlidingVisitor for TwistCoefficientsOf<'_> {
    type Output = Option<(f64, f64, f64)>;
    #[inline(always)]
    fn visit<L: SlidingModel>(self, law: &L) -> Self::Output {
        law.twist_coefficients(self.shared, self.normal_damping)
    }
}

impl Sliding {
    /// See [`SlidingModel::twist_coefficients`].
    #[inline(always)]
    pub fn twist_coefficients(
        &self,
        shared: &PairParams,
        normal_damping: f64,
    ) -> Option<(f64, f64, f64)> {
        self.visit(TwistCoefficientsOf {
            shared,
            normal_damping,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spec enum serialises as the struct variants it replaced (JSON outputs unchanged).
    #[test]
    fn json_of_the_sliding_spec_is_unchanged() {
        let json = |s: Sliding| serde_json::to_string(&s).unwrap();
        assert_eq!(
            json(Sliding::Wada(WadaSliding { modifier: 2.5 })),
            r#"{"kind":"wada","modifier":2.5}"#
        );
        assert_eq!(
            json(Sliding::Mindlin(MindlinSliding {
                stiffness: None,
                damping_ratio: 0.5,
                friction: 0.3
            })),
            r#"{"kind":"mindlin","stiffness":null,"damping_ratio":0.5,"friction":0.3}"#
        );
        assert_eq!(
            json(Sliding::History(HistorySliding { friction: 0.5 })),
            r#"{"kind":"history","friction":0.5}"#
        );
    }

    /// Kinds are unique, `none` comes first (the order of the "one of" message), and each law
    /// says its family and history.
    #[test]
    fn kinds_families_and_histories() {
        let mut k = Sliding::KINDS.to_vec();
        k.sort_unstable();
        k.dedup();
        assert_eq!(k.len(), Sliding::KINDS.len());
        assert_eq!(Sliding::KINDS, ["none", "wada", "mindlin", "history"]);
        let w = Sliding::Wada(WadaSliding { modifier: 1.0 });
        let h = Sliding::History(HistorySliding { friction: 0.1 });
        assert_eq!(w.family(), TangentialFamily::Wada);
        assert_eq!(h.family(), TangentialFamily::Liggghts);
        assert!(!w.has_history() && h.has_history());
        assert_eq!(
            Sliding::kinds_of(TangentialFamily::Liggghts),
            "`history` or none"
        );
    }
}
