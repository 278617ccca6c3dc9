//! The float functions the crate uses, from `std` when it is there and from `libm` without it
//! (`no_std`, e.g. on a microcontroller). With `std` each is exactly the `f64` method the code
//! called before, so the std build's results are bit for bit unchanged; `libm`'s may differ in
//! the last ulp (the closed-loop difference is measured in BENCHMARKS.md). The [`Real`] trait
//! makes the same choice for `f32` and `f64`, so that the controllers are written once for both.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use nalgebra::SMatrix;

/// The float type a controller computes in: `f64` (the library's default and the reference) or
/// `f32` (a single-precision FPU such as a Cortex-M4F's). The std/libm choice is made here once
/// for both: with `std` each function is the type's own method, without it `libm`'s (`sqrt` or
/// `sqrtf`, ...). Parameters stay `f64`; a controller converts them once with
/// [`Real::from_f64`], as a firmware's gains are computed offline and rounded.
pub trait Real:
    Copy
    + PartialOrd
    + Default
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Send
    + Sync
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// `x` rounded to nearest (`as f32`; the identity for `f64`).
    fn from_f64(x: f64) -> Self;
    /// The value as `f64` (exact).
    fn to_f64(self) -> f64;
    /// Square root (correctly rounded in both).
    fn sqrt(self) -> Self;
    /// e^x.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Largest integer <= x (exact in both).
    fn floor(self) -> Self;
    /// Smallest integer >= x (exact in both).
    fn ceil(self) -> Self;
    /// Nearest integer, halves away from zero (exact in both).
    fn round(self) -> Self;
    /// x^y.
    fn powf(self, y: Self) -> Self;
    /// x^n by repeated multiplication (std's `powi`; without std compiler-rt's algorithm).
    fn powi(self, n: i32) -> Self;
    /// |x| (core's, exact).
    fn abs(self) -> Self;
    /// +-1 with the sign of x, also at +-0 (core's).
    fn signum(self) -> Self;
    /// x limited to [lo, hi] (core's).
    fn clamp(self, lo: Self, hi: Self) -> Self;
}

macro_rules! real {
    ($t:ident { $($name:ident => $libm:ident;)* } powf => $pow:ident;) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            $(
                #[inline]
                fn $name(self) -> Self {
                    #[cfg(feature = "std")]
                    return $t::$name(self);
                    #[cfg(not(feature = "std"))]
                    return libm::$libm(self);
                }
            )*
            #[inline]
            fn powf(self, y: Self) -> Self {
                #[cfg(feature = "std")]
                return $t::powf(self, y);
                #[cfg(not(feature = "std"))]
                return libm::$pow(self, y);
            }
            #[inline]
            fn powi(self, n: i32) -> Self {
                #[cfg(feature = "std")]
                return $t::powi(self, n);
                #[cfg(not(feature = "std"))]
                return powi_by_squaring(self, n);
            }
            #[inline]
            fn abs(self) -> Self {
                $t::abs(self)
            }
            #[inline]
            fn signum(self) -> Self {
                $t::signum(self)
            }
            #[inline]
            fn clamp(self, lo: Self, hi: Self) -> Self {
                $t::clamp(self, lo, hi)
            }
        }
    };
}

real! {
    f64 { sqrt => sqrt; exp => exp; ln => log; sin => sin; cos => cos; floor => floor; ceil => ceil; round => round; }
    powf => pow;
}
real! {
    f32 { sqrt => sqrtf; exp => expf; ln => logf; sin => sinf; cos => cosf; floor => floorf; ceil => ceilf; round => roundf; }
    powf => powf;
}

macro_rules! unary {
    ($($name:ident),*) => {$(
        #[doc = concat!("[`Real::", stringify!($name), "`] of an `f64`, for the f64 code (plant, roads, sensor).")]
        #[inline]
        pub fn $name(x: f64) -> f64 {
            Real::$name(x)
        }
    )*};
}

unary!(sqrt, exp, ln, sin, cos, floor, ceil, round);

/// [`Real::powf`] of an `f64`.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    Real::powf(x, y)
}

/// [`Real::powi`] of an `f64`.
#[inline]
pub fn powi(x: f64, n: i32) -> f64 {
    Real::powi(x, n)
}

/// compiler-rt's `__powidf2` (`__powisf2` for f32), which `powi` calls when the exponent is not
/// a constant: square-and-multiply from the lowest bit, then the reciprocal for a negative
/// exponent.
#[cfg(any(not(feature = "std"), test))]
fn powi_by_squaring<F: Real>(mut x: F, n: i32) -> F {
    let mut bits = n.unsigned_abs();
    let mut r = F::ONE;
    loop {
        if bits & 1 == 1 {
            r *= x;
        }
        bits >>= 1;
        if bits == 0 {
            break;
        }
        x *= x;
    }
    if n < 0 { F::ONE / r } else { r }
}

/// A 7x7 matrix, the size of the plant's augmented system.
pub type Mat7 = SMatrix<f64, 7, 7>;

/// The matrix exponential: nalgebra's with `std`; without it, where nalgebra has none, Higham's
/// scaling and squaring with a Padé approximant (`pade_exp`, compiled without std).
pub fn expm(m: &Mat7) -> Mat7 {
    #[cfg(feature = "std")]
    return m.exp();
    #[cfg(not(feature = "std"))]
    return pade_exp(m);
}

/// Higham (2005), "The scaling and squaring method for the matrix exponential revisited": the
/// lowest Padé degree m in {3, 5, 7, 9} whose bound theta_m covers the 1-norm, else degree 13
/// after scaling by 2^-s, then s squarings. Double-precision backward error below 2^-53 for any
/// matrix. A singular denominator (not possible within the bounds, but NaNs get there) gives
/// NaNs, which the plant reports as an overflow.
#[cfg(any(not(feature = "std"), test))]
pub fn pade_exp(m: &Mat7) -> Mat7 {
    const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
    const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
    const B7: [f64; 8] = [17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0];
    const B9: [f64; 10] =
        [17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0, 2162160.0, 110880.0, 3960.0, 90.0, 1.0];
    const B13: [f64; 14] = [
        64764752532480000.0,
        32382376266240000.0,
        7771770303897600.0,
        1187353796428800.0,
        129060195264000.0,
        10559470521600.0,
        670442572800.0,
        33522128640.0,
        1323241920.0,
        40840800.0,
        960960.0,
        16380.0,
        182.0,
        1.0,
    ];
    const THETA13: f64 = 5.371920351148152;
    let one_norm = |a: &Mat7| a.column_iter().map(|c| c.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
    let id = Mat7::identity();
    // (U, V) of the degree-m approximant: exp(A) ~ (V - U)^-1 (V + U).
    let low_degree = |a: &Mat7, b: &[f64]| {
        let a2 = a * a;
        let (mut odd, mut even) = (id * b[1], id * b[0]);
        let mut power = id;
        for k in (2..b.len()).step_by(2) {
            power *= a2;
            even += power * b[k];
            if k + 1 < b.len() {
                odd += power * b[k + 1];
            }
        }
        (a * odd, even)
    };
    let norm = one_norm(m);
    // Higham's theta_m: the largest 1-norm for which degree m is accurate to 2^-53.
    let low_degrees: [(f64, &[f64]); 4] = [
        (1.495585217958292e-2, &B3),
        (2.53939833006323e-1, &B5),
        (9.504178996162932e-1, &B7),
        (2.097847961257068, &B9),
    ];
    let (u, v, squarings) = match low_degrees.into_iter().find(|(theta, _)| norm <= *theta) {
        Some((_, b)) => {
            let (u, v) = low_degree(m, b);
            (u, v, 0)
        }
        None => {
            // The smallest s with ||A/2^s|| <= theta13, by exact halvings (no log2 needed).
            let (mut s, mut scaled_norm) = (0, norm);
            while scaled_norm > THETA13 && s < 1100 {
                scaled_norm *= 0.5;
                s += 1;
            }
            let a = m * powi_by_squaring(0.5f64, s);
            let (a2, b) = (a * a, &B13);
            let (a4, a6) = (a2 * a2, a2 * a2 * a2);
            let u = a * (a6 * (a6 * b[13] + a4 * b[11] + a2 * b[9]) + a6 * b[7] + a4 * b[5] + a2 * b[3] + id * b[1]);
            let v = a6 * (a6 * b[12] + a4 * b[10] + a2 * b[8]) + a6 * b[6] + a4 * b[4] + a2 * b[2] + id * b[0];
            (u, v, s)
        }
    };
    let mut r = (v - u).lu().solve(&(v + u)).unwrap_or_else(|| Mat7::from_element(f64::NAN));
    for _ in 0..squarings {
        r = r * r;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powi_by_squaring_is_std_powi() {
        // Exponents not known at compile time, so std takes the same compiler-rt routine.
        let exponents: [i32; 7] = core::hint::black_box([-3, -2, 0, 1, 2, 3, 7]);
        for x in [0.3f64, -1.7, 12.5, 1e-3, 4.0] {
            for n in exponents {
                assert_eq!(powi_by_squaring(x, n).to_bits(), x.powi(n).to_bits(), "{x}^{n}");
            }
        }
    }

    /// Distance in units in the last place between two finite doubles of the same sign.
    #[cfg(not(feature = "std"))]
    fn ulps(a: f64, b: f64) -> u64 {
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Without `std` the crate's functions are libm's; the test harness still has std's (glibc's
    /// here) to compare with, over the ranges the controllers and roads use.
    #[cfg(not(feature = "std"))]
    #[test]
    fn libm_is_within_an_ulp_of_std() {
        let mut worst = [0u64; 4];
        for k in 1..=20_000 {
            let e = k as f64 * 1.7e-6; // fal's errors, 0 to 0.034
            for (i, alpha) in [0.25, 0.5, 0.75, 1.5].into_iter().enumerate() {
                worst[i] = worst[i].max(ulps(powf(e, alpha), e.powf(alpha)));
            }
        }
        assert!(worst.iter().all(|&w| w <= 1), "powf: {worst:?} ulps");
        for k in 0..20_000 {
            let x = k as f64 * 1e-3 - 10.0;
            assert!(ulps(exp(x), x.exp()) <= 1, "exp({x})");
            assert!(ulps(sin(x), x.sin()) <= 1, "sin({x})");
            assert!(ulps(cos(x), x.cos()) <= 1, "cos({x})");
            assert_eq!(sqrt(x.abs()).to_bits(), x.abs().sqrt().to_bits(), "sqrt is correctly rounded in both");
        }
    }

    #[test]
    fn pade_exp_of_a_rotation() {
        // The exponential is known in closed form; one angle per Padé degree (3, 5, 7, 9, and 13
        // with scaling).
        for t in [0.0025, 0.2, 0.9, 2.0, 2.5, 40.0] {
            // The rotation generator in the top left corner; exp of the zero rest is the identity.
            let mut rotation = Mat7::zeros();
            (rotation[(0, 1)], rotation[(1, 0)]) = (-t, t);
            let mut expected = Mat7::identity();
            expected.fixed_view_mut::<2, 2>(0, 0).copy_from(&SMatrix::<f64, 2, 2>::new(
                t.cos(),
                -t.sin(),
                t.sin(),
                t.cos(),
            ));
            assert!((pade_exp(&rotation) - expected).amax() < 1e-14, "t = {t}");
        }
    }
}
