//! `dustmd accuracy`: what accuracy costs in time (issue 6 item 3). SI units throughout.
//!
//! A ladder of time steps `dt_k = dt_max · 2^-k`, k = 0..=halvings, is run on
//! (a) a head-on collision of two monomers ([`collide`]) and (b) a collision of two lattice
//! aggregates ([`aggregate_collision::run_with_skin`]). Every rung reports the error of the
//! coefficient of restitution e, of the rebound speed v_out and of the largest tensile force
//! against a reference, the energy-budget drift, the number of steps and the wall time.
//!
//! **Knobs.** The time step is the engine's knob that trades accuracy for speed. The Verlet skin
//! (`RunOptions::skin`) trades only speed: a pair outside the list cannot touch before the next
//! rebuild, so the forces do not depend on it; the aggregate case runs a ladder of skins at
//! `dt_max` to show what it costs and that the physics does not change (the stopping rule,
//! "no listed pair between the fragments", does see the skin, so the step count may). The JKR
//! detach rule (displacement or force) is physics, not a knob: it moves v_stick by 30 %.
//!
//! **References.** Pair: for JKR without damping (head-on, so tangential slots do nothing) the
//! exact dt → 0 limits are the closed forms `e = sqrt(1 − (v_stick/v)²)`, v_stick from
//! [`theory::sticking_velocity`], `v_out = e v`, and the largest tension `F_c = 3πγR` (both
//! detach rules pass the force minimum −F_c before they break). Otherwise, and always for the
//! aggregate, the finest rung is the reference.
//!
//! **Break phase.** Velocity Verlet meets a force discontinuity at contact formation (snap-in)
//! and at the break. The error it makes there is first order in dt with a sign and size that
//! depend on where in a step the event falls, so the error of one run scatters around a
//! first-order envelope. A pair rung therefore runs `phases` collisions with the initial gap
//! shifted by `j/phases · v·dt` (j = 0..phases) and reports the RMS error over them; steps and
//! wall time are per collision (means).
//!
//! **Order.** The observed order of convergence is the least-squares slope of ln(error) against
//! ln(dt) over the rungs (the reference rung excluded when it is the finest rung).

use crate::aggregate::{self, Geometry, Kind, Packing, SeededRng, Size, Spec};
use crate::contact::{ContactModel, Damping, JkrNormal, Normal, PairParams, ResolvedModel};
use crate::engine::observe::least_squares_slope;
use crate::error::{Error, Result};
use crate::experiment::aggregate_collision::{self, AggregateCollision};
use crate::experiment::collide::{self, collide, MonomerCollision};
use crate::fragments::OutcomeThresholds;
use crate::material::{Material, PairProperties};
use crate::output::svg::{Plot, Series, Style, COLORS};
use crate::scene::{join, material_and_model_of, Ctx};
use crate::theory;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;
use toml::{Table, Value};

/// The built-in accuracy spec (the text of `reference_inputs/accuracy/default.toml`).
pub const DEFAULT_SPEC: &str = include_str!("../../reference_inputs/accuracy/default.toml");
/// Name of the built-in spec in messages and reports.
pub const DEFAULT_SPEC_NAME: &str = "reference_inputs/accuracy/default.toml (built in)";

pub use crate::experiment::aggregate_collision::{
    aggregate_default_dt, AGGREGATE_DT_PERIOD_FRACTION,
};

/// Largest number of halvings of a ladder (2^16 times the steps of the coarsest rung).
pub const MAX_HALVINGS: u32 = 16;
/// Largest number of break phases per pair rung.
pub const MAX_PHASES: u32 = 256;

/// Case (a): the head-on monomer pair.
#[derive(Debug, Clone, PartialEq)]
pub struct PairCase {
    pub material: Material,
    pub model: ContactModel,
    /// Relative speed (m/s).
    pub velocity: f64,
    /// Coarsest time step (s).
    pub dt_max: f64,
    /// Rungs k = 0..=halvings.
    pub halvings: u32,
    /// Collisions per rung, initial gap shifted by j/phases · v·dt.
    pub phases: u32,
    /// Initial surface gap (m).
    pub gap: f64,
}

/// Case (b): two lattice aggregates.
#[derive(Debug, Clone, PartialEq)]
pub struct AggregateCase {
    pub material: Material,
    pub model: ContactModel,
    pub packing: Packing,
    /// Target monomers per aggregate (the lattice generator grows to about this many).
    pub monomers: usize,
    /// Filling factor φ of the lattice (`None` = full lattice).
    pub filling: Option<f64>,
    /// Generator seed of the projectile; the target uses seed + 1.
    pub seed: u64,
    pub orientation_seed: u64,
    /// Relative speed (m/s) and impact parameter (m).
    pub velocity: f64,
    pub impact_parameter: f64,
    /// Coarsest time step (s).
    pub dt_max: f64,
    pub halvings: u32,
    /// Verlet skins (m) run at `dt_max`.
    pub skins: Vec<f64>,
    /// Initial gap (m), time cap after first contact (s), settle time (s), and how long the
    /// bodies must be apart and receding to count as separated (s; a time, not a step count,
    /// so that every rung stops at the same simulated time).
    pub gap: f64,
    pub time_cap: f64,
    pub settle_time: f64,
    pub hold_time: f64,
}

/// A validated accuracy spec.
#[derive(Debug, Clone, PartialEq)]
pub struct AccuracySpec {
    /// File it came from (or [`DEFAULT_SPEC_NAME`]).
    pub source: PathBuf,
    pub pair: Option<PairCase>,
    pub aggregate: Option<AggregateCase>,
}

/// One rung of a ladder.
#[derive(Debug, Clone, Serialize)]
pub struct Rung {
    /// k of dt_k = dt_max 2^-k (knob "dt"), or the index into `skins` (knob "skin").
    pub rung: usize,
    /// "dt" or "skin".
    pub knob: String,
    /// Time step (s) and Verlet skin (m).
    pub dt: f64,
    pub skin: f64,
    /// Steps and wall time (s) of one collision (pair: means over the phases).
    pub steps: u64,
    pub wall_s: f64,
    /// wall_s / steps (s).
    pub wall_per_step_s: f64,
    /// "bounce", "stick", ... (pair: of the first phase).
    pub outcome: String,
    /// e (pair: mean over the phases) and |e − e_ref| (pair: RMS over the phases).
    pub e: f64,
    pub e_error: f64,
    /// Rebound speed (m/s) and |v_out − v_out_ref| / v_out_ref.
    pub v_out: f64,
    pub v_out_error: f64,
    /// Largest tensile normal force (N) and |F − F_ref| / F_ref.
    pub max_tensile_force: f64,
    pub max_tensile_force_error: f64,
    /// Energy drift in `drift_unit` (pair: RMS over the phases).
    pub drift: f64,
    /// Neighbour-list builds of one collision (pair: mean over the phases; 0 if not counted).
    pub neighbor_builds: u64,
    /// Skin rungs: the larger of |Δe| (bounces) and |ΔF_max|/F_max against the default-skin
    /// run at the same dt (0 = the skin changes nothing); `null` on the dt ladder.
    pub change_vs_default_skin: Option<f64>,
}

/// Observed orders of convergence (slope of ln error against ln dt).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Orders {
    pub e: Option<f64>,
    pub v_out: Option<f64>,
    pub max_tensile_force: Option<f64>,
    pub drift: Option<f64>,
}

/// The ladders of one case.
#[derive(Debug, Clone, Serialize)]
pub struct CaseReport {
    /// "pair" or "aggregate".
    pub case: String,
    pub description: String,
    /// Monomers of projectile and target.
    pub monomers: [usize; 2],
    /// Relative speed (m/s).
    pub velocity: f64,
    /// "closed form" or "finest rung".
    pub reference: String,
    pub e_reference: f64,
    pub v_out_reference: f64,
    pub max_tensile_force_reference: f64,
    /// Unit of `drift`: "E_break" (pair, least-squares slope of K+U+D × duration / E_break) or
    /// "K0" (aggregate, (E_end − E_0) / initial kinetic energy).
    pub drift_unit: String,
    /// Break phases per rung (1 for the aggregate).
    pub phases: u32,
    /// The default dt of `collide` (s), the rule that gives it, and where it sits on the
    /// ladder: k = log2(dt_max / default_dt).
    pub default_dt: f64,
    pub default_dt_rule: String,
    pub default_dt_rung: f64,
    pub order: Orders,
    /// Time-step ladder, then the skin ladder.
    pub rungs: Vec<Rung>,
    /// Wall time of the whole case (s).
    pub wall_time_s: f64,
}

/// Everything `dustmd accuracy` measures (the `--json` file).
#[derive(Debug, Clone, Serialize)]
pub struct AccuracyReport {
    pub source: String,
    pub pair: Option<CaseReport>,
    pub aggregate: Option<CaseReport>,
}

// ---------------------------------------------------------------------------------------------
// spec parsing

fn uint_in(c: &Ctx, p: &str, t: &Table, key: &str, default: u64, lo: u64, hi: u64) -> Result<u64> {
    let valid = format!("an integer {lo} <= n <= {hi}");
    match t.get(key) {
        None => Ok(default),
        Some(Value::Integer(n)) if *n >= lo as i64 && *n <= hi as i64 => Ok(*n as u64),
        Some(Value::Integer(n)) => {
            Err(c.value_err(&join(p, key), format!("{n} is out of range"), valid))
        }
        Some(v) => Err(c.value_err(
            &join(p, key),
            format!("expected an integer, found {}", v.type_str()),
            valid,
        )),
    }
}

fn f64_or(
    c: &Ctx,
    p: &str,
    t: &Table,
    key: &str,
    ok: impl Fn(f64) -> bool,
    valid: &str,
    default: f64,
) -> Result<f64> {
    Ok(c.f64_in(p, t, key, ok, valid)?.unwrap_or(default))
}

/// Prefix the key of a scene error from a sub-table with its section (`model.x` → `pair.model.x`).
fn in_section(e: Error, section: &str) -> Error {
    match e {
        Error::SceneValue {
            file,
            key,
            message,
            valid,
            at,
        } => Error::SceneValue {
            file,
            key: join(section, &key),
            message,
            valid,
            at,
        },
        other => other,
    }
}

/// Stable time-step limit (s) of two monomers of a material and model, and its reason.
pub fn stability_limit(material: &Material, model: &ContactModel) -> (f64, String) {
    let l = ResolvedModel::single(*material, *model).step_limit();
    (l.dt, l.reason)
}

/// Default Verlet skin (m) the engine picks for monomers of a material and model.
pub fn default_skin(material: &Material, model: &ContactModel) -> Result<f64> {
    let resolved = ResolvedModel::single(*material, *model);
    resolved
        .validate()
        .map_err(|(slot, msg)| Error::param(slot, msg, "see the scene format in the README"))?;
    Ok(resolved.skin(None))
}

/// Closed-form (e, F_c) of an undamped head-on JKR pair at speed v, if the model has one.
pub fn pair_closed_form(
    material: &Material,
    model: &ContactModel,
    velocity: f64,
) -> Option<(f64, f64, f64)> {
    let Normal::Jkr(JkrNormal { detach }) = model.normal else {
        return None;
    };
    if !matches!(model.damping, Damping::None) {
        return None;
    }
    let props = PairProperties::same(material);
    let p = PairParams::new(props, material.poisson_ratio, model);
    let vs = theory::sticking_velocity(&p.jkr, props.reduced_mass, detach);
    let e = if velocity > vs {
        (1.0 - (vs / velocity).powi(2)).sqrt()
    } else {
        0.0
    };
    Some((e, p.jkr.pull_off_force, vs))
}

fn dt_max_of(
    c: &Ctx,
    p: &str,
    t: &Table,
    material: &Material,
    model: &ContactModel,
    default: f64,
) -> Result<f64> {
    let (limit, reason) = stability_limit(material, model);
    let valid = format!("0 < dt_max <= {limit:.4e} s (the stable limit: {reason})");
    match c.f64_opt(p, t, "dt_max")? {
        None => Ok(default.min(limit)),
        Some(x) if x.is_finite() && x > 0.0 && x <= limit => Ok(x),
        Some(x) => Err(c.value_err(&join(p, "dt_max"), format!("{x:e} s"), valid)),
    }
}

fn section_model(c: &Ctx, t: &Table, section: &str) -> Result<(Material, ContactModel)> {
    material_and_model_of(t, c.file).map_err(|e| in_section(e, section))
}

fn parse_pair(c: &Ctx, t: &Table) -> Result<PairCase> {
    let p = "pair";
    c.known(
        p,
        t,
        &[
            "preset", "material", "model", "velocity", "dt_max", "halvings", "phases", "gap",
        ],
    )?;
    let (material, model) = section_model(c, t, p)?;
    if matches!(model.normal, Normal::Jkr { .. }) && material.surface_energy <= 0.0 {
        return Err(c.value_err(
            "pair.material.surface_energy",
            "0 J/m^2 with a JKR normal force",
            "> 0 J/m^2, or model.normal = hertz",
        ));
    }
    let velocity = c
        .f64_in(p, t, "velocity", |v| v > 0.0, "a relative speed > 0 m/s")?
        .ok_or_else(|| c.value_err("pair.velocity", "missing", "a relative speed > 0 m/s"))?;
    if let Some((_, _, vs)) = pair_closed_form(&material, &model, velocity) {
        if velocity <= vs {
            return Err(c.value_err(
                "pair.velocity",
                format!(
                    "{velocity} m/s sticks (undamped JKR, v_stick = {vs:.6} m/s): no e to measure"
                ),
                format!("> {vs:.6} m/s"),
            ));
        }
    }
    let default_dt = collide::default_dt(&material, &model, velocity);
    let halvings = uint_in(c, p, t, "halvings", 8, 2, MAX_HALVINGS as u64)? as u32;
    Ok(PairCase {
        dt_max: dt_max_of(c, p, t, &material, &model, 16.0 * default_dt)?,
        halvings,
        phases: uint_in(c, p, t, "phases", 16, 1, MAX_PHASES as u64)? as u32,
        gap: f64_or(
            c,
            p,
            t,
            "gap",
            |x| x > 0.0,
            "an initial surface gap > 0 m",
            2e-11,
        )?,
        material,
        model,
        velocity,
    })
}

fn parse_aggregate(c: &Ctx, t: &Table) -> Result<AggregateCase> {
    let p = "aggregate";
    c.known(
        p,
        t,
        &[
            "preset",
            "material",
            "model",
            "packing",
            "monomers",
            "filling",
            "seed",
            "orientation_seed",
            "velocity",
            "impact_parameter",
            "dt_max",
            "halvings",
            "skins",
            "gap",
            "time_cap",
            "settle_time",
            "hold_time",
        ],
    )?;
    let (material, model) = section_model(c, t, p)?;
    let packing = match c.str_opt(p, t, "packing")?.unwrap_or("hcp") {
        "hcp" => Packing::Hcp,
        "fcc" => Packing::Fcc,
        o => {
            return Err(c.value_err(
                "aggregate.packing",
                format!("unknown packing `{o}`"),
                "\"hcp\" or \"fcc\"",
            ))
        }
    };
    let velocity = c
        .f64_in(p, t, "velocity", |v| v > 0.0, "a relative speed > 0 m/s")?
        .ok_or_else(|| c.value_err("aggregate.velocity", "missing", "a relative speed > 0 m/s"))?;
    let brk = ResolvedModel::single(material, model).max_break_distance();
    let mut skins = vec![];
    match t.get("skins") {
        None => {}
        Some(Value::Array(a)) => {
            for (k, v) in a.iter().enumerate() {
                let x = v
                    .as_float()
                    .or_else(|| v.as_integer().map(|i| i as f64))
                    .unwrap_or(f64::NAN);
                if !(x.is_finite() && x > brk) {
                    return Err(c.value_err(
                        &format!("aggregate.skins[{k}]"),
                        format!("{v} m"),
                        format!(
                            "a skin > the break distance {brk:.4e} m (contacts must stay listed)"
                        ),
                    ));
                }
                skins.push(x);
            }
        }
        Some(v) => {
            return Err(c.value_err(
                "aggregate.skins",
                format!("expected an array, found {}", v.type_str()),
                "[s1, s2, ...] in m",
            ))
        }
    }
    let halvings = uint_in(c, p, t, "halvings", 6, 2, MAX_HALVINGS as u64)? as u32;
    Ok(AggregateCase {
        packing,
        monomers: uint_in(c, p, t, "monomers", 300, 2, 100_000)? as usize,
        filling: c.f64_in(
            p,
            t,
            "filling",
            |x| x > 0.0 && x <= 0.74,
            "0 < filling <= 0.74",
        )?,
        seed: uint_in(c, p, t, "seed", 1, 0, u32::MAX as u64)?,
        orientation_seed: uint_in(c, p, t, "orientation_seed", 3, 0, u32::MAX as u64)?,
        velocity,
        impact_parameter: f64_or(c, p, t, "impact_parameter", |x| x >= 0.0, ">= 0 m", 0.0)?,
        dt_max: dt_max_of(
            c,
            p,
            t,
            &material,
            &model,
            aggregate_default_dt(&material, &model),
        )?,
        halvings,
        skins,
        gap: f64_or(c, p, t, "gap", |x| x > 0.0, "> 0 m", 1e-8)?,
        time_cap: f64_or(c, p, t, "time_cap", |x| x > 0.0, "> 0 s", 4e-6)?,
        settle_time: f64_or(c, p, t, "settle_time", |x| x > 0.0, "> 0 s", 1e-6)?,
        hold_time: f64_or(c, p, t, "hold_time", |x| x > 0.0, "> 0 s", 1.5e-7)?,
        material,
        model,
    })
}

impl AccuracySpec {
    /// Read and validate an accuracy spec file.
    pub fn from_file(path: &Path) -> Result<AccuracySpec> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_str(&text, path)
    }

    /// The built-in default spec.
    pub fn builtin() -> Result<AccuracySpec> {
        Self::from_str(DEFAULT_SPEC, Path::new(DEFAULT_SPEC_NAME))
    }

    /// Parse and validate spec text; `file` names it in messages.
    pub fn from_str(text: &str, file: &Path) -> Result<AccuracySpec> {
        Self::parse_text(text, file).map_err(|e| e.located(text, file))
    }

    fn parse_text(text: &str, file: &Path) -> Result<AccuracySpec> {
        let doc: Table = crate::scene::parse_toml(text, file)?;
        let c = Ctx { file };
        c.known("", &doc, &["version", "pair", "aggregate"])?;
        match doc.get("version") {
            Some(Value::Integer(1)) => {}
            Some(v) => {
                return Err(c.value_err(
                    "version",
                    format!("unsupported version {v}"),
                    "version = 1",
                ))
            }
            None => return Err(c.value_err("version", "missing", "version = 1")),
        }
        let pair = c
            .table("", &doc, "pair")?
            .map(|t| parse_pair(&c, t))
            .transpose()?;
        let aggregate = c
            .table("", &doc, "aggregate")?
            .map(|t| parse_aggregate(&c, t))
            .transpose()?;
        if pair.is_none() && aggregate.is_none() {
            return Err(c.value_err(
                "pair",
                "neither [pair] nor [aggregate] given",
                "a [pair] and/or an [aggregate] table",
            ));
        }
        Ok(AccuracySpec {
            source: file.to_path_buf(),
            pair,
            aggregate,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// running

fn rms(xs: &[f64]) -> f64 {
    (xs.iter().map(|x| x * x).sum::<f64>() / xs.len().max(1) as f64).sqrt()
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len().max(1) as f64
}

/// Slope of ln(err) against ln(dt) over the points with a finite error > 0 (None if < 2).
pub fn observed_order(points: &[(f64, f64)]) -> Option<f64> {
    let (x, y): (Vec<f64>, Vec<f64>) = points
        .iter()
        .filter(|(dt, err)| *dt > 0.0 && err.is_finite() && *err > 0.0)
        .map(|(dt, err)| (dt.ln(), err.ln()))
        .unzip();
    (x.len() >= 2).then(|| least_squares_slope(&x, &y))
}

fn orders(rungs: &[Rung], skip_last: bool) -> Orders {
    let dt_rungs: Vec<&Rung> = rungs.iter().filter(|r| r.knob == "dt").collect();
    let n = dt_rungs.len() - usize::from(skip_last && !dt_rungs.is_empty());
    let of = |f: fn(&Rung) -> f64| {
        observed_order(
            &dt_rungs[..n]
                .iter()
                .map(|r| (r.dt, f(r)))
                .collect::<Vec<_>>(),
        )
    };
    Orders {
        e: of(|r| r.e_error),
        v_out: of(|r| r.v_out_error),
        max_tensile_force: of(|r| r.max_tensile_force_error),
        drift: of(|r| r.drift.abs()),
    }
}

/// Short text of a model's slots.
pub fn describe_model(model: &ContactModel) -> String {
    let normal = model.normal.label();
    let damping = match model.damping {
        Damping::None => "no damping".to_string(),
        _ => "damped".to_string(),
    };
    let tangential: Vec<&str> = [
        model.sliding.map(|_| "sliding"),
        model.rolling.map(|_| "rolling"),
        model.twisting.map(|_| "twisting"),
    ]
    .into_iter()
    .flatten()
    .collect();
    if tangential.is_empty() {
        format!("{normal}, {damping}")
    } else {
        format!("{normal}, {damping}, {}", tangential.join("/"))
    }
}

struct PairSample {
    e: Vec<f64>,
    v_out: Vec<f64>,
    tension: Vec<f64>,
    drift: Vec<f64>,
    steps: u64,
    wall: f64,
    outcome: String,
}

fn pair_sample(c: &PairCase, dt: f64) -> Result<PairSample> {
    let mut s = PairSample {
        e: vec![],
        v_out: vec![],
        tension: vec![],
        drift: vec![],
        steps: 0,
        wall: 0.0,
        outcome: String::new(),
    };
    for j in 0..c.phases {
        let m = MonomerCollision {
            material: c.material,
            model: c.model,
            velocity: c.velocity,
            impact_parameter: 0.0,
            dt: Some(dt),
            gap: c.gap + j as f64 / c.phases as f64 * c.velocity * dt,
            stick_periods: 20.0,
        };
        let t0 = Instant::now();
        let r = collide(&m)?;
        s.wall += t0.elapsed().as_secs_f64();
        s.steps += r.steps;
        if j == 0 {
            s.outcome = r.outcome.clone();
        }
        s.e.push(r.e);
        s.v_out.push(r.v_out);
        s.tension.push(r.max_tensile_force);
        s.drift.push(r.energy_drift.slope);
    }
    let n = c.phases as f64;
    s.wall /= n;
    s.steps = (s.steps as f64 / n).round() as u64;
    Ok(s)
}

/// Run the pair ladder. `progress` receives one line per rung.
pub fn run_pair(c: &PairCase, progress: &mut dyn FnMut(&str)) -> Result<CaseReport> {
    let start = Instant::now();
    let skin = default_skin(&c.material, &c.model)?;
    let mut samples = vec![];
    for k in 0..=c.halvings {
        let dt = c.dt_max * 0.5f64.powi(k as i32);
        let s = pair_sample(c, dt)?;
        progress(&format!(
            "accuracy pair: rung {k}/{}, dt = {dt:.3e} s, {} steps × {} phases, e = {:.6}",
            c.halvings,
            s.steps,
            c.phases,
            mean(&s.e)
        ));
        samples.push((dt, s));
    }
    let (reference, e_ref, f_ref) = match pair_closed_form(&c.material, &c.model, c.velocity) {
        Some((e, f_c, _)) => ("closed form", e, f_c),
        None => {
            let last = &samples.last().expect("at least one rung").1;
            ("finest rung", mean(&last.e), mean(&last.tension))
        }
    };
    let v_ref = e_ref * c.velocity;
    let rel = |x: f64, r: f64| if r != 0.0 { x / r } else { x };
    let rungs: Vec<Rung> = samples
        .iter()
        .enumerate()
        .map(|(k, (dt, s))| {
            let de: Vec<f64> = s.e.iter().map(|e| e - e_ref).collect();
            let dv: Vec<f64> = s.v_out.iter().map(|v| v - v_ref).collect();
            let df: Vec<f64> = s.tension.iter().map(|f| f - f_ref).collect();
            Rung {
                rung: k,
                knob: "dt".into(),
                dt: *dt,
                skin,
                steps: s.steps,
                wall_s: s.wall,
                wall_per_step_s: s.wall / s.steps.max(1) as f64,
                outcome: s.outcome.clone(),
                e: mean(&s.e),
                e_error: rms(&de),
                v_out: mean(&s.v_out),
                v_out_error: rel(rms(&dv), v_ref),
                max_tensile_force: mean(&s.tension),
                max_tensile_force_error: rel(rms(&df), f_ref),
                drift: rms(&s.drift),
                neighbor_builds: 0,
                change_vs_default_skin: None,
            }
        })
        .collect();
    let default_dt = collide::default_dt(&c.material, &c.model, c.velocity);
    let resolved = ResolvedModel::single(c.material, c.model);
    let fastest = resolved.fastest_period();
    let by_period = theory::DT_AUTO_FRACTION * fastest;
    let (dc, dc_name) = resolved.overlap_scale(0);
    let by_overlap = collide::DT_PER_CRITICAL_OVERLAP * dc / c.velocity;
    let binds = if by_overlap < by_period {
        format!("the {dc_name}/v rule binds")
    } else {
        "the period rule binds".to_string()
    };
    let rule = format!(
        "collide: min({} × fastest period {fastest:.4e} s = {by_period:.3e} s, {} × {dc_name}/v = {by_overlap:.3e} s) = {default_dt:.3e} s ({binds})",
        theory::DT_AUTO_FRACTION,
        collide::DT_PER_CRITICAL_OVERLAP,
    );
    let order = orders(&rungs, reference == "finest rung");
    Ok(CaseReport {
        case: "pair".into(),
        description: format!(
            "head-on monomer pair, r = {:.3e} m, v = {} m/s, {}",
            c.material.radius,
            c.velocity,
            describe_model(&c.model)
        ),
        monomers: [1, 1],
        velocity: c.velocity,
        reference: reference.into(),
        e_reference: e_ref,
        v_out_reference: v_ref,
        max_tensile_force_reference: f_ref,
        drift_unit: "E_break".into(),
        phases: c.phases,
        default_dt,
        default_dt_rule: rule,
        default_dt_rung: (c.dt_max / default_dt).log2(),
        order,
        rungs,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// The collision of an aggregate case at a time step.
pub fn aggregate_collision_of(c: &AggregateCase, dt: f64) -> Result<AggregateCollision> {
    let gen = |seed: u64| {
        aggregate::generate(&Spec {
            kind: Kind::Lattice {
                packing: c.packing,
                filling: c.filling,
            },
            size: Size::Monomers(c.monomers),
            seed,
            geometry: Geometry::equilibrium(&c.material),
        })
        .map_err(Error::from)
    };
    let (a, b) = (gen(c.seed)?, gen(c.seed + 1)?);
    let rot = |which: u64| SeededRng::new(c.orientation_seed.wrapping_mul(2) + which).rotation();
    Ok(AggregateCollision {
        material: c.material,
        model: c.model,
        projectile: a.positions,
        target: b.positions,
        orientation_projectile: rot(0),
        orientation_target: rot(1),
        velocity: c.velocity,
        impact_parameter: c.impact_parameter,
        dt,
        gap: c.gap,
        time_cap: c.time_cap,
        hold_steps: ((c.hold_time / dt).ceil() as u64).max(10),
        settle_time: c.settle_time,
        thresholds: OutcomeThresholds::default(),
        record_every: 0,
        parallel: false,
        dump: None,
        order: crate::engine::system::ParticleOrder::Input,
    })
}

/// Run the aggregate ladders (time steps, then skins at dt_max).
pub fn run_aggregate(c: &AggregateCase, progress: &mut dyn FnMut(&str)) -> Result<CaseReport> {
    let start = Instant::now();
    let mut base = aggregate_collision_of(c, c.dt_max)?;
    let monomers = [base.projectile.len(), base.target.len()];
    let mut runs = vec![];
    for k in 0..=c.halvings {
        base.dt = c.dt_max * 0.5f64.powi(k as i32);
        base.hold_steps = ((c.hold_time / base.dt).ceil() as u64).max(10);
        let r = aggregate_collision::run_with_skin(&base, None)?;
        progress(&format!(
            "accuracy aggregate: rung {k}/{}, dt = {:.3e} s, {} steps, {:.1} s, {} e = {:.6}",
            c.halvings, base.dt, r.steps, r.wall_time_s, r.outcome, r.e
        ));
        runs.push(("dt", k as usize, r));
    }
    base.dt = c.dt_max;
    base.hold_steps = ((c.hold_time / base.dt).ceil() as u64).max(10);
    for (k, &s) in c.skins.iter().enumerate() {
        let r = aggregate_collision::run_with_skin(&base, Some(s))?;
        progress(&format!(
            "accuracy aggregate: skin {s:.2e} m at dt = {:.3e} s, {} steps, {} builds, {:.1} s",
            base.dt, r.steps, r.neighbor_builds, r.wall_time_s
        ));
        runs.push(("skin", k, r));
    }
    let finest = &runs[c.halvings as usize].2;
    let (e_ref, ev_ref, f_ref) = (finest.e, finest.e_v, finest.max_tensile_force);
    let (e0, f0) = (runs[0].2.e, runs[0].2.max_tensile_force);
    let change = |e: f64, f: f64| {
        let de = if e.is_nan() && e0.is_nan() {
            0.0
        } else {
            (e - e0).abs()
        };
        let df = ((f - f0) / f0).abs();
        if de.is_nan() || df.is_nan() {
            f64::NAN
        } else {
            de.max(df)
        }
    };
    let rel = |x: f64, r: f64| ((x - r) / r).abs();
    let rungs: Vec<Rung> = runs
        .iter()
        .map(|(knob, k, r)| Rung {
            rung: *k,
            knob: knob.to_string(),
            dt: r.dt,
            skin: r.skin,
            steps: r.steps,
            wall_s: r.wall_time_s,
            wall_per_step_s: r.wall_time_s / r.steps.max(1) as f64,
            outcome: r.outcome.clone(),
            e: r.e,
            e_error: (r.e - e_ref).abs(),
            v_out: r.e_v * r.v_in,
            v_out_error: rel(r.e_v, ev_ref),
            max_tensile_force: r.max_tensile_force,
            max_tensile_force_error: rel(r.max_tensile_force, f_ref),
            drift: r.energy_drift.final_drift,
            neighbor_builds: r.neighbor_builds,
            change_vs_default_skin: (*knob == "skin").then(|| change(r.e, r.max_tensile_force)),
        })
        .collect();
    let by_period = aggregate_default_dt(&c.material, &c.model);
    let default_dt = aggregate_collision::default_dt(&c.material, &c.model, c.velocity);
    let limit = ResolvedModel::single(c.material, c.model).step_limit();
    let monomer_rule = collide::default_dt(&c.material, &c.model, c.velocity);
    let rule = format!(
        "collide --projectile/--target: min({AGGREGATE_DT_PERIOD_FRACTION} × fastest period {:.4e} s = {by_period:.3e} s, {} × δ_c/v) = {default_dt:.3e} s (stable limit {:.3e} s: {}); the monomer rule of collide would give {monomer_rule:.3e} s (rung {:.2})",
        limit.period,
        aggregate_collision::DT_PER_CRITICAL_OVERLAP,
        limit.dt,
        limit.reason,
        (c.dt_max / monomer_rule).log2()
    );
    let order = orders(&rungs, true);
    Ok(CaseReport {
        case: "aggregate".into(),
        description: format!(
            "lattice aggregates ({}, filling {}) {} + {} monomers, v = {} m/s, b = {} m, {}",
            c.packing.name(),
            c.filling.map_or("1 (full)".to_string(), |f| f.to_string()),
            monomers[0],
            monomers[1],
            c.velocity,
            c.impact_parameter,
            describe_model(&c.model)
        ),
        monomers,
        velocity: c.velocity,
        reference: "finest rung".into(),
        e_reference: e_ref,
        v_out_reference: ev_ref * c.velocity,
        max_tensile_force_reference: f_ref,
        drift_unit: "K0".into(),
        phases: 1,
        default_dt,
        default_dt_rule: rule,
        default_dt_rung: (c.dt_max / default_dt).log2(),
        order,
        rungs,
        wall_time_s: start.elapsed().as_secs_f64(),
    })
}

/// Run every case of a spec.
pub fn run(spec: &AccuracySpec, progress: &mut dyn FnMut(&str)) -> Result<AccuracyReport> {
    Ok(AccuracyReport {
        source: spec.source.display().to_string(),
        pair: spec
            .pair
            .as_ref()
            .map(|c| run_pair(c, progress))
            .transpose()?,
        aggregate: spec
            .aggregate
            .as_ref()
            .map(|c| run_aggregate(c, progress))
            .transpose()?,
    })
}

// ---------------------------------------------------------------------------------------------
// output

fn opt(x: Option<f64>) -> String {
    x.map_or("n/a".into(), |v| format!("{v:.3}"))
}

fn where_default(r: &CaseReport) -> String {
    let k = r.default_dt_rung;
    let n = r.rungs.iter().filter(|x| x.knob == "dt").count();
    if (k - k.round()).abs() < 1e-6 && k.round() >= 0.0 && (k.round() as usize) < n {
        format!("rung {}", k.round() as usize)
    } else if k < 0.0 {
        format!("above the ladder (k = {k:.2})")
    } else if k > (n - 1) as f64 {
        format!("below the ladder (k = {k:.2})")
    } else {
        format!("between rungs {} and {} (k = {k:.2})", k.floor(), k.ceil())
    }
}

/// Text table of one case.
pub fn case_table(r: &CaseReport) -> String {
    let mut s = format!("{}: {}\n", r.case, r.description);
    s.push_str(&format!(
        "reference: {} (e = {:.6}, v_out = {:.6e} m/s, F_max = {:.6e} N); drift in {}{}\n",
        r.reference,
        r.e_reference,
        r.v_out_reference,
        r.max_tensile_force_reference,
        r.drift_unit,
        if r.phases > 1 {
            format!(
                "; errors and drift are RMS over {} break phases, steps and wall per collision",
                r.phases
            )
        } else {
            String::new()
        }
    ));
    s.push_str(&format!(
        "{:>4} {:>4} {:>10} {:>9} {:>8} {:>8} {:>7} {:>9} {:>14} {:>9} {:>10}\n",
        "rung",
        "knob",
        "dt (s)",
        "skin (m)",
        "steps",
        "wall (s)",
        "µs/step",
        "|Δe|",
        "|Δv_out|/v_out",
        "|ΔF|/F",
        "drift"
    ));
    for x in &r.rungs {
        s.push_str(&format!(
            "{:>4} {:>4} {:>10.3e} {:>9.2e} {:>8} {:>8.2e} {:>7.2} {:>9.2e} {:>14.2e} {:>9.2e} {:>10.2e}{}\n",
            x.rung,
            x.knob,
            x.dt,
            x.skin,
            x.steps,
            x.wall_s,
            x.wall_per_step_s * 1e6,
            x.e_error,
            x.v_out_error,
            x.max_tensile_force_error,
            x.drift,
            match (x.knob.as_str(), x.outcome.as_str()) {
                (_, "bounce") => String::new(),
                (_, o) => format!("  {o}"),
            }
        ));
    }
    s.push_str(&format!(
        "observed order in dt: e {}, v_out {}, F_max {}, drift {}\n",
        opt(r.order.e),
        opt(r.order.v_out),
        opt(r.order.max_tensile_force),
        opt(r.order.drift)
    ));
    let skin_rungs: Vec<&Rung> = r.rungs.iter().filter(|x| x.knob == "skin").collect();
    if !skin_rungs.is_empty() {
        let worst = skin_rungs
            .iter()
            .filter_map(|x| x.change_vs_default_skin)
            .fold(0.0, |a: f64, b| {
                if a.is_nan() || b.is_nan() {
                    f64::NAN
                } else {
                    a.max(b)
                }
            });
        s.push_str(&format!(
            "skin ladder at dt = {:.3e} s: largest change of e and F_max/F_max against the default skin {:.3e} m: {worst:.2e}\n",
            r.rungs[0].dt, r.rungs[0].skin
        ));
    }
    s.push_str(&format!(
        "default dt: {}; it sits at {} of this ladder\n",
        r.default_dt_rule,
        where_default(r)
    ));
    s
}

/// Text of the whole report.
pub fn report_text(r: &AccuracyReport) -> String {
    let mut s = format!("accuracy spec: {}\n", r.source);
    for c in [&r.pair, &r.aggregate].into_iter().flatten() {
        s.push('\n');
        s.push_str(&case_table(c));
    }
    s
}

/// Log-log plot of the errors of a case against the wall time per collision.
pub fn plot(r: &CaseReport) -> Plot {
    let dt: Vec<&Rung> = r.rungs.iter().filter(|x| x.knob == "dt").collect();
    let line = |name: &str, color: usize, style: Style, f: &dyn Fn(&Rung) -> f64| Series {
        name: name.into(),
        points: dt.iter().map(|x| (x.wall_s, f(x), 0.0)).collect(),
        style,
        color: COLORS[color],
    };
    let mut series = vec![
        line("|Δe|", 0, Style::Line, &|x| x.e_error),
        line("|Δv_out|/v_out", 1, Style::Dashed, &|x| x.v_out_error),
        line("|ΔF|/F", 2, Style::Line, &|x| x.max_tensile_force_error),
        line("|drift|", 3, Style::Dashed, &|x| x.drift.abs()),
    ];
    let k = r.default_dt_rung;
    if let Some(d) = dt.iter().find(|x| (x.rung as f64 - k).abs() < 1e-6) {
        series.push(Series {
            name: "|Δe| at collide's dt".into(),
            points: vec![(d.wall_s, d.e_error, 0.0)],
            style: Style::Points,
            color: COLORS[4],
        });
    }
    let skins: Vec<(f64, f64, f64)> = r
        .rungs
        .iter()
        .filter(|x| x.knob == "skin")
        .map(|x| (x.wall_s, x.e_error, 0.0))
        .collect();
    if !skins.is_empty() {
        series.push(Series {
            name: "|Δe|, skin ladder".into(),
            points: skins,
            style: Style::Points,
            color: COLORS[5],
        });
    }
    Plot {
        title: format!(
            "{}: error against cost (reference: {})",
            r.case, r.reference
        ),
        x_label: "wall time per collision (s)".into(),
        y_label: "error".into(),
        x_log: true,
        y_log: true,
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observed_order_of_power_laws() {
        let pts: Vec<(f64, f64)> = (0..6)
            .map(|k| {
                let dt = 1e-11 * 0.5f64.powi(k);
                (dt, 3.0 * dt * 1e10)
            })
            .collect();
        assert!((observed_order(&pts).unwrap() - 1.0).abs() < 1e-12);
        let sq: Vec<(f64, f64)> = pts.iter().map(|&(dt, e)| (dt, e * e)).collect();
        assert!((observed_order(&sq).unwrap() - 2.0).abs() < 1e-12);
        // zero and NaN errors are left out; fewer than two points give no order
        let mut with_zero = pts.clone();
        with_zero.push((1e-14, 0.0));
        with_zero.push((1e-15, f64::NAN));
        assert!((observed_order(&with_zero).unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(observed_order(&pts[..1]), None);
    }

    #[test]
    fn closed_form_only_for_undamped_jkr() {
        let m = Material::SILICA;
        let jkr = ContactModel::jkr(crate::contact::Detach::Force);
        let (e, f_c, vs) = pair_closed_form(&m, &jkr, 0.1).unwrap();
        assert!((vs - 0.077344).abs() < 1e-6);
        assert!((e - (1.0 - (vs / 0.1f64).powi(2)).sqrt()).abs() < 1e-15);
        assert!((f_c - 3.0 * std::f64::consts::PI * 0.02 * 3e-7).abs() < 1e-20);
        let wada = crate::preset::seizinger_silicate().model();
        assert!(pair_closed_form(&m, &wada, 0.3).is_none());
    }
}
