//! Output writers. Every file is written to a temporary file in the target directory and then
//! renamed, so a failed or interrupted run never leaves a half-written file.

pub mod aggregate_io;
pub mod data_file;
pub mod dump;
pub mod lammps_dump;
pub mod progress;
pub mod svg;

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// A temporary file in `dir` that will be renamed onto an output file. It is created with mode
/// 0666 filtered by the process umask (what `File::create` gives), not tempfile's private 0600,
/// so the renamed output gets the user's usual permissions.
pub(crate) fn temp_file_in(dir: &Path) -> Result<tempfile::NamedTempFile> {
    let mut b = tempfile::Builder::new();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // the kernel applies the umask to the mode given to open(2)
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir).map_err(|e| Error::io(dir, e))
}

/// Shortest round-trip form of an f64, as written in decks and data files: plain decimals for
/// 1e-4 <= |x| < 1e6 and zero (`0.17`, `2650`, `-0`), exponent form otherwise (`1.2e-6`).
/// Both are Rust's shortest representations that parse back to the same bits.
pub fn num(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Write `bytes` to `path` atomically (temp file in the same directory, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut tmp = temp_file_in(dir)?;
    tmp.write_all(bytes).map_err(|e| Error::io(path, e))?;
    tmp.as_file().sync_all().map_err(|e| Error::io(path, e))?;
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// Serialize rows to CSV (with header) and write atomically.
pub fn write_csv<T: serde::Serialize>(path: &Path, rows: &[T]) -> Result<()> {
    let mut w = csv::Writer::from_writer(vec![]);
    for r in rows {
        w.serialize(r).map_err(|e| Error::Output {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
    }
    let bytes = w.into_inner().map_err(|e| Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomic(path, &bytes)
}

/// Version of the JSON outputs' layout (names, units, nesting); raised when a key changes
/// meaning or goes away. Every JSON document dustmd writes starts with it and the
/// `dustmd_version` that wrote it.
pub const SCHEMA_VERSION: u32 = 1;

/// A JSON object with `schema_version` and `dustmd_version` in front of `body`'s own keys
/// (`body` must serialize as a map or struct).
#[derive(Debug, serde::Serialize)]
pub struct Versioned<'a, T: ?Sized> {
    pub schema_version: u32,
    pub dustmd_version: &'static str,
    #[serde(flatten)]
    pub body: &'a T,
}

/// Wrap `body` with the schema and program versions.
pub fn versioned<T: serde::Serialize + ?Sized>(body: &T) -> Versioned<'_, T> {
    Versioned {
        schema_version: SCHEMA_VERSION,
        dustmd_version: env!("CARGO_PKG_VERSION"),
        body,
    }
}

/// Pretty JSON text of `body` with the versions in front ([`versioned`]), newline-terminated.
pub fn json_text<T: serde::Serialize + ?Sized>(
    body: &T,
) -> std::result::Result<String, serde_json::Error> {
    let mut s = serde_json::to_string_pretty(&versioned(body))?;
    s.push('\n');
    Ok(s)
}

/// Serialize a value (a struct or map) to pretty JSON with the versions in front
/// ([`json_text`]) and write atomically.
pub fn write_json<T: serde::Serialize + ?Sized>(path: &Path, value: &T) -> Result<()> {
    let s = json_text(value).map_err(|e| Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    write_atomic(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("x.json");
        #[derive(serde::Serialize)]
        struct Row {
            x: u32,
        }
        write_json(&p, &Row { x: 1 }).unwrap();
        write_json(&p, &Row { x: 4 }).unwrap();
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        assert_eq!(v["x"], 4);
        assert_eq!(v["schema_version"], SCHEMA_VERSION);
        assert_eq!(v["dustmd_version"], env!("CARGO_PKG_VERSION"));
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }
}
