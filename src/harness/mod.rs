//! Validation harness (issue 4): the same scene as a LAMMPS or LIGGGHTS deck, run by the
//! reference binaries, parsed back into the observables the engine reports.
//!
//! - [`units`]: the one table of unit/parameter conversions (scene ↔ decks);
//! - `atom_style sphere` data files (read into scenes, written for decks) are in
//!   [`crate::output::data_file`];
//! - [`deck`]: what the deck writers share (run length, skin, output contract);
//! - [`lammps`], [`liggghts`]: deck writers (refuse what the code cannot express, naming the slot);
//! - [`run`]: run `lmp`/`liggghts` in a temporary directory with a timeout, check the version;
//! - [`parse`]: read the decks' output back into v_out, maximum tension, COM velocities;
//! - [`bench`]: `dustmd bench --vs-lammps` (dustmd and serial `lmp` on one scene);
//! - [`cases`], [`compare`]: the reference cases of `reference_inputs/cases/` and their checks
//!   (`dustmd crosscheck`, `dustmd refs update`).

pub mod bench;
pub mod cases;
pub mod compare;
pub mod deck;
pub mod error;
pub mod lammps;
pub mod liggghts;
pub mod parse;
pub mod run;
pub mod units;

pub use error::{HarnessError, Result};
