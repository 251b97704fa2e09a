//! Shared helpers of the integration tests.
#![allow(dead_code)]

use dustmd::scene::Scene;
use std::path::Path;

/// Parse a scene from text (named `name` in messages).
pub fn scene(text: &str, name: &str) -> Scene {
    Scene::from_str(text, Path::new(name)).unwrap_or_else(|e| panic!("{e}"))
}

/// Two silica monomers along x: centres at ∓(r + gap/2), velocities ±v/2, extra body fields.
pub fn two_monomer_scene(model: &str, v: f64, gap: f64, run: &str) -> String {
    let r = 0.6e-6;
    let x = r + 0.5 * gap;
    format!(
        "version = 1\nmaterial = \"silica\"\n[model]\n{model}\n\
         [[bodies]]\nmonomers = [[{mx:e}, 0.0, 0.0]]\nvelocity = [{vh:e}, 0.0, 0.0]\n\
         [[bodies]]\nmonomers = [[{x:e}, 0.0, 0.0]]\nvelocity = [{mvh:e}, 0.0, 0.0]\n\
         [run]\n{run}\n",
        mx = -x,
        vh = 0.5 * v,
        mvh = -0.5 * v
    )
}

/// True when the live codes must be present (CI).
pub fn in_ci() -> bool {
    std::env::var_os("CI").is_some()
}

/// Sites of an hcp lattice with nearest-neighbour spacing `a`, inside a sphere of radius `rc`
/// centred at the origin (m).
pub fn hcp_ball(a: f64, rc: f64) -> Vec<[f64; 3]> {
    let n = (rc / a).ceil() as i64 + 2;
    let h = a * (2.0f64 / 3.0).sqrt();
    let mut out = vec![];
    for k in -n..=n {
        let (sx, sy) = if k.rem_euclid(2) == 0 {
            (0.0, 0.0)
        } else {
            (0.5 * a, a * 3f64.sqrt() / 6.0)
        };
        for j in -2 * n..=2 * n {
            for i in -2 * n..=2 * n {
                let x = (i as f64 + 0.5 * (j.rem_euclid(2)) as f64) * a + sx;
                let y = j as f64 * a * 3f64.sqrt() / 2.0 + sy;
                let z = k as f64 * h;
                if x * x + y * y + z * z <= rc * rc {
                    out.push([x, y, z]);
                }
            }
        }
    }
    out
}

/// TOML array of monomer centres.
pub fn monomers_toml(sites: &[[f64; 3]]) -> String {
    let items: Vec<String> = sites
        .iter()
        .map(|s| format!("[{:e}, {:e}, {:e}]", s[0], s[1], s[2]))
        .collect();
    format!("[{}]", items.join(", "))
}

/// True when the code is installed; otherwise fail in CI, print "skipped" elsewhere.
pub fn have(code: dustmd::harness::run::Code) -> bool {
    match dustmd::harness::run::find_program(code, None) {
        Ok(_) => true,
        Err(e) => {
            if in_ci() {
                panic!("CI is set but {e}");
            }
            // straight to the stderr handle: libtest does not capture it, so the skip is visible
            use std::io::Write as _;
            let _ = writeln!(
                std::io::stderr(),
                "skipped: {} not found ({e})",
                code.program()
            );
            false
        }
    }
}

/// Bits of a list of vectors (for exact comparisons).
pub fn bits(v: &[nalgebra::Vector3<f64>]) -> Vec<[u64; 3]> {
    v.iter()
        .map(|x| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()])
        .collect()
}

/// Positions, velocities, angular velocities and orientations of two simulations are the same
/// bits (`what` names the comparison in the message).
pub fn assert_same_particles(
    a: &dustmd::engine::simulation::Simulation,
    b: &dustmd::engine::simulation::Simulation,
    what: &str,
) {
    let (pa, pb) = (&a.system.particles, &b.system.particles);
    assert!(
        bits(&pa.position) == bits(&pb.position),
        "{what}: positions differ"
    );
    assert!(
        bits(&pa.velocity) == bits(&pb.velocity),
        "{what}: velocities differ"
    );
    assert!(
        bits(&pa.omega) == bits(&pb.omega),
        "{what}: angular velocities differ"
    );
    let q = |p: &dustmd::engine::system::Particles| -> Vec<[u64; 4]> {
        p.orientation
            .iter()
            .map(|q| {
                let c = q.coords;
                [c.x.to_bits(), c.y.to_bits(), c.z.to_bits(), c.w.to_bits()]
            })
            .collect()
    };
    assert!(q(pa) == q(pb), "{what}: orientations differ");
}

/// The Python interpreter (`$DUSTMD_PYTHON`, else `python3` on PATH) when it can import
/// `module`; otherwise fail in CI (ci/test installs the module for that interpreter), print
/// "skipped" elsewhere.
pub fn python_with(module: &str) -> Option<String> {
    let py = std::env::var("DUSTMD_PYTHON").unwrap_or_else(|_| "python3".into());
    let why = match std::process::Command::new(&py)
        .args(["-c", &format!("import {module}")])
        .output()
    {
        Ok(o) if o.status.success() => return Some(py),
        Ok(o) => String::from_utf8_lossy(&o.stderr).trim().to_string(),
        Err(e) => e.to_string(),
    };
    if in_ci() {
        panic!("CI is set but `{py}` cannot import {module} ({why}); ci/test installs it with `{py} -m pip install {module}`");
    }
    use std::io::Write as _;
    let _ = writeln!(
        std::io::stderr(),
        "skipped: `{py}` cannot import {module} ({why})"
    );
    None
}

/// An hcp lattice aggregate of `n` silica monomers at filling 0.55 from `seed`.
pub fn lattice(n: usize, seed: u64) -> dustmd::aggregate::Aggregate {
    use dustmd::aggregate::{generate, Geometry, Kind, Packing, Size, Spec};
    generate(&Spec {
        kind: Kind::Lattice {
            packing: Packing::Hcp,
            filling: Some(0.55),
        },
        size: Size::Monomers(n),
        seed,
        geometry: Geometry::equilibrium(&dustmd::material::Material::SILICA),
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// A deterministic stream of uniform variates in [−0.5, 0.5) (a 64-bit LCG, the top 53 bits):
/// cheap, reproducible noise for test scenes (not for physics sampling, which uses ChaCha20 in
/// `dustmd::aggregate`).
pub fn centred_uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// A compact silica ball ([`hcp_ball`] at the JKR equilibrium spacing 2r − δ0, centres within
/// `ball_radius` in m) with small deterministic velocities (±1e-3 m/s, ±10 rad/s per
/// component), so that contacts stay elastic unless [`stir`]red.
pub fn elastic_ball(
    model: &dustmd::contact::ContactModel,
    ball_radius: f64,
) -> dustmd::engine::system::System {
    ball_of_materials(model, ball_radius, 0)
}

/// As [`elastic_ball`], with every `every`-th monomer (0: none) of a second material: silica
/// with 1.3 times the surface energy and 0.8 times the Young modulus, same radius (three pair
/// types with different constants).
pub fn ball_of_materials(
    model: &dustmd::contact::ContactModel,
    ball_radius: f64,
    every: usize,
) -> dustmd::engine::system::System {
    use dustmd::engine::system::{ParticleSpec, ParticleType, System};
    use dustmd::material::{Material, PairProperties};
    use nalgebra::{UnitQuaternion, Vector3};
    let m = Material::SILICA;
    let p = PairProperties::same(&m);
    let jkr = dustmd::contact::Jkr::new(p.surface_energy, p.reduced_radius, p.effective_modulus);
    let sites = hcp_ball(2.0 * m.radius - jkr.equilibrium_overlap, ball_radius);
    let mut rnd = centred_uniform(12345);
    let specs: Vec<ParticleSpec> = sites
        .iter()
        .enumerate()
        .map(|(k, x)| ParticleSpec {
            position: Vector3::new(x[0], x[1], x[2]),
            velocity: Vector3::new(rnd(), rnd(), rnd()) * 2e-3,
            omega: Vector3::new(rnd(), rnd(), rnd()) * 20.0,
            orientation: UnitQuaternion::identity(),
            kind: (every > 0 && k % every == 0) as u32,
            body: 0,
            prescribed: false,
        })
        .collect();
    let mut materials = vec![m];
    let mut types = vec![ParticleType {
        radius: m.radius,
        material: 0,
    }];
    if every > 0 {
        let mut second = m;
        second.surface_energy *= 1.3;
        second.youngs_modulus *= 0.8;
        materials.push(second);
        types.push(ParticleType {
            radius: m.radius,
            material: 1,
        });
    }
    System::new(materials, types, *model, &specs)
}

/// Stir a system hard: a shear flow v_x = 2e4 s⁻¹ · y plus uniform noise of ±0.25 m/s per
/// component and random spins of ±1e7 rad/s per component (stream `seed`): contacts break and
/// form, Wada pointers readjust, LAMMPS springs reach their caps.
pub fn stir(sys: &mut dustmd::engine::system::System, seed: u64) {
    use nalgebra::Vector3;
    let mut rnd = centred_uniform(seed);
    let p = &mut sys.particles;
    for k in 0..p.len() {
        let x = p.position[k];
        p.velocity[k] = Vector3::new(2e4 * x.y, 0.0, 0.0) + Vector3::new(rnd(), rnd(), rnd()) * 0.5;
        p.omega[k] = Vector3::new(rnd(), rnd(), rnd()) * 2e7;
    }
}
