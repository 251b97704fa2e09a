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

use crate::contact::normal::SpecReader;
use crate::contact::{
    ContactModel, Damping, Detach, Normal, ParticleType, ResolvedModel, Rolling, Sliding,
    TwistShear, Twisting,
};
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

/// Parsing context: the file named in every message.
pub(crate) struct Ctx<'a> {
    pub(crate) file: &'a Path,
}

impl Ctx<'_> {
    pub(crate) fn value_err(
        &self,
        key: &str,
        message: impl Into<String>,
        valid: impl Into<String>,
    ) -> Error {
        Error::SceneValue {
            file: self.file.to_path_buf(),
            key: key.to_string(),
            message: message.into(),
            valid: valid.into(),
        }
    }

    pub(crate) fn known(&self, prefix: &str, t: &Table, allowed: &[&str]) -> Result<()> {
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(self.value_err(
                    &join(prefix, k),
                    "unknown key",
                    format!("one of: {}", allowed.join(", ")),
                ));
            }
        }
        Ok(())
    }

    pub(crate) fn f64_opt(&self, prefix: &str, t: &Table, key: &str) -> Result<Option<f64>> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::Float(x)) => Ok(Some(*x)),
            Some(Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(other) => Err(self.value_err(
                &join(prefix, key),
                format!("expected a number, found {}", other.type_str()),
                "a number (SI units)",
            )),
        }
    }

    pub(crate) fn f64_in(
        &self,
        prefix: &str,
        t: &Table,
        key: &str,
        ok: impl Fn(f64) -> bool,
        valid: &str,
    ) -> Result<Option<f64>> {
        match self.f64_opt(prefix, t, key)? {
            Some(x) if !(x.is_finite() && ok(x)) => {
                Err(self.value_err(&join(prefix, key), format!("{x:e} is out of range"), valid))
            }
            v => Ok(v),
        }
    }

    pub(crate) fn str_opt<'t>(
        &self,
        prefix: &str,
        t: &'t Table,
        key: &str,
    ) -> Result<Option<&'t str>> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.as_str())),
            Some(other) => Err(self.value_err(
                &join(prefix, key),
                format!("expected a string, found {}", other.type_str()),
                "a string",
            )),
        }
    }

    pub(crate) fn table<'t>(
        &self,
        prefix: &str,
        t: &'t Table,
        key: &str,
    ) -> Result<Option<&'t Table>> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::Table(s)) => Ok(Some(s)),
            Some(other) => Err(self.value_err(
                &join(prefix, key),
                format!("expected a table, found {}", other.type_str()),
                "a table { ... }",
            )),
        }
    }

    pub(crate) fn vec3(&self, key: &str, v: &Value) -> Result<Vector3<f64>> {
        let bad = || {
            self.value_err(
                key,
                "expected [x, y, z]",
                "an array of 3 finite numbers (SI)",
            )
        };
        let a = v.as_array().ok_or_else(bad)?;
        if a.len() != 3 {
            return Err(bad());
        }
        let mut out = [0.0; 3];
        for (k, x) in a.iter().enumerate() {
            out[k] = match x {
                Value::Float(f) => *f,
                Value::Integer(i) => *i as f64,
                _ => return Err(bad()),
            };
            if !out[k].is_finite() {
                return Err(bad());
            }
        }
        Ok(Vector3::new(out[0], out[1], out[2]))
    }

    pub(crate) fn vec3_opt(
        &self,
        prefix: &str,
        t: &Table,
        key: &str,
    ) -> Result<Option<Vector3<f64>>> {
        t.get(key)
            .map(|v| self.vec3(&join(prefix, key), v))
            .transpose()
    }

    pub(crate) fn kind<'t>(&self, prefix: &str, t: &'t Table, kinds: &[&str]) -> Result<&'t str> {
        let k = self.str_opt(prefix, t, "kind")?.ok_or_else(|| {
            self.value_err(
                &join(prefix, "kind"),
                "missing",
                format!("one of: {}", kinds.join(", ")),
            )
        })?;
        if !kinds.contains(&k) {
            return Err(self.value_err(
                &join(prefix, "kind"),
                format!("unknown kind `{k}`"),
                format!("one of: {}", kinds.join(", ")),
            ));
        }
        Ok(k)
    }
}

pub(crate) fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

/// Longest accepted run of a scene (steps): at ~1e7 particle-steps per second, 1e12 steps of
/// even two monomers take days; longer runs are typing errors (`duration = 1e300`).
pub const MAX_STEPS: u64 = 1_000_000_000_000;

fn positive(x: f64) -> bool {
    x > 0.0
}
fn non_negative(x: f64) -> bool {
    x >= 0.0
}

/// Parse TOML text of an input file (scene, sweep spec, accuracy spec); the error names the file.
pub(crate) fn parse_toml(text: &str, file: &Path) -> Result<Table> {
    text.parse()
        .map_err(|e: toml::de::Error| Error::SceneParse {
            file: file.to_path_buf(),
            message: format!("not valid TOML: {}", e.to_string().trim_end()),
        })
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

/// The `preset`, `material` and `[model]` keys of a document (scene or sweep spec): the
/// preset's material and model, with the document's fields overriding them.
pub fn material_and_model_of(doc: &Table, file: &Path) -> Result<(Material, ContactModel)> {
    material_and_model(&Ctx { file }, doc)
}

fn material_and_model(c: &Ctx, doc: &Table) -> Result<(Material, ContactModel)> {
    let preset = match c.str_opt("", doc, "preset")? {
        None => None,
        Some(name) => Some(crate::preset::by_name(name).ok_or_else(|| {
            c.value_err(
                "preset",
                format!("unknown model preset `{name}`"),
                format!("one of: {}", crate::preset::NAMES.join(", ")),
            )
        })?),
    };
    let base_material = preset.map(|p| p.material).unwrap_or(Material::SILICA);
    let material = parse_material(c, doc, base_material)?;
    let base_model = preset
        .map(|p| p.model_for(&material))
        .unwrap_or_else(|| ContactModel::jkr(Detach::Displacement));
    let model = match c.table("", doc, "model")? {
        Some(m) => parse_model(c, m, &material, base_model)?,
        None => base_model,
    };
    if let Err((slot, msg)) = model.validate() {
        return Err(c.value_err(
            &format!("model.{slot}"),
            msg,
            "see the README, scene format",
        ));
    }
    if let Err((field, msg, valid)) = model.check_material(&material) {
        return Err(c.value_err(&join("material", field), msg, valid));
    }
    Ok((material, model))
}

fn parse_material(c: &Ctx, doc: &Table, base: Material) -> Result<Material> {
    let names = Material::PRESETS.join(", ");
    match doc.get("material") {
        None => Ok(base),
        Some(Value::String(name)) => Material::preset(name).ok_or_else(|| {
            c.value_err(
                "material",
                format!("unknown preset `{name}`"),
                format!("one of: {names}, or a [material] table"),
            )
        }),
        Some(Value::Table(t)) => {
            c.known(
                "material",
                t,
                &[
                    "preset",
                    "radius",
                    "density",
                    "surface_energy",
                    "youngs_modulus",
                    "poisson_ratio",
                    "critical_rolling",
                ],
            )?;
            let mut m = match c.str_opt("material", t, "preset")? {
                None => base,
                Some(name) => Material::preset(name).ok_or_else(|| {
                    c.value_err(
                        "material.preset",
                        format!("unknown preset `{name}`"),
                        format!("one of: {names}"),
                    )
                })?,
            };
            let p = "material";
            // one physical range per field, shared with `Material::validate` (CLI flags)
            let field = |key: &'static str| -> Result<Option<f64>> {
                let x = c.f64_opt(p, t, key)?;
                match x.map(|x| (x, Material::check_field(key, x))) {
                    Some((x, Err(valid))) => {
                        Err(c.value_err(&join(p, key), format!("{x:e} is out of range"), valid))
                    }
                    _ => Ok(x),
                }
            };
            if let Some(x) = field("radius")? {
                m.radius = x;
            }
            if let Some(x) = field("density")? {
                m.density = x;
            }
            if let Some(x) = field("surface_energy")? {
                m.surface_energy = x;
            }
            if let Some(x) = field("youngs_modulus")? {
                m.youngs_modulus = x;
            }
            if let Some(x) = field("poisson_ratio")? {
                m.poisson_ratio = x;
            }
            if let Some(x) = field("critical_rolling")? {
                m.critical_rolling = x;
            }
            Ok(m)
        }
        Some(other) => Err(c.value_err(
            "material",
            format!(
                "expected a preset name or a table, found {}",
                other.type_str()
            ),
            format!("one of: {names}, or a [material] table"),
        )),
    }
}

/// Slots given in `[model]` replace the corresponding slots of `base` (the preset, or JKR only).
fn parse_model(
    c: &Ctx,
    m: &Table,
    material: &Material,
    base: ContactModel,
) -> Result<ContactModel> {
    c.known(
        "model",
        m,
        &["normal", "damping", "sliding", "rolling", "twisting"],
    )?;
    let mut model = base;
    if let Some(t) = c.table("model", m, "normal")? {
        let p = "model.normal";
        let kind = c.kind(p, t, Normal::KINDS)?;
        let reader = TableReader { c, prefix: p, t };
        model.normal = Normal::parse(kind, &reader, material)
            .expect("`kind` was checked against Normal::KINDS")?;
    }
    if let Some(t) = c.table("model", m, "damping")? {
        let p = "model.damping";
        let kind = c.kind(p, t, &["none", "viscoelastic", "constant"])?;
        model.damping = match kind {
            "none" => {
                c.known(p, t, &["kind"])?;
                Damping::None
            }
            "viscoelastic" => {
                c.known(p, t, &["kind", "eta", "t_vis"])?;
                let eta = c.f64_in(p, t, "eta", non_negative, ">= 0 kg/(m s)")?;
                let t_vis = c.f64_in(p, t, "t_vis", non_negative, ">= 0 s")?;
                let pp = PairProperties::same(material);
                let eta = match (eta, t_vis) {
                    (Some(e), None) => e,
                    (None, Some(tv)) => {
                        Damping::eta_from_t_vis(tv, pp.effective_modulus, material.poisson_ratio)
                    }
                    _ => {
                        return Err(c.value_err(
                            p,
                            "give exactly one of `eta` and `t_vis`",
                            "eta (kg/(m s)) or t_vis (s; eta = 2 t_vis E*/nu^2)",
                        ))
                    }
                };
                Damping::Viscoelastic { eta }
            }
            _ => {
                c.known(p, t, &["kind", "coefficient"])?;
                let coefficient = c
                    .f64_in(p, t, "coefficient", non_negative, ">= 0 kg/s")?
                    .ok_or_else(|| c.value_err(&join(p, "coefficient"), "missing", ">= 0 kg/s"))?;
                Damping::Constant { coefficient }
            }
        };
    }
    if let Some(t) = c.table("model", m, "sliding")? {
        let p = "model.sliding";
        model.sliding = match c.kind(p, t, &["none", "wada", "mindlin"])? {
            "none" => {
                c.known(p, t, &["kind"])?;
                None
            }
            "wada" => {
                c.known(p, t, &["kind", "modifier"])?;
                Some(Sliding::Wada {
                    modifier: c.f64_in(p, t, "modifier", positive, "> 0")?.unwrap_or(1.0),
                })
            }
            _ => {
                c.known(p, t, &["kind", "stiffness", "damping_ratio", "friction"])?;
                Some(Sliding::Mindlin {
                    stiffness: c.f64_in(p, t, "stiffness", positive, "> 0 Pa (omit for 8 G*)")?,
                    damping_ratio: c
                        .f64_in(p, t, "damping_ratio", non_negative, ">= 0")?
                        .unwrap_or(0.0),
                    friction: c
                        .f64_in(p, t, "friction", non_negative, ">= 0")?
                        .ok_or_else(|| {
                            c.value_err(&join(p, "friction"), "missing", ">= 0 (mu_s)")
                        })?,
                })
            }
        };
    }
    if let Some(t) = c.table("model", m, "rolling")? {
        let p = "model.rolling";
        model.rolling = match c.kind(p, t, &["none", "wada", "sds"])? {
            "none" => {
                c.known(p, t, &["kind"])?;
                None
            }
            "wada" => {
                c.known(p, t, &["kind", "modifier"])?;
                Some(Rolling::Wada {
                    modifier: c.f64_in(p, t, "modifier", positive, "> 0")?.unwrap_or(1.0),
                })
            }
            _ => {
                c.known(p, t, &["kind", "stiffness", "damping", "friction"])?;
                let req = |key: &str, valid: &str, ok: fn(f64) -> bool| -> Result<f64> {
                    c.f64_in(p, t, key, ok, valid)?
                        .ok_or_else(|| c.value_err(&join(p, key), "missing", valid))
                };
                Some(Rolling::Sds {
                    stiffness: req("stiffness", "> 0 N/m", positive)?,
                    damping: c
                        .f64_in(p, t, "damping", non_negative, ">= 0 N s/m")?
                        .unwrap_or(0.0),
                    friction: req("friction", ">= 0", non_negative)?,
                })
            }
        };
    }
    if let Some(t) = c.table("model", m, "twisting")? {
        let p = "model.twisting";
        model.twisting = match c.kind(p, t, &["none", "wada", "marshall", "sds"])? {
            "none" => {
                c.known(p, t, &["kind"])?;
                None
            }
            "wada" => {
                c.known(p, t, &["kind", "modifier", "shear"])?;
                let shear = match c.str_opt(p, t, "shear")? {
                    None | Some("reduced") => TwistShear::Reduced,
                    Some("half") => TwistShear::Half,
                    Some("full") => TwistShear::Full,
                    Some(o) => {
                        return Err(c.value_err(
                            &join(p, "shear"),
                            format!("unknown shear modulus choice `{o}`"),
                            "\"reduced\" (G*), \"half\" (G/2) or \"full\" (G)",
                        ))
                    }
                };
                Some(Twisting::Wada {
                    modifier: c.f64_in(p, t, "modifier", positive, "> 0")?.unwrap_or(1.0),
                    shear,
                })
            }
            "marshall" => {
                c.known(p, t, &["kind"])?;
                Some(Twisting::Marshall)
            }
            _ => {
                c.known(p, t, &["kind", "stiffness", "damping", "friction"])?;
                let req = |key: &str, valid: &str, ok: fn(f64) -> bool| -> Result<f64> {
                    c.f64_in(p, t, key, ok, valid)?
                        .ok_or_else(|| c.value_err(&join(p, key), "missing", valid))
                };
                Some(Twisting::Sds {
                    stiffness: req("stiffness", "> 0 N m/rad", positive)?,
                    damping: c
                        .f64_in(p, t, "damping", non_negative, ">= 0 N m s/rad")?
                        .unwrap_or(0.0),
                    friction: req("friction", ">= 0 m", non_negative)?,
                })
            }
        };
    }
    Ok(model)
}

/// A `[model.<slot>]` table seen by a slot's own parser ([`SpecReader`]): errors name the
/// file and the key path.
struct TableReader<'a> {
    c: &'a Ctx<'a>,
    prefix: &'a str,
    t: &'a Table,
}

impl SpecReader for TableReader<'_> {
    type Error = Error;

    fn known(&self, allowed: &[&str]) -> Result<()> {
        self.c.known(self.prefix, self.t, allowed)
    }

    fn str_opt(&self, key: &str) -> Result<Option<&str>> {
        self.c.str_opt(self.prefix, self.t, key)
    }

    fn f64_in(&self, key: &str, ok: fn(f64) -> bool, valid: &str) -> Result<Option<f64>> {
        self.c.f64_in(self.prefix, self.t, key, ok, valid)
    }

    fn error(&self, key: &str, message: String, valid: &str) -> Error {
        let path = if key.is_empty() {
            self.prefix.to_string()
        } else {
            join(self.prefix, key)
        };
        self.c.value_err(&path, message, valid)
    }
}

fn parse_bodies(c: &Ctx, doc: &Table, material: &Material) -> Result<Vec<Body>> {
    let arr = match doc.get("bodies") {
        None => return Err(c.value_err("bodies", "missing", "one or more [[bodies]] tables")),
        Some(Value::Array(a)) => a,
        Some(other) => {
            return Err(c.value_err(
                "bodies",
                format!("expected an array of tables, found {}", other.type_str()),
                "one or more [[bodies]] tables",
            ))
        }
    };
    if arr.is_empty() {
        return Err(c.value_err("bodies", "empty", "one or more [[bodies]] tables"));
    }
    let mut out = vec![];
    for (b, v) in arr.iter().enumerate() {
        let p = format!("bodies[{b}]");
        let t = v
            .as_table()
            .ok_or_else(|| c.value_err(&p, "expected a table", "[[bodies]] tables"))?;
        if let Some(v) = t.get("lammps_data") {
            out.extend(lammps_data_bodies(c, &p, t, v, material)?);
            continue;
        }
        c.known(
            &p,
            t,
            &[
                "monomers",
                "radius",
                "velocity",
                "angular_velocity",
                "motion",
                "aggregate",
                "rotation",
                "seed",
                "offset",
                "lammps_data",
            ],
        )?;
        let key = join(&p, "monomers");
        let from_file = aggregate_body(c, &p, t)?;
        let monomers = match t.get("monomers") {
            _ if from_file.is_some() => vec![],
            Some(Value::Array(a)) if !a.is_empty() => a
                .iter()
                .enumerate()
                .map(|(k, x)| c.vec3(&format!("{key}[{k}]"), x))
                .collect::<Result<Vec<_>>>()?,
            Some(_) => {
                return Err(c.value_err(
                    &key,
                    "expected a non-empty array of [x, y, z]",
                    "[[x, y, z], ...] in m",
                ))
            }
            None => {
                return Err(c.value_err(
                    &key,
                    "missing",
                    "[[x, y, z], ...] monomer centres in m, or aggregate = \"file\"",
                ))
            }
        };
        let radius = match c.f64_opt(&p, t, "radius")? {
            Some(r) => {
                Material::check_field("radius", r).map_err(|valid| {
                    c.value_err(&join(&p, "radius"), format!("{r:e} is out of range"), valid)
                })?;
                r
            }
            None => material.radius,
        };
        let (monomers, radius) = match from_file {
            None => (place(c, &p, t, monomers)?, radius),
            Some(agg) => {
                if t.contains_key("radius") && (agg.radius - radius).abs() > 1e-12 * radius {
                    return Err(c.value_err(
                        &join(&p, "radius"),
                        format!(
                            "{radius:e} m differs from the radius {:e} m in the aggregate file",
                            agg.radius
                        ),
                        "omit it (the file's radius is used) or give the file's value",
                    ));
                }
                (place(c, &p, t, agg.positions)?, agg.radius)
            }
        };
        let mut velocity = c
            .vec3_opt(&p, t, "velocity")?
            .unwrap_or_else(Vector3::zeros);
        let mut angular_velocity = c
            .vec3_opt(&p, t, "angular_velocity")?
            .unwrap_or_else(Vector3::zeros);
        let mut prescribed = false;
        if let Some(m) = c.table(&p, t, "motion")? {
            let mp = join(&p, "motion");
            c.known(&mp, m, &["velocity", "angular_velocity"])?;
            if t.contains_key("velocity") || t.contains_key("angular_velocity") {
                return Err(c.value_err(
                    &mp,
                    "a body with prescribed motion cannot also have an initial velocity",
                    "either `motion = {...}` or `velocity`/`angular_velocity`",
                ));
            }
            velocity = c
                .vec3_opt(&mp, m, "velocity")?
                .unwrap_or_else(Vector3::zeros);
            angular_velocity = c
                .vec3_opt(&mp, m, "angular_velocity")?
                .unwrap_or_else(Vector3::zeros);
            prescribed = true;
        }
        out.push(Body {
            monomers,
            radius,
            velocity,
            angular_velocity,
            prescribed,
            monomer_velocities: None,
            atom_ids: None,
        });
    }
    Ok(out)
}

/// `[[bodies]] lammps_data = "file.data"`: one body per atom type of an `atom_style sphere`
/// data file (ascending type, monomers in ascending atom id), path relative to the scene file.
/// Each type must have one diameter (a body has one radius) and the density of the scene
/// material (to 1e-12 relative: the engine has one material per scene).
fn lammps_data_bodies(
    c: &Ctx,
    p: &str,
    t: &Table,
    v: &Value,
    material: &Material,
) -> Result<Vec<Body>> {
    let key = join(p, "lammps_data");
    c.known(p, t, &["lammps_data"]).map_err(|_| {
        c.value_err(
            p,
            "a `lammps_data` body takes no other keys (positions, radii and velocities come from the file)",
            "[[bodies]] lammps_data = \"file.data\" alone",
        )
    })?;
    let name = v.as_str().ok_or_else(|| {
        c.value_err(
            &key,
            "expected a string",
            "a path to an atom_style sphere data file",
        )
    })?;
    let base = c.file.parent().unwrap_or(Path::new(""));
    let path = base.join(name);
    let data = crate::output::data_file::DataFile::read(&path).map_err(|e| {
        c.value_err(
            &key,
            e.to_string(),
            "an atom_style sphere data file (README, LAMMPS data files)",
        )
    })?;
    let mut by_type: Vec<Vec<&crate::output::data_file::DataAtom>> =
        vec![vec![]; data.atom_types as usize];
    for a in &data.atoms {
        by_type[a.kind as usize - 1].push(a);
    }
    let mut bodies = vec![];
    for (k, atoms) in by_type.iter_mut().enumerate() {
        let ty = k + 1;
        if atoms.is_empty() {
            return Err(c.value_err(
                &key,
                format!(
                    "{}: atom type {ty} has no atoms (each type is one body)",
                    path.display()
                ),
                "atom types 1..T that all have atoms",
            ));
        }
        atoms.sort_by_key(|a| a.id);
        let d = atoms[0].diameter;
        for a in atoms.iter() {
            if a.diameter != d {
                return Err(c.value_err(
                    &key,
                    format!(
                        "{}: atom {} has diameter {:e} m, atom {} of the same type {ty} has {:e} m",
                        path.display(),
                        a.id,
                        a.diameter,
                        atoms[0].id,
                        d
                    ),
                    "one diameter per atom type (a body has one radius)",
                ));
            }
            if ((a.density - material.density) / material.density).abs() > 1e-12 {
                return Err(c.value_err(
                    &key,
                    format!(
                        "{}: atom {} has density {:e} kg/m^3, the scene material {:e} kg/m^3",
                        path.display(),
                        a.id,
                        a.density,
                        material.density
                    ),
                    "the material's density (one material per scene)",
                ));
            }
        }
        let monomers: Vec<Vector3<f64>> = atoms.iter().map(|a| a.position).collect();
        let n = atoms.len() as f64;
        let velocity = atoms.iter().fold(Vector3::zeros(), |s, a| s + a.velocity) / n;
        bodies.push(Body {
            monomers,
            radius: 0.5 * d,
            velocity,
            angular_velocity: Vector3::zeros(),
            prescribed: false,
            monomer_velocities: Some(
                atoms
                    .iter()
                    .map(|a| MonomerVelocity {
                        velocity: a.velocity,
                        angular_velocity: a.omega,
                    })
                    .collect(),
            ),
            atom_ids: Some(atoms.iter().map(|a| a.id).collect()),
        });
    }
    Ok(bodies)
}

fn parse_run(c: &Ctx, t: &Table, n_bodies: usize) -> Result<RunSpec> {
    let p = "run";
    c.known(
        p,
        t,
        &[
            "dt",
            "auto_fraction",
            "steps",
            "duration",
            "stop",
            "max_steps",
            "hold_steps",
            "skin",
            "energy_every",
            "energy",
        ],
    )?;
    let auto_fraction = c.f64_in(
        p,
        t,
        "auto_fraction",
        |x| x > 0.0 && x <= crate::theory::DT_LIMIT_FRACTION,
        "0 < auto_fraction <= 0.125 (fraction of the fastest oscillation period)",
    )?;
    let dt = match t.get("dt") {
        Some(Value::String(s)) if s == "auto" => TimeStep::Auto {
            fraction: auto_fraction.unwrap_or(crate::theory::DT_AUTO_FRACTION),
        },
        Some(_) => {
            let dt = c
                .f64_in(p, t, "dt", positive, "a time step > 0 s, or \"auto\"")?
                .expect("present");
            if auto_fraction.is_some() {
                return Err(c.value_err(
                    "run.auto_fraction",
                    "only used with dt = \"auto\"",
                    "remove it, or set dt = \"auto\"",
                ));
            }
            TimeStep::Fixed(dt)
        }
        None => return Err(c.value_err("run.dt", "missing", "a time step > 0 s, or \"auto\"")),
    };
    let steps = match t.get("steps") {
        None => None,
        Some(Value::Integer(n)) if *n > 0 => Some(*n as u64),
        Some(v) => {
            return Err(c.value_err(
                "run.steps",
                format!("{v} is not a positive integer"),
                "an integer >= 1",
            ))
        }
    };
    let int_opt = |key: &str| -> Result<Option<u64>> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::Integer(n)) if *n > 0 => Ok(Some(*n as u64)),
            Some(v) => Err(c.value_err(
                &join(p, key),
                format!("{v} is not a positive integer"),
                "an integer >= 1",
            )),
        }
    };
    let duration = c.f64_in(p, t, "duration", positive, "> 0 s")?;
    let stop_kw = c.str_opt(p, t, "stop")?;
    let max_steps = int_opt("max_steps")?;
    let hold_steps = int_opt("hold_steps")?;
    let stop = match (steps, duration, stop_kw) {
        (Some(n), None, None) => Stop::Steps(n),
        (None, Some(d), None) => Stop::Duration(d),
        (None, None, Some("separated")) => {
            if n_bodies < 2 {
                return Err(c.value_err(
                    "run.stop",
                    "\"separated\" needs at least two bodies",
                    "two or more [[bodies]]",
                ));
            }
            Stop::Separated {
                max_steps: max_steps.ok_or_else(|| {
                    c.value_err(
                        "run.max_steps",
                        "missing (stop = \"separated\" needs a step cap)",
                        "an integer >= 1",
                    )
                })?,
                hold_steps: hold_steps.unwrap_or(1000),
            }
        }
        (None, None, Some(o)) => {
            return Err(c.value_err(
                "run.stop",
                format!("unknown stop condition `{o}`"),
                "\"separated\"",
            ))
        }
        (None, None, None) => {
            return Err(c.value_err(
                "run",
                "no stop condition",
                "exactly one of steps, duration, stop = \"separated\"",
            ))
        }
        _ => {
            return Err(c.value_err(
                "run",
                "more than one stop condition",
                "exactly one of steps, duration, stop = \"separated\"",
            ))
        }
    };
    if !matches!(stop, Stop::Separated { .. }) && (max_steps.is_some() || hold_steps.is_some()) {
        return Err(c.value_err(
            "run.max_steps",
            "only used with stop = \"separated\"",
            "remove it",
        ));
    }
    Ok(RunSpec {
        dt,
        stop,
        skin: c.f64_in(
            p,
            t,
            "skin",
            positive,
            "> 0 m (must exceed the break distance)",
        )?,
        energy_every: int_opt("energy_every")?.unwrap_or(100),
        energy: match t.get("energy") {
            None => true,
            Some(Value::Boolean(b)) => *b,
            Some(v) => {
                return Err(c.value_err(
                    &join(p, "energy"),
                    format!("{v} is not a boolean"),
                    "true (book the energy budget, the default) or false (no budget, faster)",
                ))
            }
        },
    })
}

/// `aggregate = "file"` of a body: the aggregate read from the file (path relative to the
/// scene's directory), or None when the body has no `aggregate` key.
fn aggregate_body(c: &Ctx, p: &str, t: &Table) -> Result<Option<crate::aggregate::Aggregate>> {
    let Some(name) = c.str_opt(p, t, "aggregate")? else {
        return Ok(None);
    };
    let key = join(p, "aggregate");
    if t.contains_key("monomers") {
        return Err(c.value_err(
            &key,
            "a body takes either `monomers` or `aggregate`, not both",
            "remove one of them",
        ));
    }
    let path = c.file.parent().unwrap_or(Path::new("")).join(name);
    let agg = crate::output::aggregate_io::load(&path).map_err(|e| {
        c.value_err(
            &key,
            e.to_string(),
            "a dustmd aggregate or extended XYZ file (`dustmd generate`), path relative to the scene",
        )
    })?;
    if agg.is_empty() {
        return Err(c.value_err(
            &key,
            format!("{}: no monomers", path.display()),
            "a non-empty aggregate",
        ));
    }
    Ok(Some(agg))
}

/// Apply `rotation` (about the body's centre of mass: `"random"` with `seed`, uniform on
/// SO(3), or a quaternion `[w, x, y, z]`, normalised) and then `offset = [x, y, z]` (m, added
/// to every centre) to a body's monomers.
fn place(c: &Ctx, p: &str, t: &Table, mut x: Vec<Vector3<f64>>) -> Result<Vec<Vector3<f64>>> {
    let rkey = join(p, "rotation");
    let valid = "\"random\" (with seed = <integer>) or a quaternion [w, x, y, z]";
    let seed = match t.get("seed") {
        None => None,
        Some(Value::Integer(s)) if *s >= 0 => Some(*s as u64),
        Some(v) => {
            return Err(c.value_err(
                &join(p, "seed"),
                format!("{v} is not a non-negative integer"),
                "an integer >= 0 (seed of the random rotation)",
            ))
        }
    };
    let q = match t.get("rotation") {
        None => None,
        Some(Value::String(s)) if s == "random" => {
            let seed = seed.ok_or_else(|| {
                c.value_err(
                    &join(p, "seed"),
                    "missing (rotation = \"random\" needs a seed)",
                    "an integer >= 0",
                )
            })?;
            Some(crate::aggregate::SeededRng::new(seed).rotation())
        }
        Some(Value::Array(a)) if a.len() == 4 => {
            let mut w = [0.0; 4];
            for (k, v) in a.iter().enumerate() {
                w[k] = match v {
                    Value::Float(f) => *f,
                    Value::Integer(i) => *i as f64,
                    _ => return Err(c.value_err(&rkey, "expected 4 numbers", valid)),
                };
            }
            let q = nalgebra::Quaternion::new(w[0], w[1], w[2], w[3]);
            let n = q.norm();
            if !(n.is_finite() && n > 0.0) {
                return Err(c.value_err(
                    &rkey,
                    "the quaternion has no direction (norm 0 or not finite)",
                    valid,
                ));
            }
            Some(UnitQuaternion::from_quaternion(q))
        }
        Some(v) => return Err(c.value_err(&rkey, format!("unsupported value {v}"), valid)),
    };
    if seed.is_some() && !matches!(t.get("rotation"), Some(Value::String(_))) {
        return Err(c.value_err(
            &join(p, "seed"),
            "only used with rotation = \"random\"",
            "remove it, or set rotation = \"random\"",
        ));
    }
    if let Some(q) = q {
        crate::aggregate::rigid::rotate_about_com(&mut x, &q);
    }
    if let Some(off) = c.vec3_opt(p, t, "offset")? {
        crate::aggregate::rigid::translate(&mut x, &off);
    }
    Ok(x)
}
