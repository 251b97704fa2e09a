//! Materials (SI units) and pair mixing of the reduced quantities.
//!
//! Reduced quantities after Dominik & Tielens (1997) and Wada et al. (2007):
//! `R = r_i r_j/(r_i + r_j)`, `1/E* = (1-ν_i²)/E_i + (1-ν_j²)/E_j`, `G = E/(2(1+ν))`,
//! `1/G* = (2-ν_i)/G_i + (2-ν_j)/G_j`, `m* = m_i m_j/(m_i + m_j)`.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Bulk and surface properties of one monomer material. All fields SI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Material {
    /// Monomer radius r (m).
    pub radius: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Surface energy of ONE surface γ (J/m²). LIGGGHTS `surfaceEnergy` is 2γ.
    pub surface_energy: f64,
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Poisson ratio ν (dimensionless).
    pub poisson_ratio: f64,
    /// Critical rolling displacement ξ_crit (m).
    pub critical_rolling: f64,
}

impl Material {
    /// Silica as used by Seizinger et al. (2012) and Schräpler et al. (2012).
    pub const SILICA: Material = Material {
        radius: 0.6e-6,
        density: 2650.0,
        surface_energy: 0.020,
        youngs_modulus: 54e9,
        poisson_ratio: 0.17,
        critical_rolling: 2e-9,
    };

    /// Names of the built-in presets.
    pub const PRESETS: &'static [&'static str] = &["silica"];

    /// Look a preset up by name.
    pub fn preset(name: &str) -> Option<Material> {
        match name {
            "silica" => Some(Material::SILICA),
            _ => None,
        }
    }

    /// Shear modulus G = E/(2(1+ν)) (Pa).
    pub fn shear_modulus(&self) -> f64 {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Mass of a monomer of radius `r` (kg).
    pub fn mass_of(&self, r: f64) -> f64 {
        4.0 / 3.0 * PI * r * r * r * self.density
    }

    /// Moment of inertia of a solid sphere of radius `r`, I = (2/5) m r² (kg m²).
    pub fn inertia_of(&self, r: f64) -> f64 {
        0.4 * self.mass_of(r) * r * r
    }

    /// Check every field is finite and in its physical range ([`Material::check_field`]);
    /// returns (field, valid range) of the first bad one.
    pub fn validate(&self) -> Result<(), (&'static str, &'static str)> {
        for (field, value) in [
            ("radius", self.radius),
            ("density", self.density),
            ("surface_energy", self.surface_energy),
            ("youngs_modulus", self.youngs_modulus),
            ("poisson_ratio", self.poisson_ratio),
            ("critical_rolling", self.critical_rolling),
        ] {
            Material::check_field(field, value).map_err(|valid| (field, valid))?;
        }
        Ok(())
    }

    /// Check one field against its physical range; `Err` holds the valid range as text.
    ///
    /// The ranges bound what the contact models are meant for (not what silica has): monomers
    /// from 1 nm to 1 cm, densities from 1 kg/m³ (aerogel-like) to 1e5 kg/m³ (above osmium,
    /// 22 590), Young's moduli from 1 kPa (soft gels) to 10 TPa (above diamond, 1.2 TPa),
    /// surface energies of one surface up to 10 J/m² (metals are 1–3 J/m²), ξ_crit up to the
    /// monomer scale (1 mm). Unknown field names are accepted.
    pub fn check_field(field: &str, v: f64) -> Result<(), &'static str> {
        let within = |lo: f64, hi: f64| v.is_finite() && v >= lo && v <= hi;
        let (ok, valid) = match field {
            "radius" => (
                within(1e-9, 1e-2),
                "1e-9 m <= r <= 1e-2 m (nanometre to centimetre monomers)",
            ),
            "density" => (within(1.0, 1e5), "1 <= rho <= 1e5 kg/m^3"),
            "surface_energy" => (within(0.0, 10.0), "0 <= gamma <= 10 J/m^2 (one surface)"),
            "youngs_modulus" => (within(1e3, 1e13), "1e3 Pa <= E <= 1e13 Pa"),
            "poisson_ratio" => (v.is_finite() && v > -1.0 && v < 0.5, "-1 < nu < 0.5"),
            "critical_rolling" => (
                v.is_finite() && v > 0.0 && v <= 1e-3,
                "0 < xi_crit <= 1e-3 m",
            ),
            _ => (true, ""),
        };
        if ok {
            Ok(())
        } else {
            Err(valid)
        }
    }

    /// Longitudinal bar sound speed `sqrt(E/ρ)` (m/s).
    pub fn sound_speed(&self) -> f64 {
        (self.youngs_modulus / self.density).sqrt()
    }

    /// Largest accepted speed of a body or monomer (m/s): [`MAX_SPEED_FRACTION`] of the sound
    /// speed. The contact laws (Hertz, JKR, Thornton–Ning) are quasi-static, valid only for
    /// impact speeds far below the elastic wave speed (Johnson, *Contact Mechanics*, 1985,
    /// §11.4); 0.1 sqrt(E/ρ) is 451 m/s for silica.
    pub fn max_speed(&self) -> f64 {
        MAX_SPEED_FRACTION * self.sound_speed()
    }

    /// Check a speed (m/s) against [`Material::max_speed`]; `Err` holds the valid range.
    pub fn check_speed(&self, speed: f64) -> Result<(), String> {
        if speed.is_finite() && speed <= self.max_speed() {
            Ok(())
        } else {
            Err(format!(
                "|v| <= {:.4e} m/s ({MAX_SPEED_FRACTION} of the sound speed sqrt(E/rho) = {:.4e} m/s: the contact laws are quasi-static)",
                self.max_speed(),
                self.sound_speed()
            ))
        }
    }
}

/// Fraction of the sound speed `sqrt(E/ρ)` above which a speed is refused ([`Material::max_speed`]).
pub const MAX_SPEED_FRACTION: f64 = 0.1;

/// Reduced quantities of a pair of monomers (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairProperties {
    /// Reduced radius R (m).
    pub reduced_radius: f64,
    /// Effective Young's modulus E* (Pa).
    pub effective_modulus: f64,
    /// Effective shear modulus G* (Pa).
    pub effective_shear_modulus: f64,
    /// Reduced mass m* (kg).
    pub reduced_mass: f64,
    /// Surface energy of one surface γ (J/m²); geometric mean for unlike materials.
    pub surface_energy: f64,
    /// Critical rolling displacement ξ_crit (m); arithmetic mean for unlike materials.
    pub critical_rolling: f64,
    /// Radii of the two monomers (m).
    pub radius_i: f64,
    pub radius_j: f64,
    /// Shear moduli G of the two materials (Pa), for the `half`/`full` twisting options.
    pub shear_modulus_mean: f64,
}

impl PairProperties {
    /// Mix two monomers (material and radius each).
    pub fn mix(mi: &Material, ri: f64, mj: &Material, rj: f64) -> Self {
        let inv_e = (1.0 - mi.poisson_ratio * mi.poisson_ratio) / mi.youngs_modulus
            + (1.0 - mj.poisson_ratio * mj.poisson_ratio) / mj.youngs_modulus;
        let gi = mi.shear_modulus();
        let gj = mj.shear_modulus();
        let inv_g = (2.0 - mi.poisson_ratio) / gi + (2.0 - mj.poisson_ratio) / gj;
        let m_i = mi.mass_of(ri);
        let m_j = mj.mass_of(rj);
        PairProperties {
            reduced_radius: ri * rj / (ri + rj),
            effective_modulus: 1.0 / inv_e,
            effective_shear_modulus: 1.0 / inv_g,
            reduced_mass: m_i * m_j / (m_i + m_j),
            surface_energy: (mi.surface_energy * mj.surface_energy).sqrt(),
            critical_rolling: 0.5 * (mi.critical_rolling + mj.critical_rolling),
            radius_i: ri,
            radius_j: rj,
            shear_modulus_mean: 0.5 * (gi + gj),
        }
    }

    /// Two identical monomers of one material.
    pub fn same(m: &Material) -> Self {
        Self::mix(m, m.radius, m, m.radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn silica_reduced_quantities() {
        let p = PairProperties::same(&Material::SILICA);
        assert!((p.reduced_radius - 0.3e-6).abs() < 1e-18);
        // E* = E / (2 (1 - nu^2))
        let e_star = 54e9 / (2.0 * (1.0 - 0.17f64 * 0.17));
        assert!((p.effective_modulus / e_star - 1.0).abs() < 1e-14);
        // G* = G / (2 (2 - nu))
        let g = 54e9 / 2.34;
        assert!((p.effective_shear_modulus / (g / (2.0 * 1.83)) - 1.0).abs() < 1e-14);
        let m = Material::SILICA.mass_of(0.6e-6);
        assert!((p.reduced_mass / (0.5 * m) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn validation_names_field() {
        let mut m = Material::SILICA;
        m.poisson_ratio = 0.7;
        assert_eq!(m.validate().unwrap_err().0, "poisson_ratio");
        m = Material::SILICA;
        m.radius = f64::NAN;
        assert_eq!(m.validate().unwrap_err().0, "radius");
    }
}
