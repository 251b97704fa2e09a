//! The LIGGGHTS-family slots (issue 12 item 1; docs/liggghts-family/SPEC.md) in free runs:
//! their energy booking closes the budget (K + U + stored + channels constant), and the caps
//! dissipate in the channels of their effects.

use dustmd::channel::Channel;
use dustmd::experiment::run::run_scene;
use dustmd::scene::Scene;
use std::path::PathBuf;

fn case_scene(name: &str) -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("reference_inputs/cases/lig_pair")
        .join(name);
    Scene::from_file(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Oblique spinning impact, hertz + sjkr + history + epsd2, 12000 steps: the total energy moves
/// by 2.5e-8 of itself (measured; the Hertz normal integration alone gives 3.9e-8), while the
/// sliding and rolling channels take ~20 % of it. A cap loss booked as ½k(|ξ_trial|² − |ξ|²)
/// instead of the trapezoid balance drifted by 1.3e-3.
#[test]
fn oblique_hertz_sjkr_history_epsd2_closes_the_energy_budget() {
    let res = run_scene(&case_scene("oblique_sjkr.toml"), false, None).unwrap();
    let rows = &res.energy;
    let (first, last) = (rows.first().unwrap(), rows.last().unwrap());
    let rel = (last.total - first.total) / first.total;
    eprintln!(
        "total {:e} -> {:e} J (rel {rel:e}); sliding {:e} J, rolling {:e} J",
        first.total,
        last.total,
        last.dissipated[Channel::Sliding],
        last.dissipated[Channel::Rolling]
    );
    assert!(rel.abs() < 1e-6, "energy drift {rel:e}");
    assert!(last.dissipated[Channel::Sliding] > 0.05 * first.total);
    assert!(last.dissipated[Channel::Rolling] > 0.05 * first.total);
}
