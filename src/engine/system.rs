//! Particle state in structure-of-arrays form, particle types and the pair-type table.

pub use crate::contact::ParticleType;
use crate::contact::{ContactModel, PairParams, ResolvedModel};
use crate::material::Material;
use nalgebra::{UnitQuaternion, Vector3};

/// Per-particle state, structure of arrays. SI units.
#[derive(Debug, Clone, Default)]
pub struct Particles {
    /// Centre position x (m).
    pub position: Vec<Vector3<f64>>,
    /// Velocity v (m/s).
    pub velocity: Vec<Vector3<f64>>,
    /// Angular velocity ω (rad/s).
    pub omega: Vec<Vector3<f64>>,
    /// Orientation, body → world.
    pub orientation: Vec<UnitQuaternion<f64>>,
    /// Total force of the current step (N).
    pub force: Vec<Vector3<f64>>,
    /// Total torque of the current step (N m).
    pub torque: Vec<Vector3<f64>>,
    /// Radius r (m).
    pub radius: Vec<f64>,
    /// Mass m (kg).
    pub mass: Vec<f64>,
    /// Moment of inertia I = 0.4 m r² (kg m²).
    pub inertia: Vec<f64>,
    /// Particle type index.
    pub kind: Vec<u32>,
    /// Body (input group) index the particle came from.
    pub body: Vec<u32>,
    /// Prescribed motion: the particle is moved with its velocity and ω, not integrated.
    pub prescribed: Vec<bool>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Heap bytes held by the per-particle arrays (capacities).
    pub fn heap_bytes(&self) -> usize {
        use crate::mem::vec_bytes;
        vec_bytes(&self.position)
            + vec_bytes(&self.velocity)
            + vec_bytes(&self.omega)
            + vec_bytes(&self.orientation)
            + vec_bytes(&self.force)
            + vec_bytes(&self.torque)
            + vec_bytes(&self.radius)
            + vec_bytes(&self.mass)
            + vec_bytes(&self.inertia)
            + vec_bytes(&self.kind)
            + vec_bytes(&self.body)
            + vec_bytes(&self.prescribed)
    }
}

/// One particle to add to a system.
#[derive(Debug, Clone, Copy)]
pub struct ParticleSpec {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub omega: Vector3<f64>,
    pub orientation: UnitQuaternion<f64>,
    pub kind: u32,
    pub body: u32,
    pub prescribed: bool,
}

/// Particles and the resolved contact model (materials, types, pair-type tables).
#[derive(Debug, Clone)]
pub struct System {
    pub particles: Particles,
    /// The contact model resolved over the particle types.
    pub model: ResolvedModel,
}

impl System {
    /// Build the system and its pair table.
    pub fn new(
        materials: Vec<Material>,
        types: Vec<ParticleType>,
        model: ContactModel,
        specs: &[ParticleSpec],
    ) -> Self {
        System::from_model(ResolvedModel::new(materials, types, model), specs)
    }

    /// Build the system on an already resolved model.
    pub fn from_model(model: ResolvedModel, specs: &[ParticleSpec]) -> Self {
        let mut particles = Particles::default();
        for s in specs {
            let t = model.types[s.kind as usize];
            let mat = &model.materials[t.material];
            particles.position.push(s.position);
            particles.velocity.push(s.velocity);
            particles.omega.push(s.omega);
            particles.orientation.push(s.orientation);
            particles.force.push(Vector3::zeros());
            particles.torque.push(Vector3::zeros());
            particles.radius.push(t.radius);
            particles.mass.push(mat.mass_of(t.radius));
            particles.inertia.push(mat.inertia_of(t.radius));
            particles.kind.push(s.kind);
            particles.body.push(s.body);
            particles.prescribed.push(s.prescribed);
        }
        System { particles, model }
    }

    /// Pair-type parameters of particles i and j.
    #[inline]
    pub fn pair(&self, i: usize, j: usize) -> &PairParams {
        self.model.pair(
            self.particles.kind[i] as usize,
            self.particles.kind[j] as usize,
        )
    }

    /// Largest radius (m).
    pub fn max_radius(&self) -> f64 {
        self.model.max_radius()
    }

    /// Smallest radius (m).
    pub fn min_radius(&self) -> f64 {
        self.model.min_radius()
    }
}
