//! # dustmd
//!
//! Molecular dynamics of dust aggregates: micrometre spheres bonded by JKR adhesion, with
//! viscoelastic damping and the Wada/Seizinger (and LAMMPS-compatible) sliding, rolling and
//! twisting models, plus a harness that checks it against LAMMPS and LIGGGHTS.
//!
//! Data flow: [`scene`] → [`engine::system`] → [`contact`] effects ← [`engine::neighbor`] →
//! [`engine::integrate`]/[`engine::simulation`] → [`engine::observe`] → [`output`].
//! [`experiment`] drives many runs. SI units throughout. The `dustmd` binary is a thin
//! command line over these modules; `examples/run_scene.rs` and `examples/custom_experiment.rs`
//! are longer versions of the snippets below.
//!
//! ## Run a scene
//!
//! A scene (the TOML format of `dustmd run`, here from a string) runs to its stop condition:
//!
//! ```
//! use dustmd::experiment::run;
//! use dustmd::scene::Scene;
//!
//! // two silica monomers head-on at 1 m/s: they bounce (v_stick is 0.08 m/s for this rule)
//! let text = r#"
//! version = 1
//! material = "silica"
//! [model]
//! normal = { kind = "jkr", detach = "force" }
//! [[bodies]]
//! monomers = [[-0.6001e-6, 0.0, 0.0]]
//! velocity = [0.5, 0.0, 0.0]
//! [[bodies]]
//! monomers = [[0.6001e-6, 0.0, 0.0]]
//! velocity = [-0.5, 0.0, 0.0]
//! [run]
//! dt = 2e-12
//! stop = "separated"
//! max_steps = 200000
//! hold_steps = 100
//! "#;
//! let scene = Scene::from_str(text, std::path::Path::new("headon.toml"))?;
//! let r = run::run_scene(&scene, false, None)?;
//! let s = &r.summary;
//! assert_eq!(s.stopped_by, "separated");
//! assert_eq!((s.contacts_made, s.contacts_broken), (1, 1));
//! // the bodies recede: body 0 now moves towards −x
//! assert!(s.bodies[0].com_velocity.x < 0.0);
//! # Ok::<(), dustmd::Error>(())
//! ```
//!
//! ## A custom experiment
//!
//! The experiments are functions over plain parameter structs: a monomer collision with the
//! model `dustmd collide` runs by default, against its closed form:
//!
//! ```
//! use dustmd::experiment::collide::{self, closed_form, ClosedForm, Family, ModelChoice};
//!
//! let (material, model) = ModelChoice::family(Family::Jkr).resolve()?;
//! let c = collide::MonomerCollision {
//!     material,
//!     ..collide::MonomerCollision::new(model, 0.5)
//! };
//! let r = collide::collide(&c)?;
//! assert_eq!(r.outcome, "bounce");
//! // e = sqrt(1 − (v_stick/v)²) for an undamped head-on JKR pair (physics.md §2); the
//! // integrator's error at the break is first order in dt
//! let Some(ClosedForm::JkrSticking { e, .. }) = closed_form(&c, Family::Jkr) else {
//!     unreachable!()
//! };
//! assert!((r.e - e).abs() < 1e-3 * e, "{} vs {e}", r.e);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Analytic numbers of a material need no run:
//!
//! ```
//! use dustmd::material::Material;
//!
//! let m = Material::SILICA;
//! let t = dustmd::theory::report(&m);
//! // JKR pull-off force F_c = 3πγR with R = r/2 for two equal spheres
//! let f_c = 3.0 * std::f64::consts::PI * m.surface_energy * 0.5 * m.radius;
//! assert!((t.pull_off_force - f_c).abs() < 1e-12 * f_c);
//! ```

pub mod aggregate;
pub mod channel;
pub mod contact;
pub mod engine;
pub mod error;
pub mod experiment;
pub mod fragments;
pub mod harness;
pub mod material;
pub mod mem;
pub mod output;
pub mod preset;
pub mod scene;
pub mod theory;

pub use error::{Error, Result};
