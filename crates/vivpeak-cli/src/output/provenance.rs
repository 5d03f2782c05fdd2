//! What a report rests on, said in the terminal and the HTML alike: the study's title, the
//! version, commit and date it was made with, where each source of H1* comes from
//! (synthetic or measured, from the source note next to its file), and the assumptions a
//! checker must accept (air density, the rule below and above the data, the allowable
//! amplitude, the mode shapes, the DF model's range).

use crate::case::Case;
use crate::run::Report;
use std::path::{Path, PathBuf};
use vivpeak::study::digits::{percent, sig};

/// The version of vivpeak and, when it was built from a git checkout, the commit
/// ("vivpeak 0.1.0 (commit 0123456789ab)").
pub fn version() -> String {
    let commit = env!("VIVPEAK_COMMIT");
    if commit.is_empty() {
        format!("vivpeak {}", env!("CARGO_PKG_VERSION"))
    } else {
        format!("vivpeak {} (commit {commit})", env!("CARGO_PKG_VERSION"))
    }
}

/// The civil date (year, month, day) of `days` since 1970-01-01 (H. Hinnant's algorithm).
fn civil(days: i64) -> (i64, u32, u32) {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// `seconds` since 1970-01-01 UTC as "YYYY-MM-DD HH:MM UTC".
pub fn utc(seconds: i64) -> String {
    let (y, m, d) = civil(seconds.div_euclid(86_400));
    let s = seconds.rem_euclid(86_400);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        s / 3600,
        s % 3600 / 60
    )
}

/// The date of the report: `SOURCE_DATE_EPOCH` (seconds, for reproducible reports) when
/// set, else now.
pub fn date() -> String {
    let now = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs() as i64)
        });
    utc(now)
}

/// The study's name: the case's `title`, else its folder's name for a `case.toml`, else the
/// file's stem.
pub fn title(case: &Case) -> String {
    if let Some(t) = &case.about.title {
        return t.trim().to_string();
    }
    let stem = case
        .path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let dir = case.path.canonicalize().ok().and_then(|p| {
        p.parent()
            .and_then(Path::file_name)
            .map(|n| n.to_string_lossy().into_owned())
    });
    match dir {
        Some(d) if stem == "case" && !d.is_empty() => d,
        _ if !stem.is_empty() => stem,
        _ => case.path.display().to_string(),
    }
}

/// What a source note says its data are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Nature {
    /// The note calls the data synthetic (made up, not measured).
    Synthetic,
    /// The note speaks of measurements.
    Measured,
    /// The note says neither.
    NotStated,
    /// There is no note next to the file.
    NoNote,
    /// Given in the case file itself.
    Given,
}

impl Nature {
    /// In words.
    pub fn word(self) -> &'static str {
        match self {
            Nature::Synthetic => "SYNTHETIC",
            Nature::Measured => "measured",
            Nature::NotStated => "not stated",
            Nature::NoNote => "no source note",
            Nature::Given => "given in the case file",
        }
    }
}

/// One source of H1* and what its note says.
#[derive(Debug, Clone)]
pub struct Source {
    /// What it is ("DF family", "measured peaks", …) and the case key.
    pub what: String,
    /// The file as the case names it (none for a model given in the case).
    pub file: Option<String>,
    /// Synthetic, measured, …
    pub nature: Nature,
    /// The note's file and its first line (its title), when there is one.
    pub note: Option<(String, String)>,
}

/// Largest source note read (a note, not data).
const MAX_NOTE: u64 = 256 * 1024;

/// The `SOURCE.md` in `dir`: what it says of the data, its path and its first line.
fn note_of(dir: &Path) -> (Nature, Option<(String, String)>) {
    let p = dir.join("SOURCE.md");
    let text = match std::fs::metadata(&p) {
        Ok(m) if m.is_file() && m.len() <= MAX_NOTE => std::fs::read_to_string(&p).ok(),
        _ => None,
    };
    let Some(text) = text else {
        return (Nature::NoNote, None);
    };
    let lower = text.to_lowercase();
    let nature = if lower.contains("synthetic") {
        Nature::Synthetic
    } else if lower.contains("measur") {
        Nature::Measured
    } else {
        Nature::NotStated
    };
    let first = text
        .lines()
        .map(|l| l.trim().trim_start_matches('#').trim())
        .find(|l| !l.is_empty())
        .unwrap_or("")
        .replace('`', "");
    (nature, Some((p.display().to_string(), first)))
}

/// The sources of H1* of `case`.
pub fn sources(case: &Case, report: &Report) -> Vec<Source> {
    let base = case.path.parent().unwrap_or(Path::new("")).to_path_buf();
    let mut out = Vec::new();
    let mut file = |what: &str, written: &Path| {
        let full: PathBuf = base.join(written);
        let (nature, note) = note_of(full.parent().unwrap_or(Path::new("")));
        out.push(Source {
            what: what.to_string(),
            file: Some(written.display().to_string()),
            nature,
            note,
        });
    };
    let a = &case.aero;
    if let Some(p) = &a.family_path {
        file("DF family H1*(A, K) ([aero] family)", p);
    }
    if let Some(p) = &a.steady_path {
        file("steady amplitudes ([aero] steady)", p);
    }
    if let Some(p) = &a.peaks_path {
        file("measured peaks ([aero] peaks)", p);
    }
    if let Some(recs) = &report.records {
        for r in recs {
            file(
                &format!("record at Ur = {} ([[aero.signal]])", r.ur),
                Path::new(&r.file),
            );
        }
    }
    // A model given in the case: the case's own note says where it comes from, in the item
    // that names it.
    let (_, case_note) = note_of(&base);
    let given = |what: &str, keyword: &str| Source {
        what: what.to_string(),
        file: None,
        nature: Nature::Given,
        note: case_note
            .as_ref()
            .map(|(p, first)| (p.clone(), note_item(p, keyword).unwrap_or(first.clone()))),
    };
    if report.envelope.as_ref().is_some_and(|e| e.origin == "case") {
        out.push(given("envelope, Eq. 12 ([aero.envelope])", "envelope"));
    }
    if report.vdp.as_ref().is_some_and(|v| v.origin == "case") {
        let vdp = given("van der Pol model ([aero.vdp])", "van der pol");
        // One line for both models when the note says the same of them.
        match out.last_mut() {
            Some(env) if env.nature == Nature::Given && env.note == vdp.note => {
                env.what = format!("{} and {}", env.what, vdp.what);
            }
            _ => out.push(vdp),
        }
    }
    out
}

/// The item (a list entry or paragraph) of the note at `path` that first names `keyword`,
/// as one line.
fn note_item(path: &str, keyword: &str) -> Option<String> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut items: Vec<String> = Vec::new();
    for line in text.lines() {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            items.push(String::new());
        } else if t.starts_with("- ") || t.starts_with("* ") || items.is_empty() {
            items.push(t[2.min(t.len())..].trim().to_string());
        } else if let Some(last) = items.last_mut() {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(t);
        }
    }
    items
        .into_iter()
        .find(|i| i.to_lowercase().contains(keyword))
        .map(|i| i.replace(['`', '*'], ""))
}

/// The assumptions of the report, one statement each (plain text, the same in the terminal
/// and the HTML).
pub fn assumptions(case: &Case, report: &Report) -> Vec<String> {
    let mut out = Vec::new();
    let s = &case.section;
    out.push(format!(
        "air density ρ = {} kg/m³; section B = {} m, D = {} m (B/D = {}); H1* is D-based, Sc = 4πmξ0/(ρBD), A = y/D",
        sig(case.air.density, 4),
        sig(s.width, 4),
        sig(s.depth, 4),
        sig(s.width / s.depth, 3)
    ));
    if let Some(e) = &report.envelope {
        let how = match (e.origin, e.fit) {
            ("case", _) => "given in the case file".to_string(),
            (_, "none") => {
                "the data's upper boundary itself (fit = \"none\", no Eq. 12)".to_string()
            }
            (_, fit) => format!("fitted to {} envelope points ({fit})", report.points.len()),
        };
        let range = e
            .amplitude_range
            .map(|[lo, hi]| format!("; its data span A = {} to {}", sig(lo, 3), sig(hi, 3)))
            .unwrap_or_else(|| {
                "; no data range is known: every answer is unchecked against data".into()
            });
        let beyond = if e.fit == "none" {
            "below the data it is held at its first value, above them (and where the curve on top ends inside them) a peak is not known (such answers are flagged †)"
        } else {
            "above the data the envelope model is Eq. 12 extrapolated (such answers are flagged †)"
        };
        out.push(format!("envelope H1*max(A): {how}{range}; {beyond}"));
    }
    if let Some(rows) = report.modes.as_deref().filter(|r| !r.is_empty()) {
        let rule = rows[0].below_data_rule;
        out.push(match rule {
            "hold" => "near a mode's nodes, where the local amplitude is below the data's smallest, H1*max is held at its value there ([bridge] below_data = \"hold\")".to_string(),
            "extrapolate" => "near a mode's nodes, where the local amplitude is below the data's smallest, Eq. 12 is used as it is ([bridge] below_data = \"extrapolate\")".to_string(),
            other => format!("below the data: {other}"),
        });
        let rules: Vec<&str> = {
            let mut r: Vec<&str> = rows.iter().map(|r| r.allowable_rule).collect();
            r.dedup();
            r
        };
        out.push(format!(
            "allowable amplitude: {}",
            rules
                .iter()
                .map(|r| if r.starts_with("JTG") {
                    "JTG/T 3360-01-2018, 0.04/f m with f in Hz".to_string()
                } else {
                    r.to_string()
                })
                .collect::<Vec<_>>()
                .join("; ")
        ));
        if rows.iter().any(|r| r.shape_source.starts_with("girder")) {
            out.push("mode shapes: from the Euler–Bernoulli girder of [bridge.girder], a first approximation (not finite-element shapes)".into());
        }
        if let Some(df) = df_range(rows, case) {
            out.push(df);
        }
    }
    out
}

/// Why the DF model has no answer at the smallest damping ratios: its peak lies above the
/// family's largest amplitude, where the family says nothing.
fn df_range(rows: &[vivpeak::study::ModeRow], case: &Case) -> Option<String> {
    let fam = case.aero.data.family.as_ref()?;
    let top = fam.amplitude_grid().last().copied()?;
    let mut names: Vec<&str> = Vec::new();
    for r in rows {
        if !names.contains(&r.name.as_str()) {
            names.push(&r.name);
        }
    }
    let mut starts = Vec::new();
    let mut none = Vec::new();
    for n in &names {
        let mut mine: Vec<&vivpeak::study::ModeRow> =
            rows.iter().filter(|r| &r.name == n).collect();
        mine.sort_by(|a, b| a.damping.total_cmp(&b.damping));
        let missing = mine.iter().take_while(|r| r.amax_df.is_none()).count();
        if missing == mine.len() {
            none.push(n.to_string());
        } else if missing > 0 {
            starts.push(mine[missing].damping);
        }
    }
    if starts.is_empty() && none.is_empty() {
        return None;
    }
    let lo = starts.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = starts.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let from = if starts.is_empty() {
        String::new()
    } else if lo == hi {
        format!("its curves start at ξ0 = {}", percent(lo))
    } else {
        format!(
            "its curves start at ξ0 = {} to {}",
            sig(100.0 * lo, 3),
            percent(hi)
        )
    };
    let none = if none.is_empty() {
        String::new()
    } else {
        format!("; no DF answer at all for {}", none.join(", "))
    };
    Some(format!(
        "DF model: the family is never extrapolated in A; below the damping where its peak would exceed the family's largest amplitude (A = {}) it has no answer (—): {from}{none}",
        sig(top, 3)
    ))
}

/// What the report says about its inputs: computed once with the results, rendered by the
/// text and the HTML alike.
#[derive(Debug, Clone, Default)]
pub struct Inputs {
    /// The study's title ([`title`]).
    pub title: String,
    /// The case's `description`.
    pub description: Option<String>,
    /// The sources of H1* and what their notes say ([`sources`]).
    pub sources: Vec<Source>,
    /// The assumptions ([`assumptions`]).
    pub assumptions: Vec<String>,
}

impl Source {
    /// The source in one line: "DF family … ../synthetic-b4/family.csv: SYNTHETIC (note …)".
    pub fn line(&self) -> String {
        let file = self
            .file
            .as_ref()
            .map(|f| format!(" {f}"))
            .unwrap_or_default();
        let note = self
            .note
            .as_ref()
            .map(|(p, first)| {
                let name = Path::new(p)
                    .file_name()
                    .map_or(p.clone(), |n| n.to_string_lossy().into_owned());
                format!(" ({name}: \"{first}\")")
            })
            .unwrap_or_default();
        format!("{}{file}: {}{note}", self.what, self.nature.word())
    }
}

/// The [`Inputs`] of `case` and its `report`.
pub fn inputs(case: &Case, report: &Report) -> Inputs {
    Inputs {
        title: title(case),
        description: case.about.description.clone(),
        sources: sources(case, report),
        assumptions: assumptions(case, report),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_the_civil_calendar() {
        assert_eq!(utc(0), "1970-01-01 00:00 UTC");
        // 2000-02-29 12:34 UTC: a leap day of a century leap year.
        assert_eq!(utc(951_827_640), "2000-02-29 12:34 UTC");
        assert_eq!(utc(1_797_840_000), "2026-12-21 08:00 UTC");
    }
}
