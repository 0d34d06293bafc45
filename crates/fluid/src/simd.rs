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
    /// The computation for particle `i`.
    fn run(&self, i: usize) -> Self::Out;
}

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
        task.run(i)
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
    task.run(i)
}
