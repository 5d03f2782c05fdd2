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
/// no peak is positive. When some solver's peak lies above its data, the maximum is not
/// known: that solver's, [`Tail::AboveRange`], at the largest lower bound. The solvers are
/// visited by decreasing `SteadySolver::peak_bound`, and once the bound falls below the best
/// peak so far the rest are skipped unsolved (most curves' roots were solved only to lose
/// the maximum).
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
    let mut above: Option<(usize, Peak)> = None;
    let better = |p: &Peak, i: usize, than: Option<(usize, Peak)>| match than {
        None => p.amplitude > 0.0,
        Some((j, b)) => p.amplitude > b.amplitude || (p.amplitude == b.amplitude && i < j),
    };
    for (bound, i) in order {
        // (A curve above its data has an infinite bound: every one is visited.)
        let floor = best.map_or(0.0, |b| b.1.amplitude);
        if !(bound >= floor && bound > 0.0) {
            break;
        }
        let p = solvers[i].peak(level);
        if matches!(p.tail, Tail::AboveRange { .. }) && better(&p, i, above) {
            above = Some((i, p));
        }
        if better(&p, i, best) {
            best = Some((i, p));
        }
    }
    not_known_above(best, above)
}

/// The maximum over Ur from the largest peak `best` and the largest of those above their
/// curve's data `above` (each with its curve's index): a curve still above the level at the
/// end of its data has a steady amplitude known only to exceed that end, so when there is
/// one the maximum over Ur is not known, even if another curve settles higher: a
/// [`Tail::AboveRange`] peak at the largest lower bound, of the curve above its data.
fn not_known_above(
    best: Option<(usize, Peak)>,
    above: Option<(usize, Peak)>,
) -> Option<(usize, Peak)> {
    match (best, above) {
        (Some((_, b)), Some((i, a))) => Some((
            i,
            Peak {
                amplitude: a.amplitude.max(b.amplitude),
                tail: a.tail,
                extrapolated: true,
            },
        )),
        (best, None) => best,
        (None, above) => above,
    }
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
        .enumerate()
        .filter(|(_, l)| l.peak.amplitude > 0.0)
        .max_by(|x, y| x.1.peak.amplitude.total_cmp(&y.1.peak.amplitude))
        .map(|(i, l)| (i, l.peak));
    let above = lock_in
        .iter()
        .enumerate()
        .filter(|(_, l)| matches!(l.peak.tail, Tail::AboveRange { .. }))
        .max_by(|x, y| x.1.peak.amplitude.total_cmp(&y.1.peak.amplitude))
        .map(|(i, l)| (i, l.peak));
    match not_known_above(best, above) {
        Some((i, peak)) => DescribingFunctionResult {
            peak,
            ur_peak: Some(lock_in[i].ur),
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
