//! SPH smoothing kernels for marea (2D).
//!
//! Each kernel gives the value `W(r, h)` and its gradient written as a scalar `F` with
//! `∇_i W_ij = F(r_ij) (r_i − r_j)` (SPEC §2), so that the hot pair loops never take a square
//! root for the Gaussian and never branch on the direction.
//!
//! * [`Gaussian`] — the renormalised Gaussian of δ-SPH (support 3h), Antuono et al. 2010
//!   (CPC 181) §2; `W = C (exp(−q²) − exp(−9))`, `C = 1 / (π h² (1 − 10 e⁻⁹))`.
//! * [`WendlandC2`] — Wendland (1995) C2 in 2D, `W = 7/(4π h²) (1 − q/2)⁴ (2q + 1)`, support 2h.
//!
//! Both implement [`Kernel`]; [`KernelKind`] is a small enum used by case files to choose one.
//!
//! ```
//! use marea_kernels::{Gaussian, Kernel};
//! let k = Gaussian::new(0.0133);
//! assert!((k.support() - 3.0 * 0.0133).abs() < 1e-15);
//! assert_eq!(k.w(k.support() * k.support() * 1.0001), 0.0);
//! ```

use std::f64::consts::PI;

/// Table steps per unit of `s` in [`ExpTable`].
const EXP_STEPS: f64 = 64.0;
/// Entries of [`ExpTable`]: `s ∈ [0, 9]` and one spare.
const EXP_LEN: usize = 9 * 64 + 2;

/// `exp(−s)` on `0 ≤ s ≤ 9` (the Gaussian's support, `s = q²`) from a table of
/// `exp(−k/64)` times a degree-6 polynomial of `exp(−r)`, `|r| ≤ 1/128` (Taylor remainder
/// < 2e-18), to a few ulp (tested against `f64::exp`). `std`'s `exp` was a third of the
/// pair-loop time.
#[derive(Debug)]
pub struct ExpTable([f64; EXP_LEN]);

impl ExpTable {
    /// The shared table (built once).
    pub fn get() -> &'static ExpTable {
        static TABLE: std::sync::OnceLock<ExpTable> = std::sync::OnceLock::new();
        TABLE.get_or_init(|| {
            let mut t = [0.0; EXP_LEN];
            for (k, v) in t.iter_mut().enumerate() {
                *v = (-(k as f64) / EXP_STEPS).exp();
            }
            ExpTable(t)
        })
    }

    /// `exp(−s)` for `0 ≤ s ≤ 9` only (callers never pass other values: the kernels test
    /// the support first; the index is kept inside the table, but the result outside this
    /// range is not `exp(−s)`).
    #[inline(always)]
    pub fn exp_neg(&self, s: f64) -> f64 {
        // k = round(64 s) by the 1.5·2⁵² trick (round to nearest, no float→int conversion
        // check); r = s − k/64 ∈ [−1/128, 1/128].
        const MAGIC: f64 = 6_755_399_441_055_744.0;
        let t = s * EXP_STEPS + MAGIC;
        let k = (t.to_bits() as u32 as usize).min(EXP_LEN - 1);
        let r = s - (t - MAGIC) * (1.0 / EXP_STEPS);
        // Estrin's scheme for 1 − r + r²/2 − r³/6 + r⁴/24 − r⁵/120 + r⁶/720
        // (|r| ≤ 1/128: remainder < 2e-18).
        let r2 = r * r;
        let a = 1.0 - r;
        let b = 0.5 - r * (1.0 / 6.0);
        let c = 1.0 / 24.0 - r * (1.0 / 120.0);
        let p = a + r2 * (b + r2 * (c + r2 * (1.0 / 720.0)));
        self.0[k] * p
    }
}

/// A 2D smoothing kernel with compact support.
///
/// All functions take the squared distance `r² = |r_i − r_j|²` (m²), because that is what the
/// pair loops have at hand.
pub trait Kernel: Copy + Send + Sync {
    /// Smoothing length h (m).
    fn h(&self) -> f64;
    /// Support radius (m): `W = 0` for `r ≥ support()`.
    fn support(&self) -> f64;
    /// Kernel value `W(r, h)` (m⁻²) from `r²`; 0 outside the support.
    fn w(&self, r2: f64) -> f64;
    /// Gradient factor `F` (m⁻⁴) with `∇_i W_ij = F(r) (r_i − r_j)`; 0 outside the support.
    /// `F ≤ 0` for both kernels (W decreases with r).
    fn f(&self, r2: f64) -> f64;
    /// The same `F` as [`Kernel::f`] (to a few ulp), written without branches or table
    /// look-ups so that a pair loop over several neighbours at once compiles to SIMD
    /// instructions; 0 outside the support (a select, not a branch). Default: [`Kernel::f`].
    #[inline(always)]
    fn f_lane(&self, r2: f64) -> f64 {
        self.f(r2)
    }
}

/// `exp(−s)` for `0 ≤ s ≤ 9` by Cody–Waite reduction `s = n ln2 + r`, `|r| ≤ ln2/2`, and the
/// degree-13 Taylor polynomial of `exp(−r)` (remainder < 5e-18), scaled by `2⁻ⁿ` built from
/// the exponent bits: branch-free and without look-ups, so that it vectorises. Arguments above
/// 9 are clamped to 9 (callers mask them out: outside the Gaussian's support).
#[inline(always)]
pub fn exp_neg_poly(s: f64) -> f64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5·2⁵²: x + MAGIC rounds x to an integer
    const LN2_HI: f64 = 0.693_147_180_369_123_8; // ln 2 split so that n·LN2_HI is exact
    const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
    let s = s.clamp(0.0, 9.0);
    let t = s * std::f64::consts::LOG2_E + MAGIC;
    let n = t - MAGIC; // round(s / ln2), 0..=13
    let r = (s - n * LN2_HI) - n * LN2_LO;
    // exp(−r) = Σ (−r)^k / k!, k ≤ 13, by Estrin's scheme (a dependency chain of 4 fused
    // multiply–adds instead of Horner's 13).
    const C: [f64; 14] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
        1.0 / 39916800.0,
        1.0 / 479001600.0,
        1.0 / 6227020800.0,
    ];
    let x = -r;
    let x2 = x * x;
    let x4 = x2 * x2;
    let x8 = x4 * x4;
    let p = |k: usize| C[k] + C[k + 1] * x;
    let q0 = p(0) + p(2) * x2;
    let q1 = p(4) + p(6) * x2;
    let q2 = p(8) + p(10) * x2;
    let q3 = p(12);
    let p = (q0 + q1 * x4) + (q2 + q3 * x4) * x8;
    // 2⁻ⁿ: the integer n sits in the low mantissa bits of t.
    let ni = t.to_bits().wrapping_sub(MAGIC.to_bits());
    let scale = f64::from_bits(1023u64.wrapping_sub(ni) << 52);
    p * scale
}

/// Renormalised Gaussian kernel, support radius 3h (Antuono et al. 2010, CPC 181, §2).
///
/// `W(r,h) = C (exp(−q²) − exp(−9))` for `q = r/h ≤ 3`, with
/// `C = 1 / (π h² (1 − 10 e⁻⁹))` so that `∫W dA = 1` over the disc of radius 3h.
/// `∇W = −(2C/h²) exp(−q²) r`, so `F = −(2C/h²) exp(−r²/h²)`.
#[derive(Clone, Copy, Debug)]
pub struct Gaussian {
    exp: &'static ExpTable,
    h: f64,
    inv_h2: f64,
    c: f64,
    /// −2C/h², the gradient factor's prefactor.
    fcoef: f64,
    shift: f64,
    support2: f64,
}

impl Gaussian {
    /// A Gaussian kernel of smoothing length `h` (m).
    ///
    /// # Panics
    /// If `h` is not finite and positive.
    pub fn new(h: f64) -> Self {
        assert!(
            h.is_finite() && h > 0.0,
            "smoothing length must be > 0, got {h}"
        );
        let e9 = (-9.0f64).exp();
        let c = 1.0 / (PI * h * h * (1.0 - 10.0 * e9));
        Self {
            exp: ExpTable::get(),
            h,
            inv_h2: 1.0 / (h * h),
            c,
            fcoef: -2.0 * c / (h * h),
            shift: e9,
            support2: 9.0 * h * h,
        }
    }
}

impl Kernel for Gaussian {
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn support(&self) -> f64 {
        3.0 * self.h
    }
    #[inline(always)]
    fn w(&self, r2: f64) -> f64 {
        if r2 >= self.support2 {
            0.0
        } else {
            self.c * (self.exp.exp_neg(r2 * self.inv_h2) - self.shift)
        }
    }
    #[inline(always)]
    fn f(&self, r2: f64) -> f64 {
        if r2 >= self.support2 {
            0.0
        } else {
            self.fcoef * self.exp.exp_neg(r2 * self.inv_h2)
        }
    }
    #[inline(always)]
    fn f_lane(&self, r2: f64) -> f64 {
        let f = self.fcoef * exp_neg_poly(r2 * self.inv_h2);
        if r2 < self.support2 { f } else { 0.0 }
    }
}

/// Wendland C2 kernel in 2D, support radius 2h (Wendland 1995; Dehnen & Aly 2012, table 1).
///
/// `W = α (1 − q/2)⁴ (2q + 1)`, `α = 7/(4π h²)`, `q = r/h ≤ 2`;
/// `dW/dr = −5α q (1 − q/2)³ / h`, so `F = −5α (1 − q/2)³ / h²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WendlandC2 {
    h: f64,
    inv_h: f64,
    alpha: f64,
    support2: f64,
}

impl WendlandC2 {
    /// A Wendland C2 kernel of smoothing length `h` (m).
    ///
    /// # Panics
    /// If `h` is not finite and positive.
    pub fn new(h: f64) -> Self {
        assert!(
            h.is_finite() && h > 0.0,
            "smoothing length must be > 0, got {h}"
        );
        Self {
            h,
            inv_h: 1.0 / h,
            alpha: 7.0 / (4.0 * PI * h * h),
            support2: 4.0 * h * h,
        }
    }
}

impl Kernel for WendlandC2 {
    #[inline(always)]
    fn h(&self) -> f64 {
        self.h
    }
    #[inline(always)]
    fn support(&self) -> f64 {
        2.0 * self.h
    }
    #[inline(always)]
    fn w(&self, r2: f64) -> f64 {
        if r2 >= self.support2 {
            return 0.0;
        }
        let q = r2.sqrt() * self.inv_h;
        let a = 1.0 - 0.5 * q;
        let a2 = a * a;
        self.alpha * a2 * a2 * (2.0 * q + 1.0)
    }
    #[inline(always)]
    fn f(&self, r2: f64) -> f64 {
        if r2 >= self.support2 {
            return 0.0;
        }
        let q = r2.sqrt() * self.inv_h;
        let a = 1.0 - 0.5 * q;
        -5.0 * self.alpha * a * a * a * self.inv_h * self.inv_h
    }
    #[inline(always)]
    fn f_lane(&self, r2: f64) -> f64 {
        let q = r2.sqrt() * self.inv_h;
        let a = 1.0 - 0.5 * q;
        let f = -5.0 * self.alpha * a * a * a * self.inv_h * self.inv_h;
        if r2 < self.support2 { f } else { 0.0 }
    }
}

/// Runs `$body` with `$k` bound to a reference to the kernel of kind `$kind` and smoothing
/// length `$h`, monomorphised per kernel: the one dispatch from a [`KernelKind`] to the
/// generic code of every crate (a new kernel is one more arm here).
///
/// ```
/// use marea_kernels::{Kernel, KernelKind, with_kernel};
/// let support = with_kernel!(KernelKind::WendlandC2, 0.01, |k| k.support());
/// assert!((support - 0.02).abs() < 1e-15);
/// ```
#[macro_export]
macro_rules! with_kernel {
    ($kind:expr, $h:expr, |$k:ident| $body:expr) => {
        match $kind {
            $crate::KernelKind::Gaussian => {
                let $k = &$crate::Gaussian::new($h);
                $body
            }
            $crate::KernelKind::WendlandC2 => {
                let $k = &$crate::WendlandC2::new($h);
                $body
            }
        }
    };
}

/// The kernels a case can choose, with their customary h/Δx.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum KernelKind {
    /// [`Gaussian`], support 3h, usually h/Δx = 1.33 (≈ 50 neighbours).
    Gaussian,
    /// [`WendlandC2`], support 2h, usually h/Δx = 2.
    WendlandC2,
}

impl KernelKind {
    /// Support radius in units of h (3 for the Gaussian, 2 for Wendland C2).
    pub fn support_over_h(self) -> f64 {
        match self {
            KernelKind::Gaussian => 3.0,
            KernelKind::WendlandC2 => 2.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Lattice sums around a node at `(ox, oy)` (an offset of the lattice of spacing `dx`).
    fn lattice_sums<K: Kernel>(k: &K, dx: f64, ox: f64, oy: f64) -> (f64, [f64; 4], [f64; 2]) {
        let n = (k.support() / dx).ceil() as i64 + 2;
        let v = dx * dx;
        let mut w = 0.0;
        let mut m = [0.0; 4];
        let mut g = [0.0; 2];
        for a in -n..=n {
            for b in -n..=n {
                // r_j − r_i
                let rx = a as f64 * dx + ox;
                let ry = b as f64 * dx + oy;
                let r2 = rx * rx + ry * ry;
                w += k.w(r2) * v;
                // ∇_i W_ij = F (r_i − r_j) = −F (r_j − r_i)
                let f = k.f(r2);
                let (gx, gy) = (-f * rx, -f * ry);
                m[0] += rx * gx * v;
                m[1] += rx * gy * v;
                m[2] += ry * gx * v;
                m[3] += ry * gy * v;
                g[0] += gx * v;
                g[1] += gy * v;
            }
        }
        (w, m, g)
    }

    fn check_moments<K: Kernel>(k: K, dx: f64, tol: f64) {
        for (ox, oy) in [(0.0, 0.0), (0.31 * dx, 0.17 * dx), (0.5 * dx, 0.5 * dx)] {
            let (w, m, g) = lattice_sums(&k, dx, ox, oy);
            assert!((w - 1.0).abs() < tol, "Σ W V = {w}");
            assert!((m[0] - 1.0).abs() < tol, "M_xx = {}", m[0]);
            assert!((m[3] - 1.0).abs() < tol, "M_yy = {}", m[3]);
            assert!(
                m[1].abs() < tol && m[2].abs() < tol,
                "M_xy = {}, {}",
                m[1],
                m[2]
            );
            // A full symmetric lattice around a node gives a zero gradient sum.
            if ox == 0.0 && oy == 0.0 {
                assert!(g[0].abs() < 1e-12 / dx && g[1].abs() < 1e-12 / dx);
            }
        }
    }

    #[test]
    fn exp_poly_matches_std() {
        let mut worst: f64 = 0.0;
        for k in 0..=90_000 {
            let s = k as f64 * 1e-4;
            let (a, b) = (exp_neg_poly(s), (-s).exp());
            worst = worst.max(((a - b) / b).abs());
        }
        assert!(worst < 1e-15, "worst relative error {worst:e}");
        assert_eq!(exp_neg_poly(0.0), 1.0);
    }

    #[test]
    fn lane_gradient_equals_branchy_gradient() {
        let g = Gaussian::new(0.013);
        let w = WendlandC2::new(0.02);
        for k in 0..=2000 {
            let gk = |r2: f64| (g.f_lane(r2), g.f(r2));
            let wk = |r2: f64| (w.f_lane(r2), w.f(r2));
            for (kern, sup) in [(&gk as &dyn Fn(f64) -> (f64, f64), 0.039), (&wk, 0.04)] {
                let r2 = (k as f64 / 1800.0 * sup).powi(2);
                let (a, b) = kern(r2);
                assert!((a - b).abs() <= 1e-14 * b.abs(), "r2 = {r2}: {a} vs {b}");
            }
        }
        // Outside the support both are exactly 0.
        assert_eq!(g.f_lane(0.04 * 0.04), 0.0);
        assert_eq!(w.f_lane(0.05 * 0.05), 0.0);
    }

    #[test]
    fn exp_table_matches_std() {
        let t = ExpTable::get();
        let mut s = 0.0;
        while s <= 9.0 {
            let (a, b) = (t.exp_neg(s), (-s).exp());
            assert!(
                (a - b).abs() <= 4.0 * f64::EPSILON * b,
                "s = {s}: {a} vs {b}"
            );
            s += 1.37e-5;
        }
        assert_eq!(t.exp_neg(0.0), 1.0);
    }

    #[test]
    fn gaussian_normalisation_analytic() {
        // ∫_0^{3h} C (e^{−r²/h²} − e^{−9}) 2πr dr = C π h² (1 − 10 e^{−9}) = 1.
        let h = 0.7;
        let k = Gaussian::new(h);
        let n = 200_000;
        let dr = k.support() / n as f64;
        let mut s = 0.0;
        for i in 0..n {
            let r = (i as f64 + 0.5) * dr;
            s += k.w(r * r) * 2.0 * PI * r * dr;
        }
        assert!((s - 1.0).abs() < 1e-9, "∫W = {s}");
        assert_eq!(k.w(9.0 * h * h), 0.0);
        assert!(k.w(9.0 * h * h * 0.999_999).abs() < 1e-9);
    }

    #[test]
    fn wendland_normalisation_analytic() {
        let h = 0.7;
        let k = WendlandC2::new(h);
        let n = 200_000;
        let dr = k.support() / n as f64;
        let mut s = 0.0;
        for i in 0..n {
            let r = (i as f64 + 0.5) * dr;
            s += k.w(r * r) * 2.0 * PI * r * dr;
        }
        assert!((s - 1.0).abs() < 1e-9, "∫W = {s}");
    }

    #[test]
    fn gaussian_lattice_moments() {
        // ∇W of the truncated Gaussian jumps by 2C e⁻⁹/h² · r at q = 3, so the lattice
        // quadrature of ∫ r ⊗ ∇W = I is first order in Δx/h: ~1e-3 at h/Δx = 1.33, and it
        // improves with h/Δx.
        check_moments(Gaussian::new(1.33 * 0.01), 0.01, 2e-3);
        check_moments(Gaussian::new(3.0 * 0.01), 0.01, 4e-4);
    }

    #[test]
    fn wendland_lattice_moments() {
        // Wendland C2 is only C2 at its support edge: the lattice quadrature is coarser.
        check_moments(WendlandC2::new(2.0 * 0.01), 0.01, 2e-3);
    }

    #[test]
    fn gradient_is_derivative_of_value() {
        // F(r) r = dW/dr: compare with a central difference.
        fn check<K: Kernel>(k: K) {
            let hh = k.h();
            for q in [0.1, 0.5, 1.0, 1.5, 1.9] {
                let r = q * hh;
                let e = 1e-6 * hh;
                let dwdr = (k.w((r + e) * (r + e)) - k.w((r - e) * (r - e))) / (2.0 * e);
                let fr = k.f(r * r) * r;
                assert!(
                    (dwdr - fr).abs() < 1e-6 * fr.abs().max(1.0 / (hh * hh * hh)),
                    "q={q}: dW/dr={dwdr}, F r={fr}"
                );
            }
        }
        check(Gaussian::new(0.3));
        check(WendlandC2::new(0.3));
    }

    proptest::proptest! {
        /// W and F depend on |r| only, so the pair gradient is antisymmetric:
        /// ∇_i W_ij = −∇_j W_ji, and F ≤ 0, W ≥ 0 everywhere.
        #[test]
        fn symmetry_and_sign(h in 0.01f64..2.0, rx in -7.0f64..7.0, ry in -7.0f64..7.0) {
            let g = Gaussian::new(h);
            let wc = WendlandC2::new(h);
            let (rx, ry) = (rx * h, ry * h);
            let r2 = rx * rx + ry * ry;
            let r2m = (-rx) * (-rx) + (-ry) * (-ry);
            proptest::prop_assert_eq!(g.w(r2), g.w(r2m));
            proptest::prop_assert_eq!(g.f(r2) * rx, -(g.f(r2m) * -rx));
            proptest::prop_assert!(g.w(r2) >= 0.0 && g.f(r2) <= 0.0);
            proptest::prop_assert!(wc.w(r2) >= 0.0 && wc.f(r2) <= 0.0);
            if r2.sqrt() >= 3.0 * h { proptest::prop_assert_eq!(g.w(r2), 0.0); }
            if r2.sqrt() >= 2.0 * h { proptest::prop_assert_eq!(wc.f(r2), 0.0); }
        }
    }
}
