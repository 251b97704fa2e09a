//! The command-line interface (clap): argument definitions and dispatch to the library.
//! Errors reach the user through `anyhow` with their full context.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod accuracy;
mod analyse;
mod args;
mod bench;
mod collide;
mod crosscheck;
mod decks;
mod fit;
mod generate;
mod refs;
mod run;
mod sweep;
mod theory;

/// dustmd: molecular dynamics of dust aggregates (JKR-bonded micrometre spheres), checked
/// against LAMMPS and LIGGGHTS. SI units everywhere.
#[derive(Debug, Parser)]
#[command(name = "dustmd", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    Run(run::RunArgs),
    Collide(collide::CollideArgs),
    Accuracy(accuracy::AccuracyArgs),
    Bench(bench::BenchArgs),
    Generate(generate::GenerateArgs),
    Sweep(sweep::SweepArgs),
    Decks(decks::DecksArgs),
    Fit(fit::FitArgs),
    Crosscheck(crosscheck::CrosscheckArgs),
    Refs(refs::RefsArgs),
    Analyse(analyse::AnalyseArgs),
    Theory(theory::TheoryArgs),
}

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn dispatch(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Run(a) => run::execute(a),
        Command::Collide(a) => collide::execute(a),
        Command::Accuracy(a) => accuracy::execute(a),
        Command::Bench(a) => bench::execute(a),
        Command::Generate(a) => generate::execute(a),
        Command::Sweep(a) => sweep::execute(a),
        Command::Decks(a) => decks::execute(a),
        Command::Fit(a) => fit::execute(a),
        Command::Crosscheck(a) => crosscheck::execute(a),
        Command::Refs(a) => refs::execute(a),
        Command::Analyse(a) => analyse::execute(a),
        Command::Theory(a) => theory::execute(a),
    }
}
