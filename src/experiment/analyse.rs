//! `dustmd analyse`: outcome, fragments, e and e_v of a two-body collision from a LAMMPS text
//! dump (what `lmp` writes for a deck of `dustmd decks`, or `collide --dump-format
//! lammps-dump`), measured as `collide` measures them (physics.md §9).
//!
//! - Bodies: atom type 1 = projectile (body 0), type 2 = target (body 1); no other types.
//! - Masses and moments of inertia of solid spheres from the radius (the dump's `radius` or
//!   `diameter` column, else [`AnalyseOptions::radius`]) and the material's density, as the
//!   engine sets them ([`crate::engine::system::System::new`]).
//! - Fragments: connected components of the pairs closer than r_i + r_j + the JKR break
//!   distance of the pair (δ_po for `Detach::Force`, LAMMPS `jkr`; δ_c for displacement) in
//!   the analysed frame (default: the last). `collide` follows its live contacts instead; the
//!   two agree except for a pair broken earlier that drifted back inside the break distance
//!   without touching. Classified with the default thresholds ([`fragments::classify`]).
//! - v_in: the relative centre-of-mass speed of the two bodies in the FIRST frame, or
//!   [`AnalyseOptions::velocity`]; T_rot,before: the rotational energy of both bodies in the
//!   first frame (0 when the dump has one frame). Reduced mass μ = m_a (M − m_a)/M, as
//!   `collide`. e, e_v, v_eff from the two largest fragments of a bounce
//!   ([`fragments::restitution`]; Schräpler et al. 2012, Eqs. 1–2).
//! - Units: SI (`units si`), or micrometres with `LengthUnit::Micrometre` (dustmd's
//!   `--length-unit um`: velocities m/s, angular velocities rad/s), or the dump's
//!   `ITEM: UNITS micro` (µm, µm/µs = m/s, rad/µs). A radius outside 1 nm – 1 cm in metres is
//!   refused (a micrometre dump read as metres).

use crate::contact::{Detach, Jkr};
use crate::engine::system::Particles;
use crate::fragments::{self, OutcomeThresholds};
use crate::material::{Material, PairProperties};
use crate::output::dump::LengthUnit;
use crate::output::lammps_dump::{DumpError, DumpFrame, DumpReader};
use nalgebra::{UnitQuaternion, Vector3};
use serde::Serialize;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Errors of `analyse`: the file and what is valid.
#[derive(Debug, Error)]
pub enum AnalyseError {
    #[error(transparent)]
    Dump(#[from] DumpError),
    #[error("{path}: {message} (valid: {valid})")]
    Invalid {
        path: PathBuf,
        message: String,
        valid: String,
    },
    #[error("`{name}`: {message} (valid: {valid})")]
    Option {
        name: &'static str,
        message: String,
        valid: &'static str,
    },
}

/// What to analyse and how.
#[derive(Debug, Clone)]
pub struct AnalyseOptions {
    /// Material: density for the masses, γ and moduli for the break distance.
    pub material: Material,
    /// JKR break rule of the contact criterion.
    pub detach: Detach,
    /// Monomer radius (m) for dumps without a `radius`/`diameter` column.
    pub radius: Option<f64>,
    /// Impact speed v_in (m/s); `None`: from the first frame.
    pub velocity: Option<f64>,
    /// Frame to analyse (0-based); `None`: the last.
    pub frame: Option<usize>,
    /// Unit of the dump's lengths when it has no `ITEM: UNITS`.
    pub length_unit: LengthUnit,
    pub thresholds: OutcomeThresholds,
}

impl Default for AnalyseOptions {
    fn default() -> Self {
        AnalyseOptions {
            material: Material::SILICA,
            detach: Detach::Force,
            radius: None,
            velocity: None,
            frame: None,
            length_unit: LengthUnit::Metre,
            thresholds: OutcomeThresholds::default(),
        }
    }
}

/// Result of `analyse` (SI units).
#[derive(Debug, Clone, Serialize)]
pub struct AnalyseResult {
    pub file: PathBuf,
    /// Analysed frame: 0-based index, its timestep, its time (s) when the dump has one.
    pub frame: usize,
    pub frames_read: usize,
    pub timestep: u64,
    pub time: Option<f64>,
    pub outcome: String,
    /// Fragment sizes, largest first.
    pub fragment_sizes: Vec<usize>,
    pub largest_below_half_projectile: bool,
    pub n_projectile: usize,
    pub n_target: usize,
    /// Impact speed (m/s) and where it came from: "first frame" or "--velocity".
    pub v_in: f64,
    pub v_in_source: String,
    /// Relative centre-of-mass speed of the bodies in the first frame (m/s); `None` for a
    /// one-frame dump.
    pub v_in_first_frame: Option<f64>,
    /// Impact parameter of the first frame's centres of mass (m); `None` for a one-frame dump.
    pub impact_parameter: Option<f64>,
    /// Rotational energy of both bodies in the first frame (J; 0 for a one-frame dump).
    pub rotational_energy_before: f64,
    /// The two largest fragments move apart (their centres' distance grows); `false` for an
    /// approach or a frame before the collision is over; `None` for one fragment.
    pub separating: Option<bool>,
    /// e (with rotation), e_v, v_eff: bounces only, NaN (JSON null) otherwise.
    pub e: f64,
    pub e_v: f64,
    pub v_eff: f64,
    /// Contact criterion: d < r_i + r_j + this (largest over the pairs, m), and its rule.
    pub break_distance: f64,
    pub detach: String,
    /// Monomer radius source: "dump" or "--radius" / "material".
    pub radius_source: String,
    /// Length unit the dump was read in ("m", "um", or the `ITEM: UNITS` style).
    pub units: String,
}

fn invalid(path: &Path, message: impl Into<String>, valid: impl Into<String>) -> AnalyseError {
    AnalyseError::Invalid {
        path: path.to_path_buf(),
        message: message.into(),
        valid: valid.into(),
    }
}

/// Scale factors to SI (length, angular velocity, time) from the dump's units.
fn scales(
    path: &Path,
    units: Option<&str>,
    unit: LengthUnit,
) -> Result<(f64, f64, f64, String), AnalyseError> {
    match units {
        None => Ok((1.0 / unit.per_metre(), 1.0, 1.0, unit.name().to_string())),
        Some(u) if unit != LengthUnit::Metre => Err(invalid(
            path,
            format!(
                "the dump declares `ITEM: UNITS {u}` and --length-unit {} was given",
                unit.name()
            ),
            "--length-unit only for dumps without ITEM: UNITS",
        )),
        Some("si") => Ok((1.0, 1.0, 1.0, "si".into())),
        Some("micro") => Ok((1e-6, 1e6, 1e-6, "micro".into())),
        Some(u) => Err(invalid(
            path,
            format!("`ITEM: UNITS {u}`"),
            "units si or micro (the decks of `dustmd decks` use si)",
        )),
    }
}

/// Particles of a frame in SI (sorted by id), bodies from the types.
fn particles(
    path: &Path,
    f: &DumpFrame,
    (ls, ws): (f64, f64),
    o: &AnalyseOptions,
) -> Result<(Particles, String), AnalyseError> {
    let n = f.ids.len();
    if n == 0 {
        return Err(invalid(
            path,
            format!("frame {} has no atoms", f.index),
            "a two-body collision",
        ));
    }
    let mut body = Vec::with_capacity(n);
    for (k, &t) in f.types.iter().enumerate() {
        if t > 2 {
            return Err(invalid(
                path,
                format!("atom {} has type {t} (frame of line {})", f.ids[k], f.line),
                "types 1 (projectile) and 2 (target): one type per body",
            ));
        }
        body.push(t - 1);
    }
    let (radius, source): (Vec<f64>, String) = match (&f.radius, o.radius) {
        (Some(_), Some(_)) => {
            return Err(AnalyseError::Option {
                name: "--radius",
                message: "the dump has a radius (or diameter) column".into(),
                valid: "only for dumps without one",
            })
        }
        (Some(r), None) => (r.iter().map(|x| x * ls).collect(), "dump".into()),
        (None, Some(r)) => (vec![r; n], "--radius".into()),
        (None, None) => (vec![o.material.radius; n], "material".into()),
    };
    for (k, &r) in radius.iter().enumerate() {
        if !(1e-9..=1e-2).contains(&r) {
            return Err(invalid(
                path,
                format!("atom {} has radius {r:e} m", f.ids[k]),
                "1e-9 to 1e-2 m (dust monomers; a dump in micrometres needs --length-unit um)",
            ));
        }
    }
    let m = &o.material;
    let p = Particles {
        position: f.position.iter().map(|x| x * ls).collect(),
        velocity: f.velocity.clone(),
        omega: f.omega.iter().map(|w| w * ws).collect(),
        orientation: vec![UnitQuaternion::identity(); n],
        force: vec![Vector3::zeros(); n],
        torque: vec![Vector3::zeros(); n],
        mass: radius.iter().map(|&r| m.mass_of(r)).collect(),
        inertia: radius.iter().map(|&r| m.inertia_of(r)).collect(),
        radius,
        kind: vec![0; n],
        body,
        prescribed: vec![false; n],
    };
    Ok((p, source))
}

/// JKR break distance of a pair of monomers of radii `ri`, `rj` (m), as the engine's pair
/// parameters compute it.
fn break_distance(m: &Material, ri: f64, rj: f64, detach: Detach) -> f64 {
    let props = PairProperties::mix(m, ri, m, rj);
    Jkr::new(
        props.surface_energy,
        props.reduced_radius,
        props.effective_modulus,
    )
    .break_distance(detach)
}

/// Fragment labels: components of the pairs with d < r_i + r_j + break distance; returns the
/// labels and the largest break distance.
fn labels(p: &Particles, m: &Material, detach: Detach) -> (Vec<usize>, f64) {
    let mut radii: Vec<f64> = p.radius.clone();
    radii.sort_by(f64::total_cmp);
    radii.dedup();
    let r_max = *radii.last().unwrap_or(&0.0);
    let brk_max = break_distance(m, r_max, r_max, detach);
    let mut cache = std::collections::HashMap::new();
    let cand = crate::aggregate::grid::pairs_within(&p.position, 2.0 * r_max + brk_max);
    let mut worst: f64 = 0.0;
    let edges: Vec<(usize, usize)> = cand
        .into_iter()
        .filter_map(|(i, j)| {
            let (i, j) = (i as usize, j as usize);
            let (ri, rj) = (p.radius[i], p.radius[j]);
            let b = *cache
                .entry((
                    ri.to_bits().min(rj.to_bits()),
                    ri.to_bits().max(rj.to_bits()),
                ))
                .or_insert_with(|| break_distance(m, ri, rj, detach));
            worst = worst.max(b);
            ((p.position[i] - p.position[j]).norm() < ri + rj + b).then_some((i, j))
        })
        .collect();
    (
        fragments::components(p.len(), edges.into_iter()),
        worst.max(brk_max),
    )
}

/// Read the dump and measure the collision.
pub fn analyse(path: &Path, o: &AnalyseOptions) -> Result<AnalyseResult, AnalyseError> {
    let m = &o.material;
    if let Err((field, valid)) = m.validate() {
        let name = match field {
            "density" => "--density",
            "surface_energy" => "--surface-energy",
            _ => "--material",
        };
        return Err(AnalyseError::Option {
            name,
            message: format!("material {field} out of range"),
            valid,
        });
    }
    if m.surface_energy <= 0.0 {
        return Err(AnalyseError::Option {
            name: "--surface-energy",
            message: format!("{} J/m^2", m.surface_energy),
            valid: "> 0 J/m^2 (the JKR break distance of the contact criterion)",
        });
    }
    if let Some(v) = o.velocity {
        if !(v.is_finite() && v > 0.0) {
            return Err(AnalyseError::Option {
                name: "--velocity",
                message: format!("{v} m/s"),
                valid: "> 0 m/s",
            });
        }
    }
    if let Some(r) = o.radius {
        if !(r.is_finite() && r > 0.0) {
            return Err(AnalyseError::Option {
                name: "--radius",
                message: format!("{r} m"),
                valid: "> 0 m",
            });
        }
    }
    let mut reader = DumpReader::open(path)?;
    let first = reader.next_frame()?.ok_or_else(|| {
        invalid(
            path,
            "no frame (empty file)",
            "a LAMMPS text dump (ITEM: TIMESTEP ...)",
        )
    })?;
    let mut last: Option<DumpFrame> = None;
    let mut read = 1;
    if o.frame != Some(0) {
        while let Some(f) = reader.next_frame()? {
            read += 1;
            let stop = Some(f.index) == o.frame;
            last = Some(f);
            if stop {
                break;
            }
        }
    }
    if let Some(k) = o.frame {
        let got = last.as_ref().map_or(0, |f| f.index);
        if k != got {
            return Err(AnalyseError::Option {
                name: "--frame",
                message: format!("{k}, the dump has {read} frames"),
                valid: "0 to frames - 1 (default: the last)",
            });
        }
    }
    let (ls, ws, ts, units) = scales(path, reader.units.as_deref(), o.length_unit)?;
    let (p0, radius_source) = particles(path, &first, (ls, ws), o)?;
    let (p, frame) = match &last {
        Some(f) => {
            if f.ids != first.ids || f.types != first.types {
                return Err(invalid(
                    path,
                    format!(
                        "the frame of line {} has other atoms (ids or types) than the first frame",
                        f.line
                    ),
                    "the same atoms in every frame",
                ));
            }
            (particles(path, f, (ls, ws), o)?.0, f)
        }
        None => (p0.clone(), &first),
    };
    let n = p.len();
    let n_a = p.body.iter().filter(|&&b| b == 0).count();
    if n_a == 0 || n_a == n {
        return Err(invalid(
            path,
            format!("{n_a} atoms of type 1 and {} of type 2", n - n_a),
            "both bodies present: type 1 (projectile) and type 2 (target)",
        ));
    }
    let members = |b: u32| -> Vec<usize> { (0..n).filter(|&k| p.body[k] == b).collect() };
    let (in_a, in_b) = (members(0), members(1));
    // the first frame: impact speed, impact parameter, rotation before
    // (a one-frame dump is a final state: its own CM speeds are not the impact's, unless the
    // first frame was asked for)
    let (v_first, b_first, t_rot) = if last.is_some() || o.frame == Some(0) {
        let a = fragments::fragment(&p0, &in_a);
        let b = fragments::fragment(&p0, &in_b);
        let dv = a.velocity - b.velocity;
        let dx = b.com - a.com;
        let speed = dv.norm();
        let bpar = if speed > 0.0 {
            dx.cross(&dv).norm() / speed
        } else {
            f64::NAN
        };
        (
            Some(speed),
            Some(bpar),
            a.rotational_energy + b.rotational_energy,
        )
    } else {
        (None, None, 0.0)
    };
    let (v_in, source) = match (o.velocity, v_first) {
        (Some(v), _) => (v, "--velocity"),
        (None, Some(v)) if v > 0.0 => (v, "first frame"),
        (None, Some(_)) => {
            return Err(invalid(
                path,
                "the bodies do not move relative to each other in the first frame",
                "a collision, or give --velocity",
            ))
        }
        (None, None) => return Err(AnalyseError::Option {
            name: "--velocity",
            message: "the dump has one frame, so the impact speed is unknown".into(),
            valid:
                "the impact speed v_in in m/s (or a dump that starts at the impact's initial state)",
        }),
    };
    let (lab, brk) = labels(&p, m, o.detach);
    let c = fragments::classify(&lab, &p.body, &o.thresholds);
    let separating = (c.sizes.len() >= 2).then(|| {
        let f0: Vec<usize> = (0..n).filter(|&k| lab[k] == 0).collect();
        let f1: Vec<usize> = (0..n).filter(|&k| lab[k] == 1).collect();
        let a = fragments::fragment(&p, &f0);
        let b = fragments::fragment(&p, &f1);
        (a.com - b.com).dot(&(a.velocity - b.velocity)) > 0.0
    });
    let (mut e_v, mut e, mut v_eff) = (f64::NAN, f64::NAN, f64::NAN);
    if c.outcome == fragments::Outcome::Bounce {
        // as `collide`: μ = m_a (M − m_a)/M
        let m_total: f64 = p.mass.iter().sum();
        let m_a: f64 = in_a.iter().map(|&k| p.mass[k]).sum();
        let mu = m_a * (m_total - m_a) / m_total;
        let f0: Vec<usize> = (0..n).filter(|&k| lab[k] == 0).collect();
        let f1: Vec<usize> = (0..n).filter(|&k| lab[k] == 1).collect();
        let a = fragments::fragment(&p, &f0);
        let b = fragments::fragment(&p, &f1);
        let r = fragments::restitution(&a, &b, v_in, t_rot, mu);
        (e_v, e, v_eff) = (r.e_v, r.e, r.v_eff);
    }
    Ok(AnalyseResult {
        file: path.to_path_buf(),
        frame: frame.index,
        frames_read: read,
        timestep: frame.timestep,
        time: frame.time.map(|t| t * ts),
        outcome: c.outcome.name().to_string(),
        fragment_sizes: c.sizes,
        largest_below_half_projectile: c.largest_below_half_projectile,
        n_projectile: n_a,
        n_target: n - n_a,
        v_in,
        v_in_source: source.to_string(),
        v_in_first_frame: v_first,
        impact_parameter: b_first,
        rotational_energy_before: t_rot,
        separating,
        e,
        e_v,
        v_eff,
        break_distance: brk,
        detach: o.detach.name().to_string(),
        radius_source,
        units,
    })
}

/// The text report of [`analyse`].
pub fn report_text(r: &AnalyseResult) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "dump               {} (frame {} of {} read, timestep {}{})",
        r.file.display(),
        r.frame,
        r.frames_read,
        r.timestep,
        r.time
            .map_or(String::new(), |t| format!(", time {t:.4e} s"))
    );
    let _ = writeln!(
        s,
        "outcome            {}{}",
        r.outcome,
        if r.separating == Some(false) {
            " (the two largest fragments are not moving apart: the collision may not be over)"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "bodies             {} + {} monomers, fragments {:?}",
        r.n_projectile,
        r.n_target,
        &r.fragment_sizes[..r.fragment_sizes.len().min(5)]
    );
    let _ = writeln!(
        s,
        "v_in               {:.6e} m/s ({})",
        r.v_in, r.v_in_source
    );
    if let Some(b) = r.impact_parameter {
        let _ = writeln!(s, "impact parameter   {b:.3e} m (first frame)");
    }
    let _ = writeln!(s, "e (with rotation)  {:.5}", r.e);
    let _ = writeln!(s, "e_v                {:.5}", r.e_v);
    let _ = writeln!(
        s,
        "contact criterion  d < r_i + r_j + {:.4e} m (JKR {}), radius from {}, units {}",
        r.break_distance, r.detach, r.radius_source, r.units
    );
    s
}
