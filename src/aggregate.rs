//! Dust aggregates: generators, structural measures and rigid-body helpers (physics.md §9).
//! SI units (m).
//!
//! Generators ([`generate`]), all seeded and reproducible (same seed → same bits, see
//! [`rng`]); every output is connected (contact = centre distance < 2r) and centred on its
//! centre of mass:
//! - [`Kind::Lattice`]: close-packed lattice (hcp or fcc) with spacing `d = 2r − δ0`, each site
//!   kept with probability p (φ ≈ 0.7405 p), cut to a sphere, largest connected component.
//! - [`Kind::Bpca`]: ballistic particle–cluster aggregation, random impact parameter over the
//!   projected disc from a random direction.
//! - [`Kind::Bam1`], [`Kind::Bam2`]: BPCA with one or two migrations so that each newcomer
//!   touches 2 or 3 monomers (Shen, Draine & Johnson 2008, ApJ 689, 260).
//! - [`Kind::Bcca`]: ballistic cluster–cluster aggregation of equal clusters, N = 2^k.
//!
//! **Placement.** New contacts are made at centre distance `d = 2r − δ0`, the JKR equilibrium
//! overlap δ0 = a0²/(3R) of the material ([`Geometry::equilibrium`]; 1.663e-10 m for silica),
//! not at exact touching: touching pairs (overlap 0) would not count as contacts (a contact
//! needs overlap > 0, physics.md §2) and would start with the snap-in force instead of in
//! equilibrium. No pair of an output is closer than d (overlap deeper than δ0), up to a
//! relative round-off of 1e-10 of d (checked by [`generate`]).
//!
//! Measures: [`measure::measure`] ([`Structure`]). Rigid-body helpers: [`rigid`].

pub mod ballistic;
pub mod grid;
pub mod lattice;
pub mod measure;
pub mod rigid;
pub mod rng;

pub use measure::{measure as measure_positions, Structure, INNER_FRACTION};
pub use rng::SeededRng;

use crate::contact::{ContactModel, Jkr, ResolvedModel};
use crate::material::{Material, PairProperties};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use std::path::PathBuf;
use thiserror::Error;

/// Largest aggregate a generator makes (memory guard).
pub const MAX_MONOMERS: usize = 5_000_000;

/// Errors of the aggregate generators and file formats.
#[derive(Debug, Error)]
pub enum AggregateError {
    /// A generator parameter is invalid.
    #[error("`{name}`: {message} (valid: {valid})")]
    Parameter {
        name: String,
        message: String,
        valid: String,
    },
    /// A generator failed (impossible geometry, or a broken invariant).
    #[error("{generator}: {message}")]
    Generation {
        generator: &'static str,
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A file parses but its monomers do not form one body of the stated radius.
    #[error("{path}: {message} (valid: {valid})")]
    Geometry {
        path: PathBuf,
        message: String,
        valid: String,
    },
    /// A file does not have the expected content.
    #[error("{path}:{line}: expected {expected}, found {found}")]
    Parse {
        path: PathBuf,
        line: usize,
        expected: String,
        found: String,
    },
}

impl AggregateError {
    fn param(name: &str, message: impl Into<String>, valid: impl Into<String>) -> Self {
        AggregateError::Parameter {
            name: name.into(),
            message: message.into(),
            valid: valid.into(),
        }
    }
}

impl From<AggregateError> for crate::Error {
    fn from(e: AggregateError) -> Self {
        match e {
            AggregateError::Parameter {
                name,
                message,
                valid,
            } => crate::Error::Parameter {
                name,
                message,
                valid,
            },
            AggregateError::Io { path, source } => crate::Error::Io { path, source },
            AggregateError::Parse {
                path,
                line,
                expected,
                found,
            } => crate::Error::Output {
                path,
                message: format!("line {line}: expected {expected}, found {found}"),
            },
            AggregateError::Geometry {
                path,
                message,
                valid,
            } => crate::Error::Output {
                path,
                message: format!("{message} (valid: {valid})"),
            },
            other @ AggregateError::Generation { .. } => {
                crate::Error::InitialState(other.to_string())
            }
        }
    }
}

/// Monomer radius and the centre distance at which generators place new contacts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Monomer radius r (m).
    pub radius: f64,
    /// Centre distance of a new contact d (m), 0 < d ≤ 2r.
    pub contact_distance: f64,
}

impl Geometry {
    /// Contacts at the JKR equilibrium overlap of two monomers of `material`:
    /// `d = 2r − δ0`, `δ0 = a0²/(3R)` (physics.md §2).
    pub fn equilibrium(material: &Material) -> Self {
        let p = PairProperties::same(material);
        let jkr = Jkr::new(p.surface_energy, p.reduced_radius, p.effective_modulus);
        Geometry {
            radius: material.radius,
            contact_distance: 2.0 * material.radius - jkr.equilibrium_overlap,
        }
    }

    /// Contacts at the force-free overlap of a contact model's normal law for monomers of
    /// `material` ([`ResolvedModel::equilibrium_overlap`]: JKR δ0, the same bits as
    /// [`Geometry::equilibrium`]; Hertz + sjkr δ_eq). Refused when the law has no force-free
    /// contact (Hertz without cohesion, Thornton–Ning).
    pub fn at_rest(material: &Material, model: &ContactModel) -> Result<Self, AggregateError> {
        let resolved = ResolvedModel::single(*material, *model);
        let overlap = resolved.equilibrium_overlap(0).ok_or_else(|| {
            AggregateError::param(
                "model.normal",
                format!(
                    "`{}` has no force-free resting contact to build an aggregate on",
                    model.normal.kind()
                ),
                "an adhesive law: jkr, or hertz with cohesion = \"sjkr\" | \"sjkr2\"",
            )
        })?;
        let g = Geometry {
            radius: material.radius,
            contact_distance: 2.0 * material.radius - overlap,
        };
        g.validate()?;
        Ok(g)
    }

    /// The overlap of a new contact, `2r − d` (m).
    pub fn overlap(&self) -> f64 {
        2.0 * self.radius - self.contact_distance
    }

    fn validate(&self) -> Result<(), AggregateError> {
        let r = self.radius;
        if !(r.is_finite() && r > 0.0) {
            return Err(AggregateError::param("radius", format!("{r:e} m"), "> 0 m"));
        }
        let d = self.contact_distance;
        // d = 2r would make new contacts at overlap 0, which are no contacts at all
        if !(d.is_finite() && d > r && d < 2.0 * r) {
            return Err(AggregateError::param(
                "contact_distance",
                format!("{d:e} m for r = {r:e} m"),
                "r < d < 2r (overlap 2r − d > 0)",
            ));
        }
        Ok(())
    }
}

/// Close packing of the lattice generator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Packing {
    /// Hexagonal close packing (ABAB stacking).
    Hcp,
    /// Face-centred cubic (ABC stacking).
    Fcc,
}

impl Packing {
    /// Name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Packing::Hcp => "hcp",
            Packing::Fcc => "fcc",
        }
    }
}

/// Which generator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Kind {
    /// Close-packed lattice; `filling` φ sets the keep probability p = φ/φ_lattice
    /// (φ_lattice = π/(3√2)·(2r/d)³ ≈ 0.7408 at d = 2r − δ0), `None` = full lattice (p = 1).
    Lattice {
        packing: Packing,
        filling: Option<f64>,
    },
    /// Ballistic particle–cluster aggregation.
    Bpca,
    /// Ballistic cluster–cluster aggregation (N = 2^k).
    Bcca,
    /// Ballistic aggregation with one migration (2 contacts per newcomer).
    Bam1,
    /// Ballistic aggregation with two migrations (3 contacts per newcomer).
    Bam2,
}

impl Kind {
    /// Name used on the command line and in files.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Lattice { .. } => "lattice",
            Kind::Bpca => "bpca",
            Kind::Bcca => "bcca",
            Kind::Bam1 => "bam1",
            Kind::Bam2 => "bam2",
        }
    }
}

/// How big.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Size {
    /// Number of monomers (lattice: grown to ≈ N, see [`lattice`]).
    Monomers(usize),
    /// Outer diameter (m): lattice: every monomer inside the sphere of diameter D;
    /// BPCA/BAM: grown until `2(max|x − x_cm| + r) ≥ D`. Not for BCCA.
    Diameter(f64),
}

/// A generator run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spec {
    pub kind: Kind,
    pub size: Size,
    pub seed: u64,
    pub geometry: Geometry,
}

/// An aggregate of equal monomers.
#[derive(Debug, Clone, PartialEq)]
pub struct Aggregate {
    /// Monomer centres (m).
    pub positions: Vec<Vector3<f64>>,
    /// Monomer radius r (m).
    pub radius: f64,
    /// Generator name (`lattice`, `bpca`, `bcca`, `bam1`, `bam2`, or what a file said).
    pub generator: String,
    /// Seed of the generator, if known.
    pub seed: Option<u64>,
    /// Generator parameters, `key=value` separated by spaces (informative).
    pub params: String,
}

impl Aggregate {
    /// Number of monomers.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Structural measures.
    pub fn measure(&self) -> Structure {
        measure::measure(&self.positions, self.radius)
    }

    /// Centre of mass (m).
    pub fn centre_of_mass(&self) -> Vector3<f64> {
        rigid::centre_of_mass(&self.positions)
    }

    /// Inertia tensor about the centre of mass (kg m²) for monomers of density `density`
    /// (kg/m³).
    pub fn inertia_tensor(&self, density: f64) -> Matrix3<f64> {
        let m = 4.0 / 3.0 * std::f64::consts::PI * self.radius.powi(3) * density;
        rigid::inertia_tensor(&self.positions, m, self.radius)
    }

    /// Rotate by `q` about the centre of mass.
    pub fn rotate(&mut self, q: &UnitQuaternion<f64>) {
        rigid::rotate_about_com(&mut self.positions, q);
    }

    /// Rotate about the centre of mass by a uniformly random rotation drawn from `seed`.
    pub fn rotate_random(&mut self, seed: u64) -> UnitQuaternion<f64> {
        let q = SeededRng::new(seed).rotation();
        self.rotate(&q);
        q
    }

    /// Translate by `shift` (m).
    pub fn translate(&mut self, shift: &Vector3<f64>) {
        rigid::translate(&mut self.positions, shift);
    }
}

/// Keep probability of the lattice generator for a target filling φ (see [`Kind::Lattice`]).
pub fn keep_probability(filling: Option<f64>, geometry: &Geometry) -> Result<f64, AggregateError> {
    let full = lattice::lattice_filling(geometry.radius, geometry.contact_distance);
    match filling {
        None => Ok(1.0),
        Some(phi) if phi.is_finite() && phi > 0.0 && phi <= full => Ok(phi / full),
        Some(phi) => Err(AggregateError::param(
            "filling",
            format!("{phi} is out of range"),
            format!("0 < filling <= {full:.6} (the full lattice at spacing 2r - delta0)"),
        )),
    }
}

/// Run a generator. The output is connected, centred on its centre of mass and has no overlap
/// deeper than `geometry.overlap()` (beyond a relative round-off of 1e-10 of d); a violated
/// invariant is an error, not a panic.
pub fn generate(spec: &Spec) -> Result<Aggregate, AggregateError> {
    let g = spec.geometry;
    g.validate()?;
    let (r, d) = (g.radius, g.contact_distance);
    let mut rng = SeededRng::new(spec.seed);
    let valid_n = format!("1 <= N <= {MAX_MONOMERS}");
    let check_n = |n: usize| -> Result<usize, AggregateError> {
        if n == 0 || n > MAX_MONOMERS {
            Err(AggregateError::param(
                "monomers",
                format!("{n}"),
                valid_n.clone(),
            ))
        } else {
            Ok(n)
        }
    };
    let check_d = |dia: f64| -> Result<f64, AggregateError> {
        if dia.is_finite() && dia >= 2.0 * r && dia <= 1e4 * r {
            Ok(dia)
        } else {
            Err(AggregateError::param(
                "diameter",
                format!("{dia:e} m is out of range"),
                format!("2r = {:e} m <= D <= 1e4 r", 2.0 * r),
            ))
        }
    };
    let mut params = String::new();
    let mut positions = match spec.kind {
        Kind::Lattice { packing, filling } => {
            let p = keep_probability(filling, &g)?;
            params = format!("packing={} keep_probability={p}", packing.name());
            let target = match spec.size {
                Size::Monomers(n) => lattice::Target::Monomers(check_n(n)?),
                Size::Diameter(dia) => {
                    let dia = check_d(dia)?;
                    params.push_str(&format!(" diameter={dia:e}"));
                    lattice::Target::Cut(0.5 * dia - r)
                }
            };
            lattice::grow(packing, r, d, p, target, &mut rng)?
        }
        Kind::Bpca | Kind::Bam1 | Kind::Bam2 => {
            let mig = match spec.kind {
                Kind::Bpca => 0,
                Kind::Bam1 => 1,
                _ => 2,
            };
            match spec.size {
                Size::Monomers(n) => {
                    ballistic::particle_cluster(check_n(n)?, mig, r, d, &mut rng, |_| false)?
                }
                Size::Diameter(dia) => {
                    let dia = check_d(dia)?;
                    params = format!("diameter={dia:e}");
                    let mut sum = Vector3::zeros();
                    let mut counted = 0;
                    let mut reach = 0.0f64;
                    let stop = |pos: &[Vector3<f64>]| {
                        for x in &pos[counted..] {
                            sum += x;
                            reach = reach.max(x.norm());
                        }
                        counted = pos.len();
                        let com = sum / counted as f64;
                        // outer radius about the com is at most reach + |com|: check exactly
                        // only then
                        2.0 * (reach + com.norm() + r) >= dia
                            && 2.0 * (pos.iter().map(|x| (x - com).norm()).fold(0.0, f64::max) + r)
                                >= dia
                    };
                    ballistic::particle_cluster(MAX_MONOMERS, mig, r, d, &mut rng, stop)?
                }
            }
        }
        Kind::Bcca => {
            let n = match spec.size {
                Size::Monomers(n) => check_n(n)?,
                Size::Diameter(_) => {
                    return Err(AggregateError::param(
                        "diameter",
                        "BCCA sizes are powers of two",
                        "--monomers N with N = 2^k",
                    ))
                }
            };
            if !n.is_power_of_two() {
                let lo = 1usize << (usize::BITS - 1 - n.leading_zeros());
                return Err(AggregateError::param(
                    "monomers",
                    format!("{n} is not a power of two"),
                    format!("N = 2^k, e.g. {lo} or {}", 2 * lo),
                ));
            }
            ballistic::cluster_cluster(n, d, &mut rng)?
        }
    };
    rigid::centre(&mut positions);
    let agg = Aggregate {
        positions,
        radius: r,
        generator: spec.kind.name().to_string(),
        seed: Some(spec.seed),
        params,
    };
    check_invariants(&agg, &g)?;
    Ok(agg)
}

/// Check that an aggregate is connected and has no overlap deeper than `geometry.overlap()`
/// (relative round-off 1e-10 of d allowed).
pub fn check_invariants(agg: &Aggregate, geometry: &Geometry) -> Result<(), AggregateError> {
    let s = agg.measure();
    let gen: &'static str = match agg.generator.as_str() {
        "lattice" => "lattice",
        "bpca" => "bpca",
        "bcca" => "bcca",
        "bam1" => "bam1",
        "bam2" => "bam2",
        _ => "aggregate",
    };
    if s.n > 0 && s.components != 1 {
        return Err(AggregateError::Generation {
            generator: gen,
            message: format!("{} connected components (expected 1)", s.components),
        });
    }
    let limit = geometry.overlap() + ballistic::TOL * geometry.contact_distance;
    if s.max_overlap > limit {
        return Err(AggregateError::Generation {
            generator: gen,
            message: format!(
                "overlap {:e} m deeper than the contact overlap {:e} m",
                s.max_overlap,
                geometry.overlap()
            ),
        });
    }
    Ok(())
}
