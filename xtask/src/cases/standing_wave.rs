//! `standing_wave` and `standing_wave_re2000`: the viscous standing wave of thesis ch. 6
//! (CASES.md §B; Colagrossi, Souto-Iglesias, Antuono & Marrone 2013, PRE 87, 023302):
//! λ = 1, H = λ/2 (kH = π), ε = 2A/H = 0.1, periodic in x, free-slip bottom, flat surface
//! with the linear-theory velocity at t = 0 (all energy kinetic).
//!
//! The two Reynolds numbers of CASES.md are two registered cases on `cases/standing_wave.ron`:
//! `standing_wave` (the file, Re = H √(gH)/ν = 125) and `standing_wave_re2000`
//! (`physics.nu = 5.5368e-4`).
//!
//! Measured: the mechanical energy `E_M = E_K + (E_P − E_P(0)) + (E_C − E_C(0))` at the
//! flat-surface instants `t = n T/2` (T of [`reference::StandingWave`], the inviscid linear
//! period), n = 0 … round(2 t_end/T) (the case's end time, 4.0 s, is its 5 periods rounded:
//! 5T = 4.009 s, so the last sample is at 5T). Its exponential rate is the least-squares slope
//! of ln E_M over **n ≥ 1**, decided before any run: n = 0 is left out because the SPH start
//! is not the linear-theory state beyond the velocity (hydrostatic pressure without the O(ε²)
//! dynamic part, an incomplete kernel at the free surface, a weakly compressible fluid), so
//! the first half period carries an acoustic/settling transient that is not viscous decay.
//! The fit including n = 0 is reported alongside.
//!
//! Found on the first quick run: the SPH hydrostatic state is not stationary in energy. At
//! rest (ε = 0) E_P + E_C − (E_P + E_C)(0) falls steadily (−0.024 J/m by t = 3.6 s at
//! H/Δx = 25, i.e. −1.6 % of the wave's E_M(0) = 1.53 J/m, a mean settling of 6 µm), while
//! at Re = 125 the wave keeps only ≈ 1 % of E_M(0) after 5 periods; E_M then turns negative
//! and the fit above is undefined (NaN, the gate fails). Two reported figures show what the
//! decay rate is nevertheless: the fit over the leading run of positive samples (n ≥ 1), and
//! the fit of E_M minus the E_M of a companion run at rest (`constants.eps = 0`, same
//! resolution and instants), which removes the drift (both tiers; it doubles the cost).
//!
//! References:
//! * the gated one (issue 15): the linearised Navier–Stokes solution from the same initial
//!   state, sampled at the same instants and fitted the same way
//!   ([`crate::reference::linear_ns::linear_ns_energy`]). It differs from 4νk² by
//!   O(√(νk²/ω)): the vortical surface layer lowers the damping. For this set-up it is −16 %
//!   at Re = 125 (νk²/ω = 0.045) and −3.7 % at Re = 2000 (the normal-mode root of the viscous
//!   dispersion relation gives −15.2 % and −3.7 %). The PRE 2013 paper compares SPH with
//!   such a linearised-NS solution;
//! * reported: `4νk²` ([`reference::StandingWave::energy_decay_rate`]), the large-Re limit
//!   (Lamb 1932 §348) that CASES.md names (gated against until 2026-12-25:
//!   `decay_rate_rel_error_vs_4nuk2`).
//!
//! Also gated: the companion rest run's drift `rest_drift_end_over_e0` < 0.1 % of the wave's
//! E_M(0) over the 5 periods.
//!
//! Scheme options: `standing_wave` has one full-tier variant per option of
//! [`crate::schemes::OPTIONS`] (`standing_wave_step_start`, …, [`VARIANTS`]), the same
//! metrics and gates, and draws `standing_wave_speed.png`. Its error there is
//! |`decay_rate_early_rel_error_vs_linear_ns`|, not the gated metric: the gated fit is
//! undefined (NaN) at every resolution run so far (the known failure below), and the early fit
//! against the linearised Navier–Stokes rate over the same samples is the figure that the wave
//! run alone gives (the drift-corrected one needs the rest run, whose wall time is not in
//! `wall_s`).

use crate::fit;
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, RGBColor, Style};
use crate::reference::StandingWave;
use crate::reference::linear_ns::linear_ns_energy;
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::schemes::{self, DEFAULT, Scheme, SchemeCase, Variant};
use crate::sim::{CaseSim, Sampling};
use std::path::Path;
use std::sync::LazyLock;

/// The Re = 125 case (the case file).
pub struct StandingWaveCase;

/// The Re = 125 case under each scheme option, full tier only (registered before
/// [`StandingWaveCase`]).
pub static VARIANTS: LazyLock<Vec<Variant>> =
    LazyLock::new(|| schemes::variants(&StandingWaveCase));

/// The Re = 2000 case (`physics.nu = 5.5368e-4`), reported only.
pub struct StandingWaveRe2000;

/// The early fit uses the samples with E_M ≥ this fraction of E_M(0).
const EARLY_LEVEL: f64 = 0.05;
/// Samples per half period for the plot (the flat instants are every `PLOT_PER_HALF`-th).
const PLOT_PER_HALF: usize = 10;

/// Gate on |decay rate − r_lin| / r_lin at Re = 125, r_lin the decay rate of the linearised
/// Navier–Stokes solution from the same initial state, fitted over the same instants (issue
/// 15's target; until 2026-12-25 the gate was against 4νk², the large-Re limit, which lies
/// 16 % above r_lin at this Re).
///
/// * full: < 3 % at H/Δx ∈ {50, 100} (CASES.md's and issue 15's figure).
/// * quick (H/Δx = 25): the kernel smoothing of the viscous term is O((kh)²) ≈ 3 % at
///   kh = 0.17, and the numerical dissipation of the δ-term and of the particle noise
///   over-damps by a few per cent at this coarse resolution; 10 % bounds their sum while still
///   catching a wrong viscous operator (a factor 2 on ν gives ≥ 70 %). Set when the gate moved
///   to r_lin, with the runs at 25 known: drift-corrected fit +0.1 %, early fit (E_M ≥ 5 %)
///   +4.6 % against r_lin; the prescribed fit is undefined (the known failure).
fn decay_gate(tier: Tier, divisions: u32) -> Option<f64> {
    match tier {
        Tier::Quick => Some(0.10),
        Tier::Full => (divisions >= 50).then_some(0.03),
    }
}

/// Gate on |E_M,rest(5T) − E_M,rest(0)| / E_M(0) of the companion run at rest (issue 15: the
/// scheme's rest state must not drift by more than 0.1 % of the wave's energy over the 5
/// periods, or E_M of the wave run turns negative).
const REST_DRIFT_GATE: f64 = 1e-3;

/// Decay rate (1/s, positive for decay) of `e` sampled at `t`, fitted over the samples from
/// index `from` on (NaN when there are none).
fn rate(t: &[f64], e: &[f64], from: usize) -> f64 {
    match (t.get(from..), e.get(from..)) {
        (Some(t), Some(e)) => fit::exponential_rate(t, e).map_or(f64::NAN, |s| -s),
        _ => f64::NAN,
    }
}

/// E_M − E_M(0) of a rest run (`constants.eps = 0`) of the same scene at `times` (those it
/// reached), its wall time (s) and how its sampling ended; `id` names the wave's run.
fn rest_drift(
    id: &str,
    sets: &[(&str, &str)],
    divisions: u32,
    times: &[f64],
) -> anyhow::Result<(Vec<f64>, f64, Sampling)> {
    let mut all: Vec<(&str, &str)> = sets.to_vec();
    all.push(("constants.eps", "0"));
    let mut s =
        CaseSim::start_with("standing_wave", divisions, &all)?.named(format!("{id} (rest)"));
    let d0 = s.fluid().diagnostics();
    let mut out = Vec::with_capacity(times.len());
    let sampling = s.sample(times.iter().copied(), |s, _, _| {
        let d = s.fluid().diagnostics();
        out.push(d.kinetic + (d.potential - d0.potential) + (d.compressible - d0.compressible));
        Ok(())
    });
    Ok((out, s.wall_s(), sampling))
}

/// Runs `cases/standing_wave.ron` with `sets` as the case `id` (for messages) and measures it.
fn run_variant(
    id: &str,
    sets: &[(&str, &str)],
    divisions: u32,
    gate: Option<f64>,
) -> anyhow::Result<Run> {
    let mut s = CaseSim::start_with("standing_wave", divisions, sets)?.named(id);
    let cfg = s.fluid().config().clone();
    let w = StandingWave {
        lambda: s.constant("lam", 1.0),
        depth: s.constant("H", 0.5),
        amplitude: 0.5 * s.constant("eps", 0.1) * s.constant("H", 0.5),
        g: s.constant("g", 9.81),
        nu: cfg.nu,
    };
    let half = 0.5 * w.period();
    let halves = (s.end_time / half).round() as usize;
    let d0 = s.fluid().diagnostics();
    let em = |d: &marea_fluid::Diagnostics| {
        d.kinetic + (d.potential - d0.potential) + (d.compressible - d0.compressible)
    };
    let e0 = em(&d0);
    let mut fine: Curve = Vec::new();
    // Surface elevation at the gauge `x0` (x = 0, an antinode) over the first half period, as
    // (η(t) − η(0))/A: the gauge's reading of the flat surface is offset by a fraction of Δx.
    let mut eta_x0: Curve = Vec::new();
    let (mut tn, mut en) = (Vec::new(), Vec::new());
    let times = (0..=halves * PLOT_PER_HALF).map(|j| j as f64 * half / PLOT_PER_HALF as f64);
    let sampling = s.sample(times, |s, j, t| {
        let e = em(&s.fluid().diagnostics());
        fine.push((t, e / e0));
        if j <= PLOT_PER_HALF {
            let eta = s.gauge_elevations().first().copied().unwrap_or(f64::NAN);
            eta_x0.push((t, eta));
        }
        if j % PLOT_PER_HALF == 0 {
            tn.push(t);
            en.push(e);
        }
        Ok(())
    });
    let eta0 = eta_x0.first().map_or(f64::NAN, |p| p.1);
    for p in eta_x0.iter_mut() {
        p.1 = (p.1 - eta0) / w.amplitude;
    }
    let lin = linear_ns_energy(&w, halves, 400);
    let t_lin: Vec<f64> = (0..=halves).map(|n| n as f64 * half).collect();
    let r_ref = w.energy_decay_rate();
    let r_lin = rate(&t_lin, &lin, 1);
    let r_sim = rate(&tn, &en, 1);
    let r_sim0 = rate(&tn, &en, 0);
    // Leading run of positive samples from n = 1.
    let positive = 1 + en.iter().skip(1).take_while(|e| **e > 0.0).count();
    let r_pos = if positive >= 3 {
        rate(&tn[..positive], &en[..positive], 1)
    } else {
        f64::NAN
    };
    // Early fit (reported, added after the full run at H/Δx = 50 showed a spurious loss of
    // ≈ 1 % of E_M(0) over 5 periods): the leading samples n ≥ 1 with E_M ≥ EARLY_LEVEL E_M(0),
    // where that loss is ≤ 1/5 of the signal; the linearised-NS rate over the same samples.
    let early = 1 + en
        .iter()
        .skip(1)
        .take_while(|e| **e >= EARLY_LEVEL * e0)
        .count();
    let (r_early, r_lin_early) = if early >= 3 {
        (
            rate(&tn[..early], &en[..early], 1),
            rate(&t_lin[..early], &lin[..early], 1),
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    // Both tiers: drift-corrected energy from a companion run at rest (a rest run that stops
    // fails `completed` too). It doubles the cost (19 s more at the quick tier's H/Δx = 25)
    // and shows the rest state's drift, the cause of the undefined fit, in every tier.
    let corrected = match sampling.completed() {
        true => {
            let times: Vec<f64> = fine.iter().map(|p| p.0).collect();
            let (drift, wall, rest) = rest_drift(id, sets, divisions, &times)?;
            let c: Curve = fine
                .iter()
                .zip(&drift)
                .map(|(p, d)| (p.0, p.1 - d / e0))
                .collect();
            Some((c, drift, wall, rest))
        }
        _ => None,
    };
    let completed =
        sampling.completed() && corrected.as_ref().is_none_or(|(.., rest)| rest.completed());
    let rel = |r: f64, reference: f64| (r - reference) / reference;
    // The rest drift is gated where the decay rate is (Re = 125).
    let rest_gate = gate.map(|_| REST_DRIFT_GATE);
    let mut run = s.run_record(divisions);
    let first_half = en.get(1).map_or(f64::NAN, |e| e / e0);
    let last = en.last().map_or(f64::NAN, |e| e / e0);
    run.metrics = vec![
        Metric::completed(completed),
        Metric::report("t_reached", s.time(), Some(halves as f64 * half), "s"),
        Metric::report("reynolds", w.reynolds(), None, ""),
        Metric::report("decay_rate", r_sim, Some(r_lin), "1/s"),
        Metric::gated(
            "decay_rate_rel_error",
            rel(r_sim, r_lin).abs(),
            None,
            gate,
            Bound::Below,
            "",
        ),
        Metric::report("decay_rate_signed_rel_error", rel(r_sim, r_lin), None, ""),
        Metric::report("decay_rate_linear_ns", r_lin, Some(r_ref), "1/s"),
        Metric::report("decay_rate_4nuk2", r_ref, None, "1/s"),
        Metric::report("decay_rate_rel_error_vs_4nuk2", rel(r_sim, r_ref), None, ""),
        Metric::report(
            "energy_min_over_e0",
            en.iter().skip(1).fold(f64::INFINITY, |a, &e| a.min(e / e0)),
            None,
            "",
        ),
        Metric::report("decay_rate_with_n0", r_sim0, Some(r_ref), "1/s"),
        Metric::report("decay_rate_positive_prefix", r_pos, Some(r_ref), "1/s"),
        Metric::report("decay_rate_early", r_early, Some(r_ref), "1/s"),
        Metric::report("decay_rate_early_rel_error", rel(r_early, r_ref), None, ""),
        Metric::report(
            "decay_rate_early_rel_error_vs_linear_ns",
            rel(r_early, r_lin_early),
            None,
            "",
        ),
        Metric::report("early_last_n", (early - 1) as f64, Some(halves as f64), ""),
        Metric::report(
            "positive_prefix_last_n",
            (positive - 1) as f64,
            Some(halves as f64),
            "",
        ),
        Metric::report(
            "energy_ratio_first_half_period",
            first_half,
            lin.get(1).copied(),
            "",
        ),
        Metric::report("energy_ratio_end", last, lin.last().copied(), ""),
        Metric::report(
            "eta_x0_max_first_half_over_a",
            eta_x0.iter().map(|p| p.1).fold(f64::NAN, f64::max),
            Some((-w.amplitude_decay_rate() * 0.5 * half).exp()),
            "",
        ),
        Metric::report(
            "inside_walls_end",
            s.particles_inside_walls() as f64,
            Some(0.0),
            "",
        ),
    ];
    if let Some((c, drift, wall, _)) = corrected {
        let flat: Vec<(f64, f64)> = c.iter().step_by(PLOT_PER_HALF).copied().collect();
        let t: Vec<f64> = flat.iter().map(|p| p.0).collect();
        let e: Vec<f64> = flat.iter().map(|p| p.1).collect();
        let r_c = rate(&t, &e, 1);
        run.metrics.extend([
            Metric::report("decay_rate_drift_corrected", r_c, Some(r_lin), "1/s"),
            Metric::report(
                "decay_rate_drift_corrected_rel_error",
                rel(r_c, r_lin),
                None,
                "",
            ),
            Metric::report(
                "decay_rate_drift_corrected_rel_error_vs_4nuk2",
                rel(r_c, r_ref),
                None,
                "",
            ),
            Metric::gated(
                "rest_drift_end_over_e0",
                drift.last().map_or(f64::NAN, |d| (d / e0).abs()),
                Some(0.0),
                rest_gate,
                Bound::Below,
                "",
            ),
            Metric::report("rest_run_wall_s", wall, None, "s"),
        ]);
        run.series.insert("energy_corrected".into(), flat);
    }
    run.series.insert("energy".into(), fine);
    run.series.insert(
        "energy_flat".into(),
        tn.iter().zip(&en).map(|(t, e)| (*t, e / e0)).collect(),
    );
    let t_plot: Vec<f64> = (0..=halves * PLOT_PER_HALF)
        .map(|j| j as f64 * half / PLOT_PER_HALF as f64)
        .collect();
    run.series.insert(
        "reference".into(),
        t_plot.iter().map(|t| (*t, (-r_ref * t).exp())).collect(),
    );
    run.series.insert(
        "linear_ns".into(),
        t_lin.iter().zip(&lin).map(|(t, e)| (*t, *e)).collect(),
    );
    Ok(run)
}

fn draw(id: &str, re: &str, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
    let mut c = Chart::new(
        &format!("{id}: mechanical energy, {re}, ε = 0.1"),
        "t (s)",
        "E_M / E_M(0)",
    );
    c.log_y = true;
    c.legend = Legend::LowerLeft;
    if let Some(r) = runs.first() {
        // The gated reference in black, the large-Re limit in grey.
        if let Some(s) = r.series.get("linear_ns") {
            c = c.with(
                "linearised Navier–Stokes, t = nT/2 (gated)",
                s.clone(),
                plot::REFERENCE,
                Style::LinePoints,
            );
        }
        if let Some(s) = r.series.get("reference") {
            c = c.with(
                "e^(−4νk²t) (large-Re limit)",
                s.clone(),
                RGBColor(128, 128, 128),
                Style::Line,
            );
        }
    }
    c = c.with_runs(
        runs,
        "energy",
        |n| format!("δ-SPH, H/Δx = {n}"),
        Style::Line,
    );
    c = c.with_runs(
        runs,
        "energy_corrected",
        |n| format!("δ-SPH − rest drift, H/Δx = {n}, t = nT/2"),
        Style::Points,
    );
    let file = format!("{id}_energy.png");
    plot::draw(&dir.join(&file), &c)?;
    Ok(vec![Plot {
        file,
        caption: format!(
            "{id}: E_M/E_M(0) against t (log axis), δ-SPH (sampled every T/20) against \
             the linearised Navier–Stokes solution at the flat instants (the gated \
             reference) and e^(−4νk²t)"
        ),
    }])
}

const ERRORS: &[&str] = &["decay_rate_rel_error"];

impl ValidationCase for StandingWaveCase {
    fn id(&self) -> &'static str {
        "standing_wave"
    }

    fn title(&self) -> &'static str {
        "Viscous standing wave λ = 1, kH = π, ε = 0.1, Re = H √(gH)/ν = 125, free-slip \
         bottom: decay rate of the mechanical energy at t = nT/2 (n ≥ 1) against the \
         linearised Navier–Stokes solution (and, reported, 4νk²); full tier: drift of the \
         rest state."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![25],
            Tier::Full => vec![50, 100],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        ERRORS
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        schemes::run(self, self.id(), &DEFAULT, tier, divisions)
    }

    fn known_failures(&self) -> &'static [(&'static str, &'static str)] {
        &[
            (
                "decay_rate_rel_error",
                "after the Neumann fix of 2026-12-25 (the ghosts' ∂p/∂n with the fluid's \
                 density, docs/DESIGN_NOTES.md): at H/Δx = 25 E_M stays positive (0.30 % of \
                 E_M(0) at 5T against the linearised-NS 0.90 %) and the prescribed fit gives \
                 1.387 1/s, +18.3 % against the linearised-NS 1.172 1/s, because the rest \
                 state still loses 0.57 % (next entry) and the late samples carry it: the \
                 early fit (E_M ≥ 5 %) is +2.0 %, the drift-corrected fit +0.13 %. At \
                 H/Δx = 50 the fit is undefined (NaN): E_M ends at −0.51 % of E_M(0) although \
                 the rest run loses only 0.17 %, i.e. the wave itself is over-damped there \
                 (early fit +4.3 % against the linearised NS rate, +2.0 % at 25); cause open \
                 (before the fix: NaN at 25 and 50, E_M −0.91 % at 5T at 50)",
            ),
            (
                "rest_drift_end_over_e0",
                "the companion run at rest (`marea run cases/standing_wave.ron --set \
                 resolution=N --set constants.eps=0`) loses 0.57 % of E_M(0) over 5 periods \
                 at H/Δx = 25 and 0.17 % at 50, target 0.1 %. Cause measured 2026-12-25: the \
                 δ-term (with `--set numerics.delta=0` the rest run keeps E_K + ΔE_P + ΔE_C \
                 within 0.009 % of E_M(0)). Most of it was at the floor, fixed: the ghosts' \
                 Neumann pressure took ρ0 for ρ in ∂p/∂n = ρ g·n (SPEC §4 item 2), 0.5 % \
                 under the fluid's own gradient, and the δ-term kept diffusing mass into the \
                 ghosts (before: 1.7 % at 25, 0.58 % at 50). What remains is mostly at the \
                 free surface (at 25, δ switched off for the top two rows by a temporary \
                 patch leaves −0.24 % of the −0.67 % of the first-order fix): the momentum balance of the truncated kernel wants a denser \
                 surface row, which the δ-term keeps diffusing, a creep that does not settle \
                 before the Gaussian lattice mode starts (docs/DESIGN_NOTES.md). Open: a \
                 δ-term consistent with the free surface's discrete balance",
            ),
        ]
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        schemes::plots_with_speed(self, runs, dir)
    }
}

impl SchemeCase for StandingWaveCase {
    fn run_scheme(
        &self,
        id: &'static str,
        scheme: &'static Scheme,
        tier: Tier,
        divisions: u32,
    ) -> anyhow::Result<Run> {
        run_variant(id, scheme.sets, divisions, decay_gate(tier, divisions))
    }

    fn plots_as(&self, id: &str, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        draw(id, "Re = 125", runs, dir)
    }

    fn speed_metric(&self) -> (&'static str, &'static str) {
        (
            "decay_rate_early_rel_error_vs_linear_ns",
            "decay-rate error vs linearised NS, E_M ≥ 5 % (relative)",
        )
    }

    fn scheme_known_failures(&self, scheme: &Scheme) -> &'static [(&'static str, &'static str)] {
        if scheme.sets.contains(&("numerics.kernel", "WendlandC2")) {
            WENDLAND_UNDEFINED_FIT
        } else {
            GAUSSIAN_UNDEFINED_FIT
        }
    }
}

/// The Gaussian scheme options miss as the default does (first full-tier run of the
/// variants, H/Δx = 50).
const GAUSSIAN_UNDEFINED_FIT: &[(&str, &str)] = &[
    (
        "decay_rate_rel_error",
        "as `standing_wave` (its ledger: the fit undefined; the gate moved from 4νk² to the linearised Navier–Stokes rate on 2026-12-25): at \
     H/Δx = 50 StepStart, CFL 2 and CFL 2 + StepStart give the default's energy history to \
     three digits (CFL 3 + StepStart gives CFL 2 + StepStart's early decay rate to five, \
     1.24795 s⁻¹): E_M negative from n = 9, −0.91 % of E_M(0) at the end (at rest −0.58 %), \
     early fit (E_M ≥ 5 %, n ≤ 6) +6.5 % against the linearised Navier–Stokes rate, so the \
     fit is NaN; at H/Δx = 100 only CFL 3 + StepStart has run: fit NaN too, early decay \
     1.2272 s⁻¹ (+4.7 % against the linearised Navier–Stokes 1.1723 s⁻¹)",
    ),
    (
        "rest_drift_end_over_e0",
        "as `standing_wave` (the δ-term): −0.58 % of E_M(0) at H/Δx = 50 over 5 periods for \
         the Gaussian options, measured before the Neumann fix of 2026-12-25 (the default \
         then −0.58 %, now −0.17 %) and not rerun, against 0.1 %",
    ),
];

/// The Wendland options lose more energy than the default (first full-tier run of the
/// variants, H/Δx = 50).
const WENDLAND_UNDEFINED_FIT: &[(&str, &str)] = &[
    (
        "decay_rate_rel_error",
        "the fit is undefined (NaN) as with the default (see `standing_wave`), and sooner: at \
     H/Δx = 50 with Wendland C2 at h/Δx = 1.5 (with or without StepStart, at CFL 1 or 2: \
     the same figures to three digits) E_M turns negative from n = 7 (default n = 9) and ends at −5.96 % of E_M(0) (default −0.91 %) while the \
     rest run drifts by −0.61 % (default −0.58 %): the wave itself is over-damped, the early \
     fit (E_M ≥ 5 %, n ≤ 5) decays 25 % faster than the linearised Navier–Stokes rate \
     against 6.5 % with the Gaussian; cause open (the kernel and h/Δx are the only \
     difference); H/Δx = 100 not run yet for these options",
    ),
    (
        "rest_drift_end_over_e0",
        "as `standing_wave` (the δ-term): −0.61 % of E_M(0) at H/Δx = 50 over 5 periods with \
         Wendland C2 at h/Δx = 1.5, measured before the Neumann fix of 2026-12-25 and not \
         rerun, against 0.1 %",
    ),
];

impl ValidationCase for StandingWaveRe2000 {
    fn id(&self) -> &'static str {
        "standing_wave_re2000"
    }

    fn title(&self) -> &'static str {
        "Viscous standing wave as `standing_wave` with ν = 5.5368e-4 m²/s (Re = 2000): decay \
         rate against the linearised Navier–Stokes rate (and 4νk²) by resolution, reported only (over-damping expected at low \
         resolution)."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![],
            Tier::Full => vec![25, 50, 100],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        ERRORS
    }

    fn run(&self, _tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        run_variant(self.id(), &[("physics.nu", "5.5368e-4")], divisions, None)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        draw(self.id(), "Re = 2000", runs, dir)
    }
}
