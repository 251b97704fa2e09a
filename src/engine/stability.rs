//! Time scales of a pair type that bound the stable time step: oscillation periods and
//! damping ratios of the normal, sliding, rolling and twisting modes (physics.md §7), and the
//! fractions of the fastest period the engine accepts and picks. SI units. Re-exported by
//! [`crate::theory`], which reports them.

use crate::contact::{ContactModel, Normal, PairParams, Rolling, Sliding, Twisting};
use serde::Serialize;
use std::f64::consts::PI;

/// Fraction of the fastest oscillation period above which a time step is refused.
/// Velocity Verlet is stable for ω dt < 2 (dt < T/π); 1/8 (ω dt ≈ 0.79) leaves room for the
/// stiffening of JKR contacts under compression (a grows ~3× at 10 m/s for silica).
pub const DT_LIMIT_FRACTION: f64 = 0.125;

/// Contact radius, in units of the reference radius a_ref (a0 for JKR), at which a viscoelastic
/// damping coefficient `c = η a` enters the stability limit: the same 3× growth of a under
/// compression that [`DT_LIMIT_FRACTION`] leaves room for in the stiffness.
pub const DAMPING_RADIUS_FACTOR: f64 = 3.0;

/// Default fraction of the fastest period used for `dt = "auto"`.
pub const DT_AUTO_FRACTION: f64 = 0.005;

/// Oscillation periods of one pair type (s); `None` for effects not in the model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Periods {
    /// Normal oscillation about the JKR equilibrium, `2π sqrt(m*/k_n)`, k_n = (6/5)E*a0.
    pub normal: f64,
    /// Sliding, `2π sqrt(m/(7k_s))` (Wada k_s with its modifier, or mindlin 8G*a0).
    pub sliding: Option<f64>,
    /// Rolling (counter-rotation of the pair), `2π sqrt(I/(2 k_r R²))`.
    pub rolling: Option<f64>,
    /// Twisting (counter-rotation about n_c), `2π sqrt(I/(2 k_t))`.
    pub twisting: Option<f64>,
}

impl Periods {
    /// The fastest period (s).
    pub fn fastest(&self) -> f64 {
        [Some(self.normal), self.sliding, self.rolling, self.twisting]
            .iter()
            .flatten()
            .cloned()
            .fold(f64::INFINITY, f64::min)
    }
}

/// Damping ratios ζ = c/(2 m_eff ω) of the modes of [`Periods`] (0 for an undamped mode), with
/// m_eff and ω = 2π/T of the same mode: normal m*, sliding m/7, rolling and twisting I/2 (the
/// rolling damping γ_roll acts on a lever arm R, c = γ_roll R²). The normal coefficient is the
/// model's damping at the contact radius [`DAMPING_RADIUS_FACTOR`] × a_ref (viscoelastic
/// `c = η a`; constant `c`); the Mindlin tangential damping is x_γ,t times it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DampingRatios {
    pub normal: f64,
    pub sliding: f64,
    pub rolling: f64,
    pub twisting: f64,
}

/// Factor by which damping shortens the stable step of velocity Verlet (central difference):
/// `Δt_crit = (2/ω)(sqrt(1 + ζ²) − ζ)` (Belytschko, Liu & Moran, *Nonlinear Finite Elements for
/// Continua and Structures*, 2000, §6.2.4), i.e. `sqrt(1 + ζ²) − ζ`, written as
/// `1/(sqrt(1 + ζ²) + ζ)` (no cancellation at large ζ, where it tends to 1/(2ζ): Δt < 2m/c, the
/// relaxation time of the damper). Exactly 1 for ζ = 0.
pub fn damped_step_factor(zeta: f64) -> f64 {
    if zeta > 0.0 {
        1.0 / ((1.0 + zeta * zeta).sqrt() + zeta)
    } else {
        1.0
    }
}

/// Damping ratios of a pair type under a model (see [`DampingRatios`]); `mass` and `inertia`
/// of the lighter monomer, as for [`periods`].
pub fn damping_ratios(
    p: &PairParams,
    model: &ContactModel,
    mass: f64,
    inertia: f64,
    per: &Periods,
) -> DampingRatios {
    let a_max = DAMPING_RADIUS_FACTOR * reference_radius(p, model);
    let c_n = model.damping.coefficient(a_max);
    let omega = |t: f64| 2.0 * PI / t;
    let r = p.props.reduced_radius;
    let sliding = match (model.sliding, per.sliding) {
        (Some(Sliding::Mindlin { damping_ratio, .. }), Some(t)) => {
            damping_ratio * c_n / (2.0 * (mass / 7.0) * omega(t))
        }
        _ => 0.0,
    };
    let rolling = match (model.rolling, per.rolling) {
        (Some(Rolling::Sds { damping, .. }), Some(t)) => damping * r * r / (inertia * omega(t)),
        _ => 0.0,
    };
    let twisting = match (model.twisting, per.twisting) {
        (Some(Twisting::Sds { damping, .. }), Some(t)) => damping / (inertia * omega(t)),
        _ => 0.0,
    };
    DampingRatios {
        normal: c_n / (2.0 * p.props.reduced_mass * omega(per.normal)),
        sliding,
        rolling,
        twisting,
    }
}

/// Reference contact radius of the stiffness of [`periods`] (m).
fn reference_radius(p: &PairParams, model: &ContactModel) -> f64 {
    match model.normal {
        Normal::Jkr { .. } => p.jkr.equilibrium_radius,
        Normal::Hertz => p.hertz.contact_radius(1e-3 * p.props.reduced_radius),
        Normal::ThorntonNing { .. } => {
            0.5 * p.thornton_ning.reference_stiffness() / p.props.effective_modulus
        }
    }
}

/// Periods of a pair type under a model. `mass` and `inertia` are of the lighter monomer.
pub fn periods(p: &PairParams, model: &ContactModel, mass: f64, inertia: f64) -> Periods {
    let m_red = p.props.reduced_mass;
    let k_n = match model.normal {
        Normal::Jkr { .. } => p.jkr.equilibrium_stiffness(),
        // Hertz has no equilibrium: use the tangent stiffness at δ = 1e-3 R.
        Normal::Hertz => p.hertz.stiffness(1e-3 * p.props.reduced_radius),
        // Thornton–Ning: 2E*·max(a_y, a at δ = 1e-3 R) (yield and plastic stiffness 2E*a_y)
        Normal::ThorntonNing { .. } => p.thornton_ning.reference_stiffness(),
    };
    let a_ref = reference_radius(p, model);
    let two_pi = 2.0 * PI;
    let sliding = model.sliding.map(|s| {
        let k_s = match s {
            Sliding::Wada { .. } => p.wada.sliding_stiffness,
            Sliding::Mindlin { stiffness, .. } => {
                stiffness.unwrap_or(8.0 * p.props.effective_shear_modulus) * a_ref
            }
        };
        two_pi * (mass / (7.0 * k_s)).sqrt()
    });
    let r = p.props.reduced_radius;
    let rolling = model.rolling.map(|ro| {
        let k_r = match ro {
            Rolling::Wada { .. } => p.wada.rolling_stiffness,
            Rolling::Sds { stiffness, .. } => stiffness,
        };
        two_pi * (inertia / (2.0 * k_r * r * r)).sqrt()
    });
    let twisting = model.twisting.map(|t| {
        let k_t = match t {
            Twisting::Wada { .. } => p.wada.twisting_stiffness,
            Twisting::Marshall => {
                let k_s = match model.sliding {
                    Some(Sliding::Mindlin {
                        stiffness: Some(k), ..
                    }) => k * a_ref,
                    _ => 8.0 * p.props.effective_shear_modulus * a_ref,
                };
                0.5 * k_s * a_ref * a_ref
            }
            Twisting::Sds { stiffness, .. } => stiffness,
        };
        two_pi * (inertia / (2.0 * k_t)).sqrt()
    });
    Periods {
        normal: two_pi * (m_red / k_n).sqrt(),
        sliding,
        rolling,
        twisting,
    }
}
