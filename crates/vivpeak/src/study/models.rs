//! The sources of H1* of a section and the models built from them.

use crate::aero::{Curve, Envelope, EnvelopeModel, Family, UpperEnvelope, VanDerPol};
use crate::error::Error;
use crate::fit::{self, EnvelopeFit, EnvelopePoint, PointKind, Source, Terms};
use crate::identify::H1Curve;
use crate::section::Section;

/// Steady amplitudes measured at several Scruton numbers (Eq. 11).
#[derive(Debug, Clone, Default)]
pub struct SteadyData {
    /// Rows (Ur, Sc, A).
    pub rows: Vec<(f64, f64, f64)>,
    /// The curves built from them, one per Ur with two or more Scruton numbers.
    pub family: Option<Family>,
    /// Rows (Ur, Sc, A) whose Ur has this one steady amplitude only: no curve, but still a
    /// point (A, Sc·B/(2πD)) below the envelope, which the fit uses.
    pub singles: Vec<(f64, f64, f64)>,
}

/// Peak amplitudes measured at several Scruton numbers.
#[derive(Debug, Clone, Default)]
pub struct PeakData {
    /// Rows (Sc, A).
    pub rows: Vec<(f64, f64)>,
    /// Reduced speed of each peak, when the data give it.
    pub ur: Option<Vec<f64>>,
}

/// How the envelope H1*max(A) is made from the data (docs/fitting.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitChoice {
    /// Eq. 12, fitted by least squares or one-sided (nowhere below the data's boundary).
    Eq12(fit::Fit),
    /// No Eq. 12: the upper boundary itself, interpolated monotonically.
    None,
}

impl FitChoice {
    /// The name in the case file and the JSON (`envelope.fit`): "least-squares",
    /// "one-sided" or "none".
    pub fn name(self) -> &'static str {
        match self {
            FitChoice::Eq12(f) => f.name(),
            FitChoice::None => "none",
        }
    }
}

impl Default for FitChoice {
    fn default() -> Self {
        FitChoice::Eq12(fit::Fit::LeastSquares)
    }
}

/// What one free-vibration record gave (Sec. 4; `"records"` rows of the JSON).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct RecordInfo {
    /// The record's name (its file as given).
    pub file: String,
    /// Reduced speed.
    pub ur: f64,
    /// "decay" or "grow" (given or detected).
    pub kind: &'static str,
    /// The amplitude it settled at, if it did.
    pub steady_amplitude: Option<f64>,
    /// The amplitude range identified.
    pub amplitude_range: [f64; 2],
}

/// The identified H1*(A) of one reduced speed: its records merged, combined with the steady
/// amplitudes of that Ur when there are some.
#[derive(Debug, Clone)]
pub struct IdentifiedCurve {
    /// Reduced speed.
    pub ur: f64,
    /// The curve, with its bootstrap replicates.
    pub curve: H1Curve,
    /// The records it came from.
    pub files: Vec<String>,
    /// Whether the steady amplitudes at this Ur were combined into it.
    pub with_steady: bool,
}

/// Everything a set of records gave ([`super::identify_records`]).
#[derive(Debug, Clone, Default)]
pub struct Identified {
    /// One curve per Ur, sorted by Ur.
    pub curves: Vec<IdentifiedCurve>,
    /// Per record, in the order given.
    pub records: Vec<RecordInfo>,
    /// Warnings, each naming its record.
    pub warnings: Vec<String>,
}

/// Two reduced speeds are the same test when they agree to 1e-6.
pub(crate) fn same_ur(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-6 * a.abs().max(b.abs())
}

impl Identified {
    /// Whether a steady-amplitude curve of reduced speed `ur` was combined into an identified
    /// curve (and so must not enter the family a second time).
    pub fn replaces(&self, ur: f64) -> bool {
        self.curves
            .iter()
            .any(|c| c.with_steady && same_ur(c.ur, ur))
    }

    /// Whether `ur` is the reduced speed of an identified curve.
    pub fn has(&self, ur: f64) -> bool {
        self.curves.iter().any(|c| same_ur(c.ur, ur))
    }

    /// The PCHIP curves, for the family.
    pub fn family_curves(&self) -> crate::Result<Vec<Curve>> {
        self.curves.iter().map(|c| c.curve.curve(c.ur)).collect()
    }

    /// Number of bootstrap replicates every curve has (0 when one has none).
    pub fn replicates(&self) -> usize {
        self.curves
            .iter()
            .map(|c| c.curve.replicates.len())
            .min()
            .unwrap_or(0)
    }
}

/// The sources of H1* of one section: any combination of data, or models given directly.
#[derive(Debug, Clone)]
pub struct AeroData {
    /// A tabulated family H1*(A, K).
    pub family: Option<Family>,
    /// Steady amplitudes at several Scruton numbers.
    pub steady: Option<SteadyData>,
    /// Peak amplitudes at several Scruton numbers.
    pub peaks: Option<PeakData>,
    /// Curves identified from free-vibration records.
    pub identified: Option<Identified>,
    /// Number of Eq. 12 terms to fit (default [`Terms::Auto`]).
    pub terms: Terms,
    /// How the envelope is made from the data.
    pub fit: FitChoice,
    /// An envelope given directly (wins over the data).
    pub envelope: Option<Envelope>,
    /// A van der Pol model given directly (wins over the data).
    pub vdp: Option<VanDerPol>,
}

impl Default for AeroData {
    /// No data; Eq. 12 fitted by least squares once data are added, its number of terms
    /// chosen by the amplitude error ([`Terms::Auto`]).
    fn default() -> Self {
        AeroData {
            family: None,
            steady: None,
            peaks: None,
            identified: None,
            terms: Terms::Auto,
            fit: FitChoice::default(),
            envelope: None,
            vdp: None,
        }
    }
}

impl AeroData {
    /// A tabulated family alone, Eq. 12 fitted to its upper boundary.
    pub fn from_family(family: Family) -> Self {
        AeroData {
            family: Some(family),
            ..AeroData::default()
        }
    }

    /// Measured peaks alone (Sc, A), Eq. 12 fitted to them.
    pub fn from_peaks(rows: Vec<(f64, f64)>) -> Self {
        AeroData {
            peaks: Some(PeakData { rows, ur: None }),
            ..AeroData::default()
        }
    }
}

/// Why the models of [`AeroData`] could not be built. The command line adds the file names.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelsError {
    /// The identified curves could not be interpolated.
    #[error("the identified curves: {0}")]
    Identified(Error),
    /// The family of curves (family, steady and identified curves together) is not valid,
    /// typically one Ur given twice.
    #[error("{0}")]
    Family(Error),
    /// The data's boundary (with [`FitChoice::None`]) is not a curve.
    #[error("the {points} envelope point(s): {source}")]
    Boundary {
        /// Number of envelope points.
        points: usize,
        /// The reason.
        source: Error,
    },
    /// Eq. 12 could not be fitted.
    #[error("cannot fit Eq. 12 to the {points} envelope point(s): {source}")]
    Fit {
        /// Number of envelope points.
        points: usize,
        /// The reason.
        source: Error,
    },
    /// Van der Pol could not be fitted.
    #[error("cannot fit van der Pol to the envelope points: {0}")]
    VanDerPol(Error),
}

/// The points the measured boundary (`fit = "none"`) passes through: the family's boundary
/// (`points[..from_boundary]`, its curves held below their data as the DF model holds them),
/// every envelope point, and a lower bound only where it lies above the held curves (a knot
/// below them would pull the boundary down to a point of one curve).
fn boundary_model_points(
    points: &[EnvelopePoint],
    from_boundary: usize,
    family: Option<&Family>,
) -> Vec<(f64, f64)> {
    let held_max = |x: f64| {
        family.map_or(f64::NEG_INFINITY, |f| {
            f.curves()
                .iter()
                .filter(|c| x <= c.amplitudes()[c.amplitudes().len() - 1])
                .map(|c| {
                    if x < c.amplitudes()[0] {
                        c.values()[0]
                    } else {
                        crate::aero::AeroDamping::h1(c, x)
                    }
                })
                .fold(f64::NEG_INFINITY, f64::max)
        })
    };
    points
        .iter()
        .enumerate()
        .filter(|&(i, p)| {
            i < from_boundary || p.kind == PointKind::Envelope || p.h1 > held_max(p.amplitude)
        })
        .map(|(_, p)| (p.amplitude, p.h1))
        .collect()
}

/// An envelope point in a report: where it came from in words.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct PointRow {
    /// A.
    pub amplitude: f64,
    /// H1*.
    pub h1: f64,
    /// "family", "steady", "identified" or "peaks".
    pub source: &'static str,
    /// Ur (family, steady, identified) or null.
    pub ur: Option<f64>,
    /// Sc (peaks) or null.
    pub scruton: Option<f64>,
    /// "envelope" (a point of H1*max, which least squares fits) or "lower_bound" (only a
    /// lower bound of it: a one-sided fit keeps above it, least squares ignores it).
    pub kind: &'static str,
}

/// The models a section's data lead to, built once and shared by every question.
#[derive(Debug, Clone)]
pub struct Models {
    /// All envelope points of the data (Eq. 11).
    pub points: Vec<EnvelopePoint>,
    /// The family of curves for the DF model (family, steady and identified curves).
    pub family: Option<Family>,
    /// The envelope model (Eq. 12, or the upper boundary with [`FitChoice::None`]) and its
    /// Eq. 12 fit, if it was fitted.
    pub envelope: Option<(EnvelopeModel, Option<EnvelopeFit>)>,
    /// The van der Pol model and its fit residual, if it was fitted.
    pub vdp: Option<(VanDerPol, Option<f64>)>,
    /// Bootstrap replicates of the fitted envelope, from the replicates of the identified
    /// curves (empty without them).
    pub replicates: Vec<Envelope>,
    /// The number of terms asked for (for reports: "fixed" or "AICc").
    pub terms: Terms,
    /// The curves identified from records, if the data had them (their rows and bands are
    /// [`Models::identified_report`]).
    pub identified: Option<Identified>,
}

impl Models {
    /// Builds the models of `aero` for `section`: an envelope or van der Pol model given
    /// directly wins; else each is fitted to the envelope points of the data (Eq. 11).
    ///
    /// ```
    /// use vivpeak::section::Section;
    /// use vivpeak::study::{AeroData, Models};
    /// let section = Section::new(0.3, 0.075)?;
    /// // Sc and peak A/D of a B/D = 4 rectangle (a few of Marra's points).
    /// let peaks = vec![(5.0, 0.066), (10.0, 0.047), (20.0, 0.030), (30.0, 0.021), (40.0, 0.013)];
    /// let models = Models::build(&AeroData::from_peaks(peaks), &section)?;
    /// let (envelope, fit) = models.envelope.as_ref().unwrap();
    /// assert!(fit.as_ref().unwrap().rms_h1 < 1.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn build(aero: &AeroData, section: &Section) -> Result<Models, ModelsError> {
        let mut curves = Vec::new();
        let mut points = Vec::new();
        if let Some(f) = &aero.family {
            curves.extend(f.curves().iter().cloned());
        }
        let identified = aero.identified.as_ref();
        if let Some(s) = &aero.steady {
            // A steady curve combined into an identified one enters through the latter.
            curves.extend(
                s.family
                    .iter()
                    .flat_map(|f| f.curves())
                    .filter(|c| !identified.is_some_and(|i| i.replaces(c.ur())))
                    .cloned(),
            );
        }
        if let Some(i) = identified {
            curves.extend(i.family_curves().map_err(ModelsError::Identified)?);
        }
        let family = if curves.is_empty() {
            None
        } else {
            let steady_only = aero.family.is_none() && identified.is_none();
            let fam = Family::new(curves).map_err(ModelsError::Family)?;
            let steady_urs: Vec<f64> = aero
                .steady
                .as_ref()
                .and_then(|s| s.family.as_ref())
                .map(|f| f.curves().iter().map(|c| c.ur()).collect())
                .unwrap_or_default();
            // Label each boundary point by the data its maximising curve came from.
            points.extend(
                fit::boundary_points(&fam, steady_only)
                    .into_iter()
                    .map(|mut p| {
                        if let Source::Family { ur } = p.source {
                            if steady_urs.contains(&ur) {
                                p.source = Source::Steady { ur };
                            }
                        }
                        p
                    }),
            );
            Some(fam)
        };
        // The points of the family's boundary (the rest are the data's own points).
        let from_boundary = points.len();
        if let Some(s) = &aero.steady {
            // The paper's use of steady tests: at each Scruton number, the largest amplitude
            // over Ur is a point of H1*max; a lone steady amplitude at its Ur is a point of
            // its own curve only, a lower bound (every other steady amplitude is a knot of
            // its curve, in the boundary already).
            let singles: Vec<f64> = s.singles.iter().map(|r| r.0).collect();
            points.extend(
                fit::steady_points(section, &s.rows)
                    .into_iter()
                    .filter(|p| match p.source {
                        Source::Steady { ur } => {
                            p.kind == PointKind::Envelope || singles.contains(&ur)
                        }
                        _ => false,
                    })
                    .map(|mut p| {
                        if let Source::Steady { ur } = p.source {
                            if singles.contains(&ur) {
                                p.kind = PointKind::LowerBound;
                            }
                        }
                        p
                    }),
            );
        }
        if let Some(p) = &aero.peaks {
            points.extend(fit::peak_points(section, &p.rows));
        }
        let envelope = match (&aero.envelope, aero.fit) {
            // A given envelope wins; the fit's statistics would describe another curve.
            (Some(e), _) => Some((EnvelopeModel::Eq12(e.clone()), None)),
            _ if points.is_empty() => None,
            (None, FitChoice::None) => {
                let pts = boundary_model_points(&points, from_boundary, family.as_ref());
                // A family's boundary is its curves' exact maximum, as the DF model's.
                let model = match &family {
                    Some(f) => EnvelopeModel::boundary_over(&pts, &UpperEnvelope::new(f.clone())),
                    None => EnvelopeModel::boundary(&pts),
                }
                .map_err(|source| ModelsError::Boundary {
                    points: points.len(),
                    source,
                })?;
                Some((model, None))
            }
            (None, FitChoice::Eq12(kind)) => {
                let upper = family.as_ref().map(|f| UpperEnvelope::new(f.clone()));
                let f = fit::fit_envelope_with(&points, aero.terms, kind, upper.as_ref()).map_err(
                    |source| ModelsError::Fit {
                        points: points.len(),
                        source,
                    },
                )?;
                Some((EnvelopeModel::Eq12(f.envelope.clone()), Some(f)))
            }
        };
        let vdp = match &aero.vdp {
            Some(v) => Some((*v, None)),
            None if points.len() >= 2 => {
                let f = fit::fit_van_der_pol(&points).map_err(ModelsError::VanDerPol)?;
                Some((f.model, Some(f.rms_h1)))
            }
            None => None,
        };
        let replicates = match (identified, &envelope) {
            (Some(i), Some((_, Some(_)))) => super::bands::replicate_envelopes(aero, section, i),
            _ => Vec::new(),
        };
        Ok(Models {
            points,
            family,
            envelope,
            vdp,
            replicates,
            terms: aero.terms,
            identified: identified.cloned(),
        })
    }

    /// The envelope model, if any.
    pub fn envelope_model(&self) -> Option<&EnvelopeModel> {
        self.envelope.as_ref().map(|(e, _)| e)
    }

    /// The gaps (x0, x1] of the measured boundary (`fit = "none"`) of a family: consecutive
    /// amplitudes of the boundary where the curves on top at x0 end before x1 (their data
    /// stop there) and the boundary falls to x1, joining them to a lower curve. Inside a gap
    /// the boundary is not the data's: a peak there is the top curve's, above its data
    /// ([`crate::response::Peak::beyond_gap`]). Empty for Eq. 12 and without a family.
    ///
    /// ```
    /// use vivpeak::aero::{Curve, Family};
    /// use vivpeak::section::Section;
    /// use vivpeak::study::{AeroData, FitChoice, Models};
    /// // Ur 8 is measured to A = 0.04 only, Ur 9 (below it) to 0.08.
    /// let high = Curve::new(8.0, vec![0.01, 0.02, 0.03, 0.04], vec![20.0, 17.0, 14.0, 11.0])?;
    /// let low = Curve::new(9.0, vec![0.01, 0.05, 0.08], vec![5.0, 2.0, -1.0])?;
    /// let mut aero = AeroData::from_family(Family::new(vec![high, low])?);
    /// aero.fit = FitChoice::None;
    /// let models = Models::build(&aero, &Section::new(0.3, 0.075)?)?;
    /// assert_eq!(models.boundary_gaps(), vec![(0.04, 0.05)]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn boundary_gaps(&self) -> Vec<(f64, f64)> {
        match (&self.envelope, &self.family) {
            (Some((e, _)), Some(fam)) => e.boundary_gaps(fam),
            _ => Vec::new(),
        }
    }

    /// The ends (last amplitude, last H1*) of the family's curves when the envelope is the
    /// measured boundary of that family alone (`fit = "none"`, no measured peaks among its
    /// points); empty otherwise. A curve still above the damping level where its data end
    /// has a steady state above them, not known: the boundary's peak there is not known
    /// either, as the DF model's maximum over Ur is not ([`crate::response::Peak::beyond_ends`]).
    pub fn curve_ends(&self) -> Vec<(f64, f64)> {
        let boundary = matches!(&self.envelope, Some((e, _)) if e.eq12().is_none());
        let peaks = self
            .points
            .iter()
            .any(|p| matches!(p.source, Source::Peak { .. }));
        match &self.family {
            Some(fam) if boundary && !peaks => fam
                .curves()
                .iter()
                .map(|c| {
                    let (a, h) = (c.amplitudes(), c.values());
                    (a[a.len() - 1], h[h.len() - 1])
                })
                .collect(),
            _ => Vec::new(),
        }
    }

    /// The van der Pol model, if any.
    pub fn vdp_model(&self) -> Option<VanDerPol> {
        self.vdp.as_ref().map(|v| v.0)
    }

    /// The envelope points, each named by its source.
    pub fn point_rows(&self) -> Vec<PointRow> {
        self.points
            .iter()
            .map(|p| {
                let identified = |ur: f64| self.identified.as_ref().is_some_and(|i| i.has(ur));
                let (source, ur, scruton) = match p.source {
                    Source::Family { ur } | Source::Steady { ur } if identified(ur) => {
                        ("identified", Some(ur), None)
                    }
                    Source::Family { ur } => ("family", Some(ur), None),
                    Source::Steady { ur } => ("steady", Some(ur), None),
                    Source::Peak { scruton } => ("peaks", None, Some(scruton)),
                };
                PointRow {
                    amplitude: p.amplitude,
                    h1: p.h1,
                    source,
                    ur,
                    scruton,
                    kind: p.kind.name(),
                }
            })
            .collect()
    }
}
