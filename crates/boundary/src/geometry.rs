//! Solid shapes and their point queries, in the solid's own frame (SPEC §4).
//!
//! A [`Solid`] is a union of members, each a polygon (rectangle, open-top tank, convex or
//! non-convex polygon) or a ball. Polygons are held as closed counter-clockwise parry2d
//! [`Polyline`]s built with [`PolylineFlags::ORIENTED`], so that
//! `project_local_point_and_get_location` returns the exact closest boundary point, whether the
//! query point is inside, and the segment or vertex it landed on (a convex decomposition or a
//! triangle mesh would report internal edges as boundary). parry2d does its math in glam
//! (`DVec2`); that type stays inside this module and the public API speaks nalgebra.
//!
//! Conventions of every query:
//! - the *normal* is unit and points from the boundary INTO THE FLUID (out of the solid);
//! - the *signed distance* is negative inside the solid, positive in the fluid, and
//!   `p = point + signed_distance · normal` holds for the returned closest point;
//! - points exactly on the boundary count as inside.
//!
//! Wetted and dry sides: the outer faces of an open-top tank never see fluid. For a point inside
//! the solid the closest point is searched on the *wetted* boundary only (for every shape except
//! the tank this is the whole boundary), so a ghost in a tank wall is always mirrored through
//! the inner face or the wall top, never through the outer face, whatever the wall thickness.
//! Outside the solid the closest point is the true closest point of the whole boundary.

use std::path::Path;

use nalgebra::{Point2, Vector2};
use parry2d_f64::math::Vector as GVec;
use parry2d_f64::query::{PointQuery, PointQueryWithLocation};
use parry2d_f64::shape::{Ball, Polyline, PolylineFlags, SegmentPointLocation};

use crate::BoundaryError;

/// Distance from a solid's outline, as a fraction of the lattice spacing, within which a
/// lattice node counts as on the outline ([`Solid::holds_node`]): far above the round-off of
/// node coordinates (about 1e-16 of the domain's size, 1e-12 Δx for 1e4 nodes across), far
/// below any distance the kernel resolves.
pub const NODE_TOLERANCE: f64 = 1e-9;

fn gv(p: &Point2<f64>) -> GVec {
    GVec::new(p.x, p.y)
}

fn np(v: GVec) -> Point2<f64> {
    Point2::new(v.x, v.y)
}

fn nv(v: GVec) -> Vector2<f64> {
    Vector2::new(v.x, v.y)
}

/// The boundary feature a closest point lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    /// The interior of edge `e` of a polygon member: the segment from
    /// `vertices()[e]` to `vertices()[(e + 1) % n]` (counter-clockwise order).
    Edge(usize),
    /// Vertex `v` of a polygon member (`vertices()[v]`): the query point lies in the vertex's
    /// Voronoi region (a convex solid corner seen from the fluid, or a concave solid corner seen
    /// from inside the solid).
    Vertex(usize),
    /// The surface of a ball member.
    Sphere,
    /// A point where the boundary of `member` crosses the boundary of member `.0` of a union
    /// (a corner of the union that is no member's vertex).
    Junction(usize),
}

/// The closest boundary point of a solid to a query point (all in the solid's frame, m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoundaryPoint {
    /// The closest (wetted, for points inside) boundary point p_B (m).
    pub point: Point2<f64>,
    /// The unit normal at `point`, pointing into the fluid (out of the solid). At a vertex it is
    /// the direction from the vertex toward the query point (outside) or from the query point
    /// toward the vertex (inside); for a query point on a vertex it is the bisector of the two
    /// edge normals.
    pub normal: Vector2<f64>,
    /// Signed distance (m): −|p − p_B| inside the solid, +|p − p_B| outside.
    pub signed_distance: f64,
    /// Index of the member of the union that gave the point (0 for a single shape).
    pub member: usize,
    /// The feature of that member the point lies on.
    pub feature: Feature,
}

/// A simple polygon member: counter-clockwise vertices, the closed oriented parry2d polyline,
/// and the wetted subset of its edges.
#[derive(Clone, Debug)]
pub struct Polygon {
    vertices: Vec<Point2<f64>>,
    outline: Polyline,
    /// The wetted edges as a polyline over the same vertices, with the outline edge index of
    /// each of its segments; `None` when every edge is wetted.
    wet: Option<(Polyline, Vec<usize>)>,
}

/// The signed area of a closed polyline (m², positive when counter-clockwise).
pub fn signed_area(vertices: &[Point2<f64>]) -> f64 {
    let n = vertices.len();
    let mut a = 0.0;
    for i in 0..n {
        let p = vertices[i];
        let q = vertices[(i + 1) % n];
        a += p.x * q.y - q.x * p.y;
    }
    0.5 * a
}

fn cross(o: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Whether closed segments [a, b] and [c, d] share a point.
fn segments_meet(a: &Point2<f64>, b: &Point2<f64>, c: &Point2<f64>, d: &Point2<f64>) -> bool {
    let d1 = cross(c, d, a);
    let d2 = cross(c, d, b);
    let d3 = cross(a, b, c);
    let d4 = cross(a, b, d);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |p: &Point2<f64>, q: &Point2<f64>, r: &Point2<f64>, o: f64| {
        o == 0.0
            && r.x >= p.x.min(q.x)
            && r.x <= p.x.max(q.x)
            && r.y >= p.y.min(q.y)
            && r.y <= p.y.max(q.y)
    };
    on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4)
}

/// Checks a closed outline (input order) and returns it without a repeated closing vertex.
fn validate(vertices: &[Point2<f64>]) -> Result<Vec<Point2<f64>>, BoundaryError> {
    let mut v: Vec<Point2<f64>> = vertices.to_vec();
    if v.len() >= 2 && v.first() == v.last() {
        v.pop();
    }
    if let Some((i, p)) = v
        .iter()
        .enumerate()
        .find(|(_, p)| !p.x.is_finite() || !p.y.is_finite())
    {
        return Err(BoundaryError::Polygon(format!(
            "vertex {i} ({}, {}) is not finite; give finite coordinates in m",
            p.x, p.y
        )));
    }
    if v.len() < 3 {
        return Err(BoundaryError::Polygon(format!(
            "{} vertices given; a polygon needs at least 3 distinct vertices",
            v.len()
        )));
    }
    let n = v.len();
    for i in 0..n {
        if v[i] == v[(i + 1) % n] {
            return Err(BoundaryError::Polygon(format!(
                "vertices {i} and {} are the same point ({}, {}); remove the duplicate",
                (i + 1) % n,
                v[i].x,
                v[i].y
            )));
        }
    }
    let (lo, hi) = bounds(&v);
    let scale = (hi - lo).norm();
    let area = signed_area(&v);
    if area.abs() <= 1e-12 * scale * scale {
        return Err(BoundaryError::Polygon(format!(
            "the outline encloses no area (signed area {area:e} m²); give the vertices of a \
             polygon with a non-empty interior"
        )));
    }
    // Simple: non-adjacent edges do not meet, adjacent edges do not fold back on each other.
    for i in 0..n {
        let (a, b) = (&v[i], &v[(i + 1) % n]);
        let c = &v[(i + 2) % n];
        if cross(a, b, c) == 0.0 && (b - a).dot(&(c - b)) < 0.0 {
            return Err(BoundaryError::Polygon(format!(
                "edges {i} and {} fold back on each other at vertex {} ({}, {}); remove the spike",
                (i + 1) % n,
                (i + 1) % n,
                b.x,
                b.y
            )));
        }
        for j in (i + 2)..n {
            if i == 0 && j == n - 1 {
                continue; // adjacent through the closing edge
            }
            let (c, d) = (&v[j], &v[(j + 1) % n]);
            if segments_meet(a, b, c, d) {
                return Err(BoundaryError::Polygon(format!(
                    "edge {i} (vertex {i} to {}) crosses or touches edge {j} (vertex {j} to {}); \
                     the outline must be a simple closed curve: reorder or split the vertices",
                    (i + 1) % n,
                    (j + 1) % n
                )));
            }
        }
    }
    Ok(v)
}

fn bounds(v: &[Point2<f64>]) -> (Point2<f64>, Point2<f64>) {
    let mut lo = Point2::new(f64::INFINITY, f64::INFINITY);
    let mut hi = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
    for p in v {
        lo.x = lo.x.min(p.x);
        lo.y = lo.y.min(p.y);
        hi.x = hi.x.max(p.x);
        hi.y = hi.y.max(p.y);
    }
    (lo, hi)
}

/// Counter-clockwise and canonical: reverse a clockwise outline (negative signed area) and
/// start at the lowest (then leftmost) vertex, so that the same polygon given in either
/// orientation or from another starting vertex gives the same vertex list, the same parry2d
/// polyline and so the same answers, ties included.
fn canonical(mut v: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    if signed_area(&v) < 0.0 {
        v.reverse();
    }
    let start = (0..v.len())
        .min_by(|&a, &b| {
            (v[a].y, v[a].x)
                .partial_cmp(&(v[b].y, v[b].x))
                .expect("finite")
        })
        .unwrap_or(0);
    v.rotate_left(start);
    v
}

impl Polygon {
    /// Builds from counter-clockwise, validated vertices; `wetted[e]` says whether edge `e`
    /// can see fluid (`None`: all edges).
    fn build(vertices: Vec<Point2<f64>>, wetted: Option<Vec<bool>>) -> Self {
        let n = vertices.len() as u32;
        let gverts: Vec<GVec> = vertices.iter().map(gv).collect();
        let indices: Vec<[u32; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
        let outline = Polyline::with_flags(
            gverts.clone(),
            Some(indices.clone()),
            PolylineFlags::ORIENTED,
        );
        let wet = wetted.filter(|w| w.iter().any(|x| !x)).map(|w| {
            let edges: Vec<usize> = (0..n as usize).filter(|&e| w[e]).collect();
            let idx: Vec<[u32; 2]> = edges.iter().map(|&e| indices[e]).collect();
            (
                Polyline::with_flags(gverts, Some(idx), PolylineFlags::ORIENTED),
                edges,
            )
        });
        Polygon {
            vertices,
            outline,
            wet,
        }
    }

    /// The vertices, counter-clockwise, starting at the lowest (then leftmost) one (m).
    pub fn vertices(&self) -> &[Point2<f64>] {
        &self.vertices
    }

    /// Whether edge `e` (from `vertices()[e]` to the next vertex) can see fluid.
    pub fn is_wetted(&self, e: usize) -> bool {
        match &self.wet {
            None => true,
            Some((_, edges)) => edges.contains(&e),
        }
    }

    fn query(&self, p: &Point2<f64>) -> (BoundaryPoint, bool) {
        let q = gv(p);
        let (proj, (seg, loc)) = self.outline.project_local_point_and_get_location(q, false);
        let inside = proj.is_inside;
        let (line, proj, seg, loc, edge) = match (&self.wet, inside) {
            (Some((wet, edges)), true) => {
                let (proj, (seg, loc)) = wet.project_local_point_and_get_location(q, false);
                (wet, proj, seg, loc, edges[seg as usize])
            }
            _ => (&self.outline, proj, seg, loc, seg as usize),
        };
        let sign = if inside { -1.0 } else { 1.0 };
        let d = q - proj.point;
        let dist = d.length();
        let segment = line.segment(seg);
        let face = segment.normal().unwrap_or(GVec::Y);
        let (normal, feature) = match loc {
            SegmentPointLocation::OnEdge(_) => (face, Feature::Edge(edge)),
            SegmentPointLocation::OnVertex(k) => {
                let vi = line.indices()[seg as usize][k as usize];
                let n = if dist > 0.0 {
                    d * (sign / dist)
                } else {
                    line.pseudo_normals()
                        .map(|pn| pn[vi as usize])
                        .filter(|pn| pn.length() > 0.5)
                        .unwrap_or(face)
                };
                (n, Feature::Vertex(vi as usize))
            }
        };
        (
            BoundaryPoint {
                point: np(proj.point),
                normal: nv(normal),
                signed_distance: sign * dist,
                member: 0,
                feature,
            },
            inside,
        )
    }
}

/// One member of a [`Solid`].
#[derive(Clone, Debug)]
pub enum Member {
    /// A simple polygon (rectangle, tank, convex or non-convex outline).
    Polygon(Box<Polygon>),
    /// A ball (a disc in 2D).
    Ball {
        /// Centre (m).
        centre: Point2<f64>,
        /// Radius (m).
        radius: f64,
        /// The parry2d shape, centred at the origin.
        shape: Ball,
    },
}

impl Member {
    fn contains(&self, p: &Point2<f64>) -> bool {
        match self {
            Member::Polygon(poly) => poly.outline.contains_local_point(gv(p)),
            Member::Ball { centre, shape, .. } => shape.contains_local_point(gv(p) - gv(centre)),
        }
    }

    fn query(&self, p: &Point2<f64>) -> (BoundaryPoint, bool) {
        match self {
            Member::Polygon(poly) => poly.query(p),
            Member::Ball {
                centre,
                radius,
                shape,
            } => {
                let rel = gv(p) - gv(centre);
                let proj = shape.project_local_point(rel, false);
                let r = rel.length();
                let n = if r > 0.0 { rel / r } else { GVec::Y };
                let point = if r > 0.0 {
                    proj.point + gv(centre)
                } else {
                    gv(centre) + n * *radius
                };
                (
                    BoundaryPoint {
                        point: np(point),
                        normal: nv(n),
                        signed_distance: r - radius,
                        member: 0,
                        feature: Feature::Sphere,
                    },
                    r <= *radius,
                )
            }
        }
    }

    /// The distance from `p` to the member's whole outline, dry faces included (m): a
    /// 1-Lipschitz function of `p`.
    fn outline_distance(&self, p: &Point2<f64>) -> f64 {
        match self {
            Member::Polygon(poly) => {
                let q = gv(p);
                (q - poly.outline.project_local_point(q, false).point).length()
            }
            Member::Ball { centre, radius, .. } => ((p - centre).norm() - radius).abs(),
        }
    }

    fn bounds(&self) -> (Point2<f64>, Point2<f64>) {
        match self {
            Member::Polygon(p) => bounds(&p.vertices),
            Member::Ball { centre, radius, .. } => (
                Point2::new(centre.x - radius, centre.y - radius),
                Point2::new(centre.x + radius, centre.y + radius),
            ),
        }
    }
}

/// A solid body or wall: a union of polygon and ball members, described in its own frame (m).
///
/// SPEC §4: every solid is a parry2d shape whose interior is later filled with ghost particles
/// (see [`crate::ghosts`]). The constructors validate their input and return
/// [`BoundaryError`] with the fix.
///
/// ```
/// use marea_boundary::geometry::Solid;
/// use nalgebra::Point2;
/// let tank = Solid::open_top_tank(Point2::new(0.0, 0.0), Point2::new(2.0, 1.0), 0.1).unwrap();
/// assert!(tank.contains(&Point2::new(-0.05, 0.5)));   // in the left wall
/// assert!(!tank.contains(&Point2::new(1.0, 0.5)));    // in the fluid
/// let b = tank.closest_boundary_point(&Point2::new(1.0, 0.25));
/// assert!((b.signed_distance - 0.25).abs() < 1e-15);  // above the bottom
/// assert_eq!(b.normal, nalgebra::Vector2::new(0.0, 1.0));
/// ```
#[derive(Clone, Debug)]
pub struct Solid {
    members: Vec<Member>,
}

impl Solid {
    fn from_polygon(v: Vec<Point2<f64>>) -> Self {
        Solid {
            members: vec![Member::Polygon(Box::new(Polygon::build(
                canonical(v),
                None,
            )))],
        }
    }

    /// A filled axis-aligned box `[min.x, max.x] × [min.y, max.y]` (m).
    pub fn rectangle(min: Point2<f64>, max: Point2<f64>) -> Result<Self, BoundaryError> {
        for (what, value) in [
            ("rectangle width", max.x - min.x),
            ("rectangle height", max.y - min.y),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(BoundaryError::Parameter {
                    what,
                    value,
                    fix: "give min < max in both coordinates",
                });
            }
        }
        Ok(Self::from_polygon(vec![
            min,
            Point2::new(max.x, min.y),
            max,
            Point2::new(min.x, max.y),
        ]))
    }

    /// An open-top tank: walls of `thickness` (m) around the inner (fluid) rectangle
    /// `[inner_min, inner_max]`, below it and on both sides up to `inner_max.y`, open at the
    /// top. The outer faces are dry: points inside the walls are measured to the inner faces
    /// and the wall tops only (see the module docs). Choose a thickness of at least the ghost
    /// depth (one kernel support) and, to continue the fluid lattice, a whole number of Δx.
    pub fn open_top_tank(
        inner_min: Point2<f64>,
        inner_max: Point2<f64>,
        thickness: f64,
    ) -> Result<Self, BoundaryError> {
        for (what, value) in [
            ("tank inner width", inner_max.x - inner_min.x),
            ("tank inner height", inner_max.y - inner_min.y),
        ] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(BoundaryError::Parameter {
                    what,
                    value,
                    fix: "give inner_min < inner_max in both coordinates",
                });
            }
        }
        if !(thickness > 0.0 && thickness.is_finite()) {
            return Err(BoundaryError::Parameter {
                what: "tank wall thickness",
                value: thickness,
                fix: "give a positive thickness, at least one kernel support (3h)",
            });
        }
        let (a, b, t) = (inner_min, inner_max, thickness);
        // Counter-clockwise from the lowest-leftmost vertex (canonical already).
        let v = vec![
            Point2::new(a.x - t, a.y - t),
            Point2::new(b.x + t, a.y - t),
            Point2::new(b.x + t, b.y),
            Point2::new(b.x, b.y),
            Point2::new(b.x, a.y),
            Point2::new(a.x, a.y),
            Point2::new(a.x, b.y),
            Point2::new(a.x - t, b.y),
        ];
        // Edges: 0 outer bottom, 1 outer right, 2 right top, 3 right inner, 4 inner bottom,
        // 5 left inner, 6 left top, 7 outer left.
        let wetted = vec![false, false, true, true, true, true, true, false];
        Ok(Solid {
            members: vec![Member::Polygon(Box::new(Polygon::build(v, Some(wetted))))],
        })
    }

    /// A convex polygon, vertices in either orientation (m); refused if not convex
    /// (collinear vertices are allowed).
    pub fn convex_polygon(vertices: &[Point2<f64>]) -> Result<Self, BoundaryError> {
        let v = validate(vertices)?;
        let s = signed_area(&v).signum();
        let n = v.len();
        for i in 0..n {
            let c = cross(&v[(i + n - 1) % n], &v[i], &v[(i + 1) % n]);
            if c * s < 0.0 {
                return Err(BoundaryError::NotConvex {
                    vertex: i,
                    x: v[i].x,
                    y: v[i].y,
                });
            }
        }
        Ok(Self::from_polygon(v))
    }

    /// A simple (possibly non-convex) polygon given as a closed polyline (m): counter-clockwise
    /// expected, clockwise input is re-oriented (detected by the sign of the signed area); a
    /// repeated closing vertex is dropped. Refused if it crosses itself or has no area.
    pub fn polygon(vertices: &[Point2<f64>]) -> Result<Self, BoundaryError> {
        Ok(Self::from_polygon(validate(vertices)?))
    }

    /// A polygon read from a CSV file of vertices (see [`read_vertices_csv`]), then as
    /// [`Solid::polygon`]; errors name the file.
    pub fn polygon_from_csv(path: impl AsRef<Path>) -> Result<Self, BoundaryError> {
        let path = path.as_ref();
        let v = read_vertices_csv(path)?;
        Self::polygon(&v).map_err(|e| BoundaryError::InFile {
            file: path.to_path_buf(),
            source: Box::new(e),
        })
    }

    /// A ball (disc) of `radius` (m) around `centre`.
    pub fn ball(centre: Point2<f64>, radius: f64) -> Result<Self, BoundaryError> {
        if !(radius > 0.0 && radius.is_finite() && centre.x.is_finite() && centre.y.is_finite()) {
            return Err(BoundaryError::Parameter {
                what: "ball radius",
                value: radius,
                fix: "give a finite centre and a positive radius",
            });
        }
        Ok(Solid {
            members: vec![Member::Ball {
                centre,
                radius,
                shape: Ball::new(radius),
            }],
        })
    }

    /// The union (compound) of solids; their members are concatenated in order.
    ///
    /// Closest-point rule of a union (its boundary is the part of the members' boundaries that
    /// is not strictly inside another member): first the nearest of the members' own closest
    /// points (parry2d queries); if that point is not strictly inside another member it is on
    /// the union's boundary and is the answer (always so outside the union, i.e. in the fluid,
    /// and for disjoint members). Otherwise (a point inside an overlap whose nearest member
    /// boundary is covered) every edge foot, ball point and crossing of two members'
    /// boundaries ([`Feature::Junction`]) is a candidate, the covered ones are dropped and the
    /// nearest one wins. Inside a tank member only its wetted faces count.
    pub fn union(solids: impl IntoIterator<Item = Solid>) -> Result<Self, BoundaryError> {
        let members: Vec<Member> = solids.into_iter().flat_map(|s| s.members).collect();
        if members.is_empty() {
            return Err(BoundaryError::EmptyUnion);
        }
        Ok(Solid { members })
    }

    /// The members of the union (one for a single shape).
    pub fn members(&self) -> &[Member] {
        &self.members
    }

    /// Whether `p` (solid frame, m) is inside the solid (boundary included).
    pub fn contains(&self, p: &Point2<f64>) -> bool {
        self.members.iter().any(|m| m.contains(p))
    }

    /// Whether the lattice node `p` (solid frame, m) of a lattice of spacing `dx` (m) belongs
    /// to the solid: inside it, or on its outline to within [`NODE_TOLERANCE`]` · dx`. The
    /// fluid filler and the ghost generator both ask this, so that a node on a face (a wall at
    /// 45° to the lattice passes through a row of nodes) is a ghost of depth 0, never a fluid
    /// particle on the wall nor a node that is neither (a hole in the lattice): whether
    /// [`Solid::contains`] counts a point on the boundary depends on the round-off of its
    /// coordinates.
    pub fn holds_node(&self, p: &Point2<f64>, dx: f64) -> bool {
        self.contains(p) || self.outline_distance_bound(p) <= NODE_TOLERANCE * dx
    }

    /// A lower bound of |[`Solid::signed_distance`]| at `p` (m) that is 1-Lipschitz in `p`:
    /// the distance to the nearest member outline, dry faces and covered parts included.
    /// The union's boundary is part of the members' outlines and the signed distance measures
    /// to a part of that boundary, so the bound holds; unlike the signed distance (which jumps
    /// across a dry face) it changes by at most |Δp| over a step Δp, which lets a search
    /// discard a whole box of nodes from one query at its centre.
    pub fn outline_distance_bound(&self, p: &Point2<f64>) -> f64 {
        self.members
            .iter()
            .map(|m| m.outline_distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// The signed distance of `p` to the boundary (m): negative inside, positive in the fluid.
    pub fn signed_distance(&self, p: &Point2<f64>) -> f64 {
        self.closest_boundary_point(p).signed_distance
    }

    /// The closest boundary point to `p` (solid frame, m), with the unit normal there pointing
    /// into the fluid and the signed distance (see [`BoundaryPoint`] and, for unions,
    /// [`Solid::union`]). For points inside a tank wall only the wetted faces count.
    pub fn closest_boundary_point(&self, p: &Point2<f64>) -> BoundaryPoint {
        if self.members.len() == 1 {
            return self.members[0].query(p).0;
        }
        let inside = self.contains(p);
        let dist = |b: &BoundaryPoint| b.signed_distance.abs();
        let (mut best, in_k) = self
            .members
            .iter()
            .enumerate()
            .map(|(k, m)| {
                let (mut b, in_k) = m.query(p);
                b.member = k;
                (b, in_k)
            })
            .min_by(|x, y| dist(&x.0).total_cmp(&dist(&y.0)))
            .expect("a union has members");
        if self.covered(&best.point, &[best.member]) || self.face_covered(&best) {
            return self.union_exhaustive(p, inside);
        }
        // The nearest point over all member boundaries lies on the union's boundary: exact.
        let d = dist(&best);
        if in_k != inside {
            best.normal = -best.normal;
        }
        best.signed_distance = if inside { -d } else { d };
        best
    }

    /// A tolerance on distances, relative to the solid's size (m).
    fn tolerance(&self) -> f64 {
        let (lo, hi) = self.bounds();
        1e-12 * (hi - lo).norm()
    }

    /// Whether the boundary point `b` of member `b.member` (its outward normal `b.normal`)
    /// lies on a face shared with another member: the point just outside member `b.member`
    /// along the normal is inside another member. Two members that touch along a face (a lid
    /// laid on a tank's walls) make that face internal, though no member covers it strictly.
    fn face_covered(&self, b: &BoundaryPoint) -> bool {
        let q = b.point + b.normal * (1e3 * self.tolerance());
        self.members
            .iter()
            .enumerate()
            .any(|(j, m)| j != b.member && m.contains(&q))
    }

    /// Whether `q` is strictly inside a member other than those in `skip`.
    fn covered(&self, q: &Point2<f64>, skip: &[usize]) -> bool {
        let tol = self.tolerance();
        self.members.iter().enumerate().any(|(j, m)| {
            !skip.contains(&j) && m.contains(q) && m.query(q).0.signed_distance < -tol
        })
    }

    /// The exact closest point on a union's boundary, for the rare queries whose nearest
    /// member-boundary point is covered by another member: every edge foot, every ball point
    /// and every crossing of two members' boundaries ([`Feature::Junction`]) is a candidate;
    /// the candidates strictly inside another member are dropped; the nearest one wins.
    fn union_exhaustive(&self, p: &Point2<f64>, inside: bool) -> BoundaryPoint {
        let sign = if inside { -1.0 } else { 1.0 };
        let corner = |q: Point2<f64>, member: usize, feature: Feature| {
            let d = p - q;
            let n = d.norm();
            BoundaryPoint {
                point: q,
                normal: if n > 0.0 {
                    d * (sign / n)
                } else {
                    Vector2::y()
                },
                signed_distance: sign * n,
                member,
                feature,
            }
        };
        let mut cands: Vec<(BoundaryPoint, Vec<usize>)> = Vec::new();
        for (k, m) in self.members.iter().enumerate() {
            match m {
                Member::Polygon(poly) => {
                    let in_k = m.contains(p);
                    let nv = poly.vertices.len();
                    for e in 0..nv {
                        if in_k && !poly.is_wetted(e) {
                            continue;
                        }
                        let (a, b) = (poly.vertices[e], poly.vertices[(e + 1) % nv]);
                        let (ab, ap) = (b - a, p - a);
                        let t = ab.dot(&ap);
                        let l2 = ab.norm_squared();
                        let c = if t <= 0.0 {
                            corner(a, k, Feature::Vertex(e))
                        } else if t >= l2 {
                            corner(b, k, Feature::Vertex((e + 1) % nv))
                        } else {
                            let q = a + ab * (t / l2);
                            BoundaryPoint {
                                point: q,
                                normal: Vector2::new(ab.y, -ab.x) / l2.sqrt(),
                                signed_distance: sign * (p - q).norm(),
                                member: k,
                                feature: Feature::Edge(e),
                            }
                        };
                        cands.push((c, vec![k]));
                    }
                }
                Member::Ball { .. } => {
                    let (mut b, _) = m.query(p);
                    b.member = k;
                    b.signed_distance = sign * b.signed_distance.abs();
                    if !inside {
                        b.normal = (p - b.point).try_normalize(0.0).unwrap_or(b.normal);
                    }
                    cands.push((b, vec![k]));
                }
            }
        }
        for k in 0..self.members.len() {
            for l in (k + 1)..self.members.len() {
                for q in crossings(&self.members[k], &self.members[l]) {
                    cands.push((corner(q, k, Feature::Junction(l)), vec![k, l]));
                }
            }
        }
        let dist = |b: &BoundaryPoint| b.signed_distance.abs();
        cands
            .iter()
            .filter(|(b, skip)| {
                let shared_face = matches!(b.feature, Feature::Edge(_)) && self.face_covered(b);
                !(shared_face || self.covered(&b.point, skip))
            })
            .map(|(b, _)| *b)
            .min_by(|x, y| dist(x).total_cmp(&dist(y)))
            .unwrap_or_else(|| {
                cands
                    .iter()
                    .map(|(b, _)| *b)
                    .min_by(|x, y| dist(x).total_cmp(&dist(y)))
                    .expect("members have boundaries")
            })
    }

    /// The vertices of the polygon edge a feature belongs to (for the corner rule of the ghost
    /// generator): both ends of an edge, nothing for a vertex or a ball.
    pub fn feature_vertices(&self, member: usize, feature: Feature) -> Vec<Point2<f64>> {
        match (&self.members[member], feature) {
            (Member::Polygon(p), Feature::Edge(e)) => {
                let n = p.vertices.len();
                vec![p.vertices[e], p.vertices[(e + 1) % n]]
            }
            _ => Vec::new(),
        }
    }

    /// The axis-aligned bounding box `(min, max)` of the solid (m).
    pub fn bounds(&self) -> (Point2<f64>, Point2<f64>) {
        let mut lo = Point2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
        for m in &self.members {
            let (a, b) = m.bounds();
            lo = Point2::new(lo.x.min(a.x), lo.y.min(a.y));
            hi = Point2::new(hi.x.max(b.x), hi.y.max(b.y));
        }
        (lo, hi)
    }
}

/// The boundary of a member as segments, or as a circle `(centre, radius)`.
enum Outline<'a> {
    Segments(&'a [Point2<f64>]),
    Circle(Point2<f64>, f64),
}

fn outline(m: &Member) -> Outline<'_> {
    match m {
        Member::Polygon(p) => Outline::Segments(&p.vertices),
        Member::Ball { centre, radius, .. } => Outline::Circle(*centre, *radius),
    }
}

fn edges(v: &[Point2<f64>]) -> impl Iterator<Item = (Point2<f64>, Point2<f64>)> + '_ {
    (0..v.len()).map(move |i| (v[i], v[(i + 1) % v.len()]))
}

/// Points where the segment [a, b] meets the circle (c, r).
fn segment_circle(a: Point2<f64>, b: Point2<f64>, c: Point2<f64>, r: f64) -> Vec<Point2<f64>> {
    let (d, f) = (b - a, a - c);
    let (qa, qb, qc) = (d.dot(&d), 2.0 * f.dot(&d), f.dot(&f) - r * r);
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return Vec::new();
    }
    let s = disc.sqrt();
    [(-qb - s) / (2.0 * qa), (-qb + s) / (2.0 * qa)]
        .into_iter()
        .filter(|t| (0.0..=1.0).contains(t))
        .map(|t| a + d * t)
        .collect()
}

/// Points where the boundaries of two members cross.
fn crossings(m: &Member, n: &Member) -> Vec<Point2<f64>> {
    let mut out = Vec::new();
    match (outline(m), outline(n)) {
        (Outline::Segments(u), Outline::Segments(v)) => {
            for (a, b) in edges(u) {
                for (c, d) in edges(v) {
                    let (r, s) = (b - a, d - c);
                    let den = r.x * s.y - r.y * s.x;
                    if den == 0.0 {
                        continue; // parallel: overlapping edges end at vertices, which are candidates
                    }
                    let w = c - a;
                    let t = (w.x * s.y - w.y * s.x) / den;
                    let u = (w.x * r.y - w.y * r.x) / den;
                    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
                        out.push(a + r * t);
                    }
                }
            }
        }
        (Outline::Segments(u), Outline::Circle(c, r))
        | (Outline::Circle(c, r), Outline::Segments(u)) => {
            for (a, b) in edges(u) {
                out.extend(segment_circle(a, b, c, r));
            }
        }
        (Outline::Circle(c1, r1), Outline::Circle(c2, r2)) => {
            let d = (c2 - c1).norm();
            if d > 0.0 && d <= r1 + r2 && d >= (r1 - r2).abs() {
                let a = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d);
                let h = (r1 * r1 - a * a).max(0.0).sqrt();
                let e = (c2 - c1) / d;
                let m = c1 + e * a;
                let perp = Vector2::new(-e.y, e.x);
                out.push(m + perp * h);
                out.push(m - perp * h);
            }
        }
    }
    out
}

/// Reads polygon vertices from a CSV file: one `x,y` per line (m), an optional header line
/// first (a first line that does not parse as two numbers and contains a letter), blank lines
/// and lines starting with `#` ignored. Errors name the file and the line.
pub fn read_vertices_csv(path: impl AsRef<Path>) -> Result<Vec<Point2<f64>>, BoundaryError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| BoundaryError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    parse_vertices_csv(&text, path)
}

/// Parses the text of a vertex CSV file (see [`read_vertices_csv`]); `file` names it in
/// errors.
///
/// ```
/// use marea_boundary::geometry::parse_vertices_csv;
/// let v = parse_vertices_csv("x,y\n0,0\n1,0\n0,1\n", "tri.csv").unwrap();
/// assert_eq!(v.len(), 3);
/// let e = parse_vertices_csv("x,y\n0,0\n1;0\n", "tri.csv").unwrap_err();
/// assert!(e.to_string().starts_with("tri.csv:3:"));
/// ```
pub fn parse_vertices_csv(
    text: &str,
    file: impl AsRef<Path>,
) -> Result<Vec<Point2<f64>>, BoundaryError> {
    let file = file.as_ref();
    let err = |line: usize, message: String| BoundaryError::Csv {
        file: file.to_path_buf(),
        line,
        message,
    };
    let mut out = Vec::new();
    let mut first = true;
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let s = raw.trim();
        if s.is_empty() || s.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = s.split(',').map(str::trim).collect();
        let parsed: Option<Vec<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
        let is_first = std::mem::replace(&mut first, false);
        match parsed {
            Some(xy) if xy.len() == 2 => {
                if !xy[0].is_finite() || !xy[1].is_finite() {
                    return Err(err(line, format!("`{s}` is not a finite point")));
                }
                out.push(Point2::new(xy[0], xy[1]));
            }
            Some(xy) => {
                return Err(err(
                    line,
                    format!("`{s}` has {} fields, expected 2", xy.len()),
                ));
            }
            None if is_first && s.chars().any(|c| c.is_alphabetic()) => {} // header
            None => {
                let bad = fields
                    .iter()
                    .find(|f| f.parse::<f64>().is_err())
                    .copied()
                    .unwrap_or(s);
                return Err(err(line, format!("`{bad}` in `{s}` is not a number")));
            }
        }
    }
    if out.len() < 3 {
        return Err(err(
            text.lines().count().max(1),
            format!(
                "only {} vertices in the file, a polygon needs at least 3",
                out.len()
            ),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> Point2<f64> {
        Point2::new(x, y)
    }

    #[test]
    fn rectangle_queries() {
        let s = Solid::rectangle(p(0.0, 0.0), p(2.0, 1.0)).unwrap();
        assert!(s.contains(&p(1.0, 0.5)));
        assert!(!s.contains(&p(3.0, 0.5)));
        let b = s.closest_boundary_point(&p(1.0, 0.2));
        assert_eq!(b.point, p(1.0, 0.0));
        assert_eq!(b.normal, Vector2::new(0.0, -1.0));
        assert!((b.signed_distance + 0.2).abs() < 1e-15);
        assert!(matches!(b.feature, Feature::Edge(0)));
        // Outside a convex corner: the vertex, normal toward the point.
        let b = s.closest_boundary_point(&p(3.0, 2.0));
        assert_eq!(b.point, p(2.0, 1.0));
        assert!(matches!(b.feature, Feature::Vertex(2)));
        assert!((b.normal - Vector2::new(1.0, 1.0).normalize()).norm() < 1e-15);
        assert!((b.signed_distance - 2f64.sqrt()).abs() < 1e-15);
    }

    /// A lid laid on an open tank's walls (its bottom face on the walls' tops, the layout a
    /// user writes for a closed tank): the shared face is internal. Before, a point in the
    /// wall just below the top was measured to the wall top (the lid does not cover it
    /// strictly), and one in the lid just above to the lid's bottom face: the wall contact
    /// bounced a particle between the two, inside the solid, every step.
    #[test]
    fn touching_members_share_no_boundary() {
        let tank = Solid::open_top_tank(p(0.0, 0.0), p(1.0, 0.5), 0.05).unwrap();
        let lid = Solid::rectangle(p(-0.05, 0.5), p(1.05, 0.55)).unwrap();
        let s = Solid::union([tank, lid]).unwrap();
        // In the wall, 1e-5 below its top and 1.5e-3 from its inner face: the inner face.
        let b = s.closest_boundary_point(&p(-1.5e-3, 0.5 - 1e-5));
        assert!(
            (b.point - p(0.0, 0.5 - 1e-5)).norm() < 1e-12,
            "{:?}",
            b.point
        );
        assert!((b.normal - Vector2::new(1.0, 0.0)).norm() < 1e-12);
        assert!((b.signed_distance + 1.5e-3).abs() < 1e-12);
        // In the lid, 1e-5 above the wall top: the corner of the fluid (the inner face's top).
        let b = s.closest_boundary_point(&p(-1.5e-3, 0.5 + 1e-5));
        assert!(b.signed_distance < 0.0);
        assert!(
            b.point.x > -1e-12 && b.point.y > 0.5 - 1e-12,
            "{:?}",
            b.point
        );
        // In the fluid below the lid: the lid's bottom face, as before.
        let b = s.closest_boundary_point(&p(0.5, 0.49));
        assert!((b.point - p(0.5, 0.5)).norm() < 1e-12);
        assert!((b.normal - Vector2::new(0.0, -1.0)).norm() < 1e-12);
    }

    #[test]
    fn tank_inside_walls_uses_wetted_faces() {
        let s = Solid::open_top_tank(p(0.0, 0.0), p(1.0, 1.0), 0.1).unwrap();
        // Close to the outer face, yet measured to the inner one.
        let b = s.closest_boundary_point(&p(-0.09, 0.5));
        assert_eq!(b.point, p(0.0, 0.5));
        assert_eq!(b.normal, Vector2::new(1.0, 0.0));
        assert!((b.signed_distance + 0.09).abs() < 1e-15);
        // Concave solid corner seen from the wall: the vertex, normal toward the fluid.
        let b = s.closest_boundary_point(&p(-0.03, -0.04));
        assert_eq!(b.point, p(0.0, 0.0));
        assert!(matches!(b.feature, Feature::Vertex(5)));
        assert!((b.normal - Vector2::new(0.6, 0.8)).norm() < 1e-15);
        // Outside the tank (dry side): the true distance to the outer face.
        let b = s.closest_boundary_point(&p(-0.3, 0.5));
        assert!((b.signed_distance - 0.2).abs() < 1e-15);
        assert_eq!(b.normal, Vector2::new(-1.0, 0.0));
    }

    #[test]
    fn ball_and_union() {
        let s = Solid::union([
            Solid::ball(p(0.0, 0.0), 1.0).unwrap(),
            Solid::rectangle(p(0.5, -0.25), p(3.0, 0.25)).unwrap(),
        ])
        .unwrap();
        assert!(s.contains(&p(2.0, 0.0)));
        assert!(s.contains(&p(0.0, 0.9)));
        // Inside the overlap: the ball's boundary at (1, 0) is inside the bar and the bar's
        // faces at x = 0.9 are inside the ball; the nearest union point is where the bar's top
        // leaves the ball.
        let b = s.closest_boundary_point(&p(0.9, 0.0));
        let q = p((1.0f64 - 0.0625).sqrt(), 0.25);
        assert!((b.point - q).norm() < 1e-14, "{b:?}");
        assert!(matches!(b.feature, Feature::Junction(1)));
        assert!((b.signed_distance + (q - p(0.9, 0.0)).norm()).abs() < 1e-14);
        assert!(b.normal.dot(&(q - p(0.9, 0.0))) > 0.0);
        let b = s.closest_boundary_point(&p(0.0, 2.0));
        assert!((b.signed_distance - 1.0).abs() < 1e-15);
        assert_eq!(b.feature, Feature::Sphere);
    }

    #[test]
    fn bad_polygons_are_refused_with_a_fix() {
        let bow = [p(0.0, 0.0), p(2.0, 2.0), p(2.0, 0.0), p(0.0, 1.0)];
        let e = Solid::polygon(&bow).unwrap_err().to_string();
        assert!(e.contains("crosses"), "{e}");
        let e = Solid::polygon(&[p(0.0, 0.0), p(1.0, 0.0)])
            .unwrap_err()
            .to_string();
        assert!(e.contains("at least 3"), "{e}");
        let l = [
            p(0.0, 0.0),
            p(2.0, 0.0),
            p(2.0, 1.0),
            p(1.0, 1.0),
            p(1.0, 2.0),
            p(0.0, 2.0),
        ];
        assert!(Solid::polygon(&l).is_ok());
        let e = Solid::convex_polygon(&l).unwrap_err().to_string();
        assert!(e.contains("not convex at vertex 3"), "{e}");
        assert!(Solid::ball(p(0.0, 0.0), -1.0).is_err());
        assert!(Solid::rectangle(p(0.0, 0.0), p(0.0, 1.0)).is_err());
    }

    #[test]
    fn csv_errors_name_file_line_and_fix() {
        let e = parse_vertices_csv("x,y\n0,0\n1,0,3\n", "hull.csv").unwrap_err();
        let s = e.to_string();
        assert!(
            s.starts_with("hull.csv:3:") && s.contains("3 fields") && s.contains("`x,y`"),
            "{s}"
        );
        let e = parse_vertices_csv("0,0\n1,a\n", "hull.csv")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("hull.csv:2:") && e.contains("`a`"), "{e}");
        let v = parse_vertices_csv("# hull\n\n0, 0\n 1,0\n0,1", "h").unwrap();
        assert_eq!(v, vec![p(0.0, 0.0), p(1.0, 0.0), p(0.0, 1.0)]);
    }
}
