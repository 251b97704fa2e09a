//! `cargo bench --bench effects`: ns per contact-step of each effect slot (same as
//! `dustmd bench --effects`).

fn main() {
    let rows = dustmd::experiment::bench::effect_costs(5e-6, 2000, 5, &mut |l| eprintln!("{l}"))
        .expect("benchmark scene");
    print!("{}", dustmd::experiment::bench::effect_table(&rows));
}
