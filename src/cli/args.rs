//! Argument types shared by several subcommands.

use clap::ValueEnum;
use dustmd::contact::Detach;
use dustmd::output;

/// Break rule of a JKR contact.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum DetachArg {
    /// break at δ < −δ_c (Wada, Dominik–Tielens, Seizinger)
    Displacement,
    /// break at the force minimum δ = −δ_po (LAMMPS `jkr`)
    Force,
}

impl DetachArg {
    pub(super) fn detach(self) -> Detach {
        match self {
            DetachArg::Displacement => Detach::Displacement,
            DetachArg::Force => Detach::Force,
        }
    }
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

pub(super) fn dump_options(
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

pub(super) fn length_unit(unit: Option<LengthUnitArg>) -> output::dump::LengthUnit {
    match unit {
        Some(LengthUnitArg::Um) => output::dump::LengthUnit::Micrometre,
        _ => output::dump::LengthUnit::Metre,
    }
}
