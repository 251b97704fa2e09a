//! LAMMPS data files of `atom_style sphere` (LIGGGHTS: `atom_style granular`), SI units.
//!
//! Format (LAMMPS `read_data`): a title line, header lines (`N atoms`, `T atom types`,
//! `xlo xhi`, `ylo yhi`, `zlo zhi`), then sections:
//! - `Atoms` (optionally `# sphere`): `id type diameter density x y z [ix iy iz]`
//!   (m, kg/m³, m; LAMMPS sets `m = (4π/3) r³ ρ` for diameter > 0);
//! - `Velocities` (optional): `id vx vy vz wx wy wz` (m/s, rad/s).
//!
//! Numbers are written in Rust's shortest round-trip form ([`super::num`]), so writing then reading
//! gives back every f64 bit for bit; the codes read them with `strtod`, which rounds correctly.
//!
//! Scenes: `[[bodies]] lammps_data = "file.data"` makes ONE BODY PER ATOM TYPE (ascending
//! type, monomers in ascending atom id), because a data file typically holds the two colliding
//! aggregates as two types; the deck writers write each body as its own type, so the mapping
//! round-trips.

use super::num;
use std::path::PathBuf;

/// A LAMMPS data file that cannot be read, or is malformed or outside what the engine can
/// represent; names the file and the line.
#[derive(Debug, thiserror::Error)]
pub enum DataFileError {
    /// Malformed content.
    #[error("{path}: line {line}: {message} (valid: {valid})")]
    Malformed {
        path: PathBuf,
        line: usize,
        message: String,
        valid: String,
    },
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
}

type Result<T> = std::result::Result<T, DataFileError>;
use crate::engine::system::System;
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// One atom of a data file (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DataAtom {
    /// Atom id (≥ 1).
    pub id: u64,
    /// Atom type (1 ..= atom types).
    pub kind: u32,
    /// Diameter (m).
    pub diameter: f64,
    /// Density (kg/m³).
    pub density: f64,
    /// Position (m).
    pub position: Vector3<f64>,
    /// Velocity (m/s); zero when the file has no Velocities section.
    pub velocity: Vector3<f64>,
    /// Angular velocity (rad/s).
    pub omega: Vector3<f64>,
}

/// Contents of an `atom_style sphere` data file.
#[derive(Debug, Clone, PartialEq)]
pub struct DataFile {
    /// First line (free text).
    pub title: String,
    /// Number of atom types (`T atom types`).
    pub atom_types: u32,
    /// Box bounds (m): `[[xlo, xhi], [ylo, yhi], [zlo, zhi]]`.
    pub bounds: [[f64; 2]; 3],
    /// Atoms in file order.
    pub atoms: Vec<DataAtom>,
    /// True when the file had (or is to be written with) a Velocities section.
    pub has_velocities: bool,
}

/// Write options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DataWriteOptions {
    /// Write `Atoms # sphere` (LAMMPS checks the style hint) instead of a bare `Atoms`.
    pub style_hint: bool,
}

impl DataFile {
    /// Data file of a system's state: atom ids 1..N in engine particle order, one atom type per
    /// body (type = body index + 1, `bodies` types in all), density of the particle's material,
    /// velocities and angular velocities. The box is the bounding box of the centres grown by
    /// `margin` (m) on every side; `source` (a scene file name) goes into the title line.
    /// Scenes call this through `Scene::data_file`.
    pub fn from_system(sys: &System, bodies: usize, source: &str, margin: f64) -> DataFile {
        let p = &sys.particles;
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for x in &p.position {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
        let atoms = (0..p.len())
            .map(|k| DataAtom {
                id: k as u64 + 1,
                kind: p.body[k] + 1,
                diameter: 2.0 * p.radius[k],
                density: sys.model.materials[sys.model.types[p.kind[k] as usize].material].density,
                position: p.position[k],
                velocity: p.velocity[k],
                omega: p.omega[k],
            })
            .collect();
        DataFile {
            title: format!(
                "LAMMPS data file (atom_style sphere, SI units: m, kg/m^3, m/s, rad/s) written by dustmd from {}",
                source
            ),
            atom_types: bodies as u32,
            bounds: [
                [lo.x - margin, hi.x + margin],
                [lo.y - margin, hi.y + margin],
                [lo.z - margin, hi.z + margin],
            ],
            atoms,
            has_velocities: true,
        }
    }

    /// The file text. Every number in shortest round-trip form.
    pub fn to_text(&self, opts: DataWriteOptions) -> String {
        let mut s = String::new();
        let title = self.title.replace('\n', " ");
        let _ = writeln!(s, "{title}\n");
        let _ = writeln!(s, "{} atoms", self.atoms.len());
        let _ = writeln!(s, "{} atom types\n", self.atom_types);
        for (k, name) in ["x", "y", "z"].iter().enumerate() {
            let _ = writeln!(
                s,
                "{} {} {name}lo {name}hi",
                num(self.bounds[k][0]),
                num(self.bounds[k][1])
            );
        }
        let _ = writeln!(
            s,
            "\nAtoms{}\n",
            if opts.style_hint { " # sphere" } else { "" }
        );
        for a in &self.atoms {
            let _ = writeln!(
                s,
                "{} {} {} {} {} {} {}",
                a.id,
                a.kind,
                num(a.diameter),
                num(a.density),
                num(a.position.x),
                num(a.position.y),
                num(a.position.z)
            );
        }
        if self.has_velocities {
            let _ = writeln!(s, "\nVelocities\n");
            for a in &self.atoms {
                let _ = writeln!(
                    s,
                    "{} {} {} {} {} {} {}",
                    a.id,
                    num(a.velocity.x),
                    num(a.velocity.y),
                    num(a.velocity.z),
                    num(a.omega.x),
                    num(a.omega.y),
                    num(a.omega.z)
                );
            }
        }
        s
    }

    /// Read a data file from disk.
    pub fn read(path: &Path) -> Result<DataFile> {
        let text = std::fs::read_to_string(path).map_err(|e| DataFileError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        DataFile::parse(&text, path)
    }

    /// Parse data-file text; `path` names it in messages.
    pub fn parse(text: &str, path: &Path) -> Result<DataFile> {
        let err = |line: usize, message: String, valid: &str| DataFileError::Malformed {
            path: path.to_path_buf(),
            line,
            message,
            valid: valid.to_string(),
        };
        // (1-based line number, content without comment, trimmed); the title line is line 1
        let mut lines = text
            .lines()
            .enumerate()
            .skip(1)
            .map(|(k, l)| {
                let (body, comment) = match l.find('#') {
                    Some(p) => (&l[..p], Some(l[p + 1..].trim())),
                    None => (l, None),
                };
                (k + 1, body.trim(), comment)
            })
            .peekable();
        let title = text.lines().next().unwrap_or("").to_string();
        if text.trim().is_empty() {
            return Err(err(1, "empty file".into(), "a LAMMPS data file"));
        }
        let mut n_atoms: Option<usize> = None;
        let mut n_types: Option<u32> = None;
        let mut bounds = [[f64::NAN; 2]; 3];
        // header
        while let Some(&(ln, body, _)) = lines.peek() {
            if body.is_empty() {
                lines.next();
                continue;
            }
            let words: Vec<&str> = body.split_whitespace().collect();
            let first_is_number = words[0].parse::<f64>().is_ok();
            if !first_is_number {
                break; // a section keyword
            }
            lines.next();
            let num = |w: &str| -> Result<f64> {
                w.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| err(ln, format!("`{w}` is not a finite number"), "a number"))
            };
            match words.as_slice() {
                [n, "atoms"] => {
                    n_atoms = Some(n.parse().map_err(|_| {
                        err(ln, format!("`{n}` atoms"), "a non-negative integer count")
                    })?)
                }
                [n, "atom", "types"] => {
                    n_types =
                        Some(n.parse().ok().filter(|&t: &u32| t >= 1).ok_or_else(|| {
                            err(ln, format!("`{n}` atom types"), "an integer >= 1")
                        })?)
                }
                [a, b, lo, hi] if lo.ends_with("lo") && hi.ends_with("hi") => {
                    let k = match *lo {
                        "xlo" => 0,
                        "ylo" => 1,
                        "zlo" => 2,
                        _ => {
                            return Err(err(
                                ln,
                                format!("unknown header `{body}`"),
                                "xlo xhi, ylo yhi, zlo zhi",
                            ))
                        }
                    };
                    bounds[k] = [num(a)?, num(b)?];
                }
                [_, _, _, "xy", "xz", "yz"] => {
                    return Err(err(ln, "triclinic box".into(), "an orthogonal box"))
                }
                [n, kind, ..] if *n != "0" => {
                    return Err(err(
                        ln,
                        format!("header `{body}`: {kind} are not supported"),
                        "atom_style sphere headers: N atoms, T atom types, box bounds",
                    ))
                }
                _ => {} // "0 bonds" and the like: harmless
            }
        }
        let n_atoms =
            n_atoms.ok_or_else(|| err(1, "no `N atoms` header".into(), "an `N atoms` line"))?;
        let n_types = n_types.ok_or_else(|| {
            err(
                1,
                "no `T atom types` header".into(),
                "a `T atom types` line",
            )
        })?;
        let mut atoms: Vec<DataAtom> = vec![];
        let mut velocities: BTreeMap<u64, (usize, Vector3<f64>, Vector3<f64>)> = BTreeMap::new();
        let mut has_velocities = false;
        let mut seen_atoms = false;
        while let Some((ln, body, comment)) = lines.next() {
            if body.is_empty() {
                continue;
            }
            let section = body;
            let mut rows = vec![];
            while rows.len() < n_atoms {
                match lines.next() {
                    None => {
                        return Err(err(
                            ln,
                            format!(
                                "section `{section}` ends after {} of {n_atoms} lines (truncated file?)",
                                rows.len()
                            ),
                            "one line per atom",
                        ))
                    }
                    Some((_, "", _)) => continue,
                    Some((l, b, _)) => rows.push((l, b)),
                }
            }
            match section {
                "Atoms" => {
                    if seen_atoms {
                        return Err(err(ln, "second Atoms section".into(), "one Atoms section"));
                    }
                    seen_atoms = true;
                    if let Some(hint) = comment {
                        if !hint.is_empty() && hint != "sphere" && hint != "granular" {
                            return Err(err(
                                ln,
                                format!("Atoms section is for atom_style `{hint}`"),
                                "atom_style sphere (id type diameter density x y z)",
                            ));
                        }
                    }
                    for (l, b) in rows {
                        atoms.push(parse_atom(l, b, n_types, &err)?);
                    }
                }
                "Velocities" => {
                    has_velocities = true;
                    for (l, b) in rows {
                        let w: Vec<&str> = b.split_whitespace().collect();
                        if w.len() != 7 {
                            return Err(err(
                                l,
                                format!("{} fields", w.len()),
                                "id vx vy vz wx wy wz (m/s, rad/s)",
                            ));
                        }
                        let id = parse_id(l, w[0], &err)?;
                        let f = parse_floats(l, &w[1..], "id vx vy vz wx wy wz", &err)?;
                        let v = Vector3::new(f[0], f[1], f[2]);
                        let o = Vector3::new(f[3], f[4], f[5]);
                        if velocities.insert(id, (l, v, o)).is_some() {
                            return Err(err(
                                l,
                                format!("velocity of atom {id} given twice"),
                                "unique atom ids",
                            ));
                        }
                    }
                }
                other => {
                    return Err(err(
                        ln,
                        format!("section `{other}` is not supported"),
                        "Atoms and Velocities (atom_style sphere)",
                    ))
                }
            }
        }
        if !seen_atoms && n_atoms > 0 {
            return Err(err(1, "no Atoms section".into(), "an Atoms section"));
        }
        let mut ids = BTreeMap::new();
        for (k, a) in atoms.iter().enumerate() {
            if ids.insert(a.id, k).is_some() {
                return Err(err(
                    1,
                    format!("atom id {} appears twice in Atoms", a.id),
                    "unique atom ids",
                ));
            }
        }
        if has_velocities {
            for (id, (l, v, o)) in velocities {
                let k = *ids.get(&id).ok_or_else(|| {
                    err(
                        l,
                        format!("velocity for atom {id}, which is not in Atoms"),
                        "ids of the Atoms section",
                    )
                })?;
                atoms[k].velocity = v;
                atoms[k].omega = o;
            }
        }
        Ok(DataFile {
            title,
            atom_types: n_types,
            bounds,
            atoms,
            has_velocities,
        })
    }
}

fn parse_id(
    line: usize,
    w: &str,
    err: &impl Fn(usize, String, &str) -> DataFileError,
) -> Result<u64> {
    w.parse::<u64>()
        .ok()
        .filter(|&i| i >= 1)
        .ok_or_else(|| err(line, format!("atom id `{w}`"), "an integer >= 1"))
}

fn parse_floats(
    line: usize,
    words: &[&str],
    layout: &str,
    err: &impl Fn(usize, String, &str) -> DataFileError,
) -> Result<Vec<f64>> {
    words
        .iter()
        .map(|w| {
            w.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| err(line, format!("`{w}` is not a finite number"), layout))
        })
        .collect()
}

fn parse_atom(
    line: usize,
    body: &str,
    n_types: u32,
    err: &impl Fn(usize, String, &str) -> DataFileError,
) -> Result<DataAtom> {
    const LAYOUT: &str = "id type diameter density x y z [ix iy iz] (m, kg/m^3, m)";
    let w: Vec<&str> = body.split_whitespace().collect();
    if w.len() != 7 && w.len() != 10 {
        return Err(err(line, format!("{} fields", w.len()), LAYOUT));
    }
    let id = parse_id(line, w[0], err)?;
    let kind = w[1]
        .parse::<u32>()
        .ok()
        .filter(|&t| t >= 1 && t <= n_types)
        .ok_or_else(|| {
            err(
                line,
                format!("atom type `{}`", w[1]),
                &format!("1 ..= {n_types}"),
            )
        })?;
    let f = parse_floats(line, &w[2..7], LAYOUT, err)?;
    if f[0] <= 0.0 {
        return Err(err(
            line,
            format!("diameter {:e} m", f[0]),
            "diameter > 0 m (finite spheres)",
        ));
    }
    if f[1] <= 0.0 {
        return Err(err(
            line,
            format!("density {:e} kg/m^3", f[1]),
            "density > 0 kg/m^3",
        ));
    }
    if w.len() == 10 && w[7..].iter().any(|i| *i != "0") {
        return Err(err(
            line,
            format!("image flags {} {} {}", w[7], w[8], w[9]),
            "0 0 0 (dustmd boxes are open, positions are unwrapped)",
        ));
    }
    Ok(DataAtom {
        id,
        kind,
        diameter: f[0],
        density: f[1],
        position: Vector3::new(f[2], f[3], f[4]),
        velocity: Vector3::zeros(),
        omega: Vector3::zeros(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p() -> &'static Path {
        Path::new("t.data")
    }

    #[test]
    fn parses_a_minimal_file_with_comments_and_image_flags() {
        let t = "title\n\n2 atoms\n1 atom types\n-1 1 xlo xhi\n-1 1 ylo yhi\n-1 1 zlo zhi\n\n\
                 Atoms # sphere\n\n2 1 1.2e-6 2650 1e-6 0 0 0 0 0\n1 1 1.2e-6 2650 -1e-6 0 0\n\n\
                 Velocities\n\n1 0.1 0 0 0 0 5\n2 -0.1 0 0 0 0 0\n";
        let d = DataFile::parse(t, p()).unwrap();
        assert_eq!(d.atoms.len(), 2);
        assert_eq!(d.atoms[0].id, 2);
        assert_eq!(d.atoms[1].velocity.x, 0.1);
        assert_eq!(d.atoms[1].omega.z, 5.0);
        assert_eq!(d.bounds[1], [-1.0, 1.0]);
    }

    #[test]
    fn errors_name_the_line_and_the_layout() {
        let base = "t\n\n1 atoms\n1 atom types\n\nAtoms\n\n";
        let cases = [
            (format!("{base}1 1 1.2e-6 2650 0 0\n"), "line 8", "fields"),
            (
                format!("{base}1 2 1.2e-6 2650 0 0 0\n"),
                "line 8",
                "1 ..= 1",
            ),
            (format!("{base}1 1 -1 2650 0 0 0\n"), "line 8", "diameter"),
            (format!("{base}1 1 1e-6 2650 0 nan 0\n"), "line 8", "finite"),
            (
                format!("{base}1 1 1e-6 2650 0 0 0 1 0 0\n"),
                "line 8",
                "image flags",
            ),
            (base.to_string(), "line 6", "truncated"),
            (
                "t\n\n1 atoms\n1 atom types\n\nAtoms # full\n\n1 1 1 1 0 0 0\n".to_string(),
                "line 6",
                "atom_style `full`",
            ),
            (
                "t\n\n1 atoms\n1 atom types\n3 bonds\n".to_string(),
                "line 5",
                "bonds",
            ),
            (
                "t\n\n1 atoms\n\nAtoms\n\n1 1 1 1 0 0 0\n".to_string(),
                "line 1",
                "atom types",
            ),
            (
                format!("{base}1 1 1 1 0 0 0\n\nBonds\n\n1 1 1 1\n"),
                "line 10",
                "Bonds",
            ),
            (
                format!("{base}1 1 1 1 0 0 0\n\nVelocities\n\n2 0 0 0 0 0 0\n"),
                "line 12",
                "not in Atoms",
            ),
            (String::new(), "line 1", "empty"),
        ];
        for (text, line, what) in cases {
            let e = DataFile::parse(&text, p()).unwrap_err().to_string();
            assert!(e.contains(line) && e.contains(what), "{text:?}: {e}");
            assert!(e.starts_with("t.data"), "{e}");
        }
    }
}
