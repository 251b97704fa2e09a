//! `kind = "pulloff"`: quasi-static pull-off of two monomers under prescribed motion (both
//! bodies `motion = {...}`, LAMMPS `fix move linear`), starting in contact; the largest tension
//! is the pull-off force, compared engine against LAMMPS and both against F_c = 3πγR
//! (physics.md §2). With LIGGGHTS and hertz + sjkr/sjkr2 (a force of δ alone: no hysteresis, so
//! the approach samples the same curve as the retraction, and LIGGGHTS pairs must start
//! separated) the pair is pushed together instead, and the closed form is sjkr's (SPEC §3).
//! With LIGGGHTS `thornton_ning` (hysteretic: the pull-off is on unloading) the pair is pushed
//! together from a gap, past yield, and pulled apart again (`reverse_after`).
//!
//! ```toml
//! [pulloff]
//! scene = "scene.toml"   # two prescribed monomers in contact, pulled apart
//! print_every = 500      # output row interval (steps)
//! reverse_after = 3200   # optional: reverse the prescribed velocities after this many steps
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
    /// Reverse the prescribed motion after this many steps: push together (load), then pull
    /// apart (unload); for a law with hysteresis (Thornton–Ning) the pull-off is on unloading.
    #[serde(default)]
    pub reverse_after: Option<u64>,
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
        || (matches!(
            sc.model.normal,
            crate::contact::Normal::Hertz(crate::contact::HertzNormal { cohesion: Some(_) })
        ) && sc.bodies[0].radius != sc.bodies[1].radius)
    {
        return Err(case.err(
            "pulloff.scene",
            format!("{}: not two prescribed single-monomer bodies", s.scene),
            "two bodies of one monomer each, both with motion = { velocity = [...] } (equal radii with sjkr: its closed form)",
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
        reverse_at: s.reverse_after,
    }])
}

/// The closed-form pull-off force (N) of the scene's normal law, and its label: JKR 3πγR
/// (physics.md §2); hertz + sjkr (equal radii r0): the maximum of `kπ(r0δ − δ²/4) − A_h δ^{3/2}`
/// (A_h = (4/3)E*√R), at `√δ* = (sqrt(9A_h²/4 + 2π²k²r0) − 3A_h/2)/(πk)` (dF/dδ = 0 is a
/// quadratic in √δ); hertz + sjkr2: `(16/3)π³R²k³/E*²` (docs/liggghts-family/SPEC.md §3);
/// LIGGGHTS Thornton–Ning on unloading: `1.5πwR_p` with R_p = R (see the arm).
fn closed_form(scene: &crate::scene::Scene, r: f64) -> (f64, &'static str) {
    use crate::contact::hertz::{Cohesion, CohesionKind};
    use crate::contact::{HertzNormal, Normal};
    let m = scene.material;
    let e_star = crate::material::PairProperties::same(&m).effective_modulus;
    match scene.model.normal {
        Normal::Hertz(HertzNormal {
            cohesion:
                Some(Cohesion {
                    kind,
                    energy_density: k,
                }),
        }) => match kind {
            CohesionKind::Sjkr => {
                let r0 = scene.bodies[0].radius;
                let a_h = 4.0 / 3.0 * e_star * r.sqrt();
                let s =
                    ((2.25 * a_h * a_h + 2.0 * PI * PI * k * k * r0).sqrt() - 1.5 * a_h) / (PI * k);
                let d = s * s;
                (
                    k * PI * (r0 * d - 0.25 * d * d) - a_h * d * s,
                    "closed form max(kA - F_hertz) (sjkr)",
                )
            }
            CohesionKind::Sjkr2 => (
                16.0 / 3.0 * PI.powi(3) * r * r * k.powi(3) / (e_star * e_star),
                "closed form (16/3)π³R²k³/E*² (sjkr2)",
            ),
        },
        // LIGGGHTS thornton_ning unloads along the JKR curve of R_p with F_c,p = 1.5πwR_p,
        // R_p = R F_L,max/(F_max + sqrt(4F_c F_L,max)) and F_L = F + 2F_c + 2sqrt(F_c(F + F_c))
        // (normal_model_thornton_ning.h): F_max + 2sqrt(F_c F_L,max) = F_L,max, so R_p = R and
        // the pull-off on unloading is 1.5πwR = 3πγR (w = 2γ) once the unloading curve's minimum lies at
        // positive overlap (after a plastic loading: the case loads past yield)
        Normal::ThorntonNing(crate::contact::TnNormal {
            variant: crate::contact::TnVariant::Liggghts,
            ..
        }) => (
            1.5 * PI * (2.0 * m.surface_energy) * r,
            "closed form 1.5πwR_p = 3πγR (LIGGGHTS: R_p = R)",
        ),
        _ => (3.0 * PI * m.surface_energy * r, "closed form 3πγR"),
    }
}

pub(super) fn engine_checks(ctx: &Ctx) -> Result<Vec<Check>> {
    let case = ctx.case;
    let run = &runs(case)?[0];
    let eng_out = ctx.engine(run)?.out;
    let rec_out = case.recorded(run)?.out;
    let (eng, rec) = (eng_out.observables()?, rec_out.observables()?);
    let label = ctx.recorded_label();
    let r = run.scene.bodies[0].radius * run.scene.bodies[1].radius
        / (run.scene.bodies[0].radius + run.scene.bodies[1].radius);
    let (fc, closed_label) = closed_form(&run.scene, r);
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
            closed_label,
            case.tol("closed_form")?,
        ),
        Check::number(
            name,
            format!("{code} max tension (pull-off force) [N]"),
            l,
            fc,
            closed_label,
            case.tol("closed_form")?,
        ),
    ])
}
