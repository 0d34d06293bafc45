//! `tank_roll` (issue 18 item 2; thesis §11.4.2): the tank of `pendulum_tld` in prescribed
//! roll about the pendulum's pivot, `cases/tank_roll.ron`, and the moment of the liquid on it
//! against the linear shallow-water theory of Verhagen & van Wijngaarden (1965, §2),
//! [`crate::reference::shallow_roll`].
//!
//! The roll law θ(t) = Θ (1 − e^{−(t/τ)²}) sin ωt (τ = `ramp_periods` periods) is evaluated
//! here from the case file's constants and checked against the solid's own pose at every
//! sample (`roll_law_mismatch`, so the reference is driven by the motion the simulation had).
//! The reference moment is the modal history of the same θ(t) from rest (the start-up's free
//! modes included; the slow ramp keeps them below 1e-4 of the forced response), shallow-water
//! modes, 60 of them.
//!
//! Per point ω/ω1 (ω1 = √(g k1 tanh k1 h), the liquid's first sloshing frequency), over the
//! last [`WINDOW`] periods of [`PERIODS`]:
//! * `gain_error_*`: the in-phase first harmonic of the simulated moment about the pivot
//!   (M ≈ Θ (R sin ωt + Q cos ωt)), R_sph, against the reference's on the same window,
//!   (R_sph − R_ref)/|R_ref|, gated at [`GAIN_GATE`] in magnitude from h/Δx = [`GATED_FROM`];
//! * `phase_error_deg_*`: the phase of the simulated first harmonic minus the reference's
//!   (both near 0° or 180°: the linear inviscid response is in phase or in anti-phase), gated
//!   at [`PHASE_GATE_DEG`] from the same resolution;
//! * `gain_*` (R_sph, N·m/m/rad) beside the closed-form steady R(ω), and
//!   `gain_dispersive_error_*`, the same error against the finite-depth modes (reported: the
//!   size of the long-wave approximation at h/L = 0.05, 0.3–2.4 % at these frequencies);
//! * `rms_error_*`: RMS(M_sph − M_ref)/RMS(M_ref) over the window (reported);
//! * `completed_*`, `wall_s_*`.
//!
//! The theory is linear and inviscid: it holds away from resonance (its non-linear part, the
//! travelling jump near ω1, is not implemented) and at small amplitude (Θ = 0.003 rad: the
//! wave at the walls stays under 0.1 h). Quick tier: ω/ω1 = 0.75 at h/Δx = 10. Full tier:
//! ω/ω1 ∈ {0.5, 0.75, 1.25, 1.5} at h/Δx ∈ {6, 10, 14}.
//!
//! Measured (full tier, 2026-12-24, 38 min): gain error 4.3 %, 7.2 %, 0.4 %, 0.6 % at
//! h/Δx = 6, 1.4 %, 1.7 %, 0.2 %, 3.7 % at 10 and 0.2 %, 0.3 %, 1.6 %, 4.7 % at 14
//! (ω/ω1 = 0.5, 0.75, 1.25, 1.5); phase error ≤ 6.3° at 6, ≤ 2.1° at 10, ≤ 1.8° at 14. At
//! 1.5 ω1 marea converges 4.7 % from the shallow-water theory and 3.3 % from the finite-depth
//! modes: the gate there is at the long-wave approximation's own accuracy (docs/STUDIES.md).

use crate::cases::sloshing_shallow::sway_omega;
use crate::curve::first_harmonic;
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::reference::shallow_roll::{RampedRoll, ShallowRoll};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::CaseSim;
use std::f64::consts::TAU;
use std::path::Path;

/// The forced-roll case.
pub struct TankRoll;

/// Excitation periods of a run, and the last ones analysed.
const PERIODS: usize = 12;
const WINDOW: usize = 4;
/// Samples per period.
const SAMPLES_PER_PERIOD: usize = 40;
/// Reference steps per sample.
const SUBSTEPS: usize = 25;
/// Odd modes of the reference.
const MODES: usize = 60;
/// Gates: in-phase gain within 5 % of the theory, phase within 5°. The long-wave
/// approximation itself is worth 0.3–2.4 % here (`gain_dispersive_error_*`).
const GAIN_GATE: f64 = 0.05;
const PHASE_GATE_DEG: f64 = 5.0;
/// The gates apply from this h/Δx: with six particles over the depth the gain is 7.2 % low
/// at 0.75 ω1 and the phase 6.3° off at 1.25 ω1 (measured 2026-12-24; reported there).
const GATED_FROM: u32 = 10;

/// The ω/ω1 of a tier.
fn ratios(tier: Tier) -> Vec<f64> {
    match tier {
        Tier::Quick => vec![0.75],
        Tier::Full => vec![0.5, 0.75, 1.25, 1.5],
    }
}

/// Wraps an angle difference into (−180°, 180°].
fn wrap_deg(d: f64) -> f64 {
    let w = (d + 180.0).rem_euclid(360.0) - 180.0;
    if w <= -180.0 { w + 360.0 } else { w }
}

impl ValidationCase for TankRoll {
    fn id(&self) -> &'static str {
        "tank_roll"
    }

    fn title(&self) -> &'static str {
        "Tank in forced roll (pendulum_tld's tank, h/L = 0.05, Θ = 0.003 rad): moment of the \
         liquid about the pivot against the linear shallow-water theory of Verhagen & van \
         Wijngaarden 1965 away from resonance (gain within 5 %, phase within 5°)"
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![10],
            Tier::Full => vec![6, 10, 14],
        }
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let mut metrics = Vec::new();
        let mut series = std::collections::BTreeMap::new();
        let (mut steps, mut wall, mut dx, mut particles) = (0u64, 0.0f64, f64::NAN, 0usize);
        let mut gains: Curve = Vec::new();
        let mut gains_ref: Curve = Vec::new();
        let gated = divisions >= GATED_FROM;
        let mut mismatch = 0.0f64;
        let mut curve_theory: Curve = Vec::new();
        for ratio in ratios(tier) {
            let lab = format!("{ratio:.2}");
            let r = ratio.to_string();
            // ω and the run's length from the case file's constants, before the build (the
            // case's own end time is for 0.75 ω1).
            let path = crate::sim::workspace_root().join("cases/tank_roll.ron");
            let case = marea_case::Case::load(&path)?;
            let constant = |name: &str| {
                case.constants.get(name).copied().ok_or_else(|| {
                    anyhow::anyhow!("tank_roll: {} has no constant `{name}`", path.display())
                })
            };
            let (depth, big_l) = (constant("depth")?, constant("L")?);
            let (amp, ramp_periods) = (constant("roll_amp")?, constant("ramp_periods")?);
            let (gx, gy) = case.physics.gravity;
            let g = gx.hypot(gy);
            let w = sway_omega(depth, big_l, ratio, g);
            let period = TAU / w;
            let law = RampedRoll {
                amplitude: amp,
                omega: w,
                tau: ramp_periods * period,
            };
            let end = PERIODS as f64 * period;
            let end_s = format!("{end}");
            let mut s = CaseSim::start_with(
                self.id(),
                divisions,
                &[("constants.omega_ratio", &r), ("end_time", &end_s)],
            )?
            .named(format!("{} {lab}", self.id()));
            let pivot = s
                .sim()
                .walls()
                .ok_or_else(|| anyhow::anyhow!("tank_roll: the case has no walls"))?
                .reference_at(0, 0.0);
            // The still floor is y = 0 in the case; the pivot's depth below it is z_p.
            let theory = ShallowRoll {
                length: big_l,
                depth,
                pivot_below_floor: -pivot.y,
                rho: s.fluid().config().rho0,
                g,
            };
            if curve_theory.is_empty() {
                // The theory's gain over its quasi-static value, clipped near resonances.
                let q = theory.quasi_static_gain();
                let w1 = sway_omega(depth, big_l, 1.0, g);
                curve_theory = (0..=360)
                    .map(|i| 0.05 + 1.75 * i as f64 / 360.0)
                    .filter(|r| (r - 1.0).abs() > 0.01)
                    .map(|r| (r, theory.gain(r * w1) / q))
                    .filter(|p| p.1.abs() < 4.0)
                    .collect();
            }
            let n = PERIODS * SAMPLES_PER_PERIOD;
            let mut moment: Curve = Vec::with_capacity(n + 1);
            let times = (0..=n).map(|k| end * k as f64 / n as f64);
            let sampling = s.sample(times, |s, _, t| {
                let sim = s.sim();
                let m = sim.solid_loads().first().map_or(f64::NAN, |l| l.torque());
                if let Some(walls) = sim.walls() {
                    let angle = walls.frame_at(0, t).rotation.angle();
                    mismatch = mismatch.max((angle - law.at(t)[0]).abs() / amp);
                }
                moment.push((t, m));
                Ok(())
            });
            let dt = period / (SAMPLES_PER_PERIOD * SUBSTEPS) as f64;
            let history = |dispersive| -> Curve {
                theory
                    .moment_history(
                        |t| {
                            let [th, _, acc] = law.at(t);
                            (th, acc)
                        },
                        dt,
                        n * SUBSTEPS,
                        MODES,
                        dispersive,
                    )
                    .into_iter()
                    .enumerate()
                    .step_by(SUBSTEPS)
                    .map(|(k, m)| (k as f64 * dt, m))
                    .collect()
            };
            let (reference, dispersive) = (history(false), history(true));
            let t0 = end - WINDOW as f64 * period;
            // In-phase part R = amp cos φ of M ≈ amp sin(ωt − φ), per radian of roll.
            let harmonic = |c: &Curve| {
                let (a, phi) = first_harmonic(c, w, t0, end);
                (a * phi.cos() / amp, phi.to_degrees())
            };
            let (r_sph, phi_sph) = harmonic(&moment);
            let (r_ref, phi_ref) = harmonic(&reference);
            let (r_disp, _) = harmonic(&dispersive);
            let rms = |c: &Curve| {
                let v: Vec<f64> = c.iter().filter(|p| p.0 >= t0 - 1e-9).map(|p| p.1).collect();
                (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
            };
            let diff: Curve = moment
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a.0, a.1 - b.1))
                .collect();
            let done = sampling.completed() && moment.len() == reference.len();
            metrics.push(Metric::completed_as(&format!("completed_{lab}"), done));
            metrics.push(Metric::gated(
                &format!("gain_error_{lab}"),
                ((r_sph - r_ref) / r_ref.abs()).abs(),
                Some(0.0),
                gated.then_some(GAIN_GATE),
                Bound::Below,
                "",
            ));
            metrics.push(Metric::gated(
                &format!("phase_error_deg_{lab}"),
                wrap_deg(phi_sph - phi_ref).abs(),
                Some(0.0),
                gated.then_some(PHASE_GATE_DEG),
                Bound::Below,
                "°",
            ));
            metrics.push(Metric::report(
                &format!("gain_{lab}"),
                r_sph,
                Some(theory.gain(w)),
                "N·m/m/rad",
            ));
            metrics.push(Metric::report(
                &format!("gain_dispersive_error_{lab}"),
                (r_sph - r_disp) / r_disp.abs(),
                Some(0.0),
                "",
            ));
            metrics.push(Metric::report(
                &format!("rms_error_{lab}"),
                if done {
                    rms(&diff) / rms(&reference)
                } else {
                    f64::NAN
                },
                Some(0.0),
                "",
            ));
            metrics.push(Metric::report(
                &format!("wall_s_{lab}"),
                s.wall_s(),
                None,
                "s",
            ));
            gains.push((ratio, r_sph / theory.quasi_static_gain()));
            gains_ref.push((ratio, r_ref / theory.quasi_static_gain()));
            series.insert(
                format!("moment_{lab}"),
                moment.iter().map(|p| (p.0 / period, p.1 / amp)).collect(),
            );
            series.insert(
                format!("reference_{lab}"),
                reference
                    .iter()
                    .map(|p| (p.0 / period, p.1 / amp))
                    .collect(),
            );
            steps += s.steps();
            wall += s.wall_s();
            dx = s.dx;
            particles = s.particles();
        }
        metrics.push(Metric::gated(
            "roll_law_mismatch",
            mismatch,
            Some(0.0),
            Some(1e-9),
            Bound::Below,
            "",
        ));
        series.insert("gain".into(), gains);
        series.insert("gain_reference".into(), gains_ref);
        series.insert("gain_theory".into(), curve_theory);
        Ok(Run {
            divisions,
            dx,
            particles,
            steps,
            wall_s: wall,
            metrics,
            series,
            snapshot: Vec::new(),
        })
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut out = Vec::new();
        let Some(last) = runs.last() else {
            return Ok(out);
        };
        // The steady theory, in two branches (below and above ω1).
        let theory = last.series.get("gain_theory").cloned().unwrap_or_default();
        let (below, above): (Curve, Curve) = theory.into_iter().partition(|p| p.0 < 1.0);
        let mut chart = Chart::new(
            "tank_roll: moment of the liquid per radian of roll, over its quasi-static value",
            "ω / ω1",
            "R / R(0)",
        )
        .with(
            "shallow-water theory (V&vW 1965 §2)",
            below,
            plot::palette(0),
            Style::Line,
        )
        .with("", above, plot::palette(0), Style::Line);
        if let Some(c) = last.series.get("gain_reference") {
            chart = chart.with(
                "theory on the same window (start-up beat included)",
                c.clone(),
                plot::palette(0),
                Style::Points,
            );
        }
        for (i, r) in runs.iter().enumerate() {
            if let Some(c) = r.series.get("gain") {
                chart = chart.with(
                    &format!("marea h/Δx = {}", r.divisions),
                    c.clone(),
                    plot::palette(i + 1),
                    Style::Points,
                );
            }
        }
        chart.legend = Legend::UpperLeft;
        let file = "tank_roll_gain.png".to_string();
        plot::draw(&dir.join(&file), &chart)?;
        out.push(Plot {
            file,
            caption: "tank_roll: in-phase moment against frequency, marea (points, last 4 of 12 \
                      periods) and the linear shallow-water theory (the model's case is for \
                      the pendulum's pivot 0.2 m under the floor)"
                .into(),
        });
        let mut chart = Chart::new(
            &format!(
                "tank_roll: moment about the pivot per radian, h/Δx = {}",
                last.divisions
            ),
            "t / T",
            "M / Θ (N·m/m/rad)",
        );
        let mut i = 0;
        for (name, c) in &last.series {
            if let Some(lab) = name.strip_prefix("moment_") {
                chart = chart.with(
                    &format!("marea {lab} ω1"),
                    c.clone(),
                    plot::palette(i),
                    Style::Line,
                );
                if let Some(r) = last.series.get(&format!("reference_{lab}")) {
                    chart = chart.with(
                        &format!("theory {lab} ω1"),
                        r.clone(),
                        plot::palette(i),
                        Style::Points,
                    );
                }
                i += 1;
            }
        }
        chart.legend = Legend::UpperLeft;
        let file = "tank_roll_moment.png".to_string();
        plot::draw(&dir.join(&file), &chart)?;
        out.push(Plot {
            file,
            caption: "tank_roll: moment of the liquid about the pivot against time, marea \
                      (lines) and the linear shallow-water modal history of the same roll \
                      (points)"
                .into(),
        });
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_differences_wrap_into_a_half_turn() {
        assert!((wrap_deg(350.0) + 10.0).abs() < 1e-12 && wrap_deg(-180.0) == 180.0);
        assert!((wrap_deg(-190.0) - 170.0).abs() < 1e-12 && wrap_deg(5.0) == 5.0);
    }
}
