//! Hertz normal force without adhesion (Hertz 1882), SI units:
//! `F = (4/3) E* sqrt(R) δ^(3/2)`, `U = (8/15) E* sqrt(R) δ^(5/2)`, contact radius `a = sqrt(Rδ)`.
//!
//! Optional cohesion added to it while the spheres overlap: LIGGGHTS 3.8 `cohesion sjkr` /
//! `sjkr2` (docs/liggghts-family/SPEC.md §3), `F_coh = −k A(δ)` with k the cohesion energy
//! density (Pa) and A the lens area of the two spheres (sjkr) or `4πRδ` (sjkr2).

use super::{NormalModel, NormalResult, NormalState, SpecReader};
use crate::contact::PairParams;
use crate::material::{Material, PairProperties};
use serde::Serialize;
use std::f64::consts::PI;

/// The `hertz` normal law (scene: `normal = { kind = "hertz" }`, optionally with
/// `cohesion = "sjkr" | "sjkr2"` and `cohesion_energy_density = k` in Pa).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct HertzNormal {
    /// Cohesion added while overlapping (none: plain Hertz).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cohesion: Option<Cohesion>,
}

/// Which LIGGGHTS simplified-JKR cohesion (SPEC §3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CohesionKind {
    /// `cohesion sjkr`: A = π a_geo², the lens circle of the two geometric spheres.
    Sjkr,
    /// `cohesion sjkr2`: A = 4πRδ.
    Sjkr2,
}

/// LIGGGHTS `cohesion sjkr`/`sjkr2` (with `tangential_reduce off`: the caps of the tangential
/// slots use the Hertz force only).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cohesion {
    /// Area law.
    pub kind: CohesionKind,
    /// Cohesion energy density k (Pa): LIGGGHTS `cohesionEnergyDensity` (a stress, not γ).
    pub energy_density: f64,
}

impl Cohesion {
    /// The k (Pa) whose quasi-static pull-off force equals JKR's 3πγR (SPEC §3, dropping sjkr's
    /// δ² term): `k = (9γE*²/(2π²R))^(1/3)` for sjkr, half of it for sjkr2. γ of one surface (J/m²).
    pub fn pull_off_match(
        kind: CohesionKind,
        gamma: f64,
        effective_modulus: f64,
        reduced_radius: f64,
    ) -> f64 {
        let k = (9.0 * gamma * effective_modulus * effective_modulus
            / (2.0 * PI * PI * reduced_radius))
            .cbrt();
        match kind {
            CohesionKind::Sjkr => k,
            CohesionKind::Sjkr2 => 0.5 * k,
        }
    }
}

impl NormalModel for HertzNormal {
    type Pair = HertzPair;
    const KIND: &'static str = "hertz";
    const POTENTIAL_OF_STATE: bool = true;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "cohesion", "cohesion_energy_density"])?;
        let kind = match r.str_opt("cohesion")? {
            None | Some("none") => None,
            Some("sjkr") => Some(CohesionKind::Sjkr),
            Some("sjkr2") => Some(CohesionKind::Sjkr2),
            Some(o) => {
                return Err(r.error(
                    "cohesion",
                    format!("unknown cohesion `{o}`"),
                    "\"none\", \"sjkr\" or \"sjkr2\" (LIGGGHTS 3.8)",
                ))
            }
        };
        let valid_k = "> 0 Pa (LIGGGHTS cohesionEnergyDensity, a stress; not the surface energy)";
        let k = r.f64_in(
            "cohesion_energy_density",
            |x| x.is_finite() && x > 0.0,
            valid_k,
        )?;
        let cohesion = match (kind, k) {
            (None, None) => None,
            (Some(kind), Some(energy_density)) => Some(Cohesion {
                kind,
                energy_density,
            }),
            (Some(_), None) => {
                return Err(r.error(
                    "cohesion_energy_density",
                    "missing (required with `cohesion`)".into(),
                    valid_k,
                ))
            }
            (None, Some(_)) => {
                return Err(r.error(
                    "cohesion_energy_density",
                    "given without a cohesion model".into(),
                    "only with cohesion = \"sjkr\" or \"sjkr2\"",
                ))
            }
        };
        Ok(HertzNormal { cohesion })
    }

    fn label(&self) -> String {
        match self.cohesion {
            None => "Hertz".into(),
            Some(Cohesion {
                kind: CohesionKind::Sjkr,
                ..
            }) => "Hertz + sjkr".into(),
            Some(Cohesion {
                kind: CohesionKind::Sjkr2,
                ..
            }) => "Hertz + sjkr2".into(),
        }
    }

    fn pair(&self, props: &PairProperties, _shared: &PairParams) -> HertzPair {
        HertzPair {
            hertz: Hertz::new(props.reduced_radius, props.effective_modulus),
            cohesion: self.cohesion.map(|c| Sjkr {
                kind: c.kind,
                energy_density: c.energy_density,
                radius_i: props.radius_i,
                radius_j: props.radius_j,
            }),
        }
    }

    #[inline(always)]
    fn evaluate(
        &self,
        pair: &HertzPair,
        overlap: f64,
        _solver_u: &mut f64,
        _state: Option<&mut NormalState>,
    ) -> NormalResult {
        let h = &pair.hertz;
        let a = h.contact_radius(overlap);
        let mut nr = NormalResult {
            contact_radius: a,
            elastic_force: h.force(overlap, a),
            potential: h.potential(overlap, a),
            dissipated: 0.0,
        };
        if let Some(c) = &pair.cohesion {
            nr.elastic_force += c.force(overlap);
            nr.potential += c.potential(overlap);
        }
        nr
    }

    /// `tangential_reduce off`: the caps use the Hertz force without the cohesion.
    #[inline(always)]
    fn cap_force(&self, pair: &HertzPair, overlap: f64, nr: &NormalResult) -> f64 {
        match pair.cohesion {
            None => nr.elastic_force,
            Some(_) => pair.hertz.force(overlap, nr.contact_radius),
        }
    }

    /// U(δ, a(δ)) (+ the cohesion's), as [`NormalModel::evaluate`] sums it.
    #[inline(always)]
    fn stored_potential(&self, pair: &HertzPair, overlap: f64, _solver_u: f64) -> Option<f64> {
        let h = &pair.hertz;
        let mut u = h.potential(overlap, h.contact_radius(overlap));
        if let Some(c) = &pair.cohesion {
            u += c.potential(overlap);
        }
        Some(u)
    }

    /// Hertz has no equilibrium: the tangent stiffness at δ = 1e-3 R (the cohesion only softens).
    fn reference_stiffness(&self, pair: &HertzPair, props: &PairProperties) -> f64 {
        pair.hertz.stiffness(1e-3 * props.reduced_radius)
    }

    fn reference_radius(&self, pair: &HertzPair, props: &PairProperties) -> f64 {
        pair.hertz.contact_radius(1e-3 * props.reduced_radius)
    }

    /// With cohesion: where the Hertz repulsion balances the cohesion ([`HertzPair::equilibrium_overlap`]).
    fn equilibrium_overlap(&self, pair: &HertzPair) -> Option<f64> {
        pair.equilibrium_overlap()
    }
}

impl HertzPair {
    /// The overlap δ_eq (m) where `(4/3)E*√R δ^(3/2) = k A(δ)` (Hertz balances the cohesion;
    /// stable: the net force rises through zero there), `None` without cohesion. The cohesion
    /// wins at small δ (A ∝ δ against δ^(3/2)), Hertz at large δ; the root is bracketed in
    /// (0, r_i + r_j) and bisected to the last bit. For equal radii it is the root of a
    /// quadratic in √δ, `√δ_eq = 2πkr / (A_h + sqrt(A_h² + π²k²r))` (sjkr, A_h = (4/3)E*√R),
    /// and `√δ_eq = 4πRk/A_h` (sjkr2): see the tests.
    pub fn equilibrium_overlap(&self) -> Option<f64> {
        let c = self.cohesion?;
        let net = |d: f64| self.hertz.force(d, self.hertz.contact_radius(d)) + c.force(d);
        let (mut lo, mut hi) = (0.0_f64, c.radius_i.min(c.radius_j));
        if net(hi) <= 0.0 {
            return None;
        }
        // lo: attractive (or zero at 0), hi: repulsive; halve until the interval is one ulp
        loop {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if net(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(if -net(lo) < net(hi) { lo } else { hi })
    }
}

/// Per-pair constants of the `hertz` law: Hertz, and the cohesion if any.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HertzPair {
    pub hertz: Hertz,
    pub cohesion: Option<Sjkr>,
}

/// sjkr/sjkr2 constants of one pair type (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sjkr {
    pub kind: CohesionKind,
    /// k (Pa).
    pub energy_density: f64,
    /// Radii r_i, r_j (m).
    pub radius_i: f64,
    pub radius_j: f64,
}

impl Sjkr {
    /// Cohesive force (N, ≤ 0 = attractive) at overlap δ (m) > 0: `−k A(δ)` (sjkr.h:98-99,
    /// sjkr2.h:98), the distance r = r_i + r_j − δ.
    #[inline(always)]
    pub fn force(&self, overlap: f64) -> f64 {
        let (ri, rj) = (self.radius_i, self.radius_j);
        let area = match self.kind {
            CohesionKind::Sjkr => {
                let r = ri + rj - overlap;
                -PI / 4.0 * ((r - ri - rj) * (r + ri - rj) * (r - ri + rj) * (r + ri + rj))
                    / (r * r)
            }
            CohesionKind::Sjkr2 => 2.0 * PI * (2.0 * ri * rj / (ri + rj)) * overlap,
        };
        -self.energy_density * area
    }

    /// Cohesive potential (J, ≤ 0) `U = −k ∫₀^δ A`: SPEC §3.
    #[inline(always)]
    pub fn potential(&self, overlap: f64) -> f64 {
        let (ri, rj) = (self.radius_i, self.radius_j);
        let d = overlap;
        let k = self.energy_density;
        match self.kind {
            CohesionKind::Sjkr2 => -2.0 * PI * (ri * rj / (ri + rj)) * k * d * d,
            CohesionKind::Sjkr if ri == rj => -k * PI * (ri * d * d / 2.0 - d * d * d / 12.0),
            CohesionKind::Sjkr => {
                let s = ri + rj;
                let dd = ri - rj;
                let phi = |x: f64| -x * x * x / 3.0 + (s * s + dd * dd) * x + s * s * dd * dd / x;
                -k * PI / 4.0 * (phi(s) - phi(s - d))
            }
        }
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

    fn pair(kind: CohesionKind, k: f64, r: f64) -> HertzPair {
        HertzPair {
            hertz: Hertz::new(r / 2.0, 2.78035e10),
            cohesion: Some(Sjkr {
                kind,
                energy_density: k,
                radius_i: r,
                radius_j: r,
            }),
        }
    }

    #[test]
    fn equilibrium_overlap_solves_the_quadratic_in_root_delta() {
        // equal radii r, R = r/2, A_h = (4/3)E*sqrt(R), k = 2.864e8 Pa (pull-off match of silica)
        let (r, e, k) = (0.6e-6_f64, 2.78035e10, 2.864e8);
        let ah = 4.0 / 3.0 * e * (r / 2.0).sqrt();
        let s = 2.0 * PI * k * r / (ah + (ah * ah + PI * PI * k * k * r).sqrt());
        let d = pair(CohesionKind::Sjkr, k, r)
            .equilibrium_overlap()
            .unwrap();
        assert!((d - s * s).abs() <= 1e-12 * s * s, "{d} vs {}", s * s);
        let s2 = 4.0 * PI * (r / 2.0) * k / ah;
        let d2 = pair(CohesionKind::Sjkr2, k, r)
            .equilibrium_overlap()
            .unwrap();
        assert!(
            (d2 - s2 * s2).abs() <= 1e-12 * s2 * s2,
            "{d2} vs {}",
            s2 * s2
        );
        // the net force changes sign there
        let p = pair(CohesionKind::Sjkr, k, r);
        let net =
            |x: f64| p.hertz.force(x, p.hertz.contact_radius(x)) + p.cohesion.unwrap().force(x);
        assert!(net(0.999 * d) < 0.0 && net(1.001 * d) > 0.0);
        let plain = HertzPair {
            hertz: p.hertz,
            cohesion: None,
        };
        assert_eq!(plain.equilibrium_overlap(), None);
    }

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

    fn sjkr(kind: CohesionKind, k: f64, ri: f64, rj: f64) -> Sjkr {
        Sjkr {
            kind,
            energy_density: k,
            radius_i: ri,
            radius_j: rj,
        }
    }

    /// SPEC §3: equal spheres r0, sjkr area π(r0δ − δ²/4); sjkr2 area 4πRδ (closed forms typed
    /// here, not the module's), and the potentials are the integrals of the forces.
    #[test]
    fn sjkr_force_and_potential_against_closed_forms() {
        let (r0, k, d) = (0.6e-6, 2.86422e8, 0.3e-9);
        let c = sjkr(CohesionKind::Sjkr, k, r0, r0);
        let want = -k * std::f64::consts::PI * (r0 * d - d * d / 4.0);
        assert!(
            (c.force(d) / want - 1.0).abs() < 1e-6,
            "{} vs {want}",
            c.force(d)
        );
        let c2 = sjkr(CohesionKind::Sjkr2, k, r0, r0);
        let want2 = -k * 4.0 * std::f64::consts::PI * (r0 / 2.0) * d;
        assert!((c2.force(d) / want2 - 1.0).abs() < 1e-14);
        // unequal radii: the general Φ form of the potential differentiates to the lens force
        for c in [c, c2, sjkr(CohesionKind::Sjkr, k, 0.6e-6, 0.4e-6)] {
            let e = 1e-14;
            let num = (c.potential(d + e) - c.potential(d - e)) / (2.0 * e);
            assert!(
                (num / c.force(d) - 1.0).abs() < 1e-4,
                "{c:?}: {num} vs {}",
                c.force(d)
            );
            assert!(c.potential(1e-20).abs() < 1e-30);
        }
    }

    /// SPEC §3/§9(a): hertz + sjkr at the silica numbers (r = 0.6 µm, E = 54 GPa, ν = 0.17,
    /// k = 2.864e8 Pa): the largest tension over δ is 5.6513185883e-08 N (LIGGGHTS measured), and
    /// the dropped-δ² closed form 4B³/(27A_h²) is 3.9e-4 above it; sjkr2 (k/2) hits its closed
    /// form (16/3)π³R²k³/E*² exactly.
    #[test]
    fn hertz_sjkr_max_tension_matches_spec() {
        let pi = std::f64::consts::PI;
        let (e, nu, r0) = (54e9, 0.17f64, 0.6e-6);
        let e_star = 1.0 / (2.0 * (1.0 - nu * nu) / e);
        let r = r0 / 2.0;
        let k = 2.864e8; // the deck's value (SPEC §9 (a))
        let law = |kind, k| HertzNormal {
            cohesion: Some(Cohesion {
                kind,
                energy_density: k,
            }),
        };
        let max_tension = |n: HertzNormal| {
            let pair = HertzPair {
                hertz: Hertz::new(r, e_star),
                cohesion: n.cohesion.map(|c| sjkr(c.kind, c.energy_density, r0, r0)),
            };
            (1..200_000)
                .map(|s| {
                    -n.evaluate(&pair, s as f64 * 5e-15, &mut 0.0, None)
                        .elastic_force
                })
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let m = max_tension(law(CohesionKind::Sjkr, k));
        assert!((m / 5.6513185883e-08 - 1.0).abs() < 2e-6, "{m}");
        let b = 2.0 * pi * r * k;
        let a_h = 4.0 / 3.0 * e_star * r.sqrt();
        let closed = 4.0 * b.powi(3) / (27.0 * a_h * a_h);
        assert!(((closed - m) / m - 3.9e-4).abs() < 0.1e-4);
        let m2 = max_tension(law(CohesionKind::Sjkr2, k / 2.0));
        let closed2 = 16.0 / 3.0 * pi.powi(3) * r * r * (k / 2.0).powi(3) / (e_star * e_star);
        assert!((m2 / closed2 - 1.0).abs() < 1e-8, "{m2} vs {closed2}");
        // the pull-off match gives 3πγR (sjkr2 exactly: no δ² term)
        let k_match = Cohesion::pull_off_match(CohesionKind::Sjkr2, 0.02, e_star, r);
        let m3 = max_tension(law(CohesionKind::Sjkr2, k_match));
        assert!((m3 / (3.0 * pi * 0.02 * r) - 1.0).abs() < 1e-8);
    }

    /// Plain Hertz keeps its JSON and its cap force; the cohesion is left out of the cap.
    #[test]
    fn cohesion_is_not_in_the_cap_force() {
        let n = HertzNormal {
            cohesion: Some(Cohesion {
                kind: CohesionKind::Sjkr,
                energy_density: 1e8,
            }),
        };
        let pair = HertzPair {
            hertz: Hertz::new(0.3e-6, 2.78e10),
            cohesion: Some(sjkr(CohesionKind::Sjkr, 1e8, 0.6e-6, 0.6e-6)),
        };
        let d = 1e-9;
        let nr = n.evaluate(&pair, d, &mut 0.0, None);
        let hertz = pair.hertz.force(d, pair.hertz.contact_radius(d));
        assert_eq!(n.cap_force(&pair, d, &nr), hertz);
        assert!(nr.elastic_force < hertz);
    }
}
