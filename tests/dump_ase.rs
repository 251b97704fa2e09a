//! Trajectories read by ASE (issue 13 item 8): the extended-XYZ and LAMMPS dumps of `run`
//! give ASE the positions, velocities, atom ids (a data file's own ids) and types dustmd wrote,
//! with a non-periodic cell that encloses every sphere. Needs `python3` with ASE (`ci/test`
//! installs it); skipped elsewhere, a failure when CI is set.

mod common;

use dustmd::experiment::run;
use dustmd::output::dump::{DumpFormat, DumpOptions, DumpTarget, LengthUnit};
use dustmd::scene::Scene;
use std::path::Path;

/// Two monomers of a data file whose ids are not 1..N (10 and 4), colliding.
fn scene(dir: &Path) -> Scene {
    let data = "dustmd test data\n\n2 atoms\n2 atom types\n\n-1e-5 1e-5 xlo xhi\n-1e-5 1e-5 ylo yhi\n-1e-5 1e-5 zlo zhi\n\n\
        Atoms # sphere\n\n10 1 1.2e-6 2650 -6.001e-7 1e-8 0\n4 2 1.2e-6 2650 6.001e-7 0 -2e-8\n\n\
        Velocities\n\n10 0.05 0.001 0 0 0 100\n4 -0.05 0 0.002 0 -50 0\n";
    std::fs::write(dir.join("pair.data"), data).unwrap();
    let text = "version = 1\nmaterial = \"silica\"\n[model]\nnormal = { kind = \"jkr\", detach = \"force\" }\n\
        [[bodies]]\nlammps_data = \"pair.data\"\n[run]\ndt = 2e-11\nsteps = 3000\n";
    let path = dir.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    Scene::from_file(&path).unwrap()
}

/// ASE's reading of every frame: per frame ids, types, positions, velocities, cell diagonal,
/// origin, pbc (floats as `repr` strings: exact).
const READ_XYZ: &str = r#"
import sys, json, ase.io
out = []
for a in ase.io.read(sys.argv[1], index=":", format="extxyz"):
    vel = a.arrays["vel"]
    out.append({
        "id": [int(i) for i in a.arrays["id"]],
        "type": [int(t) for t in a.arrays["type"]],
        "pos": [[repr(float(c)) for c in p] for p in a.positions],
        "vel": [[repr(float(c)) for c in v] for v in vel],
        "radius": [repr(float(r)) for r in a.arrays["radius"]],
        "cell": [[repr(float(c)) for c in row] for row in a.cell[:]],
        "origin": [repr(float(c)) for c in a.info["Origin"]],
        "pbc": [bool(p) for p in a.pbc],
    })
print(json.dumps(out))
"#;

/// ASE's lammps-dump-text reader; `units="metal"` maps lengths 1:1 (Å), so positions and the
/// cell come back as the numbers in the file. ASE orders the atoms by id.
const READ_LAMMPS: &str = r#"
import sys, json, ase.io
out = []
for a in ase.io.read(sys.argv[1], index=":", format="lammps-dump-text", units="metal"):
    out.append({
        "type": [int(t) for t in a.arrays["type"]],
        "pos": [[repr(float(c)) for c in p] for p in a.positions],
        "cell": [[repr(float(c)) for c in row] for row in a.cell[:]],
        "origin": [repr(float(c)) for c in a.get_celldisp()],
    })
print(json.dumps(out))
"#;

fn ase_read(py: &str, script: &str, file: &Path) -> Vec<serde_json::Value> {
    let o = std::process::Command::new(py)
        .args(["-c", script])
        .arg(file)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "ASE failed on {}: {}",
        file.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v.as_array().unwrap().clone()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_str().unwrap().parse().unwrap()
}

fn vec3(v: &serde_json::Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [f(&a[0]), f(&a[1]), f(&a[2])]
}

fn run_with(sc: &Scene, target: &DumpTarget) -> dustmd::engine::simulation::Simulation {
    run::run_scene_with_dump(sc, false, None, Some(target))
        .unwrap()
        .simulation
}

#[test]
fn ase_reads_ids_types_positions_velocities_and_an_enclosing_cell() {
    let Some(py) = common::python_with("ase") else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let sc = scene(d.path());
    let initial = sc.build_system().particles;
    for unit in [LengthUnit::Metre, LengthUnit::Micrometre] {
        let s = unit.per_metre();
        let target = DumpTarget {
            path: d.path().join(format!("dump_{}.xyz", unit.name())),
            every: 1000,
            options: DumpOptions {
                format: DumpFormat::Xyz,
                length_unit: unit,
            },
        };
        let sim = run_with(&sc, &target);
        let frames = ase_read(&py, READ_XYZ, &target.path);
        assert_eq!(frames.len(), 4, "frames at steps 0, 1000, 2000, 3000");
        for (k, fr) in frames.iter().enumerate() {
            // the data file's ids in engine order (type 1 first), types = body + 1
            let ids: Vec<u64> = fr["id"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap())
                .collect();
            assert_eq!(ids, [10, 4], "frame {k}");
            assert_eq!(fr["type"], serde_json::json!([1, 2]));
            assert_eq!(fr["pbc"], serde_json::json!([false, false, false]));
            let cell = fr["cell"].as_array().unwrap();
            let origin = vec3(&fr["origin"]);
            for (a, row) in cell.iter().enumerate() {
                let row = vec3(row);
                for (b, c) in row.iter().enumerate() {
                    assert!(
                        (a == b) == (*c > 0.0),
                        "orthogonal cell, frame {k}: {row:?}"
                    );
                }
            }
            for (i, p) in fr["pos"].as_array().unwrap().iter().enumerate() {
                let x = vec3(p);
                let r = f(&fr["radius"][i]);
                assert_eq!(r, 0.6e-6 * s);
                for a in 0..3 {
                    let hi = origin[a] + vec3(&cell[a])[a];
                    assert!(
                        origin[a] < x[a] - r && x[a] + r < hi,
                        "frame {k}: atom {i} axis {a} outside the cell"
                    );
                }
            }
        }
        // first frame = the scene's initial state, last = the engine's final state, to the bit
        for (fr, p) in [(&frames[0], &initial), (&frames[3], &sim.system.particles)] {
            for i in 0..2 {
                let x = vec3(&fr["pos"][i]);
                let v = vec3(&fr["vel"][i]);
                let want_x = p.position[i] * s;
                assert_eq!(x, [want_x.x, want_x.y, want_x.z], "{}", unit.name());
                assert_eq!(v, [p.velocity[i].x, p.velocity[i].y, p.velocity[i].z]);
            }
        }
        assert_ne!(
            frames[0]["pos"], frames[3]["pos"],
            "the monomers moved between the first and the last frame"
        );
    }
    // the LAMMPS dump: same ids (ASE sorts by id: 4 then 10), positions and cell
    let target = DumpTarget {
        path: d.path().join("dump.lammpstrj"),
        every: 1000,
        options: DumpOptions {
            format: DumpFormat::LammpsDump,
            length_unit: LengthUnit::Metre,
        },
    };
    let sim = run_with(&sc, &target);
    let frames = ase_read(&py, READ_LAMMPS, &target.path);
    assert_eq!(frames.len(), 4);
    let last = &frames[3];
    assert_eq!(
        last["type"],
        serde_json::json!([2, 1]),
        "id 4 (type 2) first"
    );
    let p = &sim.system.particles;
    for (row, k) in [(0, 1), (1, 0)] {
        let x = vec3(&last["pos"][row]);
        assert_eq!(x, [p.position[k].x, p.position[k].y, p.position[k].z]);
    }
    let (lo, hi) = dustmd::output::dump::cell(p);
    assert_eq!(vec3(&last["origin"]), [lo.x, lo.y, lo.z]);
    assert_eq!(f(&last["cell"][0][0]), hi.x - lo.x);
}
