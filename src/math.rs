//! The float functions the crate uses, from `std` when it is there and from `libm` without it
//! (`no_std`, e.g. on a microcontroller). With `std` each is exactly the `f64` method the code
//! called before, so the std build's results are bit for bit unchanged; `libm`'s may differ in
//! the last ulp (the closed-loop difference is measured in BENCHMARKS.md).

use nalgebra::SMatrix;

macro_rules! unary {
    ($($(#[$doc:meta])* $name:ident => $libm:ident;)*) => {$(
        $(#[$doc])*
        #[inline]
        pub fn $name(x: f64) -> f64 {
            #[cfg(feature = "std")]
            return x.$name();
            #[cfg(not(feature = "std"))]
            return libm::$libm(x);
        }
    )*};
}

unary! {
    /// Square root (correctly rounded in both).
    sqrt => sqrt;
    /// e^x.
    exp => exp;
    /// Natural logarithm.
    ln => log;
    /// Sine.
    sin => sin;
    /// Cosine.
    cos => cos;
    /// Largest integer <= x (exact in both).
    floor => floor;
    /// Smallest integer >= x (exact in both).
    ceil => ceil;
    /// Nearest integer, halves away from zero (exact in both).
    round => round;
}

/// x^y.
#[inline]
pub fn powf(x: f64, y: f64) -> f64 {
    #[cfg(feature = "std")]
    return x.powf(y);
    #[cfg(not(feature = "std"))]
    return libm::pow(x, y);
}

/// x^n by repeated multiplication.
#[inline]
pub fn powi(x: f64, n: i32) -> f64 {
    #[cfg(feature = "std")]
    return x.powi(n);
    #[cfg(not(feature = "std"))]
    return powi_by_squaring(x, n);
}

/// compiler-rt's `__powidf2`, which `f64::powi` calls when the exponent is not a constant:
/// square-and-multiply from the lowest bit, then the reciprocal for a negative exponent.
#[cfg(any(not(feature = "std"), test))]
fn powi_by_squaring(mut x: f64, n: i32) -> f64 {
    let mut bits = n.unsigned_abs();
    let mut r = 1.0;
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
    if n < 0 { 1.0 / r } else { r }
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
            let a = m * powi_by_squaring(0.5, s);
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
        for x in [0.3, -1.7, 12.5, 1e-3, 4.0] {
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

    /// nalgebra's exponential, the reference, exists only with std.
    #[cfg(feature = "std")]
    #[test]
    fn pade_exp_matches_nalgebra_on_the_plant() {
        // The plant's augmented matrix at the steps the library uses.
        let plant = crate::plant::Plant::new(crate::plant::PlantParams::default()).unwrap();
        let (a, b) = plant.system_matrices();
        // Measured: 4.5e-15 of the largest entry at 1 ms, growing with the squarings to 1.3e-12 at
        // 1 s; the bounds leave a factor of about two.
        for (h, bound) in [(1e-4, 1e-15), (1e-3, 1e-14), (1e-2, 2e-13), (0.1, 5e-13), (1.0, 3e-12)] {
            let mut m = Mat7::zeros();
            m.fixed_view_mut::<5, 5>(0, 0).copy_from(&(a * h));
            m.fixed_view_mut::<5, 2>(0, 5).copy_from(&(b * h));
            let (ours, theirs) = (pade_exp(&m), m.exp());
            let relative = (ours - theirs).amax() / theirs.amax();
            assert!(relative <= bound, "h = {h}: {relative:e}");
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
