//! Ghost generation: mirror nodes in the fluid, band depth, lattice continuity, corner rules,
//! orientation independence, CSV round trip.

use marea_boundary::geometry::Solid;
use marea_boundary::ghosts::{GhostSet, Lattice, MirrorRule};
use nalgebra::Point2;

fn p(x: f64, y: f64) -> Point2<f64> {
    Point2::new(x, y)
}

const DX: f64 = 0.01;
/// 3h with h = 1.33 Δx: 3.99 Δx, not a half-integer multiple of Δx (no ties in the counts).
const DEPTH: f64 = 3.0 * 1.33 * DX;

/// The checks every ghost set must pass: mirror nodes outside the solid (in the fluid), at the
/// ghost's depth d from the mirror centre p_B, r_s − r* = −2 d n, n unit, the depth within the
/// band. The distance of r* to the whole boundary is at most d (a face mirror near a concave
/// solid corner lands closer to the other wall), and exactly d for face mirrors of a convex
/// solid (`convex`).
fn check_mirrors(solid: &Solid, g: &GhostSet, convex: bool) {
    assert!(!g.is_empty());
    for s in g.iter() {
        assert!(s.depth > 0.0 && s.depth <= DEPTH + 1e-15, "{s:?}");
        assert!((s.normal.norm() - 1.0).abs() < 1e-12, "{s:?}");
        assert_ne!(s.rule, MirrorRule::Unresolved, "{s:?}");
        let sd = solid.signed_distance(&s.mirror);
        assert!(
            !solid.contains(&s.mirror) && sd > 0.0,
            "mirror in the solid: {s:?}"
        );
        assert!(
            ((s.mirror - s.boundary).norm() - s.depth).abs() < 1e-12 * DX,
            "{s:?}"
        );
        assert!(
            ((s.position - s.mirror) + 2.0 * s.depth * s.normal).norm() < 1e-12 * DX,
            "{s:?}"
        );
        // The ghost itself is at its depth below the boundary.
        assert!(
            (solid.signed_distance(&s.position) + s.depth).abs() < 1e-12 * DX,
            "{s:?}"
        );
        assert!(sd <= s.depth + 1e-12 * DX, "{s:?}");
        if convex {
            assert_eq!(s.rule, MirrorRule::Face);
            assert!((sd - s.depth).abs() < 1e-12 * DX, "{s:?} sd* = {sd}");
        }
    }
}

/// Every coordinate is origin + (i + 1/2) Δx.
fn check_on_lattice(g: &GhostSet, origin: Point2<f64>) {
    for s in g.iter() {
        for (c, o) in [(s.position.x, origin.x), (s.position.y, origin.y)] {
            let k = (c - o) / DX - 0.5;
            assert!((k - k.round()).abs() < 1e-9, "{c} is off the lattice");
        }
    }
}

/// The analytic count of a rectangle of nx × ny lattice cells: the ring of m layers,
/// m = the number of node rows with (j + 1/2) Δx ≤ depth.
fn ring_count(nx: usize, ny: usize, depth: f64) -> usize {
    let m = (depth / DX + 0.5).floor() as usize;
    if 2 * m >= nx || 2 * m >= ny {
        nx * ny
    } else {
        nx * ny - (nx - 2 * m) * (ny - 2 * m)
    }
}

#[test]
fn box_obstacle_fills_exactly_the_band() {
    let (nx, ny) = (20, 12);
    let solid = Solid::rectangle(p(0.0, 0.0), p(nx as f64 * DX, ny as f64 * DX)).unwrap();
    let g = GhostSet::generate(&solid, DX, DEPTH).unwrap();
    assert_eq!(g.len(), ring_count(nx, ny, DEPTH));
    for depth in [1.2 * DX, 2.7 * DX, 5.1 * DX, 7.0 * DX] {
        let g = GhostSet::generate(&solid, DX, depth).unwrap();
        assert_eq!(g.len(), ring_count(nx, ny, depth), "depth {depth}");
    }
    check_mirrors(&solid, &g, true);
    check_on_lattice(&g, p(0.0, 0.0));
    // A box obstacle has only convex corners: every ghost is face-mirrored.
    assert_eq!(g.rule_counts(), [g.len(), 0, 0, 0]);
    assert!((g.volume() - DX * DX).abs() < 1e-20);
}

#[test]
fn box_obstacle_off_the_origin_continues_an_anchored_lattice() {
    let origin = p(-0.3, 0.05);
    let lattice = Lattice::new(origin, DX).unwrap();
    let (x0, y0) = (origin.x + 7.0 * DX, origin.y + 3.0 * DX);
    let solid = Solid::rectangle(p(x0, y0), p(x0 + 15.0 * DX, y0 + 9.0 * DX)).unwrap();
    let g = GhostSet::generate_on(&solid, &lattice, DEPTH).unwrap();
    assert_eq!(g.len(), ring_count(15, 9, DEPTH));
    check_mirrors(&solid, &g, true);
    check_on_lattice(&g, origin);
}

#[test]
fn open_top_tank_ghosts_mirror_into_the_fluid_and_continue_its_lattice() {
    let (nx, ny) = (40usize, 20usize);
    let (l, h) = (nx as f64 * DX, ny as f64 * DX);
    let t = 4.0 * DX;
    let solid = Solid::open_top_tank(p(0.0, 0.0), p(l, h), t).unwrap();
    let g = GhostSet::generate(&solid, DX, DEPTH).unwrap();
    check_mirrors(&solid, &g, false);
    check_on_lattice(&g, p(0.0, 0.0));

    // The fluid lattice of the tank: nodes (i + 1/2) Δx inside [0, l] × [0, h]. Across each
    // wall the nearest ghost is Δx/2 behind it, like the nearest fluid node in front: the
    // spacing is Δx everywhere.
    let min_gap_left =
        g.x.iter()
            .filter(|&&x| x < 0.0)
            .fold(f64::INFINITY, |a, &x| a.min(-x));
    let min_gap_bottom =
        g.y.iter()
            .filter(|&&y| y < 0.0)
            .fold(f64::INFINITY, |a, &y| a.min(-y));
    assert!((min_gap_left - 0.5 * DX).abs() < 1e-12);
    assert!((min_gap_bottom - 0.5 * DX).abs() < 1e-12);
    for s in g.iter() {
        let fluid_node = |q: Point2<f64>| q.x > 0.0 && q.x < l && q.y > 0.0 && q.y < h;
        assert!(
            !fluid_node(s.position),
            "a ghost in the fluid region: {s:?}"
        );
    }

    // The walls (4 Δx thick, 3.99 Δx deep band) are filled through, measured from the wetted
    // faces only, except the ghosts of the corner quadrants beyond the band around the
    // concave corners (0, 0) and (l, 0).
    let m = 4i64;
    let mut expected = 0;
    let mut corner = 0;
    for j in -m..ny as i64 {
        for i in -m..(nx as i64 + m) {
            let q = p((i as f64 + 0.5) * DX, (j as f64 + 0.5) * DX);
            let in_wall = i < 0 || i >= nx as i64 || j < 0;
            if !in_wall {
                continue;
            }
            let below = j < 0;
            let side = i < 0 || i >= nx as i64;
            let d = if below && side {
                let cx = if i < 0 { 0.0 } else { l };
                corner += 1;
                (q - p(cx, 0.0)).norm()
            } else {
                0.0 // within one wall's thickness of its inner face or top: inside the band
            };
            if d <= DEPTH {
                expected += 1;
            } else {
                corner -= 1;
            }
        }
    }
    assert_eq!(g.len(), expected);
    // The corner-quadrant ghosts are point reflections through the corner vertex.
    let [face, vertex, fallback, unresolved] = g.rule_counts();
    assert_eq!(vertex, corner, "vertex-rule ghosts");
    assert_eq!((fallback, unresolved), (0, 0));
    assert_eq!(face + vertex, g.len());
    for s in g.iter().filter(|s| s.rule == MirrorRule::Vertex) {
        assert!(
            s.boundary == p(0.0, 0.0) || s.boundary == p(l, 0.0),
            "{s:?}"
        );
        assert!(
            s.mirror.x > 0.0 && s.mirror.x < l && s.mirror.y > 0.0,
            "{s:?}"
        );
    }
    // Inner faces: the ghost nearest to the bottom at x = 0.155 mirrors onto the first fluid
    // node above it.
    let k = (0..g.len())
        .find(|&k| (g.x[k] - 0.155).abs() < 1e-12 && (g.y[k] + 0.005).abs() < 1e-12)
        .unwrap();
    assert!((g.mirror_y[k] - 0.005).abs() < 1e-15 && g.normal_y[k] == 1.0);
}

/// A ship-like section with a rectangular keel notch of width `w`, 3 Δx high.
fn notched_hull(w: f64) -> Solid {
    let top = -0.1 + 3.0 * DX;
    Solid::polygon(&[
        p(-0.2, 0.0),
        p(-0.15, -0.1),
        p(-w / 2.0, -0.1),
        p(-w / 2.0, top),
        p(w / 2.0, top),
        p(w / 2.0, -0.1),
        p(0.15, -0.1),
        p(0.2, 0.0),
        p(0.15, 0.05),
        p(-0.15, 0.05),
    ])
    .unwrap()
}

/// A notch wider than the ghost depth: every mirror lands in the fluid (the notch's inner
/// corners by point reflection).
#[test]
fn wide_keel_notch_mirrors_into_the_notch() {
    let solid = notched_hull(10.0 * DX);
    let lattice = Lattice::new(p(0.0013, 0.0007), DX).unwrap();
    let g = GhostSet::generate_on(&solid, &lattice, DEPTH).unwrap();
    check_mirrors(&solid, &g, false);
    let [_, vertex, fallback, unresolved] = g.rule_counts();
    assert!(vertex > 0);
    assert_eq!((fallback, unresolved), (0, 0));
}

/// A notch narrower than the ghost depth (1.5 Δx wide): face mirrors across the notch land in
/// the opposite wall, and the fallback reflects them on (the method of images: across the
/// other wall, round the ceiling corners) until they land in the fluid. Every ghost gets a
/// node in the fluid, near it: before the images (the point reflection through the edge's end
/// vertices alone), the ghosts in the quadrants of the ceiling corners were left unresolved.
#[test]
fn narrow_keel_notch_uses_the_corner_fallback() {
    let w = 1.5 * DX;
    let solid = notched_hull(w);
    let lattice = Lattice::new(p(0.0013, 0.0007), DX).unwrap();
    let g = GhostSet::generate_on(&solid, &lattice, DEPTH).unwrap();
    let [_, _, fallback, unresolved] = g.rule_counts();
    assert!(fallback > 0, "no fallback in the notch");
    assert_eq!(unresolved, 0);
    for s in g.iter() {
        assert!(!solid.contains(&s.mirror), "{s:?}");
        assert!(((s.mirror - s.boundary).norm() - s.depth).abs() < 1e-12 * DX);
        assert!(
            ((s.position - s.mirror) + 2.0 * s.depth * s.normal).norm() < 1e-12 * DX,
            "{s:?}"
        );
        assert!((s.mirror - s.position).norm() <= 4.0 * DEPTH, "{s:?}");
    }
}

/// An acute fluid wedge (a floor and a wall leaning over it at 60°, 45° and 30°, one solid):
/// the ghosts under the floor near the apex mirror into the other wall and those in the wall
/// into the floor. Their images reach the wedge: no ghost unresolved, every node in the fluid
/// and within a few depths of its ghost. Before the images the fallback reflected through
/// the end vertices of the edge, which for a wedge cut from a union can lie metres away.
#[test]
fn acute_wedges_get_every_ghost_a_node_in_the_fluid() {
    for deg in [60.0f64, 45.0, 30.0] {
        let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
        let l = 0.3;
        // The fluid is the wedge between the floor y = 0 (x > 0) and the ray at `deg`; the
        // solid is a union: the floor slab and the wall beyond the ray.
        let floor = Solid::rectangle(p(-0.1, -0.1), p(0.5, 0.0)).unwrap();
        let wall = Solid::polygon(&[
            p(0.0, 0.0),
            p(l * c, l * s),
            p(l * c - 0.1 * s, l * s + 0.1 * c),
            p(-0.1 * s, 0.1 * c),
            p(-0.1, -0.1),
        ])
        .unwrap();
        let solid = Solid::union([floor, wall]).unwrap();
        let lattice = Lattice::new(p(0.0013, 0.0007), DX).unwrap();
        let g = GhostSet::generate_on(&solid, &lattice, DEPTH).unwrap();
        let [_, _, fallback, unresolved] = g.rule_counts();
        assert!(fallback > 0, "{deg}°: no fallback at the apex");
        assert_eq!(unresolved, 0, "{deg}°");
        for gh in g.iter() {
            assert!(!solid.contains(&gh.mirror), "{deg}°: {gh:?}");
            assert!(
                (gh.mirror - gh.position).norm() <= 4.0 * DEPTH,
                "{deg}°: node far from its ghost {gh:?}"
            );
        }
    }
}

#[test]
fn generation_does_not_depend_on_the_orientation() {
    let l = [
        p(0.0, 0.0),
        p(0.2, 0.0),
        p(0.2, 0.07),
        p(0.06, 0.07),
        p(0.06, 0.2),
        p(0.0, 0.2),
    ];
    let ccw = Solid::polygon(&l).unwrap();
    let mut rev = l.to_vec();
    rev.reverse(); // clockwise, starting elsewhere
    let cw = Solid::polygon(&rev).unwrap();
    let mut rot = l.to_vec();
    rot.rotate_left(3); // counter-clockwise from another vertex
    let rot = Solid::polygon(&rot).unwrap();
    let lat = Lattice::new(p(0.0003, -0.0002), DX).unwrap();
    let a = GhostSet::generate_on(&ccw, &lat, DEPTH).unwrap();
    let b = GhostSet::generate_on(&cw, &lat, DEPTH).unwrap();
    let c = GhostSet::generate_on(&rot, &lat, DEPTH).unwrap();
    assert_eq!(a, b);
    assert_eq!(a, c);
    check_mirrors(&ccw, &a, false);
}

#[test]
fn polygon_from_csv_round_trips() {
    let hull = [
        p(-0.2, 0.0),
        p(-0.15, -0.1),
        p(0.15, -0.1),
        p(0.2, 0.0),
        p(0.05, 0.02),
        p(0.0, 0.06),
        p(-0.05, 0.02),
    ];
    let dir = std::env::temp_dir().join(format!("marea-boundary-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("hull.csv");
    let mut text = String::from("x,y\n");
    for v in hull.iter().rev() {
        // clockwise in the file
        text.push_str(&format!("{:?},{:?}\n", v.x, v.y));
    }
    std::fs::write(&file, &text).unwrap();
    let from_file = Solid::polygon_from_csv(&file).unwrap();
    let inline = Solid::polygon(&hull).unwrap();
    let read = marea_boundary::geometry::read_vertices_csv(&file).unwrap();
    let mut back: Vec<_> = read.clone();
    back.reverse();
    assert_eq!(back, hull.to_vec());
    let a = GhostSet::generate(&from_file, DX, DEPTH).unwrap();
    let b = GhostSet::generate(&inline, DX, DEPTH).unwrap();
    assert_eq!(a, b);
    check_mirrors(&inline, &a, false);

    // Bad input: the message names the file, the line and the fix.
    std::fs::write(&file, "x,y\n0,0\n1 0\n0,1\n").unwrap();
    let e = Solid::polygon_from_csv(&file).unwrap_err().to_string();
    assert!(e.contains("hull.csv:3:") && e.contains("`x,y`"), "{e}");
    std::fs::write(&file, "0,0\n2,2\n2,0\n0,1\n").unwrap();
    let e = Solid::polygon_from_csv(&file).unwrap_err().to_string();
    assert!(e.contains("hull.csv") && e.contains("crosses"), "{e}");
    let e = Solid::polygon_from_csv(dir.join("missing.csv"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.csv"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ball_and_union_ghosts() {
    let ball = Solid::ball(p(0.0, 0.0), 0.1).unwrap();
    let g = GhostSet::generate(&ball, DX, DEPTH).unwrap();
    check_mirrors(&ball, &g, true);
    // A tank with a step on its floor: the step's ghosts below the floor are inside the tank
    // wall too; nodes are counted once.
    let tank = Solid::open_top_tank(p(0.0, 0.0), p(0.4, 0.2), 4.0 * DX).unwrap();
    let step = Solid::rectangle(p(0.1, -0.02), p(0.2, 0.05)).unwrap();
    let u = Solid::union([tank, step]).unwrap();
    let g = GhostSet::generate(&u, DX, DEPTH).unwrap();
    check_mirrors(&u, &g, false);
    let mut pos: Vec<(i64, i64)> = g
        .iter()
        .map(|s| {
            (
                (s.position.x / DX).floor() as i64,
                (s.position.y / DX).floor() as i64,
            )
        })
        .collect();
    let n = pos.len();
    pos.sort();
    pos.dedup();
    assert_eq!(pos.len(), n);
}

#[test]
fn bad_parameters_are_refused() {
    let s = Solid::rectangle(p(0.0, 0.0), p(1.0, 1.0)).unwrap();
    assert!(GhostSet::generate(&s, 0.0, 0.1).is_err());
    assert!(GhostSet::generate(&s, 0.1, -1.0).is_err());
    let e = GhostSet::generate(&s, 1e-6, 0.1).unwrap_err().to_string();
    assert!(e.contains("increase Δx"), "{e}");
}

/// The band search skips boxes of nodes far from every outline; it must keep exactly the nodes
/// a node-by-node scan of the bounding box keeps, in the same order, including inside thick
/// tank walls (whose depth is measured to the wetted faces only and jumps across a dry face),
/// overlapping unions, balls and non-convex outlines, on a lattice not anchored at the origin.
#[test]
fn the_band_search_keeps_every_ghost_of_a_full_scan() {
    let tank = Solid::open_top_tank(p(0.0, 0.0), p(1.3, 0.4), 0.23).unwrap();
    let lid = Solid::rectangle(p(-0.23, 0.35), p(1.53, 0.5)).unwrap();
    let solids = [
        Solid::union([tank.clone(), lid]).unwrap(),
        tank,
        Solid::ball(p(0.31, -0.07), 0.173).unwrap(),
        Solid::polygon(&[
            p(0.0, 0.0),
            p(0.8, 0.05),
            p(0.42, 0.17),
            p(0.9, 0.6),
            p(-0.1, 0.33),
        ])
        .unwrap(),
        Solid::union([
            Solid::ball(p(0.2, 0.2), 0.1).unwrap(),
            Solid::rectangle(p(0.15, 0.0), p(0.6, 0.22)).unwrap(),
        ])
        .unwrap(),
    ];
    let lattice = Lattice::new(p(-0.0037, 0.0113), DX).unwrap();
    for solid in &solids {
        let g = GhostSet::generate_on(solid, &lattice, DEPTH).unwrap();
        let (lo, hi) = solid.bounds();
        let range = |lo: f64, hi: f64, o: f64| {
            (
                ((lo - o) / DX - 0.5).floor() as i64 - 1,
                ((hi - o) / DX - 0.5).ceil() as i64 + 1,
            )
        };
        let (i0, i1) = range(lo.x, hi.x, lattice.origin.x);
        let (j0, j1) = range(lo.y, hi.y, lattice.origin.y);
        let mut full = Vec::new();
        for j in j0..=j1 {
            for i in i0..=i1 {
                let r = lattice.node(i, j);
                let d = -solid.signed_distance(&r);
                if d > 0.0 && d <= DEPTH {
                    full.push(r);
                }
            }
        }
        let bound = GhostSet::count_bound(solid, DEPTH, DX);
        assert!(g.len() as f64 <= bound, "{} ghosts, bound {bound}", g.len());
        let kept: Vec<Point2<f64>> = g.iter().map(|s| s.position).collect();
        assert!(!full.is_empty());
        assert_eq!(kept, full, "{solid:?}");
    }
}

/// Faces the fluid cannot reach: a lid laid over a tank's walls (one union, walls and lid a
/// support thick, Δx = 0.1 m). Near the lid/wall junction (0, 1) the nearest boundary point of
/// some ghosts is the lid's underside outside the tank, so without a reach they are mirrored
/// outside (where no fluid ever is); with the tank's interior as the reachable space they are
/// point-reflected through the junction, as at the tank's own bottom corner, and no ghost is
/// mirrored into unreachable space.
#[test]
fn ghosts_are_mirrored_only_through_reachable_faces() {
    let dx = 0.1;
    let depth = 0.399;
    let tank = Solid::open_top_tank(p(0.0, 0.0), p(2.0, 1.5), 0.4).unwrap();
    let lid = Solid::rectangle(p(-0.6, 1.0), p(2.6, 1.6)).unwrap();
    let closed = Solid::union([tank, lid]).unwrap();
    let lattice = Lattice::new(p(0.0, 0.0), dx).unwrap();
    let inside = |q: &Point2<f64>| q.x > 0.0 && q.x < 2.0 && q.y > 0.0 && q.y < 1.0;
    let plain = GhostSet::generate_on(&closed, &lattice, depth).unwrap();
    let reach = GhostSet::generate_reaching(&closed, &lattice, depth, Some(&inside)).unwrap();
    let at = |g: &GhostSet, x: f64, y: f64| {
        g.iter()
            .find(|s| (s.position - p(x, y)).norm() < 1e-9)
            .unwrap_or_else(|| panic!("no ghost at ({x}, {y})"))
    };
    let before = at(&plain, -0.35, 1.05);
    assert!(!inside(&before.mirror), "{before:?}");
    let after = at(&reach, -0.35, 1.05);
    assert!((after.mirror - p(0.35, 0.95)).norm() < 1e-9, "{after:?}");
    assert_eq!(after.rule, MirrorRule::Vertex);
    assert!((after.boundary - p(0.0, 1.0)).norm() < 1e-9, "{after:?}");
    // The lid's deepest row (0.35 m above its underside) is nearer its top face.
    assert!(!inside(&at(&plain, 0.55, 1.35).mirror));
    assert!((at(&reach, 0.55, 1.35).mirror - p(0.55, 0.65)).norm() < 1e-9);
    // A ghost keeps a dry mirror only when no wet boundary point (the tank's inside, the
    // rectangle [0, 2] × [0, 1]) lies within the ghost depth.
    for s in reach.iter() {
        assert!(s.depth <= depth + 1e-12, "{s:?}");
        if !inside(&s.mirror) {
            let q = p(s.position.x.clamp(0.0, 2.0), s.position.y.clamp(0.0, 1.0));
            assert!(
                (q - s.position).norm() > depth,
                "mirrored into unreachable space: {s:?}"
            );
        }
    }
    // The ghosts of the junction mirror as the tank's bottom corner does, flipped in y.
    let bottom = at(&reach, -0.25, -0.15);
    let top = at(&reach, -0.25, 1.15);
    assert!((bottom.mirror.x - top.mirror.x).abs() < 1e-9);
    assert!((bottom.mirror.y - (1.0 - top.mirror.y)).abs() < 1e-9);
}

/// A face at 45° to the lattice passes through a row of nodes. Whether `contains` counts such
/// a node depends on round-off; `holds_node` counts it, and the ghost generator makes it a
/// ghost of depth 0, its own interpolation node, so that the fluid filler (which leaves out
/// the nodes `holds_node` claims) and the ghosts tile the lattice without a hole or a fluid
/// particle on the wall. Before, on the two faces of one tank, one row of such nodes became
/// fluid particles on the face and the other a hole in the lattice (measured: 1.1 m/s in a
/// tank at rest, tests/walls.rs).
#[test]
fn nodes_on_a_face_are_ghosts_of_depth_zero() {
    // The triangle under the line x − y = 0.5: the nodes ((i + 1/2) Δx, (j + 1/2) Δx) of a
    // lattice at the origin lie on it for i − j = 50.
    let solid = Solid::polygon(&[p(0.5, 0.0), p(1.0, 0.0), p(1.0, 0.5)]).unwrap();
    let lattice = Lattice::new(p(0.0, 0.0), DX).unwrap();
    let g = GhostSet::generate_on(&solid, &lattice, DEPTH).unwrap();
    let mut on_face = 0;
    for j in 0..50 {
        let i = j + 50;
        let r = lattice.node(i, j);
        assert!(solid.holds_node(&r, DX), "{r:?}");
        let k = g
            .iter()
            .position(|s| (s.position - r).norm() < 1e-12)
            .unwrap_or_else(|| panic!("the node {r:?} on the face is no ghost"));
        let s = g.get(k);
        assert!(
            s.depth < 1e-9 * DX && (s.mirror - r).norm() < 1e-9 * DX,
            "{s:?}"
        );
        on_face += 1;
    }
    assert_eq!(on_face, 50);
    // The next nodes on the fluid side are not the solid's.
    for j in 0..50 {
        assert!(!solid.holds_node(&lattice.node(j + 49, j), DX));
    }
}
