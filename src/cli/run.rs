//! `dustmd run`.

use super::args::{dump_options, DumpFormatArg, LengthUnitArg};
use anyhow::{bail, Context};
use dustmd::experiment::run;
use dustmd::output;
use dustmd::scene::Scene;
use std::path::PathBuf;
use std::process::ExitCode;

/// Run one scene file; writes summary.json and energy.csv to --out.
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// Scene file (TOML, version = 1; format in the README).
    scene: PathBuf,
    /// Output directory (created if missing).
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Worker threads (results are bit-identical for any value).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    json: bool,
    /// Write a trajectory every N steps and at the end: DIR/dump.xyz (extended XYZ with
    /// cell, for OVITO, ASE, ParaView) or DIR/dump.lammpstrj (--dump-format lammps-dump).
    #[arg(long)]
    dump_every: Option<u64>,
    /// Write the full state to OUT/checkpoint.bin every N steps (N >= 1; atomically,
    /// overwriting the previous one), to continue with --restart after an interruption.
    #[arg(long, value_name = "N")]
    checkpoint_every: Option<u64>,
    /// Continue from a checkpoint written by --checkpoint-every for the same scene: the
    /// final state, summary.json (but wall_time_s) and energy.csv are bit-identical to an
    /// uninterrupted run's.
    #[arg(long, value_name = "FILE")]
    restart: Option<PathBuf>,
    /// Refuse (exit 2, no files written) a run whose energy drift max |E(t) - E(0)|
    /// exceeds 1e-2 of its unit (E_break for JKR); without it a warning goes to stderr.
    #[arg(long)]
    strict: bool,
    /// Trajectory format [default: xyz]; needs --dump-every.
    #[arg(long, value_enum, requires = "dump_every")]
    dump_format: Option<DumpFormatArg>,
    /// Length unit of the trajectory (positions, radius, cell) [default: m]; OVITO's
    /// cluster and coordination analysis need um. Needs --dump-every.
    #[arg(long, value_enum, requires = "dump_every")]
    length_unit: Option<LengthUnitArg>,
}

pub fn execute(args: RunArgs) -> anyhow::Result<ExitCode> {
    let RunArgs {
        scene,
        out,
        threads,
        json,
        dump_every,
        checkpoint_every,
        restart,
        strict,
        dump_format,
        length_unit,
    } = args;
    dustmd::engine::simulation::check_threads("--threads", threads)?;
    if checkpoint_every == Some(0) {
        bail!("--checkpoint-every 0: valid values are integers >= 1 (steps between checkpoints)");
    }
    if let (Some(file), Some(_)) = (&restart, dump_every) {
        bail!(
            "--dump-every with --restart {}: a trajectory cannot be continued (the dump of the \
             interrupted run is only written when a run completes); leave out --dump-every",
            file.display()
        );
    }
    if dump_every == Some(0) {
        bail!("--dump-every 0: the steps between frames must be >= 1");
    }
    let sc = Scene::from_file(&scene)?;
    let checkpoint_path = out.join(dustmd::experiment::run::checkpoint::FILE_NAME);
    let dump_options = dump_options(dump_format, length_unit);
    let dump = dump_every.map(|every| output::dump::DumpTarget {
        path: out.join(dump_options.format.run_file_name()),
        every,
        options: dump_options,
    });
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .context("building the thread pool")?;
    let mut print_line = |line: &str| eprintln!("{line}");
    let res = pool
        .install(|| {
            run::run_scene_with(
                &sc,
                threads > 1,
                if json { None } else { Some(&mut print_line) },
                dump.as_ref(),
                run::Checkpoints {
                    every: checkpoint_every.map(|n| (checkpoint_path.as_path(), n)),
                    restart: restart.as_deref(),
                },
                strict,
            )
        })
        .with_context(|| format!("running {}", scene.display()))?;
    if let Some(w) = res
        .summary
        .energy_drift
        .as_ref()
        .and_then(|d| d.warning(&scene.display().to_string()))
    {
        eprintln!("{w}");
    }
    let energy_csv = out.join("energy.csv");
    if res.summary.energy_final.is_some() {
        output::write_csv(&energy_csv, &res.energy)?;
    } else if energy_csv.exists() {
        // no budget this run: a stale energy.csv of an earlier run must not pass for it
        std::fs::remove_file(&energy_csv)
            .with_context(|| format!("removing the stale {}", energy_csv.display()))?;
    }
    output::write_json(&out.join("summary.json"), &res.summary)?;
    if json {
        print!("{}", output::json_text(&res.summary)?);
    } else {
        let s = &res.summary;
        println!("scene       {}", s.scene);
        println!(
            "particles   {}   dt {:.4e} s   steps {}   stopped by {}",
            s.particles, s.dt, s.steps, s.stopped_by
        );
        println!(
            "contacts    live {}   made {}   broken {}",
            s.contacts_live, s.contacts_made, s.contacts_broken
        );
        println!(
            "max tension {:.6e} N   max overlap {:.4e} m",
            s.max_tensile_force, s.max_overlap
        );
        match &s.energy_drift {
            Some(d) => println!(
                "energy      max |E(t)-E(0)| {:.3e} {u}   final {:.3e} {u}   slope {:.3e} {u}   fluctuation {:.3e} {u}",
                d.max_abs,
                d.final_drift,
                d.slope,
                d.fluctuation,
                u = d.unit
            ),
            None => println!("energy      not booked ([run] energy = false)"),
        }
        for (b, body) in s.bodies.iter().enumerate() {
            let v = body.com_velocity;
            println!(
                "body {b}      {} monomers, v_com = ({:.6e}, {:.6e}, {:.6e}) m/s",
                body.monomers, v.x, v.y, v.z
            );
        }
        println!(
            "wrote       {}/summary.json{} ({:.2} s)",
            out.display(),
            if s.energy_final.is_some() {
                format!(", {}/energy.csv", out.display())
            } else {
                String::new()
            },
            s.wall_time_s
        );
    }
    Ok(ExitCode::SUCCESS)
}
