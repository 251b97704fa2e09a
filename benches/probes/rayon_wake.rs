//! Wake-up latency of a rayon 2-thread pool on this machine (docs/performance/NOTES.md, change 13):
//! `target/release/examples/rayon_wake [GAP_US] [JOBS]`. Per iteration GAP_US µs of serial
//! spinning, then 600 µs of spinning split into JOBS parallel jobs; prints the time per
//! iteration against the ideal (GAP + 300 µs) and the fraction of jobs the second worker ran.
use rayon::prelude::*;
use std::time::{Duration, Instant};
fn spin(d: Duration) {
    let t = Instant::now();
    while t.elapsed() < d {
        std::hint::spin_loop();
    }
}
fn main() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let work = Duration::from_micros(300);
    let gap: u64 = std::env::args().nth(1).map_or(50, |a| a.parse().unwrap());
    let jobs: usize = std::env::args().nth(2).map_or(2, |a| a.parse().unwrap());
    pool.install(|| {
        for round in 0..5 {
            let mut other = 0usize;
            let t0 = Instant::now();
            let n = 500;
            for _ in 0..n {
                spin(Duration::from_micros(gap));
                let me = rayon::current_thread_index();
                let c: usize = (0..jobs).into_par_iter().with_max_len(1).map(|_| {
                    spin(work * 2 / jobs as u32);
                    (rayon::current_thread_index() != me) as usize
                }).sum();
                other += c;
            }
            let per = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
            println!("round {round}: {per:.1} us per iteration (ideal {} , serial {}), jobs on other thread {:.2}", gap + 300, gap + 600, other as f64 / (n * jobs) as f64);
        }
    });
}
