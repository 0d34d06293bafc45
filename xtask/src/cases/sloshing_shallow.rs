//! `sloshing_shallow` (CASES.md §E; thesis ch. 10; Bouscasse, Antuono, Colagrossi & Lugni 2013,
//! IJNSNS 14(2), 123–138): shallow water (h = 0.03 L) in a tank of length L = 1 m swayed
//! x(t) = A sin ωt, Series 5 of the paper (A = 2.333 h, ω = 1.231 ω1, ω1 = √(g k1 tanh k1 h),
//! k1 = π/L), against the free-surface elevation measured at CNR-INSEAN by a gauge 0.05 m from
//! the left wall, moving with the tank.
//!
//! Reference: `sloshing_bouscasse_2013_series5_gauge.csv`, digitised from the paper's figure
//! (the values the PySPH project publishes with its example of the case). Its first column is
//! t/T (T = 2π/ω, the sway period), not seconds — the file's header says `t_s`, but its crests
//! come once per unit (8.88, 9.88, 10.87) and the PySPH example plots it against t/T over
//! [8.5, 11]; its second column is η (m) above the still level. The case starts the sway at
//! t = 0 at full speed (the experiment's start is not published), so the 9th to 11th periods
//! are compared, after eight periods of transient.
//!
//! Measured (the gauge of the case file, `gauges[0]`, mounted on the tank, sampled every
//! T/150):
//! - `eta_rms_error_over_depth`: RMS over the reference samples of η_SPH − η_exp (η_SPH
//!   interpolated linearly in time), divided by h. Gate 0.5 at both tiers, set before any run
//!   as a gross-error bound: a flat surface gives 0.91 (the record's own RMS), the record
//!   against itself half a period later 1.22;
//! - `crest_phase_error`: the mean over the three recorded periods k = 8, 9, 10 of
//!   |t_crest,SPH − t_crest,exp| / T, each crest the largest η within [kT, (k + 1)T). Gate 0.05
//!   (a bore celerity 5 % off over the one tank length it runs per period);
//! - `crest_height_rel_error`: the mean of (η_crest,SPH − η_crest,exp)/η_crest,exp (reported);
//! - `particles_inside_walls` (0), the largest |ρ/ρ0 − 1| and speed (reported);
//! - full tier: `convergence_eta_rms_ratio`, the finest resolution's RMS error over the
//!   coarsest's, gated < 1 (CASES.md asks for errors converging with h/Δx).
//!
//! First full-tier run (2026-12-22, h/Δx = 4 / 6 / 10: 286 / 529 / 1021 s on 2 cores, with
//! another run beside them for the first two): RMS error over h 0.235 / 0.236 / 0.248, crest
//! phase 0.005 / 0.016 / 0.018 T; the troughs 5–6 mm below the record at every resolution
//! (the ledger entry).
//!
//! The viscosity is the case file's (water's ν = 10⁻⁶ m²/s, free-slip walls): the thesis tunes
//! ν to the measured damping (§10.3, numbers not in the excerpt); the report states the ν
//! used (`nu`). The scheme is the case file's: RK4 with the Gaussian kernel at CFL 2 and the
//! δ-term's gradient once per step (the speed issue's options, chosen for cost; their figures
//! in docs/PERFORMANCE.md), c0 = 30 m/s (see the case file: spray from the run-up). Quick
//! tier: h/Δx = 4 (about 2 min on 2 cores); full tier: h/Δx ∈ {4, 6, 10} (6: 5 min; 10: 17 min;
//! 15 would take about an hour more and is not run).

use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::reference;
use crate::registry::{Plot, Run, Tier, ValidationCase};
use crate::sim::CaseSim;
use std::f64::consts::PI;
use std::path::Path;

/// The sloshing case.
pub struct SloshingShallow;

/// Samples of the gauge per sway period.
const SAMPLES_PER_PERIOD: usize = 150;

/// The record's periods compared for the crest phase (k: the crest in [kT, (k + 1)T)).
const CREST_PERIODS: [u32; 3] = [8, 9, 10];

/// Gross-error gate on the RMS elevation error over the still depth (see the module doc).
const ETA_RMS_GATE: f64 = 0.5;

/// Gate on the mean crest phase error (fraction of T).
const PHASE_GATE: f64 = 0.05;

/// The sway of a case: the angular frequency ω (rad/s) of `x = A sin ωt` from the case's
/// constants `depth`, `L`, `omega_ratio` (ω/ω1) and gravity `g`: ω1 = √(g k1 tanh(k1 h)),
/// k1 = π/L (linear sloshing, first mode).
pub fn sway_omega(depth: f64, length: f64, omega_ratio: f64, g: f64) -> f64 {
    let k1 = PI / length;
    omega_ratio * (g * k1 * (k1 * depth).tanh()).sqrt()
}

/// The crest `(t, η)` of `curve` within `[t0, t1)`: its largest η (None if no sample).
fn crest(curve: &[(f64, f64)], t0: f64, t1: f64) -> Option<(f64, f64)> {
    curve
        .iter()
        .copied()
        .filter(|(t, e)| *t >= t0 && *t < t1 && e.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
}

/// RMS over the reference samples of the simulated curve minus the reference (both `(t, η)`,
/// the simulated sorted in t); NaN when no reference sample lies inside the simulated range.
fn rms_difference(sim: &[(f64, f64)], reference: &[(f64, f64)]) -> f64 {
    let d: Vec<f64> = reference
        .iter()
        .map(|&(t, e)| reference::interpolate_sorted(sim, t) - e)
        .filter(|v| v.is_finite())
        .collect();
    if d.is_empty() {
        return f64::NAN;
    }
    (d.iter().map(|v| v * v).sum::<f64>() / d.len() as f64).sqrt()
}

impl ValidationCase for SloshingShallow {
    fn id(&self) -> &'static str {
        "sloshing_shallow"
    }

    fn title(&self) -> &'static str {
        "Shallow-water sloshing, h = 0.03 L, sway A = 2.333 h at ω = 1.231 ω1 (Bouscasse et al. \
         2013, Series 5): elevation at the gauge 0.05 m from the left wall against the CNR-INSEAN \
         record over t/T ∈ [8.5, 11] (RMS error and crest phase)."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![4],
            Tier::Full => vec![4, 6, 10],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["eta_rms_error_over_depth", "crest_phase_error"]
    }

    fn run(&self, _tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let mut s = CaseSim::start(self.id(), divisions)?;
        let depth = s.constant("depth", f64::NAN);
        let length = s.constant("L", f64::NAN);
        let ratio = s.constant("omega_ratio", f64::NAN);
        let g = s.constant("g", f64::NAN);
        let rho0 = s.constant("rho0", f64::NAN);
        let nu = s.fluid().config().nu;
        let omega = sway_omega(depth, length, ratio, g);
        let period = 2.0 * PI / omega;
        let exp = reference::sloshing_series5_gauge()?;
        let t_end = s.end_time;
        if t_end < exp[exp.len() - 1].0 * period {
            anyhow::bail!(
                "sloshing_shallow: the case ends at t = {t_end} s, before the record's end \
                 (t/T = {}, T = {period} s)",
                exp[exp.len() - 1].0
            );
        }
        let n = (t_end / period * SAMPLES_PER_PERIOD as f64).ceil() as usize;
        let mut eta: Vec<(f64, f64)> = Vec::with_capacity(n + 1);
        let (mut inside, mut rho_dev, mut speed) = (0usize, 0.0f64, 0.0f64);
        let mut snapshot = Vec::new();
        let mut snapshot_at = f64::NAN;
        // The snapshot at the crest of the middle recorded period as measured.
        let snap_t = crest(&exp, 9.0, 10.0).map_or(f64::NAN, |c| c.0 * period);
        let times = (0..=n).map(|k| t_end * k as f64 / n as f64);
        let sampling = s.sample(times, |s, _, t| {
            let e = s.gauge_elevations().first().copied().unwrap_or(f64::NAN);
            eta.push((t / period, e - depth));
            inside = inside.max(s.particles_inside_walls());
            let d = s.fluid().diagnostics();
            rho_dev = rho_dev
                .max((d.rho_range[1] / rho0 - 1.0).abs())
                .max((d.rho_range[0] / rho0 - 1.0).abs());
            speed = speed.max(d.max_speed);
            if snapshot.is_empty() && t >= snap_t {
                let p = s.fluid().particles();
                snapshot = (0..p.len())
                    .map(|i| [p.x[i], p.y[i], p.u[i].hypot(p.v[i])])
                    .collect();
                snapshot_at = t / period;
            }
            Ok(())
        });
        let rms = rms_difference(&eta, &exp);
        let mut phase = Vec::new();
        let mut height = Vec::new();
        for k in CREST_PERIODS {
            let (a, b) = (k as f64, k as f64 + 1.0);
            if let (Some(cs), Some(ce)) = (crest(&eta, a, b), crest(&exp, a, b)) {
                phase.push((cs.0 - ce.0).abs());
                height.push((cs.1 - ce.1) / ce.1);
            }
        }
        let mean = |v: &[f64]| {
            if v.len() == CREST_PERIODS.len() {
                v.iter().sum::<f64>() / v.len() as f64
            } else {
                f64::NAN
            }
        };
        let mut run = s.run_record(divisions);
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::report("nu", nu, None, "m²/s"),
            Metric::report("eta_rms_error", rms, Some(0.0), "m"),
            Metric::gated(
                "eta_rms_error_over_depth",
                rms / depth,
                Some(0.0),
                Some(ETA_RMS_GATE),
                Bound::Below,
                "",
            ),
            Metric::gated(
                "crest_phase_error",
                mean(&phase),
                Some(0.0),
                Some(PHASE_GATE),
                Bound::Below,
                "T",
            ),
            Metric::report("crest_height_rel_error", mean(&height), Some(0.0), ""),
            Metric::particles_inside_walls(inside),
            Metric::report("density_deviation_max", rho_dev, None, ""),
            Metric::report("max_speed", speed, None, "m/s"),
            Metric::report("snapshot_t_over_period", snapshot_at, None, ""),
        ];
        run.series.insert("eta".into(), eta);
        run.series.insert("eta_exp".into(), exp);
        run.snapshot = snapshot;
        Ok(run)
    }

    fn known_failures(&self) -> &'static [(&'static str, &'static str)] {
        &[(
            "convergence_eta_rms_ratio",
            "full tier, first run (2026-12-22): the RMS error over h is 0.235 / 0.236 / 0.248 at \
             h/Δx = 4 / 6 / 10 (crest phase 0.005 / 0.016 / 0.018 T, crest height −2.7 % / \
             +3.7 % / +6.0 %): the runs agree with each other, not better with the experiment. \
             The fronts and crests follow the record; the troughs lie 5–6 mm (0.2 h) below it \
             at every resolution (−0.017 m against −0.010 m), most of the error. Not the \
             viscosity (2026-12-24, h/Δx = 4, `marea run … --set physics.nu=…`, free-slip \
             walls): ν = 1e-6 / 1e-5 / 5e-5 / 2e-4 m²/s give RMS 0.233 / 0.248 / 0.261 / \
             0.292 h, trough −19.8 / −20.8 / −19.1 / −18.5 mm (record −11.0), crest 57.8 / \
             60.2 / 61.8 / 66.9 mm (record 60.0): more ν raises the crests and barely lifts \
             the trough. With no-slip walls (the case file edited) ν = 1e-6 / 2e-5 / 5e-5 / \
             1e-4 give RMS 0.284 / 0.220 / 0.174 / 0.283 h, trough −22.4 / −18.8 / −16.5 / \
             −13.4 mm, crest 61.2 / 61.1 / 55.9 / 50.4 mm, best near 5e-5 at h/Δx = 4 — but \
             it does not converge: no-slip with ν = 5e-5 gives RMS 0.174 / 0.252 / 0.486 h at \
             h/Δx = 4 / 6 / 10 (the wall layer's loss grows as √(ν/ω) ≈ 4.4 mm is resolved, \
             crest 55.9 / 51.5 / 53.6 mm). So neither ν nor the walls' condition is the fix. \
             Open: the experiment's gauge in the thin film near a wall, the start-up \
             transient, 3D losses of the experiment",
        )]
    }

    fn cross_resolution(&self, tier: Tier, runs: &mut [Run]) {
        if tier != Tier::Full {
            return;
        }
        let ok: Vec<usize> = (0..runs.len())
            .filter(|&i| runs[i].metric("eta_rms_error").is_some_and(f64::is_finite))
            .collect();
        if ok.len() < 2 {
            return;
        }
        let (first, last) = (ok[0], ok[ok.len() - 1]);
        let ratio = runs[last].metric("eta_rms_error").unwrap_or(f64::NAN)
            / runs[first].metric("eta_rms_error").unwrap_or(f64::NAN);
        runs[last].metrics.push(Metric::gated(
            "convergence_eta_rms_ratio",
            ratio,
            None,
            Some(1.0),
            Bound::Below,
            "",
        ));
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut out = Vec::new();
        let mut c = Chart::new(
            "sloshing_shallow (Series 5): elevation at the gauge 0.05 m from the left wall",
            "t / T",
            "η (m)",
        );
        c.legend = Legend::UpperLeft;
        c = c.with_runs(runs, "eta", |n| format!("δ-SPH, h/Δx = {n}"), Style::Line);
        if let Some(e) = runs.first().and_then(|r| r.series.get("eta_exp")) {
            c = c.with(
                "experiment (Bouscasse et al. 2013)",
                e.clone(),
                plot::REFERENCE,
                Style::Points,
            );
        }
        // The recorded window only.
        for s in &mut c.series {
            s.points.retain(|p| (8.4..=11.1).contains(&p.0));
        }
        let file = "sloshing_shallow_gauge.png".to_string();
        plot::draw(&dir.join(&file), &c)?;
        out.push(Plot {
            file,
            caption: "sloshing_shallow: η at the gauge against the CNR-INSEAN record, t/T ∈ \
                      [8.4, 11.1]"
                .into(),
        });
        if let Some(r) = runs.iter().rev().find(|r| !r.snapshot.is_empty()) {
            let file = "sloshing_shallow_snapshot.png".to_string();
            plot::scatter(
                &dir.join(&file),
                &format!(
                    "sloshing_shallow, h/Δx = {}, t/T = {:.2} (crest)",
                    r.divisions,
                    r.metric("snapshot_t_over_period").unwrap_or(f64::NAN)
                ),
                "|u| (m/s)",
                &r.snapshot,
            )?;
            out.push(Plot {
                file,
                caption: format!(
                    "sloshing_shallow: particles coloured by speed at the 10th period's \
                     measured crest (h/Δx = {})",
                    r.divisions
                ),
            });
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_5_period_matches_the_paper() {
        // ω1 = √(g π tanh(0.03 π)) = 1.7018 rad/s, ω = 1.231 ω1 = 2.0949 rad/s, T = 2.9993 s.
        let w = sway_omega(0.03, 1.0, 1.231, 9.81);
        assert!((w - 2.094891).abs() < 1e-5, "{w}");
    }

    #[test]
    fn crest_and_rms_helpers() {
        let c = vec![(0.0, 0.0), (0.5, 2.0), (1.0, 1.0), (1.5, 3.0)];
        assert_eq!(crest(&c, 0.0, 1.0), Some((0.5, 2.0)));
        assert_eq!(crest(&c, 1.0, 2.0), Some((1.5, 3.0)));
        assert_eq!(crest(&c, 2.0, 3.0), None);
        let r = vec![(0.25, 1.0), (1.25, 2.0)];
        // sim at 0.25 = 1, at 1.25 = 2: no difference.
        assert!(rms_difference(&c, &r).abs() < 1e-15);
        let r = vec![(0.25, 0.0), (1.25, 0.0)];
        assert!((rms_difference(&c, &r) - (2.5f64).sqrt()).abs() < 1e-12);
    }
}
