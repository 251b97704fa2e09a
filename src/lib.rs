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
pub mod checkpoint;
pub mod cli;
pub mod contact;
pub mod contact_list;
pub mod error;
pub mod experiment;
pub mod forces;
pub mod fragments;
pub mod harness;
pub mod integrate;
pub mod material;
pub mod neighbor;
pub mod observe;
pub mod output;
pub mod preset;
pub mod scene;
pub mod simulation;
pub mod system;
pub mod team;
pub mod theory;

pub use error::{Error, Result};
