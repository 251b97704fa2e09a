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
        order: dustmd::engine::system::ParticleOrder::Input,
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

/// Monomers knocked off a joined pair are debris, not a rebound: the run goes on until the
/// pair settles (or splits and bounces). Before this rule, a monomer chip flying away made the
/// two largest fragments "separated" a few hundred ns after impact, mid-collision, and the run
/// was logged "stick" (N = 300, 0.5 m/s: two of four orientations; at N = 2·10⁴, 0.1–0.3 m/s,
/// three of seven sticks), though one of them bounces when followed on.
#[test]
fn debris_knocked_off_a_joined_pair_do_not_end_the_collision() {
    let spec = r#"
version = 1
preset = "seizinger_silicate"
[aggregate]
generator = "lattice"
monomers = 300
filling = 0.55
samples = 1
seed = 1
[collision]
velocities = [0.5]
orientations = 4
orientation_seed = 7
dt = 2e-10
gap = 1e-8
time_cap = "auto"
settle_time = "auto"
hold_steps = 1000
record_every = 1000
"#;
    let spec =
        dustmd::experiment::sweep::SweepSpec::from_str(spec, std::path::Path::new("chip.toml"))
            .unwrap();
    let out = tempfile::tempdir().unwrap();
    let opts = dustmd::experiment::sweep::SweepOptions {
        shard: None,
        resume: false,
        jobs: 2,
        strict: false,
        only: None,
        checkpoint_every_s: None,
    };
    let rows = dustmd::experiment::sweep::run(&spec, out.path(), &opts, &|_| {}).unwrap();
    let mut chipped = 0;
    for r in &rows {
        eprintln!(
            "{}: {} ({}, {} steps), fragments {} (largest {}, second {})",
            r.key,
            r.outcome,
            r.stopped_by,
            r.steps,
            r.fragments,
            r.largest_fragment,
            r.second_fragment
        );
        let joined = aggregate_collision::joined(r.largest_fragment, 600, &Default::default());
        if r.outcome == "stick" {
            assert!(joined);
            assert!(
                r.stopped_by == "settled" || r.stopped_by == "time_cap",
                "{}: a joined pair stopped by {} after {} steps",
                r.key,
                r.stopped_by,
                r.steps
            );
            if r.fragments >= 2 {
                chipped += 1;
            }
        }
    }
    // the case must hold a stuck pair that lost debris, or the rule is not exercised
    assert!(chipped >= 1, "no stuck pair with debris in {rows:#?}");
    // the orientation that the old rule cut off as "stick" (after 6650 steps) bounces when followed
    let o3 = rows.iter().find(|r| r.key == "s0-o3-v0").unwrap();
    assert_eq!(o3.outcome, "bounce", "{o3:#?}");
}
