//! `water_entry` (issue 5 hard case): the half-buoyant cylinder of `cases/water_entry.ron`
//! (R = 0.1 m, ρ_B = ρ0/2, free in x, y, θ) released R above still water, entering at
//! √(2 g R) = 1.40 m/s with a splash, then floating.
//!
//! No published record of this drop was at hand (Greenhow & Lin 1983 drop a half-buoyant
//! cylinder too, but their penetration curves were not found), so the case checks what must
//! hold whatever the flow:
//! * `free_fall_error`: until the water is within a kernel support (3h) of the cylinder,
//!   G_y(t) = G_y(0) − g t²/2 exactly — gate 1e-9 m (the RK4 stages integrate a constant
//!   acceleration exactly);
//! * `particles_inside_walls`: 0 at every sample (every 0.01 s) — gate;
//! * `residual_fluid_body_max`: the fluid's energy residual plus the body's (ΔE_body −
//!   ΣW, the wall contact's jumps included) over the energy exchanged, at every sample —
//!   gate 1e-3 (CASES.md §C);
//! * reported: the entry speed (when the lowest point crosses the still level), the splash
//!   height (highest fluid particle above the still level, over R), the energy the wall
//!   contact took from fluid and body (particles that reached the cylinder), the lowest G_y,
//!   the mean G_y of the last 0.5 s against Archimedes' (G at the water level, raised by
//!   πR²/(2W) in the closed tank), over Δx, and the largest sway (over R) and roll (the drop
//!   is symmetric: both measure the asymmetry the run develops).
//!
//! Quick tier: 2R/Δx = 10 to t = 1.0 s (entry, splash, rebound); full tier: 2R/Δx ∈ {20, 40} to the case's 4 s.

use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::{CaseSim, sample_times};
use std::f64::consts::PI;
use std::path::Path;

/// The water-entry hard case.
pub struct WaterEntry;

impl ValidationCase for WaterEntry {
    fn id(&self) -> &'static str {
        "water_entry"
    }

    fn title(&self) -> &'static str {
        "Hard case: half-buoyant cylinder dropped from R above still water (free body): exact \
         free fall, no particle inside the body, fluid + body energy budget < 1e-3, splash \
         and floating position reported."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![10],
            Tier::Full => vec![20, 40],
        }
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let mut s = CaseSim::start_with(self.id(), divisions, &[("output.energy", "on")])?;
        let (r, depth, width, drop) = (
            s.constant("R", 0.1),
            s.constant("depth", 0.5),
            s.constant("W", 1.6),
            s.constant("drop", 0.1),
        );
        let g = s.fluid().config().gravity.norm();
        let h = s.fluid().config().h;
        let end = match tier {
            Tier::Quick => 1.0,
            Tier::Full => s.end_time,
        };
        let y0 = s
            .sim()
            .bodies()
            .first()
            .ok_or_else(|| anyhow::anyhow!("water_entry: the case has no body"))?
            .start
            .position[1];
        let t_free = (2.0 * (drop - 3.0 * h).max(0.0) / g).sqrt();
        let level_eq = depth + 0.5 * PI * r * r / width;
        let n = (end / 0.005).round().max(1.0) as usize;
        let (mut fall_err, mut res_max, mut inside, mut splash) = (0.0f64, 0.0f64, 0usize, 0.0f64);
        let (mut entry_speed, mut lowest) = (f64::NAN, f64::INFINITY);
        let mut contact_energy = 0.0;
        let (mut heave, mut residual): (Curve, Curve) = (vec![], vec![]);
        let (mut max_roll, mut max_sway) = (0.0f64, 0.0f64);
        let mut prev: Option<(f64, f64)> = None;
        let sampling = s.sample(sample_times(end, n), |s, k, t| {
            let (row, sys) = s.system_row()?;
            let rel = sys.relative_residual();
            res_max = res_max.max(rel.abs());
            let b = &s.sim().bodies()[0];
            contact_energy = row.contact + b.wall_contact_energy;
            let y = b.state.position[1];
            let v = b.state.velocity[1];
            if t <= t_free {
                fall_err = fall_err.max((y - (y0 - 0.5 * g * t * t)).abs());
            }
            // Entry: the lowest point y − R crosses the still level `depth`.
            if let Some((yp, vp)) = prev
                && entry_speed.is_nan()
                && yp - r > depth
                && y - r <= depth
            {
                let f = (yp - r - depth) / (yp - y);
                entry_speed = -(vp + f * (v - vp));
            }
            prev = Some((y, v));
            lowest = lowest.min(y);
            heave.push((t, y));
            max_sway = max_sway.max((b.state.position[0] - 0.5 * width).abs());
            max_roll = max_roll.max(b.state.angle.abs().to_degrees());
            residual.push((t, rel));
            if k % 2 == 0 {
                inside = inside.max(s.particles_inside_walls());
                let top = s
                    .fluid()
                    .particles()
                    .y
                    .iter()
                    .copied()
                    .fold(f64::NEG_INFINITY, f64::max);
                splash = splash.max(top + 0.5 * s.dx - depth);
            }
            Ok(())
        });
        let last: Vec<f64> = heave
            .iter()
            .filter(|p| p.0 >= end - 0.5)
            .map(|p| p.1)
            .collect();
        let mean_end = last.iter().sum::<f64>() / last.len().max(1) as f64;
        let mut run = s.run_record(divisions);
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::gated(
                "free_fall_error",
                fall_err,
                Some(0.0),
                Some(1e-9),
                Bound::Below,
                "m",
            ),
            Metric::report(
                "entry_speed",
                entry_speed,
                Some((2.0 * g * drop).sqrt()),
                "m/s",
            ),
            Metric::particles_inside_walls(inside),
            Metric::residual_fluid_body_max(res_max),
            Metric::report("splash_height_over_r", splash / r, None, ""),
            Metric::report(
                "wall_contact_energy_over_drop_energy",
                contact_energy / (s.sim().bodies()[0].body.total_mass() * g * drop),
                None,
                "",
            ),
            Metric::report(
                "lowest_centre_below_level_over_r",
                (depth - lowest) / r,
                None,
                "",
            ),
            Metric::report(
                "final_offset_over_dx",
                (mean_end - level_eq) / s.dx,
                Some(0.0),
                "",
            ),
            // The drop is symmetric: sway and roll measure the asymmetry the run develops.
            Metric::report("max_sway_over_r", max_sway / r, Some(0.0), ""),
            Metric::report("max_roll_deg", max_roll, Some(0.0), "°"),
        ];
        run.series.insert(
            "heave".into(),
            heave.iter().map(|p| (p.0, (p.1 - level_eq) / r)).collect(),
        );
        run.series.insert("residual".into(), residual);
        Ok(run)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut out = Vec::new();
        for (key, label, file) in [
            (
                "heave",
                "(G_y − G_y,Archimedes) / R",
                "water_entry_heave.png",
            ),
            (
                "residual",
                "energy residual / energy exchanged",
                "water_entry_residual.png",
            ),
        ] {
            let mut chart = Chart::new(&format!("water_entry: {key}"), "t (s)", label).with_runs(
                runs,
                key,
                |n| format!("2R/Δx = {n}"),
                Style::Line,
            );
            chart.legend = Legend::UpperRight;
            if key == "heave" {
                chart = chart.with_level("Archimedes (floating)", 0.0);
            }
            plot::draw(&dir.join(file), &chart)?;
            out.push(Plot {
                file: file.to_string(),
                caption: format!("water_entry: {key} against time at each resolution"),
            });
        }
        Ok(out)
    }
}
