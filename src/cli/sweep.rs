//! `dustmd sweep`.

use anyhow::bail;
use clap::Subcommand;
use dustmd::output;
use std::path::PathBuf;
use std::process::ExitCode;

/// e(v) sweep of aggregate collisions: samples × orientations × velocities from a spec file
/// (format in the README). Writes runs.csv (one row per run: outcome, e_v, e, inter-body
/// contacts, channels, drift), summary.csv (per velocity: mean e_v and e with 2σ errors of
/// the mean, outcome counts), fits.json (power laws e_v = a v^b in the spec's windows,
/// default the reference study's [0.01, 0.07] and [0.05, 0.33] m/s), e_v.svg, outcomes.svg,
/// channels.svg and channels/<run>.csv. `--estimate` prints what a spec costs first.
/// Interrupted sweeps continue with --resume; `--shard I/N` runs one slice (e.g. a SLURM
/// array task) and `dustmd sweep merge DIR...` joins the slices.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    merge: Option<SweepCommand>,
    /// Sweep spec file (TOML); omitted: the built-in demo
    /// (reference_inputs/sweeps/demo.toml: 2 samples × 2 orientations × 6 speeds, 500
    /// monomers per body, a few minutes on 2 cores).
    spec: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "sweep")]
    out: PathBuf,
    /// Run only slice I of N (0-based): canonical run indices ≡ I mod N.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(usize, usize)>,
    /// Continue an interrupted sweep in --out (finished runs are kept, not re-run).
    #[arg(long)]
    resume: bool,
    /// Collisions run at once (each single-threaded: results do not depend on it)
    /// [default: the number of cores].
    #[arg(long)]
    jobs: Option<usize>,
    /// Print what the spec costs instead of running it: runs, monomer-steps and wall time
    /// (bounds: every run at least its approach, at most its time cap) from a timed probe
    /// of --probe-steps steps of one run on this machine; writes nothing.
    #[arg(long)]
    estimate: bool,
    /// Steps of the --estimate probe.
    #[arg(long, default_value_t = 300, requires = "estimate")]
    probe_steps: u64,
    /// With --estimate: print JSON.
    #[arg(long, requires = "estimate")]
    json: bool,
    /// Stop the sweep (exit 2) at a run whose energy drift max |E(t) - E(0)| exceeds
    /// 1e-2 K0; that run is not logged. Without it a warning goes to stderr and the row's
    /// energy_drift_exceeded is true.
    #[arg(long)]
    strict: bool,
    /// Run only these runs first, into the same --out (comma-separated run keys
    /// s<sample>-o<orientation>-v<velocity index>, e.g. s0-o0-v0,s0-o1-v3); a later
    /// `--resume` without it does the rest. E.g. a subset that answers a question early.
    #[arg(long, value_delimiter = ',')]
    only: Option<Vec<String>>,
    /// Checkpoint each run in flight to <out>/checkpoints/<run>.bin every this many seconds
    /// of wall time (0 = never): `--resume` continues an interrupted run from there, with the
    /// bits of an uninterrupted run, instead of starting it again. The file goes once the
    /// run is logged. A checkpoint of a 2 x 4e4-monomer run is about 100 MB.
    #[arg(long, default_value_t = 300.0, value_name = "SECONDS")]
    checkpoint_every: f64,
}

pub fn execute(args: SweepArgs) -> anyhow::Result<ExitCode> {
    let SweepArgs {
        merge,
        spec,
        out,
        shard,
        resume,
        jobs,
        estimate,
        probe_steps,
        json,
        strict,
        only,
        checkpoint_every,
    } = args;
    use dustmd::experiment::sweep;
    if estimate {
        if merge.is_some() {
            bail!("--estimate applies to a spec, not to `sweep merge`");
        }
        if jobs == Some(0) {
            bail!("--jobs 0: at least 1 concurrent run");
        }
        if probe_steps == 0 {
            bail!("--probe-steps 0: the probe needs at least 1 step");
        }
        let spec = match &spec {
            Some(path) => sweep::SweepSpec::from_file(path)?,
            None => sweep::SweepSpec::from_str(
                sweep::DEMO_SPEC,
                std::path::Path::new("built-in demo.toml"),
            )?,
        };
        let jobs =
            jobs.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
        let e = sweep::estimate(&spec, probe_steps, jobs)?;
        if json {
            print!("{}", output::json_text(&e)?);
        } else {
            print!("{}", sweep::estimate_text(&e));
        }
        return Ok(ExitCode::SUCCESS);
    }
    let rows = match merge {
        Some(SweepCommand::Compare { dirs, out }) => {
            use dustmd::experiment::compare;
            let rows = compare::compare(&dirs)?;
            let text = compare::table(&rows);
            output::write_atomic(&out.join("compare.txt"), text.as_bytes())?;
            output::write_csv(&out.join("compare.csv"), &rows)?;
            output::write_atomic(
                &out.join("e_v_vs_size.svg"),
                compare::plot_by_size(&rows).to_svg().as_bytes(),
            )?;
            print!("{text}");
            println!(
                "wrote {}/compare.txt, compare.csv, e_v_vs_size.svg",
                out.display()
            );
            return Ok(ExitCode::SUCCESS);
        }
        Some(SweepCommand::Status { dir, json }) => {
            use dustmd::experiment::sweep_status;
            let s = sweep_status::status(&dir)?;
            if json {
                print!("{}", output::json_text(&s)?);
            } else {
                print!("{}", sweep_status::status_text(&s));
                if s.done > 0 {
                    println!(
                        "wrote {}/runs.csv, summary.csv, fits.json, e_v.svg, outcomes.svg, channels.svg (over the finished runs)",
                        dir.display()
                    );
                } else {
                    println!("no run finished yet: nothing written");
                }
            }
            return Ok(ExitCode::SUCCESS);
        }
        Some(SweepCommand::Merge { dirs, out }) => {
            let rows = sweep::merge(&dirs, &out)?;
            let spec = sweep::SweepSpec::from_file(&out.join("spec.toml"))?;
            (rows, spec, out, true)
        }
        None => {
            let spec = match spec {
                Some(path) => sweep::SweepSpec::from_file(&path)?,
                None => {
                    eprintln!("sweep: no spec given, running the built-in demo (reference_inputs/sweeps/demo.toml)");
                    sweep::SweepSpec::from_str(
                        sweep::DEMO_SPEC,
                        std::path::Path::new("built-in demo.toml"),
                    )?
                }
            };
            let jobs = jobs.unwrap_or_else(|| {
                std::thread::available_parallelism()
                    .map(|n| n.get())
                    .unwrap_or(1)
            });
            if !(checkpoint_every.is_finite() && checkpoint_every >= 0.0) {
                bail!("--checkpoint-every {checkpoint_every}: seconds of wall time between checkpoints, >= 0 (0 = never)");
            }
            let opts = sweep::SweepOptions {
                shard,
                resume,
                jobs,
                strict,
                only,
                checkpoint_every_s: (checkpoint_every > 0.0).then_some(checkpoint_every),
            };
            let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
            let print = |r: &sweep::SweepReport<'_>| {
                use std::io::Write;
                let _ = std::io::stderr().write_all(r.text(terminal).as_bytes());
            };
            let rows = sweep::run(&spec, &out, &opts, &print)?;
            let complete = shard.is_none() && rows.len() == spec.runs().len();
            (rows, spec, out, complete)
        }
    };
    let (rows, spec, out, complete) = rows;
    if complete {
        let summary = sweep::summarise(&spec, &rows);
        let fits = sweep::fits(&spec, &summary);
        print!("{}", sweep::summary_table(&summary, &fits));
        println!(
            "wrote {}/runs.csv, summary.csv, fits.json, e_v.svg, outcomes.svg, channels.svg",
            out.display()
        );
    } else if shard.is_some() {
        println!(
            "shard done: {} runs in {}/runs.csv; join the shards with `dustmd sweep merge`",
            rows.len(),
            out.display()
        );
    } else {
        println!(
            "{} of {} runs logged in {}/runs.log.csv; `dustmd sweep status {}` summarises them, `--resume` without --only runs the rest",
            rows.len(),
            spec.runs().len(),
            out.display(),
            out.display()
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `dustmd sweep merge`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Merge finished shard directories into one sweep (identical to an unsharded run).
    Merge {
        /// Shard output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory of the merged sweep.
        #[arg(long, default_value = "sweep-merged")]
        out: PathBuf,
    },
    /// Where a sweep stands (running, interrupted or done): runs finished of the spec's total,
    /// the per-speed table and fits over the finished runs, the highest speed with a bounce,
    /// the channel shares per speed and the measured throughput (timing.csv); writes the
    /// summary files of a finished sweep into DIR over the runs so far.
    Status {
        /// The sweep's --out directory.
        dir: PathBuf,
        /// Print JSON instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Compare finished sweeps that differ in one thing (body size, a model or preparation
    /// choice): per speed e_v ± 2σ, outcomes, inter-body contacts, channel shares and Δe_v
    /// against the first; writes OUT/compare.txt, compare.csv and e_v_vs_size.svg.
    Compare {
        /// Sweep directories (each with spec.toml and runs.log.csv or runs.csv: a sweep still
        /// running counts with its finished runs); the first is the reference of Δe_v.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, default_value = "sweep-compare")]
        out: PathBuf,
    },
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s
        .split_once('/')
        .ok_or_else(|| format!("`{s}`: expected I/N, e.g. 0/4"))?;
    let i: usize = i.parse().map_err(|_| format!("`{s}`: I is not a number"))?;
    let n: usize = n.parse().map_err(|_| format!("`{s}`: N is not a number"))?;
    if n == 0 || i >= n {
        return Err(format!("`{s}`: need 0 <= I < N"));
    }
    Ok((i, n))
}
