//! Quadrature weights on a mode shape's own, possibly uneven, grid.
//!
//! Piecewise-quadratic (Simpson-type) rule on uneven panels of two intervals: exact for
//! cubics on each panel when the two intervals are equal, for quadratics otherwise, so
//! fourth-order (third on very uneven grids) where the shape is smooth, against the
//! trapezoid rule's second order. A panel whose intervals differ by more than a factor of 2
//! would get a negative weight from Simpson's rule; it falls back to the trapezoid rule so
//! that every weight stays positive (the φ²-weighted weights are then a distribution).

/// Weights w_i with ∫_{x_0}^{x_{n−1}} f dx ≈ Σ w_i f(x_i), for strictly increasing `x`.
/// All weights are positive and they sum to the length.
pub fn quadrature_weights(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut w = vec![0.0; n];
    if n < 2 {
        return w;
    }
    if n == 2 {
        let h = x[1] - x[0];
        return vec![0.5 * h, 0.5 * h];
    }
    let trap = |w: &mut [f64], i: usize| {
        let h = x[i + 1] - x[i];
        w[i] += 0.5 * h;
        w[i + 1] += 0.5 * h;
    };
    let mut i = 0;
    while i + 2 < n {
        let (h0, h1) = (x[i + 1] - x[i], x[i + 2] - x[i + 1]);
        if h1 <= 2.0 * h0 && h0 <= 2.0 * h1 {
            // Written in the ratio r = h1/h0 only, so that the weights scale exactly with x
            // (no h0·h1 to underflow on a grid in 1e-150 m or overflow on one in 1e155).
            let r = h1 / h0;
            let s = (h0 + h1) / 6.0;
            w[i] += s * (2.0 - r);
            w[i + 1] += s * (1.0 + r) * (1.0 + 1.0 / r);
            w[i + 2] += s * (2.0 - 1.0 / r);
        } else {
            trap(&mut w, i);
            trap(&mut w, i + 1);
        }
        i += 2;
    }
    if i + 1 < n {
        // One interval left over: integrate the quadratic through the last three points over
        // the last interval, unless that would make a weight non-positive.
        let (h0, h1) = (x[i] - x[i - 1], x[i + 1] - x[i]);
        let r = h1 / h0;
        let c0 = -h1 * r * r / (6.0 * (1.0 + r));
        let c1 = h1 * (r + 3.0) / 6.0;
        let c2 = h1 * (2.0 * r + 3.0) / (6.0 * (1.0 + r));
        if h1 <= 2.0 * h0 && h0 <= 2.0 * h1 && w[i - 1] + c0 > 0.0 {
            w[i - 1] += c0;
            w[i] += c1;
            w[i + 1] += c2;
        } else {
            trap(&mut w, i);
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    fn uneven(n: usize, len: f64) -> Vec<f64> {
        (0..n)
            .map(|i| {
                let u = i as f64 / (n - 1) as f64;
                len * (u + 0.12 * (2.0 * PI * u).sin() / (2.0 * PI))
            })
            .collect()
    }

    fn integrate(x: &[f64], f: impl Fn(f64) -> f64) -> f64 {
        quadrature_weights(x)
            .iter()
            .zip(x)
            .map(|(w, &x)| w * f(x))
            .sum()
    }

    #[test]
    fn exact_for_quadratics_on_any_grid() {
        for n in [3, 4, 5, 10, 11] {
            let x = uneven(n, 7.0);
            let got = integrate(&x, |x| 1.0 + 2.0 * x - 0.3 * x * x);
            let exact = 7.0 + 49.0 - 0.1 * 343.0;
            assert_relative_eq!(got, exact, max_relative = 1e-12);
        }
    }

    /// x enters only through ratios: a grid in 1e-150 m or 1e155 m gives the same weights,
    /// scaled, to rounding (h0·h1 would underflow or overflow there).
    #[test]
    fn weights_scale_with_x_at_any_magnitude() {
        let x = uneven(2501, 1000.0);
        let w = quadrature_weights(&x);
        for scale in [1e-153, 1e-3, 1e3, 1e152] {
            let xs: Vec<f64> = x.iter().map(|v| v * scale).collect();
            let ws = quadrature_weights(&xs);
            for (a, b) in w.iter().zip(&ws) {
                assert_relative_eq!(b / scale, *a, max_relative = 1e-9);
            }
        }
    }

    #[test]
    fn weights_are_positive_even_on_wild_grids() {
        let x = [0.0, 0.001, 5.0, 5.002, 5.003, 40.0, 41.0, 100.0];
        let w = quadrature_weights(&x);
        assert!(w.iter().all(|&w| w > 0.0), "{w:?}");
        assert_relative_eq!(w.iter().sum::<f64>(), 100.0, max_relative = 1e-12);
    }

    /// ∫ sin²(πx/L) dx = L/2 and ∫ sin⁴ = 3L/8 on uneven grids: the error falls at least as
    /// h³ (fourth order for near-uniform panels), far faster than the trapezoid's h².
    #[test]
    fn converges_on_a_sine_mode_at_high_order() {
        let len = 1088.0;
        let mut last = f64::INFINITY;
        for n in [21, 41, 81, 161, 321] {
            let x = uneven(n, len);
            let e2 = (integrate(&x, |x| (PI * x / len).sin().powi(2)) - len / 2.0).abs();
            let e4 = (integrate(&x, |x| (PI * x / len).sin().powi(4)) - 3.0 * len / 8.0).abs();
            let e = e2.max(e4) / len;
            assert!(e < last / 7.0 || e < 1e-13, "n = {n}: {e} after {last}");
            last = e;
        }
        assert!(last < 1e-9, "{last}");
    }
}
