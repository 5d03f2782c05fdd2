//! The steady method (Eq. 11) in identification: steady points alone, or joined with a
//! transient curve of the same Ur.

use super::bootstrap;
use super::h1_curve::H1Curve;
use super::transient::interp;
use crate::aero::{AeroDamping, Curve};
use crate::rng::SplitMix64;

/// The offset δ(A) that makes a transient curve pass through steady points (A_j, h_j):
/// linear between the steady amplitudes inside the curve's range, constant beyond them (an
/// error in ξ0 shifts the transient H1* by a constant, which this removes). `None` when no
/// steady point falls in the range.
fn offset(curve_a: &[f64], curve_h: &[f64], steady: &[(f64, f64)]) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut pts: Vec<(f64, f64)> = steady
        .iter()
        .filter_map(|&(a, h)| {
            let t = interp(curve_a, curve_h, a);
            t.is_finite().then_some((a, h - t))
        })
        .collect();
    if pts.is_empty() {
        return None;
    }
    pts.sort_by(|x, y| x.0.total_cmp(&y.0));
    pts.dedup_by(|x, y| {
        if x.0 == y.0 {
            y.1 = 0.5 * (x.1 + y.1);
            true
        } else {
            false
        }
    });
    Some(pts.into_iter().unzip())
}

fn apply_offset(a: f64, off: &(Vec<f64>, Vec<f64>)) -> f64 {
    let (x, v) = off;
    if a <= x[0] {
        v[0]
    } else if a >= x[x.len() - 1] {
        v[v.len() - 1]
    } else {
        interp(x, v, a)
    }
}

/// Joins a transient curve with steady points (A_j, H1*_j = Sc_j·B/(2πD), Eq. 11) of the same
/// Ur, as the paper recommends (Sec. 4): the steady points, which the paper finds the more
/// reliable, fix the level (the transient curve is shifted through them by `offset`), and
/// the record gives the shape between and beyond them; steady points outside the record's
/// range are added as they are. Replicate b shifts transient replicate b through a point
/// resample of the steady points (`bootstrap` resamples when the transient has none).
pub fn combine_with_steady(
    transient: &H1Curve,
    steady: &[(f64, f64)],
    bootstrap_count: usize,
    seed: u64,
) -> H1Curve {
    let mut out = transient.clone();
    if steady.is_empty() {
        return out;
    }
    let (ta, th) = (&transient.amplitudes, &transient.h1);
    let (lo, hi) = (ta[0], ta[ta.len() - 1]);
    let mut grid: Vec<f64> = ta.clone();
    grid.extend(steady.iter().map(|p| p.0).filter(|&a| a < lo || a > hi));
    grid.extend(steady.iter().map(|p| p.0).filter(|&a| a >= lo && a <= hi));
    grid.sort_by(f64::total_cmp);
    grid.dedup_by(|x, y| (*x - *y).abs() <= 1e-12 * hi);
    // Steady-only values outside the record's range: PCHIP through the steady points.
    let steady_curve = |pts: &[(f64, f64)]| -> Option<Curve> {
        let mut p = pts.to_vec();
        p.sort_by(|x, y| x.0.total_cmp(&y.0));
        p.dedup_by(|x, y| x.0 == y.0);
        let (a, h): (Vec<f64>, Vec<f64>) = p.into_iter().unzip();
        Curve::new(1.0, a, h).ok()
    };
    let build = |a_t: &[f64], h_t: &[f64], pts: &[(f64, f64)]| -> Vec<f64> {
        let off = offset(a_t, h_t, pts);
        let sc = steady_curve(pts);
        grid.iter()
            .map(|&a| {
                let t = interp(a_t, h_t, a);
                if t.is_finite() {
                    off.as_ref().map_or(t, |o| t + apply_offset(a, o))
                } else if let Some(&(_, h)) = pts.iter().find(|p| p.0 == a) {
                    h
                } else {
                    sc.as_ref()
                        .map(|c| c.h1(a))
                        .filter(|v| v.is_finite())
                        .unwrap_or(f64::NAN)
                }
            })
            .collect()
    };
    out.h1 = build(ta, th, steady);
    let nrep = if transient.replicates.is_empty() {
        bootstrap_count
    } else {
        transient.replicates.len()
    };
    let mut rng = SplitMix64(seed ^ 0x0057_EAD1);
    out.replicates = (0..nrep)
        .map(|b| {
            let idx = bootstrap::resample_indices(steady.len(), &mut rng);
            let pts: Vec<(f64, f64)> = idx.iter().map(|&i| steady[i]).collect();
            match transient.replicates.get(b) {
                Some(r) => build(ta, r, &pts),
                None => build(ta, th, &pts),
            }
        })
        .collect();
    out.amplitudes = grid;
    out.methods.push("steady");
    let worst = steady
        .iter()
        .filter_map(|&(a, h)| {
            let t = interp(ta, th, a);
            t.is_finite().then(|| ((t - h) / h.abs().max(1e-12), a))
        })
        .max_by(|x, y| x.0.abs().total_cmp(&y.0.abs()));
    if let Some((rel, a)) = worst {
        if rel.abs() > 0.1 {
            out.warnings.push(format!(
                "the transient H1* differs from the steady point at A = {a:.5} by {:.0} %: check ξ0 and the records",
                100.0 * rel
            ));
        }
    }
    out
}

/// The H1* curve of steady points alone (Eq. 11), with point-resampling replicates evaluated
/// at the points' amplitudes.
pub fn steady_curve(steady: &[(f64, f64)], bootstrap_count: usize, seed: u64) -> H1Curve {
    let mut p = steady.to_vec();
    p.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (a, h): (Vec<f64>, Vec<f64>) = p.iter().copied().unzip();
    let mut rng = SplitMix64(seed ^ 0x0057_EAD2);
    let replicates = (0..bootstrap_count)
        .map(|_| {
            let idx = bootstrap::resample_indices(p.len(), &mut rng);
            let mut q: Vec<(f64, f64)> = idx.iter().map(|&i| p[i]).collect();
            q.sort_by(|x, y| x.0.total_cmp(&y.0));
            q.dedup_by(|x, y| x.0 == y.0);
            let (qa, qh): (Vec<f64>, Vec<f64>) = q.into_iter().unzip();
            match Curve::new(1.0, qa, qh) {
                Ok(c) => a
                    .iter()
                    .map(|&x| {
                        let v = c.h1(x);
                        if v.is_finite() {
                            v
                        } else {
                            f64::NAN
                        }
                    })
                    .collect(),
                Err(_) => vec![f64::NAN; a.len()],
            }
        })
        .collect();
    H1Curve {
        amplitudes: a,
        h1: h,
        replicates,
        methods: vec!["steady"],
        steady_amplitudes: Vec::new(),
        warnings: Vec::new(),
    }
}
