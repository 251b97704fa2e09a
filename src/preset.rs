//! Model presets: a material plus a filled contact model, every value overridable in a scene.

use crate::contact::{
    ContactModel, Damping, Detach, JkrNormal, MarshallTwisting, MindlinSliding, Normal, Rolling,
    SdsRolling, Sliding, TwistShear, Twisting, ViscoelasticDamping, WadaRolling, WadaSliding,
    WadaTwisting,
};
use crate::material::{Material, PairProperties};

/// A named material + contact model. The model's derived values (η from T_vis, k_roll from
/// F_c) are computed from the material in use, so a scene that overrides a material field gets
/// a consistent model.
#[derive(Debug, Clone, Copy)]
pub struct Preset {
    pub name: &'static str,
    pub material: Material,
    build: fn(&Material) -> ContactModel,
}

impl Preset {
    /// The preset's model for a (possibly overridden) material.
    pub fn model_for(&self, material: &Material) -> ContactModel {
        (self.build)(material)
    }

    /// The preset's model for its own material.
    pub fn model(&self) -> ContactModel {
        self.model_for(&self.material)
    }
}

/// Names of the model presets.
pub const NAMES: &[&str] = &["seizinger_silicate", "lammps_silica"];

/// Look a preset up by name.
pub fn by_name(name: &str) -> Option<Preset> {
    match name {
        "seizinger_silicate" => Some(seizinger_silicate()),
        "lammps_silica" => Some(lammps_silica()),
        _ => None,
    }
}

/// Wada/Seizinger model as shipped with the public code of Seizinger, Speith & Kley (2012):
/// silica, `detach = displacement`, modifiers m_r = 8, m_s = 2.5, m_t = 1 (k_t with G*), and
/// viscoelastic damping with T_vis = 1.25e-11 s (η = 2 T_vis E*/ν²). The value of T_vis is the
/// one the public code ships; its attribution to a specific paper is unconfirmed.
pub fn seizinger_silicate() -> Preset {
    Preset {
        name: "seizinger_silicate",
        material: Material::SILICA,
        build: seizinger_model,
    }
}

fn seizinger_model(material: &Material) -> ContactModel {
    let p = PairProperties::same(material);
    ContactModel {
        normal: Normal::Jkr(JkrNormal {
            detach: Detach::Displacement,
        }),
        damping: Damping::Viscoelastic(ViscoelasticDamping {
            eta: Damping::eta_from_t_vis(1.25e-11, p.effective_modulus, material.poisson_ratio),
        }),
        sliding: Some(Sliding::Wada(WadaSliding { modifier: 2.5 })),
        rolling: Some(Rolling::Wada(WadaRolling { modifier: 8.0 })),
        twisting: Some(Twisting::Wada(WadaTwisting {
            modifier: 1.0,
            shear: TwistShear::Reduced,
        })),
    }
}

/// The LAMMPS-compatible model of the reference decks: JKR with `detach = force`, no damping,
/// `tangential mindlin NULL 0.0 0.5`, `rolling sds` with the Dominik–Tielens stiffness
/// k_roll = 4F_c/R and μ_roll = 2ξ_crit/R (ξ_crit of the material), `twisting marshall`.
pub fn lammps_silica() -> Preset {
    Preset {
        name: "lammps_silica",
        material: Material::SILICA,
        build: lammps_model,
    }
}

fn lammps_model(material: &Material) -> ContactModel {
    let p = PairProperties::same(material);
    let fc = 3.0 * std::f64::consts::PI * p.surface_energy * p.reduced_radius;
    ContactModel {
        normal: Normal::Jkr(JkrNormal {
            detach: Detach::Force,
        }),
        damping: Damping::None,
        sliding: Some(Sliding::Mindlin(MindlinSliding {
            stiffness: None,
            damping_ratio: 0.0,
            friction: 0.5,
        })),
        rolling: Some(Rolling::Sds(SdsRolling {
            stiffness: 4.0 * fc / p.reduced_radius,
            damping: 0.0,
            friction: 2.0 * material.critical_rolling / p.reduced_radius,
        })),
        twisting: Some(Twisting::Marshall(MarshallTwisting)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seizinger_values() {
        let m = seizinger_silicate().model();
        match m.damping {
            Damping::Viscoelastic(ViscoelasticDamping { eta }) => {
                assert!((eta - 24.05).abs() < 0.01)
            }
            _ => panic!("damping"),
        }
        assert_eq!(
            m.rolling,
            Some(Rolling::Wada(WadaRolling { modifier: 8.0 }))
        );
        assert_eq!(
            m.sliding,
            Some(Sliding::Wada(WadaSliding { modifier: 2.5 }))
        );
        assert!(m.validate().is_ok());
        // derived values follow the material
        let mut soft = Material::SILICA;
        soft.youngs_modulus *= 0.5;
        match seizinger_silicate().model_for(&soft).damping {
            Damping::Viscoelastic(ViscoelasticDamping { eta }) => {
                assert!((eta - 24.05 / 2.0).abs() < 0.01)
            }
            _ => panic!("damping"),
        }
        match lammps_silica().model().rolling {
            Some(Rolling::Sds(SdsRolling {
                stiffness,
                friction,
                ..
            })) => {
                assert!((stiffness - 0.754).abs() < 1e-3);
                assert!((friction - 2.0 * 2e-9 / 0.3e-6).abs() < 1e-12);
            }
            _ => panic!("rolling"),
        }
    }
}
