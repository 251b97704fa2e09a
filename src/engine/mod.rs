//! The MD engine: particle state ([`system`]), neighbour search ([`neighbor`]), the persistent
//! contact list ([`contact_list`]), force evaluation over the resolved contact model
//! ([`forces`]), velocity-Verlet integration ([`integrate`]), the run loop ([`simulation`]),
//! observables ([`observe`]), the worker team ([`team`]) and restart files ([`checkpoint`]).
//! The physics of a contact lives in [`crate::contact`], which imports nothing from here.

pub mod checkpoint;
pub mod contact_list;
pub mod forces;
pub mod integrate;
pub mod neighbor;
pub mod observe;
pub mod simulation;
pub mod system;
pub mod team;
