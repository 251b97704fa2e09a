//! LAMMPS-compatible tangential slots (physics.md §5): `tangential mindlin`, `rolling sds`,
//! `twisting marshall` and `twisting sds` of `pair_style granular`, as the Debian build of
//! LAMMPS 29 Sep 2021 update 2 (package 20220106.git7586adbb6a, `src/GRANULAR/pair_granular.cpp`)
//! computes them. Written from a reading of that source; SI units.
//!
//! Per step, for each enabled spring (sliding ξ_s, rolling ξ_r, twist φ):
//! 1. (history update) project the stored vector onto the tangent plane of the current n and
//!    rescale it to its old length, only when `|ξ·n|·k > 1e-10·F_crit` (k = current stiffness,
//!    F_crit = μ·F_n,crit of that spring); then add `v dt` (φ: no projection, add `Ω_t dt`);
//! 2. trial force `−kξ − γv`; when its magnitude exceeds F_crit the stored value is reset to
//!    `−(F_crit f̂ + γv)/k` and the force scaled to F_crit (if the stored value is exactly zero
//!    the force is set to zero instead and the history left at zero: source behaviour).
//!
//! Critical normal force: `F_n,crit = |F_ne + 2F_c|` for JKR (no damping term), and for the
//! non-adhesive normals (`pull_off_force == 0.0`, Hertz) `|F_ne + F_d|` with the normal damping
//! force `F_d = −c (v_i − v_j)·n` included (LAMMPS `Fntot`; its `limit_damping` clip is not
//! modelled). Choice: the adhesive branch is selected by `pull_off_force > 0`, so a JKR pair with
//! γ = 0 would take the Hertz-like branch (differs from LAMMPS only when damping is on).
//!
//! Setup call: LAMMPS evaluates the pair style once in `run` setup with `historyupdate = false`
//! (no projection, no increment, but the caps and their resets ARE applied). Passing
//! `kin.dt == 0.0` reproduces that call exactly.
//!
//! Where the source differs from physics.md §5 or its own documentation (the source is followed):
//! - the twisting reset uses the sign of the twist RATE: `φ = (M_crit sign(Ω_t) − γΩ_t)/k`,
//!   torque `−M_crit sign(Ω_t)`, even when the trial torque had the other sign (it flips), and
//!   zero torque/history for Ω_t = 0 (the .rst writes `min(μF, τ₀)`);
//! - the reset keeps the damping term, so when γv > F_crit (e.g. near a break) it puts energy
//!   INTO the spring (booked as a negative loss);
//! - twisting has no projection; sliding/rolling histories lying along n are zeroed;
//! - the .rst writes v_roll = −R(Ω_i − Ω_j) × n with F = kξ − γv; the source uses
//!   +R(Ω_i − Ω_j) × n with −kξ − γv (same physics);
//! - not in this file but met while checking: `fix neigh/history` NEGATES every history value
//!   when a pair changes owner order (i ↔ j after the default `atom_modify sort 1000`, or atom
//!   migration). Right for the sliding displacement, wrong for the rolling and twist histories
//!   (symmetric under i ↔ j): LAMMPS then flips those torques. Decks compared with us need
//!   `atom_modify sort 0 0.0` (serial).
//!
//! Energy booking. Notation per spring and step: k = CURRENT stiffness, k₀ = stiffness of the
//! previous step, ξ₀ history on entry, ξ_p after the projection, ξ₁ after the increment
//! (ξ₁ − ξ_p = v dt), ξ_n after the cap, F the applied force and F_d = F + kξ_n its damper part
//! (= −γv, also at the cap: the reset keeps F = −kξ_n − γv). Reference: the work the tangential
//! forces and torques do on the particles under velocity Verlet, i.e. the trapezoid rule
//! ½(F_{n−1} + F_n)·Δx_n, with the previous force taken as −k₀ξ₀ + F_d.
//! - `stored` += ½k|ξ_n|² of each enabled spring (+=, so that several slot families can share
//!   one `ContactEnergy`: the caller zeroes it per contact and step);
//! - `stiffness_change` += ½(k₀ − k) ξ_p·ξ₁: the energy the spring LOSES because its stiffness
//!   changed (mindlin k = k_t a, marshall k = ½k_t a³; negative when the contact stiffens). It is
//!   booked with the dissipation sign, so that K + U + stored + Σ(all channels) is conserved; it is
//!   ½|ξ|²Δk at fixed history to O(dt²) per step, and exactly the trapezoid balance of the spring.
//!   k₀ comes from the contact radius of the previous step: `kin.previous_contact_radius` when
//!   the caller has it (the engine for JKR, whose solver keeps u = sqrt(a/a0) per contact), else
//!   reconstructed from the nve/sphere drift `x_ij(t) = d n − dt (v_i − v_j)` and the δ(a)
//!   relation of the normal model (JKR, or Hertz as its A = 0 case). With the reconstruction, a
//!   driver that holds positions fixed while prescribing a NORMAL velocity books a spurious value
//!   here (the forces are unaffected);
//! - the per-effect channel (`sliding` / `rolling` / `twisting`) += cap loss
//!   `½k(ξ₁ − ξ_n)·(ξ_p + ξ_n)` (zero below the cap) + damping work `−F_d·v dt` + projection
//!   loss `½k(|ξ₀|² − |ξ_p|²)` (zero unless ξ₀ ∥ n, where the source zeroes the history);
//! - `sliding` also gets the lever-arm term `−½(F_prev + F)·(v_applied − v_t,rel) dt`: LAMMPS
//!   builds v_t,rel with the full radii but applies the torques with the arms r − δ/2 (and keeps
//!   the normal component of ξ below the projection threshold), so the force does work the
//!   spring never sees (bounded, O(δ/r) of the spin energy). The trapezoid form matters: with F
//!   alone this term drifts by O(dt) (the half-step ω it uses is correlated with F).
//! - `energy.cap` is left untouched: every cap loss goes to its per-effect channel.
//!
//! With this booking, stored + booked channels equals the work done on the particles by the
//! tangential forces and torques exactly for a constant stiffness below the caps (trapezoid
//! rule), and up to O(dt) otherwise (damping work and the previous-force estimate are first
//! order; a free two-body run with all slots measured O(dt²) without damping, O(dt) with it).

use nalgebra::Vector3;

use super::tangential::{SlotInput, TangentialFamily, LAMMPS};
use super::twisting::{TwistFamily, TwistInput, TwistingModel};
use super::{
    ContactEnergy, ContactForces, ContactKinematics, ContactModel, PairParams, Rolling, Sliding,
    Twisting,
};
use crate::material::PairProperties;

/// `EPSILON` of pair_granular.cpp: the frame update (projection) threshold, relative to F_crit.
const FRAME_EPSILON: f64 = 1e-10;

/// Run-constant LAMMPS-family slots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LammpsSlots {
    pub sliding: Option<Sliding>,
    pub rolling: Option<Rolling>,
    pub twisting: Option<Twisting>,
}

impl LammpsSlots {
    /// The LAMMPS-family slots of a contact model (the other families' laws become `None`).
    pub fn from_model(model: &ContactModel) -> Self {
        LammpsSlots {
            sliding: model
                .sliding
                .filter(|s| s.family() == TangentialFamily::Lammps),
            rolling: model
                .rolling
                .filter(|r| r.family() == TangentialFamily::Lammps),
            twisting: model.twisting.filter(|t| t.family() == TwistFamily::Lammps),
        }
    }

    /// True when no LAMMPS-family slot is enabled.
    pub fn is_empty(&self) -> bool {
        let t = self
            .twisting
            .is_some_and(|t| t.family() == TwistFamily::Lammps);
        !(self.sliding.is_some() || self.rolling.is_some() || t)
    }
}

/// Result of one vector spring-dashpot-slider step.
pub struct VectorStep {
    /// Force (sliding) or pseudo-force (rolling) (N).
    pub force: Vector3<f64>,
    /// Cap + damping + projection loss (J).
    pub loss: f64,
    /// ½(k₀ − k)ξ_p·ξ₁ (J).
    pub stiffness_loss: f64,
    /// ½k|ξ_n|² (J).
    pub stored: f64,
    /// Damper part F + kξ_n of the force (N).
    pub damper: Vector3<f64>,
}

/// One step of the LAMMPS vector spring (`tangential mindlin`, `rolling sds`, and a new
/// LAMMPS-family law with a vector history): project/rescale the history `xi` onto the plane of
/// `n`, increment by `v dt` (none at set-up, `dt == 0`), trial force `−kξ − γv`, cap/reset at
/// `f_crit` (module doc). `k`, `k_prev`: current and previous stiffness (N/m), `gamma` (kg/s).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn vector_spring(
    xi: &mut Vector3<f64>,
    n: &Vector3<f64>,
    v: &Vector3<f64>,
    dt: f64,
    k: f64,
    k_prev: f64,
    gamma: f64,
    f_crit: f64,
) -> VectorStep {
    let xi0 = *xi;
    let xi0_sq = xi0.norm_squared();
    let mut proj_loss = 0.0;
    let xi_p;
    if dt != 0.0 {
        let along = xi0.dot(n);
        let mut p = xi0;
        if along.abs() * k > FRAME_EPSILON * f_crit {
            p -= along * n;
            let prj = p.norm();
            // rescale to the old length; a history lying along n is zeroed (source: scalefac = 0)
            let scale = if prj > 0.0 { xi0_sq.sqrt() / prj } else { 0.0 };
            p *= scale;
            proj_loss = 0.5 * k * (xi0_sq - p.norm_squared());
        }
        xi_p = p;
        *xi = p + v * dt;
    } else {
        xi_p = xi0;
    }
    let xi1 = *xi;
    let trial = -k * xi1 - gamma * v;
    let mag = trial.norm();
    let force = if mag > f_crit {
        if xi1.norm_squared() != 0.0 {
            let dir = trial / mag;
            *xi = -(f_crit * dir + gamma * v) / k;
            trial * (f_crit / mag)
        } else {
            Vector3::zeros()
        }
    } else {
        trial
    };
    let xin = *xi;
    let cap_loss = 0.5 * k * (xi1 - xin).dot(&(xi_p + xin));
    let damper = force + k * xin;
    let damp_loss = -damper.dot(v) * dt;
    VectorStep {
        force,
        loss: proj_loss + cap_loss + damp_loss,
        stiffness_loss: 0.5 * (k_prev - k) * xi_p.dot(&xi1),
        stored: 0.5 * k * xin.norm_squared(),
        damper,
    }
}

/// What [`previous_contact_radius`] needs of the contact kinematics (SI).
#[derive(Clone, Copy)]
struct PreviousStepGeometry {
    contact_radius: f64,
    dt: f64,
    rel_velocity: Vector3<f64>,
    distance: f64,
    normal: Vector3<f64>,
    overlap: f64,
}

/// Contact radius of the previous step (m), for the stiffness-change booking.
///
/// The nve/sphere drift gives the previous separation `d n − dt w` (w = v_i − v_j), hence
/// δ_prev. The normal laws have `Rδ = a² − (2/3)A√a` (JKR: A = a0^(3/2); Hertz: A = 0); A is
/// taken from the current (a, δ), and the quartic in s = √a is solved by Newton from the current
/// s (the step is tiny); near the JKR fold the exact JKR solver is used instead.
///
/// The kinematics are passed as values, not as `&ContactKinematics`: a reference would make the
/// caller's kinematics escape into this (not inlined) function and be built in memory in the
/// pair loop, rotation matrices included.
#[inline(never)]
fn previous_contact_radius(
    props: &PairProperties,
    pull_off_force: f64,
    geometry: PreviousStepGeometry,
) -> f64 {
    let PreviousStepGeometry {
        contact_radius: a,
        dt,
        rel_velocity: w,
        distance: d,
        normal,
        overlap,
    } = geometry;
    if dt == 0.0 || a <= 0.0 {
        return a;
    }
    let r = props.reduced_radius;
    let d_prev = (d * normal - dt * w).norm();
    // δ − δ_prev = d_prev − d, written without cancellation
    let d_delta = (dt * dt * w.norm_squared() - 2.0 * d * dt * w.dot(&normal)) / (d_prev + d);
    if d_delta == 0.0 {
        return a;
    }
    let s0 = a.sqrt();
    let big_a = 1.5 * (a * a - r * overlap) / s0;
    let slope0 = 4.0 * s0 * s0 * s0 - 2.0 / 3.0 * big_a;
    if slope0 > s0 * s0 * s0 && slope0.is_finite() {
        // g(s0 + e) = R Δδ + e[(s + s0)(s² + s0²) − (2/3)A] = 0
        let mut e = 0.0f64;
        for _ in 0..4 {
            let s = s0 + e;
            let g = r * d_delta + e * ((s + s0) * (s * s + s0 * s0) - 2.0 / 3.0 * big_a);
            let slope = 4.0 * s * s * s - 2.0 / 3.0 * big_a;
            let step = g / slope;
            e -= step;
            if step.abs() <= 1e-16 * s0 {
                break;
            }
        }
        let s = s0 + e;
        // a_prev = s², via a − a_prev = −e(2 s0 + e)
        a + e * (s + s0)
    } else if pull_off_force > 0.0 {
        super::Jkr::new(props.surface_energy, r, props.effective_modulus)
            .contact_radius(overlap - d_delta)
    } else {
        a
    }
}

/// One step for a live contact. `pull_off_force` is F_c = 3πγR for JKR, 0.0 for non-adhesive
/// normals. `shared` gives G* etc. Histories are Some exactly when the corresponding slot is
/// enabled with a law that keeps one. The sliding law (`mindlin`, `sliding/mindlin.rs`), then the
/// rolling law (`sds`, `rolling/sds.rs`) of the LAMMPS family are evaluated with the critical
/// normal force and the previous contact radius ([`SlotInput`]). The twisting law `twisting` (with its pair constants `twisting_pair`) is evaluated
/// last, with the critical normal force, the previous contact radius and the mindlin
/// coefficients ([`TwistInput`]), when it is of the LAMMPS family and `twist_history` is given.
/// Forces and torques are ADDED to `forces` (force on j = −force_i, applied by the caller;
/// torque_j is what LAMMPS applies to j with its own arm r_j − δ/2); energies are ADDED to
/// `energy` as in the module doc. `kin.dt == 0.0` is the LAMMPS setup call (no history update).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn evaluate<Tw: TwistingModel>(
    slots: &LammpsSlots,
    shared: &PairParams,
    pull_off_force: f64,
    kin: &ContactKinematics,
    sliding_history: Option<&mut Vector3<f64>>,
    rolling_history: Option<&mut Vector3<f64>>,
    twisting: &Tw,
    twisting_pair: &Tw::Pair,
    twist_history: Option<&mut f64>,
    forces: &mut ContactForces,
    energy: &mut ContactEnergy,
) {
    let props = &shared.props;
    // (a Wada-family twisting law is evaluated by the Wada pass)
    let lammps_twist = Tw::ACTIVE && !Tw::WADA_FAMILY;
    let n = kin.normal;
    let dt = kin.dt;
    let a = kin.contact_radius;
    let c_n = kin.normal_damping_coefficient;
    let v_rel = kin.rel_velocity;
    let v_n = v_rel.dot(&n);

    // Critical normal force (Fncrit of the source).
    let f_ncrit = if pull_off_force > 0.0 {
        (kin.normal_elastic_force + 2.0 * pull_off_force).abs()
    } else {
        (kin.normal_elastic_force - c_n * v_n).abs()
    };

    // what the sliding law hands a twisting law that takes its coefficients (marshall)
    let twist_coefficients = slots
        .sliding
        .and_then(|s| s.twist_coefficients(shared, c_n));
    let twist_needs_prev = lammps_twist && Tw::NEEDS_PREVIOUS_RADIUS;

    // Previous contact radius: only the a-dependent springs with a non-zero history need it.
    let nonzero =
        |h: &Option<&mut Vector3<f64>>| h.as_deref().is_some_and(|x| x.norm_squared() != 0.0);
    let need_prev = (slots.sliding.is_some_and(|s| s.needs_previous_radius())
        && nonzero(&sliding_history))
        || (slots.rolling.is_some_and(|r| r.needs_previous_radius()) && nonzero(&rolling_history))
        || (twist_needs_prev && twist_history.as_deref().is_some_and(|&p| p != 0.0));
    let a_prev = if !need_prev || dt == 0.0 {
        a
    } else if let Some(a_prev) = kin.previous_contact_radius {
        a_prev
    } else {
        previous_contact_radius(
            props,
            pull_off_force,
            PreviousStepGeometry {
                contact_radius: kin.contact_radius,
                dt: kin.dt,
                rel_velocity: kin.rel_velocity,
                distance: kin.distance,
                normal: kin.normal,
                overlap: kin.overlap,
            },
        )
    };
    let input = SlotInput {
        critical_normal_force: f_ncrit,
        previous_contact_radius: a_prev,
        tangential_stiffness: 0.0,
        previous_tangential_stiffness: 0.0,
    };

    // ---- sliding (mindlin), then rolling (sds): the model's LAMMPS-family laws ----
    if let Some(s) = slots.sliding {
        s.evaluate_in::<LAMMPS>(shared, kin, &input, sliding_history, forces, energy);
    }
    if let Some(r) = slots.rolling {
        r.evaluate_in::<LAMMPS>(shared, kin, &input, rolling_history, forces, energy);
    }

    // ---- twisting: the model's LAMMPS-family law (marshall, sds) ----
    if lammps_twist {
        if let Some(phi) = twist_history {
            let input = TwistInput {
                critical_normal_force: f_ncrit,
                previous_contact_radius: a_prev,
                mindlin: twist_coefficients,
            };
            twisting.evaluate(twisting_pair, shared, kin, &input, phi, forces, energy);
        }
    }
}

/// Coefficients of one step of the LAMMPS twisting spring-dashpot-slider (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwistCoefficients {
    /// Current stiffness k (N m/rad).
    pub stiffness: f64,
    /// Stiffness of the previous step k₀ (N m/rad), for the stiffness-change booking.
    pub previous_stiffness: f64,
    /// Damping γ (N m s/rad).
    pub damping: f64,
    /// Friction μ (m): the torque cap is μ F_n,crit.
    pub friction: f64,
}

/// One step of the LAMMPS twisting spring (`twisting marshall` and `twisting sds`): increment
/// the twist by `Ω_t dt` (no projection; none at set-up, `kin.dt == 0`), trial torque
/// `−kφ − γΩ_t`, reset to the cap with the sign of the twist RATE (module doc), torques ∓M n on
/// i and j; energies booked as in the module doc. `f_ncrit` is the critical normal force (N).
#[inline(always)]
pub fn twist_spring(
    c: TwistCoefficients,
    f_ncrit: f64,
    kin: &ContactKinematics,
    phi: &mut f64,
    forces: &mut ContactForces,
    energy: &mut ContactEnergy,
) {
    let TwistCoefficients {
        stiffness: k,
        previous_stiffness: k_prev,
        damping: gamma,
        friction: mu,
    } = c;
    let n = kin.normal;
    let dt = kin.dt;
    let omega_rel = kin.omega_i - kin.omega_j;
    let rate = omega_rel.dot(&n);
    let phi0 = *phi;
    if dt != 0.0 {
        *phi += rate * dt;
    }
    let phi1 = *phi;
    let trial = -k * phi1 - gamma * rate;
    let m_crit = mu * f_ncrit;
    let torque = if trial.abs() > m_crit {
        // sign of the twist RATE, not of the torque (source); zero rate gives zero torque
        let sign = if rate > 0.0 {
            1.0
        } else if rate < 0.0 {
            -1.0
        } else {
            0.0
        };
        *phi = (m_crit * sign - gamma * rate) / k;
        -m_crit * sign
    } else {
        trial
    };
    let phin = *phi;
    forces.torque_i += torque * n;
    forces.torque_j -= torque * n;
    let cap_loss = 0.5 * k * (phi1 - phin) * (phi0 + phin);
    let damp_loss = -(torque + k * phin) * rate * dt;
    energy.twisting += cap_loss + damp_loss;
    energy.stiffness_change += 0.5 * (k_prev - k) * phi0 * phi1;
    energy.stored += 0.5 * k * phin * phin;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{
        ContactModel, Damping, Detach, Jkr, MarshallTwisting, MindlinSliding, NoTwisting,
        PairParams, SdsRolling, SdsTwisting, WadaSliding,
    };
    use crate::material::Material;
    use nalgebra::Matrix3;

    const DT: f64 = 1e-10;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    fn vrel(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        (a - b).norm() / b.norm()
    }

    /// Silica pair of radii (r_i, r_j) and its JKR constants.
    fn pair(ri: f64, rj: f64) -> (PairProperties, Jkr) {
        let m = Material::SILICA;
        let p = PairProperties::mix(&m, ri, &m, rj);
        let j = Jkr::new(p.surface_energy, p.reduced_radius, p.effective_modulus);
        (p, j)
    }

    /// Kinematics at fixed positions (JKR normal at overlap δ).
    fn kin(p: &PairProperties, j: &Jkr, overlap: f64, normal: Vector3<f64>) -> ContactKinematics {
        ContactKinematics {
            normal: normal.normalize(),
            distance: p.radius_i + p.radius_j - overlap,
            overlap,
            rel_velocity: Vector3::zeros(),
            omega_i: Vector3::zeros(),
            omega_j: Vector3::zeros(),
            radius_i: p.radius_i,
            radius_j: p.radius_j,
            rotation_i: Matrix3::identity(),
            rotation_j: Matrix3::identity(),
            contact_radius: j.contact_radius(overlap),
            previous_contact_radius: None,
            normal_elastic_force: j.force(overlap),
            normal_damping_coefficient: 0.0,
            cap_normal_force: 0.0,
            dt: DT,
        }
    }

    fn mindlin(damping_ratio: f64, friction: f64) -> Sliding {
        Sliding::Mindlin(MindlinSliding {
            stiffness: None,
            damping_ratio,
            friction,
        })
    }

    #[derive(Default)]
    struct Hist {
        s: Vector3<f64>,
        r: Vector3<f64>,
        t: f64,
    }

    /// One call with every history present (unused ones stay untouched).
    fn step(
        slots: &LammpsSlots,
        p: &PairProperties,
        fc: f64,
        k: &ContactKinematics,
        h: &mut Hist,
    ) -> (ContactForces, ContactEnergy) {
        let mut f = ContactForces::default();
        let mut e = ContactEnergy::default();
        // (only the properties of the shared constants are read)
        let shared = PairParams::new(*p, 0.17, &ContactModel::jkr(Detach::Force));
        let (hs, hr, ht) = (Some(&mut h.s), Some(&mut h.r), Some(&mut h.t));
        let (f_, e_) = (&mut f, &mut e);
        match slots.twisting {
            Some(Twisting::Marshall(m)) => {
                evaluate(slots, &shared, fc, k, hs, hr, &m, &(), ht, f_, e_)
            }
            Some(Twisting::Sds(m)) => evaluate(slots, &shared, fc, k, hs, hr, &m, &(), ht, f_, e_),
            _ => evaluate(slots, &shared, fc, k, hs, hr, &NoTwisting, &(), ht, f_, e_),
        }
        (f, e)
    }

    fn any_perp(n: &Vector3<f64>) -> Vector3<f64> {
        n.cross(&Vector3::new(0.3, -0.7, 0.2)).normalize()
    }

    // ---------- 1. small displacements against the closed forms ----------

    #[test]
    fn mindlin_small_displacement_is_8g_a_xi() {
        let (p, j) = pair(0.6e-6, 0.4e-6);
        let d0 = j.equilibrium_overlap;
        let n = Vector3::new(1.0, 2.0, -0.5).normalize();
        let t = any_perp(&n);
        let slots = LammpsSlots {
            sliding: Some(mindlin(0.0, 0.5)),
            rolling: None,
            twisting: None,
        };
        let mut k = kin(&p, &j, d0, n);
        k.rel_velocity = 1e-4 * t + 3e-5 * n; // the normal part must not enter
        let mut h = Hist::default();
        let steps = 50;
        let mut f = ContactForces::default();
        for _ in 0..steps {
            f = step(&slots, &p, j.pull_off_force, &k, &mut h).0;
        }
        let xi = 1e-4 * steps as f64 * DT * t;
        let expected = -8.0 * p.effective_shear_modulus * k.contact_radius * xi;
        assert!(
            vrel(&f.force_i, &expected) < 1e-12,
            "{:?} vs {expected:?}",
            f.force_i
        );
        assert!(vrel(&h.s, &xi) < 1e-12);
        // torques: arm r − δ/2 on both bodies, both −arm·(n × F)
        let nxf = n.cross(&f.force_i);
        let ti = -(p.radius_i - 0.5 * d0) * nxf;
        let tj = -(p.radius_j - 0.5 * d0) * nxf;
        assert!(vrel(&f.torque_i, &ti) < 1e-14 && vrel(&f.torque_j, &tj) < 1e-14);
        // damping adds −x_γ,t c v_t,rel
        let c = 3e-7;
        let slots_d = LammpsSlots {
            sliding: Some(mindlin(0.7, 0.5)),
            ..slots
        };
        k.normal_damping_coefficient = c;
        let mut h = Hist::default();
        let (f, _) = step(&slots_d, &p, j.pull_off_force, &k, &mut h);
        let kt = 8.0 * p.effective_shear_modulus * k.contact_radius;
        let expected = -kt * 1e-4 * DT * t - 0.7 * c * 1e-4 * t;
        assert!(vrel(&f.force_i, &expected) < 1e-12);
        // explicit stiffness in Pa replaces 8G*
        let slots_k = LammpsSlots {
            sliding: Some(Sliding::Mindlin(MindlinSliding {
                stiffness: Some(1e10),
                damping_ratio: 0.0,
                friction: 0.5,
            })),
            ..slots
        };
        let mut h = Hist::default();
        let (f, _) = step(&slots_k, &p, j.pull_off_force, &k, &mut h);
        let expected = -1e10 * k.contact_radius * 1e-4 * DT * t;
        assert!(vrel(&f.force_i, &expected) < 1e-12);
    }

    #[test]
    fn sds_rolling_small_rotation() {
        let (p, j) = pair(0.6e-6, 0.6e-6);
        let d0 = j.equilibrium_overlap;
        let n = Vector3::new(-1.0, 0.2, 0.1).normalize();
        let e = any_perp(&n);
        let (k_roll, mu_roll) = (0.754, 5.33e-3);
        let slots = LammpsSlots {
            sliding: Some(mindlin(0.0, 0.5)),
            rolling: Some(Rolling::Sds(SdsRolling {
                stiffness: k_roll,
                damping: 0.0,
                friction: mu_roll,
            })),
            twisting: None,
        };
        let mut k = kin(&p, &j, d0, n);
        let w = 500.0;
        k.omega_i = w * e;
        k.omega_j = -w * e;
        let mut h = Hist::default();
        let steps = 40;
        let mut f = ContactForces::default();
        for _ in 0..steps {
            f = step(&slots, &p, j.pull_off_force, &k, &mut h).0;
        }
        let r = p.reduced_radius;
        let theta = 2.0 * w * steps as f64 * DT;
        // ξ_r = R θ (e × n), F_r = −k ξ_r, torque_i = R n × F_r, magnitude k R² θ
        let xi = r * theta * e.cross(&n);
        assert!(vrel(&h.r, &xi) < 1e-12);
        let ti = r * n.cross(&(-k_roll * xi));
        assert!(vrel(&f.torque_i, &ti) < 1e-12);
        assert!(rel(f.torque_i.norm(), k_roll * r * r * theta) < 1e-12);
        assert!(vrel(&f.torque_j, &(-ti)) < 1e-14);
        // restoring: opposes the relative rotation
        assert!(f.torque_i.dot(&(k.omega_i - k.omega_j)) < 0.0);
        // pure counter-rotation of equal spheres does not slide
        assert!(f.force_i.norm() < 1e-20 && h.s.norm() < 1e-30);
    }

    #[test]
    fn twisting_small_angle() {
        let (p, j) = pair(0.6e-6, 0.6e-6);
        let d0 = j.equilibrium_overlap;
        let n = Vector3::new(0.2, 1.0, 0.3).normalize();
        let w = 800.0;
        let steps = 30;
        let phi = 2.0 * w * steps as f64 * DT;
        for twisting in [
            Twisting::Marshall(MarshallTwisting),
            Twisting::Sds(SdsTwisting {
                stiffness: 5e-14,
                damping: 0.0,
                friction: 3e-9,
            }),
        ] {
            let slots = LammpsSlots {
                sliding: Some(mindlin(0.0, 0.5)),
                rolling: None,
                twisting: Some(twisting),
            };
            let mut k = kin(&p, &j, d0, n);
            k.omega_i = w * n;
            k.omega_j = -w * n;
            let mut h = Hist::default();
            let mut f = ContactForces::default();
            for _ in 0..steps {
                f = step(&slots, &p, j.pull_off_force, &k, &mut h).0;
            }
            assert!(rel(h.t, phi) < 1e-12);
            let a = k.contact_radius;
            let k_tw = match twisting {
                Twisting::Marshall(MarshallTwisting) => {
                    0.5 * (8.0 * p.effective_shear_modulus * a) * a * a
                }
                Twisting::Sds(SdsTwisting { stiffness, .. }) => stiffness,
                _ => unreachable!(),
            };
            let ti = -k_tw * phi * n;
            assert!(vrel(&f.torque_i, &ti) < 1e-12, "{twisting:?}");
            assert!(vrel(&f.torque_j, &(-ti)) < 1e-14);
            assert!(f.force_i.norm() == 0.0);
        }
    }

    // ---------- 2. limits (caps), with damping ----------

    #[test]
    fn mindlin_cap_with_damping_jkr_and_hertz() {
        let (p, j) = pair(0.6e-6, 0.6e-6);
        let n = Vector3::new(0.0, 0.0, 1.0);
        let t = Vector3::<f64>::new(1.0, 1.0, 0.0).normalize();
        let (ratio, mu) = (0.5, 0.4);
        let c = 2e-7;
        let slots = LammpsSlots {
            sliding: Some(mindlin(ratio, mu)),
            rolling: None,
            twisting: None,
        };
        // JKR: F_crit = μ|F_ne + 2F_c| (no damping term), at a compressed overlap (F_ne > 0)
        let overlap = 2.0 * j.equilibrium_overlap;
        let mut k = kin(&p, &j, overlap, n);
        let v = 0.01 * t;
        k.rel_velocity = v - 0.003 * n;
        k.normal_damping_coefficient = c;
        assert!(k.normal_elastic_force > 0.0);
        for (fc, f_crit) in [
            (
                j.pull_off_force,
                mu * (k.normal_elastic_force + 2.0 * j.pull_off_force).abs(),
            ),
            // Hertz branch: F_crit = μ|F_ne + F_d|, F_d = −c (v·n) (LAMMPS Fntot)
            (0.0, mu * (k.normal_elastic_force + c * 0.003).abs()),
        ] {
            let mut h = Hist::default();
            let mut f = ContactForces::default();
            let mut e_sl = 0.0;
            let mut capped_at: Option<usize> = None;
            let kt = 8.0 * p.effective_shear_modulus * k.contact_radius;
            let eta = ratio * c;
            for s in 0..20_000 {
                let (ff, e) = step(&slots, &p, fc, &k, &mut h);
                f = ff;
                e_sl += e.sliding;
                if capped_at.is_none() && f.force_i.norm() >= f_crit * (1.0 - 1e-12) {
                    capped_at = Some(s);
                }
            }
            let s_cap = capped_at.expect("cap reached");
            // below the cap the force is the elastic + damping closed form
            let xi_cap = (f_crit - eta * v.norm()) / kt;
            let s_expected = (xi_cap / (v.norm() * DT)).ceil() as usize - 1;
            assert!(s_cap.abs_diff(s_expected) <= 1, "{s_cap} vs {s_expected}");
            assert!(rel(f.force_i.norm(), f_crit) < 1e-12);
            assert!(vrel(&f.force_i, &(-f_crit * t)) < 1e-12);
            // reset: ξ = −(F_crit f̂ + η v)/k, so that −kξ − ηv is the capped force
            let xi = -(f_crit * (-t) + eta * v) / kt;
            assert!(vrel(&h.s, &xi) < 1e-12);
            assert!(vrel(&(-kt * h.s - eta * v), &f.force_i) < 1e-12);
            assert!(e_sl > 0.0);
        }
    }

    #[test]
    fn sds_rolling_cap_with_damping() {
        let (p, j) = pair(0.6e-6, 0.6e-6);
        let n = Vector3::new(1.0, 0.0, 0.0);
        let (k_roll, g_roll, mu_roll) = (0.754, 2e-9, 5.33e-3);
        let slots = LammpsSlots {
            sliding: None,
            rolling: Some(Rolling::Sds(SdsRolling {
                stiffness: k_roll,
                damping: g_roll,
                friction: mu_roll,
            })),
            twisting: None,
        };
        let overlap = 0.5 * j.equilibrium_overlap;
        let mut k = kin(&p, &j, overlap, n);
        k.omega_i = Vector3::new(0.0, 0.0, 4e3);
        k.omega_j = Vector3::new(0.0, 0.0, -1e3);
        let r = p.reduced_radius;
        let v_roll = r * (k.omega_i - k.omega_j).cross(&n);
        let mut h = Hist::default();
        let mut f = ContactForces::default();
        for _ in 0..20_000 {
            f = step(&slots, &p, j.pull_off_force, &k, &mut h).0;
        }
        let f_rcrit = mu_roll * (k.normal_elastic_force + 2.0 * j.pull_off_force).abs();
        assert!(rel(f.torque_i.norm(), r * f_rcrit) < 1e-12);
        let fr_dir = -v_roll.normalize();
        assert!(vrel(&f.torque_i, &(r * n.cross(&(f_rcrit * fr_dir)))) < 1e-12);
        assert!(vrel(&f.torque_j, &(-f.torque_i)) < 1e-14);
        let xi = -(f_rcrit * fr_dir + g_roll * v_roll) / k_roll;
        assert!(vrel(&h.r, &xi) < 1e-12);
        assert!(f.force_i.norm() == 0.0);
    }

    #[test]
    fn twisting_caps_sign_of_rate() {
        let (p, j) = pair(0.6e-6, 0.6e-6);
        let n = Vector3::new(0.0, 1.0, 0.0);
        let (ratio, mu) = (0.5, 0.5);
        let c = 1e-7;
        let fc = j.pull_off_force;
        let overlap = 2.0 * j.equilibrium_overlap;
        for twisting in [
            Twisting::Marshall(MarshallTwisting),
            Twisting::Sds(SdsTwisting {
                stiffness: 5e-14,
                damping: 1e-21,
                friction: 3e-9,
            }),
        ] {
            let slots = LammpsSlots {
                sliding: Some(mindlin(ratio, mu)),
                rolling: None,
                twisting: Some(twisting),
            };
            for sign in [1.0, -1.0] {
                let mut k = kin(&p, &j, overlap, n);
                k.normal_damping_coefficient = c;
                let rate = sign * 2e4;
                k.omega_i = 0.5 * rate * n;
                k.omega_j = -0.5 * rate * n;
                let a = k.contact_radius;
                let fncrit = (k.normal_elastic_force + 2.0 * fc).abs();
                let (k_tw, g_tw, m_crit) = match twisting {
                    Twisting::Marshall(MarshallTwisting) => {
                        let kt = 8.0 * p.effective_shear_modulus * a;
                        (
                            0.5 * kt * a * a,
                            0.5 * ratio * c * a * a,
                            2.0 / 3.0 * a * mu * fncrit,
                        )
                    }
                    Twisting::Sds(SdsTwisting {
                        stiffness,
                        damping,
                        friction,
                    }) => (stiffness, damping, friction * fncrit),
                    _ => unreachable!(),
                };
                let mut h = Hist::default();
                let mut f = ContactForces::default();
                for _ in 0..200_000 {
                    f = step(&slots, &p, fc, &k, &mut h).0;
                }
                // at the cap: torque = −M_crit sign(rate) n, φ = (M_crit sign − γω)/k
                let ti = -m_crit * sign * n;
                assert!(vrel(&f.torque_i, &ti) < 1e-12, "{twisting:?} {sign}");
                assert!(vrel(&f.torque_j, &(-ti)) < 1e-14);
                assert!(rel(h.t, (m_crit * sign - g_tw * rate) / k_tw) < 1e-12);
                // now the rate stops while the critical torque drops (overlap → 0): torque 0, φ 0
                let mut k0 = kin(&p, &j, 0.0, n);
                k0.normal_damping_coefficient = c;
                let a0 = k0.contact_radius;
                let fncrit0 = (k0.normal_elastic_force + 2.0 * fc).abs();
                let (k_tw0, m_crit0) = match twisting {
                    Twisting::Marshall(MarshallTwisting) => (
                        0.5 * 8.0 * p.effective_shear_modulus * a0 * a0 * a0,
                        2.0 / 3.0 * a0 * mu * fncrit0,
                    ),
                    Twisting::Sds(SdsTwisting {
                        stiffness,
                        friction,
                        ..
                    }) => (stiffness, friction * fncrit0),
                    _ => unreachable!(),
                };
                assert!(
                    (k_tw0 * h.t).abs() > m_crit0,
                    "precondition: the cap must trigger"
                );
                let (f0, e0) = step(&slots, &p, fc, &k0, &mut h);
                assert_eq!(f0.torque_i, Vector3::zeros());
                assert_eq!(h.t, 0.0);
                assert!(e0.twisting > 0.0 && e0.stored == 0.0);
            }
        }
    }

    /// Source behaviour pinned: the reset takes the sign of the twist RATE, so a torque beyond
    /// the cap whose sign is that of the rate (it drives the twist) is flipped to −M_crit sign(rate).
    #[test]
    fn twisting_reset_follows_rate_sign_even_against_the_torque() {
        let (p, j) = pair(0.6e-6, 0.6e-6);
        let n = Vector3::new(0.0, 0.0, 1.0);
        let (k_tw, mu_tw) = (5e-14, 3e-9);
        let slots = LammpsSlots {
            sliding: None,
            rolling: None,
            twisting: Some(Twisting::Sds(SdsTwisting {
                stiffness: k_tw,
                damping: 0.0,
                friction: mu_tw,
            })),
        };
        let mut k = kin(&p, &j, j.equilibrium_overlap, n);
        k.omega_i = 1.0 * n; // small positive rate
        let m_crit = mu_tw * (k.normal_elastic_force + 2.0 * j.pull_off_force).abs();
        let mut h = Hist {
            t: -2.0 * m_crit / k_tw, // trial torque ≈ +2 M_crit
            ..Default::default()
        };
        let (f, _) = step(&slots, &p, j.pull_off_force, &k, &mut h);
        assert!(vrel(&f.torque_i, &(-m_crit * n)) < 1e-12);
        assert!(rel(h.t, m_crit / k_tw) < 1e-12);
    }

    /// Source behaviour pinned: a trial force above the cap with a zero history gives zero force.
    #[test]
    fn zero_history_above_cap_gives_zero_force_and_setup_does_not_increment() {
        let (p, j) = pair(0.6e-6, 0.6e-6);
        let n = Vector3::new(0.0, 0.0, 1.0);
        let slots = LammpsSlots {
            sliding: Some(mindlin(1.0, 0.5)),
            rolling: None,
            twisting: None,
        };
        let mut k = kin(&p, &j, j.equilibrium_overlap, n);
        k.normal_damping_coefficient = 1e-5;
        k.rel_velocity = Vector3::new(1.0, 0.0, 0.0); // ηv = 1e-5 N ≫ F_crit
        k.dt = 0.0; // LAMMPS run setup: no projection, no increment
        let mut h = Hist::default();
        let (f, e) = step(&slots, &p, j.pull_off_force, &k, &mut h);
        assert_eq!(f.force_i, Vector3::zeros());
        assert_eq!(h.s, Vector3::zeros());
        assert_eq!(e, ContactEnergy::default());
        // setup with a history that is off-plane: not projected, not incremented
        let off = Vector3::new(1e-12, 0.0, 1e-13);
        h.s = off;
        k.normal_damping_coefficient = 0.0;
        let (f, _) = step(&slots, &p, j.pull_off_force, &k, &mut h);
        assert_eq!(h.s, off);
        let kt = 8.0 * p.effective_shear_modulus * k.contact_radius;
        assert!(vrel(&f.force_i, &(-kt * off)) < 1e-14);
    }

    // ---------- 3. projection / rescale rule ----------

    #[test]
    fn projection_only_above_threshold_and_keeps_length() {
        let (p, j) = pair(0.6e-6, 0.6e-6);
        let n0 = Vector3::new(1.0, 0.0, 0.0);
        let mu = 0.5;
        let (k_roll, mu_roll) = (0.754, 5.33e-3);
        let slots = LammpsSlots {
            sliding: Some(mindlin(0.0, mu)),
            rolling: Some(Rolling::Sds(SdsRolling {
                stiffness: k_roll,
                damping: 0.0,
                friction: mu_roll,
            })),
            twisting: None,
        };
        let overlap = j.equilibrium_overlap;
        let base = kin(&p, &j, overlap, n0);
        let fncrit = (base.normal_elastic_force + 2.0 * j.pull_off_force).abs();
        let kt = 8.0 * p.effective_shear_modulus * base.contact_radius;
        let xi_s = Vector3::new(0.0, 3e-11, 1e-11);
        let xi_r = Vector3::new(0.0, -2e-10, 1e-10);
        // the normal turns by θ about z; ξ·n = −θ ξ_y to first order
        let turned = |theta: f64| {
            let mut k = base;
            k.normal = Vector3::new(theta.cos(), theta.sin(), 0.0);
            k
        };
        // (a) a slow but visible rotation: projected and rescaled to the old length
        let k = turned(1e-3);
        let mut h = Hist {
            s: xi_s,
            r: xi_r,
            t: 0.0,
        };
        let (f, e) = step(&slots, &p, j.pull_off_force, &k, &mut h);
        for (new, old) in [(h.s, xi_s), (h.r, xi_r)] {
            assert!(new.dot(&k.normal).abs() < 1e-15 * old.norm());
            assert!(rel(new.norm(), old.norm()) < 1e-14);
            // the projection of the old vector, rescaled
            let prj = old - old.dot(&k.normal) * k.normal;
            assert!(vrel(&new, &(prj * (old.norm() / prj.norm()))) < 1e-14);
        }
        assert!(vrel(&f.force_i, &(-kt * h.s)) < 1e-14);
        assert!(e.sliding.abs() < 1e-12 * e.stored);
        // (b) threshold |ξ·n|·k > 1e-10·F_crit: just below it nothing changes (bit for bit),
        // just above it the vector is projected
        let th_s = 1e-10 * mu * fncrit / (kt * xi_s.y);
        let th_r = 1e-10 * mu_roll * fncrit / (k_roll * xi_r.y.abs());
        for (theta, projected) in [(0.5, false), (2.0, true)] {
            let mut h = Hist {
                s: xi_s,
                ..Default::default()
            };
            step(&slots, &p, j.pull_off_force, &turned(theta * th_s), &mut h);
            assert_eq!(h.s != xi_s, projected, "sliding at {theta} x threshold");
            let mut h = Hist {
                r: xi_r,
                ..Default::default()
            };
            step(&slots, &p, j.pull_off_force, &turned(theta * th_r), &mut h);
            assert_eq!(h.r != xi_r, projected, "rolling at {theta} x threshold");
        }
        // (c) a history along n is zeroed (source: scale factor 0) and its energy booked
        let mut h = Hist {
            s: 1e-11 * n0,
            ..Default::default()
        };
        let (_, e) = step(&slots, &p, j.pull_off_force, &base, &mut h);
        assert_eq!(h.s, Vector3::zeros());
        assert!(rel(e.sliding, 0.5 * kt * 1e-22) < 1e-12);
    }

    // ---------- 4. energy bookkeeping ----------

    struct EnergyRun {
        /// stored + booked − work done on the contact (J).
        residual: f64,
        stored: f64,
        /// Σ sliding + rolling + twisting (J).
        dissipated: f64,
        /// Steps at the sliding / rolling / twisting cap.
        caps: [usize; 3],
    }

    /// Prescribed relative motion with consistent drift (x_n = x_{n−1} + dt v_{n−1/2}).
    /// Returns (stored + booked − work done on the contact, scale) where the work uses the
    /// trapezoid rule ½(F_{n−1} + F_n)·Δx_n (velocity Verlet), forces and torques included.
    #[allow(clippy::too_many_arguments)]
    fn energy_run(
        slots: &LammpsSlots,
        c: f64,
        dt: f64,
        t_end: f64,
        slide_amp: f64,
        normal_amp: f64,
        spin: f64,
        orbit: f64,
        hertz: bool,
    ) -> EnergyRun {
        let (p, j) = pair(0.6e-6, 0.5e-6);
        let h_law = crate::contact::Hertz::new(p.reduced_radius, p.effective_modulus);
        let delta_mean = j.equilibrium_overlap;
        let period = 2e-8;
        let w = 2.0 * std::f64::consts::PI / period;
        // relative position r(t) = x_i − x_j: distance oscillates, direction turns and slides
        let pos = |t: f64| -> Vector3<f64> {
            let d = p.radius_i + p.radius_j - delta_mean + normal_amp * (0.7 * w * t).sin();
            let alpha = slide_amp / (p.radius_i + p.radius_j) * (w * t).sin() + orbit * t;
            let beta = 0.3 * slide_amp / (p.radius_i + p.radius_j) * (1.3 * w * t).cos();
            d * Vector3::new(
                alpha.cos() * beta.cos(),
                alpha.sin() * beta.cos(),
                beta.sin(),
            )
        };
        let omega = |t: f64| -> (Vector3<f64>, Vector3<f64>) {
            (
                spin * Vector3::new((0.9 * w * t).sin(), 0.4, (1.1 * w * t).cos()),
                spin * Vector3::new(-0.3, (0.8 * w * t).cos(), -0.5 * (w * t).sin()),
            )
        };
        let steps = (t_end / dt).round() as usize;
        let mut h = Hist::default();
        let (mut f_prev, mut ti_prev, mut tj_prev) =
            (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
        let mut work_in = 0.0;
        let mut booked = 0.0;
        let mut stored = 0.0;
        let mut diss = 0.0;
        let mut r_prev = pos(0.0);
        let mut caps = [0usize; 3];
        for s in 0..=steps {
            let t = s as f64 * dt;
            let r = pos(t);
            let (v, wi, wj, step_dt) = if s == 0 {
                (Vector3::zeros(), Vector3::zeros(), Vector3::zeros(), 0.0)
            } else {
                let (wi, wj) = omega(t - 0.5 * dt);
                ((r - r_prev) / dt, wi, wj, dt)
            };
            let d = r.norm();
            let overlap = p.radius_i + p.radius_j - d;
            let (a, fne, fc) = if hertz {
                let a = h_law.contact_radius(overlap);
                (a, h_law.force(overlap, a), 0.0)
            } else {
                (
                    j.contact_radius(overlap),
                    j.force(overlap),
                    j.pull_off_force,
                )
            };
            let k = ContactKinematics {
                normal: r / d,
                distance: d,
                overlap,
                rel_velocity: v,
                omega_i: wi,
                omega_j: wj,
                radius_i: p.radius_i,
                radius_j: p.radius_j,
                rotation_i: Matrix3::identity(),
                rotation_j: Matrix3::identity(),
                contact_radius: a,
                previous_contact_radius: None,
                normal_elastic_force: fne,
                normal_damping_coefficient: c,
                cap_normal_force: 0.0,
                dt: step_dt,
            };
            let (f, e) = step(slots, &p, fc, &k, &mut h);
            let fncrit = if hertz {
                (fne - c * v.dot(&k.normal)).abs()
            } else {
                (fne + 2.0 * fc).abs()
            };
            if let Some(Sliding::Mindlin(MindlinSliding { friction, .. })) = slots.sliding {
                caps[0] += (f.force_i.norm() >= friction * fncrit * (1.0 - 1e-9)) as usize;
                if let Some(Twisting::Marshall(MarshallTwisting)) = slots.twisting {
                    let m = f.torque_i.dot(&k.normal).abs();
                    caps[2] += (m >= 2.0 / 3.0 * a * friction * fncrit * (1.0 - 1e-9)) as usize;
                }
            }
            if let Some(Twisting::Sds(SdsTwisting { friction, .. })) = slots.twisting {
                caps[2] +=
                    (f.torque_i.dot(&k.normal).abs() >= friction * fncrit * (1.0 - 1e-9)) as usize;
            }
            if let Some(Rolling::Sds(SdsRolling { friction, .. })) = slots.rolling {
                caps[1] += (h.r.norm() > 0.0
                    && f.force_i.norm() >= 0.0
                    && roll_force_norm(&f, &k, &p) >= friction * fncrit * (1.0 - 1e-9))
                    as usize;
            }
            if s > 0 {
                // energy given by the particles to the contact over this step
                work_in -= 0.5 * (f_prev + f.force_i).dot(&(r - r_prev));
                work_in -= 0.5 * (ti_prev + f.torque_i).dot(&(wi * dt));
                work_in -= 0.5 * (tj_prev + f.torque_j).dot(&(wj * dt));
            }
            let d_step = e.sliding + e.rolling + e.twisting + e.stiffness_change;
            booked += d_step;
            diss += e.sliding + e.rolling + e.twisting;
            stored = e.stored;
            f_prev = f.force_i;
            ti_prev = f.torque_i;
            tj_prev = f.torque_j;
            r_prev = r;
        }
        EnergyRun {
            residual: stored + booked - work_in,
            stored,
            dissipated: diss,
            caps,
        }
    }

    /// |F_r| recovered from torque_i = −arm_i n × F_t + R n × F_r + M n.
    fn roll_force_norm(f: &ContactForces, k: &ContactKinematics, p: &PairProperties) -> f64 {
        let n = k.normal;
        let sliding_part = -(k.radius_i - 0.5 * k.overlap) * n.cross(&f.force_i);
        let rest = f.torque_i - sliding_part;
        let roll = rest - rest.dot(&n) * n;
        roll.norm() / p.reduced_radius
    }

    fn all_slots(ratio: f64, mu: f64, twisting: Twisting, g_roll: f64) -> LammpsSlots {
        LammpsSlots {
            sliding: Some(mindlin(ratio, mu)),
            rolling: Some(Rolling::Sds(SdsRolling {
                stiffness: 0.754,
                damping: g_roll,
                friction: 5.33e-3,
            })),
            twisting: Some(twisting),
        }
    }

    #[test]
    fn energy_back_and_forth_below_cap_is_exact() {
        // constant stiffness (no normal motion), no rotation, no damping, below the caps:
        // stored + booked equals the trapezoid work to rounding
        let slots = all_slots(0.0, 0.5, Twisting::Marshall(MarshallTwisting), 0.0);
        let run = energy_run(&slots, 0.0, 1e-10, 1e-7, 2e-11, 0.0, 0.0, 0.0, false);
        let (res, stored, diss) = (run.residual, run.stored, run.dissipated);
        assert_eq!(run.caps, [0, 0, 0]);
        assert!(stored > 0.0);
        assert!(
            diss.abs() < 1e-9 * stored,
            "nothing dissipated below the cap: {diss}"
        );
        // the distance changes only at second order, so a tiny stiffness change exists
        assert!(
            res.abs() < 1e-9 * stored,
            "residual {res} vs stored {stored}"
        );
    }

    #[test]
    fn energy_with_caps_damping_stiffness_change_and_spin_converges() {
        for (twisting, hertz) in [
            (Twisting::Marshall(MarshallTwisting), false),
            (
                Twisting::Sds(SdsTwisting {
                    stiffness: 5e-14,
                    damping: 1e-21,
                    friction: 3e-9,
                }),
                false,
            ),
            (Twisting::Marshall(MarshallTwisting), true),
        ] {
            let slots = all_slots(0.5, 0.3, twisting, 1e-9);
            let run = |dt: f64| energy_run(&slots, 1e-7, dt, 6e-8, 3e-10, 2e-11, 3e5, 2e3, hertz);
            let (e1, e2) = (run(2e-11), run(1e-11));
            let (r1, d1, r2, d2) = (e1.residual, e1.dissipated, e2.residual, e2.dissipated);
            assert!(
                e1.caps.iter().all(|&c| c > 100),
                "{twisting:?} hertz={hertz}: {:?}",
                e1.caps
            );
            assert!(d1 > 0.0 && rel(d2, d1) < 0.05);
            // first order in dt, and small against what was dissipated
            assert!(
                r1.abs() < 1e-2 * d1,
                "{twisting:?} hertz={hertz}: {r1} vs {d1}"
            );
            assert!(
                r2.abs() < 0.6 * r1.abs(),
                "{twisting:?} hertz={hertz}: {r1} -> {r2}"
            );
        }
    }

    #[test]
    fn energy_undamped_with_caps_is_nearly_exact() {
        for twisting in [
            Twisting::Marshall(MarshallTwisting),
            Twisting::Sds(SdsTwisting {
                stiffness: 5e-14,
                damping: 0.0,
                friction: 3e-9,
            }),
        ] {
            let slots = all_slots(0.0, 0.3, twisting, 0.0);
            let run = |dt: f64| energy_run(&slots, 0.0, dt, 6e-8, 3e-10, 2e-11, 3e5, 2e3, false);
            let (e1, e2) = (run(2e-11), run(1e-11));
            assert!(e1.caps.iter().all(|&c| c > 100), "{:?}", e1.caps);
            // measured: 7e-8 of the dissipated energy at dt = 2e-11 s, first order in dt
            assert!(
                e1.residual.abs() < 1e-6 * e1.dissipated,
                "{twisting:?}: {}",
                e1.residual
            );
            assert!(e2.residual.abs() < 0.6 * e1.residual.abs());
        }
        // twisting alone (its energies are otherwise lost next to the sliding ones)
        let slots = LammpsSlots {
            sliding: None,
            rolling: None,
            twisting: Some(Twisting::Sds(SdsTwisting {
                stiffness: 5e-14,
                damping: 0.0,
                friction: 3e-9,
            })),
        };
        let e = energy_run(&slots, 0.0, 2e-11, 6e-8, 3e-10, 2e-11, 3e5, 2e3, false);
        assert!(e.caps[2] > 100);
        assert!(
            e.residual.abs() < 1e-6 * e.dissipated,
            "{} vs {}",
            e.residual,
            e.dissipated
        );
    }

    #[test]
    fn slots_from_model_drop_wada() {
        let mut m = ContactModel::jkr(Detach::Force);
        m.damping = Damping::None;
        m.sliding = Some(Sliding::Wada(WadaSliding { modifier: 1.0 }));
        m.rolling = Some(Rolling::Sds(SdsRolling {
            stiffness: 1.0,
            damping: 0.0,
            friction: 0.1,
        }));
        m.twisting = Some(Twisting::Marshall(MarshallTwisting));
        let s = LammpsSlots::from_model(&m);
        assert_eq!(s.sliding, None);
        assert!(matches!(s.rolling, Some(Rolling::Sds(SdsRolling { .. }))));
        assert_eq!(s.twisting, Some(Twisting::Marshall(MarshallTwisting)));
        assert!(!s.is_empty());
        m.rolling = None;
        m.twisting = None;
        assert!(LammpsSlots::from_model(&m).is_empty());
    }
}
