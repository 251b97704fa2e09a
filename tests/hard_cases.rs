//! Hard cases of design.md that must stay numerically stable (or fail clearly).

mod common;
use dustmd::contact::{ContactModel, Damping, Detach, ViscoelasticDamping};
use dustmd::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
use dustmd::error::Error;
use dustmd::experiment::collide::{collide, MonomerCollision};
use dustmd::experiment::run::run_scene;

fn scene_at(x2: f64, dt: &str) -> dustmd::scene::Scene {
    let text = format!(
        "version = 1\n[[bodies]]\nmonomers = [[0.0, 0.0, 0.0]]\n[[bodies]]\nmonomers = [[{x2:e}, 0.0, 0.0]]\n[run]\ndt = {dt}\nsteps = 10\n"
    );
    common::scene(&text, "hard.toml")
}

#[test]
fn coincident_monomers_are_refused() {
    let e = run_scene(&scene_at(0.0, "1e-11"), false, None)
        .err()
        .expect("must fail");
    let m = e.to_string();
    assert!(matches!(e, Error::InitialState(_)));
    assert!(
        m.contains("particles 0 and 1 are at the same position"),
        "{m}"
    );
}

#[test]
fn deep_overlap_is_refused() {
    let e = run_scene(&scene_at(1.0e-6, "1e-11"), false, None)
        .err()
        .expect("must fail");
    let m = e.to_string();
    assert!(m.contains("overlap by 2.0000e-7 m"), "{m}");
    assert!(m.contains("5% of the smaller radius"), "{m}");
    // equilibrium overlap is fine
    assert!(run_scene(&scene_at(1.2e-6 - 1.66265e-10, "1e-11"), false, None).is_ok());
}

#[test]
fn time_step_above_the_stable_limit_is_refused_with_the_limit() {
    let e = run_scene(&scene_at(1.3e-6, "2e-9"), false, None)
        .err()
        .expect("must fail");
    let m = e.to_string();
    assert!(matches!(e, Error::TimeStepTooLarge { .. }));
    assert!(m.contains("exceeds the stable limit 1.3461e-9 s"), "{m}");
    assert!(m.contains("normal"), "{m}");
    assert!(run_scene(&scene_at(1.3e-6, "1.3e-9"), false, None).is_ok());
}

#[test]
fn non_finite_state_stops_the_run_naming_step_and_particle() {
    let sc = scene_at(1.2e-6 - 1e-10, "1e-11");
    let mut sim = Simulation::new(
        sc.build_system(),
        RunOptions {
            dt: 1e-11,
            skin: None,
            backend: Backend::Serial,
            kernel: KernelChoice::Specialized,
        },
    )
    .unwrap();
    for _ in 0..5 {
        sim.step().unwrap();
    }
    sim.system.particles.velocity[1].y = f64::NAN;
    let e = sim.step().expect_err("must stop");
    let m = e.to_string();
    assert!(
        matches!(
            e,
            Error::NonFinite {
                step: 6,
                particle: 1,
                ..
            }
        ),
        "{m}"
    );
    assert!(m.contains("step 6") && m.contains("particle 1"), "{m}");
}

#[test]
fn non_finite_initial_velocity_is_refused() {
    let text = "version = 1\n[[bodies]]\nmonomers = [[0.0, 0.0, 0.0]]\nvelocity = [nan, 0.0, 0.0]\n[run]\ndt = 1e-11\nsteps = 1\n";
    let e = dustmd::scene::Scene::from_str(text, std::path::Path::new("nan.toml"))
        .expect_err("must fail");
    assert!(e.to_string().contains("`bodies[0].velocity`"), "{e}");
}

#[test]
fn speeds_from_1e_4_to_10_m_per_s_run_without_nan() {
    for detach in [Detach::Displacement, Detach::Force] {
        for damping in [
            Damping::None,
            Damping::Viscoelastic(ViscoelasticDamping { eta: 24.05 }),
        ] {
            for v in [1e-4, 1e-3, 1e-2, 0.1, 1.0, 3.0, 10.0] {
                let mut model = ContactModel::jkr(detach);
                model.damping = damping;
                let r = collide(&MonomerCollision::new(model, v)).unwrap();
                assert!(r.e.is_finite() && r.v_out.is_finite() && r.max_tensile_force.is_finite());
                // no monomer leaves faster than it came (energy only decreases)
                assert!(r.v_out <= v * (1.0 + 1e-3), "{v}: v_out = {}", r.v_out);
                if v <= 1e-2 {
                    assert_eq!(r.outcome, "stick", "{v} m/s must stick");
                }
                if v >= 1.0 && damping == Damping::None {
                    assert_eq!(r.outcome, "bounce", "{v} m/s must bounce");
                }
                let overlap_limit = 0.05 * 0.6e-6;
                assert!(r.max_overlap < overlap_limit);
            }
        }
    }
}

#[test]
fn contact_exactly_at_touch_is_not_a_contact() {
    // d = r_i + r_j exactly: strict creation rule d < r_i + r_j
    let sc = scene_at(1.2e-6, "1e-11");
    let sim = Simulation::new(
        sc.build_system(),
        RunOptions {
            dt: 1e-11,
            skin: None,
            backend: Backend::Serial,
            kernel: KernelChoice::Specialized,
        },
    )
    .unwrap();
    assert_eq!(sim.last.active, 0);
    assert_eq!(sim.system.particles.force[0].norm(), 0.0);
}

#[test]
fn grazing_impacts_are_stable() {
    for b_over_2r in [0.5, 0.9, 0.99, 0.999] {
        let mut c = MonomerCollision::new(ContactModel::jkr(Detach::Displacement), 0.5);
        c.impact_parameter = b_over_2r * 1.2e-6;
        let r = collide(&c).unwrap();
        assert!(
            r.e.is_finite() && r.e <= 1.0 + 1e-9,
            "b = {b_over_2r}: e = {}",
            r.e
        );
    }
}
