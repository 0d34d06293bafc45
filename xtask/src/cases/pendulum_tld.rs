//! `pendulum_tld` (CASES.md §E; thesis ch. 11–12; Bouscasse, Colagrossi, Souto-Iglesias &
//! Cercos-Pita 2014, Phys. Fluids 26, 033103–04): the tank of `cases/pendulum_tld.ron` on a
//! pivot, excited by a mass sliding on a rail with s(t) = A sin Ωt, the liquid free inside.
//!
//! **The rig is ours, not the experiment's.** The tank size, fill depth, pivot position,
//! masses, inertia and sliding-mass law of Bulian et al. (2010) and of the papers above are not
//! in our material (the thesis excerpt holds only the table of contents of chapters 11–12); the
//! case file states the values chosen. So the wet results are compared with no experiment: they
//! are reported (roll response and dissipation against frequency, for three liquids), and the
//! report says so. The liquid's torque is checked against Verhagen & van Wijngaarden's (1965)
//! linear shallow-water theory (thesis §11.4.2) on this tank in prescribed roll, away from
//! resonance: `tank_roll`. Their non-linear theory of the jump near resonance, where this
//! pendulum works, is not implemented.
//!
//! **Dry system (gated).** The case's body, with no fluid load, stepped by
//! `marea_rigid::BodyStepper` (RK4, the runner's body integrator) over 20 periods of the dry
//! pendulum's small oscillations at 400 steps per period, against the one-degree-of-freedom
//! Lagrange equation of [`PivotRail`] integrated with 16 substeps per step: max |θ − θ_ref| /
//! max |θ_ref| ≤ 1e-6 (issue 18's acceptance), with the RK4 order shown by a second run at 200
//! steps per period (reported).
//!
//! **Wet runs.** Each point (liquid, Ω/ω1), from rest, samples every T/40 (T = 2π/Ω):
//! * `roll_amplitude_*`: the first harmonic of θ at Ω over the last half of the run (whole
//!   periods): θ ≈ Θ sin(Ωt − φ), so Θ = √(a² + b²) with a = (2/τ)∫θ sin Ωt, b = (2/τ)∫θ cos Ωt;
//!   `phase_lag_deg_*` φ = atan2(−b, a), the lag of the roll behind the sliding mass's position
//!   (our reading of the thesis' §11.2.3 definitions, which we do not have);
//! * `roll_amplitude_drift_*`: that amplitude over the window's second half against its first
//!   half, minus 1 (0 in a periodic state: how far the window is from one);
//! * `roll_envelope_*`: max |θ| over the same window;
//! * `torque_linear_rms_*`, `torque_linear_ratio_*`: the liquid's moment about the pivot
//!   against Verhagen & van Wijngaarden's linear shallow-water theory (thesis §11.4.2;
//!   [`ShallowRoll`], validated by `tank_roll`) driven by the measured roll from rest: RMS of
//!   the difference over the theory's RMS, and the ratio of the first harmonics, over the
//!   window. Reported: the pendulum works near ω1, where the theory (undamped, linear)
//!   does not hold — these say how far the liquid is from it;
//! * `dissipation_per_cycle_*`: the mechanical energy the tank gives the liquid per period over
//!   the window, −ΔW_fluid / cycles (J/m), and what the liquid received from the tank's ghosts
//!   (`received_per_cycle_*`, Δ∫(P_ghost,p + P_ghost,v) per period; the two differ by the
//!   interface's own loss, below), beside
//!   what the fluid's budget books per period over the window as viscous dissipation in the
//!   bulk (`viscous_dissipation_per_cycle_*`, −Δ∫P_V) and by the δ-term
//!   (`delta_dissipation_per_cycle_*`, −Δ∫P_δ). The viscous part is split with the MLS
//!   decomposition (thesis §5.3; `marea_energy::mls`): the vorticity term
//!   (`mls_vorticity_per_cycle_*`, −∫P_ω^MLS), the divergence term
//!   (`mls_divergence_per_cycle_*`, −∫P_B^MLS), and the free surface's share as the remainder
//!   (`mls_free_surface_per_cycle_*`, −∫P_FS^sub); the walls' viscous power, the ghosts'
//!   own term, is reported beside them (`wall_viscous_per_cycle_*`, −Δ∫P_ghost,v; free-slip
//!   walls, so it is what the ghosts' viscous pairs exchange, not a resolved boundary layer).
//!   The ghosts' viscous power is not in the dissipation sum:
//!   with a moving tank it is the walls' work on the liquid as much as a loss. The difference
//!   is the change of the liquid's energy over the window (zero in a periodic state);
//! * `interface_share_*`: the energy the ghost interface itself made over the run (the ghosts'
//!   work on the liquid plus the liquid's work on the tank; zero for a lossless interface) over
//!   the energy the tank gave the liquid;
//! * the fluid + body budget's relative residual, gated at CASES.md §C's 1e-3 over every point;
//! * `wall_s_*`: the wall time of the point's simulation (the run's line sums the points);
//! * `completed_*`: a point that stops (density guard, particle lost) fails its own gate, with
//!   what it measured up to then, and the other points still run.
//!
//! **Caveat, measured at the full tier (2026-12-22):** the structure has no damping of its own,
//! and 20 periods from rest do not reach a periodic state (the start-up transient still beats),
//! so the per-cycle energies are exchanges over a non-periodic window (negative at some
//! frequencies) and do not converge between h/Δx = 4 and 6; the interface's share is −11 % to
//! −54 %. The response's shape is right (the trough at the tuning frequency, the energy taken
//! from the tank peaking at ω1); the numbers are not yet the study's.
//!
//! Quick tier: water at Ω = ω1, h/Δx = 4, 4 periods. Full tier: water at Ω/ω1 ∈ {0.8, 0.9,
//! 1.0, 1.1, 1.2}, sunflower oil and glycerine at Ω = ω1, 20 periods, h/Δx ∈ {4, 6}.

use crate::curve::first_harmonic;
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, Style};
use crate::reference::pendulum::PivotRail;
use crate::reference::shallow_roll::ShallowRoll;
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use crate::sim::CaseSim;
use marea_rigid::{BodyState, BodyStepper, Motion, RigidBody};
use marea_time::RK4;
use nalgebra::Vector2;
use std::f64::consts::{PI, TAU};
use std::path::Path;

/// The pendulum TLD case.
pub struct PendulumTld;

/// Gate of the dry system against its Lagrange equation (issue 18).
const DRY_GATE: f64 = 1e-6;
/// Dry-system periods and steps per period.
const DRY_PERIODS: usize = 20;
const DRY_STEPS: usize = 400;
/// Samples per excitation period of the wet runs.
const SAMPLES_PER_PERIOD: usize = 40;

/// A liquid: name, ρ0 (kg/m³), ν (m²/s). Our values at 20–25 °C (handbook figures; the
/// thesis' measured properties are not in our material).
#[derive(Clone, Copy, Debug)]
struct Liquid {
    name: &'static str,
    rho0: f64,
    nu: f64,
}

const WATER: Liquid = Liquid {
    name: "water",
    rho0: 1000.0,
    nu: 1.0e-6,
};
const SUNFLOWER_OIL: Liquid = Liquid {
    name: "sunflower_oil",
    rho0: 920.0,
    nu: 5.0e-5,
};
const GLYCERINE: Liquid = Liquid {
    name: "glycerine",
    rho0: 1260.0,
    nu: 1.1e-3,
};

/// The (liquid, Ω/ω1) points of a tier and the number of excitation periods of each run.
fn points(tier: Tier) -> (Vec<(Liquid, f64)>, usize) {
    match tier {
        Tier::Quick => (vec![(WATER, 1.0)], 4),
        Tier::Full => {
            let mut v: Vec<(Liquid, f64)> = [0.8, 0.9, 1.0, 1.1, 1.2]
                .iter()
                .map(|&r| (WATER, r))
                .collect();
            v.push((SUNFLOWER_OIL, 1.0));
            v.push((GLYCERINE, 1.0));
            (v, 20)
        }
    }
}

/// The label of a point in metric and series names, e.g. `water_1.00`.
fn label(liquid: &Liquid, ratio: f64) -> String {
    format!("{}_{ratio:.2}", liquid.name)
}

/// The dry system of `body` (a pivoted body with one internal mass) as a [`PivotRail`].
fn pivot_rail(body: &RigidBody, gravity: Vector2<f64>) -> anyhow::Result<PivotRail> {
    let Motion::Pivot { point } = body.motion() else {
        anyhow::bail!("pendulum_tld: the tank's body must be on a Pivot");
    };
    let [m] = body.internal_masses() else {
        anyhow::bail!("pendulum_tld: the tank's body must have exactly one internal mass");
    };
    let mp = body.mass_properties();
    let r = mp.centre() - *point;
    let o = m.rail_origin_body - *point;
    Ok(PivotRail {
        inertia_pivot: mp.inertia_about(*point),
        mass: mp.mass(),
        centre_from_pivot: [r.x, r.y],
        rail_mass: m.mass,
        rail_origin_from_pivot: [o.x, o.y],
        rail_direction: [m.rail_direction_body.x, m.rail_direction_body.y],
        gravity: [gravity.x, gravity.y],
    })
}

/// The dry body stepped at `steps` per period of `omega0` over [`DRY_PERIODS`] periods against
/// the Lagrange equation: (max |θ − θ_ref| / max |θ_ref|, max |θ_ref|).
fn dry_error(
    body: &RigidBody,
    start: &BodyState,
    gravity: Vector2<f64>,
    omega0: f64,
    steps: usize,
) -> anyhow::Result<(f64, f64)> {
    let reference = pivot_rail(body, gravity)?;
    let [m] = body.internal_masses() else {
        anyhow::bail!("pendulum_tld: one internal mass expected");
    };
    let dt = TAU / omega0 / steps as f64;
    let n = steps * DRY_PERIODS;
    let mut rk = BodyStepper::new(RK4);
    let mut s = *start;
    let mut theta = Vec::with_capacity(n);
    for i in 0..n {
        s = rk
            .step(body, i as f64 * dt, dt, &s, gravity, |_, _, _| [0.0; 3])
            .map_err(|e| anyhow::anyhow!("pendulum_tld: dry step {i}: {e}"))?;
        theta.push(s.angle - start.angle);
    }
    let exact = reference.trajectory(|t| m.law.at(t), dt, n, 16);
    let scale = exact.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    let worst = theta
        .iter()
        .zip(&exact)
        .fold(0.0f64, |a, (x, r)| a.max((x - r).abs()));
    Ok((worst / scale, scale))
}

/// The liquid's moment about the pivot, `rate_moment[k].1`, against the linear shallow-water
/// theory ([`ShallowRoll`], Verhagen & van Wijngaarden 1965 §2) driven by the measured roll
/// `roll` (uniform samples from t = 0; θ̈ from the sampled rates by central differences),
/// over [t0, t1]: (RMS of the difference over the RMS of the theory's moment, the ratio of
/// the first harmonics' amplitudes at `omega`). NaN when there are too few samples.
#[allow(clippy::too_many_arguments)]
fn linear_torque(
    roll: &Curve,
    rate_moment: &[(f64, f64)],
    depth: f64,
    length: f64,
    pivot_below_floor: f64,
    rho: f64,
    g: f64,
    omega: f64,
    t0: f64,
    t1: f64,
) -> (f64, f64) {
    let n = roll.len().min(rate_moment.len());
    if n < 3 {
        return (f64::NAN, f64::NAN);
    }
    let dt = roll[1].0 - roll[0].0;
    let accel: Vec<f64> = (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            (rate_moment[b].0 - rate_moment[a].0) / ((b - a) as f64 * dt)
        })
        .collect();
    let theory = ShallowRoll {
        length,
        depth,
        pivot_below_floor,
        rho,
        g,
    };
    let at = |t: f64| ((t / dt).round() as usize).min(n - 1);
    let lin = theory.moment_history(|t| (roll[at(t)].1, accel[at(t)]), dt, n - 1, 60, false);
    let window = |k: usize| roll[k].0 >= t0 - 1e-9 && roll[k].0 <= t1 + 1e-9;
    let (mut d2, mut l2, mut m) = (0.0, 0.0, 0usize);
    for k in (0..n).filter(|&k| window(k)) {
        d2 += (rate_moment[k].1 - lin[k]).powi(2);
        l2 += lin[k].powi(2);
        m += 1;
    }
    if m == 0 {
        return (f64::NAN, f64::NAN);
    }
    let sph: Curve = (0..n).map(|k| (roll[k].0, rate_moment[k].1)).collect();
    let lin: Curve = (0..n).map(|k| (roll[k].0, lin[k])).collect();
    let ratio = first_harmonic(&sph, omega, t0, t1).0 / first_harmonic(&lin, omega, t0, t1).0;
    ((d2 / l2).sqrt(), ratio)
}

impl ValidationCase for PendulumTld {
    fn id(&self) -> &'static str {
        "pendulum_tld"
    }

    fn title(&self) -> &'static str {
        "Pendulum tuned liquid damper (rig of our choosing: the experiment's numbers are not in \
         our material): dry system against its Lagrange equation (≤ 1e-6 over 20 periods), wet \
         roll response, phase lag and dissipation per cycle against frequency for water, \
         sunflower oil and glycerine (reported, no experiment to compare), fluid + body energy \
         budget (< 1e-3)."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![4],
            Tier::Full => vec![4, 6],
        }
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let (pts, periods) = points(tier);
        let mut metrics = Vec::new();
        let mut series = std::collections::BTreeMap::new();
        let (mut res_all, mut inside, mut steps, mut wall) = (0.0f64, 0usize, 0u64, 0.0f64);
        let (mut dx, mut particles) = (f64::NAN, 0usize);
        let mut snapshot = Vec::new();
        let mut dry_done = false;
        let mut response: Curve = Vec::new();
        let mut dissipation: Curve = Vec::new();
        for (liquid, ratio) in &pts {
            let lab = label(liquid, *ratio);
            let (rho, nu, r) = (
                liquid.rho0.to_string(),
                liquid.nu.to_string(),
                ratio.to_string(),
            );
            let mut s = CaseSim::start_with(
                self.id(),
                divisions,
                &[
                    ("output.energy", "on"),
                    ("physics.rho0", &rho),
                    ("physics.nu", &nu),
                    ("constants.omega_ratio", &r),
                ],
            )?
            .named(format!("{} {lab}", self.id()));
            let g = s.fluid().config().gravity;
            let (depth, big_l) = (s.constant("depth", 0.045), s.constant("L", 0.9));
            let k1 = PI / big_l;
            let omega1 = (g.norm() * k1 * (k1 * depth).tanh()).sqrt();
            let omega = ratio * omega1;
            let period = TAU / omega;
            let (body, start) = {
                let b = s
                    .sim()
                    .bodies()
                    .first()
                    .ok_or_else(|| anyhow::anyhow!("pendulum_tld: the case has no body"))?;
                (b.body.clone(), b.start)
            };
            if !dry_done {
                dry_done = true;
                let s0 = body
                    .internal_masses()
                    .first()
                    .map_or(0.0, |m| m.law.at(0.0)[0]);
                let omega0 = pivot_rail(&body, g)?.linear_omega(s0).ok_or_else(|| {
                    anyhow::anyhow!("pendulum_tld: the dry pendulum has no stable equilibrium")
                })?;
                let (e400, peak) = dry_error(&body, &start, g, omega0, DRY_STEPS)?;
                let (e200, _) = dry_error(&body, &start, g, omega0, DRY_STEPS / 2)?;
                metrics.push(Metric::gated(
                    "dry_roll_error",
                    e400,
                    Some(0.0),
                    Some(DRY_GATE),
                    Bound::Below,
                    "",
                ));
                metrics.push(Metric::report("dry_roll_error_200", e200, Some(0.0), ""));
                metrics.push(Metric::report(
                    "dry_order",
                    (e200 / e400).log2(),
                    Some(4.0),
                    "",
                ));
                metrics.push(Metric::report("dry_roll_peak", peak, None, "rad"));
                metrics.push(Metric::report("dry_omega0", omega0, None, "rad/s"));
                metrics.push(Metric::report("omega1", omega1, None, "rad/s"));
            }
            let end = periods as f64 * period;
            let n = periods * SAMPLES_PER_PERIOD;
            let mut roll: Curve = Vec::with_capacity(n + 1);
            // (ω, the liquid's moment about the pivot) at the samples.
            let mut rate_moment: Vec<(f64, f64)> = Vec::with_capacity(n + 1);
            let Motion::Pivot { point: pivot } = body.motion() else {
                anyhow::bail!("pendulum_tld: the tank's body must be on a Pivot");
            };
            let pivot = *pivot;
            // (t, W_fluid, ∫P_V, ∫P_δ, ∫P_ghost (p + v), ∫P_ghost,v) at the samples.
            let mut work: Vec<(f64, f64, f64, f64, f64, f64)> = Vec::with_capacity(n + 1);
            // (t, P_ω^MLS, P_B^MLS) at the samples.
            let mut split: Vec<(f64, f64, f64)> = Vec::with_capacity(n + 1);
            let (mut res_max, mut interface, mut given_total) = (0.0f64, 0.0, 0.0);
            // A point that stops fails its `completed_*` gate; the other points still run.
            let times = (0..=n).map(|k| end * k as f64 / n as f64);
            let sampling = s.sample(times, |s, k, t| {
                let (row, sys) = s.system_row()?;
                res_max = res_max.max(sys.relative_residual().abs());
                let b = &s.sim().bodies()[0];
                interface = sys.interface;
                given_total = -b.work.fluid;
                roll.push((t, b.state.angle - start.angle));
                let load = &s.sim().solid_loads()[b.solid];
                let (f, r) = (load.force(), b.state.position - pivot);
                rate_moment.push((b.state.omega, load.torque() + r.x * f[1] - r.y * f[0]));
                let i = row.integrals;
                let [gp, gv] = row
                    .ghost_integrals
                    .get(b.solid)
                    .copied()
                    .unwrap_or([f64::NAN; 2]);
                work.push((t, b.work.fluid, i.viscous, i.delta, gp + gv, gv));
                let (po, pb) = row
                    .mls
                    .as_ref()
                    .map_or((f64::NAN, f64::NAN), |m| (m.p_omega, m.p_bulk));
                split.push((t, po, pb));
                if k % SAMPLES_PER_PERIOD == 0 {
                    inside = inside.max(s.particles_inside_walls());
                }
                Ok(())
            });
            inside = inside.max(s.particles_inside_walls());
            // The last half of the run, in whole periods.
            let cycles = (periods / 2).max(1);
            let t0 = end - cycles as f64 * period;
            let (amp, phase) = first_harmonic(&roll, omega, t0, end);
            // Is the window periodic? The first harmonic over its second half against its
            // first half (0 in a periodic state).
            let half = (cycles / 2).max(1) as f64 * period;
            let drift = first_harmonic(&roll, omega, end - half, end).0
                / first_harmonic(&roll, omega, end - 2.0 * half, end - half).0
                - 1.0;
            let envelope = roll
                .iter()
                .filter(|p| p.0 >= t0 - 1e-9)
                .fold(0.0f64, |a, p| a.max(p.1.abs()));
            let at = |t: f64| {
                work.iter()
                    .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
                    .copied()
                    .unwrap_or((t, f64::NAN, f64::NAN, f64::NAN, f64::NAN, f64::NAN))
            };
            let (w0, w1) = (at(t0), at(end));
            let given = -(w1.1 - w0.1) / cycles as f64;
            let viscous = -(w1.2 - w0.2) / cycles as f64;
            let delta = -(w1.3 - w0.3) / cycles as f64;
            let received = (w1.4 - w0.4) / cycles as f64;
            let wall_viscous = -(w1.5 - w0.5) / cycles as f64;
            // The MLS split of the fluid–fluid viscous loss over the window (thesis §5.3):
            // −∫P_ω^MLS and −∫P_B^MLS by the trapezoidal rule on the samples, the free
            // surface's share as the remainder −∫P_FS^sub = −Δ∫P_V − (those two).
            let (mut omega_loss, mut bulk_loss) = (0.0, 0.0);
            for p in split.windows(2).filter(|p| p[0].0 >= t0 - 1e-9) {
                let h = p[1].0 - p[0].0;
                omega_loss -= 0.5 * h * (p[0].1 + p[1].1);
                bulk_loss -= 0.5 * h * (p[0].2 + p[1].2);
            }
            let (omega_loss, bulk_loss) = (omega_loss / cycles as f64, bulk_loss / cycles as f64);
            // The liquid's moment about the pivot against the linear shallow-water theory
            // driven by the measured roll (θ̈ by central differences of ω at the samples).
            // (The theory puts the axis under the floor's mid-length; the floor is y = 0.)
            let (torque_rms, torque_ratio) = if (pivot.x - 0.5 * big_l).abs() < 1e-9 * big_l {
                linear_torque(
                    &roll,
                    &rate_moment,
                    depth,
                    big_l,
                    -pivot.y,
                    liquid.rho0,
                    g.norm(),
                    omega,
                    t0,
                    end,
                )
            } else {
                (f64::NAN, f64::NAN)
            };
            res_all = res_all.max(res_max);
            metrics.push(Metric::completed_as(
                &format!("completed_{lab}"),
                sampling.completed(),
            ));
            metrics.push(Metric::report(
                &format!("wall_s_{lab}"),
                s.wall_s(),
                None,
                "s",
            ));
            metrics.push(Metric::report(
                &format!("t_reached_over_period_{lab}"),
                s.time() / period,
                Some(periods as f64),
                "",
            ));
            metrics.push(Metric::report(
                &format!("roll_amplitude_{lab}"),
                amp,
                None,
                "rad",
            ));
            metrics.push(Metric::report(
                &format!("phase_lag_deg_{lab}"),
                phase.to_degrees(),
                None,
                "°",
            ));
            metrics.push(Metric::report(
                &format!("roll_amplitude_drift_{lab}"),
                drift,
                Some(0.0),
                "",
            ));
            metrics.push(Metric::report(
                &format!("torque_linear_rms_{lab}"),
                torque_rms,
                Some(0.0),
                "",
            ));
            metrics.push(Metric::report(
                &format!("torque_linear_ratio_{lab}"),
                torque_ratio,
                Some(1.0),
                "",
            ));
            metrics.push(Metric::report(
                &format!("roll_envelope_{lab}"),
                envelope,
                None,
                "rad",
            ));
            metrics.push(Metric::report(
                &format!("dissipation_per_cycle_{lab}"),
                given,
                None,
                "J/m",
            ));
            metrics.push(Metric::report(
                &format!("received_per_cycle_{lab}"),
                received,
                None,
                "J/m",
            ));
            metrics.push(Metric::report(
                &format!("viscous_dissipation_per_cycle_{lab}"),
                viscous,
                None,
                "J/m",
            ));
            metrics.push(Metric::report(
                &format!("mls_vorticity_per_cycle_{lab}"),
                omega_loss,
                None,
                "J/m",
            ));
            metrics.push(Metric::report(
                &format!("mls_divergence_per_cycle_{lab}"),
                bulk_loss,
                None,
                "J/m",
            ));
            metrics.push(Metric::report(
                &format!("mls_free_surface_per_cycle_{lab}"),
                viscous - omega_loss - bulk_loss,
                None,
                "J/m",
            ));
            metrics.push(Metric::report(
                &format!("wall_viscous_per_cycle_{lab}"),
                wall_viscous,
                None,
                "J/m",
            ));
            metrics.push(Metric::report(
                &format!("delta_dissipation_per_cycle_{lab}"),
                delta,
                None,
                "J/m",
            ));
            metrics.push(Metric::report(
                &format!("interface_share_{lab}"),
                interface / given_total,
                Some(0.0),
                "",
            ));
            metrics.push(Metric::report(
                &format!("residual_max_{lab}"),
                res_max,
                Some(0.0),
                "",
            ));
            if liquid.name == WATER.name {
                response.push((*ratio, amp));
                dissipation.push((*ratio, given));
            }
            series.insert(
                format!("roll_{lab}"),
                roll.iter().map(|p| (p.0 / period, p.1)).collect(),
            );
            if (ratio - 1.0).abs() < 1e-12 && liquid.name == WATER.name {
                let p = s.fluid().particles();
                snapshot = (0..p.len())
                    .map(|i| [p.x[i], p.y[i], p.u[i].hypot(p.v[i])])
                    .collect();
            }
            steps += s.steps();
            wall += s.wall_s();
            dx = s.dx;
            particles = s.particles();
        }
        metrics.push(Metric::residual_fluid_body_max(res_all));
        metrics.push(Metric::particles_inside_walls(inside));
        series.insert("response_water".into(), response);
        series.insert("dissipation_water".into(), dissipation);
        Ok(Run {
            divisions,
            dx,
            particles,
            steps,
            wall_s: wall,
            metrics,
            series,
            snapshot,
        })
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let mut out = Vec::new();
        let Some(last) = runs.last() else {
            return Ok(out);
        };
        let mut chart = Chart::new(
            &format!(
                "pendulum_tld: roll angle, h/Δx = {} (rig of our choosing; no experiment)",
                last.divisions
            ),
            "t / T (T = 2π/Ω)",
            "θ (rad)",
        );
        chart.legend = Legend::UpperLeft;
        for (i, (name, c)) in last
            .series
            .iter()
            .filter(|(k, _)| k.starts_with("roll_"))
            .enumerate()
        {
            chart = chart.with(
                name.trim_start_matches("roll_"),
                c.clone(),
                plot::palette(i),
                Style::Line,
            );
        }
        let file = "pendulum_tld_roll.png".to_string();
        plot::draw(&dir.join(&file), &chart)?;
        out.push(Plot {
            file,
            caption: "pendulum_tld: roll angle against time for each liquid and Ω/ω1 (finest \
                      resolution)"
                .into(),
        });
        if runs
            .iter()
            .any(|r| r.series.get("response_water").is_some_and(|c| c.len() > 1))
        {
            let chart = Chart::new(
                "pendulum_tld: water, first-harmonic roll amplitude against frequency",
                "Ω / ω1",
                "Θ (rad)",
            )
            .with_runs(
                runs,
                "response_water",
                |n| format!("h/Δx = {n}"),
                Style::LinePoints,
            );
            let file = "pendulum_tld_response.png".to_string();
            plot::draw(&dir.join(&file), &chart)?;
            out.push(Plot {
                file,
                caption: "pendulum_tld: roll response of the damped pendulum (water)".into(),
            });
            let chart = Chart::new(
                "pendulum_tld: water, energy given to the liquid per cycle",
                "Ω / ω1",
                "−ΔW_fluid per cycle (J/m)",
            )
            .with_runs(
                runs,
                "dissipation_water",
                |n| format!("h/Δx = {n}"),
                Style::LinePoints,
            );
            let file = "pendulum_tld_dissipation.png".to_string();
            plot::draw(&dir.join(&file), &chart)?;
            out.push(Plot {
                file,
                caption: "pendulum_tld: dissipation per cycle against frequency (water)".into(),
            });
        }
        if let Some(r) = runs.iter().rev().find(|r| !r.snapshot.is_empty()) {
            let file = "pendulum_tld_snapshot.png".to_string();
            plot::scatter(
                &dir.join(&file),
                &format!(
                    "pendulum_tld, water, Ω = ω1, h/Δx = {}, end of the run",
                    r.divisions
                ),
                "|u| (m/s)",
                &r.snapshot,
            )?;
            out.push(Plot {
                file,
                caption: "pendulum_tld: particles at the end of the water run at Ω = ω1".into(),
            });
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::shallow_roll::RampedRoll;

    /// Driven by samples of a roll whose moment is known (the theory's own, from the exact θ̈
    /// on a fine step), the comparison gives ~0 difference and a ratio of ~1: what is left is
    /// the sampled roll's central differences and the forcing's interpolation at T/40.
    #[test]
    fn the_linear_torque_of_a_known_roll_matches() {
        let (length, depth, zp, rho, g) = (0.9, 0.045, 0.2, 1000.0, 9.81);
        let theory = ShallowRoll {
            length,
            depth,
            pivot_below_floor: zp,
            rho,
            g,
        };
        let w = 0.7 * theory.omega1();
        let law = RampedRoll {
            amplitude: 0.003,
            omega: w,
            tau: 3.0 * TAU / w,
        };
        let (per, periods, fine) = (40, 12, 50);
        let dt = TAU / w / per as f64;
        let m = theory.moment_history(
            |t| {
                let [th, _, acc] = law.at(t);
                (th, acc)
            },
            dt / fine as f64,
            per * periods * fine,
            60,
            false,
        );
        let n = per * periods + 1;
        let roll: Curve = (0..n)
            .map(|k| (k as f64 * dt, law.at(k as f64 * dt)[0]))
            .collect();
        let rate_moment: Vec<(f64, f64)> = (0..n)
            .map(|k| (law.at(k as f64 * dt)[1], m[k * fine]))
            .collect();
        let end = (n - 1) as f64 * dt;
        let (rms, ratio) = linear_torque(
            &roll,
            &rate_moment,
            depth,
            length,
            zp,
            rho,
            g,
            w,
            end - 4.0 * TAU / w,
            end,
        );
        assert!(rms < 1e-2, "{rms}");
        assert!((ratio - 1.0).abs() < 5e-3, "{ratio}");
    }

    /// The Lagrange equation of a simple pendulum (no rail mass motion) gives its period.
    #[test]
    fn pivot_rail_small_oscillations() {
        let r = PivotRail {
            inertia_pivot: 2.0,
            mass: 4.0,
            centre_from_pivot: [0.0, -0.5],
            rail_mass: 1.0,
            rail_origin_from_pivot: [0.0, -1.0],
            rail_direction: [1.0, 0.0],
            gravity: [0.0, -9.81],
        };
        let w = r.linear_omega(0.0).expect("stable");
        assert!((w - (9.81 * (4.0 * 0.5 + 1.0) / 3.0_f64).sqrt()).abs() < 1e-12);
        // A parked mass displaced by s tilts the equilibrium: θ'' = 0 at
        // tan θ = −m s / (M d + m d_m) (the joint centre of mass under P).
        let th = -(1.0_f64 * 0.2 / 3.0).atan();
        assert!(r.theta_ddot(th, 0.0, [0.2, 0.0, 0.0]).abs() < 1e-12);
    }
}
