//! Open boundaries: inflow and outflow sections with buffer layers (SPEC §4, last paragraph;
//! thesis §4.3.2), after the buffer-layer model of Federico, Marrone, Colagrossi, Aristodemo &
//! Antuono 2012 (Eur. J. Mech. B/Fluids 34, "Simulating 2D open-channel flows through an SPH
//! model").
//!
//! A [`Section`] is a straight line through `origin` with the unit normal `n` pointing into
//! the fluid domain; its extent is `τ ∈ [τ_lo, τ_hi]` along the tangent `t = (−n_y, n_x)`,
//! with `s = (r − origin)·n` and `τ = (r − origin)·t`. Behind it, `s ∈ [−w, 0)`, lies its
//! buffer layer of particles, at least one kernel support deep (`w ≥ κh`), so that a fluid
//! particle near the section sees a full kernel support.
//!
//! During a step the buffer particles act on the fluid exactly as ghost particles do (SPEC §4
//! item 5: continuity with the δ-term, momentum and energy sums; the fluid's load on them is
//! the section's load, and their power on the fluid is booked as a solid's): each moves with
//! the velocity it had at the step's start, and its fields at each stage are
//! - **inflow**: the prescribed velocity `U(x, y, t) n` (times the ramp), and the pressure of
//!   the section's [`SectionPressure`];
//! - **outflow**: the fluid's velocity extrapolated with zero normal gradient (first-order MLS
//!   at the mirror node `r* = r − 2 s n`, Shepard fallback, as the walls' mirror nodes), and
//!   the pressure of its [`SectionPressure`].
//!
//! Between steps ([`marea_fluid::ParticleExchange`]):
//! 1. buffer particles advance, `r += u Δt`; the outflow ones then take the velocity of the
//!    last stage;
//! 2. an inflow buffer particle that reached `s ≥ 0` becomes a fluid particle (its position,
//!    velocity, density and mass; a new identity) and is replaced by one at `r − w n` (the
//!    buffer lattice continues upstream, Federico et al. 2012 §3);
//! 3. a fluid particle with `s < 0` within an outflow section's extent becomes an outflow
//!    buffer particle (removed from the fluid); one within an inflow section's extent (a
//!    backflow) is removed and counted ([`Section::backflow`]);
//! 4. an outflow buffer particle beyond `s < −w` is deleted.
//!
//! Mass, momentum and energy carried across are counted per section ([`SectionFlux`]). No
//! allocation per step once the buffers have reached their largest size.

use marea_fluid::{
    FluidConfig, GhostParticle, KernelKind, ParticleExchange, Particles, Periodicity, StageView,
};
use marea_kernels::{Kernel, with_kernel};
use nalgebra::{Point2, Vector2};
use rayon::prelude::*;
use std::sync::Arc;

use crate::BoundaryError;
use crate::interpolation::{InterpolationParams, Method, MlsAccumulator};

/// A prescribed normal speed `U(x, y, t)` (m/s) of an inflow section, along its normal.
pub type Profile = Arc<dyn Fn(f64, f64, f64) -> f64 + Send + Sync>;

/// Inflow or outflow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SectionKind {
    /// Buffer particles move with a prescribed velocity and enter the fluid.
    Inflow,
    /// Fluid particles leave into the buffer, whose velocity is extrapolated from the fluid.
    Outflow,
}

/// The pressure of a section's buffer particles (ρ = ρ0 + p/c0², the linear state equation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SectionPressure {
    /// Hydrostatic below a free-surface level: `p = ρ0 |g| (level − y)` for `y < level`, 0
    /// above (gravity along −y; Federico et al. 2012's inflow, and the outflow with a
    /// prescribed level); its gradient `ρ0 g` goes to the δ-term. Within one kernel support
    /// of the level, where the fluid's own pressure at the mirror node (Shepard) is higher,
    /// that is taken: the top particle layer of an SPH free surface settles above the
    /// analytic value (measured on `open_channel` at rest, H/Δx = 20: the top row at 108 Pa
    /// against ρ0 g Δx/2 = 61 Pa, 0.01 s after the start), and a buffer at the analytic
    /// value draws the surface particles next to it out of the fluid (0.46 m/s² at the
    /// corner, at H/Δx = 10 and 20 alike).
    Hydrostatic {
        /// Height of the free surface at the section (m).
        level: f64,
    },
    /// The fluid's pressure with zero normal gradient: the Shepard interpolation at the
    /// mirror node (not the first-order fit, which extrapolates at a node under the free
    /// surface: a buffer density 30 % off was measured), so that it falls to zero with the
    /// fluid at a free surface.
    Extrapolated,
    /// A constant pressure (Pa), e.g. 0 at the outlet of a confined channel.
    Fixed(f64),
    /// An outflow's hydrostatic pressure below a level that follows the outgoing long wave,
    /// `level + (ū − speed) √(depth/|g|)`, with ū the mean outward normal speed of the buffer
    /// particles within a kernel support of the section (of the previous stage): the
    /// linearised shallow-water characteristic `u − 2√(g h)` entering through the outlet is
    /// held at the stream's value, so that a long wave leaves without reflection (the
    /// characteristic outflow condition of shallow-water models, e.g. Verboom & Slob 1984).
    /// With [`SectionPressure::Hydrostatic`] at both ends, a channel is a closed resonator
    /// for its long waves (measured on `open_channel`: a seiche grows over 50 L/U).
    Absorbing {
        /// Height of the still free surface at the section (m).
        level: f64,
        /// Still-water depth at the section (m), for the long-wave speed √(g d).
        depth: f64,
        /// Normal speed of the stream at the section (m/s, positive out of the fluid).
        speed: f64,
    },
}

/// Mass, momentum and energy carried across one section by particles, since the start
/// (positive into the fluid).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SectionFlux {
    /// Particles that entered the fluid.
    pub entered: u64,
    /// Particles that left the fluid.
    pub left: u64,
    /// Net mass into the fluid (kg/m).
    pub mass: f64,
    /// Net momentum into the fluid (kg m/s per m).
    pub momentum: [f64; 2],
}

/// The buffer particles of a section, structure of arrays.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Buffer {
    /// Positions at the step's start (m).
    pub x: Vec<f64>,
    /// Positions at the step's start (m).
    pub y: Vec<f64>,
    /// Velocity over the step (m/s).
    pub u: Vec<f64>,
    /// Velocity over the step (m/s).
    pub v: Vec<f64>,
    /// Density (kg/m³).
    pub rho: Vec<f64>,
    /// Mass (kg/m).
    pub m: Vec<f64>,
    /// Specific internal energy (J/kg), carried by particles that leave and come back.
    pub e: Vec<f64>,
    /// Velocity of the last stage evaluated (outflow; m/s).
    pub u_next: Vec<f64>,
    /// Velocity of the last stage evaluated (outflow; m/s).
    pub v_next: Vec<f64>,
}

impl Buffer {
    /// Number of buffer particles.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when the buffer is empty.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    #[allow(clippy::too_many_arguments)]
    fn push(&mut self, x: f64, y: f64, u: f64, v: f64, rho: f64, m: f64, e: f64) {
        self.x.push(x);
        self.y.push(y);
        self.u.push(u);
        self.v.push(v);
        self.rho.push(rho);
        self.m.push(m);
        self.e.push(e);
        self.u_next.push(u);
        self.v_next.push(v);
    }

    fn swap_remove(&mut self, k: usize) {
        self.x.swap_remove(k);
        self.y.swap_remove(k);
        self.u.swap_remove(k);
        self.v.swap_remove(k);
        self.rho.swap_remove(k);
        self.m.swap_remove(k);
        self.e.swap_remove(k);
        self.u_next.swap_remove(k);
        self.v_next.swap_remove(k);
    }
}

/// One open section and its buffer layer (module documentation).
#[derive(Clone)]
pub struct Section {
    /// Name (for outputs: the section's load columns).
    pub name: String,
    /// Inflow or outflow.
    pub kind: SectionKind,
    /// A point of the section line (m).
    pub origin: Point2<f64>,
    /// Unit normal into the fluid domain.
    pub normal: Vector2<f64>,
    /// Extent `(τ_lo, τ_hi)` along the tangent `(−n_y, n_x)` from `origin` (m).
    pub extent: (f64, f64),
    /// Depth of the buffer layer w (m).
    pub width: f64,
    /// Pressure of the buffer particles.
    pub pressure: SectionPressure,
    /// Inflow: the prescribed normal speed `U(x, y, t)` (m/s); `None` for an outflow.
    pub velocity: Option<Profile>,
    /// Inflow: ramp time T (s); the speed is multiplied by `(1 − cos(π t/T))/2` for `t < T`.
    pub ramp: f64,
    /// The buffer particles.
    pub buffer: Buffer,
    /// What crossed the section so far.
    pub flux: SectionFlux,
    /// Fluid particles removed because they flowed back through an inflow section.
    pub backflow: u64,
    /// Mean outward normal speed of the buffer particles near the section at the last stage
    /// evaluated (m/s), for [`SectionPressure::Absorbing`].
    pub outflow_speed: f64,
}

impl std::fmt::Debug for Section {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Section")
            .field("name", &self.name)
            .field("kind", &self.kind)
            .field("origin", &self.origin)
            .field("normal", &self.normal)
            .field("extent", &self.extent)
            .field("width", &self.width)
            .field("pressure", &self.pressure)
            .field("ramp", &self.ramp)
            .field("buffer", &self.buffer.len())
            .field("flux", &self.flux)
            .finish()
    }
}

impl Section {
    /// The tangent `(−n_y, n_x)`.
    pub fn tangent(&self) -> Vector2<f64> {
        Vector2::new(-self.normal.y, self.normal.x)
    }

    /// `(s, τ)` of a point: its distance into the fluid from the section and its coordinate
    /// along it (m).
    pub fn coordinates(&self, x: f64, y: f64) -> (f64, f64) {
        let d = Vector2::new(x - self.origin.x, y - self.origin.y);
        (d.dot(&self.normal), d.dot(&self.tangent()))
    }

    /// Whether a point's τ lies within the section's extent.
    pub fn spans(&self, tau: f64) -> bool {
        tau >= self.extent.0 && tau <= self.extent.1
    }

    /// The ramp factor at `t`: `(1 − cos(π t/T))/2` for `t < T`, 1 after.
    pub fn ramp_factor(&self, t: f64) -> f64 {
        ramp_factor(self.ramp, t)
    }

    /// The prescribed velocity at `(x, y, t)` (inflow; zero for an outflow) (m/s).
    pub fn prescribed_velocity(&self, x: f64, y: f64, t: f64) -> Vector2<f64> {
        match &self.velocity {
            Some(f) => self.normal * (f(x, y, t) * self.ramp_factor(t)),
            None => Vector2::zeros(),
        }
    }
}

/// Constants of the buffer fields.
#[derive(Clone, Copy, Debug)]
struct Constants {
    kernel: KernelKind,
    h: f64,
    dx: f64,
    rho0: f64,
    c0: f64,
    gravity: Vector2<f64>,
    periodic: Periodicity,
    interpolation: InterpolationParams,
}

/// The open sections of a scene: the buffer particles as ghosts for the fluid's stages, and
/// the particle exchange between steps (module documentation).
#[derive(Clone, Debug)]
pub struct OpenBoundaries {
    sections: Vec<Section>,
    c: Constants,
    /// Time of the step's start (s): stage positions are `r + u (t − t0)`.
    t0: f64,
    /// First ghost index of each section within this set, and the total at the end.
    start: Vec<usize>,
    /// Solid index of the first section (the walls' solids come first).
    solid_offset: u32,
    /// Scratch of the exchange: fluid indices to remove (reused).
    remove: Vec<usize>,
    /// The buffer ghosts of the stage last indexed ([`OpenBoundaries::index`]): positions,
    /// `[p, u, v]` and a point grid over them (scratch, reused).
    stage_x: Vec<f64>,
    stage_y: Vec<f64>,
    stage_f: Vec<[f64; 3]>,
    grid: crate::search::PointGrid,
}

impl OpenBoundaries {
    /// No section yet, with the constants of `fluid`.
    pub fn new(fluid: &FluidConfig) -> Self {
        let c = Constants {
            kernel: fluid.kernel,
            h: fluid.h,
            dx: fluid.dx,
            rho0: fluid.rho0,
            c0: fluid.c0,
            gravity: fluid.gravity,
            periodic: fluid.periodic,
            interpolation: InterpolationParams::default(),
        };
        Self {
            sections: Vec::new(),
            c,
            t0: 0.0,
            start: vec![0],
            solid_offset: 0,
            remove: Vec::new(),
            stage_x: Vec::new(),
            stage_y: Vec::new(),
            stage_f: Vec::new(),
            grid: crate::search::PointGrid::new(),
        }
    }

    /// Adds a section with its initial buffer particles `(x, y, u, v, ρ)` (m, m/s, kg/m³;
    /// mass ρ Δx² each). An inflow takes its prescribed velocity at `t0` (s), the time of the
    /// fluid's start; the buffer must be at least one kernel support deep, the normal a unit
    /// vector, the extent non-empty.
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        name: &str,
        kind: SectionKind,
        origin: Point2<f64>,
        normal: Vector2<f64>,
        extent: (f64, f64),
        width: f64,
        pressure: SectionPressure,
        velocity: Option<Profile>,
        ramp: f64,
        particles: &[[f64; 5]],
        t0: f64,
    ) -> Result<usize, BoundaryError> {
        let support = self.c.kernel.support_over_h() * self.c.h;
        let bad = |what: &'static str, value: f64, fix: &'static str| {
            Err(BoundaryError::Parameter { what, value, fix })
        };
        if !(width.is_finite() && width >= support * (1.0 - 1e-9)) {
            return bad(
                "open section buffer width",
                width,
                "give a buffer at least one kernel support deep (κh)",
            );
        }
        let unit = (normal.norm() - 1.0).abs() < 1e-9;
        if !unit {
            return bad(
                "open section normal length",
                normal.norm(),
                "give a unit normal pointing into the fluid",
            );
        }
        let spans = extent.1 > extent.0;
        if !spans {
            return bad(
                "open section extent length",
                extent.1 - extent.0,
                "give an extent (lo, hi) with hi > lo",
            );
        }
        if kind == SectionKind::Inflow && velocity.is_none() {
            return bad(
                "inflow velocity",
                f64::NAN,
                "give the inflow section a velocity profile",
            );
        }
        if matches!(
            pressure,
            SectionPressure::Hydrostatic { .. } | SectionPressure::Absorbing { .. }
        ) && (self.c.gravity.x != 0.0 || self.c.gravity.y >= 0.0)
        {
            return bad(
                "gravity x for a hydrostatic section",
                self.c.gravity.x,
                "a hydrostatic level needs gravity along −y; use Extrapolated or Fixed",
            );
        }
        if !(ramp >= 0.0 && ramp.is_finite()) {
            return bad("inflow ramp", ramp, "give a ramp time ≥ 0 (s)");
        }
        let mut s = Section {
            name: name.to_string(),
            kind,
            origin,
            normal,
            extent,
            width,
            pressure,
            velocity,
            ramp,
            buffer: Buffer::default(),
            flux: SectionFlux::default(),
            backflow: 0,
            outflow_speed: match pressure {
                SectionPressure::Absorbing { speed, .. } => speed,
                _ => 0.0,
            },
        };
        let vol = self.c.dx * self.c.dx;
        for &[x, y, u, v, rho] in particles {
            let vel = match kind {
                SectionKind::Inflow => s.prescribed_velocity(x, y, t0),
                SectionKind::Outflow => Vector2::new(u, v),
            };
            s.buffer.push(x, y, vel.x, vel.y, rho, rho * vol, 0.0);
        }
        self.t0 = t0;
        self.sections.push(s);
        self.recount();
        Ok(self.sections.len() - 1)
    }

    fn recount(&mut self) {
        self.start.clear();
        self.start.push(0);
        let mut n = 0;
        for s in &self.sections {
            n += s.buffer.len();
            self.start.push(n);
        }
    }

    /// The sections.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// The sections, mutable (a checkpoint's restore).
    pub fn sections_mut(&mut self) -> &mut [Section] {
        &mut self.sections
    }

    /// Recounts the ghost ranges after the buffers were replaced (a checkpoint's restore),
    /// with `t0` the time of the next step's start.
    pub fn restored(&mut self, t0: f64) {
        self.t0 = t0;
        self.recount();
    }

    /// Number of buffer particles (all sections): the ghosts this set adds.
    pub fn ghost_count(&self) -> usize {
        *self.start.last().unwrap_or(&0)
    }

    /// Number of sections.
    pub fn section_count(&self) -> usize {
        self.sections.len()
    }

    /// Sets the solid index of the first section in the loads (the number of walls' solids).
    pub fn set_solid_offset(&mut self, n: usize) {
        self.solid_offset = n as u32;
    }

    /// Largest buffer speed (m/s), with a margin for the inflow's change over a step.
    pub fn max_speed(&self, t: f64, dt: f64) -> f64 {
        let mut v: f64 = 0.0;
        for s in &self.sections {
            let b = &s.buffer;
            for k in 0..b.len() {
                v = v.max(b.u[k].hypot(b.v[k]));
                if s.kind == SectionKind::Outflow {
                    v = v.max(b.u_next[k].hypot(b.v_next[k]));
                } else {
                    v = v.max(s.prescribed_velocity(b.x[k], b.y[k], t + dt).norm());
                }
            }
        }
        1.25 * v
    }

    /// Places the buffer particles at time `t` as ghosts (`ghosts`, `node_x`, `node_y` hold
    /// this set's range only): `r + u (t − t0)`, with the mirror node `r − 2 s n`.
    pub fn place(
        &self,
        t: f64,
        ghosts: &mut [GhostParticle],
        node_x: &mut [f64],
        node_y: &mut [f64],
    ) {
        let per = self.c.periodic;
        let tau = t - self.t0;
        for (si, s) in self.sections.iter().enumerate() {
            let r = self.start[si]..self.start[si + 1];
            let b = &s.buffer;
            let solid = self.solid_offset + si as u32;
            ghosts[r.clone()]
                .par_iter_mut()
                .zip(node_x[r.clone()].par_iter_mut())
                .zip(node_y[r].par_iter_mut())
                .enumerate()
                .for_each(|(k, ((g, nx), ny))| {
                    let x = b.x[k] + b.u[k] * tau;
                    let y = b.y[k] + b.v[k] * tau;
                    let (d, _) = s.coordinates(x, y);
                    g.x = Periodicity::wrap(per.x, x);
                    g.y = Periodicity::wrap(per.y, y);
                    g.solid = solid;
                    *nx = Periodicity::wrap(per.x, x - 2.0 * d * s.normal.x);
                    *ny = Periodicity::wrap(per.y, y - 2.0 * d * s.normal.y);
                });
        }
    }

    /// Fills the buffer particles' ghost fields for the stage `view`; `offset` is the index
    /// of this set's first ghost among all ghosts (the node lists are indexed globally).
    pub fn fields(&mut self, view: &StageView<'_>, ghosts: &mut [GhostParticle], offset: usize) {
        with_kernel!(self.c.kernel, self.c.h, |k| self
            .fields_with(k, view, ghosts, offset))
    }

    fn fields_with<K: Kernel>(
        &mut self,
        k: &K,
        view: &StageView<'_>,
        ghosts: &mut [GhostParticle],
        offset: usize,
    ) {
        let c = self.c;
        let t = view.time;
        let c02 = c.c0 * c.c0;
        let vol = c.dx * c.dx;
        let support = k.support();
        for (si, s) in self.sections.iter_mut().enumerate() {
            let r = self.start[si]..self.start[si + 1];
            let first = r.start;
            let b = &mut s.buffer;
            let (sec_kind, normal) = (s.kind, s.normal);
            // An absorbing outlet is hydrostatic below the level of the outgoing wave.
            let sec_p = match s.pressure {
                SectionPressure::Absorbing {
                    level,
                    depth,
                    speed,
                } => SectionPressure::Hydrostatic {
                    level: level + (s.outflow_speed - speed) * (depth / c.gravity.norm()).sqrt(),
                },
                p => p,
            };
            let tangent = Vector2::new(-normal.y, normal.x);
            let velocity = s.velocity.clone();
            let ramp = ramp_factor(s.ramp, t);
            ghosts[r]
                .par_iter_mut()
                .zip(b.u_next.par_iter_mut())
                .zip(b.v_next.par_iter_mut())
                .enumerate()
                .for_each(|(l, ((g, un), vn))| {
                    let kg = offset + first + l;
                    let (gx, gy) = (g.x, g.y);
                    // Interpolation at the mirror node (fluid side).
                    let fit = if view.has_fluid_near_node(kg) {
                        let [nx, ny] = view.node(kg);
                        // The plain fit: no range to keep.
                        let mut acc = MlsAccumulator::<K, 3>::new(k, nx, ny).tracking_range(false);
                        view.for_each_near_node(kg, |pj, dx, dy| {
                            acc.add_offset(dx, dy, pj.vol, &[c02 * (pj.rho - c.rho0), pj.u, pj.v]);
                        });
                        let f = acc.finish(&c.interpolation);
                        (f.method != Method::Empty).then_some(f)
                    } else {
                        None
                    };
                    let vel = match sec_kind {
                        SectionKind::Inflow => {
                            let f = velocity.as_ref().expect("inflow has a profile");
                            normal * (f(gx, gy, t) * ramp)
                        }
                        SectionKind::Outflow => {
                            let v = match &fit {
                                Some(f) => Vector2::new(f.value[1], f.value[2]),
                                None => Vector2::new(*un, *vn),
                            };
                            // Out of the fluid only: a buffer particle never moves back
                            // into the fluid domain (it would be a ghost among fluid).
                            let vn_in = v.dot(&normal);
                            if vn_in > 0.0 { v - normal * vn_in } else { v }
                        }
                    };
                    *un = vel.x;
                    *vn = vel.y;
                    let (p, grad) = match sec_p {
                        SectionPressure::Hydrostatic { level } => {
                            let gmag = c.gravity.norm();
                            let ph = c.rho0 * gmag * (level - gy).max(0.0);
                            // The fluid's own pressure at the node where it is higher: the
                            // top layer of an SPH free surface settles above the analytic
                            // value (module documentation).
                            let pf = fit
                                .as_ref()
                                .map_or(0.0, |f| f.unnormalised[0] / f.gamma.max(1e-12));
                            if pf > ph && gy > level - support && gy < level {
                                (pf, Vector2::zeros())
                            } else if gy < level {
                                (ph, c.rho0 * c.gravity)
                            } else {
                                (0.0, Vector2::zeros())
                            }
                        }
                        SectionPressure::Fixed(p) => (p, Vector2::zeros()),
                        SectionPressure::Absorbing { .. } => unreachable!("resolved above"),
                        SectionPressure::Extrapolated => match &fit {
                            Some(f) => {
                                // Zero normal gradient: the fluid's pressure at the mirror
                                // node (normalised: the buffer continues the fluid's own
                                // near-surface state), its tangential gradient.
                                // Shepard, not the MLS fit: at a node under the free
                                // surface the fit extrapolates (ρ 30 % off, measured).
                                let gp = Vector2::new(f.gradient[0][0], f.gradient[0][1]);
                                let p = f.unnormalised[0] / f.gamma.max(1e-12);
                                (p, tangent * gp.dot(&tangent))
                            }
                            None => (0.0, Vector2::zeros()),
                        },
                    };
                    g.rho = c.rho0 + p / c02;
                    g.vol = vol;
                    g.u = vel.x;
                    g.v = vel.y;
                    g.u_visc = vel.x;
                    g.v_visc = vel.y;
                    g.gx = grad.x / c02;
                    g.gy = grad.y / c02;
                });
            if let SectionPressure::Absorbing { .. } = s.pressure {
                let (mut sum, mut n) = (0.0, 0usize);
                for g in &ghosts[self.start[si]..self.start[si + 1]] {
                    let d = (g.x - s.origin.x) * normal.x + (g.y - s.origin.y) * normal.y;
                    if d > -support {
                        sum -= g.u * normal.x + g.v * normal.y;
                        n += 1;
                    }
                }
                if n > 0 {
                    s.outflow_speed = sum / n as f64;
                }
            }
        }
    }

    /// Indexes the buffer ghosts of this stage (after [`OpenBoundaries::fields`]), so that the
    /// walls' mirror nodes near a section see the buffer particles as fluid
    /// ([`OpenBoundaries::for_each_near`]): a bed under an inflow or outflow buffer has its
    /// ghosts' nodes in the buffer, where no fluid particle is.
    pub fn index(&mut self, ghosts: &[GhostParticle]) {
        let c02 = self.c.c0 * self.c.c0;
        self.stage_x.clear();
        self.stage_y.clear();
        self.stage_f.clear();
        for g in ghosts {
            self.stage_x.push(g.x);
            self.stage_y.push(g.y);
            self.stage_f.push([c02 * (g.rho - self.c.rho0), g.u, g.v]);
        }
        let support = self.c.kernel.support_over_h() * self.c.h;
        self.grid.build(&self.stage_x, &self.stage_y, support);
    }

    /// Whether `(x, y)` is within `margin` (m) of a section's buffer region.
    pub fn near_buffers(&self, x: f64, y: f64, margin: f64) -> bool {
        self.sections.iter().any(|s| {
            let (d, tau) = s.coordinates(x, y);
            d < margin
                && d > -s.width - margin
                && tau > s.extent.0 - margin
                && tau < s.extent.1 + margin
        })
    }

    /// Calls `f(dx, dy, volume, [p, u, v])` for every buffer particle of the indexed stage
    /// within `radius` of `(x, y)`, with `(dx, dy) = r_b − (x, y)` (m), the volume Δx² (m²),
    /// its pressure (Pa) and velocity (m/s). Periodic images are not searched.
    pub fn for_each_near<F: FnMut(f64, f64, f64, [f64; 3])>(
        &self,
        x: f64,
        y: f64,
        radius: f64,
        mut f: F,
    ) {
        let vol = self.c.dx * self.c.dx;
        self.grid
            .for_each_within(x, y, radius, |k, dx, dy, _| f(dx, dy, vol, self.stage_f[k]));
    }

    /// The reference point of section `i` for its torque: its origin (m).
    pub fn torque_centre(&self, i: usize) -> [f64; 2] {
        let o = self.sections[i].origin;
        [o.x, o.y]
    }

    /// The buffer density of a particle of section `s` at `(x, y)` for its pressure
    /// condition, `current` when the pressure follows the fluid (kg/m³).
    fn buffer_density(c: &Constants, s: &Section, y: f64, current: f64) -> f64 {
        match s.pressure {
            SectionPressure::Hydrostatic { level } => {
                c.rho0 + c.rho0 * c.gravity.norm() * (level - y).max(0.0) / (c.c0 * c.c0)
            }
            SectionPressure::Fixed(p) => c.rho0 + p / (c.c0 * c.c0),
            SectionPressure::Extrapolated | SectionPressure::Absorbing { .. } => current,
        }
    }
}

/// The inflow ramp `(1 − cos(π t/T))/2` for `t < T`, 1 after (and for T = 0).
pub fn ramp_factor(ramp: f64, t: f64) -> f64 {
    if ramp > 0.0 && t < ramp {
        0.5 * (1.0 - (std::f64::consts::PI * t.max(0.0) / ramp).cos())
    } else {
        1.0
    }
}

impl ParticleExchange for OpenBoundaries {
    fn exchange(&mut self, t: f64, dt: f64, p: &mut Particles, next_id: &mut u32) -> usize {
        let c = self.c;
        let mut changed = 0;
        // 1. Buffers advance; 4. outflow buffer particles beyond the layer go.
        for s in &mut self.sections {
            // (Taken out while the section's description is read; no allocation.)
            let mut buffer = std::mem::take(&mut s.buffer);
            let b = &mut buffer;
            for k in 0..b.len() {
                b.x[k] += b.u[k] * dt;
                b.y[k] += b.v[k] * dt;
            }
            match s.kind {
                SectionKind::Outflow => {
                    let mut k = 0;
                    while k < b.len() {
                        let d =
                            (b.x[k] - s.origin.x) * s.normal.x + (b.y[k] - s.origin.y) * s.normal.y;
                        if d < -s.width {
                            b.swap_remove(k);
                        } else {
                            b.u[k] = b.u_next[k];
                            b.v[k] = b.v_next[k];
                            k += 1;
                        }
                    }
                }
                SectionKind::Inflow => {
                    // 2. Particles that reached the section enter; each is replaced one
                    // buffer depth upstream.
                    for k in 0..b.len() {
                        let (x, y) = (b.x[k], b.y[k]);
                        let d = (x - s.origin.x) * s.normal.x + (y - s.origin.y) * s.normal.y;
                        if d < 0.0 {
                            continue;
                        }
                        let (u, v) = (b.u[k], b.v[k]);
                        p.push_full(*next_id, x, y, u, v, b.rho[k], b.e[k], b.m[k]);
                        *next_id += 1;
                        s.flux.entered += 1;
                        s.flux.mass += b.m[k];
                        s.flux.momentum[0] += b.m[k] * u;
                        s.flux.momentum[1] += b.m[k] * v;
                        changed += 1;
                        let (nx, ny) = (x - s.width * s.normal.x, y - s.width * s.normal.y);
                        let rho = Self::buffer_density(&c, s, ny, b.rho[k]);
                        b.x[k] = nx;
                        b.y[k] = ny;
                        b.rho[k] = rho;
                        b.m[k] = rho * c.dx * c.dx;
                        b.e[k] = 0.0;
                    }
                    for k in 0..b.len() {
                        let vel = s.prescribed_velocity(b.x[k], b.y[k], t);
                        b.u[k] = vel.x;
                        b.v[k] = vel.y;
                        b.u_next[k] = vel.x;
                        b.v_next[k] = vel.y;
                    }
                }
            }
            s.buffer = buffer;
        }
        // 3. Fluid particles behind a section leave (one pass over the fluid; the fluid's
        // particle count before the new inflow particles were appended is all that can leave,
        // but a new one is at s ≥ 0 and is not caught).
        self.remove.clear();
        for i in 0..p.len() {
            let (x, y) = (p.x[i], p.y[i]);
            for s in &self.sections {
                let (d, tau) = s.coordinates(x, y);
                if d < 0.0 && d > -s.width && s.spans(tau) {
                    self.remove.push(i);
                    break;
                }
            }
        }
        for &i in &self.remove {
            let (x, y) = (p.x[i], p.y[i]);
            let Some(s) = self.sections.iter_mut().find(|s| {
                let (d, tau) = s.coordinates(x, y);
                d < 0.0 && d > -s.width && s.spans(tau)
            }) else {
                continue;
            };
            let (u, v, m) = (p.u[i], p.v[i], p.m[i]);
            s.flux.left += 1;
            s.flux.mass -= m;
            s.flux.momentum[0] -= m * u;
            s.flux.momentum[1] -= m * v;
            match s.kind {
                SectionKind::Outflow => s.buffer.push(x, y, u, v, p.rho[i], m, p.e[i]),
                SectionKind::Inflow => s.backflow += 1,
            }
        }
        changed += self.remove.len();
        p.remove_sorted(&self.remove);
        self.t0 = t;
        self.recount();
        changed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fluid_cfg(dx: f64) -> FluidConfig {
        let mut c = FluidConfig::new(dx, 1000.0, 10.0);
        c.gravity = Vector2::new(0.0, -9.81);
        c
    }

    fn lattice(dx: f64, xs: (f64, f64), ys: (f64, f64)) -> Vec<[f64; 5]> {
        let mut out = Vec::new();
        let mut x = xs.0 + 0.5 * dx;
        while x < xs.1 {
            let mut y = ys.0 + 0.5 * dx;
            while y < ys.1 {
                out.push([x, y, 0.0, 0.0, 1000.0]);
                y += dx;
            }
            x += dx;
        }
        out
    }

    #[test]
    fn an_inflow_buffer_feeds_the_fluid_and_recycles_its_particles() {
        let dx = 0.1;
        let cfg = fluid_cfg(dx);
        let w = 4.0 * dx;
        let mut open = OpenBoundaries::new(&cfg);
        let buf = lattice(dx, (-w, 0.0), (0.0, 1.0));
        let n_buf = buf.len();
        open.add(
            "in",
            SectionKind::Inflow,
            Point2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
            (0.0, 1.0),
            w,
            SectionPressure::Fixed(0.0),
            Some(Arc::new(|_, _, _| 1.0)),
            0.0,
            &buf,
            0.0,
        )
        .unwrap();
        let mut p = Particles::default();
        p.push(0.5, 0.5, 1.0, 0.0, 1000.0, dx * dx);
        let mut next = 1;
        // A step of 0.05 s at 1 m/s: the column at s = −0.05 crosses.
        let changed = open.exchange(0.05, 0.05, &mut p, &mut next);
        let rows = 10;
        assert_eq!(changed, rows);
        assert_eq!(p.len(), 1 + rows);
        assert_eq!(open.sections()[0].buffer.len(), n_buf);
        assert_eq!(open.sections()[0].flux.entered, rows as u64);
        assert_eq!(next, 1 + rows as u32);
        // Identities are new and distinct.
        let mut ids = p.id.clone();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), p.len());
        // The recycled column sits one buffer depth upstream.
        let b = &open.sections()[0].buffer;
        let min_x = b.x.iter().copied().fold(f64::INFINITY, f64::min);
        assert!((min_x - (-w + 0.0)).abs() < 1e-12, "{min_x}");
        let flux_mass = open.sections()[0].flux.mass;
        assert!((flux_mass - rows as f64 * 1000.0 * dx * dx).abs() < 1e-9);
    }

    #[test]
    fn an_outflow_takes_fluid_particles_and_deletes_them_beyond_its_layer() {
        let dx = 0.1;
        let cfg = fluid_cfg(dx);
        let w = 4.0 * dx;
        let mut open = OpenBoundaries::new(&cfg);
        open.add(
            "out",
            SectionKind::Outflow,
            Point2::new(1.0, 0.0),
            Vector2::new(-1.0, 0.0),
            (-1.0, 0.0),
            w,
            SectionPressure::Fixed(0.0),
            None,
            0.0,
            &[],
            0.0,
        )
        .unwrap();
        let mut p = Particles::default();
        p.push(1.05, 0.5, 2.0, 0.0, 1000.0, dx * dx); // behind the section: leaves
        p.push(0.95, 0.5, 2.0, 0.0, 1000.0, dx * dx); // in the fluid: stays
        p.push(1.05, 1.5, 2.0, 0.0, 1000.0, dx * dx); // outside the extent: stays
        let mut next = 3;
        assert_eq!(open.exchange(0.01, 0.01, &mut p, &mut next), 1);
        assert_eq!(p.len(), 2);
        assert!(p.x.iter().zip(&p.y).all(|(&x, &y)| x < 1.0 || y > 1.0));
        assert_eq!(open.sections()[0].buffer.len(), 1);
        // Its velocity carries it through the rest of the layer (0.35 m at 2 m/s: 17.5
        // exchanges of 0.01 s).
        for _ in 0..17 {
            open.exchange(0.02, 0.01, &mut p, &mut next);
            assert_eq!(open.sections()[0].buffer.len(), 1);
        }
        for _ in 0..2 {
            open.exchange(0.02, 0.01, &mut p, &mut next);
        }
        assert_eq!(open.sections()[0].buffer.len(), 0);
        assert_eq!(open.sections()[0].flux.left, 1);
    }

    #[test]
    fn bad_sections_are_refused() {
        let cfg = fluid_cfg(0.1);
        let mut open = OpenBoundaries::new(&cfg);
        let thin = open.add(
            "in",
            SectionKind::Inflow,
            Point2::origin(),
            Vector2::new(1.0, 0.0),
            (0.0, 1.0),
            0.1,
            SectionPressure::Fixed(0.0),
            Some(Arc::new(|_, _, _| 1.0)),
            0.0,
            &[],
            0.0,
        );
        assert!(thin.unwrap_err().to_string().contains("buffer width"));
    }
}
