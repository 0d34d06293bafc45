//! `elliptic_patch`: a free circular patch stretched by u = −A x, v = A y into an ellipse
//! (Monaghan 1994; Antuono et al. 2010; CASES.md §A).
//!
//! The analytic solution keeps the velocity linear; the semi-axes a (along x) and b (along y)
//! and the strain rate A obey
//! ȧ = −A a, ḃ = A b, Ȧ = A² (a² − b²)/(a² + b²), with a(0) = b(0) = R, A(0) = A0, and the
//! centre pressure is p_c = ρ0 a² (A² − Ȧ)/2.
//!
//! Scheme options: one full-tier variant per option of [`crate::schemes::OPTIONS`]
//! (`elliptic_patch_step_start`, …, [`VARIANTS`]), the same metrics and gates; this case
//! draws `elliptic_patch_speed.png`, the error of b against wall time by scheme.

use crate::measure;
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::registry::{Plot, Run, Tier, ValidationCase};
use crate::schemes::{self, DEFAULT, Scheme, SchemeCase, Variant};
use crate::sim::{CaseSim, sample_times};
use std::path::Path;
use std::sync::LazyLock;

/// The elliptic-patch case (the thesis scheme of the case file).
pub struct EllipticPatch;

/// The case under each scheme option, full tier only (registered before [`EllipticPatch`]).
pub static VARIANTS: LazyLock<Vec<Variant>> = LazyLock::new(|| schemes::variants(&EllipticPatch));

/// End time of the comparison (s) and number of sample intervals.
const T_END: f64 = 0.008;
const SAMPLES: usize = 40;
/// Particles within this fraction of R of the centroid give the centre pressure.
const CENTRE_RADIUS: f64 = 0.1;
/// RK4 step of the reference ODE (s): A0 dt = 1e-4, so the RK4 truncation error (~ (A0 dt)⁴)
/// is at round-off level, far below any SPH error.
const ODE_STEP: f64 = 1e-6;

/// Gate on the relative error of the semi-axis b at T_END.
///
/// * full: CASES.md's target, < 0.5 % at R/Δx = 100; the other resolutions are reported.
/// * quick (R/Δx = 25), set before any run: b is measured from the mass-weighted second
///   moment, exact for the affine analytic map, so its error is the deviation of the SPH flow
///   from linearity. That deviation is driven by the free-surface pressure layer, whose
///   thickness is the kernel support ≈ 4 Δx; with the error taken to scale like Δx from the
///   0.5 % target at 100, it would be 2 % at 25 — the gate.
fn b_gate(tier: Tier, divisions: u32) -> Option<f64> {
    match tier {
        Tier::Quick => Some(0.02),
        Tier::Full => (divisions == 100).then_some(0.005),
    }
}

/// One point of the analytic solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ellipse {
    /// Time (s).
    pub t: f64,
    /// Semi-axis along x (m).
    pub a: f64,
    /// Semi-axis along y (m).
    pub b: f64,
    /// Strain rate A (1/s).
    pub strain: f64,
    /// Its rate Ȧ (1/s²).
    pub strain_rate: f64,
}

impl Ellipse {
    /// Centre pressure ρ0 a² (A² − Ȧ)/2 (Pa).
    pub fn centre_pressure(&self, rho0: f64) -> f64 {
        0.5 * rho0 * self.a * self.a * (self.strain * self.strain - self.strain_rate)
    }
}

fn rhs(s: [f64; 3]) -> [f64; 3] {
    let [a, b, k] = s;
    [-k * a, k * b, k * k * (a * a - b * b) / (a * a + b * b)]
}

/// The analytic solution at the ascending `times`, by RK4 with steps of at most `max_step`
/// landing exactly on each time.
pub fn solve(r: f64, a0: f64, times: &[f64], max_step: f64) -> Vec<Ellipse> {
    let mut s = [r, r, a0];
    let mut t = 0.0;
    let mut out = Vec::with_capacity(times.len());
    for &target in times {
        while t < target {
            let n = ((target - t) / max_step).ceil().max(1.0);
            let h = (target - t) / n;
            let k1 = rhs(s);
            let k2 = rhs(std::array::from_fn(|i| s[i] + 0.5 * h * k1[i]));
            let k3 = rhs(std::array::from_fn(|i| s[i] + 0.5 * h * k2[i]));
            let k4 = rhs(std::array::from_fn(|i| s[i] + h * k3[i]));
            s = std::array::from_fn(|i| {
                s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
            t = if n <= 1.0 { target } else { t + h };
        }
        out.push(Ellipse {
            t: target,
            a: s[0],
            b: s[1],
            strain: s[2],
            strain_rate: rhs(s)[2],
        });
    }
    out
}

impl ValidationCase for EllipticPatch {
    fn id(&self) -> &'static str {
        "elliptic_patch"
    }

    fn title(&self) -> &'static str {
        "Free elliptic patch, R = 1 m, A0 = 100 1/s: semi-axis b at t = 0.008 s from the \
         mass-weighted second moment b = R √(⟨y²⟩/⟨y²⟩₀) (and the extent max|y| + Δx/2) and the \
         centre pressure (mean over r < 0.1 R) against the analytic ODE."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![25],
            Tier::Full => vec![25, 50, 100],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["b_rel_error", "centre_pressure_rel_error"]
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        schemes::run(self, self.id(), &DEFAULT, tier, divisions)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        schemes::plots_with_speed(self, runs, dir)
    }
}

impl SchemeCase for EllipticPatch {
    fn run_scheme(
        &self,
        id: &'static str,
        scheme: &'static Scheme,
        tier: Tier,
        divisions: u32,
    ) -> anyhow::Result<Run> {
        let mut s = CaseSim::start_with(self.id(), divisions, scheme.sets)?.named(id);
        let r = s.constant("R", 1.0);
        let a0 = s.constant("A0", 100.0);
        let rho0 = s.fluid().config().rho0;
        let times = sample_times(T_END, SAMPLES);
        let exact = solve(r, a0, &times, ODE_STEP);
        let (mut xx0, mut yy0) = (f64::NAN, f64::NAN);
        let (mut a_m, mut b_m, mut ext, mut pc) = (vec![], vec![], vec![], vec![]);
        let sampling = s.sample(times.iter().copied(), |s, _, t| {
            let f = s.fluid();
            let p = f.particles();
            let (xx, yy) = measure::second_moments(p);
            if t == 0.0 {
                (xx0, yy0) = (xx, yy);
            }
            let c = measure::centroid(p);
            let mut extent: f64 = 0.0;
            let (mut psum, mut pn) = (0.0, 0usize);
            for i in 0..p.len() {
                let (dx, dy) = (p.x[i] - c[0], p.y[i] - c[1]);
                extent = extent.max(dy.abs());
                if (dx * dx + dy * dy).sqrt() < CENTRE_RADIUS * r {
                    psum += f.config().pressure(p.rho[i]);
                    pn += 1;
                }
            }
            a_m.push((t, r * (xx / xx0).sqrt()));
            b_m.push((t, r * (yy / yy0).sqrt()));
            ext.push((t, extent + 0.5 * s.dx));
            pc.push((t, if pn > 0 { psum / pn as f64 } else { f64::NAN }));
            Ok(())
        });
        let last = exact.last().expect("samples");
        let at_end = |c: &[(f64, f64)]| c.last().map_or(f64::NAN, |p| p.1);
        let (b, b_ext, p_c) = (at_end(&b_m), at_end(&ext), at_end(&pc));
        let p_ref = last.centre_pressure(rho0);
        let mut run = s.run_record(divisions);
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::report("b", b, Some(last.b), "m"),
            Metric::gated(
                "b_rel_error",
                ((b - last.b) / last.b).abs(),
                None,
                b_gate(tier, divisions),
                Bound::Below,
                "",
            ),
            Metric::report("b_extent", b_ext, Some(last.b), "m"),
            Metric::report(
                "b_extent_rel_error",
                ((b_ext - last.b) / last.b).abs(),
                None,
                "",
            ),
            Metric::report("a", at_end(&a_m), Some(last.a), "m"),
            Metric::report("centre_pressure", p_c, Some(p_ref), "Pa"),
            Metric::report(
                "centre_pressure_rel_error",
                ((p_c - p_ref) / p_ref).abs(),
                None,
                "",
            ),
        ];
        run.series.insert("a".into(), a_m);
        run.series.insert("b".into(), b_m);
        run.series.insert("b_extent".into(), ext);
        run.series.insert("centre_pressure".into(), pc);
        // Dense reference curves for the plots.
        let dense = solve(r, a0, &sample_times(T_END, 400), ODE_STEP);
        run.series
            .insert("a_ref".into(), dense.iter().map(|e| (e.t, e.a)).collect());
        run.series
            .insert("b_ref".into(), dense.iter().map(|e| (e.t, e.b)).collect());
        run.series.insert(
            "centre_pressure_ref".into(),
            dense
                .iter()
                .map(|e| (e.t, e.centre_pressure(rho0)))
                .collect(),
        );
        Ok(run)
    }

    fn plots_as(&self, id: &str, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let Some(first) = runs.first() else {
            return Ok(vec![]);
        };
        let ref_a = first.series.get("a_ref").cloned().unwrap_or_default();
        let ref_b = first.series.get("b_ref").cloned().unwrap_or_default();
        let mut c = Chart::new(&format!("{id}: semi-axes"), "t (s)", "semi-axis (m)")
            .with("ODE b(t)", ref_b, plot::REFERENCE, Style::Line)
            .with(
                "ODE a(t)",
                ref_a,
                plot::RGBColor(110, 110, 110),
                Style::Line,
            );
        c.legend = Legend::UpperLeft;
        for (k, r) in runs.iter().enumerate() {
            for key in ["b", "a"] {
                if let Some(s) = r.series.get(key) {
                    // One legend entry per resolution: a and b share the colour.
                    let label = if key == "b" {
                        format!("b and a from the moments, R/Δx = {}", r.divisions)
                    } else {
                        String::new()
                    };
                    c = c.with(&label, s.clone(), plot::palette(k), Style::Points);
                }
            }
        }
        let axes = format!("{id}_axes.png");
        plot::draw(&dir.join(&axes), &c)?;

        let mut c = Chart::new(
            &format!("{id}: centre pressure"),
            "t (s)",
            "p at the centre (Pa)",
        );
        if let Some(s) = first.series.get("centre_pressure_ref") {
            c = c.with(
                "analytic ρ0 a²(A² − Ȧ)/2",
                s.clone(),
                plot::REFERENCE,
                Style::Line,
            );
        }
        c = c.with_runs(
            runs,
            "centre_pressure",
            |n| format!("mean p, r < 0.1 R, R/Δx = {n}"),
            Style::LinePoints,
        );
        let pressure = format!("{id}_pressure.png");
        plot::draw(&dir.join(&pressure), &c)?;
        Ok(vec![
            Plot {
                file: axes,
                caption: format!("{id}: a(t), b(t) from the second moments against the ODE"),
            },
            Plot {
                file: pressure,
                caption: format!("{id}: centre pressure against the analytic p_c(t)"),
            },
        ])
    }

    fn speed_metric(&self) -> (&'static str, &'static str) {
        (
            "b_rel_error",
            "error of the semi-axis b at t = 0.008 s (relative)",
        )
    }

    fn scheme_known_failures(&self, scheme: &Scheme) -> &'static [(&'static str, &'static str)] {
        if scheme.sets.contains(&("numerics.kernel", "WendlandC2")) {
            WENDLAND_B
        } else {
            &[]
        }
    }
}

/// The Wendland variants miss the target on b (their first full-tier run).
const WENDLAND_B: &[(&str, &str)] = &[(
    "b_rel_error",
    "with Wendland C2 at h/Δx = 1.5 the error of b at t = 0.008 s is 0.514 % at R/Δx = 25, \
     0.535 % at 50 and 0.528 % at 100 (5.2772e-3; the same to four digits with the gradient \
     once per step; 0.515 % and 0.535 % at 25 and 50 with both at CFL 2, 100 not run), above the 0.5 % target at 100, against 0.184 / 0.217 / 0.225 % with the \
     default Gaussian h/Δx = 1.33 (and with StepStart, CFL 2, CFL 2 + StepStart). The error \
     does not fall with Δx for any scheme (observed order −0.02 with Wendland, −0.14 with the \
     Gaussian), so it is not a kernel truncation error that refinement removes; it is 2.3 to \
     2.8 times the Gaussian's at every resolution: cause open",
)];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ode_conserves_area() {
        let times = sample_times(T_END, 40);
        for e in solve(1.0, 100.0, &times, ODE_STEP) {
            assert!((e.a * e.b - 1.0).abs() < 1e-10, "{e:?}");
        }
    }

    #[test]
    fn ode_short_time_growth_is_exponential() {
        // Ȧ(0) = 0 and Ä(0) = −2 A0³, so b = R exp(A0 t − A0³ t³/3 + O(t⁵)).
        let (r, a0, t) = (1.0, 100.0, 1e-4);
        let e = solve(r, a0, &[t], 1e-8)[0];
        assert!((e.b / (r * (a0 * t).exp()) - 1.0).abs() < 1e-6, "{e:?}");
        let pred = r * (a0 * t - a0.powi(3) * t.powi(3) / 3.0).exp();
        assert!((e.b / pred - 1.0).abs() < 1e-9, "{e:?}");
        assert!((e.strain / (a0 - a0.powi(3) * t * t) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn ode_centre_pressure_starts_at_the_initial_field() {
        let e = solve(1.0, 100.0, &[0.0], ODE_STEP)[0];
        assert_eq!(e.strain_rate, 0.0);
        // p0 = ρ0 A0² R²/2 at r = 0.
        assert!((e.centre_pressure(1000.0) - 0.5 * 1000.0 * 1e4).abs() < 1e-6);
        // The patch stretches along y and A decreases.
        let late = solve(1.0, 100.0, &[T_END], ODE_STEP)[0];
        assert!(late.b > 1.5 && late.a < 1.0 && late.strain < 100.0 && late.strain_rate < 0.0);
    }

    #[test]
    fn ode_step_size_is_converged() {
        let a = solve(1.0, 100.0, &[T_END], ODE_STEP)[0];
        let b = solve(1.0, 100.0, &[T_END], ODE_STEP / 4.0)[0];
        let (db, ds) = ((a.b - b.b).abs(), (a.strain - b.strain).abs());
        assert!(db < 1e-11 * a.b && ds < 1e-11 * a.strain, "{db:e} {ds:e}");
    }
}
