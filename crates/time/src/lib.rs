//! Explicit Runge–Kutta schemes for marea, described once and used by every part of a step.
//!
//! The fluid ([`marea_fluid`'s stepper]), the rigid bodies (`marea_rigid::Rk4Stepper`), the
//! solid loads and the energy integrals all take the stages of one [`Tableau`]: stage `k` is
//! evaluated at `t0 + c_k Δt` on the state `y_k = y0 + a_k Δt f_{k−1}`, and the step ends at
//! `y0 + Δt Σ_k b_k f_k`. Any quantity integrated "with the weights of the state" (the
//! impulse a solid receives, the work of each power of SPEC §7) uses the same `b_k`, so that
//! its discrete balance closes to the integrator's order.
//!
//! Only schemes whose Butcher matrix has nothing but its subdiagonal fit this description
//! (each stage starts from y0 plus a multiple of the previous stage's rate); they need two
//! registers per field, y0 and the running sum. Classical RK4 (Kutta 1901) is one; a second
//! integrator of this family is a new constant here, not an edit in every crate.
//!
//! ```
//! use marea_time::RK4;
//! // dy/dt = y from y0 = 1 over one step of 0.1: the RK4 polynomial of e^0.1.
//! let (dt, y0) = (0.1, 1.0);
//! let mut sum = y0;
//! let mut f_prev = 0.0;
//! for k in 0..RK4.stages() {
//!     let y = y0 + RK4.a(k) * dt * f_prev;
//!     let f = y;
//!     sum += RK4.b(k) * dt * f;
//!     f_prev = f;
//! }
//! assert!((sum - 0.1f64.exp()).abs() < 1e-7);
//! ```
//!
//! [`marea_fluid`'s stepper]: https://docs.rs/marea-fluid

/// An explicit Runge–Kutta scheme with a subdiagonal Butcher matrix, `S` stages.
///
/// Stage k (0-based) is evaluated at `t0 + c[k] Δt` on `y0 + a[k] Δt f_{k−1}` (`a[0] = 0`:
/// the first stage is y0 itself); the step's result is `y0 + Δt Σ b[k] f_k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tableau<const S: usize> {
    /// Name for reports.
    pub name: &'static str,
    /// Stage times as fractions of Δt.
    pub c: [f64; S],
    /// Subdiagonal of the Butcher matrix: stage k's state is y0 + a[k] Δt f_{k−1}.
    pub a: [f64; S],
    /// Weights of the stages' rates in the step.
    pub b: [f64; S],
}

/// Classical fourth-order Runge–Kutta (Kutta 1901), the δ-SPH reference integrator (Antuono
/// et al. 2012, CPC 183; SPEC §3): c = (0, ½, ½, 1), a = (0, ½, ½, 1), b = (1, 2, 2, 1)/6.
pub const RK4: Tableau<4> = Tableau {
    name: "RK4",
    c: [0.0, 0.5, 0.5, 1.0],
    a: [0.0, 0.5, 0.5, 1.0],
    b: [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
};

impl<const S: usize> Tableau<S> {
    /// Number of stages.
    pub const fn stages(&self) -> usize {
        S
    }

    /// Time of stage `k` as a fraction of Δt.
    #[inline]
    pub fn c(&self, k: usize) -> f64 {
        self.c[k]
    }

    /// Fraction of Δt from y0 to stage `k`'s state along the previous stage's rate.
    #[inline]
    pub fn a(&self, k: usize) -> f64 {
        self.a[k]
    }

    /// Weight of stage `k`'s rate in the step.
    #[inline]
    pub fn b(&self, k: usize) -> f64 {
        self.b[k]
    }

    /// Whether `k` is the last stage (the step's result is complete after it).
    #[inline]
    pub fn is_last(&self, k: usize) -> bool {
        k + 1 == S
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order conditions of a four-stage fourth-order scheme with subdiagonal A
    /// (Butcher 2008, §232): Σb = 1, Σ b c = 1/2, Σ b c² = 1/3, Σ b a c = 1/6 (with
    /// a_{k,k−1} c_{k−1}), Σ b c³ = 1/4, Σ b c a c = 1/8, Σ b a c² = 1/12, Σ b a a c = 1/24;
    /// and c_k = a_k (row sums of A).
    #[test]
    fn rk4_satisfies_the_fourth_order_conditions() {
        let t = RK4;
        let (c, a, b) = (t.c, t.a, t.b);
        let s = |f: &dyn Fn(usize) -> f64| (0..4).map(f).sum::<f64>();
        let ac = |k: usize| if k == 0 { 0.0 } else { a[k] * c[k - 1] };
        let ac2 = |k: usize| {
            if k == 0 {
                0.0
            } else {
                a[k] * c[k - 1] * c[k - 1]
            }
        };
        let aac = |k: usize| if k == 0 { 0.0 } else { a[k] * ac(k - 1) };
        let close = |x: f64, y: f64| (x - y).abs() < 1e-15;
        assert!(close(s(&|k| b[k]), 1.0));
        assert!(close(s(&|k| b[k] * c[k]), 0.5));
        assert!(close(s(&|k| b[k] * c[k] * c[k]), 1.0 / 3.0));
        assert!(close(s(&|k| b[k] * ac(k)), 1.0 / 6.0));
        assert!(close(s(&|k| b[k] * c[k].powi(3)), 0.25));
        assert!(close(s(&|k| b[k] * c[k] * ac(k)), 0.125));
        assert!(close(s(&|k| b[k] * ac2(k)), 1.0 / 12.0));
        assert!(close(s(&|k| b[k] * aac(k)), 1.0 / 24.0));
        for k in 0..4 {
            assert_eq!(c[k], a[k]);
        }
        assert!(t.is_last(3) && !t.is_last(2));
    }
}
