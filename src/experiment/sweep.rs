//! e(v) sweeps: samples × orientations × velocities of aggregate collisions (physics.md §9).
//!
//! Every run is keyed by (sample, orientation, velocity index) and independent, so a sweep can
//! be resumed (`--resume`: rows already in the log are skipped; a row is appended with one write
//! and an fsync, and a torn last line from a killed process is dropped), sharded
//! (`--shard I/N` runs every run whose canonical index ≡ I mod N) and merged (`sweep merge`).
//! The final `runs.csv` is always written in canonical order, so a merged sharded sweep is
//! byte-identical to an unsharded one.

use crate::aggregate::{self, Geometry, Kind, Packing, Size, Spec};
use crate::contact::ContactModel;
use crate::error::{Error, Result};
use crate::experiment::aggregate_collision::{self, AggregateCollision, ChannelSample};
use crate::experiment::fit::{self, PowerLaw};
use crate::fragments::OutcomeThresholds;
use crate::material::Material;
use crate::output::svg::{Plot, Series, Style, COLORS};
use crate::output::{write_atomic, write_csv, write_json};
use crate::scene::{join, material_and_model_of, Ctx};
use nalgebra::UnitQuaternion;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;
use toml::{Table, Value};

/// The built-in demo spec (`dustmd sweep` without a spec file).
pub const DEMO_SPEC: &str = include_str!("../../reference_inputs/sweeps/demo.toml");

/// The aggregates of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct AggregateSpec {
    pub kind: Kind,
    pub size: Size,
    /// Independent samples (aggregate pairs).
    pub samples: usize,
    /// Sample k uses generator seed `seed + 2k` (projectile) and `seed + 2k + 1` (target).
    pub seed: u64,
}

/// A validated sweep specification.
#[derive(Debug, Clone)]
pub struct SweepSpec {
    pub source: PathBuf,
    /// The spec text (copied into the output directory).
    pub text: String,
    pub material: Material,
    pub model: ContactModel,
    pub aggregates: AggregateSpec,
    pub velocities: Vec<f64>,
    /// Random orientations per sample, each kept for the whole velocity sequence.
    pub orientations: usize,
    pub orientation_seed: u64,
    pub impact_parameter: f64,
    pub dt: f64,
    pub gap: f64,
    pub time_cap: f64,
    pub settle_time: f64,
    pub hold_steps: u64,
    pub record_every: u64,
    pub windows: Vec<(f64, f64)>,
    pub thresholds: OutcomeThresholds,
}

/// One run of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunKey {
    pub sample: usize,
    pub orientation: usize,
    pub velocity: usize,
}

impl RunKey {
    /// Text form `s{sample}-o{orientation}-v{velocity index}`.
    pub fn name(&self) -> String {
        format!("s{}-o{}-v{}", self.sample, self.orientation, self.velocity)
    }
}

/// One row of runs.csv.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct RunRow {
    pub key: String,
    pub sample: usize,
    pub orientation: usize,
    pub velocity_index: usize,
    pub velocity: f64,
    pub outcome: String,
    pub e: f64,
    pub e_v: f64,
    pub v_eff: f64,
    pub n_projectile: usize,
    pub n_target: usize,
    pub largest_fragment: usize,
    pub second_fragment: usize,
    pub fragments: usize,
    pub steps: u64,
    pub time: f64,
    pub stopped_by: String,
    pub dissipated_hysteresis: f64,
    pub dissipated_damping: f64,
    pub dissipated_sliding: f64,
    pub dissipated_rolling: f64,
    pub dissipated_twisting: f64,
    pub dissipated_stiffness_change: f64,
    pub initial_kinetic_energy: f64,
    /// The `energy_drift` object of the run ([`crate::experiment::run::EnergyDrift`], in K0),
    /// flattened to columns.
    pub energy_drift_max_abs: f64,
    pub energy_drift_final: f64,
    pub energy_drift_slope: f64,
    pub energy_drift_fluctuation: f64,
    pub energy_drift_unit: String,
    pub energy_drift_energy_scale: f64,
    pub energy_drift_threshold: f64,
    pub energy_drift_exceeded: bool,
}

/// One row of summary.csv (per velocity).
#[derive(Debug, Clone, Serialize)]
pub struct SummaryRow {
    pub velocity: f64,
    pub runs: usize,
    pub bounces: usize,
    pub sticks: usize,
    pub fragmentation_one: usize,
    pub fragmentation_both: usize,
    /// Mean e over bounces (NaN if none).
    pub e_mean: f64,
    /// 2σ error of the mean of e.
    pub e_err2: f64,
    pub e_v_mean: f64,
    pub e_v_err2: f64,
}

fn uint(c: &Ctx, p: &str, t: &Table, key: &str, default: Option<u64>) -> Result<u64> {
    match t.get(key) {
        None => default.ok_or_else(|| c.value_err(&join(p, key), "missing", "an integer >= 1")),
        Some(Value::Integer(n)) if *n >= 1 => Ok(*n as u64),
        Some(v) => Err(c.value_err(
            &join(p, key),
            format!("{v} is not a positive integer"),
            "an integer >= 1",
        )),
    }
}

fn req_f64(
    c: &Ctx,
    p: &str,
    t: &Table,
    key: &str,
    ok: fn(f64) -> bool,
    valid: &str,
    default: Option<f64>,
) -> Result<f64> {
    match c.f64_in(p, t, key, ok, valid)? {
        Some(v) => Ok(v),
        None => default.ok_or_else(|| c.value_err(&join(p, key), "missing", valid)),
    }
}

impl SweepSpec {
    /// Read and validate a sweep spec file.
    pub fn from_file(path: &Path) -> Result<SweepSpec> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_str(&text, path)
    }

    /// Parse and validate spec text.
    pub fn from_str(text: &str, file: &Path) -> Result<SweepSpec> {
        let doc: Table = crate::scene::parse_toml(text, file)?;
        let c = Ctx { file };
        c.known(
            "",
            &doc,
            &[
                "version",
                "preset",
                "material",
                "model",
                "aggregate",
                "collision",
                "fit",
            ],
        )?;
        match doc.get("version") {
            Some(Value::Integer(1)) => {}
            _ => return Err(c.value_err("version", "missing or unsupported", "version = 1")),
        }
        let (material, model) = material_and_model_of(&doc, file)?;
        let pos = |x: f64| x > 0.0;
        let nonneg = |x: f64| x >= 0.0;
        let a = c
            .table("", &doc, "aggregate")?
            .ok_or_else(|| c.value_err("aggregate", "missing", "an [aggregate] table"))?;
        let p = "aggregate";
        c.known(
            p,
            a,
            &[
                "generator",
                "packing",
                "monomers",
                "diameter",
                "filling",
                "samples",
                "seed",
            ],
        )?;
        let generator = c.str_opt(p, a, "generator")?.unwrap_or("lattice");
        let filling = c.f64_in(p, a, "filling", pos, "0 < filling <= 0.74")?;
        let kind = match generator {
            "lattice" => Kind::Lattice {
                packing: match c.str_opt(p, a, "packing")?.unwrap_or("hcp") {
                    "hcp" => Packing::Hcp,
                    "fcc" => Packing::Fcc,
                    o => {
                        return Err(c.value_err(
                            "aggregate.packing",
                            format!("unknown packing `{o}`"),
                            "\"hcp\" or \"fcc\"",
                        ))
                    }
                },
                filling,
            },
            "bpca" => Kind::Bpca,
            "bcca" => Kind::Bcca,
            "bam1" => Kind::Bam1,
            "bam2" => Kind::Bam2,
            o => {
                return Err(c.value_err(
                    "aggregate.generator",
                    format!("unknown generator `{o}`"),
                    "lattice, bpca, bcca, bam1, bam2",
                ))
            }
        };
        if filling.is_some() && !matches!(kind, Kind::Lattice { .. }) {
            return Err(c.value_err(
                "aggregate.filling",
                "only for generator = \"lattice\"",
                "remove it",
            ));
        }
        let size = match (a.get("monomers"), c.f64_in(p, a, "diameter", pos, "> 0 m")?) {
            (Some(_), None) => Size::Monomers(uint(&c, p, a, "monomers", None)? as usize),
            (None, Some(d)) => Size::Diameter(d),
            _ => {
                return Err(c.value_err(
                    "aggregate",
                    "give exactly one of `monomers` and `diameter`",
                    "monomers = N or diameter = D (m)",
                ))
            }
        };
        let aggregates = AggregateSpec {
            kind,
            size,
            samples: uint(&c, p, a, "samples", Some(1))? as usize,
            seed: uint(&c, p, a, "seed", Some(1))?,
        };
        let col = c
            .table("", &doc, "collision")?
            .ok_or_else(|| c.value_err("collision", "missing", "a [collision] table"))?;
        let p = "collision";
        c.known(
            p,
            col,
            &[
                "velocities",
                "orientations",
                "orientation_seed",
                "impact_parameter",
                "dt",
                "gap",
                "time_cap",
                "settle_time",
                "hold_steps",
                "record_every",
            ],
        )?;
        let velocities = match col.get("velocities") {
            Some(Value::Array(vs)) if !vs.is_empty() => {
                let mut out = vec![];
                for (k, v) in vs.iter().enumerate() {
                    let x = match v {
                        Value::Float(f) => *f,
                        Value::Integer(i) => *i as f64,
                        _ => f64::NAN,
                    };
                    if !(x.is_finite() && x > 0.0) {
                        return Err(c.value_err(
                            &format!("collision.velocities[{k}]"),
                            format!("{v}"),
                            "a speed > 0 m/s",
                        ));
                    }
                    if let Err(valid) = material.check_speed(x) {
                        return Err(c.value_err(
                            &format!("collision.velocities[{k}]"),
                            format!("{x:e} m/s"),
                            valid,
                        ));
                    }
                    out.push(x);
                }
                out
            }
            _ => {
                return Err(c.value_err(
                    "collision.velocities",
                    "missing or empty",
                    "[v1, v2, ...] in m/s",
                ))
            }
        };
        let dt = req_f64(&c, p, col, "dt", pos, "a time step > 0 s", None)?;
        let mut windows = vec![];
        if let Some(f) = c.table("", &doc, "fit")? {
            c.known("fit", f, &["windows"])?;
            if let Some(Value::Array(ws)) = f.get("windows") {
                for (k, w) in ws.iter().enumerate() {
                    let pair = w.as_array().and_then(|a| {
                        let g =
                            |v: &Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
                        Some((g(a.first()?)?, g(a.get(1)?)?))
                    });
                    match pair {
                        Some((lo, hi)) if lo > 0.0 && hi > lo => windows.push((lo, hi)),
                        _ => {
                            return Err(c.value_err(
                                &format!("fit.windows[{k}]"),
                                "bad window",
                                "[v_min, v_max] with 0 < v_min < v_max (m/s)",
                            ))
                        }
                    }
                }
            }
        }
        Ok(SweepSpec {
            source: file.to_path_buf(),
            text: text.to_string(),
            material,
            model,
            aggregates,
            velocities,
            orientations: uint(&c, p, col, "orientations", Some(1))? as usize,
            orientation_seed: uint(&c, p, col, "orientation_seed", Some(7))?,
            impact_parameter: req_f64(&c, p, col, "impact_parameter", nonneg, ">= 0 m", Some(0.0))?,
            dt,
            gap: req_f64(&c, p, col, "gap", pos, "> 0 m", Some(1e-8))?,
            time_cap: req_f64(&c, p, col, "time_cap", pos, "> 0 s", Some(2e-5))?,
            settle_time: req_f64(&c, p, col, "settle_time", pos, "> 0 s", Some(2e-6))?,
            hold_steps: uint(&c, p, col, "hold_steps", Some(1000))?,
            record_every: uint(&c, p, col, "record_every", Some(200))?,
            windows,
            thresholds: OutcomeThresholds::default(),
        })
    }

    /// All runs in canonical order (sample, orientation, velocity).
    pub fn runs(&self) -> Vec<RunKey> {
        let mut out = vec![];
        for sample in 0..self.aggregates.samples {
            for orientation in 0..self.orientations {
                for velocity in 0..self.velocities.len() {
                    out.push(RunKey {
                        sample,
                        orientation,
                        velocity,
                    });
                }
            }
        }
        out
    }

    fn aggregate(&self, seed: u64) -> Result<aggregate::Aggregate> {
        let spec = Spec {
            kind: self.aggregates.kind,
            size: self.aggregates.size,
            seed,
            geometry: Geometry::equilibrium(&self.material),
        };
        aggregate::generate(&spec).map_err(Error::from)
    }

    /// Build the collision of one run (generates the sample's aggregates).
    pub fn collision(&self, key: &RunKey, parallel: bool) -> Result<AggregateCollision> {
        let s = self.aggregates.seed + 2 * key.sample as u64;
        let a = self.aggregate(s)?;
        let b = self.aggregate(s + 1)?;
        let rot = |which: u64| -> UnitQuaternion<f64> {
            let seed = self
                .orientation_seed
                .wrapping_mul(1_000_003)
                .wrapping_add(key.sample as u64 * 10_007 + key.orientation as u64 * 101 + which);
            aggregate::SeededRng::new(seed).rotation()
        };
        Ok(AggregateCollision {
            material: self.material,
            model: self.model,
            projectile: a.positions,
            target: b.positions,
            orientation_projectile: rot(0),
            orientation_target: rot(1),
            velocity: self.velocities[key.velocity],
            impact_parameter: self.impact_parameter,
            dt: self.dt,
            gap: self.gap,
            time_cap: self.time_cap,
            hold_steps: self.hold_steps,
            settle_time: self.settle_time,
            thresholds: self.thresholds,
            record_every: self.record_every,
            parallel,
            dump: None,
        })
    }
}

/// Options of a sweep run.
#[derive(Debug, Clone, Copy, Default)]
pub struct SweepOptions {
    /// (I, N): run only canonical indices ≡ I mod N.
    pub shard: Option<(usize, usize)>,
    /// Continue from an existing log in the output directory.
    pub resume: bool,
    /// Concurrent runs (each run single-threaded, so results do not depend on it).
    pub jobs: usize,
    /// Refuse a run whose energy drift exceeds the threshold: the sweep stops with an error
    /// and that run is not logged (the log keeps the complete rows before it).
    pub strict: bool,
}

const LOG: &str = "runs.log.csv";

fn read_log(path: &Path) -> Result<Vec<RunRow>> {
    if !path.exists() {
        return Ok(vec![]);
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    // drop a torn last line (process killed mid-write)
    let complete = match text.rfind('\n') {
        Some(k) => &text[..=k],
        None => "",
    };
    let mut rd = csv::Reader::from_reader(complete.as_bytes());
    let mut rows = vec![];
    for (k, r) in rd.deserialize().enumerate() {
        let row: RunRow = r.map_err(|e| Error::Output {
            path: path.to_path_buf(),
            message: format!("row {}: {e}", k + 1),
        })?;
        rows.push(row);
    }
    Ok(rows)
}

fn append_row(path: &Path, row: &RunRow, header: bool) -> Result<()> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(header)
        .from_writer(vec![]);
    w.serialize(row).map_err(|e| Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let bytes = w.into_inner().map_err(|e| Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    f.write_all(&bytes).map_err(|e| Error::io(path, e))?;
    f.sync_all().map_err(|e| Error::io(path, e))
}

fn row_of(key: &RunKey, r: &aggregate_collision::AggregateCollisionResult) -> RunRow {
    let d = r.dissipated;
    RunRow {
        key: key.name(),
        sample: key.sample,
        orientation: key.orientation,
        velocity_index: key.velocity,
        velocity: r.v_in,
        outcome: r.outcome.clone(),
        e: r.e,
        e_v: r.e_v,
        v_eff: r.v_eff,
        n_projectile: r.n_projectile,
        n_target: r.n_target,
        largest_fragment: r.fragment_sizes.first().cloned().unwrap_or(0),
        second_fragment: r.fragment_sizes.get(1).cloned().unwrap_or(0),
        fragments: r.fragment_sizes.len(),
        steps: r.steps,
        time: r.time,
        stopped_by: r.stopped_by.clone(),
        dissipated_hysteresis: d.hysteresis,
        dissipated_damping: d.damping,
        dissipated_sliding: d.sliding,
        dissipated_rolling: d.rolling,
        dissipated_twisting: d.twisting,
        dissipated_stiffness_change: d.stiffness_change,
        initial_kinetic_energy: r.initial_kinetic_energy,
        energy_drift_max_abs: r.energy_drift.max_abs,
        energy_drift_final: r.energy_drift.final_drift,
        energy_drift_slope: r.energy_drift.slope,
        energy_drift_fluctuation: r.energy_drift.fluctuation,
        energy_drift_unit: r.energy_drift.unit.to_string(),
        energy_drift_energy_scale: r.energy_drift.energy_scale,
        energy_drift_threshold: r.energy_drift.threshold,
        energy_drift_exceeded: r.energy_drift.exceeded,
    }
}

fn progress(done: usize, total: usize, start: Instant, last: &str) {
    let el = start.elapsed().as_secs_f64();
    let eta = if done > 0 {
        el / done as f64 * (total - done) as f64
    } else {
        f64::NAN
    };
    let mut err = std::io::stderr();
    if err.is_terminal() {
        let width = 30;
        let fill = width * done / total.max(1);
        let _ = write!(
            err,
            "\r[{}{}] {done}/{total}  {el:.0} s elapsed, ETA {eta:.0} s  {last:<40}",
            "#".repeat(fill),
            ".".repeat(width - fill)
        );
        if done == total {
            let _ = writeln!(err);
        }
    } else {
        let _ = writeln!(
            err,
            "sweep: {done}/{total} runs, {el:.0} s elapsed, ETA {eta:.0} s ({last})"
        );
    }
}

/// Run (or resume) a sweep into `out`. Returns the rows of this shard, canonical order.
pub fn run(spec: &SweepSpec, out: &Path, opts: &SweepOptions) -> Result<Vec<RunRow>> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let log = out.join(LOG);
    if log.exists() && !opts.resume {
        return Err(Error::param(
            "--resume",
            format!("{} already holds a sweep log", out.display()),
            "pass --resume to continue it, or choose an empty --out",
        ));
    }
    let spec_copy = out.join("spec.toml");
    if spec_copy.exists() {
        let old = std::fs::read_to_string(&spec_copy).map_err(|e| Error::io(&spec_copy, e))?;
        if old != spec.text {
            return Err(Error::param(
                "--resume",
                format!("{} was written by a different spec", out.display()),
                "the same spec file as the interrupted sweep",
            ));
        }
    } else {
        write_atomic(&spec_copy, spec.text.as_bytes())?;
    }
    let done = read_log(&log)?;
    // rewrite the log without a torn tail so that appends start on a fresh line
    if log.exists() {
        let mut w = csv::Writer::from_writer(vec![]);
        for r in &done {
            w.serialize(r).map_err(|e| Error::Output {
                path: log.clone(),
                message: e.to_string(),
            })?;
        }
        let bytes = w.into_inner().map_err(|e| Error::Output {
            path: log.clone(),
            message: e.to_string(),
        })?;
        write_atomic(&log, &bytes)?;
    }
    let done_keys: std::collections::HashSet<String> = done.iter().map(|r| r.key.clone()).collect();
    let mine: Vec<RunKey> = spec
        .runs()
        .into_iter()
        .enumerate()
        .filter(|(k, _)| opts.shard.is_none_or(|(i, n)| k % n == i))
        .map(|(_, r)| r)
        .collect();
    let todo: Vec<RunKey> = mine
        .iter()
        .filter(|k| !done_keys.contains(&k.name()))
        .cloned()
        .collect();
    let total = mine.len();
    let counter = Mutex::new((total - todo.len(), !log.exists()));
    let start = Instant::now();
    let channels_dir = out.join("channels");
    std::fs::create_dir_all(&channels_dir).map_err(|e| Error::io(&channels_dir, e))?;
    let run_one = |key: &RunKey| -> Result<()> {
        let c = spec.collision(key, false)?;
        let r = aggregate_collision::run_checked(&c, None, opts.strict).map_err(|e| match e {
            Error::EnergyDrift {
                max_abs,
                unit,
                threshold,
                ..
            } => Error::EnergyDrift {
                what: format!("sweep run {}", key.name()),
                max_abs,
                unit,
                threshold,
            },
            e => e,
        })?;
        if let Some(w) = r.energy_drift.warning(&format!("sweep run {}", key.name())) {
            eprintln!("{w}");
        }
        write_csv(
            &channels_dir.join(format!("{}.csv", key.name())),
            &r.channels,
        )?;
        let row = row_of(key, &r);
        let mut g = counter.lock().expect("progress lock");
        append_row(&log, &row, g.1)?;
        g.1 = false;
        g.0 += 1;
        progress(
            g.0,
            total,
            start,
            &format!("{} {} e={:.3}", key.name(), row.outcome, row.e),
        );
        Ok(())
    };
    let jobs = opts.jobs.max(1);
    if jobs > 1 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| Error::param("jobs", e.to_string(), ">= 1"))?;
        pool.install(|| {
            use rayon::prelude::*;
            todo.par_iter().map(run_one).collect::<Result<Vec<()>>>()
        })?;
    } else {
        for k in &todo {
            run_one(k)?;
        }
    }
    let all = read_log(&log)?;
    finish(spec, out, all, opts.shard.is_none())
}

/// Sort rows canonically, write runs.csv and (for a complete sweep) summary, fits and plots.
pub fn finish(
    spec: &SweepSpec,
    out: &Path,
    rows: Vec<RunRow>,
    complete: bool,
) -> Result<Vec<RunRow>> {
    let mut by_key: BTreeMap<(usize, usize, usize), RunRow> = BTreeMap::new();
    for r in rows {
        by_key.insert((r.sample, r.orientation, r.velocity_index), r);
    }
    let rows: Vec<RunRow> = by_key.into_values().collect();
    write_csv(&out.join("runs.csv"), &rows)?;
    if complete {
        let summary = summarise(spec, &rows);
        write_csv(&out.join("summary.csv"), &summary)?;
        let fits = fits(spec, &summary);
        write_json(&out.join("fits.json"), &fits)?;
        write_atomic(
            &out.join("e_v.svg"),
            plot_e(&summary, &fits).to_svg().as_bytes(),
        )?;
        write_atomic(
            &out.join("outcomes.svg"),
            plot_outcomes(&summary).to_svg().as_bytes(),
        )?;
        if let Some(r) = rows.iter().find(|r| r.outcome == "bounce").or(rows.first()) {
            let path = out.join("channels").join(format!("{}.csv", r.key));
            if path.exists() {
                let samples = read_channels(&path)?;
                write_atomic(
                    &out.join("channels.svg"),
                    plot_channels(&r.key, &samples).to_svg().as_bytes(),
                )?;
            }
        }
    }
    Ok(rows)
}

fn read_channels(path: &Path) -> Result<Vec<(f64, [f64; 6])>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let mut out = vec![];
    for r in rd.records() {
        let r = r.map_err(|e| Error::Output {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let g = |k: usize| {
            r.get(k)
                .and_then(|s| s.parse::<f64>().ok())
                .unwrap_or(f64::NAN)
        };
        out.push((g(0), [g(2), g(3), g(4), g(5), g(6), g(7)]));
    }
    Ok(out)
}

/// Per-velocity summary.
pub fn summarise(spec: &SweepSpec, rows: &[RunRow]) -> Vec<SummaryRow> {
    let mut out = vec![];
    for (vi, &v) in spec.velocities.iter().enumerate() {
        let rs: Vec<&RunRow> = rows.iter().filter(|r| r.velocity_index == vi).collect();
        let count = |o: &str| rs.iter().filter(|r| r.outcome == o).count();
        let stats = |f: fn(&RunRow) -> f64| -> (f64, f64) {
            let xs: Vec<f64> = rs
                .iter()
                .filter(|r| r.outcome == "bounce")
                .map(|r| f(r))
                .filter(|x| x.is_finite())
                .collect();
            let n = xs.len() as f64;
            if xs.is_empty() {
                return (f64::NAN, f64::NAN);
            }
            let m = xs.iter().sum::<f64>() / n;
            let var = if xs.len() > 1 {
                xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)
            } else {
                f64::NAN
            };
            (m, 2.0 * (var / n).sqrt())
        };
        let (e_mean, e_err2) = stats(|r| r.e);
        let (e_v_mean, e_v_err2) = stats(|r| r.e_v);
        out.push(SummaryRow {
            velocity: v,
            runs: rs.len(),
            bounces: count("bounce"),
            sticks: count("stick"),
            fragmentation_one: count("fragmentation_one"),
            fragmentation_both: count("fragmentation_both"),
            e_mean,
            e_err2,
            e_v_mean,
            e_v_err2,
        });
    }
    out
}

/// Power-law fits of the mean e in each window (σ = half the 2σ error of the mean).
pub fn fits(spec: &SweepSpec, summary: &[SummaryRow]) -> Vec<PowerLaw> {
    let pts: Vec<(f64, f64, f64)> = summary
        .iter()
        .map(|s| (s.velocity, s.e_mean, 0.5 * s.e_err2))
        .collect();
    spec.windows
        .iter()
        .filter_map(|&(lo, hi)| fit::power_law(&pts, lo, hi))
        .collect()
}

fn plot_e(summary: &[SummaryRow], fits: &[PowerLaw]) -> Plot {
    let mut series = vec![
        Series {
            name: "e (with rotation)".into(),
            points: summary
                .iter()
                .map(|s| (s.velocity, s.e_mean, s.e_err2))
                .collect(),
            style: Style::Points,
            color: COLORS[0],
        },
        Series {
            name: "e_v".into(),
            points: summary
                .iter()
                .map(|s| (s.velocity * 1.03, s.e_v_mean, s.e_v_err2))
                .collect(),
            style: Style::Points,
            color: COLORS[2],
        },
    ];
    for (k, f) in fits.iter().enumerate() {
        let pts = (0..=20).map(|i| {
            let v = f.v_min * (f.v_max / f.v_min).powf(i as f64 / 20.0);
            (v, f.a * v.powf(f.b), 0.0)
        });
        series.push(Series {
            name: format!("e = {:.3} v^({:.3}±{:.3})", f.a, f.b, f.b_err),
            points: pts.collect(),
            style: Style::Line,
            color: COLORS[1 + 2 * k % 6],
        });
    }
    Plot {
        title: "coefficient of restitution (mean ± 2σ of the mean, bounces)".into(),
        x_label: "impact speed v (m/s)".into(),
        y_label: "e".into(),
        x_log: true,
        y_log: true,
        series,
    }
}

fn plot_outcomes(summary: &[SummaryRow]) -> Plot {
    let frac = |f: fn(&SummaryRow) -> usize| -> Vec<(f64, f64, f64)> {
        summary
            .iter()
            .map(|s| (s.velocity, f(s) as f64 / s.runs.max(1) as f64, 0.0))
            .collect()
    };
    Plot {
        title: "outcome fractions".into(),
        x_label: "impact speed v (m/s)".into(),
        y_label: "fraction of runs".into(),
        x_log: true,
        y_log: false,
        series: vec![
            Series {
                name: "stick".into(),
                points: frac(|s| s.sticks),
                style: Style::Line,
                color: COLORS[0],
            },
            Series {
                name: "bounce".into(),
                points: frac(|s| s.bounces),
                style: Style::Line,
                color: COLORS[1],
            },
            Series {
                name: "fragm. (one)".into(),
                points: frac(|s| s.fragmentation_one),
                style: Style::Dashed,
                color: COLORS[2],
            },
            Series {
                name: "fragm. (both)".into(),
                points: frac(|s| s.fragmentation_both),
                style: Style::Dashed,
                color: COLORS[3],
            },
        ],
    }
}

fn plot_channels(key: &str, samples: &[(f64, [f64; 6])]) -> Plot {
    let names = [
        "hysteresis",
        "damping",
        "sliding",
        "rolling",
        "twisting",
        "stiffness change",
    ];
    let series = names
        .iter()
        .enumerate()
        .filter(|(k, _)| samples.iter().any(|s| s.1[*k] != 0.0))
        .map(|(k, n)| Series {
            name: n.to_string(),
            points: samples.iter().map(|s| (s.0 * 1e6, s.1[k], 0.0)).collect(),
            style: Style::Line,
            color: COLORS[k],
        })
        .collect();
    Plot {
        title: format!("energy dissipated per channel, run {key}"),
        x_label: "time (µs)".into(),
        y_label: "dissipated energy (J)".into(),
        x_log: false,
        y_log: false,
        series,
    }
}

/// Merge shard directories into `out` (identical to an unsharded run of the same spec).
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Vec<RunRow>> {
    let first = dirs.first().ok_or_else(|| {
        Error::param(
            "DIR",
            "no directories",
            "one or more sweep output directories",
        )
    })?;
    let spec_path = first.join("spec.toml");
    let spec = SweepSpec::from_file(&spec_path)?;
    let mut rows = vec![];
    for d in dirs {
        let p = d.join("spec.toml");
        let text = std::fs::read_to_string(&p).map_err(|e| Error::io(&p, e))?;
        if text != spec.text {
            return Err(Error::param(
                "DIR",
                format!(
                    "{} holds a different spec than {}",
                    d.display(),
                    first.display()
                ),
                "shards of one sweep",
            ));
        }
        rows.extend(read_log(&d.join(LOG))?);
        let ch = d.join("channels");
        if ch.is_dir() {
            let dst = out.join("channels");
            std::fs::create_dir_all(&dst).map_err(|e| Error::io(&dst, e))?;
            for e in std::fs::read_dir(&ch)
                .map_err(|e| Error::io(&ch, e))?
                .flatten()
            {
                let bytes = std::fs::read(e.path()).map_err(|er| Error::io(e.path(), er))?;
                write_atomic(&dst.join(e.file_name()), &bytes)?;
            }
        }
    }
    let n_runs = spec.runs().len();
    let mut keys: Vec<&str> = rows.iter().map(|r| r.key.as_str()).collect();
    keys.sort();
    keys.dedup();
    if keys.len() != n_runs {
        return Err(Error::param(
            "DIR",
            format!("the shards hold {} of the {n_runs} runs", keys.len()),
            "all shards, each finished",
        ));
    }
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    write_atomic(&out.join("spec.toml"), spec.text.as_bytes())?;
    finish(&spec, out, rows, true)
}

/// Text table of a summary.
pub fn summary_table(summary: &[SummaryRow], fits: &[PowerLaw]) -> String {
    let mut s = format!(
        "{:>10} {:>5} {:>6} {:>6} {:>6} {:>6} {:>8} {:>8} {:>8}\n",
        "v (m/s)", "runs", "stick", "bounce", "frag1", "frag2", "e", "±2σ", "e_v"
    );
    for r in summary {
        s.push_str(&format!(
            "{:>10.4} {:>5} {:>6} {:>6} {:>6} {:>6} {:>8.4} {:>8.4} {:>8.4}\n",
            r.velocity,
            r.runs,
            r.sticks,
            r.bounces,
            r.fragmentation_one,
            r.fragmentation_both,
            r.e_mean,
            r.e_err2,
            r.e_v_mean
        ));
    }
    for f in fits {
        s.push_str(&format!("fit {:.3}–{:.3} m/s: e = ({:.4} ± {:.4}) v^({:.4} ± {:.4}), {} points, reduced χ² {:.2}\n", f.v_min, f.v_max, f.a, f.a_err, f.b, f.b_err, f.points, f.reduced_chi2));
    }
    s
}

/// The channel samples type re-exported for callers.
pub type Channels = Vec<ChannelSample>;

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 13 item 4: a sweep speed above 0.1 × the sound speed is refused at parse time,
    /// before anything is written to --out.
    #[test]
    fn spec_refuses_speeds_above_the_physical_bound() {
        let text = DEMO_SPEC.replace(
            "velocities = [0.02, 0.05, 0.1, 0.2, 0.35, 0.5]",
            "velocities = [0.02, 3e8]",
        );
        assert_ne!(text, DEMO_SPEC);
        let m = match SweepSpec::from_str(&text, Path::new("fast.toml")) {
            Ok(_) => panic!("3e8 m/s must be refused"),
            Err(e) => e.to_string(),
        };
        for part in [
            "fast.toml",
            "`collision.velocities[1]`",
            "3e8 m/s",
            "|v| <= 4.5141e2 m/s",
        ] {
            assert!(m.contains(part), "`{part}` missing from: {m}");
        }
    }
}
