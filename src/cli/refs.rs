//! `dustmd refs`.

use anyhow::bail;
use clap::Subcommand;
use dustmd::harness;
use dustmd::output;
use std::path::PathBuf;
use std::process::ExitCode;

/// Reference outputs of the validation cases.
#[derive(Debug, clap::Args)]
pub struct RefsArgs {
    #[command(subcommand)]
    command: RefsCommand,
}

pub fn execute(args: RefsArgs) -> anyhow::Result<ExitCode> {
    let RefsArgs {
        command:
            RefsCommand::Update {
                case,
                cases_dir,
                regression,
                copies,
            },
    } = args;
    if regression {
        use dustmd::experiment::regression;
        if copies == 0 {
            bail!("--copies 0: the spread needs at least 1 perturbed copy");
        }
        let dir = std::path::Path::new(regression::DIR);
        let old = regression::read(dir).ok();
        let new = regression::record(dir, copies, &mut |l| eprintln!("{l}"))?;
        print!("{}", regression::diff(old.as_ref(), &new));
        output::write_json(&dir.join("recorded.json"), &new)?;
        println!("wrote {}/recorded.json", dir.display());
        return Ok(ExitCode::SUCCESS);
    }
    harness::cases::command::refs_update(
        &cases_dir,
        case.as_deref(),
        Some(std::path::Path::new("tests/fixtures/harness")),
        Some(|line| eprintln!("{line}")),
        &mut |r| print!("{}", r.text()),
    )?;
    Ok(ExitCode::SUCCESS)
}

/// `dustmd refs`.
#[derive(Debug, Subcommand)]
pub enum RefsCommand {
    /// Regenerate the decks and the recorded outputs of the cases with the live codes (lmp,
    /// liggghts) and report per file: unchanged, or changed with the largest relative change of
    /// any number. Updating every case also re-records the parser fixtures in
    /// tests/fixtures/harness/ when that directory exists.
    Update {
        /// Only this case.
        #[arg(long)]
        case: Option<String>,
        /// Directory of the cases.
        #[arg(long, default_value = harness::cases::CASES_DIR)]
        cases_dir: PathBuf,
        /// Re-record instead the self-regression gate of the Wada model
        /// (reference_inputs/regression/wada2000: dustmd's own aggregate collisions and their
        /// one-ulp spread) and print what changed.
        #[arg(long, conflicts_with = "case")]
        regression: bool,
        /// Perturbed copies per speed that measure the spread (with --regression).
        #[arg(long, default_value_t = 2, requires = "regression")]
        copies: usize,
    },
}
