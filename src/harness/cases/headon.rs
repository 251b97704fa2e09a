//! `kind = "headon"`: two monomers head-on (JKR, `detach = "force"`, the LAMMPS rule) at a list
//! of speeds, and the sticking threshold by bisection, engine against LAMMPS at the same dt
//! (and, undamped, against the closed forms of physics.md §2: `e = sqrt(1 − (v_stick/v)²)`,
//! `v_stick = sqrt(2W/m*)`).
//!
//! ```toml
//! [headon]
//! after_contact = 4e-8     # s simulated after the touch: a run lasts gap/v + after_contact
//! rows = 10                # output rows per run (the maxima cover every step anyway)
//! closed_form = true       # undamped: also compare with the closed forms
//! closed_form_min_ratio = 1.2   # e closed form at v >= 1.2 v_stick only (ill-conditioned below)
//! [[headon.series]]
//! name = "undamped"
//! scene = "scene.toml"     # two monomers on the x axis, body 0 at -x; velocities replaced by ±v/2
//! speeds = [0.078, 0.1]    # m/s
//! bisection = { lo = 0.07, hi = 0.085, resolution = 1e-4 }  # m/s, m/s, relative
//! ```
//! The bisection starts from lo (must stick) and hi (must bounce) and halves the bracket until
//! (hi − lo) ≤ resolution·lo; the threshold is the bracket's midpoint. A run sticks when its
//! final surface separation is within δ_po (the contact lives; with `after_contact` several
//! normal periods, a pair that did not break in its first stretch never does: the amplitude
//! only decreases). The LAMMPS probes are recorded (`recorded/<series>_bisect_NN.out`, the
//! sequence in `recorded/<series>_bisection.toml`).
//!
//! Tolerances: `v_out`, `max_tension` (engine vs code, every speed), `v_stick` (engine vs code
//! threshold), `reproduce` (live vs recording); with `closed_form`: `e_closed_form`,
//! `v_stick_closed_form`.

use super::{
    live_output_checks, pair_state, positive, recorded_label, reproduce_check, speed_name, Case,
    Ctx, EngineRun, PairState, RefOutput, Run, Writer,
};
use crate::contact::{Detach, JkrNormal, Normal};
use crate::harness::compare::Check;
use crate::harness::deck::{self, num};
use crate::harness::error::{HarnessError, Result};
use crate::harness::parse::DeckOutput;
use crate::scene::{Scene, Stop};
use crate::theory;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The `[headon]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadonSpec {
    /// Simulated time after the touch (s).
    pub after_contact: f64,
    /// Output rows per run.
    pub rows: u64,
    /// Compare with the undamped closed forms.
    #[serde(default)]
    pub closed_form: bool,
    /// e closed form only at v >= this × v_stick.
    #[serde(default = "default_ratio")]
    pub closed_form_min_ratio: f64,
    pub series: Vec<Series>,
}

fn default_ratio() -> f64 {
    1.2
}

/// One model: a scene, speeds and a bisection bracket.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Series {
    pub name: String,
    pub scene: String,
    /// Impact speeds (m/s).
    pub speeds: Vec<f64>,
    pub bisection: BisectionSpec,
}

/// Bisection bracket (m/s) and relative resolution.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BisectionSpec {
    pub lo: f64,
    pub hi: f64,
    pub resolution: f64,
}

/// A recorded bisection (`recorded/<series>_bisection.toml`).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RecordedBisection {
    pub code: String,
    pub lo: f64,
    pub hi: f64,
    pub resolution: f64,
    /// Midpoint of the final bracket (m/s).
    pub threshold: f64,
    pub probes: Vec<Probe>,
}

/// One probe of a bisection.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// Run name (`recorded/<run>.out`).
    pub run: String,
    /// Speed (m/s).
    pub velocity: f64,
    /// "stick" or "bounce".
    pub outcome: String,
}

fn spec(case: &Case) -> &HeadonSpec {
    case.spec.headon.as_ref().expect("validated")
}

pub(super) fn tolerances(case: &Case) -> Vec<&'static str> {
    let mut t = vec!["v_out", "max_tension", "v_stick", "reproduce"];
    if case.spec.headon.as_ref().is_some_and(|h| h.closed_form) {
        t.extend(["e_closed_form", "v_stick_closed_form"]);
    }
    t
}

pub(super) fn validate(case: &Case) -> Result<()> {
    let s = spec(case);
    positive(
        case,
        "headon.after_contact",
        s.after_contact,
        "a time > 0 s",
    )?;
    if s.rows == 0 {
        return Err(case.err("headon.rows", "0", "at least 1 row"));
    }
    if s.series.is_empty() {
        return Err(case.err("headon.series", "empty", "at least one [[headon.series]]"));
    }
    for (k, se) in s.series.iter().enumerate() {
        let f = |x: &str| format!("headon.series[{k}].{x}");
        if !se
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            || se.name.is_empty()
        {
            return Err(case.err(
                &f("name"),
                format!("`{}`", se.name),
                "letters, digits, '_', '-'",
            ));
        }
        if se.speeds.is_empty() {
            return Err(case.err(&f("speeds"), "empty", "speeds > 0 m/s"));
        }
        for &v in &se.speeds {
            positive(case, &f("speeds"), v, "speeds > 0 m/s")?;
        }
        let b = se.bisection;
        if !(b.lo > 0.0 && b.hi > b.lo && b.resolution > 0.0 && b.resolution < 1.0) {
            return Err(case.err(
                &f("bisection"),
                format!(
                    "lo = {}, hi = {}, resolution = {}",
                    b.lo, b.hi, b.resolution
                ),
                "0 < lo < hi (m/s), 0 < resolution < 1 (relative)",
            ));
        }
        let sc = case.scene(&se.scene)?;
        check_scene(case, &f("scene"), &sc)?;
    }
    Ok(())
}

fn check_scene(case: &Case, field: &str, sc: &Scene) -> Result<()> {
    let ok = sc.bodies.len() == 2
        && sc
            .bodies
            .iter()
            .all(|b| b.monomers.len() == 1 && !b.prescribed)
        && sc.bodies[0].monomers[0].x < sc.bodies[1].monomers[0].x
        && sc
            .bodies
            .iter()
            .all(|b| b.monomers[0].y == 0.0 && b.monomers[0].z == 0.0)
        && matches!(
            sc.model.normal,
            Normal::Jkr(JkrNormal {
                detach: Detach::Force
            })
        );
    if !ok {
        return Err(case.err(
            field,
            format!("{}: not a two-monomer JKR head-on scene", sc.source.display()),
            "two free single-monomer bodies on the x axis (body 0 at -x), normal = { kind = \"jkr\", detach = \"force\" }",
        ));
    }
    Ok(())
}

/// The series scene at speed v: velocities ±v/2 along x, run length gap/v + after_contact.
pub fn speed_scene(base: &Scene, v: f64, after_contact: f64) -> Scene {
    let mut sc = base.clone();
    sc.bodies[0].velocity = Vector3::new(0.5 * v, 0.0, 0.0);
    sc.bodies[1].velocity = Vector3::new(-0.5 * v, 0.0, 0.0);
    let gap = sc.bodies[1].monomers[0].x
        - sc.bodies[0].monomers[0].x
        - sc.bodies[0].radius
        - sc.bodies[1].radius;
    let dt = sc.time_step();
    sc.run.stop = Stop::Steps(((gap.max(0.0) / v + after_contact) / dt).ceil() as u64);
    sc
}

fn run_at(case: &Case, base: &Scene, name: String, v: f64) -> Run {
    let s = spec(case);
    let scene = speed_scene(base, v, s.after_contact);
    let steps = deck::run_steps(&scene, scene.time_step());
    Run {
        name,
        scene,
        code: case.code(),
        print_every: steps.div_ceil(s.rows).max(1),
        torques: false,
        final_dump: false,
        reverse_at: None,
    }
}

fn speed_runs(case: &Case, se: &Series) -> Result<Vec<Run>> {
    let base = case.scene(&se.scene)?;
    Ok(se
        .speeds
        .iter()
        .map(|&v| run_at(case, &base, format!("{}_{}", se.name, speed_name(v)), v))
        .collect())
}

fn probe_name(se: &Series, k: usize) -> String {
    format!("{}_bisect_{k:02}", se.name)
}

fn bisection_file(se: &Series) -> String {
    format!("{}_bisection.toml", se.name)
}

/// The recorded bisection of a series.
pub fn recorded_bisection(case: &Case, se: &Series) -> Result<RecordedBisection> {
    let file = bisection_file(se);
    let text = case.read_recorded(&file)?;
    let b: RecordedBisection = toml::from_str(&text).map_err(|e| {
        case.err(
            &format!("recorded/{file}"),
            format!("not a recorded bisection: {}", e.to_string().trim_end()),
            "the file `dustmd refs update` writes",
        )
    })?;
    if b.lo != se.bisection.lo || b.hi != se.bisection.hi || b.resolution != se.bisection.resolution
    {
        return Err(case.err(
            &format!("recorded/{file}"),
            format!(
                "recorded with bracket [{}, {}] resolution {}, case.toml says [{}, {}] resolution {}",
                b.lo, b.hi, b.resolution, se.bisection.lo, se.bisection.hi, se.bisection.resolution
            ),
            format!("re-record with `dustmd refs update --case {}`", case.name),
        ));
    }
    Ok(b)
}

pub(super) fn runs(case: &Case, with_probes: bool) -> Result<Vec<Run>> {
    let mut out = vec![];
    for se in &spec(case).series {
        out.extend(speed_runs(case, se)?);
        if with_probes {
            let base = case.scene(&se.scene)?;
            for p in recorded_bisection(case, se)?.probes {
                out.push(run_at(case, &base, p.run, p.velocity));
            }
        }
    }
    Ok(out)
}

/// Outcome of a two-monomer run: "stick" (contact alive at the end), "bounce" (apart and
/// receding) or "no contact".
pub fn outcome(out: &DeckOutput, run: &Run) -> Result<&'static str> {
    let brk = run.scene.resolve_model().max_break_distance();
    Ok(match pair_state(out, brk)? {
        PairState::NeverTouched => "no contact",
        PairState::InContact => "stick",
        PairState::Apart => {
            if out.observables()?.rebound_velocity.unwrap_or(0.0) > 0.0 {
                "bounce"
            } else {
                "approaching"
            }
        }
    })
}

/// Bisection of the sticking threshold: `sticks(k, v)` runs probe k at speed v.
pub fn bisect(
    b: BisectionSpec,
    mut sticks: impl FnMut(usize, f64) -> Result<bool>,
) -> Result<(f64, Vec<(f64, bool)>)> {
    let mut probes = vec![];
    let mut probe = |v: f64, probes: &mut Vec<(f64, bool)>| -> Result<bool> {
        let s = sticks(probes.len(), v)?;
        probes.push((v, s));
        Ok(s)
    };
    if !probe(b.lo, &mut probes)? {
        return Err(HarnessError::option(
            "bisection.lo",
            format!("{} m/s bounces", num(b.lo)),
            "a lower bracket speed that sticks",
        ));
    }
    if probe(b.hi, &mut probes)? {
        return Err(HarnessError::option(
            "bisection.hi",
            format!("{} m/s sticks", num(b.hi)),
            "an upper bracket speed that bounces",
        ));
    }
    let (mut lo, mut hi) = (b.lo, b.hi);
    while hi - lo > b.resolution * lo {
        let mid = 0.5 * (lo + hi);
        if probe(mid, &mut probes)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((0.5 * (lo + hi), probes))
}

fn v_stick_theory(base: &Scene) -> f64 {
    let model = base.resolve_model();
    let p = &model.pairs[0];
    theory::sticking_velocity(&p.jkr, p.props.reduced_mass, Detach::Force)
}

fn speed_checks(
    case: &Case,
    se: &Series,
    run: &Run,
    v: f64,
    eng: &EngineRun,
    rec: &RefOutput,
    v_stick: f64,
) -> Result<Vec<Check>> {
    let s = spec(case);
    let name = &case.name;
    let label = recorded_label(case.code());
    let (eo, ro) = (outcome(&eng.out, run)?, outcome(&rec.out, run)?);
    let (e, r) = (eng.out.observables()?, rec.out.observables()?);
    let at = format!("{}, v = {} m/s", se.name, num(v));
    let mut checks = vec![Check::text(name, format!("outcome, {at}"), eo, ro, &label)];
    let nan = f64::NAN;
    let vo = |o: &crate::harness::parse::Observables| o.rebound_velocity.unwrap_or(nan);
    if ro == "bounce" || eo == "bounce" {
        checks.push(Check::number(
            name,
            format!("rebound speed v_out [m/s], {at}"),
            vo(&e),
            vo(&r),
            &label,
            case.tol("v_out")?,
        ));
    }
    checks.push(Check::number(
        name,
        format!("max tension [N], {at}"),
        e.max_tensile_force.unwrap_or(nan),
        r.max_tensile_force.unwrap_or(nan),
        &label,
        case.tol("max_tension")?,
    ));
    if s.closed_form && v >= s.closed_form_min_ratio * v_stick {
        checks.push(Check::number(
            name,
            format!("e = v_out/v, {at}"),
            vo(&e) / v,
            (1.0 - (v_stick / v).powi(2)).sqrt(),
            "closed form sqrt(1-(v_stick/v)^2)",
            case.tol("e_closed_form")?,
        ));
    }
    Ok(checks)
}

fn threshold_checks(
    case: &Case,
    se: &Series,
    engine: f64,
    recorded: &RecordedBisection,
    v_stick: f64,
) -> Result<Vec<Check>> {
    let name = &case.name;
    let label = recorded_label(case.code());
    let code = case.code().name();
    let q = format!(
        "{}: sticking threshold [m/s] (bisection, resolution {})",
        se.name,
        num(se.bisection.resolution)
    );
    let mut c = vec![Check::number(
        name,
        &q,
        engine,
        recorded.threshold,
        &label,
        case.tol("v_stick")?,
    )];
    if spec(case).closed_form {
        let tol = case.tol("v_stick_closed_form")?;
        c.push(Check::number(
            name,
            &q,
            engine,
            v_stick,
            "closed form sqrt(2W/m*)",
            tol,
        ));
        c.push(Check::number(
            name,
            format!("{code} {q}"),
            recorded.threshold,
            v_stick,
            "closed form sqrt(2W/m*)",
            tol,
        ));
    }
    Ok(c)
}

pub(super) fn engine_checks(ctx: &Ctx) -> Result<Vec<Check>> {
    let case = ctx.case;
    let mut checks = vec![];
    for se in &spec(case).series {
        let base = case.scene(&se.scene)?;
        let vs = v_stick_theory(&base);
        for (run, &v) in speed_runs(case, se)?.iter().zip(&se.speeds) {
            let eng = ctx.engine(run)?;
            let rec = case.recorded(run)?;
            checks.extend(speed_checks(case, se, run, v, &eng, &rec, vs)?);
        }
        let recorded = recorded_bisection(case, se)?;
        ctx.progress(format!("engine bisection {}", se.name));
        let (threshold, _) = bisect(se.bisection, |k, v| {
            let run = run_at(case, &base, probe_name(se, k), v);
            Ok(outcome(&run.engine()?.out, &run)? == "stick")
        })?;
        checks.extend(threshold_checks(case, se, threshold, &recorded, vs)?);
    }
    Ok(checks)
}

/// Run the bisection with the live code; returns (threshold, probes, outputs).
type LiveProbe = (f64, Run, RefOutput);

fn live_bisection(ctx: &Ctx, se: &Series) -> Result<(RecordedBisection, Vec<LiveProbe>)> {
    let case = ctx.case;
    let base = case.scene(&se.scene)?;
    let mut outs = vec![];
    let (threshold, probes) = bisect(se.bisection, |k, v| {
        let run = run_at(case, &base, probe_name(se, k), v);
        let (_, out) = ctx.live(&run)?;
        let st = outcome(&out.out, &run)? == "stick";
        outs.push((v, run, out));
        Ok(st)
    })?;
    let rec = RecordedBisection {
        code: case.code().name().to_string(),
        lo: se.bisection.lo,
        hi: se.bisection.hi,
        resolution: se.bisection.resolution,
        threshold,
        probes: probes
            .iter()
            .enumerate()
            .map(|(k, &(v, st))| Probe {
                run: probe_name(se, k),
                velocity: v,
                outcome: if st { "stick" } else { "bounce" }.into(),
            })
            .collect(),
    };
    Ok((rec, outs))
}

pub(super) fn live_checks(ctx: &Ctx) -> Result<Vec<Check>> {
    let case = ctx.case;
    let tol = case.tol("reproduce")?;
    let mut checks = vec![];
    for se in &spec(case).series {
        checks.extend(live_output_checks(ctx, &speed_runs(case, se)?)?);
        let recorded = recorded_bisection(case, se)?;
        let (live, outs) = live_bisection(ctx, se)?;
        for ((v, run, out), p) in outs.iter().zip(&recorded.probes) {
            // the same probe (same speed): its output must reproduce the recording
            if run.name == p.run && *v == p.velocity {
                let rec = case.recorded(run)?;
                checks.push(reproduce_check(case, run, &out.out, &rec.out, tol));
            }
        }
        checks.push(Check::number(
            &case.name,
            format!(
                "live {} {}: sticking threshold [m/s] ({} probes)",
                case.code().name(),
                se.name,
                live.probes.len()
            ),
            live.threshold,
            recorded.threshold,
            recorded_label(case.code()),
            tol,
        ));
    }
    Ok(checks)
}

pub(super) fn update(ctx: &Ctx, w: &mut Writer) -> Result<()> {
    let case = ctx.case;
    let mut first = true;
    for se in &spec(case).series {
        for run in speed_runs(case, se)? {
            w.deck(&run)?;
            let (cr, out) = ctx.live(&run)?;
            if first {
                w.version(&cr)?;
                first = false;
            }
            w.recorded(&run, &out)?;
        }
        let (rec, outs) = live_bisection(ctx, se)?;
        for (_, run, out) in &outs {
            w.deck(run)?;
            w.recorded(run, out)?;
        }
        ctx.progress(format!(
            "{} {}: threshold {} m/s after {} probes",
            case.code().program(),
            se.name,
            num(rec.threshold),
            rec.probes.len()
        ));
        let text = format!(
            "# Sticking-threshold bisection with {}, recorded by `dustmd refs update` (speeds in m/s;\n# each probe's output is recorded/<run>.out, its deck decks/<run>/).\n{}",
            case.code().name(),
            toml::to_string(&rec).map_err(|e| HarnessError::option(
                "bisection",
                e.to_string(),
                "serialisable numbers"
            ))?
        );
        w.write(&format!("recorded/{}", bisection_file(se)), &text)?;
    }
    Ok(())
}
