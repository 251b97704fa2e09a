//! Fragments (connected components of the contact graph), their rigid-body kinematics, the
//! collision outcome and the coefficient of restitution (physics.md §9).

use crate::engine::system::Particles;
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

/// Connected components of a graph with `n` nodes and the given edges, as a component index
/// per node; components are numbered by decreasing size (ties: lowest node first).
pub fn components(n: usize, edges: impl Iterator<Item = (usize, usize)>) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], mut x: usize) -> usize {
        while p[x] != x {
            p[x] = p[p[x]];
            x = p[x];
        }
        x
    }
    for (a, b) in edges {
        let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            parent[hi] = lo;
        }
    }
    let roots: Vec<usize> = (0..n).map(|x| find(&mut parent, x)).collect();
    let mut size = vec![0usize; n];
    for &r in &roots {
        size[r] += 1;
    }
    let mut order: Vec<usize> = (0..n).filter(|&x| roots[x] == x).collect();
    order.sort_by(|&a, &b| size[b].cmp(&size[a]).then(a.cmp(&b)));
    let mut label = vec![usize::MAX; n];
    for (k, &r) in order.iter().enumerate() {
        label[r] = k;
    }
    roots.iter().map(|&r| label[r]).collect()
}

/// Rigid-body summary of a set of monomers (SI).
#[derive(Debug, Clone, Serialize)]
pub struct Fragment {
    pub monomers: usize,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (m).
    pub com: Vector3<f64>,
    /// Centre-of-mass velocity (m/s).
    pub velocity: Vector3<f64>,
    /// Angular momentum about the centre of mass, orbital + spins (kg m²/s).
    pub angular_momentum: Vector3<f64>,
    /// Rotational energy of the rigid fragment, ½ Lᵀ I⁻¹ L (J).
    pub rotational_energy: f64,
    /// Kinetic energy about the centre of mass (rotation + internal vibration) (J).
    pub internal_kinetic_energy: f64,
}

/// Rigid-body summary of the given monomers. The inertia tensor is that of solid spheres
/// about the fragment's centre of mass (parallel axis + (2/5) m r² each).
pub fn fragment(p: &Particles, members: &[usize]) -> Fragment {
    let mut m = 0.0;
    let mut com = Vector3::zeros();
    let mut vel = Vector3::zeros();
    for &k in members {
        m += p.mass[k];
        com += p.position[k] * p.mass[k];
        vel += p.velocity[k] * p.mass[k];
    }
    com /= m;
    vel /= m;
    let mut l = Vector3::zeros();
    let mut inertia = Matrix3::zeros();
    let mut k_int = 0.0;
    for &k in members {
        let r = p.position[k] - com;
        let v = p.velocity[k] - vel;
        l += r.cross(&v) * p.mass[k] + p.omega[k] * p.inertia[k];
        inertia += (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * p.mass[k]
            + Matrix3::identity() * p.inertia[k];
        k_int +=
            0.5 * p.mass[k] * v.norm_squared() + 0.5 * p.inertia[k] * p.omega[k].norm_squared();
    }
    let rot = match inertia.try_inverse() {
        Some(inv) => 0.5 * l.dot(&(inv * l)),
        None => 0.0,
    };
    Fragment {
        monomers: members.len(),
        mass: m,
        com,
        velocity: vel,
        angular_momentum: l,
        rotational_energy: rot,
        internal_kinetic_energy: k_int,
    }
}

/// Thresholds of the outcome classification (fractions of the total monomer number), as in
/// the original code of the reference study (physics.md §9).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OutcomeThresholds {
    /// Stick if the largest fragment holds more than this fraction.
    pub stick_largest: f64,
    /// Bounce if the second fragment holds more than this fraction …
    pub bounce_second: f64,
    /// … and the two largest together more than this.
    pub bounce_two_largest: f64,
    /// "Fragmentation of one body" when the other keeps at least this fraction of its monomers
    /// in one fragment.
    pub intact_body: f64,
}

impl Default for OutcomeThresholds {
    fn default() -> Self {
        OutcomeThresholds {
            stick_largest: 0.6,
            bounce_second: 0.2,
            bounce_two_largest: 0.95,
            intact_body: 0.9,
        }
    }
}

/// Outcome of an aggregate collision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    Stick,
    Bounce,
    /// One body fragmented, the other stayed (≥ 90 % in one fragment).
    FragmentationOne,
    /// Both fragmented.
    FragmentationBoth,
    /// The bodies never touched (an off-axis collision whose paths do not cross); no e.
    Miss,
}

impl Outcome {
    /// Name used in CSV files.
    pub fn name(self) -> &'static str {
        match self {
            Outcome::Stick => "stick",
            Outcome::Bounce => "bounce",
            Outcome::FragmentationOne => "fragmentation_one",
            Outcome::FragmentationBoth => "fragmentation_both",
            Outcome::Miss => "miss",
        }
    }
}

/// Classification result.
#[derive(Debug, Clone, Serialize)]
pub struct Classification {
    pub outcome: Outcome,
    /// Fragment sizes, largest first.
    pub sizes: Vec<usize>,
    /// For fragmentation: the largest fragment is below half the projectile (body 0) mass.
    pub largest_below_half_projectile: bool,
}

/// Classify from the fragment label of each monomer and the body (0 or 1) it came from.
pub fn classify(labels: &[usize], body: &[u32], th: &OutcomeThresholds) -> Classification {
    let n = labels.len();
    let n_frag = labels.iter().cloned().max().map(|m| m + 1).unwrap_or(0);
    let mut sizes = vec![0usize; n_frag];
    for &l in labels {
        sizes[l] += 1;
    }
    let nf = n as f64;
    let first = sizes.first().cloned().unwrap_or(0) as f64;
    let second = sizes.get(1).cloned().unwrap_or(0) as f64;
    let n_projectile = body.iter().filter(|&&b| b == 0).count();
    let outcome = if first > th.stick_largest * nf {
        Outcome::Stick
    } else if second > th.bounce_second * nf && first + second > th.bounce_two_largest * nf {
        Outcome::Bounce
    } else {
        // does one body keep ≥ 90 % of its monomers in one fragment?
        let intact = |b: u32| -> bool {
            let members: Vec<usize> = (0..n).filter(|&k| body[k] == b).collect();
            let mut count = vec![0usize; n_frag];
            for &k in &members {
                count[labels[k]] += 1;
            }
            let best = count.iter().cloned().max().unwrap_or(0);
            !members.is_empty() && best as f64 >= th.intact_body * members.len() as f64
        };
        if intact(0) || intact(1) {
            Outcome::FragmentationOne
        } else {
            Outcome::FragmentationBoth
        }
    };
    Classification {
        largest_below_half_projectile: (first as usize) * 2 < n_projectile,
        outcome,
        sizes,
    }
}

/// Coefficients of restitution from the two largest fragments after separation
/// (Schräpler et al. 2012, Eqs. 1–2). `v` is the impact speed, `t_rot_before` the rotational
/// energy of both bodies before the impact (J), `mu` the reduced mass of the two bodies (kg).
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct Restitution {
    /// |V_1 − V_2|_after / v.
    pub e_v: f64,
    /// sqrt((½μ|ΔV|² + T_rot,1 + T_rot,2)_after / (½μv² + T_rot,before)).
    pub e: f64,
    /// Effective impact speed sqrt(v² + 2 T_rot,before/μ) (m/s).
    pub v_eff: f64,
}

/// Restitution from two fragments.
pub fn restitution(a: &Fragment, b: &Fragment, v: f64, t_rot_before: f64, mu: f64) -> Restitution {
    let dv = (a.velocity - b.velocity).norm();
    let after = 0.5 * mu * dv * dv + a.rotational_energy + b.rotational_energy;
    let before = 0.5 * mu * v * v + t_rot_before;
    Restitution {
        e_v: dv / v,
        e: (after / before).sqrt(),
        v_eff: (v * v + 2.0 * t_rot_before / mu).sqrt(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;
    use nalgebra::UnitQuaternion;

    fn particles(pos: &[Vector3<f64>], vel: &[Vector3<f64>], omega: &[Vector3<f64>]) -> Particles {
        let m = Material::SILICA;
        let r = m.radius;
        let n = pos.len();
        Particles {
            position: pos.to_vec(),
            velocity: vel.to_vec(),
            omega: omega.to_vec(),
            orientation: vec![UnitQuaternion::identity(); n],
            force: vec![Vector3::zeros(); n],
            torque: vec![Vector3::zeros(); n],
            radius: vec![r; n],
            mass: vec![m.mass_of(r); n],
            inertia: vec![m.inertia_of(r); n],
            kind: vec![0; n],
            body: vec![0; n],
            prescribed: vec![false; n],
        }
    }

    #[test]
    fn components_are_sorted_by_size() {
        let l = components(6, [(4, 5), (0, 1), (1, 2)].into_iter());
        assert_eq!(l, vec![0, 0, 0, 2, 1, 1]);
    }

    #[test]
    fn rigid_rotation_energy_matches_closed_form() {
        // a rigid dimer spinning about z at ω: T = ½ I ω² with I = 2(m d² + (2/5) m r²)
        let d = 0.6e-6;
        let w = 1e4;
        let pos = [Vector3::new(-d, 0.0, 0.0), Vector3::new(d, 0.0, 0.0)];
        let vel = [
            Vector3::new(0.0, -w * d, 0.0),
            Vector3::new(0.0, w * d, 0.0),
        ];
        let om = [Vector3::new(0.0, 0.0, w); 2];
        let p = particles(&pos, &vel, &om);
        let f = fragment(&p, &[0, 1]);
        let m = p.mass[0];
        let i = 2.0 * (m * d * d + p.inertia[0]);
        let t = 0.5 * i * w * w;
        assert!((f.rotational_energy / t - 1.0).abs() < 1e-12);
        assert!((f.internal_kinetic_energy / t - 1.0).abs() < 1e-12);
        assert!(f.velocity.norm() < 1e-18);
    }

    #[test]
    fn e_equals_e_v_without_rotation_and_includes_spin() {
        let a = Fragment {
            monomers: 10,
            mass: 1.0,
            com: Vector3::zeros(),
            velocity: Vector3::new(-0.3, 0.0, 0.0),
            angular_momentum: Vector3::zeros(),
            rotational_energy: 0.0,
            internal_kinetic_energy: 0.0,
        };
        let mut b = a.clone();
        b.velocity = Vector3::new(0.2, 0.0, 0.0);
        let r = restitution(&a, &b, 1.0, 0.0, 0.5);
        assert!((r.e - 0.5).abs() < 1e-15 && (r.e_v - 0.5).abs() < 1e-15);
        b.rotational_energy = 0.5 * 0.5 * 0.75; // adds ¾ of ½μv²
        let r = restitution(&a, &b, 1.0, 0.0, 0.5);
        assert!((r.e - 1.0).abs() < 1e-15, "{}", r.e);
        let r = restitution(&a, &b, 1.0, 0.25, 0.5);
        assert!((r.v_eff - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn classification_on_constructed_fragment_sets() {
        let th = OutcomeThresholds::default();
        // 100 monomers: bodies 0..50 and 50..100
        let body: Vec<u32> = (0..100).map(|k| (k >= 50) as u32).collect();
        // stick: one fragment of 100
        let c = classify(&[0; 100], &body, &th);
        assert_eq!(c.outcome, Outcome::Stick);
        // bounce: 50 + 48 + 2 singles
        let mut l: Vec<usize> = (0..100).map(|k| (k >= 50) as usize).collect();
        l[98] = 2;
        l[99] = 3;
        assert_eq!(classify(&l, &body, &th).outcome, Outcome::Bounce);
        // fragmentation of one: body 0 intact (50), body 1 into 5 pieces of 10
        let l: Vec<usize> = (0..100)
            .map(|k| if k < 50 { 0 } else { 1 + (k - 50) / 10 })
            .collect();
        let c = classify(&l, &body, &th);
        assert_eq!(c.outcome, Outcome::FragmentationOne);
        assert!(!c.largest_below_half_projectile);
        // fragmentation of both: pieces of 10
        let l: Vec<usize> = (0..100).map(|k| k / 10).collect();
        let c = classify(&l, &body, &th);
        assert_eq!(c.outcome, Outcome::FragmentationBoth);
        assert!(c.largest_below_half_projectile);
        // boundary: largest exactly 60 % is not a stick
        let l: Vec<usize> = (0..100).map(|k| if k < 60 { 0 } else { 1 }).collect();
        assert_eq!(classify(&l, &body, &th).outcome, Outcome::Bounce);
    }
}
