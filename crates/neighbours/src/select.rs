//! The distance test of a list build, four candidates at a time: the one module of this
//! crate with `unsafe` code.
//!
//! A list build tests every particle of the nine cells around a particle (or query point)
//! and keeps about one in three. [`select`] takes one contiguous run of candidates (the
//! three cells of a grid row) and appends the indices of those within the listing radius to
//! a row buffer. On a CPU with AVX2 it tests four candidates per instruction and packs the
//! hits with one byte shuffle from a 16-entry table (`_mm_shuffle_epi8`), advancing the row's
//! cursor by the hits' count; elsewhere (or with `MAREA_SIMD=portable`) a branch-free scalar
//! loop does the same. Both compute `(x_i − (x_j + s_x))² + (y_i − (y_j + s_y))² < r²` with
//! the same operations in the same order (no fused multiply–add), so they keep the same
//! candidates in the same order: a list is identical whichever version built it.

#![allow(unsafe_code)]

use std::sync::OnceLock;

/// Longest row assembled in a row buffer (longer rows are listed by a branching path).
pub(crate) const ROW_MAX: usize = 255;

/// Length of a row buffer: [`ROW_MAX`] entries plus the three slots a four-lane store may
/// write past the last one.
pub(crate) const ROW_BUF: usize = ROW_MAX + 4;

/// The listing radius of a run's candidates.
#[derive(Clone, Copy)]
pub(crate) enum Radius<'a> {
    /// One squared radius (m²) for every candidate.
    Uniform(f64),
    /// Candidate l is listed within `base + skin[l]` (m; `skin` is the run's slice).
    Skinned {
        /// The radius plus the querying particle's skin (m).
        base: f64,
        /// The candidates' skins (m), one per candidate of the run.
        skin: &'a [f32],
    },
}

/// One run of candidates: positions `xs, ys` (m) of grid indices `start ..`, periodic shifts
/// `(sx, sy)` (m) added to them, and the image `tag` or-ed into each entry.
#[derive(Clone, Copy)]
pub(crate) struct Run<'a> {
    pub xs: &'a [f64],
    pub ys: &'a [f64],
    pub sx: f64,
    pub sy: f64,
    pub start: usize,
    pub tag: u32,
}

impl<'a> Run<'a> {
    /// The run of grid indices `range` of the positions `x, y` (sorted order), with its
    /// periodic shifts and image tag.
    #[inline(always)]
    pub fn of(
        x: &'a [f64],
        y: &'a [f64],
        range: std::ops::Range<usize>,
        sx: f64,
        sy: f64,
        tag: u32,
    ) -> Self {
        Run {
            xs: &x[range.clone()],
            ys: &y[range.clone()],
            sx,
            sy,
            start: range.start,
            tag,
        }
    }
}

/// Appends to `row` at cursor `k` the entries `(start + l) | tag` of the candidates l of
/// `run` within `radius` of `(xi, yi)`, except grid index `exclude` (the querying particle
/// itself; `usize::MAX` for a query point), and returns the new cursor. Entries are written
/// at `min(k, ROW_MAX)`, so a cursor beyond [`ROW_MAX`] means the row did not fit (its
/// entries are then garbage, and the caller lists the row another way).
#[inline]
pub(crate) fn select(
    xi: f64,
    yi: f64,
    run: Run<'_>,
    radius: Radius<'_>,
    exclude: usize,
    row: &mut [u32; ROW_BUF],
    k: usize,
) -> usize {
    #[cfg(target_arch = "x86_64")]
    if wide() {
        // SAFETY: `wide()` is true only when this CPU has AVX2 (`is_x86_feature_detected!`),
        // the feature `select_avx2` is compiled for.
        return unsafe { select_avx2(xi, yi, run, radius, exclude, row, k) };
    }
    select_scalar(xi, yi, run, radius, exclude, row, k, 0)
}

/// The portable version of [`select`], from candidate `from` of the run on (the AVX2
/// version's tail).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn select_scalar(
    xi: f64,
    yi: f64,
    run: Run<'_>,
    radius: Radius<'_>,
    exclude: usize,
    row: &mut [u32; ROW_BUF],
    mut k: usize,
    from: usize,
) -> usize {
    let Run {
        xs,
        ys,
        sx,
        sy,
        start,
        tag,
    } = run;
    // Branch-free: every candidate is written at the cursor, which advances only on a hit (a
    // branch on the distance test is mispredicted about once in four candidates).
    let mut put = |l: usize, hit: bool| {
        let j = start + l;
        row[k.min(ROW_MAX)] = j as u32 | tag;
        k += (hit & (j != exclude)) as usize;
    };
    // Slices and zips: no bounds checks in the loop.
    match radius {
        Radius::Uniform(r2) => {
            for (l, (&xj, &yj)) in xs.iter().zip(ys).enumerate().skip(from) {
                let (dx, dy) = (xi - (xj + sx), yi - (yj + sy));
                put(l, dx * dx + dy * dy < r2);
            }
        }
        Radius::Skinned { base, skin } => {
            for (l, ((&xj, &yj), &sj)) in xs.iter().zip(ys).zip(skin).enumerate().skip(from) {
                let (dx, dy) = (xi - (xj + sx), yi - (yj + sy));
                let r = base + f64::from(sj);
                put(l, dx * dx + dy * dy < r * r);
            }
        }
    }
    k
}

/// Whether [`select`] runs its AVX2 version (checked once per process; `MAREA_SIMD=portable`
/// turns it off, as for the pair loops).
pub(crate) fn wide() -> bool {
    static WIDE: OnceLock<bool> = OnceLock::new();
    *WIDE.get_or_init(|| {
        let portable = std::env::var("MAREA_SIMD").is_ok_and(|v| v == "portable");
        !portable && avx2_available()
    })
}

#[cfg(target_arch = "x86_64")]
fn avx2_available() -> bool {
    is_x86_feature_detected!("avx2")
}

#[cfg(not(target_arch = "x86_64"))]
fn avx2_available() -> bool {
    false
}

/// Byte shuffles that pack the 32-bit lanes set in a 4-bit mask to the front, in order
/// (`PACK[m]`; unused bytes 0x80, which `_mm_shuffle_epi8` zeroes).
#[cfg(target_arch = "x86_64")]
const PACK: [[u8; 16]; 16] = {
    let mut t = [[0x80u8; 16]; 16];
    let mut m = 0;
    while m < 16 {
        let mut out = 0;
        let mut lane = 0;
        while lane < 4 {
            if m & (1 << lane) != 0 {
                let mut b = 0;
                while b < 4 {
                    t[m][4 * out + b] = (4 * lane + b) as u8;
                    b += 1;
                }
                out += 1;
            }
            lane += 1;
        }
        m += 1;
    }
    t
};

/// [`select`] with AVX2: four candidates per iteration, the scalar loop for the last
/// `len mod 4`.
///
/// # Safety
/// The CPU must have AVX2. Every load reads lanes `l .. l + 4` with `l + 4 ≤ len` of the
/// run's slices (`xs`, `ys` and, when skinned, `skin`, which are the same length: checked);
/// every store writes 16 bytes at `row[min(k, ROW_MAX)]`, within the buffer's
/// `ROW_MAX + 4` slots.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn select_avx2(
    xi: f64,
    yi: f64,
    run: Run<'_>,
    radius: Radius<'_>,
    exclude: usize,
    row: &mut [u32; ROW_BUF],
    mut k: usize,
) -> usize {
    use std::arch::x86_64::*;
    let n = run.xs.len();
    assert_eq!(run.ys.len(), n);
    if let Radius::Skinned { skin, .. } = radius {
        assert_eq!(skin.len(), n);
    }
    let (vxi, vyi) = (_mm256_set1_pd(xi), _mm256_set1_pd(yi));
    let (vsx, vsy) = (_mm256_set1_pd(run.sx), _mm256_set1_pd(run.sy));
    let lanes = _mm_setr_epi32(0, 1, 2, 3);
    let (r2u, base) = match radius {
        Radius::Uniform(r2) => (_mm256_set1_pd(r2), _mm256_setzero_pd()),
        Radius::Skinned { base, .. } => (_mm256_setzero_pd(), _mm256_set1_pd(base)),
    };
    let mut l = 0;
    while l + 4 <= n {
        // SAFETY (loads): l + 4 ≤ n, the length of xs, ys and skin (asserted above).
        let (xj, yj) = unsafe {
            (
                _mm256_loadu_pd(run.xs.as_ptr().add(l)),
                _mm256_loadu_pd(run.ys.as_ptr().add(l)),
            )
        };
        let dx = _mm256_sub_pd(vxi, _mm256_add_pd(xj, vsx));
        let dy = _mm256_sub_pd(vyi, _mm256_add_pd(yj, vsy));
        let d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
        let r2 = match radius {
            Radius::Uniform(_) => r2u,
            Radius::Skinned { skin, .. } => {
                // SAFETY: as above, l + 4 ≤ skin.len().
                let s = _mm256_cvtps_pd(unsafe { _mm_loadu_ps(skin.as_ptr().add(l)) });
                let r = _mm256_add_pd(base, s);
                _mm256_mul_pd(r, r)
            }
        };
        let mut m = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, r2)) as u32;
        let e = exclude.wrapping_sub(run.start + l);
        if e < 4 {
            m &= !(1 << e);
        }
        let first = (run.start + l) as u32 | run.tag;
        let idx = _mm_add_epi32(_mm_set1_epi32(first as i32), lanes);
        // SAFETY: PACK[m] is 16 bytes (an unaligned load); m < 16.
        let shuffle = unsafe { _mm_loadu_si128(PACK[m as usize].as_ptr().cast()) };
        let packed = _mm_shuffle_epi8(idx, shuffle);
        let at = k.min(ROW_MAX);
        // SAFETY: at + 4 ≤ ROW_MAX + 4 = ROW_BUF, the buffer's length.
        unsafe { _mm_storeu_si128(row.as_mut_ptr().add(at).cast(), packed) };
        k += m.count_ones() as usize;
        l += 4;
    }
    select_scalar(xi, yi, run, radius, exclude, row, k, l)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The AVX2 and the scalar versions keep the same candidates in the same order, with
        /// or without skins, the querying particle excluded wherever it falls in the run.
        #[test]
        fn both_versions_select_the_same_entries(
            pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0, 0.0f32..0.3), 0..40),
            q in (-1.0f64..1.0, -1.0f64..1.0),
            start in 0usize..1000,
            exclude_at in 0usize..45,
            tag in 0u32..16,
            skinned in any::<bool>(),
            k0 in 0usize..8,
        ) {
            let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
            let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
            let sk: Vec<f32> = pts.iter().map(|p| p.2).collect();
            let run = Run { xs: &xs, ys: &ys, sx: 0.25, sy: -0.5, start, tag: tag << 28 };
            let radius = if skinned {
                Radius::Skinned { base: 0.4, skin: &sk }
            } else {
                Radius::Uniform(0.36)
            };
            let exclude = start + exclude_at;
            let mut a = [0u32; ROW_BUF];
            let mut b = [0u32; ROW_BUF];
            let ka = select(q.0, q.1, run, radius, exclude, &mut a, k0);
            let kb = select_scalar(q.0, q.1, run, radius, exclude, &mut b, k0, 0);
            prop_assert_eq!(ka, kb);
            prop_assert_eq!(&a[k0..ka], &b[k0..kb]);
            // And the scalar version is the plain test.
            let want: Vec<u32> = (0..xs.len())
                .filter(|&l| {
                    let (dx, dy) = (q.0 - (xs[l] + 0.25), q.1 - (ys[l] - 0.5));
                    let r2 = if skinned { (0.4 + f64::from(sk[l])).powi(2) } else { 0.36 };
                    dx * dx + dy * dy < r2 && start + l != exclude
                })
                .map(|l| (start + l) as u32 | (tag << 28))
                .collect();
            prop_assert_eq!(&b[k0..kb], &want[..]);
        }
    }
}
