//! `vivpeak run`: a case's whole study through [`vivpeak::study`]: the models (the envelope
//! given, or fitted to the case's data with Eq. 12, van der Pol beside it, the DF family),
//! the peaks at every requested Scruton number, measured peaks against the models, and the
//! bridge's modes. This module only maps the library's errors to messages that name the
//! case's keys and files.
//!
//! The [`Report`] is the JSON contract: add fields freely, never rename them.

use crate::case::Case;
use crate::diag::InputError;
use serde::ser::{SerializeSeq, Serializer};
use serde::Serialize;
use std::cell::OnceCell;
use std::rc::Rc;
pub use vivpeak::study::Models;
use vivpeak::study::{
    sectional, verdict, BandRow, Comparison, Counts, EnvelopeSummary, IdentifiedRow, ModeRow,
    ModelsError, PointRow, RecordRow, SectionalRow, SectionalVerdict, Sweeper, VdpSummary, Verdict,
};

/// Rows of a sweep computed at a time when it is streamed (about 3 MB of rows: a
/// 10^7-value sweep is written in bounded memory, and a 10^5-value one does not spend its
/// time faulting in 20 MB of fresh pages).
pub const SWEEP_CHUNK: usize = 16_384;

/// Rows per piece of [`SectionalRows::map_chunks`] (200 kB of rows: they stay in the
/// second-level cache between being computed and being read; 16 384 at a time cost a
/// quarter more CPU for the same instructions).
const MAP_CHUNK: usize = 1_024;

/// The `[sectional]` rows of a report, computed when they are read: streamed chunk by chunk
/// to a writer ([`SectionalRows::for_each_chunk`], and its `Serialize`), or kept whole for
/// the figures ([`SectionalRows::rows`]).
#[derive(Clone)]
pub struct SectionalRows<'a>(Rc<SweepState<'a>>);

struct SweepState<'a> {
    sweeper: Sweeper<'a>,
    scruton: &'a [f64],
    counts: OnceCell<Counts>,
    rows: OnceCell<Vec<SectionalRow>>,
}

impl std::fmt::Debug for SectionalRows<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "SectionalRows({} Scruton numbers)", self.len())
    }
}

impl<'a> SectionalRows<'a> {
    fn new(sweeper: Sweeper<'a>, scruton: &'a [f64]) -> Self {
        SectionalRows(Rc::new(SweepState {
            sweeper,
            scruton,
            counts: OnceCell::new(),
            rows: OnceCell::new(),
        }))
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.0.scruton.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.scruton.is_empty()
    }

    /// The Scruton numbers of the rows.
    pub fn scruton(&self) -> &'a [f64] {
        self.0.scruton
    }

    /// Calls `f` with consecutive chunks of the rows, in order, and returns their counts.
    pub fn for_each_chunk<E>(
        &self,
        mut f: impl FnMut(&[SectionalRow]) -> Result<(), E>,
    ) -> Result<Counts, E> {
        let st = &self.0;
        let mut counts = Counts::default();
        if let Some(rows) = st.rows.get() {
            counts.add(rows);
            f(rows)?;
        } else {
            let mut buf = Vec::new();
            for chunk in st.scruton.chunks(SWEEP_CHUNK) {
                st.sweeper.rows_into(chunk, &mut buf);
                counts.add(&buf);
                f(&buf)?;
            }
        }
        let _ = st.counts.set(counts);
        Ok(counts)
    }

    /// `map` of every run of consecutive rows (with the index of its first row), in order,
    /// the runs computed and mapped side by side on the pool's threads in cache-sized
    /// pieces: for a reader that looks at every row but keeps few (the text tables).
    pub fn map_chunks<T: Send>(&self, map: impl Fn(usize, &[SectionalRow]) -> T + Sync) -> Vec<T> {
        let mut counts = Counts::default();
        let out = map_runs(&self.0.sweeper, self.0.scruton, 0, &map)
            .into_iter()
            .map(|(t, c)| {
                counts.merge(c);
                t
            })
            .collect();
        let _ = self.0.counts.set(counts);
        out
    }

    /// [`Self::map_chunks`] a wave of [`SWEEP_CHUNK`] rows at a time, each wave's results
    /// handed to `sink` in order while the pool maps the next wave (for a reader that does
    /// real work with every row and must see them in order, as the JSON writer).
    pub fn map_waves<T: Send, E>(
        &self,
        map: impl Fn(usize, &[SectionalRow]) -> T + Sync,
        mut sink: impl FnMut(Vec<T>) -> Result<(), E>,
    ) -> Result<Counts, E> {
        let sweeper = &self.0.sweeper;
        let wave = |k: usize, c: &[f64]| map_runs(sweeper, c, k * SWEEP_CHUNK, &map);
        let mut counts = Counts::default();
        let mut waves = self.0.scruton.chunks(SWEEP_CHUNK).enumerate();
        let mut cur = waves.next().map(|(k, c)| wave(k, c));
        while let Some(done) = cur.take() {
            let ahead = waves.next();
            let mut next = None;
            let mut result = Ok(());
            rayon::in_place_scope(|s| {
                if let Some((k, c)) = ahead {
                    let next = &mut next;
                    s.spawn(move |_| *next = Some(wave(k, c)));
                }
                let items = done
                    .into_iter()
                    .map(|(t, n)| {
                        counts.merge(n);
                        t
                    })
                    .collect();
                result = sink(items);
            });
            result?;
            cur = next;
        }
        let _ = self.0.counts.set(counts);
        Ok(counts)
    }

    /// At most `max` rows evenly spread over the sweep, the first and the last included,
    /// with the index of each: all of them when there are no more (and then the kept rows if
    /// computed). For figures and tables, whose memory must not grow with a 10^7-value
    /// sweep: only these rows are computed.
    pub fn thinned(&self, max: usize) -> Vec<(usize, SectionalRow)> {
        let n = self.len();
        if n <= max.max(2) {
            return match self.0.rows.get() {
                Some(rows) => rows.iter().cloned().enumerate().collect(),
                None => self
                    .0
                    .sweeper
                    .rows(self.0.scruton)
                    .into_iter()
                    .enumerate()
                    .collect(),
            };
        }
        let max = max.max(2);
        let mut index: Vec<usize> = (0..max).map(|k| k * (n - 1) / (max - 1)).collect();
        index.dedup();
        let sc: Vec<f64> = index.iter().map(|&i| self.0.scruton[i]).collect();
        index.into_iter().zip(self.0.sweeper.rows(&sc)).collect()
    }

    /// Every row, computed once and kept.
    pub fn rows(&self) -> &[SectionalRow] {
        let st = &self.0;
        st.rows.get_or_init(|| {
            let rows = st.sweeper.rows(st.scruton);
            let _ = st.counts.set(Counts::of(&rows));
            rows
        })
    }

    /// How many rows are extrapolated or unbounded (computing them if nothing has yet).
    pub fn counts(&self) -> Counts {
        match self.0.counts.get() {
            Some(c) => *c,
            None => match self.for_each_chunk(|_| Ok::<(), std::convert::Infallible>(())) {
                Ok(c) => c,
                Err(e) => match e {},
            },
        }
    }

    /// The warnings of the sweep (extrapolations, unbounded growth).
    pub fn warnings(&self) -> Vec<String> {
        self.0.sweeper.warnings(&self.counts())
    }
}

/// `map` of the runs of [`MAP_CHUNK`] rows of `scruton` (the part of the sweep from row
/// `first` on), with each run's counts, computed side by side on the pool's threads.
fn map_runs<T: Send>(
    sweeper: &Sweeper,
    scruton: &[f64],
    first: usize,
    map: &(impl Fn(usize, &[SectionalRow]) -> T + Sync),
) -> Vec<(T, Counts)> {
    sweeper.map_chunks(scruton, MAP_CHUNK, |i, rows| {
        (map(first + i, rows), Counts::of(rows))
    })
}

impl Serialize for SectionalRows<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut seq = s.serialize_seq(Some(self.len()))?;
        // (The report has read the rows whole for its figures by the time it writes
        // results.json; `vivpeak run --json` has its own writer, `output::json`.)
        self.for_each_chunk(|rows| rows.iter().try_for_each(|r| seq.serialize_element(r)))?;
        seq.end()
    }
}

/// The warnings of a report: those known when it was computed, and the sweep's, which are
/// known once its rows are (they take their place in the list, after the models').
#[derive(Debug, Clone)]
pub struct Warnings<'a> {
    list: Vec<String>,
    sweep: Option<(usize, SectionalRows<'a>)>,
}

impl Warnings<'_> {
    /// Every warning, in order (the sweep's computed if its rows have not been read yet).
    pub fn all(&self) -> Vec<String> {
        let mut all = self.list.clone();
        if let Some((at, rows)) = &self.sweep {
            all.splice(*at..*at, rows.warnings());
        }
        all
    }
}

impl Serialize for Warnings<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.all())
    }
}

/// The verdict of a report ([`Verdict`]): the bridge's part known when it was computed,
/// the sweep's once its rows are (counted as they stream past).
#[derive(Debug, Clone)]
pub struct ReportVerdict<'a> {
    base: Verdict,
    sweep: Option<SectionalRows<'a>>,
}

impl ReportVerdict<'_> {
    /// The verdict without the sweep's part (the modes', the data's reach): known without
    /// computing a row of the sweep.
    pub fn base(&self) -> &Verdict {
        &self.base
    }

    /// The whole verdict (the sweep's rows computed if they have not been read yet).
    pub fn get(&self) -> Verdict {
        match &self.sweep {
            None => self.base.clone(),
            Some(rows) => self
                .base
                .clone()
                .with_sectional(SectionalVerdict::new(&rows.counts(), rows.scruton())),
        }
    }
}

impl Serialize for ReportVerdict<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.get().serialize(s)
    }
}

/// Everything `vivpeak run` computes.
#[derive(Debug, Clone, Serialize)]
pub struct Report<'a> {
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
    pub sectional: Option<SectionalRows<'a>>,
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
    pub warnings: Warnings<'a>,
    /// The verdict: pass or fail, the governing mode and its damping, the rows beyond the
    /// data (after every other key: the sweep's part is known once its rows are written).
    pub verdict: ReportVerdict<'a>,
    /// The study's title, the sources of its data and its assumptions, for the text and
    /// the HTML (not in the JSON).
    #[serde(skip)]
    pub inputs: crate::output::provenance::Inputs,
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
    if a.signals.is_some() {
        names.push("[[aero.signal]]".into());
    }
    if names.is_empty() {
        "the case".into()
    } else {
        names.join(", ")
    }
}

/// Builds the models of `case` ([`Models::build`]), its errors named by the case's keys:
/// first the identification of its `[[aero.signal]]` records, if any (Sec. 4).
pub fn models(case: &Case) -> Result<Models, InputError> {
    let with_records;
    let data = match &case.aero.signals {
        None => &case.aero.data,
        Some(s) => {
            let identified = s.identify(case.aero.data.steady.as_ref(), &case.section)?;
            with_records = vivpeak::study::AeroData {
                identified: Some(identified),
                ..case.aero.data.clone()
            };
            &with_records
        }
    };
    Models::build(data, &case.section).map_err(|e| {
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

/// Runs the study of `case` with its models (see [`models`]). The sectional rows are
/// computed as they are read.
pub fn run_with<'a>(case: &'a Case, models: &'a Models) -> Result<Report<'a>, InputError> {
    let internal = |e| crate::diag::internal(&case.path, e);
    let mut warnings = case.warnings.clone();
    let section = &case.section;
    let envelope = models.envelope_summary(&mut warnings);
    let vdp = models.vdp_summary(&mut warnings);
    let sectional = match &case.scruton {
        Some(list) => Some(SectionalRows::new(
            Sweeper::new(models, section, list.len()).map_err(internal)?,
            list,
        )),
        None => None,
    };
    let sweep_warnings = sectional.clone().map(|s| (warnings.len(), s));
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
    let (identified, records, envelope_band) = match &models.identified {
        Some(i) => {
            warnings.extend(i.warnings.iter().cloned());
            let (a, b, c) = models.identified_report(i);
            (Some(a), Some(b), c)
        }
        None => (None, None, None),
    };
    let amplitude_range = models
        .envelope_model()
        .and_then(vivpeak::aero::AeroDamping::data_range)
        .map(|(lo, hi)| [lo, hi]);
    let verdict = ReportVerdict {
        base: Verdict::new(
            modes.as_deref().unwrap_or_default(),
            None,
            section.depth,
            amplitude_range,
            verdict::scruton_within_data(models, section),
        )
        .with_fit_miss(models.fit_miss()),
        sweep: sectional.clone(),
    };
    let mut report = Report {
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
        warnings: Warnings {
            list: warnings,
            sweep: sweep_warnings,
        },
        verdict,
        inputs: Default::default(),
    };
    report.inputs = crate::output::provenance::inputs(case, &report);
    Ok(report)
}
