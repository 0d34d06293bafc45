//! `taylor_green`: decaying Taylor–Green vortices in a periodic square (CASES.md §A).
//!
//! u = −U e^{bt} cos 2πx sin 2πy, v = U e^{bt} sin 2πx cos 2πy, b = −8π²ν/L² (= −8π²/Re with
//! U = L = 1), so E_K ∝ e^{2bt}.
//!
//! Scheme options: one full-tier variant per option of [`crate::schemes::OPTIONS`]
//! (`taylor_green_step_start`, …, [`VARIANTS`]), the same metrics and gates; this case draws
//! `taylor_green_speed.png`, the decay-rate error against wall time by scheme.

use crate::fit;
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::registry::{Plot, Run, Tier, ValidationCase};
use crate::schemes::{self, DEFAULT, Scheme, SchemeCase, Variant};
use crate::sim::{CaseSim, sample_times};
use std::f64::consts::PI;
use std::path::Path;
use std::sync::LazyLock;

/// The Taylor–Green case (the thesis scheme of the case file).
pub struct TaylorGreen;

/// The case under each scheme option, full tier only (registered before [`TaylorGreen`]).
pub static VARIANTS: LazyLock<Vec<Variant>> = LazyLock::new(|| schemes::variants(&TaylorGreen));

/// The decay rate is fitted over t ∈ [0, T_END] (s) on SAMPLES + 1 samples.
const T_END: f64 = 1.0;
const SAMPLES: usize = 50;

/// Gate on the relative error of the E_K decay rate.
///
/// * full: CASES.md's target, < 2 % at L/Δx = 100; the other resolutions are reported.
/// * quick (L/Δx = 32), set before any run from the expected error sources: the kernel
///   smoothing of the viscous Laplacian is O((kh)²) with k = 2π/L, h = 1.33 Δx, i.e.
///   (2π·1.33/32)²/4 ≈ 1.7 % at 32; the weak compressibility (Mach ≈ 0.1) adds O(1 %), the
///   lattice/δ-term noise a few per cent more. 10 % bounds their sum with margin while still
///   catching a wrong viscous operator (a factor-2 error in K or μ gives ≥ 50 %).
fn decay_gate(tier: Tier, divisions: u32) -> Option<f64> {
    match tier {
        Tier::Quick => Some(0.10),
        Tier::Full => (divisions == 100).then_some(0.02),
    }
}

/// The analytic velocity at (x, y) and time t for amplitude U, period L and rate b.
pub fn velocity(x: f64, y: f64, t: f64, u0: f64, l: f64, b: f64) -> (f64, f64) {
    let k = 2.0 * PI / l;
    let a = u0 * (b * t).exp();
    (
        -a * (k * x).cos() * (k * y).sin(),
        a * (k * x).sin() * (k * y).cos(),
    )
}

impl ValidationCase for TaylorGreen {
    fn id(&self) -> &'static str {
        "taylor_green"
    }

    fn title(&self) -> &'static str {
        "Taylor–Green vortices, periodic L = 1, U = 1, Re = 100: E_K decay rate over t ∈ [0, 1] \
         against the analytic 2b = −16π²/Re, and the L2 velocity error at t = 1."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![32],
            Tier::Full => vec![25, 50, 100],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["decay_rate_rel_error", "velocity_l2_error"]
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        schemes::run(self, self.id(), &DEFAULT, tier, divisions)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        schemes::plots_with_speed(self, runs, dir)
    }
}

impl SchemeCase for TaylorGreen {
    fn run_scheme(
        &self,
        id: &'static str,
        scheme: &'static Scheme,
        tier: Tier,
        divisions: u32,
    ) -> anyhow::Result<Run> {
        let mut s = CaseSim::start_with(self.id(), divisions, scheme.sets)?.named(id);
        let cfg = s.fluid().config().clone();
        let l = cfg.periodic.x.map(|(lo, hi)| hi - lo).unwrap_or(1.0);
        let u0 = s.constant("U", 1.0);
        let b = -8.0 * PI * PI * cfg.nu / (l * l);
        let times = sample_times(T_END, SAMPLES);
        let mut ek = Vec::with_capacity(times.len());
        let sampling = s.sample(times.iter().copied(), |s, _, _| {
            ek.push(s.fluid().diagnostics().kinetic);
            Ok(())
        });
        // The times sampled (all of them unless the run stopped).
        let sampled = &times[..ek.len()];
        let rate = fit::exponential_rate(sampled, &ek).unwrap_or(f64::NAN);
        let rel = ((rate - 2.0 * b) / (2.0 * b)).abs();
        // L2 velocity error at T_END against the analytic field at the particle positions,
        // relative to the analytic RMS speed (both mass-weighted).
        let p = s.fluid().particles();
        let (mut e2, mut a2) = (0.0, 0.0);
        for i in 0..p.len() {
            let (ua, va) = velocity(p.x[i], p.y[i], T_END, u0, l, b);
            e2 += p.m[i] * ((p.u[i] - ua).powi(2) + (p.v[i] - va).powi(2));
            a2 += p.m[i] * (ua * ua + va * va);
        }
        let l2 = (e2 / a2).sqrt();
        let mut run = s.run_record(divisions);
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::report("decay_rate", rate, Some(2.0 * b), "1/s"),
            Metric::gated(
                "decay_rate_rel_error",
                rel,
                None,
                decay_gate(tier, divisions),
                Bound::Below,
                "",
            ),
            Metric::report("velocity_l2_error", l2, None, ""),
        ];
        let ek0 = ek.first().copied().unwrap_or(f64::NAN);
        run.series.insert(
            "ek_ratio".into(),
            sampled
                .iter()
                .zip(&ek)
                .map(|(t, e)| (*t, e / ek0))
                .collect(),
        );
        run.series.insert(
            "ek_ratio_ref".into(),
            times.iter().map(|t| (*t, (2.0 * b * t).exp())).collect(),
        );
        Ok(run)
    }

    fn plots_as(&self, id: &str, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut c = Chart::new(
            &format!("{id}: kinetic energy decay"),
            "t (s)",
            "E_K / E_K(0)",
        );
        c.log_y = true;
        c.legend = Legend::UpperRight;
        if let Some(r) = runs.first().and_then(|r| r.series.get("ek_ratio_ref")) {
            c = c.with("analytic e^(2bt)", r.clone(), plot::REFERENCE, Style::Line);
        }
        c = c.with_runs(
            runs,
            "ek_ratio",
            |n| format!("δ-SPH, L/Δx = {n}"),
            Style::Points,
        );
        let file = format!("{id}_kinetic_energy.png");
        plot::draw(&dir.join(&file), &c)?;
        Ok(vec![Plot {
            file,
            caption: format!("{id}: E_K/E_K(0) against the analytic e^(2bt) (log axis)"),
        }])
    }

    fn speed_metric(&self) -> (&'static str, &'static str) {
        ("decay_rate_rel_error", "E_K decay-rate error (relative)")
    }

    fn scheme_known_failures(&self, scheme: &Scheme) -> &'static [(&'static str, &'static str)] {
        if scheme == &schemes::CFL3_STEP_START {
            CFL3_DECAY
        } else {
            &[]
        }
    }
}

/// RK4 at CFL 3 misses the decay-rate gate at L/Δx = 100 (first full-tier run of the
/// variant, 2026-12-21).
const CFL3_DECAY: &[(&str, &str)] = &[(
    "decay_rate_rel_error",
    "at CFL 3 with the gradient once per step the E_K decay rate is 2.30 % off at L/Δx = 100 \
     (gate 2 %), against 0.56 % at CFL 2 with the gradient once per step (3.4 % / 7.8 % at 25 / \
     50, against 2.0 % / 3.3 %): the larger step costs accuracy here, not on the dam-break \
     front or the elliptic patch. Cause not measured; RK4 damps the modes near its stability \
     limit strongly (|R(iθ)| = 0.51 at θ = 2.5 against 0.80 at 1.9), the likely source of \
     the extra decay.",
)];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analytic_field_is_divergence_free_and_decays() {
        let (u0, l, b) = (1.0, 1.0, -8.0 * PI * PI / 100.0);
        let (x, y, t, e) = (0.3, 0.7, 0.4, 1e-6);
        let du =
            (velocity(x + e, y, t, u0, l, b).0 - velocity(x - e, y, t, u0, l, b).0) / (2.0 * e);
        let dv =
            (velocity(x, y + e, t, u0, l, b).1 - velocity(x, y - e, t, u0, l, b).1) / (2.0 * e);
        assert!((du + dv).abs() < 1e-8);
        let r = velocity(x, y, 1.0, u0, l, b).0 / velocity(x, y, 0.0, u0, l, b).0;
        assert!((r - b.exp()).abs() < 1e-14);
    }
}
