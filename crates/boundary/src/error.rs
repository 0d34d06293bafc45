//! The one error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong when a solid is described or its ghosts are laid out.
///
/// Each message names the offending input (field, vertex, file and line) and says how to fix
/// it.
#[derive(Debug, thiserror::Error)]
pub enum BoundaryError {
    /// A polygon file could not be read.
    #[error(
        "cannot read the polygon file {file}: {source}; check that the path exists and is readable"
    )]
    Io {
        /// The file.
        file: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A line of a polygon CSV file is not `x,y`.
    #[error(
        "{file}:{line}: {message}; each line must be `x,y` (two numbers in m, comma-separated; an optional header line first)"
    )]
    Csv {
        /// The file (or the name given to an in-memory text).
        file: PathBuf,
        /// The 1-based line number.
        line: usize,
        /// What is wrong with the line.
        message: String,
    },
    /// A polygon read from a file is not valid.
    #[error("polygon in {file}: {source}")]
    InFile {
        /// The file.
        file: PathBuf,
        /// What is wrong with the polygon (vertex numbers count the file's vertex lines from 0).
        source: Box<BoundaryError>,
    },
    /// A pose was set on a solid whose motion is not [`crate::Motion::Driven`].
    #[error(
        "solid `{solid}` is not driven by a body: only a solid added with `Motion::Driven` takes a pose from the step's driver"
    )]
    NotDriven {
        /// The solid's name.
        solid: String,
    },
    /// A polygon is not a simple closed curve with a positive area.
    #[error("invalid polygon: {0}")]
    Polygon(String),
    /// A polygon given as convex is not.
    #[error(
        "the polygon is not convex at vertex {vertex} ({x}, {y}); use `Solid::polygon` for a non-convex outline"
    )]
    NotConvex {
        /// The vertex index (input order, from 0).
        vertex: usize,
        /// Its x (m).
        x: f64,
        /// Its y (m).
        y: f64,
    },
    /// A scalar parameter is out of range (a rectangle with no area, a radius ≤ 0, …).
    #[error("{what} = {value} is invalid: {fix}")]
    Parameter {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// How to fix it.
        fix: &'static str,
    },
    /// A union of no solid.
    #[error("a union needs at least one member solid")]
    EmptyUnion,
    /// The ghost lattice would be absurdly large.
    #[error(
        "the ghost lattice would examine {nodes:.3e} nodes (Δx = {dx} m); increase Δx or check the solid's size"
    )]
    TooManyNodes {
        /// Number of lattice nodes in the solid's bounding box.
        nodes: f64,
        /// The lattice spacing (m).
        dx: f64,
    },
}
