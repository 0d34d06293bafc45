//! Run-time choice of the instruction set for the pair loops: the one module of marea with
//! `unsafe` code.
//!
//! The pair loops of [`crate::rhs`] gather a few neighbours at a time into fixed-size lane
//! arrays and compute their terms on whole arrays, which the compiler turns into SIMD
//! instructions. A portable binary only has SSE2 (two f64 lanes); on a CPU with AVX2 and FMA
//! the same per-particle body is compiled a second time with those features enabled (four
//! lanes, fused multiply–add) and chosen at run time. The two versions give the same results
//! to round-off (FMA rounds once where the portable code rounds twice); either is
//! bit-identical whatever the number of threads, since each particle sums its own neighbours
//! in a fixed order.
//!
//! Set `MAREA_SIMD=portable` to force the portable version (for comparisons).

#![allow(unsafe_code)]

use std::sync::OnceLock;

/// A computation on particle `i` whose body (inlined into [`PerParticle::run`]) is compiled
/// once per instruction set. Implementations mark `run` `#[inline(always)]`.
pub trait PerParticle: Sync {
    /// Result for one particle.
    type Out;
    /// The computation for particle `i`; `wide` is `Some` when the body runs compiled with
    /// AVX2 (a constant after inlining, so its tests fold away), for code that uses AVX2
    /// intrinsics directly ([`transpose_records`]).
    fn run(&self, i: usize, wide: Option<Avx2>) -> Self::Out;
}

/// Proof that the code holding it runs compiled with AVX2 and FMA on a CPU that has them:
/// only [`Isa::run`]'s AVX2 path makes one.
#[derive(Clone, Copy, Debug)]
pub struct Avx2(());

/// The instruction set the pair loops run with; only [`Isa::detect`] makes one, so that the
/// wide version is never chosen on a CPU without its features.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Isa {
    avx2_fma: bool,
}

impl Isa {
    /// The best instruction set of this CPU (checked once per process), or the portable one
    /// when the environment variable `MAREA_SIMD` is `portable`.
    pub fn detect() -> Isa {
        static ISA: OnceLock<Isa> = OnceLock::new();
        *ISA.get_or_init(|| {
            let portable = std::env::var("MAREA_SIMD").is_ok_and(|v| v == "portable");
            Isa {
                avx2_fma: !portable && wide_available(),
            }
        })
    }

    /// The portable version (SSE2 on x86-64), whatever the CPU has.
    pub fn portable() -> Isa {
        Isa { avx2_fma: false }
    }

    /// A name for reports: `avx2+fma` or `portable`.
    pub fn name(self) -> &'static str {
        if self.avx2_fma {
            "avx2+fma"
        } else {
            "portable"
        }
    }

    /// Runs `task` on particle `i` with this instruction set.
    #[inline(always)]
    pub fn run<T: PerParticle>(self, task: &T, i: usize) -> T::Out {
        #[cfg(target_arch = "x86_64")]
        if self.avx2_fma {
            // SAFETY: `avx2_fma` is true only when `Isa::detect` found AVX2 and FMA on this
            // CPU (`is_x86_feature_detected!`), the features `run_avx2_fma` is compiled for.
            return unsafe { run_avx2_fma(task, i) };
        }
        task.run(i, None)
    }
}

#[cfg(target_arch = "x86_64")]
fn wide_available() -> bool {
    is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
}

#[cfg(not(target_arch = "x86_64"))]
fn wide_available() -> bool {
    false
}

/// `task.run(i)` compiled with AVX2 and FMA (its `#[inline(always)]` body is inlined here).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn run_avx2_fma<T: PerParticle>(task: &T, i: usize) -> T::Out {
    task.run(i, Some(Avx2(())))
}

/// The fields of four 64-byte records of eight f64 (`crate::rhs::StageParticle`), transposed
/// into eight lane arrays (`out[f][l]` = field f of record l) by eight vector loads and
/// sixteen shuffles, instead of 32 scalar loads and inserts.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub fn transpose_records(_proof: Avx2, recs: [&crate::rhs::StageParticle; 4]) -> [[f64; 4]; 8] {
    use std::arch::x86_64::*;
    let mut out = [[0.0f64; 4]; 8];
    // SAFETY: an `Avx2` exists only inside `run_avx2_fma`, which runs on a CPU with AVX2 (and
    // so AVX) and is compiled with those features, into which this function is inlined.
    // `StageParticle` is `repr(C)` with eight f64 fields and nothing else, so a reference to
    // one is valid for reading eight consecutive f64 from its address; `out` has room for the
    // eight unaligned stores of four f64.
    unsafe {
        let ld = |r: &crate::rhs::StageParticle, k: usize| {
            _mm256_loadu_pd((r as *const crate::rhs::StageParticle).cast::<f64>().add(k))
        };
        for half in 0..2 {
            let (a, b, c, d) = (
                ld(recs[0], 4 * half),
                ld(recs[1], 4 * half),
                ld(recs[2], 4 * half),
                ld(recs[3], 4 * half),
            );
            // (a0 b0 a2 b2), (a1 b1 a3 b3), (c0 d0 c2 d2), (c1 d1 c3 d3)
            let t0 = _mm256_unpacklo_pd(a, b);
            let t1 = _mm256_unpackhi_pd(a, b);
            let t2 = _mm256_unpacklo_pd(c, d);
            let t3 = _mm256_unpackhi_pd(c, d);
            let f = 4 * half;
            _mm256_storeu_pd(out[f].as_mut_ptr(), _mm256_permute2f128_pd(t0, t2, 0x20));
            _mm256_storeu_pd(
                out[f + 1].as_mut_ptr(),
                _mm256_permute2f128_pd(t1, t3, 0x20),
            );
            _mm256_storeu_pd(
                out[f + 2].as_mut_ptr(),
                _mm256_permute2f128_pd(t0, t2, 0x31),
            );
            _mm256_storeu_pd(
                out[f + 3].as_mut_ptr(),
                _mm256_permute2f128_pd(t1, t3, 0x31),
            );
        }
    }
    out
}
