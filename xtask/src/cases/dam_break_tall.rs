//! `dam_break_tall`: collapse of a water column a wide and 2a high (n² = 2) on a dry floor,
//! surge front against Martin & Moyce 1952 (CASES.md §B).
//!
//! Dimensionless time T = t √(2g/a), front z/a, as in Martin & Moyce's Fig. 3. The front z is
//! the **toe on the floor**, decided before any comparison: the largest `x + Δx/2` (the edge of
//! the particle's volume, so that z = a at t = 0) over the fluid particles that are
//!
//! * low: y < a/2 (the toe, not the spray above it), and
//! * attached: at least [`ATTACHED_NEIGHBOURS`] other fluid particles within 2Δx, so that a
//!   droplet thrown ahead of the toe does not count as the front. A particle at the tip of a
//!   one-particle-thick film still qualifies (its neighbours at Δx and ≈ 2Δx behind it).
//!
//! The lead of the plain max x over that front is reported (`splash_lead_over_a`) to show
//! how much the filter matters. The experiment ran ahead of a gate opening in 3D with wall
//! friction; peers (DualSPHysics, PySPH, SPHinXsys) run ahead of it by 14–16 % RMS over T ≤ 3.
//! Their figures in issue 14's table were measured with the front as the largest x of the
//! fluid (no toe filter, no half spacing); `front_rms_t3_max_x` is marea's RMS with that
//! definition, reported beside the gated `front_rms_t3` for a like-for-like comparison.

use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::reference;
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::schemes::{self, DEFAULT, Scheme, SchemeCase, Variant};
use crate::sim::CaseSim;
use std::path::Path;
use std::sync::{LazyLock, Mutex};

/// A tall dam-break case (column a × 2a, n² = 2) measured by its surge front against
/// Martin & Moyce 1952: the laboratory scale of CASES.md and the peers' speed scene.
pub struct DamBreakTall {
    id: &'static str,
    title: &'static str,
    /// Default of the case's constant `a` (m).
    a: f64,
    quick: &'static [u32],
    full: &'static [u32],
    /// The full tier runs to the case's end time (else to [`T_QUICK_END`] as the quick tier).
    full_to_end: bool,
    /// The peers' wall times and front RMS on this scene (the speed report of issue 14).
    peers: &'static [Peer],
    /// The case file (`cases/<file>.ron`).
    file: &'static str,
    /// Known failures of this scene (see [`ValidationCase::known_failures`]), with every
    /// scheme option.
    known: &'static [(&'static str, &'static str)],
}

/// The speed scene's front at a/Δx = 100 (20 000 particles) is just outside the band, with
/// every scheme: an open defect, not a tolerance.
const KOSHIZUKA_FRONT_AT_100: &[(&str, &str)] = &[(
    "front_rms_t3",
    "at a/Δx = 100 (20 000 particles) the front RMS over T ≤ 3 is 0.1701 with the default \
     scheme, the same before and after issue 14's speed work (commit 846b5b4: 0.17007; now \
     0.17007), 0.1701 with StepStart, CFL 2 or CFL 3 + StepStart, 0.1724 with Wendland C2 \
     h/Δx = 1.5 and 0.1723 \
     with Wendland, StepStart and CFL 2 together; at 50 it is 0.1642 (0.1697 with \
     Wendland, either), at 25 0.1537. The toe runs ahead of Martin & Moyce as the peers' \
     does (0.156–0.163 for them at 20 000) and the RMS grows with resolution: cause open \
     (the run-up and impact work of issue 15). With issue 14's own definition of the front \
     (the largest x of the fluid, `front_rms_t3_max_x`), with which its table measured the \
     peers, the RMS is 0.1612 at 50 and 0.1672 at 100 (2026-12-25, CFL 3 + StepStart; \
     the table's 0.161 / 0.167 for marea): inside the band; this gated toe front, which \
     adds half a spacing and drops detached particles, is the stricter measure.",
)];

/// The laboratory scale of CASES.md §B (a = 2.25 in).
pub const DAM_BREAK_TALL: DamBreakTall = DamBreakTall {
    id: "dam_break_tall",
    title: "Dam break of a column a × 2a (a = 0.05715 m, n² = 2): surge front z/a (toe on the \
            floor) against t √(2g/a), Martin & Moyce 1952; RMS relative deviation and mean bias \
            over t √(2g/a) ≤ 3 and over the whole record (peers 14–16 % at a/Δx = 50–100).",
    a: 0.05715,
    quick: &[25],
    full: &[25, 50, 100],
    full_to_end: true,
    peers: &[],
    file: "dam_break_tall",
    known: &[],
};

/// The peers' speed scene (issue 14): a = 1 m, a 4 m × 3 m open tank, to t √(2g/a) = 3.1;
/// 5 000 particles at divisions 50 and 20 000 at 100.
pub const DAM_BREAK_KOSHIZUKA: DamBreakTall = DamBreakTall {
    id: "dam_break_koshizuka",
    title: "Speed scene of the peers: dam break of a column 1 m × 2 m in a 4 m × 3 m open tank \
            (Koshizuka & Oka's geometry), to t √(2g/a) = 3.1; surge front against Martin & \
            Moyce 1952 (RMS over t √(2g/a) ≤ 3, band ≤ 0.17) and wall time beside \
            SPHinXsys, DualSPHysics and PySPH at 5 000 and 20 000 particles (same machine \
            kind, 2 cores).",
    a: 1.0,
    quick: &[25],
    full: &[50, 100],
    full_to_end: false,
    peers: KOSHIZUKA_PEERS,
    file: "dam_break_koshizuka",
    known: KOSHIZUKA_FRONT_AT_100,
};

/// The speed scene under each scheme option of [`schemes::OPTIONS`] (issue 14 item 5):
/// `dam_break_koshizuka_step_start`, `_wendland`, `_fast` (Wendland + StepStart), `_cfl2`,
/// `_cfl2_step_start`, `_cfl3_step_start` and `_fast_cfl2` (all three), full tier only,
/// registered before
/// [`DAM_BREAK_KOSHIZUKA`], which draws them in its speed plot.
pub static KOSHIZUKA_VARIANTS: LazyLock<Vec<Variant>> =
    LazyLock::new(|| schemes::variants(&DAM_BREAK_KOSHIZUKA));

/// A peer code's figures on the speed scene (issue 14's table, measured on this machine
/// kind), at each size it was run.
#[derive(Clone, Copy, Debug)]
pub struct Peer {
    /// Code and scheme.
    pub name: &'static str,
    /// The runs: `(divisions, wall time to t = 0.70 s (s), front RMS against Martin & Moyce
    /// over t √(2g/a) ≤ 3)`; `None` where the run crashed.
    pub runs: &'static [(u32, Option<f64>, Option<f64>)],
}

impl Peer {
    /// The peer's `(wall time, RMS)` at `divisions`, if it was run there.
    fn at(&self, divisions: u32) -> Option<(Option<f64>, Option<f64>)> {
        self.runs
            .iter()
            .find(|r| r.0 == divisions)
            .map(|r| (r.1, r.2))
    }
}

/// Issue 14's peer table: divisions 50 (5 000 particles) and 100 (20 000); PySPH crashed at
/// t = 0.41 s at 20 000.
const KOSHIZUKA_PEERS: &[Peer] = &[
    Peer {
        name: "SPHinXsys (Riemann WCSPH, dual time stepping)",
        runs: &[(50, Some(7.5), Some(0.156)), (100, Some(57.0), Some(0.163))],
    },
    Peer {
        name: "DualSPHysics 5.4 CPU (Verlet, Wendland, f32)",
        runs: &[
            (50, Some(34.0), Some(0.142)),
            (100, Some(220.0), Some(0.156)),
        ],
    },
    Peer {
        name: "PySPH 1.0b2 wcsph",
        runs: &[(50, Some(25.0), Some(0.147)), (100, None, None)],
    },
];

/// Sampling interval of the front in T = t √(2g/a).
const DT_STAR: f64 = 0.05;
/// End of the early window (CASES.md: RMS over T ≤ 3).
const T_EARLY: f64 = 3.0;
/// The quick tier stops here (just past the early window) instead of at the end time.
const T_QUICK_END: f64 = 3.1;
/// Fluid particles within 2Δx a front particle needs (see the module doc).
const ATTACHED_NEIGHBOURS: usize = 2;
/// The peers' band (CASES.md): RMS relative deviation over T ≤ 3 at most 17 %, gated at every
/// resolution and tier (CASES.md states the band for a/Δx ∈ {25, 50, 100}).
const RMS_GATE: f64 = 0.17;

/// One run of a case of this module in this process, for the change from the next coarser
/// run (the harness runs the resolutions coarsest first); the speed plot reads
/// [`schemes`]' records.
struct Record {
    id: &'static str,
    divisions: u32,
    /// T = t √(2g/a) the run was meant to reach.
    t_end_star: f64,
    /// Front RMS over T ≤ 3 (of the part run, when the run stopped).
    rms: f64,
    front: Curve,
}

/// Every run of this process.
static RECORDS: Mutex<Vec<Record>> = Mutex::new(Vec::new());

/// The front (m) of the particles `(x, y)`: see the module doc. Returns `(front, max x + Δx/2)`.
pub fn front(x: &[f64], y: &[f64], a: f64, dx: f64) -> (f64, f64) {
    let all = x.iter().copied().fold(f64::NEG_INFINITY, f64::max) + 0.5 * dx;
    let mut low: Vec<usize> = (0..x.len()).filter(|&i| y[i] < 0.5 * a).collect();
    low.sort_by(|&i, &j| x[j].total_cmp(&x[i]));
    let r2 = (2.0 * dx).powi(2);
    for &i in &low {
        let near = (0..x.len())
            .filter(|&j| j != i && (x[j] - x[i]).powi(2) + (y[j] - y[i]).powi(2) <= r2)
            .take(ATTACHED_NEIGHBOURS)
            .count();
        if near >= ATTACHED_NEIGHBOURS {
            return (x[i] + 0.5 * dx, all);
        }
    }
    (f64::NAN, all)
}

/// RMS relative difference of curve `fine` against curve `coarse` at the abscissae of `fine`
/// inside the range of `coarse` (the same interpolation as
/// [`reference::rms_relative_deviation`]).
fn curve_change(fine: &[(f64, f64)], coarse: &[(f64, f64)]) -> f64 {
    reference::rms_relative_deviation(coarse, fine).0
}

impl ValidationCase for DamBreakTall {
    fn id(&self) -> &'static str {
        self.id
    }

    fn title(&self) -> &'static str {
        self.title
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => self.quick.to_vec(),
            Tier::Full => self.full.to_vec(),
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["front_rms_t3", "front_rms_all"]
    }

    fn known_failures(&self) -> &'static [(&'static str, &'static str)] {
        self.known
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        schemes::run(self, self.id, &DEFAULT, tier, divisions)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut plots = self.plots_as(self.id, runs, dir)?;
        if let Some(p) = self.peers_plot(runs, dir)? {
            plots.push(p);
        }
        Ok(plots)
    }
}

impl SchemeCase for DamBreakTall {
    fn run_scheme(
        &self,
        id: &'static str,
        scheme: &'static Scheme,
        tier: Tier,
        divisions: u32,
    ) -> anyhow::Result<Run> {
        let mut s = CaseSim::start_with(self.file, divisions, scheme.sets)?.named(id);
        let a = s.constant("a", self.a);
        let g = s.constant("g", 9.81);
        let scale = (2.0 * g / a).sqrt(); // T = t · scale
        let t_end_star = match tier {
            Tier::Full if self.full_to_end => s.end_time * scale,
            _ => T_QUICK_END.min(s.end_time * scale),
        };
        let n = (t_end_star / DT_STAR + 1e-9).floor() as usize;
        let mut z: Curve = Vec::with_capacity(n + 1);
        let mut z_all: Curve = Vec::with_capacity(n + 1);
        let mut inside_max = 0usize;
        let times = (0..=n).map(|k| k as f64 * DT_STAR / scale);
        let sampling = s.sample(times, |s, k, _| {
            let ts = k as f64 * DT_STAR;
            let p = s.fluid().particles();
            let (zf, za) = front(&p.x, &p.y, a, s.dx);
            z.push((ts, zf / a));
            z_all.push((ts, za / a));
            inside_max = inside_max.max(s.particles_inside_walls());
            Ok(())
        });
        let inside_end = s.particles_inside_walls();
        let exp = reference::martin_moyce_a2()?;
        let early: Vec<(f64, f64)> = exp.iter().copied().filter(|p| p.0 <= T_EARLY).collect();
        let sim_early: Vec<(f64, f64)> = z
            .iter()
            .copied()
            .filter(|p| p.0 <= T_EARLY + 0.5 * DT_STAR)
            .collect();
        let (rms3, bias3) = reference::rms_relative_deviation(&sim_early, &early);
        let (rms_all, bias_all) = reference::rms_relative_deviation(&z, &exp);
        // Issue 14's definition, with which its table measured the peers: the largest x of
        // the fluid (no toe filter, no half spacing), for a like-for-like comparison.
        let max_x_early: Vec<(f64, f64)> = z_all
            .iter()
            .filter(|p| p.0 <= T_EARLY + 0.5 * DT_STAR)
            .map(|p| (p.0, p.1 - 0.5 * s.dx / a))
            .collect();
        let (rms_max_x, _) = reference::rms_relative_deviation(&max_x_early, &early);
        let covered = exp
            .iter()
            .filter(|p| {
                z.first().is_some_and(|f| p.0 >= f.0) && z.last().is_some_and(|l| p.0 <= l.0)
            })
            .count();
        let splash = z
            .iter()
            .zip(&z_all)
            .filter(|(f, _)| f.0 <= T_EARLY)
            .map(|(f, a)| a.1 - f.1)
            .fold(0.0, f64::max);
        let p = s.fluid().particles();
        let cfg = s.fluid().config().clone();
        let mut run = Run {
            divisions,
            dx: s.dx,
            particles: s.particles(),
            steps: s.steps(),
            wall_s: s.wall_s(),
            snapshot: (0..p.len())
                .map(|i| [p.x[i], p.y[i], cfg.pressure(p.rho[i])])
                .collect(),
            ..Default::default()
        };
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::report("t_star_reached", s.time() * scale, Some(t_end_star), ""),
            Metric::gated("front_rms_t3", rms3, None, Some(RMS_GATE), Bound::Below, ""),
            Metric::report("front_bias_t3", bias3, None, ""),
            Metric::report("front_rms_all", rms_all, None, ""),
            Metric::report("front_rms_t3_max_x", rms_max_x, None, ""),
            Metric::report("front_bias_all", bias_all, None, ""),
            Metric::report("experiment_points_compared_all", covered as f64, None, ""),
            Metric::report("splash_lead_over_a_t3", splash, None, ""),
            Metric::gated(
                "inside_walls_end",
                inside_end as f64,
                Some(0.0),
                Some(0.5),
                Bound::Below,
                "",
            ),
            Metric::report("inside_walls_max", inside_max as f64, Some(0.0), ""),
        ];
        // The speed report: the peers' figures at this size, and marea's time relative to each.
        for (peer, (wall, rms)) in self
            .peers
            .iter()
            .filter_map(|p| p.at(divisions).map(|a| (p, a)))
        {
            let short = peer.name.split(' ').next().unwrap_or(peer.name);
            match wall {
                Some(w) => {
                    run.metrics
                        .push(Metric::report(&format!("{short}_wall_s"), w, None, "s"));
                    run.metrics.push(Metric::report(
                        &format!("wall_over_{short}"),
                        run.wall_s / w,
                        Some(1.0),
                        "",
                    ));
                }
                None => {
                    run.metrics
                        .push(Metric::report(&format!("{short}_completed"), 0.0, None, ""))
                }
            }
            if let Some(r) = rms {
                run.metrics.push(Metric::report(
                    &format!("{short}_front_rms_t3"),
                    r,
                    None,
                    "",
                ));
            }
        }
        // Convergence (CASES.md "converging"): change from the next coarser run of this
        // process, of the RMS deviation and of the front curve itself.
        let mut records = RECORDS.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(coarser) = records
            .iter()
            .filter(|h| {
                h.id == id && h.divisions < divisions && (h.t_end_star - t_end_star).abs() < 1e-9
            })
            .max_by_key(|h| h.divisions)
        {
            run.metrics.push(Metric::report(
                "front_rms_t3_change",
                rms3 - coarser.rms,
                None,
                "",
            ));
            run.metrics.push(Metric::report(
                "front_curve_change_rms",
                curve_change(&z, &coarser.front),
                None,
                "",
            ));
            run.metrics.push(Metric::report(
                "change_from_divisions",
                coarser.divisions as f64,
                None,
                "",
            ));
        }
        records.push(Record {
            id,
            divisions,
            t_end_star,
            rms: rms3,
            front: z.clone(),
        });
        run.series.insert("front".into(), z);
        run.series.insert("front_all".into(), z_all);
        run.series.insert("experiment".into(), exp);
        Ok(run)
    }

    fn plots_as(&self, id: &str, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut c = Chart::new(
            &format!("{id}: surge front, n² = 2 (Martin & Moyce 1952)"),
            "T = t √(2g/a)",
            "z / a",
        );
        c.legend = Legend::UpperLeft;
        if let Some(e) = runs.first().and_then(|r| r.series.get("experiment")) {
            c = c.with(
                "Martin & Moyce 1952, a = 2.25 in",
                e.clone(),
                plot::REFERENCE,
                Style::Points,
            );
        }
        c = c.with_runs(
            runs,
            "front",
            |n| format!("δ-SPH toe, a/Δx = {n}"),
            Style::Line,
        );
        let file = format!("{id}_front.png");
        plot::draw(&dir.join(&file), &c)?;
        let mut plots = vec![Plot {
            file,
            caption: format!(
                "{id}: front z/a against t √(2g/a), experiment (points) and δ-SPH toe (lines)"
            ),
        }];
        if let Some(r) = runs.iter().max_by_key(|r| r.divisions) {
            let t = r.metric("t_star_reached").unwrap_or(f64::NAN);
            let file = format!("{id}_particles.png");
            plot::scatter(
                &dir.join(&file),
                &format!(
                    "{id}: particles at t √(2g/a) = {t:.2}, a/Δx = {}",
                    r.divisions
                ),
                "p (Pa)",
                &r.snapshot,
            )?;
            plots.push(Plot {
                file,
                caption: format!("{id}: particles at the last sample, coloured by pressure"),
            });
        }
        Ok(plots)
    }

    fn speed_metric(&self) -> (&'static str, &'static str) {
        ("front_rms_t3", "front RMS vs Martin & Moyce")
    }

    /// The ledger of the scene holds for every scheme option (its figures name each).
    fn scheme_known_failures(&self, _: &Scheme) -> &'static [(&'static str, &'static str)] {
        self.known
    }
}

impl DamBreakTall {
    /// Front RMS against wall time: marea's runs (one point per resolution) beside the
    /// peers' points at the same sizes (issue 14, item 6); `None` without peers.
    fn peers_plot(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Option<Plot>> {
        let sizes: Vec<u32> = runs
            .iter()
            .map(|r| r.divisions)
            .filter(|&n| self.peers.iter().any(|p| p.at(n).is_some()))
            .collect();
        if sizes.is_empty() {
            return Ok(None);
        }
        // Every scheme of this scene run so far in the process, one curve each (the default
        // case comes last in the registry, so its plot holds them all), points labelled with
        // the number of particles (the peers' sizes).
        let (metric, y_label) = self.speed_metric();
        let curves = schemes::speed_curves(self.id, metric, |n| sizes.contains(&n));
        let mut c = schemes::speed_chart(
            &format!("{}: front RMS (t √(2g/a) ≤ 3) against wall time", self.id),
            y_label,
            "marea: RK4, ",
            &curves,
            |p| format!("  {}", p.particles),
        );
        // The RMS spans 0.14–0.17: a linear axis reads better than a log one.
        c.log_y = false;
        c.legend = Legend::LowerRight;
        let offset = curves.len();
        for (k, peer) in self.peers.iter().enumerate() {
            let pts: Vec<(f64, f64)> = peer
                .runs
                .iter()
                .filter_map(|&(_, w, r)| Some((w?, r?)))
                .collect();
            c = c.with(peer.name, pts, plot::palette(offset + k), Style::LinePoints);
        }
        // Every point (marea's and the peers') in the upper part, the legend (one line per
        // scheme and peer) below them.
        let (lo, hi) = c
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), y| {
                (l.min(y), h.max(y))
            });
        c.y_range = (lo < hi).then(|| {
            let span = hi - lo;
            (lo - 1.4 * span, hi + 0.1 * span)
        });
        let file = format!("{}_speed.png", self.id);
        plot::draw(&dir.join(&file), &c)?;
        Ok(Some(Plot {
            file,
            caption: format!(
                "{}: front RMS against wall time, marea and the peers (issue 14's table) at \
                 5 000 and 20 000 particles",
                self.id
            ),
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_ignores_droplets_and_spray() {
        let dx = 0.01;
        let a = 0.2;
        // A 5 × 3 block on the floor, a lone droplet far ahead on the floor, and spray ahead
        // above a/2.
        let (mut x, mut y) = (vec![], vec![]);
        for i in 0..5 {
            for j in 0..3 {
                x.push((i as f64 + 0.5) * dx);
                y.push((j as f64 + 0.5) * dx);
            }
        }
        x.push(0.5);
        y.push(0.005);
        for k in 0..4 {
            x.push(0.3 + 0.005 * k as f64);
            y.push(0.15);
        }
        let (f, all) = front(&x, &y, a, dx);
        assert!((f - 5.0 * dx).abs() < 1e-12, "{f}");
        assert!((all - 0.505).abs() < 1e-12);
    }
}
