//! `dustmd bench`.

use dustmd::output;
use std::path::PathBuf;
use std::process::ExitCode;

/// Benchmarks on fixed scenes. Timings on shared machines are noisy: configurations are
/// measured in interleaved rounds (fastest kept) and only ratios within one run count.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Per-effect cost of the contact kernel (ns per contact-step) on an elastic hcp
    /// silica ball: normal, + damping, + sliding, + rolling, + twisting, each also with
    /// every slot group compiled in (what an empty slot would cost).
    /// (The default when --scaling is not given.)
    #[arg(long)]
    effects: bool,
    /// Monomer-steps/s of the full Wada model (with damping) for hcp balls of N ≈ 1e3,
    /// 1e4 and 1e5 monomers, on 1 thread and in a 2-thread pool, with the memory per monomer.
    #[arg(long)]
    scaling: bool,
    /// Radius of the benchmark ball (m); 5e-6 m ≈ 330 monomers.
    #[arg(long, default_value_t = 5e-6)]
    ball_radius: f64,
    /// Steps per round.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Interleaved rounds (the fastest is kept).
    #[arg(long, default_value_t = 5)]
    rounds: usize,
    /// Also write the results as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Run the same two-aggregate scene (≈2060 monomers, JKR + mindlin + sds + marshall,
    /// dt 5e-11 s) in serial `lmp` from the harness deck and print the throughput ratio,
    /// plus dustmd on 2 threads against two independent 1-thread runs at once.
    #[arg(long)]
    vs_lammps: bool,
    /// Steps per side of --vs-lammps (its rounds: --rounds, at most 5; the fastest of each
    /// side is kept).
    #[arg(long, default_value_t = 2000)]
    vs_lammps_steps: u64,
    /// The Wada/Seizinger target scene: two BAM2 aggregates of 5000 monomers each, head-on
    /// at 1 m/s, preset seizinger_silicate, dt 3e-10 s, 1 thread (--steps per round,
    /// --rounds fresh runs; fastest and median reported).
    #[arg(long)]
    bam2: bool,
    /// Monomers per aggregate of --bam2.
    #[arg(long, default_value_t = 5000)]
    bam2_monomers: usize,
    /// The study scene of the science campaign: two hcp lattice aggregates of 2e4 monomers each
    /// (filling 0.55), preset seizinger_silicate, dt 2e-10 s, head-on at 0.03 m/s,
    /// --study-steps per round, --rounds interleaved: monomer-steps/s on 1 thread booked and
    /// unbooked and on 2 threads, each with the lane kernel off and on, and on 1 thread with
    /// the monomers renumbered along a Morton curve; and two 1-thread runs at once (the
    /// machine's ceiling for 2 threads).
    #[arg(long)]
    study: bool,
    /// Monomers per aggregate of --study.
    #[arg(long, default_value_t = 20000)]
    study_monomers: usize,
    /// Steps per round of --study.
    #[arg(long, default_value_t = 200)]
    study_steps: u64,
}

pub fn execute(args: BenchArgs) -> anyhow::Result<ExitCode> {
    let BenchArgs {
        effects,
        scaling,
        ball_radius,
        steps,
        rounds,
        json,
        vs_lammps,
        vs_lammps_steps,
        bam2,
        bam2_monomers,
        study,
        study_monomers,
        study_steps,
    } = args;
    if study {
        use dustmd::experiment::bench;
        let r = bench::study_collision(study_monomers, study_steps, rounds.max(1), &mut |l| {
            eprintln!("{l}")
        })?;
        print!("{}", bench::study_table(&r));
        if let Some(f) = &json {
            output::write_json(f, &r)?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    if bam2 {
        use dustmd::experiment::bench;
        let r = bench::bam2_collision(bam2_monomers, steps, rounds.max(1), &mut |l| {
            eprintln!("{l}")
        })?;
        print!("{}", bench::bam2_table(&r));
        if let Some(f) = &json {
            output::write_json(f, &r)?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    if vs_lammps {
        let r = dustmd::harness::bench::vs_lammps(vs_lammps_steps, rounds.clamp(1, 5), &mut |l| {
            eprintln!("{l}")
        })?;
        print!("{}", dustmd::harness::bench::table(&r));
        if let Some(f) = &json {
            output::write_json(f, &r)?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    use dustmd::experiment::bench;
    let mut report = serde_json::Map::new();
    if effects || !scaling {
        let rows =
            bench::effect_costs(ball_radius, steps, rounds.max(1), &mut |l| eprintln!("{l}"))?;
        print!("{}", bench::effect_table(&rows));
        let mem = bench::memory_reports(ball_radius)?;
        print!("\n{}", bench::memory_table(&mem));
        report.insert("effects".into(), serde_json::to_value(&rows)?);
        report.insert("memory".into(), serde_json::to_value(&mem)?);
    }
    if scaling {
        let rows = bench::scaling(
            &[1_000, 10_000, 100_000],
            3e6,
            rounds.clamp(1, 3),
            &mut |l| eprintln!("{l}"),
        )?;
        print!("{}", bench::scaling_table(&rows));
        report.insert("scaling".into(), serde_json::to_value(&rows)?);
    }
    if let Some(f) = json {
        output::write_json(&f, &serde_json::Value::Object(report))?;
    }
    Ok(ExitCode::SUCCESS)
}
