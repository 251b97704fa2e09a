//! `kind = "tn_headon"`: Thornton–Ning head-on collisions of two monomers (physics.md §6).
//! The `liggghts` variant against LIGGGHTS 3.8 `model thornton_ning` at the same dt (e(v) from
//! the rebound velocity), and the `textbook` variant against its closed form e(v/v_y)
//! (Thornton & Ning 1998) at the engine's default (converged) dt.
//!
//! ```toml
//! [tn_headon]
//! scene = "scene.toml"     # two monomers on the x axis, normal thornton_ning variant liggghts
//! speeds = [1.0, 2.0]      # m/s; velocities ±v/2, run length gap/v + after_contact
//! after_contact = 1.2e-8   # s
//! rows = 20                # output rows per run
//! [tn_headon.textbook]
//! yield_ratio = 0.03                          # a_y = ratio·r
//! speeds_over_yield_velocity = [1.5, 2, 5]    # v/v_y
//! ```
//! Tolerances: `e` (engine vs LIGGGHTS), `e_closed_form` (textbook vs closed form),
//! `reproduce` (live vs recording).

use super::headon::speed_scene;
use super::{positive, speed_name, Case, Ctx, Run};
use crate::contact::thornton_ning::restitution;
use crate::contact::{
    ContactModel, Damping, Normal, ThorntonNing, TnNormal, TnVariant, YieldLimit,
};
use crate::experiment::collide::{collide, MonomerCollision};
use crate::harness::compare::Check;
use crate::harness::deck::{self, num};
use crate::harness::error::Result;
use crate::material::PairProperties;
use serde::Deserialize;

/// The `[tn_headon]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TnSpec {
    pub scene: String,
    /// Impact speeds (m/s) of the LIGGGHTS comparison.
    pub speeds: Vec<f64>,
    /// Simulated time after the touch (s).
    pub after_contact: f64,
    /// Output rows per run.
    pub rows: u64,
    pub textbook: Textbook,
}

/// The textbook closed-form comparison.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Textbook {
    pub yield_ratio: f64,
    pub speeds_over_yield_velocity: Vec<f64>,
}

/// Quantities with a tolerance.
pub const TOLERANCES: &[&str] = &["e", "e_closed_form", "reproduce"];

fn spec(case: &Case) -> &TnSpec {
    case.spec.tn_headon.as_ref().expect("validated")
}

pub(super) fn validate(case: &Case) -> Result<()> {
    let s = spec(case);
    positive(
        case,
        "tn_headon.after_contact",
        s.after_contact,
        "a time > 0 s",
    )?;
    if s.rows == 0 || s.speeds.is_empty() {
        return Err(case.err(
            "tn_headon",
            "rows = 0 or no speeds",
            "rows >= 1, at least one speed",
        ));
    }
    for &v in &s.speeds {
        positive(case, "tn_headon.speeds", v, "speeds > 0 m/s")?;
    }
    if !crate::contact::thornton_ning::yield_ratio_is_valid(s.textbook.yield_ratio) {
        return Err(case.err(
            "tn_headon.textbook.yield_ratio",
            format!("{}", s.textbook.yield_ratio),
            "0 < ratio <= 1",
        ));
    }
    for &q in &s.textbook.speeds_over_yield_velocity {
        positive(
            case,
            "tn_headon.textbook.speeds_over_yield_velocity",
            q,
            "v/v_y > 0",
        )?;
    }
    let sc = case.scene(&s.scene)?;
    let ok = sc.bodies.len() == 2
        && sc
            .bodies
            .iter()
            .all(|b| b.monomers.len() == 1 && !b.prescribed)
        && sc.bodies[0].monomers[0].x < sc.bodies[1].monomers[0].x
        && matches!(
            sc.model.normal,
            Normal::ThorntonNing(TnNormal {
                variant: TnVariant::Liggghts,
                ..
            })
        );
    if !ok {
        return Err(case.err(
            "tn_headon.scene",
            format!("{}: not a two-monomer liggghts Thornton–Ning head-on scene", s.scene),
            "two free single-monomer bodies on the x axis (body 0 at -x), normal thornton_ning variant liggghts",
        ));
    }
    Ok(())
}

pub(super) fn runs(case: &Case) -> Result<Vec<Run>> {
    let s = spec(case);
    let base = case.scene(&s.scene)?;
    Ok(s.speeds
        .iter()
        .map(|&v| {
            let scene = speed_scene(&base, v, s.after_contact);
            let steps = deck::run_steps(&scene, scene.time_step());
            Run {
                name: speed_name(v),
                scene,
                code: case.code(),
                print_every: steps.div_ceil(s.rows).max(1),
                torques: false,
                final_dump: false,
                reverse_at: None,
            }
        })
        .collect())
}

pub(super) fn engine_checks(ctx: &Ctx) -> Result<Vec<Check>> {
    let case = ctx.case;
    let s = spec(case);
    let label = ctx.recorded_label();
    let name = &case.name;
    let mut checks = vec![];
    for (run, &v) in runs(case)?.iter().zip(&s.speeds) {
        let e = ctx.engine(run)?.out.observables()?;
        let r = case.recorded(run)?.out.observables()?;
        let rb = |o: &crate::harness::parse::Observables| o.rebound_velocity.unwrap_or(f64::NAN);
        let outcome = |x: f64| if x > 0.0 { "bounce" } else { "in contact" };
        let at = format!("liggghts variant, v = {} m/s", num(v));
        checks.push(Check::text(
            name,
            format!("outcome, {at}"),
            outcome(rb(&e)),
            outcome(rb(&r)),
            &label,
        ));
        checks.push(Check::number(
            name,
            format!("e = v_out/v, {at}"),
            rb(&e) / v,
            rb(&r) / v,
            &label,
            case.tol("e")?,
        ));
    }
    let base = case.scene(&s.scene)?;
    let props = PairProperties::same(&base.material);
    let limit = YieldLimit::Ratio(s.textbook.yield_ratio);
    let vy =
        ThorntonNing::new(TnVariant::Textbook, limit, &props).yield_velocity(props.reduced_mass);
    let model = ContactModel {
        normal: Normal::ThorntonNing(TnNormal {
            variant: TnVariant::Textbook,
            yield_limit: limit,
        }),
        damping: Damping::None,
        sliding: None,
        rolling: None,
        twisting: None,
    };
    for &q in &s.textbook.speeds_over_yield_velocity {
        let v = q * vy;
        ctx.progress(format!("engine textbook v = {} v_y", num(q)));
        let mut c = MonomerCollision::new(model, v);
        c.material = base.material;
        let res = collide(&c)?;
        checks.push(Check::number(
            name,
            format!(
                "textbook variant e, v = {} v_y (v_y = {:.6} m/s, dt = {:.3e} s)",
                num(q),
                vy,
                res.dt
            ),
            res.e_v,
            restitution(v, vy),
            "closed form (Thornton & Ning 1998)",
            case.tol("e_closed_form")?,
        ));
    }
    Ok(checks)
}
