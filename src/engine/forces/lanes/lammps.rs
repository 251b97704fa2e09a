//! The LAMMPS-family model in lanes: JKR normal law and damping ([`super::normal_block`]),
//! `tangential mindlin`, `rolling sds` and `twisting marshall` of `pair_style granular`
//! (`contact::lammps_tangential`, `contact::sliding::mindlin`, `contact::rolling::sds`,
//! `contact::twisting::marshall`: the scalar reference, whose operations each lane repeats in
//! order). SI units.
//!
//! A lane is quiet when, besides the normal conditions of the module above, the previous
//! contact radius is the solver's (u_prev > 0) and the springs meet none of the scalar code's
//! degenerate cases (a projected history lying along n, which the source zeroes; a zero
//! history at the cap, whose force the source zeroes). The frame update (projection and
//! rescaling of the stored displacement) and the caps with their resets are evaluated in every
//! lane and selected where the scalar code takes them: a sliding contact is at its cap step
//! after step (with μ_s F_n,crit of a few 1e-7 N and k_t a of 1e3–1e4 N/m the spring holds
//! ~1e-11 m), so the caps are not rare for this model. The set-up call (dt = 0) runs on the
//! scalar kernel.

use super::super::{Sink, StepTotals, Tangential, Views};
use super::{
    normal_block, vector_of, vectors_at, EndpointLanes, Family, NormalConsts, NormalOut,
    NormalScalars, PairOut,
};
use crate::channel::Channel;
use crate::contact::damping::DampingModel;
use crate::contact::normal::NormalModel;
use crate::contact::twisting::TwistingModel;
use crate::contact::{Rolling, Sliding};
use crate::engine::f64x4::{F4, V4};

/// `EPSILON` of pair_granular.cpp (as `lammps_tangential`): the projection threshold.
const FRAME_EPSILON: f64 = 1e-10;

/// The model of `v` is the LAMMPS trio with lane forms: `mindlin` sliding, `sds` rolling, the
/// `marshall` twisting law, and an adhesive normal law in every pair type (F_n,crit =
/// |F_ne + 2F_c|).
pub(in crate::engine::forces) fn supported<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
    v: &Views<'_, N, D, Tw>,
) -> bool {
    Tw::LANE_MARSHALL
        && matches!(v.plan.lammps.sliding, Some(Sliding::Mindlin(_)))
        && matches!(v.plan.lammps.rolling, Some(Rolling::Sds(_)))
        && v.laws
            .normal_pairs
            .iter()
            .all(|np| v.laws.law.pull_off_force(np) > 0.0)
}

/// The LAMMPS trio in lanes.
pub(in crate::engine::forces) struct LammpsLanes;

/// The constants of one pair type.
#[derive(Clone, Copy)]
pub(in crate::engine::forces) struct LammpsScalars {
    normal: NormalScalars,
    /// 2F_c (N).
    two_pull_off: f64,
    /// Mindlin k_t (Pa), γ_t / c_n, μ_s.
    sliding_stiffness: f64,
    sliding_damping_ratio: f64,
    sliding_friction: f64,
    /// sds k_roll (N/m), γ_roll (N s/m), μ_roll.
    rolling_stiffness: f64,
    rolling_damping: f64,
    rolling_friction: f64,
    /// R (m).
    reduced_radius: f64,
}

/// [`LammpsScalars`] in lanes.
pub(in crate::engine::forces) struct LammpsConsts {
    normal: NormalConsts,
    two_pull_off: F4,
    sliding_stiffness: F4,
    sliding_damping_ratio: F4,
    sliding_friction: F4,
    rolling_stiffness: F4,
    rolling_damping: F4,
    rolling_friction: F4,
    reduced_radius: F4,
}

/// The gathered inputs of a block (lane l: pair l of the block).
struct Inputs {
    dvec: V4,
    rel_velocity: V4,
    omega_i: V4,
    omega_j: V4,
    radius_i: F4,
    radius_j: F4,
    u_prev: F4,
    u_prev2: F4,
    sliding: V4,
    rolling: V4,
    twist: F4,
}

/// The results of a block.
pub(in crate::engine::forces) struct LammpsOutputs {
    normal: NormalOut,
    pair: PairOut,
    sliding: [[f64; 4]; 3],
    rolling: [[f64; 4]; 3],
    twist: [f64; 4],
    sliding_loss: [f64; 4],
    rolling_loss: [f64; 4],
    twisting_loss: [f64; 4],
    stiffness_change: [f64; 4],
    quiet: u32,
}

/// One step of `lammps_tangential::vector_spring` in every lane.
struct SpringLanes {
    force: V4,
    /// The history after the step.
    xi: V4,
    loss: F4,
    stiffness_loss: F4,
    stored: F4,
    damper: V4,
    /// Mask: the step is not one of the scalar code's degenerate cases.
    regular: F4,
}

/// `vector_spring(ξ0, n, v, dt, k, k_prev, γ, f_crit)` with dt ≠ 0, as the scalar code computes
/// it, the cap and its reset included; `regular` is false where the scalar code meets a
/// degenerate case (a projected history along n, or a zero history at the cap).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn spring(xi0: V4, n: V4, v: V4, dt: F4, k: F4, k_prev: F4, gamma: F4, f_crit: F4) -> SpringLanes {
    let s = F4::splat;
    let zero = s(0.0);
    // frame update: project onto the tangent plane, rescale to the old length
    let xi0_sq = xi0.norm_squared();
    let along = xi0.dot(n);
    let project = (along.abs() * k).gt(s(FRAME_EPSILON) * f_crit);
    let p = xi0.sub(n.scale(along));
    let prj = p.norm_squared().sqrt();
    let p = p.scale(xi0_sq.sqrt() / prj);
    let proj_loss = project.select(s(0.5) * k * (xi0_sq - p.norm_squared()), zero);
    let xi_p = V4::select(project, p, xi0);
    let xi1 = xi_p.add(v.scale(dt));
    // trial force, and the cap: reset the history to −(F_crit f̂ + γv)/k
    let trial = xi1.scale(-k).sub(v.scale(gamma));
    let mag = trial.norm_squared().sqrt();
    let capped = mag.gt(f_crit);
    // (the divisions of the reset only where some lane is at its cap)
    let (force, xin) = if capped.bits() == 0 {
        (trial, xi1)
    } else {
        let dir = trial.div(mag);
        let reset = dir.scale(f_crit).add(v.scale(gamma)).neg().div(k);
        (
            V4::select(capped, trial.scale(f_crit / mag), trial),
            V4::select(capped, reset, xi1),
        )
    };
    let cap_loss = s(0.5) * k * xi1.sub(xin).dot(xi_p.add(xin));
    let damper = force.add(xin.scale(k));
    let damp_loss = -damper.dot(v) * dt;
    let degenerate = project.and_not(prj.gt(zero)) | (capped & xi1.norm_squared().ne(zero).not());
    SpringLanes {
        force,
        xi: xin,
        loss: proj_loss + cap_loss + damp_loss,
        stiffness_loss: s(0.5) * (k_prev - k) * xi_p.dot(xi1),
        stored: s(0.5) * k * xin.norm_squared(),
        damper,
        regular: degenerate.not(),
    }
}

impl LammpsLanes {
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
    ) -> Inputs {
        // SAFETY (every closure): as the caller's
        let solver = [0, 1, 2, 3].map(|l| unsafe { *v.solver.at(k + l) });
        let (ei, ej) = (
            EndpointLanes::of(v.endpoints, i),
            EndpointLanes::of(v.endpoints, j),
        );
        Inputs {
            dvec: ei.position.sub(ej.position),
            rel_velocity: ei.velocity.sub(ej.velocity),
            omega_i: ei.omega,
            omega_j: ej.omega,
            radius_i: ei.radius,
            radius_j: ej.radius,
            u_prev: F4::gather(|l| solver[l][0]),
            u_prev2: F4::gather(|l| solver[l][1]),
            sliding: vectors_at(v.sliding.at(k)),
            rolling: vectors_at(v.rolling.at(k)),
            twist: F4::load_ptr(v.twist.at(k)),
        }
    }
}

impl Family for LammpsLanes {
    type Scalars = LammpsScalars;
    type Consts = LammpsConsts;
    type Outputs = LammpsOutputs;
    // (position, velocity, spin and radius: the first 80 bytes of a record, two or three lines)
    const RECORD_LINES: usize = 2;

    #[inline(always)]
    fn scalars<N: NormalModel, D: DampingModel, Tw: TwistingModel>(
        v: &Views<'_, N, D, Tw>,
        pt: usize,
    ) -> LammpsScalars {
        let p = &v.params[pt];
        let (Some(Sliding::Mindlin(m)), Some(Rolling::Sds(r))) =
            (v.plan.lammps.sliding, v.plan.lammps.rolling)
        else {
            unreachable!("lane kernel: checked by `supported`")
        };
        // SAFETY (indexing): pt is a pair type of the model
        let pull_off = v.laws.law.pull_off_force(&v.laws.normal_pairs[pt]);
        LammpsScalars {
            normal: NormalScalars::of(v, pt),
            two_pull_off: 2.0 * pull_off,
            sliding_stiffness: m.stiffness.unwrap_or(8.0 * p.props.effective_shear_modulus),
            sliding_damping_ratio: m.damping_ratio,
            sliding_friction: m.friction,
            rolling_stiffness: r.stiffness,
            rolling_damping: r.damping,
            rolling_friction: r.friction,
            reduced_radius: p.props.reduced_radius,
        }
    }

    #[inline(always)]
    fn consts(s: [&LammpsScalars; 4]) -> LammpsConsts {
        use super::lane;
        LammpsConsts {
            normal: NormalConsts::lanes(s.map(|s| &s.normal)),
            two_pull_off: lane!(s.two_pull_off),
            sliding_stiffness: lane!(s.sliding_stiffness),
            sliding_damping_ratio: lane!(s.sliding_damping_ratio),
            sliding_friction: lane!(s.sliding_friction),
            rolling_stiffness: lane!(s.rolling_stiffness),
            rolling_damping: lane!(s.rolling_damping),
            rolling_friction: lane!(s.rolling_friction),
            reduced_radius: lane!(s.reduced_radius),
        }
    }

    #[inline(always)]
    unsafe fn evaluate<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        i: &[usize; 4],
        j: &[usize; 4],
        c: &LammpsConsts,
    ) -> LammpsOutputs {
        let x = Self::gather(v, k, i, j);
        let book = T::BOOK;
        let s = F4::splat;
        let zero = s(0.0);
        let dt = s(v.dt);
        let (r_i, r_j) = (x.radius_i, x.radius_j);
        let nl = normal_block(
            D::ACTIVE,
            book,
            T::STORE,
            x.dvec,
            (r_i, r_j),
            (x.u_prev, x.u_prev2),
            x.rel_velocity,
            &c.normal,
            v.dt,
        );
        let (n, a, overlap) = (nl.n, nl.contact_radius, nl.overlap);
        let (omega_i, omega_j) = (x.omega_i, x.omega_j);
        let v_rel = x.rel_velocity;

        // critical normal force (adhesive branch) and the previous contact radius (the
        // solver's; only where a radius-dependent spring has a non-zero history)
        let f_ncrit = (nl.elastic + c.two_pull_off).abs();
        let eta_t = c.sliding_damping_ratio * nl.damping_coefficient;
        let need_prev = x.sliding.norm_squared().ne(zero) | x.twist.ne(zero);
        let a_prev = need_prev.select(c.normal.equilibrium_radius * (x.u_prev * x.u_prev), a);

        // mindlin sliding: v_t,rel with the full radii, torques with the arms r − δ/2
        let v_n = v_rel.dot(n);
        let w = omega_i.scale(r_i).add(omega_j.scale(r_j));
        let v_t = v_rel.sub(n.scale(v_n));
        let v_tr = v_t.sub(w.cross(n));
        let k_t = c.sliding_stiffness;
        let k = k_t * a;
        let k_prev = k_t * a_prev;
        let sliding = spring(
            x.sliding,
            n,
            v_tr,
            dt,
            k,
            k_prev,
            eta_t,
            c.sliding_friction * f_ncrit,
        );
        let f = sliding.force;
        let force = n.scale(nl.normal_total).add(f);
        let nxf = n.cross(f);
        let arm_i = r_i - s(0.5) * overlap;
        let arm_j = r_j - s(0.5) * overlap;
        let mut torque_i = V4::splat(0.0).sub(nxf.scale(arm_i));
        let mut torque_j = V4::splat(0.0).sub(nxf.scale(arm_j));
        let sliding_loss = if book {
            let w_arm = omega_i.scale(arm_i).add(omega_j.scale(arm_j));
            let v_applied = v_rel.sub(w_arm.cross(n));
            let f_prev = x.sliding.scale(-k_prev).add(sliding.damper);
            let lever = s(-0.5) * f.add(f_prev).dot(v_applied.sub(v_tr)) * dt;
            zero + (sliding.loss + lever)
        } else {
            zero
        };

        // sds rolling
        let omega_rel = omega_i.sub(omega_j);
        let r = c.reduced_radius;
        let v_roll = omega_rel.cross(n).scale(r);
        let k_roll = c.rolling_stiffness;
        let rolling = spring(
            x.rolling,
            n,
            v_roll,
            dt,
            k_roll,
            k_roll,
            c.rolling_damping,
            c.rolling_friction * f_ncrit,
        );
        let m_roll = n.cross(rolling.force).scale(r);
        torque_i = torque_i.add(m_roll);
        torque_j = torque_j.sub(m_roll);

        // marshall twisting: k = ½(k_t a)a², γ = ½γ_t a², μ = (2/3) a μ_s
        let kt = s(0.5) * k * a * a;
        let kt_prev = s(0.5) * k_prev * a_prev * a_prev;
        let gamma_t = s(0.5) * eta_t * a * a;
        let mu_t = s(2.0 / 3.0) * a * c.sliding_friction;
        let rate = omega_rel.dot(n);
        let phi0 = x.twist;
        let phi1 = phi0 + rate * dt;
        let trial = -kt * phi1 - gamma_t * rate;
        let m_crit = mu_t * f_ncrit;
        // the cap: the sign of the twist rate (zero rate: zero torque and twist)
        let twist_capped = trial.abs().gt(m_crit);
        let sign = rate
            .gt(zero)
            .select(s(1.0), rate.lt(zero).select(s(-1.0), zero));
        let (torque, phin) = if twist_capped.bits() == 0 {
            (trial, phi1)
        } else {
            (
                twist_capped.select(-m_crit * sign, trial),
                twist_capped.select((m_crit * sign - gamma_t * rate) / kt, phi1),
            )
        };
        let m_twist = n.scale(torque);
        torque_i = torque_i.add(m_twist);
        torque_j = torque_j.sub(m_twist);

        let (rolling_loss, twisting_loss, stiffness_change, stored) = if book {
            let cap_loss = s(0.5) * kt * (phi1 - phin) * (phi0 + phin);
            let damp_loss = -(torque + kt * phin) * rate * dt;
            let twist_stiffness = s(0.5) * (kt_prev - kt) * phi0 * phi1;
            let twist_stored = s(0.5) * kt * phin * phin;
            (
                zero + rolling.loss,
                zero + (cap_loss + damp_loss),
                zero + sliding.stiffness_loss + rolling.stiffness_loss + twist_stiffness,
                zero + sliding.stored + rolling.stored + twist_stored,
            )
        } else {
            (zero, zero, zero, zero)
        };

        let quiet = (nl.solved & x.u_prev.gt(zero) & sliding.regular & rolling.regular)
            .and_not(nl.breaks)
            .bits();
        LammpsOutputs {
            normal: NormalOut::of(&nl),
            pair: PairOut::of(force, torque_i, torque_j, stored),
            sliding: sliding.xi.to_arrays(),
            rolling: rolling.xi.to_arrays(),
            twist: phin.to_array(),
            sliding_loss: sliding_loss.to_array(),
            rolling_loss: rolling_loss.to_array(),
            twisting_loss: twisting_loss.to_array(),
            stiffness_change: stiffness_change.to_array(),
            quiet,
        }
    }

    #[inline(always)]
    fn quiet(o: &LammpsOutputs) -> u32 {
        o.quiet
    }

    #[inline(always)]
    unsafe fn commit<N: NormalModel, D: DampingModel, Tw: TwistingModel, T: Tangential, S: Sink>(
        v: &Views<'_, N, D, Tw>,
        k: usize,
        i: usize,
        j: usize,
        l: usize,
        o: &LammpsOutputs,
        tot: &mut StepTotals,
        sink: &mut S,
    ) {
        o.normal.commit::<N, D, Tw, T>(v, k, l, tot);
        *v.sliding.at(k) = vector_of(&o.sliding, l);
        *v.rolling.at(k) = vector_of(&o.rolling, l);
        *v.twist.at(k) = o.twist[l];
        if T::BOOK {
            let d = &mut tot.dissipated;
            d[Channel::Sliding] += o.sliding_loss[l];
            d[Channel::Rolling] += o.rolling_loss[l];
            d[Channel::Twisting] += o.twisting_loss[l];
            d[Channel::StiffnessChange] += o.stiffness_change[l];
        }
        o.pair.commit::<N, D, Tw, T, S>(v, k, i, j, l, tot, sink);
    }
}
