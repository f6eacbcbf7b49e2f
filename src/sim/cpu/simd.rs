//! Run-time choice of the instruction set for the hot loops. The default x86-64 target
//! has only SSE2; where the CPU has AVX2 the same generic code is compiled a second
//! time with it enabled (FMA stays off: fused rounding would change the bits). The
//! loops are written in fixed lanes, so both builds do the same operations in the same
//! order and give identical results (tests/cpu/simd.rs). One step is written with
//! intrinsics, [`Isa::compress`], as the compiler does not find it from scalar code.
//! An AVX-512 build of the same code was slower than the AVX2 one on the bench block,
//! its compress no faster than AVX2's (docs/benchmarks.md, CPU step).

use crate::sim::real::{Real, Vec3};

/// Partial sums per particle, in fixed lanes: one running sum would make every
/// candidate wait for the previous addition, and fixed lanes make the vectorised and
/// the portable builds add in the same order (the hot loops of density, forces, the
/// DFSPH factor and the surface fields).
pub const LANES: usize = 8;

pub type Lanes<R> = [R; LANES];

/// The lanes' sum, in a fixed tree.
#[inline(always)]
pub fn total<R: Real>(l: &Lanes<R>) -> R {
    ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]))
}

/// [`total`] of each axis.
#[inline(always)]
pub fn total3<R: Real>(l: &[Lanes<R>; 3]) -> Vec3<R> {
    Vec3::new(total(&l[0]), total(&l[1]), total(&l[2]))
}

/// The instruction set the hot loops run with; only [`Isa::detect`] and
/// [`Isa::available`] pick AVX2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Isa {
    level: Level,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Level {
    Portable,
    #[cfg_attr(not(target_arch = "x86_64"), expect(dead_code, reason = "only x86_64 has a wider build"))]
    Avx2,
}

impl Isa {
    /// The best this CPU has.
    pub fn detect() -> Self {
        *Self::available().last().expect("the portable build is always available")
    }

    /// Every build this CPU can run, from the portable one to the best.
    pub fn available() -> Vec<Self> {
        #[cfg_attr(not(target_arch = "x86_64"), expect(unused_mut, reason = "only x86_64 has a wider build"))]
        let mut all = vec![Self::portable()];
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if has!("avx2") && has!("popcnt") {
                all.push(Self { level: Level::Avx2 });
            }
        }
        all
    }

    /// The build's default target only.
    pub fn portable() -> Self {
        Self { level: Level::Portable }
    }

    pub fn name(self) -> &'static str {
        match self.level {
            Level::Portable => "portable",
            Level::Avx2 => "avx2",
        }
    }

    /// Runs `f` in a function compiled for this instruction set; `f` must be an
    /// `#[inline(always)]` closure, or it is compiled once, for the default target.
    #[inline(always)]
    pub fn run<T>(self, f: impl FnOnce() -> T) -> T {
        #[cfg(target_arch = "x86_64")]
        if self.level == Level::Avx2 {
            // SAFETY: `Avx2` is only set by `available`, after the CPU reported AVX2
            // and POPCNT.
            return unsafe { with_avx2(f) };
        }
        f()
    }

    /// Writes the entries of `j` whose `keep` is all ones (else 0) to the front of
    /// `out`, in order, and returns how many; what `out` holds after them is
    /// unspecified. With AVX2 a permutation from a table; else branch-free, as `keep`
    /// is unpredictable. (`keep` is lanes, not bits: from scalar code the compiler
    /// packs bits one at a time.)
    #[inline(always)]
    pub fn compress(self, j: &[u32; 8], keep: &[u32; 8], out: &mut [u32; 8]) -> usize {
        #[cfg(target_arch = "x86_64")]
        if self.level == Level::Avx2 {
            // SAFETY: `Avx2` is only set after the CPU reported AVX2 and POPCNT.
            return unsafe { compress_avx2(j, keep, out) };
        }
        let mut m = 0;
        for (&j, &keep) in j.iter().zip(keep) {
            // m ≤ t < 8, so the mask only spares the bounds check.
            out[m & 7] = j;
            m += (keep & 1) as usize;
        }
        m
    }

    /// The records `rows` (8 f32 each) transposed, `out[k][t] = rows[t][k]`, with AVX2
    /// (16 shuffles instead of 64 single-lane moves); `None` in the portable build.
    #[inline(always)]
    pub fn transpose8(self, rows: [&[f32; 8]; 8]) -> Option<[[f32; 8]; 8]> {
        #[cfg(target_arch = "x86_64")]
        if self.level == Level::Avx2 {
            // SAFETY: `Avx2` is only set after the CPU reported AVX2.
            return Some(unsafe { transpose8_avx2(rows) });
        }
        let _ = rows;
        None
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,popcnt")]
fn with_avx2<T>(f: impl FnOnce() -> T) -> T {
    f()
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,popcnt")]
#[inline]
fn compress_avx2(j: &[u32; 8], keep: &[u32; 8], out: &mut [u32; 8]) -> usize {
    use std::arch::x86_64::*;
    // SAFETY: the three arrays hold 8 u32, one 256-bit vector each (unaligned access);
    // a mask of 8 bits indexes the table's 256 entries.
    unsafe {
        let keep = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_loadu_si256(keep.as_ptr().cast()))) as usize;
        let order = _mm256_loadu_si256(COMPRESS[keep].as_ptr().cast());
        let v = _mm256_loadu_si256(j.as_ptr().cast());
        _mm256_storeu_si256(out.as_mut_ptr().cast(), _mm256_permutevar8x32_epi32(v, order));
        keep.count_ones() as usize
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn transpose8_avx2(rows: [&[f32; 8]; 8]) -> [[f32; 8]; 8] {
    use std::arch::x86_64::*;
    let mut out = [[0.0; 8]; 8];
    // SAFETY: every row holds 8 f32 (two 128-bit halves), and every row of `out` one
    // 256-bit vector (unaligned access).
    unsafe {
        // Half h of rows t and t + 4 in one vector, so that 4 × 4 transposes within
        // each 128-bit lane give lanes 0..8 in order.
        let pair = |t: usize, h: usize| {
            let lo = _mm256_castps128_ps256(_mm_loadu_ps(rows[t].as_ptr().add(4 * h)));
            _mm256_insertf128_ps::<1>(lo, _mm_loadu_ps(rows[t + 4].as_ptr().add(4 * h)))
        };
        for h in 0..2 {
            let (a0, a1, a2, a3) = (pair(0, h), pair(1, h), pair(2, h), pair(3, h));
            let (t0, t1) = (_mm256_unpacklo_ps(a0, a1), _mm256_unpackhi_ps(a0, a1));
            let (t2, t3) = (_mm256_unpacklo_ps(a2, a3), _mm256_unpackhi_ps(a2, a3));
            let k = 4 * h;
            _mm256_storeu_ps(out[k].as_mut_ptr(), _mm256_shuffle_ps::<0x44>(t0, t2));
            _mm256_storeu_ps(out[k + 1].as_mut_ptr(), _mm256_shuffle_ps::<0xEE>(t0, t2));
            _mm256_storeu_ps(out[k + 2].as_mut_ptr(), _mm256_shuffle_ps::<0x44>(t1, t3));
            _mm256_storeu_ps(out[k + 3].as_mut_ptr(), _mm256_shuffle_ps::<0xEE>(t1, t3));
        }
    }
    out
}

/// For each mask of 8 lanes, the lanes it keeps, in order (then zeros).
#[cfg(target_arch = "x86_64")]
static COMPRESS: [[u32; 8]; 256] = {
    let mut table = [[0; 8]; 256];
    let mut mask = 0;
    while mask < 256 {
        let (mut t, mut m) = (0, 0);
        while t < 8 {
            if mask >> t & 1 == 1 {
                table[mask][m] = t as u32;
                m += 1;
            }
            t += 1;
        }
        mask += 1;
    }
    table
};
