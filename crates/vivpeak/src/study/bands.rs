//! Bootstrap bands (Sec. 4): the envelope refitted to every replicate of the identified
//! curves, the 90 % band it gives on each peak and on the envelope itself, and the rows of
//! the identified curves.

use super::models::{AeroData, Identified, Models, RecordInfo};
use super::SectionalRow;
use crate::aero::{AeroDamping, Curve, Envelope};
use crate::identify::{self, H1Curve};
use crate::response::SteadySolver;
use crate::section::Section;

/// One record in a report (`"records"` rows of the JSON).
pub type RecordRow = RecordInfo;

/// One identified point in the JSON (`"identified"` rows).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct IdentifiedRow {
    /// Reduced speed.
    pub ur: f64,
    /// A = y/D.
    pub amplitude: f64,
    /// H1*(A) at that Ur.
    pub h1: f64,
    /// Lower end of the 90 % band (null without bootstrap).
    pub h1_low: Option<f64>,
    /// Upper end of the 90 % band (null without bootstrap).
    pub h1_high: Option<f64>,
    /// The methods: "decay", "grow", "decay+grow", "decay+steady", …
    pub source: String,
    /// The records it came from.
    pub records: Vec<String>,
}

/// The band on the fitted envelope at one amplitude (`"envelope_band"` rows).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct BandRow {
    /// A = y/D.
    pub amplitude: f64,
    /// The fitted envelope H1*max(A).
    pub h1: f64,
    /// Lower end of the 90 % band.
    pub low: f64,
    /// Upper end.
    pub high: f64,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The Eq. 12 envelope refitted to every bootstrap replicate of the identified curves, with
/// the case's other steady-amplitude curves resampled by points (steady method) and its
/// family and peaks held fixed; replicates whose fit fails are left out.
pub(super) fn replicate_envelopes(
    aero: &AeroData,
    section: &Section,
    identified: &Identified,
) -> Vec<crate::aero::Envelope> {
    let nrep = identified.replicates();
    let mut fixed: Vec<Curve> = Vec::new();
    if let Some(f) = &aero.family {
        fixed.extend(f.curves().iter().cloned());
    }
    // Steady curves not combined with a record: point-resampling replicates of their own.
    let mut resampled: Vec<(Curve, H1Curve)> = Vec::new();
    if let Some(s) = &aero.steady {
        for c in s.family.iter().flat_map(|f| f.curves()) {
            if identified.replaces(c.ur()) {
                continue;
            }
            let pts: Vec<(f64, f64)> = c
                .amplitudes()
                .iter()
                .copied()
                .zip(c.values().iter().copied())
                .collect();
            let seed = c.ur().to_bits();
            resampled.push((c.clone(), identify::steady_curve(&pts, nrep, seed)));
        }
    }
    let peaks = aero
        .peaks
        .as_ref()
        .map(|p| crate::fit::peak_points(section, &p.rows))
        .unwrap_or_default();
    (0..nrep)
        .filter_map(|b| {
            let mut curves = fixed.clone();
            for (c, h) in &resampled {
                // a resample with fewer than two distinct amplitudes keeps the curve itself
                curves.push(h.replicate_curve(c.ur(), b).unwrap_or_else(|| c.clone()));
            }
            for c in &identified.curves {
                curves.push(c.curve.replicate_curve(c.ur, b)?);
            }
            let fam = crate::aero::Family::new(curves).ok()?;
            let mut points = crate::fit::boundary_points(&fam, false);
            points.extend(peaks.iter().copied());
            crate::fit::fit_envelope(&points, aero.terms)
                .ok()
                .map(|f| f.envelope)
        })
        .collect()
}

/// The solvers of the replicate envelopes for a sweep of `rows` Scruton numbers (none
/// without enough replicates): the bias-corrected, widened band of
/// [`crate::identify::bootstrap::corrected_band`] on each peak comes from them.
pub(super) fn band_solvers(
    replicates: &[Envelope],
    rows: usize,
) -> crate::error::Result<Vec<SteadySolver<&Envelope>>> {
    if replicates.len() < crate::identify::bootstrap::MIN_REPLICATES {
        return Ok(Vec::new());
    }
    // Each replicate is solved at every row: its own refined sub-grid pays for itself only
    // on long sweeps.
    replicates
        .iter()
        .map(|e| {
            if rows >= 10_000 {
                SteadySolver::new(e)
            } else {
                SteadySolver::with_sub_grid(e, crate::aero::SubGrid::UNIFORM)
            }
        })
        .collect()
}

/// Fills `amax_low`/`amax_high` of `rows` from the replicate envelopes' solvers (none:
/// no bands).
pub(super) fn apply_bands(solvers: &[SteadySolver<&Envelope>], rows: &mut [SectionalRow]) {
    if solvers.is_empty() {
        return;
    }
    let est: Vec<f64> = rows.iter().map(|r| r.amax.unwrap_or(f64::NAN)).collect();
    let reps: Vec<Vec<f64>> = solvers
        .iter()
        .map(|s| {
            rows.iter()
                .map(|r| {
                    let a = s.peak(r.level).amplitude;
                    if a.is_finite() {
                        a
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        })
        .collect();
    let (lo, hi) =
        crate::identify::bootstrap::corrected_band(&est, &reps, crate::identify::bootstrap::LEVEL);
    for (k, r) in rows.iter_mut().enumerate() {
        if r.amax.is_some() {
            r.amax_low = finite(lo[k]).map(|v| v.max(0.0));
            r.amax_high = finite(hi[k]);
        }
    }
}

/// The rows of the identified curves (with their 90 % bands), the records, and the 90 %
/// bootstrap band on the fitted envelope (`None` without enough replicates).
pub(super) fn report(
    i: &Identified,
    models: &Models,
) -> (Vec<IdentifiedRow>, Vec<RecordRow>, Option<Vec<BandRow>>) {
    let mut rows = Vec::new();
    for c in &i.curves {
        let band = c.curve.band();
        for (k, (&a, &h)) in c.curve.amplitudes.iter().zip(&c.curve.h1).enumerate() {
            rows.push(IdentifiedRow {
                ur: c.ur,
                amplitude: a,
                h1: h,
                h1_low: band.as_ref().and_then(|b| finite(b.0[k])),
                h1_high: band.as_ref().and_then(|b| finite(b.1[k])),
                source: c.curve.source(),
                records: c.files.clone(),
            });
        }
    }
    let records = i.records.clone();
    let band = match (&models.envelope, models.replicates.len()) {
        (Some((e, Some(fit))), n) if n >= crate::identify::bootstrap::MIN_REPLICATES => {
            let (lo, hi) = fit.amplitude_range;
            let grid: Vec<f64> = (0..25).map(|k| lo + (hi - lo) * k as f64 / 24.0).collect();
            let est: Vec<f64> = grid.iter().map(|&a| e.h1(a)).collect();
            let reps: Vec<Vec<f64>> = models
                .replicates
                .iter()
                .map(|r| grid.iter().map(|&a| r.h1(a)).collect())
                .collect();
            let (l, h) = crate::identify::bootstrap::corrected_band(
                &est,
                &reps,
                crate::identify::bootstrap::LEVEL,
            );
            Some(
                grid.iter()
                    .enumerate()
                    .map(|(k, &a)| BandRow {
                        amplitude: a,
                        h1: est[k],
                        low: l[k],
                        high: h[k],
                    })
                    .collect(),
            )
        }
        _ => None,
    };
    (rows, records, band)
}

impl Models {
    /// The rows of the identified curves of `identified`, its records, and the 90 % band on
    /// the fitted envelope (`None` without enough bootstrap replicates).
    pub fn identified_report(
        &self,
        identified: &Identified,
    ) -> (Vec<IdentifiedRow>, Vec<RecordRow>, Option<Vec<BandRow>>) {
        report(identified, self)
    }
}
