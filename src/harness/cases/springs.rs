//! `kind = "springs"`: the LAMMPS-family tangential springs (physics.md §5: `mindlin` sliding,
//! `sds` rolling, `marshall` twisting) under prescribed motion, as the reference deck
//! `in.jkr_springs` drives them: two monomers held at the JKR equilibrium overlap, one sliding
//! or both counter-rotating at a constant rate, never integrated. The spring force (torque)
//! grows linearly until it reaches its limit, then stays there. Engine against LAMMPS at every
//! printed row, and against the closed forms of the LAMMPS law:
//!
//! | mode | observable (atom 1) | spring | limit |
//! |---|---|---|---|
//! | `slide` | tangential force F_t = F − (F·n)n: |F_t| with the sign of F_t,y (N) | 8G*a·v_rel·t | μ_s·|F_ne + 2F_c| |
//! | `roll` | torque z (N m) | k_roll·R²·ω_rel·t | R·μ_roll·|F_ne + 2F_c| |
//! | `twist` | torque x (N m) | ½(8G*a)a²·ω_rel·t | (2/3)a·μ_s·|F_ne + 2F_c| |
//!
//! with a and F_ne the JKR contact radius and normal force at the current overlap (fixed for
//! roll and twist; for slide the prescribed sideways motion changes it), t = step·dt.
//!
//! ```toml
//! [[springs.motion]]
//! name = "slide"         # run name
//! mode = "slide"         # slide | roll | twist
//! scene = "slide.toml"   # two prescribed monomers in contact
//! spring_step = 400      # a step in the elastic (linear) regime, a multiple of print_every
//! print_every = 400
//! ```
//! Tolerances: `spring`, `limit` (engine vs code at spring_step and at the last step), `trace`
//! (engine vs code, worst printed row), `closed_form`, `reproduce`.

use super::{Case, Ctx, Run};
use crate::contact::{MarshallTwisting, MindlinSliding, Rolling, SdsRolling, Sliding, Twisting};
use crate::harness::compare::{rel_diff, Check};
use crate::harness::deck;
use crate::harness::error::{HarnessError, Result};
use crate::harness::parse::DeckOutput;
use crate::scene::Scene;
use nalgebra::Vector3;
use serde::Deserialize;

/// The `[springs]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringsSpec {
    pub motion: Vec<Motion>,
}

/// Which spring a motion loads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    Slide,
    Roll,
    Twist,
}

/// One prescribed motion.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    pub name: String,
    pub mode: Mode,
    pub scene: String,
    pub spring_step: u64,
    pub print_every: u64,
}

/// Quantities with a tolerance.
pub const TOLERANCES: &[&str] = &["spring", "limit", "trace", "closed_form", "reproduce"];

fn spec(case: &Case) -> &SpringsSpec {
    case.spec.springs.as_ref().expect("validated")
}

pub(super) fn validate(case: &Case) -> Result<()> {
    for (k, m) in spec(case).motion.iter().enumerate() {
        let f = |x: &str| format!("springs.motion[{k}].{x}");
        let sc = case.scene(&m.scene)?;
        if sc.bodies.len() != 2
            || sc
                .bodies
                .iter()
                .any(|b| b.monomers.len() != 1 || !b.prescribed)
        {
            return Err(case.err(
                &f("scene"),
                format!("{}: not two prescribed single-monomer bodies", m.scene),
                "two bodies of one monomer each, both with motion = {...}",
            ));
        }
        let md = &sc.model;
        let slot_ok = match m.mode {
            Mode::Slide => matches!(md.sliding, Some(Sliding::Mindlin(_))),
            Mode::Roll => matches!(md.rolling, Some(Rolling::Sds(_))),
            Mode::Twist => {
                matches!(md.twisting, Some(Twisting::Marshall(MarshallTwisting)))
                    && matches!(md.sliding, Some(Sliding::Mindlin(_)))
            }
        };
        if !slot_ok {
            return Err(case.err(
                &f("mode"),
                format!("{:?} needs the matching slot in {}", m.mode, m.scene),
                "slide: sliding mindlin; roll: rolling sds; twist: twisting marshall (+ mindlin)",
            ));
        }
        let steps = deck::run_steps(&sc, sc.time_step());
        if m.print_every == 0 || m.spring_step % m.print_every != 0 || m.spring_step >= steps {
            return Err(case.err(
                &f("spring_step"),
                format!(
                    "spring_step {} with print_every {} and {steps} steps",
                    m.spring_step, m.print_every
                ),
                "print_every >= 1, spring_step a multiple of it and below the run length",
            ));
        }
    }
    Ok(())
}

pub(super) fn runs(case: &Case) -> Result<Vec<Run>> {
    spec(case)
        .motion
        .iter()
        .map(|m| {
            Ok(Run {
                name: m.name.clone(),
                scene: case.scene(&m.scene)?,
                code: case.code(),
                print_every: m.print_every,
                torques: true,
                final_dump: false,
                reverse_at: None,
            })
        })
        .collect()
}

fn col(out: &DeckOutput, name: &str) -> Result<usize> {
    out.index(name).ok_or_else(|| HarnessError::Parse {
        path: out.path.clone(),
        line: 1,
        message: format!("no `{name}` column"),
    })
}

/// The observable of a mode in every row: (step, value).
fn observable(out: &DeckOutput, mode: Mode) -> Result<Vec<(u64, f64)>> {
    let k = |n: &str| col(out, n);
    let (fx, fy, fz) = (k("fx1")?, k("fy1")?, k("fz1")?);
    let (x1, x2) = (k("b1_x")?, k("b2_x")?);
    let (tx, tz) = (k("tx1")?, k("tz1")?);
    Ok(out
        .rows
        .iter()
        .map(|r| {
            let v = match mode {
                Mode::Slide => {
                    let f = Vector3::new(r[fx], r[fy], r[fz]);
                    let d =
                        Vector3::new(r[x1] - r[x2], r[x1 + 1] - r[x2 + 1], r[x1 + 2] - r[x2 + 2]);
                    let n = d / d.norm();
                    // the tangent plane tilts as monomer 2 slides (by 3.3e-3 rad at the end of
                    // the reference run): the magnitude, signed by its y component, not F_t·ŷ
                    let ft = f - n * f.dot(&n);
                    ft.norm().copysign(ft.y)
                }
                Mode::Roll => r[tz],
                Mode::Twist => r[tx],
            };
            (r[0] as u64, v)
        })
        .collect())
}

fn describe_abs(mode: Mode) -> &'static str {
    match mode {
        Mode::Slide => "tangential force |F_t| [N]",
        Mode::Roll => "rolling torque |M_z| [N m]",
        Mode::Twist => "twisting torque |M_x| [N m]",
    }
}

fn describe(mode: Mode) -> &'static str {
    match mode {
        Mode::Slide => "tangential force |F_t| sign(F_t,y) [N]",
        Mode::Roll => "rolling torque M_z [N m]",
        Mode::Twist => "twisting torque M_x [N m]",
    }
}

/// Closed-form (spring, limit) magnitudes of the LAMMPS law at a step.
fn closed_form(scene: &Scene, mode: Mode, step: u64) -> (f64, f64) {
    let model = scene.resolve_model();
    let p = &model.pairs[0];
    let dt = scene.time_step();
    let t = step as f64 * dt;
    let (b1, b2) = (&scene.bodies[0], &scene.bodies[1]);
    let x1 = b1.monomers[0] + b1.velocity * t;
    let x2 = b2.monomers[0] + b2.velocity * t;
    let overlap = b1.radius + b2.radius - (x1 - x2).norm();
    let a = p.jkr.contact_radius(overlap);
    let fc = p.jkr.pull_off_force;
    let f_ne = p.jkr.force(overlap);
    let load = (f_ne + 2.0 * fc).abs();
    let (k_t, mu_s) = match scene.model.sliding {
        Some(Sliding::Mindlin(MindlinSliding {
            stiffness,
            friction,
            ..
        })) => (
            stiffness.unwrap_or(8.0 * p.props.effective_shear_modulus) * a,
            friction,
        ),
        _ => (f64::NAN, f64::NAN),
    };
    let w_rel = (b1.angular_velocity - b2.angular_velocity).norm();
    match mode {
        Mode::Slide => (k_t * (b2.velocity - b1.velocity).norm() * t, mu_s * load),
        Mode::Roll => match scene.model.rolling {
            Some(Rolling::Sds(SdsRolling {
                stiffness,
                friction,
                ..
            })) => {
                let r = p.props.reduced_radius;
                (stiffness * r * r * w_rel * t, r * friction * load)
            }
            _ => (f64::NAN, f64::NAN),
        },
        Mode::Twist => (0.5 * k_t * a * a * w_rel * t, 2.0 / 3.0 * a * mu_s * load),
    }
}

pub(super) fn engine_checks(ctx: &Ctx) -> Result<Vec<Check>> {
    let case = ctx.case;
    let label = ctx.recorded_label();
    let name = &case.name;
    let mut checks = vec![];
    for (m, run) in spec(case).motion.iter().zip(runs(case)?) {
        let eng = observable(&ctx.engine(&run)?.out, m.mode)?;
        let rec = observable(&case.recorded(&run)?.out, m.mode)?;
        if eng.len() != rec.len() || eng.iter().zip(&rec).any(|(a, b)| a.0 != b.0) {
            return Err(HarnessError::Parse {
                path: case.recorded_path(&format!("{}.out", run.name)),
                line: 1,
                message: format!(
                    "recorded rows (steps {:?}..) do not match the run's print interval; re-record",
                    rec.first().map(|r| r.0)
                ),
            });
        }
        let what = describe(m.mode);
        let at = |step: u64| -> Result<(f64, f64)> {
            let k = rec.iter().position(|r| r.0 == step).ok_or_else(|| {
                case.err(
                    "springs.motion.spring_step",
                    format!("no printed row at step {step}"),
                    "a multiple of print_every",
                )
            })?;
            Ok((eng[k].1, rec[k].1))
        };
        let last = rec.last().map(|r| r.0).unwrap_or(0);
        let (es, rs) = at(m.spring_step)?;
        let (el, rl) = at(last)?;
        checks.push(Check::number(
            name,
            format!("{}: {what}, step {} (spring)", m.name, m.spring_step),
            es,
            rs,
            &label,
            case.tol("spring")?,
        ));
        checks.push(Check::number(
            name,
            format!("{}: {what}, step {last} (limit)", m.name),
            el,
            rl,
            &label,
            case.tol("limit")?,
        ));
        let (k, _) = eng
            .iter()
            .zip(&rec)
            .enumerate()
            .map(|(k, (a, b))| (k, rel_diff(a.1, b.1)))
            .fold((0, -1.0), |best, x| if x.1 > best.1 { x } else { best });
        checks.push(Check::number(
            name,
            format!(
                "{}: {what}, worst of {} rows (step {})",
                m.name,
                rec.len(),
                rec[k].0
            ),
            eng[k].1,
            rec[k].1,
            &label,
            case.tol("trace")?,
        ));
        let (spring, _) = closed_form(&run.scene, m.mode, m.spring_step);
        let (spring_last, limit) = closed_form(&run.scene, m.mode, last);
        checks.push(Check::text(
            name,
            format!("{}: limit reached by step {last}", m.name),
            if spring_last > limit { "yes" } else { "no" },
            "yes",
            "closed form (spring > limit)",
        ));
        let tol = case.tol("closed_form")?;
        checks.push(Check::number(
            name,
            format!(
                "{}: {}, step {} (spring)",
                m.name,
                describe_abs(m.mode),
                m.spring_step
            ),
            es.abs(),
            spring,
            "closed form (LAMMPS law, physics.md §5)",
            tol,
        ));
        checks.push(Check::number(
            name,
            format!("{}: {}, step {last} (limit)", m.name, describe_abs(m.mode)),
            el.abs(),
            limit,
            "closed form (LAMMPS law, physics.md §5)",
            tol,
        ));
    }
    Ok(checks)
}
