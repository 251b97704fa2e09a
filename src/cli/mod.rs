//! The command-line interface (clap): argument definitions and dispatch to the library.
//! Errors reach the user through `anyhow` with their full context.

use anyhow::{bail, Context};
use clap::{Parser, Subcommand, ValueEnum};
use dustmd::aggregate;
use dustmd::contact::{
    ContactModel, Damping, Detach, HertzNormal, JkrNormal, Normal, TnNormal, TnVariant, YieldLimit,
};
use dustmd::experiment::collide::{self, MonomerCollision};
use dustmd::experiment::run;
use dustmd::harness;
use dustmd::material::{Material, PairProperties};
use dustmd::output;
use dustmd::output::aggregate_io;
use dustmd::preset;
use dustmd::scene::Scene;
use dustmd::theory;
use std::path::PathBuf;
use std::process::ExitCode;

/// dustmd: molecular dynamics of dust aggregates (JKR-bonded micrometre spheres), checked
/// against LAMMPS and LIGGGHTS. SI units everywhere.
#[derive(Debug, Parser)]
#[command(name = "dustmd", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// Break rule of a JKR contact.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum DetachArg {
    /// break at δ < −δ_c (Wada, Dominik–Tielens, Seizinger)
    Displacement,
    /// break at the force minimum δ = −δ_po (LAMMPS `jkr`)
    Force,
}

/// `dustmd fit` models.
#[derive(Debug, Subcommand)]
pub enum FitCommand {
    /// Fit the Thornton–Ning yield velocity v_y to measured e(v) (textbook closed form,
    /// Thornton & Ning 1998); plots data, fit and the asymptote 1.185 (v/v_y)^(-1/4).
    ThorntonNing {
        /// CSV with columns v (or velocity, m/s), e_v (or e_v_mean; else e or e_mean) and optionally sigma/e_v_err
        /// (or e_err2, a 2σ error, halved) — a sweep's summary.csv works as it is.
        data: PathBuf,
        /// Directory for the plot tn_fit.svg.
        #[arg(long, default_value = ".")]
        out: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Fit e = a v^b in a velocity window.
    PowerLaw {
        /// CSV as for thornton-ning.
        data: PathBuf,
        /// Window [v_min, v_max] (m/s).
        #[arg(long, num_args = 2, default_values_t = [0.0, f64::INFINITY])]
        window: Vec<f64>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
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
    /// Compare finished sweeps that differ in one thing (body size, a model or preparation
    /// choice): per speed e_v ± 2σ, outcomes, inter-body contacts, channel shares and Δe_v
    /// against the first; writes OUT/compare.txt, compare.csv and e_v_vs_size.svg.
    Compare {
        /// Finished sweep directories (each with spec.toml and runs.csv); the first is the
        /// reference of Δe_v.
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

/// Contact model family of `collide`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum ModelArg {
    /// JKR normal force only (detach and damping from the flags)
    Jkr,
    /// preset seizinger_silicate: JKR (displacement), Wada sliding/rolling/twisting with
    /// m_s = 2.5, m_r = 8, m_t = 1, viscoelastic damping T_vis = 1.25e-11 s
    Wada,
    /// preset lammps_silica: JKR (force), mindlin (mu_s = 0.5), rolling sds (k = 4F_c/R,
    /// mu = 2 xi_crit/R), twisting marshall, no damping — what `pair_style granular` runs
    Lammps,
}

/// Normal force law of `collide`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum NormalArg {
    /// JKR adhesion (Wada et al. 2007 form), break rule from --detach
    Jkr,
    /// Hertz, no adhesion
    Hertz,
    /// Thornton–Ning elastic–perfectly-plastic; needs --yield-ratio or --yield-stress
    ThorntonNing,
}

/// Thornton–Ning implementation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TnVariantArg {
    /// Thornton & Ning (1998): no adhesion, Hertz unloading with R_p = 4E*a_max³/(3F_max);
    /// e(v) has a closed form
    Textbook,
    /// exactly what LIGGGHTS 3.8 `model thornton_ning` computes: incremental, adhesive with
    /// w = 2γ, a_y = ratio·r_i, no normal damping
    Liggghts,
}

/// Trajectory format (`--dump-format`).
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum DumpFormatArg {
    /// extended XYZ with cell (Lattice + Origin), id, type, radius, vel/velo, omega
    Xyz,
    /// LAMMPS text dump: ITEM: ATOMS id type x y z radius vx vy vz omegax omegay omegaz
    LammpsDump,
}

/// Length unit of trajectories and dumps (`--length-unit`).
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum LengthUnitArg {
    /// metre
    M,
    /// micrometre (velocities stay m/s = µm/µs, angular velocities rad/s, time s)
    Um,
}

fn dump_options(
    format: Option<DumpFormatArg>,
    unit: Option<LengthUnitArg>,
) -> output::dump::DumpOptions {
    use output::dump::{DumpFormat, DumpOptions};
    DumpOptions {
        format: match format {
            Some(DumpFormatArg::LammpsDump) => DumpFormat::LammpsDump,
            _ => DumpFormat::Xyz,
        },
        length_unit: length_unit(unit),
    }
}

fn length_unit(unit: Option<LengthUnitArg>) -> output::dump::LengthUnit {
    match unit {
        Some(LengthUnitArg::Um) => output::dump::LengthUnit::Micrometre,
        _ => output::dump::LengthUnit::Metre,
    }
}

/// Reference code of `dustmd decks`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum CodeArg {
    /// LAMMPS 29 Sep 2021 (`lmp`)
    Lammps,
    /// LIGGGHTS-PUBLIC 3.8.0 (`liggghts`)
    Liggghts,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one scene file; writes summary.json and energy.csv to --out.
    Run {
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
    },
    /// Collide two silica monomers at a relative speed and report outcome and restitution.
    ///
    /// The default time step is min(0.005 × fastest oscillation period, 0.005 × δ_c / v):
    /// 200 steps per period of the stiffest spring, and a pair moves at most 0.5 % of the JKR
    /// critical separation per step (for v = 0.1 m/s: 6.9e-12 s). The rebound error of
    /// velocity Verlet is first order in dt at the break; use --dt to set it.
    ///
    /// Thornton–Ning (physics.md §6): `--normal thornton-ning --yield-ratio 0.03` (or
    /// `--yield-stress 1.06e9`) is the textbook model, whose e(v) has a closed form printed
    /// next to the result; add `--tn-variant liggghts` for the LIGGGHTS 3.8 law (adhesive with
    /// w = 2γ; `--surface-energy 0` removes adhesion). Its default dt uses the yield overlap
    /// δ_y = a_y²/R in place of δ_c.
    Collide {
        /// Relative speed v (m/s).
        #[arg(long, default_value_t = 0.1)]
        velocity: f64,
        /// Impact parameter b (m), 0 = head-on; b < 2r.
        #[arg(long, default_value_t = 0.0)]
        impact_parameter: f64,
        /// Contact model family.
        #[arg(long, value_enum, default_value_t = ModelArg::Jkr)]
        model: ModelArg,
        /// Normal force law (replaces the family's normal slot).
        #[arg(long, value_enum)]
        normal: Option<NormalArg>,
        /// JKR break rule [default: displacement for jkr and wada, force for lammps].
        #[arg(long, value_enum)]
        detach: Option<DetachArg>,
        /// Thornton–Ning variant [default: textbook].
        #[arg(long, value_enum)]
        tn_variant: Option<TnVariantArg>,
        /// Thornton–Ning yield radius over the monomer radius, a_y = ratio·r, 0 < ratio <= 1
        /// (LIGGGHTS coefficientYieldRatio; ratio 0.03 gives p_y = 1.06 GPa for silica).
        #[arg(long)]
        yield_ratio: Option<f64>,
        /// Thornton–Ning limiting contact pressure p_y (Pa), textbook variant only;
        /// a_y = πRp_y/(2E*).
        #[arg(long)]
        yield_stress: Option<f64>,
        /// Surface energy of ONE surface γ (J/m²) [default: silica 0.020]; JKR uses γ, the
        /// liggghts Thornton–Ning variant w = 2γ, the textbook variant and Hertz ignore it.
        #[arg(long)]
        surface_energy: Option<f64>,
        /// Normal damping: `none` or `viscoelastic:<T_vis seconds>` (η = 2 T_vis E*/ν²),
        /// e.g. viscoelastic:1.25e-11 [default: none, or the preset's].
        #[arg(long)]
        damping: Option<String>,
        /// Time step (s); default: see above.
        #[arg(long)]
        dt: Option<f64>,
        /// Initial surface gap (m) [default: 2e-11 for monomers, 1e-8 for aggregates (between
        /// the closest monomers)].
        #[arg(long)]
        gap: Option<f64>,
        /// Monomers only: a contact still alive this many normal periods after forming counts
        /// as stuck [default: 20].
        #[arg(long)]
        stick_periods: Option<f64>,
        /// Aggregates only: worker threads of the force pass (results are bit-identical for
        /// any value) [default: 1].
        #[arg(long)]
        threads: Option<usize>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
        /// Aggregate collision: projectile aggregate file (from `dustmd generate`); needs
        /// --target. The bodies collide along x in the centre-of-mass frame.
        #[arg(long, requires = "target")]
        projectile: Option<PathBuf>,
        /// Aggregate collision: target aggregate file.
        #[arg(long, requires = "projectile")]
        target: Option<PathBuf>,
        /// Aggregate collision: rotate both bodies uniformly at random (SO(3)) from this seed;
        /// without it the orientations of the files are kept.
        #[arg(long)]
        orientation_seed: Option<u64>,
        /// Aggregate collision: simulated time after first contact that counts as stuck (s)
        /// [default: derived from the bodies' size and v: 60 body crossing times + the time
        /// to open 10 nm at 5 % of v (see the README, "Stop rules")].
        #[arg(long)]
        time_cap: Option<f64>,
        /// Aggregate collision: write the dissipation channels over time to this CSV.
        #[arg(long)]
        channels: Option<PathBuf>,
        /// Write a trajectory (extended XYZ with cell, for OVITO, ASE, ParaView; or
        /// --dump-format lammps-dump) to this file.
        #[arg(long)]
        dump: Option<PathBuf>,
        /// Aggregate collision: steps between trajectory frames (>= 1) [default: 1000].
        #[arg(long)]
        dump_every: Option<u64>,
        /// Refuse (exit 2, nothing printed or written) a collision whose energy drift
        /// max |E(t) - E(0)| exceeds 1e-2 of its unit (E_break for monomers, K0 for
        /// aggregates); without it a warning goes to stderr.
        #[arg(long)]
        strict: bool,
        /// Trajectory format [default: xyz]; needs --dump.
        #[arg(long, value_enum, requires = "dump")]
        dump_format: Option<DumpFormatArg>,
        /// Length unit of the trajectory (positions, radius, cell) [default: m]; OVITO's
        /// cluster and coordination analysis need um. Needs --dump.
        #[arg(long, value_enum, requires = "dump")]
        length_unit: Option<LengthUnitArg>,
    },
    /// What accuracy costs in time: ladders of time steps (and Verlet skins) on a head-on
    /// monomer pair and an aggregate collision; errors of e, v_out and the largest tension
    /// against the closed form or the finest rung, energy drift, steps, wall time, observed
    /// order of convergence, and where collide's default dt sits (see the README).
    Accuracy {
        /// Accuracy spec (TOML, version = 1, [pair] and/or [aggregate]); default: the built-in
        /// reference_inputs/accuracy/default.toml.
        #[arg(value_name = "SCENE")]
        scene: Option<PathBuf>,
        /// Also write the report as JSON to this file.
        #[arg(long, value_name = "FILE")]
        json: Option<PathBuf>,
        /// Directory for accuracy.txt and the error-against-cost plots accuracy_<case>.svg.
        #[arg(long, default_value = "accuracy")]
        out: PathBuf,
    },
    /// Benchmarks on fixed scenes. Timings on shared machines are noisy: configurations are
    /// measured in interleaved rounds (fastest kept) and only ratios within one run count.
    Bench {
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
    },
    /// Generate an aggregate of silica monomers (r = 0.6 µm) and write it to a file; reports N,
    /// the filling factor from the gyration radius and from an inner sphere, and the
    /// coordination number. Contacts are placed at the JKR equilibrium overlap δ0.
    Generate(GenerateArgs),
    /// e(v) sweep of aggregate collisions: samples × orientations × velocities from a spec file
    /// (format in the README). Writes runs.csv (one row per run: outcome, e_v, e, inter-body
    /// contacts, channels, drift), summary.csv (per velocity: mean e_v and e with 2σ errors of
    /// the mean, outcome counts), fits.json (power laws e_v = a v^b in the spec's windows,
    /// default the reference study's [0.01, 0.07] and [0.05, 0.33] m/s), e_v.svg, outcomes.svg,
    /// channels.svg and channels/<run>.csv. `--estimate` prints what a spec costs first.
    /// Interrupted sweeps continue with --resume; `--shard I/N` runs one slice (e.g. a SLURM
    /// array task) and `dustmd sweep merge DIR...` joins the slices.
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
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
    },
    /// Write the LAMMPS or LIGGGHTS input deck of a scene (validation harness, issue 4).
    ///
    /// Writes DIR/in.NAME (input script) and DIR/NAME.data (atom_style sphere data file of the
    /// scene's initial state: one atom type per body), atomically. Run it with
    /// `cd DIR && lmp -in in.NAME` (or `liggghts -in in.NAME`); it writes NAME.out: a title line
    /// `# dustmd v1 <code>: step time b1_x ... b1_vz [fx1 fy1 fz1] [overlap fn1]`, one row per
    /// --print-every steps (SI units), the final state, and `# end steps=N [max_tension=..]`.
    ///
    /// The deck runs the scene's dt for its [run] length (steps, duration/dt, or max_steps for
    /// stop = "separated"). Only the effects the scene enables are written; what the code cannot
    /// express is refused with the slot named: LAMMPS takes normal jkr (detach = "force") or
    /// hertz, damping none/constant/viscoelastic, sliding mindlin, rolling sds, twisting
    /// marshall/sds; LIGGGHTS takes normal hertz (no damping, no tangential slots) or, with
    /// --tn-yield-ratio, its thornton_ning model in place of the scene's normal slot.
    ///
    /// Example: dustmd decks reference_inputs/scenes/headon_force.toml --code lammps --out decks/
    Decks {
        /// Scene file (TOML, version = 1).
        scene: PathBuf,
        /// Reference code the deck is for.
        #[arg(long, value_enum)]
        code: CodeArg,
        /// Output directory (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Deck name (files in.NAME, NAME.data, NAME.out); default: the scene file's stem.
        #[arg(long)]
        name: Option<String>,
        /// Print a row every N steps (default: every step up to 20000 steps, then sparser).
        #[arg(long)]
        print_every: Option<u64>,
        /// LAMMPS: also write a trajectory NAME.lammpstrj every N steps (and at step 0), the
        /// LAMMPS text dump `dustmd analyse` reads (id type x y z radius vx vy vz omegax omegay
        /// omegaz, 17 digits, sorted by id).
        #[arg(long)]
        dump_every: Option<u64>,
        /// LIGGGHTS thornton_ning: coefficientYieldRatio, a_y = ratio * r_i, in [0, 1].
        #[arg(long)]
        tn_yield_ratio: Option<f64>,
        /// LIGGGHTS thornton_ning: surface energy gamma of ONE surface, J/m^2 (written as
        /// surfaceEnergy = 2 gamma); default: the scene material's.
        #[arg(long)]
        tn_surface_energy: Option<f64>,
        /// LIGGGHTS thornton_ning: coefficientRestitution, required by LIGGGHTS but only used by
        /// its tangential model (0.05 < e <= 1).
        #[arg(long, default_value_t = 0.9)]
        tn_restitution: f64,
        /// LIGGGHTS thornton_ning: coefficientFriction (required; 0 switches the tangential force
        /// off, which a scene without a sliding slot needs).
        #[arg(long, default_value_t = 0.0)]
        tn_friction: f64,
    },
    /// Fit continuum models to measured e(v): `fit thornton-ning data.csv`, `fit power-law`.
    Fit {
        #[command(subcommand)]
        model: FitCommand,
    },
    /// Cross-code validation: run the reference cases of reference_inputs/cases/ and compare
    /// the engine with the outputs recorded from LAMMPS/LIGGGHTS and with the closed forms.
    ///
    /// Prints a table (case, quantity, engine, reference, difference, tolerance, pass) and the
    /// worst relative difference per case; exits 1 when any check fails. --recorded needs no
    /// external code; --live (the default when lmp and liggghts exist) also re-runs the codes
    /// and checks they still reproduce their recordings. Progress lines go to stderr.
    Crosscheck {
        /// Also re-run the reference codes (fails when one is missing).
        #[arg(long, conflicts_with = "recorded")]
        live: bool,
        /// Compare with the recorded outputs only.
        #[arg(long)]
        recorded: bool,
        /// Only this case (a directory name under --cases-dir).
        #[arg(long)]
        case: Option<String>,
        /// Also write the checks as JSON (one object per check) to this file.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Directory of the cases.
        #[arg(long, default_value = harness::cases::CASES_DIR)]
        cases_dir: PathBuf,
    },
    /// Reference outputs of the validation cases.
    Refs {
        #[command(subcommand)]
        command: RefsCommand,
    },
    /// Outcome, fragments, e and e_v of a two-body collision from a LAMMPS text dump (atom type
    /// 1 = projectile, 2 = target; columns by name: id type x y z vx vy vz omegax omegay omegaz
    /// [radius|diameter]), measured as `collide` measures them: the last frame (or --frame)
    /// against the first (impact speed and rotation before). Fragments: pairs closer than
    /// r_i + r_j + the JKR break distance of the material. Works on what `lmp` writes for a
    /// deck of `dustmd decks` and on `collide --dump-format lammps-dump`.
    Analyse {
        /// LAMMPS text dump (units si, or see --length-unit).
        dump: PathBuf,
        /// Frame to analyse (0-based) [default: the last].
        #[arg(long)]
        frame: Option<usize>,
        /// Impact speed v_in (m/s) [default: the relative centre-of-mass speed of the bodies in
        /// the first frame]; needed for a one-frame dump.
        #[arg(long)]
        velocity: Option<f64>,
        /// Material preset (masses from the radius and its density; break distance).
        #[arg(long, default_value = "silica")]
        material: String,
        /// Density (kg/m^3) [default: the material's, silica 2650].
        #[arg(long)]
        density: Option<f64>,
        /// Surface energy of ONE surface γ (J/m^2) [default: the material's, silica 0.020].
        #[arg(long)]
        surface_energy: Option<f64>,
        /// Monomer radius (m) for dumps without a radius or diameter column [default: the
        /// material's, silica 0.6e-6].
        #[arg(long)]
        radius: Option<f64>,
        /// JKR break rule of the contact criterion [default: force, LAMMPS `jkr`].
        #[arg(long, value_enum)]
        detach: Option<DetachArg>,
        /// Length unit of a dump without `ITEM: UNITS` [default: m]; um for dustmd's
        /// --length-unit um (velocities m/s, angular velocities rad/s).
        #[arg(long, value_enum)]
        length_unit: Option<LengthUnitArg>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Analytic numbers of the default silica material: F_c, a0, δ0, δ_c, δ_po, E_break,
    /// v_stick for both detach rules, k_n, t_c, normal and sliding periods.
    Theory {
        /// Print JSON (snake_case keys, SI units) instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// `dustmd refs`.
#[derive(Debug, Subcommand)]
pub enum RefsCommand {
    /// Regenerate the decks and the recorded outputs of the cases with the live codes (lmp,
    /// liggghts) and report per file: unchanged, or changed with the largest relative change of
    /// any number. Updating every case also re-records the parser fixtures in
    /// tests/fixtures/harness/ when that directory exists.
    Update {
        /// Only this case.
        #[arg(long)]
        case: Option<String>,
        /// Directory of the cases.
        #[arg(long, default_value = harness::cases::CASES_DIR)]
        cases_dir: PathBuf,
        /// Re-record instead the self-regression gate of the Wada model
        /// (reference_inputs/regression/wada2000: dustmd's own aggregate collisions and their
        /// one-ulp spread) and print what changed.
        #[arg(long, conflicts_with = "case")]
        regression: bool,
        /// Perturbed copies per speed that measure the spread (with --regression).
        #[arg(long, default_value_t = 2, requires = "regression")]
        copies: usize,
    },
}

/// Flags of `dustmd generate`.
#[derive(Debug, clap::Args)]
pub struct GenerateArgs {
    /// lattice (close-packed, sites kept with probability p), bpca, bcca (N = 2^k),
    /// bam1, bam2 (Shen, Draine & Johnson 2008).
    #[arg(value_enum)]
    pub kind: GeneratorArg,
    /// Number of monomers (lattice: grown to about N).
    #[arg(long, conflicts_with = "diameter")]
    pub monomers: Option<usize>,
    /// Outer diameter D (m): lattice: monomers inside the sphere of diameter D;
    /// bpca/bam: grown until 2 (max |x - x_cm| + r) >= D. Not for bcca.
    #[arg(long)]
    pub diameter: Option<f64>,
    /// Lattice only: target filling factor φ (keep probability p = φ / 0.7408); default:
    /// the full lattice.
    #[arg(long)]
    pub filling: Option<f64>,
    /// Lattice only: close packing.
    #[arg(long, value_enum)]
    pub packing: Option<PackingArg>,
    /// Seed of the random stream (ChaCha20): same seed, same file.
    #[arg(long)]
    pub seed: u64,
    /// Output file; .xyz/.extxyz writes extended XYZ, anything else the dustmd format.
    #[arg(long)]
    pub out: PathBuf,
    /// File format (overrides the extension).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Aggregate generator.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum GeneratorArg {
    Lattice,
    Bpca,
    Bcca,
    Bam1,
    Bam2,
}

/// Close packing of a lattice aggregate.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PackingArg {
    Hcp,
    Fcc,
}

/// Aggregate file format.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum FormatArg {
    /// dustmd's own text format
    Dustmd,
    /// extended XYZ (OVITO, ASE)
    Extxyz,
}

fn generate_command(a: &GenerateArgs) -> anyhow::Result<aggregate::report::Report> {
    use aggregate::{Geometry, Kind, Packing, Size, Spec};
    let GenerateArgs {
        kind,
        monomers,
        diameter,
        filling,
        packing,
        seed,
        ref out,
        format,
        ..
    } = *a;
    let kind = match kind {
        GeneratorArg::Lattice => Kind::Lattice {
            packing: match packing {
                Some(PackingArg::Fcc) => Packing::Fcc,
                _ => Packing::Hcp,
            },
            filling,
        },
        other => {
            if filling.is_some() || packing.is_some() {
                bail!("--filling and --packing are for `generate lattice` only");
            }
            match other {
                GeneratorArg::Bpca => Kind::Bpca,
                GeneratorArg::Bcca => Kind::Bcca,
                GeneratorArg::Bam1 => Kind::Bam1,
                _ => Kind::Bam2,
            }
        }
    };
    let size = match (monomers, diameter) {
        (Some(n), None) => Size::Monomers(n),
        (None, Some(d)) => Size::Diameter(d),
        _ => bail!("give --monomers N or --diameter D (m)"),
    };
    let spec = Spec {
        kind,
        size,
        seed,
        geometry: Geometry::equilibrium(&Material::SILICA),
    };
    let format = format.map(|f| match f {
        FormatArg::Dustmd => aggregate_io::Format::Native,
        FormatArg::Extxyz => aggregate_io::Format::ExtendedXyz,
    });
    let (_, report) = aggregate::report::generate_to_file(&spec, out, format)?;
    Ok(report)
}

/// Normal slot of `collide` from its flags.
fn collide_normal(
    normal: NormalArg,
    detach: Detach,
    tn_variant: Option<TnVariantArg>,
    yield_ratio: Option<f64>,
    yield_stress: Option<f64>,
) -> anyhow::Result<Normal> {
    if normal != NormalArg::ThorntonNing {
        if tn_variant.is_some() || yield_ratio.is_some() || yield_stress.is_some() {
            bail!(
                "--tn-variant, --yield-ratio and --yield-stress belong to --normal thornton-ning"
            );
        }
        return Ok(match normal {
            NormalArg::Hertz => Normal::Hertz(HertzNormal),
            _ => Normal::Jkr(JkrNormal { detach }),
        });
    }
    let variant = match tn_variant.unwrap_or(TnVariantArg::Textbook) {
        TnVariantArg::Textbook => TnVariant::Textbook,
        TnVariantArg::Liggghts => TnVariant::Liggghts,
    };
    let yield_limit = match (yield_ratio, yield_stress) {
        (Some(q), None) => YieldLimit::Ratio(q),
        (None, Some(p)) => YieldLimit::Stress(p),
        _ => bail!(
            "--normal thornton-ning needs exactly one of --yield-ratio (a_y/r, 0 < ratio <= 1) and --yield-stress (p_y in Pa, textbook only)"
        ),
    };
    Ok(Normal::ThorntonNing(TnNormal {
        variant,
        yield_limit,
    }))
}

fn parse_damping(s: &str, material: &Material) -> anyhow::Result<Damping> {
    if s == "none" {
        return Ok(Damping::None);
    }
    if let Some(t) = s.strip_prefix("viscoelastic:") {
        let t_vis: f64 = t
            .parse()
            .with_context(|| format!("--damping {s}: T_vis `{t}` is not a number (seconds)"))?;
        if !(t_vis.is_finite() && t_vis >= 0.0) {
            bail!("--damping {s}: T_vis must be >= 0 s");
        }
        let p = PairProperties::same(material);
        return Ok(Damping::Viscoelastic {
            eta: Damping::eta_from_t_vis(t_vis, p.effective_modulus, material.poisson_ratio),
        });
    }
    bail!("--damping `{s}`: valid values are `none` or `viscoelastic:<T_vis in s>` (e.g. viscoelastic:1.25e-11)")
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Run {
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
        } => {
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
            let checkpoint_path = out.join(dustmd::engine::checkpoint::FILE_NAME);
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
            let res = pool
                .install(|| {
                    run::run_scene_with(
                        &sc,
                        threads > 1,
                        !json,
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
        Command::Collide {
            velocity,
            impact_parameter,
            model: family,
            normal,
            detach,
            tn_variant,
            yield_ratio,
            yield_stress,
            surface_energy,
            damping,
            dt,
            gap,
            stick_periods,
            threads,
            json,
            projectile,
            target,
            orientation_seed,
            time_cap,
            channels,
            dump,
            dump_every,
            strict,
            dump_format,
            length_unit,
        } => {
            let aggregate_mode = projectile.is_some();
            let (mode, other) = if aggregate_mode {
                (
                    "an aggregate collision (--projectile/--target)",
                    "monomer pairs",
                )
            } else {
                (
                    "a monomer pair",
                    "aggregate collisions (--projectile/--target)",
                )
            };
            let only_other: &[(&str, bool)] = if aggregate_mode {
                &[("--stick-periods", stick_periods.is_some())]
            } else {
                &[
                    ("--orientation-seed", orientation_seed.is_some()),
                    ("--time-cap", time_cap.is_some()),
                    ("--channels", channels.is_some()),
                    ("--dump", dump.is_some()),
                    ("--dump-every", dump_every.is_some()),
                    ("--threads", threads.is_some()),
                ]
            };
            if let Some((flag, _)) = only_other.iter().find(|f| f.1) {
                bail!("{flag} applies to {other} only; this is {mode}");
            }
            if dump_every.is_some() && dump.is_none() {
                bail!("--dump-every needs --dump FILE");
            }
            if dump_every == Some(0) {
                bail!("--dump-every 0: the steps between frames must be >= 1");
            }
            if let Some(n) = threads {
                dustmd::engine::simulation::check_threads("--threads", n)?;
            }
            if matches!(normal, Some(NormalArg::Hertz)) && detach.is_some() {
                bail!("--detach applies to the JKR normal slot only (Hertz has no adhesion and no break rule)");
            }
            if let Some(g) = gap {
                if !(g.is_finite() && g >= 0.0) {
                    bail!("--gap {g:e}: the initial surface gap must be >= 0 m (finite)");
                }
            }
            let dump_every = dump_every.unwrap_or(1000);
            let mut material = Material::SILICA;
            if let Some(g) = surface_energy {
                if let Err(valid) = Material::check_field("surface_energy", g) {
                    bail!("--surface-energy {g}: out of range (valid: {valid})");
                }
                material.surface_energy = g;
            }
            let mut model = match family {
                ModelArg::Jkr => ContactModel::jkr(Detach::Displacement),
                ModelArg::Wada => preset::seizinger_silicate().model_for(&material),
                ModelArg::Lammps => preset::lammps_silica().model_for(&material),
            };
            let family_detach = match model.normal {
                Normal::Jkr(JkrNormal { detach }) => detach,
                _ => Detach::Displacement,
            };
            let detach = match detach {
                Some(DetachArg::Displacement) => Detach::Displacement,
                Some(DetachArg::Force) => Detach::Force,
                None => family_detach,
            };
            model.normal = collide_normal(
                normal.unwrap_or(NormalArg::Jkr),
                detach,
                tn_variant,
                yield_ratio,
                yield_stress,
            )?;
            if let Err((_, msg, valid)) = model.check_material(&material) {
                bail!("--surface-energy {msg} (valid: {valid})");
            }
            if let Some(d) = &damping {
                model.damping = parse_damping(d, &material)?;
            }
            if let (Some(pa), Some(ta)) = (&projectile, &target) {
                let load = |p: &PathBuf| {
                    aggregate_io::load(p)
                        .with_context(|| format!("reading aggregate {}", p.display()))
                };
                let (a, b) = (load(pa)?, load(ta)?);
                let rot = |which: u64| match orientation_seed {
                    Some(s) => {
                        aggregate::SeededRng::new(s.wrapping_mul(2).wrapping_add(which)).rotation()
                    }
                    None => nalgebra::UnitQuaternion::identity(),
                };
                let sys_dt = dt.unwrap_or_else(|| {
                    dustmd::experiment::aggregate_collision::default_dt(&material, &model, velocity)
                });
                let derived = dustmd::experiment::aggregate_collision::stop_times(
                    &material,
                    &model,
                    &a.positions,
                    &b.positions,
                    velocity,
                );
                let c = dustmd::experiment::aggregate_collision::AggregateCollision {
                    material,
                    model,
                    projectile: a.positions,
                    target: b.positions,
                    orientation_projectile: rot(0),
                    orientation_target: rot(1),
                    velocity,
                    impact_parameter,
                    dt: sys_dt,
                    gap: gap.unwrap_or(1e-8),
                    time_cap: time_cap.unwrap_or(derived.time_cap),
                    hold_steps: 1000,
                    settle_time: derived.settle_time,
                    thresholds: Default::default(),
                    record_every: if channels.is_some() { 200 } else { 0 },
                    parallel: threads.unwrap_or(1) > 1,
                    dump: dump.clone().map(|path| output::dump::DumpTarget {
                        path,
                        every: dump_every,
                        options: dump_options(dump_format, length_unit),
                    }),
                };
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads.unwrap_or(1))
                    .build()
                    .context("building the thread pool")?;
                let mut meter = dustmd::output::progress::Meter::new("collide");
                let r = pool.install(|| {
                    dustmd::experiment::aggregate_collision::run_observed(
                        &c,
                        None,
                        strict,
                        &mut |p| {
                            meter.update(
                                p.step,
                                p.cap_step,
                                &format!(
                                    "t = {:.3e} s, {} contacts{}",
                                    p.time,
                                    p.contacts,
                                    if p.touched { "" } else { ", approaching" }
                                ),
                            )
                        },
                    )
                })?;
                meter.finish();
                if let Some(w) = r.energy_drift.warning("the aggregate collision") {
                    eprintln!("{w}");
                }
                if let Some(f) = &channels {
                    output::write_csv(f, &r.channels)?;
                }
                if json {
                    print!("{}", output::json_text(&r)?);
                } else {
                    println!(
                        "outcome            {} (stopped by {}, time cap {:.2e} s)",
                        r.outcome, r.stopped_by, r.time_cap
                    );
                    println!(
                        "bodies             {} + {} monomers, fragments {:?}",
                        r.n_projectile,
                        r.n_target,
                        &r.fragment_sizes[..r.fragment_sizes.len().min(5)]
                    );
                    println!(
                        "v_in, b            {:.4e} m/s, {:.3e} m",
                        r.v_in, r.impact_parameter
                    );
                    println!("e (with rotation)  {:.5}", r.e);
                    println!("e_v                {:.5}", r.e_v);
                    println!(
                        "dt, steps, time    {:.3e} s, {}, {:.4e} s",
                        r.dt, r.steps, r.time
                    );
                    let d = r.dissipated;
                    println!(
                        "dissipated (J)     hysteresis {:.3e}, damping {:.3e}, sliding {:.3e}, rolling {:.3e}, twisting {:.3e}",
                        d.hysteresis, d.damping, d.sliding, d.rolling, d.twisting
                    );
                    println!(
                        "energy budget      K0 = {:.4e} J, max |E(t)-E(0)| {:.2e} K0, final {:.2e} K0; wall {:.1} s",
                        r.initial_kinetic_energy,
                        r.energy_drift.max_abs,
                        r.energy_drift.final_drift,
                        r.wall_time_s
                    );
                }
                return Ok(ExitCode::SUCCESS);
            }
            let c = MonomerCollision {
                material,
                model,
                velocity,
                impact_parameter,
                dt,
                gap: gap.unwrap_or(2e-11),
                stick_periods: stick_periods.unwrap_or(20.0),
            };
            let r = collide::collide(&c)?;
            r.energy_drift.check("the monomer collision", strict)?;
            if let Some(w) = r.energy_drift.warning("the monomer collision") {
                eprintln!("{w}");
            }
            if json {
                print!("{}", output::json_text(&r)?);
            } else {
                println!("outcome            {}", r.outcome);
                println!("v_in               {:.6e} m/s", r.v_in);
                println!("v_out              {:.6e} m/s", r.v_out);
                println!("e (with rotation)  {:.6}", r.e);
                println!("e_v                {:.6}", r.e_v);
                println!("max tensile force  {:.6e} N", r.max_tensile_force);
                println!("max overlap        {:.4e} m", r.max_overlap);
                println!(
                    "contact time       {:.4e} s (stick cap {:.3e} s)",
                    r.contact_time, r.time_cap
                );
                println!("dt, steps          {:.3e} s, {}", r.dt, r.steps);
                let d = r.dissipated;
                println!(
                    "dissipated         hysteresis {:.4e} J, damping {:.4e} J, sliding {:.4e} J, rolling {:.4e} J, twisting {:.4e} J, stiffness change {:.4e} J",
                    d.hysteresis, d.damping, d.sliding, d.rolling, d.twisting, d.stiffness_change
                );
                let d = &r.energy_drift;
                println!(
                    "energy drift       max |E(t)-E(0)| {:.3e} {u}, final {:.3e} {u}, slope {:.3e} {u}",
                    d.max_abs,
                    d.final_drift,
                    d.slope,
                    u = d.unit
                );
                let tn_closed_form = matches!(
                    model.normal,
                    Normal::ThorntonNing(TnNormal {
                        variant: TnVariant::Textbook,
                        ..
                    })
                );
                if let Normal::ThorntonNing(TnNormal { variant, .. }) = model.normal {
                    let props = PairProperties::same(&material);
                    let p = dustmd::contact::PairParams::new(props, material.poisson_ratio, &model);
                    let tn = p.thornton_ning;
                    println!(
                        "thornton-ning      {}: p_y = {:.4e} Pa, a_y = {:.4e} m, w = {:.3e} J/m^2",
                        variant.name(),
                        tn.yield_stress,
                        tn.yield_radius,
                        tn.work_of_adhesion
                    );
                    if tn_closed_form && model.damping.is_none() && impact_parameter == 0.0 {
                        let vy = tn.yield_velocity(props.reduced_mass);
                        println!(
                            "closed form        v_y = {vy:.6} m/s, e(v) (Thornton & Ning 1998) = {:.6}",
                            theory::tn_restitution(velocity, vy)
                        );
                    }
                } else if model.damping.is_none()
                    && impact_parameter == 0.0
                    && family == ModelArg::Jkr
                    && matches!(model.normal, Normal::Jkr { .. })
                {
                    let th = theory::report(&material);
                    let vs = match detach {
                        Detach::Displacement => th.displacement.v_stick,
                        Detach::Force => th.force.v_stick,
                    };
                    let e_th = if velocity > vs {
                        (1.0 - (vs / velocity).powi(2)).sqrt()
                    } else {
                        0.0
                    };
                    println!(
                        "closed form        v_stick = {vs:.6} m/s ({}), e = sqrt(1 - (v_stick/v)^2) = {e_th:.6}",
                        detach_name(detach)
                    );
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench {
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
        } => {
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
                let r = dustmd::experiment::bench_lammps::vs_lammps(
                    vs_lammps_steps,
                    rounds.clamp(1, 5),
                    &mut |l| eprintln!("{l}"),
                )?;
                print!("{}", dustmd::experiment::bench_lammps::table(&r));
                if let Some(f) = &json {
                    output::write_json(f, &r)?;
                }
                return Ok(ExitCode::SUCCESS);
            }
            use dustmd::experiment::bench;
            let mut report = serde_json::Map::new();
            if effects || !scaling {
                let rows = bench::effect_costs(ball_radius, steps, rounds.max(1), &mut |l| {
                    eprintln!("{l}")
                })?;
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
        Command::Accuracy { scene, json, out } => {
            use dustmd::experiment::accuracy;
            let spec = match &scene {
                Some(p) => accuracy::AccuracySpec::from_file(p)?,
                None => accuracy::AccuracySpec::builtin()?,
            };
            let r = accuracy::run(&spec, &mut |line| eprintln!("{line}"))?;
            let text = accuracy::report_text(&r);
            print!("{text}");
            output::write_atomic(&out.join("accuracy.txt"), text.as_bytes())?;
            for c in [&r.pair, &r.aggregate].into_iter().flatten() {
                let svg = accuracy::plot(c).to_svg();
                output::write_atomic(
                    &out.join(format!("accuracy_{}.svg", c.case)),
                    svg.as_bytes(),
                )?;
            }
            if let Some(f) = &json {
                output::write_json(f, &r)?;
            }
            println!(
                "wrote {}/accuracy.txt, accuracy_*.svg{}",
                out.display(),
                json.map_or(String::new(), |f| format!(", {}", f.display()))
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Generate(a) => {
            let r = generate_command(&a)?;
            if a.json {
                print!("{}", output::json_text(&r)?);
            } else {
                print!("{}", r.text());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Sweep {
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
        } => {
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
                let jobs = jobs
                    .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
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
                    let opts = sweep::SweepOptions {
                        shard,
                        resume,
                        jobs,
                        strict,
                    };
                    let rows = sweep::run(&spec, &out, &opts)?;
                    (rows, spec, out, shard.is_none())
                }
            };
            let (rows, spec, out, complete) = rows;
            if complete {
                let summary = sweep::summarise(&spec, &rows);
                let fits = sweep::fits(&spec, &summary);
                print!("{}", sweep::summary_table(&summary, &fits));
                println!("wrote {}/runs.csv, summary.csv, fits.json, e_v.svg, outcomes.svg, channels.svg", out.display());
            } else {
                println!(
                    "shard done: {} runs in {}/runs.csv; join the shards with `dustmd sweep merge`",
                    rows.len(),
                    out.display()
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Analyse {
            dump,
            frame,
            velocity,
            material,
            density,
            surface_energy,
            radius,
            detach,
            length_unit: unit,
            json,
        } => {
            use dustmd::experiment::analyse;
            let Some(mut m) = Material::preset(&material) else {
                bail!(
                    "--material `{material}`: valid presets: {}",
                    Material::PRESETS.join(", ")
                );
            };
            if let Some(d) = density {
                m.density = d;
            }
            if let Some(g) = surface_energy {
                m.surface_energy = g;
            }
            let o = analyse::AnalyseOptions {
                material: m,
                detach: match detach {
                    Some(DetachArg::Displacement) => Detach::Displacement,
                    _ => Detach::Force,
                },
                radius,
                velocity,
                frame,
                length_unit: length_unit(unit),
                thresholds: Default::default(),
            };
            let r = analyse::analyse(&dump, &o)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&r)?);
            } else {
                print!("{}", analyse::report_text(&r));
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Decks {
            scene,
            code,
            out,
            name,
            print_every,
            dump_every,
            tn_yield_ratio,
            tn_surface_energy,
            tn_restitution,
            tn_friction,
        } => {
            let sc = Scene::from_file(&scene)?;
            let name = name.unwrap_or_else(|| {
                scene
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "scene".into())
            });
            let files = match code {
                CodeArg::Lammps => {
                    if tn_yield_ratio.is_some() || tn_surface_energy.is_some() {
                        bail!("--tn-yield-ratio/--tn-surface-energy are LIGGGHTS thornton_ning options; use --code liggghts");
                    }
                    if dump_every == Some(0) {
                        bail!("--dump-every 0: must be >= 1 step");
                    }
                    let mut o = harness::lammps::LammpsDeckOptions::named(&name);
                    o.print_every = print_every;
                    o.trajectory_every = dump_every;
                    harness::lammps::write_lammps_deck(&sc, &o)?.files()
                }
                CodeArg::Liggghts => {
                    if dump_every.is_some() {
                        bail!("--dump-every: LAMMPS decks only (--code lammps)");
                    }
                    let mut o = harness::liggghts::LiggghtsDeckOptions::named(&name);
                    o.print_every = print_every;
                    if let Some(yield_ratio) = tn_yield_ratio {
                        o.thornton_ning = Some(harness::liggghts::ThorntonNingDeckParams {
                            yield_ratio,
                            surface_energy_gamma: tn_surface_energy
                                .unwrap_or(sc.material.surface_energy),
                            restitution_dummy: tn_restitution,
                            friction_dummy: tn_friction,
                        });
                    } else if tn_surface_energy.is_some() {
                        bail!("--tn-surface-energy needs --tn-yield-ratio (thornton_ning)");
                    }
                    harness::liggghts::write_liggghts_deck(&sc, &o)?.files()
                }
            };
            for (file, text) in &files {
                let path = out.join(file);
                output::write_atomic(&path, text.as_bytes())?;
                println!("wrote {}", path.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Fit { model } => {
            use dustmd::experiment::fit;
            use dustmd::output::svg::{Plot, Series, Style, COLORS};
            match model {
                FitCommand::ThorntonNing { data, out, json } => {
                    let pts = fit::read_points(&data)?;
                    let Some(f) = fit::thornton_ning(&pts) else {
                        bail!(
                            "{}: need at least 2 rows with finite v and e",
                            data.display()
                        );
                    };
                    let vmin = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
                    let vmax = pts.iter().map(|p| p.0).fold(0.0, f64::max);
                    let (lo, hi) = (vmin.min(f.v_y) * 0.8, vmax * 1.25);
                    let grid = |g: &dyn Fn(f64) -> f64| -> Vec<(f64, f64, f64)> {
                        (0..=60)
                            .map(|k| {
                                let v = lo * (hi / lo).powf(k as f64 / 60.0);
                                (v, g(v), 0.0)
                            })
                            .collect()
                    };
                    let plot = Plot {
                        title: format!(
                            "Thornton–Ning fit: v_y = {:.4} ± {:.4} m/s",
                            f.v_y, f.v_y_err
                        ),
                        x_label: "impact speed v (m/s)".into(),
                        y_label: "e".into(),
                        x_log: true,
                        y_log: true,
                        series: vec![
                            Series {
                                name: "data".into(),
                                points: pts.iter().map(|&(v, e, s)| (v, e, 2.0 * s)).collect(),
                                style: Style::Points,
                                color: COLORS[0],
                            },
                            Series {
                                name: "Thornton–Ning".into(),
                                points: grid(&|v| theory::tn_restitution(v, f.v_y)),
                                style: Style::Line,
                                color: COLORS[1],
                            },
                            Series {
                                name: "1.185 (v/v_y)^-1/4".into(),
                                points: grid(&|v| theory::tn_restitution_asymptote(v, f.v_y))
                                    .into_iter()
                                    .filter(|p| p.0 > f.v_y)
                                    .collect(),
                                style: Style::Dashed,
                                color: COLORS[2],
                            },
                        ],
                    };
                    let svg = out.join("tn_fit.svg");
                    output::write_atomic(&svg, plot.to_svg().as_bytes())?;
                    if json {
                        print!("{}", output::json_text(&f)?);
                    } else {
                        println!(
                            "v_y = {:.6} ± {:.6} m/s from {} points, reduced chi2 {:.3}; plot {}",
                            f.v_y,
                            f.v_y_err,
                            f.points,
                            f.reduced_chi2,
                            svg.display()
                        );
                    }
                }
                FitCommand::PowerLaw { data, window, json } => {
                    let pts = fit::read_points(&data)?;
                    let Some(f) = fit::power_law(&pts, window[0], window[1]) else {
                        bail!(
                            "{}: need at least 3 rows with v in [{}, {}] and e > 0",
                            data.display(),
                            window[0],
                            window[1]
                        );
                    };
                    if json {
                        print!("{}", output::json_text(&f)?);
                    } else {
                        println!("e = ({:.5} ± {:.5}) v^({:.5} ± {:.5}) from {} points, reduced chi2 {:.3}", f.a, f.a_err, f.b, f.b_err, f.points, f.reduced_chi2);
                    }
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Crosscheck {
            live,
            recorded,
            case,
            json,
            cases_dir,
        } => {
            use harness::cases::command::{crosscheck, Source};
            let source = match (live, recorded) {
                (true, _) => Some(Source::Live),
                (_, true) => Some(Source::Recorded),
                _ => None,
            };
            let r = crosscheck(&cases_dir, case.as_deref(), source, json.as_deref())?;
            Ok(if r.passed() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
        Command::Refs {
            command:
                RefsCommand::Update {
                    case,
                    cases_dir,
                    regression,
                    copies,
                },
        } => {
            if regression {
                use dustmd::experiment::regression;
                if copies == 0 {
                    bail!("--copies 0: the spread needs at least 1 perturbed copy");
                }
                let dir = std::path::Path::new(regression::DIR);
                let old = regression::read(dir).ok();
                let new = regression::record(dir, copies, &mut |l| eprintln!("{l}"))?;
                print!("{}", regression::diff(old.as_ref(), &new));
                output::write_json(&dir.join("recorded.json"), &new)?;
                println!("wrote {}/recorded.json", dir.display());
                return Ok(ExitCode::SUCCESS);
            }
            harness::cases::command::refs_update(
                &cases_dir,
                case.as_deref(),
                Some(std::path::Path::new("tests/fixtures/harness")),
            )?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Theory { json } => {
            let r = theory::report(&Material::SILICA);
            if json {
                print!("{}", output::json_text(&r)?);
            } else {
                print!("{}", theory_text(&r));
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn detach_name(d: Detach) -> &'static str {
    d.name()
}

fn theory_text(r: &theory::TheoryReport) -> String {
    let u = r.energy_unit;
    let mut s = String::new();
    let mut line = |k: &str, v: String| s.push_str(&format!("{k:<34}{v}\n"));
    line(
        "material",
        format!(
            "silica r = {:.3e} m, rho = {} kg/m^3, gamma = {} J/m^2, E = {:.3e} Pa, nu = {}",
            r.material.radius,
            r.material.density,
            r.material.surface_energy,
            r.material.youngs_modulus,
            r.material.poisson_ratio
        ),
    );
    line(
        "R, E*, G*, m*",
        format!(
            "{:.4e} m, {:.5e} Pa, {:.5e} Pa, {:.5e} kg",
            r.reduced_radius, r.effective_modulus, r.effective_shear_modulus, r.reduced_mass
        ),
    );
    line(
        "pull-off force F_c = 3 pi gamma R",
        format!("{:.7e} N", r.pull_off_force),
    );
    line(
        "equilibrium radius a0",
        format!("{:.6e} m", r.equilibrium_radius),
    );
    line(
        "equilibrium overlap delta0",
        format!("{:.6e} m", r.equilibrium_overlap),
    );
    line(
        "critical separation delta_c",
        format!("{:.6e} m", r.critical_overlap),
    );
    line(
        "pull-off distance delta_po",
        format!("{:.6e} m", r.pull_off_distance),
    );
    line(
        "E_break (displacement)",
        format!("{:.6e} J = {:.4} F_c delta_c", r.e_break, r.e_break / u),
    );
    for (name, d) in [("displacement", &r.displacement), ("force", &r.force)] {
        line(
            &format!("detach = {name}"),
            format!(
                "W = {:.4} F_c delta_c, v_stick = {:.6} m/s, break energy {:.4} F_c delta_c",
                d.cycle_loss / u,
                d.v_stick,
                d.break_energy / u
            ),
        );
    }
    line(
        "normal stiffness k_n = 6/5 E* a0",
        format!("{:.5e} N/m", r.normal_stiffness),
    );
    line("t_c = sqrt(m delta_c / F_c)", format!("{:.5e} s", r.t_c));
    line("normal period", format!("{:.5e} s", r.normal_period));
    line(
        "sliding period (k_s = 8 G* a0)",
        format!("{:.5e} s", r.sliding_period),
    );
    line(
        "k_r, k_s, k_t (m = 1)",
        format!(
            "{:.5e} N/m, {:.5e} N/m, {:.5e} N m",
            r.rolling_stiffness, r.sliding_stiffness, r.twisting_stiffness
        ),
    );
    line("E_roll (m_r = 1)", format!("{:.5e} J", r.e_roll));
    line(
        "dt limit (JKR only)",
        format!("{:.4e} s", r.dt_limit_normal_only),
    );
    let tn = &r.thornton_ning;
    line(
        "Thornton-Ning, a_y/r",
        format!(
            "{}: p_y = {:.4e} Pa (liggghts, w = 2 gamma: {:.4e} Pa), a_y = {:.4e} m, delta_y = {:.4e} m",
            tn.yield_ratio, tn.yield_stress, tn.liggghts_yield_stress, tn.yield_radius, tn.yield_overlap
        ),
    );
    line(
        "  yield velocity v_y",
        format!("{:.6} m/s (textbook, no adhesion)", tn.yield_velocity),
    );
    line(
        "  e(v) closed form",
        tn.restitution
            .iter()
            .map(|[q, e]| format!("{q}: {e:.5}"))
            .collect::<Vec<_>>()
            .join(", ")
            + &format!(
                "  (v/v_y: e; asymptote {:.4} (v/v_y)^-1/4)",
                tn.asymptote_prefactor
            ),
    );
    s
}
