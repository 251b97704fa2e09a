//! The input layer shared by every TOML input (scenes, sweep and accuracy specs): the file named
//! in every message, typed getters that name the key path and the valid range.

use crate::error::{Error, Result};
use nalgebra::Vector3;
use std::path::Path;
use toml::{Table, Value};

/// Parsing context: the file named in every message.
pub(crate) struct Ctx<'a> {
    pub(crate) file: &'a Path,
}

impl Ctx<'_> {
    pub(crate) fn value_err(
        &self,
        key: &str,
        message: impl Into<String>,
        valid: impl Into<String>,
    ) -> Error {
        Error::SceneValue {
            file: self.file.to_path_buf(),
            key: key.to_string(),
            message: message.into(),
            valid: valid.into(),
            at: None,
        }
    }

    pub(crate) fn known(&self, prefix: &str, t: &Table, allowed: &[&str]) -> Result<()> {
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                return Err(self.value_err(
                    &join(prefix, k),
                    "unknown key",
                    format!("one of: {}", allowed.join(", ")),
                ));
            }
        }
        Ok(())
    }

    pub(crate) fn f64_opt(&self, prefix: &str, t: &Table, key: &str) -> Result<Option<f64>> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::Float(x)) => Ok(Some(*x)),
            Some(Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(other) => Err(self.value_err(
                &join(prefix, key),
                format!("expected a number, found {}", other.type_str()),
                "a number (SI units)",
            )),
        }
    }

    pub(crate) fn f64_in(
        &self,
        prefix: &str,
        t: &Table,
        key: &str,
        ok: impl Fn(f64) -> bool,
        valid: &str,
    ) -> Result<Option<f64>> {
        match self.f64_opt(prefix, t, key)? {
            Some(x) if !(x.is_finite() && ok(x)) => {
                Err(self.value_err(&join(prefix, key), format!("{x:e} is out of range"), valid))
            }
            v => Ok(v),
        }
    }

    pub(crate) fn str_opt<'t>(
        &self,
        prefix: &str,
        t: &'t Table,
        key: &str,
    ) -> Result<Option<&'t str>> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s.as_str())),
            Some(other) => Err(self.value_err(
                &join(prefix, key),
                format!("expected a string, found {}", other.type_str()),
                "a string",
            )),
        }
    }

    pub(crate) fn table<'t>(
        &self,
        prefix: &str,
        t: &'t Table,
        key: &str,
    ) -> Result<Option<&'t Table>> {
        match t.get(key) {
            None => Ok(None),
            Some(Value::Table(s)) => Ok(Some(s)),
            Some(other) => Err(self.value_err(
                &join(prefix, key),
                format!("expected a table, found {}", other.type_str()),
                "a table { ... }",
            )),
        }
    }

    pub(crate) fn vec3(&self, key: &str, v: &Value) -> Result<Vector3<f64>> {
        let bad = || {
            self.value_err(
                key,
                "expected [x, y, z]",
                "an array of 3 finite numbers (SI)",
            )
        };
        let a = v.as_array().ok_or_else(bad)?;
        if a.len() != 3 {
            return Err(bad());
        }
        let mut out = [0.0; 3];
        for (k, x) in a.iter().enumerate() {
            out[k] = match x {
                Value::Float(f) => *f,
                Value::Integer(i) => *i as f64,
                _ => return Err(bad()),
            };
            if !out[k].is_finite() {
                return Err(bad());
            }
        }
        Ok(Vector3::new(out[0], out[1], out[2]))
    }

    pub(crate) fn vec3_opt(
        &self,
        prefix: &str,
        t: &Table,
        key: &str,
    ) -> Result<Option<Vector3<f64>>> {
        t.get(key)
            .map(|v| self.vec3(&join(prefix, key), v))
            .transpose()
    }

    pub(crate) fn kind<'t>(&self, prefix: &str, t: &'t Table, kinds: &[&str]) -> Result<&'t str> {
        let k = self.str_opt(prefix, t, "kind")?.ok_or_else(|| {
            self.value_err(
                &join(prefix, "kind"),
                "missing",
                format!("one of: {}", kinds.join(", ")),
            )
        })?;
        if !kinds.contains(&k) {
            return Err(self.value_err(
                &join(prefix, "kind"),
                format!("unknown kind `{k}`"),
                format!("one of: {}", kinds.join(", ")),
            ));
        }
        Ok(k)
    }
}

pub(crate) fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

pub(crate) use crate::contact::spec::positive;

/// Parse TOML text of an input file (scene, sweep spec, accuracy spec); the error names the file.
pub(crate) fn parse_toml(text: &str, file: &Path) -> Result<Table> {
    text.parse()
        .map_err(|e: toml::de::Error| Error::SceneParse {
            file: file.to_path_buf(),
            message: format!("not valid TOML: {}", e.to_string().trim_end()),
        })
}
