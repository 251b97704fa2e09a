//! `dustmd decks`.

use anyhow::bail;
use clap::ValueEnum;
use dustmd::harness;
use dustmd::output;
use dustmd::scene::Scene;
use std::path::PathBuf;
use std::process::ExitCode;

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
/// marshall/sds; LIGGGHTS takes normal hertz (no damping; optional cohesion sjkr/sjkr2) or
/// thornton_ning (variant liggghts, or --tn-yield-ratio in place of the scene's normal slot),
/// sliding history and rolling epsd2 (its `pair gran` family, docs/liggghts-family/SPEC.md).
///
/// Example: dustmd decks reference_inputs/scenes/headon_force.toml --code lammps --out decks/
#[derive(Debug, clap::Args)]
pub struct DecksArgs {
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
}

pub fn execute(args: DecksArgs) -> anyhow::Result<ExitCode> {
    let DecksArgs {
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
    } = args;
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
                    surface_energy_gamma: tn_surface_energy.unwrap_or(sc.material.surface_energy),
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

/// Reference code of `dustmd decks`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum CodeArg {
    /// LAMMPS 29 Sep 2021 (`lmp`)
    Lammps,
    /// LIGGGHTS-PUBLIC 3.8.0 (`liggghts`)
    Liggghts,
}
