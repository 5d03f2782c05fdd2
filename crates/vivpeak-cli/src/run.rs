//! `vivpeak run`: a case's whole study through [`vivpeak::study`]: the models (the envelope
//! given, or fitted to the case's data with Eq. 12, van der Pol beside it, the DF family),
//! the peaks at every requested Scruton number, measured peaks against the models, and the
//! bridge's modes. This module only maps the library's errors to messages that name the
//! case's keys and files.
//!
//! The [`Report`] is the JSON contract: add fields freely, never rename them.

use crate::case::Case;
use crate::diag::InputError;
use serde::Serialize;
pub use vivpeak::study::Models;
use vivpeak::study::{
    sectional, BandRow, Comparison, EnvelopeSummary, IdentifiedRow, ModeRow, ModelsError, PointRow,
    RecordRow, SectionalRow, VdpSummary,
};

/// Everything `vivpeak run` computes.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The case file.
    pub case: String,
    /// Section width and depth, m.
    pub section: [f64; 2],
    /// The envelope (null when the case has none).
    pub envelope: Option<EnvelopeSummary>,
    /// The van der Pol model (null when the case has none).
    pub vdp: Option<VdpSummary>,
    /// The envelope points from the data.
    pub points: Vec<PointRow>,
    /// Peak amplitudes at the requested Scruton numbers (null without `[sectional]`).
    pub sectional: Option<Vec<SectionalRow>>,
    /// Measured peaks against the models (null without peak data).
    pub comparison: Option<Vec<Comparison>>,
    /// Each mode of a flexible deck at each damping ratio (null without `[bridge]`).
    pub modes: Option<Vec<ModeRow>>,
    /// H1* identified from `[[aero.signal]]` records (null without them).
    pub identified: Option<Vec<IdentifiedRow>>,
    /// The records behind `identified` (null without them).
    pub records: Option<Vec<RecordRow>>,
    /// The 90 % bootstrap band on the fitted envelope (null without bands).
    pub envelope_band: Option<Vec<BandRow>>,
    /// Warnings for the user.
    pub warnings: Vec<String>,
}

/// The data files the envelope points come from, for messages ("family.csv and peaks.csv").
fn data_sources(case: &Case) -> String {
    let a = &case.aero;
    let mut names: Vec<String> = [
        ("family", a.family_path.as_ref()),
        ("steady", a.steady_path.as_ref()),
        ("peaks", a.peaks_path.as_ref()),
    ]
    .into_iter()
    .filter_map(|(key, p)| p.map(|p| format!("[aero] {key} = {}", p.display())))
    .collect();
    if a.data.identified.is_some() {
        names.push("[[aero.signal]]".into());
    }
    if names.is_empty() {
        "the case".into()
    } else {
        names.join(", ")
    }
}

/// Builds the models of `case` ([`Models::build`]), its errors named by the case's keys.
pub fn models(case: &Case) -> Result<Models, InputError> {
    Models::build(&case.aero.data, &case.section).map_err(|e| {
        let path = case.path.display();
        let sources = data_sources(case);
        InputError(match e {
            ModelsError::Identified(e) => format!("{path}: [[aero.signal]]: {e}"),
            ModelsError::Family(e) => format!(
                "{path}: [aero] family and steady data: {e}; give each Ur in one file only"
            ),
            ModelsError::Boundary { points, source } => format!(
                "{path}: [aero] fit = \"none\": the {points} envelope point(s) of {sources}: {source}"
            ),
            ModelsError::Fit { points, source } => format!(
                "{path}: [aero]: cannot fit Eq. 12 to the {points} envelope point(s) of {sources}: {source}"
            ),
            ModelsError::VanDerPol(e) => format!(
                "{path}: [aero]: cannot fit van der Pol to the envelope points of {sources}: {e}"
            ),
        })
    })
}

/// Runs the study of `case`.
pub fn run(case: &Case) -> Result<Report, InputError> {
    let models = models(case)?;
    run_with(case, &models)
}

/// Runs the study of `case` with its models already built (the report reuses them).
pub fn run_with(case: &Case, models: &Models) -> Result<Report, InputError> {
    let internal = |e| crate::diag::internal(&case.path, e);
    let mut warnings = case.warnings.clone();
    let section = &case.section;
    let envelope = models.envelope_summary(&mut warnings);
    let vdp = models.vdp_summary(&mut warnings);
    let sectional = match &case.scruton {
        Some(list) => {
            let sweep = sectional::sweep(models, section, list).map_err(internal)?;
            warnings.extend(sweep.warnings);
            Some(sweep.rows)
        }
        None => None,
    };
    let comparison = case
        .aero
        .data
        .peaks
        .as_ref()
        .map(|p| sectional::compare(models, section, &p.rows, p.ur.as_deref()))
        .transpose()
        .map_err(internal)?;
    let modes = match &case.bridge {
        Some(b) => {
            let study = b.assess(models, &case.air, section).map_err(internal)?;
            warnings.extend(study.warnings);
            Some(study.rows)
        }
        None => None,
    };
    let (identified, records, envelope_band) = match &case.aero.data.identified {
        Some(i) => {
            warnings.extend(i.warnings.iter().cloned());
            let (a, b, c) = models.identified_report(i);
            (Some(a), Some(b), c)
        }
        None => (None, None, None),
    };
    Ok(Report {
        case: case.path.display().to_string(),
        section: [section.width, section.depth],
        envelope,
        vdp,
        points: models.point_rows(),
        sectional,
        comparison,
        modes,
        identified,
        records,
        envelope_band,
        warnings,
    })
}
