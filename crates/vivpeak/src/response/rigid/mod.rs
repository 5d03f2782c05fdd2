//! Steady amplitudes of a rigid section: the roots of H1*(A) = Sc·B/(2πD) (Eq. 11), their
//! stability, and the peak. With a family of curves, the describing-function (DF) model:
//! the same at every Ur, and the maximum over Ur.

mod family;
mod search;
mod solver;

#[cfg(test)]
mod tests;

pub(crate) use family::largest_peak;
pub use family::{describing_function, family_solvers, DescribingFunctionResult, LockIn};
pub use solver::{within_data, Cursor, SteadySolver, DATA_RANGE_TOLERANCE};

use smallvec::SmallVec;

/// One steady amplitude (limit cycle) A = y/D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyState {
    /// The amplitude A = y/D.
    pub amplitude: f64,
    /// Stable (H1* falls through the damping level as A grows) or an unstable threshold.
    pub stable: bool,
}

/// The steady states of one level (inline up to two).
pub type States = SmallVec<[SteadyState; 2]>;

/// What happens above the largest root.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tail {
    /// The net damping is positive above the largest root: the response settles.
    Settles,
    /// H1* is still above the level at the top of the model's data: the steady amplitude, if
    /// any, lies above `hi` and is not known from the data. (For a measured boundary, also
    /// where the data of the curve on top end inside the boundary: [`Peak::beyond_gap`].)
    AboveRange {
        /// Upper end of the model's amplitude range (or of the curve on top).
        hi: f64,
    },
    /// H1* stays above the level at every amplitude: unbounded growth.
    Unbounded,
    /// H1* is below the level over the whole of the model's data, and the model is not
    /// known below their smallest amplitude `lo` (a measured boundary, or a table held
    /// below it): a steady amplitude, if any, lies below `lo` and is not known from the
    /// data ("no VIV" would be a guess). The solvers never give it; the studies do
    /// ([`Peak::below_data`]).
    BelowRange {
        /// Lower end of the model's data.
        lo: f64,
    },
}

/// All steady states at one damping level.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyStates {
    /// The damping level Sc·B/(2πD) = 2mξ0/(ρD²).
    pub level: f64,
    /// Whether rest (A → 0, or the lower end of the data) is stable: H1* below the level there.
    pub rest_stable: bool,
    /// The non-zero steady amplitudes, increasing. Inline storage for two: most levels have one
    /// or two roots, and a sweep of 10^5 levels should not visit the allocator for each.
    pub states: States,
    /// What happens above the largest one.
    pub tail: Tail,
}

/// The peak amplitude: the largest stable steady amplitude (zero when there is no VIV).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// A = y/D; 0 when rest is the only stable state. For [`Tail::AboveRange`] the top of the
    /// data (a lower bound), for [`Tail::BelowRange`] their bottom (an upper bound), for
    /// [`Tail::Unbounded`] infinite.
    pub amplitude: f64,
    /// What happens above it.
    pub tail: Tail,
    /// The answer lies outside the amplitude range of the model's data.
    pub extrapolated: bool,
}

impl Peak {
    /// The amplitude if it is a genuine steady state known from the model.
    pub fn settled(&self) -> Option<f64> {
        matches!(self.tail, Tail::Settles).then_some(self.amplitude)
    }

    /// This peak, or — when it is "no VIV" from a model that is not known below the
    /// smallest amplitude `lo` > 0 of its data — a [`Tail::BelowRange`] peak: the data then
    /// say only that any steady amplitude lies below `lo`.
    pub fn below_data(self, lo: Option<f64>) -> Peak {
        match lo {
            Some(lo) if lo > 0.0 && self.tail == Tail::Settles && self.amplitude == 0.0 => Peak {
                amplitude: lo,
                tail: Tail::BelowRange { lo },
                extrapolated: true,
            },
            _ => self,
        }
    }

    /// This peak, or — when the data of the curve on top of a measured boundary end inside
    /// it — a [`Tail::AboveRange`] peak. `gaps` are the boundary's (x0, x1], where the
    /// curves on top at x0 end and the boundary only joins them to a lower curve at x1
    /// ([`crate::study::Models::boundary_gaps`]); `above_at(x0)` says whether the model is
    /// above the damping level at x0. A settled peak in a gap is no steady state of the
    /// data: the boundary falls through the level only on its way to the lower curve, and
    /// the curve on top is still above it where its data end, its steady amplitude known
    /// only to exceed x0 (the peak: at x0). A settled peak beyond a gap whose start is above
    /// the level is another curve's, but the one that ended there may go higher: the
    /// maximum over Ur is not known (the peak: at its own amplitude, a lower bound). The DF
    /// model says the same of those curves.
    pub fn beyond_gap(self, gaps: &[(f64, f64)], above_at: impl Fn(f64) -> bool) -> Peak {
        if self.tail != Tail::Settles {
            return self;
        }
        let a = self.amplitude;
        // In a gap: the start of that gap (wherever else the peak might be).
        if let Some(&(x0, _)) = gaps.iter().find(|&&(x0, x1)| a > x0 && a <= x1) {
            return Peak {
                amplitude: x0,
                tail: Tail::AboveRange { hi: x0 },
                extrapolated: true,
            };
        }
        match gaps.iter().find(|&&(x0, _)| a > x0 && above_at(x0)) {
            Some(&(x0, _)) => Peak {
                amplitude: a,
                tail: Tail::AboveRange { hi: x0 },
                extrapolated: true,
            },
            None => self,
        }
    }

    /// This peak, or — when a curve of the measured boundary's family is still above the
    /// damping `level` where its data end (`ends`: last amplitude and H1* of each curve,
    /// [`crate::study::Models::curve_ends`]) — a [`Tail::AboveRange`] peak at the larger of
    /// this amplitude and the highest such end, a lower bound: that curve's steady state lies
    /// above its data, and the maximum over the curves is not known. The DF model's maximum
    /// over Ur says the same, so that on a rigid deck the two agree in status as in value.
    pub fn beyond_ends(self, ends: &[(f64, f64)], level: f64) -> Peak {
        if self.tail != Tail::Settles {
            return self;
        }
        let top = ends
            .iter()
            .filter(|&&(_, h)| h > level)
            .map(|&(a, _)| a)
            .fold(None, |m: Option<f64>, a| Some(m.map_or(a, |m| m.max(a))));
        match top {
            Some(hi) => Peak {
                amplitude: self.amplitude.max(hi),
                tail: Tail::AboveRange { hi },
                extrapolated: true,
            },
            None => self,
        }
    }
}

/// Whether the amplitude `a` lies in one of `gaps` (x0, x1] ([`Peak::beyond_gap`]).
pub fn in_gap(gaps: &[(f64, f64)], a: f64) -> bool {
    gaps.iter().any(|&(x0, x1)| a > x0 && a <= x1)
}
