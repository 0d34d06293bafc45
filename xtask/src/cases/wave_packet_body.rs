//! `wave_packet_body` (CASES.md §D): the floating box of Hadžić, Hennig, Perić &
//! Xing-Kaeding 2005 (Appl. Math. Model. 29) hit by a wave packet from a flap, as in Bouscasse
//! et al. 2013 (J. Fluids Struct. 42) — `cases/wave_packet_body.ron`.
//!
//! **Set-up and data.** The papers' tables were not readable here; the set-up is the one the
//! DualSPHysics 5.4 validation example `12_FloatingWaves/CaseFloatingWavesVal` (and SPHERIC
//! test 12) gives for this experiment: depth 0.4 m, a flap hinged at the bed driven by the
//! measured angle history (`cases/data/hadzic2005_flap_angle.csv`), a box 0.10 × 0.05 m of
//! relative density 0.68 centred 2.11 m from the flap, I = 1.4e-3 kg m² for the 0.29 m long
//! model (4.83e-3 kg m²/m), wave probes at 1.16 and 2.66 m. The measured histories (heave,
//! sway, roll of the box, both probes) are the experiment's as distributed with that example
//! (`cases/data/hadzic2005_*.csv`, provenance in their headers). The beach of the tank is
//! replaced by a damping zone (`cases/wave_packet_body.ron`).
//!
//! **Measured.** At the experiment's sample times (6.3–8.1 s for the body, 3–8.2 s and
//! 5–8.2 s for the probes), the simulated histories, linearly interpolated in time from
//! samples every 0.01 s; heave and sway are displacements from the box's position at t = 6 s
//! (at rest, the packet not yet arrived; the data are displacements from rest), roll the
//! angle (counter-clockwise positive, as the data). Reported for each: the RMS difference
//! over the measured range (max − min) and the extremes. CASES.md asks for the error to be
//! reported, with no target; gates: no particle inside a solid and the fluid + body energy
//! residual < 1e-3 (CASES.md §C).
//!
//! Full tier only (the box is 5 Δx high at Δx = 0.01 m, the coarsest meaningful run, which
//! already takes tens of minutes here); `divisions` is the box height over Δx.

use crate::metric::Metric;
use crate::plot::{self, Chart, Legend, Style};
use crate::reference::{interpolate_sorted, load_csv_pairs, shared_data_path};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::{CaseSim, sample_times};
use std::path::Path;

/// The wave-packet case.
pub struct WavePacketBody;

/// The measured series: (key, data file, unit label).
const DATA: [(&str, &str); 5] = [
    ("heave", "hadzic2005_heave.csv"),
    ("sway", "hadzic2005_sway.csv"),
    ("roll", "hadzic2005_roll.csv"),
    ("probe1", "hadzic2005_probe1.csv"),
    ("probe2", "hadzic2005_probe2.csv"),
];

/// RMS of `sim − data` over the data's samples inside the simulated span, over the data's
/// range (max − min); `(rms/range, samples used)`.
pub fn rms_over_range(sim: &[(f64, f64)], data: &[(f64, f64)]) -> (f64, usize) {
    let (mut s2, mut n) = (0.0, 0usize);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &(t, d) in data {
        let v = interpolate_sorted(sim, t);
        if v.is_finite() {
            s2 += (v - d) * (v - d);
            n += 1;
            lo = lo.min(d);
            hi = hi.max(d);
        }
    }
    if n == 0 {
        return (f64::NAN, 0);
    }
    ((s2 / n as f64).sqrt() / (hi - lo), n)
}

impl ValidationCase for WavePacketBody {
    fn id(&self) -> &'static str {
        "wave_packet_body"
    }

    fn title(&self) -> &'static str {
        "Floating box hit by a flap-made wave packet (Hadžić et al. 2005 experiment, set-up \
         of the DualSPHysics/SPHERIC reproduction): heave, sway, roll and two wave probes \
         against the measurements (errors reported)."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![],
            Tier::Full => vec![5, 10],
        }
    }

    fn run(&self, _tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let mut s = CaseSim::start_with(self.id(), divisions, &[("output.energy", "on")])?;
        let depth = s.constant("depth", 0.4);
        let end = s.end_time;
        let (mut heave, mut sway, mut roll, mut p1, mut p2): (Curve, Curve, Curve, Curve, Curve) =
            (vec![], vec![], vec![], vec![], vec![]);
        let (mut res_max, mut inside) = (0.0f64, 0usize);
        let mut rest: Option<[f64; 2]> = None;
        let n = (end / 0.01).round() as usize;
        let sampling = s.sample(sample_times(end, n), |s, k, t| {
            let (_, sys) = s.system_row()?;
            res_max = res_max.max(sys.relative_residual().abs());
            let b = &s.sim().bodies()[0];
            let (x, y) = (b.state.position[0], b.state.position[1]);
            if rest.is_none() && t >= 6.0 - 1e-9 {
                rest = Some([x, y]);
            }
            heave.push((t, y));
            sway.push((t, x));
            roll.push((t, b.state.angle.to_degrees()));
            let g = s.gauge_elevations();
            p1.push((t, g.first().copied().unwrap_or(f64::NAN) - depth));
            p2.push((t, g.get(1).copied().unwrap_or(f64::NAN) - depth));
            if k % 10 == 0 {
                inside = inside.max(s.particles_inside_walls());
            }
            Ok(())
        });
        let rest = rest.unwrap_or([f64::NAN; 2]);
        for p in &mut heave {
            p.1 -= rest[1];
        }
        for p in &mut sway {
            p.1 -= rest[0];
        }
        let mut run = s.run_record(divisions);
        run.metrics.push(Metric::completed_from(&sampling));
        run.metrics.push(Metric::particles_inside_walls(inside));
        run.metrics.push(Metric::residual_fluid_body_max(res_max));
        let sims = [heave, sway, roll, p1, p2];
        for ((key, file), sim) in DATA.iter().zip(sims) {
            let data = load_csv_pairs(&shared_data_path(file))?;
            let (e, used) = rms_over_range(&sim, &data);
            run.metrics.push(Metric::report(
                &format!("{key}_rms_over_range"),
                e,
                Some(0.0),
                "",
            ));
            run.metrics.push(Metric::report(
                &format!("{key}_samples"),
                used as f64,
                None,
                "",
            ));
            let (t0, t1) = (
                data.first().map_or(0.0, |p| p.0),
                data.last().map_or(0.0, |p| p.0),
            );
            let window: Vec<f64> = sim
                .iter()
                .filter(|p| p.0 >= t0 && p.0 <= t1)
                .map(|p| p.1)
                .collect();
            let mx = window.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let mn = window.iter().copied().fold(f64::INFINITY, f64::min);
            let dmx = data.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
            let dmn = data.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
            run.metrics
                .push(Metric::report(&format!("{key}_max"), mx, Some(dmx), ""));
            run.metrics
                .push(Metric::report(&format!("{key}_min"), mn, Some(dmn), ""));
            run.series.insert(key.to_string(), sim);
            run.series.insert(format!("{key}_data"), data);
        }
        Ok(run)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut out = Vec::new();
        for (key, label) in [
            ("heave", "heave (m)"),
            ("sway", "sway (m)"),
            ("roll", "roll (degrees, counter-clockwise)"),
            ("probe1", "η at x = 1.16 m (m)"),
            ("probe2", "η at x = 2.66 m (m)"),
        ] {
            let data = runs
                .last()
                .and_then(|r| r.series.get(&format!("{key}_data")))
                .cloned()
                .unwrap_or_default();
            let (t0, t1) = (
                data.first().map_or(0.0, |p| p.0) - 0.3,
                data.last().map_or(0.0, |p| p.0) + 0.3,
            );
            let mut chart = Chart::new(
                &format!("wave_packet_body: {key} against Hadžić et al. 2005"),
                "t (s)",
                label,
            );
            for (k, r) in runs.iter().enumerate() {
                if let Some(c) = r.series.get(key) {
                    let w: Curve = c
                        .iter()
                        .copied()
                        .filter(|p| p.0 >= t0 && p.0 <= t1)
                        .collect();
                    chart = chart.with(
                        &format!("box/Δx = {}", r.divisions),
                        w,
                        plot::palette(k),
                        Style::Line,
                    );
                }
            }
            chart = chart.with("experiment", data, plot::RGBColor(0, 0, 0), Style::Points);
            chart.legend = Legend::UpperLeft;
            let file = format!("wave_packet_body_{key}.png");
            plot::draw(&dir.join(&file), &chart)?;
            out.push(Plot {
                file,
                caption: format!(
                    "wave_packet_body: {key}, simulation (lines) and experiment (markers)"
                ),
            });
        }
        Ok(out)
    }
}
