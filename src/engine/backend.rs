//! How a simulation executes its force pass and integrator: chosen once, when the simulation is
//! built ([`crate::engine::simulation::RunOptions::backend`]). Every backend gives the same bits
//! (fixed chunks summed in chunk order, elementwise integrator updates; see
//! [`crate::engine::forces`]); the serial one is the reference the tests compare against.

/// Execution backend of a [`crate::engine::simulation::Simulation`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    /// One thread: the reference scalar path.
    #[default]
    Serial,
    /// The parallel path on a persistent team of spinning worker threads
    /// ([`crate::engine::team`]) the size of the current rayon pool; the integrator halves
    /// run on the same team. Falls back to rayon when its threads cannot be spawned. The
    /// production parallel backend.
    Team,
    /// The parallel path on the rayon pool (fork-join per pass): for A/B timing against
    /// [`Backend::Team`].
    Rayon,
}

impl Backend {
    /// The production backend for a `parallel` flag: [`Backend::Team`] or [`Backend::Serial`].
    pub const fn from_parallel(parallel: bool) -> Self {
        if parallel {
            Backend::Team
        } else {
            Backend::Serial
        }
    }

    /// True for the multi-threaded backends.
    pub const fn is_parallel(self) -> bool {
        !matches!(self, Backend::Serial)
    }

    /// True when the parallel path may run on the spinning team.
    pub const fn uses_team(self) -> bool {
        matches!(self, Backend::Team)
    }
}
