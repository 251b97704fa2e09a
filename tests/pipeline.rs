//! Issue 11 item 2: the one run loop (`Simulation::run_until`) with stop conditions as values
//! and observers plugged in. Observers only read: the trajectory is the one of a bare step loop,
//! bit for bit; contact made/broken reach them as events; an observer or a predicate stops the
//! run after the step it saw, and `finish` is called once with the reason.

mod common;

use common::{elastic_ball, stir};
use dustmd::engine::pipeline::{ContactEvent, Control, Observer, Stop, StopReason};
use dustmd::engine::simulation::{Backend, RunOptions, Simulation};
use dustmd::error::Result;
use dustmd::experiment::bench::effect_configs;

/// A stirred Wada ball: contacts are made and broken within a few hundred steps.
fn setup() -> Simulation {
    let (_, model) = effect_configs()[4];
    let mut sys = elastic_ball(&model, 4e-6);
    stir(&mut sys, 5);
    Simulation::new(
        sys,
        RunOptions {
            skin: Some(2e-9),
            ..RunOptions::new(5e-11, Backend::Serial)
        },
    )
    .unwrap()
}

/// Records what the loop tells it.
#[derive(Default)]
struct Log {
    steps: Vec<u64>,
    made: u64,
    broken: u64,
    event_steps: Vec<u64>,
    finished: Vec<(u64, StopReason)>,
    stop_at: Option<u64>,
}

impl Observer for Log {
    fn on_step(&mut self, sim: &Simulation) -> Result<Control> {
        self.steps.push(sim.step);
        Ok(match self.stop_at {
            Some(s) if sim.step == s => Control::Stop("log"),
            _ => Control::Continue,
        })
    }
    fn on_event(&mut self, sim: &Simulation, e: ContactEvent) -> Result<()> {
        assert_eq!(e.step, sim.step);
        assert!(e.made > 0 || e.broken > 0);
        self.made += e.made as u64;
        self.broken += e.broken as u64;
        self.event_steps.push(e.step);
        Ok(())
    }
    fn finish(&mut self, sim: &Simulation, stopped_by: StopReason) -> Result<()> {
        self.finished.push((sim.step, stopped_by));
        Ok(())
    }
}

#[test]
fn observed_run_is_bit_identical_to_a_bare_loop_and_reports_every_event() {
    let steps = 300;
    let mut bare = setup();
    for _ in 0..steps {
        bare.step().unwrap();
    }
    let mut run = setup();
    let mut log = Log::default();
    let reason = run.run_until(Stop::Steps(steps), &mut [&mut log]).unwrap();
    assert_eq!(reason, "steps");
    common::assert_same_particles(&bare, &run, "bare loop and run_until");
    assert_eq!(bare.dissipated, run.dissipated);
    assert_eq!(bare.last, run.last);
    assert_eq!(log.steps, (1..=steps).collect::<Vec<_>>());
    assert!(run.contacts_made > 0 && run.contacts_broken > 0);
    assert_eq!(
        (log.made, log.broken),
        (run.contacts_made, run.contacts_broken)
    );
    assert_eq!(log.finished, vec![(steps, "steps")]);
    // a run already at its limit takes no step, and still finishes
    let mut again = Log::default();
    assert_eq!(
        run.run_until(Stop::Steps(steps), &mut [&mut again])
            .unwrap(),
        "steps"
    );
    assert!(again.steps.is_empty());
    assert_eq!(again.finished, vec![(steps, "steps")]);
}

#[test]
fn observers_and_predicates_stop_the_run_after_the_step_they_saw() {
    // an observer stops at step 7: the observers after it do not see step 7
    let mut sim = setup();
    let (mut first, mut second) = (
        Log {
            stop_at: Some(7),
            ..Default::default()
        },
        Log::default(),
    );
    let reason = sim
        .run_until(
            Stop::Observers {
                max_steps: 100,
                at_limit: "max_steps",
            },
            &mut [&mut first, &mut second],
        )
        .unwrap();
    assert_eq!((reason, sim.step), ("log", 7));
    assert_eq!(first.steps.len(), 7);
    assert_eq!(second.steps, (1..=6).collect::<Vec<_>>());
    assert_eq!(second.finished, vec![(7, "log")]);
    // the limit of an observed run, with its own reason
    let mut sim = setup();
    let reason = sim
        .run_until(
            Stop::Observers {
                max_steps: 12,
                at_limit: "time_cap",
            },
            &mut [],
        )
        .unwrap();
    assert_eq!((reason, sim.step), ("time_cap", 12));
    // a predicate
    let mut sim = setup();
    let reason = sim
        .run_until(
            Stop::When {
                max_steps: 100,
                at_limit: "max_steps",
                predicate: Box::new(|s: &Simulation| (s.step == 5).then_some("five")),
            },
            &mut [],
        )
        .unwrap();
    assert_eq!((reason, sim.step), ("five", 5));
    // a duration: round(d / dt) steps (at least one)
    let mut sim = setup();
    assert_eq!(
        sim.run_until(Stop::Duration(9.6 * 5e-11), &mut []).unwrap(),
        "duration"
    );
    assert_eq!(sim.step, 10);
    assert_eq!(Stop::Duration(1e-30).step_limit(5e-11), 1);
}
