//! The fields of every ghost of a [`GhostSet`] for one evaluation of the right-hand side
//! (SPEC §4, items 1–4), in parallel and gather-style: each ghost interpolates the fluid at
//! its node r* ([`crate::interpolation`]) and applies the mirror rules ([`crate::mirror`]).
//!
//! Per ghost s (positions and normals placed in the fluid's frame by `frame`):
//!
//! 1. Γ*, [p*, u*, v*, e*] at r* by MLS (Shepard fallback); Method::Empty ⇒ inactive;
//! 2. χ = [`presence_factor`]`(Γ*, Γ_s*, full_presence)`;
//!    p_s = χ p* + ρ0 (g − a_B)·n (r_s − r*)·n (thesis eqs 4.4–4.5 and §4.3.1): the
//!    interpolated pressure falls to zero where the fluid does, so a ghost above the free
//!    surface carries no pressure and a body piercing the surface feels no suction or
//!    adhesion; ρ_s = ρ0 + p_s/c0².
//!
//!    The Neumann increment is *not* scaled by χ: it is the pressure the wall must provide
//!    to hold fluid against g − a_B, and vanishes on walls parallel to it (why, measured:
//!    docs/DESIGN_NOTES.md, "The Neumann increment of the ghost pressure").
//!
//!    Its density is the fluid's at the node, ρ* = ρ0 + p*/c0² (p* unscaled), as SPEC and
//!    the thesis write ∂p/∂n = ρ (g − a_B)·n: with ρ0 the ghosts continue a hydrostatic
//!    field more gently than the fluid's own ∇p = ρ g (by (ρ − ρ0)/ρ0 ≈ gH/c0², 0.5 % at
//!    the floor of a tank with c0 = 10 √(2gH)), and the δ-term between the fluid and its
//!    ghosts turns that mismatch into a steady loss of the rest state's energy (measured:
//!    docs/DESIGN_NOTES.md, "`standing_wave`'s rest drift").
//! 3. u_s^div, u_s^visc by the De Leffe et al. (2011) mirrors; with
//!    [`DivergenceMirror::Wall`] u_s^div = u_B + (1 − χ)(u* − u_B): the wall's velocity where
//!    the node's support is full (χ = 1), the fluid's own velocity u* where the node sees a
//!    void (χ → 0).
//!
//!    χ here too because the ghost term of the continuity equation otherwise compresses
//!    fluid moving towards a wall it does not touch (why, measured: docs/DESIGN_NOTES.md,
//!    "The presence factor in the ghost divergence velocity").
//! 4. e_s = e* (∂e/∂n = 0).

use marea_kernels::Kernel;
use nalgebra::{Isometry2, Point2, Vector2};
use rayon::prelude::*;

use crate::ghosts::GhostSet;
use crate::interpolation::{InterpolationParams, Method, MlsAccumulator};
use crate::mirror::{
    DivergenceMirror, SlipCondition, density_from_pressure, mirror_energy, mirror_velocity,
    neumann_increment, presence_factor,
};
use crate::search::PointGrid;

/// Number of interpolated fields: p, u, v, e (in that order in the accumulator).
pub const FIELDS: usize = 4;

/// The accumulator the neighbour closure of [`GhostFields::compute`] feeds, with the fields
/// `[p, u, v, e]` of each fluid neighbour (pass e = 0 when the energy is not evolved).
pub type GhostAccumulator<'k, K> = MlsAccumulator<'k, K, FIELDS>;

/// Physical constants and thresholds of the ghost fields (SPEC §4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MirrorParams {
    /// Reference density ρ0 (kg/m³).
    pub rho0: f64,
    /// Speed of sound c0 (m/s) of the linear state equation.
    pub c0: f64,
    /// Body force per unit mass g (m/s²), in the fluid's frame.
    pub gravity: Vector2<f64>,
    /// Wall condition of the viscous mirror.
    pub slip: SlipCondition,
    /// Interpolation thresholds (empty support, MLS conditioning) and whether the fits are
    /// bounded.
    pub interpolation: InterpolationParams,
    /// Γ* + Γ_s* at or above which the support counts as full of fluid, χ = 1 (default 0.95;
    /// see [`presence_factor`]).
    pub full_presence: f64,
    /// The ghost velocity of the continuity equation (default: SPEC's mirror).
    pub divergence: DivergenceMirror,
}

impl MirrorParams {
    /// Constants with the default thresholds.
    pub fn new(rho0: f64, c0: f64, gravity: Vector2<f64>, slip: SlipCondition) -> Self {
        Self {
            rho0,
            c0,
            gravity,
            slip,
            interpolation: InterpolationParams::default(),
            full_presence: 0.95,
            divergence: DivergenceMirror::Mirror,
        }
    }
}

/// Velocity and acceleration of the body at a boundary point (m/s, m/s², fluid's frame).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct WallMotion {
    /// u_B.
    pub velocity: Vector2<f64>,
    /// a_B = Du_B/Dt.
    pub acceleration: Vector2<f64>,
}

/// The state of one ghost (see the module docs for the rules).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GhostState {
    /// Pressure p_s (Pa).
    pub p: f64,
    /// Density ρ_s = ρ0 + p_s/c0² (kg/m³).
    pub rho: f64,
    /// Velocity for the divergence, u_B + w*_τ − w*_n (m/s); with [`DivergenceMirror::Wall`]
    /// u_B + (1 − χ)(u* − u_B) (see the module docs, item 3).
    pub u_div: Vector2<f64>,
    /// Velocity for the viscous term (m/s).
    pub u_visc: Vector2<f64>,
    /// The interpolated fluid velocity u* at the node (m/s).
    pub u_star: Vector2<f64>,
    /// Internal energy e_s = e* (J/kg).
    pub e: f64,
    /// Gradient of the ghost pressure field for the δ-term (Pa/m), see the module docs.
    pub grad_p: Vector2<f64>,
    /// Shepard sum Γ* of the fluid at r*.
    pub gamma: f64,
    /// Presence factor χ applied to the pressure.
    pub presence: f64,
    /// Which interpolation was used; [`Method::Empty`] means inactive.
    pub method: Method,
}

impl GhostState {
    /// Whether the ghost takes part in the fluid sums (SPEC §4 item 5): some fluid in the
    /// support of its node.
    pub fn active(&self) -> bool {
        self.method != Method::Empty
    }
}

/// One ghost's state from its geometry and the interpolation accumulated at its node.
///
/// `offset` = r_s − r* and `normal` (into the fluid) in the fluid's frame, `gamma_solid` =
/// Γ_s* of the node ([`ghost_presence`]). An inactive ghost (empty support) gets p = 0,
/// ρ = ρ0, both velocities u_B and e = 0.
#[inline]
pub fn ghost_state<K: Kernel>(
    acc: &GhostAccumulator<'_, K>,
    offset: Vector2<f64>,
    normal: Vector2<f64>,
    gamma_solid: f64,
    wall: WallMotion,
    params: &MirrorParams,
) -> GhostState {
    let r = acc.finish(&params.interpolation);
    if r.method == Method::Empty {
        return GhostState {
            p: 0.0,
            rho: params.rho0,
            u_div: wall.velocity,
            u_visc: wall.velocity,
            u_star: wall.velocity,
            e: 0.0,
            grad_p: Vector2::zeros(),
            gamma: r.gamma,
            presence: 0.0,
            method: Method::Empty,
        };
    }
    let chi = presence_factor(r.gamma, gamma_solid, params.full_presence);
    let [p_star, u, v, e_star] = r.value;
    // χ scales the interpolated p* only, not the Neumann increment (see the module docs).
    // ρ of ∂p/∂n = ρ (g − a_B)·n is the fluid's density, ρ* = ρ0 + p*/c0² at the node (SPEC
    // §4 item 2, thesis eq. 4.4), not ρ0 (module docs, item 2).
    let rho_star = density_from_pressure(p_star, params.rho0, params.c0);
    let p = chi * p_star
        + neumann_increment(
            rho_star,
            params.c0,
            params.gravity,
            wall.acceleration,
            normal,
            offset,
        );
    let mut m = mirror_velocity(Vector2::new(u, v), wall.velocity, normal, params.slip);
    if params.divergence == DivergenceMirror::Wall {
        // Only as much of the wall as the fluid touches (module docs, item 3): u_B where the
        // node's support is full (χ = 1), the fluid's own u* where it sees a void.
        m.divergence = wall.velocity + (1.0 - chi) * (Vector2::new(u, v) - wall.velocity);
    }
    let gp = Vector2::new(r.gradient[0][0], r.gradient[0][1]);
    let dpdn = rho_star * (params.gravity - wall.acceleration).dot(&normal);
    let grad_p = chi * (gp - normal * gp.dot(&normal) + normal * dpdn);
    GhostState {
        p,
        rho: density_from_pressure(p, params.rho0, params.c0),
        u_div: m.divergence,
        u_visc: m.viscous,
        u_star: Vector2::new(u, v),
        e: mirror_energy(e_star),
        grad_p,
        gamma: r.gamma,
        presence: chi,
        method: r.method,
    }
}

/// Γ_s* of every ghost's node: Σ_σ W(r*_s − r_σ) V_σ over the ghosts σ of the same set, the
/// part of the node's kernel support inside the solid (see [`presence_factor`]). The ghost
/// band is one support deep, so every solid point within the support of a node outside the
/// solid is covered by ghosts (up to the lattice quadrature). Fixed in the body frame:
/// compute once per set. Ghosts of *other* solids are not counted (a node in a gap between two
/// bodies sees the other body's share as missing fluid).
pub fn ghost_presence<K: Kernel>(ghosts: &GhostSet, kernel: &K) -> Vec<f64> {
    presence_at(
        [&ghosts.x, &ghosts.y],
        ghosts.volume(),
        &ghosts.mirror_x,
        &ghosts.mirror_y,
        kernel,
    )
}

/// Σ_σ W(r − r_σ) V_σ over the ghosts σ at `sources` (positions x, y; volume `vol` each) at
/// each node r = (`x[k]`, `y[k]`): the part of the node's kernel support inside solid (the
/// Γ_s* of [`ghost_presence`], over the ghosts of several solids where those meet).
pub fn presence_at<K: Kernel>(
    sources: [&[f64]; 2],
    vol: f64,
    x: &[f64],
    y: &[f64],
    kernel: &K,
) -> Vec<f64> {
    let mut grid = PointGrid::new();
    grid.build(sources[0], sources[1], kernel.support());
    (0..x.len())
        .into_par_iter()
        .map(|k| presence_in(&grid, vol, x[k], y[k], kernel))
        .collect()
}

/// Σ_σ W(r − r_σ) V_σ at the node r = (`x`, `y`) over the ghosts σ in `grid` (built with a
/// cell of at least the kernel support), each of volume `vol`: one node of [`presence_at`].
pub fn presence_in<K: Kernel>(grid: &PointGrid, vol: f64, x: f64, y: f64, kernel: &K) -> f64 {
    let mut s = 0.0;
    grid.for_each_within(x, y, kernel.support(), |_, _, _, r2| s += kernel.w(r2));
    s * vol
}

/// The fields of every ghost of a set, as a structure of arrays (SPEC §4, items 1–4).
/// Reuse one value across evaluations: [`GhostFields::compute`] only resizes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GhostFields {
    /// Pressure p_s (Pa).
    pub p: Vec<f64>,
    /// Density ρ_s (kg/m³).
    pub rho: Vec<f64>,
    /// x of the divergence velocity (m/s).
    pub u_div: Vec<f64>,
    /// y of the divergence velocity (m/s).
    pub v_div: Vec<f64>,
    /// x of the viscous velocity (m/s).
    pub u_visc: Vec<f64>,
    /// y of the viscous velocity (m/s).
    pub v_visc: Vec<f64>,
    /// Internal energy (J/kg).
    pub e: Vec<f64>,
    /// Shepard sum Γ* at the node.
    pub gamma: Vec<f64>,
    /// Presence factor χ applied to the pressure.
    pub presence: Vec<f64>,
    /// Interpolation used.
    pub method: Vec<Method>,
    /// Whether the ghost takes part in the fluid sums (method ≠ Empty).
    pub active: Vec<bool>,
}

impl GhostFields {
    /// An empty set of fields.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.p.len()
    }

    /// Whether there is no ghost.
    pub fn is_empty(&self) -> bool {
        self.p.is_empty()
    }

    /// Ghost k as a value (without the δ-term gradient, which this set does not keep).
    pub fn get(&self, k: usize) -> GhostState {
        GhostState {
            p: self.p[k],
            rho: self.rho[k],
            u_div: Vector2::new(self.u_div[k], self.v_div[k]),
            u_visc: Vector2::new(self.u_visc[k], self.v_visc[k]),
            u_star: Vector2::new(f64::NAN, f64::NAN),
            e: self.e[k],
            grad_p: Vector2::zeros(),
            gamma: self.gamma[k],
            presence: self.presence[k],
            method: self.method[k],
        }
    }

    /// Computes every ghost's fields in parallel (rayon).
    ///
    /// - `ghosts`: the set, in the body frame; `frame` places it in the fluid's frame
    ///   (`Isometry2::identity()` for a fixed wall);
    /// - `gamma_solid`: Γ_s* of each ghost ([`ghost_presence`], computed once);
    /// - `motion(p_B)`: u_B and a_B at the (placed) boundary point;
    /// - `neighbours(acc)`: feeds the accumulator with the fluid particles around its node
    ///   `acc.node()` (fluid frame) within `acc.support()`, with fields `[p, u, v, e]`, e.g.
    ///   through a [`PointGrid`] and [`MlsAccumulator::add_offset`]. Called once per ghost,
    ///   from several threads.
    ///
    /// Allocation-free once the arrays have the set's length.
    ///
    /// # Panics
    /// If `gamma_solid` does not have one entry per ghost.
    pub fn compute<K, M, F>(
        &mut self,
        ghosts: &GhostSet,
        gamma_solid: &[f64],
        frame: &Isometry2<f64>,
        kernel: &K,
        params: &MirrorParams,
        motion: M,
        neighbours: F,
    ) where
        K: Kernel,
        M: Fn(Point2<f64>) -> WallMotion + Sync,
        F: Fn(&mut GhostAccumulator<'_, K>) + Sync,
    {
        let n = ghosts.len();
        assert_eq!(gamma_solid.len(), n, "one Γ_s* per ghost");
        self.p.resize(n, 0.0);
        self.rho.resize(n, 0.0);
        self.u_div.resize(n, 0.0);
        self.v_div.resize(n, 0.0);
        self.u_visc.resize(n, 0.0);
        self.v_visc.resize(n, 0.0);
        self.e.resize(n, 0.0);
        self.gamma.resize(n, 0.0);
        self.presence.resize(n, 0.0);
        self.method.resize(n, Method::Empty);
        self.active.resize(n, false);
        (
            0..n,
            self.p.par_iter_mut(),
            self.rho.par_iter_mut(),
            self.u_div.par_iter_mut(),
            self.v_div.par_iter_mut(),
            self.u_visc.par_iter_mut(),
            self.v_visc.par_iter_mut(),
            self.e.par_iter_mut(),
            self.gamma.par_iter_mut(),
            self.presence.par_iter_mut(),
            self.method.par_iter_mut(),
            self.active.par_iter_mut(),
        )
            .into_par_iter()
            .for_each(
                |(k, p, rho, ud, vd, uv, vv, e, gamma, presence, method, active)| {
                    let rs = Point2::new(ghosts.x[k], ghosts.y[k]);
                    let star = Point2::new(ghosts.mirror_x[k], ghosts.mirror_y[k]);
                    let pb = Point2::new(ghosts.boundary_x[k], ghosts.boundary_y[k]);
                    let nrm = Vector2::new(ghosts.normal_x[k], ghosts.normal_y[k]);
                    let star_w = frame * star;
                    let offset = frame * (rs - star);
                    let normal = frame * nrm;
                    let mut acc = MlsAccumulator::new(kernel, star_w.x, star_w.y);
                    neighbours(&mut acc);
                    let s = ghost_state(
                        &acc,
                        offset,
                        normal,
                        gamma_solid[k],
                        motion(frame * pb),
                        params,
                    );
                    *p = s.p;
                    *rho = s.rho;
                    *ud = s.u_div.x;
                    *vd = s.u_div.y;
                    *uv = s.u_visc.x;
                    *vv = s.u_visc.y;
                    *e = s.e;
                    *gamma = s.gamma;
                    *presence = s.presence;
                    *method = s.method;
                    *active = s.active();
                },
            );
    }
}
