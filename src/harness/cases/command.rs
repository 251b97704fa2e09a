//! `dustmd crosscheck` and `dustmd refs update`: the command-line drivers of the reference
//! cases (the CLI only parses flags, calls these and prints what they return). Nothing here
//! prints: progress lines go to a sink the caller passes, reports come back as data and text.

use super::{check_case, select, update, Case, CheckOptions, UpdateReport};
use crate::harness::compare::{self, Check, FileChange};
use crate::harness::error::{HarnessError, Result};
use crate::harness::lammps::{write_lammps_deck, LammpsDeckOptions};
use crate::harness::liggghts::{write_liggghts_deck, LiggghtsDeckOptions, ThorntonNingDeckParams};
use crate::harness::run::{find_program, Code, RunOptions};
use crate::scene::Scene;
use std::path::{Path, PathBuf};

/// Which reference outputs `crosscheck` compares with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The recorded outputs only (no external code).
    Recorded,
    /// Also re-run the codes and check they reproduce their recordings.
    Live,
}

/// Result of `dustmd crosscheck`.
#[derive(Debug, Clone)]
pub struct CrosscheckResult {
    pub source: Source,
    pub checks: Vec<Check>,
}

impl CrosscheckResult {
    /// True when every check passed.
    pub fn passed(&self) -> bool {
        self.checks.iter().all(|c| c.pass)
    }

    /// What `dustmd crosscheck` prints: the table of checks, the worst difference per case and
    /// the count of failed checks with the source.
    pub fn text(&self) -> String {
        let failed = self.checks.iter().filter(|c| !c.pass).count();
        format!(
            "{}\n{}{} checks, {failed} failed ({})\n",
            compare::table(&self.checks),
            compare::summary_table(&compare::summarise(&self.checks)),
            self.checks.len(),
            self.source.name()
        )
    }
}

impl Source {
    /// "live" or "recorded" (the `source` of the JSON checks).
    pub fn name(self) -> &'static str {
        match self {
            Source::Live => "live",
            Source::Recorded => "recorded",
        }
    }
}

impl UpdateReport {
    /// What `dustmd refs update` prints for one case: the file count and each file's change.
    pub fn text(&self) -> String {
        let changed = self
            .files
            .iter()
            .filter(|(_, c)| *c != FileChange::Unchanged)
            .count();
        let mut s = format!(
            "{}: {} files, {changed} new/changed/removed\n",
            self.case,
            self.files.len()
        );
        for (p, c) in &self.files {
            s.push_str(&format!("  {}: {}\n", p.display(), c.describe()));
        }
        s
    }
}

/// The codes the cases need that are not installed.
pub fn missing_codes(cases: &[Case]) -> Vec<HarnessError> {
    let mut codes: Vec<Code> = cases.iter().map(|c| c.code()).collect();
    codes.sort_by_key(|c| c.program());
    codes.dedup();
    codes
        .into_iter()
        .filter_map(|c| find_program(c, None).err())
        .collect()
}

/// Run the cases under `cases_dir` (or the one named): `source` None = live when every code
/// the cases need is installed, recorded otherwise (said to `progress`). Progress lines go to
/// `progress`; writes the checks as JSON to `json`. [`CrosscheckResult::text`] is the table.
pub fn crosscheck(
    cases_dir: &Path,
    case: Option<&str>,
    source: Option<Source>,
    json: Option<&Path>,
    progress: Option<fn(&str)>,
) -> Result<CrosscheckResult> {
    let say = |line: String| {
        if let Some(sink) = progress {
            sink(&line);
        }
    };
    let cases = select(cases_dir, case)?;
    let missing = missing_codes(&cases);
    let source = match source {
        Some(Source::Live) => {
            if let Some(e) = missing.into_iter().next() {
                return Err(e);
            }
            Source::Live
        }
        Some(Source::Recorded) => Source::Recorded,
        None if missing.is_empty() => Source::Live,
        None => {
            for e in &missing {
                say(format!(
                    "crosscheck: {e}; comparing with the recorded outputs only"
                ));
            }
            Source::Recorded
        }
    };
    let mut checks = vec![];
    for c in &cases {
        say(format!(
            "crosscheck: {} ({})",
            c.name,
            match source {
                Source::Live => "engine vs recorded, live code vs recorded",
                Source::Recorded => "engine vs recorded",
            }
        ));
        let opts = CheckOptions {
            engine: true,
            live: source == Source::Live,
            progress,
            ..Default::default()
        };
        checks.extend(check_case(c, opts)?);
    }
    if let Some(path) = json {
        #[derive(serde::Serialize)]
        struct Checks<'a> {
            source: &'static str,
            checks: &'a [Check],
        }
        let body = Checks {
            source: source.name(),
            checks: &checks,
        };
        let text = crate::output::json_text(&body)
            .map_err(|e| HarnessError::option("json", e.to_string(), "serialisable checks"))?;
        crate::output::write_atomic(path, text.as_bytes())?;
    }
    Ok(CrosscheckResult { source, checks })
}

/// `dustmd refs update`: regenerate decks and recorded outputs of the cases (or the one
/// named), handing each case's report to `on_report` as soon as it is done (per file: whether
/// it changed, [`UpdateReport::text`]). Updating every case also re-records the parser
/// fixtures in `fixtures_dir` (when that directory exists). Progress lines go to `progress`.
pub fn refs_update(
    cases_dir: &Path,
    case: Option<&str>,
    fixtures_dir: Option<&Path>,
    progress: Option<fn(&str)>,
    on_report: &mut dyn FnMut(&UpdateReport),
) -> Result<Vec<UpdateReport>> {
    let say = |line: String| {
        if let Some(sink) = progress {
            sink(&line);
        }
    };
    let cases = select(cases_dir, case)?;
    if let Some(e) = missing_codes(&cases).into_iter().next() {
        return Err(e);
    }
    let mut reports = vec![];
    for c in &cases {
        say(format!("refs update: {}", c.name));
        let r = update(
            c,
            CheckOptions {
                progress,
                ..Default::default()
            },
        )?;
        on_report(&r);
        reports.push(r);
    }
    if case.is_none() {
        if let Some(dir) = fixtures_dir.filter(|d| d.is_dir()) {
            say(format!("refs update: parser fixtures in {}", dir.display()));
            let r = update_parser_fixtures(dir, cases_dir)?;
            on_report(&r);
            reports.push(r);
        }
    }
    Ok(reports)
}

/// Re-record the parser fixtures (`headon_force.lammps.out`/`.log.lammps`,
/// `tn_headon.liggghts.out`/`.log.liggghts`) with the live codes: the LAMMPS head-on of
/// `reference_inputs/scenes/headon_force.toml` (a row every 5000 steps) and LIGGGHTS
/// thornton_ning (ratio 0.03, no adhesion) at 2 m/s (a row every 100 steps). Their truncated
/// and garbage copies are hand-made and stay as they are.
pub fn update_parser_fixtures(dir: &Path, cases_dir: &Path) -> Result<UpdateReport> {
    for code in [Code::Lammps, Code::Liggghts] {
        find_program(code, None)?;
    }
    let mut files = vec![];
    let mut put = |name: &str, text: &str| -> Result<()> {
        let p = dir.join(name);
        let old = std::fs::read_to_string(&p).ok();
        let change = compare::file_change(old.as_deref(), text);
        if change != FileChange::Unchanged {
            crate::output::write_atomic(&p, text.as_bytes())?;
        }
        files.push((PathBuf::from(name), change));
        Ok(())
    };
    // reference_inputs/scenes/ next to reference_inputs/cases/
    let scenes = cases_dir
        .parent()
        .map(|p| p.join("scenes"))
        .unwrap_or_else(|| PathBuf::from("reference_inputs/scenes"));
    let scene = Scene::from_file(&scenes.join("headon_force.toml"))?;
    let mut o = LammpsDeckOptions::named("headon_force");
    o.print_every = Some(5000);
    let deck = write_lammps_deck(&scene, &o)?;
    let (run, _) = deck.run(&RunOptions::default())?;
    put("headon_force.lammps.out", &run.read(&deck.output_file)?)?;
    put("headon_force.log.lammps", &run.log)?;
    let r = 0.6e-6;
    let x = r + 0.5 * 2e-10;
    let text = format!(
        "version = 1\nmaterial = \"silica\"\n[model]\nnormal = {{ kind = \"hertz\" }}\n\
         [[bodies]]\nmonomers = [[{:e}, 0.0, 0.0]]\nvelocity = [1e0, 0.0, 0.0]\n\
         [[bodies]]\nmonomers = [[{x:e}, 0.0, 0.0]]\nvelocity = [-1e0, 0.0, 0.0]\n\
         [run]\ndt = 2e-12\nsteps = 4000\n",
        -x
    );
    let scene = Scene::from_str(&text, Path::new("tn_headon.toml"))?;
    let mut o = LiggghtsDeckOptions::named("tn");
    o.print_every = Some(100);
    o.thornton_ning = Some(ThorntonNingDeckParams {
        yield_ratio: 0.03,
        surface_energy_gamma: 0.0,
        restitution_dummy: 0.9,
        friction_dummy: 0.0,
    });
    let deck = write_liggghts_deck(&scene, &o)?;
    let (run, _) = deck.run(&RunOptions::default())?;
    put("tn_headon.liggghts.out", &run.read(&deck.output_file)?)?;
    put("tn_headon.log.liggghts", &run.log)?;
    Ok(UpdateReport {
        case: format!("parser fixtures ({})", dir.display()),
        files,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn update_report_text_lists_every_file_and_counts_the_changes() {
        let r = UpdateReport {
            case: "c".into(),
            files: vec![
                (PathBuf::from("a.out"), FileChange::Unchanged),
                (PathBuf::from("b.out"), FileChange::New),
                (PathBuf::from("c.out"), FileChange::Removed),
            ],
        };
        assert_eq!(
            r.text(),
            "c: 3 files, 2 new/changed/removed\n  a.out: unchanged\n  b.out: new\n  \
             c.out: removed (no longer produced)\n"
        );
    }
}
