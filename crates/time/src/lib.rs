//! Explicit Runge–Kutta schemes for marea, described once and used by every part of a step.
//!
//! The fluid ([`marea_fluid`'s stepper]), the rigid bodies (`marea_rigid::BodyStepper`), the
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
//! A participant implements [`Staged`] (evaluate the rates of a stage, then advance with
//! its [`StageWeights`]) and [`Tableau::run`] is the stage loop; a coupled system (the fluid
//! and its bodies) is one participant that evaluates its parts in the order of the coupling.
//!
//! [`marea_fluid`'s stepper]: https://docs.rs/marea-fluid

/// An explicit Runge–Kutta scheme with a subdiagonal Butcher matrix.
///
/// Stage k (0-based) is evaluated at `t0 + c[k] Δt` on `y0 + a[k] Δt f_{k−1}` (`a[0] = 0`:
/// the first stage is y0 itself); the step's result is `y0 + Δt Σ b[k] f_k`. The three
/// slices have one entry per stage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tableau {
    /// Name for reports.
    pub name: &'static str,
    /// Stage times as fractions of Δt.
    pub c: &'static [f64],
    /// Subdiagonal of the Butcher matrix: stage k's state is y0 + a[k] Δt f_{k−1}.
    pub a: &'static [f64],
    /// Weights of the stages' rates in the step.
    pub b: &'static [f64],
}

/// Classical fourth-order Runge–Kutta (Kutta 1901), the δ-SPH reference integrator (Antuono
/// et al. 2012, CPC 183; SPEC §3): c = (0, ½, ½, 1), a = (0, ½, ½, 1), b = (1, 2, 2, 1)/6.
pub const RK4: Tableau = Tableau {
    name: "RK4",
    c: &[0.0, 0.5, 0.5, 1.0],
    a: &[0.0, 0.5, 0.5, 1.0],
    b: &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
};

/// What a participant of a step does with the rates of the stage it has just evaluated, as
/// fractions of Δt: add `b` Δt × rates to its running sum, and move its stage state to
/// y0 + `next.a` Δt × rates, the state of the next stage at t0 + `next.c` Δt (`next` is
/// `None` after the last stage: the running sum is then the step's result).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageWeights {
    /// Stage index (0-based).
    pub k: usize,
    /// b_k: weight of this stage's rates in the step.
    pub b: f64,
    /// The next stage, if any.
    pub next: Option<NextStage>,
}

/// The stage after the one just evaluated (see [`StageWeights`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NextStage {
    /// a_{k+1}: fraction of Δt from y0 to its state along the rates just evaluated.
    pub a: f64,
    /// c_{k+1}: its time as a fraction of Δt.
    pub c: f64,
}

/// One participant of an explicit step — or several coupled ones (a fluid and the bodies its
/// load drives): [`Tableau::run`] calls `evaluate` then `advance` for every stage in order.
///
/// Explicit coupling (SPEC §6; thesis §4.4) is the order inside `evaluate`: each part's rates
/// at stage k depend only on the stage-k states of all parts (the fluid's on the bodies'
/// poses, a body's on the fluid's load), so a coupled system evaluates its parts in sequence
/// and then advances them all with the same weights.
pub trait Staged {
    /// Why a stage failed (the step is then abandoned: a participant keeps its y0 until the
    /// step's end commits it).
    type Error;
    /// Evaluates the rates of stage `k` at time `t` (s) on the current stage state.
    fn evaluate(&mut self, k: usize, t: f64) -> Result<(), Self::Error>;
    /// Uses the rates just evaluated: see [`StageWeights`].
    fn advance(&mut self, w: StageWeights) -> Result<(), Self::Error>;
}

impl Tableau {
    /// Number of stages.
    pub const fn stages(&self) -> usize {
        self.b.len()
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
        k + 1 == self.stages()
    }

    /// The weights of stage `k` ([`StageWeights`]).
    pub fn weights(&self, k: usize) -> StageWeights {
        StageWeights {
            k,
            b: self.b[k],
            next: (!self.is_last(k)).then(|| NextStage {
                a: self.a[k + 1],
                c: self.c[k + 1],
            }),
        }
    }

    /// The stage loop of one step of `dt` (s) from `t0`: for k = 0 … S−1,
    /// `p.evaluate(k, t0 + c_k dt)` then `p.advance(weights(k))`. Stops at the first error.
    ///
    /// ```
    /// use marea_time::{RK4, StageWeights, Staged};
    /// // dy/dt = y from y0 = 1 over one step of 0.1: the RK4 polynomial of e^0.1.
    /// struct Exp { dt: f64, y0: f64, y: f64, f: f64, sum: f64 }
    /// impl Staged for Exp {
    ///     type Error = ();
    ///     fn evaluate(&mut self, _k: usize, _t: f64) -> Result<(), ()> {
    ///         self.f = self.y;
    ///         Ok(())
    ///     }
    ///     fn advance(&mut self, w: StageWeights) -> Result<(), ()> {
    ///         if w.k == 0 { self.sum = self.y0; }
    ///         self.sum += w.b * self.dt * self.f;
    ///         self.y = match w.next { Some(n) => self.y0 + n.a * self.dt * self.f, None => self.sum };
    ///         Ok(())
    ///     }
    /// }
    /// let mut e = Exp { dt: 0.1, y0: 1.0, y: 1.0, f: 0.0, sum: 0.0 };
    /// RK4.run(0.0, 0.1, &mut e).unwrap();
    /// assert!((e.y - 0.1f64.exp()).abs() < 1e-7);
    /// ```
    pub fn run<P: Staged + ?Sized>(&self, t0: f64, dt: f64, p: &mut P) -> Result<(), P::Error> {
        for k in 0..self.stages() {
            p.evaluate(k, t0 + self.c[k] * dt)?;
            p.advance(self.weights(k))?;
        }
        Ok(())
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
        assert_eq!((c.len(), a.len(), b.len()), (4, 4, 4));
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

    /// The stage loop with y' = λ y: one step of `tab` is the scheme's stability polynomial;
    /// over [0, 1] the error falls with the scheme's order. A second integrator is a new
    /// constant (here Heun's second-order method, c = a = (0, 1), b = (½, ½)): the loop and
    /// the participant are unchanged.
    #[test]
    fn the_stage_loop_integrates_with_the_order_of_its_tableau() {
        const HEUN: Tableau = Tableau {
            name: "Heun",
            c: &[0.0, 1.0],
            a: &[0.0, 1.0],
            b: &[0.5, 0.5],
        };
        struct Decay {
            dt: f64,
            y0: f64,
            y: f64,
            f: f64,
            sum: f64,
            evaluations: usize,
        }
        impl Staged for Decay {
            type Error = ();
            fn evaluate(&mut self, _k: usize, _t: f64) -> Result<(), ()> {
                self.f = -2.0 * self.y;
                self.evaluations += 1;
                Ok(())
            }
            fn advance(&mut self, w: StageWeights) -> Result<(), ()> {
                if w.k == 0 {
                    self.sum = self.y0;
                }
                self.sum += w.b * self.dt * self.f;
                self.y = match w.next {
                    Some(n) => self.y0 + n.a * self.dt * self.f,
                    None => self.sum,
                };
                Ok(())
            }
        }
        let error = |tab: &Tableau, n: usize| {
            let dt = 1.0 / n as f64;
            let mut d = Decay {
                dt,
                y0: 1.0,
                y: 1.0,
                f: 0.0,
                sum: 0.0,
                evaluations: 0,
            };
            for s in 0..n {
                tab.run(s as f64 * dt, dt, &mut d).unwrap();
                d.y0 = d.y;
            }
            assert_eq!(d.evaluations, n * tab.stages());
            (d.y - (-2.0f64).exp()).abs()
        };
        for (tab, order) in [(&RK4, 4.0), (&HEUN, 2.0)] {
            let ratio = error(tab, 20) / error(tab, 40);
            let measured = ratio.log2();
            assert!(
                (measured - order).abs() < 0.15,
                "{}: order {measured}",
                tab.name
            );
        }
    }
}
