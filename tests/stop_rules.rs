//! Stop rules of aggregate collisions derived from the bodies' size and the impact speed: they
//! grow with the size and as the speed falls, and on a small size ladder no run classed
//! "stick" would have separated with twice the time cap and twice the settle time.

mod common;
use common::lattice;
use dustmd::aggregate::Aggregate;
use dustmd::experiment::aggregate_collision::{self, stop_times, AggregateCollision};
use dustmd::material::Material;
use nalgebra::UnitQuaternion;

fn collision(n: usize, v: f64, stretch: f64) -> AggregateCollision {
    let material = Material::SILICA;
    let model = dustmd::preset::seizinger_silicate().model_for(&material);
    let (a, b) = (lattice(n, 11), lattice(n, 12));
    let t = stop_times(&material, &model, &a.positions, &b.positions, v);
    AggregateCollision {
        material,
        model,
        projectile: a.positions,
        target: b.positions,
        orientation_projectile: dustmd::aggregate::SeededRng::new(6).rotation(),
        orientation_target: UnitQuaternion::identity(),
        velocity: v,
        impact_parameter: 0.0,
        dt: 2e-10,
        gap: 1e-8,
        time_cap: stretch * t.time_cap,
        hold_steps: 1000,
        settle_time: stretch * t.settle_time,
        thresholds: Default::default(),
        record_every: 0,
        parallel: false,
        dump: None,
    }
}

#[test]
fn derived_stop_times_grow_with_size_and_slowness() {
    let material = Material::SILICA;
    let model = dustmd::preset::seizinger_silicate().model_for(&material);
    let (small, large) = (
        (lattice(60, 1), lattice(60, 2)),
        (lattice(600, 1), lattice(600, 2)),
    );
    let t = |b: &(Aggregate, Aggregate), v: f64| {
        stop_times(&material, &model, &b.0.positions, &b.1.positions, v)
    };
    let (s, l) = (t(&small, 0.1), t(&large, 0.1));
    assert!(l.crossing > 1.9 * s.crossing, "{s:?} {l:?}"); // R ∝ N^(1/3): 10^(1/3) = 2.15
    assert!(l.time_cap >= s.time_cap && l.settle_time >= s.settle_time);
    for t in [s, l] {
        let cap = (aggregate_collision::CAP_CROSSINGS * t.crossing + t.clearing)
            .max(aggregate_collision::TIME_CAP_FLOOR);
        let settle = (aggregate_collision::SETTLE_CROSSINGS * t.crossing)
            .max(aggregate_collision::SETTLE_TIME_FLOOR);
        assert_eq!((t.time_cap, t.settle_time), (cap, settle));
    }
    let slow = t(&small, 0.01);
    assert_eq!(slow.crossing, s.crossing);
    assert!((slow.clearing / s.clearing - 10.0).abs() < 1e-12);
    // the clearing time is the time to open the separation gap at 5 % of v
    assert!((s.clearing - 1e-8 / (0.05 * 0.1)).abs() < 1e-20);
}

#[test]
fn no_run_classed_stuck_separates_with_twice_the_cap() {
    let mut sticks = 0;
    for n in [40, 60, 150] {
        for v in [0.01, 0.02, 0.05] {
            let r = aggregate_collision::run(&collision(n, v, 1.0)).unwrap();
            eprintln!(
                "N = {n}, v = {v}: {} ({}, {:.3e} s)",
                r.outcome, r.stopped_by, r.time
            );
            if r.outcome != "stick" {
                continue;
            }
            sticks += 1;
            let longer = aggregate_collision::run(&collision(n, v, 2.0)).unwrap();
            assert_eq!(
                longer.outcome, "stick",
                "N = {n}, v = {v}: stuck by {} at {:.3e} s, but {} with twice the cap ({} at {:.3e} s)",
                r.stopped_by, r.time, longer.outcome, longer.stopped_by, longer.time
            );
        }
    }
    assert!(sticks >= 2, "the ladder must hold sticking runs ({sticks})");
}
