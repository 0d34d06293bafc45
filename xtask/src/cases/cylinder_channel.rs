//! `cylinder_channel`: Schäfer & Turek 1996 benchmark 2D-1, the steady flow past a cylinder
//! in a channel at Re = 20 (CASES.md §E): channel 2.2 × 0.41 m, D = 0.1 m at (0.2, 0.2),
//! parabolic inflow with U_m = 0.3 m/s (Ū = 0.2 m/s), ν = 1e-3 m²/s, ρ = 1 kg/m³; open
//! inflow and outflow sections (`marea_boundary::open`), no-slip walls.
//!
//! Measured: the drag and lift coefficients C_D = 2 F_x/(ρ Ū² D), C_L = 2 F_y/(ρ Ū² D) from
//! the fluid's load on the cylinder's ghosts (SPEC §5), averaged over the last 4 s of the
//! run (the flow is steady after the 1 s ramp and a few passes; the loads carry the
//! particles' passing noise, C_D's sd ≈ 0.7 at D/Δx = 10, so a one-second mean of the
//! samples moves by ±2 %), their standard deviation over the last second (the SPH noise),
//! the pressure difference Δp = p(0.15, 0.2) − p(0.25, 0.2) between the probes in front of
//! and behind the cylinder (same mean), and the energy budget's residual (SPEC §7 with the
//! open sections' flux; gated as in §C). Reference (the benchmark's bounds): C_D 5.57–5.59
//! (5.5795), C_L 0.0104–0.0110 (0.0106), Δp 0.1172–0.1176 (0.1175).
//! Target (CASES.md): C_D within 3 % at the full tier; the quick tier's D/Δx = 10 reports it.
//!
//! Measured (2026-12-25, `MAREA_VALIDATE_MAX_DIVISIONS=20 cargo xtask validate --tier full
//! --only cylinder_channel`, with Fickian shifting and no background pressure): C_D 5.661
//! (+1.46 %) at D/Δx = 10 and 5.496 (−1.50 %) at 20, energy residual 5.4e-6 and 1.7e-6, no
//! particle inside a solid; the same run at 20 without the energy accounting (round-off
//! apart, the same) reads 5.673 (+1.7 %): the mean is known to about ±2 %. At D/Δx = 40
//! (`MAREA_VALIDATE_MAX_DIVISIONS=40 …`, 143 284 particles, 4 565 s on 2 cores shared with
//! another run): C_D 5.538 (−0.75 %), Δp 0.107 Pa, energy residual 5.4e-6, no particle
//! inside a solid. With the background pressure of 1 Pa the case had before, C_D was
//! 6.24 (+11.8 %) and 5.99 (+7.3 %), and Δp had the wrong sign (−0.17 Pa at D/Δx = 10): the
//! background pressure's residue in the pair sums (docs/DESIGN_NOTES.md, "Background
//! pressure and loads"). Δp now reads 0.080 / 0.096 / 0.107 Pa at D/Δx = 10 / 20 / 40
//! (benchmark 0.1175): the probes sit on the cylinder's surface, where the interpolation sees
//! half a support, and the reading converges towards the benchmark.

use crate::curve::{mean_from, sd_from, series_end};
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::{CaseSim, sample_times};
use std::path::Path;

/// The Schäfer–Turek 2D-1 case.
pub struct CylinderChannel;

/// Benchmark values (Schäfer & Turek 1996, Table 3, 2D-1).
const CD_REF: f64 = 5.5795;
const CL_REF: f64 = 0.0106;
const DP_REF: f64 = 0.1175;
/// Gate on |C_D − 5.5795| / 5.5795 at the full tier (CASES.md: 3 %).
const CD_GATE: f64 = 0.03;
/// Gate on the energy budget's relative residual (CASES.md §C).
const RESIDUAL_GATE: f64 = 1e-3;
/// Smallest D/Δx at which the C_D gate applies (the full tier's resolutions).
const GATED_FROM: u32 = 20;
/// Sample interval (s).
const DT_SAMPLE: f64 = 0.02;
/// Length of the averaging window of the means at the end (s): t ≥ 4 s, three seconds after
/// the ramp.
const MEAN_WINDOW: f64 = 4.0;
/// Length of the window of the standard deviations at the end (s).
const SD_WINDOW: f64 = 1.0;

/// What one run of the channel records: the simulation after it, how the sampling ended,
/// C_D, C_L, Δp front–back (Pa) and the energy budget's relative residual against time, and
/// the largest number of particles found inside a solid.
struct Histories {
    s: CaseSim,
    sampling: crate::sim::Sampling,
    cd: Curve,
    cl: Curve,
    dp: Curve,
    residual: Curve,
    inside: usize,
}

/// Runs `cases/cylinder_channel.ron` at `divisions` with `sets`, sampling every `dt` (s); the
/// coefficients use Ū = 2 U_m/3 and the case's D.
fn histories(
    id: &str,
    divisions: u32,
    sets: &[(&str, &str)],
    dt: f64,
) -> anyhow::Result<Histories> {
    let mut s = CaseSim::start_with("cylinder_channel", divisions, sets)?.named(id);
    let um = s.constant("Um", 0.3);
    let d = s.constant("D", 0.1);
    let rho = s.fluid().config().rho0;
    let u_mean = 2.0 * um / 3.0;
    let q = 0.5 * rho * u_mean * u_mean * d;
    let b = s
        .sim()
        .walls()
        .and_then(|w| w.solids().iter().position(|x| x.name == "cylinder"))
        .ok_or_else(|| anyhow::anyhow!("cylinder_channel: no solid `cylinder`"))?;
    let n = (s.end_time / dt).round() as usize;
    let (mut cd, mut cl, mut dp, mut residual) =
        (Curve::new(), Curve::new(), Curve::new(), Curve::new());
    let mut inside = 0usize;
    let every = ((0.1 / dt).round() as usize).max(1);
    let sampling = s.sample(sample_times(s.end_time, n), |s, k, t| {
        if t > 0.0 {
            let f = s.sim().solid_loads()[b].force();
            cd.push((t, f[0] / q));
            cl.push((t, f[1] / q));
            let p = s.probe_pressures();
            dp.push((t, p[0] - p[1]));
        }
        inside = inside.max(s.particles_inside_walls());
        if t > 0.0 && k % every == 0 {
            residual.push((t, s.energy_row()?.relative_residual()));
        }
        Ok(())
    });
    Ok(Histories {
        s,
        sampling,
        cd,
        cl,
        dp,
        residual,
        inside,
    })
}

impl ValidationCase for CylinderChannel {
    fn id(&self) -> &'static str {
        "cylinder_channel"
    }

    fn title(&self) -> &'static str {
        "Schäfer & Turek 1996 2D-1: cylinder D = 0.1 m in a 2.2 × 0.41 m channel, Re = 20, \
         open inflow (parabolic, ramped over 1 s) and outflow: C_D (5.5795, < 3 % at the full \
         tier), C_L (0.0106), Δp front–back (0.1175 Pa), energy residual (< 1e-3)."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![10],
            Tier::Full => vec![10, 20, 40],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["drag_rel_error"]
    }

    fn run(&self, _tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let Histories {
            s,
            sampling,
            cd,
            cl,
            dp,
            residual,
            inside,
        } = histories(self.id(), divisions, &[("output.energy", "0.1")], DT_SAMPLE)?;
        let from = s.end_time - MEAN_WINDOW - 1e-9;
        let from_sd = s.end_time - SD_WINDOW - 1e-9;
        let (cd_m, cd_sd) = (mean_from(&cd, from), sd_from(&cd, from_sd));
        let (cl_m, cl_sd) = (mean_from(&cl, from), sd_from(&cl, from_sd));
        let dp_m = mean_from(&dp, from);
        let mut run = s.run_record(divisions);
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::report("drag_coefficient", cd_m, Some(CD_REF), ""),
            Metric::gated(
                "drag_rel_error",
                ((cd_m - CD_REF) / CD_REF).abs(),
                Some(0.0),
                (divisions >= GATED_FROM).then_some(CD_GATE),
                Bound::Below,
                "",
            ),
            Metric::report("drag_coefficient_sd_last_second", cd_sd, None, ""),
            Metric::report("lift_coefficient", cl_m, Some(CL_REF), ""),
            Metric::report("lift_coefficient_sd_last_second", cl_sd, None, ""),
            Metric::report("pressure_difference", dp_m, Some(DP_REF), "Pa"),
            Metric::report(
                "pressure_difference_rel_error",
                ((dp_m - DP_REF) / DP_REF).abs(),
                Some(0.0),
                "",
            ),
            Metric::energy_residual_max(&residual, RESIDUAL_GATE),
            Metric::particles_inside_walls(inside),
        ];
        run.series.insert("drag".into(), cd);
        run.series.insert("lift".into(), cl);
        run.series.insert("pressure_difference".into(), dp);
        Ok(run)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let t_end = series_end(runs, "drag");
        let mut c = Chart::new(
            "cylinder_channel (Schäfer & Turek 2D-1, Re = 20): drag coefficient",
            "t (s)",
            "C_D = 2 F_x / (ρ Ū² D)",
        );
        c.legend = Legend::LowerRight;
        for (label, v) in [("benchmark 5.57", 5.57), ("benchmark 5.59", 5.59)] {
            c = c.with(
                label,
                vec![(0.0, v), (t_end, v)],
                plot::REFERENCE,
                Style::Line,
            );
        }
        c = c.with_runs(runs, "drag", |n| format!("δ-SPH, D/Δx = {n}"), Style::Line);
        let file = "cylinder_channel_drag.png".to_string();
        plot::draw(&dir.join(&file), &c)?;
        Ok(vec![Plot {
            file,
            caption: "cylinder_channel: C_D against time beside the benchmark's bounds \
                      5.57–5.59 (Schäfer & Turek 1996, 2D-1)"
                .into(),
        }])
    }
}

/// Schäfer & Turek 1996 benchmark 2D-2: the same channel at U_m = 1.5 m/s (Ū = 1 m/s,
/// Re = 100), periodic vortex shedding. Reference (the benchmark's bounds): C_D,max
/// 3.22–3.24, C_L,max 0.99–1.01, St = D f/Ū 0.295–0.305, f the lift's frequency. Measured
/// over the last 3 s of 8 s (≈ 9 shedding periods after the start): C_D,max, C_L,max, St from
/// the up-crossings of the lift's mean by its 0.06 s moving average (the raw lift carries the
/// pressure's acoustic noise). Target (CASES.md): St within 3 % at the full tier
/// (gated from D/Δx = 20); full tier only (an 8 s run at D/Δx = 10 takes ≈ 10 min).
///
/// Measured (2026-12-22, `marea run cases/cylinder_channel.ron --set numerics.u_max=2.25
/// --set constants.Um=1.5 --set end_time=8 --set output.probes=0.01`, D/Δx = 10, 8.5 min on
/// busy cores, this case's metric rules applied to loads.csv): St = 0.309 (+3.1 % on 0.300,
/// 8 periods in the last 3 s), mean C_D 2.64, smoothed C_L,max 0.78 (raw lift noise up to
/// 1.7); the shedding is there but its amplitude wanders from period to period. D/Δx = 20 not
/// run. Those figures are from the case's old background pressure (1 Pa, twice ½ρŪ² here);
/// the case now shifts particles instead. With shifting (2026-12-25, the same command plus
/// `--set output.frames=None`, D/Δx = 10, this case's rules applied to loads.csv): St = 0.323
/// (+7.6 %, 8 periods in the last 3 s, their spread 2 %), smoothed C_D,max 2.97 and C_L,max
/// 0.73, mean C_D 2.80: the street is regular, its frequency 8 % high at this resolution
/// (not gated at 10).
///
/// Full tier (2026-12-25, `MAREA_VALIDATE_MAX_DIVISIONS=20 target/release/xtask validate
/// --tier full --only cylinder_channel_re100`, this case's own rules; 547 s and 4 471 s on 2
/// cores): St 0.2885 (−3.8 %) / 0.2984 (−0.5 %, passes) at D/Δx = 10 / 20, 8 periods in the
/// window at both; C_D,max 3.41 / 3.69 (benchmark 3.22–3.24; mean C_D 2.66 / 3.38); C_L,max
/// smoothed 0.70 / 1.09, raw 0.85 / 1.34 (benchmark 0.99–1.01); energy residual 2.7e-6 /
/// 2.2e-6. The `marea run` above gave St 0.323 for the same scene at D/Δx = 10. Explained
/// (2026-12-25): both are this scene, reproducible (rerun: 0.3228 / 0.2885 again); over the
/// first second their cylinder loads agree to 13 digits (the two sample at 0.01 s, one at
/// k · 0.01, the other at k · 8/800, so a step length differs in its last bit) and the
/// round-off difference grows into another state (mean C_D 2.80 against 2.66; the
/// validation's run ends with 8 621 particles, the `marea run` with 8 775, whose mass falls
/// 1.8 % during the start-up, 1.5–3.5 s, and is then steady to ±0.1 %). A third run, with
/// `output.probes=0.005` (so other step lengths before each output), gives St 0.3204, a
/// fourth with 0.02 gives 0.3198, both ending with 8 785 / 8 774 particles: the validation's
/// run is the odd one, with 1.7 % less fluid; its particle count follows the others' to
/// within 5 up to t = 3 s (a scratch test printing it), so the difference builds up later
/// (a void in the wake is a guess; its frames are not written). At D/Δx = 10 the measured St
/// is therefore uncertain by ±6 % (0.289–0.323); whether the D/Δx = 20 figure is as
/// sensitive has not been measured (two 75-min runs).
/// C_D,max converges from below onto the benchmark
/// and passes it by 14 % at 20: not gated, the figure to watch at D/Δx = 40.
pub struct CylinderChannelRe100;

/// Benchmark 2D-2 (Schäfer & Turek 1996, Table 4): the middles of the bounds.
const CD_MAX_REF: f64 = 3.23;
const CL_MAX_REF: f64 = 1.0;
const ST_REF: f64 = 0.300;
/// Gate on |St − 0.300| / 0.300 (CASES.md: 3 %).
const ST_GATE: f64 = 0.03;
/// Length of the periodic window at the end (s).
const SHEDDING_WINDOW: f64 = 3.0;

impl ValidationCase for CylinderChannelRe100 {
    fn id(&self) -> &'static str {
        "cylinder_channel_re100"
    }

    fn title(&self) -> &'static str {
        "Schäfer & Turek 1996 2D-2: the cylinder_channel scene at U_m = 1.5 m/s (Re = 100), \
         vortex shedding: St (0.295–0.305, < 3 % at D/Δx ≥ 20), C_D,max (3.22–3.24), C_L,max \
         (0.99–1.01), energy residual (< 1e-3)."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![],
            Tier::Full => vec![10, 20],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["strouhal_rel_error"]
    }

    fn run(&self, _tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let Histories {
            s,
            sampling,
            cd,
            cl,
            residual,
            inside,
            ..
        } = histories(
            self.id(),
            divisions,
            &[
                // (U_max first: each setting is checked, and U_m = 1.5 needs c0 = 22.5 m/s.)
                ("numerics.u_max", "2.25"),
                ("constants.Um", "1.5"),
                ("output.energy", "0.1"),
                ("end_time", "8"),
            ],
            0.01,
        )?;
        let d = s.constant("D", 0.1);
        let u_mean = 2.0 * s.constant("Um", 1.5) / 3.0;
        let from = s.end_time - SHEDDING_WINDOW;
        // Smoothed over 0.06 s (7 samples), then up-crossings of its mean with hysteresis.
        let crate::curve::Shedding {
            smooth,
            ups,
            frequency,
            ..
        } = crate::curve::shedding(&cl, from, 3);
        let st = frequency * d / u_mean;
        let max_from = |c: &Curve| crate::curve::max_in(c, from, f64::INFINITY);
        let smooth_max = crate::curve::max_in(&smooth, from, f64::INFINITY);
        let mut run = s.run_record(divisions);
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::report("strouhal", st, Some(ST_REF), ""),
            Metric::gated(
                "strouhal_rel_error",
                ((st - ST_REF) / ST_REF).abs(),
                Some(0.0),
                (divisions >= GATED_FROM).then_some(ST_GATE),
                Bound::Below,
                "",
            ),
            Metric::report(
                "shedding_periods_in_window",
                ups.len() as f64 - 1.0,
                None,
                "",
            ),
            Metric::report("drag_coefficient_max", max_from(&cd), Some(CD_MAX_REF), ""),
            Metric::report("drag_coefficient_mean", mean_from(&cd, from), None, ""),
            Metric::report("lift_coefficient_max", max_from(&cl), Some(CL_MAX_REF), ""),
            Metric::report(
                "lift_coefficient_max_smoothed",
                smooth_max,
                Some(CL_MAX_REF),
                "",
            ),
            Metric::energy_residual_max(&residual, RESIDUAL_GATE),
            Metric::particles_inside_walls(inside),
        ];
        run.series.insert("drag".into(), cd);
        run.series.insert("lift".into(), cl);
        run.series.insert("lift_smoothed".into(), smooth);
        Ok(run)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let t_end = series_end(runs, "lift");
        let mut c = Chart::new(
            "cylinder_channel_re100 (Schäfer & Turek 2D-2, Re = 100): lift coefficient",
            "t (s)",
            "C_L = 2 F_y / (ρ Ū² D)",
        );
        c.legend = Legend::LowerRight;
        for (label, v) in [("benchmark C_L,max ±1.0", 1.0), ("", -1.0)] {
            c = c.with(
                label,
                vec![(0.0, v), (t_end, v)],
                plot::REFERENCE,
                Style::Line,
            );
        }
        c = c.with_runs(
            runs,
            "lift_smoothed",
            |n| format!("δ-SPH (0.06 s mean), D/Δx = {n}"),
            Style::Line,
        );
        let file = "cylinder_channel_re100_lift.png".to_string();
        plot::draw(&dir.join(&file), &c)?;
        Ok(vec![Plot {
            file,
            caption: "cylinder_channel_re100: C_L against time beside the benchmark's C_L,max \
                      (Schäfer & Turek 1996, 2D-2; St = 0.295–0.305)"
                .into(),
        }])
    }
}
