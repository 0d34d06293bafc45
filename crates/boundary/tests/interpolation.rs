//! MLS / Shepard interpolation at a point (SPEC §4 item 1): linear reproduction on a
//! disordered lattice with a truncated support, Shepard exact for constants, the fallback for
//! degenerate neighbourhoods, Γ* in the bulk and at a free surface.

use marea_boundary::interpolation::{InterpolationParams, Method, MlsAccumulator, interpolate};
use marea_boundary::search::PointGrid;
use marea_kernels::{Gaussian, Kernel, WendlandC2};

const DX: f64 = 0.01;

/// Deterministic uniform numbers in [0, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Lattice nodes ((i + 1/2) Δx, (j + 1/2) Δx) in [−1, 1]² (x) × [−1, 0] (y) (a fluid filling
/// y < 0), each moved by up to `jitter` Δx in each direction.
fn lower_half_lattice(jitter: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut r = Lcg(seed);
    let n = 20;
    let (mut x, mut y) = (vec![], vec![]);
    for j in -n..0 {
        for i in -n..n {
            x.push((i as f64 + 0.5 + jitter * (2.0 * r.next() - 1.0)) * DX);
            y.push((j as f64 + 0.5 + jitter * (2.0 * r.next() - 1.0)) * DX);
        }
    }
    (x, y)
}

fn linear(x: f64, y: f64) -> [f64; 3] {
    [
        2.0 + 30.0 * x - 50.0 * y,
        -1.0e4 * y + 3.0e3,
        7.0, // a constant too
    ]
}

#[test]
fn mls_reproduces_linear_fields_with_a_truncated_support() {
    let (x, y) = lower_half_lattice(0.3, 7);
    let mut grid = PointGrid::new();
    grid.build(&x, &y, 0.05);
    let vol = DX * DX;
    let gauss = Gaussian::new(1.33 * DX);
    let wend = WendlandC2::new(2.0 * DX);
    let mut worst = 0.0f64;
    // Nodes at the edge (y = 0: half the support empty), above it (less than half filled),
    // and inside.
    for (px, py) in [
        (0.0, 0.0),
        (0.0123, 0.004),
        (-0.031, 0.012),
        (0.02, -0.005),
        (0.0, -0.1),
    ] {
        for (support, which) in [(gauss.support(), 0), (wend.support(), 1)] {
            let run = |acc: &mut dyn FnMut(f64, f64, [f64; 3])| {
                grid.for_each_within(px, py, support, |j, _, _, _| {
                    acc(x[j], y[j], linear(x[j], y[j]))
                });
            };
            let r = if which == 0 {
                let mut a = MlsAccumulator::<_, 3>::new(&gauss, px, py);
                run(&mut |xj, yj, f| a.add(xj, yj, vol, &f));
                a.finish(&InterpolationParams::default())
            } else {
                let mut a = MlsAccumulator::<_, 3>::new(&wend, px, py);
                run(&mut |xj, yj, f| a.add(xj, yj, vol, &f));
                a.finish(&InterpolationParams::default())
            };
            assert_eq!(r.method, Method::Mls, "({px}, {py}) {r:?}");
            let exact = linear(px, py);
            for f in 0..3 {
                let err = (r.value[f] - exact[f]).abs() / exact[f].abs().max(1.0);
                worst = worst.max(err);
                assert!(
                    err < 1e-12,
                    "field {f} at ({px}, {py}): {} vs {}",
                    r.value[f],
                    exact[f]
                );
            }
        }
    }
    println!("worst relative MLS error on linear fields: {worst:.2e}");
}

#[test]
fn shepard_is_exact_for_constants_and_mls_falls_back_for_degenerate_supports() {
    let k = Gaussian::new(1.33 * DX);
    let p = InterpolationParams::default();
    // One neighbour.
    let r = interpolate(&k, 0.0, 0.0, [(0.5 * DX, 0.2 * DX, DX * DX, [3.5])], &p);
    assert_eq!(r.method, Method::Shepard);
    assert!((r.value[0] - 3.5).abs() < 1e-14);
    assert!(r.det_ratio.abs() < 1e-12, "{}", r.det_ratio);
    // Two neighbours.
    let two = [
        (0.5 * DX, 0.2 * DX, DX * DX, [3.5]),
        (-1.5 * DX, 0.7 * DX, DX * DX, [3.5]),
    ];
    let r = interpolate(&k, 0.0, 0.0, two, &p);
    assert_eq!(r.method, Method::Shepard);
    assert!((r.value[0] - 3.5).abs() < 1e-14);
    // Collinear neighbours (a single row of particles), even many of them.
    let row: Vec<_> = (-4..=4)
        .map(|i| {
            (
                i as f64 * DX,
                0.5 * i as f64 * DX + 0.3 * DX,
                DX * DX,
                [-2.0],
            )
        })
        .collect();
    let r = interpolate(&k, 0.001, 0.0, row.clone(), &p);
    assert_eq!(r.method, Method::Shepard, "{r:?}");
    assert!(r.det_ratio < 1e-12, "{}", r.det_ratio);
    assert!((r.value[0] + 2.0).abs() < 1e-14);
    assert!(r.value[0].is_finite());
    // Nothing within the support, or nothing at all: empty, values 0, no division.
    let far = [(1.0, 1.0, DX * DX, [5.0])];
    for r in [
        interpolate(&k, 0.0, 0.0, far, &p),
        interpolate(
            &k,
            0.0,
            0.0,
            std::iter::empty::<(f64, f64, f64, [f64; 1])>(),
            &p,
        ),
    ] {
        assert_eq!(r.method, Method::Empty);
        assert_eq!(r.value, [0.0]);
        assert_eq!(r.gamma, 0.0);
    }
    // Shepard on a constant over a full disordered support is exact too (forced by a
    // threshold no matrix meets).
    let (x, y) = lower_half_lattice(0.4, 3);
    let force = InterpolationParams {
        min_det_ratio: f64::INFINITY,
        ..p
    };
    let it = x.iter().zip(&y).map(|(&a, &b)| (a, b, DX * DX, [42.0]));
    let r = interpolate(&k, 0.0, -0.02, it, &force);
    assert_eq!(r.method, Method::Shepard);
    assert!((r.value[0] - 42.0).abs() < 1e-12);
    assert!((r.unnormalised[0] - 42.0 * r.gamma).abs() < 1e-12);
}

#[test]
fn shepard_sum_is_one_in_the_bulk_and_half_at_a_flat_free_surface() {
    let (x, y) = lower_half_lattice(0.0, 1);
    let k = Gaussian::new(1.33 * DX);
    let p = InterpolationParams::default();
    let f = |px: f64, py: f64| {
        let it = x.iter().zip(&y).map(|(&a, &b)| (a, b, DX * DX, [1.0]));
        interpolate(&k, px, py, it, &p)
    };
    let bulk = f(0.003, -0.1);
    let surf = f(0.0, 0.0);
    let above = f(0.0, k.support() + 1e-9);
    println!(
        "Γ* bulk {:.6}, surface {:.6} (det ratio bulk {:.4}, surface {:.4})",
        bulk.gamma, surf.gamma, bulk.det_ratio, surf.det_ratio
    );
    assert!((bulk.gamma - 1.0).abs() < 1e-3, "{}", bulk.gamma);
    assert!((surf.gamma - 0.5).abs() < 1e-2, "{}", surf.gamma);
    assert_eq!(above.method, Method::Empty);
    // The bulk conditioning measure is σ⁴ = 1/4 for the Gaussian.
    assert!((bulk.det_ratio - 0.25).abs() < 1e-2, "{}", bulk.det_ratio);
    // The un-normalised sum of p = 1 is Γ* itself.
    assert!((surf.unnormalised[0] - surf.gamma).abs() < 1e-15);
    // A right-angle corner (x < 0, y < 0) stays well above the MLS threshold.
    let it = x
        .iter()
        .zip(&y)
        .filter(|&(&a, _)| a < 0.0)
        .map(|(&a, &b)| (a, b, DX * DX, [1.0]));
    let corner = interpolate(&k, 0.0, 0.0, it, &p);
    println!(
        "corner Γ* {:.4}, det ratio {:.4}",
        corner.gamma, corner.det_ratio
    );
    assert_eq!(corner.method, Method::Mls);
    assert!(corner.det_ratio > 10.0 * p.min_det_ratio);
}

/// A bounded fit (`InterpolationParams::bounded`) keeps each value within the range of its
/// field among the neighbours in the support, widened by `BOUND_MARGIN` (½) of it on each
/// side: a thin, disordered film (one row of particles and two of a second, the state of a
/// trough's film in a wall corner) extrapolated to nodes one to two spacings beyond it passes the
/// conditioning test (det A / Γ*³ ≥ 10⁻³) yet the plain fit leaves that interval; the
/// bounded one does not. Inside the neighbours' hull a linear field is reproduced by both to
/// round-off, and so is one extrapolated to the edge of a half-plane.
#[test]
fn a_bounded_fit_stays_within_its_neighbours_range() {
    let k = Gaussian::new(1.33 * DX);
    let plain = InterpolationParams {
        bounded: false,
        ..InterpolationParams::default()
    };
    let bounded = InterpolationParams {
        bounded: true,
        ..InterpolationParams::default()
    };
    let mut r = Lcg(11);
    let mut film = Vec::new();
    // One row of particles (a film on a floor) and two of a second row.
    let mut noisy = |x: f64, y: f64, film: &mut Vec<(f64, f64, f64, [f64; 1])>| {
        let x = (x + 0.15 * (2.0 * r.next() - 1.0)) * DX;
        let y = (y + 0.1 * (2.0 * r.next() - 1.0)) * DX;
        // A pressure of 1 with ±20 % particle noise.
        let p = 1.0 + 0.2 * (2.0 * r.next() - 1.0);
        film.push((x, y, DX * DX, [p]));
    };
    for i in -6..=6 {
        noisy(i as f64, 0.5, &mut film);
    }
    noisy(-1.7, 1.5, &mut film);
    noisy(2.2, 1.5, &mut film);
    let m = marea_boundary::interpolation::BOUND_MARGIN;
    let mut outside = 0;
    let nodes = [
        (0.0, 1.5 * DX),
        (0.0, 2.5 * DX),
        (0.013, 2.0 * DX),
        (-0.02, 2.5 * DX),
        (0.0, -DX),
        (0.01, -1.5 * DX),
    ];
    for node in nodes {
        let (lo, hi) = film
            .iter()
            .filter(|f| (f.0 - node.0).hypot(f.1 - node.1) < k.support())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |a, f| {
                (a.0.min(f.3[0]), a.1.max(f.3[0]))
            });
        let (lo, hi) = (lo - m * (hi - lo), hi + m * (hi - lo));
        let a = interpolate(&k, node.0, node.1, film.clone(), &plain);
        let b = interpolate(&k, node.0, node.1, film.clone(), &bounded);
        assert_eq!(a.method, Method::Mls, "{node:?}: {a:?}");
        assert_eq!(b.method, Method::Mls);
        assert!(
            b.value[0] >= lo - 1e-12 && b.value[0] <= hi + 1e-12,
            "{node:?}: {} not in [{lo}, {hi}]",
            b.value[0]
        );
        if a.value[0] < lo || a.value[0] > hi {
            outside += 1;
        } else {
            assert_eq!(a.value[0], b.value[0]);
        }
        assert_eq!(a.gradient, b.gradient);
    }
    assert!(
        outside >= 1,
        "the plain fit left the interval at {outside} of {} nodes",
        nodes.len()
    );
    // Inside the hull of a disordered half-plane, and at its edge, a linear field is exact
    // either way.
    let (x, y) = lower_half_lattice(0.3, 5);
    for p in [plain, bounded] {
        for (px, py) in [(0.004, -0.007), (0.0, 0.0)] {
            let it = x
                .iter()
                .zip(&y)
                .map(|(&a, &b)| (a, b, DX * DX, linear(a, b)));
            let r = interpolate(&k, px, py, it, &p);
            let exact = linear(px, py);
            for f in 0..3 {
                assert!((r.value[f] - exact[f]).abs() < 1e-12 * exact[f].abs().max(1.0));
            }
        }
    }
}
