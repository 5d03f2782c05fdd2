//! Checks of measured amplitudes as they are read: amplitudes that cannot be A = y/D of a
//! vortex-induced vibration (refused), and peak or steady amplitudes that do not fall as Sc
//! rises (warned, line by line).

use crate::data::Table;
use crate::diag::InputError;
use vivpeak::fit::{not_falling, MAX_DATA_AMPLITUDE};

/// The hint for amplitudes that are not y/D.
const HINT: &str =
    "amplitudes are A = y/D (dimensionless): were they given in mm instead of m, or as y instead of y/D?";

/// Refuses column `col` of `t` when a value is above [`MAX_DATA_AMPLITUDE`], naming the first such
/// line, how many there are and the largest.
///
/// Refused rather than warned: every answer made from such data is wrong by the same factor
/// (mm for m gives peaks of tens of deck depths), and a warning can be silenced (`--quiet`)
/// or lost in a log while the numbers are used; no VIV data have A above 1.
pub fn plausible_amplitudes(t: &Table, col: &str) -> Result<(), InputError> {
    let v = t.column(col);
    let Some(first) = v.iter().position(|&a| a > MAX_DATA_AMPLITUDE) else {
        return Ok(());
    };
    let above = v.iter().filter(|&&a| a > MAX_DATA_AMPLITUDE).count();
    let largest = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Err(t.error_at(
        first,
        col,
        format!(
            "A = {} is above {MAX_DATA_AMPLITUDE}, a vibration larger than the deck depth: not vortex-induced vibration data ({above} of {} rows are above {MAX_DATA_AMPLITUDE}, the largest {largest}); {HINT}",
            v[first],
            v.len()
        ),
    ))
}

/// Warnings for the rows `idx` of `t` (columns `scruton`, `amplitude`) whose amplitude does
/// not fall as Sc rises ([`not_falling`]): file, line and values of each point named and of
/// those it conflicts with, so a typo can be found. `what` names the rows ("peaks", "steady
/// amplitudes at Ur = 9").
pub fn falling_with_scruton(t: &Table, idx: &[usize], what: &str, warnings: &mut Vec<String>) {
    let (sc, a) = (t.column("scruton"), t.column("amplitude"));
    let rows: Vec<(f64, f64)> = idx.iter().map(|&i| (sc[i], a[i])).collect();
    let point = |k: usize| {
        let i = idx[k];
        format!("line {} (Sc = {}, A = {})", t.lines[i], sc[i], a[i])
    };
    let named = not_falling(&rows);
    let Some(first) = named.first() else {
        return;
    };
    let lines = |ks: &mut dyn Iterator<Item = usize>, n: usize| {
        let ks: Vec<usize> = ks.collect();
        let s: Vec<String> = ks.iter().take(n).map(|&k| point(k)).collect();
        match ks.len().saturating_sub(n) {
            0 => s.join(", "),
            more => format!("{} and {more} more", s.join(", ")),
        }
    };
    // Many points: a dense scan whose neighbours cross within their scatter, not a typo;
    // naming lines would not help (a 1 000-point scan with 5 % noise has 776 of them).
    if rows.len() > 20 && 10 * named.len() > rows.len() {
        warnings.push(format!(
            "{}: the {what} scatter: {} of {} points do not fall as Sc rises against the others (noise of a dense scan, or columns swapped?); the fit runs through their middle, so its peaks are the data's mean, not their upper edge",
            t.path.display(),
            named.len(),
            rows.len()
        ));
        return;
    }
    let which = if named.len() == 1 {
        point(first.index)
    } else {
        format!(
            "{} of {} points, {}",
            named.len(),
            rows.len(),
            lines(&mut named.iter().map(|n| n.index), 4)
        )
    };
    warnings.push(format!(
        "{}: the {what} do not fall as Sc rises at {which}: {} conflicts with {} (a smaller Sc with an amplitude at or below its own, or a larger Sc with one at or above it); measured amplitudes are stable steady states of one curve and must fall as Sc rises: check these rows for a typo or a unit (the points are kept in the fit)",
        t.path.display(),
        if named.len() == 1 { "it".to_string() } else { format!("line {}", t.lines[idx[first.index]]) },
        lines(&mut first.against.iter().copied(), 3)
    ));
}
