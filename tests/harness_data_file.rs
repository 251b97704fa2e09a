//! LAMMPS data files: write a scene's initial state, read it back (directly and through a
//! `[[bodies]] lammps_data = ...` scene), and get every position, radius, velocity and angular
//! velocity back to the last bit.

mod common;

use dustmd::output::data_file::{DataFile, DataWriteOptions};
use dustmd::scene::Scene;
use std::path::Path;

/// Deterministic awkward numbers: a 64-bit LCG mapped to [-1, 1) with full mantissas.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn awkward_scene() -> String {
    let mut g = Lcg(12345);
    let mut s = String::from("version = 1\nmaterial = \"silica\"\n[model]\nnormal = { kind = \"jkr\", detach = \"force\" }\n");
    // body 0: three monomers of the default radius, rigid rotation -> distinct per-atom velocities
    s.push_str("[[bodies]]\nmonomers = [");
    for k in 0..3 {
        let x = -3e-6 + 1.3e-6 * k as f64 + 1e-9 * g.next();
        s.push_str(&format!(
            "[{x:e}, {:e}, {:e}], ",
            1e-7 * g.next(),
            1e-7 * g.next()
        ));
    }
    s.push_str(&format!(
        "]\nvelocity = [{:e}, {:e}, 0.0]\nangular_velocity = [{:e}, {:e}, {:e}]\n",
        0.1 * g.next(),
        0.1 * g.next(),
        1e4 * g.next(),
        1e4 * g.next(),
        1e4 * g.next()
    ));
    // body 1: another radius, moving the other way, with an extreme but finite velocity component
    s.push_str(&format!(
        "[[bodies]]\nmonomers = [[{:e}, {:e}, -0.0]]\nradius = {:e}\nvelocity = [-0.1, 5e-324, {:e}]\n",
        3e-6 + 1e-9 * g.next(),
        1e-7 * g.next(),
        0.45e-6 * (1.0 + 0.1 * g.next()),
        (0.1f64 + 0.2) * 1e-3
    ));
    s.push_str("[run]\ndt = 2e-12\nsteps = 10\n");
    s
}

#[test]
fn write_read_round_trip_is_bit_exact() {
    let scene = common::scene(&awkward_scene(), "awkward.toml");
    let sys = scene.build_system();
    let data = scene.data_file(1e-6);
    for hint in [true, false] {
        let text = data.to_text(DataWriteOptions { style_hint: hint });
        let back = DataFile::parse(&text, Path::new("awkward.data")).unwrap();
        assert_eq!(back.atoms.len(), sys.particles.len());
        for (k, a) in back.atoms.iter().enumerate() {
            let p = &sys.particles;
            for d in 0..3 {
                assert_eq!(
                    a.position[d].to_bits(),
                    p.position[k][d].to_bits(),
                    "x atom {k}"
                );
                assert_eq!(
                    a.velocity[d].to_bits(),
                    p.velocity[k][d].to_bits(),
                    "v atom {k}"
                );
                assert_eq!(a.omega[d].to_bits(), p.omega[k][d].to_bits(), "w atom {k}");
            }
            assert_eq!(
                (0.5 * a.diameter).to_bits(),
                p.radius[k].to_bits(),
                "r atom {k}"
            );
            assert_eq!(a.kind, p.body[k] + 1);
        }
        assert_eq!(
            back,
            DataFile {
                title: back.title.clone(),
                ..data.clone()
            }
        );
    }
}

#[test]
fn scene_with_lammps_data_rebuilds_the_same_system() {
    let scene = common::scene(&awkward_scene(), "awkward.toml");
    let sys = scene.build_system();
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    std::fs::write(
        dir.path().join("sub/pair.data"),
        scene
            .data_file(1e-6)
            .to_text(DataWriteOptions { style_hint: true }),
    )
    .unwrap();
    let scene_path = dir.path().join("from_data.toml");
    std::fs::write(
        &scene_path,
        "version = 1\nmaterial = \"silica\"\n[model]\nnormal = { kind = \"jkr\", detach = \"force\" }\n\
         [[bodies]]\nlammps_data = \"sub/pair.data\"\n[run]\ndt = 2e-12\nsteps = 10\n",
    )
    .unwrap();
    let back = Scene::from_file(&scene_path).unwrap();
    assert_eq!(back.bodies.len(), 2, "one body per atom type");
    let b = back.build_system();
    let (p, q) = (&sys.particles, &b.particles);
    assert_eq!(p.len(), q.len());
    for k in 0..p.len() {
        for d in 0..3 {
            assert_eq!(p.position[k][d].to_bits(), q.position[k][d].to_bits());
            assert_eq!(p.velocity[k][d].to_bits(), q.velocity[k][d].to_bits());
            assert_eq!(p.omega[k][d].to_bits(), q.omega[k][d].to_bits());
        }
        assert_eq!(p.radius[k].to_bits(), q.radius[k].to_bits());
        assert_eq!(p.mass[k].to_bits(), q.mass[k].to_bits());
        assert_eq!(p.body[k], q.body[k]);
    }
}

#[test]
fn lammps_data_bodies_refuse_what_a_body_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let head = "t\n\n2 atoms\n1 atom types\n\nAtoms # sphere\n\n";
    let cases = [
        (
            format!("{head}1 1 1.2e-6 2650 0 0 0\n2 1 1.0e-6 2650 2e-6 0 0\n"),
            "lammps_data = \"x.data\"",
            "one diameter per atom type",
        ),
        (
            format!("{head}1 1 1.2e-6 2650 0 0 0\n2 1 1.2e-6 2000 2e-6 0 0\n"),
            "lammps_data = \"x.data\"",
            "one material per scene",
        ),
        (
            format!("{head}1 1 1.2e-6 2650 0 0 0\n2 1 1.2e-6 2650 2e-6 0 0\n"),
            "lammps_data = \"x.data\"\nvelocity = [1, 0, 0]",
            "takes no other keys",
        ),
        (
            format!("{head}1 1 1.2e-6 2650 0 0 0\n"),
            "lammps_data = \"x.data\"",
            "truncated",
        ),
        (
            String::new(),
            "lammps_data = \"missing.data\"",
            "missing.data",
        ),
        (
            "t\n\n1 atoms\n2 atom types\n\nAtoms\n\n1 2 1.2e-6 2650 0 0 0\n".into(),
            "lammps_data = \"x.data\"",
            "atom type 1 has no atoms",
        ),
    ];
    for (data, body, what) in cases {
        std::fs::write(dir.path().join("x.data"), &data).unwrap();
        let scene = format!("version = 1\n[[bodies]]\n{body}\n[run]\ndt = 1e-12\nsteps = 1\n");
        let path = dir.path().join("s.toml");
        std::fs::write(&path, scene).unwrap();
        let e = Scene::from_file(&path).unwrap_err().to_string();
        assert!(e.contains(what) && e.contains("bodies[0]"), "{what}: {e}");
        assert!(e.contains("s.toml"), "{e}");
    }
}

#[test]
fn atom_ids_are_the_data_files_or_1_to_n() {
    // dumps write Scene::atom_ids(): the data file's ids in particle order (type 1 first, then
    // ascending id), unless a body has none (monomers) or two data files share an id
    let dir = tempfile::tempdir().unwrap();
    let data = "t\n\n3 atoms\n2 atom types\n\nAtoms # sphere\n\n\
                9 2 1.2e-6 2650 4e-6 0 0\n30 1 1.2e-6 2650 0 0 0\n7 1 1.2e-6 2650 -2e-6 0 0\n";
    std::fs::write(dir.path().join("a.data"), data).unwrap();
    let scene = |bodies: &str| {
        let p = dir.path().join("s.toml");
        let text = format!(
            "version = 1\nmaterial = \"silica\"\n[model]\nnormal = {{ kind = \"jkr\", detach = \"force\" }}\n{bodies}[run]\ndt = 1e-11\nsteps = 1\n"
        );
        std::fs::write(&p, text).unwrap();
        Scene::from_file(&p).unwrap()
    };
    let data_body = "[[bodies]]\nlammps_data = \"a.data\"\n";
    assert_eq!(scene(data_body).atom_ids(), [7, 30, 9]);
    let monomers = "[[bodies]]\nmonomers = [[1e-5, 0, 0]]\n";
    assert_eq!(
        scene(&format!("{data_body}{monomers}")).atom_ids(),
        [1, 2, 3, 4]
    );
    assert_eq!(
        scene(&format!("{data_body}{data_body}")).atom_ids(),
        (1..=6).collect::<Vec<u64>>(),
        "the same ids twice"
    );
}
