//! `wave_maker` (CASES.md §D): the piston wave maker of `cases/wave_maker.ron` (depth h, a
//! piston given by its target wave height H and period T, damping zone at the far end); and
//! the measurement shared with the flap wave maker ([`super::wave_flap`]).
//!
//! Reference (analytic, computed here independently of the library's wave-maker module):
//! linear wave-maker theory (Havelock 1929; Biesel 1951; Dean & Dalrymple 1991 §6.2). A paddle
//! whose horizontal displacement is (S/2) f(z) sin ωt (f(0) = 1, S the stroke at the
//! still-water level) makes the progressive wave of height
//!
//! ```text
//! H/S = 4 sinh(kh) · k ∫_{-h}^{0} f(z) cosh k(h + z) dz / (sinh 2kh + 2kh)
//! ```
//!
//! ([`havelock_transfer`], Simpson quadrature; f = 1 for a piston, f = (h + z)/h for a flap
//! hinged at the floor), k from ω² = g k tanh kh ([`wavenumber`], Newton's method).
//!
//! Measured:
//! * `stroke`: the paddle's stroke at the still-water level, read from the placement of the
//!   paddle's solid over one period after the ramp (the prescribed motion the library built
//!   from the case's target height), and `stroke_height_rel_error` =
//!   |S (H/S)_Havelock − H_target| / H_target — gate 10⁻⁶: the library's stroke makes the
//!   target wave by this independent theory;
//! * at each gauge, the mean crest-to-trough height of the periods of the developed wave,
//!   against the case's target height H — gate: CASES.md's 5 % at every gauge. The periods
//!   are whole periods `[t0 + jT, t0 + (j+1)T]` from t0 = ramp + x/c_g + T/2 (half a period
//!   behind the developed wave's arrival at the group speed c_g) until the end of the run or
//!   the arrival of the reflection from the absorber's start x_a, ramp/2 + (2 x_a − x)/c_g,
//!   whichever is first ("before reflections arrive"); of those, the developed wave's are the
//!   ones from which linear theory's own transient ([`linear_transient`], the same paddle
//!   motion from rest) stays within 1 % of H. Its first periods behind the front overshoot (a
//!   dispersive front, growing with the distance): they are reported as `front_height` against
//!   the linear transient's first period, not gated (`window` and `periods` report where the
//!   gated periods start and how many there are);
//! * `particles_inside_walls`: the maximum over the samples — gate 0.
//!
//! Both tiers run the case's 10.8 s in its 10 m flume (G3 at 3 m then has three developed
//! periods before the reflection from 8 m could arrive): the quick tier at h/Δx = 10 (the wave
//! height is then 1.2 Δx), the full tier at h/Δx ∈ {20, 40}.

use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::{CaseSim, sample_times, workspace_root};
use anyhow::Context;
use marea_case::{MotionSpec, PaddleSpec};
use std::path::Path;

/// A wave-maker case: the piston (`cases/wave_maker.ron`, [`WAVE_MAKER`]) and the flap
/// ([`super::wave_flap::WAVE_FLAP`]) share everything but the case file and the title.
pub struct WaveCase {
    /// The case id, also the name of its file in `cases/`.
    pub id: &'static str,
    /// The one-line description of the report.
    pub title: &'static str,
}

/// The piston wave-maker case.
pub const WAVE_MAKER: WaveCase = WaveCase {
    id: "wave_maker",
    title: "Piston wave maker (h = 0.4 m, H = 0.0496 m, T = 1.2 s) with a damping zone: wave \
            height at three gauges against the target height of linear wave-maker theory \
            (< 5 %).",
};

/// CASES.md: wave height within 5 % of linear theory.
const GATE: f64 = 0.05;

/// A period belongs to the developed wave when linear theory's own transient
/// ([`linear_transient`]) is within 1 % of the steady height from it on: a fifth of the gate,
/// so that the front's overshoot is not charged to the solver.
const DEVELOPED: f64 = 0.01;

/// The stroke read from the paddle's placement against the target height: the library and
/// this reference solve the same linear theory, to round-off and quadrature error.
const STROKE_GATE: f64 = 1e-6;

/// k of the linear dispersion relation ω² = g k tanh(k h) (1/m), by Newton's method from the
/// deep-water guess.
pub fn wavenumber(omega: f64, depth: f64, g: f64) -> f64 {
    let mut k = (omega * omega / g).max(omega / (g * depth).sqrt());
    for _ in 0..50 {
        let t = (k * depth).tanh();
        let f = g * k * t - omega * omega;
        let df = g * t + g * k * depth * (1.0 - t * t);
        let dk = f / df;
        k -= dk;
        if dk.abs() < 1e-14 * k {
            break;
        }
    }
    k
}

/// The group speed of linear waves, c_g = (ω/k)(1 + 2kh/sinh 2kh)/2 (m/s), k from
/// [`wavenumber`].
pub fn group_speed(omega: f64, depth: f64, g: f64) -> f64 {
    let k = wavenumber(omega, depth, g);
    let kh = k * depth;
    0.5 * omega / k * (1.0 + 2.0 * kh / (2.0 * kh).sinh())
}

/// The linear wave-maker transfer function H/S of a paddle of shape `f` (Havelock 1929; Dean
/// & Dalrymple 1991 §6.2): `4 sinh kh · k ∫_{-h}^{0} f(z) cosh k(h + z) dz / (sinh 2kh + 2kh)`,
/// with `f` given as a function of s = (h + z)/h ∈ [0, 1] (0 at the floor, 1 at the still-water
/// level), integrated by composite Simpson's rule over 4000 intervals.
pub fn havelock_transfer(kh: f64, f: impl Fn(f64) -> f64) -> f64 {
    let n = 4000;
    let ds = 1.0 / n as f64;
    let mut sum = 0.0;
    for i in 0..=n {
        let s = i as f64 * ds;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += w * f(s) * (kh * s).cosh();
    }
    // k ∫_{-h}^{0} f cosh k(h + z) dz = kh ∫_0^1 f(s) cosh(kh s) ds.
    let integral = kh * sum * ds / 3.0;
    4.0 * kh.sinh() * integral / ((2.0 * kh).sinh() + 2.0 * kh)
}

/// Crest-to-trough height of each whole period `[t0 + kT, t0 + (k+1)T]` of `eta` (t, η)
/// that ends by `t1`.
fn period_heights(eta: &[(f64, f64)], t0: f64, t1: f64, period: f64) -> Vec<f64> {
    let n = ((t1 - t0) / period + 1e-9).floor().max(0.0) as usize;
    (0..n)
        .map(|k| {
            let (a, b) = (t0 + k as f64 * period, t0 + (k + 1) as f64 * period);
            let (mx, mn) = eta
                .iter()
                .filter(|p| p.0 >= a && p.0 <= b)
                .fold((f64::NEG_INFINITY, f64::INFINITY), |(mx, mn), p| {
                    (mx.max(p.1), mn.min(p.1))
                });
            mx - mn
        })
        .collect()
}

/// The wave maker of a case file, as written there.
#[derive(Clone, Debug)]
pub struct MakerSpec {
    /// The paddle's solid.
    pub solid: String,
    /// Its hinge (flap) or `None` (piston).
    pub hinge: Option<(f64, f64)>,
    /// Target wave height (m).
    pub height: f64,
    /// Period (s).
    pub period: f64,
    /// Still-water depth (m).
    pub depth: f64,
    /// Ramp (s).
    pub ramp: f64,
    /// Where the first damping zone facing away from the paddle starts (m): the nearest place
    /// the wave can be reflected from; `None` without one.
    pub absorber: Option<f64>,
}

impl MakerSpec {
    /// The paddle's horizontal displacement over its displacement at the still-water level,
    /// as a function of s = (h + z)/h: 1 for a piston; for a flap hinged at height y_h,
    /// (s − y_h/h)/(1 − y_h/h) above the hinge and 0 below (the fixed wall under it).
    pub fn shape(&self, s: f64) -> f64 {
        match self.hinge {
            None => 1.0,
            Some((_, yh)) => {
                let l = yh / self.depth;
                ((s - l) / (1.0 - l)).max(0.0)
            }
        }
    }

    /// The paddle's transfer function H/S at `kh` ([`havelock_transfer`] of [`Self::shape`]).
    pub fn transfer(&self, kh: f64) -> f64 {
        havelock_transfer(kh, |s| self.shape(s))
    }
}

/// Reads the (single) `WaveMaker` motion of `cases/<id>.ron`.
pub fn maker_spec(id: &str) -> anyhow::Result<MakerSpec> {
    let path = workspace_root().join("cases").join(format!("{id}.ron"));
    let case = marea_case::Case::load(&path).with_context(|| format!("loading {id}"))?;
    let absorber = case
        .numerics
        .damping_zones
        .iter()
        .filter(|z| z.end > z.start)
        .map(|z| z.start)
        .reduce(f64::min);
    case.solids
        .iter()
        .find_map(|s| match &s.motion {
            MotionSpec::WaveMaker {
                kind,
                height,
                period,
                depth,
                ramp,
            } => Some(MakerSpec {
                solid: s.name.clone(),
                hinge: match kind {
                    PaddleSpec::Piston => None,
                    PaddleSpec::Flap { hinge } => Some(*hinge),
                },
                height: *height,
                period: *period,
                depth: *depth,
                ramp: *ramp,
                absorber,
            }),
            _ => None,
        })
        .with_context(|| format!("{id}: no solid has a WaveMaker motion"))
}

/// The x at which the paddle's face (the body-frame vertical through `x_face`) crosses the
/// still-water level y = `depth` at time `t` (m), from the placement of solid `b`.
fn face_at_still_water(s: &CaseSim, b: usize, x_face: f64, depth: f64, t: f64) -> f64 {
    let walls = s.sim().walls().expect("a wave maker has solids");
    let frame = walls.frame_at(b, t);
    let (c, sn) = (frame.rotation.cos_angle(), frame.rotation.sin_angle());
    let (tx, ty) = (frame.translation.vector.x, frame.translation.vector.y);
    let place = |x: f64, y: f64| (c * x - sn * y + tx, sn * x + c * y + ty);
    let (a, bb) = (place(x_face, 0.0), place(x_face, depth));
    a.0 + (bb.0 - a.0) * (depth - a.1) / (bb.1 - a.1)
}

/// The linear-theory elevation of the progressive wave a paddle makes from rest (m), at
/// distance `x` from it and the times `ts`: the paddle's velocity at the still-water level
/// U(t) = d/dt [(S/2) r(t) sin ωt] (r the half-cosine ramp of the case), its Fourier transform
/// Û(Ω) = ∫ U e^{iΩt} dt, and each frequency carried by the transfer function of linear
/// wave-maker theory (Havelock 1929; Dean & Dalrymple 1991 §6.2) along k(Ω):
///
/// ```text
/// η(x, t) = (1/π) Re ∫_0^∞ Û(Ω) (H/S)(Ω)/Ω · e^{i(k(Ω) x − Ω t)} dΩ
/// ```
///
/// (a monochromatic U = (S/2) ω cos ωt gives η = (H/2) cos(kx − ωt)). The evanescent modes
/// are left out (at x ≥ 2h they are below e⁻⁶ of the paddle's motion). Quadratures: U sampled
/// every T/100 (trapezoidal rule) up to the last time asked for, t_max, then tapered off over
/// 2T (by causality this changes nothing before t_max); Ω by the midpoint rule on (0, 4ω] in
/// steps of 2π/(4 (t_max + 2T + x/c_g)). This holds the wave train's dispersive front: its
/// first crests overshoot the steady height (a Fresnel-integral envelope) by more the farther
/// the gauge is.
pub fn linear_transient(spec: &MakerSpec, stroke: f64, g: f64, x: f64, ts: &[f64]) -> Vec<f64> {
    use std::f64::consts::PI;
    let (period, ramp, depth) = (spec.period, spec.ramp, spec.depth);
    let omega = 2.0 * PI / period;
    let t_max = ts.iter().copied().fold(period, f64::max);
    // The paddle's motion is tapered off (half-cosine, over 2T) after t_max: by causality that
    // changes nothing up to t_max, and it keeps the signal's spectrum narrow.
    let (t_stop, taper) = (t_max, 2.0 * period);
    let t_signal = t_stop + taper;
    let dt = period / 100.0;
    let n_t = (t_signal / dt).ceil() as usize;
    let half_cosine = |s: f64| {
        let s = s.clamp(0.0, 1.0);
        (0.5 * (1.0 - (PI * s).cos()), 0.5 * PI * (PI * s).sin())
    };
    let velocity = |t: f64| {
        let (a, da) = if ramp > 0.0 {
            half_cosine(t / ramp)
        } else {
            (1.0, 0.0)
        };
        let da = if ramp > 0.0 { da / ramp } else { 0.0 };
        let (b, db) = half_cosine((t_signal - t) / taper);
        let (r, dr) = (a * b, da * b - a * db / taper);
        0.5 * stroke * (dr * (omega * t).sin() + r * omega * (omega * t).cos())
    };
    let u: Vec<f64> = (0..=n_t).map(|n| velocity(n as f64 * dt)).collect();
    // The Ω step sets the period of the synthesis in time, 2π/dΩ: four times the signal plus
    // its travel to x at the group speed, so that no image of the wave train reaches back.
    let cg = group_speed(omega, depth, g);
    let d_omega = 2.0 * PI / (4.0 * (t_signal + x / cg));
    let n_omega = (4.0 * omega / d_omega).ceil() as usize;
    // Per frequency: Û(Ω) (H/S)(Ω)/Ω dΩ/π and k(Ω).
    let modes: Vec<(f64, f64, f64, f64)> = (0..n_omega)
        .map(|m| {
            let w = (m as f64 + 0.5) * d_omega;
            let (mut re, mut im) = (0.0, 0.0);
            for (n, un) in u.iter().enumerate() {
                let wt = w * n as f64 * dt;
                let trap = if n == 0 || n == n_t { 0.5 } else { 1.0 };
                re += trap * un * wt.cos();
                im += trap * un * wt.sin();
            }
            let k = wavenumber(w, depth, g);
            let c = spec.transfer(k * depth) / w * d_omega / PI * dt;
            (w, k, c * re, c * im)
        })
        .collect();
    ts.iter()
        .map(|&t| {
            modes
                .iter()
                .map(|&(w, k, re, im)| {
                    let ph = k * x - w * t;
                    re * ph.cos() - im * ph.sin()
                })
                .sum()
        })
        .collect()
}

/// Runs a wave-maker case (`wave_maker`, `wave_flap`) at `divisions` and measures it (module
/// docs). The paddle's shape f for the reference: a piston for a `Piston`, a flap hinged at
/// the floor for a `Flap` (f = s over a fixed wall below a hinge above the floor).
pub fn run_wave_case(id: &str, divisions: u32) -> anyhow::Result<Run> {
    let spec = maker_spec(id)?;
    let mut s = CaseSim::start(id, divisions)?;
    let (depth, period) = (spec.depth, spec.period);
    let g = s.fluid().config().gravity.norm();
    let omega = 2.0 * std::f64::consts::PI / period;
    let k = wavenumber(omega, depth, g);
    let kh = k * depth;
    let transfer = spec.transfer(kh);
    // The paddle's stroke at the still-water level over the first period after the ramp.
    let b = s
        .sim()
        .walls()
        .and_then(|w| w.solids().iter().position(|x| x.name == spec.solid))
        .with_context(|| format!("{id}: no solid `{}` in the scene", spec.solid))?;
    let x_face = spec.hinge.map_or(0.0, |h| h.0);
    let t0 = spec.ramp;
    let xs: Vec<f64> = (0..=400)
        .map(|i| face_at_still_water(&s, b, x_face, depth, t0 + period * i as f64 / 400.0))
        .collect();
    let stroke = xs.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - xs.iter().copied().fold(f64::INFINITY, f64::min);
    let paddle: Curve = sample_times(s.end_time, (s.end_time / 0.01).round() as usize)
        .iter()
        .map(|&t| {
            (
                t / period,
                (face_at_still_water(&s, b, x_face, depth, t) - x_face) / (0.5 * stroke),
            )
        })
        .collect();
    let cg = group_speed(omega, depth, g);
    let end = s.end_time;
    let xs: Vec<f64> = s.sim().gauges().iter().map(|g| g.x).collect();
    let names: Vec<String> = s.sim().gauges().iter().map(|g| g.name.clone()).collect();
    let mut eta: Vec<Curve> = vec![Vec::new(); xs.len()];
    let mut inside = 0usize;
    let times = sample_times(end, (end / 0.01).round() as usize);
    let sampling = s.sample(times, |s, _, t| {
        for (c, e) in eta.iter_mut().zip(s.gauge_elevations()) {
            c.push((t, e - depth));
        }
        inside = inside.max(s.particles_inside_walls());
        Ok(())
    });
    let h_target = spec.height;
    let mut run = s.run_record(divisions);
    run.metrics.push(Metric::completed_from(&sampling));
    run.metrics
        .push(Metric::report("target_height", h_target, None, "m"));
    run.metrics.push(Metric::report("kh", kh, None, ""));
    run.metrics
        .push(Metric::report("havelock_transfer", transfer, None, ""));
    run.metrics.push(Metric::report(
        "stroke",
        stroke,
        Some(h_target / transfer),
        "m",
    ));
    run.metrics.push(Metric::gated(
        "stroke_height_rel_error",
        ((stroke * transfer - h_target) / h_target).abs(),
        None,
        Some(STROKE_GATE),
        Bound::Below,
        "",
    ));
    run.metrics.push(Metric::particles_inside_walls(inside));
    let stroke_theory = h_target / transfer;
    for (i, name) in names.iter().enumerate() {
        let x = xs[i];
        // Whole periods from half a period behind the developed wave's arrival at the group
        // speed, until the end or the reflection from the absorber's start arrives (the wave
        // at mid-ramp travelling there and back at c_g), whichever is first.
        let t0 = spec.ramp + x / cg + 0.5 * period;
        let t1 = spec
            .absorber
            .map_or(end, |xz| end.min(0.5 * spec.ramp + (2.0 * xz - x) / cg));
        let ts: Vec<f64> = eta[i].iter().map(|p| p.0).collect();
        let linear: Curve = ts
            .iter()
            .copied()
            .zip(linear_transient(&spec, stroke_theory, g, x, &ts))
            .collect();
        let sph = period_heights(&eta[i], t0, t1, period);
        let theory = period_heights(&linear, t0, t1, period);
        // The developed wave: the periods after which linear theory's own heights all stay
        // within DEVELOPED of the steady height (the dispersive front has passed).
        let first = (0..=theory.len())
            .find(|&k| {
                theory[k..]
                    .iter()
                    .all(|h| ((h - h_target) / h_target).abs() < DEVELOPED)
            })
            .unwrap_or(theory.len());
        let developed = &sph[first..];
        let h = if developed.is_empty() {
            f64::NAN
        } else {
            developed.iter().sum::<f64>() / developed.len() as f64
        };
        run.metrics.push(Metric::report(
            &format!("window_{name}"),
            t0 + first as f64 * period,
            None,
            "s",
        ));
        run.metrics.push(Metric::report(
            &format!("periods_{name}"),
            developed.len() as f64,
            None,
            "",
        ));
        run.metrics.push(Metric::report(
            &format!("height_{name}"),
            h,
            Some(h_target),
            "m",
        ));
        run.metrics.push(Metric::gated(
            &format!("height_rel_error_{name}"),
            ((h - h_target) / h_target).abs(),
            None,
            Some(GATE),
            Bound::Below,
            "",
        ));
        if let (Some(&front), Some(&front_theory)) = (sph.first(), theory.first()) {
            run.metrics.push(Metric::report(
                &format!("front_height_{name}"),
                front,
                Some(front_theory),
                "m",
            ));
            run.metrics.push(Metric::report(
                &format!("front_rel_error_{name}"),
                (front - front_theory) / front_theory,
                None,
                "",
            ));
        }
        let scale = |c: &[(f64, f64)]| -> Curve {
            c.iter()
                .map(|p| (p.0 / period, p.1 / (0.5 * h_target)))
                .collect()
        };
        run.series.insert(format!("eta_{name}"), scale(&eta[i]));
        run.series.insert(format!("linear_{name}"), scale(&linear));
    }
    run.series.insert("paddle".into(), paddle);
    Ok(run)
}

/// The gauge chart of a wave-maker case: η/(H/2) at each gauge against t/T, the paddle's
/// displacement at the still-water level over S/2, and ±1.
pub fn plot_wave_case(id: &str, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
    let Some(r) = runs.last() else {
        return Ok(vec![]);
    };
    let mut chart = Chart::new(
        &format!(
            "{id}, h/Δx = {}: surface elevation at the gauges",
            r.divisions
        ),
        "t / T",
        "η / (H/2), paddle x / (S/2)",
    );
    chart.legend = Legend::LowerLeft;
    for (k, (name, c)) in r
        .series
        .iter()
        .filter(|(n, _)| n.starts_with("eta_"))
        .enumerate()
    {
        let gauge = name.trim_start_matches("eta_");
        chart = chart.with(gauge, c.clone(), plot::palette(k), Style::Line);
        if let Some(l) = r.series.get(&format!("linear_{gauge}")) {
            let plot::RGBColor(cr, cg, cb) = plot::palette(k);
            let light = |v: u8| v + (255 - v) / 2;
            chart = chart.with(
                &format!("{gauge}, linear theory"),
                l.clone(),
                plot::RGBColor(light(cr), light(cg), light(cb)),
                Style::Line,
            );
        }
    }
    if let Some(p) = r.series.get("paddle") {
        chart = chart.with(
            "paddle at still water",
            p.clone(),
            plot::RGBColor(150, 150, 150),
            Style::Line,
        );
    }
    chart = chart.with_level("target ±H/2", 1.0).with_level("", -1.0);
    let file = format!("{id}_gauges.png");
    plot::draw(&dir.join(&file), &chart)?;
    Ok(vec![Plot {
        file,
        caption: format!(
            "{id}: surface elevation at the gauges scaled by the target H/2 (black), linear \
             theory's transient from the same paddle motion (light, same hue), and the \
             paddle's displacement at the still-water level scaled by S/2 (grey)"
        ),
    }])
}

impl ValidationCase for WaveCase {
    fn id(&self) -> &'static str {
        self.id
    }

    fn title(&self) -> &'static str {
        self.title
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![10],
            Tier::Full => vec![20, 40],
        }
    }

    fn error_metrics(&self) -> &'static [&'static str] {
        &["height_rel_error_G2"]
    }

    fn run(&self, _tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        run_wave_case(self.id(), divisions)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        plot_wave_case(self.id(), runs, dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Biesel's piston transfer function H/S = 2 (cosh 2kh − 1)/(sinh 2kh + 2kh) (Dean &
    /// Dalrymple 1991 eq. 6.21), the closed form of [`havelock_transfer`] with f = 1.
    fn piston_transfer(kh: f64) -> f64 {
        2.0 * ((2.0 * kh).cosh() - 1.0) / ((2.0 * kh).sinh() + 2.0 * kh)
    }

    #[test]
    fn dispersion_and_transfer_function() {
        // Shallow water: k ≈ ω/√(gh); deep water: k ≈ ω²/g.
        let g = 9.81;
        let k = wavenumber(0.1, 1.0, g);
        assert!((k - 0.1 / g.sqrt()).abs() / k < 1e-3);
        let k = wavenumber(10.0, 100.0, g);
        assert!((k - 100.0 / g).abs() / k < 1e-9);
        let k = wavenumber(5.235987755982989, 0.4, g);
        assert!(((g * k * (k * 0.4).tanh()) - 27.415568).abs() < 1e-4);
        // Limits of Biesel's function: kh → 0 gives kh (shallow water), kh → ∞ gives 2.
        assert!((piston_transfer(1e-3) - 1e-3).abs() < 1e-6);
        assert!((piston_transfer(20.0) - 2.0).abs() < 1e-6);
    }

    /// The linear transient: nothing before the fastest (shallow-water) signal can arrive, and
    /// the steady progressive wave (H/2) cos(kx − ωt) long after the ramp and the front, for
    /// a piston and a flap.
    #[test]
    fn linear_transient_starts_at_rest_and_settles_to_the_steady_wave() {
        let g = 9.81;
        for hinge in [None, Some((0.0, 0.0))] {
            let spec = MakerSpec {
                solid: "paddle".into(),
                hinge,
                height: 0.05,
                period: 1.2,
                depth: 0.4,
                ramp: 2.4,
                absorber: None,
            };
            let omega = 2.0 * std::f64::consts::PI / spec.period;
            let k = wavenumber(omega, spec.depth, g);
            let stroke = spec.height / spec.transfer(k * spec.depth);
            let x = 3.0;
            let early: Vec<f64> = (0..50).map(|i| i as f64 * 0.02).collect();
            let before = linear_transient(&spec, stroke, g, x, &early);
            // x/√(gh) = 1.5 s: at t < 1 s only the ramp's precursor, below 1e-3 H.
            assert!(
                before.iter().all(|e| e.abs() < 1e-3 * spec.height),
                "{before:?}"
            );
            let late: Vec<f64> = (0..120).map(|i| 14.0 + i as f64 * 0.01).collect();
            let eta = linear_transient(&spec, stroke, g, x, &late);
            for (t, e) in late.iter().zip(&eta) {
                let steady = 0.5 * spec.height * (k * x - omega * t).cos();
                assert!(
                    (e - steady).abs() < 0.01 * spec.height,
                    "t {t}: {e} vs {steady}"
                );
            }
        }
    }

    /// The quadrature of the Havelock integral against the closed forms of Biesel's piston
    /// and bottom-hinged flap (Dean & Dalrymple 1991 eqs. 6.21–6.22).
    #[test]
    fn havelock_quadrature_matches_the_closed_forms() {
        let flap = |kh: f64| {
            4.0 * (kh.sinh() / kh) * (kh * kh.sinh() - kh.cosh() + 1.0)
                / ((2.0 * kh).sinh() + 2.0 * kh)
        };
        for kh in [0.05, 0.5, 1.298, 2.0, 4.0] {
            let p = havelock_transfer(kh, |_| 1.0);
            assert!((p - piston_transfer(kh)).abs() < 1e-12, "piston {kh}: {p}");
            let f = havelock_transfer(kh, |s| s);
            assert!((f - flap(kh)).abs() < 1e-12, "flap {kh}: {f}");
        }
    }
}
