//! `dustmd crosscheck`.

use dustmd::harness;
use std::path::PathBuf;
use std::process::ExitCode;

/// Cross-code validation: run the reference cases of reference_inputs/cases/ and compare
/// the engine with the outputs recorded from LAMMPS/LIGGGHTS and with the closed forms.
///
/// Prints a table (case, quantity, engine, reference, difference, tolerance, pass) and the
/// worst relative difference per case; exits 1 when any check fails. --recorded needs no
/// external code; --live (the default when lmp and liggghts exist) also re-runs the codes
/// and checks they still reproduce their recordings. Progress lines go to stderr.
#[derive(Debug, clap::Args)]
pub struct CrosscheckArgs {
    /// Also re-run the reference codes (fails when one is missing).
    #[arg(long, conflicts_with = "recorded")]
    live: bool,
    /// Compare with the recorded outputs only.
    #[arg(long)]
    recorded: bool,
    /// Only this case (a directory name under --cases-dir).
    #[arg(long)]
    case: Option<String>,
    /// Also write the checks as JSON (one object per check) to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Directory of the cases.
    #[arg(long, default_value = harness::cases::CASES_DIR)]
    cases_dir: PathBuf,
}

pub fn execute(args: CrosscheckArgs) -> anyhow::Result<ExitCode> {
    let CrosscheckArgs {
        live,
        recorded,
        case,
        json,
        cases_dir,
    } = args;
    use harness::cases::command::{crosscheck, Source};
    let source = match (live, recorded) {
        (true, _) => Some(Source::Live),
        (_, true) => Some(Source::Recorded),
        _ => None,
    };
    let r = crosscheck(
        &cases_dir,
        case.as_deref(),
        source,
        json.as_deref(),
        Some(|line| eprintln!("{line}")),
    )?;
    print!("{}", r.text());
    Ok(if r.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
