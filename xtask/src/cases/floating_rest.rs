//! `floating_rest` (CASES.md §D): the box B = 2D, ρ_B = ρ0/2 of `cases/floating_rest.ron`,
//! started at its Archimedes draft d = D/2 in a tank at rest, a free body (3 DOF) coupled to
//! the fluid inside every RK stage (SPEC §6).
//!
//! Reference (analytic, Archimedes): the box stays at G_y(0) (draft d), upright (GM = 0.417 D
//! > 0) and in place. Measured from the body state sampled every 0.02 s:
//! * `draft_rel_error`: |mean G_y over the second half of the run − G_y(0)| / d — gate < 1 %
//!   (CASES.md);
//! * `max_roll_deg`: max |θ| — gate < 0.5° (CASES.md);
//! * `drift_over_dx`: |G_x(end) − G_x(0)| / Δx — gate < 1: "no drift" read as less than one
//!   particle spacing (decided before the first run; CASES.md gives no figure);
//! * `max_heave_over_d`: max |G_y − G_y(0)| / d (reported);
//! * `particles_inside_walls` (the box included): 0.
//!
//! The full tier runs the case's 50 √(D/g) at D/Δx ∈ {20, 40}; the quick tier 20 √(D/g) at
//! D/Δx = 10 (≈ 30 s).
//!
//! The box is a rigid body, so `numerics.ghost_divergence: Auto` gives its ghosts the wall
//! velocity in the continuity equation. With SPEC §4's mirror instead
//! (`--set numerics.ghost_divergence=Mirror`) the box's ghosts pump energy into the water and
//! the box misses the hard case at D/Δx = 20 over 50 √(D/g): roll 1.65°, drift 3.1 Δx (with
//! the default: roll 0.052°, drift 0.14 Δx, draft error 0.15 %); see the README,
//! `numerics.ghost_divergence`.

use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::{CaseSim, sample_times};
use std::path::Path;

/// The floating-box-at-rest case.
pub struct FloatingRest;

impl ValidationCase for FloatingRest {
    fn id(&self) -> &'static str {
        "floating_rest"
    }

    fn title(&self) -> &'static str {
        "Box B = 2D, ρ_B = ρ0/2 floating at its Archimedes draft in a tank at rest (free \
         body, 3 DOF): draft error < 1 %, roll < 0.5°, drift < Δx, no particle inside a solid."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![10],
            Tier::Full => vec![20, 40],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["draft_rel_error"]
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let mut s = CaseSim::start(self.id(), divisions)?;
        let big_d = s.constant("D", 0.2);
        let g = s.fluid().config().gravity.norm();
        let t_ref = (big_d / g).sqrt();
        let end = match tier {
            Tier::Quick => 20.0 * t_ref,
            Tier::Full => s.end_time,
        };
        let start = s
            .sim()
            .bodies()
            .first()
            .map(|b| b.start)
            .ok_or_else(|| anyhow::anyhow!("floating_rest: the case has no body"))?;
        let draft = 0.5 * big_d;
        let n = (end / 0.02).round().max(1.0) as usize;
        let (mut heave, mut roll, mut sway): (Curve, Curve, Curve) = (vec![], vec![], vec![]);
        let mut inside = 0usize;
        let sampling = s.sample(sample_times(end, n), |s, _, t| {
            let b = s.sim().bodies()[0].state;
            let tt = t / t_ref;
            heave.push((tt, (b.position[1] - start.position[1]) / draft));
            roll.push((tt, b.angle.to_degrees()));
            sway.push((tt, (b.position[0] - start.position[0]) / s.dx));
            inside = inside.max(s.particles_inside_walls());
            Ok(())
        });
        let second: Vec<f64> = heave
            .iter()
            .filter(|p| p.0 >= 0.5 * end / t_ref)
            .map(|p| p.1)
            .collect();
        let mean_heave = second.iter().sum::<f64>() / second.len().max(1) as f64;
        let max_roll = roll.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
        let max_heave = heave.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
        let drift = sway.last().map_or(f64::NAN, |p| p.1.abs());
        let mut run = s.run_record(divisions);
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::gated(
                "draft_rel_error",
                mean_heave.abs(),
                Some(0.0),
                Some(0.01),
                Bound::Below,
                "",
            ),
            Metric::gated(
                "max_roll_deg",
                max_roll,
                Some(0.0),
                Some(0.5),
                Bound::Below,
                "°",
            ),
            Metric::gated(
                "drift_over_dx",
                drift,
                Some(0.0),
                Some(1.0),
                Bound::Below,
                "",
            ),
            Metric::report("max_heave_over_d", max_heave, Some(0.0), ""),
            Metric::report("end_time_over_sqrt_d_g", end / t_ref, None, ""),
            Metric::particles_inside_walls(inside),
        ];
        run.series.insert("heave".into(), heave);
        run.series.insert("roll".into(), roll);
        run.series.insert("sway".into(), sway);
        Ok(run)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut out = Vec::new();
        for (key, label, file) in [
            ("heave", "(G_y − G_y(0)) / d", "floating_rest_heave.png"),
            ("roll", "θ (degrees)", "floating_rest_roll.png"),
            ("sway", "(G_x − G_x(0)) / Δx", "floating_rest_sway.png"),
        ] {
            let mut chart = Chart::new(
                &format!("floating_rest: {key} of the box at rest (reference 0)"),
                "t √(g/D)",
                label,
            )
            .with_runs(runs, key, |n| format!("D/Δx = {n}"), Style::Line);
            chart.legend = Legend::UpperLeft;
            chart = chart.with_level("Archimedes (at rest)", 0.0);
            plot::draw(&dir.join(file), &chart)?;
            out.push(Plot {
                file: file.to_string(),
                caption: format!("floating_rest: {key} against time at each resolution"),
            });
        }
        Ok(out)
    }
}
