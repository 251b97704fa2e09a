//! What every slot's spec parser reads from: [`SpecReader`], one `[model.<slot>]` table of a
//! scene, implemented by the scene parser with the file, the key path and the line in its
//! errors. Shared by the slot traits ([`super::NormalModel`], [`super::DampingModel`], ...).

/// Where a slot's spec is read from: one `[model.<slot>]` table of a scene (the scene parser
/// implements it with file, key path and line in its errors). Keys are relative to the table.
pub trait SpecReader {
    /// The reader's error (names the file and the key).
    type Error;
    /// Refuse keys other than `allowed` (which must list `kind`).
    fn known(&self, allowed: &[&str]) -> Result<(), Self::Error>;
    /// An optional string value.
    fn str_opt(&self, key: &str) -> Result<Option<&str>, Self::Error>;
    /// An optional number accepted by `ok`; `valid` describes the range for the error.
    fn f64_in(
        &self,
        key: &str,
        ok: fn(f64) -> bool,
        valid: &str,
    ) -> Result<Option<f64>, Self::Error>;
    /// An error about `key` (`""`: the table itself) with the valid range.
    fn error(&self, key: &str, message: String, valid: &str) -> Self::Error;
    /// A required number accepted by `ok` (error `missing` naming `key` when absent).
    fn f64_req(&self, key: &str, ok: fn(f64) -> bool, valid: &str) -> Result<f64, Self::Error> {
        self.f64_in(key, ok, valid)?
            .ok_or_else(|| self.error(key, "missing".into(), valid))
    }
}

/// Problem of a spec with a material: `(material field, message, valid range)`.
pub type MaterialProblem = (&'static str, String, &'static str);

/// `x > 0` (the range check of a positive parameter; NaN fails).
pub fn positive(x: f64) -> bool {
    x > 0.0
}

/// `x >= 0` (the range check of a non-negative parameter; NaN fails).
pub fn non_negative(x: f64) -> bool {
    x >= 0.0
}

/// Check a parameter of a spec built in code: `Ok` when `x` is finite and `ok(x)` holds, else the
/// message `{name} = {x} must be {valid}` (for the slot's `validate`).
pub fn check(name: &str, x: f64, ok: fn(f64) -> bool, valid: &str) -> Result<(), String> {
    if x.is_finite() && ok(x) {
        Ok(())
    } else {
        Err(format!("{name} = {x} must be {valid}"))
    }
}
