//! Pressure probes and wave gauges (issue 3 item 6; the measuring tools users know from
//! DualSPHysics' `MeasureTool`, built on the interpolation of SPEC §4 item 1).
//!
//! A [`Sampler`] is built from the fluid at one output time (one bucket grid over the fluid
//! particles and one over the ghosts) and answers:
//!
//! - [`Sampler::pressure`]: first-order MLS interpolation of the fluid pressure at a point
//!   (Shepard where the fit is ill-conditioned), from the fluid particles only — on a wall,
//!   from the fluid side;
//! - [`Sampler::elevation`]: the free-surface elevation along a vertical line, the highest y
//!   where the fluid fills half of the kernel support not taken by a solid,
//!   Γ_f(y) ≥ ½ (1 − Γ_s(y)), with Γ_f = Σ_fluid W V and Γ_s = Σ_ghost W V (so a gauge next to a
//!   wall is not biased by the wall's missing support).
//!
//! Periodic images are not searched: keep probes and gauges a kernel support away from
//! periodic boundaries.

use marea_fluid::{Fluid, GhostParticle};
use marea_kernels::{Kernel, KernelKind, with_kernel};

use crate::interpolation::{InterpolationParams, Method, MlsAccumulator};
use crate::search::PointGrid;

/// Interpolation of the fluid at arbitrary points at one instant.
#[derive(Clone, Debug)]
pub struct Sampler {
    kernel: KernelKind,
    h: f64,
    dx: f64,
    fluid: PointGrid,
    ghosts: PointGrid,
    vol: Vec<f64>,
    p: Vec<f64>,
    ghost_vol: f64,
}

impl Sampler {
    /// Builds the grids over the current particles of `fluid` and its `ghosts` (as placed at
    /// the last stage; pass `&[]` without solids).
    pub fn new(fluid: &Fluid, ghosts: &[GhostParticle]) -> Self {
        let cfg = fluid.config();
        let p = fluid.particles();
        let s = cfg.support();
        let mut fg = PointGrid::new();
        fg.build(&p.x, &p.y, s);
        let (gx, gy): (Vec<f64>, Vec<f64>) = ghosts.iter().map(|g| (g.x, g.y)).unzip();
        let mut gg = PointGrid::new();
        gg.build(&gx, &gy, s);
        Self {
            kernel: cfg.kernel,
            h: cfg.h,
            dx: cfg.dx,
            fluid: fg,
            ghosts: gg,
            vol: (0..p.len()).map(|i| p.m[i] / p.rho[i]).collect(),
            p: p.rho.iter().map(|&r| cfg.pressure(r)).collect(),
            ghost_vol: cfg.dx * cfg.dx,
        }
    }

    fn pressure_with<K: Kernel>(&self, k: &K, x: f64, y: f64) -> Option<f64> {
        let mut acc = MlsAccumulator::<K, 1>::new(k, x, y);
        self.fluid
            .for_each_within(x, y, k.support(), |j, dx, dy, _| {
                // (dx, dy) = r_j − r*, as the accumulator wants.
                acc.add_offset(dx, dy, self.vol[j], &[self.p[j]]);
            });
        let r = acc.finish(&InterpolationParams::default());
        (r.method != Method::Empty).then_some(r.value[0])
    }

    /// Pressure at `(x, y)` (Pa), or `None` when no fluid is within the kernel support.
    pub fn pressure(&self, x: f64, y: f64) -> Option<f64> {
        with_kernel!(self.kernel, self.h, |k| self.pressure_with(k, x, y))
    }

    fn sums<K: Kernel>(&self, k: &K, x: f64, y: f64) -> (f64, f64) {
        let mut gf = 0.0;
        self.fluid
            .for_each_within(x, y, k.support(), |j, _, _, r2| gf += k.w(r2) * self.vol[j]);
        let mut gs = 0.0;
        self.ghosts
            .for_each_within(x, y, k.support(), |_, _, _, r2| {
                gs += k.w(r2) * self.ghost_vol
            });
        (gf, gs)
    }

    fn elevation_with<K: Kernel>(&self, k: &K, x: f64, y_min: f64, y_max: f64) -> Option<f64> {
        let step = 0.25 * self.dx;
        let n = ((y_max - y_min) / step).ceil().max(1.0) as usize;
        // Excess fluid presence f(y) = Γ_f − ½ (1 − Γ_s); the surface is its highest
        // downward zero crossing, located by linear interpolation between samples.
        let f = |y: f64| {
            let (gf, gs) = self.sums(k, x, y);
            gf - 0.5 * (1.0 - gs).max(0.0)
        };
        let mut prev = f(y_max);
        if prev >= 0.0 {
            return Some(y_max);
        }
        for i in (0..n).rev() {
            let y = y_min + (y_max - y_min) * i as f64 / n as f64;
            let cur = f(y);
            if cur >= 0.0 {
                let y_up = y + (y_max - y_min) / n as f64;
                let s = cur / (cur - prev);
                return Some(y + s * (y_up - y));
            }
            prev = cur;
        }
        None
    }

    /// Free-surface elevation (m) on the vertical line `x` within `[y_min, y_max]`: `y_max`
    /// when the fluid fills the line's top, `None` when there is no fluid on the line.
    pub fn elevation(&self, x: f64, y_min: f64, y_max: f64) -> Option<f64> {
        with_kernel!(self.kernel, self.h, |k| self
            .elevation_with(k, x, y_min, y_max))
    }
}
