//! e(v) sweeps: samples × orientations × velocities of aggregate collisions (physics.md §9).
//!
//! Every run is keyed by (sample, orientation, velocity index) and independent, so a sweep can
//! be resumed (`--resume`: rows already in the log are skipped; a row is appended with one write
//! and an fsync, and a torn last line from a killed process is dropped; a log without a complete
//! header holds no run), sharded (`--shard I/N` runs every run whose canonical index ≡ I mod N)
//! and merged (`sweep merge`). Resume and merge check every logged row against the spec (its run
//! exists, once, in this shard) and refuse, naming the log line, rather than drop or invent a run;
//! nothing is written to the output directory before every check has passed.
//! The final `runs.csv` is always written in canonical order, so a merged sharded sweep is
//! byte-identical to an unsharded one.

use crate::aggregate::{self, Geometry, Kind, Packing, Size, Spec};
use crate::channel::{Channel, Dissipation};
use crate::contact::ContactModel;
use crate::engine::simulation::{Backend, RunOptions, Simulation};
use crate::engine::system::ParticleOrder;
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
use std::io::Write;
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
    /// Time cap after first contact (s); `None` (`"auto"`, the default): derived per run from
    /// the bodies' size and the speed ([`aggregate_collision::stop_times`]).
    pub time_cap: Option<f64>,
    /// Settle time (s); `None` (`"auto"`, the default): derived likewise.
    pub settle_time: Option<f64>,
    pub hold_steps: u64,
    pub record_every: u64,
    /// How each run numbers its monomers (`[collision] order`, default `input`).
    pub order: ParticleOrder,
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
#[derive(Debug, Clone, Default, Deserialize, PartialEq)]
pub struct RunRow {
    pub key: String,
    pub sample: usize,
    pub orientation: usize,
    pub velocity_index: usize,
    pub velocity: f64,
    pub outcome: String,
    /// Translational restitution |V1 − V2|/v of the two largest fragments (bounces; the study's
    /// observable, Schräpler et al. 2012).
    pub e_v: f64,
    /// Restitution with the fragments' rotation ½LᵀI⁻¹L (bounces).
    pub e: f64,
    pub v_eff: f64,
    pub n_projectile: usize,
    pub n_target: usize,
    pub largest_fragment: usize,
    pub second_fragment: usize,
    pub fragments: usize,
    pub steps: u64,
    pub time: f64,
    pub stopped_by: String,
    /// Time cap and settle time of this run (s).
    pub time_cap: f64,
    pub settle_time: f64,
    /// Contacts between the two bodies made and broken, the most alive at once, and the time
    /// from the first made to the last broken (s).
    pub inter_body_made: u64,
    pub inter_body_broken: u64,
    pub inter_body_peak: usize,
    pub contact_duration: f64,
    /// Dissipated over the run, per channel (J): columns `dissipated_<channel>`.
    #[serde(flatten)]
    pub dissipated: DissipatedColumns,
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

impl Serialize for RunRow {
    /// Flat (the CSV writer takes no nested structs): the fields in order, the channels as
    /// their [`Channel::column`]s.
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("RunRow", 32 + Channel::COUNT)?;
        s.serialize_field("key", &self.key)?;
        s.serialize_field("sample", &self.sample)?;
        s.serialize_field("orientation", &self.orientation)?;
        s.serialize_field("velocity_index", &self.velocity_index)?;
        s.serialize_field("velocity", &self.velocity)?;
        s.serialize_field("outcome", &self.outcome)?;
        s.serialize_field("e_v", &self.e_v)?;
        s.serialize_field("e", &self.e)?;
        s.serialize_field("v_eff", &self.v_eff)?;
        s.serialize_field("n_projectile", &self.n_projectile)?;
        s.serialize_field("n_target", &self.n_target)?;
        s.serialize_field("largest_fragment", &self.largest_fragment)?;
        s.serialize_field("second_fragment", &self.second_fragment)?;
        s.serialize_field("fragments", &self.fragments)?;
        s.serialize_field("steps", &self.steps)?;
        s.serialize_field("time", &self.time)?;
        s.serialize_field("stopped_by", &self.stopped_by)?;
        s.serialize_field("time_cap", &self.time_cap)?;
        s.serialize_field("settle_time", &self.settle_time)?;
        s.serialize_field("inter_body_made", &self.inter_body_made)?;
        s.serialize_field("inter_body_broken", &self.inter_body_broken)?;
        s.serialize_field("inter_body_peak", &self.inter_body_peak)?;
        s.serialize_field("contact_duration", &self.contact_duration)?;
        self.dissipated.0.serialize_columns(&mut s)?;
        s.serialize_field("initial_kinetic_energy", &self.initial_kinetic_energy)?;
        s.serialize_field("energy_drift_max_abs", &self.energy_drift_max_abs)?;
        s.serialize_field("energy_drift_final", &self.energy_drift_final)?;
        s.serialize_field("energy_drift_slope", &self.energy_drift_slope)?;
        s.serialize_field("energy_drift_fluctuation", &self.energy_drift_fluctuation)?;
        s.serialize_field("energy_drift_unit", &self.energy_drift_unit)?;
        s.serialize_field("energy_drift_energy_scale", &self.energy_drift_energy_scale)?;
        s.serialize_field("energy_drift_threshold", &self.energy_drift_threshold)?;
        s.serialize_field("energy_drift_exceeded", &self.energy_drift_exceeded)?;
        s.end()
    }
}

/// The channel columns of a [`RunRow`] (`dissipated_<channel>`, [`Channel::column`]), read from
/// the flattened row.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DissipatedColumns(pub Dissipation);

impl<'de> Deserialize<'de> for DissipatedColumns {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Columns;
        impl<'de> serde::de::Visitor<'de> for Columns {
            type Value = DissipatedColumns;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("the dissipated_<channel> columns")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                let mut d = Dissipation::ZERO;
                let mut seen = [false; Channel::COUNT];
                while let Some(key) = map.next_key::<String>()? {
                    match Channel::from_key(&key).filter(|c| c.column() == key) {
                        Some(c) => {
                            d[c] = map.next_value()?;
                            seen[c.index()] = true;
                        }
                        None => {
                            map.next_value::<serde::de::IgnoredAny>()?;
                        }
                    }
                }
                if let Some(c) = Channel::ALL.into_iter().find(|c| !seen[c.index()]) {
                    return Err(serde::de::Error::missing_field(c.column()));
                }
                Ok(DissipatedColumns(d))
            }
        }
        d.deserialize_map(Columns)
    }
}

/// Power-law windows of the reference study's fits (Schräpler et al. 2012, MD section), m/s:
/// the default of a spec without `[fit] windows`.
pub const DEFAULT_WINDOWS: [(f64, f64); 2] = [(0.01, 0.07), (0.05, 0.33)];

/// One row of summary.csv (per velocity).
#[derive(Debug, Clone, Serialize)]
pub struct SummaryRow {
    pub velocity: f64,
    pub runs: usize,
    pub bounces: usize,
    pub sticks: usize,
    pub fragmentation_one: usize,
    pub fragmentation_both: usize,
    /// Runs whose bodies never touched (off-axis): no e.
    pub misses: usize,
    /// Mean e_v over bounces (NaN if none) and its 2σ error of the mean: the fitted observable.
    pub e_v_mean: f64,
    pub e_v_err2: f64,
    /// Mean e with rotation over bounces and its 2σ error of the mean.
    pub e_mean: f64,
    pub e_err2: f64,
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

/// A time (s) > 0, or `"auto"` (also when absent) for a derived value: `None`.
fn auto_f64(c: &Ctx, p: &str, t: &Table, key: &str) -> Result<Option<f64>> {
    if let Some(Value::String(v)) = t.get(key) {
        return if v == "auto" {
            Ok(None)
        } else {
            Err(c.value_err(&join(p, key), format!("`{v}`"), "\"auto\" or a time > 0 s"))
        };
    }
    c.f64_in(p, t, key, |x| x > 0.0, "\"auto\" or a time > 0 s")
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
        Self::parse_text(text, file).map_err(|e| e.located(text, file))
    }

    fn parse_text(text: &str, file: &Path) -> Result<SweepSpec> {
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
                "order",
            ],
        )?;
        let order = match col.get("order") {
            None => ParticleOrder::Input,
            Some(v) => v
                .as_str()
                .and_then(ParticleOrder::parse)
                .ok_or_else(|| {
                    c.value_err(
                        "collision.order",
                        format!("{v}"),
                        "\"input\" (as generated) or \"morton\" (renumbered along a Morton curve: faster at large N, other round-off)",
                    )
                })?,
        };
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
        let fit_table = c.table("", &doc, "fit")?;
        if fit_table.is_none_or(|f| f.get("windows").is_none()) {
            windows.extend_from_slice(&DEFAULT_WINDOWS);
        }
        if let Some(f) = fit_table {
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
            time_cap: auto_f64(&c, p, col, "time_cap")?,
            settle_time: auto_f64(&c, p, col, "settle_time")?,
            hold_steps: uint(&c, p, col, "hold_steps", Some(1000))?,
            record_every: uint(&c, p, col, "record_every", Some(200))?,
            order,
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

    /// The canonical index of a run (its position in [`SweepSpec::runs`]).
    pub fn index(&self, key: &RunKey) -> usize {
        (key.sample * self.orientations + key.orientation) * self.velocities.len() + key.velocity
    }

    /// Check that the spec's runs can start, before anything is written: the aggregates of every
    /// sample generate, and at every velocity the collision of sample 0 (orientation 0) builds
    /// and passes the start checks of [`Simulation::new`] (stable time step, no overlap).
    /// Errors name the spec file and the run.
    pub fn check(&self) -> Result<()> {
        let at = |what: String, e: Error| Error::SceneParse {
            file: self.source.clone(),
            message: format!("{what} cannot start: {e}"),
        };
        for k in 0..self.aggregates.samples {
            let s = self.aggregates.seed + 2 * k as u64;
            for seed in [s, s + 1] {
                self.aggregate(seed)
                    .map_err(|e| at(format!("sample {k} (aggregate seed {seed})"), e))?;
            }
        }
        let first = RunKey {
            sample: 0,
            orientation: 0,
            velocity: 0,
        };
        let base = self.collision(&first, false)?;
        for (velocity, &v) in self.velocities.iter().enumerate() {
            let key = RunKey { velocity, ..first };
            let what = || format!("run {} (v = {v} m/s)", key.name());
            let c = AggregateCollision {
                velocity: v,
                ..base.clone()
            };
            let sys = aggregate_collision::build(&c).map_err(|e| at(what(), e))?;
            let opts = RunOptions::new(c.dt, Backend::Serial);
            Simulation::new(sys, opts).map_err(|e| at(what(), e))?;
        }
        Ok(())
    }

    /// Where a logged row belongs: its canonical index, or why it belongs to no run of this spec.
    fn locate(&self, row: &RunRow) -> std::result::Result<usize, String> {
        let key = RunKey {
            sample: row.sample,
            orientation: row.orientation,
            velocity: row.velocity_index,
        };
        if row.key != key.name() {
            return Err(format!(
                "key `{}` does not match its sample, orientation and velocity_index columns ({})",
                row.key,
                key.name()
            ));
        }
        let nv = self.velocities.len();
        if key.sample >= self.aggregates.samples
            || key.orientation >= self.orientations
            || key.velocity >= nv
        {
            return Err(format!(
                "run `{}` is not in the spec (valid: sample < {}, orientation < {}, velocity index < {nv})",
                row.key, self.aggregates.samples, self.orientations
            ));
        }
        let v = self.velocities[key.velocity];
        if row.velocity.to_bits() != v.to_bits() {
            return Err(format!(
                "run `{}` was made at {} m/s, but velocity {} of the spec is {v} m/s",
                row.key, row.velocity, key.velocity
            ));
        }
        Ok(self.index(&key))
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
        let velocity = self.velocities[key.velocity];
        let derived = aggregate_collision::stop_times(
            &self.material,
            &self.model,
            &a.positions,
            &b.positions,
            velocity,
        );
        Ok(AggregateCollision {
            material: self.material,
            model: self.model,
            projectile: a.positions,
            target: b.positions,
            orientation_projectile: rot(0),
            orientation_target: rot(1),
            velocity,
            impact_parameter: self.impact_parameter,
            dt: self.dt,
            gap: self.gap,
            time_cap: self.time_cap.unwrap_or(derived.time_cap),
            hold_steps: self.hold_steps,
            settle_time: self.settle_time.unwrap_or(derived.settle_time),
            thresholds: self.thresholds,
            record_every: self.record_every,
            parallel,
            dump: None,
            order: self.order,
        })
    }
}

/// What a sweep costs on this machine, from a short timed probe (`dustmd sweep --estimate`).
#[derive(Debug, Clone, Serialize)]
pub struct Estimate {
    pub runs: usize,
    /// Monomers of the two bodies of the probed run (sample 0).
    pub monomers: usize,
    /// Probe: steps of run s0-o0 at the middle speed, their wall time (s) and the rate.
    pub probe_steps: u64,
    pub probe_wall_s: f64,
    pub monomer_steps_per_s: f64,
    /// Steps over all runs: each at least its approach + hold, at most approach + time cap.
    pub steps_min: u64,
    pub steps_max: u64,
    pub monomer_steps_min: f64,
    pub monomer_steps_max: f64,
    /// Wall time (s) on one core and with `jobs` concurrent runs (each single-threaded).
    pub wall_s_min: f64,
    pub wall_s_max: f64,
    pub jobs: usize,
    pub wall_s_min_jobs: f64,
    pub wall_s_max_jobs: f64,
    /// Sample 0's stop times per velocity: (v m/s, time cap s, settle time s).
    pub stop_times: Vec<(f64, f64, f64)>,
}

/// Time `probe_steps` steps of one run of `spec` and extrapolate to the whole sweep with
/// `jobs` runs at once (the probe runs alone: concurrent runs on shared cores are slower).
pub fn estimate(spec: &SweepSpec, probe_steps: u64, jobs: usize) -> Result<Estimate> {
    let jobs = jobs.max(1);
    let mid = spec.velocities.len() / 2;
    let probe = spec.collision(
        &RunKey {
            sample: 0,
            orientation: 0,
            velocity: mid,
        },
        false,
    )?;
    let sys = aggregate_collision::build(&probe)?;
    let monomers = sys.particles.len();
    let mut sim = crate::engine::simulation::Simulation::new(
        sys,
        crate::engine::simulation::RunOptions::new(probe.dt, Backend::Serial),
    )?;
    let start = std::time::Instant::now();
    sim.advance(probe_steps)?;
    let probe_wall_s = start.elapsed().as_secs_f64();
    let rate = (monomers as f64 * probe_steps as f64) / probe_wall_s.max(1e-9);
    // the step bounds depend on the sample (body size) and the speed, not on the orientation:
    // one pair of aggregates per sample
    let (mut steps_min, mut steps_max) = (0u64, 0u64);
    let mut stop_times = vec![];
    let runs = spec.runs().len();
    let samples = spec
        .runs()
        .iter()
        .map(|k| k.sample)
        .max()
        .map_or(0, |m| m + 1);
    for sample in 0..samples {
        let base = spec.collision(
            &RunKey {
                sample,
                orientation: 0,
                velocity: 0,
            },
            false,
        )?;
        for &v in &spec.velocities {
            let derived = aggregate_collision::stop_times(
                &base.material,
                &base.model,
                &base.projectile,
                &base.target,
                v,
            );
            let settle = spec.settle_time.unwrap_or(derived.settle_time);
            let c = AggregateCollision {
                velocity: v,
                settle_time: settle,
                time_cap: spec.time_cap.unwrap_or(derived.time_cap),
                projectile: vec![],
                target: vec![],
                ..base.clone()
            };
            let (approach, cap) = aggregate_collision::step_bounds(&c);
            if sample == 0 {
                stop_times.push((v, c.time_cap, c.settle_time));
            }
            steps_min += spec.orientations as u64 * (approach + c.hold_steps);
            steps_max += spec.orientations as u64 * cap;
        }
    }
    let (ms_min, ms_max) = (
        monomers as f64 * steps_min as f64,
        monomers as f64 * steps_max as f64,
    );
    let waves = runs.div_ceil(jobs) as f64 / runs.max(1) as f64;
    Ok(Estimate {
        runs,
        monomers,
        probe_steps,
        probe_wall_s,
        monomer_steps_per_s: rate,
        steps_min,
        steps_max,
        monomer_steps_min: ms_min,
        monomer_steps_max: ms_max,
        wall_s_min: ms_min / rate,
        wall_s_max: ms_max / rate,
        jobs,
        wall_s_min_jobs: ms_min / rate * waves,
        wall_s_max_jobs: ms_max / rate * waves,
        stop_times,
    })
}

/// The estimate as text.
pub fn estimate_text(e: &Estimate) -> String {
    let h = |s: f64| s / 3600.0;
    let stops: Vec<String> = e
        .stop_times
        .iter()
        .map(|(v, cap, settle)| format!("{v} m/s: cap {cap:.3e} s, settle {settle:.3e} s"))
        .collect();
    format!(
        "runs                 {}\n\
         monomers per run     {} (sample 0)\n\
         probe                {} steps in {:.2} s: {:.3e} monomer-steps/s on one core\n\
         steps                {} .. {} (each run: approach + hold .. approach + time cap)\n\
         monomer-steps        {:.3e} .. {:.3e}\n\
         wall time, 1 core    {:.2} .. {:.2} h\n\
         wall time, {} jobs    {:.2} .. {:.2} h (runs in waves of {}; concurrent runs share memory bandwidth)\n\
         stop times (s0)      {}\n",
        e.runs,
        e.monomers,
        e.probe_steps,
        e.probe_wall_s,
        e.monomer_steps_per_s,
        e.steps_min,
        e.steps_max,
        e.monomer_steps_min,
        e.monomer_steps_max,
        h(e.wall_s_min),
        h(e.wall_s_max),
        e.jobs,
        h(e.wall_s_min_jobs),
        h(e.wall_s_max_jobs),
        e.jobs,
        stops.join("; ")
    )
}

/// Options of a sweep run.
#[derive(Debug, Clone, Default)]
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
    /// Run only these run keys (e.g. `s0-o1-v3`) first, into the same log: a later run
    /// without it (`--resume`) does the rest. Each must be a run of the spec (and of the shard).
    pub only: Option<Vec<String>>,
    /// Checkpoint each run in flight to `<out>/checkpoints/<key>.bin` when this much wall time
    /// (s) has passed since its start or its last checkpoint (`None`: never). A resumed sweep
    /// continues a run from its checkpoint, with the bits of the uninterrupted run; the file
    /// goes once the run's row is in the log.
    pub checkpoint_every_s: Option<f64>,
}

/// Directory of the checkpoints of runs in flight, in a sweep's output directory.
pub const CHECKPOINTS: &str = "checkpoints";

pub(crate) const LOG: &str = "runs.log.csv";
/// Wall time of each finished run, beside the log (not in runs.csv: it depends on the machine
/// and its load, the log's columns do not).
pub(crate) const TIMING: &str = "timing.csv";

/// One line of timing.csv: the wall time a finished run took on the machine that ran it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunTiming {
    pub key: String,
    /// Wall time of the run, aggregate generation included (s).
    pub wall_s: f64,
    pub steps: u64,
    /// Monomers of the run (both bodies).
    pub monomers: usize,
}

/// The header line of runs.log.csv, newline included, exactly as the CSV writer emits it.
fn log_header() -> Vec<u8> {
    // serde exposes the field names only through a serialised row
    let mut w = csv::Writer::from_writer(vec![]);
    w.serialize(RunRow::default())
        .expect("a RunRow serialises to CSV");
    let bytes = w.into_inner().expect("an in-memory CSV writer flushes");
    let end = bytes.iter().position(|&b| b == b'\n').map_or(0, |k| k + 1);
    bytes[..end].to_vec()
}

/// The rows of a sweep log, each with its line number (the header is line 1).
///
/// A torn last line (process killed mid-write) is dropped. A log without a complete header line
/// (0 bytes, or cut inside the header) holds no run: the header is only ever written together with
/// the first row, or alone by the atomic rewrite of [`run`]. Rows without a header line above
/// them (as earlier builds appended to such a log) are read as rows. A line that is not
/// a row is an error naming the line.
pub(crate) fn read_log(path: &Path) -> Result<Vec<(u64, RunRow)>> {
    if !path.exists() {
        return Ok(vec![]);
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let complete = match text.rfind('\n') {
        Some(k) => &text[..=k],
        None => "",
    };
    if complete.is_empty() {
        return Ok(vec![]);
    }
    let bad = |message: String| Error::Output {
        path: path.to_path_buf(),
        message,
    };
    let header = log_header();
    let headed = complete.as_bytes().starts_with(&header);
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(headed)
        .from_reader(complete.as_bytes());
    let names = csv::ReaderBuilder::new()
        .from_reader(header.as_slice())
        .headers()
        .map_err(|e| bad(e.to_string()))?
        .clone();
    let mut rows = vec![];
    for r in rd.records() {
        let r = r.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            bad(format!(
                "line {line}: {e}; remove the line to run that run again"
            ))
        })?;
        let line = r.position().map_or(0, |p| p.line());
        let row: RunRow = r.deserialize(Some(&names)).map_err(|e| {
            bad(match line {
                1 => format!(
                    "line 1 is neither the header of a sweep log (`{}`) nor a run ({e}); move the file away to start the sweep afresh",
                    String::from_utf8_lossy(&header).trim_end()
                ),
                _ => format!("line {line}: {e}; remove the line to run that run again"),
            })
        })?;
        rows.push((line, row));
    }
    Ok(rows)
}

/// The runs of a log checked against the spec (and the shard being resumed): every row names a
/// run of the spec (key consistent with its columns, velocity as in the spec), of this shard, and
/// no run is logged twice. Errors name the log, the line and the key.
pub(crate) fn check_log(
    spec: &SweepSpec,
    path: &Path,
    logged: Vec<(u64, RunRow)>,
    shard: Option<(usize, usize)>,
) -> Result<Vec<RunRow>> {
    let mut seen: BTreeMap<String, u64> = BTreeMap::new();
    let mut rows = vec![];
    for (line, row) in logged {
        let bad = |message: String| Error::Output {
            path: path.to_path_buf(),
            message: format!("line {line}: {message}"),
        };
        let index = spec.locate(&row).map_err(|m| {
            bad(format!(
                "{m}; resume with the spec that wrote this log, or remove the line"
            ))
        })?;
        if let Some((i, n)) = shard {
            if index % n != i {
                return Err(bad(format!(
                    "run `{}` belongs to shard {}/{n}, not to this --shard {i}/{n}; resume with the --shard of the interrupted sweep",
                    row.key,
                    index % n
                )));
            }
        }
        if let Some(first) = seen.insert(row.key.clone(), line) {
            return Err(bad(format!(
                "run `{}` is logged twice (first on line {first}); remove one of the two lines",
                row.key
            )));
        }
        rows.push(row);
    }
    Ok(rows)
}

/// The log text of `rows`: header, then one line per row.
fn log_bytes(path: &Path, rows: &[RunRow]) -> Result<Vec<u8>> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(log_header());
    for r in rows {
        w.serialize(r).map_err(|e| Error::Output {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    }
    w.into_inner().map_err(|e| Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

fn append_row<T: Serialize>(path: &Path, row: &T, header: bool) -> Result<()> {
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
    RunRow {
        key: key.name(),
        sample: key.sample,
        orientation: key.orientation,
        velocity_index: key.velocity,
        velocity: r.v_in,
        outcome: r.outcome.clone(),
        e_v: r.e_v,
        e: r.e,
        v_eff: r.v_eff,
        n_projectile: r.n_projectile,
        n_target: r.n_target,
        largest_fragment: r.fragment_sizes.first().cloned().unwrap_or(0),
        second_fragment: r.fragment_sizes.get(1).cloned().unwrap_or(0),
        fragments: r.fragment_sizes.len(),
        steps: r.steps,
        time: r.time,
        stopped_by: r.stopped_by.clone(),
        time_cap: r.time_cap,
        settle_time: r.settle_time,
        inter_body_made: r.inter_body_made,
        inter_body_broken: r.inter_body_broken,
        inter_body_peak: r.inter_body_peak,
        contact_duration: r.contact_duration,
        dissipated: DissipatedColumns(r.dissipated),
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

/// Estimated seconds left: the mean time of the runs finished by this invocation (`here`, in
/// `elapsed` seconds) times the runs still to do. Runs taken over from the log by `--resume`
/// took no time here, so they must not enter the mean.
fn eta(elapsed: f64, here: usize, remaining: usize) -> f64 {
    if here > 0 {
        elapsed / here as f64 * remaining as f64
    } else {
        f64::NAN
    }
}

/// What a running sweep reports (the CLI prints it; the library does not).
#[derive(Debug, Clone, Copy)]
pub enum SweepReport<'a> {
    /// A run finished: `done` of `total` runs, `here` of them by this invocation, `elapsed_s`
    /// seconds since the start, `last` the run's key, outcome and e.
    Progress {
        done: usize,
        here: usize,
        total: usize,
        elapsed_s: f64,
        last: &'a str,
    },
    /// A run's energy budget drifted beyond the threshold (not refused: no `--strict`).
    Warning(&'a str),
}

impl SweepReport<'_> {
    /// The text to write to a terminal (`terminal`: a bar rewritten in place, newline at the
    /// end) or a log (one line, newline included).
    pub fn text(&self, terminal: bool) -> String {
        match *self {
            SweepReport::Warning(w) => format!("{w}\n"),
            SweepReport::Progress {
                done,
                here,
                total,
                elapsed_s: el,
                last,
            } => {
                let eta = eta(el, here, total - done);
                if terminal {
                    let width = 30;
                    let fill = width * done / total.max(1);
                    format!(
                        "\r[{}{}] {done}/{total}  {el:.0} s elapsed, ETA {eta:.0} s  {last:<40}{}",
                        "#".repeat(fill),
                        ".".repeat(width - fill),
                        if done == total { "\n" } else { "" }
                    )
                } else {
                    format!(
                        "sweep: {done}/{total} runs, {el:.0} s elapsed, ETA {eta:.0} s ({last})\n"
                    )
                }
            }
        }
    }
}

/// Run (or resume) a sweep into `out`. Returns the rows of this shard, canonical order.
///
/// Everything that can be checked is checked before anything is written to `out`: the options,
/// the spec ([`SweepSpec::check`]), that an existing log is resumed with the spec that wrote it
/// (a log without `spec.toml` next to it is refused) and that every logged row is a run of this
/// spec and shard.
pub fn run(
    spec: &SweepSpec,
    out: &Path,
    opts: &SweepOptions,
    report: &(dyn Fn(&SweepReport<'_>) + Sync),
) -> Result<Vec<RunRow>> {
    if opts.jobs == 0 {
        return Err(Error::param(
            "--jobs",
            "0 concurrent runs",
            "an integer >= 1",
        ));
    }
    if let Some((i, n)) = opts.shard {
        if n == 0 || i >= n {
            return Err(Error::param(
                "--shard",
                format!("{i}/{n}"),
                "I/N with N >= 1 and 0 <= I < N",
            ));
        }
    }
    spec.check()?;
    let log = out.join(LOG);
    if log.exists() && !opts.resume {
        return Err(Error::param(
            "--resume",
            format!("{} already holds a sweep log", out.display()),
            "pass --resume to continue it, or choose an empty --out",
        ));
    }
    let in_flight = in_flight_checkpoints(out)?;
    if !in_flight.is_empty() && !opts.resume {
        return Err(Error::param(
            "--resume",
            format!(
                "{} holds checkpoints of runs in flight ({})",
                out.join(CHECKPOINTS).display(),
                in_flight.join(", ")
            ),
            "pass --resume to continue them, or choose an empty --out",
        ));
    }
    let spec_copy = out.join("spec.toml");
    let have_spec = spec_copy.exists();
    if have_spec {
        let old = std::fs::read_to_string(&spec_copy).map_err(|e| Error::io(&spec_copy, e))?;
        if old != spec.text {
            return Err(Error::param(
                "--resume",
                format!("{} was written by a different spec", out.display()),
                "the same spec file as the interrupted sweep",
            ));
        }
    } else if log.exists() {
        // the spec is written before the first row, so this log's spec is unknown: its rows
        // could be summarised under the wrong velocities
        return Err(Error::param(
            "--resume",
            format!(
                "{} exists but {} does not, so the logged runs cannot be matched to a spec",
                log.display(),
                spec_copy.display()
            ),
            format!(
                "copy the spec file of the interrupted sweep to {} and resume, or choose an empty --out",
                spec_copy.display()
            ),
        ));
    }
    let done = check_log(spec, &log, read_log(&log)?, opts.shard)?;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    if !have_spec {
        write_atomic(&spec_copy, spec.text.as_bytes())?;
    }
    // rewrite the log (header and whole rows: no torn tail, no missing header) so that appends
    // start on a fresh line of a complete file
    if log.exists() {
        write_atomic(&log, &log_bytes(&log, &done)?)?;
    }
    let done_keys: std::collections::HashSet<String> = done.iter().map(|r| r.key.clone()).collect();
    let mut mine: Vec<RunKey> = spec
        .runs()
        .into_iter()
        .enumerate()
        .filter(|(k, _)| opts.shard.is_none_or(|(i, n)| k % n == i))
        .map(|(_, r)| r)
        .collect();
    if let Some(only) = &opts.only {
        for key in only {
            if !mine.iter().any(|k| k.name() == *key) {
                return Err(Error::param(
                    "--only",
                    format!("`{key}` is not a run of this spec{}", match opts.shard {
                        Some((i, n)) => format!(" in shard {i}/{n}"),
                        None => String::new(),
                    }),
                    format!(
                        "run keys s<sample>-o<orientation>-v<velocity index>, e.g. s0-o0-v0, with sample < {}, orientation < {}, velocity index < {}",
                        spec.aggregates.samples,
                        spec.orientations,
                        spec.velocities.len()
                    ),
                ));
            }
        }
        mine.retain(|k| only.contains(&k.name()));
    }
    let todo: Vec<RunKey> = mine
        .iter()
        .filter(|k| !done_keys.contains(&k.name()))
        .cloned()
        .collect();
    let total = mine.len();
    // (runs done, of which by this invocation, the log still needs its header)
    let counter = Mutex::new((total - todo.len(), 0usize, !log.exists()));
    let start = Instant::now();
    let channels_dir = out.join("channels");
    std::fs::create_dir_all(&channels_dir).map_err(|e| Error::io(&channels_dir, e))?;
    let timing = out.join(TIMING);
    let checkpoints_dir = out.join(CHECKPOINTS);
    if let Some(s) = opts.checkpoint_every_s {
        if !(s.is_finite() && s > 0.0) {
            return Err(Error::param(
                "--checkpoint-every",
                format!("{s} s"),
                "a wall time > 0 s between checkpoints of a run",
            ));
        }
        std::fs::create_dir_all(&checkpoints_dir).map_err(|e| Error::io(&checkpoints_dir, e))?;
    }
    // a run logged after its last checkpoint was written leaves the checkpoint behind
    for key in &done_keys {
        let stale = checkpoints_dir.join(format!("{key}.bin"));
        if stale.exists() {
            std::fs::remove_file(&stale).map_err(|e| Error::io(&stale, e))?;
        }
    }
    let run_one = |key: &RunKey| -> Result<()> {
        let began = Instant::now();
        let c = spec.collision(key, false)?;
        let generation_s = began.elapsed().as_secs_f64();
        let monomers = c.projectile.len() + c.target.len();
        let ck = opts
            .checkpoint_every_s
            .map(|s| aggregate_collision::CollisionCheckpoint {
                path: checkpoints_dir.join(format!("{}.bin", key.name())),
                every: aggregate_collision::CheckpointEvery::Seconds(s),
            });
        let r = aggregate_collision::run_resumable(&c, None, opts.strict, &mut |_| {}, ck.as_ref())
            .map_err(|e| match e {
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
            report(&SweepReport::Warning(&w));
        }
        write_csv(
            &channels_dir.join(format!("{}.csv", key.name())),
            &r.channels,
        )?;
        let row = row_of(key, &r);
        let mut g = counter.lock().expect("progress lock");
        append_row(&log, &row, g.2)?;
        g.2 = false;
        if let Some(ck) = &ck {
            if ck.path.exists() {
                std::fs::remove_file(&ck.path).map_err(|e| Error::io(&ck.path, e))?;
            }
        }
        let t = RunTiming {
            key: row.key.clone(),
            // generation and the time before the last checkpoint included
            wall_s: generation_s + r.wall_time_s,
            steps: row.steps,
            monomers,
        };
        append_row(&timing, &t, !timing.exists())?;
        g.0 += 1;
        g.1 += 1;
        report(&SweepReport::Progress {
            done: g.0,
            here: g.1,
            total,
            elapsed_s: start.elapsed().as_secs_f64(),
            last: &format!("{} {} e={:.3}", key.name(), row.outcome, row.e),
        });
        Ok(())
    };
    let jobs = opts.jobs;
    if jobs > 1 {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(jobs)
            .build()
            .map_err(|e| Error::param("--jobs", e.to_string(), ">= 1"))?;
        pool.install(|| {
            use rayon::prelude::*;
            todo.par_iter().map(run_one).collect::<Result<Vec<()>>>()
        })?;
    } else {
        for k in &todo {
            run_one(k)?;
        }
    }
    let all = check_log(spec, &log, read_log(&log)?, opts.shard)?;
    let complete = opts.shard.is_none() && all.len() == spec.runs().len();
    finish(spec, out, all, complete)
}

/// Run keys with a checkpoint in `<out>/checkpoints/` (sorted).
pub fn in_flight_checkpoints(out: &Path) -> Result<Vec<String>> {
    let dir = out.join(CHECKPOINTS);
    if !dir.is_dir() {
        return Ok(vec![]);
    }
    let mut keys = vec![];
    for entry in std::fs::read_dir(&dir).map_err(|e| Error::io(&dir, e))? {
        let path = entry.map_err(|e| Error::io(&dir, e))?.path();
        if path.extension().is_some_and(|e| e == "bin") {
            if let Some(stem) = path.file_stem() {
                keys.push(stem.to_string_lossy().into_owned());
            }
        }
    }
    keys.sort();
    Ok(keys)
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
        #[derive(Serialize)]
        struct Fits<'a> {
            /// What was fitted: the mean translational restitution e_v per velocity.
            observable: &'static str,
            fits: &'a [PowerLaw],
        }
        write_json(
            &out.join("fits.json"),
            &Fits {
                observable: "e_v",
                fits: &fits,
            },
        )?;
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

fn read_channels(path: &Path) -> Result<Vec<(f64, [f64; Channel::COUNT])>> {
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
        out.push((g(0), Channel::ALL.map(|c| g(2 + c.index()))));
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
            misses: count("miss"),
            e_v_mean,
            e_v_err2,
            e_mean,
            e_err2,
        });
    }
    out
}

/// Power-law fits e_v = a v^b of the mean e_v in each window (σ = half the 2σ error of the
/// mean).
pub fn fits(spec: &SweepSpec, summary: &[SummaryRow]) -> Vec<PowerLaw> {
    let pts: Vec<(f64, f64, f64)> = summary
        .iter()
        .map(|s| (s.velocity, s.e_v_mean, 0.5 * s.e_v_err2))
        .collect();
    spec.windows
        .iter()
        .filter_map(|&(lo, hi)| fit::power_law(&pts, lo, hi))
        .collect()
}

fn plot_e(summary: &[SummaryRow], fits: &[PowerLaw]) -> Plot {
    let mut series = vec![
        Series {
            name: "e_v (translational)".into(),
            points: summary
                .iter()
                .map(|s| (s.velocity, s.e_v_mean, s.e_v_err2))
                .collect(),
            style: Style::Points,
            color: COLORS[0],
        },
        Series {
            name: "e (with rotation)".into(),
            points: summary
                .iter()
                .map(|s| (s.velocity * 1.03, s.e_mean, s.e_err2))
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
            name: format!("e_v = {:.3} v^({:.3}±{:.3})", f.a, f.b, f.b_err),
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
        series: [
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
            Series {
                name: "miss".into(),
                points: frac(|s| s.misses),
                style: Style::Dashed,
                color: COLORS[4],
            },
        ]
        .into_iter()
        // a head-on sweep has no misses: no empty line in its legend
        .filter(|s| s.name != "miss" || summary.iter().any(|r| r.misses > 0))
        .collect(),
    }
}

fn plot_channels(key: &str, samples: &[(f64, [f64; Channel::COUNT])]) -> Plot {
    let series = Channel::ALL
        .iter()
        .map(|c| (c.index(), c.label()))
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
///
/// All shards are checked before anything is written (so a failed merge leaves `out` as it
/// was): they hold one spec, every logged row is a run of it, no run is logged twice (within or
/// across shards) and together they hold every run. `out`, if it exists, must not belong to a
/// different sweep.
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
    // run key → (log, line) of the row that holds it
    let mut seen: BTreeMap<String, (PathBuf, u64)> = BTreeMap::new();
    let mut channels = vec![];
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
        let log = d.join(LOG);
        let logged = read_log(&log)?;
        for (line, row) in logged {
            let bad = |message: String| Error::Output {
                path: log.clone(),
                message: format!("line {line}: {message}"),
            };
            spec.locate(&row)
                .map_err(|m| bad(format!("{m}; remove the line or the shard")))?;
            if let Some((other, l)) = seen.get(&row.key) {
                return Err(bad(format!(
                    "run `{}` is also logged on line {l} of {}; give each shard once, and each run in one shard only",
                    row.key,
                    other.display()
                )));
            }
            seen.insert(row.key.clone(), (log.clone(), line));
            let ch = d.join("channels").join(format!("{}.csv", row.key));
            if ch.is_file() {
                channels.push(ch);
            }
            rows.push(row);
        }
    }
    let runs = spec.runs();
    let missing: Vec<String> = runs
        .iter()
        .map(RunKey::name)
        .filter(|k| !seen.contains_key(k))
        .collect();
    if !missing.is_empty() {
        let shown = missing
            .iter()
            .take(5)
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        let more = if missing.len() > 5 {
            format!(" and {} more", missing.len() - 5)
        } else {
            String::new()
        };
        return Err(Error::param(
            "DIR",
            format!(
                "the shards hold {} of the {} runs; missing: {shown}{more}",
                runs.len() - missing.len(),
                runs.len()
            ),
            "all shards, each finished",
        ));
    }
    let out_spec = out.join("spec.toml");
    if out_spec.exists() {
        let old = std::fs::read_to_string(&out_spec).map_err(|e| Error::io(&out_spec, e))?;
        if old != spec.text {
            return Err(Error::param(
                "--out",
                format!("{} holds a sweep of a different spec", out.display()),
                "an empty or new directory, or one of this sweep",
            ));
        }
    }
    // the shards' timing lines, header once (a torn last line of a shard is left out)
    let mut timing = String::new();
    for d in dirs {
        let t = d.join(TIMING);
        if let Ok(text) = std::fs::read_to_string(&t) {
            let complete = text.rfind('\n').map_or("", |k| &text[..=k]);
            for (k, line) in complete.lines().enumerate() {
                if k > 0 || timing.is_empty() {
                    timing.push_str(line);
                    timing.push('\n');
                }
            }
        }
    }
    // every check passed: write
    if !timing.is_empty() {
        write_atomic(&out.join(TIMING), timing.as_bytes())?;
    }
    let dst = out.join("channels");
    std::fs::create_dir_all(&dst).map_err(|e| Error::io(&dst, e))?;
    for ch in &channels {
        let bytes = std::fs::read(ch).map_err(|e| Error::io(ch, e))?;
        let name = ch.file_name().expect("a channels/<run>.csv path");
        write_atomic(&dst.join(name), &bytes)?;
    }
    write_atomic(&out_spec, spec.text.as_bytes())?;
    finish(&spec, out, rows, true)
}

/// Text table of a summary.
pub fn summary_table(summary: &[SummaryRow], fits: &[PowerLaw]) -> String {
    let mut s = format!(
        "{:>10} {:>5} {:>6} {:>6} {:>6} {:>6} {:>5} {:>8} {:>8} {:>8} {:>8}\n",
        "v (m/s)", "runs", "stick", "bounce", "frag1", "frag2", "miss", "e_v", "±2σ", "e", "±2σ"
    );
    for r in summary {
        s.push_str(&format!(
            "{:>10.4} {:>5} {:>6} {:>6} {:>6} {:>6} {:>5} {:>8.4} {:>8.4} {:>8.4} {:>8.4}\n",
            r.velocity,
            r.runs,
            r.sticks,
            r.bounces,
            r.fragmentation_one,
            r.fragmentation_both,
            r.misses,
            r.e_v_mean,
            r.e_v_err2,
            r.e_mean,
            r.e_err2
        ));
    }
    for f in fits {
        s.push_str(&format!("fit {:.3}–{:.3} m/s: e_v = ({:.4} ± {:.4}) v^({:.4} ± {:.4}), {} points, reduced χ² {:.2}\n", f.v_min, f.v_max, f.a, f.a_err, f.b, f.b_err, f.points, f.reduced_chi2));
    }
    s
}

/// The channel samples type re-exported for callers.
pub type Channels = Vec<ChannelSample>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_windows_default_to_the_reference_study() {
        let spec =
            "version = 1\npreset = \"seizinger_silicate\"\n[aggregate]\ngenerator = \"lattice\"\n\
                    monomers = 20\nfilling = 0.55\n[collision]\nvelocities = [0.1]\ndt = 2e-10\n";
        let s = SweepSpec::from_str(spec, Path::new("s.toml")).unwrap();
        assert_eq!(s.windows, DEFAULT_WINDOWS.to_vec());
        let with = format!("{spec}[fit]\nwindows = [[0.1, 0.5]]\n");
        let s = SweepSpec::from_str(&with, Path::new("s.toml")).unwrap();
        assert_eq!(s.windows, vec![(0.1, 0.5)]);
    }

    #[test]
    fn eta_counts_only_the_runs_of_this_invocation() {
        // resumed with 10 of 12 runs logged; the first run of this invocation took 5 s: one run
        // is left, so 5 s remain (not 5 s / 11 runs)
        assert_eq!(eta(5.0, 1, 1), 5.0);
        assert_eq!(eta(8.0, 2, 3), 12.0);
        assert!(eta(3.0, 0, 4).is_nan());
    }

    #[test]
    fn log_header_is_the_csv_header_of_a_row() {
        let h = String::from_utf8(log_header()).unwrap();
        assert!(h.starts_with("key,sample,orientation,velocity_index,velocity,"));
        assert!(h.ends_with(",energy_drift_exceeded\n"));
        assert_eq!(h.matches('\n').count(), 1);
    }

    /// Issue 11 item 5: the channel columns come from the one channel list; the header of
    /// runs.csv / runs.log.csv is the one of earlier builds, and a row reads back as written.
    #[test]
    fn run_row_columns_are_unchanged_and_round_trip() {
        let h = String::from_utf8(log_header()).unwrap();
        assert_eq!(
            h,
            "key,sample,orientation,velocity_index,velocity,outcome,e_v,e,v_eff,n_projectile,\
             n_target,largest_fragment,second_fragment,fragments,steps,time,stopped_by,time_cap,\
             settle_time,inter_body_made,inter_body_broken,inter_body_peak,contact_duration,\
             dissipated_hysteresis,dissipated_damping,dissipated_sliding,dissipated_rolling,\
             dissipated_twisting,dissipated_stiffness_change,initial_kinetic_energy,\
             energy_drift_max_abs,energy_drift_final,energy_drift_slope,\
             energy_drift_fluctuation,energy_drift_unit,energy_drift_energy_scale,\
             energy_drift_threshold,energy_drift_exceeded\n"
        );
        let row = RunRow {
            key: "s0-o1-v2".into(),
            outcome: "bounce".into(),
            e_v: f64::NAN,
            dissipated: DissipatedColumns(Dissipation::from_array([
                1.5e-15, 2.0, -3.25e-17, 0.0, 7.0, 1e-300,
            ])),
            energy_drift_unit: "K0".into(),
            energy_drift_exceeded: true,
            ..Default::default()
        };
        let mut w = csv::Writer::from_writer(vec![]);
        w.serialize(&row).unwrap();
        let text = w.into_inner().unwrap();
        let back: Vec<RunRow> = csv::Reader::from_reader(text.as_slice())
            .deserialize()
            .collect::<std::result::Result<_, _>>()
            .unwrap();
        assert_eq!(back.len(), 1);
        assert!(back[0].e_v.is_nan());
        assert_eq!(
            RunRow {
                e_v: 0.0,
                ..back[0].clone()
            },
            RunRow { e_v: 0.0, ..row }
        );
    }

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
