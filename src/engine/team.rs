//! A persistent team of worker threads that spin between jobs, for the once-per-step parallel
//! force pass.
//!
//! rayon's workers go to sleep during the serial part of a time step (integration, neighbour
//! check) and take 90–200 µs to wake for the next force pass (docs/performance/NOTES.md, change 13): a
//! third of a step at N ≈ 2000. The team's workers instead spin (yielding the core to any other
//! runnable thread) for up to [`SPIN_FOR`] after a job, so the job of the next step starts within
//! microseconds; after that they park, so an idle team costs nothing. Results do not depend on
//! the team: job `r` does the same work whichever thread runs it.

use std::cell::UnsafeCell;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long a worker spins for the next job before it parks.
pub const SPIN_FOR: Duration = Duration::from_millis(2);

/// A job: called once with each index 0..size.
type Job = *const (dyn Fn(usize) + Sync + 'static);

struct Shared {
    /// Incremented by the leader to post a job (or the shutdown).
    epoch: AtomicU64,
    /// Workers that finished the current job.
    done: AtomicUsize,
    /// Some worker's job panicked.
    panicked: AtomicBool,
    shutdown: AtomicBool,
    /// The current job; written by the leader before the epoch is published, read by the
    /// workers after they saw it, cleared after every worker reported done.
    job: UnsafeCell<Option<Job>>,
}

// SAFETY: `job` is only written by the leader while no worker reads it (before publishing the
// epoch with Release, after all workers reported done with Release/Acquire), and the closure it
// points to is `Sync`.
unsafe impl Sync for Shared {}
unsafe impl Send for Shared {}

/// A leader (the calling thread) and `size − 1` spinning workers.
pub struct Team {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
}

impl std::fmt::Debug for Team {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Team({} threads)", self.size())
    }
}

impl Team {
    /// A team of `size` threads (the caller and `size − 1` workers; at least 1).
    pub fn new(size: usize) -> std::io::Result<Team> {
        let shared = Arc::new(Shared {
            epoch: AtomicU64::new(0),
            done: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            shutdown: AtomicBool::new(false),
            job: UnsafeCell::new(None),
        });
        let mut workers = vec![];
        for index in 1..size.max(1) {
            let s = Arc::clone(&shared);
            workers.push(
                std::thread::Builder::new()
                    .name(format!("dustmd-team-{index}"))
                    .spawn(move || worker(&s, index))?,
            );
        }
        Ok(Team { shared, workers })
    }

    /// Threads of the team, the caller included.
    pub fn size(&self) -> usize {
        self.workers.len() + 1
    }

    /// Run `f(r)` for every r in 0..size, r = 0 on the calling thread, and return when all
    /// are done. A panic in any of them is re-raised here (after all have finished).
    pub fn run(&mut self, f: &(dyn Fn(usize) + Sync)) {
        let s = &*self.shared;
        // SAFETY: the lifetime is erased only for the duration of this call: the pointer is
        // cleared below after every worker reported done, before `f` can go out of scope.
        let job: Job = unsafe { std::mem::transmute::<*const (dyn Fn(usize) + Sync + '_), Job>(f) };
        // SAFETY: no worker reads `job` until the epoch below is published (`&mut self`: no
        // other run is in flight)
        unsafe { *s.job.get() = Some(job) };
        s.done.store(0, Ordering::Relaxed);
        s.epoch.fetch_add(1, Ordering::Release);
        for w in &self.workers {
            // sets the park token of a spinning worker, wakes a parked one
            w.thread().unpark();
        }
        let mine = catch_unwind(AssertUnwindSafe(|| f(0)));
        let mut spins = 0u32;
        while s.done.load(Ordering::Acquire) < self.workers.len() {
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(64) {
                std::thread::yield_now();
            } else {
                std::hint::spin_loop();
            }
        }
        // SAFETY: every worker is done with the job
        unsafe { *s.job.get() = None };
        if let Err(p) = mine {
            resume_unwind(p);
        }
        if s.panicked.swap(false, Ordering::AcqRel) {
            panic!("a dustmd team worker panicked");
        }
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.shutdown.store(true, Ordering::Release);
        self.shared.epoch.fetch_add(1, Ordering::Release);
        for w in self.workers.drain(..) {
            w.thread().unpark();
            let _ = w.join();
        }
    }
}

fn worker(s: &Shared, index: usize) {
    let mut seen = 0u64;
    loop {
        // wait for the next epoch: spin (yielding now and then), then park
        let start = Instant::now();
        let mut spins = 0u32;
        loop {
            let e = s.epoch.load(Ordering::Acquire);
            if e != seen {
                seen = e;
                break;
            }
            spins = spins.wrapping_add(1);
            if spins.is_multiple_of(64) {
                if start.elapsed() > SPIN_FOR {
                    // a token set by `run` after the load above makes this return at once
                    std::thread::park();
                } else {
                    std::thread::yield_now();
                }
            } else {
                std::hint::spin_loop();
            }
        }
        if s.shutdown.load(Ordering::Acquire) {
            return;
        }
        // SAFETY: published before the epoch (Release/Acquire); valid until we report done
        let job = unsafe { *s.job.get() };
        if let Some(job) = job {
            // SAFETY: the leader keeps the closure alive until every worker reported done
            let f = unsafe { &*job };
            if catch_unwind(AssertUnwindSafe(|| f(index))).is_err() {
                s.panicked.store(true, Ordering::Release);
            }
        }
        s.done.fetch_add(1, Ordering::AcqRel);
    }
}

/// A team slot of reusable buffers: cloning gives an empty slot (a team is not shared).
#[derive(Debug, Default)]
pub struct TeamSlot(pub Option<Team>);

impl Clone for TeamSlot {
    fn clone(&self) -> Self {
        TeamSlot(None)
    }
}

impl TeamSlot {
    /// The team of `size` threads (made, or remade when the size changed); None when the
    /// threads cannot be spawned.
    pub fn get(&mut self, size: usize) -> Option<&mut Team> {
        if self.0.as_ref().map(Team::size) != Some(size) {
            self.0 = None;
            self.0 = Team::new(size).ok();
        }
        self.0.as_mut()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU32;

    #[test]
    fn every_index_runs_once_per_job_many_times() {
        let mut team = Team::new(3).unwrap();
        let counts: Vec<AtomicU32> = (0..3).map(|_| AtomicU32::new(0)).collect();
        for _ in 0..2000 {
            team.run(&|r| {
                counts[r].fetch_add(1, Ordering::Relaxed);
            });
        }
        for c in &counts {
            assert_eq!(c.load(Ordering::Relaxed), 2000);
        }
        // after a pause longer than the spin the parked workers still wake
        std::thread::sleep(SPIN_FOR * 3);
        team.run(&|r| {
            counts[r].fetch_add(1, Ordering::Relaxed);
        });
        assert!(counts.iter().all(|c| c.load(Ordering::Relaxed) == 2001));
    }

    #[test]
    fn a_worker_panic_reaches_the_leader_and_the_team_survives() {
        let mut team = Team::new(2).unwrap();
        let r = catch_unwind(AssertUnwindSafe(|| {
            team.run(&|r| {
                if r == 1 {
                    panic!("job 1 fails");
                }
            })
        }));
        assert!(r.is_err());
        let n = AtomicU32::new(0);
        team.run(&|_| {
            n.fetch_add(1, Ordering::Relaxed);
        });
        assert_eq!(n.load(Ordering::Relaxed), 2);
    }
}
