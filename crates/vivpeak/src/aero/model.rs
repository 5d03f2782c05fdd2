//! The envelope model H1*max(A) as a case uses it: Eq. 12, or — when no Eq. 12 is wanted
//! (`[aero] fit = "none"`) — the measured upper boundary itself, interpolated monotonically.

use super::{AeroDamping, Curve, Envelope, Family, SubGrid};
use crate::error::{Error, Result};

/// H1*max(A): the fitted or given Eq. 12, or the data's upper boundary without a fit.
#[derive(Debug, Clone, PartialEq)]
pub enum EnvelopeModel {
    /// Eq. 12, P0 + Σ P_i exp(−A/c_i).
    Eq12(Envelope),
    /// The envelope points (the exact upper boundary of the curves at every amplitude of
    /// their grids, and the peak points) joined by monotone cubic Hermite interpolation
    /// (PCHIP). Defined only over the data's amplitude range: below it a mode's span average
    /// holds it at its first value, above it the answer is "above the data".
    Boundary(Curve),
}

impl EnvelopeModel {
    /// The boundary model through envelope points (A, H1*max): sorted by A, the largest H1*
    /// kept where several points share an amplitude. Needs two distinct amplitudes.
    pub fn boundary(points: &[(f64, f64)]) -> Result<Self> {
        let mut pts: Vec<(f64, f64)> = points.to_vec();
        if pts.iter().any(|p| !(p.0.is_finite() && p.1.is_finite())) {
            return Err(Error::Fit("an envelope point is not finite".into()));
        }
        pts.sort_by(|x, y| x.0.total_cmp(&y.0).then(y.1.total_cmp(&x.1)));
        pts.dedup_by(|later, first| later.0 == first.0);
        let (a, h): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
        if a.len() < 2 {
            return Err(Error::Fit(
                "the upper boundary needs points at two or more different amplitudes".into(),
            ));
        }
        Ok(Self::Boundary(Curve::unlabelled(a, h)?))
    }

    /// The boundary model through envelope points (as [`Self::boundary`]) that is nowhere
    /// below `upper`, the exact upper boundary of the family the points came from (the
    /// maximum over its PCHIP curves, Eq. 9, which the DF model uses). PCHIP through the
    /// points alone dips below that maximum where the curve on top changes (its slope at a
    /// point there blends both curves'): the boundary's kinks are added as points, then the
    /// exact value wherever the interpolant misses it by more than 1e-9 of its size, pass by
    /// pass (the data's own points stay points).
    pub fn boundary_over(points: &[(f64, f64)], upper: &super::UpperEnvelope) -> Result<Self> {
        /// Relative undershoot allowed; passes and added points at most.
        const TOL: f64 = 1e-9;
        const PASSES: usize = 40;
        const MAX_ADDED: usize = 4096;
        let mut pts = points.to_vec();
        pts.extend(
            upper
                .monotone_breaks()
                .into_iter()
                .map(|b| (b, upper.h1(b)))
                .filter(|p| p.1.is_finite()),
        );
        let mut added = 0;
        // The points added by the last pass (none before the first, which looks at every
        // piece): a point moves the interpolant only on the pieces within two knots of it.
        let mut last: Option<Vec<f64>> = None;
        for _ in 0..PASSES {
            let model = Self::boundary(&pts)?;
            let Self::Boundary(c) = &model else {
                unreachable!("Self::boundary gives a boundary")
            };
            let knots = c.amplitudes();
            let look: Vec<bool> = match &last {
                None => vec![true; knots.len()],
                Some(xs) => {
                    let mut look = vec![false; knots.len()];
                    for &x in xs {
                        let p = knots.partition_point(|&k| k < x);
                        let near = p.saturating_sub(3)..(p + 3).min(knots.len());
                        look[near].fill(true);
                    }
                    look
                }
            };
            let mut more = Vec::new();
            for (j, w) in knots.windows(2).enumerate() {
                if !look[j] {
                    continue;
                }
                // Where every curve covers both ends or neither, the maximum is continuous
                // there and the interpolant must follow it from above and from below; where
                // a curve's data end (a gap, [`Self::boundary_gaps`]) or start, it only joins
                // two curves, and must not dip below the maximum.
                // (Not next to a measured peak above every curve: a point of the envelope.)
                let on_curves = |x: f64| upper.h1(x) >= c.h1(x);
                let same = family_covers_alike(upper.family(), w[0], w[1])
                    && on_curves(w[0])
                    && on_curves(w[1]);
                // The worst miss of seven points inside the piece, if any misses.
                let miss = |x: f64, e: f64| {
                    let d = e - c.h1(x);
                    if same {
                        d.abs()
                    } else {
                        d
                    }
                };
                // Every switch of the curve on top is a knot: inside a piece it is one curve,
                // among those covering the whole piece (a curve's data end at knots), found
                // once at the middle instead of the maximum at every sample.
                let mid = 0.5 * (w[0] + w[1]);
                let top = upper
                    .family()
                    .curves()
                    .iter()
                    .filter(|q| q.covers(w[0]) && q.covers(w[1]))
                    .max_by(|p, q| p.h1(mid).total_cmp(&q.h1(mid)));
                let Some(top) = top else { continue };
                let worst = (1..8)
                    .map(|k| w[0] + (w[1] - w[0]) * k as f64 / 8.0)
                    .map(|x| (x, top.h1(x)))
                    .filter(|&(x, e)| e.is_finite() && miss(x, e) > TOL * e.abs().max(1.0))
                    .max_by(|p, q| miss(p.0, p.1).total_cmp(&miss(q.0, q.1)));
                more.extend(worst);
            }
            if more.is_empty() || added + more.len() > MAX_ADDED {
                return Ok(model);
            }
            added += more.len();
            last = Some(more.iter().map(|p| p.0).collect());
            pts.extend(more);
        }
        Self::boundary(&pts)
    }

    /// The gaps (x0, x1] of the measured boundary of `family` (the points the boundary was
    /// made of, [`crate::fit::boundary_points`], with any others): consecutive amplitudes of
    /// the boundary where the curves on top at x0 end before x1 (their data stop there) and
    /// the boundary falls to x1, joining them to a lower curve. Inside a gap the boundary is
    /// not the data's: a peak there is the top curve's, above its data
    /// ([`crate::response::Peak::beyond_gap`]). Empty for Eq. 12.
    pub fn boundary_gaps(&self, family: &Family) -> Vec<(f64, f64)> {
        let Self::Boundary(b) = self else {
            return Vec::new();
        };
        let (a, h) = (b.amplitudes(), b.values());
        let mut gaps = Vec::new();
        for j in 1..a.len() {
            let (x0, x1, top) = (a[j - 1], a[j], h[j - 1]);
            if h[j] >= top {
                continue;
            }
            // A curve whose data end in [x0, x1) gives the boundary its value at x0 (not a
            // measured peak above every curve), and no curve that goes on to x1 does. (Only
            // the curves ending there are evaluated before the test for the others.)
            let ends_on_top = family
                .curves()
                .iter()
                .any(|c| c.covers(x0) && !c.covers(x1) && c.h1(x0) >= top);
            // The boundary's value at x1 is a curve's too: a measured peak there (above
            // every curve) is a point of the envelope itself, and the join to it no gap.
            if ends_on_top
                && !family
                    .curves()
                    .iter()
                    .any(|c| c.covers(x0) && c.covers(x1) && c.h1(x0) >= top)
                && family
                    .curves()
                    .iter()
                    .any(|c| c.covers(x1) && c.h1(x1) >= h[j])
            {
                gaps.push((x0, x1));
            }
        }
        gaps
    }

    /// The Eq. 12 envelope, if this is one.
    pub fn eq12(&self) -> Option<&Envelope> {
        match self {
            Self::Eq12(e) => Some(e),
            Self::Boundary(_) => None,
        }
    }

    /// H1*max at A → 0 (no VIV above this damping level): P0 + ΣP_i for Eq. 12; the value at
    /// the first point for the boundary (which is held below it).
    pub fn at_zero(&self) -> f64 {
        match self {
            Self::Eq12(e) => e.at_zero(),
            Self::Boundary(c) => c.values()[0],
        }
    }
}

impl AeroDamping for EnvelopeModel {
    #[inline]
    fn h1(&self, a: f64) -> f64 {
        match self {
            Self::Eq12(e) => e.h1(a),
            Self::Boundary(c) => c.h1(a),
        }
    }
    #[inline]
    fn dh1(&self, a: f64) -> f64 {
        match self {
            Self::Eq12(e) => e.dh1(a),
            Self::Boundary(c) => c.dh1(a),
        }
    }
    #[inline]
    fn h1_and_slope(&self, a: f64) -> (f64, f64) {
        match self {
            Self::Eq12(e) => e.h1_and_slope(a),
            Self::Boundary(c) => c.h1_and_slope(a),
        }
    }
    fn domain(&self) -> (f64, f64) {
        match self {
            Self::Eq12(e) => e.domain(),
            Self::Boundary(c) => c.domain(),
        }
    }
    fn monotone_breaks(&self) -> Vec<f64> {
        match self {
            Self::Eq12(e) => e.monotone_breaks(),
            Self::Boundary(c) => c.monotone_breaks(),
        }
    }
    fn data_range(&self) -> Option<(f64, f64)> {
        match self {
            Self::Eq12(e) => e.data_range(),
            Self::Boundary(c) => c.data_range(),
        }
    }
    fn sub_grid(&self) -> SubGrid {
        match self {
            Self::Eq12(e) => e.sub_grid(),
            Self::Boundary(c) => c.sub_grid(),
        }
    }
}

/// Whether every curve of `family` covers both of x0 < x1 or neither: no curve's data start
/// or end at either (the boundary's knots include every curve's ends, so none does inside).
fn family_covers_alike(family: &Family, x0: f64, x1: f64) -> bool {
    family.curves().iter().all(|c| c.covers(x0) == c.covers(x1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_boundary_passes_through_its_points_and_keeps_the_highest() {
        let m = EnvelopeModel::boundary(&[(0.03, 5.0), (0.01, 20.0), (0.03, 6.0), (0.05, 1.0)])
            .unwrap();
        assert_eq!(m.h1(0.01), 20.0);
        assert_eq!(m.h1(0.03), 6.0);
        assert_eq!(m.h1(0.05), 1.0);
        assert_eq!(m.domain(), (0.01, 0.05));
        // Monotone data stay monotone (PCHIP).
        let mut last = f64::INFINITY;
        for k in 0..=400 {
            let v = m.h1(0.01 + 0.04 * k as f64 / 400.0);
            assert!(v <= last + 1e-12);
            last = v;
        }
        assert!(EnvelopeModel::boundary(&[(0.01, 1.0), (0.01, 2.0)]).is_err());
        assert!(EnvelopeModel::boundary(&[(0.01, f64::NAN), (0.02, 2.0)]).is_err());
    }
}
