//! The Wada family end to end in the engine (physics.md §4, §8).

mod common;
use dustmd::channel::Channel;
use dustmd::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
use dustmd::experiment::run::{drift, run_scene};
use std::f64::consts::PI;

const D0: f64 = 1.6626501481152636e-10; // JKR equilibrium overlap of silica (dustmd theory)

#[test]
fn elastic_aggregate_conserves_the_budget_over_1e5_steps() {
    // hcp ball, contacts at equilibrium, tiny deterministic velocities: no inelastic events
    let sites = common::hcp_ball(1.2e-6 - D0, 4.0e-6);
    assert!(sites.len() > 150, "{} monomers", sites.len());
    let mut bodies = String::new();
    let mut s: u64 = 7;
    for x in &sites {
        let mut r = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2e-3
        };
        bodies.push_str(&format!(
            "[[bodies]]\nmonomers = [[{:e}, {:e}, {:e}]]\nvelocity = [{:e}, {:e}, {:e}]\nangular_velocity = [{:e}, {:e}, {:e}]\n",
            x[0], x[1], x[2], r(), r(), r(), 1e4 * r(), 1e4 * r(), 1e4 * r()
        ));
    }
    let text = format!(
        "version = 1\n[model]\nnormal = {{ kind = \"jkr\" }}\nsliding = {{ kind = \"wada\", modifier = 2.5 }}\n\
         rolling = {{ kind = \"wada\", modifier = 8.0 }}\ntwisting = {{ kind = \"wada\" }}\n{bodies}\
         [run]\ndt = 1e-10\nsteps = 100000\nenergy_every = 100\n"
    );
    let res = run_scene(&common::scene(&text, "agg.toml"), false, None).unwrap();
    let s = &res.summary;
    let d = s.energy_final.unwrap().dissipated;
    assert_eq!(s.contacts_broken, 0);
    assert_eq!(s.contacts_made, 0);
    assert_eq!(
        (
            d[Channel::Sliding],
            d[Channel::Rolling],
            d[Channel::Twisting]
        ),
        (0.0, 0.0, 0.0),
        "inelastic events happened"
    );
    let dr = drift(&res.energy, s.energy_drift.unwrap().energy_scale);
    let e0 = s.energy_initial.unwrap();
    let k0 = e0.kinetic_translation + e0.kinetic_rotation;
    eprintln!(
        "{} monomers, {} contacts, 1e5 steps at dt 1e-10 s: drift {:.3e} E_break, peak-to-peak {:.3e} E_break (initial K = {:.3e} E_break)",
        s.particles, s.contacts_live, dr.drift, dr.fluctuation, k0 / dr.energy_scale
    );
    // measured: drift 3.2e-7 E_break, peak-to-peak 1.4e-4 E_break (K0 = 2.2e-2 E_break;
    // the fluctuation is the Verlet (ω dt)² wobble of the stiff sliding springs, ω dt = 0.21)
    assert!(dr.drift.abs() < 2e-6, "{dr:?}");
    assert!(dr.fluctuation < 5e-4, "{dr:?}");
}

fn spinning_pair(
    model: &str,
    omega: [f64; 3],
    dt: f64,
    steps: u64,
) -> dustmd::experiment::run::RunResult {
    let x2 = 1.2e-6 - D0;
    let text = format!(
        "version = 1\n[model]\nnormal = {{ kind = \"jkr\" }}\n{model}\n\
         [[bodies]]\nmonomers = [[0.0, 0.0, 0.0]]\nmotion = {{ angular_velocity = [{:e}, {:e}, {:e}] }}\n\
         [[bodies]]\nmonomers = [[{x2:e}, 0.0, 0.0]]\nmotion = {{ angular_velocity = [{:e}, {:e}, {:e}] }}\n\
         [run]\ndt = {dt:e}\nsteps = {steps}\nenergy_every = {steps}\n",
        omega[0], omega[1], omega[2], -omega[0], -omega[1], -omega[2]
    );
    run_scene(&common::scene(&text, "spin.toml"), false, None).unwrap()
}

#[test]
fn counter_rotation_by_a_quarter_turn_dissipates_e_roll() {
    // ω_i = −ω_j about z: pure rolling; relative angle π/2 ⇒ rolling path πR/2
    let (w, dt) = (1e5, 1e-10);
    let steps = ((PI / 2.0) / (2.0 * w) / dt).round() as u64;
    let res = spinning_pair(
        "rolling = { kind = \"wada\", modifier = 8.0 }",
        [0.0, 0.0, w],
        dt,
        steps,
    );
    let e = res.summary.energy_final.as_ref().unwrap();
    let e_roll = 6.0 * PI * PI * 0.020 * 0.3e-6 * 2e-9 * 8.0;
    let got = e.dissipated[dustmd::channel::Channel::Rolling] + e.stored_springs;
    eprintln!(
        "quarter-turn roll: dissipated {:.5e} J + stored {:.3e} J = {:.5} E_roll",
        e.dissipated[dustmd::channel::Channel::Rolling],
        e.stored_springs,
        got / e_roll
    );
    assert!((got / e_roll - 1.0).abs() < 0.01);
}

#[test]
fn pointer_norms_stay_unit_over_1e6_steps_of_a_rolling_pair() {
    let x2 = 1.2e-6 - D0;
    let text = format!(
        "version = 1\npreset = \"seizinger_silicate\"\n[model]\ndamping = {{ kind = \"none\" }}\n\
         [[bodies]]\nmonomers = [[0.0, 0.0, 0.0]]\nangular_velocity = [0.0, 3e5, 2e5]\n\
         [[bodies]]\nmonomers = [[{x2:e}, 0.0, 0.0]]\nangular_velocity = [1e5, -3e5, -2e5]\n\
         [run]\ndt = 2e-10\nsteps = 1\n"
    );
    let sc = common::scene(&text, "roll.toml");
    let mut sim = Simulation::new(
        sc.build_system(),
        RunOptions {
            dt: 2e-10,
            skin: None,
            backend: Backend::Serial,
            kernel: KernelChoice::Specialized,
        },
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for step in 0..1_000_000u64 {
        sim.step().unwrap();
        if step % 1000 == 0 {
            let h = &sim.contacts.history;
            for k in 0..sim.contacts.len() {
                if sim.contacts.active[k] {
                    worst = worst
                        .max((h.pointer_i[k].norm() - 1.0).abs())
                        .max((h.pointer_j[k].norm() - 1.0).abs());
                }
            }
        }
    }
    assert_eq!(sim.last.active, 1, "the pair must stay in contact");
    assert!(
        sim.dissipated[dustmd::channel::Channel::Rolling] > 0.0,
        "it must have rolled inelastically"
    );
    eprintln!("pointer norm: worst |n| - 1 = {worst:.2e} over 1e6 steps");
    assert!(worst < 1e-12);
}
