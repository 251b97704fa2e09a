//! Where a sweep stands (`dustmd sweep status DIR`): a sweep that is running, interrupted or
//! done. Reads only its directory (the spec copy, runs.log.csv and timing.csv), never the running
//! process, and writes the files a finished sweep writes (runs.csv, summary.csv, fits.json and the
//! plots) over the runs finished so far, so that a campaign that grows run by run can be read,
//! compared (`dustmd sweep compare`) and committed at any time.

use crate::channel::{Channel, Channels};
use crate::error::{Error, Result};
use crate::experiment::fit::PowerLaw;
use crate::experiment::sweep::{self, RunRow, RunTiming, SummaryRow, SweepSpec};
use serde::Serialize;
use std::path::Path;

/// Mean dissipated energy per channel over the runs at one speed, as a fraction of each run's
/// impact energy K0 (the centre-of-mass kinetic energy before contact).
#[derive(Debug, Clone, Serialize)]
pub struct ChannelShares {
    /// Impact speed (m/s).
    pub velocity: f64,
    pub runs: usize,
    pub shares: Channels,
}

/// Wall time of the finished runs that timing.csv holds (runs made before it existed have none).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Throughput {
    /// Runs with a timing line.
    pub runs: usize,
    /// Their wall time, summed (s).
    pub wall_s: f64,
    /// Their steps × monomers, summed.
    pub monomer_steps: f64,
}

impl Throughput {
    /// Monomer-steps per second of wall time of one run (one core per run).
    pub fn rate(&self) -> f64 {
        self.monomer_steps / self.wall_s
    }
    /// Mean wall time of a run (s).
    pub fn mean_run_s(&self) -> f64 {
        self.wall_s / self.runs as f64
    }
}

/// The state of a sweep directory.
#[derive(Debug, Clone, Serialize)]
pub struct SweepStatus {
    /// Finished runs (rows of the log).
    pub done: usize,
    /// Runs of the spec.
    pub total: usize,
    /// Per speed over the finished runs: counts, mean e_v and e with 2σ of the mean.
    pub summary: Vec<SummaryRow>,
    /// Power laws e_v = a v^b in the spec's windows, over the finished runs.
    pub fits: Vec<PowerLaw>,
    /// Highest speed at which a finished run bounced (m/s).
    pub highest_bounce: Option<f64>,
    pub shares: Vec<ChannelShares>,
    pub throughput: Option<Throughput>,
    /// Runs in flight with a checkpoint in `checkpoints/`: (run key, steps done at the
    /// checkpoint; `None` if the file cannot be read).
    pub in_flight: Vec<(String, Option<u64>)>,
}

/// Read the sweep in `dir` and write its summary files over the runs finished so far.
pub fn status(dir: &Path) -> Result<SweepStatus> {
    let spec_path = dir.join("spec.toml");
    if !spec_path.exists() {
        return Err(Error::param(
            "DIR",
            format!("{} holds no spec.toml", dir.display()),
            "the --out directory of a sweep (it writes spec.toml before its first run)",
        ));
    }
    // the log while there is one, else runs.csv (a merged sweep); neither: no run finished
    // yet (the first may be in flight), nothing to summarise or write
    let started = dir.join(sweep::LOG).exists() || dir.join("runs.csv").exists();
    let (mut s, rows) = if started {
        let (spec, rows) = crate::experiment::compare::read_sweep(dir)?;
        let timing = read_timing(&dir.join(sweep::TIMING), &rows)?;
        let rows = sweep::finish(&spec, dir, rows, true)?;
        (of_rows(&spec, &rows, timing), rows)
    } else {
        let spec = SweepSpec::from_file(&spec_path)?;
        (of_rows(&spec, &[], None), vec![])
    };
    let done: std::collections::HashSet<&str> = rows.iter().map(|r| r.key.as_str()).collect();
    for key in sweep::in_flight_checkpoints(dir)? {
        if done.contains(key.as_str()) {
            continue;
        }
        let file = dir.join(sweep::CHECKPOINTS).join(format!("{key}.bin"));
        let step = crate::experiment::run::checkpoint::Checkpoint::read(&file)
            .ok()
            .map(|c| c.step());
        s.in_flight.push((key, step));
    }
    Ok(s)
}

/// The status of a spec's finished `rows` (and the timing of some of them).
pub fn of_rows(spec: &SweepSpec, rows: &[RunRow], throughput: Option<Throughput>) -> SweepStatus {
    let summary = sweep::summarise(spec, rows);
    let fits = sweep::fits(spec, &summary);
    let highest_bounce = rows
        .iter()
        .filter(|r| r.outcome == "bounce")
        .map(|r| r.velocity)
        .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
    let shares = summary
        .iter()
        .filter_map(|s| {
            let at: Vec<&RunRow> = rows.iter().filter(|r| r.velocity == s.velocity).collect();
            if at.is_empty() {
                return None;
            }
            let mut sum = Channels::ZERO;
            for r in &at {
                sum.add(&r.dissipated.0.map(|d| d / r.initial_kinetic_energy));
            }
            Some(ChannelShares {
                velocity: s.velocity,
                runs: at.len(),
                shares: sum.map(|x| x / at.len() as f64),
            })
        })
        .collect();
    SweepStatus {
        done: rows.len(),
        total: spec.runs().len(),
        summary,
        fits,
        highest_bounce,
        shares,
        throughput,
        in_flight: vec![],
    }
}

/// Sum the timing lines of the finished `rows` (a line without a logged run, e.g. written just
/// before an interruption tore the log, is ignored; so is a torn last line).
fn read_timing(path: &Path, rows: &[RunRow]) -> Result<Option<Throughput>> {
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let complete = text.rfind('\n').map_or("", |k| &text[..=k]);
    let mut rd = csv::Reader::from_reader(complete.as_bytes());
    let keys: std::collections::HashSet<&str> = rows.iter().map(|r| r.key.as_str()).collect();
    let mut seen = std::collections::HashSet::new();
    let mut t = Throughput {
        runs: 0,
        wall_s: 0.0,
        monomer_steps: 0.0,
    };
    for (k, line) in rd.deserialize::<RunTiming>().enumerate() {
        let line = line.map_err(|e| Error::Output {
            path: path.to_path_buf(),
            message: format!("line {}: {e}", k + 2),
        })?;
        // a run re-made after its log line was removed has two timing lines: the last counts
        if keys.contains(line.key.as_str()) && seen.insert(line.key.clone()) {
            t.runs += 1;
            t.wall_s += line.wall_s;
            t.monomer_steps += line.steps as f64 * line.monomers as f64;
        }
    }
    Ok((t.runs > 0).then_some(t))
}

/// The status as text: progress, the per-speed table and fits, the highest bouncing speed, the
/// channel shares per speed and the throughput.
pub fn status_text(s: &SweepStatus) -> String {
    let mut out = format!(
        "runs {} of {} finished ({:.1} %)\n",
        s.done,
        s.total,
        100.0 * s.done as f64 / s.total as f64
    );
    out.push_str(&sweep::summary_table(&s.summary, &s.fits));
    out.push_str(&match s.highest_bounce {
        Some(v) => format!("highest speed with a bounce: {v} m/s\n"),
        None => "no run has bounced\n".into(),
    });
    out.push_str("dissipated / K0, mean over the finished runs per speed:\n");
    out.push_str(&format!("{:>10} {:>5}", "v (m/s)", "runs"));
    for c in Channel::ALL {
        out.push_str(&format!(" {:>15}", c.name()));
    }
    out.push('\n');
    for c in &s.shares {
        out.push_str(&format!("{:>10.4} {:>5}", c.velocity, c.runs));
        for (_, x) in c.shares.iter() {
            out.push_str(&format!(" {x:>15.4}"));
        }
        out.push('\n');
    }
    match s.throughput {
        Some(t) => {
            out.push_str(&format!(
                "throughput: {:.3e} monomer-steps per second of wall time per run ({} timed runs, {:.2} h of run time, {:.0} s per run)\n",
                t.rate(),
                t.runs,
                t.wall_s / 3600.0,
                t.mean_run_s()
            ));
            let left = s.total - s.done;
            if left > 0 {
                out.push_str(&format!(
                    "remaining: {left} runs, about {:.1} h of one core at the mean run time so far (slow sticking runs and faster bounces are not yet in proportion)\n",
                    left as f64 * t.mean_run_s() / 3600.0
                ));
            }
        }
        None => out.push_str("throughput: no timing.csv line for a finished run\n"),
    }
    for (key, step) in &s.in_flight {
        out.push_str(&match step {
            Some(n) => format!("in flight: {key}, checkpointed at step {n} (--resume continues it)\n"),
            None => format!("in flight: {key}, its checkpoint is unreadable (remove it to start the run again)\n"),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(key: &str, velocity: f64, outcome: &str, e_v: f64, sliding: f64) -> RunRow {
        let mut r = RunRow {
            key: key.into(),
            velocity,
            outcome: outcome.into(),
            e_v,
            e: e_v,
            initial_kinetic_energy: 2.0,
            ..Default::default()
        };
        r.dissipated.0[Channel::Sliding] = sliding;
        r
    }

    #[test]
    fn status_counts_the_finished_runs_and_means_the_shares() {
        let spec = SweepSpec::from_str(
            "version = 1\npreset = \"seizinger_silicate\"\n[aggregate]\ngenerator = \"lattice\"\n\
             monomers = 20\nfilling = 0.55\nsamples = 1\n[collision]\nvelocities = [0.1, 0.3]\n\
             orientations = 3\ndt = 2e-10\n",
            Path::new("s.toml"),
        )
        .unwrap();
        let mut a = row("s0-o0-v0", 0.1, "bounce", 0.5, 1.0);
        a.velocity_index = 0;
        let mut b = row("s0-o0-v1", 0.3, "stick", f64::NAN, 0.5);
        b.velocity_index = 1;
        let mut c = row("s0-o1-v1", 0.3, "bounce", 0.2, 1.5);
        c.velocity_index = 1;
        let s = of_rows(&spec, &[a, b, c], None);
        assert_eq!((s.done, s.total), (3, 6));
        assert_eq!(s.highest_bounce, Some(0.3));
        let at = |v: f64| s.shares.iter().find(|c| c.velocity == v).unwrap();
        assert_eq!(at(0.1).shares[Channel::Sliding], 0.5);
        // (0.5/2 + 1.5/2) / 2
        assert_eq!(at(0.3).shares[Channel::Sliding], 0.5);
        assert_eq!(at(0.3).runs, 2);
        let text = status_text(&s);
        assert!(text.starts_with("runs 3 of 6 finished (50.0 %)"), "{text}");
        assert!(
            text.contains("highest speed with a bounce: 0.3 m/s"),
            "{text}"
        );
    }
}
