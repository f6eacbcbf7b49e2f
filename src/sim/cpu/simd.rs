//! Run-time choice of the instruction set for the hot loops. The default x86-64 target
//! has only SSE2; where the CPU has AVX2 the same generic code is compiled a second
//! time with it enabled (FMA stays off: fused rounding would change the bits). The
//! loops are written in fixed lanes, so both builds do the same operations in the same
//! order and give identical results (tests/simd.rs).

/// The instruction set the hot loops run with; only [`Isa::detect`] can pick AVX2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Isa {
    avx2: bool,
}

impl Isa {
    /// The best this CPU has.
    pub fn detect() -> Self {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            return Self { avx2: true };
        }
        Self { avx2: false }
    }

    /// The build's default target only.
    pub fn portable() -> Self {
        Self { avx2: false }
    }

    pub fn name(self) -> &'static str {
        if self.avx2 { "avx2" } else { "portable" }
    }

    /// Runs `f` in a function compiled for this instruction set; `f` must be an
    /// `#[inline(always)]` closure, or it is compiled once, for the default target.
    #[inline(always)]
    pub fn run<T>(self, f: impl FnOnce() -> T) -> T {
        #[cfg(target_arch = "x86_64")]
        if self.avx2 {
            // SAFETY: `avx2` is only set by `detect`, after the CPU reported AVX2.
            return unsafe { with_avx2(f) };
        }
        f()
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn with_avx2<T>(f: impl FnOnce() -> T) -> T {
    f()
}
