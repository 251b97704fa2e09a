//! Experiments: drivers that run one or many simulations and reduce them to results.

pub mod accuracy;
pub mod aggregate_collision;
pub mod analyse;
pub mod bench;
pub mod collide;
pub mod compare;
pub mod dustsimulation;
pub mod fit;
pub mod generate;
pub mod regression;
pub mod run;
pub mod sweep;
pub mod sweep_status;
