//! The solids of a scene as the fluid stepper sees them: [`Walls`] implements
//! [`marea_fluid::GhostBoundary`] (SPEC §4–5; thesis §4.3).
//!
//! Each solid keeps its ghosts in its own frame ([`GhostSet`]), Γ_s* of each node
//! ([`ghost_presence`]), its wall condition and its [`Motion`]. At every Runge–Kutta stage the
//! fluid asks for the ghosts' placement (moving solids) and fields; [`Walls`] interpolates the
//! fluid at each mirror node (first-order MLS, Shepard fallback) over the node→fluid list the
//! fluid built for the step — one gather pass over the ghosts, no neighbour search — and applies
//! the mirror rules ([`ghost_state`]).
//!
//! Periodic directions: a solid crossing a periodic interval (the walls of a periodic channel)
//! must extend at least one kernel support beyond it on both sides, so that the ghosts near the
//! interval's ends see the wall, not its ends; only the ghosts inside the interval are kept
//! (their images do the rest).

use marea_fluid::{
    Contact, FluidConfig, GhostBoundary, GhostParticle, KernelKind, Periodicity, StageView,
};
use marea_kernels::{Kernel, with_kernel};
use nalgebra::{Isometry2, Point2, Vector2};
use rayon::prelude::*;

use crate::BoundaryError;
use crate::fields::{
    MirrorParams, WallMotion, ghost_presence, ghost_state, presence_at, presence_in,
};
use crate::geometry::Solid;
use crate::ghosts::{GhostSet, Lattice};
use crate::interpolation::MlsAccumulator;
use crate::mirror::SlipCondition;
use crate::motion::{Kinematics, Motion};

/// One solid of a scene.
#[derive(Clone, Debug)]
pub struct WallSolid {
    /// Name (for outputs).
    pub name: String,
    /// Geometry in the solid's frame (= fluid frame at t = 0).
    pub solid: Solid,
    /// Ghosts in the solid's frame (only those inside the periodic intervals).
    pub ghosts: GhostSet,
    /// Γ_s* of each ghost's node.
    pub gamma_solid: Vec<f64>,
    /// Wall condition of the viscous mirror.
    pub slip: SlipCondition,
    /// The ghost velocity of the continuity equation for this solid (see
    /// [`crate::DivergenceMirror`]).
    pub divergence: crate::DivergenceMirror,
    /// Motion.
    pub motion: Motion,
    /// Reference point of the torque, in the solid's frame (m).
    pub reference: Point2<f64>,
    /// Largest distance of a ghost from the motion's centre (m), for the speed bound.
    radius: f64,
}

/// The solids of a scene and the constants of their ghost fields.
#[derive(Clone, Debug)]
pub struct Walls {
    solids: Vec<WallSolid>,
    /// Solid of each ghost (all solids, concatenated).
    owner: Vec<u32>,
    /// First ghost index of each solid, and the total at the end.
    start: Vec<usize>,
    kernel: KernelKind,
    h: f64,
    dx: f64,
    periodic: Periodicity,
    params: MirrorParams,
    /// Wall contact on (see [`Walls::set_contact`]).
    contact: bool,
    /// Placement, kinematics and centre of each solid at the time being evaluated (scratch).
    states: Vec<(Isometry2<f64>, Kinematics, Point2<f64>)>,
    /// The positions (x, y) of the ghosts of every solid added by [`Walls::add_reaching`]
    /// with a reach (the solids that do not move), before the periodic filter, one per
    /// lattice node: the sources of their shared Γ_s*.
    still: [Vec<f64>; 2],
    /// The lattice nodes (i, j) of `still`.
    still_nodes: std::collections::HashSet<(i64, i64)>,
    /// The indices of the solids in `still`.
    still_solids: Vec<usize>,
    /// Where a moving solid meets another, at the last placement ([`Walls::meet`]).
    meetings: Meetings,
}

/// The ghosts of solids that meet while one of them moves (a flap hinged at a floor, a paddle
/// beside it), at the last placement: the set-up's rules see each solid alone when it moves
/// (module [`crate::ghosts`], "Faces the fluid cannot reach" is for still solids).
#[derive(Clone, Debug, Default)]
struct Meetings {
    /// Per ghost: inside another solid that keeps its own ghosts there (a still one, or a
    /// moving one added earlier), so inactive: that solid's ghosts fill the space once.
    covered: Vec<bool>,
    /// Per ghost: the node, mirror centre, normal and Γ_s* that replace the set-up's where
    /// the node lies within a kernel support of another solid (`None`: the set-up's).
    node: Vec<Option<Meeting>>,
    /// Whether some node was moved by images at the last placement.
    imaged: bool,
    /// Placements since the last full scan, and its time (s).
    age: usize,
    scanned_at: f64,
    /// Buffers of [`Walls::meet`], kept between placements.
    scratch: MeetScratch,
}

/// A met ghost's node, mirror centre, normal and whether images moved the node.
type Met = (Point2<f64>, Point2<f64>, Vector2<f64>, bool);

/// The working arrays of [`Walls::meet`].
#[derive(Clone, Debug, Default)]
struct MeetScratch {
    frames: Vec<Isometry2<f64>>,
    moving: Vec<bool>,
    boxes: Vec<(Point2<f64>, Point2<f64>)>,
    flag: Vec<bool>,
    /// The ghosts whose position or node was within two kernel supports of another solid at
    /// the last full scan: the only ones the placements until the next scan examine.
    candidates: Vec<usize>,
    /// Per candidate: covered, and where met, [`Met`].
    results: Vec<(bool, Option<Met>)>,
    met: Vec<usize>,
    sx: Vec<f64>,
    sy: Vec<f64>,
    gamma: Vec<f64>,
    grid: crate::search::PointGrid,
}

/// Placements between two full scans of [`Walls::meet`]. A solid moves by less than
/// CFL·h·|u|/c0 per stage, a small part of a kernel support, so a ghost farther than two
/// supports from another solid at a scan cannot come within one before the next.
const MEET_SCAN_EVERY: usize = 8;

/// One ghost's mirror data where solids meet, in the fluid frame.
#[derive(Clone, Copy, Debug)]
struct Meeting {
    /// Offset r_s − r* (m).
    offset: Vector2<f64>,
    /// Mirror centre p_B (m).
    boundary: Point2<f64>,
    /// Unit normal into the fluid.
    normal: Vector2<f64>,
    /// Γ_s* over the ghosts of every solid.
    gamma: f64,
}

impl Walls {
    /// No solid yet, with the constants of `fluid` (kernel, h, Δx, ρ0, c0, g, periodicity).
    pub fn new(fluid: &FluidConfig) -> Self {
        Self {
            solids: Vec::new(),
            owner: Vec::new(),
            start: vec![0],
            kernel: fluid.kernel,
            h: fluid.h,
            dx: fluid.dx,
            periodic: fluid.periodic,
            params: MirrorParams::new(fluid.rho0, fluid.c0, fluid.gravity, SlipCondition::NoSlip),
            contact: false,
            states: Vec::new(),
            still: [Vec::new(), Vec::new()],
            still_nodes: Default::default(),
            still_solids: Vec::new(),
            meetings: Meetings::default(),
        }
    }

    /// Whether solids can meet while moving: two or more solids, one of them moving.
    fn may_meet(&self) -> bool {
        self.solids.len() > 1 && self.solids.iter().any(|s| s.motion.moves_geometry())
    }

    /// Where a moving solid meets another at time `t` (the ghosts placed at `t` by
    /// [`GhostBoundary::place`]; `node_x`, `node_y` its nodes, rewritten where moved). For
    /// each pair of solids of which one moves (pairs of still solids are settled at set-up):
    /// - a ghost inside the other solid is *covered* (inactive) when that solid is still or
    ///   was added earlier: the space both hold is filled once, by the other's ghosts;
    /// - a node inside another solid (a flap's face mirror near its hinge lands in the floor)
    ///   is moved by the method of images: reflected through that solid's nearest boundary
    ///   point, and on, until it is outside every solid (as [`GhostSet::generate_reaching`]
    ///   does within one solid); the ghost is then mirrored through the midpoint of r_s and
    ///   r* (n from r_s to r*, exact for a hydrostatic field). With no image outside after
    ///   six reflections the ghost is covered;
    /// - a node within a kernel support of another solid takes Γ_s* over the (uncovered)
    ///   ghosts of every solid, so that at a hinge both walls count as solid.
    ///
    /// Reflection through a surface is continuous in the node's position, so moved nodes
    /// move continuously with the solids.
    fn meet(&mut self, t: f64, node_x: &mut [f64], node_y: &mut [f64]) {
        const MAX_IMAGES: usize = 6;
        let n = self.owner.len();
        let support = self.kernel.support_over_h() * self.h;
        let tol = crate::NODE_TOLERANCE * self.dx;
        // The buffers are kept between placements: nothing is allocated once they have grown.
        let mut w = std::mem::take(&mut self.meetings.scratch);
        w.frames.clear();
        w.frames
            .extend(self.solids.iter().map(|s| s.motion.state(t).0));
        w.moving.clear();
        w.moving
            .extend(self.solids.iter().map(|s| s.motion.moves_geometry()));
        // World bounding boxes, grown by a support.
        w.boxes.clear();
        w.boxes
            .extend(self.solids.iter().zip(&w.frames).map(|(s, f)| {
                let (lo, hi) = s.solid.bounds();
                let corners = [
                    Point2::new(lo.x, lo.y),
                    Point2::new(hi.x, lo.y),
                    Point2::new(lo.x, hi.y),
                    Point2::new(hi.x, hi.y),
                ]
                .map(|c| f * c);
                let mut a = Point2::new(f64::INFINITY, f64::INFINITY);
                let mut b = Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY);
                for c in corners {
                    a = a.inf(&c);
                    b = b.sup(&c);
                }
                (a.map(|v| v - support), b.map(|v| v + support))
            }));
        let (frames, moving, boxes) = (&w.frames, &w.moving, &w.boxes);
        let in_box = |a: usize, r: &Point2<f64>| {
            let (lo, hi) = &boxes[a];
            r.x >= lo.x && r.x <= hi.x && r.y >= lo.y && r.y <= hi.y
        };
        let solids = &self.solids;
        let local = |a: usize, r: &Point2<f64>| frames[a].inverse_transform_point(r);
        // Strictly inside solid a (by more than the node tolerance).
        let inside = |a: usize, r: &Point2<f64>| {
            in_box(a, r) && {
                let q = local(a, r);
                solids[a].solid.contains(&q) && solids[a].solid.signed_distance(&q) < -tol
            }
        };
        // Ghost kg's solid, its position and its set-up node, in the fluid frame.
        let world = |kg: usize| {
            let b = self.owner[kg] as usize;
            let gh = &solids[b].ghosts;
            let l = kg - self.start[b];
            let f = &frames[b];
            (
                b,
                f * Point2::new(gh.x[l], gh.y[l]),
                f * Point2::new(gh.mirror_x[l], gh.mirror_y[l]),
            )
        };
        let m = &self.meetings;
        let rescan =
            m.age == 0 || m.age >= MEET_SCAN_EVERY || t < m.scanned_at || m.covered.len() != n;
        if rescan {
            w.flag.resize(n, false);
            w.flag.par_iter_mut().enumerate().for_each(|(kg, f)| {
                let (b, p, q) = world(kg);
                *f = (0..solids.len()).any(|a| {
                    a != b
                        && (moving[a] || moving[b])
                        && [p, q].iter().any(|r| {
                            in_box(a, r)
                                && solids[a].solid.outline_distance_bound(&local(a, r))
                                    <= 2.0 * support
                        })
                });
            });
            w.candidates.clear();
            w.candidates.extend((0..n).filter(|&kg| w.flag[kg]));
        }
        w.results.clear();
        w.results.resize(w.candidates.len(), (false, None));
        w.results
            .par_iter_mut()
            .zip(w.candidates.par_iter())
            .for_each(|(out, &kg)| {
                let (b, p, q0) = world(kg);
                let pairs = |a: usize| a != b && (moving[a] || moving[b]);
                let covered = (0..solids.len()).any(|a| {
                    pairs(a)
                        && (!moving[a] || a < b)
                        && in_box(a, &p)
                        && solids[a].solid.holds_node(&local(a, &p), self.dx)
                });
                *out = (covered, None);
                if covered {
                    return;
                }
                let mut q = q0;
                let mut imaged = false;
                for _ in 0..=MAX_IMAGES {
                    let hit = (0..solids.len())
                        .find(|&a| (pairs(a) || (imaged && a == b)) && inside(a, &q));
                    let Some(a) = hit else { break };
                    if imaged && (q - p).norm() > 4.0 * support {
                        break;
                    }
                    let bp = solids[a].solid.closest_boundary_point(&local(a, &q));
                    q = Point2::from(2.0 * (frames[a] * bp.point).coords - q.coords);
                    imaged = true;
                }
                if imaged && (0..solids.len()).any(|a| inside(a, &q)) {
                    out.0 = true;
                    return;
                }
                let near = imaged
                    || (0..solids.len()).any(|a| {
                        pairs(a)
                            && in_box(a, &q)
                            && solids[a].solid.signed_distance(&local(a, &q)) < support
                    });
                if near {
                    out.1 = Some(if imaged {
                        (q, p + 0.5 * (q - p), (q - p).normalize(), true)
                    } else {
                        let (gh, l, f) = (&solids[b].ghosts, kg - self.start[b], &frames[b]);
                        let pb = f * Point2::new(gh.boundary_x[l], gh.boundary_y[l]);
                        let nn = f.rotation * Vector2::new(gh.normal_x[l], gh.normal_y[l]);
                        (q, pb, nn, false)
                    });
                }
            });
        let mut m = std::mem::take(&mut self.meetings.covered);
        m.clear();
        m.resize(n, false);
        for (&kg, r) in w.candidates.iter().zip(&w.results) {
            m[kg] = r.0;
        }
        // Γ_s* of the met nodes over the uncovered ghosts of every solid near them.
        w.met.clear();
        w.met
            .extend((0..w.candidates.len()).filter(|&i| w.results[i].1.is_some()));
        let (mut lo, mut hi) = (
            Point2::new(f64::INFINITY, f64::INFINITY),
            Point2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        for &i in &w.met {
            let q = w.results[i].1.map_or(Point2::origin(), |r| r.0);
            lo = lo.inf(&q);
            hi = hi.sup(&q);
        }
        let (lo, hi) = (lo.map(|v| v - support), hi.map(|v| v + support));
        w.sx.clear();
        w.sy.clear();
        for (kg, &c) in m.iter().enumerate() {
            if !c {
                let (_, p, _) = world(kg);
                if p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y {
                    w.sx.push(p.x);
                    w.sy.push(p.y);
                }
            }
        }
        w.gamma.clear();
        w.gamma.resize(w.met.len(), 0.0);
        if !w.met.is_empty() {
            w.grid.build(&w.sx, &w.sy, support);
            let vol = self.dx * self.dx;
            let (grid, results, met) = (&w.grid, &w.results, &w.met);
            with_kernel!(self.kernel, self.h, |k| w
                .gamma
                .par_iter_mut()
                .zip(met.par_iter())
                .for_each(|(g, &i)| {
                    let q = results[i].1.map_or(Point2::origin(), |r| r.0);
                    *g = presence_in(grid, vol, q.x, q.y, k);
                }));
        }
        let mt = &mut self.meetings;
        mt.covered = m;
        mt.node.clear();
        mt.node.resize(n, None);
        mt.imaged = false;
        if rescan {
            mt.age = 0;
            mt.scanned_at = t;
        }
        mt.age += 1;
        for (k, &i) in w.met.iter().enumerate() {
            let Some((q, boundary, normal, imaged)) = w.results[i].1 else {
                continue;
            };
            let kg = w.candidates[i];
            let (_, p, _) = world(kg);
            mt.node[kg] = Some(Meeting {
                offset: p - q,
                boundary,
                normal,
                gamma: w.gamma[k],
            });
            if imaged {
                mt.imaged = true;
                node_x[kg] = Periodicity::wrap(self.periodic.x, q.x);
                node_y[kg] = Periodicity::wrap(self.periodic.y, q.y);
            }
        }
        self.meetings.scratch = w;
    }

    /// Fills `self.states` with each solid's placement and kinematics at time `t`.
    fn states_at(&mut self, t: f64) {
        self.states.clear();
        self.states
            .extend(self.solids.iter().map(|s| s.motion.state(t)));
    }

    /// Turns the wall contact on or off (default off; an option beyond the thesis). After
    /// each step, a fluid particle whose centre is inside a solid is put back on the solid's
    /// surface (its closest boundary point, plus 10⁻³ Δx along the normal into the fluid) and
    /// its velocity into the solid relative to the wall, (u − u_B)·n < 0, is removed. The
    /// momentum removed is given to the solid as an impulse (in its load, averaged over the
    /// step), so fluid + solid momentum stays conserved; the kinetic energy of that normal
    /// motion is dissipated (an inelastic contact).
    ///
    /// The ghost treatment alone does not keep thin sheets out of walls: particles at a
    /// free surface touching a wall have p ≤ 0, so the pair pressure p_i + p_s gives the wall
    /// no repulsion (measured: the run-up sheet of the dam break against a wall leaks into it
    /// after the impact and the run stops at t √(g/H) ≈ 3).
    pub fn set_contact(&mut self, on: bool) {
        self.contact = on;
    }

    /// The conditioning threshold of the mirror nodes' MLS fits, for every solid
    /// ([`crate::InterpolationParams::min_det_ratio`]; default 10⁻³).
    pub fn set_fit_min_det(&mut self, min_det_ratio: f64) {
        self.params.interpolation.min_det_ratio = min_det_ratio;
    }

    /// Whether the mirror nodes' MLS fits are bounded by their neighbours' values (the
    /// range widened by [`crate::interpolation::BOUND_MARGIN`] of it on each side), for
    /// every solid ([`crate::InterpolationParams::bounded`]; default `false`).
    pub fn set_fit_bounded(&mut self, bounded: bool) {
        self.params.interpolation.bounded = bounded;
    }

    /// The ghost velocity of the continuity equation for every solid, those already added
    /// and those added later (default [`crate::DivergenceMirror::Mirror`], SPEC §4).
    pub fn set_divergence_mirror(&mut self, d: crate::DivergenceMirror) {
        self.params.divergence = d;
        for s in &mut self.solids {
            s.divergence = d;
        }
    }

    /// The ghost velocity of the continuity equation for solid `b` only.
    ///
    /// # Panics
    /// If there is no solid `b`.
    pub fn set_solid_divergence(&mut self, b: usize, d: crate::DivergenceMirror) {
        self.solids[b].divergence = d;
    }

    /// Adds a solid: generates its ghosts on the lattice anchored at `lattice_origin` (the
    /// fluid filler's corner, so that the ghost lattice continues the fluid one) down to one
    /// kernel support, keeps those inside the periodic intervals and computes Γ_s*. Returns
    /// the solid's index.
    pub fn add(
        &mut self,
        name: &str,
        solid: Solid,
        slip: SlipCondition,
        motion: Motion,
        reference: Point2<f64>,
        lattice_origin: Point2<f64>,
    ) -> Result<usize, BoundaryError> {
        self.add_reaching(name, solid, slip, motion, reference, lattice_origin, None)
    }

    /// As [`Walls::add`], for a solid that does not move, with `reachable(q)` telling whether
    /// the fluid can ever be at q (fluid frame): ghosts whose nearest boundary point faces
    /// unreachable space are mirrored through the nearest wet one
    /// ([`GhostSet::generate_reaching`]).
    #[allow(clippy::too_many_arguments)]
    pub fn add_reaching(
        &mut self,
        name: &str,
        solid: Solid,
        slip: SlipCondition,
        motion: Motion,
        reference: Point2<f64>,
        lattice_origin: Point2<f64>,
        reachable: Option<crate::ghosts::Reachable<'_>>,
    ) -> Result<usize, BoundaryError> {
        let depth = self.kernel.support_over_h() * self.h;
        let lattice = Lattice::new(lattice_origin, self.dx)?;
        let mut full = GhostSet::generate_reaching(&solid, &lattice, depth, reachable)?;
        let still = reachable.is_some();
        if still {
            // Solids that meet (a lid laid over a tank's walls, a floor under two walls) share
            // the nodes they both cover: the first solid keeps its ghost there, and Γ_s* counts
            // the ghosts of all of them (a corner's node sees both walls as solid).
            let key = |x: f64, y: f64| {
                (
                    ((x - lattice_origin.x) / self.dx - 0.5).round() as i64,
                    ((y - lattice_origin.y) / self.dx - 0.5).round() as i64,
                )
            };
            let fresh: Vec<usize> = (0..full.len())
                .filter(|&k| !self.still_nodes.contains(&key(full.x[k], full.y[k])))
                .collect();
            if fresh.len() < full.len() {
                full = full.subset(&fresh);
            }
            for k in 0..full.len() {
                self.still_nodes.insert(key(full.x[k], full.y[k]));
            }
            self.still[0].extend_from_slice(&full.x);
            self.still[1].extend_from_slice(&full.y);
        }
        let gamma_full = if still {
            self.still_presence(&full.mirror_x, &full.mirror_y)
        } else {
            with_kernel!(self.kernel, self.h, |k| ghost_presence(&full, k))
        };
        let inside = |r: Option<(f64, f64)>, v: f64| r.is_none_or(|(l, h)| (l..h).contains(&v));
        let keep: Vec<usize> = (0..full.len())
            .filter(|&k| inside(self.periodic.x, full.x[k]) && inside(self.periodic.y, full.y[k]))
            .collect();
        let mut ghosts = GhostSet {
            lattice: full.lattice,
            max_depth: full.max_depth,
            ..Default::default()
        };
        macro_rules! take {
            ($($f:ident),*) => { $( ghosts.$f = keep.iter().map(|&k| full.$f[k]).collect(); )* };
        }
        take!(
            x, y, mirror_x, mirror_y, boundary_x, boundary_y, normal_x, normal_y, depth, rule
        );
        let gamma_solid = keep.iter().map(|&k| gamma_full[k]).collect();
        let centre = motion.centre();
        let radius = (0..ghosts.len())
            .map(|k| {
                (Point2::new(ghosts.mirror_x[k], ghosts.mirror_y[k]) - centre)
                    .norm()
                    .max((Point2::new(ghosts.x[k], ghosts.y[k]) - centre).norm())
            })
            .fold(0.0, f64::max);
        let b = self.solids.len();
        if still {
            // The earlier still solids now see this one's ghosts too.
            for &e in &self.still_solids {
                let g = &self.solids[e].ghosts;
                self.solids[e].gamma_solid = self.still_presence(&g.mirror_x, &g.mirror_y);
            }
            self.still_solids.push(b);
        }
        self.owner
            .extend(std::iter::repeat_n(b as u32, ghosts.len()));
        self.start.push(self.start[b] + ghosts.len());
        self.solids.push(WallSolid {
            name: name.to_string(),
            solid,
            ghosts,
            gamma_solid,
            slip,
            divergence: self.params.divergence,
            motion,
            reference,
            radius,
        });
        Ok(b)
    }

    /// Γ_s* at the nodes (`x`, `y`) over the ghosts of every still solid added so far.
    fn still_presence(&self, x: &[f64], y: &[f64]) -> Vec<f64> {
        let sources = [&self.still[0][..], &self.still[1][..]];
        with_kernel!(self.kernel, self.h, |k| presence_at(
            sources,
            self.dx * self.dx,
            x,
            y,
            k
        ))
    }

    /// The solids.
    pub fn solids(&self) -> &[WallSolid] {
        &self.solids
    }

    /// Range of ghost indices of solid `b`.
    pub fn ghost_range(&self, b: usize) -> std::ops::Range<usize> {
        self.start[b]..self.start[b + 1]
    }

    /// Which solid (if any) contains the point `(x, y)` (fluid frame, m) at time `t`.
    pub fn solid_containing(&self, t: f64, x: f64, y: f64) -> Option<usize> {
        let frames = self.frames_at(t);
        self.containing(&frames, Point2::new(x, y))
    }

    fn frames_at(&self, t: f64) -> Vec<Isometry2<f64>> {
        self.solids.iter().map(|s| s.motion.state(t).0).collect()
    }

    /// The first solid containing `p` (fluid frame), with the solids placed by `frames`; a
    /// bounding-box test first.
    fn containing(&self, frames: &[Isometry2<f64>], p: Point2<f64>) -> Option<usize> {
        self.solids.iter().zip(frames).position(|(s, f)| {
            let q = f.inverse_transform_point(&p);
            let (lo, hi) = s.solid.bounds();
            q.x > lo.x && q.x < hi.x && q.y > lo.y && q.y < hi.y && s.solid.contains(&q)
        })
    }

    /// The particle spacing Δx of the ghost lattices (m).
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// Sets the pose of driven solid `b` ([`Motion::Driven`]): its ghosts are placed there by
    /// the next [`GhostBoundary::place`], whatever the time asked.
    pub fn drive(&mut self, b: usize, pose: Kinematics) -> Result<(), BoundaryError> {
        let s = &mut self.solids[b];
        match &mut s.motion {
            Motion::Driven { pose: p, .. } => {
                *p = pose;
                Ok(())
            }
            _ => Err(BoundaryError::NotDriven {
                solid: s.name.clone(),
            }),
        }
    }

    /// The placement body frame → fluid frame of solid `b` at time `t`.
    pub fn frame_at(&self, b: usize, t: f64) -> Isometry2<f64> {
        self.solids[b].motion.state(t).0
    }

    /// Boundary points of solid `b` in its own frame (the fluid frame at t = 0): the distinct
    /// closest-boundary points of its ghosts, about one per Δx of wetted surface; the sample
    /// a body's contact uses (see the runner's coupling).
    pub fn surface_samples(&self, b: usize) -> Vec<Point2<f64>> {
        let g = &self.solids[b].ghosts;
        let mut out: Vec<Point2<f64>> = Vec::new();
        let tol2 = (0.25 * self.dx).powi(2);
        for k in 0..g.x.len() {
            let p = Point2::new(g.boundary_x[k], g.boundary_y[k]);
            if !out.iter().any(|q| (q - p).norm_squared() < tol2) {
                out.push(p);
            }
        }
        out
    }

    /// If the fluid-frame point `p` is closer than `gap` (m) to solid `b` placed by `frame`, or
    /// inside it: the overlap `gap − d` (m, > 0; d the signed distance, negative inside), the
    /// closest surface point and the outward normal there (fluid frame).
    pub fn proximity(
        &self,
        b: usize,
        frame: &Isometry2<f64>,
        p: Point2<f64>,
        gap: f64,
    ) -> Option<(f64, Point2<f64>, Vector2<f64>)> {
        let s = &self.solids[b];
        let q = frame.inverse_transform_point(&p);
        let (lo, hi) = s.solid.bounds();
        if q.x < lo.x - gap || q.x > hi.x + gap || q.y < lo.y - gap || q.y > hi.y + gap {
            return None;
        }
        let bp = s.solid.closest_boundary_point(&q);
        let overlap = gap - bp.signed_distance;
        (overlap > 0.0).then(|| (overlap, frame * bp.point, frame.rotation * bp.normal))
    }

    /// Number of points `(x[i], y[i])` (fluid particles) inside any solid at time `t` (a
    /// particle that crossed a wall: must stay 0).
    pub fn count_inside(&self, t: f64, x: &[f64], y: &[f64]) -> usize {
        let frames = self.frames_at(t);
        (0..x.len())
            .into_par_iter()
            .filter(|&i| self.containing(&frames, Point2::new(x[i], y[i])).is_some())
            .count()
    }

    /// The first point `(x[i], y[i])` (in index order) inside a solid at time `t`, as
    /// `(i, solid)`.
    pub fn first_inside(&self, t: f64, x: &[f64], y: &[f64]) -> Option<(usize, usize)> {
        let frames = self.frames_at(t);
        (0..x.len()).into_par_iter().find_map_first(|i| {
            self.containing(&frames, Point2::new(x[i], y[i]))
                .map(|b| (i, b))
        })
    }

    /// The reference point of solid `b` at time `t`, fluid frame (m).
    pub fn reference_at(&self, b: usize, t: f64) -> Point2<f64> {
        let s = &self.solids[b];
        let (frame, _, _) = s.motion.state(t);
        frame * s.reference
    }

    /// [`GhostBoundary::fields`] with the open sections' buffer particles of this stage
    /// (indexed, [`crate::OpenBoundaries::index`]) counted as fluid at the mirror nodes: a
    /// solid under or beside a buffer has nodes there, which would otherwise see no fluid.
    pub fn fields_seeing(
        &mut self,
        view: &StageView<'_>,
        ghosts: &mut [GhostParticle],
        open: Option<&crate::OpenBoundaries>,
    ) {
        self.states_at(view.time);
        with_kernel!(self.kernel, self.h, |k| self
            .fields_with(k, view, ghosts, open))
    }

    /// Fills the ghosts' fields; `self.states` must hold the solids' states at `view.time`.
    fn fields_with<K: Kernel>(
        &self,
        k: &K,
        view: &StageView<'_>,
        out: &mut [GhostParticle],
        open: Option<&crate::OpenBoundaries>,
    ) {
        let t = view.time;
        let states = &self.states;
        let (rho0, c02) = (self.params.rho0, self.params.c0 * self.params.c0);
        let vol = self.dx * self.dx;
        out.par_iter_mut().enumerate().for_each(|(kg, g)| {
            let b = self.owner[kg] as usize;
            let s = &self.solids[b];
            let l = kg - self.start[b];
            let gh = &s.ghosts;
            let (frame, kin, centre) = &states[b];
            let met = self.meetings.node.get(kg).copied().flatten();
            let pb = met.map_or_else(
                || frame * Point2::new(gh.boundary_x[l], gh.boundary_y[l]),
                |m| m.boundary,
            );
            let (ub, ab) = s.motion.surface_motion(t, kin, *centre, pb);
            let inactive = |g: &mut GhostParticle| {
                g.rho = rho0;
                g.vol = 0.0;
                g.u = ub.x;
                g.v = ub.y;
                g.u_visc = ub.x;
                g.v_visc = ub.y;
                g.gx = 0.0;
                g.gy = 0.0;
            };
            if self.meetings.covered.get(kg) == Some(&true) {
                inactive(g);
                return;
            }
            let [nx, ny] = view.node(kg);
            let buffers = open.filter(|o| o.near_buffers(nx, ny, k.support()));
            if !view.has_fluid_near_node(kg) && buffers.is_none() {
                inactive(g);
                return;
            }
            let mut acc = MlsAccumulator::<K, 4>::new(k, nx, ny)
                .tracking_range(self.params.interpolation.bounded);
            view.for_each_near_node(kg, |pj, dx, dy| {
                acc.add_offset(dx, dy, pj.vol, &[c02 * (pj.rho - rho0), pj.u, pj.v, 0.0]);
            });
            if let Some(o) = buffers {
                o.for_each_near(nx, ny, k.support(), |dx, dy, vol, [p, u, v]| {
                    acc.add_offset(dx, dy, vol, &[p, u, v, 0.0]);
                });
            }
            let (offset, normal, gamma_solid) = match met {
                Some(m) => (m.offset, m.normal, m.gamma),
                None => (
                    frame.rotation
                        * Vector2::new(gh.x[l] - gh.mirror_x[l], gh.y[l] - gh.mirror_y[l]),
                    frame.rotation * Vector2::new(gh.normal_x[l], gh.normal_y[l]),
                    s.gamma_solid[l],
                ),
            };
            let params = MirrorParams {
                slip: s.slip,
                divergence: s.divergence,
                ..self.params
            };
            let st = ghost_state(
                &acc,
                offset,
                normal,
                gamma_solid,
                WallMotion {
                    velocity: ub,
                    acceleration: ab,
                },
                &params,
            );
            if !st.active() {
                inactive(g);
                return;
            }
            g.rho = st.rho;
            g.vol = vol;
            g.u = st.u_div.x;
            g.v = st.u_div.y;
            g.u_visc = st.u_visc.x;
            g.v_visc = st.u_visc.y;
            g.gx = st.grad_p.x / c02;
            g.gy = st.grad_p.y / c02;
        });
    }
}

impl GhostBoundary for Walls {
    fn ghost_count(&self) -> usize {
        self.owner.len()
    }

    fn solid_count(&self) -> usize {
        self.solids.len()
    }

    fn moving(&self) -> bool {
        self.solids.iter().any(|s| s.motion.moves_geometry())
    }

    fn place(
        &mut self,
        t: f64,
        ghosts: &mut [GhostParticle],
        node_x: &mut [f64],
        node_y: &mut [f64],
    ) {
        let per = self.periodic;
        for (b, s) in self.solids.iter().enumerate() {
            let (frame, _, _) = s.motion.state(t);
            let r = self.start[b]..self.start[b + 1];
            let gh = &s.ghosts;
            ghosts[r.clone()]
                .par_iter_mut()
                .zip(node_x[r.clone()].par_iter_mut())
                .zip(node_y[r].par_iter_mut())
                .enumerate()
                .for_each(|(l, ((g, nx), ny))| {
                    let p = frame * Point2::new(gh.x[l], gh.y[l]);
                    let q = frame * Point2::new(gh.mirror_x[l], gh.mirror_y[l]);
                    g.x = Periodicity::wrap(per.x, p.x);
                    g.y = Periodicity::wrap(per.y, p.y);
                    g.solid = b as u32;
                    *nx = Periodicity::wrap(per.x, q.x);
                    *ny = Periodicity::wrap(per.y, q.y);
                });
        }
        if self.may_meet() {
            self.meet(t, node_x, node_y);
        }
    }

    fn max_speed(&self, t: f64, dt: f64) -> f64 {
        let mut v: f64 = 0.0;
        for s in &self.solids {
            match &s.motion {
                Motion::Prescribed { law, .. } => {
                    for tt in [t, t + 0.5 * dt, t + dt] {
                        let k = law.at(tt);
                        v = v.max(k.velocity.norm() + k.omega.abs() * s.radius);
                    }
                }
                // The pose of the step's start: the body's speed changes little over a step.
                Motion::Driven { pose, .. } => {
                    v = v.max(pose.velocity.norm() + pose.omega.abs() * s.radius);
                }
                Motion::Fixed | Motion::Sliding { .. } => {}
            }
        }
        // Sampled at three instants: a margin for the variation within the step. A node moved
        // by images ([`Walls::meet`]) moves with the surfaces it is reflected through, up to
        // about three times as fast.
        if self.meetings.imaged {
            3.75 * v
        } else {
            1.25 * v
        }
    }

    fn fields(&mut self, view: &StageView<'_>, ghosts: &mut [GhostParticle]) {
        self.fields_seeing(view, ghosts, None);
    }

    fn contact(&mut self, t: f64, c: &mut Contact<'_>) -> usize {
        if !self.contact {
            return 0;
        }
        self.states_at(t);
        let states = &self.states;
        let gap = 1e-3 * self.dx;
        let (x, y, u, v, near) = (&*c.x, &*c.y, &*c.u, &*c.v, c.near);
        // The solid particle i is inside, if any (near a solid only).
        let inside = |i: usize| -> Option<usize> {
            if !near[i] {
                return None;
            }
            let p = Point2::new(x[i], y[i]);
            (0..self.solids.len()).find(|&b| {
                self.solids[b]
                    .solid
                    .contains(&states[b].0.inverse_transform_point(&p))
            })
        };
        // Most steps have no particle inside a solid: a search that allocates nothing first.
        if !(0..x.len()).into_par_iter().any(|i| inside(i).is_some()) {
            return 0;
        }
        // (particle, solid, new position, new velocity)
        let hits: Vec<(usize, usize, Point2<f64>, Vector2<f64>)> = (0..x.len())
            .into_par_iter()
            .filter_map(|i| {
                let b = inside(i)?;
                let s = &self.solids[b];
                let (frame, kin, centre) = &states[b];
                let q = frame.inverse_transform_point(&Point2::new(x[i], y[i]));
                let bp = s.solid.closest_boundary_point(&q);
                let n = frame.rotation * bp.normal;
                let surf = frame * bp.point;
                let (ub, _) = s.motion.surface_motion(t, kin, *centre, surf);
                let vel = Vector2::new(u[i], v[i]);
                let wn = (vel - ub).dot(&n);
                let new_vel = if wn < 0.0 { vel - n * wn } else { vel };
                Some((i, b, surf + n * gap, new_vel))
            })
            .collect();
        for &(i, b, pos, vel) in &hits {
            let dp = c.m[i] * (vel - Vector2::new(c.u[i], c.v[i]));
            let r = self.reference_at(b, t);
            // The solid receives −Δp at the contact point.
            let j = -dp;
            c.impulse[b][0] += j.x;
            c.impulse[b][1] += j.y;
            c.impulse[b][2] += (pos.x - r.x) * j.y - (pos.y - r.y) * j.x;
            c.x[i] = Periodicity::wrap(self.periodic.x, pos.x);
            c.y[i] = Periodicity::wrap(self.periodic.y, pos.y);
            c.u[i] = vel.x;
            c.v[i] = vel.y;
        }
        hits.len()
    }

    fn torque_centre(&self, b: usize, t: f64) -> [f64; 2] {
        let p = self.reference_at(b, t);
        [p.x, p.y]
    }
}
