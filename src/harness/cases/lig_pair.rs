//! `kind = "lig_pair"`: free two-monomer collisions with the LIGGGHTS family (hertz + sjkr,
//! thornton_ning, `tangential history`, `rolling_friction epsd2`; docs/liggghts-family/SPEC.md)
//! against LIGGGHTS 3.8 at the same dt: head-on and oblique impacts with spin, every printed row
//! of the trace (centre-of-mass positions and velocities, the force and torque on atom 1, the
//! overlap and normal force) and the restitution `e = |v_rel,out|/|v_rel,in|` from the last row.
//!
//! ```toml
//! [[lig_pair.run]]
//! name = "oblique"        # run name (decks/<name>/, recorded/<name>.out)
//! scene = "oblique.toml"  # two free single-monomer bodies, LIGGGHTS-family slots
//! rows = 40               # output rows
//! ```
//! Tolerances: `trace` (engine vs code: worst number of the trace, relative to the largest
//! magnitude of its column), `e`, `reproduce` (live vs recording).

use super::{Case, Ctx, Run};
use crate::harness::compare::Check;
use crate::harness::deck;
use crate::harness::error::{HarnessError, Result};
use crate::harness::parse::DeckOutput;
use serde::Deserialize;

/// The `[lig_pair]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LigPairSpec {
    pub run: Vec<PairRun>,
}

/// One free collision.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairRun {
    pub name: String,
    pub scene: String,
    pub rows: u64,
}

/// Quantities with a tolerance.
pub const TOLERANCES: &[&str] = &["trace", "e", "reproduce"];

fn spec(case: &Case) -> &LigPairSpec {
    case.spec.lig_pair.as_ref().expect("validated")
}

pub(super) fn validate(case: &Case) -> Result<()> {
    let s = spec(case);
    if s.run.is_empty() {
        return Err(case.err("lig_pair.run", "no runs", "at least one [[lig_pair.run]]"));
    }
    for (k, r) in s.run.iter().enumerate() {
        let f = |x: &str| format!("lig_pair.run[{k}].{x}");
        if r.rows == 0 {
            return Err(case.err(&f("rows"), "0", ">= 1"));
        }
        deck::check_name(&r.name)?;
        let sc = case.scene(&r.scene)?;
        if sc.bodies.len() != 2
            || sc
                .bodies
                .iter()
                .any(|b| b.monomers.len() != 1 || b.prescribed)
        {
            return Err(case.err(
                &f("scene"),
                format!("{}: not two free single-monomer bodies", r.scene),
                "two bodies of one monomer each, with initial velocities",
            ));
        }
    }
    Ok(())
}

pub(super) fn runs(case: &Case) -> Result<Vec<Run>> {
    spec(case)
        .run
        .iter()
        .map(|r| {
            let scene = case.scene(&r.scene)?;
            let steps = deck::run_steps(&scene, scene.time_step());
            Ok(Run {
                name: r.name.clone(),
                scene,
                code: case.code(),
                print_every: steps.div_ceil(r.rows).max(1),
                torques: true,
                final_dump: false,
                reverse_at: None,
            })
        })
        .collect()
}

/// `|v_1 − v_2|` of the centre-of-mass velocity columns of a row (m/s).
fn relative_speed(out: &DeckOutput, row: &[f64]) -> Result<f64> {
    let mut v = [0.0f64; 3];
    for (c, axis) in ["vx", "vy", "vz"].iter().enumerate() {
        let col = |b: &str| {
            let name = format!("{b}_{axis}");
            out.index(&name).ok_or_else(|| HarnessError::Parse {
                path: out.path.clone(),
                line: 1,
                message: format!("no column {name}"),
            })
        };
        v[c] = row[col("b1")?] - row[col("b2")?];
    }
    Ok((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
}

/// Restitution: `|v_rel|` of the last row over the initial relative speed `v_in` (m/s).
pub fn restitution(out: &DeckOutput, v_in: f64) -> Result<f64> {
    let last = out.rows.last().ok_or_else(|| HarnessError::Parse {
        path: out.path.clone(),
        line: 1,
        message: "no rows".into(),
    })?;
    Ok(relative_speed(out, last)? / v_in)
}

/// The rows of `out` at the steps of `like` (LIGGGHTS' `fix print` does not print step 0).
fn at_steps_of(out: &DeckOutput, like: &DeckOutput) -> DeckOutput {
    let steps: std::collections::BTreeSet<u64> = like.rows.iter().map(|r| r[0] as u64).collect();
    DeckOutput {
        rows: out
            .rows
            .iter()
            .filter(|r| steps.contains(&(r[0] as u64)))
            .cloned()
            .collect(),
        ..out.clone()
    }
}

pub(super) fn engine_checks(ctx: &Ctx) -> Result<Vec<Check>> {
    let case = ctx.case;
    let label = ctx.recorded_label();
    let mut checks = vec![];
    for run in runs(case)? {
        let r = case.recorded(&run)?.out;
        let e = at_steps_of(&ctx.engine(&run)?.out, &r);
        let b = &run.scene.bodies;
        let v_in = (b[0].velocity - b[1].velocity).norm();
        let (d, at) = super::output_difference(&e, &r);
        let mut c = Check::number(
            &case.name,
            format!(
                "{}: trace, worst of {} numbers ({})",
                run.name,
                r.rows.len() * r.columns.len() + r.end.len(),
                if at.is_empty() { "all equal" } else { &at }
            ),
            d,
            0.0,
            &label,
            case.tol("trace")?,
        );
        c.rel_diff = d;
        c.pass = d <= case.tol("trace")?;
        checks.push(c);
        checks.push(Check::number(
            &case.name,
            format!("{}: e = |v_rel,out|/|v_rel,in|", run.name),
            restitution(&e, v_in)?,
            restitution(&r, v_in)?,
            &label,
            case.tol("e")?,
        ));
    }
    Ok(checks)
}
