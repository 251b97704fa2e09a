//! Aggregate files: dustmd's own text format and extended XYZ (OVITO, ASE). Positions in
//! metres, written with `{:e}` (the shortest representation that reads back to the same
//! f64), so a write → read round trip is bit-exact. Files are written atomically
//! ([`crate::output::write_atomic`]).
//!
//! Own format (`.agg`, any extension other than `.xyz`/`.extxyz`):
//!
//! ```text
//! dustmd-aggregate 1
//! n 3
//! radius 6e-7
//! generator bpca
//! seed 42
//! params diameter=5e-5
//! # x y z (m)
//! 0e0 0e0 0e0
//! 1.1998337349e-6 0e0 0e0
//! ...
//! ```
//!
//! Header keys `n`, `radius` (m), `generator`, `seed` (an integer, or `none`) are required,
//! `params` (free text) is optional; `#` lines are comments; then exactly n lines `x y z`.
//!
//! Extended XYZ (`.xyz`, `.extxyz`): line 1 the count, line 2
//! `Properties=species:S:1:pos:R:3:radius:R:1 generator=... seed=... radius=... params="..."
//! units=m pbc="F F F"` (no `Lattice`: the aggregate is not periodic), then `Si x y z r` per
//! monomer. The reader takes the columns from `Properties` in any order (other columns are
//! skipped); the radius comes from the `radius` column or, without one, the `radius=` key.

use crate::aggregate::{Aggregate, AggregateError};
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// First word of the own format.
pub const MAGIC: &str = "dustmd-aggregate";
/// Version of the own format written by this build.
pub const FORMAT_VERSION: u32 = 1;

/// File format of an aggregate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// dustmd's own text format.
    Native,
    /// Extended XYZ.
    ExtendedXyz,
}

impl Format {
    /// From the file name: `.xyz`/`.extxyz` → extended XYZ, anything else → own format.
    pub fn from_path(path: &Path) -> Format {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("xyz") || e.eq_ignore_ascii_case("extxyz") => {
                Format::ExtendedXyz
            }
            _ => Format::Native,
        }
    }

    /// Name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Format::Native => "dustmd",
            Format::ExtendedXyz => "extxyz",
        }
    }
}

/// The own format as text.
pub fn to_native(agg: &Aggregate) -> String {
    let mut s = String::with_capacity(64 * agg.len() + 200);
    let _ = writeln!(s, "{MAGIC} {FORMAT_VERSION}");
    let _ = writeln!(s, "n {}", agg.len());
    let _ = writeln!(s, "radius {:e}", agg.radius);
    let _ = writeln!(s, "generator {}", one_word(&agg.generator));
    match agg.seed {
        Some(seed) => {
            let _ = writeln!(s, "seed {seed}");
        }
        None => s.push_str("seed none\n"),
    }
    if !agg.params.is_empty() {
        let _ = writeln!(s, "params {}", one_line(&agg.params));
    }
    s.push_str("# x y z (m)\n");
    for p in &agg.positions {
        let _ = writeln!(s, "{:e} {:e} {:e}", p.x, p.y, p.z);
    }
    s
}

/// Extended XYZ as text.
pub fn to_extended_xyz(agg: &Aggregate) -> String {
    let mut s = String::with_capacity(80 * agg.len() + 300);
    let _ = writeln!(s, "{}", agg.len());
    let seed = agg.seed.map_or("none".to_string(), |x| x.to_string());
    let _ = writeln!(
        s,
        "Properties=species:S:1:pos:R:3:radius:R:1 generator={} seed={seed} radius={:e} \
         params=\"{}\" units=m pbc=\"F F F\"",
        one_word(&agg.generator),
        agg.radius,
        one_line(&agg.params).replace('"', "'")
    );
    let r = agg.radius;
    for p in &agg.positions {
        let _ = writeln!(s, "Si {:e} {:e} {:e} {r:e}", p.x, p.y, p.z);
    }
    s
}

fn one_word(s: &str) -> String {
    let w: String = s.split_whitespace().collect::<Vec<_>>().join("_");
    if w.is_empty() {
        "unknown".into()
    } else {
        w
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Write `agg` to `path` atomically in `format`.
pub fn save(agg: &Aggregate, path: &Path, format: Format) -> Result<(), AggregateError> {
    let text = match format {
        Format::Native => to_native(agg),
        Format::ExtendedXyz => to_extended_xyz(agg),
    };
    crate::output::write_atomic(path, text.as_bytes()).map_err(|e| match e {
        crate::Error::Io { path, source } => AggregateError::Io { path, source },
        other => AggregateError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(other.to_string()),
        },
    })
}

/// Read an aggregate file; the format is recognised from its first line (`dustmd-aggregate`
/// → own format, a count → extended XYZ). The monomers must form one body
/// ([`check_geometry`]).
pub fn load(path: &Path) -> Result<Aggregate, AggregateError> {
    let text = std::fs::read_to_string(path).map_err(|e| AggregateError::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let agg = parse(&text, path)?;
    check_geometry(&agg, path)?;
    Ok(agg)
}

/// Parse aggregate text (either format); `path` names it in messages.
pub fn parse(text: &str, path: &Path) -> Result<Aggregate, AggregateError> {
    let first = text.lines().next().unwrap_or("").trim();
    if first.split_whitespace().next() == Some(MAGIC) {
        parse_native(text, path)
    } else if first.parse::<usize>().is_ok() {
        parse_extended_xyz(text, path)
    } else {
        Err(err(
            path,
            1,
            format!(
                "`{MAGIC} {FORMAT_VERSION}` (dustmd aggregate) or a monomer count (extended XYZ)"
            ),
            first,
        ))
    }
}

/// Every monomer must belong to one connected body at the stated monomer radius r (centre
/// distance < 2r to some other monomer, all joined) and no two centres may be closer than r
/// (half a diameter overlapped: no contact model holds that). A file cut inside a number or
/// edited by hand (e.g. `6.86e-6` cut to `6.86`) puts a monomer metres away; this finds it.
pub fn check_geometry(agg: &Aggregate, path: &Path) -> Result<(), AggregateError> {
    use crate::aggregate::grid::{components, pairs_within};
    let n = agg.len();
    if n < 2 {
        return Ok(());
    }
    let r = agg.radius;
    let pairs = pairs_within(&agg.positions, 2.0 * r);
    let (labels, sizes) = components(n, &pairs);
    let position = |k: usize| {
        let x = agg.positions[k];
        format!("({:e}, {:e}, {:e}) m", x.x, x.y, x.z)
    };
    if sizes.len() > 1 {
        let (main, _) = sizes
            .iter()
            .enumerate()
            .max_by_key(|(l, s)| (**s, std::cmp::Reverse(*l)))
            .unwrap_or((0, &0));
        let k = (0..n).find(|&k| labels[k] as usize != main).unwrap_or(0);
        let nearest = (0..n)
            .filter(|&j| labels[j] as usize == main)
            .map(|j| (agg.positions[j] - agg.positions[k]).norm())
            .fold(f64::INFINITY, f64::min);
        return Err(AggregateError::Geometry {
            path: path.to_path_buf(),
            message: format!(
                "monomer {} of {n} at {} is not connected to the body ({} pieces; its centre \
                 is {nearest:.4e} m from the nearest monomer of the largest piece): the file \
                 may be cut or edited",
                k + 1,
                position(k),
                sizes.len()
            ),
            valid: format!(
                "one connected body: every monomer within 2r = {:e} m of another (r = the \
                 file's radius {r:e} m)",
                2.0 * r
            ),
        });
    }
    if let Some(&(i, j)) = pairs
        .iter()
        .find(|&&(i, j)| (agg.positions[i as usize] - agg.positions[j as usize]).norm() < r)
    {
        let (i, j) = (i as usize, j as usize);
        return Err(AggregateError::Geometry {
            path: path.to_path_buf(),
            message: format!(
                "monomers {} and {} (at {} and {}) are {:.4e} m apart",
                i.min(j) + 1,
                i.max(j) + 1,
                position(i.min(j)),
                position(i.max(j)),
                (agg.positions[i] - agg.positions[j]).norm()
            ),
            valid: format!("centre distances >= r = {r:e} m"),
        });
    }
    Ok(())
}

fn err(path: &Path, line: usize, expected: impl Into<String>, found: &str) -> AggregateError {
    let mut f: String = found.chars().take(80).collect();
    if found.chars().count() > 80 {
        f.push_str("...");
    }
    AggregateError::Parse {
        path: PathBuf::from(path),
        line,
        expected: expected.into(),
        found: if f.is_empty() {
            "an empty line or the end of the file".into()
        } else {
            format!("`{f}`")
        },
    }
}

fn number(path: &Path, line: usize, what: &str, tok: &str) -> Result<f64, AggregateError> {
    match tok.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(x),
        _ => Err(err(path, line, format!("{what} (a finite number)"), tok)),
    }
}

fn radius_value(path: &Path, line: usize, tok: &str) -> Result<f64, AggregateError> {
    let r = number(path, line, "the monomer radius in m", tok)?;
    if r > 0.0 {
        Ok(r)
    } else {
        Err(err(path, line, "a monomer radius > 0 m", tok))
    }
}

fn seed_value(path: &Path, line: usize, tok: &str) -> Result<Option<u64>, AggregateError> {
    if tok == "none" {
        return Ok(None);
    }
    tok.parse::<u64>().map(Some).map_err(|_| {
        err(
            path,
            line,
            "a seed (integer 0 ... 2^64 - 1, or `none`)",
            tok,
        )
    })
}

/// Parse the own format.
pub fn parse_native(text: &str, path: &Path) -> Result<Aggregate, AggregateError> {
    let mut lines = text.lines().enumerate().map(|(k, l)| (k + 1, l));
    let (_, l1) = lines.next().unwrap_or((1, ""));
    let mut w = l1.split_whitespace();
    if w.next() != Some(MAGIC) {
        return Err(err(path, 1, format!("`{MAGIC} {FORMAT_VERSION}`"), l1));
    }
    match w.next() {
        Some(v) if v == FORMAT_VERSION.to_string() && w.next().is_none() => {}
        _ => {
            return Err(err(
                path,
                1,
                format!("format version {FORMAT_VERSION} (`{MAGIC} {FORMAT_VERSION}`)"),
                l1,
            ))
        }
    }
    let (mut n, mut radius, mut generator, mut seed, mut params) =
        (None, None, None, None, String::new());
    let mut positions: Vec<Vector3<f64>> = vec![];
    let mut data_started = false;
    let mut last_line = 1;
    for (k, line) in lines {
        last_line = k;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        let mut tok = t.split_whitespace();
        let key = tok.next().unwrap_or("");
        let header = key.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && !matches!(key, "inf" | "nan" | "NaN" | "infinity");
        if header && !data_started {
            let rest: Vec<&str> = tok.collect();
            let one = |what: &str| -> Result<&str, AggregateError> {
                match rest.as_slice() {
                    [v] => Ok(*v),
                    _ => Err(err(path, k, format!("`{key} <{what}>`"), t)),
                }
            };
            match key {
                "n" => {
                    let v = one("count")?;
                    n = Some(
                        v.parse::<usize>()
                            .map_err(|_| err(path, k, "the monomer count (an integer >= 0)", v))?,
                    );
                }
                "radius" => radius = Some(radius_value(path, k, one("m")?)?),
                "generator" => generator = Some(one("name")?.to_string()),
                "seed" => seed = Some(seed_value(path, k, one("integer")?)?),
                "params" => params = rest.join(" "),
                _ => {
                    return Err(err(
                        path,
                        k,
                        "a header key (n, radius, generator, seed, params) or `x y z`",
                        t,
                    ))
                }
            }
            continue;
        }
        if !data_started {
            data_started = true;
            let missing: Vec<&str> = [
                ("n", n.is_none()),
                ("radius", radius.is_none()),
                ("generator", generator.is_none()),
                ("seed", seed.is_none()),
            ]
            .iter()
            .filter(|m| m.1)
            .map(|m| m.0)
            .collect();
            if !missing.is_empty() {
                return Err(err(
                    path,
                    k,
                    format!(
                        "the header key(s) {} before the positions",
                        missing.join(", ")
                    ),
                    t,
                ));
            }
        }
        let cols: Vec<&str> = t.split_whitespace().collect();
        if cols.len() != 3 {
            return Err(err(path, k, "`x y z` (three numbers, m)", t));
        }
        let want = n.unwrap_or(0);
        if positions.len() == want {
            return Err(err(
                path,
                k,
                format!("no more than n = {want} position lines"),
                t,
            ));
        }
        positions.push(Vector3::new(
            number(path, k, "x (m)", cols[0])?,
            number(path, k, "y (m)", cols[1])?,
            number(path, k, "z (m)", cols[2])?,
        ));
    }
    let (Some(n), Some(radius), Some(generator), Some(seed)) = (n, radius, generator, seed) else {
        return Err(err(
            path,
            last_line + 1,
            "the header keys n, radius, generator and seed",
            "",
        ));
    };
    if positions.len() != n {
        return Err(err(
            path,
            last_line + 1,
            format!("n = {n} position lines (found {})", positions.len()),
            "",
        ));
    }
    Ok(Aggregate {
        positions,
        radius,
        generator,
        seed,
        params,
    })
}

/// `key=value` pairs of an extended-XYZ comment line (values may be double-quoted).
fn xyz_pairs(line: &str) -> Result<Vec<(String, String)>, String> {
    let mut out = vec![];
    let mut chars = line.chars().peekable();
    loop {
        while chars.peek().is_some_and(|c| c.is_whitespace()) {
            chars.next();
        }
        if chars.peek().is_none() {
            return Ok(out);
        }
        let mut key = String::new();
        while let Some(&c) = chars.peek() {
            if c == '=' || c.is_whitespace() {
                break;
            }
            key.push(c);
            chars.next();
        }
        if chars.peek() != Some(&'=') {
            // a bare key is a flag (extended XYZ allows it): value T
            out.push((key, "T".into()));
            continue;
        }
        chars.next();
        let mut value = String::new();
        if chars.peek() == Some(&'"') {
            chars.next();
            loop {
                match chars.next() {
                    Some('"') => break,
                    Some(c) => value.push(c),
                    None => return Err(format!("an unclosed quote in the value of `{key}`")),
                }
            }
        } else {
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() {
                    break;
                }
                value.push(c);
                chars.next();
            }
        }
        out.push((key, value));
    }
}

/// Parse extended XYZ.
pub fn parse_extended_xyz(text: &str, path: &Path) -> Result<Aggregate, AggregateError> {
    let lines: Vec<&str> = text.lines().collect();
    let l1 = lines.first().copied().unwrap_or("").trim();
    let n: usize = l1
        .parse()
        .map_err(|_| err(path, 1, "the number of monomers (an integer)", l1))?;
    let comment = lines.get(1).copied().unwrap_or("");
    let pairs = xyz_pairs(comment).map_err(|m| err(path, 2, m, comment))?;
    let get = |k: &str| {
        pairs
            .iter()
            .find(|(key, _)| key.eq_ignore_ascii_case(k))
            .map(|(_, v)| v.as_str())
    };
    let props = get("Properties").ok_or_else(|| {
        err(
            path,
            2,
            "`Properties=species:S:1:pos:R:3[:radius:R:1]` on the comment line",
            comment,
        )
    })?;
    // columns: name:type:count triples
    let f: Vec<&str> = props.split(':').collect();
    if !f.len().is_multiple_of(3) {
        return Err(err(path, 2, "Properties as name:type:count triples", props));
    }
    let (mut col, mut pos_col, mut rad_col) = (0usize, None, None);
    for t in f.chunks(3) {
        let count: usize = t[2]
            .parse()
            .map_err(|_| err(path, 2, "a column count in Properties", t[2]))?;
        match (t[0].to_ascii_lowercase().as_str(), t[1], count) {
            ("pos", "R", 3) => pos_col = Some(col),
            ("radius", "R", 1) => rad_col = Some(col),
            ("pos", _, _) | ("radius", _, _) => {
                return Err(err(path, 2, "pos:R:3 and radius:R:1 in Properties", props))
            }
            _ => {}
        }
        col += count;
    }
    let pos_col = pos_col.ok_or_else(|| err(path, 2, "a pos:R:3 column in Properties", props))?;
    let key_radius = match get("radius") {
        Some(v) => Some(radius_value(path, 2, v)?),
        None => None,
    };
    if rad_col.is_none() && key_radius.is_none() {
        return Err(err(
            path,
            2,
            "a radius:R:1 column or a radius=<m> key",
            comment,
        ));
    }
    let seed = match get("seed") {
        Some(v) => seed_value(path, 2, v)?,
        None => None,
    };
    let mut positions = Vec::with_capacity(n);
    let mut radius = key_radius;
    for k in 0..n {
        let ln = k + 3;
        let line = lines.get(k + 2).copied().unwrap_or("");
        let c: Vec<&str> = line.split_whitespace().collect();
        if c.len() != col {
            return Err(err(
                path,
                ln,
                format!("{col} columns ({props}) for monomer {} of {n}", k + 1),
                line,
            ));
        }
        positions.push(Vector3::new(
            number(path, ln, "x (m)", c[pos_col])?,
            number(path, ln, "y (m)", c[pos_col + 1])?,
            number(path, ln, "z (m)", c[pos_col + 2])?,
        ));
        if let Some(rc) = rad_col {
            let r = radius_value(path, ln, c[rc])?;
            match radius {
                None => radius = Some(r),
                Some(r0) if (r - r0).abs() <= 1e-12 * r0 => {}
                Some(r0) => {
                    return Err(err(
                        path,
                        ln,
                        format!(
                            "the radius of the other monomers, {r0:e} m (one radius per aggregate)"
                        ),
                        c[rc],
                    ))
                }
            }
        }
    }
    if let Some(extra) = lines.iter().skip(n + 2).position(|l| !l.trim().is_empty()) {
        let ln = n + 3 + extra;
        return Err(err(
            path,
            ln,
            format!("the end of the file after {n} monomers (one frame)"),
            lines[n + 2 + extra],
        ));
    }
    Ok(Aggregate {
        positions,
        radius: radius.unwrap_or(0.0),
        generator: get("generator").unwrap_or("unknown").to_string(),
        seed,
        params: get("params").unwrap_or("").to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Aggregate {
        Aggregate {
            positions: vec![
                Vector3::new(0.0, -0.0, 1.0 / 3.0 * 1e-6),
                Vector3::new(1.1998337349999999e-6, 2.0e-300, -5.5e-7),
            ],
            radius: 6e-7,
            generator: "bpca".into(),
            seed: Some(u64::MAX),
            params: "diameter=5e-5".into(),
        }
    }

    #[test]
    fn both_formats_round_trip_bit_exactly() {
        let a = sample();
        for text in [to_native(&a), to_extended_xyz(&a)] {
            let b = parse(&text, Path::new("mem")).unwrap();
            assert_eq!(a.positions.len(), b.positions.len());
            for (p, q) in a.positions.iter().zip(&b.positions) {
                for k in 0..3 {
                    assert_eq!(p[k].to_bits(), q[k].to_bits());
                }
            }
            assert_eq!(a.radius.to_bits(), b.radius.to_bits());
            assert_eq!(b.seed, a.seed);
            assert_eq!(b.generator, a.generator);
            assert_eq!(b.params, a.params);
        }
    }

    #[test]
    fn errors_name_the_line_and_what_was_expected() {
        let p = Path::new("bad.agg");
        let good = to_native(&sample());
        let msg = |t: &str| parse(t, p).unwrap_err().to_string();
        let m = msg(&good.replace("seed 18446744073709551615", "seed -3"));
        assert!(m.starts_with("bad.agg:5: expected a seed"), "{m}");
        let m = msg(&good.replace("n 2", "n 3"));
        assert!(m.contains("expected n = 3 position lines (found 2)"), "{m}");
        let m = msg(&good.replace("-5.5e-7", "-5.5e-7 1"));
        assert!(m.starts_with("bad.agg:9: expected `x y z`"), "{m}");
        let m = msg(&good.replace("-5.5e-7", "abc"));
        assert!(m.starts_with("bad.agg:9: expected z (m)"), "{m}");
        let m = msg(&good.replace("radius 6e-7\n", ""));
        assert!(m.contains("header key(s) radius"), "{m}");
        let m = msg("hello\n");
        assert!(
            m.starts_with("bad.agg:1: expected `dustmd-aggregate 1`"),
            "{m}"
        );
        let m = msg(&good.replace("dustmd-aggregate 1", "dustmd-aggregate 2"));
        assert!(m.contains("format version 1"), "{m}");

        let x = to_extended_xyz(&sample());
        let m = msg(&x.replacen("2\n", "3\n", 1));
        assert!(m.starts_with("bad.agg:5: expected 5 columns"), "{m}");
        let m = msg(&x.replace("Properties=species:S:1:pos:R:3:radius:R:1", "Foo=1"));
        assert!(m.contains("bad.agg:2: expected `Properties="), "{m}");
        let lines: Vec<&str> = x.lines().collect();
        let changed = format!(
            "{}\n{}\n{}\n{}\n",
            lines[0],
            lines[1],
            lines[2],
            lines[3].replace(" 6e-7", " 7e-7")
        );
        let m = msg(&changed);
        assert!(
            m.contains("bad.agg:4: expected the radius of the other monomers"),
            "{m}"
        );
    }

    #[test]
    fn xyz_reader_takes_columns_in_any_order_and_the_radius_key() {
        let t = "2\nProperties=id:I:1:pos:R:3:species:S:1 radius=5e-7 seed=none\n\
                 1 0 0 0 Si\n2 1e-6 0 0 Si\n";
        let a = parse(t, Path::new("o.xyz")).unwrap();
        assert_eq!(a.radius, 5e-7);
        assert_eq!(a.positions[1].x, 1e-6);
        assert_eq!(a.seed, None);
        assert_eq!(a.generator, "unknown");
    }
}
