//! Velocity Verlet for translation and rotation, in the order of LAMMPS `nve/sphere`
//! (physics.md §5 item 6): half kick, drift (positions and orientations), then — in
//! `simulation` — contact update and forces at x(t+dt) with the half-step velocities, then the
//! second half kick. Prescribed particles are moved with their velocity and ω, never kicked.

#[cfg(target_arch = "x86_64")]
mod lanes;
use crate::engine::system::Particles;
use nalgebra::{UnitQuaternion, Vector3};
use rayon::prelude::*;

/// Particles per parallel chunk (elementwise updates: any split gives the same bits).
const CHUNK: usize = 2048;

#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn drift_one(
    x: &mut Vector3<f64>,
    v: &mut Vector3<f64>,
    w: &mut Vector3<f64>,
    q: &mut UnitQuaternion<f64>,
    f: &Vector3<f64>,
    t: &Vector3<f64>,
    mass: f64,
    inertia: f64,
    prescribed: bool,
    dt: f64,
    orientations: bool,
) {
    if !prescribed {
        *v += f * (0.5 * dt / mass);
        *w += t * (0.5 * dt / inertia);
    }
    *x += *v * dt;
    if orientations {
        turn(q, w, dt);
    }
}

/// `q ← exp(ω dt) q`, normalised, where ω ≠ 0.
#[inline(always)]
fn turn(q: &mut UnitQuaternion<f64>, w: &Vector3<f64>, dt: f64) {
    if w.x != 0.0 || w.y != 0.0 || w.z != 0.0 {
        let rot = rotation_from_scaled_axis(*w * dt);
        *q = UnitQuaternion::new_normalize((rot * *q).into_inner());
    }
}

/// The rotation by |a| about â as a unit quaternion, `exp((0, a/2))` =
/// `(cos(|a|/2), sin(|a|/2)/|a| · a)` (what `UnitQuaternion::from_scaled_axis` computes). For a
/// half-angle x < 0.01 rad (every time step of a stable run) cos x and sin(x)/x are their Taylor
/// polynomials to x⁶, whose truncation errors (x⁸/8!, x⁸/9!) are below 1e-21; larger angles use
/// sin and cos.
#[inline]
pub fn rotation_from_scaled_axis(a: Vector3<f64>) -> UnitQuaternion<f64> {
    let h = 0.5 * a;
    let x2 = h.norm_squared();
    let (sinc, cos) = if x2 < 1e-4 {
        (
            1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0)),
            1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0)),
        )
    } else {
        let x = x2.sqrt();
        (x.sin() / x, x.cos())
    };
    UnitQuaternion::new_unchecked(nalgebra::Quaternion::from_parts(cos, h * sinc))
}

/// What the fused checks of a half step found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfStepCheck {
    /// Largest squared displacement from the reference positions (m²); 0 without reference.
    pub max_displacement2: f64,
    /// Every value written or read by the pass was finite (false: some NaN or ±inf).
    pub finite: bool,
}

impl HalfStepCheck {
    fn merge(self, o: HalfStepCheck) -> HalfStepCheck {
        HalfStepCheck {
            max_displacement2: self.max_displacement2.max(o.max_displacement2),
            finite: self.finite && o.finite,
        }
    }
}

/// 0 for finite components, NaN for a NaN or an infinite one (added up: one test per pass).
#[inline(always)]
fn nonfinite(v: &Vector3<f64>) -> f64 {
    v.x * 0.0 + v.y * 0.0 + v.z * 0.0
}

/// First half of the particles of a set of slices (all starting at the same particle): kick, drift,
/// displacement from `reference` (if given) and finiteness of the new positions.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn first_half_range(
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
    lanes: bool,
) -> HalfStepCheck {
    // (the lanes pay off through the quaternion update; kick and drift alone are as fast per
    // particle: measured, benches/abtime.sh row 9)
    #[cfg(target_arch = "x86_64")]
    if lanes && orientations {
        // SAFETY: `lanes` only where the CPU has AVX2 (`forces::lanes::available`); the slices
        // have one length (the callers' ranges)
        return unsafe {
            lanes::first_half_range(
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
            )
        };
    }
    let _ = lanes;
    let (mut max_d2, mut bad) = (0.0f64, 0.0);
    first_half_particles(
        0..xs.len(),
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
    HalfStepCheck {
        max_displacement2: max_d2,
        finite: bad == 0.0,
    }
}

/// [`drift_one`] for the particles `range` of the slices, raising `max_d2` to their largest
/// squared displacement from `reference` and adding NaN to `bad` for a non-finite position.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn first_half_particles(
    range: std::ops::Range<usize>,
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
    max_d2: &mut f64,
    bad: &mut f64,
) {
    for l in range {
        drift_one(
            &mut xs[l],
            &mut vs[l],
            &mut ws[l],
            &mut qs[l],
            &p_force[l],
            &p_torque[l],
            mass[l],
            inertia[l],
            prescribed[l],
            dt,
            orientations,
        );
        *bad += nonfinite(&xs[l]);
        if let Some(r) = reference {
            let d2 = (xs[l] - r[l]).norm_squared();
            if d2 > *max_d2 {
                *max_d2 = d2;
            }
        }
    }
}

/// First half: `v += ½dt f/m`, `ω += ½dt τ/I`, `x += dt v`, `q ← exp(ω dt) q`.
pub fn first_half(p: &mut Particles, dt: f64, parallel: bool) {
    first_half_checked(p, dt, parallel, None, true, false);
}

/// [`first_half`], also returning the largest squared displacement from `reference` (one
/// position per particle; the neighbour list's build positions) and whether every new position
/// is finite, computed in the same pass. The orientations are advanced only when
/// `orientations` (a model whose laws read them: `System::reads_orientations`); else they keep
/// their values. `lanes`: four particles at a time in AVX2 lanes (`integrate::lanes`, the same
/// bits; only where the CPU has AVX2).
pub fn first_half_checked(
    p: &mut Particles,
    dt: f64,
    parallel: bool,
    reference: Option<&[Vector3<f64>]>,
    orientations: bool,
    lanes: bool,
) -> HalfStepCheck {
    let n = p.len();
    let reference = reference.filter(|r| r.len() == n);
    let (mass, inertia, prescribed) = (&p.mass, &p.inertia, &p.prescribed);
    let (force, torque) = (&p.force, &p.torque);
    if parallel && n > 2 * CHUNK {
        p.position
            .par_chunks_mut(CHUNK)
            .zip(p.velocity.par_chunks_mut(CHUNK))
            .zip(p.omega.par_chunks_mut(CHUNK))
            .zip(p.orientation.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (((xs, vs), ws), qs))| {
                let r = c * CHUNK..c * CHUNK + xs.len();
                first_half_range(
                    xs,
                    vs,
                    ws,
                    qs,
                    &force[r.clone()],
                    &torque[r.clone()],
                    &mass[r.clone()],
                    &inertia[r.clone()],
                    &prescribed[r.clone()],
                    reference.map(|x| &x[r]),
                    dt,
                    orientations,
                    lanes,
                )
            })
            .reduce(
                || HalfStepCheck {
                    max_displacement2: 0.0,
                    finite: true,
                },
                HalfStepCheck::merge,
            )
    } else {
        first_half_range(
            &mut p.position,
            &mut p.velocity,
            &mut p.omega,
            &mut p.orientation,
            force,
            torque,
            mass,
            inertia,
            prescribed,
            reference,
            dt,
            orientations,
            lanes,
        )
    }
}

/// Second half of particles in slices starting at the same particle; finiteness of the new
/// velocities and of the forces and torques.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn second_half_range(
    vs: &mut [Vector3<f64>],
    ws: &mut [Vector3<f64>],
    force: &[Vector3<f64>],
    torque: &[Vector3<f64>],
    mass: &[f64],
    inertia: &[f64],
    prescribed: &[bool],
    half: f64,
) -> bool {
    let mut bad = 0.0;
    for l in 0..vs.len() {
        let (f, t) = (&force[l], &torque[l]);
        if !prescribed[l] {
            vs[l] += f * (half / mass[l]);
            ws[l] += t * (half / inertia[l]);
        }
        bad += nonfinite(&vs[l]) + nonfinite(&ws[l]) + nonfinite(f) + nonfinite(t);
    }
    bad == 0.0
}

/// Second half: `v += ½dt f/m`, `ω += ½dt τ/I` with the forces at t + dt. Returns whether the
/// new velocities and angular velocities and the forces and torques are all finite.
pub fn second_half(p: &mut Particles, dt: f64, parallel: bool) -> bool {
    let half = 0.5 * dt;
    let n = p.len();
    let (mass, inertia, prescribed) = (&p.mass, &p.inertia, &p.prescribed);
    let (force, torque) = (&p.force, &p.torque);
    if parallel && n > 2 * CHUNK {
        p.velocity
            .par_chunks_mut(CHUNK)
            .zip(p.omega.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (vs, ws))| {
                let r = c * CHUNK..c * CHUNK + vs.len();
                second_half_range(
                    vs,
                    ws,
                    &force[r.clone()],
                    &torque[r.clone()],
                    &mass[r.clone()],
                    &inertia[r.clone()],
                    &prescribed[r],
                    half,
                )
            })
            .reduce(|| true, |a, b| a && b)
    } else {
        second_half_range(
            &mut p.velocity,
            &mut p.omega,
            force,
            torque,
            mass,
            inertia,
            prescribed,
            half,
        )
    }
}

/// Most ranges a team pass splits the particles into.
const MAX_RANGES: usize = 64;

/// A raw slice pointer shared by the ranges of a team pass (each range touches its own part).
#[derive(Clone, Copy)]
struct Shared<T>(*mut T);
// SAFETY: the ranges of a team pass write disjoint index ranges
unsafe impl<T> Send for Shared<T> {}
unsafe impl<T> Sync for Shared<T> {}

impl<T> Shared<T> {
    fn of(v: &mut [T]) -> Self {
        Shared(v.as_mut_ptr())
    }
    /// # Safety
    /// `range` lies within the slice and no other live reference overlaps it.
    #[allow(clippy::mut_from_ref)]
    unsafe fn part<'a>(self, range: &std::ops::Range<usize>) -> &'a mut [T] {
        std::slice::from_raw_parts_mut(self.0.add(range.start), range.len())
    }
}

/// Particles of range `r` of `ranges` equal ranges.
fn particle_range(n: usize, ranges: usize, r: usize) -> std::ops::Range<usize> {
    r * n / ranges..(r + 1) * n / ranges
}

/// [`first_half_checked`] on a thread team: one contiguous range of particles per thread
/// (elementwise updates and an order-free max/and merge: the same bits as the serial pass).
pub fn first_half_checked_team(
    p: &mut Particles,
    dt: f64,
    reference: Option<&[Vector3<f64>]>,
    orientations: bool,
    lanes: bool,
    team: &mut crate::engine::team::Team,
) -> HalfStepCheck {
    let n = p.len();
    let ranges = team.size().min(MAX_RANGES);
    let reference = reference.filter(|r| r.len() == n);
    let (mass, inertia, prescribed) = (&p.mass, &p.inertia, &p.prescribed);
    let (force, torque) = (&p.force, &p.torque);
    let (xs, vs, ws, qs) = (
        Shared::of(&mut p.position),
        Shared::of(&mut p.velocity),
        Shared::of(&mut p.omega),
        Shared::of(&mut p.orientation),
    );
    let mut checks = [HalfStepCheck {
        max_displacement2: 0.0,
        finite: true,
    }; MAX_RANGES];
    let out = Shared::of(&mut checks);
    team.run(&|r| {
        if r >= ranges {
            return;
        }
        let rg = particle_range(n, ranges, r);
        // SAFETY: the ranges are disjoint and each runs once
        let check = unsafe {
            first_half_range(
                xs.part(&rg),
                vs.part(&rg),
                ws.part(&rg),
                qs.part(&rg),
                &force[rg.clone()],
                &torque[rg.clone()],
                &mass[rg.clone()],
                &inertia[rg.clone()],
                &prescribed[rg.clone()],
                reference.map(|x| &x[rg.clone()]),
                dt,
                orientations,
                lanes,
            )
        };
        // SAFETY: entry r is written by range r only
        unsafe { out.part(&(r..r + 1))[0] = check };
    });
    checks[..ranges].iter().fold(checks[0], |a, &b| a.merge(b))
}

/// [`second_half`] on a thread team (one range of particles per thread; the same bits).
pub fn second_half_team(p: &mut Particles, dt: f64, team: &mut crate::engine::team::Team) -> bool {
    let half = 0.5 * dt;
    let n = p.len();
    let ranges = team.size().min(MAX_RANGES);
    let (mass, inertia, prescribed) = (&p.mass, &p.inertia, &p.prescribed);
    let (force, torque) = (&p.force, &p.torque);
    let (vs, ws) = (Shared::of(&mut p.velocity), Shared::of(&mut p.omega));
    let mut finite = [true; MAX_RANGES];
    let out = Shared::of(&mut finite);
    team.run(&|r| {
        if r >= ranges {
            return;
        }
        let rg = particle_range(n, ranges, r);
        // SAFETY: the ranges are disjoint and each runs once
        let ok = unsafe {
            second_half_range(
                vs.part(&rg),
                ws.part(&rg),
                &force[rg.clone()],
                &torque[rg.clone()],
                &mass[rg.clone()],
                &inertia[rg.clone()],
                &prescribed[rg.clone()],
                half,
            )
        };
        // SAFETY: entry r is written by range r only
        unsafe { out.part(&(r..r + 1))[0] = ok };
    });
    finite[..ranges].iter().all(|&f| f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_from_scaled_axis_matches_nalgebra() {
        let mut worst: f64 = 0.0;
        for &angle in &[
            1e-12, 1e-8, 1e-5, 1e-3, 1.5e-2, 0.0199, 0.02, 0.021, 0.3, 2.0, 3.1,
        ] {
            for axis in [
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::new(0.3, -0.5, 0.8).normalize(),
                Vector3::new(-2.0, 1.0, 0.5).normalize(),
            ] {
                let a = axis * angle;
                let ours = rotation_from_scaled_axis(a);
                let theirs = UnitQuaternion::from_scaled_axis(a);
                let d = (ours.coords - theirs.coords).norm();
                worst = worst.max(d);
                assert!(d < 4e-16, "angle {angle}: {d:e}");
                assert!((ours.coords.norm() - 1.0).abs() < 4e-16);
            }
        }
        eprintln!("rotation_from_scaled_axis: worst |q − q_nalgebra| = {worst:.1e}");
    }
}
