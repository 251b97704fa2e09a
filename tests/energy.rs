//! Energy budget (physics.md §8): conservation of K + U + D for an undamped stuck pair,
//! monotone damping channel, and the make/break bookings.

mod common;
use dustmd::contact::{ContactModel, Detach, Jkr};
use dustmd::experiment::collide::{collide, MonomerCollision};
use dustmd::experiment::run::{drift, run_scene};
use dustmd::material::{Material, PairProperties};
use dustmd::theory;

fn jkr() -> (Jkr, f64) {
    let p = PairProperties::same(&Material::SILICA);
    (
        Jkr::new(p.surface_energy, p.reduced_radius, p.effective_modulus),
        p.reduced_mass,
    )
}

#[test]
fn undamped_stuck_pair_conserves_energy_over_1e6_steps() {
    let (j, m_red) = jkr();
    let v = 0.5 * theory::sticking_velocity(&j, m_red, Detach::Displacement);
    // dt = 5e-11 s ≈ T_normal/215; 1e6 steps ≈ 4600 normal periods
    let text = common::two_monomer_scene(
        "normal = { kind = \"jkr\", detach = \"displacement\" }",
        v,
        1e-11,
        "dt = 5e-11\nsteps = 1000000\nenergy_every = 50",
    );
    let res = run_scene(&common::scene(&text, "stuck.toml"), false, None).unwrap();
    assert_eq!(res.summary.contacts_live, 1);
    assert_eq!(res.summary.contacts_broken, 0);
    // measure after the contact formed (the event itself carries an O(F v dt) error)
    let rows: Vec<_> = res
        .energy
        .iter()
        .filter(|r| r.contacts == 1)
        .cloned()
        .collect();
    let d = drift(&rows, j.break_energy(Detach::Displacement));
    eprintln!(
        "stuck pair, 1e6 steps at dt = 5e-11 s: drift {:.3e} E_break over the run, peak-to-peak {:.3e} E_break",
        d.drift, d.fluctuation
    );
    // measured: drift 6.5e-9, peak-to-peak 1.3e-4 (E_break units)
    assert!(d.drift.abs() < 5e-8, "drift {:e}", d.drift);
    assert!(d.fluctuation < 5e-4, "fluctuation {:e}", d.fluctuation);
    // the pair oscillates: the kinetic energy is not constant
    let kmax = rows
        .iter()
        .map(|r| r.kinetic_translation)
        .fold(0.0, f64::max);
    assert!(kmax > 0.01 * j.break_energy(Detach::Displacement));
}

#[test]
fn damping_channel_never_decreases_and_energy_only_decreases() {
    // T_vis = 1.25e-11 s, collide slowly so that the pair sticks and rings down
    let text = common::two_monomer_scene(
        "normal = { kind = \"jkr\" }\ndamping = { kind = \"viscoelastic\", t_vis = 1.25e-11 }",
        0.05,
        1e-11,
        "dt = 2e-11\nsteps = 100000\nenergy_every = 1",
    );
    let res = run_scene(&common::scene(&text, "damped.toml"), false, None).unwrap();
    let rows = &res.energy;
    assert_eq!(res.summary.contacts_live, 1, "0.05 m/s must stick");
    for w in rows.windows(2) {
        assert!(
            w[1].dissipated[dustmd::channel::Channel::Damping]
                >= w[0].dissipated[dustmd::channel::Channel::Damping],
            "damping channel decreased at step {}",
            w[1].step
        );
    }
    assert!(rows.last().unwrap().dissipated[dustmd::channel::Channel::Damping] > 0.0);
    // mechanical energy K + U, sampled every 1000 steps (≈ 2 normal periods, longer than the
    // Verlet fluctuation), only decreases once the contact exists
    let mech = |r: &dustmd::experiment::run::EnergyRow| r.kinetic_translation + r.stored_normal;
    let sampled: Vec<_> = rows
        .iter()
        .filter(|r| r.contacts == 1 && r.step % 1000 == 0)
        .collect();
    assert!(sampled.len() > 50);
    // (once rung down, K + U sits at U(δ0) and only round-off remains: allow 1e-14 relative)
    for w in sampled.windows(2) {
        let (a, b) = (mech(w[0]), mech(w[1]));
        assert!(
            b <= a + 1e-14 * a.abs(),
            "K+U rose between steps {} and {}: {a:e} -> {b:e}",
            w[0].step,
            w[1].step
        );
    }
    // and the budget closes: K + U + D is constant to the integrator error
    let d = drift(rows, 1.0);
    let unit = 1.1973e-17; // E_break
    assert!(
        d.fluctuation / unit < 1e-2,
        "budget fluctuation {:e} E_break",
        d.fluctuation / unit
    );
}

#[test]
fn make_and_break_bookings_follow_physics_md() {
    let (j, _) = jkr();
    let unit = j.pull_off_force * j.critical_overlap;
    for (detach, w_4digits) in [(Detach::Displacement, 0.9355), (Detach::Force, 0.4620)] {
        let w_expected = j.cycle_loss(detach) / unit;
        assert!((w_expected - w_4digits).abs() < 1e-4);
        // one bounce: hysteresis booked = −U(δ₁) + U(break) → W as dt → 0
        let mut errs = vec![];
        for dt in [4e-12, 1e-12, 2.5e-13] {
            let mut c = MonomerCollision::new(ContactModel::jkr(detach), 0.3);
            c.dt = Some(dt);
            let r = collide(&c).unwrap();
            assert_eq!(r.outcome, "bounce");
            let w = r.dissipated[dustmd::channel::Channel::Hysteresis] / unit;
            let err = (w - w_expected).abs();
            eprintln!(
                "{}: dt {dt:e}: booked hysteresis {w:.5} F_c δ_c (expected {w_expected:.5})",
                detach.name()
            );
            // the budget closes: initial kinetic = final kinetic + dissipated (up to the event error)
            let k0 = 0.5 * (0.5 * Material::SILICA.mass_of(0.6e-6)) * 0.3 * 0.3;
            let total = r.energy_final.total();
            assert!(
                ((total - k0) / unit).abs() < 0.02,
                "budget off by {:e} F_c δ_c",
                (total - k0) / unit
            );
            errs.push(err);
        }
        // the booking is first order in dt (δ₁ ≈ v dt at creation): 4× smaller dt, ≥ 2.5× smaller error
        assert!(
            errs[1] < errs[0] / 2.5 && errs[2] < errs[1] / 2.5,
            "{errs:?}"
        );
        assert!(errs[2] < 1e-3, "{errs:?}");
    }
}
