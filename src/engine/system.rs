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
    /// Orientation, body → world: advanced only when the model reads it (Wada contact pointers,
    /// [`System::reads_orientations`]); otherwise it keeps its initial value.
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

impl Particles {
    /// Reorder every per-particle array: new particle k is old particle `order[k]` (`order` a
    /// permutation of 0..len).
    pub fn permute(&mut self, order: &[u32]) {
        assert_eq!(order.len(), self.len(), "permutation of the wrong length");
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
            let old = std::mem::take(v);
            v.extend(order.iter().map(|&k| old[k as usize]));
        }
        apply(&mut self.position, order);
        apply(&mut self.velocity, order);
        apply(&mut self.omega, order);
        apply(&mut self.orientation, order);
        apply(&mut self.force, order);
        apply(&mut self.torque, order);
        apply(&mut self.radius, order);
        apply(&mut self.mass, order);
        apply(&mut self.inertia, order);
        apply(&mut self.kind, order);
        apply(&mut self.body, order);
        apply(&mut self.prescribed, order);
    }
}

/// Morton (Z-order) code of cell coordinates (the low 21 bits of each), bits interleaved x, y, z.
fn morton3(x: u32, y: u32, z: u32) -> u64 {
    fn spread(v: u32) -> u64 {
        // 21 bits → every third bit
        let mut x = (v & 0x1f_ffff) as u64;
        x = (x | (x << 32)) & 0x1f00000000ffff;
        x = (x | (x << 16)) & 0x1f0000ff0000ff;
        x = (x | (x << 8)) & 0x100f00f00f00f00f;
        x = (x | (x << 4)) & 0x10c30c30c30c30c3;
        x = (x | (x << 2)) & 0x1249249249249249;
        x
    }
    spread(x) | (spread(y) << 1) | (spread(z) << 2)
}

/// The order of `positions` along a Morton curve over cubic cells of side `cell` (m) from the
/// lower corner of their bounding box: `order[k]` is the index of the k-th particle on the curve
/// (ties, and non-finite positions, keep the input order). Neighbours in space become
/// neighbours in memory, which the pair pass's gathers of particle state reward at large N.
pub fn morton_order(positions: &[Vector3<f64>], cell: f64) -> Vec<u32> {
    let mut lo = Vector3::repeat(f64::INFINITY);
    for p in positions {
        lo = lo.inf(p);
    }
    let key = |p: &Vector3<f64>| -> u64 {
        let c = |a: f64, l: f64| {
            let v = ((a - l) / cell).floor();
            if v.is_finite() && v > 0.0 {
                v.min((1u32 << 21) as f64 - 1.0) as u32
            } else {
                0
            }
        };
        morton3(c(p.x, lo.x), c(p.y, lo.y), c(p.z, lo.z))
    };
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    // stable: equal keys keep the input order
    order.sort_by_key(|&k| key(&positions[k as usize]));
    order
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
    /// True when some law of the model reads the particles' orientations (the Wada contact
    /// pointers of sliding or rolling); otherwise the integrator leaves them as they are (an
    /// effect the model leaves out costs nothing).
    pub fn reads_orientations(&self) -> bool {
        let plan = crate::contact::kernel::TangentialPlan::new(&self.model.spec);
        plan.wada.sliding || plan.wada.rolling
    }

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

    /// Renumber the particles along a Morton curve over cells of the largest diameter
    /// ([`morton_order`]); returns the permutation: new particle k was particle `order[k]`
    /// ([`in_input_order`] puts per-particle values back). Changes the summation order of the
    /// force pass, hence the round-off of aggregate runs: opt-in ([`ParticleOrder::Morton`] of
    /// a collision or sweep, `dustmd bench --study`).
    pub fn reorder_morton(&mut self) -> Vec<u32> {
        let order = morton_order(&self.particles.position, 2.0 * self.max_radius());
        self.particles.permute(&order);
        order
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

/// Per-particle `values` of a system renumbered by `order` ([`System::reorder_morton`]) in the
/// input order: element `order[k]` of the result is `values[k]`.
pub fn in_input_order<T: Copy + Default>(values: &[T], order: &[u32]) -> Vec<T> {
    assert_eq!(
        values.len(),
        order.len(),
        "values and permutation differ in length"
    );
    let mut out = vec![T::default(); values.len()];
    for (v, &k) in values.iter().zip(order) {
        out[k as usize] = *v;
    }
    out
}

/// The order in which a builder numbers the particles of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ParticleOrder {
    /// As given (the bodies one after the other, each in its generator's order).
    #[default]
    Input,
    /// Renumbered along a Morton curve ([`System::reorder_morton`]): neighbours near in memory,
    /// measured +25 % on the study scene at 4·10⁴ monomers (`dustmd bench --study`); the
    /// round-off of a run differs from `Input` (the summation order of the forces changes).
    Morton,
}

impl ParticleOrder {
    /// From its name in a spec: `input` or `morton`.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "input" => Some(ParticleOrder::Input),
            "morton" => Some(ParticleOrder::Morton),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_code_interleaves_the_bits() {
        assert_eq!(morton3(1, 0, 0), 1);
        assert_eq!(morton3(0, 1, 0), 2);
        assert_eq!(morton3(0, 0, 1), 4);
        assert_eq!(morton3(3, 0, 0), 0b1001);
        assert_eq!(morton3(0x1f_ffff, 0x1f_ffff, 0x1f_ffff), (1u64 << 63) - 1);
    }

    #[test]
    fn morton_order_is_a_permutation_that_groups_cells_and_round_trips() {
        // a shuffled 8 x 8 x 8 grid of unit spacing: the first 8 on the curve are one 2x2x2 block
        let mut pts = vec![];
        for k in 0..512u32 {
            let s = (k * 389 + 17) % 512; // a permutation of 0..512 (389 odd)
            pts.push(Vector3::new(
                (s % 8) as f64,
                ((s / 8) % 8) as f64,
                (s / 64) as f64,
            ));
        }
        let order = morton_order(&pts, 1.0);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..512).collect::<Vec<u32>>());
        for &k in &order[..8] {
            let p = pts[k as usize];
            assert!(p.x < 2.0 && p.y < 2.0 && p.z < 2.0, "{p:?}");
        }
        // the curve visits cells in increasing code
        let codes: Vec<u64> = order
            .iter()
            .map(|&k| {
                let p = pts[k as usize];
                morton3(p.x as u32, p.y as u32, p.z as u32)
            })
            .collect();
        assert!(codes.windows(2).all(|w| w[0] < w[1]));
        let permuted: Vec<Vector3<f64>> = order.iter().map(|&k| pts[k as usize]).collect();
        assert_eq!(in_input_order(&permuted, &order), pts);
    }
}
