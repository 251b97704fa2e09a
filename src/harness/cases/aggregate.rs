//! `kind = "aggregate"`: two small lattice aggregates (from [`crate::aggregate`], written as one
//! LAMMPS data file) colliding head-on with the full LAMMPS-family model (preset
//! `lammps_silica`: JKR detach = force, mindlin, rolling sds, twisting marshall), at several
//! speeds; outcome, e and e_v (physics.md §9) of the engine against LAMMPS at the same dt.
//!
//! Both codes run the same number of steps from the same initial bits; the final state is
//! analysed the same way for both (the LAMMPS state from its final dump): fragments are the
//! connected components of the pairs closer than r_i + r_j + δ_po, classified with the default
//! thresholds; e_v and e (with rotation) from the two largest fragments of a bounce.
//!
//! Many-body collisions can be chaotic: the tolerance of e and e_v is derived from measured
//! spreads, never set by hand. `refs update` runs, per speed, the unperturbed scene and two kinds
//! of copies, in the engine and in LAMMPS, and records every result in
//! `recorded/ulp_spread.toml`:
//! - `perturbations` copies with ONE coordinate moved by one ulp (copy k: body 0 monomer k/2 x
//!   for odd k, body 1 monomer k/2 y for even k): the sensitivity to the initial state;
//! - one copy per `translations` entry s, the whole system translated by (s, s, s): the same
//!   physics with every coordinate rounded anew (≤ ½ ulp) at every step — the rounding noise of
//!   one code, which is what separates two correct codes when the collision is not chaotic
//!   (measured: the one-coordinate spread alone is 2–23 times smaller than this noise for the
//!   short regular bounces of this case; see the case file).
//!
//! spread = the larger of the two (largest |x_k − x_0|/|x_0| over both codes); tolerance =
//! `ulp_spread_factor` × spread.
//!
//! ```toml
//! [aggregate]
//! scene = "scene.toml"      # preset lammps_silica, [[bodies]] lammps_data = "pair.data", [run] dt, steps
//! data = "pair.data"        # written by `refs update` from [aggregate.generator]
//! speeds = [0.1, 0.2]       # relative speed (m/s) along x in the centre-of-mass frame
//! rows = 20                 # output rows per run
//! perturbations = 2         # one-coordinate 1-ulp copies per code and speed
//! translations = [1e-6]     # m: translated (rounding) copies per code and speed
//! [aggregate.generator]     # two lattice aggregates of the scene's material
//! monomers = [200, 200]
//! filling = 0.55
//! seeds = [1, 2]
//! orientation_seeds = [11, 12]   # uniform random rotations
//! gap = 1e-8                # m, surface gap of the closest pair along x
//! ```
//! Tolerances: `e`, `e_v`, `reproduce` (live vs recording of e and e_v), as
//! `ulp_spread_factor`.

use super::{recorded_label, speed_name, version_check, Case, Ctx, RefOutput, Run, Writer};
use crate::aggregate::{self, Geometry, Kind as GenKind, Packing, Size, Spec as GenSpec};
use crate::contact::ContactModel;
use crate::engine::neighbor::NeighborList;
use crate::engine::system::Particles;
use crate::fragments::{self, Outcome, OutcomeThresholds};
use crate::harness::compare::{rel_diff, Check};
use crate::harness::deck::{self, num};
use crate::harness::error::{HarnessError, Result};
use crate::harness::lammps::FINAL_DUMP_COLUMNS;
use crate::material::Material;
use crate::output::data_file::{DataAtom, DataFile, DataWriteOptions};
use crate::scene::Scene;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `[aggregate]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AggregateSpec {
    pub scene: String,
    pub data: String,
    pub speeds: Vec<f64>,
    pub rows: u64,
    pub perturbations: usize,
    /// Rounding copies: the whole system translated by (s, s, s) for each s (m).
    pub translations: Vec<f64>,
    pub generator: Generator,
}

/// How the two aggregates are made.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Generator {
    pub monomers: [usize; 2],
    pub filling: f64,
    pub seeds: [u64; 2],
    pub orientation_seeds: [u64; 2],
    /// Surface gap of the closest pair (m).
    pub gap: f64,
    /// Overlap of the lattice contacts (m). Without it: the normal law's force-free overlap
    /// (JKR δ0, Hertz + sjkr δ_eq). Thornton–Ning has none (its force depends on the loading
    /// path): its aggregates are built with contacts just made, at an overlap below
    /// [`crate::harness::liggghts::TN_TOUCH_OVERLAP`] r, as a contact made during a run.
    #[serde(default)]
    pub contact_overlap: Option<f64>,
}

/// Quantities with a tolerance.
pub const TOLERANCES: &[&str] = &["e", "e_v", "max_tension", "reproduce"];

fn spec(case: &Case) -> &AggregateSpec {
    case.spec.aggregate.as_ref().expect("validated")
}

pub(super) fn validate(case: &Case) -> Result<()> {
    let s = spec(case);
    if s.speeds.is_empty() || s.rows == 0 || s.perturbations == 0 {
        return Err(case.err(
            "aggregate",
            "no speeds, rows = 0 or perturbations = 0",
            "speeds > 0 m/s, rows >= 1, perturbations >= 1",
        ));
    }
    for &v in &s.speeds {
        super::positive(case, "aggregate.speeds", v, "speeds > 0 m/s")?;
    }
    let g = &s.generator;
    super::positive(case, "aggregate.generator.gap", g.gap, "a gap > 0 m")?;
    if g.monomers.iter().any(|&n| n < 2) {
        return Err(case.err(
            "aggregate.generator.monomers",
            format!("{:?}", g.monomers),
            "at least 2 monomers per aggregate",
        ));
    }
    for &k in TOLERANCES {
        if case.spec.tolerance[k].ulp_spread_factor.is_none() {
            return Err(case.err(
                &format!("tolerance.{k}"),
                "a fixed rel tolerance for a chaotic many-body case",
                "ulp_spread_factor = <factor>: derived from the measured 1-ulp spread",
            ));
        }
    }
    Ok(())
}

/// Material and contact model of the case's scene, read without the data file (which
/// `refs update` writes).
fn material(case: &Case) -> Result<(Material, ContactModel)> {
    let path = case.dir.join(&spec(case).scene);
    let text = std::fs::read_to_string(&path).map_err(|e| HarnessError::io(&path, e))?;
    let doc: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        HarnessError::Engine(crate::Error::SceneParse {
            file: path.clone(),
            message: e.to_string(),
        })
    })?;
    Ok(crate::scene::material_and_model_of(&doc, &path)?)
}

/// The data file of the two aggregates: (file name, text). Aggregate 0 (type 1) centred at the
/// origin, aggregate 1 (type 2) on +x with the closest surface gap `gap`; zero velocities.
pub fn data_file(case: &Case) -> Result<(String, String)> {
    let s = spec(case);
    let g = &s.generator;
    let (m, model) = material(case)?;
    // contacts at the normal law's force-free overlap (JKR δ0, Hertz + sjkr δ_eq), or at the
    // case's own overlap
    let geometry = match g.contact_overlap {
        Some(o) => {
            if !(o.is_finite() && o > 0.0 && o < m.radius) {
                return Err(case.err(
                    "aggregate.generator.contact_overlap",
                    format!("{o:e} m"),
                    "an overlap > 0 m and below the monomer radius",
                ));
            }
            Geometry {
                radius: m.radius,
                contact_distance: 2.0 * m.radius - o,
            }
        }
        None => Geometry::at_rest(&m, &model).map_err(|e| {
            case.err(
                "aggregate.scene",
                e.to_string(),
                "a scene whose normal law has a force-free resting contact, or [aggregate.generator] contact_overlap",
            )
        })?,
    };
    let mut aggs = vec![];
    for k in 0..2 {
        let mut a = aggregate::generate(&GenSpec {
            kind: GenKind::Lattice {
                packing: Packing::Hcp,
                filling: Some(g.filling),
            },
            size: Size::Monomers(g.monomers[k]),
            seed: g.seeds[k],
            geometry,
        })
        .map_err(|e| {
            case.err(
                "aggregate.generator",
                e.to_string(),
                "a valid lattice aggregate",
            )
        })?;
        a.rotate_random(g.orientation_seeds[k]);
        aggs.push(a.positions);
    }
    let r = m.radius;
    let (a, b) = (&aggs[0], &aggs[1]);
    let ax = a.iter().map(|x| x.x).fold(f64::NEG_INFINITY, f64::max);
    let bx = b.iter().map(|x| x.x).fold(f64::INFINITY, f64::min);
    let mut shift = ax - bx + 2.0 * r + g.gap;
    for _ in 0..50 {
        let mut best = f64::INFINITY;
        for x in a {
            for y in b {
                best = best.min((y + Vector3::new(shift, 0.0, 0.0) - x).norm());
            }
        }
        let gap = best - 2.0 * r;
        if (gap - g.gap).abs() <= 1e-3 * g.gap {
            break;
        }
        shift -= gap - g.gap;
    }
    let mut atoms = vec![];
    for (k, set) in aggs.iter().enumerate() {
        for x in set {
            let p = if k == 0 {
                *x
            } else {
                x + Vector3::new(shift, 0.0, 0.0)
            };
            atoms.push(DataAtom {
                id: atoms.len() as u64 + 1,
                kind: k as u32 + 1,
                diameter: 2.0 * r,
                density: m.density,
                position: p,
                velocity: Vector3::zeros(),
                omega: Vector3::zeros(),
            });
        }
    }
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for at in &atoms {
        lo = lo.inf(&at.position);
        hi = hi.sup(&at.position);
    }
    let pad = 10.0 * r;
    let data = DataFile {
        title: format!(
            "LAMMPS data file (atom_style sphere, SI units) written by dustmd refs update: two hcp lattice aggregates, N = {} + {}, filling {}, seeds {} {}, rotations {} {}, gap {} m",
            g.monomers[0], g.monomers[1], num(g.filling), g.seeds[0], g.seeds[1],
            g.orientation_seeds[0], g.orientation_seeds[1], num(g.gap)
        ),
        atom_types: 2,
        bounds: [
            [lo.x - pad, hi.x + pad],
            [lo.y - pad, hi.y + pad],
            [lo.z - pad, hi.z + pad],
        ],
        atoms,
        has_velocities: true,
    };
    Ok((
        s.data.clone(),
        data.to_text(DataWriteOptions { style_hint: true }),
    ))
}

/// The scene at relative speed v: body velocities in the centre-of-mass frame along x.
pub fn speed_scene(base: &Scene, v: f64) -> Scene {
    let mut sc = base.clone();
    let (na, nb) = (
        sc.bodies[0].monomers.len() as f64,
        sc.bodies[1].monomers.len() as f64,
    );
    let vel = [v * nb / (na + nb), -v * na / (na + nb)];
    for (b, body) in sc.bodies.iter_mut().enumerate() {
        body.velocity = Vector3::new(vel[b], 0.0, 0.0);
        body.angular_velocity = Vector3::zeros();
        body.monomer_velocities = None;
    }
    sc
}

/// The scene translated by (s, s, s) (m): the same physics, every coordinate rounded anew (by
/// at most half an ulp), so the run differs from the original by rounding only.
pub fn translated(scene: &Scene, s: f64) -> (Scene, String) {
    let mut sc = scene.clone();
    for b in &mut sc.bodies {
        for m in &mut b.monomers {
            *m += Vector3::new(s, s, s);
        }
    }
    (
        sc,
        format!("all monomers translated by ({0}, {0}, {0}) m", num(s)),
    )
}

/// Copy k (1-based) of a scene with one coordinate moved by one ulp, and what was moved.
pub fn perturbed(scene: &Scene, k: usize) -> (Scene, String) {
    let mut sc = scene.clone();
    let (body, axis) = if k % 2 == 1 { (0, 0) } else { (1, 1) };
    let n = sc.bodies[body].monomers.len();
    let m = (k / 2) % n;
    let x = &mut sc.bodies[body].monomers[m][axis];
    *x = x.next_up();
    let what = format!("body {body} monomer {m} {} + 1 ulp", ["x", "y", "z"][axis]);
    (sc, what)
}

fn base_scene(case: &Case) -> Result<Scene> {
    let sc = case.scene(&spec(case).scene)?;
    if sc.bodies.len() != 2 {
        return Err(case.err(
            "aggregate.scene",
            format!("{} bodies", sc.bodies.len()),
            "two bodies (atom types 1 and 2 of the data file)",
        ));
    }
    Ok(sc)
}

fn run_of(case: &Case, name: String, scene: Scene) -> Run {
    let steps = deck::run_steps(&scene, scene.time_step());
    Run {
        name,
        scene,
        code: case.code(),
        print_every: steps.div_ceil(spec(case).rows).max(1),
        torques: false,
        final_dump: true,
        reverse_at: None,
    }
}

pub(super) fn runs(case: &Case) -> Result<Vec<Run>> {
    let base = base_scene(case)?;
    Ok(spec(case)
        .speeds
        .iter()
        .map(|&v| run_of(case, speed_name(v), speed_scene(&base, v)))
        .collect())
}

/// Outcome and restitution of a final state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sample {
    pub outcome: String,
    /// Fragment sizes, largest first (up to 5).
    pub fragments: Vec<usize>,
    /// e (with rotation) and e_v; NaN unless a bounce.
    pub e: f64,
    pub e_v: f64,
    /// Largest tension between the bodies over every step (N, >= 0): the net force of body 2
    /// on body 1 along the line of centres, attraction positive, as each code computes it
    /// itself (`fcm` of body 1's group; [`crate::harness::deck::body_tension`]).
    pub max_tension: f64,
}

/// Analyse a final state (particles of the scene's system with the final positions,
/// velocities, angular velocities).
pub fn analyse(scene: &Scene, p: &Particles, v: f64) -> Sample {
    let model = scene.resolve_model();
    let brk = model.max_break_distance();
    let n = p.len();
    let mut nl = NeighborList::new(2.0 * brk.max(1e-3 * model.min_radius()));
    nl.build(&p.position, &p.radius);
    let edges = (0..nl.len()).filter_map(|k| {
        let (i, j) = (nl.i[k] as usize, nl.j[k] as usize);
        let d = (p.position[i] - p.position[j]).norm();
        (d < p.radius[i] + p.radius[j] + brk).then_some((i, j))
    });
    let labels = fragments::components(n, edges);
    let c = fragments::classify(&labels, &p.body, &OutcomeThresholds::default());
    let (mut e, mut e_v) = (f64::NAN, f64::NAN);
    if c.outcome == Outcome::Bounce {
        let f0: Vec<usize> = (0..n).filter(|&k| labels[k] == 0).collect();
        let f1: Vec<usize> = (0..n).filter(|&k| labels[k] == 1).collect();
        let a = fragments::fragment(p, &f0);
        let b = fragments::fragment(p, &f1);
        let m: Vec<f64> = (0..2)
            .map(|body| {
                (0..n)
                    .filter(|&k| p.body[k] == body)
                    .map(|k| p.mass[k])
                    .sum()
            })
            .collect();
        let mu = m[0] * m[1] / (m[0] + m[1]);
        let r = fragments::restitution(&a, &b, v, 0.0, mu);
        (e, e_v) = (r.e, r.e_v);
    }
    Sample {
        outcome: c.outcome.name().to_string(),
        fragments: c.sizes.iter().take(5).cloned().collect(),
        e,
        e_v,
        max_tension: f64::NAN,
    }
}

/// The `max_tension` of an output's `# end` line (NaN when it has none).
fn end_max_tension(out: &crate::harness::parse::DeckOutput) -> f64 {
    out.end.get("max_tension").copied().unwrap_or(f64::NAN)
}

/// The final state of a LAMMPS dump (`write_dump … custom`, [`FINAL_DUMP_COLUMNS`]) over the
/// scene's particles (ids 1..N in engine order, as the data file writes them).
pub fn particles_from_dump(scene: &Scene, text: &str, path: &Path) -> Result<Particles> {
    let perr = |line: usize, message: String| HarnessError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut p = scene.build_system().particles;
    let lines: Vec<&str> = text.lines().collect();
    let head = lines
        .iter()
        .position(|l| l.starts_with("ITEM: ATOMS"))
        .ok_or_else(|| perr(1, "no `ITEM: ATOMS` line (not a LAMMPS dump)".into()))?;
    let cols = lines[head].trim_start_matches("ITEM: ATOMS").trim();
    if cols != FINAL_DUMP_COLUMNS {
        return Err(perr(
            head + 1,
            format!("columns `{cols}`, expected `{FINAL_DUMP_COLUMNS}`"),
        ));
    }
    let rows = &lines[head + 1..];
    if rows.len() != p.len() {
        return Err(perr(
            head + 1,
            format!(
                "{} atoms, the scene has {} (truncated dump?)",
                rows.len(),
                p.len()
            ),
        ));
    }
    for (k, l) in rows.iter().enumerate() {
        let ln = head + 2 + k;
        let w: Vec<f64> = l
            .split_whitespace()
            .map(|s| s.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| perr(ln, format!("`{l}` is not a row of numbers")))?;
        if w.len() != 11 || w.iter().any(|x| !x.is_finite()) {
            return Err(perr(ln, format!("expected 11 finite numbers, found `{l}`")));
        }
        if w[0] != (k + 1) as f64 {
            return Err(perr(
                ln,
                format!(
                    "atom id {} where {} was expected (sorted by id)",
                    w[0],
                    k + 1
                ),
            ));
        }
        p.position[k] = Vector3::new(w[2], w[3], w[4]);
        p.velocity[k] = Vector3::new(w[5], w[6], w[7]);
        p.omega[k] = Vector3::new(w[8], w[9], w[10]);
    }
    Ok(p)
}

fn lammps_sample(case: &Case, run: &Run, out: &RefOutput, v: f64) -> Result<Sample> {
    let text = out.dump_text.as_deref().unwrap_or("");
    let p = particles_from_dump(
        &run.scene,
        text,
        &case.recorded_path(&format!("{}.dump", run.name)),
    )?;
    Ok(Sample {
        max_tension: end_max_tension(&out.out),
        ..analyse(&run.scene, &p, v)
    })
}

fn engine_sample(ctx: &Ctx, run: &Run, v: f64) -> Result<Sample> {
    let eng = ctx.engine(run)?;
    Ok(engine_sample_of(&eng, run, v))
}

fn engine_sample_of(eng: &crate::harness::cases::EngineRun, run: &Run, v: f64) -> Sample {
    Sample {
        max_tension: end_max_tension(&eng.out),
        ..analyse(&run.scene, &eng.sim.system.particles, v)
    }
}

/// e_v of the two bodies as a code computes it itself: |V_1 − V_2|/v from the centre-of-mass
/// velocity columns of the last output row (LAMMPS: `vcm(group)` of each body's group, the
/// engine: its own body sums), not from dustmd's analysis of a dump. For a bounce of the intact
/// bodies (the fragments are the bodies) this is the fragment e_v.
pub fn group_e_v(out: &crate::harness::parse::DeckOutput, v: f64) -> Result<f64> {
    let o = out.observables()?;
    Ok(o.v_out.map_or(f64::NAN, |d| d / v))
}

/// `recorded/ulp_spread.toml`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpreadRecord {
    pub rule: String,
    pub speeds: Vec<SpreadAtSpeed>,
}

/// The 1-ulp measurement at one speed.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpreadAtSpeed {
    /// m/s.
    pub velocity: f64,
    /// What each copy changed: the one-coordinate 1-ulp copies, then the translated copies.
    pub perturbations: Vec<String>,
    /// Engine: unperturbed first, then the copies in the order above.
    pub engine: Vec<Sample>,
    /// The reference code, same order.
    pub reference: Vec<Sample>,
    /// Largest |e_k − e_0|/|e_0| over the one-coordinate 1-ulp copies of both codes.
    pub ulp_spread_e: f64,
    pub ulp_spread_e_v: f64,
    pub ulp_spread_max_tension: f64,
    /// The same over the translated (rounding) copies.
    pub rounding_spread_e: f64,
    pub rounding_spread_e_v: f64,
    pub rounding_spread_max_tension: f64,
    /// The larger of the two: what the tolerance multiplies.
    pub spread_e: f64,
    pub spread_e_v: f64,
    pub spread_max_tension: f64,
    /// True when a copy's outcome or fragment sizes differ from its unperturbed run.
    pub outcome_sensitive: bool,
}

/// Largest relative deviation of the copies `range` from the unperturbed sample, over both codes.
fn spread(sets: &[&[Sample]], range: std::ops::Range<usize>, f: fn(&Sample) -> f64) -> f64 {
    let mut s: f64 = 0.0;
    for set in sets {
        for x in &set[range.clone()] {
            s = s.max(rel_diff(f(x), f(&set[0])));
        }
    }
    s
}

fn recorded_spread(case: &Case) -> Result<SpreadRecord> {
    let text = case.read_recorded("ulp_spread.toml")?;
    toml::from_str(&text).map_err(|e| {
        case.err(
            "recorded/ulp_spread.toml",
            format!("not a recorded spread: {}", e.to_string().trim_end()),
            "the file `dustmd refs update` writes",
        )
    })
}

fn spread_at(case: &Case, rec: &SpreadRecord, v: f64) -> Result<SpreadAtSpeed> {
    rec.speeds
        .iter()
        .find(|s| s.velocity == v)
        .cloned()
        .ok_or_else(|| {
            case.err(
                "recorded/ulp_spread.toml",
                format!("no measurement at {} m/s", num(v)),
                format!("re-record with `dustmd refs update --case {}`", case.name),
            )
        })
}

fn factor(case: &Case, q: &str) -> f64 {
    case.spec.tolerance[q].ulp_spread_factor.unwrap_or(f64::NAN)
}

fn sample_checks(
    case: &Case,
    prefix: &str,
    v: f64,
    test: &Sample,
    reference: &Sample,
    sp: &SpreadAtSpeed,
    (factor_e, factor_ev, factor_t): (f64, f64, f64),
) -> Vec<Check> {
    let (tol_e, tol_ev) = (factor_e * sp.spread_e, factor_ev * sp.spread_e_v);
    let tol_t = factor_t * sp.spread_max_tension;
    let name = &case.name;
    let label = recorded_label(case.code());
    let at = format!("v = {} m/s", num(v));
    // fragment sizes are compared too, unless a 1-ulp copy already changed them
    let show = |x: &Sample| {
        if sp.outcome_sensitive {
            x.outcome.clone()
        } else {
            format!("{} {:?}", x.outcome, x.fragments)
        }
    };
    let mut c = vec![
        Check::text(
            name,
            format!("{prefix}outcome, {at}"),
            &show(test),
            &show(reference),
            &label,
        ),
        Check::number(
            name,
            format!(
                "{prefix}max tension between the bodies (N, every step; each code's own fcm), {at} (spread: 1-ulp {:.1e}, rounding {:.1e})",
                sp.ulp_spread_max_tension, sp.rounding_spread_max_tension
            ),
            test.max_tension,
            reference.max_tension,
            &label,
            tol_t,
        ),
    ];
    if test.outcome == "bounce" || reference.outcome == "bounce" {
        c.push(Check::number(
            name,
            format!(
                "{prefix}e (with rotation), {at} (spread: 1-ulp {:.1e}, rounding {:.1e})",
                sp.ulp_spread_e, sp.rounding_spread_e
            ),
            test.e,
            reference.e,
            &label,
            tol_e,
        ));
        c.push(Check::number(
            name,
            format!(
                "{prefix}e_v, {at} (spread: 1-ulp {:.1e}, rounding {:.1e})",
                sp.ulp_spread_e_v, sp.rounding_spread_e_v
            ),
            test.e_v,
            reference.e_v,
            &label,
            tol_ev,
        ));
    }
    c
}

/// Mean and standard error of the mean of the largest fragment's share of the monomers.
fn largest_share(samples: &[&Sample], n: usize) -> (f64, f64) {
    let x: Vec<f64> = samples
        .iter()
        .map(|s| s.fragments.first().copied().unwrap_or(0) as f64 / n as f64)
        .collect();
    let k = x.len() as f64;
    let mean = x.iter().sum::<f64>() / k;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0).max(1.0);
    (mean, (var / k).sqrt())
}

/// At a speed where 1-ulp copies change the outcome or the fragment sizes (chaos), a single
/// value cannot be compared: compare the distributions instead. The largest fragment's share
/// N_1/N averaged over the run and its copies, the engine's (this run and its recorded copies)
/// against the reference code's (its recorded run and copies); tolerance 3 standard errors of
/// the difference of the two means (so two codes sampling one distribution pass, a shifted
/// distribution fails).
fn chaotic_check(case: &Case, v: f64, engine: &Sample, sp: &SpreadAtSpeed) -> Check {
    let n = spec(case).generator.monomers.iter().sum::<usize>();
    let eng: Vec<&Sample> = std::iter::once(engine)
        .chain(sp.engine.iter().skip(1))
        .collect();
    let refs: Vec<&Sample> = sp.reference.iter().collect();
    let (me, se) = largest_share(&eng, n);
    let (mr, sr) = largest_share(&refs, n);
    let tol = 3.0 * (se * se + sr * sr).sqrt() / mr.abs();
    Check::number(
        &case.name,
        format!(
            "chaotic at v = {} m/s (1-ulp copies change the fragments): largest fragment / N, mean of {} runs (engine ± {:.3}, reference ± {:.3} standard error)",
            num(v),
            eng.len(),
            se,
            sr
        ),
        me,
        mr,
        recorded_label(case.code()),
        tol,
    )
}

pub(super) fn engine_checks(ctx: &Ctx) -> Result<Vec<Check>> {
    let case = ctx.case;
    let rec_spread = recorded_spread(case)?;
    let mut checks = vec![];
    for (run, &v) in runs(case)?.iter().zip(&spec(case).speeds) {
        let sp = spread_at(case, &rec_spread, v)?;
        let engine = ctx.engine(run)?;
        let eng = engine_sample_of(&engine, run, v);
        let recorded = case.recorded(run)?;
        let lmp = lammps_sample(case, run, &recorded, v)?;
        checks.extend(sample_checks(
            case,
            "",
            v,
            &eng,
            &lmp,
            &sp,
            (
                factor(case, "e"),
                factor(case, "e_v"),
                factor(case, "max_tension"),
            ),
        ));
        if sp.outcome_sensitive {
            checks.push(chaotic_check(case, v, &eng, &sp));
        }
        // the reference side computed by the reference code itself: its vcm columns
        let intact = |x: &Sample| {
            let n = spec(case).generator.monomers;
            x.outcome == "bounce" && x.fragments.len() == 2 && {
                let mut f = [x.fragments[0], x.fragments[1]];
                let mut b = n;
                f.sort_unstable();
                b.sort_unstable();
                f == b
            }
        };
        if intact(&eng) && intact(&lmp) {
            checks.push(Check::number(
                &case.name,
                format!(
                    "e_v from each code's own body centre-of-mass velocities (vcm of the two groups), v = {} m/s",
                    num(v)
                ),
                group_e_v(&engine.out, v)?,
                group_e_v(&recorded.out, v)?,
                recorded_label(case.code()),
                factor(case, "e_v") * sp.spread_e_v,
            ));
        }
    }
    Ok(checks)
}

pub(super) fn live_checks(ctx: &Ctx) -> Result<Vec<Check>> {
    let case = ctx.case;
    let rec_spread = recorded_spread(case)?;
    let f = factor(case, "reproduce");
    let mut checks = vec![];
    let mut first = true;
    for (run, &v) in runs(case)?.iter().zip(&spec(case).speeds) {
        let sp = spread_at(case, &rec_spread, v)?;
        let (cr, live) = ctx.live(run)?;
        if first {
            checks.push(version_check(case, &cr)?);
            first = false;
        }
        let live_s = lammps_sample(case, run, &live, v)?;
        let rec_s = lammps_sample(case, run, &case.recorded(run)?, v)?;
        checks.extend(sample_checks(
            case,
            &format!("live {} ", case.code().name()),
            v,
            &live_s,
            &rec_s,
            &sp,
            (f, f, f),
        ));
    }
    Ok(checks)
}

pub(super) fn update(ctx: &Ctx, w: &mut Writer) -> Result<()> {
    let case = ctx.case;
    let s = spec(case);
    let (file, text) = data_file(case)?;
    w.write(&file, &text)?;
    let base = base_scene(case)?;
    let mut record = SpreadRecord {
        rule: "ulp_spread / rounding_spread = largest |x_k - x_0|/|x_0| over the one-coordinate 1-ulp copies / the translated copies k of both codes (x_0 the unperturbed run of the same code); spread = the larger; tolerance = ulp_spread_factor x spread".into(),
        speeds: vec![],
    };
    let mut first = true;
    for &v in &s.speeds {
        let scene = speed_scene(&base, v);
        let run = run_of(case, speed_name(v), scene.clone());
        w.deck(&run)?;
        let (cr, out) = ctx.live(&run)?;
        if first {
            w.version(&cr)?;
            first = false;
        }
        w.recorded(&run, &out)?;
        let mut engine = vec![engine_sample(ctx, &run, v)?];
        let mut reference = vec![lammps_sample(case, &run, &out, v)?];
        let mut what = vec![];
        let mut copies: Vec<(Scene, String)> = (1..=s.perturbations)
            .map(|k| perturbed(&scene, k))
            .collect();
        copies.extend(s.translations.iter().map(|&t| translated(&scene, t)));
        for (k, (sc, desc)) in copies.into_iter().enumerate() {
            let prun = run_of(case, format!("{}_copy{}", run.name, k + 1), sc);
            engine.push(engine_sample(ctx, &prun, v)?);
            let (_, pout) = ctx.live(&prun)?;
            reference.push(lammps_sample(case, &prun, &pout, v)?);
            what.push(desc);
        }
        let sets: [&[Sample]; 2] = [&engine, &reference];
        let sensitive = sets.iter().any(|set| {
            set[1..]
                .iter()
                .any(|x| x.outcome != set[0].outcome || x.fragments != set[0].fragments)
        });
        let n_ulp = 1..1 + s.perturbations;
        let n_rnd = 1 + s.perturbations..1 + s.perturbations + s.translations.len();
        let (ue, uev) = (
            spread(&sets, n_ulp.clone(), |x| x.e),
            spread(&sets, n_ulp.clone(), |x| x.e_v),
        );
        let ut = spread(&sets, n_ulp.clone(), |x| x.max_tension);
        let (re, rev) = (
            spread(&sets, n_rnd.clone(), |x| x.e),
            spread(&sets, n_rnd.clone(), |x| x.e_v),
        );
        let rt = spread(&sets, n_rnd, |x| x.max_tension);
        let at = SpreadAtSpeed {
            velocity: v,
            perturbations: what,
            ulp_spread_e: ue,
            ulp_spread_e_v: uev,
            rounding_spread_e: re,
            rounding_spread_e_v: rev,
            ulp_spread_max_tension: ut,
            rounding_spread_max_tension: rt,
            spread_e: ue.max(re),
            spread_e_v: uev.max(rev),
            spread_max_tension: ut.max(rt),
            outcome_sensitive: sensitive,
            engine,
            reference,
        };
        ctx.progress(format!(
            "v = {} m/s: spread of e: 1-ulp {:.2e}, rounding {:.2e}; of e_v: 1-ulp {:.2e}, rounding {:.2e}; of the max tension: 1-ulp {:.2e}, rounding {:.2e}{}",
            num(v),
            at.ulp_spread_e,
            at.rounding_spread_e,
            at.ulp_spread_e_v,
            at.rounding_spread_e_v,
            at.ulp_spread_max_tension,
            at.rounding_spread_max_tension,
            if sensitive { ", outcome changes" } else { "" }
        ));
        record.speeds.push(at);
    }
    let text = format!(
        "# 1-ulp sensitivity of the aggregate collision, measured by `dustmd refs update`\n# (engine and {} on the same decks; velocities m/s).\n{}",
        case.code().name(),
        toml::to_string(&record)
            .map_err(|e| HarnessError::option("ulp_spread", e.to_string(), "serialisable numbers"))?
    );
    w.write("recorded/ulp_spread.toml", &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(largest: usize) -> Sample {
        Sample {
            outcome: "fragmentation_both".into(),
            fragments: vec![largest, 400 - largest],
            e: f64::NAN,
            e_v: f64::NAN,
            max_tension: 1e-7,
        }
    }

    fn spread_of(engine: &[usize], reference: &[usize]) -> SpreadAtSpeed {
        SpreadAtSpeed {
            velocity: 5.0,
            perturbations: vec![],
            engine: engine.iter().map(|&k| sample(k)).collect(),
            reference: reference.iter().map(|&k| sample(k)).collect(),
            ulp_spread_e: 0.0,
            ulp_spread_e_v: 0.0,
            rounding_spread_e: 0.0,
            rounding_spread_e_v: 0.0,
            ulp_spread_max_tension: 0.0,
            rounding_spread_max_tension: 0.0,
            spread_e: 0.0,
            spread_e_v: 0.0,
            spread_max_tension: 0.0,
            outcome_sensitive: true,
        }
    }

    /// The chaotic check passes two samples of one distribution and fails a shifted one.
    #[test]
    fn chaotic_check_compares_distributions_not_values() {
        let case = Case::load(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/cases/agg_lammps_damped"),
        )
        .unwrap();
        let same = spread_of(
            &[120, 90, 150, 110, 130, 100],
            &[100, 140, 95, 125, 115, 135],
        );
        let c = chaotic_check(&case, 5.0, &sample(120), &same);
        assert!(c.pass, "{c:?}");
        let shifted = spread_of(
            &[300, 290, 310, 305, 295, 300],
            &[100, 140, 95, 125, 115, 135],
        );
        let c = chaotic_check(&case, 5.0, &sample(300), &shifted);
        assert!(!c.pass, "{c:?}");
    }
}
