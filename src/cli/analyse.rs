//! `dustmd analyse`.

use super::args::{length_unit, DetachArg, LengthUnitArg};
use anyhow::bail;
use dustmd::contact::Detach;
use dustmd::material::Material;
use std::path::PathBuf;
use std::process::ExitCode;

/// Outcome, fragments, e and e_v of a two-body collision from a LAMMPS text dump (atom type
/// 1 = projectile, 2 = target; columns by name: id type x y z vx vy vz omegax omegay omegaz
/// [radius|diameter]), measured as `collide` measures them: the last frame (or --frame)
/// against the first (impact speed and rotation before). Fragments: pairs closer than
/// r_i + r_j + the JKR break distance of the material. Works on what `lmp` writes for a
/// deck of `dustmd decks` and on `collide --dump-format lammps-dump`.
#[derive(Debug, clap::Args)]
pub struct AnalyseArgs {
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
}

pub fn execute(args: AnalyseArgs) -> anyhow::Result<ExitCode> {
    let AnalyseArgs {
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
    } = args;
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
