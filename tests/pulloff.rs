//! Quasi-static pull-off under prescribed slow separation: the maximum tensile force is
//! F_c = 3πγR (physics.md §2) for both detach rules.

mod common;
use dustmd::experiment::run::run_scene;
use std::f64::consts::PI;

fn pulloff(detach: &str) -> (f64, String) {
    let r: f64 = 0.6e-6;
    let d0 = 1.66265e-10; // start near the JKR equilibrium overlap (contact exists at t = 0)
    let x2 = 2.0 * r - d0;
    // 1e-3 m/s × 1e-10 s = 1e-13 m per step ≈ 7e-4 δ_c: samples the force minimum finely
    let text = format!(
        "version = 1\n[model]\nnormal = {{ kind = \"jkr\", detach = \"{detach}\" }}\n\
         [[bodies]]\nmonomers = [[0.0, 0.0, 0.0]]\nmotion = {{ velocity = [0.0, 0.0, 0.0] }}\n\
         [[bodies]]\nmonomers = [[{x2:e}, 0.0, 0.0]]\nmotion = {{ velocity = [1e-3, 0.0, 0.0] }}\n\
         [run]\ndt = 1e-10\nsteps = 6000\n"
    );
    let sc = common::scene(&text, "pulloff.toml");
    let res = run_scene(&sc, false, None).unwrap();
    assert_eq!(
        res.summary.contacts_broken, 1,
        "the contact must break during the pull"
    );
    (res.summary.max_tensile_force, res.summary.stopped_by)
}

#[test]
fn quasi_static_pull_off_force_is_3_pi_gamma_r() {
    let fc = 3.0 * PI * 0.020 * 0.3e-6;
    for detach in ["force", "displacement"] {
        let (f, _) = pulloff(detach);
        let rel = (f - fc).abs() / fc;
        eprintln!("pull-off ({detach}): {f:.9e} N vs 3πγR = {fc:.9e} N, rel. diff {rel:.2e}");
        assert!(rel <= 1e-6, "{detach}: {f} vs {fc} (rel {rel:e})");
    }
}
