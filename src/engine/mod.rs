//! The MD engine: particle state ([`system`]), neighbour search ([`neighbor`]), the persistent
//! contact list ([`contact_list`]), force evaluation over the resolved contact model
//! ([`forces`]), velocity-Verlet integration ([`integrate`]), the simulation ([`simulation`]) and its one run loop with observers ([`pipeline`]),
//! observables ([`observe`]), the execution backend ([`backend`]), the worker team ([`team`]) and
//! the AVX2 lane type of the lane kernels (`f64x4`). Restart files of `dustmd run` are
//! [`crate::experiment::run::checkpoint`].
//! The physics of a contact lives in [`crate::contact`], which imports nothing from here.

pub mod backend;
pub mod contact_list;
#[cfg(target_arch = "x86_64")]
pub(crate) mod f64x4;
pub mod forces;
pub mod integrate;
pub mod neighbor;
pub mod observe;
pub mod pipeline;
pub mod simulation;
pub mod system;
pub mod team;
