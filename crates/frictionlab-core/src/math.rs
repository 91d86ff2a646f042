//! Elementary functions: the platform's libm with `std` on a hosted target, the pure-Rust `libm` crate
//! without `std`, on bare metal, or with the feature `libm` (a host build that must give a bare-metal
//! build's bits: the Cortex-M harness's host side).
//!
//! The core is `no_std` so the same step functions can run on a drive; on a host the
//! system maths library is markedly faster for `exp`/`powf`, which dominate a GMS step.

#[cfg(all(feature = "std", not(feature = "libm"), not(target_os = "none")))]
mod imp {
    #[inline(always)]
    pub fn exp(x: f64) -> f64 {
        x.exp()
    }
    #[inline(always)]
    pub fn powf(x: f64, y: f64) -> f64 {
        x.powf(y)
    }
    #[inline(always)]
    pub fn ln(x: f64) -> f64 {
        x.ln()
    }
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        x.sqrt()
    }
    #[inline(always)]
    pub fn sin(x: f64) -> f64 {
        x.sin()
    }
    #[inline(always)]
    pub fn cos(x: f64) -> f64 {
        x.cos()
    }
    #[inline(always)]
    pub fn ceil(x: f64) -> f64 {
        x.ceil()
    }
    #[inline(always)]
    pub fn floor(x: f64) -> f64 {
        x.floor()
    }
}

#[cfg(any(not(feature = "std"), feature = "libm", target_os = "none"))]
mod imp {
    #[inline(always)]
    pub fn exp(x: f64) -> f64 {
        libm::exp(x)
    }
    #[inline(always)]
    pub fn powf(x: f64, y: f64) -> f64 {
        libm::pow(x, y)
    }
    #[inline(always)]
    pub fn ln(x: f64) -> f64 {
        libm::log(x)
    }
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        libm::sqrt(x)
    }
    #[inline(always)]
    pub fn sin(x: f64) -> f64 {
        libm::sin(x)
    }
    #[inline(always)]
    pub fn cos(x: f64) -> f64 {
        libm::cos(x)
    }
    #[inline(always)]
    pub fn ceil(x: f64) -> f64 {
        libm::ceil(x)
    }
    #[inline(always)]
    pub fn floor(x: f64) -> f64 {
        libm::floor(x)
    }
}

pub use imp::*;

/// tanh, accurate to a few ulp (tested against the platform's tanh).
///
/// Written here for speed: glibc's tanh goes through `expm1` and cost ~40 ns, nearly half of the
/// adaptive controller's step, where tanh is the robust term. For |x| ≤ 3 the [6/6] Padé approximant
/// of tanh(x)/x in x² (a convergent of Lambert's continued fraction; truncation below 7e-17
/// relative on that interval, computed with mpmath), whose coefficients are all positive so it
/// evaluates without cancellation; up to 20, `(e − 1)/(e + 1)` with `e = exp(2|x|)`; beyond, ±1
/// (tanh(20) rounds to 1). Inlined into the loops that call it, its rarely taken tail is not.
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    const P: [f64; 7] = [
        1.0,
        0.146_666_666_666_666_67,
        0.005_217_391_304_347_826_5,
        6.625_258_799_171_843e-5,
        3.228_683_625_327_408_6e-7,
        5.179_706_350_792_634e-10,
        1.264_885_555_749_117e-13,
    ];
    const Q: [f64; 7] = [
        1.0,
        0.48,
        0.031_884_057_971_014_49,
        6.625_258_799_171_842e-4,
        5.230_467_473_030_402e-6,
        1.519_380_529_565_839_3e-8,
        1.151_045_855_731_696_6e-11,
    ];
    let a = x.abs();
    if a <= 3.0 {
        // Estrin: independent pairs, then powers of z
        let z = x * x;
        let z2 = z * z;
        let z4 = z2 * z2;
        let p = (P[0] + P[1] * z) + (P[2] + P[3] * z) * z2 + ((P[4] + P[5] * z) + P[6] * z2) * z4;
        let q = (Q[0] + Q[1] * z) + (Q[2] + Q[3] * z) * z2 + ((Q[4] + Q[5] * z) + Q[6] * z2) * z4;
        x * (p / q)
    } else {
        tanh_beyond_3(x, a)
    }
}

/// [`tanh`] for `|x| > 3` (or NaN), `a = |x|`.
#[inline(never)]
fn tanh_beyond_3(x: f64, a: f64) -> f64 {
    if a <= 20.0 {
        let e = exp(2.0 * a);
        ((e - 1.0) / (e + 1.0)).copysign(x)
    } else if a.is_nan() {
        x
    } else {
        1.0f64.copysign(x)
    }
}

/// The floating-point type a controller's law runs in: `f64` (the default everywhere) or `f32` (a drive
/// with a single-precision FPU). Only what the adaptive law needs.
pub trait Real:
    Copy
    + PartialOrd
    + core::ops::Add<Output = Self>
    + core::ops::Sub<Output = Self>
    + core::ops::Mul<Output = Self>
    + core::ops::Div<Output = Self>
    + core::ops::Neg<Output = Self>
    + core::ops::AddAssign
    + core::fmt::Debug
{
    const ZERO: Self;
    const ONE: Self;
    fn of(x: f64) -> Self;
    fn to_f64(self) -> f64;
    fn abs(self) -> Self;
    fn signum(self) -> Self;
    fn max(self, other: Self) -> Self;
    fn min(self, other: Self) -> Self;
    fn clamp(self, lo: Self, hi: Self) -> Self;
    fn sqrt(self) -> Self;
    fn tanh(self) -> Self;
    fn is_finite(self) -> bool;
    /// A small whole number (a direction, -1, 0 or 1) in this type, without going through `f64`.
    fn of_i8(x: i8) -> Self;
    const INFINITY: Self;
}

impl Real for f64 {
    #[inline(always)]
    fn of_i8(x: i8) -> f64 {
        x as f64
    }
    const ZERO: f64 = 0.0;
    const ONE: f64 = 1.0;
    const INFINITY: f64 = f64::INFINITY;
    #[inline(always)]
    fn of(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn abs(self) -> f64 {
        f64::abs(self)
    }
    #[inline(always)]
    fn signum(self) -> f64 {
        f64::signum(self)
    }
    #[inline(always)]
    fn max(self, o: f64) -> f64 {
        f64::max(self, o)
    }
    #[inline(always)]
    fn min(self, o: f64) -> f64 {
        f64::min(self, o)
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> f64 {
        // f64::clamp's result (a NaN stays NaN) without its check that lo <= hi
        if self < lo {
            lo
        } else if self > hi {
            hi
        } else {
            self
        }
    }
    #[inline(always)]
    fn sqrt(self) -> f64 {
        sqrt(self)
    }
    #[inline(always)]
    fn tanh(self) -> f64 {
        tanh(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
}

impl Real for f32 {
    #[inline(always)]
    fn of_i8(x: i8) -> f32 {
        x as f32
    }
    const ZERO: f32 = 0.0;
    const ONE: f32 = 1.0;
    const INFINITY: f32 = f32::INFINITY;
    #[inline(always)]
    fn of(x: f64) -> f32 {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn abs(self) -> f32 {
        f32::abs(self)
    }
    #[inline(always)]
    fn signum(self) -> f32 {
        f32::signum(self)
    }
    /// A comparison and a select, not `f32::max`: without a `vmaxnm` (ARMv8) that is a call of
    /// `fmaxf` on a Cortex-M4F. A NaN `self` gives `o`, as `f32::max`; the bound `o` the callers pass
    /// is never NaN, and where the two compare equal (±0) the result is `o`.
    #[inline(always)]
    fn max(self, o: f32) -> f32 {
        if self > o {
            self
        } else {
            o
        }
    }
    /// As [`Real::max`]'s f32 form: a NaN `self` gives `o`, and ±0 against ±0 gives `o`.
    #[inline(always)]
    fn min(self, o: f32) -> f32 {
        if self < o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn clamp(self, lo: f32, hi: f32) -> f32 {
        // f32::clamp's result (a NaN stays NaN) without its check that lo <= hi
        if self < lo {
            lo
        } else if self > hi {
            hi
        } else {
            self
        }
    }
    #[inline(always)]
    fn sqrt(self) -> f32 {
        libm::sqrtf(self)
    }
    /// `(e − 1)/(e + 1)` with `e = exp(2|x|)` in single precision (a few ulp of f32); ±1 beyond 9,
    /// where tanh rounds to 1 in f32.
    #[inline]
    fn tanh(self) -> f32 {
        let a = f32::abs(self);
        if a > 9.0 {
            return f32::copysign(1.0, self);
        }
        if a < 1e-4 {
            return self; // tanh x = x (1 − x²/3 …): below 1e-4 the correction is under f32's ulp
        }
        let e = libm::expf(2.0 * a);
        f32::copysign((e - 1.0) / (e + 1.0), self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
}

/// The sign smoothed over a band `δ`: `clamp(v/δ, −1, 1)` for `δ > 0` (linear through zero, so a
/// force built on it does not chatter at rest), the paper's `sgn` (`sgn 0 = 0`) for `δ = 0`. In the
/// law's float type: the friction feed-forward's, its single-precision twin's and the
/// Friedland–Park observer's.
#[inline(always)]
pub fn smoothed_sign<T: Real>(v: T, band: T) -> T {
    if band > T::ZERO {
        (v / band).clamp(-T::ONE, T::ONE)
    } else if v > T::ZERO {
        T::ONE
    } else if v < T::ZERO {
        -T::ONE
    } else {
        T::ZERO
    }
}

/// Sign with `sgn(0) = 0`: the paper's sgn, used where a zero velocity must contribute nothing.
#[inline(always)]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tanh_matches_the_platform_to_a_few_ulp() {
        let mut worst: f64 = 0.0;
        let mut x: f64 = 1e-300;
        while x < 40.0 {
            for s in [x, -x, x * 1.000_000_1, 0.125 * (1.0 + 1e-3 * x.fract())] {
                let want = s.tanh();
                let got = tanh(s);
                worst = worst.max(((got - want) / want).abs());
            }
            x *= 1.001;
        }
        assert!(worst < 8e-16, "worst relative error {worst:e}"); // measured 6.6e-16
        assert_eq!(tanh(0.0), 0.0);
        assert!(tanh(-0.0).is_sign_negative());
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert_eq!(tanh(1e308), 1.0);
        assert!(tanh(f64::NAN).is_nan());
    }
}
