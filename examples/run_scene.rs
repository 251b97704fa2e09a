//! Run a scene from Rust: read a scene file (TOML, the format `dustmd run` takes), run it to its
//! stop condition and read the summary, the energy budget and the final state.
//!
//! `cargo run --release --example run_scene [SCENE]`; default: two silica monomers head-on at
//! 0.1 m/s (reference_inputs/scenes/headon_force.toml), a fraction of a second.

use dustmd::experiment::run;
use dustmd::scene::Scene;
use std::path::PathBuf;

fn main() -> dustmd::Result<()> {
    let path = std::env::args().nth(1).map_or_else(
        || {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("reference_inputs/scenes/headon_force.toml")
        },
        PathBuf::from,
    );
    // errors name the file, the key and the valid range
    let scene = Scene::from_file(&path)?;
    // serial force pass, no progress lines on stderr
    let r = run::run_scene(&scene, false, None)?;
    let s = &r.summary;
    println!(
        "{}: {} particles, {} steps of {:.3e} s, stopped by {}",
        s.scene, s.particles, s.steps, s.dt, s.stopped_by
    );
    println!(
        "contacts made {}, broken {}; largest tension {:.4e} N, largest overlap {:.4e} m",
        s.contacts_made, s.contacts_broken, s.max_tensile_force, s.max_overlap
    );
    if let Some(d) = &s.energy_drift {
        println!(
            "energy budget: max |E(t) - E(0)| = {:.3e} {} over {} rows",
            d.max_abs,
            d.unit,
            r.energy.len()
        );
    }
    for (b, body) in s.bodies.iter().enumerate() {
        let v = body.com_velocity;
        println!(
            "body {b}: {} monomers, v_com = ({:.6e}, {:.6e}, {:.6e}) m/s",
            body.monomers, v.x, v.y, v.z
        );
    }
    // the simulation itself, at its final state
    let p = &r.simulation.system.particles;
    println!(
        "t = {:.4e} s, first monomer at x = {:.6e} m",
        r.simulation.time, p.position[0].x
    );
    Ok(())
}
