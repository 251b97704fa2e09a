//! The `preset`, `material` and `[model]` sections: material constants and the contact model
//! slots (normal, damping, sliding, rolling, twisting), validated against the material.

use super::input::{join, Ctx};
use crate::contact::spec::SpecReader;
use crate::contact::{ContactModel, Damping, Detach, Normal, Rolling, Sliding, Twisting};
use crate::error::{Error, Result};
use crate::material::Material;
use std::path::Path;
use toml::{Table, Value};

/// The `preset`, `material` and `[model]` keys of a document (scene or sweep spec): the
/// preset's material and model, with the document's fields overriding them.
pub fn material_and_model_of(doc: &Table, file: &Path) -> Result<(Material, ContactModel)> {
    material_and_model(&Ctx { file }, doc)
}

pub(super) fn material_and_model(c: &Ctx, doc: &Table) -> Result<(Material, ContactModel)> {
    let preset = match c.str_opt("", doc, "preset")? {
        None => None,
        Some(name) => Some(crate::preset::by_name(name).ok_or_else(|| {
            c.value_err(
                "preset",
                format!("unknown model preset `{name}`"),
                format!("one of: {}", crate::preset::NAMES.join(", ")),
            )
        })?),
    };
    let base_material = preset.map(|p| p.material).unwrap_or(Material::SILICA);
    let material = parse_material(c, doc, base_material)?;
    let base_model = preset
        .map(|p| p.model_for(&material))
        .unwrap_or_else(|| ContactModel::jkr(Detach::Displacement));
    let model = match c.table("", doc, "model")? {
        Some(m) => parse_model(c, m, &material, base_model)?,
        None => base_model,
    };
    if let Err((slot, msg)) = model.validate() {
        return Err(c.value_err(
            &format!("model.{slot}"),
            msg,
            "see the README, scene format",
        ));
    }
    if let Err((field, msg, valid)) = model.check_material(&material) {
        return Err(c.value_err(&join("material", field), msg, valid));
    }
    Ok((material, model))
}

fn parse_material(c: &Ctx, doc: &Table, base: Material) -> Result<Material> {
    let names = Material::PRESETS.join(", ");
    match doc.get("material") {
        None => Ok(base),
        Some(Value::String(name)) => Material::preset(name).ok_or_else(|| {
            c.value_err(
                "material",
                format!("unknown preset `{name}`"),
                format!("one of: {names}, or a [material] table"),
            )
        }),
        Some(Value::Table(t)) => {
            c.known(
                "material",
                t,
                &[
                    "preset",
                    "radius",
                    "density",
                    "surface_energy",
                    "youngs_modulus",
                    "poisson_ratio",
                    "critical_rolling",
                ],
            )?;
            let mut m = match c.str_opt("material", t, "preset")? {
                None => base,
                Some(name) => Material::preset(name).ok_or_else(|| {
                    c.value_err(
                        "material.preset",
                        format!("unknown preset `{name}`"),
                        format!("one of: {names}"),
                    )
                })?,
            };
            let p = "material";
            // one physical range per field, shared with `Material::validate` (CLI flags)
            let field = |key: &'static str| -> Result<Option<f64>> {
                let x = c.f64_opt(p, t, key)?;
                match x.map(|x| (x, Material::check_field(key, x))) {
                    Some((x, Err(valid))) => {
                        Err(c.value_err(&join(p, key), format!("{x:e} is out of range"), valid))
                    }
                    _ => Ok(x),
                }
            };
            if let Some(x) = field("radius")? {
                m.radius = x;
            }
            if let Some(x) = field("density")? {
                m.density = x;
            }
            if let Some(x) = field("surface_energy")? {
                m.surface_energy = x;
            }
            if let Some(x) = field("youngs_modulus")? {
                m.youngs_modulus = x;
            }
            if let Some(x) = field("poisson_ratio")? {
                m.poisson_ratio = x;
            }
            if let Some(x) = field("critical_rolling")? {
                m.critical_rolling = x;
            }
            Ok(m)
        }
        Some(other) => Err(c.value_err(
            "material",
            format!(
                "expected a preset name or a table, found {}",
                other.type_str()
            ),
            format!("one of: {names}, or a [material] table"),
        )),
    }
}

/// Slots given in `[model]` replace the corresponding slots of `base` (the preset, or JKR only).
fn parse_model(
    c: &Ctx,
    m: &Table,
    material: &Material,
    base: ContactModel,
) -> Result<ContactModel> {
    c.known(
        "model",
        m,
        &["normal", "damping", "sliding", "rolling", "twisting"],
    )?;
    let mut model = base;
    if let Some(t) = c.table("model", m, "normal")? {
        let p = "model.normal";
        let kind = c.kind(p, t, Normal::KINDS)?;
        let reader = TableReader { c, prefix: p, t };
        model.normal = Normal::parse(kind, &reader, material)
            .expect("`kind` was checked against Normal::KINDS")?;
    }
    if let Some(t) = c.table("model", m, "damping")? {
        let p = "model.damping";
        let kind = c.kind(p, t, Damping::KINDS)?;
        let reader = TableReader { c, prefix: p, t };
        model.damping = Damping::parse(kind, &reader, material)
            .expect("`kind` was checked against Damping::KINDS")?;
    }
    if let Some(t) = c.table("model", m, "sliding")? {
        let p = "model.sliding";
        let kind = c.kind(p, t, Sliding::KINDS)?;
        let reader = TableReader { c, prefix: p, t };
        model.sliding = Sliding::parse(kind, &reader, material)
            .expect("`kind` was checked against Sliding::KINDS")?;
    }
    if let Some(t) = c.table("model", m, "rolling")? {
        let p = "model.rolling";
        let kind = c.kind(p, t, Rolling::KINDS)?;
        let reader = TableReader { c, prefix: p, t };
        model.rolling = Rolling::parse(kind, &reader, material)
            .expect("`kind` was checked against Rolling::KINDS")?;
    }
    if let Some(t) = c.table("model", m, "twisting")? {
        let p = "model.twisting";
        let kind = c.kind(p, t, Twisting::KINDS)?;
        let reader = TableReader { c, prefix: p, t };
        model.twisting = Twisting::parse(kind, &reader, material)
            .expect("`kind` was checked against Twisting::KINDS")?;
    }
    Ok(model)
}

/// A `[model.<slot>]` table seen by a slot's own parser ([`SpecReader`]): errors name the
/// file and the key path.
struct TableReader<'a> {
    c: &'a Ctx<'a>,
    prefix: &'a str,
    t: &'a Table,
}

impl SpecReader for TableReader<'_> {
    type Error = Error;

    fn known(&self, allowed: &[&str]) -> Result<()> {
        self.c.known(self.prefix, self.t, allowed)
    }

    fn str_opt(&self, key: &str) -> Result<Option<&str>> {
        self.c.str_opt(self.prefix, self.t, key)
    }

    fn f64_in(&self, key: &str, ok: fn(f64) -> bool, valid: &str) -> Result<Option<f64>> {
        self.c.f64_in(self.prefix, self.t, key, ok, valid)
    }

    fn error(&self, key: &str, message: String, valid: &str) -> Error {
        let path = if key.is_empty() {
            self.prefix.to_string()
        } else {
            join(self.prefix, key)
        };
        self.c.value_err(&path, message, valid)
    }
}
