//! Envelope points from test data: each steady amplitude A measured at Scruton number Sc
//! is a point H1*(A) = Sc·B/(2πD) of the curve of its Ur (Eq. 11); a peak amplitude over all
//! Ur is a point on H1*max itself.

use crate::aero::{Curve, Family};
use crate::error::{Error, Result};
use crate::section::Section;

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

/// What a point says of H1*max at its amplitude (JSON `points[].kind`, a contract key).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PointKind {
    /// A point of H1*max itself: a measured peak (the largest steady amplitude over Ur at
    /// one Scruton number), or the upper boundary of curves where the curve on top has data.
    /// Least squares fits these.
    #[default]
    Envelope,
    /// Only a lower bound of H1*max: a point of one curve (a lone steady amplitude at its
    /// Ur, a steady amplitude that is not its Scruton number's largest), or a boundary point
    /// where the curve on top has no data (it is held at its first value, and another curve
    /// could be higher there). A one-sided fit keeps above it; least squares never targets it.
    LowerBound,
}

impl PointKind {
    /// The name in the JSON: "envelope" or "lower_bound".
    pub fn name(self) -> &'static str {
        match self {
            PointKind::Envelope => "envelope",
            PointKind::LowerBound => "lower_bound",
        }
    }
}

/// A point (A, H1*max(A)) of the envelope, or a lower bound of it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvelopePoint {
    /// Amplitude A = y/D.
    pub amplitude: f64,
    /// H1*max at that amplitude (a lower bound of it for [`PointKind::LowerBound`]).
    pub h1: f64,
    /// Its origin.
    pub source: Source,
    /// Whether it is a point of H1*max or only a lower bound of it.
    pub kind: PointKind,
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
            kind: PointKind::Envelope,
        })
        .collect()
}

/// Envelope points from steady amplitudes (Ur, Sc, A) measured at several Scruton numbers
/// over a range of Ur, the paper's use of steady tests: at each Scruton number tested at two
/// or more Ur, the largest amplitude over Ur is a point of H1*max (a peak, Eq. 11); every
/// other steady amplitude is a point of its own curve only, a lower bound of H1*max at its
/// amplitude (as is a Scruton number tested at one Ur alone).
pub fn steady_points(section: &Section, rows: &[(f64, f64, f64)]) -> Vec<EnvelopePoint> {
    let mut by_sc: Vec<usize> = (0..rows.len()).collect();
    by_sc.sort_by(|&i, &j| rows[i].1.total_cmp(&rows[j].1));
    let mut top = vec![false; rows.len()];
    for group in by_sc.chunk_by(|&i, &j| rows[i].1 == rows[j].1) {
        let mut urs: Vec<f64> = group.iter().map(|&i| rows[i].0).collect();
        urs.sort_by(f64::total_cmp);
        urs.dedup();
        if urs.len() < 2 {
            continue;
        }
        let best = group
            .iter()
            .copied()
            .max_by(|&i, &j| rows[i].2.total_cmp(&rows[j].2).then(j.cmp(&i)))
            .expect("a group has rows");
        top[best] = true;
    }
    rows.iter()
        .zip(top)
        .map(|(&(ur, sc, a), top)| EnvelopePoint {
            amplitude: a,
            h1: section.damping_level(sc),
            source: Source::Steady { ur },
            kind: if top {
                PointKind::Envelope
            } else {
                PointKind::LowerBound
            },
        })
        .collect()
}

/// Envelope points on the upper boundary of a family (max over Ur on the union of the
/// amplitude grids) with each curve held at its first value below its data, as the DF model
/// holds it ([`Family::held_boundary_points`]); `steady` marks a family made from steady
/// amplitudes. A point where the curve on top is held (it has no data there) is a
/// [`PointKind::LowerBound`].
pub fn boundary_points(family: &Family, steady: bool) -> Vec<EnvelopePoint> {
    family
        .held_boundary_points()
        .into_iter()
        .map(|(amplitude, h1, ur, held)| EnvelopePoint {
            amplitude,
            h1,
            source: if steady {
                Source::Steady { ur }
            } else {
                Source::Family { ur }
            },
            kind: if held {
                PointKind::LowerBound
            } else {
                PointKind::Envelope
            },
        })
        .collect()
}

/// The most points [`not_falling`] checks.
pub const MAX_NOT_FALLING: usize = 1000;

/// A measured steady or peak amplitude that fails to fall as Sc rises, and the others it
/// conflicts with ([`not_falling`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NotFalling {
    /// The index of the point named (the one in most conflicts).
    pub index: usize,
    /// The indices of the points it conflicts with: a smaller Sc with an amplitude at or below
    /// its own, or a larger Sc with one at or above it.
    pub against: Vec<usize>,
}

/// The largest amplitude A = y/D that can be VIV data: a deck that moves by more than its
/// own depth is not in vortex-induced vibration (lock-in amplitudes of decks are a few
/// tenths of D at most). Readers of measured amplitudes refuse larger ones (a unit mistake:
/// mm for m, or y for y/D).
pub const MAX_DATA_AMPLITUDE: f64 = 1.0;

/// The points (Sc, A) that break the fall of amplitude with Sc, fewest first.
///
/// Measured peaks (or steady amplitudes at one Ur) are stable steady states of one curve:
/// each is where H1* falls through the damping level Sc·B/(2πD) (Eq. 11), so a larger Sc
/// has a smaller amplitude. Two points with Sc1 < Sc2 and A1 ≤ A2 cannot both be such
/// states (equal Sc are two tests of one level, not a conflict). The point in most conflicts
/// is named and its conflicts set aside, until none is left: a single typo is named alone,
/// not with every point it contradicts. Nothing is dropped: the caller warns.
///
/// Sets of more than [`MAX_NOT_FALLING`] points are not checked (empty answer): they are
/// dense scans, whose neighbours conflict within their noise, not a table with typos; and
/// the check costs n² in time and memory.
pub fn not_falling(rows: &[(f64, f64)]) -> Vec<NotFalling> {
    let n = rows.len();
    if n > MAX_NOT_FALLING {
        return Vec::new();
    }
    let conflict = |i: usize, j: usize| {
        let ((si, ai), (sj, aj)) = (rows[i], rows[j]);
        (si < sj && ai <= aj) || (sj < si && aj <= ai)
    };
    let pairs: Vec<Vec<usize>> = (0..n)
        .map(|i| (0..n).filter(|&j| j != i && conflict(i, j)).collect())
        .collect();
    let mut count: Vec<usize> = pairs.iter().map(Vec::len).collect();
    let mut left = vec![true; n];
    let mut out = Vec::new();
    loop {
        // The first of equals, so the answer follows the file's order.
        let mut worst: Option<usize> = None;
        for i in (0..n).filter(|&i| left[i] && count[i] > 0) {
            if worst.is_none_or(|w| count[i] > count[w]) {
                worst = Some(i);
            }
        }
        let Some(index) = worst else {
            return out;
        };
        left[index] = false;
        let against: Vec<usize> = pairs[index].iter().copied().filter(|&j| left[j]).collect();
        for &j in &against {
            count[j] -= 1;
        }
        out.push(NotFalling { index, against });
    }
}

/// The envelope points' amplitudes and H1* (lower bounds left out: least squares does not
/// target them), after checking every point is finite and the envelope points span two
/// amplitudes.
pub(super) fn check_points(points: &[EnvelopePoint]) -> Result<(Vec<f64>, Vec<f64>)> {
    if points
        .iter()
        .any(|p| !(p.amplitude.is_finite() && p.h1.is_finite()))
    {
        return Err(Error::Fit("an envelope point is not finite".into()));
    }
    let (a, h): (Vec<f64>, Vec<f64>) = points
        .iter()
        .filter(|p| p.kind == PointKind::Envelope)
        .map(|p| (p.amplitude, p.h1))
        .unzip();
    let lo = a.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = a.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if a.len() < 2 || hi <= lo {
        let lower = points.len() - a.len();
        let also = if lower > 0 {
            format!(" ({lower} more are only lower bounds of H1*max, which a fit keeps above but does not fit)")
        } else {
            String::new()
        };
        return Err(Error::Fit(format!(
            "need envelope points at two or more different amplitudes, got {}{also}",
            a.len()
        )));
    }
    if h.iter().all(|&v| v == 0.0) {
        return Err(Error::Fit(
            "all H1* values are zero (no aerodynamic excitation at any amplitude): there is no envelope to fit"
                .into(),
        ));
    }
    Ok((a, h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_typo_is_named_alone_and_rising_data_point_by_point() {
        // The Marra peaks with the Sc = 21.7 peak typed ten times too large: it is above the
        // five peaks at smaller Sc, which are consistent with each other.
        let typo = [
            (1.9, 0.06545),
            (3.3, 0.06079),
            (6.0, 0.05083),
            (8.7, 0.04642),
            (13.0, 0.03862),
            (21.7, 0.2950),
            (38.7, 0.01975),
            (54.4, 0.01415),
            (78.1, 0.011),
        ];
        assert_eq!(
            not_falling(&typo),
            vec![NotFalling {
                index: 5,
                against: vec![0, 1, 2, 3, 4]
            }]
        );
        let mut right = typo;
        right[5].1 = 0.0295;
        assert!(not_falling(&right).is_empty());
        // Amplitudes that rise with Sc: every pair conflicts; all but one point is named.
        let rising = [(2.0, 0.01), (5.0, 0.02), (10.0, 0.03), (20.0, 0.04)];
        let named = not_falling(&rising);
        assert_eq!(named.len(), 3);
        assert_eq!(named[0].against, vec![1, 2, 3]);
        // Two tests at one Sc are no conflict; an equal amplitude at a larger Sc is.
        assert!(not_falling(&[(5.0, 0.02), (5.0, 0.03), (8.0, 0.01)]).is_empty());
        assert_eq!(not_falling(&[(5.0, 0.02), (8.0, 0.02)]).len(), 1);
    }
}
