//! Library error type. Every variant names what went wrong, where, and what is valid.

use std::path::PathBuf;
use thiserror::Error;

/// Errors raised by the dustmd library.
#[derive(Debug, Error)]
pub enum Error {
    /// A scene file could not be read or parsed.
    #[error("{file}: {message}")]
    SceneParse { file: PathBuf, message: String },

    /// A scene value is outside its valid range. `at` is the line and column (1-based) of the
    /// key in the file, when known.
    #[error("{file}{}: key `{key}`: {message} (valid: {valid})", line_col(at))]
    SceneValue {
        file: PathBuf,
        key: String,
        message: String,
        valid: String,
        at: Option<(usize, usize)>,
    },

    /// A parameter passed programmatically (CLI flag, experiment spec) is invalid.
    #[error("`{name}`: {message} (valid: {valid})")]
    Parameter {
        name: String,
        message: String,
        valid: String,
    },

    /// The initial state cannot be simulated.
    #[error("initial state: {0}")]
    InitialState(String),

    /// The time step exceeds the stable limit of the model.
    #[error(
        "time step dt = {dt:.4e} s exceeds the stable limit {limit:.4e} s ({reason}); choose dt <= {limit:.4e} s"
    )]
    TimeStepTooLarge { dt: f64, limit: f64, reason: String },

    /// A non-finite number appeared during the run.
    #[error("non-finite {quantity} at step {step} on particle {particle} (run stopped)")]
    NonFinite {
        step: u64,
        particle: usize,
        quantity: &'static str,
    },

    /// The energy budget drifted beyond its threshold and the caller asked to refuse that
    /// (`--strict`).
    #[error(
        "energy budget of {what}: max |E(t) - E(0)| = {max_abs:.4e} {unit} exceeds the threshold {threshold:e} {unit} (refused by --strict; nothing written); reduce dt"
    )]
    EnergyDrift {
        what: String,
        max_abs: f64,
        unit: String,
        threshold: f64,
    },

    /// Input/output error with the path involved.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    /// A checkpoint of `dustmd run` cannot be read, written or continued from.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),

    /// Any other failure of an output writer.
    #[error("{path}: {message}")]
    Output { path: PathBuf, message: String },
}

/// Convenience alias.
pub type Result<T> = std::result::Result<T, Error>;

fn line_col(at: &Option<(usize, usize)>) -> String {
    match at {
        Some((line, col)) => format!(":{line}:{col}"),
        None => String::new(),
    }
}

impl Error {
    /// A [`Error::SceneValue`] of `text_file` without a position gets the line and column of
    /// its key path in `text` (that file's TOML), the deepest part of the path that exists
    /// there; other errors pass through.
    pub fn located(self, text: &str, text_file: &std::path::Path) -> Self {
        match self {
            Error::SceneValue {
                file,
                key,
                message,
                valid,
                at: None,
            } if file == text_file => {
                let at = locate(text, &key);
                Error::SceneValue {
                    file,
                    key,
                    message,
                    valid,
                    at,
                }
            }
            other => other,
        }
    }

    /// Build an `Io` error for a path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// Build a `Parameter` error.
    pub fn param(name: &str, message: impl Into<String>, valid: impl Into<String>) -> Self {
        Error::Parameter {
            name: name.to_string(),
            message: message.into(),
            valid: valid.into(),
        }
    }
}

/// Errors of reading, checking and writing checkpoints of `dustmd run`
/// ([`crate::experiment::run::checkpoint`]); each names the file.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error("checkpoint {path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The file is not a readable checkpoint of this format version (truncated, corrupt,
    /// another version, another dustmd version, inconsistent content).
    #[error("checkpoint {path}: {message}")]
    Invalid { path: PathBuf, message: String },
    /// The checkpoint was written for another scene.
    #[error(
        "checkpoint {path} was written for the scene {}, not for {}: they differ in {} \
         (checkpoint: {}; {}: {}); restart with the scene the checkpoint was written for",
        .detail.written_for, .detail.scene, .detail.what, .detail.checkpoint, .detail.scene, .detail.current
    )]
    SceneMismatch {
        path: PathBuf,
        detail: Box<Mismatch>,
    },
}

/// What differs between a checkpoint and the scene of a restart.
#[derive(Debug)]
pub struct Mismatch {
    /// Scene the checkpoint was written for (as named then).
    pub written_for: String,
    /// Scene of the restart.
    pub scene: String,
    /// The differing part of the scene.
    pub what: &'static str,
    /// Its value (or hash) in the checkpoint and in the scene.
    pub checkpoint: String,
    pub current: String,
}

/// Line and column (1-based, column in characters) of a key path such as `run.dt` or
/// `bodies[1].velocity[2]` in TOML text: of the key of a table entry, of the element for an
/// index; the deepest part of the path that exists (an unknown or missing key points at its
/// table). `None` when the text does not parse or the path's first key is absent.
pub fn locate(text: &str, key_path: &str) -> Option<(usize, usize)> {
    use toml::de::{DeTable, DeValue};
    let doc = DeTable::parse(text).ok()?;
    let mut table: &DeTable = doc.get_ref();
    let mut found: Option<usize> = None;
    'path: for segment in key_path.split('.') {
        let (name, indices) = match segment.find('[') {
            Some(k) => (&segment[..k], &segment[k..]),
            None => (segment, ""),
        };
        let Some((key, value)) = table.iter().find(|(k, _)| k.get_ref() == name) else {
            break;
        };
        found = Some(key.span().start);
        let mut value = value;
        for index in indices
            .split(['[', ']'])
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<usize>())
        {
            let (Ok(index), DeValue::Array(items)) = (index, value.get_ref()) else {
                break 'path;
            };
            let Some(item) = items.get(index) else {
                break 'path;
            };
            found = Some(item.span().start);
            value = item;
        }
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            _ => break,
        }
    }
    let offset = found?;
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before[before.rfind('\n').map_or(0, |k| k + 1)..]
        .chars()
        .count()
        + 1;
    Some((line, col))
}
