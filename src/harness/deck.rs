//! What the LAMMPS and LIGGGHTS deck writers share: run length, skin, box margin and the
//! output contract (the columns of the `fix print` file that [`super::parse`] reads back).
//!
//! Output file contract (`<name>.out`, written by `fix print` and two `print … append` lines):
//! ```text
//! # dustmd v1 <code>: step time b1_x b1_y b1_z b1_vx b1_vy b1_vz [b2_...] [fx1 fy1 fz1] [overlap fn1]
//! <one row of numbers every `print_every` steps, step 0 included for LAMMPS>
//! <the final state again as a row>
//! # end steps=<N> [max_tension=<N> max_overlap=<m>]
//! ```
//! SI units: s, m, m/s, N. `bK_*` are the centre of mass position/velocity of body K (its atom
//! type); `fx1..` the total force on atom 1; for a two-atom scene `overlap` = r1 + r2 − |x1 − x2|
//! and `fn1` = f1·(x1 − x2)/|x1 − x2| (normal force on atom 1, repulsive positive), so the
//! tension is −fn1.

use super::error::{HarnessError, Result};
use crate::scene::{Scene, Stop};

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
    (defs, names)
}
