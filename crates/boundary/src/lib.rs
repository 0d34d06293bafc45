//! `marea-boundary`: solid boundaries of the δ-SPH solver marea (SPEC §4; Marrone et al. 2011,
//! CMAME 200; thesis §4.3).
//!
//! - [`geometry`]: solids as parry2d shapes (rectangle, open-top tank, convex and non-convex
//!   polygons, balls, unions) and their point queries in the solid's own frame: `contains`, the
//!   closest boundary point with the normal into the fluid and the signed distance.
//! - [`ghosts`]: fixed ghost particles on a lattice of spacing Δx inside a solid, down to one
//!   kernel support below its surface, each with its mirror node, normal and depth, and the
//!   corner rules that keep a hydrostatic tank at rest.
//! - [`search`]: a point-query grid for the fluid neighbours of a mirror node.
//! - [`interpolation`]: Shepard sum Γ*, first-order MLS (Shepard fallback) and un-normalised
//!   sums of the fluid fields at a mirror node (SPEC §4 item 1).
//! - [`mirror`]: the Neumann pressure, presence factor, density, velocity (De Leffe et al.
//!   2011) and energy mirrors (SPEC §4 items 2–4).
//! - [`fields`]: all of it for a whole ghost set in parallel, into [`GhostFields`].
//! - [`motion`]: prescribed motion of a solid (fixed, sliding surface, sinusoidal sway /
//!   heave / roll, ramps) and the rigid placement of its ghosts.
//! - [`wavemaker`]: linear wave-maker theory (dispersion relation, Biesel's piston and flap
//!   transfer functions, breaking limit) and the prescribed motion of a wave paddle.
//! - [`open`]: inflow and outflow sections with buffer layers (thesis §4.3.2; Federico et al.
//!   2012), their buffer particles as ghosts and the particle exchange between steps.
//! - [`probes`]: pressure probes and wave gauges at output times.
//! - [`walls`]: the solids of a scene as the fluid stepper's [`marea_fluid::GhostBoundary`].
//!
//! Everything is in SI units (m) and `f64`; the public API uses nalgebra types.

pub mod error;
pub mod fields;
pub mod geometry;
pub mod ghosts;
pub mod interpolation;
pub mod mirror;
pub mod motion;
pub mod open;
pub mod probes;
pub mod search;
pub mod walls;
pub mod wavemaker;

pub use error::BoundaryError;
pub use fields::{GhostFields, GhostState, MirrorParams, WallMotion};
pub use geometry::{BoundaryPoint, Feature, NODE_TOLERANCE, Solid};
pub use ghosts::{Ghost, GhostSet, Lattice, MirrorRule};
pub use interpolation::{Interpolated, InterpolationParams, Method, MlsAccumulator};
pub use mirror::{DivergenceMirror, SlipCondition};
pub use motion::{Dof, Kinematics, Motion, MotionLaw, Ramp, Sinusoidal, Tabulated};
pub use open::{OpenBoundaries, Profile, Section, SectionFlux, SectionKind, SectionPressure};
pub use probes::Sampler;
pub use search::PointGrid;
pub use walls::{WallSolid, Walls};
pub use wavemaker::{Paddle, WaveMaker};
