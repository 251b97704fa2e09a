//! Constant-coefficient normal damping `F_d = c δ̇` (physics.md §3; LAMMPS `damping velocity`
//! with η_n0 = c). SI units.

use super::super::spec::{check, non_negative, SpecReader};
use super::DampingModel;
use crate::material::{Material, PairProperties};
use serde::Serialize;

/// `[model.damping]` of `kind = "constant"`: `F_d = c δ̇`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ConstantDamping {
    /// Damping coefficient c (kg/s).
    pub coefficient: f64,
}

impl DampingModel for ConstantDamping {
    type Pair = ();
    const KIND: &'static str = "constant";

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "coefficient"])?;
        let coefficient = r.f64_req("coefficient", non_negative, ">= 0 kg/s")?;
        Ok(ConstantDamping { coefficient })
    }
    fn validate(&self) -> Result<(), String> {
        check("coefficient", self.coefficient, non_negative, ">= 0 kg/s")
    }
    fn pair(&self, _props: &PairProperties) {}
    #[inline(always)]
    fn coefficient(&self, _pair: &(), _contact_radius: f64) -> f64 {
        self.coefficient
    }
    /// 0·a + c = c (a finite).
    #[inline(always)]
    fn lane_coefficient(&self, _pair: &()) -> Option<(f64, f64)> {
        Some((0.0, self.coefficient))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_coefficient_does_not_depend_on_the_contact_radius() {
        let d = ConstantDamping { coefficient: 3e-9 };
        assert_eq!(d.coefficient(&(), 1e-8), d.coefficient(&(), 1e-6));
        assert!(ConstantDamping { coefficient: -1.0 }.validate().is_err());
    }
}
