//! Observables: the energy budget (physics.md §8) and body-level kinematics.

pub use crate::channel::{Channel, Channels, Dissipation};
use crate::engine::system::Particles;
use nalgebra::Vector3;
use serde::Serialize;

/// The energy budget at one instant (J).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EnergyBudget {
    /// Translational kinetic energy Σ½mv².
    pub kinetic_translation: f64,
    /// Rotational kinetic energy Σ½Iω².
    pub kinetic_rotation: f64,
    /// Normal-contact energy stored (JKR U, Hertz).
    pub stored_normal: f64,
    /// Tangential spring energy stored.
    pub stored_springs: f64,
    /// Dissipated so far, per channel.
    pub dissipated: Dissipation,
}

impl EnergyBudget {
    /// Kinetic + stored + dissipated: conserved up to the integrator error.
    pub fn total(&self) -> f64 {
        self.kinetic_translation
            + self.kinetic_rotation
            + self.stored_normal
            + self.stored_springs
            + self.dissipated.total()
    }
}

/// Kinetic energies (translation, rotation) of all particles (J), summed in index order.
pub fn kinetic_energy(p: &Particles) -> (f64, f64) {
    let mut kt = 0.0;
    let mut kr = 0.0;
    for k in 0..p.len() {
        kt += 0.5 * p.mass[k] * p.velocity[k].norm_squared();
        kr += 0.5 * p.inertia[k] * p.omega[k].norm_squared();
    }
    (kt, kr)
}

/// Mass, centre of mass and centre-of-mass velocity of a set of particles.
pub fn centre_of_mass(p: &Particles, members: &[usize]) -> (f64, Vector3<f64>, Vector3<f64>) {
    let mut m = 0.0;
    let mut x = Vector3::zeros();
    let mut v = Vector3::zeros();
    for &k in members {
        m += p.mass[k];
        x += p.position[k] * p.mass[k];
        v += p.velocity[k] * p.mass[k];
    }
    if m > 0.0 {
        (m, x / m, v / m)
    } else {
        (0.0, x, v)
    }
}

/// Least-squares slope of y(t) (units of y per s).
pub fn least_squares_slope(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len().min(y.len());
    if n < 2 {
        return 0.0;
    }
    let tm = t[..n].iter().sum::<f64>() / n as f64;
    let ym = y[..n].iter().sum::<f64>() / n as f64;
    let mut num = 0.0;
    let mut den = 0.0;
    for k in 0..n {
        num += (t[k] - tm) * (y[k] - ym);
        den += (t[k] - tm) * (t[k] - tm);
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_line() {
        let t: Vec<f64> = (0..10).map(|k| k as f64).collect();
        let y: Vec<f64> = t.iter().map(|x| 3.0 * x + 1.0).collect();
        assert!((least_squares_slope(&t, &y) - 3.0).abs() < 1e-12);
    }
}
