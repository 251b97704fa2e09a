//! The `[[bodies]]` section: monomer lists, aggregate files, LAMMPS data files, placement and
//! velocities.

use super::input::{join, Ctx};
use super::{Body, MonomerVelocity};
use crate::error::Result;
use crate::material::Material;
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;
use toml::{Table, Value};

pub(super) fn parse_bodies(c: &Ctx, doc: &Table, material: &Material) -> Result<Vec<Body>> {
    let arr = match doc.get("bodies") {
        None => return Err(c.value_err("bodies", "missing", "one or more [[bodies]] tables")),
        Some(Value::Array(a)) => a,
        Some(other) => {
            return Err(c.value_err(
                "bodies",
                format!("expected an array of tables, found {}", other.type_str()),
                "one or more [[bodies]] tables",
            ))
        }
    };
    if arr.is_empty() {
        return Err(c.value_err("bodies", "empty", "one or more [[bodies]] tables"));
    }
    let mut out = vec![];
    for (b, v) in arr.iter().enumerate() {
        let p = format!("bodies[{b}]");
        let t = v
            .as_table()
            .ok_or_else(|| c.value_err(&p, "expected a table", "[[bodies]] tables"))?;
        if let Some(v) = t.get("lammps_data") {
            out.extend(lammps_data_bodies(c, &p, t, v, material)?);
            continue;
        }
        c.known(
            &p,
            t,
            &[
                "monomers",
                "radius",
                "velocity",
                "angular_velocity",
                "motion",
                "aggregate",
                "rotation",
                "seed",
                "offset",
                "lammps_data",
            ],
        )?;
        let key = join(&p, "monomers");
        let from_file = aggregate_body(c, &p, t)?;
        let monomers = match t.get("monomers") {
            _ if from_file.is_some() => vec![],
            Some(Value::Array(a)) if !a.is_empty() => a
                .iter()
                .enumerate()
                .map(|(k, x)| c.vec3(&format!("{key}[{k}]"), x))
                .collect::<Result<Vec<_>>>()?,
            Some(_) => {
                return Err(c.value_err(
                    &key,
                    "expected a non-empty array of [x, y, z]",
                    "[[x, y, z], ...] in m",
                ))
            }
            None => {
                return Err(c.value_err(
                    &key,
                    "missing",
                    "[[x, y, z], ...] monomer centres in m, or aggregate = \"file\"",
                ))
            }
        };
        let radius = match c.f64_opt(&p, t, "radius")? {
            Some(r) => {
                Material::check_field("radius", r).map_err(|valid| {
                    c.value_err(&join(&p, "radius"), format!("{r:e} is out of range"), valid)
                })?;
                r
            }
            None => material.radius,
        };
        let (monomers, radius) = match from_file {
            None => (place(c, &p, t, monomers)?, radius),
            Some(agg) => {
                if t.contains_key("radius") && (agg.radius - radius).abs() > 1e-12 * radius {
                    return Err(c.value_err(
                        &join(&p, "radius"),
                        format!(
                            "{radius:e} m differs from the radius {:e} m in the aggregate file",
                            agg.radius
                        ),
                        "omit it (the file's radius is used) or give the file's value",
                    ));
                }
                (place(c, &p, t, agg.positions)?, agg.radius)
            }
        };
        let mut velocity = c
            .vec3_opt(&p, t, "velocity")?
            .unwrap_or_else(Vector3::zeros);
        let mut angular_velocity = c
            .vec3_opt(&p, t, "angular_velocity")?
            .unwrap_or_else(Vector3::zeros);
        let mut prescribed = false;
        if let Some(m) = c.table(&p, t, "motion")? {
            let mp = join(&p, "motion");
            c.known(&mp, m, &["velocity", "angular_velocity"])?;
            if t.contains_key("velocity") || t.contains_key("angular_velocity") {
                return Err(c.value_err(
                    &mp,
                    "a body with prescribed motion cannot also have an initial velocity",
                    "either `motion = {...}` or `velocity`/`angular_velocity`",
                ));
            }
            velocity = c
                .vec3_opt(&mp, m, "velocity")?
                .unwrap_or_else(Vector3::zeros);
            angular_velocity = c
                .vec3_opt(&mp, m, "angular_velocity")?
                .unwrap_or_else(Vector3::zeros);
            prescribed = true;
        }
        out.push(Body {
            monomers,
            radius,
            velocity,
            angular_velocity,
            prescribed,
            monomer_velocities: None,
            atom_ids: None,
        });
    }
    Ok(out)
}

/// `[[bodies]] lammps_data = "file.data"`: one body per atom type of an `atom_style sphere`
/// data file (ascending type, monomers in ascending atom id), path relative to the scene file.
/// Each type must have one diameter (a body has one radius) and the density of the scene
/// material (to 1e-12 relative: the engine has one material per scene).
fn lammps_data_bodies(
    c: &Ctx,
    p: &str,
    t: &Table,
    v: &Value,
    material: &Material,
) -> Result<Vec<Body>> {
    let key = join(p, "lammps_data");
    c.known(p, t, &["lammps_data"]).map_err(|_| {
        c.value_err(
            p,
            "a `lammps_data` body takes no other keys (positions, radii and velocities come from the file)",
            "[[bodies]] lammps_data = \"file.data\" alone",
        )
    })?;
    let name = v.as_str().ok_or_else(|| {
        c.value_err(
            &key,
            "expected a string",
            "a path to an atom_style sphere data file",
        )
    })?;
    let base = c.file.parent().unwrap_or(Path::new(""));
    let path = base.join(name);
    let data = crate::output::data_file::DataFile::read(&path).map_err(|e| {
        c.value_err(
            &key,
            e.to_string(),
            "an atom_style sphere data file (README, LAMMPS data files)",
        )
    })?;
    let mut by_type: Vec<Vec<&crate::output::data_file::DataAtom>> =
        vec![vec![]; data.atom_types as usize];
    for a in &data.atoms {
        by_type[a.kind as usize - 1].push(a);
    }
    let mut bodies = vec![];
    for (k, atoms) in by_type.iter_mut().enumerate() {
        let ty = k + 1;
        if atoms.is_empty() {
            return Err(c.value_err(
                &key,
                format!(
                    "{}: atom type {ty} has no atoms (each type is one body)",
                    path.display()
                ),
                "atom types 1..T that all have atoms",
            ));
        }
        atoms.sort_by_key(|a| a.id);
        let d = atoms[0].diameter;
        for a in atoms.iter() {
            if a.diameter != d {
                return Err(c.value_err(
                    &key,
                    format!(
                        "{}: atom {} has diameter {:e} m, atom {} of the same type {ty} has {:e} m",
                        path.display(),
                        a.id,
                        a.diameter,
                        atoms[0].id,
                        d
                    ),
                    "one diameter per atom type (a body has one radius)",
                ));
            }
            if ((a.density - material.density) / material.density).abs() > 1e-12 {
                return Err(c.value_err(
                    &key,
                    format!(
                        "{}: atom {} has density {:e} kg/m^3, the scene material {:e} kg/m^3",
                        path.display(),
                        a.id,
                        a.density,
                        material.density
                    ),
                    "the material's density (one material per scene)",
                ));
            }
        }
        let monomers: Vec<Vector3<f64>> = atoms.iter().map(|a| a.position).collect();
        let n = atoms.len() as f64;
        let velocity = atoms.iter().fold(Vector3::zeros(), |s, a| s + a.velocity) / n;
        bodies.push(Body {
            monomers,
            radius: 0.5 * d,
            velocity,
            angular_velocity: Vector3::zeros(),
            prescribed: false,
            monomer_velocities: Some(
                atoms
                    .iter()
                    .map(|a| MonomerVelocity {
                        velocity: a.velocity,
                        angular_velocity: a.omega,
                    })
                    .collect(),
            ),
            atom_ids: Some(atoms.iter().map(|a| a.id).collect()),
        });
    }
    Ok(bodies)
}

/// `aggregate = "file"` of a body: the aggregate read from the file (path relative to the
/// scene's directory), or None when the body has no `aggregate` key.
fn aggregate_body(c: &Ctx, p: &str, t: &Table) -> Result<Option<crate::aggregate::Aggregate>> {
    let Some(name) = c.str_opt(p, t, "aggregate")? else {
        return Ok(None);
    };
    let key = join(p, "aggregate");
    if t.contains_key("monomers") {
        return Err(c.value_err(
            &key,
            "a body takes either `monomers` or `aggregate`, not both",
            "remove one of them",
        ));
    }
    let path = c.file.parent().unwrap_or(Path::new("")).join(name);
    let agg = crate::output::aggregate_io::load(&path).map_err(|e| {
        c.value_err(
            &key,
            e.to_string(),
            "a dustmd aggregate or extended XYZ file (`dustmd generate`), path relative to the scene",
        )
    })?;
    if agg.is_empty() {
        return Err(c.value_err(
            &key,
            format!("{}: no monomers", path.display()),
            "a non-empty aggregate",
        ));
    }
    Ok(Some(agg))
}

/// Apply `rotation` (about the body's centre of mass: `"random"` with `seed`, uniform on
/// SO(3), or a quaternion `[w, x, y, z]`, normalised) and then `offset = [x, y, z]` (m, added
/// to every centre) to a body's monomers.
fn place(c: &Ctx, p: &str, t: &Table, mut x: Vec<Vector3<f64>>) -> Result<Vec<Vector3<f64>>> {
    let rkey = join(p, "rotation");
    let valid = "\"random\" (with seed = <integer>) or a quaternion [w, x, y, z]";
    let seed = match t.get("seed") {
        None => None,
        Some(Value::Integer(s)) if *s >= 0 => Some(*s as u64),
        Some(v) => {
            return Err(c.value_err(
                &join(p, "seed"),
                format!("{v} is not a non-negative integer"),
                "an integer >= 0 (seed of the random rotation)",
            ))
        }
    };
    let q = match t.get("rotation") {
        None => None,
        Some(Value::String(s)) if s == "random" => {
            let seed = seed.ok_or_else(|| {
                c.value_err(
                    &join(p, "seed"),
                    "missing (rotation = \"random\" needs a seed)",
                    "an integer >= 0",
                )
            })?;
            Some(crate::aggregate::SeededRng::new(seed).rotation())
        }
        Some(Value::Array(a)) if a.len() == 4 => {
            let mut w = [0.0; 4];
            for (k, v) in a.iter().enumerate() {
                w[k] = match v {
                    Value::Float(f) => *f,
                    Value::Integer(i) => *i as f64,
                    _ => return Err(c.value_err(&rkey, "expected 4 numbers", valid)),
                };
            }
            let q = nalgebra::Quaternion::new(w[0], w[1], w[2], w[3]);
            let n = q.norm();
            if !(n.is_finite() && n > 0.0) {
                return Err(c.value_err(
                    &rkey,
                    "the quaternion has no direction (norm 0 or not finite)",
                    valid,
                ));
            }
            Some(UnitQuaternion::from_quaternion(q))
        }
        Some(v) => return Err(c.value_err(&rkey, format!("unsupported value {v}"), valid)),
    };
    if seed.is_some() && !matches!(t.get("rotation"), Some(Value::String(_))) {
        return Err(c.value_err(
            &join(p, "seed"),
            "only used with rotation = \"random\"",
            "remove it, or set rotation = \"random\"",
        ));
    }
    if let Some(q) = q {
        crate::aggregate::rigid::rotate_about_com(&mut x, &q);
    }
    if let Some(off) = c.vec3_opt(p, t, "offset")? {
        crate::aggregate::rigid::translate(&mut x, &off);
    }
    Ok(x)
}
