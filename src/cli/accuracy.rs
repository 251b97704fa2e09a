//! `dustmd accuracy`.

use dustmd::output;
use std::path::PathBuf;
use std::process::ExitCode;

/// What accuracy costs in time: ladders of time steps (and Verlet skins) on a head-on
/// monomer pair and an aggregate collision; errors of e, v_out and the largest tension
/// against the closed form or the finest rung, energy drift, steps, wall time, observed
/// order of convergence, and where collide's default dt sits (see the README).
#[derive(Debug, clap::Args)]
pub struct AccuracyArgs {
    /// Accuracy spec (TOML, version = 1, [pair] and/or [aggregate]); default: the built-in
    /// reference_inputs/accuracy/default.toml.
    #[arg(value_name = "SCENE")]
    scene: Option<PathBuf>,
    /// Also write the report as JSON to this file.
    #[arg(long, value_name = "FILE")]
    json: Option<PathBuf>,
    /// Directory for accuracy.txt and the error-against-cost plots accuracy_<case>.svg.
    #[arg(long, default_value = "accuracy")]
    out: PathBuf,
}

pub fn execute(args: AccuracyArgs) -> anyhow::Result<ExitCode> {
    let AccuracyArgs { scene, json, out } = args;
    use dustmd::experiment::accuracy;
    let spec = match &scene {
        Some(p) => accuracy::AccuracySpec::from_file(p)?,
        None => accuracy::AccuracySpec::builtin()?,
    };
    let r = accuracy::run(&spec, &mut |line| eprintln!("{line}"))?;
    let text = accuracy::report_text(&r);
    print!("{text}");
    output::write_atomic(&out.join("accuracy.txt"), text.as_bytes())?;
    for c in [&r.pair, &r.aggregate].into_iter().flatten() {
        let svg = accuracy::plot(c).to_svg();
        output::write_atomic(
            &out.join(format!("accuracy_{}.svg", c.case)),
            svg.as_bytes(),
        )?;
    }
    if let Some(f) = &json {
        output::write_json(f, &r)?;
    }
    println!(
        "wrote {}/accuracy.txt, accuracy_*.svg{}",
        out.display(),
        json.map_or(String::new(), |f| format!(", {}", f.display()))
    );
    Ok(ExitCode::SUCCESS)
}
