//! Contact pointers of Dominik & Tielens (1997) and Wada et al. (2007): rolling, sliding and
//! twisting springs with inelastic readjustment (Wada et al. 2007, appendix); the stiffness
//! modifiers of Seizinger, Speith & Kley (2012) are already applied in [`WadaConstants`].
//! physics.md §4 (springs) and §8 (energy channels). SI units.
//!
//! World pointers `n_i = R_i p_i`, `n_j = R_j p_j` (p in the body frames, R body → world, the
//! rotation matrices of the particles' unit quaternions),
//! `n_c = (x_i − x_j)/d`, `P = 1 − n_c n_cᵀ`:
//! - rolling `ξ = R(n_i + n_j)`, `U = ½k_r|ξ|²`, `M_i = −k_r R² n_i × n_j = −M_j`;
//! - sliding `ζ_raw = r_i n_i − r_j n_j`, `ζ = P ζ_raw`, `U = ½k_s|ζ|²`; since `∂n_c/∂x_i = P/d`,
//!   the exact gradient is `F_i = −∂U/∂x_i = k_s (ζ_raw·n_c/d) ζ` (≈ −k_s ζ, as ζ_raw·n_c ≈ −d),
//!   `M_i = −k_s r_i n_i × ζ`, `M_j = +k_s r_j n_j × ζ`;
//! - twisting `φ = ∫(ω_i − ω_j)·n_c dt`, `U = ½k_t φ²`, `M_i = −k_t φ n_c = −M_j`.
//!
//! These conserve total angular momentum exactly: `d n_c × F_i + M_i + M_j = 0`.

use nalgebra::{Matrix3, Vector3};

use super::{ContactEnergy, ContactForces, ContactKinematics, WadaConstants};

/// Which Wada slots are enabled (run-constant).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct WadaSlots {
    pub sliding: bool,
    pub rolling: bool,
    pub twisting: bool,
}

/// Floor of `1 − (n_k·Δ̂)²` in the readjustment factor α_k (so α_k ≤ 2). In operation
/// `|n_k·Δ̂| ≲ ξ_crit/R ~ 1e-2`; the floor only bounds the move of a pointer that lies within 45°
/// of the tangent plane, which the springs never let happen.
const ALPHA_DENOMINATOR_MIN: f64 = 0.5;

/// Body-frame pointers of a new contact: world n_i = −n_c, n_j = +n_c.
pub fn new_pointers(kin: &ContactKinematics) -> (Vector3<f64>, Vector3<f64>) {
    let n = kin.normal;
    (
        to_body(&kin.rotation_i, &-n).normalize(),
        to_body(&kin.rotation_j, &n).normalize(),
    )
}

/// Spring displacements of one pointer state (zero for a disabled slot).
#[derive(Clone, Copy)]
struct Springs {
    /// ξ (m).
    xi: Vector3<f64>,
    /// ζ_raw·n_c (m).
    zeta_raw_normal: f64,
    /// ζ (m).
    zeta: Vector3<f64>,
}

impl Springs {
    #[inline]
    fn new(
        slots: WadaSlots,
        reduced_radius: f64,
        kin: &ContactKinematics,
        n_i: &Vector3<f64>,
        n_j: &Vector3<f64>,
    ) -> Self {
        let xi = if slots.rolling {
            reduced_radius * (n_i + n_j)
        } else {
            Vector3::zeros()
        };
        let (zeta_raw_normal, zeta) = if slots.sliding {
            let raw = kin.radius_i * n_i - kin.radius_j * n_j;
            let s = raw.dot(&kin.normal);
            (s, raw - s * kin.normal)
        } else {
            (0.0, Vector3::zeros())
        };
        Springs {
            xi,
            zeta_raw_normal,
            zeta,
        }
    }

    /// ½k_r|ξ|² + ½k_s|ζ|² (J).
    #[inline]
    fn energy(&self, c: &WadaConstants) -> f64 {
        0.5 * (c.rolling_stiffness * self.xi.norm_squared()
            + c.sliding_stiffness * self.zeta.norm_squared())
    }
}

/// Pointer moved by `−α·shift·Δ̂` (α = 1/(1 − (n·Δ̂)²), floored), renormalised (Wada 2007 app.).
#[inline]
fn shifted(n: &Vector3<f64>, dir: &Vector3<f64>, shift: f64) -> Vector3<f64> {
    let c = n.dot(dir);
    let alpha = 1.0 / (1.0 - c * c).max(ALPHA_DENOMINATOR_MIN);
    (n - (alpha * shift) * dir).normalize()
}

/// World → body frame: `Rᵀ n` (R orthogonal).
#[inline]
fn to_body(r: &Matrix3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    r.tr_mul(n)
}

/// One step of the enabled Wada pointer springs (sliding, rolling) for a live contact, evaluated
/// at x(t+dt) with half-step angular velocities (kin.omega_*, kin.dt). Pointers are in body
/// frames (updated in place after readjustment). Adds forces/torques; adds to energy.stored (spring
/// energies ½k_sζ² + ½k_r ξ² AFTER this step's readjustment) and adds the dissipated energy of this
/// step to energy.sliding/rolling. (Wada twisting, `slots.twisting`, is its own law,
/// [`super::twisting::WadaTwisting`], evaluated by the caller right after this.)
///
/// Readjustment order: rolling, then sliding. For r_i ≠ r_j each move leaks into the other
/// spring: the sliding move changes ξ by `(r_i − r_j)/(2(r_i + r_j))·Δ_s` (at most ½|Δ_s|), the
/// rolling move changes ζ by `(r_j − r_i)(r_i + r_j)/(2 r_i r_j)·Δ_r` (unbounded in r_j/r_i), so
/// sliding goes last and the stiff, narrow sliding spring ends at ζ_crit (to the O(|Δ|²/r) error
/// of the α formula). Any residual above critical (the leak into ξ, or that error) is left in the
/// spring and removed by the next step's readjustment; no iteration. Each channel books its own spring's energy before −
/// after the readjustment; for r_i ≠ r_j the leak can make one channel's share slightly negative
/// (their sum is always the exact total released).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn evaluate(
    slots: WadaSlots,
    c: &WadaConstants,
    reduced_radius: f64,
    kin: &ContactKinematics,
    pointer_i: Option<&mut Vector3<f64>>,
    pointer_j: Option<&mut Vector3<f64>>,
    forces: &mut ContactForces,
    energy: &mut ContactEnergy,
) {
    let mut stored = 0.0;

    if slots.sliding || slots.rolling {
        let p_i = pointer_i.expect("wada: pointer_i is required with sliding or rolling");
        let p_j = pointer_j.expect("wada: pointer_j is required with sliding or rolling");
        let (r_i, r_j) = (kin.radius_i, kin.radius_j);
        let mut n_i = kin.rotation_i * *p_i;
        let mut n_j = kin.rotation_j * *p_j;
        let s0 = Springs::new(slots, reduced_radius, kin, &n_i, &n_j);
        let mut s = s0;
        let mut moved = false;

        // Rolling readjustment: |ξ| > ξ_crit → Δ = (|ξ| − ξ_crit) ξ̂, n_{i,j} −= α Δ/(2R).
        if slots.rolling {
            let crit = c.rolling_critical;
            let xi2 = s.xi.norm_squared();
            if xi2 > crit * crit {
                let xi_abs = xi2.sqrt();
                let dir = s.xi / xi_abs; // |ξ| > ξ_crit ≥ 0: no division by zero
                let shift = (xi_abs - crit) / (2.0 * reduced_radius);
                n_i = shifted(&n_i, &dir, shift);
                n_j = shifted(&n_j, &dir, shift);
                s = Springs::new(slots, reduced_radius, kin, &n_i, &n_j);
                moved = true;
            }
        }

        // Sliding readjustment: |ζ| > ζ_crit → Δ = (|ζ| − ζ_crit) ζ̂, n_i −= α Δ/(2r_i), n_j += α Δ/(2r_j).
        if slots.sliding {
            let crit = c.sliding_critical;
            let z2 = s.zeta.norm_squared();
            if z2 > crit * crit {
                let z_abs = z2.sqrt();
                let dir = s.zeta / z_abs;
                let excess = z_abs - crit;
                n_i = shifted(&n_i, &dir, excess / (2.0 * r_i));
                n_j = shifted(&n_j, &dir, -excess / (2.0 * r_j));
                s = Springs::new(slots, reduced_radius, kin, &n_i, &n_j);
                moved = true;
            }
        }

        if moved {
            *p_i = to_body(&kin.rotation_i, &n_i);
            *p_j = to_body(&kin.rotation_j, &n_j);
            // Dissipation per channel: that spring's energy before − after the readjustment.
            energy.rolling +=
                0.5 * c.rolling_stiffness * (s0.xi.norm_squared() - s.xi.norm_squared());
            energy.sliding +=
                0.5 * c.sliding_stiffness * (s0.zeta.norm_squared() - s.zeta.norm_squared());
        }

        // Springs of the readjusted pointers.
        if slots.rolling {
            let k = c.rolling_stiffness;
            let m_i = (-k * reduced_radius * reduced_radius) * n_i.cross(&n_j);
            forces.torque_i += m_i;
            forces.torque_j -= m_i;
        }
        if slots.sliding {
            let k = c.sliding_stiffness;
            forces.force_i += (k * s.zeta_raw_normal / kin.distance) * s.zeta;
            forces.torque_i -= (k * r_i) * n_i.cross(&s.zeta);
            forces.torque_j += (k * r_j) * n_j.cross(&s.zeta);
        }
        stored += s.energy(c);
    }

    energy.stored += stored;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::twisting::{TwistInput, TwistingModel, WadaTwisting};
    use crate::contact::{
        ContactModel, Damping, Detach, JkrNormal, Normal, PairParams, Rolling, Sliding, TwistShear,
        Twisting, WadaRolling, WadaSliding,
    };
    use crate::material::{Material, PairProperties};
    use nalgebra::UnitQuaternion;
    use std::f64::consts::PI;

    const ALL: WadaSlots = WadaSlots {
        sliding: true,
        rolling: true,
        twisting: true,
    };
    const ROLL: WadaSlots = WadaSlots {
        sliding: false,
        rolling: true,
        twisting: false,
    };
    const SLIDE: WadaSlots = WadaSlots {
        sliding: true,
        rolling: false,
        twisting: false,
    };
    const TWIST: WadaSlots = WadaSlots {
        sliding: false,
        rolling: false,
        twisting: true,
    };

    fn model(m_r: f64, m_s: f64, m_t: f64) -> ContactModel {
        ContactModel {
            normal: Normal::Jkr(JkrNormal {
                detach: Detach::Displacement,
            }),
            damping: Damping::None,
            sliding: Some(Sliding::Wada(WadaSliding { modifier: m_s })),
            rolling: Some(Rolling::Wada(WadaRolling { modifier: m_r })),
            twisting: Some(Twisting::Wada(WadaTwisting {
                modifier: m_t,
                shear: TwistShear::Reduced,
            })),
        }
    }

    /// Silica pair of radii r_i, r_j with modifiers (m_r, m_s, m_t).
    fn params(r_i: f64, r_j: f64, m: (f64, f64, f64)) -> PairParams {
        let s = Material::SILICA;
        let props = if r_i == s.radius && r_j == s.radius {
            PairProperties::same(&s)
        } else {
            PairProperties::mix(&s, r_i, &s, r_j)
        };
        PairParams::new(props, 0.17, &model(m.0, m.1, m.2))
    }

    #[allow(clippy::too_many_arguments)]
    fn kin(
        x_i: Vector3<f64>,
        x_j: Vector3<f64>,
        r_i: f64,
        r_j: f64,
        q_i: UnitQuaternion<f64>,
        q_j: UnitQuaternion<f64>,
        omega_i: Vector3<f64>,
        omega_j: Vector3<f64>,
        dt: f64,
    ) -> ContactKinematics {
        let dx = x_i - x_j;
        let d = dx.norm();
        ContactKinematics {
            normal: dx / d,
            distance: d,
            overlap: r_i + r_j - d,
            rel_velocity: Vector3::zeros(),
            omega_i,
            omega_j,
            radius_i: r_i,
            radius_j: r_j,
            rotation_i: q_i.to_rotation_matrix().into_inner(),
            rotation_j: q_j.to_rotation_matrix().into_inner(),
            contact_radius: 1e-8,
            previous_contact_radius: None,
            normal_elastic_force: 0.0,
            normal_damping_coefficient: 0.0,
            cap_normal_force: 0.0,
            dt,
        }
    }

    fn static_kin(
        x_i: Vector3<f64>,
        x_j: Vector3<f64>,
        r_i: f64,
        r_j: f64,
        q_i: UnitQuaternion<f64>,
        q_j: UnitQuaternion<f64>,
    ) -> ContactKinematics {
        let z = Vector3::zeros();
        kin(x_i, x_j, r_i, r_j, q_i, q_j, z, z, 1e-10)
    }

    /// Call `evaluate` on copies of the history; returns forces, energy, new history.
    fn eval(
        slots: WadaSlots,
        p: &PairParams,
        k: &ContactKinematics,
        ptr: (Vector3<f64>, Vector3<f64>),
        phi: f64,
    ) -> (
        ContactForces,
        ContactEnergy,
        (Vector3<f64>, Vector3<f64>),
        f64,
    ) {
        let (mut a, mut b, mut t) = (ptr.0, ptr.1, phi);
        let mut f = ContactForces::default();
        let mut e = ContactEnergy::default();
        evaluate(
            slots,
            &p.wada,
            p.props.reduced_radius,
            k,
            Some(&mut a),
            Some(&mut b),
            &mut f,
            &mut e,
        );
        if slots.twisting {
            wada_twist(p, k, &mut t, &mut f, &mut e);
        }
        (f, e, (a, b), t)
    }

    /// The Wada twisting law after the pointer springs (the order of the force pass); its
    /// constants are the pair's (`p.wada`, modifier already applied).
    fn wada_twist(
        p: &PairParams,
        k: &ContactKinematics,
        phi: &mut f64,
        f: &mut ContactForces,
        e: &mut ContactEnergy,
    ) {
        let tw = WadaTwisting {
            modifier: 1.0,
            shear: TwistShear::Reduced,
        };
        tw.evaluate(&(), p, k, &TwistInput::default(), phi, f, e);
    }

    /// Test-side spring energy ½k_r|ξ|² + ½k_s|ζ|², written from the definitions.
    #[allow(clippy::too_many_arguments)]
    fn spring_energy(
        p: &PairParams,
        r_i: f64,
        r_j: f64,
        x_i: &Vector3<f64>,
        x_j: &Vector3<f64>,
        q_i: &UnitQuaternion<f64>,
        q_j: &UnitQuaternion<f64>,
        ptr: &(Vector3<f64>, Vector3<f64>),
    ) -> f64 {
        let n = (x_i - x_j).normalize();
        let ni = q_i * ptr.0;
        let nj = q_j * ptr.1;
        let xi = p.props.reduced_radius * (ni + nj);
        let raw = r_i * ni - r_j * nj;
        let zeta = raw - raw.dot(&n) * n;
        0.5 * p.wada.rolling_stiffness * xi.norm_squared()
            + 0.5 * p.wada.sliding_stiffness * zeta.norm_squared()
    }

    fn rot(v: Vector3<f64>) -> UnitQuaternion<f64> {
        UnitQuaternion::from_scaled_axis(v)
    }

    fn xi_of(k: &ContactKinematics, rr: f64, ptr: &(Vector3<f64>, Vector3<f64>)) -> f64 {
        (rr * (k.rotation_i * ptr.0 + k.rotation_j * ptr.1)).norm()
    }

    fn zeta_of(k: &ContactKinematics, ptr: &(Vector3<f64>, Vector3<f64>)) -> f64 {
        let raw = k.radius_i * (k.rotation_i * ptr.0) - k.radius_j * (k.rotation_j * ptr.1);
        (raw - raw.dot(&k.normal) * k.normal).norm()
    }

    // ---------------------------------------------------------------- 1. small displacements

    #[test]
    fn small_displacement_returns_each_stiffness() {
        let p = params(0.6e-6, 0.6e-6, (1.0, 1.0, 1.0));
        let (r, rr, w) = (p.props.radius_i, p.props.reduced_radius, p.wada);
        let d = 2.0 * r; // touching: ζ_raw·n_c = −d exactly at creation
        let z = Vector3::z();
        let x_i = Vector3::new(0.0, 0.0, d);
        let x_j = Vector3::zeros();
        let id = UnitQuaternion::identity();
        let ptr = new_pointers(&static_kin(x_i, x_j, r, r, id, id));

        // Rolling: relative roll θ about x (i by +θ/2, j by −θ/2) → |ξ| = 2R sin(θ/2).
        let theta = 1e-4;
        let k = static_kin(
            x_i,
            x_j,
            r,
            r,
            rot(Vector3::x() * 0.5 * theta),
            rot(Vector3::x() * -0.5 * theta),
        );
        let (f, e, _, _) = eval(ROLL, &p, &k, ptr, 0.0);
        let expect = w.rolling_stiffness * rr * rr * theta;
        assert!((f.torque_i.norm() / expect - 1.0).abs() < 1e-7, "{f:?}");
        assert!(f.torque_i.dot(&Vector3::x()) < 0.0, "restoring");
        assert_eq!(f.torque_j, -f.torque_i);
        assert_eq!(f.force_i, Vector3::zeros());
        let u = 0.5 * w.rolling_stiffness * (rr * theta).powi(2);
        assert!((e.stored / u - 1.0).abs() < 1e-7);

        // Sliding: j moved by s along +x on the arc |x_i − x_j| = d → |ζ| = d sin(s/d).
        let s = 1e-10;
        assert!(s < w.sliding_critical);
        let beta = s / d;
        let x_j2 = Vector3::new(d * beta.sin(), 0.0, d - d * beta.cos());
        let k = static_kin(x_i, x_j2, r, r, id, id);
        let (f, e, _, _) = eval(SLIDE, &p, &k, ptr, 0.0);
        let expect = w.sliding_stiffness * s;
        assert!((f.force_i.norm() / expect - 1.0).abs() < 1e-7, "{f:?}");
        assert!(f.force_i.dot(&Vector3::x()) > 0.0, "pulls i after j");
        assert!((e.stored / (0.5 * w.sliding_stiffness * s * s) - 1.0).abs() < 1e-7);

        // Twisting: φ below critical, no rotation this step.
        let phi = 0.3 * w.twisting_critical;
        let k = static_kin(x_i, x_j, r, r, id, id);
        let (f, e, _, phi2) = eval(TWIST, &p, &k, ptr, phi);
        assert_eq!(phi2, phi);
        let m = -w.twisting_stiffness * phi * z;
        assert!((f.torque_i - m).norm() < 1e-12 * m.norm());
        assert_eq!(f.torque_j, -f.torque_i);
        assert!((e.stored / (0.5 * w.twisting_stiffness * phi * phi) - 1.0).abs() < 1e-12);
        // Disabled slots add nothing.
        let (f, e, _, _) = eval(WadaSlots::default(), &p, &k, ptr, phi);
        assert_eq!(f, ContactForces::default());
        assert_eq!(e, ContactEnergy::default());
    }

    // ---------------------------------------------------------------- 2. exact gradients

    #[test]
    fn forces_and_torques_are_exact_gradients() {
        let (r_i, r_j) = (0.6e-6, 0.9e-6);
        let p = params(r_i, r_j, (1.0, 1.0, 1.0));
        let w = p.wada;
        // Deep overlap so that the exact force differs visibly from −k_s ζ (factor (r_i+r_j)/d).
        let overlap = 2e-8;
        let d = r_i + r_j - overlap;
        let n0 = Vector3::new(1.0, 2.0, -0.5).normalize();
        let x_j = Vector3::new(0.3e-6, -0.7e-6, 0.2e-6);
        let x_i0 = x_j + d * n0;
        let q_i0 = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0);
        let q_j0 = UnitQuaternion::from_euler_angles(-0.4, 0.8, 0.2);
        let ptr = new_pointers(&static_kin(x_i0, x_j, r_i, r_j, q_i0, q_j0));
        // Generic small displacement and rotations below the critical values.
        let x_i = x_i0 + Vector3::new(1.1e-10, -0.6e-10, 0.9e-10);
        let q_i = rot(Vector3::new(1.3e-4, -0.7e-4, 0.4e-4)) * q_i0;
        let q_j = rot(Vector3::new(-0.5e-4, 0.9e-4, 1.7e-4)) * q_j0;
        let phi = -0.4 * w.twisting_critical;
        let k = static_kin(x_i, x_j, r_i, r_j, q_i, q_j);
        let (f, e, ptr_after, _) = eval(ALL, &p, &k, ptr, phi);
        assert_eq!(ptr_after, ptr, "no readjustment below critical");
        assert_eq!((e.rolling, e.sliding, e.twisting), (0.0, 0.0, 0.0));
        let xi = xi_of(&k, p.props.reduced_radius, &ptr);
        let zeta = zeta_of(&k, &ptr);
        assert!(xi > 0.01 * w.rolling_critical && xi < w.rolling_critical);
        assert!(zeta > 0.2 * w.sliding_critical && zeta < w.sliding_critical);

        let u = |xi_: &Vector3<f64>,
                 xj_: &Vector3<f64>,
                 qi: &UnitQuaternion<f64>,
                 qj: &UnitQuaternion<f64>| {
            spring_energy(&p, r_i, r_j, xi_, xj_, qi, qj, &ptr)
        };
        let hx = 1e-11; // m
        let ha = 1e-8; // rad
        let mut f_i = Vector3::zeros();
        let mut f_j = Vector3::zeros();
        let mut m_i = Vector3::zeros();
        let mut m_j = Vector3::zeros();
        for a in 0..3 {
            let ex = Vector3::ith(a, hx);
            let ea = Vector3::ith(a, ha);
            f_i[a] =
                -(u(&(x_i + ex), &x_j, &q_i, &q_j) - u(&(x_i - ex), &x_j, &q_i, &q_j)) / (2.0 * hx);
            f_j[a] =
                -(u(&x_i, &(x_j + ex), &q_i, &q_j) - u(&x_i, &(x_j - ex), &q_i, &q_j)) / (2.0 * hx);
            m_i[a] = -(u(&x_i, &x_j, &(rot(ea) * q_i), &q_j)
                - u(&x_i, &x_j, &(rot(-ea) * q_i), &q_j))
                / (2.0 * ha);
            m_j[a] = -(u(&x_i, &x_j, &q_i, &(rot(ea) * q_j))
                - u(&x_i, &x_j, &q_i, &(rot(-ea) * q_j)))
                / (2.0 * ha);
        }
        // Twisting part of the torques: dφ = θ_i·n_c − θ_j·n_c for small rotations θ.
        let dt = 1e-10;
        for a in 0..3 {
            let wv = Vector3::ith(a, ha / dt);
            let z = Vector3::zeros();
            let up = eval(
                TWIST,
                &p,
                &kin(x_i, x_j, r_i, r_j, q_i, q_j, wv, z, dt),
                ptr,
                phi,
            )
            .1;
            let um = eval(
                TWIST,
                &p,
                &kin(x_i, x_j, r_i, r_j, q_i, q_j, -wv, z, dt),
                ptr,
                phi,
            )
            .1;
            m_i[a] -= (up.stored - um.stored) / (2.0 * ha);
            let up = eval(
                TWIST,
                &p,
                &kin(x_i, x_j, r_i, r_j, q_i, q_j, z, wv, dt),
                ptr,
                phi,
            )
            .1;
            let um = eval(
                TWIST,
                &p,
                &kin(x_i, x_j, r_i, r_j, q_i, q_j, z, -wv, dt),
                ptr,
                phi,
            )
            .1;
            m_j[a] -= (up.stored - um.stored) / (2.0 * ha);
        }
        let tol = 1e-6;
        let fs = f.force_i.norm();
        assert!(
            (f.force_i - f_i).norm() < tol * fs,
            "F_i {} vs {}",
            f.force_i,
            f_i
        );
        assert!(
            (-f.force_i - f_j).norm() < tol * fs,
            "F_j {} vs {}",
            -f.force_i,
            f_j
        );
        let ms = f.torque_i.norm().max(f.torque_j.norm());
        assert!(
            (f.torque_i - m_i).norm() < tol * ms,
            "M_i {} vs {}",
            f.torque_i,
            m_i
        );
        assert!(
            (f.torque_j - m_j).norm() < tol * ms,
            "M_j {} vs {}",
            f.torque_j,
            m_j
        );
        // The test resolves the exact gradient: −k_s ζ is off by ≈ δ/d ≈ 1.3e-2.
        let raw = r_i * (q_i * ptr.0) - r_j * (q_j * ptr.1);
        let approx = -w.sliding_stiffness * (raw - raw.dot(&k.normal) * k.normal);
        assert!((approx - f_i).norm() > 1e3 * tol * fs);
        // Total angular momentum: Σ x × F + M_i + M_j = 0.
        let l = x_i.cross(&f.force_i) + x_j.cross(&-f.force_i) + f.torque_i + f.torque_j;
        let scale = (x_i.norm() + x_j.norm()) * fs + f.torque_i.norm() + f.torque_j.norm();
        assert!(l.norm() < 1e-13 * scale, "|L| = {} of {}", l.norm(), scale);
        println!(
            "gradient: |ΔF|/|F| = {:.1e}, |ΔM_i|/|M| = {:.1e}, |ΔM_j|/|M| = {:.1e}, |L|/scale = {:.1e}",
            (f.force_i - f_i).norm() / fs,
            (f.torque_i - m_i).norm() / ms,
            (f.torque_j - m_j).norm() / ms,
            l.norm() / scale
        );
    }

    // ---------------------------------------------------------------- 3. inelastic motion

    /// Result of one driven run: total booked dissipation, final stored energy, max relative
    /// deviation of the per-event dissipation from k·crit·(|pre| − crit), max residual above crit.
    struct Run {
        dissipated: f64,
        stored: f64,
        event_dev: f64,
        residual: f64,
    }

    /// Counter-rotate the pair (ω_i = −ω_j ⊥ n_c) through a relative angle `angle` in n steps.
    /// Rolling only; pointers start at creation, so |ξ| = 2R sin(θ_rel/2): path = R·θ_rel.
    fn roll_run(p: &PairParams, angle: f64, n: usize) -> Run {
        let r = p.props.radius_i;
        let rr = p.props.reduced_radius;
        let w = p.wada;
        let x_i = Vector3::new(0.0, 0.0, 2.0 * r - 1e-10);
        let x_j = Vector3::zeros();
        let (mut q_i, mut q_j) = (UnitQuaternion::identity(), UnitQuaternion::identity());
        let mut ptr = new_pointers(&static_kin(x_i, x_j, r, r, q_i, q_j));
        let dt = 1e-10;
        let omega = Vector3::new(0.6, -0.8, 0.0) * (0.5 * angle / (n as f64 * dt));
        let mut run = Run {
            dissipated: 0.0,
            stored: 0.0,
            event_dev: 0.0,
            residual: 0.0,
        };
        for _ in 0..n {
            q_i = rot(omega * dt) * q_i;
            q_j = rot(-omega * dt) * q_j;
            let k = kin(x_i, x_j, r, r, q_i, q_j, omega, -omega, dt);
            let pre = xi_of(&k, rr, &ptr);
            let (mut a, mut b) = ptr;
            let mut f = ContactForces::default();
            let mut e = ContactEnergy::default();
            evaluate(ROLL, &w, rr, &k, Some(&mut a), Some(&mut b), &mut f, &mut e);
            ptr = (a, b);
            if e.rolling > 0.0 {
                let formula = w.rolling_stiffness * w.rolling_critical * (pre - w.rolling_critical);
                run.event_dev = run.event_dev.max((e.rolling / formula - 1.0).abs());
            }
            let post = xi_of(&k, rr, &ptr);
            run.residual = run.residual.max(post / w.rolling_critical - 1.0);
            run.dissipated += e.rolling;
            run.stored = e.stored;
        }
        run
    }

    /// Move j tangentially along the arc |x_i − x_j| = d (n_c turns by β): the sliding path of
    /// the contact point is (r_i + r_j)β. Sliding only.
    fn slide_run(p: &PairParams, path: f64, n: usize) -> Run {
        let r = p.props.radius_i;
        let rr = p.props.reduced_radius;
        let w = p.wada;
        let d = 2.0 * r - 1e-10;
        let beta_total = path / (2.0 * r);
        let id = UnitQuaternion::identity();
        let x_i = Vector3::zeros();
        let x_j = |beta: f64| Vector3::new(d * beta.sin(), 0.0, -d * beta.cos());
        let mut ptr = new_pointers(&static_kin(x_i, x_j(0.0), r, r, id, id));
        let mut run = Run {
            dissipated: 0.0,
            stored: 0.0,
            event_dev: 0.0,
            residual: 0.0,
        };
        for step in 1..=n {
            let beta = beta_total * step as f64 / n as f64;
            let k = static_kin(x_i, x_j(beta), r, r, id, id);
            let pre = zeta_of(&k, &ptr);
            let (mut a, mut b) = ptr;
            let mut f = ContactForces::default();
            let mut e = ContactEnergy::default();
            evaluate(
                SLIDE,
                &w,
                rr,
                &k,
                Some(&mut a),
                Some(&mut b),
                &mut f,
                &mut e,
            );
            ptr = (a, b);
            if e.sliding > 0.0 {
                let formula = w.sliding_stiffness * w.sliding_critical * (pre - w.sliding_critical);
                run.event_dev = run.event_dev.max((e.sliding / formula - 1.0).abs());
            }
            run.residual = run
                .residual
                .max(zeta_of(&k, &ptr) / w.sliding_critical - 1.0);
            run.dissipated += e.sliding;
            run.stored = e.stored;
        }
        run
    }

    /// Twist from φ = φ_start by `angle` (signed) in n steps about n_c. Twisting only.
    fn twist_run(p: &PairParams, phi: &mut f64, angle: f64, n: usize) -> Run {
        let r = p.props.radius_i;
        let w = p.wada;
        let id = UnitQuaternion::identity();
        let dt = 1e-10;
        let (x_i, x_j) = (Vector3::new(0.0, 0.0, 2.0 * r), Vector3::zeros());
        let om = Vector3::z() * (0.5 * angle / (n as f64 * dt));
        let k = kin(x_i, x_j, r, r, id, id, om, -om, dt);
        let mut run = Run {
            dissipated: 0.0,
            stored: 0.0,
            event_dev: 0.0,
            residual: 0.0,
        };
        for _ in 0..n {
            let pre = (*phi + angle / n as f64).abs();
            let mut f = ContactForces::default();
            let mut e = ContactEnergy::default();
            wada_twist(p, &k, phi, &mut f, &mut e);
            if e.twisting > 0.0 {
                let formula =
                    w.twisting_stiffness * w.twisting_critical * (pre - w.twisting_critical);
                run.event_dev = run.event_dev.max((e.twisting / formula - 1.0).abs());
            }
            run.residual = run.residual.max(phi.abs() / w.twisting_critical - 1.0);
            run.dissipated += e.twisting;
            run.stored = e.stored;
        }
        run
    }

    /// Per-event deviations must fall ∝ dt (booked − formula = ½k e², e ∝ dt).
    fn assert_linear_convergence(name: &str, devs: &[f64; 3]) {
        println!(
            "{name}: per-event |D/(k crit e) − 1| at dt, dt/10, dt/100 = {:.3e}, {:.3e}, {:.3e}",
            devs[0], devs[1], devs[2]
        );
        for w in devs.windows(2) {
            let ratio = w[0] / w[1];
            assert!((8.0..12.5).contains(&ratio), "{name}: ratio {ratio}");
        }
    }

    #[test]
    fn inelastic_rolling_dissipates_e_roll() {
        let m_r = 8.0;
        let p = params(0.6e-6, 0.6e-6, (m_r, 2.5, 1.0));
        let (rr, w, pr) = (p.props.reduced_radius, p.wada, p.props);
        // E_roll = 6π²γRξ_crit m_r = k_r ξ_crit · πR/2, k_r = m_r 4F_c/R = 12π γ m_r.
        let e_roll = 6.0 * PI * PI * pr.surface_energy * rr * pr.critical_rolling * m_r;
        let path = PI * rr / 2.0;
        assert!((w.rolling_stiffness * w.rolling_critical * path / e_roll - 1.0).abs() < 1e-12);
        let mut devs = [0.0; 3];
        for (slot, n) in [2_000, 20_000, 200_000].into_iter().enumerate() {
            let run = roll_run(&p, PI / 2.0, n);
            let total = run.dissipated + run.stored;
            println!(
                "rolling n = {n}: (D + U)/E_roll = {:.6}, U_end/(½k ξc²) = {:.6}, residual {:.1e}",
                total / e_roll,
                run.stored / (0.5 * w.rolling_stiffness * w.rolling_critical.powi(2)),
                run.residual
            );
            devs[slot] = run.event_dev;
            if n == 200_000 {
                assert!((total / e_roll - 1.0).abs() < 0.01);
                let u_c = 0.5 * w.rolling_stiffness * w.rolling_critical.powi(2);
                assert!((run.stored / u_c - 1.0).abs() < 1e-3);
                assert!(run.residual < 1e-4);
            }
        }
        assert_linear_convergence("rolling", &devs);
    }

    #[test]
    fn inelastic_sliding_dissipates_k_zeta_crit_path() {
        let p = params(0.6e-6, 0.6e-6, (1.0, 1.0, 1.0));
        let w = p.wada;
        let path = 200.0 * w.sliding_critical;
        let expect = w.sliding_stiffness * w.sliding_critical * path;
        let mut devs = [0.0; 3];
        for (slot, n) in [2_000, 20_000, 200_000].into_iter().enumerate() {
            let run = slide_run(&p, path, n);
            let total = run.dissipated + run.stored;
            println!(
                "sliding n = {n}: (D + U)/(k_s ζc L) = {:.6}, residual {:.1e}",
                total / expect,
                run.residual
            );
            devs[slot] = run.event_dev;
            if n == 200_000 {
                assert!((total / expect - 1.0).abs() < 0.01);
                let u_c = 0.5 * w.sliding_stiffness * w.sliding_critical.powi(2);
                assert!((run.stored / u_c - 1.0).abs() < 1e-3);
                assert!(run.residual < 1e-4);
            }
        }
        assert_linear_convergence("sliding", &devs);
    }

    #[test]
    fn inelastic_twisting_both_directions() {
        let p = params(0.6e-6, 0.6e-6, (1.0, 1.0, 1.0));
        let w = p.wada;
        let (k, pc) = (w.twisting_stiffness, w.twisting_critical);
        let (x_plus, x_minus) = (0.5, 0.3); // excess angles (rad)
        let mut devs = [0.0; 3];
        for (slot, n) in [2_000, 20_000, 200_000].into_iter().enumerate() {
            let mut phi = 0.0;
            let plus = twist_run(&p, &mut phi, pc + x_plus, n);
            assert_eq!(phi, pc);
            // Back through zero: 2φ_crit elastic, then x_minus beyond −φ_crit.
            let minus = twist_run(&p, &mut phi, -(2.0 * pc + x_minus), n);
            assert_eq!(phi, -pc);
            let (rp, rm) = (
                plus.dissipated / (k * pc * x_plus),
                minus.dissipated / (k * pc * x_minus),
            );
            println!("twisting n = {n}: D+/(k_t φc X+) = {rp:.6}, D−/(k_t φc X−) = {rm:.6}");
            assert!((rp - 1.0).abs() < 0.01 && (rm - 1.0).abs() < 0.01);
            assert!((minus.stored / (0.5 * k * pc * pc) - 1.0).abs() < 1e-12);
            assert!(plus.residual <= 0.0 && minus.residual <= 0.0);
            devs[slot] = plus.event_dev.max(minus.event_dev);
        }
        assert_linear_convergence("twisting", &devs);
    }

    // ---------------------------------------------------------------- 4. pointer norms

    #[test]
    fn pointer_norms_stay_unit_over_a_million_steps() {
        let (r_i, r_j) = (0.6e-6, 0.45e-6);
        let p = params(r_i, r_j, (8.0, 2.5, 1.0));
        let (rr, w) = (p.props.reduced_radius, p.wada);
        let dt = 1e-10;
        let x_j = Vector3::new(0.1e-6, 0.2e-6, -0.3e-6);
        let x_i = x_j + (r_i + r_j - 2e-10) * Vector3::new(0.3, -0.5, 0.8).normalize();
        let mut q_i = UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3);
        let mut q_j = UnitQuaternion::from_euler_angles(-1.0, 0.5, 2.5);
        // Rolls, slides and twists: ~1e-4 rad per step relative, events nearly every step.
        let w_i = Vector3::new(2e-4, 1e-4, 3e-4) / dt;
        let w_j = Vector3::new(-1e-4, 2e-4, -1e-4) / dt;
        let mut ptr = new_pointers(&static_kin(x_i, x_j, r_i, r_j, q_i, q_j));
        let mut phi = 0.0f64;
        let (mut drift, mut res_r, mut res_s) = (0.0f64, 0.0f64, 0.0f64);
        let mut booked = [0usize; 3]; // steps with a readjustment booking per channel
        let mut dissipated = 0.0;
        for _ in 0..1_000_000 {
            q_i = rot(w_i * dt) * q_i;
            q_j = rot(w_j * dt) * q_j;
            q_i.renormalize();
            q_j.renormalize();
            let k = kin(x_i, x_j, r_i, r_j, q_i, q_j, w_i, w_j, dt);
            let mut f = ContactForces::default();
            let mut e = ContactEnergy::default();
            evaluate(
                ALL,
                &w,
                rr,
                &k,
                Some(&mut ptr.0),
                Some(&mut ptr.1),
                &mut f,
                &mut e,
            );
            wada_twist(&p, &k, &mut phi, &mut f, &mut e);
            drift = drift
                .max((ptr.0.norm() - 1.0).abs())
                .max((ptr.1.norm() - 1.0).abs());
            res_r = res_r.max(xi_of(&k, rr, &ptr) / w.rolling_critical - 1.0);
            res_s = res_s.max(zeta_of(&k, &ptr) / w.sliding_critical - 1.0);
            for (c, v) in booked.iter_mut().zip([e.rolling, e.sliding, e.twisting]) {
                *c += (v != 0.0) as usize;
            }
            dissipated += e.rolling + e.sliding + e.twisting;
            assert!(f
                .force_i
                .iter()
                .chain(f.torque_i.iter())
                .all(|v| v.is_finite()));
        }
        println!(
            "1e6 steps: max ||p| − 1| = {drift:.2e}; steps booking (roll, slide, twist) = {booked:?}; \
             residual above crit: rolling {res_r:.2e}, sliding {res_s:.2e}; D = {dissipated:.3e} J"
        );
        assert!(drift < 1e-12);
        assert!(booked.iter().all(|&n| n > 100_000), "{booked:?}");
        assert!(phi.abs() <= w.twisting_critical);
        assert!(res_r < 1e-2 && res_s < 1e-2);
    }

    #[test]
    fn unequal_radii_readjustment_books_all_released_energy() {
        // One step with both events at r_i ≠ r_j: D_roll + D_slide = U(before) − U(after).
        let (r_i, r_j) = (0.6e-6, 0.3e-6);
        let p = params(r_i, r_j, (8.0, 2.5, 1.0));
        let w = p.wada;
        let x_j = Vector3::zeros();
        let x_i = Vector3::new(0.0, 0.0, r_i + r_j - 1e-10);
        let id = UnitQuaternion::identity();
        let ptr = new_pointers(&static_kin(x_i, x_j, r_i, r_j, id, id));
        // Relative roll 3θ with r_i θ_i + r_j θ_j = 0 (no slip), plus a common turn ε (slip).
        let (theta, eps) = (4e-3, -6e-4);
        let q_i = rot(Vector3::x() * (theta + eps));
        let q_j = rot(Vector3::x() * (-2.0 * theta + eps));
        let k = static_kin(x_i, x_j, r_i, r_j, q_i, q_j);
        let before = spring_energy(&p, r_i, r_j, &x_i, &x_j, &q_i, &q_j, &ptr);
        let (_, e, after_ptr, _) = eval(ALL, &p, &k, ptr, 0.0);
        assert!(e.rolling > 0.0 && e.sliding > 0.0, "{e:?}");
        let after = spring_energy(&p, r_i, r_j, &x_i, &x_j, &q_i, &q_j, &after_ptr);
        assert!((after / e.stored - 1.0).abs() < 1e-12);
        assert!(((e.rolling + e.sliding) / (before - after) - 1.0).abs() < 1e-9);
        let (xi_a, zeta_a) = (
            xi_of(&k, p.props.reduced_radius, &after_ptr),
            zeta_of(&k, &after_ptr),
        );
        println!(
            "unequal radii: before |ξ|/ξc = {:.4}, |ζ|/ζc = {:.4}; after {:.6}, {:.6}; D_r = {:.3e}, D_s = {:.3e}",
            xi_of(&k, p.props.reduced_radius, &ptr) / w.rolling_critical,
            zeta_of(&k, &ptr) / w.sliding_critical,
            xi_a / w.rolling_critical,
            zeta_a / w.sliding_critical,
            e.rolling,
            e.sliding
        );
        assert!(zeta_a <= w.sliding_critical * (1.0 + 1e-4));
        assert!(xi_a <= w.rolling_critical * 1.1);
    }
}
