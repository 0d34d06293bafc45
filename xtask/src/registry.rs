//! The registry of validation cases.
//!
//! A case is a module of [`crate::cases`] with a unit struct implementing [`ValidationCase`],
//! listed once in [`all`]. The harness ([`crate::harness`]) does everything common: it runs
//! each resolution of the tier, prints a line per run, turns a failed run into a failing
//! `completed` metric, fits the observed order of convergence of the case's
//! [`ValidationCase::error_metrics`] and draws the error-against-wall-time plot when the
//! case ran at several resolutions, then asks the case for its own plots and writes
//! `results.json` and `report.md`.

use crate::metric::Metric;
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

/// Which set of resolutions to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Tier {
    /// Coarse resolutions for CI: all quick cases together within a few minutes on 2 cores.
    Quick,
    /// The resolutions CASES.md names (hours are fine).
    Full,
}

impl fmt::Display for Tier {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Tier::Quick => "quick",
            Tier::Full => "full",
        })
    }
}

/// A named curve: `(x, y)` samples.
pub type Curve = Vec<(f64, f64)>;

/// What one run of a case at one resolution produced.
#[derive(Clone, Debug, Default)]
pub struct Run {
    /// `resolution.divisions` of the case file.
    pub divisions: u32,
    /// Particle spacing Δx (m).
    pub dx: f64,
    /// Number of fluid particles.
    pub particles: usize,
    /// Time steps taken.
    pub steps: u64,
    /// Wall time of the simulation part only (s): the `advance_to` calls, not the sampling.
    pub wall_s: f64,
    /// The metrics of this run (gates already applied for this tier and resolution).
    pub metrics: Vec<Metric>,
    /// Curves for the plots, by name (each case documents its own names).
    pub series: BTreeMap<String, Curve>,
    /// A particle snapshot `(x, y, value)` for a scatter plot, if the case makes one.
    pub snapshot: Vec<[f64; 3]>,
}

impl Run {
    /// The value of the metric `name`, if the run has it.
    pub fn metric(&self, name: &str) -> Option<f64> {
        self.metrics
            .iter()
            .find(|m| m.name == name)
            .map(|m| m.value)
    }

    /// Particle-steps per second of the simulation part (0 when nothing was timed).
    pub fn throughput(&self) -> f64 {
        if self.wall_s > 0.0 {
            self.particles as f64 * self.steps as f64 / self.wall_s
        } else {
            0.0
        }
    }
}

/// A PNG written by a case, for the report.
#[derive(Clone, Debug, PartialEq)]
pub struct Plot {
    /// File name inside the output directory.
    pub file: String,
    /// One-line caption.
    pub caption: String,
}

/// One validation case.
pub trait ValidationCase: Sync {
    /// Identifier: the case file is `cases/<id>.ron`.
    fn id(&self) -> &'static str;
    /// One-line description for the report (what is compared with what).
    fn title(&self) -> &'static str;
    /// The `divisions` to run at this tier (coarsest first); the harness caps the full tier's
    /// by `MAREA_VALIDATE_MAX_DIVISIONS` ([`crate::harness::capped`]).
    fn resolutions(&self, tier: Tier) -> Vec<u32>;
    /// Runs the case at `divisions` and measures it. Gates depend on `tier` and `divisions`.
    fn run(&self, tier: Tier, divisions: u32) -> anyhow::Result<Run>;
    /// Names of the metrics that are errors against a reference: the harness fits their
    /// observed order of convergence and plots them against wall time.
    fn error_metrics(&self) -> &'static [&'static str] {
        &[]
    }
    /// Draws the case's own plots of `runs` (the successful runs, coarsest first) into `dir`.
    fn plots(&self, runs: &[Run], dir: &Path) -> anyhow::Result<Vec<Plot>>;
    /// Gated metrics known to miss their target, with the reason, as `(metric, reason)`.
    /// They stay gated and are reported as failing (`pass: false` in results.json, ❌ in the
    /// report, listed at the end of the run), but do not make the exit code non-zero; a known
    /// failure that passes is reported so that it can be removed. Every entry must name an
    /// open investigation: this is a ledger of true misses, not a way to loosen a gate.
    fn known_failures(&self) -> &'static [(&'static str, &'static str)] {
        &[]
    }
    /// Metrics that compare the runs of the tier with each other (self-convergence where
    /// there is no outside reference), added to `runs` (coarsest first; failed runs
    /// included, marked by a failing `completed` metric) after all of them ran. Default:
    /// none.
    fn cross_resolution(&self, tier: Tier, runs: &mut [Run]) {
        let _ = (tier, runs);
    }
}

/// Every registered case, in report order. Add a case here (and its module in
/// [`crate::cases`]). A case with scheme options ([`crate::schemes::SchemeCase`]) is added
/// with its variants by [`crate::schemes::family`].
pub fn all() -> Vec<&'static dyn ValidationCase> {
    use crate::cases::*;
    use crate::schemes;
    let mut v: Vec<&'static dyn ValidationCase> = Vec::new();
    // A case with scheme options comes after its variants (crate::schemes::family): its speed
    // plot draws every scheme run before it.
    v.extend(schemes::family(
        &taylor_green::VARIANTS,
        &taylor_green::TaylorGreen,
    ));
    v.extend(schemes::family(
        &elliptic_patch::VARIANTS,
        &elliptic_patch::EllipticPatch,
    ));
    v.extend([
        &rotating_square::RotatingSquare as &dyn ValidationCase,
        &hydrostatic::Hydrostatic,
        &open_channel::OpenChannel,
        &channel_inflow_outflow::ChannelInflowOutflow,
        &cylinder_channel::CylinderChannel,
        &cylinder_channel::CylinderChannelRe100,
        &cylinder_unbounded::CylinderUnbounded,
        &cylinder_unbounded::CylinderUnboundedRe180,
        &poiseuille::Poiseuille,
        &couette::Couette,
        &dam_break_tall::DAM_BREAK_TALL,
    ]);
    v.extend(schemes::family(
        &dam_break_tall::KOSHIZUKA_VARIANTS,
        &dam_break_tall::DAM_BREAK_KOSHIZUKA,
    ));
    v.extend([
        &dam_break::DamBreak as &dyn ValidationCase,
        &dam_break::DamBreakRe1000,
    ]);
    v.extend(schemes::family(
        &standing_wave::VARIANTS,
        &standing_wave::StandingWaveCase,
    ));
    v.extend([
        &standing_wave::StandingWaveRe2000 as &dyn ValidationCase,
        &energy_budget::EnergyBudget,
        &standing_wave_energy::StandingWaveEnergy,
        &dam_break_energy::DamBreakEnergy,
        &floating_rest::FloatingRest,
        &heave_decay::HeaveDecay,
        &wave_maker::WAVE_MAKER,
        &wave_flap::WAVE_FLAP,
        &body_drop::BodyDrop,
        &water_entry::WaterEntry,
        &wave_packet_body::WavePacketBody,
        &sloshing_shallow::SloshingShallow,
        &pendulum_tld::PendulumTld,
        &tank_roll::TankRoll,
    ]);
    v
}
