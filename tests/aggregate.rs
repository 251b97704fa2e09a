//! Aggregate generators: statistics for fixed seeds, connectivity and overlaps of every output
//! (checked by brute force, independently of the library's cell grid), reproducibility, file
//! round trips, scenes that load aggregates, and the `generate` command.
//!
//! Every band below was measured over seeds 1–8 (lattice) or 1–6 (ballistic) with this code
//! and is stated with its spread; `cargo test --release --test aggregate -- --nocapture`
//! prints the values.

use dustmd::aggregate::{
    generate, lattice::lattice_filling, Aggregate, Geometry, Kind, Packing, Size, Spec,
};
use dustmd::material::Material;
use dustmd::output::aggregate_io::{self, Format};
use dustmd::scene::Scene;
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;
use std::process::Command;

fn geometry() -> Geometry {
    Geometry::equilibrium(&Material::SILICA)
}

fn gen(kind: Kind, size: Size, seed: u64) -> Aggregate {
    generate(&Spec {
        kind,
        size,
        seed,
        geometry: geometry(),
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

fn lattice(filling: Option<f64>) -> Kind {
    Kind::Lattice {
        packing: Packing::Hcp,
        filling,
    }
}

/// Brute force (O(N²)): deepest overlap and number of connected components (contact: centre
/// distance < 2r), without the library's grid.
fn brute_force(a: &Aggregate) -> (f64, usize) {
    let n = a.len();
    let two_r = 2.0 * a.radius;
    let mut adj = vec![vec![]; n];
    let mut worst = f64::NEG_INFINITY;
    for i in 0..n {
        for j in 0..i {
            let d = (a.positions[i] - a.positions[j]).norm();
            if d < two_r {
                adj[i].push(j);
                adj[j].push(i);
                worst = worst.max(two_r - d);
            }
        }
    }
    let mut seen = vec![false; n];
    let mut comps = 0;
    for s in 0..n {
        if seen[s] {
            continue;
        }
        comps += 1;
        let mut stack = vec![s];
        seen[s] = true;
        while let Some(i) = stack.pop() {
            for &j in &adj[i] {
                if !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    (worst, comps)
}

/// Overlap allowed: δ0 plus 1e-6 δ0 of round-off (positions ~10 µm carry ~1e-21 m).
fn assert_sound(a: &Aggregate, what: &str) {
    let delta0 = geometry().overlap();
    let (worst, comps) = brute_force(a);
    assert_eq!(comps, 1, "{what}: {comps} components");
    assert!(
        worst <= delta0 * (1.0 + 1e-6),
        "{what}: overlap {worst:e} m deeper than delta0 = {delta0:e} m"
    );
    // the library's own measures agree with the brute force
    let s = a.measure();
    assert_eq!(s.components, 1, "{what}");
    assert_eq!(s.max_overlap, worst, "{what}");
    // centred on the centre of mass
    assert!(a.centre_of_mass().norm() < 1e-18, "{what}");
}

#[test]
fn every_generator_output_is_connected_without_deep_overlaps() {
    let cases = [
        (
            lattice(Some(0.4)),
            Size::Diameter(1.6e-5),
            "lattice phi 0.4",
        ),
        (lattice(Some(0.2)), Size::Monomers(300), "lattice phi 0.2"),
        (
            Kind::Lattice {
                packing: Packing::Fcc,
                filling: None,
            },
            Size::Monomers(800),
            "lattice fcc full",
        ),
        (Kind::Bpca, Size::Monomers(1500), "bpca"),
        (Kind::Bam1, Size::Monomers(1500), "bam1"),
        (Kind::Bam2, Size::Monomers(1500), "bam2"),
        (Kind::Bam2, Size::Diameter(1.2e-5), "bam2 by diameter"),
        (Kind::Bcca, Size::Monomers(1024), "bcca"),
    ];
    for (kind, size, what) in cases {
        for seed in [1, 2] {
            let a = gen(kind, size, seed);
            assert_sound(&a, &format!("{what} seed {seed}"));
        }
    }
}

#[test]
fn lattice_p075_reference_point() {
    // physics.md §9: ~4e4 monomers, 50 µm across, phi ≈ 0.55, coordination ≈ 8.6.
    // filling 0.555 → p = 0.555/0.74079 = 0.7492. Measured, seeds 1–8: N = 37273 ... 37418
    // (expected p × 49822 sites = 37327, binomial sd 97), phi_gyration 0.5549 ... 0.5587,
    // phi_inner 0.5552 ... 0.5600 (sd 0.0015), coordination 8.647 ... 8.698 (sd 0.017; the
    // bulk value is 12p = 8.99, the cut surface lowers it). Bands: ±4 sd about the means.
    for seed in [1, 2, 3] {
        let a = gen(lattice(Some(0.555)), Size::Diameter(5e-5), seed);
        let s = a.measure();
        println!(
            "lattice p=0.75 D=50um seed {seed}: N {} phi_g {:.4} phi_in {:.4} coordination {:.4}",
            s.n, s.phi_gyration, s.phi_inner, s.coordination
        );
        assert!((36_950..=37_750).contains(&s.n), "N = {}", s.n);
        assert!(
            (s.phi_gyration - 0.5563).abs() < 0.006,
            "{}",
            s.phi_gyration
        );
        assert!((s.phi_inner - 0.5567).abs() < 0.006, "{}", s.phi_inner);
        assert!((s.coordination - 8.676).abs() < 0.07, "{}", s.coordination);
        assert_eq!(s.components, 1);
        // monomers inside the sphere of diameter D
        assert!(s.outer_radius + a.radius <= 2.5e-5 + 1e-7);
    }
}

#[test]
fn dense_lattice_fills_pi_over_3_sqrt2() {
    // full lattice at spacing 2r − δ0: phi = π/(3√2)·(2r/d)³ = 0.74079 (0.74048 at touching).
    // The inner sphere (0.75 r_c ≈ 10.8 µm) cuts the lattice; measured 0.7409 (hcp),
    // 0.7407 (fcc): the cut's error is ~1e-4.
    let full = lattice_filling(0.6e-6, geometry().contact_distance);
    assert!((full - 0.740_79).abs() < 1e-5, "{full}");
    for packing in [Packing::Hcp, Packing::Fcc] {
        let a = gen(
            Kind::Lattice {
                packing,
                filling: None,
            },
            Size::Diameter(3e-5),
            7,
        );
        let s = a.measure();
        println!(
            "dense {packing:?} D=30um: N {} phi_inner {:.5} phi_g {:.5} coordination {:.4}",
            s.n, s.phi_inner, s.phi_gyration, s.coordination
        );
        assert!(
            (s.phi_inner - full).abs() < 1.5e-3,
            "{:?}: {}",
            packing,
            s.phi_inner
        );
        // every site is kept: interior monomers have 12 contacts
        assert!(s.coordination > 11.0 && s.coordination < 12.0);
    }
}

#[test]
fn lattice_grown_to_n_is_the_diameter_aggregate_of_the_same_seed() {
    let by_d = gen(lattice(Some(0.5)), Size::Diameter(1.5e-5), 11);
    let by_n = gen(lattice(Some(0.5)), Size::Monomers(by_d.len()), 11);
    assert_eq!(by_d.positions, by_n.positions);
    // a round target lands within a few monomers of the last merge
    let a = gen(lattice(Some(0.5)), Size::Monomers(5000), 3);
    assert!((5000..5010).contains(&a.len()), "N = {}", a.len());
}

#[test]
fn bpca_is_a_tree_and_its_filling_falls_with_n() {
    // Measured, seeds 1–6: phi_gyration 0.145 (mean; sd 0.005) at N = 256, 0.136 (sd 0.004) at 2048,
    // 0.131 (sd 0.002) at 16384 (Shen, Draine & Johnson 2008: porosity ≈ 0.87 at 2^14).
    // Coordination 2(N−1)/N plus rare chance contacts (a new monomer within 2r of a second one).
    let mut small = 0.0;
    let mut rg_small = 0.0;
    for seed in 1..=6 {
        let a = gen(Kind::Bpca, Size::Monomers(256), seed);
        let s = a.measure();
        assert!(
            s.coordination >= 2.0 * 255.0 / 256.0 && s.coordination < 2.0 * 255.0 / 256.0 + 0.01
        );
        small += s.phi_gyration / 6.0;
        rg_small += s.radius_of_gyration.ln() / 6.0;
    }
    let big = gen(Kind::Bpca, Size::Monomers(16384), 1).measure();
    let d_f = (16384.0f64 / 256.0).ln() / (big.radius_of_gyration.ln() - rg_small);
    println!(
        "bpca: phi_g(256, mean of 6) {small:.4}, phi_g(16384) {:.4} phi_in {:.4} coordination {:.4}, D_f {d_f:.3}",
        big.phi_gyration, big.phi_inner, big.coordination
    );
    assert!((0.135..0.150).contains(&small), "{small}");
    assert!(
        (0.125..0.137).contains(&big.phi_gyration),
        "{}",
        big.phi_gyration
    );
    assert!(small > big.phi_gyration + 0.004);
    // BPCA tends to D_f = 3 with a slowly falling phi: measured 2.93
    assert!((2.7..3.1).contains(&d_f), "{d_f}");
    assert!(big.coordination < 2.01);
}

#[test]
fn bam_migrations_make_two_and_three_contacts() {
    // Every migration that finds a place adds 2 (BAM1) or 3 (BAM2) contacts: coordination
    // 2(2N − 3)/N and 2(3N − 6)/N at most, less when a migration fails. Measured at N = 2048,
    // seeds 1–6: BAM1 3.9971 (all succeed), phi_gyration 0.216 ... 0.229; BAM2 5.985 ... 5.990
    // (6 − 12/N = 5.994), phi_gyration 0.349 ... 0.362 (SDJ 2008: porosity ≈ 0.78 and ≈ 0.65).
    let n = 2048.0;
    for seed in [1, 2] {
        let b1 = gen(Kind::Bam1, Size::Monomers(2048), seed).measure();
        let b2 = gen(Kind::Bam2, Size::Monomers(2048), seed).measure();
        println!(
            "seed {seed}: bam1 phi_g {:.4} phi_in {:.4} coordination {:.4}; bam2 phi_g {:.4} phi_in {:.4} coordination {:.4}",
            b1.phi_gyration, b1.phi_inner, b1.coordination, b2.phi_gyration, b2.phi_inner, b2.coordination
        );
        assert!(
            b1.coordination >= 2.0 * (2.0 * n - 3.0) / n - 0.005,
            "{}",
            b1.coordination
        );
        assert!(b1.coordination < 4.01);
        assert!(
            (0.205..0.240).contains(&b1.phi_gyration),
            "{}",
            b1.phi_gyration
        );
        assert!(b2.coordination >= 5.97, "{}", b2.coordination);
        assert!(b2.coordination < 6.01);
        assert!(
            (0.335..0.375).contains(&b2.phi_gyration),
            "{}",
            b2.phi_gyration
        );
        // more migration, more compact
        let bp = gen(Kind::Bpca, Size::Monomers(2048), seed).measure();
        assert!(bp.phi_gyration < b1.phi_gyration && b1.phi_gyration < b2.phi_gyration);
    }
}

#[test]
fn bcca_is_a_fractal_tree_of_dimension_near_two() {
    // Measured: phi_gyration 0.013 ... 0.036 at N = 256, 0.0037 ... 0.0065 at N = 4096;
    // D_f = ln 16 / ln(r_g ratio) = 1.98 from the means of seeds 1–6 (BCCA: 1.9–2.0 in the
    // literature).
    let mean_ln_rg = |n: usize| -> (f64, f64) {
        let mut l = 0.0;
        let mut phi = 0.0;
        for seed in 1..=6 {
            let s = gen(Kind::Bcca, Size::Monomers(n), seed).measure();
            let tree = 2.0 * (n as f64 - 1.0) / n as f64;
            assert!(s.coordination >= tree && s.coordination < tree + 0.01);
            l += s.radius_of_gyration.ln() / 6.0;
            phi += s.phi_gyration / 6.0;
        }
        (l, phi)
    };
    let (l1, p1) = mean_ln_rg(256);
    let (l2, p2) = mean_ln_rg(4096);
    let d_f = 16f64.ln() / (l2 - l1);
    println!("bcca: phi_g(256) {p1:.4}, phi_g(4096) {p2:.4}, D_f {d_f:.3}");
    assert!(p2 < 0.5 * p1);
    assert!((1.7..2.2).contains(&d_f), "{d_f}");
    // sizes are powers of two
    let e = generate(&Spec {
        kind: Kind::Bcca,
        size: Size::Monomers(1000),
        seed: 1,
        geometry: geometry(),
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("512 or 1024"), "{e}");
}

#[test]
fn same_seed_same_bits_other_seed_other_aggregate() {
    let kinds = [
        (lattice(Some(0.55)), Size::Monomers(2000)),
        (Kind::Bpca, Size::Monomers(600)),
        (Kind::Bam1, Size::Monomers(600)),
        (Kind::Bam2, Size::Monomers(600)),
        (Kind::Bcca, Size::Monomers(512)),
    ];
    for (kind, size) in kinds {
        let a = gen(kind, size, 42);
        let b = gen(kind, size, 42);
        let c = gen(kind, size, 43);
        assert_eq!(a.len(), b.len());
        for (p, q) in a.positions.iter().zip(&b.positions) {
            for k in 0..3 {
                assert_eq!(p[k].to_bits(), q[k].to_bits(), "{kind:?}");
            }
        }
        assert_ne!(a.positions, c.positions, "{kind:?}");
    }
}

#[test]
fn files_round_trip_bit_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let a = gen(Kind::Bam2, Size::Monomers(700), 9);
    for (name, format) in [("a.agg", Format::Native), ("a.xyz", Format::ExtendedXyz)] {
        let p = dir.path().join(name);
        assert_eq!(Format::from_path(&p), format);
        aggregate_io::save(&a, &p, format).unwrap();
        let b = aggregate_io::load(&p).unwrap();
        assert_eq!(b.len(), a.len());
        for (x, y) in a.positions.iter().zip(&b.positions) {
            for k in 0..3 {
                assert_eq!(x[k].to_bits(), y[k].to_bits(), "{name}");
            }
        }
        assert_eq!(b.radius.to_bits(), a.radius.to_bits());
        assert_eq!((b.generator.as_str(), b.seed), ("bam2", Some(9)));
    }
    // a missing file names itself
    let e = aggregate_io::load(&dir.path().join("none.agg"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("none.agg"), "{e}");
}

#[test]
fn bad_generator_parameters_are_errors_not_panics() {
    let bad = [
        (lattice(Some(0.8)), Size::Monomers(100), "filling"),
        (lattice(Some(f64::NAN)), Size::Monomers(100), "filling"),
        (lattice(Some(0.05)), Size::Monomers(5000), "filling"), // below percolation
        (lattice(None), Size::Diameter(f64::NAN), "diameter"),
        (lattice(None), Size::Diameter(1e-7), "diameter"),
        (Kind::Bpca, Size::Monomers(0), "monomers"),
        (Kind::Bcca, Size::Diameter(1e-5), "diameter"),
    ];
    for (kind, size, key) in bad {
        let e = generate(&Spec {
            kind,
            size,
            seed: 1,
            geometry: geometry(),
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains(key), "{kind:?} {size:?}: {e}");
    }
    let mut g = geometry();
    g.contact_distance = 2.0 * g.radius; // touching: overlap 0 is no contact
    let e = generate(&Spec {
        kind: Kind::Bpca,
        size: Size::Monomers(10),
        seed: 1,
        geometry: g,
    })
    .unwrap_err()
    .to_string();
    assert!(e.contains("contact_distance"), "{e}");
}

#[test]
fn scenes_load_rotate_and_offset_aggregates() {
    let dir = tempfile::tempdir().unwrap();
    let a = gen(Kind::Bam1, Size::Monomers(50), 5);
    aggregate_io::save(&a, &dir.path().join("agg.agg"), Format::Native).unwrap();
    aggregate_io::save(&a, &dir.path().join("agg.xyz"), Format::ExtendedXyz).unwrap();
    let scene_path = dir.path().join("scene.toml");
    let text = "version = 1\n\
        [[bodies]]\naggregate = \"agg.agg\"\nrotation = [1, 0, 0, 1]\noffset = [-1e-5, 2e-6, 0]\nvelocity = [0.1, 0, 0]\n\
        [[bodies]]\naggregate = \"agg.xyz\"\nrotation = \"random\"\nseed = 3\noffset = [1e-5, 0, 0]\n\
        [[bodies]]\nmonomers = [[0, 0, 1e-5]]\n\
        [run]\ndt = 1e-11\nsteps = 1\n";
    std::fs::write(&scene_path, text).unwrap();
    let sc = Scene::from_file(&scene_path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(sc.bodies.len(), 3);
    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
    let off = Vector3::new(-1e-5, 2e-6, 0.0);
    let com = a.centre_of_mass();
    for (x, y) in a.positions.iter().zip(&sc.bodies[0].monomers) {
        let want = com + q * (x - com) + off;
        assert!((want - y).norm() < 1e-20, "{want:?} vs {y:?}");
    }
    assert_eq!(sc.bodies[0].radius, a.radius);
    // the random rotation keeps the shape and moves the centre of mass to com + offset
    let b = &sc.bodies[1].monomers;
    let cb = b.iter().fold(Vector3::zeros(), |s, x| s + x) / b.len() as f64;
    assert!((cb - (com + Vector3::new(1e-5, 0.0, 0.0))).norm() < 1e-18);
    let d0 = (a.positions[3] - a.positions[17]).norm();
    assert!(((b[3] - b[17]).norm() - d0).abs() < 1e-18);
    assert_ne!(b[3] - cb, a.positions[3] - com);

    // errors name the body and the key
    let bad = |body: &str| -> String {
        let t = format!("version = 1\n[[bodies]]\n{body}\n[run]\ndt = 1e-11\nsteps = 1\n");
        std::fs::write(&scene_path, t).unwrap();
        Scene::from_file(&scene_path).unwrap_err().to_string()
    };
    let e = bad("aggregate = \"agg.agg\"\nmonomers = [[0, 0, 0]]");
    assert!(
        e.contains("bodies[0].aggregate") && e.contains("not both"),
        "{e}"
    );
    let e = bad("aggregate = \"agg.agg\"\nradius = 5e-7");
    assert!(e.contains("bodies[0].radius"), "{e}");
    let e = bad("aggregate = \"missing.agg\"");
    assert!(
        e.contains("bodies[0].aggregate") && e.contains("missing.agg"),
        "{e}"
    );
    let e = bad("aggregate = \"agg.agg\"\nrotation = \"random\"");
    assert!(e.contains("bodies[0].seed") && e.contains("missing"), "{e}");
    let e = bad("aggregate = \"agg.agg\"\nrotation = [0, 0, 0, 0]");
    assert!(e.contains("bodies[0].rotation"), "{e}");
    let e = bad("aggregate = \"agg.agg\"\nspin = 1");
    assert!(
        e.contains("bodies[0].spin") && e.contains("unknown key"),
        "{e}"
    );
}

#[test]
fn generate_command_writes_the_file_and_reports_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.agg");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_dustmd"))
            .args(args)
            .output()
            .unwrap()
    };
    let o = out.to_str().unwrap();
    let args = [
        "generate",
        "bam2",
        "--monomers",
        "300",
        "--seed",
        "5",
        "--out",
        o,
        "--json",
    ];
    let r = run(&args);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    for k in [
        "n",
        "phi_gyration",
        "phi_inner",
        "coordination",
        "radius_of_gyration",
        "generator",
        "seed",
        "file",
        "format",
        "contacts",
        "components",
        "wall_time_s",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["n"], 300);
    assert_eq!(v["generator"], "bam2");
    assert_eq!(v["seed"], 5);
    assert_eq!(v["components"], 1);
    let first = std::fs::read(&out).unwrap();
    let a = aggregate_io::load(&out).unwrap();
    assert_eq!(a.len(), 300);
    let s = a.measure();
    assert_eq!(v["phi_gyration"].as_f64().unwrap(), s.phi_gyration);
    // same seed, same bytes
    assert!(run(&args).status.success());
    assert_eq!(std::fs::read(&out).unwrap(), first);
    // the text summary
    let r = run(&[
        "generate",
        "lattice",
        "--diameter",
        "1e-5",
        "--filling",
        "0.5",
        "--seed",
        "1",
        "--out",
        o,
    ]);
    let t = String::from_utf8_lossy(&r.stdout);
    assert!(
        r.status.success() && t.contains("filling (inner)") && t.contains("coordination"),
        "{t}"
    );
    // errors: exit code 2 and a message naming the flag
    for (bad, key) in [
        (
            vec![
                "generate",
                "bcca",
                "--monomers",
                "300",
                "--seed",
                "1",
                "--out",
                o,
            ],
            "power of two",
        ),
        (
            vec!["generate", "bpca", "--seed", "1", "--out", o],
            "--monomers N or --diameter D",
        ),
        (
            vec![
                "generate",
                "bpca",
                "--monomers",
                "9",
                "--filling",
                "0.3",
                "--seed",
                "1",
                "--out",
                o,
            ],
            "`generate lattice` only",
        ),
        (
            vec![
                "generate",
                "lattice",
                "--monomers",
                "9",
                "--filling",
                "0.9",
                "--seed",
                "1",
                "--out",
                o,
            ],
            "filling",
        ),
    ] {
        let r = run(&bad);
        let e = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{bad:?}");
        assert!(e.contains(key), "{bad:?}: {e}");
    }
    // a file in a directory that cannot be created is an error, not a panic
    let r = run(&[
        "generate",
        "bpca",
        "--monomers",
        "5",
        "--seed",
        "1",
        "--out",
        "/proc/none/x.agg",
    ]);
    assert_eq!(r.status.code(), Some(2));
    let _ = Path::new(o);
}

/// Aggregates of a contact model start at its force-free overlap: JKR gives the bits of
/// `Geometry::equilibrium`, Hertz + sjkr the root of its force balance (checked here against the
/// net force of the engine's own contact law at the generated distance: zero to round-off), and a
/// law without a force-free contact is refused.
#[test]
fn aggregates_start_at_the_normal_laws_force_free_overlap() {
    use dustmd::contact::{
        hertz::Cohesion, hertz::CohesionKind, ContactModel, Detach, HertzNormal, Normal,
    };
    let m = Material::SILICA;
    let jkr = dustmd::preset::lammps_silica().model();
    assert_eq!(
        Geometry::at_rest(&m, &jkr).unwrap(),
        Geometry::equilibrium(&m),
        "JKR: same bits as Geometry::equilibrium"
    );
    let mut sjkr = ContactModel::jkr(Detach::Force);
    let k = 2.86422e8;
    sjkr.normal = Normal::Hertz(HertzNormal {
        cohesion: Some(Cohesion {
            kind: CohesionKind::Sjkr,
            energy_density: k,
        }),
    });
    let g = Geometry::at_rest(&m, &sjkr).unwrap();
    let d = g.overlap();
    // physics.md / SPEC §3, written out here: F = (4/3)E* sqrt(R) d^1.5 - k pi (r d - d^2/4)
    let p = dustmd::material::PairProperties::same(&m);
    let hertz = 4.0 / 3.0 * p.effective_modulus * p.reduced_radius.sqrt() * d.powf(1.5);
    let coh = k * std::f64::consts::PI * (m.radius * d - d * d / 4.0);
    assert!(
        (hertz - coh).abs() <= 1e-12 * hertz,
        "net force {} N at {d} m",
        hertz - coh
    );
    assert!(d > 5e-10 && d < 1e-9, "{d}"); // SPEC §3: 0.707 nm at this k
    let plain = ContactModel {
        normal: Normal::Hertz(HertzNormal { cohesion: None }),
        ..sjkr
    };
    let e = Geometry::at_rest(&m, &plain).unwrap_err().to_string();
    assert!(e.contains("model.normal") && e.contains("hertz"), "{e}");
}
