//! The sectional questions: peak amplitudes of the section model at many Scruton numbers
//! (Eq. 10a with Eq. 11's damping level), and measured peaks against the models.

use super::Models;
use crate::aero::{AeroDamping, Curve, EnvelopeModel, VanDerPol};
use crate::response::rigid::Cursor;
use crate::response::rigid::{describing_function, family_solvers, States};
use crate::response::{Peak, SteadySolver, Tail};
use crate::section::Section;
use rayon::prelude::*;

/// The steady states of one Ur curve at one Sc: a point of the lock-in curve (DF model).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LockIn {
    /// Reduced speed.
    pub ur: f64,
    /// Its steady states.
    #[cfg_attr(feature = "serde", serde(serialize_with = "super::ser::states"))]
    pub states: States,
    /// Its peak (null when unbounded, and when below the curve's data: `tail`
    /// "below_range", H1* below the level over all of them).
    pub peak: Option<f64>,
    /// "settles", "above_range", "unbounded" or "below_range".
    #[cfg_attr(feature = "serde", serde(serialize_with = "super::ser::tail"))]
    pub tail: Tail,
}

/// The models' peaks at one Scruton number (`"sectional"` rows of the JSON).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SectionalRow {
    /// Sc.
    pub scruton: f64,
    /// The damping level Sc·B/(2πD) (Eq. 11).
    pub level: f64,
    /// Envelope model peak A (Eq. 12); null without an envelope, when unbounded, and when
    /// below the data of a model not known below them (`tail` "below_range").
    pub amax: Option<f64>,
    /// Lower end of the 90 % bootstrap band on `amax` (null without bands).
    pub amax_low: Option<f64>,
    /// Upper end of the 90 % bootstrap band on `amax` (null without bands).
    pub amax_high: Option<f64>,
    /// DF model peak over Ur; null without a family, and when the largest lies above its
    /// curve's data (`df_tail` "above_range": it is not known).
    pub amax_df: Option<f64>,
    /// Ur of the DF peak (null when `amax_df` is).
    pub ur_peak: Option<f64>,
    /// Van der Pol peak; null without a model, 0 without VIV.
    pub amax_vdp: Option<f64>,
    /// The envelope answer lies outside the amplitude range of its data.
    pub extrapolated: bool,
    /// Every steady state of the envelope model.
    #[cfg_attr(feature = "serde", serde(serialize_with = "super::ser::states"))]
    pub steady: States,
    /// What the envelope does above its largest root: "settles", "above_range", "unbounded";
    /// "below_range" when the measured boundary (`fit = "none"`) is below the level over all
    /// its data (any peak lies below their smallest amplitude, not known).
    #[cfg_attr(feature = "serde", serde(serialize_with = "super::ser::tail"))]
    pub tail: Tail,
    /// The DF model's steady states at every Ur (null without a family).
    pub lock_in: Option<Vec<LockIn>>,
    /// The DF peak's tail: "settles", "above_range" when it lies above its curve's data, or
    /// "below_range" when every curve is below the damping level over its data (any peak
    /// lies below them; `amax_df` null); null without a family.
    #[cfg_attr(feature = "serde", serde(serialize_with = "super::ser::opt_tail"))]
    pub df_tail: Option<Tail>,
    /// The DF peak's bracket [lo, hi] when it is known only within one ([`df_bracket`]):
    /// some Ur is below the damping level over all its data, and its data start above the
    /// known maximum `lo`, so a steady state of that Ur below its data, up to its first
    /// amplitude `hi`, may be the largest. Null otherwise.
    pub df_bracket: Option<[f64; 2]>,
}

/// The bracket [known maximum, hi] of the DF model's maximum over Ur at one level, from the
/// peaks of its curves `(peak, first amplitude)`: the curves below the level over all their
/// data (a 0 peak, "no VIV" within them) whose data start above the settled maximum `known`
/// may have a steady state below their first amplitude, and `hi` is the largest such first
/// amplitude. `None` when no curve is so, or when the maximum is not a settled one.
pub fn df_bracket(
    known: Option<f64>,
    curves: impl Iterator<Item = (Peak, f64)>,
) -> Option<[f64; 2]> {
    let known = known.filter(|&m| m > 0.0)?;
    let hi = curves
        .filter(|(p, a0)| p.tail == Tail::Settles && p.amplitude == 0.0 && *a0 > known)
        .map(|(_, a0)| a0)
        .fold(None, |m: Option<f64>, a| Some(m.map_or(a, |m| m.max(a))))?;
    Some([known, hi])
}

/// A sweep over Scruton numbers and what a reader should know about it.
#[derive(Debug, Clone, Default)]
pub struct Sweep {
    /// One row per Scruton number, in the order asked.
    pub rows: Vec<SectionalRow>,
    /// Rows whose envelope answer lies outside the data's amplitude range.
    pub extrapolated: usize,
    /// Rows below the envelope's limit P0·2πD/B: unbounded growth.
    pub unbounded: usize,
    /// Warnings for the user (extrapolations, unbounded growth).
    pub warnings: Vec<String>,
}

/// A measured peak against the models (`"comparison"` rows of the JSON).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Comparison {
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

fn finite_peak(p: &Peak) -> Option<f64> {
    p.amplitude.is_finite().then_some(p.amplitude)
}

/// A peak as a row gives it: above the data their top (a lower bound, flagged),
/// below the data of a model not known there nothing.
fn row_amax(p: &Peak) -> Option<f64> {
    match p.tail {
        Tail::BelowRange { .. } => None,
        _ => finite_peak(p),
    }
}

/// What the rows need to know of the measured boundary (`fit = "none"`) beside its model:
/// where its data start, its gaps ([`Models::boundary_gaps`]) and its curves' ends
/// ([`Models::curve_ends`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct BoundaryData {
    pub lo: Option<f64>,
    pub gaps: Vec<(f64, f64)>,
    pub ends: Vec<(f64, f64)>,
}

impl BoundaryData {
    pub fn of(models: &Models) -> Self {
        Self {
            lo: models
                .envelope_model()
                .and_then(|e| e.data_range())
                .map(|r| r.0),
            gaps: models.boundary_gaps(),
            ends: models.curve_ends(),
        }
    }
}

/// The envelope's peak `p` at damping `level` as the rows give it: the measured boundary
/// (`fit = "none"`) is not known below its data, where "no VIV" is not an answer, nor where
/// the curve on top ends inside them (its gaps), nor where any of its curves is still above
/// the level at the end of its data (as the DF model's maximum is not); Eq. 12 answers as it
/// is (the solver flags its extrapolations).
pub(crate) fn known_envelope_peak(
    s: &SteadySolver<&EnvelopeModel>,
    p: Peak,
    level: f64,
    b: &BoundaryData,
) -> Peak {
    if s.model().eq12().is_some() {
        return p;
    }
    p.below_data(b.lo)
        .beyond_gap(&b.gaps, |x| s.model().h1(x) > level)
        .beyond_ends(&b.ends, level)
}

/// Scruton numbers per thread below which a sweep stays on one thread (handing a chunk to
/// another thread and collecting its rows cost tens of µs; 4 096 envelope solves ≈ 0.4 ms).
const PER_THREAD: usize = 4_096;

/// A sweep's solvers, built once: the rows of any run of Scruton numbers come from it, so
/// that a long sweep can be computed and written piece by piece in bounded memory.
pub struct Sweeper<'m> {
    section: Section,
    env: Option<SteadySolver<&'m EnvelopeModel>>,
    df: Option<Vec<SteadySolver<Curve>>>,
    vdp: Option<VanDerPol>,
    bands: Vec<SteadySolver<&'m crate::aero::Envelope>>,
    data_range: Option<(f64, f64)>,
    /// The measured boundary's start, gaps and curve ends.
    bd: BoundaryData,
    /// The family's [`crate::aero::Family::known_from`].
    df_lo: Option<f64>,
}

/// How many rows of a sweep were extrapolated or unbounded, and where the envelope model
/// has VIV (what the verdict of a sweep needs, gathered while its rows stream past).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Counts {
    /// Rows.
    pub rows: usize,
    /// Rows whose envelope answer lies outside the data's amplitude range.
    pub extrapolated: usize,
    /// Rows below the envelope's limit P0·2πD/B: unbounded growth.
    pub unbounded: usize,
    /// Rows whose DF peak lies above the family's data (not known).
    pub df_above: usize,
    /// Rows whose DF model is below the damping level over the family's data at every Ur:
    /// any peak lies below the data (not known).
    pub df_below: usize,
    /// Rows whose envelope peak lies below the data of a model not known below them.
    pub below_data: usize,
    /// Rows whose DF peak is known only within a bracket (`df_bracket`), with the first such
    /// row's Sc and bracket.
    pub df_bracketed: usize,
    /// The first bracketed row: (Sc, [lo, hi]).
    pub df_bracket_first: Option<(f64, [f64; 2])>,
    /// The smallest and largest Sc whose envelope answer is VIV (a peak above 0, or
    /// unbounded growth); `None` when no row has VIV.
    pub viv_scruton: Option<[f64; 2]>,
    /// The largest finite envelope peak A of the rows (`None` without one).
    pub amax_largest: Option<f64>,
    /// `amax_largest` is a lower bound: the row it comes from lies above the data of a model
    /// not known there (the measured boundary's top, `tail` "above_range").
    pub amax_largest_lower_bound: bool,
}

impl Counts {
    /// Takes the peak `a` of a row (a lower bound when `bound`) into the largest.
    fn take_largest(&mut self, a: Option<f64>, bound: bool) {
        if let Some(a) = a {
            match self.amax_largest {
                Some(m) if m > a => {}
                Some(m) if m == a => self.amax_largest_lower_bound |= bound,
                _ => {
                    self.amax_largest = Some(a);
                    self.amax_largest_lower_bound = bound;
                }
            }
        }
    }
}

/// The smaller and larger ends of two ranges together.
fn union(a: Option<[f64; 2]>, b: Option<[f64; 2]>) -> Option<[f64; 2]> {
    match (a, b) {
        (Some(a), Some(b)) => Some([a[0].min(b[0]), a[1].max(b[1])]),
        (a, None) => a,
        (None, b) => b,
    }
}

impl Counts {
    /// The counts of `rows`.
    pub fn of(rows: &[SectionalRow]) -> Counts {
        let mut c = Counts {
            rows: rows.len(),
            ..Counts::default()
        };
        for r in rows {
            c.extrapolated += usize::from(r.extrapolated);
            let unbounded = r.tail == Tail::Unbounded;
            c.unbounded += usize::from(unbounded);
            c.df_above += usize::from(matches!(r.df_tail, Some(Tail::AboveRange { .. })));
            c.df_below += usize::from(matches!(r.df_tail, Some(Tail::BelowRange { .. })));
            c.below_data += usize::from(matches!(r.tail, Tail::BelowRange { .. }));
            if let Some(b) = r.df_bracket {
                c.df_bracketed += 1;
                c.df_bracket_first.get_or_insert((r.scruton, b));
            }
            if unbounded || r.amax.is_some_and(|a| a > 0.0) {
                c.viv_scruton = union(c.viv_scruton, Some([r.scruton, r.scruton]));
            }
            c.take_largest(r.amax, matches!(r.tail, Tail::AboveRange { .. }));
        }
        c
    }

    /// Counts `rows` in.
    pub fn add(&mut self, rows: &[SectionalRow]) {
        self.merge(Counts::of(rows));
    }

    /// Adds the counts of other rows.
    pub fn merge(&mut self, other: Counts) {
        self.rows += other.rows;
        self.extrapolated += other.extrapolated;
        self.unbounded += other.unbounded;
        self.df_above += other.df_above;
        self.df_below += other.df_below;
        self.below_data += other.below_data;
        self.df_bracketed += other.df_bracketed;
        if self.df_bracket_first.is_none() {
            self.df_bracket_first = other.df_bracket_first;
        }
        self.viv_scruton = union(self.viv_scruton, other.viv_scruton);
        self.take_largest(other.amax_largest, other.amax_largest_lower_bound);
    }
}

impl<'m> Sweeper<'m> {
    /// The solvers of `models` for a sweep of `len` Scruton numbers in all (the bootstrap
    /// bands' solvers depend on it). An error is an internal one.
    pub fn new(models: &'m Models, section: &Section, len: usize) -> crate::Result<Self> {
        Ok(Sweeper {
            section: *section,
            env: models.envelope_model().map(SteadySolver::new).transpose()?,
            df: models.family.as_ref().map(family_solvers).transpose()?,
            vdp: models.vdp_model(),
            bands: super::bands::band_solvers(&models.replicates, len)?,
            data_range: models.envelope_model().and_then(|e| e.data_range()),
            bd: BoundaryData::of(models),
            df_lo: models.family.as_ref().map(|f| f.known_from()),
        })
    }

    /// The row of `sc`, the envelope's solver starting from `cursor` (a hint only: the
    /// answer does not depend on it, so neither does it on how a sweep is split).
    fn row(&self, sc: f64, cursor: Option<&mut Cursor>) -> SectionalRow {
        let level = self.section.damping_level(sc);
        let (states, peak) = match (&self.env, cursor) {
            (Some(s), Some(c)) => {
                let (mut st, p) = s.solve_near(level, c);
                // A root where the curve on top of the measured boundary ends is no steady
                // state of the data.
                if self.boundary() {
                    st.states
                        .retain(|x| !crate::response::rigid::in_gap(&self.bd.gaps, x.amplitude));
                }
                (st.states, Some(known_envelope_peak(s, p, level, &self.bd)))
            }
            _ => (States::new(), None),
        };
        let df = self.df.as_ref().map(|s| describing_function(s, level));
        // "No VIV" at every Ur within the curves' data says only that any peak lies below
        // them (the curves are not known below their first amplitudes).
        let df_peak = df.as_ref().map(|d| d.peak.below_data(self.df_lo));
        let df_bracket = df.as_ref().and_then(|d| {
            df_bracket(
                df_peak.and_then(|p| p.settled()),
                d.lock_in
                    .iter()
                    .zip(self.df.iter().flatten())
                    .map(|(l, s)| (l.peak, s.model().amplitudes()[0])),
            )
        });
        SectionalRow {
            scruton: sc,
            level,
            amax: peak.as_ref().and_then(row_amax),
            amax_low: None,
            amax_high: None,
            // The top of the data is no DF peak: the peak lies above it, not known.
            amax_df: df_peak.and_then(|p| p.settled()),
            ur_peak: df
                .as_ref()
                .and_then(|d| df_peak.and_then(|p| p.settled()).and(d.ur_peak)),
            df_tail: df_peak.map(|p| p.tail),
            df_bracket,
            amax_vdp: self.vdp.and_then(|v| v.rigid_amplitude(level)),
            extrapolated: peak.is_some_and(|p| p.extrapolated),
            steady: states,
            tail: peak.map_or(Tail::Settles, |p| p.tail),
            lock_in: df.map(|d| {
                d.lock_in
                    .into_iter()
                    .zip(self.df.iter().flatten())
                    .map(|(l, s)| {
                        // "No VIV" over a curve's data says only that any steady state of
                        // that Ur lies below its first amplitude, as for the maximum.
                        let p = l.peak.below_data(s.model().amplitudes().first().copied());
                        LockIn {
                            ur: l.ur,
                            states: l.states.states,
                            peak: row_amax(&p),
                            tail: p.tail,
                        }
                    })
                    .collect()
            }),
        }
    }

    /// The rows of `scruton` into `out` (cleared first, its memory reused), split over the
    /// threads of the rayon pool when there are many.
    pub fn rows_into(&self, scruton: &[f64], out: &mut Vec<SectionalRow>) {
        out.clear();
        // Rows straight into their place (an indexed collect), each piece of the split with
        // a cursor of its own.
        scruton
            .par_iter()
            .with_min_len(PER_THREAD)
            .map_init(
                || self.env.as_ref().map(|s| s.cursor()),
                |cursor, &sc| self.row(sc, cursor.as_mut()),
            )
            .collect_into_vec(out);
        super::bands::apply_bands(&self.bands, out);
    }

    /// `map` of every run of `chunk` consecutive rows of `scruton` (with the index of its
    /// first row), in order; the runs are computed and mapped on the threads of the pool,
    /// each into a buffer of its own that stays in cache (a sweep whose rows are only
    /// looked at, not kept, never holds more than a few runs).
    pub fn map_chunks<T: Send>(
        &self,
        scruton: &[f64],
        chunk: usize,
        map: impl Fn(usize, &[SectionalRow]) -> T + Sync,
    ) -> Vec<T> {
        let chunk = chunk.max(1);
        scruton
            .par_chunks(chunk)
            .enumerate()
            .map_init(Vec::new, |buf: &mut Vec<SectionalRow>, (k, c)| {
                buf.clear();
                let mut cursor = self.env.as_ref().map(|s| s.cursor());
                buf.extend(c.iter().map(|&sc| self.row(sc, cursor.as_mut())));
                super::bands::apply_bands(&self.bands, buf);
                map(k * chunk, buf)
            })
            .collect()
    }

    /// The rows of `scruton`.
    pub fn rows(&self, scruton: &[f64]) -> Vec<SectionalRow> {
        let mut out = Vec::new();
        self.rows_into(scruton, &mut out);
        out
    }

    /// Whether the envelope is the measured boundary (`fit = "none"`), not Eq. 12.
    fn boundary(&self) -> bool {
        self.env
            .as_ref()
            .is_some_and(|s| s.model().eq12().is_none())
    }

    /// The warnings a sweep with `counts` calls for (extrapolations, unbounded growth).
    pub fn warnings(&self, counts: &Counts) -> Vec<String> {
        let mut warnings = Vec::new();
        if counts.extrapolated > 0 {
            let range = self
                .data_range
                .map(|(lo, hi)| format!(" [{lo:.5}, {hi:.5}]"))
                .unwrap_or_default();
            let what = if self.boundary() && !self.bd.gaps.is_empty() {
                "they lie beyond the measured boundary's data (fit = \"none\"), or where the curve on top ends inside them, not known from the data"
            } else if self.boundary() {
                "they lie beyond the measured boundary's data (fit = \"none\"), not known from them"
            } else {
                "those are extrapolations of Eq. 12"
            };
            warnings.push(format!(
                "{} of {} Scruton numbers give a peak outside the amplitude range of the data{range}: {what}",
                counts.extrapolated, counts.rows
            ));
        }
        if counts.unbounded > 0 {
            warnings.push(format!(
                "{} Scruton numbers lie below the envelope's limit P0·2πD/B: the envelope predicts unbounded growth there",
                counts.unbounded
            ));
        }
        if counts.below_data > 0 {
            let lo = self
                .data_range
                .map(|(lo, _)| format!(" A = {lo:.5}"))
                .unwrap_or_default();
            warnings.push(format!(
                "{} of {} Scruton numbers give a peak below the envelope's data (the measured boundary stays below the damping level down to their smallest amplitude{lo}): any peak there lies below the data and is not known, not \"no VIV\"",
                counts.below_data, counts.rows
            ));
        }
        if counts.df_above > 0 {
            warnings.push(format!(
                "{} of {} Scruton numbers have a DF peak above the family's data (some Ur is still excited at the largest amplitude of its curve): the DF peak there is not known (A DF \"> data\", null in JSON)",
                counts.df_above, counts.rows
            ));
        }
        if let (n @ 1.., Some((sc, [lo, hi]))) = (counts.df_bracketed, counts.df_bracket_first) {
            warnings.push(format!(
                "{n} of {} Scruton numbers have a DF peak known only within a bracket (JSON df_bracket): some Ur is below the damping level over all its data, which start above the DF peak, so a steady state of it below its data may be larger (at Sc = {}: the DF peak lies in [{lo:.5}, {hi:.5}])",
                counts.rows,
                super::digits::sig(sc, 4)
            ));
        }
        if counts.df_below > 0 {
            let lo = self
                .df_lo
                .map(|lo| format!(" (A = {lo:.5})"))
                .unwrap_or_default();
            warnings.push(format!(
                "{} of {} Scruton numbers have the DF model below the damping level over the family's data at every Ur: any DF peak there lies below the curves' first amplitudes{lo} and is not known (A DF \"< data\", null in JSON), not \"no VIV\"",
                counts.df_below, counts.rows
            ));
        }
        warnings
    }
}

/// The peaks of every model at each Scruton number of `scruton` (Eq. 10a at the damping
/// level of Eq. 11): the envelope with all its steady states, the DF model over the family's
/// curves with the lock-in states, van der Pol, and the 90 % bootstrap band on the
/// envelope's peak when the models carry replicates. Long sweeps are split over the threads
/// of the rayon pool; [`Sweeper`] computes them piece by piece.
///
/// An error is an internal one (a model value that is not finite).
///
/// ```
/// use vivpeak::section::Section;
/// use vivpeak::study::{sectional, AeroData, Models};
/// let section = Section::new(0.3, 0.075)?;
/// let peaks = vec![(5.0, 0.066), (10.0, 0.047), (20.0, 0.030), (30.0, 0.021), (40.0, 0.013)];
/// let models = Models::build(&AeroData::from_peaks(peaks), &section)?;
/// let sweep = sectional::sweep(&models, &section, &[10.0, 20.0])?;
/// // The fit reproduces its own data within a few per cent.
/// let a = sweep.rows[1].amax.unwrap();
/// assert!((a - 0.030).abs() < 0.003, "{a}");
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sweep(models: &Models, section: &Section, scruton: &[f64]) -> crate::Result<Sweep> {
    let sweeper = Sweeper::new(models, section, scruton.len())?;
    let rows = sweeper.rows(scruton);
    let counts = Counts::of(&rows);
    Ok(Sweep {
        warnings: sweeper.warnings(&counts),
        rows,
        extrapolated: counts.extrapolated,
        unbounded: counts.unbounded,
    })
}

/// Each measured peak (Sc, A) of `peaks` against the envelope and van der Pol models; `ur`
/// gives the reduced speed of each peak when the data say.
///
/// An error is an internal one (a model value that is not finite).
pub fn compare(
    models: &Models,
    section: &Section,
    peaks: &[(f64, f64)],
    ur: Option<&[f64]>,
) -> crate::Result<Vec<Comparison>> {
    let env = models.envelope_model().map(SteadySolver::new).transpose()?;
    let vdp = models.vdp_model();
    // The envelope's answer as the sweep's rows give it: for the measured boundary none
    // where it is not known (below its data, above them, or where the curve on top ends).
    let boundary = models.envelope_model().is_some_and(|e| e.eq12().is_none());
    let bd = BoundaryData::of(models);
    Ok(peaks
        .iter()
        .enumerate()
        .map(|(i, &(sc, measured))| {
            let level = section.damping_level(sc);
            let amax = env.as_ref().and_then(|s| {
                let p = known_envelope_peak(s, s.peak(level), level, &bd);
                if boundary {
                    p.settled()
                } else {
                    finite_peak(&p)
                }
            });
            let amax_vdp = vdp.and_then(|v| v.rigid_amplitude(level));
            Comparison {
                scruton: sc,
                measured,
                ur: ur.and_then(|u| u.get(i).copied()),
                amax,
                error: amax.map(|a| (a - measured) / measured),
                amax_vdp,
                error_vdp: amax_vdp.map(|a| (a - measured) / measured),
            }
        })
        .collect())
}
