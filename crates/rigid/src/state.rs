//! The kinematic state of a rigid body and the rigid-motion formulas for its points.
//!
//! The body frame is attached to the body; G, the centre of mass, has body-frame coordinates
//! c ([`crate::MassProperties::centre`]). A body-frame point b is in the world at
//!
//! ```text
//! p = r_G + R(θ) (b − c),
//! v(p) = v_G + ω ẑ × (p − r_G),
//! a(p) = a_G + α ẑ × (p − r_G) − ω² (p − r_G),
//! ```
//!
//! with R(θ) the counter-clockwise rotation by the body angle θ (θ = 0: body and world axes
//! coincide).

use crate::vec2::{add, perp, rotate, scale, sub};
use nalgebra::{Isometry2, UnitComplex, Vector2};

/// Position, angle and velocities of a body (SI units: m, rad, m/s, rad/s).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BodyState {
    /// r_G: the centre of mass G in the world (m).
    pub position: [f64; 2],
    /// θ: angle of the body frame, counter-clockwise from the world axes (rad). Integrated
    /// like a coordinate: it is not wrapped to (−π, π].
    pub angle: f64,
    /// v_G: velocity of G (m/s).
    pub velocity: [f64; 2],
    /// ω = dθ/dt (rad/s, counter-clockwise positive).
    pub omega: f64,
}

impl BodyState {
    /// A body at rest with G at `position` and angle `angle`.
    pub fn at_rest(position: [f64; 2], angle: f64) -> Self {
        Self {
            position,
            angle,
            ..Self::default()
        }
    }

    /// World position of the body-frame point `body_point`, for a body whose centre of mass
    /// has body-frame coordinates `centre`: r_G + R(θ)(b − c).
    pub fn world_point(&self, centre: [f64; 2], body_point: [f64; 2]) -> [f64; 2] {
        add(self.position, rotate(self.angle, sub(body_point, centre)))
    }

    /// The world vector R(θ) d of the body-frame vector `d`.
    pub fn world_vector(&self, d: [f64; 2]) -> [f64; 2] {
        rotate(self.angle, d)
    }

    /// Velocity of the body point now at the world position `point`: v_G + ω ẑ × (p − r_G)
    /// (m/s).
    pub fn point_velocity(&self, point: [f64; 2]) -> [f64; 2] {
        add(
            self.velocity,
            scale(self.omega, perp(sub(point, self.position))),
        )
    }

    /// Acceleration of the body point now at the world position `point`, given the body
    /// acceleration `acceleration` = (a_Gx, a_Gy, α) (m/s², rad/s²):
    /// a_G + α ẑ × r − ω² r with r = p − r_G.
    pub fn point_acceleration(&self, point: [f64; 2], acceleration: [f64; 3]) -> [f64; 2] {
        let r = sub(point, self.position);
        let tangential = scale(acceleration[2], perp(r));
        let centripetal = scale(-self.omega * self.omega, r);
        add(
            add([acceleration[0], acceleration[1]], tangential),
            centripetal,
        )
    }

    /// The placement body frame → world as a nalgebra isometry (for laying out ghosts):
    /// p = T + R(θ) b with T = r_G − R(θ) c.
    pub fn isometry(&self, centre: [f64; 2]) -> Isometry2<f64> {
        let t = sub(self.position, rotate(self.angle, centre));
        Isometry2::from_parts(
            Vector2::new(t[0], t[1]).into(),
            UnitComplex::new(self.angle),
        )
    }

    /// The state as the vector (x_G, y_G, θ, v_Gx, v_Gy, ω).
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.position[0],
            self.position[1],
            self.angle,
            self.velocity[0],
            self.velocity[1],
            self.omega,
        ]
    }

    /// The state from the vector (x_G, y_G, θ, v_Gx, v_Gy, ω).
    pub fn from_array(y: [f64; 6]) -> Self {
        Self {
            position: [y[0], y[1]],
            angle: y[2],
            velocity: [y[3], y[4]],
            omega: y[5],
        }
    }

    /// The first non-finite component, named with its unit.
    pub(crate) fn first_non_finite(&self) -> Option<(&'static str, f64)> {
        const NAMES: [&str; 6] = [
            "x_G (m)",
            "y_G (m)",
            "angle (rad)",
            "v_Gx (m/s)",
            "v_Gy (m/s)",
            "omega (rad/s)",
        ];
        self.to_array()
            .into_iter()
            .zip(NAMES)
            .find(|(v, _)| !v.is_finite())
            .map(|(v, n)| (n, v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    #[test]
    fn rigid_point_formulas() {
        let s = BodyState {
            position: [1.0, 2.0],
            angle: 0.3,
            velocity: [0.5, -0.25],
            omega: 2.0,
        };
        let c = [0.1, 0.2];
        let b = [1.1, 0.2];
        // Body point 1 m along the body x axis from G.
        let p = s.world_point(c, b);
        let r = [0.3f64.cos(), 0.3f64.sin()];
        assert!((p[0] - (1.0 + r[0])).abs() < 1e-15 && (p[1] - (2.0 + r[1])).abs() < 1e-15);
        // The isometry gives the same point.
        let q = s.isometry(c) * Point2::new(b[0], b[1]);
        assert!((q.x - p[0]).abs() < 1e-14 && (q.y - p[1]).abs() < 1e-14);
        // v = v_G + ω ẑ×r.
        let v = s.point_velocity(p);
        assert!((v[0] - (0.5 - 2.0 * r[1])).abs() < 1e-15);
        assert!((v[1] - (-0.25 + 2.0 * r[0])).abs() < 1e-15);
        // a = a_G + α ẑ×r − ω² r.
        let a = s.point_acceleration(p, [1.0, 0.0, 3.0]);
        assert!((a[0] - (1.0 - 3.0 * r[1] - 4.0 * r[0])).abs() < 1e-14);
        assert!((a[1] - (3.0 * r[0] - 4.0 * r[1])).abs() < 1e-14);
    }

    #[test]
    fn point_velocity_is_the_time_derivative_of_the_point() {
        // Central difference of the world position of a body point against point_velocity.
        let s0 = BodyState {
            position: [0.2, -0.4],
            angle: 1.1,
            velocity: [0.3, 0.7],
            omega: -1.3,
        };
        let c = [0.5, 0.5];
        let b = [1.0, -0.5];
        let h = 1e-6;
        let at = |t: f64| BodyState {
            position: [
                s0.position[0] + t * s0.velocity[0],
                s0.position[1] + t * s0.velocity[1],
            ],
            angle: s0.angle + t * s0.omega,
            ..s0
        };
        let pp = at(h).world_point(c, b);
        let pm = at(-h).world_point(c, b);
        let v = s0.point_velocity(s0.world_point(c, b));
        for d in 0..2 {
            assert!(((pp[d] - pm[d]) / (2.0 * h) - v[d]).abs() < 1e-8);
        }
    }
}
