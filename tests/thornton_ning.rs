//! Thornton–Ning normal model (physics.md §6): the textbook variant against the closed form of
//! Thornton & Ning (1998), and the liggghts variant against outputs recorded from the Debian
//! `liggghts` binary (LIGGGHTS-PUBLIC 3.8.0) at the same dt, from the same initial bits.
//! Run with `-- --nocapture` to see the measured numbers.

mod common;

use dustmd::contact::{ContactModel, Detach, Normal, TnVariant, YieldLimit};
use dustmd::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
use dustmd::experiment::collide::{collide, CollisionResult, MonomerCollision};
use dustmd::material::{Material, PairProperties};
use dustmd::scene::Scene;
use dustmd::theory;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn tn_model(variant: TnVariant, ratio: f64) -> ContactModel {
    let mut m = ContactModel::jkr(Detach::Displacement);
    m.normal = Normal::ThorntonNing(dustmd::contact::TnNormal {
        variant,
        yield_limit: YieldLimit::Ratio(ratio),
    });
    m
}

/// Yield velocity of silica monomers at yield ratio 0.03 (w = 0), m/s.
fn v_y() -> f64 {
    let p = PairProperties::same(&Material::SILICA);
    let n = theory::tn_numbers(&Material::SILICA, 0.03);
    assert!(
        (n.yield_velocity
            / theory::tn_yield_velocity(
                p.reduced_radius,
                p.effective_modulus,
                n.yield_stress,
                p.reduced_mass
            )
            - 1.0)
            .abs()
            < 1e-15
    );
    n.yield_velocity
}

fn textbook(v: f64, dt_scale: f64) -> CollisionResult {
    let mut c = MonomerCollision::new(tn_model(TnVariant::Textbook, 0.03), v);
    let dt = dustmd::experiment::collide::default_dt(&c.material, &c.model, v);
    c.dt = Some(dt * dt_scale);
    let r = collide(&c).unwrap();
    assert_eq!(r.outcome, "bounce");
    r
}

#[test]
fn check_values_of_physics_md() {
    let n = theory::tn_numbers(&Material::SILICA, 0.03);
    eprintln!(
        "ratio 0.03, w = 0: p_y = {:.5e} Pa, v_y = {:.6} m/s (physics.md: 1.06 GPa, 0.72 m/s)",
        n.yield_stress, n.yield_velocity
    );
    assert!((n.yield_stress / 1.06e9 - 1.0).abs() < 2e-3);
    assert!((n.yield_velocity / 0.72 - 1.0).abs() < 2e-3);
    assert!((n.asymptote_prefactor - 1.185).abs() < 5e-4);
}

#[test]
fn textbook_restitution_matches_the_closed_form() {
    let vy = v_y();
    for ratio in [1.5, 2.0, 5.0, 10.0, 30.0] {
        let v = ratio * vy;
        let e_th = theory::tn_restitution(v, vy);
        let r = textbook(v, 1.0);
        let half = textbook(v, 0.5);
        let diff = r.e - e_th;
        eprintln!(
            "textbook v/v_y = {ratio:>4}: e = {:.7} (dt {:.3e} s), {:.7} (dt/2), closed form {e_th:.7}, diff {diff:+.2e}, dt/2 diff {:+.2e}",
            r.e,
            r.dt,
            half.e,
            half.e - e_th
        );
        // converged: halving dt changes e by far less than the tolerance
        assert!((r.e - half.e).abs() <= 1e-4, "{} vs {}", r.e, half.e);
        assert!(diff.abs() <= 1e-3, "v/v_y = {ratio}: {} vs {e_th}", r.e);
        assert!((half.e - e_th).abs() <= 1e-3);
        assert!((r.e - r.e_v).abs() <= 1e-12);
    }
}

#[test]
fn textbook_is_elastic_below_the_yield_velocity() {
    let vy = v_y();
    for ratio in [0.2, 0.6, 0.95] {
        let r = textbook(ratio * vy, 1.0);
        let k0 = 0.25 * Material::SILICA.mass_of(0.6e-6) * (ratio * vy).powi(2);
        eprintln!(
            "textbook v/v_y = {ratio}: e = {:.8}, plastic + make/break booking {:.2e} K0",
            r.e,
            r.dissipated[dustmd::channel::Channel::Hysteresis] / k0
        );
        assert!((r.e - 1.0).abs() <= 1e-5, "{}", r.e);
        // no plastic work: only the make booking −U(δ₁), δ₁ < v dt, is in the channel
        assert!(
            r.dissipated[dustmd::channel::Channel::Hysteresis] <= 0.0
                && r.dissipated[dustmd::channel::Channel::Hysteresis].abs() <= 1e-4 * k0
        );
        assert_eq!(theory::tn_restitution(ratio * vy, vy), 1.0);
    }
}

#[test]
fn textbook_slope_of_log_e_tends_to_minus_one_quarter() {
    let vy = v_y();
    let ratios = [3.0, 10.0, 30.0, 100.0];
    let e: Vec<f64> = ratios.iter().map(|&s| textbook(s * vy, 1.0).e).collect();
    let mut last_gap = f64::INFINITY;
    for k in 1..ratios.len() {
        let slope = (e[k] / e[k - 1]).ln() / (ratios[k] / ratios[k - 1]).ln();
        let th = (theory::tn_restitution(ratios[k] * vy, vy)
            / theory::tn_restitution(ratios[k - 1] * vy, vy))
        .ln()
            / (ratios[k] / ratios[k - 1]).ln();
        eprintln!(
            "d ln e / d ln v over v/v_y = {}..{}: {slope:.5} (closed form {th:.5})",
            ratios[k - 1],
            ratios[k]
        );
        assert!((slope - th).abs() < 1e-3);
        let gap = (slope + 0.25).abs();
        assert!(gap < last_gap, "the slope does not approach -1/4");
        last_gap = gap;
    }
    assert!(last_gap < 0.005, "{last_gap}");
    let asym = theory::tn_restitution_asymptote(100.0 * vy, vy);
    assert!((e[3] / asym - 1.0).abs() < 5e-3, "{} vs {asym}", e[3]);
}

/// Largest |K + U + D − E0| over the run and at the end, over E0 (the initial kinetic energy),
/// for a head-on collision set up from a scene.
fn budget(model: &str, v: f64, dt: f64, gap: f64) -> (f64, f64, f64) {
    let text = common::two_monomer_scene(model, v, gap, &format!("dt = {dt:e}\nsteps = 1"));
    let sc = common::scene(&text, "budget.toml");
    let mut sim = Simulation::new(
        sc.build_system(),
        RunOptions {
            dt,
            skin: None,
            backend: Backend::Serial,
            kernel: KernelChoice::Specialized,
        },
    )
    .unwrap();
    let e0 = sim.energy().total();
    let mut worst: f64 = 0.0;
    let mut touched = false;
    let mut steps_after = 0;
    while steps_after < 20 {
        sim.step().unwrap();
        worst = worst.max((sim.energy().total() - e0).abs());
        touched |= sim.last.active > 0;
        if touched && sim.last.active == 0 {
            steps_after += 1;
        }
    }
    let p = &sim.system.particles;
    let e = (p.velocity[0] - p.velocity[1]).norm() / v;
    (worst / e0, (sim.energy().total() - e0).abs() / e0, e)
}

#[test]
fn textbook_energy_budget_closes_with_order_dt() {
    let vy = v_y();
    let v = 5.0 * vy;
    let model = "normal = { kind = \"thornton_ning\", variant = \"textbook\", yield_ratio = 0.03 }";
    let base = 4e-12;
    let mut prev: Option<(f64, f64)> = None;
    for k in 0..4 {
        let dt = base / f64::from(1 << k);
        let (worst, end, e) = budget(model, v, dt, 1.234e-10);
        eprintln!(
            "textbook budget v = 5 v_y, dt = {dt:.3e} s: max |K+U+D - E0| = {worst:.3e} E0, at the end {end:.3e} E0 (e = {e:.7})"
        );
        if let Some((w_prev, _)) = prev {
            // at least first order: halving dt at least ~halves the error
            assert!(worst < 0.6 * w_prev, "{worst} vs {w_prev}");
        }
        prev = Some((worst, end));
    }
    let (worst, _) = prev.unwrap();
    assert!(worst < 1e-5, "{worst}");
}

#[test]
fn liggghts_energy_budget_closes() {
    // The liggghts variant books its dissipation from the work, so K + U + D is off only by
    // the work of the creation step (the snap-in to −(8/9)F_c, O(F_c v dt), physics.md §8) plus
    // the O(dt²) Verlet fluctuation; halving dt halves it.
    for (gamma, v) in [(0.0, 7.1), (0.02, 7.1), (0.02, 1.3)] {
        let model =
            "normal = { kind = \"thornton_ning\", variant = \"liggghts\", yield_ratio = 0.05 }";
        let mut prev: Option<(f64, f64)> = None;
        for dt in [2e-12, 1e-12] {
            let text =
                common::two_monomer_scene(model, v, 1.234e-10, &format!("dt = {dt:e}\nsteps = 1"))
                    .replace(
                        "material = \"silica\"",
                        &format!("material = {{ preset = \"silica\", surface_energy = {gamma} }}"),
                    );
            let sc = common::scene(&text, "liggghts_budget.toml");
            let mut sim = Simulation::new(
                sc.build_system(),
                RunOptions {
                    dt,
                    skin: None,
                    backend: Backend::Serial,
                    kernel: KernelChoice::Specialized,
                },
            )
            .unwrap();
            let e0 = sim.energy().total();
            let mut worst: f64 = 0.0;
            let mut touched = false;
            let mut after = 0;
            // U is the energy recoverable along the unloading curve: then D only grows, up to
            // the O(dt) non-conservation of the increments themselves (w = 0: a = sqrt(R delta)
            // at the new overlap overshoots the Hertz force by ~k d_delta/2 on loading, which
            // is why e = 1.0007 > 1 at 1.3 m/s in LIGGGHTS too), and, with adhesion, the
            // passage through the force minimum −F_c, where the law's stiffness vanishes and
            // the branch flips only after the step overshoots (measured: 5.5e-5 E0 at 2e-12 s,
            // 4.3e-5 E0 at 1e-12 s); a wrong U would make D swing by O(U) whatever dt
            let (mut d_peak, mut d_drop) = (f64::NEG_INFINITY, 0.0f64);
            while after < 20 {
                sim.step().unwrap();
                worst = worst.max((sim.energy().total() - e0).abs() / e0);
                let d = sim.dissipated[dustmd::channel::Channel::Hysteresis];
                if touched {
                    d_drop = d_drop.max((d_peak - d) / e0);
                    d_peak = d_peak.max(d);
                }
                touched |= sim.last.active > 0;
                if touched && sim.last.active == 0 {
                    after += 1;
                }
            }
            let end = (sim.energy().total() - e0).abs() / e0;
            eprintln!(
                "liggghts budget gamma = {gamma}, v = {v}, dt = {dt:e} s: max |K+U+D - E0| = {worst:.3e} E0, at the end {end:.3e} E0, largest decrease of D {d_drop:.2e} E0"
            );
            assert!(d_drop < 1e-3, "{d_drop}");
            // snap-in bound F_c v dt (F_c = (3/2) pi w R, w = 2 gamma) plus the Verlet fluctuation
            let snap = 1.5 * std::f64::consts::PI * 2.0 * gamma * 0.3e-6 * v * dt / e0;
            assert!(worst < snap + 2e-6, "{worst} vs {snap}");
            if let Some((w, dd)) = prev {
                assert!(worst < 0.6 * w || worst < 1e-12, "{worst} vs {w}");
                if gamma == 0.0 {
                    assert!(d_drop < 0.6 * dd, "{d_drop} vs {dd}");
                }
            }
            prev = Some((worst, d_drop));
        }
    }
}

// ------------------------------------------------------------------ liggghts binary

fn fixture_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/liggghts_tn")
}

/// One recorded LIGGGHTS case: `key value` lines and `trace step delta force vrel` lines.
struct Recorded {
    name: String,
    keys: BTreeMap<String, String>,
    trace: Vec<(u64, f64, f64, f64)>,
}

impl Recorded {
    fn load(path: &Path) -> Recorded {
        let text = std::fs::read_to_string(path).unwrap();
        let mut keys = BTreeMap::new();
        let mut trace = vec![];
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let f: Vec<&str> = line.split_whitespace().collect();
            if f[0] == "trace" {
                trace.push((
                    f[1].parse().unwrap(),
                    f[2].parse().unwrap(),
                    f[3].parse().unwrap(),
                    f[4].parse().unwrap(),
                ));
            } else {
                keys.insert(f[0].to_string(), f[1].to_string());
            }
        }
        Recorded {
            name: path.file_name().unwrap().to_string_lossy().into(),
            keys,
            trace,
        }
    }
    fn f(&self, k: &str) -> f64 {
        self.keys[k].parse().unwrap()
    }
    fn s(&self, k: &str) -> &str {
        &self.keys[k]
    }
}

fn recorded_cases(dir: &Path) -> Vec<Recorded> {
    let mut v: Vec<Recorded> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "txt"))
        .map(|p| Recorded::load(&p))
        .collect();
    v.sort_by(|a, b| a.name.cmp(&b.name));
    v
}

/// Trace of the engine on a recorded case: per step (overlap, repulsive force, v_rel).
fn engine_run(rec: &Recorded) -> Vec<(f64, f64, f64)> {
    let gamma = 0.5 * rec.f("surface_energy_w");
    let text = format!(
        "version = 1\nmaterial = {{ preset = \"silica\", surface_energy = {gamma:e} }}\n\
         [model]\nnormal = {{ kind = \"thornton_ning\", variant = \"liggghts\", yield_ratio = {} }}\n\
         [[bodies]]\nmonomers = [[{}, 0.0, 0.0]]\nvelocity = [{}, 0.0, 0.0]\n\
         [[bodies]]\nmonomers = [[{}, 0.0, 0.0]]\nvelocity = [{}, 0.0, 0.0]\n\
         [run]\ndt = {}\nsteps = {}\n",
        rec.s("yield_ratio"),
        rec.s("x1"),
        rec.s("vx1"),
        rec.s("x2"),
        rec.s("vx2"),
        rec.s("dt"),
        rec.s("steps"),
    );
    let sc = Scene::from_str(&text, Path::new(&rec.name)).unwrap();
    let mut sim = Simulation::new(
        sc.build_system(),
        RunOptions {
            dt: rec.f("dt"),
            skin: None,
            backend: Backend::Serial,
            kernel: KernelChoice::Specialized,
        },
    )
    .unwrap();
    let steps: u64 = rec.s("steps").parse().unwrap();
    let mut out = vec![(0.0, 0.0, 0.0)];
    for _ in 0..steps {
        sim.step().unwrap();
        let p = &sim.system.particles;
        let d = 1.2e-6 - (p.position[1] - p.position[0]).norm();
        out.push((d, p.force[1].x, p.velocity[0].x - p.velocity[1].x));
    }
    out
}

#[test]
fn liggghts_variant_reproduces_the_liggghts_binary() {
    let cases = recorded_cases(&fixture_dir());
    assert_eq!(cases.len(), 8);
    let mut worst: f64 = 0.0;
    for rec in &cases {
        let run = engine_run(rec);
        let v_out = run.last().unwrap().2.abs();
        let rel = v_out / rec.f("v_out") - 1.0;
        let f_scale = rec.f("max_force");
        let mut trace_err: f64 = 0.0;
        for &(step, delta, force, _) in &rec.trace {
            let (d, f, _) = run[step as usize];
            trace_err = trace_err.max((f - force).abs() / f_scale);
            assert!(
                (d - delta).abs() < 1e-6 * rec.f("max_overlap"),
                "{} step {step}",
                rec.name
            );
        }
        let contact: Vec<usize> = (0..run.len()).filter(|&k| run[k].0 > 0.0).collect();
        let max_f = run.iter().map(|r| r.1).fold(f64::NEG_INFINITY, f64::max);
        let max_t = run.iter().map(|r| -r.1).fold(0.0, f64::max);
        let f_c = 1.5 * std::f64::consts::PI * rec.f("surface_energy_w") * 0.3e-6;
        eprintln!(
            "{}: v_out {v_out:.12} vs LIGGGHTS {:.12} (rel {rel:+.2e}), force trace {trace_err:.2e} F_max, \
             max force rel {:+.2e}, max tension {max_t:.6e} vs {:.6e} N ({:.4} F_c), e = {:.6}",
            rec.name,
            rec.f("v_out"),
            max_f / f_scale - 1.0,
            rec.f("max_tension"),
            if f_c > 0.0 { max_t / f_c } else { 0.0 },
            v_out / rec.f("vin")
        );
        assert_eq!(
            contact[0] as u64,
            rec.f("first_contact") as u64,
            "{}",
            rec.name
        );
        assert_eq!(
            *contact.last().unwrap() as u64,
            rec.f("last_contact") as u64
        );
        assert!(
            rel.abs() <= 1e-6,
            "{}: {v_out} vs {}",
            rec.name,
            rec.f("v_out")
        );
        assert!(trace_err <= 1e-6, "{}", rec.name);
        assert!((max_f / f_scale - 1.0).abs() <= 1e-6);
        if rec.f("max_tension") > 0.0 {
            assert!((max_t / rec.f("max_tension") - 1.0).abs() <= 1e-6);
        }
        worst = worst.max(rel.abs());
    }
    eprintln!(
        "liggghts variant vs LIGGGHTS 3.8.0 binary: worst relative v_out difference {worst:.2e}"
    );
}

#[test]
fn live_liggghts_reproduces_the_recorded_outputs() {
    let scratch = tempfile::tempdir().unwrap();
    let found = std::process::Command::new("liggghts")
        .args(["-log", "none", "-h"])
        .current_dir(scratch.path())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok();
    if !found {
        assert!(
            !common::in_ci(),
            "liggghts missing in CI (ci/test installs it)"
        );
        eprintln!("liggghts not on PATH: live check skipped");
        return;
    }
    let out = tempfile::tempdir().unwrap();
    let st = std::process::Command::new("python3")
        .arg(fixture_dir().join("record.py"))
        .arg(out.path())
        .stdout(std::process::Stdio::null())
        .status();
    match st {
        Ok(s) => assert!(s.success(), "record.py failed"),
        Err(e) => {
            assert!(!common::in_ci(), "python3 is needed to re-record: {e}");
            eprintln!("python3 not found: live check skipped");
            return;
        }
    }
    for rec in recorded_cases(&fixture_dir()) {
        let live = Recorded::load(&out.path().join(&rec.name));
        assert_eq!(live.keys, rec.keys, "{}", rec.name);
        assert_eq!(live.trace, rec.trace, "{}", rec.name);
    }
}

#[test]
fn variants_differ_as_physics_md_says() {
    // without adhesion the liggghts law has the textbook slope but sits 4–8 % below it above
    // 5 v_y: its unloading stiffness is 2E*sqrt(R δ) of the total overlap (R_p = R when w = 0),
    // stiffer than the textbook 2E*sqrt(R_p (δ − δ_p)), so less elastic energy comes back
    let mut e_prev: Option<(f64, f64)> = None;
    for ratio in [1.5, 2.0, 5.0, 10.0, 30.0] {
        let mut m = Material::SILICA;
        m.surface_energy = 0.0;
        let p = PairProperties::same(&m);
        let model = tn_model(TnVariant::Liggghts, 0.05);
        let pp = dustmd::contact::PairParams::new(p, 0.17, &model);
        let vy = pp.thornton_ning.yield_velocity(p.reduced_mass);
        let v = ratio * vy;
        let mut c = MonomerCollision::new(model, v);
        c.material = m;
        c.dt = Some(2e-12 * 2.6 / v);
        let e_l = collide(&c).unwrap().e;
        let e_t = theory::tn_restitution(v, vy);
        eprintln!(
            "w = 0, ratio 0.05, v/v_y = {ratio}: liggghts e = {e_l:.5}, textbook {e_t:.5} ({:+.2} %)",
            100.0 * (e_l / e_t - 1.0)
        );
        assert!(e_l < e_t);
        if ratio >= 5.0 {
            assert!((-0.08..=-0.04).contains(&(e_l / e_t - 1.0)));
        }
        if let Some((r0, e0)) = e_prev {
            let slope = (e_l / e0).ln() / (ratio / r0).ln();
            eprintln!("  liggghts d ln e / d ln v over {r0}..{ratio}: {slope:.4}");
            if r0 >= 10.0 {
                assert!((slope + 0.25).abs() < 0.02, "{slope}");
            }
        }
        e_prev = Some((ratio, e_l));
    }
}

// ------------------------------------------------------------------ scene and CLI

fn scene_err(normal: &str, extra: &str) -> String {
    let text = format!(
        "version = 1\n{extra}\n[model]\nnormal = {normal}\n[[bodies]]\nmonomers = [[0.0, 0.0, 0.0]]\n\
         [[bodies]]\nmonomers = [[1.3e-6, 0.0, 0.0]]\n[run]\ndt = 1e-12\nsteps = 10\n"
    );
    match Scene::from_str(&text, Path::new("tn_scene.toml")) {
        Ok(_) => panic!("accepted: {normal}"),
        Err(e) => {
            let m = e.to_string();
            assert!(m.contains("tn_scene.toml"), "{m}");
            m
        }
    }
}

#[test]
fn scene_errors_name_key_and_range() {
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "{ kind = \"thornton_ning\", variant = \"soft\", yield_ratio = 0.03 }",
            "",
            &["`model.normal.variant`", "unknown variant `soft`", "\"textbook\"", "\"liggghts\""],
        ),
        (
            "{ kind = \"thornton_ning\" }",
            "",
            &["`model.normal`", "exactly one of `yield_stress` and `yield_ratio`"],
        ),
        (
            "{ kind = \"thornton_ning\", yield_ratio = 0.03, yield_stress = 1e9 }",
            "",
            &["`model.normal`", "exactly one of"],
        ),
        (
            "{ kind = \"thornton_ning\", yield_ratio = 1.5 }",
            "",
            &["`model.normal.yield_ratio`", "1.5e0 is out of range", "0 < yield_ratio <= 1"],
        ),
        (
            "{ kind = \"thornton_ning\", yield_stress = -1e9 }",
            "",
            &["`model.normal.yield_stress`", "out of range", "> 0 Pa"],
        ),
        (
            "{ kind = \"thornton_ning\", variant = \"liggghts\", yield_stress = 1e9 }",
            "",
            &["`model.normal.yield_stress`", "yield_ratio"],
        ),
        (
            "{ kind = \"thornton_ning\", variant = \"liggghts\", yield_ratio = 1e-4 }",
            "",
            &["`model.normal.yield_ratio`", "Invalid yield stress", "p_y"],
        ),
        (
            "{ kind = \"thornton_ning\", yield_ratio = 0.03, detach = \"force\" }",
            "",
            &["`model.normal.detach`", "unknown key", "kind, variant, yield_stress, yield_ratio"],
        ),
        (
            "{ kind = \"thornton_ning\", variant = \"liggghts\", yield_ratio = 0.05 }\ndamping = { kind = \"constant\", coefficient = 1e-6 }",
            "",
            &["`model.damping`", "no normal damping"],
        ),
    ];
    for (normal, extra, parts) in cases {
        let m = scene_err(normal, extra);
        for p in *parts {
            assert!(m.contains(p), "`{p}` missing from: {m}");
        }
    }
    // a valid one, default variant textbook
    let sc = common::scene(
        &common::two_monomer_scene(
            "normal = { kind = \"thornton_ning\", yield_stress = 1.06e9 }",
            1.0,
            1e-10,
            "dt = 1e-12\nsteps = 10",
        ),
        "ok.toml",
    );
    assert_eq!(
        sc.model.normal,
        Normal::ThorntonNing(dustmd::contact::TnNormal {
            variant: TnVariant::Textbook,
            yield_limit: YieldLimit::Stress(1.06e9)
        })
    );
    assert!(sc.model.history_layout().normal);
    assert!(!ContactModel::jkr(Detach::Force).history_layout().normal);
}

fn dustmd(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_dustmd"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn collide_cli_runs_thornton_ning() {
    let out = dustmd(&[
        "collide",
        "--normal",
        "thornton-ning",
        "--yield-ratio",
        "0.03",
        "--velocity",
        "3.6",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let e = v["e"].as_f64().unwrap();
    let e_th = theory::tn_restitution(3.6, v_y());
    assert!((e - e_th).abs() < 1e-3, "{e} vs {e_th}");
    assert!(v["dissipated"]["hysteresis"].as_f64().unwrap() > 0.0);
    let text = dustmd(&[
        "collide",
        "--normal",
        "thornton-ning",
        "--yield-stress",
        "1.06e9",
        "--velocity",
        "3.6",
    ]);
    let t = String::from_utf8_lossy(&text.stdout);
    assert!(t.contains("closed form") && t.contains("v_y ="), "{t}");
    let lig = dustmd(&[
        "collide",
        "--normal",
        "thornton-ning",
        "--tn-variant",
        "liggghts",
        "--yield-ratio",
        "0.05",
        "--surface-energy",
        "0",
        "--velocity",
        "7.1",
        "--json",
    ]);
    assert!(
        lig.status.success(),
        "{}",
        String::from_utf8_lossy(&lig.stderr)
    );
    for (args, needle) in [
        (
            &["collide", "--normal", "thornton-ning"][..],
            "exactly one of --yield-ratio",
        ),
        (
            &["collide", "--yield-ratio", "0.03"][..],
            "belong to --normal thornton-ning",
        ),
        (
            &["collide", "--normal", "thornton-ning", "--yield-ratio", "2"][..],
            "(0, 1]",
        ),
        (
            &[
                "collide",
                "--normal",
                "thornton-ning",
                "--tn-variant",
                "liggghts",
                "--yield-stress",
                "1e9",
            ][..],
            "takes yield_ratio",
        ),
        (
            &[
                "collide",
                "--normal",
                "thornton-ning",
                "--yield-ratio",
                "0.03",
                "--surface-energy=-1",
            ][..],
            "--surface-energy",
        ),
    ] {
        let out = dustmd(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
