//! `dustmd bench --vs-lammps`: the same scene, model and dt in dustmd and in serial `lmp`
//! (from the deck the harness writes), monomer-steps per second side by side in one run; and
//! the 2-thread rate against the machine's own ceiling (two independent 1-thread runs at once).
//!
//! Scene: two compact hcp lattice aggregates (φ ≈ 0.59, the reference deck's 20 % removal),
//! ~1030 silica monomers each, colliding at 0.1 m/s, JKR (detach = force) + mindlin + sds +
//! marshall (preset `lammps_silica`), dt = 5e-11 s, skin 1e-7 m (the reference decks'). The deck's
//! data file is written once; lmp reads it, and dustmd's scene takes its bodies from it.

use super::lammps::{write_lammps_deck, LammpsDeckOptions};
use super::run::RunOptions as CodeRunOptions;
use crate::aggregate::{self, Geometry, Kind, Packing, Size, Spec};
use crate::engine::forces::KernelChoice;
use crate::engine::simulation::{Backend, RunOptions, Simulation};
use crate::error::{Error, Result};
use crate::scene::{Body, RunSpec, Scene, Stop, TimeStep};
use nalgebra::Vector3;
use serde::Serialize;
use std::time::Instant;

/// Result of the side-by-side benchmark.
#[derive(Debug, Clone, Serialize)]
pub struct VsLammps {
    pub monomers: usize,
    pub contacts: u32,
    pub steps: u64,
    pub dt: f64,
    /// dustmd, 1 thread (monomer-steps/s).
    pub dustmd_1_thread: f64,
    /// serial `lmp` from its "Loop time" line (monomer-steps/s).
    pub lammps_serial: f64,
    /// Alternating rounds (the fastest of each side is kept).
    pub rounds: usize,
    /// dustmd 1 thread / lmp serial.
    pub ratio_vs_lammps: f64,
    /// dustmd, 1 thread, without the energy booking (`KernelChoice::Unbooked`: the same
    /// trajectory; LAMMPS books no energy channels either) (monomer-steps/s).
    pub dustmd_1_thread_unbooked: f64,
    /// The unbooked rate / lmp serial.
    pub ratio_unbooked_vs_lammps: f64,
    /// dustmd, 2 threads (monomer-steps/s).
    pub dustmd_2_threads: f64,
    /// Two independent 1-thread dustmd runs at once, summed (the machine's ceiling).
    pub ceiling_two_runs: f64,
    /// dustmd 2 threads / ceiling.
    pub fraction_of_ceiling: f64,
    /// dustmd, 1 thread, booked, with the lane kernel switched off (the scalar kernel)
    /// (monomer-steps/s).
    pub dustmd_1_thread_lanes_off: f64,
    /// dustmd 1 thread (lanes on, where the CPU has them) / lanes off.
    pub lanes_on_over_off: f64,
    /// Live contacts of the last step evaluated in lanes, of `contacts`.
    pub lane_contacts: u32,
    /// LAMMPS version line.
    pub lammps_version: String,
}

/// The benchmark scene.
pub fn scene(steps: u64) -> Result<Scene> {
    let material = crate::material::Material::SILICA;
    let gen = |seed: u64| -> Result<aggregate::Aggregate> {
        aggregate::generate(&Spec {
            kind: Kind::Lattice {
                packing: Packing::Hcp,
                filling: Some(0.59),
            },
            size: Size::Monomers(1030),
            seed,
            geometry: Geometry::equilibrium(&material),
        })
        .map_err(Error::from)
    };
    let (a, b) = (gen(12345)?, gen(12346)?);
    let ax = a
        .positions
        .iter()
        .map(|x| x.x)
        .fold(f64::NEG_INFINITY, f64::max);
    let bx = b
        .positions
        .iter()
        .map(|x| x.x)
        .fold(f64::INFINITY, f64::min);
    let shift = ax - bx + 2.0 * material.radius + 1e-8;
    let body = |xs: Vec<Vector3<f64>>, v: f64| Body {
        monomers: xs,
        radius: material.radius,
        velocity: Vector3::new(v, 0.0, 0.0),
        angular_velocity: Vector3::zeros(),
        prescribed: false,
        monomer_velocities: None,
        atom_ids: None,
    };
    let b_pos: Vec<Vector3<f64>> = b
        .positions
        .iter()
        .map(|x| x + Vector3::new(shift, 0.0, 0.0))
        .collect();
    Ok(Scene {
        source: "bench-vs-lammps.toml".into(),
        material,
        model: crate::preset::lammps_silica().model(),
        bodies: vec![body(a.positions, 0.05), body(b_pos, -0.05)],
        run: RunSpec {
            dt: TimeStep::Fixed(5e-11),
            stop: Stop::Steps(steps),
            skin: Some(1e-7),
            energy_every: steps,
            energy: true,
        },
    })
}

/// (monomer-steps/s, live contacts, of them in lanes, monomers) of the last step.
type Rate = (f64, u32, u32, usize);

fn engine_rate(sc: &Scene, steps: u64, parallel: bool) -> Result<Rate> {
    engine_rate_with(sc, steps, parallel, KernelChoice::Specialized, true)
}

fn engine_rate_with(
    sc: &Scene,
    steps: u64,
    parallel: bool,
    kernel: KernelChoice,
    lanes: bool,
) -> Result<Rate> {
    let mut sim = Simulation::new(
        sc.build_system(),
        RunOptions {
            dt: 5e-11,
            skin: Some(1e-7),
            backend: Backend::from_parallel(parallel),
            kernel,
        },
    )?;
    sim.set_lane_kernel(lanes);
    let t0 = Instant::now();
    sim.advance(steps)?;
    let t = t0.elapsed().as_secs_f64();
    let n = sim.system.particles.len();
    Ok((
        n as f64 * steps as f64 / t,
        sim.last.active,
        sim.last.lane_contacts,
        n,
    ))
}

fn loop_time(log: &str) -> Option<f64> {
    log.lines().rev().find_map(|l| {
        l.strip_prefix("Loop time of ")?
            .split_whitespace()
            .next()?
            .parse()
            .ok()
    })
}

/// Run the comparison with `steps` steps on each side, `rounds` times in alternation (lmp,
/// dustmd 1 thread, unbooked, the ceiling pair, 2 threads); the fastest of each is kept, so a
/// burst of load on the shared machine does not decide the ratio.
pub fn vs_lammps(steps: u64, rounds: usize, progress: &mut dyn FnMut(&str)) -> Result<VsLammps> {
    if steps == 0 {
        return Err(Error::param("vs-lammps-steps", "0", ">= 1 steps per side"));
    }
    let sc = scene(steps)?;
    let mut opts = LammpsDeckOptions::named("bench");
    opts.print_every = Some(steps);
    let deck = write_lammps_deck(&sc, &opts).map_err(|e| {
        Error::param(
            "vs-lammps",
            e.to_string(),
            "a scene the LAMMPS writer accepts",
        )
    })?;
    // both codes read one data file: the deck's, written once into a directory where lmp
    // runs, and a dustmd scene that takes its bodies from it (`lammps_data`)
    let dir = tempfile::Builder::new()
        .prefix("dustmd-bench-")
        .tempdir()
        .map_err(|e| Error::param("vs-lammps", e.to_string(), "a writable temporary directory"))?;
    let data_path = dir.path().join(&deck.data_file);
    crate::output::write_atomic(&data_path, deck.data.as_bytes())?;
    let scene_path = dir.path().join("bench.toml");
    let scene_text = format!(
        "# dustmd side of `dustmd bench --vs-lammps`: the bodies of the lmp data file\n\
         version = 1\npreset = \"lammps_silica\"\n\n[[bodies]]\nlammps_data = \"{}\"\n\n\
         [run]\ndt = {:e}\nsteps = {steps}\nskin = {:e}\nenergy_every = {steps}\n",
        deck.data_file, 5e-11, 1e-7
    );
    crate::output::write_atomic(&scene_path, scene_text.as_bytes())?;
    let from_data = Scene::from_file(&scene_path)?;
    let (a, b) = (from_data.build_system(), sc.build_system());
    if a.particles.position != b.particles.position || a.particles.velocity != b.particles.velocity
    {
        return Err(Error::param(
            "vs-lammps",
            "the scene read back from the data file differs from the generated one (positions or velocities)",
            "a data file that round-trips the positions",
        ));
    }
    let sc = from_data;
    let lmp_opts = CodeRunOptions {
        dir: Some(dir.path().to_path_buf()),
        ..CodeRunOptions::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .map_err(|e| Error::param("threads", e.to_string(), "2"))?;
    let (mut lammps, mut one, mut unbooked, mut ceiling, mut two, mut scalar) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut contacts, mut in_lanes, mut n, mut version) = (0, 0, 0, String::new());
    for round in 0..rounds.max(1) {
        progress(&format!(
            "vs-lammps: round {}/{}: lmp, dustmd (1 thread, lanes off, unbooked, two at once, 2 threads)",
            round + 1,
            rounds.max(1)
        ));
        // its loop time excludes start-up and set-up
        let (run, _) = deck.run(&lmp_opts).map_err(|e| {
            Error::param(
                "vs-lammps",
                e.to_string(),
                "lmp installed (apt-get install lammps)",
            )
        })?;
        let lt = loop_time(&run.log).ok_or_else(|| {
            Error::param(
                "vs-lammps",
                "no `Loop time` line in the lmp log",
                "a finished lmp run",
            )
        })?;
        version = run.version.banner.clone();
        let (r, c, l, m) = engine_rate(&sc, steps, false)?;
        (one, contacts, in_lanes, n) = (one.max(r), c, l, m);
        lammps = lammps.max(n as f64 * steps as f64 / lt);
        let off = engine_rate_with(&sc, steps, false, KernelChoice::Specialized, false)?;
        scalar = scalar.max(off.0);
        unbooked =
            unbooked.max(engine_rate_with(&sc, steps, false, KernelChoice::Unbooked, true)?.0);
        // the machine's ceiling: two independent single-thread runs at the same time
        let (r1, r2) = std::thread::scope(|s| {
            let h1 = s.spawn(|| engine_rate(&sc, steps, false));
            let h2 = s.spawn(|| engine_rate(&sc, steps, false));
            (h1.join(), h2.join())
        });
        let r1 = r1.map_err(|_| Error::param("bench", "thread panicked", ""))??;
        let r2 = r2.map_err(|_| Error::param("bench", "thread panicked", ""))??;
        ceiling = ceiling.max(r1.0 + r2.0);
        two = two.max(pool.install(|| engine_rate(&sc, steps, true))?.0);
    }
    Ok(VsLammps {
        monomers: n,
        contacts,
        steps,
        dt: 5e-11,
        dustmd_1_thread: one,
        lammps_serial: lammps,
        rounds: rounds.max(1),
        ratio_vs_lammps: one / lammps,
        dustmd_1_thread_unbooked: unbooked,
        ratio_unbooked_vs_lammps: unbooked / lammps,
        dustmd_2_threads: two,
        ceiling_two_runs: ceiling,
        fraction_of_ceiling: two / ceiling,
        dustmd_1_thread_lanes_off: scalar,
        lanes_on_over_off: one / scalar,
        lane_contacts: in_lanes,
        lammps_version: version,
    })
}

/// Text report.
pub fn table(r: &VsLammps) -> String {
    let lanes = if crate::engine::forces::lanes::available() {
        format!(
            "{} of {} contacts in lanes in the last step",
            r.lane_contacts, r.contacts
        )
    } else {
        "this CPU has no AVX2, or DUSTMD_LANES=0: the scalar kernel ran".to_string()
    };
    format!(
        "scene: two hcp lattice aggregates from one LAMMPS data file (read by both codes), {} monomers, {} contacts, JKR + mindlin + sds + marshall, dt {:.0e} s, {} steps each side, fastest of {} alternating rounds\n\
         {:<38} {:>14.4e} monomer-steps/s  ({})\n{:<38} {:>14.4e} monomer-steps/s  ({})\n{:<38} {:>14.2}\n\
         {:<38} {:>14.4e} monomer-steps/s\n{:<38} {:>14.2}\n\
         {:<38} {:>14.4e} monomer-steps/s\n{:<38} {:>14.2}\n\
         {:<38} {:>14.4e} monomer-steps/s\n{:<38} {:>14.4e} monomer-steps/s\n{:<38} {:>14.3}\n",
        r.monomers, r.contacts, r.dt, r.steps, r.rounds,
        "dustmd, 1 thread", r.dustmd_1_thread, lanes,
        "lmp, serial (Loop time)", r.lammps_serial, r.lammps_version,
        "ratio dustmd / lmp", r.ratio_vs_lammps,
        "dustmd, 1 thread, lanes off", r.dustmd_1_thread_lanes_off,
        "lanes on / off, 1 thread", r.lanes_on_over_off,
        "dustmd, 1 thread, no energy booking", r.dustmd_1_thread_unbooked,
        "ratio (no energy booking) / lmp", r.ratio_unbooked_vs_lammps,
        "dustmd, 2 threads", r.dustmd_2_threads,
        "ceiling: two 1-thread runs at once", r.ceiling_two_runs,
        "2 threads / ceiling", r.fraction_of_ceiling,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loop_time_is_read_from_the_log() {
        let log = "Step\n0\nLoop time of 12.5 on 1 procs for 100 steps with 2060 atoms\n";
        assert_eq!(loop_time(log), Some(12.5));
        assert_eq!(loop_time("nothing"), None);
    }
}
