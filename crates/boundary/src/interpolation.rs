//! Interpolation of the fluid fields at a mirror node r* (SPEC §4, item 1; Marrone et al. 2011,
//! CMAME 200, §2.4; Colagrossi & Landrini 2003, JCP 191, §3; Liu & Liu 2006, MLS).
//!
//! For a node r* and the fluid particles j around it (position r_j, volume V_j, field values
//! f_j), with W_j = W(r* − r_j) and the linear basis p_j = [1, (x_j − x*)/h, (y_j − y*)/h]:
//!
//! - the **Shepard sum** Γ* = Σ_j W_j V_j, the measure of fluid presence (≈ 1 in the bulk,
//!   ≈ 1/2 at a flat free surface);
//! - the **un-normalised sum** S(f) = Σ_j W_j V_j f_j, which falls to zero with the fluid
//!   (thesis §4.3.1);
//! - the **first-order MLS** value: solve A β = b with A = Σ_j W_j V_j p_j p_jᵀ and
//!   b = Σ_j W_j V_j p_j f_j; the value at r* is β₀. It reproduces linear fields exactly,
//!   also where half of the support is empty (a node next to a wall or a free surface);
//! - the **Shepard value** S(f)/Γ*, exact for constants, used when A is ill-conditioned.
//!
//! The basis is scaled by 1/h so that A is dimensionless up to the factor Γ* and the
//! conditioning criterion does not depend on the resolution.
//!
//! # Criteria ([`InterpolationParams`])
//!
//! - **Empty** (`Γ* < min_gamma`, default 10⁻³, or no neighbour): no fluid in the support; all
//!   values are 0 and [`Method::Empty`] is reported. The ghost is then inactive (SPEC §4,
//!   item 5: "ghosts with no fluid within the support (Γ* ≈ 0) are inactive").
//! - **MLS** when `det A / Γ*³ ≥ min_det_ratio` (default 10⁻³), otherwise **Shepard**.
//!   det A / Γ*³ = det(A/Γ*) is invariant under a uniform change of the weights and of h,
//!   and it is the product of the eigenvalues of the normalised moment matrix (whose (0,0)
//!   entry is 1): it vanishes for one or two neighbours (rank ≤ 2) and for collinear
//!   neighbours (the two first moments are dependent), and is ≈ σ⁴ in the bulk, with
//!   σ² = Σ W V q_x² / Γ* the kernel's second moment in units of h² (1/2 for the Gaussian,
//!   so ≈ 0.25 in the bulk; ≈ 0.07 at a flat free surface or wall, ≈ 0.02 in a 90° corner,
//!   as measured on a lattice at h/Δx = 1.33 in `tests/interpolation.rs`).
//!   The threshold 10⁻³ keeps MLS wherever the support is a half-plane or a right-angle
//!   quadrant, and switches to Shepard well before the adjugate solve amplifies round-off
//!   (the solve divides by det A, never by anything below `min_det_ratio · Γ*³`). A case
//!   may raise it for the ghosts (`numerics.mirror_fit_min_det`, via
//!   [`crate::Walls::set_fit_min_det`]): thin films in corners need 3 · 10⁻³
//!   (docs/DESIGN_NOTES.md, "The conditioning threshold of the mirror nodes' MLS fit").
//!
//! # Bounded fits
//!
//! With [`InterpolationParams::bounded`] each MLS value β₀ is kept within [lo − m R,
//! hi + m R], lo and hi the smallest and largest value of its field among the neighbours in
//! the support, R = hi − lo and m = [`BOUND_MARGIN`] = ½: the local-extremum bound of Barth &
//! Jespersen's limiter (1989, AIAA 89-0366) applied to the fit's value, widened so that the
//! fit may still extrapolate to the boundary of the fluid. β₀ = Σ_j ψ_j f_j with Σ_j ψ_j = 1,
//! so a fit whose weights have Λ = Σ_j |ψ_j| ≤ 2 cannot leave that interval; on a lattice
//! (Gaussian, h/Δx = 1.33) Λ is 1.77 at a node on a flat edge of the fluid and 2.00 at the
//! vertex of a right-angle corner, 2.8 half a spacing outside a flat edge and 3–5 one to two
//! spacings beyond a film two particles thick. Smooth data are left alone (a linear field
//! sampled over a support extends over a range several times what an extrapolation by a
//! spacing adds); what is cut is the case of a mirror node beside a film one or two
//! particles thick or a spray particle on a wall: det A / Γ*³ passes the threshold while the
//! fit's slope across the film is the particles' disorder, and the fit carries it a spacing
//! or more beyond them into the ghosts' pressure and velocity (docs/DESIGN_NOTES.md,
//! "Bounded mirror-node fits"). The gradients are the fit's, unchanged. An option of the
//! walls' mirror nodes (`numerics.mirror_fit_bounded`, default off); probes and the open
//! sections use the plain fit.

use marea_kernels::Kernel;

/// How far a bounded fit may go beyond its neighbours' values, as a fraction m of their range
/// (see the module docs, "Bounded fits"): β₀ ∈ [lo − m (hi − lo), hi + m (hi − lo)]. ½ is
/// the interval of the weights' Σ|ψ_j| ≤ 2, which a node on the fluid's edge or at a
/// right-angle corner's vertex meets.
pub const BOUND_MARGIN: f64 = 0.5;

/// Which interpolation gave the values (see the module docs, "Criteria").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// First-order MLS (linear basis).
    Mls,
    /// Zeroth order: S(f)/Γ*.
    Shepard,
    /// No fluid in the support (Γ* below `min_gamma`): every value is 0.
    #[default]
    Empty,
}

/// Thresholds of the interpolation (see the module docs, "Criteria").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterpolationParams {
    /// Below this Shepard sum Γ* the support counts as empty ([`Method::Empty`]). Default 10⁻³.
    pub min_gamma: f64,
    /// MLS is used when det A / Γ*³ is at least this, Shepard otherwise. Default 10⁻³.
    pub min_det_ratio: f64,
    /// Whether each MLS value is kept within the range of its field among the neighbours,
    /// widened by [`BOUND_MARGIN`] of it on each side (see the module docs, "Bounded fits").
    /// Default `false`: the plain fit.
    pub bounded: bool,
}

impl Default for InterpolationParams {
    fn default() -> Self {
        Self {
            min_gamma: 1e-3,
            min_det_ratio: 1e-3,
            bounded: false,
        }
    }
}

/// The result of an interpolation of N fields at a node r*.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interpolated<const N: usize> {
    /// Γ* = Σ_j W(r* − r_j) V_j (dimensionless).
    pub gamma: f64,
    /// The interpolated values: MLS β₀ or Shepard S(f)/Γ* (per [`Interpolated::method`]);
    /// zeros for [`Method::Empty`].
    pub value: [f64; N],
    /// The un-normalised sums S(f) = Σ_j W_j V_j f_j (always computed).
    pub unnormalised: [f64; N],
    /// The MLS gradients (∂f/∂x, ∂f/∂y) at r* (units of f per m): the linear coefficients of
    /// the first-order fit, β₁/h and β₂/h; zeros for Shepard and Empty.
    pub gradient: [[f64; 2]; N],
    /// Which interpolation gave `value`.
    pub method: Method,
    /// det A / Γ*³, the conditioning measure (0 when empty).
    pub det_ratio: f64,
    /// Number of neighbours that contributed (inside the support).
    pub count: usize,
}

/// Accumulates the moment sums of the MLS system at a node r*, one fluid neighbour at a time
/// (gather-style, no allocation). Feed it with [`MlsAccumulator::add`] (positions) or
/// [`MlsAccumulator::add_offset`] (precomputed offsets, e.g. periodic images), then call
/// [`MlsAccumulator::finish`].
///
/// ```
/// use marea_boundary::interpolation::{InterpolationParams, Method, MlsAccumulator};
/// use marea_kernels::Gaussian;
/// let dx = 0.01;
/// let k = Gaussian::new(1.33 * dx);
/// let mut acc = MlsAccumulator::<_, 1>::new(&k, 0.0, 0.0);
/// for i in -6..6 {
///     for j in -6..0 {
///         let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
///         acc.add(x, y, dx * dx, &[2.0 + 3.0 * x - 5.0 * y]);
///     }
/// }
/// let r = acc.finish(&InterpolationParams::default());
/// assert_eq!(r.method, Method::Mls);
/// assert!((r.value[0] - 2.0).abs() < 1e-12);
/// assert!((r.gradient[0][0] - 3.0).abs() < 1e-9 && (r.gradient[0][1] + 5.0).abs() < 1e-9);
/// assert!((r.gamma - 0.5).abs() < 1e-2);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct MlsAccumulator<'k, K: Kernel, const N: usize> {
    kernel: &'k K,
    x: f64,
    y: f64,
    inv_h: f64,
    /// Upper triangle of A: [a00, a01, a02, a11, a12, a22].
    a: [f64; 6],
    /// b for each field: [Σ w f, Σ w q_x f, Σ w q_y f].
    b: [[f64; 3]; N],
    /// Smallest and largest value of each field among the neighbours added.
    lo: [f64; N],
    hi: [f64; N],
    /// Whether `lo` and `hi` are kept (see [`MlsAccumulator::tracking_range`]).
    track: bool,
    count: usize,
}

impl<'k, K: Kernel, const N: usize> MlsAccumulator<'k, K, N> {
    /// An empty accumulator for the node (x*, y*) (m).
    #[inline]
    pub fn new(kernel: &'k K, x: f64, y: f64) -> Self {
        Self {
            kernel,
            x,
            y,
            inv_h: 1.0 / kernel.h(),
            a: [0.0; 6],
            b: [[0.0; 3]; N],
            lo: [f64::INFINITY; N],
            hi: [f64::NEG_INFINITY; N],
            track: true,
            count: 0,
        }
    }

    /// The node r* (m).
    pub fn node(&self) -> (f64, f64) {
        (self.x, self.y)
    }

    /// The kernel's support radius (m): the caller's search radius.
    pub fn support(&self) -> f64 {
        self.kernel.support()
    }

    /// Whether the accumulator keeps each field's range among its neighbours, which a
    /// bounded fit needs ([`InterpolationParams::bounded`]; on by default). A caller that
    /// never bounds its fits may turn it off to save the comparisons; `finish` then leaves
    /// the values unbounded whatever `params.bounded` says.
    #[inline]
    pub fn tracking_range(mut self, on: bool) -> Self {
        self.track = on;
        self
    }

    /// Adds a fluid particle at (x_j, y_j) (m) of volume V_j (m²) with field values `f`.
    /// Particles outside the support contribute nothing.
    #[inline]
    pub fn add(&mut self, xj: f64, yj: f64, volume: f64, f: &[f64; N]) {
        self.add_offset(xj - self.x, yj - self.y, volume, f);
    }

    /// As [`MlsAccumulator::add`] with the offset (dx, dy) = r_j − r* (m) given.
    #[inline]
    pub fn add_offset(&mut self, dx: f64, dy: f64, volume: f64, f: &[f64; N]) {
        let r2 = dx * dx + dy * dy;
        let w = self.kernel.w(r2);
        if w <= 0.0 {
            return;
        }
        let w = w * volume;
        let (qx, qy) = (dx * self.inv_h, dy * self.inv_h);
        let (wx, wy) = (w * qx, w * qy);
        self.a[0] += w;
        self.a[1] += wx;
        self.a[2] += wy;
        self.a[3] += wx * qx;
        self.a[4] += wx * qy;
        self.a[5] += wy * qy;
        for (b, &fj) in self.b.iter_mut().zip(f) {
            b[0] += w * fj;
            b[1] += wx * fj;
            b[2] += wy * fj;
        }
        if self.track {
            for ((lo, hi), &fj) in self.lo.iter_mut().zip(self.hi.iter_mut()).zip(f) {
                *lo = lo.min(fj);
                *hi = hi.max(fj);
            }
        }
        self.count += 1;
    }

    /// Solves the moment system and returns the values (see the module docs for the
    /// criteria). Cost: one 3×3 adjugate, O(N).
    #[inline]
    pub fn finish(&self, params: &InterpolationParams) -> Interpolated<N> {
        let gamma = self.a[0];
        let mut out = Interpolated {
            gamma,
            value: [0.0; N],
            unnormalised: [0.0; N],
            gradient: [[0.0; 2]; N],
            method: Method::Empty,
            det_ratio: 0.0,
            count: self.count,
        };
        for (u, b) in out.unnormalised.iter_mut().zip(&self.b) {
            *u = b[0];
        }
        if self.count == 0 || gamma.is_nan() || gamma < params.min_gamma {
            return out;
        }
        let [a00, a01, a02, a11, a12, a22] = self.a;
        // First row of adj(A) (A symmetric).
        let c0 = a11 * a22 - a12 * a12;
        let c1 = a02 * a12 - a01 * a22;
        let c2 = a01 * a12 - a02 * a11;
        let det = a00 * c0 + a01 * c1 + a02 * c2;
        out.det_ratio = det / (gamma * gamma * gamma);
        if out.det_ratio >= params.min_det_ratio {
            out.method = Method::Mls;
            let inv = 1.0 / det;
            // The other rows of adj(A) for the linear coefficients.
            let d11 = a00 * a22 - a02 * a02;
            let d12 = a01 * a02 - a00 * a12;
            let d22 = a00 * a11 - a01 * a01;
            let inv_h = self.inv_h;
            for ((v, gr), b) in out
                .value
                .iter_mut()
                .zip(out.gradient.iter_mut())
                .zip(&self.b)
            {
                *v = (c0 * b[0] + c1 * b[1] + c2 * b[2]) * inv;
                gr[0] = (c1 * b[0] + d11 * b[1] + d12 * b[2]) * inv * inv_h;
                gr[1] = (c2 * b[0] + d12 * b[1] + d22 * b[2]) * inv * inv_h;
            }
            if params.bounded && self.track {
                for ((v, lo), hi) in out.value.iter_mut().zip(&self.lo).zip(&self.hi) {
                    let w = BOUND_MARGIN * (hi - lo);
                    *v = v.clamp(*lo - w, *hi + w);
                }
            }
        } else {
            out.method = Method::Shepard;
            let inv = 1.0 / gamma;
            for (v, b) in out.value.iter_mut().zip(&self.b) {
                *v = b[0] * inv;
            }
        }
        out
    }
}

/// Interpolates at (x*, y*) from an iterator of fluid neighbours `(x_j, y_j, V_j, f_j)`
/// (positions in m, volumes in m²). Neighbours outside the support are ignored, so the
/// iterator may yield a superset. See the module docs.
pub fn interpolate<K: Kernel, const N: usize, I>(
    kernel: &K,
    x: f64,
    y: f64,
    neighbours: I,
    params: &InterpolationParams,
) -> Interpolated<N>
where
    I: IntoIterator<Item = (f64, f64, f64, [f64; N])>,
{
    let mut acc = MlsAccumulator::new(kernel, x, y);
    for (xj, yj, vj, f) in neighbours {
        acc.add(xj, yj, vj, &f);
    }
    acc.finish(params)
}

/// Interpolates at (x*, y*) from fluid particles held in structure-of-arrays form
/// (`x`, `y`, `volume`, and the N fields `fields[k][j]`), searching the neighbours with a
/// [`crate::search::PointGrid`] built over the same `x`, `y` (any cell size). No allocation.
pub fn interpolate_with_grid<K: Kernel, const N: usize>(
    kernel: &K,
    x: f64,
    y: f64,
    grid: &crate::search::PointGrid,
    volume: &[f64],
    fields: [&[f64]; N],
    params: &InterpolationParams,
) -> Interpolated<N> {
    let mut acc = MlsAccumulator::new(kernel, x, y);
    grid.for_each_within(x, y, kernel.support(), |j, dx, dy, _| {
        let f: [f64; N] = std::array::from_fn(|k| fields[k][j]);
        acc.add_offset(dx, dy, volume[j], &f);
    });
    acc.finish(params)
}
