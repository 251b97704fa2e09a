//! `dustmd theory`.

use dustmd::material::Material;
use dustmd::output;
use dustmd::theory;
use std::process::ExitCode;

/// Analytic numbers of the default silica material: F_c, a0, δ0, δ_c, δ_po, E_break,
/// v_stick for both detach rules, k_n, t_c, normal and sliding periods.
#[derive(Debug, clap::Args)]
pub struct TheoryArgs {
    /// Print JSON (snake_case keys, SI units) instead of text.
    #[arg(long)]
    json: bool,
}

pub fn execute(args: TheoryArgs) -> anyhow::Result<ExitCode> {
    let TheoryArgs { json } = args;
    let r = theory::report(&Material::SILICA);
    if json {
        print!("{}", output::json_text(&r)?);
    } else {
        print!("{}", theory_text(&r));
    }
    Ok(ExitCode::SUCCESS)
}

fn theory_text(r: &theory::TheoryReport) -> String {
    let u = r.energy_unit;
    let mut s = String::new();
    let mut line = |k: &str, v: String| s.push_str(&format!("{k:<34}{v}\n"));
    line(
        "material",
        format!(
            "silica r = {:.3e} m, rho = {} kg/m^3, gamma = {} J/m^2, E = {:.3e} Pa, nu = {}",
            r.material.radius,
            r.material.density,
            r.material.surface_energy,
            r.material.youngs_modulus,
            r.material.poisson_ratio
        ),
    );
    line(
        "R, E*, G*, m*",
        format!(
            "{:.4e} m, {:.5e} Pa, {:.5e} Pa, {:.5e} kg",
            r.reduced_radius, r.effective_modulus, r.effective_shear_modulus, r.reduced_mass
        ),
    );
    line(
        "pull-off force F_c = 3 pi gamma R",
        format!("{:.7e} N", r.pull_off_force),
    );
    line(
        "equilibrium radius a0",
        format!("{:.6e} m", r.equilibrium_radius),
    );
    line(
        "equilibrium overlap delta0",
        format!("{:.6e} m", r.equilibrium_overlap),
    );
    line(
        "critical separation delta_c",
        format!("{:.6e} m", r.critical_overlap),
    );
    line(
        "pull-off distance delta_po",
        format!("{:.6e} m", r.pull_off_distance),
    );
    line(
        "E_break (displacement)",
        format!("{:.6e} J = {:.4} F_c delta_c", r.e_break, r.e_break / u),
    );
    for (name, d) in [("displacement", &r.displacement), ("force", &r.force)] {
        line(
            &format!("detach = {name}"),
            format!(
                "W = {:.4} F_c delta_c, v_stick = {:.6} m/s, break energy {:.4} F_c delta_c",
                d.cycle_loss / u,
                d.v_stick,
                d.break_energy / u
            ),
        );
    }
    line(
        "normal stiffness k_n = 6/5 E* a0",
        format!("{:.5e} N/m", r.normal_stiffness),
    );
    line("t_c = sqrt(m delta_c / F_c)", format!("{:.5e} s", r.t_c));
    line("normal period", format!("{:.5e} s", r.normal_period));
    line(
        "sliding period (k_s = 8 G* a0)",
        format!("{:.5e} s", r.sliding_period),
    );
    line(
        "k_r, k_s, k_t (m = 1)",
        format!(
            "{:.5e} N/m, {:.5e} N/m, {:.5e} N m",
            r.rolling_stiffness, r.sliding_stiffness, r.twisting_stiffness
        ),
    );
    line("E_roll (m_r = 1)", format!("{:.5e} J", r.e_roll));
    line(
        "dt limit (JKR only)",
        format!("{:.4e} s", r.dt_limit_normal_only),
    );
    let tn = &r.thornton_ning;
    line(
        "Thornton-Ning, a_y/r",
        format!(
            "{}: p_y = {:.4e} Pa (liggghts, w = 2 gamma: {:.4e} Pa), a_y = {:.4e} m, delta_y = {:.4e} m",
            tn.yield_ratio, tn.yield_stress, tn.liggghts_yield_stress, tn.yield_radius, tn.yield_overlap
        ),
    );
    line(
        "  yield velocity v_y",
        format!("{:.6} m/s (textbook, no adhesion)", tn.yield_velocity),
    );
    line(
        "  e(v) closed form",
        tn.restitution
            .iter()
            .map(|[q, e]| format!("{q}: {e:.5}"))
            .collect::<Vec<_>>()
            .join(", ")
            + &format!(
                "  (v/v_y: e; asymptote {:.4} (v/v_y)^-1/4)",
                tn.asymptote_prefactor
            ),
    );
    s
}
