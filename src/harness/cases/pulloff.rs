//! `kind = "pulloff"`: quasi-static pull-off of two monomers under prescribed motion (both
//! bodies `motion = {...}`, LAMMPS `fix move linear`), starting in contact; the largest tension
//! is the pull-off force, compared engine against LAMMPS and both against F_c = 3πγR
//! (physics.md §2).
//!
//! ```toml
//! [pulloff]
//! scene = "scene.toml"   # two prescribed monomers in contact, pulled apart
//! print_every = 500      # output row interval (steps)
//! ```
//! Tolerances: `max_tension` (engine vs code), `closed_form` (engine and code vs 3πγR),
//! `reproduce` (live code vs recording).

use super::{pair_state, Case, Ctx, PairState, Run};
use crate::harness::compare::Check;
use crate::harness::error::Result;
use crate::harness::parse::DeckOutput;
use serde::Deserialize;
use std::f64::consts::PI;

/// The `[pulloff]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PulloffSpec {
    pub scene: String,
    pub print_every: u64,
}

/// Quantities with a tolerance.
pub const TOLERANCES: &[&str] = &["max_tension", "closed_form", "reproduce"];

fn spec(case: &Case) -> &PulloffSpec {
    case.spec.pulloff.as_ref().expect("validated")
}

pub(super) fn validate(case: &Case) -> Result<()> {
    let s = spec(case);
    if s.print_every == 0 {
        return Err(case.err("pulloff.print_every", "0", "an interval >= 1 step"));
    }
    let sc = case.scene(&s.scene)?;
    if sc.bodies.len() != 2
        || sc
            .bodies
            .iter()
            .any(|b| b.monomers.len() != 1 || !b.prescribed)
    {
        return Err(case.err(
            "pulloff.scene",
            format!("{}: not two prescribed single-monomer bodies", s.scene),
            "two bodies of one monomer each, both with motion = { velocity = [...] }",
        ));
    }
    Ok(())
}

pub(super) fn runs(case: &Case) -> Result<Vec<Run>> {
    let s = spec(case);
    Ok(vec![Run {
        name: "pulloff".into(),
        scene: case.scene(&s.scene)?,
        code: case.code(),
        print_every: s.print_every,
        torques: false,
        final_dump: false,
    }])
}

pub(super) fn engine_checks(ctx: &Ctx) -> Result<Vec<Check>> {
    let case = ctx.case;
    let run = &runs(case)?[0];
    let eng_out = ctx.engine(run)?.out;
    let rec_out = case.recorded(run)?.out;
    let (eng, rec) = (eng_out.observables()?, rec_out.observables()?);
    let label = ctx.recorded_label();
    let m = run.scene.material;
    let r = run.scene.bodies[0].radius * run.scene.bodies[1].radius
        / (run.scene.bodies[0].radius + run.scene.bodies[1].radius);
    let fc = 3.0 * PI * m.surface_energy * r;
    let (e, l) = (
        eng.max_tensile_force.unwrap_or(f64::NAN),
        rec.max_tensile_force.unwrap_or(f64::NAN),
    );
    let name = &case.name;
    let code = case.code().name();
    let brk = run.scene.resolve_model().max_break_distance();
    let state = |o: &DeckOutput| -> Result<&'static str> {
        Ok(match pair_state(o, brk)? {
            PairState::InContact => "in contact",
            PairState::Apart => "separated",
            PairState::NeverTouched => "never touched",
        })
    };
    Ok(vec![
        Check::text(
            name,
            "final state",
            state(&eng_out)?,
            state(&rec_out)?,
            &label,
        ),
        Check::number(
            name,
            "max tension (pull-off force) [N]",
            e,
            l,
            &label,
            case.tol("max_tension")?,
        ),
        Check::number(
            name,
            "max tension (pull-off force) [N]",
            e,
            fc,
            "closed form 3πγR",
            case.tol("closed_form")?,
        ),
        Check::number(
            name,
            format!("{code} max tension (pull-off force) [N]"),
            l,
            fc,
            "closed form 3πγR",
            case.tol("closed_form")?,
        ),
    ])
}
