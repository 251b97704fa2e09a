//! Checkpoints of an aggregate collision (a sweep run), so that `dustmd sweep --resume`
//! continues a run in flight instead of starting it again: a full-size study run takes hours,
//! longer than a session.
//!
//! The file is a checkpoint of [`crate::experiment::run::checkpoint`] (the simulation's state,
//! bit for bit) whose run-loop extension holds the collision observer's state: the energy-drift
//! statistics, the step of the last contact change, the inter-body interface (contacts made,
//! broken, peak, first and last times, the live pairs), the channel samples so far and the
//! wall time spent before the checkpoint. The continued run gives the bits of the
//! uninterrupted one (tested in `tests/sweep_checkpoint.rs`).

use super::{AggregateCollision, ChannelSample, Interface};
use crate::engine::observe::Dissipation;
use crate::engine::system::System;
use crate::experiment::run::checkpoint::{Decoded, Persist, Reader, SceneIdentity, Writer};
use crate::experiment::run::DriftTracker;
use std::path::PathBuf;

/// When a running collision writes its checkpoint (checked every
/// [`super::CHECK_EVERY`] steps).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CheckpointEvery {
    /// At every multiple of this many steps.
    Steps(u64),
    /// When this much wall time (s) has passed since the start or the last checkpoint (the
    /// steps it falls on depend on the machine; the results do not).
    Seconds(f64),
}

/// Where and how often a collision checkpoints; an existing file at `path` is continued.
#[derive(Debug, Clone, PartialEq)]
pub struct CollisionCheckpoint {
    pub path: PathBuf,
    pub every: CheckpointEvery,
}

/// Identity of a collision for its checkpoint: the material, the system at t = 0, dt and the
/// settings the stop rules and records depend on.
pub(super) fn identity(c: &AggregateCollision, initial: &System) -> SceneIdentity {
    let run = format!(
        "aggregate collision: velocity {:?}, impact parameter {:?}, gap {:?}, time cap {:?}, \
         hold steps {}, settle time {:?}, thresholds {:?}, record every {}",
        c.velocity,
        c.impact_parameter,
        c.gap,
        c.time_cap,
        c.hold_steps,
        c.settle_time,
        c.thresholds,
        c.record_every
    );
    SceneIdentity::of_system(&format!("{:?}", c.material), initial, c.dt, run)
}

/// The collision observer's state beyond what [`crate::experiment::run::checkpoint::RunProgress`]
/// holds.
#[derive(Debug, Clone)]
pub(super) struct ObserverState {
    pub drift: DriftTracker,
    pub last_change: u64,
    pub interface: Interface,
    pub channels: Vec<ChannelSample>,
    /// Wall time of the run before this checkpoint (s).
    pub wall_s: f64,
}

impl Persist for ChannelSample {
    const SIZE: usize = 8 + 4 + <Dissipation as Persist>::SIZE + 8;
    fn put(&self, w: &mut Writer) {
        w.f64(self.time);
        w.u32(self.contacts);
        w.put(&self.dissipated);
        w.f64(self.kinetic);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        Ok(ChannelSample {
            time: r.f64(what)?,
            contacts: r.u32(what)?,
            dissipated: r.get(what)?,
            kinetic: r.f64(what)?,
        })
    }
}

impl Persist for (u32, u32) {
    const SIZE: usize = 8;
    fn put(&self, w: &mut Writer) {
        w.u32(self.0);
        w.u32(self.1);
    }
    fn get(r: &mut Reader<'_>, what: &str) -> Decoded<Self> {
        Ok((r.u32(what)?, r.u32(what)?))
    }
}

fn put_time(w: &mut Writer, t: Option<f64>) {
    w.put(&t.is_some());
    w.f64(t.unwrap_or(0.0));
}

fn get_time(r: &mut Reader<'_>, what: &str) -> Decoded<Option<f64>> {
    let some: bool = r.get(what)?;
    let t = r.f64(what)?;
    Ok(some.then_some(t))
}

impl ObserverState {
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::default();
        for x in self.drift.to_state() {
            w.f64(x);
        }
        w.u64(self.last_change);
        let i = &self.interface;
        w.u64(i.made);
        w.u64(i.broken);
        w.u64(i.peak as u64);
        put_time(&mut w, i.first_made);
        put_time(&mut w, i.last_broken);
        w.slice(&i.live);
        w.slice(&self.channels);
        w.f64(self.wall_s);
        w.buf
    }

    pub fn decode(bytes: &[u8]) -> Decoded<ObserverState> {
        let mut r = Reader::new(bytes);
        let mut drift = [0.0; DriftTracker::STATE_LEN];
        for x in &mut drift {
            *x = r.f64("the energy-drift statistics")?;
        }
        let last_change = r.u64("the step of the last contact change")?;
        let what = "the inter-body interface";
        let made = r.u64(what)?;
        let broken = r.u64(what)?;
        let peak = r.u64(what)? as usize;
        let first_made = get_time(&mut r, what)?;
        let last_broken = get_time(&mut r, what)?;
        let live: Vec<(u32, u32)> = r.vec("the live inter-body pairs")?;
        if live.windows(2).any(|p| p[0] >= p[1]) {
            return Err("the live inter-body pairs are not sorted".into());
        }
        let channels = r.vec("the channel samples")?;
        let wall_s = r.f64("the wall time")?;
        r.done()?;
        Ok(ObserverState {
            drift: DriftTracker::from_state(drift),
            last_change,
            interface: Interface {
                // the candidates are recomputed at the next observation
                generation: None,
                candidates: vec![],
                live,
                scratch: vec![],
                made,
                broken,
                peak,
                first_made,
                last_broken,
            },
            channels,
            wall_s,
        })
    }
}
