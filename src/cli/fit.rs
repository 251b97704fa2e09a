//! `dustmd fit`.

use anyhow::bail;
use clap::Subcommand;
use dustmd::output;
use dustmd::theory;
use std::path::PathBuf;
use std::process::ExitCode;

/// Fit continuum models to measured e(v): `fit thornton-ning data.csv`, `fit power-law`.
#[derive(Debug, clap::Args)]
pub struct FitArgs {
    #[command(subcommand)]
    model: FitCommand,
}

pub fn execute(args: FitArgs) -> anyhow::Result<ExitCode> {
    let FitArgs { model } = args;
    use dustmd::experiment::fit;
    use dustmd::output::svg::{Plot, Series, Style, COLORS};
    match model {
        FitCommand::ThorntonNing { data, out, json } => {
            let pts = fit::read_points(&data)?;
            let Some(f) = fit::thornton_ning(&pts) else {
                bail!(
                    "{}: need at least 2 rows with finite v and e",
                    data.display()
                );
            };
            let vmin = pts.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
            let vmax = pts.iter().map(|p| p.0).fold(0.0, f64::max);
            let (lo, hi) = (vmin.min(f.v_y) * 0.8, vmax * 1.25);
            let grid = |g: &dyn Fn(f64) -> f64| -> Vec<(f64, f64, f64)> {
                (0..=60)
                    .map(|k| {
                        let v = lo * (hi / lo).powf(k as f64 / 60.0);
                        (v, g(v), 0.0)
                    })
                    .collect()
            };
            let plot = Plot {
                title: format!(
                    "Thornton–Ning fit: v_y = {:.4} ± {:.4} m/s",
                    f.v_y, f.v_y_err
                ),
                x_label: "impact speed v (m/s)".into(),
                y_label: "e".into(),
                x_log: true,
                y_log: true,
                series: vec![
                    Series {
                        name: "data".into(),
                        points: pts.iter().map(|&(v, e, s)| (v, e, 2.0 * s)).collect(),
                        style: Style::Points,
                        color: COLORS[0],
                    },
                    Series {
                        name: "Thornton–Ning".into(),
                        points: grid(&|v| theory::tn_restitution(v, f.v_y)),
                        style: Style::Line,
                        color: COLORS[1],
                    },
                    Series {
                        name: "1.185 (v/v_y)^-1/4".into(),
                        points: grid(&|v| theory::tn_restitution_asymptote(v, f.v_y))
                            .into_iter()
                            .filter(|p| p.0 > f.v_y)
                            .collect(),
                        style: Style::Dashed,
                        color: COLORS[2],
                    },
                ],
            };
            let svg = out.join("tn_fit.svg");
            output::write_atomic(&svg, plot.to_svg().as_bytes())?;
            if json {
                print!("{}", output::json_text(&f)?);
            } else {
                println!(
                    "v_y = {:.6} ± {:.6} m/s from {} points, reduced chi2 {:.3}; plot {}",
                    f.v_y,
                    f.v_y_err,
                    f.points,
                    f.reduced_chi2,
                    svg.display()
                );
            }
        }
        FitCommand::PowerLaw { data, window, json } => {
            let pts = fit::read_points(&data)?;
            let Some(f) = fit::power_law(&pts, window[0], window[1]) else {
                bail!(
                    "{}: need at least 3 rows with v in [{}, {}] and e > 0",
                    data.display(),
                    window[0],
                    window[1]
                );
            };
            if json {
                print!("{}", output::json_text(&f)?);
            } else {
                println!(
                    "e = ({:.5} ± {:.5}) v^({:.5} ± {:.5}) from {} points, reduced chi2 {:.3}",
                    f.a, f.a_err, f.b, f.b_err, f.points, f.reduced_chi2
                );
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `dustmd fit` models.
#[derive(Debug, Subcommand)]
pub enum FitCommand {
    /// Fit the Thornton–Ning yield velocity v_y to measured e(v) (textbook closed form,
    /// Thornton & Ning 1998); plots data, fit and the asymptote 1.185 (v/v_y)^(-1/4).
    ThorntonNing {
        /// CSV with columns v (or velocity, m/s), e_v (or e_v_mean; else e or e_mean) and optionally sigma/e_v_err
        /// (or e_err2, a 2σ error, halved) — a sweep's summary.csv works as it is.
        data: PathBuf,
        /// Directory for the plot tn_fit.svg.
        #[arg(long, default_value = ".")]
        out: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Fit e = a v^b in a velocity window.
    PowerLaw {
        /// CSV as for thornton-ning.
        data: PathBuf,
        /// Window [v_min, v_max] (m/s).
        #[arg(long, num_args = 2, default_values_t = [0.0, f64::INFINITY])]
        window: Vec<f64>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}
