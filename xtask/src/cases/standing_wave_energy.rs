//! `standing_wave_energy`: the energy decomposition of the viscous standing wave (CASES.md §C;
//! thesis ch. 6; Colagrossi, Souto-Iglesias, Antuono & Marrone 2013, PRE 87, 023302) on the
//! case file of `standing_wave` (`cases/standing_wave.ron`: λ = 1, H = λ/2, free-slip bottom,
//! flat surface with the linear-theory velocity at t = 0), with the energy output on
//! (`output.energy = on`: the closed δ-SPH budget of SPEC §7 and the MLS split on a grid at
//! Δx, Shepard threshold 0.5).
//!
//! Four variants per resolution, every metric suffixed by its tag:
//! Re = H√(gH)/ν ∈ {125 (the case file's ν), 2000 (`physics.nu = 5.5368e-4`)} ×
//! ε = 2A/H ∈ {0.1, 0.4} (`constants.eps`): `_re125_eps01`, `_re125_eps04`, `_re2000_eps01`,
//! `_re2000_eps04`. Quick tier: H/Δx = 20 over 2 periods; full tier: H/Δx ∈ {50, 100, 200}
//! (`MAREA_VALIDATE_MAX_DIVISIONS` caps it, as for the other standing-wave cases) over the
//! case's 5 periods (t = 5T, T the inviscid linear period). The budget is sampled every T/20.
//!
//! Metrics of each variant:
//! * `residual_max` (gated < 1e-3, CASES.md §C `energy_budget`): the largest |relative
//!   residual| of the budget rows (over `BudgetRow::scale`, the energy exchanged so far:
//!   ≈ 2 E_M(0) here, `residual_scale_over_wave_energy`); `residual_max_over_wave_energy` is
//!   the largest |residual| over the wave's E_M(0), whatever the budget's normalisation.
//! * `decay_rate_rel_error` (reported): the exponential rate of `E_M = E_K + ΔE_P + ΔE_C`
//!   at the flat instants t = nT/2, n ≥ 1 (as `standing_wave`), against 4νk². At Re = 125
//!   E_M falls to ≈ 1 % of E_M(0) in 5 periods while the SPH rest state settles by ≈ 1–2 %
//!   of it (`standing_wave` module doc), so E_M can turn negative: the fit takes only the
//!   leading run of positive samples from n = 1 (`decay_fit_last_n` says how far it went) and
//!   is NaN with fewer than three. The drift is not removed here (no companion rest run), so
//!   the late samples at Re = 125 carry it. The linearised Navier–Stokes rate over the same
//!   samples is reported beside it.
//! * `viscous_vs_linear_ns`: the SPH viscous loss `−∫(P_V + P_ghost,v) dt / E_M(0)` over the
//!   run against the viscous loss of the linearised Navier–Stokes solution from the same
//!   state, `1 − E_lin(t_end)/E_lin(0)` ([`crate::reference::linear_ns::linear_ns_history`]):
//!   |relative error|, gated in the quick tier for ε = 0.1 (see [`VISCOUS_GATE`]); ε = 0.4 is
//!   nonlinear and reported only. Because the loss saturates (≈ 85 % of E_M(0) at Re = 125
//!   in 2 periods), the rate form `viscous_rate_vs_linear_ns` is reported too: the SPH
//!   viscous loss over `∫E_M dt` against the linearised-NS loss over `∫E_lin dt`, which does
//!   not saturate and does not depend on how much energy the other terms took.
//! * `omega_share`, `fs_share`, `bulk_share`: `∫P_ω^MLS dt`, `∫P_FS^sub dt` and `∫P_B^MLS dt`
//!   over `∫(P_V + P_ghost,v) dt` (they add up to 1; thesis ch. 6, the free-surface share of
//!   the viscous dissipation). `∫P_ω^MLS` and `∫P_B^MLS` are trapezoids over the samples, the
//!   SPH viscous work is the exact RK-weighted integral and `∫P_FS^sub` is its remainder.
//!   References: the linearised-NS enstrophy dissipation `ν∫|ω|² dy` of the mode over its
//!   total viscous dissipation (`omega_share_linear_ns`; `omega_share_error` = |difference|),
//!   and `1 −` that for `fs_share`.
//! * `delta_share`: `∫P_δ dt / ∫ΣP dt` (the δ-term's part of the whole loss);
//!   `ghost_pressure_share` likewise for the free-slip bottom's ghost pressure work (plus the
//!   fluid-pair pressure power, zero up to round-off).
//! * checks: `viscous_power_quadrature_rel_error` (the trapezoid of the sampled step powers
//!   of P_V against its exact integral: how well T/20 samples integrate the MLS terms),
//!   `mls_area_fraction_min` (the smallest MLS quadrature area over λH: the cells left out
//!   near the surface put their vorticity into P_FS^sub), `viscous_power_lattice_ratio`
//!   (see [`VISCOUS_GATE`]).
//!
//! Measured (quick tier, H/Δx = 20, 2 periods; re125/re2000 × eps01/eps04): residual_max
//! 2.3e-5, 2.0e-5, 3.8e-5, 3.4e-5 (≈ 2.4e-5 … 4.6e-5 of the wave's E_M(0)); the SPH viscous
//! loss −2.2 %, −4.2 %, −6.4 %, −7.7 % against linearised NS; omega_share 0.086, 0.099,
//! 0.017, 0.012 against the linearised-NS 0.160 (Re = 125) and 0.036 (Re = 2000): the MLS
//! grid at Δx recovers about half of the enstrophy of the surface layer (√(2ν/ω) = 1.9 Δx at
//! Re = 125, 0.5 Δx at 2000), the rest is in P_FS^sub; delta_share 3.0 %, 2.0 %, 27 %, 23 %:
//! at Re = 2000 the δ-term adds a quarter to the loss and E_M decays 22 % faster than 4νk²
//! (+27 % against linearised NS), the over-damping at low resolution of `standing_wave_re2000`.
//!
//! Plots (finest run): per variant, the cumulative losses stacked (−∫P_ω^MLS, −∫P_B^MLS,
//! −∫P_FS^sub, −∫P_δ, ghost pressure) against E_M(0) − E_M and the linearised-NS loss and
//! enstrophy part; the |relative residual| of the four variants; per variant (all
//! resolutions) E_M/E_M(0) against e^{−4νk²t} and the linearised-NS energy.

use crate::fit;
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, RGBColor, Style};
use crate::reference::StandingWave;
use crate::reference::linear_ns::{LinearNsSample, linear_ns_history};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::CaseSim;
use std::path::Path;

/// The standing-wave energy decomposition case (four variants per resolution).
pub struct StandingWaveEnergy;

/// One of the four (Re, ε) variants.
struct Variant {
    /// Metric suffix and series prefix.
    tag: &'static str,
    /// For titles.
    label: &'static str,
    /// `physics.nu` override (None: the case file's ν, Re = 125).
    nu: Option<&'static str>,
    /// `constants.eps`.
    eps: &'static str,
    /// Linear regime (ε = 0.1): the viscous loss is gated against linearised NS.
    linear: bool,
}

const VARIANTS: [Variant; 4] = [
    Variant {
        tag: "re125_eps01",
        label: "Re = 125, ε = 0.1",
        nu: None,
        eps: "0.1",
        linear: true,
    },
    Variant {
        tag: "re125_eps04",
        label: "Re = 125, ε = 0.4",
        nu: None,
        eps: "0.4",
        linear: false,
    },
    Variant {
        tag: "re2000_eps01",
        label: "Re = 2000, ε = 0.1",
        nu: Some("5.5368e-4"),
        eps: "0.1",
        linear: true,
    },
    Variant {
        tag: "re2000_eps04",
        label: "Re = 2000, ε = 0.4",
        nu: Some("5.5368e-4"),
        eps: "0.4",
        linear: false,
    },
];

/// Budget samples per half period (T/20).
const PER_HALF: usize = 10;
/// The linearised-NS reference is sampled this many times finer (its time integrals).
const LIN_REFINE: usize = 4;
/// Cells of the linearised-NS grid in y (as `standing_wave`).
const LIN_CELLS: usize = 400;
/// Half periods of the quick tier (2 periods).
const QUICK_HALVES: usize = 4;
/// Gate on the largest |relative residual| of the budget (CASES.md §C).
const RESIDUAL_GATE: f64 = 1e-3;

/// Gate on |viscous loss / linearised-NS viscous loss − 1|, quick tier (H/Δx = 20, 2 periods),
/// ε = 0.1, set before any run of this case from the expected discretisation error:
///
/// * the Monaghan–Gingold sum on the lattice for the initial potential field
///   ([`lattice_viscous_ratio`], the a-priori figure, reported as
///   `viscous_power_lattice_ratio`) gives 0.847 of the continuum −2μ∫D:D at H/Δx = 20, 0.934
///   at 50 and 0.966 at 100: 1 − 0.73 kh, first order, because the dissipation of the
///   wave is concentrated within 1/(2k) of the surface and the kernel is truncated there.
///   The orientation of the strain rotates through the field, so the lattice factor of the
///   aligned shear (0.938, `poiseuille`) averages out here (the fit's intercept is 0.998);
///   the O((kh)²) smoothing of the viscous term is inside these figures;
/// * the loss is `∫−P_V dt ≈ (r_V/r)(1 − e^{−r t})` with `r_V` the SPH viscous rate
///   (≈ 0.85 of the linearised-NS rate 1.18 1/s at Re = 125) and `r` the total SPH rate:
///   `r = r_V` gives −6 %, `r` equal to the linearised-NS rate (as `standing_wave` measured
///   at H/Δx = 25) −15 %, `r` 10 % above it −21 %; at Re = 2000 (loss ≈ 10 %, no
///   saturation) the −15 % of the viscous rate shows nearly whole;
/// * 0.25 bounds these; it catches ν halved (≈ −40 %) or the viscous power dropped, but —
///   the loss saturating at Re = 125 — not ν doubled there (≈ +3 %; it does at Re = 2000,
///   ≈ +85 %); `viscous_rate_vs_linear_ns` (reported) sees both.
///
/// Measured after the gate was set (not a reason to move it), H/Δx = 20: −2.2 % at Re = 125,
/// −6.4 % at Re = 2000 (rate form −1.4 %, −4.5 %). The code's P_V of the first step is the
/// a-priori 0.848 of 8νk²E_K, but the central estimate above compared it with the wrong
/// baseline: the linearised-NS dissipation is itself below the potential-flow value (its
/// vortical surface layer cancels the surface shear: −16 % at Re = 125, −4 % at Re = 2000),
/// which the truncated-kernel deficit happens to match at Re = 125 and H/Δx = 20; at
/// Re = 2000 the SPH viscous power stays above the lattice figure (−6.7 % against linearised
/// NS at t = T/20, `viscous_power_early_vs_linear_ns`, and −4.5 % in rate form over the run,
/// where 0.848 of the potential-flow value would be ≈ −12 %): the SPH velocity is not the
/// potential field near the surface (at Re = 125 the first steps' P_V/(8νk²E_K) goes from
/// 0.848 to 0.89 and back to 0.81 by T/20).
pub const VISCOUS_GATE: f64 = 0.25;

fn viscous_gate(tier: Tier, v: &Variant) -> Option<f64> {
    (tier == Tier::Quick && v.linear).then_some(VISCOUS_GATE)
}

/// `P_V^SPH / (−2μ∫D:D)` of the Monaghan–Gingold viscous sum (Gaussian kernel, support 3h,
/// h/Δx = `h_over_dx`, K = 8) on the fluid lattice of the case (cell centres, λ × H periodic in
/// x, no ghosts: the free-slip bottom carries 1/cosh(2kH) ≈ 1/270 of the dissipation density
/// at the surface) for the linear-theory potential velocity at t = 0, whose continuum
/// dissipation is 8νk² E_K. Independent of ν and of the amplitude.
pub fn lattice_viscous_ratio(lambda: f64, depth: f64, divisions: u32, h_over_dx: f64) -> f64 {
    let dx = depth / divisions as f64;
    let h = h_over_dx * dx;
    let k = 2.0 * std::f64::consts::PI / lambda;
    let nx = (lambda / dx).round() as i64;
    let ny = divisions as i64;
    let c = 1.0 / (std::f64::consts::PI * h * h * (1.0 - 10.0 * (-9.0f64).exp()));
    let vel = |i: i64, j: i64| {
        let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
        (
            -(k * y).cosh() * (k * x).sin(),
            (k * y).sinh() * (k * x).cos(),
        )
    };
    let reach = (3.0 * h / dx).ceil() as i64;
    let (mut pv, mut ek) = (0.0, 0.0);
    let vol = dx * dx;
    for i in 0..nx {
        for j in 0..ny {
            let (ua, va) = vel(i, j);
            ek += 0.5 * (ua * ua + va * va) * vol;
            for di in -reach..=reach {
                for dj in -reach..=reach {
                    let jj = j + dj;
                    let r2 = ((di * di + dj * dj) as f64) * dx * dx;
                    if (di == 0 && dj == 0) || jj < 0 || jj >= ny || r2 >= 9.0 * h * h {
                        continue;
                    }
                    let (ub, vb) = vel((i + di).rem_euclid(nx), jj);
                    let proj = (ub - ua) * di as f64 * dx + (vb - va) * dj as f64 * dx;
                    let f = -2.0 * c / (h * h) * (-r2 / (h * h)).exp();
                    // −(ν/2) π_ij (u_j − u_i)·∇_iW V² with π = K (du·dr)/r², ∇_iW = −F dr.
                    pv += 0.5 * 8.0 * f * proj * proj / r2 * vol * vol;
                }
            }
        }
    }
    pv / (-8.0 * k * k * ek)
}

/// Trapezoid integral of `f` over `t`.
fn trapezoid(t: &[f64], f: &[f64]) -> f64 {
    t.windows(2)
        .zip(f.windows(2))
        .map(|(t, f)| 0.5 * (f[0] + f[1]) * (t[1] - t[0]))
        .sum()
}

/// Running trapezoid integral of `f` over `t` (0 at the first sample).
fn cumulative(t: &[f64], f: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(t.len());
    let mut acc = 0.0;
    out.push(0.0);
    for k in 1..t.len() {
        acc += 0.5 * (f[k] + f[k - 1]) * (t[k] - t[k - 1]);
        out.push(acc);
    }
    out
}

/// Decay rate (1/s, positive for decay) of `e` at `t`, NaN when the fit is undefined.
fn rate(t: &[f64], e: &[f64]) -> f64 {
    fit::exponential_rate(t, e).map_or(f64::NAN, |s| -s)
}

/// One budget sample.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    /// E_K + ΔE_P + ΔE_C (J/m).
    em: f64,
    residual_rel: f64,
    /// Residual (J/m) and its normalising energy.
    residual: f64,
    scale: f64,
    /// MLS powers (W/m).
    p_omega: f64,
    p_bulk: f64,
    /// SPH viscous power P_V + P_ghost,v of the last step (W/m).
    p_v: f64,
    /// Integrals since t = 0 (J/m): viscous (P_V + P_ghost,v), δ, the rest, all.
    w_v: f64,
    w_delta: f64,
    w_other: f64,
    w_total: f64,
    mls_area: f64,
}

impl Sample {
    /// Every field NaN: the end state of a run that took no sample.
    const NAN: Self = Self {
        t: f64::NAN,
        em: f64::NAN,
        residual_rel: f64::NAN,
        residual: f64::NAN,
        scale: f64::NAN,
        p_omega: f64::NAN,
        p_bulk: f64::NAN,
        p_v: f64::NAN,
        w_v: f64::NAN,
        w_delta: f64::NAN,
        w_other: f64::NAN,
        w_total: f64::NAN,
        mls_area: f64::NAN,
    };
}

/// What one variant produced.
struct Outcome {
    metrics: Vec<Metric>,
    series: Vec<(String, Curve)>,
    particles: usize,
    steps: u64,
    wall_s: f64,
    dx: f64,
}

fn sets(v: &Variant) -> Vec<(&'static str, &'static str)> {
    let mut s = vec![("output.energy", "on"), ("constants.eps", v.eps)];
    if let Some(nu) = v.nu {
        s.push(("physics.nu", nu));
    }
    s
}

fn run_variant(v: &Variant, tier: Tier, divisions: u32) -> anyhow::Result<Outcome> {
    let mut s = CaseSim::start_with("standing_wave", divisions, &sets(v))?
        .named(format!("standing_wave_energy {}", v.tag));
    let cfg = s.fluid().config().clone();
    let w = StandingWave {
        lambda: s.constant("lam", 1.0),
        depth: s.constant("H", 0.5),
        amplitude: 0.5 * s.constant("eps", 0.1) * s.constant("H", 0.5),
        g: s.constant("g", 9.81),
        nu: cfg.nu,
    };
    let half = 0.5 * w.period();
    let halves = match tier {
        Tier::Quick => QUICK_HALVES,
        Tier::Full => (s.end_time / half).round() as usize,
    };
    let mut rows: Vec<Sample> = Vec::with_capacity(halves * PER_HALF + 1);
    let mut start: Option<(f64, f64)> = None;
    let times = (0..=halves * PER_HALF).map(|j| j as f64 * half / PER_HALF as f64);
    let sampling = s.sample(times, |s, _, t| {
        let r = s.energy_row()?;
        let (p0, c0) = *start.get_or_insert((r.potential, r.compressible));
        let mls = r
            .mls
            .as_ref()
            .ok_or_else(|| anyhow::anyhow!("the energy row has no MLS decomposition"))?;
        let i = &r.integrals;
        rows.push(Sample {
            t,
            em: r.kinetic + (r.potential - p0) + (r.compressible - c0),
            residual_rel: r.relative_residual(),
            residual: r.residual,
            scale: r.scale,
            p_omega: mls.p_omega,
            p_bulk: mls.p_bulk,
            p_v: r.viscous_total(),
            w_v: i.viscous + i.ghost_viscous,
            w_delta: i.delta,
            w_other: i.ghost_pressure + i.pressure_fluid,
            w_total: i.total(),
            mls_area: mls.area,
        });
        Ok(())
    });
    // A run that stopped before its first sample: NaN metrics.
    let e0 = rows.first().map_or(f64::NAN, |r| r.em);
    let end = rows.last().copied().unwrap_or(Sample::NAN);
    let t: Vec<f64> = rows.iter().map(|r| r.t).collect();
    let col = |f: fn(&Sample) -> f64| -> Vec<f64> { rows.iter().map(f).collect() };

    // Linearised Navier–Stokes reference, LIN_REFINE times finer than the samples.
    let lin: Vec<LinearNsSample> = linear_ns_history(&w, halves, PER_HALF * LIN_REFINE, LIN_CELLS);
    let lt: Vec<f64> = lin.iter().map(|s| s.t).collect();
    let le: Vec<f64> = lin.iter().map(|s| s.energy).collect();
    let l_ens: Vec<f64> = lin.iter().map(|s| s.enstrophy_dissipation).collect();
    let l_dis: Vec<f64> = lin.iter().map(|s| s.dissipation).collect();
    let lin_loss = 1.0 - le.last().copied().unwrap_or(f64::NAN);
    let lin_ens_int = trapezoid(&lt, &l_ens);
    let lin_dis_int = trapezoid(&lt, &l_dis);
    let omega_ref = lin_ens_int / lin_dis_int;
    let lin_rate_v = lin_loss / trapezoid(&lt, &le);

    // Decay rate at the flat instants n ≥ 1, leading positive samples.
    let tn: Vec<f64> = t.iter().step_by(PER_HALF).copied().collect();
    let en: Vec<f64> = rows.iter().step_by(PER_HALF).map(|r| r.em).collect();
    let ln: Vec<f64> = le.iter().step_by(PER_HALF * LIN_REFINE).copied().collect();
    let positive = 1 + en.iter().skip(1).take_while(|e| **e > 0.0).count();
    let (r_sim, r_lin) = if positive >= 3 {
        (
            rate(&tn[1..positive], &en[1..positive]),
            rate(&tn[1..positive], &ln[1..positive]),
        )
    } else {
        (f64::NAN, f64::NAN)
    };
    let r_ref = w.energy_decay_rate();

    // Viscous loss and its parts.
    let w_v = end.w_v;
    let loss_v = -w_v / e0;
    let rate_v = -w_v / trapezoid(&t, &col(|r| r.em));
    let i_omega = trapezoid(&t, &col(|r| r.p_omega));
    let i_bulk = trapezoid(&t, &col(|r| r.p_bulk));
    let i_fs = w_v - i_omega - i_bulk;
    let quad = if rows.len() > 2 {
        trapezoid(&t[1..], &col(|r| r.p_v)[1..]) / (end.w_v - rows[1].w_v) - 1.0
    } else {
        f64::NAN
    };
    let residual_max = rows
        .iter()
        .map(|r| r.residual_rel.abs())
        .fold(0.0, f64::max);
    let residual_wave = rows.iter().map(|r| r.residual.abs()).fold(0.0, f64::max) / e0;
    // SPH viscous power of the first sampled step (t = T/20) against the linearised-NS
    // dissipation then: the a-priori lattice ratio before the flows part.
    let early = rows
        .get(1)
        .map_or(f64::NAN, |r| -r.p_v / e0 / l_dis[LIN_REFINE] - 1.0);
    let area_min = rows
        .iter()
        .map(|r| r.mls_area)
        .fold(f64::INFINITY, f64::min)
        / (w.lambda * w.depth);
    let rel = |a: f64, b: f64| a / b - 1.0;
    let name = |n: &str| format!("{n}_{}", v.tag);
    let metrics = vec![
        Metric::completed_as(&name("completed"), sampling.completed()),
        Metric::report(&name("reynolds"), w.reynolds(), None, ""),
        Metric::report(&name("t_end"), end.t, None, "s"),
        Metric::gated(
            &name("residual_max"),
            residual_max,
            Some(0.0),
            Some(RESIDUAL_GATE),
            Bound::Below,
            "",
        ),
        Metric::report(&name("residual_end"), end.residual_rel, Some(0.0), ""),
        Metric::report(
            &name("residual_max_over_wave_energy"),
            residual_wave,
            Some(0.0),
            "",
        ),
        Metric::report(
            &name("residual_scale_over_wave_energy"),
            end.scale / e0,
            None,
            "",
        ),
        Metric::report(&name("decay_rate"), r_sim, Some(r_ref), "1/s"),
        Metric::report(
            &name("decay_rate_rel_error"),
            rel(r_sim, r_ref).abs(),
            Some(0.0),
            "",
        ),
        Metric::report(
            &name("decay_rate_signed_rel_error"),
            rel(r_sim, r_ref),
            Some(0.0),
            "",
        ),
        Metric::report(&name("decay_rate_linear_ns"), r_lin, Some(r_ref), "1/s"),
        Metric::report(
            &name("decay_rate_rel_error_vs_linear_ns"),
            rel(r_sim, r_lin),
            Some(0.0),
            "",
        ),
        Metric::report(
            &name("decay_fit_last_n"),
            (positive - 1) as f64,
            Some(halves as f64),
            "",
        ),
        Metric::report(
            &name("energy_end_over_e0"),
            end.em / e0,
            Some(1.0 - lin_loss),
            "",
        ),
        Metric::report(&name("viscous_loss_over_e0"), loss_v, Some(lin_loss), ""),
        Metric::gated(
            &name("viscous_vs_linear_ns"),
            rel(loss_v, lin_loss).abs(),
            Some(0.0),
            viscous_gate(tier, v),
            Bound::Below,
            "",
        ),
        Metric::report(
            &name("viscous_vs_linear_ns_signed"),
            rel(loss_v, lin_loss),
            Some(0.0),
            "",
        ),
        Metric::report(&name("viscous_rate"), rate_v, Some(lin_rate_v), "1/s"),
        Metric::report(
            &name("viscous_rate_vs_linear_ns"),
            rel(rate_v, lin_rate_v),
            Some(0.0),
            "",
        ),
        Metric::report(
            &name("viscous_power_lattice_ratio"),
            lattice_viscous_ratio(w.lambda, w.depth, divisions, cfg.h / s.dx),
            Some(1.0),
            "",
        ),
        Metric::report(
            &name("viscous_power_early_vs_linear_ns"),
            early,
            Some(0.0),
            "",
        ),
        Metric::report(&name("omega_share"), i_omega / w_v, Some(omega_ref), ""),
        Metric::report(&name("omega_share_linear_ns"), omega_ref, None, ""),
        Metric::report(
            &name("omega_share_error"),
            (i_omega / w_v - omega_ref).abs(),
            Some(0.0),
            "",
        ),
        Metric::report(&name("fs_share"), i_fs / w_v, Some(1.0 - omega_ref), ""),
        Metric::report(&name("bulk_share"), i_bulk / w_v, Some(0.0), ""),
        Metric::report(&name("delta_share"), end.w_delta / end.w_total, None, ""),
        Metric::report(
            &name("ghost_pressure_share"),
            end.w_other / end.w_total,
            Some(0.0),
            "",
        ),
        Metric::report(
            &name("total_loss_over_e0"),
            -end.w_total / e0,
            Some(lin_loss),
            "",
        ),
        Metric::report(
            &name("linear_ns_dissipation_closure"),
            rel(lin_dis_int, lin_loss),
            Some(0.0),
            "",
        ),
        Metric::report(
            &name("viscous_power_quadrature_rel_error"),
            quad,
            Some(0.0),
            "",
        ),
        Metric::report(&name("mls_area_fraction_min"), area_min, Some(1.0), ""),
    ];

    // Series, energies over E_M(0).
    let tag = v.tag;
    let norm = |f: &[f64], sign: f64| -> Vec<f64> { f.iter().map(|x| sign * x / e0).collect() };
    let cum_omega = norm(&cumulative(&t, &col(|r| r.p_omega)), -1.0);
    let cum_bulk = norm(&cumulative(&t, &col(|r| r.p_bulk)), -1.0);
    let cum_v = norm(&col(|r| r.w_v), -1.0);
    let cum_delta = norm(&col(|r| r.w_delta), -1.0);
    let cum_total = norm(&col(|r| r.w_total), -1.0);
    let stack = |parts: &[&Vec<f64>]| -> Curve {
        (0..t.len())
            .map(|k| (t[k], parts.iter().map(|p| p[k]).sum()))
            .collect()
    };
    let cum_fs: Vec<f64> = (0..t.len())
        .map(|k| cum_v[k] - cum_omega[k] - cum_bulk[k])
        .collect();
    let cum_other: Vec<f64> = (0..t.len())
        .map(|k| cum_total[k] - cum_v[k] - cum_delta[k])
        .collect();
    let lin_cum_ens = cumulative(&lt, &l_ens);
    let series = vec![
        (
            format!("{tag}/energy"),
            rows.iter().map(|r| (r.t, r.em / e0)).collect(),
        ),
        (
            format!("{tag}/reference"),
            t.iter().map(|x| (*x, (-r_ref * x).exp())).collect(),
        ),
        (
            format!("{tag}/linear_ns"),
            lt.iter().copied().zip(le.iter().copied()).collect(),
        ),
        (
            format!("{tag}/residual"),
            rows.iter().map(|r| (r.t, r.residual_rel.abs())).collect(),
        ),
        (format!("{tag}/stack_omega"), stack(&[&cum_omega])),
        (format!("{tag}/stack_bulk"), stack(&[&cum_omega, &cum_bulk])),
        (
            format!("{tag}/stack_fs"),
            stack(&[&cum_omega, &cum_bulk, &cum_fs]),
        ),
        (
            format!("{tag}/stack_delta"),
            stack(&[&cum_omega, &cum_bulk, &cum_fs, &cum_delta]),
        ),
        (
            format!("{tag}/stack_other"),
            stack(&[&cum_omega, &cum_bulk, &cum_fs, &cum_delta, &cum_other]),
        ),
        (
            format!("{tag}/loss"),
            rows.iter().map(|r| (r.t, 1.0 - r.em / e0)).collect(),
        ),
        (
            format!("{tag}/linear_ns_loss"),
            lt.iter().zip(&le).map(|(x, e)| (*x, 1.0 - e)).collect(),
        ),
        (
            format!("{tag}/linear_ns_omega"),
            lt.iter().copied().zip(lin_cum_ens).collect(),
        ),
    ];
    Ok(Outcome {
        metrics,
        series,
        particles: s.particles(),
        steps: s.steps(),
        wall_s: s.wall_s(),
        dx: s.dx,
    })
}

fn stacked_plot(v: &Variant, r: &Run, dir: &Path) -> anyhow::Result<Option<Plot>> {
    let get = |k: &str| r.series.get(&format!("{}/{k}", v.tag)).cloned();
    let Some(loss) = get("loss") else {
        return Ok(None);
    };
    let mut c = Chart::new(
        &format!(
            "standing_wave_energy: cumulative losses, {}, H/Δx = {}",
            v.label, r.divisions
        ),
        "t (s)",
        "energy lost / E_M(0)",
    );
    c.legend = Legend::UpperLeft;
    let parts = [
        ("stack_omega", "−∫P_ω^MLS"),
        ("stack_bulk", "+ (−∫P_B^MLS)"),
        ("stack_fs", "+ (−∫P_FS^sub) = −∫P_V^SPH"),
        ("stack_delta", "+ (−∫P_δ)"),
        ("stack_other", "+ ghost pressure = −∫ΣP"),
    ];
    for (k, (key, label)) in parts.iter().enumerate() {
        if let Some(s) = get(key) {
            c = c.with(label, s, plot::palette(k), Style::Line);
        }
    }
    c = c.with("E_M(0) − E_M", loss, plot::REFERENCE, Style::Points);
    if let Some(s) = get("linear_ns_loss") {
        c = c.with(
            "linearised NS: loss",
            s,
            RGBColor(128, 128, 128),
            Style::Line,
        );
    }
    if let Some(s) = get("linear_ns_omega") {
        c = c.with(
            "linearised NS: ν∫ω² part",
            s,
            RGBColor(190, 190, 190),
            Style::Line,
        );
    }
    let file = format!("standing_wave_energy_{}_losses.png", v.tag);
    plot::draw(&dir.join(&file), &c)?;
    Ok(Some(Plot {
        file,
        caption: format!(
            "standing_wave_energy, {}, H/Δx = {}: cumulative losses over E_M(0), stacked \
             (enstrophy and bulk parts of the SPH viscous loss from the MLS grid, the \
             free-surface part as the remainder, then δ and ghost pressure), against \
             E_M(0) − E_M and the linearised Navier–Stokes loss and its enstrophy part",
            v.label, r.divisions
        ),
    }))
}

fn energy_plot(v: &Variant, runs: &[Run], dir: &Path) -> anyhow::Result<Option<Plot>> {
    let key = format!("{}/energy", v.tag);
    if !runs.iter().any(|r| r.series.contains_key(&key)) {
        return Ok(None);
    }
    let mut c = Chart::new(
        &format!("standing_wave_energy: mechanical energy, {}", v.label),
        "t (s)",
        "E_M / E_M(0)",
    );
    // Log axis where the wave loses most of its energy (Re = 125), linear otherwise.
    let lowest = runs
        .iter()
        .filter_map(|r| r.series.get(&key))
        .flatten()
        .map(|p| p.1)
        .filter(|e| *e > 0.0)
        .fold(1.0, f64::min);
    c.log_y = lowest < 0.5;
    c.legend = Legend::LowerLeft;
    // The references of the run with the longest record.
    if let Some(r) = runs
        .iter()
        .filter(|r| r.series.contains_key(&key))
        .max_by(|a, b| {
            let end = |r: &Run| r.series[&key].last().map_or(0.0, |p| p.0);
            end(a).total_cmp(&end(b))
        })
    {
        if let Some(s) = r.series.get(&format!("{}/reference", v.tag)) {
            c = c.with("e^(−4νk²t)", s.clone(), plot::REFERENCE, Style::Line);
        }
        if let Some(s) = r.series.get(&format!("{}/linear_ns", v.tag)) {
            c = c.with(
                "linearised Navier–Stokes",
                s.clone(),
                RGBColor(128, 128, 128),
                Style::Line,
            );
        }
    }
    c = c.with_runs(runs, &key, |n| format!("δ-SPH, H/Δx = {n}"), Style::Line);
    let file = format!("standing_wave_energy_{}_energy.png", v.tag);
    plot::draw(&dir.join(&file), &c)?;
    Ok(Some(Plot {
        file,
        caption: format!(
            "standing_wave_energy, {}: E_M/E_M(0) (on a log axis where it falls below 0.5, \
             non-positive samples not drawn) against e^(−4νk²t) and the linearised Navier–Stokes energy",
            v.label
        ),
    }))
}

fn residual_plot(r: &Run, dir: &Path) -> anyhow::Result<Option<Plot>> {
    let mut c = Chart::new(
        &format!(
            "standing_wave_energy: budget residual, H/Δx = {}",
            r.divisions
        ),
        "t (s)",
        "|relative residual|",
    );
    c.log_y = true;
    c.legend = Legend::UpperRight;
    let mut any = false;
    for (k, v) in VARIANTS.iter().enumerate() {
        if let Some(s) = r.series.get(&format!("{}/residual", v.tag)) {
            c = c.with(v.label, s.clone(), plot::palette(k), Style::Line);
            any = true;
        }
    }
    if !any {
        return Ok(None);
    }
    c = c.with(
        "gate",
        VARIANTS
            .iter()
            .find_map(|v| r.series.get(&format!("{}/residual", v.tag)))
            .map(|s| {
                vec![
                    (s.first().map_or(0.0, |p| p.0), RESIDUAL_GATE),
                    (s.last().map_or(1.0, |p| p.0), RESIDUAL_GATE),
                ]
            })
            .unwrap_or_default(),
        plot::REFERENCE,
        Style::Line,
    );
    let file = "standing_wave_energy_residual.png".to_string();
    plot::draw(&dir.join(&file), &c)?;
    Ok(Some(Plot {
        file,
        caption: format!(
            "standing_wave_energy, H/Δx = {}: |ΔE_K + ΔE_P + ΔE_C − ∫ΣP dt| over the budget's \
             scale, the four variants, against the 1e-3 gate",
            r.divisions
        ),
    }))
}

const ERRORS: &[&str] = &[
    "viscous_vs_linear_ns_re125_eps01",
    "viscous_vs_linear_ns_re2000_eps01",
    "omega_share_error_re125_eps01",
    "omega_share_error_re2000_eps01",
];

impl ValidationCase for StandingWaveEnergy {
    fn id(&self) -> &'static str {
        "standing_wave_energy"
    }

    fn title(&self) -> &'static str {
        "Energy decomposition of the viscous standing wave (case file `standing_wave`), \
         Re ∈ {125, 2000} × ε ∈ {0.1, 0.4}: closed δ-SPH budget, SPH viscous loss against \
         the linearised Navier–Stokes loss, its enstrophy (MLS) and free-surface shares, the \
         δ share, decay of E_M against 4νk²."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![20],
            Tier::Full => vec![50, 100, 200],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        ERRORS
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let mut run = Run {
            divisions,
            ..Default::default()
        };
        for v in &VARIANTS {
            match run_variant(v, tier, divisions) {
                Ok(o) => {
                    run.particles = run.particles.max(o.particles);
                    run.steps += o.steps;
                    run.wall_s += o.wall_s;
                    run.dx = o.dx;
                    run.metrics.extend(o.metrics);
                    run.series.extend(o.series);
                }
                Err(e) => {
                    let msg = crate::harness::error_chain(&e);
                    eprintln!("standing_wave_energy N={divisions:<4} {}: {msg}", v.tag);
                    run.metrics
                        .push(Metric::completed_as(&format!("completed_{}", v.tag), false));
                }
            }
        }
        if run.dx == 0.0 {
            anyhow::bail!("no variant completed");
        }
        Ok(run)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut out = Vec::new();
        if let Some(finest) = runs.iter().max_by_key(|r| r.divisions) {
            for v in &VARIANTS {
                out.extend(stacked_plot(v, finest, dir)?);
            }
            out.extend(residual_plot(finest, dir)?);
        }
        for v in &VARIANTS {
            out.extend(energy_plot(v, runs, dir)?);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_viscous_ratio_is_first_order_in_kh() {
        // The a-priori figures of VISCOUS_GATE.
        let r20 = lattice_viscous_ratio(1.0, 0.5, 20, 1.33);
        let r50 = lattice_viscous_ratio(1.0, 0.5, 50, 1.33);
        assert!((r20 - 0.847).abs() < 0.005, "{r20}");
        assert!((r50 - 0.934).abs() < 0.005, "{r50}");
    }

    #[test]
    fn trapezoids_integrate_a_line_exactly() {
        let t = [0.0, 0.5, 1.5, 2.0];
        let f: Vec<f64> = t.iter().map(|x| 2.0 * x + 1.0).collect();
        assert!((trapezoid(&t, &f) - 6.0).abs() < 1e-14);
        let c = cumulative(&t, &f);
        assert_eq!(c.len(), 4);
        assert!((c[3] - 6.0).abs() < 1e-14 && c[0] == 0.0);
    }

    #[test]
    fn variants_cover_both_reynolds_and_steepness() {
        let tags: Vec<&str> = VARIANTS.iter().map(|v| v.tag).collect();
        assert_eq!(
            tags,
            ["re125_eps01", "re125_eps04", "re2000_eps01", "re2000_eps04"]
        );
        assert!(VARIANTS.iter().all(|v| v.linear == (v.eps == "0.1")));
        assert_eq!(viscous_gate(Tier::Full, &VARIANTS[0]), None);
        assert_eq!(viscous_gate(Tier::Quick, &VARIANTS[1]), None);
        assert_eq!(viscous_gate(Tier::Quick, &VARIANTS[2]), Some(VISCOUS_GATE));
    }
}
