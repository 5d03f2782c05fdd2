//! Points on the upper envelope of H1* from test data, and the fit of Eq. 12 (and of the
//! van der Pol polynomial) to them.
//!
//! Each steady amplitude A measured at Scruton number Sc gives one point
//! H1*(A) = Sc·B/(2πD) (Eq. 11); a peak amplitude over all Ur is a point on H1*max itself.
//!
//! The fit of Eq. 12 uses variable projection: for fixed decay scales c_i the P's are linear
//! and are solved exactly by least squares, so the search runs over the n scales alone, on a
//! log-spaced grid (every start is tried, so the answer does not depend on luck) followed by
//! a Levenberg–Marquardt polish. With at most three nonlinear parameters a hand-written LM
//! is shorter and faster than wrapping a general crate; the linear solves use nalgebra's SVD.

use crate::aero::{AeroDamping, Curve, Envelope, Family, Term, VanDerPol};
use crate::error::{Error, Result};
use crate::response::SteadySolver;
use crate::section::Section;
use nalgebra::{DMatrix, DVector};

/// Where an envelope point came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Source {
    /// The upper boundary of a tabulated family, at the Ur of the maximising curve.
    Family {
        /// Reduced speed of the curve that is highest at this amplitude.
        ur: f64,
    },
    /// The upper boundary of the curves built from steady amplitudes (Eq. 11).
    Steady {
        /// Reduced speed of the curve that is highest at this amplitude.
        ur: f64,
    },
    /// A peak amplitude measured at a Scruton number.
    Peak {
        /// The Scruton number of the test.
        scruton: f64,
    },
}

/// A point (A, H1*max(A)) of the envelope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvelopePoint {
    /// Amplitude A = y/D.
    pub amplitude: f64,
    /// H1*max at that amplitude.
    pub h1: f64,
    /// Its origin.
    pub source: Source,
}

/// Builds the H1*(A, K) curves of steady amplitudes measured at several Scruton numbers,
/// one curve per Ur: each (Ur, Sc, A) is the point (A, Sc·B/(2πD)) of curve Ur (Eq. 11).
pub fn steady_family(section: &Section, rows: &[(f64, f64, f64)]) -> Result<Family> {
    let mut rows: Vec<(f64, f64, f64)> = rows.to_vec();
    rows.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.2.total_cmp(&y.2)));
    let mut curves = Vec::new();
    for group in rows.chunk_by(|x, y| x.0 == y.0) {
        let a = group.iter().map(|r| r.2).collect();
        let h = group.iter().map(|r| section.damping_level(r.1)).collect();
        curves.push(Curve::new(group[0].0, a, h)?);
    }
    Family::new(curves)
}

/// Envelope points from peak amplitudes measured at several Scruton numbers.
pub fn peak_points(section: &Section, rows: &[(f64, f64)]) -> Vec<EnvelopePoint> {
    rows.iter()
        .map(|&(sc, a)| EnvelopePoint {
            amplitude: a,
            h1: section.damping_level(sc),
            source: Source::Peak { scruton: sc },
        })
        .collect()
}

/// Envelope points on the upper boundary of a family (max over Ur on the union of the
/// amplitude grids); `steady` marks a family made from steady amplitudes.
pub fn boundary_points(family: &Family, steady: bool) -> Vec<EnvelopePoint> {
    family
        .upper_boundary_points()
        .into_iter()
        .map(|(amplitude, h1, ur)| EnvelopePoint {
            amplitude,
            h1,
            source: if steady {
                Source::Steady { ur }
            } else {
                Source::Family { ur }
            },
        })
        .collect()
}

/// How many exponential terms of Eq. 12 to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Terms {
    /// Exactly this many (1 to 3).
    Fixed(usize),
    /// The number with the smallest corrected Akaike information criterion (AICc), among those
    /// the data can support.
    Auto,
}

/// The result of fitting Eq. 12.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeFit {
    /// The fitted envelope, carrying the data's amplitude range.
    pub envelope: Envelope,
    /// RMS residual in H1*.
    pub rms_h1: f64,
    /// RMS error of the amplitudes the fit predicts at the points' damping levels.
    pub rms_amplitude: f64,
    /// Largest relative error of a predicted amplitude.
    pub max_relative_amplitude: f64,
    /// The amplitude range [min, max] of the data.
    pub amplitude_range: (f64, f64),
    /// AICc of every candidate number of terms tried, (n, AICc).
    pub criterion: Vec<(usize, f64)>,
    /// Largest amount by which the fit passes below a data point, with that point's amplitude
    /// (A, H1*data − H1*fit); `None` when the fit is on or above every point.
    pub undershoot: Option<(f64, f64)>,
    /// Amplitude predicted by the fit at each point's level, in the order of the points.
    pub predicted: Vec<f64>,
}

/// The result of fitting the van der Pol polynomial H1* = c0 + c2 A² to the same points.
#[derive(Debug, Clone, PartialEq)]
pub struct VanDerPolFit {
    /// The fitted model.
    pub model: VanDerPol,
    /// RMS residual in H1*.
    pub rms_h1: f64,
}

fn check_points(points: &[EnvelopePoint]) -> Result<(Vec<f64>, Vec<f64>)> {
    let a: Vec<f64> = points.iter().map(|p| p.amplitude).collect();
    let h: Vec<f64> = points.iter().map(|p| p.h1).collect();
    if a.iter().chain(&h).any(|v| !v.is_finite()) {
        return Err(Error::Fit("an envelope point is not finite".into()));
    }
    let lo = a.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if a.len() < 2 || hi <= lo {
        return Err(Error::Fit(format!(
            "need points at two or more different amplitudes, got {}",
            a.len()
        )));
    }
    Ok((a, h))
}

/// Least-squares P's for fixed scales `c`: returns (P0, P1..Pn, residual sum of squares).
///
/// Modified Gram–Schmidt QR with one re-orthogonalisation pass, written out for the at most
/// four columns of Eq. 12: the grid search calls this hundreds of times per fit, and a general
/// dense solver spends more time allocating than computing at this size. A column that is
/// (numerically) a combination of the others makes the problem singular: `None`, and the
/// grid point is skipped.
fn unconstrained_solve(a: &[f64], h: &[f64], c: &[f64]) -> Option<(Vec<f64>, f64)> {
    let m = a.len();
    let k = c.len() + 1;
    let mut q = vec![0.0; m * k];
    for i in 0..m {
        q[i] = 1.0;
        for (j, cj) in c.iter().enumerate() {
            q[(j + 1) * m + i] = (-a[i] / cj).exp();
        }
    }
    let mut r = [[0.0f64; 4]; 4];
    for j in 0..k {
        let norm0 = q[j * m..(j + 1) * m]
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        for _pass in 0..2 {
            for l in 0..j {
                let dot: f64 = (0..m).map(|i| q[l * m + i] * q[j * m + i]).sum();
                r[l][j] += dot;
                for i in 0..m {
                    q[j * m + i] -= dot * q[l * m + i];
                }
            }
        }
        let norm = q[j * m..(j + 1) * m]
            .iter()
            .map(|x| x * x)
            .sum::<f64>()
            .sqrt();
        if !norm.is_finite() || norm <= 1e-7 * norm0 {
            return None;
        }
        r[j][j] = norm;
        for i in 0..m {
            q[j * m + i] /= norm;
        }
    }
    // Qᵀh, then back substitution.
    let qth: Vec<f64> = (0..k)
        .map(|j| (0..m).map(|i| q[j * m + i] * h[i]).sum())
        .collect();
    let mut p = vec![0.0; k];
    for j in (0..k).rev() {
        let s: f64 = (j + 1..k).map(|l| r[j][l] * p[l]).sum();
        p[j] = (qth[j] - s) / r[j][j];
    }
    let rss = h.iter().map(|x| x * x).sum::<f64>() - qth.iter().map(|x| x * x).sum::<f64>();
    // The shortcut ‖h‖² − ‖Qᵀh‖² loses digits when the fit is nearly exact: recompute then.
    let rss = if rss > 1e-8 * h.iter().map(|x| x * x).sum::<f64>() {
        rss
    } else {
        a.iter()
            .zip(h)
            .map(|(&ai, &hi)| {
                let f = p[0]
                    + c.iter()
                        .zip(&p[1..])
                        .map(|(cj, pj)| pj * (-ai / cj).exp())
                        .sum::<f64>();
                (f - hi) * (f - hi)
            })
            .sum()
    };
    (rss.is_finite() && p.iter().all(|x| x.is_finite())).then_some((p, rss.max(0.0)))
}

/// Smallest ratio between two decay scales: closer terms are nearly collinear, and least
/// squares would pair them with huge opposite P's (a derivative in disguise, not Eq. 12).
const MIN_SCALE_RATIO: f64 = 1.2;

/// Least-squares P's for fixed scales `c` with P_i ≥ 0 for the exponential terms (P0 free):
/// Eq. 12 as an envelope that falls with amplitude, the shape of every envelope in the paper.
/// Without the bound, data that Eq. 12 does not suit are met by pairs of nearly equal scales
/// with huge opposite P's, whose limit P0 then lies above the data (unbounded growth).
/// The bound is enforced by trying every subset of terms (at most seven for three terms):
/// exact, and cheap at this size.
fn linear_solve(a: &[f64], h: &[f64], c: &[f64]) -> Option<(Vec<f64>, f64)> {
    let feasible = |p: &[f64]| p[1..].iter().all(|&x| x >= 0.0);
    if let Some(full) = unconstrained_solve(a, h, c) {
        if feasible(&full.0) {
            return Some(full);
        }
    }
    let n = c.len();
    let mut best: Option<(Vec<f64>, f64)> = None;
    for mask in 1u32..(1 << n) - 1 {
        let kept: Vec<usize> = (0..n).filter(|i| mask >> i & 1 == 1).collect();
        let sub: Vec<f64> = kept.iter().map(|&i| c[i]).collect();
        let Some((p, rss)) = unconstrained_solve(a, h, &sub) else {
            continue;
        };
        if feasible(&p) && best.as_ref().is_none_or(|b| rss < b.1) {
            let mut full = vec![0.0; n + 1];
            full[0] = p[0];
            for (k, &i) in kept.iter().enumerate() {
                full[i + 1] = p[k + 1];
            }
            best = Some((full, rss));
        }
    }
    best
}

fn projected_residuals(a: &[f64], h: &[f64], theta: &[f64]) -> Option<Vec<f64>> {
    let mut sorted = theta.to_vec();
    sorted.sort_by(f64::total_cmp);
    if sorted
        .windows(2)
        .any(|w| w[1] - w[0] < MIN_SCALE_RATIO.ln())
    {
        return None;
    }
    let c: Vec<f64> = theta.iter().map(|t| t.exp()).collect();
    let (p, _) = linear_solve(a, h, &c)?;
    Some(
        a.iter()
            .zip(h)
            .map(|(&ai, &hi)| {
                p[0] + c
                    .iter()
                    .zip(&p[1..])
                    .map(|(ci, pi)| pi * (-ai / ci).exp())
                    .sum::<f64>()
                    - hi
            })
            .collect(),
    )
}

/// Levenberg–Marquardt on the log-scales θ = ln c of the projected problem, finite-difference
/// Jacobian, θ kept inside [lo, hi].
fn polish(a: &[f64], h: &[f64], mut theta: Vec<f64>, lo: f64, hi: f64) -> Vec<f64> {
    let n = theta.len();
    let rss = |t: &[f64]| {
        projected_residuals(a, h, t).map_or(f64::INFINITY, |r| r.iter().map(|x| x * x).sum())
    };
    let mut f = rss(&theta);
    let mut mu = 1e-3;
    for _ in 0..50 {
        let Some(r) = projected_residuals(a, h, &theta) else {
            break;
        };
        let step = 1e-6;
        let mut jac = DMatrix::zeros(a.len(), n);
        for j in 0..n {
            let mut tp = theta.clone();
            let mut tm = theta.clone();
            tp[j] += step;
            tm[j] -= step;
            let (Some(rp), Some(rm)) = (
                projected_residuals(a, h, &tp),
                projected_residuals(a, h, &tm),
            ) else {
                return theta;
            };
            for i in 0..a.len() {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * step);
            }
        }
        let rv = DVector::from_vec(r);
        let jtj = jac.transpose() * &jac;
        let g = jac.transpose() * rv;
        let mut improved = false;
        for _ in 0..20 {
            let mut lhs = jtj.clone();
            for j in 0..n {
                lhs[(j, j)] += mu * (jtj[(j, j)] + 1e-12);
            }
            let Some(delta) = lhs.lu().solve(&(-&g)) else {
                break;
            };
            let cand: Vec<f64> = theta
                .iter()
                .zip(delta.iter())
                .map(|(t, d)| (t + d).clamp(lo, hi))
                .collect();
            let fc = rss(&cand);
            if fc < f {
                let rel = (f - fc) / f.max(f64::MIN_POSITIVE);
                theta = cand;
                f = fc;
                mu = (mu * 0.3).max(1e-12);
                improved = true;
                if rel < 1e-10 {
                    return theta;
                }
                break;
            }
            mu *= 10.0;
        }
        if !improved {
            break;
        }
    }
    theta
}

/// Best scales for `n` terms: every point of a log-spaced grid of ordered scale tuples is
/// tried, the best few are polished, and the best polished one is returned with its RSS.
fn best_scales(a: &[f64], h: &[f64], n: usize, lo: f64, hi: f64) -> Option<(Vec<f64>, f64)> {
    let grid_len = match n {
        1 => 60,
        2 => 28,
        _ => 12,
    };
    let grid: Vec<f64> = (0..grid_len)
        .map(|i| lo + (hi - lo) * i as f64 / (grid_len - 1) as f64)
        .collect();
    // Strictly increasing index tuples (c1 < c2 < …: the terms are interchangeable).
    let mut starts: Vec<(f64, Vec<f64>)> = Vec::new();
    for idx in increasing_tuples(grid_len, n) {
        let theta: Vec<f64> = idx.iter().map(|&i| grid[i]).collect();
        let c: Vec<f64> = theta.iter().map(|t| t.exp()).collect();
        if let Some((_, rss)) = linear_solve(a, h, &c) {
            starts.push((rss, theta));
        }
    }
    starts.sort_by(|x, y| x.0.total_cmp(&y.0));
    starts
        .into_iter()
        .take(3)
        .map(|(_, t)| {
            let t = polish(a, h, t, lo, hi);
            let c: Vec<f64> = t.iter().map(|x| x.exp()).collect();
            let rss = linear_solve(a, h, &c).map_or(f64::INFINITY, |s| s.1);
            (c, rss)
        })
        .min_by(|x, y| x.1.total_cmp(&y.1))
}

/// All strictly increasing `n`-tuples of indices below `len`, in lexicographic order.
fn increasing_tuples(len: usize, n: usize) -> Vec<Vec<usize>> {
    if n == 0 {
        return vec![Vec::new()];
    }
    let mut out = Vec::new();
    for t in increasing_tuples(len, n - 1) {
        let from = t.last().map_or(0, |&l| l + 1);
        for i in from..len {
            let mut u = t.clone();
            u.push(i);
            out.push(u);
        }
    }
    out
}

fn envelope_from(a: &[f64], h: &[f64], c: &[f64]) -> Result<Envelope> {
    let (p, _) =
        linear_solve(a, h, c).ok_or_else(|| Error::Fit("singular least-squares problem".into()))?;
    // A term held at P = 0 by the bound has no scale worth reporting: leave it out.
    let mut terms: Vec<Term> = c
        .iter()
        .zip(&p[1..])
        .filter(|(_, &p)| p > 0.0)
        .map(|(&c, &p)| Term { p, c })
        .collect();
    terms.sort_by(|x, y| x.c.total_cmp(&y.c));
    Envelope::new(p[0], terms)
}

/// Fits Eq. 12 to envelope points.
pub fn fit_envelope(points: &[EnvelopePoint], terms: Terms) -> Result<EnvelopeFit> {
    let (a, h) = check_points(points)?;
    let m = a.len();
    let amin = a.iter().copied().fold(f64::INFINITY, f64::min);
    let amax = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    // Decay scales much below the data's spacing or far above its range are indistinguishable
    // from a step or from the constant P0.
    let lo = ((amax - amin) / 200.0).max(amax * 1e-4).ln();
    let hi = (20.0 * amax).ln();
    let candidates: Vec<usize> = match terms {
        Terms::Fixed(n) if (1..=3).contains(&n) => {
            if m < 2 * n + 1 {
                return Err(Error::Fit(format!(
                    "{n} term(s) of Eq. 12 have {} parameters but there are only {m} points",
                    2 * n + 1
                )));
            }
            vec![n]
        }
        Terms::Fixed(n) => {
            return Err(Error::Fit(format!("number of terms {n} must be 1, 2 or 3")))
        }
        Terms::Auto => (1..=3).filter(|&n| m >= 2 * n + 3).collect(),
    };
    if candidates.is_empty() {
        return Err(Error::Fit(format!(
            "{m} points are too few to choose the number of terms (need 5)"
        )));
    }
    let mut criterion = Vec::new();
    let mut best: Option<(f64, Vec<f64>)> = None;
    for &n in &candidates {
        let (c, rss) = best_scales(&a, &h, n, lo, hi)
            .ok_or_else(|| Error::Fit("no start converged".into()))?;
        let k = (2 * n + 1) as f64;
        let mf = m as f64;
        let rss_floor = rss.max(1e-300 * mf);
        let aicc = if mf - k - 1.0 > 0.0 {
            mf * (rss_floor / mf).ln() + 2.0 * k + 2.0 * k * (k + 1.0) / (mf - k - 1.0)
        } else {
            f64::NAN
        };
        criterion.push((n, aicc));
        let better = match &best {
            None => true,
            Some((best_aicc, _)) => aicc < *best_aicc,
        };
        if better {
            best = Some((aicc, c));
        }
    }
    let (_, c) = best.expect("at least one candidate");
    let envelope = envelope_from(&a, &h, &c)?.with_data_range(amin, amax);
    let rms_h1 = (a
        .iter()
        .zip(&h)
        .map(|(&x, &y)| (envelope.h1(x) - y).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    // A handful of levels: a coarse sub-grid (the sweep's refined one would cost more to
    // build than the whole fit).
    let solver = SteadySolver::with_sub_grid(
        &envelope,
        crate::aero::SubGrid {
            initial: 64,
            max: 64,
        },
    );
    let predicted: Vec<f64> = h.iter().map(|&y| solver.peak(y).amplitude).collect();
    let rms_amplitude = (predicted
        .iter()
        .zip(&a)
        .map(|(p, x)| (p - x).powi(2))
        .sum::<f64>()
        / m as f64)
        .sqrt();
    let max_relative_amplitude = predicted
        .iter()
        .zip(&a)
        .map(|(p, x)| ((p - x) / x).abs())
        .fold(0.0, f64::max);
    let undershoot = a
        .iter()
        .zip(&h)
        .map(|(&x, &y)| (x, y - envelope.h1(x)))
        .filter(|d| d.1 > 1e-9 * (1.0 + d.1.abs()))
        .max_by(|x, y| x.1.total_cmp(&y.1));
    Ok(EnvelopeFit {
        envelope,
        rms_h1,
        rms_amplitude,
        max_relative_amplitude,
        amplitude_range: (amin, amax),
        criterion,
        undershoot,
        predicted,
    })
}

/// Fits the van der Pol describing function H1* = c0 + c2 A² (h0 = c0, ε = −4c2/c0) to the
/// same points, by linear least squares.
pub fn fit_van_der_pol(points: &[EnvelopePoint]) -> Result<VanDerPolFit> {
    let (a, h) = check_points(points)?;
    let x = DMatrix::from_fn(a.len(), 2, |i, j| if j == 0 { 1.0 } else { a[i] * a[i] });
    let y = DVector::from_column_slice(&h);
    let p = x
        .clone()
        .svd(true, true)
        .solve(&y, 1e-14)
        .map_err(|e| Error::Fit(e.to_string()))?;
    let model = VanDerPol::from_polynomial(p[0], p[1])?;
    let rms_h1 = ((&x * &p - &y).norm_squared() / a.len() as f64).sqrt();
    Ok(VanDerPolFit { model, rms_h1 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn pts(e: &Envelope, a: &[f64]) -> Vec<EnvelopePoint> {
        a.iter()
            .map(|&x| EnvelopePoint {
                amplitude: x,
                h1: e.h1(x),
                source: Source::Peak { scruton: 0.0 },
            })
            .collect()
    }

    #[test]
    fn recovers_an_exact_two_term_envelope() {
        let truth = Envelope::new(
            -0.6,
            vec![Term { p: 70.0, c: 0.006 }, Term { p: 14.0, c: 0.03 }],
        )
        .unwrap();
        let a: Vec<f64> = (0..15).map(|i| 0.005 + 0.005 * i as f64).collect();
        let fit = fit_envelope(&pts(&truth, &a), Terms::Fixed(2)).unwrap();
        assert!(fit.rms_h1 < 1e-8, "rms {}", fit.rms_h1);
        let t = fit.envelope.terms();
        assert_relative_eq!(t[0].c, 0.006, max_relative = 1e-5);
        assert_relative_eq!(t[1].c, 0.03, max_relative = 1e-5);
        assert_relative_eq!(fit.envelope.p0(), -0.6, max_relative = 1e-4);
    }

    #[test]
    fn auto_prefers_one_term_for_one_term_data_and_two_for_two() {
        let one = Envelope::new(-0.2, vec![Term { p: 30.0, c: 0.015 }]).unwrap();
        let a: Vec<f64> = (0..12).map(|i| 0.005 + 0.006 * i as f64).collect();
        // Deterministic "noise" so that the extra terms of n = 2 cannot fit it away for free.
        let mut p = pts(&one, &a);
        for (i, q) in p.iter_mut().enumerate() {
            q.h1 += 0.01 * if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        let fit = fit_envelope(&p, Terms::Auto).unwrap();
        assert_eq!(fit.envelope.terms().len(), 1, "{:?}", fit.criterion);
        let two = Envelope::new(
            -0.6,
            vec![Term { p: 70.0, c: 0.006 }, Term { p: 14.0, c: 0.03 }],
        )
        .unwrap();
        let mut p = pts(&two, &a);
        for (i, q) in p.iter_mut().enumerate() {
            q.h1 += 0.01 * if i % 2 == 0 { 1.0 } else { -1.0 };
        }
        let fit = fit_envelope(&p, Terms::Auto).unwrap();
        assert_eq!(fit.envelope.terms().len(), 2, "{:?}", fit.criterion);
    }

    #[test]
    fn van_der_pol_fit_recovers_its_polynomial() {
        let v = VanDerPol::new(20.0, 2000.0).unwrap();
        let p: Vec<EnvelopePoint> = [0.01, 0.02, 0.03, 0.04]
            .iter()
            .map(|&x| EnvelopePoint {
                amplitude: x,
                h1: v.h1(x),
                source: Source::Peak { scruton: 0.0 },
            })
            .collect();
        let f = fit_van_der_pol(&p).unwrap();
        assert_relative_eq!(f.model.h0, 20.0, max_relative = 1e-10);
        assert_relative_eq!(f.model.epsilon, 2000.0, max_relative = 1e-10);
    }

    #[test]
    fn steady_amplitudes_become_curves_per_ur() {
        let s = Section::new(0.3, 0.075).unwrap();
        let fam = steady_family(
            &s,
            &[
                (8.0, 10.0, 0.03),
                (8.0, 20.0, 0.02),
                (9.0, 5.0, 0.05),
                (9.0, 30.0, 0.01),
            ],
        )
        .unwrap();
        assert_eq!(fam.curves().len(), 2);
        assert_relative_eq!(fam.curves()[0].values()[0], s.damping_level(20.0));
        assert!(steady_family(&s, &[(8.0, 10.0, 0.03), (8.0, 20.0, 0.03)]).is_err());
    }

    #[test]
    fn the_fitted_terms_are_never_negative() {
        // Data with a hump Eq. 12 cannot follow: without the bound, least squares pairs two
        // nearly equal scales with huge opposite P's.
        let a: Vec<f64> = (0..20).map(|i| 0.004 + 0.0018 * i as f64).collect();
        let p: Vec<EnvelopePoint> = a
            .iter()
            .map(|&x| EnvelopePoint {
                amplitude: x,
                h1: 30.0 * (-x / 0.02).exp() + 4.0 * (-((x - 0.02) / 0.006).powi(2)).exp(),
                source: Source::Peak { scruton: 0.0 },
            })
            .collect();
        for terms in [Terms::Fixed(2), Terms::Fixed(3), Terms::Auto] {
            let fit = fit_envelope(&p, terms).unwrap();
            assert!(
                fit.envelope.terms().iter().all(|t| t.p > 0.0),
                "{:?}",
                fit.envelope
            );
            // A falling envelope: its limit lies below every data point.
            assert!(fit.envelope.p0() < p.iter().map(|q| q.h1).fold(f64::INFINITY, f64::min));
        }
    }

    #[test]
    fn too_few_points_are_refused() {
        let e = Envelope::new(0.0, vec![Term { p: 1.0, c: 0.01 }]).unwrap();
        assert!(fit_envelope(&pts(&e, &[0.01, 0.02, 0.03, 0.04]), Terms::Fixed(2)).is_err());
        assert!(fit_envelope(&pts(&e, &[0.01, 0.02, 0.03, 0.04]), Terms::Fixed(4)).is_err());
        assert!(fit_envelope(&pts(&e, &[0.01]), Terms::Fixed(1)).is_err());
    }
}

#[cfg(test)]
mod marra {
    //! The Marra et al. (2015) peak amplitudes of a B/D = 4 rectangle (examples/marra2015).
    use super::*;

    use crate::testing::MARRA_2015_PEAKS as PEAKS;

    #[test]
    fn two_terms_reproduce_every_measured_peak_within_5_percent() {
        let s = Section::new(0.3, 0.075).unwrap();
        let p = peak_points(&s, &PEAKS);
        let fit = fit_envelope(&p, Terms::Fixed(2)).unwrap();
        eprintln!(
            "{:?} {:?} {:?}",
            fit.envelope, fit.predicted, fit.max_relative_amplitude
        );
        assert!(
            fit.max_relative_amplitude < 0.05,
            "{}",
            fit.max_relative_amplitude
        );
        let auto = fit_envelope(&p, Terms::Auto).unwrap();
        eprintln!(
            "auto {:?} {:?}",
            auto.criterion, auto.max_relative_amplitude
        );
        // Van der Pol cannot follow them (docs/model.md): it misses some peak by far more.
        let v = fit_van_der_pol(&p).unwrap();
        let worst = PEAKS
            .iter()
            .map(|&(sc, a)| {
                (v.model.rigid_amplitude(s.damping_level(sc)).unwrap_or(0.0) - a).abs() / a
            })
            .fold(0.0, f64::max);
        eprintln!("vdp {:?} worst {worst}", v.model);
        assert!(worst > 0.2, "{worst}");
    }
}
