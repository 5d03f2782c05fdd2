//! A penalised regression spline (P-spline: cubic B-splines on uniform knots with a
//! second-difference penalty, Eilers & Marx 1996) for the smooth fit of ln A(t) and its
//! derivative, which the damping ξ_tot = −(d ln A/dt)/ω0 is made of.
//!
//! Written here rather than taken from a crate: it is short, and the bootstrap needs what
//! general smoothing crates do not expose, a factorisation of the normal equations kept for
//! cheap refits (λ included) of resampled data.

use nalgebra::{Cholesky, DMatrix, DVector};

/// A fitted cubic spline on uniform knots.
#[derive(Debug, Clone)]
pub struct Spline {
    t0: f64,
    h: f64,
    intervals: usize,
    coef: Vec<f64>,
}

/// Basis values (and derivatives, per unit t) of the four cubic B-splines alive at `t`.
#[inline]
fn basis(t0: f64, h: f64, intervals: usize, t: f64) -> (usize, [f64; 4], [f64; 4]) {
    let u = ((t - t0) / h).clamp(0.0, intervals as f64);
    let j = (u.floor() as usize).min(intervals - 1);
    let s = u - j as f64;
    let (s2, s3, r) = (s * s, s * s * s, 1.0 - s);
    let b = [
        r * r * r / 6.0,
        (3.0 * s3 - 6.0 * s2 + 4.0) / 6.0,
        (-3.0 * s3 + 3.0 * s2 + 3.0 * s + 1.0) / 6.0,
        s3 / 6.0,
    ];
    let d = [
        -r * r / 2.0 / h,
        (3.0 * s2 - 4.0 * s) / 2.0 / h,
        (-3.0 * s2 + 2.0 * s + 1.0) / 2.0 / h,
        s2 / 2.0 / h,
    ];
    (j, b, d)
}

impl Spline {
    /// Value at `t` (clamped to the knot range).
    pub fn value(&self, t: f64) -> f64 {
        let (j, b, _) = basis(self.t0, self.h, self.intervals, t);
        (0..4).map(|i| b[i] * self.coef[j + i]).sum()
    }

    /// Derivative at `t`.
    pub fn slope(&self, t: f64) -> f64 {
        let (j, _, d) = basis(self.t0, self.h, self.intervals, t);
        (0..4).map(|i| d[i] * self.coef[j + i]).sum()
    }
}

/// The basis of one data point: the first of the four B-splines alive there, their values
/// and their derivatives per unit t.
#[derive(Debug, Clone, Copy)]
struct Row {
    j: usize,
    b: [f64; 4],
    d: [f64; 4],
}

/// Data projected on the fit's diagonalised basis: b = Tᵀ BᵀW y, and the weighted residual
/// power of the unpenalised fit (λ = 0), so that the residual at any λ is
/// ρ0 + Σ b_k² (λd_k/(1 + λd_k))² (see [`PSplineFit`]).
struct Projection {
    b: DVector<f64>,
    rho0: f64,
}

/// A P-spline fit kept ready for refits of new data at the same times and weights.
///
/// The normal equations G + λP (G = BᵀWB, P the penalty) are diagonalised once for all λ
/// (Demmler–Reinsch: G = LLᵀ, L⁻¹PL⁻ᵀ = UDUᵀ, so c(λ) = T (Tᵀr ⊘ (1 + λd)) with T = L⁻ᵀU and
/// edf(λ) = Σ 1/(1 + λ d_k)). The residual is then diagonal too: with b = Tᵀr and ρ0 the
/// residual of the unpenalised fit, rss(λ) = ρ0 + Σ b_k² (λd_k/(1 + λd_k))² (TᵀGT = I but
/// for the 1e-10 ridge), so each λ that GCV tries costs O(number of B-splines), not a pass
/// over the data: choosing λ afresh for each bootstrap replicate, so that the bands include
/// the variability of λ itself, costs one projection of its data and one evaluation.
/// ρ0 is computed as a residual, not as yᵀWy − bᵀb: that difference cancels to nothing on a
/// clean record.
pub struct PSplineFit {
    /// The fitted spline.
    pub spline: Spline,
    /// The smoothing parameter chosen.
    pub lambda: f64,
    /// Effective degrees of freedom, trace of the hat matrix.
    pub edf: f64,
    /// Residuals y − s(t) at the data.
    pub residuals: Vec<f64>,
    rows: Vec<Row>,
    w: Vec<f64>,
    tmat: DMatrix<f64>,
    d: Vec<f64>,
    scale: f64,
    n_eff: f64,
    t0: f64,
    h: f64,
    intervals: usize,
}

impl std::fmt::Debug for PSplineFit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PSplineFit")
            .field("lambda", &self.lambda)
            .field("edf", &self.edf)
            .finish_non_exhaustive()
    }
}

/// Inflation of the degrees of freedom in GCV: plain GCV tends to undersmooth; 1.4 is the
/// usual remedy (Kim & Gu 2004).
const GCV_GAMMA: f64 = 1.4;

/// The λ used is GCV's times this: the slope (not the values) is wanted, and bands need a
/// bias small against their width, both of which call for less smoothing than GCV's
/// optimum for the values.
pub const UNDERSMOOTH: f64 = 0.1;

impl PSplineFit {
    /// Fits y(t) with weights `w` on `intervals` uniform knot intervals spanning the data,
    /// λ chosen by (inflated) generalised cross-validation with `corr` consecutive points
    /// counted as one independent observation: noise correlated over several samples would
    /// otherwise make GCV follow it (undersmooth).
    pub fn fit(t: &[f64], y: &[f64], w: &[f64], intervals: usize, corr: f64) -> Option<Self> {
        let n = t.len();
        let intervals = intervals.max(1);
        let nb = intervals + 3;
        if n < 8 {
            return None;
        }
        let t0 = t[0];
        let h = (t[n - 1] - t0) / intervals as f64;
        if h.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let rows: Vec<Row> = t
            .iter()
            .map(|&x| {
                let (j, b, d) = basis(t0, h, intervals, x);
                Row { j, b, d }
            })
            .collect();
        let mut g = DMatrix::<f64>::zeros(nb, nb);
        for (i, row) in rows.iter().enumerate() {
            for p in 0..4 {
                for q in 0..4 {
                    g[(row.j + p, row.j + q)] += w[i] * row.b[p] * row.b[q];
                }
            }
        }
        // Third-difference penalty DᵀD: its null space is the quadratics, so a heavily
        // smoothed fit bends like a local quadratic at the ends instead of flattening into a
        // straight line, which would bias the slope there.
        let mut pen = DMatrix::<f64>::zeros(nb, nb);
        for k in 0..nb.saturating_sub(3) {
            let d = [(k, -1.0), (k + 1, 3.0), (k + 2, -3.0), (k + 3, 1.0)];
            for &(a, x) in &d {
                for &(b, z) in &d {
                    pen[(a, b)] += x * z;
                }
            }
        }
        let ridge = 1e-10 * g.trace() / nb as f64;
        for k in 0..nb {
            g[(k, k)] += ridge;
        }
        let l = Cholesky::new(g)?.l();
        let x = l.solve_lower_triangular(&pen)?;
        let mut m = l.solve_lower_triangular(&x.transpose())?;
        m = (&m + m.transpose()) * 0.5;
        let eig = nalgebra::SymmetricEigen::new(m);
        let d: Vec<f64> = eig.eigenvalues.iter().map(|v| v.max(0.0)).collect();
        let tmat = l.transpose().solve_upper_triangular(&eig.eigenvectors)?;
        let dsum: f64 = d.iter().sum();
        let scale = if dsum > 0.0 { nb as f64 / dsum } else { 1.0 };
        let mut fit = Self {
            spline: Spline {
                t0,
                h,
                intervals,
                coef: vec![0.0; nb],
            },
            lambda: 0.0,
            edf: 0.0,
            residuals: Vec::new(),
            rows,
            w: w.to_vec(),
            tmat,
            d,
            scale,
            n_eff: n as f64 / corr.max(1.0),
            t0,
            h,
            intervals,
        };
        let proj = fit.project(y);
        let (c, lambda, edf) = fit.select(&proj, None);
        let spline = fit.spline_of(&c);
        fit.residuals = fit
            .rows
            .iter()
            .zip(y)
            .map(|(row, &v)| v - row_value(row, &c))
            .collect();
        fit.spline = spline;
        fit.lambda = lambda;
        fit.edf = edf;
        Some(fit)
    }

    /// b = Tᵀ BᵀW y and the residual power ρ0 of the unpenalised fit of `y`.
    fn project(&self, y: &[f64]) -> Projection {
        let nb = self.intervals + 3;
        let mut r = DVector::<f64>::zeros(nb);
        for ((row, &w), &v) in self.rows.iter().zip(&self.w).zip(y) {
            let wy = w * v;
            for p in 0..4 {
                r[row.j + p] += wy * row.b[p];
            }
        }
        let b = self.tmat.tr_mul(&r);
        let c0 = &self.tmat * &b;
        let rho0 = self
            .rows
            .iter()
            .zip(&self.w)
            .zip(y)
            .map(|((row, &w), &v)| w * (v - row_value(row, &c0)).powi(2))
            .sum();
        Projection { b, rho0 }
    }

    /// The coefficients at `lambda` of projected data.
    fn coefficients(&self, b: &DVector<f64>, lambda: f64) -> DVector<f64> {
        let z = DVector::from_iterator(
            b.len(),
            b.iter()
                .zip(&self.d)
                .map(|(bi, di)| bi / (1.0 + lambda * di)),
        );
        &self.tmat * z
    }

    fn edf_at(&self, lambda: f64) -> f64 {
        self.d.iter().map(|di| 1.0 / (1.0 + lambda * di)).sum()
    }

    fn spline_of(&self, c: &DVector<f64>) -> Spline {
        Spline {
            t0: self.t0,
            h: self.h,
            intervals: self.intervals,
            coef: c.iter().copied().collect(),
        }
    }

    /// GCV's λ (times [`UNDERSMOOTH`]) for projected data, and the coefficients and edf
    /// there; with `near` (a log10 λ/scale) the search is confined to a decade either side
    /// of it.
    fn select(&self, proj: &Projection, near: Option<f64>) -> (DVector<f64>, f64, f64) {
        let n = self.rows.len() as f64;
        let gcv = |log_l: f64| -> f64 {
            let lam = self.scale * 10f64.powf(log_l);
            let (mut edf, mut shrunk) = (0.0, 0.0);
            for (bk, dk) in proj.b.iter().zip(&self.d) {
                let f = 1.0 / (1.0 + lam * dk);
                edf += f;
                shrunk += (bk * (1.0 - f)).powi(2);
            }
            let denom = 1.0 - GCV_GAMMA * edf / self.n_eff;
            if denom <= 0.0 {
                return f64::INFINITY;
            }
            (proj.rho0 + shrunk) / n / (denom * denom)
        };
        // Coarse grid, then golden-section refinement around the best point.
        let grid: Vec<f64> = match near {
            None => (0..=28).map(|i| -8.0 + 0.5 * i as f64).collect(),
            Some(c) => (0..=4).map(|i| c - 1.0 + 0.5 * i as f64).collect(),
        };
        let vals: Vec<f64> = grid.iter().map(|&g| gcv(g)).collect();
        let ibest = (0..grid.len())
            .min_by(|&a, &b| vals[a].total_cmp(&vals[b]))
            .expect("non-empty grid");
        let (mut a, mut bnd) = (
            grid[ibest.saturating_sub(1)],
            grid[(ibest + 1).min(grid.len() - 1)],
        );
        let g = 0.618_033_988_749_895;
        let (mut x1, mut x2) = (bnd - g * (bnd - a), a + g * (bnd - a));
        let (mut f1, mut f2) = (gcv(x1), gcv(x2));
        for _ in 0..if near.is_some() { 6 } else { 12 } {
            if f1 < f2 {
                bnd = x2;
                x2 = x1;
                f2 = f1;
                x1 = bnd - g * (bnd - a);
                f1 = gcv(x1);
            } else {
                a = x1;
                x1 = x2;
                f1 = f2;
                x2 = a + g * (bnd - a);
                f2 = gcv(x2);
            }
        }
        let mut log_l = if f1 < f2 { x1 } else { x2 };
        if vals[ibest] < f1.min(f2) {
            log_l = grid[ibest];
        }
        let lambda = self.scale * 10f64.powf(log_l) * UNDERSMOOTH;
        (
            self.coefficients(&proj.b, lambda),
            lambda,
            self.edf_at(lambda),
        )
    }

    /// b = Tᵀ BᵀW y alone (a refit at fixed λ needs no residual).
    fn project_b(&self, y: &[f64]) -> DVector<f64> {
        let nb = self.intervals + 3;
        let mut r = DVector::<f64>::zeros(nb);
        for ((row, &w), &v) in self.rows.iter().zip(&self.w).zip(y) {
            let wy = w * v;
            for p in 0..4 {
                r[row.j + p] += wy * row.b[p];
            }
        }
        self.tmat.tr_mul(&r)
    }

    /// The spline through new data `y` at the same times and weights, λ chosen afresh (the
    /// bootstrap takes [`PSplineFit::refit_at_data`]).
    #[cfg(test)]
    pub fn refit(&self, y: &[f64]) -> Spline {
        let (c, _, _) = self.select(&self.project(y), Some(self.near()));
        self.spline_of(&c)
    }

    /// The log10 λ/scale of GCV's choice for the fitted data, where a refit's search
    /// centres.
    fn near(&self) -> f64 {
        (self.lambda / (self.scale * UNDERSMOOTH)).log10()
    }

    /// A refit of new data `y` at the same times and weights (λ chosen afresh, or this
    /// fit's when `fixed`), evaluated at the data's own times: the values into `value` and
    /// the slopes into `slope`. What a bootstrap replicate needs, without a spline built
    /// and its basis evaluated again at every point.
    pub fn refit_at_data(&self, y: &[f64], fixed: bool, value: &mut [f64], slope: &mut [f64]) {
        let c = if fixed {
            self.coefficients(&self.project_b(y), self.lambda)
        } else {
            self.select(&self.project(y), Some(self.near())).0
        };
        for ((row, v), s) in self.rows.iter().zip(value.iter_mut()).zip(slope.iter_mut()) {
            let (mut a, mut b) = (0.0, 0.0);
            for p in 0..4 {
                a += row.b[p] * c[row.j + p];
                b += row.d[p] * c[row.j + p];
            }
            *v = a;
            *s = b;
        }
    }
}

/// The spline with coefficients `c` at a data row.
#[inline]
fn row_value(row: &Row, c: &DVector<f64>) -> f64 {
    (0..4).map(|p| row.b[p] * c[row.j + p]).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reproduces_a_smooth_curve_and_its_slope() {
        let t: Vec<f64> = (0..400).map(|i| i as f64 * 0.05).collect();
        let y: Vec<f64> = t.iter().map(|&x| (0.3 * x).sin() - 0.1 * x).collect();
        let w = vec![1.0; t.len()];
        let f = PSplineFit::fit(&t, &y, &w, 40, 1.0).unwrap();
        for &x in &t[20..380] {
            assert!((f.spline.value(x) - ((0.3 * x).sin() - 0.1 * x)).abs() < 1e-5);
            assert!((f.spline.slope(x) - (0.3 * (0.3 * x).cos() - 0.1)).abs() < 1e-4);
        }
    }

    /// GCV's residual from the diagonalised basis, ρ0 + Σ b_k²(λd_k/(1 + λd_k))², is the
    /// residual of the fit at λ computed over the data (but for the ridge), and the refit at the data's own
    /// times is the refitted spline there.
    #[test]
    fn the_diagonal_residual_is_the_residual_over_the_data() {
        let mut rng = crate::testing::SplitMix64(11);
        let t: Vec<f64> = (0..1500).map(|i| i as f64 * 0.02).collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&x| {
                -0.1 * x + 0.2 * (0.4 * x).sin() + 0.003 * super::super::synthetic::gauss(&mut rng)
            })
            .collect();
        let w: Vec<f64> = t.iter().map(|&x| (-0.05 * x).exp()).collect();
        let f = PSplineFit::fit(&t, &y, &w, 30, 3.0).unwrap();
        let proj = f.project(&y);
        for lam in [0.0, 1e-3 * f.scale, f.lambda, 10.0 * f.scale, 1e4 * f.scale] {
            let c = f.coefficients(&proj.b, lam);
            let direct: f64 = f
                .rows
                .iter()
                .zip(&w)
                .zip(&y)
                .map(|((row, &wi), &v)| wi * (v - row_value(row, &c)).powi(2))
                .sum();
            let diag = proj.rho0
                + proj
                    .b
                    .iter()
                    .zip(&f.d)
                    .map(|(b, d)| (b * lam * d / (1.0 + lam * d)).powi(2))
                    .sum::<f64>();
            // (the 1e-10 ridge leaves a few parts in 10⁸)
            assert!(
                (diag / direct - 1.0).abs() < 1e-6,
                "λ {lam}: {diag} vs {direct}"
            );
        }
        let (mut v, mut s) = (vec![0.0; t.len()], vec![0.0; t.len()]);
        f.refit_at_data(&y, false, &mut v, &mut s);
        let again = f.refit(&y);
        for (i, &x) in t.iter().enumerate() {
            assert!((v[i] - again.value(x)).abs() < 1e-12);
            assert!((s[i] - again.slope(x)).abs() < 1e-9);
        }
        f.refit_at_data(&y, true, &mut v, &mut s);
        for (i, &x) in t.iter().enumerate().step_by(7) {
            assert!((v[i] - f.spline.value(x)).abs() < 1e-12);
        }
    }

    #[test]
    fn smooths_noise_and_refits_cheaply() {
        let mut rng = crate::testing::SplitMix64(3);
        let t: Vec<f64> = (0..2000).map(|i| i as f64 * 0.01).collect();
        let truth = |x: f64| -0.2 * x + 0.05 * (0.5 * x).cos();
        let y: Vec<f64> = t
            .iter()
            .map(|&x| truth(x) + 0.01 * super::super::synthetic::gauss(&mut rng))
            .collect();
        let w = vec![1.0; t.len()];
        let f = PSplineFit::fit(&t, &y, &w, 50, 1.0).unwrap();
        let worst = t[100..1900]
            .iter()
            .map(|&x| (f.spline.slope(x) - (-0.2 - 0.025 * (0.5 * x).sin())).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.02, "{worst}");
        let again = f.refit(&y);
        assert!((again.value(7.0) - f.spline.value(7.0)).abs() < 1e-12);
    }
}
