//! `dustmd generate`: run a generator, write the file, report the measures (the `--json`
//! output is stable; the README lists its keys).

use crate::aggregate::{
    generate, keep_probability, measure::INNER_FRACTION, Aggregate, AggregateError, Kind, Spec,
};
use crate::output::aggregate_io::{self, Format};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `dustmd generate` reports. SI units.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// Generator name.
    pub generator: String,
    /// Seed.
    pub seed: u64,
    /// File written.
    pub file: PathBuf,
    /// `dustmd` or `extxyz`.
    pub format: &'static str,
    /// Number of monomers N.
    pub n: usize,
    /// Monomer radius r (m).
    pub radius: f64,
    /// Overlap of a new contact, 2r − d = δ0 (m).
    pub contact_overlap: f64,
    /// φ = N (r/r_c)³, r_c = sqrt(5/3) r_g.
    pub phi_gyration: f64,
    /// φ inside the sphere of radius `inner_fraction`·r_c about the centre of mass.
    pub phi_inner: f64,
    /// Coordination number 2·contacts/N (contact: centre distance < 2r).
    pub coordination: f64,
    /// r_g (m).
    pub radius_of_gyration: f64,
    /// r_c = sqrt(5/3) r_g (m).
    pub characteristic_radius: f64,
    /// Radius of the inner sphere (m).
    pub inner_radius: f64,
    /// Inner sphere radius / r_c.
    pub inner_fraction: f64,
    /// Largest centre distance from the centre of mass (m).
    pub outer_radius: f64,
    /// Number of contacts.
    pub contacts: usize,
    /// Connected components (1).
    pub components: usize,
    /// Deepest overlap (m).
    pub max_overlap: f64,
    /// Lattice: `hcp` or `fcc`; null otherwise.
    pub packing: Option<&'static str>,
    /// Lattice: the target filling given; null otherwise.
    pub filling_target: Option<f64>,
    /// Lattice: site keep probability p; null otherwise.
    pub keep_probability: Option<f64>,
    /// Generation time (s), without measuring and writing.
    pub wall_time_s: f64,
}

impl Report {
    /// Human-readable summary.
    pub fn text(&self) -> String {
        let mut s = String::new();
        let mut line = |k: &str, v: String| s.push_str(&format!("{k:<20}{v}\n"));
        line(
            "generator",
            format!("{} (seed {})", self.generator, self.seed),
        );
        if let (Some(pk), Some(p)) = (self.packing, self.keep_probability) {
            line(
                "lattice",
                format!(
                    "{pk}, keep probability {p:.6}{}",
                    self.filling_target
                        .map_or(String::new(), |f| format!(" (target filling {f})"))
                ),
            );
        }
        line(
            "monomers",
            format!(
                "{}  (r = {:e} m, contacts at overlap {:.4e} m)",
                self.n, self.radius, self.contact_overlap
            ),
        );
        line(
            "filling (gyration)",
            format!(
                "{:.4}  (r_g = {:.4e} m, r_c = {:.4e} m)",
                self.phi_gyration, self.radius_of_gyration, self.characteristic_radius
            ),
        );
        line(
            "filling (inner)",
            format!(
                "{:.4}  (sphere of {:.4e} m = {} r_c about the centre of mass)",
                self.phi_inner, self.inner_radius, self.inner_fraction
            ),
        );
        line(
            "coordination",
            format!(
                "{:.4}  ({} contacts, {} component(s))",
                self.coordination, self.contacts, self.components
            ),
        );
        line("outer radius", format!("{:.4e} m", self.outer_radius));
        line(
            "wrote",
            format!(
                "{} ({}, generated in {:.3} s)",
                self.file.display(),
                self.format,
                self.wall_time_s
            ),
        );
        s
    }
}

/// Generate, write `out` atomically (format from `format`, else from the extension) and
/// report.
pub fn generate_to_file(
    spec: &Spec,
    out: &Path,
    format: Option<Format>,
) -> Result<(Aggregate, Report), AggregateError> {
    let t0 = Instant::now();
    let agg = generate(spec)?;
    let wall = t0.elapsed().as_secs_f64();
    let format = format.unwrap_or_else(|| Format::from_path(out));
    aggregate_io::save(&agg, out, format)?;
    let s = agg.measure();
    let (packing, filling_target, keep) = match spec.kind {
        Kind::Lattice { packing, filling } => (
            Some(packing.name()),
            filling,
            Some(keep_probability(filling, &spec.geometry)?),
        ),
        _ => (None, None, None),
    };
    let report = Report {
        generator: agg.generator.clone(),
        seed: spec.seed,
        file: out.to_path_buf(),
        format: format.name(),
        n: s.n,
        radius: s.radius,
        contact_overlap: spec.geometry.overlap(),
        phi_gyration: s.phi_gyration,
        phi_inner: s.phi_inner,
        coordination: s.coordination,
        radius_of_gyration: s.radius_of_gyration,
        characteristic_radius: s.characteristic_radius,
        inner_radius: s.inner_radius,
        inner_fraction: INNER_FRACTION,
        outer_radius: s.outer_radius,
        contacts: s.contacts,
        components: s.components,
        max_overlap: s.max_overlap,
        packing,
        filling_target,
        keep_probability: keep,
        wall_time_s: wall,
    };
    Ok((agg, report))
}
