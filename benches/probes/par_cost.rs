//! The 2-thread force pass against the machine's ceiling, on the `dustmd bench --vs-lammps`
//! scene, measured in interleaved rounds (fastest kept) to tame a shared machine:
//!
//! `target/release/examples/par_cost [ROUNDS] [STEPS] [only2]`
//!
//! Per round and configuration, STEPS steps of a running simulation: serial (1 thread), parallel
//! in a 2-thread pool, and two serial simulations at once on two threads (the ceiling, as
//! `--vs-lammps`). Prints the fastest wall time of each, the process CPU time of the parallel
//! rounds over the serial ones (the parallel path's extra work), and 2 threads / ceiling.
//! With `only2`, only ROUNDS × STEPS parallel steps (for `perf record`).

use dustmd::engine::simulation::{Backend, KernelChoice, RunOptions, Simulation};
use dustmd::harness::bench::scene;
use std::time::Instant;

/// CPU time of this process, all threads (s).
fn process_cpu_seconds() -> f64 {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    const CLOCK_PROCESS_CPUTIME_ID: i32 = 2; // Linux
    let mut ts = Timespec { sec: 0, nsec: 0 };
    // SAFETY: a valid pointer to a timespec-layout struct
    let rc = unsafe { clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    if rc != 0 {
        return f64::NAN;
    }
    ts.sec as f64 + 1e-9 * ts.nsec as f64
}

fn sim(parallel: bool) -> Simulation {
    let sc = scene(1).expect("scene");
    Simulation::new(
        sc.build_system(),
        RunOptions {
            dt: 5e-11,
            skin: Some(1e-7),
            backend: Backend::from_parallel(parallel),
            kernel: KernelChoice::Specialized,
        },
    )
    .expect("simulation")
}

fn steps(sim: &mut Simulation, n: u64) {
    for _ in 0..n {
        sim.step().expect("step");
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rounds: usize = args.get(1).map_or(5, |a| a.parse().expect("ROUNDS"));
    let n_steps: u64 = args.get(2).map_or(500, |a| a.parse().expect("STEPS"));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    if args.get(3).is_some_and(|a| a == "only2") {
        // just the parallel run (for perf record)
        let mut s2 = pool.install(|| sim(true));
        let t = Instant::now();
        pool.install(|| steps(&mut s2, n_steps * rounds as u64));
        println!(
            "{:.1} us per step",
            t.elapsed().as_secs_f64() * 1e6 / (n_steps * rounds as u64) as f64
        );
        return;
    }
    let (mut s1, mut s2) = (sim(false), pool.install(|| sim(true)));
    let (mut c1, mut c2) = (sim(false), sim(false));
    let n = s1.system.particles.len();
    let mut best = [f64::INFINITY; 3];
    let mut cpu = [0.0; 2];
    for _ in 0..rounds {
        let (t0, p0) = (Instant::now(), process_cpu_seconds());
        steps(&mut s1, n_steps);
        let (t1, p1) = (Instant::now(), process_cpu_seconds());
        pool.install(|| steps(&mut s2, n_steps));
        let (t2, p2) = (Instant::now(), process_cpu_seconds());
        std::thread::scope(|s| {
            s.spawn(|| steps(&mut c1, n_steps));
            s.spawn(|| steps(&mut c2, n_steps));
        });
        let t3 = Instant::now();
        best[0] = best[0].min((t1 - t0).as_secs_f64());
        best[1] = best[1].min((t2 - t1).as_secs_f64());
        best[2] = best[2].min((t3 - t2).as_secs_f64());
        cpu[0] += p1 - p0;
        cpu[1] += p2 - p1;
    }
    let rate = |t: f64| n as f64 * n_steps as f64 / t;
    let (r1, r2, ceiling) = (rate(best[0]), rate(best[1]), 2.0 * rate(best[2]));
    println!(
        "{n} monomers, {} contacts, {} pairs, {rounds} rounds of {n_steps} steps (fastest kept)",
        s1.last.active,
        s1.contacts.len()
    );
    println!("1 thread     {r1:.4e} monomer-steps/s");
    println!(
        "2 threads    {r2:.4e} monomer-steps/s  (speed-up {:.3})",
        r2 / r1
    );
    println!("ceiling      {ceiling:.4e} monomer-steps/s  (two 1-thread runs at once)");
    println!("2 threads / ceiling {:.3}", r2 / ceiling);
    println!("CPU (2/1)    {:.3}", cpu[1] / cpu[0]);
    println!(
        "split particles {} of {n}",
        s2.force_buffers().split_particles().len()
    );
}
