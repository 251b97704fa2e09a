//! Guards against silent wrong physics in aggregate collisions and their inputs: the impact
//! parameter's range and the "miss" outcome, aggregate files cut or edited (geometry check),
//! and flags that do not apply to a mode of `collide`.

mod common;
use common::lattice;
use dustmd::aggregate::Geometry;
use dustmd::experiment::aggregate_collision::{self, AggregateCollision};
use dustmd::material::Material;
use dustmd::output::aggregate_io::{self, Format};
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;
use std::process::Command;

fn dustmd(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dustmd"))
        .args(args)
        .output()
        .unwrap()
}

fn collision(
    a: Vec<Vector3<f64>>,
    b: Vec<Vector3<f64>>,
    v: f64,
    impact: f64,
) -> AggregateCollision {
    let material = Material::SILICA;
    AggregateCollision {
        material,
        model: dustmd::preset::seizinger_silicate().model_for(&material),
        projectile: a,
        target: b,
        orientation_projectile: UnitQuaternion::identity(),
        orientation_target: UnitQuaternion::identity(),
        velocity: v,
        impact_parameter: impact,
        dt: 2e-10,
        gap: 1e-8,
        time_cap: 2e-6,
        hold_steps: 1000,
        settle_time: 2e-7,
        thresholds: Default::default(),
        record_every: 0,
        parallel: false,
        dump: None,
        order: dustmd::engine::system::ParticleOrder::Input,
    }
}

/// Two monomers touching at the JKR equilibrium distance, along x: outer radius 2r.
fn dumbbell() -> Vec<Vector3<f64>> {
    let d = Geometry::equilibrium(&Material::SILICA).contact_distance;
    vec![
        Vector3::new(-d / 2.0, 0.0, 0.0),
        Vector3::new(d / 2.0, 0.0, 0.0),
    ]
}

#[test]
fn impact_parameter_beyond_the_bodies_is_refused_with_the_range() {
    let (a, b) = (lattice(100, 1), lattice(100, 2));
    for impact in [0.1, 1.0, f64::NAN, -1e-7] {
        let c = collision(a.positions.clone(), b.positions.clone(), 0.1, impact);
        let e = aggregate_collision::run(&c).unwrap_err().to_string();
        assert!(
            e.contains("impact_parameter") && e.contains("0 <= b <"),
            "b = {impact}: {e}"
        );
    }
}

#[test]
fn bodies_whose_paths_do_not_cross_miss_and_have_no_restitution() {
    // lateral distance 3r > 2r for every pair, b = 3r < 4r = the sum of the outer radii
    let r = Material::SILICA.radius;
    let c = collision(dumbbell(), dumbbell(), 0.1, 3.0 * r);
    let res = aggregate_collision::run(&c).unwrap();
    assert_eq!(res.outcome, "miss");
    assert_eq!(res.stopped_by, "miss");
    assert!(
        res.e.is_nan() && res.e_v.is_nan(),
        "e = {}, e_v = {}",
        res.e,
        res.e_v
    );
    assert_eq!(res.fragment_sizes, vec![2, 2]);
    assert_eq!((res.inter_body_made, res.inter_body_peak), (0, 0));
    assert_eq!(res.contact_duration, 0.0);
    // the same bodies head-on touch through one pair of monomers
    let c = collision(dumbbell(), dumbbell(), 0.1, 0.0);
    let res = aggregate_collision::run(&c).unwrap();
    assert_ne!(res.outcome, "miss");
    assert_eq!(res.inter_body_peak, 1, "{res:?}");
    assert!(res.inter_body_made >= 1 && res.inter_body_broken <= res.inter_body_made);
    assert!(res.contact_duration > 0.0 && res.contact_duration <= res.time);
}

#[test]
fn a_path_that_crosses_is_not_a_miss() {
    // lateral distance 1.9r < 2r: the outer monomers touch in passing
    let r = Material::SILICA.radius;
    let c = collision(dumbbell(), dumbbell(), 0.1, 1.9 * r);
    let res = aggregate_collision::run(&c).unwrap();
    assert_ne!(res.outcome, "miss", "{res:?}");
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// Drop the exponent of the last number of the file: `6.86e-6` becomes `6.86` (metres away).
fn cut_last_exponent(text: &str) -> String {
    let t = text.trim_end();
    let e = t.rfind('e').expect("an exponent in the last number");
    format!("{}\n", &t[..e])
}

#[test]
fn an_aggregate_file_cut_inside_its_last_number_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = lattice(100, 3);
    for format in [Format::Native, Format::ExtendedXyz] {
        let text = match format {
            Format::Native => aggregate_io::to_native(&a),
            Format::ExtendedXyz => aggregate_io::to_extended_xyz(&a),
        };
        let good = write(dir.path(), "good.txt", &text);
        assert!(aggregate_io::load(&good).is_ok(), "{format:?}");
        // extended XYZ ends in the radius column: cut the z column instead
        let cut = match format {
            Format::Native => cut_last_exponent(&text),
            Format::ExtendedXyz => {
                let t = text.trim_end();
                let last = t.rfind('\n').unwrap();
                let cols: Vec<&str> = t[last + 1..].split_whitespace().collect();
                let z = &cols[3][..cols[3].rfind('e').unwrap()];
                format!(
                    "{}\n{} {} {} {z} {}\n",
                    &t[..last],
                    cols[0],
                    cols[1],
                    cols[2],
                    cols[4]
                )
            }
        };
        let bad = write(dir.path(), "cut.txt", &cut);
        let e = aggregate_io::load(&bad).unwrap_err().to_string();
        assert!(
            e.contains("cut.txt")
                && e.contains("monomer 100 of 100")
                && e.contains("not connected"),
            "{format:?}: {e}"
        );
        assert!(e.contains("valid:"), "{e}");
    }
}

#[test]
fn an_aggregate_file_with_coincident_monomers_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut a = lattice(50, 4);
    let twin = a.positions[7] + Vector3::new(1e-9, 0.0, 0.0);
    a.positions.push(twin);
    let p = write(dir.path(), "twin.agg", &aggregate_io::to_native(&a));
    let e = aggregate_io::load(&p).unwrap_err().to_string();
    assert!(e.contains("monomers 8 and 51"), "{e}");
}

#[test]
fn collide_refuses_flags_of_the_other_mode() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.agg"), dir.path().join("b.agg"));
    aggregate_io::save(&lattice(30, 5), &a, Format::Native).unwrap();
    aggregate_io::save(&lattice(30, 6), &b, Format::Native).unwrap();
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    let agg = ["collide", "--projectile", a, "--target", b];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec!["collide", "--dump", "x.xyz"],
            "--dump applies to aggregate",
        ),
        (
            vec!["collide", "--channels", "c.csv"],
            "--channels applies to aggregate",
        ),
        (
            vec!["collide", "--time-cap", "1e-6"],
            "--time-cap applies to aggregate",
        ),
        (
            vec!["collide", "--orientation-seed", "3"],
            "--orientation-seed applies",
        ),
        (
            vec!["collide", "--threads", "2"],
            "--threads applies to aggregate",
        ),
        (
            vec!["collide", "--normal", "hertz", "--detach", "force"],
            "--detach applies to the JKR",
        ),
        (vec!["collide", "--gap=-1e-9"], "--gap -1e-9"),
        (
            [&agg[..], &["--stick-periods", "5"]].concat(),
            "--stick-periods applies to monomer",
        ),
        (
            [&agg[..], &["--dump-every", "10"]].concat(),
            "--dump-every needs --dump",
        ),
        (
            [&agg[..], &["--dump", "d.xyz", "--dump-every", "0"]].concat(),
            "--dump-every 0",
        ),
        ([&agg[..], &["--threads", "0"]].concat(), "1 <= threads <="),
        (
            [&agg[..], &["--threads", "100000"]].concat(),
            "1 <= threads <=",
        ),
        (
            [&agg[..], &["--impact-parameter", "0.1"]].concat(),
            "beyond the bodies' extent",
        ),
    ];
    for (args, want) in cases {
        let out = dustmd(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: `{err}` lacks `{want}`");
    }
}

#[test]
fn aggregate_collide_threads_and_gap_are_honoured() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.agg"), dir.path().join("b.agg"));
    aggregate_io::save(&lattice(60, 7), &a, Format::Native).unwrap();
    aggregate_io::save(&lattice(60, 8), &b, Format::Native).unwrap();
    let run = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec![
            "collide",
            "--model",
            "wada",
            "--projectile",
            a.to_str().unwrap(),
            "--target",
            b.to_str().unwrap(),
            "--velocity",
            "0.3",
            "--time-cap",
            "1e-6",
            "--json",
        ];
        args.extend_from_slice(extra);
        let out = dustmd(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        v.as_object_mut().unwrap().remove("wall_time_s");
        v
    };
    let one = run(&[]);
    assert_eq!(one, run(&["--threads", "2"]), "1 and 2 threads differ");
    // a larger gap is a longer free flight: more steps
    let far = run(&["--gap", "5e-8"]);
    assert!(
        far["steps"].as_u64().unwrap() > one["steps"].as_u64().unwrap(),
        "{} vs {}",
        far["steps"],
        one["steps"]
    );
}

#[test]
fn one_json_schema_across_collide_run_and_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.agg"), dir.path().join("b.agg"));
    aggregate_io::save(&lattice(30, 9), &a, Format::Native).unwrap();
    aggregate_io::save(&lattice(30, 10), &b, Format::Native).unwrap();
    let scene =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/scenes/headon_force.toml");
    let out = dir.path().join("run");
    let docs: Vec<(&str, Vec<&str>)> = vec![
        (
            "monomer collide",
            vec!["collide", "--velocity", "0.3", "--json"],
        ),
        (
            "aggregate collide",
            vec![
                "collide",
                "--projectile",
                a.to_str().unwrap(),
                "--target",
                b.to_str().unwrap(),
                "--velocity",
                "0.3",
                "--time-cap",
                "1e-6",
                "--json",
            ],
        ),
        (
            "run",
            vec![
                "run",
                scene.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--json",
            ],
        ),
    ];
    let mut drift_keys: Option<Vec<String>> = None;
    for (what, args) in docs {
        let o = dustmd(&args);
        assert!(
            o.status.success(),
            "{what}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["schema_version"], 1, "{what}");
        assert_eq!(v["dustmd_version"], env!("CARGO_PKG_VERSION"), "{what}");
        for k in ["max_overlap", "max_tensile_force", "dt", "steps"] {
            assert!(v[k].is_number(), "{what}: `{k}` = {}", v[k]);
        }
        let d = v["energy_drift"]
            .as_object()
            .unwrap_or_else(|| panic!("{what}: energy_drift"));
        assert!(
            d["unit"].is_string() && d["max_abs"].is_number(),
            "{what}: {d:?}"
        );
        let keys: Vec<String> = d.keys().cloned().collect();
        match &drift_keys {
            None => drift_keys = Some(keys),
            Some(k) => assert_eq!(k, &keys, "{what}: energy_drift keys differ"),
        }
    }
    // the file run writes is the document it prints
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["schema_version"], 1);
}
