//! Cost of one neighbour rebuild (cell-list build + contact-list adopt) against one time step,
//! on the elastic hcp ball of about N monomers (full Wada model):
//! `target/release/examples/rebuild_cost N`. The rebuild here finds the same pairs as before
//! (positions barely moved), the common case of a displacement-triggered rebuild.

use dustmd::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
use dustmd::experiment::bench::{ball_radius_for, effect_configs, elastic_ball};
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .map_or(10000, |s| s.parse().unwrap());
    let model = effect_configs()[4].1;
    let mut sim = Simulation::new(
        elastic_ball(&model, ball_radius_for(n)).expect("benchmark ball"),
        RunOptions {
            dt: 5e-11,
            skin: None,
            backend: Backend::Serial,
            kernel: KernelChoice::Specialized,
        },
    )
    .unwrap();
    for _ in 0..5 {
        sim.step().unwrap();
    }
    let t0 = std::time::Instant::now();
    let reps = 20;
    for _ in 0..reps {
        let p = &sim.system.particles;
        sim.neighbors.build(&p.position, &p.radius);
        let _ = sim.contacts.adopt(&sim.neighbors, p.len());
    }
    let t_build = t0.elapsed().as_secs_f64() / reps as f64;
    let t0 = std::time::Instant::now();
    for _ in 0..reps {
        sim.step().unwrap();
    }
    let t_step = t0.elapsed().as_secs_f64() / reps as f64;
    println!(
        "N = {}: rebuild {:.3} ms, step {:.3} ms, rebuild = {:.1} steps; skin {:.3e} m",
        sim.system.particles.len(),
        t_build * 1e3,
        t_step * 1e3,
        t_build / t_step,
        sim.neighbors.skin
    );
}
