//! `dustmd generate`.

use anyhow::bail;
use clap::ValueEnum;
use dustmd::aggregate;
use dustmd::material::Material;
use dustmd::output;
use dustmd::output::aggregate_io;
use std::path::PathBuf;
use std::process::ExitCode;

pub fn execute(a: GenerateArgs) -> anyhow::Result<ExitCode> {
    let r = generate_command(&a)?;
    if a.json {
        print!("{}", output::json_text(&r)?);
    } else {
        print!("{}", r.text());
    }
    Ok(ExitCode::SUCCESS)
}

/// Generate an aggregate of silica monomers (r = 0.6 µm) and write it to a file; reports N,
/// the filling factor from the gyration radius and from an inner sphere, and the
/// coordination number. Contacts are placed at the JKR equilibrium overlap δ0.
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

fn generate_command(a: &GenerateArgs) -> anyhow::Result<dustmd::experiment::generate::Report> {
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
    let (_, report) = dustmd::experiment::generate::generate_to_file(&spec, out, format)?;
    Ok(report)
}
