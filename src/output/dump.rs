//! Trajectory dumps readable by OVITO, ASE and ParaView, one frame per call, in two formats:
//!
//! - **extended XYZ** (`Properties=id:I:1:type:I:1:pos:R:3:radius:R:1:vel:R:3:velo:R:3:omega:R:3`):
//!   the comment line carries the cell as `Lattice="Lx 0 0 0 Ly 0 0 0 Lz"` and
//!   `Origin="x0 y0 z0"` with `pbc="F F F"`, the time `Time=` (s), `step=`, and the units
//!   (`length_unit=`, `velocity_unit=m/s`, `omega_unit=rad/s`, `time_unit=s`). Velocities are
//!   written twice: `vel` (the name ASE's extended-XYZ documentation uses; ASE keeps it as
//!   `atoms.arrays["vel"]`) and `velo` (the name OVITO's XYZ reader maps to its Velocity
//!   property; `vel` becomes a user property there). No `species` column: OVITO maps both
//!   `species` and `type` to Particle Type.
//! - **LAMMPS text dump** (`ITEM: TIME`, `ITEM: TIMESTEP`, `ITEM: NUMBER OF ATOMS`,
//!   `ITEM: BOX BOUNDS ff ff ff`, `ITEM: ATOMS` [`LAMMPS_COLUMNS`]), what `lmp` writes for
//!   `dump ... custom ... id type x y z radius vx vy vz omegax omegay omegaz` with `units si`
//!   (and `dump_modify time yes`); `dustmd analyse` reads it back.
//!
//! `id` is the user's 1-based atom id (a scene's data-file ids, or the position in the input),
//! `type` = body index + 1 (one type per body, as in the LAMMPS decks).
//!
//! Cell: recomputed per frame, the axis-aligned box enclosing every sphere with a margin of
//! [`CELL_MARGIN_RADII`] largest radii on each side (non-periodic). OVITO refuses cells of
//! volume below its epsilon as "degenerate", which a micrometre aggregate in metres is: write
//! `LengthUnit::Micrometre` for OVITO's cluster and coordination analysis.
//!
//! Units: lengths (positions, radius, cell) in m or µm ([`LengthUnit`]); velocities always m/s
//! (= µm/µs), angular velocities rad/s, time s. Numbers are written with Rust's `{:e}`, the
//! shortest representation that parses back to the same f64 (lossless).
//!
//! Frames are appended to a temporary file that is renamed into place by [`Dump::finish`], so an
//! interrupted run leaves no half-written dump under the final name.

use crate::engine::system::Particles;
use crate::error::{Error, Result};
use nalgebra::Vector3;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Columns of the LAMMPS text dump (SI with [`LengthUnit::Metre`]).
pub const LAMMPS_COLUMNS: &str = "id type x y z radius vx vy vz omegax omegay omegaz";

/// Margin of the cell around the spheres, in largest monomer radii, on each side.
pub const CELL_MARGIN_RADII: f64 = 2.0;

/// Trajectory file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DumpFormat {
    /// Extended XYZ (OVITO, ASE, ParaView).
    #[default]
    Xyz,
    /// LAMMPS text dump (`dump custom`; OVITO, ASE, `dustmd analyse`).
    LammpsDump,
}

impl DumpFormat {
    /// Name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            DumpFormat::Xyz => "xyz",
            DumpFormat::LammpsDump => "lammps-dump",
        }
    }

    /// File name of `run`'s trajectory in its output directory.
    pub fn run_file_name(self) -> &'static str {
        match self {
            DumpFormat::Xyz => "dump.xyz",
            DumpFormat::LammpsDump => "dump.lammpstrj",
        }
    }
}

/// Unit of the lengths written (positions, radius, cell).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LengthUnit {
    /// Metre (SI).
    #[default]
    Metre,
    /// Micrometre (OVITO's cell check works at this scale).
    Micrometre,
}

impl LengthUnit {
    /// Name on the command line and in the file.
    pub fn name(self) -> &'static str {
        match self {
            LengthUnit::Metre => "m",
            LengthUnit::Micrometre => "um",
        }
    }

    /// Written value per metre (1 or 1e6).
    pub fn per_metre(self) -> f64 {
        match self {
            LengthUnit::Metre => 1.0,
            LengthUnit::Micrometre => 1e6,
        }
    }
}

/// Format and units of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DumpOptions {
    pub format: DumpFormat,
    pub length_unit: LengthUnit,
}

/// A trajectory to write: file, a frame every `every` steps, format and units.
#[derive(Debug, Clone, PartialEq)]
pub struct DumpTarget {
    pub path: PathBuf,
    pub every: u64,
    pub options: DumpOptions,
}

/// Axis-aligned cell of a frame (m): the box enclosing every sphere, widened by
/// [`CELL_MARGIN_RADII`] largest radii on each side. `(lo, hi)`; zero for no particles.
pub fn cell(p: &Particles) -> (Vector3<f64>, Vector3<f64>) {
    if p.is_empty() {
        return (Vector3::zeros(), Vector3::zeros());
    }
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    let mut r_max: f64 = 0.0;
    for (x, &r) in p.position.iter().zip(&p.radius) {
        lo = lo.inf(&x.add_scalar(-r));
        hi = hi.sup(&x.add_scalar(r));
        r_max = r_max.max(r);
    }
    let m = CELL_MARGIN_RADII * r_max;
    (lo.add_scalar(-m), hi.add_scalar(m))
}

/// An open trajectory.
pub struct Dump {
    path: PathBuf,
    file: BufWriter<tempfile::NamedTempFile>,
    frames: usize,
    options: DumpOptions,
    /// Atom ids in particle order; empty: 1..N.
    ids: Vec<u64>,
}

impl Dump {
    /// Start an extended-XYZ trajectory in metres, ids 1..N, that will be written to `path`.
    pub fn create(path: &Path) -> Result<Dump> {
        Dump::create_with(path, DumpOptions::default(), None)
    }

    /// Start a trajectory with the given format and units; `ids`: the atom id of each particle
    /// (in particle order; `None`: 1..N).
    pub fn create_with(path: &Path, options: DumpOptions, ids: Option<Vec<u64>>) -> Result<Dump> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let tmp = super::temp_file_in(dir)?;
        Ok(Dump {
            path: path.to_path_buf(),
            file: BufWriter::new(tmp),
            frames: 0,
            options,
            ids: ids.unwrap_or_default(),
        })
    }

    /// Append one frame at simulated time `time` (s), step `step`.
    pub fn frame(&mut self, p: &Particles, step: u64, time: f64) -> Result<()> {
        if !self.ids.is_empty() && self.ids.len() != p.len() {
            return Err(Error::Output {
                path: self.path.clone(),
                message: format!(
                    "{} atom ids for {} particles (internal: ids must match the system)",
                    self.ids.len(),
                    p.len()
                ),
            });
        }
        let text = match self.options.format {
            DumpFormat::Xyz => self.xyz_frame(p, step, time),
            DumpFormat::LammpsDump => self.lammps_frame(p, step, time),
        };
        self.file
            .write_all(text.as_bytes())
            .map_err(|e| Error::io(&self.path, e))?;
        self.frames += 1;
        Ok(())
    }

    fn id(&self, k: usize) -> u64 {
        self.ids.get(k).copied().unwrap_or(k as u64 + 1)
    }

    /// One line per atom, both formats: id, type, x y z and radius (in the length unit),
    /// the velocity (m/s) `velocity_columns` times (XYZ has `vel` and `velo`), the angular
    /// velocity (rad/s); every number `{:e}`.
    fn atom_rows(&self, w: &mut String, p: &Particles, velocity_columns: usize) {
        use std::fmt::Write as _;
        let s = self.options.length_unit.per_metre();
        for k in 0..p.len() {
            let (x, v, om) = (p.position[k] * s, p.velocity[k], p.omega[k]);
            let _ = write!(
                w,
                "{} {} {:e} {:e} {:e} {:e}",
                self.id(k),
                p.body[k] + 1,
                x.x,
                x.y,
                x.z,
                p.radius[k] * s
            );
            for _ in 0..velocity_columns {
                let _ = write!(w, " {:e} {:e} {:e}", v.x, v.y, v.z);
            }
            let _ = writeln!(w, " {:e} {:e} {:e}", om.x, om.y, om.z);
        }
    }

    fn xyz_frame(&self, p: &Particles, step: u64, time: f64) -> String {
        use std::fmt::Write as _;
        let s = self.options.length_unit.per_metre();
        let (lo, hi) = cell(p);
        let (o, l) = (lo * s, (hi - lo) * s);
        let mut w = String::new();
        let _ = writeln!(w, "{}", p.len());
        let _ = writeln!(
            w,
            "Lattice=\"{:e} 0 0 0 {:e} 0 0 0 {:e}\" Origin=\"{:e} {:e} {:e}\" \
             Properties=id:I:1:type:I:1:pos:R:3:radius:R:1:vel:R:3:velo:R:3:omega:R:3 \
             Time={time:e} step={step} pbc=\"F F F\" length_unit={} velocity_unit=m/s \
             omega_unit=rad/s time_unit=s",
            l.x,
            l.y,
            l.z,
            o.x,
            o.y,
            o.z,
            self.options.length_unit.name()
        );
        self.atom_rows(&mut w, p, 2);
        w
    }

    fn lammps_frame(&self, p: &Particles, step: u64, time: f64) -> String {
        use std::fmt::Write as _;
        let s = self.options.length_unit.per_metre();
        let (lo, hi) = cell(p);
        let (lo, hi) = (lo * s, hi * s);
        let mut w = String::new();
        let _ = writeln!(w, "ITEM: TIME\n{time:e}");
        let _ = writeln!(w, "ITEM: TIMESTEP\n{step}");
        let _ = writeln!(w, "ITEM: NUMBER OF ATOMS\n{}", p.len());
        let _ = writeln!(w, "ITEM: BOX BOUNDS ff ff ff");
        for a in 0..3 {
            let _ = writeln!(w, "{:e} {:e}", lo[a], hi[a]);
        }
        let _ = writeln!(w, "ITEM: ATOMS {LAMMPS_COLUMNS}");
        self.atom_rows(&mut w, p, 1);
        w
    }

    /// Number of frames written.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Flush and move the trajectory to its final name.
    pub fn finish(self) -> Result<usize> {
        let frames = self.frames;
        let tmp = self
            .file
            .into_inner()
            .map_err(|e| Error::io(&self.path, e.into_error()))?;
        tmp.as_file()
            .sync_all()
            .map_err(|e| Error::io(&self.path, e))?;
        tmp.persist(&self.path)
            .map_err(|e| Error::io(&self.path, e.error))?;
        Ok(frames)
    }
}

/// Observer of the run loop writing a frame of `dump` every `every` steps
/// ([`crate::engine::pipeline`]); the caller writes the final frame and finishes the file.
pub struct Frames<'a> {
    dump: &'a mut Dump,
    every: u64,
}

impl<'a> Frames<'a> {
    /// Frames every `every` (>= 1) steps.
    pub fn new(dump: &'a mut Dump, every: u64) -> Self {
        Frames { dump, every }
    }
}

impl crate::engine::pipeline::Observer for Frames<'_> {
    fn on_step(
        &mut self,
        sim: &crate::engine::simulation::Simulation,
    ) -> Result<crate::engine::pipeline::Control> {
        if sim.step.is_multiple_of(self.every) {
            self.dump.frame(&sim.system.particles, sim.step, sim.time)?;
        }
        Ok(crate::engine::pipeline::Control::Continue)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::system::{ParticleSpec, ParticleType, System};
    use crate::material::Material;
    use nalgebra::{UnitQuaternion, Vector3};

    fn two() -> System {
        let spec = |x: f64, body: u32| ParticleSpec {
            position: Vector3::new(x, 0.0, 0.0),
            velocity: Vector3::new(1.0, -0.5, 0.0),
            omega: Vector3::new(0.0, 0.0, 3.0),
            orientation: UnitQuaternion::identity(),
            kind: 0,
            body,
            prescribed: false,
        };
        System::new(
            vec![Material::SILICA],
            vec![ParticleType {
                radius: 0.6e-6,
                material: 0,
            }],
            crate::contact::ContactModel::jkr(crate::contact::Detach::Force),
            &[spec(0.0, 0), spec(2e-6, 1)],
        )
    }

    #[test]
    fn xyz_frames_have_cell_ids_types_and_velocities() {
        let sys = two();
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join("t.xyz");
        let mut dump = Dump::create_with(&path, DumpOptions::default(), Some(vec![7, 3])).unwrap();
        dump.frame(&sys.particles, 0, 0.0).unwrap();
        dump.frame(&sys.particles, 10, 1e-9).unwrap();
        assert!(!path.exists(), "no final file before finish");
        assert_eq!(dump.finish().unwrap(), 2);
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 8);
        assert_eq!(lines[0], "2");
        // box: x from -0.6e-6 - 1.2e-6 to 2.6e-6 + 1.2e-6, y and z ±1.8e-6
        let (lo, hi) = cell(&sys.particles);
        assert_eq!(
            [lo.x, hi.x, lo.y, hi.z],
            [-1.8e-6, (2e-6 + 0.6e-6) + 2.0 * 0.6e-6, -1.8e-6, 1.8e-6]
        );
        assert!(
            lines[1].starts_with(&format!(
                "Lattice=\"{:e} 0 0 0 {:e} 0 0 0 {:e}\" Origin=\"{:e} {:e} {:e}\" Properties=id:I:1:type:I:1:pos:R:3:radius:R:1:vel:R:3:velo:R:3:omega:R:3 ",
                hi.x - lo.x,
                hi.y - lo.y,
                hi.z - lo.z,
                lo.x,
                lo.y,
                lo.z
            )),
            "{}",
            lines[1]
        );
        assert!(lines[1].contains("pbc=\"F F F\" length_unit=m velocity_unit=m/s"));
        assert!(lines[5].contains("Time=1e-9 step=10"));
        assert_eq!(
            lines[2],
            "7 1 0e0 0e0 0e0 6e-7 1e0 -5e-1 0e0 1e0 -5e-1 0e0 0e0 0e0 3e0"
        );
        assert!(lines[3].starts_with("3 2 2e-6 0e0 0e0 6e-7 "));
    }

    #[test]
    fn micrometre_lengths_and_the_lammps_dump_layout() {
        let sys = two();
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join("t.lammpstrj");
        let opts = DumpOptions {
            format: DumpFormat::LammpsDump,
            length_unit: LengthUnit::Micrometre,
        };
        let mut dump = Dump::create_with(&path, opts, None).unwrap();
        dump.frame(&sys.particles, 5, 2.5e-9).unwrap();
        dump.finish().unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let (lo, hi) = cell(&sys.particles);
        let expected = format!(
            "ITEM: TIME\n2.5e-9\nITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff ff\n\
             {:e} {:e}\n{:e} {:e}\n{:e} {:e}\nITEM: ATOMS {LAMMPS_COLUMNS}\n\
             1 1 0e0 0e0 0e0 {:e} 1e0 -5e-1 0e0 0e0 0e0 3e0\n\
             2 2 {:e} 0e0 0e0 {:e} 1e0 -5e-1 0e0 0e0 0e0 3e0\n",
            lo.x * 1e6,
            hi.x * 1e6,
            lo.y * 1e6,
            hi.y * 1e6,
            lo.z * 1e6,
            hi.z * 1e6,
            0.6e-6 * 1e6,
            2e-6 * 1e6,
            0.6e-6 * 1e6
        );
        assert_eq!(text, expected);
    }

    #[test]
    fn ids_of_the_wrong_length_are_refused_and_leave_no_file() {
        let sys = two();
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join("t.xyz");
        let mut dump = Dump::create_with(&path, DumpOptions::default(), Some(vec![1])).unwrap();
        let e = dump.frame(&sys.particles, 0, 0.0).unwrap_err().to_string();
        assert!(e.contains("1 atom ids for 2 particles"), "{e}");
        drop(dump);
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
    }
}
