//! What the LAMMPS and LIGGGHTS deck writers share: run length, skin, box margin and the
//! output contract (the columns of the `fix print` file that [`super::parse`] reads back).
//!
//! Output file contract (`<name>.out`, written by `fix print` and two `print … append` lines):
//! ```text
//! # dustmd v1 <code>: step time b1_x b1_y b1_z b1_vx b1_vy b1_vz [b2_...] [fx1 fy1 fz1] [overlap fn1]
//! <one row of numbers every `print_every` steps, step 0 included for LAMMPS>
//! <the final state again as a row>
//! # end steps=<N> [max_tension=<N> [max_overlap=<m>]]
//! ```
//! SI units: s, m, m/s, N. `bK_*` are the centre of mass position/velocity of body K (its atom
//! type); `fx1..` the total force on atom 1; for a two-atom scene `overlap` = r1 + r2 − |x1 − x2|
//! and `fn1` = f1·(x1 − x2)/|x1 − x2| (normal force on atom 1, repulsive positive), so the
//! tension is −fn1. For two bodies of more than two atoms in all, `max_tension` is the largest
//! [`body_tension`] over every step: the net force of body 2 on body 1 along the line of their
//! centres of mass, attraction positive.

use super::error::{HarnessError, Result};
use crate::scene::{Scene, Stop};
use nalgebra::Vector3;

/// Format tag of the first token after `#` in the output file title.
pub const OUTPUT_FORMAT: &str = "dustmd v1";

/// Rows printed by default: at most about this many over the run.
pub const DEFAULT_MAX_ROWS: u64 = 20_000;

pub use crate::output::num;

/// Number of steps a deck runs: `steps`, `round(duration/dt)` (at least 1, as the engine),
/// or `max_steps` for `stop = "separated"` (the codes have no separation test; the rebound
/// velocity is constant once the bodies are apart).
pub fn run_steps(scene: &Scene, dt: f64) -> u64 {
    match scene.run.stop {
        Stop::Steps(n) => n,
        Stop::Duration(d) => ((d / dt).round() as u64).max(1),
        Stop::Separated { max_steps, .. } => max_steps,
    }
}

/// Default print interval: one row per step up to [`DEFAULT_MAX_ROWS`] steps, then sparser.
pub fn default_print_every(steps: u64) -> u64 {
    steps.div_ceil(DEFAULT_MAX_ROWS).max(1)
}

/// Neighbour skin (m): the scene's, or the engine default (0.1 × smallest radius, at least
/// 4 × the largest break distance), so both sides use the same.
pub fn skin(scene: &Scene) -> f64 {
    scene.skin()
}

/// Box margin (m) around the initial centres: 10 largest radii plus twice the distance the
/// fastest particle covers in the run, so no atom leaves the box (LAMMPS `boundary m m m`
/// grows it anyway; LIGGGHTS the same).
pub fn box_margin(scene: &Scene, duration: f64) -> f64 {
    let sys = scene.build_system();
    let vmax = sys
        .particles
        .velocity
        .iter()
        .map(|v| v.norm())
        .fold(0.0, f64::max);
    10.0 * sys.max_radius() + 2.0 * vmax * duration
}

/// Validate a print interval option.
pub fn check_print_every(every: u64) -> Result<u64> {
    if every == 0 {
        return Err(HarnessError::option(
            "print_every",
            "0",
            "an interval >= 1 step",
        ));
    }
    Ok(every)
}

/// Column names of the output file for a scene with `bodies` bodies and `atoms` atoms.
pub fn columns(bodies: usize, atoms: usize) -> Vec<String> {
    let mut c = vec!["step".to_string(), "time".to_string()];
    for b in 1..=bodies {
        for q in ["x", "y", "z", "vx", "vy", "vz"] {
            c.push(format!("b{b}_{q}"));
        }
    }
    if atoms >= 2 {
        c.extend(["fx1", "fy1", "fz1"].map(String::from));
    }
    if atoms == 2 {
        c.extend(["overlap", "fn1"].map(String::from));
    }
    c
}

/// Whether a deck of `bodies` bodies and `atoms` atoms tracks the tension between the bodies
/// (variable `tension`, [`column_variables`]): two bodies of more than two atoms in all.
pub fn body_tension(bodies: usize, atoms: usize) -> bool {
    bodies == 2 && atoms > 2
}

/// Variable definitions (LAMMPS/LIGGGHTS `variable … equal`) behind the columns, one per line,
/// and the names to print in column order (after step and time).
pub fn column_variables(
    bodies: usize,
    atoms: usize,
    radius_sum: Option<f64>,
) -> (Vec<String>, Vec<String>) {
    let mut defs = vec![
        "variable        stp equal step".to_string(),
        "variable        t equal time".to_string(),
    ];
    let mut names = vec![];
    for b in 1..=bodies {
        for (q, f) in [
            ("x", "xcm"),
            ("y", "xcm"),
            ("z", "xcm"),
            ("vx", "vcm"),
            ("vy", "vcm"),
            ("vz", "vcm"),
        ] {
            let dim = &q[q.len() - 1..];
            defs.push(format!("variable        b{b}_{q} equal {f}(b{b},{dim})"));
            names.push(format!("b{b}_{q}"));
        }
    }
    if atoms >= 2 {
        for d in ["x", "y", "z"] {
            defs.push(format!("variable        f{d}1 equal f{d}[1]"));
            names.push(format!("f{d}1"));
        }
    }
    if let (2, Some(rsum)) = (atoms, radius_sum) {
        defs.push("variable        dx equal x[1]-x[2]".into());
        defs.push("variable        dy equal y[1]-y[2]".into());
        defs.push("variable        dz equal z[1]-z[2]".into());
        defs.push("variable        dist equal sqrt(v_dx*v_dx+v_dy*v_dy+v_dz*v_dz)".into());
        defs.push(format!(
            "variable        overlap equal ({})-v_dist   # r1 + r2 - |x1 - x2|, m",
            num(rsum)
        ));
        defs.push(
            "variable        fn1 equal (fx[1]*v_dx+fy[1]*v_dy+fz[1]*v_dz)/v_dist   # normal force on atom 1, N, repulsive > 0"
                .into(),
        );
        defs.push("variable        tension equal -v_fn1".into());
        names.push("overlap".into());
        names.push("fn1".into());
    }
    if body_tension(bodies, atoms) {
        // the force of body 2 on body 1 is the total force on body 1 (its internal forces
        // cancel), `fcm(group, dim)`; the same sums in `harness::cases::engine_trace`
        for d in ["x", "y", "z"] {
            defs.push(format!("variable        sep_{d} equal v_b2_{d}-v_b1_{d}"));
        }
        defs.push(
            "variable        sep equal sqrt(v_sep_x*v_sep_x+v_sep_y*v_sep_y+v_sep_z*v_sep_z)"
                .into(),
        );
        defs.push(
            "variable        tension equal (fcm(b1,x)*v_sep_x+fcm(b1,y)*v_sep_y+fcm(b1,z)*v_sep_z)/v_sep   # force of body 2 on body 1 along the line of centres, N, attraction > 0"
                .into(),
        );
    }
    (defs, names)
}

/// What both deck writers derive from a scene before writing a line: the run length and
/// output cadence, the data file and the names of the files a deck reads and writes.
pub struct DeckPlan {
    /// Time step (s), the scene's.
    pub dt: f64,
    /// Steps the deck runs ([`run_steps`]).
    pub steps: u64,
    /// Output cadence (steps).
    pub print_every: u64,
    /// Number of atoms.
    pub n_atoms: usize,
    /// Number of bodies (= atom types).
    pub n_bodies: usize,
    /// Neighbour skin (m), [`skin`].
    pub skin: f64,
    /// r1 + r2 (m) for a two-atom scene (the overlap and tension columns), else `None`.
    pub two_atom_radius_sum: Option<f64>,
    /// The data file of the initial state.
    pub data: crate::output::data_file::DataFile,
    /// `<name>.data`.
    pub data_file: String,
    /// `<name>.out`.
    pub output_file: String,
    /// Columns of the output file ([`columns`]).
    pub columns: Vec<String>,
    /// The scene's file name, for the header comment.
    pub scene_name: String,
}

impl DeckPlan {
    /// The plan of a deck named `name` (checked by the caller), with an explicit output cadence
    /// or the default one.
    pub fn new(scene: &Scene, name: &str, print_every: Option<u64>) -> Result<DeckPlan> {
        let dt = scene.time_step();
        let steps = run_steps(scene, dt);
        let print_every = match print_every {
            Some(n) => check_print_every(n)?,
            None => default_print_every(steps),
        };
        let data = scene.data_file(box_margin(scene, steps as f64 * dt));
        let n_atoms = data.atoms.len();
        let n_bodies = scene.bodies.len();
        let two_atom_radius_sum =
            (n_atoms == 2).then(|| 0.5 * (data.atoms[0].diameter + data.atoms[1].diameter));
        Ok(DeckPlan {
            dt,
            steps,
            print_every,
            n_atoms,
            n_bodies,
            skin: skin(scene),
            two_atom_radius_sum,
            data,
            data_file: format!("{name}.data"),
            output_file: format!("{name}.out"),
            columns: columns(n_bodies, n_atoms),
            scene_name: scene
                .source
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
        })
    }
}

/// One group per body (`b<K>`, atom type K), velocity-Verlet integration of the free bodies
/// (`integrate_comment` follows the `nve/sphere` fix) and `fix move linear` for the prescribed
/// ones (`move_comment` follows it). The same in both codes.
pub fn write_body_groups(
    w: &mut String,
    scene: &Scene,
    integrate_comment: &str,
    move_comment: &str,
) {
    use std::fmt::Write;
    let mut integrated = vec![];
    for (b, body) in scene.bodies.iter().enumerate() {
        let _ = writeln!(
            w,
            "group           b{} type {}   # body {b}: {} monomer(s)",
            b + 1,
            b + 1,
            body.monomers.len()
        );
        if !body.prescribed {
            integrated.push((b + 1).to_string());
        }
    }
    if !integrated.is_empty() {
        let _ = writeln!(
            w,
            "group           integrated type {}",
            integrated.join(" ")
        );
        let _ = writeln!(
            w,
            "fix             integrate integrated nve/sphere{integrate_comment}"
        );
    }
    for (b, body) in scene.bodies.iter().enumerate() {
        if body.prescribed {
            let v = body.velocity;
            let _ = writeln!(
                w,
                "fix             move_b{} b{} move linear {} {} {} units box   # prescribed motion, m/s{move_comment}",
                b + 1,
                b + 1,
                num(v.x),
                num(v.y),
                num(v.z)
            );
        }
    }
}

/// The run and its trailer: thermo output, `run`, then the final row and the `# end` line
/// appended to the output file (the contract above). With `reverse_at = Some(n)` (0 < n <
/// steps) the prescribed bodies move with their velocity for n steps and with the opposite one
/// for the rest (`run n`, each `fix move_b<K>` redefined with −v, `run steps − n`): a
/// load–unload cycle (the engine does the same, [`crate::harness::cases::engine_trace`]).
pub fn write_run(
    w: &mut String,
    plan: &DeckPlan,
    scene: &Scene,
    thermo_style: &str,
    row: &str,
    end_line: &str,
    reverse_at: Option<u64>,
) {
    use std::fmt::Write;
    let output_file = &plan.output_file;
    let _ = writeln!(w, "thermo          {}", (plan.steps / 10).max(1));
    let _ = writeln!(w, "thermo_style    {thermo_style}");
    match reverse_at {
        Some(n) if n > 0 && n < plan.steps => {
            let _ = writeln!(w, "run             {n}");
            for (b, body) in scene.bodies.iter().enumerate() {
                if body.prescribed {
                    // 0 − v, not −v: a zero component stays 0 (no `-0` in the deck)
                    let v = Vector3::zeros() - body.velocity;
                    let _ = writeln!(w, "unfix           move_b{}", b + 1);
                    let _ = writeln!(
                        w,
                        "fix             move_b{} b{} move linear {} {} {} units box   # reversed after {n} steps, m/s",
                        b + 1,
                        b + 1,
                        num(v.x),
                        num(v.y),
                        num(v.z)
                    );
                }
            }
            let _ = writeln!(w, "run             {}", plan.steps - n);
        }
        _ => {
            let _ = writeln!(w, "run             {}", plan.steps);
        }
    }
    let _ = writeln!(w, "unfix           out");
    let _ = writeln!(
        w,
        "print           \"{row}\" append {output_file} screen no"
    );
    let _ = writeln!(
        w,
        "print           \"{end_line}\" append {output_file} screen no"
    );
}

/// The torque on atom 1 as three more output columns `tx1 ty1 tz1` (N m), the same lines in
/// both codes' decks (`compute property/atom tqx` …).
pub fn write_torque_columns(w: &mut String, names: &mut Vec<String>) {
    use std::fmt::Write as _;
    for d in ["x", "y", "z"] {
        let _ = writeln!(
            w,
            "compute         tq{d} all property/atom tq{d}   # torque, N m"
        );
        let _ = writeln!(w, "variable        t{d}1 equal c_tq{d}[1]");
        names.push(format!("t{d}1"));
    }
}

/// A deck name becomes file names: letters, digits, `_`, `-`, `.` only.
pub fn check_name(name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.');
    if ok {
        Ok(())
    } else {
        Err(HarnessError::option(
            "name",
            format!("`{name}`"),
            "letters, digits, '_', '-', '.' (not leading), used in in.<name> and <name>.data",
        ))
    }
}

/// A written deck (text only; `dustmd decks` writes it to disk), LAMMPS or LIGGGHTS.
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    /// The code it is written for.
    pub code: super::run::Code,
    /// Deck name.
    pub name: String,
    /// `in.<name>`.
    pub input_file: String,
    /// Input script text.
    pub input: String,
    /// `<name>.data`.
    pub data_file: String,
    /// Data file text.
    pub data: String,
    /// `<name>.out`, written by the run (format: this module's contract).
    pub output_file: String,
    /// Steps run.
    pub steps: u64,
    /// Print interval (steps).
    pub print_every: u64,
    /// Time step (s).
    pub dt: f64,
    /// Output columns.
    pub columns: Vec<String>,
    /// `<name>.dump` (final state of every atom) when asked for (LAMMPS only).
    pub dump_file: Option<String>,
}

impl Deck {
    /// (file name, text) of the files to write: the input script and the data file.
    /// (Outputs the run writes: [`Self::output_file`] and [`Self::dump_file`].)
    pub fn files(&self) -> Vec<(String, String)> {
        vec![
            (self.input_file.clone(), self.input.clone()),
            (self.data_file.clone(), self.data.clone()),
        ]
    }

    /// Run this deck in its code (temporary directory, timeout) and parse its output file.
    pub fn run(
        &self,
        opts: &super::run::RunOptions,
    ) -> Result<(super::run::CodeRun, super::parse::DeckOutput)> {
        let mut expected = vec![self.output_file.as_str()];
        if let Some(d) = &self.dump_file {
            expected.push(d);
        }
        let run =
            super::run::run_code(self.code, &self.files(), &self.input_file, &expected, opts)?;
        let out = super::parse::DeckOutput::read(&run.dir.join(&self.output_file))?;
        Ok((run, out))
    }
}
