//! The SIMD pair loops of the right-hand side against a plain O(N²) evaluation of SPEC §3's
//! δ-SPH equations (Antuono et al. 2010; Monaghan & Gingold 1983 viscous term), written out
//! term by term with the kernel's tabulated gradient, on the disordered periodic box with
//! every sum active (δ, ν, renormalised gradient).

use marea_fluid::rhs::L_DET_MIN;
use marea_fluid::scenes::disordered_periodic_box;
use marea_kernels::{Gaussian, Kernel};

#[test]
fn lane_loops_equal_the_plain_sums() {
    let mut f = disordered_periodic_box(16);
    let cfg = f.config().clone();
    let rates: Vec<Vec<f64>> = f
        .evaluate_rates()
        .unwrap()
        .iter()
        .map(|r| r.to_vec())
        .collect();
    let p = f.particles();
    let n = p.len();
    let k = Gaussian::new(cfg.h);
    let s2 = k.support().powi(2);
    let pressure = |rho: f64| cfg.c0 * cfg.c0 * (rho - cfg.rho0) + cfg.background_pressure;
    // Minimum-image r_i − r_j in the unit periodic box.
    let rel = |i: usize, j: usize| {
        let w = |d: f64| d - d.round();
        (w(p.x[i] - p.x[j]), w(p.y[i] - p.y[j]))
    };
    let vol = |j: usize| p.m[j] / p.rho[j];
    // Every neighbour j of i within the support: (j, dx, dy, r², F V_j).
    let pairs = |i: usize| {
        (0..n).filter(move |&j| j != i).filter_map(move |j| {
            let (dx, dy) = rel(i, j);
            let r2 = dx * dx + dy * dy;
            (r2 < s2).then(|| (j, dx, dy, r2, k.f(r2) * vol(j)))
        })
    };
    // Renormalised density gradient (SPEC §3).
    let grad: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let (mut m, mut g) = ([0.0; 3], [0.0; 2]);
            for (j, dx, dy, _, fv) in pairs(i) {
                m[0] -= fv * dx * dx;
                m[1] -= fv * dx * dy;
                m[2] -= fv * dy * dy;
                g[0] += (p.rho[j] - p.rho[i]) * fv * dx;
                g[1] += (p.rho[j] - p.rho[i]) * fv * dy;
            }
            let det = m[0] * m[2] - m[1] * m[1];
            if det > L_DET_MIN {
                [
                    (m[2] * g[0] - m[1] * g[1]) / det,
                    (m[0] * g[1] - m[1] * g[0]) / det,
                ]
            } else {
                g
            }
        })
        .collect();
    let mu = cfg.rho0 * cfg.nu;
    let eps2 = (0.01 * cfg.h).powi(2);
    let mut worst = [0.0f64; 4];
    for i in 0..n {
        let (mut div, mut diff, mut a, mut visc, mut vdiss) = (0.0, 0.0, [0.0; 2], [0.0; 2], 0.0);
        for (j, dx, dy, r2, fv) in pairs(i) {
            let ur = (p.u[j] - p.u[i]) * dx + (p.v[j] - p.v[i]) * dy;
            div += ur * fv;
            let ps = pressure(p.rho[i]) + pressure(p.rho[j]);
            a[0] += ps * fv * dx;
            a[1] += ps * fv * dy;
            let psi = 2.0 * (p.rho[j] - p.rho[i])
                + (grad[i][0] + grad[j][0]) * dx
                + (grad[i][1] + grad[j][1]) * dy;
            diff += psi * fv;
            let pi = -8.0 * ur / (r2 + eps2);
            visc[0] += pi * fv * dx;
            visc[1] += pi * fv * dy;
            vdiss += pi * fv * ur;
        }
        let rho = p.rho[i];
        let want = [
            -rho * div - cfg.delta * cfg.h * cfg.c0 * diff,
            -a[0] / rho + cfg.gravity.x + mu / rho * visc[0],
            -a[1] / rho + cfg.gravity.y + mu / rho * visc[1],
            -pressure(rho) / rho * div + 0.5 * mu / rho * vdiss,
        ];
        // Scale of each rate: the sum of the magnitudes of its terms, so that the bound is
        // round-off of the sums whatever their cancellation.
        let scale = [
            rho * div.abs() + cfg.delta * cfg.h * cfg.c0 * diff.abs() + 1.0,
            (a[0].abs() + mu * visc[0].abs()) / rho + 1.0,
            (a[1].abs() + mu * visc[1].abs()) / rho + 1.0,
            (pressure(rho) * div).abs() / rho + mu * vdiss.abs() / rho + 1.0,
        ];
        for q in 0..4 {
            worst[q] = worst[q].max((rates[q][i] - want[q]).abs() / scale[q]);
        }
    }
    for (q, w) in worst.iter().enumerate() {
        assert!(*w < 1e-9, "rate {q}: worst relative difference {w:e}");
    }
}

/// `DensityGradient::StepStart` reuses the step's first gradient in the later RK4 stages. On
/// a smooth density wave (periodic box, ρ = ρ0 (1 + 10⁻³ sin 2πx), at rest, ν = 0) the
/// gradient changes within a step only as the wave does (about 5 % of its amplitude per step
/// at c0 = 10 m/s, Δt = h/c0), so the step differs from the reference one by 0.4 % of the
/// step's own change of ρ (measured); dropping the gradient at the later stages instead (ψ
/// without its correction, the mistake this guards against) differs by 16 %. The bound, 2 %,
/// separates the two.
#[test]
fn step_start_gradient_equals_every_stage_on_a_smooth_wave() {
    use marea_fluid::{DensityGradient, Fluid, FluidConfig, Particles, Periodicity};
    let n = 24;
    let dx = 1.0 / n as f64;
    let mut p = Particles::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
            let rho = 1.0 + 1e-3 * (std::f64::consts::TAU * x).sin();
            p.push(x, y, 0.0, 0.0, rho, dx * dx);
        }
    }
    let mut cfg = FluidConfig::new(dx, 1.0, 10.0);
    cfg.periodic = Periodicity {
        x: Some((0.0, 1.0)),
        y: Some((0.0, 1.0)),
    };
    let run = |g: DensityGradient| {
        let mut c = cfg.clone();
        c.density_gradient = g;
        let mut f = Fluid::new(c, p.clone()).unwrap();
        f.step(f64::INFINITY).unwrap();
        let q = f.particles();
        let mut v: Vec<(u32, f64)> = (0..q.len()).map(|i| (q.id[i], q.rho[i])).collect();
        v.sort_by_key(|e| e.0);
        v
    };
    let every = run(DensityGradient::EveryStage);
    let start = run(DensityGradient::StepStart);
    let change = every
        .iter()
        .enumerate()
        .map(|(k, e)| (e.1 - p.rho[k]).abs())
        .fold(0.0, f64::max);
    let diff = every
        .iter()
        .zip(&start)
        .map(|(a, b)| (a.1 - b.1).abs())
        .fold(0.0, f64::max);
    eprintln!("step change {change:e}, StepStart − EveryStage {diff:e}");
    assert!(diff > 0.0, "the option had no effect");
    assert!(
        diff < 0.02 * change,
        "difference {diff:e} against the step's change {change:e}"
    );
}
