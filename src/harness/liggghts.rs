//! LIGGGHTS deck writer: a scene as an input script for LIGGGHTS-PUBLIC 3.8.0 (Debian
//! 3.8.0+repack1-9+b2), `units si`, `atom_style granular`, `pair_style gran`, plus the data
//! file of the scene's initial state (one atom type per body).
//!
//! Normal models: `hertz` (the scene's `hertz` slot, optionally with `cohesion sjkr`/`sjkr2`,
//! written with coefficientRestitution = 1, i.e. no damping: β = ln e/sqrt(ln²e + π²) = 0) and
//! `thornton_ning` (the scene's `thornton_ning` slot with `variant = "liggghts"`, or explicit
//! [`ThorntonNingDeckParams`]). Tangential `history`, rolling_friction `epsd2` and `cdt` are
//! the LIGGGHTS family slots of the scene (docs/liggghts-family/SPEC.md). Every other slot
//! (damping, the Wada and LAMMPS tangential laws, twisting) is refused, naming the slot:
//! LIGGGHTS' damping follows from a restitution coefficient, and it has no twisting model.
//!
//! Pitfalls of this build handled here (README, "Reference builds"): `hard_particles yes`
//! (otherwise E > 1e9 Pa is refused in SI); `surfaceEnergy` is the work of adhesion w = 2γ;
//! `coefficientYieldRatio` must lie in [0, 1] (its error message names the Poisson ratio);
//! `coefficientRestitution` (0.05 < e ≤ 1) and `coefficientFriction` are required even when
//! only the tangential model uses them; `thornton_ning` pairs must start separated or with a
//! contact just made (overlap below [`TN_TOUCH_OVERLAP`] r: an initially overlapped pair is loaded
//! in one increment and gets a wrong force; hertz + sjkr, a function of the overlap alone, may
//! start in contact); `communicate single vel yes`; the `thornton_ning` yield stress must be positive
//! (`Invalid yield stress` otherwise); no `format float` in `dump_modify` (one whole-line format).

use super::deck::{self, num};
use super::error::{HarnessError, Result};
use super::lammps::FINAL_DUMP_COLUMNS;
use super::units;
use crate::contact::hertz::CohesionKind;
use crate::contact::{
    CdtRolling, Damping, Epsd2Rolling, HertzNormal, HistorySliding, Normal, Rolling, Sliding,
    TnNormal,
};
use crate::engine::neighbor::NeighborList;
use crate::material::PairProperties;
use crate::output::data_file::DataWriteOptions;
use crate::scene::Scene;
use std::fmt::Write as _;

/// Largest overlap, in units of the smallest monomer radius, at which a `thornton_ning` pair may
/// start in contact (6e-12 m for silica, r = 0.6 µm): LIGGGHTS (and the engine's liggghts
/// variant) load a contact in one increment from (δ = 0, F = −8F_c/9) at its first evaluation,
/// which is the contact's state only for an overlap no larger than first touch overshoots zero
/// in a collision (v dt: 6e-12 m at 0.03 m/s with dt = 2e-10 s).
pub const TN_TOUCH_OVERLAP: f64 = 1e-5;

/// Parameters of LIGGGHTS `model thornton_ning`: taken from a scene whose normal slot is
/// `thornton_ning` with `variant = "liggghts"`, or given explicitly (`dustmd decks --tn-*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThorntonNingDeckParams {
    /// `coefficientYieldRatio`: yield radius a_y = ratio·r_i (particle radius), in [0, 1].
    pub yield_ratio: f64,
    /// Surface energy of ONE surface γ (J/m²); written as `surfaceEnergy` = w = 2γ.
    pub surface_energy_gamma: f64,
    /// `coefficientRestitution` (required; thornton_ning uses it only for the tangential
    /// damping), 0.05 < e ≤ 1.
    pub restitution_dummy: f64,
    /// `coefficientFriction` (required); must be 0 while the scene has no sliding slot
    /// (`tangential no_history` caps |F_t| at μ|F_n|, so 0 switches it off).
    pub friction_dummy: f64,
}

/// Options of the LIGGGHTS deck.
#[derive(Debug, Clone, PartialEq)]
pub struct LiggghtsDeckOptions {
    /// Deck name: files `in.<name>`, `<name>.data`, output `<name>.out`.
    pub name: String,
    /// Print a row every this many steps; `None`: [`deck::default_print_every`]. LIGGGHTS has no
    /// `fix vector`, so the maximum tension is taken from the printed rows.
    pub print_every: Option<u64>,
    /// Write `model thornton_ning` with these parameters instead of the scene's normal slot.
    pub thornton_ning: Option<ThorntonNingDeckParams>,
    /// Also print the torque on atom 1 (`tx1 ty1 tz1`, N m, after the other columns) for decks
    /// of two or more atoms.
    pub torques: bool,
    /// Write the final state of every atom to `<name>.dump` (`write_dump … custom`, columns
    /// [`FINAL_DUMP_COLUMNS`], 17 significant digits, sorted by id), as the LAMMPS deck does.
    pub final_dump: bool,
    /// Reverse the prescribed bodies' velocities after this many steps (load, then unload).
    pub reverse_motion_at: Option<u64>,
}

impl LiggghtsDeckOptions {
    /// Options with a name, default print interval, the scene's own normal model.
    pub fn named(name: &str) -> Self {
        LiggghtsDeckOptions {
            name: name.to_string(),
            print_every: None,
            thornton_ning: None,
            torques: false,
            final_dump: false,
            reverse_motion_at: None,
        }
    }
}

/// A written LIGGGHTS deck.
pub type LiggghtsDeck = deck::Deck;

fn unsupported(scene: &Scene, slot: &str, message: impl Into<String>, valid: &str) -> HarnessError {
    HarnessError::Unsupported {
        code: "LIGGGHTS",
        scene: scene.source.clone(),
        slot: slot.to_string(),
        message: message.into(),
        valid: valid.to_string(),
    }
}

/// Check that LIGGGHTS 3.8 can express the scene (with the given normal model); names the slot.
pub fn check_scene(scene: &Scene, tn: Option<&ThorntonNingDeckParams>) -> Result<()> {
    let m = &scene.model;
    if tn.is_none() && !matches!(m.normal, Normal::Hertz(_)) {
        return Err(unsupported(
            scene,
            "model.normal",
            "`jkr` has no LIGGGHTS 3.8 equivalent with the same force law (write the LAMMPS deck)",
            "kind = \"hertz\", or thornton_ning parameters (--tn-yield-ratio)",
        ));
    }
    if !matches!(m.damping, Damping::None) {
        return Err(unsupported(
            scene,
            "model.damping",
            "LIGGGHTS derives normal damping from a restitution coefficient (and thornton_ning has none): not the engine's law",
            "no damping slot, or kind = \"none\"",
        ));
    }
    match m.sliding {
        None | Some(Sliding::History(_)) => {}
        Some(other) => {
            return Err(unsupported(
                scene,
                "model.sliding",
                format!(
                    "`{}` has no LIGGGHTS 3.8 equivalent (no `tangential mindlin`, no contact pointers; the LAMMPS rescale-after-projection and a cap mu|F_ne + 2F_c| cannot be expressed)",
                    other.kind()
                ),
                "kind = \"history\" or no sliding slot (use the LAMMPS deck for mindlin)",
            ))
        }
    }
    match m.rolling {
        None | Some(Rolling::Epsd2(_) | Rolling::Cdt(_)) => {}
        Some(other) => {
            return Err(unsupported(
                scene,
                "model.rolling",
                format!(
                    "`{}` has no LIGGGHTS 3.8 equivalent (its rolling models are epsd/epsd2/epsd3/cdt: no xi_crit law, no user rolling stiffness)",
                    other.kind()
                ),
                "kind = \"epsd2\" or \"cdt\", or no rolling slot",
            ))
        }
    }
    if m.twisting.is_some() {
        return Err(unsupported(
            scene,
            "model.twisting",
            "LIGGGHTS 3.8 has no twisting model (only epsd2's torsionTorque, which merges twist into the rolling spring)",
            "no twisting slot",
        ));
    }
    if let (Some(_), Normal::Hertz(HertzNormal { cohesion: Some(_) })) = (tn, m.normal) {
        return Err(unsupported(
            scene,
            "model.normal.cohesion",
            "thornton_ning + sjkr counts the adhesion twice (LIGGGHTS accepts it silently)",
            "no cohesion with thornton_ning parameters",
        ));
    }
    let mat = &scene.material;
    if let Err((field, valid)) = mat.validate() {
        return Err(unsupported(
            scene,
            &format!("material.{field}"),
            "out of range",
            valid,
        ));
    }
    if !(0.0..=0.5).contains(&mat.poisson_ratio) {
        return Err(unsupported(
            scene,
            "material.poisson_ratio",
            format!("{} is refused by LIGGGHTS", num(mat.poisson_ratio)),
            "0 <= poissonsRatio <= 0.5",
        ));
    }
    if let Some(p) = tn {
        units::check_yield_ratio(p.yield_ratio)?;
        units::check_restitution(p.restitution_dummy)?;
        if !(p.surface_energy_gamma.is_finite() && p.surface_energy_gamma >= 0.0) {
            return Err(HarnessError::option(
                "surface_energy_gamma",
                num(p.surface_energy_gamma),
                ">= 0 J/m^2 (one surface)",
            ));
        }
        if p.friction_dummy != 0.0 && m.sliding.is_none() {
            return Err(HarnessError::option(
                "friction_dummy",
                format!(
                    "{}: the scene has no sliding slot, and a non-zero coefficientFriction switches LIGGGHTS tangential friction on",
                    num(p.friction_dummy)
                ),
                "0",
            ));
        }
        // LIGGGHTS stops with "Invalid yield stress" when p_y <= 0 (adhesion term too large)
        for (bi, a) in scene.bodies.iter().enumerate() {
            for b in &scene.bodies {
                let pp = PairProperties::mix(mat, a.radius, mat, b.radius);
                let py = units::thornton_ning_yield_pressure(
                    p.yield_ratio,
                    a.radius,
                    pp.reduced_radius,
                    pp.effective_modulus,
                    p.surface_energy_gamma,
                );
                if py.is_nan() || py <= 0.0 {
                    return Err(HarnessError::option(
                        "yield_ratio",
                        format!(
                            "{} gives a non-positive yield stress {} Pa for body {bi} (r = {} m) at gamma = {} J/m^2",
                            num(p.yield_ratio),
                            num(py),
                            num(a.radius),
                            num(p.surface_energy_gamma)
                        ),
                        "a larger ratio: p_y = 2E*a_y/(pi R) - sqrt(2wE*/(pi a_y)) > 0",
                    ));
                }
            }
        }
    }
    // thornton_ning starts separated or with contacts just made: its incremental law loads an
    // initially overlapped pair in one increment from (0, −8F_c/9), right only for an overlap
    // as small as a contact made during a run overshoots touch by (hertz + sjkr depends on the
    // overlap alone and may start in contact)
    if tn.is_none() {
        return Ok(());
    }
    let sys = scene.build_system();
    let touch = TN_TOUCH_OVERLAP * sys.min_radius();
    let p = &sys.particles;
    let mut nl = NeighborList::new(1e-3 * sys.min_radius());
    nl.build(&p.position, &p.radius);
    for k in 0..nl.len() {
        let (i, j) = (nl.i[k] as usize, nl.j[k] as usize);
        let d = (p.position[i] - p.position[j]).norm();
        if d <= p.radius[i] + p.radius[j] - touch {
            return Err(unsupported(
                scene,
                "bodies",
                format!(
                    "particles {i} and {j} start in contact (gap {} m); LIGGGHTS 3.8 thornton_ning gives an initially overlapped pair a wrong force (its law is incremental from first touch)",
                    num(d - p.radius[i] - p.radius[j])
                ),
                &format!(
                    "with thornton_ning every pair separated at t = 0 or overlapping by less than {TN_TOUCH_OVERLAP:e} r = {} m (a contact just made); hertz (+ sjkr) may start in contact",
                    num(touch)
                ),
            ));
        }
    }
    Ok(())
}

/// The thornton_ning parameters of a scene whose normal slot is the `liggghts` Thornton–Ning
/// variant (yield ratio, γ of the material); `None` for other normal slots. A textbook
/// Thornton–Ning slot is refused: LIGGGHTS computes its own variant.
pub fn thornton_ning_of_scene(scene: &Scene) -> Result<Option<ThorntonNingDeckParams>> {
    match scene.model.normal {
        Normal::ThorntonNing(TnNormal {
            variant: crate::contact::TnVariant::Liggghts,
            yield_limit: crate::contact::YieldLimit::Ratio(yield_ratio),
        }) => Ok(Some(ThorntonNingDeckParams {
            yield_ratio,
            surface_energy_gamma: scene.material.surface_energy,
            restitution_dummy: 0.9,
            friction_dummy: 0.0,
        })),
        Normal::ThorntonNing(TnNormal { .. }) => Err(unsupported(
            scene,
            "model.normal.variant",
            "LIGGGHTS computes its own thornton_ning variant (incremental, adhesive, a_y = ratio r_i), not the textbook one",
            "variant = \"liggghts\" with yield_ratio",
        )),
        _ => Ok(None),
    }
}

/// Write the LIGGGHTS deck of a scene.
pub fn write_liggghts_deck(scene: &Scene, opts: &LiggghtsDeckOptions) -> Result<LiggghtsDeck> {
    let from_scene = thornton_ning_of_scene(scene)?;
    let tn = opts.thornton_ning.as_ref().or(from_scene.as_ref());
    check_scene(scene, tn)?;
    deck::check_name(&opts.name)?;
    let plan = deck::DeckPlan::new(scene, &opts.name, opts.print_every)?;
    let (dt, steps, print_every) = (plan.dt, plan.steps, plan.print_every);
    let mat = scene.material;
    let m = &scene.model;
    let (n_atoms, nt, skin) = (plan.n_atoms, plan.n_bodies, plan.skin);
    let name = &opts.name;
    let (data_file, output_file, scene_name) =
        (&plan.data_file, &plan.output_file, &plan.scene_name);
    let torques = opts.torques && n_atoms >= 2;
    let mut columns = plan.columns.clone();
    if torques {
        columns.extend(["tx1", "ty1", "tz1"].map(String::from));
    }
    let columns = &columns;
    let per_type = |x: f64| vec![num(x); nt].join(" ");
    let per_pair = |x: f64| format!("{nt} {}", vec![num(x); nt * nt].join(" "));

    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(
        w,
        "# dustmd deck for LIGGGHTS-PUBLIC 3.8.0 (Debian liggghts 3.8.0+repack1-9+b2)"
    );
    let _ = writeln!(
        w,
        "# scene: {scene_name}; run: liggghts -in in.{name}   (output: {output_file})"
    );
    let _ = writeln!(
        w,
        "# SI units throughout (units si): m, kg, s, N, Pa, J/m^2."
    );
    let _ = writeln!(w, "atom_style      granular");
    let _ = writeln!(
        w,
        "atom_modify     map array sort 0 0.0   # look atoms up by id (fx[1]); no spatial sorting"
    );
    let _ = writeln!(w, "boundary        m m m");
    let _ = writeln!(w, "newton          off");
    let _ = writeln!(
        w,
        "communicate     single vel yes         # ghost atoms carry velocities"
    );
    let _ = writeln!(w, "units           {}", units::UNIT_STYLE);
    let _ = writeln!(w, "hard_particles  yes                    # LIGGGHTS refuses youngsModulus > 1e9 Pa in SI otherwise");
    let _ = writeln!(w, "read_data       {data_file}");
    let _ = writeln!(w, "neighbor        {} bin   # skin, m", num(skin));
    // a history model: reset every history when a pair separates (SPEC §7), as the engine does
    let histories = m.sliding.is_some() || m.rolling.is_some();
    if histories {
        let _ = writeln!(w, "neigh_modify    delay 0 contact_distance_factor 1.01   # histories zeroed on separation (as dustmd's reset at break)");
    } else {
        let _ = writeln!(w, "neigh_modify    delay 0");
    }
    let _ = writeln!(w);
    let _ = writeln!(
        w,
        "fix             m1 all property/global youngsModulus peratomtype {}",
        per_type(mat.youngs_modulus)
    );
    let _ = writeln!(
        w,
        "fix             m2 all property/global poissonsRatio peratomtype {}",
        per_type(mat.poisson_ratio)
    );
    let (model, restitution, friction) = match tn {
        None => {
            let _ = writeln!(w, "# hertz without damping: coefficientRestitution = 1 gives beta = ln(e)/sqrt(ln(e)^2 + pi^2) = 0");
            match m.sliding {
                Some(Sliding::History(HistorySliding { friction })) => ("hertz", 1.0, friction),
                _ => {
                    let _ = writeln!(w, "# coefficientFriction = 0: no sliding slot in the scene (tangential no_history caps |Ft| at mu |Fn|)");
                    ("hertz", 1.0, 0.0)
                }
            }
        }
        Some(p) if m.sliding.is_some() => {
            let Some(Sliding::History(HistorySliding { friction })) = m.sliding else {
                unreachable!("checked by check_scene")
            };
            let _ = writeln!(
                w,
                "# thornton_ning replaces the scene's normal slot: yield ratio {} (a_y = ratio r_i), gamma = {} J/m^2 (one surface)",
                num(p.yield_ratio),
                num(p.surface_energy_gamma)
            );
            let _ = writeln!(w, "# coefficientRestitution = 1: with tangential history thornton_ning's gamma_t = +2 sqrt(5/6) beta sqrt(kt m*) would pump energy in for e < 1");
            ("thornton_ning", 1.0, friction)
        }
        Some(p) => {
            let _ = writeln!(
                w,
                "# thornton_ning replaces the scene's normal slot: yield ratio {} (a_y = ratio r_i), gamma = {} J/m^2 (one surface)",
                num(p.yield_ratio),
                num(p.surface_energy_gamma)
            );
            let _ = writeln!(w, "# coefficientRestitution is required but enters only the tangential damping; coefficientFriction = 0 switches the tangential force off");
            ("thornton_ning", p.restitution_dummy, p.friction_dummy)
        }
    };
    let _ = writeln!(
        w,
        "fix             m3 all property/global coefficientRestitution peratomtypepair {}",
        per_pair(restitution)
    );
    let _ = writeln!(
        w,
        "fix             m4 all property/global coefficientFriction peratomtypepair {}",
        per_pair(friction)
    );
    if let Some(p) = tn {
        let wad = units::liggghts_surface_energy(p.surface_energy_gamma);
        let _ = writeln!(w, "# surfaceEnergy is the work of adhesion w = 2 gamma = {} J/m^2 (F_c = 1.5 pi w R = 3 pi gamma R)", num(wad));
        let _ = writeln!(
            w,
            "fix             m5 all property/global surfaceEnergy peratomtypepair {}",
            per_pair(wad)
        );
        let _ = writeln!(
            w,
            "fix             m6 all property/global coefficientYieldRatio peratomtype {}",
            per_type(p.yield_ratio)
        );
        let pp = PairProperties::mix(&mat, scene.bodies[0].radius, &mat, scene.bodies[0].radius);
        let py = units::thornton_ning_yield_pressure(
            p.yield_ratio,
            scene.bodies[0].radius,
            pp.reduced_radius,
            pp.effective_modulus,
            p.surface_energy_gamma,
        );
        let _ = writeln!(
            w,
            "# pair 1 1: p_y = 2E*a_y/(pi R) - sqrt(2wE*/(pi a_y)) = {} Pa; textbook v_y = {} m/s",
            num(py),
            num(units::thornton_ning_yield_velocity(
                py,
                pp.reduced_radius,
                pp.effective_modulus,
                pp.reduced_mass
            ))
        );
    }
    let mut style = format!("gran model {model}");
    style += match m.sliding {
        Some(Sliding::History(_)) => " tangential history",
        _ => " tangential no_history",
    };
    if let (None, Normal::Hertz(HertzNormal { cohesion: Some(c) })) = (tn, m.normal) {
        let pp = PairProperties::mix(&mat, scene.bodies[0].radius, &mat, scene.bodies[0].radius);
        let _ = writeln!(w, "# cohesionEnergyDensity is a stress k (Pa), not a surface energy: F_coh = -k A(delta) while overlapping; pair 1 1 pull-off (2/3) pi^3 R^2 k^3/E*^2 = {} N", num(match c.kind {
            CohesionKind::Sjkr => 2.0 / 3.0,
            CohesionKind::Sjkr2 => 16.0 / 3.0,
        } * std::f64::consts::PI.powi(3) * pp.reduced_radius.powi(2) * c.energy_density.powi(3) / pp.effective_modulus.powi(2)));
        let _ = writeln!(
            w,
            "fix             m7 all property/global cohesionEnergyDensity peratomtypepair {}",
            per_pair(c.energy_density)
        );
        style += match c.kind {
            CohesionKind::Sjkr => " cohesion sjkr",
            CohesionKind::Sjkr2 => " cohesion sjkr2",
        };
    }
    let rolling = match m.rolling {
        Some(Rolling::Epsd2(Epsd2Rolling { friction })) => Some((
            "epsd2",
            friction,
            "rolling torque spring k_t R^2 capped at mu_r |Fn| R (R reduced radius)",
        )),
        Some(Rolling::Cdt(CdtRolling { friction })) => Some((
            "cdt",
            friction,
            "rolling torque mu_r k_n delta R along the relative spin (R reduced radius)",
        )),
        _ => None,
    };
    if let Some((name, friction, what)) = rolling {
        let _ = writeln!(w, "# {name}: {what}");
        let _ = writeln!(
            w,
            "fix             m8 all property/global coefficientRollingFriction peratomtypepair {}",
            per_pair(friction)
        );
        style += &format!(" rolling_friction {name}");
    }
    let _ = writeln!(w, "pair_style      {style}");
    let _ = writeln!(w, "pair_coeff      * *");
    let _ = writeln!(w, "timestep        {}   # s, the scene's dt", num(dt));
    let _ = writeln!(w);
    deck::write_body_groups(w, scene, "", "");
    let _ = writeln!(w);
    let rsum = plan.two_atom_radius_sum;
    let (defs, mut names) = deck::column_variables(nt, n_atoms, rsum);
    let _ = writeln!(
        w,
        "# output: {output_file} (format: dustmd src/harness/deck.rs); $(...) prints %.20g"
    );
    for d in &defs {
        let _ = writeln!(w, "{d}");
    }
    if torques {
        deck::write_torque_columns(w, &mut names);
    }
    let mut row = "${stp} $(v_t)".to_string();
    for n in &names {
        let _ = write!(row, " $(v_{n})");
    }
    let title = format!("# {} liggghts: {}", deck::OUTPUT_FORMAT, columns.join(" "));
    let _ = writeln!(w, "fix             out all print {print_every} \"{row}\" file {output_file} screen no title \"{title}\"");
    let body_tension = deck::body_tension(nt, n_atoms);
    if body_tension {
        // no `fix vector` in LIGGGHTS: the running maximum of ave/histo's statistics (its 4th
        // value, the largest sample so far, starting from 0), sampled every step
        let _ = writeln!(
            w,
            "fix             tmax all ave/histo 1 1 1 -1 1 1 v_tension ave running   # f_tmax[4]: largest tension between the bodies so far (>= 0)"
        );
    }
    deck::write_run(
        w,
        &plan,
        scene,
        "custom step atoms ke",
        &row,
        if body_tension {
            "# end steps=${stp} max_tension=$(f_tmax[4])"
        } else {
            "# end steps=${stp}"
        },
        opts.reverse_motion_at,
    );
    let dump_file = opts.final_dump.then(|| format!("{name}.dump"));
    if let Some(dump) = &dump_file {
        // no `format float` in this build: one C format for the whole line (id, type, 9 floats)
        let _ = writeln!(
            w,
            "write_dump      all custom {dump} {FINAL_DUMP_COLUMNS} modify sort id format \"%d %d{}\"   # final state: m, m/s, rad/s",
            " %.17g".repeat(9)
        );
    }

    Ok(deck::Deck {
        code: super::run::Code::Liggghts,
        name: name.clone(),
        input_file: format!("in.{name}"),
        input: s,
        data_file: plan.data_file.clone(),
        data: plan.data.to_text(DataWriteOptions { style_hint: false }),
        output_file: plan.output_file.clone(),
        steps,
        print_every,
        dt,
        columns: columns.clone(),
        dump_file,
    })
}
