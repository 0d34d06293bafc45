//! The RON schema of a case file (docs/CONTRACTS.md, "RON schema").
//!
//! Every struct denies unknown fields, so a misspelt key is an error naming the key and the
//! accepted ones. Vectors are RON tuples `(x, y)`; optional values are written `Some(..)` or
//! `None`. SI units throughout.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A 2D point or vector `(x, y)` (m, or m/s² for gravity).
pub type Vec2 = (f64, f64);

/// One scene: fluid regions, initial fields, physical constants, numerics, outputs, end time
/// (SPEC §8). Built into a [`crate::Scene`] by [`Case::build`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Short name of the scene (used for the output folder and reports).
    pub name: String,
    /// One-line description with the reference (optional).
    #[serde(default)]
    pub description: String,
    /// User constants usable in formulas, e.g. `{"A0": 100.0}` (optional).
    #[serde(default)]
    pub constants: BTreeMap<String, f64>,
    /// Physical constants.
    pub physics: Physics,
    /// The resolution knob: Δx = length / divisions.
    pub resolution: Resolution,
    /// Numerical options of the δ-SPH scheme (SPEC §3).
    pub numerics: Numerics,
    /// Periodic directions and the bounding box of the run (optional; default: none).
    #[serde(default)]
    pub domain: Domain,
    /// Fluid regions, filled on one lattice of spacing Δx; they may overlap. Lattice nodes
    /// inside a solid are not filled.
    pub fluid: Vec<Region>,
    /// Solids: walls, tanks, obstacles (SPEC §4), each with its ghost particles (optional).
    #[serde(default)]
    pub solids: Vec<SolidSpec>,
    /// Open boundaries (optional): inflow and outflow sections with their buffer layers
    /// (SPEC §4; thesis §4.3.2; Federico et al. 2012).
    #[serde(default)]
    pub open_boundaries: Vec<OpenSpec>,
    /// Pressure probes (optional), written to `probes.csv` at `output.probes` intervals.
    #[serde(default)]
    pub probes: Vec<Probe>,
    /// Wave gauges (optional), written to `gauges.csv` at `output.probes` intervals.
    #[serde(default)]
    pub gauges: Vec<Gauge>,
    /// Initial velocity and pressure fields.
    pub initial: Initial,
    /// End time of the run (s).
    pub end_time: f64,
    /// What to write and where.
    pub output: OutputSpec,
    /// Where the case came from (file path or a label), used in error messages; not part of
    /// the file.
    #[serde(skip)]
    pub origin: String,
}

/// An open section and its buffer layer (SPEC §4; thesis §4.3.2; the buffer-layer model of
/// Federico, Marrone, Colagrossi, Aristodemo & Antuono 2012, Eur. J. Mech. B/Fluids 34).
///
/// The section is the line through `origin` normal to `normal` (a unit vector into the
/// fluid); it spans `τ ∈ extent` along the tangent `(−n_y, n_x)` measured from `origin`. Its
/// buffer, `width` deep behind the section, is filled on the fluid's lattice at the start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenSpec {
    /// Name (the section's columns in `loads.csv` and the energy budget).
    pub name: String,
    /// Inflow (with its velocity) or outflow.
    pub kind: OpenKind,
    /// A point of the section line (m).
    pub origin: Vec2,
    /// Unit normal pointing into the fluid domain, e.g. `(1.0, 0.0)` for an inflow at the
    /// left end of a channel.
    pub normal: Vec2,
    /// Extent `(lo, hi)` along the tangent `(−n_y, n_x)` from `origin` (m): for a normal
    /// `(1, 0)` the tangent is `(0, 1)`, so the extent is the range of y − origin.y.
    pub extent: Vec2,
    /// Depth of the buffer layer (m); default: the kernel support κh rounded up to a whole
    /// number of Δx. At least κh.
    #[serde(default)]
    pub width: Option<f64>,
    /// Pressure of the buffer particles.
    pub pressure: OpenPressure,
}

/// What kind of section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum OpenKind {
    /// The buffer particles move with the prescribed speed along the normal and enter the
    /// fluid as they cross the section.
    Inflow {
        /// Normal speed U(x, y, t) (m/s), a formula of `x`, `y`, `t` and the constants, ≥ 0.
        velocity: String,
        /// Ramp time T (s): the speed is multiplied by (1 − cos(π t/T))/2 for t < T
        /// (default 0: no ramp).
        #[serde(default)]
        ramp: f64,
    },
    /// Fluid particles crossing the section leave into the buffer, whose velocity is the
    /// fluid's extrapolated with zero normal gradient; they are deleted at the buffer's end.
    Outflow,
}

/// The pressure of a section's buffer particles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum OpenPressure {
    /// Hydrostatic below a free-surface level (m): p = ρ0 |g| (level − y) (gravity along −y).
    Hydrostatic {
        /// Height of the free surface at the section (m).
        level: f64,
    },
    /// The fluid's pressure extrapolated with zero normal gradient.
    Extrapolated,
    /// A constant pressure (Pa), e.g. `Fixed(0.0)` at the outlet of a confined channel.
    Fixed(f64),
    /// Outflow only: hydrostatic below a level that follows the outgoing long wave,
    /// `level + (ū − speed) √(depth/g)` (ū the mean outward speed at the section), so that
    /// long waves leave without reflection (`marea_boundary::SectionPressure::Absorbing`).
    Absorbing {
        /// Height of the still free surface at the section (m).
        level: f64,
        /// Still-water depth at the section (m), > 0.
        depth: f64,
        /// Speed of the stream through the section (m/s, out of the fluid).
        speed: f64,
    },
}

/// Physical constants (SPEC §1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Reference density ρ0 (kg/m³).
    pub rho0: f64,
    /// Kinematic viscosity ν = μ/ρ0 (m²/s).
    pub nu: f64,
    /// Body force per unit mass g (m/s²), e.g. `(0.0, -9.81)`.
    pub gravity: Vec2,
}

/// The single resolution knob: Δx = `length` / `divisions` (SPEC §8).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Resolution {
    /// Reference length L (m), e.g. the patch radius or the box side.
    pub length: f64,
    /// Number of particle spacings in `length`.
    pub divisions: u32,
}

/// Kernel choice in a case file (SPEC §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Kernel {
    /// Renormalised Gaussian, support 3h (usual h/Δx = 1.33).
    Gaussian,
    /// Wendland C2, support 2h (usual h/Δx = 2).
    WendlandC2,
}

impl Kernel {
    /// The kernel kind of the fluid crate.
    pub fn kind(self) -> marea_fluid::KernelKind {
        match self {
            Kernel::Gaussian => marea_fluid::KernelKind::Gaussian,
            Kernel::WendlandC2 => marea_fluid::KernelKind::WendlandC2,
        }
    }
}

/// Time integrator choice in a case file (SPEC §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum IntegratorChoice {
    /// Classical fourth-order Runge–Kutta.
    Rk4,
}

/// Particle shifting choice (an option beyond the thesis, SPEC §3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ShiftingChoice {
    /// δ⁺-SPH particle shifting of Sun et al. 2017 (CMAME 315) with β = CFL · U_max/c0,
    /// R = 0.2, n = 4; see `marea_fluid::shifting`. Not with solids (its anti-clustering term
    /// destabilises the square lattice next to the ghosts; see `Shifting::fickian`).
    Sun2017,
    /// Fickian shifting (Lind et al. 2012, JCP 231): Sun et al. 2017 without the
    /// anti-clustering term (R = 0), β = CFL · U_max/c0; ghosts of solids count as filled
    /// space. The choice for scenes with solids, e.g. a body entering the water, whose entry
    /// leaves a sparse layer next to the hull (see `marea_fluid::shifting`).
    Fickian,
}

/// Numerical options of the δ-SPH scheme (SPEC §3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Numerics {
    /// Kernel family.
    pub kernel: Kernel,
    /// Smoothing length over particle spacing, h/Δx (1.33 Gaussian, 2 Wendland C2).
    pub h_over_dx: f64,
    /// δ coefficient of the density diffusion (0.1 usual; 0 disables).
    pub delta: f64,
    /// Courant number of the acoustic limit Δt = CFL h/(c0 + U_max) (SPEC §3); in (0, 3]:
    /// 1 is the thesis' value, RK4 stays stable to about 3.2 (docs/LIMITS.md).
    pub cfl: f64,
    /// Time integrator.
    pub integrator: IntegratorChoice,
    /// Sound speed c0 (m/s); `None`: c0 = 10 max(U_max, √(max|p0|/ρ0)) (SPEC §1).
    #[serde(default)]
    pub c0: Option<f64>,
    /// Stated maximum speed U_max (m/s); `None`: √(2|g|H) with gravity, else max |u0|.
    #[serde(default)]
    pub u_max: Option<f64>,
    /// Background pressure p_b added to the state equation (Pa); default 0. It keeps the pair
    /// term repulsive where p < 0, but its uniform part leaves the residue 2 p_b Σ∇W V of a
    /// disordered particle lattice in every pair sum, and a body's load grows with it: on
    /// Schäfer & Turek's channel C_D was +12 % with p_b = 50 × ½ρŪ² and is within 2 % with
    /// Fickian shifting in its place (docs/DESIGN_NOTES.md, "Background pressure and loads").
    /// Where the negative pressures are small next to ½ρU² prefer `shifting: Some(Fickian)`;
    /// where they are large (a wake at p ≈ −ρU²) shifting alone lets a cavity open.
    #[serde(default)]
    pub background_pressure: f64,
    /// Relative density deviation |ρ − ρ0|/ρ0 that stops the run; default 0.3.
    ///
    /// Why 0.3 and not 0.1: with c0 = 10 U_max an impact at speed U compresses the fluid by
    /// the water-hammer ratio Δρ/ρ0 = U/c0 ≈ 0.1 by design, so a 10 % guard stops legitimate
    /// impacts (the dam break's jet re-entry reaches 10.7 % at one particle for one step).
    /// DualSPHysics' default density limits (RhopOutMin/Max = 700/1300 kg/m³) are the same
    /// ±30 %. The run's density range is in the summary and in `series.csv`.
    #[serde(default = "default_max_density_deviation")]
    pub max_density_deviation: f64,
    /// Particle shifting after each step; default `None` (off, as in the thesis).
    #[serde(default)]
    pub shifting: Option<ShiftingChoice>,
    /// Damping zones along x (absorbing beaches, beyond the thesis), default none; e.g.
    /// `[(start: 4.0, end: 6.0, strength: 20.0)]` for a beach at the right end, and
    /// `(start: 1.0, end: 0.0, …)` for one at the left end.
    #[serde(default)]
    pub damping_zones: Vec<DampingZoneSpec>,
    /// Wall contact after each step (an option beyond the thesis, default `false`): a fluid
    /// particle found inside a solid is put back on its surface and loses its velocity into
    /// it, the momentum going to the solid (see `marea_boundary::Walls::set_contact`).
    #[serde(default)]
    pub wall_contact: bool,
    /// The ghost velocity in the continuity equation: `Auto` (default: the wall velocity u_B
    /// for rigid bodies, SPEC §4's mirror u_B + w*_τ − w*_n for every other solid), `Mirror`
    /// or `Wall` for all solids; a solid's own `ghost_divergence` overrides it. See
    /// `marea_boundary::DivergenceMirror`.
    #[serde(default)]
    pub ghost_divergence: GhostDivergence,
    /// When the δ-term's renormalised density gradient is computed: `EveryStage` (default,
    /// the δ-SPH reference) or `StepStart` (once per step, reused by the later RK stages:
    /// faster, beyond the thesis; see `marea_fluid::DensityGradient`).
    #[serde(default)]
    pub density_gradient: DensityGradientChoice,
    /// Conditioning threshold of the ghosts' mirror-node fits: a node takes the first-order
    /// MLS fit of the fluid where det A / Γ*³ is at least this, the Shepard average below
    /// (`marea_boundary::InterpolationParams::min_det_ratio`); default 10⁻³, in (0, 0.25)
    /// (0.25: a full support). Raise it (3e-3) for films one or two particles thick in
    /// corners and spray at walls, where the fit extrapolates the particles' disorder into
    /// the ghosts and a particle is crushed past the density guard (docs/DESIGN_NOTES.md,
    /// "The conditioning threshold of the mirror nodes' MLS fit").
    #[serde(default = "default_mirror_fit_min_det")]
    pub mirror_fit_min_det: f64,
    /// Whether the ghosts' mirror-node fits are bounded: each MLS value kept within its
    /// field's range among the fluid neighbours of the node, widened by half that range on
    /// each side (`marea_boundary::InterpolationParams::bounded`; a Barth & Jespersen 1989
    /// bound, beyond the thesis). Default `false` (the plain fit of Marrone et al. 2011).
    /// Beside a film one or two particles thick or a spray particle on a wall the plain fit
    /// extrapolates the particles' disorder into the ghosts and can crush a particle past the
    /// density guard in a run-up or an impact; bounded, it cannot. It also changes the wall
    /// pressure elsewhere (`dam_break`'s plateau at H/Δx = 25: 2.8 % → 15.9 %), which is why
    /// it is an option (docs/DESIGN_NOTES.md, "Bounded mirror-node fits").
    #[serde(default)]
    pub mirror_fit_bounded: bool,
    /// Whether particle shifting carries each particle's velocity and density to its shifted
    /// position by the first-order Taylor correction u ← u + (∇u) δr, ρ ← ρ + ∇ρ · δr
    /// (`marea_fluid::shifting::carried_fields`); default `false`, which keeps them, as Sun
    /// et al. 2017 do, and diffuses the fields. With it linear momentum is no longer
    /// conserved to round-off (the correction is not a pair exchange), and on Taylor–Green it
    /// is not a uniform gain (docs/DESIGN_NOTES.md, "Carrying the fields with the shift").
    /// No effect without `shifting`.
    #[serde(default)]
    pub shifting_carries_fields: bool,
    /// The pair form of the viscous term: `MonaghanGingold` (default, SPEC §3 and the
    /// thesis: weight 8/(r² + ε²)) or `CentralSmooth` (weight K′/h², beyond the thesis: the
    /// same continuum operator, which the particle lattice sums right; the Monaghan–Gingold
    /// sum gives 0.938 ν u″ for a shear along the lattice with the Gaussian at h/Δx = 1.33).
    /// See `marea_fluid::ViscousTerm`.
    #[serde(default)]
    pub viscous_term: ViscousTermChoice,
}

/// The pair form of the viscous term (see `marea_fluid::ViscousTerm`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ViscousTermChoice {
    /// Monaghan & Gingold 1983, K = 8 in 2D (SPEC §3).
    #[default]
    MonaghanGingold,
    /// The smooth central weight K′/h² (ours, beyond the thesis).
    CentralSmooth,
}

fn default_mirror_fit_min_det() -> f64 {
    1e-3
}

/// When the δ-term's density gradient is computed (see `marea_fluid::DensityGradient`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum DensityGradientChoice {
    /// At every Runge–Kutta stage (the δ-SPH reference).
    #[default]
    EveryStage,
    /// Once per step, from the step's start state (one gradient pass per step).
    StepStart,
}

/// The ghost velocity in the continuity equation (see `marea_boundary::DivergenceMirror`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum GhostDivergence {
    /// By the solid's role: `Wall` for a rigid body the liquid surrounds (`body: Some(..)`),
    /// whose ghosts pump energy into the fluid with the mirror and so drive a floating body at
    /// rest into roll and drift; `Mirror` for every other solid (walls, tanks, prescribed
    /// paddles, fixed obstacles: SPEC §4), and for a body that holds the liquid (its shape a
    /// `Tank` or a `Union` with one: a rolling tank on a pivot), where the wall velocity lets
    /// the first particle layer creep onto the moving floor (docs/DESIGN_NOTES.md). Beyond the
    /// thesis.
    #[default]
    Auto,
    /// u_s = u_B + w*_τ − w*_n (SPEC §4 item 3, De Leffe et al. 2011).
    Mirror,
    /// u_s = u_B, the wall's velocity (Adami et al. 2012).
    Wall,
}

/// A damping zone: after each step u ← u exp(−σ(x) Δt), σ = strength ((x − start)/(end −
/// start))² from `start` towards `end`, `strength` beyond (see `marea_fluid::DampingZone`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DampingZoneSpec {
    /// Start of the zone (m), where σ = 0.
    pub start: f64,
    /// End of the ramp (m), ≠ start: > start for a zone to the right of `start`, < start
    /// for one to its left.
    pub end: f64,
    /// Largest relaxation rate σ (1/s), > 0.
    pub strength: f64,
}

fn default_scale() -> f64 {
    1.0
}

fn default_max_density_deviation() -> f64 {
    0.3
}

/// Periodic directions and the box the particles must stay in.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Periodic interval `(lo, hi)` along x (m); its length must be a whole number of Δx.
    #[serde(default)]
    pub periodic_x: Option<Vec2>,
    /// Periodic interval `(lo, hi)` along y (m); its length must be a whole number of Δx.
    #[serde(default)]
    pub periodic_y: Option<Vec2>,
    /// Box `((xmin, ymin), (xmax, ymax))` (m): a particle leaving it stops the run.
    #[serde(default)]
    pub bounds: Option<(Vec2, Vec2)>,
}

/// A fluid region, filled with the lattice nodes strictly inside it (rectangles: half-open,
/// x ∈ [min, max)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Region {
    /// Disc of centre `centre` and radius `radius` (m).
    Circle {
        /// Centre (m).
        centre: Vec2,
        /// Radius (m).
        radius: f64,
    },
    /// Axis-aligned rectangle `[min, max)` (m).
    Rectangle {
        /// Lower-left corner (m).
        min: Vec2,
        /// Upper-right corner (m).
        max: Vec2,
    },
    /// Simple polygon, vertices clockwise or counter-clockwise (m).
    Polygon {
        /// Vertices (m), at least 3.
        vertices: Vec<Vec2>,
    },
}

/// Initial fields: velocity components and pressure, as formulas of `x`, `y` (m), the user
/// constants and the built-ins (see [`crate::formula`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// `(u(x, y), v(x, y))` (m/s).
    pub velocity: (String, String),
    /// Initial pressure (Pa).
    pub pressure: Pressure,
}

/// How the initial pressure is given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Pressure {
    /// A formula p(x, y) (Pa).
    Formula(String),
    /// Solution of ∇²p = s with p = 0 on the sides of the single rectangular fluid region,
    /// as a double sine series (odd terms up to `terms`); `source` is a formula of constants
    /// only (Pa/m²), e.g. `"2*rho0*omega^2"` for a rigidly rotating square.
    PoissonRectangle {
        /// Constant source s (Pa/m²), a formula of constants.
        source: String,
        /// Highest odd index m, n of the series (default 99).
        #[serde(default = "default_terms")]
        terms: u32,
    },
}

fn default_terms() -> u32 {
    99
}

/// Output settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Output folder (relative paths are relative to the working directory of the run).
    pub dir: PathBuf,
    /// Interval of the CSV time series (s); `None`: no series.
    #[serde(default)]
    pub series: Option<f64>,
    /// Interval of the VTU frames (s); `None`: no frames.
    #[serde(default)]
    pub frames: Option<f64>,
    /// Interval of the probe, gauge and solid-load series (s); `None`: the `series` interval.
    #[serde(default)]
    pub probes: Option<f64>,
    /// Energy budget output (`energy.csv`, SPEC §7); `None` (default): no energy is computed.
    #[serde(default)]
    pub energy: Option<EnergySpec>,
    /// Encoding of the VTU frames; default `Compact` (Float32, zlib).
    #[serde(default)]
    pub frame_format: FrameFormat,
    /// Interval of the checkpoints (s, wall-clock independent: simulated time);
    /// `checkpoint.bin` in the output folder is replaced at the end of the first step past
    /// each multiple (it does not cut a step, so it changes no result); `None` (default):
    /// only on an interrupt (SIGINT). `marea resume DIR` continues from it.
    #[serde(default)]
    pub checkpoint: Option<f64>,
}

/// Encoding of the VTU frames (`output.frame_format`). All three are VTK XML unstructured
/// grids that ParaView and VTK's readers open; sizes per particle measured in the note of
/// issue 16.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum FrameFormat {
    /// Text, every value with the digits that read back to the same f64 (the largest).
    Ascii,
    /// Float64 values, zlib-compressed, base64 in one appended section: the state exactly.
    Binary,
    /// Float32 values (7 significant digits, for viewing), zlib-compressed, base64 in one
    /// appended section: the smallest.
    #[default]
    Compact,
}

/// Energy output of a scene (SPEC §7; thesis ch. 5): the closed δ-SPH budget at every row and
/// the MLS decomposition of the viscous dissipation (thesis §5.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnergySpec {
    /// Interval of the `energy.csv` rows (s); `None`: the `series` interval.
    #[serde(default)]
    pub interval: Option<f64>,
    /// Evaluate the MLS decomposition (P_ω, P_B, P_FS by subtraction) at each row; default
    /// `true`.
    #[serde(default = "yes")]
    pub mls: bool,
    /// Spacing of the MLS grid (m); `None`: the particle spacing Δx.
    #[serde(default)]
    pub mls_spacing: Option<f64>,
    /// Shepard sum Σ W V above which an MLS cell counts as fluid; default 0.5 (the value at
    /// a flat free surface).
    #[serde(default = "half")]
    pub shepard_threshold: f64,
}

impl Default for EnergySpec {
    fn default() -> Self {
        Self {
            interval: None,
            mls: true,
            mls_spacing: None,
            shepard_threshold: 0.5,
        }
    }
}

fn yes() -> bool {
    true
}

fn half() -> f64 {
    0.5
}

/// A solid of the scene (SPEC §4): shape, wall condition, motion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidSpec {
    /// Name, used in the output columns (letters, digits, `_`, `-`).
    pub name: String,
    /// Geometry (m), in the fluid frame at t = 0.
    pub shape: Shape,
    /// Wall condition of the viscous mirror; default `NoSlip`.
    #[serde(default)]
    pub condition: WallCondition,
    /// Motion; default `Fixed`.
    #[serde(default)]
    pub motion: MotionSpec,
    /// Reference point of the reported torque (m); default: the centre of the shape's
    /// bounding box (for a body: its centre of mass, which cannot be changed).
    #[serde(default)]
    pub reference: Option<Vec2>,
    /// A rigid body driving this solid from the fluid's loads (SPEC §6); `None` (default):
    /// the solid follows `motion`. A body's `motion` must stay `Fixed`.
    #[serde(default)]
    pub body: Option<BodySpec>,
    /// The ghost velocity in the continuity equation for this solid; `None` (default):
    /// `numerics.ghost_divergence`.
    #[serde(default)]
    pub ghost_divergence: Option<GhostDivergence>,
}

/// A rigid body (SPEC §6): mass, degrees of freedom, initial velocity, springs, internal
/// mass and external load. Per unit depth.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Mass properties.
    pub mass: MassSpec,
    /// Degrees of freedom; default `Free(locks: [])`.
    #[serde(default)]
    pub motion: BodyMotionSpec,
    /// Initial velocity of the centre of mass (m/s); default at rest.
    #[serde(default)]
    pub velocity: Vec2,
    /// Initial angular velocity (rad/s, counter-clockwise); default 0.
    #[serde(default)]
    pub omega: f64,
    /// Linear springs and dampers to the ground.
    #[serde(default)]
    pub springs: Vec<SpringSpec>,
    /// A mass sliding on a body-fixed rail with a prescribed law s(t) (thesis ch. 11).
    #[serde(default)]
    pub internal_mass: Option<InternalMassSpec>,
    /// External force and moment about G, formulas of t (N/m, N·m/m); default none.
    #[serde(default)]
    pub load: Option<LoadSpec>,
}

/// Mass properties of a body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MassSpec {
    /// Uniform density (kg/m³) over the solid's shape: mass, centre and inertia from the
    /// polygon (or disc) geometry.
    Density(f64),
    /// Given per unit depth.
    Given {
        /// Mass (kg/m).
        mass: f64,
        /// Centre of mass at t = 0 (m).
        centre: Vec2,
        /// Moment of inertia about the centre of mass (kg m²/m).
        inertia: f64,
    },
}

/// Degrees of freedom of a body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum BodyMotionSpec {
    /// Free in x, y and θ except the `locks` (e.g. `[X, Theta]` for heave only).
    Free {
        /// Locked degrees of freedom.
        #[serde(default)]
        locks: Vec<LockSpec>,
    },
    /// Rotation only, about a fixed point (m).
    Pivot {
        /// The pivot (m).
        point: Vec2,
    },
}

impl Default for BodyMotionSpec {
    fn default() -> Self {
        BodyMotionSpec::Free { locks: Vec::new() }
    }
}

/// A degree of freedom of a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LockSpec {
    /// Horizontal translation.
    X,
    /// Vertical translation.
    Y,
    /// Rotation.
    Theta,
}

/// A linear spring and damper between a fixed point and a point of the body.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringSpec {
    /// Fixed end (m).
    pub anchor: Vec2,
    /// Body end at t = 0 (m, fluid frame).
    pub attachment: Vec2,
    /// Stiffness (N/m per m depth).
    pub stiffness: f64,
    /// Rest length (m); `None`: the length at t = 0.
    #[serde(default)]
    pub rest_length: Option<f64>,
    /// Damping coefficient (N s/m per m depth); default 0.
    #[serde(default)]
    pub damping: f64,
}

/// A mass sliding along a body-fixed rail with a prescribed position s(t) (thesis ch. 11: the
/// mass that excites the pendulum tuned liquid damper).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InternalMassSpec {
    /// Mass (kg/m).
    pub mass: f64,
    /// Rail origin, the point where s = 0, at t = 0 (m, fluid frame).
    pub rail_origin: Vec2,
    /// Rail direction at t = 0 (any non-zero length).
    pub rail_direction: Vec2,
    /// s(t) along the rail (m): a formula of t and the case constants, e.g.
    /// `"A*sin(omega*t)"`; its first two derivatives are taken symbolically.
    pub position: String,
}

/// External load on a body: formulas of t and the case constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Force x (N/m).
    pub fx: String,
    /// Force y (N/m).
    pub fy: String,
    /// Moment about G (N·m/m).
    pub moment: String,
}

/// Geometry of a solid (SPEC §4: convex and non-convex polygons, balls, unions).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    /// Axis-aligned rectangle `[min, max]` (m).
    Rectangle {
        /// Lower-left corner (m).
        min: Vec2,
        /// Upper-right corner (m).
        max: Vec2,
    },
    /// Open-top tank around the inner rectangle `[inner_min, inner_max]` (m): floor and two
    /// side walls up to `inner_max.y`.
    Tank {
        /// Lower-left inner corner (m).
        inner_min: Vec2,
        /// Upper-right inner corner (m); the side walls end at its y.
        inner_max: Vec2,
        /// Wall thickness (m); `None`: one kernel support rounded up to whole Δx.
        #[serde(default)]
        thickness: Option<f64>,
    },
    /// Disc (m).
    Ball {
        /// Centre (m).
        centre: Vec2,
        /// Radius (m).
        radius: f64,
    },
    /// Simple polygon, convex or not; clockwise input is re-oriented (m).
    Polygon {
        /// Vertices (m), at least 3.
        vertices: Vec<Vec2>,
    },
    /// Simple polygon read from a CSV file of `x, y` vertex rows (m); a relative path is
    /// relative to the case file's folder.
    PolygonFile {
        /// Path of the CSV file.
        path: PathBuf,
    },
    /// Union of shapes (their common boundary is not a wall).
    Union(Vec<Shape>),
}

/// Wall condition of a solid for the viscous term (SPEC §4 item 3).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum WallCondition {
    /// No-slip: the fluid sticks to the wall.
    #[default]
    NoSlip,
    /// Free-slip: no tangential stress.
    FreeSlip,
}

/// Degree of freedom of a named motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum DofSpec {
    /// Horizontal translation (m).
    Sway,
    /// Vertical translation (m).
    Heave,
    /// Rotation about the centre (rad).
    Roll,
}

/// Prescribed motion of a solid (issue 3 item 5; SPEC §6).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MotionSpec {
    /// At rest.
    #[default]
    Fixed,
    /// The geometry stays, its surface moves at `velocity` (m/s) tangentially: a belt or the
    /// moving wall of a Couette flow along a periodic direction.
    Sliding {
        /// Surface velocity (m/s); must be tangent to the wetted surface.
        velocity: Vec2,
    },
    /// q(t) = amplitude · r(t) · sin(omega t + phase) along `dof`, with a half-cosine start-up
    /// ramp r over `ramp` seconds (0: none).
    Sinusoidal {
        /// Degree of freedom.
        dof: DofSpec,
        /// Amplitude (m, rad for roll).
        amplitude: f64,
        /// Angular frequency (rad/s).
        omega: f64,
        /// Phase (rad); default 0.
        #[serde(default)]
        phase: f64,
        /// Ramp duration (s); default 0.
        #[serde(default)]
        ramp: f64,
        /// Centre of rotation / reference point (m); default: the shape's bounding-box centre.
        #[serde(default)]
        centre: Option<Vec2>,
    },
    /// The rate along `dof` rises linearly from 0 to `rate` over `duration` s, then stays.
    Ramp {
        /// Degree of freedom.
        dof: DofSpec,
        /// Final rate (m/s, rad/s for roll).
        rate: f64,
        /// Duration of the ramp (s).
        duration: f64,
        /// Centre of rotation (m); default: the shape's bounding-box centre.
        #[serde(default)]
        centre: Option<Vec2>,
    },
    /// Displacement `(x(t), y(t))` (m) of the centre and rotation `theta(t)` (rad) about it,
    /// as formulas of `t` and the constants; velocities and accelerations are their exact
    /// derivatives (symbolic differentiation).
    Formula {
        /// x displacement (m).
        x: String,
        /// y displacement (m).
        y: String,
        /// Rotation (rad).
        theta: String,
        /// Centre (m); default: the shape's bounding-box centre.
        #[serde(default)]
        centre: Option<Vec2>,
    },
    /// q(t) along `dof` from a table: a CSV file of `t, q` rows (s; m, or rad for roll —
    /// times `scale`), interpolated by the natural cubic spline (velocity and acceleration
    /// continuous); before the first row the solid stays at the first value, after the last
    /// it holds the last (e.g. a measured wave-maker paddle history).
    Table {
        /// The CSV file, relative to the case file's folder; `#` lines and one header line
        /// are skipped, extra columns ignored.
        file: PathBuf,
        /// Degree of freedom.
        dof: DofSpec,
        /// Factor applied to the tabulated q; default 1 (e.g. 0.017453292519943295 for a
        /// table in degrees, negative to flip a sign convention).
        #[serde(default = "default_scale")]
        scale: f64,
        /// Centre of rotation / reference point (m); default: the shape's bounding-box centre.
        #[serde(default)]
        centre: Option<Vec2>,
    },
    /// A regular-wave maker from its target wave (linear wave-maker theory: Biesel & Suquet
    /// 1951; Dean & Dalrymple 1991 §6.2): the stroke S at the still-water level is
    /// `height / (H/S)`, H/S the transfer function of the paddle at kh (k from the linear
    /// dispersion relation ω² = g k tanh kh, ω = 2π/period), and the paddle moves as
    /// `(S/2) r(t) sin ωt` at the still-water level, towards +x first (the fluid on its +x
    /// side), with the half-cosine ramp r over `ramp` seconds. A `Piston` sways (H/S =
    /// 2 (cosh 2kh − 1)/(sinh 2kh + 2kh)); a `Flap` rolls about its hinge with amplitude
    /// atan((S/2)/(depth − hinge.y)) (hinged at the floor: H/S = 4 (sinh kh/kh)
    /// (kh sinh kh − cosh kh + 1)/(sinh 2kh + 2kh)). The frame convention: floor at y = 0,
    /// still-water level at y = depth. The height must stay below the breaking limit
    /// 0.142 λ tanh kh (Miche).
    WaveMaker {
        /// `Piston` or `Flap(hinge: (x, y))`.
        kind: PaddleSpec,
        /// Target progressive wave height H, crest to trough (m).
        height: f64,
        /// Wave period T (s).
        period: f64,
        /// Still-water depth h (m): the floor is y = 0 and the still-water level y = depth.
        depth: f64,
        /// Duration of the half-cosine start-up ramp (s); default 0 (none).
        #[serde(default)]
        ramp: f64,
    },
}

/// The paddle of a [`MotionSpec::WaveMaker`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum PaddleSpec {
    /// A vertical plate translating in x (the solid sways).
    Piston,
    /// A plate rotating about `hinge` (the solid rolls about it).
    Flap {
        /// The hinge (m): at y = 0 for a flap hinged at the floor, else at the height
        /// `hinge.y` < depth above it over a fixed wall (f = 0 below the hinge).
        hinge: Vec2,
    },
}

/// A pressure probe at a point (m): the fluid pressure interpolated there by first-order MLS
/// from the fluid particles around it (on a wall: from the fluid side).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Probe {
    /// Column name.
    pub name: String,
    /// Position (m).
    pub at: Vec2,
    /// Reference data drawn with the probe in `probes.png` (optional).
    #[serde(default)]
    pub reference: Option<ProbeReference>,
}

/// Reference data of a probe: a CSV of `(t / time_scale, p / value_scale)` rows (lines
/// starting with `#` and a header line are skipped), e.g. an experiment in dimensionless form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProbeReference {
    /// CSV file; a relative path is relative to the case file's folder.
    pub file: PathBuf,
    /// Time scale (s), a formula of the constants, e.g. `"sqrt(H/g)"`.
    pub time_scale: String,
    /// Pressure scale (Pa), a formula of the constants, e.g. `"rho0*g*H"`.
    pub value_scale: String,
    /// Legend label, e.g. `"Buchner 2002 (experiment)"`.
    pub label: String,
}

/// A wave gauge: the free-surface elevation along the vertical line `x`, searched within
/// `y_range` (m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gauge {
    /// Column name.
    pub name: String,
    /// Abscissa of the gauge (m).
    pub x: f64,
    /// `(y_min, y_max)` searched (m).
    pub y_range: Vec2,
    /// The solid the gauge is mounted on (its name), e.g. a swaying tank's; `None`: fixed in
    /// the fluid frame. A mounted gauge's `x` and `y_range` are in the solid's frame (the
    /// fluid frame at t = 0): the line follows the solid's translation and rotation, and the
    /// elevation is read along it, as a height in that frame.
    #[serde(default)]
    pub solid: Option<String>,
}

impl Shape {
    /// Whether the shape holds fluid inside it: a `Tank`, or a `Union` with one.
    pub fn holds_fluid(&self) -> bool {
        match self {
            Shape::Tank { .. } => true,
            Shape::Union(parts) => parts.iter().any(Shape::holds_fluid),
            _ => false,
        }
    }
}

impl Region {
    /// Bounding box `([xmin, ymin], [xmax, ymax])` (m).
    pub fn bbox(&self) -> ([f64; 2], [f64; 2]) {
        match self {
            Region::Circle { centre, radius } => (
                [centre.0 - radius, centre.1 - radius],
                [centre.0 + radius, centre.1 + radius],
            ),
            Region::Rectangle { min, max } => ([min.0, min.1], [max.0, max.1]),
            Region::Polygon { vertices } => {
                let mut lo = [f64::INFINITY; 2];
                let mut hi = [f64::NEG_INFINITY; 2];
                for &(x, y) in vertices {
                    lo = [lo[0].min(x), lo[1].min(y)];
                    hi = [hi[0].max(x), hi[1].max(y)];
                }
                (lo, hi)
            }
        }
    }

    /// Area (m²): π r², the rectangle's, the polygon's by the shoelace formula (absolute;
    /// a self-intersecting polygon is refused before this is used).
    pub fn area(&self) -> f64 {
        match self {
            Region::Circle { radius, .. } => std::f64::consts::PI * radius * radius,
            Region::Rectangle { min, max } => (max.0 - min.0) * (max.1 - min.1),
            Region::Polygon { vertices } => {
                let n = vertices.len();
                let twice: f64 = (0..n)
                    .map(|k| {
                        let (a, b) = (vertices[k], vertices[(k + 1) % n]);
                        a.0 * b.1 - b.0 * a.1
                    })
                    .sum();
                0.5 * twice.abs()
            }
        }
    }

    /// True when `(x, y)` is a lattice node of this region: strictly inside for circles and
    /// polygons, `x ∈ [min, max)`, `y ∈ [min, max)` for rectangles.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        match self {
            Region::Circle { centre, radius } => {
                let (dx, dy) = (x - centre.0, y - centre.1);
                dx * dx + dy * dy < radius * radius
            }
            Region::Rectangle { min, max } => x >= min.0 && x < max.0 && y >= min.1 && y < max.1,
            Region::Polygon { vertices } => polygon_contains(vertices, x, y),
        }
    }

    /// A short description of the region's size, e.g. `"circle of radius 0.01 m"`.
    pub fn size_text(&self) -> String {
        match self {
            Region::Circle { radius, .. } => format!("circle of radius {radius} m"),
            Region::Rectangle { min, max } => {
                format!("rectangle of {} m × {} m", max.0 - min.0, max.1 - min.1)
            }
            Region::Polygon { .. } => {
                let (lo, hi) = self.bbox();
                format!(
                    "polygon within a {} m × {} m box",
                    hi[0] - lo[0],
                    hi[1] - lo[1]
                )
            }
        }
    }
}

/// Point in polygon by winding number (Sunday 2001), orientation-independent. Points on an
/// edge, or within 1e-12 × the polygon's size of one, are outside (strict interior), so that
/// lattice nodes lying on an edge are classified the same way whatever the rounding.
pub fn polygon_contains(vertices: &[Vec2], x: f64, y: f64) -> bool {
    let n = vertices.len();
    if n < 3 {
        return false;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &(vx, vy) in vertices {
        lo = [lo[0].min(vx), lo[1].min(vy)];
        hi = [hi[0].max(vx), hi[1].max(vy)];
    }
    let tol = 1e-12 * (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    let mut winding = 0i32;
    for k in 0..n {
        let (x0, y0) = vertices[k];
        let (x1, y1) = vertices[(k + 1) % n];
        let (ex, ey) = (x1 - x0, y1 - y0);
        // Distance from the point to the segment.
        let len2 = ex * ex + ey * ey;
        let t = if len2 > 0.0 {
            (((x - x0) * ex + (y - y0) * ey) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        if (x - x0 - t * ex).hypot(y - y0 - t * ey) <= tol {
            return false;
        }
        // Cross product of edge and (point − start): > 0 when the point is left of the edge.
        let cross = ex * (y - y0) - (x - x0) * ey;
        if y0 <= y {
            if y1 > y && cross > 0.0 {
                winding += 1;
            }
        } else if y1 <= y && cross < 0.0 {
            winding -= 1;
        }
    }
    winding != 0
}
