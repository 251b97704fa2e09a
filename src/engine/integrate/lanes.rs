//! The first half-step (kick, drift, orientation update) of four consecutive particles at a
//! time in AVX2 lanes (`engine::f64x4`), with the scalar code's bits: every lane does the
//! operations of `super::drift_one` in its order (the quaternion product and norm in
//! nalgebra's order, the small-angle polynomials of [`super::rotation_from_scaled_axis`]). A
//! block with a prescribed particle, or whose rotation angle needs the sin/cos branch, runs
//! `super::drift_one` per particle. SI units.

use super::{first_half_particles, turn, HalfStepCheck};
use crate::engine::f64x4::{transpose, F4, V4};
use nalgebra::{UnitQuaternion, Vector3};

// (the layouts the transposed loads read: three f64 per vector, four per quaternion, i j k w)
const _: () = assert!(
    std::mem::size_of::<Vector3<f64>>() == 24 && std::mem::size_of::<UnitQuaternion<f64>>() == 32
);

/// Four consecutive vectors at `p` in lanes.
///
/// # Safety
/// `p..p + 4` is readable.
#[inline(always)]
unsafe fn load_vectors(p: *const Vector3<f64>) -> V4 {
    V4::load_aos(p as *const f64)
}

/// Lanes back into four consecutive vectors at `p`.
///
/// # Safety
/// `p..p + 4` is writable.
#[inline(always)]
unsafe fn store_vectors(p: *mut Vector3<f64>, v: V4) {
    v.store_aos(p as *mut f64)
}

/// [`super::first_half_range`] in blocks of four particles (the remainder and the blocks the
/// lanes do not take: per particle).
///
/// # Safety
/// The CPU has AVX2; every slice has the length of `xs`.
#[allow(clippy::too_many_arguments)]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn first_half_range(
    xs: &mut [Vector3<f64>],
    vs: &mut [Vector3<f64>],
    ws: &mut [Vector3<f64>],
    qs: &mut [UnitQuaternion<f64>],
    p_force: &[Vector3<f64>],
    p_torque: &[Vector3<f64>],
    mass: &[f64],
    inertia: &[f64],
    prescribed: &[bool],
    reference: Option<&[Vector3<f64>]>,
    dt: f64,
    orientations: bool,
) -> HalfStepCheck {
    let n = xs.len();
    debug_assert!(
        [vs.len(), ws.len(), qs.len(), p_force.len(), p_torque.len()]
            .iter()
            .chain([mass.len(), inertia.len(), prescribed.len()].iter())
            .all(|&m| m == n)
    );
    let s = F4::splat;
    let zero = s(0.0);
    let mut max_d2 = 0.0f64;
    let mut bad = 0.0;
    let mut l = 0;
    while l < n {
        let block = l + 4 <= n && !prescribed[l..l + 4].iter().any(|&p| p);
        let per_particle = !block;
        if block {
            // kick and drift
            let f = load_vectors(p_force.as_ptr().add(l));
            let t = load_vectors(p_torque.as_ptr().add(l));
            let half = s(0.5 * dt);
            let v = load_vectors(vs.as_ptr().add(l))
                .add(f.scale(half / F4::load_ptr(mass.as_ptr().add(l))));
            let w = load_vectors(ws.as_ptr().add(l))
                .add(t.scale(half / F4::load_ptr(inertia.as_ptr().add(l))));
            let x = load_vectors(xs.as_ptr().add(l)).add(v.scale(s(dt)));
            store_vectors(vs.as_mut_ptr().add(l), v);
            store_vectors(ws.as_mut_ptr().add(l), w);
            store_vectors(xs.as_mut_ptr().add(l), x);
            // orientation: q ← exp(ω dt) q, normalised, where ω ≠ 0
            if orientations {
                let turning = w.x.ne(zero) | w.y.ne(zero) | w.z.ne(zero);
                let h = w.scale(s(dt)).scale(s(0.5));
                let x2 = h.norm_squared();
                if turning.and_not(x2.lt(s(1e-4))).bits() != 0 {
                    // a large angle (sin/cos): these four per particle
                    for m in l..l + 4 {
                        turn(&mut qs[m], &ws[m], dt);
                    }
                } else if turning.bits() != 0 {
                    let one = s(1.0);
                    let sinc = one - x2 / s(6.0) * (one - x2 / s(20.0) * (one - x2 / s(42.0)));
                    let cos = one - x2 / s(2.0) * (one - x2 / s(12.0) * (one - x2 / s(30.0)));
                    let (ri, rj, rk, rw) = (h.x * sinc, h.y * sinc, h.z * sinc, cos);
                    let qp = qs.as_mut_ptr().add(l) as *mut f64;
                    let [qi, qj, qk, qw] =
                        transpose([0, 1, 2, 3].map(|m| F4::load_ptr(qp.add(4 * m))));
                    // nalgebra's Quaternion product (rot * q), then `new_normalize`
                    let pw = rw * qw - ri * qi - rj * qj - rk * qk;
                    let pi = rw * qi + ri * qw + rj * qk - rk * qj;
                    let pj = rw * qj - ri * qk + rj * qw + rk * qi;
                    let pk = rw * qk + ri * qj - rj * qi + rk * qw;
                    let norm = ((pi * pi + pk * pk) + (pj * pj + pw * pw)).sqrt();
                    let out = [
                        turning.select(pi / norm, qi),
                        turning.select(pj / norm, qj),
                        turning.select(pk / norm, qk),
                        turning.select(pw / norm, qw),
                    ];
                    for (m, r) in transpose(out).iter().enumerate() {
                        r.store_ptr(qp.add(4 * m));
                    }
                }
            }
            let nonfinite = x.x * zero + x.y * zero + x.z * zero;
            for b in nonfinite.to_array() {
                bad += b;
            }
            if let Some(r) = reference {
                let d2 = x.sub(load_vectors(r.as_ptr().add(l))).norm_squared();
                for d2 in d2.to_array() {
                    if d2 > max_d2 {
                        max_d2 = d2;
                    }
                }
            }
        }
        if per_particle {
            first_half_particles(
                l..(l + 4).min(n),
                xs,
                vs,
                ws,
                qs,
                p_force,
                p_torque,
                mass,
                inertia,
                prescribed,
                reference,
                dt,
                orientations,
                &mut max_d2,
                &mut bad,
            );
        }
        l += 4;
    }
    HalfStepCheck {
        max_displacement2: max_d2,
        finite: bad == 0.0,
    }
}
