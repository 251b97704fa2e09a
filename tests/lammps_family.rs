//! The LAMMPS-compatible family end to end under prescribed motion (as the reference deck
//! in.jkr_springs drives `lmp`), against the closed forms of physics.md §5.

mod common;
use dustmd::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};

const D0: f64 = 1.6626501481152636e-10;
const R: f64 = 0.3e-6;

struct Case {
    sim: Simulation,
    fc: f64,
    a: f64,
    f_ne: f64,
    g_star: f64,
}

fn case(motion_i: &str, motion_j: &str) -> Case {
    let x2 = 1.2e-6 - D0;
    let text = format!(
        "version = 1\npreset = \"lammps_silica\"\n\
         [[bodies]]\nmonomers = [[0.0, 0.0, 0.0]]\nmotion = {{ {motion_i} }}\n\
         [[bodies]]\nmonomers = [[{x2:e}, 0.0, 0.0]]\nmotion = {{ {motion_j} }}\n\
         [run]\ndt = 1e-10\nsteps = 1\n"
    );
    let sc = common::scene(&text, "springs.toml");
    let sim = Simulation::new(
        sc.build_system(),
        RunOptions {
            dt: 1e-10,
            skin: None,
            backend: Backend::Serial,
            kernel: KernelChoice::Specialized,
        },
    )
    .unwrap();
    let p = sim.system.model.pairs[0];
    let overlap = 1.2e-6 - x2;
    Case {
        fc: p.jkr.pull_off_force,
        a: p.jkr.contact_radius(overlap),
        f_ne: p.jkr.force(overlap),
        g_star: p.props.effective_shear_modulus,
        sim,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn sds_rolling_spring_and_limit() {
    let rate = 1e4; // relative rotation rate about z, rad/s
    let mut c = case(
        "angular_velocity = [0.0, 0.0, 5e3]",
        "angular_velocity = [0.0, 0.0, -5e3]",
    );
    let k_roll = 4.0 * c.fc / R;
    let mu_roll = 2.0 * 2e-9 / R;
    let cap = mu_roll * (c.f_ne + 2.0 * c.fc).abs();
    let mut capped = false;
    for n in 1..=20_000u64 {
        c.sim.step().unwrap();
        let torque = c.sim.system.particles.torque[0].norm();
        let xi = R * rate * n as f64 * 1e-10;
        let spring = R * k_roll * xi;
        let expected = spring.min(R * cap);
        capped |= spring > 1.001 * R * cap;
        if (spring - R * cap).abs() > 1e-3 * R * cap {
            assert!(
                rel(torque, expected) < 1e-9,
                "step {n}: torque {torque:e} vs {expected:e}"
            );
        }
    }
    assert!(capped);
    // sliding has no relative surface velocity in pure counter-rotation of equal spheres
    assert!(c.sim.system.particles.force[0].y.abs() < 1e-18);
}

#[test]
fn mindlin_sliding_spring_and_limit() {
    let vs = 1e-3; // m/s, particle j slides along y
    let mut c = case("velocity = [0.0, 0.0, 0.0]", "velocity = [0.0, 1e-3, 0.0]");
    let k = 8.0 * c.g_star * c.a;
    let cap = 0.5 * (c.f_ne + 2.0 * c.fc).abs();
    let mut capped = false;
    for n in 1..=5000u64 {
        c.sim.step().unwrap();
        let fy = c.sim.system.particles.force[0].y;
        // the normal changes slowly as j moves: use the distance actually reached
        let xi = vs * n as f64 * 1e-10;
        let spring = k * xi;
        if spring < 0.999 * cap {
            assert!(rel(fy, spring) < 1e-3, "step {n}: {fy:e} vs {spring:e}");
        } else if spring > 1.001 * cap {
            capped = true;
            assert!(rel(fy.abs(), cap) < 1e-3, "step {n}: {fy:e} vs cap {cap:e}");
        }
    }
    assert!(capped);
}

#[test]
fn marshall_twisting_spring_and_limit() {
    let rate = 1e4;
    let mut c = case(
        "angular_velocity = [5e3, 0.0, 0.0]",
        "angular_velocity = [-5e3, 0.0, 0.0]",
    );
    let k_tw = 0.5 * 8.0 * c.g_star * c.a * c.a * c.a;
    let cap = 2.0 / 3.0 * c.a * 0.5 * (c.f_ne + 2.0 * c.fc).abs();
    let mut capped = false;
    for n in 1..=100_000u64 {
        c.sim.step().unwrap();
        let tq = c.sim.system.particles.torque[0].x;
        let phi = rate * n as f64 * 1e-10;
        let spring = k_tw * phi;
        if spring < 0.999 * cap {
            assert!(rel(-tq, spring) < 1e-9, "step {n}: {tq:e} vs {spring:e}");
        } else if spring > 1.001 * cap {
            capped = true;
            assert!(rel(-tq, cap) < 1e-9, "step {n}: {tq:e} vs cap {cap:e}");
        }
    }
    assert!(capped);
}
