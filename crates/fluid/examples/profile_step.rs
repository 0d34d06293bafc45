//! Runs RK4 steps on the benchmark scene (a disordered periodic box), for profiling
//! (`perf record`, `valgrind --tool=callgrind`) and quick throughput checks.
//!
//! `cargo run --release -p marea-fluid --example profile_step -- [particles] [steps]`
use marea_fluid::scenes::disordered_periodic_box;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let np: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100_000);
    let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5);
    let n = (np as f64).sqrt().round() as usize;
    let mut f = disordered_periodic_box(n);
    f.step(f64::INFINITY).unwrap();
    let t = Instant::now();
    for _ in 0..steps {
        f.step(f64::INFINITY).unwrap();
    }
    let w = t.elapsed().as_secs_f64();
    let pairs = f.listed_pairs() as f64 / (n * n) as f64;
    println!(
        "{} particles, {} steps: {:.3} s, {:.3e} particle-steps/s; {:.1} listed neighbours per particle, {:.0} B of state per particle",
        n * n,
        steps,
        w,
        (n * n * steps) as f64 / w,
        pairs,
        f.bytes_per_particle()
    );
    // A checksum of the state, to compare builds and code paths.
    let p = f.particles();
    let ek: f64 = (0..p.len())
        .map(|i| p.u[i] * p.u[i] + p.v[i] * p.v[i])
        .sum();
    let rho: f64 = p.rho.iter().sum();
    println!(
        "checksum: Σ|u|² = {ek:.15e}, Σρ = {rho:.15e}, u_0 = {:.17e}, ρ_0 = {:.17e}",
        p.u[0], p.rho[0]
    );
}
