//! The rolling slot: one trait, [`RollingModel`] (on top of the items every sliding and rolling
//! law has, [`TangentialLaw`]), implemented once per rolling law, and the one registration list
//! ([`tangential_laws!`] below) that makes a law known to the scene parser, the model's
//! validation and history layout, the resolved model ([`super::ResolvedModel`]: the rolling
//! period and damping ratio of the time-step limit) and its family's pass. SI units.
//!
//! A rolling law belongs to a tangential family ([`super::TangentialFamily`]): the family's pass
//! evaluates it at its fixed place (Wada: the pointer springs, rolling readjusted before sliding;
//! LAMMPS: after sliding, before twisting; LIGGGHTS: after sliding). See
//! `docs/adding-a-contact-model.md`.

use super::spec::SpecReader;
use super::tangential::{
    tangential_laws, PointerSpring, SlotInput, TangentialFamily, TangentialLaw,
};
use super::{ContactEnergy, ContactForces, ContactKinematics, ContactModel, Jkr, PairParams};
use crate::material::{Material, PairProperties};
use nalgebra::Vector3;

/// One rolling law: the items of [`TangentialLaw`] (the rolling slot has no others yet).
pub trait RollingModel: TangentialLaw {}

// Laws whose module lives in `contact/rolling/` (a new law goes here).
pub mod cdt;
pub mod epsd2;
pub mod sds;
pub mod wada;

pub use cdt::CdtRolling;
pub use epsd2::Epsd2Rolling;
pub use sds::SdsRolling;
pub use wada::WadaRolling;

// The registration list: one line per rolling law (`Variant(module::SpecType)`).
tangential_laws! {
    /// Rolling slot of a contact model (run-constant).
    Rolling, RollingModel, RollingVisitor;
    /// Wada pointers, `k_r = m_r 4F_c/R`, ξ_crit from the material.
    Wada(wada::WadaRolling),
    /// LAMMPS `rolling sds`.
    Sds(sds::SdsRolling),
    /// LIGGGHTS `rolling_friction epsd2` (3.8.0).
    Epsd2(epsd2::Epsd2Rolling),
    /// LIGGGHTS `rolling_friction cdt` (3.8.0); Hertz normal only.
    Cdt(cdt::CdtRolling),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spec enum serialises as the struct variants it replaced (JSON outputs unchanged).
    #[test]
    fn json_of_the_rolling_spec_is_unchanged() {
        let json = |r: Rolling| serde_json::to_string(&r).unwrap();
        assert_eq!(
            json(Rolling::Wada(WadaRolling { modifier: 8.0 })),
            r#"{"kind":"wada","modifier":8.0}"#
        );
        assert_eq!(
            json(Rolling::Sds(SdsRolling {
                stiffness: 1.0,
                damping: 0.0,
                friction: 0.1
            })),
            r#"{"kind":"sds","stiffness":1.0,"damping":0.0,"friction":0.1}"#
        );
        assert_eq!(
            json(Rolling::Epsd2(Epsd2Rolling { friction: 0.2 })),
            r#"{"kind":"epsd2","friction":0.2}"#
        );
        assert_eq!(
            json(Rolling::Cdt(CdtRolling { friction: 0.2 })),
            r#"{"kind":"cdt","friction":0.2}"#
        );
    }

    /// Kinds are unique, `none` comes first, and each law says its family and history.
    #[test]
    fn kinds_families_and_histories() {
        let mut k = Rolling::KINDS.to_vec();
        k.sort_unstable();
        k.dedup();
        assert_eq!(k.len(), Rolling::KINDS.len());
        assert_eq!(Rolling::KINDS, ["none", "wada", "sds", "epsd2", "cdt"]);
        let families: Vec<_> = Rolling::FAMILIES.iter().map(|(_, f)| *f).collect();
        use TangentialFamily::*;
        assert_eq!(families, [Wada, Lammps, Liggghts, Liggghts]);
        let cdt = Rolling::Cdt(CdtRolling { friction: 0.1 });
        let sds = Rolling::Sds(SdsRolling {
            stiffness: 1.0,
            damping: 0.0,
            friction: 0.1,
        });
        assert!(!cdt.has_history() && sds.has_history());
        assert_eq!(Rolling::kinds_of(Liggghts), "`epsd2`, `cdt` or none");
    }
}
