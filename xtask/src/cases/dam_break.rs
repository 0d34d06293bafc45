//! `dam_break` and `dam_break_re1000`: a water column H high and 2H wide released in a tank
//! 5.366H long, pressure on the downstream wall at 0.2H (probe P1) against Buchner 2002
//! (CASES.md §B; Colagrossi & Landrini 2003).
//!
//! The two variants of CASES.md are two registered cases sharing this code and the case
//! file `cases/dam_break.ron`: `dam_break` is the file as it is (inviscid, ν = 0), and
//! `dam_break_re1000` sets `physics.nu = 1.455e-3` (Re = √(gH) H/ν = 1000). Separate cases
//! keep their wall times, convergence orders and error-against-cost plots apart.
//!
//! Sampling: every Δ(t √(g/H)) = 0.01, p/(ρ0 g H) at P1. The probe returns NaN while no fluid
//! is near it (before the front arrives, or in a dry spell): such a sample counts as p = 0
//! (a dry wall), and their number after the impact is reported. Metrics, each the same
//! definition for the simulation and the experiment:
//!
//! * impact time: the first time p/(ρ0 g H) > 0.1 after the earliest time the front can reach
//!   the wall, `T_min = (L/H − 2)/2` (L = 5.366H the tank length from the left wall to P1's
//!   wall, 2H the column width, 2√(gH) Ritter's dry-bed front speed, an upper bound). Before
//!   T_min the wall is dry: the experimental trace there is sensor noise of up to ±0.16 ρ0 g H
//!   (it first exceeds 0.1 at T = 0.55), which the plain rule would take for the impact. The
//!   bound was added after the first quick run showed that; the simulation's pressure is
//!   exactly 0 (dry probe) until its impact, so the bound changes only the experiment's time;
//! * first peak: max of p over [impact, impact + 1] (each from its own impact time);
//! * plateau: time average of p over t √(g/H) ∈ [3.5, 5.5] (trapezoid on the curve sorted by
//!   time: the digitised experimental trace is not monotone in time and unevenly sampled);
//! * pressure noise (reported): RMS over the samples from the impact on of p minus its
//!   centred moving average of width 0.2 (21 samples);
//! * particles inside the walls: the maximum over all samples (gate 0).
//!
//! A run that stops (NaN, density limit) keeps what it sampled, with `completed = 0`.

use crate::curve::{first_above, max_in, mean_in, noise_rms};
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::reference;
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::CaseSim;
use std::path::Path;

/// The inviscid variant (the case file as it is).
pub struct DamBreak;

/// The Re = 1000 variant (`physics.nu = 1.455e-3`).
pub struct DamBreakRe1000;

/// Sampling interval in T = t √(g/H).
const DT_STAR: f64 = 0.01;
/// Impact: first p/(ρ0 g H) above this.
const IMPACT_LEVEL: f64 = 0.1;
/// Width of the first-peak window after the impact, in T.
const PEAK_WINDOW: f64 = 1.0;
/// Plateau window in T.
const PLATEAU: (f64, f64) = (3.5, 5.5);
/// Width of the moving average for the noise, in T.
const NOISE_WIDTH: f64 = 0.2;
/// Particle snapshot for the scatter plot at this T (the plunging jet falls back).
const SNAPSHOT_T: f64 = 6.0;
/// CASES.md: impact time within 3 %, first peak and plateau within 15 % (2D against a 3D
/// experiment), gated at every tier and resolution.
const IMPACT_GATE: f64 = 0.03;
const PRESSURE_GATE: f64 = 0.15;

fn rel(sim: f64, exp: f64) -> f64 {
    ((sim - exp) / exp).abs()
}

fn run_variant(id: &str, sets: &[(&str, &str)], divisions: u32) -> anyhow::Result<Run> {
    let mut s = CaseSim::start_with("dam_break", divisions, sets)?.named(id);
    let h = s.constant("H", 0.6);
    let g = s.constant("g", 9.81);
    let cfg = s.fluid().config().clone();
    let p_scale = cfg.rho0 * g * h;
    let scale = (g / h).sqrt(); // T = t · scale
    let t_end_star = s.end_time * scale;
    let n = (t_end_star / DT_STAR + 1e-6).round() as usize;
    let mut p1: Curve = Vec::with_capacity(n + 1);
    let mut nan_t: Vec<f64> = Vec::new();
    let mut inside_max = 0usize;
    let mut snapshot = Vec::new();
    let mut snapshot_t = f64::NAN;
    let end = s.end_time;
    let times = (0..=n).map(|k| (k as f64 * DT_STAR / scale).min(end));
    let sampling = s.sample(times, |s, k, _| {
        let ts = k as f64 * DT_STAR;
        let p = s.probe_pressures().first().copied().unwrap_or(f64::NAN);
        if !p.is_finite() {
            nan_t.push(ts);
        }
        p1.push((ts, if p.is_finite() { p / p_scale } else { 0.0 }));
        inside_max = inside_max.max(s.particles_inside_walls());
        if (ts - SNAPSHOT_T).abs() < 0.5 * DT_STAR {
            let q = s.fluid().particles();
            snapshot = (0..q.len())
                .map(|i| [q.x[i], q.y[i], cfg.pressure(q.rho[i]) / p_scale])
                .collect();
            snapshot_t = ts;
        }
        Ok(())
    });
    if snapshot.is_empty() {
        let q = s.fluid().particles();
        snapshot = (0..q.len())
            .map(|i| [q.x[i], q.y[i], cfg.pressure(q.rho[i]) / p_scale])
            .collect();
        snapshot_t = s.time() * scale;
    }
    let exp = reference::buchner_wall_pressure()?;
    // Earliest arrival at P1's wall (module doc): the wall is at the probe's x.
    let wall_x = s.sim().probes().first().map_or(5.366 * h, |p| p.at.0);
    let t_min = 0.5 * (wall_x / h - 2.0);
    let imp_s = first_above(&p1, IMPACT_LEVEL, t_min).unwrap_or(f64::NAN);
    let imp_e = first_above(&exp, IMPACT_LEVEL, t_min).unwrap_or(f64::NAN);
    let peak_s = max_in(&p1, imp_s, imp_s + PEAK_WINDOW);
    let peak_e = max_in(&exp, imp_e, imp_e + PEAK_WINDOW);
    let plat_s = mean_in(&p1, PLATEAU.0, PLATEAU.1);
    let plat_e = mean_in(&exp, PLATEAU.0, PLATEAU.1);
    let half = (0.5 * NOISE_WIDTH / DT_STAR).round() as usize;
    let noise = noise_rms(&p1, half, imp_s);
    let dry_after = nan_t.iter().filter(|&&t| t > imp_s).count();
    let mut run = Run {
        snapshot,
        ..s.run_record(divisions)
    };
    run.metrics = vec![
        Metric::completed_from(&sampling),
        Metric::report("t_star_reached", s.time() * scale, Some(t_end_star), ""),
        Metric::report("impact_t_star", imp_s, Some(imp_e), ""),
        Metric::gated(
            "impact_rel_error",
            rel(imp_s, imp_e),
            None,
            Some(IMPACT_GATE),
            Bound::Below,
            "",
        ),
        Metric::report("peak_p_star", peak_s, Some(peak_e), ""),
        Metric::gated(
            "peak_rel_error",
            rel(peak_s, peak_e),
            None,
            Some(PRESSURE_GATE),
            Bound::Below,
            "",
        ),
        Metric::report("plateau_p_star", plat_s, Some(plat_e), ""),
        Metric::gated(
            "plateau_rel_error",
            rel(plat_s, plat_e),
            None,
            Some(PRESSURE_GATE),
            Bound::Below,
            "",
        ),
        Metric::report("pressure_noise_rms_p_star", noise, None, ""),
        Metric::report("snapshot_t_star", snapshot_t, None, ""),
        Metric::report("probe_dry_samples_after_impact", dry_after as f64, None, ""),
        Metric::gated(
            "inside_walls_max",
            inside_max as f64,
            Some(0.0),
            Some(0.5),
            Bound::Below,
            "",
        ),
    ];
    run.series.insert("p1".into(), p1);
    run.series.insert("experiment".into(), exp);
    Ok(run)
}

fn draw(id: &str, variant: &str, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
    let mut c = Chart::new(
        &format!("{id}: wall pressure at 0.2H (P1), {variant}"),
        "T = t √(g/H)",
        "p / (ρ0 g H)",
    );
    c.legend = Legend::UpperLeft;
    if let Some(e) = runs.first().and_then(|r| r.series.get("experiment")) {
        c = c.with(
            "Buchner 2002 (experiment)",
            e.clone(),
            plot::REFERENCE,
            Style::Points,
        );
    }
    c = c.with_runs(runs, "p1", |n| format!("δ-SPH, H/Δx = {n}"), Style::Line);
    let file = format!("{id}_wall_pressure.png");
    plot::draw(&dir.join(&file), &c)?;
    let mut plots = vec![Plot {
        file,
        caption: format!(
            "{id}: p/(ρ0 g H) at P1 against t √(g/H), experiment (points) and δ-SPH (lines)"
        ),
    }];
    if let Some(r) = runs.iter().max_by_key(|r| r.divisions) {
        let file = format!("{id}_particles.png");
        let t = r.metric("snapshot_t_star").unwrap_or(f64::NAN);
        plot::scatter(
            &dir.join(&file),
            &format!(
                "{id}: particles at t √(g/H) = {t:.2}, H/Δx = {}",
                r.divisions
            ),
            "p/(ρ0gH)",
            &r.snapshot,
        )?;
        plots.push(Plot {
            file,
            caption: format!(
                "{id}: particles at t √(g/H) = {SNAPSHOT_T} (or the last sample), coloured by \
                 p/(ρ0 g H)"
            ),
        });
    }
    Ok(plots)
}

const ERRORS: &[&str] = &["impact_rel_error", "peak_rel_error", "plateau_rel_error"];

/// True misses at H/Δx = 25 (open: ghost-wall penetration, see the helper report on CASES §B).
/// Measured with the working tree of 2026-12-14 06:00 (boundary crate with the Neumann
/// increment not scaled by χ).
const KNOWN: &[(&str, &str)] = &[(
    "peak_rel_error",
    "the probe sees the weakly-compressible impact spike and acoustic ringing, \
         −6.5 … +8.1 ρ0 g H within ≈ 0.2 in t √(g/H) after the impact (peak 8.10 against \
         the experiment's 0.69 at H/Δx = 25; noise 1.44 ρ0 g H RMS) — open: resolution, \
         and whether the comparison needs a probe averaged over the transducer's area. \
         What the probe reads (2026-12-25, `marea run cases/dam_break.ron --set \
         resolution.divisions=25 --set end_time=0.68 --set output.frames=Some(0.0025)`): \
         for the first 0.04 in t √(g/H) after the impact one fluid particle is within 3Δx \
         of P1, the run-up jet's tip, arriving at 2.15 m/s; the probe's +7.89 / −7.97 / \
         +6.02 ρ0 g H on three successive samples are that particle's own pressure \
         (+7.89 / −7.99 / +6.02): its water hammer ρ0 c0 u ≈ 12 ρ0 g H with the \
         artificial c0, then an oscillation against the wall's ghosts at a period of about \
         2πh/c0 (5 ms) that nothing damps (its ghosts interpolate its own state, so the \
         δ-term between them vanishes). The bulk that follows (3–9 particles in 3Δx) rings \
         at ±4–6 ρ0 g H. Not the wall contact (`numerics.wall_contact=false`: the same \
         peak to 4 digits); `numerics.ghost_divergence=Wall` is worse (peak 16.6)",
)];

impl ValidationCase for DamBreak {
    fn id(&self) -> &'static str {
        "dam_break"
    }

    fn title(&self) -> &'static str {
        "Dam break H × 2H in a 5.366H tank, inviscid: pressure p/(ρ0 g H) at 0.2H on the \
         downstream wall against Buchner 2002 — impact time, first peak, plateau over \
         t √(g/H) ∈ [3.5, 5.5], noise; run to t √(g/H) = 8 with no particle in a wall."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![25],
            Tier::Full => vec![25, 50, 100],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        ERRORS
    }

    fn run(&self, _tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        run_variant(self.id(), &[], divisions)
    }

    fn known_failures(&self) -> &'static [(&'static str, &'static str)] {
        KNOWN
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        draw(self.id(), "inviscid", runs, dir)
    }
}

impl ValidationCase for DamBreakRe1000 {
    fn id(&self) -> &'static str {
        "dam_break_re1000"
    }

    fn title(&self) -> &'static str {
        "Dam break as `dam_break` with ν = 1.455e-3 m²/s (Re = √(gH) H/ν = 1000), same \
         metrics against Buchner 2002 (case file cases/dam_break.ron, `physics.nu` set)."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![],
            Tier::Full => vec![25, 50],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        ERRORS
    }

    fn run(&self, _tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        run_variant(self.id(), &[("physics.nu", "1.455e-3")], divisions)
    }

    fn known_failures(&self) -> &'static [(&'static str, &'static str)] {
        KNOWN
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        draw(self.id(), "Re = 1000", runs, dir)
    }
}
