//! `dustmd fit`.

use anyhow::bail;
use clap::Subcommand;
use dustmd::output;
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
    match model {
        FitCommand::ThorntonNing { data, out, json } => {
            let pts = fit::read_points(&data)?;
            let Some(f) = fit::thornton_ning(&pts) else {
                bail!(
                    "{}: need at least 2 rows with finite v and e",
                    data.display()
                );
            };
            let plot = fit::thornton_ning_plot(&pts, &f);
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
