//! Experiments: drivers that run one or many simulations and reduce them to results.

pub mod accuracy;
pub mod aggregate_collision;
pub mod bench;
pub mod bench_lammps;
pub mod collide;
pub mod fit;
pub mod run;
pub mod sweep;

use crate::error::{Error, Result};

/// Most worker threads accepted: this many times the cores the machine reports. More only
/// oversubscribes the cores (results are the same for any thread count).
pub const MAX_THREADS_PER_CORE: usize = 4;

/// Check a thread count `n` given as `flag`: 1 ..= [`MAX_THREADS_PER_CORE`] × cores.
pub fn check_threads(n: usize, flag: &str) -> Result<usize> {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let max = MAX_THREADS_PER_CORE * cores;
    if n == 0 || n > max {
        return Err(Error::param(
            flag,
            format!("{n} threads"),
            format!("1 <= threads <= {max} ({MAX_THREADS_PER_CORE} x the {cores} cores of this machine)"),
        ));
    }
    Ok(n)
}
