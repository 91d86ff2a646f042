//! Elementary functions: the platform's libm with `std` on a hosted target, the pure-Rust `libm` crate
//! without `std` or on bare metal.
//!
//! The core is `no_std` so the same step functions can run on a drive; on a host the
//! system maths library is markedly faster for `exp`/`powf`, which dominate a GMS step.

#[cfg(all(feature = "std", not(target_os = "none")))]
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
}

#[cfg(any(not(feature = "std"), target_os = "none"))]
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
}

pub use imp::*;

/// tanh, accurate to a few ulp (tested against the platform's tanh).
///
/// Written here for speed: glibc's tanh goes through `expm1` and cost ~40 ns, nearly half of the
/// adaptive controller's step, where tanh is the robust term. For |x| ≤ 3 the [6/6] Padé approximant
/// of tanh(x)/x in x² (a convergent of Lambert's continued fraction; truncation below 7e-17
/// relative on that interval, computed with mpmath), whose coefficients are all positive so it
/// evaluates without cancellation; up to 20, `(e − 1)/(e + 1)` with `e = exp(2|x|)`; beyond, ±1
/// (tanh(20) rounds to 1).
#[inline]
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
    } else if a <= 20.0 {
        let e = exp(2.0 * a);
        ((e - 1.0) / (e + 1.0)).copysign(x)
    } else if a.is_nan() {
        x
    } else {
        1.0f64.copysign(x)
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
