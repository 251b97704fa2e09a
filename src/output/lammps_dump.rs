//! Reader of LAMMPS text dumps (`dump ... custom`, `write_dump ... custom`) of spheres: what
//! `lmp` writes and what [`super::dump`] writes with `DumpFormat::LammpsDump`.
//!
//! Items: `ITEM: UNITS` (optional, once, first), `ITEM: TIME` (optional), `ITEM: TIMESTEP`,
//! `ITEM: NUMBER OF ATOMS`, `ITEM: BOX BOUNDS` (any flags; orthogonal or triclinic), and
//! `ITEM: ATOMS` with columns found by NAME, in any order: `id`, `type`, `x y z` (or
//! `xu yu zu`), `vx vy vz`, `omegax omegay omegaz`, optionally `radius` or `diameter`; other
//! columns are ignored. Atoms are sorted by id in each frame. Numbers are taken as written (no
//! unit conversion here).

use nalgebra::Vector3;
use std::io::BufRead;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Errors of the dump reader: the file, the line and what was expected.
#[derive(Debug, Error)]
pub enum DumpError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}: {message} (expected: {expected})")]
    Parse {
        path: PathBuf,
        line: usize,
        message: String,
        expected: String,
    },
}

/// One frame, atoms sorted by id.
#[derive(Debug, Clone, PartialEq)]
pub struct DumpFrame {
    /// 0-based index of the frame in the file.
    pub index: usize,
    /// Line of the frame's `ITEM: TIMESTEP`.
    pub line: usize,
    pub timestep: u64,
    /// `ITEM: TIME` when present (the dump's time unit).
    pub time: Option<f64>,
    pub ids: Vec<u64>,
    pub types: Vec<u32>,
    pub position: Vec<Vector3<f64>>,
    pub velocity: Vec<Vector3<f64>>,
    pub omega: Vec<Vector3<f64>>,
    /// Per-atom radius (from `radius`, or half of `diameter`); `None` without either column.
    pub radius: Option<Vec<f64>>,
}

/// Streaming reader of the frames of a dump.
pub struct DumpReader<R: BufRead> {
    path: PathBuf,
    lines: std::io::Lines<R>,
    line: usize,
    /// Line read ahead (number, text).
    peeked: Option<(usize, String)>,
    frames: usize,
    /// `ITEM: UNITS` of the file, when given.
    pub units: Option<String>,
}

impl DumpReader<std::io::BufReader<std::fs::File>> {
    /// Open a dump file.
    pub fn open(path: &Path) -> Result<Self, DumpError> {
        let f = std::fs::File::open(path).map_err(|e| DumpError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        Ok(DumpReader::new(std::io::BufReader::new(f), path))
    }
}

struct Columns {
    id: usize,
    kind: usize,
    x: [usize; 3],
    v: [usize; 3],
    w: [usize; 3],
    /// (column, true when it is a diameter)
    radius: Option<(usize, bool)>,
    count: usize,
}

impl<R: BufRead> DumpReader<R> {
    /// Read from any buffered source; `path` names it in messages.
    pub fn new(source: R, path: &Path) -> Self {
        DumpReader {
            path: path.to_path_buf(),
            lines: source.lines(),
            line: 0,
            peeked: None,
            frames: 0,
            units: None,
        }
    }

    fn err(
        &self,
        line: usize,
        message: impl Into<String>,
        expected: impl Into<String>,
    ) -> DumpError {
        DumpError::Parse {
            path: self.path.clone(),
            line,
            message: message.into(),
            expected: expected.into(),
        }
    }

    fn next_line(&mut self) -> Result<Option<(usize, String)>, DumpError> {
        if let Some(p) = self.peeked.take() {
            return Ok(Some(p));
        }
        match self.lines.next() {
            None => Ok(None),
            Some(Err(e)) => Err(DumpError::Io {
                path: self.path.clone(),
                source: e,
            }),
            Some(Ok(l)) => {
                self.line += 1;
                Ok(Some((self.line, l)))
            }
        }
    }

    /// The next line, an error naming `what` at end of file.
    fn need(&mut self, what: &str) -> Result<(usize, String), DumpError> {
        let at = self.line + 1;
        self.next_line()?
            .ok_or_else(|| self.err(at, "end of file (truncated dump?)", what))
    }

    fn item(&mut self, name: &str) -> Result<(usize, String), DumpError> {
        let (n, l) = self.need(&format!("ITEM: {name}"))?;
        let rest = l.trim_end().strip_prefix(&format!("ITEM: {name}"));
        match rest {
            Some(r) => Ok((n, r.trim().to_string())),
            None => Err(self.err(n, format!("`{}`", l.trim()), format!("ITEM: {name}"))),
        }
    }

    fn value<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, DumpError> {
        let (n, l) = self.need(what)?;
        l.trim()
            .parse()
            .map_err(|_| self.err(n, format!("`{}`", l.trim()), what.to_string()))
    }

    fn columns(&self, line: usize, header: &str) -> Result<Columns, DumpError> {
        let names: Vec<&str> = header.split_whitespace().collect();
        let find = |alts: &[&str]| alts.iter().find_map(|a| names.iter().position(|n| n == a));
        let need = |alts: &[&str]| {
            find(alts).ok_or_else(|| {
                self.err(
                    line,
                    format!("no column `{}` in `ITEM: ATOMS {header}`", alts[0]),
                    "columns id type x y z vx vy vz omegax omegay omegaz [radius|diameter] (any order; xu yu zu for x y z)",
                )
            })
        };
        if find(&["xs", "xsu"]).is_some() && find(&["x", "xu"]).is_none() {
            return Err(self.err(
                line,
                "scaled coordinates (xs ys zs)",
                "unscaled x y z (or xu yu zu) in the dump command",
            ));
        }
        let radius = match (find(&["radius"]), find(&["diameter"])) {
            (Some(r), _) => Some((r, false)),
            (None, Some(d)) => Some((d, true)),
            _ => None,
        };
        Ok(Columns {
            id: need(&["id"])?,
            kind: need(&["type"])?,
            x: [
                need(&["x", "xu"])?,
                need(&["y", "yu"])?,
                need(&["z", "zu"])?,
            ],
            v: [need(&["vx"])?, need(&["vy"])?, need(&["vz"])?],
            w: [need(&["omegax"])?, need(&["omegay"])?, need(&["omegaz"])?],
            radius,
            count: names.len(),
        })
    }

    /// The next frame, `None` at the end of the file.
    pub fn next_frame(&mut self) -> Result<Option<DumpFrame>, DumpError> {
        // skip blank lines between frames
        let first = loop {
            match self.next_line()? {
                None => return Ok(None),
                Some((_, l)) if l.trim().is_empty() => continue,
                Some(x) => break x,
            }
        };
        let mut time = None;
        let mut head = first;
        if head.1.trim() == "ITEM: UNITS" {
            if self.frames > 0 || self.units.is_some() {
                return Err(self.err(
                    head.0,
                    "a second `ITEM: UNITS`",
                    "one, at the top of the file",
                ));
            }
            let (n, u) = self.need("a unit style (si, micro, ...)")?;
            let u = u.trim().to_string();
            if u.is_empty() {
                return Err(self.err(n, "empty unit style", "a LAMMPS unit style"));
            }
            self.units = Some(u);
            head = self.need("ITEM: TIME or ITEM: TIMESTEP")?;
        }
        if head.1.trim() == "ITEM: TIME" {
            time = Some(self.value::<f64>("the time (a number)")?);
            head = self.need("ITEM: TIMESTEP")?;
        }
        let (line, text) = head;
        if text.trim() != "ITEM: TIMESTEP" {
            return Err(self.err(
                line,
                format!("`{}`", text.trim()),
                "ITEM: TIMESTEP (or ITEM: UNITS / ITEM: TIME before it)",
            ));
        }
        let timestep: u64 = self.value("the timestep (an integer >= 0)")?;
        self.item("NUMBER OF ATOMS")?;
        let n: usize = self.value("the number of atoms (an integer >= 0)")?;
        self.item("BOX BOUNDS")?;
        for _ in 0..3 {
            let (ln, l) = self.need("a line of box bounds (lo hi [tilt])")?;
            let w: Vec<&str> = l.split_whitespace().collect();
            if !(2..=3).contains(&w.len()) || w.iter().any(|x| x.parse::<f64>().is_err()) {
                return Err(self.err(ln, format!("`{}`", l.trim()), "lo hi [tilt] (numbers)"));
            }
        }
        let (hl, header) = self.item("ATOMS")?;
        let c = self.columns(hl, &header)?;
        let mut rows: Vec<(u64, u32, [f64; 10], usize)> = Vec::with_capacity(n);
        for k in 0..n {
            let at = self.line + 1;
            let Some((ln, l)) = self.next_line()? else {
                return Err(self.err(
                    at,
                    format!("frame of line {line} ends after {k} of {n} atoms (truncated dump?)"),
                    format!("{n} rows"),
                ));
            };
            let w: Vec<&str> = l.split_whitespace().collect();
            if w.len() != c.count {
                return Err(self.err(
                    ln,
                    format!("{} values in `{}`", w.len(), l.trim()),
                    format!("{} values (`ITEM: ATOMS {header}`)", c.count),
                ));
            }
            let id: u64 = w[c.id]
                .parse()
                .ok()
                .filter(|&i| i >= 1)
                .ok_or_else(|| self.err(ln, format!("id `{}`", w[c.id]), "an integer >= 1"))?;
            let kind: u32 =
                w[c.kind].parse().ok().filter(|&t| t >= 1).ok_or_else(|| {
                    self.err(ln, format!("type `{}`", w[c.kind]), "an integer >= 1")
                })?;
            let mut vals = [0.0; 10];
            let cols = [
                c.x[0],
                c.x[1],
                c.x[2],
                c.v[0],
                c.v[1],
                c.v[2],
                c.w[0],
                c.w[1],
                c.w[2],
                c.radius.map_or(usize::MAX, |r| r.0),
            ];
            for (j, &col) in cols.iter().enumerate() {
                if col == usize::MAX {
                    continue;
                }
                let x: f64 = w[col].parse().map_err(|_| {
                    self.err(
                        ln,
                        format!("`{}` in column {}", w[col], col + 1),
                        "a number",
                    )
                })?;
                if !x.is_finite() {
                    return Err(self.err(
                        ln,
                        format!("`{}` in column {}", w[col], col + 1),
                        "a finite number",
                    ));
                }
                vals[j] = x;
            }
            rows.push((id, kind, vals, ln));
        }
        rows.sort_by_key(|r| r.0);
        if let Some(w) = rows.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(self.err(
                w[1].3,
                format!(
                    "atom id {} appears twice in the frame of line {line}",
                    w[1].0
                ),
                "unique atom ids",
            ));
        }
        let v3 = |a: &[f64; 10], o: usize| Vector3::new(a[o], a[o + 1], a[o + 2]);
        let radius = c.radius.map(|(_, diameter)| {
            rows.iter()
                .map(|r| if diameter { 0.5 * r.2[9] } else { r.2[9] })
                .collect()
        });
        let frame = DumpFrame {
            index: self.frames,
            line,
            timestep,
            time,
            ids: rows.iter().map(|r| r.0).collect(),
            types: rows.iter().map(|r| r.1).collect(),
            position: rows.iter().map(|r| v3(&r.2, 0)).collect(),
            velocity: rows.iter().map(|r| v3(&r.2, 3)).collect(),
            omega: rows.iter().map(|r| v3(&r.2, 6)).collect(),
            radius,
        };
        self.frames += 1;
        Ok(Some(frame))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(text: &str) -> Result<Vec<DumpFrame>, DumpError> {
        let mut r = DumpReader::new(std::io::Cursor::new(text.to_string()), Path::new("t.dump"));
        let mut out = vec![];
        while let Some(f) = r.next_frame()? {
            out.push(f);
        }
        Ok(out)
    }

    const HEAD: &str =
        "ITEM: TIMESTEP\n7\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS mm mm mm\n0 1\n0 1\n0 1\n";

    #[test]
    fn columns_are_found_by_name_and_atoms_sorted_by_id() {
        let text = format!(
            "{HEAD}ITEM: ATOMS vx vy vz omegax omegay omegaz type id fx diameter xu yu zu\n\
             1 2 3 4 5 6 2 9 0 2e-6 7 8 9\n-1 -2 -3 -4 -5 -6 1 3 0 1e-6 -7 -8 -9\n"
        );
        let f = read(&text).unwrap();
        assert_eq!(f.len(), 1);
        let f = &f[0];
        assert_eq!((f.timestep, f.time), (7, None));
        assert_eq!(f.ids, [3, 9]);
        assert_eq!(f.types, [1, 2]);
        assert_eq!(f.position[1], Vector3::new(7.0, 8.0, 9.0));
        assert_eq!(f.velocity[0], Vector3::new(-1.0, -2.0, -3.0));
        assert_eq!(f.omega[1], Vector3::new(4.0, 5.0, 6.0));
        assert_eq!(f.radius.as_deref(), Some(&[0.5e-6, 1e-6][..]));
    }

    #[test]
    fn bad_dumps_name_the_line_and_what_was_expected() {
        let row = "1 1 0 0 0 0 0 0 0 0 0\n";
        let cols = "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz\n";
        let cases = [
            (
                format!("{HEAD}ITEM: ATOMS id type x y z vx vy vz\n"),
                ":9: no column `omegax`",
            ),
            (
                format!("{HEAD}{cols}{row}"),
                ":11: frame of line 1 ends after 1 of 2 atoms",
            ),
            (
                format!("{HEAD}{cols}{row}{row}"),
                ":11: atom id 1 appears twice",
            ),
            (format!("{HEAD}{cols}{row}1 1 0 0\n"), ":11: 4 values"),
            (
                format!("{HEAD}{cols}{row}2 1 0 nan 0 0 0 0 0 0 0\n"),
                ":11: `nan` in column 4",
            ),
            (
                format!("{HEAD}{cols}{row}0 1 0 0 0 0 0 0 0 0 0\n"),
                ":11: id `0`",
            ),
            (
                "ITEM: TIMESTEP\nx\n".to_string(),
                ":2: `x` (expected: the timestep",
            ),
            (
                "hello\n".to_string(),
                ":1: `hello` (expected: ITEM: TIMESTEP",
            ),
            (
                format!("{HEAD}ITEM: ATOMS id type xs ys zs vx vy vz omegax omegay omegaz\n"),
                "scaled coordinates",
            ),
        ];
        for (text, want) in cases {
            let e = read(&text).unwrap_err().to_string();
            assert!(e.starts_with("t.dump:") && e.contains(want), "{want}: {e}");
        }
    }

    #[test]
    fn units_and_time_items_are_read() {
        let text = format!(
            "ITEM: UNITS\nsi\nITEM: TIME\n2.5e-9\n{HEAD}ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz\n\
             1 1 0 0 0 0 0 0 0 0 0\n2 2 1 0 0 0 0 0 0 0 0\n\nITEM: TIME\n3e-9\n{}",
            HEAD.replace("7", "8") + "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz\n1 1 0 0 0 0 0 0 0 0 0\n2 2 1 0 0 0 0 0 0 0 0\n"
        );
        let mut r = DumpReader::new(std::io::Cursor::new(text), Path::new("t.dump"));
        let a = r.next_frame().unwrap().unwrap();
        let b = r.next_frame().unwrap().unwrap();
        assert!(r.next_frame().unwrap().is_none());
        assert_eq!(r.units.as_deref(), Some("si"));
        assert_eq!(
            (a.time, b.time, b.timestep, b.index),
            (Some(2.5e-9), Some(3e-9), 8, 1)
        );
        assert!(a.radius.is_none());
    }
}
