//! Prescribed motion of a solid (SPEC §6, motion kinds "fixed" and "prescribed"; issue 3
//! item 5): the rigid placement of its ghosts at time t and the velocity and acceleration of
//! its surface, which the velocity mirrors (u_B) and the Neumann pressure (a_B) use.
//!
//! A rigid motion about a reference point c (fluid frame, at t = 0) is a displacement d(t) of
//! c and a rotation θ(t) about it: a body-frame point r0 is at
//!
//! ```text
//! r(t) = c + d(t) + R(θ(t)) (r0 − c),
//! u(r) = ḋ + θ̇ ẑ × (r − c − d),
//! a(r) = d̈ + θ̈ ẑ × (r − c − d) − θ̇² (r − c − d).
//! ```

use nalgebra::{Isometry2, Point2, Vector2};
use std::f64::consts::PI;
use std::fmt::Debug;
use std::sync::Arc;

/// Displacement, rotation and their first two time derivatives at one instant (SI units:
/// m, rad, m/s, rad/s, m/s², rad/s²).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RigidKinematics {
    /// Displacement d of the reference point (m).
    pub displacement: Vector2<f64>,
    /// Rotation θ about the reference point, counter-clockwise (rad).
    pub angle: f64,
    /// ḋ (m/s).
    pub velocity: Vector2<f64>,
    /// θ̇ (rad/s).
    pub omega: f64,
    /// d̈ (m/s²).
    pub acceleration: Vector2<f64>,
    /// θ̈ (rad/s²).
    pub alpha: f64,
}

impl RigidKinematics {
    /// The placement body frame → fluid frame for reference point `centre` (fluid frame at
    /// t = 0): r = c + d + R(θ)(r0 − c).
    pub fn frame(&self, centre: Point2<f64>) -> Isometry2<f64> {
        let rot = nalgebra::UnitComplex::new(self.angle);
        let t = centre.coords + self.displacement - (rot * centre.coords);
        Isometry2::from_parts(t.into(), rot)
    }

    /// Velocity of the body point now at `r` (fluid frame): ḋ + θ̇ ẑ × (r − c − d).
    pub fn velocity_at(&self, centre: Point2<f64>, r: Point2<f64>) -> Vector2<f64> {
        let q = r - centre - self.displacement;
        self.velocity + self.omega * Vector2::new(-q.y, q.x)
    }

    /// Acceleration of the body point now at `r`: d̈ + θ̈ ẑ × q − θ̇² q, q = r − c − d.
    pub fn acceleration_at(&self, centre: Point2<f64>, r: Point2<f64>) -> Vector2<f64> {
        let q = r - centre - self.displacement;
        self.acceleration + self.alpha * Vector2::new(-q.y, q.x) - self.omega * self.omega * q
    }
}

/// A law of prescribed rigid motion: kinematics as a function of time.
pub trait MotionLaw: Send + Sync + Debug {
    /// The kinematics at time `t` (s).
    fn at(&self, t: f64) -> RigidKinematics;
}

/// Degree of freedom of a named motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dof {
    /// Horizontal translation x.
    Sway,
    /// Vertical translation y.
    Heave,
    /// Rotation about the reference point (amplitude in rad).
    Roll,
}

/// Half-cosine start-up ramp r(t) = (1 − cos(π t/T))/2 for t < T, 1 after, and its first two
/// derivatives. T = 0 means no ramp.
fn ramp(t: f64, t_ramp: f64) -> [f64; 3] {
    if t_ramp <= 0.0 || t >= t_ramp {
        return [1.0, 0.0, 0.0];
    }
    if t <= 0.0 {
        return [0.0, 0.0, 0.0];
    }
    let w = PI / t_ramp;
    [
        0.5 * (1.0 - (w * t).cos()),
        0.5 * w * (w * t).sin(),
        0.5 * w * w * (w * t).cos(),
    ]
}

fn along(dof: Dof, q: [f64; 3]) -> RigidKinematics {
    let mut k = RigidKinematics::default();
    match dof {
        Dof::Sway => {
            k.displacement.x = q[0];
            k.velocity.x = q[1];
            k.acceleration.x = q[2];
        }
        Dof::Heave => {
            k.displacement.y = q[0];
            k.velocity.y = q[1];
            k.acceleration.y = q[2];
        }
        Dof::Roll => {
            k.angle = q[0];
            k.omega = q[1];
            k.alpha = q[2];
        }
    }
    k
}

/// q(t) = A r(t) sin(ω t + φ) along one degree of freedom, with the half-cosine start-up ramp
/// r(t) over `ramp` seconds (0: none). With φ = 0 and no ramp the start is smooth in position
/// but not in velocity; a ramp avoids the start-up impulse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sinusoidal {
    /// Degree of freedom.
    pub dof: Dof,
    /// Amplitude A (m, or rad for roll).
    pub amplitude: f64,
    /// Angular frequency ω (rad/s).
    pub omega: f64,
    /// Phase φ (rad).
    pub phase: f64,
    /// Ramp duration T (s); 0 for none.
    pub ramp: f64,
}

impl MotionLaw for Sinusoidal {
    fn at(&self, t: f64) -> RigidKinematics {
        let (a, w) = (self.amplitude, self.omega);
        let arg = w * t + self.phase;
        let s = [a * arg.sin(), a * w * arg.cos(), -a * w * w * arg.sin()];
        let r = ramp(t, self.ramp);
        // (r s)' = r' s + r s', (r s)'' = r'' s + 2 r' s' + r s''.
        along(
            self.dof,
            [
                r[0] * s[0],
                r[1] * s[0] + r[0] * s[1],
                r[2] * s[0] + 2.0 * r[1] * s[1] + r[0] * s[2],
            ],
        )
    }
}

/// A velocity ramp along one degree of freedom: q̇ rises linearly from 0 to `rate` over
/// `duration` seconds, then stays constant (q = rate t²/(2T), then rate (t − T/2)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ramp {
    /// Degree of freedom.
    pub dof: Dof,
    /// Final rate (m/s, or rad/s for roll).
    pub rate: f64,
    /// Ramp duration T (s); 0 for an impulsive start.
    pub duration: f64,
}

impl MotionLaw for Ramp {
    fn at(&self, t: f64) -> RigidKinematics {
        let (v, tr) = (self.rate, self.duration);
        let t = t.max(0.0);
        let q = if tr > 0.0 && t < tr {
            [0.5 * v * t * t / tr, v * t / tr, v / tr]
        } else {
            [v * (t - 0.5 * tr.max(0.0)), v, 0.0]
        };
        along(self.dof, q)
    }
}

/// q(t) along one degree of freedom through tabulated samples `(t_k, q_k)` (a measured
/// wave-maker paddle history, say), by the natural cubic spline through them (C²: position,
/// velocity and acceleration continuous; de Boor, *A Practical Guide to Splines*, ch. IV).
/// Before the first sample q = q_0, after the last q = q_n, both at rest (the paddle holds
/// its last position, as DualSPHysics does with a motion file).
#[derive(Clone, Debug, PartialEq)]
pub struct Tabulated {
    /// Degree of freedom.
    pub dof: Dof,
    times: Vec<f64>,
    values: Vec<f64>,
    /// Second derivatives of the spline at the knots.
    second: Vec<f64>,
}

impl Tabulated {
    /// The spline through `(times[k], values[k])`. Errors (as text) with fewer than two
    /// samples, different lengths, non-finite values or times not strictly increasing.
    pub fn new(dof: Dof, times: Vec<f64>, values: Vec<f64>) -> Result<Self, String> {
        let n = times.len();
        if n < 2 || values.len() != n {
            return Err(format!(
                "a tabulated motion needs at least two (t, q) samples of equal count, got {} \
                 times and {} values",
                n,
                values.len()
            ));
        }
        if let Some(k) = (0..n).find(|&k| !(times[k].is_finite() && values[k].is_finite())) {
            return Err(format!(
                "sample {k} is not finite: ({}, {})",
                times[k], values[k]
            ));
        }
        if let Some(k) = (1..n).find(|&k| times[k] <= times[k - 1]) {
            return Err(format!(
                "times must increase strictly: t[{}] = {} follows t[{}] = {}",
                k,
                times[k],
                k - 1,
                times[k - 1]
            ));
        }
        // Natural spline: M_0 = M_{n-1} = 0; for interior k
        // h_{k-1} M_{k-1} + 2 (h_{k-1} + h_k) M_k + h_k M_{k+1} = 6 (Δ_k − Δ_{k-1}).
        let mut second = vec![0.0; n];
        if n > 2 {
            let m = n - 2;
            let h: Vec<f64> = (0..n - 1).map(|k| times[k + 1] - times[k]).collect();
            let d: Vec<f64> = (0..n - 1)
                .map(|k| (values[k + 1] - values[k]) / h[k])
                .collect();
            let (mut diag, mut rhs) = (vec![0.0; m], vec![0.0; m]);
            for i in 0..m {
                diag[i] = 2.0 * (h[i] + h[i + 1]);
                rhs[i] = 6.0 * (d[i + 1] - d[i]);
            }
            // Thomas algorithm (sub- and super-diagonal h[i+1] between rows i and i+1).
            for i in 1..m {
                let w = h[i] / diag[i - 1];
                diag[i] -= w * h[i];
                rhs[i] -= w * rhs[i - 1];
            }
            second[m] = rhs[m - 1] / diag[m - 1];
            for i in (0..m - 1).rev() {
                second[i + 1] = (rhs[i] - h[i + 1] * second[i + 2]) / diag[i];
            }
        }
        Ok(Self {
            dof,
            times,
            values,
            second,
        })
    }

    /// `[q, q̇, q̈]` at time t.
    pub fn sample(&self, t: f64) -> [f64; 3] {
        let n = self.times.len();
        if t <= self.times[0] {
            return [self.values[0], 0.0, 0.0];
        }
        if t >= self.times[n - 1] {
            return [self.values[n - 1], 0.0, 0.0];
        }
        let k = self.times.partition_point(|&x| x <= t).clamp(1, n - 1) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let h = t1 - t0;
        let (a, b) = ((t1 - t) / h, (t - t0) / h);
        let (m0, m1) = (self.second[k], self.second[k + 1]);
        let (y0, y1) = (self.values[k], self.values[k + 1]);
        let q = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let dq =
            (y1 - y0) / h - (3.0 * a * a - 1.0) / 6.0 * h * m0 + (3.0 * b * b - 1.0) / 6.0 * h * m1;
        let ddq = a * m0 + b * m1;
        [q, dq, ddq]
    }

    /// Time of the first and last sample (s).
    pub fn span(&self) -> (f64, f64) {
        (self.times[0], self.times[self.times.len() - 1])
    }

    /// Largest |q̇| over the samples' intervals (checked at each knot and mid-interval).
    pub fn max_rate(&self) -> f64 {
        let mut m: f64 = 0.0;
        for w in self.times.windows(2) {
            for t in [w[0], 0.5 * (w[0] + w[1])] {
                m = m.max(self.sample(t)[1].abs());
            }
        }
        m
    }
}

impl MotionLaw for Tabulated {
    fn at(&self, t: f64) -> RigidKinematics {
        along(self.dof, self.sample(t))
    }
}

/// How a solid moves.
#[derive(Clone, Debug, Default)]
pub enum Motion {
    /// At rest.
    #[default]
    Fixed,
    /// The geometry stays in place but its surface moves tangentially at `velocity` (m/s): a
    /// belt, or the moving wall of a Couette flow along a periodic direction. Only the
    /// tangential part matters; a normal part would make the wall permeable and is refused by
    /// the case checks.
    Sliding {
        /// Surface velocity (m/s).
        velocity: Vector2<f64>,
    },
    /// Prescribed rigid motion about `centre` (fluid frame at t = 0).
    Prescribed {
        /// Reference point c (m).
        centre: Point2<f64>,
        /// The law.
        law: Arc<dyn MotionLaw>,
    },
    /// Rigid motion about `centre` set from outside, stage by stage: the pose of a body whose
    /// motion a rigid-body solver computes (SPEC §6). The driver of the step sets `pose`
    /// ([`crate::Walls::drive`]) before each stage: position and velocity of the stage, and
    /// the acceleration of the last evaluated stage for the pressure mirror's Neumann
    /// condition (explicit coupling). It is the solid's state, not a function of time.
    Driven {
        /// Reference point c (m): the body's centre of mass at t = 0.
        centre: Point2<f64>,
        /// Kinematics relative to the pose at t = 0.
        pose: RigidKinematics,
    },
}

impl Motion {
    /// Whether the geometry moves (ghosts re-placed at every stage).
    pub fn moves_geometry(&self) -> bool {
        matches!(self, Motion::Prescribed { .. } | Motion::Driven { .. })
    }

    /// Reference point of a moving solid (the origin for fixed and sliding ones).
    pub fn centre(&self) -> Point2<f64> {
        match self {
            Motion::Prescribed { centre, .. } | Motion::Driven { centre, .. } => *centre,
            Motion::Fixed | Motion::Sliding { .. } => Point2::origin(),
        }
    }

    /// A driven solid at rest at its pose of t = 0, about `centre`.
    pub fn driven(centre: Point2<f64>) -> Self {
        Motion::Driven {
            centre,
            pose: RigidKinematics::default(),
        }
    }

    /// Placement and kinematics at time t (identity and zeros when fixed or sliding).
    pub fn state(&self, t: f64) -> (Isometry2<f64>, RigidKinematics, Point2<f64>) {
        match self {
            Motion::Fixed | Motion::Sliding { .. } => (
                Isometry2::identity(),
                RigidKinematics::default(),
                Point2::origin(),
            ),
            Motion::Prescribed { centre, law } => {
                let k = law.at(t);
                (k.frame(*centre), k, *centre)
            }
            Motion::Driven { centre, pose } => (pose.frame(*centre), *pose, *centre),
        }
    }

    /// Velocity and acceleration of the surface point now at `r` (fluid frame) at time t.
    pub fn surface_motion(
        &self,
        t: f64,
        kin: &RigidKinematics,
        centre: Point2<f64>,
        r: Point2<f64>,
    ) -> (Vector2<f64>, Vector2<f64>) {
        let _ = t;
        match self {
            Motion::Fixed => (Vector2::zeros(), Vector2::zeros()),
            Motion::Sliding { velocity } => (*velocity, Vector2::zeros()),
            Motion::Prescribed { .. } | Motion::Driven { .. } => {
                (kin.velocity_at(centre, r), kin.acceleration_at(centre, r))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The natural spline reproduces a cubic's interior exactly enough, interpolates its
    /// samples, has matching derivatives, and holds its end values outside the table.
    #[test]
    fn tabulated_spline() {
        let f = |t: f64| (2.0 * t).sin();
        let times: Vec<f64> = (0..=200).map(|k| k as f64 * 0.01).collect();
        let values: Vec<f64> = times.iter().map(|&t| f(t)).collect();
        let law = Tabulated::new(Dof::Roll, times, values).expect("valid table");
        for t in [0.5, 0.777, 1.3] {
            let [q, dq, ddq] = law.sample(t);
            assert!((q - f(t)).abs() < 1e-8, "q at {t}");
            assert!((dq - 2.0 * (2.0 * t).cos()).abs() < 1e-5, "q̇ at {t}");
            assert!((ddq + 4.0 * f(t)).abs() < 1e-3, "q̈ at {t}");
            let e = 1e-6;
            let num = (law.sample(t + e)[0] - law.sample(t - e)[0]) / (2.0 * e);
            assert!((num - dq).abs() < 1e-7);
        }
        assert_eq!(law.sample(-1.0), [0.0, 0.0, 0.0]);
        assert_eq!(law.sample(5.0), [f(2.0), 0.0, 0.0]);
        assert!(Tabulated::new(Dof::Sway, vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
        assert!(Tabulated::new(Dof::Sway, vec![0.0], vec![1.0]).is_err());
    }

    /// Velocities and accelerations of the named laws match central differences of their
    /// positions (and of their velocities), also through the ramp.
    #[test]
    fn derivatives_match_finite_differences() {
        let laws: Vec<Box<dyn MotionLaw>> = vec![
            Box::new(Sinusoidal {
                dof: Dof::Sway,
                amplitude: 0.1,
                omega: 3.0,
                phase: 0.4,
                ramp: 1.5,
            }),
            Box::new(Sinusoidal {
                dof: Dof::Roll,
                amplitude: 0.2,
                omega: 2.0,
                phase: 0.0,
                ramp: 0.0,
            }),
            Box::new(Ramp {
                dof: Dof::Heave,
                rate: 0.7,
                duration: 0.8,
            }),
        ];
        let c = Point2::new(0.3, -0.2);
        let r0 = Point2::new(1.0, 0.5);
        let e = 1e-5;
        for law in &laws {
            for &t in &[0.2, 0.7, 1.1, 2.3] {
                let pos = |t: f64| law.at(t).frame(c) * r0;
                let k = law.at(t);
                let r = pos(t);
                let v_fd = (pos(t + e) - pos(t - e)) / (2.0 * e);
                let v = k.velocity_at(c, r);
                assert!((v - v_fd).norm() < 1e-7, "{law:?} t = {t}: {v} vs {v_fd}");
                let vel = |t: f64| law.at(t).velocity_at(c, pos(t));
                let a_fd = (vel(t + e) - vel(t - e)) / (2.0 * e);
                let a = k.acceleration_at(c, r);
                assert!((a - a_fd).norm() < 1e-5, "{law:?} t = {t}: {a} vs {a_fd}");
            }
        }
    }

    #[test]
    fn ramp_starts_at_rest() {
        let s = Sinusoidal {
            dof: Dof::Heave,
            amplitude: 1.0,
            omega: 1.0,
            phase: 1.0,
            ramp: 2.0,
        };
        let k = s.at(0.0);
        assert_eq!(k.displacement.y, 0.0);
        assert_eq!(k.velocity.y, 0.0);
    }
}
