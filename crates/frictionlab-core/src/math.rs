//! Elementary functions: the platform's libm with `std`, the pure-Rust `libm` crate without.
//!
//! The core is `no_std` so the same step functions can run on a drive; on a host the
//! system maths library is markedly faster for `exp`/`powf`, which dominate a GMS step.

#[cfg(feature = "std")]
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

#[cfg(not(feature = "std"))]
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

/// tanh from one `exp`, accurate to a few ulp (tested against the platform's tanh).
///
/// Written here for speed: glibc's tanh goes through `expm1` and cost ~40 ns, nearly half of the
/// adaptive controller's step, against ~5 ns for `exp`. For |x| < 1/8 the odd Taylor series to x¹⁷
/// (truncation below 2e-20 relative); above, `(e − 1)/(e + 1)` with `e = exp(2|x|)`, where `e − 1`
/// is exact (Sterbenz) and only `exp`'s rounding remains; above 20, ±1 (tanh(20) rounds to 1).
#[inline]
pub fn tanh(x: f64) -> f64 {
    let a = x.abs();
    if a < 0.125 {
        let z = x * x;
        let p = -929_569.0 / 638_512_875.0 + z * (6_404_582.0 / 10_854_718_875.0);
        let p = 21_844.0 / 6_081_075.0 + z * p;
        let p = -1_382.0 / 155_925.0 + z * p;
        let p = 62.0 / 2_835.0 + z * p;
        let p = -17.0 / 315.0 + z * p;
        let p = 2.0 / 15.0 + z * p;
        let p = -1.0 / 3.0 + z * p;
        x * (1.0 + z * p)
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
        assert!(worst < 8e-16, "worst relative error {worst:e}"); // measured 6.0e-16
        assert_eq!(tanh(0.0), 0.0);
        assert!(tanh(-0.0).is_sign_negative());
        assert_eq!(tanh(f64::INFINITY), 1.0);
        assert_eq!(tanh(f64::NEG_INFINITY), -1.0);
        assert_eq!(tanh(1e308), 1.0);
        assert!(tanh(f64::NAN).is_nan());
    }
}
