//! The fluid system and its time stepping (RK4 with the adaptive time step of SPEC §3).

use crate::config::FluidConfig;
use crate::diagnostics::Diagnostics;
use crate::energy::{EnergyAccount, Powers};
use crate::ghosts::{GhostBoundary, GhostPairs, GhostParticle, GhostScratch, SolidLoad, StageView};
use crate::open::ParticleExchange;
use crate::rhs::{self, RhsConstants, StageParticle};
use crate::shifting::ShiftGhosts;
use crate::state::Particles;
use marea_kernels::{Kernel, with_kernel};
use marea_neighbours::{CellGrid, GridError, NeighbourList, Periodicity};
use marea_time::{StageWeights, Staged, Tableau};
use rayon::prelude::*;

/// Errors of the fluid crate. Messages name the quantity, its value and what to change.
#[derive(Debug, thiserror::Error)]
pub enum FluidError {
    /// A parameter of [`FluidConfig`] is out of its physical or numerical range.
    #[error("fluid parameter `{field}` = {value} is invalid: {fix}")]
    BadParameter {
        /// Name of the parameter.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What to do about it.
        fix: &'static str,
    },
    /// The particle arrays differ in length or the set is empty.
    #[error("the particle set is inconsistent or empty ({0} particles)")]
    BadParticles(usize),
    /// The neighbour grid could not be built.
    #[error("neighbour search at step {step}, t = {time:.6e} s: {source}")]
    Grid {
        /// Step number (steps completed before this one).
        step: u64,
        /// Physical time (s).
        time: f64,
        /// What the grid reported.
        source: GridError,
    },
    /// A field became non-finite or the density left the weakly-compressible range.
    #[error(
        "unstable at step {step}, t = {time:.6e} s: particle {id} at ({x:.6e}, {y:.6e}) m has \
         {field} = {value:.6e}; {fix}"
    )]
    Unstable {
        /// Stable id of the particle.
        id: u32,
        /// Its position (m) at the last good state.
        x: f64,
        /// Its position (m) at the last good state.
        y: f64,
        /// The offending field.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// Step that failed (steps completed before it).
        step: u64,
        /// Time at the start of the failed step (s).
        time: f64,
        /// What was exceeded and the advice.
        fix: String,
    },
    /// A particle moved farther within a step than the neighbour list's skin allows (its
    /// predicted displacement was exceeded): the step is abandoned, the fluid keeps its
    /// state, and [`Fluid::step_with`] (or the caller's driver) takes it again with larger
    /// skins (see [`FluidError::is_retry`]). Reported only if that keeps failing.
    #[error(
        "at step {step}, t = {time:.6e} s a particle moved by {moved:.3e} m within the step, \
         beyond its neighbour-list skin of {skin:.3e} m, even with the skins enlarged \
         {margin}×: reduce the CFL number"
    )]
    SkinExceeded {
        /// Step that failed (steps completed before it).
        step: u64,
        /// Time at the start of the failed step (s).
        time: f64,
        /// The largest displacement beyond its skin (m).
        moved: f64,
        /// That particle's skin (m).
        skin: f64,
        /// The factor the skins had been enlarged by.
        margin: f64,
    },
    /// A particle left the domain box of the scene.
    #[error(
        "particle {id} left the domain at step {step}, t = {time:.6e} s: at ({x:.6e}, {y:.6e}) m, \
         outside [{lo:?}, {hi:?}]; enlarge the domain or check the initial velocity"
    )]
    LeftDomain {
        /// Stable id.
        id: u32,
        /// Position x (m).
        x: f64,
        /// Position y (m).
        y: f64,
        /// Lower corner of the domain (m).
        lo: [f64; 2],
        /// Upper corner of the domain (m).
        hi: [f64; 2],
        /// Step completed.
        step: u64,
        /// Time (s).
        time: f64,
    },
}

impl FluidError {
    /// Whether the step can simply be taken again from the same state: a particle moved
    /// beyond its skin, and the fluid has enlarged the skins of the next attempt. Drivers of
    /// the stage loop retry a step on this error (a few times, see [`MAX_ATTEMPTS`]).
    pub fn is_retry(&self) -> bool {
        matches!(self, FluidError::SkinExceeded { .. })
    }
}

/// Attempts of one step by [`Fluid::step_with`] (and the runner's coupled driver) before a
/// [`FluidError::SkinExceeded`] is reported: each retry enlarges the skins 4×.
pub const MAX_ATTEMPTS: usize = 3;

/// A step about to be taken ([`Fluid::plan_step`]): its length, what limited it, and the
/// speed that sets the neighbour lists' skin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepPlan {
    /// Time step (s).
    pub dt: f64,
    /// Which limit set it: 0 acoustic, 1 viscous, 2 body force, 3 the caller's cap.
    pub limit: usize,
    /// Start time (s).
    pub t0: f64,
    u_max: f64,
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// Time step taken (s).
    pub dt: f64,
    /// Which limit set it: 0 acoustic, 1 viscous, 2 body force, 3 the caller's cap.
    pub limit: usize,
    /// Time after the step (s).
    pub time: f64,
}

#[derive(Clone, Debug, Default)]
struct Fields {
    x: Vec<f64>,
    y: Vec<f64>,
    u: Vec<f64>,
    v: Vec<f64>,
    rho: Vec<f64>,
    e: Vec<f64>,
}

impl Fields {
    fn resize(&mut self, n: usize) {
        for a in [
            &mut self.x,
            &mut self.y,
            &mut self.u,
            &mut self.v,
            &mut self.rho,
            &mut self.e,
        ] {
            a.resize(n, 0.0);
        }
    }
}

/// A δ-SPH fluid: particles, parameters, neighbour grid and all scratch memory of a step.
///
/// One call of [`Fluid::step`] builds the cell grid once, reorders the particles by cell, and
/// advances them by one RK4 step (four right-hand-side evaluations on the same grid). After the
/// first step no memory is allocated.
///
/// ```
/// use marea_fluid::{Fluid, FluidConfig, Particles};
/// let dx = 0.1;
/// let mut p = Particles::default();
/// for i in 0..10 { for j in 0..10 { p.push(i as f64 * dx, j as f64 * dx, 0.0, 0.0, 1000.0, dx * dx); } }
/// let mut f = Fluid::new(FluidConfig::new(dx, 1000.0, 10.0), p).unwrap();
/// let r = f.step(f64::INFINITY).unwrap();
/// assert!(r.dt > 0.0 && f.time() == r.dt);
/// ```
#[derive(Clone, Debug)]
pub struct Fluid {
    cfg: FluidConfig,
    p: Particles,
    /// The stage fields as the pair loops read them (array of 64-byte records).
    pack: Vec<StageParticle>,
    acc: Fields,
    rates: rhs::Rates,
    grid: CellGrid,
    list: NeighbourList,
    buf_u: Vec<u32>,
    /// Each particle's skin in the neighbour list of the step (m, sorted order): a bound of
    /// its displacement over the step, checked at every stage.
    skin: Vec<f32>,
    /// Factor on the predicted skins, raised when a step had to be retried (a particle moved
    /// beyond its skin) and relaxed back towards 1 after each step.
    skin_margin: f64,
    /// Smallest skin of a retried step (m): 4× the largest displacement seen in the failed
    /// attempt (a scene at rest predicts no displacement at all); 0 otherwise.
    skin_floor: f64,
    time: f64,
    steps: u64,
    a_max: f64,
    /// Length of the step in progress (s), set by `prepare`.
    step_dt: f64,
    domain: Option<([f64; 2], [f64; 2])>,
    /// Ghost particles of the solids, when a boundary is passed to [`Fluid::step_with`].
    gs: GhostScratch,
    /// Energy account (SPEC §7), only when asked for with [`Fluid::enable_energy`].
    energy: Option<Box<EnergyState>>,
    /// First-pass moments of the particle shifting (scratch, sized once).
    shift_m: Vec<crate::shifting::ShiftMoments>,
    /// Identity of the next particle created by an open boundary ([`Fluid::exchange`]).
    next_id: u32,
}

/// Everything a [`Fluid`] carries from one step to the next beyond its configuration: the
/// particles (in their current order), the clock, the neighbour-list skin state and the
/// energy account. [`Fluid::restore`] of a [`Fluid::snapshot`] into a fluid built from the
/// same configuration continues bit for bit as the original would have (the scratch arrays
/// are rebuilt at every step from these).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FluidSnapshot {
    /// The particles, in the order of the last step.
    pub particles: Particles,
    /// Time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Largest acceleration of the last step (m/s²), for the next step's skins.
    pub a_max: f64,
    /// Factor on the predicted skins.
    pub skin_margin: f64,
    /// Smallest skin after a retried step (m).
    pub skin_floor: f64,
    /// The energy account and the powers of the last step, when open.
    pub energy: Option<(EnergyAccount, Powers)>,
    /// Identity of the next particle an open boundary creates (0 in snapshots written before
    /// open boundaries existed: then one more than the largest identity).
    #[serde(default)]
    pub next_id: u32,
}

/// The energy account and the RK-weighted powers of the step in progress.
#[derive(Clone, Debug, Default)]
struct EnergyState {
    account: EnergyAccount,
    step: Powers,
}

fn check_param(
    field: &'static str,
    value: f64,
    ok: bool,
    fix: &'static str,
) -> Result<(), FluidError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(FluidError::BadParameter { field, value, fix })
    }
}

/// Bytes per particle of the state and scratch arrays, the neighbour list excluded.
/// Particles: 7 f64 + 1 u32; stage record: 8 f64; accumulator: 6 f64 (also the permutation
/// and shift scratch); rates: 4 f64 (also the gradient scratch); id permutation buffer: u32;
/// grid: 3 u32; the list skin: f32; with shifting, its moments (one `ShiftMoments` each).
fn fixed_bytes_per_particle(shifting: bool) -> usize {
    let f64s = 7 + 8 + 6 + 4;
    let u32s = 1 + 1 + 3 + 1;
    let shift = if shifting {
        std::mem::size_of::<crate::shifting::ShiftMoments>()
    } else {
        0
    };
    f64s * 8 + u32s * 4 + shift
}

/// Neighbour-list entries expected per fluid particle in the bulk, for a kernel of support
/// κh at h/Δx = `h_over_dx`: the lattice nodes within the support, π (κh/Δx)² (the skin
/// adds about as many as the lattice's discreteness removes: 49.7 listed for 50.0 at
/// h/Δx = 1.33, Gaussian, κ = 3).
pub fn expected_neighbours(kernel: marea_kernels::KernelKind, h_over_dx: f64) -> f64 {
    let r = kernel.support_over_h() * h_over_dx;
    std::f64::consts::PI * r * r
}

/// Bytes per fluid particle that a stepping [`Fluid`] holds (the count of
/// [`Fluid::bytes_per_particle`], with [`expected_neighbours`] list entries of 4 B), for a
/// memory estimate before the particles exist; `shifting`: particle shifting is on.
pub fn bytes_per_particle_estimate(
    kernel: marea_kernels::KernelKind,
    h_over_dx: f64,
    shifting: bool,
) -> f64 {
    fixed_bytes_per_particle(shifting) as f64 + 4.0 * (expected_neighbours(kernel, h_over_dx) + 1.0)
}

impl Fluid {
    /// A fluid from its parameters and initial particles. Periodic coordinates are wrapped
    /// into their interval.
    pub fn new(cfg: FluidConfig, mut p: Particles) -> Result<Self, FluidError> {
        check_param("h", cfg.h, cfg.h > 0.0, "give a positive smoothing length")?;
        check_param(
            "dx",
            cfg.dx,
            cfg.dx > 0.0,
            "give a positive particle spacing",
        )?;
        check_param(
            "rho0",
            cfg.rho0,
            cfg.rho0 > 0.0,
            "give a positive reference density",
        )?;
        check_param("c0", cfg.c0, cfg.c0 > 0.0, "give a positive sound speed")?;
        check_param("nu", cfg.nu, cfg.nu >= 0.0, "viscosity must be ≥ 0")?;
        check_param(
            "delta",
            cfg.delta,
            cfg.delta >= 0.0,
            "δ must be ≥ 0 (0.1 is usual)",
        )?;
        check_param(
            "cfl",
            cfg.cfl,
            cfg.cfl > 0.0,
            "CFL must be > 0 (≤ 1.5 for RK4)",
        )?;
        check_param(
            "max_density_deviation",
            cfg.max_density_deviation,
            cfg.max_density_deviation > 0.0,
            "give a positive fraction, e.g. 0.1",
        )?;
        if p.is_empty() || !p.is_consistent() {
            return Err(FluidError::BadParticles(p.len()));
        }
        let per = cfg.periodic;
        p.x.iter_mut()
            .for_each(|v| *v = Periodicity::wrap(per.x, *v));
        p.y.iter_mut()
            .for_each(|v| *v = Periodicity::wrap(per.y, *v));
        let n = p.len();
        let next_id = p.id.iter().max().map_or(0, |&m| m + 1);
        let mut f = Self {
            next_id,
            grid: CellGrid::new(per),
            list: NeighbourList::new(),
            cfg,
            p,
            pack: vec![StageParticle::default(); n],
            acc: Fields::default(),
            rates: rhs::Rates::default(),
            buf_u: vec![0; n],
            skin: vec![0.0; n],
            skin_margin: 1.0,
            skin_floor: 0.0,
            time: 0.0,
            steps: 0,
            a_max: 0.0,
            step_dt: 0.0,
            domain: None,
            gs: GhostScratch::default(),
            energy: None,
            shift_m: Vec::new(),
        };
        f.acc.resize(n);
        f.rates.resize(n, false);
        Ok(f)
    }

    /// Restricts the particles to the box `[lo, hi]` (m): leaving it stops the run with
    /// [`FluidError::LeftDomain`]. Periodic directions are not checked.
    pub fn set_domain(&mut self, lo: [f64; 2], hi: [f64; 2]) {
        self.domain = Some((lo, hi));
    }

    /// Opens the energy account (SPEC §7) at the current state: from now on every
    /// right-hand-side evaluation also computes its powers (in the same passes) and each
    /// step integrates them with the RK weights. Costs one f64 triple per particle of memory
    /// and the power sums; without it nothing of this is computed. Calling it again restarts
    /// the account.
    pub fn enable_energy(&mut self) {
        let d = self.diagnostics();
        self.rates.resize(self.p.len(), true);
        self.energy = Some(Box::new(EnergyState {
            account: EnergyAccount {
                start_time: self.time,
                start: [d.kinetic, d.potential, d.compressible],
                ghost_integrals: vec![[0.0; 2]; self.gs.stage_loads.len()],
                ..Default::default()
            },
            step: Powers::default(),
        }));
    }

    /// The state that carries over between steps ([`FluidSnapshot`]), for a checkpoint.
    pub fn snapshot(&self) -> FluidSnapshot {
        FluidSnapshot {
            particles: self.p.clone(),
            time: self.time,
            steps: self.steps,
            a_max: self.a_max,
            skin_margin: self.skin_margin,
            skin_floor: self.skin_floor,
            energy: self.energy.as_deref().map(|e| (e.account.clone(), e.step)),
            next_id: self.next_id,
        }
    }

    /// Puts the state of `s` into this fluid, which must have been built from the same
    /// configuration (a checkpoint's scene), and have its energy account open exactly when
    /// `s` has one. The number of particles may differ (open boundaries); the scratch arrays
    /// follow it.
    pub fn restore(&mut self, s: FluidSnapshot) -> Result<(), FluidError> {
        if s.particles.is_empty() || !s.particles.is_consistent() {
            return Err(FluidError::BadParticles(s.particles.len()));
        }
        if s.energy.is_some() != self.energy.is_some() {
            return Err(FluidError::BadParameter {
                field: "energy",
                value: f64::from(u8::from(s.energy.is_some())),
                fix: "restore into a fluid whose energy account is open exactly when the \
                      snapshot's is",
            });
        }
        self.p = s.particles;
        self.time = s.time;
        self.steps = s.steps;
        self.a_max = s.a_max;
        self.skin_margin = s.skin_margin;
        self.skin_floor = s.skin_floor;
        self.next_id = if s.next_id > 0 {
            s.next_id
        } else {
            self.p.id.iter().max().map_or(0, |&m| m + 1)
        };
        if let (Some(e), Some((account, step))) = (self.energy.as_deref_mut(), s.energy) {
            e.account = account;
            e.step = step;
        }
        self.resize_scratch();
        Ok(())
    }

    /// Sizes the per-particle scratch arrays to the current number of particles (no
    /// allocation unless it exceeds every earlier count).
    fn resize_scratch(&mut self) {
        let n = self.p.len();
        self.pack.resize(n, StageParticle::default());
        self.acc.resize(n);
        self.rates.resize(n, self.energy.is_some());
        self.buf_u.resize(n, 0);
    }

    /// Open boundaries, between steps (SPEC §4; thesis §4.3.2): `x` removes the particles
    /// that left through an outflow section and appends those that entered through an inflow
    /// one ([`ParticleExchange`]), after the step just taken (of the length of the last
    /// step). With an energy account the energy they carry across is booked:
    /// `open_flux += (E_K + E_P + E_C)_after − (E_K + E_P + E_C)_before` (every other term of
    /// the balance is unchanged by the exchange). Returns the number of particles removed
    /// plus added; an error if the fluid becomes empty or inconsistent.
    pub fn exchange(&mut self, x: &mut (dyn ParticleExchange + '_)) -> Result<usize, FluidError> {
        let energy_sum = |f: &Self| {
            let d = f.diagnostics();
            d.kinetic + d.potential + d.compressible
        };
        let before = self.energy.is_some().then(|| energy_sum(self));
        let changed = x.exchange(self.time, self.step_dt, &mut self.p, &mut self.next_id);
        if self.p.is_empty() || !self.p.is_consistent() {
            return Err(FluidError::BadParticles(self.p.len()));
        }
        if changed > 0 {
            self.resize_scratch();
            if let Some(b) = before {
                let after = energy_sum(self);
                if let Some(e) = self.energy.as_deref_mut() {
                    e.account.open_flux += after - b;
                }
            }
        }
        Ok(changed)
    }

    /// The energy account, if [`Fluid::enable_energy`] was called.
    pub fn energy(&self) -> Option<&EnergyAccount> {
        self.energy.as_deref().map(|e| &e.account)
    }

    /// `(E_K, E_P, E_C)` of the current state with E_P continuous across periodic wraps
    /// (see [`EnergyAccount::potential`]), and the account's residual (J/m); `None` without
    /// an energy account.
    pub fn energy_residual(&self) -> Option<([f64; 3], f64)> {
        let a = self.energy()?;
        let d = self.diagnostics();
        let now = [d.kinetic, d.potential, d.compressible];
        Some((
            [d.kinetic, a.potential(d.potential), d.compressible],
            a.residual(now),
        ))
    }

    /// The parameters.
    pub fn config(&self) -> &FluidConfig {
        &self.cfg
    }

    /// The particles (cell-sorted order; see [`Particles::id`]).
    pub fn particles(&self) -> &Particles {
        &self.p
    }

    /// Physical time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Largest particle speed (m/s).
    pub fn max_speed(&self) -> f64 {
        (self.p.u.par_iter(), self.p.v.par_iter())
            .into_par_iter()
            .map(|(u, v)| u * u + v * v)
            .reduce(|| 0.0, f64::max)
            .sqrt()
    }

    /// The time step the next step would take without a cap (s), and which limit sets it
    /// (0 acoustic, 1 viscous, 2 body force).
    pub fn time_step(&self) -> (f64, usize) {
        self.time_step_for(self.max_speed())
    }

    fn time_step_for(&self, u_max: f64) -> (f64, usize) {
        let l = self.cfg.time_step_limits(u_max);
        let mut k = 0;
        for i in 1..3 {
            if l[i] < l[k] {
                k = i;
            }
        }
        (l[k], k)
    }

    /// Conserved and energy quantities of the current state (sequential sums: the same
    /// result whatever the thread count).
    pub fn diagnostics(&self) -> Diagnostics {
        Diagnostics::of(&self.p, &self.cfg)
    }

    fn constants(&self) -> RhsConstants {
        let c = &self.cfg;
        let s = c.support();
        RhsConstants {
            rho0: c.rho0,
            c02: c.c0 * c.c0,
            pb: c.background_pressure,
            mu: c.rho0 * c.nu,
            delta_hc0: c.delta * c.h * c.c0,
            g: [c.gravity.x, c.gravity.y],
            support2: s * s,
            eps2: (0.01 * c.h).powi(2),
            visc_a: match c.viscous_term {
                crate::ViscousTerm::MonaghanGingold => 8.0,
                crate::ViscousTerm::CentralSmooth => 0.0,
            },
            visc_b: match c.viscous_term {
                crate::ViscousTerm::MonaghanGingold => 0.0,
                crate::ViscousTerm::CentralSmooth => {
                    crate::rhs::central_smooth_k(c.kernel) / (c.h * c.h)
                }
            },
        }
    }

    /// Builds the neighbour grid for a step of length `dt` at largest speed `u_max` and
    /// reorders the particles by cell.
    fn prepare<'b>(
        &mut self,
        dt: f64,
        u_max: f64,
        boundary: Option<&mut (dyn GhostBoundary + 'b)>,
    ) -> Result<(), FluidError> {
        self.step_dt = dt;
        // Skins (module `marea_neighbours::NeighbourList::build_skinned`): particle i lists j
        // when r_ij < support + s_i + s_j, with s_i a bound of i's displacement over the step,
        // |u_i| dt + a dt² (the stage velocities differ from u_i by at most a dt), with
        // margins: 1.1 on the speed, 2 a_max dt² (a_max: the largest acceleration of the last
        // step), and the retry factor. The stages check every displacement against its skin
        // (`stage_update`, `commit`); a step that exceeds one is taken again with 4× skins.
        // A ghost (or mirror node) moves by at most u_ghost dt (margin 2: a body's speed can
        // change within the step).
        let support = self.cfg.support();
        let u_ghost = boundary
            .as_ref()
            .map_or(0.0, |b| b.max_speed(self.time, dt));
        // No acceleration is known before the first step: a skin of 2.5 % of the support for
        // every particle then (a scene starting at rest under a pressure gradient moves by
        // a dt²/2).
        let floor = if self.steps == 0 {
            0.025 * support
        } else {
            1e-6 * support
        }
        .max(self.skin_floor);
        let m = self.skin_margin;
        let accel = 2.0 * self.a_max * dt * dt;
        let skin_of = move |u: f64| m * (1.1 * u * dt + accel) + floor;
        let s_max = skin_of(u_max);
        let s_ghost = 2.0 * m * u_ghost * dt + floor;
        let min_cell = support + (2.0 * s_max).max(s_max + s_ghost);
        self.grid
            .build(&self.p.x, &self.p.y, min_cell)
            .map_err(|source| FluidError::Grid {
                step: self.steps,
                time: self.time,
                source,
            })?;
        let order = self.grid.order();
        // The accumulator is free between steps: it serves as the permutation buffer.
        let buf = &mut self.acc.x;
        for a in [
            &mut self.p.x,
            &mut self.p.y,
            &mut self.p.u,
            &mut self.p.v,
            &mut self.p.rho,
            &mut self.p.e,
            &mut self.p.m,
        ] {
            buf.par_iter_mut()
                .zip(order.par_iter())
                .for_each(|(b, &k)| *b = a[k as usize]);
            std::mem::swap(a, buf);
        }
        self.buf_u
            .par_iter_mut()
            .zip(order.par_iter())
            .for_each(|(b, &k)| *b = self.p.id[k as usize]);
        std::mem::swap(&mut self.p.id, &mut self.buf_u);
        self.skin.resize(self.p.len(), 0.0);
        let (u, v) = (&self.p.u, &self.p.v);
        self.skin
            .par_iter_mut()
            .enumerate()
            // (min: a non-finite velocity, which the step then reports, takes the largest.)
            .for_each(|(i, s)| *s = skin_of(u[i].hypot(v[i])).min(s_max) as f32);
        self.list
            .build_skinned(&self.grid, &self.p.x, &self.p.y, support, &self.skin);
        self.gs.active = boundary.is_some();
        if let Some(b) = boundary {
            self.prepare_ghosts(b, support + s_max + s_ghost)?;
        }
        Ok(())
    }

    /// Places the ghosts at the step's start and builds the fluid→ghost and node→fluid lists
    /// within `min_cell` (support + the largest fluid skin + the ghosts' skin).
    fn prepare_ghosts(
        &mut self,
        b: &mut dyn GhostBoundary,
        min_cell: f64,
    ) -> Result<(), FluidError> {
        let ng = b.ghost_count();
        let gs = &mut self.gs;
        // Solids that do not move keep their ghosts, and the ghost grid, from one step to the
        // next: it is rebuilt only when the step's cell size outgrows it (cells 10 % larger
        // than asked, so that small changes of the skin do not rebuild it).
        let fixed = !b.moving();
        let cached = fixed
            && gs.ghosts.len() == ng
            && gs
                .grid
                .as_ref()
                .is_some_and(|g| g.cell_size().iter().all(|&c| c >= min_cell));
        if !cached {
            gs.ghosts.resize(ng, GhostParticle::default());
            gs.node_x.resize(ng, 0.0);
            gs.node_y.resize(ng, 0.0);
            b.place(self.time, &mut gs.ghosts, &mut gs.node_x, &mut gs.node_y);
            gs.ux.clear();
            gs.uy.clear();
            gs.ux.extend(gs.ghosts.iter().map(|g| g.x));
            gs.uy.extend(gs.ghosts.iter().map(|g| g.y));
            let grid = gs
                .grid
                .get_or_insert_with(|| CellGrid::new(self.cfg.periodic));
            let cell = if fixed { 1.1 * min_cell } else { min_cell };
            grid.build(&gs.ux, &gs.uy, cell)
                .map_err(|source| FluidError::Grid {
                    step: self.steps,
                    time: self.time,
                    source,
                })?;
            let order = grid.order();
            gs.sx.clear();
            gs.sy.clear();
            gs.sx.extend(order.iter().map(|&k| gs.ux[k as usize]));
            gs.sy.extend(order.iter().map(|&k| gs.uy[k as usize]));
        }
        let grid = gs.grid.as_ref().expect("built above or cached");
        let order = grid.order();
        gs.fluid_to_ghost.build_cross(
            grid,
            &gs.sx,
            &gs.sy,
            Some(order),
            &self.p.x,
            &self.p.y,
            min_cell,
        );
        gs.node_to_fluid.build_cross(
            &self.grid, &self.p.x, &self.p.y, None, &gs.node_x, &gs.node_y, min_cell,
        );
        gs.centres.resize(b.solid_count(), [0.0; 2]);
        Ok(())
    }

    /// Evaluates the right-hand side into `self.rates`: on the particle state itself
    /// (`from_stage = false`, the first RK stage) or on the stage held in `self.pack`. With a
    /// boundary: places the ghosts (moving solids, later stages), computes their fields from
    /// this stage, includes them in the sums and computes the solids' loads of the stage.
    fn eval<'b>(
        &mut self,
        from_stage: bool,
        boundary: Option<&mut (dyn GhostBoundary + 'b)>,
        stage: usize,
        t_stage: f64,
    ) -> Result<(), FluidError> {
        with_kernel!(self.cfg.kernel, self.cfg.h, |k| self
            .eval_with(k, from_stage, boundary, stage, t_stage))
    }

    fn eval_with<'b, K: Kernel>(
        &mut self,
        k: &K,
        from_stage: bool,
        boundary: Option<&mut (dyn GhostBoundary + 'b)>,
        stage: usize,
        t_stage: f64,
    ) -> Result<(), FluidError> {
        let c = self.constants();
        if !from_stage {
            let p = &self.p;
            self.pack.par_iter_mut().enumerate().for_each(|(i, s)| {
                *s = StageParticle {
                    x: p.x[i],
                    y: p.y[i],
                    rho: p.rho[i],
                    vol: p.m[i] / p.rho[i],
                    u: p.u[i],
                    v: p.v[i],
                    gx: 0.0,
                    gy: 0.0,
                };
            });
        }
        let energy = self.energy.is_some();
        let gradient =
            stage == 0 || self.cfg.density_gradient == crate::config::DensityGradient::EveryStage;
        let Some(b) = boundary else {
            rhs::evaluate(
                &mut self.pack,
                &self.list,
                None,
                k,
                &c,
                &mut self.rates,
                energy,
                gradient,
                None,
            );
            self.stage_powers(&[]);
            return Ok(());
        };
        let gs = &mut self.gs;
        if stage > 0 && b.moving() {
            b.place(t_stage, &mut gs.ghosts, &mut gs.node_x, &mut gs.node_y);
        }
        let view = StageView {
            time: t_stage,
            particles: &self.pack,
            nodes: &gs.node_to_fluid,
            node_x: &gs.node_x,
            node_y: &gs.node_y,
            support2: c.support2,
        };
        b.fields(&view, &mut gs.ghosts);
        let pairs = GhostPairs {
            list: &gs.fluid_to_ghost,
            ghosts: &gs.ghosts,
        };
        for (bi, cen) in gs.centres.iter_mut().enumerate() {
            *cen = b.torque_centre(bi, t_stage);
        }
        // The solids' loads are summed in the rates pass, from the same pair sums.
        rhs::evaluate(
            &mut self.pack,
            &self.list,
            Some(pairs),
            k,
            &c,
            &mut self.rates,
            energy,
            gradient,
            Some(crate::ghosts::LoadSums {
                mass: &self.p.m,
                centres: &gs.centres,
                partial: &mut gs.partial_loads,
                out: &mut gs.stage_loads,
            }),
        );
        if energy {
            let loads = std::mem::take(&mut self.gs.stage_loads);
            self.stage_powers(&loads);
            self.gs.stage_loads = loads;
        }
        Ok(())
    }

    /// With an energy account: the powers of the evaluation just made (fluid sums of
    /// `self.rates.power`, ghost powers of `loads`), which [`Fluid::advance_stage`] adds to
    /// the step's with the tableau's weights.
    fn stage_powers(&mut self, loads: &[SolidLoad]) {
        let Some(e) = self.energy.as_deref_mut() else {
            return;
        };
        let [viscous, delta, pressure_fluid] = self.rates.power_sums();
        let mut p = Powers {
            viscous,
            delta,
            pressure_fluid,
            ..Default::default()
        };
        for l in loads {
            p.ghost_pressure += l.power_pressure;
            p.ghost_viscous += l.power_viscous;
        }
        e.account.stage_powers = p;
    }

    /// With an energy account: adds the step's RK-weighted powers × dt to the integrals.
    fn integrate_powers(&mut self, dt: f64) {
        let Some(e) = self.energy.as_deref_mut() else {
            return;
        };
        let step = e.step;
        e.account.integrals.add_scaled(&step, dt);
        e.account.step_powers = step;
        let gi = &mut e.account.ghost_integrals;
        if gi.len() < self.gs.loads.len() {
            gi.resize(self.gs.loads.len(), [0.0; 2]);
        }
        if self.gs.active {
            for (a, l) in gi.iter_mut().zip(&self.gs.loads) {
                a[0] += dt * l.power_pressure;
                a[1] += dt * l.power_viscous;
            }
        }
    }

    /// `Σ_i (½ m_i |u_i|² − m_i g·r_i)` over the particles with `sel(i)`, summed in order.
    fn mechanical_energy_of(&self, sel: impl Fn(usize) -> bool) -> f64 {
        let g = self.cfg.gravity;
        let p = &self.p;
        (0..p.len())
            .filter(|&i| sel(i))
            .map(|i| {
                p.m[i] * (0.5 * (p.u[i] * p.u[i] + p.v[i] * p.v[i]) - g.x * p.x[i] - g.y * p.y[i])
            })
            .sum()
    }

    /// One right-hand-side evaluation on the current state (for benchmarks and tests): builds
    /// the grid as a step would, then returns the rates `(Dρ/Dt, Du/Dt, Dv/Dt, De/Dt)` in the
    /// (new) cell-sorted order of [`Fluid::particles`].
    pub fn evaluate_rates(&mut self) -> Result<[&[f64]; 4], FluidError> {
        self.evaluate_rates_with(None)
    }

    /// As [`Fluid::evaluate_rates`], with the ghosts of `boundary` (placed at the current
    /// time) as neighbours; the loads of this evaluation are then in [`Fluid::solid_loads`].
    pub fn evaluate_rates_with<'b>(
        &mut self,
        mut boundary: Option<&mut (dyn GhostBoundary + 'b)>,
    ) -> Result<[&[f64]; 4], FluidError> {
        let u_max = self.max_speed();
        let (dt, _) = self.time_step_for(u_max);
        self.prepare(dt, u_max, boundary.as_deref_mut())?;
        self.eval(false, boundary, 0, self.time)?;
        if self.gs.active {
            // A single evaluation: its loads are the loads (weight 1, not 1/6).
            self.gs.loads.clone_from(&self.gs.stage_loads);
        }
        if let Some(e) = self.energy.as_deref_mut() {
            e.step = e.account.stage_powers;
        }
        Ok([
            &self.rates.drho,
            &self.rates.du,
            &self.rates.dv,
            &self.rates.de,
        ])
    }

    /// Advances by one step of `min(Δt_SPEC, dt_cap)` (s) with the configured integrator.
    /// When `dt_cap` lies between Δt_SPEC and 1.5 Δt_SPEC the step is `dt_cap / 2`, so that a
    /// caller landing on an output time takes two even steps instead of a full one and a
    /// sliver.
    ///
    /// On error the state is the last good one (the start of the failed step), so it can be
    /// written out.
    pub fn step(&mut self, dt_cap: f64) -> Result<StepReport, FluidError> {
        self.step_with(dt_cap, None)
    }

    /// As [`Fluid::step`], with the ghosts of `boundary` as neighbours at every stage (SPEC
    /// §4): the boundary places its ghosts, then at each stage fills their fields from the
    /// fluid stage; the fluid includes them in its sums and reports each solid's load
    /// ([`Fluid::solid_loads`], averaged over the stages with the tableau's weights, so that
    /// load × dt is the impulse exchanged in the step). Solids whose pose depends on those
    /// loads (bodies) are stepped by a driver of the stage loop instead (the runner's
    /// coupler), with [`Fluid::plan_step`], [`Fluid::begin_step`], the fluid's [`Staged`]
    /// stages ([`Fluid::evaluate_stage`], [`Fluid::advance_stage`]) and [`Fluid::end_step`].
    pub fn step_with<'b>(
        &mut self,
        dt_cap: f64,
        mut boundary: Option<&mut (dyn GhostBoundary + 'b)>,
    ) -> Result<StepReport, FluidError> {
        let mut attempt = 1;
        loop {
            let plan = self.plan_step(dt_cap)?;
            self.begin_step(&plan, boundary.as_deref_mut())?;
            let tableau = self.tableau();
            let out = tableau
                .run(
                    plan.t0,
                    plan.dt,
                    &mut FluidStages {
                        fluid: self,
                        boundary: boundary.as_deref_mut(),
                    },
                )
                .and_then(|()| self.end_step(&plan, boundary.as_deref_mut()));
            match out {
                Err(e) if e.is_retry() && attempt < MAX_ATTEMPTS => attempt += 1,
                out => return out,
            }
        }
    }

    /// The tableau of the configured integrator.
    pub fn tableau(&self) -> Tableau {
        self.cfg.integrator.tableau()
    }

    /// The next step: `min(Δt_SPEC, dt_cap)` (s), or `dt_cap / 2` when `dt_cap` lies between
    /// Δt_SPEC and 1.5 Δt_SPEC (see [`Fluid::step`]).
    pub fn plan_step(&self, dt_cap: f64) -> Result<StepPlan, FluidError> {
        let u_max = self.max_speed();
        let (mut dt, mut limit) = self.time_step_for(u_max);
        if dt_cap < dt {
            dt = dt_cap;
            limit = 3;
        } else if dt_cap < 1.5 * dt {
            dt = 0.5 * dt_cap;
            limit = 3;
        }
        check_param("dt", dt, dt > 0.0, "the time step must be positive")?;
        Ok(StepPlan {
            dt,
            limit,
            t0: self.time,
            u_max,
        })
    }

    /// Starts the step `plan`: cell grid, neighbour lists and, with a boundary, the ghosts
    /// placed at the solids' current pose (a driver sets a body's pose at the step's start
    /// before this). The stages follow ([`Staged`] through [`Fluid::evaluate_stage`] and
    /// [`Fluid::advance_stage`], in the order of [`Fluid::tableau`]), then
    /// [`Fluid::end_step`].
    pub fn begin_step<'b>(
        &mut self,
        plan: &StepPlan,
        boundary: Option<&mut (dyn GhostBoundary + 'b)>,
    ) -> Result<(), FluidError> {
        self.prepare(plan.dt, plan.u_max, boundary)
    }

    /// Evaluates the right-hand side of stage `k` at time `t` (s): on the state of the step's
    /// start for k = 0, else on the stage state left by [`Fluid::advance_stage`]. With a
    /// boundary, moving solids are first placed at their pose for this stage; the solids'
    /// loads of the stage are then in [`Fluid::stage_loads`].
    pub fn evaluate_stage<'b>(
        &mut self,
        k: usize,
        t: f64,
        boundary: Option<&mut (dyn GhostBoundary + 'b)>,
    ) -> Result<(), FluidError> {
        self.eval(k > 0, boundary, k, t)
    }

    /// The solids' loads of the stage last evaluated (one per solid; empty without a
    /// boundary).
    pub fn stage_loads(&self) -> &[SolidLoad] {
        if self.gs.active {
            &self.gs.stage_loads
        } else {
            &[]
        }
    }

    /// Uses the rates of the stage just evaluated with the weights `w` of the tableau: adds
    /// them to the step's sum and moves the stage state (SPEC §3; the position rate is the
    /// stage's velocity); accumulates the solids' loads and the energy powers with the same
    /// weights.
    ///
    /// A particle that moved beyond its neighbour-list skin at the new stage stops the step
    /// with [`FluidError::SkinExceeded`] (the fluid keeps the state of the step's start and
    /// enlarges the skins of the next attempt: take the step again).
    pub fn advance_stage(&mut self, w: StageWeights) -> Result<(), FluidError> {
        let dt = self.step_dt;
        let beyond = self.stage_update(w.k == 0, w.b * dt, w.next.map(|n| n.a * dt));
        if let Some((_, moved, skin)) = beyond {
            let (p, s) = (&self.p, &self.pack);
            let most = (0..s.len())
                .into_par_iter()
                .map(|i| (s[i].x - p.x[i]).hypot(s[i].y - p.y[i]))
                .reduce(|| 0.0, f64::max);
            return Err(self.skin_exceeded(moved, skin, most));
        }
        if self.gs.active {
            self.gs.accumulate_loads(w.b, w.k == 0);
        }
        if let Some(e) = self.energy.as_deref_mut() {
            if w.k == 0 {
                e.step = Powers::default();
            }
            let p = e.account.stage_powers;
            e.step.add_scaled(&p, w.b);
        }
        Ok(())
    }

    /// The error of a particle that moved by `moved` beyond its `skin` (m), `most` being the
    /// largest displacement of the attempt so far; enlarges the skins of the next attempt 4×,
    /// and to at least 4 `most` (a later stage moves up to twice as far as a midpoint one).
    fn skin_exceeded(&mut self, moved: f64, skin: f64, most: f64) -> FluidError {
        let margin = self.skin_margin;
        self.skin_margin *= 4.0;
        self.skin_floor = self.skin_floor.max(4.0 * most);
        FluidError::SkinExceeded {
            step: self.steps,
            time: self.time,
            moved,
            skin,
            margin,
        }
    }

    /// Ends the step `plan` after its last stage: checks the new state and makes it current
    /// (on failure the state of the step's start stays), then the energy integrals, shifting,
    /// the boundary's wall contact, damping zones and periodic wrapping.
    pub fn end_step<'b>(
        &mut self,
        plan: &StepPlan,
        boundary: Option<&mut (dyn GhostBoundary + 'b)>,
    ) -> Result<StepReport, FluidError> {
        let dt = plan.dt;
        self.commit()?;
        self.integrate_powers(dt);
        // Shifting uses the step's neighbour list, whose periodic images belong to the
        // unwrapped positions: wrap only afterwards. It comes before the wall contact, which
        // then also catches a particle the shift moved into a solid.
        if let Some(sh) = self.cfg.shifting {
            self.shift(&sh);
        }
        if let Some(b) = boundary {
            self.wall_contact(b, dt);
        }
        if !self.cfg.damping_zones.is_empty() {
            self.damp(dt);
        }
        self.wrap_periodic();
        self.time += dt;
        self.steps += 1;
        self.skin_margin = (0.5 * self.skin_margin).max(1.0);
        self.skin_floor = 0.0;
        // A shift (≤ 0.25 Δx) can still push a particle just out of the domain: then the
        // state reported is the shifted one.
        self.check_domain(&self.p.x, &self.p.y, self.p.len())?;
        Ok(StepReport {
            dt,
            limit: plan.limit,
            time: self.time,
        })
    }

    /// acc (+)= w · rates(stage); stage = y0 + a · rates(stage) when `a` is given.
    /// The position rate is the velocity of the stage that was just evaluated.
    ///
    /// Returns the particle that moved farthest beyond its skin at the new stage, as
    /// `(index, displacement, skin)`, if any did.
    fn stage_update(&mut self, first: bool, w: f64, a: Option<f64>) -> Option<(usize, f64, f64)> {
        let p = &self.p;
        let r = &self.rates;
        let skin = &self.skin;
        (
            self.acc.x.par_iter_mut(),
            self.acc.y.par_iter_mut(),
            self.acc.u.par_iter_mut(),
            self.acc.v.par_iter_mut(),
            self.acc.rho.par_iter_mut(),
            self.acc.e.par_iter_mut(),
            self.pack.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .map(|(i, (ax, ay, au, av, ar, ae, s))| {
                // Rates of the stage just evaluated: velocity of the stage for the position.
                let k = [s.u, s.v, r.du[i], r.dv[i], r.drho[i], r.de[i]];
                let y0 = [p.x[i], p.y[i], p.u[i], p.v[i], p.rho[i], p.e[i]];
                let acc = [ax, ay, au, av, ar, ae];
                for (q, a_q) in acc.into_iter().enumerate() {
                    if first {
                        *a_q = y0[q] + w * k[q];
                    } else {
                        *a_q += w * k[q];
                    }
                }
                if let Some(a) = a {
                    s.x = y0[0] + a * k[0];
                    s.y = y0[1] + a * k[1];
                    s.u = y0[2] + a * k[2];
                    s.v = y0[3] + a * k[3];
                    s.rho = y0[4] + a * k[4];
                    s.vol = p.m[i] / s.rho;
                    return beyond_skin(i, s.x - y0[0], s.y - y0[1], skin[i]);
                }
                None
            })
            .reduce(|| None, farther)
    }

    /// Checks the new state in `acc` and makes it current; on failure keeps the old one.
    fn commit(&mut self) -> Result<(), FluidError> {
        let rho0 = self.cfg.rho0;
        let tol = self.cfg.max_density_deviation * rho0;
        let a = &self.acc;
        let bad = (0..a.x.len()).into_par_iter().find_first(|&i| {
            !(a.x[i].is_finite()
                && a.y[i].is_finite()
                && a.u[i].is_finite()
                && a.v[i].is_finite()
                && a.e[i].is_finite()
                && (a.rho[i] - rho0).abs() <= tol)
        });
        if let Some(i) = bad {
            let fields = [
                ("x", a.x[i]),
                ("y", a.y[i]),
                ("u", a.u[i]),
                ("v", a.v[i]),
                ("e", a.e[i]),
                ("rho", a.rho[i]),
            ];
            let (field, value, fix) = match fields.iter().find(|f| !f.1.is_finite()) {
                Some(&(f, v)) => (
                    f,
                    v,
                    "a non-finite value: reduce the CFL number or refine the resolution"
                        .to_string(),
                ),
                None => (
                    "rho",
                    a.rho[i],
                    format!(
                        "|ρ − ρ0| = {:.4e} kg/m³ is above the allowed deviation {tol:.4e} kg/m³ \
                         ({} of ρ0 = {rho0} kg/m³, `numerics.max_density_deviation`): raise c0 \
                         (≥ 10 U_max) or reduce the CFL number",
                        (a.rho[i] - rho0).abs(),
                        self.cfg.max_density_deviation,
                    ),
                ),
            };
            return Err(FluidError::Unstable {
                id: self.p.id[i],
                x: self.p.x[i],
                y: self.p.y[i],
                field,
                value,
                step: self.steps,
                time: self.time,
                fix,
            });
        }
        // Shifting uses the step's list at the new positions: they must be within the skins
        // too (the stages' positions were checked as they were made).
        if self.cfg.shifting.is_some() {
            let (p, a, skin) = (&self.p, &self.acc, &self.skin);
            let beyond = (0..a.x.len())
                .into_par_iter()
                .map(|i| beyond_skin(i, a.x[i] - p.x[i], a.y[i] - p.y[i], skin[i]))
                .reduce(|| None, farther);
            if let Some((_, moved, s)) = beyond {
                let most = (0..a.x.len())
                    .into_par_iter()
                    .map(|i| (a.x[i] - p.x[i]).hypot(a.y[i] - p.y[i]))
                    .reduce(|| 0.0, f64::max);
                return Err(self.skin_exceeded(moved, s, most));
            }
        }
        // Largest acceleration of the last stage, for the next step's grid skin.
        self.a_max = (self.rates.du.par_iter(), self.rates.dv.par_iter())
            .into_par_iter()
            .map(|(x, y)| x * x + y * y)
            .reduce(|| 0.0, f64::max)
            .sqrt();
        // Nobody leaves the domain box, or the old state stays current.
        self.check_domain(&self.acc.x, &self.acc.y, self.acc.x.len())?;
        std::mem::swap(&mut self.p.x, &mut self.acc.x);
        std::mem::swap(&mut self.p.y, &mut self.acc.y);
        std::mem::swap(&mut self.p.u, &mut self.acc.u);
        std::mem::swap(&mut self.p.v, &mut self.acc.v);
        std::mem::swap(&mut self.p.rho, &mut self.acc.rho);
        std::mem::swap(&mut self.p.e, &mut self.acc.e);
        Ok(())
    }

    /// The boundary's wall contact (if it has one) on the particles that had ghost
    /// neighbours; its impulses enter this step's loads as impulse / dt.
    fn wall_contact(&mut self, b: &mut dyn GhostBoundary, dt: f64) {
        let n = self.p.len();
        let list = &self.gs.fluid_to_ghost;
        self.gs.near.resize(n, false);
        self.gs
            .near
            .par_iter_mut()
            .enumerate()
            .for_each(|(i, f)| *f = list.count(i) > 0);
        let nb = b.solid_count();
        self.gs.impulse.clear();
        self.gs.impulse.resize(nb, [0.0; 3]);
        let before = if self.energy.is_some() {
            let near = &self.gs.near;
            self.mechanical_energy_of(|i| near[i])
        } else {
            0.0
        };
        let mut c = crate::ghosts::Contact {
            x: &mut self.p.x,
            y: &mut self.p.y,
            u: &mut self.p.u,
            v: &mut self.p.v,
            m: &self.p.m,
            near: &self.gs.near,
            impulse: &mut self.gs.impulse,
        };
        let moved = b.contact(self.time + dt, &mut c);
        self.gs.contacts = moved;
        if moved > 0 && self.energy.is_some() {
            let near = &self.gs.near;
            let after = self.mechanical_energy_of(|i| near[i]);
            if let Some(e) = self.energy.as_deref_mut() {
                e.account.contact += after - before;
            }
        }
        if moved > 0 {
            for (l, j) in self.gs.loads.iter_mut().zip(&self.gs.impulse) {
                l.pressure[0] += j[0] / dt;
                l.pressure[1] += j[1] / dt;
                l.torque_pressure += j[2] / dt;
            }
        }
    }

    /// The damping zones after a step of `dt`: u ← u exp(−σ(x) dt), σ the sum of the zones'
    /// rates (see [`crate::DampingZone`]); with an energy account, the kinetic energy removed
    /// is summed.
    fn damp(&mut self, dt: f64) {
        let p = &mut self.p;
        let zones = &self.cfg.damping_zones[..];
        let rate = |x: f64| crate::DampingZone::total_rate(zones, x);
        if let Some(e) = self.energy.as_deref_mut() {
            e.account.damping += (0..p.x.len())
                .map(|i| {
                    let f = (-rate(p.x[i]) * dt).exp();
                    0.5 * p.m[i] * (p.u[i] * p.u[i] + p.v[i] * p.v[i]) * (f * f - 1.0)
                })
                .sum::<f64>();
        }
        (&p.x, &mut p.u, &mut p.v)
            .into_par_iter()
            .for_each(|(&x, u, v)| {
                let f = (-rate(x) * dt).exp();
                *u *= f;
                *v *= f;
            });
    }

    /// Number of particles the wall contact moved back out of a solid in the last step.
    pub fn wall_contacts(&self) -> usize {
        self.gs.contacts
    }

    /// Particle shifting after a step (see [`crate::shifting`]): three gather passes over the
    /// step's neighbour lists, fluid and ghosts (the particles moved less than the skin since
    /// they were built).
    fn shift(&mut self, sh: &crate::shifting::Shifting) {
        let p = &self.p;
        self.pack.par_iter_mut().enumerate().for_each(|(i, s)| {
            s.x = p.x[i];
            s.y = p.y[i];
            s.vol = p.m[i] / p.rho[i];
            s.u = p.u[i];
            s.v = p.v[i];
            s.rho = p.rho[i];
        });
        let (h, dx) = (self.cfg.h, self.cfg.dx);
        let pack = &self.pack;
        let list = &self.list;
        // The ghosts as the last stage placed them (t + Δt), as filled space.
        let ghosts = self.gs.active.then(|| ShiftGhosts {
            list: &self.gs.fluid_to_ghost,
            ghosts: &self.gs.ghosts,
            volume: dx * dx,
        });
        let pass = ShiftPass {
            pack,
            list,
            ghosts,
            sh,
            dx,
        };
        self.shift_m
            .resize(pack.len(), crate::shifting::ShiftMoments::default());
        let (m, sx, sy) = (&mut self.shift_m, &mut self.acc.x, &mut self.acc.y);
        let carried = (
            &mut self.acc.u[..],
            &mut self.acc.v[..],
            &mut self.acc.rho[..],
        );
        with_kernel!(self.cfg.kernel, h, |k| pass.run(k, m, sx, sy, carried));
        if let Some(e) = self.energy.as_deref_mut() {
            // The shift moves particles: its change of E_P = −Σ m g·r, summed in order.
            let g = self.cfg.gravity;
            let (m, sx, sy) = (&self.p.m, &self.acc.x, &self.acc.y);
            e.account.shifting -= (0..m.len())
                .map(|i| m[i] * (g.x * sx[i] + g.y * sy[i]))
                .sum::<f64>();
        }
        if sh.carry_fields {
            self.carry_fields();
        }
        self.p
            .x
            .par_iter_mut()
            .zip(self.acc.x.par_iter())
            .for_each(|(x, d)| *x += d);
        self.p
            .y
            .par_iter_mut()
            .zip(self.acc.y.par_iter())
            .for_each(|(y, d)| *y += d);
    }

    /// Applies the Taylor correction of the shift that [`ShiftPass::run`] left in `acc.u`,
    /// `acc.v`, `acc.rho` ([`crate::shifting::carried_fields`]): velocity and density of every
    /// particle carried to its new position, the change of E_K + E_C booked as shifting energy.
    fn carry_fields(&mut self) {
        if let Some(e) = self.energy.as_deref_mut() {
            let (rho0, c02, pb) = (
                self.cfg.rho0,
                self.cfg.c0 * self.cfg.c0,
                self.cfg.background_pressure,
            );
            let ec = |m: f64, r: f64| {
                m * c02 * ((r / rho0).ln() + rho0 / r - 1.0) + pb * m * (1.0 / rho0 - 1.0 / r)
            };
            let p = &self.p;
            let (du, dv, drho) = (&self.acc.u, &self.acc.v, &self.acc.rho);
            e.account.shifting += (0..p.len())
                .map(|i| {
                    let (u, v, r, m) = (p.u[i], p.v[i], p.rho[i], p.m[i]);
                    let dk = 0.5 * m * (du[i] * (2.0 * u + du[i]) + dv[i] * (2.0 * v + dv[i]));
                    dk + ec(m, r + drho[i]) - ec(m, r)
                })
                .sum::<f64>();
        }
        let p = &mut self.p;
        let (du, dv, drho) = (&self.acc.u, &self.acc.v, &self.acc.rho);
        p.u.par_iter_mut()
            .zip(du.par_iter())
            .for_each(|(u, d)| *u += d);
        p.v.par_iter_mut()
            .zip(dv.par_iter())
            .for_each(|(v, d)| *v += d);
        p.rho
            .par_iter_mut()
            .zip(drho.par_iter())
            .for_each(|(r, d)| *r += d);
    }

    /// Wraps the coordinates of periodic directions into their interval.
    fn wrap_periodic(&mut self) {
        let per = self.cfg.periodic;
        let g = self.cfg.gravity;
        if let Some(e) = self.energy.as_deref_mut() {
            // A wrap along the body force changes −Σ m g·r by a whole period: record it.
            for (range, a, ga) in [(per.x, &self.p.x, g.x), (per.y, &self.p.y, g.y)] {
                if range.is_some() && ga != 0.0 {
                    e.account.wrap -= (0..a.len())
                        .map(|i| self.p.m[i] * ga * (Periodicity::wrap(range, a[i]) - a[i]))
                        .sum::<f64>();
                }
            }
        }
        for (range, a) in [(per.x, &mut self.p.x), (per.y, &mut self.p.y)] {
            if range.is_some() {
                a.par_iter_mut()
                    .for_each(|v| *v = Periodicity::wrap(range, *v));
            }
        }
    }

    /// Checks positions `(x, y)` (in the current particle order) against the domain box.
    fn check_domain(&self, x: &[f64], y: &[f64], n: usize) -> Result<(), FluidError> {
        let Some((lo, hi)) = self.domain else {
            return Ok(());
        };
        let per = self.cfg.periodic;
        let out = (0..n).into_par_iter().find_first(|&i| {
            (per.x.is_none() && !(lo[0]..=hi[0]).contains(&x[i]))
                || (per.y.is_none() && !(lo[1]..=hi[1]).contains(&y[i]))
        });
        match out {
            Some(i) => Err(FluidError::LeftDomain {
                id: self.p.id[i],
                x: x[i],
                y: y[i],
                lo,
                hi,
                step: self.steps,
                time: self.time,
            }),
            None => Ok(()),
        }
    }

    /// Bytes of particle state, scratch memory and neighbour list held per particle (the
    /// grid's per-cell arrays excluded).
    pub fn bytes_per_particle(&self) -> f64 {
        let n = self.p.len().max(1) as f64;
        fixed_bytes_per_particle(self.cfg.shifting.is_some()) as f64
            + 4.0 * (self.list.pairs() + self.p.len() + 1) as f64 / n
    }

    /// Load of the fluid on each solid over the last step (RK4-weighted average of the stage
    /// loads; SPEC §5), in the order of the boundary's solids. Empty without a boundary.
    pub fn solid_loads(&self) -> &[SolidLoad] {
        if self.gs.active { &self.gs.loads } else { &[] }
    }

    /// The ghosts as placed and filled at the last stage evaluated (empty without a
    /// boundary), with the mirror nodes.
    pub fn ghosts(&self) -> (&[GhostParticle], &[f64], &[f64]) {
        (&self.gs.ghosts, &self.gs.node_x, &self.gs.node_y)
    }

    /// Number of fluid→ghost list entries of the last step.
    pub fn listed_ghost_pairs(&self) -> usize {
        if self.gs.active {
            self.gs.fluid_to_ghost.pairs()
        } else {
            0
        }
    }

    /// Number of neighbour-list entries (ordered pairs within support + skin) of the last step.
    pub fn listed_pairs(&self) -> usize {
        self.list.pairs()
    }
}

/// The three gather passes of the particle shifting over one step's neighbour lists: the
/// moments of every particle, the free-surface particles, then the shifts, which look at the
/// neighbours' surface flags to find the free surface's vicinity (see [`crate::shifting`]).
struct ShiftPass<'a> {
    pack: &'a [StageParticle],
    list: &'a NeighbourList,
    ghosts: Option<ShiftGhosts<'a>>,
    sh: &'a crate::shifting::Shifting,
    dx: f64,
}

impl ShiftPass<'_> {
    fn run<K: Kernel>(
        &self,
        k: &K,
        moments: &mut [crate::shifting::ShiftMoments],
        sx: &mut [f64],
        sy: &mut [f64],
        carried: (&mut [f64], &mut [f64], &mut [f64]),
    ) {
        let w = k.w(self.dx * self.dx);
        moments.par_iter_mut().enumerate().for_each(|(i, m)| {
            *m = crate::shifting::moments_at(i, self.pack, self.list, self.ghosts, k, self.sh, w);
        });
        moments.par_iter_mut().enumerate().for_each(|(i, m)| {
            m.surface =
                crate::shifting::mark_surface(i, m, self.pack, self.list, self.ghosts, k, self.sh);
        });
        let moments = &*moments;
        // The Taylor correction of particle i needs only its own shift: same pass.
        let carry = self.sh.carry_fields;
        sx.par_iter_mut()
            .zip(sy.par_iter_mut())
            .zip(carried.0.par_iter_mut())
            .zip(carried.1.par_iter_mut())
            .zip(carried.2.par_iter_mut())
            .enumerate()
            .for_each(|(i, ((((a, b), du), dv), drho))| {
                let d = crate::shifting::shift_from(
                    i, moments, self.pack, self.list, k, self.sh, self.dx,
                );
                *a = d[0];
                *b = d[1];
                [*du, *dv, *drho] = if carry {
                    crate::shifting::carried_fields(&moments[i], d)
                } else {
                    [0.0; 3]
                };
            });
    }
}

/// `Some((i, d, skin))` when particle i's displacement `(dx, dy)` within the step, of length
/// d, exceeds its skin (m).
#[inline(always)]
fn beyond_skin(i: usize, dx: f64, dy: f64, skin: f32) -> Option<(usize, f64, f64)> {
    let d2 = dx * dx + dy * dy;
    let s = f64::from(skin);
    (d2 > s * s).then(|| (i, d2.sqrt(), s))
}

/// Of two particles beyond their skins, the one farther beyond (relative to its skin; the
/// lower index on a tie, so that the report does not depend on the thread count).
fn farther(
    a: Option<(usize, f64, f64)>,
    b: Option<(usize, f64, f64)>,
) -> Option<(usize, f64, f64)> {
    match (a, b) {
        (Some(x), Some(y)) => {
            let (rx, ry) = (
                x.1 / x.2.max(f64::MIN_POSITIVE),
                y.1 / y.2.max(f64::MIN_POSITIVE),
            );
            Some(if ry > rx || (ry == rx && y.0 < x.0) {
                y
            } else {
                x
            })
        }
        (x, None) => x,
        (None, y) => y,
    }
}

/// The fluid alone (with solids whose pose does not depend on it) as a participant of the
/// stage loop of [`Tableau::run`].
struct FluidStages<'f, 'b> {
    fluid: &'f mut Fluid,
    boundary: Option<&'f mut (dyn GhostBoundary + 'b)>,
}

impl Staged for FluidStages<'_, '_> {
    type Error = FluidError;

    fn evaluate(&mut self, k: usize, t: f64) -> Result<(), FluidError> {
        self.fluid
            .evaluate_stage(k, t, self.boundary.as_deref_mut())
    }

    fn advance(&mut self, w: StageWeights) -> Result<(), FluidError> {
        self.fluid.advance_stage(w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    fn lattice(n: usize, periodic: bool) -> Fluid {
        let dx = 1.0 / n as f64;
        let mut p = Particles::default();
        for i in 0..n {
            for j in 0..n {
                p.push(
                    (i as f64 + 0.5) * dx,
                    (j as f64 + 0.5) * dx,
                    0.0,
                    0.0,
                    1000.0,
                    dx * dx,
                );
            }
        }
        let mut cfg = FluidConfig::new(dx, 1000.0, 10.0);
        cfg.nu = 1e-3;
        if periodic {
            cfg.periodic = Periodicity {
                x: Some((0.0, 1.0)),
                y: Some((0.0, 1.0)),
            };
        }
        Fluid::new(cfg, p).unwrap()
    }

    /// The memory estimate made before the particles exist agrees with the count of the
    /// stepping fluid (its listed pairs) within 10 %, for both kernels.
    #[test]
    fn the_memory_estimate_matches_the_stepping_fluid() {
        use marea_kernels::KernelKind;
        for (kind, h_over_dx) in [(KernelKind::Gaussian, 1.33), (KernelKind::WendlandC2, 1.5)] {
            let mut f = lattice(40, true);
            f.cfg.kernel = kind;
            f.cfg.h = h_over_dx * f.cfg.dx;
            f.step(f64::INFINITY).unwrap();
            let est = bytes_per_particle_estimate(kind, h_over_dx, false);
            let got = f.bytes_per_particle();
            assert!(
                (est / got - 1.0).abs() < 0.1,
                "{kind:?}: estimate {est} B, stepping {got} B per particle"
            );
        }
    }

    /// Fixed ghosts on a lattice in the L-shaped band x < 0 or y < 0 (three particle spacings
    /// deep) around the fluid lattice of [`lattice`]: the floor (y < 0, solid 0) and the left
    /// wall (x < 0, solid 1, the corner included) meet at the origin. The fields are set from
    /// the position alone (a density and velocities that vary over the band).
    struct Corner {
        dx: f64,
        pos: Vec<[f64; 2]>,
    }

    impl Corner {
        fn new(n: usize) -> Self {
            let dx = 1.0 / n as f64;
            let mut pos = Vec::new();
            for i in -3..n as i32 {
                for j in -3..n as i32 {
                    if i < 0 || j < 0 {
                        pos.push([(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx]);
                    }
                }
            }
            Self { dx, pos }
        }
    }

    impl GhostBoundary for Corner {
        fn ghost_count(&self) -> usize {
            self.pos.len()
        }
        fn solid_count(&self) -> usize {
            2
        }
        fn moving(&self) -> bool {
            false
        }
        fn place(&mut self, _t: f64, g: &mut [GhostParticle], nx: &mut [f64], ny: &mut [f64]) {
            for (k, p) in self.pos.iter().enumerate() {
                g[k].x = p[0];
                g[k].y = p[1];
                g[k].solid = u32::from(p[0] < 0.0);
                nx[k] = -p[0];
                ny[k] = -p[1];
            }
        }
        fn max_speed(&self, _t: f64, _dt: f64) -> f64 {
            0.0
        }
        fn fields(&mut self, _view: &StageView<'_>, g: &mut [GhostParticle]) {
            for s in g.iter_mut() {
                let (x, y) = (s.x, s.y);
                s.rho = 1000.0 * (1.0 + 0.01 * (3.0 * x + 5.0 * y).sin());
                s.vol = self.dx * self.dx;
                s.u = 0.1 * (2.0 * y).cos();
                s.v = -0.05 * x;
                s.u_visc = 0.2 * y;
                s.v_visc = 0.1 * (x + y);
                s.gx = 0.0;
                s.gy = 0.0;
            }
        }
        fn torque_centre(&self, b: usize, _t: f64) -> [f64; 2] {
            [0.3 - 0.5 * b as f64, -0.2]
        }
    }

    #[test]
    fn loads_summed_in_the_rates_pass_equal_the_pair_by_pair_loads() {
        let mut f = lattice(20, false);
        let mut b = Corner::new(20);
        for i in 0..f.p.len() {
            let (x, y) = (f.p.x[i], f.p.y[i]);
            f.p.u[i] = 0.3 * (4.0 * y).sin();
            f.p.v[i] = 0.2 * (3.0 * x).cos();
            f.p.rho[i] = 1000.0 * (1.0 + 0.005 * (7.0 * x * y).cos());
        }
        f.evaluate_rates_with(Some(&mut b)).unwrap();
        let fused = f.solid_loads().to_vec();
        // The rows near the corner hold ghosts of both solids (the pair-by-pair fallback),
        // the others of one (the sums).
        let g = &f.gs;
        let solids = |i: usize| {
            let mut s: Vec<u32> = g
                .fluid_to_ghost
                .row(i)
                .iter()
                .map(|&en| g.ghosts[g.fluid_to_ghost.decode(en).0].solid)
                .collect();
            s.sort_unstable();
            s.dedup();
            s.len()
        };
        let kinds: Vec<usize> = (0..f.p.len()).map(solids).collect();
        assert!(kinds.contains(&1) && kinds.contains(&2), "{kinds:?}");
        let c = f.constants();
        let (mut partial, mut reference) = (Vec::new(), Vec::new());
        with_kernel!(f.cfg.kernel, f.cfg.h, |k| crate::ghosts::ghost_loads(
            &f.pack,
            &f.p.m,
            GhostPairs {
                list: &g.fluid_to_ghost,
                ghosts: &g.ghosts,
            },
            k,
            &c,
            &g.centres,
            &mut partial,
            &mut reference,
        ));
        assert_eq!(fused.len(), 2);
        for (a, r) in fused.iter().zip(&reference) {
            let scale = r.force()[0].abs().max(r.force()[1].abs());
            assert!(scale > 1.0, "{r:?}");
            let pairs = [
                (a.pressure[0], r.pressure[0]),
                (a.pressure[1], r.pressure[1]),
                (a.viscous[0], r.viscous[0]),
                (a.viscous[1], r.viscous[1]),
                (a.torque_pressure, r.torque_pressure),
                (a.torque_viscous, r.torque_viscous),
            ];
            for (x, y) in pairs {
                assert!(
                    (x - y).abs() <= 1e-12 * scale,
                    "{x} against {y}: {a:?} {r:?}"
                );
            }
            assert!(r.viscous[0] != 0.0 && r.torque_viscous != 0.0, "{r:?}");
            let p_scale = r.power_pressure.abs().max(1e-30);
            assert!(
                (a.power_pressure - r.power_pressure).abs() <= 1e-12 * p_scale,
                "{a:?} {r:?}"
            );
            let v_scale = r.power_viscous.abs().max(1e-30);
            assert!(
                (a.power_viscous - r.power_viscous).abs() <= 1e-12 * v_scale,
                "{a:?} {r:?}"
            );
        }
    }

    #[test]
    fn periodic_lattice_at_rest_stays_at_rest() {
        let mut f = lattice(20, true);
        let r = f.evaluate_rates().unwrap();
        // A perfect periodic lattice: every sum is zero by symmetry (to round-off of c0² ρ0 /h).
        let scale = 10.0f64.powi(2) * 1000.0 / (1.33 / 20.0) / 1000.0;
        assert!(r[1].iter().chain(r[2]).all(|a| a.abs() < 1e-10 * scale));
        assert!(r[0].iter().all(|d| d.abs() < 1e-9));
        for _ in 0..5 {
            f.step(f64::INFINITY).unwrap();
        }
        assert!(f.max_speed() < 1e-10);
    }

    /// A slab at rest, periodic in x, with a flat free surface on top: no shift. Its top row
    /// has λ ≈ 0.5, the next 0.77; the row 2.5 Δx deep has λ = 0.97 but a support cut by the
    /// surface, and without the scan for surface particles in the support it rose by
    /// 0.006 Δx at every step.
    #[test]
    fn shifting_leaves_a_flat_free_surface_alone() {
        let (nx, ny, dx) = (20usize, 12usize, 0.05);
        let mut p = Particles::default();
        for i in 0..nx {
            for j in 0..ny {
                let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
                p.push(x, y, 0.0, 0.0, 1000.0, dx * dx);
            }
        }
        let mut cfg = FluidConfig::new(dx, 1000.0, 10.0);
        cfg.periodic = Periodicity {
            x: Some((0.0, nx as f64 * dx)),
            y: None,
        };
        for sh in [
            crate::Shifting::sun2017(1.0, 0.1),
            crate::Shifting::fickian(1.0, 0.1),
        ] {
            cfg.shifting = Some(sh);
            let mut f = Fluid::new(cfg.clone(), p.clone()).unwrap();
            f.step(f64::INFINITY).unwrap();
            let q = f.particles();
            let worst = (0..q.len())
                .map(|i| {
                    let k = p.id.iter().position(|&id| id == q.id[i]).unwrap();
                    let l = nx as f64 * dx;
                    let ddx = q.x[i] - p.x[k];
                    (q.y[i] - p.y[k])
                        .abs()
                        .max((ddx - l * (ddx / l).round()).abs())
                })
                .fold(0.0, f64::max);
            assert!(worst < 1e-9 * dx, "moved {} Δx with {sh:?}", worst / dx);
        }
    }

    /// A uniform shear u = γ (y − ½) on a perturbed lattice, periodic in x: a shift moves a
    /// particle across the shear, and only with the Taylor correction does it take the
    /// velocity of its new place. Interior particles, one step, against the same step without
    /// shifting: with the correction the change is γ δy to 0.3 % (the step's own change of
    /// the field is not linear); without it, none.
    #[test]
    fn shifting_carries_a_linear_velocity_field() {
        let (n, gamma) = (24usize, 0.2);
        let dx = 1.0 / n as f64;
        let mut p = Particles::default();
        let mut s: u64 = 7;
        let mut jitter = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.3 * dx
        };
        for i in 0..n {
            for j in 0..n {
                let x = (i as f64 + 0.5) * dx + jitter();
                let y = (j as f64 + 0.5) * dx + jitter();
                p.push(x, y, gamma * (y - 0.5), 0.0, 1000.0, dx * dx);
            }
        }
        let mut cfg = FluidConfig::new(dx, 1000.0, 10.0);
        cfg.nu = 0.0;
        cfg.periodic = Periodicity {
            x: Some((0.0, 1.0)),
            y: None,
        };
        let run = |shift: Option<bool>| {
            let mut c = cfg.clone();
            c.shifting = shift.map(|carry| crate::Shifting {
                carry_fields: carry,
                ..crate::Shifting::sun2017(1.0, 0.1)
            });
            let mut f = Fluid::new(c, p.clone()).unwrap();
            f.step(f64::INFINITY).unwrap();
            let q = f.particles();
            let mut by_id = vec![(0.0, 0.0); q.len()];
            for i in 0..q.len() {
                by_id[q.id[i] as usize] = (q.y[i], q.u[i]);
            }
            by_id
        };
        // The step before the shift is the same in all three runs: the shift's own effect is
        // the difference from the unshifted run, which should be γ δy.
        let plain = run(None);
        let error = |carry: bool| {
            let (mut worst, mut moved) = (0.0f64, 0.0f64);
            for (k, (y, u)) in run(Some(carry)).into_iter().enumerate() {
                let (y0, u0) = plain[k];
                if (0.3..0.7).contains(&y) {
                    worst = worst.max((u - u0 - gamma * (y - y0)).abs());
                    moved = moved.max((y - y0).abs());
                }
            }
            (worst, moved)
        };
        let (with, moved) = error(true);
        let (without, _) = error(false);
        assert!(
            moved > 0.01 * dx,
            "the shifts are too small to test: {moved}"
        );
        assert!(without > 0.5 * gamma * moved, "{without}");
        assert!(
            with < 0.01 * without,
            "carried {with:e}, not carried {without:e}"
        );
    }

    /// A shear u = (y², 0) on the particle lattice: ∇²u = 2. The Monaghan–Gingold sum gives
    /// 0.938 of it with the Gaussian at h/Δx = 1.33 whatever Δx (its integrand F x²y²/r² is
    /// not smooth at r = 0); the smooth central weight gives it to 0.1 % (Gaussian).
    #[test]
    fn the_central_smooth_viscous_term_sums_a_shear_right_on_the_lattice() {
        use marea_kernels::KernelKind;
        let ratio = |term: crate::ViscousTerm, kernel: KernelKind, h_over_dx: f64| {
            let mut f = lattice(40, false);
            f.cfg.kernel = kernel;
            f.cfg.h = h_over_dx * f.cfg.dx;
            f.cfg.nu = 1e-3;
            f.cfg.delta = 0.0;
            f.cfg.viscous_term = term;
            for i in 0..f.p.len() {
                f.p.u[i] = f.p.y[i] * f.p.y[i];
            }
            let du = f.evaluate_rates().unwrap()[1].to_vec();
            let (x, y) = (f.p.x.clone(), f.p.y.clone());
            let inner: Vec<f64> = (0..du.len())
                .filter(|&i| (0.3..0.7).contains(&x[i]) && (0.3..0.7).contains(&y[i]))
                .map(|i| du[i] / (2.0 * 1e-3))
                .collect();
            assert!(inner.len() > 100);
            inner.iter().sum::<f64>() / inner.len() as f64
        };
        // The kept K′ is the quadrature at any h, divided by h².
        let h = 0.0137;
        let direct = crate::rhs::central_smooth_weight(&marea_kernels::Gaussian::new(h));
        let kept = crate::rhs::central_smooth_k(KernelKind::Gaussian) / (h * h);
        assert!((kept / direct - 1.0).abs() < 1e-12, "{kept} vs {direct}");
        let mg = ratio(
            crate::ViscousTerm::MonaghanGingold,
            KernelKind::Gaussian,
            1.33,
        );
        assert!((mg - 0.938).abs() < 2e-3, "Monaghan–Gingold {mg}");
        let cs = ratio(
            crate::ViscousTerm::CentralSmooth,
            KernelKind::Gaussian,
            1.33,
        );
        assert!((cs - 1.0).abs() < 1e-3, "central smooth {cs}");
        // Wendland's F has a kink at r = 0 (odd powers of r): 0.4 % off, against MG's 11 %.
        let mgw = ratio(
            crate::ViscousTerm::MonaghanGingold,
            KernelKind::WendlandC2,
            1.5,
        );
        let csw = ratio(
            crate::ViscousTerm::CentralSmooth,
            KernelKind::WendlandC2,
            1.5,
        );
        eprintln!("Wendland C2 at h/dx = 1.5: Monaghan-Gingold {mgw}, central smooth {csw}");
        assert!(
            (csw - 1.0).abs() < 0.2 * (mgw - 1.0).abs(),
            "{csw} vs {mgw}"
        );
    }

    /// The Taylor correction is exact for linear fields (renormalised gradients): u, v and ρ
    /// linear in x and y on a perturbed lattice, any shift of a bulk particle.
    #[test]
    fn the_carried_fields_are_exact_for_linear_fields() {
        let mut f = lattice(16, false);
        let dx = f.cfg.dx;
        let mut s: u64 = 3;
        for i in 0..f.p.len() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let r = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            f.p.x[i] += 0.2 * dx * r;
            f.p.y[i] -= 0.15 * dx * r * r;
        }
        f.step(f64::INFINITY).unwrap();
        let lin = |x: f64, y: f64| {
            [
                0.3 + 2.0 * x - y,
                -0.1 + 0.5 * x + 3.0 * y,
                1000.0 + 4.0 * x - 7.0 * y,
            ]
        };
        for (i, s) in f.pack.iter_mut().enumerate() {
            let (x, y) = (f.p.x[i], f.p.y[i]);
            s.x = x;
            s.y = y;
            [s.u, s.v, s.rho] = lin(x, y);
        }
        let shift = [0.07 * dx, -0.11 * dx];
        let mut checked = 0;
        with_kernel!(f.cfg.kernel, f.cfg.h, |k| {
            for i in 0..f.pack.len() {
                let (x, y) = (f.pack[i].x, f.pack[i].y);
                if !((0.3..0.7).contains(&x) && (0.3..0.7).contains(&y)) {
                    continue;
                }
                let sh = crate::Shifting {
                    carry_fields: true,
                    ..crate::Shifting::sun2017(1.0, 0.1)
                };
                let w = k.w(dx * dx);
                let m = crate::shifting::moments_at(i, &f.pack, &f.list, None, k, &sh, w);
                let d = crate::shifting::carried_fields(&m, shift);
                let (a, b) = (lin(x, y), lin(x + shift[0], y + shift[1]));
                for c in 0..3 {
                    let want = b[c] - a[c];
                    assert!(
                        (d[c] - want).abs() < 1e-9 * want.abs().max(1e-3),
                        "{c}: {} vs {want}",
                        d[c]
                    );
                }
                checked += 1;
            }
        });
        assert!(checked > 10);
    }

    #[test]
    fn shifting_is_consistent_across_periodic_boundaries() {
        // A uniform lattice translating at constant velocity: by symmetry the shift is zero,
        // also for the particles that cross the periodic boundaries during a step.
        let mut f = lattice(20, true);
        f.cfg.shifting = Some(crate::Shifting::sun2017(1.0, 0.1));
        f.p.u.iter_mut().for_each(|u| *u = 1.0);
        f.p.v.iter_mut().for_each(|v| *v = -0.5);
        let start: Vec<(u32, f64, f64)> = (0..f.p.len())
            .map(|i| (f.p.id[i], f.p.x[i], f.p.y[i]))
            .collect();
        for _ in 0..12 {
            f.step(f64::INFINITY).unwrap();
        }
        let t = f.time();
        assert!(t > 0.05, "at least one column crossed x = 1 (t = {t})");
        let per = f.cfg.periodic;
        let mut worst: f64 = 0.0;
        for (id, x0, y0) in start {
            let i = f.p.id.iter().position(|&k| k == id).unwrap();
            let ex = Periodicity::wrap(per.x, x0 + t);
            let ey = Periodicity::wrap(per.y, y0 - 0.5 * t);
            let dx = (f.p.x[i] - ex).abs().min(1.0 - (f.p.x[i] - ex).abs());
            let dy = (f.p.y[i] - ey).abs().min(1.0 - (f.p.y[i] - ey).abs());
            worst = worst.max(dx.max(dy));
        }
        assert!(worst < 1e-10 * f.cfg.dx, "largest deviation {worst:e} m");
    }

    #[test]
    fn delta_term_vanishes_for_linear_density_and_diffuses_otherwise() {
        // u = 0, so Dρ/Dt is the δ-term alone. For a linear ρ the renormalised gradient is
        // exact (also at the free surface) and ψ_ij = 0: the δ-term vanishes. For a noisy ρ it
        // diffuses: Σ V (ρ − ρ̄) Dρ/Dt < 0.
        let make = |noisy: bool| {
            let mut f = lattice(16, false);
            f.cfg.nu = 0.0;
            let mut s: u64 = 99;
            for i in 0..f.p.len() {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
                let r = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
                let lin = 1e-3 * 1000.0 * (f.p.x[i] + 2.0 * f.p.y[i]);
                f.p.rho[i] = 1000.0 + if noisy { lin + 1.0 * r } else { lin };
            }
            f
        };
        let mut lin = make(false);
        let d_lin: Vec<f64> = lin.evaluate_rates().unwrap()[0].to_vec();
        let mut noisy = make(true);
        let d_noisy: Vec<f64> = noisy.evaluate_rates().unwrap()[0].to_vec();
        let max_lin = d_lin.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        let max_noisy = d_noisy.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        assert!(max_noisy > 0.0);
        assert!(
            max_lin < 1e-9 * max_noisy,
            "linear {max_lin:e} vs noisy {max_noisy:e}"
        );
        let p = noisy.particles();
        let mean = p.rho.iter().sum::<f64>() / p.len() as f64;
        let work: f64 = (0..p.len())
            .map(|i| p.m[i] / p.rho[i] * (p.rho[i] - mean) * d_noisy[i])
            .sum();
        assert!(
            work < 0.0,
            "the δ-term must reduce the density variance ({work:e})"
        );
    }

    /// A particle that moves farther within a step than its predicted skin (here: a step
    /// taken as if the last one had no acceleration, from a density wave at rest) stops the
    /// attempt; `step` takes it again with 4× skins and the result is the step of a list with
    /// ample skins, to round-off (the lists differ only by pairs beyond the support, which
    /// change the order of the sums, not their terms).
    #[test]
    fn a_step_beyond_the_skins_is_retried_with_larger_skins() {
        let wave = || {
            let mut f = lattice(16, true);
            for i in 0..f.p.len() {
                f.p.rho[i] = 1000.0 * (1.0 + 1e-2 * (2.0 * std::f64::consts::PI * f.p.x[i]).sin());
            }
            // As after a step at rest: no acceleration known, no first-step floor.
            f.steps = 1;
            f.a_max = 0.0;
            f
        };
        let mut f = wave();
        let dt = f.time_step().0;
        let r = f.step(f64::INFINITY).unwrap();
        assert_eq!(r.dt, dt);
        // One failed attempt (margin 1 → 4), then success (relaxed to 2).
        assert_eq!(f.skin_margin, 2.0);
        assert_eq!(f.skin_floor, 0.0);
        let mut g = wave();
        g.skin_margin = 64.0;
        g.step(f64::INFINITY).unwrap();
        let key = |q: &Fluid| {
            let mut v: Vec<(u32, f64, f64, f64)> = (0..q.p.len())
                .map(|i| (q.p.id[i], q.p.x[i], q.p.u[i], q.p.rho[i]))
                .collect();
            v.sort_by_key(|t| t.0);
            v
        };
        let (a, b) = (key(&f), key(&g));
        let umax = b.iter().map(|t| t.2.abs()).fold(0.0, f64::max);
        assert!(umax > 0.0);
        for (p, q) in a.iter().zip(&b) {
            assert!(
                (p.1 - q.1).abs() < 1e-15,
                "x of {}: {} vs {}",
                p.0,
                p.1,
                q.1
            );
            assert!(
                (p.2 - q.2).abs() < 1e-10 * umax,
                "u of {}: {} vs {}",
                p.0,
                p.2,
                q.2
            );
            assert!(
                (p.3 - q.3).abs() < 1e-10,
                "rho of {}: {} vs {}",
                p.0,
                p.3,
                q.3
            );
        }
        // Without retries (one attempt only) the same start reports the excess.
        let mut h = wave();
        let plan = h.plan_step(f64::INFINITY).unwrap();
        h.begin_step(&plan, None).unwrap();
        let t = h.tableau();
        let e = t
            .run(
                plan.t0,
                plan.dt,
                &mut FluidStages {
                    fluid: &mut h,
                    boundary: None,
                },
            )
            .unwrap_err();
        assert!(e.is_retry(), "{e}");
        assert!(
            e.to_string().contains("beyond its neighbour-list skin"),
            "{e}"
        );
    }

    /// The density stop says by how much and what the allowed deviation is (issue 16).
    #[test]
    fn density_stop_names_the_allowed_deviation() {
        let mut f = lattice(16, true);
        f.cfg.max_density_deviation = 0.01;
        let victim = f.p.id.iter().position(|&id| id == 77).unwrap();
        f.p.rho[victim] = 1050.0;
        let e = f.step(f64::INFINITY).unwrap_err();
        let msg = e.to_string();
        assert!(
            matches!(e, FluidError::Unstable { field: "rho", .. }),
            "{msg}"
        );
        assert!(
            msg.contains("particle 77")
                && msg.contains("allowed deviation 1.0000e1 kg/m³")
                && msg.contains("(0.01 of ρ0 = 1000 kg/m³, `numerics.max_density_deviation`)"),
            "{msg}"
        );
    }

    #[test]
    fn non_finite_value_stops_with_particle_and_field() {
        let mut f = lattice(16, true);
        let victim = f.p.id.iter().position(|&id| id == 77).unwrap();
        f.p.u[victim] = f64::NAN;
        let before = f.particles().clone();
        let e = f.step(f64::INFINITY).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, FluidError::Unstable { .. }), "{msg}");
        assert!(msg.contains("step 0") && msg.contains("t = 0"), "{msg}");
        // The NaN spreads to the neighbours within a step; the one named is a particle with a
        // non-finite field and the state is the last good one (unchanged, cell-sorted).
        assert!(msg.contains("non-finite"), "{msg}");
        assert_eq!(f.steps(), 0);
        let mut a = before.id.clone();
        let mut b = f.particles().id.clone();
        a.sort();
        b.sort();
        assert_eq!(a, b);
    }

    #[test]
    fn leaving_the_domain_is_an_error() {
        let mut f = lattice(10, false);
        f.p.u.iter_mut().for_each(|u| *u = 5.0);
        f.set_domain([0.0, 0.0], [1.0, 1.0]);
        // The last column (x = 0.95 m) crosses x = 1 m after 0.01 s.
        let e = (0..20)
            .find_map(|_| f.step(f64::INFINITY).err())
            .expect("a particle leaves within 20 steps");
        assert!(matches!(e, FluidError::LeftDomain { .. }), "{e}");
        assert!(e.to_string().contains("enlarge the domain"));
    }

    #[test]
    fn time_step_has_the_three_limits() {
        let mut cfg = FluidConfig::new(0.01, 1000.0, 20.0);
        cfg.nu = 1e-3;
        cfg.gravity = Vector2::new(0.0, -9.81);
        let h = cfg.h;
        let l = cfg.time_step_limits(2.0);
        assert_eq!(l[0], h / 22.0);
        assert_eq!(l[1], 0.125 * h * h / 1e-3);
        assert_eq!(l[2], 0.25 * (h / 9.81f64).sqrt());
        cfg.nu = 0.0;
        cfg.gravity = Vector2::zeros();
        let l = cfg.time_step_limits(2.0);
        assert!(l[1].is_infinite() && l[2].is_infinite());
    }

    #[test]
    fn bad_parameters_are_refused() {
        let p = lattice(4, false).p;
        let mut cfg = FluidConfig::new(0.25, 1000.0, 10.0);
        cfg.nu = -1.0;
        let e = Fluid::new(cfg, p.clone()).unwrap_err().to_string();
        assert!(e.contains("`nu` = -1"), "{e}");
        assert!(matches!(
            Fluid::new(FluidConfig::new(0.25, 1000.0, 10.0), Particles::default()),
            Err(FluidError::BadParticles(0))
        ));
    }
}
