//! The lane kernel: the pair pass over blocks of 4 consecutive pairs in AVX2 registers ([`F4`]),
//! chosen at run time (`is_x86_feature_detected!`), for two families of contact models:
//! - the full Wada/Seizinger model (JKR normal, viscoelastic or constant damping, Wada sliding,
//!   rolling and twisting springs): this file;
//! - the LAMMPS-family model of `pair_style granular` (JKR normal, the same damping laws,
//!   `tangential mindlin`, `rolling sds`, `twisting marshall`): [`lammps`].
//!
//! Per block: each pair's inputs are gathered by scalar code (centre difference, relative
//! velocity and spin, the histories; nalgebra's own operations, so the same bits), then every
//! pair is evaluated lane-wise as if it were a quiet live contact: JKR root from the warm start
//! with exactly the scalar solver's steps (one Halley-or-Newton step, then one Newton step, the
//! result after the first when its stop test passes), force, potential, contact radius,
//! damping ([`normal_block`], shared by both families), then the family's springs. A lane is
//! *quiet* when its contact is live and does not break, the solver stops within those two steps
//! and stays at t > 0, and no spring leaves its elastic branch (Wada: no readjustment,
//! |ξ| ≤ ξ_crit, |ζ| ≤ ζ_crit, |φ| ≤ φ_crit; LAMMPS: no spring at its cap). Then, in pair
//! order, a quiet lane's results are committed (state, step totals, sink) and every other pair
//! — not in contact, created, broken, readjusted or capped, or a solver that needs a cold start
//! or a third step — is run by the scalar kernel ([`super::pair`]), which stays the reference.
//!
//! Same bits: each lane does the scalar code's IEEE operations in its order (Rust does not
//! contract to FMA; nalgebra's dot and cross orders, [`V4`]), and the totals and the sink see
//! the pairs in pair order, so forces, torques, states and energy sums are bit-identical to
//! the scalar kernel's (tested: `tests/lanes.rs`, the threads and crosscheck suites with the
//! kernel on and off). One exception by construction: a quiet Wada pair adds nothing to the
//! sliding, rolling, twisting and stiffness-change sums where the scalar code adds +0.0, which
//! cannot change a sum that starts at +0.0.

use super::{get, pair, Endpoint, LaneKind, Sink, StepTotals, Tangential, Views};
use crate::channel::Channel;
use crate::contact::damping::DampingModel;
use crate::contact::jkr::U_BREAK as UC;
use crate::contact::normal::NormalModel;
use crate::contact::twisting::TwistingModel;
use crate::engine::f64x4::{transpose, F4, V4};
use nalgebra::Vector3;
use std::sync::OnceLock;

pub(super) mod lammps;

/// True when this CPU runs the lane kernel (AVX2) and `DUSTMD_LANES=0` does not switch it off
/// (checked once per process).
pub fn available() -> bool {
    static AVAILABLE: OnceLock<bool> = OnceLock::new();
    *AVAILABLE.get_or_init(|| {
        std::env::var("DUSTMD_LANES").map_or(true, |v| v != "0")
            && std::is_x86_feature_detected!("avx2")
    })
}

/// True when the laws of `v` have lane forms of family `kind` for every pair type (the
/// tangential kernel of that family is checked by the caller: [`Tangential::LANES`]).
pub(super) fn supported<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
    v: &Views<'_, N, D, Tw>,
    kind: LaneKind,
) -> bool {
    match kind {
        LaneKind::None => false,
        LaneKind::Wada => {
            supported_normal(v) && Tw::LANE_WADA && v.rotation.len() == v.position.len()
        }
        LaneKind::Lammps => supported_normal(v) && lammps::supported(v),
    }
}

/// The normal and damping laws have lane forms for every pair type: the JKR normal law (no
/// per-contact state, no dissipation while live) and a damping law of the form `c_a a + c_0`
/// (or none).
fn supported_normal<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
    v: &Views<'_, N, D, Tw>,
) -> bool {
    !N::STATE
        && !N::DISSIPATES
        && v.laws.normal_pairs.len() == v.params.len()
        && v.laws
            .normal_pairs
            .iter()
            .all(|np| v.laws.law.lane_jkr(np).is_some())
        && (!D::ACTIVE
            || v.laws
                .damping_pairs
                .iter()
                .all(|dp| v.laws.damping.lane_coefficient(dp).is_some()))
}

// ---- the normal law and damping, shared by the families ----

/// The normal-law and damping constants of one pair type, as the scalar code uses them.
#[derive(Clone, Copy)]
struct NormalScalars {
    critical_overlap: f64,
    g_per_overlap: f64,
    force_scale: f64,
    potential_scale: f64,
    equilibrium_radius: f64,
    break_overlap: f64,
    damping_per_radius: f64,
    damping_constant: f64,
    break_inclusive: bool,
}

impl NormalScalars {
    #[inline(always)]
    fn of<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        pt: usize,
    ) -> NormalScalars {
        // SAFETY (indexing): pt is a pair type of the model; `supported` checked every table
        let jkr = v
            .laws
            .law
            .lane_jkr(&v.laws.normal_pairs[pt])
            .expect("lane kernel: checked by `supported`");
        let (damping_per_radius, damping_constant) = if D::ACTIVE {
            v.laws
                .damping
                .lane_coefficient(&v.laws.damping_pairs[pt])
                .expect("lane kernel: checked by `supported`")
        } else {
            (0.0, 0.0)
        };
        NormalScalars {
            critical_overlap: jkr.critical_overlap,
            g_per_overlap: jkr.g_per_overlap,
            force_scale: jkr.force_scale,
            potential_scale: jkr.potential_scale,
            equilibrium_radius: jkr.equilibrium_radius,
            break_overlap: jkr.break_overlap,
            damping_per_radius,
            damping_constant,
            break_inclusive: jkr.break_inclusive,
        }
    }
}

/// [`NormalScalars`] in lanes (lane l: the pair type of the block's pair l).
#[derive(Clone, Copy)]
struct NormalConsts {
    critical_overlap: F4,
    g_per_overlap: F4,
    force_scale: F4,
    potential_scale: F4,
    equilibrium_radius: F4,
    break_overlap: F4,
    damping_per_radius: F4,
    damping_constant: F4,
    break_inclusive: bool,
}

/// Lanes of field `$f` of four per-pair-type records `$s`.
macro_rules! lane {
    ($s:ident . $f:ident) => {
        F4::load(&[$s[0].$f, $s[1].$f, $s[2].$f, $s[3].$f])
    };
}
use lane;

impl NormalConsts {
    #[inline(always)]
    fn lanes(s: [&NormalScalars; 4]) -> NormalConsts {
        NormalConsts {
            critical_overlap: lane!(s.critical_overlap),
            g_per_overlap: lane!(s.g_per_overlap),
            force_scale: lane!(s.force_scale),
            potential_scale: lane!(s.potential_scale),
            equilibrium_radius: lane!(s.equilibrium_radius),
            break_overlap: lane!(s.break_overlap),
            damping_per_radius: lane!(s.damping_per_radius),
            damping_constant: lane!(s.damping_constant),
            // (the detach rule is the law's, the same for every pair type)
            break_inclusive: s[0].break_inclusive,
        }
    }
}

use crate::contact::jkr::solver::{FOUR_UC, SIX_UC2, TOL, TWELVE_UC, TWELVE_UC2, TWENTYFOUR_UC};

/// One step of `jkr::newton_t` on h(t) in every lane (Halley where `first` and its basin test
/// pass, else Newton), branch-free. Returns (next t, stop test passed, next t > 0).
#[inline(always)]
fn solver_step(g: F4, t: F4, first: bool) -> (F4, F4, F4) {
    let c = F4::splat;
    let h = t * t * ((t + c(FOUR_UC)) * t + c(SIX_UC2)) - g;
    let dh = ((c(4.0) * t + c(TWELVE_UC)) * t + c(TWELVE_UC2)) * t;
    let d2h = (c(12.0) * t + c(TWENTYFOUR_UC)) * t + c(TWELVE_UC2);
    let dh2 = dh * dh;
    let hd2 = h * d2h;
    let halley = if first {
        hd2.abs().le(c(0.5) * dh2)
    } else {
        F4::mask_of(0)
    };
    let num = halley.select(c(2.0) * h * dh, h);
    let den = halley.select(c(2.0) * dh2 - hd2, dh);
    let step = num / den;
    let next = t - step;
    let us = (c(UC) + t) * step.abs();
    let done_halley = (c(36.0) * us * us * us).le(c(TOL) * dh2);
    let done_newton = (d2h * step * step).le(c(2.0 * TOL) * (c(UC) + next) * dh);
    let done = halley.select(done_halley, done_newton);
    (next, done, next.gt(c(0.0)))
}

/// The JKR normal law and the damping of a block, as the scalar `pair` computes them.
struct NormalLanes {
    d: F4,
    n: V4,
    overlap: F4,
    /// Mask: the contact breaks this step.
    breaks: F4,
    /// Mask: the solver stopped within two steps at t > 0 from a warm start.
    solved: F4,
    u: F4,
    contact_radius: F4,
    elastic: F4,
    potential: F4,
    damping_coefficient: F4,
    damping_work: F4,
    normal_total: F4,
}

/// The normal part of a block: geometry, JKR root from the warm start (the linear
/// extrapolation of the last two roots), force, potential (when `book && store`), contact
/// radius, damping (`damped`: [`DampingModel::ACTIVE`]; its work when `book`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn normal_block(
    damped: bool,
    book: bool,
    store: bool,
    dvec: V4,
    (r_i, r_j): (F4, F4),
    (u_prev, u_prev2): (F4, F4),
    rel_velocity: V4,
    c: &NormalConsts,
    dt: f64,
) -> NormalLanes {
    let s = F4::splat;
    let zero = s(0.0);
    let d2 = dvec.norm_squared();
    let rsum = r_i + r_j;
    let d = d2.sqrt();
    let overlap = rsum - d;
    let breaks = if c.break_inclusive {
        overlap.le(c.break_overlap)
    } else {
        overlap.lt(c.break_overlap)
    };
    let n = dvec.scale(s(1.0) / d);

    let guess = u_prev2.gt(zero).select(s(2.0) * u_prev - u_prev2, u_prev);
    let g = (overlap + c.critical_overlap) * c.g_per_overlap;
    let t0 = guess - s(UC);
    let warm = g.gt(zero) & t0.gt(zero);
    let (t1, done1, pos1) = solver_step(g, t0, true);
    let (t2, done2, pos2) = solver_step(g, t1, false);
    let after_one = pos1 & done1;
    let after_two = pos1.and_not(done1) & pos2 & done2;
    let solved = warm & (after_one | after_two);
    let u = s(UC) + after_one.select(t1, t2);
    let u2 = u * u;
    let u3 = u2 * u;
    let elastic = c.force_scale * (u3 * u3 - u3);
    let contact_radius = c.equilibrium_radius * u2;
    let potential = if book && store {
        let u4 = u2 * u2;
        c.potential_scale * (u4 * ((s(0.8) * u3 - s(4.0 / 3.0)) * u3 + s(1.0 / 3.0)))
    } else {
        zero
    };

    let (damping_coefficient, damping_force, damping_work) = if damped {
        let rate = -rel_velocity.dot(n);
        let coefficient = c.damping_per_radius * contact_radius + c.damping_constant;
        let force = coefficient * rate;
        (
            coefficient,
            force,
            if book { force * rate * s(dt) } else { zero },
        )
    } else {
        (zero, zero, zero)
    };
    NormalLanes {
        d,
        n,
        overlap,
        breaks,
        solved,
        u,
        contact_radius,
        elastic,
        potential,
        damping_coefficient,
        damping_work,
        normal_total: elastic + damping_force,
    }
}

/// The per-lane results of the normal part that every family commits.
struct NormalOut {
    u: [f64; 4],
    normal_total: [f64; 4],
    overlap: [f64; 4],
    damping_work: [f64; 4],
    potential: [f64; 4],
}

impl NormalOut {
    #[inline(always)]
    fn of(nl: &NormalLanes) -> NormalOut {
        NormalOut {
            u: nl.u.to_array(),
            normal_total: nl.normal_total.to_array(),
            overlap: nl.overlap.to_array(),
            damping_work: nl.damping_work.to_array(),
            potential: nl.potential.to_array(),
        }
    }

    /// Commit lane `l`'s normal part of pair `k`: as the scalar `pair` does for a live contact
    /// that stays live.
    ///
    /// # Safety
    /// As [`super::pair`].
    #[inline(always)]
    unsafe fn commit<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential>(
        &self,
        v: &Views<'_, N, D, Tw>,
        k: usize,
        l: usize,
        tot: &mut StepTotals,
    ) {
        let solver = v.solver.at(k);
        *solver = [self.u[l], solver[0]];
        if T::BOOK && D::ACTIVE {
            tot.dissipated[Channel::Damping] += self.damping_work[l];
        }
        if T::BOOK && T::STORE {
            tot.stored_normal += self.potential[l];
        }
        let normal_total = self.normal_total[l];
        if -normal_total > tot.max_tension {
            tot.max_tension = -normal_total;
        }
        if self.overlap[l] > tot.max_overlap {
            tot.max_overlap = self.overlap[l];
        }
        tot.active += 1;
        tot.lane_contacts += 1;
    }
}

/// Lane `l` of three component arrays as a vector.
#[inline(always)]
fn vector_of(a: &[[f64; 4]; 3], l: usize) -> Vector3<f64> {
    Vector3::new(a[0][l], a[1][l], a[2][l])
}

// (the record layout the transposed loads below read: f64 0–2 position, 3–5 velocity, 6–8 spin,
// 9 radius, 10–18 rotation)
const _: () = assert!(
    std::mem::offset_of!(Endpoint, velocity) == 24
        && std::mem::offset_of!(Endpoint, omega) == 48
        && std::mem::offset_of!(Endpoint, radius) == 72
        && std::mem::size_of::<Endpoint>() == 152
);

/// Position, velocity, spin and radius of four particles, transposed from their records
/// (three loads of four values per record: copies, so the same bits as a field-by-field gather).
struct EndpointLanes {
    position: V4,
    velocity: V4,
    omega: V4,
    radius: F4,
}

impl EndpointLanes {
    /// # Safety
    /// Every `p` indexes `endpoints`.
    #[inline(always)]
    unsafe fn of(endpoints: &[Endpoint], p: &[usize; 4]) -> EndpointLanes {
        // SAFETY (every closure): values 0..12 of a record are in it (152 bytes)
        let base = p.map(|p| unsafe { endpoints.as_ptr().add(p) } as *const f64);
        let a = transpose(base.map(|b| unsafe { F4::load_ptr(b) }));
        let b = transpose(base.map(|b| unsafe { F4::load_ptr(b.add(4)) }));
        let c = transpose(base.map(|b| unsafe { F4::load_ptr(b.add(8)) }));
        EndpointLanes {
            position: V4 {
                x: a[0],
                y: a[1],
                z: a[2],
            },
            velocity: V4 {
                x: a[3],
                y: b[0],
                z: b[1],
            },
            omega: V4 {
                x: b[2],
                y: b[3],
                z: c[0],
            },
            radius: c[1],
        }
    }
}

/// The body → world rotation matrices of four particles (entry (r, c) at `[3c + r]`, nalgebra's
/// column-major order), transposed from their records (f64 10–18) with the fields of
/// [`EndpointLanes`].
struct RotationLanes([F4; 9]);

impl RotationLanes {
    /// # Safety
    /// Every `p` indexes `endpoints`.
    #[inline(always)]
    unsafe fn of(endpoints: &[Endpoint], p: &[usize; 4]) -> (EndpointLanes, RotationLanes) {
        let e = EndpointLanes::of(endpoints, p);
        // SAFETY (every closure): values 8..19 of a record are in it (152 bytes = 19 f64)
        let base = p.map(|p| unsafe { endpoints.as_ptr().add(p) } as *const f64);
        let c = transpose(base.map(|b| unsafe { F4::load_ptr(b.add(8)) })); // ωz r R00 R10
        let d = transpose(base.map(|b| unsafe { F4::load_ptr(b.add(12)) })); // R20 R01 R11 R21
        let f = transpose(base.map(|b| unsafe { F4::load_ptr(b.add(15)) })); // R21 R02 R12 R22
        (
            e,
            RotationLanes([c[2], c[3], d[0], d[1], d[2], d[3], f[1], f[2], f[3]]),
        )
    }

    /// `R p` in nalgebra's order for a matrix–vector product (column 0 times p.x, then each
    /// further column times its component added): `(R_r0 p_x + R_r1 p_y) + R_r2 p_z` per row.
    #[inline(always)]
    fn times(&self, p: V4) -> V4 {
        let m = &self.0;
        let row = |r: usize| m[r] * p.x + m[3 + r] * p.y + m[6 + r] * p.z;
        V4 {
            x: row(0),
            y: row(1),
            z: row(2),
        }
    }
}

/// Four consecutive 3-vectors (a per-pair history of pairs k..k + 4) in lanes.
///
/// # Safety
/// `p..p + 4` is readable.
#[inline(always)]
unsafe fn vectors_at(p: *const Vector3<f64>) -> V4 {
    V4::load_aos(p as *const f64)
}

/// The force and torques of a block and the spring energies stored in its contacts: what every
/// family commits after its own state.
struct PairOut {
    force: [[f64; 4]; 3],
    torque_i: [[f64; 4]; 3],
    torque_j: [[f64; 4]; 3],
    spring: [f64; 4],
}

impl PairOut {
    #[inline(always)]
    fn of(force: V4, torque_i: V4, torque_j: V4, spring: F4) -> PairOut {
        PairOut {
            force: force.to_arrays(),
            torque_i: torque_i.to_arrays(),
            torque_j: torque_j.to_arrays(),
            spring: spring.to_array(),
        }
    }

    /// Commit lane `l` (pair `k` of particles i, j): the spring energy (booked kernels), its
    /// sum (when stored), then the force and torques to the sink, as the scalar `pair`.
    ///
    /// # Safety
    /// As [`super::pair`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    unsafe fn commit<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential, S: Sink>(
        &self,
        v: &Views<'_, N, D, Tw>,
        k: usize,
        i: usize,
        j: usize,
        l: usize,
        tot: &mut StepTotals,
        sink: &mut S,
    ) {
        if T::BOOK {
            *v.spring.at(k) = self.spring[l];
            if T::STORE {
                tot.stored_springs += self.spring[l];
            }
        }
        sink.emit(
            k,
            i,
            j,
            vector_of(&self.force, l),
            vector_of(&self.torque_i, l),
            vector_of(&self.torque_j, l),
        );
    }
}

// ---- the block loop, shared by the families ----

/// A family of contact models with a lane form.
trait Family {
    /// The constants of one pair type.
    type Scalars: Copy;
    /// [`Family::Scalars`] in lanes.
    type Consts;
    /// The results of a block.
    type Outputs;
    /// Cache lines of an endpoint record ([`super::Endpoint`]) that a pair reads.
    const RECORD_LINES: usize;

    fn scalars<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        pt: usize,
    ) -> Self::Scalars;

    fn consts(s: [&Self::Scalars; 4]) -> Self::Consts;

    /// Gather pairs `k..k + 4` (particles `i`, `j`) and evaluate them as quiet live contacts.
    ///
    /// # Safety
    /// As [`super::pair`]; the family's history and solver arrays are full.
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        i: &[usize; 4],
        j: &[usize; 4],
        c: &Self::Consts,
    ) -> Self::Outputs;

    /// Bit l: lane l is quiet (its results stand for the scalar code's).
    fn quiet(o: &Self::Outputs) -> u32;

    /// Lane `l` of a block is quiet: write what the scalar code would for its pair `k` (i, j).
    ///
    /// # Safety
    /// As [`super::pair`].
    #[allow(clippy::too_many_arguments)]
    unsafe fn commit<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential, S: Sink>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        i: usize,
        j: usize,
        l: usize,
        o: &Self::Outputs,
        tot: &mut StepTotals,
        sink: &mut S,
    );
}

/// Pairs ahead of the current block whose far endpoints are prefetched.
const PREFETCH_AHEAD: usize = 16;

/// Ask for the first `lines` cache lines of the j endpoints of pairs `k..k + 4`: the i
/// endpoints advance slowly (pairs are sorted by i) and the hardware prefetcher follows them;
/// the j endpoints are scattered over a few lattice layers.
///
/// # Safety
/// Pairs `k..k + 4` exist.
#[inline(always)]
unsafe fn prefetch<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
    v: &Views<'_, N, D, Tw>,
    k: usize,
    lines: usize,
) {
    use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
    for l in 0..4 {
        let j = get(v.j, k + l) as usize;
        let p = v.endpoints.as_ptr().wrapping_add(j) as *const i8;
        for line in 0..lines {
            _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(64 * line));
        }
    }
}

/// Pairs `start..end` of kernel `T` of family `F`, 4 at a time, in pair order.
///
/// # Safety
/// As [`super::pair`] for every pair of the range; [`available`] and [`supported`] are true.
#[inline(always)]
unsafe fn run_blocks<
    F: Family,
    N: NormalModel,
    D: DampingModel,
    Tw: TwistingModel,
    T: Tangential,
    S: Sink,
>(
    v: &Views<'_, N, D, Tw>,
    start: usize,
    end: usize,
    tot: &mut StepTotals,
    sink: &mut S,
) {
    let one_type = v.n_types == 1;
    let shared = F::scalars(v, 0);
    let shared_lanes = F::consts([&shared; 4]);
    let mut k = start;
    while k + 4 <= end {
        if k + PREFETCH_AHEAD + 4 <= end {
            prefetch(v, k + PREFETCH_AHEAD, F::RECORD_LINES);
        }
        // SAFETY (every closure): as the caller's
        let i = [0, 1, 2, 3].map(|l| unsafe { get(v.i, k + l) } as usize);
        let j = [0, 1, 2, 3].map(|l| unsafe { get(v.j, k + l) } as usize);
        let mut active = 0;
        for l in 0..4 {
            active |= (*v.active.at(k + l) as u32) << l;
        }
        let o = if active == 0 {
            None
        } else {
            let per_type;
            let c = if one_type {
                &shared_lanes
            } else {
                let s = [0, 1, 2, 3].map(|l| F::scalars(v, v.pair_type(i[l], j[l])));
                per_type = F::consts([&s[0], &s[1], &s[2], &s[3]]);
                &per_type
            };
            Some(F::evaluate::<N, D, Tw, T>(v, k, &i, &j, c))
        };
        let quiet = o.as_ref().map_or(0, |o| F::quiet(o) & active);
        for l in 0..4 {
            let kl = k + l;
            match &o {
                Some(o) if quiet >> l & 1 == 1 => {
                    F::commit::<N, D, Tw, T, S>(v, kl, i[l], j[l], l, o, tot, sink)
                }
                _ => pair::<N, D, Tw, T, S>(v, kl, tot, sink),
            }
        }
        k += 4;
    }
    for kl in k..end {
        pair::<N, D, Tw, T, S>(v, kl, tot, sink);
    }
}

/// Pairs `start..end` of kernel `T` (a full slot set of a family with a lane form,
/// [`Tangential::LANES`]), 4 at a time, in pair order.
///
/// # Safety
/// As [`super::pair`] for every pair of the range; [`available`] and [`supported`] are true.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn run_pairs<
    N: NormalModel,
    D: DampingModel,
    Tw: TwistingModel,
    T: Tangential,
    S: Sink,
>(
    v: &Views<'_, N, D, Tw>,
    start: usize,
    end: usize,
    tot: &mut StepTotals,
    sink: &mut S,
) {
    match T::LANES {
        LaneKind::Wada => run_blocks::<WadaLanes, N, D, Tw, T, S>(v, start, end, tot, sink),
        // (the LAMMPS springs have no lane form for the set-up call, dt = 0)
        LaneKind::Lammps if v.book_events => {
            run_blocks::<lammps::LammpsLanes, N, D, Tw, T, S>(v, start, end, tot, sink)
        }
        _ => {
            for k in start..end {
                pair::<N, D, Tw, T, S>(v, k, tot, sink);
            }
        }
    }
}

// ---- the Wada family ----

/// The full Wada model in lanes.
struct WadaLanes;

/// The Wada constants of one pair type.
#[derive(Clone, Copy)]
struct WadaScalars {
    normal: NormalScalars,
    reduced_radius: f64,
    rolling_stiffness: f64,
    sliding_stiffness: f64,
    twisting_stiffness: f64,
    rolling_critical2: f64,
    sliding_critical2: f64,
    twisting_critical: f64,
    /// −k_r R R (the rolling torque factor).
    rolling_torque: f64,
}

/// [`WadaScalars`] in lanes.
struct WadaConsts {
    normal: NormalConsts,
    reduced_radius: F4,
    rolling_stiffness: F4,
    sliding_stiffness: F4,
    twisting_stiffness: F4,
    rolling_critical2: F4,
    sliding_critical2: F4,
    twisting_critical: F4,
    rolling_torque: F4,
}

/// The gathered inputs of a Wada block (lane l: pair l of the block).
struct WadaInputs {
    dvec: V4,
    rel_velocity: V4,
    rel_omega: V4,
    n_i: V4,
    n_j: V4,
    radius_i: F4,
    radius_j: F4,
    u_prev: F4,
    u_prev2: F4,
    twist: F4,
}

/// The results of a Wada block.
struct WadaOutputs {
    normal: NormalOut,
    pair: PairOut,
    twist: [f64; 4],
    quiet: u32,
}

impl WadaLanes {
    /// Gather pairs `k..k + 4` (built field by field in registers).
    ///
    /// # Safety
    /// As [`Family::evaluate`].
    #[inline(always)]
    unsafe fn gather<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        i: &[usize; 4],
        j: &[usize; 4],
    ) -> WadaInputs {
        // SAFETY (every closure): as the caller's
        let solver = [0, 1, 2, 3].map(|l| unsafe { *v.solver.at(k + l) });
        let (li, ri) = RotationLanes::of(v.endpoints, i);
        let (lj, rj) = RotationLanes::of(v.endpoints, j);
        WadaInputs {
            dvec: li.position.sub(lj.position),
            rel_velocity: li.velocity.sub(lj.velocity),
            rel_omega: li.omega.sub(lj.omega),
            n_i: ri.times(vectors_at(v.pointer_i.at(k))),
            n_j: rj.times(vectors_at(v.pointer_j.at(k))),
            radius_i: li.radius,
            radius_j: lj.radius,
            u_prev: F4::gather(|l| solver[l][0]),
            u_prev2: F4::gather(|l| solver[l][1]),
            twist: F4::gather(|l| unsafe { *v.twist.at(k + l) }),
        }
    }
}

impl Family for WadaLanes {
    type Scalars = WadaScalars;
    type Consts = WadaConsts;
    type Outputs = WadaOutputs;
    // (a record is 152 bytes: its first, second and third cache lines)
    const RECORD_LINES: usize = 3;

    #[inline(always)]
    fn scalars<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        pt: usize,
    ) -> WadaScalars {
        let p = &v.params[pt];
        let w = &p.wada;
        let rr = p.props.reduced_radius;
        WadaScalars {
            normal: NormalScalars::of(v, pt),
            reduced_radius: rr,
            rolling_stiffness: w.rolling_stiffness,
            sliding_stiffness: w.sliding_stiffness,
            twisting_stiffness: w.twisting_stiffness,
            rolling_critical2: w.rolling_critical * w.rolling_critical,
            sliding_critical2: w.sliding_critical * w.sliding_critical,
            twisting_critical: w.twisting_critical,
            rolling_torque: -w.rolling_stiffness * rr * rr,
        }
    }

    #[inline(always)]
    fn consts(s: [&WadaScalars; 4]) -> WadaConsts {
        WadaConsts {
            normal: NormalConsts::lanes(s.map(|s| &s.normal)),
            reduced_radius: lane!(s.reduced_radius),
            rolling_stiffness: lane!(s.rolling_stiffness),
            sliding_stiffness: lane!(s.sliding_stiffness),
            twisting_stiffness: lane!(s.twisting_stiffness),
            rolling_critical2: lane!(s.rolling_critical2),
            sliding_critical2: lane!(s.sliding_critical2),
            twisting_critical: lane!(s.twisting_critical),
            rolling_torque: lane!(s.rolling_torque),
        }
    }

    #[inline(always)]
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        i: &[usize; 4],
        j: &[usize; 4],
        c: &WadaConsts,
    ) -> WadaOutputs {
        let x = Self::gather(v, k, i, j);
        let (book, store) = (T::BOOK, T::STORE);
        let twist_dt = if v.book_events { v.dt } else { 0.0 };
        let s = F4::splat;
        let zero = s(0.0);
        let (r_i, r_j) = (x.radius_i, x.radius_j);
        let nl = normal_block(
            D::ACTIVE,
            book,
            store,
            x.dvec,
            (r_i, r_j),
            (x.u_prev, x.u_prev2),
            x.rel_velocity,
            &c.normal,
            v.dt,
        );
        let (n, d) = (nl.n, nl.d);
        let mut force = n.scale(nl.normal_total);

        // Wada springs at the stored pointers (no readjustment in a quiet lane)
        let (n_i, n_j) = (x.n_i, x.n_j);
        let xi = n_i.add(n_j).scale(c.reduced_radius);
        let raw = n_i.scale(r_i).sub(n_j.scale(r_j));
        let zeta_raw_normal = raw.dot(n);
        let zeta = raw.sub(n.scale(zeta_raw_normal));
        let xi2 = xi.norm_squared();
        let zeta2 = zeta.norm_squared();
        let readjusts = xi2.gt(c.rolling_critical2) | zeta2.gt(c.sliding_critical2);

        let m_roll = n_i.cross(n_j).scale(c.rolling_torque);
        let mut torque_i = V4::splat(0.0).add(m_roll);
        let mut torque_j = V4::splat(0.0).sub(m_roll);
        let ks = c.sliding_stiffness;
        force = force.add(zeta.scale(ks * zeta_raw_normal / d));
        torque_i = torque_i.sub(n_i.cross(zeta).scale(ks * r_i));
        torque_j = torque_j.add(n_j.cross(zeta).scale(ks * r_j));

        // Wada twisting
        let phi = x.twist + x.rel_omega.dot(n) * s(twist_dt);
        let caps = phi.abs().gt(c.twisting_critical);
        let kt = c.twisting_stiffness;
        let m_twist = n.scale(-kt * phi);
        torque_i = torque_i.add(m_twist);
        torque_j = torque_j.sub(m_twist);
        let spring = if book {
            s(0.5) * (c.rolling_stiffness * xi2 + ks * zeta2) + s(0.5) * kt * phi * phi
        } else {
            zero
        };

        let quiet = (nl
            .solved
            .and_not(nl.breaks)
            .and_not(readjusts)
            .and_not(caps))
        .bits();
        WadaOutputs {
            normal: NormalOut::of(&nl),
            pair: PairOut::of(force, torque_i, torque_j, spring),
            twist: phi.to_array(),
            quiet,
        }
    }

    #[inline(always)]
    fn quiet(o: &WadaOutputs) -> u32 {
        o.quiet
    }

    #[inline(always)]
    unsafe fn commit<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential, S: Sink>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        i: usize,
        j: usize,
        l: usize,
        o: &WadaOutputs,
        tot: &mut StepTotals,
        sink: &mut S,
    ) {
        o.normal.commit::<N, D, Tw, T>(v, k, l, tot);
        *v.twist.at(k) = o.twist[l];
        o.pair.commit::<N, D, Tw, T, S>(v, k, i, j, l, tot, sink);
    }
}
