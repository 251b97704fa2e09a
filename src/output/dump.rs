//! Trajectory dumps readable by OVITO and ParaView: extended XYZ, one frame per call, with
//! positions (m), radius (m), velocity (m/s), angular velocity (rad/s) and body index.
//! Frames are appended to a temporary file that is renamed into place by [`Dump::finish`], so an
//! interrupted run leaves no half-written dump under the final name.

use crate::error::{Error, Result};
use crate::system::Particles;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// An open extended-XYZ trajectory.
pub struct Dump {
    path: PathBuf,
    file: BufWriter<tempfile::NamedTempFile>,
    frames: usize,
}

impl Dump {
    /// Start a trajectory that will be written to `path`.
    pub fn create(path: &Path) -> Result<Dump> {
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
        })
    }

    /// Append one frame at simulated time `time` (s), step `step`.
    pub fn frame(&mut self, p: &Particles, step: u64, time: f64) -> Result<()> {
        let w = &mut self.file;
        let io = |e| Error::io(&self.path, e);
        writeln!(w, "{}", p.len()).map_err(io)?;
        writeln!(
            w,
            "Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3:omega:R:3:body:I:1 Time={time:e} step={step} units=m pbc=\"F F F\""
        )
        .map_err(|e| Error::io(&self.path, e))?;
        for k in 0..p.len() {
            let (x, v, w_) = (p.position[k], p.velocity[k], p.omega[k]);
            writeln!(
                w,
                "Si {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {}",
                x.x, x.y, x.z, p.radius[k], v.x, v.y, v.z, w_.x, w_.y, w_.z, p.body[k]
            )
            .map_err(|e| Error::io(&self.path, e))?;
        }
        self.frames += 1;
        Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;
    use crate::system::{ParticleSpec, ParticleType, System};
    use nalgebra::{UnitQuaternion, Vector3};

    #[test]
    fn frames_have_the_atom_count_and_the_properties_line() {
        let spec = |x: f64| ParticleSpec {
            position: Vector3::new(x, 0.0, 0.0),
            velocity: Vector3::new(1.0, 0.0, 0.0),
            omega: Vector3::zeros(),
            orientation: UnitQuaternion::identity(),
            kind: 0,
            body: 3,
            prescribed: false,
        };
        let sys = System::new(
            vec![Material::SILICA],
            vec![ParticleType {
                radius: 0.6e-6,
                material: 0,
            }],
            crate::contact::ContactModel::jkr(crate::contact::Detach::Force),
            &[spec(0.0), spec(2e-6)],
        );
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join("t.xyz");
        let mut dump = Dump::create(&path).unwrap();
        dump.frame(&sys.particles, 0, 0.0).unwrap();
        dump.frame(&sys.particles, 10, 1e-9).unwrap();
        assert!(!path.exists(), "no final file before finish");
        assert_eq!(dump.finish().unwrap(), 2);
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 8);
        assert_eq!(lines[0], "2");
        assert!(lines[1].starts_with("Properties=species:S:1:pos:R:3:radius:R:1:velo:R:3"));
        assert!(lines[5].contains("Time=1e-9"));
        assert!(lines[2].ends_with(" 3"));
    }
}
