//! Fixed ghost particles and their mirror nodes (SPEC §4; Marrone et al. 2011, CMAME 200,
//! §2.3–2.4; thesis §4.3).
//!
//! The interior of a solid is filled with ghost particles on a lattice of spacing Δx attached
//! to the solid's frame, down to a depth of one kernel support below the (wetted) surface. Each
//! ghost s gets the nearest boundary point p_B, the unit normal n there pointing into the
//! fluid, its depth d = |r_s − p_B| and its interpolation node r* = 2 p_B − r_s, the mirror
//! of r_s through p_B (so r_s − r* = −2 d n, which makes the Neumann pressure extrapolation
//! p_s = p* + ∂p/∂n (r_s − r*)·n exact for a hydrostatic field).
//!
//! # Corner rules
//!
//! - **Flat faces** ([`MirrorRule::Face`]): p_B is the foot of the perpendicular on the
//!   nearest edge; r* is the reflection of r_s across that edge.
//! - **Convex solid corners** (the outer corners of a box obstacle, the wall tops of a tank):
//!   inside the solid the nearest point is always on one of the two faces, so ghosts there are
//!   face-mirrored across the nearer face and their nodes land in the fluid. Fluid particles in
//!   the corner's exterior quadrant see the ghosts of both faces. On the bisector the two faces
//!   tie; the tie is broken by parry2d's traversal of the canonical (counter-clockwise, lowest
//!   vertex first) outline, so it does not depend on how the input was oriented.
//! - **Concave solid corners** (the inner bottom corners of a tank, the bottom of a keel
//!   notch: convex corners of the fluid): ghosts in the corner quadrant have the vertex as
//!   their nearest point, and the mirror through it is the point reflection through the corner
//!   ([`MirrorRule::Vertex`]), which mirrors both walls at once and lands in the fluid corner
//!   (for fluid corners of 90° or more). The other ghosts near the corner are face-mirrored.
//! - **Fallback** ([`MirrorRule::CornerFallback`]): whenever a face mirror lands inside the
//!   solid (an acute fluid wedge, where it lands in the other wall; a notch or gap narrower
//!   than the ghost depth), the node is reflected on through its own nearest boundary point,
//!   and so on (the method of images, at most six reflections) until it lands outside the
//!   solid in space the fluid can reach: in a wedge of angle θ each reflection turns the node
//!   by one sector θ round the apex at the same distance from it, so that it reaches the
//!   wedge. Failing that, the point reflection through the nearer end vertex of the edge, then
//!   the farther one, if within the ghost depth. The ghost is then mirrored through the
//!   midpoint of r_s and r*: p_B is that midpoint and n the direction from r_s to r*, so that
//!   the Neumann extrapolation along n stays exact for a hydrostatic field. Measured on a
//!   closed tank whose wall meets the lid at 60°, 45° and 30° (`tests/walls.rs`): at rest
//!   to 1.4–1.9e-4 m/s, as the axis-aligned tank; with the end vertices alone (whose
//!   reflections, for a corner cut from a union, landed metres away) 4.2 m/s, 10 m/s and a
//!   blow-up.
//! - If no candidate lands outside ([`MirrorRule::Unresolved`]) the face mirror is kept and the
//!   ghost is flagged; the later interpolation sees no fluid there and leaves it inactive.
//! - **Faces the fluid cannot reach** ([`GhostSet::generate_reaching`], for solids that do not
//!   move): a boundary point is *dry* when the point Δx/2 outside it along its normal is not
//!   reachable by the fluid (the outside of a wall, the top of a lid, a face against another
//!   solid). A ghost whose nearest boundary point is dry would be mirrored into space that
//!   never holds fluid and stay inactive, so that solids thinner than two kernel supports
//!   lose ghost rows near their corners (measured: a lidded tank built as a union blows up,
//!   docs/LIMITS.md). Such a ghost takes instead the nearest *wet* boundary point within the
//!   ghost depth: the foot of the perpendicular on a wet stretch of an edge (a face mirror),
//!   or the end of that stretch (a point reflection, as at a concave corner), the nearest
//!   whose node lands outside the solid in reachable space. With none, the ghost keeps its
//!   dry mirror (inactive unless fluid gets there) and still counts in Γ_s*.

use nalgebra::{Point2, Vector2};
use rayon::prelude::*;

use crate::BoundaryError;
use crate::geometry::{Feature, Member, Solid};

/// Whether the fluid can ever be at a point (m, solid frame): the reach of
/// [`GhostSet::generate_reaching`] (module docs, "Faces the fluid cannot reach").
pub type Reachable<'a> = &'a (dyn Fn(&Point2<f64>) -> bool + Sync);

/// Largest number of lattice nodes examined in a solid's bounding box.
const MAX_NODES: f64 = 2.0e8;

/// The lattice of ghost nodes: `origin + ((i + 1/2) Δx, (j + 1/2) Δx)` for all integers i, j,
/// in the solid's frame. Use the fluid filler's corner as `origin` so that the ghost lattice
/// continues the fluid lattice across the wall (spacing Δx everywhere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lattice {
    /// The corner the half-offset nodes are counted from (m).
    pub origin: Point2<f64>,
    /// The spacing Δx (m).
    pub dx: f64,
}

impl Lattice {
    /// A lattice of spacing `dx` anchored at `origin`.
    pub fn new(origin: Point2<f64>, dx: f64) -> Result<Self, BoundaryError> {
        if !(dx > 0.0 && dx.is_finite() && origin.x.is_finite() && origin.y.is_finite()) {
            return Err(BoundaryError::Parameter {
                what: "ghost lattice spacing dx",
                value: dx,
                fix: "give a positive, finite Δx (m) and a finite origin",
            });
        }
        Ok(Lattice { origin, dx })
    }

    /// Node (i, j): `origin + ((i + 1/2) Δx, (j + 1/2) Δx)` (m).
    pub fn node(&self, i: i64, j: i64) -> Point2<f64> {
        Point2::new(
            self.origin.x + (i as f64 + 0.5) * self.dx,
            self.origin.y + (j as f64 + 0.5) * self.dx,
        )
    }
}

/// Appends to `out` as (j, i) every node of the index box `is` × `js` (inclusive) that may lie
/// within `depth` of the solid's member outlines, splitting the box in two along its longer
/// side until a box is small or provably farther than `depth` from every outline: the
/// outline distance is 1-Lipschitz ([`Solid::outline_distance_bound`]), so a box whose centre
/// is farther than `depth` plus its half-diagonal holds no ghost.
fn near_outline(
    solid: &Solid,
    lattice: &Lattice,
    depth: f64,
    is: (i64, i64),
    js: (i64, i64),
    out: &mut Vec<(i64, i64)>,
) {
    let (ni, nj) = (is.1 - is.0 + 1, js.1 - js.0 + 1);
    if ni <= 0 || nj <= 0 {
        return;
    }
    if ni * nj <= 16 {
        for j in js.0..=js.1 {
            for i in is.0..=is.1 {
                out.push((j, i));
            }
        }
        return;
    }
    let dx = lattice.dx;
    let c = Point2::new(
        lattice.origin.x + (0.5 * (is.0 + is.1) as f64 + 0.5) * dx,
        lattice.origin.y + (0.5 * (js.0 + js.1) as f64 + 0.5) * dx,
    );
    let half_diagonal = 0.5 * dx * (((ni - 1).pow(2) + (nj - 1).pow(2)) as f64).sqrt();
    // The margin covers the round-off of the distance queries.
    if solid.outline_distance_bound(&c) > depth + half_diagonal + 1e-6 * dx {
        return;
    }
    if ni >= nj {
        let m = is.0 + ni / 2 - 1;
        near_outline(solid, lattice, depth, (is.0, m), js, out);
        near_outline(solid, lattice, depth, (m + 1, is.1), js, out);
    } else {
        let m = js.0 + nj / 2 - 1;
        near_outline(solid, lattice, depth, is, (js.0, m), out);
        near_outline(solid, lattice, depth, is, (m + 1, js.1), out);
    }
}

/// How a ghost's mirror node was obtained (see the module docs, "Corner rules").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MirrorRule {
    /// Reflection across the nearest edge (or through the nearest point of a ball).
    Face,
    /// The nearest point is a (concave) corner of the solid, or a junction of two members of
    /// a union: point reflection through it.
    Vertex,
    /// The face mirror landed in the solid; point reflection through an end vertex instead.
    CornerFallback,
    /// No candidate node lies outside the solid; the face mirror is kept.
    Unresolved,
}

/// One ghost particle, as a value (the set itself stores arrays).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ghost {
    /// Position r_s in the solid frame (m).
    pub position: Point2<f64>,
    /// Interpolation node r* = 2 p_B − r_s (m).
    pub mirror: Point2<f64>,
    /// The mirror centre p_B on the boundary (m).
    pub boundary: Point2<f64>,
    /// Unit normal at p_B, pointing into the fluid.
    pub normal: Vector2<f64>,
    /// Depth d = |r_s − p_B| (m), ≥ 0 (0 for a node on the solid's outline, which is its
    /// own interpolation node: [`Solid::holds_node`]).
    pub depth: f64,
    /// The rule that gave the mirror node.
    pub rule: MirrorRule,
}

/// The ghost particles of one solid, in the solid's frame, as a structure of arrays.
///
/// SPEC §4: ghosts on a lattice of spacing Δx inside the solid, down to one kernel support
/// below the surface, each with the mirror node r* fixed in the body frame. Each ghost's
/// volume is Δx² ([`GhostSet::volume`]).
///
/// ```
/// use marea_boundary::{geometry::Solid, ghosts::GhostSet};
/// use nalgebra::Point2;
/// let dx = 0.01;
/// let tank = Solid::open_top_tank(Point2::new(0.0, 0.0), Point2::new(1.0, 0.5), 4.0 * dx).unwrap();
/// let g = GhostSet::generate(&tank, dx, 3.0 * 1.33 * dx).unwrap();
/// assert!(g.len() > 0);
/// assert!(g.mirror_x.iter().zip(&g.mirror_y).all(|(&x, &y)| !tank.contains(&Point2::new(x, y))));
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GhostSet {
    /// x of r_s (m).
    pub x: Vec<f64>,
    /// y of r_s (m).
    pub y: Vec<f64>,
    /// x of the mirror node r* (m).
    pub mirror_x: Vec<f64>,
    /// y of the mirror node r* (m).
    pub mirror_y: Vec<f64>,
    /// x of the mirror centre p_B (m).
    pub boundary_x: Vec<f64>,
    /// y of the mirror centre p_B (m).
    pub boundary_y: Vec<f64>,
    /// x of the unit normal at p_B (into the fluid).
    pub normal_x: Vec<f64>,
    /// y of the unit normal at p_B (into the fluid).
    pub normal_y: Vec<f64>,
    /// Depth d = |r_s − p_B| (m).
    pub depth: Vec<f64>,
    /// The corner rule applied to each ghost.
    pub rule: Vec<MirrorRule>,
    /// The lattice the ghosts sit on.
    pub lattice: Option<Lattice>,
    /// The band depth asked for (m).
    pub max_depth: f64,
}

impl GhostSet {
    /// Ghosts of `solid` on the lattice of spacing `dx` (m) anchored at the origin of the
    /// solid's frame, down to `depth` (m, typically the kernel support 3h) below the surface.
    /// See [`GhostSet::generate_on`].
    pub fn generate(solid: &Solid, dx: f64, depth: f64) -> Result<Self, BoundaryError> {
        Self::generate_on(solid, &Lattice::new(Point2::origin(), dx)?, depth)
    }

    /// Ghosts of `solid` on `lattice`: every node strictly inside the solid whose distance to
    /// the (wetted) boundary is at most `depth` (m), with its mirror node by the corner rules
    /// of the module docs. Nodes exactly on the boundary are not ghosts. The order is the
    /// lattice order (rows of increasing y, then x).
    pub fn generate_on(
        solid: &Solid,
        lattice: &Lattice,
        depth: f64,
    ) -> Result<Self, BoundaryError> {
        Self::generate_reaching(solid, lattice, depth, None)
    }

    /// As [`GhostSet::generate_on`], with `reachable(q)` telling whether the fluid can ever be
    /// at q (solid frame; for a solid that does not move): the ghosts whose nearest boundary
    /// point is dry are mirrored through the nearest wet one instead (module docs, "Faces the
    /// fluid cannot reach"). `None`: every face is wet.
    pub fn generate_reaching(
        solid: &Solid,
        lattice: &Lattice,
        depth: f64,
        reachable: Option<Reachable<'_>>,
    ) -> Result<Self, BoundaryError> {
        if !(depth > 0.0 && depth.is_finite()) {
            return Err(BoundaryError::Parameter {
                what: "ghost depth",
                value: depth,
                fix: "give a positive depth (m), one kernel support (3h for the Gaussian)",
            });
        }
        let dx = lattice.dx;
        let (lo, hi) = solid.bounds();
        // In f64 until the node count is known to be sane: a solid of 1e308 m would
        // overflow an integer index (a fuzzed case found it).
        let range = |lo: f64, hi: f64, o: f64| {
            let a = ((lo - o) / dx - 0.5).floor() - 1.0;
            let b = ((hi - o) / dx - 0.5).ceil() + 1.0;
            (a, b)
        };
        let (fi0, fi1) = range(lo.x, hi.x, lattice.origin.x);
        let (fj0, fj1) = range(lo.y, hi.y, lattice.origin.y);
        let nodes = (fi1 - fi0 + 1.0) * (fj1 - fj0 + 1.0);
        if nodes.is_nan()
            || nodes > MAX_NODES
            || [fi0, fi1, fj0, fj1].iter().any(|v| v.abs() > 1e15)
        {
            return Err(BoundaryError::TooManyNodes { nodes, dx });
        }
        let (i0, i1, j0, j1) = (fi0 as i64, fi1 as i64, fj0 as i64, fj1 as i64);
        let tol = 1e-9 * dx;
        // Not strictly inside (by more than `tol`); `contains` first, as it is the cheaper query.
        let outside = |q: &Point2<f64>| !solid.contains(q) || solid.signed_distance(q) > -tol;
        let mut g = GhostSet {
            lattice: Some(*lattice),
            max_depth: depth,
            ..Default::default()
        };
        // Only nodes within `depth` of a member outline can be ghosts (the depth of a ghost is
        // at least its distance to the nearest outline): boxes of nodes farther than that are
        // dropped whole, so the cost follows the walls' length, not the bounding box's area
        // (a fuzzed case, a tank 7000 m long, took 90 s node by node).
        let mut band = Vec::new();
        near_outline(solid, lattice, depth, (i0, i1), (j0, j1), &mut band);
        band.sort_unstable();
        // Each node is independent: in parallel, chunk by chunk (bounded memory), then pushed in
        // the lattice order.
        let make = |&(j, i): &(i64, i64)| -> Option<Ghost> {
            let r = lattice.node(i, j);
            // Only the solid's nodes can be ghosts, those on its outline included (depth 0,
            // mirrored onto themselves), as the fluid filler leaves them out
            // ([`Solid::holds_node`]).
            if !solid.holds_node(&r, dx) {
                return None;
            }
            let b = solid.closest_boundary_point(&r);
            let d = (-b.signed_distance).max(0.0);
            if d > depth {
                return None;
            }
            if let Some(reach) = reachable
                && !reach(&(b.point + b.normal * (0.5 * dx)))
                && let Some(wet) = nearest_wet(solid, r, depth, dx, reach, &outside)
            {
                return Some(wet);
            }
            let mut ghost = Ghost {
                position: r,
                mirror: Point2::from(2.0 * b.point.coords - r.coords),
                boundary: b.point,
                normal: b.normal,
                depth: d,
                rule: match b.feature {
                    Feature::Vertex(_) | Feature::Junction(_) => MirrorRule::Vertex,
                    _ => MirrorRule::Face,
                },
            };
            if !outside(&ghost.mirror) {
                ghost.rule = MirrorRule::Unresolved;
                // A node lands when it is outside the solid and the fluid can be there: the
                // reach is asked half a Δx on along the last reflection's direction `n`, so
                // that a node on a wet face (a 45° wall through the lattice) counts.
                let lands = |q: &Point2<f64>, n: &Vector2<f64>| {
                    outside(q) && reachable.is_none_or(|f| f(&(q + n * (0.5 * dx))))
                };
                if let Some(star) = unfold(solid, ghost.mirror, &lands) {
                    ghost = through_midpoint(r, star, MirrorRule::CornerFallback);
                } else {
                    // The point reflection through an end vertex of the edge within the
                    // ghost depth (the vertices of a union's member can lie far from the
                    // union's boundary: those are not candidates).
                    let mut ends = solid.feature_vertices(b.member, b.feature);
                    ends.retain(|v| (v - r).norm() <= depth);
                    ends.sort_by(|a, c| (a - r).norm().total_cmp(&(c - r).norm()));
                    for v in ends {
                        let star = Point2::from(2.0 * v.coords - r.coords);
                        if lands(&star, &((star - r) / (star - r).norm())) {
                            ghost = through_midpoint(r, star, MirrorRule::CornerFallback);
                            break;
                        }
                    }
                }
            }
            Some(ghost)
        };
        for chunk in band.chunks(1 << 16) {
            let made: Vec<Ghost> = chunk.par_iter().filter_map(make).collect();
            for ghost in made {
                g.push(ghost);
            }
        }
        Ok(g)
    }

    /// An upper bound of the number of ghosts [`GhostSet::generate_on`] makes for `solid` at
    /// spacing `dx` and `depth` (m), from the outlines alone: every ghost lies within `depth`
    /// of a member's outline, so in a strip of width `depth` along one of its edges or in a
    /// disc of radius `depth` at one of its vertices (an annulus for a ball), and a convex
    /// region of area A and perimeter P holds at most A/Δx² + P/Δx + 1 lattice nodes
    /// (Nosarzewska's bound, A + P/2 + 1 on the unit lattice, with margin). Dry faces count
    /// too, so a tank's bound is about three times its ghosts; for the memory estimate.
    pub fn count_bound(solid: &Solid, depth: f64, dx: f64) -> f64 {
        let nodes = |area: f64, perimeter: f64| area / (dx * dx) + perimeter / dx + 1.0;
        let disc = nodes(
            std::f64::consts::PI * depth * depth,
            std::f64::consts::TAU * depth,
        );
        solid
            .members()
            .iter()
            .map(|m| match m {
                Member::Polygon(poly) => {
                    let v = poly.vertices();
                    let edges: f64 = (0..v.len())
                        .map(|k| {
                            let l = (v[(k + 1) % v.len()] - v[k]).norm();
                            nodes(l * depth, 2.0 * (l + depth))
                        })
                        .sum();
                    edges + v.len() as f64 * disc
                }
                Member::Ball { radius, .. } => {
                    let l = std::f64::consts::TAU * radius;
                    nodes(l * depth, 2.0 * l)
                }
            })
            .sum()
    }

    fn push(&mut self, s: Ghost) {
        self.x.push(s.position.x);
        self.y.push(s.position.y);
        self.mirror_x.push(s.mirror.x);
        self.mirror_y.push(s.mirror.y);
        self.boundary_x.push(s.boundary.x);
        self.boundary_y.push(s.boundary.y);
        self.normal_x.push(s.normal.x);
        self.normal_y.push(s.normal.y);
        self.depth.push(s.depth);
        self.rule.push(s.rule);
    }

    /// The ghosts `keep` (indices, in that order), as a set on the same lattice.
    pub fn subset(&self, keep: &[usize]) -> GhostSet {
        let mut g = GhostSet {
            lattice: self.lattice,
            max_depth: self.max_depth,
            ..Default::default()
        };
        for &k in keep {
            g.push(self.get(k));
        }
        g
    }

    /// Number of ghosts.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// Whether there is no ghost.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Ghost `k` as a value.
    pub fn get(&self, k: usize) -> Ghost {
        Ghost {
            position: Point2::new(self.x[k], self.y[k]),
            mirror: Point2::new(self.mirror_x[k], self.mirror_y[k]),
            boundary: Point2::new(self.boundary_x[k], self.boundary_y[k]),
            normal: Vector2::new(self.normal_x[k], self.normal_y[k]),
            depth: self.depth[k],
            rule: self.rule[k],
        }
    }

    /// All ghosts as values, in storage order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Ghost> + '_ {
        (0..self.len()).map(|k| self.get(k))
    }

    /// The volume of one ghost, Δx² (m², per metre of depth in 2D); 0 for an empty set.
    pub fn volume(&self) -> f64 {
        self.lattice.map_or(0.0, |l| l.dx * l.dx)
    }

    /// How many ghosts each rule produced: `[Face, Vertex, CornerFallback, Unresolved]`.
    pub fn rule_counts(&self) -> [usize; 4] {
        let mut c = [0; 4];
        for r in &self.rule {
            c[*r as usize] += 1;
        }
        c
    }
}

/// Most reflections [`unfold`] tries before it gives up.
const MAX_UNFOLDS: usize = 6;

/// The node of a ghost whose face mirror `first` landed in the solid, by the method of
/// images: `first` is reflected through its own nearest boundary point, and that image
/// through its own, until one `lands` (outside the solid, in reachable space; asked with the
/// unit normal into the fluid at the last reflection's boundary point). In a fluid
/// wedge of angle θ each reflection moves the image one sector of angle θ round the apex, at
/// the same distance from it, so that the images of a ghost deep in the other wall of an acute
/// corner (θ < 90°) reach the wedge; across a notch narrower than the ghost depth they step
/// between the two walls. `None` after [`MAX_UNFOLDS`] reflections.
fn unfold(
    solid: &Solid,
    first: Point2<f64>,
    lands: &dyn Fn(&Point2<f64>, &Vector2<f64>) -> bool,
) -> Option<Point2<f64>> {
    let mut q = first;
    for _ in 0..MAX_UNFOLDS {
        let b = solid.closest_boundary_point(&q);
        q = Point2::from(2.0 * b.point.coords - q.coords);
        if lands(&q, &b.normal) {
            return Some(q);
        }
    }
    None
}

/// The ghost at `r` with the interpolation node `star`, mirrored through their midpoint: p_B
/// the midpoint, n the unit vector from `r` to `star`, d half their distance, so that
/// r_s − r* = −2 d n holds and the Neumann extrapolation along n is exact for a hydrostatic
/// field (for a point reflection through a vertex the midpoint is the vertex).
fn through_midpoint(r: Point2<f64>, star: Point2<f64>, rule: MirrorRule) -> Ghost {
    let half = 0.5 * (star - r);
    let d = half.norm();
    Ghost {
        position: r,
        mirror: star,
        boundary: r + half,
        normal: half / d,
        depth: d,
        rule,
    }
}

/// The ghost at `r` mirrored through the nearest wet boundary point within `depth` (module
/// docs, "Faces the fluid cannot reach"), or `None` when there is none whose node lands
/// outside the solid in reachable space (the caller then keeps the dry mirror).
///
/// Each polygon edge (only the wetted ones inside a tank member) is examined over the stretch
/// within `depth` of `r`, sampled every Δx/4; a sample s is wet when s + (Δx/2) n (n the edge's
/// outward normal) is reachable and s + 10⁻⁶ Δx n is outside the solid (not a face shared with
/// another member). The ends of each wet run are located by bisection; the candidate of a run
/// is the point of the run nearest to `r`.
fn nearest_wet(
    solid: &Solid,
    r: Point2<f64>,
    depth: f64,
    dx: f64,
    reach: &(dyn Fn(&Point2<f64>) -> bool + Sync),
    outside: &dyn Fn(&Point2<f64>) -> bool,
) -> Option<Ghost> {
    let mut best: Option<Ghost> = None;
    for m in solid.members() {
        let Member::Polygon(poly) = m else { continue };
        let v = poly.vertices();
        let nv = v.len();
        for e in 0..nv {
            // A tank's outer faces are dry by construction.
            if !poly.is_wetted(e) {
                continue;
            }
            let (a, b) = (v[e], v[(e + 1) % nv]);
            let ab = b - a;
            let len = ab.norm();
            if len <= 0.0 {
                continue;
            }
            let t_hat = ab / len;
            let n = Vector2::new(t_hat.y, -t_hat.x);
            // The stretch of the edge within `depth` of r, as arc lengths [s0, s1].
            let along = (r - a).dot(&t_hat);
            let across = (r - a).dot(&n);
            if across.abs() > depth {
                continue;
            }
            let half = (depth * depth - across * across).max(0.0).sqrt();
            let (s0, s1) = ((along - half).max(0.0), (along + half).min(len));
            if s1 < s0 {
                continue;
            }
            let wet = |s: f64| {
                let p = a + t_hat * s;
                reach(&(p + n * (0.5 * dx))) && !solid.contains(&(p + n * (1e-6 * dx)))
            };
            let refine = |mut dry_s: f64, mut wet_s: f64| {
                for _ in 0..40 {
                    let mid = 0.5 * (dry_s + wet_s);
                    if wet(mid) {
                        wet_s = mid;
                    } else {
                        dry_s = mid;
                    }
                }
                wet_s
            };
            let k = ((s1 - s0) / (0.25 * dx)).ceil().max(1.0) as usize;
            let samples: Vec<(f64, bool)> = (0..=k)
                .map(|i| {
                    let s = s0 + (s1 - s0) * i as f64 / k as f64;
                    (s, wet(s))
                })
                .collect();
            let mut i = 0;
            while i < samples.len() {
                if !samples[i].1 {
                    i += 1;
                    continue;
                }
                let start = i;
                while i + 1 < samples.len() && samples[i + 1].1 {
                    i += 1;
                }
                let lo = if start > 0 {
                    refine(samples[start - 1].0, samples[start].0)
                } else {
                    samples[start].0
                };
                let hi = if i + 1 < samples.len() {
                    refine(samples[i + 1].0, samples[i].0)
                } else {
                    samples[i].0
                };
                i += 1;
                let s = along.clamp(lo, hi);
                let p = a + t_hat * s;
                let dist = (p - r).norm();
                if !(dist > 0.0 && dist <= depth) {
                    continue;
                }
                let face = along > lo && along < hi;
                let (normal, rule) = if face {
                    (n, MirrorRule::Face)
                } else {
                    ((p - r) / dist, MirrorRule::Vertex)
                };
                let mirror = Point2::from(2.0 * p.coords - r.coords);
                if !outside(&mirror) || !reach(&mirror) {
                    continue;
                }
                if best.is_none_or(|g| dist < g.depth) {
                    best = Some(Ghost {
                        position: r,
                        mirror,
                        boundary: p,
                        normal,
                        depth: dist,
                        rule,
                    });
                }
            }
        }
    }
    best
}
