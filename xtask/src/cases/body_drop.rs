//! `body_drop` (CASES.md §D): the non-convex tunnel-hull section of
//! `cases/data/ship_section.csv` (breadth B = 0.30 m, side depth D = 0.20 m, a notch 0.05 m
//! high between two demihulls; mass 23.772 kg/m, ballasted: KG = 0.07 m) released at rest,
//! upright, with its keel line 0.5 D above the water of a tank 1.2 m × 0.45 m
//! (`cases/body_drop.ron`), a free body (3 DOF) coupled to the fluid inside every RK stage
//! (SPEC §6). An absorbing beach (right 0.3 m of the tank) and two vertical dashpots at the deck
//! edges (no stiffness) damp the motion so that the hull comes to rest within a few periods;
//! both act on velocities only and leave the state at rest, hence the equilibrium, unchanged.
//!
//! Reference (analytic hydrostatics of the polygon, computed here from the CSV and the case's
//! mass and KG, not by the solver): the hull is placed at a heel φ (rotation about its keel
//! point K, the middle of the keel line) and a draft d (K at depth d under the waterline
//! y = 0) and clipped against the half-plane y ≤ 0 (Sutherland–Hodgman), which gives the
//! submerged area A_sub and its centroid B. Equilibrium: ρ̄ A_sub = m, with
//! ρ̄ = ρ0 (1 + g z_B / c0²) the mean density of the weakly compressible fluid at rest over the
//! submerged area (z_B: depth of B; a 0.05 % correction), and B vertically under G. For each
//! heel the draft is found by bisection; the heel by bisection on the righting arm
//! GZ(φ) = G_x − B_x (0 for this symmetric hull: upright), and GM = dGZ/dφ (central difference
//! at ±0.1°) shows the upright equilibrium is stable (it is also checked against
//! KB + BM − KG). In the finite tank the displaced water raises the level at rest from the
//! initial depth h0 (Σ m/ρ of the particles over W) to h0 + A_sub / W.
//!
//! Measured from the body state sampled every 0.01 s (draft d(t) = level at rest − K_y(t),
//! heel θ(t) − θ(0)):
//! * `draft_rel_error`: |mean d over the last heave period − d_eq| / d_eq — gate < 1 %
//!   (CASES.md); the period is the observed one (mean spacing of the upward crossings of
//!   d − d_eq after the first impact), the estimate 2π √(2m / (ρ0 g B_wl)) (added mass ≈ m)
//!   where fewer than two crossings are found;
//! * `heel_error_deg`: |mean heel over the last roll period − φ_eq| — gate < 1° (CASES.md);
//!   the roll period is the estimate 2π √(2 I_G / (m g GM)) (added inertia ≈ I_G);
//! * `particles_inside_walls` (the hull included): the maximum over the samples — gate 0;
//! * `completed`: the run reached the end time;
//! * reported: the final draft and heel with d_eq and φ_eq, GM (clipping; reference
//!   KB + BM − KG), the level at rest and the one measured by the two gauges (and the draft
//!   error against it), the impact speed, the plunge (largest d), its energy bound (no added
//!   mass, no radiation, no dashpot), the smallest clearances to the floor and the side walls,
//!   the observed and estimated heave periods, the roll period estimate, the area of the voids
//!   next to the hull at the end (box around the hull from 3Δx under it to 2Δx under the
//!   level: box − hull − Σ m/ρ of the particles in it) and that area over B_wl (the draft it
//!   is worth), the largest heel.
//!
//! The case runs with Fickian particle shifting, the ghosts counted as filled space
//! (`numerics.shifting: Some(Fickian)`, `marea_fluid::shifting`). Without it the entry left a
//! sparse layer under the notch roof that the continuity density keeps (its pressure stood
//! 1 Δx of head above hydrostatic, 6800 Pa/m instead of 9810 across the notch) and the hull
//! floated high: draft error 1.7 % at D/Δx = 12 (2.6 s), 0.87 % at 20 (4 s); with it
//! 0.09 % at 12, 0.84 % at 20 and 0.20 % at 40. The figure at 12 holds a cancellation of
//! static offsets; from 20 to 40 the free surface the gauges measure comes down to the level
//! the particle volumes imply (1.5 mm → 0.7 mm above it) and the error with it.
//!
//! Quick tier: D/Δx = 12 over 2.6 s (≈ 50 s wall on 2 cores); full tier: D/Δx ∈ {20, 40} over
//! the case's 4 s.

use crate::curve::{mean_from, up_crossings};
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::reference::hull::{GM_HEEL, Hull, area_centroid, clip_below, read_polygon};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::{CaseSim, sample_times, workspace_root};
use std::path::Path;

/// The hull polygon, relative to `cases/`.
const HULL_FILE: &str = "data/ship_section.csv";
/// End time of the quick tier (s): the fall and about 2.5 heave periods.
const QUICK_END: f64 = 2.6;
/// Sampling interval of the body state (s).
const SAMPLE_DT: f64 = 0.01;

/// A point (m).
type P = [f64; 2];

/// The particles around the hull now, `(x, y, p / p_scale)`, and the hull's outline (sampled
/// every Δx/4, value: the largest particle value) for the snapshot plot.
fn hull_snapshot(s: &CaseSim, v_rel: &[P], p_scale: f64) -> Vec<[f64; 3]> {
    let b = s.sim().bodies()[0].state;
    let th = b.angle - s.sim().bodies()[0].start.angle;
    let (sn, cs) = th.sin_cos();
    let outline: Vec<P> = v_rel
        .iter()
        .map(|r| {
            [
                b.position[0] + cs * r[0] - sn * r[1],
                b.position[1] + sn * r[0] + cs * r[1],
            ]
        })
        .collect();
    let lo = outline
        .iter()
        .fold([f64::INFINITY; 2], |a, q| [a[0].min(q[0]), a[1].min(q[1])]);
    let hi = outline.iter().fold([f64::NEG_INFINITY; 2], |a, q| {
        [a[0].max(q[0]), a[1].max(q[1])]
    });
    let pad = 0.5 * (hi[0] - lo[0]);
    let q = s.fluid().particles();
    let cfg = s.fluid().config();
    let mut out: Vec<[f64; 3]> = (0..q.len())
        .filter(|&i| {
            q.x[i] > lo[0] - pad && q.x[i] < hi[0] + pad && q.y[i] > lo[1] - pad && q.y[i] < hi[1]
        })
        .map(|i| [q.x[i], q.y[i], cfg.pressure(q.rho[i]) / p_scale])
        .collect();
    let top = out.iter().map(|p| p[2]).fold(0.0, f64::max);
    let n = outline.len();
    for k in 0..n {
        let (a, c) = (outline[k], outline[(k + 1) % n]);
        let m = ((a[0] - c[0]).hypot(a[1] - c[1]) / (0.25 * s.dx))
            .ceil()
            .max(1.0) as usize;
        for j in 0..m {
            let f = j as f64 / m as f64;
            out.push([a[0] + f * (c[0] - a[0]), a[1] + f * (c[1] - a[1]), top]);
        }
    }
    out
}

/// The hull's outline now (scene coordinates), from its vertices relative to G at t = 0.
fn outline_now(s: &CaseSim, v_rel: &[P]) -> Vec<P> {
    let body = &s.sim().bodies()[0];
    let (sn, cs) = (body.state.angle - body.start.angle).sin_cos();
    let g = body.state.position;
    v_rel
        .iter()
        .map(|r| [g[0] + cs * r[0] - sn * r[1], g[1] + sn * r[0] + cs * r[1]])
        .collect()
}

/// Area (m²/m) of the voids next to the hull now: in the box from 3Δx under the hull to
/// `top`, half a breadth either side of it, the box's area minus the hull's part minus the
/// particles' volumes Σ m/ρ (particle centres in the box).
fn void_near_hull(s: &CaseSim, v_rel: &[P], top: f64) -> f64 {
    let outline = outline_now(s, v_rel);
    let x_lo = outline.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    let x_hi = outline
        .iter()
        .map(|p| p[0])
        .fold(f64::NEG_INFINITY, f64::max);
    let y_lo = outline.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min) - 3.0 * s.dx;
    let pad = 0.5 * (x_hi - x_lo);
    let (x0, x1) = (x_lo - pad, x_hi + pad);
    let wet = clip_below(&outline, top);
    let hull_part = if wet.len() >= 3 {
        area_centroid(&wet).0
    } else {
        0.0
    };
    let q = s.fluid().particles();
    let fluid: f64 = (0..q.len())
        .filter(|&i| q.x[i] >= x0 && q.x[i] < x1 && q.y[i] >= y_lo && q.y[i] < top)
        .map(|i| q.m[i] / q.rho[i])
        .sum();
    (x1 - x0) * (top - y_lo) - hull_part - fluid
}

/// The body-drop case.
pub struct BodyDrop;

impl ValidationCase for BodyDrop {
    fn id(&self) -> &'static str {
        "body_drop"
    }

    fn title(&self) -> &'static str {
        "Non-convex tunnel-hull section (B = 0.3 m, 23.8 kg/m, KG = 0.07 m) dropped from 0.5 D \
         onto water (free body, 3 DOF) against the polygon's hydrostatics (clipping): final \
         draft within 1 %, heel within 1°, no particle inside a solid."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![12],
            Tier::Full => vec![20, 40],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["draft_rel_error"]
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let mut s = CaseSim::start(self.id(), divisions)?;
        let cfg = s.fluid().config().clone();
        let g = cfg.gravity.norm();
        let c0 = s.constant("c0", cfg.c0);
        let width = s.constant("W", 1.2);
        let drop = s.constant("drop", 0.1);
        let poly = read_polygon(&workspace_root().join("cases").join(HULL_FILE))?;
        // The ballasted hull: the case's mass, G on the keel point's vertical at KG.
        let probe = Hull::uniform(poly.clone(), 1.0, cfg.rho0, g, c0);
        let (mass, kg) = (s.constant("mass", f64::NAN), s.constant("KG", f64::NAN));
        let g_centre = [probe.keel[0], probe.keel[1] + kg];
        let hull = Hull::new(poly.clone(), mass, g_centre, cfg.rho0, g, c0);
        let eq = hull
            .equilibrium(10f64.to_radians())
            .ok_or_else(|| anyhow::anyhow!("body_drop: no equilibrium heel within ±10°"))?;
        let gm = hull.gm(eq.heel, GM_HEEL);
        let gm_formula = hull.gm_formula(&eq);
        // The initial level from the particles' volumes (the lattice fills whole rows).
        let q = s.fluid().particles();
        let h0 = (0..q.len()).map(|i| q.m[i] / q.rho[i]).sum::<f64>() / width;
        let level = h0 + eq.area / width;
        let b_wl = hull.waterline_breadth(eq.draft);
        let two_pi = 2.0 * std::f64::consts::PI;
        let t_heave = two_pi * (2.0 * hull.mass / (cfg.rho0 * g * b_wl)).sqrt();
        let inertia = s.constant("I_G", f64::NAN);
        let t_roll = two_pi * (2.0 * inertia / (hull.mass * g * gm)).sqrt();
        let bound = hull.plunge_bound(drop);

        let body = s
            .sim()
            .bodies()
            .first()
            .ok_or_else(|| anyhow::anyhow!("body_drop: the case has no body"))?;
        let (start, mp) = (body.start, body.body.mass_properties());
        let (m_sim, c_sim, i_sim) = (mp.mass(), mp.centre(), mp.inertia());
        anyhow::ensure!(
            ((m_sim - hull.mass) / hull.mass).abs() < 1e-9
                && (c_sim[0] - g_centre[0]).hypot(c_sim[1] - g_centre[1]) < 1e-9
                && ((i_sim - inertia) / inertia).abs() < 1e-9,
            "body_drop: the solver's body (m = {m_sim}, G = {c_sim:?}, I_G = {i_sim}) is not the \
             case's constants (mass = {}, G = {g_centre:?} from KG, I_G = {inertia})",
            hull.mass
        );
        let g0 = start.position;
        let k_rel = [hull.keel[0] - g0[0], hull.keel[1] - g0[1]];
        let v_rel: Vec<P> = poly.iter().map(|p| [p[0] - g0[0], p[1] - g0[1]]).collect();

        let end = match tier {
            Tier::Quick => QUICK_END.min(s.end_time),
            Tier::Full => s.end_time,
        };
        let n = (end / SAMPLE_DT).round().max(1.0) as usize;
        let (mut draft, mut heel, mut gauge): (Curve, Curve, Curve) = (vec![], vec![], vec![]);
        let mut fall: Vec<f64> = Vec::new();
        let (mut inside, mut floor, mut wall) = (0usize, f64::INFINITY, f64::INFINITY);
        let sampling = s.sample(sample_times(end, n), |s, _, t| {
            let b = s.sim().bodies()[0].state;
            let th = b.angle - start.angle;
            let (sn, cs) = th.sin_cos();
            let tr = |r: P| {
                [
                    b.position[0] + cs * r[0] - sn * r[1],
                    b.position[1] + sn * r[0] + cs * r[1],
                ]
            };
            draft.push((t, level - tr(k_rel)[1]));
            fall.push(-b.velocity[1]);
            heel.push((t, th.to_degrees()));
            for v in &v_rel {
                let q = tr(*v);
                floor = floor.min(q[1]);
                wall = wall.min(q[0]).min(width - q[0]);
            }
            inside = inside.max(s.particles_inside_walls());
            let e = s.gauge_elevations();
            if !e.is_empty() {
                gauge.push((t, e.iter().sum::<f64>() / e.len() as f64));
            }
            Ok(())
        });
        let t_reached = draft.last().map_or(0.0, |p| p.0);
        let snapshot = hull_snapshot(&s, &v_rel, cfg.rho0 * g * hull.depth());
        let void = void_near_hull(&s, &v_rel, level - 2.0 * s.dx);
        // The first impact: the keel reaches the water.
        let first_wet = draft.iter().position(|p| p.1 > 0.0);
        let impact = first_wet.map_or(f64::NAN, |k| draft[k].0);
        // The sinking speed at the first sample with the keel in the water.
        let impact_speed = first_wet.map_or(f64::NAN, |k| fall[k]);
        let ups = up_crossings(&draft, eq.draft, impact);
        let t_obs = if ups.len() >= 2 {
            (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64
        } else {
            f64::NAN
        };
        let window = if t_obs.is_finite() { t_obs } else { t_heave };
        let from = t_reached - window;
        let d_final = mean_from(&draft, from);
        let heel_final = mean_from(&heel, t_reached - t_roll);
        let level_measured = mean_from(&gauge, from);
        let d_measured = d_final + level_measured - level;
        let plunge = draft.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
        let max_heel = heel.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
        let eq_heel = eq.heel.to_degrees();

        let mut run = Run {
            snapshot,
            ..s.run_record(divisions)
        };
        run.metrics = vec![
            Metric::completed_from(&sampling),
            Metric::gated(
                "draft_rel_error",
                ((d_final - eq.draft) / eq.draft).abs(),
                Some(0.0),
                Some(0.01),
                Bound::Below,
                "",
            ),
            Metric::gated(
                "heel_error_deg",
                (heel_final - eq_heel).abs(),
                Some(0.0),
                Some(1.0),
                Bound::Below,
                "°",
            ),
            Metric::particles_inside_walls(inside),
            Metric::report("final_draft", d_final, Some(eq.draft), "m"),
            Metric::report("final_heel_deg", heel_final, Some(eq_heel), "°"),
            Metric::report("gm", gm, Some(gm_formula), "m"),
            Metric::report("still_water_level", level, None, "m"),
            Metric::report("measured_level", level_measured, Some(level), "m"),
            Metric::report(
                "draft_rel_error_measured_level",
                ((d_measured - eq.draft) / eq.draft).abs(),
                Some(0.0),
                "",
            ),
            Metric::report(
                "impact_speed",
                impact_speed,
                Some((2.0 * g * drop).sqrt()),
                "m/s",
            ),
            Metric::report("plunge_depth", plunge, None, "m"),
            Metric::report("plunge_bound", bound, None, "m"),
            Metric::report("min_floor_clearance", floor, None, "m"),
            Metric::report("min_wall_clearance", wall, None, "m"),
            Metric::report("heave_period", t_obs, Some(t_heave), "s"),
            Metric::report("roll_period_estimate", t_roll, None, "s"),
            Metric::report("void_area_near_hull", void, Some(0.0), "m²"),
            Metric::report("void_over_waterline", void / b_wl, Some(0.0), "m"),
            Metric::report("max_heel_deg", max_heel, None, "°"),
            Metric::report("t_reached", t_reached, Some(end), "s"),
        ];
        run.series.insert("draft".into(), draft);
        run.series.insert("heel".into(), heel);
        Ok(run)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut out = Vec::new();
        // The references, the end time and the averaging window from the first run's metrics.
        let Some(first) = runs.first() else {
            return Ok(out);
        };
        let reference = |name: &str| {
            first
                .metrics
                .iter()
                .find(|m| m.name == name)
                .and_then(|m| m.reference)
                .unwrap_or(f64::NAN)
        };
        let (d_eq, heel_eq, t_end) = (
            reference("final_draft"),
            reference("final_heel_deg"),
            reference("t_reached"),
        );
        // The averaging windows: the observed heave period, the estimated roll period.
        let heave = match first.metric("heave_period") {
            Some(t) if t.is_finite() => t,
            _ => reference("heave_period"),
        };
        let roll = first.metric("roll_period_estimate").unwrap_or(heave);
        for (key, label, file, eq, band, window, legend) in [
            (
                "draft",
                "draft at the keel d (m)",
                "body_drop_draft.png",
                d_eq,
                0.01 * d_eq,
                heave,
                Legend::LowerRight,
            ),
            (
                "heel",
                "heel θ (degrees)",
                "body_drop_heel.png",
                heel_eq,
                1.0,
                roll,
                Legend::UpperLeft,
            ),
        ] {
            let mut chart = Chart::new(
                &format!("body_drop: {key} of the dropped hull against hydrostatic equilibrium"),
                "t (s)",
                label,
            )
            .with_runs(runs, key, |n| format!("D/Δx = {n}"), Style::Line);
            chart.legend = legend;
            chart = chart
                .with(
                    "hydrostatic equilibrium",
                    vec![(0.0, eq), (t_end, eq)],
                    plot::RGBColor(0, 0, 0),
                    Style::Line,
                )
                .with(
                    "gate (±1 % / ±1°) over the last period",
                    vec![
                        (t_end - window, eq - band),
                        (t_end, eq - band),
                        (t_end, eq + band),
                        (t_end - window, eq + band),
                        (t_end - window, eq - band),
                    ],
                    plot::RGBColor(200, 0, 0),
                    Style::Line,
                );
            plot::draw(&dir.join(file), &chart)?;
            out.push(Plot {
                file: file.to_string(),
                caption: format!(
                    "body_drop: {key} against time at each resolution, with the clipping \
                     equilibrium and the gate over the averaging window"
                ),
            });
        }
        if let Some(last) = runs.iter().rev().find(|r| !r.snapshot.is_empty()) {
            let file = "body_drop_particles.png";
            plot::scatter(
                &dir.join(file),
                &format!(
                    "body_drop: particles around the hull at the end, D/Δx = {}",
                    last.divisions
                ),
                "p / (ρ0 g D_hull); hull outline",
                &last.snapshot,
            )?;
            out.push(Plot {
                file: file.to_string(),
                caption: "body_drop: the particles around the hull at the end time (finest run), \
                          coloured by pressure, and the hull's outline"
                    .to_string(),
            });
        }
        Ok(out)
    }
}
