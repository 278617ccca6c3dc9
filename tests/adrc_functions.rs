//! Properties of Han's nonlinear functions `fal` and `fhan`.

use vcm_adrc::adrc::{fal, fhan};

fn grid(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f64> + Clone {
    (0..n).map(move |i| lo + (hi - lo) * (i as f64 + 0.37) / n as f64)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn fal_is_odd_and_continuous_at_its_zone_boundary() {
    for (alpha, delta) in [(0.5, 0.005), (0.25, 0.005), (0.75, 0.01), (1.5, 0.005)] {
        // Both branches give delta^alpha at |e| = delta.
        assert!(close(fal(delta, alpha, delta), delta.powf(alpha), 1e-14));
        let eps = 1e-12 * delta;
        let jump = (fal(delta + eps, alpha, delta) - fal(delta - eps, alpha, delta)).abs();
        assert!(jump < 1e-9 * delta.powf(alpha), "alpha {alpha}: jump {jump:e}");
        for e in grid(-0.05, 0.05, 101) {
            assert_eq!(fal(-e, alpha, delta), -fal(e, alpha, delta));
        }
    }
}

#[test]
fn fal_is_linear_with_slope_delta_to_alpha_minus_one_inside_the_zone() {
    let (alpha, delta) = (0.5, 0.005_f64);
    let slope = delta.powf(alpha - 1.0);
    for e in grid(-delta, delta, 50) {
        assert!(close(fal(e, alpha, delta), slope * e, 1e-14));
    }
    // ... and a power law outside it.
    assert!(close(fal(0.04, alpha, delta), 0.04f64.sqrt(), 1e-14));
}

/// Han's closed form of fhan (Han 2009, "From PID to active disturbance rejection control",
/// IEEE TIE 56(3), eq. (20)), written with sign tests instead of branches.
fn fhan_han_2009(x1: f64, x2: f64, r: f64, h: f64) -> f64 {
    let sign = |v: f64| {
        if v > 0.0 {
            1.0
        } else if v < 0.0 {
            -1.0
        } else {
            0.0
        }
    };
    let d = r * h * h;
    let a0 = h * x2;
    let y = x1 + a0;
    let a1 = (d * (d + 8.0 * y.abs())).sqrt();
    let a2 = a0 + sign(y) * (a1 - d) / 2.0;
    let sy = (sign(y + d) - sign(y - d)) / 2.0;
    let a = (a0 + y - a2) * sy + a2;
    let sa = (sign(a + d) - sign(a - d)) / 2.0;
    -r * (a / d - sign(a)) * sa - r * sign(a)
}

#[test]
fn fhan_equals_hans_closed_form_on_a_grid() {
    for (r, h0) in [(10.0, 0.005), (100.0, 0.01), (1.0, 0.001)] {
        for x1 in grid(-0.03, 0.03, 61) {
            for x2 in grid(-0.5, 0.5, 61) {
                let ours = fhan(x1, x2, r, h0);
                let han = fhan_han_2009(x1, x2, r, h0);
                assert!(close(ours, han, 1e-9), "r {r}, h0 {h0}, x = ({x1}, {x2}): {ours} vs {han}");
            }
        }
    }
}

#[test]
fn fhan_is_odd_bounded_and_continuous_across_its_zones() {
    let (r, h0) = (10.0, 0.005);
    for x1 in grid(-0.03, 0.03, 41) {
        for x2 in grid(-0.5, 0.5, 41) {
            let f = fhan(x1, x2, r, h0);
            assert_eq!(fhan(-x1, -x2, r, h0), -f);
            assert!(f.abs() <= r);
        }
    }
    // A fine sweep through both boundaries (|y| = h0^2*r and |a| = r*h0): no jumps larger than
    // the slope allows.
    let x2 = 0.01;
    let n = 200_000;
    let xs: Vec<f64> = (0..=n).map(|i| -0.002 + 0.004 * i as f64 / n as f64).collect();
    let max_jump = xs.windows(2).map(|w| (fhan(w[1], x2, r, h0) - fhan(w[0], x2, r, h0)).abs()).fold(0.0, f64::max);
    // Steepest slope: d fhan/d x1 = -r/(d*h0) = -1/h0^2 in the linear zone.
    let step = 0.004 / n as f64;
    assert!(max_jump <= 1.01 * step / (h0 * h0), "max jump {max_jump:e}");
}
