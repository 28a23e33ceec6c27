//! The instruction sets of the crate's kernels: which ones they may use ([`use_avx512f`],
//! [`use_avx2`]; never with the `narrow` feature), prefetches, and SIMD vectors of `f64`
//! for the dense kernels of [`crate::front`] (the few operations they need, on AVX-512,
//! AVX2, SSE2, SIMD128 and plain `f64`).
//!
//! Every lane does the same IEEE operation as the plain `f64` path (a multiplication,
//! then a subtraction: never fused), so the width changes no result bit.
//!
//! The methods are `unsafe`: the caller must run on a CPU with the vector's instruction
//! set (inside a `#[target_feature]` function for it, into which they inline), and the
//! pointers must be valid for `W` values.

#[cfg(target_arch = "wasm32")]
use std::arch::wasm32 as arch;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64 as arch;

/// A vector of `W` lanes of `f64`.
pub trait Lanes {
    /// The register type.
    type V: Copy;
    /// The next narrower vector (plain `f64` is its own).
    type Narrow: Lanes;
    /// Number of lanes.
    const W: usize;
    /// Loads `W` values from `p` (unaligned).
    unsafe fn load(p: *const f64) -> Self::V;
    /// Stores `W` values to `p` (unaligned).
    unsafe fn store(p: *mut f64, v: Self::V);
    /// `x` in every lane.
    unsafe fn splat(x: f64) -> Self::V;
    /// `acc − a·b`, lane by lane: the product rounded, then the difference.
    unsafe fn mul_sub(acc: Self::V, a: Self::V, b: Self::V) -> Self::V;
}

/// Plain `f64`, one lane.
pub struct Scalar;

impl Lanes for Scalar {
    type V = f64;
    type Narrow = Scalar;
    const W: usize = 1;
    #[inline(always)]
    unsafe fn load(p: *const f64) -> f64 {
        // SAFETY: the caller guarantees `p` is valid.
        unsafe { *p }
    }
    #[inline(always)]
    unsafe fn store(p: *mut f64, v: f64) {
        // SAFETY: the caller guarantees `p` is valid.
        unsafe { *p = v }
    }
    #[inline(always)]
    unsafe fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    unsafe fn mul_sub(acc: f64, a: f64, b: f64) -> f64 {
        acc - a * b
    }
}

/// Defines a [`Lanes`] type from one instruction set's intrinsics.
macro_rules! lanes {
    ($(#[$doc:meta])* $name:ident, $v:ty, $narrow:ty, $w:expr,
     $load:ident, $store:ident, $splat:ident, $mul:ident, $sub:ident) => {
        $(#[$doc])*
        pub struct $name;

        impl Lanes for $name {
            type V = $v;
            type Narrow = $narrow;
            const W: usize = $w;
            #[inline(always)]
            unsafe fn load(p: *const f64) -> $v {
                // SAFETY: the caller guarantees the instruction set and `p`.
                unsafe { arch::$load(p.cast()) }
            }
            #[inline(always)]
            unsafe fn store(p: *mut f64, v: $v) {
                // SAFETY: the caller guarantees the instruction set and `p`.
                unsafe { arch::$store(p.cast(), v) }
            }
            #[inline(always)]
            unsafe fn splat(x: f64) -> $v {
                // SAFETY: the caller guarantees the instruction set.
                #[allow(unused_unsafe)]
                unsafe {
                    arch::$splat(x)
                }
            }
            #[inline(always)]
            unsafe fn mul_sub(acc: $v, a: $v, b: $v) -> $v {
                // SAFETY: the caller guarantees the instruction set.
                #[allow(unused_unsafe)]
                unsafe {
                    arch::$sub(acc, arch::$mul(a, b))
                }
            }
        }
    };
}

#[cfg(target_arch = "x86_64")]
lanes!(
    /// SSE2, two lanes (every x86-64 CPU).
    Sse2,
    arch::__m128d,
    Scalar,
    2,
    _mm_loadu_pd,
    _mm_storeu_pd,
    _mm_set1_pd,
    _mm_mul_pd,
    _mm_sub_pd
);
#[cfg(target_arch = "x86_64")]
lanes!(
    /// AVX2, four lanes.
    Avx2,
    arch::__m256d,
    Sse2,
    4,
    _mm256_loadu_pd,
    _mm256_storeu_pd,
    _mm256_set1_pd,
    _mm256_mul_pd,
    _mm256_sub_pd
);
#[cfg(target_arch = "x86_64")]
lanes!(
    /// AVX-512F, eight lanes.
    Avx512,
    arch::__m512d,
    Avx2,
    8,
    _mm512_loadu_pd,
    _mm512_storeu_pd,
    _mm512_set1_pd,
    _mm512_mul_pd,
    _mm512_sub_pd
);
#[cfg(target_arch = "wasm32")]
lanes!(
    /// wasm SIMD128, two lanes.
    Simd128,
    arch::v128,
    Scalar,
    2,
    v128_load,
    v128_store,
    f64x2_splat,
    f64x2_mul,
    f64x2_sub
);

/// Hints the cache to fetch the line at `p` (no-op off x86-64). Any address: prefetching
/// never faults.
#[inline(always)]
pub fn prefetch(p: *const f64) {
    #[cfg(all(target_arch = "x86_64", not(feature = "narrow")))]
    // SAFETY: prefetching never faults, whatever the address.
    unsafe {
        arch::_mm_prefetch::<{ arch::_MM_HINT_T0 }>(p.cast());
    }
    #[cfg(any(not(target_arch = "x86_64"), feature = "narrow"))]
    let _ = p;
}

/// Whether the kernels may use AVX-512F: the CPU has it and the `narrow` feature (native
/// code restricted to what wasm32 offers, for benchmarks) is off.
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn use_avx512f() -> bool {
    !cfg!(feature = "narrow") && std::arch::is_x86_feature_detected!("avx512f")
}

/// Whether the kernels may use AVX2 (see [`use_avx512f`]).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn use_avx2() -> bool {
    !cfg!(feature = "narrow") && std::arch::is_x86_feature_detected!("avx2")
}
