//! Output files get the user's umask (0666 & !umask, like `File::create`), not the private
//! 0600 of a temporary file, although they are written to a temp file and renamed.
#![cfg(unix)]

use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::Command;

/// Run dustmd under `umask 027` through the shell.
fn dustmd_umask_027(args: &[&str]) {
    let o = Command::new("sh")
        .arg("-c")
        .arg("umask 027 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_dustmd"))
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn mode(p: &Path) -> u32 {
    std::fs::metadata(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .permissions()
        .mode()
        & 0o777
}

#[test]
fn outputs_get_the_umask() {
    let d = tempfile::tempdir().unwrap();
    let spec = d.path().join("tiny.toml");
    std::fs::write(
        &spec,
        "version = 1\npreset = \"seizinger_silicate\"\n[aggregate]\ngenerator = \"lattice\"\n\
         monomers = 12\nfilling = 0.55\n[collision]\nvelocities = [0.5]\ndt = 2e-10\n\
         time_cap = 3e-6\nsettle_time = 1e-6\nrecord_every = 100\n",
    )
    .unwrap();
    let sweep = d.path().join("sweep");
    dustmd_umask_027(&[
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        sweep.to_str().unwrap(),
        "--jobs",
        "1",
    ]);
    let scene =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("reference_inputs/scenes/headon_force.toml");
    let run = d.path().join("run");
    dustmd_umask_027(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--dump-every",
        "1000",
    ]);
    let files = [
        sweep.join("spec.toml"),
        sweep.join("runs.log.csv"),
        sweep.join("runs.csv"),
        sweep.join("summary.csv"),
        sweep.join("fits.json"),
        sweep.join("e_v.svg"),
        sweep.join("channels/s0-o0-v0.csv"),
        run.join("summary.json"),
        run.join("energy.csv"),
        run.join("dump.xyz"),
    ];
    for f in &files {
        assert_eq!(mode(f), 0o640, "{}: mode {:o}", f.display(), mode(f));
    }
}
