//! The `[run]` section: time step, stop rule, neighbour skin, outputs.

use super::input::{join, positive, Ctx};
use super::{RunSpec, Stop, TimeStep};
use crate::error::Result;
use toml::{Table, Value};

/// Longest accepted run of a scene (steps): at ~1e7 particle-steps per second, 1e12 steps of
/// even two monomers take days; longer runs are typing errors (`duration = 1e300`).
pub const MAX_STEPS: u64 = 1_000_000_000_000;

pub(super) fn parse_run(c: &Ctx, t: &Table, n_bodies: usize) -> Result<RunSpec> {
    let p = "run";
    c.known(
        p,
        t,
        &[
            "dt",
            "auto_fraction",
            "steps",
            "duration",
            "stop",
            "max_steps",
            "hold_steps",
            "skin",
            "energy_every",
            "energy",
        ],
    )?;
    let auto_fraction = c.f64_in(
        p,
        t,
        "auto_fraction",
        |x| x > 0.0 && x <= crate::theory::DT_LIMIT_FRACTION,
        "0 < auto_fraction <= 0.125 (fraction of the fastest oscillation period)",
    )?;
    let dt = match t.get("dt") {
        Some(Value::String(s)) if s == "auto" => TimeStep::Auto {
            fraction: auto_fraction.unwrap_or(crate::theory::DT_AUTO_FRACTION),
        },
        Some(_) => {
            let dt = c
                .f64_in(p, t, "dt", positive, "a time step > 0 s, or \"auto\"")?
                .expect("present");
            if auto_fraction.is_some() {
                return Err(c.value_err(
                    "run.auto_fraction",
                    "only used with dt = \"auto\"",
                    "remove it, or set dt = \"auto\"",
                ));
            }
            TimeStep::Fixed(dt)
        }
        None => return Err(c.value_err("run.dt", "missing", "a time step > 0 s, or \"auto\"")),
    };
    let steps = match t.get("steps") {
        None => None,
        Some(Value::Integer(n)) if *n > 0 => Some(*n as u64),
        Some(v) => {
            return Err(c.value_err(
                "run.steps",
                format!("{v} is not a positive integer"),
                "an integer >= 1",
            ))
        }
    };
    let int_opt = |key: &str| -> Result<Option<u64>> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::Integer(n)) if *n > 0 => Ok(Some(*n as u64)),
            Some(v) => Err(c.value_err(
                &join(p, key),
                format!("{v} is not a positive integer"),
                "an integer >= 1",
            )),
        }
    };
    let duration = c.f64_in(p, t, "duration", positive, "> 0 s")?;
    let stop_kw = c.str_opt(p, t, "stop")?;
    let max_steps = int_opt("max_steps")?;
    let hold_steps = int_opt("hold_steps")?;
    let stop = match (steps, duration, stop_kw) {
        (Some(n), None, None) => Stop::Steps(n),
        (None, Some(d), None) => Stop::Duration(d),
        (None, None, Some("separated")) => {
            if n_bodies < 2 {
                return Err(c.value_err(
                    "run.stop",
                    "\"separated\" needs at least two bodies",
                    "two or more [[bodies]]",
                ));
            }
            Stop::Separated {
                max_steps: max_steps.ok_or_else(|| {
                    c.value_err(
                        "run.max_steps",
                        "missing (stop = \"separated\" needs a step cap)",
                        "an integer >= 1",
                    )
                })?,
                hold_steps: hold_steps.unwrap_or(1000),
            }
        }
        (None, None, Some(o)) => {
            return Err(c.value_err(
                "run.stop",
                format!("unknown stop condition `{o}`"),
                "\"separated\"",
            ))
        }
        (None, None, None) => {
            return Err(c.value_err(
                "run",
                "no stop condition",
                "exactly one of steps, duration, stop = \"separated\"",
            ))
        }
        _ => {
            return Err(c.value_err(
                "run",
                "more than one stop condition",
                "exactly one of steps, duration, stop = \"separated\"",
            ))
        }
    };
    if !matches!(stop, Stop::Separated { .. }) && (max_steps.is_some() || hold_steps.is_some()) {
        return Err(c.value_err(
            "run.max_steps",
            "only used with stop = \"separated\"",
            "remove it",
        ));
    }
    Ok(RunSpec {
        dt,
        stop,
        skin: c.f64_in(
            p,
            t,
            "skin",
            positive,
            "> 0 m (must exceed the break distance)",
        )?,
        energy_every: int_opt("energy_every")?.unwrap_or(100),
        energy: match t.get("energy") {
            None => true,
            Some(Value::Boolean(b)) => *b,
            Some(v) => {
                return Err(c.value_err(
                    &join(p, "energy"),
                    format!("{v} is not a boolean"),
                    "true (book the energy budget, the default) or false (no budget, faster)",
                ))
            }
        },
    })
}
