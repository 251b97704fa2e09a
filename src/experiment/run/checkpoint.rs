//! Checkpoints of `dustmd run` (`--checkpoint-every N`, `--restart FILE`): the complete state a
//! run continues from, so that the continued run is bit-identical to an uninterrupted one.
//!
//! What the next step depends on, and so what a checkpoint holds (taken at the end of a step):
//! the particles' positions, velocities, angular velocities, orientations and the forces and
//! torques of the last evaluation (the first half kick uses them); the neighbour list (its
//! pairs and the positions of its last build, which decide the next rebuild; the pair order is
//! the summation order of the force pass); the persistent contact list (live flags, tangential
//! spring energies, JKR solver roots of the last two evaluations, the slot histories: Wada
//! pointers and twist angles, LAMMPS tangential / rolling / twisting history, Thornton–Ning
//! state); the step counter, the dissipated energy per channel, the totals of the last
//! evaluation, the contacts made and broken; and the run's own state (E(0), the energy rows so
//! far, the largest tension and overlap seen, the steps the bodies have been apart). What the
//! force pass derives from these (CSR adjacency, thread partition, rotation matrices) is
//! rebuilt from them, in the same order.
//!
//! File format, version [`FORMAT_VERSION`]: little-endian binary, every f64 stored as its
//! IEEE-754 bits (so it round-trips exactly):
//!
//! | bytes | content                                                      |
//! |-------|--------------------------------------------------------------|
//! | 8     | magic `DUSTMDCK`                                             |
//! | 4     | format version (u32)                                         |
//! | 8     | payload length L (u64)                                       |
//! | L     | payload: the sections above, in the order of [`write`]      |
//! | 8     | FNV-1a 64 checksum of all bytes before it                    |
//!
//! The payload starts with the identity of the scene ([`SceneIdentity`]): a restart with a
//! scene that differs in its particles, material and model, or run settings is refused, naming
//! what differs.

use super::EnergyRow;
use crate::contact::{History, HistoryLayout, TnState};
use crate::engine::contact_list::ContactList;
use crate::engine::forces::StepTotals;
use crate::engine::neighbor::NeighborList;
use crate::engine::observe::{Channel, Dissipation, EnergyBudget};
use crate::engine::simulation::Simulation;
use crate::engine::system::System;
use crate::scene::Scene;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// Version of the checkpoint format written and read by this build.
pub const FORMAT_VERSION: u32 = 2;

/// Oldest format version this build still reads (version 1 has no extension section).
pub const OLDEST_FORMAT_VERSION: u32 = 1;

/// First bytes of a checkpoint file.
pub const MAGIC: &[u8; 8] = b"DUSTMDCK";

/// Name of the checkpoint file in a run's output directory.
pub const FILE_NAME: &str = "checkpoint.bin";

/// Bytes of the header (magic, version, payload length) and of the trailing checksum.
const HEADER: usize = 8 + 4 + 8;
const TRAILER: usize = 8;

pub use crate::error::{CheckpointError, Mismatch};

fn invalid(path: &Path, message: impl Into<String>) -> CheckpointError {
    CheckpointError::Invalid {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// FNV-1a, 64 bit (a fixed, documented hash: checkpoints are compared across processes).
#[derive(Debug, Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= x as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn f64s(&mut self, v: impl IntoIterator<Item = f64>) {
        for x in v {
            self.bytes(&x.to_bits().to_le_bytes());
        }
    }
}

/// What a checkpoint must match to continue a run: the scene's particles, physics and run
/// settings.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneIdentity {
    /// Number of particles.
    pub particles: u64,
    /// Time step (s), as bits.
    pub dt_bits: u64,
    /// Hash of the initial particle state (positions, velocities, angular velocities,
    /// orientations, radii, types, bodies, prescribed flags), as bits.
    pub initial_state: u64,
    /// Hash of the material, the contact model, the particle types, the pair table and the
    /// particles' masses and inertias.
    pub model: u64,
    /// The `[run]` settings (dt rule, stop rule, skin, energy booking and interval), as
    /// printed by `Debug`.
    pub run: String,
}

impl SceneIdentity {
    /// Identity of `scene`, from the system it built at t = 0 (`initial`) and its dt (s).
    pub fn new(scene: &Scene, initial: &System, dt: f64) -> Self {
        SceneIdentity::of_system(
            &format!("{:?}", scene.material),
            initial,
            dt,
            format!("{:?}", scene.run),
        )
    }

    /// Identity of a run that has no scene file (an aggregate collision of a sweep): the
    /// material as printed by `Debug`, the system at t = 0, the time step (s) and the run
    /// settings as text (what the stop rules and outputs depend on).
    pub fn of_system(material: &str, initial: &System, dt: f64, run: String) -> Self {
        let p = &initial.particles;
        let mut h = Fnv::new();
        let v3 = |v: &[Vector3<f64>]| v.iter().flat_map(|x| [x.x, x.y, x.z]).collect::<Vec<_>>();
        h.f64s(v3(&p.position));
        h.f64s(v3(&p.velocity));
        h.f64s(v3(&p.omega));
        h.f64s(p.orientation.iter().flat_map(|q| {
            let c = q.coords;
            [c.x, c.y, c.z, c.w]
        }));
        h.f64s(p.radius.iter().copied());
        for k in 0..p.len() {
            h.bytes(&p.kind[k].to_le_bytes());
            h.bytes(&p.body[k].to_le_bytes());
            h.bytes(&[p.prescribed[k] as u8]);
        }
        let initial_state = h.0;
        // `Debug` prints every f64 in its shortest round-trip form: equal text, equal bits
        let mut m = Fnv::new();
        m.bytes(
            format!(
                "{}|{:?}|{:?}|{:?}|{:?}",
                material,
                initial.model.spec,
                initial.model.materials,
                initial.model.types,
                initial.model.pairs
            )
            .as_bytes(),
        );
        // masses and inertias follow from the material
        m.f64s(p.mass.iter().copied());
        m.f64s(p.inertia.iter().copied());
        SceneIdentity {
            particles: p.len() as u64,
            dt_bits: dt.to_bits(),
            initial_state,
            model: m.0,
            run,
        }
    }

    /// The first component in which `self` (the checkpoint's) differs from `other` (the
    /// scene's): (what, checkpoint's value, scene's value). The time step comes last: it
    /// follows from the model and the run settings when those differ.
    fn difference(&self, other: &SceneIdentity) -> Option<(&'static str, String, String)> {
        let hex = |x: u64| format!("hash {x:016x}");
        if self.particles != other.particles {
            return Some((
                "the particle count",
                self.particles.to_string(),
                other.particles.to_string(),
            ));
        }
        if self.initial_state != other.initial_state {
            return Some((
                "the initial particle state (positions, velocities, radii, bodies)",
                hex(self.initial_state),
                hex(other.initial_state),
            ));
        }
        if self.model != other.model {
            return Some((
                "the material or contact model",
                hex(self.model),
                hex(other.model),
            ));
        }
        if self.run != other.run {
            return Some(("the [run] settings", self.run.clone(), other.run.clone()));
        }
        if self.dt_bits != other.dt_bits {
            let dt = |b: u64| format!("{:e} s", f64::from_bits(b));
            return Some(("the time step", dt(self.dt_bits), dt(other.dt_bits)));
        }
        None
    }
}

/// The state of `dustmd run` beyond the simulation.
#[derive(Debug, Clone)]
pub struct RunProgress<'a> {
    /// Energy budget at t = 0 (J).
    pub energy_initial: EnergyBudget,
    /// energy.csv rows so far.
    pub rows: Cow<'a, [EnergyRow]>,
    /// Largest tensile normal force seen so far (N; −∞ before any contact).
    pub max_tension: f64,
    /// Largest overlap seen so far (m; −∞ before any contact).
    pub max_overlap: f64,
    /// Consecutive steps the bodies have been apart (stop rule `separated`).
    pub apart_for: u64,
    /// State of the run loop beyond these (format version 2; empty for `dustmd run`): the
    /// observers of an aggregate collision in a sweep encode theirs here.
    pub extension: Cow<'a, [u8]>,
}

// ------------------------------------------------------------------------- encoding

/// Encoder of the payload (also of the state of other run loops: see
/// [`RunProgress::extension`]).
#[derive(Default)]
pub(crate) struct Writer {
    pub(crate) buf: Vec<u8>,
}

impl Writer {
    pub(crate) fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }
    pub(crate) fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub(crate) fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub(crate) fn str(&mut self, s: &str) {
        self.u64(s.len() as u64);
        self.buf.extend_from_slice(s.as_bytes());
    }
    pub(crate) fn put<T: Persist>(&mut self, v: &T) {
        v.put(self);
    }
    pub(crate) fn slice<T: Persist>(&mut self, v: &[T]) {
        self.u64(v.len() as u64);
        for x in v {
            x.put(self);
        }
    }
}

/// Decoder of the payload; errors name what was being read.
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

pub(crate) type Decoded<T> = std::result::Result<T, String>;

impl<'a> Reader<'a> {
    /// A reader of `bytes` from their start.
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, pos: 0 }
    }

    pub(crate) fn take(&mut self, n: usize, what: &str) -> Decoded<&'a [u8]> {
        if self.bytes.len() - self.pos < n {
            return Err(format!(
                "truncated inside {what} (byte {} of a {}-byte payload)",
                self.pos,
                self.bytes.len()
            ));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    pub(crate) fn u8(&mut self, what: &str) -> Decoded<u8> {
        Ok(self.take(1, what)?[0])
    }
    pub(crate) fn u32(&mut self, what: &str) -> Decoded<u32> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().unwrap()))
    }
    pub(crate) fn u64(&mut self, what: &str) -> Decoded<u64> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().unwrap()))
    }
    pub(crate) fn f64(&mut self, what: &str) -> Decoded<f64> {
        Ok(f64::from_bits(self.u64(what)?))
    }
    pub(crate) fn str(&mut self, what: &str) -> Decoded<String> {
        let n = self.u64(what)?;
        let n = usize::try_from(n).map_err(|_| format!("{what}: length {n} too large"))?;
        let b = self.take(n, what)?;
        String::from_utf8(b.to_vec()).map_err(|_| format!("{what} is not UTF-8"))
    }
    pub(crate) fn get<T: Persist>(&mut self, what: &str) -> Decoded<T> {
        T::get(self, what)
    }
    pub(crate) fn vec<T: Persist>(&mut self, what: &str) -> Decoded<Vec<T>> {
        let n = self.u64(what)?;
        // bound the count by the bytes left before allocating
        let left = (self.bytes.len() - self.pos) as u64;
        if n > left / T::SIZE as u64 {
            return Err(format!(
                "truncated inside {what} ({n} entries of {} bytes announced, {left} bytes left)",
                T::SIZE
            ));
        }
        (0..n).map(|_| T::get(self, what)).collect()
    }
    pub(crate) fn done(&self) -> Decoded<()> {
        if self.pos != self.bytes.len() {
            return Err(format!(
                "{} bytes of unknown content after the last section",
                self.bytes.len() - self.pos
            ));
        }
        Ok(())
    }
}

/// A state value with a fixed little-endian encoding.
pub(crate) trait Persist: Sized {
    /// Encoded size (bytes).
    const SIZE: usize;
    fn put(&self, w: &mut Writer);
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self>;
}

impl Persist for f64 {
    const SIZE: usize = 8;
    fn put(&self, w: &mut Writer) {
        w.f64(*self);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        r.f64(what)
    }
}

impl Persist for u32 {
    const SIZE: usize = 4;
    fn put(&self, w: &mut Writer) {
        w.u32(*self);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        r.u32(what)
    }
}

impl Persist for u64 {
    const SIZE: usize = 8;
    fn put(&self, w: &mut Writer) {
        w.u64(*self);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        r.u64(what)
    }
}

impl Persist for bool {
    const SIZE: usize = 1;
    fn put(&self, w: &mut Writer) {
        w.u8(*self as u8);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        match r.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("{what}: flag byte {b} (valid: 0 or 1)")),
        }
    }
}

impl Persist for [f64; 2] {
    const SIZE: usize = 16;
    fn put(&self, w: &mut Writer) {
        w.f64(self[0]);
        w.f64(self[1]);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        Ok([r.f64(what)?, r.f64(what)?])
    }
}

impl Persist for Vector3<f64> {
    const SIZE: usize = 24;
    fn put(&self, w: &mut Writer) {
        w.f64(self.x);
        w.f64(self.y);
        w.f64(self.z);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        Ok(Vector3::new(r.f64(what)?, r.f64(what)?, r.f64(what)?))
    }
}

impl Persist for UnitQuaternion<f64> {
    const SIZE: usize = 32;
    fn put(&self, w: &mut Writer) {
        let c = self.coords;
        for x in [c.x, c.y, c.z, c.w] {
            w.f64(x);
        }
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        let (x, y, z, s) = (r.f64(what)?, r.f64(what)?, r.f64(what)?, r.f64(what)?);
        // the stored bits as they were (no renormalisation)
        Ok(UnitQuaternion::new_unchecked(Quaternion::new(s, x, y, z)))
    }
}

impl Persist for TnState {
    const SIZE: usize = 9 * 8 + 1;
    fn put(&self, w: &mut Writer) {
        let TnState {
            max_overlap,
            max_force,
            prev_overlap,
            prev_force,
            prev_stored,
            unload_radius,
            residual_overlap,
            detach_overlap,
            detach_force,
            flags,
        } = *self;
        for x in [
            max_overlap,
            max_force,
            prev_overlap,
            prev_force,
            prev_stored,
            unload_radius,
            residual_overlap,
            detach_overlap,
            detach_force,
        ] {
            w.f64(x);
        }
        w.u8(flags);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        Ok(TnState {
            max_overlap: r.f64(what)?,
            max_force: r.f64(what)?,
            prev_overlap: r.f64(what)?,
            prev_force: r.f64(what)?,
            prev_stored: r.f64(what)?,
            unload_radius: r.f64(what)?,
            residual_overlap: r.f64(what)?,
            detach_overlap: r.f64(what)?,
            detach_force: r.f64(what)?,
            flags: r.u8(what)?,
        })
    }
}

/// The channels in [`Channel::ALL`] order, then the legacy `cap` slot of format 1 (always 0;
/// see [`crate::channel`]).
impl Persist for Dissipation {
    const SIZE: usize = (Channel::COUNT + 1) * 8;
    fn put(&self, w: &mut Writer) {
        for x in self.to_array() {
            w.f64(x);
        }
        w.f64(0.0);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        let mut d = Dissipation::ZERO;
        for c in Channel::ALL {
            d[c] = r.f64(what)?;
        }
        // the legacy `cap` slot: no kernel ever booked into it
        r.f64(what)?;
        Ok(d)
    }
}

impl Persist for EnergyBudget {
    const SIZE: usize = 4 * 8 + Dissipation::SIZE;
    fn put(&self, w: &mut Writer) {
        let EnergyBudget {
            kinetic_translation,
            kinetic_rotation,
            stored_normal,
            stored_springs,
            dissipated,
        } = *self;
        for x in [
            kinetic_translation,
            kinetic_rotation,
            stored_normal,
            stored_springs,
        ] {
            w.f64(x);
        }
        w.put(&dissipated);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        Ok(EnergyBudget {
            kinetic_translation: r.f64(what)?,
            kinetic_rotation: r.f64(what)?,
            stored_normal: r.f64(what)?,
            stored_springs: r.f64(what)?,
            dissipated: r.get(what)?,
        })
    }
}

impl Persist for StepTotals {
    const SIZE: usize = 4 * 8 + Dissipation::SIZE + 3 * 4;
    fn put(&self, w: &mut Writer) {
        let StepTotals {
            stored_normal,
            stored_springs,
            dissipated,
            max_tension,
            max_overlap,
            made,
            broken,
            active,
            // (a diagnostic of the kernel choice, not state: not kept)
            lane_contacts: _,
        } = *self;
        w.f64(stored_normal);
        w.f64(stored_springs);
        w.put(&dissipated);
        w.f64(max_tension);
        w.f64(max_overlap);
        for x in [made, broken, active] {
            w.u32(x);
        }
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        Ok(StepTotals {
            stored_normal: r.f64(what)?,
            stored_springs: r.f64(what)?,
            dissipated: r.get(what)?,
            max_tension: r.f64(what)?,
            max_overlap: r.f64(what)?,
            made: r.u32(what)?,
            broken: r.u32(what)?,
            active: r.u32(what)?,
            lane_contacts: 0,
        })
    }
}

impl Persist for EnergyRow {
    const SIZE: usize = 8 + 5 * 8 + Dissipation::SIZE + 8 + 4;
    fn put(&self, w: &mut Writer) {
        let EnergyRow {
            step,
            time,
            kinetic_translation,
            kinetic_rotation,
            stored_normal,
            stored_springs,
            dissipated,
            total,
            contacts,
        } = *self;
        w.u64(step);
        for x in [
            time,
            kinetic_translation,
            kinetic_rotation,
            stored_normal,
            stored_springs,
        ] {
            w.f64(x);
        }
        w.put(&dissipated);
        w.f64(total);
        w.u32(contacts);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        Ok(EnergyRow {
            step: r.u64(what)?,
            time: r.f64(what)?,
            kinetic_translation: r.f64(what)?,
            kinetic_rotation: r.f64(what)?,
            stored_normal: r.f64(what)?,
            stored_springs: r.f64(what)?,
            dissipated: r.get(what)?,
            total: r.f64(what)?,
            contacts: r.u32(what)?,
        })
    }
}

impl Persist for HistoryLayout {
    const SIZE: usize = 1;
    fn put(&self, w: &mut Writer) {
        let HistoryLayout {
            pointers,
            twist,
            sliding,
            rolling,
            normal,
        } = *self;
        w.u8(pointers as u8
            | (twist as u8) << 1
            | (sliding as u8) << 2
            | (rolling as u8) << 3
            | (normal as u8) << 4);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        let b = r.u8(what)?;
        if b >> 5 != 0 {
            return Err(format!("{what}: unknown history slots in {b:#04x}"));
        }
        Ok(HistoryLayout {
            pointers: b & 1 != 0,
            twist: b & 2 != 0,
            sliding: b & 4 != 0,
            rolling: b & 8 != 0,
            normal: b & 16 != 0,
        })
    }
}

impl Persist for History {
    const SIZE: usize = 1 + 6 * 8;
    fn put(&self, w: &mut Writer) {
        let History {
            layout,
            pointer_i,
            pointer_j,
            twist,
            sliding,
            rolling,
            normal,
        } = self;
        w.put(layout);
        w.slice(pointer_i);
        w.slice(pointer_j);
        w.slice(twist);
        w.slice(sliding);
        w.slice(rolling);
        w.slice(normal);
    }
    fn get(r: &mut Reader<'_>, _what: &str) -> Decoded<Self> {
        Ok(History {
            layout: r.get("the history layout")?,
            pointer_i: r.vec("the Wada pointers n_i")?,
            pointer_j: r.vec("the Wada pointers n_j")?,
            twist: r.vec("the twist history")?,
            sliding: r.vec("the sliding (mindlin) history")?,
            rolling: r.vec("the rolling (sds) history")?,
            normal: r.vec("the Thornton-Ning history")?,
        })
    }
}

/// The bits of every field of a budget.
fn budget_bits(e: &EnergyBudget) -> [u64; 4 + Channel::COUNT] {
    let d = e.dissipated.to_array();
    let mut bits = [0; 4 + Channel::COUNT];
    for (b, x) in bits.iter_mut().zip(
        [
            e.kinetic_translation,
            e.kinetic_rotation,
            e.stored_normal,
            e.stored_springs,
        ]
        .into_iter()
        .chain(d),
    ) {
        *b = x.to_bits();
    }
    bits
}

// ------------------------------------------------------------------------- the file

/// A checkpoint read from a file (checked for format and integrity; [`Checkpoint::restore`]
/// checks it against the scene).
#[derive(Debug, Clone)]
pub struct Checkpoint {
    path: PathBuf,
    dustmd_version: String,
    scene: String,
    identity: SceneIdentity,
    step: u64,
    time: f64,
    contacts_made: u64,
    contacts_broken: u64,
    position: Vec<Vector3<f64>>,
    velocity: Vec<Vector3<f64>>,
    omega: Vec<Vector3<f64>>,
    orientation: Vec<UnitQuaternion<f64>>,
    force: Vec<Vector3<f64>>,
    torque: Vec<Vector3<f64>>,
    dissipated: Dissipation,
    last: StepTotals,
    neighbor_builds: u64,
    reference: Vec<Vector3<f64>>,
    pair_i: Vec<u32>,
    pair_j: Vec<u32>,
    active: Vec<bool>,
    spring_energy: Vec<f64>,
    solver_u: Vec<[f64; 2]>,
    history: History,
    progress: RunProgress<'static>,
}

/// Write the state of `sim` and the run's `progress` to `path`, atomically (temporary file in
/// the same directory, then rename: an interrupted write leaves the previous checkpoint).
/// `scene` names the scene file, `identity` is the scene's at t = 0.
pub fn write(
    path: &Path,
    scene: &str,
    identity: &SceneIdentity,
    sim: &Simulation,
    progress: &RunProgress<'_>,
) -> std::result::Result<(), CheckpointError> {
    let mut w = Writer::default();
    // identity
    w.str(env!("CARGO_PKG_VERSION"));
    w.str(scene);
    let SceneIdentity {
        particles,
        dt_bits,
        initial_state,
        model,
        ref run,
    } = *identity;
    for x in [particles, dt_bits, initial_state, model] {
        w.u64(x);
    }
    w.str(run);
    // counters
    w.u64(sim.step);
    w.f64(sim.time);
    w.u64(sim.contacts_made);
    w.u64(sim.contacts_broken);
    // particles
    let p = &sim.system.particles;
    w.slice(&p.position);
    w.slice(&p.velocity);
    w.slice(&p.omega);
    w.slice(&p.orientation);
    w.slice(&p.force);
    w.slice(&p.torque);
    // energy accumulators, last evaluation
    w.put(&sim.dissipated);
    w.put(&sim.last);
    // neighbour list (its pairs are the contact list's: `adopt` copies them)
    let (nl, c) = (&sim.neighbors, &sim.contacts);
    debug_assert!(nl.i == c.i() && nl.j == c.j());
    w.u64(nl.builds);
    w.slice(nl.reference());
    w.slice(c.i());
    w.slice(c.j());
    // contact list
    w.slice(&c.active);
    w.slice(&c.spring_energy);
    w.slice(&c.solver_u);
    w.put(&c.history);
    // run progress
    w.put(&progress.energy_initial);
    w.slice(&progress.rows);
    w.f64(progress.max_tension);
    w.f64(progress.max_overlap);
    w.u64(progress.apart_for);
    w.u64(progress.extension.len() as u64);
    w.buf.extend_from_slice(&progress.extension);

    let payload = w.buf;
    let mut bytes = Vec::with_capacity(HEADER + payload.len() + TRAILER);
    bytes.extend_from_slice(MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&payload);
    let mut h = Fnv::new();
    h.bytes(&bytes);
    bytes.extend_from_slice(&h.0.to_le_bytes());
    crate::output::write_atomic(path, &bytes).map_err(|e| match e {
        crate::Error::Io { path, source } => CheckpointError::Io {
            path,
            error: source,
        },
        other => invalid(path, other.to_string()),
    })
}

impl Checkpoint {
    /// Read and check a checkpoint file: magic, format version, length, checksum, content.
    pub fn read(path: &Path) -> std::result::Result<Checkpoint, CheckpointError> {
        let bytes = std::fs::read(path).map_err(|error| CheckpointError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Checkpoint::from_bytes(&bytes, path)
    }

    /// Decode checkpoint bytes (`path` names them in messages).
    pub fn from_bytes(
        bytes: &[u8],
        path: &Path,
    ) -> std::result::Result<Checkpoint, CheckpointError> {
        let bad = |m: String| invalid(path, m);
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(bad(format!(
                "not a dustmd checkpoint (it does not start with `DUSTMDCK`; {} bytes)",
                bytes.len()
            )));
        }
        if bytes.len() < HEADER + TRAILER {
            return Err(bad(format!(
                "truncated: {} bytes, shorter than the {}-byte header and checksum",
                bytes.len(),
                HEADER + TRAILER
            )));
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
        if !(OLDEST_FORMAT_VERSION..=FORMAT_VERSION).contains(&version) {
            return Err(bad(format!(
                "format version {version}; this dustmd reads versions {OLDEST_FORMAT_VERSION} to {FORMAT_VERSION} \
                 (write a new checkpoint with this dustmd)"
            )));
        }
        let len = u64::from_le_bytes(bytes[12..20].try_into().unwrap());
        let expected = (HEADER + TRAILER) as u64 + len;
        if bytes.len() as u64 != expected {
            return Err(bad(format!(
                "{} bytes, but its header announces {expected} bytes: {}",
                bytes.len(),
                if (bytes.len() as u64) < expected {
                    "the file is truncated"
                } else {
                    "extra bytes follow the checkpoint"
                }
            )));
        }
        let body = &bytes[..bytes.len() - TRAILER];
        let stored = u64::from_le_bytes(bytes[bytes.len() - TRAILER..].try_into().unwrap());
        let mut h = Fnv::new();
        h.bytes(body);
        if h.0 != stored {
            return Err(bad(format!(
                "checksum mismatch (stored {stored:016x}, computed {:016x}): the file is corrupt",
                h.0
            )));
        }
        Checkpoint::decode(&body[HEADER..], version, path).map_err(bad)
    }

    fn decode(payload: &[u8], version: u32, path: &Path) -> Decoded<Checkpoint> {
        let mut r = Reader {
            bytes: payload,
            pos: 0,
        };
        let dustmd_version = r.str("the dustmd version")?;
        let scene = r.str("the scene name")?;
        let id = "the scene identity";
        let identity = SceneIdentity {
            particles: r.u64(id)?,
            dt_bits: r.u64(id)?,
            initial_state: r.u64(id)?,
            model: r.u64(id)?,
            run: r.str(id)?,
        };
        let step = r.u64("the step counter")?;
        let time = r.f64("the simulated time")?;
        let contacts_made = r.u64("the contacts made")?;
        let contacts_broken = r.u64("the contacts broken")?;
        let ck = Checkpoint {
            path: path.to_path_buf(),
            dustmd_version,
            scene,
            identity,
            step,
            time,
            contacts_made,
            contacts_broken,
            position: r.vec("the positions")?,
            velocity: r.vec("the velocities")?,
            omega: r.vec("the angular velocities")?,
            orientation: r.vec("the orientations")?,
            force: r.vec("the forces")?,
            torque: r.vec("the torques")?,
            dissipated: r.get("the dissipated energy")?,
            last: r.get("the totals of the last evaluation")?,
            neighbor_builds: r.u64("the neighbour builds")?,
            reference: r.vec("the neighbour reference positions")?,
            pair_i: r.vec("the pairs (i)")?,
            pair_j: r.vec("the pairs (j)")?,
            active: r.vec("the live contact flags")?,
            spring_energy: r.vec("the spring energies")?,
            solver_u: r.vec("the JKR solver roots")?,
            history: r.get("the contact history")?,
            progress: RunProgress {
                energy_initial: r.get("the initial energy budget")?,
                rows: Cow::Owned(r.vec("the energy rows")?),
                max_tension: r.f64("the largest tension")?,
                max_overlap: r.f64("the largest overlap")?,
                apart_for: r.u64("the steps apart")?,
                extension: Cow::Owned(if version >= 2 {
                    let n = r.u64("the run-loop state")?;
                    let n = usize::try_from(n)
                        .map_err(|_| format!("the run-loop state: length {n} too large"))?;
                    r.take(n, "the run-loop state")?.to_vec()
                } else {
                    vec![]
                }),
            },
        };
        r.done()?;
        ck.check_consistent()?;
        Ok(ck)
    }

    /// Array lengths and pair indices agree with each other (they were written from one
    /// simulation; a mismatch means a damaged or foreign file).
    fn check_consistent(&self) -> Decoded<()> {
        let n = self.identity.particles;
        for (what, len) in [
            ("positions", self.position.len()),
            ("velocities", self.velocity.len()),
            ("angular velocities", self.omega.len()),
            ("orientations", self.orientation.len()),
            ("forces", self.force.len()),
            ("torques", self.torque.len()),
        ] {
            if len as u64 != n {
                return Err(format!("{len} {what} for {n} particles"));
            }
        }
        let reference = self.reference.len() as u64;
        if reference != n && reference != 0 {
            return Err(format!(
                "{reference} neighbour reference positions for {n} particles"
            ));
        }
        let pairs = self.pair_i.len();
        let h = &self.history;
        let l = h.layout;
        for (what, len, want) in [
            ("pairs (j)", self.pair_j.len(), pairs),
            ("live contact flags", self.active.len(), pairs),
            ("spring energies", self.spring_energy.len(), pairs),
            ("JKR solver roots", self.solver_u.len(), pairs),
            (
                "Wada pointers n_i",
                h.pointer_i.len(),
                pairs * l.pointers as usize,
            ),
            (
                "Wada pointers n_j",
                h.pointer_j.len(),
                pairs * l.pointers as usize,
            ),
            ("twist histories", h.twist.len(), pairs * l.twist as usize),
            (
                "sliding histories",
                h.sliding.len(),
                pairs * l.sliding as usize,
            ),
            (
                "rolling histories",
                h.rolling.len(),
                pairs * l.rolling as usize,
            ),
            (
                "Thornton-Ning histories",
                h.normal.len(),
                pairs * l.normal as usize,
            ),
        ] {
            if len != want {
                return Err(format!("{len} {what} for {pairs} pairs (expected {want})"));
            }
        }
        // pairs sorted by (i, j), i < j < n: what `NeighborList::build` produces and
        // `ContactList::adopt` relies on
        let mut prev: Option<(u32, u32)> = None;
        for (k, (&a, &b)) in self.pair_i.iter().zip(&self.pair_j).enumerate() {
            if !(a < b && (b as u64) < n) || prev.is_some_and(|p| p >= (a, b)) {
                return Err(format!(
                    "pair {k} = ({a}, {b}) is not a sorted pair of distinct particles below {n}"
                ));
            }
            prev = Some((a, b));
        }
        Ok(())
    }

    /// Scene file the checkpoint was written for (as named then).
    pub fn scene(&self) -> &str {
        &self.scene
    }

    /// Steps done when it was written.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Contacts made and broken, and neighbour-list builds, up to its step.
    pub fn counters(&self) -> (u64, u64, u64) {
        (
            self.contacts_made,
            self.contacts_broken,
            self.neighbor_builds,
        )
    }

    /// Consecutive steps the bodies had been apart (stop rule `separated`).
    pub fn apart_for(&self) -> u64 {
        self.progress.apart_for
    }

    /// Put the checkpoint's state into `sim`, a simulation freshly built from `scene` (whose
    /// identity at t = 0 is `identity` and whose initial energy budget is `energy_initial`),
    /// and return the run's progress. Refuses a checkpoint of another dustmd version or scene.
    pub fn restore(
        self,
        sim: &mut Simulation,
        scene: &str,
        identity: &SceneIdentity,
        energy_initial: &EnergyBudget,
    ) -> std::result::Result<RunProgress<'static>, CheckpointError> {
        let version = env!("CARGO_PKG_VERSION");
        if self.dustmd_version != version {
            return Err(invalid(
                &self.path,
                format!(
                    "written by dustmd {}; this is dustmd {version} (a run continues bit for bit \
                     only with the version that started it)",
                    self.dustmd_version
                ),
            ));
        }
        let mismatch = |what, checkpoint, current| CheckpointError::SceneMismatch {
            path: self.path.clone(),
            detail: Box::new(Mismatch {
                written_for: self.scene.clone(),
                scene: scene.to_string(),
                what,
                checkpoint,
                current,
            }),
        };
        if let Some((what, a, b)) = self.identity.difference(identity) {
            return Err(mismatch(what, a, b));
        }
        let layout = sim.contacts.history.layout;
        if self.history.layout != layout {
            return Err(mismatch(
                "the contact history layout",
                format!("{:?}", self.history.layout),
                format!("{layout:?}"),
            ));
        }
        // the same scene and build evaluate the same t = 0 budget, to the bit
        let e0 = &self.progress.energy_initial;
        if budget_bits(e0) != budget_bits(energy_initial) {
            return Err(mismatch(
                "the initial energy budget",
                format!("{:e} J", e0.total()),
                format!("{:e} J", energy_initial.total()),
            ));
        }
        let n = sim.system.particles.len();
        let p = &mut sim.system.particles;
        p.position = self.position;
        p.velocity = self.velocity;
        p.omega = self.omega;
        p.orientation = self.orientation;
        p.force = self.force;
        p.torque = self.torque;
        sim.neighbors = NeighborList::restored(
            sim.neighbors.skin,
            self.pair_i,
            self.pair_j,
            self.reference,
            self.neighbor_builds,
        );
        sim.contacts = ContactList::restored(
            &sim.neighbors,
            self.active,
            self.spring_energy,
            self.solver_u,
            self.history,
            n,
        );
        sim.step = self.step;
        sim.time = self.time;
        sim.dissipated = self.dissipated;
        sim.last = self.last;
        sim.forget_stored_energies();
        sim.contacts_made = self.contacts_made;
        sim.contacts_broken = self.contacts_broken;
        Ok(self.progress)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_round_trip_to_the_bit() {
        let mut w = Writer::default();
        let v = Vector3::new(-0.0, f64::MIN_POSITIVE, 1.0 / 3.0);
        let q = UnitQuaternion::from_euler_angles(0.1, -0.2, 0.3);
        let tn = TnState {
            max_overlap: 1e-9,
            flags: 5,
            ..Default::default()
        };
        w.put(&v);
        w.put(&q);
        w.put(&tn);
        w.put(&f64::NAN);
        w.put(&true);
        let mut r = Reader {
            bytes: &w.buf,
            pos: 0,
        };
        let v2: Vector3<f64> = r.get("v").unwrap();
        let q2: UnitQuaternion<f64> = r.get("q").unwrap();
        let tn2: TnState = r.get("tn").unwrap();
        let nan: f64 = r.get("nan").unwrap();
        assert!(r.get::<bool>("flag").unwrap());
        r.done().unwrap();
        assert_eq!(v2.map(f64::to_bits), v.map(f64::to_bits));
        assert_eq!(q2.coords.map(f64::to_bits), q.coords.map(f64::to_bits));
        assert_eq!(tn2, tn);
        assert_eq!(nan.to_bits(), f64::NAN.to_bits());
    }

    #[test]
    fn an_announced_count_beyond_the_bytes_is_refused_before_allocating() {
        let mut w = Writer::default();
        w.u64(u64::MAX / 2);
        let mut r = Reader {
            bytes: &w.buf,
            pos: 0,
        };
        let e = r.vec::<Vector3<f64>>("the positions").unwrap_err();
        assert!(e.contains("truncated inside the positions"), "{e}");
    }
}
