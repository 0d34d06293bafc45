//! `cylinder_unbounded` (Re = 100) and `cylinder_unbounded_re180`: a circular cylinder in a
//! wide domain (CASES.md §E), `cases/cylinder_unbounded.ron`: d = 0.1 m, U = 1 m/s, uniform
//! inflow 8d upstream, outflow 16d downstream, free-slip walls 12d either side (blockage
//! 4.2 %), 100 d/U from an impulsive start; the deep-submergence limit of
//! `cylinder_free_surface`.
//!
//! Measured over the last 40 d/U: mean C_D = F_x/(½ρU²d), the rms of the lift fluctuation
//! C_L' (after a 1 d/U moving average, which lowers a tone at St = 0.16 by 4 %) and
//! St = f d/U from the up-crossings of the smoothed lift ([`crate::curve::shedding`]).
//! Reference: St from Williamson's 1989 fit (0.1643 at Re = 100, 0.1919 at 180, the edge of
//! its range); mean C_D 1.319 at Re = 100 (Qu et al. 2013, 120d-wide domain) and about 1.31
//! at 180 (indirect); C_L' from Norberg's fit (0.225, 0.424), reported. Target (CASES.md):
//! within 5 %, gated from d/Δx = 20. Full tier only: 100 d/U at d/Δx = 10 is 57 528
//! particles and 13 000 steps.
//!
//! Measured (2026-12-22, `MAREA_VALIDATE_MAX_DIVISIONS=10 cargo xtask validate --tier full
//! --only cylinder_unbounded`, 1 673 s on 2 cores): Re = 100, d/Δx = 10: no established
//! street within 100 d/U: C_L' rms 0.047 (Norberg 0.225), St 0.184 from irregular crossings
//! (+12 %, period spread 65 %), mean C_D 1.231 (−6.7 %), energy residual 8.8e-6, no particle
//! inside a solid. The confined 2D-2 channel sheds at the same d/Δx; d/Δx = 20 not run.

use crate::curve::{mean_from, sd_from, series_end};
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::reference::cylinder as refs;
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::{CaseSim, sample_times};
use std::path::Path;

/// The cylinder at Re = 100.
pub struct CylinderUnbounded;
/// The cylinder at Re = 180.
pub struct CylinderUnboundedRe180;

/// Gate on the relative errors of St and mean C_D (CASES.md: 5 %).
const GATE: f64 = 0.05;
/// Smallest d/Δx at which the gates apply.
const GATED_FROM: u32 = 20;
/// Averaging window at the end, in d/U.
const WINDOW: f64 = 40.0;
/// Sample interval (s).
const DT_SAMPLE: f64 = 0.01;
/// Gate on the energy budget's relative residual (CASES.md §C).
const RESIDUAL_GATE: f64 = 1e-3;

fn run_at(id: &str, re: f64, divisions: u32) -> anyhow::Result<Run> {
    let nu = format!("{}", 1.0 * 0.1 / re);
    let mut s = CaseSim::start_with(
        "cylinder_unbounded",
        divisions,
        &[("physics.nu", nu.as_str()), ("output.energy", "0.5")],
    )?
    .named(id);
    let d = s.constant("d", 0.1);
    let u = s.constant("U", 1.0);
    let rho = s.fluid().config().rho0;
    let q = 0.5 * rho * u * u * d;
    let b = s
        .sim()
        .walls()
        .and_then(|w| w.solids().iter().position(|x| x.name == "cylinder"))
        .ok_or_else(|| anyhow::anyhow!("{id}: no solid `cylinder`"))?;
    let n = (s.end_time / DT_SAMPLE).round() as usize;
    let (mut cd, mut cl, mut residual) = (Curve::new(), Curve::new(), Curve::new());
    let mut inside = 0usize;
    let every = ((0.5 / DT_SAMPLE).round() as usize).max(1);
    let sampling = s.sample(sample_times(s.end_time, n), |s, k, t| {
        if t > 0.0 {
            let f = s.sim().solid_loads()[b].force();
            cd.push((t, f[0] / q));
            cl.push((t, f[1] / q));
        }
        inside = inside.max(s.particles_inside_walls());
        if t > 0.0 && k % every == 0 {
            residual.push((t, s.energy_row()?.relative_residual()));
        }
        Ok(())
    });
    let from = s.end_time - WINDOW * d / u;
    let half = ((0.5 * d / u) / DT_SAMPLE).round().max(1.0) as usize;
    let shed = crate::curve::shedding(&cl, from, half);
    let st = shed.frequency * d / u;
    let cd_mean = mean_from(&cd, from);
    let st_ref = refs::williamson_strouhal(re);
    let cd_ref = refs::unbounded_drag(re).unwrap_or(f64::NAN);
    let gate = (divisions >= GATED_FROM).then_some(GATE);
    let mut run = s.run_record(divisions);
    run.metrics = vec![
        Metric::completed_from(&sampling),
        Metric::report("strouhal", st, Some(st_ref), ""),
        Metric::gated(
            "strouhal_rel_error",
            ((st - st_ref) / st_ref).abs(),
            Some(0.0),
            gate,
            Bound::Below,
            "",
        ),
        Metric::report("shedding_period_spread", shed.period_spread, Some(0.0), ""),
        Metric::report("drag_coefficient_mean", cd_mean, Some(cd_ref), ""),
        Metric::gated(
            "drag_rel_error",
            ((cd_mean - cd_ref) / cd_ref).abs(),
            Some(0.0),
            gate,
            Bound::Below,
            "",
        ),
        Metric::report(
            "lift_fluctuation_rms",
            sd_from(&shed.smooth, from),
            Some(refs::norberg_lift_rms(re)),
            "",
        ),
        Metric::report("lift_coefficient_mean", mean_from(&cl, from), Some(0.0), ""),
        Metric::energy_residual_max(&residual, RESIDUAL_GATE),
        Metric::particles_inside_walls(inside),
    ];
    run.series.insert("drag".into(), cd);
    run.series.insert("lift_smoothed".into(), shed.smooth);
    Ok(run)
}

fn lift_plot(id: &str, re: f64, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
    let t_end = series_end(runs, "lift_smoothed");
    let mut c = Chart::new(
        &format!("{id} (Re = {re}): lift and drag coefficients"),
        "t (s)",
        "C_L (1 d/U mean), C_D",
    );
    c.legend = Legend::LowerRight;
    if let Some(cd) = refs::unbounded_drag(re) {
        c = c.with(
            "published mean C_D",
            vec![(0.0, cd), (t_end, cd)],
            plot::REFERENCE,
            Style::Line,
        );
    }
    // Lift and drag of each run in two different colours.
    for (k, r) in runs.iter().enumerate() {
        for (j, key, name) in [(0, "lift_smoothed", "C_L"), (1, "drag", "C_D")] {
            if let Some(s) = r.series.get(key) {
                c = c.with(
                    &format!("{name}, d/Δx = {}", r.divisions),
                    s.clone(),
                    plot::palette(2 * k + j),
                    Style::Line,
                );
            }
        }
    }
    let file = format!("{id}_forces.png");
    plot::draw(&dir.join(&file), &c)?;
    Ok(vec![Plot {
        file,
        caption: format!(
            "{id}: C_L and C_D against time beside the published mean C_D (St reference \
             {:.4}, Williamson 1989)",
            refs::williamson_strouhal(re)
        ),
    }])
}

macro_rules! unbounded_case {
    ($ty:ident, $id:literal, $re:literal) => {
        impl ValidationCase for $ty {
            fn id(&self) -> &'static str {
                $id
            }

            fn title(&self) -> &'static str {
                concat!(
                    "Cylinder in a wide domain (±12d free-slip walls, blockage 4.2 %), Re = ",
                    stringify!($re),
                    ", 100 d/U: St (Williamson 1989) and mean C_D (Qu et al. 2013) within 5 % \
                     from d/Δx = 20, C_L' rms (Norberg), energy residual (< 1e-3)."
                )
            }

            fn resolutions(&self, tier: Tier) -> Vec<u32> {
                match tier {
                    Tier::Quick => vec![],
                    Tier::Full => vec![10, 20],
                }
            }

            fn error_metrics(&self) -> &'static [&'static str] {
                &["strouhal_rel_error", "drag_rel_error"]
            }

            fn run(&self, _tier: Tier, divisions: u32) -> anyhow::Result<Run> {
                run_at($id, $re, divisions)
            }

            fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
                lift_plot($id, $re, runs, dir)
            }
        }
    };
}

unbounded_case!(CylinderUnbounded, "cylinder_unbounded", 100.0);
unbounded_case!(CylinderUnboundedRe180, "cylinder_unbounded_re180", 180.0);
