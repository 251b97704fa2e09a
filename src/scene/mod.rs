//! Scene files (TOML, `version = 1`): parse, validate, apply presets.
//!
//! Unknown keys are errors; every error names the file, the key and the valid range.
//! A body can also come from a LAMMPS `atom_style sphere` data file,
//! `[[bodies]] lammps_data = "file.data"` (path relative to the scene file, no other keys):
//! ONE BODY PER ATOM TYPE, in ascending type order, monomers in ascending atom id, with the
//! per-atom velocities and angular velocities of its Velocities section (zero without one);
//! each type must have a single diameter and the material's density
//! ([`crate::output::data_file`]).
//! See the README for the format; an example:
//!
//! ```toml
//! version = 1
//! material = "silica"
//! [model]
//! normal  = { kind = "jkr", detach = "force" }
//! damping = { kind = "viscoelastic", t_vis = 1.25e-11 }
//! [[bodies]]
//! monomers = [[-0.6e-6, 0, 0]]
//! velocity = [0.05, 0, 0]
//! [[bodies]]
//! monomers = [[0.6002e-6, 0, 0]]
//! velocity = [-0.05, 0, 0]
//! [run]
//! dt = 2e-12
//! steps = 10000
//! ```

mod bodies;
mod input;
mod model;
mod run;

pub use crate::error::locate;
pub(crate) use input::{join, parse_toml, Ctx};
pub use model::material_and_model_of;
pub use run::MAX_STEPS;

use bodies::parse_bodies;
use model::material_and_model;
use run::parse_run;

use crate::contact::{ContactModel, ParticleType, ResolvedModel};
use crate::error::{Error, Result};
use crate::material::{Material, PairProperties};
use nalgebra::{UnitQuaternion, Vector3};
use std::path::{Path, PathBuf};
use toml::{Table, Value};

/// Scene format version understood by this build.
pub const VERSION: i64 = 1;

/// One body: a set of monomers moving together initially.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Monomer centres (m).
    pub monomers: Vec<Vector3<f64>>,
    /// Monomer radius (m).
    pub radius: f64,
    /// Initial centre-of-mass velocity (m/s).
    pub velocity: Vector3<f64>,
    /// Initial angular velocity about the body's centre of mass (rad/s).
    pub angular_velocity: Vector3<f64>,
    /// Prescribed motion: moved with `velocity`/`angular_velocity`, not integrated.
    pub prescribed: bool,
    /// Per-monomer initial velocities, for a body read from a LAMMPS data file
    /// (`lammps_data`): used instead of the rigid motion `velocity + angular_velocity × (x − com)`.
    /// `None` for bodies given by `monomers`.
    pub monomer_velocities: Option<Vec<MonomerVelocity>>,
    /// The data file's atom ids of the monomers (`lammps_data` bodies), for dumps;
    /// `None` for bodies given by `monomers` or `aggregate`.
    pub atom_ids: Option<Vec<u64>>,
}

/// Initial velocity of one monomer (from a data file's Velocities section).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MonomerVelocity {
    /// Velocity (m/s).
    pub velocity: Vector3<f64>,
    /// Angular velocity (rad/s).
    pub angular_velocity: Vector3<f64>,
}

/// Time step choice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TimeStep {
    /// Fixed dt (s).
    Fixed(f64),
    /// `fraction` × the fastest oscillation period of the model.
    Auto { fraction: f64 },
}

/// When a run stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// After this many steps.
    Steps(u64),
    /// After this simulated time (s).
    Duration(f64),
    /// When bodies 0 and 1 have separated (no contact between them, moving apart, for
    /// `hold_steps` steps), or after `max_steps`.
    Separated { max_steps: u64, hold_steps: u64 },
}

/// Run control.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSpec {
    pub dt: TimeStep,
    pub stop: Stop,
    /// Verlet skin (m); `None` = default.
    pub skin: Option<f64>,
    /// Write an energy.csv row every this many steps.
    pub energy_every: u64,
    /// Book the energy budget (`[run] energy = true`, the default). `false`: the contact
    /// kernel books no energy channel (same trajectory, faster: `KernelChoice::Unbooked`), and
    /// energy.csv and the summary's energy fields are left out.
    pub energy: bool,
}

/// A validated scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Scene {
    /// File it came from (for messages).
    pub source: PathBuf,
    pub material: Material,
    pub model: ContactModel,
    pub bodies: Vec<Body>,
    pub run: RunSpec,
}

impl Scene {
    /// Read and validate a scene file.
    pub fn from_file(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Scene::from_str(&text, path)
    }

    /// Parse and validate scene text; `file` names it in messages (and relative
    /// `lammps_data` paths are relative to its directory).
    pub fn from_str(text: &str, file: &Path) -> Result<Scene> {
        Self::parse_text(text, file).map_err(|e| e.located(text, file))
    }

    fn parse_text(text: &str, file: &Path) -> Result<Scene> {
        let doc: Table = parse_toml(text, file)?;
        let c = Ctx { file };
        c.known(
            "",
            &doc,
            &["version", "preset", "material", "model", "bodies", "run"],
        )?;
        match doc.get("version") {
            Some(Value::Integer(VERSION)) => {}
            Some(v) => {
                return Err(c.value_err(
                    "version",
                    format!("unsupported version {v}"),
                    format!("version = {VERSION}"),
                ))
            }
            None => return Err(c.value_err("version", "missing", format!("version = {VERSION}"))),
        }
        let (material, model) = material_and_model(&c, &doc)?;
        let bodies = parse_bodies(&c, &doc, &material)?;
        let run = match c.table("", &doc, "run")? {
            Some(r) => parse_run(&c, r, bodies.len())?,
            None => {
                return Err(c.value_err(
                    "run",
                    "missing",
                    "a [run] table with dt and steps/duration/stop",
                ))
            }
        };
        let scene = Scene {
            source: file.to_path_buf(),
            material,
            model,
            bodies,
            run,
        };
        scene.check_physics(&c)?;
        Ok(scene)
    }

    /// Physical ranges that need the whole scene: every monomer's initial speed (translation
    /// plus rotation about its body's centre) within [`Material::max_speed`], and a run length
    /// of at most [`MAX_STEPS`] steps.
    fn check_physics(&self, c: &Ctx) -> Result<()> {
        for (b, body) in self.bodies.iter().enumerate() {
            // the radius may come from an aggregate or LAMMPS data file
            if let Err(valid) = Material::check_field("radius", body.radius) {
                return Err(c.value_err(
                    &format!("bodies[{b}].radius"),
                    format!("{:e} m is out of range", body.radius),
                    valid,
                ));
            }
            let n = body.monomers.len() as f64;
            let com = body.monomers.iter().fold(Vector3::zeros(), |a, x| a + x) / n;
            // |v| without overflow: the largest component when the norm overflows (1e300)
            let norm = |v: Vector3<f64>| match v.norm() {
                s if s.is_finite() => s,
                _ => v.amax(),
            };
            let mut fastest: f64 = 0.0;
            for (m, x) in body.monomers.iter().enumerate() {
                let v = match &body.monomer_velocities {
                    Some(mv) => norm(mv[m].velocity) + norm(mv[m].angular_velocity) * body.radius,
                    None => {
                        norm(body.velocity + body.angular_velocity.cross(&(x - com)))
                            + norm(body.angular_velocity) * body.radius
                    }
                };
                // NaN compares false: keep it so that it is refused
                if v.is_nan() || v > fastest {
                    fastest = v;
                }
            }
            if let Err(valid) = self.material.check_speed(fastest) {
                let key = if body.monomer_velocities.is_some() {
                    format!("bodies[{b}] (velocities of the data file)")
                } else {
                    format!("bodies[{b}].velocity")
                };
                return Err(c.value_err(
                    &key,
                    format!(
                        "a monomer moves at {fastest:.4e} m/s (surface speed, rotation included)"
                    ),
                    valid,
                ));
            }
        }
        let (key, steps, what) = match self.run.stop {
            Stop::Steps(n) => ("run.steps", n as f64, format!("{n}")),
            Stop::Duration(d) => {
                // dt = "auto" builds the system: only here
                let dt = self.time_step();
                (
                    "run.duration",
                    d / dt,
                    format!("{d:e} s at dt = {dt:.4e} s"),
                )
            }
            Stop::Separated { max_steps, .. } => {
                ("run.max_steps", max_steps as f64, format!("{max_steps}"))
            }
        };
        if steps.is_nan() || steps > MAX_STEPS as f64 {
            return Err(c.value_err(
                key,
                format!("{what} is {steps:.4e} time steps"),
                format!(
                    "a run of at most {:.0e} steps (duration <= {:.0e} x dt)",
                    MAX_STEPS as f64, MAX_STEPS as f64
                ),
            ));
        }
        Ok(())
    }

    /// Time step (s) of this scene.
    pub fn time_step(&self) -> f64 {
        match self.run.dt {
            TimeStep::Fixed(dt) => dt,
            TimeStep::Auto { fraction } => self.resolve_model().fastest_period() * fraction,
        }
    }

    /// Atom ids of the particles of [`Self::build_system`] (1-based), as dumps write them: the
    /// data files' ids when every body comes from `lammps_data` and the ids are unique;
    /// otherwise 1..N in particle order (bodies in file order, monomers in listed order).
    pub fn atom_ids(&self) -> Vec<u64> {
        let n: usize = self.bodies.iter().map(|b| b.monomers.len()).sum();
        let sequential = || (1..=n as u64).collect();
        let mut ids = Vec::with_capacity(n);
        for b in &self.bodies {
            match &b.atom_ids {
                Some(i) if i.len() == b.monomers.len() => ids.extend_from_slice(i),
                _ => return sequential(),
            }
        }
        let mut sorted = ids.clone();
        sorted.sort_unstable();
        if sorted.windows(2).any(|w| w[0] == w[1]) || sorted.first() == Some(&0) {
            return sequential();
        }
        ids
    }

    /// The LAMMPS data file of the initial state (one atom type per body; see
    /// [`crate::output::data_file::DataFile::from_system`]); the box is the centres' bounding box
    /// grown by `margin` (m).
    pub fn data_file(&self, margin: f64) -> crate::output::data_file::DataFile {
        let source = self
            .source
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        crate::output::data_file::DataFile::from_system(
            &self.build_system(),
            self.bodies.len(),
            &source,
            margin,
        )
    }

    /// Particle types (one per distinct body radius, in order of first use) and the type of
    /// each body.
    fn particle_types(&self) -> (Vec<ParticleType>, Vec<usize>) {
        let mut types: Vec<ParticleType> = vec![];
        let mut of_body = Vec::with_capacity(self.bodies.len());
        for body in &self.bodies {
            let kind = match types.iter().position(|t| t.radius == body.radius) {
                Some(k) => k,
                None => {
                    types.push(ParticleType {
                        radius: body.radius,
                        material: 0,
                    });
                    types.len() - 1
                }
            };
            of_body.push(kind);
        }
        (types, of_body)
    }

    /// The scene's contact model resolved over its particle types: periods, time-step limit,
    /// break distance and skin without building the particles.
    pub fn resolve_model(&self) -> ResolvedModel {
        ResolvedModel::new(vec![self.material], self.particle_types().0, self.model)
    }

    /// Neighbour skin (m): `run.skin`, or the engine default (0.1 × smallest radius, at least
    /// 4 × the largest break distance).
    pub fn skin(&self) -> f64 {
        self.resolve_model().skin(self.run.skin)
    }

    /// Build the particle system (types: one per distinct radius).
    pub fn build_system(&self) -> crate::engine::system::System {
        use crate::engine::system::{ParticleSpec, System};
        let (types, of_body) = self.particle_types();
        let mut specs = vec![];
        for (b, body) in self.bodies.iter().enumerate() {
            let kind = of_body[b];
            let n = body.monomers.len() as f64;
            let com = body.monomers.iter().fold(Vector3::zeros(), |a, x| a + x) / n;
            for (m, x) in body.monomers.iter().enumerate() {
                let (v, omega) = match &body.monomer_velocities {
                    Some(mv) => (mv[m].velocity, mv[m].angular_velocity),
                    None if body.prescribed => (body.velocity, body.angular_velocity),
                    None => (
                        body.velocity + body.angular_velocity.cross(&(x - com)),
                        body.angular_velocity,
                    ),
                };
                specs.push(ParticleSpec {
                    position: *x,
                    velocity: v,
                    omega,
                    orientation: UnitQuaternion::identity(),
                    kind: kind as u32,
                    body: b as u32,
                    prescribed: body.prescribed,
                });
            }
        }
        System::from_model(
            ResolvedModel::new(vec![self.material], types, self.model),
            &specs,
        )
    }

    /// Reduced properties of two default monomers of the scene's material.
    pub fn pair_properties(&self) -> PairProperties {
        PairProperties::same(&self.material)
    }
}
