//! `dam_break_energy` (CASES.md §C; thesis ch. 7): the confined dam break of
//! `cases/dam_break_energy.ron` (the H × 2H column in a closed 5.366H × 3H tank, no-slip walls
//! and lid) at Re = √(gH) H/ν = 100 (the file) and 1000 (`physics.nu = 1.4557e-3`), to
//! t √(g/H) = 8 (quick tier: 6).
//!
//! Measured, from the energy budget (SPEC §7) sampled 200 times with the MLS split:
//! * the energy lost `E_lost = −(ΔE_K + ΔE_P + ΔE_C)` as a fraction of the initial mechanical
//!   energy above the floor, and its split into the fluid viscous (−∫P_V), δ (−∫P_δ), wall
//!   pressure and wall viscous (−∫P_ghost) parts, and the wall-contact jumps (an option
//!   beyond the thesis, reported so that nothing is hidden) — each as a share of E_lost;
//! * the MLS split of the fluid–fluid viscous power (−∫P_ω^MLS against −∫P_V; the rest is
//!   P_B^MLS + P_FS^sub), the wall (ghost) viscous power being a term of its own;
//! * the residual (gate: CASES.md's 0.1 % of the energy exchanged);
//! * the convergence statement of CASES.md, "the δ share falls as Δx → 0": each run also
//!   runs the scene at half its divisions (1/8 of the cost) and gates
//!   `delta_share(N) / delta_share(N/2) < 1`.
//!
//! The thesis' own figures (ch. 7) are not in the excerpt we hold (it stops at p. 30), so
//! the split itself is reported, not compared; the set-up is CASES.md's "to confirm".
//!
//! The case file bounds the mirror-node fits (`numerics.mirror_fit_bounded`). Full tier at
//! H/Δx = 50 (2026-12-25, `MAREA_VALIDATE_MAX_DIVISIONS=50 cargo xtask validate --tier full
//! --only dam_break_energy`, 185 s on 2 cores): both Reynolds numbers complete (with the
//! plain fit Re = 1000 stopped at t = 0.73–0.75 s, a particle on the right wall's face
//! crushed past the ±30 % density guard); residual 2.2e-4 / 4.8e-4; δ share 2.6 % / 18.3 %
//! of the loss, its ratio to H/Δx = 25 0.77 / 0.79 (plain fit: 1.35 at Re = 100). These were
//! the two entries of this case's known-failure ledger. H/Δx = 100 (the same command with
//! `MAREA_VALIDATE_MAX_DIVISIONS=100`, 787 s): both complete, residual 5.7e-5 / 3.2e-4, δ
//! share 2.1 % / 11.2 %, ratios 0.80 / 0.61; the δ share falls with Δx at both (3.4 → 2.6 →
//! 2.1 % and 23 → 18 → 11 % from H/Δx = 25 to 100). 200 has not been run (≈ 3.5 h).
//! Quick tier: the ratio at Re = 1000 (H/Δx = 20 against 10) is 0.95 against 0.33 with the
//! plain fit, because the coarse run's δ share fell from 60 % to 20 % of the loss (the plain
//! fit's crushed particles fed the δ-term), not because the fine one's rose (19.6 → 18.9 %).

use super::energy_budget::{RESIDUAL_GATE, budget_run, residual_max};
use crate::metric::{Bound, Metric};
use crate::plot::{self, Chart, Legend, RGBColor, Style};
use crate::registry::{Curve, Plot, Run, Tier, ValidationCase};
use marea_energy::BudgetRow;
use std::collections::BTreeMap;
use std::path::Path;

/// The confined dam-break energy case.
pub struct DamBreakEnergy;

/// `(label, ν)`: Re = √(gH) H/ν with H = 0.6 m, g = 9.81 m/s².
const VARIANTS: &[(&str, &str)] = &[("re100", "1.4557e-2"), ("re1000", "1.4557e-3")];
const SAMPLES: usize = 200;

/// Shares of the energy lost, from the last row: `[viscous, delta, wall_p, wall_v, contact]`
/// and `E_lost = −(ΔE_K + ΔE_P + ΔE_C) = −(∫ΣP dt + jumps + residual)` (J/m).
fn shares(r: &BudgetRow) -> ([f64; 5], f64) {
    let w = &r.integrals;
    let e_lost = -(w.total() + r.contact + r.shifting + r.residual);
    let parts = [
        -w.viscous,
        -w.delta,
        -w.ghost_pressure,
        -w.ghost_viscous,
        -r.contact,
    ];
    (parts.map(|p| p / e_lost), e_lost)
}

/// Names of the stacked curves, bottom first.
const STACK: [&str; 6] = [
    "−∫P_ω (MLS enstrophy)",
    "+ rest of the fluid viscous part (free surface, bulk)",
    "+ wall viscous (−∫P_ghost,v)",
    "+ δ-term (−∫P_δ)",
    "+ wall pressure (−∫P_ghost,p)",
    "+ wall contact",
];

/// Cumulative curves `(t √(g/H), J/m)` of the stacked dissipation plot, in [`STACK`] order:
/// each curve is the sum of the terms up to it. The MLS enstrophy power is instantaneous at
/// the rows and integrated with the trapezoidal rule; the other terms are the RK-weighted
/// integrals of the budget.
fn stacks(rows: &[BudgetRow], tscale: f64) -> Vec<Curve> {
    let mut out: Vec<Curve> = vec![Vec::new(); STACK.len()];
    let mut acc_omega = 0.0;
    for (k, r) in rows.iter().enumerate() {
        if k > 0
            && let (Some(m), Some(mp)) = (&r.mls, &rows[k - 1].mls)
        {
            acc_omega -= 0.5 * (r.time - rows[k - 1].time) * (m.p_omega + mp.p_omega);
        }
        let t = r.time * tscale;
        let w = &r.integrals;
        let levels = [
            acc_omega,
            -w.viscous,
            -w.viscous - w.ghost_viscous,
            -w.viscous - w.ghost_viscous - w.delta,
            -w.viscous - w.ghost_viscous - w.delta - w.ghost_pressure,
            -w.viscous - w.ghost_viscous - w.delta - w.ghost_pressure - r.contact,
        ];
        for (c, l) in out.iter_mut().zip(levels) {
            c.push((t, l));
        }
    }
    out
}

impl ValidationCase for DamBreakEnergy {
    fn id(&self) -> &'static str {
        "dam_break_energy"
    }

    fn title(&self) -> &'static str {
        "Confined dam break (closed 5.366H × 3H tank), Re = 100 and 1000: the energy lost split \
         into viscous, δ, wall and contact parts with the MLS split of the viscous part; \
         residual < 0.1 %; the δ share falls with Δx."
    }

    fn resolutions(&self, tier: Tier) -> Vec<u32> {
        match tier {
            Tier::Quick => vec![20],
            Tier::Full => vec![50, 100, 200],
        }
    }

    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run> {
        let fraction = match tier {
            Tier::Quick => 0.75,
            Tier::Full => 1.0,
        };
        let mut run = Run {
            divisions,
            ..Default::default()
        };
        for &(label, nu) in VARIANTS {
            let sets = [("physics.nu", nu)];
            let name = format!("{} {label}", self.id());
            let (s, rows, sampling) =
                budget_run(self.id(), &name, divisions, &sets, "on", fraction, SAMPLES)?;
            let (coarse_s, coarse, coarse_sampling) = budget_run(
                self.id(),
                &name,
                (divisions / 2).max(10),
                &sets,
                "budget",
                fraction,
                SAMPLES,
            )?;
            run.dx = s.dx;
            run.particles = s.particles();
            run.steps += s.steps();
            run.wall_s += s.wall_s() + coarse_s.wall_s();
            let g = s.fluid().config().gravity.norm();
            let h = s.constant("H", 0.6);
            let tscale = (g / h).sqrt();
            let last = rows.last().cloned();
            let (sh, e_lost) = last.as_ref().map_or(([f64::NAN; 5], f64::NAN), shares);
            let (sh_coarse, _) = coarse.last().map_or(([f64::NAN; 5], f64::NAN), shares);
            // Initial mechanical energy above the floor: M g H/2 of the column (J/m).
            let p0 = s.fluid().particles();
            let mass: f64 = p0.m.iter().sum();
            let e_m0 = mass * g * 0.5 * h;
            // Both runs: the coarse one gives the shares' ratio.
            let completed = sampling.completed() && coarse_sampling.completed();
            let m = &mut run.metrics;
            m.push(Metric::completed_as(
                &format!("completed_{label}"),
                completed,
            ));
            m.push(Metric::gated(
                &format!("residual_max_{label}"),
                residual_max(&rows),
                Some(0.0),
                Some(RESIDUAL_GATE),
                Bound::Below,
                "",
            ));
            m.push(Metric::report(
                &format!("energy_lost_fraction_{label}"),
                e_lost / e_m0,
                None,
                "",
            ));
            for (k, name) in [
                "viscous",
                "delta",
                "wall_pressure",
                "wall_viscous",
                "contact",
            ]
            .iter()
            .enumerate()
            {
                m.push(Metric::report(
                    &format!("{name}_share_{label}"),
                    sh[k],
                    None,
                    "",
                ));
            }
            m.push(Metric::report(
                &format!("delta_share_half_resolution_{label}"),
                sh_coarse[1],
                None,
                "",
            ));
            m.push(Metric::gated(
                &format!("delta_share_ratio_{label}"),
                sh[1] / sh_coarse[1],
                None,
                Some(1.0),
                Bound::Below,
                "",
            ));
            // MLS split of the viscous part, time-integrated (trapezoidal rule).
            let st = stacks(&rows, tscale);
            let omega = st[0].last().map_or(f64::NAN, |p| p.1);
            let fluid_viscous = last.as_ref().map_or(f64::NAN, |r| -r.integrals.viscous);
            m.push(Metric::report(
                &format!("enstrophy_share_of_fluid_viscous_{label}"),
                omega / fluid_viscous,
                None,
                "",
            ));
            for (name, c) in STACK.iter().zip(st) {
                run.series.insert(format!("{label}:{name}"), c);
            }
            run.series.insert(
                format!("{label}:residual"),
                rows.iter()
                    .map(|r| (r.time * tscale, r.relative_residual()))
                    .collect(),
            );
        }
        Ok(run)
    }

    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>> {
        let Some(r) = runs.last() else {
            return Ok(vec![]);
        };
        let mut out = Vec::new();
        for &(label, _) in VARIANTS {
            let mut chart = Chart::new(
                &format!(
                    "dam_break_energy {label}, H/Δx = {}: cumulative dissipation (stacked)",
                    r.divisions
                ),
                "t √(g/H)",
                "energy dissipated (J/m)",
            );
            chart.legend = Legend::UpperLeft;
            let mut by_name: BTreeMap<String, Curve> = BTreeMap::new();
            for (k, c) in &r.series {
                if let Some(name) = k.strip_prefix(&format!("{label}:"))
                    && name != "residual"
                {
                    by_name.insert(name.to_string(), c.clone());
                }
            }
            for (k, name) in STACK.iter().enumerate() {
                if let Some(c) = by_name.get(*name) {
                    chart = chart.with(name, c.clone(), plot::palette(k), Style::Line);
                }
            }
            let file = format!("dam_break_energy_{label}_stacked.png");
            plot::draw(&dir.join(&file), &chart)?;
            out.push(Plot {
                file,
                caption: format!(
                    "dam_break_energy {label}: cumulative dissipation, stacked from the bottom \
                     (each line is the sum of the terms up to it); the top line is the total \
                     energy lost"
                ),
            });
            if let Some(res) = r.series.get(&format!("{label}:residual")) {
                let mut chart = Chart::new(
                    &format!("dam_break_energy {label}: residual of the budget"),
                    "t √(g/H)",
                    "residual / energy exchanged",
                );
                chart = chart.with("residual", res.clone(), RGBColor(31, 119, 180), Style::Line);
                let file = format!("dam_break_energy_{label}_residual.png");
                plot::draw(&dir.join(&file), &chart)?;
                out.push(Plot {
                    file,
                    caption: format!("dam_break_energy {label}: relative residual against time"),
                });
            }
        }
        Ok(out)
    }
}
