//! The resolved contact model: built once from (materials, particle types, model spec), it
//! holds the per-pair constants of every slot and answers what the rest of the code needs to
//! know about the model without building a system: oscillation periods, the time-step limit,
//! the break distance and the neighbour skin (as LAMMPS's `GranularModel` with its sub-models).
//! SI units.

use super::damping::DampingPairs;
use super::normal::{NormalModel, NormalPairs, NormalVisitor};
use super::twisting::{Twisting, TwistingPairs};
use super::{ContactModel, HistoryLayout, PairParams};
use crate::material::{Material, PairProperties};
use serde::Serialize;
use std::f64::consts::PI;

/// Fraction of the fastest oscillation period above which a time step is refused.
/// Velocity Verlet is stable for ω dt < 2 (dt < T/π); 1/8 (ω dt ≈ 0.79) leaves room for the
/// stiffening of JKR contacts under compression (a grows ~3× at 10 m/s for silica).
pub const DT_LIMIT_FRACTION: f64 = 0.125;

/// Contact radius, in units of the reference radius a_ref (a0 for JKR), at which a viscoelastic
/// damping coefficient `c = η a` enters the stability limit: the same 3× growth of a under
/// compression that [`DT_LIMIT_FRACTION`] leaves room for in the stiffness.
pub const DAMPING_RADIUS_FACTOR: f64 = 3.0;

/// A particle type: one radius of one material (like a LAMMPS atom type).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleType {
    /// Radius r (m).
    pub radius: f64,
    /// Index into the materials of the model.
    pub material: usize,
}

/// Oscillation periods of one pair type (s); `None` for effects not in the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Periods {
    /// Normal oscillation, `2π sqrt(m*/k_n)`, k_n the normal law's reference stiffness
    /// (JKR: (6/5)E*a0 at the equilibrium).
    pub normal: f64,
    /// Sliding, `2π sqrt(m/(7k_s))`, k_s the sliding law's reference stiffness
    /// ([`super::TangentialLaw::reference_stiffness`]: Wada k_s with its modifier, mindlin k_t a_ref).
    pub sliding: Option<f64>,
    /// Rolling (counter-rotation of the pair), `2π sqrt(I/(2 k_r R²))`, k_r the rolling law's.
    pub rolling: Option<f64>,
    /// Twisting (counter-rotation about n_c), `2π sqrt(I/(2 k_t))`.
    pub twisting: Option<f64>,
}

impl Periods {
    /// The fastest period (s).
    pub fn fastest(&self) -> f64 {
        [Some(self.normal), self.sliding, self.rolling, self.twisting]
            .iter()
            .flatten()
            .cloned()
            .fold(f64::INFINITY, f64::min)
    }
}

/// Damping ratios ζ = c/(2 m_eff ω) of the modes of [`Periods`] (0 for an undamped mode), with
/// m_eff and ω = 2π/T of the same mode: normal m*, sliding m/7, rolling and twisting I/2 (the
/// rolling damping γ_roll acts on a lever arm R, c = γ_roll R²). The normal coefficient is the
/// model's damping at the contact radius [`DAMPING_RADIUS_FACTOR`] × a_ref (viscoelastic
/// `c = η a`; constant `c`); the Mindlin tangential damping is x_γ,t times it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DampingRatios {
    pub normal: f64,
    pub sliding: f64,
    pub rolling: f64,
    pub twisting: f64,
}

/// Factor by which damping shortens the stable step of velocity Verlet (central difference):
/// `Δt_crit = (2/ω)(sqrt(1 + ζ²) − ζ)` (Belytschko, Liu & Moran, *Nonlinear Finite Elements for
/// Continua and Structures*, 2000, §6.2.4), i.e. `sqrt(1 + ζ²) − ζ`, written as
/// `1/(sqrt(1 + ζ²) + ζ)` (no cancellation at large ζ, where it tends to 1/(2ζ): Δt < 2m/c, the
/// relaxation time of the damper). Exactly 1 for ζ = 0.
pub fn damped_step_factor(zeta: f64) -> f64 {
    if zeta > 0.0 {
        1.0 / ((1.0 + zeta * zeta).sqrt() + zeta)
    } else {
        1.0
    }
}

/// The mode that limits the time step of a model.
#[derive(Debug, Clone, PartialEq)]
pub struct StepLimit {
    /// Limiting period (s): the fastest period times its damping factor
    /// `T (sqrt(1 + ζ²) − ζ)` ([`damped_step_factor`]); the undamped fastest period when no
    /// mode is damped.
    pub period: f64,
    /// Largest accepted time step `DT_LIMIT_FRACTION × period` (s).
    pub dt: f64,
    /// Which mode and why, for error messages.
    pub reason: String,
}

/// A contact model resolved over the particle types of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedModel {
    /// The model spec.
    pub spec: ContactModel,
    /// Materials (indexed by [`ParticleType::material`]).
    pub materials: Vec<Material>,
    /// Particle types.
    pub types: Vec<ParticleType>,
    /// Pair-type table of the shared constants, `pairs[ti * n_types + tj]`.
    pub pairs: Vec<PairParams>,
    /// The normal law and its pair-type table (same indexing).
    pub normal: NormalPairs,
    /// The damping law and its pair-type table (same indexing).
    pub damping: DampingPairs,
    /// The twisting law (or the empty slot) and its pair-type table (same indexing).
    pub twisting: TwistingPairs,
}

/// Per-pair-type normal quantities (reference stiffness and radius, break distance, ...).
struct NormalOf<'a, F> {
    k: usize,
    props: &'a PairProperties,
    f: F,
}

/// What [`NormalOf`] asks of the law at one pair type.
#[derive(Clone, Copy)]
enum NormalQuery {
    ReferenceStiffness,
    ReferenceRadius,
    BreakDistance,
    PullOffForce,
}

impl NormalVisitor for NormalOf<'_, NormalQuery> {
    type Output = f64;
    fn visit<N: NormalModel>(self, model: &N, pairs: &[N::Pair]) -> f64 {
        let p = &pairs[self.k];
        match self.f {
            NormalQuery::ReferenceStiffness => model.reference_stiffness(p, self.props),
            NormalQuery::ReferenceRadius => model.reference_radius(p, self.props),
            NormalQuery::BreakDistance => model.break_distance(p),
            NormalQuery::PullOffForce => model.pull_off_force(p),
        }
    }
}

/// The force-free overlap of one pair type.
struct EquilibriumOverlap(usize);

impl NormalVisitor for EquilibriumOverlap {
    type Output = Option<f64>;
    fn visit<N: NormalModel>(self, model: &N, pairs: &[N::Pair]) -> Option<f64> {
        model.equilibrium_overlap(&pairs[self.0])
    }
}

/// The overlap scale of one pair type.
struct OverlapScale<'a> {
    k: usize,
    shared: &'a PairParams,
}

impl NormalVisitor for OverlapScale<'_> {
    type Output = (f64, &'static str);
    fn visit<N: NormalModel>(self, model: &N, pairs: &[N::Pair]) -> Self::Output {
        model.overlap_scale(&pairs[self.k], self.shared)
    }
}

/// The first per-pair check of the law that fails.
struct CheckPairs;

impl NormalVisitor for CheckPairs {
    type Output = Result<(), String>;
    fn visit<N: NormalModel>(self, model: &N, pairs: &[N::Pair]) -> Result<(), String> {
        pairs.iter().try_for_each(|p| model.check_pair(p))
    }
}

/// The energy unit of the first pair type.
struct EnergyUnit;

impl NormalVisitor for EnergyUnit {
    type Output = Option<(&'static str, f64)>;
    fn visit<N: NormalModel>(self, model: &N, pairs: &[N::Pair]) -> Self::Output {
        pairs.first().and_then(|p| model.energy_unit(p))
    }
}

impl ResolvedModel {
    /// Resolve `spec` over the particle types (one pair-type entry per ordered type pair).
    /// Infallible: [`ResolvedModel::validate`] checks the spec and the per-pair constants.
    pub fn new(materials: Vec<Material>, types: Vec<ParticleType>, spec: ContactModel) -> Self {
        let n = types.len();
        let mut pairs = Vec::with_capacity(n * n);
        for ti in &types {
            for tj in &types {
                let mi = &materials[ti.material];
                let mj = &materials[tj.material];
                let props = PairProperties::mix(mi, ti.radius, mj, tj.radius);
                let nu = 0.5 * (mi.poisson_ratio + mj.poisson_ratio);
                pairs.push(PairParams::new(props, nu, &spec));
            }
        }
        let normal = spec.normal.resolve(&pairs);
        let damping = spec.damping.resolve(&pairs);
        let twisting = Twisting::resolve(spec.twisting, &pairs);
        ResolvedModel {
            spec,
            materials,
            types,
            pairs,
            normal,
            damping,
            twisting,
        }
    }

    /// One material, one particle type of its radius.
    pub fn single(material: Material, spec: ContactModel) -> Self {
        let types = vec![ParticleType {
            radius: material.radius,
            material: 0,
        }];
        ResolvedModel::new(vec![material], types, spec)
    }

    /// Check the spec (`Err((slot, message))`, the slot name without `model.`) and the
    /// per-pair constants of the normal law (`Err(("normal", message))`).
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        self.spec.validate()?;
        self.check_pairs().map_err(|m| ("normal", m))
    }

    /// Check the per-pair constants of the normal law ([`NormalModel::check_pair`]).
    pub fn check_pairs(&self) -> Result<(), String> {
        self.normal.visit(CheckPairs)
    }

    /// Number of particle types.
    pub fn n_types(&self) -> usize {
        self.types.len()
    }

    /// Shared constants of the pair of types `ti`, `tj`.
    #[inline]
    pub fn pair(&self, ti: usize, tj: usize) -> &PairParams {
        &self.pairs[ti * self.types.len() + tj]
    }

    /// Which per-contact history arrays the model needs.
    pub fn history_layout(&self) -> HistoryLayout {
        self.spec.history_layout()
    }

    fn normal_query(&self, k: usize, f: NormalQuery) -> f64 {
        let shared = &self.pairs[k];
        self.normal.visit(NormalOf {
            k,
            props: &shared.props,
            f,
        })
    }

    /// Largest radius (m).
    pub fn max_radius(&self) -> f64 {
        self.types.iter().map(|t| t.radius).fold(0.0, f64::max)
    }

    /// Smallest radius (m).
    pub fn min_radius(&self) -> f64 {
        self.types
            .iter()
            .map(|t| t.radius)
            .fold(f64::INFINITY, f64::min)
    }

    /// Largest break distance beyond touching over all pair types (m).
    pub fn max_break_distance(&self) -> f64 {
        (0..self.pairs.len())
            .map(|k| self.normal_query(k, NormalQuery::BreakDistance))
            .fold(0.0, f64::max)
    }

    /// Neighbour skin (m): `skin`, or the default 0.1 × the smallest radius, at least 4 × the
    /// largest break distance.
    pub fn skin(&self, skin: Option<f64>) -> f64 {
        skin.unwrap_or_else(|| (0.1 * self.min_radius()).max(4.0 * self.max_break_distance()))
    }

    /// Pull-off force of pair type `k` entering the LAMMPS critical force (N).
    pub fn pull_off_force(&self, k: usize) -> f64 {
        self.normal_query(k, NormalQuery::PullOffForce)
    }

    /// Overlap (m) at which a resting contact of pair type `k` carries no force
    /// ([`NormalModel::equilibrium_overlap`]); `None` when the law has none.
    pub fn equilibrium_overlap(&self, k: usize) -> Option<f64> {
        self.normal.visit(EquilibriumOverlap(k))
    }

    /// Overlap scale (m) a collision step of pair type `k` should resolve, and its symbol
    /// ([`NormalModel::overlap_scale`]).
    pub fn overlap_scale(&self, k: usize) -> (f64, &'static str) {
        self.normal.visit(OverlapScale {
            k,
            shared: &self.pairs[k],
        })
    }

    /// Energy unit of run reports (name, J) from the first pair type; `None`: the law has none
    /// (reports use the initial total energy, `E0`).
    pub fn energy_unit(&self) -> Option<(&'static str, f64)> {
        self.normal.visit(EnergyUnit)
    }

    /// Reference contact radius of the stiffness of [`ResolvedModel::periods`] (m).
    pub fn reference_radius(&self, k: usize) -> f64 {
        self.normal_query(k, NormalQuery::ReferenceRadius)
    }

    /// Mass and moment of inertia (kg, kg m²) of the lighter monomer of pair type (a, b).
    fn lighter(&self, a: usize, b: usize) -> (f64, f64) {
        let (ta, tb) = (self.types[a], self.types[b]);
        let (light, r) = if ta.radius <= tb.radius {
            (&self.materials[ta.material], ta.radius)
        } else {
            (&self.materials[tb.material], tb.radius)
        };
        (light.mass_of(r), light.inertia_of(r))
    }

    /// Periods of pair type k = (a, b), `mass` and `inertia` of the lighter monomer.
    pub fn periods_with(&self, k: usize, mass: f64, inertia: f64) -> Periods {
        let p = &self.pairs[k];
        let model = &self.spec;
        let m_red = p.props.reduced_mass;
        let k_n = self.normal_query(k, NormalQuery::ReferenceStiffness);
        let a_ref = self.reference_radius(k);
        let two_pi = 2.0 * PI;
        let sliding = model
            .sliding
            .and_then(|s| s.reference_stiffness(p, a_ref))
            .map(|k_s| two_pi * (mass / (7.0 * k_s)).sqrt());
        let r = p.props.reduced_radius;
        // (a law without a spring, cdt, has no rolling period)
        let rolling = model
            .rolling
            .and_then(|ro| ro.reference_stiffness(p, a_ref))
            .map(|k_r| two_pi * (inertia / (2.0 * k_r * r * r)).sqrt());
        let twisting = self
            .twisting
            .reference(k, p, a_ref, model)
            .map(|(k_t, _)| two_pi * (inertia / (2.0 * k_t)).sqrt());
        Periods {
            normal: two_pi * (m_red / k_n).sqrt(),
            sliding,
            rolling,
            twisting,
        }
    }

    /// Periods of the pair of types (a, b) (mass and inertia of the lighter monomer).
    pub fn periods(&self, a: usize, b: usize) -> Periods {
        let (mass, inertia) = self.lighter(a, b);
        self.periods_with(a * self.types.len() + b, mass, inertia)
    }

    /// Damping ratios of pair type k (see [`DampingRatios`]); `mass` and `inertia` of the
    /// lighter monomer, `per` its periods.
    pub fn damping_ratios_with(
        &self,
        k: usize,
        mass: f64,
        inertia: f64,
        per: &Periods,
    ) -> DampingRatios {
        let p = &self.pairs[k];
        let model = &self.spec;
        let a_max = DAMPING_RADIUS_FACTOR * self.reference_radius(k);
        let c_n = self.damping.coefficient(k, a_max);
        let omega = |t: f64| 2.0 * PI / t;
        let r = p.props.reduced_radius;
        let sliding = match (
            model.sliding.map(|s| s.reference_damping(p, c_n)),
            per.sliding,
        ) {
            (Some(c), Some(t)) if c != 0.0 => c / (2.0 * (mass / 7.0) * omega(t)),
            _ => 0.0,
        };
        let rolling = match (
            model.rolling.map(|ro| ro.reference_damping(p, c_n)),
            per.rolling,
        ) {
            (Some(gamma), Some(t)) if gamma != 0.0 => gamma * r * r / (inertia * omega(t)),
            _ => 0.0,
        };
        let twisting = match (
            self.twisting
                .reference(k, p, self.reference_radius(k), model),
            per.twisting,
        ) {
            // (the damping of the twisting laws does not depend on the contact radius)
            (Some((_, gamma)), Some(t)) if gamma != 0.0 => gamma / (inertia * omega(t)),
            _ => 0.0,
        };
        DampingRatios {
            normal: c_n / (2.0 * p.props.reduced_mass * omega(per.normal)),
            sliding,
            rolling,
            twisting,
        }
    }

    /// The mode that limits the time step, over every pair type and mode (normal, sliding,
    /// rolling, twisting): the smallest `DT_LIMIT_FRACTION × T × (sqrt(1 + ζ²) − ζ)`, T the
    /// undamped period ([`ResolvedModel::periods`]) and ζ the damping ratio of the mode
    /// ([`ResolvedModel::damping_ratios_with`], viscoelastic damping at 3 a_ref); the damping
    /// factor is the one of the central-difference stability limit ([`damped_step_factor`]), so
    /// the undamped rule is kept (factor 1) and a heavily damped contact is limited by ≈ 0.39 ×
    /// its relaxation time 2m/c. Measured: a head-on silica pair with `viscoelastic:1e-7`
    /// (c = 2.4e-3 kg/s at a0) stays stable at dt = 1.2e-12 s and blows up (v_out = 178 m/s
    /// from 0.1 m/s) at 2e-12 s, i.e. at 2m*/c(a0) = 1.0e-12 s; this rule gives 1.3e-13 s.
    pub fn step_limit(&self) -> StepLimit {
        let mut best = StepLimit {
            period: f64::INFINITY,
            dt: f64::INFINITY,
            reason: String::new(),
        };
        let nt = self.types.len();
        for a in 0..nt {
            for b in 0..nt {
                let k = a * nt + b;
                let (mass, inertia) = self.lighter(a, b);
                let per = self.periods_with(k, mass, inertia);
                let z = self.damping_ratios_with(k, mass, inertia, &per);
                let modes = [
                    ("normal", Some(per.normal), z.normal),
                    ("sliding", per.sliding, z.sliding),
                    ("rolling", per.rolling, z.rolling),
                    ("twisting", per.twisting, z.twisting),
                ];
                for (which, period, zeta) in modes {
                    let Some(period) = period else { continue };
                    let factor = damped_step_factor(zeta);
                    let limit = DT_LIMIT_FRACTION * period * factor;
                    if limit < best.dt {
                        let reason = if zeta > 0.0 {
                            format!(
                                "{DT_LIMIT_FRACTION} of the {which} oscillation period {period:.4e} s times the damping factor sqrt(1+zeta^2)-zeta = {factor:.4e} (damping ratio zeta = {zeta:.4e}; a damped contact needs dt well below its relaxation time 2m/c)"
                            )
                        } else {
                            format!(
                                "{DT_LIMIT_FRACTION} of the fastest ({which}) oscillation period {period:.4e} s"
                            )
                        };
                        best = StepLimit {
                            period: period * factor,
                            dt: limit,
                            reason,
                        };
                    }
                }
            }
        }
        best
    }

    /// Largest accepted time step (s), see [`ResolvedModel::step_limit`].
    pub fn dt_limit(&self) -> f64 {
        self.step_limit().dt
    }

    /// The limiting (fastest, damped) period (s), see [`StepLimit::period`].
    pub fn fastest_period(&self) -> f64 {
        self.step_limit().period
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{ConstantDamping, Damping, Detach};

    /// The limiting period is returned directly: the dt limit is exactly
    /// `DT_LIMIT_FRACTION` times it, damped or not.
    #[test]
    fn dt_limit_is_the_fraction_of_the_limiting_period() {
        let m = Material::SILICA;
        let mut spec = ContactModel::jkr(Detach::Displacement);
        for damping in [
            Damping::None,
            Damping::Constant(ConstantDamping { coefficient: 1e-3 }),
        ] {
            spec.damping = damping;
            let r = ResolvedModel::single(m, spec);
            let l = r.step_limit();
            assert_eq!(l.dt.to_bits(), (DT_LIMIT_FRACTION * l.period).to_bits());
            assert_eq!((l.dt / DT_LIMIT_FRACTION).to_bits(), l.period.to_bits());
        }
    }

    /// The damping law is resolved per pair type through its registry: its coefficient at
    /// `DAMPING_RADIUS_FACTOR` a_ref is the one of the normal damping ratio.
    #[test]
    fn damping_through_the_registry() {
        let mut spec = ContactModel::jkr(Detach::Displacement);
        let r = ResolvedModel::single(Material::SILICA, spec);
        assert_eq!(r.damping, crate::contact::DampingPairs::None(vec![()]));
        spec.damping = Damping::Viscoelastic(crate::contact::ViscoelasticDamping { eta: 24.05 });
        let r = ResolvedModel::single(Material::SILICA, spec);
        assert_eq!(r.damping.coefficient(0, 1e-8), 24.05 * 1e-8);
        let (mass, inertia) = r.lighter(0, 0);
        let per = r.periods(0, 0);
        let z = r.damping_ratios_with(0, mass, inertia, &per);
        let c = 24.05 * (DAMPING_RADIUS_FACTOR * r.reference_radius(0));
        let want = c / (2.0 * r.pairs[0].props.reduced_mass * (2.0 * PI / per.normal));
        assert_eq!(z.normal.to_bits(), want.to_bits());
    }

    /// The twisting law is resolved through its registry: the period and the damping ratio of
    /// the twisting mode are the law's (`sds`: k_twist and γ_twist), none for the empty slot.
    #[test]
    fn twisting_through_the_registry() {
        let mut spec = ContactModel::jkr(Detach::Displacement);
        let r = ResolvedModel::single(Material::SILICA, spec);
        assert_eq!(r.periods(0, 0).twisting, None);
        let (k, g) = (2e-15, 1e-25);
        spec.twisting = Some(crate::contact::Twisting::Sds(crate::contact::SdsTwisting {
            stiffness: k,
            damping: g,
            friction: 0.1,
        }));
        let r = ResolvedModel::single(Material::SILICA, spec);
        let (mass, inertia) = r.lighter(0, 0);
        let per = r.periods(0, 0);
        let t = 2.0 * PI * (inertia / (2.0 * k)).sqrt();
        assert_eq!(per.twisting.map(f64::to_bits), Some(t.to_bits()));
        let z = r.damping_ratios_with(0, mass, inertia, &per);
        assert_eq!(
            z.twisting.to_bits(),
            (g / (inertia * (2.0 * PI / t))).to_bits()
        );
    }

    /// Hertz, registered as one module: no break distance, the tangent-stiffness period.
    #[test]
    fn hertz_through_the_registry() {
        let mut spec = ContactModel::jkr(Detach::Displacement);
        spec.normal = crate::contact::Normal::Hertz(crate::contact::HertzNormal::default());
        let r = ResolvedModel::single(Material::SILICA, spec);
        assert_eq!(r.max_break_distance(), 0.0);
        assert_eq!(r.energy_unit(), None);
        let props = PairProperties::same(&Material::SILICA);
        let h = crate::contact::Hertz::new(props.reduced_radius, props.effective_modulus);
        let k = h.stiffness(1e-3 * props.reduced_radius);
        let t = 2.0 * PI * (props.reduced_mass / k).sqrt();
        assert_eq!(r.periods(0, 0).normal.to_bits(), t.to_bits());
        assert!(crate::contact::Normal::KINDS.contains(&"hertz"));
    }
}
