//! Hertz normal force without adhesion (Hertz 1882), SI units:
//! `F = (4/3) E* sqrt(R) δ^(3/2)`, `U = (8/15) E* sqrt(R) δ^(5/2)`, contact radius `a = sqrt(Rδ)`.

use super::{NormalModel, NormalResult, NormalState, SpecReader};
use crate::contact::PairParams;
use crate::material::{Material, PairProperties};
use serde::Serialize;

/// The `hertz` normal law (scene: `normal = { kind = "hertz" }`, no parameters).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct HertzNormal;

impl NormalModel for HertzNormal {
    type Pair = Hertz;
    const KIND: &'static str = "hertz";
    const POTENTIAL_OF_STATE: bool = true;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind"])?;
        Ok(HertzNormal)
    }

    fn label(&self) -> String {
        "Hertz".into()
    }

    fn pair(&self, props: &PairProperties, _shared: &PairParams) -> Hertz {
        Hertz::new(props.reduced_radius, props.effective_modulus)
    }

    #[inline(always)]
    fn evaluate(
        &self,
        pair: &Hertz,
        overlap: f64,
        _solver_u: &mut f64,
        _state: Option<&mut NormalState>,
    ) -> NormalResult {
        let a = pair.contact_radius(overlap);
        NormalResult {
            contact_radius: a,
            elastic_force: pair.force(overlap, a),
            potential: pair.potential(overlap, a),
            dissipated: 0.0,
        }
    }

    /// U(δ, a(δ)), as [`NormalModel::evaluate`].
    #[inline(always)]
    fn stored_potential(&self, pair: &Hertz, overlap: f64, _solver_u: f64) -> Option<f64> {
        Some(pair.potential(overlap, pair.contact_radius(overlap)))
    }

    /// Hertz has no equilibrium: the tangent stiffness at δ = 1e-3 R.
    fn reference_stiffness(&self, pair: &Hertz, props: &PairProperties) -> f64 {
        pair.stiffness(1e-3 * props.reduced_radius)
    }

    fn reference_radius(&self, pair: &Hertz, props: &PairProperties) -> f64 {
        pair.contact_radius(1e-3 * props.reduced_radius)
    }
}

/// Hertz constants of one pair type.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Hertz {
    /// Reduced radius R (m).
    pub reduced_radius: f64,
    /// Effective modulus E* (Pa).
    pub effective_modulus: f64,
}

impl Hertz {
    /// Hertz contact of reduced radius R (m) and effective modulus E* (Pa).
    pub fn new(reduced_radius: f64, effective_modulus: f64) -> Self {
        Hertz {
            reduced_radius,
            effective_modulus,
        }
    }

    /// Contact radius a = sqrt(Rδ) (m); zero for δ ≤ 0.
    #[inline]
    pub fn contact_radius(&self, overlap: f64) -> f64 {
        (self.reduced_radius * overlap.max(0.0)).sqrt()
    }

    /// Force (N) from overlap δ (m) and contact radius a (m): `F = (4/3)E* a δ`.
    #[inline]
    pub fn force(&self, overlap: f64, contact_radius: f64) -> f64 {
        4.0 / 3.0 * self.effective_modulus * contact_radius * overlap.max(0.0)
    }

    /// Elastic energy (J): `U = (8/15) E* a δ²`.
    #[inline]
    pub fn potential(&self, overlap: f64, contact_radius: f64) -> f64 {
        let d = overlap.max(0.0);
        8.0 / 15.0 * self.effective_modulus * contact_radius * d * d
    }

    /// Tangent stiffness dF/dδ = 2 E* a (N/m).
    pub fn stiffness(&self, overlap: f64) -> f64 {
        2.0 * self.effective_modulus * self.contact_radius(overlap)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn force_is_gradient_of_potential() {
        let h = Hertz::new(0.3e-6, 2.78e10);
        let d = 1e-9;
        let e = 1e-15;
        let u = |x: f64| h.potential(x, h.contact_radius(x));
        let num = (u(d + e) - u(d - e)) / (2.0 * e);
        let f = h.force(d, h.contact_radius(d));
        assert!(((num - f) / f).abs() < 1e-6);
        let f_ref = 4.0 / 3.0 * 2.78e10 * (0.3e-6f64).sqrt() * d.powf(1.5);
        assert!(((f - f_ref) / f_ref).abs() < 1e-12);
        assert_eq!(h.force(-1e-9, 0.0), 0.0);
    }
}
