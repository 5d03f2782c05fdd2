//! The describing-function (DF) model over a family of curves: the steady states at every
//! Ur and the maximum over Ur (paper Sec. 3).

use super::{Peak, SteadySolver, SteadyStates, Tail};
use crate::aero::{AeroDamping, Family};
use crate::error::Result;

/// The steady amplitudes of one curve of a family at one damping level: a point of the
/// lock-in curve A(Ur) (both branches where there is hysteresis).
#[derive(Debug, Clone, PartialEq)]
pub struct LockIn {
    /// Reduced speed of the curve.
    pub ur: f64,
    /// Its steady states.
    pub states: SteadyStates,
    /// Its peak.
    pub peak: Peak,
}

/// The largest positive peak of several solvers at damping `level` (the DF model's maximum
/// over Ur) and the index of its solver: the first, in order, if several tie; `None` when
/// no peak is positive. The solvers are visited by decreasing `SteadySolver::peak_bound`,
/// and once the bound falls below the best peak so far the rest are skipped unsolved (most
/// curves' roots were solved only to lose the maximum).
pub(crate) fn largest_peak<M: AeroDamping>(
    solvers: &[SteadySolver<M>],
    level: f64,
) -> Option<(usize, Peak)> {
    let mut order: smallvec::SmallVec<[(f64, usize); 64]> = solvers
        .iter()
        .enumerate()
        .map(|(i, s)| (s.peak_bound(level), i))
        .collect();
    order.sort_unstable_by(|x, y| y.0.total_cmp(&x.0).then(x.1.cmp(&y.1)));
    let mut best: Option<(usize, Peak)> = None;
    for (bound, i) in order {
        let floor = best.map_or(0.0, |b| b.1.amplitude);
        if !(bound >= floor && bound > 0.0) {
            break;
        }
        let p = solvers[i].peak(level);
        let a = p.amplitude;
        let better = match best {
            None => a > 0.0,
            Some((j, b)) => a > b.amplitude || (a == b.amplitude && i < j),
        };
        if better {
            best = Some((i, p));
        }
    }
    best
}

/// The describing-function model of a rigid section at one damping level.
#[derive(Debug, Clone, PartialEq)]
pub struct DescribingFunctionResult {
    /// The steady states at every Ur of the family.
    pub lock_in: Vec<LockIn>,
    /// The largest peak over Ur.
    pub peak: Peak,
    /// The reduced speed at which it occurs (`None` when there is no VIV at any Ur).
    pub ur_peak: Option<f64>,
}

/// The describing-function (DF) model: the steady states of every curve of `family` at
/// damping `level`, and the maximum over Ur of the peaks (paper Sec. 3).
pub fn describing_function(
    solvers: &[SteadySolver<crate::aero::Curve>],
    level: f64,
) -> DescribingFunctionResult {
    let lock_in: Vec<LockIn> = solvers
        .iter()
        .map(|s| LockIn {
            ur: s.model().ur(),
            states: s.steady_states(level),
            peak: s.peak(level),
        })
        .collect();
    let best = lock_in
        .iter()
        .filter(|l| l.peak.amplitude > 0.0)
        .max_by(|x, y| x.peak.amplitude.total_cmp(&y.peak.amplitude));
    match best {
        Some(l) => DescribingFunctionResult {
            peak: l.peak,
            ur_peak: Some(l.ur),
            lock_in,
        },
        None => DescribingFunctionResult {
            peak: Peak {
                amplitude: 0.0,
                tail: Tail::Settles,
                extrapolated: false,
            },
            ur_peak: None,
            lock_in,
        },
    }
}

/// Solvers for every curve of a family, prepared once for a DF sweep over many levels.
pub fn family_solvers(family: &Family) -> Result<Vec<SteadySolver<crate::aero::Curve>>> {
    family
        .curves()
        .iter()
        .cloned()
        .map(SteadySolver::new)
        .collect()
}
