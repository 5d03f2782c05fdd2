//! A coarse mode shape resampled by a cubic spline, for the span averages.
//!
//! H̄(a) = ∫ H1*(a|φ|) φ² dx / ∫ φ² dx is summed over the points of the shape. At a
//! point every 1/10 of a span (an FE export of ten elements) that sum does not resolve
//! H1*(a|φ(x)|) between the points, where a|φ| crosses Eq. 12's steep term: 11 points of a
//! half sine gave A_max 0.65 % and the required damping 2 % off the values of 20 001
//! points, and 3 points (0, 1, 0) the rigid deck's answer. Between the nodes of an FE
//! model the deflection is smooth (cubic within a beam element), so the shape is
//! interpolated by the natural cubic spline through its points (zero curvature at the ends,
//! as at a pinned or free end) and summed on a fine grid.
//!
//! Written here rather than taken from a crate: the Rust interpolation crates either work
//! on uniform grids or build general B-spline machinery, where this is one tridiagonal
//! solve on the shape's own uneven grid.

/// Resample when neighbouring points differ by more than this in |φ| (max |φ| = 1): about
/// 80 points a half wave. The girder model's shapes (8 samples an element) and dense FE
/// exports stay as they are.
pub const COARSE_STEP: f64 = 0.02;

/// Above this step the answer rests materially on the spline between the points (fewer
/// than about 30 points a half wave), and the user is told so; below it the spline only
/// adds resolution (its own error is below 1e-6 there).
pub const WARN_STEP: f64 = 0.1;

/// The resampled grid's largest step in φ, about (the spline may be a little steeper than
/// its chords).
pub const FINE_STEP: f64 = 0.002;

/// Most points of a resampled shape.
const MAX_POINTS: usize = 40_001;

/// The largest |Δφ| between neighbouring points.
pub fn largest_step(phi: &[f64]) -> f64 {
    phi.windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max)
}

/// Second derivatives M_i of the natural cubic spline through (x_i, y_i) (strictly
/// increasing x, at least 3 points; M_0 = M_{n−1} = 0), by the Thomas algorithm on
/// h_{i−1} M_{i−1} + 2 (h_{i−1} + h_i) M_i + h_i M_{i+1} = 6 (Δ_i − Δ_{i−1}),
/// Δ_i = (y_{i+1} − y_i)/h_i. The system is diagonally dominant: no pivoting needed.
fn natural_second_derivatives(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let slope: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
    // Unknowns M_1 … M_{n−2}: forward sweep, then back substitution.
    let k = n - 2;
    let mut diag = vec![0.0; k];
    let mut rhs = vec![0.0; k];
    for j in 0..k {
        let i = j + 1;
        diag[j] = 2.0 * (h[i - 1] + h[i]);
        rhs[j] = 6.0 * (slope[i] - slope[i - 1]);
        if j > 0 {
            let f = h[i - 1] / diag[j - 1];
            diag[j] -= f * h[i - 1];
            rhs[j] -= f * rhs[j - 1];
        }
    }
    for j in (0..k).rev() {
        let upper = if j + 1 < k { h[j + 1] * m[j + 2] } else { 0.0 };
        m[j + 1] = (rhs[j] - upper) / diag[j];
    }
    m
}

/// The equal sub-intervals each interval of a shape of `phi` (max |φ| = 1) is split into
/// when it is resampled; `None` when it is fine enough already (no step in φ above
/// [`COARSE_STEP`]).
pub fn subdivisions(phi: &[f64]) -> Option<usize> {
    let step = largest_step(phi);
    if step.is_nan() || step <= COARSE_STEP || phi.len() < 3 {
        return None;
    }
    let k = ((step / FINE_STEP).ceil() as usize)
        .min((MAX_POINTS - 1) / (phi.len() - 1))
        .max(1);
    (k > 1).then_some(k)
}

/// The number of points of the shape of `phi` resampled (see [`resampled`]), without
/// resampling it; `None` when it is not resampled.
pub fn resampled_len(phi: &[f64]) -> Option<usize> {
    subdivisions(phi).map(|k| (phi.len() - 1) * k + 1)
}

/// The shape (x, φ) resampled on equal sub-intervals of each of its intervals (its own
/// points kept), φ from the natural cubic spline through the points; `None` when the
/// shape is fine enough already (no step in φ above [`COARSE_STEP`]).
pub fn resampled(x: &[f64], phi: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    subdivisions(phi).map(|k| resampled_in(x, phi, k))
}

/// The shape (x, φ) on `k` equal sub-intervals of each of its intervals (its own points
/// kept), φ from the natural cubic spline through the points.
pub fn resampled_in(x: &[f64], phi: &[f64], k: usize) -> (Vec<f64>, Vec<f64>) {
    let intervals = x.len() - 1;
    let m = natural_second_derivatives(x, phi);
    let mut xs = Vec::with_capacity(intervals * k + 1);
    let mut ys = Vec::with_capacity(intervals * k + 1);
    for i in 0..intervals {
        let h = x[i + 1] - x[i];
        for j in 0..k {
            let t = j as f64 / k as f64;
            let u = 1.0 - t;
            xs.push(x[i] + t * h);
            ys.push(
                u * phi[i]
                    + t * phi[i + 1]
                    + h * h / 6.0 * ((u * u * u - u) * m[i] + (t * t * t - t) * m[i + 1]),
            );
        }
    }
    xs.push(x[intervals]);
    ys.push(phi[intervals]);
    (xs, ys)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn the_spline_reproduces_a_sine_between_its_points_and_keeps_them() {
        // 11 points of a half sine on an uneven grid.
        let x: Vec<f64> = (0..11)
            .map(|i| {
                let t = i as f64 / 10.0;
                100.0 * (t + 0.03 * (PI * t).sin())
            })
            .collect();
        let len = x[10];
        let phi: Vec<f64> = x.iter().map(|&v| (PI * v / len).sin()).collect();
        let (xs, ys) = resampled(&x, &phi).expect("coarse");
        assert_eq!(resampled_len(&phi), Some(xs.len()));
        // Steps of the chord's size: the spline is a little steeper than its chord in places.
        assert!(
            largest_step(&ys) <= FINE_STEP * 1.1,
            "{}",
            largest_step(&ys)
        );
        for (xi, pi) in x.iter().zip(&phi) {
            let j = xs.iter().position(|v| v == xi).expect("kept");
            assert_eq!(ys[j], *pi);
        }
        // The natural spline's error on a sine sampled every 1/10: a few 1e-4 (its end
        // curvature is the sine's, zero).
        let worst = xs
            .iter()
            .zip(&ys)
            .map(|(&v, &y)| (y - (PI * v / len).sin()).abs())
            .fold(0.0, f64::max);
        assert!(worst < 5e-4, "{worst}");
    }

    #[test]
    fn a_cubic_with_zero_end_curvature_is_reproduced_exactly() {
        // Linear functions are natural cubic splines: reproduced to rounding.
        let x = [0.0, 1.0, 3.0, 3.5, 7.0];
        let y: Vec<f64> = x.iter().map(|v| 0.2 * v - 0.1).collect();
        let m = natural_second_derivatives(&x, &y);
        assert!(m.iter().all(|v| v.abs() < 1e-15), "{m:?}");
    }

    #[test]
    fn fine_shapes_are_left_alone() {
        let x: Vec<f64> = (0..201).map(|i| i as f64).collect();
        let phi: Vec<f64> = x.iter().map(|&v| (PI * v / 200.0).sin()).collect();
        assert!(resampled(&x, &phi).is_none());
        assert!(resampled_len(&phi).is_none());
    }
}
