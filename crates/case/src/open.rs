//! The open sections of a case (`open_boundaries`): their checks and their buffer particles
//! (SPEC §4; thesis §4.3.2; `marea_boundary::open`).

use crate::error::{CaseError, invalid};
use crate::formula::Formula;
use crate::schema::{Case, OpenKind, OpenPressure, OpenSpec};
use nalgebra::{Point2, Vector2};
use std::collections::BTreeMap;

/// A section checked and filled, ready for [`marea_boundary::OpenBoundaries::add`].
#[derive(Clone, Debug)]
pub(crate) struct PreparedSection {
    pub name: String,
    pub kind: marea_boundary::SectionKind,
    pub origin: Point2<f64>,
    pub normal: Vector2<f64>,
    pub extent: (f64, f64),
    pub width: f64,
    pub pressure: marea_boundary::SectionPressure,
    /// The inflow's normal speed U(x, y, t).
    pub velocity: Option<Formula>,
    pub ramp: f64,
    /// Buffer particles `(x, y, u, v, ρ)` at t = 0.
    pub particles: Vec<[f64; 5]>,
}

/// Most lattice nodes a buffer's bounding box may span.
const MAX_BUFFER_NODES: f64 = 1e8;

/// Samples of time over the run at which an inflow's speed is checked.
const TIME_SAMPLES: usize = 33;

impl Case {
    /// The buffer depth of section `s`: its `width`, else κh rounded up to whole Δx (m).
    fn buffer_width(s: &OpenSpec, support: f64, dx: f64) -> f64 {
        s.width.unwrap_or_else(|| (support / dx - 1e-9).ceil() * dx)
    }

    /// Checks of the sections that need no particles (names, normal, extent, width, formula,
    /// gravity of a hydrostatic level, periodicity), and the largest inflow speed over the
    /// buffer nodes and the run (m/s), which U_max must cover.
    pub(crate) fn check_open(
        &self,
        known: &BTreeMap<String, f64>,
        support: f64,
        dx: f64,
        lattice_origin: [f64; 2],
        solids: &[crate::solids::BuiltSolid],
    ) -> Result<(Vec<PreparedSection>, f64), CaseError> {
        let o = self.origin.as_str();
        let mut out = Vec::new();
        let mut u_in: f64 = 0.0;
        for (k, s) in self.open_boundaries.iter().enumerate() {
            let f = |name: &str| format!("open_boundaries[{k}].{name}");
            if s.name.trim().is_empty()
                || self.open_boundaries[..k].iter().any(|o| o.name == s.name)
                || self.solids.iter().any(|o| o.name == s.name)
            {
                return Err(invalid(
                    o,
                    f("name"),
                    format!("{:?}", s.name),
                    "a section needs a name of its own (not empty, not another section's or \
                     solid's)",
                    "give it a distinct name, e.g. \"inlet\"",
                ));
            }
            let n = Vector2::new(s.normal.0, s.normal.1);
            let unit = (n.norm() - 1.0).abs() < 1e-6;
            if !unit {
                return Err(invalid(
                    o,
                    f("normal"),
                    format!("{:?}", s.normal),
                    format!(
                        "the normal must be a unit vector (its length is {})",
                        n.norm()
                    ),
                    "give a unit vector pointing into the fluid, e.g. (1.0, 0.0)",
                ));
            }
            let n = n.normalize();
            if !(s.extent.1 > s.extent.0 && s.extent.0.is_finite() && s.extent.1.is_finite()) {
                return Err(invalid(
                    o,
                    f("extent"),
                    format!("{:?}", s.extent),
                    "the extent (lo, hi) along the section must have hi > lo",
                    "give the range of the tangential coordinate (m), e.g. (0.0, 0.5) for a \
                     depth of 0.5 m above the origin with normal (1, 0)",
                ));
            }
            let width = Self::buffer_width(s, support, dx);
            let deep = width >= support * (1.0 - 1e-9) && width.is_finite();
            if !deep {
                return Err(invalid(
                    o,
                    f("width"),
                    format!("Some({width})"),
                    format!(
                        "the buffer is thinner than one kernel support κh = {support:.4e} m: \
                         fluid particles near the section would see a truncated support"
                    ),
                    format!(
                        "give width: Some({}) or more, or None for κh rounded up to whole Δx",
                        (support / dx).ceil() * dx
                    ),
                ));
            }
            let along_periodic = [self.domain.periodic_x, self.domain.periodic_y]
                .iter()
                .enumerate()
                .any(|(d, p)| p.is_some() && n[d].abs() > 1e-9);
            if along_periodic {
                return Err(invalid(
                    o,
                    f("normal"),
                    format!("{:?}", s.normal),
                    "the flow through an open section cannot also be periodic in that \
                     direction",
                    "remove the periodic interval along the section's normal",
                ));
            }
            let pressure = match s.pressure {
                OpenPressure::Hydrostatic { level } => {
                    let (gx, gy) = self.physics.gravity;
                    if gx != 0.0 || gy >= 0.0 {
                        return Err(invalid(
                            o,
                            f("pressure"),
                            format!("Hydrostatic(level: {level})"),
                            format!(
                                "a hydrostatic level needs gravity along −y (physics.gravity = \
                                 {:?})",
                                self.physics.gravity
                            ),
                            "use Extrapolated or Fixed(p), or gravity (0.0, -g)",
                        ));
                    }
                    if !level.is_finite() {
                        return Err(invalid(
                            o,
                            f("pressure.level"),
                            level,
                            "the level must be finite",
                            "give the free-surface height at the section (m)",
                        ));
                    }
                    marea_boundary::SectionPressure::Hydrostatic { level }
                }
                OpenPressure::Absorbing {
                    level,
                    depth,
                    speed,
                } => {
                    let (gx, gy) = self.physics.gravity;
                    let problem = if !matches!(s.kind, OpenKind::Outflow) {
                        Some("an absorbing level belongs to an outflow section".to_string())
                    } else if gx != 0.0 || gy >= 0.0 {
                        Some(format!(
                            "an absorbing level needs gravity along −y (physics.gravity = {:?})",
                            self.physics.gravity
                        ))
                    } else if !(level.is_finite()
                        && speed.is_finite()
                        && depth > 0.0
                        && depth.is_finite())
                    {
                        Some("level, depth and speed must be finite, the depth > 0".to_string())
                    } else {
                        None
                    };
                    if let Some(problem) = problem {
                        return Err(invalid(
                            o,
                            f("pressure"),
                            format!("Absorbing(level: {level}, depth: {depth}, speed: {speed})"),
                            problem,
                            "give an Outflow the still level and depth at the section (m) and \
                             the stream's speed (m/s), with gravity (0.0, -g)",
                        ));
                    }
                    marea_boundary::SectionPressure::Absorbing {
                        level,
                        depth,
                        speed,
                    }
                }
                OpenPressure::Extrapolated => marea_boundary::SectionPressure::Extrapolated,
                OpenPressure::Fixed(p) => {
                    if !p.is_finite() {
                        return Err(invalid(
                            o,
                            f("pressure"),
                            format!("Fixed({p})"),
                            "the pressure must be finite",
                            "give a pressure in Pa, e.g. Fixed(0.0)",
                        ));
                    }
                    marea_boundary::SectionPressure::Fixed(p)
                }
            };
            let (kind, velocity, ramp) = match &s.kind {
                OpenKind::Inflow { velocity, ramp } => {
                    let fv = Formula::parse_xyt(o, &f("kind.velocity"), velocity, known)?;
                    if !(*ramp >= 0.0 && ramp.is_finite()) {
                        return Err(invalid(
                            o,
                            f("kind.ramp"),
                            ramp,
                            "the ramp time must be ≥ 0",
                            "give a ramp time in s, or 0.0 for none",
                        ));
                    }
                    (marea_boundary::SectionKind::Inflow, Some(fv), *ramp)
                }
                OpenKind::Outflow => (marea_boundary::SectionKind::Outflow, None, 0.0),
            };
            // The buffer: lattice nodes behind the section within its extent, not in a
            // solid, below a hydrostatic level.
            let origin = Point2::new(s.origin.0, s.origin.1);
            let t = Vector2::new(-n.y, n.x);
            let corners = [
                origin + t * s.extent.0,
                origin + t * s.extent.1,
                origin + t * s.extent.0 - n * width,
                origin + t * s.extent.1 - n * width,
            ];
            let lo = [0, 1].map(|d| corners.iter().map(|c| c[d]).fold(f64::INFINITY, f64::min));
            let hi = [0, 1].map(|d| {
                corners
                    .iter()
                    .map(|c| c[d])
                    .fold(f64::NEG_INFINITY, f64::max)
            });
            // The lattice box of the buffer, bounded before it is walked (a number at the
            // extremes of f64 must be refused, not overflow).
            let span = [0, 1].map(|d| (hi[d] - lo[d]) / dx + 2.0);
            let near = [0, 1].into_iter().all(|d| {
                [lo[d], hi[d]]
                    .iter()
                    .all(|v| ((v - lattice_origin[d]) / dx).abs() < 1e12)
            });
            let finite = near && span[0].is_finite();
            if !(finite && span[1].is_finite() && span[0] * span[1] <= MAX_BUFFER_NODES) {
                return Err(invalid(
                    o,
                    f("extent"),
                    format!("{:?}", s.extent),
                    format!(
                        "the buffer spans {:.3e} × {:.3e} lattice nodes (Δx = {dx} m, width \
                         {width} m, origin {:?}), more than the {MAX_BUFFER_NODES:.0e} marea \
                         accepts",
                        span[0], span[1], s.origin
                    ),
                    "check the section's origin, extent and width (m) against the fluid",
                ));
            }
            let index = |d: usize, v: f64| ((v - lattice_origin[d]) / dx - 0.5).floor() as i64;
            let level = match pressure {
                marea_boundary::SectionPressure::Hydrostatic { level }
                | marea_boundary::SectionPressure::Absorbing { level, .. } => Some(level),
                _ => None,
            };
            let mut nodes = Vec::new();
            for j in index(1, lo[1])..=index(1, hi[1]) + 1 {
                for i in index(0, lo[0])..=index(0, hi[0]) + 1 {
                    let p = Point2::new(
                        lattice_origin[0] + (i as f64 + 0.5) * dx,
                        lattice_origin[1] + (j as f64 + 0.5) * dx,
                    );
                    let d = p - origin;
                    let (sn, tau) = (d.dot(&n), d.dot(&t));
                    if !(sn < 0.0 && sn >= -width && tau >= s.extent.0 && tau <= s.extent.1) {
                        continue;
                    }
                    if level.is_some_and(|l| p.y >= l) {
                        continue;
                    }
                    if solids.iter().any(|b| b.solid.holds_node(&p, dx)) {
                        continue;
                    }
                    nodes.push(p);
                }
            }
            if nodes.is_empty() {
                return Err(invalid(
                    o,
                    f("extent"),
                    format!("{:?}", s.extent),
                    "the section's buffer holds no lattice node (it lies in a solid, above \
                     the level, or is narrower than Δx)",
                    "check origin, normal, extent and level against the fluid and the solids",
                ));
            }
            // The section itself must not cross a solid: its nodes, half a Δx in from its
            // ends, are outside every solid.
            let len = s.extent.1 - s.extent.0;
            let m = ((len / (0.5 * dx)).ceil() as usize).max(2);
            for q in 0..=m {
                let tau = s.extent.0 + 0.5 * dx + (len - dx).max(0.0) * q as f64 / m as f64;
                let p = origin + t * tau;
                if let Some(b) = solids.iter().find(|b| b.solid.contains(&p)) {
                    return Err(invalid(
                        o,
                        f("extent"),
                        format!("{:?}", s.extent),
                        format!(
                            "the section crosses solid `{}` at ({:.4e}, {:.4e}) m",
                            b.name, p.x, p.y
                        ),
                        "end the section's extent at the solid's surface",
                    ));
                }
            }
            if let Some(fv) = &velocity {
                for (ti, p) in (0..TIME_SAMPLES).flat_map(|ti| nodes.iter().map(move |p| (ti, p))) {
                    let time = self.end_time * ti as f64 / (TIME_SAMPLES - 1) as f64;
                    let u = fv.eval_xyt(p.x, p.y, time);
                    if !(u.is_finite() && u >= 0.0) {
                        return Err(invalid(
                            o,
                            f("kind.velocity"),
                            format!("{:?}", fv.text()),
                            format!(
                                "the inflow speed is {u} at ({:.4e}, {:.4e}) m, t = {time:.4e} \
                                 s: it must be finite and ≥ 0 (into the fluid)",
                                p.x, p.y
                            ),
                            "give a non-negative normal speed; a flow out of the domain needs \
                             an Outflow section",
                        ));
                    }
                    u_in = u_in.max(u);
                }
            }
            out.push(PreparedSection {
                name: s.name.clone(),
                kind,
                origin,
                normal: n,
                extent: s.extent,
                width,
                pressure,
                velocity,
                ramp,
                particles: nodes.iter().map(|p| [p.x, p.y, 0.0, 0.0, 0.0]).collect(),
            });
        }
        Ok((out, u_in))
    }

    /// Checks the sections against the fluid and the sound speed, and fills their buffers'
    /// initial fields: no fluid particle behind a section, the inflow within c0/10
    /// (SPEC §1), the buffers inside `domain.bounds`; velocity from `initial.velocity`, the
    /// density from the section's pressure (the initial pressure formula for an extrapolated
    /// one).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn finish_open(
        &self,
        sections: &mut [PreparedSection],
        fluid: (&[f64], &[f64]),
        init: &dyn Fn(f64, f64) -> Result<(f64, f64, f64), CaseError>,
        c0: f64,
        u_max: f64,
        u_in: f64,
        rho0: f64,
        gravity: f64,
    ) -> Result<(), CaseError> {
        let o = self.origin.as_str();
        if u_in > 0.1 * c0 * (1.0 + 1e-9) {
            let k = self
                .open_boundaries
                .iter()
                .position(|s| matches!(s.kind, OpenKind::Inflow { .. }))
                .unwrap_or(0);
            return Err(invalid(
                o,
                format!("open_boundaries[{k}].kind.velocity"),
                format!("{u_in:.4e} m/s at most"),
                format!(
                    "the inflow reaches {u_in:.4e} m/s, above c0/10 = {:.4e} m/s (U_max = \
                     {u_max:.4e} m/s): the Mach number would exceed 0.1 (SPEC §1)",
                    0.1 * c0
                ),
                format!(
                    "state numerics.u_max: Some({}) or more (c0 follows), or lower the inflow",
                    (u_in * 1e4).ceil() / 1e4
                ),
            ));
        }
        for (k, s) in sections.iter_mut().enumerate() {
            let t = Vector2::new(-s.normal.y, s.normal.x);
            let behind = fluid.0.iter().zip(fluid.1).position(|(&x, &y)| {
                let d = Point2::new(x, y) - s.origin;
                let (sn, tau) = (d.dot(&s.normal), d.dot(&t));
                sn < 0.0 && sn > -s.width && tau >= s.extent.0 && tau <= s.extent.1
            });
            if let Some(i) = behind {
                return Err(invalid(
                    o,
                    format!("open_boundaries[{k}].origin"),
                    format!("{:?}", (s.origin.x, s.origin.y)),
                    format!(
                        "the fluid region reaches behind section `{}` (a particle at ({:.4e}, \
                         {:.4e}) m is in its buffer)",
                        s.name, fluid.0[i], fluid.1[i]
                    ),
                    "end the fluid regions at the section: the buffer is filled by the section",
                ));
            }
            if let Some(((xl, yl), (xh, yh))) = self.domain.bounds
                && let Some(p) = s
                    .particles
                    .iter()
                    .find(|p| !(p[0] > xl && p[0] < xh && p[1] > yl && p[1] < yh))
            {
                return Err(invalid(
                    o,
                    "domain.bounds",
                    format!("{:?}", self.domain.bounds),
                    format!(
                        "the buffer of section `{}` reaches ({:.4e}, {:.4e}) m, outside the \
                         domain",
                        s.name, p[0], p[1]
                    ),
                    "enlarge the domain to hold the buffers",
                ));
            }
            for p in &mut s.particles {
                let (u, v, p0) = init(p[0], p[1])?;
                let pr = match s.pressure {
                    marea_boundary::SectionPressure::Hydrostatic { level }
                    | marea_boundary::SectionPressure::Absorbing { level, .. } => {
                        rho0 * gravity * (level - p[1]).max(0.0)
                    }
                    marea_boundary::SectionPressure::Fixed(pf) => pf,
                    marea_boundary::SectionPressure::Extrapolated => p0,
                };
                p[2] = u;
                p[3] = v;
                p[4] = rho0 + pr / (c0 * c0);
            }
        }
        Ok(())
    }
}

/// The open boundaries of a scene from its prepared sections, with the inflow formulas as
/// profiles; `None` without sections.
pub(crate) fn build_open(
    cfg: &marea_fluid::FluidConfig,
    sections: Vec<PreparedSection>,
    origin: &str,
) -> Result<Option<marea_boundary::OpenBoundaries>, CaseError> {
    if sections.is_empty() {
        return Ok(None);
    }
    let mut open = marea_boundary::OpenBoundaries::new(cfg);
    for (k, s) in sections.into_iter().enumerate() {
        let profile: Option<marea_boundary::Profile> = s.velocity.map(|f| {
            let p: marea_boundary::Profile =
                std::sync::Arc::new(move |x: f64, y: f64, t: f64| f.eval_xyt(x, y, t));
            p
        });
        open.add(
            &s.name,
            s.kind,
            s.origin,
            s.normal,
            s.extent,
            s.width,
            s.pressure,
            profile,
            s.ramp,
            &s.particles,
            0.0,
        )
        .map_err(|e| {
            invalid(
                origin,
                format!("open_boundaries[{k}]"),
                format!("{:?}", s.name),
                format!("the section cannot be built: {e}"),
                "check its width, normal and extent",
            )
        })?;
    }
    Ok(Some(open))
}
