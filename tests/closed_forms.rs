//! The closed-form references of the cross-code cases, recomputed here from the formulas of
//! `physics.md` with code of this file only (issue 12 item 5): own reduced quantities, own JKR
//! relations and contact-radius inversion (bisection), own cycle energies, own Thornton–Ning
//! restitution, own LAMMPS spring laws. Nothing below calls the engine's physics functions
//! (`Jkr::cycle_loss`, `contact::thornton_ning`, `contact_radius`, ...): the engine's closed forms
//! that `dustmd crosscheck` prints are checked against these, and every closed-form check of
//! the recorded cases must be matched by one here.

use dustmd::harness::cases::{self, check_case, Case, CheckOptions};
use dustmd::harness::compare::{Check, Value};
use std::f64::consts::PI;
use std::path::PathBuf;

/// The default silica of physics.md §1 (SI).
const RADIUS: f64 = 0.6e-6;
const DENSITY: f64 = 2650.0;
const SURFACE_ENERGY: f64 = 0.020;
const YOUNGS: f64 = 54e9;
const POISSON: f64 = 0.17;

/// Reduced quantities of two equal monomers (physics.md §1).
struct Pair {
    reduced_radius: f64,
    effective_modulus: f64,
    effective_shear_modulus: f64,
    reduced_mass: f64,
}

fn pair() -> Pair {
    let g = YOUNGS / (2.0 * (1.0 + POISSON));
    let m = 4.0 / 3.0 * PI * RADIUS.powi(3) * DENSITY;
    Pair {
        reduced_radius: RADIUS * RADIUS / (RADIUS + RADIUS),
        effective_modulus: 1.0 / (2.0 * (1.0 - POISSON * POISSON) / YOUNGS),
        effective_shear_modulus: 1.0 / (2.0 * (2.0 - POISSON) / g),
        reduced_mass: m * m / (m + m),
    }
}

/// JKR in the Wada 2007 form (physics.md §2), written from the formulas.
struct JkrForms {
    pull_off_force: f64,
    a0: f64,
    delta_c: f64,
}

impl JkrForms {
    fn new(p: &Pair) -> Self {
        let r = p.reduced_radius;
        let a0 = (9.0 * PI * SURFACE_ENERGY * r * r / p.effective_modulus).cbrt();
        JkrForms {
            pull_off_force: 3.0 * PI * SURFACE_ENERGY * r,
            a0,
            delta_c: a0 * a0 / (2.0 * 6f64.cbrt() * r),
        }
    }
    /// δ(x), x = a/a0.
    fn overlap(&self, x: f64) -> f64 {
        self.delta_c * 6f64.cbrt() * (2.0 * x * x - 4.0 / 3.0 * x.sqrt())
    }
    /// F(x), repulsive positive.
    fn force(&self, x: f64) -> f64 {
        self.pull_off_force * 4.0 * (x.powi(3) - x.powf(1.5))
    }
    /// U(x), zero at a = 0.
    fn potential(&self, x: f64) -> f64 {
        4.0 * 6f64.cbrt()
            * self.pull_off_force
            * self.delta_c
            * (0.8 * x.powi(5) - 4.0 / 3.0 * x.powf(3.5) + x * x / 3.0)
    }
    /// x(δ) on the physical branch x >= x_c = 6^(-2/3), by bisection to the last bit
    /// (δ(x) increases there).
    fn x_of_overlap(&self, delta: f64) -> f64 {
        let (mut lo, mut hi) = (6f64.powf(-2.0 / 3.0), 2.0);
        while self.overlap(hi) < delta {
            hi *= 2.0;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if self.overlap(mid) < delta {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
    /// Energy lost in one undamped make/break cycle: U(break) − U(touch); touch at δ = 0
    /// (x^(3/2) = 2/3), break at the force minimum (`force`: x^(3/2) = 1/2) or at −δ_c
    /// (`displacement`: x = 6^(-2/3)).
    fn cycle_loss(&self, detach_at_force_minimum: bool) -> f64 {
        let touch = (2.0f64 / 3.0).powf(2.0 / 3.0);
        let brk = if detach_at_force_minimum {
            0.5f64.powf(2.0 / 3.0)
        } else {
            6f64.powf(-2.0 / 3.0)
        };
        self.potential(brk) - self.potential(touch)
    }
}

/// Thornton & Ning (1998) restitution without adhesion, q = v_y/v (physics.md §6).
fn thornton_ning_e(q: f64) -> f64 {
    if q >= 1.0 {
        return 1.0;
    }
    ((6.0 * 3f64.sqrt() / 5.0) * (1.0 - q * q / 6.0)).sqrt()
        * (q / (q + 2.0 * (6.0 / 5.0 - q * q / 5.0).sqrt())).powf(0.25)
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        ((a - b) / b).abs()
    }
}

/// The number after `key` in a quantity text ("v = 0.2 m/s" → 0.2 for key "v = ").
fn number_after(text: &str, key: &str) -> f64 {
    let at = text
        .find(key)
        .unwrap_or_else(|| panic!("`{key}` not in `{text}`"));
    let rest = &text[at + key.len()..];
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
        .unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("no number after `{key}` in `{text}`"))
}

fn number(v: &Value) -> f64 {
    v.number().unwrap_or_else(|| panic!("not a number: {v:?}"))
}

fn recorded_checks(name: &str) -> Vec<Check> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(cases::CASES_DIR)
        .join(name);
    let case = Case::load(&dir).unwrap_or_else(|e| panic!("{e}"));
    check_case(&case, CheckOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn closed_form_checks(name: &str) -> Vec<Check> {
    recorded_checks(name)
        .into_iter()
        .filter(|c| c.reference_code.starts_with("closed form"))
        .collect()
}

#[test]
fn the_independent_forms_reproduce_the_physics_md_landmarks() {
    let p = pair();
    let j = JkrForms::new(&p);
    let unit = j.pull_off_force * j.delta_c;
    // physics.md §2: W = 0.9355 (displacement) and 0.4620 (force) F_c δ_c; v_stick 0.11006 and
    // 0.077344 m/s; E_break 1.5426 F_c δ_c; the force minimum at δ = −0.4808 δ_c is −F_c.
    assert!((j.cycle_loss(false) / unit - 0.9355).abs() < 1e-4);
    assert!((j.cycle_loss(true) / unit - 0.4620).abs() < 1e-4);
    let v_stick = |w: f64| (2.0 * w / p.reduced_mass).sqrt();
    assert!(rel(v_stick(j.cycle_loss(false)), 0.11006) < 1e-4);
    assert!(rel(v_stick(j.cycle_loss(true)), 0.077344) < 1e-5);
    let e_break = j.potential(6f64.powf(-2.0 / 3.0)) - j.potential(1.0);
    assert!((e_break / unit - 1.5426).abs() < 1e-4);
    let x_min = 0.5f64.powf(2.0 / 3.0);
    assert!((j.overlap(x_min) / j.delta_c + 0.4808).abs() < 1e-4);
    assert!(rel(-j.force(x_min), j.pull_off_force) < 1e-14);
    // the inversion returns the x it was given
    for x in [0.5, 0.9, 1.0, 1.7, 10.0] {
        assert!(rel(j.x_of_overlap(j.overlap(x)), x) < 1e-13, "x = {x}");
    }
    // Thornton–Ning: e(q → 0) → 1.185 (v/v_y)^(-1/4)
    let q = 1e-8;
    assert!(rel(thornton_ning_e(q), 1.185 * q.powf(0.25)) < 2e-3);
}

#[test]
fn pull_off_closed_form_is_three_pi_gamma_r() {
    let want = JkrForms::new(&pair()).pull_off_force;
    let checks = closed_form_checks("jkr_pulloff");
    assert_eq!(checks.len(), 2, "{checks:#?}");
    for c in &checks {
        assert!(
            rel(number(&c.reference), want) < 1e-15,
            "{}: {:?} vs {want}",
            c.quantity,
            c.reference
        );
    }
}

#[test]
fn undamped_jkr_sticking_and_restitution_closed_forms() {
    let p = pair();
    let j = JkrForms::new(&p);
    // the case runs detach = force (LAMMPS jkr)
    let v_stick = (2.0 * j.cycle_loss(true) / p.reduced_mass).sqrt();
    let checks = closed_form_checks("jkr_headon_undamped");
    let (mut thresholds, mut speeds) = (0, 0);
    for c in &checks {
        let got = number(&c.reference);
        let want = if c.quantity.contains("sticking threshold") {
            thresholds += 1;
            v_stick
        } else {
            speeds += 1;
            let v = number_after(&c.quantity, "v = ");
            (1.0 - (v_stick / v).powi(2)).sqrt()
        };
        assert!(
            rel(got, want) < 1e-13,
            "{}: harness {got} vs independent {want}",
            c.quantity
        );
    }
    assert_eq!((thresholds, speeds), (2, 5), "{checks:#?}");
}

#[test]
fn thornton_ning_textbook_closed_form() {
    let p = pair();
    // yield ratio 0.03 of the case: a_y = 0.03 r, p_y = 2E* a_y/(π R) (no adhesion);
    // v_y = sqrt(π⁵ R³ p_y⁵ / (30 E*⁴ m*)) (physics.md §6)
    let a_y = 0.03 * RADIUS;
    let p_y = 2.0 * p.effective_modulus * a_y / (PI * p.reduced_radius);
    let v_y = (PI.powi(5) * p.reduced_radius.powi(3) * p_y.powi(5)
        / (30.0 * p.effective_modulus.powi(4) * p.reduced_mass))
        .sqrt();
    assert!(
        (p_y / 1.06e9 - 1.0).abs() < 0.01 && (v_y / 0.72 - 1.0).abs() < 0.01,
        "physics.md check value: p_y {p_y:e}, v_y {v_y}"
    );
    let checks = closed_form_checks("tn_headon");
    assert_eq!(checks.len(), 5, "{checks:#?}");
    for c in &checks {
        let k = number_after(&c.quantity, "v = ");
        let printed_v_y = number_after(&c.quantity, "v_y = ");
        assert!(rel(printed_v_y, v_y) < 1e-6, "{}: v_y {v_y}", c.quantity);
        let want = thornton_ning_e(1.0 / k);
        let got = number(&c.reference);
        assert!(
            rel(got, want) < 1e-13,
            "{}: harness {got} vs independent {want}",
            c.quantity
        );
    }
}

#[test]
fn lammps_spring_laws_closed_forms() {
    let p = pair();
    let j = JkrForms::new(&p);
    let (dt, mu_s) = (1e-10, 0.5);
    let (k_roll, mu_roll) = (0.7539822368615503, 5.333333333333333e-3);
    let r = p.reduced_radius;
    // the scenes: monomer 2 at x = 1.199833735e-6 m; slide moves it along y at 1e-3 m/s,
    // roll and twist counter-rotate the pair at a relative 1e3 and 1e4 rad/s
    let x2 = 1.199833735e-6;
    let at = |step: f64, slide: bool| {
        let t = step * dt;
        let y = if slide { 1e-3 * t } else { 0.0 };
        let overlap = 2.0 * RADIUS - (x2 * x2 + y * y).sqrt();
        let x = j.x_of_overlap(overlap);
        let a = x * j.a0;
        let load = (j.force(x) + 2.0 * j.pull_off_force).abs();
        (t, a, load)
    };
    let checks = closed_form_checks("lammps_springs");
    let mut matched = 0;
    for c in checks.iter().filter(|c| c.reference.number().is_some()) {
        let step = number_after(&c.quantity, "step ");
        let limit = c.quantity.contains("(limit)");
        let mode = c.quantity.split(':').next().unwrap();
        let (t, a, load) = at(step, mode == "slide");
        let k_t = 8.0 * p.effective_shear_modulus * a;
        let (spring, cap) = match mode {
            "slide" => (k_t * 1e-3 * t, mu_s * load),
            "roll" => (k_roll * r * r * 1e3 * t, r * mu_roll * load),
            "twist" => (0.5 * k_t * a * a * 1e4 * t, 2.0 / 3.0 * a * mu_s * load),
            other => panic!("unknown mode {other}"),
        };
        let want = if limit { cap } else { spring };
        let got = number(&c.reference);
        // the harness inverts δ → a with the engine's solver (relative error <= 1e-12,
        // physics.md §2); here by bisection to the last bit
        assert!(
            rel(got, want) < 1e-11,
            "{}: harness {got:e} vs independent {want:e} (rel {:e})",
            c.quantity,
            rel(got, want)
        );
        matched += 1;
    }
    assert_eq!(matched, 6, "{checks:#?}");
}
