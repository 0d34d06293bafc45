//! The body's part of the fluid's classical RK4 step with explicit coupling (SPEC §6;
//! thesis §4.4).
//!
//! The fluid stepper evaluates its right-hand side four times per step, at t0, t0 + dt/2,
//! t0 + dt/2, t0 + dt. At each stage k the runner
//!
//! 1. places the ghosts rigidly with the body's current stage state ([`Rk4Stepper::state`])
//!    and, for the pressure mirror, the acceleration of the previous stage
//!    ([`Rk4Stepper::stage_acceleration`]: explicit coupling),
//! 2. computes the fluid right-hand side and, in the same pass, the fluid force and torque on
//!    the body,
//! 3. calls [`Rk4Stepper::stage`] with that load, which evaluates the body rates
//!    k_k = (v_k, q̈_k) with [`RigidBody::dynamics`] and returns the state of the next stage with
//!    the same weights as the fluid:
//!
//! ```text
//! y1 = y0 + dt/2 k1,   y2 = y0 + dt/2 k2,   y3 = y0 + dt k3,
//! y(t0 + dt) = y0 + dt/6 (k1 + 2 k2 + 2 k3 + k4),        y = (x_G, y_G, θ, v_Gx, v_Gy, ω).
//! ```
//!
//! The angle is integrated like a coordinate. Constraints are enforced on every state handed
//! out: a fixed body stays at y0 with zero velocity; a prescribed body takes its law's state at
//! the next stage time; locked coordinates keep their y0 value and zero velocity; a pivot body
//! integrates (θ, ω) and places G rigidly, r_G = P + R(θ − θ0)(r_G0 − P),
//! v_G = ω ẑ × (r_G − P), so |r_G − P| never drifts. The powers of [`Powers`] are integrated
//! with the same weights ([`Rk4Stepper::work`]), so that ΔE of [`RigidBody::energy`] over the
//! step equals the work up to the time-integration error, as the fluid's energy terms are
//! (SPEC §7).

use crate::body::{Dynamics, Powers, RigidBody};
use crate::error::RigidError;
use crate::motion::Motion;
use crate::state::BodyState;
use crate::vec2::{add, perp, rotate, scale, sub};
use marea_time::RK4;

/// Stage times as fractions of dt (the fluid's tableau, [`marea_time::RK4`]).
const C: [f64; 4] = RK4.c;
/// Stage weights as fractions of dt.
const W: [f64; 4] = RK4.b;
/// Fractions of dt from y0 to the next stage state.
const NEXT: [f64; 3] = [RK4.a[1], RK4.a[2], RK4.a[3]];

/// One body's RK4 stepper: holds y0, the current stage state, the accumulated increment and
/// the stage work. Reuse one per body across steps ([`Rk4Stepper::stage_acceleration`] carries
/// over from the last stage of the previous step).
#[derive(Clone, Debug)]
pub struct Rk4Stepper {
    t0: f64,
    dt: f64,
    gravity: [f64; 2],
    y0: BodyState,
    current: BodyState,
    increment: [f64; 6],
    next_stage: usize,
    /// For a pivot body: r_G0 − P and θ0.
    pivot_lever: Option<([f64; 2], f64)>,
    acceleration: [f64; 3],
    dynamics: Option<Dynamics>,
    work: Powers,
}

impl Default for Rk4Stepper {
    fn default() -> Self {
        Self::new()
    }
}

impl Rk4Stepper {
    /// An idle stepper (stage acceleration zero until a stage has been evaluated).
    pub fn new() -> Self {
        Self {
            t0: 0.0,
            dt: 0.0,
            gravity: [0.0, 0.0],
            y0: BodyState::default(),
            current: BodyState::default(),
            increment: [0.0; 6],
            next_stage: 4,
            pivot_lever: None,
            acceleration: [0.0; 3],
            dynamics: None,
            work: Powers::default(),
        }
    }

    /// Starts a step of `dt` (s) from time `t0` and state `state` (projected on the body's
    /// constraints, [`RigidBody::project`]) under `gravity` (m/s²).
    pub fn begin(
        &mut self,
        body: &RigidBody,
        t0: f64,
        dt: f64,
        state: &BodyState,
        gravity: [f64; 2],
    ) -> Result<(), RigidError> {
        crate::error::finite("step start time t0 (s)", t0)?;
        crate::error::positive("time step dt (s)", dt)?;
        crate::error::finite_point("gravity (m/s²)", gravity)?;
        if let Some((what, value)) = state.first_non_finite() {
            return Err(RigidError::NonFiniteState {
                what,
                value,
                time: t0,
            });
        }
        let y0 = body.project(t0, state);
        self.t0 = t0;
        self.dt = dt;
        self.gravity = gravity;
        self.y0 = y0;
        self.current = y0;
        self.increment = [0.0; 6];
        self.next_stage = 0;
        self.work = Powers::default();
        self.pivot_lever = match body.motion() {
            Motion::Pivot { point } => Some((sub(y0.position, *point), y0.angle)),
            _ => None,
        };
        Ok(())
    }

    /// The state of the stage due (y0 before stage 0; the last returned state after), at which
    /// the ghosts are placed and the fluid load is computed.
    pub fn state(&self) -> BodyState {
        self.current
    }

    /// The time of the stage due, t0 + c_k dt (s); t0 + dt once the step is complete.
    pub fn stage_time(&self) -> f64 {
        self.t0 + C.get(self.next_stage).copied().unwrap_or(1.0) * self.dt
    }

    /// The stage due (0..=3), or 4 when the step is complete.
    pub fn next_stage(&self) -> usize {
        self.next_stage
    }

    /// Evaluates stage `k` (0..=3, in order) with the fluid load `fluid` = (F_x, F_y, torque
    /// about G) computed at [`Rk4Stepper::state`], and returns the state of the next stage:
    /// y0 + dt/2 k1, y0 + dt/2 k2, y0 + dt k3, and for k = 3 the new state
    /// y0 + dt/6 (k1 + 2k2 + 2k3 + k4). `body` must be the body given to
    /// [`Rk4Stepper::begin`].
    pub fn stage(
        &mut self,
        body: &RigidBody,
        k: usize,
        fluid: [f64; 3],
    ) -> Result<BodyState, RigidError> {
        if k != self.next_stage || k > 3 {
            return Err(RigidError::StageOrder {
                expected: self.next_stage,
                got: k,
            });
        }
        let dt = self.dt;
        let t = self.t0 + C[k] * dt;
        let s = self.current;
        let d = body.dynamics(t, &s, fluid, self.gravity);
        let a = d.acceleration;
        let rates = [s.velocity[0], s.velocity[1], s.omega, a[0], a[1], a[2]];
        for (inc, r) in self.increment.iter_mut().zip(rates) {
            *inc += W[k] * dt * r;
        }
        self.work.add_scaled(W[k] * dt, &d.power);
        let y0 = self.y0.to_array();
        let mut next = [0.0; 6];
        for i in 0..6 {
            next[i] = if k < 3 {
                y0[i] + NEXT[k] * dt * rates[i]
            } else {
                y0[i] + self.increment[i]
            };
        }
        let t_next = self.t0 + C.get(k + 1).copied().unwrap_or(1.0) * dt;
        let next = self.constrain(body, t_next, BodyState::from_array(next));
        if let Some((what, value)) = next.first_non_finite() {
            return Err(RigidError::NonFiniteState {
                what,
                value,
                time: t_next,
            });
        }
        self.current = next;
        self.acceleration = a;
        self.dynamics = Some(d);
        self.next_stage = k + 1;
        Ok(next)
    }

    /// Acceleration (a_Gx, a_Gy, α) of the last stage evaluated, for the pressure mirror of the
    /// next stage (explicit coupling); zero before any stage.
    pub fn stage_acceleration(&self) -> [f64; 3] {
        self.acceleration
    }

    /// Everything [`RigidBody::dynamics`] returned at the last stage evaluated (loads,
    /// constraint reaction, powers).
    pub fn stage_dynamics(&self) -> Option<&Dynamics> {
        self.dynamics.as_ref()
    }

    /// The powers integrated with the RK4 weights over the stages evaluated so far in this step
    /// (J/m); after stage 3, the work over the step.
    pub fn work(&self) -> Powers {
        self.work
    }

    /// One whole step: `fluid(k, t_k, state_k)` gives the fluid load at each stage. Returns the
    /// state at t0 + dt.
    pub fn step(
        &mut self,
        body: &RigidBody,
        t0: f64,
        dt: f64,
        state: &BodyState,
        gravity: [f64; 2],
        mut fluid: impl FnMut(usize, f64, &BodyState) -> [f64; 3],
    ) -> Result<BodyState, RigidError> {
        self.begin(body, t0, dt, state, gravity)?;
        let mut out = self.current;
        for k in 0..4 {
            let load = fluid(k, self.stage_time(), &self.current);
            out = self.stage(body, k, load)?;
        }
        Ok(out)
    }

    fn constrain(&self, body: &RigidBody, t: f64, mut s: BodyState) -> BodyState {
        match body.motion() {
            Motion::Fixed => self.y0,
            Motion::Prescribed(law) => law.kinematics(t).state(),
            Motion::Free { locks } => {
                let m = locks.mask();
                if m[0] {
                    s.position[0] = self.y0.position[0];
                    s.velocity[0] = 0.0;
                }
                if m[1] {
                    s.position[1] = self.y0.position[1];
                    s.velocity[1] = 0.0;
                }
                if m[2] {
                    s.angle = self.y0.angle;
                    s.omega = 0.0;
                }
                s
            }
            Motion::Pivot { point } => {
                let (lever0, theta0) = self.pivot_lever.unwrap_or(([0.0, 0.0], 0.0));
                let lever = rotate(s.angle - theta0, lever0);
                s.position = add(*point, lever);
                s.velocity = scale(s.omega, perp(lever));
                s
            }
        }
    }
}
