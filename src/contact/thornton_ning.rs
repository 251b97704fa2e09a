//! Thornton–Ning elastic–perfectly-plastic normal force (physics.md §6), SI units, two variants.
//!
//! **`textbook`** (Thornton 1997, J. Appl. Mech. 64:383; Thornton & Ning 1998, Powder Technol.
//! 99:154), no adhesion. Limiting contact pressure p_y, yield radius `a_y = πRp_y/(2E*)`,
//! `δ_y = a_y²/R`, `F_y = (4/3)E*a_y³/R`.
//! - elastic loading (δ ≤ δ_y): Hertz, `F = (4/3)E*√R δ^(3/2)`;
//! - plastic loading (δ > δ_max ≥ δ_y): `F = F_y + πp_yR(δ − δ_y)`, contact radius `a = √(Rδ)`;
//! - unloading/reloading below δ_max: Hertz with `R_p = 4E*a_max³/(3F_max)` about the residual
//!   overlap `δ_p = δ_max − (3F_max/(4E*√R_p))^(2/3)`: `F = (4/3)E*√R_p (δ − δ_p)^(3/2)`; the force
//!   is zero for δ ≤ δ_p (the pair keeps its history until it separates, δ ≤ 0, so a re-approach
//!   reloads along the same curve).
//!
//! Stored energy U is the elastic energy recoverable along the current unloading curve,
//! `(8/15)E*√R_p (δ − δ_p)^(5/2)` (Hertz `(8/15)E*√R δ^(5/2)` before yield). The plastic work
//! `D(δ_max) = W_load(δ_max) − (2/5)F_max(δ_max − δ_p)` is booked as it grows, so K + U + D is
//! conserved up to the integrator. Without adhesion the head-on restitution is the closed form
//! [`restitution`] with [`yield_velocity`].
//!
//! **`liggghts`**: what LIGGGHTS-PUBLIC 3.8.0 `model thornton_ning` computes
//! (`normal_model_thornton_ning.h`, Mohanty & Zorec), reimplemented term by term:
//! - `w` = LIGGGHTS `surfaceEnergy` = 2γ; `F_c = (3/2)πwR`; `a_y = ratio·r_i` (radius of particle
//!   i, not R); `p_y = 2E*a_y/(πR) − sqrt(2wE*/(πa_y))` (refused when ≤ 0, as LIGGGHTS does);
//!   plastic from the first contact when `p_y < (2E*²w/(π²R))^(1/3)`;
//! - the force is incremental, `F_n = F_(n−1) + k·(δ_n − δ_(n−1))`, starting from
//!   `F = −(8/9)F_c` at δ = 0 on the first evaluation of a contact;
//! - `F_L = F + 2F_c ± 2sqrt(F_c(F + F_c))` (+ on the stable branch, − after the force passed −F_c);
//!   contact radius `a = (3R F_L/(4E*))^(1/3)`, or `√(Rδ)` when w = 0;
//! - elastic stiffness `k = 2E*a(3√F_L − 3√F_c)/(3√F_L − √F_c)` (2E*a when F_c = 0), the JKR
//!   tangent; plastic stiffness `(3πRp_y√F_L − 2a_yE*√F_c)/(3√F_L − √F_c)` (2E*a_y when F_c = 0),
//!   used on loading (δ ≥ δ_max) once `a ≥ a_y` (a from F_L of the previous force);
//! - unloading after yield: the elastic law with `R_p = R·F_L,max/(F_max + sqrt(4F_c F_L,max))`
//!   and `F_c,p = (3/2)πwR_p` (with w = 0 this is R itself);
//! - w = 0: a negative force is clipped to 0 and the contact "detaches"; while detached the force
//!   is 0 until δ returns to the detaching overlap. w > 0: when F < −F_c the branch flips and the
//!   step is recomputed; on the lower branch the contact detaches once `F + 3ΔF ≥ −(5/9)F_c`;
//! - the force exists only while the spheres overlap; no normal damping.
//!
//! Its stored U is again the energy recoverable along the current unloading curve (integrated in
//! closed form: the curve through (δ, F) with the elastic law above, down to δ = 0 or to the
//! JKR fold), and its dissipation is booked from the work, `ΔD = ½(F_old + F)(δ − δ_old) − ΔU`:
//! the incremental law is not the gradient of a potential at finite dt, so the non-stored work
//! (plastic work plus the O(dt) discretisation of the increments) is what it dissipates.

use super::normal::{NormalModel, NormalResult, NormalState, SpecReader};
use super::PairParams;
use crate::contact::jkr::Jkr;
use crate::material::{Material, PairProperties};
use serde::Serialize;
use std::f64::consts::PI;

/// The `thornton_ning` normal law (scene: `normal = { kind = "thornton_ning", variant =
/// "textbook"|"liggghts", yield_stress | yield_ratio }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TnNormal {
    /// Textbook (Thornton & Ning 1998) or LIGGGHTS 3.8.
    pub variant: TnVariant,
    /// Yield stress p_y or yield ratio a_y/r_i.
    pub yield_limit: YieldLimit,
}

impl NormalModel for TnNormal {
    type Pair = ThorntonNing;
    const KIND: &'static str = "thornton_ning";
    const STATE: bool = true;
    const DISSIPATES: bool = true;

    fn parse<R: SpecReader>(r: &R, material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "variant", "yield_stress", "yield_ratio"])?;
        let variant = match r.str_opt("variant")? {
            None | Some("textbook") => TnVariant::Textbook,
            Some("liggghts") => TnVariant::Liggghts,
            Some(o) => {
                return Err(r.error(
                    "variant",
                    format!("unknown variant `{o}`"),
                    "\"textbook\" (Thornton & Ning 1998, no adhesion; default) or \"liggghts\" (LIGGGHTS 3.8 model thornton_ning)",
                ))
            }
        };
        let stress = r.f64_in(
            "yield_stress",
            |v| v > 0.0,
            "> 0 Pa (limiting contact pressure p_y)",
        )?;
        let ratio = r.f64_in(
            "yield_ratio",
            yield_ratio_is_valid,
            "0 < yield_ratio <= 1 (a_y = ratio r_i)",
        )?;
        let yield_limit = match (stress, ratio) {
            (Some(s), None) => YieldLimit::Stress(s),
            (None, Some(q)) => YieldLimit::Ratio(q),
            _ => {
                return Err(r.error(
                    "",
                    "give exactly one of `yield_stress` and `yield_ratio`".into(),
                    "yield_stress (Pa, p_y) or yield_ratio (a_y/r_i, 0 < ratio <= 1)",
                ))
            }
        };
        if variant == TnVariant::Liggghts && stress.is_some() {
            return Err(r.error(
                "yield_stress",
                "the liggghts variant takes a yield ratio, as LIGGGHTS coefficientYieldRatio"
                    .into(),
                "yield_ratio (a_y = ratio r_i, 0 < ratio <= 1)",
            ));
        }
        let tn = ThorntonNing::new(variant, yield_limit, &PairProperties::same(material));
        if let Err(m) = tn.check() {
            let key = if stress.is_some() {
                "yield_stress"
            } else {
                "yield_ratio"
            };
            return Err(r.error(key, m, "a yield limit giving p_y > 0"));
        }
        Ok(TnNormal {
            variant,
            yield_limit,
        })
    }

    fn validate(&self, model: &super::ContactModel) -> Result<(), (&'static str, String)> {
        let pos = |v: f64| v.is_finite() && v > 0.0;
        match (self.variant, self.yield_limit) {
            (_, YieldLimit::Ratio(q)) if !yield_ratio_is_valid(q) => {
                return Err((
                    "normal",
                    format!("yield_ratio = {q} must be in (0, 1] (a_y = ratio r_i)"),
                ))
            }
            (TnVariant::Textbook, YieldLimit::Stress(p)) if !pos(p) => {
                return Err(("normal", format!("yield_stress = {p} must be > 0 Pa")))
            }
            (TnVariant::Liggghts, YieldLimit::Stress(_)) => {
                return Err((
                    "normal",
                    "the liggghts variant takes yield_ratio (LIGGGHTS coefficientYieldRatio, a_y = ratio r_i), not yield_stress".into(),
                ))
            }
            _ => {}
        }
        if self.variant == TnVariant::Liggghts && !model.damping.is_none() {
            return Err((
                "damping",
                "LIGGGHTS 3.8 thornton_ning has no normal damping: use damping = none with the liggghts variant".into(),
            ));
        }
        Ok(())
    }

    fn label(&self) -> String {
        format!("Thornton–Ning ({})", self.variant.name())
    }

    /// The constants of the model's slot, as [`PairParams::new`] builds them.
    fn pair(&self, _props: &PairProperties, shared: &PairParams) -> ThorntonNing {
        shared.thornton_ning
    }

    fn check_pair(&self, pair: &ThorntonNing) -> Result<(), String> {
        pair.check()
    }

    /// Without a state the contact is evaluated on its virgin loading curve.
    #[inline(always)]
    fn evaluate(
        &self,
        pair: &ThorntonNing,
        overlap: f64,
        _solver_u: &mut f64,
        state: Option<&mut NormalState>,
    ) -> NormalResult {
        let mut fresh = TnState::default();
        let r = pair.evaluate(overlap, state.unwrap_or(&mut fresh));
        NormalResult {
            contact_radius: r.contact_radius,
            elastic_force: r.force,
            potential: r.potential,
            dissipated: r.dissipated,
        }
    }

    #[inline(always)]
    fn energy_at_break(
        &self,
        pair: &ThorntonNing,
        overlap: f64,
        state: Option<&NormalState>,
    ) -> f64 {
        match state {
            Some(s) => pair.energy_at_break(overlap, s),
            None => 0.0,
        }
    }

    /// 2E*·max(a_y, a at δ = 1e-3 R) (yield and plastic stiffness 2E*a_y).
    fn reference_stiffness(&self, pair: &ThorntonNing, _props: &PairProperties) -> f64 {
        pair.reference_stiffness()
    }

    fn reference_radius(&self, pair: &ThorntonNing, props: &PairProperties) -> f64 {
        0.5 * pair.reference_stiffness() / props.effective_modulus
    }

    /// The yield overlap δ_y = a_y²/R.
    fn overlap_scale(&self, pair: &ThorntonNing, _shared: &PairParams) -> (f64, &'static str) {
        (pair.yield_overlap, "δ_y")
    }
}

/// Which Thornton–Ning implementation a contact follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TnVariant {
    /// Thornton (1997), Thornton & Ning (1998), no adhesion.
    Textbook,
    /// LIGGGHTS-PUBLIC 3.8.0 `model thornton_ning` (incremental, adhesive with w = 2γ).
    Liggghts,
}

impl TnVariant {
    /// Name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            TnVariant::Textbook => "textbook",
            TnVariant::Liggghts => "liggghts",
        }
    }
}

/// How the yield limit is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum YieldLimit {
    /// Limiting contact pressure p_y (Pa). Textbook variant only.
    Stress(f64),
    /// Yield radius over the radius of particle i, `a_y = ratio·r_i` (LIGGGHTS
    /// `coefficientYieldRatio`). For the textbook variant this sets `p_y = 2E*a_y/(πR)`.
    Ratio(f64),
}

/// Valid range of a yield ratio (LIGGGHTS accepts [0, 1]; 0 gives no finite yield stress).
pub fn yield_ratio_is_valid(ratio: f64) -> bool {
    ratio.is_finite() && ratio > 0.0 && ratio <= 1.0
}

/// Run-constant Thornton–Ning values of one pair type (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThorntonNing {
    pub variant: TnVariant,
    /// Reduced radius R (m).
    pub reduced_radius: f64,
    /// Effective modulus E* (Pa).
    pub effective_modulus: f64,
    /// Yield radius a_y (m).
    pub yield_radius: f64,
    /// Limiting contact pressure p_y (Pa).
    pub yield_stress: f64,
    /// Yield overlap δ_y = a_y²/R (m) (textbook: where the Hertz pressure reaches p_y).
    pub yield_overlap: f64,
    /// Yield force F_y = (4/3)E*a_y³/R (N).
    pub yield_force: f64,
    /// Plastic loading stiffness πp_yR (N/m).
    pub plastic_stiffness: f64,
    /// Work of adhesion w = 2γ (J/m²); 0 for the textbook variant.
    pub work_of_adhesion: f64,
    /// F_c = (3/2)πwR (N); 0 for the textbook variant.
    pub pull_off_force: f64,
    /// LIGGGHTS: p_y below `(2E*²w/(π²R))^(1/3)` makes every contact plastic from the start.
    pub plastic_from_start: bool,
}

impl ThorntonNing {
    /// Constants for a pair (γ of the pair's one surface is used by the `liggghts` variant only).
    pub fn new(variant: TnVariant, limit: YieldLimit, props: &PairProperties) -> Self {
        let r = props.reduced_radius;
        let e = props.effective_modulus;
        let w = match variant {
            TnVariant::Textbook => 0.0,
            TnVariant::Liggghts => 2.0 * props.surface_energy,
        };
        let (a_y, p_y) = match (variant, limit) {
            (_, YieldLimit::Stress(p)) => (PI * r * p / (2.0 * e), p),
            (TnVariant::Textbook, YieldLimit::Ratio(q)) => {
                let a = q * props.radius_i;
                (a, 2.0 * e * a / (PI * r))
            }
            (TnVariant::Liggghts, YieldLimit::Ratio(q)) => {
                // operation order as in the LIGGGHTS source
                let a = props.radius_i * q;
                (
                    a,
                    ((2. * e * a) / (PI * r)) - (2. * w * e / (PI * a)).sqrt(),
                )
            }
        };
        let limit_stress = (2. * e * e * w / (PI * PI * r)).powf(1. / 3.);
        ThorntonNing {
            variant,
            reduced_radius: r,
            effective_modulus: e,
            yield_radius: a_y,
            yield_stress: p_y,
            yield_overlap: a_y * a_y / r,
            yield_force: 4.0 / 3.0 * e * a_y * a_y * a_y / r,
            plastic_stiffness: PI * p_y * r,
            work_of_adhesion: w,
            pull_off_force: w * r * PI * (3. / 2.),
            plastic_from_start: variant == TnVariant::Liggghts && p_y < limit_stress,
        }
    }

    /// Check that the constants describe a usable model; the message says why not.
    pub fn check(&self) -> Result<(), String> {
        let ok = |x: f64| x.is_finite() && x > 0.0;
        if !(ok(self.yield_radius) && ok(self.yield_stress)) {
            return Err(match self.variant {
                TnVariant::Liggghts => format!(
                    "yield stress p_y = 2E*a_y/(pi R) - sqrt(2 w E*/(pi a_y)) = {:.4e} Pa with a_y = {:.4e} m, \
                     w = 2 gamma = {:.4e} J/m^2 is not > 0 (LIGGGHTS refuses it: \"Invalid yield stress\"); \
                     raise the yield ratio or lower the surface energy",
                    self.yield_stress, self.yield_radius, self.work_of_adhesion
                ),
                TnVariant::Textbook => format!(
                    "yield stress p_y = {:.4e} Pa (a_y = {:.4e} m) must be finite and > 0",
                    self.yield_stress, self.yield_radius
                ),
            });
        }
        Ok(())
    }

    /// Yield velocity of the textbook model for a reduced mass m* (kg), m/s.
    pub fn yield_velocity(&self, reduced_mass: f64) -> f64 {
        yield_velocity(
            self.reduced_radius,
            self.effective_modulus,
            self.yield_stress,
            reduced_mass,
        )
    }

    /// Tangent stiffness scale 2E*·max(a_y, √(10⁻³)R) (N/m), for time-step limits: the elastic
    /// stiffness at yield and the plastic stiffness are both 2E*a_y (w = 0).
    pub fn reference_stiffness(&self) -> f64 {
        let a_ref = self
            .yield_radius
            .max((1e-3f64).sqrt() * self.reduced_radius);
        2.0 * self.effective_modulus * a_ref
    }

    /// Evaluate a live contact at overlap δ (m), advancing its state (one call per step).
    #[inline]
    pub fn evaluate(&self, overlap: f64, s: &mut TnState) -> TnResult {
        match self.variant {
            TnVariant::Textbook => self.textbook(overlap, s),
            TnVariant::Liggghts => self.liggghts(overlap, s),
        }
    }

    /// Force (N) on the virgin loading curve at overlap δ (m), without history (textbook law).
    pub fn loading_force(&self, overlap: f64) -> f64 {
        let mut s = TnState::default();
        ThorntonNing {
            variant: TnVariant::Textbook,
            ..*self
        }
        .textbook(overlap, &mut s)
        .force
    }

    /// Energy (J) to book as dissipated when a live contact ends at overlap δ ≤ 0: the stored
    /// energy left there (0 for the textbook variant, whose U vanishes with the force), plus,
    /// for the work-booked `liggghts` variant, the work of the last step `½F_old(δ − δ_old)`.
    pub fn energy_at_break(&self, overlap: f64, s: &TnState) -> f64 {
        match self.variant {
            TnVariant::Textbook => 0.0,
            TnVariant::Liggghts => {
                if s.flags & STARTED == 0 {
                    0.0
                } else {
                    s.prev_stored + 0.5 * s.prev_force * (overlap - s.prev_overlap)
                }
            }
        }
    }

    // ---------------------------------------------------------------- textbook

    /// Plastic work dissipated once the maximum overlap is δ_max (J).
    fn textbook_dissipation(&self, max_overlap: f64) -> f64 {
        if max_overlap <= self.yield_overlap {
            return 0.0;
        }
        let x = max_overlap - self.yield_overlap;
        let f_max = self.yield_force + self.plastic_stiffness * x;
        let (_, residual) = self.unloading_curve(max_overlap, f_max);
        let u_y = 0.4 * self.yield_force * self.yield_overlap;
        let w_load = u_y + self.yield_force * x + 0.5 * self.plastic_stiffness * x * x;
        w_load - 0.4 * f_max * (max_overlap - residual)
    }

    /// Unloading radius R_p = 4E*a_max³/(3F_max) with a_max = √(Rδ_max), and residual overlap
    /// δ_p = δ_max − (3F_max/(4E*√R_p))^(2/3) (m, m).
    fn unloading_curve(&self, max_overlap: f64, max_force: f64) -> (f64, f64) {
        let e = self.effective_modulus;
        let a_max = (self.reduced_radius * max_overlap).sqrt();
        let r_p = 4.0 * e * a_max * a_max * a_max / (3.0 * max_force);
        let span = (3.0 * max_force / (4.0 * e * r_p.sqrt())).powf(2.0 / 3.0);
        (r_p, max_overlap - span)
    }

    fn textbook(&self, overlap: f64, s: &mut TnState) -> TnResult {
        let e = self.effective_modulus;
        let r = self.reduced_radius;
        let d = overlap.max(0.0);
        s.flags |= STARTED;
        if d > s.max_overlap {
            // loading beyond the previous maximum
            let d_old = self.textbook_dissipation(s.max_overlap);
            s.max_overlap = d;
            if d <= self.yield_overlap {
                let a = (r * d).sqrt();
                s.max_force = 4.0 / 3.0 * e * a * d;
                s.prev_force = s.max_force;
                s.prev_overlap = d;
                s.prev_stored = 0.4 * s.max_force * d;
                return TnResult {
                    contact_radius: a,
                    force: s.max_force,
                    potential: s.prev_stored,
                    dissipated: 0.0,
                };
            }
            s.flags |= YIELDED;
            let f = self.yield_force + self.plastic_stiffness * (d - self.yield_overlap);
            let (r_p, residual) = self.unloading_curve(d, f);
            s.max_force = f;
            s.unload_radius = r_p;
            s.residual_overlap = residual;
            let dissipated = self.textbook_dissipation(d) - d_old;
            s.prev_force = f;
            s.prev_overlap = d;
            s.prev_stored = 0.4 * f * (d - residual);
            return TnResult {
                contact_radius: (r * d).sqrt(),
                force: f,
                potential: s.prev_stored,
                dissipated,
            };
        }
        // unloading or reloading below the maximum
        let (radius, x) = if s.flags & YIELDED == 0 {
            (r, d)
        } else {
            (s.unload_radius, (d - s.residual_overlap).max(0.0))
        };
        let a = (radius * x).sqrt();
        let f = 4.0 / 3.0 * e * a * x;
        s.prev_force = f;
        s.prev_overlap = d;
        s.prev_stored = 0.4 * f * x;
        TnResult {
            contact_radius: a,
            force: f,
            potential: s.prev_stored,
            dissipated: 0.0,
        }
    }

    // ---------------------------------------------------------------- liggghts

    /// Hertz-equivalent load F_L of a force F (N) on the stable (`lower = false`) or the
    /// post-minimum branch.
    #[inline]
    fn load(force: f64, fc: f64, lower: bool) -> f64 {
        let root = (fc * (force + fc)).sqrt();
        if lower {
            force + 2. * (fc - root)
        } else {
            force + 2. * (fc + root)
        }
    }

    /// Contact radius (m) from F_L (N): `(3R F_L/(4E*))^(1/3)`, or `√(Rδ)` when w = 0.
    #[inline]
    fn radius_of_load(&self, load: f64, radius: f64, overlap: f64) -> f64 {
        if self.work_of_adhesion == 0.0 {
            (radius * overlap).sqrt()
        } else {
            ((3. * radius * load) / (4. * self.effective_modulus)).powf(1. / 3.)
        }
    }

    /// Elastic increment: returns (F, ΔF) from the previous force over dδ.
    #[inline]
    fn elastic_step(
        &self,
        force_old: f64,
        fc: f64,
        lower: bool,
        radius: f64,
        overlap: f64,
        dn: f64,
    ) -> (f64, f64) {
        let e = self.effective_modulus;
        let fl = Self::load(force_old, fc, lower);
        let a = self.radius_of_load(fl, radius, overlap);
        let k = if fc != 0.0 {
            let up = 3. * fl.sqrt() - 3. * fc.sqrt();
            let down = 3. * fl.sqrt() - fc.sqrt();
            2. * e * a * up / down
        } else {
            2. * e * a
        };
        let df = k * dn;
        (force_old + df, df)
    }

    fn liggghts(&self, overlap: f64, s: &mut TnState) -> TnResult {
        let e = self.effective_modulus;
        let w = self.work_of_adhesion;
        let mut fc = self.pull_off_force;
        let mut radius = self.reduced_radius;
        let a_y = self.yield_radius;
        // the work of this step is booked against the force and overlap actually applied last step
        let (work_force, work_overlap, work_stored) = (s.prev_force, s.prev_overlap, s.prev_stored);
        let first = s.flags & STARTED == 0;
        if first {
            s.flags = STARTED;
            s.prev_force = -(8. / 9.) * fc;
            s.prev_overlap = 0.0;
            s.max_force = s.prev_force;
            s.max_overlap = 0.0;
            s.detach_overlap = 0.0;
            s.detach_force = -(5. / 9.) * fc;
        }
        let delta = overlap;
        let mut force_old = s.prev_force;
        let mut delta_old = s.prev_overlap;
        let mut proceed = true;
        if s.flags & DETACHED != 0 {
            if delta >= s.detach_overlap {
                s.flags &= !DETACHED;
                delta_old = s.detach_overlap;
                force_old = s.detach_force;
            } else {
                proceed = false;
            }
        }
        let mut f = 0.0;
        if proceed {
            let dn = delta - delta_old;
            let mut df;
            let lower = s.flags & ADHESION != 0;
            if delta >= s.max_overlap {
                s.max_overlap = delta;
                let fl = Self::load(force_old, fc, false);
                let a = self.radius_of_load(fl, radius, delta);
                if s.flags & YIELDED == 0 && a >= a_y {
                    s.flags |= YIELDED;
                }
                if self.plastic_from_start || s.flags & YIELDED != 0 {
                    let k = if fc != 0.0 {
                        let up = 3. * PI * radius * self.yield_stress * fl.sqrt()
                            - 2. * a_y * e * fc.sqrt();
                        let down = 3. * fl.sqrt() - fc.sqrt();
                        up / down
                    } else {
                        2. * e * a_y
                    };
                    df = k * dn;
                    f = force_old + df;
                } else {
                    (f, df) = self.elastic_step(force_old, fc, lower, radius, delta, dn);
                }
            } else if s.flags & YIELDED == 0 {
                (f, df) = self.elastic_step(force_old, fc, lower, radius, delta, dn);
            } else {
                let fl_max = Self::load(s.max_force, fc, false);
                radius = radius * fl_max / (s.max_force + (4. * fc * fl_max).sqrt());
                fc = (3. / 2.) * PI * w * radius;
                (f, df) = self.elastic_step(force_old, fc, lower, radius, delta, dn);
            }
            if w == 0.0 && f < 0.0 {
                f = 0.0;
                s.flags |= DETACHED;
                s.detach_overlap = delta;
                s.detach_force = 0.0;
            }
            if f < -fc {
                s.flags ^= ADHESION;
                let lower = s.flags & ADHESION != 0;
                (f, df) = self.elastic_step(force_old, fc, lower, radius, delta, dn);
            }
            if s.flags & ADHESION != 0 && f + 3. * df >= -(5. / 9.) * fc {
                f = 0.0;
                s.flags |= DETACHED;
                s.detach_overlap = delta_old;
                s.detach_force = force_old;
            }
        }
        s.prev_overlap = delta;
        s.prev_force = f;
        if f > s.max_force {
            s.max_force = f;
        }
        let (contact_radius, stored) = self.liggghts_recoverable(delta, f, s);
        s.prev_stored = stored;
        let dissipated = if first {
            0.0
        } else {
            0.5 * (work_force + f) * (delta - work_overlap) - (stored - work_stored)
        };
        TnResult {
            contact_radius,
            force: f,
            potential: stored,
            dissipated,
        }
    }

    /// Contact radius (m) and energy (J) recoverable along the current LIGGGHTS unloading curve
    /// from (δ, F) to where the force ends (δ = 0, or the JKR fold).
    fn liggghts_recoverable(&self, delta: f64, f: f64, s: &TnState) -> (f64, f64) {
        if s.flags & DETACHED != 0 || delta <= 0.0 {
            return (0.0, 0.0);
        }
        let e = self.effective_modulus;
        let w = self.work_of_adhesion;
        let r = self.reduced_radius;
        if w == 0.0 {
            // k = 2E*√(Rδ) (R_p = R when w = 0): F(x) = F − c(δ^(3/2) − x^(3/2)), c = (4/3)E*√R
            let c = 4.0 / 3.0 * e * r.sqrt();
            let h = delta * delta.sqrt() - f / c;
            let x0 = if h > 0.0 { h.powf(2.0 / 3.0) } else { 0.0 };
            let u = -c * h * (delta - x0)
                + 0.4 * c * (delta * delta * delta.sqrt() - x0 * x0 * x0.sqrt());
            return ((r * delta).sqrt(), u);
        }
        let fc0 = self.pull_off_force;
        let (radius, fc) = if s.flags & YIELDED != 0 {
            let fl_max = Self::load(s.max_force, fc0, false);
            let rp = r * fl_max / (s.max_force + (4. * fc0 * fl_max).sqrt());
            (rp, (3. / 2.) * PI * w * rp)
        } else {
            (r, fc0)
        };
        let lower = s.flags & ADHESION != 0;
        let root = (fc * (f + fc).max(0.0)).sqrt();
        let fl = if lower {
            f + 2. * (fc - root)
        } else {
            f + 2. * (fc + root)
        };
        let a = (3. * radius * fl.max(0.0) / (4. * e)).cbrt();
        // the curve is the JKR curve of (R', w) shifted in δ; integrate F dδ in terms of a
        let jkr = Jkr::new(0.5 * w, radius, e);
        let u_cur = (a / jkr.equilibrium_radius).sqrt();
        let shift = jkr.overlap_of_radius(a) - delta;
        let u_end = jkr.root_u(shift).min(u_cur);
        (a, jkr.potential_from_u(u_cur) - jkr.potential_from_u(u_end))
    }
}

/// Normal-slot values of one Thornton–Ning evaluation (SI).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TnResult {
    /// Contact radius a (m).
    pub contact_radius: f64,
    /// Normal force F (N, repulsive positive).
    pub force: f64,
    /// Stored energy U (J), recoverable along the current unloading curve.
    pub potential: f64,
    /// Energy dissipated by this evaluation (J).
    pub dissipated: f64,
}

/// The state has been initialised (first evaluation of the contact done).
pub const STARTED: u8 = 1;
/// The contact has yielded (plastic loading reached).
pub const YIELDED: u8 = 2;
/// LIGGGHTS: the force passed −F_c and follows the post-minimum branch (`adhesion_flag`).
pub const ADHESION: u8 = 4;
/// LIGGGHTS: the force ended while the spheres still overlap (`detaching_flag`).
pub const DETACHED: u8 = 8;

/// Per-contact Thornton–Ning history (SI). `Default` is a virgin contact. Stored in its own
/// history array, allocated only when the normal slot is `thornton_ning`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TnState {
    /// Largest overlap reached δ_max (m).
    pub max_overlap: f64,
    /// Largest force reached F_max (N).
    pub max_force: f64,
    /// Overlap of the previous evaluation (m).
    pub prev_overlap: f64,
    /// Force of the previous evaluation (N).
    pub prev_force: f64,
    /// Stored energy U of the previous evaluation (J).
    pub prev_stored: f64,
    /// Textbook: unloading radius R_p (m).
    pub unload_radius: f64,
    /// Textbook: residual (plastic) overlap δ_p (m).
    pub residual_overlap: f64,
    /// LIGGGHTS: overlap at which a detached contact reloads (m).
    pub detach_overlap: f64,
    /// LIGGGHTS: force it reloads from (N).
    pub detach_force: f64,
    /// [`STARTED`], [`YIELDED`], [`ADHESION`], [`DETACHED`].
    pub flags: u8,
}

impl TnState {
    /// True once the contact has yielded.
    pub fn yielded(&self) -> bool {
        self.flags & YIELDED != 0
    }
}

// -------------------------------------------------------------------- closed forms

/// Yield velocity of the textbook model (Thornton & Ning 1998, Eq. 21), m/s:
/// `v_y = sqrt(π⁵R³p_y⁵/(30E*⁴m*))`, the head-on relative speed whose kinetic energy ½m*v_y² is
/// the Hertz energy at yield. R in m, E* and p_y in Pa, m* in kg.
pub fn yield_velocity(
    reduced_radius: f64,
    effective_modulus: f64,
    yield_stress: f64,
    reduced_mass: f64,
) -> f64 {
    let r = reduced_radius;
    let e2 = effective_modulus * effective_modulus;
    (PI.powi(5) * r * r * r * yield_stress.powi(5) / (30.0 * e2 * e2 * reduced_mass)).sqrt()
}

/// Head-on coefficient of restitution of the textbook model without adhesion
/// (Thornton & Ning 1998), dimensionless, for relative speed v and yield velocity v_y (m/s):
/// with `q = v_y/v`, `e = [(6√3/5)(1 − q²/6)]^(1/2)·[q/(q + 2·sqrt(6/5 − q²/5))]^(1/4)` for
/// v > v_y, and e = 1 for v ≤ v_y (elastic). It is exact for the model: ½m*v² = W_load(δ_max)
/// and e² = (2/5)F_max(δ_max − δ_p)/(½m*v²).
pub fn restitution(velocity: f64, yield_velocity: f64) -> f64 {
    if velocity <= yield_velocity {
        return 1.0;
    }
    let q = yield_velocity / velocity;
    let q2 = q * q;
    let first = (6.0 * 3f64.sqrt() / 5.0 * (1.0 - q2 / 6.0)).sqrt();
    let second = (q / (q + 2.0 * (6.0 / 5.0 - q2 / 5.0).sqrt())).powf(0.25);
    first * second
}

/// Prefactor of the high-speed asymptote `e ≈ C (v/v_y)^(−1/4)`:
/// `C = (6√3/5)^(1/2)·(4·6/5)^(−1/8) ≈ 1.185`.
pub fn restitution_asymptote_prefactor() -> f64 {
    (6.0 * 3f64.sqrt() / 5.0).sqrt() * (2.0 * (6.0f64 / 5.0).sqrt()).powf(-0.25)
}

/// High-speed asymptote `e ≈ 1.185 (v/v_y)^(−1/4)` (dimensionless).
pub fn restitution_asymptote(velocity: f64, yield_velocity: f64) -> f64 {
    restitution_asymptote_prefactor() * (velocity / yield_velocity).powf(-0.25)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;

    fn silica(variant: TnVariant, limit: YieldLimit, gamma: f64) -> ThorntonNing {
        let mut m = Material::SILICA;
        m.surface_energy = gamma;
        ThorntonNing::new(variant, limit, &PairProperties::same(&m))
    }

    #[test]
    fn check_values_of_physics_md() {
        // ratio 0.03, w = 0: p_y ≈ 1.06 GPa, v_y ≈ 0.72 m/s (physics.md §6)
        let p = PairProperties::same(&Material::SILICA);
        for variant in [TnVariant::Textbook, TnVariant::Liggghts] {
            let tn = silica(variant, YieldLimit::Ratio(0.03), 0.0);
            assert!(
                (tn.yield_stress / 1.06e9 - 1.0).abs() < 2e-3,
                "{}",
                tn.yield_stress
            );
            let vy = tn.yield_velocity(p.reduced_mass);
            assert!((vy / 0.72 - 1.0).abs() < 2e-3, "{vy}");
            assert!(tn.check().is_ok());
        }
        // textbook ignores the material's adhesion; liggghts takes w = 2γ
        let t = silica(TnVariant::Textbook, YieldLimit::Ratio(0.05), 0.02);
        let l = silica(TnVariant::Liggghts, YieldLimit::Ratio(0.05), 0.02);
        assert_eq!(t.work_of_adhesion, 0.0);
        assert_eq!(l.work_of_adhesion, 0.04);
        assert!(l.yield_stress < t.yield_stress);
        // the same yield radius from p_y or from the ratio (textbook, w = 0)
        let s = silica(TnVariant::Textbook, YieldLimit::Stress(t.yield_stress), 0.0);
        assert!((s.yield_radius / t.yield_radius - 1.0).abs() < 1e-14);
    }

    #[test]
    fn liggghts_refuses_a_non_positive_yield_stress() {
        let l = silica(TnVariant::Liggghts, YieldLimit::Ratio(1e-4), 0.02);
        let m = l.check().unwrap_err();
        assert!(m.contains("Invalid yield stress"), "{m}");
    }

    #[test]
    fn textbook_force_is_continuous_at_yield_and_reversal() {
        let tn = silica(TnVariant::Textbook, YieldLimit::Ratio(0.03), 0.0);
        let dy = tn.yield_overlap;
        let eps = 1e-9;
        let below = tn.loading_force(dy * (1.0 - eps));
        let above = tn.loading_force(dy * (1.0 + eps));
        assert!(((above - below) / tn.yield_force).abs() < 3e-9);
        // both sides have stiffness 2E*a_y
        let k_el = 2.0 * tn.effective_modulus * tn.yield_radius;
        assert!((tn.plastic_stiffness / k_el - 1.0).abs() < 1e-14);
        // reversal: the unloading curve starts at F_max and ends at δ_p with zero force
        let mut s = TnState::default();
        let d_max = 5.0 * dy;
        let up = tn.evaluate(d_max, &mut s);
        let down = tn.evaluate(d_max * (1.0 - 1e-12), &mut s);
        assert!(((down.force - up.force) / up.force).abs() < 1e-10);
        assert!(s.residual_overlap > 0.0 && s.residual_overlap < d_max);
        let end = tn.evaluate(s.residual_overlap, &mut s);
        assert_eq!(end.force, 0.0);
        assert_eq!(end.potential, 0.0);
        // reloading follows the unloading curve back to F_max, then yields again
        let back = tn.evaluate(d_max, &mut s);
        assert!(((back.force - up.force) / up.force).abs() < 1e-12);
        let more = tn.evaluate(1.1 * d_max, &mut s);
        let f_ref = tn.yield_force + tn.plastic_stiffness * (1.1 * d_max - dy);
        assert!(((more.force - f_ref) / f_ref).abs() < 1e-14);
    }

    #[test]
    fn textbook_energy_is_loading_work() {
        // W_load(δ) = U + D along loading, and dU/dδ = F on unloading
        let tn = silica(TnVariant::Textbook, YieldLimit::Ratio(0.03), 0.0);
        let mut s = TnState::default();
        let n = 20000;
        let d_max = 8.0 * tn.yield_overlap;
        let (mut work, mut diss, mut f_old, mut d_old) = (0.0, 0.0, 0.0, 0.0);
        let mut last = TnResult::default();
        for k in 1..=n {
            let d = d_max * k as f64 / n as f64;
            last = tn.evaluate(d, &mut s);
            work += 0.5 * (f_old + last.force) * (d - d_old);
            diss += last.dissipated;
            f_old = last.force;
            d_old = d;
        }
        let rel = (work - (last.potential + diss)) / work;
        assert!(rel.abs() < 1e-7, "{rel}");
        // unloading returns U
        let mut back = 0.0;
        for k in (0..n).rev() {
            let d = s.residual_overlap + (d_max - s.residual_overlap) * k as f64 / n as f64;
            let r = tn.evaluate(d, &mut s);
            back += 0.5 * (f_old + r.force) * (d_old - d);
            f_old = r.force;
            d_old = d;
        }
        assert!(((back - last.potential) / last.potential).abs() < 1e-7);
    }

    #[test]
    fn closed_form_landmarks() {
        assert_eq!(restitution(0.5, 1.0), 1.0);
        assert!((restitution(1.0 + 1e-12, 1.0) - 1.0).abs() < 1e-5);
        assert!((restitution_asymptote_prefactor() - 1.185).abs() < 5e-4);
        let v = 1e6;
        assert!((restitution(v, 1.0) / restitution_asymptote(v, 1.0) - 1.0).abs() < 1e-5);
    }

    #[test]
    fn liggghts_w0_elastic_matches_hertz_to_first_order() {
        let tn = silica(TnVariant::Liggghts, YieldLimit::Ratio(0.5), 0.0);
        let mut s = TnState::default();
        let n = 100000;
        let d_max = 1e-9;
        let mut r = TnResult::default();
        for k in 1..=n {
            r = tn.evaluate(d_max * k as f64 / n as f64, &mut s);
        }
        let hertz = 4.0 / 3.0 * tn.effective_modulus * tn.reduced_radius.sqrt() * d_max.powf(1.5);
        assert!(((r.force - hertz) / hertz).abs() < 3.0 / n as f64);
        assert!(((r.potential - 0.4 * hertz * d_max) / (0.4 * hertz * d_max)).abs() < 1e-4);
    }

    #[test]
    fn liggghts_adhesive_snap_in_and_recoverable_energy() {
        let tn = silica(TnVariant::Liggghts, YieldLimit::Ratio(0.05), 0.02);
        let mut s = TnState::default();
        let r = tn.evaluate(1e-14, &mut s);
        // first evaluation starts from −(8/9)F_c at δ = 0
        assert!((r.force / (-(8.0 / 9.0) * tn.pull_off_force) - 1.0).abs() < 1e-3);
        assert!(r.potential.abs() < 1e-3 * tn.pull_off_force * 1e-10);
    }
}
