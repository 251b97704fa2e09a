//! Compare finished sweeps that differ in one thing (body size, a model or preparation choice):
//! per speed, e_v (mean ± 2σ of the mean over bounces), outcome counts, inter-body contacts and
//! the share of the impact energy in each dissipation channel, and the change of e_v against
//! the first sweep with its uncertainty. `dustmd sweep compare DIR... --out OUT`.

use crate::channel::{Channel, Channels};
use crate::error::{Error, Result};
use crate::experiment::sweep::{summarise, RunRow, SweepSpec};
use crate::output::svg::{Plot, Series, Style, COLORS};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One speed of one sweep.
#[derive(Debug, Clone)]
pub struct CompareRow {
    /// Directory name of the sweep.
    pub sweep: String,
    /// Monomers per body (mean of projectile and target over the runs).
    pub monomers: f64,
    pub velocity: f64,
    pub runs: usize,
    pub bounces: usize,
    pub sticks: usize,
    pub fragmentations: usize,
    pub misses: usize,
    /// Mean e_v over bounces and its 2σ error of the mean (NaN with no / one bounce).
    pub e_v: f64,
    pub e_v_err2: f64,
    /// Mean e with rotation over bounces and its 2σ error of the mean.
    pub e: f64,
    pub e_err2: f64,
    /// e_v − e_v of the first sweep at this speed, and the 2σ error of the difference of the
    /// two means (as independent samples).
    pub delta_e_v: f64,
    pub delta_e_v_err2: f64,
    /// Paired difference: over the runs that bounce here and in the first sweep with the same
    /// sample, orientation and speed (the same bodies and impact when the sweeps share their
    /// seeds and differ in one model choice), the mean of e_v − e_v(first) and its 2σ error of
    /// the mean; NaN with no such pair (error NaN with one).
    pub paired_delta_e_v: f64,
    pub paired_delta_e_v_err2: f64,
    pub paired_runs: usize,
    /// Runs whose outcome differs from the first sweep's run of the same sample, orientation
    /// and speed (of the runs present in both).
    pub outcome_changed: usize,
    /// Mean over runs of the peak number of inter-body contacts, and of those made.
    pub inter_body_peak: f64,
    pub inter_body_made: f64,
    /// Mean over runs of the dissipated energy per channel over the impact energy K0:
    /// columns `share_<channel>`.
    pub shares: Channels,
}

impl Serialize for CompareRow {
    /// Flat (the CSV writer takes no nested structs): the fields in order, then one
    /// `share_<channel>` column per channel.
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut s = serializer.serialize_struct("CompareRow", 21 + Channel::COUNT)?;
        s.serialize_field("sweep", &self.sweep)?;
        s.serialize_field("monomers", &self.monomers)?;
        s.serialize_field("velocity", &self.velocity)?;
        s.serialize_field("runs", &self.runs)?;
        s.serialize_field("bounces", &self.bounces)?;
        s.serialize_field("sticks", &self.sticks)?;
        s.serialize_field("fragmentations", &self.fragmentations)?;
        s.serialize_field("misses", &self.misses)?;
        s.serialize_field("e_v", &self.e_v)?;
        s.serialize_field("e_v_err2", &self.e_v_err2)?;
        s.serialize_field("e", &self.e)?;
        s.serialize_field("e_err2", &self.e_err2)?;
        s.serialize_field("delta_e_v", &self.delta_e_v)?;
        s.serialize_field("delta_e_v_err2", &self.delta_e_v_err2)?;
        s.serialize_field("paired_delta_e_v", &self.paired_delta_e_v)?;
        s.serialize_field("paired_delta_e_v_err2", &self.paired_delta_e_v_err2)?;
        s.serialize_field("paired_runs", &self.paired_runs)?;
        s.serialize_field("outcome_changed", &self.outcome_changed)?;
        s.serialize_field("inter_body_peak", &self.inter_body_peak)?;
        s.serialize_field("inter_body_made", &self.inter_body_made)?;
        for (c, x) in self.shares.iter() {
            s.serialize_field(c.share_column(), &x)?;
        }
        s.end()
    }
}

/// Read a sweep directory: its spec copy and its finished runs, from runs.log.csv while it has
/// one (a sweep still running or interrupted: the runs finished so far), else from runs.csv
/// (a merged or copied sweep).
pub fn read_sweep(dir: &Path) -> Result<(SweepSpec, Vec<RunRow>)> {
    let spec = SweepSpec::from_file(&dir.join("spec.toml"))?;
    let log = dir.join(crate::experiment::sweep::LOG);
    if log.exists() {
        let rows = crate::experiment::sweep::check_log(
            &spec,
            &log,
            crate::experiment::sweep::read_log(&log)?,
            None,
        )?;
        if rows.is_empty() {
            return Err(Error::Output {
                path: log,
                message: "no finished run".into(),
            });
        }
        return Ok((spec, rows));
    }
    let path = dir.join("runs.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    let mut rows = vec![];
    for (k, r) in rd.deserialize::<RunRow>().enumerate() {
        rows.push(r.map_err(|e| Error::Output {
            path: path.clone(),
            message: format!("row {}: {e}", k + 2),
        })?);
    }
    if rows.is_empty() {
        return Err(Error::Output {
            path,
            message: "no finished run".into(),
        });
    }
    Ok((spec, rows))
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in xs {
        s += x;
        n += 1;
    }
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Mean and 2σ error of the mean (NaN with no value; error NaN with one).
fn mean_err2(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    let m = mean(xs.iter().copied());
    if n < 2 {
        return (m, f64::NAN);
    }
    let var = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64;
    (m, 2.0 * (var / n as f64).sqrt())
}

/// Compare the sweeps in `dirs` (the first is the reference of the differences).
pub fn compare(dirs: &[PathBuf]) -> Result<Vec<CompareRow>> {
    if dirs.is_empty() {
        return Err(Error::param(
            "DIR",
            "no sweep",
            "one or more sweep directories",
        ));
    }
    let mut out: Vec<CompareRow> = vec![];
    // the first sweep: (velocity, mean e_v, its 2σ) per speed, and its runs
    let mut first: Vec<(f64, f64, f64)> = vec![];
    let mut first_rows: Vec<RunRow> = vec![];
    for (k, dir) in dirs.iter().enumerate() {
        let (spec, rows) = read_sweep(dir)?;
        let name = dir.file_name().map_or_else(
            || dir.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        let summary = summarise(&spec, &rows);
        for s in &summary {
            let at: Vec<&RunRow> = rows.iter().filter(|r| r.velocity == s.velocity).collect();
            if at.is_empty() {
                continue;
            }
            let mut shares = Channels::ZERO;
            for r in &at {
                shares.add(&r.dissipated.0.map(|d| d / r.initial_kinetic_energy));
            }
            let shares = shares.map(|x| x / at.len() as f64);
            let (delta, delta_err) = match first.iter().find(|f| f.0 == s.velocity) {
                Some(&(_, e0, err0)) if k > 0 => {
                    (s.e_v_mean - e0, (s.e_v_err2.powi(2) + err0.powi(2)).sqrt())
                }
                _ => (0.0, 0.0),
            };
            // the same run of the first sweep: same sample, orientation and speed
            let twins: Vec<(&RunRow, &RunRow)> = at
                .iter()
                .filter_map(|r| {
                    first_rows
                        .iter()
                        .find(|f| {
                            f.sample == r.sample
                                && f.orientation == r.orientation
                                && f.velocity == r.velocity
                        })
                        .map(|f| (*r, f))
                })
                .collect();
            let diffs: Vec<f64> = twins
                .iter()
                .filter(|(r, f)| r.outcome == "bounce" && f.outcome == "bounce")
                .map(|(r, f)| r.e_v - f.e_v)
                .collect();
            let (paired, paired_err) = if k == 0 {
                (0.0, 0.0)
            } else {
                mean_err2(&diffs)
            };
            if k == 0 {
                first.push((s.velocity, s.e_v_mean, s.e_v_err2));
            }
            out.push(CompareRow {
                sweep: name.clone(),
                monomers: mean(
                    at.iter()
                        .map(|r| 0.5 * (r.n_projectile + r.n_target) as f64),
                ),
                velocity: s.velocity,
                runs: at.len(),
                bounces: s.bounces,
                sticks: s.sticks,
                fragmentations: s.fragmentation_one + s.fragmentation_both,
                misses: s.misses,
                e_v: s.e_v_mean,
                e_v_err2: s.e_v_err2,
                e: s.e_mean,
                e_err2: s.e_err2,
                delta_e_v: if k == 0 { 0.0 } else { delta },
                delta_e_v_err2: if k == 0 { 0.0 } else { delta_err },
                paired_delta_e_v: paired,
                paired_delta_e_v_err2: paired_err,
                paired_runs: if k == 0 { at.len() } else { diffs.len() },
                outcome_changed: twins.iter().filter(|(r, f)| r.outcome != f.outcome).count(),
                inter_body_peak: mean(at.iter().map(|r| r.inter_body_peak as f64)),
                inter_body_made: mean(at.iter().map(|r| r.inter_body_made as f64)),
                shares,
            });
        }
        if k == 0 {
            first_rows = rows;
        }
    }
    Ok(out)
}

/// The comparison as a table, grouped by speed.
pub fn table(rows: &[CompareRow]) -> String {
    let mut speeds: Vec<f64> = rows.iter().map(|r| r.velocity).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:>8} {:<14} {:>8} {:>4} {:>3} {:>3} {:>3} {:>7} {:>6} {:>7} {:>6} {:>7} {:>6} {:>7} {:>6} {:>3} {:>3} {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}",
        "v (m/s)", "sweep", "N/body", "runs", "bnc", "stk", "frg", "e_v", "±2σ", "e", "±2σ",
        "Δe_v", "±2σ", "pairΔ", "±2σ", "prs", "chg", "peak", "hyst", "damp", "slide", "roll", "twist"
    );
    for v in speeds {
        for r in rows.iter().filter(|r| r.velocity == v) {
            let _ = writeln!(
                s,
                "{:>8} {:<14} {:>8.0} {:>4} {:>3} {:>3} {:>3} {:>7.4} {:>6.4} {:>7.4} {:>6.4} {:>+7.4} {:>6.4} {:>+7.4} {:>6.4} {:>3} {:>3} {:>5.1} {:>5.3} {:>5.3} {:>5.3} {:>5.3} {:>5.3}",
                r.velocity, r.sweep, r.monomers, r.runs, r.bounces, r.sticks, r.fragmentations,
                r.e_v, r.e_v_err2, r.e, r.e_err2, r.delta_e_v, r.delta_e_v_err2,
                r.paired_delta_e_v, r.paired_delta_e_v_err2, r.paired_runs, r.outcome_changed,
                r.inter_body_peak, r.shares[Channel::Hysteresis], r.shares[Channel::Damping],
                r.shares[Channel::Sliding], r.shares[Channel::Rolling], r.shares[Channel::Twisting]
            );
        }
    }
    s.push_str(
        "e_v, e: mean over bounces ± 2σ of the mean; Δe_v against the first sweep (means as \
         independent samples); pairΔ: mean ± 2σ of e_v − e_v(first) over the prs runs that bounce \
         in both with the same sample, orientation and speed; chg: runs whose outcome differs \
         from that run of the first sweep; peak: mean peak number of inter-body contacts; channel \
         columns: dissipated energy / K0 (mean over runs)\n",
    );
    s
}

/// e_v against monomers per body, one series per speed.
pub fn plot_by_size(rows: &[CompareRow]) -> Plot {
    let mut speeds: Vec<f64> = rows.iter().map(|r| r.velocity).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let series = speeds
        .iter()
        .enumerate()
        .map(|(k, &v)| Series {
            name: format!("v = {v} m/s"),
            points: rows
                .iter()
                .filter(|r| r.velocity == v && r.e_v.is_finite())
                .map(|r| {
                    (
                        r.monomers,
                        r.e_v,
                        if r.e_v_err2.is_finite() {
                            r.e_v_err2
                        } else {
                            0.0
                        },
                    )
                })
                .collect(),
            style: Style::Points,
            color: COLORS[k % COLORS.len()],
        })
        .collect();
    Plot {
        title: "e_v against body size (mean ± 2σ of the mean over bounces)".into(),
        x_label: "monomers per body".into(),
        y_label: "e_v".into(),
        x_log: true,
        y_log: false,
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_err2_is_twice_the_standard_error() {
        let (m, e) = mean_err2(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        // sample variance 5/3, standard error sqrt(5/12)
        assert!((e - 2.0 * (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
        assert!(mean_err2(&[0.3]).1.is_nan());
        assert!(mean_err2(&[]).0.is_nan());
    }
}
