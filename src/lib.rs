//! # dustmd
//!
//! Molecular dynamics of dust aggregates: micrometre spheres bonded by JKR adhesion, with
//! viscoelastic damping and the Wada/Seizinger (and LAMMPS-compatible) sliding, rolling and
//! twisting models, plus a harness that checks it against LAMMPS and LIGGGHTS.
//!
//! Data flow: [`scene`] → [`system`] → [`contact`] effects ← [`neighbor`] →
//! [`integrate`]/[`simulation`] → [`observe`] → [`output`]. [`experiment`] drives many runs.
//! SI units throughout.

pub mod aggregate;
pub mod contact;
pub mod engine;
pub mod error;
pub mod experiment;
pub mod fragments;
pub mod harness;
pub mod material;
pub mod mem;
pub mod output;
pub mod preset;
pub mod scene;
pub mod theory;

pub use error::{Error, Result};
