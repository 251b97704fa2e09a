//! Collisions with the monomers in Morton order (`collide --order morton`, a sweep's
//! `[collision] order = "morton"`): the same physics as input order to round-off (the summation
//! order of the forces changes, so not the same bits), the trajectory keeps the input's atom ids,
//! and a bad `order` in a sweep spec is refused naming the field.

use std::collections::HashMap;
use std::process::Command;

fn dustmd(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_dustmd"))
        .args(args)
        .output()
        .expect("run dustmd")
}

/// Atom id → position of the first frame of a LAMMPS dump (`id type x y z ...`).
fn first_frame(path: &std::path::Path) -> HashMap<u64, [f64; 3]> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let mut out = HashMap::new();
    while let Some(l) = lines.next() {
        if l.starts_with("ITEM: ATOMS") {
            for row in lines.by_ref() {
                if row.starts_with("ITEM:") {
                    return out;
                }
                let f: Vec<&str> = row.split_whitespace().collect();
                let x = |k: usize| f[k].parse::<f64>().unwrap();
                out.insert(f[0].parse().unwrap(), [x(2), x(3), x(4)]);
            }
        }
    }
    out
}

#[test]
fn morton_order_gives_the_same_collision_to_round_off_and_keeps_the_atom_ids() {
    let d = tempfile::tempdir().unwrap();
    let p = |n: &str| d.path().join(n).to_str().unwrap().to_string();
    for (f, seed) in [("p.agg", "1"), ("t.agg", "2")] {
        let o = dustmd(&[
            "generate",
            "lattice",
            "--monomers",
            "200",
            "--filling",
            "0.55",
            "--seed",
            seed,
            "--out",
            &p(f),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let run = |order: &str, dump: &str| -> serde_json::Value {
        let o = dustmd(&[
            "collide",
            "--projectile",
            &p("p.agg"),
            "--target",
            &p("t.agg"),
            "--velocity",
            "0.01",
            "--dt",
            "2e-10",
            "--time-cap",
            "2e-7",
            "--order",
            order,
            "--dump",
            &p(dump),
            "--dump-format",
            "lammps-dump",
            "--dump-every",
            "100000",
            "--json",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let a = run("input", "a.dump");
    let b = run("morton", "b.dump");
    // 1000 steps of first contact (time cap 2e-7 s): the same events and, to round-off, the
    // same numbers (measured: 1e-11 relative in the energy drift, 4e-11 in the largest
    // overlap; the bound leaves 10x for other builds)
    for k in [
        "outcome",
        "steps",
        "stopped_by",
        "inter_body_made",
        "inter_body_broken",
    ] {
        assert_eq!(a[k], b[k], "{k}");
    }
    let rel = |x: &serde_json::Value, y: &serde_json::Value| {
        let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
        (x - y).abs() / x.abs().max(y.abs())
    };
    for (k, x, y) in [
        ("max_overlap", &a["max_overlap"], &b["max_overlap"]),
        (
            "max_tensile_force",
            &a["max_tensile_force"],
            &b["max_tensile_force"],
        ),
        (
            "energy drift",
            &a["energy_drift"]["max_abs"],
            &b["energy_drift"]["max_abs"],
        ),
    ] {
        eprintln!(
            "{k}: input {x}, morton {y}, relative difference {:.2e}",
            rel(x, y)
        );
        assert!(rel(x, y) < 1e-9, "{k}: {x} vs {y}");
    }
    // the ids of the Morton-ordered trajectory are the input's: the same id at the same place
    let (fa, fb) = (
        first_frame(&d.path().join("a.dump")),
        first_frame(&d.path().join("b.dump")),
    );
    assert_eq!(fa.len(), fb.len());
    assert!(fa.len() > 300);
    for (id, x) in &fa {
        assert_eq!(fb.get(id), Some(x), "atom {id}");
    }
}

#[test]
fn a_sweep_spec_with_an_unknown_order_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let spec = d.path().join("s.toml");
    std::fs::write(
        &spec,
        "version = 1\npreset = \"seizinger_silicate\"\n[aggregate]\ngenerator = \"lattice\"\n\
         monomers = 50\nfilling = 0.55\n[collision]\nvelocities = [0.05]\ndt = 2e-10\n\
         order = \"hilbert\"\n",
    )
    .unwrap();
    let o = dustmd(&[
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        d.path().join("out").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("collision.order") && e.contains("morton"), "{e}");
}
