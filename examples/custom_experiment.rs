//! A custom experiment from the library's pieces: restitution of two bare JKR monomers (silica,
//! no damping, head-on) over a range of speeds against the closed form
//! e = sqrt(1 − (v_stick/v)²) (physics.md §2), and the sticking velocity found by bisection
//! against the analytic one.
//!
//! `cargo run --release --example custom_experiment`: a few seconds.

use dustmd::experiment::collide::{
    self, closed_form, sticking_threshold, ClosedForm, Family, ModelChoice, MonomerCollision,
};
use dustmd::theory;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // the model `dustmd collide` runs without flags: silica, JKR, displacement break rule
    let (material, model) = ModelChoice::family(Family::Jkr).resolve()?;
    let base = MonomerCollision {
        material,
        ..MonomerCollision::new(model, 1.0)
    };
    println!(
        "{:>8}  {:>9}  {:>9}  {:>9}",
        "v (m/s)", "e", "e closed", "diff"
    );
    for v in [0.15, 0.2, 0.3, 0.5, 1.0] {
        let c = MonomerCollision {
            velocity: v,
            ..base
        };
        let r = collide::collide(&c)?;
        let Some(ClosedForm::JkrSticking { e, .. }) = closed_form(&c, Family::Jkr) else {
            unreachable!("an undamped head-on JKR pair has a closed form");
        };
        println!("{v:>8}  {:>9.6}  {e:>9.6}  {:>+9.2e}", r.e, r.e - e);
    }
    // v_stick by bisection between a speed that sticks and one that bounces (0.1 % resolution)
    let (v_stick, runs) = sticking_threshold(&base, 0.05, 0.2, 1e-3)?;
    let analytic = theory::report(&material).displacement.v_stick;
    println!(
        "v_stick: {v_stick:.5} m/s by bisection ({runs} collisions), {analytic:.5} m/s analytic"
    );
    Ok(())
}
