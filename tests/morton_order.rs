//! Monomers renumbered along a Morton curve (issue 10 item 3, opt-in: `System::reorder_morton`)
//! run the same physics: every per-particle array moves with its particle, so after 200 steps of
//! the full Wada model on a ball the state put back in input order agrees with the run in input
//! order to round-off (the summation order differs), with the same contacts.

mod common;

use common::elastic_ball;
use dustmd::engine::simulation::{Backend, RunOptions, Simulation};
use dustmd::engine::system::in_input_order;
use dustmd::experiment::bench::effect_configs;
use nalgebra::Vector3;

fn run(sys: dustmd::engine::system::System) -> Simulation {
    let mut sim = Simulation::new(sys, RunOptions::new(5e-11, Backend::Serial)).unwrap();
    for _ in 0..200 {
        sim.step().unwrap();
    }
    sim
}

fn max_rel(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    let scale = a.iter().map(|v| v.norm()).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm() / scale)
        .fold(0.0, f64::max)
}

#[test]
fn morton_renumbered_ball_runs_the_same_physics() {
    let (name, model) = effect_configs()[4];
    assert!(name.contains("twisting (wada)"));
    let sys = elastic_ball(&model, 6e-6);
    let mut renumbered = sys.clone();
    let order = renumbered.reorder_morton();
    // a real renumbering (the ball's sites are in distance order, not on the curve)
    assert!(order.iter().enumerate().any(|(k, &o)| k != o as usize));
    let a = run(sys);
    let b = run(renumbered);
    let (pa, pb) = (&a.system.particles, &b.system.particles);
    assert_eq!(a.last.active, b.last.active);
    assert_eq!(
        (a.contacts_made, a.contacts_broken),
        (b.contacts_made, b.contacts_broken)
    );
    let pos = in_input_order(&pb.position, &order);
    let vel = in_input_order(&pb.velocity, &order);
    let omega = in_input_order(&pb.omega, &order);
    let (dp, dv, dw) = (
        max_rel(&pa.position, &pos),
        max_rel(&pa.velocity, &vel),
        max_rel(&pa.omega, &omega),
    );
    eprintln!("max relative deviations: position {dp:.2e}, velocity {dv:.2e}, omega {dw:.2e}");
    assert!(dp < 1e-14 && dv < 1e-8 && dw < 1e-8, "{dp:e} {dv:e} {dw:e}");
    // a permutation that forgot an array (radius, mass, body, ...) would be far off
    assert_eq!(in_input_order(&pb.mass, &order), pa.mass);
    assert_eq!(in_input_order(&pb.body, &order), pa.body);
    let ea = a.energy().total();
    let eb = b.energy().total();
    assert!((ea - eb).abs() <= 1e-10 * ea.abs(), "{ea:e} {eb:e}");
}
