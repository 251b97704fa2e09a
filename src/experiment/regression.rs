//! Self-regression gate on the Wada/Seizinger model at the scale of the science: pinned
//! recordings of dustmd's own aggregate collisions (a sweep spec, one sample and orientation,
//! several speeds), each with the measured spread of its numbers under a one-ulp perturbation
//! of the initial state. `tests/wada_regression.rs` fails when an engine change moves e_v, e or
//! a dissipation channel by more than twice that spread; `dustmd refs update --regression`
//! re-records on purpose and prints what changed.

use crate::channel::Channel;
use crate::error::{Error, Result};
use crate::experiment::aggregate_collision::{self, AggregateCollisionResult};
use crate::experiment::sweep::{RunKey, SweepSpec};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Directory of the pinned recordings, relative to the crate root.
pub const DIR: &str = "reference_inputs/regression/wada2000";
/// Orientation of the spec's sample 0 that is pinned (bounces at every speed).
pub const ORIENTATION: usize = 1;
/// Tolerance in units of the measured one-ulp spread.
pub const SPREAD_FACTOR: f64 = 2.0;
/// Smallest tolerance, relative (where the spread is below round-off of the measure).
pub const FLOOR_REL: f64 = 1e-12;

/// The numbers of one run that are pinned (SI; energies in J).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pinned {
    pub e_v: f64,
    pub e: f64,
    pub hysteresis: f64,
    pub damping: f64,
    pub sliding: f64,
    pub rolling: f64,
    pub twisting: f64,
}

impl Pinned {
    fn of(r: &AggregateCollisionResult) -> Pinned {
        let d = r.dissipated;
        Pinned {
            e_v: r.e_v,
            e: r.e,
            hysteresis: d[Channel::Hysteresis],
            damping: d[Channel::Damping],
            sliding: d[Channel::Sliding],
            rolling: d[Channel::Rolling],
            twisting: d[Channel::Twisting],
        }
    }

    /// (name, value) pairs.
    pub fn fields(&self) -> [(&'static str, f64); 7] {
        [
            ("e_v", self.e_v),
            ("e", self.e),
            ("hysteresis", self.hysteresis),
            ("damping", self.damping),
            ("sliding", self.sliding),
            ("rolling", self.rolling),
            ("twisting", self.twisting),
        ]
    }

    fn spread(a: &Pinned, others: &[Pinned]) -> Pinned {
        let worst = |f: fn(&Pinned) -> f64| {
            others
                .iter()
                .map(|o| (f(o) - f(a)).abs())
                .fold(0.0, f64::max)
        };
        Pinned {
            e_v: worst(|p| p.e_v),
            e: worst(|p| p.e),
            hysteresis: worst(|p| p.hysteresis),
            damping: worst(|p| p.damping),
            sliding: worst(|p| p.sliding),
            rolling: worst(|p| p.rolling),
            twisting: worst(|p| p.twisting),
        }
    }
}

/// One pinned speed: outcome, steps, the numbers and their one-ulp spread.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PinnedRun {
    pub velocity: f64,
    pub outcome: String,
    pub steps: u64,
    pub value: Pinned,
    /// Largest change of each number over the perturbed copies (absolute).
    pub spread: Pinned,
    /// Outcomes of the perturbed copies (the outcome itself can be chaotic).
    pub perturbed_outcomes: Vec<String>,
}

/// The recorded file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Recording {
    pub description: String,
    pub orientation: usize,
    pub runs: Vec<PinnedRun>,
}

/// The spec of the pinned collisions.
pub fn spec(dir: &Path) -> Result<SweepSpec> {
    SweepSpec::from_file(&dir.join("spec.toml"))
}

/// Run the pinned collision at velocity index `v`; `perturb` = Some(k) moves coordinate k % 3
/// of projectile monomer k / 3 up by one ulp.
pub fn run(spec: &SweepSpec, v: usize, perturb: Option<usize>) -> Result<AggregateCollisionResult> {
    let mut c = spec.collision(
        &RunKey {
            sample: 0,
            orientation: ORIENTATION,
            velocity: v,
        },
        false,
    )?;
    if let Some(k) = perturb {
        let x = &mut c.projectile[k / 3][k % 3];
        *x = x.next_up();
    }
    aggregate_collision::run(&c)
}

/// Record every speed with `copies` one-ulp perturbed runs each.
pub fn record(dir: &Path, copies: usize, progress: &mut dyn FnMut(&str)) -> Result<Recording> {
    let spec = spec(dir)?;
    let mut runs = vec![];
    for (v, &speed) in spec.velocities.iter().enumerate() {
        progress(&format!("regression: v = {speed} m/s, base run"));
        let base = run(&spec, v, None)?;
        let mut others = vec![];
        let mut outcomes = vec![];
        for k in 0..copies {
            progress(&format!(
                "regression: v = {speed} m/s, perturbed copy {}/{copies}",
                k + 1
            ));
            let r = run(&spec, v, Some(7 * k + 1))?;
            outcomes.push(r.outcome.clone());
            others.push(Pinned::of(&r));
        }
        let value = Pinned::of(&base);
        runs.push(PinnedRun {
            velocity: speed,
            outcome: base.outcome.clone(),
            steps: base.steps,
            value,
            spread: Pinned::spread(&value, &others),
            perturbed_outcomes: outcomes,
        });
    }
    Ok(Recording {
        description: format!(
            "dustmd's own Wada/Seizinger aggregate collisions ({}; sample 0, orientation \
             {ORIENTATION}); spread: largest change under {copies} one-ulp perturbations of one \
             projectile coordinate",
            spec.source.display()
        ),
        orientation: ORIENTATION,
        runs,
    })
}

/// Read the recording of `dir`.
pub fn read(dir: &Path) -> Result<Recording> {
    let path = dir.join("recorded.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::Output {
        path,
        message: e.to_string(),
    })
}

/// Tolerance of a pinned number: [`SPREAD_FACTOR`] × its spread, at least [`FLOOR_REL`] of it.
pub fn tolerance(value: f64, spread: f64) -> f64 {
    (SPREAD_FACTOR * spread).max(FLOOR_REL * value.abs())
}

/// The differences of a run from its recording that exceed the tolerance (empty: passes).
pub fn violations(pinned: &PinnedRun, now: &AggregateCollisionResult) -> Vec<String> {
    let mut out = vec![];
    if now.outcome != pinned.outcome {
        out.push(format!(
            "outcome {} (recorded {})",
            now.outcome, pinned.outcome
        ));
        return out;
    }
    let got = Pinned::of(now);
    for ((name, want), ((_, spread), (_, have))) in pinned
        .value
        .fields()
        .iter()
        .zip(pinned.spread.fields().iter().zip(got.fields().iter()))
    {
        if want.is_nan() && have.is_nan() {
            continue;
        }
        let tol = tolerance(*want, *spread);
        let within = (have - want).abs() <= tol;
        if !within {
            out.push(format!(
                "{name} {have:e} (recorded {want:e}, |diff| {:e} > tolerance {tol:e} = {SPREAD_FACTOR} x the one-ulp spread)",
                (have - want).abs()
            ));
        }
    }
    out
}

/// Text diff of two recordings (for `refs update --regression`).
pub fn diff(old: Option<&Recording>, new: &Recording) -> String {
    let mut s = String::new();
    for r in &new.runs {
        let before = old.and_then(|o| o.runs.iter().find(|x| x.velocity == r.velocity));
        s.push_str(&format!(
            "v = {} m/s: {} in {} steps",
            r.velocity, r.outcome, r.steps
        ));
        match before {
            None => s.push_str(" (new)\n"),
            Some(b) if b == r => s.push_str(" (unchanged)\n"),
            Some(b) => {
                s.push('\n');
                if b.outcome != r.outcome {
                    s.push_str(&format!("  outcome {} -> {}\n", b.outcome, r.outcome));
                }
                for ((name, x0), (_, x1)) in b.value.fields().iter().zip(r.value.fields().iter()) {
                    if x0.to_bits() != x1.to_bits() {
                        s.push_str(&format!(
                            "  {name}: {x0:e} -> {x1:e} (relative {:.3e})\n",
                            (x1 - x0).abs() / x0.abs()
                        ));
                    }
                }
            }
        }
    }
    s
}
