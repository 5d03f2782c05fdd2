//! `vivpeak run`: the sectional job. Builds the envelope (given, or fitted to the case's
//! data with Eq. 12), the van der Pol model beside it, and the peak amplitudes at every
//! requested Scruton number, with the DF model when the case has a family.
//!
//! The [`Report`] is the JSON contract: add fields freely, never rename them.

use crate::case::Case;
use crate::case::FitChoice;
use crate::diag::InputError;
use serde::Serialize;
use vivpeak::aero::{AeroDamping, Envelope, EnvelopeModel, Family, UpperEnvelope, VanDerPol};
use vivpeak::fit::{self, EnvelopePoint, Source, Terms};
use vivpeak::response::rigid::States;
use vivpeak::response::rigid::{describing_function, family_solvers};
use vivpeak::response::{Peak, SteadySolver, SteadyState, Tail};

/// One Eq. 12 term in the JSON.
#[derive(Debug, Clone, Serialize)]
pub struct TermJson {
    /// P_i.
    pub p: f64,
    /// c_i.
    pub c: f64,
}

/// The envelope used, and how well it fits the data (`"envelope"`).
#[derive(Debug, Clone, Serialize)]
pub struct EnvelopeJson {
    /// P0 (null with `fit = "none"`: no Eq. 12).
    pub p0: Option<f64>,
    /// The exponential terms (empty with `fit = "none"`).
    pub terms: Vec<TermJson>,
    /// How the envelope was made: "least-squares", "one-sided", "none" (the data's upper
    /// boundary itself), or "case" (given in `[aero.envelope]`).
    pub fit: &'static str,
    /// Standard errors of the fitted parameters and the fit's conditioning (null unless
    /// fitted).
    pub uncertainty: Option<UncertaintyJson>,
    /// RMS residual in H1* at the envelope points (null when the envelope was given).
    pub rmse: Option<f64>,
    /// Amplitude range [min, max] of the data (null when given without data).
    pub amplitude_range: Option<[f64; 2]>,
    /// "fit" or "case".
    pub origin: &'static str,
    /// H1*max(0) = P0 + ΣP_i: no VIV above this damping level (with `fit = "none"`, H1*max
    /// at the data's smallest amplitude, where it is held).
    pub h1_at_zero: f64,
    /// RMS error of the amplitudes the fit predicts at the data's damping levels.
    pub rms_amplitude: Option<f64>,
    /// Largest relative error of a predicted amplitude.
    pub max_relative_amplitude: Option<f64>,
    /// How the number of terms was chosen: "fixed" or "AICc".
    pub criterion: Option<&'static str>,
    /// AICc of each number of terms tried.
    pub aicc: Vec<AiccJson>,
    /// Where the fit passes furthest below a data point, if it does.
    pub undershoot: Option<UndershootJson>,
}

/// Standard errors of the Eq. 12 parameters (`envelope.uncertainty`).
#[derive(Debug, Clone, Serialize)]
pub struct UncertaintyJson {
    /// Standard error of P0 (null without spare points).
    pub p0: Option<f64>,
    /// Standard errors `{p, c}` of each term, in the order of `terms`.
    pub terms: Vec<TermErrorJson>,
    /// Condition number of the fit's Jacobian with unit-norm columns.
    pub condition: f64,
    /// Some P_i or c_i is not determined by the data (standard error above its size, or
    /// condition number above 1e8).
    pub ill_determined: bool,
}

/// Standard errors of one term.
#[derive(Debug, Clone, Serialize)]
pub struct TermErrorJson {
    /// Of P_i.
    pub p: Option<f64>,
    /// Of c_i.
    pub c: Option<f64>,
}

/// AICc of one candidate number of terms.
#[derive(Debug, Clone, Serialize)]
pub struct AiccJson {
    /// Number of exponential terms.
    pub n: usize,
    /// Corrected Akaike information criterion (smaller is better).
    pub value: f64,
}

/// The largest undershoot of the fit below its data.
#[derive(Debug, Clone, Serialize)]
pub struct UndershootJson {
    /// Amplitude of the data point.
    pub amplitude: f64,
    /// H1*data − H1*fit there (> 0).
    pub h1: f64,
}

/// The van der Pol model used (`"vdp"`).
#[derive(Debug, Clone, Serialize)]
pub struct VdpJson {
    /// h0 = H1*(0).
    pub h0: f64,
    /// ε.
    pub epsilon: f64,
    /// RMS residual in H1* at the envelope points (null when given).
    pub rmse: Option<f64>,
    /// "fit" or "case".
    pub origin: &'static str,
}

/// A steady state in the JSON.
#[derive(Debug, Clone, Serialize)]
pub struct StateJson {
    /// A = y/D.
    pub amplitude: f64,
    /// Stable limit cycle, or unstable threshold.
    pub stable: bool,
}

/// The steady states of one Ur curve at one Sc (a point of the lock-in curve).
#[derive(Debug, Clone, Serialize)]
pub struct LockInJson {
    /// Reduced speed.
    pub ur: f64,
    /// Its steady states.
    #[serde(serialize_with = "serialize_states")]
    pub states: States,
    /// Its peak (null when unbounded).
    pub peak: Option<f64>,
    /// "settles", "above_range" or "unbounded".
    pub tail: &'static str,
}

/// One Scruton number of `[sectional]` (`"sectional"` rows).
#[derive(Debug, Clone, Serialize)]
pub struct SectionalJson {
    /// Sc.
    pub scruton: f64,
    /// The damping level Sc·B/(2πD) (Eq. 11).
    pub level: f64,
    /// Envelope model peak A (Eq. 12); null without an envelope or when unbounded.
    pub amax: Option<f64>,
    /// Lower end of the 90 % bootstrap band on `amax` (null without bands).
    pub amax_low: Option<f64>,
    /// Upper end of the 90 % bootstrap band on `amax` (null without bands).
    pub amax_high: Option<f64>,
    /// DF model peak over Ur; null without a family.
    pub amax_df: Option<f64>,
    /// Ur of the DF peak.
    pub ur_peak: Option<f64>,
    /// Van der Pol peak; null without a model.
    pub amax_vdp: Option<f64>,
    /// The envelope answer lies outside the amplitude range of its data.
    pub extrapolated: bool,
    /// Every steady state of the envelope model.
    #[serde(serialize_with = "serialize_states")]
    pub steady: States,
    /// What the envelope does above its largest root: "settles", "above_range", "unbounded".
    pub tail: &'static str,
    /// The DF model's steady states at every Ur (null without a family).
    pub lock_in: Option<Vec<LockInJson>>,
}

/// A measured peak against the models (`"comparison"` rows).
#[derive(Debug, Clone, Serialize)]
pub struct ComparisonJson {
    /// Sc of the test.
    pub scruton: f64,
    /// Measured peak A.
    pub measured: f64,
    /// Ur at which it was measured, if the data say.
    pub ur: Option<f64>,
    /// Envelope model.
    pub amax: Option<f64>,
    /// (model − measured)/measured.
    pub error: Option<f64>,
    /// Van der Pol.
    pub amax_vdp: Option<f64>,
    /// (vdP − measured)/measured.
    pub error_vdp: Option<f64>,
}

/// A point the envelope was fitted to (`"points"`).
#[derive(Debug, Clone, Serialize)]
pub struct PointJson {
    /// A.
    pub amplitude: f64,
    /// H1*.
    pub h1: f64,
    /// "family", "steady", "identified" or "peaks".
    pub source: &'static str,
    /// Ur (family, steady) or null.
    pub ur: Option<f64>,
    /// Sc (peaks) or null.
    pub scruton: Option<f64>,
}

/// Everything `vivpeak run` computes.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The case file.
    pub case: String,
    /// Section width and depth, m.
    pub section: [f64; 2],
    /// The envelope (null when the case has none).
    pub envelope: Option<EnvelopeJson>,
    /// The van der Pol model (null when the case has none).
    pub vdp: Option<VdpJson>,
    /// The envelope points from the data.
    pub points: Vec<PointJson>,
    /// Peak amplitudes at the requested Scruton numbers (null without `[sectional]`).
    pub sectional: Option<crate::sweep::Sectional>,
    /// Measured peaks against the models (null without peak data).
    pub comparison: Option<Vec<ComparisonJson>>,
    /// Each mode of a flexible deck at each damping ratio (null without `[bridge]`).
    pub modes: Option<Vec<crate::bridge::ModeJson>>,
    /// H1* identified from `[[aero.signal]]` records (null without them).
    pub identified: Option<Vec<crate::signal::IdentifiedJson>>,
    /// The records behind `identified` (null without them).
    pub records: Option<Vec<crate::signal::RecordJson>>,
    /// The 90 % bootstrap band on the fitted envelope (null without bands).
    pub envelope_band: Option<Vec<crate::signal::BandJson>>,
    /// Warnings for the user.
    pub warnings: Vec<String>,
}

/// The models a case leads to, built once and shared by the jobs (sectional, bridge, report).
pub struct Models {
    /// All envelope points of the data.
    pub points: Vec<EnvelopePoint>,
    /// The family of curves for the DF model (family and steady data together).
    pub family: Option<Family>,
    /// The envelope model (Eq. 12, or the upper boundary with `fit = "none"`) and its
    /// Eq. 12 fit, if any.
    pub envelope: Option<(EnvelopeModel, Option<fit::EnvelopeFit>)>,
    /// The van der Pol model and its fit residual, if any.
    pub vdp: Option<(VanDerPol, Option<f64>)>,
    /// Bootstrap replicates of the fitted envelope, from the replicates of the identified
    /// curves (empty without `[[aero.signal]]` bands).
    pub replicates: Vec<Envelope>,
}

impl Models {
    /// Builds the models of `case`: the envelope and van der Pol given in the case win; else
    /// they are fitted to the envelope points of its data.
    pub fn build(case: &Case) -> Result<Models, InputError> {
        let aero = &case.aero;
        let mut curves = Vec::new();
        let mut points = Vec::new();
        if let Some(f) = &aero.family {
            curves.extend(f.curves().iter().cloned());
        }
        if let Some(s) = &aero.steady {
            // A steady curve combined into an identified one enters through the latter.
            curves.extend(
                s.family
                    .iter()
                    .flat_map(|f| f.curves())
                    .filter(|c| !aero.signal.as_ref().is_some_and(|i| i.replaces(c.ur())))
                    .cloned(),
            );
        }
        if let Some(i) = &aero.signal {
            curves.extend(i.family_curves().map_err(|e| {
                InputError(format!("{}: [[aero.signal]]: {e}", case.path.display()))
            })?);
        }
        let family = if curves.is_empty() {
            None
        } else {
            let steady_only = aero.family.is_none() && aero.signal.is_none();
            let fam = Family::new(curves).map_err(|e| {
                InputError(format!(
                    "{}: [aero] family and steady data: {e}; give each Ur in one file only",
                    case.path.display()
                ))
            })?;
            let steady_urs: Vec<f64> = aero
                .steady
                .as_ref()
                .and_then(|s| s.family.as_ref())
                .map(|f| f.curves().iter().map(|c| c.ur()).collect())
                .unwrap_or_default();
            // Label each boundary point by the file its maximising curve came from.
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
        if let Some(s) = &aero.steady {
            // A lone steady amplitude at its Ur is no curve, but still a point below the
            // envelope (Eq. 11).
            points.extend(s.singles.iter().map(|&(ur, sc, a)| EnvelopePoint {
                amplitude: a,
                h1: case.section.damping_level(sc),
                source: Source::Steady { ur },
            }));
        }
        if let Some(p) = &aero.peaks {
            points.extend(fit::peak_points(&case.section, &p.rows));
        }
        let sources = data_sources(case);
        let envelope = match (&aero.envelope, aero.fit) {
            // A given envelope wins; the fit's statistics would describe another curve.
            (Some(e), _) => Some((EnvelopeModel::Eq12(e.clone()), None)),
            _ if points.is_empty() => None,
            (None, FitChoice::None) => {
                let pts: Vec<(f64, f64)> = points.iter().map(|p| (p.amplitude, p.h1)).collect();
                let model = EnvelopeModel::boundary(&pts).map_err(|e| {
                    InputError(format!(
                        "{}: [aero] fit = \"none\": the {} envelope point(s) of {sources}: {e}",
                        case.path.display(),
                        points.len()
                    ))
                })?;
                Some((model, None))
            }
            (None, FitChoice::Eq12(kind)) => {
                let upper = family.as_ref().map(|f| UpperEnvelope::new(f.clone()));
                let f = fit::fit_envelope_with(&points, aero.terms, kind, upper.as_ref())
                    .map_err(|e| {
                        InputError(format!(
                            "{}: [aero]: cannot fit Eq. 12 to the {} envelope point(s) of {sources}: {e}",
                            case.path.display(),
                            points.len()
                        ))
                    })?;
                Some((EnvelopeModel::Eq12(f.envelope.clone()), Some(f)))
            }
        };
        let vdp = match &aero.vdp {
            Some(v) => Some((*v, None)),
            None if points.len() >= 2 => {
                let f = fit::fit_van_der_pol(&points).map_err(|e| {
                    InputError(format!(
                        "{}: [aero]: cannot fit van der Pol to the envelope points of {sources}: {e}",
                        case.path.display()
                    ))
                })?;
                Some((f.model, Some(f.rms_h1)))
            }
            None => None,
        };
        let replicates = match (&aero.signal, &envelope) {
            (Some(i), Some((_, Some(_)))) => crate::signal::replicate_envelopes(case, i),
            _ => Vec::new(),
        };
        Ok(Models {
            points,
            family,
            envelope,
            vdp,
            replicates,
        })
    }
}

fn tail_name(t: Tail) -> &'static str {
    match t {
        Tail::Settles => "settles",
        Tail::AboveRange { .. } => "above_range",
        Tail::Unbounded => "unbounded",
    }
}

/// Steady states as JSON objects `{"amplitude", "stable"}`, straight from the solver's vector
/// (no copy per row: a 10^5-value sweep would otherwise spend its time in the allocator).
fn serialize_states<S: serde::Serializer>(states: &[SteadyState], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(states.iter().map(|x| StateJson {
        amplitude: x.amplitude,
        stable: x.stable,
    }))
}

fn finite_peak(p: &Peak) -> Option<f64> {
    p.amplitude.is_finite().then_some(p.amplitude)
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
    if a.signal.is_some() {
        names.push("[[aero.signal]]".into());
    }
    if names.is_empty() {
        "the case".into()
    } else {
        names.join(", ")
    }
}

/// Runs the sectional job of `case`.
pub fn run(case: &Case) -> Result<Report, InputError> {
    let models = Models::build(case)?;
    run_with(case, &models)
}

/// Runs the sectional job of `case` with models already built (the report reuses them).
pub fn run_with(case: &Case, models: &Models) -> Result<Report, InputError> {
    let mut warnings = case.warnings.clone();
    let section = &case.section;
    let envelope_json = models.envelope.as_ref().map(|(e, f)| {
        envelope_json(
            e,
            f.as_ref(),
            &models.points,
            case.aero.terms,
            &mut warnings,
        )
    });
    let vdp_json = models.vdp.as_ref().map(|(v, rms)| VdpJson {
        h0: v.h0,
        epsilon: v.epsilon,
        rmse: *rms,
        origin: if rms.is_some() { "fit" } else { "case" },
    });
    if let Some((v, _)) = &models.vdp {
        if v.h0 > 0.0 && v.epsilon <= 0.0 {
            warnings.push(format!(
                "the van der Pol model has ε = {:.4} ≤ 0: it has no limit cycle below its damping level h0 = {:.4}",
                v.epsilon, v.h0
            ));
        }
    }
    // The sectional solvers only where a sectional job or a comparison needs them (a
    // bridge-only case builds its own rigid solvers alongside its tables).
    let env_solver = models
        .envelope
        .as_ref()
        .filter(|_| case.scruton.is_some() || case.aero.peaks.is_some())
        .map(|(e, _)| SteadySolver::new(e))
        .transpose()
        .map_err(|e| crate::diag::internal(&case.path, e))?;
    let df_solvers = models
        .family
        .as_ref()
        .filter(|_| case.scruton.is_some())
        .map(family_solvers)
        .transpose()
        .map_err(|e| crate::diag::internal(&case.path, e))?;
    let vdp = models.vdp.as_ref().map(|v| v.0);

    let sectional = case.scruton.as_ref().map(|list| -> Result<_, InputError> {
        let job = SweepJob {
            section,
            env: env_solver.as_ref(),
            df: df_solvers.as_deref(),
            vdp,
        };
        let (mut rows, extrapolated, unbounded) = job.run_parallel(list);
        crate::signal::peak_bands(&models.replicates, &mut rows)
            .map_err(|e| crate::diag::internal(&case.path, e))?;
        if extrapolated > 0 {
            let range = models
                .envelope
                .as_ref()
                .and_then(|(e, _)| e.data_range())
                .map(|(lo, hi)| format!(" [{lo:.5}, {hi:.5}]"))
                .unwrap_or_default();
            warnings.push(format!(
                "{extrapolated} of {} Scruton numbers give a peak outside the amplitude range of the data{range}: those are extrapolations of Eq. 12",
                rows.len()
            ));
        }
        if unbounded > 0 {
            warnings.push(format!(
                "{unbounded} Scruton numbers lie below the envelope's limit P0·2πD/B: the envelope predicts unbounded growth there"
            ));
        }
        Ok(rows)
    })
    .transpose()?;

    let comparison = case.aero.peaks.as_ref().map(|p| {
        p.rows
            .iter()
            .enumerate()
            .map(|(i, &(sc, measured))| {
                let level = section.damping_level(sc);
                let amax = env_solver
                    .as_ref()
                    .and_then(|s| finite_peak(&s.peak(level)));
                let amax_vdp = vdp.and_then(|v| vdp_amplitude(&v, level));
                ComparisonJson {
                    scruton: sc,
                    measured,
                    ur: p.ur.as_ref().map(|u| u[i]),
                    amax,
                    error: amax.map(|a| (a - measured) / measured),
                    amax_vdp,
                    error_vdp: amax_vdp.map(|a| (a - measured) / measured),
                }
            })
            .collect()
    });

    let points = models
        .points
        .iter()
        .map(|p| {
            let (source, ur, scruton) = match p.source {
                Source::Family { ur } | Source::Steady { ur }
                    if case.aero.signal.as_ref().is_some_and(|i| i.has(ur)) =>
                {
                    ("identified", Some(ur), None)
                }
                Source::Family { ur } => ("family", Some(ur), None),
                Source::Steady { ur } => ("steady", Some(ur), None),
                Source::Peak { scruton } => ("peaks", None, Some(scruton)),
            };
            PointJson {
                amplitude: p.amplitude,
                h1: p.h1,
                source,
                ur,
                scruton,
            }
        })
        .collect();

    let modes = crate::bridge::run_bridge(case, models, &mut warnings)?;
    let (identified, records, envelope_band) = match &case.aero.signal {
        Some(i) => {
            warnings.extend(i.warnings.iter().cloned());
            let (a, b, c) = crate::signal::report(i, models);
            (Some(a), Some(b), c)
        }
        None => (None, None, None),
    };

    Ok(Report {
        modes,
        case: case.path.display().to_string(),
        section: [section.width, section.depth],
        envelope: envelope_json,
        vdp: vdp_json,
        points,
        sectional,
        comparison,
        identified,
        records,
        envelope_band,
        warnings,
    })
}

/// The sectional sweep: the models and the section, shared read-only by its threads.
struct SweepJob<'a> {
    section: &'a vivpeak::section::Section,
    env: Option<&'a SteadySolver<&'a EnvelopeModel>>,
    df: Option<&'a [SteadySolver<vivpeak::aero::Curve>]>,
    vdp: Option<VanDerPol>,
}

/// Scruton numbers per thread below which a sweep stays on one thread (waking a worker of
/// the pool and collecting its rows cost tens of µs; 20 000 envelope solves take ≈ 2 ms).
const PER_THREAD: usize = 20_000;

impl SweepJob<'_> {
    /// The rows of `list` and how many were extrapolated or unbounded, in order, split
    /// over the machine's cores in contiguous chunks when the sweep is long (each chunk
    /// with its own cursor, so the answers do not depend on the split).
    fn run_parallel(&self, list: &[f64]) -> (crate::sweep::Sectional, usize, usize) {
        let threads = crate::pool::threads().min(list.len() / PER_THREAD).max(1);
        if threads == 1 {
            return self.run_chunk(list);
        }
        let chunks: Vec<&[f64]> = list.chunks(list.len().div_ceil(threads)).collect();
        let parts = crate::pool::parallel(chunks.len(), threads, |i| self.run_chunk(chunks[i]));
        let mut out = (crate::sweep::Sectional::default(), 0, 0);
        for (rows, e, u) in parts {
            out.0.append(rows);
            out.1 += e;
            out.2 += u;
        }
        out
    }

    /// The rows of `list` on this thread.
    fn run_chunk(&self, list: &[f64]) -> (crate::sweep::Sectional, usize, usize) {
        let mut extrapolated = 0usize;
        let mut unbounded = 0usize;
        let mut cursor = self.env.map(|s| s.cursor());
        let mut rows = crate::sweep::Sectional::with_capacity(list.len());
        for &sc in list {
            let level = self.section.damping_level(sc);
            let (states, peak) = match (self.env, cursor.as_mut()) {
                (Some(s), Some(c)) => {
                    let (st, p) = s.solve_near(level, c);
                    (Some(st), Some(p))
                }
                _ => (None, None),
            };
            let amax = peak.as_ref().and_then(finite_peak);
            let row_extrapolated = peak.is_some_and(|p| p.extrapolated);
            if row_extrapolated {
                extrapolated += 1;
            }
            if peak.is_some_and(|p| p.tail == Tail::Unbounded) {
                unbounded += 1;
            }
            let amax_vdp = self.vdp.and_then(|v| vdp_amplitude(&v, level));
            let tail = peak.map_or("settles", |p| tail_name(p.tail));
            let Some(df) = self.df.map(|s| describing_function(s, level)) else {
                rows.push_parts(crate::sweep::RowParts {
                    scruton: sc,
                    level,
                    amax,
                    amax_vdp,
                    extrapolated: row_extrapolated,
                    tail,
                    steady: states.as_ref().map_or(&[], |s| &s.states),
                });
                continue;
            };
            rows.push(SectionalJson {
                scruton: sc,
                level,
                amax,
                amax_low: None,
                amax_high: None,
                amax_df: finite_peak(&df.peak),
                ur_peak: df.ur_peak,
                amax_vdp,
                extrapolated: row_extrapolated,
                steady: states.map(|s| s.states).unwrap_or_default(),
                tail,
                lock_in: Some(
                    df.lock_in
                        .into_iter()
                        .map(|l| LockInJson {
                            ur: l.ur,
                            states: l.states.states,
                            peak: finite_peak(&l.peak),
                            tail: tail_name(l.peak.tail),
                        })
                        .collect(),
                ),
            });
        }
        (rows, extrapolated, unbounded)
    }
}

/// The van der Pol peak at `level`: 0 without VIV, `None` (JSON null) for unbounded growth.
fn vdp_amplitude(v: &VanDerPol, level: f64) -> Option<f64> {
    v.rigid_amplitude(level)
}

fn envelope_json(
    model: &EnvelopeModel,
    f: Option<&fit::EnvelopeFit>,
    points: &[EnvelopePoint],
    terms: Terms,
    warnings: &mut Vec<String>,
) -> EnvelopeJson {
    let Some(e) = model.eq12() else {
        return EnvelopeJson {
            p0: None,
            terms: Vec::new(),
            fit: "none",
            uncertainty: None,
            rmse: Some(0.0),
            amplitude_range: model.data_range().map(|(lo, hi)| [lo, hi]),
            origin: "fit",
            h1_at_zero: model.at_zero(),
            rms_amplitude: None,
            max_relative_amplitude: None,
            criterion: None,
            aicc: Vec::new(),
            undershoot: None,
        };
    };
    if let Some(u) = f.map(|f| &f.uncertainty).filter(|u| u.ill_determined) {
        warnings.push(format!(
            "the Eq. 12 parameters are ill-determined by the data (condition number {:.3e}; a standard error exceeds its parameter): the curve is fixed by the data within their amplitude range, its P's and c's one by one are not (compare a fit with fewer terms, or fit = \"none\")",
            u.condition
        ));
    }
    if let Some(f) = f {
        if let Some((a, dh)) = f.undershoot {
            // In amplitude terms: how much lower than the data the fit predicts (the number a
            // designer feels), at the worst point.
            let (below, worst) = f
                .predicted
                .iter()
                .zip(points)
                .filter(|(p, q)| **p < q.amplitude)
                .fold((0usize, 0.0f64), |(n, w), (p, q)| {
                    (n + 1, w.max((q.amplitude - p) / q.amplitude))
                });
            warnings.push(format!(
                "the Eq. 12 fit passes below {below} of its {} points (at most ΔH1* = {dh:.4}, at A = {a:.5}); its predicted amplitude is up to {:.1} % below the data there, so the envelope model is not conservative at those points",
                points.len(),
                100.0 * worst
            ));
        }
    }
    // Eq. 12 describes an envelope that falls with amplitude; a fitted extremum inside the
    // data's range says the data (or the number of terms) do not suit it.
    if let Some((lo, hi)) = e.data_range() {
        let interior: Vec<f64> = e
            .monotone_breaks()
            .into_iter()
            .filter(|&a| a > 0.0 && a < hi && a > 0.5 * lo)
            .collect();
        if let Some(a) = interior.first() {
            warnings.push(format!(
                "the Eq. 12 envelope is not monotone over the data: it turns at A = {a:.5}; check the data or the number of terms"
            ));
        }
        if e.h1(0.0) < e.h1(lo) {
            warnings.push(format!(
                "the Eq. 12 envelope falls below its value at the smallest data amplitude ({lo:.5}) as A → 0 (H1*max(0) = {:.4}): predictions below the data are unreliable",
                e.h1(0.0)
            ));
        }
    }
    EnvelopeJson {
        p0: Some(e.p0()),
        fit: f.map_or("case", |f| f.fit.name()),
        uncertainty: f.map(|f| UncertaintyJson {
            p0: f.uncertainty.p0,
            terms: f
                .uncertainty
                .terms
                .iter()
                .map(|&(p, c)| TermErrorJson { p, c })
                .collect(),
            condition: f.uncertainty.condition,
            ill_determined: f.uncertainty.ill_determined,
        }),
        terms: e
            .terms()
            .iter()
            .map(|t| TermJson { p: t.p, c: t.c })
            .collect(),
        rmse: f.map(|f| f.rms_h1),
        amplitude_range: e.data_range().map(|(lo, hi)| [lo, hi]),
        origin: if f.is_some() { "fit" } else { "case" },
        h1_at_zero: e.at_zero(),
        rms_amplitude: f.map(|f| f.rms_amplitude),
        max_relative_amplitude: f.map(|f| f.max_relative_amplitude),
        criterion: f.map(|_| {
            if terms == Terms::Auto {
                "AICc"
            } else {
                "fixed"
            }
        }),
        aicc: f
            .map(|f| {
                f.criterion
                    .iter()
                    .map(|&(n, value)| AiccJson { n, value })
                    .collect()
            })
            .unwrap_or_default(),
        undershoot: f
            .and_then(|f| f.undershoot)
            .map(|(amplitude, h1)| UndershootJson { amplitude, h1 }),
    }
}
