//! Errors of the validation harness (deck writers, data files, running and parsing the
//! reference codes). Every variant names the file, slot or code involved and what is valid.

use std::path::PathBuf;
use thiserror::Error;

/// Errors raised by [`crate::harness`].
#[derive(Debug, Error)]
pub enum HarnessError {
    /// The scene uses something the target code cannot express; names the slot.
    #[error("{code} deck for {scene}: `{slot}`: {message} (valid: {valid})")]
    Unsupported {
        code: &'static str,
        scene: PathBuf,
        slot: String,
        message: String,
        valid: String,
    },

    /// A LAMMPS data file is malformed or outside what the engine can represent.
    #[error(transparent)]
    DataFile(#[from] crate::output::data_file::DataFileError),

    /// The reference code is not installed (not on PATH).
    #[error("{code}: `{program}` not found on PATH; install it with `apt-get install {package}` (Debian 12: {package} {pinned})")]
    CodeMissing {
        code: &'static str,
        program: &'static str,
        package: &'static str,
        pinned: &'static str,
    },

    /// The reference code ran but failed (non-zero exit, ERROR line, or a missing output file).
    #[error("{code} failed in {dir}: {reason}; check the deck and the install (`apt-get install {package}`). Last lines of its log:\n{tail}")]
    CodeFailed {
        code: &'static str,
        package: &'static str,
        dir: PathBuf,
        reason: String,
        tail: String,
    },

    /// The reference code did not finish in time and was killed.
    #[error("{code} timed out after {seconds} s in {dir} and was killed (raise the timeout, or shorten the run). Last lines of its log:\n{tail}")]
    Timeout {
        code: &'static str,
        seconds: f64,
        dir: PathBuf,
        tail: String,
    },

    /// An output or log file of a reference code could not be parsed.
    #[error("{path}: line {line}: {message}")]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
    },

    /// A reference case (`reference_inputs/cases/<name>/case.toml` or its recorded files) is
    /// malformed or incomplete; names the file, the field and what is valid.
    #[error("{path}: `{field}`: {message} (valid: {valid})")]
    Case {
        path: PathBuf,
        field: String,
        message: String,
        valid: String,
    },

    /// A harness option is out of range.
    #[error("`{name}`: {message} (valid: {valid})")]
    Option {
        name: String,
        message: String,
        valid: String,
    },

    /// Input/output error with the path involved.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// An engine error (scene parsing, simulation).
    #[error(transparent)]
    Engine(#[from] crate::Error),
}

/// Convenience alias.
pub type Result<T> = std::result::Result<T, HarnessError>;

impl HarnessError {
    /// Build an `Io` error for a path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        HarnessError::Io {
            path: path.into(),
            source,
        }
    }

    /// Build a `Case` error.
    pub fn case(
        path: impl Into<PathBuf>,
        field: &str,
        message: impl Into<String>,
        valid: impl Into<String>,
    ) -> Self {
        HarnessError::Case {
            path: path.into(),
            field: field.to_string(),
            message: message.into(),
            valid: valid.into(),
        }
    }

    /// Build an `Option` error.
    pub fn option(name: &str, message: impl Into<String>, valid: impl Into<String>) -> Self {
        HarnessError::Option {
            name: name.to_string(),
            message: message.into(),
            valid: valid.into(),
        }
    }
}
