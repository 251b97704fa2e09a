//! The layering the code promises (issue 11), checked on the source text:
//! - the top-level modules of the library import each other without a cycle;
//! - `contact/` (the physics of one contact) imports nothing from the engine;
//! - the CLI is not part of the library, and nothing below it prints to stdout/stderr
//!   (progress goes through an observer the caller plugs in).
//!
//! The module map itself: `python3 tools/modgraph.py src 1` prints it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The library's files (not the binary: `main.rs` and `cli/`), with their top-level module.
fn library_files() -> Vec<(String, PathBuf)> {
    let root = src();
    let mut files = vec![];
    rust_files(&root, &mut files);
    files.sort();
    files
        .into_iter()
        .filter_map(|p| {
            let rel = p.strip_prefix(&root).unwrap().to_path_buf();
            let first = rel
                .components()
                .next()
                .unwrap()
                .as_os_str()
                .to_string_lossy();
            let module = first.trim_end_matches(".rs").to_string();
            (module != "main" && module != "cli" && module != "lib").then_some((module, p))
        })
        .collect()
}

/// Source without `//` comments (doc links name modules without importing them).
fn code_of(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(|l| match l.find("//") {
            Some(k) => &l[..k],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `crate::X` paths of a source text: the X's.
fn crate_paths(code: &str) -> Vec<String> {
    let mut out = vec![];
    let mut rest = code;
    while let Some(k) = rest.find("crate::") {
        rest = &rest[k + "crate::".len()..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':')
            .collect();
        out.push(name);
    }
    out
}

fn top_level_graph() -> BTreeMap<String, BTreeSet<String>> {
    let files = library_files();
    let modules: BTreeSet<String> = files.iter().map(|(m, _)| m.clone()).collect();
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, p) in &files {
        let entry = g.entry(m.clone()).or_default();
        for path in crate_paths(&code_of(p)) {
            let target = path.split("::").next().unwrap_or("").to_string();
            if target != *m && modules.contains(&target) {
                entry.insert(target);
            }
        }
    }
    g
}

/// A cycle of the graph, if there is one (depth-first search with colours).
fn find_cycle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        v: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        colour: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        colour.insert(v.to_string(), 1);
        stack.push(v.to_string());
        for w in g.get(v).into_iter().flatten() {
            match colour.get(w.as_str()).copied().unwrap_or(0) {
                0 => {
                    if let Some(c) = visit(w, g, colour, stack) {
                        return Some(c);
                    }
                }
                1 => {
                    let start = stack.iter().position(|x| x == w).unwrap();
                    let mut cycle = stack[start..].to_vec();
                    cycle.push(w.clone());
                    return Some(cycle);
                }
                _ => {}
            }
        }
        stack.pop();
        colour.insert(v.to_string(), 2);
        None
    }
    let mut colour = BTreeMap::new();
    for v in g.keys() {
        if colour.get(v.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(v, g, &mut colour, &mut vec![]) {
                return Some(c);
            }
        }
    }
    None
}

/// The submodules of `experiment/` and whom among them they import (`crate::experiment::X`
/// paths; a file `experiment/X.rs` or under `experiment/X/` belongs to X).
fn experiment_graph() -> BTreeMap<String, BTreeSet<String>> {
    let root = src().join("experiment");
    let mut files = vec![];
    rust_files(&root, &mut files);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for p in &files {
        let rel = p.strip_prefix(&root).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let m = first.trim_end_matches(".rs").to_string();
        let entry = g.entry(m.clone()).or_default();
        for path in crate_paths(&code_of(p)) {
            if let Some(rest) = path.strip_prefix("experiment::") {
                let target = rest.split("::").next().unwrap_or("").to_string();
                if target != m && !target.is_empty() {
                    entry.insert(target);
                }
            }
        }
    }
    g
}

/// The experiments import each other without a cycle (aggregate_collision, collide and run
/// formed one: run's test of the channel-sample header named aggregate_collision).
#[test]
fn experiment_submodules_have_no_import_cycle() {
    let g = experiment_graph();
    assert!(g.contains_key("run") && g.contains_key("aggregate_collision"));
    assert_eq!(
        find_cycle(&g),
        None,
        "import cycle among experiment/: {g:?}"
    );
}

#[test]
fn the_cycle_finder_finds_a_planted_cycle() {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    assert_eq!(find_cycle(&g), None);
    g.entry("c".into()).or_default().insert("a".into());
    assert_eq!(
        find_cycle(&g),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
    assert_eq!(
        crate_paths("use crate::engine::system::System; crate::contact::Jkr"),
        vec!["engine::system::System", "contact::Jkr"]
    );
}

#[test]
fn top_level_modules_import_each_other_without_a_cycle() {
    let g = top_level_graph();
    assert!(g.len() >= 8, "too few modules found: {g:?}");
    if let Some(c) = find_cycle(&g) {
        panic!(
            "import cycle between top-level modules: {}\nfull map:\n{}",
            c.join(" -> "),
            g.iter()
                .map(|(k, v)| format!(
                    "  {k} -> {}",
                    v.iter().cloned().collect::<Vec<_>>().join(", ")
                ))
                .collect::<Vec<_>>()
                .join("\n")
        );
    }
}

#[test]
fn contact_physics_imports_nothing_from_the_engine() {
    for (m, p) in library_files() {
        if m != "contact" {
            continue;
        }
        for path in crate_paths(&code_of(&p)) {
            for below in ["engine", "scene", "experiment", "harness", "output"] {
                assert!(
                    !path.starts_with(below),
                    "{} imports crate::{path}: contact/ must stay physics only",
                    p.display()
                );
            }
        }
    }
}

#[test]
fn the_cli_is_not_part_of_the_library_and_the_library_does_not_print() {
    let lib = std::fs::read_to_string(src().join("lib.rs")).unwrap();
    assert!(
        !lib.lines().any(|l| l.trim() == "pub mod cli;"),
        "lib.rs exports the CLI"
    );
    let mut printing = vec![];
    for (_, p) in library_files() {
        let code = code_of(&p);
        // test modules may print what they measure
        let code = match code.find("#[cfg(test)]") {
            Some(k) => &code[..k],
            None => &code[..],
        };
        for (k, line) in code.lines().enumerate() {
            if ["println!", "eprintln!", "print!(", "eprint!("]
                .iter()
                .any(|m| line.contains(m))
            {
                printing.push(format!("{}:{}: {}", p.display(), k + 1, line.trim()));
            }
        }
    }
    assert!(
        printing.is_empty(),
        "the library prints (use a progress observer or return the text):\n{}",
        printing.join("\n")
    );
}
