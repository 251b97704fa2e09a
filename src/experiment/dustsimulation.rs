//! The collision protocol of the recorded DustSimulation cases (results of the original C++
//! code of the Wada/Seizinger model on exact initial states; `reference_inputs/dustsimulation/`,
//! its README gives model and protocol), run with dustmd's `seizinger_silicate` model with the
//! original code's twisting shear G/2. SI units; energies of the result in F_c δ_c.
//!
//! Protocol: dt = 1e-10 s; checked every 0.1 µs; separated when for 2 µs in a row the
//! second-largest fragment holds ≥ 0.2 N monomers, the two largest recede and no pair between
//! them is in contact or closer than 10 nm (surface gap); otherwise run to 40 µs. Outcome,
//! e_v and e with rotation of the two largest fragments as in [`crate::fragments`]; the
//! dissipation channels are taken at t = 2 µs.

use crate::contact::TwistShear;
use crate::engine::observe::Dissipation;
use crate::engine::pipeline::{Stop, StopReason};
use crate::engine::simulation::{Backend, RunOptions, Simulation};
use crate::error::{Error, Result};
use crate::experiment::aggregate_collision::{labels, Interface};
use crate::fragments::{self, OutcomeThresholds};
use crate::scene::Scene;
use serde::Serialize;
use std::path::Path;

/// Time step of the recorded runs (s).
pub const DT: f64 = 1e-10;
/// Interval of the checks (s).
pub const CHECK_INTERVAL: f64 = 1e-7;
/// Separated: apart at this many consecutive checks, i.e. for 2 µs from the first of them.
pub const APART_CHECKS: u64 = 21;
/// Longest run (s).
pub const T_MAX: f64 = 4e-5;
/// Time of the channel snapshot (s).
pub const T_CHANNELS: f64 = 2e-6;
/// Surface gap between the two largest fragments that counts as apart (m).
pub const APART_GAP: f64 = 1e-8;

/// What one run gave, in the columns of the recorded `results.csv`.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceRun {
    pub outcome: String,
    /// Sizes of the two largest fragments.
    pub s1: usize,
    pub s2: usize,
    pub e_v: f64,
    pub e_incl_rot: f64,
    pub contacts_t0: usize,
    pub contacts_end: usize,
    pub created: u64,
    pub broken: u64,
    /// First contact between the bodies and the end of the run (s).
    pub t_first_touch: f64,
    pub t_end: f64,
    /// "separated" or "tmax".
    pub stop: String,
    /// ½ μ v² in F_c δ_c.
    pub e_in_fcdc: f64,
    /// Dissipated energy per channel at t = 2 µs in F_c δ_c (`contact` = hysteresis).
    pub t2us: Dissipation,
}

/// The scene of a recorded case: the data file's two atom types as the two bodies.
pub fn scene(data: &Path, shear: TwistShear) -> Result<Scene> {
    let shear = match shear {
        TwistShear::Reduced => "reduced",
        TwistShear::Half => "half",
        TwistShear::Full => "full",
    };
    let text = format!(
        "version = 1\npreset = \"seizinger_silicate\"\n[model]\n\
         twisting = {{ kind = \"wada\", modifier = 1.0, shear = \"{shear}\" }}\n\
         [[bodies]]\nlammps_data = \"{}\"\n[run]\ndt = {DT:e}\nduration = {T_MAX:e}\n",
        data.display()
    );
    Scene::from_str(&text, &data.with_extension("toml"))
}

/// Run the protocol on `scene` (two bodies) at time step `dt` (s).
pub fn run(scene: &Scene, dt: f64) -> Result<ReferenceRun> {
    let mut sim = Simulation::new(scene.build_system(), RunOptions::new(dt, Backend::Serial))?;
    let p = &sim.system.particles;
    let n = p.len();
    let n_a = p.body.iter().filter(|&&b| b == 0).count();
    if n_a == 0 || n_a == n || p.body[..n_a].iter().any(|&b| b != 0) {
        return Err(Error::param(
            "bodies",
            "the scene does not hold two bodies, the first before the second",
            "a data file with atom types 1 and 2",
        ));
    }
    let mass: f64 = p.mass.iter().sum();
    let m_a: f64 = p.mass[..n_a].iter().sum();
    let mu = m_a * (mass - m_a) / mass;
    let com_velocity = |from: usize, to: usize| {
        let m: f64 = p.mass[from..to].iter().sum();
        (from..to).fold(nalgebra::Vector3::zeros(), |s, k| {
            s + p.mass[k] * p.velocity[k]
        }) / m
    };
    let v = (com_velocity(0, n_a) - com_velocity(n_a, n)).norm();
    let fc_dc = crate::theory::report(&scene.material).energy_unit;
    let contacts_t0 = sim.contacts.active_count();
    let t_channels_step = (T_CHANNELS / dt).round() as u64;
    let max_steps = (T_MAX / dt).round() as u64;
    let check_steps = ((CHECK_INTERVAL / dt).round() as u64).max(1);
    let thresholds = OutcomeThresholds::default();
    let mut interface = Interface::default();
    let mut t2us = None;
    let mut apart = 0u64;
    let separated = |sim: &Simulation| -> Option<StopReason> {
        interface.observe(sim);
        if sim.step == t_channels_step {
            t2us = Some(sim.dissipated);
        }
        if !sim.step.is_multiple_of(check_steps) {
            return None;
        }
        let lab = labels(sim);
        let sizes = fragment_sizes(&lab);
        let p = &sim.system.particles;
        let is_apart =
            sizes.len() >= 2 && sizes[1] as f64 >= thresholds.bounce_second * n as f64 && {
                let members =
                    |l: usize| -> Vec<usize> { (0..n).filter(|&k| lab[k] == l).collect() };
                let (a, b) = (
                    fragments::fragment(p, &members(0)),
                    fragments::fragment(p, &members(1)),
                );
                let receding = (a.com - b.com).dot(&(a.velocity - b.velocity)) > 0.0;
                receding
                    && !(0..sim.contacts.len()).any(|k| {
                        let (i, j) = (sim.contacts.i()[k] as usize, sim.contacts.j()[k] as usize);
                        let across = (lab[i] == 0 && lab[j] == 1) || (lab[i] == 1 && lab[j] == 0);
                        across
                            && (sim.contacts.active[k]
                                || (p.position[i] - p.position[j]).norm()
                                    - p.radius[i]
                                    - p.radius[j]
                                    < APART_GAP)
                    })
            };
        apart = if is_apart { apart + 1 } else { 0 };
        (apart >= APART_CHECKS).then_some("separated")
    };
    let stop = sim.run_until(
        Stop::When {
            max_steps,
            at_limit: "tmax",
            predicate: Box::new(separated),
        },
        &mut [],
    )?;
    let lab = labels(&sim);
    let c = fragments::classify(&lab, &sim.system.particles.body, &thresholds);
    let (mut e_v, mut e_incl_rot) = (f64::NAN, f64::NAN);
    if c.outcome == fragments::Outcome::Bounce {
        let members = |l: usize| -> Vec<usize> { (0..n).filter(|&k| lab[k] == l).collect() };
        let p = &sim.system.particles;
        let r = fragments::restitution(
            &fragments::fragment(p, &members(0)),
            &fragments::fragment(p, &members(1)),
            v,
            0.0,
            mu,
        );
        (e_v, e_incl_rot) = (r.e_v, r.e);
    }
    let d = t2us.unwrap_or(sim.dissipated);
    let per = |x: f64| x / fc_dc;
    Ok(ReferenceRun {
        outcome: c.outcome.name().to_string(),
        s1: c.sizes.first().copied().unwrap_or(0),
        s2: c.sizes.get(1).copied().unwrap_or(0),
        e_v,
        e_incl_rot,
        contacts_t0,
        contacts_end: sim.contacts.active_count(),
        created: sim.contacts_made,
        broken: sim.contacts_broken,
        t_first_touch: interface.first_made.unwrap_or(f64::NAN),
        t_end: sim.time,
        stop: stop.to_string(),
        e_in_fcdc: per(0.5 * mu * v * v),
        t2us: d.map(per),
    })
}

/// Fragment sizes by label (labels are numbered by decreasing size).
fn fragment_sizes(labels: &[usize]) -> Vec<usize> {
    let mut sizes = vec![0usize; labels.iter().max().map_or(0, |m| m + 1)];
    for &l in labels {
        sizes[l] += 1;
    }
    sizes
}
