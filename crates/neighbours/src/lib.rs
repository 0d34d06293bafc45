//! Uniform cell-grid neighbour search for 2D particle methods.
//!
//! The grid has square-ish cells at least as large as the interaction radius (plus a skin), so
//! every neighbour of a particle lies in its own cell or one of the eight around it. Building
//! the grid also yields a *cell-sorted order* of the particles (a stable counting sort, row-major
//! cells): once the caller has permuted its arrays into that order, the three cells of a grid
//! row are one contiguous index range, so the pair loop reads memory almost sequentially.
//!
//! Periodic directions wrap: a cell at the edge of the box sees the cells of the opposite edge,
//! and the pair offset handed to the caller includes the period (minimum-image convention).
//!
//! The grid is meant to be built once per time step and reused for every Runge–Kutta stage:
//! choose the cell size as `radius + skin`, where the skin bounds how far two particles can
//! approach each other during the step.
//!
//! ```
//! use marea_neighbours::{CellGrid, Periodicity};
//! let x = vec![0.05, 0.15, 0.95];
//! let y = vec![0.5, 0.5, 0.5];
//! let mut grid = CellGrid::new(Periodicity { x: Some((0.0, 1.0)), y: None });
//! grid.build(&x, &y, 0.2).unwrap();
//! // Apply the order (here the caller's arrays are permuted into cell order).
//! let (xs, ys): (Vec<f64>, Vec<f64>) = grid.order().iter().map(|&k| (x[k as usize], y[k as usize])).unzip();
//! let mut found = vec![];
//! let i = xs.iter().position(|&v| v == 0.05).unwrap();
//! grid.for_each_neighbour(i, &xs, &ys, 0.2 * 0.2, |j, dx, _dy, _r2| found.push((xs[j], dx)));
//! found.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
//! // 0.15 is 0.1 away; 0.95 is 0.1 away through the periodic boundary.
//! assert_eq!(found.len(), 2);
//! assert!((found[1].1 - 0.1).abs() < 1e-12); // r_i − r_j = 0.05 − (0.95 − 1)
//! ```

use rayon::prelude::*;
use select::{ROW_BUF, ROW_MAX, Radius, Run, select};
use std::fmt;

mod select;

/// Periodic intervals `[lo, hi)` along x and/or y (m); `None` means not periodic.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Periodicity {
    /// Periodic interval along x.
    pub x: Option<(f64, f64)>,
    /// Periodic interval along y.
    pub y: Option<(f64, f64)>,
}

impl Periodicity {
    /// Wraps a coordinate into `[lo, hi)` of a periodic interval (identity when `None`).
    #[inline]
    pub fn wrap(range: Option<(f64, f64)>, v: f64) -> f64 {
        match range {
            Some((lo, hi)) => {
                let l = hi - lo;
                let mut w = v - lo;
                w -= (w / l).floor() * l;
                // Guard against w == l after rounding.
                if w >= l { lo } else { w + lo }
            }
            None => v,
        }
    }
}

/// Why a grid could not be built.
#[derive(Clone, Debug, PartialEq)]
pub enum GridError {
    /// A position is NaN or infinite.
    NonFinite {
        /// Index of the particle (caller's order at build time).
        index: usize,
    },
    /// A periodic direction holds fewer than three cells: the box is shorter than three
    /// interaction radii, so a particle would see two images of the same neighbour.
    PeriodTooShort {
        /// 0 for x, 1 for y.
        axis: usize,
        /// Period (m).
        period: f64,
        /// Cell size asked for (m).
        cell: f64,
    },
    /// The particle cloud spans too many cells (a particle far from the rest).
    TooManyCells {
        /// Number of cells the bounding box needs.
        cells: u128,
        /// Extent of the cloud along x and y (m).
        extent: [f64; 2],
    },
}

impl fmt::Display for GridError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GridError::NonFinite { index } => {
                write!(f, "particle {index} has a non-finite position")
            }
            GridError::PeriodTooShort { axis, period, cell } => write!(
                f,
                "periodic {} period {period} m holds fewer than 3 neighbour cells of {cell} m; \
                 make the periodic box at least 3 kernel supports long or refine the resolution",
                ["x", "y"][*axis]
            ),
            GridError::TooManyCells { cells, extent } => write!(
                f,
                "the particle cloud spans {} m × {} m = {cells} cells: a particle has left the \
                 region of the flow; bound the scene with a domain or walls",
                extent[0], extent[1]
            ),
        }
    }
}

impl std::error::Error for GridError {}

/// A uniform cell grid over a particle cloud, with the particles' cell-sorted order.
#[derive(Clone, Debug)]
pub struct CellGrid {
    periodic: Periodicity,
    origin: [f64; 2],
    cell: [f64; 2],
    n: [usize; 2],
    /// `cell_start[c]..cell_start[c+1]` are the (sorted) particles of cell c.
    cell_start: Vec<u32>,
    /// Cell of each particle in sorted order.
    cell_sorted: Vec<u32>,
    /// Cell of each particle in the caller's order (scratch).
    cell_unsorted: Vec<u32>,
    /// `order[k]` = caller's index of the particle that goes to sorted position k.
    order: Vec<u32>,
}

impl CellGrid {
    /// An empty grid for the given periodicity.
    pub fn new(periodic: Periodicity) -> Self {
        Self {
            periodic,
            origin: [0.0; 2],
            cell: [1.0; 2],
            n: [1, 1],
            cell_start: Vec::new(),
            cell_sorted: Vec::new(),
            cell_unsorted: Vec::new(),
            order: Vec::new(),
        }
    }

    /// The periodicity the grid was made with.
    pub fn periodicity(&self) -> Periodicity {
        self.periodic
    }

    /// Number of cells along x and y.
    pub fn dims(&self) -> [usize; 2] {
        self.n
    }

    /// Cell size along x and y (m), each ≥ the `min_cell` given to [`CellGrid::build`].
    pub fn cell_size(&self) -> [f64; 2] {
        self.cell
    }

    /// Cell-sorted order of the last build: sorted position k holds the caller's particle
    /// `order()[k]`. Callers permute their arrays with it before querying neighbours.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Builds the grid over positions `(x, y)` (caller's order) with cells of size at least
    /// `min_cell` (m). Periodic coordinates must already lie in their interval (see
    /// [`Periodicity::wrap`]). Reuses its buffers: no allocation once warmed up.
    ///
    /// After this call, [`CellGrid::for_each_neighbour`] expects arrays permuted by
    /// [`CellGrid::order`].
    pub fn build(&mut self, x: &[f64], y: &[f64], min_cell: f64) -> Result<(), GridError> {
        assert_eq!(x.len(), y.len());
        assert!(min_cell > 0.0 && min_cell.is_finite());
        let np = x.len();
        // Bounding box of the non-periodic directions (parallel reduction; min/max are exact).
        let (lo, hi) = x
            .par_iter()
            .zip(y.par_iter())
            .map(|(&a, &b)| ([a, b], [a, b]))
            .reduce(
                || ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
                |p, q| {
                    (
                        [p.0[0].min(q.0[0]), p.0[1].min(q.0[1])],
                        [p.1[0].max(q.1[0]), p.1[1].max(q.1[1])],
                    )
                },
            );
        if let Some(index) = x
            .iter()
            .zip(y)
            .position(|(a, b)| !a.is_finite() || !b.is_finite())
        {
            return Err(GridError::NonFinite { index });
        }
        let ranges = [self.periodic.x, self.periodic.y];
        // Periodic coordinates outside their interval would be clamped into the edge cells
        // and their pairs across the boundary missed.
        debug_assert!(
            (0..np).all(|i| {
                let inside =
                    |r: Option<(f64, f64)>, v: f64| r.is_none_or(|(l, h)| (l..h).contains(&v));
                inside(ranges[0], x[i]) && inside(ranges[1], y[i])
            }),
            "periodic coordinates must be wrapped into [lo, hi) before building the grid"
        );
        let mut total: u128 = 1;
        for a in 0..2 {
            match ranges[a] {
                Some((l, h)) => {
                    let period = h - l;
                    let n = (period / min_cell).floor() as usize;
                    if n < 3 {
                        return Err(GridError::PeriodTooShort {
                            axis: a,
                            period,
                            cell: min_cell,
                        });
                    }
                    self.n[a] = n;
                    self.cell[a] = period / n as f64;
                    self.origin[a] = l;
                }
                None => {
                    let (l, h) = if np == 0 { (0.0, 0.0) } else { (lo[a], hi[a]) };
                    let n = ((h - l) / min_cell).floor() as u128 + 1;
                    total = total.saturating_mul(n);
                    self.n[a] = n.min(u32::MAX as u128) as usize;
                    self.cell[a] = min_cell;
                    self.origin[a] = l;
                }
            }
        }
        let cells = self.n[0] as u128 * self.n[1] as u128;
        if cells > (64 * np as u128).max(1 << 20) || total > u32::MAX as u128 {
            return Err(GridError::TooManyCells {
                cells,
                extent: [hi[0] - lo[0], hi[1] - lo[1]],
            });
        }
        let ncell = cells as usize;
        let (nx, ny) = (self.n[0], self.n[1]);
        let (ox, oy) = (self.origin[0], self.origin[1]);
        let (ix, iy) = (1.0 / self.cell[0], 1.0 / self.cell[1]);
        self.cell_unsorted.resize(np, 0);
        self.cell_unsorted
            .par_iter_mut()
            .zip(x.par_iter().zip(y.par_iter()))
            .for_each(|(c, (&a, &b))| {
                let cx = (((a - ox) * ix) as usize).min(nx - 1);
                let cy = (((b - oy) * iy) as usize).min(ny - 1);
                *c = (cy * nx + cx) as u32;
            });
        // Stable counting sort by cell.
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        for &c in &self.cell_unsorted {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.order.resize(np, 0);
        self.cell_sorted.resize(np, 0);
        // Use cell_sorted temporarily as the running insertion cursor per cell would need
        // another buffer of ncell; instead walk with a cursor copy in `cell_start` shifted.
        // cursor[c] = cell_start[c]; we store it in-place by filling then restoring.
        for (k, &c) in self.cell_unsorted.iter().enumerate() {
            let slot = &mut self.cell_start[c as usize];
            self.order[*slot as usize] = k as u32;
            *slot += 1;
        }
        // cell_start[c] now holds the end of cell c = start of c+1: shift back.
        for c in (1..=ncell).rev() {
            self.cell_start[c] = self.cell_start[c - 1];
        }
        self.cell_start[0] = 0;
        for c in 0..ncell {
            let (s, e) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
            self.cell_sorted[s..e].fill(c as u32);
        }
        Ok(())
    }

    /// Calls `f(j, dx, dy, r2)` for every neighbour `j ≠ i` of sorted particle `i` with
    /// `r2 = dx² + dy² < radius2`, where `(dx, dy) = r_i − r_j` (minimum image in periodic
    /// directions). `x, y` are the *current* positions in sorted order; they may have moved
    /// since the build by less than the skin. Deterministic order of visit.
    #[inline(always)]
    pub fn for_each_neighbour<F: FnMut(usize, f64, f64, f64)>(
        &self,
        i: usize,
        x: &[f64],
        y: &[f64],
        radius2: f64,
        mut f: F,
    ) {
        self.for_each_image(i, x, y, radius2, |j, _, dx, dy, r2| f(j, dx, dy, r2));
    }

    /// As [`CellGrid::for_each_neighbour`], also passing the periodic image code of j
    /// (see [`NeighbourList`]).
    #[inline(always)]
    fn for_each_image<F: FnMut(usize, u32, f64, f64, f64)>(
        &self,
        i: usize,
        x: &[f64],
        y: &[f64],
        radius2: f64,
        mut f: F,
    ) {
        let (xi, yi) = (x[i], y[i]);
        self.for_each_run(i, |s, e, sx, sy, code| {
            for j in s..e {
                let dx = xi - (x[j] + sx);
                let dy = yi - (y[j] + sy);
                let r2 = dx * dx + dy * dy;
                if r2 < radius2 && j != i {
                    f(j, code, dx, dy, r2);
                }
            }
        });
    }

    /// Calls `f(start, end, sx, sy, code)` for the contiguous index runs of the (up to nine)
    /// cells around sorted particle `i`, with the periodic shifts to add to x_j and y_j and
    /// their image code.
    #[inline(always)]
    fn for_each_run<F: FnMut(usize, usize, f64, f64, u32)>(&self, i: usize, f: F) {
        let c = self.cell_sorted[i] as usize;
        let nx = self.n[0];
        self.for_each_run_of_cell((c % nx) as isize, (c / nx) as isize, f);
    }

    /// The cell `(cx, cy)` of an arbitrary point, or `None` when the point lies more than one
    /// cell outside the grid along a non-periodic axis (then nothing of the grid is within a
    /// cell size of it). Points just outside are clamped into the edge cell, whose block of
    /// nine cells still holds everything within one cell size of them.
    #[inline(always)]
    fn cell_of_point(&self, px: f64, py: f64) -> Option<(isize, isize)> {
        let ranges = [self.periodic.x, self.periodic.y];
        let mut c = [0isize; 2];
        for (a, v) in [px, py].into_iter().enumerate() {
            let v = Periodicity::wrap(ranges[a], v);
            let k = ((v - self.origin[a]) / self.cell[a]).floor();
            let n = self.n[a] as f64;
            if !(k >= -1.0 && k <= n) {
                return None;
            }
            c[a] = (k.max(0.0).min(n - 1.0)) as isize;
        }
        Some((c[0], c[1]))
    }

    /// Calls `f(j, dx, dy, r2)` for every particle `j` of the grid (sorted order, positions
    /// `x, y` in that order) with `r2 < radius2`, where `(dx, dy) = p − r_j` for the query
    /// point `p = (px, py)`, minimum image in periodic directions. `radius2` must not exceed
    /// the square of the cell size. Deterministic order of visit.
    #[inline(always)]
    pub fn for_each_near_point<F: FnMut(usize, f64, f64, f64)>(
        &self,
        px: f64,
        py: f64,
        x: &[f64],
        y: &[f64],
        radius2: f64,
        mut f: F,
    ) {
        self.for_each_image_of_point(px, py, x, y, radius2, |j, _, dx, dy, r2| f(j, dx, dy, r2));
    }

    /// Calls `f(px, py, start, end, sx, sy, code)` for the runs of the cells around the query
    /// point `(px, py)` (as [`CellGrid::for_each_run`]), with the point wrapped into the
    /// periodic intervals; calls nothing when nothing of a grid of `n` particles can be near
    /// it.
    #[inline(always)]
    fn for_each_run_of_point<F: FnMut(f64, f64, usize, usize, f64, f64, u32)>(
        &self,
        px: f64,
        py: f64,
        n: usize,
        mut f: F,
    ) {
        if n == 0 {
            return;
        }
        let Some((cx, cy)) = self.cell_of_point(px, py) else {
            return;
        };
        let px = Periodicity::wrap(self.periodic.x, px);
        let py = Periodicity::wrap(self.periodic.y, py);
        self.for_each_run_of_cell(cx, cy, |s, e, sx, sy, code| f(px, py, s, e, sx, sy, code));
    }

    #[inline(always)]
    fn for_each_image_of_point<F: FnMut(usize, u32, f64, f64, f64)>(
        &self,
        px: f64,
        py: f64,
        x: &[f64],
        y: &[f64],
        radius2: f64,
        mut f: F,
    ) {
        self.for_each_run_of_point(px, py, x.len(), |px, py, s, e, sx, sy, code| {
            for j in s..e {
                let dx = px - (x[j] + sx);
                let dy = py - (y[j] + sy);
                let r2 = dx * dx + dy * dy;
                if r2 < radius2 {
                    f(j, code, dx, dy, r2);
                }
            }
        });
    }

    #[inline(always)]
    fn for_each_run_of_cell<F: FnMut(usize, usize, f64, f64, u32)>(
        &self,
        cx: isize,
        cy: isize,
        mut f: F,
    ) {
        let (nx, ny) = (self.n[0], self.n[1]);
        let px = self.periodic.x.map(|(l, h)| h - l);
        let py = self.periodic.y.map(|(l, h)| h - l);
        for dyc in -1isize..=1 {
            let mut row = cy + dyc;
            let (mut sy, mut cyc) = (0.0, 0u32);
            if row < 0 {
                match py {
                    Some(p) => {
                        row += ny as isize;
                        (sy, cyc) = (-p, 2); // neighbour image at y_j − p
                    }
                    None => continue,
                }
            } else if row >= ny as isize {
                match py {
                    Some(p) => {
                        row -= ny as isize;
                        (sy, cyc) = (p, 1);
                    }
                    None => continue,
                }
            }
            let base = row as usize * nx;
            // Columns cx-1..=cx+1, split into at most three runs with their x shifts.
            let mut visit = |c0: usize, c1: usize, sx: f64, cxc: u32| {
                let s = self.cell_start[base + c0] as usize;
                let e = self.cell_start[base + c1 + 1] as usize;
                f(s, e, sx, sy, cxc | (cyc << 2));
            };
            let lo = cx - 1;
            let hi = cx + 1;
            match px {
                None => {
                    let a = lo.max(0) as usize;
                    let b = hi.min(nx as isize - 1) as usize;
                    visit(a, b, 0.0, 0);
                }
                Some(p) => {
                    if lo < 0 {
                        visit(nx - 1, nx - 1, -p, 2);
                        visit(0, hi as usize, 0.0, 0);
                    } else if hi >= nx as isize {
                        visit(lo as usize, nx - 1, 0.0, 0);
                        visit(0, 0, p, 1);
                    } else {
                        visit(lo as usize, hi as usize, 0.0, 0);
                    }
                }
            }
        }
    }
}

/// Bits of a [`NeighbourList`] entry that hold the particle index.
const INDEX_BITS: u32 = 28;
const INDEX_MASK: u32 = (1 << INDEX_BITS) - 1;

/// A Verlet list: for each particle, the particles within `radius` (interaction radius plus
/// skin) at build time, with their periodic image. Built once per time step from a
/// [`CellGrid`] and used by every pass of every Runge–Kutta stage, so the pair loops visit
/// ≈ π(r + skin)²/Δx² candidates instead of the 9 cells' ≈ 9(r + skin)²/Δx².
///
/// The rows are stored in fixed chunks of [`LIST_CHUNK`] consecutive rows, one buffer each,
/// filled in parallel in a single scan of the cells (no counting pass first); the buffers keep
/// their capacity from one build to the next (no allocation in steady state), and the result
/// does not depend on the number of threads.
///
/// An entry packs the index j (28 bits, up to 268 million particles) and the image codes of
/// x and y (2 bits each: 0 none, 1 +period, 2 −period).
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    /// Rows `c·LIST_CHUNK .. (c+1)·LIST_CHUNK` one after the other in `chunks[c]`.
    chunks: Vec<Vec<u32>>,
    /// End of row i within its chunk.
    ends: Vec<u32>,
    /// Image shift added to x_j (index: x code) and y_j (index: y code).
    shift_x: [f64; 4],
    shift_y: [f64; 4],
}

impl NeighbourList {
    /// An empty list.
    pub fn new() -> Self {
        Self::default()
    }

    /// Builds the list of the particles (sorted order of `grid`) within `radius` (m), which
    /// must not exceed the grid's cell size. Reuses its buffers.
    ///
    /// # Panics
    /// If there are more than 2²⁸ particles or more than 2³² − 1 entries.
    pub fn build(&mut self, grid: &CellGrid, x: &[f64], y: &[f64], radius: f64) {
        self.build_with(grid, x, y, &Uniform(radius));
    }

    /// Builds the list with a skin per particle: j is listed in row i when
    /// `r_ij < radius + skin[i] + skin[j]` (m; `skin` in the grid's sorted order). When no
    /// particle then moves by more than its own skin, every pair that comes within `radius`
    /// is listed: `r_ij ≥ radius + s_i + s_j` at build time implies `r_ij ≥ radius` after
    /// displacements of at most s_i and s_j. `radius + 2 max(skin)` must not exceed the grid's
    /// cell size. Slow particles then carry few extra candidates, where one skin for all
    /// (the fastest pair's) lists them with the fastest particle's margin.
    ///
    /// # Panics
    /// As [`NeighbourList::build`], and if `skin` is not one per particle.
    pub fn build_skinned(
        &mut self,
        grid: &CellGrid,
        x: &[f64],
        y: &[f64],
        radius: f64,
        skin: &[f32],
    ) {
        assert_eq!(skin.len(), x.len(), "one skin per particle");
        self.build_with(grid, x, y, &Skinned { radius, skin });
    }

    fn build_with<R: Reach>(&mut self, grid: &CellGrid, x: &[f64], y: &[f64], reach: &R) {
        let n = x.len();
        assert!(
            n < (1 << INDEX_BITS),
            "too many particles for the neighbour list"
        );
        self.fill_rows(grid, n, |i, buf| fill_row(grid, x, y, reach, i, buf));
    }

    /// Sets the image shifts of `grid`'s periodicity and fills the `n` rows, chunk by chunk
    /// in parallel: `row(i, buf)` appends row i's entries to its chunk's buffer (the common
    /// part of [`NeighbourList::build`] and [`NeighbourList::build_cross`]).
    fn fill_rows(&mut self, grid: &CellGrid, n: usize, row: impl Fn(usize, &mut Vec<u32>) + Sync) {
        let per = grid.periodicity();
        let px = per.x.map_or(0.0, |(l, h)| h - l);
        let py = per.y.map_or(0.0, |(l, h)| h - l);
        self.shift_x = [0.0, px, -px, 0.0];
        self.shift_y = [0.0, py, -py, 0.0];
        self.chunks.resize_with(n.div_ceil(LIST_CHUNK), Vec::new);
        self.ends.resize(n, 0);
        self.chunks
            .par_iter_mut()
            .zip(self.ends.par_chunks_mut(LIST_CHUNK))
            .enumerate()
            .for_each(|(c, (buf, ends))| {
                buf.clear();
                for (l, end) in ends.iter_mut().enumerate() {
                    row(c * LIST_CHUNK + l, buf);
                    *end = u32::try_from(buf.len()).expect("more than 2^32 entries in a chunk");
                }
            });
    }

    /// Chunk, start and end (within the chunk) of row `i`.
    #[inline(always)]
    fn span(&self, i: usize) -> (usize, usize, usize) {
        let start = if i.is_multiple_of(LIST_CHUNK) {
            0
        } else {
            self.ends[i - 1] as usize
        };
        (i / LIST_CHUNK, start, self.ends[i] as usize)
    }

    /// Builds a *cross* list: for each query point `(qx[i], qy[i])`, the particles of `grid`
    /// (positions `x, y` in the grid's sorted order) within `radius` (m, at most the grid's
    /// cell size), with their periodic image. An entry stores `map[k]` for sorted particle k
    /// when `map` is given (e.g. [`CellGrid::order`], to refer to the caller's unsorted
    /// arrays), else k. Used for the ghosts of solid boundaries: fluid particles → ghosts and
    /// mirror nodes → fluid particles. Query with [`NeighbourList::iter_from`]. Reuses its
    /// buffers. Query coordinates along periodic axes must lie in their interval (as the
    /// grid's own particles do), since the image shifts are those of the wrapped point.
    ///
    /// # Panics
    /// If `qx`, `qy` differ in length, or on more than 2²⁸ particles or 2³² − 1 entries.
    #[allow(clippy::too_many_arguments)]
    pub fn build_cross(
        &mut self,
        grid: &CellGrid,
        x: &[f64],
        y: &[f64],
        map: Option<&[u32]>,
        qx: &[f64],
        qy: &[f64],
        radius: f64,
    ) {
        assert_eq!(qx.len(), qy.len());
        assert!(
            x.len() < (1 << INDEX_BITS),
            "too many particles for the neighbour list"
        );
        let per = grid.periodicity();
        debug_assert!(
            (0..qx.len()).all(|i| {
                let inside =
                    |r: Option<(f64, f64)>, v: f64| r.is_none_or(|(l, h)| (l..h).contains(&v));
                inside(per.x, qx[i]) && inside(per.y, qy[i])
            }),
            "periodic query coordinates must be wrapped into [lo, hi)"
        );
        let r2 = radius * radius;
        self.fill_rows(grid, qx.len(), |i, buf| {
            fill_cross_row(grid, x, y, map, qx[i], qy[i], r2, buf);
        });
    }

    /// The listed particles of query point `i` (at its *current* position `(xi, yi)`) within
    /// `radius2`, as `(j, &data[j], dx, dy, r2)` with `(dx, dy) = (xi, yi) − r_j` and the
    /// periodic image of build time. For lists made by [`NeighbourList::build_cross`].
    #[inline(always)]
    pub fn iter_from<'a, T: Positioned>(
        &'a self,
        i: usize,
        xi: f64,
        yi: f64,
        data: &'a [T],
        radius2: f64,
    ) -> impl Iterator<Item = (usize, &'a T, f64, f64, f64)> + 'a {
        self.row(i).iter().filter_map(move |&en| {
            let (j, sx, sy) = self.decode(en);
            let d = &data[j];
            let [xj, yj] = d.position();
            let (dx, dy) = (xi - (xj + sx), yi - (yj + sy));
            let r2 = dx * dx + dy * dy;
            (r2 < radius2).then_some((j, d, dx, dy, r2))
        })
    }

    /// Number of entries of query point / particle `i`.
    #[inline]
    pub fn count(&self, i: usize) -> usize {
        let (_, s, e) = self.span(i);
        e - s
    }

    /// The raw entries of row `i` (query point or particle), in visiting order; decode each
    /// with [`NeighbourList::decode`]. For pair loops that gather several neighbours at once
    /// (the distance test is then theirs to make).
    #[inline(always)]
    pub fn row(&self, i: usize) -> &[u32] {
        let (c, s, e) = self.span(i);
        &self.chunks[c][s..e]
    }

    /// Index j and periodic shifts (added to x_j, y_j; m) of a list entry.
    #[inline(always)]
    pub fn decode(&self, en: u32) -> (usize, f64, f64) {
        (
            (en & INDEX_MASK) as usize,
            self.shift_x[((en >> INDEX_BITS) & 3) as usize],
            self.shift_y[((en >> (INDEX_BITS + 2)) & 3) as usize],
        )
    }

    /// Number of particles the list was built for.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// True when built for no particle.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total number of entries (ordered pairs).
    pub fn pairs(&self) -> usize {
        self.chunks.iter().map(Vec::len).sum()
    }

    /// Heap bytes held (for memory reports).
    pub fn heap_bytes(&self) -> usize {
        4 * (self.ends.capacity() + self.chunks.iter().map(Vec::capacity).sum::<usize>())
    }

    /// Calls `f(j, dx, dy, r2)` for the listed neighbours of `i` that are within `radius2` at
    /// the *current* positions, `(dx, dy) = r_i − r_j` with the periodic image of build time.
    #[inline(always)]
    pub fn for_each<F: FnMut(usize, f64, f64, f64)>(
        &self,
        i: usize,
        x: &[f64],
        y: &[f64],
        radius2: f64,
        mut f: F,
    ) {
        let (xi, yi) = (x[i], y[i]);
        for &en in self.row(i) {
            let (j, sx, sy) = self.decode(en);
            let dx = xi - (x[j] + sx);
            let dy = yi - (y[j] + sy);
            let r2 = dx * dx + dy * dy;
            if r2 < radius2 {
                f(j, dx, dy, r2);
            }
        }
    }

    /// The listed neighbours of `i` within `radius2` as an iterator of
    /// `(j, &data[j], dx, dy, r2)`, for loops whose body is too large for a closure to be
    /// inlined (a `for` body always is).
    #[inline(always)]
    pub fn iter_in<'a, T: Positioned>(
        &'a self,
        i: usize,
        data: &'a [T],
        radius2: f64,
    ) -> impl Iterator<Item = (usize, &'a T, f64, f64, f64)> + 'a {
        let [xi, yi] = data[i].position();
        self.row(i).iter().filter_map(move |&en| {
            let (j, sx, sy) = self.decode(en);
            let d = &data[j];
            let [xj, yj] = d.position();
            let (dx, dy) = (xi - (xj + sx), yi - (yj + sy));
            let r2 = dx * dx + dy * dy;
            (r2 < radius2).then_some((j, d, dx, dy, r2))
        })
    }
}

/// A record with a 2D position (m), for [`NeighbourList::iter_in`].
pub trait Positioned {
    /// Position `[x, y]` (m).
    fn position(&self) -> [f64; 2];
}

/// The squared listing radius of a pair (sorted indices): `(base(i) + skins[j])²`, or
/// `base(i)²` without skins.
trait Reach: Sync {
    fn r2(&self, i: usize, j: usize) -> f64 {
        let r = self.base(i) + self.skins().map_or(0.0, |s| f64::from(s[j]));
        r * r
    }
    /// The radius plus particle i's skin (m).
    fn base(&self, i: usize) -> f64;
    /// Every particle's skin, if any.
    fn skins(&self) -> Option<&[f32]>;
}

/// One radius for every pair.
struct Uniform(f64);

impl Reach for Uniform {
    #[inline(always)]
    fn base(&self, _: usize) -> f64 {
        self.0
    }
    fn skins(&self) -> Option<&[f32]> {
        None
    }
}

/// `radius + skin[i] + skin[j]`.
struct Skinned<'a> {
    radius: f64,
    skin: &'a [f32],
}

impl Reach for Skinned<'_> {
    #[inline(always)]
    fn base(&self, i: usize) -> f64 {
        self.radius + f64::from(self.skin[i])
    }
    fn skins(&self) -> Option<&[f32]> {
        Some(self.skin)
    }
}

/// Rows per chunk of a [`NeighbourList`] (the unit of parallel work of a build).
pub const LIST_CHUNK: usize = 256;

/// Appends the row of sorted particle `i` (the particles j ≠ i with r_ij² < reach.r2(i, j)
/// around it) to `buf`.
#[inline(always)]
fn fill_row<R: Reach>(
    grid: &CellGrid,
    x: &[f64],
    y: &[f64],
    reach: &R,
    i: usize,
    buf: &mut Vec<u32>,
) {
    // The row is assembled in `row` by `select` (four candidates at a time where the CPU
    // allows), then copied; a row longer than ROW_MAX takes the branching path below.
    let mut row = [0u32; ROW_BUF];
    let (xi, yi) = (x[i], y[i]);
    let mut k = 0usize;
    let base = reach.base(i);
    let skin = reach.skins();
    grid.for_each_run(i, |s, e, sx, sy, code| {
        let run = Run::of(x, y, s..e, sx, sy, code << INDEX_BITS);
        let radius = match skin {
            None => Radius::Uniform(base * base),
            Some(sk) => Radius::Skinned {
                base,
                skin: &sk[s..e],
            },
        };
        k = select(xi, yi, run, radius, i, &mut row, k);
    });
    if k <= ROW_MAX {
        buf.extend_from_slice(&row[..k]);
        return;
    }
    // A longer row (a crowded cloud): again, branching.
    grid.for_each_run(i, |s, e, sx, sy, code| {
        for j in s..e {
            let dx = xi - (x[j] + sx);
            let dy = yi - (y[j] + sy);
            if dx * dx + dy * dy < reach.r2(i, j) && j != i {
                buf.push(j as u32 | (code << INDEX_BITS));
            }
        }
    });
}

/// Appends the row of query point `(px, py)` of a cross list (the particles of `grid`, at
/// `x, y` in its sorted order, within `radius2`, as `map[j]` when a map is given) to `buf`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn fill_cross_row(
    grid: &CellGrid,
    x: &[f64],
    y: &[f64],
    map: Option<&[u32]>,
    px: f64,
    py: f64,
    radius2: f64,
    buf: &mut Vec<u32>,
) {
    let mut row = [0u32; ROW_BUF];
    let mut k = 0usize;
    grid.for_each_run_of_point(px, py, x.len(), |qx, qy, s, e, sx, sy, code| {
        let run = Run::of(x, y, s..e, sx, sy, code << INDEX_BITS);
        k = select(
            qx,
            qy,
            run,
            Radius::Uniform(radius2),
            usize::MAX,
            &mut row,
            k,
        );
    });
    if k <= ROW_MAX {
        let entries = &mut row[..k];
        if let Some(m) = map {
            for en in entries.iter_mut() {
                *en = m[(*en & INDEX_MASK) as usize] | (*en & !INDEX_MASK);
            }
        }
        buf.extend_from_slice(entries);
        return;
    }
    grid.for_each_image_of_point(px, py, x, y, radius2, |j, code, _, _, _| {
        let j = map.map_or(j as u32, |m| m[j]);
        buf.push(j | (code << INDEX_BITS));
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(
        x: &[f64],
        y: &[f64],
        per: Periodicity,
        i: usize,
        radius: f64,
    ) -> Vec<(usize, i64, i64)> {
        let mut out = vec![];
        for j in 0..x.len() {
            if j == i {
                continue;
            }
            let mut dx = x[i] - x[j];
            let mut dy = y[i] - y[j];
            if let Some((l, h)) = per.x {
                let p = h - l;
                dx -= (dx / p).round() * p;
            }
            if let Some((l, h)) = per.y {
                let p = h - l;
                dy -= (dy / p).round() * p;
            }
            if dx * dx + dy * dy < radius * radius {
                out.push((j, (dx * 1e9).round() as i64, (dy * 1e9).round() as i64));
            }
        }
        out.sort();
        out
    }

    fn check(x: Vec<f64>, y: Vec<f64>, per: Periodicity, radius: f64, skin: f64) {
        let mut g = CellGrid::new(per);
        g.build(&x, &y, radius + skin).unwrap();
        let o = g.order().to_vec();
        let xs: Vec<f64> = o.iter().map(|&k| x[k as usize]).collect();
        let ys: Vec<f64> = o.iter().map(|&k| y[k as usize]).collect();
        let mut list = NeighbourList::new();
        list.build(&g, &xs, &ys, radius + skin);
        // Order is a permutation and cells are non-decreasing.
        let mut seen = o.clone();
        seen.sort();
        assert!(seen.iter().enumerate().all(|(k, &v)| v as usize == k));
        for i in 0..xs.len() {
            let mut got = vec![];
            g.for_each_neighbour(i, &xs, &ys, radius * radius, |j, dx, dy, _| {
                got.push((j, (dx * 1e9).round() as i64, (dy * 1e9).round() as i64))
            });
            got.sort();
            let want = brute(&xs, &ys, per, i, radius);
            assert_eq!(got, want, "particle {i}");
            // The Verlet list at radius + skin, filtered at radius, gives the same pairs.
            let mut listed = vec![];
            list.for_each(i, &xs, &ys, radius * radius, |j, dx, dy, _| {
                listed.push((j, (dx * 1e9).round() as i64, (dy * 1e9).round() as i64))
            });
            listed.sort();
            assert_eq!(listed, want, "list of particle {i}");
        }
    }

    /// Rows longer than the branch-free buffer (300 particles all within reach of each other)
    /// are listed whole, across several chunks of rows.
    #[test]
    fn crowded_rows_are_listed_whole() {
        let mut rng = 12345u64;
        let mut next = || {
            rng = rng
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let (x, y): (Vec<f64>, Vec<f64>) = (0..300).map(|_| (0.1 * next(), 0.1 * next())).unzip();
        check(x, y, Periodicity::default(), 0.2, 0.01);
    }

    #[test]
    fn too_short_period_is_an_error() {
        let mut g = CellGrid::new(Periodicity {
            x: Some((0.0, 1.0)),
            y: None,
        });
        let e = g.build(&[0.5], &[0.5], 0.4).unwrap_err();
        assert!(matches!(e, GridError::PeriodTooShort { axis: 0, .. }));
        assert!(e.to_string().contains("at least 3 kernel supports"));
    }

    #[test]
    fn escaped_particle_is_an_error() {
        let mut g = CellGrid::new(Periodicity::default());
        let e = g.build(&[0.0, 1e9], &[0.0, 0.0], 1e-3).unwrap_err();
        assert!(matches!(e, GridError::TooManyCells { .. }));
        let e = g.build(&[0.0, f64::NAN], &[0.0, 0.0], 1e-3).unwrap_err();
        assert_eq!(e, GridError::NonFinite { index: 1 });
    }

    #[test]
    fn wrap_stays_in_interval() {
        for v in [-3.2, -1.0, -1e-18, 0.0, 0.3, 1.0, 2.7] {
            let w = Periodicity::wrap(Some((0.0, 1.0)), v);
            assert!((0.0..1.0).contains(&w), "{v} -> {w}");
        }
    }

    /// Cross list from query points to a (possibly periodic) cloud against brute force.
    fn check_cross(x: Vec<f64>, y: Vec<f64>, q: Vec<(f64, f64)>, per: Periodicity, radius: f64) {
        let mut g = CellGrid::new(per);
        g.build(&x, &y, radius).unwrap();
        let o = g.order().to_vec();
        let xs: Vec<f64> = o.iter().map(|&k| x[k as usize]).collect();
        let ys: Vec<f64> = o.iter().map(|&k| y[k as usize]).collect();
        let (qx, qy): (Vec<f64>, Vec<f64>) = q.iter().copied().unzip();
        let mut list = NeighbourList::new();
        list.build_cross(&g, &xs, &ys, Some(&o), &qx, &qy, radius);
        #[derive(Clone, Copy)]
        struct P([f64; 2]);
        impl Positioned for P {
            fn position(&self) -> [f64; 2] {
                self.0
            }
        }
        let data: Vec<P> = x.iter().zip(&y).map(|(&a, &b)| P([a, b])).collect();
        for (i, &(px, py)) in q.iter().enumerate() {
            let mut got: Vec<(usize, i64, i64)> = list
                .iter_from(i, px, py, &data, radius * radius)
                .map(|(j, _, dx, dy, _)| (j, (dx * 1e9).round() as i64, (dy * 1e9).round() as i64))
                .collect();
            got.sort();
            let mut want = vec![];
            for j in 0..x.len() {
                let mut dx = px - x[j];
                let mut dy = py - y[j];
                if let Some((l, h)) = per.x {
                    dx -= (dx / (h - l)).round() * (h - l);
                }
                if let Some((l, h)) = per.y {
                    dy -= (dy / (h - l)).round() * (h - l);
                }
                if dx * dx + dy * dy < radius * radius {
                    want.push((j, (dx * 1e9).round() as i64, (dy * 1e9).round() as i64));
                }
            }
            want.sort();
            assert_eq!(got, want, "query point {i} at ({px}, {py})");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// A list with a skin per particle: after each particle moves by at most its own skin
        /// (in any direction), every pair within the radius is listed; and it lists exactly
        /// the pairs within radius + s_i + s_j at build time.
        #[test]
        fn skinned_list_holds_every_pair_after_moves_within_the_skins(
            pts in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0), 2..200),
            radius in 0.05f64..0.2, max_skin in 0.0f64..0.05, periodic_x in proptest::bool::ANY,
        ) {
            let per = Periodicity { x: periodic_x.then_some((0.0, 1.0)), y: None };
            let mut g = CellGrid::new(per);
            let x: Vec<f64> = pts.iter().map(|p| p.0).collect();
            let y: Vec<f64> = pts.iter().map(|p| p.1).collect();
            g.build(&x, &y, radius + 2.0 * max_skin).unwrap();
            let o = g.order().to_vec();
            let xs: Vec<f64> = o.iter().map(|&k| x[k as usize]).collect();
            let ys: Vec<f64> = o.iter().map(|&k| y[k as usize]).collect();
            // Skins and displacements (a fraction of the skin, any direction) in sorted order.
            let skin: Vec<f32> = o.iter().map(|&k| (pts[k as usize].2 * max_skin) as f32).collect();
            let angle: Vec<f64> = o.iter().map(|&k| pts[k as usize].3 * std::f64::consts::TAU).collect();
            let mut list = NeighbourList::new();
            list.build_skinned(&g, &xs, &ys, radius, &skin);
            let n = xs.len();
            for i in 0..n {
                // Listed at build time: exactly the pairs within radius + s_i + s_j.
                let mut listed: Vec<usize> = list.row(i).iter().map(|&e| list.decode(e).0).collect();
                listed.sort();
                let mut want = vec![];
                for j in 0..n {
                    if j == i { continue; }
                    let r = radius + f64::from(skin[i]) + f64::from(skin[j]);
                    if brute(&xs, &ys, per, i, r).iter().any(|t| t.0 == j) { want.push(j); }
                }
                prop_assert_eq!(&listed, &want, "row {}", i);
            }
            // Move every particle by 0.999 of its skin (unwrapped, as within a time step: the
            // list keeps the periodic images of build time), then compare with brute force.
            let mx: Vec<f64> = (0..n).map(|k| xs[k] + 0.999 * f64::from(skin[k]) * angle[k].cos()).collect();
            let my: Vec<f64> = (0..n).map(|k| ys[k] + 0.999 * f64::from(skin[k]) * angle[k].sin()).collect();
            for i in 0..n {
                let mut got = vec![];
                list.for_each(i, &mx, &my, radius * radius, |j, _, _, _| got.push(j));
                got.sort();
                let want: Vec<usize> = brute(&mx, &my, per, i, radius).into_iter().map(|t| t.0).collect();
                prop_assert_eq!(&got, &want, "moved particle {}", i);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        /// Cross lists (query points anywhere, also outside the cloud's box) match brute force.
        #[test]
        fn cross_list_matches_brute_force(
            pts in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0), 1..200),
            q in prop::collection::vec((-0.5f64..1.5, -0.5f64..1.5), 1..100),
            radius in 0.05f64..0.3, periodic_x in proptest::bool::ANY,
        ) {
            let per = Periodicity { x: periodic_x.then_some((0.0, 1.0)), y: None };
            let q = q.into_iter().map(|(a, b)| (Periodicity::wrap(per.x, a), b)).collect();
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            check_cross(x, y, q, per, radius);
        }

        /// Same neighbour set and offsets as brute force on open random clouds.
        #[test]
        fn open_cloud_matches_brute_force(
            pts in prop::collection::vec((-1.0f64..2.0, -0.5f64..0.7), 1..300),
            radius in 0.05f64..0.6, skin in 0.0f64..0.1,
        ) {
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            check(x, y, Periodicity::default(), radius, skin);
        }

        /// Same neighbour set and minimum-image offsets on periodic clouds (x, y or both).
        #[test]
        fn periodic_cloud_matches_brute_force(
            pts in prop::collection::vec((0.0f64..1.0, 0.0f64..1.0), 1..300),
            radius in 0.02f64..0.3, which in 0usize..3, ly in 0.5f64..2.0,
        ) {
            let per = Periodicity {
                x: if which != 1 { Some((0.0, 1.0)) } else { None },
                y: if which != 0 { Some((-0.25, -0.25 + ly)) } else { None },
            };
            let x: Vec<f64> = pts.iter().map(|p| p.0).collect();
            let y: Vec<f64> = pts.iter().map(|p| Periodicity::wrap(per.y, -0.25 + p.1 * ly)).collect();
            // Only periods of ≥ 3 cells are legal; shrink the radius otherwise.
            let r = radius.min(ly / 3.01).min(1.0 / 3.01);
            check(x, y, per, r, 0.0);
        }
    }
}
