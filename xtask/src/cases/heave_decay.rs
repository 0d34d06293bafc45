//! `heave_decay` (CASES.md §D): the box of `floating_rest` (B = 2D, ρ_B = ρ0/2, draft
//! d = D/2) released from rest z0 = d/5 above its Archimedes position at the initial water
//! level, free in heave, in the tank of `cases/heave_decay.ron` with a damping zone at each
//! end. The water level rises by B z0/W = 2.9 mm as the box sinks to its draft, so the
//! release is z0 (1 − B/W) = 0.86 z0 above the final equilibrium.
//!
//! **Reference (linear potential flow).** No published free decay of this section was found
//! (Vugts 1968 and Ito 1977 were not readable; see the stop note). The heave added mass
//! a33(ω) and radiation damping b33(ω) of this rectangle (B/T = 4) at this depth (h/T = 4)
//! were computed by matched eigenfunction expansions (`xtask/tools/rect_heave_emm.py`, table
//! `cases/data/heave_rect_bt4_h0.4_linear.csv`; modes converged to 0.1 %, damping from the
//! pressure and from the radiated energy flux equal to 1e-12, a 3D BEM (Capytaine) run of a
//! long box within 0–6 % in a33 and 7–20 % in b33). The linear decay then has
//! * natural frequency ω_n from ω²(m + a33(ω)) = ρ g B (table interpolated linearly);
//! * damping ratio ζ = b33(ω_n) / (2 (m + a33(ω_n)) ω_n);
//! * damped period T_d = 2π / (ω_n √(1 − ζ²)).
//!
//! **Measured** from the body state every 0.005 s: the extrema z_0 (the release), z_1, z_2,
//! z_3 of G_y (parabolic refinement), `period` T = 2 (t_3 − t_0)/3 and the half-cycle
//! decrement δ = ln(|z_0 − z_1| / |z_2 − z_3|)/2 of the peak-to-peak heights (no equilibrium
//! needed), ζ = δ/√(π² + δ²). Gates, set from the reference's uncertainty before the xtask
//! runs (a trial CLI run at D/Δx = 10 had given T_d +1.4 % and ζ +9 %): T_d within 5 % (a33's
//! 0–6 % spread moves T_d by ≤ 3 %, plus the amplitude z0/d = 0.2), ζ within 25 % (b33's
//! 7–20 % spread, plus viscous and nonlinear damping).
//!
//! **Budget (CASES.md §C with a body).** The fluid's residual (`marea_energy::Budget`) and the
//! body's (ΔE_body − W_fluid − W_contact − W_other, W_contact with the wall contact's energy
//! jumps) are added; their sum over the energy
//! exchanged (the fluid's normalising energy plus the body's |ΔE| and |W_fluid|) must stay
//! below 1e-3 at every sample. The interface term (the ghosts' work on the fluid plus the
//! fluid's work on the body: zero for a lossless interface, positive when the fluid receives
//! more energy than the body gives up) is reported as a share of the body's energy lost.
//! With the default `numerics.ghost_divergence: Auto` (the wall velocity for the body's
//! ghosts, blended towards the fluid's velocity where a ghost's node sees a void) it is
//! −0.1 % at D/Δx = 10 and −0.5 % at 20; with SPEC §4's mirror on the body it was +0.24 at
//! D/Δx = 10 and +0.36 at 20 (the mirror's interface makes energy, README), and the mirror's
//! ζ (+9 % against linear theory at 10, +10 % at 20) was flattered by it. With the default,
//! T_d +1.1 % and ζ +9.1 % at 10, T_d +0.76 % and ζ +18.1 % at 20, T_d +1.2 % and ζ +23.8 %
//! at 40 (CLI run to 2 s; before the void blend:
//! +1.6 / +21 % at 10, +1.6 / +22 % at 20, +1.2 / +24 % at 40 in a CLI run to 2 s): the
//! period converges, ζ does not yet (open; possibly the flow separation at the box's corners
//! that linear potential flow omits).
//!
//! Also reported: the mean G_y of the last period against Archimedes' equilibrium (the water
//! level raised by the displaced area in the closed tank). The full tier runs D/Δx ∈ {20,
//! 40, 80} (capped by `MAREA_VALIDATE_MAX_DIVISIONS`) and gates self-convergence: the changes
//! of T and ζ between successive resolutions must shrink.

use crate::curve::extrema;
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::reference::{load_csv_rows, shared_data_path};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::{CaseSim, sample_times};
use std::f64::consts::PI;
use std::path::Path;

/// The heave free-decay case.
pub struct HeaveDecay;

/// Damped-period gate against linear theory (module doc).
const PERIOD_GATE: f64 = 0.05;
/// Damping-ratio gate against linear theory (module doc).
const ZETA_GATE: f64 = 0.25;

/// Linear heave decay of a body of mass `m` (kg/m), waterplane stiffness `c` (N/m²), from a
/// table of `(ω, a33, b33)` rows: `(ω_n, ζ, T_d)`. `None` if ω²(m + a33) − c does not change
/// sign over the table.
pub fn linear_decay(table: &[[f64; 3]], m: f64, c: f64) -> Option<(f64, f64, f64)> {
    let f = |r: &[f64; 3]| r[0] * r[0] * (m + r[1]) - c;
    for w in table.windows(2) {
        let (f0, f1) = (f(&w[0]), f(&w[1]));
        if f0 <= 0.0 && f1 > 0.0 {
            // Bisection on the linearly interpolated coefficients.
            let (mut lo, mut hi) = (0.0, 1.0);
            let at = |s: f64| {
                let mut r = [0.0; 3];
                for k in 0..3 {
                    r[k] = w[0][k] + s * (w[1][k] - w[0][k]);
                }
                r
            };
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if f(&at(mid)) > 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let r = at(0.5 * (lo + hi));
            let (wn, a, b) = (r[0], r[1], r[2]);
            let zeta = b / (2.0 * (m + a) * wn);
            let td = 2.0 * PI / (wn * (1.0 - zeta * zeta).sqrt());
            return Some((wn, zeta, td));
        }
    }
    None
}

/// Period and damping ratio from the first four extrema (module doc): `(T, δ, ζ)`.
pub fn decay_of(ext: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    if ext.len() < 4 {
        return None;
    }
    let t = 2.0 * (ext[3].0 - ext[0].0) / 3.0;
    let h0 = (ext[0].1 - ext[1].1).abs();
    let h2 = (ext[2].1 - ext[3].1).abs();
    let delta = 0.5 * (h0 / h2).ln();
    let zeta = delta / (PI * PI + delta * delta).sqrt();
    Some((t, delta, zeta))
}

impl ValidationCase for HeaveDecay {
    fn id(&self) -> &'static str {
        "heave_decay"
    }

    fn title(&self) -> &'static str {
        "Heave free decay of the floating_rest box (released d/5 high, free in heave) \
         against linear potential flow (damped period < 5 %, damping ratio < 25 %), fluid + \
         body energy budget closing (< 1e-3), self-convergence in D/Δx."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![10],
            Tier::Full => vec![20, 40, 80],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["period_rel_error", "zeta_rel_error"]
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let mut s = CaseSim::start_with(self.id(), divisions, &[("output.energy", "on")])?;
        let (big_d, big_b, z0, width) = (
            s.constant("D", 0.2),
            s.constant("B", 0.4),
            s.constant("z0", 0.02),
            s.constant("W", 2.8),
        );
        let rho0 = s.constant("rho0", 1000.0);
        let g = s.fluid().config().gravity.norm();
        let t_ref = (big_d / g).sqrt();
        let end = match tier {
            Tier::Quick => 2.0,
            Tier::Full => s.end_time,
        };
        let m = {
            let b = s
                .sim()
                .bodies()
                .first()
                .ok_or_else(|| anyhow::anyhow!("heave_decay: the case has no body"))?;
            b.body.total_mass()
        };
        // Archimedes in the closed tank: draft d = m/(ρ0 B); the water level L from the
        // fluid's area A_f = M/ρ0 and the displaced area: W L = A_f + B d.
        let draft = m / (rho0 * big_b);
        let fluid_area = s.fluid().particles().m.iter().sum::<f64>() / rho0;
        let level = (fluid_area + big_b * draft) / width;
        let g_eq = level - draft + 0.5 * big_d;

        // Linear reference.
        let path = shared_data_path("heave_rect_bt4_h0.4_linear.csv");
        let table: Vec<[f64; 3]> = load_csv_rows(&path, 6)?
            .into_iter()
            .map(|r| [r[1], r[4], r[5]])
            .collect();
        let (wn, zeta_ref, td_ref) = linear_decay(&table, m, rho0 * g * big_b)
            .ok_or_else(|| anyhow::anyhow!("{}: no natural frequency in range", path.display()))?;

        let n = (end / 0.005).round().max(1.0) as usize;
        let mut heave: Curve = Vec::new();
        let (mut res_max, mut body_res_max, mut inside) = (0.0f64, 0.0f64, 0usize);
        let mut residual: Curve = Vec::new();
        let (mut interface, mut body_lost) = (0.0, 0.0);
        let sampling = s.sample(sample_times(end, n), |s, _, t| {
            let (row, sys) = s.system_row()?;
            let b = &s.sim().bodies()[0];
            // The body's own residual: the joint one less the fluid's.
            let body_res = sys.residual - row.residual;
            interface = sys.interface;
            body_lost = -sys.bodies_energy;
            let rel = sys.relative_residual();
            res_max = res_max.max(rel.abs());
            body_res_max = body_res_max.max((body_res / sys.scale).abs());
            residual.push((t / t_ref, rel));
            heave.push((t, b.state.position[1]));
            if heave.len() % 20 == 1 {
                inside = inside.max(s.particles_inside_walls());
            }
            Ok(())
        });
        inside = inside.max(s.particles_inside_walls());
        let ext = extrema(&heave);
        let (period, delta, zeta) = decay_of(&ext).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        // Mean G_y over the last whole period.
        let last: Vec<f64> = heave
            .iter()
            .filter(|p| period.is_finite() && p.0 >= end - period)
            .map(|p| p.1)
            .collect();
        let mean_end = last.iter().sum::<f64>() / last.len().max(1) as f64;

        let mut run = s.run_record(divisions);
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::report("period_s", period, Some(td_ref), "s"),
            Metric::gated(
                "period_rel_error",
                ((period - td_ref) / td_ref).abs(),
                Some(0.0),
                Some(PERIOD_GATE),
                Bound::Below,
                "",
            ),
            Metric::report("zeta", zeta, Some(zeta_ref), ""),
            Metric::gated(
                "zeta_rel_error",
                ((zeta - zeta_ref) / zeta_ref).abs(),
                Some(0.0),
                Some(ZETA_GATE),
                Bound::Below,
                "",
            ),
            Metric::report("half_cycle_decrement", delta, None, ""),
            Metric::report("linear_natural_frequency", wn, None, "rad/s"),
            Metric::report(
                "first_trough_over_z0",
                ext.get(1).map_or(f64::NAN, |p| (p.1 - g_eq) / z0),
                None,
                "",
            ),
            Metric::report(
                "equilibrium_offset_over_dx",
                (mean_end - g_eq) / s.dx,
                Some(0.0),
                "",
            ),
            Metric::report(
                "equilibrium_offset_over_draft",
                (mean_end - g_eq) / draft,
                Some(0.0),
                "",
            ),
            Metric::residual_fluid_body_max(res_max),
            Metric::report("residual_body_max", body_res_max, Some(0.0), ""),
            Metric::report(
                "interface_share_of_body_loss",
                interface / body_lost,
                None,
                "",
            ),
            Metric::report("end_time_over_sqrt_d_g", end / t_ref, None, ""),
            Metric::particles_inside_walls(inside),
        ];
        run.series.insert(
            "heave".into(),
            heave
                .iter()
                .map(|p| (p.0 / t_ref, (p.1 - g_eq) / z0))
                .collect(),
        );
        // The linear decay from the same release (its offset from the final equilibrium), for
        // the plot.
        let z_start = heave.first().map_or(f64::NAN, |p| (p.1 - g_eq) / z0);
        let sigma = zeta_ref * wn;
        let wd = 2.0 * PI / td_ref;
        run.series.insert(
            "linear".into(),
            heave
                .iter()
                .map(|p| {
                    let t = p.0;
                    let z = z_start
                        * (-sigma * t).exp()
                        * ((wd * t).cos() + sigma / wd * (wd * t).sin());
                    (t / t_ref, z)
                })
                .collect(),
        );
        run.series.insert("residual".into(), residual);
        Ok(run)
    }

    fn cross_resolution(&self, _tier: Tier, runs: &mut [Run]) {
        let ok: Vec<usize> = (0..runs.len())
            .filter(|&i| runs[i].metric("completed") != Some(0.0) && runs[i].particles > 0)
            .collect();
        if ok.len() < 2 {
            return;
        }
        let last = *ok.last().expect("two runs");
        for name in ["period_s", "zeta"] {
            let v: Vec<f64> = ok.iter().filter_map(|&i| runs[i].metric(name)).collect();
            if v.len() != ok.len() {
                continue;
            }
            let k = v.len();
            let change = ((v[k - 1] - v[k - 2]) / v[k - 1]).abs();
            runs[last].metrics.push(Metric::report(
                &format!("convergence_{name}_change"),
                change,
                Some(0.0),
                "",
            ));
            if k >= 3 {
                let before = ((v[k - 2] - v[k - 3]) / v[k - 2]).abs();
                runs[last].metrics.push(Metric::gated(
                    &format!("convergence_{name}_ratio"),
                    change / before,
                    None,
                    Some(1.0),
                    Bound::Below,
                    "",
                ));
            }
        }
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut chart = Chart::new(
            "heave_decay: heave of the box released z0 = d/5 high",
            "t √(g/D)",
            "(G_y − G_y,eq) / z0",
        )
        .with_runs(runs, "heave", |n| format!("D/Δx = {n}"), Style::Line);
        chart.legend = Legend::UpperRight;
        if let Some(r) = runs.last()
            && let Some(c) = r.series.get("linear")
        {
            chart = chart.with(
                "linear potential flow (T_d, ζ)",
                c.clone(),
                plot::RGBColor(0, 0, 0),
                Style::Line,
            );
        }
        let heave = "heave_decay_heave.png".to_string();
        plot::draw(&dir.join(&heave), &chart)?;
        let chart = Chart::new(
            "heave_decay: fluid + body energy residual / energy exchanged",
            "t √(g/D)",
            "residual",
        )
        .with_runs(runs, "residual", |n| format!("D/Δx = {n}"), Style::Line);
        let res = "heave_decay_residual.png".to_string();
        plot::draw(&dir.join(&res), &chart)?;
        Ok(vec![
            Plot {
                file: heave,
                caption: "heave_decay: heave against time at each resolution and the linear \
                          potential-flow decay (black)"
                    .into(),
            },
            Plot {
                file: res,
                caption: "heave_decay: relative residual of the fluid + body energy budget".into(),
            },
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A damped cosine sampled finely gives back its period and damping ratio.
    #[test]
    fn decay_of_a_damped_cosine() {
        let (wn, zeta) = (6.0_f64, 0.2_f64);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let c: Vec<(f64, f64)> = (0..2000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let z = (-zeta * wn * t).exp() * ((wd * t).cos() + zeta * wn / wd * (wd * t).sin());
                (t, 0.3 + z)
            })
            .collect();
        let (t, _, z) = decay_of(&extrema(&c)).expect("four extrema");
        assert!((t - 2.0 * PI / wd).abs() < 1e-4, "{t}");
        assert!((z - zeta).abs() < 1e-3, "{z}");
    }

    /// Constant coefficients: ω_n = √(c/(m + a)), ζ = b/(2 (m + a) ω_n).
    #[test]
    fn linear_decay_with_constant_coefficients() {
        let table: Vec<[f64; 3]> = (1..40).map(|k| [k as f64 * 0.5, 60.0, 200.0]).collect();
        let (wn, zeta, td) = linear_decay(&table, 40.0, 3924.0).expect("in range");
        let wn_exact = (3924.0_f64 / 100.0).sqrt();
        assert!((wn - wn_exact).abs() < 1e-9);
        assert!((zeta - 200.0 / (2.0 * 100.0 * wn_exact)).abs() < 1e-9);
        assert!((td - 2.0 * PI / (wn * (1.0 - zeta * zeta).sqrt())).abs() < 1e-9);
    }
}
