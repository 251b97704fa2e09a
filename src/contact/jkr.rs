//! JKR normal force (Johnson, Kendall & Roberts 1971), in the dimensionless form of
//! Wada et al. (2007), SI units.
//!
//! With `x = a/a0`: `δ/δ_c = 6^(1/3)(2x² − (4/3)x^(1/2))`, `F/F_c = 4(x³ − x^(3/2))`,
//! `U = 4·6^(1/3)·F_c·δ_c·((4/5)x⁵ − (4/3)x^(7/2) + (1/3)x²)` (zero at a = 0).
//! Positive force is repulsive.
//!
//! The solver works in `u = sqrt(x)`, where the δ → a relation is the depressed quartic
//! `u⁴ − (2/3)u = c`, `c = δR/a0²`. Its largest root lies right of the fold
//! `u_c = 6^(-1/3)` (the displacement-controlled break, δ = −δ_c, a double root). Writing
//! `u = u_c + t` removes the linear term exactly:
//! `h(t) = t²(t² + 4u_c t + 6u_c²) − g = 0`, with `g = (δ + δ_c)·R/a0² ≥ 0`,
//! which is increasing and convex for t > 0, so Newton from an upper bound converges
//! monotonically and quadratically, even next to the break (no f64 double-root floor:
//! the cancellation `δ + δ_c` is done once, on the input).

use super::normal::{MaterialProblem, NormalModel, NormalResult, NormalState, SpecReader};
use super::PairParams;
use crate::material::{Material, PairProperties};
use serde::Serialize;
use std::f64::consts::PI;

/// The `jkr` normal law (scene: `normal = { kind = "jkr", detach = "displacement"|"force" }`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct JkrNormal {
    /// Break rule.
    pub detach: Detach,
}

impl NormalModel for JkrNormal {
    type Pair = Jkr;
    const KIND: &'static str = "jkr";
    const POTENTIAL_OF_STATE: bool = true;

    fn parse<R: SpecReader>(r: &R, _material: &Material) -> Result<Self, R::Error> {
        r.known(&["kind", "detach"])?;
        let detach = match r.str_opt("detach")? {
            None | Some("displacement") => Detach::Displacement,
            Some("force") => Detach::Force,
            Some(o) => return Err(r.error(
                "detach",
                format!("unknown detach rule `{o}`"),
                "\"displacement\" (break at -delta_c) or \"force\" (LAMMPS, break at -delta_po)",
            )),
        };
        Ok(JkrNormal { detach })
    }

    /// JKR needs adhesion, γ > 0 (a contact without adhesion is Hertz).
    fn check_material(&self, m: &Material) -> Result<(), MaterialProblem> {
        if m.surface_energy.is_nan() || m.surface_energy <= 0.0 {
            return Err((
                "surface_energy",
                format!(
                    "{} J/m^2 with the JKR normal law (no pull-off force, no equilibrium)",
                    m.surface_energy
                ),
                "gamma > 0 J/m^2 for JKR (use the hertz normal law for contacts without adhesion)",
            ));
        }
        Ok(())
    }

    fn label(&self) -> String {
        format!("JKR (detach = {})", self.detach.name())
    }

    fn pair(&self, _props: &PairProperties, shared: &PairParams) -> Jkr {
        shared.jkr
    }

    #[inline(always)]
    fn evaluate(
        &self,
        pair: &Jkr,
        overlap: f64,
        solver_u: &mut f64,
        _state: Option<&mut NormalState>,
    ) -> NormalResult {
        let u = pair.root_u_from(overlap, *solver_u);
        *solver_u = u;
        NormalResult {
            contact_radius: pair.equilibrium_radius * (u * u),
            elastic_force: pair.force_from_u(u),
            potential: pair.potential_from_u(u),
            dissipated: 0.0,
        }
    }

    /// U(u) of the root the last evaluation stored.
    #[inline(always)]
    fn stored_potential(&self, pair: &Jkr, _overlap: f64, solver_u: f64) -> Option<f64> {
        Some(pair.potential_from_u(solver_u))
    }

    #[inline(always)]
    fn breaks(&self, pair: &Jkr, overlap: f64) -> bool {
        pair.breaks(overlap, self.detach)
    }

    fn break_distance(&self, pair: &Jkr) -> f64 {
        pair.break_distance(self.detach)
    }

    /// U(−δ_c) or U(−δ_po).
    #[inline(always)]
    fn energy_at_break(&self, pair: &Jkr, _overlap: f64, _state: Option<&NormalState>) -> f64 {
        pair.potential_at_break(self.detach)
    }

    #[inline(always)]
    fn pull_off_force(&self, pair: &Jkr) -> f64 {
        pair.pull_off_force
    }

    /// δ0 = a0²/(3R).
    fn equilibrium_overlap(&self, pair: &Jkr) -> Option<f64> {
        Some(pair.equilibrium_overlap)
    }

    /// The solver's previous root u gives the previous contact radius a0 u² exactly.
    #[inline(always)]
    fn previous_contact_radius(&self, pair: &Jkr, u_prev: f64) -> Option<f64> {
        if u_prev > 0.0 {
            Some(pair.equilibrium_radius * (u_prev * u_prev))
        } else {
            None
        }
    }

    #[inline(always)]
    fn lane_jkr(&self, pair: &Jkr) -> Option<JkrLaneConstants> {
        Some(pair.lane_constants(self.detach))
    }

    /// k_n = (6/5)E* a0 at the equilibrium.
    fn reference_stiffness(&self, pair: &Jkr, _props: &PairProperties) -> f64 {
        pair.equilibrium_stiffness()
    }

    fn reference_radius(&self, pair: &Jkr, _props: &PairProperties) -> f64 {
        pair.equilibrium_radius
    }

    fn energy_unit(&self, pair: &Jkr) -> Option<(&'static str, f64)> {
        Some(("E_break", pair.break_energy(self.detach)))
    }
}

/// `6^(1/3)`.
pub const CBRT6: f64 = 1.817_120_592_832_139_7;
/// Fold of the quartic, `u_c = 6^(-1/3)`: the contact radius at the break is `a_c = u_c² a0`.
pub const U_BREAK: f64 = 0.550_321_208_149_104_3;

/// How a JKR contact ends (physics.md §2, "contact life cycle").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Detach {
    /// Break at δ < −δ_c (Wada, Dominik–Tielens, Seizinger).
    Displacement,
    /// Break at d ≥ r_i + r_j + δ_po, the force minimum (LAMMPS `jkr`).
    Force,
}

impl Detach {
    /// Name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Detach::Displacement => "displacement",
            Detach::Force => "force",
        }
    }
}

/// JKR constants of one pair type (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Jkr {
    /// Pull-off force F_c = 3πγR (N).
    pub pull_off_force: f64,
    /// Equilibrium contact radius a0 = (9πγR²/E*)^(1/3) (m).
    pub equilibrium_radius: f64,
    /// Equilibrium overlap δ0 = a0²/(3R) (m).
    pub equilibrium_overlap: f64,
    /// Critical separation δ_c = a0²/(2·6^(1/3)·R) (m); contact breaks at δ = −δ_c (displacement).
    pub critical_overlap: f64,
    /// Pull-off distance δ_po = 3^(-2/3)·δ_c ≈ 0.4808 δ_c (m), the separation of the force minimum.
    pub pull_off_distance: f64,
    /// Reduced radius R (m).
    pub reduced_radius: f64,
    /// Effective modulus E* (Pa).
    pub effective_modulus: f64,
    /// `1/(2·6^(1/3)·δ_c) = R/a0²` (1/m), maps δ + δ_c to the solver variable g.
    g_per_overlap: f64,
}

impl Jkr {
    /// JKR constants from γ (one surface, J/m²), R (m) and E* (Pa).
    pub fn new(surface_energy: f64, reduced_radius: f64, effective_modulus: f64) -> Self {
        let r = reduced_radius;
        let pull_off_force = 3.0 * PI * surface_energy * r;
        let a0 = (9.0 * PI * surface_energy * r * r / effective_modulus).cbrt();
        let critical_overlap = a0 * a0 / (2.0 * CBRT6 * r);
        Jkr {
            pull_off_force,
            equilibrium_radius: a0,
            equilibrium_overlap: a0 * a0 / (3.0 * r),
            critical_overlap,
            pull_off_distance: critical_overlap / 3f64.powf(2.0 / 3.0),
            reduced_radius: r,
            effective_modulus,
            g_per_overlap: r / (a0 * a0),
        }
    }

    /// Overlap at which a contact with the given detach rule breaks (a negative number, m).
    pub fn break_overlap(&self, detach: Detach) -> f64 {
        match detach {
            Detach::Displacement => -self.critical_overlap,
            Detach::Force => -self.pull_off_distance,
        }
    }

    /// Distance beyond touching at which the contact breaks (positive, m).
    pub fn break_distance(&self, detach: Detach) -> f64 {
        -self.break_overlap(detach)
    }

    /// True when a live contact at overlap δ must be destroyed before its force is evaluated.
    #[inline]
    pub fn breaks(&self, overlap: f64, detach: Detach) -> bool {
        match detach {
            Detach::Displacement => overlap < -self.critical_overlap,
            Detach::Force => overlap <= -self.pull_off_distance,
        }
    }

    /// Solver variable `u = sqrt(a/a0)` for overlap δ (m). For δ ≤ −δ_c returns `u_c` exactly.
    #[inline]
    pub fn root_u(&self, overlap: f64) -> f64 {
        let g = (overlap + self.critical_overlap) * self.g_per_overlap;
        if g <= 0.0 || g.is_nan() {
            return U_BREAK;
        }
        U_BREAK + solve_t(g)
    }

    /// As [`Jkr::root_u`], starting Newton from a guess (e.g. the previous step's u of the same
    /// contact; any value ≤ u_c means "no guess"). Newton on the convex, increasing h(t)
    /// overshoots to above the root from below, then converges monotonically, so any positive
    /// guess is safe; a close one needs one or two iterations.
    #[inline(always)]
    pub fn root_u_from(&self, overlap: f64, guess: f64) -> f64 {
        let g = (overlap + self.critical_overlap) * self.g_per_overlap;
        if g <= 0.0 || g.is_nan() {
            return U_BREAK;
        }
        let t_guess = guess - U_BREAK;
        let t0 = if t_guess > 0.0 {
            t_guess
        } else {
            upper_bound_t(g)
        };
        U_BREAK + newton_t(g, t0)
    }

    /// Contact radius a (m) at overlap δ (m) on the adhesive branch.
    #[inline]
    pub fn contact_radius(&self, overlap: f64) -> f64 {
        let u = self.root_u(overlap);
        self.equilibrium_radius * (u * u)
    }

    /// Normal force (N, repulsive positive) from the solver variable u.
    #[inline]
    pub fn force_from_u(&self, u: f64) -> f64 {
        let u3 = u * u * u;
        4.0 * self.pull_off_force * (u3 * u3 - u3)
    }

    /// Elastic + surface energy U (J, zero at a = 0) from the solver variable u.
    #[inline]
    pub fn potential_from_u(&self, u: f64) -> f64 {
        let u2 = u * u;
        let u4 = u2 * u2;
        let u3 = u2 * u;
        // (4/5)u^10 - (4/3)u^7 + (1/3)u^4 = u^4 ((4/5)u^6 - (4/3)u^3 + 1/3)
        let shape = u4 * ((0.8 * u3 - 4.0 / 3.0) * u3 + 1.0 / 3.0);
        4.0 * CBRT6 * self.pull_off_force * self.critical_overlap * shape
    }

    /// Normal force (N) at overlap δ (m).
    pub fn force(&self, overlap: f64) -> f64 {
        self.force_from_u(self.root_u(overlap))
    }

    /// Potential U (J) at overlap δ (m).
    pub fn potential(&self, overlap: f64) -> f64 {
        self.potential_from_u(self.root_u(overlap))
    }

    /// Overlap δ (m) for a contact radius a (m): `δ = a²/R − (2/3)·sqrt(a·a0³)/R`.
    pub fn overlap_of_radius(&self, a: f64) -> f64 {
        let x = a / self.equilibrium_radius;
        CBRT6 * self.critical_overlap * (2.0 * x * x - 4.0 / 3.0 * x.sqrt())
    }

    /// Potential (J) at the moment the contact is formed (δ → 0⁺): ≈ −0.8466 F_c δ_c.
    pub fn potential_at_touch(&self) -> f64 {
        self.potential(0.0)
    }

    /// Potential (J) at the break point of the given detach rule.
    pub fn potential_at_break(&self, detach: Detach) -> f64 {
        self.potential(self.break_overlap(detach))
    }

    /// Normal stiffness at equilibrium k_n = (6/5) E* a0 (N/m).
    pub fn equilibrium_stiffness(&self) -> f64 {
        1.2 * self.effective_modulus * self.equilibrium_radius
    }

    /// Energy needed to break an equilibrium contact, U(break) − U(δ0) (J).
    pub fn break_energy(&self, detach: Detach) -> f64 {
        self.potential_at_break(detach) - self.potential_from_u(1.0)
    }

    /// Energy lost in one make/break cycle, W = U(break) − U(touch) (J).
    pub fn cycle_loss(&self, detach: Detach) -> f64 {
        self.potential_at_break(detach) - self.potential_at_touch()
    }
}

/// The JKR constants in the form the scalar code combines them (same products, so the lane
/// kernel's force, potential and contact radius have its bits), and the break test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JkrLaneConstants {
    /// δ_c (m).
    pub critical_overlap: f64,
    /// R/a0² (1/m).
    pub g_per_overlap: f64,
    /// 4F_c (N): F = 4F_c (u⁶ − u³).
    pub force_scale: f64,
    /// 4·6^(1/3)·F_c·δ_c (J): U = that × u⁴((4/5)u⁶ − (4/3)u³ + 1/3).
    pub potential_scale: f64,
    /// a0 (m): a = a0 u².
    pub equilibrium_radius: f64,
    /// A live contact breaks below this overlap (m) ...
    pub break_overlap: f64,
    /// ... or at it (the force rule).
    pub break_inclusive: bool,
}

impl Jkr {
    /// The constants of the lane kernel for the detach rule `detach`.
    pub fn lane_constants(&self, detach: Detach) -> JkrLaneConstants {
        JkrLaneConstants {
            critical_overlap: self.critical_overlap,
            g_per_overlap: self.g_per_overlap,
            force_scale: 4.0 * self.pull_off_force,
            potential_scale: 4.0 * CBRT6 * self.pull_off_force * self.critical_overlap,
            equilibrium_radius: self.equilibrium_radius,
            break_overlap: self.break_overlap(detach),
            break_inclusive: matches!(detach, Detach::Force),
        }
    }
}

/// Largest root t ≥ 0 of `t²(t² + 4u_c t + 6u_c²) = g` for g > 0.
#[inline]
fn solve_t(g: f64) -> f64 {
    newton_t(g, upper_bound_t(g))
}

/// An upper bound of the root: t² · (…) ≥ 6u_c² t² and ≥ t⁴.
#[inline]
fn upper_bound_t(g: f64) -> f64 {
    const SIX_UC2: f64 = 6.0 * U_BREAK * U_BREAK;
    (g / SIX_UC2).sqrt().min(g.sqrt().sqrt())
}

/// The coefficients of h(t) and its derivatives in u_c, and the stop tolerance of
/// [`newton_t`] (shared with the lane kernel, `engine::forces::lanes`, which repeats its steps).
pub mod solver {
    use super::U_BREAK as UC;
    pub const SIX_UC2: f64 = 6.0 * UC * UC;
    pub const FOUR_UC: f64 = 4.0 * UC;
    pub const TWELVE_UC: f64 = 12.0 * UC;
    pub const TWELVE_UC2: f64 = 12.0 * UC * UC;
    pub const TWENTYFOUR_UC: f64 = 24.0 * UC;
    /// Predicted relative error of u below which the iteration stops.
    pub const TOL: f64 = 1e-14;
}

/// One Halley step, then Newton, on h(t) from t0 > 0.
///
/// With u = u_c + t: h' = 4(u³ − u_c³), h'' = 12u², h''' = 24u. Halley's step
/// `s = 2hh'/(2h'² − hh'')` leaves an error ≈ `(h''²/(4h'²) − h'''/(6h'))·s³`, whose first term
/// `36u⁴/h'²` is always the larger (their ratio is 9u³/(4(u³ − u_c³)) > 9/4), so the error is
/// below `36u⁴|s|³/h'²`; Newton's `s = h/h'` leaves ≈ `s²·h''/(2h')`. Iteration stops once the
/// predicted error is below 1e-14·u, i.e. a relative error of a = a0 u² below ≈ 2e-14, without
/// an extra iteration to confirm it.
///
/// From the previous step's root (the warm start) the one Halley step is enough while the root
/// moves by less than ≈ 1.5e-5 per step (against ≈ 7e-8 for a Newton step); after it, one Newton
/// step is enough up to moves of ≈ 1e-3. Halley is used only where `|h h''| ≤ h'²/2`: its step is
/// then within 2/3…2 of Newton's, with the same sign, so the safety argument of Newton on a
/// convex increasing h carries over; a cold start (from the upper bound) is usually outside that
/// basin and runs Newton. Public so that the lane-kernel probe (`benches/probes/lane_jkr.rs`)
/// checks its bits against this function, not a copy.
#[inline(always)]
pub fn newton_t(g: f64, t0: f64) -> f64 {
    use solver::*;
    const UC: f64 = U_BREAK;
    let mut t = t0;
    let mut first = true;
    for _ in 0..64 {
        let h = t * t * ((t + FOUR_UC) * t + SIX_UC2) - g;
        let dh = ((4.0 * t + TWELVE_UC) * t + TWELVE_UC2) * t;
        let d2h = (12.0 * t + TWENTYFOUR_UC) * t + TWELVE_UC2;
        let dh2 = dh * dh;
        let hd2 = h * d2h;
        let halley = first && hd2.abs() <= 0.5 * dh2;
        first = false;
        let step = if halley {
            2.0 * h * dh / (2.0 * dh2 - hd2)
        } else {
            h / dh
        };
        let next = t - step;
        // from below the first step may overshoot above the root; never leave t > 0
        if next <= 0.0 {
            t *= 0.5;
            continue;
        }
        let done = if halley {
            // 36u⁴|s|³/h'² ≤ TOL·u
            let us = (UC + t) * step.abs();
            36.0 * us * us * us <= TOL * dh2
        } else {
            d2h * step * step <= 2.0 * TOL * (UC + next) * dh
        };
        t = next;
        if done {
            break;
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{Material, PairProperties};

    fn silica() -> Jkr {
        let p = PairProperties::same(&Material::SILICA);
        Jkr::new(p.surface_energy, p.reduced_radius, p.effective_modulus)
    }

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn constants_are_consistent() {
        assert!((CBRT6 - 6f64.cbrt()).abs() < 1e-15);
        assert!((U_BREAK - 6f64.powf(-1.0 / 3.0)).abs() < 1e-15);
        let j = silica();
        // δ_po formula of physics.md §2 (via a_b) against 3^(-2/3) δ_c
        let r = j.reduced_radius;
        let e = j.effective_modulus;
        let gamma = 0.020;
        let a_b = (9.0 * PI * gamma * r * r / (4.0 * e)).cbrt();
        let dpo = -(a_b * a_b / r - 2.0 * (PI * gamma * a_b / e).sqrt());
        assert!(rel(j.pull_off_distance, dpo) < 1e-12);
        let dpo2 = (3.0 * PI * PI / 16.0).cbrt() * (r * gamma * gamma / (e * e)).cbrt();
        assert!(rel(j.pull_off_distance, dpo2) < 1e-12);
    }

    #[test]
    fn landmarks() {
        let j = silica();
        let fc = j.pull_off_force;
        assert!(rel(j.force(0.0), -8.0 / 9.0 * fc) <= 1e-9);
        assert!(rel(j.force(-j.pull_off_distance), -fc) <= 1e-9);
        assert!(rel(j.force(-j.critical_overlap), -5.0 / 9.0 * fc) <= 1e-9);
        assert!(j.force(j.equilibrium_overlap).abs() <= 1e-9 * fc);
        // minimum of the force curve is at -δ_po
        let mut fmin = f64::INFINITY;
        let mut at = 0.0;
        for k in 0..=100_000 {
            let d = -j.critical_overlap + k as f64 * 2.0 * j.critical_overlap / 100_000.0;
            let f = j.force(d);
            if f < fmin {
                fmin = f;
                at = d;
            }
        }
        assert!(rel(fmin, -fc) < 1e-8);
        assert!((at + j.pull_off_distance).abs() < 1e-4 * j.critical_overlap);
    }

    #[test]
    fn energies_of_physics_md() {
        let j = silica();
        let unit = j.pull_off_force * j.critical_overlap;
        assert!((j.potential_at_touch() / unit + 0.8466).abs() < 1e-4);
        assert!((j.cycle_loss(Detach::Displacement) / unit - 0.9355).abs() < 1e-4);
        assert!((j.cycle_loss(Detach::Force) / unit - 0.4620).abs() < 1e-4);
        assert!((j.break_energy(Detach::Displacement) / unit - 1.5426).abs() < 1e-4);
        assert!((j.break_energy(Detach::Force) / unit - 1.0691).abs() < 1e-4);
        let e_break = (4.0 / 45.0 + 0.8 * CBRT6) * unit;
        assert!(rel(j.break_energy(Detach::Displacement), e_break) < 1e-12);
        assert!((j.potential_at_break(Detach::Force) / unit + 0.3846).abs() < 1e-4);
    }

    #[test]
    fn force_is_minus_gradient_of_potential() {
        let j = silica();
        for &f in &[-0.9, -0.3, 0.0, 0.5, 1.2, 3.0, 30.0] {
            let d = f * j.critical_overlap;
            let h = 1e-6 * j.critical_overlap;
            let du = (j.potential(d + h) - j.potential(d - h)) / (2.0 * h);
            // U decreases as overlap grows under attraction: F = -dU/d(separation) = dU/dδ
            assert!(
                rel(du, j.force(d)) < 1e-6,
                "at δ/δc = {f}: {du} vs {}",
                j.force(d)
            );
        }
    }

    #[test]
    fn radius_round_trip() {
        let j = silica();
        for &x in &[U_BREAK * U_BREAK, 0.4, 0.7, 1.0, 2.0, 10.0] {
            let a = x * j.equilibrium_radius;
            let d = j.overlap_of_radius(a);
            assert!(rel(j.contact_radius(d), a) < 1e-12, "x = {x}");
        }
    }

    #[test]
    fn warm_start_from_any_guess_gives_the_cold_root() {
        let j = silica();
        for &f in &[-0.999999, -0.9, -0.3, 0.0, 1.2, 10.0, 900.0] {
            let d = f * j.critical_overlap;
            let cold = j.root_u(d);
            for &guess in &[0.0, 0.56, 0.9 * cold, cold, 1.1 * cold, 3.0, 50.0] {
                let warm = j.root_u_from(d, guess);
                assert!(
                    rel(warm * warm, cold * cold) < 1e-13,
                    "δ/δc {f} guess {guess}: {warm} vs {cold}"
                );
            }
        }
    }

    #[test]
    fn solver_never_returns_nan_past_break() {
        let j = silica();
        for &d in &[-j.critical_overlap * (1.0 + 1e-15), -1.0, f64::NEG_INFINITY] {
            assert_eq!(j.root_u(d), U_BREAK);
        }
        assert!(j.root_u(1e3 * j.critical_overlap).is_finite());
    }
}
