//! LAMMPS deck writer: a scene as an input script for LAMMPS 29 Sep 2021 (Debian
//! 20220106.git7586adbb6a+ds1-2+b2), `units si`, `atom_style sphere`, `pair_style granular`,
//! plus the `atom_style sphere` data file of the scene's initial state.
//!
//! Only the effects the scene enables are written, except the lines LAMMPS makes mandatory:
//! `pair granular` always needs a tangential model, so a scene without sliding gets
//! `tangential linear_history 0.0 0.0 0.0` (zero stiffness, damping and friction: no force).
//! Supported slots: normal `jkr` (`detach = "force"`, the LAMMPS rule) and `hertz`
//! (`hertz/material`); damping `none`/`constant` (`damping velocity`) and `viscoelastic`
//! (`damping viscoelastic`, η_n0 = η/m*); sliding `mindlin`; rolling `sds`; twisting
//! `marshall`/`sds`. A `wada` slot or `detach = "displacement"` is refused, naming the slot.
//!
//! Defects of this build worked around (README, "Reference builds"):
//! - the JKR neighbour cutoff is r_i + r_j − δ_po (`pulloff_distance` is negative and is added,
//!   pair_granular.cpp `init_one`), so contacts stretched past touching survive only through
//!   the skin: the skin must be well above 2δ_po (the writer refuses < 4δ_po);
//! - an unset mixed type pair is not JKR: `init_one` mixes its coefficients but never sets its
//!   model, which reads as HOOKE (F = (4/3)E*δ, no adhesion; measured +7.41 N instead of
//!   −1.44e-8 N at δ = 2e-10 m): every pair `i j` gets its own `pair_coeff`;
//! - JKR with `tangential linear_nohistory` crashes ("Neighbor history overflow");
//! - `compute pair/local` reports zero force for tensile JKR contacts: the deck reads per-atom
//!   forces (`fx[1]`) instead;
//! - `units si` defaults to a 1 mm skin: `neighbor` is always explicit, with
//!   `neigh_modify delay 0 every 1 check yes`; `newton off`, `comm_modify vel yes` (history);
//!   `atom_modify map array sort 0 0.0` (atom lookup by id, no reordering).

use super::deck::{self, num};
use super::error::{HarnessError, Result};
use super::units;
use crate::contact::{
    Detach, JkrNormal, MarshallTwisting, MindlinSliding, Normal, Rolling, SdsRolling, SdsTwisting,
    Sliding, Twisting,
};
use crate::material::PairProperties;
use crate::output::data_file::DataWriteOptions;
use crate::scene::Scene;
use std::fmt::Write as _;

/// Options of the LAMMPS deck.
#[derive(Debug, Clone, PartialEq)]
pub struct LammpsDeckOptions {
    /// Deck name: files `in.<name>`, `<name>.data`, output `<name>.out`.
    pub name: String,
    /// Print a row every this many steps; `None`: [`deck::default_print_every`].
    pub print_every: Option<u64>,
    /// Also print the torque on atom 1 (`tx1 ty1 tz1`, N m, after the other columns) for decks
    /// of two or more atoms.
    pub torques: bool,
    /// Write the final state of every atom to `<name>.dump` (`write_dump … custom`, columns
    /// [`FINAL_DUMP_COLUMNS`], 17 significant digits, sorted by id).
    pub final_dump: bool,
    /// Write a trajectory `<name>.lammpstrj` every this many steps (and at step 0): a LAMMPS
    /// text dump with columns [`crate::output::dump::LAMMPS_COLUMNS`], sorted by id, 17
    /// significant digits, with `ITEM: UNITS` and `ITEM: TIME` (what `dustmd analyse` reads).
    pub trajectory_every: Option<u64>,
    /// Reverse the prescribed bodies' velocities after this many steps (load, then unload).
    pub reverse_motion_at: Option<u64>,
}

/// Columns of the final dump (`final_dump`): SI units (m, m/s, rad/s).
pub const FINAL_DUMP_COLUMNS: &str = "id type x y z vx vy vz omegax omegay omegaz";

impl LammpsDeckOptions {
    /// Options with a name and the default print interval.
    pub fn named(name: &str) -> Self {
        LammpsDeckOptions {
            name: name.to_string(),
            print_every: None,
            torques: false,
            final_dump: false,
            trajectory_every: None,
            reverse_motion_at: None,
        }
    }
}

/// A written LAMMPS deck (text only; see `dustmd decks` for writing it to disk).
pub type LammpsDeck = deck::Deck;

fn unsupported(scene: &Scene, slot: &str, message: impl Into<String>, valid: &str) -> HarnessError {
    HarnessError::Unsupported {
        code: "LAMMPS",
        scene: scene.source.clone(),
        slot: slot.to_string(),
        message: message.into(),
        valid: valid.to_string(),
    }
}

/// Check that LAMMPS 29 Sep 2021 can express the scene's model; the error names the slot.
pub fn check_model(scene: &Scene) -> Result<()> {
    let m = &scene.model;
    // the normal laws with a LAMMPS mapping (the `normal` line of `write_lammps_deck`)
    if !matches!(m.normal, Normal::Jkr(_) | Normal::Hertz(_)) {
        return Err(unsupported(
            scene,
            "model.normal",
            format!(
                "`{}` is not a pair_style granular normal model of LAMMPS 29 Sep 2021 (write the LIGGGHTS deck)",
                m.normal.kind()
            ),
            "kind = \"jkr\" (detach = \"force\") or \"hertz\"",
        ));
    }
    lammps_damping(scene, 1.0)?;
    if let Normal::Jkr(JkrNormal {
        detach: Detach::Displacement,
    }) = m.normal
    {
        return Err(unsupported(
            scene,
            "model.normal.detach",
            "\"displacement\" (break at -delta_c) cannot be expressed: LAMMPS `jkr` breaks at the force minimum",
            "detach = \"force\"",
        ));
    }
    if let Normal::Hertz(crate::contact::HertzNormal { cohesion: Some(_) }) = m.normal {
        return Err(unsupported(
            scene,
            "model.normal.cohesion",
            "sjkr/sjkr2 cohesion is LIGGGHTS-only (pair_style granular has no cohesion added to hertz; write the LIGGGHTS deck)",
            "no cohesion (kind = \"hertz\" alone)",
        ));
    }
    if let Some(Sliding::History(_)) = m.sliding {
        return Err(unsupported(
            scene,
            "model.sliding",
            "`history` is LIGGGHTS' tangential model (increment-then-project, no damping in the cap): no LAMMPS equivalent (write the LIGGGHTS deck)",
            "kind = \"mindlin\" or no sliding slot",
        ));
    }
    if let Some(Rolling::Epsd2(_) | Rolling::Cdt(_)) = m.rolling {
        return Err(unsupported(
            scene,
            "model.rolling",
            "`epsd2`/`cdt` are LIGGGHTS' rolling models (capped torque spring / constant directional torque): no LAMMPS equivalent (write the LIGGGHTS deck)",
            "kind = \"sds\" or no rolling slot",
        ));
    }
    if let Some(Sliding::Wada(_)) = m.sliding {
        return Err(unsupported(
            scene,
            "model.sliding",
            "`wada` (contact pointers) has no LAMMPS equivalent",
            "kind = \"mindlin\" or no sliding slot",
        ));
    }
    if let Some(Rolling::Wada(_)) = m.rolling {
        return Err(unsupported(
            scene,
            "model.rolling",
            "`wada` (contact pointers) has no LAMMPS equivalent",
            "kind = \"sds\" or no rolling slot",
        ));
    }
    // the sliding and rolling laws with a LAMMPS mapping (the `tangential` and `rolling` words
    // of `write_lammps_deck`)
    match m.sliding {
        None | Some(Sliding::Mindlin(_)) => {}
        Some(s) => {
            return Err(unsupported(
                scene,
                "model.sliding",
                format!("`{}` has no LAMMPS equivalent", s.kind()),
                "kind = \"mindlin\" or no sliding slot",
            ))
        }
    }
    match m.rolling {
        None | Some(Rolling::Sds(_)) => {}
        Some(r) => {
            return Err(unsupported(
                scene,
                "model.rolling",
                format!("`{}` has no LAMMPS equivalent", r.kind()),
                "kind = \"sds\" or no rolling slot",
            ))
        }
    }
    match m.twisting {
        // the twisting laws with a LAMMPS mapping (the `twisting` words of `write_lammps_deck`)
        Some(t) if !matches!(t, Twisting::Marshall(_) | Twisting::Sds(_)) => {
            return Err(unsupported(
                scene,
                "model.twisting",
                format!("`{}` has no LAMMPS equivalent", t.kind()),
                "kind = \"marshall\" (with sliding mindlin) or \"sds\"",
            ))
        }
        Some(Twisting::Marshall(MarshallTwisting))
            if !matches!(m.sliding, Some(Sliding::Mindlin(_))) =>
        {
            return Err(unsupported(
                scene,
                "model.twisting",
                "`marshall` takes its coefficients from the sliding slot",
                "sliding = { kind = \"mindlin\", ... }",
            ))
        }
        _ => {}
    }
    if let Err((field, valid)) = scene.material.validate() {
        return Err(unsupported(
            scene,
            &format!("material.{field}"),
            "out of range",
            valid,
        ));
    }
    Ok(())
}

/// The LAMMPS damping form and coefficient of the scene's damping law for a pair of reduced
/// mass `reduced_mass` (kg) ([`units::lammps_damping`]); refused, naming `model.damping`, for a
/// law without a LAMMPS form.
fn lammps_damping(scene: &Scene, reduced_mass: f64) -> Result<(units::LammpsDampingForm, f64)> {
    units::lammps_damping(&scene.model.damping, reduced_mass).ok_or_else(|| {
        unsupported(
            scene,
            "model.damping",
            format!(
                "`{}` is not a pair_style granular damping model of LAMMPS 29 Sep 2021",
                scene.model.damping.kind()
            ),
            "kind = \"none\", \"viscoelastic\" or \"constant\"",
        )
    })
}

/// Write the LAMMPS deck of a scene.
pub fn write_lammps_deck(scene: &Scene, opts: &LammpsDeckOptions) -> Result<LammpsDeck> {
    check_model(scene)?;
    deck::check_name(&opts.name)?;
    let plan = deck::DeckPlan::new(scene, &opts.name, opts.print_every)?;
    let (dt, steps, print_every) = (plan.dt, plan.steps, plan.print_every);
    let mat = scene.material;
    let (n_atoms, n_bodies, skin) = (plan.n_atoms, plan.n_bodies, plan.skin);
    // the largest pull-off distance over body pairs (JKR only)
    let pulloff = scene.resolve_model().max_break_distance();
    if skin < 4.0 * pulloff {
        return Err(unsupported(
            scene,
            "run.skin",
            format!(
                "{} m is below 4 x the JKR pull-off distance {} m: LAMMPS sets the JKR neighbour cutoff to r_i + r_j - delta_po and loses stretched contacts",
                num(skin),
                num(pulloff)
            ),
            "skin >= 4 delta_po (default 0.1 r)",
        ));
    }
    let name = &opts.name;
    let (data_file, output_file, scene_name) =
        (&plan.data_file, &plan.output_file, &plan.scene_name);
    let mut columns = plan.columns.clone();
    let torques = opts.torques && n_atoms >= 2;
    if torques {
        columns.extend(["tx1", "ty1", "tz1"].map(String::from));
    }
    let dump_file = opts.final_dump.then(|| format!("{name}.dump"));

    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(w, "# dustmd deck for LAMMPS 29 Sep 2021 - Update 2 (Debian lammps 20220106.git7586adbb6a+ds1-2+b2)");
    let _ = writeln!(
        w,
        "# scene: {scene_name}; run: lmp -in in.{name}   (output: {output_file})"
    );
    let _ = writeln!(
        w,
        "# SI units throughout (units si): m, kg, s, N, Pa, J/m^2."
    );
    let _ = writeln!(w, "units           {}", units::UNIT_STYLE);
    let _ = writeln!(w, "atom_style      sphere");
    let _ = writeln!(
        w,
        "atom_modify     map array sort 0 0.0   # look atoms up by id (fx[1]); no spatial sorting"
    );
    let _ = writeln!(w, "boundary        m m m                  # open, shrink-wrapped with the data file box as minimum");
    let _ = writeln!(
        w,
        "newton          off                    # pair granular with contact history"
    );
    let _ = writeln!(w, "comm_modify     vel yes                # ghost atoms carry velocities (pair granular needs them)");
    let _ = writeln!(w, "read_data       {data_file}");
    let _ = writeln!(w);
    let _ = writeln!(w, "pair_style      granular");
    let nt = n_bodies;
    let _ = writeln!(
        w,
        "# E = {} Pa, nu = {} per type (LAMMPS mixes E* = {} Pa itself); gamma = {} J/m^2 (one surface)",
        num(mat.youngs_modulus),
        num(mat.poisson_ratio),
        num(units::effective_modulus(mat.youngs_modulus, mat.poisson_ratio, mat.youngs_modulus, mat.poisson_ratio)),
        num(mat.surface_energy),
    );
    let _ = writeln!(w, "{}", damping_comment(scene));
    match scene.model.sliding {
        Some(Sliding::Mindlin(MindlinSliding {
            stiffness: None, ..
        })) => {
            let _ = writeln!(
                w,
                "# tangential mindlin NULL = 8G* = {} Pa (times the contact radius a)",
                num(units::mindlin_null_stiffness(
                    mat.youngs_modulus,
                    mat.poisson_ratio
                ))
            );
        }
        Some(_) => {}
        None => {
            let _ = writeln!(
                w,
                "# no sliding slot in the scene, but pair granular requires a tangential model:"
            );
            let _ = writeln!(
                w,
                "# linear_history with zero stiffness, damping and friction exerts no force"
            );
            let _ = writeln!(w, "# (not linear_nohistory: with jkr it crashes this build, \"Neighbor history overflow\")");
        }
    }
    if nt > 1 {
        let _ = writeln!(w, "# every type pair i j is set explicitly: LAMMPS 29Sep2021 never sets the model of an unset mixed pair (it runs as hooke, no adhesion)");
    }
    for i in 0..nt {
        for j in i..nt {
            let ri = scene.bodies[i].radius;
            let rj = scene.bodies[j].radius;
            let pp = PairProperties::mix(&mat, ri, &mat, rj);
            let (form, eta_n0) = lammps_damping(scene, pp.reduced_mass)?;
            let normal = match scene.model.normal {
                Normal::Jkr { .. } => format!(
                    "jkr {} {} {} {}",
                    num(mat.youngs_modulus),
                    num(eta_n0),
                    num(mat.poisson_ratio),
                    num(units::lammps_jkr_cohesion(mat.surface_energy))
                ),
                // (other laws are refused by `check_model`)
                _ => format!(
                    "hertz/material {} {} {}",
                    num(mat.youngs_modulus),
                    num(eta_n0),
                    num(mat.poisson_ratio)
                ),
            };
            let tangential = match scene.model.sliding {
                Some(Sliding::Mindlin(MindlinSliding {
                    stiffness,
                    damping_ratio,
                    friction,
                })) => format!(
                    "tangential mindlin {} {} {}",
                    stiffness.map(num).unwrap_or_else(|| "NULL".into()),
                    num(damping_ratio),
                    num(friction)
                ),
                _ => "tangential linear_history 0.0 0.0 0.0".to_string(),
            };
            let mut line = format!(
                "pair_coeff      {} {} {normal} damping {} {tangential}",
                i + 1,
                j + 1,
                form.keyword()
            );
            if let Some(Rolling::Sds(SdsRolling {
                stiffness,
                damping,
                friction,
            })) = scene.model.rolling
            {
                let _ = write!(
                    line,
                    " rolling sds {} {} {}",
                    num(stiffness),
                    num(damping),
                    num(friction)
                );
            }
            match scene.model.twisting {
                Some(Twisting::Marshall(MarshallTwisting)) => line.push_str(" twisting marshall"),
                Some(Twisting::Sds(SdsTwisting {
                    stiffness,
                    damping,
                    friction,
                })) => {
                    let _ = write!(
                        line,
                        " twisting sds {} {} {}",
                        num(stiffness),
                        num(damping),
                        num(friction)
                    );
                }
                _ => {}
            }
            let _ = writeln!(w, "{line}");
        }
    }
    let _ = writeln!(w);
    let _ = writeln!(
        w,
        "neighbor        {} bin   # skin, m{}",
        num(skin),
        if pulloff > 0.0 {
            format!(
                " (JKR pull-off distance {} m; cutoff is r_i + r_j - delta_po in this build)",
                num(pulloff)
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(w, "neigh_modify    delay 0 every 1 check yes");
    let _ = writeln!(w, "timestep        {}   # s, the scene's dt", num(dt));
    let _ = writeln!(w);
    deck::write_body_groups(
        w,
        scene,
        "   # velocity Verlet, I = 0.4 m r^2",
        " (omega kept from the data file)",
    );
    let _ = writeln!(w);
    let rsum = plan.two_atom_radius_sum;
    let (defs, mut names) = deck::column_variables(n_bodies, n_atoms, rsum);
    let _ = writeln!(
        w,
        "# output: {output_file} (format: dustmd src/harness/deck.rs)"
    );
    for d in &defs {
        let _ = writeln!(w, "{d}");
    }
    if torques {
        deck::write_torque_columns(w, &mut names);
    }
    let row = row_format(&names);
    let title = format!("# {} lammps: {}", deck::OUTPUT_FORMAT, columns.join(" "));
    if rsum.is_some() {
        let _ = writeln!(
            w,
            "fix             tmax all vector 1 v_tension   # every step, for the maximum tension"
        );
        let _ = writeln!(w, "fix             omax all vector 1 v_overlap");
    }
    let body_tension = deck::body_tension(n_bodies, n_atoms);
    if body_tension {
        let _ = writeln!(
            w,
            "fix             tmax all vector 1 v_tension   # every step, for the maximum tension between the bodies"
        );
    }
    let _ = writeln!(w, "fix             out all print {print_every} \"{row}\" file {output_file} screen no title \"{title}\"");
    if let Some(every) = opts.trajectory_every {
        let cols = crate::output::dump::LAMMPS_COLUMNS;
        let _ = writeln!(
            w,
            "dump            traj all custom {every} {name}.lammpstrj {cols}   # m, m/s, rad/s: dustmd analyse {name}.lammpstrj"
        );
        let _ = writeln!(
            w,
            "dump_modify     traj sort id format float %.17g units yes time yes"
        );
    }
    let end = if rsum.is_some() {
        "# end steps=$(step) max_tension=$(max(f_tmax):%.17g) max_overlap=$(max(f_omax):%.17g)"
    } else if body_tension {
        "# end steps=$(step) max_tension=$(max(f_tmax):%.17g)"
    } else {
        "# end steps=$(step)"
    };
    deck::write_run(
        w,
        &plan,
        scene,
        "custom step time ke",
        &row,
        end,
        opts.reverse_motion_at,
    );
    if let Some(dump) = &dump_file {
        let _ = writeln!(
            w,
            "write_dump      all custom {dump} {FINAL_DUMP_COLUMNS} modify sort id format float %.17g   # final state: m, m/s, rad/s"
        );
    }

    Ok(deck::Deck {
        code: super::run::Code::Lammps,
        name: name.clone(),
        input_file: format!("in.{name}"),
        input: s,
        data_file: plan.data_file.clone(),
        data: plan.data.to_text(DataWriteOptions { style_hint: true }),
        output_file: plan.output_file.clone(),
        steps,
        print_every,
        dt,
        columns,
        dump_file,
    })
}

/// One output row: step, then every column variable with 17 significant digits (exact).
fn row_format(names: &[String]) -> String {
    let mut r = "$(v_stp) $(v_t:%.17g)".to_string();
    for n in names {
        let _ = write!(r, " $(v_{n}:%.17g)");
    }
    r
}

fn damping_comment(scene: &Scene) -> String {
    use crate::contact::{ConstantDamping, Damping, ViscoelasticDamping};
    match scene.model.damping {
        Damping::None => "# damping: none in the scene -> damping velocity with coefficient 0".into(),
        Damping::Constant(ConstantDamping { coefficient }) => format!(
            "# damping: constant c = {} kg/s -> damping velocity, eta_n0 = c (F = -eta_n0 v_n)",
            num(coefficient)
        ),
        Damping::Viscoelastic(ViscoelasticDamping { eta }) => format!(
            "# damping: viscoelastic eta = {} kg/(m s) -> damping viscoelastic, eta_n0 = eta/m* of each type pair, 1/(m s) (F = -eta_n0 a m* v_n)",
            num(eta),
        ),
        // (a law without a LAMMPS form is refused by `check_model`)
        #[allow(unreachable_patterns)]
        _ => format!("# damping: {}", scene.model.damping.kind()),
    }
}
