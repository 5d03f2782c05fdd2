//! The verdict of a study, the lines a checker reads first: does every mode stay within its
//! allowable amplitude at the damping ratios assessed, which mode governs, the damping it
//! needs, and how many answers lie beyond the data (extrapolations of the envelope); for a
//! section model alone, the range of Scruton numbers with VIV and the part of it that the
//! data cover.
//!
//! The verdict reads the typed rows ([`ModeRow`], the sweep's [`Counts`]) and nothing else,
//! so the command line and the Python module state the same thing in the same words
//! ([`Verdict::summary`]).

use super::{Counts, ModeRow, Models};
use crate::aero::AeroDamping;
use crate::section::Section;
use std::f64::consts::PI;

use super::digits::{percent, percent_at_least, percent_pair, sig};

/// The verdict on one mode over the damping ratios assessed.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ModeVerdict {
    /// Name of the mode.
    pub name: String,
    /// f, Hz.
    pub frequency_hz: f64,
    /// Equivalent mass per unit length m_eq, kg/m.
    pub mass: f64,
    /// Allowable amplitude, m.
    pub allowable_m: f64,
    /// The rule that gave it (e.g. "JTG/T 3360-01-2018 (0.04/f m)").
    pub allowable_rule: &'static str,
    /// Lock-in wind-speed range [lo, hi], m/s (null when not known).
    pub u_lock_in: Option<[f64; 2]>,
    /// `true` when the mode passes at every damping ratio assessed, `false` when it fails
    /// at one or more, null when some answer is not known (no envelope, unbounded growth).
    pub passes: Option<bool>,
    /// The largest damping ratio assessed at which the mode fails (null when it never does).
    pub fails_up_to: Option<f64>,
    /// The smallest damping ratio assessed from which on the mode passes at every larger one
    /// (null when it fails at the largest).
    pub passes_from: Option<f64>,
    /// The damping ratio ξ0 that brings the envelope model's peak to the allowable amplitude.
    pub damping_required: Option<f64>,
    /// The allowable amplitude (over D) lies outside the envelope's data: the required
    /// damping comes from the envelope beyond its data.
    pub damping_required_extrapolated: bool,
    /// The largest peak of the envelope model over the damping ratios assessed, m, of the
    /// rows whose peak is known (null when none is).
    pub amax_m_largest: Option<f64>,
    /// Rows of the mode (damping ratios assessed).
    pub rows: usize,
    /// Rows whose envelope answer lies outside the data's amplitude range.
    pub extrapolated_rows: usize,
    /// The smallest and the largest damping ratio assessed for this mode: a mode that fails
    /// up to `fails_up_to` below the largest, and does not pass from anywhere, is not known
    /// above it.
    pub damping_assessed: [f64; 2],
}

impl ModeVerdict {
    /// The mode fails up to some damping ratio and is not known at every one above it (its
    /// peaks there lie below the data, or beyond them): neither "fails everywhere" nor
    /// "passes from".
    pub fn not_known_above(&self) -> bool {
        self.passes_from.is_none()
            && self
                .fails_up_to
                .is_some_and(|f| f < self.damping_assessed[1])
    }
}

/// The verdict on a sweep of the rigid section over Scruton numbers.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SectionalVerdict {
    /// Rows (Scruton numbers assessed).
    pub rows: usize,
    /// Rows whose envelope answer lies outside the data's amplitude range.
    pub extrapolated_rows: usize,
    /// Rows with unbounded growth (below the envelope's limit P0·2πD/B).
    pub unbounded_rows: usize,
    /// The Scruton numbers assessed [smallest, largest].
    pub scruton_assessed: Option<[f64; 2]>,
    /// The smallest and largest Sc assessed at which the envelope model has VIV.
    pub scruton_with_viv: Option<[f64; 2]>,
    /// The largest envelope peak A of the sweep (null when a row grows without bound).
    pub amax_largest: Option<f64>,
    /// `amax_largest` is a lower bound: its row lies above the data of the measured
    /// boundary (`fit = "none"`), where the peak is only known to exceed it.
    pub amax_largest_lower_bound: bool,
}

/// The verdict of a whole study (`"verdict"` of the JSON).
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Verdict {
    /// `true` when every mode passes at every damping ratio assessed, `false` when some mode
    /// fails at some damping ratio, null without a bridge or when an answer is not known.
    pub passes: Option<bool>,
    /// The mode that needs the most damping (null without a bridge).
    pub governing_mode: Option<String>,
    /// The largest damping ratio required over the modes (null without a bridge or an
    /// envelope).
    pub damping_required: Option<f64>,
    /// Rows (modes × damping ratios, and the sweep's rows) whose envelope answer lies
    /// outside the data's amplitude range.
    pub extrapolated_rows: usize,
    /// Rows in all.
    pub rows: usize,
    /// The damping ratios assessed [smallest, largest] (null without a bridge).
    pub damping_assessed: Option<[f64; 2]>,
    /// The envelope's data amplitudes [lo, hi] (null when not known).
    pub amplitude_range: Option<[f64; 2]>,
    /// The Sc range of a rigid section whose envelope peaks lie within the data's
    /// amplitudes: [Sc at A = hi, Sc at A = lo] (Eq. 11; null when not known). Outside it
    /// the answers are extrapolations.
    pub scruton_within_data: Option<[f64; 2]>,
    /// Each mode's verdict, in the order of the modes.
    pub modes: Vec<ModeVerdict>,
    /// The sweep's verdict (null without `[sectional]`).
    pub sectional: Option<SectionalVerdict>,
    /// The Eq. 12 fit's largest miss of the data's own peak, when above 3 % (null otherwise,
    /// and without a fit): the verdict then names `fit = "none"` beside it.
    pub fit_miss: Option<super::envelope::FitMiss>,
    /// The verdict in words, one statement a line (the same in the terminal and the report).
    pub summary: Vec<String>,
}

/// The Sc range whose envelope peaks lie within the data's amplitudes [lo, hi] (Eq. 11,
/// Sc = 2πD/B · level), or `None` without an envelope with a data range, or when no Sc has
/// its peak there.
///
/// The peak at a level h (the largest stable root, or unbounded growth) lies within the data
/// exactly when H1*max < h everywhere above hi (no root above, no unbounded tail) and
/// H1*max ≥ h somewhere from lo up: h in (sup H1*max over [hi, ∞), sup over [lo, ∞)]. For an
/// envelope that falls over and beyond the data that is [H1*max(hi), H1*max(lo)]; taking
/// those two values alone made an envelope that turns and rises (a limit P0 above its data)
/// "cover" levels at which it predicts unbounded growth. The lower end is 0 where the level
/// is ≤ 0. For the measured boundary (`fit = "none"`) the range also starts no lower than the
/// level of its curves' highest end (`Models::curve_ends`): below it the peak is not known.
pub fn scruton_within_data(models: &Models, section: &Section) -> Option<[f64; 2]> {
    let e = models.envelope_model()?;
    let (lo, hi) = e.data_range()?;
    let breaks = e.monotone_breaks();
    // H1*max is monotone between the breaks (and beyond the last): its supremum from x on is
    // at x, at a break, or in the limit (P0 for Eq. 12; the boundary ends at its data).
    let sup_from = |x: f64| {
        let limit = e.eq12().map_or(f64::NEG_INFINITY, |q| q.p0());
        breaks
            .iter()
            .filter(|&&b| b > x)
            .map(|&b| e.h1(b))
            .fold(e.h1(x).max(limit), f64::max)
    };
    // The measured boundary's peak is not known at a level below which any of its curves
    // still is where its data end (`Peak::beyond_ends`: a gap's start is such an end).
    let ends = models
        .curve_ends()
        .iter()
        .map(|&(_, h)| h)
        .fold(f64::NEG_INFINITY, f64::max);
    let (above, top) = (sup_from(hi).max(ends), sup_from(lo));
    let to_sc = |h: f64| (2.0 * PI * section.depth / section.width * h).max(0.0);
    let (a, b) = (to_sc(above), to_sc(top));
    (top > above && a.is_finite() && b.is_finite()).then_some([a, b])
}

impl SectionalVerdict {
    /// The verdict on a sweep with `counts` over the Scruton numbers `scruton` (for their
    /// range).
    pub fn new(counts: &Counts, scruton: &[f64]) -> SectionalVerdict {
        let assessed = scruton.iter().fold(None, |r: Option<[f64; 2]>, &s| {
            Some(r.map_or([s, s], |r| [r[0].min(s), r[1].max(s)]))
        });
        SectionalVerdict {
            rows: counts.rows,
            extrapolated_rows: counts.extrapolated,
            unbounded_rows: counts.unbounded,
            scruton_assessed: assessed,
            scruton_with_viv: counts.viv_scruton,
            // With a row of unbounded growth the largest peak is not a number (the largest
            // finite one may be a 0 of no VIV).
            amax_largest: counts.amax_largest.filter(|_| counts.unbounded == 0),
            amax_largest_lower_bound: counts.amax_largest_lower_bound,
        }
    }
}

/// The mode names of `rows` in order of first appearance.
fn names(rows: &[ModeRow]) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for r in rows {
        if !out.contains(&r.name.as_str()) {
            out.push(&r.name);
        }
    }
    out
}

/// The verdict on the rows of one mode (rows of one name, any order of damping).
fn mode_verdict(
    rows: &[&ModeRow],
    depth: f64,
    amplitude_range: Option<[f64; 2]>,
) -> Option<ModeVerdict> {
    let first = rows.first()?;
    let mut sorted: Vec<&ModeRow> = rows.to_vec();
    sorted.sort_by(|a, b| a.damping.total_cmp(&b.damping));
    let passes = if sorted.iter().any(|r| r.passes == Some(false)) {
        Some(false)
    } else if sorted.iter().all(|r| r.passes == Some(true)) {
        Some(true)
    } else {
        None
    };
    let fails_up_to = sorted
        .iter()
        .filter(|r| r.passes == Some(false))
        .map(|r| r.damping)
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
    // From the largest damping ratio down, while it passes.
    let passes_from = sorted
        .iter()
        .rev()
        .take_while(|r| r.passes == Some(true))
        .last()
        .map(|r| r.damping);
    let damping_required = first.damping_required;
    let damping_required_extrapolated = match (damping_required, amplitude_range) {
        (Some(_), Some([lo, hi])) if depth > 0.0 => {
            let a = first.allowable_m / depth;
            !crate::response::rigid::within_data(a, lo, hi)
        }
        _ => false,
    };
    Some(ModeVerdict {
        name: first.name.clone(),
        frequency_hz: first.frequency_hz,
        mass: first.mass,
        allowable_m: first.allowable_m,
        allowable_rule: first.allowable_rule,
        u_lock_in: first.u_lock_in,
        passes,
        fails_up_to,
        passes_from,
        damping_required,
        damping_required_extrapolated,
        amax_m_largest: sorted
            .iter()
            .filter_map(|r| r.amax_m)
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x)))),
        rows: sorted.len(),
        extrapolated_rows: sorted.iter().filter(|r| r.extrapolated).count(),
        damping_assessed: [sorted[0].damping, sorted[sorted.len() - 1].damping],
    })
}

impl Verdict {
    /// The verdict of a study: the bridge's mode rows (empty without a bridge), the sweep's
    /// verdict (if any), the section depth D (m, for the required damping's amplitude
    /// allowable/D), the envelope's data amplitudes [lo, hi] and the Sc range they cover
    /// ([`scruton_within_data`]).
    pub fn new(
        modes: &[ModeRow],
        sectional: Option<SectionalVerdict>,
        depth: f64,
        amplitude_range: Option<[f64; 2]>,
        scruton_within_data: Option<[f64; 2]>,
    ) -> Verdict {
        let verdicts: Vec<ModeVerdict> = names(modes)
            .into_iter()
            .filter_map(|n| {
                let rows: Vec<&ModeRow> = modes.iter().filter(|r| r.name == n).collect();
                mode_verdict(&rows, depth, amplitude_range)
            })
            .collect();
        let passes = if verdicts.is_empty() {
            None
        } else if verdicts.iter().any(|m| m.passes == Some(false)) {
            Some(false)
        } else if verdicts.iter().all(|m| m.passes == Some(true)) {
            Some(true)
        } else {
            None
        };
        // The mode that needs the most damping; without required damping, the one whose
        // peak is largest against its allowable amplitude.
        // (The first of equals.)
        let first_largest = |key: &dyn Fn(&ModeVerdict) -> Option<f64>| {
            verdicts
                .iter()
                .filter_map(|m| key(m).map(|k| (m, k)))
                .fold(
                    None,
                    |best: Option<(&ModeVerdict, f64)>, (m, k)| match best {
                        Some((_, b)) if b >= k => best,
                        _ => Some((m, k)),
                    },
                )
                .map(|(m, _)| m)
        };
        let governing = first_largest(&|m| m.damping_required)
            .or_else(|| first_largest(&|m| m.amax_m_largest.map(|y| y / m.allowable_m)));
        let damping_assessed = modes.iter().fold(None, |r: Option<[f64; 2]>, m| {
            Some(r.map_or([m.damping, m.damping], |r| {
                [r[0].min(m.damping), r[1].max(m.damping)]
            }))
        });
        let mut v = Verdict {
            passes,
            governing_mode: governing.map(|m| m.name.clone()),
            damping_required: governing.and_then(|m| m.damping_required),
            extrapolated_rows: verdicts.iter().map(|m| m.extrapolated_rows).sum::<usize>()
                + sectional.as_ref().map_or(0, |s| s.extrapolated_rows),
            rows: modes.len() + sectional.as_ref().map_or(0, |s| s.rows),
            damping_assessed,
            amplitude_range,
            scruton_within_data,
            modes: verdicts,
            sectional,
            fit_miss: None,
            summary: Vec::new(),
        };
        v.summary = v.words();
        v
    }

    /// The same verdict with the sweep's part `sectional` (in place of any before).
    pub fn with_sectional(mut self, sectional: SectionalVerdict) -> Verdict {
        if let Some(old) = self.sectional.take() {
            self.rows -= old.rows;
            self.extrapolated_rows -= old.extrapolated_rows;
        }
        self.rows += sectional.rows;
        self.extrapolated_rows += sectional.extrapolated_rows;
        self.sectional = Some(sectional);
        self.summary = self.words();
        self
    }

    /// The same verdict with the fit's miss of its data `m` ([`crate::study::Models::fit_miss`]).
    pub fn with_fit_miss(mut self, m: Option<super::envelope::FitMiss>) -> Verdict {
        self.fit_miss = m;
        self.summary = self.words();
        self
    }

    /// The statements of [`Verdict::summary`].
    fn words(&self) -> Vec<String> {
        let mut out = Vec::new();
        let data = self
            .amplitude_range
            .map(|[lo, hi]| format!("A = {} to {}", sig(lo, 3), sig(hi, 3)));
        if !self.modes.is_empty() {
            out.extend(self.bridge_words(data.as_deref()));
        }
        if let Some(s) = &self.sectional {
            out.extend(sectional_words(
                s,
                data.as_deref(),
                self.scruton_within_data,
            ));
        }
        out.extend(self.fit_miss.as_ref().map(super::envelope::FitMiss::words));
        out
    }

    fn bridge_words(&self, data: Option<&str>) -> Vec<String> {
        let mut out = Vec::new();
        let n = self.modes.len();
        // The subject and whether its verb takes an s.
        let all = |k: usize| {
            if k == 2 && n == 2 {
                ("both modes".to_string(), "")
            } else if k == n && n > 1 {
                (format!("all {n} modes"), "")
            } else if n == 1 {
                ("the mode".to_string(), "s")
            } else {
                (format!("{k} of {n} modes"), if k == 1 { "s" } else { "" })
            }
        };
        let range = self
            .damping_assessed
            .map(|[a, b]| {
                if a == b {
                    percent(a)
                } else {
                    let (a, b) = percent_pair(a, b);
                    format!("{a} to {b}")
                }
            })
            .unwrap_or_default();
        let failing: Vec<&ModeVerdict> = self
            .modes
            .iter()
            .filter(|m| m.passes == Some(false))
            .collect();
        match self.passes {
            Some(true) => {
                let (who, s) = all(n);
                let stay = if s.is_empty() { "stay" } else { "stays" };
                out.push(format!(
                    "PASSES: {who} {stay} within the allowable amplitude at every ξ0 assessed ({range})"
                ))
            }
            Some(false) => {
                // Failing at every ξ0 assessed: up to the largest (a mode that fails up to
                // some ξ0 and is not known above it does not).
                let always: Vec<&str> = failing
                    .iter()
                    .filter(|m| m.passes_from.is_none() && !m.not_known_above())
                    .map(|m| m.name.as_str())
                    .collect();
                let unknown_above: Vec<String> = failing
                    .iter()
                    .filter(|m| m.not_known_above())
                    .filter_map(|m| {
                        Some(format!(
                            "{} fails for ξ0 ≤ {}, not known above",
                            m.name,
                            percent(m.fails_up_to?)
                        ))
                    })
                    .collect();
                if always.len() == n {
                    let top = self
                        .damping_assessed
                        .map_or(String::new(), |r| percent_pair(r[0], r[1]).1);
                    let (who, s) = all(n);
                    out.push(format!(
                        "FAILS: {who} fail{s} for ξ0 ≤ {top} (every ξ0 assessed: {range})"
                    ));
                } else {
                    let (who, s) = all(failing.len());
                    let every = match always.len() {
                        0 => String::new(),
                        k => format!("; {k} at every one"),
                    };
                    out.push(format!(
                        "FAILS: {who} exceed{s} the allowable amplitude at some ξ0 assessed ({range}){every}"
                    ));
                    let from: Vec<String> = failing
                        .iter()
                        .filter_map(|m| Some((m, m.passes_from?)))
                        .enumerate()
                        .map(|(i, (m, p))| {
                            // With the digits that tell it from the largest failing ξ0.
                            let p = match m.fails_up_to {
                                Some(f) => percent_pair(f, p).1,
                                None => percent(p),
                            };
                            if i == 0 {
                                format!("{} passes from ξ0 = {p}", m.name)
                            } else {
                                format!("{} from {p}", m.name)
                            }
                        })
                        .collect();
                    let mut detail = from.join(", ");
                    for u in &unknown_above {
                        if !detail.is_empty() {
                            detail.push_str("; ");
                        }
                        detail.push_str(u);
                    }
                    if !always.is_empty() {
                        if !detail.is_empty() {
                            detail.push_str("; ");
                        }
                        detail.push_str(&format!(
                            "{} fail{} at every ξ0 assessed",
                            always.join(", "),
                            if always.len() == 1 { "s" } else { "" }
                        ));
                    }
                    out.push(detail);
                }
            }
            None => {
                out.push(format!(
                    "NOT KNOWN: some peaks are not known from the models (no envelope, unbounded growth, or a peak the data do not give) within ξ0 = {range}"
                ));
                let from: Vec<String> = self
                    .modes
                    .iter()
                    .filter(|m| m.passes.is_none())
                    .filter_map(|m| {
                        Some(format!(
                            "{} passes from ξ0 = {}",
                            m.name,
                            percent(m.passes_from?)
                        ))
                    })
                    .collect();
                if !from.is_empty() {
                    out.push(from.join(", "));
                }
            }
        }
        if let Some(g) = self
            .governing_mode
            .as_ref()
            .and_then(|g| self.modes.iter().find(|m| &m.name == g))
        {
            match g.damping_required {
                Some(req) => out.push(format!(
                    "governing: {} ({} Hz), needs ξ0 ≥ {} (the largest over the modes){}",
                    g.name,
                    sig(g.frequency_hz, 3),
                    percent_at_least(req),
                    if g.damping_required_extrapolated {
                        "; the allowable amplitude lies beyond the envelope's data: this damping is not checked against them (Eq. 12 extrapolated; with fit = \"none\", the damping that keeps the peak within the data)"
                    } else {
                        ""
                    }
                )),
                None => out.push(format!(
                    "governing: {} ({} Hz), the largest peak against its allowable amplitude",
                    g.name,
                    sig(g.frequency_hz, 3)
                )),
            }
        }
        let rows: usize = self.modes.iter().map(|m| m.rows).sum();
        let ext: usize = self.modes.iter().map(|m| m.extrapolated_rows).sum();
        let within = data.map(|d| format!(" ({d})")).unwrap_or_default();
        out.push(if ext == 0 {
            format!("every one of the {rows} mode rows lies within the envelope's data{within}")
        } else {
            format!(
                "{ext} of {rows} mode rows (marked †) {} beyond the envelope's data{within}: {}",
                if ext == 1 { "lies" } else { "lie" },
                if ext == 1 {
                    "an extrapolation"
                } else {
                    "extrapolations"
                }
            )
        });
        out
    }
}

fn sectional_words(
    s: &SectionalVerdict,
    data: Option<&str>,
    within: Option<[f64; 2]>,
) -> Vec<String> {
    let mut out = Vec::new();
    let range = |r: [f64; 2]| {
        if r[0] == r[1] {
            format!("Sc = {}", sig(r[0], 3))
        } else {
            format!("Sc = {} to {}", sig(r[0], 3), sig(r[1], 3))
        }
    };
    let assessed = s.scruton_assessed.map(range).unwrap_or_default();
    let largest = match s.unbounded_rows {
        0 => s
            .amax_largest
            .map(|a| {
                if s.amax_largest_lower_bound {
                    format!(
                        ", largest peak A > {} (above the data, not known)",
                        sig(a, 3)
                    )
                } else {
                    format!(", largest peak A = {}", sig(a, 3))
                }
            })
            .unwrap_or_default(),
        k => format!(", the peak unbounded at {k} of them (growth without limit: no largest peak)"),
    };
    out.push(match s.scruton_with_viv {
        Some(v) if Some(v) == s.scruton_assessed => format!(
            "rigid section: VIV at every one of the {} Scruton numbers assessed ({assessed}){largest}",
            s.rows
        ),
        Some(v) => format!(
            "rigid section: VIV at {} of the {} Scruton numbers assessed ({assessed}){largest}",
            range(v),
            s.rows,
        ),
        None => format!(
            "rigid section: no VIV at any of the {} Scruton numbers assessed ({assessed})",
            s.rows
        ),
    });
    if let (None, Some(d)) = (within, data) {
        out.push(format!(
            "the envelope's data ({d}) cover no Scruton number: no envelope peak lies within them (the envelope does not fall through their range of H1*: it grows without bound, or gives no VIV), so none of its answers is known from the data"
        ));
    }
    if let (Some(w), Some(d)) = (within, data) {
        let below = if w[0] > 0.0 {
            format!(
                "below Sc = {} the peak lies above the data's largest amplitude, ",
                sig(w[0], 3)
            )
        } else {
            String::new()
        };
        out.push(format!(
            "the envelope's data ({d}) cover {}; {below}above Sc = {} below their smallest: beyond the data, not findings",
            range(w),
            sig(w[1], 3)
        ));
    }
    out.push(if s.extrapolated_rows == 0 {
        format!(
            "every one of the {} sectional rows lies within the envelope's data",
            s.rows
        )
    } else {
        format!(
            "{} of {} sectional rows (marked †) {} beyond the envelope's data: {}",
            s.extrapolated_rows,
            s.rows,
            if s.extrapolated_rows == 1 {
                "lies"
            } else {
                "lie"
            },
            if s.extrapolated_rows == 1 {
                "an extrapolation"
            } else {
                "extrapolations"
            }
        )
    });
    if s.unbounded_rows > 0 {
        out.push(format!(
            "{} sectional {} unbounded growth (below the envelope's limit P0·2πD/B)",
            s.unbounded_rows,
            if s.unbounded_rows == 1 {
                "row predicts"
            } else {
                "rows predict"
            }
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::response::Tail;
    use crate::study::SectionalRow;

    /// A mode row with the numbers the verdict reads; the others are placeholders.
    fn row(name: &str, f: f64, xi: f64, amax_m: Option<f64>, allow: f64, req: f64) -> ModeRow {
        ModeRow {
            name: name.into(),
            omega: 2.0 * PI * f,
            frequency_hz: f,
            damping: xi,
            scruton: 0.0,
            amax: amax_m.map(|y| y / 6.0),
            amax_rigid: None,
            lambda: None,
            amax_hold: None,
            amax_extrapolate: None,
            below_data_rule: "hold",
            amax_df: None,
            lambda_df: None,
            amax_vdp: None,
            lambda_vdp: None,
            amax_m,
            acceleration: None,
            u_peak: None,
            allowable_m: allow,
            passes: amax_m.map(|y| y <= allow),
            damping_required: Some(req),
            mass: 3.0e4,
            level: 0.0,
            amax_rigid_df: None,
            amax_rigid_vdp: None,
            ur_peak: None,
            u_peak_source: None,
            u_lock_in: None,
            allowable_rule: "JTG/T 3360-01-2018 (0.04/f m)",
            extrapolated: amax_m.is_some_and(|y| y / 6.0 > 0.065),
            tail: Tail::Settles,
            below_data_share: None,
            below_data_excess: None,
            shape_source: String::new(),
            shape_points: 0,
            lambda_vdp_closed_form: 1.0,
            df_tail: None,
        }
    }

    #[test]
    fn the_governing_mode_needs_the_most_damping_and_every_failure_is_counted() {
        // Mode a fails below 0.5 % and passes from there; mode b fails everywhere.
        let rows = vec![
            row("a", 0.2, 0.002, Some(0.3), 0.2, 0.004),
            row("a", 0.2, 0.005, Some(0.15), 0.2, 0.004),
            row("a", 0.2, 0.01, Some(0.1), 0.2, 0.004),
            row("b", 0.45, 0.002, Some(0.6), 0.0889, 0.0239),
            row("b", 0.45, 0.005, Some(0.4), 0.0889, 0.0239),
            row("b", 0.45, 0.01, Some(0.2), 0.0889, 0.0239),
        ];
        let v = Verdict::new(&rows, None, 6.0, Some([0.011, 0.065]), None);
        assert_eq!(v.passes, Some(false));
        assert_eq!(v.governing_mode.as_deref(), Some("b"));
        assert_eq!(v.damping_required, Some(0.0239));
        assert_eq!(v.rows, 6);
        // amax = y/6 above 0.065 m/m: 0.6 and 0.4 m (b), none of a.
        assert_eq!(v.extrapolated_rows, 2);
        assert_eq!(v.damping_assessed, Some([0.002, 0.01]));
        let a = &v.modes[0];
        assert_eq!(
            (a.passes, a.fails_up_to, a.passes_from),
            (Some(false), Some(0.002), Some(0.005))
        );
        let b = &v.modes[1];
        assert_eq!(
            (b.passes, b.fails_up_to, b.passes_from),
            (Some(false), Some(0.01), None)
        );
        // 0.0889/6 = 0.0148 lies within [0.011, 0.065].
        assert!(!b.damping_required_extrapolated);
        assert_eq!(
            v.summary[..2],
            [
                "FAILS: both modes exceed the allowable amplitude at some ξ0 assessed (0.2 % to 1 %); 1 at every one",
                "a passes from ξ0 = 0.5 %; b fails at every ξ0 assessed"
            ]
        );
        assert!(
            v.summary[2].contains("governing: b (0.45 Hz), needs ξ0 ≥ 2.39 %"),
            "{:?}",
            v.summary
        );
        assert!(
            v.summary[3].starts_with("2 of 6 mode rows (marked †) lie beyond"),
            "{:?}",
            v.summary
        );
    }

    #[test]
    fn a_mode_that_fails_and_then_is_not_known_does_not_fail_everywhere() {
        // Fails at 0.1 % and 0.5 %; at 1 % its peak is not known (below the data, the limit
        // below their smallest amplitude): no row passes, yet not every row fails.
        let mut rows = vec![
            row("m1", 1.0, 0.001, Some(0.18), 0.04, 0.0),
            row("m1", 1.0, 0.005, Some(0.07), 0.04, 0.0),
            row("m1", 1.0, 0.01, None, 0.04, 0.0),
        ];
        for r in &mut rows {
            r.damping_required = None;
        }
        let v = Verdict::new(&rows, None, 6.0, None, None);
        assert_eq!(v.passes, Some(false));
        assert_eq!(
            (v.modes[0].fails_up_to, v.modes[0].passes_from),
            (Some(0.005), None)
        );
        assert!(
            !v.summary[0].contains("every ξ0 assessed:"),
            "{:?}",
            v.summary
        );
        assert_eq!(v.summary[1], "m1 fails for ξ0 ≤ 0.5 %, not known above");
        assert!(v.modes[0].not_known_above());
        assert_eq!(v.modes[0].damping_assessed, [0.001, 0.01]);
        // A mode assessed only up to 0.5 % that fails there fails at every ξ0 it was
        // assessed at, whatever the other modes' damping ratios.
        let mut rows2 = rows.clone();
        rows2.extend([
            row("m2", 2.0, 0.001, Some(0.18), 0.02, 0.0),
            row("m2", 2.0, 0.005, Some(0.07), 0.02, 0.0),
        ]);
        for r in &mut rows2 {
            r.damping_required = None;
        }
        let v = Verdict::new(&rows2, None, 6.0, None, None);
        assert!(v.modes[0].not_known_above());
        assert!(!v.modes[1].not_known_above());
        assert_eq!(v.modes[1].damping_assessed, [0.001, 0.005]);
        assert!(
            v.summary.iter().any(|l| l.ends_with("; 1 at every one")),
            "{:?}",
            v.summary
        );
    }

    #[test]
    fn a_mode_not_known_at_low_damping_that_passes_above_says_from_where() {
        let rows = vec![
            row("m1", 1.0, 0.001, None, 0.04, 0.002),
            row("m1", 1.0, 0.002, Some(0.03), 0.04, 0.002),
            row("m1", 1.0, 0.005, Some(0.01), 0.04, 0.002),
        ];
        let v = Verdict::new(&rows, None, 6.0, None, None);
        assert_eq!((v.passes, v.modes[0].passes_from), (None, Some(0.002)));
        assert!(v.summary[0].starts_with("NOT KNOWN"), "{:?}", v.summary);
        assert_eq!(v.summary[1], "m1 passes from ξ0 = 0.2 %");
    }

    #[test]
    fn a_bridge_that_fails_everywhere_says_so_and_one_that_passes_too() {
        let fail = vec![
            row("m1", 0.2, 0.001, Some(0.5), 0.2, 0.012),
            row("m1", 0.2, 0.01, Some(0.22), 0.2, 0.012),
        ];
        let v = Verdict::new(&fail, None, 6.0, None, None);
        assert_eq!(
            v.summary[0],
            "FAILS: the mode fails for ξ0 ≤ 1 % (every ξ0 assessed: 0.1 % to 1 %)"
        );
        let pass = vec![row("m1", 0.2, 0.01, Some(0.1), 0.2, 0.004)];
        let v = Verdict::new(&pass, None, 6.0, None, None);
        assert_eq!(v.passes, Some(true));
        assert!(v.summary[0].starts_with("PASSES"));
        // An unknown answer is not a pass.
        let unknown = vec![row("m1", 0.2, 0.01, None, 0.2, 0.004)];
        assert_eq!(Verdict::new(&unknown, None, 6.0, None, None).passes, None);
        // No bridge: nothing to pass or fail.
        assert_eq!(Verdict::new(&[], None, 6.0, None, None).passes, None);
    }

    #[test]
    fn a_required_damping_beyond_the_data_is_flagged() {
        // 0.5 m / 6 m = 0.083 > 0.065.
        let rows = vec![row("m1", 0.08, 0.01, Some(0.6), 0.5, 0.02)];
        let v = Verdict::new(&rows, None, 6.0, Some([0.011, 0.065]), None);
        assert!(v.modes[0].damping_required_extrapolated);
        assert!(
            v.summary[1].contains("not checked against them"),
            "{:?}",
            v.summary
        );
    }

    #[test]
    fn a_sweep_states_where_the_data_end() {
        let counts = Counts {
            rows: 11,
            extrapolated: 2,
            unbounded: 0,
            viv_scruton: Some([1.9, 150.0]),
            amax_largest: Some(0.066),
            ..Counts::default()
        };
        let s = SectionalVerdict::new(&counts, &[1.9, 150.0, 3.3]);
        assert_eq!(s.scruton_assessed, Some([1.9, 150.0]));
        let v = Verdict::new(
            &[],
            Some(s),
            0.075,
            Some([0.011, 0.0654]),
            Some([1.2, 78.0]),
        );
        assert_eq!((v.passes, v.extrapolated_rows, v.rows), (None, 2, 11));
        assert!(
            v.summary[1].contains("below Sc = 1.2 the peak lies above the data's largest amplitude, above Sc = 78 below their smallest"),
            "{:?}",
            v.summary
        );
        assert!(
            v.summary[2].starts_with("2 of 11 sectional rows"),
            "{:?}",
            v.summary
        );
        assert!(
            v.summary[0].ends_with("largest peak A = 0.066"),
            "{:?}",
            v.summary
        );
        // The largest from a row above the measured boundary's data: a lower bound, said so.
        let mut rows = vec![SectionalRow {
            scruton: 1.0,
            level: 0.6,
            amax: Some(0.0654),
            amax_low: None,
            amax_high: None,
            amax_df: None,
            ur_peak: None,
            amax_vdp: None,
            extrapolated: true,
            steady: Default::default(),
            tail: Tail::AboveRange { hi: 0.0654 },
            lock_in: None,
            df_tail: None,
            df_bracket: None,
        }];
        rows.push(SectionalRow {
            scruton: 5.0,
            amax: Some(0.05),
            extrapolated: false,
            tail: Tail::Settles,
            ..rows[0].clone()
        });
        let counts = Counts::of(&rows);
        assert_eq!(counts.amax_largest, Some(0.0654));
        assert!(counts.amax_largest_lower_bound);
        let v = Verdict::new(
            &[],
            Some(SectionalVerdict::new(&counts, &[1.0, 5.0])),
            0.075,
            None,
            None,
        );
        assert!(
            v.summary[0].ends_with("largest peak A > 0.0654 (above the data, not known)"),
            "{:?}",
            v.summary
        );
    }
}
