//! The one run loop: [`Simulation::run_until`] steps a simulation until a stop condition
//! ([`Stop`]) or an observer ([`Observer`]) ends the run. Everything a run records (energy
//! rows, trajectory frames, channel samples, checkpoints, progress lines) and every stop rule
//! that needs the state (bodies separated, aggregate settled) is an observer plugged into it;
//! contact creation and breaking reach the observers as [`ContactEvent`]s.
//!
//! Per step, in this order: the step itself; the contact events of the step (when any contact
//! was made or broken), to every observer; [`Observer::on_step`] of each observer in slice order
//! (an observer returning [`Control::Stop`] ends the run after this step, the observers after it
//! are not called for it); the [`Stop::When`] predicate. At the end, [`Observer::finish`] of
//! every observer. Observers only read the simulation: the trajectory is the one of a bare
//! `step()` loop, bit for bit.

use crate::engine::simulation::Simulation;
use crate::error::Result;
use std::time::Instant;

/// Why a run stopped: the name recorded in outputs (`stopped_by`).
pub type StopReason = &'static str;

/// A custom stop rule: asked after every step, returns the reason to stop.
pub type StopPredicate<'a> = Box<dyn FnMut(&Simulation) -> Option<StopReason> + 'a>;

/// When [`Simulation::run_until`] stops by itself (observers can stop it earlier).
pub enum Stop<'a> {
    /// When the step counter reaches this step (absolute: a continued run stops at the same
    /// step as an uninterrupted one). Reason `"steps"`.
    Steps(u64),
    /// After this simulated time (s): `round(duration / dt)` steps, at least 1. Reason
    /// `"duration"`.
    Duration(f64),
    /// Only when an observer or the predicate stops it, or at the step limit (reason
    /// `at_limit`): the predicate is asked after every step and returns the reason to stop.
    When {
        max_steps: u64,
        at_limit: StopReason,
        predicate: StopPredicate<'a>,
    },
    /// Only when an observer stops it, or at the step limit (reason `at_limit`).
    Observers {
        max_steps: u64,
        at_limit: StopReason,
    },
}

impl Stop<'_> {
    /// The step at which the run stops at the latest, for a time step `dt` (s).
    pub fn step_limit(&self, dt: f64) -> u64 {
        match *self {
            Stop::Steps(n) => n,
            Stop::Duration(d) => ((d / dt).round() as u64).max(1),
            Stop::When { max_steps, .. } | Stop::Observers { max_steps, .. } => max_steps,
        }
    }

    /// The reason recorded when the run reaches [`Stop::step_limit`].
    pub fn limit_reason(&self) -> StopReason {
        match self {
            Stop::Steps(_) => "steps",
            Stop::Duration(_) => "duration",
            Stop::When { at_limit, .. } | Stop::Observers { at_limit, .. } => at_limit,
        }
    }
}

/// What an observer tells the loop after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    Continue,
    /// End the run after this step, recording this reason.
    Stop(StopReason),
}

/// Contacts made and broken in one step (reported only for steps with any).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ContactEvent {
    /// Step at which they happened.
    pub step: u64,
    /// Contacts created in this step.
    pub made: u32,
    /// Contacts broken in this step.
    pub broken: u32,
}

/// Something plugged into the run loop: reads the simulation after each step.
pub trait Observer {
    /// After every step (the default: nothing).
    fn on_step(&mut self, _sim: &Simulation) -> Result<Control> {
        Ok(Control::Continue)
    }
    /// When contacts were made or broken in the step, before [`Observer::on_step`].
    fn on_event(&mut self, _sim: &Simulation, _event: ContactEvent) -> Result<()> {
        Ok(())
    }
    /// Once, when the run stopped (also when it stopped before its first step).
    fn finish(&mut self, _sim: &Simulation, _stopped_by: StopReason) -> Result<()> {
        Ok(())
    }
}

/// Where progress lines go (the CLI prints them; the library never does).
pub type ProgressSink<'a> = &'a mut (dyn FnMut(&str) + Send);

/// Progress lines every tenth of the run: `step s/limit (p %), c contacts, t s`.
pub struct Progress<'a> {
    sink: ProgressSink<'a>,
    limit: u64,
    next: u64,
    start: Instant,
}

impl<'a> Progress<'a> {
    /// Lines for a run to step `limit`, resumed at step `from` (a continued run reports at the
    /// same tenths as an uninterrupted one), wall time counted from `start`.
    pub fn new(sink: ProgressSink<'a>, limit: u64, from: u64, start: Instant) -> Self {
        let tenth = limit / 10;
        let mut next = tenth;
        if let Some(done) = from.checked_div(tenth) {
            next *= done + 1;
        }
        Progress {
            sink,
            limit,
            next,
            start,
        }
    }
}

impl Observer for Progress<'_> {
    fn on_step(&mut self, sim: &Simulation) -> Result<Control> {
        if sim.step >= self.next && self.next > 0 {
            (self.sink)(&format!(
                "step {}/{} ({:.0} %), {} contacts, {:.1} s",
                sim.step,
                self.limit,
                100.0 * sim.step as f64 / self.limit as f64,
                sim.last.active,
                self.start.elapsed().as_secs_f64()
            ));
            self.next += self.limit / 10;
        }
        Ok(Control::Continue)
    }
}

/// The largest tensile normal force (N) and overlap (m) of any contact over the steps seen,
/// starting from given values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    pub max_tension: f64,
    pub max_overlap: f64,
}

impl Observer for Extremes {
    fn on_step(&mut self, sim: &Simulation) -> Result<Control> {
        self.max_tension = self.max_tension.max(sim.last.max_tension);
        self.max_overlap = self.max_overlap.max(sim.last.max_overlap);
        Ok(Control::Continue)
    }
}

/// A closure called after every step, as an observer (for a one-off record).
pub struct EachStep<F>(pub F);

impl<F: FnMut(&Simulation)> Observer for EachStep<F> {
    fn on_step(&mut self, sim: &Simulation) -> Result<Control> {
        (self.0)(sim);
        Ok(Control::Continue)
    }
}

impl Simulation {
    /// Step until `stop` or an observer ends the run (see the module doc for the order of
    /// calls); returns why it stopped. A run already at its step limit takes no step.
    pub fn run_until(
        &mut self,
        mut stop: Stop<'_>,
        observers: &mut [&mut dyn Observer],
    ) -> Result<StopReason> {
        let limit = stop.step_limit(self.dt);
        let mut reason = stop.limit_reason();
        'run: while self.step < limit {
            self.step()?;
            if self.last.made > 0 || self.last.broken > 0 {
                let event = ContactEvent {
                    step: self.step,
                    made: self.last.made,
                    broken: self.last.broken,
                };
                for o in observers.iter_mut() {
                    o.on_event(self, event)?;
                }
            }
            for o in observers.iter_mut() {
                if let Control::Stop(r) = o.on_step(self)? {
                    reason = r;
                    break 'run;
                }
            }
            if let Stop::When { predicate, .. } = &mut stop {
                if let Some(r) = predicate(self) {
                    reason = r;
                    break 'run;
                }
            }
        }
        for o in observers.iter_mut() {
            o.finish(self, reason)?;
        }
        Ok(reason)
    }

    /// Step `steps` more times with nothing observing (benchmarks, probes).
    pub fn advance(&mut self, steps: u64) -> Result<()> {
        let to = self.step + steps;
        self.run_until(Stop::Steps(to), &mut []).map(|_| ())
    }
}
