//! The δ-SPH right-hand side (SPEC §3), as plain per-particle functions ("local dynamics") and
//! one execution layer that runs them in parallel over particles.
//!
//! Every function here is a *gather*: particle i sums over its own neighbours and writes only
//! its own outputs, so the result does not depend on the number of threads.
//!
//! The fields a particle reads from its neighbours at one Runge–Kutta stage are packed in one
//! 64-byte record per particle ([`StageParticle`]): the pair loop then touches one cache line
//! and makes one bounds check per neighbour. The particle state itself stays in structure of
//! arrays ([`crate::Particles`]).
//!
//! The pair loops gather [`LANES`] listed neighbours at a time into a [`Block`] of lane
//! arrays and evaluate the pair terms ([`pressure_pair`], [`velocity_projection`],
//! [`delta_psi`], [`viscous_pi`], with the branch-free kernel gradient
//! [`marea_kernels::Kernel::f_lane`]) on whole arrays, so that they compile to SIMD
//! instructions; [`crate::simd`] runs them with AVX2 where the CPU has it. The fluid and
//! ghost neighbours go through the same block functions. Lane sums are added in a fixed order,
//! so each particle's result is independent of the number of threads.

use crate::ghosts::{GhostPairs, LoadSums, SolidLoad};
use crate::simd::{Avx2, Isa, PerParticle};
use marea_kernels::Kernel;
use marea_neighbours::{NeighbourList, Positioned};
use rayon::prelude::*;

/// The fields of one particle at one Runge–Kutta stage, as its neighbours read them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(64))]
pub struct StageParticle {
    /// Position x (m).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Density (kg/m³).
    pub rho: f64,
    /// Volume V = m/ρ (m²).
    pub vol: f64,
    /// Velocity x (m/s).
    pub u: f64,
    /// Velocity y (m/s).
    pub v: f64,
    /// Renormalised density gradient, x (kg/m⁴), filled by the gradient pass when δ > 0.
    pub gx: f64,
    /// Renormalised density gradient, y (kg/m⁴).
    pub gy: f64,
}

impl Positioned for StageParticle {
    #[inline(always)]
    fn position(&self) -> [f64; 2] {
        [self.x, self.y]
    }
}

/// Constants of the right-hand side.
#[derive(Clone, Copy, Debug)]
pub struct RhsConstants {
    /// ρ0 (kg/m³).
    pub rho0: f64,
    /// c0² (m²/s²).
    pub c02: f64,
    /// Background pressure (Pa).
    pub pb: f64,
    /// ρ0 ν (Pa s).
    pub mu: f64,
    /// δ h c0 (m²/s).
    pub delta_hc0: f64,
    /// Body force (m/s²).
    pub g: [f64; 2],
    /// Square of the kernel support radius (m²).
    pub support2: f64,
    /// Regularisation of 1/r² in the viscous term, (0.01 h)² (m²).
    pub eps2: f64,
    /// The viscous weight `w(r) = visc_a/(r² + ε²) + visc_b` of [`viscous_pi`]:
    /// `visc_a` (dimensionless) is 8 for [`crate::ViscousTerm::MonaghanGingold`], else 0.
    pub visc_a: f64,
    /// `visc_b` (1/m²): K′/h² for [`crate::ViscousTerm::CentralSmooth`], else 0.
    pub visc_b: f64,
}

/// Determinant below which the renormalisation matrix L_i is not inverted and the plain
/// gradient is used instead (SPEC §3: never divide by a vanishing determinant). In the bulk the
/// moment matrix is the identity (det 1); at a flat free surface about I/2 (det 1/4); at a
/// right-angled corner about I/4 (det 1/16); a splash particle with one neighbour has det 0.
pub const L_DET_MIN: f64 = 1e-3;

/// Neighbours gathered per block of a pair loop: the lane arrays of [`Block`] (four f64, one
/// AVX2 register; see [`crate::simd`]).
pub const LANES: usize = 4;

/// The fields a pair loop reads of a neighbour (fluid particle or ghost).
pub trait PairFields: Positioned + Sized {
    /// `[ρ, V, u, v, ⟨∇ρ⟩_x, ⟨∇ρ⟩_y, u_visc, v_visc]`: density (kg/m³), volume (m²),
    /// velocity of the continuity and pressure sums (m/s), density gradient (kg/m⁴) and
    /// velocity of the viscous sums (m/s; the same velocity for a fluid particle).
    fn pair_fields(&self) -> [f64; 8];

    /// The block of the full chunk of [`LANES`] entries `en` (default: lane by lane).
    #[inline(always)]
    fn full_block(
        nl: &NeighbourList,
        data: &[Self],
        en: &[u32],
        xi: f64,
        yi: f64,
        _wide: Option<Avx2>,
    ) -> Block {
        gather_lanes(nl, data, en, xi, yi)
    }
}

/// A block gathered lane by lane from the entries `en` (at most [`LANES`]); missing lanes
/// stay zero.
#[inline(always)]
fn gather_lanes<T: PairFields>(
    nl: &NeighbourList,
    data: &[T],
    en: &[u32],
    xi: f64,
    yi: f64,
) -> Block {
    let mut b = Block::default();
    for (l, &e) in en.iter().enumerate() {
        let (j, sx, sy) = nl.decode(e);
        let d = &data[j];
        let [x, y] = d.position();
        let [rho, vol, u, v, gx, gy, uv, vv] = d.pair_fields();
        b.dx[l] = xi - (x + sx);
        b.dy[l] = yi - (y + sy);
        b.rho[l] = rho;
        b.vol[l] = vol;
        b.u[l] = u;
        b.v[l] = v;
        b.gx[l] = gx;
        b.gy[l] = gy;
        b.uv[l] = uv;
        b.vv[l] = vv;
    }
    b
}

impl PairFields for StageParticle {
    #[inline(always)]
    fn pair_fields(&self) -> [f64; 8] {
        [
            self.rho, self.vol, self.u, self.v, self.gx, self.gy, self.u, self.v,
        ]
    }

    /// With AVX2: the four records are loaded whole and transposed
    /// ([`crate::simd::transpose_records`]).
    #[inline(always)]
    fn full_block(
        nl: &NeighbourList,
        data: &[Self],
        en: &[u32],
        xi: f64,
        yi: f64,
        wide: Option<Avx2>,
    ) -> Block {
        #[cfg(target_arch = "x86_64")]
        if let Some(w) = wide {
            let e: [(usize, f64, f64); LANES] = std::array::from_fn(|l| nl.decode(en[l]));
            let r = crate::simd::transpose_records(w, std::array::from_fn(|l| &data[e[l].0]));
            // r: x, y, ρ, V, u, v, ⟨∇ρ⟩_x, ⟨∇ρ⟩_y
            return Block {
                dx: std::array::from_fn(|l| xi - (r[0][l] + e[l].1)),
                dy: std::array::from_fn(|l| yi - (r[1][l] + e[l].2)),
                rho: r[2],
                vol: r[3],
                u: r[4],
                v: r[5],
                gx: r[6],
                gy: r[7],
                uv: r[4],
                vv: r[5],
            };
        }
        let _ = wide;
        gather_lanes(nl, data, en, xi, yi)
    }
}

impl PairFields for crate::ghosts::GhostParticle {
    #[inline(always)]
    fn pair_fields(&self) -> [f64; 8] {
        [
            self.rho,
            self.vol,
            self.u,
            self.v,
            self.gx,
            self.gy,
            self.u_visc,
            self.v_visc,
        ]
    }
}

/// Up to [`LANES`] listed neighbours of one particle, as arrays: `dx, dy` = r_i − r_j (m)
/// and the [`PairFields`]. Lanes past the end of the row hold zeros: zero volume, so every
/// term of theirs vanishes (each term carries the factor F V_j). Neighbours beyond the
/// support are not filtered here: [`Kernel::f_lane`] is 0 for them.
#[derive(Clone, Copy, Default)]
pub struct Block {
    /// x_i − x_j (m).
    pub dx: [f64; LANES],
    /// y_i − y_j (m).
    pub dy: [f64; LANES],
    /// ρ_j (kg/m³).
    pub rho: [f64; LANES],
    /// V_j (m²).
    pub vol: [f64; LANES],
    /// u_j (m/s).
    pub u: [f64; LANES],
    /// v_j (m/s).
    pub v: [f64; LANES],
    /// ⟨∇ρ⟩_j x (kg/m⁴).
    pub gx: [f64; LANES],
    /// ⟨∇ρ⟩_j y (kg/m⁴).
    pub gy: [f64; LANES],
    /// Viscous velocity of j, x (m/s).
    pub uv: [f64; LANES],
    /// Viscous velocity of j, y (m/s).
    pub vv: [f64; LANES],
}

/// The blocks of the list row `row` of a particle at `(xi, yi)`, the neighbours read from
/// `data` (sorted order of the list's build), in the row's order; `wide` as in
/// [`PerParticle::run`].
#[inline(always)]
pub fn blocks<'a, T: PairFields>(
    row: &'a [u32],
    nl: &'a NeighbourList,
    data: &'a [T],
    xi: f64,
    yi: f64,
    wide: Option<Avx2>,
) -> Blocks<'a, T> {
    Blocks {
        chunks: row.chunks(LANES),
        nl,
        data,
        xi,
        yi,
        wide,
    }
}

/// Iterator of [`Block`]s, see [`blocks`].
pub struct Blocks<'a, T> {
    chunks: std::slice::Chunks<'a, u32>,
    nl: &'a NeighbourList,
    data: &'a [T],
    xi: f64,
    yi: f64,
    wide: Option<Avx2>,
}

impl<T: PairFields> Iterator for Blocks<'_, T> {
    type Item = Block;
    #[inline(always)]
    fn next(&mut self) -> Option<Block> {
        let chunk = self.chunks.next()?;
        Some(if chunk.len() == LANES {
            T::full_block(self.nl, self.data, chunk, self.xi, self.yi, self.wide)
        } else {
            gather_lanes(self.nl, self.data, chunk, self.xi, self.yi)
        })
    }
}

/// Sum of the lanes in a fixed order.
#[inline(always)]
fn hsum(a: [f64; LANES]) -> f64 {
    let mut w = a;
    let mut n = LANES;
    while n > 1 {
        n /= 2;
        for l in 0..n {
            w[l] += w[l + n];
        }
    }
    w[0]
}

/// Pressure factor of a pair, `p_i + p_j = c0² (ρ_i + ρ_j) + 2 (p_b − c0² ρ0)` (Pa) with
/// the linear state equation `p = c0² (ρ − ρ0) + p_b` (SPEC §1, §3), for the momentum sum
/// `−(1/ρ_i) Σ_j (p_j + p_i) ∇_iW_ij V_j` (Antuono et al. 2010, eq. 5).
#[inline(always)]
pub fn pressure_pair(c: &RhsConstants, rho_i: f64, rho_j: f64) -> f64 {
    c.c02 * (rho_i + rho_j) + 2.0 * (c.pb - c.c02 * c.rho0)
}

/// `(u_j − u_i)·r_ij` (m²/s): with F V_j, the pair's term of the divergence in the
/// continuity equation and of the viscous sums.
#[inline(always)]
pub fn velocity_projection(du: f64, dv: f64, dx: f64, dy: f64) -> f64 {
    du * dx + dv * dy
}

/// δ-term numerator of a pair (Antuono et al. 2010, eq. 8; SPEC §3), with `r_ij = r_i − r_j`:
/// `ψ_ij = 2(ρ_j − ρ_i) − (⟨∇ρ⟩_i + ⟨∇ρ⟩_j)·(r_j − r_i)` (kg/m³); the pair adds `ψ_ij F V_j`.
#[inline(always)]
pub fn delta_psi(rho_i: f64, rho_j: f64, gx_sum: f64, gy_sum: f64, dx: f64, dy: f64) -> f64 {
    2.0 * (rho_j - rho_i) + gx_sum * dx + gy_sum * dy
}

/// Viscous factor of a pair, `π_ij = w(r) (u_j − u_i)·(r_j − r_i) = −w(r) ur` (1/s), from
/// `ur = (u_j − u_i)·r_ij`, with `w = a/(r² + ε²) + b` ([`RhsConstants::visc_a`],
/// [`RhsConstants::visc_b`]): Monaghan–Gingold (1983; SPEC §3, K = 2(n + 2) = 8 in 2D,
/// `ε² = (0.01 h)²` keeps coincident particles finite) or the smooth central weight of
/// [`crate::ViscousTerm::CentralSmooth`].
#[inline(always)]
pub fn viscous_pi(ur: f64, r2: f64, c: &RhsConstants) -> f64 {
    // Written so that Monaghan–Gingold (b = 0) rounds as −8 ur/(r² + ε²) always did.
    -c.visc_a * ur / (r2 + c.eps2) - c.visc_b * ur
}

/// The weight `K′/h²` (1/m²) of [`crate::ViscousTerm::CentralSmooth`] for kernel `k`:
/// `K′/h² = −2 / ∫F(r) x²y² dA = −8 / (π ∫₀^R F(r) r⁵ dr)` over the support R, so that a shear
/// u = (u(y), 0) gives Σ π_ij F x_ij V_j → u″ as the Monaghan–Gingold sum does in the
/// continuum (`∫F x²y²/r² dA = −1/4` with K = 8). The radial integral by composite Simpson
/// over 4096 intervals (F is smooth inside the support: error ≪ 1e-10).
pub fn central_smooth_weight<K: Kernel>(k: &K) -> f64 {
    let r_max = k.support();
    let n = 4096;
    let h = r_max / n as f64;
    // The support's last point is outside (F = 0 at r ≥ R): take F's limit from inside.
    let g = |r: f64| {
        let r = r.min(r_max * (1.0 - 1e-12));
        k.f(r * r) * r.powi(5)
    };
    let mut sum = g(0.0) + g(r_max);
    for i in 1..n {
        sum += g(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    let integral = sum * h / 3.0;
    -8.0 / (std::f64::consts::PI * integral)
}

/// K′ of [`central_smooth_weight`] for a kernel family (dimensionless: the weight is K′/h² at
/// any h), computed once per family and kept, so that a right-hand-side evaluation does not
/// redo the quadrature.
pub fn central_smooth_k(kind: marea_kernels::KernelKind) -> f64 {
    use marea_kernels::KernelKind;
    use std::sync::OnceLock;
    static GAUSSIAN: OnceLock<f64> = OnceLock::new();
    static WENDLAND: OnceLock<f64> = OnceLock::new();
    let (cell, k): (_, fn() -> f64) = match kind {
        KernelKind::Gaussian => (&GAUSSIAN, || {
            central_smooth_weight(&marea_kernels::Gaussian::new(1.0))
        }),
        KernelKind::WendlandC2 => (&WENDLAND, || {
            central_smooth_weight(&marea_kernels::WendlandC2::new(1.0))
        }),
    };
    *cell.get_or_init(k)
}

/// Moment sums of the renormalised gradient over one block: `[m_xx, m_xy, m_yy]` of
/// `Σ (r_j − r_i) ⊗ ∇_iW_ij V_j` and `[g_x, g_y]` of `Σ (ρ_j − ρ_i) ∇_iW_ij V_j`, lane-wise.
#[inline(always)]
fn gradient_block<K: Kernel>(acc: &mut [[f64; LANES]; 5], b: &Block, rho_i: f64, k: &K) {
    for l in 0..LANES {
        let (dx, dy) = (b.dx[l], b.dy[l]);
        let fv = k.f_lane(dx * dx + dy * dy) * b.vol[l];
        // (r_j − r_i) ⊗ ∇_iW_ij V_j = −F V (r_ij ⊗ r_ij)
        let (fdx, fdy) = (fv * dx, fv * dy);
        acc[0][l] -= fdx * dx;
        acc[1][l] -= fdx * dy;
        acc[2][l] -= fdy * dy;
        let d = b.rho[l] - rho_i;
        acc[3][l] += d * fdx;
        acc[4][l] += d * fdy;
    }
}

/// The fields of particle i its pair terms read.
struct PairSelf {
    u: f64,
    v: f64,
    rho: f64,
    gx: f64,
    gy: f64,
}

/// The pair terms of [`rates_at`] over one block, lane-wise into `acc`:
/// `[div, diff, ax, ay, vx, vy, vdiss]` = Σ (u_j − u_i)·r_ij F V_j, Σ ψ_ij F V_j,
/// Σ (p_i + p_j) F r_ij V_j (x, y), Σ π_ij F r_ij V_j (x, y), Σ π_ij F (u_j − u_i)·r_ij V_j.
#[inline(always)]
fn rates_block<K: Kernel, const VISC: bool, const DELTA: bool>(
    acc: &mut [[f64; LANES]; 7],
    b: &Block,
    me: &PairSelf,
    k: &K,
    c: &RhsConstants,
) {
    for l in 0..LANES {
        let (dx, dy) = (b.dx[l], b.dy[l]);
        let r2 = dx * dx + dy * dy;
        let fv = k.f_lane(r2) * b.vol[l];
        let ur = velocity_projection(b.u[l] - me.u, b.v[l] - me.v, dx, dy);
        acc[0][l] += fv * ur;
        let psum = pressure_pair(c, me.rho, b.rho[l]) * fv;
        acc[2][l] += psum * dx;
        acc[3][l] += psum * dy;
        if DELTA {
            let psi = delta_psi(me.rho, b.rho[l], me.gx + b.gx[l], me.gy + b.gy[l], dx, dy);
            acc[1][l] += psi * fv;
        }
        if VISC {
            let urv = velocity_projection(b.uv[l] - me.u, b.vv[l] - me.v, dx, dy);
            let pi_f = viscous_pi(urv, r2, c) * fv;
            acc[4][l] += pi_f * dx;
            acc[5][l] += pi_f * dy;
            acc[6][l] += pi_f * urv;
        }
    }
}

/// Renormalised density gradient of particle `i` (Antuono et al. 2010, eq. 8; SPEC §3):
/// `⟨∇ρ⟩_i^L = L_i Σ_j (ρ_j − ρ_i) ∇_iW_ij V_j`, `L_i = [Σ_j (r_j − r_i) ⊗ ∇_iW_ij V_j]⁻¹`,
/// with the plain gradient where det(L_i⁻¹) < [`L_DET_MIN`]. The sums run over the fluid
/// neighbours and, when given, the ghosts (SPEC §4 item 5). `wide` as in
/// [`PerParticle::run`] (`None` outside an AVX2 task).
#[inline(always)]
pub fn density_gradient_at<K: Kernel>(
    i: usize,
    s: &[StageParticle],
    nl: &NeighbourList,
    ghosts: Option<GhostPairs<'_>>,
    k: &K,
    wide: Option<Avx2>,
) -> [f64; 2] {
    let pi = s[i];
    let rho_i = pi.rho;
    let mut acc = [[0.0; LANES]; 5];
    for b in blocks(nl.row(i), nl, s, pi.x, pi.y, wide) {
        gradient_block(&mut acc, &b, rho_i, k);
    }
    if let Some(g) = ghosts {
        for b in blocks(g.list.row(i), g.list, g.ghosts, pi.x, pi.y, wide) {
            gradient_block(&mut acc, &b, rho_i, k);
        }
    }
    let [mxx, mxy, myy, gx, gy] = acc.map(hsum);
    let det = mxx * myy - mxy * mxy;
    if det > L_DET_MIN {
        let inv = 1.0 / det;
        [(myy * gx - mxy * gy) * inv, (-mxy * gx + mxx * gy) * inv]
    } else {
        [gx, gy]
    }
}

/// Time derivatives of one particle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ParticleRates {
    /// Dρ/Dt (kg/m³/s).
    pub drho: f64,
    /// Du/Dt (m/s²).
    pub du: f64,
    /// Dv/Dt (m/s²).
    pub dv: f64,
    /// De/Dt (W/kg).
    pub de: f64,
    /// Power terms of particle i (W/m), only computed with `ENERGY` (else 0); see
    /// [`ParticlePowers`].
    pub power: ParticlePowers,
    /// The sums of particle i over its ghost neighbours alone (0 without ghosts), the part
    /// of `drho, du, dv` the solids contribute: `[div, ax, ay, vx, vy]` =
    /// `Σ_s (u_s − u_i)·r_is F V_s` (divergence velocity), `Σ_s (p_i + p_s) F r_is V_s`
    /// (x, y) and `Σ_s π_is F r_is V_s` (x, y; viscous velocity). The solids' loads are
    /// summed from them in the same pass ([`crate::ghosts::LoadSums`]).
    pub ghost: [f64; 5],
}

/// Contributions of particle i to the powers of the discrete energy balance (SPEC §7;
/// Antuono, Marrone, Colagrossi & Bouscasse 2015, CMAME 289, eqs 20–25): with
/// `dE/dt = Σ_i m_i u_i·(Du_i/Dt − g) + Σ_i m_i (p_i/ρ_i²) Dρ_i/Dt`, each part of the
/// rates is multiplied by its conjugate (m_i = ρ_i V_i). Fluid–fluid pairs only; the
/// fluid–ghost power is computed per solid with the loads ([`crate::SolidLoad`]), except the
/// δ-term, whose ghost pairs are in `delta`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ParticlePowers {
    /// Viscous power of the fluid neighbours, `m_i u_i·(ρ0ν/ρ_i) Σ_j∈fluid π_ij ∇_iW_ij V_j`;
    /// summed over i it is `P_V = −(ρ0ν/2) Σ_i Σ_j π_ij (u_j − u_i)·∇_iW_ij V_i V_j ≤ 0`.
    pub viscous: f64,
    /// δ-term power `P_δ,i = m_i (p_i/ρ_i²) δ h c0 Σ_j ψ_ij (r_j − r_i)·∇_iW_ij/|r_ij|² V_j`
    /// (fluid and ghost neighbours).
    pub delta: f64,
    /// Pressure power of the fluid neighbours, momentum and continuity together:
    /// `−V_i u_i·Σ_j (p_i + p_j) ∇_iW_ij V_j − V_i p_i Σ_j (u_j − u_i)·∇_iW_ij V_j`; its sum over
    /// the fluid vanishes by antisymmetry (reported as a round-off check).
    pub pressure: f64,
}

/// δ-SPH rates of particle `i` (SPEC §3; Antuono et al. 2010 eq. 5, Marrone et al. 2011):
///
/// * `Dρ_i/Dt = −ρ_i Σ_j (u_j − u_i)·∇_iW_ij V_j + δ h c0 Σ_j ψ_ij (r_j − r_i)·∇_iW_ij/|r_ij|² V_j`,
///   `ψ_ij = 2(ρ_j − ρ_i) − (⟨∇ρ⟩_i + ⟨∇ρ⟩_j)·(r_j − r_i)`;
/// * `Du_i/Dt = −(1/ρ_i) Σ_j (p_j + p_i) ∇_iW_ij V_j + g + (ρ0 ν/ρ_i) Σ_j π_ij ∇_iW_ij V_j`,
///   `π_ij = 8 (u_j − u_i)·(r_j − r_i)/|r_ij|²` (Monaghan & Gingold 1983);
/// * `De_i/Dt = −(p_i/ρ_i) Σ_j (u_j − u_i)·∇_iW_ij V_j
///   + (ρ0 ν/(2ρ_i)) Σ_j π_ij (u_j − u_i)·∇_iW_ij V_j`.
///
/// `VISC` and `DELTA` compile out the viscous and δ sums when the scene does not use them;
/// `ENERGY` adds the particle's [`ParticlePowers`] (compiled out when energy is not asked).
/// With `∇_iW_ij = F r_ij`, `(r_j − r_i)·∇_iW_ij/|r_ij|² = −F`.
///
/// Ghosts (when given) enter every sum as neighbours (SPEC §4 item 5), with their
/// divergence velocity in the continuity and energy-compression sums and their viscous
/// velocity in the viscous sums (De Leffe et al. 2011).
#[inline(always)]
pub fn rates_at<K: Kernel, const VISC: bool, const DELTA: bool, const ENERGY: bool>(
    i: usize,
    s: &[StageParticle],
    nl: &NeighbourList,
    ghosts: Option<GhostPairs<'_>>,
    k: &K,
    c: &RhsConstants,
    wide: Option<Avx2>,
) -> ParticleRates {
    let pi = s[i];
    let (ui, vi, rho_i) = (pi.u, pi.v, pi.rho);
    let p_i = c.c02 * (rho_i - c.rho0) + c.pb;
    // Lane sums: div Σ (u_j − u_i)·r_ij F V_j; diff Σ ψ_ij F V_j; ax, ay Σ (p_i + p_j) F r_ij V_j;
    // vx, vy Σ π F r_ij V_j; vdiss Σ π F (u_j − u_i)·r_ij V_j.
    let mut acc = [[0.0; LANES]; 7];
    let me = PairSelf {
        u: ui,
        v: vi,
        rho: rho_i,
        gx: pi.gx,
        gy: pi.gy,
    };
    for b in blocks(nl.row(i), nl, s, pi.x, pi.y, wide) {
        rates_block::<K, VISC, DELTA>(&mut acc, &b, &me, k, c);
    }
    // The fluid–fluid parts, for the powers.
    let [div_f, _, ax_f, ay_f, vx_f, vy_f, _] = acc.map(hsum);
    let [mut div, mut diff, mut ax, mut ay, mut vx, mut vy, mut vdiss] = acc.map(hsum);
    let mut ghost = [0.0; 5];
    if let Some(g) = ghosts {
        let mut ga = [[0.0; LANES]; 7];
        for b in blocks(g.list.row(i), g.list, g.ghosts, pi.x, pi.y, wide) {
            rates_block::<K, VISC, DELTA>(&mut ga, &b, &me, k, c);
        }
        let gs = ga.map(hsum);
        ghost = [gs[0], gs[2], gs[3], gs[4], gs[5]];
        div += gs[0];
        diff += gs[1];
        ax += gs[2];
        ay += gs[3];
        vx += gs[4];
        vy += gs[5];
        vdiss += gs[6];
    }
    let inv_rho = 1.0 / rho_i;
    let mut drho = -rho_i * div;
    if DELTA {
        drho -= c.delta_hc0 * diff;
    }
    let mut du = -ax * inv_rho + c.g[0];
    let mut dv = -ay * inv_rho + c.g[1];
    let mut de = -p_i * inv_rho * div;
    if VISC {
        let f = c.mu * inv_rho;
        du += f * vx;
        dv += f * vy;
        de += 0.5 * f * vdiss;
    }
    let mut power = ParticlePowers::default();
    if ENERGY {
        let vol_i = pi.vol;
        power.pressure = -vol_i * (ui * ax_f + vi * ay_f) - vol_i * p_i * div_f;
        if VISC {
            power.viscous = c.mu * vol_i * (ui * vx_f + vi * vy_f);
        }
        if DELTA {
            power.delta = -vol_i * p_i * inv_rho * c.delta_hc0 * diff;
        }
    }
    ParticleRates {
        drho,
        du,
        dv,
        de,
        power,
        ghost,
    }
}

/// Output arrays of the right-hand side (sorted order).
#[derive(Clone, Debug, Default)]
pub struct Rates {
    /// Dρ/Dt (kg/m³/s).
    pub drho: Vec<f64>,
    /// Du/Dt (m/s²).
    pub du: Vec<f64>,
    /// Dv/Dt (m/s²).
    pub dv: Vec<f64>,
    /// De/Dt (W/kg).
    pub de: Vec<f64>,
    /// Per-particle powers, filled only when [`evaluate`] is asked for energy (else empty).
    pub power: Vec<ParticlePowers>,
}

impl Rates {
    /// Resizes all arrays to `n` (no allocation when already that size); the power array is
    /// sized only when `energy` is set.
    pub fn resize(&mut self, n: usize, energy: bool) {
        self.drho.resize(n, 0.0);
        self.du.resize(n, 0.0);
        self.dv.resize(n, 0.0);
        self.de.resize(n, 0.0);
        if energy {
            self.power.resize(n, ParticlePowers::default());
        }
    }

    /// Sums the per-particle powers in particle order (so the sum does not depend on the
    /// number of threads; three additions per particle, no allocation):
    /// `[P_V, P_δ, P_p,fluid]` (W/m).
    pub fn power_sums(&self) -> [f64; 3] {
        self.power.iter().fold([0.0; 3], |a, p| {
            [a[0] + p.viscous, a[1] + p.delta, a[2] + p.pressure]
        })
    }
}

/// Execution layer: evaluates the whole right-hand side in parallel over particles.
///
/// `s` holds the stage fields (its `gx, gy` are overwritten when δ > 0 and `gradient` is
/// set; without `gradient` the δ-term reads the gradients already in `s`). The gradient pass
/// uses `out.du`, `out.dv` as scratch before the main pass overwrites them. `ghosts`: the
/// fluid→ghost pairs of the stage, if the scene has solids. `energy`: also fill `out.power`
/// (which must then be sized, see [`Rates::resize`]). `loads`: with `ghosts`, also sum the
/// solids' loads of the stage in the same pass ([`LoadSums`]).
#[allow(clippy::too_many_arguments)]
pub fn evaluate<K: Kernel>(
    s: &mut [StageParticle],
    nl: &NeighbourList,
    ghosts: Option<GhostPairs<'_>>,
    k: &K,
    c: &RhsConstants,
    out: &mut Rates,
    energy: bool,
    gradient: bool,
    loads: Option<LoadSums<'_>>,
) {
    let isa = Isa::detect();
    let delta = c.delta_hc0 != 0.0;
    if delta && gradient {
        {
            let sr: &[StageParticle] = s;
            let task = GradientTask {
                s: sr,
                nl,
                ghosts,
                k,
            };
            out.du
                .par_iter_mut()
                .zip(out.dv.par_iter_mut())
                .enumerate()
                .for_each(|(i, (gx, gy))| {
                    let g = isa.run(&task, i);
                    *gx = g[0];
                    *gy = g[1];
                });
        }
        s.par_iter_mut()
            .zip(out.du.par_iter().zip(out.dv.par_iter()))
            .for_each(|(p, (&gx, &gy))| {
                p.gx = gx;
                p.gy = gy;
            });
    }
    let s: &[StageParticle] = s;
    let loads = loads.filter(|_| ghosts.is_some());
    match (c.mu != 0.0, delta, energy) {
        (true, true, false) => run::<K, true, true, false>(s, nl, ghosts, k, c, out, loads),
        (true, false, false) => run::<K, true, false, false>(s, nl, ghosts, k, c, out, loads),
        (false, true, false) => run::<K, false, true, false>(s, nl, ghosts, k, c, out, loads),
        (false, false, false) => run::<K, false, false, false>(s, nl, ghosts, k, c, out, loads),
        (true, true, true) => run::<K, true, true, true>(s, nl, ghosts, k, c, out, loads),
        (true, false, true) => run::<K, true, false, true>(s, nl, ghosts, k, c, out, loads),
        (false, true, true) => run::<K, false, true, true>(s, nl, ghosts, k, c, out, loads),
        (false, false, true) => run::<K, false, false, true>(s, nl, ghosts, k, c, out, loads),
    }
}

/// Particles per chunk of the pass that also sums the loads: each chunk sums its own
/// partial loads, added in chunk order afterwards (independent of the thread count).
const LOAD_CHUNK: usize = 256;

/// The rates pass: [`rates_at`] for every particle into `out` (and `out.power` with
/// `ENERGY`); with `loads`, over fixed chunks that also sum the solids' loads.
fn run<K: Kernel, const VISC: bool, const DELTA: bool, const ENERGY: bool>(
    s: &[StageParticle],
    nl: &NeighbourList,
    ghosts: Option<GhostPairs<'_>>,
    k: &K,
    c: &RhsConstants,
    out: &mut Rates,
    loads: Option<LoadSums<'_>>,
) {
    if ENERGY {
        assert_eq!(out.power.len(), s.len(), "Rates::resize(n, true) first");
    }
    let isa = Isa::detect();
    let task = RatesTask::<K, VISC, DELTA, ENERGY> {
        s,
        nl,
        ghosts,
        k,
        c,
    };
    let Rates {
        drho,
        du,
        dv,
        de,
        power,
    } = out;
    // Without energy the power array is not sized: its chunks are empty.
    let power: &mut [ParticlePowers] = if ENERGY { power } else { &mut [] };
    let Some((g, l)) = ghosts.zip(loads) else {
        let write = |i: usize, (drho, du, dv, de): (&mut f64, &mut f64, &mut f64, &mut f64)| {
            let r = isa.run(&task, i);
            *drho = r.drho;
            *du = r.du;
            *dv = r.dv;
            *de = r.de;
            r
        };
        if ENERGY {
            (
                drho.par_iter_mut(),
                du.par_iter_mut(),
                dv.par_iter_mut(),
                de.par_iter_mut(),
                power.par_iter_mut(),
            )
                .into_par_iter()
                .enumerate()
                .for_each(|(i, (a, b, c, d, pw))| *pw = write(i, (a, b, c, d)).power);
        } else {
            (
                drho.par_iter_mut(),
                du.par_iter_mut(),
                dv.par_iter_mut(),
                de.par_iter_mut(),
            )
                .into_par_iter()
                .enumerate()
                .for_each(|(i, o)| {
                    write(i, o);
                });
        }
        return;
    };
    let nb = l.centres.len();
    let chunks = s.len().div_ceil(LOAD_CHUNK);
    l.partial.clear();
    l.partial.resize(chunks * nb.max(1), SolidLoad::default());
    let (mass, centres) = (l.mass, l.centres);
    let body = |ch: usize,
                (drho, du, dv, de): (&mut [f64], &mut [f64], &mut [f64], &mut [f64]),
                pw: &mut [ParticlePowers],
                acc: &mut [SolidLoad]| {
        let i0 = ch * LOAD_CHUNK;
        for o in 0..drho.len() {
            let i = i0 + o;
            let r = isa.run(&task, i);
            drho[o] = r.drho;
            du[o] = r.du;
            dv[o] = r.dv;
            de[o] = r.de;
            if ENERGY {
                pw[o] = r.power;
            }
            // (Nothing for a particle without ghost neighbours.)
            crate::ghosts::add_particle_load(i, s, mass[i], &r.ghost, g, k, c, centres, acc);
        }
    };
    let rows = (
        drho.par_chunks_mut(LOAD_CHUNK),
        du.par_chunks_mut(LOAD_CHUNK),
        dv.par_chunks_mut(LOAD_CHUNK),
        de.par_chunks_mut(LOAD_CHUNK),
        l.partial.par_chunks_mut(nb.max(1)),
    );
    if ENERGY {
        (
            rows.0,
            rows.1,
            rows.2,
            rows.3,
            rows.4,
            power.par_chunks_mut(LOAD_CHUNK),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(ch, (a, b, c, d, acc, pw))| body(ch, (a, b, c, d), pw, acc));
    } else {
        rows.into_par_iter()
            .enumerate()
            .for_each(|(ch, (a, b, c, d, acc))| body(ch, (a, b, c, d), &mut [], acc));
    }
    l.out.clear();
    l.out.resize(nb, SolidLoad::default());
    for row in l.partial.chunks(nb.max(1)) {
        for (x, y) in l.out.iter_mut().zip(row) {
            x.add_scaled(y, 1.0);
        }
    }
}

/// [`density_gradient_at`] as a [`PerParticle`] task.
struct GradientTask<'a, K> {
    s: &'a [StageParticle],
    nl: &'a NeighbourList,
    ghosts: Option<GhostPairs<'a>>,
    k: &'a K,
}

impl<K: Kernel> PerParticle for GradientTask<'_, K> {
    type Out = [f64; 2];
    #[inline(always)]
    fn run(&self, i: usize, wide: Option<Avx2>) -> [f64; 2] {
        density_gradient_at(i, self.s, self.nl, self.ghosts, self.k, wide)
    }
}

/// [`rates_at`] as a [`PerParticle`] task.
struct RatesTask<'a, K, const VISC: bool, const DELTA: bool, const ENERGY: bool> {
    s: &'a [StageParticle],
    nl: &'a NeighbourList,
    ghosts: Option<GhostPairs<'a>>,
    k: &'a K,
    c: &'a RhsConstants,
}

impl<K: Kernel, const VISC: bool, const DELTA: bool, const ENERGY: bool> PerParticle
    for RatesTask<'_, K, VISC, DELTA, ENERGY>
{
    type Out = ParticleRates;
    #[inline(always)]
    fn run(&self, i: usize, wide: Option<Avx2>) -> ParticleRates {
        rates_at::<K, VISC, DELTA, ENERGY>(i, self.s, self.nl, self.ghosts, self.k, self.c, wide)
    }
}
