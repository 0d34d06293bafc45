//! marea — a δ-SPH solver for viscous liquids with a free surface (2D).
//!
//! This crate is the runner: [`Simulation`] wires a [`marea_case::Scene`] (the fluid built from
//! a case file) to the time loop and to the output writers, in the order of
//! ARCHITECTURE.md's "data flow of one step": step the fluid (grid once, RK4 stages), then the
//! diagnostics due at this time, then the writers. The `marea` binary (`src/main.rs`) is the
//! command line on top of it.
//!
//! ```no_run
//! let case = marea_case::Case::load("cases/elliptic_patch.ron").unwrap();
//! let mut sim = marea::Simulation::new(case.build().unwrap(), true).unwrap();
//! let summary = sim.run(false).unwrap();
//! println!("{:.3e} particle-steps/s", summary.particle_steps_per_s);
//! ```

mod checkpoint;
pub mod coupling;
mod plot;
pub mod sweep;

use coupling::StepError;
use marea_boundary::{Sampler, Walls};
use marea_case::output::{FrameWriter, SeriesWriter, TableWriter, check_writable};
use marea_case::{CaseError, Gauge, Output, Probe, ResolvedReference, Scene};
use marea_energy::mls::{MlsError, MlsGridConfig};
use marea_energy::{Budget, BudgetRow};
use marea_fluid::{Diagnostics, Fluid, FluidError, SolidLoad};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Errors of a run. Fluid failures keep their own message (particle, step, time, fix).
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The case could not be read, checked or built, or its output folder is not writable.
    #[error(transparent)]
    Case(Box<CaseError>),
    /// The fluid became unstable, a particle left the domain, or the grid failed. The last
    /// good state was written when outputs were on (`written` names the file).
    #[error("{error}{}", .written.as_ref().map(|p| format!("\nthe last good state was written to {}", p.display())).unwrap_or_default())]
    Fluid {
        /// What the fluid reported.
        error: Box<FluidError>,
        /// The frame holding the last good state, when one was written.
        written: Option<PathBuf>,
    },
    /// Writing an output failed.
    #[error(
        "writing {path}: {source}; check the disk space and the permissions of the output folder"
    )]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A rigid body's state became non-finite (or its stepper was misused).
    #[error("body `{name}`: {error}; reduce the CFL number or check the body's mass and loads")]
    Body {
        /// The body's name.
        name: String,
        /// What the rigid solver reported.
        error: marea_rigid::RigidError,
    },
    /// The scene's solids and bodies do not fit together (a body's solid not driven by it).
    #[error("solids of the scene: {0}")]
    Solids(marea_boundary::BoundaryError),
    /// The MLS decomposition of the energy output failed.
    #[error("energy output (MLS decomposition): {0}")]
    Energy(#[from] MlsError),
    /// A checkpoint could not be read or does not fit its case.
    #[error("checkpoint {path}: {problem}; {fix}")]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong.
        problem: String,
        /// How to fix it.
        fix: String,
    },
    /// `advance_to` was asked to go back in time, or to a non-finite time.
    #[error(
        "cannot advance to t = {target} s from t = {now} s: give a finite time not before the current one"
    )]
    Backwards {
        /// Asked time (s).
        target: f64,
        /// Current time (s).
        now: f64,
    },
}

impl From<CaseError> for RunError {
    fn from(e: CaseError) -> Self {
        RunError::Case(Box::new(e))
    }
}

/// What a finished run reports.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// Time reached (s): the end time, or where the run was interrupted.
    pub time: f64,
    /// Wall-clock time of the time loop (s).
    pub wall_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Fluid particles.
    pub particles: usize,
    /// Particles × steps / wall time.
    pub particle_steps_per_s: f64,
    /// Peak resident memory of the process so far (B; `VmHWM`), where the OS reports it.
    pub peak_memory: Option<f64>,
    /// (M(t) − M(0))/M(0).
    pub mass_rel_drift: f64,
    /// P(t) − P(0) − M g t + ∫ Σ_b F_b dt, per component (kg m/s per m depth), with F_b the
    /// load of the fluid on solid b (its wall-contact impulses included): the fluid's
    /// momentum balance, zero up to round-off (damping zones take momentum out: it shows
    /// here).
    pub momentum_drift: [f64; 2],
    /// (L(t) − L(0)) about the origin (kg m²/s per m depth).
    pub angular_momentum_drift: f64,
    /// Change of E_K + E_P + Σ m e relative to E_K(0) + |E_P(0)| + Σ m e(0) (zero without δ
    /// and walls up to the time-integration error).
    pub energy_rel_drift: f64,
    /// Initial and final diagnostics.
    pub initial: Diagnostics,
    /// Final diagnostics.
    pub last: Diagnostics,
    /// Solid names and their loads over the last step (SPEC §5), if the scene has solids.
    pub loads: Vec<(String, SolidLoad)>,
    /// Largest number of fluid particles found inside a solid at the output times (and at
    /// the end); `None` without solids. Must be 0.
    pub inside_walls_max: Option<usize>,
    /// The last energy row and the largest |relative residual| over the rows, when the scene
    /// asks for energy output.
    pub energy: Option<(BudgetRow, f64)>,
    /// The last fluid + bodies budget and its largest |relative residual|, when the scene has
    /// bodies and energy output.
    pub system: Option<(SystemBudget, f64)>,
    /// Solid names, in the order of the energy rows' ghost integrals.
    pub solid_names: Vec<String>,
    /// Each body's name, state at the start and at the end.
    pub bodies: Vec<(String, marea_rigid::BodyState, marea_rigid::BodyState)>,
    /// When the run was stopped before its end time ([`Simulation::stop_on`]): the
    /// checkpoint written (empty without outputs).
    pub interrupted: Option<PathBuf>,
}

struct Writers {
    series: Option<(SeriesWriter, PathBuf)>,
    frames: Option<FrameWriter>,
    /// `loads.csv`, `probes.csv`, `gauges.csv`, each when the scene has solids / probes /
    /// gauges and a probe interval is set.
    tables: Vec<(Table, TableWriter, PathBuf)>,
    /// `energy.csv`, when the scene asks for energy output.
    energy: Option<(TableWriter, PathBuf)>,
}

impl Writers {
    /// The writers of `output`: new files (headers written, old frames removed), or with
    /// `resume` the files of the checkpoint's run cut to the lengths it recorded and opened
    /// for appending.
    fn open(
        output: &Output,
        boundary: Option<&coupling::Coupled>,
        probes: &[Probe],
        gauges: &[Gauge],
        resume: Option<&checkpoint::Checkpoint>,
    ) -> Result<Self, RunError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| RunError::Io { path, source }
        };
        // The length a resumed file is cut to; a file the checkpoint does not list is an
        // inconsistency (the case changed).
        let length = |name: &str| -> Result<u64, RunError> {
            let c = resume.expect("only when resuming");
            c.file_length(name).ok_or_else(|| RunError::Checkpoint {
                path: output.dir.join(checkpoint::FILE),
                problem: format!("it lists no length for {name}, which the case writes"),
                fix: "resume with the output folder the checkpoint was written in".to_string(),
            })
        };
        let series = match output.series {
            Some(_) => {
                let path = output.dir.join("series.csv");
                let w = match resume {
                    None => SeriesWriter::create(&path),
                    Some(_) => SeriesWriter::resume(&path, length("series.csv")?),
                }
                .map_err(io(&path))?;
                Some((w, path))
            }
            None => None,
        };
        let frames = match output.frames {
            Some(_) => Some(
                match resume {
                    None => FrameWriter::create(&output.dir),
                    Some(c) => FrameWriter::resume(&output.dir, c.frames.clone()),
                }
                .map_err(io(&output.dir))?
                .with_format(output.frame_format),
            ),
            None => None,
        };
        let mut tables = Vec::new();
        if output.probes.is_some() {
            let mut want = Vec::new();
            if let Some(w) = boundary.map(|c| &c.walls) {
                let mut h = vec!["t".to_string()];
                for s in w.solids() {
                    for c in ["fx_p", "fy_p", "fx_v", "fy_v", "torque_p", "torque_v"] {
                        h.push(format!("{}_{c}", s.name));
                    }
                }
                h.push("inside_walls".to_string());
                want.push((Table::Loads, "loads.csv", h));
            }
            if let Some(c) = boundary.filter(|c| !c.bodies.is_empty()) {
                let mut h = vec!["t".to_string()];
                for b in &c.bodies {
                    for col in BODY_COLUMNS {
                        h.push(format!("{}_{col}", b.name));
                    }
                }
                want.push((Table::Bodies, "bodies.csv", h));
            }
            if !probes.is_empty() {
                let mut h = vec!["t".to_string()];
                h.extend(probes.iter().map(|p| p.name.clone()));
                want.push((Table::Probes, "probes.csv", h));
            }
            if !gauges.is_empty() {
                let mut h = vec!["t".to_string()];
                h.extend(gauges.iter().map(|g| g.name.clone()));
                want.push((Table::Gauges, "gauges.csv", h));
            }
            for (kind, file, header) in want {
                let path = output.dir.join(file);
                let w = match resume {
                    None => TableWriter::create(&path, &header),
                    Some(_) => TableWriter::resume(&path, &header, length(file)?),
                }
                .map_err(io(&path))?;
                tables.push((kind, w, path));
            }
        }
        let energy = match &output.energy {
            Some(e) => {
                let path = output.dir.join("energy.csv");
                let names = solid_names(boundary.map(|c| &c.walls));
                let mut header = BudgetRow::header(&names, e.mls.is_some());
                if boundary.is_some_and(|c| !c.bodies.is_empty()) {
                    header.extend(SystemBudget::COLUMNS.iter().map(|c| c.to_string()));
                }
                let w = match resume {
                    None => TableWriter::create(&path, &header),
                    Some(_) => TableWriter::resume(&path, &header, length("energy.csv")?),
                }
                .map_err(io(&path))?;
                Some((w, path))
            }
            None => None,
        };
        Ok(Writers {
            series,
            frames,
            tables,
            energy,
        })
    }

    /// Every CSV file written, with its path.
    fn files(&self) -> Vec<&Path> {
        let mut v: Vec<&Path> = Vec::new();
        if let Some((_, p)) = &self.series {
            v.push(p);
        }
        for (_, _, p) in &self.tables {
            v.push(p);
        }
        if let Some((_, p)) = &self.energy {
            v.push(p);
        }
        v
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Table {
    Loads,
    Bodies,
    Probes,
    Gauges,
}

/// A scene being run: the fluid, its clock, its output schedule and writers.
pub struct Simulation {
    name: String,
    fluid: Fluid,
    end_time: f64,
    output: Output,
    writers: Option<Writers>,
    next_series: u64,
    next_frame: u64,
    last_dt: f64,
    /// ∫ Σ_b F_b dt over the run so far (N s/m): the momentum the fluid gave the solids.
    solid_impulse: [f64; 2],
    initial: Diagnostics,
    wall_s: f64,
    /// Times of the last series row, frame, probe row and energy row written (no time is
    /// written twice).
    last_written: [f64; 4],
    /// The solids and the bodies driving some of them.
    boundary: Option<coupling::Coupled>,
    probes: Vec<Probe>,
    gauges: Vec<Gauge>,
    next_probe: u64,
    inside_max: usize,
    probe_references: Vec<Option<ResolvedReference>>,
    /// `(t, p)` of every probe row written, for `probe_<name>.png`.
    probe_history: Vec<Vec<(f64, f64)>>,
    /// The energy budget, when the scene asks for energy output (SPEC §7).
    budget: Option<Budget>,
    next_energy: u64,
    last_energy: Option<BudgetRow>,
    residual_max: f64,
    last_system: Option<SystemBudget>,
    system_residual_max: f64,
    /// The case of the scene (stored in checkpoints).
    case: marea_case::Case,
    next_checkpoint: u64,
    /// Set from outside (SIGINT): the run stops after the step in progress, writing a
    /// checkpoint, the last state and the summary.
    stop: Option<Arc<AtomicBool>>,
}

/// The energy budget of fluid and bodies together (SPEC §7 with §6): the fluid's row plus
/// each body's ΔE_K + ΔE_P + ΔE_elastic and the work done on it. With W_fluid the fluid's
/// work on the bodies and W_ghost the work of the bodies' ghosts on the fluid (both in the
/// fluid's and bodies' own accounts), the interface term `W_ghost + W_fluid` is zero for a
/// lossless interface, positive when the fluid receives more than the bodies give up.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SystemBudget {
    /// Σ over bodies of E_K + E_P + E_elastic − its value at t = 0 (J/m).
    pub bodies_energy: f64,
    /// Σ over bodies of the work of contacts (penalty forces and wall-contact jumps) and of
    /// external loads, dampers, actuators and constraints (J/m).
    pub bodies_other_work: f64,
    /// Σ over bodies of W_ghost + W_fluid (J/m): energy made (> 0) or lost (< 0) by the
    /// ghost interface itself.
    pub interface: f64,
    /// The fluid's residual plus the bodies' (ΔE − ΣW) (J/m).
    pub residual: f64,
    /// The normalising energy: the fluid's plus Σ |ΔE_body| + |W_fluid| (J/m).
    pub scale: f64,
}

impl SystemBudget {
    /// Column names of [`SystemBudget::values`] in `energy.csv`.
    pub const COLUMNS: [&'static str; 5] = [
        "E_bodies",
        "W_bodies_other",
        "W_interface",
        "residual_system",
        "residual_system_rel",
    ];

    /// Residual relative to [`SystemBudget::scale`].
    pub fn relative_residual(&self) -> f64 {
        self.residual / self.scale
    }

    /// The values of [`SystemBudget::COLUMNS`].
    pub fn values(&self) -> [f64; 5] {
        [
            self.bodies_energy,
            self.bodies_other_work,
            self.interface,
            self.residual,
            self.relative_residual(),
        ]
    }
}

/// Columns of `bodies.csv` per body (prefixed `<name>_`): G (m), θ (rad), v_G (m/s), ω (rad/s),
/// the fluid load of the last step (N/m, N·m/m about G), the body's kinetic, potential and
/// elastic energy (J/m), the work of the fluid on it, of the contacts (the body contact's
/// penalty forces and the wall contact's impulses, counted as the kinetic-energy jumps they
/// make), and of everything
/// else (external loads, dampers, actuators, constraints) since the start (J/m), and the body's
/// energy residual ΔE − W_fluid − W_contact − W_other (J/m; time-integration error only). With
/// the fluid's budget (`energy.csv`, whose `W_<name>_p`, `W_<name>_v` are the work of this
/// body's ghosts on the fluid), `W_fluid + W_<name>_p + W_<name>_v` is the energy the ghost
/// interface itself dissipates (or makes).
pub const BODY_COLUMNS: [&str; 16] = [
    "x",
    "y",
    "theta",
    "u",
    "v",
    "omega",
    "fx",
    "fy",
    "torque",
    "E_K",
    "E_P",
    "E_elastic",
    "W_fluid",
    "W_contact",
    "W_other",
    "residual",
];

/// Relative tolerance on output times: an output is due when t ≥ t_k − 1e-9 interval.
const OUTPUT_EPS: f64 = 1e-9;

impl Simulation {
    /// A simulation of `scene`. With `outputs`, the output folder is checked and created and
    /// the initial state is written (series row and frame 0); without, nothing is written
    /// (validation runs).
    pub fn new(scene: Scene, outputs: bool) -> Result<Self, RunError> {
        let Scene {
            case,
            name,
            mut fluid,
            end_time,
            output,
            walls,
            bodies,
            probes,
            gauges,
            probe_references,
            ..
        } = scene;
        let gravity = fluid.config().gravity;
        let boundary = walls.map(|w| {
            let bodies = bodies
                .into_iter()
                .map(|b| coupling::CoupledBody::new(&b.name, b.solid, b.body, b.start))
                .collect();
            coupling::Coupled::new(w, bodies, [gravity.x, gravity.y])
        });
        let mut boundary = boundary.transpose().map_err(RunError::Solids)?;
        if let Some(w) = boundary.as_mut() {
            // Place the ghosts and fill their fields, so that the initial loads, probes and
            // frame see them (the state is not advanced).
            w.evaluate(&mut fluid).map_err(|e| RunError::Fluid {
                error: Box::new(e),
                written: None,
            })?;
        }
        let writers = if outputs {
            check_writable(&output.dir)?;
            Some(Writers::open(
                &output,
                boundary.as_ref(),
                &probes,
                &gauges,
                None,
            )?)
        } else {
            None
        };
        let budget = output.energy.as_ref().map(|e| {
            Budget::start(
                &mut fluid,
                e.mls.map(|(spacing, threshold)| MlsGridConfig {
                    spacing,
                    shepard_threshold: threshold,
                }),
            )
        });
        let initial = fluid.diagnostics();
        tracing::info!(
            scene = %name,
            particles = initial.particles,
            end_time,
            outputs,
            dir = %output.dir.display(),
            "simulation created"
        );
        let mut sim = Self {
            name,
            fluid,
            end_time,
            output,
            writers,
            next_series: 0,
            next_frame: 0,
            last_dt: 0.0,
            solid_impulse: [0.0; 2],
            initial,
            wall_s: 0.0,
            last_written: [f64::NAN; 4],
            boundary,
            gauges,
            next_probe: 0,
            inside_max: 0,
            probe_history: vec![Vec::new(); probes.len()],
            probe_references,
            probes,
            budget,
            next_energy: 0,
            last_energy: None,
            residual_max: 0.0,
            last_system: None,
            system_residual_max: 0.0,
            case,
            next_checkpoint: 1,
            stop: None,
        };
        sim.write_due(false)?;
        Ok(sim)
    }

    /// The fluid.
    pub fn fluid(&self) -> &Fluid {
        &self.fluid
    }

    /// Name of the scene.
    pub fn scene_name(&self) -> &str {
        &self.name
    }

    /// Physical time (s).
    pub fn time(&self) -> f64 {
        self.fluid.time()
    }

    /// End time of the scene (s).
    pub fn end_time(&self) -> f64 {
        self.end_time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.fluid.steps()
    }

    /// Wall-clock time spent stepping so far (s), outputs included.
    pub fn wall_s(&self) -> f64 {
        self.wall_s
    }

    /// Diagnostics of the initial state.
    pub fn initial_diagnostics(&self) -> &Diagnostics {
        &self.initial
    }

    /// The solids of the scene, if any.
    pub fn walls(&self) -> Option<&Walls> {
        self.boundary.as_ref().map(|c| &c.walls)
    }

    /// Loads of the fluid on each solid over the last step (SPEC §5; N/m and N·m/m), in the
    /// order of the case's solids.
    pub fn solid_loads(&self) -> &[SolidLoad] {
        self.fluid.solid_loads()
    }

    /// Number of fluid particles inside a solid now (0 without solids).
    pub fn particles_inside_walls(&self) -> usize {
        self.walls().map_or(0, |w| {
            let p = self.fluid.particles();
            w.count_inside(self.fluid.time(), &p.x, &p.y)
        })
    }

    /// The energy-budget row of the current state (SPEC §7), when the scene asks for energy
    /// output (with the MLS decomposition when asked); also counted in the summary's
    /// largest residual.
    pub fn energy_row(&mut self) -> Option<Result<BudgetRow, RunError>> {
        let b = self.budget.as_mut()?;
        Some(match b.row(&self.fluid) {
            Ok(r) => {
                self.residual_max = self.residual_max.max(r.relative_residual().abs());
                self.last_energy = Some(r.clone());
                if let Some(sys) = self.system_budget(&r) {
                    self.system_residual_max =
                        self.system_residual_max.max(sys.relative_residual().abs());
                    self.last_system = Some(sys);
                }
                Ok(r)
            }
            Err(e) => Err(RunError::Energy(e)),
        })
    }

    /// Writes one row of `energy.csv` for the current state.
    fn write_energy(&mut self) -> Result<(), RunError> {
        let Some(row) = self.energy_row() else {
            return Ok(());
        };
        let row = row?;
        let n = self.walls().map_or(0, |w| w.solids().len());
        let with_mls = self.output.energy.as_ref().is_some_and(|e| e.mls.is_some());
        let mut values = row.values(n, with_mls);
        if let Some(sys) = self.last_system.filter(|_| !self.bodies().is_empty()) {
            values.extend(sys.values());
        }
        if let Some((tw, path)) = self.writers.as_mut().and_then(|w| w.energy.as_mut()) {
            tw.write(&values).map_err(|source| RunError::Io {
                path: path.clone(),
                source,
            })?;
        }
        self.last_written[3] = row.time;
        Ok(())
    }

    /// A sampler of the current state for probes and gauges.
    pub fn sampler(&self) -> Sampler {
        Sampler::new(&self.fluid, self.fluid.ghosts().0)
    }

    /// Pressure at each probe of the case now (Pa; NaN where no fluid is near).
    pub fn probe_pressures(&self) -> Vec<f64> {
        let s = self.sampler();
        self.probes
            .iter()
            .map(|p| s.pressure(p.at.0, p.at.1).unwrap_or(f64::NAN))
            .collect()
    }

    /// Free-surface elevation at each gauge of the case now (m; NaN where the line is dry).
    pub fn gauge_elevations(&self) -> Vec<f64> {
        let s = self.sampler();
        self.gauges
            .iter()
            .map(|g| {
                s.elevation(g.x, g.y_range.0, g.y_range.1)
                    .unwrap_or(f64::NAN)
            })
            .collect()
    }

    /// The probes of the case.
    pub fn probes(&self) -> &[Probe] {
        &self.probes
    }

    /// The gauges of the case.
    pub fn gauges(&self) -> &[Gauge] {
        &self.gauges
    }

    /// Draws `probe_<name>.png` for every probe from the rows written so far (outputs on).
    fn draw_probes(&self) -> Result<(), RunError> {
        if self.writers.is_none() {
            return Ok(());
        }
        for (k, p) in self.probes.iter().enumerate() {
            let path = self.output.dir.join(format!("probe_{}.png", p.name));
            plot::probe_png(
                &path,
                &self.name,
                p,
                self.probe_references[k].as_ref(),
                &self.probe_history[k],
            )
            .map_err(|source| RunError::Io { path, source })?;
        }
        Ok(())
    }

    /// The fluid + bodies budget for the fluid's energy row `row` of the current state;
    /// `None` without bodies.
    pub fn system_budget(&self, row: &BudgetRow) -> Option<SystemBudget> {
        let c = self.boundary.as_ref().filter(|c| !c.bodies.is_empty())?;
        let t = self.fluid.time();
        let g = self.fluid.config().gravity;
        let g = [g.x, g.y];
        let mut sys = SystemBudget {
            residual: row.residual,
            scale: row.scale,
            ..Default::default()
        };
        for b in &c.bodies {
            let (de, contact, other) = b.energy_balance(t, g);
            let other = contact + other;
            let ghost = row
                .ghost_integrals
                .get(b.solid)
                .map_or(0.0, |w| w[0] + w[1]);
            sys.bodies_energy += de;
            sys.bodies_other_work += other;
            sys.interface += ghost + b.work.fluid;
            sys.residual += de - b.work.fluid - other;
            sys.scale += de.abs() + b.work.fluid.abs();
        }
        Some(sys)
    }

    /// The values of the bodies' columns ([`BODY_COLUMNS`] per body) now.
    fn body_row(&self) -> Vec<f64> {
        let Some(c) = &self.boundary else {
            return Vec::new();
        };
        let t = self.fluid.time();
        let g = self.fluid.config().gravity;
        let loads = self.fluid.solid_loads();
        let mut row = Vec::with_capacity(c.bodies.len() * BODY_COLUMNS.len());
        for b in &c.bodies {
            let s = b.state;
            let e = b.body.energy(t, &s, [g.x, g.y]);
            let (de, contact, other) = b.energy_balance(t, [g.x, g.y]);
            let l = loads.get(b.solid).copied().unwrap_or_default();
            let f = l.force();
            row.extend([
                s.position[0],
                s.position[1],
                s.angle,
                s.velocity[0],
                s.velocity[1],
                s.omega,
                f[0],
                f[1],
                l.torque(),
                e.kinetic,
                e.potential,
                e.elastic,
                b.work.fluid,
                contact,
                other,
                de - b.work.fluid - contact - other,
            ]);
        }
        row
    }

    /// The bodies (state, mass properties, work), if the scene has any.
    pub fn bodies(&self) -> &[coupling::CoupledBody] {
        self.boundary.as_ref().map_or(&[], |c| &c.bodies[..])
    }

    /// Writes one row of every table (loads, probes, gauges) for the current state.
    fn write_tables(&mut self) -> Result<(), RunError> {
        let t = self.fluid.time();
        let inside = self.particles_inside_walls();
        self.inside_max = self.inside_max.max(inside);
        if inside > 0
            && let Some(w) = self.walls()
        {
            let p = self.fluid.particles();
            if let Some((i, b)) = w.first_inside(t, &p.x, &p.y) {
                tracing::warn!(
                    t,
                    inside,
                    id = p.id[i],
                    x = p.x[i],
                    y = p.y[i],
                    u = p.u[i],
                    v = p.v[i],
                    solid = %w.solids()[b].name,
                    "fluid particles inside a solid"
                );
            }
        }
        let probes = if self.probes.is_empty() {
            Vec::new()
        } else {
            self.probe_pressures()
        };
        let gauges = if self.gauges.is_empty() {
            Vec::new()
        } else {
            self.gauge_elevations()
        };
        let loads = self.fluid.solid_loads().to_vec();
        let bodies = self.body_row();
        let Some(w) = self.writers.as_mut() else {
            return Ok(());
        };
        for (h, &p) in self.probe_history.iter_mut().zip(&probes) {
            h.push((t, p));
        }
        for (kind, tw, path) in w.tables.iter_mut() {
            let mut row = vec![t];
            match kind {
                Table::Loads => {
                    for l in &loads {
                        row.extend([
                            l.pressure[0],
                            l.pressure[1],
                            l.viscous[0],
                            l.viscous[1],
                            l.torque_pressure,
                            l.torque_viscous,
                        ]);
                    }
                    row.push(inside as f64);
                }
                Table::Bodies => row.extend(&bodies),
                Table::Probes => row.extend(&probes),
                Table::Gauges => row.extend(&gauges),
            }
            tw.write(&row).map_err(|source| RunError::Io {
                path: path.clone(),
                source,
            })?;
        }
        self.last_written[2] = t;
        Ok(())
    }

    fn next_output_time(&self) -> f64 {
        let mut t = f64::INFINITY;
        if let Some(w) = &self.writers {
            if w.series.is_some()
                && let Some(dt) = self.output.series
            {
                t = t.min(self.next_series as f64 * dt);
            }
            if w.frames.is_some()
                && let Some(dt) = self.output.frames
            {
                t = t.min(self.next_frame as f64 * dt);
            }
            if !w.tables.is_empty()
                && let Some(dt) = self.output.probes
            {
                t = t.min(self.next_probe as f64 * dt);
            }
            if w.energy.is_some()
                && let Some(e) = &self.output.energy
            {
                t = t.min(self.next_energy as f64 * e.interval);
            }
        }
        t
    }

    /// Writes the series row and frame due at the current time; with `force`, also when the
    /// current time is not an output time (the end state of a run). No time is written twice.
    fn write_due(&mut self, force: bool) -> Result<(), RunError> {
        let t = self.fluid.time();
        let Some(w) = self.writers.as_mut() else {
            return Ok(());
        };
        let due =
            |next: u64, dt: Option<f64>| dt.is_some_and(|dt| t >= (next as f64 - OUTPUT_EPS) * dt);
        // The index of the next output after time t.
        let after = |next: &mut u64, dt: f64| {
            while *next as f64 * dt <= t * (1.0 + OUTPUT_EPS) + OUTPUT_EPS * dt {
                *next += 1;
            }
        };
        if let Some((sw, path)) = w.series.as_mut()
            && (due(self.next_series, self.output.series) || force)
            && self.last_written[0] != t
        {
            sw.write(t, self.last_dt, &self.fluid.diagnostics())
                .map_err(|source| RunError::Io {
                    path: path.clone(),
                    source,
                })?;
            self.last_written[0] = t;
            tracing::debug!(t, "series row written");
        }
        if let Some(fw) = w.frames.as_mut()
            && (due(self.next_frame, self.output.frames) || force)
            && self.last_written[1] != t
        {
            let file = fw.write(&self.fluid).map_err(|source| RunError::Io {
                path: self.output.dir.clone(),
                source,
            })?;
            self.last_written[1] = t;
            tracing::debug!(t, file = %file.display(), "frame written");
        }
        let tables_due = !w.tables.is_empty()
            && (due(self.next_probe, self.output.probes) || force)
            && self.last_written[2] != t;
        let energy_interval = self.output.energy.as_ref().map(|e| e.interval);
        let energy_due = w.energy.is_some()
            && (due(self.next_energy, energy_interval) || force)
            && self.last_written[3] != t;
        if let Some(dt) = energy_interval {
            after(&mut self.next_energy, dt);
        }
        if let Some(dt) = self.output.series {
            after(&mut self.next_series, dt);
        }
        if let Some(dt) = self.output.frames {
            after(&mut self.next_frame, dt);
        }
        if let Some(dt) = self.output.probes {
            after(&mut self.next_probe, dt);
        }
        if tables_due {
            self.write_tables()?;
        }
        if energy_due {
            self.write_energy()?;
        }
        Ok(())
    }

    /// On a fluid failure: write the last good state (a series row and a frame) when outputs
    /// are on, then return the error.
    fn fail(&mut self, error: FluidError) -> RunError {
        tracing::debug!(%error, "fluid failure; writing the last good state");
        let t = self.fluid.time();
        let mut written = None;
        if self.last_written[2] != t {
            let _ = self.write_tables();
        }
        if self.last_written[3] != t {
            let _ = self.write_energy();
        }
        let _ = self.draw_probes();
        if let Some(w) = self.writers.as_mut() {
            if let Some((sw, _)) = w.series.as_mut()
                && self.last_written[0] != t
            {
                let _ = sw.write(t, self.last_dt, &self.fluid.diagnostics());
            }
            if self.last_written[1] == t {
                // The last good state is already the last frame.
                written = w.frames.as_ref().and_then(|f| f.last_path());
            } else {
                let fw = match w.frames.as_mut() {
                    Some(fw) => Some(fw),
                    None => {
                        w.frames = FrameWriter::create(&self.output.dir)
                            .ok()
                            .map(|f| f.with_format(self.output.frame_format));
                        w.frames.as_mut()
                    }
                };
                if let Some(fw) = fw {
                    written = fw.write(&self.fluid).ok();
                }
            }
        }
        RunError::Fluid {
            error: Box::new(error),
            written,
        }
    }

    /// One step, capped to land on `target` and on the next output time.
    fn step_towards(&mut self, target: f64) -> Result<(), RunError> {
        let t = self.fluid.time();
        let next = self.next_output_time().min(target);
        let out = match self.boundary.as_mut() {
            Some(c) => c.step(&mut self.fluid, next - t),
            None => self.fluid.step(next - t).map_err(StepError::from),
        };
        match out {
            Ok(r) => {
                self.last_dt = r.dt;
                for l in self.fluid.solid_loads() {
                    let f = l.force();
                    self.solid_impulse[0] += f[0] * r.dt;
                    self.solid_impulse[1] += f[1] * r.dt;
                }
                self.write_due(false)
            }
            Err(StepError::Body(b)) => {
                // The step stopped at the failing stage: fluid and bodies hold the state of
                // its start, which the tables then record.
                let _ = self.write_tables();
                Err(RunError::Body {
                    name: b.name,
                    error: b.error,
                })
            }
            Err(StepError::Fluid(e)) => Err(self.fail(e)),
        }
    }

    /// One step towards the end time (landing on output times as [`Simulation::run`] does),
    /// writing the outputs that fall due and the checkpoint when one is due; nothing when
    /// the end time is reached.
    pub fn step(&mut self) -> Result<(), RunError> {
        if self.fluid.time() >= self.end_time * (1.0 - 1e-12) {
            return Ok(());
        }
        let start = Instant::now();
        self.step_towards(self.end_time)?;
        self.wall_s += start.elapsed().as_secs_f64();
        self.checkpoint_if_due()
    }

    /// Steps until time `t` (s) exactly (the last step is capped to land on it), writing the
    /// outputs that fall due on the way.
    pub fn advance_to(&mut self, t: f64) -> Result<(), RunError> {
        let now = self.fluid.time();
        if !t.is_finite() || t < now * (1.0 - 1e-12) - 1e-300 {
            return Err(RunError::Backwards { target: t, now });
        }
        let start = Instant::now();
        let tol = 1e-12 * t.abs().max(f64::MIN_POSITIVE);
        while self.fluid.time() < t - tol {
            self.step_towards(t)?;
        }
        self.wall_s += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// Runs to the end time, with a progress bar on a terminal (or a line every 10 % when
    /// standard error is not a terminal) if `progress`, and returns the summary.
    pub fn run(&mut self, progress: bool) -> Result<RunSummary, RunError> {
        let end = self.end_time;
        let n = self.fluid.particles().len() as f64;
        let start = Instant::now();
        let steps0 = self.steps();
        let tty = std::io::stderr().is_terminal();
        let bar = if progress && tty {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:40.cyan/blue} {percent:>3}% {msg} ETA {eta}",
                )
                .expect("valid template")
                .progress_chars("=> "),
            );
            Some(b)
        } else {
            None
        };
        let mut last_line = -1i64;
        let mut last_draw = Instant::now();
        let mut interrupted = None;
        let result = loop {
            if self.fluid.time() >= end * (1.0 - 1e-12) {
                break Ok(());
            }
            let t0 = Instant::now();
            if let Err(e) = self.step_towards(end) {
                break Err(e);
            }
            self.wall_s += t0.elapsed().as_secs_f64();
            let t = self.fluid.time();
            if let Err(e) = self.checkpoint_if_due() {
                break Err(e);
            }
            if self.stop.as_ref().is_some_and(|s| s.load(Ordering::SeqCst)) {
                if self.writers.is_some() {
                    match self.checkpoint() {
                        Ok(p) => interrupted = Some(p),
                        Err(e) => break Err(e),
                    }
                } else {
                    interrupted = Some(PathBuf::new());
                }
                break Ok(());
            }
            let frac = (t / end).clamp(0.0, 1.0);
            let el = start.elapsed().as_secs_f64();
            let rate = n * (self.steps() - steps0) as f64 / el.max(1e-9);
            if let Some(b) = &bar {
                if last_draw.elapsed().as_millis() >= 100 || frac >= 1.0 {
                    last_draw = Instant::now();
                    b.set_position((frac * 1000.0) as u64);
                    b.set_message(format!(
                        "t = {:.4e}/{:.4e} s, step {}, dt {:.2e} s, {:.3e} particle-steps/s",
                        t,
                        end,
                        self.steps(),
                        self.last_dt,
                        rate
                    ));
                }
            } else if progress {
                let decile = (frac * 10.0).floor() as i64;
                if decile > last_line {
                    last_line = decile;
                    eprintln!(
                        "{:>3.0}%  t = {:.4e} s, step {}, {:.3e} particle-steps/s, elapsed {:.1} s",
                        frac * 100.0,
                        t,
                        self.steps(),
                        rate,
                        el
                    );
                }
            }
        };
        if let Some(b) = &bar {
            b.finish_and_clear();
        }
        result?;
        self.write_due(true)?;
        if self.boundary.is_some() {
            self.inside_max = self.inside_max.max(self.particles_inside_walls());
        }
        self.draw_probes()?;
        let wall = start.elapsed().as_secs_f64();
        let mut summary = self.summary(wall, self.steps() - steps0);
        summary.interrupted = interrupted;
        Ok(summary)
    }

    /// Stops [`Simulation::run`] after the step in progress once `flag` is set (the binary
    /// sets it on SIGINT): the run then writes a checkpoint (with outputs on), the state
    /// reached (series row, frame, tables) and returns its summary, marked interrupted.
    pub fn stop_on(&mut self, flag: Arc<AtomicBool>) {
        self.stop = Some(flag);
    }

    /// Writes a checkpoint when the step just taken reached the next multiple of
    /// `output.checkpoint` (checkpoints do not cut steps).
    fn checkpoint_if_due(&mut self) -> Result<(), RunError> {
        let Some(dt) = self.output.checkpoint else {
            return Ok(());
        };
        if self.writers.is_none() {
            return Ok(());
        }
        let t = self.fluid.time();
        if t >= (self.next_checkpoint as f64 - OUTPUT_EPS) * dt {
            while self.next_checkpoint as f64 * dt <= t * (1.0 + OUTPUT_EPS) + OUTPUT_EPS * dt {
                self.next_checkpoint += 1;
            }
            self.checkpoint()?;
        }
        Ok(())
    }

    fn summary(&self, wall_s: f64, steps: u64) -> RunSummary {
        let d0 = self.initial;
        let d = self.fluid.diagnostics();
        let g = self.fluid.config().gravity;
        let t = self.fluid.time();
        let scale = d0.kinetic + d0.potential.abs() + d0.internal.abs();
        RunSummary {
            time: t,
            wall_s,
            steps,
            particles: d.particles,
            particle_steps_per_s: d.particles as f64 * steps as f64 / wall_s.max(1e-9),
            peak_memory: marea_case::memory::peak_resident_bytes(),
            mass_rel_drift: (d.mass - d0.mass) / d0.mass,
            momentum_drift: [
                d.momentum[0] - d0.momentum[0] - d0.mass * g.x * t + self.solid_impulse[0],
                d.momentum[1] - d0.momentum[1] - d0.mass * g.y * t + self.solid_impulse[1],
            ],
            angular_momentum_drift: d.angular_momentum - d0.angular_momentum,
            energy_rel_drift: if scale > 0.0 {
                (d.total_with_internal() - d0.total_with_internal()) / scale
            } else {
                0.0
            },
            initial: d0,
            last: d,
            loads: self
                .walls()
                .map(|w| {
                    w.solids()
                        .iter()
                        .map(|s| s.name.clone())
                        .zip(self.fluid.solid_loads().iter().copied())
                        .collect()
                })
                .unwrap_or_default(),
            inside_walls_max: self.walls().map(|_| self.inside_max),
            energy: self.last_energy.clone().map(|r| (r, self.residual_max)),
            system: self.last_system.map(|b| (b, self.system_residual_max)),
            solid_names: solid_names(self.walls()),
            bodies: self
                .bodies()
                .iter()
                .map(|b| (b.name.clone(), b.start, b.state))
                .collect(),
            interrupted: None,
        }
    }
}

fn solid_names(walls: Option<&Walls>) -> Vec<String> {
    walls
        .map(|w| w.solids().iter().map(|s| s.name.clone()).collect())
        .unwrap_or_default()
}

impl RunSummary {
    /// The summary's figures as `(name, value)` pairs, units in the names: what
    /// `summary.json` holds and a sweep's table gathers. Absent figures (no energy output, no
    /// solids) are left out.
    pub fn metrics(&self) -> Vec<(String, f64)> {
        let mut m: Vec<(String, f64)> = vec![
            ("t_s".into(), self.time),
            ("wall_s".into(), self.wall_s),
            ("steps".into(), self.steps as f64),
            ("particles".into(), self.particles as f64),
            ("particle_steps_per_s".into(), self.particle_steps_per_s),
            ("mass_rel_drift".into(), self.mass_rel_drift),
            ("momentum_drift_x".into(), self.momentum_drift[0]),
            ("momentum_drift_y".into(), self.momentum_drift[1]),
            ("angular_momentum_drift".into(), self.angular_momentum_drift),
            ("energy_rel_drift".into(), self.energy_rel_drift),
            ("E_K_J_per_m".into(), self.last.kinetic),
            ("max_speed_m_per_s".into(), self.last.max_speed),
            ("rho_min".into(), self.last.rho_range[0]),
            ("rho_max".into(), self.last.rho_range[1]),
        ];
        if let Some(b) = self.peak_memory {
            m.push(("peak_memory_B".into(), b));
        }
        if let Some(k) = self.inside_walls_max {
            m.push(("particles_in_walls_max".into(), k as f64));
        }
        if let Some((r, worst)) = &self.energy {
            m.push(("energy_residual_rel".into(), r.relative_residual()));
            m.push(("energy_residual_rel_max".into(), *worst));
            m.push(("W_viscous_J_per_m".into(), r.integrals.viscous));
            m.push(("W_delta_J_per_m".into(), r.integrals.delta));
        }
        if let Some((b, worst)) = &self.system {
            m.push(("system_residual_rel_max".into(), *worst));
            m.push(("W_interface_J_per_m".into(), b.interface));
        }
        for (name, l) in &self.loads {
            let f = l.force();
            m.push((format!("{name}_fx_N_per_m"), f[0]));
            m.push((format!("{name}_fy_N_per_m"), f[1]));
        }
        m.push((
            "interrupted".into(),
            f64::from(u8::from(self.interrupted.is_some())),
        ));
        m
    }

    /// Writes [`RunSummary::metrics`] as a JSON object to `path` (`summary.json` of a run).
    pub fn write_json(&self, path: &Path) -> std::io::Result<()> {
        let map: serde_json::Map<String, serde_json::Value> = self
            .metrics()
            .into_iter()
            .map(|(k, v)| {
                let v = serde_json::Number::from_f64(v)
                    .map(serde_json::Value::Number)
                    .unwrap_or(serde_json::Value::Null);
                (k, v)
            })
            .collect();
        let text = serde_json::to_string_pretty(&serde_json::Value::Object(map))
            .map_err(std::io::Error::other)?;
        std::fs::write(path, text + "\n")
    }
}

impl std::fmt::Display for RunSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let d0 = &self.initial;
        let d = &self.last;
        writeln!(f, "summary")?;
        writeln!(
            f,
            "  wall time            {:.3} s for {} steps of {} particles ({:.3e} particle-steps/s)",
            self.wall_s, self.steps, self.particles, self.particle_steps_per_s
        )?;
        if let Some(b) = self.peak_memory {
            writeln!(
                f,
                "  peak memory          {}",
                marea_case::memory::bytes_text(b)
            )?;
        }
        writeln!(
            f,
            "  mass                 {:.6e} kg/m, relative drift {:.2e}",
            d.mass, self.mass_rel_drift
        )?;
        writeln!(
            f,
            "  momentum drift       ({:.2e}, {:.2e}) kg/s per m (net of gravity and the solids' loads; of Σm|u|-scale {:.2e})",
            self.momentum_drift[0],
            self.momentum_drift[1],
            d0.mass * d0.max_speed.max(d.max_speed)
        )?;
        writeln!(
            f,
            "  angular momentum     {:.6e} → {:.6e} kg m²/s per m",
            d0.angular_momentum, d.angular_momentum
        )?;
        writeln!(
            f,
            "  energy (J/m)         E_K {:.6e} → {:.6e}, E_P {:.6e} → {:.6e}, E_C {:.6e} → {:.6e}",
            d0.kinetic, d.kinetic, d0.potential, d.potential, d0.compressible, d.compressible
        )?;
        writeln!(
            f,
            "  E_K + E_P + Σme      relative drift {:.2e} (conserved up to time-integration error when δ = 0)",
            self.energy_rel_drift
        )?;
        write!(
            f,
            "  density              [{:.6e}, {:.6e}] kg/m³, max speed {:.4e} m/s",
            d.rho_range[0], d.rho_range[1], d.max_speed
        )?;
        for (name, l) in &self.loads {
            let fo = l.force();
            write!(
                f,
                "\n  load on {name:<12} F = ({:.4e}, {:.4e}) N/m (pressure ({:.4e}, {:.4e}), viscous ({:.4e}, {:.4e})), torque {:.4e} N·m/m",
                fo[0],
                fo[1],
                l.pressure[0],
                l.pressure[1],
                l.viscous[0],
                l.viscous[1],
                l.torque()
            )?;
        }
        if let Some(k) = self.inside_walls_max {
            write!(f, "\n  particles in walls    {k} at most (must be 0)")?;
        }
        for (name, s0, s) in &self.bodies {
            write!(
                f,
                "\n  body {name:<12}     G ({:.6e}, {:.6e}) → ({:.6e}, {:.6e}) m, θ {:.4e} → {:.4e} rad, v_G ({:.3e}, {:.3e}) m/s, ω {:.3e} rad/s",
                s0.position[0],
                s0.position[1],
                s.position[0],
                s.position[1],
                s0.angle,
                s.angle,
                s.velocity[0],
                s.velocity[1],
                s.omega
            )?;
        }
        if let Some((r, worst)) = &self.energy {
            let w = &r.integrals;
            write!(
                f,
                "\n  energy budget (J/m)  ΔE_K {:.4e}, ΔE_P {:.4e}, ΔE_C {:.4e} = ∫P_V {:.4e} + ∫P_δ {:.4e} + ∫P_ghost,p {:.4e} + ∫P_ghost,v {:.4e} + contact {:.4e} + shifting {:.4e} + residual {:.3e}",
                r.kinetic - d0.kinetic,
                r.potential - d0.potential,
                r.compressible - d0.compressible,
                w.viscous,
                w.delta,
                w.ghost_pressure,
                w.ghost_viscous,
                r.contact,
                r.shifting,
                r.residual
            )?;
            write!(
                f,
                "\n  energy residual      {:.2e} of {:.4e} J/m at the end, {:.2e} at most (gate < 1e-3)",
                r.relative_residual(),
                r.scale,
                worst
            )?;
            for (name, g) in self.solid_names.iter().zip(&r.ghost_integrals) {
                write!(
                    f,
                    "\n  work on fluid by {name:<8} pressure {:.4e} J/m, viscous {:.4e} J/m",
                    g[0], g[1]
                )?;
            }
            if let Some((b, worst)) = &self.system {
                write!(
                    f,
                    "\n  fluid + bodies       ΔE_bodies {:.4e} J/m, other work on bodies {:.4e} J/m, interface (ghost work + fluid work on bodies) {:.4e} J/m; residual {:.2e} of {:.4e} J/m at the end, {:.2e} at most (gate < 1e-3)",
                    b.bodies_energy,
                    b.bodies_other_work,
                    b.interface,
                    b.relative_residual(),
                    b.scale,
                    worst
                )?;
            }
        }
        if let Some(p) = &self.interrupted {
            if p.as_os_str().is_empty() {
                write!(
                    f,
                    "
  interrupted          at t = {:.6e} s (no outputs: no checkpoint)",
                    self.time
                )?;
            } else {
                let dir = p.parent().unwrap_or(Path::new("."));
                write!(
                    f,
                    "
  interrupted          at t = {:.6e} s; checkpoint {}: continue with `marea resume {}`",
                    self.time,
                    p.display(),
                    dir.display()
                )?;
            }
        }
        Ok(())
    }
}
