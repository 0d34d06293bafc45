//! Throughput of the δ-SPH core on a disordered periodic box (issue 2, item 10).
//!
//! `cargo bench -p marea-fluid --bench step` — one right-hand-side evaluation (grid build +
//! sort + density-gradient pass + main pass) and one RK4 step (grid once, four evaluations)
//! at 1e4, 1e5 and 1e6 particles; Gaussian kernel, h/Δx = 1.33 (≈ 50 neighbours), δ = 0.1,
//! ν > 0 (every sum active). Throughput is reported in particles per iteration, so criterion's
//! "elements/s" is particle-steps/s (or particle-evaluations/s).
//!
//! `rk4_step_fickian` is the same step followed by the Fickian particle shifting
//! ([`marea_fluid::Shifting::fickian`], three gather passes), for the cost of the option.
//!
//! Set `MAREA_BENCH_SIZES=10000,100000` to choose the sizes.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use marea_fluid::scenes::disordered_periodic_box;
use marea_fluid::{Fluid, Shifting};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("delta_sph");
    g.sample_size(10);
    for n_particles in marea_fluid::scenes::bench_sizes(&[10_000, 100_000, 1_000_000]) {
        let n = (n_particles as f64).sqrt().round() as usize;
        let mut f = disordered_periodic_box(n);
        let np = (n * n) as u64;
        g.throughput(Throughput::Elements(np));
        g.bench_function(BenchmarkId::new("rhs", np), |b| {
            b.iter(|| {
                black_box(f.evaluate_rates().unwrap());
            })
        });
        let mut cfg = f.config().clone();
        cfg.shifting = Some(Shifting::fickian(1.0, 0.1));
        let mut shifted = Fluid::new(cfg, f.particles().clone()).unwrap();
        g.bench_function(BenchmarkId::new("rk4_step", np), |b| {
            b.iter(|| black_box(f.step(f64::INFINITY).unwrap()))
        });
        g.bench_function(BenchmarkId::new("rk4_step_fickian", np), |b| {
            b.iter(|| black_box(shifted.step(f64::INFINITY).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
