//! Explicit fluid–body coupling (SPEC §6; thesis §4.4): the solids of a scene ([`Walls`]) with
//! some of them driven by rigid bodies ([`marea_rigid::RigidBody`]).
//!
//! [`Coupled`] is the [`GhostBoundary`] the fluid steps with. It delegates the ghosts to the
//! walls and, for each body, advances the body inside every Runge–Kutta stage:
//!
//! 1. [`GhostBoundary::begin_step`]: the body's stepper starts from its state at t0; the
//!    body's solid is placed at that state (its [`DrivenLaw`]);
//! 2. after each stage's right-hand side, [`GhostBoundary::stage_loads`] hands the body the
//!    load its ghosts received from the fluid at that stage (the exact opposite of what they
//!    did to the fluid, SPEC §5), about its centre of mass G; the body takes the same RK4 stage
//!    as the fluid and its solid is moved to the next stage's pose, with the acceleration of
//!    the stage just evaluated for the pressure mirror (explicit coupling);
//! 3. after stage 4 the body holds its state at t0 + dt.
//!
//! The wall contact's impulses on a body (when `numerics.wall_contact` is on) are applied to
//! it as velocity jumps after the step, so fluid + body momentum stays conserved.
//!
//! **Body contact** (a simple penalty model, beyond the thesis): at every stage, each surface
//! sample of a body ([`Walls::surface_samples`], about one per Δx) closer than one particle
//! spacing Δx to another solid, with overlap δ = Δx − distance, feels `f = (k δ − c v_n) n`
//! (never pulling) along that solid's outward normal n (v_n: the sample's normal velocity
//! relative to the other solid, a wall being at rest), applied at the sample. Between two
//! bodies i < j only i's samples are tested, m is the reduced mass and j receives the
//! opposite force at the same point, so the pair conserves momentum. A body thus rests about Δx from a wall, which leaves room for the one layer of
//! fluid particles caught under it (measured: with a zero gap that layer is crushed to
//! ρ = 1.45 ρ0 and the run stops). The stiffness and damping are set from the body's mass
//! and the step, `k = m (0.2/Δt)² / N`, `c = m (0.2/Δt) / N` (N: samples in contact), so the
//! contact oscillates with a period of about 30 steps (resolved by RK4) and at rest carries
//! the weight at δ = 25 g Δt², far below Δx. The contact's work is reported apart
//! ([`CoupledBody::contact_work`]).

use marea_boundary::{DrivenLaw, Motion, RigidKinematics, Walls};
use marea_fluid::{BoundaryError, Contact, GhostBoundary, GhostParticle, SolidLoad, StageView};
use marea_rigid::{BodyState, Powers, RigidBody, RigidError, Rk4Stepper};
use marea_time::RK4;
use nalgebra::{Point2, Vector2};
use std::sync::Arc;

/// A rigid body driving one solid of the walls.
#[derive(Debug)]
pub struct CoupledBody {
    /// Name (the solid's name).
    pub name: String,
    /// Index of its solid in the walls.
    pub solid: usize,
    /// Mass properties, motion kind, springs, internal masses, external loads.
    pub body: Arc<RigidBody>,
    /// Current state (G, θ, v_G, ω).
    pub state: BodyState,
    /// G and θ at t = 0: the solid's geometry is given at this pose.
    pub start: BodyState,
    stepper: Rk4Stepper,
    law: Arc<DrivenLaw>,
    /// Work done on the body since the start, by kind (J/m), RK4-weighted.
    pub work: Powers,
    /// Impulses of the wall contact received since the start, `[Jx, Jy, J_torque]`.
    pub contact_impulse: [f64; 3],
    /// Surface samples in the body frame (the fluid frame at t = 0), for the body contact.
    samples: Vec<Point2<f64>>,
    /// Work of the body-contact forces on the body since the start (J/m), RK4-weighted
    /// (`work.fluid` holds the fluid's work only).
    pub contact_work: f64,
    /// Largest overlap δ = Δx − distance to another solid seen at a stage (m); above Δx the
    /// body entered the other solid.
    pub max_penetration: f64,
    step_contact_work: f64,
    /// Kinetic-energy changes of the body made by the wall contact's impulses, summed (J/m):
    /// the velocity jumps are not a work of a force over time, so they are counted apart.
    pub wall_contact_energy: f64,
}

impl CoupledBody {
    /// The motion to give the body's solid when adding it to the walls (reference point and
    /// torque centre: G at t = 0), and the law that drives it.
    pub fn solid_motion(start: &BodyState) -> (Motion, Arc<DrivenLaw>) {
        let law = Arc::new(DrivenLaw::new());
        let motion = Motion::Prescribed {
            centre: Point2::new(start.position[0], start.position[1]),
            law: law.clone(),
        };
        (motion, law)
    }

    /// A coupled body on solid `solid` of the walls, driven by `law` (from
    /// [`CoupledBody::solid_motion`]), starting in `state`.
    pub fn new(
        name: &str,
        solid: usize,
        body: Arc<RigidBody>,
        state: BodyState,
        law: Arc<DrivenLaw>,
    ) -> Self {
        let b = Self {
            name: name.to_string(),
            solid,
            body,
            start: state,
            state,
            stepper: Rk4Stepper::new(),
            law,
            work: Powers::default(),
            contact_impulse: [0.0; 3],
            samples: Vec::new(),
            contact_work: 0.0,
            max_penetration: 0.0,
            step_contact_work: 0.0,
            wall_contact_energy: 0.0,
        };
        b.drive(&state, [0.0; 3]);
        b
    }

    /// The body's energy balance at time `t` under `gravity`: `(ΔE, W_contact, W_other)` —
    /// ΔE = E_K + E_P + E_elastic now minus at the start, the contacts' work (the penalty
    /// forces' plus the wall contact's energy jumps) and the work of external loads, dampers,
    /// actuators and constraints (J/m). Its residual is ΔE − W_fluid − W_contact − W_other.
    pub fn energy_balance(&self, t: f64, gravity: [f64; 2]) -> (f64, f64, f64) {
        let de = self.body.energy(t, &self.state, gravity).total()
            - self.body.energy(0.0, &self.start, gravity).total();
        let w = &self.work;
        (
            de,
            self.contact_work + self.wall_contact_energy,
            w.external + w.damping + w.actuator + w.constraint,
        )
    }

    /// Places the solid at `s` with acceleration `a` (the kinematics relative to the start).
    fn drive(&self, s: &BodyState, a: [f64; 3]) {
        self.law.set(RigidKinematics {
            displacement: Vector2::new(
                s.position[0] - self.start.position[0],
                s.position[1] - self.start.position[1],
            ),
            angle: s.angle - self.start.angle,
            velocity: Vector2::new(s.velocity[0], s.velocity[1]),
            omega: s.omega,
            acceleration: Vector2::new(a[0], a[1]),
            alpha: a[2],
        });
    }
}

/// A body's surface sample within Δx of another solid: the sample, the overlap, the other
/// solid's outward normal and the body driving that solid, if any.
type ContactHit = (Point2<f64>, f64, Vector2<f64>, Option<usize>);

/// The walls of a scene with the bodies that drive some of them.
#[derive(Debug)]
pub struct Coupled {
    /// All solids (fixed, prescribed and body-driven).
    pub walls: Walls,
    /// The bodies.
    pub bodies: Vec<CoupledBody>,
    gravity: [f64; 2],
    /// Whether a step is in progress (between `begin_step` and the last stage): a single
    /// right-hand-side evaluation outside a step does not move the bodies.
    in_step: bool,
    /// The step in progress (s), for the contact stiffness.
    dt: f64,
    /// Scratch of the body contact (reused every stage): loads per body, frames per solid,
    /// hits of one body.
    contact: Vec<[f64; 3]>,
    frames: Vec<nalgebra::Isometry2<f64>>,
    hits: Vec<ContactHit>,
    /// The body driving each solid (contact scratch).
    owner: Vec<Option<usize>>,
    /// Every body's stage state (contact scratch).
    states: Vec<BodyState>,
}

/// A body's dynamics failed during a step (its state became non-finite, or its stepper was
/// misused): returned by the coupler's stage callbacks, so the step stops there.
#[derive(Debug, thiserror::Error)]
#[error("body `{name}`: {error}")]
pub struct BodyError {
    /// The body's name.
    pub name: String,
    /// What the rigid solver reported.
    pub error: RigidError,
}

impl Coupled {
    /// Walls and bodies under `gravity` (m/s²).
    pub fn new(walls: Walls, mut bodies: Vec<CoupledBody>, gravity: [f64; 2]) -> Self {
        for b in &mut bodies {
            b.samples = walls.surface_samples(b.solid);
        }
        Self {
            walls,
            dt: 0.0,
            contact: Vec::new(),
            frames: Vec::new(),
            hits: Vec::new(),
            owner: Vec::new(),
            states: Vec::new(),
            bodies,
            gravity,
            in_step: false,
        }
    }

    /// The body-contact loads `(fx, fy, torque about G)` on every body at stage time `t`
    /// (module documentation) into `self.contact`, and the largest overlaps.
    ///
    /// Against a wall (or a prescribed solid) the other side is taken at rest. Between two
    /// bodies i < j only i's samples are tested against j, the damping acts on the relative
    /// normal velocity, the stiffness uses the reduced mass m_i m_j/(m_i + m_j), and j
    /// receives the opposite force at the same point: the pair's contact conserves their
    /// linear and angular momentum.
    fn contact_loads(&mut self, t: f64) {
        let n = self.bodies.len();
        self.contact.clear();
        self.contact.resize(n, [0.0; 3]);
        if n == 0 || self.dt <= 0.0 {
            return;
        }
        let ns = self.walls.solid_count();
        self.frames.clear();
        self.frames
            .extend((0..ns).map(|b| self.walls.frame_at(b, t)));
        // The body driving each solid, if any, and every body's stage state.
        self.owner.clear();
        self.owner.resize(ns, None);
        for (i, cb) in self.bodies.iter().enumerate() {
            self.owner[cb.solid] = Some(i);
        }
        self.states.clear();
        self.states
            .extend(self.bodies.iter().map(|cb| cb.stepper.state()));
        let gap = self.walls.dx();
        let rate = 0.2 / self.dt;
        for i in 0..n {
            let cb = &self.bodies[i];
            let s = self.states[i];
            let own = self.frames[cb.solid];
            // (sample, overlap, outward normal of the other solid, the other body)
            self.hits.clear();
            for q in &cb.samples {
                let p = own * q;
                let hit = (0..ns)
                    .filter(|&b| b != cb.solid && self.owner[b].is_none_or(|j| j > i))
                    .find_map(|b| {
                        self.walls
                            .proximity(b, &self.frames[b], p, gap)
                            .map(|(d, _, nrm)| (d, nrm, self.owner[b]))
                    });
                if let Some((depth, normal, other)) = hit {
                    self.hits.push((p, depth, normal, other));
                }
            }
            if self.hits.is_empty() {
                continue;
            }
            let mi = cb.body.mass_properties().mass();
            let count = self.hits.len() as f64;
            let mut penetration = 0.0f64;
            for &(p, depth, normal, other) in &self.hits {
                penetration = penetration.max(depth);
                let m = match other {
                    Some(j) => {
                        let mj = self.bodies[j].body.mass_properties().mass();
                        mi * mj / (mi + mj)
                    }
                    None => mi,
                };
                let (k, c) = (m * rate * rate / count, m * rate / count);
                let v = s.point_velocity([p.x, p.y]);
                let vo = other.map_or([0.0; 2], |j| self.states[j].point_velocity([p.x, p.y]));
                let vn = (v[0] - vo[0]) * normal.x + (v[1] - vo[1]) * normal.y;
                let mag = (k * depth - c * vn).max(0.0);
                let (fx, fy) = (normal.x * mag, normal.y * mag);
                let o = &mut self.contact[i];
                o[0] += fx;
                o[1] += fy;
                o[2] += (p.x - s.position[0]) * fy - (p.y - s.position[1]) * fx;
                if let Some(j) = other {
                    let sj = self.states[j];
                    let o = &mut self.contact[j];
                    o[0] -= fx;
                    o[1] -= fy;
                    o[2] -= (p.x - sj.position[0]) * fy - (p.y - sj.position[1]) * fx;
                }
            }
            let cb = &mut self.bodies[i];
            cb.max_penetration = cb.max_penetration.max(penetration);
        }
    }
}

impl GhostBoundary for Coupled {
    fn ghost_count(&self) -> usize {
        self.walls.ghost_count()
    }

    fn solid_count(&self) -> usize {
        self.walls.solid_count()
    }

    fn moving(&self) -> bool {
        !self.bodies.is_empty() || self.walls.moving()
    }

    fn place(
        &mut self,
        t: f64,
        ghosts: &mut [GhostParticle],
        node_x: &mut [f64],
        node_y: &mut [f64],
    ) {
        self.walls.place(t, ghosts, node_x, node_y);
    }

    fn max_speed(&self, t: f64, dt: f64) -> f64 {
        self.walls.max_speed(t, dt)
    }

    fn fields(&mut self, view: &StageView<'_>, ghosts: &mut [GhostParticle]) {
        self.walls.fields(view, ghosts);
    }

    fn torque_centre(&self, b: usize, t: f64) -> [f64; 2] {
        self.walls.torque_centre(b, t)
    }

    fn begin_step(&mut self, t: f64, dt: f64) -> Result<(), BoundaryError> {
        self.walls.begin_step(t, dt)?;
        self.in_step = true;
        self.dt = dt;
        let g = self.gravity;
        for cb in &mut self.bodies {
            cb.step_contact_work = 0.0;
            cb.stepper
                .begin(&cb.body, t, dt, &cb.state, g)
                .map_err(|error| BodyError {
                    name: cb.name.clone(),
                    error,
                })?;
            let s = cb.stepper.state();
            cb.drive(&s, cb.stepper.stage_acceleration());
        }
        Ok(())
    }

    fn stage_loads(
        &mut self,
        stage: usize,
        t: f64,
        loads: &[SolidLoad],
    ) -> Result<(), BoundaryError> {
        self.walls.stage_loads(stage, t, loads)?;
        if !self.in_step {
            return Ok(());
        }
        let last = RK4.is_last(stage);
        if last {
            self.in_step = false;
        }
        self.contact_loads(t);
        let w = RK4.b(stage);
        let dt = self.dt;
        for (cb, &c) in self.bodies.iter_mut().zip(&self.contact) {
            let Some(l) = loads.get(cb.solid) else {
                continue;
            };
            let f = l.force();
            // The walls' torque centre of a body's solid is G (its reference point).
            let load = [f[0] + c[0], f[1] + c[1], l.torque() + c[2]];
            let s = cb.stepper.state();
            let p_contact = c[0] * s.velocity[0] + c[1] * s.velocity[1] + c[2] * s.omega;
            cb.contact_work += w * dt * p_contact;
            cb.step_contact_work += w * dt * p_contact;
            let next = cb
                .stepper
                .stage(&cb.body, stage, load)
                .map_err(|error| BodyError {
                    name: cb.name.clone(),
                    error,
                })?;
            cb.drive(&next, cb.stepper.stage_acceleration());
            if last {
                cb.state = next;
                let w = cb.stepper.work();
                // The stepper counted the contact's work as the fluid's.
                cb.work.fluid += w.fluid - cb.step_contact_work;
                cb.work.external += w.external;
                cb.work.damping += w.damping;
                cb.work.actuator += w.actuator;
                cb.work.constraint += w.constraint;
            }
        }
        Ok(())
    }

    fn contact(&mut self, t: f64, c: &mut Contact<'_>) -> usize {
        let moved = self.walls.contact(t, c);
        if moved == 0 {
            return 0;
        }
        for cb in &mut self.bodies {
            let Some(j) = c.impulse.get(cb.solid).copied() else {
                continue;
            };
            if j == [0.0; 3] {
                continue;
            }
            // The impulse (about G) changes the body's momentum: Δv = J/m, Δω = J_θ/I_G; the
            // constraints then remove what a pivot or a lock does not allow.
            let mp = cb.body.mass_properties();
            let before = cb.body.energy(t, &cb.state, self.gravity).kinetic;
            let mut s = cb.state;
            s.velocity[0] += j[0] / mp.mass();
            s.velocity[1] += j[1] / mp.mass();
            s.omega += j[2] / mp.inertia();
            cb.state = cb.body.project(t, &s);
            cb.wall_contact_energy += cb.body.energy(t, &cb.state, self.gravity).kinetic - before;
            for k in 0..3 {
                cb.contact_impulse[k] += j[k];
            }
            cb.drive(&cb.state, cb.stepper.stage_acceleration());
        }
        moved
    }
}
