//! LIGGGHTS-family tangential slots: `tangential history` and `rolling_friction epsd2` of
//! LIGGGHTS-PUBLIC 3.8.0 `pair_style gran` (Debian 3.8.0+repack1-9+b2), as read in its source
//! (`tangential_model_history.h`, `rolling_model_epsd2.h`) and measured against its binary
//! (docs/liggghts-family/SPEC.md §4, §5.1). Written from that reading; SI units. The laws are
//! modules of their slots (`sliding/history.rs`, `rolling/epsd2.rs`, `rolling/cdt.rs`); this is
//! the family's pass ([`evaluate`]: sliding, then rolling, with k_t and `|F_n|` computed once).
//!
//! Per live contact and step (SPEC §1: LIGGGHTS evaluates normal, cohesion, tangential, rolling in
//! that order; both springs use the *current* `k_t = 8G* sqrt(Rδ)` with R the reduced radius):
//! - sliding (`history`): `ξ += v_tr dt`, then `ξ −= (ξ·n)n` (increment first, then project, no
//!   rescaling); `F_t = −k_t ξ`; when `k_t|ξ| > μ|F_n|` the force is scaled to `μ|F_n|` and
//!   `ξ = −F_t/k_t`. `v_tr = v_t − (c_i ω_i + c_j ω_j) × n` with the lever arms `c = r − δ/2`,
//!   which are also the arms of the applied torques `τ = −c (n × F_t)`. No tangential damping
//!   (LIGGGHTS' γ_t is zero for e = 1, the only restitution the deck writer emits).
//! - rolling (`epsd2`): `ω_rel = ω_i − ω_j` without its normal part; `k_r = k_t R²`;
//!   `M = M_old + k_r dt ω_rel,t`, scaled to `μ_r|F_n|R` when longer; torque `−M` on i, `+M` on j.
//!   M is stored as a space-fixed vector (never projected nor rotated: the source's behaviour).
//!
//! - rolling (`cdt`, Hertz normal only): `M = μ_r k_n δ R ω_rel/|ω_rel|` minus its normal part,
//!   no history, all of its work dissipated (`rolling` += `M·ω_rel dt`).
//!
//! `|F_n|` is LIGGGHTS' `sidata.Fn` ([`ContactKinematics::cap_normal_force`]): the Hertz force
//! (without sjkr cohesion, `tangential_reduce off`), or the full Thornton–Ning force.
//!
//! Set-up call (`kin.dt == 0`, as LIGGGHTS' `shearupdate = 0`): nothing is incremented nor stored;
//! the force follows from the stored history (capped, the cap not stored).
//!
//! Energy booking: the trapezoid balance of each spring over a step (the work velocity Verlet
//! does with the forces of the previous and the current step). ξ₀, M₀ the history on entry,
//! ξ₁ = ξ₀ + v_tr dt, ξ and M the stored values after projection and cap, M_t the trial torque,
//! k = current stiffness, k₀ that of the previous step (reconstructed from the nve/sphere drift
//! `x_ij(t) = d n − dt (v_i − v_j)`), k_r = k R²:
//! - `stored` += `½k|ξ|²` + `|M|²/(2k_r)`;
//! - `stiffness_change` += `½(k₀ − k) ξ₀·ξ₁` + `½|M₀|²(1/k_r₀ − 1/k_r)`;
//! - `sliding` += `½k(ξ₀ + ξ)·(ξ₁ − ξ)` (projection and cap losses);
//! - `rolling` += `(M₀ + M)·(M_t − M)/(2k_r)` (cap loss) + `½((M₀ + M)·n)(ω_rel·n) dt` (the
//!   couple's work on the twist, which the spring does not store: M is never projected).
//!
//! With it, K + U + stored + booked channels is conserved to round-off for these slots.

use nalgebra::Vector3;

use super::tangential::{SlotInput, TangentialFamily, LIGGGHTS};
use super::{
    ContactEnergy, ContactForces, ContactKinematics, ContactModel, PairParams, Rolling, Sliding,
};
use crate::material::PairProperties;

/// Run-constant LIGGGHTS-family slots (the laws of [`TangentialFamily::Liggghts`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LiggghtsSlots {
    /// The sliding law (`tangential history`).
    pub sliding: Option<Sliding>,
    /// The rolling law (`rolling_friction epsd2` or `cdt`).
    pub rolling: Option<Rolling>,
}

impl LiggghtsSlots {
    /// The LIGGGHTS-family slots of a contact model (other families become `None`).
    pub fn from_model(model: &ContactModel) -> Self {
        LiggghtsSlots {
            sliding: model
                .sliding
                .filter(|s| s.family() == TangentialFamily::Liggghts),
            rolling: model
                .rolling
                .filter(|r| r.family() == TangentialFamily::Liggghts),
        }
    }

    /// True when no LIGGGHTS-family slot is enabled.
    pub fn is_empty(&self) -> bool {
        self.sliding.is_none() && self.rolling.is_none()
    }
}

/// LIGGGHTS' tangential stiffness `k_t = 8 G* sqrt(Rδ)` (N/m) at overlap δ (m); 0 for δ ≤ 0.
#[inline(always)]
pub fn tangential_stiffness(props: &PairProperties, overlap: f64) -> f64 {
    8.0 * props.effective_shear_modulus * (props.reduced_radius * overlap.max(0.0)).sqrt()
}

/// Overlap of the previous step (m) from the nve/sphere drift `x_ij(t) = d n − dt v_rel`.
#[inline(always)]
fn previous_overlap(kin: &ContactKinematics) -> f64 {
    let x_prev = kin.distance * kin.normal - kin.dt * kin.rel_velocity;
    kin.radius_i + kin.radius_j - x_prev.norm()
}

/// The LIGGGHTS-family slots of one live contact: the sliding law, then the rolling law (each
/// with its history, `Some` exactly when the law keeps one), with `|sidata.Fn|` and the current
/// and previous `k_t` ([`SlotInput`]); adds forces/torques, fills `energy`.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn evaluate(
    slots: &LiggghtsSlots,
    shared: &PairParams,
    kin: &ContactKinematics,
    sliding_history: Option<&mut Vector3<f64>>,
    rolling_history: Option<&mut Vector3<f64>>,
    forces: &mut ContactForces,
    energy: &mut ContactEnergy,
) {
    let props = &shared.props;
    let update = kin.dt != 0.0;
    let k_t = tangential_stiffness(props, kin.overlap);
    let f_n = kin.cap_normal_force.abs();
    // previous stiffness: only needed with a non-zero history
    let nonzero =
        |h: &Option<&mut Vector3<f64>>| h.as_deref().is_some_and(|x| *x != Vector3::zeros());
    let k_prev = if update && (nonzero(&sliding_history) || nonzero(&rolling_history)) {
        tangential_stiffness(props, previous_overlap(kin))
    } else {
        k_t
    };
    let input = SlotInput {
        critical_normal_force: f_n,
        previous_contact_radius: kin.contact_radius,
        tangential_stiffness: k_t,
        previous_tangential_stiffness: k_prev,
    };
    if let Some(s) = slots.sliding {
        s.evaluate_in::<LIGGGHTS>(shared, kin, &input, sliding_history, forces, energy);
    }
    if let Some(r) = slots.rolling {
        r.evaluate_in::<LIGGGHTS>(shared, kin, &input, rolling_history, forces, energy);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{CdtRolling, Detach, Epsd2Rolling, HistorySliding};
    use crate::material::Material;
    use nalgebra::Matrix3;

    /// The shared constants of pair properties `p` (the LIGGGHTS laws read `props` only).
    fn shared(p: &PairProperties) -> PairParams {
        PairParams::new(*p, 0.17, &ContactModel::jkr(Detach::Force))
    }

    fn props() -> PairProperties {
        let mut m = Material::SILICA;
        m.radius = 0.6e-6;
        PairProperties::same(&m)
    }

    /// Two equal spheres at overlap δ, normal along x, relative velocity v and spins.
    fn kin(
        p: &PairProperties,
        delta: f64,
        v: Vector3<f64>,
        wi: Vector3<f64>,
        fn_: f64,
        dt: f64,
    ) -> ContactKinematics {
        let r = p.radius_i;
        ContactKinematics {
            normal: Vector3::x(),
            distance: 2.0 * r - delta,
            overlap: delta,
            rel_velocity: v,
            omega_i: wi,
            omega_j: Vector3::zeros(),
            radius_i: r,
            radius_j: r,
            rotation_i: Matrix3::identity(),
            rotation_j: Matrix3::identity(),
            contact_radius: (p.reduced_radius * delta).sqrt(),
            previous_contact_radius: None,
            normal_elastic_force: fn_,
            normal_damping_coefficient: 0.0,
            cap_normal_force: fn_,
            dt,
        }
    }

    /// SPEC §4: ξ grows by v dt per step below the cap, F_t = −k_t ξ with k_t = 8G* sqrt(Rδ)
    /// (closed form from the SPEC's constants, not from the module's functions), and on the cap
    /// |F_t| = μ|F_n| with ξ = −F_t/k_t.
    #[test]
    fn history_spring_then_cap_against_closed_form() {
        let p = props();
        let (delta, dt, v) = (1e-9, 1e-12, 1e-2);
        // SPEC §9 (b): k_t = 873.670 N/m for r = 0.6 µm, E = 54 GPa, ν = 0.17, δ = 1 nm
        let e = 54e9;
        let nu: f64 = 0.17;
        let g_star = 1.0 / (2.0 * 2.0 * (2.0 - nu) * (1.0 + nu) / e);
        let k_t = 8.0 * g_star * (0.3e-6f64 * delta).sqrt();
        assert!((k_t / 873.670 - 1.0).abs() < 1e-6, "k_t = {k_t}");
        let slots = LiggghtsSlots {
            sliding: Some(Sliding::History(HistorySliding { friction: 0.5 })),
            rolling: None,
        };
        let f_n = 6.42095e-7;
        let mut xi = Vector3::zeros();
        let k = kin(
            &p,
            delta,
            Vector3::new(0.0, v, 0.0),
            Vector3::zeros(),
            f_n,
            dt,
        );
        let mut f = ContactForces::default();
        let mut en = ContactEnergy::default();
        for step in 1..=20 {
            f = ContactForces::default();
            en = ContactEnergy::default();
            evaluate(
                &slots,
                &shared(&p),
                &k,
                Some(&mut xi),
                None,
                &mut f,
                &mut en,
            );
            let want = -k_t * v * dt * step as f64;
            assert!(
                (f.force_i.y / want - 1.0).abs() < 1e-12,
                "step {step}: {} vs {want}",
                f.force_i.y
            );
        }
        // torque on i: −c_i (n × F_t), c_i = r − δ/2
        let c_i = 0.6e-6 - 0.5 * delta;
        assert!((f.torque_i.z + c_i * f.force_i.y).abs() < 1e-12 * (c_i * f.force_i.y).abs());
        assert!((en.stored / (0.5 * f.force_i.y.powi(2) / k_t) - 1.0).abs() < 1e-12);
        // drive into the cap: 0.5 f_n / k_t / (v dt) steps
        for _ in 0..100_000 {
            f = ContactForces::default();
            en = ContactEnergy::default();
            evaluate(
                &slots,
                &shared(&p),
                &k,
                Some(&mut xi),
                None,
                &mut f,
                &mut en,
            );
        }
        assert!((f.force_i.norm() / (0.5 * f_n) - 1.0).abs() < 1e-14);
        assert!((k_t * xi.norm() / (0.5 * f_n) - 1.0).abs() < 1e-14);
        // steady sliding on the cap: the step dissipates the friction work μ|F_n| v dt
        let want = 0.5 * f_n * v * dt;
        assert!(
            (en.sliding / want - 1.0).abs() < 1e-9,
            "{} vs {want}",
            en.sliding
        );
    }

    /// SPEC §5.1: M grows as k_r ω t with k_r = k_t R², is capped at μ_r|F_n|R, ignores spin
    /// about n, and acts as a pure couple (−M on i, +M on j).
    #[test]
    fn epsd2_spring_cap_and_torsion_against_closed_form() {
        let p = props();
        let (delta, dt, w) = (1e-9, 1e-12, 1e4);
        let r_red: f64 = 0.3e-6;
        let e = 54e9;
        let nu: f64 = 0.17;
        let g_star = 1.0 / (2.0 * 2.0 * (2.0 - nu) * (1.0 + nu) / e);
        let k_r = 8.0 * g_star * (r_red * delta).sqrt() * r_red * r_red;
        // SPEC §9 (c): k_r = 7.86303e-11 N m/rad
        assert!((k_r / 7.86303e-11 - 1.0).abs() < 1e-5, "k_r = {k_r}");
        let slots = LiggghtsSlots {
            sliding: None,
            rolling: Some(Rolling::Epsd2(Epsd2Rolling { friction: 0.1 })),
        };
        let f_n = 6.42095e-7;
        let k = kin(
            &p,
            delta,
            Vector3::zeros(),
            Vector3::new(0.0, 0.0, w),
            f_n,
            dt,
        );
        let mut m = Vector3::zeros();
        let mut f = ContactForces::default();
        for step in 1..=1000u32 {
            f = ContactForces::default();
            evaluate(
                &slots,
                &shared(&p),
                &k,
                None,
                Some(&mut m),
                &mut f,
                &mut ContactEnergy::default(),
            );
            let want = k_r * w * dt * f64::from(step);
            assert!((-f.torque_i.z / want - 1.0).abs() < 1e-12);
        }
        assert_eq!(f.torque_j, -f.torque_i);
        assert_eq!(f.force_i, Vector3::zeros());
        for _ in 0..30_000 {
            evaluate(
                &slots,
                &shared(&p),
                &k,
                None,
                Some(&mut m),
                &mut ContactForces::default(),
                &mut ContactEnergy::default(),
            );
        }
        let cap = 0.1 * f_n * r_red;
        assert!((m.norm() / cap - 1.0).abs() < 1e-14);
        // spin about n: no rolling torque (torsionTorque off)
        let mut m2 = Vector3::zeros();
        let k2 = kin(
            &p,
            delta,
            Vector3::zeros(),
            Vector3::new(w, 0.0, 0.0),
            f_n,
            dt,
        );
        let mut f2 = ContactForces::default();
        evaluate(
            &slots,
            &shared(&p),
            &k2,
            None,
            Some(&mut m2),
            &mut f2,
            &mut ContactEnergy::default(),
        );
        assert_eq!(f2.torque_i, Vector3::zeros());
    }

    /// The set-up call (dt = 0) neither increments nor stores the history.
    #[test]
    fn setup_call_keeps_history() {
        let p = props();
        let slots = LiggghtsSlots {
            sliding: Some(Sliding::History(HistorySliding { friction: 0.5 })),
            rolling: Some(Rolling::Epsd2(Epsd2Rolling { friction: 0.1 })),
        };
        let mut xi = Vector3::new(0.0, 1e-10, 0.0);
        let mut m = Vector3::new(0.0, 0.0, 1e-15);
        let k = kin(
            &p,
            1e-9,
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1e4),
            1e-12,
            0.0,
        );
        evaluate(
            &slots,
            &shared(&p),
            &k,
            Some(&mut xi),
            Some(&mut m),
            &mut ContactForces::default(),
            &mut ContactEnergy::default(),
        );
        assert_eq!(xi, Vector3::new(0.0, 1e-10, 0.0));
        assert_eq!(m, Vector3::new(0.0, 0.0, 1e-15));
    }

    /// SPEC §5.2/§9 (c): cdt gives μ_r k_n δ R (k_n = (4/3)E* sqrt(Rδ)) along ω̂_rel with the
    /// normal part removed after normalising (|M| = 0.8 of it for the axis (0.6, 0, 0.8) and
    /// n = x), zero for ω_rel = 0, and dissipates M·ω_rel dt.
    #[test]
    fn cdt_torque_against_closed_form() {
        let p = props();
        let (delta, dt, w) = (1e-9, 1e-12, 1e4);
        let slots = LiggghtsSlots {
            sliding: None,
            rolling: Some(Rolling::Cdt(CdtRolling { friction: 0.1 })),
        };
        let e_star = 54e9 / (2.0 * (1.0 - 0.17f64 * 0.17));
        let r_red: f64 = 0.3e-6;
        let full = 0.1 * 4.0 / 3.0 * e_star * (r_red * delta).sqrt() * delta * r_red;
        // SPEC §9 (c): 1.9262844941e-14 N m and 0.8 of it, 1.5410275952e-14
        assert!((full / 1.9262844941e-14 - 1.0).abs() < 1e-6);
        let axis = Vector3::new(0.6, 0.0, 0.8);
        let k = kin(&p, delta, Vector3::zeros(), axis * w, 1.0, dt);
        let mut f = ContactForces::default();
        let mut en = ContactEnergy::default();
        evaluate(&slots, &shared(&p), &k, None, None, &mut f, &mut en);
        let want = Vector3::new(0.0, 0.0, 0.8 * full);
        assert!(
            (-f.torque_i - want).norm() < 1e-12 * full,
            "{:?}",
            f.torque_i
        );
        assert_eq!(f.torque_j, -f.torque_i);
        assert!((en.rolling / (0.8 * full * 0.8 * w * dt) - 1.0).abs() < 1e-12);
        let k0 = kin(&p, delta, Vector3::zeros(), Vector3::zeros(), 1.0, dt);
        let mut f0 = ContactForces::default();
        evaluate(
            &slots,
            &shared(&p),
            &k0,
            None,
            None,
            &mut f0,
            &mut ContactEnergy::default(),
        );
        assert_eq!(f0.torque_i, Vector3::zeros());
    }
}
